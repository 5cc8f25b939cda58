//! The bounds that keep a broken or hostile file, or an absurd option, from taking unbounded
//! memory or time.
//!
//! Each bound is far beyond what real motion capture needs, and each is checked where the value
//! comes in: [`crate::Bvh::parse`] checks the depth, the joint count and the frame time,
//! [`crate::Bvh::write`] checks the same (so that what it writes reads back) and the precision,
//! [`crate::Bvh::resample`] checks the frame rate and the size of the result. Going past one is
//! an error that names the value and the bound, never a panic or a huge allocation.

/// The deepest a joint may be nested: a root is at depth 1, its child at depth 2, and so on.
///
/// Real skeletons are under 30 deep (the CMU, Bandai Namco and other files of the shared test
/// data nest 8 to 12 braces, `End Site`s included). Every line of a written hierarchy is
/// indented by its depth, so written text grows with joints x depth: an unbounded chain of
/// 100 000 joints (3.5 MB) would write about 25 GB of tabs. With this bound a line holds at
/// most `MAX_DEPTH + 1` tabs, the written text stays linear in the number of joints, and
/// readers that recurse per joint stay far from their stack limit.
pub const MAX_DEPTH: usize = 256;

/// The most joints a skeleton may have.
///
/// Real rigs have 20 to a few hundred joints (a body with a full face rig about 1 000). The
/// bound keeps the work of edits that look at every pair of joints reasonable.
pub const MAX_JOINTS: usize = 10_000;

/// The shortest `Frame Time:` in seconds: 10 000 frames per second, beyond the fastest
/// motion capture cameras at full resolution.
pub const MIN_FRAME_TIME: f64 = 1e-4;

/// The longest `Frame Time:` in seconds: one frame every 10 s (0.1 frames per second).
pub const MAX_FRAME_TIME: f64 = 10.0;

/// The lowest frame rate [`crate::Bvh::resample`] takes, `1 / MAX_FRAME_TIME`.
pub const MIN_FPS: f64 = 0.1;

/// The highest frame rate [`crate::Bvh::resample`] takes, `1 / MIN_FRAME_TIME`.
pub const MAX_FPS: f64 = 10_000.0;

/// The most frames [`crate::Bvh::resample`] may produce: 23 hours at 120 fps.
pub const MAX_RESAMPLED_FRAMES: usize = 10_000_000;

/// The most channel values (frames x channels) [`crate::Bvh::resample`] may produce: 2^28
/// values, 2 GiB of `f64` and well over 2 GB of text once written.
pub const MAX_RESAMPLED_VALUES: usize = 1 << 28;

/// The most decimals [`crate::WriteOptions::precision`] may ask for.
///
/// 15 decimals resolve a femto-degree; the fast fixed-point writer handles every precision up
/// to 15 itself (it scales by powers of ten that are exact in `f64`), and `std`'s formatting,
/// which it falls back on for rare values, panics beyond 65 535.
pub const MAX_PRECISION: usize = 15;

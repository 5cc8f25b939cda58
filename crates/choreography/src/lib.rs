//! Beat-synchronous choreography from real motion: choreo's default generator (design §4b).
//!
//! The thesis network regresses to the average pose. This generator composes real motion on
//! the new song's beats instead, after ChoreoMaster (Chen et al., SIGGRAPH 2021) and the
//! beat-synchronous motion graphs of Kim et al. 2003 and Shiratori et al. 2006:
//! 1. [`analyse_song`]: the beats, metre and downbeats of every song, and a music descriptor
//!    of each beat interval (band energies, onset strength, local tempo);
//! 2. [`cut_units`]: every training dance cut at its beats into one-beat units (rotations,
//!    root motion in the unit's heading frame, its place in the bar, music and motion
//!    descriptors); a cut moves to the dancer's own motion beat (where the motion settles)
//!    when one is near the music beat ([`snap_to_motion_beats`]);
//! 3. [`build_graph`]: which unit may follow which (ends close in pose and velocity, the next
//!    beat of the bar);
//! 4. [`Matcher`]: the music-to-motion match fitted on the pairs (tempo and energy by default,
//!    a ridge regression or a music nearest-neighbour by choice: [`MatchKind`]);
//! 5. [`dance`]: a beam search over the song's beats (match + smoothness + variety + staying
//!    on the floor + settling on the beats), every unit time-warped onto its beat interval, placed where the previous
//!    one ended (the dancer travels and turns), jumps blended away, feet on the floor pinned
//!    by two-bone IK ([`lock_feet`]).
//!
//! [`Library`] holds the result of 1-4 and saves to / loads from a folder; [`load_pairs`] and
//! [`load_analysed_pairs`] read a data set's pairs for it (in parallel, only the song under
//! each dance decoded).
//!
//! ```no_run
//! use choreography::{DanceOptions, Library, analyse_song, dance};
//! # fn samples() -> Vec<f32> { vec![0.0; 44_100 * 10] }
//! let library = Library::load("model/choreography")?;
//! let song = analyse_song(&samples(), 44_100, true)?;
//! let dance = dance(&library, &song, &DanceOptions { seed: 7, ..DanceOptions::default() })?;
//! dance.motion.save("dance.bvh", &bvh::WriteOptions::default())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

mod area;
mod clip;
mod direction;
mod energy;
mod error;
mod exact_array;
mod feet;
mod graph;
mod keys;
mod library;
pub mod live;
mod matching;
mod motion;
mod music;
mod npy;
mod pairs;
mod search;
mod style;
mod synth;
mod units;

pub use area::{AreaGuide, step_length};
pub use clip::{Clip, Pose, heading, unwrap_angles, wrap_pi};
pub use direction::{Area, Direction, KeyPose};
pub use energy::{ENERGY_GAIN, TRAVEL_RANGE};
pub use error::{ChoreographyError, Result};
pub use feet::{FootLockAsItComes, Leg, find_legs, lock_feet, two_bone};
pub use graph::{Edge, Graph, GraphOptions, GraphStats, build_graph};
pub use keys::{KeyGuide, pose_of_frame};
pub use library::{AnalysedPair, Floor, Library, TrainingPair, library_dir};
pub use matching::{MatchKind, Matcher, Standardiser};
pub use music::{BANDS, MUSIC_DIM, SongAnalysis, analyse_song, song_from_rhythm};
pub use pairs::{load_analysed_pairs, load_pairs};
pub use style::{library_styles, metre_fits};
pub use synth::{Dance, DanceOptions, ROTATION_ORDER, Step, dance, dance_directed};
pub use units::{
    Boundary, ClipUnits, MOTION_DIM, SNAP_FRACTION, Unit, boundary_distance,
    boundary_distance_within, cut_units, motion_beats, snap_to_motion_beats,
};

//! Dance metrics on world joint positions, for any generator (design §1 and §6, issue 11).
//!
//! Plain data in, numbers out: a [`PointMotion`] (world positions of every joint and end site
//! per frame, from the forward kinematics of a BVH file, cm, Y up) and, where a metric is about
//! the music, beat times in seconds. No audio decoding and no generator lives here.
//!
//! ```
//! use metrics::{MotionScores, PointMotion};
//! use metrics::rotations::DVec3;
//!
//! // A figure of two points that bounces 10 cm once every 0.6 s (100 bpm) for 12 s at 50 fps.
//! let (fps, frames) = (50.0, 600);
//! let mut positions = Vec::new();
//! for f in 0..frames {
//!     let t = f as f64 / fps;
//!     let y = 100.0 + 10.0 * (std::f64::consts::PI * t / 0.6).sin().abs();
//!     positions.extend([DVec3::new(0.0, y, 0.0), DVec3::new(0.0, y + 50.0, 0.0)]);
//! }
//! let motion = PointMotion {
//!     fps,
//!     names: vec!["Hips".into(), "Head".into()],
//!     parents: vec![None, Some(0)],
//!     frames,
//!     positions,
//!     root_yaw: vec![0.0; frames],
//! };
//! let beats: Vec<f64> = (0..20).map(|k| 0.6 * k as f64).collect();
//! let scores = MotionScores::compute(&motion, &beats);
//! let ratio = scores.tempo_ratio.unwrap();
//! assert!((ratio - 1.0).abs() < 0.02, "one bounce per beat: {ratio}");
//! // The figure has no feet: the foot metrics are null, and say why.
//! assert!(scores.pfc.is_none());
//! assert!(scores.warnings.iter().any(|w| w.contains("foot")));
//! assert!(!serde_json::to_string(&scores).unwrap().contains("NaN"));
//! ```
//!
//! # Design
//!
//! - Edge cases never panic. Every metric returns `Option` (or `Result<Option<_>, _>`): `None`
//!   where it is undefined (0 or 1 frame, no beats, a still figure, non-finite positions, a
//!   motion shorter than a window), with the reason pushed onto the `warnings: &mut
//!   Vec<String>` that every metric takes last. [`MotionScores`] collects them.
//! - [`MetricsError`] is only for structure: a joint that a metric needs is missing (found by
//!   name, see [`joints`] and [`features::SmplJoints`]), or two motions/feature sets do not
//!   match.
//! - "Pose only" means [`PointMotion::pose_only`]: the root's horizontal (x, z) translation
//!   subtracted from every point per frame. The root is [`PointMotion::root`] (the first point
//!   named like "hips"/"pelvis", else the first without a parent).
//!
//! # The metrics
//!
//! | metric | function | formula | source | adaptations |
//! |---|---|---|---|---|
//! | mean joint speed (cm/s) | [`liveliness::mean_joint_speed`] | `mean_{f,p} \|q[f+1]-q[f]\| * fps` | issue 11 | pose only; joints and end sites |
//! | mean pose distance (cm) | [`liveliness::mean_pose_distance`] | `mean_{f,p} \|q[f] - mean_f q\|` | issue 11 | pose only |
//! | kinematic beats (s) | [`beats::kinematic_beats`] | `argrelextrema(gaussian_filter1d(v, σ), np.less)`, `v` = mean joint speed | Bailando `utils/beat_align_score.py` `calc_db` | `σ = 5·fps/60` frames (5 at 60 fps); index `i` at `i/fps`; world positions |
//! | BAS, Bailando | [`beats::bas_bailando`] | `mean_{music m} exp(-min_k (k-m)² / (2·0.05²))` | Bailando `BA` | seconds instead of 60 fps frames (`σ` = 3 frames = 0.05 s) |
//! | BAS, FACT | [`beats::bas_fact`] | `mean_{kinematic k} exp(-min_m (m-k)² / (2·0.05²))` | google-research/mint `tools/calculate_beat_scores.py` `alignment_score` | same kinematic beats as Bailando's (FACT's own unsmoothed `order=10` beats: [`beats::kinematic_beats_fact`]) |
//! | kinetic features | [`features::kinetic_features`] | per point: mean horizontal and vertical `\|v\|²`, mean `\|a\|`, over a ±2-frame sliding window | AIST++ `features/kinetic.py`, `utils.py` | `dt = 1/fps` (AIST++: 1/60); cm; all points (joints and end sites): 3 × points values |
//! | geometric features | [`features::geometric_features`] | share of frames where each of 32 boolean pose relations holds | AIST++ `features/manual.py`, `utils.py` | SMPL joints mapped by name ([`features::SmplJoints`], chest = mid(spine, neck) without a chest joint); body sizes ×100 (cm); velocity `dt = 1/fps` (upstream hard-codes 1/120 on 60 fps data) |
//! | windows | [`features::windows`] | non-overlapping 5 s windows; a motion shorter than one window gives one window of all of it (≥ 3 frames) | EDGE scores 5 s clips | Bailando/FACT use whole sequences (≤ 20 s) |
//! | FID_k, FID_g | [`fid::fid`] | `\|μ1-μ2\|² + tr S1 + tr S2 - 2 tr sqrtm(S1^½ S2 S1^½)` after normalising both sets with the real set's mean/std (`+1e-10`) | Bailando `utils/metrics_new.py` `quantized_metrics`, `calc_fid` | symmetric form of `tr sqrtm(S1 S2)`; own Jacobi eigen solver ([`linalg`]); dimensions constant over the real set left out (warning) |
//! | FID of halves | [`fid::fid_halves`] | FID of the first vs the second half of one set | issue 11 | normalised by the whole set |
//! | Div_k, Div_g | [`fid::diversity`] | mean pairwise Euclidean distance | Bailando `calculate_avg_distance` | on normalised features |
//! | jerk (cm/s³) | [`quality::jerk`] | `mean_{f,p} \|Δ³p\| * fps³` | issue 11 | world positions |
//! | PFC | [`quality::pfc`] | `10⁴ · mean(min v_left · min v_right · a_root / max a_root)` | Stanford-TML/EDGE `eval/eval_pfc.py` | Y up; feet by name; `v` in m per 1/30 s (`\|Δp\|/100 · fps/30`) |
//! | foot skating (share) | [`quality::foot_skating`] | share of frame steps in which a foot point at or below its contact height (20th-percentile height + 2 cm) in both frames moves > 2.5 cm horizontally | issue 11 | per frame at the motion's rate |
//! | dominant period (s) | [`tempo::dominant_period`] | lag of the highest autocorrelation peak of the mean joint speed in [0.3, 4] s, parabola-refined | issue 11 | pose only; biased autocorrelation |
//! | tempo ratio | [`tempo::tempo_following`] | `period / beat period`, `\|ratio - max(round(ratio), 1)\|` | issue 11 | beat period = median beat interval ([`beats::beat_period`]) |
//! | time scale | [`tempo::time_scale`] | `s` maximising `corr(B(L), A(L/s))` over lags 0.3-6 s, `s ∈ [0.5, 2]` | issue 11 (thesis §5.2) | unbiased autocorrelations; see the function |
//! | mean joint distance (cm) | [`sensitivity::mean_joint_distance`] | `mean_{f,p} \|qa - qb\|` over the common frames | issue 11 | pose only |
//! | root speed (cm/s) | [`travel::root_speed`] | `mean_f \|Δ(x,z)_root\| * fps` | issue 11 | |
//! | turning rate (°/min) | [`travel::turning_rate`] | `mean_f \|Δ yaw\| * fps * 60` | issue 11 | yaw of the root's +Z (see [`PointMotion::from_bvh`]) |
//!
//! # The evaluation table and report
//!
//! [`table::evaluate`] scores rows of dances (ground truth, generators, controls) over a set of
//! songs with every metric above, each music-following one against the own and a swapped
//! song, and gives an [`EvalTable`] (means over songs, per style, per song; serialisable,
//! `null` never NaN). [`EvalTable::to_markdown`] and [`EvalTable::to_text`] render it as text;
//! the report folder (`report.md`, `table.json` and PNG plots) is written by the evaluation
//! crate above this one (`choreo_evaluation::report::write_report`), so that metrics needs no
//! renderer (and no audio decoder).
//!
//! The skeleton of this project's data (Dance-with-Melody import, 17 joints, ZXY, cm, Y up,
//! 25 fps; the model writes 26 fps) has the feet `LeftFoot`/`RightFoot` with toe end sites,
//! and no chest joint; every name mapping is documented where it is made.
#![warn(missing_docs)]

pub mod beats;
pub mod error;
pub mod features;
pub mod fid;
pub mod joints;
pub mod linalg;
pub mod liveliness;
pub mod motion;
pub mod quality;
pub mod report;
pub mod rotation_error;
pub mod scores;
pub mod sensitivity;
pub mod signal;
pub mod style;
pub mod style_eval;
pub mod table;
pub mod tempo;
pub mod travel;

pub use error::MetricsError;
pub use motion::PointMotion;
pub use rotations;
pub use scores::MotionScores;
pub use table::{EvalInput, EvalRow, EvalSong, EvalTable, evaluate};

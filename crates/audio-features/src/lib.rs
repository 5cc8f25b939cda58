//! The music side of choreo: decode a song (WAV, MP3, FLAC, OGG/Vorbis), mix it to mono,
//! resample it, and compute the thesis's `stft755` features — the same numbers as librosa,
//! faster. Also a phase-vocoder time stretch, onset strength, tempo and beat tracking in the
//! manner of librosa.
//!
//! One obvious way in: [`features_from_file`] for a song on disk, [`stft_features`] (or
//! [`features_from`] for a window at an offset) for samples you already have.
//!
//! ```
//! use audio_features::{stft_features, FeatureConfig};
//!
//! // Two seconds of a 1 kHz tone at the thesis's 16 kHz.
//! let config = FeatureConfig::default();
//! let tone: Vec<f32> = (0..32_000)
//!     .map(|n| (2.0 * std::f32::consts::PI * 1000.0 * n as f32 / 16_000.0).sin())
//!     .collect();
//! let features = stft_features(&tone, &config)?;
//! assert_eq!(features.frames, 52); // ceil(32 000 * 26 / 16 000)
//! assert_eq!(features.dim, config.dim()); // 151 bins x 5 STFT frames = 755
//!
//! // Bin-major rows: bin k of STFT frame t is at k * 5 + t. 1 kHz is bin 1000 / (16000 / 300)
//! // = 18.75, so the loudest value of a middle STFT frame is in bin 19 (or 18).
//! let row = features.row(10);
//! let loudest = (0..151).max_by(|&a, &b| row[a * 5 + 2].total_cmp(&row[b * 5 + 2])).unwrap();
//! assert!(loudest == 19 || loudest == 18);
//! # Ok::<(), audio_features::AudioError>(())
//! ```
//!
//! Work is spread over the CPU's cores where that gives the same numbers: a 16-bit or float
//! WAV is decoded and resampled in parts (the resampler's chunks make the joined parts equal
//! a single pass), the rows of a long feature matrix are computed in parts, and a compressed
//! file is decoded on its own thread while the calling thread resamples and computes rows.
//!
//! Every input is bounded (see the constants, e.g. [`MIN_SAMPLE_RATE`], [`MAX_DURATION_SECONDS`],
//! [`MAX_SAMPLE_MAGNITUDE`], [`MAX_N_FFT`], [`MIN_STRETCH_RATE`]): a file or a parameter
//! outside the bounds is an [`AudioError`] naming it, checked before anything large is
//! allocated, and no feature is ever NaN or infinite.
//!
//! Decoding a file returns a [`DecodeReport`] beside the signal: the source rate and channel
//! count, and the corrupt packets that were skipped (lenient mode, the default) — with
//! [`DecodeOptions::strict`] they are errors instead.
#![warn(missing_docs)]

mod beat;
mod decode;
mod error;
mod features;
mod limits;
mod load;
mod median;
mod onset;
mod output;
mod resample;
pub mod rhythm;
pub mod scores;
mod spectrum;
mod stretch;
pub mod synthetic;

pub use beat::{Beats, beat_track_envelope, beat_track_librosa, estimate_tempo, track_beats};
pub use decode::{
    DecodeOptions, DecodeReport, DecodeWarning, PcmFormat, PcmToMono, StreamInfo,
    decode_mono_chunks,
};
pub use error::{AudioError, DecodeCause};
pub use features::{FeatureConfig, Features, features_from, stft_features};
pub use limits::{
    MAX_DURATION_SECONDS, MAX_FEATURE_DIM, MAX_FEATURE_VALUES, MAX_HOP_LENGTH, MAX_N_FFT,
    MAX_SAMPLE_MAGNITUDE, MAX_SAMPLE_RATE, MAX_STRETCH_RATE, MIN_N_FFT, MIN_SAMPLE_RATE,
    MIN_STRETCH_RATE, check_sample_rate, check_signal, sample_rate_argument,
};
pub use load::{Audio, features_from_file, load_mono, load_mono_head};
pub use onset::{Aggregate, ONSET_HOP, ONSET_MELS, ONSET_N_FFT, onset_strength};
pub use resample::{StreamResampler, resample};
pub use rhythm::{Rhythm, analyse_rhythm, beat_track};
pub use spectrum::{Spectrogram, StftPlan, hann_periodic, istft, stft};
pub use stretch::{STRETCH_HOP, STRETCH_N_FFT, phase_vocoder, time_stretch};

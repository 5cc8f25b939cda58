//! `choreo dataset import dance-with-melody`: every sequence to a BVH on one shared skeleton,
//! plus a `dataset.toml` manifest with a fixed split.

use super::{FPS, Sequence, list_sequences, point_skeleton, read_sequence};
use crate::source::{FileKind, check_file};
use crate::{DatasetError, MANIFEST_FILE, Manifest, ManifestPair, Split, split_by_style};
use audio_features::{AudioError, DecodeOptions, decode_mono_chunks};
use bvh::from_positions::{BoneLengths, FitQuality, SolveReport, fit_quality, solve};
use bvh::{Bvh, WriteOptions};
use parallel::{default_threads, parallel_map};
use std::path::{Path, PathBuf};

/// Sequences held out for validation.
pub const VALIDATION_SEQUENCES: usize = 4;

/// How far `end_position` may lie beyond the end of the song, in seconds: as much as the
/// loader lets motion and audio lengths differ before it reports it
/// ([`crate::LENGTH_MISMATCH_S`]). Decoders also differ by an MP3's encoder delay and padding
/// (some 50 ms). In the data every sequence ends at least 6 s before its song does.
pub const END_SLACK_S: f64 = crate::LENGTH_MISMATCH_S;

/// Options of [`import`].
#[derive(Debug, Clone, PartialEq)]
pub struct ImportOptions {
    /// Worker threads (default: the machine's parallelism).
    pub threads: usize,
    /// Decimals of the BVH values (default 4: 0.0001 degrees and 0.0001 cm).
    pub precision: usize,
}

impl Default for ImportOptions {
    fn default() -> ImportOptions {
        ImportOptions {
            threads: default_threads(),
            precision: 4,
        }
    }
}

/// How well one imported sequence reproduces its points.
#[derive(Debug, Clone, PartialEq)]
pub struct SequenceQuality {
    /// The sequence name, e.g. `DANCE_W_3`.
    pub name: String,
    /// Its style letter.
    pub style: String,
    /// Motion frames.
    pub frames: usize,
    /// Its split in the manifest.
    pub split: Split,
    /// Forward kinematics of the BVH against the points.
    pub fit: FitQuality,
    /// Degenerate frames of the solver.
    pub solve: SolveReport,
}

/// One sequence just imported, as handed to the `on_sequence` callback of [`import`].
#[derive(Debug)]
pub struct ImportedSequence<'a> {
    /// The source points (world positions, cm).
    pub sequence: &'a Sequence,
    /// The BVH as written.
    pub bvh: &'a Bvh,
    /// Where it was written.
    pub path: &'a Path,
    /// Its quality.
    pub quality: &'a SequenceQuality,
}

/// Imports every sequence of `source` into `destination` (created if missing): `<name>.bvh`
/// for each, on one skeleton whose bone lengths are the means over all frames of all
/// sequences, and `dataset.toml` pointing at the original songs with
/// `audio_offset_s = start_position / 25`.
///
/// Every source is checked before anything is written: `config.json` and `skeletons.json` as
/// [`read_sequence`] does, and the song (`audio.mp3`) must be a non-empty regular file that
/// decodes to a duration that `start_position` lies within (and `end_position` within
/// [`END_SLACK_S`] of). Each error names the file at fault.
///
/// `on_sequence` is called (from worker threads) after each sequence is written. Returns the
/// quality of every sequence, sorted by style and number.
pub fn import(
    source: &Path,
    destination: &Path,
    options: &ImportOptions,
    on_sequence: impl Fn(&ImportedSequence) + Sync,
) -> Result<Vec<SequenceQuality>, DatasetError> {
    let folders = list_sequences(source)?;
    let spec = point_skeleton();
    let sequences: Vec<Sequence> = parallel_map(&folders, options.threads, |folder| {
        let sequence = read_sequence(folder)?;
        check_song(&sequence, folder)?;
        Ok::<_, DatasetError>(sequence)
    })
    .into_iter()
    .collect::<Result<_, _>>()?;
    std::fs::create_dir_all(destination).map_err(|error| DatasetError::io(destination, error))?;

    let mut lengths = BoneLengths::default();
    for (sequence, folder) in sequences.iter().zip(&folders) {
        let measured = spec
            .measure(&sequence.points)
            .map_err(|source| DatasetError::Solve {
                path: folder.clone(),
                source,
            })?;
        lengths.merge(&measured);
    }
    let names: Vec<(&str, &str)> = sequences
        .iter()
        .map(|s| (s.name.as_str(), s.style.as_str()))
        .collect();
    let splits = split_by_style(&names, VALIDATION_SEQUENCES);

    let work: Vec<(&Sequence, &PathBuf, Split)> = sequences
        .iter()
        .zip(&folders)
        .zip(&splits)
        .map(|((sequence, folder), split)| (sequence, folder, *split))
        .collect();
    let write_options = WriteOptions {
        precision: options.precision,
    };
    let qualities = parallel_map(&work, options.threads, |&(sequence, folder, split)| {
        let solve_error = |source| DatasetError::Solve {
            path: folder.clone(),
            source,
        };
        let (bvh, report) =
            solve(&spec, &lengths, &sequence.points, 1.0 / FPS).map_err(solve_error)?;
        let fit = fit_quality(&spec, &bvh, &sequence.points).map_err(solve_error)?;
        let path = destination.join(format!("{}.bvh", sequence.name));
        bvh.save(&path, &write_options)?;
        let quality = SequenceQuality {
            name: sequence.name.clone(),
            style: sequence.style.clone(),
            frames: sequence.frame_count(),
            split,
            fit,
            solve: report,
        };
        on_sequence(&ImportedSequence {
            sequence,
            bvh: &bvh,
            path: &path,
            quality: &quality,
        });
        Ok::<_, DatasetError>(quality)
    })
    .into_iter()
    .collect::<Result<Vec<_>, _>>()?;

    let manifest = Manifest {
        pairs: sequences
            .iter()
            .zip(&splits)
            .map(|(sequence, split)| ManifestPair {
                motion: PathBuf::from(format!("{}.bvh", sequence.name)),
                audio: std::path::absolute(&sequence.audio)
                    .unwrap_or_else(|_| sequence.audio.clone()),
                audio_offset_s: sequence.audio_offset_s(),
                split: Some(*split),
                style: crate::style_from_name(&sequence.name).map(str::to_string),
            })
            .collect(),
    };
    manifest.write(&destination.join(MANIFEST_FILE))?;
    Ok(qualities)
}

/// Checks the song of `sequence` (from `folder`): a non-empty regular file within
/// [`crate::MAX_AUDIO_BYTES`] that decodes, and long enough for `config.json`'s start (and
/// end) position.
fn check_song(sequence: &Sequence, folder: &Path) -> Result<(), DatasetError> {
    let audio = &sequence.audio;
    check_file(audio, FileKind::Audio)?;
    let duration = song_duration(audio).map_err(|source| DatasetError::Audio {
        path: audio.clone(),
        source,
    })?;
    let config_error = |expected: String| DatasetError::Format {
        path: folder.join("config.json"),
        expected,
    };
    let start_s = sequence.audio_offset_s();
    if start_s >= duration {
        return Err(config_error(format!(
            "start_position {} ({start_s:.2} s) within the song {} ({duration:.2} s long)",
            sequence.start_position,
            audio.display()
        )));
    }
    if let Some(end) = sequence.end_position {
        let end_s = end as f64 / FPS;
        if end_s > duration + END_SLACK_S {
            return Err(config_error(format!(
                "end_position {end} ({end_s:.2} s) at most {END_SLACK_S} s after the end of the \
                 song {} ({duration:.2} s long)",
                audio.display()
            )));
        }
    }
    Ok(())
}

/// The duration of the song at `path` in seconds, decoding all of it (MP3 headers do not
/// always tell it); a song without samples is an error.
fn song_duration(path: &Path) -> Result<f64, AudioError> {
    let report = decode_mono_chunks(path, &DecodeOptions::default(), |_| {}, |_| {})?;
    if report.source_frames == 0 {
        return Err(AudioError::NoSamples {
            path: path.to_path_buf(),
        });
    }
    Ok(report.source_frames as f64 / f64::from(report.source_sample_rate))
}

//! `choreo dataset import dance-with-melody`: every sequence to a BVH on one shared skeleton,
//! plus a `dataset.toml` manifest with a fixed split.

use super::{FPS, Sequence, list_sequences, point_skeleton, read_sequence};
use crate::parallel::{default_threads, parallel_map};
use crate::{DatasetError, MANIFEST_FILE, Manifest, ManifestPair, Split, split_by_style};
use bvh::from_positions::{BoneLengths, FitQuality, SolveReport, fit_quality, solve};
use bvh::{Bvh, WriteOptions};
use std::path::{Path, PathBuf};

/// Sequences held out for validation.
pub const VALIDATION_SEQUENCES: usize = 4;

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
/// `on_sequence` is called (from worker threads) after each sequence is written. Returns the
/// quality of every sequence, sorted by style and number.
pub fn import(
    source: &Path,
    destination: &Path,
    options: &ImportOptions,
    on_sequence: impl Fn(&ImportedSequence) + Sync,
) -> Result<Vec<SequenceQuality>, DatasetError> {
    let folders = list_sequences(source)?;
    std::fs::create_dir_all(destination).map_err(|error| DatasetError::io(destination, error))?;
    let spec = point_skeleton();
    let sequences: Vec<Sequence> =
        parallel_map(&folders, options.threads, |folder| read_sequence(folder))
            .into_iter()
            .collect::<Result<_, _>>()?;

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
            })
            .collect(),
    };
    manifest.write(&destination.join(MANIFEST_FILE))?;
    Ok(qualities)
}

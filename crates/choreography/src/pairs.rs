//! A data set's pairs as the generator learns from them: each dance with the part of its song
//! under it, decoded (and analysed) on the machine's threads.

use std::path::Path;

use audio_features::rhythm::ANALYSIS_SAMPLE_RATE;
use audio_features::{DecodeOptions, load_mono_head};
use dataset::{DataSet, PairSource, Split};

use crate::error::{ChoreographyError, Result};
use crate::library::{AnalysedPair, TrainingPair};

/// Seconds of a training song decoded past the end of its dance: the resampler's filter
/// reaches a chunk (80 ms) ahead, so the samples under the dance are those of the whole song.
const HEAD_MARGIN_S: f64 = 0.5;

/// Decoding dominates and reads files: more threads than this only contend for the disk.
const MAX_LOADING_THREADS: usize = 4;

/// The pairs of `split` of the data set in `data_dir`: each motion with its root translation,
/// the song from the moment of motion frame 0, mono at
/// [`ANALYSIS_SAMPLE_RATE`](audio_features::rhythm::ANALYSIS_SAMPLE_RATE). Pairs without a
/// split count as training pairs.
///
/// # Errors
/// The data set's error for a folder, manifest or listed file it cannot read (naming the
/// file), the decoder's for a song, [`ChoreographyError::NoData`] for a pair with no audio
/// under its motion.
pub fn load_pairs(data_dir: &Path, split: Split) -> Result<Vec<TrainingPair>> {
    load_pairs_with(data_dir, split, Ok, |_, _| {})
}

/// [`load_pairs`], each pair analysed as soon as its song is decoded (on the loading thread),
/// so that only the songs being analysed are in memory: a data set of hours of music needs
/// its beats, not its samples. `on_progress(done, total)` after each pair, on the calling
/// thread.
///
/// # Errors
/// As [`load_pairs`], and a pair that cannot be analysed ([`TrainingPair::analyse`]).
pub fn load_analysed_pairs(
    data_dir: &Path,
    split: Split,
    on_progress: impl FnMut(usize, usize),
) -> Result<Vec<AnalysedPair>> {
    load_pairs_with(data_dir, split, |pair| pair.analyse(), on_progress)
}

/// Loads the pairs of `split` on the machine's threads and hands each to `then` on the same
/// thread; results in data-set order.
fn load_pairs_with<R: Send>(
    data_dir: &Path,
    split: Split,
    then: impl Fn(TrainingPair) -> Result<R> + Sync,
    on_progress: impl FnMut(usize, usize),
) -> Result<Vec<R>> {
    let set = DataSet::open(data_dir)?;
    let sources: Vec<_> = set.pairs(split).collect();
    let threads = parallel::default_threads().min(MAX_LOADING_THREADS);
    parallel::parallel_map_with_progress(
        &sources,
        threads,
        |source| load_pair(source).and_then(&then),
        on_progress,
    )
    .into_iter()
    .collect()
}

/// One pair of a data set: its motion and the part of its song under it.
fn load_pair(source: &PairSource) -> Result<TrainingPair> {
    // Through the data-set crate's checks, as the thesis network's loader does: a file the
    // data set lists is a regular file of bounded size, and a missing one is the data set's
    // error (naming the file), not a user's BVH or song.
    let motion = dataset::read_motion(&source.motion)?;
    dataset::check_file(&source.audio, dataset::FileKind::Audio)?;
    // Only the part under the dance is decoded (a dance often covers a minute of a
    // four-minute song), with a margin past its end for the resampler's filter.
    let needed_s = source.audio_offset_s.max(0.0) + motion.motion.duration() + HEAD_MARGIN_S;
    let (song, _) = load_mono_head(
        &source.audio,
        Some(ANALYSIS_SAMPLE_RATE),
        &DecodeOptions::default(),
        needed_s,
    )?;
    let rate = f64::from(ANALYSIS_SAMPLE_RATE);
    let start = ((source.audio_offset_s * rate).round().max(0.0) as usize).min(song.samples.len());
    let end = (start + (motion.motion.duration() * rate).round() as usize).min(song.samples.len());
    if end <= start {
        return Err(ChoreographyError::NoData(format!(
            "{}: no audio under the motion (offset {} s)",
            source.audio.display(),
            source.audio_offset_s
        )));
    }
    Ok(TrainingPair {
        name: source.name.clone(),
        motion,
        samples: song.samples[start..end].to_vec(),
        sample_rate: ANALYSIS_SAMPLE_RATE,
        style: source.style.clone(),
    })
}

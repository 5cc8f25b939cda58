//! Band-limited sample-rate conversion of a mono signal (rubato's synchronous FFT resampler).
//!
//! The output has librosa's length, `ceil(n * to / from)`, and is aligned with the input
//! (the resampler's delay is removed), so it can be compared sample by sample with
//! `librosa.resample(y, orig_sr=from, target_sr=to)` (soxr "HQ").
//!
//! The resampler works on fixed input chunks, and output chunk `c` depends only on input
//! chunks `c - 1` and `c` (the filter is as long as one FFT block). So a long signal can be
//! cut at chunk boundaries and its parts resampled on separate threads, each part starting
//! one chunk early to fill the filter: the joined output has exactly the samples of a single
//! pass (the same arithmetic on the same blocks).

use crate::error::AudioError;
use crate::limits::check_sample_rate;
use rubato::audioadapter_buffers::direct::InterleavedSlice;
use rubato::{Fft, FixedSync, Resampler, WindowFunction};

/// Input block the FFT resampler works on, in seconds. Longer blocks give a steeper
/// anti-aliasing filter (closer to soxr HQ's) at a slightly higher cost per sample.
const BLOCK_SECONDS: f64 = 0.02;

/// Blocks per processing chunk (rubato's "sub chunks").
const SUB_BLOCKS: usize = 4;

/// Fewest chunks worth a thread of their own (a part costs one extra chunk of warm-up).
const MIN_CHUNKS_PER_PART: usize = 64;

/// Most threads one resampling uses.
const MAX_PARTS: usize = 8;

/// The FFT block length on the input side: about [`BLOCK_SECONDS`], a multiple of the
/// smallest block the rate pair allows, and an even number of those. rubato centres its
/// filter on sample `len / 2` but reports a delay of `len_out / 2` output samples; the two
/// agree only when the block holds an even number of minimal blocks (otherwise the output is
/// shifted by half an input sample, 0.18 output samples from 44.1 to 16 kHz).
fn aligned_block_len(from: u32, to: u32) -> usize {
    let gcd = greatest_common_divisor(from, to);
    let min_block = (from / gcd) as usize;
    let wanted = ((f64::from(from) * BLOCK_SECONDS) as usize)
        .div_ceil(min_block)
        .max(1);
    wanted.next_multiple_of(2) * min_block
}

fn greatest_common_divisor(mut a: u32, mut b: u32) -> u32 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// Both rates within [`MIN_SAMPLE_RATE`](crate::MIN_SAMPLE_RATE)..=
/// [`MAX_SAMPLE_RATE`](crate::MAX_SAMPLE_RATE): the FFT blocks grow with the rates (and
/// with how far from a simple ratio they are), the output with `to`.
fn check_rates(from: u32, to: u32) -> Result<(), AudioError> {
    check_sample_rate("from", from)?;
    check_sample_rate("to", to)
}

/// Largest input magnitude handed to rubato. Its FFTs (at most ~2^21 points for the most
/// awkward rate pair) sum a block and the inverse sums again: 1e15 keeps that below `f32`
/// overflow by a factor of 1e9. An infinity inside rubato makes its inverse FFT fail, which it
/// unwraps (a panic), so no larger value may reach it.
const RESAMPLER_MAX_MAGNITUDE: f32 = 1e15;

/// `ceil(frames * to / from)`: librosa's output length.
pub(crate) fn output_len(frames: u64, from: u32, to: u32) -> usize {
    (frames * u64::from(to)).div_ceil(u64::from(from)) as usize
}

/// One rubato FFT resampler driven a whole chunk at a time: `chunk_in` input samples give
/// exactly `chunk_out` raw output samples, the first `delay` of which are the filter's delay.
struct ChunkResampler {
    fft: Fft<f32>,
    chunk_in: usize,
    chunk_out: usize,
    delay: usize,
    /// Zero-padded copy of a short last chunk.
    padded: Vec<f32>,
}

impl ChunkResampler {
    /// `from` and `to` must be different and above 0.
    fn new(from: u32, to: u32) -> Result<Self, AudioError> {
        let fft = Fft::<f32>::new_custom(
            from as usize,
            to as usize,
            SUB_BLOCKS * aligned_block_len(from, to),
            SUB_BLOCKS,
            1,
            WindowFunction::BlackmanHarris2,
            FixedSync::Input,
        )
        .map_err(|_| AudioError::invalid("to", to, "a rate pair rubato supports"))?;
        let chunk_in = fft.input_frames_next();
        let chunk_out = fft.output_frames_next();
        Ok(ChunkResampler {
            delay: fft.output_delay(),
            padded: vec![0.0; chunk_in],
            fft,
            chunk_in,
            chunk_out,
        })
    }

    /// Resamples the next chunk (`input.len() <= chunk_in`, zeros after it) into `output`
    /// (`chunk_out` samples). Samples beyond ±[`RESAMPLER_MAX_MAGNITUDE`] are clipped to it
    /// and NaNs become 0, so that rubato never overflows (decoded files never hold such
    /// values, and [`resample`] refuses them).
    fn process(&mut self, input: &[f32], output: &mut [f32]) {
        let safe = input.iter().all(|x| x.abs() <= RESAMPLER_MAX_MAGNITUDE);
        let input = if input.len() < self.chunk_in || !safe {
            self.padded[..input.len()].copy_from_slice(input);
            self.padded[input.len()..].fill(0.0);
            if !safe {
                for x in &mut self.padded[..input.len()] {
                    *x = if x.is_nan() {
                        0.0
                    } else {
                        x.clamp(-RESAMPLER_MAX_MAGNITUDE, RESAMPLER_MAX_MAGNITUDE)
                    };
                }
            }
            &self.padded[..]
        } else {
            input
        };
        // The adapters and rubato only fail on length mismatches, which the sizes rule out.
        let input = InterleavedSlice::new(input, 1, self.chunk_in).expect("a whole chunk");
        let mut output =
            InterleavedSlice::new_mut(output, 1, self.chunk_out).expect("a whole output chunk");
        self.fft
            .process_into_buffer(&input, &mut output, None)
            .expect("buffers sized by the resampler's own chunk sizes");
    }

    /// Output chunks that hold the delay and `expected` samples.
    fn chunks_for(&self, expected: usize) -> usize {
        (self.delay + expected).div_ceil(self.chunk_out)
    }
}

/// Converts a mono stream from one sample rate to another, chunk by chunk.
pub struct StreamResampler {
    /// `None` when the rates are equal: samples pass through.
    resampler: Option<ChunkResampler>,
    /// Input that does not fill a chunk yet.
    pending: Vec<f32>,
    /// Raw output not yet taken, the resampler's delay included until it is dropped.
    raw: Vec<f32>,
    /// Samples of the resampler's delay still at the front of `raw`.
    delay_left: usize,
    /// Raw samples made so far (delay included, taken ones too).
    produced: usize,
    /// Output samples handed out by [`StreamResampler::take_output`].
    taken: usize,
    input_frames: u64,
    from: u32,
    to: u32,
}

impl StreamResampler {
    /// Prepares a resampler from `from` Hz to `to` Hz. Pushed samples beyond ±1e15 are
    /// clipped (NaNs become 0) before they reach the FFTs, which would overflow.
    ///
    /// # Errors
    /// [`AudioError::InvalidParameter`] if a rate is outside
    /// [`MIN_SAMPLE_RATE`](crate::MIN_SAMPLE_RATE)..=[`MAX_SAMPLE_RATE`](crate::MAX_SAMPLE_RATE).
    pub fn new(from: u32, to: u32) -> Result<Self, AudioError> {
        check_rates(from, to)?;
        let resampler = if from == to {
            None
        } else {
            Some(ChunkResampler::new(from, to)?)
        };
        Ok(StreamResampler {
            delay_left: resampler.as_ref().map_or(0, |r| r.delay),
            resampler,
            pending: Vec::new(),
            raw: Vec::new(),
            produced: 0,
            taken: 0,
            input_frames: 0,
            from,
            to,
        })
    }

    /// Feeds the next input samples.
    pub fn push(&mut self, mut input: &[f32]) {
        self.input_frames += input.len() as u64;
        let Some(resampler) = self.resampler.as_mut() else {
            self.raw.extend_from_slice(input);
            self.produced += input.len();
            return;
        };
        if !self.pending.is_empty() {
            let take = (resampler.chunk_in - self.pending.len()).min(input.len());
            self.pending.extend_from_slice(&input[..take]);
            input = &input[take..];
            if self.pending.len() < resampler.chunk_in {
                return;
            }
            Self::append_chunk(resampler, &self.pending, &mut self.raw);
            self.produced += resampler.chunk_out;
            self.pending.clear();
        }
        let mut chunks = input.chunks_exact(resampler.chunk_in);
        for chunk in &mut chunks {
            Self::append_chunk(resampler, chunk, &mut self.raw);
            self.produced += resampler.chunk_out;
        }
        self.pending.extend_from_slice(chunks.remainder());
    }

    /// Flushes the filter and returns the output not yet taken: all of it is `ceil(n * to /
    /// from)` samples.
    pub fn finish(mut self) -> Vec<f32> {
        let expected = output_len(self.input_frames, self.from, self.to);
        if let Some(resampler) = self.resampler.as_mut() {
            // The last partial chunk, then silence until the delayed tail is out.
            let chunks = resampler.chunks_for(expected);
            while self.produced < chunks * resampler.chunk_out {
                Self::append_chunk(resampler, &self.pending, &mut self.raw);
                self.produced += resampler.chunk_out;
                self.pending.clear();
            }
        }
        let skip = self.delay_left.min(self.raw.len());
        self.raw.drain(..skip);
        self.raw.truncate(expected.saturating_sub(self.taken));
        self.raw
    }

    /// Output samples produced so far and not taken (after delay compensation).
    pub fn output(&self) -> &[f32] {
        &self.raw[self.delay_left.min(self.raw.len())..]
    }

    /// Hands out the output produced so far and forgets it, so that a long stream is
    /// resampled in bounded memory; [`StreamResampler::finish`] then returns the rest.
    pub fn take_output(&mut self) -> Vec<f32> {
        let skip = self.delay_left.min(self.raw.len());
        self.delay_left -= skip;
        let output = self.raw.split_off(skip);
        self.raw.clear();
        self.taken += output.len();
        output
    }

    fn append_chunk(resampler: &mut ChunkResampler, chunk: &[f32], raw: &mut Vec<f32>) {
        let start = raw.len();
        raw.resize(start + resampler.chunk_out, 0.0);
        resampler.process(chunk, &mut raw[start..]);
    }
}

/// Mono input that can be read from any frame, so that parts of it can be resampled on
/// separate threads: a slice in memory, or a file with fixed-size frames.
pub(crate) trait MonoSource: Sync {
    /// Number of mono frames.
    fn frames(&self) -> u64;

    /// A reader of consecutive frames, positioned at `frame` (`<= frames()`).
    fn reader_at(&self, frame: u64) -> Result<impl MonoReader + '_, AudioError>;
}

/// Consecutive frames of a [`MonoSource`].
pub(crate) trait MonoReader {
    /// Fills `out` with the next `out.len()` frames (which the source holds).
    fn read(&mut self, out: &mut [f32]) -> Result<(), AudioError>;
}

impl MonoSource for [f32] {
    fn frames(&self) -> u64 {
        self.len() as u64
    }

    fn reader_at(&self, frame: u64) -> Result<impl MonoReader + '_, AudioError> {
        Ok(&self[frame as usize..])
    }
}

/// A slice reads from its front, which moves forward.
impl MonoReader for &[f32] {
    fn read(&mut self, out: &mut [f32]) -> Result<(), AudioError> {
        let (now, later) = self.split_at(out.len());
        out.copy_from_slice(now);
        *self = later;
        Ok(())
    }
}

/// A resampled signal inside the resampler's raw output (which starts with its delay), so
/// that a caller who only reads it need not move 4 bytes per sample to drop the delay.
pub(crate) struct Resampled {
    raw: Vec<f32>,
    start: usize,
    len: usize,
}

impl Resampled {
    /// The signal.
    pub(crate) fn samples(&self) -> &[f32] {
        &self.raw[self.start..self.start + self.len]
    }

    /// The signal, owned.
    pub(crate) fn into_vec(mut self) -> Vec<f32> {
        self.raw.drain(..self.start);
        self.raw.truncate(self.len);
        self.raw
    }
}

/// Resamples all of `source` from `from` Hz to `to` Hz, in parts on separate threads when it
/// is long: the same samples as [`StreamResampler`].
pub(crate) fn resample_source<S: MonoSource + ?Sized>(
    source: &S,
    from: u32,
    to: u32,
) -> Result<Resampled, AudioError> {
    check_rates(from, to)?;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    resample_in_parts(source, from, to, threads.min(MAX_PARTS))
}

/// [`resample_source`] in at most `max_parts` parts (each at least [`MIN_CHUNKS_PER_PART`]
/// chunks long).
fn resample_in_parts<S: MonoSource + ?Sized>(
    source: &S,
    from: u32,
    to: u32,
    max_parts: usize,
) -> Result<Resampled, AudioError> {
    let frames = source.frames();
    if from == to {
        let mut samples = vec![0.0; frames as usize];
        source.reader_at(0)?.read(&mut samples)?;
        return Ok(Resampled {
            len: samples.len(),
            raw: samples,
            start: 0,
        });
    }
    let expected = output_len(frames, from, to);
    let mut first = ChunkResampler::new(from, to)?;
    let (chunk_out, delay) = (first.chunk_out, first.delay);
    let chunks = first.chunks_for(expected);
    let parts = (chunks / MIN_CHUNKS_PER_PART).clamp(1, max_parts.max(1));
    let chunks_per_part = chunks.div_ceil(parts);
    let mut raw = vec![0.0f32; chunks * chunk_out];
    std::thread::scope(|scope| {
        let mut outputs = raw.chunks_mut(chunks_per_part * chunk_out);
        let head = outputs.next().expect("at least one chunk");
        let others: Vec<_> = outputs
            .enumerate()
            .map(|(index, output)| {
                let first_chunk = (index + 1) * chunks_per_part;
                scope.spawn(move || {
                    let mut resampler = ChunkResampler::new(from, to)?;
                    resample_part(source, &mut resampler, first_chunk, output)
                })
            })
            .collect();
        let mut result = resample_part(source, &mut first, 0, head);
        for part in others {
            let part_result = part
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            // The error of the earliest part is the one a single pass would have met.
            result = result.and(part_result);
        }
        result
    })?;
    Ok(Resampled {
        raw,
        start: delay,
        len: expected,
    })
}

/// Raw output chunks `first_chunk..` of `source` into `output` (whole chunks), starting the
/// fresh `resampler` one chunk early so that its filter holds what a single pass would.
fn resample_part<S: MonoSource + ?Sized>(
    source: &S,
    resampler: &mut ChunkResampler,
    first_chunk: usize,
    output: &mut [f32],
) -> Result<(), AudioError> {
    let (chunk_in, chunk_out) = (resampler.chunk_in, resampler.chunk_out);
    let frames = source.frames();
    let warm_up = first_chunk.saturating_sub(1);
    let start_of = |chunk: usize| (chunk as u64 * chunk_in as u64).min(frames);
    let mut reader = source.reader_at(start_of(warm_up))?;
    let mut input = vec![0.0f32; chunk_in];
    let mut discarded = vec![0.0f32; chunk_out];
    let last_chunk = first_chunk + output.len() / chunk_out;
    for chunk in warm_up..last_chunk {
        let valid = (start_of(chunk + 1) - start_of(chunk)) as usize;
        reader.read(&mut input[..valid])?;
        let target = if chunk < first_chunk {
            &mut discarded[..]
        } else {
            &mut output[(chunk - first_chunk) * chunk_out..][..chunk_out]
        };
        resampler.process(&input[..valid], target);
    }
    Ok(())
}

/// Resamples a whole mono signal from `from` Hz to `to` Hz (see [`StreamResampler`]); a long
/// signal is resampled in parts on separate threads, with the same result.
///
/// # Errors
/// [`AudioError::InvalidParameter`] if a rate is outside
/// [`MIN_SAMPLE_RATE`](crate::MIN_SAMPLE_RATE)..=[`MAX_SAMPLE_RATE`](crate::MAX_SAMPLE_RATE),
/// or (`samples`) if a sample is NaN, infinite or beyond ±1e15 (the FFTs would overflow).
///
/// # Example
/// ```
/// use audio_features::resample;
/// let one_second = vec![0.25f32; 44_100];
/// let resampled = resample(&one_second, 44_100, 16_000)?;
/// assert_eq!(resampled.len(), 16_000);
/// // A constant passes the low-pass filter unchanged (away from the abrupt edges).
/// assert!((resampled[8_000] - 0.25).abs() < 1e-4);
/// # Ok::<(), audio_features::AudioError>(())
/// ```
pub fn resample(samples: &[f32], from: u32, to: u32) -> Result<Vec<f32>, AudioError> {
    check_rates(from, to)?;
    if let Some(index) = samples
        .iter()
        .position(|x| x.is_nan() || x.abs() > RESAMPLER_MAX_MAGNITUDE)
    {
        return Err(AudioError::invalid(
            "samples",
            format!("sample {index} = {}", samples[index]),
            "finite samples within ±1e15",
        ));
    }
    resample_source(samples, from, to).map(Resampled::into_vec)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A test signal with energy across the band: a chirp plus a little deterministic noise.
    fn chirp(len: usize, rate: f64) -> Vec<f32> {
        let mut state = 12_345u32;
        (0..len)
            .map(|n| {
                let t = n as f64 / rate;
                state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                let noise = f64::from(state >> 8) / f64::from(1u32 << 24) - 0.5;
                (0.5 * (2.0 * std::f64::consts::PI * (100.0 + 400.0 * t) * t).sin() + 0.1 * noise)
                    as f32
            })
            .collect()
    }

    #[test]
    fn parts_give_the_samples_of_one_streamed_pass() {
        // 40 s at 44.1 kHz: 500 chunks, so up to 7 parts of at least 64 chunks.
        let signal = chirp(44_100 * 40 + 777, 44_100.0);
        let mut stream = StreamResampler::new(44_100, 16_000).unwrap();
        // Odd push sizes, so chunk boundaries fall inside pushes.
        for piece in signal.chunks(1_000 + 153) {
            stream.push(piece);
        }
        let streamed = stream.finish();
        assert_eq!(streamed.len(), (signal.len() * 16_000).div_ceil(44_100));
        for parts in [1, 2, 3, 7] {
            let joined = resample_in_parts(&signal[..], 44_100, 16_000, parts)
                .unwrap()
                .into_vec();
            assert_eq!(joined.len(), streamed.len(), "{parts} parts");
            let worst = joined
                .iter()
                .zip(&streamed)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max);
            assert!(worst <= 1e-6, "{parts} parts: max difference {worst}");
        }
    }

    #[test]
    fn output_taken_as_it_comes_is_the_output_of_one_pass() {
        let signal = chirp(44_100 * 3 + 123, 44_100.0);
        for to in [16_000, 22_050, 44_100] {
            let mut whole = StreamResampler::new(44_100, to).unwrap();
            whole.push(&signal);
            let whole = whole.finish();
            let mut stream = StreamResampler::new(44_100, to).unwrap();
            let mut taken = Vec::new();
            for piece in signal.chunks(5_000) {
                stream.push(piece);
                taken.extend(stream.take_output());
                // Nothing handed out stays held.
                assert!(stream.output().is_empty());
            }
            taken.extend(stream.finish());
            assert_eq!(taken, whole, "to {to} Hz");
        }
    }

    #[test]
    fn parts_are_used_only_for_long_signals() {
        // Shorter than two parts' worth of chunks: one part, same as a stream.
        let signal = chirp(10_000, 44_100.0);
        let mut stream = StreamResampler::new(44_100, 16_000).unwrap();
        stream.push(&signal);
        assert_eq!(
            resample_in_parts(&signal[..], 44_100, 16_000, 4)
                .unwrap()
                .into_vec(),
            stream.finish()
        );
    }
}

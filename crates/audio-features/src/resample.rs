//! Band-limited sample-rate conversion of a mono stream (rubato's synchronous FFT resampler).
//!
//! The output has librosa's length, `ceil(n * to / from)`, and is aligned with the input
//! (the resampler's delay is removed), so it can be compared sample by sample with
//! `librosa.resample(y, orig_sr=from, target_sr=to)` (soxr "HQ").

use crate::error::AudioError;
use rubato::audioadapter_buffers::direct::InterleavedSlice;
use rubato::{Fft, FixedSync, Indexing, Resampler, WindowFunction};

/// Input block the FFT resampler works on, in seconds. Longer blocks give a steeper
/// anti-aliasing filter (closer to soxr HQ's) at a slightly higher cost per sample.
const BLOCK_SECONDS: f64 = 0.02;

/// Blocks per processing chunk (rubato's "sub chunks").
const SUB_BLOCKS: usize = 4;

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

/// Converts a mono stream from one sample rate to another, chunk by chunk.
pub struct StreamResampler {
    /// `None` when the rates are equal: samples pass through.
    resampler: Option<Fft<f32>>,
    pending: Vec<f32>,
    output: Vec<f32>,
    scratch: Vec<f32>,
    delay_to_skip: usize,
    input_frames: u64,
    from: u32,
    to: u32,
}

impl StreamResampler {
    /// Prepares a resampler from `from` Hz to `to` Hz.
    ///
    /// # Errors
    /// [`AudioError::InvalidParameter`] if a rate is 0.
    pub fn new(from: u32, to: u32) -> Result<Self, AudioError> {
        if from == 0 {
            return Err(AudioError::invalid("from", from, "a sample rate > 0 Hz"));
        }
        if to == 0 {
            return Err(AudioError::invalid("to", to, "a sample rate > 0 Hz"));
        }
        let resampler = if from == to {
            None
        } else {
            let resampler = Fft::<f32>::new_custom(
                from as usize,
                to as usize,
                SUB_BLOCKS * aligned_block_len(from, to),
                SUB_BLOCKS,
                1,
                WindowFunction::BlackmanHarris2,
                FixedSync::Input,
            )
            .map_err(|_| AudioError::invalid("to", to, "a rate pair rubato supports"))?;
            Some(resampler)
        };
        let delay_to_skip = resampler.as_ref().map_or(0, |r| r.output_delay());
        let scratch_len = resampler.as_ref().map_or(0, |r| r.output_frames_max());
        Ok(StreamResampler {
            resampler,
            pending: Vec::new(),
            output: Vec::new(),
            scratch: vec![0.0; scratch_len],
            delay_to_skip,
            input_frames: 0,
            from,
            to,
        })
    }

    /// Feeds the next input samples.
    pub fn push(&mut self, input: &[f32]) {
        self.input_frames += input.len() as u64;
        let Some(resampler) = self.resampler.as_mut() else {
            self.output.extend_from_slice(input);
            return;
        };
        self.pending.extend_from_slice(input);
        let mut consumed = 0;
        while self.pending.len() - consumed >= resampler.input_frames_next() {
            let needed = resampler.input_frames_next();
            let chunk = &self.pending[consumed..consumed + needed];
            consumed += needed;
            Self::run(
                resampler,
                chunk,
                None,
                &mut self.scratch,
                &mut self.output,
                &mut self.delay_to_skip,
            );
        }
        self.pending.drain(..consumed);
    }

    /// Flushes the filter and returns the whole output: `ceil(n * to / from)` samples.
    pub fn finish(mut self) -> Vec<f32> {
        let expected = self.expected_len();
        if let Some(resampler) = self.resampler.as_mut() {
            let mut pending = std::mem::take(&mut self.pending);
            // The last partial block, then silence until the delayed tail is out.
            while self.output.len() < expected {
                let needed = resampler.input_frames_next();
                let valid = pending.len().min(needed);
                pending.resize(needed, 0.0);
                Self::run(
                    resampler,
                    &pending,
                    Some(valid),
                    &mut self.scratch,
                    &mut self.output,
                    &mut self.delay_to_skip,
                );
                pending.clear();
            }
        }
        self.output.truncate(expected);
        self.output
    }

    /// Output samples produced so far (after delay compensation).
    pub fn output(&self) -> &[f32] {
        &self.output
    }

    fn expected_len(&self) -> usize {
        (self.input_frames * u64::from(self.to)).div_ceil(u64::from(self.from)) as usize
    }

    fn run(
        resampler: &mut Fft<f32>,
        chunk: &[f32],
        valid: Option<usize>,
        scratch: &mut [f32],
        output: &mut Vec<f32>,
        delay_to_skip: &mut usize,
    ) {
        let frames_out = resampler.output_frames_next();
        // The adapters only fail on a length mismatch, which the sizes above rule out.
        let input = InterleavedSlice::new(chunk, 1, chunk.len()).expect("input sized to chunk");
        let mut out = InterleavedSlice::new_mut(&mut scratch[..frames_out], 1, frames_out)
            .expect("output sized to output_frames_next");
        let indexing = valid.map(|frames| Indexing::new().partial_len(frames));
        let (_, produced) = resampler
            .process_into_buffer(&input, &mut out, indexing.as_ref())
            .expect("buffers sized by the resampler's own input/output_frames_next");
        let skip = (*delay_to_skip).min(produced);
        *delay_to_skip -= skip;
        output.extend_from_slice(&scratch[skip..produced]);
    }
}

/// Resamples a whole mono signal from `from` Hz to `to` Hz (see [`StreamResampler`]).
///
/// # Errors
/// [`AudioError::InvalidParameter`] if a rate is 0.
pub fn resample(samples: &[f32], from: u32, to: u32) -> Result<Vec<f32>, AudioError> {
    let mut resampler = StreamResampler::new(from, to)?;
    resampler.push(samples);
    Ok(resampler.finish())
}

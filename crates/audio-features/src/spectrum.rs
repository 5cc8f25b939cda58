//! Short-time Fourier transforms in librosa's conventions: periodic Hann window, centred
//! frames with `n_fft / 2` zeros of padding at both ends, `1 + len / hop` frames.

use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use std::sync::Arc;

/// The periodic Hann window of `len` samples (`scipy.signal.get_window("hann", len)`).
pub fn hann_periodic(len: usize) -> Vec<f32> {
    (0..len)
        .map(|n| {
            let phase = 2.0 * std::f64::consts::PI * n as f64 / len as f64;
            (0.5 - 0.5 * phase.cos()) as f32
        })
        .collect()
}

/// A reusable windowed real FFT of one size: the plan and its buffers are made once.
pub struct StftPlan {
    window: Vec<f32>,
    fft: Arc<dyn RealToComplex<f32>>,
    input: Vec<f32>,
    spectrum: Vec<Complex<f32>>,
    scratch: Vec<Complex<f32>>,
    magnitudes: Vec<f32>,
}

impl StftPlan {
    /// Plans a Hann-windowed FFT of `n_fft` samples (`n_fft >= 1`).
    pub fn new(n_fft: usize) -> Self {
        let fft = RealFftPlanner::<f32>::new().plan_fft_forward(n_fft);
        StftPlan {
            window: hann_periodic(n_fft),
            input: fft.make_input_vec(),
            spectrum: fft.make_output_vec(),
            scratch: fft.make_scratch_vec(),
            magnitudes: vec![0.0; n_fft / 2 + 1],
            fft,
        }
    }

    /// The `n_fft / 2 + 1` complex bins of the windowed `frame` (`frame.len() == n_fft`).
    pub fn spectrum(&mut self, frame: &[f32]) -> &[Complex<f32>] {
        for ((slot, &sample), &weight) in self.input.iter_mut().zip(frame).zip(&self.window) {
            *slot = sample * weight;
        }
        // Only fails on buffer-length mismatches, which the constructor rules out.
        self.fft
            .process_with_scratch(&mut self.input, &mut self.spectrum, &mut self.scratch)
            .expect("buffers made by the plan itself");
        &self.spectrum
    }

    /// The magnitudes `|X|` of [`StftPlan::spectrum`].
    pub fn magnitudes(&mut self, frame: &[f32]) -> &[f32] {
        self.spectrum(frame);
        // sqrt(re² + im²) rather than `Complex::norm` (hypot): the values are far from
        // overflow, and hypot's careful scaling costs more than the FFT itself.
        for (magnitude, bin) in self.magnitudes.iter_mut().zip(&self.spectrum) {
            *magnitude = bin.norm_sqr().sqrt();
        }
        &self.magnitudes
    }
}

/// A complex spectrogram, frame-major: bin `k` of frame `t` at `data[t * bins + k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrogram {
    /// Frequency bins per frame, `n_fft / 2 + 1`.
    pub bins: usize,
    /// Number of frames.
    pub frames: usize,
    /// `frames * bins` complex values.
    pub data: Vec<Complex<f32>>,
}

impl Spectrogram {
    /// The bins of frame `t`.
    pub fn frame(&self, t: usize) -> &[Complex<f32>] {
        &self.data[t * self.bins..(t + 1) * self.bins]
    }
}

/// `librosa.stft(signal, n_fft=n_fft, hop_length=hop)` with its defaults (periodic Hann,
/// `center=True`, zero padding): `1 + len / hop` frames.
pub fn stft(signal: &[f32], n_fft: usize, hop: usize) -> Spectrogram {
    let pad = n_fft / 2;
    let mut padded = vec![0.0f32; signal.len() + 2 * pad];
    padded[pad..pad + signal.len()].copy_from_slice(signal);
    let frames = 1 + signal.len() / hop;
    // A frame may reach past the padded signal when n_fft is odd or hop does not divide it.
    padded.resize(((frames - 1) * hop + n_fft).max(padded.len()), 0.0);
    let bins = n_fft / 2 + 1;
    let mut plan = StftPlan::new(n_fft);
    let mut data = Vec::with_capacity(frames * bins);
    for t in 0..frames {
        data.extend_from_slice(plan.spectrum(&padded[t * hop..t * hop + n_fft]));
    }
    Spectrogram { bins, frames, data }
}

/// `librosa.istft(spectrogram, hop_length=hop, n_fft=n_fft, length=length)`: windowed
/// overlap-add divided by the summed squared window, centred frames trimmed away.
pub fn istft(spectrogram: &Spectrogram, n_fft: usize, hop: usize, length: usize) -> Vec<f32> {
    let pad = n_fft / 2;
    let window = hann_periodic(n_fft);
    let ifft: Arc<dyn ComplexToReal<f32>> = RealFftPlanner::<f32>::new().plan_fft_inverse(n_fft);
    let mut spectrum = ifft.make_input_vec();
    let mut frame = ifft.make_output_vec();
    let mut scratch = ifft.make_scratch_vec();
    let total = length + 2 * pad;
    // Only frames that reach into the requested length matter (librosa trims the same way).
    let frames = spectrogram.frames.min(total.div_ceil(hop));
    let mut sum = vec![0.0f64; (frames.saturating_sub(1)) * hop + n_fft];
    let mut weight = vec![0.0f64; sum.len()];
    let scale = 1.0 / n_fft as f32;
    for t in 0..frames {
        spectrum.copy_from_slice(spectrogram.frame(t));
        // numpy's irfft ignores the imaginary parts of the DC and Nyquist bins.
        spectrum[0].im = 0.0;
        if n_fft.is_multiple_of(2) {
            let last = spectrum.len() - 1;
            spectrum[last].im = 0.0;
        }
        ifft.process_with_scratch(&mut spectrum, &mut frame, &mut scratch)
            .expect("buffers made by the plan itself");
        let offset = t * hop;
        for (n, (&sample, &w)) in frame.iter().zip(&window).enumerate() {
            sum[offset + n] += f64::from(sample * scale * w);
            weight[offset + n] += f64::from(w * w);
        }
    }
    (0..length)
        .map(|n| {
            let index = n + pad;
            match (sum.get(index), weight.get(index)) {
                (Some(&s), Some(&w)) if w > f64::from(f32::MIN_POSITIVE) => (s / w) as f32,
                (Some(&s), _) => s as f32,
                _ => 0.0,
            }
        })
        .collect()
}

//! The one spectral pass of the rhythm analysis: per STFT frame (about 43 a second), what the
//! beat, bar and music-description steps need, and nothing more, so that a song of hours fits
//! in a few tens of megabytes and can be analysed while it is decoded.
//!
//! Per frame: the spectral flux (the positive rise of log mel-band power) in three registers
//! (low: kick and bass, mid: snare body, chords, voice; high: hi-hats, snare noise), its mean
//! over all bands, the bass energy, a 12-bin chroma and [`TIMBRE_BANDS`] log band
//! powers.

use crate::onset::mel_filters;
use crate::spectrum::StftPlan;

/// Log-spaced bands of [`FrameFeatures::timbre`], from [`TIMBRE_LOWEST_HZ`] to
/// [`TIMBRE_HIGHEST_HZ`].
pub const TIMBRE_BANDS: usize = 8;
/// Lower edge of the lowest timbre band, Hz.
pub const TIMBRE_LOWEST_HZ: f64 = 40.0;
/// Upper edge of the highest timbre band, Hz.
pub const TIMBRE_HIGHEST_HZ: f64 = 8000.0;

/// Mel bands of the flux (librosa's onset default).
const MELS: usize = 128;
/// Upper edges of the low and mid flux registers, Hz.
const LOW_HZ: f64 = 200.0;
const MID_HZ: f64 = 3000.0;
/// Upper edge of the bass energy, Hz.
const BASS_HZ: f64 = 150.0;
/// Range of the chroma analysis: an FFT of 2048 points at 22 kHz resolves pitch classes from
/// about 130 Hz (C3) on.
const CHROMA_HZ: (f64, f64) = (130.0, 2100.0);
/// Floor of the bass energy in dB (of the power of a Hann-windowed FFT of samples in `[-1, 1]`,
/// about 84 dB under a full-scale sine).
const FLOOR_DB: f32 = -30.0;
/// Compression of the mel powers before the flux: `ln(1 + COMPRESSION * power / reference)`,
/// the reference the power of a sine at the song's peak amplitude so far. Logarithmic for loud
/// sounds (a rise is a ratio, whatever the level) and linear for quiet ones, so that the
/// faint low end of a hi-hat, 60 dB under the kick, is no kick (in dB it rises as much).
const COMPRESSION: f32 = 1e5;
/// Range of [`FrameFeatures::mean_db`] under the peak reference, dB (librosa's `top_db`).
const TOP_DB: f32 = 80.0;

/// Frames per second of the analysis at `sample_rate`: the hop is 512 samples at 22 050 Hz,
/// scaled with the rate (so the analysis sees the same time resolution at any rate).
pub fn hop_for(sample_rate: u32) -> usize {
    ((f64::from(sample_rate) * 512.0 / 22_050.0).round() as usize).max(1)
}

/// What the rhythm analysis keeps of every frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FrameFeatures {
    /// Frames per second.
    pub frame_rate: f64,
    /// Spectral flux of the low register (mel bands under 200 Hz): the mean positive rise of
    /// the compressed band powers.
    pub low: Vec<f32>,
    /// Spectral flux of 200 Hz to 3 kHz.
    pub mid: Vec<f32>,
    /// Spectral flux above 3 kHz.
    pub high: Vec<f32>,
    /// Mean flux over all mel bands, of the compressed powers.
    pub mean: Vec<f32>,
    /// Mean flux over all mel bands in dB, the powers floored 80 dB under the song's peak so
    /// far: librosa's `onset_strength`, a measure of how much starts that does not depend on
    /// how loud the passage is (a quiet intro's onsets count like a loud chorus's).
    pub mean_db: Vec<f32>,
    /// Power under 150 Hz, dB (floored like the mel bands).
    pub bass: Vec<f32>,
    /// Pitch-class magnitudes, C first.
    pub chroma: Vec<[f32; 12]>,
    /// Natural log of the power in each timbre band.
    pub timbre: Vec<[f32; TIMBRE_BANDS]>,
}

impl FrameFeatures {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.low.len()
    }

    /// Whether there is no frame.
    pub fn is_empty(&self) -> bool {
        self.low.is_empty()
    }

    /// The time of frame `t`, seconds (frames are centred on `t * hop`).
    pub fn time(&self, t: usize) -> f64 {
        t as f64 / self.frame_rate
    }

    /// The frame nearest to `seconds` (clamped to the frames there are).
    pub fn frame_at(&self, seconds: f64) -> usize {
        ((seconds.max(0.0) * self.frame_rate).round() as usize).min(self.len().saturating_sub(1))
    }

    /// Bytes held, for the memory bound of long songs.
    pub fn heap_bytes(&self) -> usize {
        self.len() * (6 * 4 + 12 * 4 + TIMBRE_BANDS * 4)
    }

    /// Appends frame `t` of `other` (of the same frame rate) after these.
    pub(crate) fn push_frame_of(&mut self, other: &FrameFeatures, t: usize) {
        self.low.push(other.low[t]);
        self.mid.push(other.mid[t]);
        self.high.push(other.high[t]);
        self.mean.push(other.mean[t]);
        self.mean_db.push(other.mean_db[t]);
        self.bass.push(other.bass[t]);
        self.chroma.push(other.chroma[t]);
        self.timbre.push(other.timbre[t]);
    }

    /// Drops the first `n` frames (all of them when there are fewer).
    pub(crate) fn drop_front(&mut self, n: usize) {
        let n = n.min(self.len());
        self.low.drain(..n);
        self.mid.drain(..n);
        self.high.drain(..n);
        self.mean.drain(..n);
        self.mean_db.drain(..n);
        self.bass.drain(..n);
        self.chroma.drain(..n);
        self.timbre.drain(..n);
    }

    /// The three register fluxes of the last `n` frames (all when there are fewer), the other
    /// features left empty: what [`super::beats::onset_function`] reads.
    pub(crate) fn registers_tail(&self, n: usize) -> FrameFeatures {
        let from = self.len().saturating_sub(n);
        FrameFeatures {
            frame_rate: self.frame_rate,
            low: self.low[from..].to_vec(),
            mid: self.mid[from..].to_vec(),
            high: self.high[from..].to_vec(),
            ..FrameFeatures::default()
        }
    }
}

/// Turns samples, given in any number of chunks, into [`FrameFeatures`]: centred frames of
/// `4 * hop` samples (`1 + len / hop` of them, as librosa counts).
pub struct FrameAnalyser {
    sample_rate: u32,
    hop: usize,
    n_fft: usize,
    plan: StftPlan,
    filters: Vec<(usize, Vec<f32>)>,
    low_bands: usize,
    mid_bands: usize,
    bass_bins: (usize, usize),
    chroma_bins: Vec<(usize, usize)>,
    timbre_edges: Vec<usize>,
    /// Samples not yet fully used: the next frame starts at `pending[0]`.
    pending: Vec<f32>,
    /// Samples of the song before `pending`'s end (those before the first frame included).
    samples_seen: usize,
    /// Frames handed out by [`FrameAnalyser::take_frames`] (no longer in `features`).
    taken: usize,
    /// The index of the first frame this analyser makes (0 but for a part of a song).
    first_frame: usize,
    previous_mel: Option<Vec<f32>>,
    compressed: Vec<f32>,
    previous_db: Vec<f32>,
    db: Vec<f32>,
    /// The largest sample magnitude so far.
    peak: f32,
    power: Vec<f32>,
    rises: Vec<f32>,
    features: FrameFeatures,
}

impl FrameAnalyser {
    /// An analyser for mono samples at `sample_rate` Hz (at least 1).
    pub fn new(sample_rate: u32) -> FrameAnalyser {
        let sample_rate = sample_rate.max(1);
        let hop = hop_for(sample_rate);
        let n_fft = 4 * hop;
        let bins = n_fft / 2 + 1;
        let bin_hz = f64::from(sample_rate) / n_fft as f64;
        let bin_of = |hz: f64| ((hz / bin_hz).round() as usize).min(bins - 1);
        let filters = mel_filters(sample_rate, n_fft, MELS)
            .into_iter()
            .map(|filter| (filter.first_bin, filter.weights))
            .collect::<Vec<_>>();
        // A mel band's register is that of its peak.
        let centre_hz = |band: &(usize, Vec<f32>)| -> f64 {
            let peak = band
                .1
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map_or(0, |(k, _)| k);
            (band.0 + peak) as f64 * bin_hz
        };
        let low_bands = filters.iter().take_while(|b| centre_hz(b) < LOW_HZ).count();
        let mid_bands = filters.iter().take_while(|b| centre_hz(b) < MID_HZ).count() - low_bands;
        let chroma_bins = (bin_of(CHROMA_HZ.0).max(1)..=bin_of(CHROMA_HZ.1))
            .map(|k| {
                // MIDI pitch 69 is A4 = 440 Hz; pitch class 0 is C.
                let midi = (69.0 + 12.0 * (k as f64 * bin_hz / 440.0).log2()).round() as i64;
                (k, midi.rem_euclid(12) as usize)
            })
            .collect();
        let ratio = (TIMBRE_HIGHEST_HZ / TIMBRE_LOWEST_HZ).powf(1.0 / TIMBRE_BANDS as f64);
        let timbre_edges = (0..=TIMBRE_BANDS)
            .map(|b| {
                ((TIMBRE_LOWEST_HZ * ratio.powi(b as i32)) / bin_hz)
                    .round()
                    .clamp(1.0, bins as f64) as usize
            })
            .collect();
        FrameAnalyser {
            sample_rate,
            hop,
            n_fft,
            plan: StftPlan::new(n_fft),
            filters,
            low_bands,
            mid_bands,
            bass_bins: (
                bin_of(30.0).max(1),
                bin_of(BASS_HZ).max(bin_of(30.0).max(1) + 1),
            ),
            chroma_bins,
            timbre_edges,
            // Centred frames: the first one is centred on sample 0.
            pending: vec![0.0; n_fft / 2],
            samples_seen: 0,
            taken: 0,
            first_frame: 0,
            previous_mel: None,
            compressed: vec![0.0; MELS],
            previous_db: vec![0.0; MELS],
            db: vec![0.0; MELS],
            peak: 0.0,
            power: vec![0.0; bins],
            rises: vec![0.0; MELS],
            features: FrameFeatures {
                frame_rate: f64::from(sample_rate) / hop as f64,
                ..FrameFeatures::default()
            },
        }
    }

    /// The hop between frames, samples.
    pub fn hop(&self) -> usize {
        self.hop
    }

    /// The rate it was made for, Hz.
    pub fn sample_rate(&self) -> u32 {
        self.sample_rate
    }

    /// Frames analysed so far (those taken by [`FrameAnalyser::take_frames`] included).
    pub fn frames(&self) -> usize {
        self.taken + self.features.len()
    }

    /// The frames analysed since the last call (all so far at the first): for a live analysis,
    /// which keeps only the recent ones, so that the analyser's memory stays flat however long
    /// the song. [`FrameAnalyser::finish`] then gives only the frames not taken.
    pub fn take_frames(&mut self) -> FrameFeatures {
        let empty = FrameFeatures {
            frame_rate: self.features.frame_rate,
            ..FrameFeatures::default()
        };
        let frames = std::mem::replace(&mut self.features, empty);
        self.taken += frames.len();
        frames
    }

    /// Takes the next samples of the song.
    pub fn push(&mut self, samples: &[f32]) {
        self.samples_seen += samples.len();
        self.pending.extend_from_slice(samples);
        let pending = std::mem::take(&mut self.pending);
        let mut start = 0;
        while start + self.n_fft <= pending.len() {
            self.analyse_frame(&pending[start..start + self.n_fft]);
            start += self.hop;
        }
        self.pending = pending;
        self.pending.drain(..start);
    }

    /// The features of the whole song: the frames that reach past its end are analysed with
    /// zeros after it, up to `1 + len / hop` frames.
    pub fn finish(mut self) -> FrameFeatures {
        let total = (1 + self.samples_seen / self.hop).saturating_sub(self.first_frame);
        while self.taken + self.features.len() < total {
            let need = self.n_fft.saturating_sub(self.pending.len());
            self.pending.extend(std::iter::repeat_n(0.0, need));
            let pending = std::mem::take(&mut self.pending);
            self.analyse_frame(&pending[..self.n_fft]);
            self.pending = pending;
            self.pending.drain(..self.hop.min(self.pending.len()));
        }
        self.features
    }

    fn analyse_frame(&mut self, frame: &[f32]) {
        // The reference of the compression: the loudest sample so far (frame by frame, so that
        // the result does not depend on how the samples were cut into chunks).
        self.peak = frame.iter().fold(self.peak, |m, s| m.max(s.abs()));
        for (p, bin) in self.power.iter_mut().zip(self.plan.spectrum(frame)) {
            *p = bin.norm_sqr();
        }
        let power = &self.power;
        // A sine of the peak amplitude has a Hann-windowed FFT peak of peak * n_fft / 4.
        let reference = (self.peak.max(1e-6) * self.n_fft as f32 / 4.0).powi(2);
        let gain = COMPRESSION / reference;
        let floor_db = 10.0 * reference.log10() - TOP_DB;
        for ((compressed, db), (first, weights)) in self
            .compressed
            .iter_mut()
            .zip(self.db.iter_mut())
            .zip(&self.filters)
        {
            let energy: f32 = weights
                .iter()
                .zip(&power[*first..])
                .map(|(w, p)| w * p)
                .sum();
            *compressed = (gain * energy).ln_1p();
            *db = (10.0 * energy.max(1e-20).log10()).max(floor_db);
        }
        let (mut low, mut mid, mut high, mut mean, mut mean_db) = (0.0, 0.0, 0.0, 0.0, 0.0);
        if let Some(previous) = &self.previous_mel {
            for ((rise, &now), &before) in self.rises.iter_mut().zip(&self.compressed).zip(previous)
            {
                *rise = (now - before).max(0.0);
            }
            let (l, m) = (self.low_bands, self.low_bands + self.mid_bands);
            let mean_of = |values: &[f32]| values.iter().sum::<f32>() / values.len().max(1) as f32;
            low = mean_of(&self.rises[..l]);
            mid = mean_of(&self.rises[l..m]);
            high = mean_of(&self.rises[m..]);
            mean = mean_of(&self.rises);
            mean_db = self
                .db
                .iter()
                .zip(&self.previous_db)
                .map(|(now, before)| (now - before).max(0.0))
                .sum::<f32>()
                / MELS as f32;
        }
        self.previous_db.copy_from_slice(&self.db);
        match &mut self.previous_mel {
            Some(previous) => previous.copy_from_slice(&self.compressed),
            None => self.previous_mel = Some(self.compressed.clone()),
        }
        let bass: f32 = power[self.bass_bins.0..self.bass_bins.1].iter().sum();
        let mut chroma = [0.0f32; 12];
        for &(k, class) in &self.chroma_bins {
            chroma[class] += power[k].sqrt();
        }
        let timbre = std::array::from_fn(|b| {
            let (lo, hi) = (
                self.timbre_edges[b],
                self.timbre_edges[b + 1].max(self.timbre_edges[b] + 1),
            );
            let energy: f32 = power[lo.min(power.len())..hi.min(power.len())].iter().sum();
            (energy + 1e-8).ln()
        });
        let f = &mut self.features;
        f.low.push(low);
        f.mid.push(mid);
        f.high.push(high);
        f.mean.push(mean);
        f.mean_db.push(mean_db);
        f.bass.push((10.0 * bass.max(1e-12).log10()).max(FLOOR_DB));
        f.chroma.push(chroma);
        f.timbre.push(timbre);
    }
}

/// Songs with fewer frames than this (about 47 s) are analysed on one thread.
const PARALLEL_FRAMES: usize = 2048;

/// [`FrameAnalyser`] over all of `samples` at once, the two halves of a long song on two
/// threads (the same numbers as one pass: the second half starts one frame early, for the
/// flux, from the peak the first half leaves).
pub fn frame_features(samples: &[f32], sample_rate: u32) -> FrameFeatures {
    let mut whole = FrameAnalyser::new(sample_rate);
    let (hop, half_window) = (whole.hop, whole.n_fft / 2);
    let frames = 1 + samples.len() / hop;
    if frames < PARALLEL_FRAMES {
        whole.push(samples);
        return whole.finish();
    }
    // The first part makes frames 0..split, the second split - 1.. (the first dropped).
    let split = frames / 2;
    let first_end = ((split - 1) * hop + half_window).min(samples.len());
    let second_start = (split - 1) * hop - half_window;
    let peak_before = samples[..((split - 2) * hop + half_window).min(samples.len())]
        .iter()
        .fold(0.0f32, |m, s| m.max(s.abs()));
    let (first, second) = std::thread::scope(|scope| {
        let second = scope.spawn(|| {
            let mut part = FrameAnalyser::new(sample_rate);
            part.pending.clear();
            part.samples_seen = second_start;
            part.first_frame = split - 1;
            part.peak = peak_before;
            part.push(&samples[second_start..]);
            part.finish()
        });
        whole.push(&samples[..first_end]);
        (whole.features, second.join())
    });
    let second = match second {
        Ok(second) => second,
        Err(panic) => std::panic::resume_unwind(panic),
    };
    let mut out = first;
    out.low.extend_from_slice(&second.low[1..]);
    out.mid.extend_from_slice(&second.mid[1..]);
    out.high.extend_from_slice(&second.high[1..]);
    out.mean.extend_from_slice(&second.mean[1..]);
    out.mean_db.extend_from_slice(&second.mean_db[1..]);
    out.bass.extend_from_slice(&second.bass[1..]);
    out.chroma.extend_from_slice(&second.chroma[1..]);
    out.timbre.extend_from_slice(&second.timbre[1..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_give_the_same_frames_as_one_pass() {
        let sr = 22_050;
        let signal: Vec<f32> = (0..sr * 3)
            .map(|n| (n as f32 * 0.013).sin() * (n % 5_000) as f32 / 5_000.0)
            .collect();
        let whole = frame_features(&signal, sr);
        assert_eq!(whole.len(), 1 + signal.len() / 512);
        let mut analyser = FrameAnalyser::new(sr);
        for chunk in signal.chunks(777) {
            analyser.push(chunk);
        }
        assert_eq!(analyser.finish(), whole);
    }

    #[test]
    fn frames_taken_as_they_come_are_those_of_one_pass() {
        let sr = 22_050;
        let signal: Vec<f32> = (0..sr * 3)
            .map(|n| (n as f32 * 0.017).sin() * (n % 3_000) as f32 / 3_000.0)
            .collect();
        let whole = frame_features(&signal, sr);
        let mut analyser = FrameAnalyser::new(sr);
        let mut taken = FrameFeatures {
            frame_rate: whole.frame_rate,
            ..FrameFeatures::default()
        };
        for chunk in signal.chunks(1_000) {
            analyser.push(chunk);
            let frames = analyser.take_frames();
            for t in 0..frames.len() {
                taken.push_frame_of(&frames, t);
            }
            assert_eq!(analyser.frames(), taken.len());
        }
        // `finish` gives the frames past the end that were not taken.
        let rest = analyser.finish();
        for t in 0..rest.len() {
            taken.push_frame_of(&rest, t);
        }
        assert_eq!(taken, whole);
        let tail = taken.registers_tail(10);
        assert_eq!(tail.low, whole.low[whole.len() - 10..]);
        assert!(tail.chroma.is_empty());
        taken.drop_front(taken.len() - 5);
        assert_eq!(taken.mid, whole.mid[whole.len() - 5..]);
    }

    #[test]
    fn two_threads_give_the_frames_of_one_pass() {
        let sr = 22_050;
        // Long enough for two parts, loudest late (the second part's peak comes from the first
        // part's samples and its own).
        let signal: Vec<f32> = (0..sr * 60)
            .map(|n| {
                (n as f32 * 0.021).sin()
                    * (n as f32 / (sr * 60) as f32)
                    * ((n % 7_919) as f32 / 7_919.0)
            })
            .collect();
        let parallel = frame_features(&signal, sr);
        let mut one = FrameAnalyser::new(sr);
        one.push(&signal);
        let one = one.finish();
        assert_eq!(parallel.len(), one.len());
        assert_eq!(parallel, one);
    }

    #[test]
    fn a_click_rises_in_every_register_at_its_frame() {
        let sr = 22_050;
        let mut signal = vec![0.0f32; sr as usize * 2];
        // A broadband click at 1 s: frame 43 (1 s * 22050 / 512 = 43.07).
        signal[22_050] = 1.0;
        let features = frame_features(&signal, sr);
        let loudest = |values: &[f32]| {
            (0..values.len())
                .max_by(|&a, &b| values[a].total_cmp(&values[b]))
                .unwrap()
        };
        for register in [&features.low, &features.mid, &features.high, &features.mean] {
            let at = loudest(register);
            // The click enters the 2048-sample window two frames before its centre.
            assert!((40..=44).contains(&at), "{at}");
        }
        assert!(features.low[..30].iter().all(|&v| v == 0.0));
    }

    #[test]
    fn hop_scales_with_the_rate() {
        assert_eq!(hop_for(22_050), 512);
        assert_eq!(hop_for(44_100), 1024);
        assert_eq!(hop_for(1), 1);
    }
}

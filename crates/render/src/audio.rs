//! [`AudioClip`]: the song that plays with a picture.

use crate::error::{RenderError, Result};
use std::io::Cursor;
use std::path::Path;

/// An encoded sound file and the time in it that plays with the motion's first frame.
///
/// Either a WAV made from decoded samples (a segment that starts with the motion, so the start
/// is 0) or a whole song file as it is, played from `start_seconds` (players and ffmpeg seek).
#[derive(Debug, Clone, PartialEq)]
pub struct AudioClip {
    bytes: Vec<u8>,
    mime: &'static str,
    extension: &'static str,
    start_seconds: f64,
}

impl AudioClip {
    /// A 16-bit mono WAV of `samples` (in -1..1, clipped beyond) at `sample_rate` Hz, played
    /// from its start.
    ///
    /// ```
    /// let clip = choreo_render::AudioClip::from_samples(&[0.0; 22050], 22050)?;
    /// assert_eq!(clip.mime(), "audio/wav");
    /// assert_eq!(clip.bytes().len(), 44 + 2 * 22050);
    /// # Ok::<(), choreo_render::RenderError>(())
    /// ```
    pub fn from_samples(samples: &[f32], sample_rate: u32) -> Result<AudioClip> {
        let spec = hound::WavSpec {
            channels: 1,
            sample_rate,
            bits_per_sample: 16,
            sample_format: hound::SampleFormat::Int,
        };
        let mut bytes = Vec::with_capacity(44 + samples.len() * 2);
        {
            let mut writer = hound::WavWriter::new(Cursor::new(&mut bytes), spec)
                .map_err(RenderError::WavEncode)?;
            for &sample in samples {
                let value = (sample.clamp(-1.0, 1.0) * i16::MAX as f32).round() as i16;
                writer.write_sample(value).map_err(RenderError::WavEncode)?;
            }
            writer.finalize().map_err(RenderError::WavEncode)?;
        }
        Ok(AudioClip {
            bytes,
            mime: "audio/wav",
            extension: "wav",
            start_seconds: 0.0,
        })
    }

    /// The part of the song at `path` from `start_seconds`, lasting `duration_seconds` (or
    /// less where the song ends first), decoded to mono at `sample_rate` Hz and encoded as WAV
    /// ([`AudioClip::from_samples`]): a page then holds only the sound it plays.
    pub fn segment_of_song(
        path: &Path,
        start_seconds: f64,
        duration_seconds: f64,
        sample_rate: u32,
    ) -> Result<AudioClip> {
        if !(start_seconds.is_finite() && start_seconds >= 0.0 && duration_seconds > 0.0) {
            return Err(RenderError::Audio(format!(
                "{}: cannot cut {duration_seconds} s from {start_seconds} s, expected a start of 0 or more seconds and a positive duration",
                path.display()
            )));
        }
        let (song, _) = audio_features::load_mono(
            path,
            Some(sample_rate),
            &audio_features::DecodeOptions::default(),
        )?;
        let at = |seconds: f64| {
            ((seconds * sample_rate as f64).round() as usize).min(song.samples.len())
        };
        let (first, end) = (at(start_seconds), at(start_seconds + duration_seconds));
        if first >= end {
            return Err(RenderError::Audio(format!(
                "{}: the song lasts {:.2} s and so has nothing at {start_seconds} s",
                path.display(),
                song.duration_seconds()
            )));
        }
        AudioClip::from_samples(&song.samples[first..end], sample_rate)
    }

    /// The song file at `path` as it is, whose time `start_seconds` plays with the first frame.
    /// The format is known by the file's extension (wav, mp3, ogg, oga, opus, flac, m4a, aac).
    pub fn from_file(path: &Path, start_seconds: f64) -> Result<AudioClip> {
        if !(start_seconds.is_finite() && start_seconds >= 0.0) {
            return Err(RenderError::Audio(format!(
                "{}: the start must be a time in the song (0 or more seconds), got {start_seconds}",
                path.display()
            )));
        }
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        let (mime, extension) = match extension.as_str() {
            "wav" => ("audio/wav", "wav"),
            "mp3" => ("audio/mpeg", "mp3"),
            "ogg" | "oga" => ("audio/ogg", "ogg"),
            "opus" => ("audio/ogg", "opus"),
            "flac" => ("audio/flac", "flac"),
            "m4a" => ("audio/mp4", "m4a"),
            "aac" => ("audio/aac", "aac"),
            other => {
                return Err(RenderError::Audio(format!(
                    "{}: unknown audio format `.{other}`, expected wav, mp3, ogg, opus, flac, m4a or aac",
                    path.display()
                )));
            }
        };
        let bytes = std::fs::read(path).map_err(|source| RenderError::io(path, source))?;
        Ok(AudioClip {
            bytes,
            mime,
            extension,
            start_seconds,
        })
    }

    /// The encoded file.
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// Its MIME type, e.g. `audio/wav`.
    pub fn mime(&self) -> &'static str {
        self.mime
    }

    /// The usual file extension of its format, without the dot.
    pub fn extension(&self) -> &'static str {
        self.extension
    }

    /// Seconds into the clip that play with the motion's first frame.
    pub fn start_seconds(&self) -> f64 {
        self.start_seconds
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wav_round_trips_through_hound() {
        let samples: Vec<f32> = (0..1000).map(|i| (i as f32 / 50.0).sin() * 0.5).collect();
        let clip = AudioClip::from_samples(&samples, 8000).unwrap();
        let reader = hound::WavReader::new(Cursor::new(clip.bytes())).unwrap();
        assert_eq!(reader.spec().sample_rate, 8000);
        assert_eq!(reader.duration(), 1000);
        let back: Vec<i16> = reader.into_samples().map(|s| s.unwrap()).collect();
        assert!((back[10] as f32 / 32767.0 - samples[10]).abs() < 1e-4);
    }

    #[test]
    fn unknown_formats_and_negative_starts_are_refused() {
        let error = AudioClip::from_file(Path::new("song.xyz"), 0.0).unwrap_err();
        assert!(error.to_string().contains("song.xyz"), "{error}");
        assert!(AudioClip::from_file(Path::new("song.wav"), -1.0).is_err());
        let missing = AudioClip::from_file(Path::new("/nonexistent/song.mp3"), 0.0).unwrap_err();
        assert!(missing.to_string().contains("/nonexistent/song.mp3"));
    }
}

//! Raw PCM as another program pipes it (no header): interleaved little-endian samples, mixed
//! to mono as a WAV of the same samples is (the same sums and scale), block by block as the
//! bytes arrive.

use std::path::PathBuf;

use super::wav::{BulkFormat, mix_down};
use crate::error::AudioError;

/// The sample format of raw PCM.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PcmFormat {
    /// Signed 16-bit integers (ffmpeg's `-f s16le`).
    S16,
    /// 32-bit floats (ffmpeg's `-f f32le`), finite and within
    /// ±[`MAX_SAMPLE_MAGNITUDE`](crate::MAX_SAMPLE_MAGNITUDE).
    F32,
}

impl PcmFormat {
    fn bytes(self) -> usize {
        match self {
            PcmFormat::S16 => 2,
            PcmFormat::F32 => 4,
        }
    }
}

impl std::str::FromStr for PcmFormat {
    type Err = String;

    fn from_str(name: &str) -> Result<PcmFormat, String> {
        match name {
            "s16" | "s16le" => Ok(PcmFormat::S16),
            "f32" | "f32le" => Ok(PcmFormat::F32),
            other => Err(format!("{other:?} is not a PCM format (s16 or f32)")),
        }
    }
}

/// Turns raw interleaved PCM into mono samples as its bytes arrive; a frame split between two
/// pushes is kept for the next.
#[derive(Debug)]
pub struct PcmToMono {
    /// What the stream is called in errors (`<standard input>`, a pipe's name).
    name: PathBuf,
    format: PcmFormat,
    channels: usize,
    /// The start of a frame the last push ended in.
    carry: Vec<u8>,
    frames: u64,
}

impl PcmToMono {
    /// A converter for `channels` interleaved channels (1 to 64) of `format`; `name` names the
    /// stream in errors.
    ///
    /// # Errors
    /// [`AudioError::InvalidParameter`] for 0 or more than 64 channels.
    pub fn new(
        name: impl Into<PathBuf>,
        format: PcmFormat,
        channels: usize,
    ) -> Result<Self, AudioError> {
        if !(1..=64).contains(&channels) {
            return Err(AudioError::invalid("channels", channels, "1 to 64"));
        }
        Ok(PcmToMono {
            name: name.into(),
            format,
            channels,
            carry: Vec::new(),
            frames: 0,
        })
    }

    /// Appends the mono samples of `bytes` (after what the last push left over) to `out`.
    ///
    /// # Errors
    /// [`AudioError::NonFiniteSample`] for a float that is NaN, infinite or beyond
    /// ±[`MAX_SAMPLE_MAGNITUDE`](crate::MAX_SAMPLE_MAGNITUDE), naming its frame and channel.
    pub fn push(&mut self, bytes: &[u8], out: &mut Vec<f32>) -> Result<(), AudioError> {
        let frame_bytes = self.channels * self.format.bytes();
        self.carry.extend_from_slice(bytes);
        let whole = self.carry.len() / frame_bytes * frame_bytes;
        let frames = whole / frame_bytes;
        let start = out.len();
        out.resize(start + frames, 0.0);
        let format = match self.format {
            PcmFormat::S16 => BulkFormat::Int16,
            PcmFormat::F32 => BulkFormat::Float32,
        };
        mix_down(
            format,
            self.channels,
            &self.carry[..whole],
            &mut out[start..],
        )
        .map_err(|(offset, channel, value)| AudioError::NonFiniteSample {
            path: self.name.clone(),
            index: self.frames + offset as u64,
            channel,
            value,
        })?;
        self.carry.drain(..whole);
        self.frames += frames as u64;
        Ok(())
    }

    /// Frames converted so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Bytes of an unfinished frame waiting for the rest (at the end of a stream: a cut).
    pub fn leftover(&self) -> usize {
        self.carry.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stereo_s16_is_averaged_at_full_scale_2_to_the_15_and_split_frames_wait() {
        let mut pcm = PcmToMono::new("<test>", PcmFormat::S16, 2).unwrap();
        let frames: [[i16; 2]; 3] = [[16_384, 0], [-32_768, -32_768], [100, 300]];
        let bytes: Vec<u8> = frames
            .iter()
            .flatten()
            .flat_map(|s| s.to_le_bytes())
            .collect();
        let mut out = Vec::new();
        // Cut inside the second frame: its first bytes wait for the rest.
        pcm.push(&bytes[..5], &mut out).unwrap();
        assert_eq!(out, [0.25]);
        assert_eq!(pcm.leftover(), 1);
        pcm.push(&bytes[5..], &mut out).unwrap();
        assert_eq!(out, [0.25, -1.0, 200.0 / 32_768.0]);
        assert_eq!((pcm.frames(), pcm.leftover()), (3, 0));
    }

    #[test]
    fn a_nan_float_is_named_by_frame_and_channel() {
        let mut pcm = PcmToMono::new("<standard input>", PcmFormat::F32, 1).unwrap();
        let mut out = Vec::new();
        pcm.push(&0.5f32.to_le_bytes(), &mut out).unwrap();
        let error = pcm.push(&f32::NAN.to_le_bytes(), &mut out).unwrap_err();
        assert!(
            matches!(
                error,
                AudioError::NonFiniteSample {
                    index: 1,
                    channel: 0,
                    ..
                }
            ),
            "{error:?}"
        );
        assert!(error.to_string().contains("<standard input>"), "{error}");
        assert!(PcmToMono::new("x", PcmFormat::S16, 0).is_err());
        assert_eq!("f32le".parse(), Ok(PcmFormat::F32));
        assert!("u8".parse::<PcmFormat>().is_err());
    }
}

//! MP3, FLAC and OGG/Vorbis through `symphonia`, packet by packet, mixed down to mono as
//! each packet is decoded. Corrupt packets are replaced by silence (lenient mode) or are
//! errors (strict mode).

use super::{
    DecodeOptions, DecodeReport, DecodeWarning, StreamInfo, check_duration, check_source_rate,
    open_checked, sample_error,
};
use crate::error::AudioError;
use crate::limits::sample_in_range;
use std::path::Path;
use symphonia::core::audio::{Audio, GenericAudioBufferRef};
use symphonia::core::codecs::audio::AudioDecoderOptions;
use symphonia::core::errors::Error as SymphoniaError;
use symphonia::core::formats::probe::Hint;
use symphonia::core::formats::{FormatOptions, TrackType};
use symphonia::core::io::MediaSourceStream;
use symphonia::core::meta::MetadataOptions;

/// Consecutive failing packets after which a lenient decode gives up: a file of garbage after
/// a valid header would otherwise produce one warning per byte.
const MAX_CONSECUTIVE_BAD_PACKETS: usize = 64;

/// Decodes `path`, stopping after the packet that reaches `until_seconds` when given (the
/// song's head is all that is wanted: the rest is neither decoded nor checked).
pub(super) fn decode_compressed(
    path: &Path,
    options: &DecodeOptions,
    until_seconds: Option<f64>,
    on_start: impl FnOnce(StreamInfo),
    on_chunk: &mut impl FnMut(&[f32]),
) -> Result<DecodeReport, AudioError> {
    let file = open_checked(path)?;
    let stream = MediaSourceStream::new(Box::new(file), Default::default());
    let mut hint = Hint::new();
    if let Some(extension) = path.extension().and_then(|e| e.to_str()) {
        hint.with_extension(extension);
    }
    let mut format = symphonia::default::get_probe()
        .probe(
            &hint,
            stream,
            FormatOptions::default(),
            MetadataOptions::default(),
        )
        .map_err(|error| AudioError::NotAudio {
            path: path.to_owned(),
            detail: error.to_string(),
            cause: Some(error.into()),
        })?;
    let track = format
        .default_track(TrackType::Audio)
        .ok_or_else(|| AudioError::NotAudio {
            path: path.to_owned(),
            detail: "the container has no audio track".into(),
            cause: None,
        })?;
    let track_id = track.id;
    // The frame count the container declares (an MP3's Xing/LAME header, FLAC's STREAMINFO):
    // decoding far fewer frames means the file was cut short.
    let declared_frames = track.num_frames;
    let params = track
        .codec_params
        .as_ref()
        .and_then(|params| params.audio())
        .ok_or_else(|| AudioError::UnsupportedCodec {
            path: path.to_owned(),
            detail: "the track is not an audio codec".into(),
            cause: None,
        })?
        .clone();
    let sample_rate = params.sample_rate.unwrap_or(0);
    check_source_rate(path, sample_rate)?;
    // The declared length, when there is one, before decoding anything; what is decoded is
    // checked as it arrives.
    if let Some(declared) = declared_frames {
        check_duration(path, declared, sample_rate)?;
    }
    let mut decoder = symphonia::default::get_codecs()
        .make_audio_decoder(&params, &AudioDecoderOptions::default())
        .map_err(|error| AudioError::UnsupportedCodec {
            path: path.to_owned(),
            detail: format!("{:?}: {error}", params.codec),
            cause: Some(error.into()),
        })?;

    let mut on_start = Some(on_start);
    let mut channels = params.channels.as_ref().map_or(0, |c| c.count());
    let mut report = DecodeReport {
        path: path.to_owned(),
        source_sample_rate: sample_rate,
        channels,
        source_frames: 0,
        warnings: Vec::new(),
    };
    let mut mono: Vec<f32> = Vec::new();
    let mut planes: Vec<Vec<f32>> = Vec::new();
    let mut consecutive_bad = 0usize;
    let mut last_packet_frames = 0usize;
    let seconds = |frames: u64| frames as f64 / f64::from(sample_rate);
    let until_frames = until_seconds.map(|s| (s.max(0.0) * f64::from(sample_rate)).ceil() as u64);
    let mut stopped_early = false;
    loop {
        let packet = match format.next_packet() {
            Ok(Some(packet)) => packet,
            Ok(None) => break,
            Err(SymphoniaError::IoError(error))
                if error.kind() == std::io::ErrorKind::UnexpectedEof =>
            {
                return Err(AudioError::Truncated {
                    path: path.to_owned(),
                    seconds_decoded: seconds(report.source_frames),
                    detail: error.to_string(),
                    cause: Some(error.into()),
                });
            }
            Err(SymphoniaError::ResetRequired) => break,
            Err(error) => {
                return Err(AudioError::CorruptPacket {
                    path: path.to_owned(),
                    seconds: seconds(report.source_frames),
                    detail: error.to_string(),
                    cause: Some(error.into()),
                });
            }
        };
        if packet.track_id != track_id {
            continue;
        }
        let decoded = match decoder.decode(&packet) {
            Ok(decoded) => decoded,
            Err(error @ (SymphoniaError::DecodeError(_) | SymphoniaError::IoError(_))) => {
                let at = seconds(report.source_frames);
                if options.strict || consecutive_bad >= MAX_CONSECUTIVE_BAD_PACKETS {
                    return Err(AudioError::CorruptPacket {
                        path: path.to_owned(),
                        seconds: at,
                        detail: error.to_string(),
                        cause: Some(error.into()),
                    });
                }
                consecutive_bad += 1;
                report.warnings.push(DecodeWarning {
                    seconds: at,
                    message: format!(
                        "replaced a corrupt packet by {last_packet_frames} frames of silence: {error}"
                    ),
                });
                // Silence of one packet's length keeps the rest of the song in time (with
                // the motion it is paired with), as players do.
                mono.clear();
                mono.resize(last_packet_frames, 0.0);
                if !mono.is_empty() {
                    report.source_frames += mono.len() as u64;
                    check_duration(path, report.source_frames, sample_rate)?;
                    on_chunk(&mono);
                }
                continue;
            }
            Err(SymphoniaError::Unsupported(what)) => {
                return Err(AudioError::UnsupportedCodec {
                    path: path.to_owned(),
                    detail: what.to_string(),
                    cause: None,
                });
            }
            Err(error) => {
                return Err(AudioError::CorruptPacket {
                    path: path.to_owned(),
                    seconds: seconds(report.source_frames),
                    detail: error.to_string(),
                    cause: Some(error.into()),
                });
            }
        };
        consecutive_bad = 0;
        if decoded.frames() == 0 {
            continue;
        }
        last_packet_frames = decoded.frames();
        mix_to_mono(&decoded, &mut planes, &mut mono).map_err(|(offset, channel, value)| {
            sample_error(path, report.source_frames + offset as u64, channel, value)
        })?;
        if let Some(start) = on_start.take() {
            channels = decoded.num_planes();
            report.channels = channels;
            start(StreamInfo {
                sample_rate,
                channels,
            });
        }
        report.source_frames += mono.len() as u64;
        check_duration(path, report.source_frames, sample_rate)?;
        on_chunk(&mono);
        if until_frames.is_some_and(|until| report.source_frames >= until) {
            stopped_early = true;
            break;
        }
    }
    if report.source_frames == 0 {
        return Err(AudioError::NoSamples {
            path: path.to_owned(),
        });
    }
    if let Some(declared) = declared_frames.filter(|_| !stopped_early) {
        // Up to a few packets of decoder delay, plus the packets skipped as corrupt.
        let per_packet = params.max_frames_per_packet.unwrap_or(1152).max(1152);
        let tolerance = per_packet * (4 + report.warnings.len() as u64);
        if report.source_frames + tolerance < declared {
            return Err(AudioError::Truncated {
                path: path.to_owned(),
                seconds_decoded: seconds(report.source_frames),
                detail: format!(
                    "the header declares {declared} sample frames, the stream holds {}",
                    report.source_frames
                ),
                cause: None,
            });
        }
    }
    if channels == 0 {
        return Err(AudioError::NoChannels {
            path: path.to_owned(),
        });
    }
    Ok(report)
}

/// Averages the planes of a decoded buffer into `mono` (replacing its contents); a sample
/// that is not finite or lies beyond ±[`MAX_SAMPLE_MAGNITUDE`](crate::MAX_SAMPLE_MAGNITUDE)
/// (a float codec fed garbage) is an error `(frame, channel, value)`.
fn mix_to_mono(
    decoded: &GenericAudioBufferRef<'_>,
    planes: &mut Vec<Vec<f32>>,
    mono: &mut Vec<f32>,
) -> Result<(), (usize, usize, f32)> {
    mono.clear();
    if let GenericAudioBufferRef::F32(buffer) = decoded {
        // The MP3 and Vorbis decoders' native format: read the planes in place.
        average_planes(buffer.iter_planes(), buffer.frames(), mono)
    } else {
        decoded.copy_to_vecs_planar::<f32>(planes);
        average_planes(planes.iter().map(Vec::as_slice), decoded.frames(), mono)
    }
}

fn average_planes<'a>(
    planes: impl Iterator<Item = &'a [f32]>,
    frames: usize,
    mono: &mut Vec<f32>,
) -> Result<(), (usize, usize, f32)> {
    mono.resize(frames, 0.0);
    let mut count = 0usize;
    for (channel, plane) in planes.enumerate() {
        if let Some(offset) = plane.iter().position(|&sample| !sample_in_range(sample)) {
            return Err((offset, channel, plane[offset]));
        }
        for (sum, &sample) in mono.iter_mut().zip(plane) {
            *sum += sample;
        }
        count += 1;
    }
    if count > 1 {
        let inverse = 1.0 / count as f32;
        mono.iter_mut().for_each(|sample| *sample *= inverse);
    }
    Ok(())
}

//! `choreo live --play`: the song to an audio output while the dancer dances to it. The blocks
//! the dance hears go, resampled to the device's rate, over a bounded queue to the device's
//! thread, which plays them on every channel; when the queue runs dry it plays silence, and a
//! full queue drops a block rather than growing. The device's own buffer (tens of
//! milliseconds) delays the sound behind the dance by as much.

use anyhow::{Context, Result, anyhow};
use choreo_model::audio_features::StreamResampler;
use choreo_model::audio_features::rhythm::ANALYSIS_SAMPLE_RATE;
use cpal::traits::{DeviceTrait, StreamTrait};
use cpal::{FromSample, SizedSample};
use std::collections::VecDeque;
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};

/// Blocks queued for the device (a few seconds of 23-ms blocks).
const QUEUE: usize = 128;

/// An open output stream.
pub struct Speaker {
    /// Kept open while the song plays (dropping it stops the device).
    _stream: cpal::Stream,
    queue: Queue,
}

/// The dance's side of an output: blocks resampled to the device's rate and queued for its
/// thread, until the device fails or goes away (apart from the stream, so that a test can play
/// the device's thread).
struct Queue {
    name: String,
    blocks: SyncSender<Vec<f32>>,
    resampler: StreamResampler,
    failure: super::Failure,
}

impl Speaker {
    /// Opens `device` (by its name), or the machine's default output.
    ///
    /// # Errors
    /// No such device, no output at all, or one that refuses a stream.
    pub fn open(device: Option<&str>) -> Result<Speaker> {
        let (device, name, config) = super::open_device(device, super::Direction::Output)?;
        let (blocks, queued) = sync_channel(QUEUE);
        let (failure, on_error) = super::failure_recorder();
        let feed = Feed {
            queued,
            playing: VecDeque::new(),
            channels: usize::from(config.channels()).max(1),
        };
        let stream_config = config.config();
        let format = config.sample_format();
        let stream = super::by_sample_format!(
            format,
            build(&device, &stream_config, feed, on_error)
        )
        .ok_or_else(|| {
            anyhow!("the audio output {name:?} takes {format} samples, which choreo does not write")
        })?
        .with_context(|| format!("opening the audio output {name:?}"))?;
        stream
            .play()
            .with_context(|| format!("starting the audio output {name:?}"))?;
        let resampler = StreamResampler::new(ANALYSIS_SAMPLE_RATE, config.sample_rate())
            .with_context(|| format!("the audio output's rate, {} Hz", config.sample_rate()))?;
        Ok(Speaker {
            _stream: stream,
            queue: Queue {
                name,
                blocks,
                resampler,
                failure,
            },
        })
    }

    /// The device's name.
    pub fn name(&self) -> &str {
        &self.queue.name
    }

    /// Plays `block` (mono, at the analysis rate) after what is queued.
    ///
    /// # Errors
    /// The device failed or went away.
    pub fn play(&mut self, block: &[f32]) -> Result<()> {
        self.queue.play(block)
    }
}

impl Queue {
    /// See [`Speaker::play`].
    fn play(&mut self, block: &[f32]) -> Result<()> {
        if let Some(failure) = super::failure_of(&self.failure) {
            return Err(anyhow!(
                "{}: the audio output stopped: {failure}",
                self.name
            ));
        }
        self.resampler.push(block);
        match self.blocks.try_send(self.resampler.take_output()) {
            Ok(()) | Err(TrySendError::Full(_)) => Ok(()),
            Err(TrySendError::Disconnected(_)) => {
                Err(anyhow!("{}: the audio output went away", self.name))
            }
        }
    }
}

/// What the device's thread plays from.
struct Feed {
    queued: Receiver<Vec<f32>>,
    playing: VecDeque<f32>,
    channels: usize,
}

impl Feed {
    fn next_sample(&mut self) -> f32 {
        while self.playing.is_empty() {
            match self.queued.try_recv() {
                Ok(block) => self.playing.extend(block),
                Err(_) => return 0.0,
            }
        }
        self.playing.pop_front().unwrap_or(0.0)
    }
}

fn build<T, E>(
    device: &cpal::Device,
    config: &cpal::StreamConfig,
    mut feed: Feed,
    on_error: E,
) -> std::result::Result<cpal::Stream, cpal::Error>
where
    T: SizedSample + FromSample<f32>,
    E: FnMut(cpal::Error) + Send + 'static,
{
    device.build_output_stream::<T, _, _>(
        *config,
        move |data: &mut [T], _: &cpal::OutputCallbackInfo| {
            let channels = feed.channels;
            for frame in data.chunks_mut(channels) {
                let sample = T::from_sample(feed.next_sample());
                frame.fill(sample);
            }
        },
        on_error,
        None,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An output unplugged mid-song, as cpal reports it (its error callback says the device is
    /// not available): the next block is refused naming the device and the cause, so that the
    /// dance goes on without the sound; one whose thread is gone is refused too.
    #[test]
    fn an_output_unplugged_mid_song_refuses_the_next_block() {
        let (blocks, queued) = sync_channel(QUEUE);
        let (failure, mut on_error) = super::super::failure_recorder();
        let mut queue = Queue {
            name: "USB speakers".into(),
            blocks,
            resampler: StreamResampler::new(ANALYSIS_SAMPLE_RATE, 48_000).unwrap(),
            failure,
        };
        for _ in 0..10 {
            queue.play(&[0.5; 512]).unwrap();
        }
        let played: usize = queued.try_iter().map(|b| b.len()).sum();
        let expected = 10.0 * 512.0 * 48_000.0 / f64::from(ANALYSIS_SAMPLE_RATE);
        // The resampler holds back its filter's reach (some tens of milliseconds).
        assert!(
            (played as f64) <= expected && (played as f64) > 0.8 * expected,
            "{played} samples at 48 kHz for 10 blocks"
        );
        on_error(cpal::Error::new(cpal::ErrorKind::DeviceNotAvailable));
        let error = format!("{:#}", queue.play(&[0.5; 512]).unwrap_err());
        assert!(
            error.contains("USB speakers") && error.contains("stopped"),
            "{error}"
        );
        let (blocks, queued) = sync_channel(QUEUE);
        drop(queued);
        let (failure, _) = super::super::failure_recorder();
        let mut gone = Queue {
            name: "gone".into(),
            blocks,
            resampler: StreamResampler::new(ANALYSIS_SAMPLE_RATE, 44_100).unwrap(),
            failure,
        };
        let error = format!("{:#}", gone.play(&[0.5; 512]).unwrap_err());
        assert!(error.contains("went away"), "{error}");
    }
}

//! `choreo live --mic`: the music from an audio input (through cpal: ALSA on Linux, CoreAudio,
//! WASAPI), mixed to mono and resampled to the analysis rate as it arrives. The device's own
//! thread hands its buffers over a bounded channel, so a dance that falls behind drops sound
//! (and says so) rather than growing a queue; a device that fails or goes away ends the music
//! as if it had stopped, and the dance is written up to then.

use anyhow::{Context, Result, anyhow};
use choreo_model::audio_features::StreamResampler;
use choreo_model::audio_features::rhythm::ANALYSIS_SAMPLE_RATE;
use cpal::traits::{DeviceTrait, StreamTrait};
use cpal::{FromSample, SizedSample};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError, sync_channel};
use std::time::Duration;

/// Device buffers held while the dance catches up (some seconds at the usual 10-20 ms each).
const QUEUE: usize = 512;
/// How long a read waits for the device before it looks at the stop flag again.
const WAIT: Duration = Duration::from_millis(200);

/// An open input stream and the samples it gave that the dance has not taken yet.
pub struct Microphone {
    /// Kept open while the dance listens (dropping it stops the device).
    _stream: cpal::Stream,
    heard: Heard,
}

impl Microphone {
    /// Opens `device` (by its name), or the machine's default input.
    ///
    /// # Errors
    /// No such device (naming the ones there are), no input device at all, or one that
    /// refuses a stream.
    pub fn open(device: Option<&str>) -> Result<Microphone> {
        let (device, name, config) = super::open_device(device, super::Direction::Input)?;
        let (sender, buffers) = sync_channel(QUEUE);
        let (failure, on_error) = super::failure_recorder();
        let dropped = Arc::new(AtomicU64::new(0));
        let feed = Feed {
            sender,
            channels: usize::from(config.channels()).max(1),
            dropped: Arc::clone(&dropped),
        };
        let stream_config = config.config();
        let format = config.sample_format();
        let stream = super::by_sample_format!(
            format,
            build(&device, &stream_config, feed, on_error)
        )
        .ok_or_else(|| {
            anyhow!("the audio input {name:?} gives {format} samples, which choreo does not read")
        })?
        .with_context(|| format!("opening the audio input {name:?}"))?;
        stream
            .play()
            .with_context(|| format!("starting the audio input {name:?}"))?;
        let heard = Heard::new(name, buffers, config.sample_rate(), failure, dropped)?;
        Ok(Microphone {
            _stream: stream,
            heard,
        })
    }

    /// The device's name.
    pub fn name(&self) -> &str {
        &self.heard.name
    }

    /// The next `want` samples, mono at the analysis rate, as they are heard; `None` once the
    /// device failed or went away (said on standard error), or once `stop` is set.
    pub fn next(&mut self, want: usize, stop: &AtomicBool) -> Option<Vec<f32>> {
        self.heard.next(want, stop)
    }

    /// What was lost because the dance fell behind, if anything.
    pub fn dropped_note(&self) -> Option<String> {
        self.heard.dropped_note()
    }
}

/// The dance's side of an input: the device thread's mono buffers, resampled to the analysis
/// rate, until the device fails or goes away (apart from the stream, so that a test can play
/// the device's thread).
struct Heard {
    name: String,
    buffers: Receiver<Vec<f32>>,
    resampler: StreamResampler,
    ready: Vec<f32>,
    /// The device's error, once it reported one.
    failure: super::Failure,
    /// Device buffers dropped because the dance fell behind.
    dropped: Arc<AtomicU64>,
}

impl Heard {
    fn new(
        name: String,
        buffers: Receiver<Vec<f32>>,
        rate: u32,
        failure: super::Failure,
        dropped: Arc<AtomicU64>,
    ) -> Result<Heard> {
        let resampler = StreamResampler::new(rate, ANALYSIS_SAMPLE_RATE)
            .with_context(|| format!("the audio input's rate, {rate} Hz"))?;
        Ok(Heard {
            name,
            buffers,
            resampler,
            ready: Vec::new(),
            failure,
            dropped,
        })
    }

    /// See [`Microphone::next`]. A device that reported an error ends the music once the
    /// buffers it gave before are taken, and one whose thread is gone at once.
    fn next(&mut self, want: usize, stop: &AtomicBool) -> Option<Vec<f32>> {
        while self.ready.len() < want {
            if stop.load(Ordering::Relaxed) {
                return None;
            }
            match self.buffers.recv_timeout(WAIT) {
                Ok(mono) => {
                    self.resampler.push(&mono);
                    self.ready.extend(self.resampler.take_output());
                }
                Err(RecvTimeoutError::Timeout) => {
                    if let Some(failure) = super::failure_of(&self.failure) {
                        eprintln!("{}: the audio input stopped: {failure}", self.name);
                        return None;
                    }
                }
                Err(RecvTimeoutError::Disconnected) => {
                    eprintln!("{}: the audio input went away", self.name);
                    return None;
                }
            }
        }
        Some(self.ready.drain(..want).collect())
    }

    fn dropped_note(&self) -> Option<String> {
        let dropped = self.dropped.load(Ordering::Relaxed);
        (dropped > 0).then(|| {
            format!(
                "{}: {dropped} buffers of sound were dropped while the dance caught up",
                self.name
            )
        })
    }
}

/// What the device's thread needs: where the mono buffers go.
struct Feed {
    sender: SyncSender<Vec<f32>>,
    channels: usize,
    dropped: Arc<AtomicU64>,
}

fn build<T, E>(
    device: &cpal::Device,
    config: &cpal::StreamConfig,
    feed: Feed,
    on_error: E,
) -> std::result::Result<cpal::Stream, cpal::Error>
where
    T: SizedSample,
    f32: FromSample<T>,
    E: FnMut(cpal::Error) + Send + 'static,
{
    device.build_input_stream::<T, _, _>(
        *config,
        move |data: &[T], _: &cpal::InputCallbackInfo| {
            let mono: Vec<f32> = data
                .chunks(feed.channels)
                .map(|frame| {
                    frame.iter().map(|s| s.to_sample::<f32>()).sum::<f32>() / frame.len() as f32
                })
                .collect();
            if let Err(TrySendError::Full(_)) = feed.sender.try_send(mono) {
                feed.dropped.fetch_add(1, Ordering::Relaxed);
            }
        },
        on_error,
        None,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A device unplugged mid-song, as cpal reports it: its thread stops sending and its error
    /// callback says the device is not available. What it gave before is heard, then the music
    /// ends (within the wait and a block, not never), and nothing panics; a device whose thread
    /// is gone ends it at once.
    #[test]
    fn an_input_unplugged_mid_song_ends_the_music_after_what_it_gave() {
        let (sender, buffers) = sync_channel(QUEUE);
        let (failure, mut on_error) = super::super::failure_recorder();
        let dropped = Arc::new(AtomicU64::new(0));
        let mut heard = Heard::new("USB mic".into(), buffers, 44_100, failure, dropped).unwrap();
        let device = std::thread::spawn(move || {
            // One second of sound in 10-ms buffers, then the plug is pulled.
            for _ in 0..100 {
                sender.send(vec![0.25f32; 441]).unwrap();
            }
            on_error(cpal::Error::new(cpal::ErrorKind::DeviceNotAvailable));
            // The stream object lives on (cpal keeps it until it is dropped): no disconnect.
            std::thread::sleep(Duration::from_secs(2));
            drop(sender);
        });
        let stop = AtomicBool::new(false);
        let started = std::time::Instant::now();
        let mut samples = 0;
        while let Some(block) = heard.next(512, &stop) {
            assert!(
                block
                    .iter()
                    .all(|s| (s - 0.25).abs() < 0.05 || samples < 1024)
            );
            samples += block.len();
        }
        let seconds = samples as f64 / f64::from(ANALYSIS_SAMPLE_RATE);
        assert!(
            (0.9..=1.0).contains(&seconds),
            "{seconds} s of the 1 s the device gave were heard"
        );
        assert!(
            started.elapsed() < Duration::from_millis(1500),
            "the failure ended the music after {:?}",
            started.elapsed()
        );
        device.join().unwrap();
        let (sender, buffers) = sync_channel::<Vec<f32>>(QUEUE);
        drop(sender);
        let (failure, _) = super::super::failure_recorder();
        let mut gone = Heard::new("gone".into(), buffers, 48_000, failure, Arc::default()).unwrap();
        assert!(gone.next(512, &stop).is_none());
    }
}

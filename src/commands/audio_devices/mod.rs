//! The machine's audio devices for `choreo live` (through cpal: ALSA on Linux, CoreAudio,
//! WASAPI): an input to dance to (`--mic`) and an output to play the song on (`--play`).

pub mod microphone;
pub mod speaker;

use anyhow::{Context, Result, anyhow};
use cpal::traits::{DeviceTrait, HostTrait};
use std::sync::{Arc, Mutex};

/// The first error a device's thread reported, once it reported one.
pub type Failure = Arc<Mutex<Option<String>>>;

/// A [`Failure`] and the error callback that fills it.
fn failure_recorder() -> (Failure, impl FnMut(cpal::Error) + Send + 'static) {
    let failure: Failure = Arc::new(Mutex::new(None));
    let recorder = {
        let failure = Arc::clone(&failure);
        move |error: cpal::Error| {
            if let Ok(mut failure) = failure.lock() {
                failure.get_or_insert_with(|| error.to_string());
            }
        }
    };
    (failure, recorder)
}

/// What a [`Failure`] holds now.
fn failure_of(failure: &Failure) -> Option<String> {
    failure.lock().ok().and_then(|f| f.clone())
}

/// `$build::<T, _>($args...)` for the sample type of `$format` (the formats both directions
/// convert from and to `f32`); `None` for another.
macro_rules! by_sample_format {
    ($format:expr, $build:ident($($arg:expr),*)) => {
        match $format {
            cpal::SampleFormat::F32 => Some($build::<f32, _>($($arg),*)),
            cpal::SampleFormat::I16 => Some($build::<i16, _>($($arg),*)),
            cpal::SampleFormat::I32 => Some($build::<i32, _>($($arg),*)),
            cpal::SampleFormat::U16 => Some($build::<u16, _>($($arg),*)),
            cpal::SampleFormat::U8 => Some($build::<u8, _>($($arg),*)),
            _ => None,
        }
    };
}
use by_sample_format;

/// Which way a device goes.
#[derive(Clone, Copy)]
pub enum Direction {
    Input,
    Output,
}

impl Direction {
    fn noun(self) -> &'static str {
        match self {
            Direction::Input => "audio input",
            Direction::Output => "audio output",
        }
    }
}

/// The device named `wanted` (the machine's default when `None`) that goes `direction`.
///
/// # Errors
/// No default device, or none of that name (naming the ones there are).
pub fn find_device(wanted: Option<&str>, direction: Direction) -> Result<cpal::Device> {
    let host = cpal::default_host();
    let noun = direction.noun();
    let Some(wanted) = wanted else {
        let device = match direction {
            Direction::Input => host.default_input_device(),
            Direction::Output => host.default_output_device(),
        };
        return device.ok_or_else(|| match direction {
            Direction::Input => anyhow!(
                "no audio input (microphone) on this machine: feed a file with --simulate, or \
                 pipe raw PCM in with --stdin"
            ),
            Direction::Output => anyhow!(
                "no audio output (speakers) on this machine: dance to the song with --simulate \
                 --speed 1 instead"
            ),
        });
    };
    let devices = match direction {
        Direction::Input => host.input_devices(),
        Direction::Output => host.output_devices(),
    }
    .with_context(|| format!("listing the {noun}s"))?;
    let mut names = Vec::new();
    for device in devices {
        let name = device_name(&device);
        if name == wanted {
            return Ok(device);
        }
        names.push(name);
    }
    Err(anyhow!(
        "no {noun} named {wanted:?}; the {noun}s here: {}",
        if names.is_empty() {
            "none".into()
        } else {
            names.join(", ")
        }
    ))
}

/// The device named `wanted` (the machine's default when `None`) that goes `direction`, its
/// name, and its default stream configuration.
///
/// # Errors
/// As [`find_device`]; a device that offers no configuration.
pub fn open_device(
    wanted: Option<&str>,
    direction: Direction,
) -> Result<(cpal::Device, String, cpal::SupportedStreamConfig)> {
    let device = find_device(wanted, direction)?;
    let name = device_name(&device);
    let config = match direction {
        Direction::Input => device.default_input_config(),
        Direction::Output => device.default_output_config(),
    }
    .with_context(|| format!("the {} {name:?} has no usable format", direction.noun()))?;
    Ok((device, name, config))
}

/// A device's name, as `--device` takes it.
pub fn device_name(device: &cpal::Device) -> String {
    device
        .description()
        .map(|d| d.name().to_string())
        .unwrap_or_else(|_| "an unnamed device".into())
}

//! The machine's audio devices for `choreo live` (through cpal: ALSA on Linux, CoreAudio,
//! WASAPI): an input to dance to (`--mic`) and an output to play the song on (`--play`).

pub mod microphone;
pub mod speaker;

use anyhow::{Context, Result, anyhow};
use cpal::traits::{DeviceTrait, HostTrait};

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

/// A device's name, as `--device` takes it.
pub fn device_name(device: &cpal::Device) -> String {
    device
        .description()
        .map(|d| d.name().to_string())
        .unwrap_or_else(|_| "an unnamed device".into())
}

//! Writes the synthetic beat test set ([`audio_features::synthetic::beat_test_set`]) into a
//! folder: `NAME.wav` (22 050 Hz, 16-bit mono) and `NAME.json` with its true `beats`,
//! `downbeats` (seconds), `beats_per_bar` and `tempo_bpm`, for other trackers to be scored on
//! the same songs (`scripts/beat_references.py`) and for `choreo beats --plot --reference`.
//!
//! ```text
//! cargo run --release -p audio-features --example beat_test_set -- beats/
//! ```

use audio_features::synthetic::{beat_test_set, synthesize};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let Some(folder) = std::env::args_os().nth(1).map(std::path::PathBuf::from) else {
        eprintln!("usage: beat_test_set FOLDER");
        std::process::exit(2);
    };
    std::fs::create_dir_all(&folder)?;
    let sample_rate = 22_050;
    for spec in beat_test_set() {
        let song = synthesize(&spec, sample_rate);
        let name = spec.name();
        let wav = hound::WavSpec {
            channels: 1,
            sample_rate,
            bits_per_sample: 16,
            sample_format: hound::SampleFormat::Int,
        };
        let mut writer = hound::WavWriter::create(folder.join(format!("{name}.wav")), wav)?;
        for &sample in &song.samples {
            writer.write_sample((sample.clamp(-1.0, 1.0) * 32_767.0) as i16)?;
        }
        writer.finalize()?;
        let truth = serde_json::json!({
            "beats": song.beats,
            "downbeats": song.downbeats,
            "beats_per_bar": song.beats_per_bar,
            "tempo_bpm": song.tempo_at(10.0),
        });
        std::fs::write(folder.join(format!("{name}.json")), truth.to_string())?;
        println!("{name}");
    }
    Ok(())
}

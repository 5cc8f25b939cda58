//! Runs the song analysis over the synthetic beat test set and prints, per case, the true and
//! tracked tempo and metre and the beat and downbeat F-measures; with a folder argument, also
//! writes every case as a WAV with its true beats (`NAME.wav`, `NAME.json`) for the reference
//! trackers (`scripts/beat_references.py`).

use audio_features::scores::{f_measure, trimmed};
use audio_features::synthetic::{beat_test_set, synthesize};
use choreography::analyse_song;

fn main() {
    let out = std::env::args().nth(1).map(std::path::PathBuf::from);
    let sr = 22_050;
    println!("case | true bpm | bpm | metre true/got | beat F | downbeat F");
    for (i, spec) in beat_test_set().iter().enumerate() {
        let song = synthesize(spec, sr);
        let started = std::time::Instant::now();
        let analysis = analyse_song(&song.samples, sr, false).expect("analysis");
        let seconds = started.elapsed().as_secs_f64();
        let bpm = 60.0 / analysis.median_period().unwrap_or(f64::NAN);
        let downbeats: Vec<f64> = (0..analysis.beats.len())
            .filter(|&k| analysis.bar_position(k) == 0)
            .map(|k| analysis.beats[k])
            .collect();
        let beat_f = f_measure(
            &trimmed(&song.beats, 5.0),
            &trimmed(&analysis.beats, 5.0),
            0.07,
        );
        let down_f = f_measure(
            &trimmed(&song.downbeats, 5.0),
            &trimmed(&downbeats, 5.0),
            0.07,
        );
        println!(
            "{i:2} {:34} | {:6.1} | {:6.1} | {}/{} | {:.2} | {:.2} | {seconds:.2}s",
            spec.name(),
            song.tempo_at(10.0),
            bpm,
            song.beats_per_bar,
            analysis.beats_per_bar,
            beat_f,
            down_f
        );
        if let Some(dir) = &out {
            std::fs::create_dir_all(dir).unwrap();
            let pcm: Vec<i16> = song.samples.iter().map(|s| (s * 32_000.0) as i16).collect();
            let spec_wav = hound::WavSpec {
                channels: 1,
                sample_rate: sr,
                bits_per_sample: 16,
                sample_format: hound::SampleFormat::Int,
            };
            let mut w =
                hound::WavWriter::create(dir.join(format!("{}.wav", spec.name())), spec_wav)
                    .unwrap();
            pcm.iter().for_each(|&s| w.write_sample(s).unwrap());
            w.finalize().unwrap();
            let truth = serde_json::json!({"beats": song.beats, "downbeats": song.downbeats, "beats_per_bar": song.beats_per_bar, "tempo_bpm": song.tempo_at(10.0)});
            std::fs::write(dir.join(format!("{}.json", spec.name())), truth.to_string()).unwrap();
        }
    }
}

//! The rhythm analysis on real music against reference trackers: for every `DIR/NAME.wav`
//! with `DIR/refs/NAME.json` (from scripts/beat_references.py), the beat F-measure against
//! madmom's beats (70 ms, from 5 s on), the metre against madmom's, the tempo against madmom's
//! and essentia's; the same for librosa's tracker (the baseline) beside it.

use audio_features::rhythm::analyse_rhythm;
use audio_features::scores::{f_measure, trimmed};
use audio_features::{DecodeOptions, beat_track_librosa, load_mono};

fn main() {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).expect("DIR"));
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            (p.extension()? == "wav").then(|| p.file_stem().unwrap().to_string_lossy().to_string())
        })
        .collect();
    names.sort();
    let (mut fs, mut base_fs, mut metre_ok, mut n, mut dfs) =
        (Vec::new(), Vec::new(), 0, 0, Vec::new());
    for name in names {
        let Ok(text) = std::fs::read_to_string(dir.join("refs").join(format!("{name}.json")))
        else {
            continue;
        };
        let reference: serde_json::Value = serde_json::from_str(&text).unwrap();
        let beats: Vec<f64> = reference["beats"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let ref_metre = reference["beats_per_bar"].as_u64().unwrap() as usize;
        let (audio, _) = load_mono(
            &dir.join(format!("{name}.wav")),
            Some(22_050),
            &DecodeOptions::default(),
        )
        .unwrap();
        let started = std::time::Instant::now();
        let analysis = analyse_rhythm(&audio.samples, audio.sample_rate);
        let seconds = started.elapsed().as_secs_f64();
        let r = &analysis.rhythm;
        let f = f_measure(&trimmed(&beats, 5.0), &trimmed(&r.beats, 5.0), 0.07);
        let base = beat_track_librosa(&audio.samples, audio.sample_rate);
        let bf = f_measure(&trimmed(&beats, 5.0), &trimmed(&base.times, 5.0), 0.07);
        let ref_down: Vec<f64> = reference["downbeats"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let df = f_measure(&trimmed(&ref_down, 5.0), &trimmed(&r.downbeats, 5.0), 0.07);
        dfs.push(df);
        let ok = r.beats_per_bar == ref_metre;
        println!(
            "{name:34} F {f:.2} (librosa {bf:.2}) off {:+4.0}ms | bpm {:6.1} madmom {:6.1} essentia {:6.1} librosa {:6.1} | metre {}/{} {} c{:.2} {} | {seconds:.2}s",
            1000.0 * offset(&beats, &r.beats),
            r.tempo_bpm,
            reference["madmom_bpm"].as_f64().unwrap(),
            reference["essentia_bpm"].as_f64().unwrap(),
            base.tempo_bpm,
            ref_metre,
            r.beats_per_bar,
            if ok { "ok" } else { "XX" },
            r.metre_confidence,
            r.time_signature()
        );
        fs.push(f);
        base_fs.push(bf);
        n += 1;
        if ok {
            metre_ok += 1;
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        if v.is_empty() {
            f64::NAN
        } else {
            v[v.len() / 2]
        }
    };
    println!(
        "{n} songs: median beat F {:.3} (librosa {:.3}), metre = madmom's on {:.0} %, median downbeat F {:.3}",
        median(&mut fs),
        median(&mut base_fs),
        100.0 * metre_ok as f64 / n as f64,
        median(&mut dfs)
    );
}

/// Median signed offset (found - reference) of the found beats within 100 ms of a reference beat.
#[allow(dead_code)]
pub fn offset(reference: &[f64], found: &[f64]) -> f64 {
    let mut d: Vec<f64> = found
        .iter()
        .filter_map(|&f| {
            let i = reference.partition_point(|&r| r < f);
            let near = [i.checked_sub(1), Some(i)]
                .into_iter()
                .flatten()
                .filter_map(|k| reference.get(k))
                .map(|&r| f - r)
                .min_by(|a, b| a.abs().total_cmp(&b.abs()))?;
            (near.abs() < 0.1).then_some(near)
        })
        .collect();
    d.sort_by(f64::total_cmp);
    d.get(d.len() / 2).copied().unwrap_or(f64::NAN)
}

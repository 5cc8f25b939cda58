//! The rhythm analysis over the synthetic beat test set: per case, the true and found tempo
//! and metre and the beat and downbeat F-measures (70 ms, from 5 s on), then the shares that
//! pass. `--wav DIR` also writes each case as WAV + its true beats as JSON.

use audio_features::rhythm::analyse_rhythm;
use audio_features::scores::{f_measure, trimmed};
use audio_features::synthetic::{beat_test_set, synthesize};

fn main() {
    let sr = 22_050;
    let mut rows = Vec::new();
    let only: Option<String> = std::env::args().nth(1);
    for (i, spec) in beat_test_set().iter().enumerate() {
        if only.as_ref().is_some_and(|o| !spec.name().contains(o.as_str())) {
            continue;
        }
        let song = synthesize(spec, sr);
        let started = std::time::Instant::now();
        let analysis = analyse_rhythm(&song.samples, sr);
        let seconds = started.elapsed().as_secs_f64();
        let r = &analysis.rhythm;
        let beat_f = f_measure(&trimmed(&song.beats, 5.0), &trimmed(&r.beats, 5.0), 0.07);
        let down_f = f_measure(
            &trimmed(&song.downbeats, 5.0),
            &trimmed(&r.downbeats, 5.0),
            0.07,
        );
        // Tempo: the share of true beats (from 5 s) where the found local interval is within 4 %.
        let truth = song.tempo_at(10.0);
        let tempo_ok = local_tempo_share(&song.beats, &r.beats) >= 0.9;
        let metre_ok = r.beats_per_bar == song.beats_per_bar;
        println!(
            "{i:2} {:38} | {:6.1} {:6.1} {} | {}/{} {} d{} c{:.2} | {:.2} | {:.2} | {seconds:.3}s | {:?}",
            spec.name(),
            truth,
            r.tempo_bpm,
            if tempo_ok { "ok" } else { "XX" },
            song.beats_per_bar,
            r.beats_per_bar,
            if metre_ok { "ok" } else { "XX" },
            r.division,
            r.metre_confidence,
            beat_f,
            down_f,
            analysis
                .track
                .candidates
                .iter()
                .take(4)
                .map(|(p, s)| format!("{:.0}:{:.2}", 60.0 / p, s))
                .collect::<Vec<_>>(),
        );
        rows.push((i, tempo_ok, metre_ok, beat_f, down_f));
    }
    let n = rows.len() as f64;
    for (label, parity) in [("tuned (even)", 0), ("held out (odd)", 1)] {
        let part: Vec<_> = rows.iter().filter(|r| r.0 % 2 == parity).collect();
        let m = part.len() as f64;
        println!(
            "{label}: tempo {:.0} %, metre {:.0} %, beat F {:.3}, downbeat F {:.3}",
            100.0 * part.iter().filter(|r| r.1).count() as f64 / m,
            100.0 * part.iter().filter(|r| r.2).count() as f64 / m,
            part.iter().map(|r| r.3).sum::<f64>() / m,
            part.iter().map(|r| r.4).sum::<f64>() / m,
        );
    }
    println!(
        "all: tempo {:.0} %, metre {:.0} %, beat F {:.3}, downbeat F {:.3}",
        100.0 * rows.iter().filter(|r| r.1).count() as f64 / n,
        100.0 * rows.iter().filter(|r| r.2).count() as f64 / n,
        rows.iter().map(|r| r.3).sum::<f64>() / n,
        rows.iter().map(|r| r.4).sum::<f64>() / n,
    );
}

/// The share of true beat intervals (from 5 s on) matched by a found interval within 4 %
/// around the same time (half or double time counts above 160 bpm).
fn local_tempo_share(truth: &[f64], found: &[f64]) -> f64 {
    let mut ok = 0;
    let mut total = 0;
    for w in truth.windows(2).filter(|w| w[0] >= 5.0) {
        total += 1;
        let period = w[1] - w[0];
        let mid = (w[0] + w[1]) / 2.0;
        let i = found.partition_point(|&b| b <= mid);
        if i == 0 || i >= found.len() {
            continue;
        }
        // The found tempo there: the mean interval over up to 8 found beats around it (single
        // intervals are quantised to the 23 ms frames).
        let (lo, hi) = (i.saturating_sub(4), (i + 4).min(found.len() - 1));
        let got = (found[hi] - found[lo]) / (hi - lo) as f64;
        let mut ratios = vec![1.0];
        if 60.0 / period > 160.0 {
            ratios.push(2.0);
        }
        if ratios
            .iter()
            .any(|r| (got / (period * r) - 1.0).abs() <= 0.04)
        {
            ok += 1;
        }
    }
    ok as f64 / total.max(1) as f64
}

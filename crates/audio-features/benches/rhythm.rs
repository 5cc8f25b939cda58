//! The rhythm analysis of a 3-minute song (frames, beat levels, tracking, bars; the issue's
//! bound is 0.3 s on the 2-core CI machine), stage by stage, on a synthetic pop-like song (a
//! backbeat at 104 bpm with bass and chords) and, when the shared data is there, on
//! `DANCE_W_3` (204 s, decoded once before timing); with the librosa-style tracker
//! (`beat_track_librosa`) beside it as the baseline. `online_tracker` is the live tracker
//! ([`OnlineBeatTracker`]) fed the song in blocks of 512 samples (23 ms, an audio callback's):
//! its time over the song's length is its share of real time.

use audio_features::rhythm::frames::frame_features;
use audio_features::rhythm::{OnlineBeatTracker, analyse_frames, analyse_rhythm};
use audio_features::synthetic::{Groove, SongSpec, synthesize};
use audio_features::{DecodeOptions, beat_track_librosa, load_mono};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

const SR: u32 = 22_050;

fn songs() -> Vec<(&'static str, Vec<f32>)> {
    let mut songs = vec![(
        "backbeat_180s",
        synthesize(&SongSpec::steady(Groove::Backbeat, 104.0, 180.0), SR).samples,
    )];
    let data = std::env::var_os("CHOREO_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"))
        });
    let path = data.join("dance-with-melody/DANCE_W_3/audio.mp3");
    match load_mono(&path, Some(SR), &DecodeOptions::default()) {
        Ok((audio, _)) => songs.push(("dance_w_3_204s", audio.samples)),
        Err(error) => eprintln!("skipped DANCE_W_3: {error} (set CHOREO_DATA)"),
    }
    songs
}

fn rhythm(c: &mut Criterion) {
    for (name, samples) in songs() {
        let mut group = c.benchmark_group(name);
        group
            .sample_size(10)
            .measurement_time(Duration::from_secs(8))
            .warm_up_time(Duration::from_secs(1));
        group.bench_function("whole_analysis", |b| {
            b.iter(|| analyse_rhythm(black_box(&samples), SR))
        });
        group.bench_function("frames", |b| {
            b.iter(|| frame_features(black_box(&samples), SR))
        });
        let frames = frame_features(&samples, SR);
        let duration = samples.len() as f64 / f64::from(SR);
        group.bench_function("beats_and_bars", |b| {
            b.iter(|| analyse_frames(black_box(frames.clone()), duration))
        });
        group.bench_function("online_tracker", |b| {
            b.iter(|| {
                let mut tracker = OnlineBeatTracker::new(SR);
                let mut beats = 0;
                for block in black_box(&samples).chunks(512) {
                    beats += tracker.push(block).len();
                }
                beats
            })
        });
        group.bench_function("baseline_librosa_beat_track", |b| {
            b.iter(|| beat_track_librosa(black_box(&samples), SR))
        });
        group.finish();
    }
}

criterion_group!(benches, rhythm);
criterion_main!(benches);

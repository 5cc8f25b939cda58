//! The MP3 -> `stft755` path for `DANCE_W_3/audio.mp3` (204 s, stereo 44.1 kHz), stage by
//! stage: decode (to mono), resample (44.1 -> 16 kHz), STFT features, and the whole
//! pipeline (decoding overlapped with resampling). With `CHOREO_BENCH_WAV` set to a WAV of
//! the same song, also the whole pipeline from WAV. `scripts/bench_features.py` runs this and
//! librosa in one go and prints the ratios.

use audio_features::{
    DecodeOptions, FeatureConfig, decode_mono_chunks, features_from_file, resample, stft_features,
};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

fn song() -> Option<PathBuf> {
    let data = std::env::var_os("CHOREO_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"))
        });
    let path = data.join("dance-with-melody/DANCE_W_3/audio.mp3");
    if path.is_file() {
        Some(path)
    } else {
        eprintln!("skipped: {} is missing (set CHOREO_DATA)", path.display());
        None
    }
}

fn stages(c: &mut Criterion) {
    let Some(path) = song() else { return };
    let options = DecodeOptions::default();
    let config = FeatureConfig::default();
    let mut group = c.benchmark_group("dance_w_3");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8))
        .warm_up_time(Duration::from_secs(1));

    group.bench_function("decode_mp3_to_mono", |b| {
        b.iter(|| {
            let mut samples = 0usize;
            decode_mono_chunks(&path, &options, |_| {}, |chunk| samples += chunk.len()).unwrap();
            black_box(samples)
        })
    });

    let mut mono = Vec::new();
    let report = decode_mono_chunks(
        &path,
        &options,
        |_| {},
        |chunk| mono.extend_from_slice(chunk),
    )
    .unwrap();
    group.bench_function("resample_44100_to_16000", |b| {
        b.iter(|| black_box(resample(&mono, report.source_sample_rate, 16_000).unwrap()))
    });

    let signal = resample(&mono, report.source_sample_rate, 16_000).unwrap();
    group.bench_function("stft755_features", |b| {
        b.iter(|| black_box(stft_features(&signal, &config).unwrap()))
    });

    group.bench_function("pipeline_mp3", |b| {
        b.iter(|| black_box(features_from_file(&path, &config, &options).unwrap()))
    });

    if let Some(wav) = std::env::var_os("CHOREO_BENCH_WAV").map(PathBuf::from) {
        group.bench_function("pipeline_wav", |b| {
            b.iter(|| black_box(features_from_file(&wav, &config, &options).unwrap()))
        });
        group.bench_function("decode_wav_to_mono", |b| {
            b.iter(|| {
                let mut samples = 0usize;
                decode_mono_chunks(&wav, &options, |_| {}, |chunk| samples += chunk.len()).unwrap();
                black_box(samples)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, stages);
criterion_main!(benches);

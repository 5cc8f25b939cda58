//! What a user of choreo times, through the facade (`choreo-model`), on the shared data:
//! - `dance/…`: `choreo dance` of a 3.4-minute MP3 with the built-in model (decode, analysis,
//!   synthesis, BVH written to a file), and its parts: the song's stft755 features and its
//!   rhythm analysis;
//! - `library/build`: `choreo train` of the choreography library from the shared data set;
//! - `eval/val_table`: the `choreo eval --no-stretch` table on the validation split (the
//!   built-in choreography and thesis network against the real dancers and the controls);
//! - `bvh/…`: parsing and writing the dance's BVH text.
//!
//! ```sh
//! cargo bench --bench choreo            # all; about 4 minutes on two cores
//! cargo bench --bench choreo -- dance   # one group
//! ```
//!
//! Needs the shared data (`CHOREO_DATA`, default `../shared/data`); without it every group is
//! skipped with a note. The README's "Speed" section has the medians.

use choreo_model::audio_features::{self, DecodeOptions, FeatureConfig};
use choreo_model::bvh::{Bvh, WriteOptions};
use choreo_model::dataset::Split;
use choreo_model::dataset::dance_with_melody::{ImportOptions, import};
use choreo_model::evaluation::{EvalOptions, evaluate_dances};
use choreo_model::{Choreographer, DanceOptions, Method, train_choreography};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Duration;

/// The shared data folder, or `None` (with a note) when it is not there.
fn shared_data() -> Option<PathBuf> {
    let data = std::env::var_os("CHOREO_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data")));
    if data.join("dance-with-melody").is_dir() {
        Some(data)
    } else {
        eprintln!(
            "skipped: no shared data at {} (set CHOREO_DATA)",
            data.display()
        );
        None
    }
}

/// The longest shared song that is a plain 3-minute pop-length MP3: DANCE_W_3's, 204 s,
/// 44.1 kHz stereo.
fn song(data: &Path) -> PathBuf {
    data.join("dance-with-melody/DANCE_W_3/audio.mp3")
}

/// The shared Dance-with-Melody pairs imported as a choreo data set, once per run (5 s), in
/// a folder that lives as long as the process.
fn imported_data_set(data: &Path) -> &'static Path {
    static DATA_SET: OnceLock<tempfile::TempDir> = OnceLock::new();
    DATA_SET
        .get_or_init(|| {
            let folder = tempfile::tempdir().expect("a temporary folder");
            import(
                &data.join("dance-with-melody"),
                folder.path(),
                &ImportOptions::default(),
                |_| {},
            )
            .expect("the shared data imports");
            folder
        })
        .path()
}

fn dance(c: &mut Criterion) {
    let Some(data) = shared_data() else { return };
    let song = song(&data);
    let choreographer = Choreographer::builtin(Method::Choreography).expect("the built-in model");
    let out = tempfile::tempdir().expect("a temporary folder");
    let bvh_path = out.path().join("dance.bvh");
    let mut group = c.benchmark_group("dance");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10))
        .warm_up_time(Duration::from_secs(1));
    group.bench_function("mp3_204s_to_bvh_file", |b| {
        b.iter(|| {
            let dance = choreographer
                .dance(&song, &DanceOptions::default())
                .expect("dances");
            dance
                .motion
                .save(&bvh_path, &WriteOptions::default())
                .expect("writes");
            black_box(dance.steps.len())
        })
    });
    group.bench_function("features_stft755", |b| {
        b.iter(|| {
            audio_features::features_from_file(
                &song,
                &FeatureConfig::default(),
                &DecodeOptions::default(),
            )
            .expect("features")
        })
    });
    group.bench_function("rhythm_analysis", |b| {
        b.iter(|| {
            audio_features::rhythm::analyse_file(&song, &DecodeOptions::default()).expect("beats")
        })
    });
    group.finish();
}

fn library(c: &mut Criterion) {
    let Some(data) = shared_data() else { return };
    let data_set = imported_data_set(&data);
    let out = tempfile::tempdir().expect("a temporary folder");
    let mut group = c.benchmark_group("library");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(30))
        .warm_up_time(Duration::from_secs(1));
    group.bench_function("build_from_shared_data", |b| {
        b.iter(|| {
            train_choreography(data_set, out.path(), |_, _| ControlFlow::Continue(()))
                .expect("trains")
                .expect("not stopped")
        })
    });
    group.finish();
}

fn eval(c: &mut Criterion) {
    let Some(data) = shared_data() else { return };
    let data_set = imported_data_set(&data);
    let choreography = Choreographer::builtin(Method::Choreography).expect("the built-in model");
    let thesis = Choreographer::builtin(Method::Thesis).expect("the built-in network");
    let options = EvalOptions {
        split: Split::Val,
        choreography: Some(&choreography),
        thesis: Some(&thesis),
        generated: None,
        stretch_test: false,
        seed: 0,
        report: None,
        styles: &[],
        style_classifier: None,
    };
    let mut group = c.benchmark_group("eval");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(30))
        .warm_up_time(Duration::from_secs(1));
    group.bench_function("val_table", |b| {
        b.iter(|| evaluate_dances(data_set, &options, |_| {}).expect("evaluates"))
    });
    group.finish();
}

fn bvh(c: &mut Criterion) {
    let Some(data) = shared_data() else { return };
    let choreographer = Choreographer::builtin(Method::Choreography).expect("the built-in model");
    let dance = choreographer
        .dance(song(&data), &DanceOptions::default())
        .expect("dances")
        .motion;
    let options = WriteOptions::default();
    let text = dance.to_bvh_string(&options).expect("writes");
    let mut group = c.benchmark_group("bvh");
    group.throughput(Throughput::Bytes(text.len() as u64));
    group.bench_function("parse_dance_204s", |b| {
        b.iter(|| Bvh::parse(black_box(&text)).expect("parses"))
    });
    let mut buffer = Vec::with_capacity(text.len());
    group.bench_function("write_dance_204s", |b| {
        b.iter(|| {
            buffer.clear();
            black_box(&dance)
                .write(&mut buffer, &options)
                .expect("writes")
        })
    });
    group.finish();
}

criterion_group!(benches, dance, library, eval, bvh);
criterion_main!(benches);

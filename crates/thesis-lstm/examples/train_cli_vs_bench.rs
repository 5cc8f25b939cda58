//! Times `choreo train`'s path against the benchmark's, in one process, on the thesis
//! reproduction's shape: one sequence of 1323 frames of 755 features, 17 joints, the settings
//! of `docs/thesis-reproduction/config.toml` (whole sequence per step, batch 1).
//!
//! The CLI path is [`thesis_lstm::train`] as `choreo train --method thesis` calls it (through
//! `train_on_dataset`, which only loads the data first): normaliser, masked batches, dropout
//! seeded per step, gradient clipping, Adam, loss history, checkpoints, progress reports. The
//! benchmark path is `bench_model`'s loop (forward, MSE, backward, Adam) on the same model.
//! Prints the time from calling `train` to its first step's report (the better of two runs),
//! and the median time per step of both paths over two interleaved rounds
//! (`CHOREO_BENCH_VERBOSE=1` prints every step's time too).
//!
//! `cargo run --release -p choreo-thesis-lstm --example train_cli_vs_bench -- --steps 8`

use std::ops::ControlFlow;
use std::time::Instant;

use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Distribution, Tensor};
use thesis_lstm::{
    ChoreoConfig, DanceModel, Sequence, SkeletonHeader, TrainEvent, TrainOptions, TrainingData,
    default_device, train,
};

const FRAMES: usize = 1323;

fn median(mut times: Vec<f64>) -> f64 {
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// A BVH hierarchy of `joints` joints in one chain.
fn skeleton(joints: usize) -> SkeletonHeader {
    let mut text = String::from("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n");
    text += "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
    for j in 1..joints {
        text += &format!(
            "JOINT J{j}\n{{\n  OFFSET 0 1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
        );
    }
    text += "End Site\n{\n  OFFSET 0 1 0\n}\n";
    text += &"}\n".repeat(joints);
    SkeletonHeader::parse(&text).expect("a valid hierarchy")
}

/// Smooth features and unit quaternions that follow them, like a song and its dance.
fn sequence(input: usize, joints: usize) -> Sequence {
    let mut features = Vec::with_capacity(FRAMES * input);
    let mut targets = Vec::with_capacity(FRAMES * 4 * joints);
    for f in 0..FRAMES {
        let t = f as f32 / 26.0;
        features.extend((0..input).map(|k| (t * (1.0 + k as f32 * 0.01)).sin()));
        for j in 0..joints {
            let half = 0.3 * (t + j as f32).sin();
            targets.extend([0.0, 0.0, half.sin(), half.cos()]);
        }
    }
    Sequence::new(features, targets, FRAMES).expect("consistent sizes")
}

/// Runs `steps` steps of `train` and returns the time to the first step's report and the
/// intervals between the reports of consecutive steps.
fn cli_path(config: &ChoreoConfig, data: &TrainingData, steps: usize) -> (f64, Vec<f64>) {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let options = TrainOptions {
        max_steps: Some(steps),
        ..TrainOptions::default()
    };
    let start = Instant::now();
    let mut reports = Vec::new();
    train(dir.path(), data, config, &options, |p| {
        if p.event == TrainEvent::Step {
            reports.push(start.elapsed());
        }
        ControlFlow::Continue(())
    })
    .expect("training runs");
    let first = reports[0].as_secs_f64();
    let intervals = reports
        .windows(2)
        .map(|w| (w[1] - w[0]).as_secs_f64())
        .collect();
    (first, intervals)
}

/// `bench_model`'s training step on the same model and shape, `steps` times after a warm-up.
fn bench_path(config: &ChoreoConfig, steps: usize) -> Vec<f64> {
    // As `train` does (and `bench_model`).
    thesis_lstm::allocator::keep_freed_memory();
    let device = default_device().autodiff();
    device.seed(config.training.seed);
    let model_config = &config.model;
    let mut model = DanceModel::new(model_config, &device);
    let mut optimizer = AdamConfig::new().with_epsilon(1e-7).init();
    let x = Tensor::<3>::random(
        [1, FRAMES, model_config.input_dim],
        Distribution::Default,
        &device,
    );
    let y = Tensor::<3>::random(
        [1, FRAMES, model_config.output_dim()],
        Distribution::Default,
        &device,
    );
    let mut step = || {
        let start = Instant::now();
        let loss = (model.forward(x.clone()) - y.clone()).square().mean();
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        model = optimizer.step(config.training.learning_rate, model.clone(), grads);
        let _ = model.output.bias.as_ref().map(|b| b.val().into_data());
        start.elapsed()
    };
    let _ = step(); // warm-up, as the CLI path's first step is not counted either
    (0..steps).map(|_| step().as_secs_f64()).collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps: usize = args
        .iter()
        .position(|a| a == "--steps")
        .and_then(|i| args.get(i + 1)?.parse().ok())
        .unwrap_or(8);
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/thesis-reproduction/config.toml"
    );
    let text = std::fs::read_to_string(path).expect("the thesis reproduction config");
    let config: ChoreoConfig = toml::from_str(&text).expect("a choreo config");
    let data = TrainingData {
        train: vec![sequence(config.model.input_dim, config.model.joints)],
        validation: Vec::new(),
        skeleton: skeleton(config.model.joints),
    };

    // Two rounds of each, interleaved, so that a change in the machine's load hits both.
    let (mut firsts, mut cli, mut bench) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..2 {
        let (first, intervals) = cli_path(&config, &data, steps + 1);
        firsts.push(first);
        cli.extend(intervals);
        bench.extend(bench_path(&config, steps));
    }
    if std::env::var_os("CHOREO_BENCH_VERBOSE").is_some() {
        eprintln!("CLI steps {cli:.3?}\nbenchmark steps {bench:.3?}");
    }
    let (cli, bench) = (median(cli), median(bench));
    let first = firsts.iter().copied().fold(f64::INFINITY, f64::min);
    println!(
        "shape (1, {FRAMES}, {}), 2 rounds of {steps} steps each",
        config.model.input_dim
    );
    println!(
        "CLI path (thesis_lstm::train): start to first step reported {first:.3} s \
         (setup about {:.3} s before it)",
        first - cli
    );
    println!("CLI path per step (median):       {cli:.3} s");
    println!("benchmark path per step (median): {bench:.3} s");
    println!(
        "CLI / benchmark: {:.2} ({:+.0}%)",
        cli / bench,
        (cli / bench - 1.0) * 100.0
    );
}

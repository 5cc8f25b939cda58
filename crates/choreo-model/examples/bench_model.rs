//! Times the thesis model on the work the speed comparison uses and prints one JSON line:
//! inference over (1, 1299, 755), a training step (forward, backward, Adam) at (1, 1299, 755)
//! and at (16, 256, 755). Medians of `--repeats N` runs (default 3) after one warm-up.
//!
//! `cargo run --release -p choreo-model --example bench_model -- --repeats 3`
//! (`scripts/bench_model_vs_tensorflow.py` runs it next to TensorFlow).

use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Device, Distribution, Tensor};
use choreo_model::{DanceModel, ModelConfig, default_device};

fn median(mut times: Vec<f64>) -> f64 {
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn time_it(repeats: usize, mut work: impl FnMut()) -> f64 {
    work(); // warm-up: allocator pools, thread pools
    median(
        (0..repeats)
            .map(|_| {
                let start = Instant::now();
                work();
                start.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

fn inference(device: &Device, config: &ModelConfig, repeats: usize) -> f64 {
    let model = DanceModel::new(config, device);
    let x = Tensor::<3>::random([1, 1299, config.input_dim], Distribution::Default, device);
    time_it(repeats, || {
        let y = model.forward(x.clone());
        let _ = y.into_data();
    })
}

fn training_step(device: &Device, config: &ModelConfig, shape: [usize; 2], repeats: usize) -> f64 {
    let device = device.clone().autodiff();
    let mut model = DanceModel::new(config, &device);
    let mut optimizer = AdamConfig::new().with_epsilon(1e-7).init();
    let [batch, time] = shape;
    let x = Tensor::<3>::random(
        [batch, time, config.input_dim],
        Distribution::Default,
        &device,
    );
    let t = Tensor::<3>::random(
        [batch, time, config.output_dim()],
        Distribution::Default,
        &device,
    );
    time_it(repeats, || {
        let loss = (model.forward(x.clone()) - t.clone()).square().mean();
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        model = optimizer.step(0.006, model.clone(), grads);
        let _ = model.output.bias.as_ref().map(|b| b.val().into_data());
    })
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let repeats = args
        .iter()
        .position(|a| a == "--repeats")
        .and_then(|i| args.get(i + 1)?.parse().ok())
        .unwrap_or(3);
    let device = default_device();
    device.seed(0);
    let config = ModelConfig::new();
    let inference_s = inference(&device, &config, repeats);
    let train_1x1299_s = training_step(&device, &config, [1, 1299], repeats);
    let train_16x256_s = training_step(&device, &config, [16, 256], repeats);
    let backend = if cfg!(feature = "flex") {
        "flex"
    } else {
        "ndarray"
    };
    println!(
        "{{\"backend\": \"{backend}\", \"parameters\": {}, \"inference_1x1299_s\": {inference_s:.4}, \"train_step_1x1299_s\": {train_1x1299_s:.4}, \"train_step_16x256_s\": {train_16x256_s:.4}}}",
        DanceModel::new(&config, &device).num_params()
    );
}

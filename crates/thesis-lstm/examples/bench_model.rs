//! Times the thesis model on the work the speed comparison uses and prints one JSON line:
//! inference over (1, 1299, 755), a training step (forward, backward, Adam) at (1, 1299, 755)
//! and at (16, 256, 755), each with the GFLOP its matrix products take, the rate achieved
//! (GFLOP/s) and the threads its LSTM recurrence ran on. Medians of `--repeats N` runs (default 3) after one
//! warm-up. `--threads N` forces the recurrence's thread count (default: chosen by shape); the
//! large matrix products use every core either way (`RAYON_NUM_THREADS=1` stops that).
//! `--only NAME` (`inference_1x1299`, `train_step_1x1299`, `train_step_16x256`) times one.
//!
//! `cargo run --release -p choreo-thesis-lstm --example bench_model -- --repeats 3`
//! (`scripts/bench_model_vs_tensorflow.py` runs it next to TensorFlow).

use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Device, Distribution, Tensor};
use thesis_lstm::lstm_kernel;
use thesis_lstm::{DanceModel, ModelConfig, default_device};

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

/// Floating-point operations of the matrix products (2 per multiply-add) of a forward pass
/// over `batch x time` frames, and with `train` of its backward pass too (weight gradients of
/// every layer, input gradients of all but the first).
fn flops(config: &ModelConfig, batch: usize, time: usize, train: bool) -> f64 {
    let (input, hidden, output) = (config.input_dim, config.hidden, config.output_dim());
    let lstm = 4 * hidden * hidden; // one of the two products of an LSTM layer, per frame
    let forward = input * hidden + config.lstm_layers * 2 * lstm + hidden * output;
    // Input layer: weight gradient; LSTM: input, kernel, recurrent and recurrent-kernel
    // gradients; output layer: weight and input gradients.
    let backward = input * hidden + config.lstm_layers * 4 * lstm + 2 * hidden * output;
    let per_frame = if train { forward + backward } else { forward };
    2.0 * (batch * time * per_frame) as f64
}

fn inference(device: &Device, config: &ModelConfig, repeats: usize) -> f64 {
    // As `ThesisNetwork::predict` does.
    thesis_lstm::allocator::keep_freed_memory();
    let model = DanceModel::new(config, device);
    let x = Tensor::<3>::random([1, 1299, config.input_dim], Distribution::Default, device);
    time_it(repeats, || {
        let y = model.forward(x.clone());
        let _ = y.into_data();
    })
}

fn training_step(device: &Device, config: &ModelConfig, shape: [usize; 2], repeats: usize) -> f64 {
    // As `train` does.
    thesis_lstm::allocator::keep_freed_memory();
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

fn argument<T: std::str::FromStr>(args: &[String], name: &str) -> Option<T> {
    let i = args.iter().position(|a| a == name)?;
    args.get(i + 1)?.parse().ok()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let repeats = argument(&args, "--repeats").unwrap_or(3);
    lstm_kernel::set_threads(argument(&args, "--threads").unwrap_or(0));
    let device = default_device();
    device.seed(0);
    let config = ModelConfig::new();
    let start = Instant::now();
    let parameters = DanceModel::new(&config, &device).num_params();
    let construction_s = start.elapsed().as_secs_f64();

    let mut fields = vec![
        format!(
            "\"backend\": \"{}\"",
            if cfg!(feature = "flex") {
                "flex"
            } else {
                "ndarray"
            }
        ),
        format!("\"parameters\": {parameters}"),
        format!("\"construction_s\": {construction_s:.4}"),
    ];
    let works: [(&str, [usize; 2], bool); 3] = [
        ("inference_1x1299", [1, 1299], false),
        ("train_step_1x1299", [1, 1299], true),
        ("train_step_16x256", [16, 256], true),
    ];
    let only: Option<String> = argument(&args, "--only");
    for (name, [batch, time], train) in works {
        if only.as_ref().is_some_and(|only| only != name) {
            continue;
        }
        lstm_kernel::reset_threads_chosen();
        let seconds = if train {
            training_step(&device, &config, [batch, time], repeats)
        } else {
            inference(&device, &config, repeats)
        };
        let gflop = flops(&config, batch, time, train) / 1e9;
        // What the recurrences of these runs chose (batch 1 takes a second thread only while
        // a core is idle): "2", or "1-2" when it changed between them.
        let threads = match lstm_kernel::threads_chosen() {
            Some((fewest, most)) if fewest == most => format!("\"{most}\""),
            Some((fewest, most)) => format!("\"{fewest}-{most}\""),
            None => "null".to_string(),
        };
        fields.push(format!("\"{name}_s\": {seconds:.4}"));
        fields.push(format!("\"{name}_gflop\": {gflop:.3}"));
        fields.push(format!("\"{name}_gflops\": {:.1}", gflop / seconds));
        fields.push(format!("\"{name}_threads\": {threads}"));
    }
    println!("{{{}}}", fields.join(", "));
}

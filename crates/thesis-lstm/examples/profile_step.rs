//! Where a training step of the thesis network goes: the step's forward pass, backward pass
//! and Adam update (medians of `--repeats N`, default 7, after one warm-up), the CPU time per
//! step (Linux: all threads, from `/proc/self/stat`, 10-ms ticks), and the LSTM recurrence
//! alone (`lstm_kernel::forward` and `backward` on one layer's sizes, the fused kernel without
//! burn around it) times the number of layers. What is left of the step is burn's: the dense
//! layers, the input projections, dropout, the loss, Adam and the copies between them.
//!
//! `cargo run --release -p choreo-thesis-lstm --example profile_step -- --batch 16 --time 256`
//! (`--threads N` forces the recurrence's thread count, as in `bench_model`).

use std::time::Instant;

use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Distribution, Tensor};
use thesis_lstm::lstm_kernel::{self, Dims};
use thesis_lstm::{DanceModel, ModelConfig, default_device};

fn argument<T: std::str::FromStr>(args: &[String], name: &str) -> Option<T> {
    let i = args.iter().position(|a| a == name)?;
    args.get(i + 1)?.parse().ok()
}

fn median(mut times: Vec<f64>) -> f64 {
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// User plus system CPU seconds of this process so far, where Linux tells.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let fields: Vec<&str> = stat.rsplit(')').next()?.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i)?.parse::<f64>().ok();
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

/// Uniform values in `[-scale, scale)` from a fixed SplitMix64 stream.
fn pseudo_random(n: usize, seed: u32, scale: f32) -> Vec<f32> {
    let mut stream = random::SplitMix64::new(u64::from(seed));
    (0..n)
        .map(|_| ((stream.next_unit() - 0.5) * 2.0 * f64::from(scale)) as f32)
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let batch = argument(&args, "--batch").unwrap_or(16);
    let time = argument(&args, "--time").unwrap_or(256);
    let repeats = argument(&args, "--repeats").unwrap_or(7usize).max(1);
    lstm_kernel::set_threads(argument(&args, "--threads").unwrap_or(0));
    // As `train` does.
    thesis_lstm::allocator::keep_freed_memory();
    let config = ModelConfig::new();
    let device = default_device();
    device.seed(0);
    let device = device.autodiff();
    let mut model = DanceModel::new(&config, &device);
    let mut optimizer = AdamConfig::new().with_epsilon(1e-7).init();
    let x = Tensor::<3>::random(
        [batch, time, config.input_dim],
        Distribution::Default,
        &device,
    );
    let y = Tensor::<3>::random(
        [batch, time, config.output_dim()],
        Distribution::Default,
        &device,
    );

    let (mut forward, mut backward, mut adam, mut total) = (vec![], vec![], vec![], vec![]);
    let mut cpu_start = None;
    for step in 0..=repeats {
        if step == 1 {
            cpu_start = cpu_seconds();
        }
        let start = Instant::now();
        let loss = (model.forward(x.clone()) - y.clone()).square().mean();
        let _ = loss.clone().into_data();
        let forward_done = Instant::now();
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        let backward_done = Instant::now();
        model = optimizer.step(0.006, model.clone(), grads);
        let _ = model.output.bias.as_ref().map(|b| b.val().into_data());
        let done = Instant::now();
        if step > 0 {
            forward.push((forward_done - start).as_secs_f64());
            backward.push((backward_done - forward_done).as_secs_f64());
            adam.push((done - backward_done).as_secs_f64());
            total.push((done - start).as_secs_f64());
        }
    }
    let cpu = cpu_start
        .zip(cpu_seconds())
        .map(|(start, end)| (end - start) / repeats as f64);

    // The recurrence alone, on one layer's sizes.
    let hidden = config.hidden;
    let dims = Dims {
        batch,
        time,
        hidden,
    };
    let g = 4 * hidden;
    let projected = pseudo_random(batch * time * g, 1, 1.0);
    let recurrent = pseudo_random(hidden * g, 2, 0.05);
    let zeros = vec![0.0f32; batch * hidden];
    let d_states = pseudo_random(batch * time * 2 * hidden, 3, 0.01);
    let threads = lstm_kernel::threads_for(dims);
    let (mut kernel_forward, mut kernel_backward) = (vec![], vec![]);
    for _ in 0..=repeats {
        let start = Instant::now();
        let states =
            lstm_kernel::forward(dims, projected.clone(), &recurrent, &zeros, &zeros, threads);
        let forward_done = Instant::now();
        let grads = lstm_kernel::backward(
            dims, &states, &recurrent, &zeros, &zeros, &d_states, threads,
        );
        std::hint::black_box(grads);
        kernel_forward.push((forward_done - start).as_secs_f64());
        kernel_backward.push(forward_done.elapsed().as_secs_f64());
    }
    let layers = config.lstm_layers as f64;
    let (kernel_forward, kernel_backward) = (median(kernel_forward), median(kernel_backward));

    let (forward, backward, adam, total) = (
        median(forward),
        median(backward),
        median(adam),
        median(total),
    );
    println!("training step ({batch}, {time}), medians of {repeats}:");
    println!(
        "  forward {forward:.4} s, backward {backward:.4} s, Adam {adam:.4} s, step {total:.4} s"
    );
    if let Some(cpu) = cpu {
        println!(
            "  CPU time per step {cpu:.3} s ({:.2} cores busy)",
            cpu / total
        );
    }
    println!(
        "LSTM recurrence alone ({threads} threads), x {layers}: forward {:.4} s, backward {:.4} s \
         ({:.0}% and {:.0}% of the step's passes)",
        layers * kernel_forward,
        layers * kernel_backward,
        100.0 * layers * kernel_forward / forward,
        100.0 * layers * kernel_backward / backward,
    );
}

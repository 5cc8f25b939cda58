//! Criterion benchmarks of the thesis model on the three shapes of the TensorFlow comparison
//! (`scripts/bench_model_vs_tensorflow.py`): inference over (1, 1299, 755), and a training
//! step (forward, backward, Adam) at (1, 1299, 755) and at (16, 256, 755); plus inference
//! over (1, 256, 755).

use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Distribution, Tensor};
use criterion::{Criterion, criterion_group, criterion_main};
use thesis_lstm::{DanceModel, ModelConfig, default_device};

fn forward(c: &mut Criterion) {
    // As `ThesisNetwork::predict` does.
    thesis_lstm::allocator::keep_freed_memory();
    let device = default_device();
    device.seed(0);
    let config = ModelConfig::new();
    let model = DanceModel::new(&config, &device);
    let mut group = c.benchmark_group("forward");
    group.sample_size(10);
    for frames in [256usize, 1299] {
        let x = Tensor::<3>::random(
            [1, frames, config.input_dim],
            Distribution::Default,
            &device,
        );
        group.bench_function(format!("thesis_1x{frames}x755"), |b| {
            b.iter(|| model.forward(x.clone()).into_data())
        });
    }
    group.finish();
}

fn train_step(c: &mut Criterion) {
    // As `train` does.
    thesis_lstm::allocator::keep_freed_memory();
    let device = default_device().autodiff();
    device.seed(0);
    let config = ModelConfig::new();
    let mut group = c.benchmark_group("train_step");
    group.sample_size(10);
    for [batch, frames] in [[1usize, 1299], [16, 256]] {
        let mut model = DanceModel::new(&config, &device);
        let mut optimizer = AdamConfig::new().with_epsilon(1e-7).init();
        let x = Tensor::<3>::random(
            [batch, frames, config.input_dim],
            Distribution::Default,
            &device,
        );
        let y = Tensor::<3>::random(
            [batch, frames, config.output_dim()],
            Distribution::Default,
            &device,
        );
        group.bench_function(format!("thesis_{batch}x{frames}x755"), |b| {
            b.iter(|| {
                let loss = (model.forward(x.clone()) - y.clone()).square().mean();
                let grads = GradientsParams::from_grads(loss.backward(), &model);
                model = optimizer.step(0.006, model.clone(), grads);
                model.output.weight.val().into_data()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, forward, train_step);
criterion_main!(benches);

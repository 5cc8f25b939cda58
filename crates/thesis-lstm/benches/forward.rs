//! Criterion benchmark of the thesis model's forward pass (inference, no autodiff).

use burn::tensor::{Distribution, Tensor};
use criterion::{Criterion, criterion_group, criterion_main};
use thesis_lstm::{DanceModel, ModelConfig, default_device};

fn forward(c: &mut Criterion) {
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

criterion_group!(benches, forward);
criterion_main!(benches);

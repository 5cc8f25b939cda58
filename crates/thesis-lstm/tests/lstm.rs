//! The Keras-layout LSTM against a plain f64 implementation of the LSTM equations, and the
//! thesis parameter count.

use burn::module::Module;
use burn::tensor::{Tensor, TensorData};
use thesis_lstm::lstm::{KerasLstm, LstmState};
use thesis_lstm::{DanceModel, ModelConfig, default_device};

fn values<const D: usize>(t: Tensor<D>) -> Vec<f64> {
    t.into_data()
        .try_into_vec::<f32>()
        .unwrap()
        .into_iter()
        .map(f64::from)
        .collect()
}

fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

/// h, c per step for one batch row, straight from the equations:
/// z = x W + h U + b; i, f, o = sigmoid; g = tanh; c = f c + i g; h = o tanh(c).
fn reference(
    x: &[f64],
    time: usize,
    input: usize,
    hidden: usize,
    w: &[f64],
    u: &[f64],
    b: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let mut h = vec![0.0; hidden];
    let mut c = vec![0.0; hidden];
    let mut outputs = Vec::new();
    for t in 0..time {
        let mut z = b.to_vec();
        for (k, zk) in z.iter_mut().enumerate() {
            for i in 0..input {
                *zk += x[t * input + i] * w[i * 4 * hidden + k];
            }
            for j in 0..hidden {
                *zk += h[j] * u[j * 4 * hidden + k];
            }
        }
        for j in 0..hidden {
            let i_gate = sigmoid(z[j]);
            let f_gate = sigmoid(z[hidden + j]);
            let g = z[2 * hidden + j].tanh();
            let o_gate = sigmoid(z[3 * hidden + j]);
            c[j] = f_gate * c[j] + i_gate * g;
            h[j] = o_gate * c[j].tanh();
        }
        outputs.extend_from_slice(&h);
    }
    (outputs, c)
}

#[test]
fn lstm_matches_the_equations_in_f64() {
    let device = default_device();
    device.seed(7);
    let (batch, time, input, hidden) = (2, 11, 3, 4);
    let mut layer = KerasLstm::new(input, hidden, &device);
    // Non-trivial biases so that every gate's bias is exercised.
    let bias: Vec<f32> = (0..4 * hidden)
        .map(|k| (k as f32 * 0.37).sin() * 0.5)
        .collect();
    layer.bias = burn::module::Param::from_tensor(Tensor::from_data(
        TensorData::new(bias, [4 * hidden]),
        &device,
    ));
    let x: Vec<f32> = (0..batch * time * input)
        .map(|k| ((k as f32) * 0.71).cos() * 1.5)
        .collect();
    let input_tensor =
        Tensor::<3>::from_data(TensorData::new(x.clone(), [batch, time, input]), &device);
    let (out, state) = layer.forward(input_tensor, None);
    let out = values(out);
    let cell = values(state.cell);
    let w = values(layer.kernel.val());
    let u = values(layer.recurrent_kernel.val());
    let b = values(layer.bias.val());
    for row in 0..batch {
        let xs: Vec<f64> = x[row * time * input..(row + 1) * time * input]
            .iter()
            .map(|&v| f64::from(v))
            .collect();
        let (expected, expected_cell) = reference(&xs, time, input, hidden, &w, &u, &b);
        let got = &out[row * time * hidden..(row + 1) * time * hidden];
        for (g, e) in got.iter().zip(&expected) {
            assert!((g - e).abs() < 1e-5, "hidden {g} vs reference {e}");
        }
        for (g, e) in cell[row * hidden..(row + 1) * hidden]
            .iter()
            .zip(&expected_cell)
        {
            assert!((g - e).abs() < 1e-5, "cell {g} vs reference {e}");
        }
    }
}

#[test]
fn running_in_two_chunks_with_state_equals_one_pass() {
    let device = default_device();
    device.seed(3);
    let layer = KerasLstm::new(3, 5, &device);
    let x = Tensor::<3>::random([1, 20, 3], burn::tensor::Distribution::Default, &device);
    let (whole, _) = layer.forward(x.clone(), None);
    let (first, state) = layer.forward(x.clone().slice([0..1, 0..7, 0..3]), None);
    let state = LstmState {
        hidden: state.hidden,
        cell: state.cell,
    };
    let (second, _) = layer.forward(x.slice([0..1, 7..20, 0..3]), Some(state));
    let chunked = values(Tensor::cat(vec![first, second], 1));
    for (a, b) in values(whole).iter().zip(&chunked) {
        assert!((a - b).abs() < 1e-6);
    }
}

#[test]
fn thesis_model_has_the_keras_parameter_count() {
    // Keras: Dense 755*300+300, 3 x LSTM 4*(300*300 + 300*300 + 300), Dense 300*100+100.
    let expected = 755 * 300 + 300 + 3 * 4 * (300 * 300 + 300 * 300 + 300) + 300 * 100 + 100;
    assert_eq!(expected, 2_420_500);
    let model = DanceModel::new(&ModelConfig::new(), &default_device());
    assert_eq!(model.num_params(), expected);
}

#[test]
fn fused_kernel_and_composed_layer_agree_in_outputs_and_gradients() {
    let device = default_device().autodiff();
    device.seed(11);
    let (batch, time, input, hidden) = (3, 9, 4, 5);
    let layer = KerasLstm::new(input, hidden, &device);
    let x = Tensor::<3>::random(
        [batch, time, input],
        burn::tensor::Distribution::Default,
        &device,
    )
    .require_grad();
    let h0 = Tensor::<2>::random(
        [batch, hidden],
        burn::tensor::Distribution::Default,
        &device,
    )
    .require_grad();
    let c0 = Tensor::<2>::random(
        [batch, hidden],
        burn::tensor::Distribution::Default,
        &device,
    )
    .require_grad();
    // A loss that weighs every output and the final cell differently.
    let weights = Tensor::<3>::random(
        [batch, time, hidden],
        burn::tensor::Distribution::Default,
        &device,
    );
    let loss = |(out, state): (Tensor<3>, LstmState)| {
        (out * weights.clone()).sum() + state.cell.mul_scalar(0.7).sum()
    };
    let start = || {
        Some(LstmState {
            hidden: h0.clone(),
            cell: c0.clone(),
        })
    };
    let fused = loss(layer.forward(x.clone(), start()));
    let composed = loss(layer.forward_composed(x.clone(), start()));
    let (f, c) = (values(fused.clone()), values(composed.clone()));
    assert!(
        (f[0] - c[0]).abs() < 1e-4 * (1.0 + c[0].abs()),
        "{f:?} vs {c:?}"
    );

    let fused_grads = fused.backward();
    let composed_grads = composed.backward();
    let close = |name: &str, a: Vec<f64>, b: Vec<f64>| {
        assert_eq!(a.len(), b.len(), "{name}");
        let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert!(
                (x - y).abs() < 1e-4 * (1.0 + scale),
                "{name}[{i}]: {x} vs {y}"
            );
        }
    };
    let grad = |t: &Tensor<2>, g: &burn::tensor::Gradients| values(t.grad(g).unwrap());
    close(
        "input",
        values(x.grad(&fused_grads).unwrap()),
        values(x.grad(&composed_grads).unwrap()),
    );
    close("h0", grad(&h0, &fused_grads), grad(&h0, &composed_grads));
    close("c0", grad(&c0, &fused_grads), grad(&c0, &composed_grads));
    let kernel = layer.recurrent_kernel.val();
    close(
        "recurrent kernel",
        grad(&kernel, &fused_grads),
        grad(&kernel, &composed_grads),
    );
    let bias = layer.bias.val();
    close(
        "bias",
        values(bias.grad(&fused_grads).unwrap()),
        values(bias.grad(&composed_grads).unwrap()),
    );
}

/// Tests that force the kernel's thread count take turns (the setting is process-wide).
static THREAD_SETTING: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// The fused kernel on every threaded path (batch rows split, hidden units split, one thread)
/// against the composed reference, outputs and gradients.
#[test]
fn fused_kernel_matches_the_composed_layer_on_one_and_two_threads() {
    let _turn = THREAD_SETTING.lock().unwrap_or_else(|e| e.into_inner());
    let device = default_device().autodiff();
    for (batch, threads) in [(1, 1), (1, 2), (4, 1), (4, 2), (3, 2)] {
        device.seed(21);
        let (time, input, hidden) = (13, 4, 70);
        let layer = KerasLstm::new(input, hidden, &device);
        let x = Tensor::<3>::random(
            [batch, time, input],
            burn::tensor::Distribution::Default,
            &device,
        )
        .require_grad();
        let weights = Tensor::<3>::random(
            [batch, time, hidden],
            burn::tensor::Distribution::Default,
            &device,
        );
        let loss = |(out, state): (Tensor<3>, LstmState)| {
            (out * weights.clone()).sum() + state.cell.sum() + state.hidden.mul_scalar(0.3).sum()
        };
        thesis_lstm::lstm_kernel::set_threads(threads);
        let fused = loss(layer.forward(x.clone(), None));
        let fused_grads = fused.backward();
        thesis_lstm::lstm_kernel::set_threads(0);
        let composed = loss(layer.forward_composed(x.clone(), None));
        let composed_grads = composed.backward();
        let case = format!("batch {batch}, {threads} threads");
        let (f, c) = (values(fused)[0], values(composed)[0]);
        assert!((f - c).abs() < 1e-4 * (1.0 + c.abs()), "{case}: {f} vs {c}");
        let close = |name: &str, a: Vec<f64>, b: Vec<f64>| {
            let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (i, (x, y)) in a.iter().zip(&b).enumerate() {
                assert!(
                    (x - y).abs() < 1e-4 * (1.0 + scale),
                    "{case}, {name}[{i}]: {x} vs {y}"
                );
            }
        };
        close(
            "input",
            values(x.grad(&fused_grads).unwrap()),
            values(x.grad(&composed_grads).unwrap()),
        );
        let kernel = layer.recurrent_kernel.val();
        close(
            "recurrent kernel",
            values(kernel.grad(&fused_grads).unwrap()),
            values(kernel.grad(&composed_grads).unwrap()),
        );
    }
}

/// Keras's initialisers: Glorot-uniform kernel, orthogonal recurrent kernel (orthonormal
/// rows, as `[H, 4H]` has fewer rows than columns), zero biases but the forget gate's at one;
/// and the thesis network is built in well under the 14 s burn's initialisers took.
#[test]
fn layers_start_as_keras_initialises_them_and_quickly() {
    let device = default_device();
    device.seed(5);
    let (input, hidden) = (40, 30);
    let layer = KerasLstm::new(input, hidden, &device);
    let u = values(layer.recurrent_kernel.val());
    for a in 0..hidden {
        for b in 0..hidden {
            let dot: f64 = (0..4 * hidden)
                .map(|k| u[a * 4 * hidden + k] * u[b * 4 * hidden + k])
                .sum();
            let expected = if a == b { 1.0 } else { 0.0 };
            assert!((dot - expected).abs() < 1e-5, "rows {a}, {b}: {dot}");
        }
    }
    let limit = (6.0 / (input + 4 * hidden) as f64).sqrt();
    let w = values(layer.kernel.val());
    assert!(w.iter().all(|v| v.abs() <= limit));
    // Uniform on [-limit, limit]: variance limit² / 3.
    let variance = w.iter().map(|v| v * v).sum::<f64>() / w.len() as f64;
    assert!(
        (variance / (limit * limit / 3.0) - 1.0).abs() < 0.1,
        "{variance}"
    );
    let bias = values(layer.bias.val());
    for (k, b) in bias.iter().enumerate() {
        let forget = (hidden..2 * hidden).contains(&k);
        assert_eq!(*b, if forget { 1.0 } else { 0.0 }, "bias[{k}]");
    }

    let start = std::time::Instant::now();
    let model = DanceModel::new(&ModelConfig::new(), &device);
    let _ = values(model.lstm[2].recurrent_kernel.val());
    let seconds = start.elapsed().as_secs_f64();
    // About 0.2 s on a busy 2-core machine; the bound leaves room for a busier one.
    assert!(
        seconds < 3.0,
        "building the thesis network took {seconds} s"
    );
}

/// Batch 1 runs on one or two threads depending on whether a core is idle at that moment
/// (`lstm_kernel::threads_for`), so both must give the same bits: a dance or a training run
/// may not depend on what else the machine was doing.
#[test]
fn batch_one_gives_the_same_bits_on_one_and_two_threads() {
    let _turn = THREAD_SETTING.lock().unwrap_or_else(|e| e.into_inner());
    let device = default_device().autodiff();
    // One layer and one input for both runs (other tests draw from the device's generator
    // meanwhile). The thesis's width, so that the units split unevenly against the vector
    // lanes.
    let (time, input, hidden) = (9, 6, 300);
    let layer = KerasLstm::new(input, hidden, &device);
    let x = Tensor::<3>::random(
        [1, time, input],
        burn::tensor::Distribution::Default,
        &device,
    );
    let run = |threads: usize| {
        let x = x.clone().require_grad();
        thesis_lstm::lstm_kernel::set_threads(threads);
        let (out, state) = layer.forward(x.clone(), None);
        let loss = out.clone().powi_scalar(2).sum() + state.cell.sum();
        let grads = loss.backward();
        thesis_lstm::lstm_kernel::set_threads(0);
        let bits = |v: Vec<f64>| v.into_iter().map(f64::to_bits).collect::<Vec<_>>();
        (
            bits(values(out)),
            bits(values(x.grad(&grads).unwrap())),
            bits(values(layer.recurrent_kernel.val().grad(&grads).unwrap())),
        )
    };
    let (one, two) = (run(1), run(2));
    assert!(one.0 == two.0, "outputs differ");
    assert!(one.1 == two.1, "input gradients differ");
    assert!(one.2 == two.2, "recurrent kernel gradients differ");
}

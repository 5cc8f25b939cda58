//! The Keras-layout LSTM against a plain f64 implementation of the LSTM equations, and the
//! thesis parameter count.

use burn::module::Module;
use burn::tensor::{Tensor, TensorData};
use choreo_model::lstm::{KerasLstm, LstmState};
use choreo_model::{DanceModel, ModelConfig, default_device};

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

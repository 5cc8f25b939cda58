//! A Keras-layout LSTM layer, written for speed on CPU backends.
//!
//! burn's `nn::Lstm` projects the input inside the time loop with eight small matmuls per step,
//! and the backward of each per-step slice allocates a zero tensor as large as the whole
//! sequence, so training cost grows with the square of the sequence length. This layer
//! projects all frames with one matmul and runs the recurrence in a fused kernel with its own
//! backward pass ([`crate::lstm_kernel`], wired into burn by [`crate::lstm_op`]).
//! [`KerasLstm::forward_composed`] is the same layer built from burn tensor operations: one
//! fused `[H, 4H]` recurrent matmul per step, the projected input sliced in blocks of about
//! `sqrt(T)` steps so that the zero tensors of the slice backwards total `O(T^1.5)`; it is the
//! reference the kernel is tested against.
//!
//! The parameters are Keras's: `kernel [input, 4H]`, `recurrent_kernel [H, 4H]` and a single
//! `bias [4H]`, gates in the order input, forget, cell, output.

use burn::module::{Module, Param};
use burn::nn::Initializer;
use burn::tensor::activation::sigmoid;
use burn::tensor::{Device, Distribution, Tensor, TensorData};

use crate::lstm_op::{self, lstm_states};

/// The recurrent state of an [`KerasLstm`] layer: hidden and cell, each `[batch, hidden]`.
#[derive(Clone, Debug)]
pub struct LstmState {
    /// The hidden state `h`, the layer's last output.
    pub hidden: Tensor<2>,
    /// The cell state `c`.
    pub cell: Tensor<2>,
}

/// One LSTM layer with Keras's parameter layout (one bias per gate).
#[derive(Module, Debug)]
pub struct KerasLstm {
    /// Input weights `[input, 4 * hidden]`, gates `i, f, c, o` side by side.
    pub kernel: Param<Tensor<2>>,
    /// Recurrent weights `[hidden, 4 * hidden]`.
    pub recurrent_kernel: Param<Tensor<2>>,
    /// Gate biases `[4 * hidden]`.
    pub bias: Param<Tensor<1>>,
}

impl KerasLstm {
    /// A layer initialised like Keras: Glorot-uniform kernel, orthogonal recurrent kernel, zero
    /// biases except the forget gate's, which start at one.
    pub fn new(input: usize, hidden: usize, device: &Device) -> Self {
        let kernel = Initializer::XavierUniform { gain: 1.0 }.init_with(
            [input, 4 * hidden],
            Some(input),
            Some(4 * hidden),
            device,
        );
        let recurrent_kernel = Param::from_tensor(orthogonal(hidden, 4 * hidden, device));
        let mut bias = vec![0.0f32; 4 * hidden];
        bias[hidden..2 * hidden].fill(1.0);
        let bias = Tensor::from_data(TensorData::new(bias, [4 * hidden]), device);
        Self {
            kernel,
            recurrent_kernel,
            bias: Param::from_tensor(bias),
        }
    }

    /// Width of the hidden state.
    pub fn hidden_size(&self) -> usize {
        let [hidden, _] = self.recurrent_kernel.shape().dims();
        hidden
    }

    /// Runs the layer over `input [batch, time, features]`, starting from `state` (zeros when
    /// `None`), and returns the hidden states of every step `[batch, time, hidden]` and the
    /// final state.
    ///
    /// On CPU devices the recurrence runs in the fused kernel of [`crate::lstm_op`], which has
    /// its own backward pass; elsewhere (GPUs) it is [`forward_composed`](Self::forward_composed),
    /// the same layer written with burn's tensor operations (the reference the kernel is tested
    /// against).
    pub fn forward(&self, input: Tensor<3>, state: Option<LstmState>) -> (Tensor<3>, LstmState) {
        if !lstm_op::runs_on(&input.device()) {
            return self.forward_composed(input, state);
        }
        let [batch, time, _] = input.dims();
        let hidden = self.hidden_size();
        // The bias is added in the kernel (see `lstm_op`).
        let projected = self.input_product(input);
        let device = projected.device();
        let LstmState {
            hidden: h0,
            cell: c0,
        } = state.unwrap_or_else(|| zero_state(batch, hidden, &device));
        if time == 0 {
            return (
                Tensor::zeros([batch, 0, hidden], &device),
                LstmState {
                    hidden: h0,
                    cell: c0,
                },
            );
        }
        let states = lstm_states(
            projected,
            self.recurrent_kernel.val(),
            self.bias.val(),
            h0,
            c0,
        );
        let output = states.clone().slice([0..batch, 0..time, 0..hidden]);
        let last = |range: std::ops::Range<usize>| {
            states
                .clone()
                .slice([0..batch, time - 1..time, range])
                .reshape([batch, hidden])
        };
        let final_state = LstmState {
            hidden: last(0..hidden),
            cell: last(hidden..2 * hidden),
        };
        (output, final_state)
    }

    /// The input projection of every frame plus the bias: the gates' pre-activations without
    /// the recurrent term, `[batch, time, 4 * hidden]`.
    fn project(&self, input: Tensor<3>) -> Tensor<3> {
        self.input_product(input) + self.bias.val().unsqueeze::<3>()
    }

    /// The input projection of every frame, `input · kernel`, `[batch, time, 4 * hidden]`.
    fn input_product(&self, input: Tensor<3>) -> Tensor<3> {
        let [batch, time, features] = input.dims();
        let product = input
            .reshape([batch * time, features])
            .matmul(self.kernel.val());
        product.reshape([batch, time, 4 * self.hidden_size()])
    }

    /// [`forward`](Self::forward) composed of burn tensor operations, one small graph per step
    /// (slow to train, see the module docs; kept as the reference implementation).
    pub fn forward_composed(
        &self,
        input: Tensor<3>,
        state: Option<LstmState>,
    ) -> (Tensor<3>, LstmState) {
        let [batch, time, _] = input.dims();
        let hidden = self.hidden_size();
        let projected = self.project(input);
        let device = projected.device();
        let LstmState {
            hidden: mut h,
            cell: mut c,
        } = state.unwrap_or_else(|| zero_state(batch, hidden, &device));
        let recurrent = self.recurrent_kernel.val();
        let block = block_length(time);
        let mut blocks = Vec::with_capacity(time.div_ceil(block.max(1)));
        for start in (0..time).step_by(block.max(1)) {
            let len = block.min(time - start);
            let chunk = projected
                .clone()
                .slice([0..batch, start..start + len, 0..4 * hidden]);
            let mut steps = Vec::with_capacity(len);
            for step in 0..len {
                let x = chunk
                    .clone()
                    .slice([0..batch, step..step + 1, 0..4 * hidden])
                    .reshape([batch, 4 * hidden]);
                let gates = x + h.matmul(recurrent.clone());
                (h, c) = cell_step(gates, c, batch, hidden);
                steps.push(h.clone().unsqueeze_dim::<3>(1));
            }
            blocks.push(Tensor::cat(steps, 1));
        }
        let output = if blocks.is_empty() {
            Tensor::zeros([batch, 0, hidden], &device)
        } else {
            Tensor::cat(blocks, 1)
        };
        (output, LstmState { hidden: h, cell: c })
    }
}

/// Keras's (and burn's) orthogonal initialiser for a `[rows, cols]` matrix: the Q factor of a
/// standard normal matrix, with the signs that make R's diagonal positive, which is what
/// Gram-Schmidt on the rows (or, for a tall matrix, the columns) gives directly. Done on a plain
/// `f64` buffer: burn's `Initializer::Orthogonal`, a QR decomposition in tensor operations,
/// took about 4 s per `[300, 1200]` layer (14 s to build the thesis network).
fn orthogonal(rows: usize, cols: usize, device: &Device) -> Tensor<2> {
    let normal = Tensor::<2>::random([rows, cols], Distribution::Normal(0.0, 1.0), device);
    let normal: Vec<f64> = normal
        .into_data()
        .convert::<f64>()
        .try_into_vec::<f64>()
        .expect("converted to f64 above");
    let values = if rows <= cols {
        orthonormal_rows(normal, rows, cols)
    } else {
        let columns = orthonormal_rows(transpose(&normal, rows, cols), cols, rows);
        transpose(&columns, cols, rows)
    };
    let values: Vec<f32> = values.into_iter().map(|v| v as f32).collect();
    Tensor::from_data(TensorData::new(values, [rows, cols]), device)
}

/// Gram-Schmidt on the `rows` rows (of `cols`, `rows <= cols`) of a row-major matrix; each row
/// is orthogonalised twice against the earlier ones, which keeps the result orthonormal to
/// rounding error where one pass would not.
fn orthonormal_rows(mut values: Vec<f64>, rows: usize, cols: usize) -> Vec<f64> {
    for r in 0..rows {
        let (done, rest) = values.split_at_mut(r * cols);
        let row = &mut rest[..cols];
        for _ in 0..2 {
            for q in done.chunks_exact(cols) {
                let dot = dot(q, row);
                row.iter_mut().zip(q).for_each(|(v, a)| *v -= dot * a);
            }
        }
        let norm = row.iter().map(|v| v * v).sum::<f64>().sqrt();
        row.iter_mut().for_each(|v| *v /= norm);
    }
    values
}

/// A dot product in eight independent sums, which the compiler vectorises (one running sum
/// would wait for every addition in turn).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut sums = [0.0f64; 8];
    let (a_chunks, b_chunks) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f64 = a_chunks
        .remainder()
        .iter()
        .zip(b_chunks.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in a_chunks.zip(b_chunks) {
        for k in 0..8 {
            sums[k] += x[k] * y[k];
        }
    }
    sums.iter().sum::<f64>() + tail
}

fn transpose(values: &[f64], rows: usize, cols: usize) -> Vec<f64> {
    (0..cols * rows)
        .map(|i| values[(i % rows) * cols + i / rows])
        .collect()
}

fn zero_state(batch: usize, hidden: usize, device: &Device) -> LstmState {
    LstmState {
        hidden: Tensor::zeros([batch, hidden], device),
        cell: Tensor::zeros([batch, hidden], device),
    }
}

/// About `sqrt(time)` steps per block balances the two levels of slicing.
fn block_length(time: usize) -> usize {
    ((time as f64).sqrt().ceil() as usize).max(1)
}

/// The LSTM equations for one step from the pre-activations `gates [batch, 4 * hidden]`.
fn cell_step(
    gates: Tensor<2>,
    cell: Tensor<2>,
    batch: usize,
    hidden: usize,
) -> (Tensor<2>, Tensor<2>) {
    let gate = |k: usize| {
        gates
            .clone()
            .slice([0..batch, k * hidden..(k + 1) * hidden])
    };
    let input_gate = sigmoid(gate(0));
    let forget_gate = sigmoid(gate(1));
    let candidate = gate(2).tanh();
    let output_gate = sigmoid(gate(3));
    let cell = forget_gate * cell + input_gate * candidate;
    let hidden_state = output_gate * cell.clone().tanh();
    (hidden_state, cell)
}

//! The fused LSTM recurrence ([`crate::lstm_kernel`]) as a burn operation with its own
//! backward pass, through burn's backend-extension mechanism.
//!
//! `lstm_states(projected [B, T, 4H], recurrent [H, 4H], hidden0 [B, H], cell0 [B, H])`
//! returns `[B, T, 2H]`, every step's hidden state then cell state. Returning the cell states
//! too keeps the operation single-output (what burn's `Backward` supports) while still giving
//! the caller the final state for chunked generation.

use std::sync::Arc;

use burn::backend::autodiff::Autodiff;
use burn::backend::autodiff::checkpoint::{base::Checkpointer, strategy::CheckpointStrategy};
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::tensor::FloatTensor;
use burn::backend::{Backend, Dispatch, DispatchDevice, TensorMetadata, backend_extension};
use burn::tensor::{Device, Tensor, TensorData, read_sync};

use crate::lstm_kernel::{self, Dims, Forward};

/// Backends that run the fused LSTM recurrence: the CPU ones (see [`runs_on`]).
#[backend_extension(
    Flex: cfg(feature = "flex"),
    NdArray: cfg(feature = "ndarray"),
    Autodiff,
)]
pub trait LstmBackend: Backend {
    /// Every step's `[h, c]` `[B, T, 2H]` of the recurrence from `hidden0`, `cell0`.
    fn lstm_states(
        projected: FloatTensor<Self>,
        recurrent: FloatTensor<Self>,
        hidden0: FloatTensor<Self>,
        cell0: FloatTensor<Self>,
    ) -> FloatTensor<Self> {
        let (inputs, forward) = Inputs::<Self>::read(projected, recurrent, hidden0, cell0).run();
        inputs.states_tensor(forward.states)
    }
}

#[cfg(feature = "flex")]
impl LstmBackend for burn::backend::Flex {}

#[cfg(feature = "ndarray")]
impl LstmBackend for burn::backend::NdArray {}

impl<B: Backend, C: CheckpointStrategy> LstmBackend for Autodiff<B, C> {
    fn lstm_states(
        projected: FloatTensor<Self>,
        recurrent: FloatTensor<Self>,
        hidden0: FloatTensor<Self>,
        cell0: FloatTensor<Self>,
    ) -> FloatTensor<Self> {
        let nodes = [
            projected.node(),
            recurrent.node(),
            hidden0.node(),
            cell0.node(),
        ];
        let inputs = Inputs::<B>::read(
            projected.into_primitive(),
            recurrent.into_primitive(),
            hidden0.into_primitive(),
            cell0.into_primitive(),
        );
        let (inputs, forward) = inputs.run();
        let output = inputs.states_tensor(forward.states.clone());
        match LstmBackward.prepare::<C>(nodes).compute_bound().stateful() {
            OpsKind::Tracked(prep) => prep.finish(
                LstmState {
                    dims: inputs.dims,
                    forward: Arc::new(forward),
                    recurrent: Arc::new(inputs.recurrent),
                    hidden0: Arc::new(inputs.hidden0),
                    cell0: Arc::new(inputs.cell0),
                },
                output,
            ),
            OpsKind::UnTracked(prep) => prep.finish(output),
        }
    }
}

/// What the backward pass keeps of the forward pass (shared, never copied).
#[derive(Clone, Debug)]
struct LstmState {
    dims: Dims,
    forward: Arc<Forward>,
    recurrent: Arc<Vec<f32>>,
    hidden0: Arc<Vec<f32>>,
    cell0: Arc<Vec<f32>>,
}

#[derive(Debug)]
struct LstmBackward;

impl<B: Backend> Backward<B, 4> for LstmBackward {
    type State = LstmState;

    fn backward(self, ops: Ops<Self::State, 4>, grads: &mut Gradients, _: &mut Checkpointer) {
        let d_states = grads.consume::<B>(&ops.node);
        let device = d_states.device();
        let d_states = to_vec::<B>(d_states);
        let LstmState {
            dims,
            forward,
            recurrent,
            hidden0,
            cell0,
        } = ops.state;
        let threads = lstm_kernel::threads_for(dims);
        let g = lstm_kernel::backward(
            dims, &forward, &recurrent, &hidden0, &cell0, &d_states, threads,
        );
        let (b, t, h) = (dims.batch, dims.time, dims.hidden);
        let [projected, recurrent, hidden0, cell0] = ops.parents;
        if let Some(node) = projected {
            grads.register::<B>(
                node.id,
                to_tensor::<B, _>(g.projected, [b, t, 4 * h], &device),
            );
        }
        if let Some(node) = recurrent {
            grads.register::<B>(node.id, to_tensor::<B, _>(g.recurrent, [h, 4 * h], &device));
        }
        if let Some(node) = hidden0 {
            grads.register::<B>(node.id, to_tensor::<B, _>(g.hidden0, [b, h], &device));
        }
        if let Some(node) = cell0 {
            grads.register::<B>(node.id, to_tensor::<B, _>(g.cell0, [b, h], &device));
        }
    }
}

/// The four inputs as `f32` buffers, with their sizes checked against each other.
struct Inputs<B: Backend> {
    dims: Dims,
    device: B::Device,
    projected: Vec<f32>,
    recurrent: Vec<f32>,
    hidden0: Vec<f32>,
    cell0: Vec<f32>,
}

impl<B: Backend> Inputs<B> {
    fn read(
        projected: FloatTensor<B>,
        recurrent: FloatTensor<B>,
        hidden0: FloatTensor<B>,
        cell0: FloatTensor<B>,
    ) -> Self {
        let device = projected.device();
        let shape = projected.shape();
        let [batch, time, gates] = [shape[0], shape[1], shape[2]];
        assert!(
            shape.num_dims() == 3 && gates.is_multiple_of(4),
            "lstm_states: projected must be [B, T, 4H], found {shape:?}"
        );
        Self {
            dims: Dims {
                batch,
                time,
                hidden: gates / 4,
            },
            device,
            projected: to_vec::<B>(projected),
            recurrent: to_vec::<B>(recurrent),
            hidden0: to_vec::<B>(hidden0),
            cell0: to_vec::<B>(cell0),
        }
    }
}

impl<B: Backend> Inputs<B> {
    /// Runs the forward kernel: the inputs it keeps for the backward pass (`projected` becomes
    /// the activations) and the kernel's results.
    fn run(mut self) -> (Self, Forward) {
        let threads = lstm_kernel::threads_for(self.dims);
        let forward = lstm_kernel::forward(
            self.dims,
            std::mem::take(&mut self.projected),
            &self.recurrent,
            &self.hidden0,
            &self.cell0,
            threads,
        );
        (self, forward)
    }

    /// The kernel's `[B, T, 2H]` states as a tensor on the inputs' device.
    fn states_tensor(&self, states: Vec<f32>) -> FloatTensor<B> {
        let Dims {
            batch,
            time,
            hidden,
        } = self.dims;
        to_tensor::<B, _>(states, [batch, time, 2 * hidden], &self.device)
    }
}

fn to_vec<B: Backend>(tensor: FloatTensor<B>) -> Vec<f32> {
    let data = read_sync(B::float_into_data(tensor)).expect("reading a CPU tensor cannot fail");
    data.convert::<f32>()
        .try_into_vec::<f32>()
        .expect("converted to f32 above")
}

fn to_tensor<B: Backend, const D: usize>(
    values: Vec<f32>,
    shape: [usize; D],
    device: &B::Device,
) -> FloatTensor<B> {
    B::float_from_data(TensorData::new(values, shape), device)
}

/// Whether the fused kernel serves `device`: Flex and NdArray, with or without autodiff. The
/// kernel computes on host memory, so GPU devices use the composed layer instead.
pub fn runs_on(device: &Device) -> bool {
    let device = device.clone().without_autodiff();
    match device.as_dispatch() {
        #[cfg(feature = "flex")]
        DispatchDevice::Flex(_) => true,
        #[cfg(feature = "ndarray")]
        DispatchDevice::NdArray(_) => true,
        _ => false,
    }
}

/// Every step's `[h, c]` `[B, T, 2H]` of the fused recurrence (see the module docs); the
/// tensors must be on a device the kernel [`runs_on`].
pub fn lstm_states(
    projected: Tensor<3>,
    recurrent: Tensor<2>,
    hidden0: Tensor<2>,
    cell0: Tensor<2>,
) -> Tensor<3> {
    Tensor::from_dispatch(<Dispatch as LstmBackend>::lstm_states(
        projected.into_dispatch(),
        recurrent.into_dispatch(),
        hidden0.into_dispatch(),
        cell0.into_dispatch(),
    ))
}

//! The fused LSTM recurrence ([`crate::lstm_kernel`]) as a burn operation with its own
//! backward pass, through burn's backend-extension mechanism.
//!
//! `lstm_states(projected [B, T, 4H], recurrent [H, 4H], bias [4H], hidden0 [B, H],
//! cell0 [B, H])` returns `[B, T, 2H]`, every step's hidden state then cell state. The bias is
//! added in the kernel's gate pass (and its gradient summed in the recurrent kernel's), not by
//! a tensor op of its own: that took a pass over `[B, T, 4H]` each way. Returning the cell states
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

use crate::lstm_kernel::{self, Dims, Initial};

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
        bias: FloatTensor<Self>,
        hidden0: FloatTensor<Self>,
        cell0: FloatTensor<Self>,
    ) -> FloatTensor<Self> {
        Inputs::<Self>::read(projected, recurrent, bias, hidden0, cell0)
            .run()
            .0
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
        bias: FloatTensor<Self>,
        hidden0: FloatTensor<Self>,
        cell0: FloatTensor<Self>,
    ) -> FloatTensor<Self> {
        let nodes = [
            projected.node(),
            recurrent.node(),
            bias.node(),
            hidden0.node(),
            cell0.node(),
        ];
        let inputs = Inputs::<B>::read(
            projected.into_primitive(),
            recurrent.into_primitive(),
            bias.into_primitive(),
            hidden0.into_primitive(),
            cell0.into_primitive(),
        );
        let (output, inputs) = inputs.run();
        match LstmBackward.prepare::<C>(nodes).compute_bound().stateful() {
            OpsKind::Tracked(prep) => prep.finish(
                LstmState {
                    dims: inputs.dims,
                    states: output.clone(),
                    activations: Arc::new(inputs.gates),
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
struct LstmState<B: Backend> {
    dims: Dims,
    /// The operation's output `[B, T, 2H]` itself (a handle, not a copy): by the backward pass
    /// nothing else holds it as a rule, so it is read then without a copy either.
    states: FloatTensor<B>,
    /// `[B, T, 4H]`: the activations, in the memory of the pre-activations' tensor.
    activations: Arc<TensorData>,
    recurrent: Arc<Vec<f32>>,
    hidden0: Arc<Vec<f32>>,
    cell0: Arc<Vec<f32>>,
}

#[derive(Debug)]
struct LstmBackward;

impl<B: Backend> Backward<B, 5> for LstmBackward {
    type State = LstmState<B>;

    fn backward(self, ops: Ops<Self::State, 5>, grads: &mut Gradients, _: &mut Checkpointer) {
        let d_states = grads.consume::<B>(&ops.node);
        let device = d_states.device();
        let d_states = read::<B>(d_states);
        let LstmState {
            dims,
            states,
            activations,
            recurrent,
            hidden0,
            cell0,
        } = ops.state;
        let states = read::<B>(states);
        let initial = Initial {
            recurrent: &recurrent,
            hidden0: &hidden0,
            cell0: &cell0,
        };
        let threads = lstm_kernel::threads_for(dims);
        let g = lstm_kernel::backward_from(
            dims,
            f32s(&states),
            f32s(&activations),
            &initial,
            f32s(&d_states),
            threads,
        );
        let (b, t, h) = (dims.batch, dims.time, dims.hidden);
        let [projected, recurrent, bias, hidden0, cell0] = ops.parents;
        if let Some(node) = projected {
            grads.register::<B>(
                node.id,
                to_tensor::<B, _>(g.projected, [b, t, 4 * h], &device),
            );
        }
        if let Some(node) = recurrent {
            grads.register::<B>(node.id, to_tensor::<B, _>(g.recurrent, [h, 4 * h], &device));
        }
        if let Some(node) = bias {
            grads.register::<B>(node.id, to_tensor::<B, _>(g.bias, [4 * h], &device));
        }
        if let Some(node) = hidden0 {
            grads.register::<B>(node.id, to_tensor::<B, _>(g.hidden0, [b, h], &device));
        }
        if let Some(node) = cell0 {
            grads.register::<B>(node.id, to_tensor::<B, _>(g.cell0, [b, h], &device));
        }
    }
}

/// The five inputs as `f32` buffers, with their sizes checked against each other. The
/// pre-activations stay in their tensor's memory (`gates`), which the kernel turns into the
/// activations in place: a tensor's memory is aligned for SIMD, so a `Vec<f32>` of it would be
/// a copy (20 MB per layer at batch 16).
struct Inputs<B: Backend> {
    dims: Dims,
    device: B::Device,
    gates: TensorData,
    recurrent: Vec<f32>,
    bias: Vec<f32>,
    hidden0: Vec<f32>,
    cell0: Vec<f32>,
}

impl<B: Backend> Inputs<B> {
    fn read(
        projected: FloatTensor<B>,
        recurrent: FloatTensor<B>,
        bias: FloatTensor<B>,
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
            gates: read::<B>(projected),
            recurrent: to_vec::<B>(recurrent),
            bias: to_vec::<B>(bias),
            hidden0: to_vec::<B>(hidden0),
            cell0: to_vec::<B>(cell0),
        }
    }

    /// Runs the forward kernel: the `[B, T, 2H]` states as a tensor on the inputs' device, and
    /// the inputs the backward pass needs (`gates` now holding the activations).
    fn run(mut self) -> (FloatTensor<B>, Self) {
        let Dims {
            batch,
            time,
            hidden,
        } = self.dims;
        let mut states = vec![0.0f32; batch * time * 2 * hidden];
        let initial = Initial {
            recurrent: &self.recurrent,
            hidden0: &self.hidden0,
            cell0: &self.cell0,
        };
        let gates = self
            .gates
            .as_mut_slice::<f32>()
            .expect("converted to f32 when read");
        let threads = lstm_kernel::threads_for(self.dims);
        lstm_kernel::forward_into(self.dims, gates, &mut states, &self.bias, &initial, threads);
        let states = to_tensor::<B, _>(states, [batch, time, 2 * hidden], &self.device);
        (states, self)
    }
}

/// A CPU tensor's values as `f32`, in its own memory where it was not shared.
fn read<B: Backend>(tensor: FloatTensor<B>) -> TensorData {
    read_sync(B::float_into_data(tensor))
        .expect("reading a CPU tensor cannot fail")
        .convert::<f32>()
}

/// The values of data [`read`] returned.
fn f32s(data: &TensorData) -> &[f32] {
    data.as_slice::<f32>().expect("converted to f32 when read")
}

fn to_vec<B: Backend>(tensor: FloatTensor<B>) -> Vec<f32> {
    read::<B>(tensor)
        .try_into_vec::<f32>()
        .expect("converted to f32 when read")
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
    bias: Tensor<1>,
    hidden0: Tensor<2>,
    cell0: Tensor<2>,
) -> Tensor<3> {
    Tensor::from_dispatch(<Dispatch as LstmBackend>::lstm_states(
        projected.into_dispatch(),
        recurrent.into_dispatch(),
        bias.into_dispatch(),
        hidden0.into_dispatch(),
        cell0.into_dispatch(),
    ))
}

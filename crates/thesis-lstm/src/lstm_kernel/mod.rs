//! The LSTM recurrence over a whole sequence, forward and backward, on plain `f32` buffers.
//!
//! Composed from burn's tensor ops, one LSTM step is about fifteen small autodiff nodes, and
//! the backward of the recurrent matmul adds a `[H, 4H]` gradient per step; at batch 16 and
//! 256 frames that bookkeeping, not arithmetic, dominated a training step (3.7 s against
//! TensorFlow's 1.5 s). Here a step is one `[B, H] x [H, 4H]` matrix product for the whole
//! batch and a vectorised pass over the gates; the backward keeps the gate activations of the
//! forward pass and computes the recurrent weight gradient as one large product after the loop
//! over time (the `gemm` crate, which burn's Flex backend also uses). The step products take
//! a hand-written AVX-512 kernel on weights packed once per recurrence (`packed_product`),
//! where `gemm` packed the `[H, 4H]` weights again at every step; batch 1 (a matrix-vector
//! product) takes `gemv`.
//!
//! Threads (`plan`): batch rows are independent, so a batch is cut into one range of rows
//! per thread, and the threads run their whole recurrences without ever waiting for each
//! other. A single row (batch 1) can only have its hidden units cut: each thread multiplies
//! the whole previous hidden state by its own units' gate columns, runs their gate pass, and
//! meets the others at a barrier after every step. That pays only on an idle machine, so
//! [`threads_for`] gives batch 1 a second thread only while a core is idle; [`set_threads`]
//! forces a count. The large
//! products (the recurrent weight gradient here, the input projections in burn) use `gemm`'s
//! thread pool either way.
//!
//! Layout (Keras): gates `i, f, c, o` side by side in the last dimension, pre-activations
//! `projected [B, T, 4H]` (the input projection, computed outside; the bias [`forward`] finds
//! in it or [`forward_into`] adds), recurrent kernel `[H, 4H]`, row-major everywhere.
//!
//! Files: [`forward`](fn@forward) and [`backward`](fn@backward) with their gate passes in
//! `forward.rs` and `backward.rs`; the per-step and large matrix products in `products.rs`,
//! their AVX-512 and AVX2 kernels in `simd.rs`; the fast `exp`, `sigmoid` and `tanh` in
//! `math.rs`; the thread count, the threads' barrier and shared buffers in `threads.rs`.

use std::ops::Range;

mod backward;
mod forward;
mod math;
mod products;
#[cfg(target_arch = "x86_64")]
mod simd;
#[cfg(test)]
mod tests;
mod threads;

pub use backward::{backward, backward_from};
pub use forward::{forward, forward_into};
pub use threads::{reset_threads_chosen, set_threads, threads_chosen, threads_for};

/// Sizes of one recurrence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dims {
    /// Batch rows.
    pub batch: usize,
    /// Time steps.
    pub time: usize,
    /// Hidden width `H`.
    pub hidden: usize,
}

impl Dims {
    fn gates(&self) -> usize {
        4 * self.hidden
    }
}

/// What the forward pass returns and the backward pass needs.
#[derive(Clone, Debug, PartialEq)]
pub struct Forward {
    /// `[B, T, 2H]`: the hidden state `h_t` then the cell state `c_t` of every step.
    pub states: Vec<f32>,
    /// `[B, T, 4H]`: the gate activations `sigmoid(i), sigmoid(f), tanh(c~), sigmoid(o)`.
    pub activations: Vec<f32>,
}

/// Gradients of a recurrence's inputs.
#[derive(Clone, Debug, PartialEq)]
pub struct Gradients {
    /// `[B, T, 4H]`: of the pre-activations `projected`.
    pub projected: Vec<f32>,
    /// `[H, 4H]`: of the recurrent kernel.
    pub recurrent: Vec<f32>,
    /// `[4H]`: of the bias [`forward_into`] adds (the sum of `projected`'s over the batch and
    /// the steps).
    pub bias: Vec<f32>,
    /// `[B, H]`: of the initial hidden state.
    pub hidden0: Vec<f32>,
    /// `[B, H]`: of the initial cell state.
    pub cell0: Vec<f32>,
}

/// The recurrent kernel and the initial state, as both passes read them.
#[derive(Clone, Copy, Debug)]
pub struct Initial<'a> {
    /// `[H, 4H]`: the recurrent kernel.
    pub recurrent: &'a [f32],
    /// `[B, H]`: the initial hidden state.
    pub hidden0: &'a [f32],
    /// `[B, H]`: the initial cell state.
    pub cell0: &'a [f32],
}

/// The share of one thread: some batch rows and some hidden units of every step.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Part {
    rows: Range<usize>,
    units: Range<usize>,
}

/// How `threads` threads share a recurrence, and how many of them meet at each step's
/// barrier. Batch rows are independent, so several rows are cut between the threads, which
/// then never wait for each other (nor lose time when the machine deschedules one); a single
/// row has its hidden units cut, and its threads meet after every step.
fn plan(dims: Dims, threads: usize) -> (Vec<Part>, usize) {
    let Dims { batch, hidden, .. } = dims;
    if batch > 1 {
        let rows = split(batch, threads);
        let parts = rows.into_iter().map(|rows| Part {
            rows,
            units: 0..hidden,
        });
        (parts.collect(), 1)
    } else {
        let units = split(hidden, threads);
        let parties = units.len();
        let parts = units.into_iter().map(|units| Part {
            rows: 0..batch,
            units,
        });
        (parts.collect(), parties)
    }
}

/// `0..n` cut into at most `parts` contiguous, near-equal, non-empty ranges.
fn split(n: usize, parts: usize) -> Vec<Range<usize>> {
    let parts = parts.clamp(1, n.max(1));
    (0..parts)
        .map(|p| n * p / parts..n * (p + 1) / parts)
        .collect()
}

//! The forward pass: each step's product `h_{t-1} · W` and the gate pass that turns the
//! pre-activations into activations and the new states.

use std::ops::Range;

use super::math::{flush, sigmoid, tanh};
use super::products::{StepWeights, prefetch, product_into};
use super::threads::{Shared, SpinBarrier, run_parts};
use super::{Dims, Forward, Initial, Part, plan};

/// Runs the recurrence from the initial states `hidden0`, `cell0` (`[B, H]` each) on
/// `threads` threads. `projected [B, T, 4H]` (the pre-activations without the recurrent term,
/// bias included) is taken by value: its memory becomes the activations.
pub fn forward(
    dims: Dims,
    projected: Vec<f32>,
    recurrent: &[f32],
    hidden0: &[f32],
    cell0: &[f32],
    threads: usize,
) -> Forward {
    let mut activations = projected;
    let mut states = vec![0.0f32; dims.batch * dims.time * 2 * dims.hidden];
    // Adding zero changes no bits (a -0.0 becomes 0.0, which the sum that follows takes alike).
    let zero = vec![0.0f32; dims.gates()];
    let initial = Initial {
        recurrent,
        hidden0,
        cell0,
    };
    forward_into(
        dims,
        &mut activations,
        &mut states,
        &zero,
        &initial,
        threads,
    );
    Forward {
        states,
        activations,
    }
}

/// [`forward`] on buffers the caller owns, such as a tensor's: `gates [B, T, 4H]` holds the
/// pre-activations without the recurrent term and without `bias [4H]`, and is left holding
/// the activations; `states [B, T, 2H]` is overwritten with every step's `h_t` and `c_t`. Each
/// step's gate pass adds the bias, which gives the bits of [`forward`] on the pre-activations
/// plus the bias without a pass over `[B, T, 4H]` to make that sum first.
pub fn forward_into(
    dims: Dims,
    gates: &mut [f32],
    states: &mut [f32],
    bias: &[f32],
    initial: &Initial<'_>,
    threads: usize,
) {
    let Dims {
        batch,
        time,
        hidden,
    } = dims;
    let g = dims.gates();
    assert_eq!(gates.len(), batch * time * g, "gates [B, T, 4H]");
    assert_eq!(states.len(), batch * time * 2 * hidden, "states [B, T, 2H]");
    assert_eq!(bias.len(), g, "bias [4H]");
    assert_eq!(
        initial.recurrent.len(),
        hidden * g,
        "recurrent kernel [H, 4H]"
    );
    assert_eq!(initial.hidden0.len(), batch * hidden, "hidden0 [B, H]");
    assert_eq!(initial.cell0.len(), batch * hidden, "cell0 [B, H]");

    // Each step turns its pre-activations into activations in place.
    let (parts, parties) = plan(dims, threads);
    let shared = (Shared::new(gates), Shared::new(states));
    run_parts(&parts, parties, |part, barrier| {
        forward_part(dims, part, initial, bias, shared.0, shared.1, barrier)
    });
}

/// One thread's share of the forward pass: its batch rows and hidden units of every step.
fn forward_part(
    dims: Dims,
    part: &Part,
    inputs: &Initial<'_>,
    bias: &[f32],
    activations: Shared,
    states: Shared,
    barrier: &SpinBarrier,
) {
    let Dims {
        batch: _,
        time,
        hidden,
    } = dims;
    let Part { rows, units } = part;
    let (g, s, u) = (dims.gates(), 2 * hidden, units.len());
    let weights = StepWeights::new(
        gate_columns(inputs.recurrent, hidden, units.clone()),
        hidden,
        4 * u,
        rows.len(),
    );
    // This part's units of the four gates' biases, side by side like the product's columns.
    let bias = gate_columns(bias, hidden, units.clone());
    let mut product = vec![0.0f32; rows.len() * 4 * u];
    for t in 0..time {
        // product = h_{t-1} · W for this part's rows and units.
        let h_prev = if t == 0 {
            Shared::reading(inputs.hidden0).view(rows.start * hidden, rows.len(), hidden, hidden)
        } else {
            states.view(
                (rows.start * time + t - 1) * s,
                rows.len(),
                hidden,
                time * s,
            )
        };
        // What this step's gate pass reads and writes comes from memory while the product
        // runs (the rows lie a whole sequence apart, which the hardware does not foresee).
        for b in rows.clone() {
            let row = b * time + t;
            prefetch(activations.ptr, row * g + units.start, 3 * hidden + u);
            prefetch(states.ptr, row * s + units.start, hidden + u);
        }
        // SAFETY: `product` is this thread's own; every thread finished step t - 1 (the
        // barrier below, or its rows are its own) and none writes it any more.
        unsafe { product_into(&mut product, h_prev, &weights) };
        for (r, b) in rows.clone().enumerate() {
            let row = b * time + t;
            let own = |start: usize| start + units.start..start + units.end;
            // SAFETY: only this thread touches its units of step t in its rows, and step t - 1
            // is read only.
            let (gates, cell_prev, hidden_out, cell_out) = unsafe {
                let gate = |k: usize| activations.slice_mut(row * g + k * hidden + units.start, u);
                let cell_prev = if t == 0 {
                    &inputs.cell0[own(b * hidden)]
                } else {
                    states.slice((row - 1) * s + hidden + units.start, u)
                };
                (
                    [gate(0), gate(1), gate(2), gate(3)],
                    cell_prev,
                    states.slice_mut(row * s + units.start, u),
                    states.slice_mut(row * s + hidden + units.start, u),
                )
            };
            let recurrent = &product[r * 4 * u..(r + 1) * 4 * u];
            cell_forward(gates, &bias, recurrent, cell_prev, hidden_out, cell_out);
        }
        barrier.wait();
    }
}

/// The columns of the four gates of `units` from the recurrent kernel `[H, 4H]`, as a
/// row-major `[H, 4u]` matrix (gates side by side): one product per step gives a thread all
/// it needs, and `gemm` reads it without packing.
pub(super) fn gate_columns(recurrent: &[f32], hidden: usize, units: Range<usize>) -> Vec<f32> {
    let mut columns = Vec::with_capacity(hidden * 4 * units.len());
    for row in recurrent.chunks_exact(4 * hidden) {
        for k in 0..4 {
            columns.extend_from_slice(&row[k * hidden + units.start..k * hidden + units.end]);
        }
    }
    columns
}

/// One step of the LSTM equations for some hidden units of one batch row. `gates` hold the
/// pre-activations without the bias and the recurrent term, which `bias` and `recurrent` hold
/// (`[i | f | c | o]`, `u` each), and are overwritten with the activations; writes `h_t` and
/// `c_t`.
fn cell_forward(
    gates: [&mut [f32]; 4],
    bias: &[f32],
    recurrent: &[f32],
    cell_prev: &[f32],
    hidden: &mut [f32],
    cell: &mut [f32],
) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { cell_forward_avx512(gates, bias, recurrent, cell_prev, hidden, cell) };
    }
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { cell_forward_avx2(gates, bias, recurrent, cell_prev, hidden, cell) };
    }
    cell_forward_body(gates, bias, recurrent, cell_prev, hidden, cell)
}

/// [`cell_forward_body`] compiled for AVX-512: sixteen units per instruction.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn cell_forward_avx512(
    gates: [&mut [f32]; 4],
    bias: &[f32],
    recurrent: &[f32],
    cell_prev: &[f32],
    hidden: &mut [f32],
    cell: &mut [f32],
) {
    cell_forward_body(gates, bias, recurrent, cell_prev, hidden, cell)
}

/// [`cell_forward_body`] compiled for AVX2: eight units per instruction.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn cell_forward_avx2(
    gates: [&mut [f32]; 4],
    bias: &[f32],
    recurrent: &[f32],
    cell_prev: &[f32],
    hidden: &mut [f32],
    cell: &mut [f32],
) {
    cell_forward_body(gates, bias, recurrent, cell_prev, hidden, cell)
}

#[inline(always)]
fn cell_forward_body(
    gates: [&mut [f32]; 4],
    bias: &[f32],
    recurrent: &[f32],
    cell_prev: &[f32],
    hidden: &mut [f32],
    cell: &mut [f32],
) {
    let u = hidden.len();
    let [i, f, c, o] = gates;
    assert!(i.len() == u && f.len() == u && c.len() == u && o.len() == u);
    assert!(bias.len() == 4 * u && recurrent.len() == 4 * u);
    assert!(cell_prev.len() == u && cell.len() == u);
    let [bi, bf, bc, bo] = quarters(bias);
    let [ri, rf, rc, ro] = quarters(recurrent);
    for j in 0..u {
        // The bias first: the sum the input projection plus bias gave, then the recurrent term.
        let ig = sigmoid((i[j] + bi[j]) + ri[j]);
        let fg = sigmoid((f[j] + bf[j]) + rf[j]);
        let cand = tanh((c[j] + bc[j]) + rc[j]);
        let og = sigmoid((o[j] + bo[j]) + ro[j]);
        let new_cell = flush(fg * cell_prev[j] + ig * cand);
        i[j] = flush(ig);
        f[j] = flush(fg);
        c[j] = flush(cand);
        o[j] = flush(og);
        cell[j] = new_cell;
        hidden[j] = flush(og * tanh(new_cell));
    }
}

/// `[i | f | c | o]` cut into its four gates.
#[inline(always)]
fn quarters(values: &[f32]) -> [&[f32]; 4] {
    let u = values.len() / 4;
    let (i, rest) = values.split_at(u);
    let (f, rest) = rest.split_at(u);
    let (c, o) = rest.split_at(u);
    [i, f, c, o]
}

//! The forward pass: each step's product `h_{t-1} · W` and the gate pass that turns the
//! pre-activations into activations and the new states.

use std::ops::Range;

use super::math::{flush, sigmoid, tanh};
use super::products::{StepWeights, prefetch, product_into};
use super::threads::{Shared, SpinBarrier, run_parts};
use super::{Dims, Forward, Initial, Part, plan};

/// Runs the recurrence from the initial states `hidden0`, `cell0` (`[B, H]` each) on
/// `threads` threads. `projected [B, T, 4H]` is taken by value: its memory becomes the
/// activations.
pub fn forward(
    dims: Dims,
    projected: Vec<f32>,
    recurrent: &[f32],
    hidden0: &[f32],
    cell0: &[f32],
    threads: usize,
) -> Forward {
    let Dims {
        batch,
        time,
        hidden,
    } = dims;
    let g = dims.gates();
    assert_eq!(projected.len(), batch * time * g, "projected [B, T, 4H]");
    assert_eq!(recurrent.len(), hidden * g, "recurrent kernel [H, 4H]");
    assert_eq!(hidden0.len(), batch * hidden, "hidden0 [B, H]");
    assert_eq!(cell0.len(), batch * hidden, "cell0 [B, H]");

    // Each step turns its pre-activations into activations in place.
    let mut activations = projected;
    let mut states = vec![0.0f32; batch * time * 2 * hidden];
    let (parts, parties) = plan(dims, threads);
    let shared = (Shared::new(&mut activations), Shared::new(&mut states));
    let inputs = Initial {
        recurrent,
        hidden0,
        cell0,
    };
    run_parts(&parts, parties, |part, barrier| {
        forward_part(dims, part, &inputs, shared.0, shared.1, barrier)
    });
    Forward {
        states,
        activations,
    }
}

/// One thread's share of the forward pass: its batch rows and hidden units of every step.
fn forward_part(
    dims: Dims,
    part: &Part,
    inputs: &Initial<'_>,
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
            cell_forward(gates, recurrent, cell_prev, hidden_out, cell_out);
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
/// pre-activations without the recurrent term, which `recurrent` holds (`[i | f | c | o]`,
/// `u` each), and are overwritten with the activations; writes `h_t` and `c_t`.
fn cell_forward(
    gates: [&mut [f32]; 4],
    recurrent: &[f32],
    cell_prev: &[f32],
    hidden: &mut [f32],
    cell: &mut [f32],
) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { cell_forward_avx512(gates, recurrent, cell_prev, hidden, cell) };
    }
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { cell_forward_avx2(gates, recurrent, cell_prev, hidden, cell) };
    }
    cell_forward_body(gates, recurrent, cell_prev, hidden, cell)
}

/// [`cell_forward_body`] compiled for AVX-512: sixteen units per instruction.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn cell_forward_avx512(
    gates: [&mut [f32]; 4],
    recurrent: &[f32],
    cell_prev: &[f32],
    hidden: &mut [f32],
    cell: &mut [f32],
) {
    cell_forward_body(gates, recurrent, cell_prev, hidden, cell)
}

/// [`cell_forward_body`] compiled for AVX2: eight units per instruction.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn cell_forward_avx2(
    gates: [&mut [f32]; 4],
    recurrent: &[f32],
    cell_prev: &[f32],
    hidden: &mut [f32],
    cell: &mut [f32],
) {
    cell_forward_body(gates, recurrent, cell_prev, hidden, cell)
}

#[inline(always)]
fn cell_forward_body(
    gates: [&mut [f32]; 4],
    recurrent: &[f32],
    cell_prev: &[f32],
    hidden: &mut [f32],
    cell: &mut [f32],
) {
    let u = hidden.len();
    let [i, f, c, o] = gates;
    assert!(i.len() == u && f.len() == u && c.len() == u && o.len() == u);
    assert!(recurrent.len() == 4 * u && cell_prev.len() == u && cell.len() == u);
    let (ri, rest) = recurrent.split_at(u);
    let (rf, rest) = rest.split_at(u);
    let (rc, ro) = rest.split_at(u);
    for j in 0..u {
        let ig = sigmoid(i[j] + ri[j]);
        let fg = sigmoid(f[j] + rf[j]);
        let cand = tanh(c[j] + rc[j]);
        let og = sigmoid(o[j] + ro[j]);
        let new_cell = flush(fg * cell_prev[j] + ig * cand);
        i[j] = flush(ig);
        f[j] = flush(fg);
        c[j] = flush(cand);
        o[j] = flush(og);
        cell[j] = new_cell;
        hidden[j] = flush(og * tanh(new_cell));
    }
}

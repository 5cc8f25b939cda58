//! The backward pass: the gate gradients step by step from the last, each step's
//! `dG_t · Wᵀ` carried back, and the recurrent weight gradient as one product at the end.

use std::ops::Range;

use super::math::{flush, tanh};
use super::products::{StepWeights, View, matmul_add, prefetch, product_into};
use super::threads::{Shared, SpinBarrier, run_parts};
use super::{Dims, Forward, Gradients, Initial, Part, plan};

/// Back-propagates `d_states [B, T, 2H]` (the loss gradient of every step's `h_t` and `c_t`)
/// through the recurrence that [`forward`](fn@super::forward) ran, on `threads` threads.
pub fn backward(
    dims: Dims,
    forward: &Forward,
    recurrent: &[f32],
    hidden0: &[f32],
    cell0: &[f32],
    d_states: &[f32],
    threads: usize,
) -> Gradients {
    let initial = Initial {
        recurrent,
        hidden0,
        cell0,
    };
    let Forward {
        states,
        activations,
    } = forward;
    backward_from(dims, states, activations, &initial, d_states, threads)
}

/// [`backward`] from the `states [B, T, 2H]` and `activations [B, T, 4H]` that
/// [`forward_into`](super::forward_into) left in buffers the caller owns.
pub fn backward_from(
    dims: Dims,
    states: &[f32],
    activations: &[f32],
    initial: &Initial<'_>,
    d_states: &[f32],
    threads: usize,
) -> Gradients {
    let Dims {
        batch,
        time,
        hidden,
    } = dims;
    let g = dims.gates();
    assert_eq!(
        d_states.len(),
        batch * time * 2 * hidden,
        "d_states [B, T, 2H]"
    );
    assert_eq!(states.len(), d_states.len(), "forward states");
    assert_eq!(activations.len(), batch * time * g, "activations");
    assert_eq!(
        initial.recurrent.len(),
        hidden * g,
        "recurrent kernel [H, 4H]"
    );
    assert_eq!(initial.cell0.len(), batch * hidden, "cell0 [B, H]");

    let forward = Saved {
        states,
        activations,
    };
    let mut d_projected = vec![0.0f32; batch * time * g];
    let (parts, parties) = plan(dims, threads);
    let shared = Shared::new(&mut d_projected);
    let carried = run_parts(&parts, parties, |part, barrier| {
        backward_part(dims, part, initial, &forward, d_states, shared, barrier)
    });
    let mut d_hidden0 = vec![0.0f32; batch * hidden];
    let mut d_cell0 = vec![0.0f32; batch * hidden];
    for (Part { rows, units }, (dh, dc)) in parts.iter().zip(carried) {
        let u = units.len();
        for (r, b) in rows.clone().enumerate() {
            let own = b * hidden + units.start..b * hidden + units.end;
            d_hidden0[own.clone()].copy_from_slice(&dh[r * u..(r + 1) * u]);
            d_cell0[own].copy_from_slice(&dc[r * u..(r + 1) * u]);
        }
    }
    let (d_recurrent, d_bias) =
        weight_gradients(dims, &forward, initial.hidden0, &d_projected, threads);
    Gradients {
        projected: d_projected,
        recurrent: d_recurrent,
        bias: d_bias,
        hidden0: d_hidden0,
        cell0: d_cell0,
    }
}

/// What the backward pass reads of the forward pass's results.
struct Saved<'a> {
    states: &'a [f32],
    activations: &'a [f32],
}

/// One thread's share of the backward pass: the gate gradients of its batch rows and hidden
/// units at every step. Returns the gradients of those rows' and units' initial hidden and
/// cell states, `[rows, units]` each.
fn backward_part(
    dims: Dims,
    part: &Part,
    inputs: &Initial<'_>,
    forward: &Saved<'_>,
    d_states: &[f32],
    d_projected: Shared,
    barrier: &SpinBarrier,
) -> (Vec<f32>, Vec<f32>) {
    let Dims {
        batch: _,
        time,
        hidden,
    } = dims;
    let Part { rows, units } = part;
    let (g, s, u) = (dims.gates(), 2 * hidden, units.len());
    let weights = StepWeights::new(
        gate_columns_transposed(inputs.recurrent, hidden, units.clone()),
        g,
        u,
        rows.len(),
    );
    // dL/dh and dL/dc carried from step t + 1 to step t, for this part.
    let mut dh = vec![0.0f32; rows.len() * u];
    let mut dc = vec![0.0f32; rows.len() * u];
    for t in (0..time).rev() {
        for (r, b) in rows.clone().enumerate() {
            let row = b * time + t;
            let own = |start: usize| start + units.start..start + units.end;
            let act = &forward.activations;
            let step = CellStep {
                gates: [
                    &act[own(row * g)],
                    &act[own(row * g + hidden)],
                    &act[own(row * g + 2 * hidden)],
                    &act[own(row * g + 3 * hidden)],
                ],
                cell: &forward.states[own(row * s + hidden)],
                cell_prev: if t == 0 {
                    &inputs.cell0[own(b * hidden)]
                } else {
                    &forward.states[own((row - 1) * s + hidden)]
                },
                d_hidden: &d_states[own(row * s)],
                d_cell: &d_states[own(row * s + hidden)],
            };
            // SAFETY: only this thread writes its units of step t in its rows.
            let d_gates = unsafe {
                let gate = |k: usize| d_projected.slice_mut(row * g + k * hidden + units.start, u);
                [gate(0), gate(1), gate(2), gate(3)]
            };
            let carry = (&mut dh[r * u..(r + 1) * u], &mut dc[r * u..(r + 1) * u]);
            cell_backward(&step, carry, d_gates);
        }
        barrier.wait();
        // dh_{t-1} = dG_t · Wᵀ for this part.
        let d_gates = d_projected.view((rows.start * time + t) * g, rows.len(), g, time * g);
        // What the next step's gate pass reads and writes comes from memory meanwhile.
        if t > 0 {
            prefetch_step(dims, part, t - 1, forward, d_states, d_projected);
        }
        // SAFETY: `dh` is this thread's own; step t of `d_projected` is complete (the barrier,
        // or its rows are this thread's) and nobody writes it any more.
        unsafe { product_into(&mut dh, d_gates, &weights) };
    }
    (dh, dc)
}

/// Asks for what the gate pass of step `t` reads and writes in `part`'s rows and units.
fn prefetch_step(
    dims: Dims,
    part: &Part,
    t: usize,
    forward: &Saved<'_>,
    d_states: &[f32],
    d_projected: Shared,
) {
    let Dims { time, hidden, .. } = dims;
    let Part { rows, units } = part;
    let (g, s, u) = (dims.gates(), 2 * hidden, units.len());
    for b in rows.clone() {
        let row = b * time + t;
        let span = 3 * hidden + u;
        prefetch(forward.activations.as_ptr(), row * g + units.start, span);
        prefetch(d_projected.ptr, row * g + units.start, span);
        prefetch(d_states.as_ptr(), row * s + units.start, hidden + u);
        prefetch(forward.states.as_ptr(), row * s + hidden + units.start, u);
        if t > 0 {
            prefetch(
                forward.states.as_ptr(),
                (row - 1) * s + hidden + units.start,
                u,
            );
        }
    }
}

/// The recurrent kernel's gradient `dW = Σ_t h_{t-1}ᵀ dG_t` and the bias's `Σ_t dG_t`, as one
/// product over all (batch, step) rows: a column of ones after `h_{t-1}` makes the bias's the
/// product's last row, so the gradients are summed in one pass over `dG`, not two.
fn weight_gradients(
    dims: Dims,
    forward: &Saved<'_>,
    hidden0: &[f32],
    d_projected: &[f32],
    threads: usize,
) -> (Vec<f32>, Vec<f32>) {
    let Dims {
        batch,
        time,
        hidden,
    } = dims;
    let (g, s, k) = (dims.gates(), 2 * hidden, hidden + 1);
    let mut hidden_prev = vec![1.0f32; batch * time * k];
    for b in 0..batch {
        for t in 0..time {
            let dst = &mut hidden_prev[(b * time + t) * k..][..hidden];
            if t == 0 {
                dst.copy_from_slice(&hidden0[b * hidden..(b + 1) * hidden]);
            } else {
                let p = (b * time + t - 1) * s;
                dst.copy_from_slice(&forward.states[p..p + hidden]);
            }
        }
    }
    let mut d_recurrent = vec![0.0f32; k * g];
    matmul_add(
        &mut d_recurrent,
        View::rows(&hidden_prev, batch * time, k).transposed(),
        View::rows(d_projected, batch * time, g),
        threads,
    );
    let d_bias = d_recurrent.split_off(hidden * g);
    (d_recurrent, d_bias)
}

/// The rows of `units` of the recurrent kernel `[H, 4H]`, transposed to a row-major
/// `[4H, u]` matrix: the layout `gemm` reads without packing for `dG_t · Wᵀ`.
pub(super) fn gate_columns_transposed(
    recurrent: &[f32],
    hidden: usize,
    units: Range<usize>,
) -> Vec<f32> {
    let (g, u) = (4 * hidden, units.len());
    let mut transposed = vec![0.0f32; g * u];
    for (jj, j) in units.enumerate() {
        for (n, &w) in recurrent[j * g..(j + 1) * g].iter().enumerate() {
            transposed[n * u + jj] = w;
        }
    }
    transposed
}

/// What the backward pass of one step reads for some hidden units of one batch row.
struct CellStep<'a> {
    /// The activations `i, f, c~, o`.
    gates: [&'a [f32]; 4],
    /// `c_t`.
    cell: &'a [f32],
    /// `c_{t-1}`.
    cell_prev: &'a [f32],
    /// The loss gradient of `h_t` itself (not through later steps).
    d_hidden: &'a [f32],
    /// The loss gradient of `c_t` itself.
    d_cell: &'a [f32],
}

/// The backward pass of one step for some hidden units of one batch row: from the gradients
/// `carry = (dh, dc)` that later steps pass back to `h_t` and `c_t`, writes the gate
/// pre-activation gradients `d_gates` and leaves in `dc` the gradient passed on to `c_{t-1}`
/// (`dh` is then free for the product that gives `h_{t-1}`'s).
fn cell_backward(step: &CellStep<'_>, carry: (&mut [f32], &mut [f32]), d_gates: [&mut [f32]; 4]) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { cell_backward_avx512(step, carry, d_gates) };
    }
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { cell_backward_avx2(step, carry, d_gates) };
    }
    cell_backward_body(step, carry, d_gates)
}

/// [`cell_backward_body`] compiled for AVX-512.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn cell_backward_avx512(
    step: &CellStep<'_>,
    carry: (&mut [f32], &mut [f32]),
    d_gates: [&mut [f32]; 4],
) {
    cell_backward_body(step, carry, d_gates)
}

/// [`cell_backward_body`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn cell_backward_avx2(
    step: &CellStep<'_>,
    carry: (&mut [f32], &mut [f32]),
    d_gates: [&mut [f32]; 4],
) {
    cell_backward_body(step, carry, d_gates)
}

#[inline(always)]
fn cell_backward_body(
    step: &CellStep<'_>,
    (dh, dc): (&mut [f32], &mut [f32]),
    d_gates: [&mut [f32]; 4],
) {
    let u = dh.len();
    let [i, f, c, o] = step.gates;
    let [di, df, dcand, dout] = d_gates;
    assert!(i.len() == u && f.len() == u && c.len() == u && o.len() == u && dc.len() == u);
    assert!(di.len() == u && df.len() == u && dcand.len() == u && dout.len() == u);
    assert!(step.cell.len() == u && step.cell_prev.len() == u);
    assert!(step.d_hidden.len() == u && step.d_cell.len() == u);
    for j in 0..u {
        let tanh_c = tanh(step.cell[j]);
        let d_h = flush(step.d_hidden[j] + dh[j]);
        let d_c = flush(step.d_cell[j] + dc[j] + d_h * o[j] * (1.0 - tanh_c * tanh_c));
        dc[j] = flush(d_c * f[j]);
        di[j] = flush(d_c * c[j] * i[j] * (1.0 - i[j]));
        df[j] = flush(d_c * step.cell_prev[j] * f[j] * (1.0 - f[j]));
        dcand[j] = flush(d_c * i[j] * (1.0 - c[j] * c[j]));
        dout[j] = flush(d_h * tanh_c * o[j] * (1.0 - o[j]));
    }
}

//! The LSTM recurrence over a whole sequence, forward and backward, on plain `f32` buffers.
//!
//! Composed from burn's tensor ops, one LSTM step is about fifteen small autodiff nodes, and
//! the backward of the recurrent matmul adds a `[H, 4H]` gradient per step; at batch 16 and
//! 256 frames that bookkeeping, not arithmetic, dominated a training step (3.7 s against
//! TensorFlow's 1.5 s). Here a step is one `[B, H] x [H, 4H]` matrix product (the `gemm` crate,
//! which burn's Flex backend also uses) and a loop over the gates; the backward keeps the gate
//! activations of the forward pass and computes the recurrent weight gradient as one large
//! product at the end.
//!
//! Layout (Keras): gates `i, f, c, o` side by side in the last dimension, pre-activations
//! `projected [B, T, 4H]` (input projection plus bias, computed outside), recurrent kernel
//! `[H, 4H]`, row-major everywhere.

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
    /// `[B, H]`: of the initial hidden state.
    pub hidden0: Vec<f32>,
    /// `[B, H]`: of the initial cell state.
    pub cell0: Vec<f32>,
}

fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

/// Runs the recurrence from the initial states `hidden0`, `cell0` (`[B, H]` each).
pub fn forward(
    dims: Dims,
    projected: &[f32],
    recurrent: &[f32],
    hidden0: &[f32],
    cell0: &[f32],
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

    let mut states = vec![0.0f32; batch * time * 2 * hidden];
    let mut activations = vec![0.0f32; batch * time * g];
    let mut h = hidden0.to_vec();
    let mut c = cell0.to_vec();
    let mut pre = vec![0.0f32; batch * g];
    for t in 0..time {
        for b in 0..batch {
            let row = (b * time + t) * g;
            pre[b * g..(b + 1) * g].copy_from_slice(&projected[row..row + g]);
        }
        // pre += h · W
        matmul_add(
            &mut pre,
            Mat::rows(&h, batch, hidden),
            Mat::rows(recurrent, hidden, g),
        );
        for b in 0..batch {
            let gates = &pre[b * g..(b + 1) * g];
            let act = &mut activations[(b * time + t) * g..(b * time + t + 1) * g];
            let out = &mut states[(b * time + t) * 2 * hidden..(b * time + t + 1) * 2 * hidden];
            for j in 0..hidden {
                let i = sigmoid(gates[j]);
                let f = sigmoid(gates[hidden + j]);
                let cand = gates[2 * hidden + j].tanh();
                let o = sigmoid(gates[3 * hidden + j]);
                let cell = f * c[b * hidden + j] + i * cand;
                let h_new = o * cell.tanh();
                act[j] = i;
                act[hidden + j] = f;
                act[2 * hidden + j] = cand;
                act[3 * hidden + j] = o;
                c[b * hidden + j] = cell;
                h[b * hidden + j] = h_new;
                out[j] = h_new;
                out[hidden + j] = cell;
            }
        }
    }
    Forward {
        states,
        activations,
    }
}

/// Back-propagates `d_states [B, T, 2H]` (the loss gradient of every step's `h_t` and `c_t`)
/// through the recurrence that [`forward`] ran.
pub fn backward(
    dims: Dims,
    forward: &Forward,
    recurrent: &[f32],
    hidden0: &[f32],
    cell0: &[f32],
    d_states: &[f32],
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
    let state = |b: usize, t: usize| (b * time + t) * 2 * hidden;

    let mut d_projected = vec![0.0f32; batch * time * g];
    let mut dh_next = vec![0.0f32; batch * hidden];
    let mut dc_next = vec![0.0f32; batch * hidden];
    let mut d_gates = vec![0.0f32; batch * g];
    for t in (0..time).rev() {
        for b in 0..batch {
            let act = &forward.activations[(b * time + t) * g..(b * time + t + 1) * g];
            let s = state(b, t);
            let d_out = &d_states[s..s + 2 * hidden];
            let cell = &forward.states[s + hidden..s + 2 * hidden];
            let cell_prev = if t == 0 {
                &cell0[b * hidden..(b + 1) * hidden]
            } else {
                let p = state(b, t - 1);
                &forward.states[p + hidden..p + 2 * hidden]
            };
            let dg = &mut d_gates[b * g..(b + 1) * g];
            for j in 0..hidden {
                let (i, f, cand, o) = (
                    act[j],
                    act[hidden + j],
                    act[2 * hidden + j],
                    act[3 * hidden + j],
                );
                let tanh_c = cell[j].tanh();
                let dh = d_out[j] + dh_next[b * hidden + j];
                let dc =
                    d_out[hidden + j] + dc_next[b * hidden + j] + dh * o * (1.0 - tanh_c * tanh_c);
                dc_next[b * hidden + j] = dc * f;
                dg[j] = dc * cand * i * (1.0 - i);
                dg[hidden + j] = dc * cell_prev[j] * f * (1.0 - f);
                dg[2 * hidden + j] = dc * i * (1.0 - cand * cand);
                dg[3 * hidden + j] = dh * tanh_c * o * (1.0 - o);
            }
            let row = (b * time + t) * g;
            d_projected[row..row + g].copy_from_slice(dg);
        }
        // dh_{t-1} = dG_t · Wᵀ
        dh_next.fill(0.0);
        matmul_add(
            &mut dh_next,
            Mat::rows(&d_gates, batch, g),
            Mat::rows(recurrent, hidden, g).transposed(),
        );
    }

    // dW = Σ_t h_{t-1}ᵀ dG_t, as one product over all (batch, step) rows.
    let mut hidden_prev = vec![0.0f32; batch * time * hidden];
    for b in 0..batch {
        for t in 0..time {
            let dst = &mut hidden_prev[(b * time + t) * hidden..(b * time + t + 1) * hidden];
            if t == 0 {
                dst.copy_from_slice(&hidden0[b * hidden..(b + 1) * hidden]);
            } else {
                let p = state(b, t - 1);
                dst.copy_from_slice(&forward.states[p..p + hidden]);
            }
        }
    }
    let mut d_recurrent = vec![0.0f32; hidden * g];
    matmul_add(
        &mut d_recurrent,
        Mat::rows(&hidden_prev, batch * time, hidden).transposed(),
        Mat::rows(&d_projected, batch * time, g),
    );
    Gradients {
        projected: d_projected,
        recurrent: d_recurrent,
        hidden0: dh_next,
        cell0: dc_next,
    }
}

/// A read-only matrix view with element `(r, c)` at `data[r * row_stride + c * col_stride]`.
#[derive(Clone, Copy)]
struct Mat<'a> {
    data: &'a [f32],
    rows: usize,
    cols: usize,
    row_stride: usize,
    col_stride: usize,
}

impl<'a> Mat<'a> {
    /// A row-major `rows x cols` matrix.
    fn rows(data: &'a [f32], rows: usize, cols: usize) -> Self {
        assert_eq!(data.len(), rows * cols, "matrix of {rows} x {cols}");
        Self {
            data,
            rows,
            cols,
            row_stride: cols,
            col_stride: 1,
        }
    }

    fn transposed(self) -> Self {
        Self {
            rows: self.cols,
            cols: self.rows,
            row_stride: self.col_stride,
            col_stride: self.row_stride,
            ..self
        }
    }
}

/// `dst [m, n] (row-major) += lhs [m, k] · rhs [k, n]`.
fn matmul_add(dst: &mut [f32], lhs: Mat<'_>, rhs: Mat<'_>) {
    let (m, k, n) = (lhs.rows, lhs.cols, rhs.cols);
    assert_eq!(rhs.rows, k, "inner dimensions");
    assert_eq!(dst.len(), m * n, "destination [m, n]");
    if m == 0 || n == 0 || k == 0 {
        return;
    }
    // Large products (the weight gradient) are worth the thread pool; per-step ones are not.
    let parallelism = if m * n * k >= 1 << 22 {
        gemm::Parallelism::Rayon(0)
    } else {
        gemm::Parallelism::None
    };
    // SAFETY: `Mat::rows` checked that each buffer holds exactly rows x cols elements, and the
    // strides of a (possibly transposed) row-major view address only those elements; `dst` is
    // exactly m x n, row-major, and does not alias the inputs (it is a `&mut`).
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            n as isize,
            true,
            lhs.data.as_ptr(),
            lhs.col_stride as isize,
            lhs.row_stride as isize,
            rhs.data.as_ptr(),
            rhs.col_stride as isize,
            rhs.row_stride as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            parallelism,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pseudo_random(n: usize, seed: u32, scale: f32) -> Vec<f32> {
        let mut x = seed.wrapping_mul(2_654_435_761).max(1);
        (0..n)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                (x as f32 / u32::MAX as f32 - 0.5) * 2.0 * scale
            })
            .collect()
    }

    fn setup(dims: Dims) -> (Vec<f32>, Vec<f32>, Vec<f32>, Vec<f32>) {
        let g = 4 * dims.hidden;
        (
            pseudo_random(dims.batch * dims.time * g, 1, 1.0),
            pseudo_random(dims.hidden * g, 2, 0.5),
            pseudo_random(dims.batch * dims.hidden, 3, 0.5),
            pseudo_random(dims.batch * dims.hidden, 4, 0.5),
        )
    }

    /// A scalar loss of the states with known, varied weights: sum(w * states).
    fn loss(dims: Dims, p: &[f32], w: &[f32], h0: &[f32], c0: &[f32], weights: &[f32]) -> f64 {
        let out = forward(dims, p, w, h0, c0);
        out.states
            .iter()
            .zip(weights)
            .map(|(&s, &k)| f64::from(s) * f64::from(k))
            .sum()
    }

    #[test]
    fn matmul_add_matches_a_naive_product_with_transposes() {
        let a = pseudo_random(3 * 5, 7, 1.0);
        let b = pseudo_random(5 * 4, 8, 1.0);
        let mut dst = vec![1.0f32; 3 * 4];
        matmul_add(&mut dst, Mat::rows(&a, 3, 5), Mat::rows(&b, 5, 4));
        for r in 0..3 {
            for c in 0..4 {
                let want: f32 = 1.0 + (0..5).map(|k| a[r * 5 + k] * b[k * 4 + c]).sum::<f32>();
                assert!((dst[r * 4 + c] - want).abs() < 1e-5);
            }
        }
        // aᵀ [5, 3] · a [3, 5]
        let mut gram = vec![0.0f32; 25];
        matmul_add(
            &mut gram,
            Mat::rows(&a, 3, 5).transposed(),
            Mat::rows(&a, 3, 5),
        );
        for r in 0..5 {
            for c in 0..5 {
                let want: f32 = (0..3).map(|k| a[k * 5 + r] * a[k * 5 + c]).sum();
                assert!((gram[r * 5 + c] - want).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn products_agree_in_both_layouts_of_the_right_factor() {
        let w = pseudo_random(37 * 29, 5, 1.0);
        for m in [1, 3, 4, 5, 9] {
            let a = pseudo_random(m * 37, 6, 1.0);
            // a [m, 37] · w [37, 29], and a · (wᵀ)ᵀ through the dot-product path.
            let mut fast = vec![0.5f32; m * 29];
            matmul_add(&mut fast, Mat::rows(&a, m, 37), Mat::rows(&w, 37, 29));
            let wt: Vec<f32> = (0..29 * 37).map(|i| w[(i % 37) * 29 + i / 37]).collect();
            let mut via_transpose = vec![0.5f32; m * 29];
            matmul_add(
                &mut via_transpose,
                Mat::rows(&a, m, 37),
                Mat::rows(&wt, 29, 37).transposed(),
            );
            for r in 0..m {
                for c in 0..29 {
                    let want: f32 =
                        0.5 + (0..37).map(|k| a[r * 37 + k] * w[k * 29 + c]).sum::<f32>();
                    assert!((fast[r * 29 + c] - want).abs() < 1e-4, "m {m}");
                    assert!((via_transpose[r * 29 + c] - want).abs() < 1e-4, "m {m}");
                }
            }
        }
    }

    #[test]
    fn backward_matches_finite_differences() {
        let dims = Dims {
            batch: 2,
            time: 5,
            hidden: 3,
        };
        let (p, w, h0, c0) = setup(dims);
        let weights = pseudo_random(dims.batch * dims.time * 2 * dims.hidden, 9, 1.0);
        let fwd = forward(dims, &p, &w, &h0, &c0);
        let grads = backward(dims, &fwd, &w, &h0, &c0, &weights);

        let eps = 1e-3f32;
        let check = |name: &str, analytic: &[f32], perturb: &dyn Fn(usize, f32) -> f64| {
            for (index, &a) in analytic.iter().enumerate() {
                let numeric = (perturb(index, eps) - perturb(index, -eps)) / (2.0 * f64::from(eps));
                assert!(
                    (numeric - f64::from(a)).abs() < 2e-3 * (1.0 + numeric.abs()),
                    "{name}[{index}]: numeric {numeric}, analytic {a}"
                );
            }
        };
        let bumped = |v: &[f32], i: usize, d: f32| {
            let mut v = v.to_vec();
            v[i] += d;
            v
        };
        check("projected", &grads.projected, &|i, d| {
            loss(dims, &bumped(&p, i, d), &w, &h0, &c0, &weights)
        });
        check("recurrent", &grads.recurrent, &|i, d| {
            loss(dims, &p, &bumped(&w, i, d), &h0, &c0, &weights)
        });
        check("hidden0", &grads.hidden0, &|i, d| {
            loss(dims, &p, &w, &bumped(&h0, i, d), &c0, &weights)
        });
        check("cell0", &grads.cell0, &|i, d| {
            loss(dims, &p, &w, &h0, &bumped(&c0, i, d), &weights)
        });
    }
}

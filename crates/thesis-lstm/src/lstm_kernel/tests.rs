use super::backward::gate_columns_transposed;
use super::forward::gate_columns;
use super::math::{exp, sigmoid, tanh};
use super::products::{Packed, View, gemv, matmul_add, packed_product, packed_product_available};
#[cfg(target_arch = "x86_64")]
use super::simd::gemv_avx2;
use super::*;

fn pseudo_random(n: usize, seed: u32, scale: f32) -> Vec<f32> {
    let mut stream = random::SplitMix64::new(u64::from(seed));
    (0..n)
        .map(|_| ((stream.next_unit() - 0.5) * 2.0 * f64::from(scale)) as f32)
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
#[allow(clippy::too_many_arguments)]
fn loss(
    dims: Dims,
    p: &[f32],
    w: &[f32],
    h0: &[f32],
    c0: &[f32],
    weights: &[f32],
    threads: usize,
) -> f64 {
    let out = forward(dims, p.to_vec(), w, h0, c0, threads);
    out.states
        .iter()
        .zip(weights)
        .map(|(&s, &k)| f64::from(s) * f64::from(k))
        .sum()
}

fn matmul_add_1(dst: &mut [f32], lhs: View<'_>, rhs: View<'_>) {
    matmul_add(dst, lhs, rhs, 1);
}

#[test]
fn matmul_add_matches_a_naive_product_with_transposes() {
    let a = pseudo_random(3 * 5, 7, 1.0);
    let b = pseudo_random(5 * 4, 8, 1.0);
    let mut dst = vec![1.0f32; 3 * 4];
    matmul_add_1(&mut dst, View::rows(&a, 3, 5), View::rows(&b, 5, 4));
    for r in 0..3 {
        for c in 0..4 {
            let want: f32 = 1.0 + (0..5).map(|k| a[r * 5 + k] * b[k * 4 + c]).sum::<f32>();
            assert!((dst[r * 4 + c] - want).abs() < 1e-5);
        }
    }
    // aᵀ [5, 3] · a [3, 5], on one and on two threads.
    for threads in [1, 2] {
        let mut gram = vec![0.0f32; 25];
        matmul_add(
            &mut gram,
            View::rows(&a, 3, 5).transposed(),
            View::rows(&a, 3, 5),
            threads,
        );
        for r in 0..5 {
            for c in 0..5 {
                let want: f32 = (0..3).map(|k| a[k * 5 + r] * a[k * 5 + c]).sum();
                assert!((gram[r * 5 + c] - want).abs() < 1e-5);
            }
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
        matmul_add_1(&mut fast, View::rows(&a, m, 37), View::rows(&w, 37, 29));
        let wt: Vec<f32> = (0..29 * 37).map(|i| w[(i % 37) * 29 + i / 37]).collect();
        let mut via_transpose = vec![0.5f32; m * 29];
        matmul_add_1(
            &mut via_transpose,
            View::rows(&a, m, 37),
            View::rows(&wt, 29, 37).transposed(),
        );
        for r in 0..m {
            for c in 0..29 {
                let want: f32 = 0.5 + (0..37).map(|k| a[r * 37 + k] * w[k * 29 + c]).sum::<f32>();
                assert!((fast[r * 29 + c] - want).abs() < 1e-4, "m {m}");
                assert!((via_transpose[r * 29 + c] - want).abs() < 1e-4, "m {m}");
            }
        }
    }
}

/// The matrix-vector product, full blocks and remainders.
#[test]
#[cfg(target_arch = "x86_64")]
fn matrix_vector_products_match_a_naive_product() {
    for (k, n) in [(3, 5), (7, 64), (9, 130), (300, 300), (11, 1200)] {
        let x = pseudo_random(k, 13, 1.0);
        let w = pseudo_random(k * n, 14, 1.0);
        let want: Vec<f32> = (0..n)
            .map(|j| (0..k).map(|i| x[i] * w[i * n + j]).sum())
            .collect();
        if !(std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")) {
            return;
        }
        let mut out = vec![f32::NAN; n];
        // SAFETY: the CPU has the features (checked above).
        unsafe { gemv_avx2(&x, &w, &mut out) };
        for (j, (a, b)) in out.iter().zip(&want).enumerate() {
            assert!((a - b).abs() < 1e-4 * (1.0 + b.abs()), "{k}x{n} [{j}]");
        }
    }
}

/// The packed product, for tiles of every row count and panels of every width, matches a
/// naive product, and each row gives the matrix-vector product's bits.
#[test]
fn packed_products_match_a_naive_product_and_the_matrix_vector_bits() {
    if !packed_product_available() {
        return;
    }
    for (k, n) in [(3, 5), (7, 48), (9, 130), (300, 300), (37, 97)] {
        let w = pseudo_random(k * n, 15, 1.0);
        let packed = Packed::new(&w, k, n);
        for m in [1, 2, 5, 8, 9, 17] {
            // Rows `k + 3` apart, as the recurrence's strided views are.
            let stride = k + 3;
            let a = pseudo_random(m * stride, 16, 1.0);
            let view = View::strided(a.as_ptr(), a.len(), 0, m, k, stride);
            let mut out = vec![f32::NAN; m * n];
            // SAFETY: nobody writes `a`; AVX-512 is available (checked above).
            unsafe { packed_product(&mut out, view, &packed) };
            for r in 0..m {
                let x = &a[r * stride..r * stride + k];
                for j in 0..n {
                    let want: f32 = (0..k).map(|i| x[i] * w[i * n + j]).sum();
                    let got = out[r * n + j];
                    assert!(
                        (got - want).abs() < 1e-4 * (1.0 + want.abs()),
                        "{m}x{k}x{n}"
                    );
                }
                let mut row = vec![0.0f32; n];
                if gemv(x, &w, &mut row) {
                    let bits = |v: &[f32]| v.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&out[r * n..(r + 1) * n]), bits(&row), "{m}x{k}x{n}");
                }
            }
        }
    }
}

#[test]
fn strided_views_read_every_other_row_block() {
    // Rows of 3 taken 5 apart from offset 1 of a 2 x 5 buffer: [[1, 2, 3], [6, 7, 8]].
    let data: Vec<f32> = (0..10).map(|v| v as f32).collect();
    let view = View::strided(data.as_ptr(), data.len(), 1, 2, 3, 5);
    let ones = vec![1.0f32; 3];
    let mut sums = vec![0.0f32; 2];
    matmul_add_1(&mut sums, view, View::rows(&ones, 3, 1));
    assert_eq!(sums, vec![6.0, 21.0]);
}

#[test]
fn fast_exp_sigmoid_and_tanh_match_the_standard_library() {
    for k in -2000..=2000 {
        let x = k as f32 * 0.05;
        let e = f64::from(x).exp();
        if x.abs() < 80.0 {
            assert!(
                (f64::from(exp(x)) - e).abs() <= 3e-7 * e,
                "exp({x}) {} vs {e}",
                exp(x)
            );
        }
        let s = 1.0 / (1.0 + (-f64::from(x)).exp());
        assert!((f64::from(sigmoid(x)) - s).abs() < 2e-7, "sigmoid({x})");
        let t = f64::from(x).tanh();
        assert!((f64::from(tanh(x)) - t).abs() < 3e-7, "tanh({x})");
    }
    // Far outside the clamp the functions saturate instead of overflowing.
    assert!(sigmoid(-1e4) < 1e-30 && sigmoid(1e4) == 1.0);
    assert!(tanh(1e4) == 1.0 && tanh(-1e4) == -1.0);
}

/// The exponent field built from the bits of a sum is the one the integer conversion built.
#[test]
fn exp_gives_the_bits_of_the_integer_conversion() {
    let by_conversion = |x: f32| {
        let x = x.clamp(-87.0, 88.0);
        let n = (x * std::f32::consts::LOG2_E + 0.5).floor();
        f32::from_bits(((n as i32 + 127) as u32) << 23)
    };
    for k in -200_000..=200_000 {
        let x = k as f32 * 0.0005;
        let n = (x.clamp(-87.0, 88.0) * std::f32::consts::LOG2_E + 0.5).floor();
        let biased = f32::from_bits((n + (127.0 + 12_582_912.0)).to_bits() << 23);
        assert_eq!(biased.to_bits(), by_conversion(x).to_bits(), "2^n for {x}");
    }
    assert!(exp(f32::NAN).is_nan());
}

#[test]
fn ranges_are_split_into_contiguous_near_equal_parts() {
    assert_eq!(split(300, 2), vec![0..150, 150..300]);
    assert_eq!(split(5, 2), vec![0..2, 2..5]);
    assert_eq!(split(3, 8), vec![0..1, 1..2, 2..3]);
    assert_eq!(split(7, 0), vec![0..7]);
}

#[test]
fn several_rows_are_split_by_rows_and_one_row_by_units() {
    let dims = |batch| Dims {
        batch,
        time: 4,
        hidden: 6,
    };
    let part = |rows, units| Part { rows, units };
    assert_eq!(
        plan(dims(16), 2),
        (vec![part(0..8, 0..6), part(8..16, 0..6)], 1)
    );
    assert_eq!(
        plan(dims(1), 2),
        (vec![part(0..1, 0..3), part(0..1, 3..6)], 2)
    );
    assert_eq!(plan(dims(3), 1), (vec![part(0..3, 0..6)], 1));
}

#[test]
fn gate_columns_pick_each_gates_columns_of_the_units() {
    let hidden = 3;
    let w: Vec<f32> = (0..hidden * 4 * hidden).map(|v| v as f32).collect();
    let columns = gate_columns(&w, hidden, 1..3);
    // Row 0 of W is 0..12: units 1, 2 of gates i, f, c, o are 1 2, 4 5, 7 8, 10 11.
    assert_eq!(&columns[..8], &[1.0, 2.0, 4.0, 5.0, 7.0, 8.0, 10.0, 11.0]);
    let transposed = gate_columns_transposed(&w, hidden, 1..3);
    // [4H, 2]: row n holds W[1, n], W[2, n].
    for n in 0..4 * hidden {
        assert_eq!(transposed[n * 2], w[4 * hidden + n]);
        assert_eq!(transposed[n * 2 + 1], w[2 * 4 * hidden + n]);
    }
}

/// Saturated gates give zeros, not subnormal numbers, forward and backward.
#[test]
fn saturated_gates_write_no_subnormal_numbers() {
    let dims = Dims {
        batch: 2,
        time: 6,
        hidden: 8,
    };
    let (_, w, h0, c0) = setup(dims);
    // Pre-activations of -95 and +95: every sigmoid is about 5e-42 or 1.
    let p: Vec<f32> = (0..dims.batch * dims.time * 4 * dims.hidden)
        .map(|k| if k % 3 == 0 { 95.0 } else { -95.0 })
        .collect();
    let d_states = pseudo_random(dims.batch * dims.time * 2 * dims.hidden, 5, 1e-20);
    let fwd = forward(dims, p, &w, &h0, &c0, 1);
    let grads = backward(dims, &fwd, &w, &h0, &c0, &d_states, 1);
    let all = [
        &fwd.states,
        &fwd.activations,
        &grads.projected,
        &grads.recurrent,
        &grads.hidden0,
        &grads.cell0,
    ];
    for values in all {
        assert!(values.iter().all(|v| v.is_finite() && !v.is_subnormal()));
    }
}

/// Several threads give the one-thread results, for even and uneven splits of the units.
#[test]
fn every_thread_count_gives_the_same_forward_and_backward() {
    // Batch 1 splits the units (with a barrier per step), larger batches the rows; a
    // hidden width of 70 takes the full 64-column blocks of the matrix-vector product.
    for (batch, time, hidden) in [(3, 7, 5), (1, 9, 4), (1, 6, 70), (2, 4, 33)] {
        let dims = Dims {
            batch,
            time,
            hidden,
        };
        let (p, w, h0, c0) = setup(dims);
        let d_states = pseudo_random(batch * time * 2 * hidden, 12, 1.0);
        let one = forward(dims, p.clone(), &w, &h0, &c0, 1);
        let one_grads = backward(dims, &one, &w, &h0, &c0, &d_states, 1);
        for threads in [2, 3, 8] {
            let many = forward(dims, p.clone(), &w, &h0, &c0, threads);
            let grads = backward(dims, &many, &w, &h0, &c0, &d_states, threads);
            let close = |name: &str, a: &[f32], b: &[f32]| {
                assert_eq!(a.len(), b.len(), "{name}");
                for (k, (x, y)) in a.iter().zip(b).enumerate() {
                    assert!(
                        (x - y).abs() <= 1e-5 * (1.0 + y.abs()),
                        "{name}[{k}] with {threads} threads, {dims:?}: {x} vs {y}"
                    );
                }
            };
            close("states", &many.states, &one.states);
            close("activations", &many.activations, &one.activations);
            close("d projected", &grads.projected, &one_grads.projected);
            close("d recurrent", &grads.recurrent, &one_grads.recurrent);
            close("d hidden0", &grads.hidden0, &one_grads.hidden0);
            close("d cell0", &grads.cell0, &one_grads.cell0);
        }
    }
}

/// Batch 2 (rows split between threads, matrix products) and batch 1 (units split,
/// matrix-vector products), each on one and two threads.
#[test]
fn backward_matches_finite_differences_on_one_and_two_threads() {
    for (batch, threads) in [(2, 1), (2, 2), (1, 1), (1, 2)] {
        let dims = Dims {
            batch,
            time: 5,
            hidden: 3,
        };
        let (p, w, h0, c0) = setup(dims);
        let weights = pseudo_random(dims.batch * dims.time * 2 * dims.hidden, 9, 1.0);
        let fwd = forward(dims, p.clone(), &w, &h0, &c0, threads);
        let grads = backward(dims, &fwd, &w, &h0, &c0, &weights, threads);

        let eps = 1e-3f32;
        let check = |name: &str, analytic: &[f32], perturb: &dyn Fn(usize, f32) -> f64| {
            for (index, &a) in analytic.iter().enumerate() {
                let numeric = (perturb(index, eps) - perturb(index, -eps)) / (2.0 * f64::from(eps));
                assert!(
                    (numeric - f64::from(a)).abs() < 2e-3 * (1.0 + numeric.abs()),
                    "{name}[{index}] ({threads} threads): numeric {numeric}, analytic {a}"
                );
            }
        };
        let bumped = |v: &[f32], i: usize, d: f32| {
            let mut v = v.to_vec();
            v[i] += d;
            v
        };
        check("projected", &grads.projected, &|i, d| {
            loss(dims, &bumped(&p, i, d), &w, &h0, &c0, &weights, threads)
        });
        check("recurrent", &grads.recurrent, &|i, d| {
            loss(dims, &p, &bumped(&w, i, d), &h0, &c0, &weights, threads)
        });
        check("hidden0", &grads.hidden0, &|i, d| {
            loss(dims, &p, &w, &bumped(&h0, i, d), &c0, &weights, threads)
        });
        check("cell0", &grads.cell0, &|i, d| {
            loss(dims, &p, &w, &h0, &bumped(&c0, i, d), &weights, threads)
        });
    }
}

/// A bias added in the gate pass gives the bits of the same bias added to the pre-activations
/// first, and its gradient is the pre-activations' summed over the batch and the steps.
#[test]
fn a_bias_added_in_the_gate_pass_is_one_added_to_the_pre_activations() {
    for (batch, time, hidden, threads) in
        [(3, 7, 5, 1), (3, 7, 5, 2), (1, 6, 70, 2), (16, 4, 33, 2)]
    {
        let dims = Dims {
            batch,
            time,
            hidden,
        };
        let g = 4 * hidden;
        let (p, w, h0, c0) = setup(dims);
        let bias = pseudo_random(g, 17, 0.5);
        let biased: Vec<f32> = p
            .chunks_exact(g)
            .flat_map(|row| row.iter().zip(&bias).map(|(x, b)| x + b))
            .collect();
        let added = forward(dims, biased, &w, &h0, &c0, threads);
        let mut in_gates = Forward {
            activations: p,
            states: vec![f32::NAN; batch * time * 2 * hidden],
        };
        let initial = Initial {
            recurrent: &w,
            hidden0: &h0,
            cell0: &c0,
        };
        let Forward {
            states,
            activations,
        } = &mut in_gates;
        forward_into(dims, activations, states, &bias, &initial, threads);
        let bits = |v: &[f32]| v.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&in_gates.states), bits(&added.states), "{dims:?}");
        assert_eq!(
            bits(&in_gates.activations),
            bits(&added.activations),
            "{dims:?}"
        );

        let d_states = pseudo_random(batch * time * 2 * hidden, 18, 1.0);
        let grads = backward(dims, &in_gates, &w, &h0, &c0, &d_states, threads);
        for n in 0..g {
            let want: f64 = grads
                .projected
                .chunks_exact(g)
                .map(|row| f64::from(row[n]))
                .sum();
            let got = f64::from(grads.bias[n]);
            assert!(
                (got - want).abs() < 1e-5 * (1.0 + want.abs()),
                "{dims:?} [{n}]: {got} vs {want}"
            );
        }
    }
}

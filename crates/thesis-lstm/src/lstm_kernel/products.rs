//! The matrix products: the per-step product of the recurrence ([`product_into`], on weights
//! packed once per recurrence), the large products through `gemm` ([`matmul`]), and the
//! views both read.

use std::cell::Cell;
use std::marker::PhantomData;

/// A read-only matrix view with element `(r, c)` at `ptr + r * row_stride + c * col_stride`.
/// A raw pointer rather than a slice: a view into a shared buffer must not claim the elements
/// between its rows, which other threads write.
#[derive(Clone, Copy)]
pub(super) struct View<'a> {
    pub(super) ptr: *const f32,
    pub(super) rows: usize,
    pub(super) cols: usize,
    pub(super) row_stride: usize,
    pub(super) col_stride: usize,
    data: PhantomData<&'a [f32]>,
}

impl<'a> View<'a> {
    /// A row-major `rows x cols` matrix filling `data`.
    pub(super) fn rows(data: &'a [f32], rows: usize, cols: usize) -> Self {
        assert_eq!(data.len(), rows * cols, "matrix of {rows} x {cols}");
        Self::strided(data.as_ptr(), data.len(), 0, rows, cols, cols)
    }

    /// Rows of `cols` elements `row_stride` apart from `start` in a buffer of `len` elements.
    pub(super) fn strided(
        ptr: *const f32,
        len: usize,
        start: usize,
        rows: usize,
        cols: usize,
        row_stride: usize,
    ) -> Self {
        if rows > 0 && cols > 0 {
            assert!(
                start + (rows - 1) * row_stride + cols <= len,
                "matrix view out of bounds"
            );
        }
        Self {
            // SAFETY: `start` is within the buffer (checked above) or the view is empty.
            ptr: ptr.wrapping_add(start),
            rows,
            cols,
            row_stride,
            col_stride: 1,
            data: PhantomData,
        }
    }

    pub(super) fn transposed(self) -> Self {
        Self {
            rows: self.cols,
            cols: self.rows,
            row_stride: self.col_stride,
            col_stride: self.row_stride,
            ..self
        }
    }
}

/// A part's recurrent weights `[k, n]` as its per-step products read them: row-major, and for
/// several rows on a CPU with AVX-512 also packed for [`packed_product`] (packed once per
/// recurrence; `gemm` would pack the weights again at every step).
pub(super) struct StepWeights {
    plain: Vec<f32>,
    k: usize,
    n: usize,
    packed: Option<Packed>,
}

impl StepWeights {
    /// `plain` is row-major `[k, n]`; `rows` the rows of the products it will take part in.
    pub(super) fn new(plain: Vec<f32>, k: usize, n: usize, rows: usize) -> Self {
        assert_eq!(plain.len(), k * n, "weights [k, n]");
        let packed = (rows > 1 && packed_product_available()).then(|| Packed::new(&plain, k, n));
        Self {
            plain,
            k,
            n,
            packed,
        }
    }
}

/// Columns per panel of [`Packed`]: three 16-lane vectors.
pub(super) const PANEL: usize = 48;

/// A row-major `[k, n]` matrix cut into panels of [`PANEL`] columns, each stored as `k` rows of
/// `PANEL` contiguous values (the last panel zero-padded): what [`packed_product`] streams.
///
/// Each product streams the panels in the opposite order from the one before (`reversed`).
/// The thesis's `[300, 1200]` weights (1.4 MB) do not fit a Zen 5 core's 1 MB L2 cache: in
/// one order every step, each step found none of them there, its last panels having evicted
/// its first. Reversed, a step starts with the panels the last one ended with, still cached.
/// The order changes no result: each column's sums are the same either way.
pub(super) struct Packed {
    pub(super) data: Vec<f32>,
    pub(super) k: usize,
    pub(super) n: usize,
    pub(super) reversed: Cell<bool>,
}

impl Packed {
    pub(super) fn new(plain: &[f32], k: usize, n: usize) -> Self {
        let panels = n.div_ceil(PANEL);
        let mut data = vec![0.0f32; panels * k * PANEL];
        for (p, panel) in data.chunks_exact_mut(k * PANEL).enumerate() {
            let (start, width) = (p * PANEL, PANEL.min(n - p * PANEL));
            for (kk, row) in panel.chunks_exact_mut(PANEL).enumerate() {
                row[..width].copy_from_slice(&plain[kk * n + start..kk * n + start + width]);
            }
        }
        Self {
            data,
            k,
            n,
            reversed: Cell::new(false),
        }
    }
}

/// `dst [m, n] = lhs [m, k] · weights [k, n]` (`dst` and `weights` row-major) on this
/// thread: the per-step product of the recurrence. One row (batch 1) is a matrix-vector
/// product, which [`gemv`] does at the speed the weights stream from cache; several rows take
/// [`packed_product`] where the weights were packed for it.
///
/// # Safety
/// No thread may write `lhs`'s elements meanwhile.
pub(super) unsafe fn product_into(dst: &mut [f32], lhs: View<'_>, weights: &StepWeights) {
    let (k, n) = (weights.k, weights.n);
    assert_eq!(lhs.cols, k, "inner dimensions");
    assert_eq!(dst.len(), lhs.rows * n, "product [m, n]");
    if let Some(packed) = &weights.packed {
        // SAFETY: the caller's contract.
        unsafe { packed_product(dst, lhs, packed) };
        return;
    }
    if lhs.rows == 1 {
        // SAFETY: the view addresses `k` contiguous elements (column stride 1, checked when it
        // was made), which nobody writes (the caller's contract).
        let x = unsafe { std::slice::from_raw_parts(lhs.ptr, k) };
        if gemv(x, &weights.plain, dst) {
            return;
        }
    }
    // SAFETY: `dst` is exclusively borrowed and exactly m x n; the view is the caller's.
    unsafe {
        matmul(
            dst.as_mut_ptr(),
            n,
            lhs,
            View::rows(&weights.plain, k, n),
            false,
            1,
        )
    };
}

/// Whether [`packed_product`] runs here (AVX-512).
pub(super) fn packed_product_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `dst [m, n] = lhs [m, k] · packed [k, n]` for the recurrence's step shapes (a few rows,
/// `k` and `n` in the hundreds): tiles of up to 8 rows by one panel, whose 24 vector sums stay
/// in registers while the panel streams past once. Every sum runs over `k` in order, one
/// fused multiply-add at a time from zero, as in [`gemv`], so a row's result does not depend
/// on how many rows are multiplied with it.
///
/// # Safety
/// No thread may write `lhs`'s elements meanwhile; the CPU must have AVX-512
/// ([`packed_product_available`]).
pub(super) unsafe fn packed_product(dst: &mut [f32], lhs: View<'_>, packed: &Packed) {
    assert!(
        lhs.col_stride == 1 && lhs.cols == packed.k,
        "lhs [m, k], rows contiguous"
    );
    assert_eq!(dst.len(), lhs.rows * packed.n, "product [m, n]");
    #[cfg(target_arch = "x86_64")]
    // SAFETY: the caller's contract; the sizes are checked above.
    unsafe {
        super::simd::product_avx512(dst, lhs, packed)
    };
    #[cfg(not(target_arch = "x86_64"))]
    unreachable!("packed weights are made only where AVX-512 is available");
}

/// `out [n] = x [k] · w [k, n]` (row-major) with AVX2; `false` (and nothing done) on a CPU
/// without it, where `gemm` does it instead. (An AVX-512 version, with twice the columns per
/// block, was 5% slower in the whole forward pass on the 2-core test machine.)
pub(super) fn gemv(x: &[f32], w: &[f32], out: &mut [f32]) -> bool {
    assert_eq!(w.len(), x.len() * out.len(), "w [k, n]");
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has the features the function is compiled for.
        unsafe { super::simd::gemv_avx2(x, w, out) };
        return true;
    }
    false
}

/// `dst [m, n] (row-major) += lhs [m, k] · rhs [k, n]`, on `threads` threads.
pub(super) fn matmul_add(dst: &mut [f32], lhs: View<'_>, rhs: View<'_>, threads: usize) {
    assert_eq!(dst.len(), lhs.rows * rhs.cols, "destination [m, n]");
    // SAFETY: `dst` is exactly m x n and exclusively borrowed, so it aliases neither view.
    unsafe { matmul(dst.as_mut_ptr(), rhs.cols, lhs, rhs, true, threads) };
}

/// `dst [m, n]` (rows `dst_row_stride` apart) `= lhs [m, k] · rhs [k, n]`, plus the old `dst`
/// when `accumulate`, on `threads` threads (`gemm`'s pool for more than one).
///
/// # Safety
/// `dst` must be valid for writes of the `m x n` elements it addresses, which no other thread
/// may access meanwhile; no thread may write the views' elements meanwhile.
unsafe fn matmul(
    dst: *mut f32,
    dst_row_stride: usize,
    lhs: View<'_>,
    rhs: View<'_>,
    accumulate: bool,
    threads: usize,
) {
    let (m, k, n) = (lhs.rows, lhs.cols, rhs.cols);
    assert_eq!(rhs.rows, k, "inner dimensions");
    if m == 0 || n == 0 {
        return;
    }
    let parallelism = if threads > 1 {
        gemm::Parallelism::Rayon(threads)
    } else {
        gemm::Parallelism::None
    };
    // SAFETY: the views were bounds-checked when made, `dst` is the caller's contract.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst,
            1,
            dst_row_stride as isize,
            accumulate,
            lhs.ptr,
            lhs.col_stride as isize,
            lhs.row_stride as isize,
            rhs.ptr,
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

/// Asks for the cache lines of `len` values from `base + start` ahead of their use. Only a hint:
/// it reads nothing and cannot fault, so the range may be approximate.
#[inline]
pub(super) fn prefetch(base: *const f32, start: usize, len: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let first = base.wrapping_add(start).cast::<i8>();
        for line in (0..len * 4).step_by(64) {
            // SAFETY: a prefetch of any address is defined (it is dropped if invalid).
            unsafe { _mm_prefetch::<_MM_HINT_T0>(first.wrapping_add(line)) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (base, start, len);
}

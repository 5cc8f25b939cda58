//! The hand-vectorised kernels of the products (x86-64 only): the packed AVX-512 micro-kernel
//! of the per-step product and the AVX2 matrix-vector product.

use std::arch::x86_64::{
    __m512, _mm512_fmadd_ps, _mm512_loadu_ps, _mm512_mask_storeu_ps, _mm512_set1_ps,
    _mm512_setzero_ps,
};

use super::products::{PANEL, Packed, View};

/// See [`packed_product`](super::products::packed_product); sizes checked there.
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn product_avx512(dst: &mut [f32], lhs: View<'_>, packed: &Packed) {
    let (m, k, n) = (lhs.rows, packed.k, packed.n);
    let panels = n.div_ceil(PANEL);
    let reversed = packed.reversed.replace(!packed.reversed.get());
    for i in 0..panels {
        let p = if reversed { panels - 1 - i } else { i };
        let start = p * PANEL;
        let width = PANEL.min(n - start);
        // Lanes of each of the panel's three vectors that hold columns of the product.
        let mask = |v: usize| {
            let lanes = width.saturating_sub(16 * v).min(16);
            ((1u32 << lanes) - 1) as u16
        };
        let masks = [mask(0), mask(1), mask(2)];
        let vectors = width.div_ceil(16);
        // SAFETY (all below): the panel holds k x PANEL values; rows r0..r0 + mr of lhs
        // and of dst are in bounds (the view was checked when made, dst is m x n), and
        // the masks keep the stores within the n columns.
        let panel = unsafe { packed.data.as_ptr().add(p * k * PANEL) };
        let mut r0 = 0;
        while r0 < m {
            let mr = (m - r0).min(8);
            let a = lhs.ptr.wrapping_add(r0 * lhs.row_stride);
            let d = unsafe { dst.as_mut_ptr().add(r0 * n + start) };
            let tile = Tile {
                a,
                lda: lhs.row_stride,
                panel,
                k,
                dst: d,
                ldd: n,
                masks,
            };
            macro_rules! by_rows {
                ($nv:literal) => {
                    match mr {
                        8 => unsafe { tile.run::<8, $nv>() },
                        7 => unsafe { tile.run::<7, $nv>() },
                        6 => unsafe { tile.run::<6, $nv>() },
                        5 => unsafe { tile.run::<5, $nv>() },
                        4 => unsafe { tile.run::<4, $nv>() },
                        3 => unsafe { tile.run::<3, $nv>() },
                        2 => unsafe { tile.run::<2, $nv>() },
                        _ => unsafe { tile.run::<1, $nv>() },
                    }
                };
            }
            match vectors {
                3 => by_rows!(3),
                2 => by_rows!(2),
                _ => by_rows!(1),
            }
            r0 += mr;
        }
    }
}

/// One tile: `MR` rows of `lhs` (from `a`, `lda` apart) times `NV` vectors of a panel.
struct Tile {
    a: *const f32,
    lda: usize,
    panel: *const f32,
    k: usize,
    dst: *mut f32,
    ldd: usize,
    masks: [u16; 3],
}

impl Tile {
    /// # Safety
    /// The pointers address `MR` rows of `k` values, `k` panel rows and `MR` rows of the
    /// masked destination; AVX-512 is available.
    #[target_feature(enable = "avx512f")]
    #[inline]
    unsafe fn run<const MR: usize, const NV: usize>(&self) {
        let mut sums: [[__m512; NV]; MR] = [[_mm512_setzero_ps(); NV]; MR];
        for kk in 0..self.k {
            // SAFETY: in bounds by the contract.
            unsafe {
                let row = self.panel.add(kk * PANEL);
                let mut w: [__m512; NV] = [_mm512_setzero_ps(); NV];
                for (v, w) in w.iter_mut().enumerate() {
                    *w = _mm512_loadu_ps(row.add(16 * v));
                }
                for (r, sums) in sums.iter_mut().enumerate() {
                    let x = _mm512_set1_ps(*self.a.add(r * self.lda + kk));
                    for (sum, &w) in sums.iter_mut().zip(&w) {
                        *sum = _mm512_fmadd_ps(x, w, *sum);
                    }
                }
            }
        }
        for (r, sums) in sums.iter().enumerate() {
            for (v, &sum) in sums.iter().enumerate() {
                // SAFETY: the masks keep the store within the destination's columns.
                unsafe {
                    _mm512_mask_storeu_ps(self.dst.add(r * self.ldd + 16 * v), self.masks[v], sum)
                };
            }
        }
    }
}

#[target_feature(enable = "avx2,fma")]
pub(super) fn gemv_avx2(x: &[f32], w: &[f32], out: &mut [f32]) {
    gemv_body::<64>(x, w, out);
}

/// `BLOCK` columns at a time: their sums stay in eight vector registers while the rows of
/// `w` stream past, so `w` is read once and nothing else is. Compiled with FMA only.
#[inline(always)]
fn gemv_body<const BLOCK: usize>(x: &[f32], w: &[f32], out: &mut [f32]) {
    let n = out.len();
    let mut start = 0;
    while start < n {
        let width = BLOCK.min(n - start);
        let mut sums = [0.0f32; BLOCK];
        if width == BLOCK {
            for (k, &xk) in x.iter().enumerate() {
                let row = &w[k * n + start..k * n + start + BLOCK];
                for j in 0..BLOCK {
                    sums[j] = xk.mul_add(row[j], sums[j]);
                }
            }
        } else {
            for (k, &xk) in x.iter().enumerate() {
                let row = &w[k * n + start..k * n + start + width];
                for (sum, &wkj) in sums.iter_mut().zip(row) {
                    *sum = xk.mul_add(wkj, *sum);
                }
            }
        }
        out[start..start + width].copy_from_slice(&sums[..width]);
        start += width;
    }
}

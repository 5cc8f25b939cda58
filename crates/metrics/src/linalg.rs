//! Small dense symmetric linear algebra: a cyclic Jacobi eigen solver and the matrix square
//! root built on it.
//!
//! Written here rather than taken from `nalgebra`: the only need is the eigen-decomposition of
//! symmetric covariances of some 30-70 dimensions, which cyclic Jacobi does to full precision
//! in well under a millisecond, and a 100-line solver keeps the dependency tree (and the build
//! time on two cores) as it is.

/// A symmetric `n x n` matrix, row-major.
pub type Matrix = Vec<f64>;

/// Eigenvalues and eigenvectors of the symmetric matrix `a` (`n * n`, row-major; only its
/// symmetric part is used): `(values, vectors)` with `vectors[i * n + k]` the `i`-th component
/// of the `k`-th eigenvector, so `a = V diag(values) V^T`. Cyclic Jacobi rotations until the
/// off-diagonal mass is below `1e-15` of the total (at most 100 sweeps).
pub fn symmetric_eigen(a: &[f64], n: usize) -> (Vec<f64>, Matrix) {
    assert_eq!(a.len(), n * n, "a symmetric matrix of n * n values");
    let mut m: Matrix = (0..n * n)
        .map(|ij| 0.5 * (a[ij] + a[(ij % n) * n + ij / n]))
        .collect();
    let mut v: Matrix = (0..n * n)
        .map(|ij| if ij / n == ij % n { 1.0 } else { 0.0 })
        .collect();
    let total: f64 = m.iter().map(|x| x * x).sum();
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| m[i * n + j] * m[i * n + j])
            .sum();
        if off <= 1e-30 * total || off == 0.0 {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = m[p * n + q];
                if apq == 0.0 {
                    continue;
                }
                let app = m[p * n + p];
                let aqq = m[q * n + q];
                let theta = (aqq - app) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let mkp = m[k * n + p];
                    let mkq = m[k * n + q];
                    m[k * n + p] = c * mkp - s * mkq;
                    m[k * n + q] = s * mkp + c * mkq;
                }
                for k in 0..n {
                    let mpk = m[p * n + k];
                    let mqk = m[q * n + k];
                    m[p * n + k] = c * mpk - s * mqk;
                    m[q * n + k] = s * mpk + c * mqk;
                }
                for k in 0..n {
                    let vkp = v[k * n + p];
                    let vkq = v[k * n + q];
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    ((0..n).map(|i| m[i * n + i]).collect(), v)
}

/// The symmetric positive semi-definite square root of the symmetric matrix `a`:
/// `V diag(sqrt(max(l, 0))) V^T` (negative eigenvalues, rounding noise of a covariance, count
/// as 0).
pub fn sqrtm_symmetric(a: &[f64], n: usize) -> Matrix {
    let (values, v) = symmetric_eigen(a, n);
    let roots: Vec<f64> = values.iter().map(|l| l.max(0.0).sqrt()).collect();
    let mut out = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            out[i * n + j] = (0..n).map(|k| v[i * n + k] * roots[k] * v[j * n + k]).sum();
        }
    }
    out
}

/// The matrix product `a b` of two `n x n` matrices.
pub fn matmul(a: &[f64], b: &[f64], n: usize) -> Matrix {
    let mut out = vec![0.0; n * n];
    for i in 0..n {
        for k in 0..n {
            let aik = a[i * n + k];
            if aik == 0.0 {
                continue;
            }
            for j in 0..n {
                out[i * n + j] += aik * b[k * n + j];
            }
        }
    }
    out
}

//! Small helpers on faer matrices that faer does not provide as such.

use faer::{Mat, MatRef};

/// `true` if every entry is finite.
pub(crate) fn all_finite(m: MatRef<'_, f64>) -> bool {
    (0..m.ncols()).all(|j| (0..m.nrows()).all(|i| m[(i, j)].is_finite()))
}

/// Replaces a square matrix by (M + Mᵀ)/2.
pub(crate) fn symmetrize(m: &mut Mat<f64>) {
    let n = m.nrows();
    for j in 0..n {
        for i in j + 1..n {
            let v = 0.5 * (m[(i, j)] + m[(j, i)]);
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
}

/// Induced 1-norm (largest absolute column sum).
pub(crate) fn norm_1(m: MatRef<'_, f64>) -> f64 {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Largest |M\[i,j\] − M\[j,i\]| relative to the largest |M\[i,j\]| (0 for M = 0).
pub(crate) fn asymmetry(m: MatRef<'_, f64>) -> f64 {
    let n = m.nrows();
    let mut big = 0.0f64;
    let mut diff = 0.0f64;
    for j in 0..n {
        for i in 0..n {
            big = big.max(m[(i, j)].abs());
            diff = diff.max((m[(i, j)] - m[(j, i)]).abs());
        }
    }
    if big > 0.0 { diff / big } else { 0.0 }
}

/// (M + Mᵀ)/2 as a new matrix.
pub(crate) fn symmetric_part(m: MatRef<'_, f64>) -> Mat<f64> {
    let n = m.nrows();
    Mat::from_fn(n, n, |i, j| 0.5 * (m[(i, j)] + m[(j, i)]))
}

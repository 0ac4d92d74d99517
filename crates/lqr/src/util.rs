//! The solver's internal matrix type [`Dense`], small helpers that faer does not provide
//! as such, and kernels that take the fixed-size route of [`crate::small`] for small
//! matrices and faer's routines otherwise.

// `!(x > tol)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::ops::{Index, IndexMut, Sub};

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};

use crate::small;

/// A column-major matrix in a plain `Vec` (leading dimension = number of rows): the
/// solver's internal storage, seen by faer's routines as a [`MatRef`] without copying.
///
/// faer's [`Mat`] allocates padded, 64-byte-aligned memory through `posix_memalign`,
/// about 0.5k instructions per matrix in glibc, more than the arithmetic of a 4×4
/// product; the solver creates some forty matrices per solve.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Dense {
    nrows: usize,
    ncols: usize,
    data: Vec<f64>,
}

impl Dense {
    pub(crate) fn zeros(nrows: usize, ncols: usize) -> Self {
        Self {
            nrows,
            ncols,
            data: zeros(nrows * ncols),
        }
    }

    pub(crate) fn identity(n: usize) -> Self {
        let mut m = Self::zeros(n, n);
        for i in 0..n {
            m[(i, i)] = 1.0;
        }
        m
    }

    /// The matrix with entries `f(i, j)`, filled column by column.
    pub(crate) fn from_fn(
        nrows: usize,
        ncols: usize,
        mut f: impl FnMut(usize, usize) -> f64,
    ) -> Self {
        let mut data = Vec::with_capacity(nrows * ncols);
        for j in 0..ncols {
            data.extend((0..nrows).map(|i| f(i, j)));
        }
        Self { nrows, ncols, data }
    }

    /// `data` holds the matrix column-major.
    pub(crate) fn from_col_major(nrows: usize, ncols: usize, data: Vec<f64>) -> Self {
        assert_eq!(data.len(), nrows * ncols);
        Self { nrows, ncols, data }
    }

    pub(crate) fn from_ref(m: MatRef<'_, f64>) -> Self {
        Self::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
    }

    pub(crate) fn nrows(&self) -> usize {
        self.nrows
    }

    pub(crate) fn ncols(&self) -> usize {
        self.ncols
    }

    pub(crate) fn as_ref(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.data, self.nrows, self.ncols)
    }

    pub(crate) fn as_mut(&mut self) -> MatMut<'_, f64> {
        MatMut::from_column_major_slice_mut(&mut self.data, self.nrows, self.ncols)
    }

    pub(crate) fn transpose(&self) -> MatRef<'_, f64> {
        self.as_ref().transpose()
    }

    /// The entries, column-major.
    pub(crate) fn as_slice(&self) -> &[f64] {
        &self.data
    }

    /// Column `j`.
    pub(crate) fn col(&self, j: usize) -> &[f64] {
        &self.data[j * self.nrows..(j + 1) * self.nrows]
    }

    /// The rows `start..start + len` (a view).
    pub(crate) fn subrows(&self, start: usize, len: usize) -> MatRef<'_, f64> {
        self.as_ref().subrows(start, len)
    }

    pub(crate) fn to_mat(&self) -> Mat<f64> {
        Mat::from_fn(self.nrows, self.ncols, |i, j| self[(i, j)])
    }

    /// The Frobenius norm (faer's name).
    pub(crate) fn norm_l2(&self) -> f64 {
        norm_fro(&self.data)
    }

    /// Multiplies every entry by `f`.
    pub(crate) fn scale(&mut self, f: f64) {
        for x in &mut self.data {
            *x *= f;
        }
    }

    /// Replaces a square matrix by (M + Mᵀ)/2.
    pub(crate) fn symmetrize(&mut self) {
        let n = self.nrows;
        for j in 0..n {
            for i in j + 1..n {
                let v = 0.5 * (self[(i, j)] + self[(j, i)]);
                self[(i, j)] = v;
                self[(j, i)] = v;
            }
        }
    }

    /// `true` if every entry is finite.
    pub(crate) fn is_all_finite(&self) -> bool {
        self.data.iter().all(|x| x.is_finite())
    }
}

impl Index<(usize, usize)> for Dense {
    type Output = f64;
    #[inline]
    fn index(&self, (i, j): (usize, usize)) -> &f64 {
        assert!(i < self.nrows);
        &self.data[i + j * self.nrows]
    }
}

impl IndexMut<(usize, usize)> for Dense {
    #[inline]
    fn index_mut(&mut self, (i, j): (usize, usize)) -> &mut f64 {
        assert!(i < self.nrows);
        &mut self.data[i + j * self.nrows]
    }
}

impl From<Mat<f64>> for Dense {
    fn from(m: Mat<f64>) -> Self {
        Self::from_ref(m.as_ref())
    }
}

impl Sub for &Dense {
    type Output = Dense;
    fn sub(self, rhs: &Dense) -> Dense {
        assert!(self.nrows == rhs.nrows && self.ncols == rhs.ncols);
        let data = self
            .data
            .iter()
            .zip(&rhs.data)
            .map(|(x, y)| x - y)
            .collect();
        Dense::from_col_major(self.nrows, self.ncols, data)
    }
}

/// A vector of `len` zeros. Not `vec![0.0; len]`: that allocates through `calloc`,
/// which in glibc bypasses the per-thread cache and costs several times a `malloc`.
pub(crate) fn zeros(len: usize) -> Vec<f64> {
    let mut v = Vec::with_capacity(len);
    v.resize(len, 0.0);
    v
}

/// Euclidean norm of the entries, safe against overflow and underflow (NaN if one is NaN).
pub(crate) fn norm_fro(x: &[f64]) -> f64 {
    let s: f64 = x.iter().map(|v| v * v).sum();
    if s.is_finite() && s > 1e-290 {
        return s.sqrt();
    }
    if s.is_nan() {
        return s;
    }
    // Zero, or over- or underflow of the squares: scale by the largest entry.
    let big = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if big == 0.0 || !big.is_finite() {
        return big;
    }
    let t: f64 = x.iter().map(|v| (v / big) * (v / big)).sum();
    big * t.sqrt()
}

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
pub(crate) fn symmetric_part(m: MatRef<'_, f64>) -> Dense {
    let n = m.nrows();
    Dense::from_fn(n, n, |i, j| 0.5 * (m[(i, j)] + m[(j, i)]))
}

// ---------------------------------------------------------------------------------------
// Kernels that take the fixed-capacity route of `crate::small` for small matrices and
// faer's routines otherwise (faer's fixed cost per call, 1–2 µs, dominates below ≈ 16×16).

/// Largest m·k·n of a product computed by plain loops instead of faer's matmul (whose
/// fixed cost is ≈ 1 µs).
const SMALL_PRODUCT: usize = 8 * 8 * 8;

/// Frobenius norm ‖M‖_F of a view, safe against overflow and underflow.
pub(crate) fn frob(m: MatRef<'_, f64>) -> f64 {
    let mut s = 0.0;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            s += m[(i, j)] * m[(i, j)];
        }
    }
    if s.is_finite() && s > 1e-290 {
        return s.sqrt();
    }
    if s.is_nan() {
        return s;
    }
    // Zero, or over- or underflow of the squares: scale by the largest entry.
    let big = (0..m.ncols())
        .flat_map(|j| (0..m.nrows()).map(move |i| m[(i, j)].abs()))
        .fold(0.0, f64::max);
    if big == 0.0 || !big.is_finite() {
        return big;
    }
    let mut t = 0.0;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let x = m[(i, j)] / big;
            t += x * x;
        }
    }
    big * t.sqrt()
}

/// The product A·B (pass `x.transpose()` for a transposed factor): plain loops for small
/// products, faer's kernels otherwise.
pub(crate) fn mul(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Dense {
    assert_eq!(a.ncols(), b.nrows());
    let mut c = Dense::zeros(a.nrows(), b.ncols());
    if a.nrows() * a.ncols() * b.ncols() > SMALL_PRODUCT {
        matmul(c.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
    } else {
        mul_loops(a, b, &mut c, |x, y, acc| acc + x * y);
    }
    c
}

/// A·B rounded exactly as faer's `a * b` rounds it.
///
/// Small products with at least two rows use loops with the operation order of faer's
/// kernels: each entry a sequential sum over k, with fused multiply-adds where faer uses
/// them (x86-64 with AVX2 and FMA, detected at run time as faer does, and other
/// architectures); single-row products, which faer computes with dot-product kernels, and
/// large ones go to faer. Used for BᵀP, from which K = R⁻¹BᵀP is computed: a caller (or
/// a test) that recomputes BᵀP with faer then sees exactly the solver's value, even where
/// the product cancels heavily (nearly uncontrollable directions, where BᵀP is smaller
/// than |B||P| by the tiny singular value). Without FMA in hardware (no `unsafe` here,
/// so no `target_feature` code paths) `f64::mul_add` is a library call of a few ns, which
/// is why the other products use [`mul`].
pub(crate) fn mul_as_faer(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Dense {
    assert_eq!(a.ncols(), b.nrows());
    let mut c = Dense::zeros(a.nrows(), b.ncols());
    if a.nrows() * a.ncols() * b.ncols() > SMALL_PRODUCT || a.nrows() == 1 {
        matmul(c.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
    } else if fused_multiply_add() {
        mul_loops(a, b, &mut c, f64::mul_add);
    } else {
        mul_loops(a, b, &mut c, |x, y, acc| acc + x * y);
    }
    c
}

/// Whether faer's kernels use fused multiply-adds on this CPU.
fn fused_multiply_add() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("fma") && std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        true
    }
}

/// C += A·B with `madd(a, b, acc)` = acc + a·b, accumulating over k in order.
#[inline(always)]
fn mul_loops(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: &mut Dense,
    madd: impl Fn(f64, f64, f64) -> f64,
) {
    let m = a.nrows();
    if m == 0 {
        return;
    }
    // A column-major and contiguous (it is often a transposed view).
    let mut a_cols = Vec::with_capacity(m * a.ncols());
    for k in 0..a.ncols() {
        a_cols.extend((0..m).map(|i| a[(i, k)]));
    }
    for j in 0..b.ncols() {
        let cj = &mut c.data[j * m..(j + 1) * m];
        for (k, ak) in a_cols.chunks_exact(m).enumerate() {
            let bkj = b[(k, j)];
            for (cij, &aik) in cj.iter_mut().zip(ak) {
                *cij = madd(aik, bkj, *cij);
            }
        }
    }
}

/// A⁻¹ by LU with partial pivoting (non-finite entries if A is singular).
pub(crate) fn inverse(a: MatRef<'_, f64>) -> Dense {
    use faer::linalg::solvers::DenseSolveCore;
    if a.nrows() <= small::SMALL_N {
        small::Lu::new(a).inverse()
    } else {
        a.partial_piv_lu().inverse().into()
    }
}

/// Thin QR factorisation V = QR of a tall V: the orthonormal Q and |R_kk|.
pub(crate) fn thin_qr(v: MatRef<'_, f64>) -> (Dense, Vec<f64>) {
    if v.nrows() <= small::MAX_EIG && v.ncols() <= small::SMALL_N {
        return small::thin_qr(v);
    }
    let qr = v.qr();
    let rdiag = (0..v.ncols()).map(|k| qr.thin_R()[(k, k)].abs()).collect();
    (qr.compute_thin_Q().into(), rdiag)
}

/// (λ_min, λ_max) of a symmetric matrix; `None` if faer's iteration does not converge.
pub(crate) fn sym_extreme_eigenvalues(m: MatRef<'_, f64>) -> Option<(f64, f64)> {
    if m.nrows() <= small::MAX_EIG {
        return Some(small::sym_extreme_eigenvalues(m));
    }
    let ev = m.self_adjoint_eigenvalues(faer::Side::Lower).ok()?;
    let min = ev.iter().copied().fold(f64::INFINITY, f64::min);
    let max = ev.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some((min, max))
}

/// Eigenvalues `[re, im]` of a square matrix (unordered); `None` if the QR iteration
/// does not converge or the matrix is not finite.
pub(crate) fn eigenvalues(m: MatRef<'_, f64>) -> Option<Vec<[f64; 2]>> {
    if !all_finite(m) {
        return None;
    }
    if m.nrows() <= small::MAX_EIG {
        let s = small::Schur::new(m, false)?;
        return Some(
            s.re()
                .iter()
                .zip(s.im())
                .map(|(&re, &im)| [re, im])
                .collect(),
        );
    }
    let ev = m.eigenvalues().ok()?;
    Some(ev.iter().map(|z| [z.re, z.im]).collect())
}

/// Lower Cholesky factor L of a symmetric positive definite R = LLᵀ (lower triangle
/// read); `None` if a pivot is not positive.
pub(crate) fn cholesky(r: MatRef<'_, f64>) -> Option<Dense> {
    let m = r.nrows();
    let mut l = Dense::zeros(m, m);
    for j in 0..m {
        let mut d = r[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if !(d > 0.0) || !d.is_finite() {
            return None;
        }
        let d = d.sqrt();
        l[(j, j)] = d;
        for i in j + 1..m {
            let mut s = r[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / d;
        }
    }
    Some(l)
}

/// X = (LLᵀ)⁻¹B.
pub(crate) fn cholesky_solve(l: &Dense, b: MatRef<'_, f64>) -> Dense {
    let m = l.nrows();
    let mut x = Dense::from_ref(b);
    for c in 0..x.ncols() {
        for i in 0..m {
            let mut s = x[(i, c)];
            for k in 0..i {
                s -= l[(i, k)] * x[(k, c)];
            }
            x[(i, c)] = s / l[(i, i)];
        }
        for i in (0..m).rev() {
            let mut s = x[(i, c)];
            for k in i + 1..m {
                s -= l[(k, i)] * x[(k, c)];
            }
            x[(i, c)] = s / l[(i, i)];
        }
    }
    x
}

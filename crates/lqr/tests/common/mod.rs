//! Helpers shared by the integration tests (not a test target itself).
#![allow(dead_code)]

use faer::Mat;

/// Matrix from rows.
pub fn m(rows: &[&[f64]]) -> Mat<f64> {
    let r = rows.len();
    let c = if r == 0 { 0 } else { rows[0].len() };
    Mat::from_fn(r, c, |i, j| rows[i][j])
}

/// Diagonal matrix.
pub fn diag(d: &[f64]) -> Mat<f64> {
    Mat::from_fn(d.len(), d.len(), |i, j| if i == j { d[i] } else { 0.0 })
}

pub fn eye(n: usize) -> Mat<f64> {
    Mat::<f64>::identity(n, n)
}

/// ‖x − y‖_F / ‖y‖_F.
pub fn rel(x: &Mat<f64>, y: &Mat<f64>) -> f64 {
    (x - y).norm_l2() / y.norm_l2()
}

/// Largest elementwise relative error max |x_ij − y_ij| / |y_ij| over entries with y_ij ≠ 0
/// (and |x_ij| for y_ij = 0, which must then be tiny in absolute terms).
pub fn elementwise_rel(x: &Mat<f64>, y: &Mat<f64>) -> f64 {
    let mut worst = 0.0f64;
    for j in 0..y.ncols() {
        for i in 0..y.nrows() {
            let e = if y[(i, j)] == 0.0 {
                x[(i, j)].abs()
            } else {
                ((x[(i, j)] - y[(i, j)]) / y[(i, j)]).abs()
            };
            worst = worst.max(e);
        }
    }
    worst
}

/// SplitMix64: a tiny deterministic generator for test data.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [-1, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    pub fn mat(&mut self, r: usize, c: usize) -> Mat<f64> {
        Mat::from_fn(r, c, |_, _| self.uniform())
    }
}

/// Random orthogonal matrix (Q factor of a random matrix).
pub fn orthogonal(rng: &mut Rng, n: usize) -> Mat<f64> {
    rng.mat(n, n).qr().compute_thin_Q()
}

/// Largest real part of the eigenvalues of `f`.
pub fn spectral_abscissa(f: &Mat<f64>) -> f64 {
    f.eigenvalues()
        .unwrap()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// A random stabilisable system: random (A, B) of sizes n, m, with the last `hidden`
/// states uncontrollable but stable; Q = CᵀC + δI ⪰ 0, R = DᵀD + I ≻ 0.
pub struct System {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub q: Mat<f64>,
    pub r: Mat<f64>,
}

pub fn random_system(rng: &mut Rng, n: usize, m: usize, hidden: usize) -> System {
    let hidden = hidden.min(n - 1);
    let nc = n - hidden;
    let mut a = rng.mat(n, n);
    let mut b = rng.mat(n, m);
    if hidden > 0 {
        let s = rng.mat(hidden, hidden);
        let a22 = &s * s.transpose();
        for i in 0..hidden {
            for j in 0..nc {
                a[(nc + i, j)] = 0.0;
            }
            for j in 0..hidden {
                a[(nc + i, nc + j)] = -a22[(i, j)] - if i == j { 0.1 } else { 0.0 };
            }
            for j in 0..m {
                b[(nc + i, j)] = 0.0;
            }
        }
    }
    let c = rng.mat(n, n);
    let mut q = c.transpose() * &c;
    for i in 0..n {
        q[(i, i)] += 0.01;
    }
    let d = rng.mat(m, m);
    let mut r = d.transpose() * &d;
    for i in 0..m {
        r[(i, i)] += 1.0;
    }
    sym(&mut q);
    sym(&mut r);
    System { a, b, q, r }
}

pub fn sym(x: &mut Mat<f64>) {
    let n = x.nrows();
    for j in 0..n {
        for i in j + 1..n {
            let v = 0.5 * (x[(i, j)] + x[(j, i)]);
            x[(i, j)] = v;
            x[(j, i)] = v;
        }
    }
}

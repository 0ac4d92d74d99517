//! Lyapunov solves and matrix sign function iterations (inverses, products and LU only:
//! faer 0.24 has no public real Schur form, so no Bartels–Stewart).
//!
//! * [`lyapunov`]: AᵀX + XA + C = 0, by [`kronecker`] for n ≤ 8 and by
//!   [`lyapunov_sign`] above.
//! * [`kronecker`]: the n(n+1)/2 symmetric unknowns as one dense linear system,
//!   LU with partial pivoting (O(n⁶), cheap for tiny n; needs only λᵢ + λⱼ ≠ 0).
//! * [`matrix_sign`]: scaled Newton iteration Z ← ½(μZ + μ⁻¹Z⁻¹) → sign(Z), used as the
//!   fallback for the stable invariant subspace of the Hamiltonian.
//! * [`lyapunov_sign`]: the coupled iteration of Roberts (1971) for AᵀX + XA + C = 0 with A
//!   stable: A ← ½(μA + μ⁻¹A⁻¹), C ← ½(μC + μ⁻¹A⁻ᵀCA⁻¹); A → −I and C → 2X.
//!
//! Both use Frobenius-norm scaling μ = √(‖Z⁻¹‖_F/‖Z‖_F) until the iterates are close
//! (relative change < 1e-2), then plain Newton steps (quadratic convergence); they stop
//! when the relative change reaches the rounding level or stops falling.

// `!(x > tol)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use faer::Mat;
use faer::prelude::*;

use crate::small::{self, Lu};
use crate::util::{Dense, all_finite, symmetrize, zeros};

const MAX_ITER: usize = 100;
/// Relative change below which the norm scaling is switched off.
const SCALING_OFF: f64 = 1e-2;

/// Inverse through a partial-pivoting LU; `None` if it is not finite.
fn inverse(z: &Mat<f64>) -> Option<Mat<f64>> {
    let inv = crate::util::inverse(z.as_ref());
    inv.is_all_finite().then(|| inv.to_mat())
}

/// Convergence bookkeeping shared by both iterations.
struct Monitor {
    scaling: bool,
    prev: f64,
    tol: f64,
}

enum Step {
    Continue,
    Converged,
}

impl Monitor {
    fn new(dim: usize) -> Self {
        Self {
            scaling: true,
            prev: f64::INFINITY,
            tol: 10.0 * dim as f64 * f64::EPSILON,
        }
    }

    fn mu(&self, z: &Mat<f64>, zi: &Mat<f64>) -> f64 {
        if self.scaling {
            let (nz, ni) = (z.norm_l2(), zi.norm_l2());
            if nz > 0.0 && ni > 0.0 {
                return (ni / nz).sqrt();
            }
        }
        1.0
    }

    fn update(&mut self, delta: f64) -> Step {
        if delta <= self.tol {
            return Step::Converged;
        }
        if !self.scaling {
            // Quadratic convergence stalls at the rounding level: stop when the change no
            // longer falls clearly (and is already small).
            if delta < 1e-6 && delta > 0.5 * self.prev {
                return Step::Converged;
            }
            self.prev = delta;
        }
        if delta < SCALING_OFF {
            self.scaling = false;
        }
        Step::Continue
    }
}

/// sign(z) by the scaled Newton iteration; `None` if an iterate is singular or it does
/// not converge in 100 steps (z with eigenvalues on or very near the imaginary axis).
pub(crate) fn matrix_sign(z: &Mat<f64>) -> Option<Mat<f64>> {
    let dim = z.nrows();
    let mut z = z.clone();
    let mut mon = Monitor::new(dim);
    for _ in 0..MAX_ITER {
        let zi = inverse(&z)?;
        let mu = mon.mu(&z, &zi);
        let next = Mat::from_fn(dim, dim, |i, j| 0.5 * (mu * z[(i, j)] + zi[(i, j)] / mu));
        let delta = (&next - &z).norm_l2() / next.norm_l2();
        z = next;
        if let Step::Converged = mon.update(delta) {
            return Some(z);
        }
    }
    None
}

/// Largest n solved by the Kronecker route (n(n+1)/2 = 36 unknowns).
const KRONECKER_MAX: usize = small::SMALL_N;

/// Solves AᵀX + XA + C = 0 for symmetric C and stable A; `None` on failure.
pub(crate) fn lyapunov(a: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Option<Dense> {
    if a.nrows() <= KRONECKER_MAX {
        kronecker(a, c)
    } else {
        lyapunov_sign(a, c).map(Dense::from)
    }
}

/// [`kronecker`] as a faer matrix (for the tests comparing the two routes).
#[cfg(test)]
pub(crate) fn lyapunov_kronecker(a: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Option<Mat<f64>> {
    kronecker(a, c).map(|x| x.to_mat())
}

/// AᵀX + XA + C = 0 as a dense system in the unknowns X_ij, i ≤ j. `None` if the system is
/// singular to working precision (λᵢ + λⱼ ≈ 0 for eigenvalues of A).
fn kronecker(a: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Option<Dense> {
    let n = a.nrows();
    let idx = |i: usize, j: usize| {
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        j * (j + 1) / 2 + i
    };
    let dim = n * (n + 1) / 2;
    assert!(n <= KRONECKER_MAX);
    let mut rhs = zeros(dim);
    let mut m = zeros(dim * dim);
    for j in 0..n {
        for i in 0..=j {
            let row = idx(i, j);
            // (AᵀX)_ij = Σ_k A_ki X_kj,  (XA)_ij = Σ_k X_ik A_kj.
            for k in 0..n {
                m[row + idx(k, j) * dim] += a[(k, i)];
                m[row + idx(i, k) * dim] += a[(k, j)];
            }
            rhs[row] = -c[(i, j)];
        }
    }
    let lu = Lu::from_col_major(dim, m);
    // Reject a numerically singular system: the pivots of U must not collapse.
    let (umin, umax) = lu.pivot_range();
    if !(umin > dim as f64 * f64::EPSILON * umax) {
        return None;
    }
    lu.solve_in_place(&mut rhs);
    let x = Dense::from_fn(n, n, |i, j| rhs[idx(i, j)]);
    x.is_all_finite().then_some(x)
}

/// Solves AᵀX + XA + C = 0 for symmetric C and stable A (all eigenvalues in the open left
/// half-plane) by the sign-function iteration. Returns `None` if A is not stable (the
/// iterates do not tend to −I), an iterate is singular, or there is no convergence.
pub(crate) fn lyapunov_sign(a: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Option<Mat<f64>> {
    let n = a.nrows();
    let mut ak = a.to_owned();
    let mut ck = c.to_owned();
    let mut mon = Monitor::new(n);
    for _ in 0..MAX_ITER {
        let ai = inverse(&ak)?;
        let mu = mon.mu(&ak, &ai);
        let t = &ck * &ai;
        let aic = ai.transpose() * &t;
        let next_a = Mat::from_fn(n, n, |i, j| 0.5 * (mu * ak[(i, j)] + ai[(i, j)] / mu));
        let mut next_c = Mat::from_fn(n, n, |i, j| 0.5 * (mu * ck[(i, j)] + aic[(i, j)] / mu));
        symmetrize(&mut next_c);
        let delta = (&next_a - &ak).norm_l2() / next_a.norm_l2();
        ak = next_a;
        ck = next_c;
        if let Step::Converged = mon.update(delta) {
            break;
        }
    }
    // The limit of A_k must be −I; anything else means A was not stable.
    let dev = Mat::from_fn(n, n, |i, j| ak[(i, j)] + if i == j { 1.0 } else { 0.0 });
    if !(dev.norm_l2() <= 1e-6 * (n as f64).sqrt()) || !all_finite(ck.as_ref()) {
        return None;
    }
    let mut x = Mat::from_fn(n, n, |i, j| 0.5 * ck[(i, j)]);
    symmetrize(&mut x);
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lyapunov_matches_scalar_and_residual() {
        // 2 a x + c = 0  ->  x = -c / (2 a)
        let a = Mat::from_fn(1, 1, |_, _| -0.5);
        let c = Mat::from_fn(1, 1, |_, _| 3.0);
        for solve in [lyapunov_sign, lyapunov_kronecker] {
            let x = solve(a.as_ref(), c.as_ref()).unwrap();
            assert!((x[(0, 0)] - 3.0).abs() < 1e-14);
        }

        // A non-normal stable 3x3 (Jordan block at -1 plus coupling).
        let a = Mat::from_fn(3, 3, |i, j| match (i, j) {
            (i, j) if i == j => -1.0,
            (0, 1) | (1, 2) => 1.0,
            (2, 0) => 0.3,
            _ => 0.0,
        });
        let c = Mat::from_fn(3, 3, |i, j| if i == j { 2.0 } else { 0.5 });
        let xs = lyapunov_sign(a.as_ref(), c.as_ref()).unwrap();
        let xk = lyapunov_kronecker(a.as_ref(), c.as_ref()).unwrap();
        for x in [&xs, &xk] {
            let res = a.transpose() * x + x * &a + &c;
            assert!(res.norm_l2() < 1e-12 * x.norm_l2(), "{}", res.norm_l2());
        }
        assert!((&xs - &xk).norm_l2() < 1e-12 * xk.norm_l2());
    }

    #[test]
    fn lyapunov_refuses_unstable() {
        let a = Mat::from_fn(2, 2, |i, j| if i == j { [0.5, -1.0][i] } else { 0.0 });
        let c = Mat::<f64>::identity(2, 2);
        assert!(lyapunov_sign(a.as_ref(), c.as_ref()).is_none());
        // λᵢ + λⱼ = 0 makes the Kronecker system singular.
        let a = Mat::from_fn(2, 2, |i, j| if i == j { [1.0, -1.0][i] } else { 0.0 });
        assert!(lyapunov_kronecker(a.as_ref(), c.as_ref()).is_none());
    }

    #[test]
    fn routes_agree_on_a_random_stable_matrix() {
        // A = S − (‖S‖_F + 0.1) I is stable; n = 8 is the largest Kronecker size.
        let n = 8;
        let s = Mat::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f64 / 11.0 - 0.5);
        let shift = s.norm_l2() + 0.1;
        let a = Mat::from_fn(n, n, |i, j| s[(i, j)] - if i == j { shift } else { 0.0 });
        let c = Mat::from_fn(n, n, |i, j| 1.0 / (1.0 + i as f64 + j as f64));
        let xs = lyapunov_sign(a.as_ref(), c.as_ref()).unwrap();
        let xk = lyapunov_kronecker(a.as_ref(), c.as_ref()).unwrap();
        assert!((&xs - &xk).norm_l2() < 1e-13 * xk.norm_l2());
    }

    #[test]
    fn sign_of_diagonalisable() {
        let z = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => 2.0,
            (0, 1) => 5.0,
            (1, 1) => -3.0,
            _ => 0.0,
        });
        let s = matrix_sign(&z).unwrap();
        // sign(z)^2 = I and it commutes with z.
        let s2 = &s * &s;
        let e = (&s2 - Mat::<f64>::identity(2, 2)).norm_l2();
        assert!(e < 1e-14, "{e}");
        assert!((&s * &z - &z * &s).norm_l2() < 1e-13);
        assert!((s[(0, 0)] - 1.0).abs() < 1e-15 && (s[(1, 1)] + 1.0).abs() < 1e-15);
    }
}

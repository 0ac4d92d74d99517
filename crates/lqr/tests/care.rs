//! Integration tests of the CARE solver: closed forms, CAREX-like hard cases, every error
//! variant, and property tests over random stabilisable systems.

mod common;

use common::*;
use faer::Mat;
use vinsect_lqr::{
    CareOptions, CareSolution, InitialSolution, LqrError, check_care_solution, solve_care,
    solve_care_with,
};

fn solve(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>) -> CareSolution {
    match solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()) {
        Ok(s) => s,
        Err(e) => panic!("solve_care failed: {e}"),
    }
}

fn try_solve(
    a: &Mat<f64>,
    b: &Mat<f64>,
    q: &Mat<f64>,
    r: &Mat<f64>,
) -> Result<CareSolution, LqrError> {
    solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
}

/// Independent check of a returned solution: residual recomputed here (in factored form,
/// with an LU of R instead of the solver's Cholesky factor) at most `tol`, symmetry,
/// P ⪰ 0, K = R⁻¹BᵀP, closed loop stable, eigenvalues sorted.
fn verify(sol: &CareSolution, a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>, tol: f64) {
    use faer::prelude::Solve;
    let p = &sol.p;
    let n = a.nrows();
    let bp = b.transpose() * p;
    let kerr = (r * &sol.k - &bp).norm_l2() / (r.norm_l2() * sol.k.norm_l2() + bp.norm_l2());
    assert!(kerr < 1e-13, "K != R^-1 B^T P: {kerr:e}");
    let k = r.partial_piv_lu().solve(&bp);
    let res = a.transpose() * p + p * a + q - bp.transpose() * &k;
    let relres = res.norm_l2() / p.norm_l2().max(1.0);
    assert!(relres <= tol, "residual {relres:e} > {tol:e}");
    assert!(
        sol.residual <= tol,
        "reported residual {:e} > {tol:e}",
        sol.residual
    );
    for i in 0..n {
        for j in 0..n {
            assert_eq!(p[(i, j)].to_bits(), p[(j, i)].to_bits(), "P not symmetric");
        }
    }
    let ev = p.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
    let pmin = ev.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(pmin >= -1e-10 * p.norm_l2(), "P not PSD: {pmin:e}");
    let f = a - b * &sol.k;
    assert!(spectral_abscissa(&f) < 0.0, "closed loop unstable");
    let cl = &sol.closed_loop_eigenvalues;
    assert_eq!(cl.len(), n);
    assert!(
        cl.windows(2).all(|w| w[0][0] <= w[1][0]),
        "eigenvalues not sorted"
    );
    assert!(
        cl.iter()
            .all(|z| z[0] < 0.0 && z[0].is_finite() && z[1].is_finite())
    );
    assert!(p.norm_l2().is_finite());
}

mod closed_forms {
    use super::*;

    fn scalar_p(a: f64, b: f64, q: f64, r: f64) -> f64 {
        // (a + √(a² + b²q/r)) r / b², rationalised to avoid cancellation for a < 0.
        let s = (a * a + b * b * q / r).sqrt();
        if a >= 0.0 {
            (a + s) * r / (b * b)
        } else {
            q / (s - a)
        }
    }

    #[test]
    fn scalar_care() {
        for &a in &[-3.0, -0.1, 0.0, 0.5, 2.0, 40.0] {
            for &b in &[0.1, 1.0, 5.0] {
                for &q in &[0.01, 1.0, 100.0] {
                    for &r in &[0.1, 1.0, 10.0] {
                        let s = solve(&m(&[&[a]]), &m(&[&[b]]), &m(&[&[q]]), &m(&[&[r]]));
                        let p = scalar_p(a, b, q, r);
                        let e = (s.p[(0, 0)] - p).abs() / p;
                        assert!(
                            e < 1e-13,
                            "a={a} b={b} q={q} r={r}: {} vs {p} ({e:e})",
                            s.p[(0, 0)]
                        );
                        let k = b * p / r;
                        assert!((s.k[(0, 0)] - k).abs() <= 1e-13 * k);
                        let cl = -(a * a + b * b * q / r).sqrt();
                        assert!((s.closed_loop_eigenvalues[0][0] - cl).abs() <= 1e-12 * cl.abs());
                        assert!(
                            s.diagnostics.normalized_residual < 1e-15,
                            "{:?}",
                            s.diagnostics
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn scalar_without_input_is_a_lyapunov_equation() {
        // B = 0 (and also m = 0): 2ap + q = 0, p = -q / (2a) for stable a.
        let s = solve(&m(&[&[-2.0]]), &m(&[&[0.0]]), &m(&[&[3.0]]), &m(&[&[1.0]]));
        assert!((s.p[(0, 0)] - 0.75).abs() < 1e-15);
        let s = solve(
            &m(&[&[-2.0]]),
            &Mat::zeros(1, 0),
            &m(&[&[3.0]]),
            &Mat::zeros(0, 0),
        );
        assert!((s.p[(0, 0)] - 0.75).abs() < 1e-15);
        assert_eq!(s.k.nrows(), 0);
    }

    /// ẍ = b u, Q = diag(q1, q2), R = r:
    /// p12 = √(q1 r)/b, p22 = √(r(2 p12 + q2))/b, p11 = (b²/r) p12 p22.
    fn double_integrator(b: f64, q1: f64, q2: f64, r: f64) -> (Mat<f64>, Mat<f64>) {
        let p12 = (q1 * r).sqrt() / b;
        let p22 = (r * (2.0 * p12 + q2)).sqrt() / b;
        let p11 = b * b / r * p12 * p22;
        let p = m(&[&[p11, p12], &[p12, p22]]);
        let k = m(&[&[b / r * p12, b / r * p22]]);
        (p, k)
    }

    #[test]
    fn double_integrator_unit_weights() {
        let a = m(&[&[0.0, 1.0], &[0.0, 0.0]]);
        let b = m(&[&[0.0], &[1.0]]);
        let s = solve(&a, &b, &eye(2), &eye(1));
        assert!((s.k[(0, 0)] - 1.0).abs() < 1e-14);
        assert!((s.k[(0, 1)] - 3f64.sqrt()).abs() < 1e-14);
        verify(&s, &a, &b, &eye(2), &eye(1), 1e-14);
    }

    #[test]
    fn double_integrator_general_diagonal_weights() {
        let a = m(&[&[0.0, 1.0], &[0.0, 0.0]]);
        for &(bb, q1, q2, r) in &[
            (1.0, 1.0, 1.0, 1.0),
            (2.5, 0.3, 7.0, 0.2),
            (0.01, 1.0, 1.0, 1.0),
            (100.0, 1e-4, 1e3, 1e2),
            (1.0, 1e6, 1.0, 1e-6),
            (1.0, 1.0, 0.0, 1.0),
        ] {
            let b = m(&[&[0.0], &[bb]]);
            let (q, r_) = (diag(&[q1, q2]), m(&[&[r]]));
            let s = solve(&a, &b, &q, &r_);
            let (p, k) = double_integrator(bb, q1, q2, r);
            let ep = elementwise_rel(&s.p, &p);
            let ek = elementwise_rel(&s.k, &k);
            assert!(
                ep < 1e-12 && ek < 1e-12,
                "b={bb} q=({q1},{q2}) r={r}: P err {ep:e}, K err {ek:e}"
            );
            verify(&s, &a, &b, &q, &r_, 1e-12);
        }
    }

    /// CAREX 1.1: the double integrator with Q = diag(1, 2) has the closed loop
    /// (s + 1)², a defective double eigenvalue of the Hamiltonian; X = [[2, 1], [1, 2]].
    #[test]
    fn defective_hamiltonian_carex_1_1() {
        let a = m(&[&[0.0, 1.0], &[0.0, 0.0]]);
        let b = m(&[&[0.0], &[1.0]]);
        let q = diag(&[1.0, 2.0]);
        let s = solve(&a, &b, &q, &eye(1));
        let x = m(&[&[2.0, 1.0], &[1.0, 2.0]]);
        let e = elementwise_rel(&s.p, &x);
        assert!(e < 1e-12, "P error {e:e}, diagnostics {:?}", s.diagnostics);
        verify(&s, &a, &b, &q, &eye(1), 1e-13);
        for z in &s.closed_loop_eigenvalues {
            assert!((z[0] + 1.0).abs() < 1e-6 && z[1].abs() < 1e-6);
        }
    }

    /// CAREX 1.2 (Laub 1979, ex. 2): Q = ccᵀ, X = (1 + √2) Q.
    #[test]
    fn carex_1_2() {
        let a = m(&[&[4.0, 3.0], &[-4.5, -3.5]]);
        let b = m(&[&[1.0], &[-1.0]]);
        let q = m(&[&[9.0, 6.0], &[6.0, 4.0]]);
        let s = solve(&a, &b, &q, &eye(1));
        let x = Mat::from_fn(2, 2, |i, j| (1.0 + 2f64.sqrt()) * q[(i, j)]);
        assert!(elementwise_rel(&s.p, &x) < 1e-12, "{:?}", s.p);
        verify(&s, &a, &b, &q, &eye(1), 1e-13);
    }

    /// Decoupled scalar and double-integrator blocks with known solutions, mixed by a
    /// random orthogonal change of coordinates: P' = VᵀPV.
    #[test]
    fn rotated_block_diagonal() {
        let mut rng = Rng(7);
        let scal = [
            (-1.0, 1.0, 2.0, 0.5),
            (0.7, 2.0, 1.0, 1.0),
            (3.0, 0.5, 0.1, 2.0),
        ];
        let n = scal.len() + 2;
        let m_in = scal.len() + 1;
        let mut a = Mat::<f64>::zeros(n, n);
        let mut b = Mat::<f64>::zeros(n, m_in);
        let mut q = Mat::<f64>::zeros(n, n);
        let mut r = Mat::<f64>::zeros(m_in, m_in);
        let mut p = Mat::<f64>::zeros(n, n);
        for (i, &(ai, bi, qi, ri)) in scal.iter().enumerate() {
            a[(i, i)] = ai;
            b[(i, i)] = bi;
            q[(i, i)] = qi;
            r[(i, i)] = ri;
            p[(i, i)] = scalar_p(ai, bi, qi, ri);
        }
        let k0 = scal.len();
        a[(k0, k0 + 1)] = 1.0;
        b[(k0 + 1, m_in - 1)] = 2.0;
        q[(k0, k0)] = 3.0;
        q[(k0 + 1, k0 + 1)] = 0.5;
        r[(m_in - 1, m_in - 1)] = 0.7;
        let (pd, _) = double_integrator(2.0, 3.0, 0.5, 0.7);
        for i in 0..2 {
            for j in 0..2 {
                p[(k0 + i, k0 + j)] = pd[(i, j)];
            }
        }
        let v = orthogonal(&mut rng, n);
        let w = orthogonal(&mut rng, m_in);
        let at = v.transpose() * &a * &v;
        let bt = v.transpose() * &b * &w;
        let mut qt = v.transpose() * &q * &v;
        let mut rt = w.transpose() * &r * &w;
        sym(&mut qt);
        sym(&mut rt);
        let pt = v.transpose() * &p * &v;
        let s = solve(&at, &bt, &qt, &rt);
        let e = rel(&s.p, &pt);
        assert!(e < 1e-12, "P error {e:e}");
        verify(&s, &at, &bt, &qt, &rt, 1e-13);
    }
}

/// CAREX-like hard cases (Benner, Laub & Mehrmann 1995 style): nearly unstabilisable,
/// nearly uncontrollable, badly scaled, defective, eigenvalues near the axis.
mod hard {
    use super::*;

    /// CAREX 2.1-like: A = diag(1, −2), B = [ε; 0], Q = [[1, 1], [1, 1]], R = 1. The
    /// unstable mode becomes unreachable as ε → 0 (P₁₁ ≈ 2/ε²). Closed form:
    /// x₁₁ = (1 + √(1 + ε²))/ε², x₁₂ = 1/(1 + ε²x₁₁), x₂₂ = (1 − ε²x₁₂²)/4.
    #[test]
    fn nearly_unstabilisable_closed_form() {
        for &eps in &[1.0, 1e-2, 1e-4, 1e-6, 1e-8, 1e-10] {
            let a = diag(&[1.0, -2.0]);
            let b = m(&[&[eps], &[0.0]]);
            let q = m(&[&[1.0, 1.0], &[1.0, 1.0]]);
            let x11 = (1.0 + (1.0f64 + eps * eps).sqrt()) / (eps * eps);
            let x12 = 1.0 / (1.0 + eps * eps * x11);
            let x22 = (1.0 - eps * eps * x12 * x12) / 4.0;
            let x = m(&[&[x11, x12], &[x12, x22]]);
            let s = solve(&a, &b, &q, &eye(1));
            let e = elementwise_rel(&s.p, &x);
            assert!(e < 1e-13, "eps={eps:e}: elementwise error {e:e}");
            verify(&s, &a, &b, &q, &eye(1), 1e-13);
        }
    }

    /// Decoupled A = diag(−1, 1), B = diag(1, δ) (the unstable mode nearly
    /// uncontrollable, P₂₂ ≈ 2/δ²), rotated so that no scaling can separate the modes.
    /// Refinement in factored form (from B, not G = BBᵀ) recovers the digits; beyond
    /// reach the answer is a clear error, never a wrong P.
    #[test]
    fn nearly_uncontrollable_rotated() {
        let mut rng = Rng(3);
        let v = orthogonal(&mut rng, 2);
        for &d in &[1e-2, 1e-4, 1e-6, 1e-7, 1e-8, 1e-10] {
            let a = diag(&[-1.0, 1.0]);
            let b = diag(&[1.0, d]);
            let p = diag(&[
                1.0 / (2f64.sqrt() + 1.0),
                (1.0 + (1.0 + d * d).sqrt()) / (d * d),
            ]);
            let at = v.transpose() * &a * &v;
            let bt = v.transpose() * &b;
            let mut qt = v.transpose() * &v;
            sym(&mut qt);
            let pt = v.transpose() * &p * &v;
            match try_solve(&at, &bt, &qt, &eye(2)) {
                Ok(s) => {
                    let e = rel(&s.p, &pt);
                    assert!(e < 1e-10, "d={d:e}: error {e:e} {:?}", s.diagnostics);
                    // ‖Res‖/‖P‖ ≈ ε‖B‖‖K‖ with ‖K‖ ≈ 2/δ: judge the normalised one.
                    verify(&s, &at, &bt, &qt, &eye(2), 1e-14 / d);
                    assert!(s.diagnostics.normalized_residual < 1e-15);
                }
                Err(e) => {
                    assert!(d <= 1e-8, "d={d:e} should be solvable: {e}");
                    assert!(matches!(
                        e,
                        LqrError::SingularU1 { .. } | LqrError::ResidualCheckFailed { .. }
                    ));
                }
            }
        }
    }

    /// A random well-conditioned problem in coordinates x = Tz with T spanning up to 18
    /// orders of magnitude: P_T = TPT, checked elementwise. Without balancing the
    /// largest scalings fail (the imaginary-axis test sees a huge ‖H‖).
    #[test]
    fn badly_scaled_states_and_inputs() {
        let mut rng = Rng(11);
        let (n, m_in) = (6, 2);
        let sys = random_system(&mut rng, n, m_in, 0);
        let base = solve(&sys.a, &sys.b, &sys.q, &sys.r);
        for &k in &[1e3f64, 1e6, 1e9] {
            let t: Vec<f64> = (0..n)
                .map(|i| k.powf(2.0 * i as f64 / (n - 1) as f64 - 1.0))
                .collect();
            let u = [1e-4, 1e5];
            let at = Mat::from_fn(n, n, |i, j| sys.a[(i, j)] * t[j] / t[i]);
            let bt = Mat::from_fn(n, m_in, |i, j| sys.b[(i, j)] * u[j] / t[i]);
            let qt = Mat::from_fn(n, n, |i, j| sys.q[(i, j)] * t[i] * t[j]);
            let rt = Mat::from_fn(m_in, m_in, |i, j| sys.r[(i, j)] * u[i] * u[j]);
            let pt = Mat::from_fn(n, n, |i, j| base.p[(i, j)] * t[i] * t[j]);
            let s = solve(&at, &bt, &qt, &rt);
            let e = elementwise_rel(&s.p, &pt);
            assert!(e < 1e-11, "k={k:e}: elementwise error {e:e}");
            assert!(s.diagnostics.normalized_residual < 1e-14);
            assert!(s.diagnostics.balancing_spread > 1.0);
        }
    }

    /// Weights that differ by 12 orders of magnitude (Q = 1e6·I, R = 1e-6·I and the
    /// reverse) on the rotated block problem: P scales exactly with Q when R scales
    /// inversely... checked against the solution for unit weights.
    #[test]
    fn extreme_weights() {
        let mut rng = Rng(5);
        let sys = random_system(&mut rng, 5, 2, 1);
        let base = solve(&sys.a, &sys.b, &sys.q, &sys.r);
        // (cQ, cR) with cQ·cR = 1 is not invariant, but (cQ, cR) = (c, c) is: P → cP.
        for &c in &[1e-6, 1e6, 1e12] {
            let q = Mat::from_fn(5, 5, |i, j| c * sys.q[(i, j)]);
            let r = Mat::from_fn(2, 2, |i, j| c * sys.r[(i, j)]);
            let s = solve(&sys.a, &sys.b, &q, &r);
            let want = Mat::from_fn(5, 5, |i, j| c * base.p[(i, j)]);
            assert!(rel(&s.p, &want) < 1e-12, "c={c:e}");
            assert!(rel(&s.k, &base.k) < 1e-12);
        }
        // Very unequal diagonal weights: still a tiny normalised residual.
        let q = diag(&[1e6, 1.0, 1e-6, 1.0, 1e3]);
        let r = diag(&[1e-6, 1e4]);
        let s = solve(&sys.a, &sys.b, &q, &r);
        verify(&s, &sys.a, &sys.b, &q, &r, 1e-9);
        assert!(s.diagnostics.normalized_residual < 1e-15);
    }

    /// R with condition number 1e10.
    #[test]
    fn ill_conditioned_r() {
        let mut rng = Rng(21);
        let sys = random_system(&mut rng, 6, 3, 0);
        let w = orthogonal(&mut rng, 3);
        let mut r = w.transpose() * diag(&[1.0, 1e-5, 1e-10]) * &w;
        sym(&mut r);
        let s = solve(&sys.a, &sys.b, &sys.q, &r);
        // The recomputed residual carries cond(R)·ε of its own rounding.
        verify(&s, &sys.a, &sys.b, &sys.q, &r, 1e-6);
        assert!(s.diagnostics.normalized_residual < 1e-13);
    }

    /// A defective (Jordan-block) A: a triple unstable eigenvalue 1 reached only through
    /// the last state.
    #[test]
    fn jordan_block_a() {
        let a = m(&[&[1.0, 1.0, 0.0], &[0.0, 1.0, 1.0], &[0.0, 0.0, 1.0]]);
        let b = m(&[&[0.0], &[0.0], &[1.0]]);
        let s = solve(&a, &b, &eye(3), &eye(1));
        verify(&s, &a, &b, &eye(3), &eye(1), 1e-14);
        // A Jordan block at 0 of size 4 (a chain of integrators), weighted on the
        // output only: Q = e₁e₁ᵀ (PSD, rank one).
        let a = Mat::from_fn(4, 4, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
        let b = Mat::from_fn(4, 1, |i, _| if i == 3 { 1.0 } else { 0.0 });
        let q = Mat::from_fn(4, 4, |i, j| if i == 0 && j == 0 { 1.0 } else { 0.0 });
        let s = solve(&a, &b, &q, &eye(1));
        verify(&s, &a, &b, &q, &eye(1), 1e-13);
        // Butterworth: the closed loop of the 4-integrator chain with Q = e₁e₁ᵀ, R = 1
        // has its poles on the unit circle at angles ±22.5° and ±67.5° from the
        // negative real axis.
        let mut want: Vec<[f64; 2]> = [22.5f64, 67.5]
            .iter()
            .flat_map(|deg| {
                let t = deg.to_radians();
                [[-t.cos(), -t.sin()], [-t.cos(), t.sin()]]
            })
            .collect();
        want.sort_by(|x, y| x[0].total_cmp(&y[0]).then(x[1].total_cmp(&y[1])));
        for (z, w) in s.closed_loop_eigenvalues.iter().zip(&want) {
            assert!(
                (z[0] - w[0]).abs() < 1e-10 && (z[1] - w[1]).abs() < 1e-10,
                "{z:?} vs {w:?}"
            );
        }
    }

    /// A lightly damped oscillator with a weak input: closed-loop eigenvalues close to
    /// the imaginary axis (but off it).
    #[test]
    fn eigenvalues_near_the_axis() {
        for &zeta in &[1e-3, 1e-6, 1e-9, 0.0] {
            let a = m(&[&[0.0, 1.0], &[-1.0, -2.0 * zeta]]);
            let b = m(&[&[0.0], &[1e-3]]);
            let s = solve(&a, &b, &eye(2), &eye(1));
            verify(&s, &a, &b, &eye(2), &eye(1), 1e-14);
            assert!(s.diagnostics.stability_margin > 1e-4);
            assert!(s.diagnostics.axis_distance.unwrap() > 1e-4);
        }
    }

    /// CAREX 2.8 (Arnold & Laub 1984, ex. 2; Abels & Benner's CAREX collection): A =
    /// [[−ε, 1, 0, 0], [−1, −ε, 0, 0], [0, 0, ε, 1], [0, 0, −1, ε]], B = (1, 1, 1, 1)ᵀ,
    /// Q = BBᵀ, R = 1. As ε → 0 the mode at −ε ± i becomes uncontrollable and the
    /// Hamiltonian has eigenvalues ±ε²/2 ± i (to O(ε⁴)): with ε = 1e-6,
    /// |Re λ| = 5e-13 ≈ 7.9e-14·‖H‖_F, below the screening level 1e-10 but resolvable
    /// (cond(λ) ≈ 1, so c·u·‖H‖_F·cond(λ) ≈ 8·1.1e-16·6.3 ≈ 5.6e-15).
    fn carex_2_8(eps: f64) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
        let a = m(&[
            &[-eps, 1.0, 0.0, 0.0],
            &[-1.0, -eps, 0.0, 0.0],
            &[0.0, 0.0, eps, 1.0],
            &[0.0, 0.0, -1.0, eps],
        ]);
        let b = Mat::from_fn(4, 1, |_, _| 1.0);
        let q = Mat::from_fn(4, 4, |_, _| 1.0);
        (a, b, q)
    }

    /// CAREX 2.8 with ε = 1e-6 is solved and verified, against the stabilising solution
    /// computed with 60 significant digits and rounded to doubles (mpmath: stable
    /// eigenvectors of H,
    /// P = U₂U₁⁻¹; crates/lqr/scripts/carex28_reference.py). Its condition (the CARE's,
    /// ‖Ω⁻¹‖ ≈ 1/(2·5e-13)) allows about 1e-4 relative accuracy in P (4 digits, as SciPy's
    /// `solve_continuous_are` gets).
    #[test]
    fn carex_2_8_near_the_axis_is_solved() {
        let eps = 1e-6;
        let (a, b, q) = carex_2_8(eps);
        let s = solve(&a, &b, &q, &eye(1));
        verify(&s, &a, &b, &q, &eye(1), 1e-12);
        let d = &s.diagnostics;
        assert!(d.normalized_residual < 1e-14, "{d:?}");
        let axis = d.axis_distance.unwrap();
        assert!(axis > 1e-14 && axis < 1e-13, "axis distance {axis:e}");
        let cond = d.axis_eigenvalue_condition.unwrap();
        assert!((1.0..2.0).contains(&cond), "cond {cond:e}");
        // The resolvability margin |Re λ|/(c·u·‖H‖_F·cond) is ≈ 90 here.
        assert!(axis > 10.0 * 8.0 * f64::EPSILON / 2.0 * cond);
        // The closed loop keeps the nearly uncontrollable pair at −ε²/2 ± i.
        let slow = s.closed_loop_eigenvalues.last().unwrap();
        assert!(
            (slow[0] + 0.5 * eps * eps).abs() < 1e-2 * 0.5 * eps * eps,
            "{slow:?}"
        );
        #[rustfmt::skip]
        let exact = m(&[
            &[0.9999980000024999, 9.99999000002e-19, -1.000000000001e-24, 9.999990000005e-7],
            &[9.99999000002e-19, 1.0000000000005, -1.0000010000005e-6, 1.000000000001e-24],
            &[-1.000000000001e-24, -1.0000010000005e-6, 1.0000020000025, -1.000001000002e-18],
            &[9.999990000005e-7, 1.000000000001e-24, -1.000001000002e-18, 1.0000000000005],
        ]);
        // Measured 7.1e-5 (the ill-conditioned direction of P, ≈ 5e-5 on every diagonal
        // entry); the forward error estimate (2.9e-3) bounds it.
        let e = rel(&s.p, &exact);
        assert!(e < 1e-3, "P error {e:e}, diagnostics {d:?}");
        assert!(
            e <= d.forward_error_estimate,
            "{e:e} > {:e}",
            d.forward_error_estimate
        );
    }

    /// CAREX 2.8 as ε → 0: at ε = 1e-8 the real parts (5e-17) are below the rounding
    /// level of ‖H‖_F, at ε = 0 the ±i modes are uncontrollable: both are refused, with
    /// the condition estimate in the error.
    #[test]
    fn carex_2_8_on_the_axis_is_refused() {
        for eps in [1e-8, 0.0] {
            let (a, b, q) = carex_2_8(eps);
            match try_solve(&a, &b, &q, &eye(1)) {
                Err(LqrError::EigenvalueOnImaginaryAxis {
                    re,
                    threshold,
                    condition,
                    ..
                }) => {
                    assert!(re.abs() <= threshold, "eps={eps:e}: {re:e} > {threshold:e}");
                    assert!(condition >= 1.0 || condition.is_nan(), "{condition:e}");
                }
                Err(e) => panic!("eps={eps:e}: unexpected error {e}"),
                Ok(s) => panic!("eps={eps:e}: accepted {:?}", s.diagnostics),
            }
        }
    }

    /// Refinement matters: without it the plain eigenvector solution of a random
    /// n = 64 problem has a visibly larger residual; with it the residual is ≤ 1e-12.
    #[test]
    fn n64_refinement_reaches_the_target() {
        let mut rng = Rng(64);
        let sys = random_system(&mut rng, 64, 16, 0);
        let s = solve(&sys.a, &sys.b, &sys.q, &sys.r);
        verify(&s, &sys.a, &sys.b, &sys.q, &sys.r, 1e-12);
        assert!(s.diagnostics.normalized_residual < 1e-14);
        let opts = CareOptions {
            refine: false,
            ..CareOptions::default()
        };
        let s0 = solve_care_with(
            sys.a.as_ref(),
            sys.b.as_ref(),
            sys.q.as_ref(),
            sys.r.as_ref(),
            &opts,
        )
        .unwrap();
        assert!(s.residual <= s0.residual);
        assert!(rel(&s0.p, &s.p) < 1e-9);
    }

    /// No stabilising solution: a mode on the imaginary axis that B cannot reach, and one
    /// that Q does not observe.
    #[test]
    fn imaginary_axis_modes_are_refused() {
        let a = m(&[&[0.0, 1.0, 0.0], &[-1.0, 0.0, 0.0], &[0.0, 0.0, -1.0]]);
        let b = m(&[&[0.0], &[0.0], &[1.0]]);
        let e = try_solve(&a, &b, &eye(3), &eye(1)).unwrap_err();
        assert!(
            matches!(e, LqrError::EigenvalueOnImaginaryAxis { .. }),
            "{e}"
        );
        // Controllable oscillator, Q = 0: the ±i modes are unobservable.
        let a = m(&[&[0.0, 1.0], &[-1.0, 0.0]]);
        let b = m(&[&[0.0], &[1.0]]);
        let e = try_solve(&a, &b, &Mat::zeros(2, 2), &eye(1)).unwrap_err();
        assert!(
            matches!(e, LqrError::EigenvalueOnImaginaryAxis { .. }),
            "{e}"
        );
        // An uncontrollable integrator (eigenvalue 0).
        let a = m(&[&[0.0, 0.0], &[0.0, -1.0]]);
        let e = try_solve(&a, &b, &eye(2), &eye(1)).unwrap_err();
        assert!(
            matches!(e, LqrError::EigenvalueOnImaginaryAxis { .. }),
            "{e}"
        );
    }

    /// An unstable mode that B cannot reach: A = diag(1, −1), B = [0; 1].
    #[test]
    fn unreachable_unstable_mode_is_an_error() {
        let a = m(&[&[1.0, 0.0], &[0.0, -1.0]]);
        let b = m(&[&[0.0], &[1.0]]);
        let e = try_solve(&a, &b, &eye(2), &eye(1)).unwrap_err();
        assert!(matches!(e, LqrError::SingularU1 { .. }), "{e}");
        // Same with Q not observing it, and with a rotation of coordinates.
        let e = try_solve(&a, &b, &diag(&[0.0, 1.0]), &eye(1)).unwrap_err();
        assert!(
            matches!(
                e,
                LqrError::SingularU1 { .. } | LqrError::EigenvalueOnImaginaryAxis { .. }
            ),
            "{e}"
        );
        let mut rng = Rng(9);
        let v = orthogonal(&mut rng, 2);
        let at = v.transpose() * &a * &v;
        let bt = v.transpose() * &b;
        assert!(try_solve(&at, &bt, &eye(2), &eye(1)).is_err());
    }

    /// Stable but uncontrollable parts are fine (stabilisable, not controllable).
    #[test]
    fn stabilisable_not_controllable() {
        let a = m(&[&[1.0, 0.0], &[0.0, -1.0]]);
        let b = m(&[&[1.0], &[0.0]]);
        let s = solve(&a, &b, &eye(2), &eye(1));
        verify(&s, &a, &b, &eye(2), &eye(1), 1e-15);
        // p₂₂ solves the Lyapunov equation −2p + 1 = 0.
        assert!((s.p[(1, 1)] - 0.5).abs() < 1e-15);
        assert!((s.p[(0, 0)] - (1.0 + 2f64.sqrt())).abs() < 1e-14);
    }

    /// Zero Q with a stable A gives P = 0 and K = 0 exactly.
    #[test]
    fn zero_weight_on_a_stable_system() {
        let a = m(&[&[-1.0, 2.0], &[0.0, -3.0]]);
        let b = m(&[&[0.0], &[1.0]]);
        let s = solve(&a, &b, &Mat::zeros(2, 2), &eye(1));
        assert!(s.p.norm_l2() < 1e-15 && s.k.norm_l2() < 1e-15);
    }
}

/// Every error variant of the CARE path, with its message.
mod errors {
    use super::*;

    fn err(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>) -> LqrError {
        match try_solve(a, b, q, r) {
            Ok(_) => panic!("expected an error"),
            Err(e) => {
                let msg = e.to_string();
                assert!(!msg.ends_with('.'), "trailing period: {msg}");
                e
            }
        }
    }

    fn double_integrator() -> (Mat<f64>, Mat<f64>) {
        (m(&[&[0.0, 1.0], &[0.0, 0.0]]), m(&[&[0.0], &[1.0]]))
    }

    #[test]
    fn shapes() {
        let (a, b) = double_integrator();
        let e = err(&Mat::zeros(2, 3), &b, &eye(2), &eye(1));
        assert_eq!(
            e,
            LqrError::NotSquare {
                matrix: "A",
                rows: 2,
                cols: 3
            }
        );
        assert_eq!(e.to_string(), "A is not square: 2×3");
        let e = err(&a, &b, &Mat::zeros(2, 1), &eye(1));
        assert_eq!(
            e,
            LqrError::NotSquare {
                matrix: "Q",
                rows: 2,
                cols: 1
            }
        );
        let e = err(&a, &b, &eye(2), &Mat::zeros(1, 2));
        assert!(matches!(e, LqrError::NotSquare { matrix: "R", .. }));
        let e = err(&a, &Mat::zeros(3, 1), &eye(2), &eye(1));
        assert_eq!(e.to_string(), "A and B have different row counts: 2 vs 3");
        let e = err(&a, &b, &eye(3), &eye(1));
        assert_eq!(e.to_string(), "Q is 3×3 but A is 2×2");
        let e = err(&a, &b, &eye(2), &eye(2));
        assert_eq!(e.to_string(), "R is 2×2 but B has 1 columns");
        let e = err(
            &Mat::zeros(0, 0),
            &Mat::zeros(0, 1),
            &Mat::zeros(0, 0),
            &eye(1),
        );
        assert!(
            matches!(e, LqrError::DimensionMismatch { matrix: "A", .. }),
            "{e}"
        );
        let e = check_care_solution(
            a.as_ref(),
            b.as_ref(),
            eye(2).as_ref(),
            eye(1).as_ref(),
            eye(3).as_ref(),
            &CareOptions::default(),
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "P is 3×3 but A is 2×2");
    }

    #[test]
    fn non_finite_entries() {
        let (mut a, b) = double_integrator();
        a[(1, 0)] = f64::NAN;
        let e = err(&a, &b, &eye(2), &eye(1));
        assert_eq!(e.to_string(), "A has a non-finite entry NaN at (1, 0)");
        let (a, b) = double_integrator();
        let e = err(&a, &b, &eye(2), &m(&[&[f64::INFINITY]]));
        assert_eq!(e.to_string(), "R has a non-finite entry inf at (0, 0)");
        let mut q = eye(2);
        q[(0, 0)] = f64::NEG_INFINITY;
        assert!(matches!(
            err(&a, &b, &q, &eye(1)),
            LqrError::NonFinite { matrix: "Q", .. }
        ));
        let mut b2 = b.clone();
        b2[(0, 0)] = f64::NAN;
        assert!(matches!(
            err(&a, &b2, &eye(2), &eye(1)),
            LqrError::NonFinite { matrix: "B", .. }
        ));
    }

    #[test]
    fn symmetry_and_definiteness() {
        let (a, b) = double_integrator();
        let e = err(&a, &b, &m(&[&[1.0, 1.0], &[0.0, 1.0]]), &eye(1));
        assert!(
            matches!(e, LqrError::NotSymmetric { matrix: "Q", .. }),
            "{e}"
        );
        let b2 = m(&[&[0.0, 1.0], &[1.0, 0.0]]);
        let e = err(&a, &b2, &eye(2), &m(&[&[1.0, 0.5], &[0.25, 1.0]]));
        assert!(
            matches!(e, LqrError::NotSymmetric { matrix: "R", .. }),
            "{e}"
        );
        assert_eq!(
            e.to_string(),
            "R is not symmetric: max |R[i,j] - R[j,i]| = 2.5e-1 exceeds 1e-10 (relative to its largest entry)"
        );

        let e = err(&a, &b2, &eye(2), &diag(&[1.0, -1e-3]));
        assert!(matches!(
            e,
            LqrError::RNotPositiveDefinite { min_eigenvalue, max_eigenvalue }
                if (min_eigenvalue + 1e-3).abs() < 1e-15 && (max_eigenvalue - 1.0).abs() < 1e-15
        ));
        assert_eq!(
            e.to_string(),
            "R is not symmetric positive definite: smallest eigenvalue -1e-3 (largest 1e0)"
        );
        // Singular (but not negative) R, and R singular only to working precision.
        assert!(matches!(
            err(&a, &b2, &eye(2), &diag(&[1.0, 0.0])),
            LqrError::RNotPositiveDefinite { .. }
        ));
        let r = m(&[&[1.0, 1.0], &[1.0, 1.0 + 1e-17]]);
        assert!(matches!(
            err(&a, &b2, &eye(2), &r),
            LqrError::RNotPositiveDefinite { .. }
        ));

        let e = err(&a, &b, &diag(&[1.0, -1.0]), &eye(1));
        assert!(
            matches!(e, LqrError::QNotPositiveSemidefinite { .. }),
            "{e}"
        );
        assert!(
            e.to_string()
                .starts_with("Q is not symmetric positive semidefinite: smallest eigenvalue -1e0")
        );
        // Rounding-level indefiniteness of a Gram matrix is accepted.
        let c = m(&[&[1.0, 1.0 / 3.0], &[1.0, 1.0 / 3.0]]);
        let q = c.transpose() * &c;
        let mut qs = q.clone();
        sym(&mut qs);
        assert!(
            try_solve(
                &a,
                &b,
                &Mat::from_fn(2, 2, |i, j| qs[(i, j)] + if i == j { 1e-3 } else { 0.0 }),
                &eye(1)
            )
            .is_ok()
        );
    }

    #[test]
    fn no_stabilising_solution() {
        let a = m(&[&[0.0, 1.0], &[-1.0, 0.0]]);
        let b = m(&[&[0.0], &[0.0]]);
        let e = err(&a, &b, &eye(2), &eye(1));
        assert!(
            matches!(e, LqrError::EigenvalueOnImaginaryAxis { .. }),
            "{e}"
        );
        assert!(
            e.to_string()
                .starts_with("no stabilising solution: the Hamiltonian has the eigenvalue")
        );
        // The tolerance is an option: ε = 0 still refuses exact zeros.
        let opts = CareOptions {
            axis_tolerance: 0.0,
            ..CareOptions::default()
        };
        let a = m(&[&[0.0]]);
        let e = solve_care_with(
            a.as_ref(),
            m(&[&[0.0]]).as_ref(),
            eye(1).as_ref(),
            eye(1).as_ref(),
            &opts,
        )
        .unwrap_err();
        assert!(
            matches!(e, LqrError::EigenvalueOnImaginaryAxis { .. }),
            "{e}"
        );
    }

    #[test]
    fn singular_u1() {
        let a = m(&[&[1.0, 0.0], &[0.0, -1.0]]);
        let b = m(&[&[0.0], &[1.0]]);
        let e = err(&a, &b, &eye(2), &eye(1));
        assert!(matches!(e, LqrError::SingularU1 { .. }), "{e}");
        assert!(
            e.to_string()
                .starts_with("U1 is singular to working precision: condition estimate")
        );
        // m = 0 and an unstable A: nothing can stabilise it.
        let e = err(&m(&[&[2.0]]), &Mat::zeros(1, 0), &eye(1), &Mat::zeros(0, 0));
        assert!(matches!(e, LqrError::SingularU1 { .. }), "{e}");
    }

    #[test]
    fn residual_check() {
        let (a, b) = double_integrator();
        // P = I does not solve the equation.
        let e = check_care_solution(
            a.as_ref(),
            b.as_ref(),
            eye(2).as_ref(),
            eye(1).as_ref(),
            eye(2).as_ref(),
            &CareOptions::default(),
        )
        .unwrap_err();
        assert!(matches!(e, LqrError::ResidualCheckFailed { .. }), "{e}");
        assert!(
            e.to_string()
                .starts_with("the solution P fails the residual check: normalised residual")
        );
        // An unreachable tolerance makes the solver's own check fail too.
        let mut rng = Rng(77);
        let sys = random_system(&mut rng, 5, 2, 0);
        let opts = CareOptions {
            residual_tolerance: 1e-300,
            ..CareOptions::default()
        };
        let e = solve_care_with(
            sys.a.as_ref(),
            sys.b.as_ref(),
            sys.q.as_ref(),
            sys.r.as_ref(),
            &opts,
        )
        .unwrap_err();
        assert!(matches!(e, LqrError::ResidualCheckFailed { .. }), "{e}");
    }

    #[test]
    fn unstable_closed_loop() {
        // The anti-stabilising solution of ẋ = x + u, Q = R = 1 solves the CARE exactly
        // (p = 1 − √2) but gives the closed loop +√2.
        let one = eye(1);
        let p = m(&[&[1.0 - 2f64.sqrt()]]);
        let opts = CareOptions::default();
        let e = check_care_solution(
            one.as_ref(),
            one.as_ref(),
            one.as_ref(),
            one.as_ref(),
            p.as_ref(),
            &opts,
        )
        .unwrap_err();
        assert!(
            matches!(e, LqrError::UnstableClosedLoop { re, .. } if (re - 2f64.sqrt()).abs() < 1e-14),
            "{e}"
        );
        assert!(
            e.to_string()
                .starts_with("the closed loop A - BK is not stable: it has the eigenvalue 1.414")
        );
        // ... and the stabilising one passes.
        let p = m(&[&[1.0 + 2f64.sqrt()]]);
        let s = check_care_solution(
            one.as_ref(),
            one.as_ref(),
            one.as_ref(),
            one.as_ref(),
            p.as_ref(),
            &opts,
        )
        .unwrap();
        assert_eq!(s.diagnostics.initial_solution, InitialSolution::Supplied);
        assert!(s.residual < 1e-15);
    }

    #[test]
    fn numerical_failure_on_overflow() {
        // G = B R⁻¹ Bᵀ = 1e400 overflows although every input is finite.
        let e = err(&m(&[&[1.0]]), &m(&[&[1e200]]), &eye(1), &m(&[&[1e-200]]));
        assert!(matches!(e, LqrError::NumericalFailure(_)), "{e}");
        assert!(
            e.to_string()
                .starts_with("G = B R^-1 B^T is not finite (overflow)")
        );
    }

    #[test]
    fn invalid_options() {
        let (a, b) = double_integrator();
        for opts in [
            CareOptions {
                axis_tolerance: -1.0,
                ..CareOptions::default()
            },
            CareOptions {
                residual_tolerance: 0.0,
                ..CareOptions::default()
            },
            CareOptions {
                symmetry_tolerance: f64::NAN,
                ..CareOptions::default()
            },
            CareOptions {
                max_u1_condition: 0.5,
                ..CareOptions::default()
            },
        ] {
            let e = solve_care_with(
                a.as_ref(),
                b.as_ref(),
                eye(2).as_ref(),
                eye(1).as_ref(),
                &opts,
            )
            .unwrap_err();
            assert!(matches!(e, LqrError::InvalidOption(_)), "{e}");
            assert!(!e.to_string().ends_with('.'));
        }
    }
}

/// Property tests over random stabilisable systems of sizes 1–20.
mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn random_stabilisable_systems(
            seed in any::<u64>(),
            n in 1usize..=20,
            m_in in 1usize..=4,
            hidden in 0usize..=3,
            q_exp in -3i32..=3,
        ) {
            let mut rng = Rng(seed);
            // At least one input per four states: random single-input systems with
            // n ≈ 20 are nearly uncontrollable (see `ill_conditioned_never_silently_wrong`).
            let m_in = m_in.max(n.div_ceil(4));
            let mut sys = random_system(&mut rng, n, m_in, hidden);
            let qs = 10f64.powi(q_exp);
            sys.q = Mat::from_fn(n, n, |i, j| qs * sys.q[(i, j)]);
            let s = solve(&sys.a, &sys.b, &sys.q, &sys.r);
            // Checks residual, P = Pᵀ ⪰ 0, K, stability of A − BK.
            verify(&s, &sys.a, &sys.b, &sys.q, &sys.r, 1e-11);
            prop_assert!(s.diagnostics.normalized_residual <= 1e-13,
                "normalised residual {:e}", s.diagnostics.normalized_residual);
            prop_assert!(s.diagnostics.stability_margin > 0.0);
            // Refinement only polishes: P before and after agree.
            let opts = CareOptions { refine: false, ..CareOptions::default() };
            let s0 = solve_care_with(sys.a.as_ref(), sys.b.as_ref(), sys.q.as_ref(), sys.r.as_ref(), &opts)
                .unwrap();
            let d = rel(&s0.p, &s.p);
            prop_assert!(d <= 1e-8, "refinement moved P by {:e}", d);
            prop_assert!(s.residual <= s0.residual * (1.0 + 1e-12) || s.residual <= 1e-15);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]

        /// Single-input random systems with up to 20 states are badly conditioned (P up
        /// to 1e15): the solver must either return a verified solution or an error.
        #[test]
        fn ill_conditioned_never_silently_wrong(seed in any::<u64>(), n in 10usize..=20) {
            let mut rng = Rng(seed);
            let sys = random_system(&mut rng, n, 1, 0);
            match try_solve(&sys.a, &sys.b, &sys.q, &sys.r) {
                Ok(s) => {
                    prop_assert!(s.diagnostics.normalized_residual <= 1e-10);
                    let pn = s.p.norm_l2();
                    verify(&s, &sys.a, &sys.b, &sys.q, &sys.r, 1e-10 * (1.0 + s.k.norm_l2() * sys.b.norm_l2()) * pn.max(1.0));
                }
                Err(e) => prop_assert!(matches!(
                    e,
                    LqrError::ResidualCheckFailed { .. } | LqrError::SingularU1 { .. } | LqrError::UnstableClosedLoop { .. }
                ), "{}", e),
            }
        }
    }
}

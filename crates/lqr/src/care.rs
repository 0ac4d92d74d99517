//! The continuous-time algebraic Riccati equation AᵀP + PA + Q − PBR⁻¹BᵀP = 0.
//!
//! Pipeline of [`solve_care_with`]:
//!
//! 1. validate shapes, finiteness, symmetry of Q and R, R ≻ 0, Q ⪰ 0; form
//!    G = BR⁻¹Bᵀ through a Cholesky factor of R;
//! 2. balance: a symplectic diagonal similarity diag(D, D⁻¹) of the Hamiltonian (powers
//!    of two, so exact), then a scalar ρ (power of two) that equalises ‖Q‖_F and ‖G‖_F —
//!    i.e. solve the equivalent CARE (D⁻¹AD, ρD⁻¹GD⁻¹, DQD/ρ) whose solution is
//!    P̃ = DPD/ρ;
//! 3. real eigen-decomposition of the balanced Hamiltonian ([`crate::linalg::RealEvd`]:
//!    for n ≤ 8 the small-matrix Schur kernel of [`crate::small`], eigenvectors only where
//!    needed; above, faer `evd_real`); refuse an eigenvalue whose real part cannot be
//!    told from zero, |Re λ| ≤ c·u·‖H‖_F·cond(λ) (tested where |Re λ| ≤ ε‖H‖_F; c = 2n,
//!    u the unit roundoff, cond(λ) from the mirror eigenvector −λ̄); orthonormal basis
//!    [U₁; U₂] of the n stable eigenvectors (real and imaginary parts of complex pairs);
//!    P̃ = U₂U₁⁻¹;
//! 4. Newton–Kleinman refinement in factored form (residual and gain from B and the
//!    Cholesky factor of R), each Lyapunov equation solved by the Kronecker (n ≤ 8) or
//!    matrix-sign (n > 8) route of [`crate::sign`] (in original coordinates if the
//!    balanced one is refused), each step accepted only if the residual falls;
//! 5. unscale, compute K, the residual, the closed-loop eigenvalues, and check them.
//!
//! If step 3 gives a singular U₁ or step 5 fails, the stable subspace is recomputed
//! from the matrix sign function of H (Roberts/Byers: [W₁₂; W₂₂ + I] P = −[W₁₁ + I; W₂₁]
//! in the least-squares sense) and steps 4–5 are repeated.
//!
//! Internally every matrix is a [`Dense`] ([`crate::dense`]); each dense operation goes
//! through [`crate::linalg`], which takes the small-matrix kernels of [`crate::small`]
//! below ≈ 16×16, where faer's per-call cost dominates, and faer above (docs/lqr.md,
//! "Layers" and "Measured speed"). faer's `Mat` appears only in the results.

// `!(x > tol)` is used on purpose throughout: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use faer::{Mat, MatRef};

use crate::LqrError;
use crate::dense::{Dense, asymmetry, norm_1, norm_fro, symmetric_part};
use crate::linalg::{
    self, RealEvd, cholesky, cholesky_solve, eigenvalues, inverse, mul, mul_faer,
    sym_extreme_eigenvalues, thin_qr,
};
use crate::sign::{lyapunov, matrix_sign};

const EPS: f64 = f64::EPSILON;
/// The unit roundoff u = ε_mach/2 = 2⁻⁵³.
const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;

/// Tolerances and switches of [`solve_care_with`] and [`check_care_solution`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CareOptions {
    /// Screening level ε of the imaginary-axis test (dimensionless). Every eigenvalue λ
    /// of the balanced Hamiltonian H with |Re λ| ≤ ε·‖H‖_F must be resolvable,
    /// |Re λ| > c·u·‖H‖_F·cond(λ) (c = 2n, u = 2⁻⁵³ the unit roundoff, cond(λ) as in
    /// [`CareDiagnostics::axis_eigenvalue_condition`]); one that is not means no
    /// stabilising solution can be trusted ([`LqrError::EigenvalueOnImaginaryAxis`]).
    /// Eigenvalues farther from the axis are taken as resolvable. A resolvable
    /// eigenvalue near the axis is solved, refined and verified like any other. Default
    /// 1e-10; 0 tests only exact zeros, which are always refused.
    pub axis_tolerance: f64,
    /// Largest accepted normalised residual ‖Res‖_F / (‖Q‖_F + 2‖A‖_F‖P‖_F + ‖BᵀP‖_F‖K‖_F) of
    /// the returned P (residual relative to the size of its terms: a scale-free backward
    /// error). Default 1e-10.
    pub residual_tolerance: f64,
    /// Largest accepted max|X\[i,j\] − X\[j,i\]| / max|X\[i,j\]| for Q and R (they are
    /// symmetrised before use). Default 1e-10.
    pub symmetry_tolerance: f64,
    /// U₁ (from an orthonormal basis of the stable subspace) with a 1-norm condition
    /// estimate above this is "singular to working precision". Default 1e14.
    pub max_u1_condition: f64,
    /// Balance the Hamiltonian (symplectic diagonal scaling and Q/G scaling). Default
    /// `true`.
    pub balance: bool,
    /// Run Newton–Kleinman refinement. Default `true`; `false` returns the plain
    /// eigenvector solution (still checked).
    pub refine: bool,
    /// Largest number of Newton steps tried (accepted or not). Default 10.
    pub max_newton_steps: usize,
    /// Compute [`CareDiagnostics::forward_error_estimate`] (one extra Lyapunov solve).
    /// Default `true`.
    pub estimate_error: bool,
}

impl Default for CareOptions {
    fn default() -> Self {
        Self {
            axis_tolerance: 1e-10,
            residual_tolerance: 1e-10,
            symmetry_tolerance: 1e-10,
            max_u1_condition: 1e14,
            balance: true,
            refine: true,
            max_newton_steps: 10,
            estimate_error: true,
        }
    }
}

impl CareOptions {
    fn validate(&self) -> Result<(), LqrError> {
        let bad = |name: &str, v: f64, what: &str| {
            Err(LqrError::InvalidOption(format!(
                "{name} must be {what}, got {v:e}"
            )))
        };
        if !(self.axis_tolerance.is_finite() && self.axis_tolerance >= 0.0) {
            return bad("axis_tolerance", self.axis_tolerance, "finite and >= 0");
        }
        if !(self.residual_tolerance.is_finite() && self.residual_tolerance > 0.0) {
            return bad(
                "residual_tolerance",
                self.residual_tolerance,
                "finite and > 0",
            );
        }
        if !(self.symmetry_tolerance.is_finite() && self.symmetry_tolerance >= 0.0) {
            return bad(
                "symmetry_tolerance",
                self.symmetry_tolerance,
                "finite and >= 0",
            );
        }
        if !(self.max_u1_condition >= 1.0) {
            return bad("max_u1_condition", self.max_u1_condition, ">= 1");
        }
        Ok(())
    }
}

/// Where the solution before refinement came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InitialSolution {
    /// P = U₂U₁⁻¹ from the stable eigenvectors of the Hamiltonian (the normal route).
    HamiltonianEigenvectors,
    /// P from the matrix sign function of the Hamiltonian (fallback when U₁ was singular
    /// or the eigenvector solution failed its checks).
    MatrixSign,
    /// P was supplied by the caller ([`check_care_solution`]).
    Supplied,
}

/// What the solver did and how good the answer is.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct CareDiagnostics {
    /// Source of the solution before refinement.
    pub initial_solution: InitialSolution,
    /// Newton–Kleinman steps accepted (the residual fell).
    pub newton_steps: usize,
    /// Newton steps tried and rejected (the residual did not fall, or the Lyapunov
    /// solve failed); refinement stops at the first one.
    pub newton_steps_rejected: usize,
    /// Relative residual ‖Res‖_F / max(1, ‖P‖_F) before refinement.
    pub initial_residual: f64,
    /// ‖Res‖_F / (‖Q‖_F + 2‖A‖_F‖P‖_F + ‖BᵀP‖_F‖K‖_F) of the returned P: the residual relative
    /// to the size of its terms (a backward error), compared with
    /// [`CareOptions::residual_tolerance`].
    pub normalized_residual: f64,
    /// 1-norm condition estimate ‖U₁‖₁‖U₁⁻¹‖₁ of U₁ in an orthonormal basis [U₁; U₂]
    /// of the stable subspace of the balanced Hamiltonian (`None` if not computed).
    pub u1_condition: Option<f64>,
    /// Crude condition estimate (ratio of extreme |R_ii| of its QR factor) of the
    /// column-normalised stable eigenvector matrix: large for (nearly) defective
    /// eigenvalues.
    pub eigenvector_condition: Option<f64>,
    /// min |Re λ(H)| / ‖H‖_F over the eigenvalues λ of the balanced Hamiltonian H
    /// (dimensionless), compared with [`CareOptions::axis_tolerance`].
    pub axis_distance: Option<f64>,
    /// Condition number cond(λ) = ‖x‖‖y‖/|yᴴx| (x, y the right and left eigenvectors;
    /// dimensionless, ≥ 1) of the eigenvalue λ of the balanced Hamiltonian closest to the
    /// imaginary axis: a perturbation E of H moves λ by up to cond(λ)·‖E‖₂ to first
    /// order. That eigenvalue's real part is resolvable when
    /// `axis_distance` > c·u·cond(λ) with c = 2n and u = 2⁻⁵³ the unit roundoff
    /// (docs/model.md §5.4; [`CareOptions::axis_tolerance`]). Infinite for a defective
    /// eigenvalue; `None` if not computed.
    pub axis_eigenvalue_condition: Option<f64>,
    /// ‖H‖_F of the balanced Hamiltonian.
    pub hamiltonian_norm: Option<f64>,
    /// max dᵢ / min dᵢ of the symplectic diagonal scaling (1 without balancing).
    pub balancing_spread: f64,
    /// The Q/G scaling factor ρ (1 without balancing).
    pub qg_scaling: f64,
    /// −max Re λ(A − BK): distance of the closed loop to instability.
    pub stability_margin: f64,
    /// Estimate of ‖P − P_exact‖_F / ‖P‖_F: ‖Ω⁻¹(I)‖_F·(‖Res‖_F + ε_mach·(‖Q‖_F +
    /// 2‖A‖_F‖P‖_F + ‖BᵀP‖_F‖K‖_F)) / ‖P‖_F with Ω(X) = (A−BK)ᵀX + X(A−BK), evaluated in the
    /// balanced coordinates (so it is closer to an elementwise relative error for badly
    /// scaled data). Infinite if not computed or the Lyapunov solve failed. Large values
    /// flag ill-conditioned problems (nearly unstabilisable, eigenvalues near the axis).
    pub forward_error_estimate: f64,
}

/// The stabilising solution of the CARE and everything derived from it.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct CareSolution {
    /// The stabilising solution P = Pᵀ ⪰ 0 (n×n).
    pub p: Mat<f64>,
    /// The gain K = R⁻¹BᵀP (m×n): the optimal input is U = −KX, i.e. F = −K in the
    /// paper's notation U = FX.
    pub k: Mat<f64>,
    /// ‖AᵀP + PA + Q − PBR⁻¹BᵀP‖_F / max(1, ‖P‖_F).
    pub residual: f64,
    /// Eigenvalues of A − BK as `[re, im]`, sorted by real part, then imaginary part
    /// (ascending, total order).
    pub closed_loop_eigenvalues: Vec<[f64; 2]>,
    /// How the solution was obtained and how good it is.
    pub diagnostics: CareDiagnostics,
}

/// Solves the CARE AᵀP + PA + Q − PBR⁻¹BᵀP = 0 for its stabilising solution with
/// the default [`CareOptions`].
///
/// `a` is n×n, `b` n×m, `q` n×n symmetric positive semidefinite, `r` m×m symmetric
/// positive definite. See [`solve_care_with`] for the method and the errors.
///
/// ```
/// use faer::mat;
/// use vinsect_lqr::solve_care;
/// // Double integrator, Q = I, R = 1: K = [1, √3].
/// let a = mat![[0.0, 1.0], [0.0, 0.0]];
/// let b = mat![[0.0], [1.0]];
/// let q = mat![[1.0, 0.0], [0.0, 1.0]];
/// let r = mat![[1.0]];
/// let sol = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
/// assert!((sol.k[(0, 0)] - 1.0).abs() < 1e-13);
/// assert!((sol.k[(0, 1)] - 3f64.sqrt()).abs() < 1e-13);
/// ```
pub fn solve_care(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
) -> Result<CareSolution, LqrError> {
    solve_care_with(a, b, q, r, &CareOptions::default())
}

/// [`solve_care`] with explicit options.
///
/// Errors: [`LqrError::NotSquare`], [`LqrError::DimensionMismatch`],
/// [`LqrError::NonFinite`], [`LqrError::NotSymmetric`],
/// [`LqrError::RNotPositiveDefinite`], [`LqrError::QNotPositiveSemidefinite`],
/// [`LqrError::EigenvalueOnImaginaryAxis`] (no stabilising solution),
/// [`LqrError::SingularU1`], [`LqrError::ResidualCheckFailed`],
/// [`LqrError::UnstableClosedLoop`], [`LqrError::NumericalFailure`],
/// [`LqrError::InvalidOption`].
pub fn solve_care_with(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    opts: &CareOptions,
) -> Result<CareSolution, LqrError> {
    opts.validate()?;
    let prob = Problem::new(a, b, q, r, opts)?;
    let n = prob.n;
    let scaled = Scaled::new(&prob, opts.balance);
    let h = scaled.hamiltonian();
    let hnorm = h.norm_fro();
    let eig = hamiltonian_eigen(&h, n, hnorm, opts)?;

    let base = CareDiagnostics {
        initial_solution: InitialSolution::HamiltonianEigenvectors,
        newton_steps: 0,
        newton_steps_rejected: 0,
        initial_residual: f64::INFINITY,
        normalized_residual: f64::INFINITY,
        u1_condition: Some(eig.u1_condition),
        eigenvector_condition: Some(eig.basis_condition),
        axis_distance: Some(eig.axis_distance),
        axis_eigenvalue_condition: Some(eig.axis_condition),
        hamiltonian_norm: Some(hnorm),
        balancing_spread: scaled.spread(),
        qg_scaling: scaled.rho,
        stability_margin: f64::NEG_INFINITY,
        forward_error_estimate: f64::INFINITY,
    };

    let attempt = |p0: Dense, source: InitialSolution| {
        let mut diag = base.clone();
        diag.initial_solution = source;
        let mut state = State::new(&scaled, &prob, p0);
        diag.initial_residual = state.relative_residual();
        if opts.refine {
            let (refined, accepted, rejected) =
                refine(&scaled, &prob, state, opts.max_newton_steps);
            state = refined;
            diag.newton_steps = accepted;
            diag.newton_steps_rejected = rejected;
        }
        let State {
            ps, ev_s, p, ev_o, ..
        } = state;
        let estimate = |f: &Dense| {
            // In balanced coordinates (F̃ = D⁻¹FD), where the relative error is closer to
            // an elementwise one.
            let d = &scaled.d;
            let ft = Dense::from_fn(f.nrows(), f.ncols(), |i, j| f[(i, j)] * d[j] / d[i]);
            forward_error_estimate(&ft, ev_s.res_norm, ev_s.scale, ps.norm_fro())
        };
        assess(&prob, p, ev_o, diag, opts, &estimate)
    };

    let first = eig
        .p
        .map(|p0| attempt(p0, InitialSolution::HamiltonianEigenvectors));
    if let Some(Ok(sol)) = first {
        return Ok(sol);
    }
    // Fallback: the stable subspace from the matrix sign function.
    let second = sign_candidate(&h, n).map(|p0| attempt(p0, InitialSolution::MatrixSign));
    match (first, second) {
        (_, Some(Ok(sol))) => Ok(sol),
        (Some(Err(e)), _) => Err(e),
        (None, _) => Err(LqrError::SingularU1 {
            condition: eig.u1_condition,
            limit: opts.max_u1_condition,
        }),
        (Some(Ok(_)), _) => unreachable!("returned above"),
    }
}

/// Checks a candidate solution `p` of the CARE given by (A, B, Q, R) and returns it with
/// its gain, residual, closed-loop eigenvalues and diagnostics, exactly as
/// [`solve_care_with`] would (without refinement).
///
/// Useful to verify a P from elsewhere. Errors as for [`solve_care_with`], plus `p` not
/// n×n, not finite or not symmetric; [`LqrError::ResidualCheckFailed`] if `p` does not
/// solve the equation, [`LqrError::UnstableClosedLoop`] if it solves it but is not the
/// stabilising solution.
pub fn check_care_solution(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    p: MatRef<'_, f64>,
    opts: &CareOptions,
) -> Result<CareSolution, LqrError> {
    opts.validate()?;
    let prob = Problem::new(a, b, q, r, opts)?;
    if p.nrows() != prob.n || p.ncols() != prob.n {
        return Err(LqrError::DimensionMismatch {
            matrix: "P",
            detail: format!(
                "P is {}×{} but A is {n}×{n}",
                p.nrows(),
                p.ncols(),
                n = prob.n
            ),
        });
    }
    check_finite("P", p)?;
    check_symmetric("P", p, opts.symmetry_tolerance)?;
    let p = symmetric_part(p);
    let diag = CareDiagnostics {
        initial_solution: InitialSolution::Supplied,
        newton_steps: 0,
        newton_steps_rejected: 0,
        initial_residual: f64::INFINITY,
        normalized_residual: f64::INFINITY,
        u1_condition: None,
        eigenvector_condition: None,
        axis_distance: None,
        axis_eigenvalue_condition: None,
        hamiltonian_norm: None,
        balancing_spread: 1.0,
        qg_scaling: 1.0,
        stability_margin: f64::NEG_INFINITY,
        forward_error_estimate: f64::INFINITY,
    };
    let ev = prob.riccati().eval(&p);
    let (res_norm, scale, p_norm) = (ev.res_norm, ev.scale, p.norm_fro());
    let estimate = |f: &Dense| forward_error_estimate(f, res_norm, scale, p_norm);
    assess(&prob, p, ev, diag, opts, &estimate)
}

// ---------------------------------------------------------------------------------------
// Validation

/// `Err(NonFinite)` at the first non-finite entry of `m`.
pub(crate) fn check_finite(name: &'static str, m: MatRef<'_, f64>) -> Result<(), LqrError> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let value = m[(i, j)];
            if !value.is_finite() {
                return Err(LqrError::NonFinite {
                    matrix: name,
                    row: i,
                    col: j,
                    value,
                });
            }
        }
    }
    Ok(())
}

fn check_symmetric(name: &'static str, m: MatRef<'_, f64>, tol: f64) -> Result<(), LqrError> {
    let asym = asymmetry(m);
    if asym > tol {
        return Err(LqrError::NotSymmetric {
            matrix: name,
            asymmetry: asym,
            tolerance: tol,
        });
    }
    Ok(())
}

fn extreme_eigenvalues(m: &Dense, name: &str) -> Result<(f64, f64), LqrError> {
    sym_extreme_eigenvalues(m).ok_or_else(|| {
        LqrError::NumericalFailure(format!("the eigenvalues of {name} did not converge"))
    })
}

/// Validated data in original coordinates.
struct Problem {
    n: usize,
    a: Dense,
    b: Dense,
    q: Dense,
    g: Dense,
    /// Lower Cholesky factor of R (`None` when m = 0).
    llt: Option<Dense>,
    a_norm: f64,
    q_norm: f64,
}

impl Problem {
    fn new(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        q: MatRef<'_, f64>,
        r: MatRef<'_, f64>,
        opts: &CareOptions,
    ) -> Result<Self, LqrError> {
        let n = a.nrows();
        for (name, mat) in [("A", a), ("Q", q), ("R", r)] {
            if mat.nrows() != mat.ncols() {
                return Err(LqrError::NotSquare {
                    matrix: name,
                    rows: mat.nrows(),
                    cols: mat.ncols(),
                });
            }
        }
        if n == 0 {
            return Err(LqrError::DimensionMismatch {
                matrix: "A",
                detail: "A is 0×0: the system needs at least one state".into(),
            });
        }
        if b.nrows() != n {
            return Err(LqrError::DimensionMismatch {
                matrix: "B",
                detail: format!("A and B have different row counts: {n} vs {}", b.nrows()),
            });
        }
        if q.nrows() != n {
            return Err(LqrError::DimensionMismatch {
                matrix: "Q",
                detail: format!("Q is {0}×{0} but A is {n}×{n}", q.nrows()),
            });
        }
        let m = b.ncols();
        if r.nrows() != m {
            return Err(LqrError::DimensionMismatch {
                matrix: "R",
                detail: format!("R is {0}×{0} but B has {m} columns", r.nrows()),
            });
        }
        for (name, mat) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
            check_finite(name, mat)?;
        }
        check_symmetric("Q", q, opts.symmetry_tolerance)?;
        check_symmetric("R", r, opts.symmetry_tolerance)?;
        let a = Dense::from_ref(a);
        let b = Dense::from_ref(b);
        let qs = symmetric_part(q);
        let rs = symmetric_part(r);

        let (g, llt) = if m == 0 {
            (Dense::zeros(n, n), None)
        } else {
            // Decide definiteness on the Jacobi-scaled R (unit diagonal), which is
            // invariant under a scaling of the inputs; report R's own eigenvalues.
            let not_pd = || match extreme_eigenvalues(&rs, "R") {
                Ok((min_eigenvalue, max_eigenvalue)) => LqrError::RNotPositiveDefinite {
                    min_eigenvalue,
                    max_eigenvalue,
                },
                Err(e) => e,
            };
            if !(0..m).all(|i| rs[(i, i)] > 0.0) {
                return Err(not_pd());
            }
            let s: Vec<f64> = (0..m).map(|i| rs[(i, i)].sqrt()).collect();
            let rj = Dense::from_fn(m, m, |i, j| rs[(i, j)] / (s[i] * s[j]));
            let (jmin, jmax) = extreme_eigenvalues(&rj, "R")?;
            if !(jmin > m as f64 * EPS * jmax) {
                return Err(not_pd());
            }
            let llt = cholesky(rs.as_ref()).ok_or_else(not_pd)?;
            let rinv_bt = cholesky_solve(&llt, b.transpose());
            let mut g = mul(b.as_ref(), rinv_bt.as_ref());
            g.symmetrize();
            if !g.is_all_finite() {
                let b_max = b.as_slice().iter().fold(0.0f64, |m, x| m.max(x.abs()));
                return Err(LqrError::NumericalFailure(format!(
                    "G = B R^-1 B^T is not finite (overflow): largest |B| entry {b_max:e}, smallest diagonal entry of R {:e}",
                    (0..m).map(|i| rs[(i, i)]).fold(f64::INFINITY, f64::min)
                )));
            }
            (g, Some(llt))
        };
        let (qmin, qmax) = extreme_eigenvalues(&qs, "Q")?;
        let qbig = qmin.abs().max(qmax.abs());
        if qmin < -100.0 * n as f64 * EPS * qbig {
            return Err(LqrError::QNotPositiveSemidefinite {
                min_eigenvalue: qmin,
                max_eigenvalue: qmax,
            });
        }
        Ok(Self {
            n,
            a_norm: a.norm_fro(),
            q_norm: qs.norm_fro(),
            a,
            b,
            q: qs,
            g,
            llt,
        })
    }

    fn riccati(&self) -> Riccati<'_> {
        Riccati {
            a: &self.a,
            b: &self.b,
            q: &self.q,
            llt: self.llt.as_ref(),
            rho: 1.0,
        }
    }
}

/// A CARE in some coordinates, with G = ρBR⁻¹Bᵀ used only in factored form: the
/// residual and the closed loop are computed from B and the Cholesky factor of R, never
/// from G, so a nearly uncontrollable direction (a tiny singular value of B, squared in
/// G) keeps its digits.
struct Riccati<'a> {
    a: &'a Dense,
    b: &'a Dense,
    q: &'a Dense,
    /// Lower Cholesky factor of R (`None` when m = 0).
    llt: Option<&'a Dense>,
    rho: f64,
}

/// The residual at some P.
struct Eval {
    /// Res = AᵀP + PA + Q − PGP (symmetrised).
    res: Dense,
    res_norm: f64,
    /// ‖Q‖_F + 2‖A‖_F‖P‖_F + ‖BᵀP‖_F‖K‖_F: the size of the terms as they are
    /// computed; rounding errors in Res are about ε_mach times this.
    scale: f64,
    /// K = ρR⁻¹BᵀP, so that GP = BK.
    k: Dense,
    /// BᵀP.
    v: Dense,
}

impl Eval {
    /// The evaluation with its residual norm (a non-finite norm counts as infinite).
    fn new(res: Dense, scale: f64, k: Dense, v: Dense) -> Self {
        let res_norm = res.norm_fro();
        let res_norm = if res_norm.is_finite() {
            res_norm
        } else {
            f64::INFINITY
        };
        Self {
            res,
            res_norm,
            scale,
            k,
            v,
        }
    }
}

impl Riccati<'_> {
    fn eval(&self, p: &Dense) -> Eval {
        let n = self.a.nrows();
        // faer's own product, so that K = R⁻¹BᵀP holds for faer's BᵀP (see `mul_faer`).
        let v = mul_faer(self.b.transpose(), p.as_ref());
        let k = match self.llt {
            Some(llt) => {
                let mut k = cholesky_solve(llt, v.as_ref());
                k.scale(self.rho);
                k
            }
            None => Dense::zeros(0, n),
        };
        let pgp = mul(v.transpose(), k.as_ref());
        let pa = mul(p.as_ref(), self.a.as_ref());
        let mut res = Dense::from_fn(n, n, |i, j| {
            (pa[(i, j)] + pa[(j, i)]) + (self.q[(i, j)] - pgp[(i, j)])
        });
        res.symmetrize();
        let scale = self.q.norm_fro()
            + 2.0 * self.a.norm_fro() * p.norm_fro()
            + v.norm_fro() * k.norm_fro();
        Eval::new(res, scale, k, v)
    }

    /// A − BK = A − GP.
    fn closed_loop(&self, k: &Dense) -> Dense {
        let bk = mul(self.b.as_ref(), k.as_ref());
        let n = self.a.nrows();
        Dense::from_fn(n, n, |i, j| self.a[(i, j)] - bk[(i, j)])
    }
}

/// ‖Res‖_F / scale, 0 for a zero residual.
fn normalized(res_norm: f64, scale: f64) -> f64 {
    if res_norm == 0.0 {
        0.0
    } else {
        res_norm / scale.max(f64::MIN_POSITIVE)
    }
}

/// ‖Ω⁻¹(I)‖_F·(‖Res‖_F + ε·scale)/‖P‖_F with Ω(X) = FᵀX + XF, F = A − GP: a first-order
/// estimate of the relative error of P (all quantities in one set of coordinates).
fn forward_error_estimate(f: &Dense, res_norm: f64, scale: f64, p_norm: f64) -> f64 {
    if p_norm == 0.0 {
        return 0.0;
    }
    let identity = Dense::identity(f.nrows());
    match lyapunov(f.as_ref(), identity.as_ref()) {
        Some(x) => {
            let est = x.norm_fro() * (res_norm + EPS * scale) / p_norm;
            if est.is_finite() { est } else { f64::INFINITY }
        }
        None => f64::INFINITY,
    }
}

// ---------------------------------------------------------------------------------------
// Balancing

/// The balanced problem (D⁻¹AD, ρD⁻¹GD⁻¹, DQD/ρ) with solution P̃ = DPD/ρ; its B is
/// D⁻¹B (and its R is R/ρ, kept as ρ and the factor of R).
struct Scaled {
    a: Dense,
    b: Dense,
    g: Dense,
    q: Dense,
    d: Vec<f64>,
    rho: f64,
}

impl Scaled {
    fn new(prob: &Problem, balance: bool) -> Self {
        let n = prob.n;
        let mut a = prob.a.clone();
        let mut g = prob.g.clone();
        let mut q = prob.q.clone();
        let mut d = vec![1.0; n];
        let mut rho = 1.0;
        if balance {
            symplectic_balance(&mut a, &mut g, &mut q, &mut d);
            let (qn, gn) = (q.norm_fro(), g.norm_fro());
            if qn > 0.0 && gn > 0.0 {
                rho = (0.5 * (qn / gn).log2()).round().clamp(-500.0, 500.0).exp2();
                for j in 0..n {
                    for i in 0..n {
                        q[(i, j)] /= rho;
                        g[(i, j)] *= rho;
                    }
                }
            }
        }
        let b = Dense::from_fn(n, prob.b.ncols(), |i, j| prob.b[(i, j)] / d[i]);
        Self { a, b, g, q, d, rho }
    }

    fn riccati<'s>(&'s self, prob: &'s Problem) -> Riccati<'s> {
        Riccati {
            a: &self.a,
            b: &self.b,
            q: &self.q,
            llt: prob.llt.as_ref(),
            rho: self.rho,
        }
    }

    fn spread(&self) -> f64 {
        let max = self.d.iter().copied().fold(0.0, f64::max);
        let min = self.d.iter().copied().fold(f64::INFINITY, f64::min);
        max / min
    }

    /// H = [[A, −G], [−Q, −Aᵀ]] of the balanced problem.
    fn hamiltonian(&self) -> Dense {
        let n = self.a.nrows();
        Dense::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => self.a[(i, j)],
            (true, false) => -self.g[(i, j - n)],
            (false, true) => -self.q[(i - n, j)],
            (false, false) => -self.a[(j - n, i - n)],
        })
    }

    /// The residual in original coordinates from the balanced one, without new products:
    /// Res = ρD⁻¹R̃esD⁻¹, K = K̃D⁻¹, BᵀP = ρB̃ᵀP̃D⁻¹. Since D and ρ are powers of two,
    /// every product computed in balanced coordinates is the exactly scaled product of
    /// the original ones, so this equals `prob.riccati().eval(p)` (barring under- or
    /// overflow).
    fn unscale_eval(&self, ev: &Eval, prob: &Problem, p: &Dense) -> Eval {
        let d = &self.d;
        let rho = self.rho;
        let res = Dense::from_fn(ev.res.nrows(), ev.res.ncols(), |i, j| {
            rho * (ev.res[(i, j)] / d[i]) / d[j]
        });
        let k = Dense::from_fn(ev.k.nrows(), ev.k.ncols(), |l, j| ev.k[(l, j)] / d[j]);
        let v = Dense::from_fn(ev.v.nrows(), ev.v.ncols(), |l, j| rho * ev.v[(l, j)] / d[j]);
        let scale = prob.q_norm + 2.0 * prob.a_norm * p.norm_fro() + v.norm_fro() * k.norm_fro();
        Eval::new(res, scale, k, v)
    }

    /// P = ρD⁻¹P̃D⁻¹ (exact: powers of two).
    fn unscale(&self, ps: &Dense) -> Dense {
        let n = ps.nrows();
        Dense::from_fn(n, n, |i, j| self.rho * (ps[(i, j)] / self.d[i]) / self.d[j])
    }
}

/// Symplectic balancing (in the spirit of Benner 2000): find D = diag(dᵢ), powers of two,
/// such that in diag(D, D⁻¹)⁻¹ H diag(D, D⁻¹) row i and column i have comparable
/// off-diagonal 1-norms. Row i of H holds row i of A and of G, column i holds column i
/// of A and of Q; rows/columns n+i mirror them, so one factor per i keeps the
/// Hamiltonian structure.
fn symplectic_balance(a: &mut Dense, g: &mut Dense, q: &mut Dense, d: &mut [f64]) {
    let n = a.nrows();
    for _sweep in 0..40 {
        let mut changed = false;
        for i in 0..n {
            let (mut c_lin, mut r_lin) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c_lin += a[(j, i)].abs() + q[(j, i)].abs();
                    r_lin += a[(i, j)].abs() + g[(i, j)].abs();
                }
            }
            let (c_sq, r_sq) = (q[(i, i)].abs(), g[(i, i)].abs());
            // Column weight grows with f (f for off-diagonals, f² for Q_ii), row weight
            // shrinks (1/f, 1/f² for G_ii).
            let col = |f: f64| f * c_lin + f * f * c_sq;
            let row = |f: f64| r_lin / f + r_sq / (f * f);
            if col(1.0) == 0.0 || row(1.0) == 0.0 {
                continue;
            }
            // f = 2^e, with |log2 dᵢ| kept below 400.
            let log_d = d[i].log2();
            let mut e = 0i32;
            while col(f64::from(e + 1).exp2()) < row(f64::from(e + 1).exp2())
                && log_d + f64::from(e) < 400.0
            {
                e += 1;
            }
            while col(f64::from(e - 1).exp2()) > row(f64::from(e - 1).exp2())
                && log_d + f64::from(e) > -400.0
            {
                e -= 1;
            }
            let f = f64::from(e).exp2();
            // Accept only a clear improvement (as LAPACK's gebal).
            if e == 0 || col(f) + row(f) >= 0.95 * (col(1.0) + row(1.0)) {
                continue;
            }
            changed = true;
            d[i] *= f;
            for j in 0..n {
                a[(j, i)] *= f;
                a[(i, j)] /= f;
                q[(j, i)] *= f;
                q[(i, j)] *= f;
                g[(j, i)] /= f;
                g[(i, j)] /= f;
            }
        }
        if !changed {
            break;
        }
    }
}

// ---------------------------------------------------------------------------------------
// Stable subspace

struct EigenCandidate {
    /// P̃ = U₂U₁⁻¹ (balanced coordinates), `None` if U₁ is singular.
    p: Option<Dense>,
    u1_condition: f64,
    basis_condition: f64,
    axis_distance: f64,
    axis_condition: f64,
}

/// The factor c of the resolvability test |Re λ| > c·u·‖H‖_F·cond(λ): the dimension 2n
/// of H, the usual size of the normwise backward error ‖E‖_F ≤ c·u·‖H‖_F of the
/// Hessenberg reduction and Francis QR iteration (the proven bounds grow faster but are
/// pessimistic).
fn axis_factor(n: usize) -> f64 {
    (2 * n) as f64
}

/// Wilkinson's condition number cond(λ) = ‖x‖‖y‖/|yᴴx| of eigenvalue `j` of the
/// Hamiltonian `evd` (x, y its right and left eigenvectors): to first order a
/// perturbation E of H moves λ by at most cond(λ)·‖E‖₂.
///
/// The left eigenvector comes from the Hamiltonian structure instead of a second
/// decomposition: JH is symmetric (J = [[0, I], [−I, 0]]), so Hw = μw gives
/// Hᵀ(Jw̄) = −μ̄(Jw̄), and y = Jw for the right eigenvector w of the mirror eigenvalue
/// μ = −λ̄; then |yᴴx| = |wᴴJx|. The mirror is the computed eigenvalue nearest to −λ̄
/// (other than λ); where that is a cluster (a multiple eigenvalue, several decoupled
/// copies of a mode), the member with the largest |wᴴJx|/‖w‖ is used, since only
/// eigenvectors of −λ̄ itself give a nonzero product. ∞ if the product vanishes (a
/// defective eigenvalue, or one on the axis whose mirror is itself).
fn eigenvalue_condition(evd: &RealEvd, j: usize, n: usize, hnorm: f64) -> f64 {
    let (re, im) = (evd.re(), evd.im());
    let dim = re.len();
    let dist = |k: usize| (re[k] + re[j]).abs() + (im[k] - im[j]).abs();
    let Some(nearest) = (0..dim)
        .filter(|&k| k != j)
        .map(dist)
        .min_by(|x, y| x.total_cmp(y))
    else {
        return f64::INFINITY;
    };
    let tol = nearest + UNIT_ROUNDOFF.sqrt() * hnorm;
    let (xr, xi) = evd.complex_vector(j);
    let x_norm = norm_fro(&xr).hypot(norm_fro(&xi));
    // (Jx)_l = x_{l+n} for l < n, −x_{l−n} otherwise.
    let jx = |v: &[f64], l: usize| if l < n { v[l + n] } else { -v[l - n] };
    let mut best = 0.0f64;
    for k in (0..dim).filter(|&k| k != j && dist(k) <= tol) {
        let (wr, wi) = evd.complex_vector(k);
        let w_norm = norm_fro(&wr).hypot(norm_fro(&wi));
        // wᴴ(Jx) = Σ (wr − i·wi)(jxr + i·jxi).
        let (mut sr, mut si) = (0.0, 0.0);
        for l in 0..dim {
            let (ar, ai) = (jx(&xr, l), jx(&xi, l));
            sr += wr[l] * ar + wi[l] * ai;
            si += wr[l] * ai - wi[l] * ar;
        }
        let c = sr.hypot(si) / w_norm;
        if c > best {
            best = c;
        }
    }
    let cond = x_norm / best;
    if cond.is_nan() { f64::INFINITY } else { cond }
}

/// Eigen-decomposition of the balanced Hamiltonian ([`RealEvd`]), the imaginary-axis
/// test, and P̃ = U₂U₁⁻¹ from an orthonormal basis [U₁; U₂] of the stable eigenvectors.
///
/// The axis test (docs/model.md §5.4): every eigenvalue with |Re λ| ≤ ε‖H‖_F (ε =
/// [`CareOptions::axis_tolerance`], a screening level) must be resolvable,
/// |Re λ| > c·u·‖H‖_F·cond(λ) with c = 2n ([`axis_factor`]), u the unit roundoff and
/// cond(λ) from [`eigenvalue_condition`]: the computed λ is exact for some H + E with
/// ‖E‖_F ≈ c·u·‖H‖_F, which moves it by up to c·u·‖H‖_F·cond(λ), so a smaller real part
/// has no trustworthy sign. Eigenvalues beyond the screening level are taken as
/// resolvable (that would need cond(λ) > ε/(c·u)); the residual and closed-loop checks
/// of the result stand behind both.
fn hamiltonian_eigen(
    h: &Dense,
    n: usize,
    hnorm: f64,
    opts: &CareOptions,
) -> Result<EigenCandidate, LqrError> {
    let dim = 2 * n;
    let evd = RealEvd::new(h).ok_or_else(|| {
        LqrError::NumericalFailure(
            "the eigenvalue iteration did not converge on the Hamiltonian".into(),
        )
    })?;
    let (s_re, s_im) = (evd.re(), evd.im());

    // Imaginary-axis test.
    let mut closest = 0;
    for j in 0..dim {
        if s_re[j].abs() < s_re[closest].abs() {
            closest = j;
        }
    }
    let axis_distance = if hnorm > 0.0 {
        s_re[closest].abs() / hnorm
    } else {
        0.0
    };
    let axis_condition = eigenvalue_condition(&evd, closest, n, hnorm);
    let screen = opts.axis_tolerance * hnorm;
    for j in 0..dim {
        if s_re[j].abs() > screen {
            continue;
        }
        let condition = if j == closest {
            axis_condition
        } else {
            eigenvalue_condition(&evd, j, n, hnorm)
        };
        let threshold = axis_factor(n) * UNIT_ROUNDOFF * hnorm * condition;
        if !(s_re[j].abs() > threshold) {
            return Err(LqrError::EigenvalueOnImaginaryAxis {
                re: s_re[j],
                im: s_im[j],
                threshold,
                condition,
            });
        }
    }

    // Real basis of the stable eigenvectors: real eigenvectors, and the real and
    // imaginary parts (columns j, j+1 of the packed output) of complex pairs.
    let mut cols = Vec::with_capacity(n);
    let mut j = 0;
    while j < dim {
        let pair = s_im[j] != 0.0 && j + 1 < dim;
        if s_re[j] < 0.0 {
            cols.push(j);
            if pair {
                cols.push(j + 1);
            }
        }
        j += if pair { 2 } else { 1 };
    }
    if cols.len() != n {
        return Err(LqrError::NumericalFailure(format!(
            "the Hamiltonian has {} eigenvalues with negative real part, expected {n} (its eigenvalues are too sensitive to rounding)",
            cols.len()
        )));
    }
    let mut v = evd.vectors(&cols);
    for k in 0..n {
        let nrm = norm_fro(v.col(k));
        if nrm > 0.0 {
            for i in 0..dim {
                v[(i, k)] /= nrm;
            }
        }
    }
    let (basis, rdiag) = thin_qr(v.as_ref());
    let rmax = rdiag.iter().copied().fold(0.0, f64::max);
    let rmin = rdiag.iter().copied().fold(f64::INFINITY, f64::min);
    let basis_condition = if rmin > 0.0 {
        rmax / rmin
    } else {
        f64::INFINITY
    };
    let u1 = basis.subrows(0, n);
    let u2 = basis.subrows(n, n);
    let u1_inv = inverse(u1);
    let u1_condition = if u1_inv.is_all_finite() {
        norm_1(u1) * norm_1(u1_inv.as_ref())
    } else {
        f64::INFINITY
    };
    let p = if u1_condition <= opts.max_u1_condition {
        let mut p = mul(u2, u1_inv.as_ref());
        p.symmetrize();
        p.is_all_finite().then_some(p)
    } else {
        None
    };
    Ok(EigenCandidate {
        p,
        u1_condition,
        basis_condition,
        axis_distance,
        axis_condition,
    })
}

/// P̃ from the sign function W = sign(H): least-squares solution of
/// [W₁₂; W₂₂ + I] P = −[W₁₁ + I; W₂₁].
fn sign_candidate(h: &Dense, n: usize) -> Option<Dense> {
    let w = matrix_sign(h)?;
    let delta = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
    let lhs = Dense::from_fn(2 * n, n, |i, j| w[(i, n + j)] + delta(i, n + j));
    let rhs = Dense::from_fn(2 * n, n, |i, j| -(w[(i, j)] + delta(i, j)));
    let mut p = linalg::lstsq(&lhs, &rhs);
    p.symmetrize();
    p.is_all_finite().then_some(p)
}

// ---------------------------------------------------------------------------------------
// Newton–Kleinman refinement

/// A candidate P in both coordinate systems, with its residuals and merit.
struct State {
    /// P̃ (balanced coordinates).
    ps: Dense,
    ev_s: Eval,
    /// P (original coordinates).
    p: Dense,
    ev_o: Eval,
    /// max of the normalised residuals in both coordinates (NaN mapped to ∞).
    merit: f64,
}

impl State {
    /// The state at P̃ = `ps`.
    fn new(s: &Scaled, prob: &Problem, ps: Dense) -> Self {
        let ev_s = s.riccati(prob).eval(&ps);
        let p = s.unscale(&ps);
        let ev_o = s.unscale_eval(&ev_s, prob, &p);
        let m = normalized(ev_s.res_norm, ev_s.scale).max(normalized(ev_o.res_norm, ev_o.scale));
        Self {
            ps,
            ev_s,
            p,
            ev_o,
            merit: if m.is_nan() { f64::INFINITY } else { m },
        }
    }

    /// ‖Res‖_F / max(1, ‖P‖_F) in original coordinates.
    fn relative_residual(&self) -> f64 {
        let v = self.ev_o.res_norm / self.p.norm_fro().max(1.0);
        if v.is_finite() { v } else { f64::INFINITY }
    }
}

/// Merit below which an accepted Newton step that gains less than a factor 2 ends the
/// refinement (4ε_mach: a normalised residual below 1e-15).
const STAGNATION_LEVEL: f64 = 4.0 * EPS;

/// Newton–Kleinman on the balanced problem: solve FᵀΔ + ΔF = −Res(P) with F = A − GP,
/// P ← P + tΔ (t = 1, or the Benner–Byers exact line search if the full step does not
/// help). The merit of a P is the larger of its normalised residuals in the balanced and
/// in the original coordinates (the latter is what is reported, the former weighs all
/// entries of a badly scaled problem fairly); a step is accepted only if the merit falls.
/// Stops at the rounding level (merit ≤ ε_mach, or an accepted step that gained less than
/// a factor 2 below [`STAGNATION_LEVEL`]), at the first rejected step, or after
/// `max_steps`. The Lyapunov equation is solved in balanced coordinates, or in original
/// ones if that is refused ([`original_newton_step`]). Returns the final state and the
/// numbers of accepted and rejected steps.
fn refine(s: &Scaled, prob: &Problem, start: State, max_steps: usize) -> (State, usize, usize) {
    let r = s.riccati(prob);
    let mut cur = start;
    let (mut accepted, mut rejected) = (0, 0);
    for _ in 0..max_steps {
        // Rounding level: further steps cannot lower the residual meaningfully.
        if !(cur.merit > EPS) {
            break;
        }
        let f = r.closed_loop(&cur.ev_s.k);
        let Some(dp) = lyapunov(f.as_ref(), cur.ev_s.res.as_ref())
            .or_else(|| original_newton_step(s, prob, &cur))
        else {
            rejected += 1;
            break;
        };
        let try_step = |t: f64| {
            let p = &cur.ps;
            let mut cand = Dense::from_fn(p.nrows(), p.ncols(), |i, j| p[(i, j)] + t * dp[(i, j)]);
            cand.symmetrize();
            State::new(s, prob, cand)
        };
        let mut cand = try_step(1.0);
        if !(cand.merit < cur.merit) {
            // Exact line search: Res(P + tΔ) ≈ (1 − t)Res(P) − t²ΔGΔ.
            let dk = r.eval(&dp).k;
            let v = mul(mul(r.b.transpose(), dp.as_ref()).transpose(), dk.as_ref());
            let t = line_search(&cur.ev_s.res, &v);
            if (t - 1.0).abs() > 1e-3 && t > 0.0 {
                cand = try_step(t);
            }
        }
        if cand.merit < cur.merit {
            // At the rounding level the merit only fluctuates: a step that gains less than
            // a factor 2 there will not be followed by a useful one (each costs a
            // Lyapunov solve, O(n³) with a large constant for n > 8).
            let stagnated = cand.merit > 0.5 * cur.merit && cand.merit <= STAGNATION_LEVEL;
            cur = cand;
            accepted += 1;
            if stagnated {
                break;
            }
        } else {
            rejected += 1;
            break;
        }
    }
    (cur, accepted, rejected)
}

/// The Newton step solved in original coordinates, FᵀΔ + ΔF = −Res(P) with F = A − BK,
/// and returned in balanced ones (Δ̃ = DΔD/ρ, exact). Used when the balanced Lyapunov
/// equation is refused: the balancing equalises the Hamiltonian, not the closed loop, and
/// a state it cannot weigh (one with no coupling in its row, e.g. an uncontrollable mode)
/// keeps dᵢ = 1 while the others move by orders of magnitude, which can leave F̃ far worse
/// scaled than F (Kronecker pivots spread beyond 1/ε).
fn original_newton_step(s: &Scaled, prob: &Problem, cur: &State) -> Option<Dense> {
    if s.d.iter().all(|&d| d == 1.0) && s.rho == 1.0 {
        return None;
    }
    let f = prob.riccati().closed_loop(&cur.ev_o.k);
    let dp = lyapunov(f.as_ref(), cur.ev_o.res.as_ref())?;
    let n = dp.nrows();
    Some(Dense::from_fn(n, n, |i, j| {
        s.d[i] * dp[(i, j)] * s.d[j] / s.rho
    }))
}

/// argmin over t ∈ (0, 2] of ‖(1 − t)R − t²V‖_F² (a quartic), by a grid search.
fn line_search(r: &Dense, v: &Dense) -> f64 {
    let dot = |x: &Dense, y: &Dense| -> f64 {
        x.as_slice()
            .iter()
            .zip(y.as_slice())
            .map(|(a, b)| a * b)
            .sum()
    };
    let alpha = dot(r, r);
    let beta = dot(v, v);
    let gamma = dot(r, v);
    let f = |t: f64| {
        let s = 1.0 - t;
        alpha * s * s - 2.0 * gamma * s * t * t + beta * t.powi(4)
    };
    let mut best = (1.0, f(1.0));
    for k in 1..=400 {
        let t = k as f64 / 200.0;
        let ft = f(t);
        if ft < best.1 {
            best = (t, ft);
        }
    }
    best.0
}

// ---------------------------------------------------------------------------------------
// Final checks

/// Final checks of P (original coordinates, `ev` its residual): finite, normalised
/// residual within tolerance, A − BK stable; then K, the closed-loop eigenvalues and
/// (if asked) the forward error estimate computed by `estimate` from A − BK.
fn assess(
    prob: &Problem,
    p: Dense,
    ev: Eval,
    mut diag: CareDiagnostics,
    opts: &CareOptions,
    estimate: &dyn Fn(&Dense) -> f64,
) -> Result<CareSolution, LqrError> {
    if !p.is_all_finite() {
        return Err(LqrError::NumericalFailure(
            "the computed P is not finite".into(),
        ));
    }
    let residual = ev.res_norm / p.norm_fro().max(1.0);
    let normalized = normalized(ev.res_norm, ev.scale);
    if !(normalized <= opts.residual_tolerance) {
        return Err(LqrError::ResidualCheckFailed {
            normalized_residual: normalized,
            residual,
            tolerance: opts.residual_tolerance,
        });
    }
    let k = ev.k;
    let f = prob.riccati().closed_loop(&k);
    if !k.is_all_finite() || !f.is_all_finite() {
        return Err(LqrError::NumericalFailure(
            "the gain K is not finite".into(),
        ));
    }
    let mut eigenvalues = eigenvalues(&f).ok_or_else(|| {
        LqrError::NumericalFailure("the eigenvalue iteration did not converge on A - BK".into())
    })?;
    eigenvalues.sort_by(|x, y| x[0].total_cmp(&y[0]).then(x[1].total_cmp(&y[1])));
    let rightmost = eigenvalues
        .iter()
        .copied()
        .max_by(|x, y| x[0].total_cmp(&y[0]))
        .unwrap_or([f64::NEG_INFINITY, 0.0]);
    if !(rightmost[0] < 0.0) {
        return Err(LqrError::UnstableClosedLoop {
            re: rightmost[0],
            im: rightmost[1],
        });
    }
    diag.normalized_residual = normalized;
    diag.stability_margin = -rightmost[0];
    if opts.estimate_error {
        diag.forward_error_estimate = estimate(&f);
    }
    Ok(CareSolution {
        p: p.to_mat(),
        k: k.to_mat(),
        residual,
        closed_loop_eigenvalues: eigenvalues,
        diagnostics: diag,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The original-coordinate residual derived from the balanced one equals the one
    /// computed directly (the scaling is by powers of two).
    #[test]
    fn unscaled_residual_matches_direct_evaluation() {
        let n = 4;
        let t = [1e-3, 1.0, 1e2, 1e5];
        let a = Mat::from_fn(n, n, |i, j| ((i * 5 + j * 3) % 7) as f64 / 7.0 - 0.4);
        let a = Mat::from_fn(n, n, |i, j| a[(i, j)] * t[j] / t[i]);
        let b = Mat::from_fn(n, 2, |i, j| ((i + 2 * j) % 3) as f64 / t[i]);
        let q = Mat::from_fn(n, n, |i, j| if i == j { t[i] * t[i] } else { 0.0 });
        let r = Mat::<f64>::identity(2, 2);
        let opts = CareOptions::default();
        let prob = Problem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), &opts).unwrap();
        let scaled = Scaled::new(&prob, true);
        assert!(scaled.spread() > 1.0);
        let ps = Dense::from_fn(n, n, |i, j| 1.0 / (1.0 + i as f64 + j as f64));
        let state = State::new(&scaled, &prob, ps);
        let direct = prob.riccati().eval(&state.p);
        assert!((state.ev_o.res_norm - direct.res_norm).abs() <= 1e-15 * direct.res_norm);
        assert!((state.ev_o.scale - direct.scale).abs() <= 1e-15 * direct.scale);
        let (k, kd) = (&state.ev_o.k, &direct.k);
        let dk = Dense::from_fn(k.nrows(), k.ncols(), |i, j| k[(i, j)] - kd[(i, j)]);
        assert!(dk.norm_fro() <= 1e-15 * kd.norm_fro());
    }

    /// The condition number of every eigenvalue from the mirror eigenvector (the
    /// Hamiltonian structure) against the textbook ‖x‖‖y‖/|yᴴx| with y from a
    /// decomposition of Hᵀ, on 2×2 and 8×8 Hamiltonians (real and complex eigenvalues);
    /// and the packing of `complex_vector`: Hx = λx.
    #[test]
    fn eigenvalue_condition_matches_left_eigenvectors() {
        fn hamiltonian(a: &Dense, g: &Dense, q: &Dense) -> Dense {
            let n = a.nrows();
            Dense::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
                (true, true) => a[(i, j)],
                (true, false) => -g[(i, j - n)],
                (false, true) => -q[(i - n, j)],
                (false, false) => -a[(j - n, i - n)],
            })
        }
        fn check(h: &Dense) -> bool {
            let dim = h.nrows();
            let evd = RealEvd::new(h).unwrap();
            let ht = Dense::from_fn(dim, dim, |i, j| h[(j, i)]);
            let evt = RealEvd::new(&ht).unwrap();
            let mut complex_seen = false;
            for j in 0..dim {
                let (lr, li) = (evd.re()[j], evd.im()[j]);
                complex_seen |= li != 0.0;
                let (xr, xi) = evd.complex_vector(j);
                let col = |v: &[f64]| Dense::from_col_major(dim, 1, v.to_vec());
                let (hxr, hxi) = (
                    mul(h.as_ref(), col(&xr).as_ref()),
                    mul(h.as_ref(), col(&xi).as_ref()),
                );
                let mut err = 0.0f64;
                for l in 0..dim {
                    err = err.max((hxr[(l, 0)] - (lr * xr[l] - li * xi[l])).abs());
                    err = err.max((hxi[(l, 0)] - (lr * xi[l] + li * xr[l])).abs());
                }
                assert!(err < 1e-12 * h.norm_fro(), "H x != λ x: {err:e}");
                // z: the eigenvector of Hᵀ for λ, so y = z̄ is the left eigenvector of H
                // and yᴴx = zᵀx (no conjugation).
                let dist = |u: usize| (evt.re()[u] - lr).abs() + (evt.im()[u] - li).abs();
                let k = (0..dim)
                    .min_by(|&u, &v| dist(u).total_cmp(&dist(v)))
                    .unwrap();
                let (zr, zi) = evt.complex_vector(k);
                let (mut sr, mut si) = (0.0, 0.0);
                for l in 0..dim {
                    sr += zr[l] * xr[l] - zi[l] * xi[l];
                    si += zr[l] * xi[l] + zi[l] * xr[l];
                }
                let nx = norm_fro(&xr).hypot(norm_fro(&xi));
                let nz = norm_fro(&zr).hypot(norm_fro(&zi));
                let want = nx * nz / sr.hypot(si);
                let got = eigenvalue_condition(&evd, j, dim / 2, h.norm_fro());
                assert!((got - want).abs() < 1e-9 * want, "j={j}: {got} vs {want}");
            }
            complex_seen
        }
        for (a, g, q) in [(1.0, 1.0, 1.0), (0.3, 2.0, 0.01), (-2.0, 1e-3, 5.0)] {
            let one = |x: f64| Dense::from_fn(1, 1, |_, _| x);
            check(&hamiltonian(&one(a), &one(g), &one(q)));
        }
        // n = 4: the small Schur kernel; n = 9: faer's evd_real.
        for n in [4, 9] {
            let mut s = 7u64 + n as u64;
            let mut rnd = || {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
            };
            let a = Dense::from_fn(n, n, |_, _| rnd());
            let c = Dense::from_fn(n, n, |_, _| rnd());
            let bm = Dense::from_fn(n, 1, |_, _| rnd());
            let g = mul(bm.as_ref(), bm.transpose());
            let q = mul(c.transpose(), c.as_ref());
            assert!(
                check(&hamiltonian(&a, &g, &q)),
                "n={n}: no complex eigenvalue tested"
            );
        }
    }
}

//! Linearisation of ẋ = f(x, u) about an operating point (x₀, u₀): A = ∂f/∂x, B = ∂f/∂u.

use faer::{Mat, MatMut};

use crate::LqrError;

/// A continuous-time system ẋ = f(x, u) with `state_dim()` states and `input_dim()`
/// inputs.
///
/// Implement it for your own model, or wrap a closure with [`FnDynamics`].
pub trait Dynamics {
    /// Number of states n (length of x and ẋ).
    fn state_dim(&self) -> usize;

    /// Number of inputs m (length of u).
    fn input_dim(&self) -> usize;

    /// Writes ẋ = f(x, u) into `xdot` (length n). `x` has length n and `u` length m.
    fn derivative(&self, x: &[f64], u: &[f64], xdot: &mut [f64]);

    /// Optional exact Jacobians: writes ∂f/∂x (n×n) into `a` and ∂f/∂u (n×m) into `b`
    /// and returns `true`. The default returns `false` ("not available"), which makes
    /// [`DifferenceScheme::Exact`] fail with [`LqrError::ExactJacobianUnavailable`].
    fn jacobian(&self, x: &[f64], u: &[f64], a: MatMut<'_, f64>, b: MatMut<'_, f64>) -> bool {
        let _ = (x, u, a, b);
        false
    }
}

/// Adapter that turns a closure `f(x, u, xdot)` into a [`Dynamics`].
///
/// ```
/// use vinsect_lqr::{FnDynamics, LinearizeOptions, linearize};
/// // ẋ = -x + u
/// let sys = FnDynamics::new(1, 1, |x: &[f64], u: &[f64], xd: &mut [f64]| xd[0] = -x[0] + u[0]);
/// let lin = linearize(&sys, &[0.0], &[0.0], &LinearizeOptions::default()).unwrap();
/// assert!((lin.a[(0, 0)] + 1.0).abs() < 1e-9 && (lin.b[(0, 0)] - 1.0).abs() < 1e-9);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct FnDynamics<F> {
    state_dim: usize,
    input_dim: usize,
    f: F,
}

impl<F> FnDynamics<F>
where
    F: Fn(&[f64], &[f64], &mut [f64]),
{
    /// Wraps `f` as a system with `state_dim` states and `input_dim` inputs.
    pub fn new(state_dim: usize, input_dim: usize, f: F) -> Self {
        Self {
            state_dim,
            input_dim,
            f,
        }
    }
}

impl<F> Dynamics for FnDynamics<F>
where
    F: Fn(&[f64], &[f64], &mut [f64]),
{
    fn state_dim(&self) -> usize {
        self.state_dim
    }
    fn input_dim(&self) -> usize {
        self.input_dim
    }
    fn derivative(&self, x: &[f64], u: &[f64], xdot: &mut [f64]) {
        (self.f)(x, u, xdot);
    }
}

/// How the Jacobians are obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DifferenceScheme {
    /// Central differences (f(z + h e_j) − f(z − h e_j)) / 2h: truncation error
    /// O(h²·f‴), rounding error O(ε_mach·|f|/h). With h = 1e-6 both are about 1e-12
    /// to 1e-10 relative for smooth f of unit scale.
    Central,
    /// Richardson extrapolation of central differences with steps h, h/2, …,
    /// h/2^(levels−1) (Neville tableau, eliminating h², h⁴, …): truncation error
    /// O(h^(2·levels)). Meant as a reference in tests; use a larger step than for
    /// [`Central`](Self::Central) (e.g. 1e-3 to 1e-2 for smooth f), and never one that
    /// straddles a discontinuity of f. `levels` must be 1..=8 (1 = plain central).
    Richardson {
        /// Number of step sizes in the tableau.
        levels: usize,
    },
    /// Exact derivatives from [`Dynamics::jacobian`].
    Exact,
}

/// Options for [`linearize`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearizeOptions {
    /// Absolute step h, the same for every state and input coordinate (default 1e-6).
    ///
    /// The step actually used for coordinate j is (z_j + h) − z_j as rounded, so the
    /// representation error of z_j + h does not enter the quotient. For the insect,
    /// docs/model.md 5.2 asks for 1e-7 ≤ h ≤ 1e-5: larger steps straddle the tiny jumps of
    /// the wing force.
    pub step: f64,
    /// Which scheme to use (default [`DifferenceScheme::Central`]).
    pub scheme: DifferenceScheme,
}

impl Default for LinearizeOptions {
    fn default() -> Self {
        Self {
            step: 1e-6,
            scheme: DifferenceScheme::Central,
        }
    }
}

impl LinearizeOptions {
    /// Central differences with step `step`.
    pub fn central(step: f64) -> Self {
        Self {
            step,
            scheme: DifferenceScheme::Central,
        }
    }

    /// Richardson-extrapolated central differences starting at step `step`.
    pub fn richardson(step: f64, levels: usize) -> Self {
        Self {
            step,
            scheme: DifferenceScheme::Richardson { levels },
        }
    }

    /// Exact Jacobians from [`Dynamics::jacobian`].
    pub fn exact() -> Self {
        Self {
            step: 1e-6,
            scheme: DifferenceScheme::Exact,
        }
    }
}

/// The linear model Ẋ = A X + B U about an operating point.
#[derive(Clone, Debug)]
pub struct Linearization {
    /// ∂f/∂x at (x₀, u₀), n×n.
    pub a: Mat<f64>,
    /// ∂f/∂u at (x₀, u₀), n×m.
    pub b: Mat<f64>,
}

/// Linearises `sys` about (x₀, u₀): returns A = ∂f/∂x and B = ∂f/∂u.
///
/// Errors: wrong lengths of `x0`/`u0` ([`LqrError::DimensionMismatch`]), non-finite
/// `x0`/`u0` ([`LqrError::NonFinite`]), a step that is not finite and positive or
/// Richardson levels outside 1..=8 ([`LqrError::InvalidOption`]), a non-finite value
/// returned by the dynamics ([`LqrError::NonFiniteDerivative`], or
/// [`LqrError::NonFinite`] for an exact Jacobian), [`LqrError::ExactJacobianUnavailable`].
pub fn linearize(
    sys: &dyn Dynamics,
    x0: &[f64],
    u0: &[f64],
    opts: &LinearizeOptions,
) -> Result<Linearization, LqrError> {
    let n = sys.state_dim();
    let m = sys.input_dim();
    if x0.len() != n {
        return Err(LqrError::DimensionMismatch {
            matrix: "x0",
            detail: format!("x0 has length {} but the system has {n} states", x0.len()),
        });
    }
    if u0.len() != m {
        return Err(LqrError::DimensionMismatch {
            matrix: "u0",
            detail: format!("u0 has length {} but the system has {m} inputs", u0.len()),
        });
    }
    for (name, v) in [("x0", x0), ("u0", u0)] {
        if let Some((i, &value)) = v.iter().enumerate().find(|(_, z)| !z.is_finite()) {
            return Err(LqrError::NonFinite {
                matrix: name,
                row: i,
                col: 0,
                value,
            });
        }
    }
    if opts.scheme == DifferenceScheme::Exact {
        let mut a = Mat::<f64>::zeros(n, n);
        let mut b = Mat::<f64>::zeros(n, m);
        if !sys.jacobian(x0, u0, a.as_mut(), b.as_mut()) {
            return Err(LqrError::ExactJacobianUnavailable);
        }
        crate::care::check_finite("A", a.as_ref())?;
        crate::care::check_finite("B", b.as_ref())?;
        return Ok(Linearization { a, b });
    }
    let h = opts.step;
    if !(h.is_finite() && h > 0.0) {
        return Err(LqrError::InvalidOption(format!(
            "the difference step must be finite and positive, got {h:e}"
        )));
    }
    let levels = match opts.scheme {
        DifferenceScheme::Central => 1,
        DifferenceScheme::Richardson { levels } => {
            if !(1..=8).contains(&levels) {
                return Err(LqrError::InvalidOption(format!(
                    "Richardson levels must be 1..=8, got {levels}"
                )));
            }
            levels
        }
        DifferenceScheme::Exact => unreachable!("handled above"),
    };

    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = Mat::<f64>::zeros(n, m);
    let mut ev = Evaluator {
        sys,
        x: x0.to_vec(),
        u: u0.to_vec(),
        fp: vec![0.0; n],
        fm: vec![0.0; n],
    };
    // Neville tableau, one row per step size, for one column of the Jacobian.
    let mut tableau: Vec<Vec<f64>> = vec![vec![0.0; n]; levels];
    for j in 0..n + m {
        for (level, row) in tableau.iter_mut().enumerate() {
            let hl = h / f64::from(1u32 << level);
            let d = ev.central(j, n, hl)?;
            row.copy_from_slice(d);
        }
        // In-place Neville: after pass k, tableau[l] holds the k-times extrapolated value.
        for k in 1..levels {
            let factor = 4f64.powi(k as i32);
            for l in (k..levels).rev() {
                let (lower, upper) = tableau.split_at_mut(l);
                for (fine, coarse) in upper[0].iter_mut().zip(&lower[l - 1]) {
                    *fine += (*fine - coarse) / (factor - 1.0);
                }
            }
        }
        let best = &tableau[levels - 1];
        for (i, &v) in best.iter().enumerate() {
            if j < n {
                a[(i, j)] = v;
            } else {
                b[(i, j - n)] = v;
            }
        }
    }
    Ok(Linearization { a, b })
}

/// Scratch for evaluating central differences.
struct Evaluator<'s> {
    sys: &'s dyn Dynamics,
    x: Vec<f64>,
    u: Vec<f64>,
    fp: Vec<f64>,
    fm: Vec<f64>,
}

impl Evaluator<'_> {
    fn coord(&mut self, j: usize, n: usize) -> &mut f64 {
        if j < n {
            &mut self.x[j]
        } else {
            &mut self.u[j - n]
        }
    }

    /// Central difference in coordinate `j` of (x, u) (j < n: state, else input) with
    /// nominal step `h`; returns the difference quotient (stored in `self.fp`).
    fn central(&mut self, j: usize, n: usize, h: f64) -> Result<&[f64], LqrError> {
        let z = *self.coord(j, n);
        let (zp, zm) = (z + h, z - h);
        *self.coord(j, n) = zp;
        self.fp.fill(f64::NAN);
        self.sys.derivative(&self.x, &self.u, &mut self.fp);
        *self.coord(j, n) = zm;
        self.fm.fill(f64::NAN);
        self.sys.derivative(&self.x, &self.u, &mut self.fm);
        *self.coord(j, n) = z;
        for (f, sign) in [(&self.fp, "+"), (&self.fm, "-")] {
            if let Some((index, &value)) = f.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                let at = if j < n {
                    format!("x0 {sign} {h:e} e_{j}")
                } else {
                    format!("u0 {sign} {h:e} e_{}", j - n)
                };
                return Err(LqrError::NonFiniteDerivative { index, value, at });
            }
        }
        // The step as represented: (z + h) - (z - h), not 2h.
        let width = zp - zm;
        for (p, m) in self.fp.iter_mut().zip(&self.fm) {
            *p = (*p - m) / width;
        }
        Ok(&self.fp)
    }
}

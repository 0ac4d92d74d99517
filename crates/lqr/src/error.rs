//! The one error type of the crate.

use std::fmt;

use thiserror::Error;

/// A float in exponent form with at most six significant digits and no trailing zeros
/// (−0.0009999999999999454 shows as `-1e-3`), for readable messages.
struct Sig(f64);

impl fmt::Display for Sig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if !self.0.is_finite() {
            return write!(f, "{}", self.0);
        }
        let s = format!("{:.5e}", self.0);
        let (mant, exp) = s.split_once('e').unwrap_or((&s, "0"));
        let mant = if mant.contains('.') {
            mant.trim_end_matches('0').trim_end_matches('.')
        } else {
            mant
        };
        write!(f, "{mant}e{exp}")
    }
}

/// [`Sig`] with an explicit sign (for imaginary parts: `-1e0+2e0i`).
struct SigPlus(f64);

impl fmt::Display for SigPlus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0 >= 0.0 || self.0.is_nan() {
            write!(f, "+")?;
        }
        write!(f, "{}", Sig(self.0))
    }
}

/// Everything that can go wrong in linearisation and in the CARE solver.
///
/// Every message names the matrix (or input) that was wrong and says what was wrong with
/// it; messages have no trailing period. The solver never panics and never returns a
/// solution containing NaN: every failure is one of these variants.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LqrError {
    /// A matrix that must be square is not.
    #[error("{matrix} is not square: {rows}×{cols}")]
    NotSquare {
        /// Name of the matrix (`"A"`, `"Q"`, `"R"`, `"P"`).
        matrix: &'static str,
        /// Its row count.
        rows: usize,
        /// Its column count.
        cols: usize,
    },

    /// Two inputs have incompatible sizes (or a size is zero where it may not be).
    ///
    /// The message is complete, e.g. "A and B have different row counts: 3 vs 2".
    #[error("{detail}")]
    DimensionMismatch {
        /// Name of the input whose size is wrong given the others (`"A"`, `"B"`, `"Q"`,
        /// `"R"`, `"P"`, `"x0"`, `"u0"`; A sets n, B sets m).
        matrix: &'static str,
        /// What is wrong.
        detail: String,
    },

    /// An input matrix has a NaN or infinite entry.
    #[error("{matrix} has a non-finite entry {value} at ({row}, {col})")]
    NonFinite {
        /// Name of the matrix.
        matrix: &'static str,
        /// Row of the first non-finite entry (column-major search order).
        row: usize,
        /// Column of that entry.
        col: usize,
        /// The entry itself.
        value: f64,
    },

    /// Q, R (or a candidate P) is not symmetric within the tolerance
    /// [`CareOptions::symmetry_tolerance`](crate::CareOptions::symmetry_tolerance).
    #[error(
        "{} is not symmetric: max |{}[i,j] - {}[j,i]| = {} exceeds {} (relative to its largest entry)",
        .matrix, .matrix, .matrix, Sig(*.asymmetry), Sig(*.tolerance)
    )]
    NotSymmetric {
        /// Name of the matrix.
        matrix: &'static str,
        /// Largest |X\[i,j\] − X\[j,i\]| divided by the largest |X\[i,j\]|.
        asymmetry: f64,
        /// The tolerance it was compared with.
        tolerance: f64,
    },

    /// R is not (numerically) symmetric positive definite: a diagonal entry is not
    /// positive, or the Jacobi-scaled R (unit diagonal, so the test does not depend on
    /// the units of the inputs) has λ_min ≤ m·ε_mach·λ_max. The eigenvalues reported are
    /// those of R itself.
    #[error(
        "R is not symmetric positive definite: smallest eigenvalue {} (largest {})",
        Sig(*.min_eigenvalue), Sig(*.max_eigenvalue)
    )]
    RNotPositiveDefinite {
        /// Smallest eigenvalue of R.
        min_eigenvalue: f64,
        /// Largest eigenvalue of R.
        max_eigenvalue: f64,
    },

    /// Q is not symmetric positive semidefinite: its smallest eigenvalue is below
    /// `−100·n·ε_mach·max|λ|`.
    #[error(
        "Q is not symmetric positive semidefinite: smallest eigenvalue {} (largest {})",
        Sig(*.min_eigenvalue), Sig(*.max_eigenvalue)
    )]
    QNotPositiveSemidefinite {
        /// Smallest eigenvalue of Q.
        min_eigenvalue: f64,
        /// Largest eigenvalue of Q.
        max_eigenvalue: f64,
    },

    /// No stabilising solution can be trusted: the (balanced) Hamiltonian H has an
    /// eigenvalue λ whose real part cannot be told from zero at the accuracy it was
    /// computed to, |Re λ| ≤ c·u·‖H‖_F·cond(λ) (c = 2n, u = 2⁻⁵³ the unit roundoff,
    /// cond(λ) its condition number; docs/model.md §5.4): a mode on or too near the
    /// imaginary axis that B cannot reach or Q does not observe.
    #[error(
        "no stabilising solution: the Hamiltonian has the eigenvalue {}{}i whose real part cannot be told from zero: |Re| <= c*u*||H||_F*cond = {} (condition estimate {}; a mode on or too near the imaginary axis that B cannot reach or Q does not observe)",
        Sig(*.re), SigPlus(*.im), Sig(*.threshold), Sig(*.condition)
    )]
    EigenvalueOnImaginaryAxis {
        /// Real part of the offending eigenvalue (of the balanced Hamiltonian, in the
        /// units of A: 1/s for a time-continuous model in seconds).
        re: f64,
        /// Imaginary part.
        im: f64,
        /// c·u·‖H‖_F·cond(λ), the threshold |Re λ| did not exceed.
        threshold: f64,
        /// The condition estimate cond(λ) = ‖x‖‖y‖/|yᴴx| of the eigenvalue (x, y right and
        /// left eigenvectors; dimensionless, infinite for a defective eigenvalue).
        condition: f64,
    },

    /// The block U₁ of the stable invariant subspace [U₁; U₂] is singular to working
    /// precision, and the matrix-sign fallback found no acceptable solution either.
    /// Typical cause: an unstable mode of A that B cannot reach.
    #[error(
        "U1 is singular to working precision: condition estimate {} exceeds {} (is an unstable mode of A unreachable from B?)",
        Sig(*.condition), Sig(*.limit)
    )]
    SingularU1 {
        /// 1-norm condition estimate of U₁ (orthonormal basis; may be infinite).
        condition: f64,
        /// The limit [`CareOptions::max_u1_condition`](crate::CareOptions::max_u1_condition).
        limit: f64,
    },

    /// The (refined) solution still fails the residual check.
    #[error(
        "the solution P fails the residual check: normalised residual {} exceeds {} (relative residual {})",
        Sig(*.normalized_residual), Sig(*.tolerance), Sig(*.residual)
    )]
    ResidualCheckFailed {
        /// ‖Res‖_F / (‖Q‖_F + 2‖A‖_F‖P‖_F + ‖BᵀP‖_F‖K‖_F).
        normalized_residual: f64,
        /// ‖Res‖_F / max(1, ‖P‖_F).
        residual: f64,
        /// The tolerance [`CareOptions::residual_tolerance`](crate::CareOptions::residual_tolerance).
        tolerance: f64,
    },

    /// The closed loop A − BK has an eigenvalue with non-negative real part.
    #[error(
        "the closed loop A - BK is not stable: it has the eigenvalue {}{}i",
        Sig(*.re), SigPlus(*.im)
    )]
    UnstableClosedLoop {
        /// Real part of the rightmost closed-loop eigenvalue.
        re: f64,
        /// Its imaginary part.
        im: f64,
    },

    /// A numerical step failed: overflow while forming G = BR⁻¹Bᵀ, no convergence of an
    /// eigenvalue iteration, or a Hamiltonian whose eigenvalues are too sensitive for a
    /// consistent stable/unstable split.
    #[error("{0}")]
    NumericalFailure(String),

    /// An option is out of range (e.g. a non-positive difference step).
    #[error("invalid option: {0}")]
    InvalidOption(String),

    /// The dynamics function returned NaN or infinity during linearisation.
    #[error("the dynamics returned a non-finite derivative: xdot[{index}] = {value} at {at}")]
    NonFiniteDerivative {
        /// Component of ẋ that was not finite.
        index: usize,
        /// Its value.
        value: f64,
        /// Where it was evaluated, e.g. "x0 + 1e-6 e_2".
        at: String,
    },

    /// [`DifferenceScheme::Exact`](crate::DifferenceScheme::Exact) was requested but the
    /// system does not implement [`Dynamics::jacobian`](crate::Dynamics::jacobian).
    #[error(
        "the system has no exact Jacobian: implement Dynamics::jacobian or use a difference scheme"
    )]
    ExactJacobianUnavailable,
}

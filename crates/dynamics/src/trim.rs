//! Hover trim (docs/model.md §5.1): θ̄ = 0 and the smallest φ̄ in [φ_min, φ_max] with
//! 2H(v = 0, θ = 0, φ̄) = m g.

use nalgebra::Vector2;

use crate::{Input, Plant};

/// The hover equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoverTrim {
    /// Trim stroke angle θ̄ (rad); 0 by the symmetry of hover.
    pub theta: f64,
    /// Trim stroke amplitude φ̄ (rad).
    pub phi: f64,
    /// Lift residual 2H − m g (N) at the trim.
    pub lift_residual: f64,
    /// Horizontal force of both wings 2P (N) at the trim (zero up to rounding).
    pub horizontal_force: f64,
    /// Number of force evaluations the root finder used.
    pub evaluations: usize,
}

/// Why no hover trim was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrimError {
    /// Even the largest allowed amplitude does not lift the insect.
    #[error(
        "no hover trim: the largest allowed stroke amplitude phi = {phi_max_deg} deg lifts {lift_n:.6e} N \
         against a weight of {weight_n:.6e} N ({percent:.1} %)"
    )]
    TooLittleLift {
        /// The upper limit of φ (degrees).
        phi_max_deg: f64,
        /// The lift 2H (N) at that amplitude.
        lift_n: f64,
        /// The weight m g (N).
        weight_n: f64,
        /// Lift as a percentage of the weight.
        percent: f64,
    },
    /// Even the smallest allowed amplitude lifts more than the weight.
    #[error(
        "no hover trim: the smallest allowed stroke amplitude phi = {phi_min_deg} deg already lifts {lift_n:.6e} N, \
         more than the weight of {weight_n:.6e} N"
    )]
    TooMuchLift {
        /// The lower limit of φ (degrees).
        phi_min_deg: f64,
        /// The lift 2H (N) at that amplitude.
        lift_n: f64,
        /// The weight m g (N).
        weight_n: f64,
    },
    /// The limits do not form an interval.
    #[error("stroke amplitude limits must satisfy min < max, got [{min_deg}, {max_deg}] deg")]
    Limits {
        /// Lower limit (degrees).
        min_deg: f64,
        /// Upper limit (degrees).
        max_deg: f64,
    },
    /// The hover force is not vertical: the wing model is not mirror-symmetric.
    #[error("the hover force is not vertical: 2P = {horizontal_n:e} N exceeds 1e-9 m g")]
    NotVertical {
        /// 2P (N) at the trim.
        horizontal_n: f64,
    },
    /// The lift jumps across the weight: the bracket of 2H − m g closed on a discontinuity,
    /// not a root, so no amplitude balances the weight to 1e-9·m g (docs/model.md §5.1).
    #[error(
        "no hover trim: the lift 2H jumps across the weight at phi = {phi_deg:e} deg, from {below_n:e} N to \
         {above_n:e} N against a weight of {weight_n:e} N, so no amplitude balances it to 1e-9 m g"
    )]
    LiftJump {
        /// The amplitude φ (degrees) where the lift jumps.
        phi_deg: f64,
        /// The lift 2H (N) just below the jump.
        below_n: f64,
        /// The lift 2H (N) just above the jump.
        above_n: f64,
        /// The weight m g (N).
        weight_n: f64,
    },
    /// The force evaluation failed or returned a non-finite value.
    #[error("the lift at phi = {phi_deg} deg is not finite")]
    NonFinite {
        /// Amplitude (degrees) of the failed evaluation.
        phi_deg: f64,
    },
    /// A trim velocity that is not finite.
    #[error("the trim velocity ({vx_m_s}, {vy_m_s}) m/s is not finite")]
    InvalidVelocity {
        /// ū (m/s).
        vx_m_s: f64,
        /// w̄ (m/s).
        vy_m_s: f64,
    },
    /// The branch of trims continued from hover ends before the velocity (docs/model.md
    /// §9.1).
    #[error(
        "no trim at v = ({vx_m_s}, {vy_m_s}) m/s within the limits: the branch of trims continued from hover along the line from 0 to v ends at {max_speed_m_s:.6} m/s: {reason}"
    )]
    NoFlightTrim {
        /// ū (m/s).
        vx_m_s: f64,
        /// w̄ (m/s).
        vy_m_s: f64,
        /// The largest speed on the line at which the branch has a trim within the limits
        /// (m/s).
        max_speed_m_s: f64,
        /// Why the branch ends there.
        reason: String,
    },
    /// Newton's method from a warm start did not give a trim within the limits.
    #[error("no trim at v = ({vx_m_s}, {vy_m_s}) m/s from the warm start: {reason}")]
    WarmStartFailed {
        /// ū (m/s).
        vx_m_s: f64,
        /// w̄ (m/s).
        vy_m_s: f64,
        /// What went wrong.
        reason: String,
    },
}

/// Number of sub-intervals scanned for the first sign change of 2H − m g.
const SCAN: usize = 64;

/// Finds the hover trim of `plant` with φ limited to [`phi_min`, `phi_max`] (rad).
///
/// 2H − m g is scanned on 64 equal sub-intervals for its first sign change (the smallest
/// root, docs/model.md §5.1), then bisected until the bracket cannot shrink in floating point
/// (|error| far below 1e-12 rad). Bisection rather than Brent's method: the lift has
/// tiny jumps (docs/model.md §3.2), where superlinear methods lose their advantage, and the
/// bracket's end with the smaller residual is returned. A root that lies with another one
/// inside the same sub-interval of width (φ_max − φ_min)/64 is not resolved as separate.
///
/// Errors: [`TrimError::TooMuchLift`] or [`TrimError::TooLittleLift`] when 2H − m g does
/// not change sign in the limits; [`TrimError::LiftJump`] when it changes sign by a jump,
/// with no point where |2H − m g| < 1e-9·m g; [`TrimError::NotVertical`] when |2P| at the
/// trim is not below 1e-9·m g; [`TrimError::Limits`] for limits that are not an interval;
/// [`TrimError::NonFinite`] for a lift that is not finite.
pub fn hover_trim(plant: &dyn Plant, phi_min: f64, phi_max: f64) -> Result<HoverTrim, TrimError> {
    if !(phi_min.is_finite() && phi_max.is_finite() && phi_min < phi_max) {
        return Err(TrimError::Limits {
            min_deg: phi_min.to_degrees(),
            max_deg: phi_max.to_degrees(),
        });
    }
    let weight = plant.weight();
    let mut evaluations = 0;
    let mut excess = |phi: f64| -> Result<f64, TrimError> {
        evaluations += 1;
        let h = wing_force(plant, phi).map(|f| 2.0 * f.y - weight);
        if let Some(h) = h.filter(|h| h.is_finite()) {
            Ok(h)
        } else {
            Err(TrimError::NonFinite {
                phi_deg: phi.to_degrees(),
            })
        }
    };
    let g_min = excess(phi_min)?;
    if g_min == 0.0 {
        return finish(plant, phi_min, g_min, evaluations);
    }
    if g_min > 0.0 {
        return Err(TrimError::TooMuchLift {
            phi_min_deg: phi_min.to_degrees(),
            lift_n: g_min + weight,
            weight_n: weight,
        });
    }
    let mut bracket = None;
    let (mut lo, mut g_lo) = (phi_min, g_min);
    for k in 1..=SCAN {
        let hi = if k == SCAN {
            phi_max
        } else {
            phi_min + (phi_max - phi_min) * k as f64 / SCAN as f64
        };
        let g_hi = excess(hi)?;
        if g_hi >= 0.0 {
            bracket = Some((lo, g_lo, hi, g_hi));
            break;
        }
        (lo, g_lo) = (hi, g_hi);
    }
    let Some((mut lo, mut g_lo, mut hi, mut g_hi)) = bracket else {
        return Err(TrimError::TooLittleLift {
            phi_max_deg: phi_max.to_degrees(),
            lift_n: g_lo + weight,
            weight_n: weight,
            percent: 100.0 * (g_lo + weight) / weight,
        });
    };
    // Invariant: g_lo < 0 ≤ g_hi.
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let g = excess(mid)?;
        if g < 0.0 {
            (lo, g_lo) = (mid, g);
        } else {
            (hi, g_hi) = (mid, g);
        }
    }
    let (phi, g) = if g_lo.abs() < g_hi.abs() {
        (lo, g_lo)
    } else {
        (hi, g_hi)
    };
    // The bracket cannot shrink further: if neither end balances the weight to 1e-9·m g
    // (the flight trim's tolerance, §9.1), it closed on a jump of the lift, not on a root.
    if g.abs() >= 1e-9 * weight {
        return Err(TrimError::LiftJump {
            phi_deg: phi.to_degrees(),
            below_n: g_lo + weight,
            above_n: g_hi + weight,
            weight_n: weight,
        });
    }
    finish(plant, phi, g, evaluations)
}

/// The cycle-averaged force of one wing F_wing (N) at rest, θ = 0 and amplitude `phi`
/// (rad); `None` where the plant cannot resolve it.
fn wing_force(plant: &dyn Plant, phi: f64) -> Option<Vector2<f64>> {
    let input = Input { theta: 0.0, phi };
    plant
        .forces(Vector2::zeros(), &input)
        .ok()
        .map(|f| f.wing_quasi_steady)
}

fn finish(
    plant: &dyn Plant,
    phi: f64,
    residual: f64,
    evaluations: usize,
) -> Result<HoverTrim, TrimError> {
    let horizontal = wing_force(plant, phi).map_or(f64::NAN, |f| 2.0 * f.x);
    if horizontal.is_nan() || horizontal.abs() >= 1e-9 * plant.weight() {
        return Err(TrimError::NotVertical {
            horizontal_n: horizontal,
        });
    }
    Ok(HoverTrim {
        theta: 0.0,
        phi,
        lift_residual: residual,
        horizontal_force: horizontal,
        evaluations,
    })
}

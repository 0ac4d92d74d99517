//! One wing beat resolved (docs/model.md §3, §9.2): the instantaneous force of one wing
//! over a beat at the N_τ midpoint instants of the averaging, and optionally at a finer
//! resampling; what `vinsect wingbeat` prints. The mean over the midpoint instants is the
//! cycle-averaged force of `vinsect forces` at the same condition (to rounding), so the
//! trace and the average cannot disagree.
//!
//! Every sample is taken with zero body acceleration, as `vinsect forces` is: the
//! added-mass force is its flapping and feathering part.

use nalgebra::Vector2;
use serde::Serialize;
use serde_json::{Value, json};
use vinsect_bem::InstantDetail;
use vinsect_kinematics::WingKinematics;

use crate::config::{CoefficientsKind, Config};
use crate::{ConfigError, ScenarioError, build};

/// The exact header of a wing-beat trace as CSV (`vinsect wingbeat --csv`,
/// `wingbeat.csv`).
pub const WINGBEAT_HEADER: &str =
    "tau_over_period,phi_w_deg,alpha_deg,alpha_effective_deg,p_n,h_n,p_added_mass_n,h_added_mass_n";

/// What the trace assumes of the body's acceleration (the `body_acceleration` key of
/// `vinsect wingbeat --json`).
pub const BODY_ACCELERATION: &str =
    "zero (the added-mass force is its flapping and feathering part)";

/// One instant of the trace (per wing; N and degrees; world frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TraceSample {
    /// τ/T.
    pub tau_over_period: f64,
    /// Flapping angle φ_w (degrees).
    pub phi_w_deg: f64,
    /// The paper's angle of attack α = α' + 90° (eq. 2; degrees).
    pub alpha_deg: f64,
    /// Effective angle of attack α_e of §3.2, the dynamic-pressure-weighted mean over the
    /// strips (degrees; NaN, null in JSON, when no strip moves).
    pub alpha_effective_deg: f64,
    /// Horizontal force P (N), lift + drag + added mass.
    pub p_n: f64,
    /// Vertical force H (N), lift + drag + added mass.
    pub h_n: f64,
    /// Horizontal added-mass force (N).
    pub p_added_mass_n: f64,
    /// Vertical added-mass force (N).
    pub h_added_mass_n: f64,
}

/// The dynamic-pressure part of one instant split into lift and drag (N, world frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LiftDrag {
    /// Horizontal lift (N).
    pub p_lift_n: f64,
    /// Vertical lift (N).
    pub h_lift_n: f64,
    /// Horizontal drag (N).
    pub p_drag_n: f64,
    /// Vertical drag (N).
    pub h_drag_n: f64,
}

/// One wing beat at a flight condition.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Stroke angle θ (degrees).
    pub theta_deg: f64,
    /// Stroke amplitude φ (degrees).
    pub phi_deg: f64,
    /// Body velocity (m/s, world frame).
    pub velocity: Vector2<f64>,
    /// Wing-beat period T (s).
    pub period_s: f64,
    /// The samples at the N_τ midpoints τ_j = (j + ½)T/N_τ of the averaging.
    pub samples: Vec<TraceSample>,
    /// Their lift and drag.
    pub lift_drag: Vec<LiftDrag>,
    /// Mean P over the midpoint samples (N): the cycle-averaged force.
    pub mean_p_n: f64,
    /// Mean H over the midpoint samples (N).
    pub mean_h_n: f64,
    /// With a resampling: the samples at the N midpoints (i + ½)T/N, and their lift and
    /// drag.
    pub resampled: Option<(Vec<TraceSample>, Vec<LiftDrag>)>,
    /// The stroke reversals (φ̇_w = 0) as τ/T, in order.
    pub reversals: Vec<f64>,
}

fn sample(d: &InstantDetail, period: f64) -> (TraceSample, LiftDrag) {
    let f = d.total();
    (
        TraceSample {
            tau_over_period: d.tau / period,
            phi_w_deg: d.flap.to_degrees(),
            alpha_deg: (d.feather + std::f64::consts::FRAC_PI_2).to_degrees(),
            alpha_effective_deg: d.alpha_effective.to_degrees(),
            p_n: f.x,
            h_n: f.y,
            p_added_mass_n: d.added_mass.x,
            h_added_mass_n: d.added_mass.y,
        },
        LiftDrag {
            p_lift_n: d.lift.x,
            h_lift_n: d.lift.y,
            p_drag_n: d.drag.x,
            h_drag_n: d.drag.y,
        },
    )
}

/// The wing-beat trace of `config`'s wing at stroke angle `theta_deg`, amplitude
/// `phi_deg` (degrees) and body velocity `velocity` (m/s), with `resample` extra samples
/// if given (at least 1).
pub fn trace(
    config: &Config,
    theta_deg: f64,
    phi_deg: f64,
    velocity: Vector2<f64>,
    resample: Option<usize>,
) -> Result<Trace, ScenarioError> {
    config.validate()?;
    if resample == Some(0) {
        return Err(ConfigError::invalid("samples", 0, "a whole number of samples >= 1").into());
    }
    let kinematics = build::kinematics(config)?;
    let period = kinematics.period();
    let (theta, phi) = (theta_deg.to_radians(), phi_deg.to_radians());
    // The model of `vinsect forces`: the paper's coefficients through the model the
    // flight uses, any other `aero.coefficients` through the configured ones.
    type Detail = Box<dyn Fn(f64) -> Option<InstantDetail>>;
    let (detail, midpoints): (Detail, Vec<f64>) = if config.aero.coefficients
        == CoefficientsKind::Dickinson
    {
        let model = build::blade_element(config)?;
        let midpoints = model.table().rows().iter().map(|r| r.tau).collect();
        let detail = move |tau| model.instant_detail(velocity, theta, phi, Vector2::zeros(), tau);
        (Box::new(detail), midpoints)
    } else {
        let model = build::blade_element_with_coefficients(config)?;
        let midpoints = model.table().rows().iter().map(|r| r.tau).collect();
        let detail = move |tau| model.instant_detail(velocity, theta, phi, Vector2::zeros(), tau);
        (Box::new(detail), midpoints)
    };
    let at = |tau: f64| {
        detail(tau)
            .map(|d| sample(&d, period))
            .ok_or_else(|| ScenarioError::Assembly("the wing model has no kinematics".into()))
    };
    let (samples, lift_drag): (Vec<_>, Vec<_>) = midpoints
        .iter()
        .map(|&tau| at(tau))
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .unzip();
    let n = samples.len() as f64;
    let mean_p_n = samples.iter().map(|s| s.p_n).sum::<f64>() / n;
    let mean_h_n = samples.iter().map(|s| s.h_n).sum::<f64>() / n;
    let resampled = match resample {
        None => None,
        Some(m) => Some(
            (0..m)
                .map(|i| at((i as f64 + 0.5) * period / m as f64))
                .collect::<Result<Vec<_>, _>>()?
                .into_iter()
                .unzip(),
        ),
    };
    Ok(Trace {
        theta_deg,
        phi_deg,
        velocity,
        period_s: period,
        samples,
        lift_drag,
        mean_p_n,
        mean_h_n,
        resampled,
        reversals: stroke_reversals(kinematics.as_ref()),
    })
}

/// The instants (τ/T in [0, 1)) where the stroke rate ṡ changes sign, to 1e-12 of the
/// period: a scan on 4096 intervals, then bisection.
pub fn stroke_reversals(kinematics: &dyn WingKinematics) -> Vec<f64> {
    const SCAN: usize = 4096;
    let period = kinematics.period();
    let rate = |x: f64| kinematics.sample(x * period).stroke_rate;
    let mut out = Vec::new();
    let mut prev = rate(0.0);
    for i in 1..=SCAN {
        let x = i as f64 / SCAN as f64;
        let r = rate(x);
        if (prev > 0.0) != (r > 0.0) && prev != 0.0 {
            let (mut lo, mut hi) = ((i - 1) as f64 / SCAN as f64, x);
            while hi - lo > 1e-12 {
                let mid = 0.5 * (lo + hi);
                if (rate(mid) > 0.0) == (prev > 0.0) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let at = 0.5 * (lo + hi);
            if at < 1.0 - 1e-9 {
                out.push(at);
            }
        }
        prev = r;
    }
    out
}

/// `samples` as CSV text with [`WINGBEAT_HEADER`].
pub fn trace_csv(samples: &[TraceSample]) -> String {
    const MEMORY: &str = "writing CSV to memory cannot fail";
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    w.write_record(WINGBEAT_HEADER.split(',')).expect(MEMORY);
    for s in samples {
        w.serialize(s).expect(MEMORY);
    }
    let bytes = w.into_inner().expect(MEMORY);
    String::from_utf8(bytes).expect("CSV of numbers is UTF-8")
}

/// The trace as the JSON object of `vinsect wingbeat --json` and `wingbeat.json`.
pub fn trace_json(t: &Trace) -> Value {
    let mut v = json!({
        "theta_deg": t.theta_deg,
        "phi_deg": t.phi_deg,
        "vx_m_s": t.velocity.x,
        "vy_m_s": t.velocity.y,
        "period_s": t.period_s,
        "n_tau": t.samples.len(),
        "body_acceleration": BODY_ACCELERATION,
        "samples": t.samples,
        "lift_drag": t.lift_drag,
        "mean_p_n": t.mean_p_n,
        "mean_h_n": t.mean_h_n,
        "stroke_reversals_over_period": t.reversals,
    });
    if let Some((s, ld)) = &t.resampled {
        v["resampled"] = json!(s);
        v["resampled_lift_drag"] = json!(ld);
    }
    v
}

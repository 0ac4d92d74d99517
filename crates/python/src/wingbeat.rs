//! `vinsect.wingbeat`: the instantaneous force of one wing over one beat, as `vinsect
//! wingbeat --json` computes it (docs/model.md §3, §9.2), with NumPy arrays.

use nalgebra::Vector2;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vinsect_scenario::validate::CONDITION_RANGES;
use vinsect_scenario::wingbeat::{
    BODY_ACCELERATION, LiftDrag, TraceSample, WINGBEAT_HEADER, trace,
};

use crate::convert::{int_in, load_config};
use crate::error::Failure;
use crate::tables::column_dict;

/// Largest accepted `samples` (as the CLI's `--samples`).
const MAX_SAMPLES: i64 = 1_000_000;

/// The samples as a dict of float64 arrays named as the columns of `wingbeat.csv`.
fn sample_columns<'py>(py: Python<'py>, s: &[TraceSample]) -> PyResult<Bound<'py, PyDict>> {
    column_dict(py, WINGBEAT_HEADER.split(','), s, |x| {
        [
            x.tau_over_period,
            x.phi_w_deg,
            x.alpha_deg,
            x.alpha_effective_deg,
            x.p_n,
            x.h_n,
            x.p_added_mass_n,
            x.h_added_mass_n,
        ]
    })
}

/// The lift and drag split as a dict of float64 arrays.
fn lift_drag_columns<'py>(py: Python<'py>, l: &[LiftDrag]) -> PyResult<Bound<'py, PyDict>> {
    column_dict(
        py,
        ["p_lift_n", "h_lift_n", "p_drag_n", "h_drag_n"],
        l,
        |x| [x.p_lift_n, x.h_lift_n, x.p_drag_n, x.h_drag_n],
    )
}

/// The instantaneous force of one wing over one wing beat at stroke angle `theta_deg`,
/// stroke amplitude `phi_deg` (degrees) and body velocity (`vx`, `vy`) (m/s), with zero
/// body acceleration: the N_τ midpoint instants τ_j = (j + ½)T/N_τ of the cycle average
/// (their mean is `vinsect.forces` at the same condition, to rounding), and with
/// `samples=N` also N equally spaced midpoints (i + ½)T/N.
///
/// The keys are those of `vinsect wingbeat --json`, its lists of objects as dicts of 1-D
/// float64 arrays: `samples` (`tau_over_period`, `phi_w_deg`, `alpha_deg`,
/// `alpha_effective_deg` in degrees, NaN where no strip moves; `p_n`, `h_n`,
/// `p_added_mass_n`, `h_added_mass_n` in N), `lift_drag` (`p_lift_n`, `h_lift_n`,
/// `p_drag_n`, `h_drag_n`, N), `mean_p_n`, `mean_h_n` (N), `period_s` (s), `n_tau`,
/// `stroke_reversals_over_period` (array of τ/T), the condition (`theta_deg`, `phi_deg`,
/// `vx_m_s`, `vy_m_s`) and, with `samples`, `resampled` and `resampled_lift_drag`.
///
/// `config` is a path, TOML text or a dict (None: the defaults); its insect, wing, air
/// and aero sections are used. Raises `ConfigError` (an argument outside the ranges of
/// `forces`, `samples` outside [1, 10⁶], an invalid configuration).
#[pyfunction]
#[pyo3(signature = (theta_deg, phi_deg, vx=0.0, vy=0.0, config=None, *, samples=None))]
pub fn wingbeat<'py>(
    py: Python<'py>,
    theta_deg: f64,
    phi_deg: f64,
    vx: f64,
    vy: f64,
    config: Option<&Bound<'py, PyAny>>,
    samples: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    for (v, (name, lo, hi, unit)) in [theta_deg, phi_deg, vx, vy]
        .into_iter()
        .zip(CONDITION_RANGES)
    {
        if !(v.is_finite() && (lo..=hi).contains(&v)) {
            return Err(Failure::config(
                format!(
                    "invalid value for `{name}`: {v:?} (accepted: a number in [{lo}, {hi}] {unit})"
                ),
                Some(name.to_string()),
            )
            .into());
        }
    }
    let resample = match samples {
        None => None,
        Some(obj) => {
            let accepted = format!("a whole number in [1, {MAX_SAMPLES}]");
            let n = int_in(obj, "samples", (1, MAX_SAMPLES), &accepted)?;
            Some(usize::try_from(n).expect("1 to MAX_SAMPLES"))
        }
    };
    let config = load_config(config)?;
    let t = py
        .detach(move || trace(&config, theta_deg, phi_deg, Vector2::new(vx, vy), resample))
        .map_err(Failure::from)?;
    let d = PyDict::new(py);
    d.set_item("theta_deg", t.theta_deg)?;
    d.set_item("phi_deg", t.phi_deg)?;
    d.set_item("vx_m_s", t.velocity.x)?;
    d.set_item("vy_m_s", t.velocity.y)?;
    d.set_item("period_s", t.period_s)?;
    d.set_item("n_tau", t.samples.len())?;
    d.set_item("body_acceleration", BODY_ACCELERATION)?;
    d.set_item("samples", sample_columns(py, &t.samples)?)?;
    d.set_item("lift_drag", lift_drag_columns(py, &t.lift_drag)?)?;
    d.set_item("mean_p_n", t.mean_p_n)?;
    d.set_item("mean_h_n", t.mean_h_n)?;
    d.set_item(
        "stroke_reversals_over_period",
        PyArray1::from_vec(py, t.reversals.clone()),
    )?;
    if let Some((s, l)) = &t.resampled {
        d.set_item("resampled", sample_columns(py, s)?)?;
        d.set_item("resampled_lift_drag", lift_drag_columns(py, l)?)?;
    }
    Ok(d)
}

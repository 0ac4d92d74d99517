//! `vinsect._vinsect`: the native module of the Python package `vinsect` (crates/python).
//!
//! Every function calls the library code the CLI calls (`vinsect_scenario::Simulation`,
//! `output`, `sweep`, `build::aero_model`, `vinsect_lqr::solve_care`), so its results
//! equal the CLI's to the last bit. The GIL is released while flights, sweeps and force
//! evaluations run. The Python layer (`python/vinsect/__init__.py`) broadcasts the
//! arguments of `forces`, coerces those of `care` and defines the exception classes.

use faer::Mat;
use nalgebra::Vector2;
use numpy::{Complex64, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vinsect_scenario::hover::rows;
use vinsect_scenario::validate::CONDITION_RANGES;
use vinsect_scenario::{Simulation, build, presets};

mod convert;
mod envelope;
mod error;
mod run;
mod sweep;
mod tables;
mod wingbeat;

use convert::{load_config, toml_to_py};
use error::Failure;

/// A row-major matrix as a 2-D float64 array.
fn matrix<'py>(py: Python<'py>, m: &Mat<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let r = rows(m);
    if r.is_empty() || r[0].is_empty() {
        return Ok(PyArray2::zeros(py, [m.nrows(), m.ncols()], false));
    }
    PyArray2::from_vec2(py, &r).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
}

/// Eigenvalues `[re, im]` as a complex128 array.
fn eigenvalues<'py>(py: Python<'py>, ev: &[[f64; 2]]) -> Bound<'py, PyArray1<Complex64>> {
    let v: Vec<Complex64> = ev.iter().map(|[re, im]| Complex64::new(*re, *im)).collect();
    PyArray1::from_vec(py, v)
}

/// The horizontal and vertical force arrays (N) of `_forces`.
type ForceArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// The cycle-averaged force per wing at each (θ, φ, vx, vy), with the kernel of
/// `aero.kernel` (the arrays are the broadcast, flattened, float64 arguments of
/// `vinsect.forces`).
#[pyfunction]
#[pyo3(signature = (theta_deg, phi_deg, vx, vy, config=None))]
fn _forces<'py>(
    py: Python<'py>,
    theta_deg: PyReadonlyArray1<'py, f64>,
    phi_deg: PyReadonlyArray1<'py, f64>,
    vx: PyReadonlyArray1<'py, f64>,
    vy: PyReadonlyArray1<'py, f64>,
    config: Option<&Bound<'py, PyAny>>,
) -> PyResult<ForceArrays<'py>> {
    // Copied, so that no Python thread can change them while the GIL is released.
    let args = [
        ("theta_deg", theta_deg.as_array().to_vec()),
        ("phi_deg", phi_deg.as_array().to_vec()),
        ("vx", vx.as_array().to_vec()),
        ("vy", vy.as_array().to_vec()),
    ];
    let n = args[0].1.len();
    for (name, a) in &args {
        if a.len() != n {
            return Err(Failure::config(
                format!(
                    "`{name}` has {} values, `theta_deg` has {n}: give arrays of one shape",
                    a.len()
                ),
                Some(name.to_string()),
            )
            .into());
        }
        let (_, lo, hi, unit) = CONDITION_RANGES
            .into_iter()
            .find(|r| r.0 == *name)
            .expect("a range per argument");
        if let Some(i) = a
            .iter()
            .position(|v| !(v.is_finite() && (lo..=hi).contains(v)))
        {
            return Err(Failure::config(
                format!(
                    "invalid value for `{name}` at index {i}: {:?} (accepted: a number in [{lo}, {hi}] {unit})",
                    a[i]
                ),
                Some(name.to_string()),
            )
            .into());
        }
    }
    let config = load_config(config)?;
    let [(_, theta), (_, phi), (_, vx), (_, vy)] = args;
    let mut interrupt = run::Interrupt::new(run::on_main_thread(py)?);
    let (p, h) = py
        .detach(|| {
            let aero = build::aero_model(&config)?;
            let (mut p, mut h) = (Vec::with_capacity(n), Vec::with_capacity(n));
            for i in 0..n {
                // Ctrl-C is looked for every 16 points (0.14 ms of the paper's forces;
                // `check` reads the clock, and the signals every 50 ms).
                if i % 16 == 0 && interrupt.check() {
                    break;
                }
                let f = aero.wing_force(
                    Vector2::new(vx[i], vy[i]),
                    theta[i].to_radians(),
                    phi[i].to_radians(),
                );
                p.push(f.x);
                h.push(f.y);
            }
            Ok::<_, vinsect_scenario::ScenarioError>((p, h))
        })
        .map_err(Failure::from)?;
    if let Some(e) = interrupt.raised {
        return Err(e);
    }
    Ok((PyArray1::from_vec(py, p), PyArray1::from_vec(py, h)))
}

/// Benchmark hook (crates/python/bench/forces.py): the wall-clock time (s) of `n` calls of
/// the Rust kernel's `wing_force` at one condition (θ, φ in degrees, v in m/s), with the
/// aerodynamic model `vinsect.forces` builds for `config` — the Rust side of the issue's
/// "vectorised call against the Rust kernel" comparison, timed in the same process so
/// that both see the same CPU state. Not part of the documented API.
#[pyfunction]
#[pyo3(signature = (theta_deg, phi_deg, vx, vy, n, config=None))]
fn _kernel_seconds(
    py: Python<'_>,
    theta_deg: f64,
    phi_deg: f64,
    vx: f64,
    vy: f64,
    n: usize,
    config: Option<&Bound<'_, PyAny>>,
) -> PyResult<f64> {
    let config = load_config(config)?;
    let seconds = py
        .detach(move || {
            let aero = build::aero_model(&config)?;
            let v = Vector2::new(vx, vy);
            let (theta, phi) = (theta_deg.to_radians(), phi_deg.to_radians());
            let start = std::time::Instant::now();
            for _ in 0..n {
                std::hint::black_box(aero.wing_force(
                    std::hint::black_box(v),
                    std::hint::black_box(theta),
                    std::hint::black_box(phi),
                ));
            }
            Ok::<_, vinsect_scenario::ScenarioError>(start.elapsed().as_secs_f64())
        })
        .map_err(Failure::from)?;
    Ok(seconds)
}

/// The hover design of a configuration, as `vinsect hover --json`: the trim θ̄, φ̄
/// (`theta_bar_deg`, `phi_bar_deg`, degrees) and its lift residual 2H − mg
/// (`lift_residual_n`, N); A (4×4) and B (4×2) of the linearisation for X = (y, ẏ, x, ẋ)
/// (m, m/s) and U = (θ̃, φ̃) (rad); the weights Q (4×4) and R (2×2); the CARE solution P
/// (4×4) and gain K (2×4, U = −K X), all float64 arrays; the closed-loop eigenvalues
/// (complex128, 1/s) and the CARE's relative residual.
///
/// `config` is a path, TOML text or a dict (None: the defaults). Raises `ConfigError`
/// or `ModelError` (no trim within the limits, no stabilising gain).
#[pyfunction]
#[pyo3(signature = (config=None))]
fn hover<'py>(py: Python<'py>, config: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyDict>> {
    let config = load_config(config)?;
    let design = py
        .detach(move || Simulation::new(&config).map(|s| s.design().clone()))
        .map_err(Failure::from)?;
    let d = PyDict::new(py);
    d.set_item("theta_bar_deg", design.trim.theta.to_degrees())?;
    d.set_item("phi_bar_deg", design.trim.phi.to_degrees())?;
    d.set_item("lift_residual_n", design.trim.lift_residual)?;
    regulator_items(
        &d,
        [&design.a, &design.b, &design.q, &design.r],
        &design.care,
    )?;
    Ok(d)
}

/// Sets the items of a linear-quadratic design in `d`, as `hover --json` and `trim
/// --json` write them: `a`, `b` (the linearisation, [A, B, Q, R] in `abqr`), `k`, `p` (the
/// CARE solution), `q`, `r`, `closed_loop_eigenvalues` and `care_residual`.
fn regulator_items(
    d: &Bound<'_, PyDict>,
    [a, b, q, r]: [&Mat<f64>; 4],
    care: &vinsect_lqr::CareSolution,
) -> PyResult<()> {
    let py = d.py();
    d.set_item("a", matrix(py, a)?)?;
    d.set_item("b", matrix(py, b)?)?;
    d.set_item("k", matrix(py, &care.k)?)?;
    d.set_item("p", matrix(py, &care.p)?)?;
    d.set_item("q", matrix(py, q)?)?;
    d.set_item("r", matrix(py, r)?)?;
    d.set_item(
        "closed_loop_eigenvalues",
        eigenvalues(py, &care.closed_loop_eigenvalues),
    )?;
    d.set_item("care_residual", care.residual)
}

/// The CARE AᵀP + PA + Q − PBR⁻¹BᵀP = 0 of float64 2-D arrays (as `vinsect care`).
#[pyfunction]
fn _care<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    q: PyReadonlyArray2<'py, f64>,
    r: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let mat = |x: &PyReadonlyArray2<'py, f64>| {
        let v = x.as_array();
        Mat::from_fn(v.nrows(), v.ncols(), |i, j| v[[i, j]])
    };
    let (a, b, q, r) = (mat(&a), mat(&b), mat(&q), mat(&r));
    let sol = py
        .detach(move || vinsect_lqr::solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()))
        .map_err(Failure::from)?;
    let d = PyDict::new(py);
    d.set_item("p", matrix(py, &sol.p)?)?;
    d.set_item("k", matrix(py, &sol.k)?)?;
    d.set_item("residual", sol.residual)?;
    d.set_item(
        "closed_loop_eigenvalues",
        eigenvalues(py, &sol.closed_loop_eigenvalues),
    )?;
    d.set_item("newton_steps", sol.diagnostics.newton_steps)?;
    Ok(d)
}

/// The scenario presets embedded in vinsect: {name: one-line description}, the default
/// of `vinsect.run` first.
#[pyfunction(name = "presets")]
fn preset_list(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for (name, _) in presets::PRESETS {
        d.set_item(name, presets::describe(name))?;
    }
    Ok(d)
}

/// The default configuration as a nested dict: every key of the scenario schema with its
/// default (docs/model.md §7), in SI units but for the `_deg` keys. The optional keys
/// whose default depends on others (`sim.duration_s`, `insect.body_radius_m`) and the
/// optional tables (`control.q`, `scenario.points`, `[wind]`, ...) are absent. It is the
/// table of `vinsect config --defaults` (without `sim.duration_s`): `[limits]`, `[output]`
/// and `[wing.kinematics]` are listed, which a resolved configuration leaves out while
/// they keep their defaults.
#[pyfunction]
fn default_config(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    // The table of `vinsect config --defaults`: every key the defaults file sets, nested
    // tables (`[wing.kinematics]`) included, the optional keys (comments there) absent.
    let mut table: toml::Table =
        toml::from_str(vinsect_scenario::config::DEFAULTS_TOML).expect("the defaults file parses");
    // `sim.duration_s` depends on the scenario's kind (10 s point-to-point, 40 s tracking):
    // absent, as in a scenario that does not set it.
    if let Some(toml::Value::Table(sim)) = table.get_mut("sim") {
        sim.remove("duration_s");
    }
    toml_to_py(py, &toml::Value::Table(table))
}

/// The native module; `vinsect/__init__.py` re-exports it.
#[pymodule]
fn _vinsect(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_grid, m)?)?;
    m.add_function(wrap_pyfunction!(hover, m)?)?;
    m.add_function(wrap_pyfunction!(envelope::trim, m)?)?;
    m.add_function(wrap_pyfunction!(envelope::envelope_grid, m)?)?;
    m.add_function(wrap_pyfunction!(preset_list, m)?)?;
    m.add_function(wrap_pyfunction!(default_config, m)?)?;
    m.add_function(wrap_pyfunction!(wingbeat::wingbeat, m)?)?;
    m.add_function(wrap_pyfunction!(_forces, m)?)?;
    m.add_function(wrap_pyfunction!(_care, m)?)?;
    m.add_function(wrap_pyfunction!(_kernel_seconds, m)?)?;
    m.add_class::<run::Run>()?;
    m.add_class::<sweep::SweepResult>()?;
    m.add_class::<envelope::EnvelopeResult>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("git_revision", env!("VINSECT_GIT_REVISION"))?;
    Ok(())
}

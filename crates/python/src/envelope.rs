//! `vinsect.trim` and `vinsect.envelope`: the trim and the linear model at a flight
//! velocity, and on a grid of velocities, as `vinsect trim --json` and `vinsect envelope`
//! compute them (docs/model.md §9.1).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::Vector2;
use numpy::PyArray1;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;
use vinsect_scenario::config::GridAxis;
use vinsect_scenario::envelope::{self, CSV_HEADER, Envelope, Grid};
use vinsect_scenario::output::scenario_toml;
use vinsect_scenario::validate::{MAX_TRIM_SPEED_M_S, check_grid, check_grid_axis};
use vinsect_scenario::{ConfigError, flight};

use crate::convert::{jobs_arg, load_config, type_name};
use crate::error::Failure;
use crate::run::{on_main_thread, watched};
use crate::tables::CsvTable;
use crate::{eigenvalues, matrix};

/// A velocity argument: finite and within ±[`MAX_TRIM_SPEED_M_S`] (as the CLI's `--vx`).
fn velocity(name: &str, v: f64) -> Result<f64, Failure> {
    if v.is_finite() && v.abs() <= MAX_TRIM_SPEED_M_S {
        Ok(v)
    } else {
        Err(ConfigError::invalid(
            name,
            v,
            format!("a finite velocity within ±{MAX_TRIM_SPEED_M_S} m/s"),
        )
        .into())
    }
}

/// The trim at the steady air-relative velocity (`vx`, `vy`) (m/s; forward, up) and the
/// linear model and LQR gain there, as `vinsect trim --json`: `theta_bar_deg`,
/// `phi_bar_deg` (degrees), `residual_n` (float64 (2,), N), `velocity_m_s` (float64 (2,)),
/// `a` (4×4), `b` (4×2) for X = (y, ẏ − w̄, x, ẋ − ū) and U = (θ̃, φ̃) in rad, `k` (2×4),
/// `p`, `q` (4×4), `r` (2×2), `closed_loop_eigenvalues` (complex128, 1/s),
/// `care_residual`, `feasible` (always true), `wings_overlap` (φ̄ > 90°), `linearization`, `continuation_steps`,
/// `force_evaluations`, `jacobian_evaluations`; with `control.integral = true` also
/// `k_lqi` (2×6) and `closed_loop_eigenvalues_lqi`.
///
/// The GIL is released while the trim is continued from hover. Raises `ConfigError` for
/// an invalid velocity or configuration, `ModelError` when the branch of trims from
/// hover ends before the velocity (the message names the largest speed reached) or no
/// stabilising gain exists.
#[pyfunction]
#[pyo3(signature = (vx=0.0, vy=0.0, config=None))]
pub fn trim<'py>(
    py: Python<'py>,
    vx: f64,
    vy: f64,
    config: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let v = Vector2::new(velocity("vx", vx)?, velocity("vy", vy)?);
    let config = load_config(config)?;
    let (config, design, lqi) = py
        .detach(move || {
            config.validate()?;
            let plant = flight::design_plant(&config)?;
            let d = flight::design_at(&config, &plant, v)?;
            let lqi = if config.control.integral {
                Some(flight::lqi_regulator(&config, &d.a, &d.b)?)
            } else {
                None
            };
            Ok::<_, vinsect_scenario::ScenarioError>((config, d, lqi))
        })
        .map_err(Failure::from)?;
    let t = &design.trim;
    let d = PyDict::new(py);
    d.set_item("theta_bar_deg", t.theta.to_degrees())?;
    d.set_item("phi_bar_deg", t.phi.to_degrees())?;
    d.set_item(
        "residual_n",
        PyArray1::from_vec(py, vec![t.residual.x, t.residual.y]),
    )?;
    d.set_item("velocity_m_s", PyArray1::from_vec(py, vec![v.x, v.y]))?;
    crate::regulator_items(
        &d,
        [&design.a, &design.b, &design.q, &design.r],
        &design.care,
    )?;
    // Always true here (no trim raises), as in the CLI's JSON.
    d.set_item("feasible", true)?;
    d.set_item("wings_overlap", t.phi > std::f64::consts::FRAC_PI_2)?;
    d.set_item("linearization", config.control.linearization.to_string())?;
    d.set_item("continuation_steps", t.steps)?;
    d.set_item("force_evaluations", t.evaluations)?;
    d.set_item("jacobian_evaluations", t.jacobian_evaluations)?;
    if let Some(lqi) = lqi {
        d.set_item("k_lqi", matrix(py, &lqi.k)?)?;
        d.set_item(
            "closed_loop_eigenvalues_lqi",
            eigenvalues(py, &lqi.closed_loop_eigenvalues),
        )?;
    }
    Ok(d)
}

/// An axis of the grid: "FROM:TO:N" as the CLI's `--vx`, or a (from, to, n) sequence.
fn axis(name: &str, obj: &Bound<'_, PyAny>) -> Result<GridAxis, Failure> {
    let a = if let Ok(text) = obj.extract::<String>() {
        GridAxis::parse(&text)
            .map_err(|e| ConfigError::invalid(name, &text, format!("FROM:TO:N ({e})")))?
    } else if let Ok((from, to, steps)) = obj.extract::<(f64, f64, usize)>() {
        GridAxis { from, to, steps }
    } else {
        let value = obj
            .repr()
            .map_or_else(|_| type_name(obj), |r| r.to_string());
        return Err(ConfigError::Invalid {
            key: name.into(),
            value: vinsect_scenario::validate::shorten(&value),
            accepted: "a string \"FROM:TO:N\" or a tuple (from, to, n) of m/s, m/s and a \
                       count ≥ 1"
                .into(),
        }
        .into());
    };
    check_grid_axis(name, &a)?;
    Ok(a)
}

/// The trims of a grid of velocities: the columns of `envelope.csv` and its text.
#[pyclass(frozen, module = "vinsect")]
pub struct EnvelopeResult {
    files: CsvTable,
    feasible: usize,
}

#[pymethods]
impl EnvelopeResult {
    /// The columns of `envelope.csv` as 1-D `numpy.ndarray`s, in grid order (vx outer,
    /// vy inner): every numeric column float64 with NaN where the CSV cell is empty
    /// (`vx_m_s`, `vy_m_s` in m/s; `feasible` and `wings_overlap` 1 or 0; `theta_bar_deg`,
    /// `phi_bar_deg`; the A and B derivatives in 1/s and m/s²/rad; the real parts of the
    /// closed-loop eigenvalues in 1/s; `max_feasible_speed_m_s`; the residuals in N; the
    /// trim in rad) and `reason` (object: why a point has no trim or no gain, else "").
    #[getter]
    fn table(&self, py: Python<'_>) -> Py<PyDict> {
        self.files.table.clone_ref(py)
    }

    /// The text of `envelope.csv`, byte for byte that of `vinsect envelope` on the grid.
    #[getter]
    fn csv(&self) -> &str {
        &self.files.csv
    }

    /// The text of the `scenario.toml` written beside it (the grid as
    /// `control.schedule_vx`, `schedule_vy`).
    #[getter]
    fn toml(&self) -> &str {
        &self.files.toml
    }

    /// Number of grid points.
    fn __len__(&self) -> usize {
        self.files.len
    }

    fn __repr__(&self) -> String {
        format!(
            "<vinsect.EnvelopeResult: {} velocities, {} trimmed>",
            self.files.len, self.feasible
        )
    }

    /// The table as a `pandas.DataFrame` (needs pandas, which vinsect does not require).
    fn to_pandas(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.files.to_pandas(py, "EnvelopeResult")
    }

    /// Writes `envelope.csv` and `scenario.toml` into `dir` (created if missing), so that
    /// `control.envelope_file` can name it for `gain = "scheduled"`, as the folder of
    /// `vinsect envelope --out DIR` (without its figures).
    fn save(&self, py: Python<'_>, dir: PathBuf) -> PyResult<()> {
        self.files.save(py, &dir)
    }
}

/// The CSV's columns: numbers as float64 (NaN for an empty cell), `reason` as objects.
fn columns<'py>(py: Python<'py>, csv: &str) -> PyResult<Bound<'py, PyDict>> {
    let names: Vec<&str> = CSV_HEADER.split(',').collect();
    let mut reader = csv::ReaderBuilder::new().from_reader(csv.as_bytes());
    let mut numbers: Vec<Vec<f64>> = vec![Vec::new(); names.len() - 1];
    let reasons = PyList::empty(py);
    for record in reader.records() {
        let record = record.map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        for (col, cell) in numbers.iter_mut().zip(record.iter()) {
            col.push(if cell.is_empty() {
                f64::NAN
            } else {
                cell.parse()
                    .map_err(|_| PyRuntimeError::new_err(format!("bad number {cell}")))?
            });
        }
        reasons.append(record.get(names.len() - 1).unwrap_or(""))?;
    }
    let t = PyDict::new(py);
    for (name, col) in names.iter().zip(numbers) {
        t.set_item(name, PyArray1::from_vec(py, col))?;
    }
    let np = py.import("numpy")?;
    let reason = np.call_method1("array", (reasons, np.getattr("object_")?))?;
    t.set_item(names[names.len() - 1], reason)?;
    Ok(t)
}

/// Trims and linearises on a grid of air-relative velocities, in parallel on `jobs`
/// threads (default: all cores; the results do not depend on it), as `vinsect envelope`:
/// each point continued from hover (docs/model.md §9.1), with its A, B and the
/// closed-loop modes of the LQR there.
///
/// `vx`, `vy`: the axes as "FROM:TO:N" (m/s, as the CLI's `--vx`, `--vy`) or
/// (from, to, n). `config` is a path, TOML text or a dict (None: the defaults). A
/// velocity with no trim is a row with `feasible` 0 and its `reason`. The GIL is released
/// while the trims run. Raises `ConfigError` for an invalid axis or configuration.
#[pyfunction(name = "envelope")]
#[pyo3(signature = (config=None, *, vx=None, vy=None, jobs=None))]
pub fn envelope_grid<'py>(
    py: Python<'py>,
    config: Option<&Bound<'py, PyAny>>,
    vx: Option<&Bound<'py, PyAny>>,
    vy: Option<&Bound<'py, PyAny>>,
    jobs: Option<&Bound<'py, PyAny>>,
) -> PyResult<EnvelopeResult> {
    let default = |text: &str| GridAxis::parse(text).expect("a valid default axis");
    let grid = Grid {
        vx: vx.map_or_else(|| Ok(default("0:2:41")), |o| axis("vx", o))?,
        vy: vy.map_or_else(|| Ok(default("-1:1.5:21")), |o| axis("vy", o))?,
    };
    check_grid("vx", &grid.vx, "vy", &grid.vy).map_err(Failure::from)?;
    let jobs = jobs_arg(jobs)?;
    let config = load_config(config)?;
    let main = on_main_thread(py)?;
    let stop = AtomicBool::new(false);
    let env = py.detach(|| {
        let plant = flight::design_plant(&config)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .thread_name(|i| format!("vinsect-envelope-{i}"))
            .build()
            .map_err(|e| {
                Failure::Py(PyRuntimeError::new_err(format!(
                    "cannot start {jobs} worker threads: {e}"
                )))
            })?;
        // Ctrl-C stops the points not yet started; the trims in progress finish.
        let points = watched(main, &stop, || {
            pool.install(|| {
                grid.velocities()
                    .par_iter()
                    .map(|&v| {
                        if stop.load(Ordering::Relaxed) {
                            return Ok(None);
                        }
                        envelope::point(&config, &plant, v).map(Some)
                    })
                    .collect::<Result<Option<Vec<_>>, _>>()
            })
        })
        .map_err(Failure::Py)??
        .expect("every point computed unless interrupted, which returned above");
        Ok::<_, Failure>(Envelope::from_points(&config, grid, points))
    })?;
    let csv = env.to_csv();
    Ok(EnvelopeResult {
        files: CsvTable {
            table: columns(py, &csv)?.unbind(),
            toml: scenario_toml(&env.config),
            len: env.points.len(),
            files: [("envelope.csv", true), ("scenario.toml", false)],
            kind: vinsect_scenario::folder::Outputs::Envelope,
            csv,
        },
        feasible: env.points.iter().filter(|p| p.trim.is_some()).count(),
    })
}

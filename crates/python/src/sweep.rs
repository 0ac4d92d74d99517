//! `vinsect.sweep`: a parameter sweep flown in parallel as `vinsect sweep` flies it, its
//! rows as NumPy columns and the CLI's `sweep.csv` text.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, mpsc};
use std::time::Duration;

use numpy::PyArray1;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;
use toml::Value;
use vinsect_scenario::input::Kind;
use vinsect_scenario::sweep::{self, Base, Row, Sweep, SweepError, SweepSpec};

use crate::convert::{Source, config_from_file, jobs_arg, read_text, toml_to_py};
use crate::error::Failure;
use crate::run::{Interrupt, load_preset, on_main_thread};
use crate::tables::CsvTable;

/// The sweep of `spec` with its base scenario, every grid point not yet validated (as the
/// CLI's loader); a base file is relative to the sweep file (or the working folder).
fn load(source: Source) -> Result<Sweep, Failure> {
    let (spec, dir, file) = match source {
        Source::File(p) => {
            let text = read_text(&p, Kind::CONFIG)?;
            let spec = SweepSpec::parse(&text)
                .map_err(|e| Failure::from(e).in_file(&p.display().to_string()))?;
            let dir = p.parent().map(Path::to_path_buf).unwrap_or_default();
            (spec, dir, Some(p))
        }
        Source::Text(t) => (SweepSpec::parse(&t)?, PathBuf::new(), None),
        Source::Table(t) => {
            let spec = Value::Table(t)
                .try_into::<SweepSpec>()
                .map_err(|e| SweepError::Parse(e.to_string()))?;
            (spec, PathBuf::new(), None)
        }
    };
    let in_file = |f: Failure| match &file {
        Some(p) => f.in_file(&p.display().to_string()),
        None => f,
    };
    let base = match spec.base().map_err(|e| in_file(e.into()))? {
        Base::File(f) => config_from_file(&dir.join(f))?,
        Base::Preset(name) => load_preset(name).map_err(in_file)?,
        Base::Inline(t) => sweep::config_from_table(t)
            .map_err(|e| in_file(SweepError::Spec(format!("[config]: {e}")).into()))?,
    };
    Sweep::unchecked(&spec, &base).map_err(|e| in_file(e.into()))
}

/// A grid point flown: its row of `sweep.csv`, as the CLI flies it (a panic becomes a row
/// with an error).
fn fly_one(sweep: &Sweep, index: usize) -> (Row, String) {
    let outcome = match vinsect_scenario::input::sweep_point(sweep, index) {
        Ok((config, envelope)) => sweep::fly_catching(index, &config, envelope, &mut ()),
        Err(e) => sweep::failed(index, e),
    };
    let line = sweep.csv_row(&outcome.row);
    (outcome.row, line)
}

/// The result of a sweep: one row per grid point, in grid order.
#[pyclass(frozen, module = "vinsect")]
pub struct SweepResult(CsvTable);

#[pymethods]
impl SweepResult {
    /// The columns of `sweep.csv` as 1-D `numpy.ndarray`s: `index` (int64); each swept
    /// path (int64 or float64 when every value is such a number, else an object array of
    /// the values); `status` (object: "ok" or "error"); the metrics `settle_time_s`,
    /// `final_distance_m`, `max_deviation_m`, `rms_deviation_m` (s, m), `phi_bar_deg`,
    /// `theta_bar_deg`, `peak_theta_deg`, `peak_phi_deg` (degrees), `saturated_steps`,
    /// `steps` (counts), in a sweep of flights with gusts or kicks also
    /// `peak_excursion_m` (m) and `recovery_time_s` (s), all float64 with NaN where the
    /// CSV cell is empty; `error` (object: the message, or None).
    #[getter]
    fn table(&self, py: Python<'_>) -> Py<PyDict> {
        self.0.table.clone_ref(py)
    }

    /// The text of `sweep.csv`, byte for byte that of `vinsect sweep` on the same sweep.
    #[getter]
    fn csv(&self) -> &str {
        &self.0.csv
    }

    /// The text of the resolved `sweep.toml` (the base written out in full).
    #[getter]
    fn toml(&self) -> &str {
        &self.0.toml
    }

    /// Number of grid points.
    fn __len__(&self) -> usize {
        self.0.len
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let failed = self
            .0
            .table
            .bind(py)
            .get_item("status")
            .ok()
            .flatten()
            .and_then(|s| s.call_method1("tolist", ()).ok())
            .and_then(|l| l.call_method1("count", ("error",)).ok())
            .and_then(|n| n.extract::<usize>().ok())
            .unwrap_or(0);
        format!(
            "<vinsect.SweepResult: {} flights, {} ok, {failed} failed>",
            self.0.len,
            self.0.len - failed
        )
    }

    /// The table as a `pandas.DataFrame` (needs pandas, which vinsect does not require).
    fn to_pandas(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.0.to_pandas(py, "SweepResult")
    }

    /// Writes `sweep.csv` and `sweep.toml` into `dir` (created if missing), as
    /// `vinsect sweep --out DIR` does.
    fn save(&self, py: Python<'_>, dir: PathBuf) -> PyResult<()> {
        self.0.save(py, &dir)
    }
}

/// What the flights of a sweep gave, computed without the GIL.
enum Flown {
    Done(BTreeMap<usize, (Row, String)>),
    Interrupted(PyErr),
}

/// Validates every grid point, then flies them on `jobs` threads, watching for Ctrl-C
/// from the calling thread.
fn fly_all(sweep: Arc<Sweep>, jobs: usize, main: bool) -> Result<Flown, Failure> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .thread_name(|i| format!("vinsect-sweep-{i}"))
        .build()
        .map_err(|e| {
            Failure::Py(PyRuntimeError::new_err(format!(
                "cannot start {jobs} worker threads: {e}"
            )))
        })?;
    if let Some(i) = pool.install(|| {
        (0..sweep.len())
            .into_par_iter()
            .find_first(|&i| sweep.config(i).is_err())
    }) {
        return Err(sweep.config(i).expect_err("found invalid").into());
    }
    let stop = Arc::new(AtomicBool::new(false));
    let (tx, rx) = mpsc::channel::<(usize, (Row, String))>();
    let workers = {
        let (sweep, stop) = (Arc::clone(&sweep), Arc::clone(&stop));
        std::thread::spawn(move || {
            pool.install(|| {
                (0..sweep.len())
                    .into_par_iter()
                    .for_each_with(tx, |tx, index| {
                        if !stop.load(Ordering::SeqCst) {
                            let _ = tx.send((index, fly_one(&sweep, index)));
                        }
                    });
            });
        })
    };
    let mut rows = BTreeMap::new();
    let mut interrupt = Interrupt::new(main);
    loop {
        match rx.recv_timeout(Duration::from_millis(20)) {
            Ok((index, row)) => {
                rows.insert(index, row);
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => break,
        }
        if interrupt.check() {
            // Finish the flights in progress, then raise.
            stop.store(true, Ordering::SeqCst);
        }
    }
    let _ = workers.join();
    Ok(match interrupt.raised {
        Some(e) => Flown::Interrupted(e),
        None => Flown::Done(rows),
    })
}

/// One column of numbers, or of the Python values when they are not all numbers.
fn param_column<'py>(py: Python<'py>, values: Vec<&Value>) -> PyResult<Bound<'py, PyAny>> {
    if let Some(ints) = values
        .iter()
        .map(|v| v.as_integer())
        .collect::<Option<Vec<i64>>>()
    {
        return Ok(PyArray1::from_vec(py, ints).into_any());
    }
    let floats: Option<Vec<f64>> = values
        .iter()
        .map(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
        .collect();
    if let Some(floats) = floats {
        return Ok(PyArray1::from_vec(py, floats).into_any());
    }
    let list = PyList::empty(py);
    for v in values {
        list.append(toml_to_py(py, v)?)?;
    }
    object_array(py, list)
}

/// A 1-D NumPy array of dtype object from a list.
fn object_array<'py>(py: Python<'py>, list: Bound<'py, PyList>) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let out = np.call_method1("empty", (list.len(), np.getattr("object_")?))?;
    for (i, v) in list.iter().enumerate() {
        out.set_item(i, v)?;
    }
    Ok(out)
}

fn table<'py>(
    py: Python<'py>,
    sweep: &Sweep,
    rows: &BTreeMap<usize, (Row, String)>,
) -> PyResult<Bound<'py, PyDict>> {
    let t = PyDict::new(py);
    let idx: Vec<i64> = rows.keys().map(|&i| i as i64).collect();
    t.set_item("index", PyArray1::from_vec(py, idx))?;
    for (k, p) in sweep.params().iter().enumerate() {
        let values: Vec<&Value> = rows.keys().map(|&i| sweep.point(i)[k]).collect();
        t.set_item(&p.path, param_column(py, values)?)?;
    }
    let status = PyList::empty(py);
    let errors = PyList::empty(py);
    for (row, _) in rows.values() {
        status.append(if row.error.is_none() { "ok" } else { "error" })?;
        errors.append(row.error.as_deref())?;
    }
    t.set_item("status", object_array(py, status)?)?;
    let f = |x: Option<f64>| x.unwrap_or(f64::NAN);
    let u = |x: Option<usize>| x.map_or(f64::NAN, |n| n as f64);
    for name in sweep.metric_names() {
        let col: Vec<f64> = rows
            .values()
            .map(|(row, _)| {
                let m = &row.metrics;
                match name {
                    "settle_time_s" => f(m.settle_time_s),
                    "final_distance_m" => f(m.final_distance_m),
                    "max_deviation_m" => f(m.max_deviation_m),
                    "rms_deviation_m" => f(m.rms_deviation_m),
                    "phi_bar_deg" => f(m.phi_bar_deg),
                    "theta_bar_deg" => f(m.theta_bar_deg),
                    "saturated_steps" => u(m.saturated_steps),
                    "peak_theta_deg" => f(m.peak_theta_deg),
                    "peak_phi_deg" => f(m.peak_phi_deg),
                    "steps" => u(m.steps),
                    "peak_excursion_m" => f(m.peak_excursion_m),
                    "recovery_time_s" => f(m.recovery_time_s),
                    other => unreachable!("metric {other} has no column here"),
                }
            })
            .collect();
        t.set_item(name, PyArray1::from_vec(py, col))?;
    }
    t.set_item("error", object_array(py, errors)?)?;
    Ok(t)
}

/// Flies a parameter sweep exactly as `vinsect sweep` does: every point of the grid, in
/// parallel on `jobs` threads (default: all cores; the results do not depend on it).
///
/// `spec` is a sweep file (path), its TOML text or a dict in its schema
/// (docs/sweeps.md): a base scenario (`base`, `preset` or `config`), fixed overrides
/// `set` and one or more `param` with a dotted `path` and `values` or a `range`. Every
/// grid point is validated before any flight; a flight that fails is a row with status
/// "error". The GIL is released while the flights run; Ctrl-C stops the sweep after the
/// flights in progress (KeyboardInterrupt).
///
/// Raises `ConfigError` for an invalid sweep or grid point.
#[pyfunction(name = "sweep")]
#[pyo3(signature = (spec, jobs=None))]
pub fn sweep_grid(
    py: Python<'_>,
    spec: &Bound<'_, PyAny>,
    jobs: Option<&Bound<'_, PyAny>>,
) -> PyResult<SweepResult> {
    let jobs = jobs_arg(jobs)?;
    let source = Source::from_py(spec, "spec")?;
    let main = on_main_thread(py)?;
    let sweep = Arc::new(py.detach(|| load(source))?);
    let flown = {
        let s = Arc::clone(&sweep);
        py.detach(move || fly_all(s, jobs, main))?
    };
    let rows = match flown {
        Flown::Done(rows) => rows,
        Flown::Interrupted(e) => return Err(e),
    };
    let lines: BTreeMap<usize, String> = rows
        .iter()
        .map(|(&i, (_, line))| (i, line.clone()))
        .collect();
    Ok(SweepResult(CsvTable {
        table: table(py, &sweep, &rows)?.unbind(),
        csv: sweep.csv_text(&lines),
        toml: sweep.resolved_toml(),
        len: rows.len(),
        files: [("sweep.toml", false), ("sweep.csv", true)],
        kind: vinsect_scenario::folder::Outputs::Sweep,
    }))
}

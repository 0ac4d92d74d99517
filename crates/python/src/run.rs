//! `vinsect.run` and `vinsect.Run`: a flight as `vinsect run` flies it, with the
//! trajectory as NumPy arrays and the CLI's three output files.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use numpy::PyArray1;
use pyo3::exceptions::{PyImportError, PyOSError, PyUserWarning};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vinsect_scenario::output::{
    Provenance, TRAJECTORY_HEADER, scenario_toml, summary_json, trajectory_csv, trajectory_values,
};
use vinsect_scenario::sim::{Observer, Record, Substep};
use vinsect_scenario::within::{SUBSTEPS_HEADER, substeps_csv};
use vinsect_scenario::{Config, ConfigError, ScenarioError, Simulation, presets};

use vinsect_scenario::envelope::Envelope;
use vinsect_scenario::folder::{
    Busy, FolderError, FolderLock, Outputs, RUN_LOCK_WAIT, SetKind, Staging, write_atomically,
};
use vinsect_scenario::input::{EnvelopeFileError, read_envelope};

use crate::convert::{Source, config_from, config_to_py, json_to_py, read_failure, with_overrides};
use crate::error::Failure;
use crate::tables::column_dict;

/// How often a flight or a sweep on the main thread looks for Ctrl-C.
pub const SIGNAL_INTERVAL: Duration = Duration::from_millis(50);

/// The provenance written into `summary.json`: the version and revision of the CLI built
/// from the same source.
pub fn provenance() -> Provenance {
    Provenance {
        version: env!("CARGO_PKG_VERSION").into(),
        git_revision: env!("VINSECT_GIT_REVISION").into(),
    }
}

/// Whether the calling thread is Python's main thread (the only one that sees signals).
pub fn on_main_thread(py: Python<'_>) -> PyResult<bool> {
    let threading = py.import("threading")?;
    let current = threading.call_method0("current_thread")?;
    let main = threading.call_method0("main_thread")?;
    Ok(current.is(&main))
}

/// Runs `work` on a thread of its own while the calling thread (Python's main thread when
/// `main`) looks for Ctrl-C every [`SIGNAL_INTERVAL`]. On Ctrl-C, `stop` is set (`work`
/// looks at it between pieces of work and returns early) and the signal handler's
/// exception (KeyboardInterrupt) is returned once `work` has returned. Call it without
/// the GIL.
pub fn watched<T: Send>(
    main: bool,
    stop: &AtomicBool,
    work: impl FnOnce() -> T + Send,
) -> Result<T, PyErr> {
    let mut interrupt = Interrupt::new(main);
    std::thread::scope(|scope| {
        let worker = scope.spawn(work);
        while !worker.is_finished() {
            std::thread::park_timeout(Duration::from_millis(20));
            if interrupt.check() {
                stop.store(true, Ordering::SeqCst);
            }
        }
        let out = worker
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        match interrupt.raised {
            Some(e) => Err(e),
            None => Ok(out),
        }
    })
}

/// Looks for Ctrl-C every [`SIGNAL_INTERVAL`] on the main thread, holding the GIL only
/// for that moment; the exception raised by the signal handler is kept.
pub struct Interrupt {
    main: bool,
    last: Instant,
    /// The exception of the signal handler (KeyboardInterrupt), once it ran.
    pub raised: Option<PyErr>,
}

impl Interrupt {
    /// A watcher for the calling thread.
    pub fn new(main: bool) -> Self {
        Self {
            main,
            last: Instant::now(),
            raised: None,
        }
    }

    /// Runs the pending signal handlers if it is time; true if one raised.
    pub fn check(&mut self) -> bool {
        if self.raised.is_some() {
            return true;
        }
        if !self.main || self.last.elapsed() < SIGNAL_INTERVAL {
            return false;
        }
        self.last = Instant::now();
        if let Err(e) = Python::attach(|py| py.check_signals()) {
            self.raised = Some(e);
        }
        self.raised.is_some()
    }
}

impl Observer for Interrupt {
    fn step(&mut self, _: &Record) -> ControlFlow<()> {
        if self.check() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

/// A flight: its trajectory, summary and resolved configuration, as `vinsect run` writes
/// them.
#[pyclass(frozen, module = "vinsect")]
pub struct Run {
    trajectory: Py<PyDict>,
    summary: Py<PyAny>,
    config: Py<PyAny>,
    records: Vec<Record>,
    /// With `sim.every_substep`: the columns of `trajectory_substeps.csv`.
    substeps_columns: Option<Py<PyDict>>,
    /// With `sim.every_substep`: every integrator step (docs/model.md §9.2).
    substeps: Option<Vec<Substep>>,
    summary_text: String,
    scenario_text: String,
    /// The flight failed part-way (the files are the CLI's `.partial` ones).
    partial: bool,
}

/// Everything of a flight computed without the GIL.
struct Flown {
    records: Vec<Record>,
    substeps: Option<Vec<Substep>>,
    summary: serde_json::Value,
    resolved: Config,
    error: Option<ScenarioError>,
    interrupted: Option<PyErr>,
    phi_bar_deg: f64,
}

/// The values of `trajectory_substeps.csv`'s columns in one substep, as its writer computes
/// them.
fn substep_row(s: &Substep) -> [f64; 9] {
    [
        s.t,
        s.state[0],
        s.state[1],
        s.state[2],
        s.state[3],
        s.force.x,
        s.force.y,
        s.flap.to_degrees(),
        s.feather.to_degrees(),
    ]
}

impl Run {
    fn new(py: Python<'_>, flown: Flown) -> PyResult<Self> {
        let names: Vec<&str> = TRAJECTORY_HEADER.split(',').collect();
        let trajectory = column_dict(py, names.iter().copied(), &flown.records, trajectory_values)?;
        let saturated: Vec<bool> = flown.records.iter().map(|r| r.saturated).collect();
        trajectory.set_item(names[11], PyArray1::from_vec(py, saturated))?;
        let summary_text = format!(
            "{}\n",
            serde_json::to_string_pretty(&flown.summary).expect("JSON serialises")
        );
        let substeps_columns = match &flown.substeps {
            None => None,
            Some(subs) => {
                Some(column_dict(py, SUBSTEPS_HEADER.split(','), subs, substep_row)?.unbind())
            }
        };
        Ok(Self {
            trajectory: trajectory.unbind(),
            substeps_columns,
            substeps: flown.substeps,
            summary: json_to_py(py, &flown.summary)?.unbind(),
            config: config_to_py(py, &flown.resolved)?.unbind(),
            scenario_text: scenario_toml(&flown.resolved),
            records: flown.records,
            summary_text,
            partial: flown.error.is_some(),
        })
    }

    /// The files of this run: (name, contents), as `vinsect run` writes them.
    fn files(&self) -> Vec<(&'static str, String)> {
        let csv = trajectory_csv(&self.records);
        let substeps = self.substeps.as_deref().map(substeps_csv);
        let mut files = if self.partial {
            vec![
                ("trajectory.partial.csv", csv),
                ("summary.partial.json", self.summary_text.clone()),
            ]
        } else {
            vec![
                ("trajectory.csv", csv),
                ("summary.json", self.summary_text.clone()),
                ("scenario.toml", self.scenario_text.clone()),
            ]
        };
        if let Some(text) = substeps {
            let name = if self.partial {
                "trajectory_substeps.partial.csv"
            } else {
                "trajectory_substeps.csv"
            };
            files.insert(1, (name, text));
        }
        files
    }
}

#[pymethods]
impl Run {
    /// The trajectory: one 1-D `numpy.ndarray` per column of `trajectory.csv`, one entry
    /// per step (the state at its start and what acts during it). `t_s` (s), `x_m`, `y_m`
    /// (m), `vx_m_s`, `vy_m_s` (m/s), `theta_deg`, `phi_deg` (degrees, the applied
    /// inputs), `p_n`, `h_n` (N, per wing, with the added-mass term), `target_x_m`,
    /// `target_y_m` (m) are float64; `saturated` (a clamp acted) is bool.
    #[getter]
    fn trajectory(&self, py: Python<'_>) -> Py<PyDict> {
        self.trajectory.clone_ref(py)
    }

    /// With `sim.every_substep = true` (resolved mode, docs/model.md §9.2): one 1-D float64
    /// `numpy.ndarray` per column of `trajectory_substeps.csv`, one entry per integrator
    /// step (N_τ per wing beat): `t_s` (s), `x_m`, `y_m` (m), `vx_m_s`, `vy_m_s` (m/s) the
    /// state at the step's start, `p_n`, `h_n` (N, per wing, the instantaneous force with
    /// the added-mass term), `phi_w_deg`, `alpha_prime_deg` (degrees). None otherwise.
    #[getter]
    fn substeps(&self, py: Python<'_>) -> Option<Py<PyDict>> {
        self.substeps_columns.as_ref().map(|d| d.clone_ref(py))
    }

    /// `summary.json` as a dict (equal to `json.load` of the CLI's file).
    #[getter]
    fn summary(&self, py: Python<'_>) -> Py<PyAny> {
        self.summary.clone_ref(py)
    }

    /// The resolved configuration as a nested dict (`scenario.toml`: every key, with the
    /// defaults that depend on other keys written out); `vinsect.run(run.config)` repeats
    /// the flight exactly.
    #[getter]
    fn config(&self, py: Python<'_>) -> Py<PyAny> {
        self.config.clone_ref(py)
    }

    /// Number of steps flown.
    fn __len__(&self) -> usize {
        self.records.len()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let s = self.summary.bind(py);
        let get = |k: &str| {
            s.get_item(k)
                .map_or_else(|_| "?".to_string(), |v| v.to_string())
        };
        format!(
            "<vinsect.Run {} ({}): {} steps, final distance {} m, settle time {} s{}>",
            get("scenario"),
            get("kind"),
            self.records.len(),
            get("final_distance_m"),
            get("settle_time_s"),
            if self.partial { ", failed" } else { "" }
        )
    }

    /// The trajectory as a `pandas.DataFrame` (needs pandas, which vinsect does not
    /// require).
    fn to_pandas(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let pandas = py.import("pandas").map_err(|_| {
            PyImportError::new_err("Run.to_pandas needs pandas: pip install pandas")
        })?;
        Ok(pandas
            .call_method1("DataFrame", (self.trajectory.bind(py),))?
            .unbind())
    }

    /// Writes the CLI's files into `dir` (created if missing) as `vinsect run --out DIR`
    /// writes them, byte for byte and as one set (all of them replaced at once, under the
    /// folder's lock): `trajectory.csv`, `summary.json` and `scenario.toml` (and with
    /// `sim.every_substep`, `trajectory_substeps.csv`); for a flight that failed part-way
    /// (`ModelError.run`), `trajectory.partial.csv` and `summary.partial.json` (and
    /// `trajectory_substeps.partial.csv`) beside the last complete run's files. A folder
    /// that holds the outputs of `vinsect sweep`, `vinsect envelope` or `vinsect wingbeat`
    /// is refused (`ConfigError`, key `dir`).
    fn save(&self, py: Python<'_>, dir: PathBuf) -> PyResult<()> {
        let files = self.files();
        let partial = self.partial;
        py.detach(|| publish_run(&dir, &files, partial))
            .map_err(|e| folder_failure(e).into())
    }
}

/// Publishes a run's `files` into output folder `dir` as one set, as `vinsect run --out
/// DIR` does (`vinsect_scenario::folder`): under the folder's lock, refusing a folder that
/// holds another kind of output; a failed flight's partial files beside the last complete
/// run's.
fn publish_run(dir: &Path, files: &[(&str, String)], partial: bool) -> Result<(), SaveError> {
    check_dir_name(dir)?;
    Outputs::Run.check(dir, "dir")?;
    let set = Staging::new(dir, "dir")?;
    for (name, text) in files {
        set.write(name, text)?;
    }
    set.publish(if partial {
        SetKind::Partial
    } else {
        SetKind::Complete
    })?;
    Ok(())
}

/// Why a `save(dir)` failed.
#[derive(Debug)]
pub enum SaveError {
    /// The folder cannot be written, or holds another kind of output.
    Folder(FolderError),
    /// An I/O failure outside the folder protocol (the message).
    Io(String),
}

impl From<FolderError> for SaveError {
    fn from(e: FolderError) -> Self {
        Self::Folder(e)
    }
}

/// A failed save as the exception to raise: `ConfigError` (key `dir`) for a folder that
/// holds another command's outputs, `OSError` for the rest.
pub fn folder_failure(e: SaveError) -> Failure {
    match e {
        SaveError::Folder(FolderError::OtherKind(message)) => {
            Failure::config(message, "dir".to_string())
        }
        SaveError::Folder(e) => Failure::Py(PyOSError::new_err(e.to_string())),
        SaveError::Io(message) => Failure::Py(PyOSError::new_err(message)),
    }
}

/// Refuses an empty folder name, which would write into the working folder unasked.
fn check_dir_name(dir: &Path) -> Result<(), SaveError> {
    if dir.as_os_str().is_empty() {
        return Err(SaveError::Io(
            "the folder name is empty: give a folder (\".\" for the working folder)".into(),
        ));
    }
    Ok(())
}

/// Writes the files of a table output (`kind`: a sweep's or an envelope's) into `dir`, as
/// the CLI does: under the folder's lock, refusing a folder that holds another kind of
/// output, each file replaced atomically.
pub fn save_table(dir: &Path, kind: Outputs, files: &[(&str, String)]) -> Result<(), SaveError> {
    check_dir_name(dir)?;
    kind.check(dir, "dir")?;
    let _lock = FolderLock::exclusive(dir, "python", Busy::Wait(RUN_LOCK_WAIT))?;
    // Again under the lock: another kind of output may have arrived meanwhile.
    kind.check(dir, "dir")?;
    let files: Vec<(&str, &str)> = files.iter().map(|(n, t)| (*n, t.as_str())).collect();
    Ok(write_atomically(dir, &files)?)
}

/// The configuration of a run: `config` or `preset` (neither: the paper's point-to-point
/// preset), the overrides, then the duration; and the folder that `control.envelope_file`
/// is relative to (the scenario file's, else the working folder, as for the CLI).
fn run_config(
    config: Option<&Bound<'_, PyAny>>,
    preset: Option<&str>,
    duration: Option<f64>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> Result<(Config, PathBuf), Failure> {
    let mut folder = PathBuf::new();
    let base = match (config, preset) {
        (Some(_), Some(_)) => {
            return Err(Failure::config(
                "give a `config` or a `preset`, not both",
                Some("preset".to_string()),
            ));
        }
        (Some(c), None) => {
            let source = Source::from_py(c, "config")?;
            if let Source::File(p) = &source {
                folder = p.parent().map(Path::to_path_buf).unwrap_or_default();
            }
            config_from(source)?
        }
        (None, Some(name)) => load_preset(name)?,
        (None, None) => presets::load(presets::DEFAULT_PRESET)?,
    };
    let mut config = with_overrides(base, overrides)?;
    if let Some(d) = duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(ConfigError::invalid("duration", d, "finite and > 0 s").into());
        }
        config.sim.duration_s = Some(d);
        config.validate()?;
    }
    Ok((config, folder))
}

/// The envelope that `control.envelope_file` names (relative to `folder`) with the
/// `scenario.toml` beside it, for a `gain = "scheduled"` flight (as `vinsect run` reads
/// it, `vinsect_scenario::input::read_envelope`); None without the key or with another
/// gain.
pub fn load_envelope(config: &Config, folder: &Path) -> Result<Option<Envelope>, Failure> {
    read_envelope(config, folder).map_err(|e| match e {
        EnvelopeFileError::Read { path, source, .. } => read_failure(&path, source),
        EnvelopeFileError::Invalid { path, source } => {
            Failure::from(source).in_file(&path.display().to_string())
        }
    })
}

/// The preset `name`; an unknown name is an error naming the key `preset`.
pub fn load_preset(name: &str) -> Result<Config, Failure> {
    presets::load(name).map_err(|e| {
        if presets::text(name).is_some() {
            return e.into();
        }
        let names: Vec<&str> = presets::PRESETS.iter().map(|p| p.0).collect();
        ConfigError::invalid("preset", name, format!("one of {names:?}")).into()
    })
}

/// What a flight from Python observes: Ctrl-C, and with `sim.every_substep` the substeps.
struct Watch {
    interrupt: Interrupt,
    substeps: Option<Vec<Substep>>,
}

impl Observer for Watch {
    fn step(&mut self, record: &Record) -> ControlFlow<()> {
        self.interrupt.step(record)
    }

    fn substep(&mut self, substep: &Substep) -> ControlFlow<()> {
        if let Some(s) = &mut self.substeps {
            s.push(*substep);
        }
        ControlFlow::Continue(())
    }
}

/// Assembles and flies `config` as `vinsect run` does, watching for Ctrl-C.
fn fly(config: &Config, envelope: Option<Envelope>, main: bool) -> Result<Flown, ScenarioError> {
    let mut builder = Simulation::builder(config)?;
    if let Some(envelope) = envelope {
        builder = builder.envelope(envelope);
    }
    let mut sim = builder.build()?;
    let mut watch = Watch {
        interrupt: Interrupt::new(main),
        substeps: sim.config().sim.every_substep.then(Vec::new),
    };
    let run = sim.run_observed(&mut watch, true);
    let Watch {
        interrupt,
        substeps,
    } = watch;
    let summary = summary_json(&sim, &run, &provenance());
    Ok(Flown {
        records: run.flight.records,
        substeps,
        summary,
        resolved: sim.config().clone(),
        error: run.flight.error,
        interrupted: interrupt.raised,
        phi_bar_deg: sim.design().trim.phi.to_degrees(),
    })
}

/// Flies a scenario: the closed loop of the LQR at the hover trim (paper §3), exactly as
/// `vinsect run` does.
///
/// `config` is a path (`str` or `os.PathLike`), TOML text (a `str` with a newline or an
/// `=`) or a nested dict in the scenario schema (`vinsect.default_config()`); `preset`
/// names an embedded preset (`vinsect.presets()`); with neither, the paper's
/// point-to-point flight. `duration` (s) overrides `sim.duration_s`. Keyword overrides
/// use the dotted keys of sweep files, `**{"insect.mass_kg": 1.5e-6}`, or `__` for the
/// dot, `insect__mass_kg=1.5e-6`; angles in `_deg` keys are degrees, everything else SI.
///
/// The GIL is released during the flight; Ctrl-C stops it (KeyboardInterrupt).
///
/// Raises `ConfigError` (invalid input, naming the key) or `ModelError` (no hover trim,
/// no stabilising gain, a diverging flight; its `run` holds the steps before it).
#[pyfunction]
#[pyo3(signature = (config=None, *, preset=None, duration=None, **overrides))]
pub fn run(
    py: Python<'_>,
    config: Option<&Bound<'_, PyAny>>,
    preset: Option<&str>,
    duration: Option<f64>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<Run> {
    let (config, folder) = run_config(config, preset, duration, overrides)?;
    let envelope = load_envelope(&config, &folder)?;
    let main = on_main_thread(py)?;
    let flown = py
        .detach(|| fly(&config, envelope, main))
        .map_err(Failure::from)?;
    if let Some(e) = flown.interrupted {
        return Err(e);
    }
    if flown.phi_bar_deg > 90.0 {
        PyErr::warn(
            py,
            py.get_type::<PyUserWarning>().as_any(),
            &std::ffi::CString::new(format!(
                "the hover trim phi_bar = {:.2} deg exceeds 90 deg: the wings would sweep past each other \
                 (the insect is heavy for its wing; see docs/model.md)",
                flown.phi_bar_deg
            ))
            .expect("no NUL in the message"),
            1,
        )?;
    }
    let failed = flown.error.clone();
    let run = Run::new(py, flown)?;
    if let Some(e) = failed {
        let steps = run.records.len();
        return Err(Failure::Model {
            message: format!("{e}; the {steps} steps before it are in the exception's `run`"),
            run: Some(Py::new(py, run)?),
        }
        .into());
    }
    Ok(run)
}

//! The subcommands.

use std::path::PathBuf;

use clap::Args;
use nalgebra::Vector2;
use serde_json::json;
use vinsect_scenario::background::observe_on_thread;
use vinsect_scenario::config::SimMode;
use vinsect_scenario::output::{
    Columns, Provenance, TrajectoryWriter, design_json, scenario_toml, summary_json,
};
use vinsect_scenario::within::SubstepWriter;
use vinsect_scenario::{
    Config, ConfigError, ScenarioError, Simulation, build, config::DEFAULTS_TOML, presets,
};

use crate::error::CliError;
use crate::output::{csv_io, errln, outln, print_json, read_error, read_text};
use vinsect_scenario::folder::{Outputs, SetKind, Staging, WriteBehind, write_synced};
use vinsect_scenario::input::{Kind, TableFileError};

/// Loads the configuration from `--config FILE`, or the defaults.
pub(crate) fn load_config(path: Option<&PathBuf>) -> Result<Config, CliError> {
    match path {
        Some(p) => {
            let text = read_text(p, Kind::CONFIG)?;
            let mut config: Config = vinsect_scenario::validate::from_toml(&text)
                .map_err(|e| CliError::config_in(p, e))?;
            resolve_files(&mut config, p)?;
            config.validate().map_err(|e| CliError::config_in(p, e))?;
            Ok(config)
        }
        None => Ok(Config::default()),
    }
}

/// Resolves the files the scenario file names, relative to its folder
/// (`vinsect_scenario::input::resolve_files`: the beat table read, the envelope's path
/// made absolute); errors name the file and line.
fn resolve_files(config: &mut Config, scenario: &std::path::Path) -> Result<(), CliError> {
    let folder = scenario.parent().unwrap_or(std::path::Path::new(""));
    vinsect_scenario::input::resolve_files(config, folder).map_err(|e| match e {
        TableFileError::Read { path, source } => {
            read_error(&path, source).naming("read the `wing.kinematics.table_file`")
        }
        TableFileError::Invalid(e) => CliError::config_in(scenario, e),
    })
}

/// Cycle-averaged aerodynamic force of one wing at a flight condition, with zero body
/// acceleration (docs/model.md §3.4).
#[derive(Debug, Args)]
pub struct ForcesArgs {
    #[command(flatten)]
    pub at: ConditionArgs,
    /// Print exactly a JSON object {"p_n": …, "h_n": …} (newtons, per wing).
    #[arg(long)]
    pub json: bool,
}

/// A flight condition and the model it is evaluated with (`vinsect forces`, `vinsect
/// wingbeat`).
#[derive(Debug, Args)]
pub struct ConditionArgs {
    /// Stroke angle θ (degrees); positive tilts the force toward +x.
    #[arg(long, allow_hyphen_values = true)]
    pub theta_deg: f64,
    /// Stroke amplitude φ (degrees), the half-amplitude of the flapping angle.
    #[arg(long, allow_hyphen_values = true)]
    pub phi_deg: f64,
    /// Horizontal body velocity ẋ (m/s).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub vx: f64,
    /// Vertical body velocity ẏ (m/s, positive up).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub vy: f64,
    /// Scenario file (TOML) for the insect, wing, air and aero sections; defaults if absent.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
}

impl ConditionArgs {
    /// Checks the condition: the ranges of the input limits (control.theta_*_deg,
    /// control.phi_*_deg) and of scenario.start_velocity.
    pub fn check(&self) -> Result<(), CliError> {
        check_condition(self.theta_deg, self.phi_deg, self.vx, self.vy)
    }
}

/// Checks a flight condition given as `--theta-deg`, `--phi-deg`, `--vx`, `--vy`.
fn check_condition(theta_deg: f64, phi_deg: f64, vx: f64, vy: f64) -> Result<(), CliError> {
    let flags = ["--theta-deg", "--phi-deg", "--vx", "--vy"];
    for ((flag, v), (_, lo, hi, unit)) in flags
        .into_iter()
        .zip([theta_deg, phi_deg, vx, vy])
        .zip(vinsect_scenario::validate::CONDITION_RANGES)
    {
        if !(v.is_finite() && (lo..=hi).contains(&v)) {
            return Err(CliError::Input(format!(
                "invalid value for {flag}: {v:?} (accepted: a number in [{lo}, {hi}] {unit})"
            )));
        }
    }
    Ok(())
}

/// `vinsect forces`.
pub fn forces(args: &ForcesArgs) -> Result<(), CliError> {
    args.at.check()?;
    let config = load_config(args.at.config.as_ref())?;
    let aero = build::aero_model(&config)?;
    let v = Vector2::new(args.at.vx, args.at.vy);
    let f = aero.wing_force(
        v,
        args.at.theta_deg.to_radians(),
        args.at.phi_deg.to_radians(),
    );
    if !(f.x.is_finite() && f.y.is_finite()) {
        return Err(CliError::Model(format!(
            "the force at theta = {} deg, phi = {} deg, v = ({}, {}) m/s is not finite: P = {:?} N, H = {:?} N",
            args.at.theta_deg, args.at.phi_deg, args.at.vx, args.at.vy, f.x, f.y
        )));
    }
    if args.json {
        print_json(&json!({ "p_n": f.x, "h_n": f.y }))?;
    } else {
        outln!("cycle-averaged force per wing (zero body acceleration)")?;
        outln!(
            "  theta = {} deg, phi = {} deg, v = ({}, {}) m/s",
            args.at.theta_deg,
            args.at.phi_deg,
            args.at.vx,
            args.at.vy
        )?;
        outln!("  P (horizontal, +x forward) = {:>14.6e} N", f.x)?;
        outln!("  H (vertical, +y up)        = {:>14.6e} N", f.y)?;
        outln!(
            "  both wings: 2H / (m g)     = {:>14.6}",
            2.0 * f.y / (config.insect.mass_kg * config.insect.gravity_m_s2)
        )?;
    }
    Ok(())
}

/// Hover trim (docs/model.md §5.1): θ̄ = 0 and the smallest φ̄ within the φ limits with
/// 2H = m g.
#[derive(Debug, Args)]
pub struct HoverArgs {
    /// Scenario file (TOML); defaults if absent.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Print a JSON object (angles in degrees, forces in N, matrices in SI units).
    #[arg(long)]
    pub json: bool,
}

/// `vinsect hover`.
pub fn hover(args: &HoverArgs) -> Result<(), CliError> {
    let config = load_config(args.config.as_ref())?;
    let sim = Simulation::new(&config)?;
    let d = sim.design();
    if args.json {
        return print_json(&design_json(d));
    }
    outln!("hover trim (docs/model.md 5.1)")?;
    outln!("  theta_bar = {:.6} deg", d.trim.theta.to_degrees())?;
    outln!("  phi_bar   = {:.9} deg", d.trim.phi.to_degrees())?;
    outln!(
        "  2H - m g  = {:.3e} N (weight {:.6e} N)",
        d.trim.lift_residual,
        sim.plant().weight()
    )?;
    outln!("linearisation at the trim, X = (y, vy, x, vx) in m, m/s; U = (theta, phi) in rad")?;
    print_matrix("A (1/s, 1/s^2)", &vinsect_scenario::hover::rows(&d.a))?;
    print_matrix("B (m/s^2/rad)", &vinsect_scenario::hover::rows(&d.b))?;
    outln!("optimal regulator, U = -K X (Q, R from [control])")?;
    print_matrix("K", &vinsect_scenario::hover::rows(&d.care.k))?;
    print_matrix("P", &vinsect_scenario::hover::rows(&d.care.p))?;
    outln!("  closed-loop eigenvalues (1/s):")?;
    for [re, im] in &d.care.closed_loop_eigenvalues {
        outln!("    {re:+.6e} {im:+.6e}i")?;
    }
    outln!("  CARE relative residual = {:.3e}", d.care.residual)
}

pub(crate) fn print_matrix(name: &str, rows: &[Vec<f64>]) -> Result<(), CliError> {
    outln!("  {name}:")?;
    for r in rows {
        let cells: Vec<String> = r.iter().map(|v| format!("{v:>13.6e}")).collect();
        outln!("    [{}]", cells.join(" "))?;
    }
    Ok(())
}

/// List the scenario presets embedded in the binary.
#[derive(Debug, Args)]
pub struct PresetsArgs {}

/// `vinsect presets`.
pub fn presets(_: &PresetsArgs) -> Result<(), CliError> {
    for (name, _) in presets::PRESETS {
        outln!("{name:<22} {}", presets::describe(name))?;
    }
    Ok(())
}

/// Print configuration references.
#[derive(Debug, Args)]
pub struct ConfigArgs {
    /// Print a complete scenario file with every key, its unit and its default.
    #[arg(long, required = true)]
    pub defaults: bool,
}

/// `vinsect config --defaults`.
pub fn config(_: &ConfigArgs) -> Result<(), CliError> {
    crate::output::write_stdout(format_args!("{DEFAULTS_TOML}"))
}

/// Solve a continuous-time algebraic Riccati equation AᵀP + PA + Q − PBR⁻¹BᵀP = 0.
#[derive(Debug, Args)]
pub struct CareArgs {
    /// JSON file with an object {"a", "b", "q", "r"}: row-major arrays of arrays
    /// (n×n, n×m, n×n, m×m).
    #[arg(long, value_name = "FILE.json")]
    pub input: PathBuf,
    /// Print a JSON object {"p", "k", "residual", "closed_loop_eigenvalues"}.
    #[arg(long)]
    pub json: bool,
    /// Largest number of states n (and of inputs m) accepted: the time grows as n³ and the
    /// memory as n² (n = 500: ≈ 5 s; n = 1000: ≈ 45 s and 0.5 GB).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_CARE_N)]
    pub max_n: usize,
}

/// Default of `care --max-n`.
pub const DEFAULT_MAX_CARE_N: usize = 500;

/// The size guard of `care --input` (bytes) for matrices of at most `max_n` rows and
/// columns: four matrices of max_n² numbers at 64 bytes each (a double printed in full
/// with its separator and indentation takes ≤ 30), at least the guard of a configuration
/// (64 MiB, which covers the default n ≤ 500).
fn care_input_limit(max_n: usize) -> u64 {
    let n = max_n as u64;
    n.saturating_mul(n)
        .saturating_mul(4 * 64)
        .max(vinsect_scenario::input::MAX_CONFIG_BYTES)
}

/// The keys of a CARE problem file.
const CARE_KEYS: [&str; 4] = ["a", "b", "q", "r"];

/// Matrix `key` of a CARE problem: rows × columns and the entries, row-major.
fn json_matrix(
    v: &serde_json::Map<String, serde_json::Value>,
    key: &str,
) -> Result<(usize, usize, Vec<f64>), CliError> {
    let bad = |why: String| CliError::Input(format!("`{key}` {why}"));
    let rows = v
        .get(key)
        .ok_or_else(|| bad("is missing".into()))?
        .as_array()
        .ok_or_else(|| bad("is not an array of rows".into()))?;
    let ncols = rows.first().and_then(|r| r.as_array()).map_or(0, Vec::len);
    let mut data = Vec::with_capacity(rows.len() * ncols);
    for (i, row) in rows.iter().enumerate() {
        let row = row
            .as_array()
            .ok_or_else(|| bad(format!("row {i} is not an array")))?;
        if row.len() != ncols {
            return Err(bad(format!(
                "row {i} has length {}, expected {ncols} (the length of row 0)",
                row.len()
            )));
        }
        for (j, x) in row.iter().enumerate() {
            data.push(
                x.as_f64()
                    .ok_or_else(|| bad(format!("entry ({i}, {j}) is not a number")))?,
            );
        }
    }
    if rows.is_empty() || ncols == 0 {
        return Err(bad("is empty".into()));
    }
    Ok((rows.len(), ncols, data))
}

/// `vinsect care`.
pub fn care(args: &CareArgs) -> Result<(), CliError> {
    let text = read_text(&args.input, Kind::Config(care_input_limit(args.max_n)))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|source| CliError::Json {
        path: args.input.clone(),
        source,
    })?;
    let in_file = |msg: String| CliError::Input(format!("{}: {msg}", args.input.display()));
    let obj = v
        .as_object()
        .ok_or_else(|| in_file("not a JSON object {\"a\", \"b\", \"q\", \"r\"}".into()))?;
    if let Some(k) = obj.keys().find(|k| !CARE_KEYS.contains(&k.as_str())) {
        return Err(in_file(format!(
            "unknown key `{}` (accepted: `a`, `b`, `q`, `r`)",
            vinsect_scenario::validate::shorten(k)
        )));
    }
    let mut m = Vec::with_capacity(4);
    for key in CARE_KEYS {
        m.push(json_matrix(obj, key).map_err(|e| in_file(e.to_string()))?);
    }
    let (n, nb) = (m[0].0, m[1].1);
    // Each matrix's shape against A's size n and B's column count: the key, its shape and
    // the shape expected.
    for (key, (rows, cols, _), expected, why) in [
        ("a", &m[0], (n, n), "square"),
        ("b", &m[1], (n, nb), "as many rows as `a`"),
        ("q", &m[2], (n, n), "the size of `a`"),
        ("r", &m[3], (nb, nb), "square, the column count of `b`"),
    ] {
        if (*rows, *cols) != expected {
            return Err(in_file(format!(
                "`{key}` is {rows}×{cols}, expected {}×{} ({why})",
                expected.0, expected.1
            )));
        }
    }
    if n > args.max_n || nb > args.max_n {
        return Err(in_file(format!(
            "n = {n} states and m = {nb} inputs: more than --max-n {} (the time grows as n^3; pass --max-n {} to solve it anyway)",
            args.max_n,
            n.max(nb)
        )));
    }
    let mat = |(rows, cols, data): &(usize, usize, Vec<f64>)| {
        faer::Mat::from_fn(*rows, *cols, |i, j| data[i * cols + j])
    };
    let (a, b, q, r) = (mat(&m[0]), mat(&m[1]), mat(&m[2]), mat(&m[3]));
    let sol = vinsect_lqr::solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).map_err(
        |source| CliError::Care {
            path: args.input.clone(),
            source,
        },
    )?;
    let rows = |m: &faer::Mat<f64>| vinsect_scenario::hover::rows(m);
    let out = json!({
        "p": rows(&sol.p),
        "k": rows(&sol.k),
        "residual": sol.residual,
        "closed_loop_eigenvalues": sol.closed_loop_eigenvalues,
        "newton_steps": sol.diagnostics.newton_steps,
    });
    if args.json {
        print_json(&out)?;
    } else {
        print_matrix("P", &rows(&sol.p))?;
        print_matrix("K (U = -K X)", &rows(&sol.k))?;
        outln!("  closed-loop eigenvalues:")?;
        for [re, im] in &sol.closed_loop_eigenvalues {
            outln!("    {re:+.6e} {im:+.6e}i")?;
        }
        outln!(
            "  relative residual = {:.3e} ({} Newton steps)",
            sol.residual,
            sol.diagnostics.newton_steps
        )?;
    }
    Ok(())
}

/// Fly a scenario: the closed loop of the LQR at the hover trim (paper section 3).
///
/// Writes DIR/trajectory.csv (one row per step, streamed to disk as the flight goes),
/// DIR/summary.json and DIR/scenario.toml (the fully resolved configuration), published
/// together: a reader sees all old or all new files, never a mix, and concurrent runs into
/// one folder take turns. A diverging flight writes DIR/trajectory.partial.csv and
/// DIR/summary.partial.json instead (earlier complete outputs stay) and exits with code 3.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario file (TOML). Without it (and without --preset) the paper's point-to-point
    /// preset runs.
    pub scenario: Option<PathBuf>,
    /// A preset embedded in the binary (see `vinsect presets`).
    #[arg(long, conflicts_with = "scenario")]
    pub preset: Option<String>,
    /// Output folder (default: runs/<scenario name>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Override the duration D (s).
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Override `sim.mode`: "averaged" (the cycle-averaged force) or "resolved" (the
    /// instantaneous force within each beat, the controller once per beat).
    #[arg(long, value_name = "MODE", value_parser = ["averaged", "resolved"])]
    pub mode: Option<String>,
    /// Resolved mode: also write DIR/trajectory_substeps.csv, one row per integrator step
    /// (sets `sim.every_substep`).
    #[arg(long)]
    pub every_substep: bool,
    /// Print summary.json to stdout.
    #[arg(long)]
    pub json: bool,
}

/// The provenance of this binary.
pub fn provenance() -> Provenance {
    Provenance {
        version: env!("CARGO_PKG_VERSION").into(),
        git_revision: env!("VINSECT_GIT_REVISION").into(),
    }
}

/// `vinsect run`.
pub fn run(args: &RunArgs) -> Result<(), CliError> {
    let mut config = match (&args.scenario, &args.preset) {
        (Some(p), _) => load_config(Some(p))?,
        (None, Some(name)) => presets::load(name)?,
        (None, None) => presets::load(presets::DEFAULT_PRESET)?,
    };
    // `control.envelope_file` is relative to the scenario file's folder.
    let base = args
        .scenario
        .as_ref()
        .and_then(|p| p.parent())
        .map_or_else(PathBuf::new, std::path::Path::to_path_buf);
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(ConfigError::invalid("--duration", d, "finite and > 0 s").into());
        }
        config.sim.duration_s = Some(d);
    }
    match args.mode.as_deref() {
        Some("resolved") => config.sim.mode = SimMode::Resolved,
        Some(_) => config.sim.mode = SimMode::Averaged,
        None => {}
    }
    config.sim.every_substep |= args.every_substep;
    // A value a flag set is refused by the flag and the key (`--duration`, not only
    // `sim.duration_s`).
    let mut builder = Simulation::builder(&config).map_err(|e| {
        let ScenarioError::Config(ConfigError::Invalid {
            key,
            value,
            accepted,
        }) = e
        else {
            return CliError::from(e);
        };
        let flag = match key.as_str() {
            "sim.duration_s" if args.duration.is_some() => Some("--duration"),
            "sim.every_substep" if args.every_substep => Some("--every-substep"),
            "sim.mode" if args.mode.is_some() => Some("--mode"),
            _ => None,
        };
        let e = match flag {
            Some(flag) => ConfigError::Invalid {
                key: flag.to_string(),
                value,
                accepted: format!("{accepted}; {flag} sets `{key}`"),
            },
            None => ConfigError::Invalid {
                key,
                value,
                accepted,
            },
        };
        CliError::from(ScenarioError::Config(e))
    })?;
    if config.control.gain == vinsect_scenario::config::GainKind::Scheduled
        && let Some(envelope) = crate::envelope::load(&config, &base)?
    {
        builder = builder.envelope(envelope);
    }
    let mut sim = builder.build()?;
    for w in sim.config().warnings() {
        errln!("warning: {w}");
    }
    let phi_bar_deg = sim.design().trim.phi.to_degrees();
    if phi_bar_deg > 90.0 {
        errln!(
            "warning: the hover trim phi_bar = {phi_bar_deg:.2} deg exceeds 90 deg: the wings would sweep past each other \
             (the insect is heavy for its wing; see docs/model.md)"
        );
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(&sim.config().scenario.name));
    Outputs::Run.check(&out, "--out")?;
    // The new set is written where no reader looks, the trajectory streamed to it.
    let set = Staging::new(&out, "--out")?;
    let traj_path = set.path("trajectory.csv");
    let write_err = |e: std::io::Error| CliError::io("write", &traj_path, e);
    let file =
        std::io::BufWriter::with_capacity(1 << 16, WriteBehind::new(set.create("trajectory.csv")?));
    let mut writer = TrajectoryWriter::with_columns(file, Columns::of(sim.config()))
        .map_err(|e| write_err(csv_io(e)))?;
    // scenario.toml is known before the flight: written and fsynced beside it (a thread
    // that mostly waits for the disk), joined before the set is published.
    let toml_path = set.path("scenario.toml");
    let toml_text = scenario_toml(sim.config());
    let toml = Joined::spawn(move || write_synced(&toml_path, &toml_text));
    // The CSV rows are formatted and written on a thread of their own (the other core),
    // while the flight goes on (vinsect_scenario::background).
    let every_substep = sim.config().sim.every_substep;
    let (run, writer) = if every_substep {
        // Resolved mode (docs/model.md §9.2): every integrator step streamed to
        // trajectory_substeps.csv of the same set, the beats to trajectory.csv.
        let sub_path = set.path("trajectory_substeps.csv");
        let sub_err = |e: std::io::Error| CliError::io("write", &sub_path, e);
        let sub_file = std::io::BufWriter::with_capacity(
            1 << 16,
            WriteBehind::new(set.create("trajectory_substeps.csv")?),
        );
        let subs = SubstepWriter::new(sub_file, &mut writer).map_err(|e| sub_err(csv_io(e)))?;
        let (run, subs) = observe_on_thread(subs, true, |obs| sim.run_observed(obs, false));
        let sub_file = subs.finish().map_err(|e| sub_err(csv_io(e)))?;
        // Its last fsync stays here: beside the trajectory's it gained ≈ 0.7 ms of 330
        // (the disk does one after the other; docs/performance.md).
        sub_file
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|f| f.sync_all())
            .map_err(sub_err)?;
        (run, writer)
    } else {
        observe_on_thread(writer, false, |obs| sim.run_observed(obs, false))
    };
    // The trajectory's last rows and its fsync go on beside the summary's text and files
    // (each fsync is a wait for the disk); it is joined before anything is renamed or
    // published.
    let trajectory = Joined::spawn(move || -> std::io::Result<()> {
        let file = writer.finish().map_err(csv_io)?;
        file.into_inner().map_err(|e| e.into_error())?.sync_all()
    });
    let trajectory_written = move || trajectory.join().map_err(write_err);
    let summary = summary_json(&sim, &run, &provenance());
    let flight = &run.flight;
    let summary_text = format!(
        "{}\n",
        serde_json::to_string_pretty(&summary).expect("JSON serialises")
    );
    if let Some(e) = flight.error.clone() {
        trajectory_written()?;
        // A diverged flight's set shows the last complete run's scenario.toml (beside its
        // other files), not this one's.
        let _ = toml.join();
        set.remove("scenario.toml")?;
        set.rename("trajectory.csv", "trajectory.partial.csv")?;
        if every_substep {
            set.rename("trajectory_substeps.csv", "trajectory_substeps.partial.csv")?;
        }
        set.write("summary.partial.json", &summary_text)?;
        set.publish(SetKind::Partial)?;
        return Err(CliError::Flight {
            source: e,
            steps: flight.steps,
            partial: out.join("trajectory.partial.csv"),
        });
    }
    let written = set.write("summary.json", &summary_text);
    trajectory_written()?;
    toml.join()?;
    written?;
    set.publish(SetKind::Complete)?;
    if args.json {
        print_json(&summary)
    } else {
        print_summary(&summary, &out, every_substep)
    }
}

/// A thread that is joined when dropped: declared after the [`Staging`] it writes into, it
/// is joined before an early return removes the unpublished set.
struct Joined<T>(Option<std::thread::JoinHandle<T>>);

impl<T: Send + 'static> Joined<T> {
    fn spawn(f: impl FnOnce() -> T + Send + 'static) -> Self {
        Self(Some(std::thread::spawn(f)))
    }

    /// Waits for the thread and returns its result (a panic in it goes on here).
    fn join(mut self) -> T {
        let handle = self.0.take().expect("joined once");
        handle
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    }
}

impl<T> Drop for Joined<T> {
    fn drop(&mut self) {
        if let Some(handle) = self.0.take() {
            let _ = handle.join();
        }
    }
}

fn print_summary(
    s: &serde_json::Value,
    out: &std::path::Path,
    substeps: bool,
) -> Result<(), CliError> {
    let f = &s["final_state"];
    outln!(
        "{} ({}): {} steps of {} s, D = {} s",
        s["scenario"].as_str().unwrap_or(""),
        s["kind"].as_str().unwrap_or(""),
        s["steps"],
        s["dt_s"],
        s["duration_s"]
    )?;
    outln!(
        "  hover trim: theta_bar = {:.3} deg, phi_bar = {:.3} deg",
        s["trim"]["theta_bar_deg"].as_f64().unwrap_or(f64::NAN),
        s["trim"]["phi_bar_deg"].as_f64().unwrap_or(f64::NAN)
    )?;
    outln!(
        "  final state at t = {:.4} s: x = {:.6} m, y = {:.6} m, vx = {:.3e} m/s, vy = {:.3e} m/s",
        f["t_s"].as_f64().unwrap_or(f64::NAN),
        f["x_m"].as_f64().unwrap_or(f64::NAN),
        f["y_m"].as_f64().unwrap_or(f64::NAN),
        f["vx_m_s"].as_f64().unwrap_or(f64::NAN),
        f["vy_m_s"].as_f64().unwrap_or(f64::NAN)
    )?;
    outln!(
        "  distance to the destination: {:.3e} m; settled (within 1 cm for good) at: {}",
        s["final_distance_m"].as_f64().unwrap_or(f64::NAN),
        s["settle_time_s"]
            .as_f64()
            .map_or("never".into(), |t| format!("{t:.3} s"))
    )?;
    let r = |k: &str| {
        (
            s[k][0].as_f64().unwrap_or(f64::NAN),
            s[k][1].as_f64().unwrap_or(f64::NAN),
        )
    };
    outln!(
        "  theta in [{:.2}, {:.2}] deg, phi in [{:.2}, {:.2}] deg, {} saturated steps",
        r("theta_deg_range").0,
        r("theta_deg_range").1,
        r("phi_deg_range").0,
        r("phi_deg_range").1,
        s["saturated_steps"]
    )?;
    if let Some(m) = s["max_deviation_m"].as_f64() {
        outln!(
            "  deviation from the curve: max {:.4} m (at x = {:.3} m), rms {:.4} m; reached the end: {}",
            m,
            s["max_deviation_x_m"].as_f64().unwrap_or(f64::NAN),
            s["rms_deviation_m"].as_f64().unwrap_or(f64::NAN),
            s["reached_end"]
        )?;
    }
    outln!(
        "  outputs: {}/{{trajectory.csv, {}summary.json, scenario.toml}}",
        out.display(),
        if substeps {
            "trajectory_substeps.csv, "
        } else {
            ""
        }
    )
}

/// Draw figures of a run (path, inputs, forces, inputs about the trim), a sweep (each
/// metric against the swept parameter) or an envelope (trim over the velocity plane,
/// damping, modes) from its output files, as SVG (8.5 cm wide) and PNG.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A run folder (with trajectory.csv), a sweep folder (with sweep.csv) or an envelope
    /// folder (with envelope.csv).
    pub dir: PathBuf,
    /// Output folder for the SVG and PNG files (default: DIR/plots).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// `vinsect plot`: the figures of the folder's output (`vinsect_plot::figures_of`), written
/// as SVG and PNG. Malformed files exit 2; files that cannot be read or written exit 4.
pub fn plot(args: &PlotArgs) -> Result<(), CliError> {
    let out = args.out.clone().unwrap_or_else(|| args.dir.join("plots"));
    let figures = vinsect_plot::figures_of(&args.dir)?;
    for f in vinsect_plot::write_all(&figures, &out)? {
        outln!("{}", f.display())?;
    }
    Ok(())
}

//! `vinsect trim` and `vinsect envelope`: the trim and the linear model at a flight
//! velocity, and on a grid of velocities (docs/model.md §9.1).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::Args;
use indicatif::{ParallelProgressIterator, ProgressBar, ProgressDrawTarget, ProgressStyle};
use nalgebra::Vector2;
use rayon::prelude::*;
use serde_json::json;
use vinsect_scenario::config::GridAxis;
use vinsect_scenario::envelope::{self, Envelope, Grid};
use vinsect_scenario::hover::rows;
use vinsect_scenario::input::EnvelopeFileError;
use vinsect_scenario::output::scenario_toml;
use vinsect_scenario::validate::{MAX_TRIM_SPEED_M_S, check_grid, check_jobs};
use vinsect_scenario::{Config, ConfigError, flight};

use crate::commands::load_config;
use crate::error::CliError;
use crate::output::{outln, print_json};
use vinsect_scenario::folder::{Busy, FolderLock, Outputs, RUN_LOCK_WAIT, write_atomically};

/// Trim at a steady air-relative velocity (docs/model.md §9.1): θ̄, φ̄ with zero
/// cycle-averaged acceleration, continued from hover along the line from 0 to the
/// velocity; the linear model there and its LQR gain.
///
/// Exit code 3 when the branch of trims from hover ends before the velocity (the message
/// names the largest speed on that line with a trim).
#[derive(Debug, Args)]
pub struct TrimArgs {
    /// Horizontal air-relative velocity ū (m/s, positive forward).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub vx: f64,
    /// Vertical air-relative velocity w̄ (m/s, positive up).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub vy: f64,
    /// Scenario file (TOML) for the insect, wing, air, aero and control sections;
    /// defaults if absent.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Print a JSON object (angles in degrees, forces in N, matrices in SI units).
    #[arg(long)]
    pub json: bool,
}

fn check_velocity(flag: &str, v: f64) -> Result<(), CliError> {
    if v.is_finite() && v.abs() <= MAX_TRIM_SPEED_M_S {
        Ok(())
    } else {
        Err(CliError::Input(format!(
            "invalid value for {flag}: {v} (accepted: a finite velocity within ±{MAX_TRIM_SPEED_M_S} m/s)"
        )))
    }
}

/// `vinsect trim`.
pub fn trim(args: &TrimArgs) -> Result<(), CliError> {
    check_velocity("--vx", args.vx)?;
    check_velocity("--vy", args.vy)?;
    let config = load_config(args.config.as_ref())?;
    config.validate()?;
    let plant = flight::design_plant(&config)?;
    let v = Vector2::new(args.vx, args.vy);
    let d = flight::design_at(&config, &plant, v)?;
    let t = &d.trim;
    let mut out = json!({
        "theta_bar_deg": t.theta.to_degrees(),
        "phi_bar_deg": t.phi.to_degrees(),
        "residual_n": [t.residual.x, t.residual.y],
        "velocity_m_s": [v.x, v.y],
        "a": rows(&d.a),
        "b": rows(&d.b),
        "k": rows(&d.care.k),
        "p": rows(&d.care.p),
        "q": rows(&d.q),
        "r": rows(&d.r),
        "closed_loop_eigenvalues": d.care.closed_loop_eigenvalues,
        "care_residual": d.care.residual,
        "feasible": true,
        "wings_overlap": t.phi > std::f64::consts::FRAC_PI_2,
        "linearization": config.control.linearization,
        "continuation_steps": t.steps,
        "force_evaluations": t.evaluations,
        "jacobian_evaluations": t.jacobian_evaluations,
    });
    if config.control.integral {
        let lqi = flight::lqi_regulator(&config, &d.a, &d.b)?;
        out["k_lqi"] = json!(rows(&lqi.k));
        out["closed_loop_eigenvalues_lqi"] = json!(lqi.closed_loop_eigenvalues);
    }
    if args.json {
        print_json(&out)?;
        return Ok(());
    }
    outln!(
        "trim at v = ({}, {}) m/s (docs/model.md 9.1; continued from hover in {} steps)",
        v.x,
        v.y,
        t.steps
    )?;
    outln!("  theta_bar = {:.6} deg", t.theta.to_degrees())?;
    outln!("  phi_bar   = {:.6} deg", t.phi.to_degrees())?;
    outln!(
        "  residual 2F_wing - F_body + (0, -m g) = ({:.3e}, {:.3e}) N",
        t.residual.x,
        t.residual.y
    )?;
    if t.phi > std::f64::consts::FRAC_PI_2 {
        outln!("  (phi_bar > 90 deg: real wings would sweep past each other)")?;
    }
    outln!(
        "linearisation ({}), X = (y, vy - w, x, vx - u) in m, m/s; U = (theta, phi) in rad",
        config.control.linearization
    )?;
    crate::commands::print_matrix("A (1/s, 1/s^2)", &rows(&d.a))?;
    crate::commands::print_matrix("B (m/s^2/rad)", &rows(&d.b))?;
    outln!("optimal regulator, U = -K X (Q, R from [control])")?;
    crate::commands::print_matrix("K", &rows(&d.care.k))?;
    outln!("  closed-loop eigenvalues (1/s):")?;
    for [re, im] in &d.care.closed_loop_eigenvalues {
        outln!("    {re:+.6e} {im:+.6e}i")?;
    }
    Ok(())
}

/// Trim and linearise on a grid of velocities, in parallel: writes DIR/envelope.csv (one
/// row per grid point), DIR/scenario.toml (the configuration, with the grid as
/// `control.schedule_vx`, `schedule_vy`: `gain = "scheduled"` can use the folder through
/// `control.envelope_file`) and figures of the trim and the modes over the plane.
#[derive(Debug, Args)]
pub struct EnvelopeArgs {
    /// Scenario file (TOML); defaults if absent.
    pub scenario: Option<PathBuf>,
    /// Output folder (default: runs/envelope).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Horizontal velocities ū: N values from FROM to TO (m/s).
    #[arg(
        long,
        value_name = "FROM:TO:N",
        default_value = "0:2:41",
        allow_hyphen_values = true
    )]
    pub vx: String,
    /// Vertical velocities w̄: N values from FROM to TO (m/s).
    #[arg(
        long,
        value_name = "FROM:TO:N",
        default_value = "-1:1.5:21",
        allow_hyphen_values = true
    )]
    pub vy: String,
    /// Points in parallel (default: all cores); the results do not depend on it.
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
}

fn axis(flag: &str, text: &str) -> Result<GridAxis, CliError> {
    let a = GridAxis::parse(text).map_err(|e| {
        CliError::from(ConfigError::invalid(flag, text, format!("FROM:TO:N ({e})")))
    })?;
    vinsect_scenario::validate::check_grid_axis(flag, &a)?;
    Ok(a)
}

/// `vinsect envelope`.
pub fn envelope(args: &EnvelopeArgs) -> Result<(), CliError> {
    let grid = Grid {
        vx: axis("--vx", &args.vx)?,
        vy: axis("--vy", &args.vy)?,
    };
    check_grid("--vx", &grid.vx, "--vy", &grid.vy)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join("envelope"));
    Outputs::Envelope.check(&out, "--out")?;
    let jobs = match args.jobs {
        Some(n) => check_jobs("--jobs", n)?,
        None => std::thread::available_parallelism().map_or(1, usize::from),
    };
    let config = load_config(args.scenario.as_ref())?;
    let plant = flight::design_plant(&config)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .thread_name(|i| format!("envelope-{i}"))
        .build()
        .map_err(|source| CliError::Threads { jobs, source })?;
    let velocities = grid.velocities();
    let bar = progress(velocities.len());
    let points = pool.install(|| {
        velocities
            .par_iter()
            .progress_with(bar.clone())
            .map(|&v| envelope::point(&config, &plant, v))
            .collect::<Result<Vec<_>, _>>()
    });
    bar.finish_and_clear();
    let env = Envelope::from_points(&config, grid, points?);
    // Under the folder's lock (the one every writer of an output folder holds,
    // `folder.rs`): the CSV and its configuration replaced together, then the figures.
    let _lock = FolderLock::exclusive(&out, "envelope", Busy::Wait(RUN_LOCK_WAIT))?;
    Outputs::Envelope.check(&out, "--out")?;
    write_atomically(
        &out,
        &[
            ("envelope.csv", &env.to_csv()),
            ("scenario.toml", &scenario_toml(&env.config)),
        ],
    )?;
    let table = vinsect_plot::read_table(&out.join("envelope.csv"))?;
    let figs = vinsect_plot::envelope_figures(&table).map_err(|message| {
        CliError::from(vinsect_plot::PlotError::BadHeader {
            path: out.join("envelope.csv"),
            message,
        })
    })?;
    let files = vinsect_plot::write_all(&figs, &out)?;
    let summary = summarise(&env);
    outln!(
        "envelope on vx {}, vy {}: {} of {} points trimmed; {}",
        grid.vx,
        grid.vy,
        summary.feasible,
        env.points.len(),
        summary.text
    )?;
    outln!("  {}", out.join("envelope.csv").display())?;
    outln!("  {}", out.join("scenario.toml").display())?;
    for f in files {
        outln!("  {}", f.display())?;
    }
    Ok(())
}

fn progress(total: usize) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let pb = ProgressBar::with_draw_target(Some(total as u64), target);
    pb.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{wide_bar}] {pos}/{len} trims, ETA {eta}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    pb
}

struct Summary {
    feasible: usize,
    text: String,
}

fn summarise(env: &Envelope) -> Summary {
    let feasible = env.points.iter().filter(|p| p.trim.is_some()).count();
    let overlap = env
        .points
        .iter()
        .filter(|p| {
            p.trim
                .as_ref()
                .is_some_and(|t| t.phi > std::f64::consts::FRAC_PI_2)
        })
        .count();
    Summary {
        feasible,
        text: format!("{overlap} of them with phi_bar > 90 deg (the wings would overlap)"),
    }
}

/// Reads the envelope that `control.envelope_file` names (relative to `base`, the
/// scenario file's folder), with the `scenario.toml` beside it
/// (`vinsect_scenario::input::read_envelope`); `None` without the key or with another gain.
pub fn load(config: &Config, base: &Path) -> Result<Option<Envelope>, CliError> {
    vinsect_scenario::input::read_envelope(config, base).map_err(|e| match e {
        EnvelopeFileError::Read { what, path, source } => {
            crate::output::read_error(&path, source).naming(what)
        }
        EnvelopeFileError::Invalid { path, source } => CliError::config_in(&path, source),
    })
}

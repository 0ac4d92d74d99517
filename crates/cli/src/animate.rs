//! `vinsect animate`: an animation of a run (animated SVG or GIF), from its output files.

use std::path::{Path, PathBuf};

use clap::Args;
use vinsect_plot::animate::{self, FlightData, Options};
use vinsect_plot::read::{read_table, read_trajectory};

use vinsect_scenario::input::Kind;

use crate::error::CliError;
use crate::output::{outln, read_text};

/// Animate a run: the insect with both wings flapping (slowed down; the frame says how
/// much), its path so far, the target or look-ahead point, the wind arrow when the
/// trajectory has wind, and a clock. Within-stroke runs with `--every-substep` output
/// show the recorded wing positions.
#[derive(Debug, Args)]
pub struct AnimateArgs {
    /// A run folder (with trajectory.csv; scenario.toml and trajectory_substeps.csv are
    /// used when present).
    pub dir: PathBuf,
    /// Output file (default: DIR/animation.svg or DIR/animation.gif).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Flight seconds per second of animation (> 0, at most 1000).
    #[arg(
        long,
        value_name = "X",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    pub speed: f64,
    /// "svg" (animated SVG, SMIL) or "gif" (default: from --out's extension, else svg).
    #[arg(long, value_name = "FORMAT", value_parser = ["svg", "gif"])]
    pub format: Option<String>,
    /// Width and height of the picture (px, 64 to 2048).
    #[arg(long, value_name = "PX", default_value_t = 360)]
    pub size: u32,
}

/// `vinsect animate`.
pub fn animate(args: &AnimateArgs) -> Result<(), CliError> {
    if !(args.speed.is_finite() && args.speed > 0.0 && args.speed <= 1000.0) {
        return Err(CliError::Input(format!(
            "invalid value for --speed: {:?} (accepted: a number in (0, 1000], flight seconds per second of animation)",
            args.speed
        )));
    }
    if !(64..=2048).contains(&args.size) {
        return Err(CliError::Input(format!(
            "invalid value for --size: {} (accepted: an integer in 64..=2048 px)",
            args.size
        )));
    }
    let from_ext = args
        .out
        .as_ref()
        .and_then(|p| p.extension())
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let format = match (&args.format, from_ext.as_deref()) {
        (Some(f), _) => f.clone(),
        (None, Some("gif")) => "gif".into(),
        _ => "svg".into(),
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.dir.join(format!("animation.{format}")));
    let data = read(&args.dir)?;
    let opt = Options {
        speed: args.speed,
        fps: if format == "gif" { 12.0 } else { 20.0 },
        size_px: args.size,
    };
    let (bytes, frames) = if format == "gif" {
        animate::gif(&data, &opt)?
    } else {
        let (svg, n) = animate::animated_svg(&data, &opt)?;
        (svg.into_bytes(), n)
    };
    write_file(&out, &bytes)?;
    outln!("{} ({frames} frames)", out.display())
}

/// What an animation needs from a run folder.
fn read(dir: &Path) -> Result<FlightData, CliError> {
    let traj = dir.join("trajectory.csv");
    let samples = read_trajectory(&traj)?;
    let table = read_table(&traj)?;
    let wind = (table.column("wind_x_m_s").is_some() && table.column("wind_y_m_s").is_some())
        .then(|| table.xy("wind_x_m_s", "wind_y_m_s"))
        .filter(|w| w.len() == samples.len());
    let subs = dir.join("trajectory_substeps.csv");
    let substeps = if subs.exists() {
        Some(read_table(&subs)?.xy("t_s", "phi_w_deg")).filter(|s| !s.is_empty())
    } else {
        None
    };
    let toml = dir.join("scenario.toml");
    let config = if toml.exists() {
        let text = read_text(&toml, Kind::CONFIG)?;
        vinsect_scenario::parse(&text).map_err(|e| CliError::config_in(&toml, e))?
    } else {
        vinsect_scenario::Config::default()
    };
    let title = dir.file_name().map_or_else(
        || config.scenario.name.clone(),
        |n| n.to_string_lossy().into_owned(),
    );
    Ok(FlightData {
        samples,
        wind,
        substeps,
        frequency_hz: config.wing.frequency_hz,
        title,
    })
}

/// Writes `bytes` to `path` through a temporary file beside it, renamed into place (a
/// failure leaves neither the temporary file nor a changed `path`).
fn write_file(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    if path.is_dir() {
        return Err(CliError::Input(format!(
            "invalid value for --out: {} is a folder (accepted: a file path, e.g. {})",
            path.display(),
            path.join("animation.svg").display()
        )));
    }
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| CliError::io("create", parent, e))?;
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let written = std::fs::write(&tmp, bytes)
        .map_err(|e| CliError::io("write", &tmp, e))
        .and_then(|()| std::fs::rename(&tmp, path).map_err(|e| CliError::io("write", path, e)));
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

//! Reading output files into the in-memory data the figures are made from. Nothing here
//! draws; nothing in the figures reads a file.

use std::fs::File;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use serde_json::Value;

use crate::PlotError;

/// The columns of `trajectory.csv`, in order (the header `vinsect run` writes).
pub const TRAJECTORY_HEADER: [&str; 12] = [
    "t_s",
    "x_m",
    "y_m",
    "vx_m_s",
    "vy_m_s",
    "theta_deg",
    "phi_deg",
    "p_n",
    "h_n",
    "target_x_m",
    "target_y_m",
    "saturated",
];

/// One recorded step of a flight (one row of `trajectory.csv`; units in the names).
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(missing_docs)] // The fields are the columns of TRAJECTORY_HEADER.
pub struct Sample {
    pub t_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub vx_m_s: f64,
    pub vy_m_s: f64,
    pub theta_deg: f64,
    pub phi_deg: f64,
    /// Horizontal force of one wing (N).
    pub p_n: f64,
    /// Vertical force of one wing (N).
    pub h_n: f64,
    pub target_x_m: f64,
    pub target_y_m: f64,
    /// Whether a clamp acted on an input during the step (written 0 or 1).
    pub saturated: bool,
}

/// A row as written: `saturated` is 0 or 1.
#[derive(Deserialize)]
struct Row {
    t_s: f64,
    x_m: f64,
    y_m: f64,
    vx_m_s: f64,
    vy_m_s: f64,
    theta_deg: f64,
    phi_deg: f64,
    p_n: f64,
    h_n: f64,
    target_x_m: f64,
    target_y_m: f64,
    saturated: u8,
}

/// The columns of `trajectory_substeps.csv`, in order (a resolved run with
/// `--every-substep`).
pub const SUBSTEPS_HEADER: [&str; 9] = [
    "t_s",
    "x_m",
    "y_m",
    "vx_m_s",
    "vy_m_s",
    "p_n",
    "h_n",
    "phi_w_deg",
    "alpha_prime_deg",
];

/// One integrator step of a resolved flight (one row of `trajectory_substeps.csv`; units in
/// the names): the state at its start and the instantaneous force of one wing there.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[allow(missing_docs)] // The fields are the columns of SUBSTEPS_HEADER.
pub struct SubstepSample {
    pub t_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub vx_m_s: f64,
    pub vy_m_s: f64,
    /// Horizontal instantaneous force of one wing (N).
    pub p_n: f64,
    /// Vertical instantaneous force of one wing (N).
    pub h_n: f64,
    /// Flapping angle φ_w (°).
    pub phi_w_deg: f64,
    /// Feathering angle α' (°).
    pub alpha_prime_deg: f64,
}

/// What a run's `summary.json` adds to its trajectory (each absent if not there).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunInfo {
    /// The run's name (its folder), for titles.
    pub name: String,
    /// Trim stroke angle θ̄ (°).
    pub theta_bar_deg: Option<f64>,
    /// Trim stroke amplitude φ̄ (°).
    pub phi_bar_deg: Option<f64>,
    /// The weight m g (N), as the run computed it.
    pub weight_n: Option<f64>,
    /// The step Δt (s).
    pub dt_s: Option<f64>,
    /// The position after the last step (m).
    pub final_position: Option<(f64, f64)>,
    /// Resolved mode: integrator steps per wing beat, N_τ.
    pub substeps_per_beat: Option<usize>,
}

/// A run in memory: its recorded steps and what its summary says.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunData {
    /// One sample per step.
    pub samples: Vec<Sample>,
    /// From `summary.json`.
    pub info: RunInfo,
    /// A resolved run with `trajectory_substeps.csv`: its last
    /// [`WITHIN_STROKE_BEATS`] beats of integrator steps (the file of a long flight is tens
    /// of MB; the figure shows only these).
    pub substeps: Option<Vec<SubstepSample>>,
}

/// The wing beats of `trajectory_substeps.csv` that [`read_run`] keeps: the last ones.
pub const WITHIN_STROKE_BEATS: usize = 4;

fn csv_error(path: &Path, e: &csv::Error, header: &[String]) -> PlotError {
    let line = e.position().map(csv::Position::line);
    if let csv::ErrorKind::Deserialize { err, .. } = e.kind() {
        let column = err
            .field()
            .and_then(|i| header.get(i as usize))
            .cloned()
            .unwrap_or_default();
        return PlotError::BadCell {
            path: path.to_path_buf(),
            line: line.unwrap_or(0),
            column,
            message: err.kind().to_string(),
        };
    }
    PlotError::Csv {
        path: path.to_path_buf(),
        line,
        message: e.to_string(),
    }
}

fn open(path: &Path) -> Result<csv::Reader<File>, PlotError> {
    let file = File::open(path).map_err(|source| PlotError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(file))
}

fn header(rdr: &mut csv::Reader<File>, path: &Path) -> Result<Vec<String>, PlotError> {
    Ok(rdr
        .headers()
        .map_err(|e| csv_error(path, &e, &[]))?
        .iter()
        .map(str::to_string)
        .collect())
}

/// Reads a `trajectory.csv`. Every cell must hold a number (`saturated`: 0 or 1), so a
/// file cut short is an error naming its line, not a row of zeros.
///
/// # Errors
/// [`PlotError::Read`], a header without the columns of [`TRAJECTORY_HEADER`]
/// ([`PlotError::BadHeader`]), a row of the wrong length ([`PlotError::Csv`]), an empty or
/// non-numeric cell ([`PlotError::BadCell`]), no rows ([`PlotError::NoData`]).
pub fn read_trajectory(path: &Path) -> Result<Vec<Sample>, PlotError> {
    let mut rdr = open(path)?;
    let head = header(&mut rdr, path)?;
    let missing: Vec<&str> = TRAJECTORY_HEADER
        .iter()
        .copied()
        .filter(|c| !head.iter().any(|h| h == c))
        .collect();
    if !missing.is_empty() {
        return Err(PlotError::BadHeader {
            path: path.to_path_buf(),
            message: format!(
                "missing column(s) {}; expected `{}`",
                missing.join(", "),
                TRAJECTORY_HEADER.join(",")
            ),
        });
    }
    let head_record = csv::StringRecord::from(head.clone());
    let mut samples = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| csv_error(path, &e, &head))?;
        let line = rec.position().map_or(0, csv::Position::line);
        let r: Row = rec
            .deserialize(Some(&head_record))
            .map_err(|e| match e.kind() {
                // A record's own deserializer knows the field but not the line.
                csv::ErrorKind::Deserialize { err, .. } => PlotError::BadCell {
                    path: path.to_path_buf(),
                    line,
                    column: err
                        .field()
                        .and_then(|i| head.get(i as usize))
                        .cloned()
                        .unwrap_or_default(),
                    message: err.kind().to_string(),
                },
                _ => csv_error(path, &e, &head),
            })?;
        if r.saturated > 1 {
            return Err(PlotError::BadCell {
                path: path.to_path_buf(),
                line,
                column: "saturated".into(),
                message: format!("{} is neither 0 nor 1", r.saturated),
            });
        }
        samples.push(Sample {
            t_s: r.t_s,
            x_m: r.x_m,
            y_m: r.y_m,
            vx_m_s: r.vx_m_s,
            vy_m_s: r.vy_m_s,
            theta_deg: r.theta_deg,
            phi_deg: r.phi_deg,
            p_n: r.p_n,
            h_n: r.h_n,
            target_x_m: r.target_x_m,
            target_y_m: r.target_y_m,
            saturated: r.saturated == 1,
        });
    }
    if samples.is_empty() {
        return Err(PlotError::NoData {
            path: path.to_path_buf(),
            reason: "no data rows".into(),
        });
    }
    Ok(samples)
}

/// Reads what the figures use from a `summary.json`; `Ok(None)` if there is no file.
///
/// # Errors
/// [`PlotError::Read`] if it cannot be read, [`PlotError::Json`] if it is not JSON.
pub fn read_summary(path: &Path) -> Result<Option<RunInfo>, PlotError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => {
            return Err(PlotError::Read {
                path: path.to_path_buf(),
                source,
            });
        }
    };
    let v: Value = serde_json::from_str(&text).map_err(|source| PlotError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    let num = |p: &str| {
        v.pointer(p)
            .and_then(Value::as_f64)
            .filter(|x| x.is_finite())
    };
    Ok(Some(RunInfo {
        name: v
            .get("scenario")
            .and_then(Value::as_str)
            .unwrap_or_default()
            .to_string(),
        theta_bar_deg: num("/trim/theta_bar_deg"),
        phi_bar_deg: num("/trim/phi_bar_deg"),
        weight_n: num("/weight_n"),
        dt_s: num("/dt_s"),
        final_position: num("/final_state/x_m").zip(num("/final_state/y_m")),
        substeps_per_beat: v
            .get("substeps_per_beat")
            .and_then(Value::as_u64)
            .and_then(|n| usize::try_from(n).ok())
            .filter(|n| *n > 0),
    }))
}

/// Reads the last `keep` rows of a `trajectory_substeps.csv`, streaming the file. Every
/// cell must hold a number.
///
/// # Errors
/// [`PlotError::Read`], a header other than [`SUBSTEPS_HEADER`]
/// ([`PlotError::BadHeader`]), a row of the wrong length ([`PlotError::Csv`]), an empty or
/// non-numeric cell ([`PlotError::BadCell`]), no rows ([`PlotError::NoData`]).
pub fn read_substeps_tail(path: &Path, keep: usize) -> Result<Vec<SubstepSample>, PlotError> {
    let mut rdr = open(path)?;
    let head = header(&mut rdr, path)?;
    if head != SUBSTEPS_HEADER {
        return Err(PlotError::BadHeader {
            path: path.to_path_buf(),
            message: format!("expected `{}`", SUBSTEPS_HEADER.join(",")),
        });
    }
    let mut tail = std::collections::VecDeque::with_capacity(keep.min(1 << 16) + 1);
    for rec in rdr.deserialize::<SubstepSample>() {
        let row = rec.map_err(|e| csv_error(path, &e, &head))?;
        if tail.len() == keep {
            tail.pop_front();
        }
        if keep > 0 {
            tail.push_back(row);
        }
    }
    if tail.is_empty() {
        return Err(PlotError::NoData {
            path: path.to_path_buf(),
            reason: "no data rows".into(),
        });
    }
    Ok(tail.into())
}

/// Reads a run folder: `trajectory.csv` and, if there, `summary.json` and (with the
/// summary's `substeps_per_beat`) the last [`WITHIN_STROKE_BEATS`] beats of
/// `trajectory_substeps.csv`. The run's name is the folder's.
///
/// # Errors
/// As [`read_trajectory`], [`read_summary`] and [`read_substeps_tail`].
pub fn read_run(dir: &Path) -> Result<RunData, PlotError> {
    let samples = read_trajectory(&dir.join("trajectory.csv"))?;
    let mut info = read_summary(&dir.join("summary.json"))?.unwrap_or_default();
    if let Some(name) = dir.file_name() {
        info.name = name.to_string_lossy().into_owned();
    }
    let sub_path = dir.join("trajectory_substeps.csv");
    let substeps = match info.substeps_per_beat {
        Some(n) if sub_path.is_file() => {
            Some(read_substeps_tail(&sub_path, WITHIN_STROKE_BEATS * n)?)
        }
        _ => None,
    };
    Ok(RunData {
        samples,
        info,
        substeps,
    })
}

/// A CSV table with a header, cells as text (sweeps, and any later tabular output).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// The file it was read from.
    pub path: PathBuf,
    /// Column names.
    pub header: Vec<String>,
    /// Rows of cells, as long as the header.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The (x, y) points of two numeric columns, rows with a non-numeric cell left out.
    pub fn xy(&self, x: &str, y: &str) -> Vec<(f64, f64)> {
        let (Some(i), Some(j)) = (self.column(x), self.column(y)) else {
            return Vec::new();
        };
        self.rows
            .iter()
            .filter_map(|r| Some((r[i].parse().ok()?, r[j].parse().ok()?)))
            .collect()
    }
}

/// Reads a CSV table.
///
/// # Errors
/// [`PlotError::Read`], [`PlotError::Csv`] (with the line) for a malformed row.
pub fn read_table(path: &Path) -> Result<Table, PlotError> {
    let mut rdr = open(path)?;
    let header = header(&mut rdr, path)?;
    let mut rows = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| csv_error(path, &e, &header))?;
        rows.push(rec.iter().map(str::to_string).collect());
    }
    Ok(Table {
        path: path.to_path_buf(),
        header,
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn substeps_file(dir: &Path, rows: usize) -> PathBuf {
        let mut text = SUBSTEPS_HEADER.join(",") + "\n";
        for i in 0..rows {
            text += &format!("{},0,0,0,{},0,{},0,55\n", i as f64 * 1e-4, i, 2 * i);
        }
        let path = dir.join("trajectory_substeps.csv");
        std::fs::write(&path, text).unwrap();
        path
    }

    /// The tail is the last rows, in order, whatever the file's length.
    #[test]
    fn the_substeps_tail_is_the_last_rows() {
        let dir = tempfile::tempdir().unwrap();
        let path = substeps_file(dir.path(), 1000);
        let tail = read_substeps_tail(&path, 64).unwrap();
        assert_eq!(tail.len(), 64);
        assert_eq!(tail[0].vy_m_s, 936.0);
        assert_eq!(tail[63].vy_m_s, 999.0);
        assert_eq!(tail[63].h_n, 1998.0);
        assert_eq!(read_substeps_tail(&path, 5000).unwrap().len(), 1000);
    }

    /// A wrong header, a bad cell and an empty file are errors naming the file.
    #[test]
    fn bad_substeps_files_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trajectory_substeps.csv");
        std::fs::write(&path, "t_s,x_m\n0,0\n").unwrap();
        assert!(matches!(
            read_substeps_tail(&path, 8),
            Err(PlotError::BadHeader { .. })
        ));
        std::fs::write(&path, SUBSTEPS_HEADER.join(",") + "\n0,0,0,0,x,0,0,0,0\n").unwrap();
        assert!(matches!(
            read_substeps_tail(&path, 8),
            Err(PlotError::BadCell { .. })
        ));
        std::fs::write(&path, SUBSTEPS_HEADER.join(",") + "\n").unwrap();
        assert!(matches!(
            read_substeps_tail(&path, 8),
            Err(PlotError::NoData { .. })
        ));
    }
}

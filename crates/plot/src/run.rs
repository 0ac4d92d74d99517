//! Figures of a `vinsect run` output directory.

use std::fs::File;
use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::figure::{Figure, MultiPanel, Panel, RefLine, Series, Span};
use crate::render::{render, render_panels};
use crate::{PlotError, axis::fmt_sig};

/// The columns `trajectory.csv` must have (extra columns are ignored).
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

/// Standard gravity, used only when the summary gives a mass but no weight.
const G: f64 = 9.81;

struct Row {
    t: f64,
    x: f64,
    y: f64,
    theta: f64,
    phi: f64,
    p: f64,
    h: f64,
    tx: f64,
    ty: f64,
    saturated: bool,
}

/// Plot a run directory: reads `run_dir/trajectory.csv` (header [`TRAJECTORY_HEADER`])
/// and, if present, `run_dir/summary.json`, and writes into `out_dir` (created if needed):
///
/// * `path.svg/.png` — y against x at equal aspect, with the start, the end, the
///   look-ahead target trace (dashed) and the final target;
/// * `inputs.svg/.png` — θ and φ against time in two panels, with the trim values
///   θ̄, φ̄ when the summary has them and saturated intervals shaded;
/// * `forces.svg/.png` — 2P and 2H against time (units scaled to N, mN or µN), with
///   the weight m g when the summary has `weight_n` or `mass_kg` (top level or under `trim`).
///
/// A missing `summary.json` only drops the reference lines. Returns the written files.
///
/// # Errors
/// A missing or unreadable `trajectory.csv`, a header without the required columns,
/// a cell that is not a number (naming file, row, line and column), no data rows,
/// an invalid `summary.json`, or a failure to write the figures.
pub fn plot_run(run_dir: &Path, out_dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let traj = run_dir.join("trajectory.csv");
    let rows = read_trajectory(&traj)?;
    if rows.is_empty() {
        return Err(PlotError::NoData {
            path: traj,
            reason: "no data rows".into(),
        });
    }
    let summary = read_summary(&run_dir.join("summary.json"))?;
    let lookup = |key: &str| -> Option<f64> {
        let s = summary.as_ref()?;
        s.get("trim")
            .and_then(|t| t.get(key))
            .and_then(Value::as_f64)
            .or_else(|| s.get(key).and_then(Value::as_f64))
            .filter(|v| v.is_finite())
    };
    let theta_bar = lookup("theta_bar_deg");
    let phi_bar = lookup("phi_bar_deg");
    let weight = lookup("weight_n").or_else(|| lookup("mass_kg").map(|m| m * G));

    let name = run_dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .filter(|n| !n.is_empty());
    let titled = |t: &str| match &name {
        Some(n) => format!("{t} — {n}"),
        None => t.to_string(),
    };
    let saturated = saturated_spans(&rows);
    let mut files = Vec::new();

    // Flight path.
    let path_pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.x, r.y)).collect();
    let target_pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.tx, r.ty)).collect();
    let first = rows.iter().find(|r| r.x.is_finite() && r.y.is_finite());
    let last = rows
        .iter()
        .rev()
        .find(|r| r.x.is_finite() && r.y.is_finite());
    let last_target = rows
        .iter()
        .rev()
        .find(|r| r.tx.is_finite() && r.ty.is_finite());
    let mut series = vec![
        Series::line("flight path", path_pts).with_color(0),
        Series::dashed("target (look-ahead)", target_pts).with_color(1),
    ];
    if let Some(r) = first {
        series.push(Series::markers("start", vec![(r.x, r.y)]).with_color(2));
    }
    if let Some(r) = last {
        series.push(Series::markers("end", vec![(r.x, r.y)]).with_color(3));
    }
    if let Some(r) = last_target {
        series.push(Series::markers("final target", vec![(r.tx, r.ty)]).with_color(1));
    }
    let fig = Figure {
        title: titled("Flight path"),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        series,
        equal_aspect: true,
        ..Default::default()
    };
    files.extend(render(&fig, &out_dir.join("path"))?);

    // Inputs θ, φ.
    let deg = |v: f64| format!("{}°", fmt_sig(v));
    let inputs = MultiPanel {
        title: titled("Wing inputs"),
        x_label: "t (s)".into(),
        panels: vec![
            Panel {
                y_label: "θ (°)".into(),
                series: vec![Series::line(
                    "θ",
                    rows.iter().map(|r| (r.t, r.theta)).collect(),
                )],
                hlines: theta_bar
                    .map(|v| RefLine::new(v, format!("trim θ̄ = {}", deg(v))))
                    .into_iter()
                    .collect(),
                ..Default::default()
            },
            Panel {
                y_label: "φ (°)".into(),
                series: vec![
                    Series::line("φ", rows.iter().map(|r| (r.t, r.phi)).collect()).with_color(1),
                ],
                hlines: phi_bar
                    .map(|v| RefLine::new(v, format!("trim φ̄ = {}", deg(v))))
                    .into_iter()
                    .collect(),
                ..Default::default()
            },
        ],
        spans: saturated.clone(),
        ..Default::default()
    };
    files.extend(render_panels(&inputs, &out_dir.join("inputs"))?);

    // Forces 2P, 2H, in a unit that keeps the numbers readable.
    let max_abs = rows
        .iter()
        .flat_map(|r| [2.0 * r.p, 2.0 * r.h])
        .chain(weight)
        .filter(|v| v.is_finite())
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    let (scale, unit) = force_unit(max_abs);
    let forces = Figure {
        title: titled("Wing forces (both wings)"),
        x_label: "t (s)".into(),
        y_label: format!("force ({unit})"),
        series: vec![
            Series::line(
                "2P",
                rows.iter().map(|r| (r.t, 2.0 * r.p * scale)).collect(),
            ),
            Series::line(
                "2H",
                rows.iter().map(|r| (r.t, 2.0 * r.h * scale)).collect(),
            ),
        ],
        hlines: weight
            .map(|w| {
                RefLine::new(
                    w * scale,
                    format!("weight m g = {} {unit}", fmt_sig(w * scale)),
                )
            })
            .into_iter()
            .collect(),
        spans: saturated,
        ..Default::default()
    };
    files.extend(render(&forces, &out_dir.join("forces"))?);
    Ok(files)
}

/// Scale factor from newtons and unit name so that `max_abs` reads as ≥ 1.
fn force_unit(max_abs: f64) -> (f64, &'static str) {
    if max_abs >= 1.0 || max_abs == 0.0 {
        (1.0, "N")
    } else if max_abs >= 1e-3 {
        (1e3, "mN")
    } else {
        (1e6, "µN")
    }
}

/// Time intervals of consecutive saturated rows; each extends to the next row's time.
fn saturated_spans(rows: &[Row]) -> Vec<Span> {
    let mut spans = Vec::new();
    let mut start: Option<f64> = None;
    for (i, r) in rows.iter().enumerate() {
        match (r.saturated, start) {
            (true, None) => start = Some(r.t),
            (false, Some(t0)) => {
                spans.push(Span::new(t0, r.t, "saturated"));
                start = None;
            }
            _ => {}
        }
        if i + 1 == rows.len()
            && let Some(t0) = start
        {
            spans.push(Span::new(t0, r.t, "saturated"));
        }
    }
    spans
}

fn csv_error(path: &Path, e: &csv::Error) -> PlotError {
    PlotError::Csv {
        path: path.to_path_buf(),
        line: e.position().map(|p| p.line()),
        message: e.to_string(),
    }
}

/// Open a CSV file with a header, trimming whitespace.
pub(crate) fn open_csv(path: &Path) -> Result<csv::Reader<File>, PlotError> {
    let file = File::open(path).map_err(|source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(file))
}

fn read_trajectory(path: &Path) -> Result<Vec<Row>, PlotError> {
    let mut rdr = open_csv(path)?;
    let header = rdr.headers().map_err(|e| csv_error(path, &e))?.clone();
    let mut idx = [0usize; 12];
    let mut missing = Vec::new();
    for (k, name) in TRAJECTORY_HEADER.iter().enumerate() {
        match header.iter().position(|h| h == *name) {
            Some(i) => idx[k] = i,
            None => missing.push(*name),
        }
    }
    if !missing.is_empty() {
        return Err(PlotError::BadHeader {
            path: path.to_path_buf(),
            message: format!(
                "missing column(s) {}; expected `{}`, found `{}`",
                missing.join(", "),
                TRAJECTORY_HEADER.join(","),
                header.iter().collect::<Vec<_>>().join(",")
            ),
        });
    }
    let mut rows = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| csv_error(path, &e))?;
        let row_no = i as u64 + 1;
        let line = rec.position().map_or(row_no + 1, |p| p.line());
        let cell = |k: usize| rec.get(idx[k]).unwrap_or("");
        let bad = |k: usize| PlotError::BadNumber {
            path: path.to_path_buf(),
            row: row_no,
            line,
            column: TRAJECTORY_HEADER[k].to_string(),
            value: cell(k).to_string(),
        };
        let num = |k: usize| -> Result<f64, PlotError> {
            let s = cell(k);
            // Targets may be empty when there is none; everything else must be a number.
            if s.is_empty() && (k == 9 || k == 10) {
                return Ok(f64::NAN);
            }
            s.parse::<f64>().map_err(|_| bad(k))
        };
        let saturated = match cell(11) {
            "0" | "false" | "False" | "" => false,
            "1" | "true" | "True" => true,
            _ => return Err(bad(11)),
        };
        rows.push(Row {
            t: num(0)?,
            x: num(1)?,
            y: num(2)?,
            theta: num(5)?,
            phi: num(6)?,
            p: num(7)?,
            h: num(8)?,
            tx: num(9)?,
            ty: num(10)?,
            saturated,
        });
        // vx, vy are validated too (a corrupt file should not pass silently).
        num(3)?;
        num(4)?;
    }
    Ok(rows)
}

fn read_summary(path: &Path) -> Result<Option<Value>, PlotError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => {
            return Err(PlotError::Io {
                path: path.to_path_buf(),
                source,
            });
        }
    };
    let v: Value = serde_json::from_str(&text).map_err(|source| PlotError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(v.is_object().then_some(v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_units_scale_to_readable_numbers() {
        assert_eq!(force_unit(2.0).1, "N");
        assert_eq!(force_unit(0.02).1, "mN");
        assert_eq!(force_unit(1e-5).1, "µN");
    }

    fn row(t: f64, sat: bool) -> Row {
        Row {
            t,
            x: 0.0,
            y: 0.0,
            theta: 0.0,
            phi: 0.0,
            p: 0.0,
            h: 0.0,
            tx: 0.0,
            ty: 0.0,
            saturated: sat,
        }
    }

    #[test]
    fn saturated_rows_become_spans() {
        let rows = [
            row(0.0, false),
            row(1.0, true),
            row(2.0, true),
            row(3.0, false),
            row(4.0, true),
        ];
        let s = saturated_spans(&rows);
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].x0, s[0].x1), (1.0, 3.0));
        assert_eq!((s[1].x0, s[1].x1), (4.0, 4.0));
    }
}

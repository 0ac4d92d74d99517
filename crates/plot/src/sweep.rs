//! Figures of a sweep directory (`sweep.csv`): one figure per metric.

use std::path::{Path, PathBuf};

use crate::PlotError;
use crate::figure::{Figure, Series, Style};
use crate::render::render;
use crate::run::open_csv;

/// Column names recognised as metrics when detecting the swept parameters.
pub const KNOWN_METRICS: [&str; 10] = [
    "settle_time_s",
    "final_distance_m",
    "max_deviation_m",
    "rms_deviation_m",
    "phi_bar_deg",
    "theta_bar_deg",
    "saturated_steps",
    "peak_theta_deg",
    "peak_phi_deg",
    "steps",
];

/// Plot `sweep_dir/sweep.csv` with the swept parameters detected: all columns before
/// the first [`KNOWN_METRICS`] column (or `status` / `error`), after a leading `index`
/// column if there is one. See
/// [`plot_sweep_with_params`].
///
/// # Errors
/// As [`plot_sweep_with_params`].
pub fn plot_sweep(sweep_dir: &Path, out_dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    plot_sweep_with_params(sweep_dir, out_dir, &[])
}

/// Plot `sweep_dir/sweep.csv` into `out_dir` (created if needed), one figure
/// `sweep_<metric>.svg/.png` per numeric metric column, against the first parameter
/// in `params` (empty: detect as in [`plot_sweep`]).
///
/// * Rows whose `status` is not `ok` are skipped (all rows count without a `status`
///   column); so are empty or non-numeric metric cells. The `error` column is ignored.
/// * With more parameters, there is one line per combination of the others
///   (`name = value` in the legend).
/// * A non-numeric first parameter (e.g. `[1, 1, 1, 1]`) is placed at positions
///   0, 1, 2, … in order of first appearance, with the values as tick labels.
/// * A positive numeric first parameter spanning two decades or more gets a log axis.
///
/// # Errors
/// A missing or unreadable file, unknown parameter names or no parameter column
/// ([`PlotError::BadHeader`]), no `ok` rows or no numeric metric ([`PlotError::NoData`]),
/// or a failure to write the figures.
pub fn plot_sweep_with_params(
    sweep_dir: &Path,
    out_dir: &Path,
    params: &[&str],
) -> Result<Vec<PathBuf>, PlotError> {
    let path = sweep_dir.join("sweep.csv");
    let mut rdr = open_csv(&path)?;
    let csv_err = |e: csv::Error| PlotError::Csv {
        path: path.clone(),
        line: e.position().map(|p| p.line()),
        message: e.to_string(),
    };
    let header: Vec<String> = rdr
        .headers()
        .map_err(csv_err)?
        .iter()
        .map(str::to_string)
        .collect();
    let col = |name: &str| header.iter().position(|h| h == name);
    let bad_header = |message: String| PlotError::BadHeader {
        path: path.clone(),
        message,
    };

    // A leading `index` column (the grid index `vinsect sweep` writes) is neither a
    // parameter nor a metric.
    let index_idx = (header.first().map(String::as_str) == Some("index")).then_some(0);
    let first = usize::from(index_idx.is_some());
    let param_idx: Vec<usize> = if params.is_empty() {
        let end = header
            .iter()
            .position(|h| KNOWN_METRICS.contains(&h.as_str()) || h == "status" || h == "error")
            .unwrap_or(header.len().min(first + 1));
        if end <= first {
            return Err(bad_header(format!(
                "no parameter columns before the first metric column (header `{}`)",
                header.join(",")
            )));
        }
        (first..end).collect()
    } else {
        params
            .iter()
            .map(|p| {
                col(p).ok_or_else(|| {
                    bad_header(format!(
                        "no parameter column `{p}` (header `{}`)",
                        header.join(",")
                    ))
                })
            })
            .collect::<Result<_, _>>()?
    };
    let status_idx = col("status");
    let error_idx = col("error");
    let metric_idx: Vec<usize> = (0..header.len())
        .filter(|i| {
            !param_idx.contains(i)
                && Some(*i) != status_idx
                && Some(*i) != error_idx
                && Some(*i) != index_idx
        })
        .collect();

    let mut rows: Vec<Vec<String>> = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(csv_err)?;
        let ok = status_idx.is_none_or(|i| {
            rec.get(i)
                .is_some_and(|s| s.trim().eq_ignore_ascii_case("ok"))
        });
        if ok {
            rows.push(rec.iter().map(str::to_string).collect());
        }
    }
    if rows.is_empty() {
        return Err(PlotError::NoData {
            path,
            reason: "no rows with status `ok`".into(),
        });
    }
    let cell = |r: &Vec<String>, i: usize| r.get(i).map_or("", |s| s.as_str()).to_string();

    // The x axis: numeric values, or categories at 0, 1, 2, ...
    let xi = param_idx[0];
    let x_cells: Vec<String> = rows.iter().map(|r| cell(r, xi)).collect();
    let x_numeric = x_cells
        .iter()
        .filter(|s| !s.is_empty())
        .all(|s| s.parse::<f64>().is_ok_and(f64::is_finite));
    let mut categories: Vec<String> = Vec::new();
    let x_vals: Vec<Option<f64>> = x_cells
        .iter()
        .map(|s| {
            if s.is_empty() {
                None
            } else if x_numeric {
                s.parse().ok()
            } else {
                let i = categories.iter().position(|c| c == s).unwrap_or_else(|| {
                    categories.push(s.clone());
                    categories.len() - 1
                });
                Some(i as f64)
            }
        })
        .collect();
    let (x_log, x_ticks, x_range) = if x_numeric {
        let xs: Vec<f64> = x_vals.iter().flatten().copied().collect();
        let mn = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let mx = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (mn > 0.0 && mx / mn >= 100.0, Vec::new(), None)
    } else {
        let ticks = categories
            .iter()
            .enumerate()
            .map(|(i, c)| (i as f64, c.clone()))
            .collect();
        (false, ticks, Some((-0.5, categories.len() as f64 - 0.5)))
    };

    // Groups: one line per combination of the other parameters.
    let others = &param_idx[1..];
    let mut groups: Vec<Vec<String>> = Vec::new();
    let group_of: Vec<usize> = rows
        .iter()
        .map(|r| {
            let key: Vec<String> = others.iter().map(|&i| cell(r, i)).collect();
            groups.iter().position(|g| *g == key).unwrap_or_else(|| {
                groups.push(key);
                groups.len() - 1
            })
        })
        .collect();
    let mut order: Vec<usize> = (0..groups.len()).collect();
    let numeric_key =
        |g: &Vec<String>| -> Option<Vec<f64>> { g.iter().map(|s| s.parse::<f64>().ok()).collect() };
    if groups.iter().all(|g| numeric_key(g).is_some()) {
        order.sort_by(|&a, &b| {
            let (ka, kb) = (numeric_key(&groups[a]), numeric_key(&groups[b]));
            ka.partial_cmp(&kb).unwrap_or(std::cmp::Ordering::Equal)
        });
    }
    let group_label = |g: &Vec<String>| -> String {
        others
            .iter()
            .zip(g)
            .map(|(&i, v)| format!("{} = {}", header[i], v))
            .collect::<Vec<_>>()
            .join(", ")
    };

    let mut files = Vec::new();
    for &mi in &metric_idx {
        let mut series = Vec::new();
        for (color, &g) in order.iter().enumerate() {
            let mut pts: Vec<(f64, f64)> = rows
                .iter()
                .enumerate()
                .filter(|(k, _)| group_of[*k] == g)
                .filter_map(|(k, r)| {
                    let y: f64 = cell(r, mi).parse().ok()?;
                    Some((x_vals[k]?, y))
                })
                .filter(|(_, y)| y.is_finite())
                .collect();
            if pts.is_empty() {
                continue;
            }
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            series.push(Series {
                label: group_label(&groups[g]),
                points: pts,
                style: Style::LineMarkers,
                color: Some(color),
            });
        }
        if series.is_empty() {
            continue;
        }
        let metric = &header[mi];
        let fig = Figure {
            title: format!("{} against {}", humanize(metric).0, header[xi]),
            x_label: header[xi].clone(),
            y_label: humanize_label(metric),
            series,
            x_log,
            x_ticks: x_ticks.clone(),
            x_range,
            ..Default::default()
        };
        files.extend(render(
            &fig,
            &out_dir.join(format!("sweep_{}", sanitize(metric))),
        )?);
    }
    if files.is_empty() {
        return Err(PlotError::NoData {
            path,
            reason: "no numeric metric column".into(),
        });
    }
    Ok(files)
}

/// "settle_time_s" → ("settle time", Some("s")).
fn humanize(name: &str) -> (String, Option<&'static str>) {
    const UNITS: [(&str, &str); 8] = [
        ("_m_s", "m/s"),
        ("_deg", "°"),
        ("_rad", "rad"),
        ("_kg", "kg"),
        ("_hz", "Hz"),
        ("_n", "N"),
        ("_s", "s"),
        ("_m", "m"),
    ];
    for (suffix, unit) in UNITS {
        if let Some(base) = name.strip_suffix(suffix)
            && !base.is_empty()
        {
            return (base.replace('_', " "), Some(unit));
        }
    }
    (name.replace('_', " "), None)
}

fn humanize_label(name: &str) -> String {
    match humanize(name) {
        (base, Some(unit)) => format!("{base} ({unit})"),
        (base, None) => base,
    }
}

/// A file-name-safe version of a column name.
fn sanitize(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metric_names_become_labels_with_units() {
        assert_eq!(humanize_label("settle_time_s"), "settle time (s)");
        assert_eq!(humanize_label("peak_phi_deg"), "peak phi (°)");
        assert_eq!(humanize_label("saturated_steps"), "saturated steps");
        assert_eq!(humanize_label("steps"), "steps");
        assert_eq!(sanitize("a.b c"), "a_b_c");
    }
}

//! Parameter sweeps (issue 6): a base scenario and parameters to vary, expanded into a
//! grid of configurations, and the one-row-per-flight table of their metrics.
//!
//! A sweep file ([`SweepSpec`], documented in `docs/sweeps.md`) names its base scenario
//! (`base = "file.toml"`, `preset = "name"` or an inline `[config]` table), optional
//! fixed overrides (`[set]`) and one or more `[[param]]`s, each a dotted config path with
//! a list of `values` or a `range = { from, to, steps, scale }`. Several parameters form
//! a grid in row-major order: the last parameter varies fastest, and a flight's grid
//! index is its position in that order.
//!
//! Overrides are applied to the `toml::Value` of the base configuration and read back
//! through the schema, so every key of [`Config`] can be swept, scalars and whole vectors
//! alike, including optional keys absent from the base (`control.q`, `scenario.points`).
//! [`Sweep::new`] checks every parameter value against the schema and every grid point
//! against [`Config::validate`], so an unknown path, a value of the wrong type or an
//! invalid grid point is an error before any flight runs.
//!
//! No I/O: the binary reads the files, runs the flights and writes `sweep.csv`, whose
//! text (header, rows, parsing for resume and merge) is defined here.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use toml::{Table, Value};

use crate::sim::{Flight, Observer, Simulation};
use crate::validate::{from_table, schema_from_table, shorten};
use crate::{Config, ConfigError};

/// Largest number of grid points (flights) of one sweep.
pub const MAX_GRID_POINTS: usize = 1_000_000;

/// The metric columns of `sweep.csv`, in order, after the parameters and `status`
/// (names as `vinsect_plot::sweep::KNOWN_METRICS`).
pub const METRICS: [&str; 10] = [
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

/// The disturbance metric columns of `sweep.csv`, after [`METRICS`], in a sweep whose
/// base has a gust or a perturbation or that sweeps `wind.gusts` or `perturbations`
/// (issue 13, docs/model.md §9.3): the largest peak excursion over the flight's events
/// (m) and the longest recovery time (s; empty when an event's window does not end
/// within 1 cm, or when there is no event).
pub const DISTURBANCE_METRICS: [&str; 2] = ["peak_excursion_m", "recovery_time_s"];

/// The first line of the resolved `sweep.toml`.
const RESOLVED_COMMENT: &str = "# Resolved by vinsect: the base scenario written out in full ([config]) and the swept\n\
# parameters; `vinsect sweep` on this file repeats the sweep.\n\n";

/// Errors of a sweep definition: all are invalid input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// The sweep file could not be read into the schema (syntax, unknown key, wrong type).
    #[error("{}", shorten_message(.0))]
    Parse(String),
    /// The sweep is malformed (no base, no parameter, an empty list, a bad range, ...).
    #[error("{}", shorten_message(.0))]
    Spec(String),
    /// A dotted path that is not a key of the scenario schema.
    #[error(
        "unknown config path `{}`: {}",
        shorten(path),
        shorten_message(message)
    )]
    UnknownPath {
        /// The dotted path as written.
        path: String,
        /// Why it was rejected.
        message: String,
    },
    /// A value the key at `path` does not accept (wrong type or shape).
    #[error(
        "invalid value {} for `{}`: {}",
        shorten(value),
        shorten(path),
        shorten_message(message)
    )]
    BadValue {
        /// The dotted path.
        path: String,
        /// The value as written.
        value: String,
        /// Why it was rejected.
        message: String,
    },
    /// A grid point whose configuration is invalid.
    #[error("grid point {index} ({}): {error}", shorten(point))]
    InvalidPoint {
        /// The grid index.
        index: usize,
        /// The swept values of the point, `path = value, ...`.
        point: String,
        /// The validation error.
        error: ConfigError,
    },
    /// A `sweep.csv` that does not belong to this sweep or is malformed.
    #[error("{}", shorten_message(.0))]
    Csv(String),
}

/// A message with long values inside: cut to a few times [`shorten`]'s length.
fn shorten_message(m: &str) -> String {
    if m.chars().count() <= 4 * crate::validate::MAX_QUOTED_CHARS {
        m.to_string()
    } else {
        shorten(m)
    }
}

/// A sweep file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Base scenario file, relative to the sweep file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<String>,
    /// Base preset (see `vinsect presets`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Fixed overrides applied to the base before the grid, by dotted path (nested tables
    /// or quoted dotted keys); not columns of `sweep.csv`.
    #[serde(default, skip_serializing_if = "Table::is_empty")]
    pub set: Table,
    /// The swept parameters, outermost first.
    #[serde(default, rename = "param")]
    pub params: Vec<ParamSpec>,
    /// Inline base scenario (a scenario file's tables); the resolved `sweep.toml` uses it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub config: Option<Table>,
}

/// One `[[param]]`: a dotted config path and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParamSpec {
    /// Dotted config path, e.g. `insect.mass_kg` or `control.q_diag`.
    pub path: String,
    /// The values, each of the key's type (a number, string, boolean or whole vector).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<Value>>,
    /// Evenly spaced numbers instead of `values`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<RangeSpec>,
}

/// `range = { from, to, steps, scale }`: `steps` numbers from `from` to `to` inclusive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    /// First value.
    pub from: Number,
    /// Last value.
    pub to: Number,
    /// Number of values (≥ 1; 1 gives `from` alone).
    pub steps: usize,
    /// Spacing, `"linear"` (default) or `"log"` (geometric; `from`, `to` > 0).
    #[serde(default)]
    pub scale: Scale,
}

/// A range end as written: integers stay integers (for integer keys such as `aero.n_span`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Number {
    /// An integer.
    Integer(i64),
    /// A float.
    Float(f64),
}

impl Number {
    fn as_f64(self) -> f64 {
        match self {
            Self::Integer(i) => i as f64,
            Self::Float(f) => f,
        }
    }
}

/// The spacing of a range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// Evenly spaced.
    #[default]
    Linear,
    /// Evenly spaced logarithms.
    Log,
}

/// Where the base scenario of a sweep comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Base<'a> {
    /// A scenario file, relative to the sweep file.
    File(&'a str),
    /// A preset.
    Preset(&'a str),
    /// An inline `[config]` table.
    Inline(&'a Table),
}

impl SweepSpec {
    /// Reads a sweep file from TOML text (schema only; [`Sweep::new`] checks the rest).
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        crate::validate::from_toml(text).map_err(|e| SweepError::Parse(e.to_string()))
    }

    /// The base scenario: exactly one of `base`, `preset` and `[config]`.
    pub fn base(&self) -> Result<Base<'_>, SweepError> {
        match (&self.base, &self.preset, &self.config) {
            (Some(f), None, None) => Ok(Base::File(f)),
            (None, Some(p), None) => Ok(Base::Preset(p)),
            (None, None, Some(t)) => Ok(Base::Inline(t)),
            _ => Err(SweepError::Spec(
                "a sweep names exactly one base scenario: `base = \"file.toml\"`, `preset = \"name\"` or a `[config]` table"
                    .into(),
            )),
        }
    }
}

/// The configuration of an inline `[config]` table (schema and validation).
pub fn config_from_table(table: &Table) -> Result<Config, ConfigError> {
    from_table(table.clone())
}

/// One swept parameter with its values expanded.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Dotted config path (the column name in `sweep.csv`).
    pub path: String,
    /// The values, in order.
    pub values: Vec<Value>,
}

/// A checked sweep: the base configuration (with `[set]` applied) and the parameter grid.
#[derive(Debug, Clone)]
pub struct Sweep {
    base: Config,
    base_value: Table,
    params: Vec<Param>,
    specs: Vec<ParamSpec>,
    len: usize,
    /// Whether `sweep.csv` has the [`DISTURBANCE_METRICS`] columns.
    disturbances: bool,
}

impl Sweep {
    /// Checks `spec` against the base configuration `base`: every path and value against
    /// the schema, the grid size, and every grid point with [`Config::validate`].
    pub fn new(spec: &SweepSpec, base: &Config) -> Result<Self, SweepError> {
        let sweep = Self::unchecked(spec, base)?;
        for index in 0..sweep.len {
            sweep.config(index)?;
        }
        Ok(sweep)
    }

    /// As [`Sweep::new`] without validating each grid point (the caller calls
    /// [`Sweep::config`] on every index, e.g. in parallel).
    pub fn unchecked(spec: &SweepSpec, base: &Config) -> Result<Self, SweepError> {
        if spec.params.is_empty() {
            return Err(SweepError::Spec(
                "a sweep needs at least one [[param]] with a `path` and `values` or a `range`"
                    .into(),
            ));
        }
        let mut base_value = match Value::try_from(base) {
            Ok(Value::Table(t)) => t,
            _ => unreachable!("a configuration serialises to a table"),
        };
        let mut set_paths = Vec::new();
        flatten(&spec.set, "", &mut set_paths);
        for (path, value) in &set_paths {
            check_path(path, value)?;
            apply(&mut base_value, path, value.clone())?;
        }
        // The schema only: `[set]` may leave the base invalid for a `[[param]]` to complete
        // (`wing.planform = "table"` with the table swept); each grid point is validated.
        let base = schema_from_table(base_value.clone())
            .map_err(|e| SweepError::Spec(format!("[set]: {e}")))?;

        let mut params = Vec::with_capacity(spec.params.len());
        for p in &spec.params {
            if params.iter().any(|q: &Param| q.path == p.path) {
                return Err(SweepError::Spec(format!("`{}` is swept twice", p.path)));
            }
            if set_paths.iter().any(|(s, _)| *s == p.path) {
                return Err(SweepError::Spec(format!(
                    "`{}` is both in [set] and swept",
                    p.path
                )));
            }
            let values = match (&p.values, &p.range) {
                (Some(v), None) => v.clone(),
                (None, Some(r)) => expand(&p.path, r)?,
                _ => {
                    return Err(SweepError::Spec(format!(
                        "[[param]] `{}`: give exactly one of `values = [...]` and `range = {{ from, to, steps }}`",
                        p.path
                    )));
                }
            };
            if values.is_empty() {
                return Err(SweepError::Spec(format!(
                    "[[param]] `{}`: `values` is empty",
                    p.path
                )));
            }
            for v in &values {
                check_path(&p.path, v)?;
            }
            params.push(Param {
                path: p.path.clone(),
                values,
            });
        }
        let len = params.iter().try_fold(1usize, |n, p| {
            n.checked_mul(p.values.len())
                .filter(|&n| n <= MAX_GRID_POINTS)
        });
        let len = len.ok_or_else(|| {
            SweepError::Spec(format!(
                "the grid has more than {MAX_GRID_POINTS} points: split the sweep"
            ))
        })?;
        let disturbances = !crate::sim::events(&base).is_empty()
            || params.iter().any(|p| {
                p.path == "wind"
                    || ["wind.gusts", "perturbations"]
                        .iter()
                        .any(|k| p.path == *k || p.path.starts_with(&format!("{k}[")))
            });
        Ok(Self {
            base,
            base_value,
            params,
            specs: spec.params.clone(),
            len,
            disturbances,
        })
    }

    /// The base configuration with `[set]` applied (read by the schema; not validated on
    /// its own: each grid point is).
    pub fn base(&self) -> &Config {
        &self.base
    }

    /// The swept parameters, outermost first.
    pub fn params(&self) -> &[Param] {
        &self.params
    }

    /// The number of grid points.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the grid is empty (never, for a checked sweep).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The value of each parameter at grid point `index` (row-major, the last parameter
    /// fastest).
    ///
    /// # Panics
    /// If `index >= self.len()`.
    pub fn point(&self, index: usize) -> Vec<&Value> {
        assert!(
            index < self.len,
            "grid index {index} out of 0..{}",
            self.len
        );
        let mut rest = index;
        let mut out = vec![&self.params[0].values[0]; self.params.len()];
        for (k, p) in self.params.iter().enumerate().rev() {
            out[k] = &p.values[rest % p.values.len()];
            rest /= p.values.len();
        }
        out
    }

    /// `path = value, ...` of grid point `index`.
    pub fn describe(&self, index: usize) -> String {
        let point = self.point(index);
        self.params
            .iter()
            .zip(point)
            .map(|(p, v)| format!("{} = {}", p.path, format_value(v)))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The configuration of grid point `index`, validated.
    ///
    /// # Panics
    /// If `index >= self.len()`.
    pub fn config(&self, index: usize) -> Result<Config, SweepError> {
        let mut table = self.base_value.clone();
        for (p, v) in self.params.iter().zip(self.point(index)) {
            apply(&mut table, &p.path, v.clone())?;
        }
        let invalid = |error| SweepError::InvalidPoint {
            index,
            point: self.describe(index),
            error,
        };
        from_table(table).map_err(invalid)
    }

    /// The resolved sweep: the base written out in full as `[config]`, `[set]` folded into
    /// it, the parameters as written.
    pub fn resolved(&self) -> SweepSpec {
        SweepSpec {
            base: None,
            preset: None,
            set: Table::new(),
            params: self.specs.clone(),
            config: Some(self.base_value.clone()),
        }
    }

    /// The text of the resolved `sweep.toml` ([`Sweep::resolved`]).
    pub fn resolved_toml(&self) -> String {
        let body = toml::to_string(&self.resolved()).expect("a sweep always serialises");
        format!("{RESOLVED_COMMENT}{body}")
    }

    /// The metric columns of this sweep's `sweep.csv`: the [`METRICS`], then the
    /// [`DISTURBANCE_METRICS`] when the flights have disturbance events.
    pub fn metric_names(&self) -> Vec<&'static str> {
        let mut names = METRICS.to_vec();
        if self.disturbances {
            names.extend(DISTURBANCE_METRICS);
        }
        names
    }

    /// The column names of `sweep.csv`: `index`, the parameter paths, `status`, the
    /// [`Sweep::metric_names`] and `error`.
    pub fn columns(&self) -> Vec<String> {
        let mut cols = vec!["index".to_string()];
        cols.extend(self.params.iter().map(|p| p.path.clone()));
        cols.push("status".into());
        cols.extend(self.metric_names().iter().map(|m| m.to_string()));
        cols.push("error".into());
        cols
    }

    /// The header line of `sweep.csv` (without the line end).
    pub fn csv_header(&self) -> String {
        csv_line(&self.columns())
    }

    /// The `sweep.csv` line of `row` (without the line end).
    ///
    /// # Panics
    /// If `row.index >= self.len()`.
    pub fn csv_row(&self, row: &Row) -> String {
        let mut cells = vec![row.index.to_string()];
        cells.extend(self.point(row.index).into_iter().map(format_value));
        cells.push(if row.error.is_none() { "ok" } else { "error" }.into());
        let m = &row.metrics;
        let f = |x: Option<f64>| x.map_or(String::new(), format_f64);
        let u = |x: Option<usize>| x.map_or(String::new(), |n| n.to_string());
        cells.extend([
            f(m.settle_time_s),
            f(m.final_distance_m),
            f(m.max_deviation_m),
            f(m.rms_deviation_m),
            f(m.phi_bar_deg),
            f(m.theta_bar_deg),
            u(m.saturated_steps),
            f(m.peak_theta_deg),
            f(m.peak_phi_deg),
            u(m.steps),
        ]);
        if self.disturbances {
            cells.extend([f(m.peak_excursion_m), f(m.recovery_time_s)]);
        }
        cells.push(
            row.error
                .as_deref()
                .map_or(String::new(), |e| e.replace(['\n', '\r'], " ")),
        );
        csv_line(&cells)
    }

    /// The text of `sweep.csv`: the header and `rows` (lines from [`Sweep::csv_row`]) in
    /// index order, each line ended by `\n`.
    pub fn csv_text(&self, rows: &BTreeMap<usize, String>) -> String {
        let mut text = self.csv_header();
        text.push('\n');
        for line in rows.values() {
            text.push_str(line);
            text.push('\n');
        }
        text
    }

    /// The rows of a `sweep.csv` written for this sweep, by grid index, each checked
    /// against the grid ([`Sweep::check_row`]) and kept in the form [`Sweep::csv_row`]
    /// writes (CRLF line ends are read as LF). A last line without its line end (a write
    /// cut short) is dropped; the second value says whether one was.
    ///
    /// # Errors
    /// [`SweepError::Csv`] when the header is not this sweep's, a row does not fit the
    /// grid, or an index is given twice with different contents.
    pub fn parse_csv(&self, text: &str) -> Result<(BTreeMap<usize, String>, bool), SweepError> {
        let header = self.csv_header();
        let mut lines = text.split_inclusive('\n');
        let first = lines.next().unwrap_or("");
        let first = first.trim_end_matches(['\n', '\r']);
        if first != header {
            return Err(SweepError::Csv(format!(
                "its header `{}` is not this sweep's `{}`",
                crate::validate::shorten(first),
                crate::validate::shorten(&header)
            )));
        }
        let mut rows = BTreeMap::new();
        let mut dropped = false;
        for (k, line) in lines.enumerate() {
            let Some(line) = line.strip_suffix('\n') else {
                dropped = true;
                break;
            };
            let line = line.strip_suffix('\r').unwrap_or(line);
            let bad = |why: String| SweepError::Csv(format!("line {}: {why}", k + 2));
            let (index, canonical) = self.check_row(line).map_err(bad)?;
            if let Some(old) = rows.insert(index, canonical.clone())
                && old != canonical
            {
                return Err(bad(format!(
                    "index {index} appears twice with different contents"
                )));
            }
        }
        Ok((rows, dropped))
    }

    /// Checks one `sweep.csv` line (without its line end) against the grid: the field
    /// count, a grid index, the parameter cells of that grid point, a status `ok` or
    /// `error` with an error message exactly when `error`, and metric cells that are empty
    /// or numbers as [`Sweep::csv_row`] writes them. Returns the index and the line as
    /// [`Sweep::csv_row`] would write it.
    ///
    /// # Errors
    /// What does not fit, in words.
    pub fn check_row(&self, line: &str) -> Result<(usize, String), String> {
        let quote = |cell: &str| crate::validate::shorten(cell);
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(line.as_bytes());
        let record = rdr
            .records()
            .next()
            .ok_or_else(|| "an empty line".to_string())?
            .map_err(|e| e.to_string())?;
        let cols = self.columns();
        if record.len() != cols.len() {
            return Err(format!(
                "{} fields, the header has {}",
                record.len(),
                cols.len()
            ));
        }
        let index: usize = record[0]
            .parse()
            .ok()
            .filter(|i: &usize| i.to_string() == record[0])
            .ok_or_else(|| format!("index `{}` is not a grid index", quote(&record[0])))?;
        if index >= self.len {
            return Err(format!("index {index} is outside the grid 0..{}", self.len));
        }
        for (k, (p, v)) in self.params.iter().zip(self.point(index)).enumerate() {
            let expected = format_value(v);
            if record[1 + k] != expected {
                return Err(format!(
                    "`{}` is `{}`, but grid point {index} has `{}`",
                    p.path,
                    quote(&record[1 + k]),
                    quote(&expected)
                ));
            }
        }
        let at = 1 + self.params.len();
        let ok = match &record[at] {
            "ok" => true,
            "error" => false,
            other => {
                return Err(format!(
                    "status `{}` is neither `ok` nor `error`",
                    quote(other)
                ));
            }
        };
        let names = self.metric_names();
        for (m, name) in names.iter().enumerate() {
            let cell = &record[at + 1 + m];
            let integer = matches!(*name, "steps" | "saturated_steps");
            let canonical = cell.is_empty()
                || if integer {
                    cell.parse::<usize>().is_ok_and(|n| n.to_string() == cell)
                } else {
                    cell.parse::<f64>().is_ok_and(|x| format_f64(x) == cell)
                };
            if !canonical {
                return Err(format!(
                    "`{name}` is `{}`, not {} as vinsect writes it",
                    quote(cell),
                    if integer { "an integer" } else { "a number" }
                ));
            }
        }
        let error = &record[at + 1 + names.len()];
        if ok != error.is_empty() {
            return Err(if ok {
                "status `ok` with an error message".into()
            } else {
                "status `error` without an error message".into()
            });
        }
        if ok && record[at + METRICS.len()].is_empty() {
            return Err("status `ok` without `steps`".into());
        }
        let cells: Vec<String> = record.iter().map(str::to_string).collect();
        Ok((index, csv_line(&cells)))
    }
}

/// The metric values of one flight; `None` is an empty cell.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RowMetrics {
    /// Settle time (s, docs/model.md §6.1); empty if it never settled.
    pub settle_time_s: Option<f64>,
    /// Distance from the final state to the destination (m).
    pub final_distance_m: Option<f64>,
    /// Tracking: largest distance to the curve (m).
    pub max_deviation_m: Option<f64>,
    /// Tracking: root-mean-square distance to the curve (m).
    pub rms_deviation_m: Option<f64>,
    /// Hover-trim stroke amplitude φ̄ (degrees).
    pub phi_bar_deg: Option<f64>,
    /// Hover-trim stroke angle θ̄ (degrees).
    pub theta_bar_deg: Option<f64>,
    /// Steps in which an input limit acted.
    pub saturated_steps: Option<usize>,
    /// Largest |θ| applied (degrees).
    pub peak_theta_deg: Option<f64>,
    /// Largest |φ| applied (degrees).
    pub peak_phi_deg: Option<f64>,
    /// Steps flown.
    pub steps: Option<usize>,
    /// Largest peak excursion over the disturbance events (m, issue 13); `None` without
    /// events.
    pub peak_excursion_m: Option<f64>,
    /// Longest recovery time over the events (s); `None` when one does not recover or
    /// there is none.
    pub recovery_time_s: Option<f64>,
}

/// One row of `sweep.csv`: a grid index, its metrics and its error, if any.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The grid index.
    pub index: usize,
    /// The metrics (those known, for a failed flight: the trim of a diverged one).
    pub metrics: RowMetrics,
    /// Why the flight failed; `None` for status ok.
    pub error: Option<String>,
}

/// A flight of a sweep: its row and, when it was flown, the flight itself.
#[derive(Debug, Clone)]
pub struct FlightOutcome {
    /// The row of `sweep.csv`.
    pub row: Row,
    /// The flight (also when it diverged), `None` when it could not start. Its records
    /// are empty ([`fly`] keeps none).
    pub flight: Option<Flight>,
}

/// Flies grid point `index` with configuration `config`. Every failure (no hover trim,
/// no stabilising gain, divergence) becomes a row with an error. No record is kept: the
/// memory of a flight does not grow with its steps.
pub fn fly(index: usize, config: &Config) -> FlightOutcome {
    fly_observed(index, config, &mut ())
}

/// As [`fly`], showing every step to `observer` (a
/// [`TrajectoryWriter`](crate::output::TrajectoryWriter) streams the trajectory to a
/// file). The flight's records are not kept; an observer that stops the flight makes it
/// fail ([`crate::ScenarioError::Stopped`]).
pub fn fly_observed(index: usize, config: &Config, observer: &mut dyn Observer) -> FlightOutcome {
    fly_with(index, config, None, observer)
}

/// As [`fly_observed`], with the envelope a `gain = "scheduled"` flight interpolates over
/// when `control.envelope_file` names one (read by the caller,
/// [`crate::input::read_envelope`]: the library reads no files).
pub fn fly_with(
    index: usize,
    config: &Config,
    envelope: Option<crate::envelope::Envelope>,
    observer: &mut dyn Observer,
) -> FlightOutcome {
    let mut metrics = RowMetrics::default();
    let fail = |metrics, e: String, flight| FlightOutcome {
        row: Row {
            index,
            metrics,
            error: Some(e),
        },
        flight,
    };
    let built = match envelope {
        None => Simulation::new(config),
        Some(e) => Simulation::builder(config).and_then(|b| b.envelope(e).build()),
    };
    let mut sim = match built {
        Ok(s) => s,
        Err(e) => return fail(metrics, e.to_string(), None),
    };
    metrics.phi_bar_deg = Some(sim.design().trim.phi.to_degrees());
    metrics.theta_bar_deg = Some(sim.design().trim.theta.to_degrees());
    let run = sim.run_observed(observer, false);
    let (flight, m) = (run.flight, run.metrics);
    metrics.steps = Some(m.steps);
    if let Some(e) = &flight.error {
        let e = e.to_string();
        return fail(metrics, e, Some(flight));
    }
    let peak = |r: [f64; 2]| (m.steps > 0).then(|| r[0].abs().max(r[1].abs()));
    metrics.settle_time_s = m.settle_time_s;
    metrics.final_distance_m = Some(m.final_distance_m);
    metrics.max_deviation_m = m.deviation.map(|d| d.max_m);
    metrics.rms_deviation_m = m.deviation.map(|d| d.rms_m);
    metrics.saturated_steps = Some(m.saturated_steps);
    metrics.peak_theta_deg = peak(m.theta_deg_range);
    metrics.peak_phi_deg = peak(m.phi_deg_range);
    let events = &m.disturbances;
    metrics.peak_excursion_m = events.iter().map(|d| d.peak_excursion_m).reduce(f64::max);
    metrics.recovery_time_s = events
        .iter()
        .map(|d| d.recovery_time_s)
        .try_fold(None, |acc: Option<f64>, r| {
            r.map(|r| Some(acc.map_or(r, |a| a.max(r))))
        })
        .flatten();
    FlightOutcome {
        row: Row {
            index,
            metrics,
            error: None,
        },
        flight: Some(flight),
    }
}

/// As [`fly_with`], with a panic of the flight caught and turned into a row with an
/// error ("internal error (a panic, please report it): …"), so that one grid point cannot
/// end a sweep. `vinsect sweep` and Python's `vinsect.sweep` fly every point through here,
/// with the configuration and envelope of [`crate::input::sweep_point`].
pub fn fly_catching(
    index: usize,
    config: &Config,
    envelope: Option<crate::envelope::Envelope>,
    observer: &mut dyn Observer,
) -> FlightOutcome {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        fly_with(index, config, envelope, observer)
    }))
    .unwrap_or_else(|panic| {
        let what = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        failed(
            index,
            format!("internal error (a panic, please report it): {what}"),
        )
    })
}

/// The row of grid point `index` that could not be flown, with its `error` and no metric.
pub fn failed(index: usize, error: String) -> FlightOutcome {
    FlightOutcome {
        row: Row {
            index,
            metrics: RowMetrics::default(),
            error: Some(error),
        },
        flight: None,
    }
}

/// The `I/N` slice of a grid for sharding: indices with `index % n == i - 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// The slice, counted from 1.
    pub i: usize,
    /// The number of slices.
    pub n: usize,
}

impl Shard {
    /// Reads `I/N` with 1 ≤ I ≤ N.
    pub fn parse(s: &str) -> Result<Self, String> {
        let bad = || format!("`{s}` is not I/N with 1 <= I <= N (e.g. 1/4)");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (i, n): (usize, usize) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if i == 0 || i > n {
            Err(bad())
        } else {
            Ok(Self { i, n })
        }
    }

    /// Whether grid index `index` belongs to this shard.
    pub fn contains(self, index: usize) -> bool {
        index % self.n == self.i - 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.i, self.n)
    }
}

/// A value as a `sweep.csv` cell: numbers in Rust's shortest round-trip form, strings
/// bare, vectors as `[1, 1, 1, 1]`.
pub fn format_value(v: &Value) -> String {
    match v {
        Value::Integer(i) => i.to_string(),
        Value::Float(f) => format_f64(*f),
        Value::String(s) => s.clone(),
        Value::Boolean(b) => b.to_string(),
        Value::Array(a) => format!(
            "[{}]",
            a.iter().map(format_value).collect::<Vec<_>>().join(", ")
        ),
        other => other.to_string(),
    }
}

/// A float in the shortest form that reads back to the same value (`1e-6`, `0.5`).
fn format_f64(x: f64) -> String {
    format!("{x:?}")
}

fn csv_line(cells: &[String]) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    w.write_record(cells)
        .expect("writing CSV to memory cannot fail");
    let mut text = String::from_utf8(w.into_inner().expect("flushing CSV to memory cannot fail"))
        .expect("UTF-8 cells");
    text.pop();
    text
}

/// The leaves of a nested table as (dotted path, value); quoted keys with dots are split.
fn flatten(table: &Table, prefix: &str, out: &mut Vec<(String, Value)>) {
    for (k, v) in table {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Table(t) => flatten(t, &path, out),
            other => out.push((path, other.clone())),
        }
    }
}

/// Checks that `path` is a key of the schema that accepts `value`: the value alone, at
/// its path in an otherwise empty scenario, must deserialise (every other key defaults).
/// Optional keys absent from a serialised configuration pass. (Public for the Python
/// package's dotted-key overrides, which follow the rules of `[set]`.)
pub fn check_path(path: &str, value: &Value) -> Result<(), SweepError> {
    let unknown = |message: &str| SweepError::UnknownPath {
        path: path.into(),
        message: message.into(),
    };
    let segments: Vec<&str> = path.split('.').collect();
    if segments.iter().any(|s| s.is_empty()) {
        return Err(unknown(
            "an empty segment (write section.key, e.g. insect.mass_kg)",
        ));
    }
    if segments.len() < 2 {
        return Err(unknown(
            "a key inside a section is needed (section.key, e.g. insect.mass_kg)",
        ));
    }
    if matches!(value, Value::Table(_)) {
        return Err(SweepError::BadValue {
            path: path.into(),
            value: format_value(value),
            message: "a table: sweep each key by its own dotted path".into(),
        });
    }
    let mut table = Table::new();
    apply(&mut table, path, value.clone())?;
    match schema_from_table::<Config>(table) {
        Ok(_) => Ok(()),
        Err(e) => {
            let message = match e {
                ConfigError::Parse { message, .. } => message,
                other => other.to_string(),
            };
            if message.contains("unknown field") {
                Err(unknown(&message))
            } else {
                Err(SweepError::BadValue {
                    path: path.into(),
                    value: format_value(value),
                    message,
                })
            }
        }
    }
}

/// Sets the key at dotted `path` in `table`, creating missing tables on the way.
pub fn apply(table: &mut Table, path: &str, value: Value) -> Result<(), SweepError> {
    let mut segments: Vec<&str> = path.split('.').collect();
    let last = segments.pop().expect("split yields at least one segment");
    let mut t = table;
    for (k, s) in segments.iter().enumerate() {
        let entry = t
            .entry(s.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        t = match entry {
            Value::Table(inner) => inner,
            _ => {
                return Err(SweepError::UnknownPath {
                    path: path.into(),
                    message: format!("`{}` is a value, not a section", segments[..=k].join(".")),
                });
            }
        };
    }
    t.insert(last.to_string(), value);
    Ok(())
}

/// The values of a range, rounded to 15 significant digits (so 1.25e-6 reads as such);
/// integers when both ends are integers and every value is whole.
fn expand(path: &str, r: &RangeSpec) -> Result<Vec<Value>, SweepError> {
    let bad = |why: &str| SweepError::Spec(format!("[[param]] `{path}`: range {why}"));
    let (from, to) = (r.from.as_f64(), r.to.as_f64());
    if !(from.is_finite() && to.is_finite()) {
        return Err(bad(&format!(
            "ends must be finite (from = {from}, to = {to})"
        )));
    }
    if r.steps == 0 || r.steps > MAX_GRID_POINTS {
        return Err(bad(&format!(
            "steps must be in 1..={MAX_GRID_POINTS} (steps = {})",
            r.steps
        )));
    }
    if r.scale == Scale::Log && !(from > 0.0 && to > 0.0) {
        return Err(bad(&format!(
            "with scale = \"log\" needs from > 0 and to > 0 (from = {from}, to = {to})"
        )));
    }
    let n = r.steps;
    let raw = (0..n).map(|i| {
        if i == 0 {
            return from;
        }
        if i == n - 1 {
            return to;
        }
        let t = i as f64 / (n - 1) as f64;
        match r.scale {
            Scale::Linear => from + (to - from) * t,
            Scale::Log => (from.ln() + (to.ln() - from.ln()) * t).exp(),
        }
    });
    let values: Vec<f64> = raw
        .map(|v| {
            format!("{v:.14e}")
                .parse()
                .expect("a formatted float parses")
        })
        .collect();
    let integers = matches!((r.from, r.to), (Number::Integer(_), Number::Integer(_)))
        && values.iter().all(|v| v.fract() == 0.0 && v.abs() < 9.0e15);
    Ok(values
        .into_iter()
        .map(|v| {
            if integers {
                Value::Integer(v as i64)
            } else {
                Value::Float(v)
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sweep(text: &str) -> Result<Sweep, SweepError> {
        let spec = SweepSpec::parse(text)?;
        let base = match spec.base()? {
            Base::Preset(p) => crate::presets::load(p).unwrap(),
            Base::Inline(t) => config_from_table(t).unwrap(),
            Base::File(_) => panic!("no files in unit tests"),
        };
        Sweep::new(&spec, &base)
    }

    /// A flight that panics (here its observer, at the third step) is the row of an
    /// internal error naming the panic, and the sweep goes on: the CLI's and Python's sweeps
    /// both fly through `fly_catching`.
    #[test]
    fn a_panicking_flight_is_a_row_with_its_message() {
        struct PanicAt(usize);
        impl Observer for PanicAt {
            fn step(&mut self, record: &crate::sim::Record) -> std::ops::ControlFlow<()> {
                self.0 -= 1;
                assert!(self.0 > 0, "observer gave up at t = {} s", record.t);
                std::ops::ControlFlow::Continue(())
            }
        }
        let s = sweep(
            r#"preset = "paper-point-to-point"
            [[param]]
            path = "sim.duration_s"
            values = [0.05]"#,
        )
        .unwrap();
        let (config, envelope) = crate::input::sweep_point(&s, 0).unwrap();
        // The panic is on this test's thread, so the test harness captures its message
        // (shown only if the test fails); the process-wide hook is left alone, since
        // replacing it would silence other tests' panics running at the same time.
        let outcome = fly_catching(0, &config, envelope, &mut PanicAt(3));
        assert!(outcome.flight.is_none());
        let error = outcome.row.error.as_deref().unwrap();
        assert!(
            error.starts_with(
                "internal error (a panic, please report it): observer gave up at t = "
            ),
            "{error}"
        );
        assert_eq!(outcome.row.metrics, RowMetrics::default());
        let line = s.csv_row(&outcome.row);
        assert!(line.starts_with("0,0.05,error,"), "{line}");
        // The same point without the panic flies.
        let (config, envelope) = crate::input::sweep_point(&s, 0).unwrap();
        let ok = fly_catching(0, &config, envelope, &mut ());
        assert_eq!(ok.row.error, None);
        assert!(ok.row.metrics.steps.unwrap() > 3);
    }

    fn floats(p: &Param) -> Vec<f64> {
        p.values.iter().map(|v| v.as_float().unwrap()).collect()
    }

    /// A sweep over gusts has the disturbance columns, filled with the largest peak
    /// excursion and the longest recovery of the flight's events, and reads back; a sweep
    /// without events keeps the columns it had.
    #[test]
    fn gust_sweeps_have_the_excursion_columns() {
        let plain = sweep(
            r#"preset = "paper-point-to-point"
            [[param]]
            path = "insect.mass_kg"
            values = [1e-6]"#,
        )
        .unwrap();
        assert_eq!(
            plain.csv_header(),
            "index,insect.mass_kg,status,settle_time_s,final_distance_m,max_deviation_m,rms_deviation_m,\
             phi_bar_deg,theta_bar_deg,saturated_steps,peak_theta_deg,peak_phi_deg,steps,error"
        );
        let s = sweep(
            r#"preset = "gust-rejection"
            [set]
            "sim.duration_s" = 3.0
            [[param]]
            path = "wind.gusts"
            values = [
                [{ amplitude_m_s = 0.1, start_s = 0.5, duration_s = 0.1, direction = [1.0, 0.0] }],
                [{ amplitude_m_s = 0.3, start_s = 0.5, duration_s = 0.1, direction = [1.0, 0.0] }],
            ]"#,
        )
        .unwrap();
        assert!(
            s.csv_header()
                .ends_with("steps,peak_excursion_m,recovery_time_s,error"),
            "{}",
            s.csv_header()
        );
        let rows: Vec<Row> = (0..2).map(|i| fly(i, &s.config(i).unwrap()).row).collect();
        let peaks: Vec<f64> = rows
            .iter()
            .map(|r| r.metrics.peak_excursion_m.unwrap())
            .collect();
        // A stronger gust pushes further (the loop is nearly linear: about 3 times).
        assert!(peaks[0] > 0.0 && peaks[1] > 2.5 * peaks[0], "{peaks:?}");
        for r in &rows {
            let line = s.csv_row(r);
            assert_eq!(s.check_row(&line).unwrap().1, line);
        }
    }

    #[test]
    fn grid_is_row_major_with_the_last_parameter_fastest() {
        let s = sweep(
            r#"preset = "paper-point-to-point"
            [[param]]
            path = "insect.mass_kg"
            range = { from = 1e-6, to = 3e-6, steps = 3 }
            [[param]]
            path = "control.q_diag"
            values = [[1, 1, 1, 1], [10, 10, 1, 1]]"#,
        )
        .unwrap();
        assert_eq!(s.len(), 6);
        assert_eq!(floats(&s.params()[0]), [1e-6, 2e-6, 3e-6]);
        assert_eq!(
            s.describe(0),
            "insect.mass_kg = 1e-6, control.q_diag = [1, 1, 1, 1]"
        );
        assert_eq!(
            s.describe(1),
            "insect.mass_kg = 1e-6, control.q_diag = [10, 10, 1, 1]"
        );
        assert_eq!(
            s.describe(5),
            "insect.mass_kg = 3e-6, control.q_diag = [10, 10, 1, 1]"
        );
        let c = s.config(3).unwrap();
        assert_eq!(
            (c.insect.mass_kg, c.control.q_diag),
            (2e-6, [10.0, 10.0, 1.0, 1.0])
        );
        // Everything else is the base's.
        assert_eq!(c.wing, s.base().wing);
        assert_eq!(c.sim.duration_s, Some(10.0));
    }

    #[test]
    fn ranges_linear_log_and_integer() {
        let s = sweep(
            r#"preset = "paper-point-to-point"
            [[param]]
            path = "insect.mass_kg"
            range = { from = 1e-6, to = 3e-6, steps = 9, scale = "linear" }
            [[param]]
            path = "air.density_kg_m3"
            range = { from = 0.01, to = 100, steps = 5, scale = "log" }
            [[param]]
            path = "aero.n_span"
            range = { from = 10, to = 40, steps = 4 }
            [[param]]
            path = "aero.n_tau"
            range = { from = 16, to = 256, steps = 5, scale = "log" }"#,
        )
        .unwrap();
        assert_eq!(
            floats(&s.params()[0]),
            [
                1e-6, 1.25e-6, 1.5e-6, 1.75e-6, 2e-6, 2.25e-6, 2.5e-6, 2.75e-6, 3e-6
            ]
        );
        assert_eq!(floats(&s.params()[1]), [0.01, 0.1, 1.0, 10.0, 100.0]);
        assert_eq!(s.params()[2].values, [10, 20, 30, 40].map(Value::Integer));
        assert_eq!(
            s.params()[3].values,
            [16, 32, 64, 128, 256].map(Value::Integer)
        );
        assert_eq!(s.len(), 9 * 5 * 4 * 5);
        assert_eq!(s.config(s.len() - 1).unwrap().aero.n_tau, 256);
    }

    #[test]
    fn single_step_range_is_its_start() {
        let s = sweep("preset = \"paper-point-to-point\"\n[[param]]\npath = \"insect.mass_kg\"\nrange = { from = 2e-6, to = 5e-6, steps = 1 }").unwrap();
        assert_eq!(floats(&s.params()[0]), [2e-6]);
    }

    fn err(text: &str) -> String {
        sweep(text).unwrap_err().to_string()
    }

    const P2P: &str = "preset = \"paper-point-to-point\"\n";

    #[test]
    fn unknown_paths_are_errors_naming_the_path() {
        for path in [
            "insect.mass",
            "insekt.mass_kg",
            "insect.mass_kg.x",
            "insect",
            "control.q_diag[0]",
            "insect..mass_kg",
        ] {
            let e = err(&format!(
                "{P2P}[[param]]\npath = \"{path}\"\nvalues = [1.0]"
            ));
            assert!(e.contains(&format!("`{path}`")), "{path}: {e}");
        }
        let e = err(&format!(
            "{P2P}[[param]]\npath = \"insect.mass\"\nvalues = [1.0]"
        ));
        assert!(e.starts_with("unknown config path `insect.mass`"), "{e}");
    }

    #[test]
    fn wrong_types_are_errors_naming_the_path() {
        for (path, value) in [
            ("insect.mass_kg", "\"heavy\""),
            ("control.q_diag", "[1, 1, 1]"),
            ("control.q_diag", "1.0"),
            ("scenario.target", "[[1, 1]]"),
            ("aero.n_span", "20.5"),
            ("insect.mass_kg", "{ value = 1 }"),
        ] {
            let e = err(&format!(
                "{P2P}[[param]]\npath = \"{path}\"\nvalues = [{value}]"
            ));
            assert!(
                e.starts_with("invalid value") && e.contains(&format!("`{path}`")),
                "{path}: {e}"
            );
        }
    }

    #[test]
    fn optional_keys_absent_from_the_base_can_be_swept() {
        let s = sweep(&format!(
            "{P2P}[[param]]\npath = \"insect.body_radius_m\"\nvalues = [1e-3, 2e-3]\n\
             [[param]]\npath = \"control.q\"\nvalues = [[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]]\n\
             [[param]]\npath = \"scenario.points\"\nvalues = [[[0, 0], [1, 1]]]\n\
             [[param]]\npath = \"wing.planform_table\"\nvalues = [[[0.0, 0.1], [1.0, 0.3]]]"
        ))
        .unwrap();
        let c = s.config(1).unwrap();
        assert_eq!(c.insect.body_radius_m, Some(2e-3));
        assert!(
            c.control.q.is_some() && c.scenario.points.is_some() && c.wing.planform_table.is_some()
        );
    }

    #[test]
    fn invalid_grid_points_are_errors_before_any_flight() {
        let e = err(&format!(
            "{P2P}[[param]]\npath = \"insect.mass_kg\"\nvalues = [1e-6, -1e-6]"
        ));
        assert!(
            e.starts_with(
                "grid point 1 (insect.mass_kg = -1e-6): invalid value for `insect.mass_kg`"
            ),
            "{e}"
        );
        let e = err(&format!(
            "{P2P}[[param]]\npath = \"wing.feathering_amplitude_deg\"\nvalues = [45, 95]"
        ));
        assert!(e.contains("`wing.feathering_amplitude_deg`"), "{e}");
    }

    #[test]
    fn malformed_sweeps_are_errors() {
        assert!(
            err("[[param]]\npath = \"insect.mass_kg\"\nvalues = [1e-6]")
                .contains("exactly one base")
        );
        assert!(
            err(&format!(
                "{P2P}base = \"x.toml\"\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [1e-6]"
            ))
            .contains("exactly one base")
        );
        assert!(err(P2P).contains("at least one [[param]]"));
        assert!(
            err(&format!(
                "{P2P}[[param]]\npath = \"insect.mass_kg\"\nvalues = []"
            ))
            .contains("empty")
        );
        assert!(
            err(&format!("{P2P}[[param]]\npath = \"insect.mass_kg\"")).contains("exactly one of")
        );
        assert!(err(&format!("{P2P}[[param]]\npath = \"insect.mass_kg\"\nrange = {{ from = 0, to = 1, steps = 3, scale = \"log\" }}")).contains("log"));
        assert!(err(&format!("{P2P}[[param]]\npath = \"insect.mass_kg\"\nrange = {{ from = 1, to = 2, steps = 0 }}")).contains("steps"));
        assert!(err(&format!("{P2P}[[param]]\npath = \"insect.mass_kg\"\nrange = {{ from = 1, to = 2, steps = 2, scael = \"log\" }}")).contains("unknown field"));
        assert!(
            err(&format!(
                "{P2P}[[param]]\npath = \"insect.mass_kg\"\nvalue = [1]"
            ))
            .contains("unknown field")
        );
        assert!(err(&format!("{P2P}[[param]]\npath = \"insect.mass_kg\"\nvalues = [1e-6]\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [2e-6]")).contains("twice"));
        assert!(err(&format!("{P2P}[set]\n\"insect.mass_kg\" = 1e-6\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [2e-6]")).contains("both"));
        let big = format!(
            "{P2P}[[param]]\npath = \"insect.mass_kg\"\nrange = {{ from = 1e-6, to = 2e-6, steps = 1000 }}\n[[param]]\npath = \"wing.frequency_hz\"\nrange = {{ from = 100, to = 200, steps = 1001 }}"
        );
        assert!(err(&big).contains("more than"));
    }

    #[test]
    fn set_overrides_the_base_in_nested_or_dotted_form() {
        for set in [
            "[set]\n\"sim.duration_s\" = 0.5",
            "[set.sim]\nduration_s = 0.5",
            "set.sim.duration_s = 0.5",
        ] {
            let s = sweep(&format!(
                "{P2P}{set}\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [1e-6]"
            ))
            .unwrap();
            assert_eq!(s.config(0).unwrap().sim.duration_s, Some(0.5), "{set}");
            assert_eq!(s.columns()[1], "insect.mass_kg");
        }
        assert!(err(&format!("{P2P}[set]\n\"sim.duration\" = 0.5\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [1e-6]")).contains("`sim.duration`"));
        assert!(err(&format!("{P2P}[set]\n\"sim.duration_s\" = -1.0\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [1e-6]")).contains("sim.duration_s"));
    }

    #[test]
    fn resolved_sweep_reads_back_to_the_same_grid() {
        let s = sweep(&format!(
            "{P2P}set.sim.duration_s = 0.5\n[[param]]\npath = \"insect.mass_kg\"\nrange = {{ from = 1e-6, to = 3e-6, steps = 5 }}\n\
             [[param]]\npath = \"aero.n_span\"\nrange = {{ from = 10, to = 20, steps = 2 }}\n\
             [[param]]\npath = \"scenario.target\"\nvalues = [[1, 1], [0.5, -0.5]]"
        ))
        .unwrap();
        let text = s.resolved_toml();
        let back = sweep(&text).unwrap();
        assert_eq!(back.resolved_toml(), text);
        assert_eq!(back.params(), s.params());
        for i in 0..s.len() {
            assert_eq!(back.config(i).unwrap(), s.config(i).unwrap());
        }
        assert_eq!(back.base().sim.duration_s, Some(0.5));
        // Keys absent from the base stay absent, so their defaults still follow other keys.
        assert_eq!(back.base().insect.body_radius_m, None);
    }

    #[test]
    fn csv_rows_format_and_parse_back() {
        let s = sweep(&format!(
            "{P2P}[[param]]\npath = \"insect.mass_kg\"\nvalues = [1e-6, 2e-6]\n[[param]]\npath = \"control.q_diag\"\nvalues = [[1, 1, 1, 1], [10, 10, 1.5, 1]]"
        ))
        .unwrap();
        assert_eq!(
            s.csv_header(),
            "index,insect.mass_kg,control.q_diag,status,settle_time_s,final_distance_m,max_deviation_m,rms_deviation_m,\
             phi_bar_deg,theta_bar_deg,saturated_steps,peak_theta_deg,peak_phi_deg,steps,error"
        );
        let ok = Row {
            index: 1,
            metrics: RowMetrics {
                settle_time_s: Some(6.173),
                final_distance_m: Some(4.295e-4),
                steps: Some(2020),
                saturated_steps: Some(0),
                ..Default::default()
            },
            error: None,
        };
        let failed = Row {
            index: 2,
            metrics: RowMetrics::default(),
            error: Some("no trim,\nat all".into()),
        };
        let (l1, l2) = (s.csv_row(&ok), s.csv_row(&failed));
        assert_eq!(
            l1,
            "1,1e-6,\"[10, 10, 1.5, 1]\",ok,6.173,0.0004295,,,,,0,,,2020,"
        );
        assert_eq!(
            l2,
            "2,2e-6,\"[1, 1, 1, 1]\",error,,,,,,,,,,,\"no trim, at all\""
        );
        let rows: BTreeMap<usize, String> = [(2, l2.clone()), (1, l1.clone())].into();
        let text = s.csv_text(&rows);
        assert_eq!(s.parse_csv(&text).unwrap(), (rows.clone(), false));
        // A last line cut short is dropped.
        let (cut, dropped) = s.parse_csv(&text[..text.len() - 5]).unwrap();
        assert!(dropped && cut.len() == 1 && cut[&1] == l1);
        // Another sweep's file, a malformed row, an index outside the grid.
        assert!(s.parse_csv("index,x\n").is_err());
        assert!(s.parse_csv(&format!("{}\n1,2\n", s.csv_header())).is_err());
        assert!(
            s.parse_csv(&format!(
                "{}\n{}\n",
                s.csv_header(),
                l1.replacen('1', "9", 1)
            ))
            .is_err()
        );
    }

    /// `--resume` and `sweep-merge` keep a row only if it fits the grid; CRLF line ends
    /// are read as LF, so the rows kept are the bytes an unsharded run writes.
    #[test]
    fn rows_are_checked_against_the_grid() {
        let s = sweep(&format!(
            "{P2P}[[param]]\npath = \"insect.mass_kg\"\nvalues = [1e-6, 2e-6]\n[[param]]\npath = \"control.q_diag\"\nvalues = [[1, 1, 1, 1], [10, 10, 1.5, 1]]"
        ))
        .unwrap();
        let good = "1,1e-6,\"[10, 10, 1.5, 1]\",ok,6.173,0.0004295,,,96.8,0.0,0,1.5,97.0,2020,";
        let failed = "2,2e-6,\"[1, 1, 1, 1]\",error,,,,,,,,,,,no trim";
        let header = s.csv_header();
        let (rows, _) = s
            .parse_csv(&format!("{header}\n{good}\n{failed}\n"))
            .unwrap();
        assert_eq!((rows[&1].as_str(), rows[&2].as_str()), (good, failed));
        let crlf = format!("{header}\r\n{good}\r\n{failed}\r\n");
        assert_eq!(s.parse_csv(&crlf).unwrap().0, rows);
        // Needless quotes are read and written back as vinsect writes them.
        let quoted = good.replacen("1,1e-6", "\"1\",\"1e-6\"", 1);
        assert_eq!(s.check_row(&quoted).unwrap().1, good);
        for (bad, why) in [
            (good.replacen("1e-6", "2e-6", 1), "grid point 1 has `1e-6`"),
            (good.replacen("1,1e-6", "01,1e-6", 1), "not a grid index"),
            (
                good.replacen("[10, 10, 1.5, 1]", "[10, 10, 1, 1]", 1),
                "`control.q_diag`",
            ),
            (
                good.replacen(",ok,", ",maybe,", 1),
                "neither `ok` nor `error`",
            ),
            (
                good.replacen("6.173", "6.1730", 1),
                "`settle_time_s` is `6.1730`",
            ),
            (good.replacen("2020", "2020.0", 1), "`steps`"),
            (good.replacen("6.173", "soon", 1), "`settle_time_s`"),
            (format!("{good}oops"), "status `ok` with an error message"),
            (
                failed.replacen("no trim", "", 1),
                "without an error message",
            ),
            (good.replacen(",2020,", ",,", 1), "without `steps`"),
            (format!("{good},"), "fields"),
            ("7,2e-6,x".to_string(), "fields"),
        ] {
            let e = s
                .parse_csv(&format!("{header}\n{bad}\n"))
                .unwrap_err()
                .to_string();
            assert!(e.contains(why) && e.contains("line 2"), "{bad}: {e}");
        }
    }

    #[test]
    fn shards_partition_the_grid() {
        assert_eq!(Shard::parse("2/3"), Ok(Shard { i: 2, n: 3 }));
        for bad in ["0/3", "4/3", "1", "a/b", "1/0"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let shards: Vec<Shard> = (1..=3).map(|i| Shard { i, n: 3 }).collect();
        for index in 0..10 {
            assert_eq!(shards.iter().filter(|s| s.contains(index)).count(), 1);
        }
    }

    #[test]
    fn a_failed_flight_is_a_row_with_its_error() {
        let mut c = crate::presets::load("paper-point-to-point").unwrap();
        c.insect.mass_kg = 1e-3; // far too heavy to hover
        c.sim.duration_s = Some(0.05);
        let out = fly(7, &c);
        assert_eq!(out.row.index, 7);
        assert!(out.row.error.is_some() && out.flight.is_none());
        c.insect.mass_kg = 2e-6;
        let out = fly(0, &c);
        assert_eq!(out.row.error, None);
        assert_eq!(out.row.metrics.steps, Some(10));
        assert!(out.row.metrics.peak_phi_deg.unwrap() > 90.0);
        assert_eq!(out.row.metrics.max_deviation_m, None);
    }

    #[test]
    fn shipped_example_sweeps_are_valid() {
        for text in [
            include_str!("../../../sweeps/mass.toml"),
            include_str!("../../../sweeps/weights.toml"),
        ] {
            let s = sweep(text).unwrap();
            assert!(s.len() >= 9);
        }
    }
}

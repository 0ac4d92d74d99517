//! What `vinsect.sweep` and `vinsect.envelope` return share: a table of NumPy columns read
//! from a CSV, the CSV's text and the TOML the CLI writes beside it; and the columns of
//! rows computed in memory (a run's trajectory and substeps, a wing-beat trace).

use std::path::Path;

use numpy::PyArray1;
use pyo3::exceptions::PyImportError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The N columns of `items`, `row` giving each item's N values.
pub fn columns_of<T, const N: usize>(items: &[T], row: impl Fn(&T) -> [f64; N]) -> [Vec<f64>; N] {
    let mut cols: [Vec<f64>; N] = std::array::from_fn(|_| Vec::with_capacity(items.len()));
    for item in items {
        for (c, v) in cols.iter_mut().zip(row(item)) {
            c.push(v);
        }
    }
    cols
}

/// The columns of `items` as a dict of 1-D float64 arrays named by `names` (in order).
pub fn column_dict<'py, 'a, T, const N: usize>(
    py: Python<'py>,
    names: impl IntoIterator<Item = &'a str>,
    items: &[T],
    row: impl Fn(&T) -> [f64; N],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, col) in names.into_iter().zip(columns_of(items, row)) {
        d.set_item(name, PyArray1::from_vec(py, col))?;
    }
    Ok(d)
}

use vinsect_scenario::folder::Outputs;

use crate::run::{folder_failure, save_table};

/// The files of a sweep (`sweep.csv`, `sweep.toml`) or an envelope (`envelope.csv`,
/// `scenario.toml`), and the CSV's columns.
pub struct CsvTable {
    /// The CSV's columns by name, each a 1-D `numpy.ndarray`.
    pub table: Py<PyDict>,
    /// The CSV's text, byte for byte the CLI's.
    pub csv: String,
    /// The TOML's text.
    pub toml: String,
    /// Number of rows.
    pub len: usize,
    /// The file names, in the order the CLI writes them: `(name, is_csv)`.
    pub files: [(&'static str, bool); 2],
    /// The kind of output folder they make.
    pub kind: Outputs,
}

impl CsvTable {
    /// The table as a `pandas.DataFrame`; `class` names the Python class in the message
    /// when pandas is missing.
    pub fn to_pandas(&self, py: Python<'_>, class: &str) -> PyResult<Py<PyAny>> {
        let pandas = py.import("pandas").map_err(|_| {
            PyImportError::new_err(format!(
                "{class}.to_pandas needs pandas: pip install pandas"
            ))
        })?;
        Ok(pandas
            .call_method1("DataFrame", (self.table.bind(py),))?
            .unbind())
    }

    /// Writes both files into `dir` (created if missing), as the CLI's `--out DIR` does
    /// (under the folder's lock; a folder of another kind of output is refused); the GIL is
    /// released while writing.
    pub fn save(&self, py: Python<'_>, dir: &Path) -> PyResult<()> {
        let files = self.files.map(|(name, is_csv)| {
            let text = if is_csv { &self.csv } else { &self.toml };
            (name, text.clone())
        });
        let kind = self.kind;
        py.detach(|| save_table(dir, kind, &files))
            .map_err(|e| folder_failure(e).into())
    }
}

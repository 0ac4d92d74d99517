//! Values between Python and the library: configurations (a path, TOML text or a nested
//! dict) into [`Config`], dotted-key overrides, and JSON and TOML values out as Python
//! objects.

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use toml::{Table, Value};
use vinsect_scenario::input::{self, Kind, ReadError, TableFileError};
use vinsect_scenario::sweep::{apply, check_path};
use vinsect_scenario::validate::{from_table, from_toml};
use vinsect_scenario::{Config, ConfigError, parse};

use crate::error::Failure;

/// Where a configuration (or a sweep) comes from, read from a Python argument.
pub enum Source {
    /// A file.
    File(PathBuf),
    /// TOML text.
    Text(String),
    /// A nested dict, as a TOML table.
    Table(Table),
}

impl Source {
    /// Reads `obj`: an `os.PathLike` is a file; a `str` is TOML text when it contains a
    /// newline or an `=`, otherwise a file; a `dict` is the tables of a TOML file.
    pub fn from_py(obj: &Bound<'_, PyAny>, what: &str) -> Result<Self, Failure> {
        if let Ok(s) = obj.cast::<PyString>() {
            let s = s.to_str()?;
            return Ok(if s.contains('\n') || s.contains('=') {
                Self::Text(s.to_string())
            } else {
                Self::File(PathBuf::from(s))
            });
        }
        if obj.cast::<PyDict>().is_ok() {
            return match to_toml(obj, "")? {
                Value::Table(t) => Ok(Self::Table(t)),
                _ => unreachable!("a dict converts to a table"),
            };
        }
        if obj.hasattr("__fspath__")? {
            return Ok(Self::File(obj.extract::<PathBuf>()?));
        }
        Err(PyTypeError::new_err(format!(
            "`{what}` must be a path, a TOML string or a dict, not {}",
            type_name(obj)
        ))
        .into())
    }
}

/// The integer argument `name` within [lo, hi]: a Python int or an object with
/// `__index__` (numpy's integers), not a bool (which Python counts as an int). Raises a
/// `TypeError` naming the argument for another type, and a `ConfigError` naming it, its
/// value and `accepted` for a value outside the range, however large (PyO3's own
/// conversion raised an `OverflowError` that named neither).
pub fn int_in(
    obj: &Bound<'_, PyAny>,
    name: &str,
    (lo, hi): (i64, i64),
    accepted: &str,
) -> Result<i64, Failure> {
    let not_an_int = || -> Failure {
        PyTypeError::new_err(format!("`{name}` must be an int, not {}", type_name(obj))).into()
    };
    if obj.is_instance_of::<PyBool>() {
        return Err(not_an_int());
    }
    let index = obj.call_method0("__index__").map_err(|_| not_an_int())?;
    match index.extract::<i64>() {
        Ok(v) if (lo..=hi).contains(&v) => Ok(v),
        _ => Err(ConfigError::Invalid {
            key: name.into(),
            value: vinsect_scenario::validate::shorten(&index.to_string()),
            accepted: accepted.into(),
        }
        .into()),
    }
}

/// The `jobs` argument of a sweep or an envelope: `None` for all the cores, else 1 to
/// `MAX_JOBS` as the CLI's `--jobs` ([`int_in`]).
pub fn jobs_arg(jobs: Option<&Bound<'_, PyAny>>) -> Result<usize, Failure> {
    use vinsect_scenario::validate::{MAX_JOBS, jobs_accepted};
    match jobs {
        None => Ok(std::thread::available_parallelism().map_or(1, usize::from)),
        Some(obj) => {
            let n = int_in(obj, "jobs", (1, MAX_JOBS as i64), &jobs_accepted())?;
            Ok(usize::try_from(n).expect("1 to MAX_JOBS"))
        }
    }
}

/// The name of the type of `obj`.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "an object".into(), |n| n.to_string())
}

/// Reads a text file within the size guard of `kind` (`vinsect_scenario::input`, as the
/// CLI); failures to read are `OSError`s naming the path, a file beyond the guard or not
/// UTF-8 a `ConfigError` naming it.
pub fn read_text(path: &Path, kind: Kind) -> Result<String, Failure> {
    input::read_text(path, kind).map_err(|e| read_failure(path, e))
}

/// The exception for a file at `path` that could not be read.
pub fn read_failure(path: &Path, e: ReadError) -> Failure {
    match e {
        ReadError::Io(e) => {
            let message = format!("cannot read {}: {e}", path.display());
            Failure::Py(match e.kind() {
                std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
                std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
                _ => PyOSError::new_err(message),
            })
        }
        e => Failure::Config {
            message: format!("{}: {e}", path.display()),
            key: None,
        },
    }
}

/// The configuration in the scenario file at `path`, validated, with its
/// `wing.kinematics.table_file` read (relative to the file's folder, as the CLI does);
/// errors name the file.
pub fn config_from_file(path: &Path) -> Result<Config, Failure> {
    let text = read_text(path, Kind::CONFIG)?;
    let in_file = |e: ConfigError| Failure::from(e).in_file(&path.display().to_string());
    let mut config: Config = from_toml(&text).map_err(in_file)?;
    let folder = path.parent().unwrap_or(Path::new(""));
    input::resolve_files(&mut config, folder).map_err(|e| match e {
        TableFileError::Read {
            path: table,
            source,
        } => match read_failure(&table, source) {
            Failure::Config { message, .. } => Failure::Config {
                message,
                key: Some("wing.kinematics.table_file".into()),
            },
            other => other,
        },
        TableFileError::Invalid(e) => in_file(e),
    })?;
    config.validate().map_err(in_file)?;
    Ok(config)
}

/// The configuration of `source`, validated; errors from a file name it, as the CLI's do.
pub fn config_from(source: Source) -> Result<Config, Failure> {
    match source {
        Source::File(p) => config_from_file(&p),
        Source::Text(t) => Ok(parse(&t)?),
        Source::Table(t) => Ok(from_table(t)?),
    }
}

/// The configuration given as `config` (None: the defaults, as the CLI without
/// `--config`).
pub fn load_config(config: Option<&Bound<'_, PyAny>>) -> Result<Config, Failure> {
    match config {
        None => Ok(Config::default()),
        Some(obj) => config_from(Source::from_py(obj, "config")?),
    }
}

/// `config` with the dotted-key `overrides` applied by the rules of a sweep's `[set]`
/// (every path and value checked against the schema), validated. A `__` in a key stands
/// for a `.` (`insect__mass_kg`), so that overrides can be keyword arguments.
pub fn with_overrides(
    config: Config,
    overrides: Option<&Bound<'_, PyDict>>,
) -> Result<Config, Failure> {
    let Some(overrides) = overrides.filter(|d| !d.is_empty()) else {
        return Ok(config);
    };
    let mut table = match Value::try_from(&config) {
        Ok(Value::Table(t)) => t,
        _ => unreachable!("a configuration serialises to a table"),
    };
    let mut seen: Vec<String> = Vec::new();
    for (k, v) in overrides.iter() {
        let key: String = k.extract()?;
        let path = key.replace("__", ".");
        if seen.contains(&path) {
            return Err(Failure::config(
                format!("`{path}` is given twice"),
                Some(path),
            ));
        }
        let value = to_toml(&v, &path)?;
        check_path(&path, &value)?;
        apply(&mut table, &path, value)?;
        seen.push(path);
    }
    Ok(from_table(table)?)
}

/// A Python value as a TOML value; `key` names it in errors. Numbers, booleans, strings,
/// lists and tuples, dicts with string keys, NumPy scalars and arrays (through `tolist`).
pub fn to_toml(obj: &Bound<'_, PyAny>, key: &str) -> Result<Value, Failure> {
    let at = |k: &str| {
        if key.is_empty() {
            k.to_string()
        } else {
            format!("{key}.{k}")
        }
    };
    if obj.is_none() {
        return Err(Failure::config(
            format!(
                "invalid value at `{key}`: None (TOML has no null: leave the key out for its default)"
            ),
            Some(key.to_string()),
        ));
    }
    if obj.cast::<PyBool>().is_ok() {
        return Ok(Value::Boolean(obj.extract()?));
    }
    if obj.cast::<PyInt>().is_ok() {
        return obj.extract::<i64>().map(Value::Integer).map_err(|_| {
            Failure::config(
                format!("invalid value at `{key}`: {obj} does not fit in a 64-bit integer"),
                Some(key.to_string()),
            )
        });
    }
    if obj.cast::<PyFloat>().is_ok() {
        return Ok(Value::Float(obj.extract()?));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_string()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut table = Table::new();
        for (k, v) in d.iter() {
            let Ok(k) = k.cast::<PyString>() else {
                return Err(PyTypeError::new_err(format!(
                    "the keys of a config dict are strings; `{key}` has a key {}",
                    type_name(&k)
                ))
                .into());
            };
            let k = k.to_str()?.to_string();
            let v = to_toml(&v, &at(&k))?;
            table.insert(k, v);
        }
        return Ok(Value::Table(table));
    }
    if obj.cast::<PyList>().is_ok() || obj.cast::<PyTuple>().is_ok() {
        let mut out = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            out.push(to_toml(&item?, &format!("{key}[{i}]"))?);
        }
        return Ok(Value::Array(out));
    }
    // NumPy scalars and arrays: their Python equivalents.
    if obj.hasattr("dtype")? && obj.hasattr("tolist")? {
        let plain = obj.call_method0("tolist")?;
        if !plain.hasattr("dtype")? {
            return to_toml(&plain, key);
        }
    }
    Err(PyTypeError::new_err(format!(
        "invalid value at `{key}`: a {} is not a configuration value (numbers, booleans, strings, lists and dicts are)",
        type_name(obj)
    ))
    .into())
}

/// A TOML value as a Python object (tables as dicts, arrays as lists).
pub fn toml_to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        Value::Float(f) => f.into_pyobject(py)?.into_any(),
        Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let list = PyList::empty(py);
            for x in a {
                list.append(toml_to_py(py, x)?)?;
            }
            list.into_any()
        }
        Value::Table(t) => {
            let dict = PyDict::new(py);
            for (k, x) in t {
                dict.set_item(k, toml_to_py(py, x)?)?;
            }
            dict.into_any()
        }
    })
}

/// A configuration as a nested dict.
pub fn config_to_py<'py>(py: Python<'py>, config: &Config) -> PyResult<Bound<'py, PyAny>> {
    let v = Value::try_from(config).expect("a configuration always serialises");
    toml_to_py(py, &v)
}

/// A JSON value as a Python object, as `json.loads` reads its text (integers as `int`,
/// other numbers as `float`, objects as dicts).
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as J;
    Ok(match v {
        J::Null => py.None().into_bound(py),
        J::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        J::Number(n) => {
            if let Some(i) = n.as_i64() {
                i.into_pyobject(py)?.into_any()
            } else if let Some(u) = n.as_u64() {
                u.into_pyobject(py)?.into_any()
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any()
            }
        }
        J::String(s) => s.into_pyobject(py)?.into_any(),
        J::Array(a) => {
            let list = PyList::empty(py);
            for x in a {
                list.append(json_to_py(py, x)?)?;
            }
            list.into_any()
        }
        J::Object(o) => {
            let dict = PyDict::new(py);
            for (k, x) in o {
                dict.set_item(k, json_to_py(py, x)?)?;
            }
            dict.into_any()
        }
    })
}

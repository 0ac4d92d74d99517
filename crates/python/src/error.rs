//! Failures of the library as Python exceptions: `vinsect.ConfigError` (invalid input,
//! naming the key) and `vinsect.ModelError` (no trim, no stabilising gain, a diverging
//! flight), the classes defined in `vinsect/_errors.py`.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vinsect_lqr::LqrError;
use vinsect_scenario::sweep::SweepError;
use vinsect_scenario::{ConfigError, ScenarioError};

/// A failure, built without the GIL (inside a flight) and raised when it is held again.
#[derive(Debug)]
pub enum Failure {
    /// Invalid input: `vinsect.ConfigError(message, key=key)`.
    Config {
        /// The message, naming the key.
        message: String,
        /// The dotted key (or argument name), when known.
        key: Option<String>,
    },
    /// The model cannot do it: `vinsect.ModelError(message, run=run)`.
    Model {
        /// The message.
        message: String,
        /// The partial run of a flight that failed part-way.
        run: Option<Py<crate::run::Run>>,
    },
    /// A Python exception as it is (an interrupt, an I/O or type error).
    Py(PyErr),
}

impl Failure {
    /// An invalid input named `key`.
    pub fn config(message: impl Into<String>, key: impl Into<Option<String>>) -> Self {
        Self::Config {
            message: message.into(),
            key: key.into(),
        }
    }

    /// A model failure.
    pub fn model(message: impl Into<String>) -> Self {
        Self::Model {
            message: message.into(),
            run: None,
        }
    }

    /// The same failure with "PREFIX: " before its message (the file it came from).
    pub fn in_file(self, prefix: &str) -> Self {
        match self {
            Self::Config { message, key } => Self::Config {
                message: format!("{prefix}: {message}"),
                key,
            },
            Self::Model { message, run } => Self::Model {
                message: format!("{prefix}: {message}"),
                run,
            },
            other => other,
        }
    }
}

impl From<PyErr> for Failure {
    fn from(e: PyErr) -> Self {
        Self::Py(e)
    }
}

impl From<ConfigError> for Failure {
    fn from(e: ConfigError) -> Self {
        let key = config_key(&e);
        Self::config(e.to_string(), key)
    }
}

/// The dotted key a configuration error names.
fn config_key(e: &ConfigError) -> Option<String> {
    match e {
        ConfigError::Parse { key, .. } => key.clone(),
        ConfigError::Invalid { key, .. } => Some(key.clone()),
    }
}

impl From<ScenarioError> for Failure {
    fn from(e: ScenarioError) -> Self {
        let key = match &e {
            ScenarioError::Config(c) => config_key(c),
            ScenarioError::TrimOutsideLimits { key, .. } => Some((*key).to_string()),
            ScenarioError::Weights(_) => Some("control".into()),
            _ => None,
        };
        if e.is_input_error() {
            Self::config(e.to_string(), key)
        } else {
            Self::model(e.to_string())
        }
    }
}

impl From<SweepError> for Failure {
    fn from(e: SweepError) -> Self {
        let key = match &e {
            SweepError::UnknownPath { path, .. } | SweepError::BadValue { path, .. } => {
                Some(path.clone())
            }
            SweepError::InvalidPoint { error, .. } => config_key(error),
            _ => None,
        };
        Self::config(e.to_string(), key)
    }
}

impl From<LqrError> for Failure {
    /// As `vinsect care`: a malformed problem is invalid input, the lack of a stabilising
    /// solution a model failure.
    fn from(e: LqrError) -> Self {
        let key = match &e {
            LqrError::NotSquare { matrix, .. }
            | LqrError::DimensionMismatch { matrix, .. }
            | LqrError::NonFinite { matrix, .. }
            | LqrError::NotSymmetric { matrix, .. } => Some(matrix.to_lowercase()),
            LqrError::RNotPositiveDefinite { .. } => Some("r".into()),
            LqrError::QNotPositiveSemidefinite { .. } => Some("q".into()),
            _ => None,
        };
        let input = matches!(
            e,
            LqrError::NotSquare { .. }
                | LqrError::DimensionMismatch { .. }
                | LqrError::NonFinite { .. }
                | LqrError::NotSymmetric { .. }
                | LqrError::RNotPositiveDefinite { .. }
                | LqrError::QNotPositiveSemidefinite { .. }
                | LqrError::InvalidOption(_)
        );
        if input {
            Self::config(e.to_string(), key)
        } else {
            Self::model(e.to_string())
        }
    }
}

/// An instance of `vinsect._errors.NAME(message, **kwargs)` as a `PyErr`.
fn raise(py: Python<'_>, name: &str, message: &str, kwargs: &Bound<'_, PyDict>) -> PyErr {
    let made = py
        .import("vinsect._errors")
        .and_then(|m| m.getattr(name))
        .and_then(|cls| cls.call((message,), Some(kwargs)));
    match made {
        Ok(instance) => PyErr::from_value(instance),
        // The package is incomplete (the native module imported alone): plain classes.
        Err(_) if name == "ConfigError" => PyValueError::new_err(message.to_string()),
        Err(_) => PyRuntimeError::new_err(message.to_string()),
    }
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> Self {
        Python::attach(|py| {
            let kwargs = PyDict::new(py);
            match f {
                Failure::Config { message, key } => {
                    if kwargs.set_item("key", key).is_err() {
                        return PyValueError::new_err(message);
                    }
                    raise(py, "ConfigError", &message, &kwargs)
                }
                Failure::Model { message, run } => {
                    if kwargs.set_item("run", run).is_err() {
                        return PyRuntimeError::new_err(message);
                    }
                    raise(py, "ModelError", &message, &kwargs)
                }
                Failure::Py(e) => e,
            }
        })
    }
}

//! The binary's error type and its exit codes.

use vinsect_scenario::{ConfigError, ScenarioError};

/// A failed command, classified by exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Invalid input: flags, config values, malformed files (exit code 2).
    #[error("{0}")]
    Input(String),
    /// The model cannot do what was asked (exit code 3).
    #[error("{0}")]
    Model(String),
    /// An input/output failure (exit code 4).
    #[error("{0}")]
    Io(String),
}

impl CliError {
    /// The process exit code of this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Input(_) => 2,
            Self::Model(_) => 3,
            Self::Io(_) => 4,
        }
    }

    /// An I/O failure on `path`.
    pub fn io(what: &str, path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        Self::Io(format!("cannot {what} {}: {e}", path.display()))
    }
}

impl From<ConfigError> for CliError {
    fn from(e: ConfigError) -> Self {
        Self::Input(e.to_string())
    }
}

impl From<ScenarioError> for CliError {
    fn from(e: ScenarioError) -> Self {
        if e.is_input_error() {
            Self::Input(e.to_string())
        } else {
            Self::Model(e.to_string())
        }
    }
}

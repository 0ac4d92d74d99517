//! The binary's error type and its exit codes.

use std::path::{Path, PathBuf};

use vinsect_lqr::LqrError;
use vinsect_scenario::sweep::SweepError;
use vinsect_scenario::{ConfigError, ScenarioError};

/// Exit code of an interrupted sweep (128 + SIGINT, as shells report it).
pub const EXIT_INTERRUPTED: u8 = 130;

/// A failed command, with its cause; [`CliError::exit_code`] classifies it.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// An invalid configuration, read from `path` if it came from a file (exit code 2).
    #[error("{}{source}", in_file(path.as_deref()))]
    Config {
        /// The file it was read from.
        path: Option<PathBuf>,
        /// What is wrong.
        #[source]
        source: ConfigError,
    },
    /// A scenario that is invalid (exit code 2) or that the model cannot fly (3).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// An invalid sweep file (exit code 2).
    #[error("{}: {source}", path.display())]
    Sweep {
        /// The sweep file (or the `sweep.csv` that does not fit it).
        path: PathBuf,
        /// What is wrong.
        #[source]
        source: Box<SweepError>,
    },
    /// A CARE problem that is invalid (exit code 2) or has no stabilising solution (3).
    #[error("{}: {source}", path.display())]
    Care {
        /// The problem file.
        path: PathBuf,
        /// Why it was not solved.
        #[source]
        source: LqrError,
    },
    /// A file that is not JSON (exit code 2).
    #[error("{}: not JSON: {source}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        #[source]
        source: serde_json::Error,
    },
    /// A flight that failed after some steps; their outputs were written (exit code 3).
    #[error("{source}; the {steps} steps before it are in {}", partial.display())]
    Flight {
        /// Why the flight failed.
        #[source]
        source: ScenarioError,
        /// Steps flown before it.
        steps: usize,
        /// The partial trajectory written.
        partial: PathBuf,
    },
    /// Other invalid input: flags, malformed files (exit code 2).
    #[error("{0}")]
    Input(String),
    /// An input/output failure on `path` (exit code 4).
    #[error("cannot {what} {}: {source}", path.display())]
    Io {
        /// What was being done ("read", "write", ...).
        what: &'static str,
        /// The file or folder.
        path: PathBuf,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
    /// The worker threads of a sweep could not be started (exit code 4).
    #[error("cannot start {jobs} worker threads: {source}")]
    Threads {
        /// The number asked for.
        jobs: usize,
        /// The cause.
        #[source]
        source: rayon::ThreadPoolBuildError,
    },
    /// A figure that could not be read from its files (exit code 2) or written (4).
    #[error(transparent)]
    Plot(#[from] vinsect_plot::PlotError),
    /// A sweep stopped by Ctrl-C or SIGTERM, its rows so far written (exit code 130).
    #[error("interrupted")]
    Interrupted,
    /// The model cannot give what was asked (a non-finite force; exit code 3).
    #[error("{0}")]
    Model(String),
    /// An output folder another process is writing (exit code 4).
    #[error(
        "{} is in use: {holder} is writing it (wait for it to finish, or choose another --out)",
        dir.display()
    )]
    Busy {
        /// The folder.
        dir: PathBuf,
        /// Who holds it, in words ("PID 123 (sweep)").
        holder: String,
    },
    /// `vinsect serve` cannot listen on its port (taken, or not allowed; exit code 4).
    #[error("{0}")]
    Serve(String),
    /// Standard output was closed by its reader (`vinsect hover | head -1`): the command
    /// ends quietly with exit code 0, as Unix tools do.
    #[error("standard output closed")]
    StdoutClosed,
}

/// A message cut to a readable length (a whole message of a few kB at most; the values
/// inside it are already cut by the library).
pub fn shorten(message: &str) -> String {
    const MAX: usize = 4000;
    if message.len() <= MAX {
        return message.to_string();
    }
    let mut end = MAX;
    while !message.is_char_boundary(end) {
        end -= 1;
    }
    format!("{}[... {} bytes cut]", &message[..end], message.len() - end)
}

/// "PATH: " or nothing.
fn in_file(path: Option<&Path>) -> String {
    path.map_or(String::new(), |p| format!("{}: ", p.display()))
}

impl From<vinsect_scenario::folder::FolderError> for CliError {
    fn from(e: vinsect_scenario::folder::FolderError) -> Self {
        use vinsect_scenario::folder::FolderError;
        match e {
            FolderError::OtherKind(message) => Self::Input(message),
            FolderError::Busy { dir, holder } => Self::Busy { dir, holder },
            FolderError::Io { what, path, source } => Self::Io { what, path, source },
        }
    }
}

impl CliError {
    /// The process exit code of this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Config { .. } | Self::Sweep { .. } | Self::Json { .. } | Self::Input(_) => 2,
            Self::Scenario(e) if e.is_input_error() => 2,
            Self::Care { source, .. } if care_input_error(source) => 2,
            Self::Scenario(_) | Self::Care { .. } | Self::Flight { .. } | Self::Model(_) => 3,
            Self::Plot(e) if !e.is_io() => 2,
            Self::Io { .. }
            | Self::Threads { .. }
            | Self::Busy { .. }
            | Self::Plot(_)
            | Self::Serve(_) => 4,
            Self::Interrupted => EXIT_INTERRUPTED,
            Self::StdoutClosed => 0,
        }
    }

    /// The same error, an I/O failure saying `what` was being done instead (the key that
    /// names the file: "read the `wing.kinematics.table_file`").
    pub fn naming(self, what: &'static str) -> Self {
        match self {
            Self::Io { path, source, .. } => Self::Io { what, path, source },
            other => other,
        }
    }

    /// An I/O failure on `path`.
    pub fn io(what: &'static str, path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            what,
            path: path.to_path_buf(),
            source,
        }
    }

    /// A sweep-definition error in the file `path`.
    pub fn sweep_in(path: &Path, source: SweepError) -> Self {
        Self::Sweep {
            path: path.to_path_buf(),
            source: Box::new(source),
        }
    }

    /// A configuration error in the file `path`.
    pub fn config_in(path: &Path, source: ConfigError) -> Self {
        Self::Config {
            path: Some(path.to_path_buf()),
            source,
        }
    }
}

/// Whether a CARE failure is the problem's fault (invalid input) rather than the lack of a
/// stabilising solution.
fn care_input_error(e: &LqrError) -> bool {
    matches!(
        e,
        LqrError::NotSquare { .. }
            | LqrError::DimensionMismatch { .. }
            | LqrError::NonFinite { .. }
            | LqrError::NotSymmetric { .. }
            | LqrError::RNotPositiveDefinite { .. }
            | LqrError::QNotPositiveSemidefinite { .. }
            | LqrError::InvalidOption(_)
    )
}

impl From<ConfigError> for CliError {
    fn from(source: ConfigError) -> Self {
        Self::Config { path: None, source }
    }
}

#[cfg(test)]
mod tests {
    use std::error::Error;

    use super::*;

    /// The cause of a failure travels with it: a configuration error, a failed design and an
    /// I/O failure can each be traced to the error that caused them, and each keeps its
    /// exit code.
    #[test]
    fn errors_keep_their_cause_and_exit_code() {
        let config = ConfigError::invalid("insect.mass_kg", -1.0, "finite and > 0 kg");
        let e = CliError::config_in(Path::new("x.toml"), config.clone());
        assert_eq!(e.exit_code(), 2);
        let source = e.source().expect("a cause");
        assert_eq!(source.downcast_ref::<ConfigError>(), Some(&config));
        assert!(e.to_string().starts_with("x.toml: ") && e.to_string().contains("insect.mass_kg"));

        let lqr = LqrError::DimensionMismatch {
            matrix: "B",
            detail: "A and B have different row counts: 3 vs 2".into(),
        };
        let e = CliError::from(ScenarioError::Lqr(lqr.clone()));
        assert_eq!(e.exit_code(), 3);
        let mut chain = Vec::new();
        let mut cause = e.source();
        while let Some(c) = cause {
            chain.push(c.to_string());
            cause = c.source();
        }
        assert!(chain.contains(&lqr.to_string()), "{chain:?}");

        let io = std::io::Error::new(std::io::ErrorKind::PermissionDenied, "denied");
        let e = CliError::io("write", Path::new("out/summary.json"), io);
        assert_eq!(e.exit_code(), 4);
        assert!(e.source().is_some_and(|s| s.to_string() == "denied"));
    }
}

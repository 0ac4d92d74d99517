//! Reading an input file with a size guard, for the CLI and the Python package alike.
//!
//! A path given for a configuration (`--config`, a sweep's file, `config=` in Python) may
//! name something that never ends (`/dev/zero`, a pipe left open) or a large data file
//! given by mistake; read whole, either would fill the memory before any message. A
//! configuration is therefore read up to [`MAX_CONFIG_BYTES`]. Tables (a `sweep.csv`
//! read on `--resume`, an envelope, a kinematics table, a run's `trajectory.csv`) may be
//! large by right: a regular file is read whatever its size (the size is the user's
//! choice and known), a stream up to [`MAX_STREAM_TABLE_BYTES`].

use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

use crate::config::{Config, KinematicsKind, beat_table_from_csv};
use crate::validate::ConfigError;

/// Largest configuration text read (bytes): 64 MiB. A scenario is a few kB; the largest
/// legitimate configuration, a sweep file listing the 10⁶ values its grid may hold
/// ([`crate::sweep::MAX_GRID_POINTS`]), is ≈ 25 MB.
pub const MAX_CONFIG_BYTES: u64 = 64 << 20;

/// Largest table read from something that is not a regular file (a pipe, a device):
/// 4 GiB, beyond a 10⁶-row `sweep.csv` (≈ 120 bytes a row) or the 1,000,000 rows of the
/// longest run the default step limit allows (≈ 180 MB).
pub const MAX_STREAM_TABLE_BYTES: u64 = 4 << 30;

/// What a file is read as, which sets its size guard.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A configuration (TOML or JSON): at most [`MAX_CONFIG_BYTES`] (or the given number
    /// of bytes, for `vinsect care`, whose matrices grow with `--max-n`).
    Config(u64),
    /// A table (CSV): a regular file whole, a stream up to [`MAX_STREAM_TABLE_BYTES`].
    Table,
}

impl Kind {
    /// A configuration with the default guard, [`MAX_CONFIG_BYTES`].
    pub const CONFIG: Self = Self::Config(MAX_CONFIG_BYTES);
}

/// Why a file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The operating system's error (not found, permission, …).
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The bytes are not UTF-8 text.
    #[error(
        "not UTF-8 text (an invalid byte at offset {offset}, line {line}): scenario, sweep \
         and CARE files are UTF-8"
    )]
    NotUtf8 {
        /// The offset of the first invalid byte (bytes from the start).
        offset: usize,
        /// Its line (1-based).
        line: usize,
    },
    /// The file is larger than its kind allows.
    #[error("{}", too_large(*size, *limit, what))]
    TooLarge {
        /// The file's size (bytes), when it is a regular file; `None` for a stream, of
        /// which more than `limit` bytes were read.
        size: Option<u64>,
        /// The guard (bytes).
        limit: u64,
        /// `"a configuration"` or `"a table read from a stream"`.
        what: &'static str,
    },
}

fn too_large(size: Option<u64>, limit: u64, what: &str) -> String {
    let mib = |b: u64| b as f64 / f64::from(1u32 << 20);
    match size {
        Some(s) => format!(
            "{:.1} MiB is more than {what} may hold ({:.0} MiB): is this the right file?",
            mib(s),
            mib(limit)
        ),
        None => format!(
            "more than {:.0} MiB read, the most {what} may hold (is the path a stream or a \
             device that does not end, such as /dev/zero?)",
            mib(limit)
        ),
    }
}

/// The bytes of the file at `path`, within the guard of `kind`.
pub fn read_bytes(path: &Path, kind: Kind) -> Result<Vec<u8>, ReadError> {
    let mut file = File::open(path)?;
    let meta = file.metadata()?;
    let (limit, what) = match kind {
        Kind::Config(limit) => (limit, "a configuration"),
        Kind::Table if meta.is_file() => return Ok(std::fs::read(path)?),
        Kind::Table => (MAX_STREAM_TABLE_BYTES, "a table read from a stream"),
    };
    if meta.is_file() && meta.len() > limit {
        return Err(ReadError::TooLarge {
            size: Some(meta.len()),
            limit,
            what,
        });
    }
    let mut bytes = Vec::new();
    // One byte beyond the guard tells a file of exactly `limit` bytes from a longer one.
    (&mut file).take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge {
            size: meta.is_file().then_some(bytes.len() as u64),
            limit,
            what,
        });
    }
    Ok(bytes)
}

/// The text of the file at `path` (UTF-8), within the guard of `kind`.
pub fn read_text(path: &Path, kind: Kind) -> Result<String, ReadError> {
    String::from_utf8(read_bytes(path, kind)?).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..offset]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1;
        ReadError::NotUtf8 { offset, line }
    })
}

/// Why `wing.kinematics.table_file` could not be read into the configuration.
#[derive(Debug, thiserror::Error)]
pub enum TableFileError {
    /// The file could not be read.
    #[error("cannot read the `wing.kinematics.table_file` {}: {source}", path.display())]
    Read {
        /// The file's path (relative to the working folder).
        path: PathBuf,
        /// Why.
        source: ReadError,
    },
    /// A line of it is not a row of three numbers (the error names the file and line).
    #[error(transparent)]
    Invalid(#[from] ConfigError),
}

/// Resolves the files a scenario file names, relative to `folder` (the scenario file's),
/// so that the configuration no longer depends on where it was read from:
///
/// - `wing.kinematics.table_file` is read into `wing.kinematics.table` when `kind =
///   "table"` ([`read_beat_table`]);
/// - a relative `control.envelope_file` becomes the absolute path of the file (symbolic
///   links and `..` resolved when it exists), which the flight reads. A run's
///   `scenario.toml` then names the envelope it flew with, and flies again from its own
///   folder or any other.
pub fn resolve_files(config: &mut Config, folder: &Path) -> Result<(), TableFileError> {
    if let Some(file) = &config.control.envelope_file {
        let path = folder.join(file);
        let path = std::fs::canonicalize(&path)
            .or_else(|_| std::path::absolute(&path))
            .unwrap_or(path);
        config.control.envelope_file = Some(path.display().to_string());
    }
    read_beat_table(config, folder)
}

/// Reads `wing.kinematics.table_file`, relative to `folder` (the scenario file's), into
/// `wing.kinematics.table` when `kind = "table"` (docs/model.md §9.5); the file's path is
/// kept in `table_file` as read, so that messages and the written `scenario.toml` name
/// it. Does nothing for other kinematics, for an inline table, or for a table already read.
pub fn read_beat_table(config: &mut Config, folder: &Path) -> Result<(), TableFileError> {
    let k = &config.wing.kinematics;
    if k.kind != KinematicsKind::Table || k.table.is_some() {
        return Ok(());
    }
    let Some(file) = k.table_file.clone() else {
        return Ok(());
    };
    let path = folder.join(&file);
    let text = read_text(&path, Kind::Table).map_err(|source| TableFileError::Read {
        path: path.clone(),
        source,
    })?;
    let rows = beat_table_from_csv(&text).map_err(|(line, what)| ConfigError::Invalid {
        key: format!(
            "wing.kinematics.table_file `{}` line {line}",
            path.display()
        ),
        value: file.clone(),
        accepted: what,
    })?;
    config.wing.kinematics.table_file = Some(path.display().to_string());
    config.wing.kinematics.table = Some(rows);
    Ok(())
}

/// Why the envelope that `control.envelope_file` names could not be read.
#[derive(Debug, thiserror::Error)]
pub enum EnvelopeFileError {
    /// A file could not be read: `what` is `"read the `control.envelope_file`"` or `"read
    /// the scenario.toml beside `control.envelope_file`"`.
    #[error("cannot {what} {}: {source}", path.display())]
    Read {
        /// Which file, as an action.
        what: &'static str,
        /// The file's path.
        path: PathBuf,
        /// Why.
        source: ReadError,
    },
    /// The files are not an envelope for this configuration (the error names the key).
    #[error("{}: {source}", path.display())]
    Invalid {
        /// The envelope's path.
        path: PathBuf,
        /// What is wrong.
        source: ConfigError,
    },
}

/// The configuration of grid point `index` of `sweep` and the envelope its scheduled gain
/// interpolates over (`control.envelope_file`, read for each point, so that a point whose
/// physics differ from the envelope's fails in its row naming the key), ready for
/// [`crate::sweep::fly_catching`]; else the message of the point's row
/// ([`crate::sweep::failed`]). The envelope's path is relative to the working folder
/// (absolute once the sweep's base file was loaded, [`resolve_files`]).
pub fn sweep_point(
    sweep: &crate::sweep::Sweep,
    index: usize,
) -> Result<(Config, Option<crate::envelope::Envelope>), String> {
    let config = sweep.config(index).map_err(|e| e.to_string())?;
    let envelope = read_envelope(&config, Path::new("")).map_err(|e| e.to_string())?;
    Ok((config, envelope))
}

/// The envelope that `control.envelope_file` names (relative to `folder`; absolute once
/// its scenario file was loaded, [`resolve_files`]) with the `scenario.toml` beside it,
/// for a `gain = "scheduled"` flight; `None` without the key or with another gain. The
/// simulation library reads no files: `vinsect run`, `vinsect sweep` and Python read it
/// here and pass it to [`crate::SimulationBuilder::envelope`].
pub fn read_envelope(
    config: &Config,
    folder: &Path,
) -> Result<Option<crate::envelope::Envelope>, EnvelopeFileError> {
    let Some(file) = config
        .control
        .envelope_file
        .as_ref()
        .filter(|_| config.control.gain == crate::config::GainKind::Scheduled)
    else {
        return Ok(None);
    };
    let path = folder.join(file);
    let read = |what, path: &Path| {
        read_text(path, Kind::Table).map_err(|source| EnvelopeFileError::Read {
            what,
            path: path.to_path_buf(),
            source,
        })
    };
    let csv = read("read the `control.envelope_file`", &path)?;
    let toml = read(
        "read the scenario.toml beside `control.envelope_file`",
        &path.with_file_name("scenario.toml"),
    )?;
    crate::envelope::Envelope::from_files(&csv, &toml)
        .map(Some)
        .map_err(|source| EnvelopeFileError::Invalid { path, source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_configuration_beyond_its_guard_is_refused_with_its_size() {
        let dir = std::env::temp_dir().join(format!("vinsect-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("big.toml");
        std::fs::write(&path, vec![b'#'; 2000]).unwrap();
        // Exactly at the guard: read; one byte more: refused, naming both sizes.
        assert_eq!(read_bytes(&path, Kind::Config(2000)).unwrap().len(), 2000);
        let e = read_bytes(&path, Kind::Config(1999)).unwrap_err();
        assert!(
            matches!(
                e,
                ReadError::TooLarge {
                    size: Some(2000),
                    limit: 1999,
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(
            e.to_string().contains("more than a configuration may hold"),
            "{e}"
        );
        // A table that is a regular file is read whatever its size.
        assert_eq!(read_bytes(&path, Kind::Table).unwrap().len(), 2000);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_stream_that_never_ends_is_cut_at_the_guard() {
        let e = read_bytes(Path::new("/dev/zero"), Kind::Config(1 << 16)).unwrap_err();
        assert!(
            matches!(
                e,
                ReadError::TooLarge {
                    size: None,
                    limit: 65536,
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(e.to_string().contains("/dev/zero"), "{e}");
    }

    #[test]
    fn a_missing_file_is_the_systems_error() {
        let e = read_bytes(Path::new("/nonexistent/vinsect.toml"), Kind::CONFIG).unwrap_err();
        match e {
            ReadError::Io(io) => assert_eq!(io.kind(), std::io::ErrorKind::NotFound),
            other => panic!("{other:?}"),
        }
    }
}

//! Writing outputs: text to stdout that never panics, inputs read as UTF-8 text, and single
//! files replaced atomically (a run's set of files is published by [`crate::folder`]).

use std::fmt;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use vinsect_scenario::input::{self, Kind, ReadError};

use crate::error::CliError;

/// Writes formatted text to stdout, flushed: a closed pipe is [`CliError::StdoutClosed`]
/// (the command ends quietly, as Unix tools do), any other failure (a full disk) an I/O
/// error (exit code 4).
pub fn write_stdout(args: fmt::Arguments<'_>) -> Result<(), CliError> {
    let mut out = io::stdout().lock();
    out.write_fmt(args)
        .and_then(|()| out.flush())
        .map_err(|e| match e.kind() {
            io::ErrorKind::BrokenPipe => CliError::StdoutClosed,
            _ => CliError::io("write", Path::new("standard output"), e),
        })
}

/// `println!` that returns an error instead of panicking (see [`write_stdout`]).
macro_rules! outln {
    () => {
        $crate::output::write_stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::output::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprintln!` that never panics: a diagnostic that cannot be written is dropped (stderr
/// closed or full must not change what the command does).
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

pub(crate) use {errln, outln};

/// Prints `value` as pretty JSON on stdout.
pub fn print_json(value: &serde_json::Value) -> Result<(), CliError> {
    outln!(
        "{}",
        serde_json::to_string_pretty(value).expect("a JSON value always serialises")
    )
}

/// Reads a text file within the size guard of `kind` (`vinsect_scenario::input`): a
/// failure to read is an I/O error naming the path (exit code 4); a file beyond the guard
/// and bytes that are not UTF-8 are malformed input (exit code 2).
pub fn read_text(path: &Path, kind: Kind) -> Result<String, CliError> {
    input::read_text(path, kind).map_err(|e| read_error(path, e))
}

/// [`read_text`], with `None` for a file that does not exist.
pub fn read_text_if_present(path: &Path, kind: Kind) -> Result<Option<String>, CliError> {
    match input::read_text(path, kind) {
        Ok(text) => Ok(Some(text)),
        Err(ReadError::Io(e)) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(read_error(path, e)),
    }
}

/// The CLI's error for a file at `path` that could not be read.
pub fn read_error(path: &Path, e: ReadError) -> CliError {
    match e {
        ReadError::Io(e) => CliError::io("read", path, e),
        e => CliError::Input(format!("{}: {e}", path.display())),
    }
}

/// Writes `files` (name, contents) into `dir`, each replaced atomically: every file is
/// first written beside its target under a temporary name, and only when all are written
/// are they renamed over the old ones, in order. A failure removes every temporary file;
/// a file already renamed stays (list the file that makes a folder's pair consistent
/// last). The caller holds the folder's lock ([`vinsect_scenario::folder::FolderLock`]), so no other
/// vinsect writes there meanwhile.
pub fn write_atomically(dir: &Path, files: &[(&str, &str)]) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|e| CliError::io("create the output folder", dir, e))?;
    let pid = std::process::id();
    let mut staged: Vec<(PathBuf, PathBuf)> = Vec::new();
    let cleanup = |staged: &[(PathBuf, PathBuf)]| {
        for (tmp, _) in staged {
            let _ = std::fs::remove_file(tmp);
        }
    };
    for (name, text) in files {
        let target = dir.join(name);
        let tmp = dir.join(format!(".{name}.tmp-{pid}"));
        staged.push((tmp.clone(), target));
        if let Err(e) = std::fs::write(&tmp, text) {
            cleanup(&staged);
            return Err(CliError::io("write", &tmp, e));
        }
    }
    for (k, (tmp, target)) in staged.iter().enumerate() {
        if let Err(e) = std::fs::rename(tmp, target) {
            cleanup(&staged[k..]);
            return Err(CliError::io("replace", target, e));
        }
    }
    Ok(())
}

/// Removes the temporary files of [`write_atomically`] that a killed process left in
/// `dir` (the caller holds the folder's lock: none is in use).
pub fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') && name.contains(".tmp-") {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// The I/O error inside a CSV writer's error.
pub fn csv_io(e: csv::Error) -> io::Error {
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => io::Error::other(format!("{other:?}")),
    }
}

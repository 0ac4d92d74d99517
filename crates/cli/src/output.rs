//! Writing outputs: text to stdout that never panics, inputs read as UTF-8 text, and single
//! files replaced atomically (a run's set of files is published by [`crate::folder`]).

use std::fmt;
use std::io::{self, Write};
use std::path::Path;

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

/// The I/O error inside a CSV writer's error.
pub fn csv_io(e: csv::Error) -> io::Error {
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => io::Error::other(format!("{other:?}")),
    }
}

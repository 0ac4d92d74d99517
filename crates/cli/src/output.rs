//! Writing outputs: JSON to stdout, files replaced atomically.

use std::path::Path;

use crate::error::CliError;

/// Prints `value` as pretty JSON on stdout.
pub fn print_json(value: &serde_json::Value) {
    println!(
        "{}",
        serde_json::to_string_pretty(value).expect("a JSON value always serialises")
    );
}

/// Reads a text file, mapping failures to an I/O error naming the path.
pub fn read_text(path: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(path).map_err(|e| CliError::io("read", path, e))
}

/// Writes `files` (name, contents) into `dir`, each replaced atomically: every file is
/// first written beside its target under a temporary name, and only when all are written
/// are they renamed over the old ones. A failure leaves the earlier outputs whole.
pub fn write_atomically(dir: &Path, files: &[(&str, &str)]) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|e| CliError::io("create the output folder", dir, e))?;
    let pid = std::process::id();
    let mut staged = Vec::new();
    let cleanup = |staged: &[(std::path::PathBuf, std::path::PathBuf)]| {
        for (tmp, _) in staged {
            let _ = std::fs::remove_file(tmp);
        }
    };
    for (name, text) in files {
        let target = dir.join(name);
        let tmp = dir.join(format!(".{name}.tmp-{pid}"));
        if let Err(e) = std::fs::write(&tmp, text) {
            cleanup(&staged);
            let _ = std::fs::remove_file(&tmp);
            return Err(CliError::io("write", &tmp, e));
        }
        staged.push((tmp, target));
    }
    for (tmp, target) in &staged {
        std::fs::rename(tmp, target).map_err(|e| CliError::io("replace", target, e))?;
    }
    Ok(())
}

//! Writing an output directory safely: a directory is refused if it holds
//! files unless asked ([`check_out_dir`]); every file is written to a hidden
//! temporary name and renamed ([`write_atomic`]), so no reader ever sees a
//! torn file; the temporaries a kill leaves behind are removed on resume
//! ([`remove_stale_temporaries`]).

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why an output directory or file cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The output directory exists and is not empty.
    #[error("output directory {} already exists and is not empty; use --force to write into it, or choose another with --out", .0.display())]
    OutDirNotEmpty(PathBuf),
    /// The output path exists but is not a directory.
    #[error("output path {} exists and is not a directory", .0.display())]
    OutNotADirectory(PathBuf),
    /// Another process is writing the directory (it holds its lock).
    #[error("{} is in use: another tessera process is writing it (wait for it to finish, or stop it)", .0.display())]
    Locked(PathBuf),
    /// File IO failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

impl OutputError {
    /// Whether the failure is the user's input (exit code 2) rather than the system (1).
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, OutputError::Io { .. })
    }
}

/// The [`OutputError::Io`] of an operation on `path`, for `map_err`.
pub fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Create `dir` and its parents.
pub fn create_dir(dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))
}

/// Check that `dir` may be written: missing, empty (a stale lock file
/// does not count), or `force`.
pub fn check_out_dir(dir: &Path, force: bool) -> Result<(), OutputError> {
    match std::fs::metadata(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(io_err(dir)(e)),
        Ok(m) if !m.is_dir() => Err(OutputError::OutNotADirectory(dir.to_path_buf())),
        Ok(_) => {
            let non_empty = std::fs::read_dir(dir)
                .map_err(io_err(dir))?
                .any(|e| e.map_or(true, |e| e.file_name() != crate::files::LOCK));
            if non_empty && !force {
                Err(OutputError::OutDirNotEmpty(dir.to_path_buf()))
            } else {
                Ok(())
            }
        }
    }
}

fn tmp_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp"))
}

/// Write `bytes` to `path` atomically (temporary file in the same directory,
/// synced, then renamed). On failure (a full disk) the temporary file is
/// removed and `path` keeps what it held before.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let tmp = tmp_name(path);
    let written = File::create(&tmp).and_then(|mut f| {
        f.write_all(bytes)?;
        f.sync_all()
    });
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(io_err(path)(e));
    }
    std::fs::rename(&tmp, path).map_err(io_err(path))
}

/// A kill during [`write_atomic`] leaves its hidden temporary file behind
/// (the named file is untouched); a resumed run removes them.
pub fn remove_stale_temporaries(dir: &Path) -> Result<(), OutputError> {
    for entry in std::fs::read_dir(dir).map_err(io_err(dir))? {
        let path = entry.map_err(io_err(dir))?.path();
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if name.starts_with('.') && name.ends_with(".tmp") {
            remove_if_present(&path)?;
        }
    }
    Ok(())
}

/// Remove `path`; a missing file is no error.
pub fn remove_if_present(path: &Path) -> Result<(), OutputError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io_err(path)(e)),
        _ => Ok(()),
    }
}

//! The done marker ([`files::DONE`](crate::files::DONE)): how the last
//! process that ran in a run directory ended, written by `tessera run` and
//! `tessera resume` when they end (any way that the process survives:
//! finished, interrupted by SIGTERM, failed, panicked) and removed when a
//! run or resume starts. A batch system reads it to tell a finished task from
//! an interrupted or failed one; a directory without it was killed outright
//! (SIGKILL, a time limit's last word, the node going down), cancelled before
//! it started, or never ran.
//!
//! ```json
//! {
//!   "exit_code": 75,
//!   "status": "interrupted"
//! }
//! ```

use crate::files;
use crate::out_dir::{io_err, remove_if_present, write_atomic, OutputError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// How the process ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DoneStatus {
    /// The run reached its end; the run directory is complete.
    Finished,
    /// A plugin failed at run time; the directory holds the run up to then.
    PluginFailed,
    /// SIGTERM or SIGINT stopped it after a checkpoint: `tessera resume` continues it.
    Interrupted,
    /// Any other error (the message went to stderr).
    Failed,
    /// The program panicked (a bug).
    Panicked,
}

/// The content of the done marker.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Done {
    /// The process's exit code.
    pub exit_code: u8,
    /// How it ended.
    pub status: DoneStatus,
}

impl Done {
    /// Whether the run directory is complete.
    pub fn is_finished(&self) -> bool {
        self.status == DoneStatus::Finished
    }
}

/// Write the marker into `dir` (atomically).
pub fn write(dir: &Path, done: Done) -> Result<(), OutputError> {
    let mut json = serde_json::to_string_pretty(&done).unwrap_or_default();
    json.push('\n');
    write_atomic(&dir.join(files::DONE), json.as_bytes())
}

/// Remove the marker of an earlier process (a run or resume starts).
pub fn clear(dir: &Path) -> Result<(), OutputError> {
    remove_if_present(&dir.join(files::DONE))
}

/// The marker in `dir`: `Ok(None)` when there is none, an error when it
/// cannot be read or is not a marker.
pub fn read(dir: &Path) -> Result<Option<Done>, OutputError> {
    let path = dir.join(files::DONE);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io_err(&path)(e)),
    };
    serde_json::from_str(&text).map(Some).map_err(|e| {
        io_err(&path)(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not a done marker: {e}"),
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_read_and_cleared() {
        let dir = std::env::temp_dir().join(format!("tessera-done-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        assert_eq!(read(&dir).unwrap(), None);
        let d = Done {
            exit_code: 75,
            status: DoneStatus::Interrupted,
        };
        write(&dir, d).unwrap();
        // The format others (a batch script, a user's tool) read.
        assert_eq!(
            std::fs::read_to_string(dir.join(files::DONE)).unwrap(),
            "{\n  \"exit_code\": 75,\n  \"status\": \"interrupted\"\n}\n"
        );
        assert_eq!(read(&dir).unwrap(), Some(d));
        assert!(!d.is_finished());
        std::fs::write(dir.join(files::DONE), "{}").unwrap();
        assert!(
            read(&dir).is_err(),
            "a torn or foreign marker is an error, not 'none'"
        );
        clear(&dir).unwrap();
        assert_eq!(read(&dir).unwrap(), None);
        clear(&dir).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

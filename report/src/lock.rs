//! [`DirLock`]: one writer per output directory. Two runs, or two
//! campaigns, that would write the same directory refuse each other.
//!
//! The lock is an advisory `flock` on the file [`LOCK`] in the directory,
//! taken without waiting. The kernel releases it when its holder exits,
//! however it exits, so a killed process never leaves a directory stuck: the
//! file it leaves behind is locked by nobody and the next writer takes it.
//! A holder that finishes removes the file, so a finished directory holds
//! only its results. The removal is safe against a writer that opened the
//! file just before it: a lock is only held once the locked file is still
//! the one at the path (same device and inode), otherwise it is taken again.

use crate::out_dir::{io_err, OutputError};
use std::fs::{File, OpenOptions, TryLockError};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

pub use crate::files::LOCK;

/// The lock on one directory, held until dropped (then the file is removed).
#[derive(Debug)]
pub struct DirLock {
    file: File,
    path: PathBuf,
}

impl DirLock {
    /// Take the lock of `dir` (which must exist), or fail with
    /// [`OutputError::Locked`] if another process holds it.
    pub fn acquire(dir: &Path) -> Result<DirLock, OutputError> {
        let path = dir.join(LOCK);
        // A holder that finishes removes the file; if it did so between our
        // open and our lock, the file we locked is no longer the one at the
        // path, and we start again (bounded: each retry means a holder left).
        for _ in 0..100 {
            let file = OpenOptions::new()
                .create(true)
                .truncate(false)
                .write(true)
                .open(&path)
                .map_err(io_err(&path))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => return Err(OutputError::Locked(dir.to_path_buf())),
                Err(TryLockError::Error(e)) => return Err(io_err(&path)(e)),
            }
            let held = file.metadata().map_err(io_err(&path))?;
            match std::fs::metadata(&path) {
                Ok(now) if now.dev() == held.dev() && now.ino() == held.ino() => {
                    return Ok(DirLock { file, path });
                }
                _ => continue,
            }
        }
        Err(OutputError::Locked(dir.to_path_buf()))
    }

    /// The directory locked (as given to [`DirLock::acquire`]).
    pub fn dir(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new(""))
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Remove first, then unlock (closing the file): a writer waiting on
        // the old file then finds it gone and takes a new one.
        if let Err(e) = std::fs::remove_file(&self.path) {
            tracing::debug!("cannot remove {}: {e}", self.path.display());
        }
        let _ = self.file.unlock();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_is_refused_and_a_released_one_is_free_and_gone() {
        let dir = std::env::temp_dir().join(format!("tessera-lock-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let first = DirLock::acquire(&dir).unwrap();
        let e = DirLock::acquire(&dir).unwrap_err();
        assert!(matches!(e, OutputError::Locked(_)), "{e}");
        assert!(e.is_bad_input());
        drop(first);
        assert!(!dir.join(LOCK).exists(), "a released lock removes its file");
        // A stale file (its holder was killed) locks nobody.
        std::fs::write(dir.join(LOCK), b"").unwrap();
        let again = DirLock::acquire(&dir).unwrap();
        drop(again);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

//! The append-only tables of a run directory (`timeseries.csv`,
//! `cells.csv`) reopened on resume: cut back to the length the checkpoint
//! recorded. A leaf: the sink and the frames both use it.

use crate::RunError;
use std::fs::File;
use tessera_report::out_dir::io_err;

/// Reopen an append-only table of a run being resumed, cut back to the
/// `len` bytes its checkpoint recorded, positioned at its end; an error if
/// the file is shorter than that.
pub(crate) fn reopen_cut(path: &std::path::Path, len: u64) -> Result<File, RunError> {
    use std::io::Seek as _;
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(io_err(path))?;
    let actual = f.metadata().map_err(io_err(path))?.len();
    if actual < len {
        return Err(RunError::Resume(format!(
            "{} has {actual} bytes, fewer than the {len} the checkpoint recorded",
            path.display()
        )));
    }
    f.set_len(len).map_err(io_err(path))?;
    f.seek(std::io::SeekFrom::End(0)).map_err(io_err(path))?;
    Ok(f)
}

//! Frames of a run (`output.frames`, `tessera run --frames N`): every N
//! acceptances, `frames/frame_<acceptance>.vtu` and the rows of that frame
//! appended to `cells.csv`; at the end, a last frame (unless the run ended
//! on one) and `tissue.pvd`, the ParaView collection of every frame with its
//! time in hours.
//!
//! Resumable like the time series: a frame is written under a temporary
//! name and renamed (not synced each time, which would cost more than the
//! frame; the frames since the last checkpoint are synced before the next
//! checkpoint is written), `cells.csv` is appended in whole frames and its
//! length goes into the checkpoint. A resumed run cuts `cells.csv` back to
//! that length and writes the frames after the checkpoint again, byte for
//! byte the same. The `.pvd` is a function of the frame interval, the last
//! acceptance and the time per acceptance, so it needs no saved state.

use crate::table::reopen_cut;
use crate::RunError;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use tessera_core::engine::Engine;
use tessera_report::frame::Frame;
use tessera_report::out_dir::io_err;
use tessera_report::{cells_table, files, vtu};

/// Writes the frames of one run.
pub(crate) struct FrameWriter {
    /// Acceptances between frames, ≥ 1.
    every: u64,
    dir: PathBuf,
    cells: File,
    /// Bytes of `cells.csv` written (header included).
    pub(crate) cells_len: u64,
    rows: String,
    /// Frames renamed into place since the last sync.
    unsynced: Vec<PathBuf>,
    /// Acceptance of the last frame written.
    last: Option<u64>,
}

impl FrameWriter {
    /// Start the frames of a run in `out_dir`: a fresh `cells.csv`
    /// (`resume_len = None`) or the existing one cut back to `resume_len` bytes.
    pub(crate) fn open(out_dir: &Path, every: u64, resume_len: Option<u64>) -> Result<FrameWriter, RunError> {
        let dir = out_dir.join(files::FRAMES_DIR);
        std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
        let path = out_dir.join(files::CELLS_CSV);
        let (cells, cells_len) = match resume_len {
            None => {
                // A fresh run (perhaps --force'd into an earlier run's
                // directory): no frame of another run may stay in the series.
                for entry in std::fs::read_dir(&dir).map_err(io_err(&dir))? {
                    let old = entry.map_err(io_err(&dir))?.path();
                    let name = old
                        .file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    if name.starts_with("frame_") && name.ends_with(".vtu") {
                        tessera_report::out_dir::remove_if_present(&old)?;
                    }
                }
                let mut f = File::create(&path).map_err(io_err(&path))?;
                let h = cells_table::header();
                f.write_all(h.as_bytes()).map_err(io_err(&path))?;
                (f, h.len() as u64)
            }
            Some(len) => (reopen_cut(&path, len)?, len),
        };
        Ok(FrameWriter {
            every,
            dir,
            cells,
            cells_len,
            rows: String::new(),
            unsynced: Vec::new(),
            last: None,
        })
    }

    /// Acceptances between frames.
    pub(crate) fn every(&self) -> u64 {
        self.every
    }

    /// Write the frame of the engine's tissue now.
    pub(crate) fn write(&mut self, engine: &Engine) -> Result<(), RunError> {
        let frame = Frame::from_engine(engine);
        let path = self.dir.join(vtu::frame_file_name(frame.acceptance));
        let tmp = self
            .dir
            .join(format!(".{}.tmp", vtu::frame_file_name(frame.acceptance)));
        std::fs::write(&tmp, vtu::write_vtu(&frame)).map_err(io_err(&tmp))?;
        std::fs::rename(&tmp, &path).map_err(io_err(&path))?;
        self.unsynced.push(path);
        self.rows.clear();
        cells_table::append_rows(&mut self.rows, &frame);
        let csv = self.dir.with_file_name(files::CELLS_CSV);
        self.cells.write_all(self.rows.as_bytes()).map_err(io_err(&csv))?;
        self.cells_len += self.rows.len() as u64;
        self.last = Some(frame.acceptance);
        Ok(())
    }

    /// Make everything written so far durable (before a checkpoint points at it).
    pub(crate) fn sync(&mut self) -> Result<(), RunError> {
        for path in self.unsynced.drain(..) {
            File::open(&path)
                .and_then(|f| f.sync_all())
                .map_err(io_err(&path))?;
        }
        let csv = self.dir.with_file_name(files::CELLS_CSV);
        self.cells.sync_data().map_err(io_err(&csv))?;
        Ok(())
    }

    /// The run is over: the last frame (unless the run ended on one), then
    /// `tissue.pvd`, everything synced.
    pub(crate) fn finish(mut self, engine: &Engine) -> Result<(), RunError> {
        let last = engine.stats().accepted;
        if self.last != Some(last) {
            self.write(engine)?;
        }
        self.sync()?;
        let minutes = engine.config().minutes_per_acceptance;
        let mut acceptances: Vec<u64> = (0..=last / self.every).map(|k| k * self.every).collect();
        if acceptances.last() != Some(&last) {
            acceptances.push(last);
        }
        let list: Vec<(f64, String)> = acceptances
            .into_iter()
            .map(|a| {
                let hours = a as f64 * minutes / 60.0;
                (
                    hours,
                    format!("{}/{}", files::FRAMES_DIR, vtu::frame_file_name(a)),
                )
            })
            .collect();
        let out_dir = self.dir.parent().unwrap_or(Path::new("."));
        tessera_report::write_atomic(&out_dir.join(files::PVD), vtu::write_pvd(&list).as_bytes())?;
        Ok(())
    }
}

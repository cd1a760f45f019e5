//! `tessera movie`: the frames of a run directory as an animated GIF
//! (`tessera_report::movie`), and an MP4 when `ffmpeg` is on PATH.

use crate::fail;
use clap::{Args, ValueEnum};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use tessera_report::movie::{self, MovieColour};

/// What the cells' fill shows.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Colour {
    /// Shape index P/√A (light round, dark elongated), one hue per type.
    Shape,
    /// Cell type.
    Type,
    /// Fate state: normal, dying, dividing, protected.
    Fate,
    /// Time since birth.
    Age,
}

#[derive(Args, Debug)]
pub struct MovieArgs {
    /// The run directory (run with `--frames N`).
    run_dir: PathBuf,
    /// The GIF to write [default: RUN_DIR/movie.gif]; with ffmpeg on PATH, an MP4 beside it.
    #[arg(long, short)]
    out: Option<PathBuf>,
    /// Frames per second.
    #[arg(long, default_value_t = 10.0)]
    fps: f64,
    /// What the cells' fill shows; dying and dividing cells are outlined in every colouring.
    #[arg(long, value_enum, default_value = "shape")]
    colour: Colour,
    /// Overwrite existing movie files.
    #[arg(long)]
    force: bool,
}

/// Pipe the pictures into ffmpeg for an H.264 MP4.
fn mp4(m: &movie::Movie, fps: f64, out: &Path) -> Result<(), String> {
    let size = format!("{}x{}", m.width, m.height);
    let mut child = Command::new("ffmpeg")
        .args([
            "-loglevel",
            "error",
            "-y",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgba",
            "-s",
            &size,
            "-r",
        ])
        .arg(fps.to_string())
        .args([
            "-i",
            "-",
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-pix_fmt",
            "yuv420p",
            "-c:v",
            "libx264",
        ])
        .arg(out)
        .stdin(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start ffmpeg: {e}"))?;
    let mut stdin = child.stdin.take().ok_or("no pipe to ffmpeg")?;
    for f in &m.frames {
        stdin
            .write_all(f)
            .map_err(|e| format!("writing to ffmpeg: {e}"))?;
    }
    drop(stdin);
    let status = child.wait().map_err(|e| e.to_string())?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("ffmpeg failed ({status})"))
    }
}

fn on_path(program: &str) -> bool {
    Command::new(program)
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

pub fn run(args: &MovieArgs) -> ExitCode {
    if !(args.fps > 0.0 && args.fps.is_finite()) {
        return fail(
            &format!("--fps must be a positive number, got {}", args.fps),
            true,
        );
    }
    let out = args.out.clone().unwrap_or_else(|| args.run_dir.join("movie.gif"));
    let out_mp4 = out.with_extension("mp4");
    let ffmpeg = on_path("ffmpeg");
    for f in std::iter::once(&out).chain(ffmpeg.then_some(&out_mp4)) {
        if f.exists() && !args.force {
            return fail(
                &format!("{} exists; give --force to overwrite it", f.display()),
                true,
            );
        }
    }
    let frames = match movie::read_frames(&args.run_dir) {
        Ok(f) => f,
        Err(e) => return fail(&e, e.is_bad_input()),
    };
    let colour = match args.colour {
        Colour::Shape => MovieColour::Shape,
        Colour::Type => MovieColour::Type,
        Colour::Fate => MovieColour::Fate,
        Colour::Age => MovieColour::Age,
    };
    let m = movie::render(&frames, colour);
    let gif = match m.to_gif(args.fps) {
        Ok(g) => g,
        Err(e) => return fail(&e, e.is_bad_input()),
    };
    if let Err(e) = tessera_report::write_atomic(&out, &gif) {
        return fail(&e, e.is_bad_input());
    }
    println!(
        "{} frames, {} × {} px → {}",
        m.frames.len(),
        m.width,
        m.height,
        out.display()
    );
    if ffmpeg {
        match mp4(&m, args.fps, &out_mp4) {
            Ok(()) => println!("→ {}", out_mp4.display()),
            Err(e) => return fail(&e, false),
        }
    }
    ExitCode::SUCCESS
}

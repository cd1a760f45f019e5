//! Movies of a run: the frames of a run directory (`frames/*.vtu`, see
//! [`crate::vtu`]) rasterised with `tiny-skia` and encoded as an animated
//! GIF with the `gif` crate — pure Rust, no system library or font, opened
//! by any browser or image viewer. Each picture has the time in hours and
//! the cell count; dying cells have a red outline, dividing cells a green
//! one, whatever the colouring ([`MovieColour`]).
//!
//! The pictures are also available as RGBA buffers ([`Movie::frames`]), for
//! an encoder outside this crate (the CLI pipes them into `ffmpeg` for an MP4).

use crate::frame::Frame;
use crate::glyphs::{glyph, text_width, ADVANCE, GLYPH_H};
use crate::vtu::{read_vtu, VtuError};
use std::path::{Path, PathBuf};
use tessera_core::state::FateKind;
use tiny_skia::{FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

/// What a cell's fill shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MovieColour {
    /// Shape index P/√A, one hue per type (as `final.svg`).
    #[default]
    Shape,
    /// Cell type.
    Type,
    /// Fate state: normal grey, dying red, dividing green, protected blue.
    Fate,
    /// Time since birth: light (newborn) to dark (oldest in the movie).
    Age,
}

impl MovieColour {
    /// Every choice with its name.
    pub const ALL: [(MovieColour, &'static str); 4] = [
        (MovieColour::Shape, "shape"),
        (MovieColour::Type, "type"),
        (MovieColour::Fate, "fate"),
        (MovieColour::Age, "age"),
    ];
}

/// Why a movie cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum MovieError {
    /// The run directory has no frames.
    #[error("{0} has no frames (frames/frame_<acceptance>.vtu): run the scenario with `--frames N` (or `output: (frames: Some(N))`) to write them")]
    NoFrames(PathBuf),
    /// A frame cannot be read.
    #[error("{path}: {source}")]
    Frame {
        /// The frame file.
        path: PathBuf,
        /// What is wrong with it.
        source: VtuError,
    },
    /// A file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// The frames per second are not a positive number.
    #[error("--fps must be a positive number, got {0}")]
    Fps(f64),
    /// The GIF encoder failed.
    #[error("GIF encoding failed: {0}")]
    Gif(String),
}

impl MovieError {
    /// Whether the failure is the user's input (exit code 2) rather than the system (1).
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, MovieError::Io { .. } | MovieError::Gif(_))
    }
}

/// The frames of a run directory, in order of acceptance.
pub fn read_frames(run_dir: &Path) -> Result<Vec<Frame>, MovieError> {
    let dir = run_dir.join(crate::files::FRAMES_DIR);
    let entries = match std::fs::read_dir(&dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(MovieError::NoFrames(run_dir.to_path_buf()));
        }
        Err(source) => return Err(MovieError::Io { path: dir, source }),
    };
    let mut files: Vec<(u64, PathBuf)> = Vec::new();
    for e in entries {
        let path = e
            .map_err(|source| MovieError::Io {
                path: dir.clone(),
                source,
            })?
            .path();
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let number = name.strip_prefix("frame_").and_then(|n| n.strip_suffix(".vtu"));
        if let Some(a) = number.and_then(|n| n.parse::<u64>().ok()) {
            files.push((a, path));
        }
    }
    if files.is_empty() {
        return Err(MovieError::NoFrames(run_dir.to_path_buf()));
    }
    files.sort();
    files
        .into_iter()
        .map(|(_, path)| {
            let text = std::fs::read_to_string(&path).map_err(|source| MovieError::Io {
                path: path.clone(),
                source,
            })?;
            read_vtu(&text).map_err(|source| MovieError::Frame { path, source })
        })
        .collect()
}

/// Pictures of frames, all of one size.
pub struct Movie {
    /// Width (pixels).
    pub width: u32,
    /// Height (pixels).
    pub height: u32,
    /// One RGBA picture per frame (opaque, row by row).
    pub frames: Vec<Vec<u8>>,
}

const PLOT: f64 = 560.0;
const MARGIN: f64 = 12.0;
const HEADER: f64 = 34.0;
const FOOTER: f64 = 30.0;
const DYING: [u8; 3] = [214, 39, 40];
const DIVIDING: [u8; 3] = [30, 150, 40];

fn hex(s: &str) -> [u8; 3] {
    let v = u32::from_str_radix(s.trim_start_matches('#'), 16).unwrap_or(0xbbbbbb);
    [(v >> 16) as u8, (v >> 8) as u8, v as u8]
}

fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(rgb[0], rgb[1], rgb[2], 255);
    p.anti_alias = true;
    p
}

/// Draw `text` with its top-left corner at (x, y), `scale` pixels per font pixel.
fn draw_text(pm: &mut Pixmap, text: &str, x: f64, y: f64, scale: f64, rgb: [u8; 3]) {
    let mut p = paint(rgb);
    p.anti_alias = false;
    for (i, c) in text.chars().enumerate() {
        let rows = glyph(c);
        let gx = x + (i * ADVANCE) as f64 * scale;
        for (r, bits) in rows.iter().enumerate() {
            for col in 0..5 {
                if bits & (1 << (4 - col)) != 0 {
                    if let Some(rect) = Rect::from_xywh(
                        (gx + col as f64 * scale) as f32,
                        (y + r as f64 * scale) as f32,
                        scale as f32,
                        scale as f32,
                    ) {
                        pm.fill_rect(rect, &p, Transform::identity(), None);
                    }
                }
            }
        }
    }
}

fn fill_colour(colour: MovieColour, c: &crate::frame::FrameCell, max_age: f64) -> [u8; 3] {
    if c.phantom {
        return hex(crate::tissue::PHANTOM_FILL);
    }
    let k = c.cell_type as usize;
    match colour {
        MovieColour::Shape => hex(&crate::tissue::cell_colour(k, c.shape)),
        MovieColour::Type => hex(&crate::tissue::cell_colour(k, 4.0)),
        MovieColour::Fate => match c.fate {
            FateKind::Normal => [225, 225, 225],
            FateKind::Dying => [240, 150, 150],
            FateKind::Dividing => [150, 215, 150],
            FateKind::Protected => [160, 195, 235],
        },
        MovieColour::Age => {
            // Map age onto the shape ramp's range: light = young, dark = old.
            let t = if max_age > 0.0 {
                (c.age_hours / max_age).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (a, b) = crate::tissue::SHAPE_RANGE;
            hex(&crate::tissue::cell_colour(k, a + t * (b - a)))
        }
    }
}

/// Render every frame. The view is the box around every frame's cells, so a
/// moving wall stays in the picture.
pub fn render(frames: &[Frame], colour: MovieColour) -> Movie {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in frames
        .iter()
        .flat_map(|f| f.cells.iter().flat_map(|c| c.polygon.iter()))
    {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    if !(lo[0] < hi[0] && lo[1] < hi[1]) {
        lo = [0.0, 0.0];
        hi = [1.0, 1.0];
    }
    let s = PLOT / (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let (pw, ph) = ((hi[0] - lo[0]) * s, (hi[1] - lo[1]) * s);
    let width = (2.0 * MARGIN + pw.max(PLOT)).ceil() as u32;
    let height = (HEADER + ph + FOOTER).ceil() as u32;
    let tx = |p: [f64; 2]| {
        (
            (MARGIN + (p[0] - lo[0]) * s) as f32,
            (HEADER + (hi[1] - p[1]) * s) as f32,
        )
    };
    let max_age = frames
        .iter()
        .flat_map(|f| f.cells.iter().map(|c| c.age_hours))
        .fold(0.0, f64::max);
    let edge = Stroke {
        width: 0.6,
        ..Stroke::default()
    };
    let mark = Stroke {
        width: 2.4,
        ..Stroke::default()
    };
    let pictures = frames
        .iter()
        .map(|f| {
            let mut pm = Pixmap::new(width, height).expect("a picture of positive size");
            pm.fill(tiny_skia::Color::WHITE);
            let mut marked = Vec::new();
            for c in &f.cells {
                let mut pb = PathBuilder::new();
                for (i, &p) in c.polygon.iter().enumerate() {
                    let (x, y) = tx(p);
                    if i == 0 {
                        pb.move_to(x, y);
                    } else {
                        pb.line_to(x, y);
                    }
                }
                pb.close();
                let Some(path) = pb.finish() else { continue };
                pm.fill_path(
                    &path,
                    &paint(fill_colour(colour, c, max_age)),
                    FillRule::Winding,
                    Transform::identity(),
                    None,
                );
                pm.stroke_path(&path, &paint([43, 43, 43]), &edge, Transform::identity(), None);
                match c.fate {
                    FateKind::Dying => marked.push((path, DYING)),
                    FateKind::Dividing => marked.push((path, DIVIDING)),
                    _ => {}
                }
            }
            for (path, rgb) in &marked {
                pm.stroke_path(path, &paint(*rgb), &mark, Transform::identity(), None);
            }
            let real = f.cells.iter().filter(|c| !c.phantom).count();
            let label = format!("t = {:.1} h   {real} cells", f.hours);
            draw_text(
                &mut pm,
                &label,
                MARGIN,
                (HEADER - 2.0 * GLYPH_H as f64) / 2.0,
                2.0,
                [34, 34, 34],
            );
            legend(&mut pm, colour, max_age, HEADER + ph + 9.0);
            pm.data().to_vec()
        })
        .collect();
    Movie {
        width,
        height,
        frames: pictures,
    }
}

fn legend(pm: &mut Pixmap, colour: MovieColour, max_age: f64, y: f64) {
    let mut x = MARGIN;
    let grey = [68, 68, 68];
    for (rgb, name) in [(DYING, "dying"), (DIVIDING, "dividing")] {
        if let Some(r) = Rect::from_xywh(x as f32, y as f32, 14.0, 14.0) {
            pm.fill_rect(r, &paint(rgb), Transform::identity(), None);
        }
        draw_text(pm, name, x + 19.0, y, 2.0, grey);
        x += 19.0 + text_width(name, 2) as f64 + 18.0;
    }
    let what = match colour {
        MovieColour::Shape => "fill: shape index 3.5 (light) to 4.7".to_string(),
        MovieColour::Type => "fill: cell type".to_string(),
        MovieColour::Fate => "fill: fate (grey normal, blue protected)".to_string(),
        MovieColour::Age => format!("fill: age 0 (light) to {max_age:.0} h"),
    };
    draw_text(pm, &what, x, y + 3.0, 1.0, grey);
}

impl Movie {
    /// The movie as an animated GIF playing at `fps` frames per second, looping.
    pub fn to_gif(&self, fps: f64) -> Result<Vec<u8>, MovieError> {
        if !(fps > 0.0 && fps.is_finite()) {
            return Err(MovieError::Fps(fps));
        }
        let gif_err = |e: gif::EncodingError| MovieError::Gif(e.to_string());
        let (w, h) = (self.width as u16, self.height as u16);
        let mut out = Vec::new();
        {
            let mut enc = gif::Encoder::new(&mut out, w, h, &[]).map_err(gif_err)?;
            enc.set_repeat(gif::Repeat::Infinite).map_err(gif_err)?;
            // GIF delays are in hundredths of a second.
            let delay = (100.0 / fps).round().clamp(2.0, 65535.0) as u16;
            for rgba in &self.frames {
                let mut px = rgba.clone();
                let mut frame = gif::Frame::from_rgba_speed(w, h, &mut px, 10);
                frame.delay = delay;
                enc.write_frame(&frame).map_err(gif_err)?;
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::FrameCell;

    fn frame(fate: FateKind, hours: f64) -> Frame {
        Frame {
            acceptance: (hours * 40.0) as u64,
            hours,
            cell_types: vec!["a".into()],
            cells: vec![FrameCell {
                id: 0,
                parent: None,
                cell_type: 0,
                phantom: false,
                generator: [5.0, 5.0],
                centroid: [5.0, 5.0],
                area: 100.0,
                perimeter: 40.0,
                shape: 4.0,
                energy: 0.0,
                age_hours: hours,
                fate,
                polygon: vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]],
            }],
        }
    }

    fn pixel(m: &Movie, k: usize, x: u32, y: u32) -> [u8; 3] {
        let i = 4 * (y * m.width + x) as usize;
        [m.frames[k][i], m.frames[k][i + 1], m.frames[k][i + 2]]
    }

    #[test]
    fn dying_and_dividing_cells_are_outlined_and_the_gif_has_every_frame() {
        let frames = [
            frame(FateKind::Normal, 0.0),
            frame(FateKind::Dying, 2.5),
            frame(FateKind::Dividing, 5.0),
        ];
        let m = render(&frames, MovieColour::Fate);
        assert_eq!(m.frames.len(), 3);
        // On the square's left edge, halfway down: the outline.
        let (x, y) = (MARGIN as u32, (HEADER + PLOT / 2.0) as u32);
        assert_eq!(pixel(&m, 1, x, y), DYING);
        assert_eq!(pixel(&m, 2, x, y), DIVIDING);
        assert_ne!(pixel(&m, 0, x, y), DYING);
        // The header text differs between frames (the time).
        let header = |k: usize| m.frames[k][..(4 * m.width * HEADER as u32) as usize].to_vec();
        assert_ne!(header(0), header(1));
        let gif = m.to_gif(5.0).unwrap();
        assert_eq!(&gif[..6], b"GIF89a");
        let mut dec = gif::DecodeOptions::new().read_info(&gif[..]).unwrap();
        let mut n = 0;
        while let Some(f) = dec.read_next_frame().unwrap() {
            assert_eq!(f.delay, 20);
            n += 1;
        }
        assert_eq!(n, 3);
        assert!(matches!(m.to_gif(0.0), Err(MovieError::Fps(_))));
    }

    #[test]
    fn a_directory_without_frames_says_how_to_make_them() {
        let tmp = std::env::temp_dir().join(format!("tessera-movie-{}", std::process::id()));
        std::fs::create_dir_all(&tmp).unwrap();
        let e = read_frames(&tmp).err().unwrap();
        assert!(e.is_bad_input());
        assert!(e.to_string().contains("--frames"), "{e}");
        std::fs::remove_dir_all(&tmp).unwrap();
    }
}

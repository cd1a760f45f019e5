//! `tessera movie`: a GIF of a run's frames, and clear errors for a run
//! without frames, a truncated frame and an existing movie.

use std::path::Path;
use std::process::{Command, Output};

fn tessera(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `tests/data/turnover.ron` run into `dir/run` with a frame every 300
/// acceptances (frames 0, 300, …, 3000); returns the run directory.
fn run_with_frames(dir: &Path) -> std::path::PathBuf {
    let run = dir.join("run");
    let o = tessera(&[
        "run",
        "tests/data/turnover.ron",
        "--frames",
        "300",
        "--out",
        s(&run),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    run
}

#[test]
fn a_run_with_frames_becomes_a_gif_and_bad_input_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let run = run_with_frames(tmp.path());

    let gif_path = tmp.path().join("m.gif");
    let o = tessera(&[
        "movie",
        s(&run),
        "--out",
        s(&gif_path),
        "--fps",
        "4",
        "--colour",
        "fate",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Decode it with the gif crate: one picture per frame (0, 300, …, 3000), 25 cs each.
    let bytes = std::fs::read(&gif_path).unwrap();
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(&bytes[..]).unwrap();
    let (w, h) = (dec.width(), dec.height());
    assert!(w >= 500 && h >= 500, "{w} × {h}");
    let mut pictures = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        assert_eq!(f.delay, 25);
        pictures.push(f.buffer.to_vec());
    }
    assert_eq!(pictures.len(), 11);
    // Dying cells are outlined in red (214, 39, 40) and dividing ones in green (30, 150, 40):
    // the run has both in most frames; the colours survive the GIF palette closely.
    let near = |px: &[u8], c: [u8; 3]| px.iter().zip(c).all(|(&a, b)| (a as i32 - b as i32).abs() <= 12);
    let count = |p: &[u8], c: [u8; 3]| p.chunks(4).filter(|px| near(px, c)).count();
    let with_red = pictures.iter().filter(|p| count(p, [214, 39, 40]) > 50).count();
    let with_green = pictures.iter().filter(|p| count(p, [30, 150, 40]) > 50).count();
    assert!(
        with_red >= 5 && with_green >= 5,
        "red in {with_red}, green in {with_green} of 11"
    );
    // Pictures change from frame to frame.
    assert!(pictures.windows(2).all(|p| p[0] != p[1]));

    // An existing movie is not overwritten without --force.
    let again = tessera(&["movie", s(&run), "--out", s(&gif_path)]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    let forced = tessera(&[
        "movie",
        s(&run),
        "--out",
        s(&gif_path),
        "--force",
        "--colour",
        "age",
    ]);
    assert!(
        forced.status.success(),
        "{}",
        String::from_utf8_lossy(&forced.stderr)
    );

    // A run without frames: exit 2 and how to make them.
    let bare = tmp.path().join("bare");
    let o = tessera(&[
        "run",
        "tests/data/turnover.ron",
        "--iterations",
        "200",
        "--out",
        s(&bare),
    ]);
    assert!(o.status.success());
    let o = tessera(&["movie", s(&bare)]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no frames") && err.contains("--frames N"), "{err}");

    // A frame cut short (a kill during a copy): exit 2, the file named.
    let cut = run.join("frames/frame_1500.vtu");
    let text = std::fs::read(&cut).unwrap();
    std::fs::write(&cut, &text[..text.len() / 3]).unwrap();
    let o = tessera(&["movie", s(&run), "--out", s(&tmp.path().join("n.gif"))]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("frame_1500.vtu") && err.contains("cut short"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");

    // Frames per second must be positive.
    let o = tessera(&["movie", s(&run), "--fps", "0"]);
    assert_eq!(o.status.code(), Some(2));
}

/// Puts ffmpeg (and ffprobe) on PATH with apt-get when they are missing, or
/// fails saying why.
fn ensure_ffmpeg() {
    let ok = || {
        ["ffmpeg", "ffprobe"].iter().all(|p| {
            Command::new(p)
                .arg("-version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
    };
    if ok() {
        return;
    }
    let install = || {
        Command::new("apt-get")
            .args(["install", "-y", "-qq", "--no-install-recommends", "ffmpeg"])
            .env("DEBIAN_FRONTEND", "noninteractive")
            .output()
    };
    let first = install();
    if !first.as_ref().is_ok_and(|o| o.status.success()) {
        let _ = Command::new("apt-get").args(["update", "-qq"]).output();
        let second = install();
        assert!(
            second.as_ref().is_ok_and(|o| o.status.success()),
            "ffmpeg is needed to test the MP4 and `apt-get install ffmpeg` failed: {:?}",
            second.map(|o| String::from_utf8_lossy(&o.stderr).into_owned())
        );
    }
    assert!(
        ok(),
        "ffmpeg/ffprobe still not on PATH after apt-get install ffmpeg"
    );
}

/// With ffmpeg on PATH an H.264 MP4 is written beside the GIF, read back by
/// ffprobe (an independent decoder): one picture per frame at the asked rate,
/// the GIF's size. Without ffmpeg only the GIF is written.
#[test]
fn with_ffmpeg_an_mp4_is_written_beside_the_gif() {
    ensure_ffmpeg();
    let tmp = tempfile::tempdir().unwrap();
    let run = run_with_frames(tmp.path());
    let gif_path = tmp.path().join("m.gif");
    let o = tessera(&["movie", s(&run), "--out", s(&gif_path), "--fps", "4"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mp4 = tmp.path().join("m.mp4");
    let probe = Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args([
            "-show_entries",
            "stream=codec_name,width,height,nb_read_frames,avg_frame_rate",
        ])
        .args(["-of", "default=noprint_wrappers=1"])
        .arg(&mp4)
        .output()
        .unwrap();
    assert!(
        probe.status.success(),
        "{}",
        String::from_utf8_lossy(&probe.stderr)
    );
    let info = String::from_utf8_lossy(&probe.stdout);
    let field = |k: &str| {
        info.lines()
            .find_map(|l| l.strip_prefix(&format!("{k}=")))
            .unwrap_or_else(|| panic!("{k} missing in {info}"))
            .to_string()
    };
    assert_eq!(field("codec_name"), "h264");
    // Frames at acceptances 0, 300, …, 3000, as in the GIF.
    assert_eq!(field("nb_read_frames"), "11");
    assert_eq!(field("avg_frame_rate"), "4/1");
    let bytes = std::fs::read(&gif_path).unwrap();
    let dec = gif::DecodeOptions::new().read_info(&bytes[..]).unwrap();
    // ffmpeg pads odd sizes to even ones (H.264 with 4:2:0 needs them).
    let even = |n: u16| (n as u32).div_ceil(2) * 2;
    assert_eq!(field("width"), even(dec.width()).to_string());
    assert_eq!(field("height"), even(dec.height()).to_string());

    // ffmpeg not on PATH: the GIF alone, and the run still succeeds.
    let out = tmp.path().join("alone.gif");
    let o = Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(["movie", s(&run), "--out", s(&out)])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("PATH", tmp.path().join("empty"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.exists() && !tmp.path().join("alone.mp4").exists());
}

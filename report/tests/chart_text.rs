//! `chart::text`'s advance widths are DejaVu Sans' and DejaVu Sans Bold's:
//! read from the font files (Debian's fonts-dejavu-core, installed with
//! apt-get if missing), every entry of the table and the font's ascent and
//! descent must match.

use std::path::{Path, PathBuf};
use tessera_report::chart::text::{advance, width, ADVANCES, ASCENT, DESCENT, UNITS_PER_EM};

const DIR: &str = "/usr/share/fonts/truetype/dejavu";

fn font(name: &str) -> Vec<u8> {
    let path = PathBuf::from(DIR).join(name);
    if !path.exists() {
        // The test installs what it needs, or fails saying why.
        let status = std::process::Command::new("apt-get")
            .args(["install", "-y", "-q", "fonts-dejavu-core"])
            .status();
        assert!(
            path.exists(),
            "{} is missing and `apt-get install -y fonts-dejavu-core` did not provide it ({status:?})",
            path.display()
        );
    }
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", Path::new(&path).display()))
}

#[test]
fn the_width_table_is_the_fonts() {
    let regular = font("DejaVuSans.ttf");
    let bold = font("DejaVuSans-Bold.ttf");
    let faces = [
        ttf_parser::Face::parse(&regular, 0).expect("DejaVuSans.ttf parses"),
        ttf_parser::Face::parse(&bold, 0).expect("DejaVuSans-Bold.ttf parses"),
    ];
    let mut wrong = Vec::new();
    for (c, r, b) in ADVANCES {
        let ch = char::from_u32(c).unwrap();
        for (face, ours) in faces.iter().zip([r, b]) {
            let theirs = face.glyph_index(ch).and_then(|g| face.glyph_hor_advance(g));
            if theirs != Some(ours) {
                wrong.push(format!("U+{c:04X} {ch:?}: table {ours}, font {theirs:?}"));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    for face in &faces {
        assert_eq!(f64::from(face.units_per_em()), UNITS_PER_EM);
        assert_eq!(f64::from(face.ascender()) / UNITS_PER_EM, ASCENT);
        assert_eq!(f64::from(-face.descender()) / UNITS_PER_EM, DESCENT);
    }
    // A string's width is the sum of the font's advances (no kerning in the layout).
    let text = "RMS error of the α of the MSD (µm²/h^α) ε̇ = 2 nm/Iter; ±10 % – τ_r";
    let sum: f64 = text
        .chars()
        .map(|ch| {
            let face = &faces[0];
            let g = face
                .glyph_index(ch)
                .unwrap_or_else(|| panic!("{ch:?} not in DejaVu Sans"));
            f64::from(face.glyph_hor_advance(g).unwrap()) / UNITS_PER_EM
        })
        .sum();
    assert!((width(text, 10.0, false) - 10.0 * sum).abs() < 1e-9);
    assert!(
        text.chars().all(|c| advance(c, false) < 1.0),
        "every character is in the table"
    );
}

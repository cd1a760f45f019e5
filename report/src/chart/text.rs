//! Text extents without a font file: the advance widths of DejaVu Sans and
//! DejaVu Sans Bold (the `sans-serif` of most Linux systems, and wider than
//! Helvetica and Arial, so text that fits in DejaVu Sans fits in those), and
//! line wrapping by those widths. The charts declare the font family
//! [`FONT_FAMILY`], lay text out by these widths and never load a font.
//!
//! The table holds ASCII, Latin-1, Greek and the symbols the charts use; a
//! character it lacks counts as 1 em (CJK glyphs are that wide). The test
//! `report/tests/chart_text.rs` checks it against the font files.

/// The font family the charts declare.
pub const FONT_FAMILY: &str = "DejaVu Sans, Verdana, Helvetica, Arial, sans-serif";

/// Font units per em of [`ADVANCES`].
pub const UNITS_PER_EM: f64 = 2048.0;

/// Ascender and descender of the font, em (hhea: 1901 and 483 of 2048).
pub const ASCENT: f64 = 1901.0 / UNITS_PER_EM;
/// See [`ASCENT`].
pub const DESCENT: f64 = 483.0 / UNITS_PER_EM;

/// (code point, advance of DejaVu Sans, advance of DejaVu Sans Bold), in
/// font units, sorted by code point.
#[rustfmt::skip]
pub const ADVANCES: [(u32, u16, u16); 281] = [
    (0x0020, 651, 713), (0x0021, 821, 934), (0x0022, 942, 1067), (0x0023, 1716, 1716),
    (0x0024, 1303, 1425), (0x0025, 1946, 2052), (0x0026, 1597, 1786), (0x0027, 563, 627),
    (0x0028, 799, 936), (0x0029, 799, 936), (0x002a, 1024, 1071), (0x002b, 1716, 1716),
    (0x002c, 651, 778), (0x002d, 739, 850), (0x002e, 651, 778), (0x002f, 690, 748),
    (0x0030, 1303, 1425), (0x0031, 1303, 1425), (0x0032, 1303, 1425), (0x0033, 1303, 1425),
    (0x0034, 1303, 1425), (0x0035, 1303, 1425), (0x0036, 1303, 1425), (0x0037, 1303, 1425),
    (0x0038, 1303, 1425), (0x0039, 1303, 1425), (0x003a, 690, 819), (0x003b, 690, 819),
    (0x003c, 1716, 1716), (0x003d, 1716, 1716), (0x003e, 1716, 1716), (0x003f, 1087, 1188),
    (0x0040, 2048, 2048), (0x0041, 1401, 1585), (0x0042, 1405, 1561), (0x0043, 1430, 1503),
    (0x0044, 1577, 1700), (0x0045, 1294, 1399), (0x0046, 1178, 1399), (0x0047, 1587, 1681),
    (0x0048, 1540, 1714), (0x0049, 604, 762), (0x004a, 604, 762), (0x004b, 1343, 1587),
    (0x004c, 1141, 1305), (0x004d, 1767, 2038), (0x004e, 1532, 1714), (0x004f, 1612, 1741),
    (0x0050, 1235, 1501), (0x0051, 1612, 1741), (0x0052, 1423, 1577), (0x0053, 1300, 1475),
    (0x0054, 1251, 1397), (0x0055, 1499, 1663), (0x0056, 1401, 1585), (0x0057, 2025, 2259),
    (0x0058, 1403, 1579), (0x0059, 1251, 1483), (0x005a, 1403, 1485), (0x005b, 799, 936),
    (0x005c, 690, 748), (0x005d, 799, 936), (0x005e, 1716, 1716), (0x005f, 1024, 1024),
    (0x0060, 1024, 1024), (0x0061, 1255, 1382), (0x0062, 1300, 1466), (0x0063, 1126, 1214),
    (0x0064, 1300, 1466), (0x0065, 1260, 1389), (0x0066, 721, 891), (0x0067, 1300, 1466),
    (0x0068, 1298, 1458), (0x0069, 569, 702), (0x006a, 569, 702), (0x006b, 1186, 1362),
    (0x006c, 569, 702), (0x006d, 1995, 2134), (0x006e, 1298, 1458), (0x006f, 1253, 1407),
    (0x0070, 1300, 1466), (0x0071, 1300, 1466), (0x0072, 842, 1010), (0x0073, 1067, 1219),
    (0x0074, 803, 979), (0x0075, 1298, 1458), (0x0076, 1212, 1335), (0x0077, 1675, 1892),
    (0x0078, 1212, 1321), (0x0079, 1212, 1335), (0x007a, 1075, 1192), (0x007b, 1303, 1458),
    (0x007c, 690, 748), (0x007d, 1303, 1458), (0x007e, 1716, 1716), (0x00a0, 651, 713),
    (0x00a1, 821, 934), (0x00a2, 1303, 1425), (0x00a3, 1303, 1425), (0x00a4, 1303, 1303),
    (0x00a5, 1303, 1425), (0x00a6, 690, 748), (0x00a7, 1024, 1024), (0x00a8, 1024, 1024),
    (0x00a9, 2048, 2048), (0x00aa, 965, 1155), (0x00ab, 1253, 1323), (0x00ac, 1716, 1716),
    (0x00ad, 739, 850), (0x00ae, 2048, 2048), (0x00af, 1024, 1024), (0x00b0, 1024, 1024),
    (0x00b1, 1716, 1716), (0x00b2, 821, 897), (0x00b3, 821, 897), (0x00b4, 1024, 1024),
    (0x00b5, 1303, 1507), (0x00b6, 1303, 1303), (0x00b7, 651, 778), (0x00b8, 1024, 1024),
    (0x00b9, 821, 897), (0x00ba, 965, 1155), (0x00bb, 1253, 1323), (0x00bc, 1985, 2120),
    (0x00bd, 1985, 2120), (0x00be, 1985, 2120), (0x00bf, 1087, 1188), (0x00c0, 1401, 1585),
    (0x00c1, 1401, 1585), (0x00c2, 1401, 1585), (0x00c3, 1401, 1585), (0x00c4, 1401, 1585),
    (0x00c5, 1401, 1585), (0x00c6, 1995, 2222), (0x00c7, 1430, 1503), (0x00c8, 1294, 1399),
    (0x00c9, 1294, 1399), (0x00ca, 1294, 1399), (0x00cb, 1294, 1399), (0x00cc, 604, 762),
    (0x00cd, 604, 762), (0x00ce, 604, 762), (0x00cf, 604, 762), (0x00d0, 1587, 1716),
    (0x00d1, 1532, 1714), (0x00d2, 1612, 1741), (0x00d3, 1612, 1741), (0x00d4, 1612, 1741),
    (0x00d5, 1612, 1741), (0x00d6, 1612, 1741), (0x00d7, 1716, 1716), (0x00d8, 1612, 1741),
    (0x00d9, 1499, 1663), (0x00da, 1499, 1663), (0x00db, 1499, 1663), (0x00dc, 1499, 1663),
    (0x00dd, 1251, 1483), (0x00de, 1239, 1511), (0x00df, 1290, 1473), (0x00e0, 1255, 1382),
    (0x00e1, 1255, 1382), (0x00e2, 1255, 1382), (0x00e3, 1255, 1382), (0x00e4, 1255, 1382),
    (0x00e5, 1255, 1382), (0x00e6, 2011, 2146), (0x00e7, 1126, 1214), (0x00e8, 1260, 1389),
    (0x00e9, 1260, 1389), (0x00ea, 1260, 1389), (0x00eb, 1260, 1389), (0x00ec, 569, 702),
    (0x00ed, 569, 702), (0x00ee, 569, 702), (0x00ef, 569, 702), (0x00f0, 1253, 1407),
    (0x00f1, 1298, 1458), (0x00f2, 1253, 1407), (0x00f3, 1253, 1407), (0x00f4, 1253, 1407),
    (0x00f5, 1253, 1407), (0x00f6, 1253, 1407), (0x00f7, 1716, 1716), (0x00f8, 1253, 1407),
    (0x00f9, 1298, 1458), (0x00fa, 1298, 1458), (0x00fb, 1298, 1458), (0x00fc, 1298, 1458),
    (0x00fd, 1212, 1335), (0x00fe, 1300, 1466), (0x00ff, 1212, 1335), (0x0300, 0, 0),
    (0x0301, 0, 0), (0x0302, 0, 0), (0x0303, 0, 0), (0x0304, 0, 0), (0x0307, 0, 0), (0x0308, 0, 0),
    (0x0391, 1401, 1585), (0x0392, 1405, 1561), (0x0393, 1141, 1305), (0x0394, 1401, 1585),
    (0x0395, 1294, 1399), (0x0396, 1403, 1485), (0x0397, 1540, 1714), (0x0398, 1612, 1741),
    (0x0399, 604, 762), (0x039a, 1343, 1587), (0x039b, 1401, 1585), (0x039c, 1767, 2038),
    (0x039d, 1532, 1714), (0x039e, 1294, 1294), (0x039f, 1612, 1741), (0x03a0, 1540, 1714),
    (0x03a1, 1235, 1501), (0x03a3, 1294, 1399), (0x03a4, 1251, 1397), (0x03a5, 1251, 1483),
    (0x03a6, 1612, 1741), (0x03a7, 1403, 1579), (0x03a8, 1612, 1740), (0x03a9, 1565, 1741),
    (0x03b1, 1350, 1407), (0x03b2, 1307, 1466), (0x03b3, 1212, 1395), (0x03b4, 1253, 1407),
    (0x03b5, 1107, 1140), (0x03b6, 1114, 1210), (0x03b7, 1298, 1458), (0x03b8, 1253, 1407),
    (0x03b9, 693, 798), (0x03ba, 1207, 1455), (0x03bb, 1212, 1296), (0x03bc, 1303, 1507),
    (0x03bd, 1144, 1395), (0x03be, 1142, 1210), (0x03bf, 1253, 1407), (0x03c0, 1233, 1620),
    (0x03c1, 1300, 1466), (0x03c2, 1202, 1214), (0x03c3, 1298, 1595), (0x03c4, 1233, 1307),
    (0x03c5, 1185, 1383), (0x03c6, 1351, 1602), (0x03c7, 1183, 1321), (0x03c8, 1351, 1626),
    (0x03c9, 1715, 1780), (0x2013, 1024, 1024), (0x2014, 2048, 2048), (0x2018, 651, 778),
    (0x2019, 651, 778), (0x201c, 1061, 1346), (0x201d, 1061, 1346), (0x2026, 2048, 2048),
    (0x2032, 465, 540), (0x2070, 821, 897), (0x2071, 366, 449), (0x2074, 821, 897),
    (0x2075, 821, 897), (0x2076, 821, 897), (0x2077, 821, 897), (0x2078, 821, 897),
    (0x2079, 821, 897), (0x207a, 1081, 1081), (0x207b, 1081, 1081), (0x2080, 821, 897),
    (0x2081, 821, 897), (0x2082, 821, 897), (0x2083, 821, 897), (0x2190, 1716, 1716),
    (0x2192, 1716, 1716), (0x2202, 1059, 1114), (0x2206, 1370, 1427), (0x2211, 1380, 1470),
    (0x2212, 1716, 1716), (0x221a, 1305, 1366), (0x221e, 1706, 1706), (0x2248, 1716, 1716),
    (0x2260, 1716, 1716), (0x2264, 1716, 1716), (0x2265, 1716, 1716),
];

/// Advance width of `c`, em.
pub fn advance(c: char, bold: bool) -> f64 {
    match ADVANCES.binary_search_by_key(&(c as u32), |e| e.0) {
        Ok(i) => f64::from(if bold { ADVANCES[i].2 } else { ADVANCES[i].1 }) / UNITS_PER_EM,
        Err(_) => 1.0,
    }
}

/// Width of `text` at `size` px.
pub fn width(text: &str, size: f64, bold: bool) -> f64 {
    size * text.chars().map(|c| advance(c, bold)).sum::<f64>()
}

/// `text` broken into lines no wider than `max` px at `size`: at spaces,
/// and inside a word (after `/`, `_`, `,` or anywhere) only when the word
/// alone is too wide. Never an empty list for non-empty text.
pub fn wrap(text: &str, size: f64, bold: bool, max: f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split(' ').filter(|w| !w.is_empty()) {
        let candidate = if line.is_empty() {
            word.to_string()
        } else {
            format!("{line} {word}")
        };
        if width(&candidate, size, bold) <= max {
            line = candidate;
            continue;
        }
        if !line.is_empty() {
            lines.push(std::mem::take(&mut line));
        }
        // The word alone: split it where it allows, or anywhere.
        let mut rest = word.to_string();
        while width(&rest, size, bold) > max {
            let chars: Vec<char> = rest.chars().collect();
            let mut fit = 0;
            let mut acc = 0.0;
            for (i, c) in chars.iter().enumerate() {
                acc += size * advance(*c, bold);
                if acc > max {
                    break;
                }
                fit = i + 1;
            }
            let fit = fit.max(1);
            let at = (1..=fit)
                .rev()
                .find(|&i| matches!(chars[i - 1], '/' | '_' | ',' | '-'))
                .filter(|&i| i * 2 >= fit)
                .unwrap_or(fit);
            lines.push(chars[..at].iter().collect());
            rest = chars[at..].iter().collect();
        }
        line = rest;
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_sorted_and_widths_add_up() {
        assert!(ADVANCES.windows(2).all(|w| w[0].0 < w[1].0));
        // "Hi": H 1540 + i 569 units of 2048, at 20 px.
        assert!((width("Hi", 20.0, false) - 20.0 * 2109.0 / 2048.0).abs() < 1e-12);
        assert!(width("Hi", 20.0, true) > width("Hi", 20.0, false));
        assert_eq!(advance('\u{4e00}', false), 1.0, "unknown: 1 em");
        assert_eq!(advance('\u{307}', false), 0.0, "a combining dot takes no room");
    }

    #[test]
    fn wrapping_keeps_lines_within_the_width_and_loses_nothing() {
        let text = "homeostasis_equilibrated_none, N = 900; 4 replicates vs 4 × 6000 sweeps of collective 1 %, 0.5 µm; lags 1–20";
        for max in [80.0, 200.0, 400.0, 2000.0] {
            let lines = wrap(text, 13.0, false, max);
            for l in &lines {
                assert!(
                    width(l, 13.0, false) <= max || l.chars().count() == 1,
                    "{l:?} wider than {max}"
                );
            }
            let joined: String = lines.concat();
            assert_eq!(joined.replace(' ', ""), text.replace(' ', ""), "max {max}");
        }
        assert_eq!(wrap(text, 13.0, false, 2000.0), vec![text.to_string()]);
        let path = wrap("runs/a_long_directory/timeseries.csv", 12.0, false, 120.0);
        assert!(
            path.len() > 1 && path[..path.len() - 1].iter().all(|l| l.ends_with(['/', '_'])),
            "{path:?}"
        );
        assert_eq!(wrap("", 12.0, false, 100.0), vec![String::new()]);
    }
}

//! Helpers shared by the integration tests that compare run directories.

use std::path::Path;

/// Every file of `dir` (not recursive) with its bytes, sorted by name.
pub fn files_of(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

/// Every file under `dir` (recursive) with its bytes, by path relative to
/// `dir`, sorted; `skip` names files left out (wherever they are).
pub fn tree_of(dir: &Path, skip: &[&str]) -> Vec<(String, Vec<u8>)> {
    fn walk(root: &Path, dir: &Path, skip: &[&str], out: &mut Vec<(String, Vec<u8>)>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            if p.is_dir() {
                walk(root, &p, skip, out);
            } else if !skip.contains(&name.as_str()) {
                let rel = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    let mut v = Vec::new();
    walk(dir, dir, skip, &mut v);
    v.sort();
    v
}

/// Assert that two lists of files (from [`files_of`] or [`tree_of`]) hold
/// the same names with the same bytes; `what` says what is compared.
pub fn assert_same_files(x: &[(String, Vec<u8>)], y: &[(String, Vec<u8>)], what: &str) {
    let names = |v: &[(String, Vec<u8>)]| v.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(x), names(y), "{what}: other files");
    for ((n, p), (_, q)) in x.iter().zip(y) {
        assert!(p == q, "{what}: {n} differs");
    }
}

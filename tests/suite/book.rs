//! The book (`book/`) is checked here, beside the `mdbook build book` that
//! `.ci/run` does after the tests (which catches what mdBook itself rejects):
//! every SUMMARY entry exists and every page is in SUMMARY,
//! every `{{#include}}` resolves (file and anchor), every relative link and
//! image exists, and Rust code is only ever included from compiled files,
//! never pasted.
//!
//! Building with the `mdbook` library instead was measured and rejected: the
//! build time it adds is on the performance page.

use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn src_dir() -> PathBuf {
    root().join("book/src")
}

/// Every `.md` file under `book/src`, relative to it, sorted.
fn pages() -> Vec<PathBuf> {
    fn walk(dir: &Path, base: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .expect("book/src is readable")
            .filter_map(Result::ok)
            .map(|e| e.path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, base, out);
            } else if p.extension().is_some_and(|e| e == "md") {
                out.push(p.strip_prefix(base).expect("under base").to_path_buf());
            }
        }
    }
    let mut out = Vec::new();
    walk(&src_dir(), &src_dir(), &mut out);
    out
}

/// Every page with its text and its directory (which relative paths start from).
fn pages_with_text() -> Vec<(PathBuf, String, PathBuf)> {
    pages()
        .into_iter()
        .map(|page| {
            let file = src_dir().join(&page);
            let text = std::fs::read_to_string(&file).expect("page");
            let dir = file.parent().expect("in a dir").to_path_buf();
            (page, text, dir)
        })
        .collect()
}

/// `a/b/../c` → `a/c` without touching the file system.
fn normalise(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// The text of a page with fenced code blocks blanked (links in code are not links).
fn prose(text: &str) -> String {
    let mut out = String::new();
    let mut in_fence = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_fence = !in_fence;
            out.push('\n');
            continue;
        }
        if !in_fence {
            // Inline code spans are not links either.
            let mut kept = String::new();
            for (i, part) in line.split('`').enumerate() {
                if i % 2 == 0 {
                    kept.push_str(part);
                }
            }
            out.push_str(&kept);
        }
        out.push('\n');
    }
    out
}

/// Targets of `[text](target)` and `![alt](target)` links.
fn link_targets(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        if let Some(end) = rest.find(')') {
            let target = rest[..end].split_whitespace().next().unwrap_or("").to_string();
            out.push(target);
            rest = &rest[end..];
        }
    }
    out
}

fn is_external(target: &str) -> bool {
    target.is_empty() || target.starts_with('#') || target.contains("://") || target.starts_with("mailto:")
}

/// `{{#include path}}` / `{{#include path:anchor}}` / `{{#rustdoc_include ...}}` directives: (path, anchor).
fn includes(text: &str) -> Vec<(String, Option<String>)> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("{{#") {
        rest = &rest[i + 3..];
        let Some(end) = rest.find("}}") else { break };
        let inner = rest[..end].trim();
        rest = &rest[end..];
        let Some(arg) = inner
            .strip_prefix("include ")
            .or_else(|| inner.strip_prefix("rustdoc_include "))
        else {
            continue;
        };
        let arg = arg.trim();
        match arg.split_once(':') {
            Some((p, a)) if !a.chars().next().is_some_and(|c| c.is_ascii_digit()) && !a.is_empty() => {
                out.push((p.to_string(), Some(a.to_string())))
            }
            Some((p, _)) => out.push((p.to_string(), None)),
            None => out.push((arg.to_string(), None)),
        }
    }
    out
}

#[test]
fn summary_lists_every_page_and_every_entry_exists() {
    let summary = std::fs::read_to_string(src_dir().join("SUMMARY.md")).expect("SUMMARY.md");
    let mut listed = BTreeSet::new();
    let mut problems = Vec::new();
    for target in link_targets(&summary) {
        if is_external(&target) {
            continue;
        }
        let p = normalise(Path::new(&target));
        if !src_dir().join(&p).is_file() {
            problems.push(format!("SUMMARY.md lists {target}, which does not exist"));
        }
        if !listed.insert(p) {
            problems.push(format!("SUMMARY.md lists {target} twice"));
        }
    }
    for page in pages() {
        if page != Path::new("SUMMARY.md") && !listed.contains(&page) {
            problems.push(format!("{} is not in SUMMARY.md", page.display()));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn every_include_resolves() {
    let mut problems = Vec::new();
    let mut count = 0;
    for (page, text, dir) in pages_with_text() {
        for (path, anchor) in includes(&text) {
            count += 1;
            let file = dir.join(&path);
            let Ok(body) = std::fs::read_to_string(&file) else {
                problems.push(format!(
                    "{}: {{{{#include {path}}}}}: no such file",
                    page.display()
                ));
                continue;
            };
            if let Some(a) = anchor {
                let start = body.contains(&format!("ANCHOR: {a}"));
                let end = body.contains(&format!("ANCHOR_END: {a}"));
                if !(start && end) {
                    problems.push(format!("{}: {path} has no anchor `{a}`", page.display()));
                }
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    assert!(count > 0, "no include found: the parser is broken");
}

#[test]
fn every_relative_link_and_image_exists() {
    let mut problems = Vec::new();
    let mut count = 0;
    for (page, text, dir) in pages_with_text() {
        for target in link_targets(&prose(&text)) {
            if is_external(&target) {
                continue;
            }
            count += 1;
            let file = target.split('#').next().unwrap_or("");
            if !dir.join(file).exists() {
                problems.push(format!("{}: link to {target}: no such file", page.display()));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    assert!(count > 0, "no link found: the parser is broken");
}

#[test]
fn rust_code_is_included_from_compiled_files() {
    // Directories whose `.rs` files `cargo test --workspace` compiles.
    let compiled = ["src/", "core/", "plugins/", "fit/", "abi/", "examples/", "tests/"];
    let mut problems = Vec::new();
    for (page, text, dir) in pages_with_text() {
        let mut in_rust = None;
        for (n, line) in text.lines().enumerate() {
            let t = line.trim_start();
            if let Some(tag) = t.strip_prefix("```") {
                in_rust = match in_rust {
                    Some(_) => None,
                    None if tag.split(',').next().is_some_and(|l| l.trim() == "rust") => Some(n + 1),
                    None => Some(0),
                };
                continue;
            }
            if in_rust.is_none_or(|start| start == 0) || t.is_empty() {
                continue;
            }
            let inc = includes(t);
            let Some((path, _)) = inc.first() else {
                problems.push(format!(
                    "{}:{}: Rust pasted into the book: `{t}`",
                    page.display(),
                    n + 1
                ));
                continue;
            };
            let rel = normalise(&dir.join(path));
            let rel = rel.strip_prefix(normalise(&root())).unwrap_or(&rel).to_path_buf();
            let ok = path.ends_with(".rs") && compiled.iter().any(|c| rel.starts_with(c));
            if !ok {
                problems.push(format!(
                    "{}:{}: Rust included from {path}, which is not a compiled source file",
                    page.display(),
                    n + 1
                ));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_checkers_catch_what_they_should() {
    // The parsers above, on text with known answers.
    let t = "see [a](x.md#h) and ![p](images/p.svg) and `[no](code.md)`\n```sh\n[no](fence.md)\n```\n";
    assert_eq!(link_targets(&prose(t)), vec!["x.md#h", "images/p.svg"]);
    assert_eq!(
        includes("{{#include ../a.rs:anchor}} {{#include b.ron}} {{#include c.rs:3:9}}"),
        vec![
            ("../a.rs".to_string(), Some("anchor".to_string())),
            ("b.ron".to_string(), None),
            ("c.rs".to_string(), None)
        ]
    );
    assert_eq!(normalise(Path::new("a/b/../c")), PathBuf::from("a/c"));
    assert!(is_external("https://x") && is_external("#top") && !is_external("a.md"));
}

#[test]
fn every_book_chart_passes_the_chart_inspection() {
    // A chart is an SVG with axes: the current renderer's `<g id="axes">`
    // or the old one's plot-area clip; tissue pictures have neither.
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).expect("images dir").filter_map(Result::ok) {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "svg") {
                out.push(p);
            }
        }
    }
    let images = src_dir().join("images");
    let mut files = Vec::new();
    walk(&images, &mut files);
    files.sort();
    let (mut charts, mut problems) = (0, Vec::new());
    for path in &files {
        let rel = path
            .strip_prefix(&images)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let svg = std::fs::read_to_string(path).unwrap();
        let new = svg.contains(r#"<g id="axes">"#);
        let old = svg.contains("url(#plot-area)");
        if !(new || old) {
            continue;
        }
        charts += 1;
        // Every book chart is drawn by the current renderer, which the
        // inspection below understands; the old one drew legends over data.
        if old {
            problems.push(format!("{rel} is drawn by the old renderer: redraw it"));
            continue;
        }
        let found = tessera_report::chart::inspect::inspect(&svg);
        if !found.is_empty() {
            problems.push(format!("{rel}:\n  {}", found.join("\n  ")));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    assert!(charts >= 31, "{charts} charts found in book/src/images");
}

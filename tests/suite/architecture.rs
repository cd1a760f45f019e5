//! The architecture invariants of ARCHITECTURE.md that a test can hold:
//!
//! - **the dependency rule between crates**: every workspace crate depends
//!   only on the workspace crates [`ALLOWED`] lists for it (read from
//!   `cargo metadata`), and a new crate fails until it is added there;
//! - **no import circles**: inside every crate, at every level of the module
//!   tree, the sibling modules (each together with its own submodules) import
//!   each other without a cycle;
//! - **library crates never print**: no `print!`, `println!`, `eprint!`,
//!   `eprintln!` or `dbg!` outside the CLI (`src/`) and outside tests;
//! - **small files**: no source file above [`MAX_LINES`] lines, and no CLI
//!   module above [`MAX_CLI_LINES`].
//!
//! Modules are found the way rustc finds them (`mod x;` → `x.rs` or
//! `x/mod.rs`, inline `mod x { … }`), parsed with `syn`; `#[cfg(test)]`
//! modules are left out (a test may import anything). An import is any path
//! that starts with `crate`, `super` or `self` — in `use` trees, in types and
//! expressions, and in macro arguments — resolved to the deepest module it
//! names, following `pub use` re-exports.

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use syn::visit::Visit;

/// Which workspace crates each workspace crate may depend on (normal and
/// build dependencies; dev-dependencies are free). The list in
/// ARCHITECTURE.md, "The dependency rule".
const ALLOWED: &[(&str, &[&str])] = &[
    ("tessera-core", &[]),
    ("tessera-fit", &[]),
    ("tessera-abi", &[]),
    ("tessera-plugins", &["tessera-core"]),
    ("clock_fate", &["tessera-abi"]),
    ("contact_inhibition", &["tessera-abi"]),
    ("tessera-loader", &["tessera-core", "tessera-abi"]),
    (
        "tessera-scenario",
        &["tessera-core", "tessera-plugins", "tessera-loader"],
    ),
    ("tessera-report", &["tessera-core", "tessera-fit"]),
    (
        "tessera-runner",
        &[
            "tessera-core",
            "tessera-plugins",
            "tessera-scenario",
            "tessera-report",
        ],
    ),
    (
        "tessera-campaign",
        &[
            "tessera-core",
            "tessera-plugins",
            "tessera-fit",
            "tessera-loader",
            "tessera-scenario",
            "tessera-report",
            "tessera-runner",
        ],
    ),
    (
        "tessera",
        &[
            "tessera-core",
            "tessera-plugins",
            "tessera-fit",
            "tessera-loader",
            "tessera-scenario",
            "tessera-report",
            "tessera-runner",
            "tessera-campaign",
        ],
    ),
];

/// Crates that talk to the terminal: only the CLI.
const PRINTING_CRATES: &[&str] = &["tessera"];

/// Terminal-only dependencies, which no library crate may have.
const TERMINAL_DEPENDENCIES: &[&str] = &["clap", "indicatif", "tracing-subscriber", "signal-hook"];

/// The largest source file (lines).
const MAX_LINES: usize = 1000;
/// The largest module of the CLI (`src/`).
const MAX_CLI_LINES: usize = 400;
/// Files allowed above [`MAX_LINES`] for now, with the reason.
/// (None today: `core/src/geometry/tessellation.rs` was split by issue 18.)
const LONG_FILES: &[(&str, &str)] = &[];

struct Package {
    name: String,
    dir: PathBuf,
    /// (dependency name, kind: None = normal, "dev", "build").
    deps: Vec<(String, Option<String>)>,
    /// Root files of lib, bin, cdylib and rlib targets.
    roots: Vec<PathBuf>,
}

fn workspace() -> Vec<Package> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--no-deps", "--offline"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).expect("cargo metadata prints JSON");
    let members: BTreeSet<&str> = v["workspace_members"]
        .as_array()
        .expect("workspace_members")
        .iter()
        .filter_map(Value::as_str)
        .collect();
    v["packages"]
        .as_array()
        .expect("packages")
        .iter()
        .filter(|p| p["id"].as_str().is_some_and(|id| members.contains(id)))
        .map(|p| {
            let manifest = PathBuf::from(p["manifest_path"].as_str().expect("manifest_path"));
            let deps = p["dependencies"]
                .as_array()
                .expect("dependencies")
                .iter()
                .map(|d| {
                    (
                        d["name"].as_str().unwrap_or_default().to_string(),
                        d["kind"].as_str().map(str::to_string),
                    )
                })
                .collect();
            let roots = p["targets"]
                .as_array()
                .expect("targets")
                .iter()
                .filter(|t| {
                    t["kind"].as_array().is_some_and(|k| {
                        k.iter()
                            .filter_map(Value::as_str)
                            .any(|k| matches!(k, "lib" | "bin" | "cdylib" | "rlib"))
                    })
                })
                .map(|t| PathBuf::from(t["src_path"].as_str().expect("src_path")))
                .collect();
            Package {
                name: p["name"].as_str().expect("name").to_string(),
                dir: manifest.parent().expect("manifest dir").to_path_buf(),
                deps,
                roots,
            }
        })
        .collect()
}

#[test]
fn crates_depend_only_on_what_the_rule_allows() {
    let packages = workspace();
    let names: BTreeSet<&str> = packages.iter().map(|p| p.name.as_str()).collect();
    let mut problems = Vec::new();
    for p in &packages {
        let Some((_, allowed)) = ALLOWED.iter().find(|(n, _)| *n == p.name) else {
            problems.push(format!(
                "{}: a new crate; add it to the dependency rule (ARCHITECTURE.md and ALLOWED in this test)",
                p.name
            ));
            continue;
        };
        for (dep, kind) in &p.deps {
            if kind.as_deref() == Some("dev") {
                continue;
            }
            if names.contains(dep.as_str()) && !allowed.contains(&dep.as_str()) {
                problems.push(format!(
                    "{} depends on {dep}, which the rule does not allow (allowed: {})",
                    p.name,
                    if allowed.is_empty() {
                        "no workspace crate".to_string()
                    } else {
                        allowed.join(", ")
                    }
                ));
            }
            if !PRINTING_CRATES.contains(&p.name.as_str()) && TERMINAL_DEPENDENCIES.contains(&dep.as_str()) {
                problems.push(format!(
                    "{} depends on {dep}: only the CLI talks to the terminal",
                    p.name
                ));
            }
        }
    }
    for (name, _) in ALLOWED {
        if !names.contains(name) {
            problems.push(format!("{name} is in the rule but not in the workspace"));
        }
    }
    assert!(
        problems.is_empty(),
        "the dependency rule is broken:\n{}",
        problems.join("\n")
    );
}

// ---------------------------------------------------------------------------
// The module tree of a crate
// ---------------------------------------------------------------------------

/// One module: its path from the crate root (`[]` for the root), its file
/// and what it imports.
#[derive(Default)]
struct Module {
    file: PathBuf,
    /// Child module names.
    children: BTreeSet<String>,
    /// Absolute paths (from the crate root) of every `crate`/`super`/`self` path in it.
    refs: Vec<Vec<String>>,
    /// `pub use` re-exports: exported name → absolute target path.
    exports: BTreeMap<String, Vec<String>>,
}

type Tree = BTreeMap<Vec<String>, Module>;

fn is_cfg_test(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        a.path().is_ident("cfg") && {
            let text = a
                .meta
                .require_list()
                .map(|l| l.tokens.to_string())
                .unwrap_or_default();
            text.split(|c: char| !c.is_alphanumeric() && c != '_')
                .any(|w| w == "test")
        }
    })
}

/// Turn a path written in module `here` into an absolute one; `None` if it
/// does not start with `crate`, `super` or `self`.
fn absolute(here: &[String], segments: &[String]) -> Option<Vec<String>> {
    let mut out: Vec<String>;
    let mut rest = segments;
    match segments.first().map(String::as_str) {
        Some("crate") => {
            out = Vec::new();
            rest = &segments[1..];
        }
        Some("self") => {
            out = here.to_vec();
            rest = &segments[1..];
        }
        Some("super") => {
            out = here.to_vec();
            while rest.first().map(String::as_str) == Some("super") {
                out.pop()?;
                rest = &rest[1..];
            }
        }
        _ => return None,
    }
    out.extend(rest.iter().cloned());
    Some(out)
}

/// Collects the paths of one module's items, not descending into inline
/// child modules (they are modules of their own).
struct Collector<'a> {
    here: &'a [String],
    refs: Vec<Vec<String>>,
    exports: BTreeMap<String, Vec<String>>,
    inline: Vec<(String, syn::ItemMod)>,
    /// Names of the macros called.
    macros: Vec<String>,
}

impl Collector<'_> {
    fn add(&mut self, segments: Vec<String>) {
        if let Some(abs) = absolute(self.here, &segments) {
            self.refs.push(abs);
        }
    }

    /// `crate :: a :: b` (and `super`, `self`) sequences in macro tokens,
    /// which syn leaves unparsed (`format!("{}", crate::a::f())`).
    fn scan_tokens(&mut self, tokens: &str) {
        let words: Vec<&str> = tokens.split_whitespace().collect();
        let mut i = 0;
        while i < words.len() {
            if matches!(words[i], "crate" | "super" | "self") {
                let mut segs = vec![words[i].to_string()];
                let mut j = i + 1;
                while j + 1 < words.len()
                    && words[j] == "::"
                    && words[j + 1].chars().all(|c| c.is_alphanumeric() || c == '_')
                {
                    segs.push(words[j + 1].to_string());
                    j += 2;
                }
                if segs.len() > 1 {
                    self.add(segs);
                }
                i = j;
            } else {
                i += 1;
            }
        }
    }

    fn use_tree(&mut self, prefix: &mut Vec<String>, tree: &syn::UseTree, public: bool) {
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push(p.ident.to_string());
                self.use_tree(prefix, &p.tree, public);
                prefix.pop();
            }
            syn::UseTree::Name(n) => {
                let mut full = prefix.clone();
                let name = n.ident.to_string();
                if name != "self" {
                    full.push(name.clone());
                }
                self.export(public, full.last().cloned().unwrap_or(name), &full);
            }
            syn::UseTree::Rename(r) => {
                let mut full = prefix.clone();
                full.push(r.ident.to_string());
                self.export(public, r.rename.to_string(), &full);
            }
            syn::UseTree::Glob(_) => {
                let full = prefix.clone();
                let abs = self.resolve_use(&full);
                self.refs.push(abs);
            }
            syn::UseTree::Group(g) => {
                for t in &g.items {
                    self.use_tree(prefix, t, public);
                }
            }
        }
    }

    /// A `use` path starts at `crate`, `super` or `self`, or (2018 edition)
    /// at a name in scope: a child module of this one (`pub use child::X`),
    /// or an external crate, which [`resolve`] leaves at this module.
    fn resolve_use(&self, full: &[String]) -> Vec<String> {
        absolute(self.here, full).unwrap_or_else(|| {
            let mut p = self.here.to_vec();
            p.extend(full.iter().cloned());
            p
        })
    }

    fn export(&mut self, public: bool, name: String, full: &[String]) {
        let abs = self.resolve_use(full);
        self.refs.push(abs.clone());
        if public {
            self.exports.insert(name, abs);
        }
    }
}

impl<'ast> Visit<'ast> for Collector<'_> {
    fn visit_item_mod(&mut self, m: &'ast syn::ItemMod) {
        if !is_cfg_test(&m.attrs) {
            self.inline.push((m.ident.to_string(), m.clone()));
        }
    }
    fn visit_item_use(&mut self, u: &'ast syn::ItemUse) {
        let public = !matches!(u.vis, syn::Visibility::Inherited);
        self.use_tree(&mut Vec::new(), &u.tree, public);
    }
    fn visit_path(&mut self, p: &'ast syn::Path) {
        let segs: Vec<String> = p.segments.iter().map(|s| s.ident.to_string()).collect();
        self.add(segs);
        syn::visit::visit_path(self, p);
    }
    fn visit_macro(&mut self, m: &'ast syn::Macro) {
        let name = m
            .path
            .segments
            .last()
            .map(|s| s.ident.to_string())
            .unwrap_or_default();
        self.macros.push(name);
        self.scan_tokens(&m.tokens.to_string());
        syn::visit::visit_macro(self, m);
    }
    fn visit_item_fn(&mut self, f: &'ast syn::ItemFn) {
        if !is_cfg_test(&f.attrs) {
            syn::visit::visit_item_fn(self, f);
        }
    }
    fn visit_item_impl(&mut self, i: &'ast syn::ItemImpl) {
        if !is_cfg_test(&i.attrs) {
            syn::visit::visit_item_impl(self, i);
        }
    }
}

/// The file a `#[path = "…"]` attribute names.
fn path_attr(attrs: &[syn::Attribute]) -> Option<String> {
    attrs
        .iter()
        .find(|a| a.path().is_ident("path"))
        .and_then(|a| match &a.meta {
            syn::Meta::NameValue(nv) => match &nv.value {
                syn::Expr::Lit(syn::ExprLit {
                    lit: syn::Lit::Str(s),
                    ..
                }) => Some(s.value()),
                _ => None,
            },
            _ => None,
        })
}

/// Where the files of `module`'s children live.
fn child_dir(file: &Path, is_root: bool) -> PathBuf {
    let dir = file.parent().expect("file has a directory").to_path_buf();
    let stem = file.file_stem().unwrap_or_default().to_string_lossy();
    if is_root || stem == "mod" {
        dir
    } else {
        dir.join(stem.as_ref())
    }
}

fn load_module(
    tree: &mut Tree,
    path: Vec<String>,
    file: &Path,
    items: &[syn::Item],
    dir: &Path,
    macros: &mut Vec<(PathBuf, String)>,
) {
    let mut c = Collector {
        here: &path,
        refs: Vec::new(),
        exports: BTreeMap::new(),
        inline: Vec::new(),
        macros: Vec::new(),
    };
    // (name, `#[path]` if given)
    let mut declared: Vec<(String, Option<String>)> = Vec::new();
    for item in items {
        if let syn::Item::Mod(m) = item {
            if is_cfg_test(&m.attrs) {
                continue;
            }
            match &m.content {
                None => declared.push((m.ident.to_string(), path_attr(&m.attrs))),
                Some(_) => c.inline.push((m.ident.to_string(), m.clone())),
            }
            continue;
        }
        c.visit_item(item);
    }
    let (refs, exports, inline, found) = (c.refs, c.exports, c.inline, c.macros);
    macros.extend(found.into_iter().map(|m| (file.to_path_buf(), m)));
    let mut module = Module {
        file: file.to_path_buf(),
        refs,
        exports,
        ..Module::default()
    };
    for (name, _) in &declared {
        module.children.insert(name.clone());
    }
    for (name, _) in &inline {
        module.children.insert(name.clone());
    }
    tree.insert(path.clone(), module);
    for (name, attr) in declared {
        // `#[path]` is relative to the directory of the declaring file.
        let candidates = match attr {
            Some(p) => vec![file.parent().expect("file has a directory").join(p)],
            None => vec![dir.join(format!("{name}.rs")), dir.join(&name).join("mod.rs")],
        };
        let Some(child_file) = candidates.iter().find(|p| p.is_file()) else {
            panic!("{}: `mod {name};` has no file ({:?})", file.display(), candidates);
        };
        let text = std::fs::read_to_string(child_file).expect("module file reads");
        let parsed = syn::parse_file(&text)
            .unwrap_or_else(|e| panic!("{}: does not parse: {e}", child_file.display()));
        let mut p = path.clone();
        p.push(name);
        let d = child_dir(child_file, false);
        load_module(tree, p, child_file, &parsed.items, &d, macros);
    }
    for (name, m) in inline {
        let mut p = path.clone();
        p.push(name.clone());
        let items = m.content.map(|c| c.1).unwrap_or_default();
        load_module(tree, p, file, &items, &dir.join(&name), macros);
    }
}

/// The deepest module an absolute path names, following re-exports.
fn resolve(tree: &Tree, path: &[String], depth: usize) -> Vec<String> {
    let mut module: Vec<String> = Vec::new();
    for (i, seg) in path.iter().enumerate() {
        let m = &tree[&module];
        if m.children.contains(seg) {
            module.push(seg.clone());
            continue;
        }
        if depth < 8 {
            if let Some(target) = m.exports.get(seg) {
                let mut t = target.clone();
                t.extend(path[i + 1..].iter().cloned());
                if t != path {
                    return resolve(tree, &t, depth + 1);
                }
            }
        }
        break;
    }
    module
}

fn crate_tree(root: &Path) -> (Tree, Vec<(PathBuf, String)>) {
    let text = std::fs::read_to_string(root).expect("crate root reads");
    let parsed = syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", root.display()));
    let mut tree = Tree::new();
    let mut macros = Vec::new();
    load_module(
        &mut tree,
        Vec::new(),
        root,
        &parsed.items,
        &child_dir(root, true),
        &mut macros,
    );
    (tree, macros)
}

/// Sibling-level edges: for an import from module `a` of module `b`, the
/// edge between the children of their lowest common ancestor that contain
/// them. Key: the common ancestor; value: (from child, to child) → an example.
fn sibling_edges(tree: &Tree) -> BTreeMap<Vec<String>, BTreeMap<(String, String), String>> {
    let mut out: BTreeMap<Vec<String>, BTreeMap<(String, String), String>> = BTreeMap::new();
    for (from, m) in tree {
        for r in &m.refs {
            let to = resolve(tree, r, 0);
            let common = from.iter().zip(&to).take_while(|(a, b)| a == b).count();
            if common == from.len() || common == to.len() {
                continue; // the same module, or an ancestor and its descendant
            }
            let key = (from[common].clone(), to[common].clone());
            out.entry(from[..common].to_vec())
                .or_default()
                .entry(key)
                .or_insert_with(|| format!("{} uses {}", m.file.display(), r.join("::")));
        }
    }
    out
}

/// A cycle in a directed graph, if there is one.
fn find_cycle(edges: &BTreeMap<(String, String), String>) -> Option<Vec<String>> {
    let nodes: BTreeSet<&String> = edges.keys().flat_map(|(a, b)| [a, b]).collect();
    let mut state: BTreeMap<&String, u8> = BTreeMap::new(); // 1 = on the stack, 2 = done
    fn dfs<'a>(
        n: &'a String,
        edges: &'a BTreeMap<(String, String), String>,
        state: &mut BTreeMap<&'a String, u8>,
        stack: &mut Vec<&'a String>,
    ) -> Option<Vec<String>> {
        state.insert(n, 1);
        stack.push(n);
        for (_, b) in edges.keys().filter(|(a, _)| a == n) {
            match state.get(b) {
                Some(1) => {
                    let start = stack.iter().position(|s| *s == b).unwrap_or(0);
                    let mut cycle: Vec<String> = stack[start..].iter().map(|s| s.to_string()).collect();
                    cycle.push(b.clone());
                    return Some(cycle);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = dfs(b, edges, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(n, 2);
        None
    }
    for n in nodes {
        if !state.contains_key(n) {
            if let Some(c) = dfs(n, edges, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

/// Every crate root of the workspace with its package name.
fn roots() -> Vec<(String, PathBuf, PathBuf)> {
    workspace()
        .into_iter()
        .flat_map(|p| {
            let dir = p.dir.clone();
            p.roots.into_iter().map(move |r| (p.name.clone(), dir.clone(), r))
        })
        .collect()
}

#[test]
fn no_module_imports_itself_in_a_circle() {
    let mut problems = Vec::new();
    for (name, _, root) in roots() {
        let (tree, _) = crate_tree(&root);
        assert!(!tree.is_empty(), "{name}: no modules found");
        for (parent, edges) in sibling_edges(&tree) {
            if let Some(cycle) = find_cycle(&edges) {
                let at = if parent.is_empty() {
                    format!("{name} ({})", root.display())
                } else {
                    format!("{name}::{}", parent.join("::"))
                };
                let why: Vec<String> = cycle
                    .windows(2)
                    .map(|w| {
                        format!(
                            "    {} → {}: {}",
                            w[0],
                            w[1],
                            edges[&(w[0].clone(), w[1].clone())]
                        )
                    })
                    .collect();
                problems.push(format!("{at}: {}\n{}", cycle.join(" → "), why.join("\n")));
            }
        }
    }
    assert!(problems.is_empty(), "import circles:\n{}", problems.join("\n"));
}

/// The check finds the circle it is meant to find (a test that can fail).
#[test]
fn the_circle_check_finds_a_circle() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| std::fs::write(dir.path().join(name), text).unwrap();
    write("lib.rs", "mod a; mod b; mod c; pub mod d { pub struct X; }\n");
    write("a.rs", "use crate::b::B; pub struct A(B);\n");
    write("b.rs", "pub struct B; fn f() -> Option<super::c::C> { None }\n");
    write(
        "c.rs",
        "pub use crate::d::X; pub struct C; fn g() { let _ = format!(\"{:?}\", crate::a::A::default); }\n",
    );
    let (tree, _) = crate_tree(&dir.path().join("lib.rs"));
    let edges = sibling_edges(&tree);
    let cycle = find_cycle(&edges[&Vec::new()]).expect("a → b → c → a is found");
    assert_eq!(cycle.len(), 4, "{cycle:?}");
    // Without the import inside the macro there is none.
    write("c.rs", "pub struct C;\n");
    let (tree, _) = crate_tree(&dir.path().join("lib.rs"));
    assert_eq!(find_cycle(&sibling_edges(&tree)[&Vec::new()]), None);
}

#[test]
fn only_the_cli_prints() {
    let mut problems = Vec::new();
    for (name, _, root) in roots() {
        if PRINTING_CRATES.contains(&name.as_str()) {
            continue;
        }
        let (_, macros) = crate_tree(&root);
        for (file, m) in macros {
            if ["print", "println", "eprint", "eprintln", "dbg"].contains(&m.as_str()) {
                problems.push(format!("{}: {m}!", file.display()));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "library crates print (return values, errors or `tracing` events instead):\n{}",
        problems.join("\n")
    );
}

#[test]
fn no_file_is_too_long() {
    let workspace_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut problems = Vec::new();
    let mut seen = BTreeSet::new();
    for (name, _, root) in roots() {
        let (tree, _) = crate_tree(&root);
        for m in tree.values() {
            if !seen.insert(m.file.clone()) {
                continue;
            }
            let rel = m.file.strip_prefix(workspace_dir).unwrap_or(&m.file);
            let lines = std::fs::read_to_string(&m.file)
                .map(|t| t.lines().count())
                .unwrap_or(0);
            let cli = name == "tessera";
            let max = if cli { MAX_CLI_LINES } else { MAX_LINES };
            let excused = LONG_FILES.iter().any(|(f, _)| Path::new(f) == rel);
            if lines > max && !excused {
                problems.push(format!("{}: {lines} lines (at most {max})", rel.display()));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "files to split by job:\n{}",
        problems.join("\n")
    );
}

/// Every test module that builds `clock_fate` with cargo holds the build
/// lock (`cargo_build.rs`): the tests share one binary and run in parallel,
/// and each variant is built to the same file name.
#[test]
fn plugin_builds_in_tests_hold_the_build_lock() {
    let suite = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/suite");
    let mut unlocked = Vec::new();
    let mut builders = 0;
    for entry in std::fs::read_dir(&suite).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let builds_plugin = text.contains("Command::new(env!(\"CARGO\"))") && text.contains("\"clock_fate\"");
        if builds_plugin {
            builders += 1;
            if !text.contains("cargo_build::lock()") {
                unlocked.push(path.display().to_string());
            }
        }
    }
    // dylib.rs and snapshots.rs build it today: a check that finds none is broken.
    assert!(builders >= 2, "found {builders} modules that build clock_fate");
    assert!(
        unlocked.is_empty(),
        "build clock_fate without cargo_build::lock(): {unlocked:?}"
    );
}

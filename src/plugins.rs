//! `tessera plugins [--library FILE]` and `tessera new-plugin NAME`: what the
//! built-ins or a library offer, and a ready plugin crate to start from
//! (its templates are `src/new_plugin/*.in`).

use crate::{fail, BAD_INPUT};
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct PluginsArgs {
    /// List what this plugin library offers (models, parameters, defaults) instead of the built-ins.
    #[arg(long, value_name = "FILE")]
    library: Option<PathBuf>,
}

/// What a new plugin crate implements.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Kind {
    /// A death-and-division rule.
    Fate,
    /// An energy term.
    Energy,
    /// An observer (time-series columns, summary, per-cell quantities).
    Observer,
}

#[derive(Args, Debug)]
pub struct NewPluginArgs {
    /// Crate name (lowercase letters, digits, `_` and `-`, starting with a letter); the model gets it too.
    name: String,
    /// What the crate implements.
    #[arg(long, value_enum, default_value = "fate")]
    kind: Kind,
    /// Directory to write the crate into [default: ./<name>]; must not exist or be empty.
    #[arg(long)]
    dir: Option<PathBuf>,
    /// Depend on tessera-abi at this path [default: the abi/ this tessera was built from].
    #[arg(long, value_name = "DIR", conflicts_with = "abi_git")]
    abi_path: Option<PathBuf>,
    /// Depend on tessera-abi from this git repository instead, pinned with --abi-rev.
    #[arg(long, value_name = "URL", requires = "abi_rev")]
    abi_git: Option<String>,
    /// The commit or tag to pin the git dependency to.
    #[arg(long, value_name = "REV", requires = "abi_git")]
    abi_rev: Option<String>,
}

/// `tessera plugins`.
pub fn list(args: &PluginsArgs) -> ExitCode {
    match &args.library {
        None => {
            print!(
                "{}",
                tessera_scenario::catalog::plugin_catalog(&tessera_plugins::builtin_registry())
            );
            ExitCode::SUCCESS
        }
        Some(file) => match tessera_loader::describe(file) {
            Ok(d) => {
                print!("{}", tessera_scenario::catalog::library_catalog(&d));
                ExitCode::SUCCESS
            }
            Err(e) => fail(&e, true),
        },
    }
}

fn valid_name(name: &str) -> bool {
    name.starts_with(|c: char| c.is_ascii_lowercase())
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '-')
}

/// `s` with every `{{key}}` replaced.
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    values.iter().fold(template.to_string(), |s, (k, v)| {
        s.replace(&format!("{{{{{k}}}}}"), v)
    })
}

/// The dependency line, and where it points (for the README).
fn abi_dependency(args: &NewPluginArgs) -> Result<(String, String), String> {
    if let (Some(url), Some(rev)) = (&args.abi_git, &args.abi_rev) {
        return Ok((
            format!("tessera-abi = {{ git = {url:?}, rev = {rev:?} }}"),
            format!("git {url} at {rev}"),
        ));
    }
    let path = args
        .abi_path
        .clone()
        .unwrap_or_else(|| PathBuf::from(tessera_loader::interface::SOURCE_DIR));
    let path = std::path::absolute(&path).unwrap_or(path);
    if !path.join("Cargo.toml").is_file() {
        return Err(format!(
            "{}: no tessera-abi crate there (no Cargo.toml); give the abi/ directory of your Tessera checkout with --abi-path, or --abi-git URL --abi-rev REV",
            path.display()
        ));
    }
    let shown = path.display().to_string();
    Ok((format!("tessera-abi = {{ path = {shown:?} }}"), shown))
}

/// `tessera new-plugin`.
pub fn new_plugin(args: &NewPluginArgs) -> ExitCode {
    if !valid_name(&args.name) {
        return fail(
            &format!(
                "`{}` is not a crate name: use lowercase letters, digits, `_` and `-`, starting with a letter",
                args.name
            ),
            true,
        );
    }
    let dir = args.dir.clone().unwrap_or_else(|| PathBuf::from(&args.name));
    if std::fs::read_dir(&dir).is_ok_and(|mut d| d.next().is_some()) {
        return fail(
            &format!("{}: exists and is not empty; choose another --dir", dir.display()),
            true,
        );
    }
    let (dependency, source) = match abi_dependency(args) {
        Ok(d) => d,
        Err(e) => return fail(&e, true),
    };
    match write_crate(args, &dir, &dependency, &source) {
        Ok(()) => {
            let tessera = tessera_exe();
            println!(
                "wrote the {} crate `{}` in {}\nbuild it and run its scenario:\n  cd {}\n  cargo build --release\n  {tessera} run scenario.ron",
                kind_text(args.kind),
                args.name,
                dir.display(),
                dir.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(if e.kind() == std::io::ErrorKind::AlreadyExists {
                BAD_INPUT
            } else {
                1
            })
        }
    }
}

fn kind_text(kind: Kind) -> &'static str {
    match kind {
        Kind::Fate => "fate rule",
        Kind::Energy => "energy term",
        Kind::Observer => "observer",
    }
}

fn tessera_exe() -> String {
    std::env::current_exe()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|_| "tessera".into())
}

fn write_crate(args: &NewPluginArgs, dir: &Path, dependency: &str, source: &str) -> std::io::Result<()> {
    let name = args.name.as_str();
    let lib = name.replace('-', "_");
    let lib_path = format!("target/release/lib{lib}.so");
    let plugin = |config: &str| format!("plugin(path: {lib_path:?}, name: {name:?}{config})");
    let (code, fate, energy, observers, colour) = match args.kind {
        Kind::Fate => (
            include_str!("new_plugin/fate.rs.in"),
            plugin(", config: (max_neighbours: 6)"),
            String::new(),
            String::new(),
            ", colour: \"neighbours\"",
        ),
        Kind::Energy => (
            include_str!("new_plugin/energy.rs.in"),
            "(name: \"none\")".to_string(),
            format!(", {}", plugin(", config: (kappa: 0.01)")),
            String::new(),
            "",
        ),
        Kind::Observer => (
            include_str!("new_plugin/observer.rs.in"),
            "(name: \"none\")".to_string(),
            String::new(),
            format!(", {}", plugin("")),
            ", colour: \"neighbours\"",
        ),
    };
    let interface = tessera_loader::interface::INTERFACE_VERSION.to_string();
    let tessera = tessera_exe();
    let values = [
        ("name", name),
        ("lib", lib.as_str()),
        ("kind_text", kind_text(args.kind)),
        ("abi_dependency", dependency),
        ("abi_version", tessera_loader::interface::VERSION),
        ("abi_source", source),
        ("interface", interface.as_str()),
        ("tessera", tessera.as_str()),
        ("fate", fate.as_str()),
        ("energy", energy.as_str()),
        ("observers", observers.as_str()),
        ("colour", colour),
    ];
    std::fs::create_dir_all(dir.join("src"))?;
    for (file, template) in [
        ("Cargo.toml", include_str!("new_plugin/Cargo.toml.in")),
        ("src/lib.rs", code),
        ("scenario.ron", include_str!("new_plugin/scenario.ron.in")),
        ("README.md", include_str!("new_plugin/README.md.in")),
        (".gitignore", "/target\n/runs\n"),
    ] {
        std::fs::write(dir.join(file), fill(template, &values))?;
    }
    Ok(())
}

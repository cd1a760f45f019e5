//! Opening a plugin library: the file a scenario names, once per process and
//! never unloaded; its SHA-256; abi_stable's layout check and the interface
//! version; and what it offers ([`describe`]).

use crate::error::DylibError;
use abi_stable::library::{AbiHeaderRef, ROOT_MODULE_LOADER_NAME_WITH_NUL};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};
use tessera_abi::{ModelKind, TesseraPlugin_Ref, INTERFACE_VERSION, OLDEST_INTERFACE_VERSION};

/// An opened plugin library.
#[derive(Clone, Copy)]
pub struct Library {
    module: TesseraPlugin_Ref,
    /// The interface version it implements.
    pub interface_version: u32,
}

/// Where a library is and what its file is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LibraryFile {
    /// Absolute path with symbolic links resolved.
    pub path: PathBuf,
    /// SHA-256 of the file's bytes, lowercase hex.
    pub sha256: String,
}

impl std::fmt::Debug for Library {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Library")
            .field("interface_version", &self.interface_version)
            .finish_non_exhaustive()
    }
}

impl Library {
    pub(crate) fn module(&self) -> TesseraPlugin_Ref {
        self.module
    }
}

/// "rebuild it against tessera-abi 0.1.1 at /…/abi".
pub fn rebuild_hint() -> String {
    format!(
        "rebuild your plugin against tessera-abi {} at {} (its Cargo.toml: `tessera-abi = {{ path = \"{}\" }}`, then `cargo build --release`)",
        tessera_abi::VERSION,
        tessera_abi::SOURCE_DIR,
        tessera_abi::SOURCE_DIR
    )
}

fn libraries() -> &'static Mutex<BTreeMap<PathBuf, (Library, LibraryFile)>> {
    static LIBS: OnceLock<Mutex<BTreeMap<PathBuf, (Library, LibraryFile)>>> = OnceLock::new();
    LIBS.get_or_init(|| Mutex::new(BTreeMap::new()))
}

/// `path` made absolute, its directory's symbolic links resolved where it exists.
fn absolute(path: &Path) -> PathBuf {
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    match (abs.parent().and_then(|p| p.canonicalize().ok()), abs.file_name()) {
        (Some(dir), Some(name)) => dir.join(name),
        _ => abs,
    }
}

fn missing(path: &Path) -> DylibError {
    let file = path.file_name().map(|f| f.to_string_lossy().into_owned());
    let krate = file
        .as_deref()
        .and_then(|f| f.strip_prefix("lib"))
        .and_then(|f| f.strip_suffix(".so").or_else(|| f.strip_suffix(".dylib")));
    let mut hint =
        String::from("build the plugin first: `cargo build --release` in its crate writes target/release/");
    hint.push_str(file.as_deref().unwrap_or("lib<name>.so"));
    if let Some(k) = krate {
        hint.push_str(&format!(
            " (a plugin of Tessera's own workspace: `cargo build --release -p {k}` in the checkout)"
        ));
    }
    hint.push_str("; or correct `path`, which is relative to the scenario file's directory");
    DylibError::Missing {
        path: absolute(path),
        hint,
    }
}

/// The dynamic loader's message with every cause.
fn reason(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        s.push_str(": ");
        s.push_str(&c.to_string());
        cause = c.source();
    }
    s
}

/// SHA-256 of a file, lowercase hex.
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    let bytes = std::fs::read(path)?;
    let digest = Sha256::digest(&bytes);
    Ok(digest.iter().map(|b| format!("{b:02x}")).collect())
}

/// Open the plugin library at `path` (once per process) and check its interface.
pub fn open(path: &Path) -> Result<(Library, LibraryFile), DylibError> {
    let canonical = path.canonicalize().map_err(|_| missing(path))?;
    let mut libs = libraries().lock().unwrap_or_else(|e| e.into_inner());
    if let Some(m) = libs.get(&canonical) {
        return Ok(m.clone());
    }
    let incompatible = |message: String| DylibError::Incompatible {
        path: path.to_path_buf(),
        message,
    };
    let sha256 = sha256_file(&canonical).map_err(|e| DylibError::NotALibrary {
        path: path.to_path_buf(),
        message: format!("cannot read it: {e}"),
    })?;
    // SAFETY: opening a library runs its initialisers; the user named this
    // file in the scenario, which is the trust boundary of a plugin.
    let lib = unsafe { libloading::Library::new(&canonical) }.map_err(|e| DylibError::NotALibrary {
        path: path.to_path_buf(),
        message: reason(&e),
    })?;
    // SAFETY: the symbol, if present, is abi_stable's `AbiHeaderRef` static.
    let header: AbiHeaderRef =
        unsafe { lib.get::<AbiHeaderRef>(ROOT_MODULE_LOADER_NAME_WITH_NUL.as_bytes()) }
            .map(|s| *s)
            .map_err(|_| DylibError::NotAPlugin(path.to_path_buf()))?;
    let header = header.upgrade().map_err(|e| incompatible(e.to_string()))?;
    // A library of interface 2, or else one of interface 1 (its prefix types
    // have fewer fields, which abi_stable checks against the frozen v1 types).
    let (module, shape) = match header.init_root_module::<TesseraPlugin_Ref>() {
        Ok(m) => (m, 2),
        Err(e) => match header.init_root_module::<tessera_abi::v1::TesseraPlugin_Ref>() {
            Ok(m) => (tessera_abi::v1::upgrade(m), 1),
            Err(_) => {
                let (short, full) = crate::incompatible::summarize(&e);
                tracing::info!("the full layout comparison of {}:\n{full}", path.display());
                return Err(incompatible(format!(
                    "{short}; {} (the full comparison is logged with -v)",
                    rebuild_hint()
                )));
            }
        },
    };
    let version = module.interface_version();
    if shape == 1 && version != 1 {
        return Err(incompatible(format!(
            "its root module has the shape of interface version 1 but claims version {version}; {}",
            rebuild_hint()
        )));
    }
    if !(OLDEST_INTERFACE_VERSION..=INTERFACE_VERSION).contains(&version) {
        return Err(incompatible(format!(
            "it implements interface version {version}, this tessera implements versions {OLDEST_INTERFACE_VERSION} to {INTERFACE_VERSION}; {}",
            rebuild_hint()
        )));
    }
    // Never unloaded: the objects it makes point into it.
    std::mem::forget(lib);
    tracing::info!(path = %canonical.display(), sha256, version, "plugin library loaded");
    let entry = (
        Library {
            module,
            interface_version: version,
        },
        LibraryFile {
            path: canonical.clone(),
            sha256,
        },
    );
    libs.insert(canonical, entry.clone());
    Ok(entry)
}

/// One parameter of a library model.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamInfo {
    /// Field name in `config`.
    pub name: String,
    /// Default (RON).
    pub default: String,
    /// Unit (may be empty).
    pub unit: String,
    /// Meaning (may be empty).
    pub doc: String,
}

/// One model of a library.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelSummary {
    /// "fate rule", "energy term" or "observer".
    pub kind: &'static str,
    /// Name.
    pub name: String,
    /// One line.
    pub description: String,
    /// Its config's fields, when the library describes them (interface 2, `tessera_abi::config`).
    pub params: Option<Vec<ParamInfo>>,
}

/// What a library offers.
#[derive(Clone, Debug, PartialEq)]
pub struct LibraryDescription {
    /// The file.
    pub file: LibraryFile,
    /// Its interface version.
    pub interface_version: u32,
    /// Its models, fate rules first, then energy terms, then observers.
    pub models: Vec<ModelSummary>,
}

/// Open the library at `path` and list its models with their parameters.
pub fn describe(path: &Path) -> Result<LibraryDescription, DylibError> {
    let (lib, file) = open(path)?;
    let module = lib.module();
    let models = match module.describe() {
        Some(describe) => describe()
            .into_iter()
            .map(|m| ModelSummary {
                kind: m.kind.as_str(),
                name: m.name.into(),
                description: m.description.into(),
                params: m.described.then(|| {
                    m.params
                        .into_iter()
                        .map(|p| ParamInfo {
                            name: p.name.into(),
                            default: p.default.into(),
                            unit: p.unit.into(),
                            doc: p.doc.into(),
                        })
                        .collect()
                }),
            })
            .collect(),
        None => (module.models())()
            .into_iter()
            .map(|m| ModelSummary {
                kind: m.kind.as_str(),
                name: m.name.into(),
                description: m.description.into(),
                params: None,
            })
            .collect(),
    };
    Ok(LibraryDescription {
        file,
        interface_version: lib.interface_version,
        models,
    })
}

/// The names of the models of `kind`.
pub(crate) fn names(lib: &Library, kind: ModelKind) -> Vec<String> {
    (lib.module().models())()
        .into_iter()
        .filter(|m| m.kind == kind)
        .map(|m| m.name.into())
        .collect()
}

//! Building the workspace's FMU crates and assembling the .fmu archives.

use std::ffi::{CStr, OsString, c_char};
use std::path::{Path, PathBuf};
use std::process::Command;

use fmu_runner::ModelDescription;

use crate::archive::{Archive, Source};
use crate::config::{FmuCrate, discover_fmu_crates, lib_name_of};
use crate::error::{BundleError, Result};
use crate::html::documentation_page;
use crate::platform::Platform;

/// The exported function every FMU of this workspace provides (crates/fmi2):
/// `const char* fmi2rs_model_description(void)`.
pub const DESCRIPTION_SYMBOL: &str = "fmi2rs_model_description";

/// Where the workspace, its build output and cargo are.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Workspace {
    /// The workspace root (contains the root Cargo.toml and `fmu/`).
    pub root: PathBuf,
    /// Cargo's target directory (`CARGO_TARGET_DIR` or `<root>/target`).
    pub target_dir: PathBuf,
    /// The cargo executable (`CARGO` or "cargo").
    pub cargo: OsString,
}

impl Workspace {
    /// The workspace this bundler was compiled in (`tools/bundler/../..`),
    /// or `root` when given; target dir and cargo from the environment.
    pub fn from_env(root: Option<PathBuf>) -> Result<Self> {
        let root = root.unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."));
        let root = root.canonicalize().map_err(|source| BundleError::Io {
            action: "locating workspace root",
            path: root.clone(),
            source,
        })?;
        let target_dir = match std::env::var_os("CARGO_TARGET_DIR") {
            Some(dir) if !dir.is_empty() => {
                let dir = PathBuf::from(dir);
                if dir.is_absolute() {
                    dir
                } else {
                    root.join(dir)
                }
            }
            _ => root.join("target"),
        };
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| OsString::from("cargo"));
        Ok(Self {
            root,
            target_dir,
            cargo,
        })
    }

    /// `<target>/release`.
    pub fn release_dir(&self) -> PathBuf {
        self.target_dir.join("release")
    }

    /// The FMU crates under `fmu/`.
    pub fn fmu_crates(&self) -> Result<Vec<FmuCrate>> {
        discover_fmu_crates(&self.root)
    }

    /// `cargo build --release -p <p>...` in the workspace root (output inherited).
    pub fn build_release(&self, packages: &[String]) -> Result<()> {
        if packages.is_empty() {
            return Ok(());
        }
        let mut cmd = Command::new(&self.cargo);
        cmd.current_dir(&self.root).args(["build", "--release"]);
        for p in packages {
            cmd.args(["-p", p]);
        }
        cmd.env("CARGO_TARGET_DIR", &self.target_dir);
        let line = format!(
            "{} build --release -p {}",
            self.cargo.to_string_lossy(),
            packages.join(" -p ")
        );
        let status = cmd.status().map_err(|e| BundleError::Cargo {
            command: line.clone(),
            message: format!("cannot start: {e}"),
        })?;
        if status.success() {
            Ok(())
        } else {
            Err(BundleError::Cargo {
                command: line,
                message: format!("failed with {status}"),
            })
        }
    }
}

/// Packages to build for these FMUs: each FMU crate and every cdylib its
/// bundle.toml names, without duplicates, in first-seen order.
pub fn packages_to_build(crates: &[FmuCrate]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for c in crates {
        for p in std::iter::once(&c.package).chain(&c.config.resources.cdylibs) {
            if !out.contains(p) {
                out.push(p.clone());
            }
        }
    }
    out
}

/// Loads a built FMU library and returns the XML of `fmi2rs_model_description()`.
pub fn model_description_from_library(path: &Path) -> Result<String> {
    let lib_err = |message: String| BundleError::Library {
        path: path.to_path_buf(),
        message,
    };
    // SAFETY: loading runs the library's initialisers; it is a library this
    // workspace just built, which is what the bundler exists to package.
    let library = unsafe { libloading::Library::new(path) }
        .map_err(|e| lib_err(format!("cannot load: {e}")))?;
    // SAFETY: the symbol is declared by crates/fmi2 as
    // `extern "C" fn() -> *const c_char`, matching this type.
    let func =
        unsafe { library.get::<unsafe extern "C" fn() -> *const c_char>(DESCRIPTION_SYMBOL) }
            .map_err(|_| {
                lib_err(format!(
                    "does not export {DESCRIPTION_SYMBOL} (is it an FMU built on crates/fmi2?)"
                ))
            })?;
    // SAFETY: the function takes no arguments and returns a pointer to a
    // static NUL-terminated string (or NULL, checked below).
    let ptr = unsafe { func() };
    if ptr.is_null() {
        return Err(lib_err(format!("{DESCRIPTION_SYMBOL} returned NULL")));
    }
    // SAFETY: non-NULL, NUL-terminated, static for the library's lifetime;
    // it is copied before the library could be unloaded.
    let text = unsafe { CStr::from_ptr(ptr) }
        .to_str()
        .map_err(|e| lib_err(format!("{DESCRIPTION_SYMBOL} returned invalid UTF-8: {e}")))?
        .to_owned();
    // Rust cdylibs may register thread-local destructors; unloading them in
    // a running process is not always safe, so the handle is kept until exit.
    std::mem::forget(library);
    Ok(text)
}

/// What was written for one FMU.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BundleSummary {
    /// The .fmu file.
    pub path: PathBuf,
    /// Its size in bytes.
    pub size: u64,
    /// Number of model variables.
    pub variables: usize,
    /// The modelIdentifier.
    pub model_identifier: String,
    /// The archive entries.
    pub entries: Vec<String>,
}

/// Assembles `<out_dir>/<modelIdentifier>.fmu` for an already built crate.
pub fn bundle_fmu(
    ws: &Workspace,
    krate: &FmuCrate,
    platform: Platform,
    out_dir: &Path,
) -> Result<BundleSummary> {
    platform.ensure_implemented()?;
    let release = ws.release_dir();
    let lib = release.join(platform.cargo_library_file(&krate.lib_name));
    if !lib.is_file() {
        return Err(BundleError::MissingArtifact {
            what: format!("library of FMU crate {}", krate.package),
            path: lib,
        });
    }
    let xml = model_description_from_library(&lib)?;
    let md_err = |message: String| BundleError::ModelDescription {
        package: krate.package.clone(),
        message,
    };
    let md = ModelDescription::parse(&xml).map_err(|e| md_err(e.to_string()))?;
    let cs = md
        .co_simulation
        .as_ref()
        .ok_or_else(|| md_err("no <CoSimulation> element".to_owned()))?;
    if cs.model_identifier != krate.lib_name {
        return Err(md_err(format!(
            "CoSimulation modelIdentifier is '{}', expected '{}' (the crate's library name)",
            cs.model_identifier, krate.lib_name
        )));
    }
    let id = cs.model_identifier.clone();

    let mut archive = Archive::new();
    archive.add("modelDescription.xml", Source::Bytes(xml.into_bytes()))?;
    archive.add(&platform.fmu_binary_entry(&id), Source::File(lib))?;
    archive.add(
        "documentation/index.html",
        Source::Bytes(documentation_page(&md).into_bytes()),
    )?;
    let resources = krate.dir.join("resources");
    if resources.is_dir() {
        archive.add_dir("resources", &resources)?;
    }
    for extra in &krate.config.resources.extra {
        archive.add_path("resources", &ws.root.join(extra))?;
    }
    for package in &krate.config.resources.cdylibs {
        let file = platform.cargo_library_file(&lib_name_of(package));
        let path = release.join(&file);
        if !path.is_file() {
            return Err(BundleError::MissingArtifact {
                what: format!(
                    "cdylib {package} listed in {}/bundle.toml",
                    krate.dir.display()
                ),
                path,
            });
        }
        archive.add(&format!("resources/{file}"), Source::File(path))?;
    }

    let out = out_dir.join(format!("{id}.fmu"));
    archive.write(&out)?;
    let size = std::fs::metadata(&out)
        .map_err(|source| BundleError::Io {
            action: "reading metadata of",
            path: out.clone(),
            source,
        })?
        .len();
    Ok(BundleSummary {
        path: out,
        size,
        variables: md.model_variables.len(),
        model_identifier: id,
        entries: archive.names().into_iter().map(str::to_owned).collect(),
    })
}

/// Picks the named crates (all when `names` is empty), erroring on unknown names.
pub fn select<'a>(crates: &'a [FmuCrate], names: &[String]) -> Result<Vec<&'a FmuCrate>> {
    if names.is_empty() {
        return Ok(crates.iter().collect());
    }
    names
        .iter()
        .map(|n| {
            crates
                .iter()
                .find(|c| &c.package == n || &c.lib_name == n)
                .ok_or_else(|| BundleError::UnknownFmu {
                    name: n.clone(),
                    available: crates
                        .iter()
                        .map(|c| c.package.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{BundleConfig, ResourcesConfig};

    fn krate(name: &str, cdylibs: &[&str]) -> FmuCrate {
        FmuCrate {
            package: name.to_owned(),
            lib_name: lib_name_of(name),
            dir: PathBuf::from("fmu").join(name),
            config: BundleConfig {
                resources: ResourcesConfig {
                    extra: vec![],
                    cdylibs: cdylibs.iter().map(|s| (*s).to_owned()).collect(),
                },
            },
        }
    }

    #[test]
    fn build_list_has_fmus_and_cdylibs_once() {
        let crates = [
            krate("wheel_rig", &["plugin"]),
            krate("rover", &["plugin", "other"]),
        ];
        assert_eq!(
            packages_to_build(&crates),
            ["wheel_rig", "plugin", "rover", "other"]
        );
    }

    #[test]
    fn selection_by_name_and_unknown_names() {
        let crates = [krate("wheel_rig", &[]), krate("my-rover", &[])];
        assert_eq!(select(&crates, &[]).unwrap().len(), 2);
        let one = select(&crates, &["my_rover".to_owned()]).unwrap();
        assert_eq!(one[0].package, "my-rover");
        let err = select(&crates, &["tank".to_owned()])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("'tank'") && err.contains("wheel_rig, my-rover"),
            "{err}"
        );
    }

    #[test]
    fn workspace_defaults_to_this_repository() {
        let ws = Workspace::from_env(None).unwrap();
        assert!(ws.root.join("Cargo.toml").is_file());
        assert!(ws.root.join("tools/bundler/Cargo.toml").is_file());
        assert_eq!(ws.release_dir(), ws.target_dir.join("release"));
    }

    #[test]
    fn library_without_description_symbol_is_reported() {
        let err = model_description_from_library(Path::new("/nonexistent/libx.so")).unwrap_err();
        assert!(err.to_string().contains("/nonexistent/libx.so"), "{err}");
    }
}

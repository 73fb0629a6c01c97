//! Building the workspace's FMU crates and assembling the .fmu archives.

use std::ffi::{CStr, OsString, c_char};
use std::path::{Path, PathBuf};
use std::process::Command;

use fmu_runner::ModelDescription;

use crate::archive::{Archive, Source};
use crate::config::{FmuCrate, discover_fmu_crates, lib_name_of};
use crate::error::{BundleError, Result};
use crate::html::documentation_page;
use crate::pe::{MACHINE_X86_64, read_pe};
use crate::platform::Platform;

/// The exported function every FMU of this workspace provides (crates/fmi2):
/// `const char* fmi2rs_model_description(void)`.
pub const DESCRIPTION_SYMBOL: &str = "fmi2rs_model_description";

/// The 34 functions of the FMI 2.0 Co-Simulation API (standard §2.1 and
/// §4.2) that every FMU binary must export; checked on every platform.
pub const FMI2_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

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

    /// `<target>/release`: the host build.
    pub fn release_dir(&self) -> PathBuf {
        self.target_dir.join("release")
    }

    /// Where cargo puts release libraries for `platform`: `<target>/release`
    /// for the host, `<target>/<triple>/release` for a cross build.
    pub fn release_dir_for(&self, platform: Platform) -> PathBuf {
        if platform.is_host() {
            self.release_dir()
        } else {
            self.target_dir.join(platform.rust_target()).join("release")
        }
    }

    /// The FMU crates under `fmu/`.
    pub fn fmu_crates(&self) -> Result<Vec<FmuCrate>> {
        discover_fmu_crates(&self.root)
    }

    /// Errors with the install commands unless the Rust standard library
    /// for `platform`'s target is installed (cross builds only).
    pub fn check_cross_target(&self, platform: Platform) -> Result<()> {
        if platform.is_host() {
            return Ok(());
        }
        let triple = platform.rust_target();
        let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| OsString::from("rustc"));
        let hint = if platform == Platform::Win64 {
            " and the linker with `apt-get install gcc-mingw-w64-x86-64` (tools/env.sh \
             does both), or bundle linux64 only with --no-win64 (or FMU_BUNDLE_NO_WIN64=1)"
        } else {
            ""
        };
        let missing = |why: String| {
            Err(BundleError::Platform(format!(
                "cannot build {} binaries: {why}. Install the target with \
                 `rustup target add {triple}`{hint}",
                platform.binaries_dir()
            )))
        };
        let out = Command::new(&rustc)
            .current_dir(&self.root)
            .args(["--print", "target-libdir", "--target", triple])
            .output();
        match out {
            Ok(o) if o.status.success() => {
                let dir = PathBuf::from(String::from_utf8_lossy(&o.stdout).trim());
                if dir.is_dir() {
                    Ok(())
                } else {
                    missing(format!(
                        "the Rust target {triple} is not installed ({} does not exist)",
                        dir.display()
                    ))
                }
            }
            Ok(o) => missing(format!(
                "`rustc --print target-libdir --target {triple}` failed: {}",
                String::from_utf8_lossy(&o.stderr).trim()
            )),
            Err(e) => missing(format!("cannot run {}: {e}", rustc.to_string_lossy())),
        }
    }

    /// `cargo build --release [--target <triple>] -p <p>...` in the
    /// workspace root (output inherited); `--target` for a cross build.
    pub fn build_release(&self, platform: Platform, packages: &[String]) -> Result<()> {
        if packages.is_empty() {
            return Ok(());
        }
        self.check_cross_target(platform)?;
        let mut args = vec!["build".to_owned(), "--release".to_owned()];
        if !platform.is_host() {
            args.extend(["--target".to_owned(), platform.rust_target().to_owned()]);
        }
        for p in packages {
            args.extend(["-p".to_owned(), p.clone()]);
        }
        let line = format!("{} {}", self.cargo.to_string_lossy(), args.join(" "));
        let status = Command::new(&self.cargo)
            .current_dir(&self.root)
            .args(&args)
            .env("CARGO_TARGET_DIR", &self.target_dir)
            .status()
            .map_err(|e| BundleError::Cargo {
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

/// Loads a built FMU library of the host platform, checks that it exports
/// the 34 [`FMI2_FUNCTIONS`], and returns the XML of
/// `fmi2rs_model_description()`.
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
    let missing: Vec<&str> = FMI2_FUNCTIONS
        .iter()
        .copied()
        // SAFETY: only the symbol's presence is checked; it is never called
        // through this (deliberately opaque) pointer type.
        .filter(|name| unsafe { library.get::<*const ()>(name.as_bytes()) }.is_err())
        .collect();
    if !missing.is_empty() {
        return Err(lib_err(missing_exports_message(&missing)));
    }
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

fn missing_exports_message(missing: &[&str]) -> String {
    format!(
        "does not export {} of the {} FMI 2.0 functions: {}",
        missing.len(),
        FMI2_FUNCTIONS.len(),
        missing.join(", ")
    )
}

/// Reads a Windows DLL's headers (it cannot be loaded here) and checks that
/// it is a 64-bit x86-64 DLL exporting every name of `required`.
pub fn check_win64_library(path: &Path, required: &[&str]) -> Result<()> {
    let lib_err = |message: String| BundleError::Library {
        path: path.to_path_buf(),
        message,
    };
    let bytes = std::fs::read(path).map_err(|source| BundleError::Io {
        action: "reading",
        path: path.to_path_buf(),
        source,
    })?;
    let info = read_pe(&bytes).map_err(|e| lib_err(format!("not a valid win64 DLL: {e}")))?;
    if info.machine != MACHINE_X86_64 {
        return Err(lib_err(format!(
            "PE machine is {:#06x}, not x86-64 ({MACHINE_X86_64:#06x})",
            info.machine
        )));
    }
    if !info.is_dll {
        return Err(lib_err(
            "is a PE executable, not a DLL (IMAGE_FILE_DLL not set)".to_owned(),
        ));
    }
    let missing: Vec<&str> = required
        .iter()
        .copied()
        .filter(|name| !info.exports.iter().any(|e| e == name))
        .collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(lib_err(missing_exports_message(&missing)))
    }
}

/// Checks a built library of `platform` before it goes into an archive: a
/// win64 FMU DLL must export the [`FMI2_FUNCTIONS`] and
/// `fmi2rs_model_description`; a win64 resource DLL must be an x86-64 DLL.
/// (Host libraries are checked when they are loaded.)
fn check_library(platform: Platform, path: &Path, is_fmu: bool) -> Result<()> {
    if platform != Platform::Win64 {
        return Ok(());
    }
    let mut required: Vec<&str> = Vec::new();
    if is_fmu {
        required.extend(FMI2_FUNCTIONS);
        required.push(DESCRIPTION_SYMBOL);
    }
    check_win64_library(path, &required)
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

/// A built library that must exist, or the error naming what and where.
fn artifact(path: PathBuf, what: impl FnOnce() -> String) -> Result<PathBuf> {
    if path.is_file() {
        Ok(path)
    } else {
        Err(BundleError::MissingArtifact { what: what(), path })
    }
}

/// Assembles `<out_dir>/<modelIdentifier>.fmu` for an already built crate,
/// with `binaries/<platform>/` for each of `platforms` (which must include
/// the host platform: the model description is read from its library) and,
/// in `resources/`, each bundle.toml cdylib for each platform.
pub fn bundle_fmu(
    ws: &Workspace,
    krate: &FmuCrate,
    platforms: &[Platform],
    out_dir: &Path,
) -> Result<BundleSummary> {
    for p in platforms {
        p.ensure_implemented()?;
    }
    let host = platforms.iter().copied().find(|p| p.is_host()).ok_or_else(|| {
        BundleError::Platform(format!(
            "the platforms to bundle ({}) do not include the host's: the model description is read from the host library",
            platforms.iter().map(|p| p.binaries_dir()).collect::<Vec<_>>().join(", ")
        ))
    })?;
    let fmu_lib = |platform: Platform| {
        artifact(
            ws.release_dir_for(platform)
                .join(platform.cargo_library_file(&krate.lib_name)),
            || {
                format!(
                    "{} library of FMU crate {}",
                    platform.binaries_dir(),
                    krate.package
                )
            },
        )
    };
    let xml = model_description_from_library(&fmu_lib(host)?)?;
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
    for &platform in platforms {
        let lib = fmu_lib(platform)?;
        check_library(platform, &lib, true)?;
        archive.add(&platform.fmu_binary_entry(&id), Source::File(lib))?;
    }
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
        for &platform in platforms {
            let file = platform.cargo_library_file(&lib_name_of(package));
            let path = artifact(ws.release_dir_for(platform).join(&file), || {
                format!(
                    "{} cdylib {package} listed in {}/bundle.toml",
                    platform.binaries_dir(),
                    krate.dir.display()
                )
            })?;
            check_library(platform, &path, false)?;
            archive.add(&format!("resources/{file}"), Source::File(path))?;
        }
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
        assert_eq!(ws.release_dir_for(Platform::Linux64), ws.release_dir());
        assert_eq!(
            ws.release_dir_for(Platform::Win64),
            ws.target_dir.join("x86_64-pc-windows-gnu/release")
        );
    }

    #[test]
    fn library_without_description_symbol_is_reported() {
        let err = model_description_from_library(Path::new("/nonexistent/libx.so")).unwrap_err();
        assert!(err.to_string().contains("/nonexistent/libx.so"), "{err}");
        let err = check_win64_library(Path::new("/nonexistent/x.dll"), &[]).unwrap_err();
        assert!(err.to_string().contains("/nonexistent/x.dll"), "{err}");
    }

    #[test]
    fn the_fmi2_function_list_has_34_distinct_names() {
        let mut names = FMI2_FUNCTIONS.to_vec();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 34);
        assert!(names.iter().all(|n| n.starts_with("fmi2")));
    }

    #[test]
    fn a_missing_cross_target_names_the_install_commands() {
        let ws = Workspace::from_env(None).unwrap();
        assert!(ws.check_cross_target(Platform::Linux64).is_ok());
        // Darwin's standard library is never installed by tools/env.sh.
        let msg = ws
            .check_cross_target(Platform::Darwin64)
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("rustup target add x86_64-apple-darwin") && msg.contains("darwin64"),
            "{msg}"
        );
    }
}

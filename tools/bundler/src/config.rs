//! FMU crate discovery (`fmu/*/Cargo.toml`) and `bundle.toml`.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{BundleError, Result};

/// `fmu/<name>/bundle.toml`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BundleConfig {
    /// The `[resources]` table.
    #[serde(default)]
    pub resources: ResourcesConfig,
}

/// `[resources]` of bundle.toml.
#[derive(Debug, Clone, Default, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResourcesConfig {
    /// Files or directories (relative to the workspace root) copied into
    /// `resources/` under their own file name.
    #[serde(default)]
    pub extra: Vec<String>,
    /// Workspace cdylib packages built with `--release` whose library file is
    /// copied into `resources/`.
    #[serde(default)]
    pub cdylibs: Vec<String>,
}

impl BundleConfig {
    /// Parses bundle.toml text; `path` is for messages.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let config: Self = toml::from_str(text).map_err(|e| BundleError::Config {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        for extra in &config.resources.extra {
            let p = Path::new(extra);
            if extra.is_empty()
                || p.is_absolute()
                || p.components()
                    .any(|c| matches!(c, std::path::Component::ParentDir))
            {
                return Err(BundleError::Config {
                    path: path.to_path_buf(),
                    message: format!(
                        "[resources] extra entry '{extra}' must be a relative path inside the workspace"
                    ),
                });
            }
        }
        if let Some(bad) = config.resources.cdylibs.iter().find(|c| {
            c.is_empty()
                || !c
                    .chars()
                    .all(|ch| ch.is_ascii_alphanumeric() || ch == '-' || ch == '_')
        }) {
            return Err(BundleError::Config {
                path: path.to_path_buf(),
                message: format!("[resources] cdylibs entry '{bad}' is not a package name"),
            });
        }
        Ok(config)
    }

    /// Reads `<dir>/bundle.toml`, or the default when it does not exist.
    pub fn load(dir: &Path) -> Result<Self> {
        let path = dir.join("bundle.toml");
        match std::fs::read_to_string(&path) {
            Ok(text) => Self::parse(&text, &path),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Self::default()),
            Err(source) => Err(BundleError::Io {
                action: "reading",
                path,
                source,
            }),
        }
    }
}

/// One FMU crate of the workspace.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FmuCrate {
    /// The cargo package name (`-p` argument).
    pub package: String,
    /// The library name: `[lib] name`, else the package name with `-` → `_`.
    /// This is the FMU's modelIdentifier.
    pub lib_name: String,
    /// The crate directory `fmu/<name>`.
    pub dir: PathBuf,
    /// Its bundle.toml (default when absent).
    pub config: BundleConfig,
}

#[derive(Deserialize)]
struct Manifest {
    package: Option<ManifestPackage>,
    lib: Option<ManifestLib>,
}

#[derive(Deserialize)]
struct ManifestPackage {
    name: String,
}

#[derive(Deserialize)]
struct ManifestLib {
    name: Option<String>,
}

/// The library name cargo uses for a package (`-` replaced by `_`).
pub fn lib_name_of(package: &str) -> String {
    package.replace('-', "_")
}

impl FmuCrate {
    /// Reads `dir/Cargo.toml` and `dir/bundle.toml`.
    pub fn load(dir: &Path) -> Result<Self> {
        let manifest_path = dir.join("Cargo.toml");
        let text = std::fs::read_to_string(&manifest_path).map_err(|source| BundleError::Io {
            action: "reading",
            path: manifest_path.clone(),
            source,
        })?;
        let manifest: Manifest = toml::from_str(&text).map_err(|e| BundleError::Config {
            path: manifest_path.clone(),
            message: e.to_string(),
        })?;
        let package = manifest
            .package
            .ok_or_else(|| BundleError::Config {
                path: manifest_path.clone(),
                message: "no [package] table".to_owned(),
            })?
            .name;
        let lib_name = manifest
            .lib
            .and_then(|l| l.name)
            .unwrap_or_else(|| lib_name_of(&package));
        Ok(Self {
            package,
            lib_name,
            dir: dir.to_path_buf(),
            config: BundleConfig::load(dir)?,
        })
    }
}

/// Every `fmu/*/` directory with a Cargo.toml, sorted by package name.
pub fn discover_fmu_crates(workspace_root: &Path) -> Result<Vec<FmuCrate>> {
    let fmu_dir = workspace_root.join("fmu");
    let entries = std::fs::read_dir(&fmu_dir).map_err(|source| BundleError::Io {
        action: "listing",
        path: fmu_dir.clone(),
        source,
    })?;
    let mut crates = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|source| BundleError::Io {
            action: "listing",
            path: fmu_dir.clone(),
            source,
        })?;
        let dir = entry.path();
        if dir.join("Cargo.toml").is_file() {
            crates.push(FmuCrate::load(&dir)?);
        }
    }
    crates.sort_by(|a, b| a.package.cmp(&b.package));
    Ok(crates)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_resources_table() {
        let text = r#"
[resources]
extra = ["models/wheel_rig.toml", "models/soils"]
cdylibs = ["contact-plugin-example"]
"#;
        let c = BundleConfig::parse(text, Path::new("bundle.toml")).unwrap();
        assert_eq!(c.resources.extra, ["models/wheel_rig.toml", "models/soils"]);
        assert_eq!(c.resources.cdylibs, ["contact-plugin-example"]);
        assert_eq!(
            BundleConfig::parse("", Path::new("b")).unwrap(),
            BundleConfig::default()
        );
        let only = BundleConfig::parse("[resources]\ncdylibs = [\"x\"]\n", Path::new("b")).unwrap();
        assert!(only.resources.extra.is_empty());
    }

    #[test]
    fn rejects_typos_and_escaping_paths() {
        let p = Path::new("fmu/x/bundle.toml");
        let e = BundleConfig::parse("[resources]\nextras = []\n", p)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("fmu/x/bundle.toml") && e.contains("extras"),
            "{e}"
        );
        let e = BundleConfig::parse("[resource]\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("resource"), "{e}");
        let e = BundleConfig::parse("[resources]\nextra = [\"../secret\"]\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("'../secret'"), "{e}");
        assert!(BundleConfig::parse("[resources]\nextra = [\"/etc/passwd\"]\n", p).is_err());
        assert!(BundleConfig::parse("[resources]\ncdylibs = [\"a b\"]\n", p).is_err());
        assert!(BundleConfig::parse("[resources]\nextra = \"one\"\n", p).is_err());
    }

    #[test]
    fn discovers_fmu_crates_with_lib_names() {
        let root = tempfile::tempdir().unwrap();
        let mk = |name: &str, manifest: &str| {
            let d = root.path().join("fmu").join(name);
            std::fs::create_dir_all(&d).unwrap();
            if !manifest.is_empty() {
                std::fs::write(d.join("Cargo.toml"), manifest).unwrap();
            }
            d
        };
        mk("wheel_rig", "[package]\nname = \"wheel_rig\"\n");
        let d = mk("my-rover", "[package]\nname = \"my-rover\"\n");
        std::fs::write(d.join("bundle.toml"), "[resources]\ncdylibs = [\"p\"]\n").unwrap();
        mk(
            "custom",
            "[package]\nname = \"custom-pkg\"\n[lib]\nname = \"rover_x\"\n",
        );
        mk("no_manifest", "");
        let found = discover_fmu_crates(root.path()).unwrap();
        let names: Vec<_> = found
            .iter()
            .map(|c| (c.package.as_str(), c.lib_name.as_str()))
            .collect();
        assert_eq!(
            names,
            [
                ("custom-pkg", "rover_x"),
                ("my-rover", "my_rover"),
                ("wheel_rig", "wheel_rig")
            ]
        );
        assert_eq!(found[1].config.resources.cdylibs, ["p"]);
    }
}

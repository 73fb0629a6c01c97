//! An unpacked, loaded FMU.

use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::ffi::{self, Api, Instance, InstanceOptions};
use crate::model_description::{CoSimulation, ModelDescription, ScalarVariable};

/// The FMI platform directory under `binaries/` for the running host, or an
/// error naming the unsupported host.
pub fn host_platform() -> Result<&'static str> {
    if cfg!(all(target_os = "linux", target_pointer_width = "64")) {
        Ok("linux64")
    } else {
        Err(Error::Options(format!(
            "fmu-runner supports only linux64 hosts, this is {}-{}",
            std::env::consts::OS,
            std::env::consts::ARCH
        )))
    }
}

/// An FMU unpacked into a temporary directory with its shared library loaded.
///
/// The directory is deleted and the library unloaded when the `Fmu` is
/// dropped; instances borrow it, so they cannot outlive it.
pub struct Fmu {
    // Field order is drop order: unload the library, then delete the files.
    api: Api,
    md: ModelDescription,
    by_name: HashMap<String, usize>,
    path: PathBuf,
    resources: PathBuf,
    dir: tempfile::TempDir,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("path", &self.path)
            .field("model", &self.md.model_name)
            .field("dir", &self.dir.path())
            .finish_non_exhaustive()
    }
}

/// Reads and parses `modelDescription.xml` from an unpacked FMU directory.
pub fn read_model_description(dir: &Path) -> Result<ModelDescription> {
    let xml_path = dir.join("modelDescription.xml");
    let xml = std::fs::read_to_string(&xml_path).map_err(|source| Error::Io {
        action: "reading",
        path: xml_path.clone(),
        source,
    })?;
    ModelDescription::parse(&xml)
}

impl Fmu {
    /// Unzips `path` into a temporary directory, parses the model description
    /// and loads `binaries/linux64/<modelIdentifier>.so`.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let platform = host_platform()?;
        let file = File::open(path).map_err(|source| Error::Io {
            action: "opening",
            path: path.to_path_buf(),
            source,
        })?;
        let zip_err = |source| Error::Zip {
            path: path.to_path_buf(),
            source,
        };
        let mut archive = zip::ZipArchive::new(file).map_err(zip_err)?;
        let dir = tempfile::Builder::new()
            .prefix("fmu-runner-")
            .tempdir()
            .map_err(|source| Error::Io {
                action: "creating temporary directory for",
                path: path.to_path_buf(),
                source,
            })?;
        archive.extract(dir.path()).map_err(zip_err)?;
        let md = read_model_description(dir.path())?;
        let cs: &CoSimulation =
            md.co_simulation
                .as_ref()
                .ok_or_else(|| Error::NotCoSimulation {
                    model: md.model_name.clone(),
                })?;
        let lib = dir
            .path()
            .join("binaries")
            .join(platform)
            .join(format!("{}.so", cs.model_identifier));
        if !lib.is_file() {
            return Err(Error::MissingBinary { path: lib });
        }
        let api = Api::load(&lib)?;
        let resources = dir.path().join("resources");
        let by_name = md
            .model_variables
            .iter()
            .enumerate()
            .map(|(i, v)| (v.name.clone(), i))
            .collect();
        Ok(Self {
            api,
            md,
            by_name,
            path: path.to_path_buf(),
            resources,
            dir,
        })
    }

    pub(crate) fn api(&self) -> &Api {
        &self.api
    }

    /// The parsed model description.
    pub fn model_description(&self) -> &ModelDescription {
        &self.md
    }

    /// The variable of this name.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.by_name.get(name).map(|&i| &self.md.model_variables[i])
    }

    /// The variable with this name, or [`Error::UnknownVariable`] with up to
    /// three similar names of the model as suggestions.
    pub fn require_variable(&self, name: &str) -> Result<&ScalarVariable> {
        self.variable(name).ok_or_else(|| Error::UnknownVariable {
            name: name.to_owned(),
            suggestions: crate::names::similar_variables(&self.md, name),
        })
    }

    /// The .fmu file this was loaded from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary directory the FMU was unpacked into.
    pub fn directory(&self) -> &Path {
        self.dir.path()
    }

    /// The loaded shared library.
    pub fn library_path(&self) -> &Path {
        self.api.path()
    }

    /// `fmuResourceLocation`: the `file:///` URI of the unpacked `resources/`
    /// directory (whether or not the archive had one), with a trailing slash.
    pub fn resource_uri(&self) -> String {
        crate::uri::directory_uri(&self.resources)
    }

    /// `fmi2GetTypesPlatform()`, when exported.
    pub fn types_platform(&self) -> Option<String> {
        self.api.types_platform()
    }

    /// `fmi2GetVersion()`, when exported.
    pub fn version(&self) -> Option<String> {
        self.api.version()
    }

    /// Creates a Co-Simulation instance (fmi2Instantiate).
    pub fn instantiate(&self, name: &str, options: &InstanceOptions) -> Result<Instance<'_>> {
        ffi::Instance::new(self, name, options)
    }
}

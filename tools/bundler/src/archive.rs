//! The .fmu zip layout: entries with forward-slash names; shared libraries
//! stored, everything else written with deflate (FMI 2.0 §2.3 allows both
//! zip methods, "store" (0) and "deflate" (8)).
//!
//! Why the binaries are stored: every host unzips the FMU before loading it
//! (fmpy's `simulate_fmu` does it on every call), and inflating a 2 MB
//! shared library dominated that (issue 10: `fmpy.extract` of rover_mer
//! 2.4× faster with the `.so` files stored, measured side by side on the
//! loaded 2-core machine, README "simulate_fmu against the bare step
//! loop"). The archive grows by the libraries' compression gain (≈ 1 MB for
//! a rover), which matters less than the time each run pays.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use zip::CompressionMethod;
use zip::write::SimpleFileOptions;

use crate::error::{BundleError, Result};

/// Where an entry's bytes come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// In-memory content.
    Bytes(Vec<u8>),
    /// A file on disk.
    File(PathBuf),
}

/// The planned content of one archive, keyed by entry name (sorted).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Archive {
    entries: BTreeMap<String, Source>,
}

/// Checks an entry name: relative, forward slashes only, no `.`/`..`/empty parts.
pub fn validate_entry_name(name: &str) -> Result<()> {
    let bad = |message: &str| {
        Err(BundleError::Entry {
            name: name.to_owned(),
            message: message.to_owned(),
        })
    };
    if name.is_empty() {
        return bad("empty name");
    }
    if name.contains('\\') {
        return bad("contains a backslash: entry names use forward slashes");
    }
    if name.starts_with('/') {
        return bad("absolute name");
    }
    if name
        .split('/')
        .any(|p| p.is_empty() || p == "." || p == "..")
    {
        return bad("empty, '.' or '..' path component");
    }
    Ok(())
}

impl Archive {
    /// An empty archive.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds an entry; a name used twice is an error.
    pub fn add(&mut self, name: &str, source: Source) -> Result<()> {
        validate_entry_name(name)?;
        if self.entries.contains_key(name) {
            return Err(BundleError::Entry {
                name: name.to_owned(),
                message: "added twice (two resources with the same name?)".to_owned(),
            });
        }
        self.entries.insert(name.to_owned(), source);
        Ok(())
    }

    /// Adds a file, or a directory recursively, under `prefix/<file name>`.
    pub fn add_path(&mut self, prefix: &str, path: &Path) -> Result<()> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .ok_or_else(|| BundleError::Entry {
                name: path.display().to_string(),
                message: "has no file name".to_owned(),
            })?;
        let entry = format!("{prefix}/{name}");
        if path.is_dir() {
            self.add_dir(&entry, path)
        } else if path.is_file() {
            self.add(&entry, Source::File(path.to_path_buf()))
        } else {
            Err(BundleError::MissingArtifact {
                what: "resource".to_owned(),
                path: path.to_path_buf(),
            })
        }
    }

    /// Adds the contents of `dir` recursively under `prefix/`.
    pub fn add_dir(&mut self, prefix: &str, dir: &Path) -> Result<()> {
        let read = std::fs::read_dir(dir).map_err(|source| BundleError::Io {
            action: "listing",
            path: dir.to_path_buf(),
            source,
        })?;
        let mut children = Vec::new();
        for entry in read {
            let entry = entry.map_err(|source| BundleError::Io {
                action: "listing",
                path: dir.to_path_buf(),
                source,
            })?;
            children.push(entry.path());
        }
        children.sort();
        for child in children {
            self.add_path(prefix, &child)?;
        }
        Ok(())
    }

    /// The entry names in archive order.
    pub fn names(&self) -> Vec<&str> {
        self.entries.keys().map(String::as_str).collect()
    }

    /// Writes the archive to `path` (through a temporary file in the same
    /// directory, renamed at the end so a failed run leaves no partial .fmu).
    pub fn write(&self, path: &Path) -> Result<()> {
        let dir = path.parent().unwrap_or(Path::new("."));
        let io = |action: &'static str, p: &Path| {
            let p = p.to_path_buf();
            move |source| BundleError::Io {
                action,
                path: p,
                source,
            }
        };
        std::fs::create_dir_all(dir).map_err(io("creating directory", dir))?;
        let tmp = tempfile::NamedTempFile::new_in(dir)
            .map_err(io("creating a temporary file in", dir))?;
        let zip_err = |source| BundleError::Zip {
            path: path.to_path_buf(),
            source,
        };
        let mut zip = zip::ZipWriter::new(tmp.reopen().map_err(io("reopening", tmp.path()))?);
        for (name, source) in &self.entries {
            let mode = if name.starts_with("binaries/") || name.ends_with(".so") {
                0o755
            } else {
                0o644
            };
            let options = SimpleFileOptions::default()
                .compression_method(compression(name))
                .unix_permissions(mode);
            zip.start_file(name.as_str(), options).map_err(zip_err)?;
            match source {
                Source::Bytes(b) => zip.write_all(b).map_err(io("writing", path))?,
                Source::File(f) => {
                    let mut file = std::fs::File::open(f).map_err(io("reading", f))?;
                    std::io::copy(&mut file, &mut zip).map_err(io("reading", f))?;
                }
            }
        }
        zip.finish().map_err(zip_err)?;
        tmp.persist(path).map_err(|e| BundleError::Io {
            action: "renaming the finished archive to",
            path: path.to_path_buf(),
            source: e.error,
        })?;
        Ok(())
    }
}

/// How an entry is written: shared libraries (`binaries/…`, `*.so`,
/// `*.dll`, `*.dylib`) stored, so that unzipping them is a copy; the text
/// files (modelDescription.xml, documentation, terrain tables) deflated.
pub fn compression(name: &str) -> CompressionMethod {
    let library = name.starts_with("binaries/")
        || [".so", ".dll", ".dylib"].iter().any(|e| name.ends_with(e));
    if library {
        CompressionMethod::Stored
    } else {
        CompressionMethod::Deflated
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entry_names_are_relative_with_forward_slashes() {
        assert!(validate_entry_name("binaries/linux64/m.so").is_ok());
        for bad in ["", "/abs", "a\\b", "a//b", "a/../b", "./a", "a/"] {
            assert!(validate_entry_name(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn writes_fmu_layout_with_stored_libraries_deflated_text_and_recursive_resources() {
        let dir = tempfile::tempdir().unwrap();
        let res = dir.path().join("res");
        std::fs::create_dir_all(res.join("soils/dry")).unwrap();
        std::fs::write(res.join("a.txt"), "A").unwrap();
        std::fs::write(res.join("soils/dry/sand.toml"), "phi = 30").unwrap();
        let so = dir.path().join("libm.so");
        std::fs::write(&so, vec![7u8; 4096]).unwrap();

        let mut a = Archive::new();
        a.add("modelDescription.xml", Source::Bytes(b"<x/>".to_vec()))
            .unwrap();
        a.add("binaries/linux64/m.so", Source::File(so.clone()))
            .unwrap();
        a.add(
            "documentation/index.html",
            Source::Bytes(b"<html></html>".to_vec()),
        )
        .unwrap();
        a.add_dir("resources", &res).unwrap();
        a.add_path("resources", &so).unwrap();
        let err = a.add_path("resources", &so).unwrap_err().to_string();
        assert!(
            err.contains("resources/libm.so") && err.contains("twice"),
            "{err}"
        );
        assert!(a.add_path("resources", &dir.path().join("absent")).is_err());

        let out = dir.path().join("out/m.fmu");
        a.write(&out).unwrap();
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&out).unwrap()).unwrap();
        let mut names: Vec<String> = zip.file_names().map(|n| n.unwrap().into_owned()).collect();
        names.sort();
        assert_eq!(
            names,
            [
                "binaries/linux64/m.so",
                "documentation/index.html",
                "modelDescription.xml",
                "resources/a.txt",
                "resources/libm.so",
                "resources/soils/dry/sand.toml",
            ]
        );
        for i in 0..zip.len() {
            let f = zip.by_index(i).unwrap();
            let name = f.name().unwrap().into_owned();
            assert!(!name.contains('\\'));
            let expected = if name.ends_with(".so") {
                CompressionMethod::Stored
            } else {
                CompressionMethod::Deflated
            };
            assert_eq!(f.compression(), expected, "{name}");
        }
        let mut s = String::new();
        std::io::Read::read_to_string(
            &mut zip.by_name("resources/soils/dry/sand.toml").unwrap(),
            &mut s,
        )
        .unwrap();
        assert_eq!(s, "phi = 30");
        let so_entry = zip.by_name("binaries/linux64/m.so").unwrap();
        assert_eq!(so_entry.size(), 4096);
        assert_eq!(so_entry.unix_mode().map(|m| m & 0o777), Some(0o755));
    }
}

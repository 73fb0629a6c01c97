//! The bundler's error type.

use std::path::PathBuf;

/// Everything that can go wrong while bundling an FMU.
#[derive(Debug, thiserror::Error)]
pub enum BundleError {
    /// A file or directory could not be read or written.
    #[error("{action} {path}: {source}")]
    Io {
        /// What was being done.
        action: &'static str,
        /// The file concerned.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A Cargo.toml or bundle.toml is malformed.
    #[error("{path}: {message}")]
    Config {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The bundler does not (yet) support this platform.
    #[error("{0}")]
    Platform(String),
    /// cargo failed or could not be started.
    #[error("{command}: {message}")]
    Cargo {
        /// The command line.
        command: String,
        /// What happened.
        message: String,
    },
    /// A built library is missing.
    #[error("{what} not found at {path} (was it built with --release?)")]
    MissingArtifact {
        /// What was expected.
        what: String,
        /// Where.
        path: PathBuf,
    },
    /// The library could not be loaded or lacks fmi2rs_model_description.
    #[error("{path}: {message}")]
    Library {
        /// The shared library.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The generated model description is invalid or inconsistent.
    #[error("model description of {package}: {message}")]
    ModelDescription {
        /// The FMU crate.
        package: String,
        /// What is wrong.
        message: String,
    },
    /// An archive entry is invalid or duplicated.
    #[error("archive entry '{name}': {message}")]
    Entry {
        /// The entry name.
        name: String,
        /// What is wrong.
        message: String,
    },
    /// The zip archive could not be written.
    #[error("writing {path}: {source}")]
    Zip {
        /// The archive.
        path: PathBuf,
        /// The zip error.
        source: zip::result::ZipError,
    },
    /// No FMU crate of that name.
    #[error("no FMU crate named '{name}' under fmu/ (found: {available})")]
    UnknownFmu {
        /// The requested name.
        name: String,
        /// The discovered names.
        available: String,
    },
}

/// Result alias for the bundler.
pub type Result<T, E = BundleError> = std::result::Result<T, E>;

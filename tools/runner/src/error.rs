//! The runner's error type.

use std::path::PathBuf;

use crate::ffi::Status;

/// Everything that can go wrong while importing or simulating an FMU.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{action} {path}: {source}")]
    Io {
        /// What was being done ("reading", "writing", "creating directory").
        action: &'static str,
        /// The file concerned.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The .fmu archive could not be unpacked.
    #[error("unpacking FMU archive {path}: {source}")]
    Zip {
        /// The archive.
        path: PathBuf,
        /// The underlying zip error.
        source: zip::result::ZipError,
    },
    /// modelDescription.xml is malformed or violates the FMI 2.0 schema.
    #[error("modelDescription.xml: {message} (at byte {position})")]
    ModelDescription {
        /// What is wrong.
        message: String,
        /// Byte offset into the XML text.
        position: u64,
    },
    /// The FMU does not support Co-Simulation.
    #[error("FMU '{model}' has no <CoSimulation> element: only FMI 2.0 Co-Simulation is supported")]
    NotCoSimulation {
        /// The modelName.
        model: String,
    },
    /// The FMU carries no binary for this platform.
    #[error("FMU has no binary for this platform: {path} does not exist")]
    MissingBinary {
        /// The expected path of the shared library.
        path: PathBuf,
    },
    /// The shared library could not be loaded.
    #[error("loading shared library {path}: {source}")]
    LoadLibrary {
        /// The shared library.
        path: PathBuf,
        /// The loader's error.
        source: libloading::Error,
    },
    /// A required fmi2 function is not exported by the shared library.
    #[error("shared library {path} does not export the required function {symbol}")]
    MissingSymbol {
        /// The missing function name.
        symbol: String,
        /// The shared library.
        path: PathBuf,
    },
    /// An optional fmi2 function the caller asked for is not exported.
    #[error("FMU does not export {symbol}, needed for {purpose}")]
    Unsupported {
        /// The missing function name.
        symbol: &'static str,
        /// What the caller wanted to do.
        purpose: &'static str,
    },
    /// fmi2Instantiate returned NULL.
    #[error("fmi2Instantiate returned NULL for instance '{instance}' of model '{model}'")]
    InstantiateFailed {
        /// The instance name.
        instance: String,
        /// The modelName.
        model: String,
    },
    /// An fmi2 function returned fmi2Error, fmi2Fatal or fmi2Pending.
    #[error("{function} returned {status}")]
    Status {
        /// The fmi2 function.
        function: &'static str,
        /// The status it returned.
        status: Status,
    },
    /// An fmi2 function returned fmi2Discard.
    #[error("{function} returned fmi2Discard")]
    Discard {
        /// The fmi2 function.
        function: &'static str,
    },
    /// No variable of that name exists.
    #[error(
        "model has no variable named '{name}'{}",
        crate::names::did_you_mean(suggestions)
    )]
    UnknownVariable {
        /// The name asked for.
        name: String,
        /// Up to three similar variable names of the model ("did you mean").
        suggestions: Vec<String>,
    },
    /// A value does not fit the variable's type.
    #[error("variable '{name}': invalid value '{value}': {reason}")]
    InvalidValue {
        /// The variable.
        name: String,
        /// The offending text or value.
        value: String,
        /// Why it was rejected.
        reason: String,
    },
    /// An input table is malformed or names unknown variables.
    #[error("input table {source_name}: {message}")]
    Input {
        /// File name or "<inline>".
        source_name: String,
        /// What is wrong.
        message: String,
    },
    /// The simulation options are inconsistent.
    #[error("invalid simulation options: {0}")]
    Options(String),
    /// A CSV file could not be written.
    #[error("writing CSV {path}: {source}")]
    Csv {
        /// The file.
        path: PathBuf,
        /// The CSV error.
        source: csv::Error,
    },
    /// A state handle does not belong to this instance.
    #[error("FMU state handle does not belong to instance '{instance}' or was already freed")]
    ForeignState {
        /// The instance name.
        instance: String,
    },
}

/// Result alias for this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

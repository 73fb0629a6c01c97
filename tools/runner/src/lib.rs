//! Importer for any FMI 2.0 Co-Simulation FMU on linux64.
//!
//! [`Fmu::from_file`] unzips an `.fmu` into a temporary directory, parses its
//! `modelDescription.xml` ([`model_description`]) and loads
//! `binaries/linux64/<modelIdentifier>.so`. [`Fmu::instantiate`] gives a safe
//! [`Instance`] (set/get by value reference or name, stepping, FMU state);
//! [`simulate`] runs a whole experiment with start values, an input table and
//! a step schedule, and returns a [`SimulationResult`] that can be written as
//! CSV. All FFI code lives in the [`ffi`] module.

pub mod csv_out;
pub mod error;
pub mod ffi;
pub mod fmu;
pub mod grid;
pub mod input;
pub mod model_description;
pub mod names;
pub mod schedule;
pub mod simulate;
pub mod uri;
pub mod value;

pub use error::{Error, Result};
pub use ffi::{FmuState, Instance, InstanceOptions, LogMessage, LogSink, Status, stderr_sink};
pub use fmu::{Fmu, host_platform, read_model_description};
pub use input::{InputTable, Interpolation};
pub use model_description::ModelDescription;
pub use schedule::StepSchedule;
pub use simulate::{
    Progress, ProgressFn, SimulationOptions, SimulationResult, StopReason, simulate,
    simulate_partial, simulate_partial_csv,
};
pub use value::{Value, parse_value};

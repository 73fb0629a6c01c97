//! Bundles the workspace's FMU crates into FMI 2.0 Co-Simulation `.fmu` files.
//!
//! For each `fmu/<name>/` crate: `cargo build --release`, load
//! `lib<name>.so`, read the XML returned by `fmi2rs_model_description()`,
//! check its modelIdentifier, and zip modelDescription.xml,
//! `binaries/linux64/<id>.so`, a generated `documentation/index.html` and the
//! resources (the crate's `resources/` directory plus what `bundle.toml`
//! lists) into `target/fmu/<id>.fmu`.

pub mod archive;
pub mod bundle;
pub mod config;
pub mod error;
pub mod html;
pub mod platform;

pub use bundle::{
    BundleSummary, Workspace, bundle_fmu, model_description_from_library, packages_to_build, select,
};
pub use config::{BundleConfig, FmuCrate, ResourcesConfig, discover_fmu_crates};
pub use error::{BundleError, Result};
pub use platform::Platform;

//! Bundles the workspace's FMU crates into FMI 2.0 Co-Simulation `.fmu` files.
//!
//! For each `fmu/<name>/` crate: `cargo build --release` for the host
//! (linux64) and, cross-compiled with mingw-w64, for
//! `x86_64-pc-windows-gnu` (win64); load `lib<name>.so`, check its 34 FMI
//! 2.0 exports, read the XML returned by `fmi2rs_model_description()`,
//! check its modelIdentifier, check the exports of `<name>.dll` from its PE
//! export table, and zip modelDescription.xml, `binaries/linux64/<id>.so`,
//! `binaries/win64/<id>.dll`, a generated `documentation/index.html` and
//! the resources (the crate's `resources/` directory plus what `bundle.toml`
//! lists, cdylibs for both platforms) into `target/fmu/<id>.fmu`.

pub mod archive;
pub mod bundle;
pub mod config;
pub mod error;
pub mod html;
pub mod pe;
pub mod platform;

pub use bundle::{
    BundleSummary, FMI2_FUNCTIONS, Workspace, bundle_fmu, check_win64_library,
    model_description_from_library, packages_to_build, select,
};
pub use config::{BundleConfig, FmuCrate, ResourcesConfig, discover_fmu_crates};
pub use error::{BundleError, Result};
pub use platform::Platform;

//! Third-party contact models as shared libraries: a versioned C ABI and its
//! loader.
//!
//! # The ABI
//! The contract is written down, with the frames, units, signs, threading
//! and error rules, in the C header `include/rover_contact.h` (also
//! available as [`HEADER`]). A plugin exports five C functions:
//!
//! | symbol | job |
//! |---|---|
//! | `rover_contact_abi_version` | returns [`ABI_VERSION`] (checked first) |
//! | `rover_contact_name` | short model name for messages |
//! | `rover_contact_create` | builds an instance from `double` parameters |
//! | `rover_contact_evaluate` | `rc_input` → `rc_output`, 0 = ok |
//! | `rover_contact_destroy` | frees the instance |
//!
//! `rc_input` mirrors [`contact::ContactInput`], with the [`contact::Support`]
//! enum flattened to `support_mode` (0 = penetration, 1 = load) plus
//! `depth`, `rate` and `load` fields; `rc_output` mirrors
//! [`contact::ContactOutput`] field by field.
//!
//! # The loader
//! [`PluginContact::load`] opens a library, checks its ABI version, resolves
//! the symbols and creates one instance; [`PluginContact`] implements
//! [`contact::ContactModel`], so a vehicle drives on a plugin like on any
//! built-in law. Every answer is checked: a non-zero status becomes
//! [`contact::ContactError::Plugin`] with the plugin's message, non-finite
//! values [`contact::ContactError::NonFinite`], a negative normal force or
//! sinkage [`contact::ContactError::Plugin`]. Dropping the model destroys the
//! instance, then unloads the library.
//!
//! All `unsafe` code lives in the private `ffi` module, which states the
//! invariants it relies on.
#![deny(unsafe_op_in_unsafe_fn)]

use std::path::{Path, PathBuf};

use contact::{ContactError, ContactInput, ContactModel, ContactOutput, Support};

mod ffi;

/// The ABI version this loader implements (`ROVER_CONTACT_ABI_VERSION`).
pub const ABI_VERSION: u32 = 1;

/// `support_mode` value for [`Support::Penetration`].
pub const SUPPORT_PENETRATION: i32 = 0;
/// `support_mode` value for [`Support::Load`].
pub const SUPPORT_LOAD: i32 = 1;

/// The names of the symbols every plugin exports.
pub const SYMBOLS: [&str; 5] = [
    "rover_contact_abi_version",
    "rover_contact_name",
    "rover_contact_create",
    "rover_contact_evaluate",
    "rover_contact_destroy",
];

/// The C header defining the ABI (`include/rover_contact.h`), for tools that
/// ship it alongside an FMU or a plugin SDK.
pub const HEADER: &str = include_str!("../include/rover_contact.h");

/// Why a plugin could not be loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PluginError {
    /// No file at the path.
    #[error("contact plugin '{}' not found (no such file)", path.display())]
    NotFound {
        /// The path given.
        path: PathBuf,
    },
    /// The file exists but the dynamic loader refused it.
    #[error("'{}' is not a loadable shared library: {reason}", path.display())]
    NotALibrary {
        /// The path given.
        path: PathBuf,
        /// The dynamic loader's message.
        reason: String,
    },
    /// A required symbol is not exported.
    #[error("contact plugin '{}' does not export the symbol '{symbol}' ({reason})", path.display())]
    MissingSymbol {
        /// The path given.
        path: PathBuf,
        /// The missing symbol.
        symbol: &'static str,
        /// The dynamic loader's message.
        reason: String,
    },
    /// The plugin was built for another ABI version.
    #[error(
        "contact plugin '{}' implements ABI version {found}, this host expects version {expected}",
        path.display()
    )]
    VersionMismatch {
        /// The path given.
        path: PathBuf,
        /// What `rover_contact_abi_version` returned.
        found: u32,
        /// [`ABI_VERSION`].
        expected: u32,
    },
    /// `rover_contact_name` returned NULL or text that is not UTF-8.
    #[error("contact plugin '{}': rover_contact_name returned NULL or non-UTF-8 text", path.display())]
    InvalidName {
        /// The path given.
        path: PathBuf,
    },
    /// `rover_contact_create` returned NULL.
    #[error("contact plugin '{model}' ('{}') refused its parameters: {message}", path.display())]
    CreateFailed {
        /// The path given.
        path: PathBuf,
        /// The plugin's name.
        model: String,
        /// The plugin's message.
        message: String,
    },
}

/// A contact model implemented by a shared library (see the crate docs).
pub struct PluginContact {
    name: String,
    path: PathBuf,
    instance: ffi::Instance,
}

impl std::fmt::Debug for PluginContact {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PluginContact")
            .field("name", &self.name)
            .field("path", &self.path)
            .finish_non_exhaustive()
    }
}

impl PluginContact {
    /// Loads the plugin at `path` and creates one model instance from
    /// `params` (their meaning is defined by the plugin).
    ///
    /// The library's initialisers run during loading: only load plugins
    /// you trust, as you would any native code.
    pub fn load(path: &Path, params: &[f64]) -> Result<PluginContact, PluginError> {
        let owned = || path.to_path_buf();
        if !path.is_file() {
            return Err(PluginError::NotFound { path: owned() });
        }
        let opened = ffi::open(path, ABI_VERSION).map_err(|failure| match failure {
            ffi::LoadFailure::NotALibrary(reason) => PluginError::NotALibrary {
                path: owned(),
                reason,
            },
            ffi::LoadFailure::MissingSymbol(symbol, reason) => PluginError::MissingSymbol {
                path: owned(),
                symbol,
                reason,
            },
            ffi::LoadFailure::Version(found) => PluginError::VersionMismatch {
                path: owned(),
                found,
                expected: ABI_VERSION,
            },
            ffi::LoadFailure::BadName => PluginError::InvalidName { path: owned() },
        })?;
        let name = opened.name().to_owned();
        let instance = opened
            .create(params)
            .map_err(|message| PluginError::CreateFailed {
                path: owned(),
                model: name.clone(),
                message,
            })?;
        Ok(PluginContact {
            name,
            path: owned(),
            instance,
        })
    }

    /// The file the plugin was loaded from.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

fn to_ffi(input: &ContactInput) -> ffi::RcInput {
    let (support_mode, depth, rate, load) = match input.support {
        Support::Penetration { depth, rate } => (SUPPORT_PENETRATION, depth, rate, 0.0),
        Support::Load(load) => (SUPPORT_LOAD, 0.0, 0.0, load),
    };
    ffi::RcInput {
        radius: input.radius,
        width: input.width,
        omega: input.omega,
        v_x: input.v_x,
        v_y: input.v_y,
        support_mode,
        reserved: 0,
        depth,
        rate,
        load,
    }
}

impl ContactModel for PluginContact {
    fn name(&self) -> &str {
        &self.name
    }

    fn evaluate(&self, input: &ContactInput) -> Result<ContactOutput, ContactError> {
        // The header promises plugins finite, positive-geometry input.
        input.validate()?;
        let raw = self
            .instance
            .evaluate(&to_ffi(input))
            .map_err(|(status, message)| ContactError::Plugin {
                model: self.name.clone(),
                message: format!("rover_contact_evaluate returned {status}: {message}"),
            })?;
        let out = ContactOutput {
            normal_force: raw.normal_force,
            longitudinal_force: raw.longitudinal_force,
            lateral_force: raw.lateral_force,
            resistance_torque: raw.resistance_torque,
            sinkage: raw.sinkage,
            entry_angle: raw.entry_angle,
            exit_angle: raw.exit_angle,
        }
        .check_finite(&self.name)?;
        for (quantity, value) in [("normal_force", out.normal_force), ("sinkage", out.sinkage)] {
            if value < 0.0 {
                return Err(ContactError::Plugin {
                    model: self.name.clone(),
                    message: format!("returned a negative {quantity} ({value}); it must be >= 0"),
                });
            }
        }
        Ok(out)
    }
}

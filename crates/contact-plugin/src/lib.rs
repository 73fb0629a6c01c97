//! Third-party contact models as shared libraries: a versioned C ABI and its
//! loader.
//!
//! # The ABI (version 2)
//! The contract is written down, with the frames, units, signs, the torque
//! rule and the energy argument behind it, the parameter declarations,
//! threading and error rules, in the C header `include/rover_contact.h`
//! (also available as [`HEADER`]). A plugin exports seven C functions:
//!
//! | symbol | job |
//! |---|---|
//! | `rover_contact_abi_version` | returns [`ABI_VERSION`] (checked first) |
//! | `rover_contact_name` | short model name for messages |
//! | `rover_contact_parameter_count` | how many parameters it takes (≤ [`MAX_PARAMETERS`]) |
//! | `rover_contact_parameter_info` | name, unit, description, default, range of one |
//! | `rover_contact_create` | builds an instance from exactly the declared parameters |
//! | `rover_contact_evaluate` | `rc_input` → `rc_output`, 0 = ok |
//! | `rover_contact_destroy` | frees the instance |
//!
//! `rc_input` mirrors [`contact::ContactInput`], with the [`contact::Support`]
//! enum flattened to `support_mode` (0 = penetration, 1 = load) plus
//! `depth`, `rate` and `load` fields; `rc_output` mirrors
//! [`contact::ContactOutput`] field by field.
//!
//! # The loader
//! [`PluginLibrary::open`] opens a library, checks its ABI version, resolves
//! the symbols and reads (and checks) the parameter declarations;
//! [`PluginLibrary::instantiate`] checks the values against them and
//! creates one instance, a [`PluginContact`], which implements
//! [`contact::ContactModel`], so a vehicle drives on a plugin like on any
//! built-in law. [`PluginContact::load`] does both. Every answer is checked:
//! a non-zero status, a non-finite value, a negative normal force or
//! sinkage becomes [`contact::ContactError::Plugin`] naming the plugin and
//! the field (the FMUs answer it with fmi2Error). Dropping the model
//! destroys the instance, then unloads the library.
//!
//! [`resolve_library`] turns a platform-neutral library name
//! (`"contact_plugin_example"`) into this platform's file name.
//!
//! All `unsafe` code lives in the private `ffi` module, which states the
//! invariants it relies on.
#![deny(unsafe_op_in_unsafe_fn)]

use std::path::{Path, PathBuf};

use contact::{ContactError, ContactInput, ContactModel, ContactOutput, Support};

mod ffi;

/// The ABI version this loader implements (`ROVER_CONTACT_ABI_VERSION`).
pub const ABI_VERSION: u32 = 2;

/// The most parameters a plugin may declare (`RC_MAX_PARAMETERS`).
pub const MAX_PARAMETERS: u32 = 8;

/// `support_mode` value for [`Support::Penetration`].
pub const SUPPORT_PENETRATION: i32 = 0;
/// `support_mode` value for [`Support::Load`].
pub const SUPPORT_LOAD: i32 = 1;

/// The names of the symbols every plugin exports.
pub const SYMBOLS: [&str; 7] = [
    "rover_contact_abi_version",
    "rover_contact_name",
    "rover_contact_parameter_count",
    "rover_contact_parameter_info",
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
        "contact plugin '{}' implements ABI version {found}, this host expects version {expected}{}",
        path.display(),
        if *found == 1 { " (version 1 plugins do not declare their parameters: rebuild against rover_contact.h version 2, which adds rover_contact_parameter_count and rover_contact_parameter_info)" } else { "" }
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
    /// A parameter declaration is unusable (see the header, section 4).
    #[error("contact plugin '{}': {}{reason}", path.display(), index.map(|i| format!("parameter declaration {i}: ")).unwrap_or_default())]
    BadDeclaration {
        /// The path given.
        path: PathBuf,
        /// The index of the declaration (none: the count itself).
        index: Option<u32>,
        /// What is wrong with it.
        reason: String,
    },
    /// The values handed to [`PluginLibrary::instantiate`] do not match the
    /// declarations (count, or a value outside its declared range).
    #[error("contact plugin '{model}' ('{}'): {message}", path.display())]
    BadParameters {
        /// The path given.
        path: PathBuf,
        /// The plugin's name.
        model: String,
        /// Which values and why, naming each parameter.
        message: String,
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

/// One parameter as a plugin declares it (header section 4).
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterInfo {
    /// Identifier, e.g. `normal_stiffness`.
    pub name: String,
    /// Unit (FMI unit text; `1` for dimensionless).
    pub unit: String,
    /// One sentence.
    pub description: String,
    /// The value the plugin suggests; finite and within `[min, max]`.
    pub default: f64,
    /// Inclusive lower bound (`-inf`: none).
    pub min: f64,
    /// Inclusive upper bound (`inf`: none).
    pub max: f64,
}

impl ParameterInfo {
    /// Whether `value` is finite and within `[min, max]`.
    pub fn accepts(&self, value: f64) -> bool {
        value.is_finite() && self.min <= value && value <= self.max
    }

    /// `[min, max]` as text (`-inf`/`inf` for a missing bound).
    pub fn range(&self) -> String {
        format!("[{}, {}]", self.min, self.max)
    }

    /// `name [unit]`.
    pub fn label(&self) -> String {
        format!("{} [{}]", self.name, self.unit)
    }

    /// Why `value` is refused: `None` when [`ParameterInfo::accepts`] it.
    /// The text names the parameter, its value, the range and the default.
    pub fn refusal(&self, value: f64) -> Option<String> {
        (!self.accepts(value)).then(|| {
            format!(
                "{} = {value} is outside the declared range {} (the plugin's default is {})",
                self.label(),
                self.range(),
                self.default
            )
        })
    }

    fn check_declaration(&self) -> Result<(), String> {
        let identifier = !self.name.is_empty()
            && self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !identifier {
            return Err(format!(
                "name '{}' is not an identifier (ASCII letters, digits, '_')",
                self.name
            ));
        }
        if self.min.is_nan() || self.max.is_nan() || self.min > self.max {
            return Err(format!(
                "'{}' has the range {}: min and max must be numbers with min <= max",
                self.name,
                self.range()
            ));
        }
        if !self.accepts(self.default) {
            return Err(format!(
                "'{}' has the default {}, which is not finite or outside its range {}",
                self.name,
                self.default,
                self.range()
            ));
        }
        Ok(())
    }
}

/// An opened plugin library: version checked, symbols resolved, parameter
/// declarations read and checked; not yet instantiated.
pub struct PluginLibrary {
    name: String,
    path: PathBuf,
    parameters: Vec<ParameterInfo>,
    opened: ffi::Opened,
}

impl std::fmt::Debug for PluginLibrary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PluginLibrary")
            .field("name", &self.name)
            .field("path", &self.path)
            .field("parameters", &self.parameters)
            .finish_non_exhaustive()
    }
}

impl PluginLibrary {
    /// Opens the plugin at `path` and reads its declarations.
    ///
    /// The library's initialisers run during loading: only load plugins
    /// you trust, as you would any native code.
    pub fn open(path: &Path) -> Result<PluginLibrary, PluginError> {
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
            ffi::LoadFailure::BadDeclaration(index, reason) => PluginError::BadDeclaration {
                path: owned(),
                index,
                reason,
            },
        })?;
        let parameters: Vec<ParameterInfo> = opened
            .declarations()
            .iter()
            .map(|d| ParameterInfo {
                name: d.name.clone(),
                unit: d.unit.clone(),
                description: d.description.clone(),
                default: d.default_value,
                min: d.min,
                max: d.max,
            })
            .collect();
        for (i, p) in parameters.iter().enumerate() {
            let bad = |reason| PluginError::BadDeclaration {
                path: owned(),
                index: Some(i as u32),
                reason,
            };
            p.check_declaration().map_err(bad)?;
            if parameters[..i].iter().any(|q| q.name == p.name) {
                return Err(bad(format!("the name '{}' is declared twice", p.name)));
            }
        }
        Ok(PluginLibrary {
            name: opened.name().to_owned(),
            path: owned(),
            parameters,
            opened,
        })
    }

    /// The plugin's self-reported name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The file it was opened from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The declared parameters, in order.
    pub fn parameters(&self) -> &[ParameterInfo] {
        &self.parameters
    }

    /// The declared defaults, in order.
    pub fn defaults(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.default).collect()
    }

    /// Creates the model instance from exactly the declared parameters,
    /// each within its declared range (all refusals in one message).
    pub fn instantiate(self, values: &[f64]) -> Result<PluginContact, PluginError> {
        let bad = |message| PluginError::BadParameters {
            path: self.path.clone(),
            model: self.name.clone(),
            message,
        };
        if values.len() != self.parameters.len() {
            return Err(bad(format!(
                "it declares {} parameters ({}), {} were given",
                self.parameters.len(),
                self.parameters
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                values.len()
            )));
        }
        let refusals: Vec<String> = self
            .parameters
            .iter()
            .zip(values)
            .enumerate()
            .filter_map(|(i, (p, &v))| p.refusal(v).map(|why| format!("parameter {i}, {why}")))
            .collect();
        if !refusals.is_empty() {
            return Err(bad(refusals.join("; ")));
        }
        let PluginLibrary {
            name, path, opened, ..
        } = self;
        let instance = opened
            .create(values)
            .map_err(|message| PluginError::CreateFailed {
                path: path.clone(),
                model: name.clone(),
                message,
            })?;
        Ok(PluginContact {
            name,
            path,
            instance,
        })
    }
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
    /// Opens the plugin at `path` and creates one model instance from
    /// `params`: exactly the declared parameters, in order
    /// ([`PluginLibrary::open`] then [`PluginLibrary::instantiate`]).
    pub fn load(path: &Path, params: &[f64]) -> Result<PluginContact, PluginError> {
        PluginLibrary::open(path)?.instantiate(params)
    }

    /// The file the plugin was loaded from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn fault(&self, message: String) -> ContactError {
        ContactError::Plugin {
            model: self.name.clone(),
            message,
        }
    }
}

/// The file a `contact.plugin.path`-style setting names, resolved against
/// `dir` (an FMU's `resources/`) when it is relative.
///
/// A bare name — no `/`, `\` or `.` — is a platform-neutral library name:
/// `"my_model"` becomes `libmy_model.so` on Linux, `my_model.dll` on
/// Windows, `libmy_model.dylib` on macOS. Anything else is a file name or
/// path used as given. An empty setting stays empty.
pub fn resolve_library(setting: &str, dir: Option<&Path>) -> PathBuf {
    if setting.is_empty() {
        return PathBuf::new();
    }
    let bare = !setting.contains(['/', '\\', '.']);
    let file = if bare {
        PathBuf::from(library_file_name(setting))
    } else {
        PathBuf::from(setting)
    };
    match dir {
        Some(dir) if file.is_relative() => dir.join(file),
        _ => file,
    }
}

/// This platform's file name of the library `name` (`lib<name>.so`,
/// `<name>.dll`, `lib<name>.dylib`).
pub fn library_file_name(name: &str) -> String {
    format!(
        "{}{name}{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    )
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
            .map_err(|(status, message)| {
                self.fault(format!(
                    "rover_contact_evaluate returned {status}: {message}"
                ))
            })?;
        let out = ContactOutput {
            normal_force: raw.normal_force,
            longitudinal_force: raw.longitudinal_force,
            lateral_force: raw.lateral_force,
            resistance_torque: raw.resistance_torque,
            sinkage: raw.sinkage,
            entry_angle: raw.entry_angle,
            exit_angle: raw.exit_angle,
        };
        // A bad answer is the plugin's fault, not the vehicle's: one error
        // kind (Plugin) for all of them, naming the field.
        let out = out.check_finite(&self.name).map_err(|e| match e {
            ContactError::NonFinite {
                quantity, value, ..
            } => self.fault(format!(
                "rover_contact_evaluate returned a non-finite {quantity} ({value})"
            )),
            other => other,
        })?;
        for (quantity, value) in [("normal_force", out.normal_force), ("sinkage", out.sinkage)] {
            if value < 0.0 {
                return Err(self.fault(format!(
                    "rover_contact_evaluate returned a negative {quantity} ({value}); it must be >= 0"
                )));
            }
        }
        Ok(out)
    }
}

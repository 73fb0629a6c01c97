//! The plugin part of the contact block: how `contact.plugin.path` and the
//! slots `contact.plugin.p1..p8` become a plugin and its parameters.
//!
//! The design (also in the plugin header, section 4, and the README):
//! * `contact.plugin.path` is an absolute path, a path relative to the FMU's
//!   `resources/`, or a platform-neutral library name without prefix and
//!   suffix (`contact_plugin_example` → `libcontact_plugin_example.so`,
//!   `contact_plugin_example.dll`, `libcontact_plugin_example.dylib`).
//! * The plugin declares its parameters (name, unit, default, range). Slot
//!   `pK` carries declared parameter `K − 1`. Slot start values are 0.
//! * Values are values: nothing depends on whether the host wrote a slot.
//!   If every slot is 0 the plugin runs on its declared defaults; otherwise
//!   each declared slot is passed as it is and must lie within the declared
//!   range, and every slot the plugin does not declare must be 0. Each
//!   refusal names the slot, the parameter's name and unit, the value, the
//!   range and the plugin's default; no slot is ever ignored.
//! * The slot table is logged (fmi2OK, category logEvents).

use std::path::Path;

use contact_registry::{PluginConfig, PluginLibrary, resolve_library};
use fmi2::ModelError;

/// Number of plugin parameter slots an FMU offers (`contact.plugin.p1..p8`).
pub const PLUGIN_PARAMETERS: usize = 8;

// The loader refuses a plugin declaring more than the ABI's maximum, which
// is the number of slots.
const _: () = assert!(PLUGIN_PARAMETERS == contact_registry::PLUGIN_MAX_PARAMETERS as usize);

/// The slot names.
pub const SLOT_NAMES: [&str; PLUGIN_PARAMETERS] = [
    "contact.plugin.p1",
    "contact.plugin.p2",
    "contact.plugin.p3",
    "contact.plugin.p4",
    "contact.plugin.p5",
    "contact.plugin.p6",
    "contact.plugin.p7",
    "contact.plugin.p8",
];

/// The default of `contact.plugin.path`: the example plugin every vehicle
/// FMU ships in its resources, by its platform-neutral name.
pub const DEFAULT_PLUGIN: &str = "contact_plugin_example";

/// A plugin configuration and the slot table to log.
#[derive(Debug, Clone, PartialEq)]
pub struct PluginSetup {
    /// The resolved library and exactly its declared parameters.
    pub config: PluginConfig,
    /// The slot table: `contact.plugin.pK -> name [unit] = value`, one line
    /// per slot.
    pub table: String,
}

/// Opens the plugin `setting` names (resolved against `resources`), maps
/// the slots to its declared parameters and checks them (module docs).
pub fn configure(
    setting: &str,
    resources: Option<&Path>,
    slots: &[f64; PLUGIN_PARAMETERS],
) -> Result<PluginSetup, ModelError> {
    if setting.is_empty() {
        return Err(ModelError::Invalid(format!(
            "contact.plugin.path is empty: contact.model = plugin needs a contact plugin shared library (an absolute path, a path relative to the FMU's resources/, or a library name such as \"{DEFAULT_PLUGIN}\")"
        )));
    }
    let path = resolve_library(setting, resources);
    let library = PluginLibrary::open(&path)
        .map_err(|e| ModelError::Invalid(format!("contact.plugin.path = \"{setting}\": {e}")))?;
    let declared = library.parameters();
    let n = declared.len();
    let who = format!("contact plugin '{}' ({})", library.name(), path.display());
    let undeclared: Vec<String> = (n..PLUGIN_PARAMETERS)
        .filter(|&k| slots[k] != 0.0)
        .map(|k| format!("{} = {}", SLOT_NAMES[k], slots[k]))
        .collect();
    if !undeclared.is_empty() {
        return Err(ModelError::Invalid(format!(
            "{who} declares {n} parameters ({}); {} set a slot it does not declare: such slots must be 0",
            declared
                .iter()
                .map(|p| p.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            undeclared.join(", ")
        )));
    }
    let defaults = slots.iter().all(|&x| x == 0.0);
    let parameters: Vec<f64> = if defaults {
        library.defaults()
    } else {
        slots[..n].to_vec()
    };
    let refusals: Vec<String> = declared
        .iter()
        .zip(&parameters)
        .enumerate()
        .filter_map(|(k, (p, &v))| {
            p.refusal(v)
                .map(|why| format!("{} -> {why}", SLOT_NAMES[k]))
        })
        .collect();
    if !refusals.is_empty() {
        return Err(ModelError::Invalid(format!(
            "{who}: {} (slot values are passed as given unless every slot is 0, which selects the plugin's defaults)",
            refusals.join("; ")
        )));
    }
    let mut table = format!(
        "{who}, ABI version {}, {n} declared parameters; {}:",
        contact_registry::PLUGIN_ABI_VERSION,
        if defaults {
            "every contact.plugin.p1..p8 is 0, so it runs on its declared defaults"
        } else {
            "the slots are passed as given"
        }
    );
    for (k, slot) in SLOT_NAMES.iter().enumerate() {
        match declared.get(k) {
            Some(p) => table.push_str(&format!(
                "\n  {slot} -> {} = {} (range {}, default {})",
                p.label(),
                parameters[k],
                p.range(),
                p.default
            )),
            None => table.push_str(&format!("\n  {slot}: not declared by the plugin (0)")),
        }
    }
    drop(library);
    Ok(PluginSetup {
        config: PluginConfig { path, parameters },
        table,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(r: Result<PluginSetup, ModelError>) -> String {
        match r {
            Err(ModelError::Invalid(m)) => m,
            other => panic!("expected ModelError::Invalid, got {other:?}"),
        }
    }

    #[test]
    fn an_empty_path_is_refused_naming_the_setting() {
        let m = message(configure("", None, &[0.0; PLUGIN_PARAMETERS]));
        assert!(m.starts_with("contact.plugin.path is empty"), "{m}");
        assert!(m.contains(DEFAULT_PLUGIN), "{m}");
    }

    #[test]
    fn a_neutral_name_is_looked_up_in_resources_as_this_platform_s_file() {
        let dir = std::env::temp_dir().join("fmu-common-plugin-test-resources");
        let m = message(configure(
            "no_such_model",
            Some(&dir),
            &[0.0; PLUGIN_PARAMETERS],
        ));
        let file = dir.join(contact_plugin_file("no_such_model"));
        assert!(
            m.starts_with("contact.plugin.path = \"no_such_model\": ")
                && m.contains(&file.display().to_string())
                && m.contains("not found"),
            "{m}"
        );
    }

    fn contact_plugin_file(name: &str) -> String {
        format!(
            "{}{name}{}",
            std::env::consts::DLL_PREFIX,
            std::env::consts::DLL_SUFFIX
        )
    }
}

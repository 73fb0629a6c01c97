//! # Contact-model registry
//!
//! Vehicles take a `Box<dyn ContactModel>` and never name a concrete law;
//! this crate is the single place that maps a [`ContactChoice`] and its
//! parameters ([`ContactConfig`]) to a model. Adding a contact model is one
//! crate implementing [`contact::ContactModel`] plus one arm here.
#![forbid(unsafe_code)]

use std::path::PathBuf;

use contact::{ContactModel, NormalCompliance, Soil};
use contact_bekker::{BekkerWong, BekkerWongParams};
use contact_coulomb::{Coulomb, CoulombParams};
pub use contact_pacejka::MagicFormula;
use contact_pacejka::{Pacejka, PacejkaParams};
use contact_plugin::PluginContact;
pub use contact_plugin::{
    ABI_VERSION as PLUGIN_ABI_VERSION, MAX_PARAMETERS as PLUGIN_MAX_PARAMETERS, ParameterInfo,
    PluginLibrary, resolve_library,
};
use contact_yoshida::{Yoshida, YoshidaParams};
use serde::{Deserialize, Serialize};

/// Which contact law a wheel uses. The discriminants are the values of the
/// FMUs' `contact.model` Enumeration and never change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[repr(i32)]
pub enum ContactChoice {
    /// Regularised Coulomb friction on rigid ground.
    Coulomb = 1,
    /// Pacejka's magic formula (seed 000).
    Pacejka = 2,
    /// Yoshida's slip-based load–traction factor (seed 004).
    Yoshida = 3,
    /// Bekker/Wong–Reece rigid wheel on deformable soil.
    BekkerWong = 4,
    /// A third-party shared library implementing the contact plugin C ABI.
    Plugin = 5,
}

impl ContactChoice {
    /// Every choice with its identifier and description, in value order.
    pub const ALL: &'static [(ContactChoice, &'static str, &'static str)] = &[
        (
            ContactChoice::Coulomb,
            "coulomb",
            "Regularised Coulomb friction, rigid ground, spring-damper normal force",
        ),
        (
            ContactChoice::Pacejka,
            "pacejka",
            "Pacejka magic formula of the slip ratio (seed 000), rigid ground",
        ),
        (
            ContactChoice::Yoshida,
            "yoshida",
            "Yoshida quadratic load-traction factor of the slip ratio (seed 004), compliant normal force",
        ),
        (
            ContactChoice::BekkerWong,
            "bekker_wong",
            "Bekker pressure-sinkage with Wong-Reece stress distributions on deformable soil",
        ),
        (
            ContactChoice::Plugin,
            "plugin",
            "Third-party contact model loaded from a shared library (contact plugin C ABI v2, crates/contact-plugin/include/rover_contact.h)",
        ),
    ];

    /// The choice with this Enumeration value.
    pub fn from_value(v: i32) -> Option<Self> {
        Self::ALL
            .iter()
            .map(|(c, _, _)| *c)
            .find(|c| *c as i32 == v)
    }
}

/// A third-party model: the library and the parameters handed to it
/// (exactly the plugin's declared parameters, in order; see
/// `crates/contact-plugin/include/rover_contact.h`, section 4).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PluginConfig {
    /// Path of the shared library (already resolved to an absolute path).
    pub path: PathBuf,
    /// Parameters passed to `rover_contact_create`.
    pub parameters: Vec<f64>,
}

/// A contact choice with the parameters of every law (only the chosen one is used).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactConfig {
    /// The chosen law.
    pub choice: ContactChoice,
    /// Normal spring–damper shared by the rigid-ground laws (seed 004 eq. 3).
    pub compliance: NormalCompliance,
    /// Coulomb parameters (their `compliance` is replaced by the shared one).
    pub coulomb: CoulombParams,
    /// Magic-formula parameters (their `compliance` is replaced by the shared one).
    pub pacejka: PacejkaParams,
    /// Yoshida parameters (their `compliance` is replaced by the shared one).
    pub yoshida: YoshidaParams,
    /// Bekker–Wong parameters (their `soil` is replaced by [`ContactConfig::soil`]).
    pub bekker: BekkerWongParams,
    /// The soil of the terramechanics models.
    pub soil: Soil,
    /// The plugin, for [`ContactChoice::Plugin`].
    pub plugin: PluginConfig,
}

impl Default for ContactConfig {
    fn default() -> Self {
        let bekker = BekkerWongParams::default();
        ContactConfig {
            choice: ContactChoice::Pacejka,
            compliance: NormalCompliance::default(),
            coulomb: CoulombParams::default(),
            pacejka: PacejkaParams::default(),
            yoshida: YoshidaParams::default(),
            soil: bekker.soil,
            bekker,
            plugin: PluginConfig::default(),
        }
    }
}

/// Why a contact model could not be built; the message names the parameter.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct BuildError(pub String);

/// Builds the chosen contact model.
pub fn build(config: &ContactConfig) -> Result<Box<dyn ContactModel>, BuildError> {
    fn err(e: impl std::fmt::Display) -> BuildError {
        BuildError(e.to_string())
    }
    let compliance = config.compliance;
    Ok(match config.choice {
        ContactChoice::Coulomb => Box::new(
            Coulomb::new(CoulombParams {
                compliance,
                ..config.coulomb
            })
            .map_err(err)?,
        ),
        ContactChoice::Pacejka => Box::new(
            Pacejka::new(PacejkaParams {
                compliance,
                ..config.pacejka
            })
            .map_err(err)?,
        ),
        ContactChoice::Yoshida => Box::new(
            Yoshida::new(YoshidaParams {
                compliance,
                ..config.yoshida
            })
            .map_err(err)?,
        ),
        ContactChoice::BekkerWong => Box::new(
            BekkerWong::new(BekkerWongParams {
                soil: config.soil,
                ..config.bekker
            })
            .map_err(err)?,
        ),
        ContactChoice::Plugin => {
            if config.plugin.path.as_os_str().is_empty() {
                return Err(BuildError(
                    "contact.plugin.path is empty: contact.model = plugin needs the path of a contact plugin shared library".into(),
                ));
            }
            Box::new(
                PluginContact::load(&config.plugin.path, &config.plugin.parameters).map_err(err)?,
            )
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_built_in_choice_builds_from_defaults_and_round_trips_its_value() {
        for (choice, _, _) in ContactChoice::ALL {
            assert_eq!(ContactChoice::from_value(*choice as i32), Some(*choice));
            let cfg = ContactConfig {
                choice: *choice,
                ..ContactConfig::default()
            };
            let built = build(&cfg);
            if *choice == ContactChoice::Plugin {
                let e = built.unwrap_err();
                assert!(e.0.contains("contact.plugin.path is empty"), "{e}");
            } else {
                assert!(built.is_ok(), "{choice:?}");
            }
        }
        assert_eq!(ContactChoice::from_value(0), None);
    }

    #[test]
    fn bad_parameters_are_named() {
        let mut cfg = ContactConfig {
            choice: ContactChoice::Coulomb,
            ..ContactConfig::default()
        };
        cfg.coulomb.friction = -0.1;
        let e = build(&cfg).unwrap_err();
        assert!(e.0.contains("friction"), "{e}");
        let mut cfg = ContactConfig {
            choice: ContactChoice::BekkerWong,
            ..ContactConfig::default()
        };
        cfg.soil.n = -1.0;
        assert!(build(&cfg).unwrap_err().0.contains("n = -1"));
        let cfg = ContactConfig {
            choice: ContactChoice::Plugin,
            plugin: PluginConfig {
                path: "/nonexistent/libx.so".into(),
                parameters: vec![],
            },
            ..ContactConfig::default()
        };
        assert!(build(&cfg).unwrap_err().0.contains("/nonexistent/libx.so"));
    }
}

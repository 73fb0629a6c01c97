//! # Contact-model registry
//!
//! Vehicles take a `Box<dyn ContactModel>` and never name a concrete law;
//! this crate is the single place that maps a [`ContactChoice`] and its
//! parameters ([`ContactConfig`]) to a model. Adding a contact model is one
//! crate implementing [`contact::ContactModel`] plus one arm here.
#![forbid(unsafe_code)]

use contact::{ContactModel, NormalCompliance};
use contact_coulomb::{Coulomb, CoulombParams};
pub use contact_pacejka::MagicFormula;
use contact_pacejka::{Pacejka, PacejkaParams};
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
    ];

    /// The choice with this Enumeration value.
    pub fn from_value(v: i32) -> Option<Self> {
        Self::ALL
            .iter()
            .map(|(c, _, _)| *c)
            .find(|c| *c as i32 == v)
    }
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
}

impl Default for ContactConfig {
    fn default() -> Self {
        ContactConfig {
            choice: ContactChoice::Pacejka,
            compliance: NormalCompliance::default(),
            coulomb: CoulombParams::default(),
            pacejka: PacejkaParams::default(),
        }
    }
}

/// Why a contact model could not be built; the message names the parameter.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct BuildError(pub String);

/// Builds the chosen contact model.
pub fn build(config: &ContactConfig) -> Result<Box<dyn ContactModel>, BuildError> {
    let err = |e: &dyn std::fmt::Display| BuildError(e.to_string());
    Ok(match config.choice {
        ContactChoice::Coulomb => Box::new(
            Coulomb::new(CoulombParams {
                compliance: config.compliance,
                ..config.coulomb
            })
            .map_err(|e| err(&e))?,
        ),
        ContactChoice::Pacejka => Box::new(
            Pacejka::new(PacejkaParams {
                compliance: config.compliance,
                ..config.pacejka
            })
            .map_err(|e| err(&e))?,
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_choice_builds_from_defaults_and_round_trips_its_value() {
        for (choice, _, _) in ContactChoice::ALL {
            assert_eq!(ContactChoice::from_value(*choice as i32), Some(*choice));
            let cfg = ContactConfig {
                choice: *choice,
                ..ContactConfig::default()
            };
            assert!(build(&cfg).is_ok(), "{choice:?}");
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
    }
}

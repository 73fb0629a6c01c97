//! Typed errors of the skid-steer crate.

use contact::ContactError;

/// Everything that can go wrong when configuring or stepping the vehicle.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SkidSteerError {
    /// A vehicle parameter is outside its physical range.
    #[error("skid-steer parameter {name} = {value} is out of range: {rule}")]
    Parameter {
        /// Parameter name (as in the TOML file).
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        rule: &'static str,
    },
    /// An input (command, step size) is unusable.
    #[error("invalid input {name} = {value}: {rule}")]
    Input {
        /// Input name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule it broke.
        rule: &'static str,
    },
    /// The configuration is inconsistent (e.g. speed drive with seed forces).
    #[error("invalid skid-steer configuration: {0}")]
    Configuration(String),
    /// A contact model failed.
    #[error("wheel {wheel}: {source}")]
    Contact {
        /// Wheel number 1..=4 (seed 003 numbering).
        wheel: usize,
        /// The contact model's error.
        source: ContactError,
    },
    /// The state became non-finite.
    #[error("skid-steer state became non-finite ({quantity} = {value}) at t = {time} s")]
    NonFinite {
        /// Name of the offending quantity.
        quantity: &'static str,
        /// Its value.
        value: f64,
        /// Simulation time, s.
        time: f64,
    },
    /// The parameter file could not be parsed.
    #[error("cannot parse skid-steer parameters: {0}")]
    Parse(String),
}

pub(crate) fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    rule: &'static str,
) -> Result<(), SkidSteerError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(SkidSteerError::Parameter { name, value, rule })
    }
}

pub(crate) fn check_input(
    name: &'static str,
    value: f64,
    ok: bool,
    rule: &'static str,
) -> Result<(), SkidSteerError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(SkidSteerError::Input { name, value, rule })
    }
}

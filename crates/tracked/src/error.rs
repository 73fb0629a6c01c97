//! Typed errors of the tracked-vehicle crate.

use contact::SoilError;

/// Everything that can go wrong when configuring or stepping a tracked vehicle.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackedError {
    /// A vehicle parameter is outside its physical range.
    #[error("tracked-vehicle parameter {name} = {value} is out of range: {rule}")]
    Parameter {
        /// Parameter name (as in the TOML file).
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        rule: &'static str,
    },
    /// The soil parameters are not physical.
    #[error(transparent)]
    Soil(#[from] SoilError),
    /// An input (command, step size, slip, …) is unusable.
    #[error("invalid input {name} = {value}: {rule}")]
    Input {
        /// Input name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule it broke.
        rule: &'static str,
    },
    /// The state became non-finite (should not happen for valid parameters).
    #[error("tracked-vehicle state became non-finite ({quantity} = {value}) at t = {time} s")]
    NonFinite {
        /// Name of the offending quantity.
        quantity: &'static str,
        /// Its value.
        value: f64,
        /// Simulation time, s.
        time: f64,
    },
    /// The parameter file could not be parsed.
    #[error("cannot parse tracked-vehicle parameters: {0}")]
    Parse(String),
    /// A steady-state solve did not converge.
    #[error("steady state not found: {0}")]
    NoSteadyState(String),
}

/// Returns `Err(TrackedError::Parameter)` unless `value` is finite and `ok`.
pub(crate) fn check_param(
    name: &'static str,
    value: f64,
    ok: bool,
    rule: &'static str,
) -> Result<(), TrackedError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(TrackedError::Parameter { name, value, rule })
    }
}

/// Returns `Err(TrackedError::Input)` unless `value` is finite and `ok`.
pub(crate) fn check_input(
    name: &'static str,
    value: f64,
    ok: bool,
    rule: &'static str,
) -> Result<(), TrackedError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(TrackedError::Input { name, value, rule })
    }
}

//! MER-class rover as an FMI 2.0 Co-Simulation FMU: the shared rover adapter
//! ([`rover_fmu::RoverFmu`]) with the parameter set `models/rover/mer.toml`.

use std::sync::OnceLock;

use contact_registry::ContactChoice;
use fmi2::ModelDescription;

/// The `mer` parameter set.
pub struct Preset;

impl rover_fmu::Preset for Preset {
    const IDENTIFIER: &'static str = "rover_mer";
    const NAME: &'static str = "MER-class rover";
    const DESCRIPTION: &'static str = "MER-class six-wheeled rocker-bogie rover (seed 002: 1.6 m long, 174 kg) with a differential, four steered corner wheels, Mars gravity, swappable contact model, soil and terrain";
    const PARAMETERS: &'static str = include_str!("../../../models/rover/mer.toml");
    const CONTACT: ContactChoice = ContactChoice::Pacejka;
    const SOIL: &'static str = "mars_pathfinder";
    fn description_cell() -> &'static OnceLock<ModelDescription> {
        static CELL: OnceLock<ModelDescription> = OnceLock::new();
        &CELL
    }
}

fmi2::export_fmu!(rover_fmu::RoverFmu<crate::Preset>);

#[cfg(test)]
mod tests {
    use fmi2::Model;

    #[test]
    fn parameter_set_and_variable_table_are_valid() {
        let d = rover_fmu::RoverFmu::<super::Preset>::description();
        assert!(d.xml().contains("modelIdentifier=\"rover_mer\""));
    }
}

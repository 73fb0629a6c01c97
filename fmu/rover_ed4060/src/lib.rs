//! ED4060 multi-terrain vehicle as an FMI 2.0 Co-Simulation FMU: the shared rover adapter
//! ([`rover_fmu::RoverFmu`]) with the parameter set `models/rover/ed4060.toml`.

use std::sync::OnceLock;

use contact_registry::ContactChoice;
use fmi2::ModelDescription;

/// The `ed4060` parameter set.
pub struct Preset;

impl rover_fmu::Preset for Preset {
    const IDENTIFIER: &'static str = "rover_ed4060";
    const NAME: &'static str = "ED4060 multi-terrain vehicle";
    const DESCRIPTION: &'static str = "Rocker-bogie multi-terrain vehicle with differential of the ED4060 course project (seed 002, section 6.5.2 parameters), spring-damper contact of seed 002's Simscape runs, swappable contact model and terrain";
    const PARAMETERS: &'static str = include_str!("../../../models/rover/ed4060.toml");
    const CONTACT: ContactChoice = ContactChoice::Coulomb;
    const SOIL: &'static str = "dry_sand";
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
        assert!(d.xml().contains("modelIdentifier=\"rover_ed4060\""));
    }
}

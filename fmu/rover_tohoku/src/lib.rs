//! Tohoku rover test bed as an FMI 2.0 Co-Simulation FMU: the shared rover adapter
//! ([`rover_fmu::RoverFmu`]) with the parameter set `models/rover/tohoku.toml`.

use std::sync::OnceLock;

use contact_registry::ContactChoice;
use fmi2::ModelDescription;

/// The `tohoku` parameter set.
pub struct Preset;

impl rover_fmu::Preset for Preset {
    const IDENTIFIER: &'static str = "rover_tohoku";
    const NAME: &'static str = "Tohoku rover test bed";
    const DESCRIPTION: &'static str = "Six-wheeled rocker-bogie rover test bed of Tohoku University (seed 004: 8.0 kg, 90 mm wheels, about 350 mm cube) with a differential, compliant wheel contact and a swappable tire-soil contact model, over a chosen terrain profile";
    const PARAMETERS: &'static str = include_str!("../../../models/rover/tohoku.toml");
    const CONTACT: ContactChoice = ContactChoice::Yoshida;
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
        assert!(d.xml().contains("modelIdentifier=\"rover_tohoku\""));
    }
}

//! MER-class rover as an FMI 2.0 Co-Simulation FMU: the shared rover adapter
//! ([`rover_fmu::RoverFmu`]) with the parameter set `models/rover/mer.toml`.

rover_fmu::rover_fmu! {
    identifier: "rover_mer",
    name: "MER-class rover",
    description: "MER-class six-wheeled rocker-bogie rover (seed 002: 1.6 m long, 174 kg) with a differential, four steered corner wheels, Mars gravity, swappable contact model, soil and terrain",
    parameters: include_str!("../../../models/rover/mer.toml"),
    contact: Pacejka,
    soil: "mars_pathfinder",
}

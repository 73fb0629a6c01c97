//! ED4060 multi-terrain vehicle as an FMI 2.0 Co-Simulation FMU: the shared rover adapter
//! ([`rover_fmu::RoverFmu`]) with the parameter set `models/rover/ed4060.toml`.

rover_fmu::rover_fmu! {
    identifier: "rover_ed4060",
    name: "ED4060 multi-terrain vehicle",
    description: "Rocker-bogie multi-terrain vehicle with differential of the ED4060 course project (seed 002, section 6.5.2 parameters), spring-damper contact of seed 002's Simscape runs, swappable contact model and terrain",
    parameters: include_str!("../../../models/rover/ed4060.toml"),
    contact: Coulomb,
    soil: "dry_sand",
}

//! Tohoku rover test bed as an FMI 2.0 Co-Simulation FMU: the shared rover adapter
//! ([`rover_fmu::RoverFmu`]) with the parameter set `models/rover/tohoku.toml`.

rover_fmu::rover_fmu! {
    identifier: "rover_tohoku",
    name: "Tohoku rover test bed",
    description: "Six-wheeled rocker-bogie rover test bed of Tohoku University (seed 004: 8.0 kg, 90 mm wheels, about 350 mm cube) with a differential, compliant wheel contact and a swappable tire-soil contact model, over a chosen terrain profile",
    parameters: include_str!("../../../models/rover/tohoku.toml"),
    contact: Yoshida,
    soil: "dry_sand",
}

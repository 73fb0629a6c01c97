//! # The rover FMU adapter
//!
//! Maps the rocker-bogie rover of the [`rover`] crate to FMI variables. One
//! adapter serves every parameter set: a [`Preset`] names the FMU and
//! supplies its defaults (a `models/rover/*.toml` file), and each
//! `fmu/rover_<set>` crate is one line, `fmi2::export_fmu!(RoverFmu<Set>)`.
//!
//! The variable table is declared once below, as lists of (name, unit,
//! description, accessor) entries, and drives modelDescription.xml, the
//! documentation, get/set and the mapping to [`rover::RoverParams`],
//! [`rover::RoverInput`] and [`rover::RoverOutputs`]. Every rover parameter
//! is an FMU parameter with the preset's value as default; the contact law and
//! the soil come from the shared [`fmu_common`] blocks, whose compliance and
//! friction defaults are the preset's `[contact]` values.
#![forbid(unsafe_code)]

use std::marker::PhantomData;
use std::sync::OnceLock;

pub use contact_registry::ContactChoice;
use contact_registry::ContactConfig;
use fmi2::{
    Causality::*, Environment, Model, ModelDescription, ModelError, ModelInfo, ValueRef, Values,
    Variable,
};
use fmu_common::{ContactBlock, ProfileItem, SoilBlock, TerrainBlock, enum_type};
use rover::{
    Differential, DriveMode, RockerWheel, Rover, RoverError, RoverInput, RoverOutputs, RoverParams,
    RoverState, WHEEL_NAMES, WheelOutput,
};

/// A parameter set exported as its own FMU.
pub trait Preset: Send + Sync + 'static {
    /// `modelIdentifier` (the fmu crate's name).
    const IDENTIFIER: &'static str;
    /// `modelName`.
    const NAME: &'static str;
    /// One-paragraph description of this rover.
    const DESCRIPTION: &'static str;
    /// The parameter file (`include_str!` of `models/rover/<set>.toml`).
    const PARAMETERS: &'static str;
    /// Default contact law.
    const CONTACT: ContactChoice;
    /// Default soil (a key of the soil library).
    const SOIL: &'static str;
    /// Where this preset's description is kept (one `static` per preset).
    fn description_cell() -> &'static OnceLock<ModelDescription>;
}

// ---------------------------------------------------------------------------
// The table.

/// A Real accessor pair on some struct.
struct Field<T> {
    name: &'static str,
    unit: &'static str,
    description: &'static str,
    /// Declared and enforced range (inclusive).
    range: (f64, f64),
    get: fn(&T) -> f64,
    set: fn(&mut T, f64),
}

macro_rules! field {
    ($name:literal, $unit:literal, $range:expr, $desc:literal, |$p:ident| $place:expr) => {
        Field {
            name: $name,
            unit: $unit,
            description: $desc,
            range: $range,
            get: |$p| $place,
            set: |$p, x| $place = x,
        }
    };
}

// Physical ranges, declared in the XML and enforced at set time (FMI min
// and max are inclusive, so a quantity that must be > 0 gets the smallest
// physical value as its minimum). Rover-sized: links 1 cm .. 10 m, body
// masses 1 g .. 10 t, inertias 1e-6 .. 1e5 kg m^2, gravity 0.1 (small moons)
// .. 50 m/s^2 (5 g, beyond Jupiter). Inside them every force and energy stays
// far from overflow; the rules that tie parameters together (triangle
// inequality of the inertias, I_spin <= m r^2, track_width > wheel_width)
// are checked when the model is built.
const LENGTH: (f64, f64) = (0.01, 10.0);
const LEVER: (f64, f64) = (-10.0, 10.0);
const OPEN_ANGLE: (f64, f64) = (0.01, std::f64::consts::PI - 0.01);
const MASS: (f64, f64) = (1e-3, 1e4);
const INERTIA: (f64, f64) = (1e-6, 1e5);
const DAMPING: (f64, f64) = (0.0, 1e5);
const FRAC_PI_2: f64 = std::f64::consts::FRAC_PI_2;
/// Largest initial speed, m/s (rovers drive below 1 m/s).
const MAX_SPEED: f64 = 20.0;
/// Largest motor torque command, N m.
const MAX_TORQUE: f64 = 1e5;
/// Largest wheel speed command, rad/s.
const MAX_WHEEL_SPEED: f64 = 1e3;
/// Smallest `numerics.max_step`, s (the fixed step the Tohoku and ED4060
/// used by default until 17 Dec 2026; their presets now use the
/// error-controlled step up to 10 ms): one
/// internal step costs up to about 0.2 ms (Bekker-Wong), so a 10 ms
/// communication step is at most 10 of them (2 ms). Initialization is a
/// static solve (`rover::equilibrium`, tens of force evaluations, no time
/// stepping), independent of the step.
const MIN_STEP: f64 = 1e-3;
/// Internal steps one fmi2DoStep may take (about 1 s of work).
const STEP_BUDGET: u64 = 5_000;

/// Every Real rover parameter (seed 000 names for the suspension geometry).
const PARAMS: &[Field<RoverParams>] = &[
    field!(
        "gravity",
        "m/s2",
        (0.1, 50.0),
        "Gravitational acceleration (9.81 Earth, 3.71 Mars, 1.62 Moon)",
        |p| p.gravity
    ),
    field!(
        "geometry.pivot_x",
        "m",
        LEVER,
        "Rocker pivot (differential axis) x in the chassis frame, from the chassis centre of mass",
        |p| p.geometry.pivot_x
    ),
    field!(
        "geometry.pivot_z",
        "m",
        LEVER,
        "Rocker pivot z in the chassis frame",
        |p| p.geometry.pivot_z
    ),
    field!(
        "geometry.track_width",
        "m",
        LENGTH,
        "Lateral distance between left and right wheel centres",
        |p| p.geometry.track_width
    ),
    field!(
        "geometry.l1",
        "m",
        LENGTH,
        "Rocker arm from the pivot to the rocker wheel centre (seed 000 l1)",
        |p| p.geometry.l1
    ),
    field!(
        "geometry.lb",
        "m",
        LENGTH,
        "Rocker arm from the pivot to the bogie pivot (seed 000 lb)",
        |p| p.geometry.lb
    ),
    field!(
        "geometry.gamma",
        "rad",
        OPEN_ANGLE,
        "Included angle between the two rocker arms (seed 000 gamma)",
        |p| p.geometry.gamma
    ),
    field!(
        "geometry.l2",
        "m",
        LENGTH,
        "Bogie arm from the bogie pivot to each bogie wheel centre (seed 000 l2)",
        |p| p.geometry.l2
    ),
    field!(
        "geometry.beta",
        "rad",
        OPEN_ANGLE,
        "Included angle between the two bogie arms (seed 000 beta)",
        |p| p.geometry.beta
    ),
    field!(
        "geometry.wheel_radius",
        "m",
        LENGTH,
        "Wheel radius r",
        |p| p.geometry.wheel_radius
    ),
    field!("geometry.wheel_width", "m", LENGTH, "Wheel width b", |p| p
        .geometry
        .wheel_width),
    field!(
        "chassis.mass",
        "kg",
        MASS,
        "Chassis mass (body with the differential)",
        |p| p.chassis.mass
    ),
    field!(
        "chassis.inertia_xx",
        "kg.m2",
        INERTIA,
        "Chassis moment of inertia about x (roll) at its centre of mass",
        |p| p.chassis.inertia[0]
    ),
    field!(
        "chassis.inertia_yy",
        "kg.m2",
        INERTIA,
        "Chassis moment of inertia about y (pitch)",
        |p| p.chassis.inertia[1]
    ),
    field!(
        "chassis.inertia_zz",
        "kg.m2",
        INERTIA,
        "Chassis moment of inertia about z (yaw)",
        |p| p.chassis.inertia[2]
    ),
    field!("rocker.mass", "kg", MASS, "Mass of one rocker", |p| p
        .rocker
        .mass),
    field!(
        "rocker.inertia_xx",
        "kg.m2",
        INERTIA,
        "Rocker moment of inertia about x at its centre of mass",
        |p| p.rocker.inertia[0]
    ),
    field!(
        "rocker.inertia_yy",
        "kg.m2",
        INERTIA,
        "Rocker moment of inertia about y",
        |p| p.rocker.inertia[1]
    ),
    field!(
        "rocker.inertia_zz",
        "kg.m2",
        INERTIA,
        "Rocker moment of inertia about z",
        |p| p.rocker.inertia[2]
    ),
    field!(
        "rocker.com_x",
        "m",
        LEVER,
        "Rocker centre of mass x relative to its pivot (level pose)",
        |p| p.rocker.com[0]
    ),
    field!(
        "rocker.com_z",
        "m",
        LEVER,
        "Rocker centre of mass z relative to its pivot",
        |p| p.rocker.com[1]
    ),
    field!("bogie.mass", "kg", MASS, "Mass of one bogie", |p| p
        .bogie
        .mass),
    field!(
        "bogie.inertia_xx",
        "kg.m2",
        INERTIA,
        "Bogie moment of inertia about x at its centre of mass",
        |p| p.bogie.inertia[0]
    ),
    field!(
        "bogie.inertia_yy",
        "kg.m2",
        INERTIA,
        "Bogie moment of inertia about y",
        |p| p.bogie.inertia[1]
    ),
    field!(
        "bogie.inertia_zz",
        "kg.m2",
        INERTIA,
        "Bogie moment of inertia about z",
        |p| p.bogie.inertia[2]
    ),
    field!(
        "bogie.com_x",
        "m",
        LEVER,
        "Bogie centre of mass x relative to its pivot",
        |p| p.bogie.com[0]
    ),
    field!(
        "bogie.com_z",
        "m",
        LEVER,
        "Bogie centre of mass z relative to its pivot",
        |p| p.bogie.com[1]
    ),
    field!(
        "wheel.mass",
        "kg",
        MASS,
        "Mass of one wheel (hub and motor rotor included)",
        |p| p.wheel.mass
    ),
    field!(
        "wheel.spin_inertia",
        "kg.m2",
        INERTIA,
        "Wheel moment of inertia about its axle",
        |p| p.wheel.spin_inertia
    ),
    field!(
        "wheel.transverse_inertia",
        "kg.m2",
        INERTIA,
        "Wheel moment of inertia about a diameter",
        |p| p.wheel.transverse_inertia
    ),
    field!(
        "damping.differential",
        "N.m.s/rad",
        DAMPING,
        "Viscous damping of the differential (rocker) joint",
        |p| p.damping.differential
    ),
    field!(
        "damping.bogie",
        "N.m.s/rad",
        DAMPING,
        "Viscous damping of the rocker-bogie joints",
        |p| p.damping.bogie
    ),
    field!(
        "damping.wheel",
        "N.m.s/rad",
        DAMPING,
        "Viscous damping of the wheel bearings",
        |p| p.damping.wheel
    ),
    field!(
        "motor.torque_limit",
        "N.m",
        (1e-3, 1e5),
        "Motor torque limit |tau| <= tau_sat (seed 000)",
        |p| p.motor.torque_limit
    ),
    field!(
        "motor.kp",
        "N.m.s/rad",
        (0.0, 1e5),
        "Proportional gain of the wheel speed controller (speed mode)",
        |p| p.motor.kp
    ),
    field!(
        "motor.ki",
        "N.m/rad",
        (0.0, 1e6),
        "Integral gain of the wheel speed controller (speed mode)",
        |p| p.motor.ki
    ),
    field!(
        "limits.max_tilt",
        "rad",
        (0.01, FRAC_PI_2),
        "The run ends (fmi2Discard) when |roll| or |pitch| exceeds this",
        |p| p.limits.max_tilt
    ),
    field!(
        "numerics.max_step",
        "s",
        (MIN_STEP, rover::MAX_CONTROLLED_STEP),
        "Largest internal integration step; a communication step is split into equal steps no larger. At most 0.01 s with fixed steps (numerics.rtol = 0), 0.1 s under the step-size control (steps above 10 ms only at communication intervals above 10 ms; past 20 ms on undulating ground they shift the wheel loads unless numerics.load_tolerance limits them)",
        |p| p.numerics.max_step
    ),
    field!(
        "numerics.rtol",
        "1",
        (0.0, 0.1),
        "Relative tolerance of the internal step-size control on every velocity; 0 = fixed steps of numerics.max_step",
        |p| p.numerics.rtol
    ),
    field!(
        "numerics.atol_linear",
        "m/s",
        (1e-9, 100.0),
        "Absolute tolerance of the step-size control on the chassis linear velocity",
        |p| p.numerics.atol_linear
    ),
    field!(
        "numerics.atol_angular",
        "rad/s",
        (1e-9, 100.0),
        "Absolute tolerance of the step-size control on the chassis angular velocity",
        |p| p.numerics.atol_angular
    ),
    field!(
        "numerics.atol_joint",
        "rad/s",
        (1e-9, 100.0),
        "Absolute tolerance of the step-size control on the differential and bogie rates",
        |p| p.numerics.atol_joint
    ),
    field!(
        "numerics.atol_spin",
        "rad/s",
        (1e-9, 100.0),
        "Absolute tolerance of the step-size control on the wheel spin rates",
        |p| p.numerics.atol_spin
    ),
    field!(
        "numerics.min_step",
        "s",
        (1e-9, 0.01),
        "Smallest controlled internal step (capped by numerics.event_step); below it the step ends with an error instead of stalling",
        |p| p.numerics.min_step
    ),
    field!(
        "numerics.event_step",
        "s",
        (1e-9, 0.01),
        "Controlled internal step after a contact opens or closes and at the first step (capped by numerics.max_step)",
        |p| p.numerics.event_step
    ),
];

/// Per-wheel Real outputs.
/// An output column: name, unit, description, accessor.
type Column<T> = (&'static str, &'static str, &'static str, fn(&T) -> f64);

const WHEEL_OUT: &[Column<WheelOutput>] = &[
    (
        "normal_force",
        "N",
        "Normal force of the ground on the wheel (deepest contact)",
        |w| w.normal_force,
    ),
    (
        "longitudinal_force",
        "N",
        "Tangential force along the wheel heading, positive = traction",
        |w| w.longitudinal_force,
    ),
    (
        "lateral_force",
        "N",
        "Tangential force across the wheel heading, positive to the wheel's left",
        |w| w.lateral_force,
    ),
    (
        "slip_ratio_drive_positive",
        "1",
        "Slip ratio, seed 000 (Sapienza) convention: positive when driving",
        |w| w.slip_drive_positive,
    ),
    (
        "slip_ratio_drive_negative",
        "1",
        "Slip ratio, seed 004 (Yoshida et al. eq. 1) convention: negative when driving, -1 spinning in place",
        |w| w.slip_drive_negative,
    ),
    (
        "contact_angle",
        "rad",
        "Contact angle (seed 000): 0 on flat ground, positive climbing, negative descending",
        |w| w.contact_angle,
    ),
    (
        "sinkage",
        "m",
        "Sinkage reported by the contact model (0 on rigid ground)",
        |w| w.sinkage,
    ),
    (
        "penetration",
        "m",
        "Geometric penetration of the rigid wheel into the undeformed ground",
        |w| w.penetration,
    ),
    (
        "spin_rate",
        "rad/s",
        "Wheel spin rate relative to its carrier, positive rolling forward",
        |w| w.spin_rate,
    ),
    (
        "motor_torque",
        "N.m",
        "Motor torque applied to the wheel",
        |w| w.motor_torque,
    ),
    (
        "normal_force_secondary",
        "N",
        "Normal force of a second simultaneous contact (wheel in the corner of a step or wall)",
        |w| w.normal_force_secondary,
    ),
    (
        "centre_x",
        "m",
        "Wheel centre x, world frame (from the chassis pose and the joint angles)",
        |w| w.centre[0],
    ),
    ("centre_y", "m", "Wheel centre y, world frame", |w| {
        w.centre[1]
    }),
    ("centre_z", "m", "Wheel centre z, world frame", |w| {
        w.centre[2]
    }),
];

/// Vehicle-level Real outputs.
const ROVER_OUT: &[Column<RoverOutputs>] = &[
    (
        "chassis.x",
        "m",
        "Chassis centre of mass x (world: x forward, y left, z up)",
        |o| o.position[0],
    ),
    ("chassis.y", "m", "Chassis centre of mass y", |o| {
        o.position[1]
    }),
    ("chassis.z", "m", "Chassis centre of mass z", |o| {
        o.position[2]
    }),
    (
        "chassis.roll",
        "rad",
        "Chassis roll (Tait-Bryan z-y-x)",
        |o| o.roll,
    ),
    (
        "chassis.pitch",
        "rad",
        "Chassis pitch (about +y left: positive nose down)",
        |o| o.pitch,
    ),
    (
        "chassis.yaw",
        "rad",
        "Chassis yaw (positive turning left)",
        |o| o.yaw,
    ),
    (
        "chassis.vx",
        "m/s",
        "Chassis centre of mass velocity x, world frame",
        |o| o.velocity[0],
    ),
    (
        "chassis.vy",
        "m/s",
        "Chassis centre of mass velocity y, world frame",
        |o| o.velocity[1],
    ),
    (
        "chassis.vz",
        "m/s",
        "Chassis centre of mass velocity z, world frame",
        |o| o.velocity[2],
    ),
    (
        "chassis.wx",
        "rad/s",
        "Chassis angular velocity x, chassis frame",
        |o| o.angular_velocity[0],
    ),
    (
        "chassis.wy",
        "rad/s",
        "Chassis angular velocity y, chassis frame",
        |o| o.angular_velocity[1],
    ),
    (
        "chassis.wz",
        "rad/s",
        "Chassis angular velocity z, chassis frame",
        |o| o.angular_velocity[2],
    ),
    (
        "rocker.left",
        "rad",
        "Left rocker angle relative to the chassis (= +differential; 0 with differential.mode = locked)",
        |o| o.rocker[0],
    ),
    (
        "rocker.right",
        "rad",
        "Right rocker angle relative to the chassis (= -differential)",
        |o| o.rocker[1],
    ),
    (
        "bogie.left",
        "rad",
        "Left bogie angle relative to its rocker",
        |o| o.bogie[0],
    ),
    (
        "bogie.right",
        "rad",
        "Right bogie angle relative to its rocker",
        |o| o.bogie[1],
    ),
    (
        "differential",
        "rad",
        "Differential angle delta: the rockers turn by +delta and -delta (seed 002 section 5)",
        |o| o.differential,
    ),
    (
        "rocker.left_pitch_world",
        "rad",
        "Pitch of the left rocker in the world; the chassis pitch is the mean of the two",
        |o| o.rocker_pitch_world[0],
    ),
    (
        "rocker.right_pitch_world",
        "rad",
        "Pitch of the right rocker in the world",
        |o| o.rocker_pitch_world[1],
    ),
    (
        "drive_power",
        "W",
        "Total drive power, sum of motor torque times wheel spin rate",
        |o| o.drive_power,
    ),
    ("energy.kinetic", "J", "Kinetic energy of all bodies", |o| {
        o.kinetic_energy
    }),
    (
        "energy.potential",
        "J",
        "Gravitational potential energy",
        |o| o.potential_energy,
    ),
    (
        "energy.elastic",
        "J",
        "Elastic energy 0.5 Kw d^2 of the contact springs under the spring-damper laws (coulomb, pacejka, yoshida); 0 under bekker_wong (no elastic soil energy is modelled) and plugin (unknown normal law)",
        |o| o.elastic_energy,
    ),
    (
        "energy.total",
        "J",
        "Kinetic + potential + elastic energy (no contact term under bekker_wong or plugin contact)",
        |o| o.total_energy,
    ),
];

const STEER_NAMES: [&str; 4] = ["left_front", "left_rear", "right_front", "right_rear"];

/// Positions of every group of variables in the table.
#[derive(Debug, Clone, Copy)]
struct Layout {
    params: u32,
    rocker_wheel: u32,
    motor_mode: u32,
    differential_mode: u32,
    init: u32,
    terrain: TerrainBlock,
    torque: u32,
    speed: u32,
    steer: u32,
    rover_out: u32,
    wheel_out: u32,
    in_contact: u32,
    contact: ContactBlock,
    soil: SoilBlock,
    /// Soil map, ruts and per-wheel contact (see [`MAPS`]).
    maps: u32,
    /// `numerics.jacobian_reuse` (Integer), then `numerics.jacobian_angle`,
    /// `numerics.iteration_joint_tolerance` and `numerics.load_tolerance`.
    jacobian: u32,
    len: u32,
}

const fn layout() -> Layout {
    let params = 0;
    let rocker_wheel = params + PARAMS.len() as u32;
    let motor_mode = rocker_wheel + 1;
    let differential_mode = motor_mode + 1;
    let init = differential_mode + 1;
    let terrain = init + 4;
    let torque = terrain + TerrainBlock::LEN;
    let speed = torque + 7;
    let steer = speed + 7;
    let rover_out = steer + 4;
    let wheel_out = rover_out + ROVER_OUT.len() as u32;
    let in_contact = wheel_out + 6 * WHEEL_OUT.len() as u32;
    let contact = in_contact + 6;
    let soil = contact + ContactBlock::LEN;
    let maps = soil + SoilBlock::LEN;
    let jacobian = maps + MAPS_LEN;
    Layout {
        params,
        rocker_wheel,
        motor_mode,
        differential_mode,
        init,
        terrain: TerrainBlock::new(terrain, ProfileItem::Flat),
        torque,
        speed,
        steer,
        rover_out,
        wheel_out,
        in_contact,
        contact: ContactBlock { base: contact },
        soil: SoilBlock { base: soil },
        maps,
        jacobian,
        len: jacobian + 4,
    }
}

const L: Layout = layout();

// The soil-map, rut and per-wheel contact block (issue 12), at `L.maps`:
// five parameters, then `wheel.<name>.contact` and `wheel.<name>.rut_depth`
// for the six wheels.
const SOIL_MAP: u32 = 0;
const SOIL_MAP_SOILS: u32 = 1;
const RUTS: u32 = 2;
const RUT_CELL: u32 = 3;
const RUTS_OUT: u32 = 4;
const WHEEL_CONTACT: u32 = 5;
const RUT_DEPTH: u32 = WHEEL_CONTACT + 6;
const MAPS_LEN: u32 = RUT_DEPTH + 6;
/// Enumeration type of `wheel.<name>.contact`.
const WHEEL_CONTACT_ENUM: &str = "WheelContact";
/// Default rut cell, m (issue 12: a 20 m x 5 m map at 2 cm).
const DEFAULT_RUT_CELL: f64 = 0.02;

/// The variables of the soil-map, rut and per-wheel contact block.
fn maps_variables(inputs: &[ValueRef]) -> Vec<Variable> {
    let b = L.maps;
    let mut vars = vec![
        Variable::string(b + SOIL_MAP, "terrain.soil_map", Parameter, "").describe(
            "Soil map: a grid of integer soil ids (CSV grid or 8-bit PNG of indices, the formats of terrain.map; PNG pixel size, origin and rows as terrain.map_cell, terrain.map_x0, terrain.map_y0), an absolute path or relative to the FMU's resources/. Empty: one soil everywhere. Each wheel uses the soil of the id at its contact point: id 0 the soil of soil.name, ids 1, 2, ... those named in terrain.soil_map_soils",
        ),
        Variable::string(b + SOIL_MAP_SOILS, "terrain.soil_map_soils", Parameter, "").describe(
            "Comma-separated soil names of the soil library (models/soils.toml keys, as soil.name) for the ids 1, 2, ... of terrain.soil_map; id 0 is the FMU's soil.name with its soil.* overrides",
        ),
        Variable::boolean(b + RUTS, "terrain.ruts", Parameter, false).describe(
            "Ruts: the ground remembers the largest sinkage every wheel left (a grid of cell terrain.rut_cell, part of the FMU state) and a wheel over a rut is given that memory (Wong's repetitive loading under contact.model = bekker_wong; the other laws have no memory). false: virgin soil under every wheel, results unchanged",
        ),
        Variable::real(b + RUT_CELL, "terrain.rut_cell", Parameter, "m", DEFAULT_RUT_CELL)
            .range(1e-3, 1.0)
            .describe("Cell side of the rut grid (terrain.ruts = true)"),
        Variable::string(b + RUTS_OUT, "terrain.ruts_out", Parameter, "").describe(
            "File written at fmi2Terminate with terrain.ruts = true: the rut depth (m, largest sinkage carried) as a CSV grid (the height-map CSV format of terrain.map), over the part of the ground the wheels touched; an absolute path or relative to the working directory. Empty: none",
        ),
    ];
    for (k, w) in WHEEL_NAMES.iter().enumerate() {
        vars.push(
            Variable::enumeration(
                b + WHEEL_CONTACT + k as u32,
                leak(format!("wheel.{w}.contact")),
                Parameter,
                WHEEL_CONTACT_ENUM,
                1,
            )
            .describe(leak(format!(
                "Contact law of the {w} wheel: same (the law of contact.model, or the soil map's) or its own law with the FMU's contact.* and soil parameters, wherever the wheel is (e.g. a plugin on one wheel)"
            ))),
        );
    }
    for (k, w) in WHEEL_NAMES.iter().enumerate() {
        vars.push(
            Variable::real(
                b + RUT_DEPTH + k as u32,
                leak(format!("wheel.{w}.rut_depth")),
                Output,
                "m",
                0.0,
            )
            .describe(leak(format!(
                "Rut depth under the {w} wheel: the largest sinkage the ground under its contact point has carried, bilinear between rut cells (under a moving wheel on virgin soil below its own sinkage: the unpressed cells ahead enter); 0 with terrain.ruts = false"
            )))
            .depends_on(inputs),
        );
    }
    vars
}

/// The Enumeration type of `wheel.<name>.contact`: `same`, then the
/// contact laws (item value = `contact.model` value + 1).
fn wheel_contact_enum() -> fmi2::EnumType {
    let mut items: Vec<(&'static str, &'static str)> = vec![(
        "same",
        "The law of contact.model (or the soil map's soil under it)",
    )];
    for (_, name, desc) in ContactChoice::ALL {
        items.push((name, desc));
    }
    enum_type(WHEEL_CONTACT_ENUM, "Contact law of one wheel", &items)
}

fn leak(s: String) -> &'static str {
    // Variable names are built once per process, when the description is.
    Box::leak(s.into_boxed_str())
}

fn push_fields<T>(vars: &mut Vec<Variable>, list: &[Field<T>], defaults: &T) {
    for f in list {
        let mut v = Variable::real(
            vars.len() as ValueRef,
            f.name,
            Parameter,
            f.unit,
            (f.get)(defaults),
        )
        .describe(f.description);
        v = v.range(f.range.0, f.range.1);
        if f.unit == "rad" {
            v = v.display("deg");
        }
        vars.push(v);
    }
}

/// The preset's parameters, parsed and validated.
fn preset_params<P: Preset>() -> RoverParams {
    RoverParams::from_toml_str(P::PARAMETERS).unwrap_or_else(|e| {
        panic!(
            "{}: models/rover parameter file is invalid: {e}",
            P::IDENTIFIER
        )
    })
}

fn build_description<P: Preset>() -> ModelDescription {
    let p = preset_params::<P>();
    let mut vars: Vec<Variable> = Vec::new();
    push_fields(&mut vars, PARAMS, &p);
    let n = |vars: &Vec<Variable>| vars.len() as ValueRef;
    vars.push(
        Variable::enumeration(
            n(&vars),
            "geometry.rocker_wheel",
            Parameter,
            "RockerWheel",
            if p.geometry.rocker_wheel == RockerWheel::Front {
                1
            } else {
                2
            },
        )
        .describe("Which end of the rocker carries a wheel; the bogie is on the other end"),
    );
    vars.push(Variable::enumeration(n(&vars), "motor.mode", Parameter, "DriveMode", if p.motor.mode == DriveMode::Torque { 1 } else { 2 })
        .describe("torque: cmd.torque.* are motor torques; speed: cmd.speed.* are commanded wheel speeds tracked by a PI controller within the torque limit"));
    vars.push(
        Variable::enumeration(
            n(&vars),
            "differential.mode",
            Parameter,
            "Differential",
            if p.differential == Differential::Locked { 2 } else { 1 },
        )
        .describe("coupled: the differential of seed 002 section 5 (rockers turn opposite, chassis pitch their mean); locked: no differential, rockers locked to the chassis (only the bogies articulate)"),
    );
    for (name, unit, range, desc) in [
        (
            "init.x",
            "m",
            (-1e3, 1e3),
            "Initial x of the chassis centre of mass; the rover is placed at rest on the terrain at initialization (static equilibrium, solved)",
        ),
        (
            "init.y",
            "m",
            (-1e3, 1e3),
            "Initial y of the chassis centre of mass",
        ),
        (
            "init.yaw",
            "rad",
            (-2.0 * std::f64::consts::PI, 2.0 * std::f64::consts::PI),
            "Initial heading",
        ),
        (
            "init.speed",
            "m/s",
            (-MAX_SPEED, MAX_SPEED),
            "Initial forward speed: from the static equilibrium at rest, the chassis is given this speed along its heading and every wheel the matching rolling spin rate",
        ),
    ] {
        let v = Variable::real(n(&vars), name, Parameter, unit, 0.0)
            .range(range.0, range.1)
            .describe(desc);
        vars.push(if unit == "rad" { v.display("deg") } else { v });
    }
    assert_eq!(n(&vars), L.terrain.base, "layout and table disagree");
    vars.extend(L.terrain.variables());
    let inputs_start = n(&vars);
    for (group, unit, what) in [
        (
            "torque",
            "N.m",
            "Motor torque (motor.mode = torque), positive driving forward",
        ),
        (
            "speed",
            "rad/s",
            "Commanded wheel spin rate (motor.mode = speed), positive forward",
        ),
    ] {
        let max = if unit == "N.m" {
            MAX_TORQUE
        } else {
            MAX_WHEEL_SPEED
        };
        for w in WHEEL_NAMES {
            vars.push(
                Variable::real(n(&vars), leak(format!("cmd.{group}.{w}")), Input, unit, 0.0)
                    .range(-max, max)
                    .describe(leak(format!("{what}, {w} wheel; added to cmd.{group}.all"))),
            );
        }
        vars.push(
            Variable::real(n(&vars), leak(format!("cmd.{group}.all")), Input, unit, 0.0)
                .range(-max, max)
                .describe(leak(format!("{what}, added to every wheel's command"))),
        );
    }
    for w in STEER_NAMES {
        vars.push(Variable::real(n(&vars), leak(format!("cmd.steer.{w}")), Input, "rad", 0.0).range(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2).display("deg")
            .describe(leak(format!("Steering angle of the {w} corner wheel, positive turning its heading left (MER-style corner steering)"))));
    }
    let inputs: Vec<ValueRef> = (inputs_start..n(&vars)).collect();
    for (name, unit, desc, _) in ROVER_OUT {
        let v = Variable::real(n(&vars), name, Output, unit, 0.0)
            .describe(desc)
            .depends_on(&inputs);
        vars.push(if *unit == "rad" { v.display("deg") } else { v });
    }
    for w in WHEEL_NAMES {
        for (name, unit, desc, _) in WHEEL_OUT {
            let v = Variable::real(
                n(&vars),
                leak(format!("wheel.{w}.{name}")),
                Output,
                unit,
                0.0,
            )
            .describe(leak(format!("{desc} ({w} wheel)")))
            .depends_on(&inputs);
            vars.push(if *unit == "rad" { v.display("deg") } else { v });
        }
    }
    for w in WHEEL_NAMES {
        vars.push(
            Variable::boolean(
                n(&vars),
                leak(format!("wheel.{w}.in_contact")),
                Output,
                true,
            )
            .describe(leak(format!(
                "Whether the ground carries the {w} wheel (genuine loss of contact when false)"
            )))
            .depends_on(&inputs),
        );
    }
    let mut defaults = ContactConfig {
        choice: P::CONTACT,
        ..ContactConfig::default()
    };
    defaults.compliance.stiffness = p.contact.stiffness;
    defaults.compliance.damping = p.contact.damping;
    defaults.coulomb.friction = p.contact.friction;
    defaults.yoshida.lateral_friction = p.contact.friction;
    vars.extend(L.contact.variables(&defaults));
    vars.extend(L.soil.variables(P::SOIL));
    assert_eq!(n(&vars), L.maps, "layout and table disagree");
    vars.extend(maps_variables(&inputs));
    assert_eq!(n(&vars), L.jacobian, "layout and table disagree");
    vars.push(
        Variable::integer(
            L.jacobian,
            "numerics.jacobian_reuse",
            Parameter,
            p.numerics.jacobian_reuse as i32,
        )
        .int_range(1, 1000)
        .describe("Largest number of internal steps one contact Jacobian serves (refreshed earlier on a contact change, a 20 % load or slip-speed change, and under the step-size control whenever the step is below numerics.max_step or a contact normal turned by more than numerics.jacobian_angle); 1 = a fresh Jacobian at every internal step"),
    );
    vars.push(
        Variable::real(
            L.jacobian + 1,
            "numerics.jacobian_angle",
            Parameter,
            "rad",
            p.numerics.jacobian_angle,
        )
        .range(1e-6, 1.0)
        .describe("Under the step-size control (numerics.rtol > 0): the angle a contact normal may turn, in the chassis frame, before the contact Jacobian is formed afresh"),
    );
    vars.push(
        Variable::real(
            L.jacobian + 2,
            "numerics.iteration_joint_tolerance",
            Parameter,
            "rad",
            p.numerics.iteration_joint_tolerance,
        )
        .range(0.0, 1e-3)
        .describe("Under the step-size control (numerics.rtol > 0) with a kept contact Jacobian: how far the differential and bogie angles may move before the step forms its iteration matrix afresh instead of reusing the kept one and its factorization; 0 = form it at every step"),
    );
    vars.push(
        Variable::real(
            L.jacobian + 3,
            "numerics.load_tolerance",
            Parameter,
            "1",
            p.numerics.load_tolerance,
        )
        .range(0.0, 1.0)
        .describe("Under the step-size control (numerics.rtol > 0): the largest estimated error of a contact's penetration over one internal step from the ground's curvature (1/2 x the angle its ground normal turned x the wheel centre's travel), as a share of the penetration (at least the mean one), i.e. of the normal force for the linear compliance of pacejka, coulomb and yoshida; it limits the next step. 0 = off (the default). For numerics.max_step above 10 ms on undulating ground: 0.02 keeps MER's wheel loads on the 2 cm / 1 m sinusoid at 100 ms calls within 3.7 % of fixed 1 ms steps (57 % without)"),
    );
    assert_eq!(vars.len() as u32, L.len, "layout and table disagree");

    let mut enums = vec![
        enum_type(
            "RockerWheel",
            "Which end of the rocker carries a wheel",
            &[
                ("front", "Rocker wheel in front, bogie at the rear (MER)"),
                ("rear", "Rocker wheel at the rear, bogie in front"),
            ],
        ),
        enum_type(
            "DriveMode",
            "How the wheel commands are read",
            &[
                ("torque", "cmd.torque.* are motor torques"),
                ("speed", "cmd.speed.* are commanded wheel speeds"),
            ],
        ),
        enum_type(
            "Differential",
            "How the rockers are joined to the chassis",
            &[
                (
                    "coupled",
                    "Differential: rockers turn by +delta and -delta (seed 002 section 5)",
                ),
                ("locked", "No differential: rockers locked to the chassis"),
            ],
        ),
    ];
    enums.extend(TerrainBlock::enums());
    enums.extend(ContactBlock::enums());
    enums.extend(SoilBlock::enums());
    enums.push(wheel_contact_enum());
    ModelDescription::new(
        ModelInfo {
            model_name: P::NAME,
            model_identifier: P::IDENTIFIER,
            description: P::DESCRIPTION,
            version: env!("CARGO_PKG_VERSION"),
            author: "rover-fmu",
            start_time: 0.0,
            stop_time: 10.0,
            step_size: 0.01,
        },
        enums,
        vars,
    )
    .unwrap_or_else(|e| panic!("{} variable table is invalid: {e}", P::IDENTIFIER))
}

// ---------------------------------------------------------------------------
// Reading the values.

fn read_params(values: &Values, base: RoverParams) -> RoverParams {
    let mut p = base;
    for (i, f) in PARAMS.iter().enumerate() {
        (f.set)(&mut p, values.real(L.params + i as u32));
    }
    p.geometry.rocker_wheel = if values.integer(L.rocker_wheel) == 2 {
        RockerWheel::Rear
    } else {
        RockerWheel::Front
    };
    p.motor.mode = if values.integer(L.motor_mode) == 1 {
        DriveMode::Torque
    } else {
        DriveMode::Speed
    };
    p.differential = if values.integer(L.differential_mode) == 2 {
        Differential::Locked
    } else {
        Differential::Coupled
    };
    // (the declared range 1..=1000 is enforced at set time)
    p.numerics.jacobian_reuse = values.integer(L.jacobian).clamp(1, 1000) as u32;
    p.numerics.jacobian_angle = values.real(L.jacobian + 1);
    p.numerics.iteration_joint_tolerance = values.real(L.jacobian + 2);
    p.numerics.load_tolerance = values.real(L.jacobian + 3);
    p
}

fn read_input(values: &Values, mode: DriveMode) -> RoverInput {
    let group = if mode == DriveMode::Torque {
        L.torque
    } else {
        L.speed
    };
    let all = values.real(group + 6);
    let mut input = RoverInput::default();
    for (i, w) in input.wheel.iter_mut().enumerate() {
        *w = values.real(group + i as u32) + all;
    }
    for (i, s) in input.steering.iter_mut().enumerate() {
        *s = values.real(L.steer + i as u32);
    }
    input
}

fn rover_error(e: RoverError) -> ModelError {
    match e {
        // A contact plugin's bad answer (failure status, non-finite or
        // negative field) is the plugin's fault, not the rover's: fmi2Error,
        // as in every FMU (plugin header, section 6).
        RoverError::Contact(contact::ContactError::Plugin { .. }) => {
            ModelError::Invalid(e.to_string())
        }
        RoverError::TippedOver { .. } | RoverError::NonFinite { .. } | RoverError::Contact(_) => {
            ModelError::Discard(e.to_string())
        }
        e => ModelError::Invalid(e.to_string()),
    }
}

// ---------------------------------------------------------------------------
// The model.

/// The rover as an FMU model, for the parameter set `P`.
pub struct RoverFmu<P: Preset> {
    rover: Rover,
    mode: DriveMode,
    soil: contact::Soil,
    /// What the contact block reports for the log (the plugin's slot table).
    events: Vec<String>,
    /// `terrain.ruts_out` (empty: none), written at fmi2Terminate.
    ruts_out: String,
    _preset: PhantomData<P>,
}

impl<P: Preset> Model for RoverFmu<P> {
    type State = RoverState;

    fn description() -> &'static ModelDescription {
        P::description_cell().get_or_init(build_description::<P>)
    }

    fn notices(values: &Values) -> Vec<String> {
        let description = Self::description();
        let mut out = fmu_common::notices(values, description, Some(&L.contact), Some(&L.soil));
        out.extend(inactive_drive_inputs(values, description));
        out.extend(maps_notices(values, description));
        out
    }

    fn build(values: &Values, env: &Environment) -> Result<Self, ModelError> {
        let mut params = read_params(values, preset_params::<P>());
        let soil = L.soil.read(values)?;
        let contact = L.contact.build(values, env, soil)?;
        // The rover's own contact data (its elastic-energy output) follows
        // the contact block, the one place where the compliance is set.
        params.contact.stiffness = contact.config.compliance.stiffness;
        params.contact.damping = contact.config.compliance.damping;
        params.contact.friction = contact.config.coulomb.friction;
        let mode = params.motor.mode;
        let terrain = L.terrain.read(values, env)?;
        // energy.elastic: only the spring-damper laws store 1/2 Kw d^2
        let spring = matches!(
            contact.config.choice,
            ContactChoice::Coulomb | ContactChoice::Pacejka | ContactChoice::Yoshida
        );
        let mut events = contact.events;
        let config = contact.config;
        let mut rover = Rover::new(params, contact.model, terrain)
            .map_err(rover_error)?
            .with_spring_contact(spring);
        rover = with_maps(rover, values, env, &config, &mut events)?;
        Ok(RoverFmu {
            rover,
            mode,
            soil,
            events,
            ruts_out: if values.boolean(L.maps + RUTS) {
                values.string(L.maps + RUTS_OUT).to_owned()
            } else {
                String::new()
            },
            _preset: PhantomData,
        })
    }

    fn events(&self) -> Vec<String> {
        self.events.clone()
    }

    fn initial_state(&self, values: &Values, _start_time: f64) -> Result<RoverState, ModelError> {
        let (x, y, yaw) = (
            values.real(L.init),
            values.real(L.init + 1),
            values.real(L.init + 2),
        );
        // the static solve (rover::equilibrium); whatever stops it is a start
        // the terrain cannot carry, named by the start position
        let mut state = self.rover.initial_state(x, y, yaw).map_err(|e| match e {
            RoverError::Contact(contact::ContactError::Plugin { .. }) => rover_error(e),
            e => ModelError::Invalid(format!(
                "the rover cannot be placed on the terrain at init.x = {x} m, init.y = {y} m, \
                 init.yaw = {yaw} rad: {e}"
            )),
        })?;
        let speed = values.real(L.init + 3);
        if speed != 0.0 {
            // velocity = [v_c (chassis frame), ω_b, δ̇, β̇L, β̇R, six spin rates]
            state.velocity[0] = speed;
            let r = self.rover.params().geometry.wheel_radius;
            for spin in &mut state.velocity[rover::I_SPIN..rover::I_SPIN + 6] {
                *spin = speed / r;
            }
        }
        Ok(state)
    }

    fn do_step(
        &self,
        state: &mut RoverState,
        values: &Values,
        _time: f64,
        h: f64,
    ) -> Result<(), ModelError> {
        // The budget check, with the message formatted only when it refuses
        // (no allocation or float formatting on the per-step path).
        let max_step = self.rover.params().numerics.max_step;
        let budget =
            |what: &str| fmi2::internal_steps(what, h, max_step, "numerics.max_step", STEP_BUDGET);
        if budget("").is_err() {
            budget(&format!("a communication step of {h} s"))?;
        }
        // On failure the rover leaves the state at its last good internal
        // step: keep it, so that the host reads where and when it happened.
        self.rover
            .step(state, &read_input(values, self.mode), h)
            .map_err(|e| match rover_error(e) {
                ModelError::Discard(message) => ModelError::EndedEarly {
                    message,
                    time: state.time,
                },
                other => other,
            })
    }

    /// The state before each step is copied into a reused buffer: the
    /// integrator's Jacobian (two 15×15 matrices and two short vectors)
    /// copies into the vectors already there instead of four new ones per
    /// step ([`RoverState::copy_from`], which names every field, so a field
    /// added to [`RoverState`] does not compile until it is copied).
    fn copy_state(dst: &mut RoverState, src: &RoverState) {
        dst.copy_from(src);
    }

    fn terminate(&self, state: &RoverState) -> Result<(), ModelError> {
        if self.ruts_out.is_empty() {
            return Ok(());
        }
        write_ruts(&self.ruts_out, &state.ruts, self.rover.rut_cell())
    }

    fn outputs(&self, state: &RoverState, values: &mut Values) -> Result<(), ModelError> {
        let o = self
            .rover
            .outputs(state, &read_input(values, self.mode))
            .map_err(rover_error)?;
        // (the tables' value references are consecutive: one slice each)
        let rover_out = values
            .reals_mut(L.rover_out, ROVER_OUT.len())
            .ok_or_else(|| {
                ModelError::Invalid("the rover outputs pass the last variable".into())
            })?;
        for (slot, (_, _, _, get)) in rover_out.iter_mut().zip(ROVER_OUT) {
            *slot = get(&o);
        }
        let per = WHEEL_OUT.len() as u32;
        for (k, w) in o.wheels.iter().enumerate() {
            let wheel_out = values
                .reals_mut(L.wheel_out + k as u32 * per, WHEEL_OUT.len())
                .ok_or_else(|| {
                    ModelError::Invalid("the wheel outputs pass the last variable".into())
                })?;
            for (slot, (_, _, _, get)) in wheel_out.iter_mut().zip(WHEEL_OUT) {
                *slot = get(w);
            }
            values.set_boolean(L.in_contact + k as u32, w.in_contact);
            values.set_real(L.maps + RUT_DEPTH + k as u32, w.rut_depth);
        }
        L.soil.write_calculated(values, &self.soil);
        Ok(())
    }
}

/// Warnings about the soil-map and rut parameters that have no effect.
fn maps_notices(values: &Values, description: &fmi2::ModelDescription) -> Vec<String> {
    let b = L.maps;
    let changed = |range: std::ops::Range<ValueRef>| {
        fmu_common::changed_from_start_in(values, description, range)
    };
    let mut out = Vec::new();
    let soil_law = |v: i32| v == ContactChoice::BekkerWong as i32;
    let model = values.integer(L.contact.model_vr());
    let overrides: Vec<i32> = (0..6)
        .map(|k| values.integer(b + WHEEL_CONTACT + k))
        .filter(|&v| v != 1)
        .map(|v| v - 1)
        .collect();
    if values.string(b + SOIL_MAP).is_empty() {
        let c = changed(b + SOIL_MAP_SOILS..b + SOIL_MAP_SOILS + 1);
        if !c.is_empty() {
            out.push(format!(
                "terrain.soil_map is empty: {} ignored",
                c.join(", ")
            ));
        }
    } else if !soil_law(model) {
        out.push(format!(
            "terrain.soil_map has no effect under contact.model = {} (only bekker_wong reads the soil)",
            ContactChoice::from_value(model).map_or("?", |c| {
                ContactChoice::ALL
                    .iter()
                    .find(|(x, _, _)| *x == c)
                    .map_or("?", |(_, n, _)| n)
            })
        ));
    }
    if values.boolean(b + RUTS) {
        if !soil_law(model) && !overrides.iter().any(|&v| soil_law(v)) {
            out.push(
                "terrain.ruts = true, but no wheel's contact law keeps a memory or sinks (only bekker_wong does): the ruts stay empty".into(),
            );
        }
    } else {
        let c = changed(b + RUT_CELL..b + RUTS_OUT + 1);
        if !c.is_empty() {
            out.push(format!("terrain.ruts = false: {} ignored", c.join(", ")));
        }
    }
    out
}

/// The soil map, the per-wheel contact laws and the ruts of the values,
/// added to `rover`; `config` is the contact block's configuration (law,
/// compliance, soil of `soil.name`), which the soil map's soils and the
/// per-wheel laws start from. Errors name the parameter.
fn with_maps(
    mut rover: Rover,
    values: &Values,
    env: &Environment,
    config: &ContactConfig,
    events: &mut Vec<String>,
) -> Result<Rover, ModelError> {
    let b = L.maps;
    let path = values.string(b + SOIL_MAP);
    if !path.is_empty() {
        let map = L.terrain.read_soil_map(path, values, env)?;
        // ids are positional: an empty entry would shift every later id
        let list = values.string(b + SOIL_MAP_SOILS).trim();
        let list = list.strip_suffix(',').unwrap_or(list);
        let names: Vec<&str> = if list.is_empty() {
            Vec::new()
        } else {
            list.split(',').map(str::trim).collect()
        };
        if let Some(k) = names.iter().position(|n| n.is_empty()) {
            return Err(ModelError::Invalid(format!(
                "terrain.soil_map_soils = '{list}': entry {} (soil id {}) is empty; name one soil per id, separated by commas",
                k + 1,
                k + 1
            )));
        }
        let mut models = Vec::with_capacity(names.len());
        for (k, name) in names.iter().enumerate() {
            let Some(named) = soil::by_key(name) else {
                let allowed: Vec<&str> = soil::library().iter().map(|s| s.key.as_str()).collect();
                return Err(ModelError::Invalid(format!(
                    "terrain.soil_map_soils: soil '{name}' (id {}) is not in the soil library; allowed: {}",
                    k + 1,
                    allowed.join(", ")
                )));
            };
            let c = ContactConfig {
                soil: named.soil,
                ..config.clone()
            };
            models.push(contact_registry::build(&c).map_err(|e| {
                ModelError::Invalid(format!("terrain.soil_map_soils: soil '{name}': {}", e.0))
            })?);
        }
        let max_id = map.max_id();
        if max_id > names.len() {
            return Err(ModelError::Invalid(format!(
                "terrain.soil_map '{path}' holds soil id {max_id}, but terrain.soil_map_soils names {} soil(s) (ids 1..{}; id 0 is soil.name): name a soil for every id",
                names.len(),
                names.len()
            )));
        }
        rover = rover
            .with_soil_map(Box::new(map), models)
            .map_err(rover_error)?;
    }
    for (k, w) in WHEEL_NAMES.iter().enumerate() {
        let item = values.integer(b + WHEEL_CONTACT + k as u32);
        if item == 1 {
            continue;
        }
        let name = format!("wheel.{w}.contact");
        let choice = ContactChoice::from_value(item - 1)
            .ok_or_else(|| ModelError::out_of_range(&name, item, "not a WheelContact item"))?;
        let mut c = ContactConfig {
            choice,
            ..config.clone()
        };
        if let Some(setup) = L.contact.plugin(values, env, choice)? {
            c.plugin = setup.config;
            events.push(format!("{name} = plugin: {}", setup.table));
        }
        let model = contact_registry::build(&c)
            .map_err(|e| ModelError::Invalid(format!("{name}: {}", e.0)))?;
        rover = rover.with_wheel_contact(k, model).map_err(rover_error)?;
        // energy.elastic: 1/2 Kw d^2 only if every wheel's law is a spring
        if !matches!(
            choice,
            ContactChoice::Coulomb | ContactChoice::Pacejka | ContactChoice::Yoshida
        ) {
            rover = rover.with_spring_contact(false);
        }
    }
    if values.boolean(b + RUTS) {
        rover = rover
            .with_ruts(values.real(b + RUT_CELL))
            .map_err(rover_error)?;
    }
    Ok(rover)
}

/// Writes the rut depth of `ruts` to `path` as a CSV grid (the height-map
/// CSV format of the terrain crate): nodes at the cell centres of every
/// allocated tile's cells, rut depth in m. Nothing was pressed: a grid of
/// one tile of zeros at the origin (the file still says "no ruts").
fn write_ruts(path: &str, ruts: &rover::RutMemory, cell: f64) -> Result<(), ModelError> {
    // the dense bounding box of the tiles: refuse what would not fit
    // (a long diagonal traverse) instead of aborting in fmi2Terminate
    const MAX_CELLS: usize = 50_000_000;
    if let (Some(first), Some(last)) = (ruts.tiles.first(), ruts.tiles.last()) {
        let (imin, imax) = ruts
            .tiles
            .iter()
            .fold((i32::MAX, i32::MIN), |(a, b), t| (a.min(t.i), b.max(t.i)));
        let cells = (i64::from(imax - imin) + 1)
            * (i64::from(last.j - first.j) + 1)
            * (rover::RUT_TILE * rover::RUT_TILE) as i64;
        if cells > MAX_CELLS as i64 {
            return Err(ModelError::Invalid(format!(
                "terrain.ruts_out: the rut grid's bounding box has {cells} cells of terrain.rut_cell = {cell} m (more than {MAX_CELLS}); not written to '{path}' (use a larger terrain.rut_cell)"
            )));
        }
    }
    let (x0, y0, nx, ny, values) = ruts.dense().unwrap_or_else(|| {
        let n = rover::RUT_TILE;
        (0.5 * cell, 0.5 * cell, n, n, vec![0.0; n * n])
    });
    let grid = terrain::Grid {
        x0,
        y0,
        cell,
        nx,
        ny,
        values,
    };
    let text = terrain::format_grid_csv(
        &grid,
        &format!(
            "rut depth, m (largest sinkage carried, below the undeformed surface), cell {cell} m; {} bytes of rut memory",
            ruts.bytes()
        ),
    );
    std::fs::write(path, text)
        .map_err(|e| ModelError::Invalid(format!("terrain.ruts_out: cannot write '{path}': {e}")))
}

/// The MER parameter set (`models/rover/mer.toml`, Pacejka, the
/// mars_pathfinder soil: the preset `fmu/rover_mer` declares) for running
/// the adapter in process, in tests and benchmarks, without exporting an
/// FMU's C symbols.
pub struct MerInProcess;

impl Preset for MerInProcess {
    const IDENTIFIER: &'static str = "rover_mer";
    const NAME: &'static str = "MER-class rover";
    const DESCRIPTION: &'static str = "MER-class rover (models/rover/mer.toml), in process";
    const PARAMETERS: &'static str = include_str!("../../../models/rover/mer.toml");
    const CONTACT: ContactChoice = ContactChoice::Pacejka;
    const SOIL: &'static str = "mars_pathfinder";
    fn description_cell() -> &'static OnceLock<ModelDescription> {
        static CELL: OnceLock<ModelDescription> = OnceLock::new();
        &CELL
    }
}

/// Value reference of a variable by name (for tests and tools).
pub fn value_reference<P: Preset>(name: &str) -> Option<ValueRef> {
    RoverFmu::<P>::description().by_name(name).map(|v| v.vr)
}

/// Declares a rover FMU for one parameter set: the [`Preset`] and the
/// exported FMI functions. Used once per `fmu/rover_*` crate:
///
/// ```ignore
/// rover_fmu::rover_fmu! {
///     identifier: "rover_mer",
///     name: "MER-class rover",
///     description: "…",
///     parameters: include_str!("../../../models/rover/mer.toml"),
///     contact: Pacejka,
///     soil: "mars_pathfinder",
/// }
/// ```
#[macro_export]
macro_rules! rover_fmu {
    (
        identifier: $id:literal,
        name: $name:literal,
        description: $desc:literal,
        parameters: $toml:expr,
        contact: $contact:ident,
        soil: $soil:literal $(,)?
    ) => {
        /// This FMU's parameter set.
        pub struct Preset;

        impl $crate::Preset for Preset {
            const IDENTIFIER: &'static str = $id;
            const NAME: &'static str = $name;
            const DESCRIPTION: &'static str = $desc;
            const PARAMETERS: &'static str = $toml;
            const CONTACT: $crate::ContactChoice = $crate::ContactChoice::$contact;
            const SOIL: &'static str = $soil;
            fn description_cell() -> &'static ::std::sync::OnceLock<::fmi2::ModelDescription> {
                static CELL: ::std::sync::OnceLock<::fmi2::ModelDescription> =
                    ::std::sync::OnceLock::new();
                &CELL
            }
        }

        ::fmi2::export_fmu!($crate::RoverFmu<Preset>);

        #[cfg(test)]
        mod preset_tests {
            use ::fmi2::Model;

            #[test]
            fn parameter_set_and_variable_table_are_valid() {
                let d = $crate::RoverFmu::<super::Preset>::description();
                assert!(d.xml().contains(concat!("modelIdentifier=\"", $id, "\"")));
            }
        }
    };
}

/// A warning when inputs of the drive mode that is not selected were given
/// values before initialization (e.g. `cmd.speed.all = 2` with the default
/// `motor.mode = torque`): they are ignored, and a user would otherwise see a
/// rover that does not move without a word.
fn inactive_drive_inputs(values: &Values, description: &fmi2::ModelDescription) -> Vec<String> {
    let Some(mode) = description.by_name("motor.mode") else {
        return Vec::new();
    };
    let (selected, unused) = if values.integer(mode.vr) == 1 {
        ("torque", "cmd.speed.")
    } else {
        ("speed", "cmd.torque.")
    };
    let ignored: Vec<String> = description
        .variables
        .iter()
        .filter(|v| v.name.starts_with(unused) && !values.holds(v.vr, &v.start))
        .map(|v| format!("{} = {}", v.name, values.real(v.vr)))
        .collect();
    if ignored.is_empty() {
        return Vec::new();
    }
    vec![format!(
        "motor.mode = {selected}: {} ignored (they drive the rover only with motor.mode = {})",
        ignored.join(", "),
        if selected == "torque" {
            "speed"
        } else {
            "torque"
        }
    )]
}

/// The MER model built from its start values in speed mode at 2 rad/s,
/// with `set`'s changes (given the value references by name), and those
/// values.
#[cfg(test)]
fn mer_model(
    set: impl Fn(&mut Values, &dyn Fn(&str) -> ValueRef),
) -> (RoverFmu<MerInProcess>, Values) {
    type M = RoverFmu<MerInProcess>;
    let desc = M::description();
    let vr = |n: &str| desc.by_name(n).unwrap().vr;
    let mut values = Values::from_start(desc);
    values.set_integer(vr("motor.mode"), 2);
    values.set_real(vr("cmd.speed.all"), 2.0);
    set(&mut values, &vr);
    let model = M::build(&values, &Environment::default()).unwrap();
    (model, values)
}

/// `n` steps of 10 ms of `model` from step `k0` (time `0.01·k0`).
#[cfg(test)]
fn drive(model: &RoverFmu<MerInProcess>, values: &Values, st: &mut RoverState, k0: u32, n: u32) {
    for k in k0..k0 + n {
        model
            .do_step(st, values, 0.01 * f64::from(k), 0.01)
            .unwrap();
    }
}

#[cfg(test)]
mod output_table_tests {
    use super::*;

    /// The outputs a step writes (at the tables' value references) are the
    /// tables' accessors applied to
    /// the rover's outputs, column by column, for a MER rover driving on a
    /// sinusoid (its outputs mostly distinct and non-zero).
    #[test]
    fn the_written_outputs_are_the_table_accessors_values() {
        let (model, mut values) = mer_model(|v, vr| v.set_integer(vr("terrain.profile"), 1));
        let mut st = model.initial_state(&values, 0.0).unwrap();
        drive(&model, &values, &mut st, 0, 20);
        model.outputs(&st, &mut values).unwrap();
        let o = model
            .rover
            .outputs(&st, &read_input(&values, model.mode))
            .unwrap();
        let mut distinct = std::collections::BTreeSet::new();
        for (k, (name, _, _, get)) in ROVER_OUT.iter().enumerate() {
            let got = values.real(L.rover_out + k as u32);
            assert_eq!(got.to_bits(), get(&o).to_bits(), "{name}");
            distinct.insert(got.to_bits());
        }
        for (i, w) in o.wheels.iter().enumerate() {
            for (k, (name, _, _, get)) in WHEEL_OUT.iter().enumerate() {
                let at = L.wheel_out + (i * WHEEL_OUT.len() + k) as u32;
                assert_eq!(
                    values.real(at).to_bits(),
                    get(w).to_bits(),
                    "wheel {i} {name}"
                );
                distinct.insert(get(w).to_bits());
            }
        }
        // (a mix-up of columns would show: more than half the values differ;
        // the zeros are the secondary contacts, sinkages, ruts)
        let n = ROVER_OUT.len() + 6 * WHEEL_OUT.len();
        assert!(distinct.len() * 2 > n, "{} distinct of {n}", distinct.len());
    }
}

#[cfg(test)]
mod copy_state_tests {
    use super::*;

    #[test]
    fn copy_state_equals_a_clone_both_ways_and_shares_the_jacobian() {
        type M = RoverFmu<MerInProcess>;
        // fixed steps: the state keeps the contact Jacobian (the step-size
        // control, MER's default, keeps none)
        let (model, values) = mer_model(|v, vr| {
            v.set_real(vr("numerics.rtol"), 0.0);
            v.set_real(vr("numerics.max_step"), 0.002);
        });
        let fresh = model.initial_state(&values, 0.0).unwrap();
        let mut stepped = fresh.clone();
        drive(&model, &values, &mut stepped, 0, 3);
        assert!(
            !stepped.jacobian.damping.is_empty(),
            "a Jacobian was formed"
        );
        assert_ne!(stepped, fresh);

        let mut dst = fresh.clone();
        M::copy_state(&mut dst, &stepped);
        assert_eq!(dst, stepped, "filled into empty");
        let mut later = stepped.clone();
        drive(&model, &values, &mut later, 3, 1);
        M::copy_state(&mut dst, &later);
        assert_eq!(dst, later, "filled into filled");
        // the kept matrices are shared with the source, not copied
        // (`rover::Shared`)
        assert_eq!(
            dst.jacobian.damping.as_ptr(),
            later.jacobian.damping.as_ptr(),
            "shared"
        );
        M::copy_state(&mut dst, &fresh);
        assert_eq!(dst, fresh, "empty into filled");
    }
}

#[cfg(test)]
mod maps_tests {
    use super::*;

    type M = RoverFmu<MerInProcess>;

    fn values() -> (Values, impl Fn(&str) -> ValueRef) {
        let desc = M::description();
        let vr = |n: &str| desc.by_name(n).unwrap_or_else(|| panic!("{n}")).vr;
        let mut v = Values::from_start(desc);
        v.set_integer(vr("motor.mode"), 2);
        v.set_real(vr("cmd.speed.all"), 2.0);
        v.set_integer(vr("contact.model"), ContactChoice::BekkerWong as i32);
        (v, vr)
    }

    fn temp(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("rover-fmu-maps-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn the_block_is_declared_with_units_and_items() {
        let d = M::description();
        for w in WHEEL_NAMES {
            let c = d.by_name(&format!("wheel.{w}.contact")).unwrap();
            assert_eq!(c.start, fmi2::Value::Integer(1));
            let r = d.by_name(&format!("wheel.{w}.rut_depth")).unwrap();
            assert!(d.xml().contains(&format!("name=\"wheel.{w}.rut_depth\"")));
            assert_eq!(
                r.vr,
                L.maps + RUT_DEPTH + WHEEL_NAMES.iter().position(|x| *x == w).unwrap() as u32
            );
        }
        let xml = d.xml();
        for item in [
            "same",
            "coulomb",
            "pacejka",
            "yoshida",
            "bekker_wong",
            "plugin",
        ] {
            assert!(xml.contains(&format!("name=\"{item}\"")), "{item}");
        }
        assert!(xml.contains("name=\"terrain.rut_cell\""));
        // the items are the contact.model values + 1
        let e = wheel_contact_enum();
        for (c, name, _) in ContactChoice::ALL {
            let item = e.items.iter().find(|i| i.name == *name).unwrap();
            assert_eq!(item.value, *c as i32 + 1);
        }
    }

    #[test]
    fn bad_soil_maps_and_names_are_refused_with_what_is_allowed() {
        let (mut v, vr) = values();
        let map = temp("ids.csv", "y\\x,0,1\n0,0,1\n1,2,0\n");
        v.set_string(vr("terrain.soil_map"), map.to_str().unwrap());
        v.set_string(vr("terrain.soil_map_soils"), "lete_sand, no_such_soil");
        let e = M::build(&v, &Environment::default())
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("no_such_soil") && e.contains("id 2") && e.contains("dry_sand"),
            "{e}"
        );
        v.set_string(vr("terrain.soil_map_soils"), "lete_sand");
        let e = M::build(&v, &Environment::default())
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("soil id 2") && e.contains("1 soil"), "{e}");
        v.set_string(vr("terrain.soil_map_soils"), "lete_sand,,dry_sand");
        let e = M::build(&v, &Environment::default())
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("entry 2") && e.contains("empty"), "{e}");
        v.set_string(vr("terrain.soil_map_soils"), "lete_sand,dry_sand,");
        assert!(M::build(&v, &Environment::default()).is_ok());
        let bad = temp("bad.csv", "y\\x,0,1\n0,0,1\n1,2,x\n");
        v.set_string(vr("terrain.soil_map"), bad.to_str().unwrap());
        let e = M::build(&v, &Environment::default())
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("line 3") && e.contains("column 3"), "{e}");
    }

    #[test]
    fn ruts_copy_round_trip_and_are_written_at_terminate() {
        let (mut v, vr) = values();
        v.set_boolean(vr("terrain.ruts"), true);
        let out = std::env::temp_dir().join(format!("rover-fmu-ruts-{}.csv", std::process::id()));
        v.set_string(vr("terrain.ruts_out"), out.to_str().unwrap());
        let model = M::build(&v, &Environment::default()).unwrap();
        let mut st = model.initial_state(&v, 0.0).unwrap();
        for k in 0..30 {
            model
                .do_step(&mut st, &v, 0.01 * f64::from(k), 0.01)
                .unwrap();
        }
        assert!(!st.ruts.tiles.is_empty());
        let mut dst = model.initial_state(&v, 0.0).unwrap();
        M::copy_state(&mut dst, &st);
        assert_eq!(dst, st);
        let mut values_out = Values::from_start(M::description());
        model.outputs(&st, &mut values_out).unwrap();
        let lf = values_out.real(vr("wheel.left_front.rut_depth"));
        let sink = values_out.real(vr("wheel.left_front.sinkage"));
        assert!(lf > 0.5 * sink && lf < 1.5 * sink, "{lf} vs sinkage {sink}");
        model.terminate(&st).unwrap();
        let text = std::fs::read_to_string(&out).unwrap();
        let grid = terrain::parse_grid_csv(&text).unwrap();
        assert_eq!(grid.cell, 0.02);
        let deepest = grid.values.iter().fold(0.0f64, |a, &b| a.max(b));
        assert!((deepest - st.ruts.max_depth()).abs() < 1e-9, "{deepest}");
        // an unwritable path is an error naming it
        v.set_string(vr("terrain.ruts_out"), "/nonexistent-dir/ruts.csv");
        let model = M::build(&v, &Environment::default()).unwrap();
        let e = model.terminate(&st).unwrap_err().to_string();
        assert!(e.contains("/nonexistent-dir/ruts.csv"), "{e}");
    }
}

//! # rover_controller FMU
//!
//! The controller of [`rover_control`] as an FMI 2.0 Co-Simulation FMU, to be
//! connected to a rover FMU (`rover_mer`, `rover_tohoku`, `rover_ed4060`)
//! in a closed loop. This file is the whole adapter: the variable table (the
//! single source of truth for modelDescription.xml, the documentation page
//! and get/set) and the mapping between variables and the controller.
//!
//! Naming contract: every INPUT is named as the rover OUTPUT it reads
//! (`chassis.x`, `wheel.left_front.spin_rate`, ...) and every command OUTPUT
//! as the rover INPUT it drives (`cmd.torque.<wheel>`, `cmd.steer.<corner>`),
//! so a system connects equal names; status outputs start with `ctl.`. The
//! rover runs with `motor.mode = torque`.
//!
//! Timing: a sampled-data controller. The command output over the step from
//! `t_k` to `t_k+1` is what `fmi2DoStep(t_(k-1))` computed from the inputs of
//! `t_(k-1)` (one communication step of computation delay); no output depends
//! directly on an input, so the loop has no algebraic loop and every master
//! gives the same exchange. The outputs at the start time are zero commands.
//!
//! Vehicle facts: `vehicle.preset` picks a parameter file of
//! `models/rover/` (parsed with the rover crate's parser, never copied):
//! wheel radius, track width, the axle positions of the level pose and the
//! motor torque limit. `vehicle.preset = custom` uses the explicit
//! `vehicle.*` parameters and `pid.torque_limit` instead; their start values
//! are the MER preset's, so a host that writes every start value keeps the
//! chosen preset. The values in use are the calculated parameters
//! `vehicle.used.*`.

use std::sync::OnceLock;

use fmi2::{
    Causality::*, EnumItem, EnumType, Environment, Model, ModelDescription, ModelError, ModelInfo,
    ValueRef, Values, Variable,
};
use rover::{RockerWheel, RoverParams, level_side};
use rover_control::{
    Config, Controller, Gains, Goal, Measurement, Mode, STEERED, State, Vehicle, WHEELS,
};

/// Largest number of waypoints.
pub const MAX_WAYPOINTS: usize = 16;

/// The vehicle presets: (switch item, parameter file).
const PRESETS: [(&str, &str); 3] = [
    ("mer", include_str!("../../../models/rover/mer.toml")),
    ("tohoku", include_str!("../../../models/rover/tohoku.toml")),
    ("ed4060", include_str!("../../../models/rover/ed4060.toml")),
];
const CUSTOM_PRESET: i32 = 4;

/// Value references of the fixed part of the table.
pub mod vr {
    #![allow(missing_docs)]
    use super::MAX_WAYPOINTS;
    pub const MODE: u32 = 0;
    pub const PRESET: u32 = 1;
    /// `vehicle.wheel_radius`, `vehicle.track_width`,
    /// `vehicle.{front,middle,rear}_axle_x`, `pid.torque_limit`.
    pub const CUSTOM: u32 = 2;
    pub const CUSTOM_LEN: u32 = 6;
    pub const GOAL_DISTANCE: u32 = CUSTOM + CUSTOM_LEN;
    pub const GOAL_START_X: u32 = GOAL_DISTANCE + 1;
    pub const GOAL_SPEED: u32 = GOAL_DISTANCE + 2;
    pub const GOAL_ACCEL: u32 = GOAL_DISTANCE + 3;
    pub const GOAL_WHEEL_SPEED: u32 = GOAL_DISTANCE + 4;
    pub const GOAL_TOLERANCE: u32 = GOAL_DISTANCE + 5;
    pub const WAYPOINT_COUNT: u32 = GOAL_DISTANCE + 6;
    /// `goal.waypoint[k].x` at `WAYPOINTS + 2k`, `.y` at `+ 2k + 1`.
    pub const WAYPOINTS: u32 = WAYPOINT_COUNT + 1;
    /// pid.position.{kp,ki,kd}, pid.velocity.{kp,ki,kd}, pid.wheel.{kp,ki}.
    pub const GAINS: u32 = WAYPOINTS + 2 * MAX_WAYPOINTS as u32;
    pub const TRACTION_ENABLED: u32 = GAINS + 8;
    pub const CRITICAL_SLIP: u32 = TRACTION_ENABLED + 1;
    pub const TRACTION_TIME_CONSTANT: u32 = TRACTION_ENABLED + 2;
    pub const PEAK_FRICTION: u32 = TRACTION_ENABLED + 3;
    pub const SLIP_MIN_SPEED: u32 = TRACTION_ENABLED + 4;
    pub const LOOKAHEAD: u32 = TRACTION_ENABLED + 5;
    pub const MAX_STEER: u32 = TRACTION_ENABLED + 6;
    /// `vehicle.used.*` (same order as CUSTOM).
    pub const USED: u32 = MAX_STEER + 1;
    /// chassis.{x,y,yaw,roll,pitch,vx,vy,wz}.
    pub const CHASSIS: u32 = USED + CUSTOM_LEN;
    /// wheel.<id>.{spin_rate,normal_force,contact_angle}, 3 per wheel.
    pub const WHEEL_IN: u32 = CHASSIS + 8;
    pub const TORQUE: u32 = WHEEL_IN + 18;
    pub const STEER: u32 = TORQUE + 6;
    /// ctl.{x_ref,v_ref,position_error,traction_demand,traction_available,path_error,curvature}.
    pub const STATUS: u32 = STEER + 4;
    pub const SLIP: u32 = STATUS + 7;
    pub const FEASIBLE: u32 = SLIP + 6;
    pub const GOAL_REACHED: u32 = FEASIBLE + 1;
    pub const TRACTION_LIMITED: u32 = GOAL_REACHED + 1;
    pub const GOAL_RELATIVE: u32 = TRACTION_LIMITED + 6;
    pub const GOAL_WHEEL_SPEED_DIFFERENCE: u32 = GOAL_RELATIVE + 1;
    pub const FEASIBILITY_HOLD_TIME: u32 = GOAL_RELATIVE + 2;
    /// chassis.{vz,wx,wy}.
    pub const CHASSIS_RATES: u32 = GOAL_RELATIVE + 3;
    pub const WHEEL_CENTRE_Z: u32 = CHASSIS_RATES + 3;
    pub const FEASIBILITY_SLIP: u32 = WHEEL_CENTRE_Z + 1;
    pub const LEN: u32 = FEASIBILITY_SLIP + 1;
}

fn leak(s: String) -> &'static str {
    // Variable names are built once per process, when the description is.
    Box::leak(s.into_boxed_str())
}

/// A preset's vehicle facts, from its parameter file.
fn preset_vehicle(text: &str) -> Vehicle {
    let p = RoverParams::from_toml_str(text)
        .unwrap_or_else(|e| panic!("models/rover parameter file is invalid: {e}"));
    vehicle_of(&p)
}

/// Wheel radius, track, the three axles' x and z in the level pose (rover
/// crate [`level_side`], relative to the chassis centre of mass) and τ_sat.
fn vehicle_of(p: &RoverParams) -> Vehicle {
    let g = &p.geometry;
    let s = level_side(g);
    // wheel centres [x, z] of the level pose: pivot + the side's offsets
    let at = |offsets: &[[f64; 2]]| {
        offsets
            .iter()
            .fold([g.pivot_x, g.pivot_z], |c, o| [c[0] + o[0], c[1] + o[1]])
    };
    let rocker = at(&[s.rocker_wheel]);
    let bogie_front = at(&[s.bogie_pivot, s.bogie_front]);
    let bogie_rear = at(&[s.bogie_pivot, s.bogie_rear]);
    let axles = match g.rocker_wheel {
        RockerWheel::Front => [rocker, bogie_front, bogie_rear],
        RockerWheel::Rear => [bogie_front, bogie_rear, rocker],
    };
    let (axle_x, axle_z) = (axles.map(|c| c[0]), axles.map(|c| c[1]));
    Vehicle {
        wheel_radius: g.wheel_radius,
        track_width: g.track_width,
        axle_x,
        torque_limit: p.motor.torque_limit,
        axle_z,
    }
}

fn presets() -> &'static [Vehicle; 3] {
    static P: OnceLock<[Vehicle; 3]> = OnceLock::new();
    P.get_or_init(|| PRESETS.map(|(_, text)| preset_vehicle(text)))
}

/// Custom-vehicle parameters: name, unit, range, description, accessor.
type Field = (
    &'static str,
    &'static str,
    (f64, f64),
    &'static str,
    fn(&Vehicle) -> f64,
);
const CUSTOM: [Field; 6] = [
    ("wheel_radius", "m", (1e-3, 10.0), "Wheel radius r", |v| {
        v.wheel_radius
    }),
    (
        "track_width",
        "m",
        (1e-2, 20.0),
        "Track width B: lateral distance between left and right wheel centres",
        |v| v.track_width,
    ),
    (
        "front_axle_x",
        "m",
        (-20.0, 20.0),
        "x of the front wheel centres (steered corner wheels) relative to the chassis reference point (the pose the rover reports), level pose",
        |v| v.axle_x[0],
    ),
    (
        "middle_axle_x",
        "m",
        (-20.0, 20.0),
        "x of the middle wheel centres (unsteered; the instantaneous centre of rotation lies on their axle line)",
        |v| v.axle_x[1],
    ),
    (
        "rear_axle_x",
        "m",
        (-20.0, 20.0),
        "x of the rear wheel centres (steered corner wheels)",
        |v| v.axle_x[2],
    ),
    (
        "torque_limit",
        "N.m",
        (1e-6, 1e5),
        "Motor torque limit tau_sat (seed 000: |r T_i| <= tau_sat)",
        |v| v.torque_limit,
    ),
];

/// Chassis inputs: name, unit, range, description.
const CHASSIS_IN: [(&str, &str, f64, &str); 8] = [
    (
        "chassis.x",
        "m",
        1e5,
        "Measured chassis x, world frame (rover output chassis.x)",
    ),
    (
        "chassis.y",
        "m",
        1e5,
        "Measured chassis y, world frame (rover output chassis.y)",
    ),
    (
        "chassis.yaw",
        "rad",
        100.0,
        "Measured heading, positive turning left (rover output chassis.yaw)",
    ),
    (
        "chassis.roll",
        "rad",
        std::f64::consts::PI,
        "Measured roll (rover output chassis.roll); read but not used by the present laws",
    ),
    (
        "chassis.pitch",
        "rad",
        std::f64::consts::PI,
        "Measured pitch (rover output chassis.pitch); the slip estimator takes the travel speed along a slope as the horizontal speed over cos(pitch)",
    ),
    (
        "chassis.vx",
        "m/s",
        100.0,
        "Measured velocity x, world frame (rover output chassis.vx); the speed of the position loop",
    ),
    (
        "chassis.vy",
        "m/s",
        100.0,
        "Measured velocity y, world frame (rover output chassis.vy)",
    ),
    (
        "chassis.wz",
        "rad/s",
        100.0,
        "Measured yaw rate, chassis frame (rover output chassis.wz); used for each wheel's travel speed in the slip estimator",
    ),
];

const WHEEL_IN: [(&str, &str, (f64, f64), &str); 3] = [
    (
        "spin_rate",
        "rad/s",
        (-1e3, 1e3),
        "Measured wheel spin rate, positive rolling forward",
    ),
    (
        "normal_force",
        "N",
        (0.0, 1e7),
        "Measured normal force of the ground on the wheel (feasibility check)",
    ),
    (
        "contact_angle",
        "rad",
        (-std::f64::consts::PI, std::f64::consts::PI),
        "Measured contact angle (seed 000: 0 on flat ground, positive climbing); used by the torque allocation and the feasibility check",
    ),
];

const STATUS: [(&str, &str, &str); 7] = [
    (
        "ctl.x_ref",
        "m",
        "Position reference: the trapezoid x_ref, measured from the start of the move (position mode); the course length (waypoints mode); 0 (wheel_speed mode)",
    ),
    (
        "ctl.v_ref",
        "m/s",
        "Speed reference: trapezoid v_ref (position), path speed reference (waypoints), goal.wheel_speed * r (wheel_speed)",
    ),
    (
        "ctl.position_error",
        "m",
        "x_ref - (chassis.x - x_start), x_start the chassis x at the first step (goal.relative) or goal.start_x (position mode); arc length left to the last waypoint (waypoints mode); 0 (wheel_speed mode)",
    ),
    (
        "ctl.traction_demand",
        "N",
        "Traction the law asks of the ground before saturation: the unsaturated velocity-loop output T (position, waypoints) or the sum of the unsaturated wheel-PI torques over r (wheel_speed)",
    ),
    (
        "ctl.traction_available",
        "N",
        "Traction the wheels can give: min(traction.peak_friction * sum N_i, sum tau_sat cos(alpha_i) / r)",
    ),
    (
        "ctl.path_error",
        "m",
        "Distance from the middle-axle centre to the waypoint course (cross-track error; waypoints mode, else 0)",
    ),
    (
        "ctl.curvature",
        "1/m",
        "Commanded path curvature, positive turning left (pure pursuit, waypoints mode; else 0)",
    ),
];

fn description() -> ModelDescription {
    let mer = &presets()[0];
    let mut vars: Vec<Variable> = Vec::new();
    let n = |vars: &Vec<Variable>| vars.len() as ValueRef;
    vars.push(Variable::enumeration(n(&vars), "controller.mode", Parameter, "ControllerMode", 0)
        .describe("position: seed 000 double-PID trapezoid move of goal.distance along x; wheel_speed: every wheel to goal.wheel_speed with a PI on its spin rate (seed 004 EXP-1); waypoints: pure pursuit on goal.waypoint[k].x/y with Ackermann corner steering"));
    vars.push(Variable::enumeration(n(&vars), "vehicle.preset", Parameter, "VehiclePreset", 1)
        .describe("Vehicle facts (wheel radius, track, axle positions, motor torque limit) from models/rover/<preset>.toml; custom: from the vehicle.* parameters and pid.torque_limit"));
    for (name, unit, range, desc, get) in CUSTOM {
        let full = if name == "torque_limit" {
            "pid.torque_limit".to_owned()
        } else {
            format!("vehicle.{name}")
        };
        vars.push(
            Variable::real(n(&vars), leak(full), Parameter, unit, get(mer))
                .range(range.0, range.1)
                .describe(leak(format!(
                    "{desc}; used only with vehicle.preset = custom (start value: the mer preset's)"
                ))),
        );
    }
    assert_eq!(n(&vars), vr::GOAL_DISTANCE);
    for (name, unit, start, range, desc) in [
        (
            "goal.distance",
            "m",
            5.0,
            (-1e3, 1e3),
            "Position mode: length of the trapezoid move along world x (seed 000: 5 m), negative backwards",
        ),
        (
            "goal.start_x",
            "m",
            0.0,
            (-1e4, 1e4),
            "Position mode with goal.relative = false: chassis x at the start of the move (absolute moves); ignored with goal.relative = true",
        ),
        (
            "goal.speed",
            "m/s",
            0.3,
            (1e-3, 10.0),
            "Top speed of the trapezoid move and of the path speed reference (seed 000: 0.3 m/s)",
        ),
        (
            "goal.accel",
            "m/s2",
            0.2,
            (1e-3, 10.0),
            "Acceleration of the trapezoid move and of the path speed reference (seed 000: 0.2 m/s2)",
        ),
        (
            "goal.wheel_speed",
            "rad/s",
            1.0,
            (-100.0, 100.0),
            "Wheel_speed mode: commanded spin rate of every wheel (the mean of the two sides when goal.wheel_speed_difference is not 0)",
        ),
        (
            "goal.tolerance",
            "m",
            0.05,
            (1e-4, 100.0),
            "The goal counts as reached within this distance (position: of goal.distance after the move's duration; waypoints: of the last waypoint, after which the rover is braked to rest)",
        ),
    ] {
        vars.push(
            Variable::real(n(&vars), name, Parameter, unit, start)
                .range(range.0, range.1)
                .describe(desc),
        );
    }
    vars.push(Variable::integer(n(&vars), "goal.waypoint_count", Parameter, 0).int_range(0, MAX_WAYPOINTS as i32)
        .describe("Waypoints mode: number of waypoints of the course (at least 2; goal.waypoint[0] .. goal.waypoint[count-1])"));
    for k in 0..MAX_WAYPOINTS {
        for axis in ["x", "y"] {
            vars.push(
                Variable::real(
                    n(&vars),
                    leak(format!("goal.waypoint[{k}].{axis}")),
                    Parameter,
                    "m",
                    0.0,
                )
                .range(-1e4, 1e4)
                .describe(leak(format!(
                    "Waypoints mode: world {axis} of waypoint {k} of the course"
                ))),
            );
        }
    }
    assert_eq!(n(&vars), vr::GAINS);
    for (name, unit, start, max, desc) in [
        (
            "pid.position.kp",
            "1/s",
            1.0,
            1e3,
            "Position loop PID1 proportional gain: m/s of speed correction per m of position error (seed 000 Kp1; product demo value)",
        ),
        (
            "pid.position.ki",
            "1/s2",
            0.05,
            1e3,
            "Position loop PID1 integral gain (seed 000 Ki1; product demo value)",
        ),
        (
            "pid.position.kd",
            "1",
            0.0,
            1e3,
            "Position loop PID1 derivative gain (seed 000 Kd1)",
        ),
        (
            "pid.velocity.kp",
            "N.s/m",
            400.0,
            1e6,
            "Velocity loop PID2 proportional gain, traction per speed error (seed 000 Kp2; product demo value)",
        ),
        (
            "pid.velocity.ki",
            "N/m",
            100.0,
            1e6,
            "Velocity loop PID2 integral gain (seed 000 Ki2)",
        ),
        (
            "pid.velocity.kd",
            "kg",
            0.0,
            1e6,
            "Velocity loop PID2 derivative gain, N per m/s2 = kg (seed 000 Kd2)",
        ),
        (
            "pid.wheel.kp",
            "N.m.s/rad",
            2.0,
            1e4,
            "Wheel_speed mode PI proportional gain, torque per spin-rate error (tuned for the MER preset)",
        ),
        (
            "pid.wheel.ki",
            "N.m/rad",
            10.0,
            1e4,
            "Wheel_speed mode PI integral gain (tuned for the MER preset)",
        ),
    ] {
        vars.push(
            Variable::real(n(&vars), name, Parameter, unit, start)
                .range(0.0, max)
                .describe(desc),
        );
    }
    vars.push(Variable::boolean(n(&vars), "traction.enabled", Parameter, false)
        .describe("Slip-based traction control (seed 004 future work; the law is ours): a wheel driving with slip below -traction.critical_slip gets its torque limit scaled by (1 + s)/(1 - s_c), through a first-order lag of traction.time_constant; in wheel_speed mode each wheel's setpoint magnitude starts at 0 and moves towards |goal| at (goal.accel / r) * clamp((s + s_c)/s_c, -1, 1) rad/s2 (rises while the slip is above -s_c, falls while below)"));
    for (name, unit, start, range, desc) in [
        (
            "traction.critical_slip",
            "1",
            0.3,
            (0.01, 0.99),
            "Critical slip magnitude s_c of the traction control (seed 004 convention: the limit acts below s = -s_c); chosen, not from a seed",
        ),
        (
            "traction.time_constant",
            "s",
            0.2,
            (1e-3, 100.0),
            "Time constant of the first-order lag through which each wheel's traction-control factor follows (1 + s)/(1 - s_c); chosen, not from a seed",
        ),
        (
            "traction.peak_friction",
            "1",
            0.5,
            (0.01, 5.0),
            "Peak traction coefficient mu_max of the feasibility check (the magic formula's peak D of seed 000 when known); assumed",
        ),
        (
            "slip.min_speed",
            "m/s",
            0.001,
            (1e-6, 1.0),
            "The slip estimate holds its last value (0 at the start) while both the travel and the circumferential speed are below this",
        ),
        (
            "path.lookahead",
            "m",
            1.0,
            (0.01, 100.0),
            "Pure-pursuit look-ahead distance along the course (Coulter 1992); chosen for the MER preset",
        ),
        (
            "steer.max_angle",
            "rad",
            0.6,
            (0.01, 1.5),
            "Largest corner steering angle; the commanded curvature is limited so that the inner front or rear wheel stays within it",
        ),
    ] {
        let v = Variable::real(n(&vars), name, Parameter, unit, start)
            .range(range.0, range.1)
            .describe(desc);
        vars.push(if unit == "rad" { v.display("deg") } else { v });
    }
    assert_eq!(n(&vars), vr::USED);
    for (name, unit, _, desc, get) in CUSTOM {
        vars.push(
            Variable::real(
                n(&vars),
                leak(format!("vehicle.used.{name}")),
                CalculatedParameter,
                unit,
                get(mer),
            )
            .describe(leak(format!(
                "{desc}: the value in use (the preset's, or the custom parameter)"
            ))),
        );
    }
    assert_eq!(n(&vars), vr::CHASSIS);
    for (name, unit, max, desc) in CHASSIS_IN {
        let v = Variable::real(n(&vars), name, Input, unit, 0.0)
            .range(-max, max)
            .describe(desc);
        vars.push(if unit == "rad" { v.display("deg") } else { v });
    }
    for w in WHEELS {
        for (name, unit, range, desc) in WHEEL_IN {
            let v = Variable::real(
                n(&vars),
                leak(format!("wheel.{w}.{name}")),
                Input,
                unit,
                0.0,
            )
            .range(range.0, range.1)
            .describe(leak(format!(
                "{desc} ({w} wheel; rover output wheel.{w}.{name})"
            )));
            vars.push(if unit == "rad" { v.display("deg") } else { v });
        }
    }
    assert_eq!(n(&vars), vr::TORQUE);
    for w in WHEELS {
        vars.push(Variable::real(n(&vars), leak(format!("cmd.torque.{w}")), Output, "N.m", 0.0)
            .describe(leak(format!("Motor torque command of the {w} wheel, positive driving forward, within +-tau_sat (connect to the rover input cmd.torque.{w}; rover motor.mode = torque)"))));
    }
    for w in STEERED {
        vars.push(Variable::real(n(&vars), leak(format!("cmd.steer.{w}")), Output, "rad", 0.0).display("deg")
            .describe(leak(format!("Steering command of the {w} corner wheel, positive turning its heading left (Ackermann, seed 003 eq. 1; connect to the rover input cmd.steer.{w})"))));
    }
    for (name, unit, desc) in STATUS {
        vars.push(Variable::real(n(&vars), name, Output, unit, 0.0).describe(desc));
    }
    for w in WHEELS {
        vars.push(Variable::real(n(&vars), leak(format!("ctl.slip.{w}")), Output, "1", 0.0)
            .describe(leak(format!("Estimated slip of the {w} wheel, seed 004 eq. 1 convention: negative when driving, -1 spinning in place (from r*spin_rate and the body velocity at the wheel along its heading)"))));
    }
    vars.push(Variable::boolean(n(&vars), "ctl.feasible", Output, true)
        .describe("Task feasibility (seed 000 slip estimator; the rule is ours): false while |ctl.traction_demand| > ctl.traction_available, or once the mean estimated slip of the wheels on the ground (normal force > 0) has stayed below -feasibility.slip_limit with the body's forward speed below |ctl.v_ref| for feasibility.hold_time"));
    vars.push(Variable::boolean(n(&vars), "ctl.goal_reached", Output, false)
        .describe("The goal is reached (latched): position mode within goal.tolerance of goal.distance after the move's duration; waypoints mode within goal.tolerance of the last waypoint; never in wheel_speed mode"));
    for w in WHEELS {
        vars.push(Variable::boolean(n(&vars), leak(format!("ctl.traction_limited.{w}")), Output, false)
            .describe(leak(format!("Traction control has reduced the torque limit of the {w} wheel: its factor is below {} (it was or is driving with slip below -traction.critical_slip)", rover_control::controller::LIMITED))));
    }
    assert_eq!(n(&vars), vr::GOAL_RELATIVE);
    vars.push(Variable::boolean(n(&vars), "goal.relative", Parameter, true)
        .describe("Position mode: the move starts at the chassis x measured at the first step (default); false: at goal.start_x (absolute moves)"));
    vars.push(
        Variable::real(n(&vars), "goal.wheel_speed_difference", Parameter, "rad/s", 0.0)
            .range(-200.0, 200.0)
            .describe("Wheel_speed mode: right minus left spin rate for skid steering (seed 004 EXP-2): left wheels goal.wheel_speed - difference/2, right wheels goal.wheel_speed + difference/2"),
    );
    vars.push(
        Variable::real(n(&vars), "feasibility.hold_time", Parameter, "s", 1.0)
            .range(0.0, 1e3)
            .describe("Task feasibility: how long the mean estimated slip of the wheels on the ground must stay below -feasibility.slip_limit with the body slower than |ctl.v_ref| before ctl.feasible goes false; chosen, not from a seed"),
    );
    assert_eq!(n(&vars), vr::CHASSIS_RATES);
    for (name, unit, max, desc) in [
        (
            "chassis.vz",
            "m/s",
            100.0,
            "Measured chassis velocity z, world frame (rover output chassis.vz); read for completeness, not used by the present laws",
        ),
        (
            "chassis.wx",
            "rad/s",
            100.0,
            "Measured roll rate, chassis frame (rover output chassis.wx); used for each wheel centre's velocity in the slip estimator",
        ),
        (
            "chassis.wy",
            "rad/s",
            100.0,
            "Measured pitch rate, chassis frame (rover output chassis.wy); used for each wheel centre's velocity in the slip estimator (a wheel below the chassis moves forward as the chassis pitches nose up)",
        ),
    ] {
        vars.push(
            Variable::real(n(&vars), name, Input, unit, 0.0)
                .range(-max, max)
                .describe(desc),
        );
    }
    vars.push(
        Variable::real(n(&vars), "vehicle.wheel_centre_z", Parameter, "m", mer.axle_z[1])
            .range(-10.0, 10.0)
            .describe("Wheel-centre z below (negative) the chassis reference point in the level pose, all axles, for the slip estimator's lever arms; used only with vehicle.preset = custom (start value: the mer preset's middle axle)"),
    );
    vars.push(
        Variable::real(n(&vars), "feasibility.slip_limit", Parameter, "1", 0.25)
            .range(0.01, 0.99)
            .describe("Task feasibility: the wheels count as spinning while their mean estimated slip is below -feasibility.slip_limit; chosen below the default traction.critical_slip 0.3, so that wheels the traction control holds at -s_c count as spinning; chosen, not from a seed"),
    );
    assert_eq!(n(&vars), vr::LEN);
    let enums = vec![
        EnumType {
            name: "ControllerMode",
            description: "What the controller does",
            items: vec![
                EnumItem {
                    name: "position",
                    value: 0,
                    description: "seed 000 double-PID trapezoid move along x",
                },
                EnumItem {
                    name: "wheel_speed",
                    value: 1,
                    description: "constant wheel speed, PI per wheel",
                },
                EnumItem {
                    name: "waypoints",
                    value: 2,
                    description: "pure pursuit on waypoints with Ackermann corner steering",
                },
            ],
        },
        fmu_common::enum_type(
            "VehiclePreset",
            "Where the vehicle facts come from",
            &[
                ("mer", "models/rover/mer.toml"),
                ("tohoku", "models/rover/tohoku.toml"),
                ("ed4060", "models/rover/ed4060.toml"),
                ("custom", "the vehicle.* parameters and pid.torque_limit"),
            ],
        ),
    ];
    ModelDescription::new(
        ModelInfo {
            model_name: "RoverController",
            model_identifier: "rover_controller",
            description: "Rover controller for closed-loop co-simulation with a rover FMU: seed 000 double-PID position/velocity control with anti-windup and torque saturation, torque allocation, slip estimator and task-feasibility flag, slip-based traction control, pure pursuit with Ackermann corner steering (seed 003 eq. 1), wheel-speed mode",
            version: env!("CARGO_PKG_VERSION"),
            author: "rover-fmu",
            start_time: 0.0,
            stop_time: 25.0,
            step_size: 0.01,
        },
        enums,
        vars,
    )
    .unwrap_or_else(|e| panic!("rover_controller variable table is invalid: {e}"))
}

/// The FMU model: the configured controller.
pub struct RoverControllerFmu {
    controller: Controller,
}

fn vehicle(values: &Values) -> Vehicle {
    let preset = values.integer(vr::PRESET);
    if preset == CUSTOM_PRESET {
        let c = |i: u32| values.real(vr::CUSTOM + i);
        Vehicle {
            wheel_radius: c(0),
            track_width: c(1),
            axle_x: [c(2), c(3), c(4)],
            torque_limit: c(5),
            axle_z: [values.real(vr::WHEEL_CENTRE_Z); 3],
        }
    } else {
        presets()[(preset - 1).clamp(0, 2) as usize]
    }
}

fn measurement(values: &Values) -> Measurement {
    let c = |i: u32| values.real(vr::CHASSIS + i);
    let w = |i: usize, k: u32| values.real(vr::WHEEL_IN + 3 * i as u32 + k);
    Measurement {
        x: c(0),
        y: c(1),
        yaw: c(2),
        roll: c(3),
        pitch: c(4),
        vx: c(5),
        vy: c(6),
        vz: values.real(vr::CHASSIS_RATES),
        wx: values.real(vr::CHASSIS_RATES + 1),
        wy: values.real(vr::CHASSIS_RATES + 2),
        wz: c(7),
        spin_rate: std::array::from_fn(|i| w(i, 0)),
        normal_force: std::array::from_fn(|i| w(i, 1)),
        contact_angle: std::array::from_fn(|i| w(i, 2)),
    }
}

fn config(values: &Values) -> Config {
    let mode = match values.integer(vr::MODE) {
        1 => Mode::WheelSpeed,
        2 => Mode::Waypoints,
        _ => Mode::Position,
    };
    let count = values
        .integer(vr::WAYPOINT_COUNT)
        .clamp(0, MAX_WAYPOINTS as i32) as u32;
    let waypoints = (0..count)
        .map(|k| {
            [
                values.real(vr::WAYPOINTS + 2 * k),
                values.real(vr::WAYPOINTS + 2 * k + 1),
            ]
        })
        .collect();
    let g = |i: u32| values.real(vr::GAINS + i);
    Config {
        mode,
        vehicle: vehicle(values),
        goal: Goal {
            distance: values.real(vr::GOAL_DISTANCE),
            start_x: values.real(vr::GOAL_START_X),
            relative: values.boolean(vr::GOAL_RELATIVE),
            speed: values.real(vr::GOAL_SPEED),
            accel: values.real(vr::GOAL_ACCEL),
            wheel_speed: values.real(vr::GOAL_WHEEL_SPEED),
            wheel_speed_difference: values.real(vr::GOAL_WHEEL_SPEED_DIFFERENCE),
            waypoints,
            tolerance: values.real(vr::GOAL_TOLERANCE),
        },
        position: Gains {
            kp: g(0),
            ki: g(1),
            kd: g(2),
        },
        velocity: Gains {
            kp: g(3),
            ki: g(4),
            kd: g(5),
        },
        wheel: Gains {
            kp: g(6),
            ki: g(7),
            kd: 0.0,
        },
        traction_control: values.boolean(vr::TRACTION_ENABLED),
        critical_slip: values.real(vr::CRITICAL_SLIP),
        traction_time_constant: values.real(vr::TRACTION_TIME_CONSTANT),
        peak_friction: values.real(vr::PEAK_FRICTION),
        feasibility_hold_time: values.real(vr::FEASIBILITY_HOLD_TIME),
        feasibility_slip: values.real(vr::FEASIBILITY_SLIP),
        slip_min_speed: values.real(vr::SLIP_MIN_SPEED),
        lookahead: values.real(vr::LOOKAHEAD),
        max_steer: values.real(vr::MAX_STEER),
    }
}

/// Settings that have no effect under the chosen switches (value differs
/// from its start value): custom vehicle parameters under a preset, goal
/// settings of another mode.
fn ignored(values: &Values, d: &ModelDescription) -> Vec<String> {
    let preset = values.integer(vr::PRESET);
    let mode = values.integer(vr::MODE);
    let mut out = Vec::new();
    let mut check = |range: std::ops::Range<u32>, why: &str| {
        for s in fmu_common::changed_from_start_in(values, d, range) {
            out.push(format!("{s} is ignored: {why}"));
        }
    };
    if preset != CUSTOM_PRESET {
        check(
            vr::CUSTOM..vr::CUSTOM + vr::CUSTOM_LEN,
            &format!(
                "vehicle.preset = {preset} takes the vehicle from its models/rover file; choose vehicle.preset = custom ({CUSTOM_PRESET}) to use it"
            ),
        );
    }
    if mode != 0 {
        check(
            vr::GOAL_DISTANCE..vr::GOAL_DISTANCE + 2,
            &format!("controller.mode = {mode} is not position (0)"),
        );
        check(
            vr::GAINS..vr::GAINS + 3,
            &format!("controller.mode = {mode} is not position (0)"),
        );
    }
    if mode != 1 {
        check(
            vr::GOAL_WHEEL_SPEED..vr::GOAL_WHEEL_SPEED + 1,
            &format!("controller.mode = {mode} is not wheel_speed (1)"),
        );
        check(
            vr::GAINS + 6..vr::GAINS + 8,
            &format!("controller.mode = {mode} is not wheel_speed (1)"),
        );
    }
    if mode != 2 {
        check(
            vr::WAYPOINT_COUNT..vr::GAINS,
            &format!("controller.mode = {mode} is not waypoints (2)"),
        );
        check(
            vr::LOOKAHEAD..vr::MAX_STEER + 1,
            &format!("controller.mode = {mode} is not waypoints (2)"),
        );
    }
    out
}

impl Model for RoverControllerFmu {
    type State = State;

    fn description() -> &'static ModelDescription {
        static D: OnceLock<ModelDescription> = OnceLock::new();
        D.get_or_init(description)
    }

    fn notices(values: &Values) -> Vec<String> {
        ignored(values, Self::description())
    }

    fn build(values: &Values, _env: &Environment) -> Result<Self, ModelError> {
        let controller = Controller::new(config(values)).map_err(|e| {
            let name = match e.name.as_str() {
                "wheel radius" => "vehicle.wheel_radius",
                "track width" => "vehicle.track_width",
                "torque limit" => "pid.torque_limit",
                "axle x" => "vehicle.front_axle_x, vehicle.middle_axle_x, vehicle.rear_axle_x",
                other => other,
            };
            ModelError::out_of_range(name, &e.value, &e.rule)
        })?;
        Ok(RoverControllerFmu { controller })
    }

    fn initial_state(&self, _values: &Values, start_time: f64) -> Result<State, ModelError> {
        Ok(self.controller.initial_state(start_time))
    }

    fn do_step(
        &self,
        state: &mut State,
        values: &Values,
        t: f64,
        h: f64,
    ) -> Result<(), ModelError> {
        self.controller.step(state, &measurement(values), t, h);
        Ok(())
    }

    fn outputs(&self, state: &State, values: &mut Values) -> Result<(), ModelError> {
        let o = &state.output;
        for i in 0..6 {
            values.set_real(vr::TORQUE + i as u32, o.torque[i]);
            values.set_real(vr::SLIP + i as u32, o.slip[i]);
            values.set_boolean(vr::TRACTION_LIMITED + i as u32, o.traction_limited[i]);
        }
        for k in 0..4 {
            values.set_real(vr::STEER + k as u32, o.steer[k]);
        }
        for (i, x) in [
            o.x_ref,
            o.v_ref,
            o.position_error,
            o.traction_demand,
            o.traction_available,
            o.path_error,
            o.curvature,
        ]
        .into_iter()
        .enumerate()
        {
            values.set_real(vr::STATUS + i as u32, x);
        }
        values.set_boolean(vr::FEASIBLE, o.feasible);
        values.set_boolean(vr::GOAL_REACHED, o.goal_reached);
        let v = self.controller.config().vehicle;
        for (i, (_, _, _, _, get)) in CUSTOM.iter().enumerate() {
            values.set_real(vr::USED + i as u32, get(&v));
        }
        Ok(())
    }
}

fmi2::export_fmu!(crate::RoverControllerFmu);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variable_table_is_valid_and_complete() {
        let d = RoverControllerFmu::description();
        assert_eq!(d.variables.len() as u32, vr::LEN);
        assert!(d.xml().contains("modelIdentifier=\"rover_controller\""));
        for name in [
            "chassis.wz",
            "wheel.right_rear.contact_angle",
            "cmd.torque.left_middle",
            "cmd.steer.right_rear",
            "ctl.slip.left_front",
            "ctl.traction_limited.right_rear",
            "goal.waypoint[15].y",
            "vehicle.used.torque_limit",
        ] {
            assert!(d.by_name(name).is_some(), "{name}");
        }
    }

    #[test]
    fn preset_geometry_is_the_rover_files_level_pose() {
        // MER file comments: wheel centres at x = +0.70, 0.0, -0.70 m
        let mer = presets()[0];
        assert!((mer.axle_x[0] - 0.70).abs() < 1e-3, "{:?}", mer.axle_x);
        assert!(mer.axle_x[1].abs() < 1e-3, "{:?}", mer.axle_x);
        assert!((mer.axle_x[2] + 0.70).abs() < 1e-3, "{:?}", mer.axle_x);
        assert_eq!(
            (mer.wheel_radius, mer.track_width, mer.torque_limit),
            (0.125, 1.2, 40.0)
        );
        for v in presets() {
            assert!(
                v.axle_x[0] > v.axle_x[1] && v.axle_x[1] > v.axle_x[2],
                "{v:?}"
            );
            // the wheel centres hang below the chassis centre of mass
            assert!(v.axle_z.iter().all(|z| *z < 0.0), "{v:?}");
        }
    }
}

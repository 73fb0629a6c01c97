//! Rover parameters: geometry, masses, joints, contact, motors, numerics.
//!
//! Deserialized from TOML ([`RoverParams::from_toml_str`]) and validated.
//! All values SI (m, kg, kg·m², N·m·s/rad, rad). Angles are radians; the
//! parameter files give the degrees in comments.

use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

use crate::RoverError;

/// Which end of the rocker carries a wheel directly; the bogie is on the
/// other end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RockerWheel {
    /// Rocker wheel in front, bogie at the rear (MER, seed 002 Fig. 15–16:
    /// wheel 1 on the rocker meets the wall first).
    Front,
    /// Rocker wheel at the rear, bogie in front.
    Rear,
}

/// Suspension geometry in the level pose (all joint angles zero), in the
/// chassis frame: origin at the chassis centre of mass, `x` forward, `y` left,
/// `z` up. The names follow seed 000 ("Kinematics": `l1`, `lb`, `l2`, `γ`,
/// `β`); each rocker's two arms make `γ/2` with the downward vertical, each
/// bogie's two arms make `β/2` with it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Rocker pivot (differential axis) `x` in the chassis frame, m.
    pub pivot_x: f64,
    /// Rocker pivot `z` in the chassis frame, m.
    pub pivot_z: f64,
    /// Lateral distance between left and right wheel centres (and the
    /// rocker/bogie planes), m.
    pub track_width: f64,
    /// Rocker arm from the pivot to the rocker wheel centre, m (seed 000 `l1`).
    pub l1: f64,
    /// Rocker arm from the pivot to the bogie pivot, m (seed 000 `lb`).
    pub lb: f64,
    /// Included angle between the two rocker arms, rad (seed 000 `γ`).
    pub gamma: f64,
    /// Bogie arm from the bogie pivot to each bogie wheel centre, m (seed 000 `l2`).
    pub l2: f64,
    /// Included angle between the two bogie arms, rad (seed 000 `β`).
    pub beta: f64,
    /// Which end of the rocker holds a wheel.
    pub rocker_wheel: RockerWheel,
    /// Wheel radius, m.
    pub wheel_radius: f64,
    /// Wheel width, m.
    pub wheel_width: f64,
}

/// Mass properties of one rigid body. The inertia is about the body's centre
/// of mass along the chassis axes in the level pose (`[Ixx, Iyy, Izz]`,
/// products of inertia neglected).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Mass, kg.
    pub mass: f64,
    /// Principal moments of inertia about the centre of mass, kg·m².
    pub inertia: [f64; 3],
}

/// A link (rocker or bogie): mass properties and centre of mass relative to
/// its pivot in the level pose (`[dx, dz]` in the chassis x–z plane).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Link {
    /// Mass, kg.
    pub mass: f64,
    /// Principal moments of inertia about the centre of mass, kg·m².
    pub inertia: [f64; 3],
    /// Centre of mass relative to the link's pivot, `[dx, dz]`, m.
    pub com: [f64; 2],
}

/// A wheel: mass, spin inertia (about the axle) and transverse inertia.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wheel {
    /// Mass of one wheel (with hub and motor rotor), kg.
    pub mass: f64,
    /// Moment of inertia about the axle, kg·m².
    pub spin_inertia: f64,
    /// Moment of inertia about a diameter, kg·m².
    pub transverse_inertia: f64,
}

/// Viscous joint damping, N·m·s/rad (0 = ideal joint).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Damping {
    /// Differential (rocker) joint, on the differential angle rate.
    pub differential: f64,
    /// Rocker–bogie joints.
    pub bogie: f64,
    /// Wheel bearings (spin).
    pub wheel: f64,
}

/// Contact data the FMU layer uses to build the contact model (the rover
/// itself takes any `contact::ContactModel`): the normal compliance of seed 004
/// eq. (3) / seed 002 §7 and a friction coefficient.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactParams {
    /// Normal stiffness Kw, N/m.
    pub stiffness: f64,
    /// Normal damping Dw, N·s/m.
    pub damping: f64,
    /// Friction coefficient (Coulomb / Pacejka peak), dimensionless.
    pub friction: f64,
}

/// How the wheel inputs are interpreted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DriveMode {
    /// Inputs are motor torques, N·m (clipped at ±`torque_limit`).
    Torque,
    /// Inputs are commanded wheel speeds, rad/s, tracked by a PI controller
    /// `τ = kp·e + ki·∫e`, `e = ω_cmd − ω`, clipped at ±`torque_limit`, with
    /// conditional integration (anti-windup).
    Speed,
}

/// How the two rockers are joined to the chassis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Differential {
    /// The differential of seed 002 §5: the rockers turn by `+δ` and `−δ`
    /// relative to the chassis (one degree of freedom), so the chassis pitch
    /// is the mean of the two rocker pitches.
    #[default]
    Coupled,
    /// No differential, rockers locked to the chassis: `δ` is held at its
    /// value after settling (zero on level ground) and the suspension keeps
    /// only the two bogie joints — the "rigid" comparison of seed 002
    /// §7.5.1 ("without the differential this difference would increase").
    /// Free, uncoupled rockers are not offered: without a differential or a
    /// lock nothing holds the chassis pitch about the rocker axle — an
    /// inverted pendulum for the Tohoku (centre of mass 30 mm above the
    /// axle) and MER (100 mm) sets, neutral for ED4060 (on the axle) — so
    /// the chassis would fall over rather than show the load sharing.
    Locked,
}

/// Wheel drive motors (seed 000 "Force analysis": torque limit `|r·T| ≤ τsat`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motor {
    /// Input interpretation.
    pub mode: DriveMode,
    /// Torque limit τsat, N·m (> 0).
    pub torque_limit: f64,
    /// Proportional gain of the speed loop, N·m·s/rad (≥ 0).
    pub kp: f64,
    /// Integral gain of the speed loop, N·m/rad (≥ 0).
    pub ki: f64,
}

/// Failure thresholds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// |roll| or |pitch| above this ends the run with `TippedOver`, rad.
    pub max_tilt: f64,
}

/// Largest `numerics.max_step` with fixed steps (`numerics.rtol = 0`), s:
/// fixed 10 ms steps already tip the rover over in 7 runs of the
/// robustness sweep (`examples/robustness.rs`); nothing checks a step
/// beyond it.
pub const MAX_FIXED_STEP: f64 = 0.01;

/// Largest `numerics.max_step` under the step-size control
/// (`numerics.rtol > 0`), s. The control shortens the step wherever the
/// error estimate asks, and within one communication step the internal
/// steps never go past the communication point, so the bound matters only
/// at communication intervals above 10 ms: there, on smooth ground, the
/// steps grow past 10 ms (crate docs, "Steps past 10 ms": what that does to
/// the accuracy, the robustness sweep at 100 ms calls; the benchmark against
/// MuJoCo at a 100 ms interval is in the README).
pub const MAX_CONTROLLED_STEP: f64 = 0.1;

/// Internal integrator settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Numerics {
    /// Largest internal step, s. With fixed steps (`rtol = 0`) a
    /// communication step `H` is split into `ceil(H / max_step)` equal steps
    /// (`0 < max_step ≤` [`MAX_FIXED_STEP`]); with error control
    /// (`rtol > 0`) it bounds the controlled step (`0 < max_step ≤`
    /// [`MAX_CONTROLLED_STEP`]).
    pub max_step: f64,
    /// Relative tolerance of the step-size control on every velocity
    /// (dimensionless, `0 ≤ rtol ≤ 0.1`); 0 (the default when a parameter
    /// file leaves it out; the MTV preset) keeps fixed steps of `max_step`;
    /// the MER, Tohoku and ED4060 presets use 1e-4. See the crate docs,
    /// "Numerics", "Step-size control".
    #[serde(default)]
    pub rtol: f64,
    /// Absolute tolerance on the chassis linear velocity, m/s (`> 0`).
    #[serde(default = "default_atol_linear")]
    pub atol_linear: f64,
    /// Absolute tolerance on the chassis angular velocity, rad/s (`> 0`).
    #[serde(default = "default_atol_angular")]
    pub atol_angular: f64,
    /// Absolute tolerance on the differential and bogie rates, rad/s (`> 0`).
    #[serde(default = "default_atol_joint")]
    pub atol_joint: f64,
    /// Absolute tolerance on the wheel spin rates, rad/s (`> 0`).
    #[serde(default = "default_atol_spin")]
    pub atol_spin: f64,
    /// Smallest controlled step, s (`1e-9 ≤ min_step ≤ 0.01`; the control
    /// uses `min(min_step, event_step, max_step)`): a step that the error
    /// control would make smaller ends the run with
    /// [`crate::RoverError::StepTooSmall`] instead of stalling.
    #[serde(default = "default_min_step")]
    pub min_step: f64,
    /// Controlled step right after the set of active contacts changed (and
    /// at the first step), s (`1e-9 ≤ event_step ≤ 0.01`; capped by
    /// `max_step`); the error control grows it from there.
    #[serde(default = "default_event_step")]
    pub event_step: f64,
    /// Largest number of internal steps one contact Jacobian (the contact
    /// part of `∂f/∂u`, `∂f/∂q`, from finite differences) is reused for
    /// (simplified-Newton / W-method, see the crate docs); 1 refreshes it at
    /// every step. Default 1 (`1 ≤ n ≤ 1000`). The error-controlled step
    /// (`rtol > 0`) reuses it only while it runs at `max_step` (at least
    /// 10 ms for a `max_step` above that) and no
    /// contact normal turned by more than `jacobian_angle` (crate docs,
    /// "Step-size control").
    #[serde(default = "default_jacobian_reuse")]
    pub jacobian_reuse: u32,
    /// Relative change of a contact's normal force or of its slip speed
    /// scale `max(|rω|, |v_x|)` since the last refresh that forces a fresh
    /// contact Jacobian before `jacobian_reuse` steps are up. Default 0.2
    /// (`0 < tol ≤ 1`).
    #[serde(default = "default_jacobian_tolerance")]
    pub jacobian_tolerance: f64,
    /// Largest angle, rad, a contact's normal (in the chassis frame) may
    /// have turned since the last refresh before the error-controlled step
    /// forms a fresh contact Jacobian (the Jacobian's force directions are
    /// the contact frame's). Default 0.001 (`0 < angle <= 1`; tuned, crate
    /// docs "Step-size control"); not used by fixed steps.
    #[serde(default = "default_jacobian_angle")]
    pub jacobian_angle: f64,
    /// Largest change, rad, of the differential and bogie angles since the
    /// error-controlled step formed its iteration matrix `M − h(D + C) −
    /// h²K` for a later step with the same kept contact Jacobian, the same
    /// `h`, `D` and steering to reuse that matrix and its factorization
    /// (the mass matrix depends on these angles and the steering only; crate
    /// docs, "Step-size control"). Default 1e-6 (`0 ≤ tol ≤ 1e-3`); 0 forms
    /// it at every step. Not used by fixed steps.
    #[serde(default = "default_iteration_joint_tolerance")]
    pub iteration_joint_tolerance: f64,
    /// Largest estimated error of a contact's penetration over one
    /// error-controlled step from the ground's curvature, as a share of
    /// that penetration (or of the mean penetration of the active contacts,
    /// whichever is larger): for the linear compliance of the Pacejka,
    /// Coulomb and Yoshida laws, the share of the wheel's normal force the
    /// outputs miss at the step's end. Dimensionless, `0 ≤ tol ≤ 1`; 0 (the
    /// default) leaves it out. The estimate `½ θ |Δc_t|` (θ the angle a
    /// contact's ground normal turned over the step, `Δc_t` the wheel
    /// centre's travel along the ground) limits the next step to
    /// `0.9 h √(tol / defect)`; needs the step-size control (`rtol > 0`).
    /// Meant for steps past 10 ms on undulating ground (crate docs, "Steps
    /// past 10 ms": 0.02 keeps MER's wheel loads on the 2 cm / 1 m sinusoid
    /// at 100 ms calls within 3.7 % of fixed 1 ms steps, against 57 %
    /// without it).
    #[serde(default)]
    pub load_tolerance: f64,
}

fn default_atol_linear() -> f64 {
    1e-3
}

fn default_atol_angular() -> f64 {
    1e-3
}

fn default_atol_joint() -> f64 {
    1e-3
}

fn default_atol_spin() -> f64 {
    1e-2
}

fn default_min_step() -> f64 {
    1e-6
}

fn default_event_step() -> f64 {
    1e-3
}

fn default_jacobian_reuse() -> u32 {
    1
}

fn default_jacobian_tolerance() -> f64 {
    0.2
}

fn default_jacobian_angle() -> f64 {
    0.001
}

fn default_iteration_joint_tolerance() -> f64 {
    1e-6
}

/// Every parameter of a rocker-bogie rover.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoverParams {
    /// Name of the parameter set.
    pub name: String,
    /// Gravitational acceleration, m/s² (> 0).
    pub gravity: f64,
    /// Suspension geometry.
    pub geometry: Geometry,
    /// Chassis (body with the differential).
    pub chassis: Body,
    /// One rocker.
    pub rocker: Link,
    /// One bogie.
    pub bogie: Link,
    /// One wheel.
    pub wheel: Wheel,
    /// Joint damping.
    pub damping: Damping,
    /// Contact data for the contact model.
    pub contact: ContactParams,
    /// Drive motors.
    pub motor: Motor,
    /// Failure thresholds.
    pub limits: Limits,
    /// Integrator.
    pub numerics: Numerics,
    /// Rocker coupling (`differential = "coupled"` when absent).
    #[serde(default)]
    pub differential: Differential,
}

fn check(name: &'static str, value: f64, ok: bool, rule: &'static str) -> Result<(), RoverError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(RoverError::InvalidParameter { name, value, rule })
    }
}

fn check_inertia(name: &'static str, i: [f64; 3]) -> Result<(), RoverError> {
    for v in i {
        check(name, v, v > 0.0, "each principal moment > 0 kg m^2")?;
    }
    // triangle inequality of principal moments of a rigid body
    let [a, b, c] = i;
    let ok = a <= b + c + 1e-12 && b <= a + c + 1e-12 && c <= a + b + 1e-12;
    check(
        name,
        a.max(b).max(c),
        ok,
        "principal moments must satisfy the triangle inequality",
    )
}

impl RoverParams {
    /// Parses and validates a TOML parameter set.
    pub fn from_toml_str(text: &str) -> Result<Self, RoverError> {
        let p: RoverParams = toml::from_str(text).map_err(|e| RoverError::Toml(e.to_string()))?;
        p.validate()?;
        Ok(p)
    }

    /// Checks every parameter against its physical range.
    pub fn validate(&self) -> Result<(), RoverError> {
        check(
            "gravity",
            self.gravity,
            self.gravity > 0.0 && self.gravity < 100.0,
            "0 < g < 100 m/s^2",
        )?;
        let g = &self.geometry;
        check("geometry.pivot_x", g.pivot_x, true, "finite")?;
        check("geometry.pivot_z", g.pivot_z, true, "finite")?;
        check(
            "geometry.track_width",
            g.track_width,
            g.track_width > g.wheel_width,
            "> wheel_width m",
        )?;
        check("geometry.l1", g.l1, g.l1 > 0.0, "> 0 m")?;
        check("geometry.lb", g.lb, g.lb > 0.0, "> 0 m")?;
        check("geometry.l2", g.l2, g.l2 > 0.0, "> 0 m")?;
        check(
            "geometry.gamma",
            g.gamma,
            g.gamma > 0.0 && g.gamma < PI,
            "0 < gamma < pi rad",
        )?;
        check(
            "geometry.beta",
            g.beta,
            g.beta > 0.0 && g.beta < PI,
            "0 < beta < pi rad",
        )?;
        check(
            "geometry.wheel_radius",
            g.wheel_radius,
            g.wheel_radius > 0.0,
            "> 0 m",
        )?;
        check(
            "geometry.wheel_width",
            g.wheel_width,
            g.wheel_width > 0.0,
            "> 0 m",
        )?;
        check(
            "chassis.mass",
            self.chassis.mass,
            self.chassis.mass > 0.0,
            "> 0 kg",
        )?;
        check_inertia("chassis.inertia", self.chassis.inertia)?;
        for (name, link) in [("rocker", &self.rocker), ("bogie", &self.bogie)] {
            let (m, i, c) = match name {
                "rocker" => ("rocker.mass", "rocker.inertia", "rocker.com"),
                _ => ("bogie.mass", "bogie.inertia", "bogie.com"),
            };
            check(m, link.mass, link.mass > 0.0, "> 0 kg")?;
            check_inertia(i, link.inertia)?;
            for v in link.com {
                check(c, v, true, "finite")?;
            }
        }
        let w = &self.wheel;
        check("wheel.mass", w.mass, w.mass > 0.0, "> 0 kg")?;
        let r = g.wheel_radius;
        check(
            "wheel.spin_inertia",
            w.spin_inertia,
            w.spin_inertia > 0.0 && w.spin_inertia <= w.mass * r * r * (1.0 + 1e-9),
            "0 < I_spin <= m r^2 (a ring) kg m^2",
        )?;
        check(
            "wheel.transverse_inertia",
            w.transverse_inertia,
            w.transverse_inertia > 0.0,
            "> 0 kg m^2",
        )?;
        let d = &self.damping;
        check(
            "damping.differential",
            d.differential,
            d.differential >= 0.0,
            ">= 0 N m s/rad",
        )?;
        check("damping.bogie", d.bogie, d.bogie >= 0.0, ">= 0 N m s/rad")?;
        check("damping.wheel", d.wheel, d.wheel >= 0.0, ">= 0 N m s/rad")?;
        let c = &self.contact;
        check(
            "contact.stiffness",
            c.stiffness,
            c.stiffness > 0.0 && c.stiffness <= 1e9,
            "0 < Kw <= 1e9 N/m",
        )?;
        check(
            "contact.damping",
            c.damping,
            c.damping >= 0.0 && c.damping <= 1e7,
            "0 <= Dw <= 1e7 N s/m",
        )?;
        check(
            "contact.friction",
            c.friction,
            c.friction >= 0.0 && c.friction <= 20.0,
            "0 <= mu <= 20",
        )?;
        let m = &self.motor;
        check(
            "motor.torque_limit",
            m.torque_limit,
            m.torque_limit > 0.0,
            "> 0 N m",
        )?;
        check("motor.kp", m.kp, m.kp >= 0.0, ">= 0 N m s/rad")?;
        check("motor.ki", m.ki, m.ki >= 0.0, ">= 0 N m/rad")?;
        check(
            "limits.max_tilt",
            self.limits.max_tilt,
            self.limits.max_tilt > 0.0 && self.limits.max_tilt <= FRAC_PI_2,
            "0 < max_tilt <= pi/2 rad",
        )?;
        let nm = &self.numerics;
        check(
            "numerics.rtol",
            nm.rtol,
            (0.0..=0.1).contains(&nm.rtol),
            "0 <= rtol <= 0.1 (0: fixed steps of max_step)",
        )?;
        let (bound, rule) = if nm.rtol > 0.0 {
            (
                MAX_CONTROLLED_STEP,
                "0 < max_step <= 0.1 s under the step-size control (numerics.rtol > 0)",
            )
        } else {
            (
                MAX_FIXED_STEP,
                "0 < max_step <= 0.01 s with fixed steps (numerics.rtol = 0; up to 0.1 s with rtol > 0)",
            )
        };
        check(
            "numerics.max_step",
            nm.max_step,
            nm.max_step > 0.0 && nm.max_step <= bound,
            rule,
        )?;
        for (name, v) in [
            ("numerics.atol_linear", nm.atol_linear),
            ("numerics.atol_angular", nm.atol_angular),
            ("numerics.atol_joint", nm.atol_joint),
            ("numerics.atol_spin", nm.atol_spin),
        ] {
            check(
                name,
                v,
                v > 0.0 && v <= 100.0,
                "0 < atol <= 100 (m/s or rad/s)",
            )?;
        }
        check(
            "numerics.min_step",
            nm.min_step,
            (1e-9..=0.01).contains(&nm.min_step),
            "1e-9 s <= min_step <= 0.01 s",
        )?;
        check(
            "numerics.event_step",
            nm.event_step,
            (1e-9..=0.01).contains(&nm.event_step),
            "1e-9 s <= event_step <= 0.01 s",
        )?;
        let reuse = self.numerics.jacobian_reuse;
        check(
            "numerics.jacobian_reuse",
            f64::from(reuse),
            (1..=1000).contains(&reuse),
            "1 <= jacobian_reuse <= 1000 internal steps",
        )?;
        check(
            "numerics.jacobian_tolerance",
            self.numerics.jacobian_tolerance,
            self.numerics.jacobian_tolerance > 0.0 && self.numerics.jacobian_tolerance <= 1.0,
            "0 < jacobian_tolerance <= 1",
        )?;
        check(
            "numerics.jacobian_angle",
            self.numerics.jacobian_angle,
            self.numerics.jacobian_angle > 0.0 && self.numerics.jacobian_angle <= 1.0,
            "0 < jacobian_angle <= 1 rad",
        )?;
        check(
            "numerics.iteration_joint_tolerance",
            self.numerics.iteration_joint_tolerance,
            (0.0..=1e-3).contains(&self.numerics.iteration_joint_tolerance),
            "0 <= iteration_joint_tolerance <= 1e-3 rad",
        )?;
        let load = self.numerics.load_tolerance;
        check(
            "numerics.load_tolerance",
            load,
            (0.0..=1.0).contains(&load),
            "0 <= load_tolerance <= 1 (0: off)",
        )?;
        check(
            "numerics.load_tolerance",
            load,
            load == 0.0 || self.numerics.rtol > 0.0,
            "0 with fixed steps (numerics.rtol = 0): the curvature limit acts on the controlled step only",
        )?;
        Ok(())
    }

    /// Total mass of the rover, kg.
    pub fn total_mass(&self) -> f64 {
        self.chassis.mass + 2.0 * self.rocker.mass + 2.0 * self.bogie.mass + 6.0 * self.wheel.mass
    }
}

//! The rover controller: the laws of this crate composed per mode.
//!
//! Sampled-data controller: [`Controller::step`] reads the measurements at
//! `t`, evaluates the law with the reference at `t` and stores the command;
//! the FMU outputs it for the next interval (one communication step of
//! computation delay, the same whatever the co-simulation master does).
//!
//! * [`Mode::Position`]: seed 000's double PID ("Control law"):
//!   `e = x_ref − x`, `u = PID₁(e)`, `ε = v_ref − v + u`, `T = PID₂(ε)`,
//!   `(x_ref, v_ref)` the [`crate::trapezoid`] move along world `x`, `v` the
//!   world `x` speed. `PID₂` saturates at the traction the wheels' torque
//!   limits can give and integrates conditionally ([`crate::pid`]); `PID₁`
//!   holds its integral while `PID₂` is saturated the same way (cascade
//!   anti-windup). `T` goes to the wheels by [`crate::allocate`].
//!   The seed's law is 2-D (`e, u, ε, T` have x and z components, seed 000
//!   "Control law" and "Force analysis"); only the x loop is built here: the
//!   rover FMU takes wheel torques only, and a z traction `T_z` (the
//!   `Σ (τ_i/r) sin α_i` row of the force balance) is not commanded or
//!   allocated. `goal.relative` (default) starts the move at the chassis x
//!   measured at the first step; otherwise at `goal.start_x`.
//! * [`Mode::WheelSpeed`]: each wheel's torque is `PI(ω* − ω_i)` within its
//!   torque limit (seed 004 EXP-1: all wheels commanded to a constant speed;
//!   `goal.wheel_speed_difference` Δ gives the left side `ω* − Δ/2` and the
//!   right side `ω* + Δ/2`, skid steering as in seed 004 EXP-2). With
//!   traction control on, each wheel's setpoint magnitude `w_i` is a state
//!   that moves towards `|ω*|` at the rate
//!   `ẇ_i = (a / r) clamp((s_i + s_c) / s_c, −1, 1)` (`a = goal.accel`),
//!   kept in `[0, |ω*|]`: it rises while the wheel slips less than `s_c` and
//!   falls while it slips more, whatever the body speed (an integral slip
//!   regulator; OUR law). It starts at 0 (a ramp from rest).
//! * [`Mode::Waypoints`]: pure pursuit on the waypoint polyline → curvature
//!   → corner steering ([`crate::steering`]); the speed along the heading is
//!   tracked by `PID₂` towards `v_ref = min(v_goal, a t, √(2 a s_rem))`
//!   (`s_rem` the arc length left), stopping at the last waypoint.
//!
//! In every mode the slip of each wheel is estimated ([`crate::slip`]), the
//! task-feasibility flag computed (OUR rule, seed 000 says only "Slip
//! estimator checks for task feasibility"): the task is infeasible while
//! the force rule fails (`|T_demand| > T_avail`, with `T_demand` the
//! unsaturated `PID₂` output, or `Σ τ_i/r` of the unsaturated wheel PIs), or
//! once the driven wheels on the ground (normal force > 0) have had a mean estimated slip below `−s_f`
//! (`feasibility.slip_limit`, 0.25 chosen: below `s_c`, so that wheels the
//! traction control holds at `−s_c` count as spinning) with the body's forward
//! speed below `|v_ref|` for at least `feasibility.hold_time`; and, with
//! traction control on, each wheel's torque limit scaled by a factor that
//! follows [`crate::traction_factor`] through a first-order lag of time
//! constant `T_tc` (`f_(k+1) = f* + (f_k − f*) e^(−h/T_tc)`): without the lag
//! the torque cut and the wheel's fast spin-down make a relay-like limit
//! cycle (seen on Bekker–Wong soil in a closed loop with the MER rover).

use serde::{Deserialize, Serialize};

use crate::allocation::{allocate, saturate};
use crate::pid::{Gains, Pid, PidState};
use crate::reference::{trapezoid, trapezoid_duration};
use crate::slip::{
    BodyMotion, feasible, slip_ratio, traction_available, traction_factor, wheel_ground_speeds,
};
use crate::steering::{Path, SteerGeometry, pursuit_curvature};

/// Wheel names in the order of every per-wheel array.
pub const WHEELS: [&str; 6] = [
    "left_front",
    "left_middle",
    "left_rear",
    "right_front",
    "right_middle",
    "right_rear",
];
/// Steered corner wheels, in the order of [`Output::steer`].
pub const STEERED: [&str; 4] = ["left_front", "left_rear", "right_front", "right_rear"];
/// Index in [`WHEELS`] of each [`STEERED`] wheel.
pub const STEERED_INDEX: [usize; 4] = [0, 2, 3, 5];

/// A wheel counts as traction-limited while its torque-limit factor is below
/// this (the lagged factor returns to 1 only asymptotically).
pub const LIMITED: f64 = 0.999;

/// A configuration value outside what the controller can use.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{name} = {value} is not allowed: {rule}")]
pub struct ConfigError {
    /// The setting (named as the FMU variable).
    pub name: String,
    /// Its value.
    pub value: String,
    /// The rule it breaks.
    pub rule: String,
}

fn bad(name: &str, value: impl std::fmt::Display, rule: &str) -> ConfigError {
    ConfigError {
        name: name.into(),
        value: value.to_string(),
        rule: rule.into(),
    }
}

/// What the controller does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Seed 000 trapezoid move along x with the double PID.
    Position,
    /// Constant wheel speed with a PI per wheel.
    WheelSpeed,
    /// Path following on waypoints.
    Waypoints,
}

/// The vehicle facts the controller needs (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    /// Wheel radius r, m.
    pub wheel_radius: f64,
    /// Lateral distance between left and right wheel centres B, m.
    pub track_width: f64,
    /// Wheel-centre x of the front, middle and rear axles relative to the
    /// chassis reference point (the pose the rover reports), m.
    pub axle_x: [f64; 3],
    /// Motor torque limit τ_sat, N·m.
    pub torque_limit: f64,
    /// Wheel-centre z of the front, middle and rear axles relative to the
    /// chassis reference point (level pose, chassis frame), m.
    pub axle_z: [f64; 3],
}

/// The goal.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// Position mode: move distance along x, m.
    pub distance: f64,
    /// Position mode: x at the start of the move, m (with `relative` off).
    pub start_x: f64,
    /// Position mode: the move starts at the x measured at the first step.
    pub relative: bool,
    /// Top speed (position and waypoints modes), m/s.
    pub speed: f64,
    /// Acceleration of the reference (position and waypoints modes), m/s².
    pub accel: f64,
    /// Wheel-speed mode: commanded spin rate, rad/s (mean of the sides).
    pub wheel_speed: f64,
    /// Wheel-speed mode: right minus left spin rate, rad/s.
    pub wheel_speed_difference: f64,
    /// Waypoints mode: the course, world x/y, m.
    pub waypoints: Vec<[f64; 2]>,
    /// Distance to the goal under which it counts as reached, m.
    pub tolerance: f64,
}

/// Everything the controller is configured with.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// What it does.
    pub mode: Mode,
    /// The vehicle.
    pub vehicle: Vehicle,
    /// The goal.
    pub goal: Goal,
    /// Position loop gains (PID₁).
    pub position: Gains,
    /// Velocity loop gains (PID₂), N per m/s.
    pub velocity: Gains,
    /// Wheel-speed PI gains, N·m per rad/s.
    pub wheel: Gains,
    /// Traction control on/off.
    pub traction_control: bool,
    /// Critical slip magnitude s_c ∈ (0, 1).
    pub critical_slip: f64,
    /// Time constant of the traction-control factor's first-order lag, s.
    pub traction_time_constant: f64,
    /// Peak traction coefficient μ_max for the feasibility check.
    pub peak_friction: f64,
    /// How long the driven wheels must spin (slip below `−s_c`, body slower
    /// than its reference) before the task counts as infeasible, s.
    pub feasibility_hold_time: f64,
    /// Slip magnitude beyond which the wheels count as spinning for the
    /// feasibility rule, in (0, 1).
    pub feasibility_slip: f64,
    /// Below this speed (both speeds) the slip estimate holds its last
    /// value, m/s.
    pub slip_min_speed: f64,
    /// Pure-pursuit look-ahead distance, m.
    pub lookahead: f64,
    /// Largest corner steering angle, rad.
    pub max_steer: f64,
}

/// The measurements (the rover's outputs), SI, world frame unless noted.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Measurement {
    /// Chassis x, m.
    pub x: f64,
    /// Chassis y, m.
    pub y: f64,
    /// Yaw, rad.
    pub yaw: f64,
    /// Roll, rad (not used by the present laws).
    pub roll: f64,
    /// Pitch, rad (the wheels' travel speed along a slope is the horizontal
    /// speed over cos pitch).
    pub pitch: f64,
    /// Velocity x, m/s.
    pub vx: f64,
    /// Velocity y, m/s.
    pub vy: f64,
    /// Velocity z, m/s (not used by the present laws).
    pub vz: f64,
    /// Roll rate (chassis x), rad/s.
    pub wx: f64,
    /// Pitch rate (chassis y), rad/s.
    pub wy: f64,
    /// Yaw rate (chassis z), rad/s.
    pub wz: f64,
    /// Wheel spin rates, rad/s.
    pub spin_rate: [f64; 6],
    /// Wheel normal forces, N.
    pub normal_force: [f64; 6],
    /// Wheel contact angles, rad.
    pub contact_angle: [f64; 6],
}

/// What the controller outputs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Output {
    /// Wheel torque commands, N·m.
    pub torque: [f64; 6],
    /// Corner steering commands ([`STEERED`] order), rad.
    pub steer: [f64; 4],
    /// Position reference (mode-dependent, see the FMU docs), m.
    pub x_ref: f64,
    /// Speed reference, m/s.
    pub v_ref: f64,
    /// Position error (mode-dependent), m.
    pub position_error: f64,
    /// Traction demanded (unsaturated), N.
    pub traction_demand: f64,
    /// Traction available, N.
    pub traction_available: f64,
    /// `|demand| ≤ available`.
    pub feasible: bool,
    /// Estimated slip per wheel (seed 004 sign).
    pub slip: [f64; 6],
    /// Traction control has reduced the wheel's torque limit (factor below
    /// [`LIMITED`]).
    pub traction_limited: [bool; 6],
    /// Cross-track error to the path, m (waypoints mode).
    pub path_error: f64,
    /// The goal is reached.
    pub goal_reached: bool,
    /// Commanded curvature, 1/m.
    pub curvature: f64,
}

/// The controller's memory.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// Start time, s.
    pub t0: f64,
    /// PID₁.
    pub position: PidState,
    /// PID₂.
    pub velocity: PidState,
    /// Wheel PIs.
    pub wheel: [PidState; 6],
    /// Traction-control factor of each wheel's torque limit (1: no limit).
    pub traction_factor: [f64; 6],
    /// Sign of PID₂'s saturation on the last step (−1, 0, +1).
    pub velocity_saturation: f64,
    /// Path segment the vehicle is on.
    pub segment: usize,
    /// The goal was reached (latched).
    pub reached: bool,
    /// The first step has been taken (`start_x` latched).
    pub started: bool,
    /// x at the start of the move (position mode), m.
    pub start_x: f64,
    /// How long the driven wheels have been spinning, s.
    pub spin_time: f64,
    /// Wheel-speed mode with traction control: setpoint magnitude of each
    /// wheel, rad/s.
    pub wheel_setpoint: [f64; 6],
    /// The last output.
    pub output: Output,
}

/// A configured controller.
#[derive(Debug, Clone)]
pub struct Controller {
    config: Config,
    path: Option<Path>,
    steer_geometry: SteerGeometry,
    /// Wheel centres relative to the chassis reference point (level pose).
    wheel_pos: [[f64; 3]; 6],
}

fn positive(name: &str, x: f64) -> Result<(), ConfigError> {
    if x > 0.0 && x.is_finite() {
        Ok(())
    } else {
        Err(bad(name, x, "must be > 0"))
    }
}

impl Controller {
    /// Checks the configuration.
    pub fn new(config: Config) -> Result<Controller, ConfigError> {
        let v = &config.vehicle;
        positive("wheel radius", v.wheel_radius)?;
        positive("track width", v.track_width)?;
        positive("torque limit", v.torque_limit)?;
        let [f, m, r] = v.axle_x;
        if !(f > m && m > r) {
            return Err(bad(
                "axle x",
                format!("[{f}, {m}, {r}]"),
                "front > middle > rear",
            ));
        }
        positive("goal.speed", config.goal.speed)?;
        positive("goal.accel", config.goal.accel)?;
        positive("goal.tolerance", config.goal.tolerance)?;
        positive("path.lookahead", config.lookahead)?;
        positive("traction.time_constant", config.traction_time_constant)?;
        if !(config.feasibility_hold_time >= 0.0 && config.feasibility_hold_time.is_finite()) {
            return Err(bad(
                "feasibility.hold_time",
                config.feasibility_hold_time,
                "must be >= 0",
            ));
        }
        if !(config.feasibility_slip > 0.0 && config.feasibility_slip < 1.0) {
            return Err(bad(
                "feasibility.slip_limit",
                config.feasibility_slip,
                "must be in (0, 1)",
            ));
        }
        if !(config.critical_slip > 0.0 && config.critical_slip < 1.0) {
            return Err(bad(
                "traction.critical_slip",
                config.critical_slip,
                "must be in (0, 1)",
            ));
        }
        if !(config.max_steer > 0.0 && config.max_steer < std::f64::consts::FRAC_PI_2) {
            return Err(bad(
                "steer.max_angle",
                config.max_steer,
                "must be in (0, pi/2)",
            ));
        }
        let path = if config.mode == Mode::Waypoints {
            let n = config.goal.waypoints.len();
            if n < 2 {
                return Err(bad(
                    "goal.waypoint_count",
                    n,
                    "controller.mode = waypoints needs a course of at least 2 waypoints",
                ));
            }
            Some(Path::new(config.goal.waypoints.clone()).ok_or_else(|| {
                bad(
                    "goal.waypoint",
                    format!("{:?}", config.goal.waypoints),
                    "consecutive waypoints must differ",
                )
            })?)
        } else {
            None
        };
        let steer_geometry = SteerGeometry {
            front: f - m,
            rear: m - r,
            track: v.track_width,
        };
        let half = 0.5 * v.track_width;
        let wheel_pos = std::array::from_fn(|i| {
            let y = if i < 3 { half } else { -half };
            [v.axle_x[i % 3], y, v.axle_z[i % 3]]
        });
        Ok(Controller {
            config,
            path,
            steer_geometry,
            wheel_pos,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The state at `t0`. The output holds no command yet (zero torques and
    /// steering): the first command is computed by the first [`step`]
    /// from the measurements at `t0`, so that no output depends directly on
    /// an input (no algebraic loop with the rover). The references are
    /// those at `t0` and the task counts as feasible.
    ///
    /// [`step`]: Controller::step
    pub fn initial_state(&self, t0: f64) -> State {
        let g = &self.config.goal;
        let output = match self.config.mode {
            Mode::Position => Output {
                position_error: 0.0,
                ..Output::default()
            },
            Mode::WheelSpeed => Output {
                v_ref: g.wheel_speed * self.config.vehicle.wheel_radius,
                ..Output::default()
            },
            Mode::Waypoints => {
                let length = self.path.as_ref().map_or(0.0, Path::length);
                Output {
                    x_ref: length,
                    position_error: length,
                    ..Output::default()
                }
            }
        };
        State {
            t0,
            start_x: g.start_x,
            traction_factor: [1.0; 6],
            output: Output {
                feasible: true,
                ..output
            },
            ..State::default()
        }
    }

    /// Evaluates the law on the measurement at `t` with step `h ≥ 0` (the
    /// integrals advance by `h`) and stores the command in `s.output`.
    pub fn step(&self, s: &mut State, m: &Measurement, t: f64, h: f64) {
        let c = &self.config;
        let r = c.vehicle.wheel_radius;
        let tau_sat = c.vehicle.torque_limit;
        let (sy, cy) = m.yaw.sin_cos();
        // horizontal velocity along the heading
        let v_fwd = cy * m.vx + sy * m.vy;
        if !s.started {
            s.started = true;
            if c.goal.relative {
                s.start_x = m.x;
            }
        }
        // slip estimate with the steering that is applied now: the
        // horizontal rigid-body speed at each wheel centre (with roll, pitch
        // and the body rates) along its heading, over the cosine of the
        // wheel's own contact angle (the wheel centre travels along the
        // ground under it; the chassis pitch when the wheel is off the ground)
        let mut steer6 = [0.0; 6];
        for (k, &i) in STEERED_INDEX.iter().enumerate() {
            steer6[i] = s.output.steer[k];
        }
        let slope: [f64; 6] = std::array::from_fn(|i| {
            if m.normal_force[i] > 0.0 {
                m.contact_angle[i]
            } else {
                m.pitch
            }
        });
        let body = BodyMotion {
            velocity: [m.vx, m.vy, m.vz],
            angular_velocity: [m.wx, m.wy, m.wz],
            attitude: [m.roll, m.pitch, m.yaw],
        };
        let v_wheel = wheel_ground_speeds(&body, &self.wheel_pos, &steer6, &slope);
        let slip: [f64; 6] = std::array::from_fn(|i| {
            slip_ratio(v_wheel[i], r * m.spin_rate[i], c.slip_min_speed).unwrap_or(s.output.slip[i])
        });
        // traction control: the factor follows its target through a
        // first-order lag (exact discretization of f' = (f* - f)/T_tc)
        let decay = (-h / c.traction_time_constant).exp();
        for (i, f) in s.traction_factor.iter_mut().enumerate() {
            let target = if c.traction_control {
                traction_factor(slip[i], c.critical_slip)
            } else {
                1.0
            };
            *f = target + (*f - target) * decay;
        }
        let factor = s.traction_factor;
        let limits = factor.map(|f| f * tau_sat);
        let alpha = m.contact_angle;
        let available = traction_available(c.peak_friction, &m.normal_force, tau_sat, r, &alpha);
        let mut out = Output {
            slip,
            traction_limited: factor.map(|f| f < LIMITED),
            traction_available: available,
            ..Output::default()
        };
        let tau_of_traction = |s: &mut State, e: f64| {
            // PID2 within the traction the limited wheels can give
            let t_max: f64 = (0..6)
                .map(|i| limits[i] / r * alpha[i].cos().max(0.0))
                .sum();
            let pid = Pid {
                gains: c.velocity,
                limit: t_max,
            };
            let o = pid.update(&mut s.velocity, e, h, false);
            s.velocity_saturation = if o.saturated {
                o.unsaturated.signum()
            } else {
                0.0
            };
            (o, saturate(&allocate(o.output, r, &alpha), &limits))
        };
        let elapsed = t - s.t0;
        match c.mode {
            Mode::Position => {
                let g = &c.goal;
                let (x_ref, v_ref) = trapezoid(elapsed, g.distance, g.speed, g.accel);
                let x = m.x - s.start_x;
                let e = x_ref - x;
                let outer = Pid {
                    gains: c.position,
                    limit: f64::INFINITY,
                };
                let hold = s.velocity_saturation * e * c.position.ki > 0.0;
                let u = outer.update(&mut s.position, e, h, hold).output;
                let (o, tau) = tau_of_traction(s, v_ref - m.vx + u);
                out.torque = tau;
                out.x_ref = x_ref;
                out.v_ref = v_ref;
                out.position_error = e;
                out.traction_demand = o.unsaturated;
                s.reached |= elapsed >= trapezoid_duration(g.distance, g.speed, g.accel)
                    && (g.distance - x).abs() <= g.tolerance;
            }
            Mode::WheelSpeed => {
                let g = &c.goal;
                let mut demand = 0.0;
                for (i, &limit) in limits.iter().enumerate() {
                    let pid = Pid {
                        gains: c.wheel,
                        limit,
                    };
                    let half = 0.5 * g.wheel_speed_difference;
                    let w = g.wheel_speed + if i < 3 { -half } else { half };
                    // traction control: the setpoint magnitude rises while
                    // the wheel slips less than s_c and falls while it slips
                    // more (integral slip regulator, ours)
                    let set = if c.traction_control {
                        let rate = g.accel / r
                            * ((slip[i] + c.critical_slip) / c.critical_slip).clamp(-1.0, 1.0);
                        let ws = &mut s.wheel_setpoint[i];
                        *ws = (*ws + rate * h).clamp(0.0, w.abs());
                        ws.copysign(w)
                    } else {
                        w
                    };
                    let o = pid.update(&mut s.wheel[i], set - m.spin_rate[i], h, false);
                    out.torque[i] = o.output;
                    demand += o.unsaturated / r;
                }
                out.v_ref = g.wheel_speed * r;
                out.traction_demand = demand;
            }
            Mode::Waypoints => {
                let path = self.path.as_ref().expect("waypoints mode has a path");
                let g = &c.goal;
                let mid = self.config.vehicle.axle_x[1];
                let p = [m.x + mid * cy, m.y + mid * sy];
                let q = path.project(p, s.segment);
                s.segment = q.segment;
                let end = path.end();
                let to_end = (end[0] - p[0]).hypot(end[1] - p[1]);
                let remaining = (path.length() - q.arc).max(0.0);
                s.reached |= to_end <= g.tolerance;
                let (v_ref, kappa) = if s.reached {
                    (0.0, 0.0)
                } else {
                    let v = g
                        .speed
                        .min(g.accel * elapsed.max(0.0))
                        .min((2.0 * g.accel * remaining.max(to_end)).sqrt());
                    let goal_point = if remaining < c.lookahead {
                        end
                    } else {
                        path.point_at(q.arc + c.lookahead)
                    };
                    let k_max = self.steer_geometry.max_curvature(c.max_steer);
                    let k = pursuit_curvature(p[0], p[1], m.yaw, goal_point).clamp(-k_max, k_max);
                    (v, k)
                };
                let (o, tau) = tau_of_traction(s, v_ref - v_fwd);
                out.torque = tau;
                out.steer = self.steer_geometry.corner_angles(kappa);
                out.curvature = kappa;
                out.x_ref = path.length();
                out.v_ref = v_ref;
                out.position_error = remaining;
                out.path_error = q.distance;
                out.traction_demand = o.unsaturated;
            }
        }
        out.goal_reached = s.reached;
        // slip part of the feasibility rule: the wheels on the ground (all
        // six are driven) spin (mean slip below -s_c) and the body is slower
        // than its reference
        let driven: Vec<usize> = (0..6).filter(|&i| m.normal_force[i] > 0.0).collect();
        let spinning = !driven.is_empty()
            && driven.iter().map(|&i| slip[i]).sum::<f64>() / (driven.len() as f64)
                < -c.feasibility_slip
            && v_fwd.abs() < out.v_ref.abs();
        s.spin_time = if spinning { s.spin_time + h } else { 0.0 };
        out.feasible = feasible(out.traction_demand, available)
            && !(spinning && s.spin_time >= c.feasibility_hold_time);
        s.output = out;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config(mode: Mode) -> Config {
        Config {
            mode,
            vehicle: Vehicle {
                wheel_radius: 0.125,
                track_width: 1.2,
                axle_x: [0.7, 0.0, -0.7],
                torque_limit: 40.0,
                axle_z: [0.0; 3],
            },
            goal: Goal {
                distance: 5.0,
                start_x: 0.0,
                relative: false,
                speed: 0.3,
                accel: 0.2,
                wheel_speed: 2.0,
                wheel_speed_difference: 0.0,
                waypoints: vec![[0.0, 0.0], [4.0, 0.0]],
                tolerance: 0.05,
            },
            position: Gains {
                kp: 1.0,
                ki: 0.05,
                kd: 0.0,
            },
            velocity: Gains {
                kp: 400.0,
                ki: 100.0,
                kd: 0.0,
            },
            wheel: Gains {
                kp: 2.0,
                ki: 10.0,
                kd: 0.0,
            },
            traction_control: false,
            critical_slip: 0.3,
            traction_time_constant: 0.2,
            peak_friction: 0.5,
            feasibility_hold_time: 1.0,
            feasibility_slip: 0.3,
            slip_min_speed: 0.01,
            lookahead: 1.0,
            max_steer: 0.6,
        }
    }

    #[test]
    fn the_outer_integral_is_held_while_the_velocity_loop_is_saturated() {
        let c = Controller::new(config(Mode::Position)).unwrap();
        let mut s = c.initial_state(0.0);
        // stuck 10 m behind: PID2 asks > 400 * 10 N and saturates at
        // 6 * 40 / 0.125 = 1920 N from the first step on
        let m = Measurement {
            x: -10.0,
            ..Measurement::default()
        };
        for k in 0..200 {
            c.step(&mut s, &m, k as f64 * 0.01, 0.01);
        }
        assert_eq!(s.output.torque, [40.0; 6]);
        assert_eq!(s.velocity_saturation, 1.0);
        let held = s.position.integral;
        c.step(&mut s, &m, 2.0, 0.01);
        assert_eq!(s.position.integral, held);
        // only the first step integrated (PID2 was not yet saturated): e h = 10 * 0.01
        assert!((held - 0.1).abs() < 1e-15, "{held}");
    }

    #[test]
    fn waypoints_goal_is_latched_and_the_rover_braked_to_rest() {
        let c = Controller::new(config(Mode::Waypoints)).unwrap();
        let mut s = c.initial_state(0.0);
        assert_eq!(s.output.x_ref, 4.0);
        let near = Measurement {
            x: 3.97,
            vx: 0.1,
            ..Measurement::default()
        };
        c.step(&mut s, &near, 10.0, 0.01);
        assert!(s.output.goal_reached);
        assert_eq!((s.output.v_ref, s.output.curvature), (0.0, 0.0));
        assert!(s.output.torque.iter().all(|t| *t < 0.0), "braking");
        // latched even if it rolls away again
        let away = Measurement {
            x: 3.5,
            ..Measurement::default()
        };
        c.step(&mut s, &away, 10.01, 0.01);
        assert!(s.output.goal_reached);
    }

    #[test]
    fn wheel_speed_mode_reference_and_configuration_errors() {
        let c = Controller::new(config(Mode::WheelSpeed)).unwrap();
        assert_eq!(c.initial_state(0.0).output.v_ref, 2.0 * 0.125);
        let mut bad = config(Mode::Waypoints);
        bad.goal.waypoints.truncate(1);
        let e = Controller::new(bad).unwrap_err();
        assert_eq!(e.name, "goal.waypoint_count");
        let mut bad = config(Mode::Position);
        bad.critical_slip = 1.0;
        assert_eq!(
            Controller::new(bad).unwrap_err().name,
            "traction.critical_slip"
        );
        let mut bad = config(Mode::Waypoints);
        bad.goal.waypoints = vec![[1.0, 1.0], [1.0, 1.0]];
        assert!(Controller::new(bad).unwrap_err().rule.contains("differ"));
    }

    #[test]
    fn spinning_driven_wheels_make_the_task_infeasible_after_the_hold_time() {
        let mut cfg = config(Mode::WheelSpeed);
        cfg.feasibility_hold_time = 0.5;
        let c = Controller::new(cfg).unwrap();
        let mut s = c.initial_state(0.0);
        // at rest, every wheel spinning at 2 rad/s: slip -1, body 0 < v_ref
        let spin = Measurement {
            spin_rate: [2.0; 6],
            normal_force: [100.0; 6],
            ..Measurement::default()
        };
        let h = 0.01;
        let mut first_false = None;
        for k in 0..100 {
            c.step(&mut s, &spin, k as f64 * h, h);
            assert_eq!(s.output.slip, [-1.0; 6]);
            if !s.output.feasible && first_false.is_none() {
                first_false = Some(k);
            }
        }
        // the spinning time (k + 1) h reaches 0.5 s on step 49 (50 with
        // the rounding of the sum)
        let k = first_false.unwrap();
        assert!(k == 49 || k == 50, "{k}");
        assert!((s.spin_time - 1.0).abs() < 1e-9);
        // rolling without slip at the reference speed: feasible again
        let roll = Measurement {
            vx: 0.25,
            spin_rate: [2.0; 6],
            normal_force: [100.0; 6],
            ..Measurement::default()
        };
        c.step(&mut s, &roll, 1.0, h);
        assert!(s.output.feasible);
        assert_eq!(s.spin_time, 0.0);
    }

    #[test]
    fn relative_moves_start_at_the_first_measured_x() {
        let mut cfg = config(Mode::Position);
        cfg.goal.relative = true;
        let c = Controller::new(cfg).unwrap();
        let mut s = c.initial_state(0.0);
        let m = Measurement {
            x: 6.0,
            ..Measurement::default()
        };
        c.step(&mut s, &m, 0.0, 0.01);
        assert_eq!(s.start_x, 6.0);
        assert_eq!(s.output.position_error, 0.0);
        assert!(s.output.torque.iter().all(|t| *t >= 0.0));
        // absolute: the same rover 6 m ahead of goal.start_x = 0 brakes hard
        let c = Controller::new(config(Mode::Position)).unwrap();
        let mut s = c.initial_state(0.0);
        c.step(&mut s, &m, 0.0, 0.01);
        assert_eq!(s.output.position_error, -6.0);
        assert!(s.output.torque.iter().all(|t| *t < 0.0));
    }

    #[test]
    fn sides_get_their_own_wheel_speed_goal() {
        let mut cfg = config(Mode::WheelSpeed);
        cfg.goal.wheel_speed = 2.0;
        cfg.goal.wheel_speed_difference = 2.0;
        let c = Controller::new(cfg).unwrap();
        let mut s = c.initial_state(0.0);
        c.step(&mut s, &Measurement::default(), 0.0, 0.0);
        // P only on a zero step: kp (w_side - 0)
        for i in 0..6 {
            let w = if i < 3 { 1.0 } else { 3.0 };
            assert!((s.output.torque[i] - 2.0 * w).abs() < 1e-12, "{i}");
        }
    }

    #[test]
    fn the_traction_controlled_setpoint_rises_below_and_falls_above_critical_slip() {
        let mut cfg = config(Mode::WheelSpeed);
        cfg.traction_control = true;
        let c = Controller::new(cfg).unwrap();
        let mut s = c.initial_state(0.0);
        let h = 0.01;
        let rate = 0.2 / 0.125;
        // creeping at 8 mm/s, wheels rolling at slip -0.1: rises at a/r
        let creep = Measurement {
            vx: 0.008,
            spin_rate: [0.008 / 0.9 / 0.125; 6],
            normal_force: [100.0; 6],
            ..Measurement::default()
        };
        for k in 0..10 {
            c.step(&mut s, &creep, k as f64 * h, h);
        }
        assert!((s.wheel_setpoint[0] - 10.0 * h * rate).abs() < 1e-12);
        // spinning (slip -1): falls at a/r, never below 0
        let spin = Measurement {
            spin_rate: [1.0; 6],
            ..creep
        };
        c.step(&mut s, &spin, 0.1, h);
        assert!((s.wheel_setpoint[0] - 9.0 * h * rate).abs() < 1e-12);
        for k in 0..100 {
            c.step(&mut s, &spin, 0.11 + k as f64 * h, h);
        }
        assert_eq!(s.wheel_setpoint, [0.0; 6]);
    }
}

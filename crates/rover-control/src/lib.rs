//! # rover-control
//!
//! Physics-free control laws for the six-wheeled rocker-bogie rover: no FMI,
//! no rover dynamics, SI units. Each module documents its law and source:
//!
//! * [`pid`]: PID with output saturation and conditional-integration
//!   anti-windup (seed 000 "Control law"; Åström and Hägglund 2006);
//! * [`reference`]: the trapezoidal move of seed 000;
//! * [`allocation`]: traction force → six wheel torques (minimum-norm with
//!   contact angles, seed 000 "Force analysis"), saturation `τ_sat`;
//! * [`slip`]: slip estimator (seed 004 eq. 1), task-feasibility check
//!   (seed 000 "Slip estimator"), slip-based traction control (seed 004's
//!   future work; the law is ours);
//! * [`steering`]: pure pursuit (Coulter 1992) and Ackermann corner steering
//!   (seed 003 eq. 1);
//! * [`controller`]: the laws composed per mode (position, wheel speed,
//!   waypoints).
#![forbid(unsafe_code)]

pub mod allocation;
pub mod controller;
pub mod pid;
pub mod reference;
pub mod slip;
pub mod steering;

pub use allocation::{allocate, saturate, traction_of};
pub use controller::{
    Config, ConfigError, Controller, Goal, Measurement, Mode, Output, STEERED, STEERED_INDEX,
    State, Vehicle, WHEELS,
};
pub use pid::{Gains, Pid, PidOutput, PidState};
pub use reference::{trapezoid, trapezoid_duration};
pub use slip::{
    BodyMotion, feasible, slip_ratio, traction_available, traction_factor, wheel_ground_speeds,
    wheel_travel_speeds,
};
pub use steering::{Path, SteerGeometry, ackermann_eq1, pursuit_curvature};

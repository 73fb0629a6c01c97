//! Vehicle parameters (serde from TOML, validated).

use serde::{Deserialize, Serialize};

use crate::error::{SkidSteerError, check};
use crate::kinematics::Geometry;

/// How the inputs are interpreted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DriveMode {
    /// Inputs are side torques τ_L = τ1 + τ3, τ_R = τ2 + τ4 (N·m, seed 003
    /// after eq. 19), split equally between the two wheels of a side and
    /// clamped to ±`max_wheel_torque` per wheel.
    #[default]
    Torque,
    /// Inputs are side wheel speeds (rad/s), imposed on both wheels of a side
    /// (clamped to ±`max_wheel_speed`). Only with contact-model forces: the
    /// seed's forces assume rolling without longitudinal slip.
    Speed,
}

/// Parameters of the four-wheeled skid-steered vehicle. SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkidSteerParams {
    /// Vehicle mass m, kg (> 0).
    pub mass: f64,
    /// Yaw moment of inertia I about the CG, kg·m² (> 0).
    pub yaw_inertia: f64,
    /// Wheelbase L, m (> 0).
    pub wheelbase: f64,
    /// CG-to-front-axle distance a, m (0 < a < L).
    pub cg_to_front_axle: f64,
    /// Half tread c (vehicle tread 2c), m (> 0).
    pub half_tread: f64,
    /// Wheel radius r, m (> 0).
    pub wheel_radius: f64,
    /// Wheel width, m (> 0; passed to contact models).
    pub wheel_width: f64,
    /// Spin inertia of one wheel with its drive, kg·m² (> 0; contact models).
    pub wheel_inertia: f64,
    /// Rolling-resistance coefficient f_r: F_s = −f_r·N·sign(v_x)
    /// (the rolling resistant moment τ_r = f_r·r·N of seed 003 §4),
    /// dimensionless, [0, 1).
    pub rolling_resistance: f64,
    /// Coulomb coefficient μc of the lateral friction
    /// F_l = −(μc·N·sign(v_y) + μv·v_y) (seed 003 §4), [0, 2].
    pub lateral_coulomb: f64,
    /// Viscous coefficient μv of the lateral friction, N·s/m (≥ 0).
    pub lateral_viscous: f64,
    /// Velocity below which sign() is replaced by a linear ramp, m/s
    /// (0 < ε ≤ 0.1).
    #[serde(default = "default_sign_velocity")]
    pub sign_velocity: f64,
    /// Input interpretation.
    #[serde(default)]
    pub drive: DriveMode,
    /// Motor limit per wheel: |τ| ≤ max_wheel_torque, N·m (> 0).
    pub max_wheel_torque: f64,
    /// Motor limit per wheel: |ω| ≤ max_wheel_speed, rad/s (> 0).
    pub max_wheel_speed: f64,
    /// Gravitational acceleration g, m/s² (> 0).
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// Largest internal sub-step, s (0 < h ≤ 0.1).
    #[serde(default = "default_substep")]
    pub max_substep: f64,
}

fn default_sign_velocity() -> f64 {
    1.0e-3
}
fn default_gravity() -> f64 {
    9.81
}
fn default_substep() -> f64 {
    1.0e-3
}

impl SkidSteerParams {
    /// Parses and validates a TOML parameter set.
    pub fn from_toml_str(text: &str) -> Result<Self, SkidSteerError> {
        let p: SkidSteerParams =
            toml::from_str(text).map_err(|e| SkidSteerError::Parse(e.to_string()))?;
        p.validate()?;
        Ok(p)
    }

    /// Wheel layout.
    pub fn geometry(&self) -> Geometry {
        Geometry {
            wheelbase: self.wheelbase,
            cg_to_front_axle: self.cg_to_front_axle,
            half_tread: self.half_tread,
        }
    }

    /// Weight m·g, N.
    pub fn weight(&self) -> f64 {
        self.mass * self.gravity
    }

    /// Checks every parameter against its physical range.
    pub fn validate(&self) -> Result<(), SkidSteerError> {
        check("mass", self.mass, self.mass > 0.0, "> 0 kg")?;
        check(
            "yaw_inertia",
            self.yaw_inertia,
            self.yaw_inertia > 0.0,
            "> 0 kg m^2",
        )?;
        check("wheelbase", self.wheelbase, self.wheelbase > 0.0, "> 0 m")?;
        check(
            "cg_to_front_axle",
            self.cg_to_front_axle,
            self.cg_to_front_axle > 0.0 && self.cg_to_front_axle < self.wheelbase,
            "0 < a < wheelbase (m)",
        )?;
        check(
            "half_tread",
            self.half_tread,
            self.half_tread > 0.0,
            "> 0 m",
        )?;
        check(
            "wheel_radius",
            self.wheel_radius,
            self.wheel_radius > 0.0,
            "> 0 m",
        )?;
        check(
            "wheel_width",
            self.wheel_width,
            self.wheel_width > 0.0,
            "> 0 m",
        )?;
        check(
            "wheel_inertia",
            self.wheel_inertia,
            self.wheel_inertia > 0.0,
            "> 0 kg m^2",
        )?;
        check(
            "rolling_resistance",
            self.rolling_resistance,
            (0.0..1.0).contains(&self.rolling_resistance),
            "0 <= f_r < 1",
        )?;
        check(
            "lateral_coulomb",
            self.lateral_coulomb,
            (0.0..=2.0).contains(&self.lateral_coulomb),
            "0 <= mu_c <= 2",
        )?;
        check(
            "lateral_viscous",
            self.lateral_viscous,
            self.lateral_viscous >= 0.0,
            ">= 0 N s/m",
        )?;
        check(
            "sign_velocity",
            self.sign_velocity,
            self.sign_velocity > 0.0 && self.sign_velocity <= 0.1,
            "0 < eps <= 0.1 m/s",
        )?;
        check(
            "max_wheel_torque",
            self.max_wheel_torque,
            self.max_wheel_torque > 0.0,
            "> 0 N m",
        )?;
        check(
            "max_wheel_speed",
            self.max_wheel_speed,
            self.max_wheel_speed > 0.0,
            "> 0 rad/s",
        )?;
        check("gravity", self.gravity, self.gravity > 0.0, "> 0 m/s^2")?;
        check(
            "max_substep",
            self.max_substep,
            self.max_substep > 0.0 && self.max_substep <= 0.1,
            "0 < h <= 0.1 s",
        )
    }
}

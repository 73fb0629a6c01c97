//! Vehicle parameters (serde from TOML, validated).

use serde::{Deserialize, Serialize};

use crate::error::{TrackedError, check_param};

/// How the two sprockets are driven.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DriveMode {
    /// Ideal speed source: the inputs are sprocket speeds (rad/s), applied
    /// immediately (clamped to `max_sprocket_speed`). The sprocket torque is
    /// an output (`sprocket_radius · track thrust`).
    #[default]
    Speed,
    /// Torque source: the inputs are sprocket torques (N·m, clamped to
    /// `max_sprocket_torque`); the sprocket speeds are states driven by
    /// `drive_inertia · ω̇ = T − r_s · F_x`; the motoring torque fades to 0
    /// over the last 5 % below `max_sprocket_speed`.
    Torque,
}

/// Parameters of a two-track skid-steered vehicle. SI units throughout.
///
/// Names follow seed 003 (Alexa et al. 2023, §5 and its abbreviation table):
/// `contact_length` = L_s (= l), `track_width` = b, `tread` = B = 2c,
/// `cg_height` = h, `cg_longitudinal_offset` = C_y.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackedParams {
    /// Length of the track–ground contact L_s, m (> 0).
    pub contact_length: f64,
    /// Track width b, m (> 0, < tread).
    pub track_width: f64,
    /// Tread B = 2c: lateral distance between the track centrelines, m.
    pub tread: f64,
    /// Vehicle mass m, kg (> 0). Weight W = m·g.
    pub mass: f64,
    /// Yaw moment of inertia about the CG, kg·m² (> 0).
    pub yaw_inertia: f64,
    /// Longitudinal offset C_y of the CG ahead of the centre of the contact
    /// patches, m (|C_y| ≤ L_s/6 so the linear pressure stays ≥ 0).
    pub cg_longitudinal_offset: f64,
    /// Height h of the CG above the ground, m (≥ 0).
    pub cg_height: f64,
    /// Sprocket pitch radius r_s, m (> 0): track speed = r_s·ω.
    pub sprocket_radius: f64,
    /// Input interpretation.
    #[serde(default)]
    pub drive: DriveMode,
    /// Motor limit: largest sprocket speed magnitude, rad/s (> 0).
    pub max_sprocket_speed: f64,
    /// Motor limit: largest sprocket torque magnitude, N·m (> 0).
    pub max_sprocket_torque: f64,
    /// Rotational inertia of one side's drive (motor, gearbox, sprocket,
    /// track) reflected at the sprocket, kg·m² (> 0; used in torque mode).
    pub drive_inertia: f64,
    /// Gravitational acceleration g, m/s² (> 0).
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// Gauss–Legendre points along each track (2..=64). 24 resolves the
    /// shear front K/i at slip 1 on a 0.5 m track to ~1e-8.
    #[serde(default = "default_points_length")]
    pub quadrature_points_length: usize,
    /// Gauss–Legendre points across each track (1..=16).
    #[serde(default = "default_points_width")]
    pub quadrature_points_width: usize,
    /// Largest internal integrator sub-step, s (0 < h ≤ 0.1).
    #[serde(default = "default_substep")]
    pub max_substep: f64,
}

fn default_gravity() -> f64 {
    9.81
}
fn default_points_length() -> usize {
    24
}
fn default_points_width() -> usize {
    3
}
fn default_substep() -> f64 {
    1.0e-3
}

impl TrackedParams {
    /// Parses and validates a TOML parameter set.
    pub fn from_toml_str(text: &str) -> Result<Self, TrackedError> {
        let params: TrackedParams =
            toml::from_str(text).map_err(|e| TrackedError::Parse(e.to_string()))?;
        params.validate()?;
        Ok(params)
    }

    /// Vehicle weight W = m·g, N.
    pub fn weight(&self) -> f64 {
        self.mass * self.gravity
    }

    /// Half tread c = B/2, m.
    pub fn half_tread(&self) -> f64 {
        0.5 * self.tread
    }

    /// Checks every parameter against its physical range.
    pub fn validate(&self) -> Result<(), TrackedError> {
        check_param(
            "contact_length",
            self.contact_length,
            self.contact_length > 0.0,
            "> 0 m",
        )?;
        check_param(
            "track_width",
            self.track_width,
            self.track_width > 0.0,
            "> 0 m",
        )?;
        check_param(
            "tread",
            self.tread,
            self.tread > self.track_width,
            "> track_width (m)",
        )?;
        check_param("mass", self.mass, self.mass > 0.0, "> 0 kg")?;
        check_param(
            "yaw_inertia",
            self.yaw_inertia,
            self.yaw_inertia > 0.0,
            "> 0 kg m^2",
        )?;
        check_param(
            "cg_longitudinal_offset",
            self.cg_longitudinal_offset,
            self.cg_longitudinal_offset.abs() <= self.contact_length / 6.0,
            "|C_y| <= contact_length/6 (m)",
        )?;
        check_param("cg_height", self.cg_height, self.cg_height >= 0.0, ">= 0 m")?;
        check_param(
            "sprocket_radius",
            self.sprocket_radius,
            self.sprocket_radius > 0.0,
            "> 0 m",
        )?;
        check_param(
            "max_sprocket_speed",
            self.max_sprocket_speed,
            self.max_sprocket_speed > 0.0,
            "> 0 rad/s",
        )?;
        check_param(
            "max_sprocket_torque",
            self.max_sprocket_torque,
            self.max_sprocket_torque > 0.0,
            "> 0 N m",
        )?;
        check_param(
            "drive_inertia",
            self.drive_inertia,
            self.drive_inertia > 0.0,
            "> 0 kg m^2",
        )?;
        check_param("gravity", self.gravity, self.gravity > 0.0, "> 0 m/s^2")?;
        check_param(
            "quadrature_points_length",
            self.quadrature_points_length as f64,
            (2..=64).contains(&self.quadrature_points_length),
            "2..=64",
        )?;
        check_param(
            "quadrature_points_width",
            self.quadrature_points_width as f64,
            (1..=16).contains(&self.quadrature_points_width),
            "1..=16",
        )?;
        check_param(
            "max_substep",
            self.max_substep,
            self.max_substep > 0.0 && self.max_substep <= 0.1,
            "0 < h <= 0.1 s",
        )
    }
}

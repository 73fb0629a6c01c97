//! ICR kinematics of a four-wheeled skid-steered platform, seed 003 §4
//! eqs. 5–8.
//!
//! Body frame at the CG: x forward, y left. Wheels (seed numbering, eqs. 6–7):
//! 1 front-left, 2 front-right, 3 rear-left, 4 rear-right; front axle a
//! ahead of the CG, rear axle L − a behind, sides at y = ±c.

use serde::{Deserialize, Serialize};

/// Planar geometry of the wheel layout.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    /// Wheelbase L, m.
    pub wheelbase: f64,
    /// Distance a from the CG to the front axle, m (0 < a < L).
    pub cg_to_front_axle: f64,
    /// Half tread c, m (wheel centres at y = ±c).
    pub half_tread: f64,
}

impl Geometry {
    /// Body-frame positions (x, y) of wheels 1–4, m.
    pub fn wheel_positions(&self) -> [(f64, f64); 4] {
        let a = self.cg_to_front_axle;
        let b = self.wheelbase - a;
        let c = self.half_tread;
        [(a, c), (a, -c), (-b, c), (-b, -c)]
    }
}

/// Instantaneous centre of rotation in the body frame, m (seed 003 after
/// eq. 5: `ICR = (x_ICR, y_ICR) = (−d_Cx, −d_Cy)`, `ω = v_x/y_ICR = −v_y/x_ICR`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Icr {
    /// Longitudinal coordinate x_ICR = −v_y/ω, m.
    pub x: f64,
    /// Lateral coordinate y_ICR = v_x/ω, m.
    pub y: f64,
}

/// ICR of the body twist (v_x, v_y, ω); `None` when |ω| ≤ 1e-12 rad/s
/// (pure translation: the ICR is at infinity).
///
/// Deviation: eq. 5 prints the CG term as `v_y/(−d_Cx) = ω`; with
/// `d_C = −ICR` that contradicts the seed's own `ω = −v_y/x_ICR` and rigid
/// body kinematics (`v = ω ẑ × d_C` gives `v_y = ω·d_Cx`). Implemented:
/// `x_ICR = −v_y/ω`, `y_ICR = v_x/ω`.
pub fn icr(v_x: f64, v_y: f64, omega: f64) -> Option<Icr> {
    if omega.abs() <= 1.0e-12 {
        None
    } else {
        Some(Icr {
            x: -v_y / omega,
            y: v_x / omega,
        })
    }
}

/// Velocities (v_ix, v_iy) of the four wheel centres in the body frame from
/// the body twist, m/s: `v_ix = v_x − ω·y_i`, `v_iy = v_y + ω·x_i` — eq. 5
/// (`v_ix/(−d_iy) = v_iy/d_ix = ω` with d_i the wheel position relative to
/// the ICR).
pub fn wheel_velocities(geometry: &Geometry, v_x: f64, v_y: f64, omega: f64) -> [(f64, f64); 4] {
    geometry
        .wheel_positions()
        .map(|(x, y)| (v_x - omega * y, v_y + omega * x))
}

/// Side and axle velocities of eqs. 7–8, m/s.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SideVelocities {
    /// Longitudinal velocity of the left wheels v_L = v_1x = v_3x.
    pub left: f64,
    /// Longitudinal velocity of the right wheels v_R = v_2x = v_4x.
    pub right: f64,
    /// Lateral velocity of the front wheels v_F = v_1y = v_2y.
    pub front: f64,
    /// Lateral velocity of the rear wheels v_B = v_3y = v_4y.
    pub back: f64,
}

/// Eq. 8: `[v_L, v_R, v_F, v_B]ᵀ = [[1, −c], [1, c], [0, −x_ICR + a],
/// [0, −x_ICR − (L − a)]]·[v_x, ω]ᵀ`.
///
/// Deviation: the seed prints `−x_ICR + L − a` for the front row and
/// `−x_ICR − a` for the back row, which swaps a and L − a with respect to
/// its own eq. 6 (`d_1x = d_Cx + a` front, `d_3x = d_Cx − (L − a)` rear);
/// the rows here follow eq. 6 (and agree with eq. 5).
pub fn side_velocities(geometry: &Geometry, v_x: f64, omega: f64, x_icr: f64) -> SideVelocities {
    let a = geometry.cg_to_front_axle;
    let b = geometry.wheelbase - a;
    let c = geometry.half_tread;
    SideVelocities {
        left: v_x - c * omega,
        right: v_x + c * omega,
        front: (-x_icr + a) * omega,
        back: (-x_icr - b) * omega,
    }
}

/// Static normal loads of wheels 1–4, N, eq. 11:
/// `N1 = N2 = (L − a)/(2L)·m·g`, `N3 = N4 = a/(2L)·m·g`.
pub fn static_wheel_loads(geometry: &Geometry, weight: f64) -> [f64; 4] {
    let l = geometry.wheelbase;
    let a = geometry.cg_to_front_axle;
    let front = (l - a) / (2.0 * l) * weight;
    let rear = a / (2.0 * l) * weight;
    [front, front, rear, rear]
}

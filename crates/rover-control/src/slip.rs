//! Slip estimator, task-feasibility check and slip-based traction control.
//!
//! **Slip** (seed 004, Yoshida et al., eq. 1; seed 000 "Slip estimator" is
//! the same ratio with the opposite sign): with the wheel's travel speed
//! `v_x` and its circumferential speed `v_w = r ω`,
//! `s = (v_x − v_w) / v_x` when `v_x > v_w` (braking, `s > 0`) and
//! `s = (v_x − v_w) / v_w` when `v_x < v_w` (accelerating/driving, `s < 0`,
//! `s = −1` spinning in place). Backwards (both speeds negative) the same
//! ratio of magnitudes with the same sign rule; opposite signs give `±1`.
//! Below `min_speed` for both speeds there is no estimate ([`slip_ratio`]
//! returns `None`; the controller holds the last estimate, so a creeping
//! wheel keeps its slip instead of reading 0).
//!
//! **Feasibility, force part** (seed 000: "Slip estimator checks for task
//! feasibility"; the slip part of the rule is in [`crate::controller`];
//! the traction available from the wheels is `T_i = μ(σ_i) N_i`, bounded by
//! the magic formula's peak `D`): the rule here is
//! `|T_demand| ≤ T_avail = min(μ_max Σ N_i, Σ (τ_sat / r) cos α_i)`, the
//! smaller of the friction limit of the measured normal forces and the motor
//! limit (seed 000 `|r T_i| ≤ τ_sat`); `μ_max` is a parameter (the peak `D`
//! of the terrain's magic formula when it is known).
//!
//! **Traction control** (seed 004's stated future work: a traction control
//! law "to avoid critical trap or stack"). The law is OURS, not taken from a
//! publication: a wheel whose estimated slip is beyond the critical value
//! while driving (`s < −s_c`) gets its torque limit scaled by
//! `f = (1 + s) / (1 − s_c)` (1 at `s = −s_c`, 0 at `s = −1`): a wheel that
//! spins in place gets no torque, so it cannot dig itself in; as it stops
//! spinning its slip falls and the torque returns. Braking slip is not
//! limited.

/// Seed 004 eq. 1 slip of a wheel with travel speed `v_x` and
/// circumferential speed `v_w` (m/s); `None` when both are below
/// `min_speed` (no estimate).
pub fn slip_ratio(v_x: f64, v_w: f64, min_speed: f64) -> Option<f64> {
    let m = v_x.abs().max(v_w.abs());
    if m < min_speed {
        return None;
    }
    if v_x * v_w < 0.0 {
        // rolling one way, travelling the other
        return Some(if v_w.abs() >= v_x.abs() { -1.0 } else { 1.0 });
    }
    // same sign (or one of them zero): ratio of magnitudes
    let (vx, vw) = (v_x.abs(), v_w.abs());
    Some(((vx - vw) / m).clamp(-1.0, 1.0))
}

/// Travel speed of each wheel centre along its heading, m/s, for the
/// vehicle's forward and lateral speeds at the reference point (the middle
/// axle), yaw rate `wz` (rad/s), wheel positions `pos[i] = [x_i, y_i]`
/// relative to that point and steering angles `steer[i]` (rad): rigid-body
/// velocity `v + ω × p` projected on the wheel heading
/// `(cos δ_i, sin δ_i)`.
pub fn wheel_travel_speeds(
    v_forward: f64,
    v_lateral: f64,
    wz: f64,
    pos: &[[f64; 2]; 6],
    steer: &[f64; 6],
) -> [f64; 6] {
    std::array::from_fn(|i| {
        let vx = v_forward - wz * pos[i][1];
        let vy = v_lateral + wz * pos[i][0];
        vx * steer[i].cos() + vy * steer[i].sin()
    })
}

/// The chassis motion the slip estimator reads (the rover's outputs).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BodyMotion {
    /// Velocity of the chassis reference point, world frame, m/s.
    pub velocity: [f64; 3],
    /// Angular velocity, chassis frame, rad/s.
    pub angular_velocity: [f64; 3],
    /// Roll, pitch, yaw (`R = R_z(yaw) R_y(pitch) R_x(roll)`), rad.
    pub attitude: [f64; 3],
}

/// `R_z(ψ) R_y(θ) R_x(φ) a` for `[φ, θ, ψ]`.
fn rotate(rpy: [f64; 3], a: [f64; 3]) -> [f64; 3] {
    let (sf, cf) = rpy[0].sin_cos();
    let (st, ct) = rpy[1].sin_cos();
    let (sp, cp) = rpy[2].sin_cos();
    let b = [a[0], cf * a[1] - sf * a[2], sf * a[1] + cf * a[2]];
    let c = [ct * b[0] + st * b[2], b[1], -st * b[0] + ct * b[2]];
    [cp * c[0] - sp * c[1], sp * c[0] + cp * c[1], c[2]]
}

/// Travel speed of each wheel along the ground under it, m/s: the rigid-body
/// velocity of the wheel centre `v + R (ω × p_i)` (`p_i` the wheel centre
/// in the chassis frame relative to the reference point, level pose), its
/// horizontal part along the wheel's horizontal heading (the chassis-frame
/// heading `(cos δ_i, sin δ_i, 0)` rotated to the world), over
/// `cos(slope_i)` (`slope_i` the wheel's contact angle: the wheel centre
/// travels along the ground under it). Rocker and bogie joint rates are not
/// measured and not included.
pub fn wheel_ground_speeds(
    body: &BodyMotion,
    pos: &[[f64; 3]; 6],
    steer: &[f64; 6],
    slope: &[f64; 6],
) -> [f64; 6] {
    let w = body.angular_velocity;
    std::array::from_fn(|i| {
        let p = pos[i];
        let wxp = [
            w[1] * p[2] - w[2] * p[1],
            w[2] * p[0] - w[0] * p[2],
            w[0] * p[1] - w[1] * p[0],
        ];
        let dv = rotate(body.attitude, wxp);
        let v = [body.velocity[0] + dv[0], body.velocity[1] + dv[1]];
        let (sd, cd) = steer[i].sin_cos();
        let h = rotate(body.attitude, [cd, sd, 0.0]);
        let hn = h[0].hypot(h[1]);
        let (hx, hy) = if hn > 1e-9 {
            (h[0] / hn, h[1] / hn)
        } else {
            let (sy, cy) = body.attitude[2].sin_cos();
            (cy, sy)
        };
        (v[0] * hx + v[1] * hy) / slope[i].cos().max(0.1)
    })
}

/// Traction available from the wheels, N (see the module documentation).
pub fn traction_available(
    mu_max: f64,
    normal_force: &[f64; 6],
    torque_limit: f64,
    r: f64,
    alpha: &[f64; 6],
) -> f64 {
    let friction: f64 = mu_max * normal_force.iter().map(|n| n.max(0.0)).sum::<f64>();
    let motors: f64 = alpha
        .iter()
        .map(|a| torque_limit / r * a.cos().max(0.0))
        .sum();
    friction.min(motors)
}

/// Whether the task is feasible: `|T_demand| ≤ T_avail`.
pub fn feasible(traction_demand: f64, traction_available: f64) -> bool {
    traction_demand.abs() <= traction_available
}

/// Traction-control factor on a wheel's torque limit for slip `s` and
/// critical slip `s_c ∈ (0, 1)`, in `[0, 1]` (see the module documentation).
pub fn traction_factor(s: f64, critical: f64) -> f64 {
    if s >= -critical {
        1.0
    } else {
        ((1.0 + s) / (1.0 - critical)).clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn slip_follows_seed_004_eq_1() {
        // driving: the wheel turns faster than it travels -> negative
        assert_relative_eq!(slip_ratio(0.2, 0.25, 1e-3).unwrap(), (0.2 - 0.25) / 0.25);
        // braking: positive
        assert_relative_eq!(slip_ratio(0.25, 0.2, 1e-3).unwrap(), (0.25 - 0.2) / 0.25);
        // spinning in place (EXP-1 stall): -1
        assert_eq!(slip_ratio(0.0, 0.3, 1e-3), Some(-1.0));
        // locked wheel sliding: +1
        assert_eq!(slip_ratio(0.3, 0.0, 1e-3), Some(1.0));
        // pure rolling and standing still: 0
        assert_eq!(slip_ratio(0.3, 0.3, 1e-3), Some(0.0));
        assert_eq!(slip_ratio(1e-4, 5e-4, 1e-3), None);
        // backwards driving is driving
        assert_relative_eq!(slip_ratio(-0.2, -0.25, 1e-3).unwrap(), (0.2 - 0.25) / 0.25);
        assert_eq!(slip_ratio(-0.1, 0.3, 1e-3), Some(-1.0));
    }

    #[test]
    fn wheel_speeds_of_a_turning_body_are_the_rigid_body_field() {
        // yaw rate 0.5 rad/s, forward 1 m/s: left wheels (y = +0.6) slower
        let pos = [
            [0.7, 0.6],
            [0.0, 0.6],
            [-0.7, 0.6],
            [0.7, -0.6],
            [0.0, -0.6],
            [-0.7, -0.6],
        ];
        let v = wheel_travel_speeds(1.0, 0.0, 0.5, &pos, &[0.0; 6]);
        assert_relative_eq!(v[1], 1.0 - 0.5 * 0.6, max_relative = 1e-12);
        assert_relative_eq!(v[4], 1.0 + 0.5 * 0.6, max_relative = 1e-12);
        // a corner wheel steered along its velocity sees its full speed
        let (vx, vy): (f64, f64) = (1.0 - 0.5 * 0.6, 0.5 * 0.7);
        let mut steer = [0.0; 6];
        steer[0] = vy.atan2(vx);
        let v = wheel_travel_speeds(1.0, 0.0, 0.5, &pos, &steer);
        assert_relative_eq!(v[0], vx.hypot(vy), max_relative = 1e-12);
    }

    #[test]
    fn feasibility_is_the_smaller_of_friction_and_motor_limits() {
        let n = [100.0; 6];
        // friction 0.5 * 600 = 300 N; motors 6 * 40 / 0.125 = 1920 N
        assert_relative_eq!(traction_available(0.5, &n, 40.0, 0.125, &[0.0; 6]), 300.0);
        assert_relative_eq!(traction_available(5.0, &n, 40.0, 0.125, &[0.0; 6]), 1920.0);
        assert!(feasible(299.0, 300.0) && feasible(-300.0, 300.0));
        assert!(!feasible(300.1, 300.0));
    }

    #[test]
    fn traction_factor_is_one_below_the_critical_slip_and_zero_spinning() {
        assert_eq!(traction_factor(-0.1, 0.3), 1.0);
        assert_eq!(traction_factor(0.8, 0.3), 1.0);
        assert_eq!(traction_factor(-0.3, 0.3), 1.0);
        assert_relative_eq!(traction_factor(-0.65, 0.3), 0.35 / 0.7);
        assert_eq!(traction_factor(-1.0, 0.3), 0.0);
    }

    #[test]
    fn wheel_ground_speeds_are_the_rigid_body_field_at_the_wheel_centres() {
        // pitching nose up (negative pitch rate about +y left) at 0.1 rad/s:
        // a wheel 0.4 m below the reference point moves forward by 0.04 m/s
        // (ω × p = (wy z, 0, -wy x) with wy = -0.1, z = -0.4)
        let body = BodyMotion {
            velocity: [0.1, 0.0, 0.0],
            angular_velocity: [0.0, -0.1, 0.0],
            attitude: [0.0, 0.0, 0.0],
        };
        let mut pos = [[0.0, 0.6, -0.4]; 6];
        pos[3] = [0.7, -0.6, -0.4];
        let v = wheel_ground_speeds(&body, &pos, &[0.0; 6], &[0.0; 6]);
        assert_relative_eq!(v[0], 0.1 + 0.04, max_relative = 1e-12);
        // yawed 90 degrees, moving along +y, on a 20 degree contact angle
        let a = 20f64.to_radians();
        let body = BodyMotion {
            velocity: [0.0, 0.2, 0.0],
            angular_velocity: [0.0; 3],
            attitude: [0.0, 0.0, std::f64::consts::FRAC_PI_2],
        };
        let v = wheel_ground_speeds(&body, &pos, &[0.0; 6], &[a; 6]);
        assert_relative_eq!(v[3], 0.2 / a.cos(), max_relative = 1e-12);
        // level, no pitch or roll: the planar field of wheel_travel_speeds
        let body = BodyMotion {
            velocity: [1.0, 0.0, 0.0],
            angular_velocity: [0.0, 0.0, 0.5],
            attitude: [0.0; 3],
        };
        let planar: [[f64; 2]; 6] = pos.map(|p| [p[0], p[1]]);
        let steer = [0.3, 0.0, 0.0, -0.2, 0.0, 0.0];
        let a = wheel_ground_speeds(&body, &pos, &steer, &[0.0; 6]);
        let b = wheel_travel_speeds(1.0, 0.0, 0.5, &planar, &steer);
        for i in 0..6 {
            assert_relative_eq!(a[i], b[i], max_relative = 1e-12);
        }
    }
}

//! Steady-state helpers: straight running (closed forms) and steady turning
//! (shear-field model solved for the sprocket speeds).

use contact::Soil;
use serde::{Deserialize, Serialize};

use crate::error::{TrackedError, check_input};
use crate::params::{DriveMode, TrackedParams};
use crate::shear::TrackMotion;
use crate::terra::{
    compaction_resistance, janosi_hanamoto_thrust, track_sinkage, transverse_resistance_coefficient,
};
use crate::vehicle::{TrackedInput, TrackedVehicle};

/// Straight-line steady running at a prescribed track slip (closed forms of
/// seed 003 eq. 21, both tracks, W/2 each).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StraightLineSteadyState {
    /// Total Janosi–Hanamoto thrust of both tracks, N.
    pub thrust: f64,
    /// Total compaction resistance of both tracks, N.
    pub resistance: f64,
    /// Drawbar pull = thrust − resistance, N.
    pub drawbar_pull: f64,
    /// Static sinkage, m.
    pub sinkage: f64,
}

/// Thrust, compaction resistance and drawbar pull of the vehicle running
/// straight at track slip `slip` (drive-positive, in [−1, 1]).
pub fn straight_line_steady_state(
    params: &TrackedParams,
    soil: &Soil,
    slip: f64,
) -> Result<StraightLineSteadyState, TrackedError> {
    params.validate()?;
    let load = 0.5 * params.weight();
    let (b, l) = (params.track_width, params.contact_length);
    let thrust = 2.0 * janosi_hanamoto_thrust(soil, b, l, load, slip)?;
    let resistance = 2.0 * compaction_resistance(soil, b, l, load)?;
    Ok(StraightLineSteadyState {
        thrust,
        resistance,
        drawbar_pull: thrust - resistance,
        sinkage: track_sinkage(soil, b, l, load)?,
    })
}

/// A steady turn solved with the shear-field model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteadyTurn {
    /// CG speed, m/s.
    pub speed: f64,
    /// CG path radius, m (positive turning left).
    pub radius: f64,
    /// Yaw rate speed/radius, rad/s.
    pub yaw_rate: f64,
    /// Body-frame forward velocity, m/s.
    pub u: f64,
    /// Body-frame lateral velocity, m/s.
    pub v: f64,
    /// Longitudinal shift of the turning centre ahead of the CG, s0 = −v/r, m.
    pub turning_centre_shift: f64,
    /// Lateral acceleration a_y = speed²/radius, m/s².
    pub lateral_acceleration: f64,
    /// Required sprocket speeds (left, right), rad/s.
    pub sprocket_speed: [f64; 2],
    /// Required sprocket torques (left, right), N·m.
    pub sprocket_torque: [f64; 2],
    /// Track thrusts (left, right), N.
    pub thrust: [f64; 2],
    /// Track lateral forces (left, right), N.
    pub lateral_force: [f64; 2],
    /// Track loads (left, right), N.
    pub load: [f64; 2],
    /// Compaction resistances (left, right), N.
    pub compaction_resistance: [f64; 2],
    /// Track slips (left, right), drive-positive.
    pub slip: [f64; 2],
    /// Turning resisting moment of the lateral stresses, N·m (eq. 34:
    /// M_r = M_ro + M_ri).
    pub resisting_moment: f64,
    /// Yaw moment of the longitudinal stresses (eq. 31, both tracks) about
    /// the CG, N·m. In a steady turn it balances the resisting moment and the
    /// moment of the compaction resistances.
    pub thrust_moment: f64,
    /// Transverse resistance coefficient from eq. 35 with that moment.
    pub mu_t: f64,
    /// Drive power of both sprockets, W (= dissipation in steady state).
    pub drive_power: f64,
}

/// Solves the steady turn at CG `speed` (m/s, > 0) on a path of `radius`
/// (m, |radius| > tread/2, positive left): finds the sprocket speeds and the
/// sideslip at which the shear forces balance the centripetal force and the
/// yaw moment vanishes (damped Newton, finite-difference Jacobian).
pub fn steady_turn(
    params: &TrackedParams,
    soil: &Soil,
    speed: f64,
    radius: f64,
) -> Result<SteadyTurn, TrackedError> {
    check_input("speed", speed, speed > 0.0, "> 0 m/s")?;
    check_input(
        "radius",
        radius,
        radius.abs() > 0.5 * params.tread,
        "|R| > tread/2 (m); pivot turns are not a steady turn of the CG",
    )?;
    let mut speed_params = params.clone();
    speed_params.drive = DriveMode::Speed;
    speed_params.max_sprocket_speed = f64::MAX;
    let vehicle = TrackedVehicle::new(speed_params, *soil)?;
    let rs = params.sprocket_radius;
    let r = speed / radius;
    let c = params.half_tread();
    let input = TrackedInput::default();
    // Continuation in curvature: start near straight running and tighten the
    // turn, each solve starting from the previous solution (the residual is
    // only piecewise smooth where a track changes from driving to braking).
    let mut z = [speed / rs * 1.001, speed / rs * 1.001, 0.0];
    for k in 1..=CONTINUATION_STEPS {
        let r_k = r * k as f64 / CONTINUATION_STEPS as f64;
        z = solve_turn(&vehicle, &input, speed, r_k, c, z).map_err(|residual| {
            TrackedError::NoSteadyState(format!(
                "Newton did not converge at speed {speed} m/s, radius {} m (residual {residual})",
                speed / r_k
            ))
        })?;
    }
    let (u, v) = (speed * z[2].cos(), speed * z[2].sin());
    let loads = vehicle.track_loads(u * r);
    let mut out = SteadyTurn {
        speed,
        radius,
        yaw_rate: r,
        u,
        v,
        turning_centre_shift: -v / r,
        lateral_acceleration: speed * speed / radius,
        sprocket_speed: [z[0], z[1]],
        sprocket_torque: [0.0; 2],
        thrust: [0.0; 2],
        lateral_force: [0.0; 2],
        load: loads,
        compaction_resistance: [0.0; 2],
        slip: [0.0; 2],
        resisting_moment: 0.0,
        thrust_moment: 0.0,
        mu_t: 0.0,
        drive_power: 0.0,
    };
    for side in 0..2 {
        let belt_speed = rs * z[side];
        let s = vehicle.track_forces(
            side,
            loads[side],
            &TrackMotion {
                u,
                v,
                r,
                belt_speed,
            },
        );
        let y_c = vehicle.patch(side, 0.0).y_centre;
        out.thrust[side] = s.longitudinal;
        out.lateral_force[side] = s.lateral;
        out.sprocket_torque[side] = rs * s.longitudinal;
        out.compaction_resistance[side] =
            compaction_resistance(soil, params.track_width, params.contact_length, loads[side])?;
        out.slip[side] = contact::slip_ratio_drive_positive(belt_speed, u - r * y_c);
        out.resisting_moment -= s.moment_lateral;
        out.thrust_moment += s.moment_longitudinal;
        out.drive_power += belt_speed * s.longitudinal;
    }
    // The resisting moment opposes the yaw rate; eq. 35 takes its magnitude.
    out.mu_t = transverse_resistance_coefficient(
        out.resisting_moment * r.signum(),
        params.weight(),
        params.contact_length,
        out.lateral_acceleration,
        params.gravity,
    )?;
    Ok(out)
}

/// Curvature steps of the steady-turn continuation.
const CONTINUATION_STEPS: usize = 8;

/// Damped Newton for (ω_L, ω_R, β) at CG speed `speed` and yaw rate `r`.
/// Returns the solution or the final residual norm.
fn solve_turn(
    vehicle: &TrackedVehicle,
    input: &TrackedInput,
    speed: f64,
    r: f64,
    c: f64,
    start: [f64; 3],
) -> Result<[f64; 3], f64> {
    let residual = |z: [f64; 3]| -> [f64; 3] {
        let (u, v) = (speed * z[2].cos(), speed * z[2].sin());
        match vehicle.evaluate_accel([u, v, r, z[0], z[1]], input) {
            Ok(a) => [a[0], a[1], a[2] * c],
            Err(_) => [f64::INFINITY; 3],
        }
    };
    let norm = |f: [f64; 3]| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
    let tolerance = 1.0e-11 * vehicle.params().gravity;
    let mut z = start;
    let mut f = residual(z);
    for _ in 0..200 {
        if norm(f) < tolerance {
            return Ok(z);
        }
        let mut jac = nalgebra::Matrix3::<f64>::zeros();
        for k in 0..3 {
            let delta = 1.0e-6 * z[k].abs().max(1.0e-2);
            let (mut zp, mut zm) = (z, z);
            zp[k] += delta;
            zm[k] -= delta;
            let (fp, fm) = (residual(zp), residual(zm));
            for i in 0..3 {
                jac[(i, k)] = (fp[i] - fm[i]) / (2.0 * delta);
            }
        }
        let rhs = nalgebra::Vector3::new(-f[0], -f[1], -f[2]);
        let Some(dz) = jac.lu().solve(&rhs) else {
            return Err(norm(f));
        };
        let mut step = 1.0;
        loop {
            let trial = [
                z[0] + step * dz[0],
                z[1] + step * dz[1],
                z[2] + step * dz[2],
            ];
            let ft = residual(trial);
            if norm(ft) < norm(f) {
                z = trial;
                f = ft;
                break;
            }
            step *= 0.5;
            if step < 1.0e-8 {
                return Err(norm(f));
            }
        }
    }
    if norm(f) < tolerance {
        Ok(z)
    } else {
        Err(norm(f))
    }
}

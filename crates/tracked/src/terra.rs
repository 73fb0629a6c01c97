//! Closed-form track–terrain relations of seed 003 §5 (eqs. 21–23, 35).
//!
//! All functions take the load carried by **one track** unless stated
//! otherwise, SI units, and return `Result` when an argument can be
//! non-physical.

use contact::Soil;

use crate::error::{TrackedError, check_input};

/// Below this |slip| the Janosi–Hanamoto bracket is evaluated by its series
/// `x/2 − x²/6 + x³/24` (x = i·l/K) instead of the cancelling closed form.
const SMALL_SLIP_ARGUMENT: f64 = 1.0e-4;

fn check_patch(width: f64, length: f64, load: f64) -> Result<(), TrackedError> {
    check_input("track_width", width, width > 0.0, "> 0 m")?;
    check_input("contact_length", length, length > 0.0, "> 0 m")?;
    check_input("track_load", load, load >= 0.0, ">= 0 N")
}

/// Static sinkage of a track under uniform pressure p = W/(b·l) (seed 003
/// eq. 21, Bekker): `z0 = (p/k)^(1/n)`, `k = kc/b + kphi`. m.
///
/// Errors when the soil, the patch or the load is not physical, or when
/// `k ≤ 0` (a negative cohesive modulus too large for this width).
pub fn track_sinkage(soil: &Soil, width: f64, length: f64, load: f64) -> Result<f64, TrackedError> {
    soil.validate()?;
    check_patch(width, length, load)?;
    let k = soil.bekker_modulus(width);
    check_input("kc/b + kphi", k, k > 0.0, "> 0 for this track width")?;
    let p = load / (width * length);
    Ok((p / k).powf(1.0 / soil.n))
}

/// Bekker compaction (motion) resistance of one track, N (seed 003 eq. 21,
/// first line). The seed writes `Rc·l = b·l·(W/(b·Ls))^((n+1)/n) /
/// ((n+1)·k^(1/n))` (work done over a length l); dividing by l gives the
/// implemented `Rc = b·k·z0^(n+1)/(n+1)`, identical to
/// `b·p^((n+1)/n)/((n+1)·k^(1/n))`. W is the load on this track.
pub fn compaction_resistance(
    soil: &Soil,
    width: f64,
    length: f64,
    load: f64,
) -> Result<f64, TrackedError> {
    let z0 = track_sinkage(soil, width, length, load)?;
    let k = soil.bekker_modulus(width);
    Ok(width * k * z0.powf(soil.n + 1.0) / (soil.n + 1.0))
}

/// The Janosi–Hanamoto development factor of a track of length l at slip
/// magnitude i: `1 − K/(i·l)·(1 − e^(−i·l/K))`, in [0, 1). For `i·l/K` below
/// 1e-4 the series `x/2 − x²/6 + x³/24` is used (the closed form cancels
/// catastrophically; the limit at i → 0 is 0).
pub fn shear_development_factor(slip_magnitude: f64, length: f64, shear_modulus: f64) -> f64 {
    let x = slip_magnitude.abs() * length / shear_modulus;
    if x < SMALL_SLIP_ARGUMENT {
        x / 2.0 - x * x / 6.0 + x * x * x / 24.0
    } else {
        1.0 - (1.0 - (-x).exp()) / x
    }
}

/// Janosi–Hanamoto tractive effort of one track, N (seed 003 eq. 21, second
/// line): `F = (A·c + W·tan φ)·[1 − K/(i·l)·(1 − e^(−i·l/K))]`, A = b·l.
///
/// Deviation from the printed equation: the seed prints `[1 + K/(i·Ls)…]` and
/// `E·tg φ`; the bracket must be `1 − …` (otherwise F exceeds the shear
/// strength A·c + W·tan φ and does not vanish at zero slip) and E is the load
/// W (Wong, Theory of Ground Vehicles). `slip` is the drive-positive slip
/// `i = (V_t − u)/V_t` (seed 003); a negative slip (braking, skid) gives the
/// mirrored braking force `−F(|i|)` (Wong's braking form with
/// `j = |i|·x`). |slip| must be ≤ 1.
pub fn janosi_hanamoto_thrust(
    soil: &Soil,
    width: f64,
    length: f64,
    load: f64,
    slip: f64,
) -> Result<f64, TrackedError> {
    soil.validate()?;
    check_patch(width, length, load)?;
    check_input("slip", slip, slip.abs() <= 1.0, "-1 <= i <= 1")?;
    let strength = width * length * soil.cohesion + load * soil.friction_angle.tan();
    Ok(slip.signum() * strength * shear_development_factor(slip, length, soil.shear_modulus))
}

/// Longitudinal resistance coefficient from compaction, seed 003 §5:
/// `μr = 2·Rc/W` with Rc the compaction resistance of one track under W/2
/// and W the vehicle weight.
pub fn longitudinal_resistance_coefficient(
    soil: &Soil,
    width: f64,
    length: f64,
    vehicle_weight: f64,
) -> Result<f64, TrackedError> {
    check_input(
        "vehicle_weight",
        vehicle_weight,
        vehicle_weight > 0.0,
        "> 0 N",
    )?;
    Ok(2.0 * compaction_resistance(soil, width, length, 0.5 * vehicle_weight)? / vehicle_weight)
}

/// Empirical longitudinal resistance coefficient from the cone index CI (Pa),
/// as printed in seed 003 §5: `μr = 4.45/Cn + 0.045`, `Cn = 2·CI·b·Ls/W`
/// (mobility number of the vehicle on two tracks; CI in the same force unit
/// per area as W/(b·Ls), so Cn is dimensionless).
pub fn longitudinal_resistance_coefficient_cone_index(
    cone_index: f64,
    width: f64,
    length: f64,
    vehicle_weight: f64,
) -> Result<f64, TrackedError> {
    check_input("cone_index", cone_index, cone_index > 0.0, "> 0 Pa")?;
    check_patch(width, length, vehicle_weight)?;
    check_input(
        "vehicle_weight",
        vehicle_weight,
        vehicle_weight > 0.0,
        "> 0 N",
    )?;
    let cn = 2.0 * cone_index * width * length / vehicle_weight;
    Ok(4.45 / cn + 0.045)
}

/// Lateral shift of the turning centre ahead of the CG, seed 003 §5 (below
/// eq. 22): `s0 = l·a_y/(2·μt·g)`, m. Requires μt > 0.
pub fn turning_centre_shift(
    length: f64,
    lateral_acceleration: f64,
    mu_t: f64,
    gravity: f64,
) -> Result<f64, TrackedError> {
    check_input("mu_t", mu_t, mu_t > 0.0, "> 0")?;
    check_input("gravity", gravity, gravity > 0.0, "> 0 m/s^2")?;
    check_input("lateral_acceleration", lateral_acceleration, true, "finite")?;
    Ok(length * lateral_acceleration / (2.0 * mu_t * gravity))
}

/// Turning resisting moment of the vehicle, N·m, seed 003 eq. 23 corrected:
/// `Mr = μt·W·l/4·[1 − (a_y/(g·μt))²]`.
///
/// Deviation: the seed prints `μt·W·Ls/(8c)·[1 − (a_y/(g μt))]`. That is the
/// per-track thrust increment `Mr/B` of eq. 22 (B = 2c), not the moment, and
/// the bracket lost its square: eq. 35, which the seed derives from this
/// moment, `μt² − 4·Mr/(W·Ls)·μt − (a_y/g)² = 0`, holds only for the
/// corrected form (Wong, Theory of Ground Vehicles, steady turning).
/// W is the vehicle weight.
pub fn turning_resisting_moment(
    mu_t: f64,
    vehicle_weight: f64,
    length: f64,
    lateral_acceleration: f64,
    gravity: f64,
) -> Result<f64, TrackedError> {
    check_input("mu_t", mu_t, mu_t > 0.0, "> 0")?;
    check_input("gravity", gravity, gravity > 0.0, "> 0 m/s^2")?;
    let q = lateral_acceleration / (gravity * mu_t);
    Ok(mu_t * vehicle_weight * length / 4.0 * (1.0 - q * q))
}

/// Outer and inner track thrusts in a steady turn, N, seed 003 eq. 22:
/// `F_o,i = W/2·(1 ± h·a_y/(c·g))·μr + W·a_y·s0/(2·g·R′) ± Mr/B`.
///
/// Deviations: the printed second line divides by `8·B` instead of `8·c`
/// (typo: with B = 2c the outer and inner moment terms must be equal and
/// opposite so that `(F_o − F_i)·B/2` balances Mr) and both brackets lost the
/// square of `a_y/(g·μt)` (see [`turning_resisting_moment`]). `s0` is taken
/// from [`turning_centre_shift`]. Arguments: μr, μt, vehicle weight W (N),
/// contact length l, tread B = 2c, CG height h, CG path radius R′ (m, > 0)
/// and speed v (m/s); `a_y = v²/R′`.
#[allow(clippy::too_many_arguments)]
pub fn turning_thrusts(
    mu_r: f64,
    mu_t: f64,
    vehicle_weight: f64,
    length: f64,
    tread: f64,
    cg_height: f64,
    radius: f64,
    speed: f64,
    gravity: f64,
) -> Result<(f64, f64), TrackedError> {
    check_input("radius", radius, radius > 0.0, "> 0 m")?;
    check_input("tread", tread, tread > 0.0, "> 0 m")?;
    let a_y = speed * speed / radius;
    let c = 0.5 * tread;
    let s0 = turning_centre_shift(length, a_y, mu_t, gravity)?;
    let m_r = turning_resisting_moment(mu_t, vehicle_weight, length, a_y, gravity)?;
    let transfer = cg_height * a_y / (c * gravity);
    let centrifugal = vehicle_weight * a_y * s0 / (2.0 * gravity * radius);
    let outer = 0.5 * vehicle_weight * (1.0 + transfer) * mu_r + centrifugal + m_r / tread;
    let inner = 0.5 * vehicle_weight * (1.0 - transfer) * mu_r + centrifugal - m_r / tread;
    Ok((outer, inner))
}

/// Transverse resistance coefficient μt from the resisting moment of the
/// lateral forces, seed 003 eq. 35: the positive root of
/// `μt² − [4·Mr/(W·Ls)]·μt − (a_y/g)² = 0`, i.e.
/// `μt = 2Mr/(W·l) + √((2Mr/(W·l))² + (a_y/g)²)`.
/// Errors when the root is not positive (Mr ≤ 0 and a_y = 0).
pub fn transverse_resistance_coefficient(
    resisting_moment: f64,
    vehicle_weight: f64,
    length: f64,
    lateral_acceleration: f64,
    gravity: f64,
) -> Result<f64, TrackedError> {
    check_input(
        "vehicle_weight",
        vehicle_weight,
        vehicle_weight > 0.0,
        "> 0 N",
    )?;
    check_input("contact_length", length, length > 0.0, "> 0 m")?;
    check_input("gravity", gravity, gravity > 0.0, "> 0 m/s^2")?;
    check_input("resisting_moment", resisting_moment, true, "finite")?;
    let half_b = 2.0 * resisting_moment / (vehicle_weight * length);
    let q = lateral_acceleration / gravity;
    let mu_t = half_b + (half_b * half_b + q * q).sqrt();
    check_input(
        "mu_t",
        mu_t,
        mu_t > 0.0,
        "resisting moment must be > 0 when a_y = 0",
    )?;
    Ok(mu_t)
}

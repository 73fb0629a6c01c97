//! Slip definitions of the seeds.

/// Below this speed (m/s) the slip denominators are floored so that slip stays
/// finite and continuous at standstill. 1 mm/s is far below any rover speed in
/// the seeds (seed 004's test bed drives at a few cm/s).
pub const SLIP_VELOCITY_FLOOR: f64 = 1.0e-3;

/// Longitudinal slip ratio in the convention of seed 000 (Sapienza, "Slip
/// estimator and Pacejka's magic formula"):
/// `σ = (rω − v)/v` when braking (`rω < v`), `σ = (rω − v)/(rω)` when
/// accelerating (`rω > v`). Positive when driving, in [−1, 1].
///
/// Both branches are the same expression with the larger speed magnitude as
/// denominator, floored at [`SLIP_VELOCITY_FLOOR`]; that form also covers
/// reverse driving (σ < 0 when accelerating backwards).
///
/// `r_omega` is the circumferential speed `r·ω` (m/s), `v` the wheel centre's
/// forward speed over ground (m/s).
pub fn slip_ratio_drive_positive(r_omega: f64, v: f64) -> f64 {
    let denom = r_omega.abs().max(v.abs()).max(SLIP_VELOCITY_FLOOR);
    ((r_omega - v) / denom).clamp(-1.0, 1.0)
}

/// Longitudinal slip ratio in the convention of seed 004 (Yoshida, Asai,
/// Hamano, eq. 1): `s = (vx − vw)/vx` braking, `s = (vx − vw)/vw` accelerating.
/// Negative when accelerating (driving), in [−1, 1]; a wheel spinning on a
/// stalled rover gives `s = −1`. Equal to `−slip_ratio_drive_positive`.
pub fn slip_ratio_drive_negative(r_omega: f64, v: f64) -> f64 {
    -slip_ratio_drive_positive(r_omega, v)
}

/// Slip angle, rad: `atan2(v_y, |v_x|)` with the forward speed floored, so a
/// wheel sliding sideways at standstill has a slip angle of ±π/2.
pub fn slip_angle(v_x: f64, v_y: f64) -> f64 {
    v_y.atan2(v_x.abs().max(SLIP_VELOCITY_FLOOR))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn seed_000_definitions_hold_in_both_regimes() {
        // braking: rω = 0.8, v = 1.0 → (0.8−1)/1 = −0.2
        assert_relative_eq!(slip_ratio_drive_positive(0.8, 1.0), -0.2, epsilon = 1e-12);
        // accelerating: rω = 1.0, v = 0.8 → (1−0.8)/1 = 0.2
        assert_relative_eq!(slip_ratio_drive_positive(1.0, 0.8), 0.2, epsilon = 1e-12);
        // locked wheel and spinning wheel on a stalled vehicle
        assert_relative_eq!(slip_ratio_drive_positive(0.0, 1.0), -1.0, epsilon = 1e-12);
        assert_relative_eq!(slip_ratio_drive_positive(1.0, 0.0), 1.0, epsilon = 1e-12);
    }

    #[test]
    fn seed_004_convention_is_opposite() {
        assert_relative_eq!(slip_ratio_drive_negative(1.0, 0.8), -0.2, epsilon = 1e-12);
        assert_relative_eq!(slip_ratio_drive_negative(0.5, 0.0), -1.0, epsilon = 1e-12);
        assert_relative_eq!(slip_ratio_drive_negative(0.8, 1.0), 0.2, epsilon = 1e-12);
    }

    #[test]
    fn standstill_is_finite_and_zero() {
        assert_eq!(slip_ratio_drive_positive(0.0, 0.0), 0.0);
        assert!(slip_ratio_drive_positive(1e-9, 0.0).is_finite());
    }

    #[test]
    fn reverse_driving_gives_negative_drive_slip() {
        assert_relative_eq!(slip_ratio_drive_positive(-1.0, -0.8), -0.2, epsilon = 1e-12);
    }
}

//! Closed forms of seed 003 eqs. 21–23 and 35 against independent
//! evaluations.

mod common;

use approx::assert_relative_eq;
use common::*;
use tracked::*;

const SLIPS: [f64; 6] = [0.05, 0.1, 0.2, 0.3, 0.4, 0.5];

#[test]
fn compaction_resistance_is_the_work_of_bekker_pressure_per_unit_length() {
    let p = params();
    for (name, soil) in soils() {
        let load = 0.5 * p.weight();
        let rc = compaction_resistance(&soil, p.track_width, p.contact_length, load).unwrap();
        let reference = compaction_by_quadrature(&soil, p.track_width, p.contact_length, load);
        assert_relative_eq!(rc, reference, max_relative = 1e-6);
        assert!(rc > 0.0, "{name}");
    }
}

#[test]
fn janosi_hanamoto_thrust_is_the_integral_of_the_shear_stress_along_the_track() {
    let p = params();
    let load = 0.5 * p.weight();
    for (name, soil) in soils() {
        for slip in SLIPS {
            let f =
                janosi_hanamoto_thrust(&soil, p.track_width, p.contact_length, load, slip).unwrap();
            let reference =
                thrust_by_midpoint(&soil, p.track_width, p.contact_length, load, slip, 200_000);
            assert_relative_eq!(f, reference, max_relative = 1e-6);
            assert!(f > 0.0, "{name} {slip}");
        }
    }
}

#[test]
fn thrust_vanishes_linearly_at_zero_slip_and_is_continuous_across_the_series_switch() {
    let p = params();
    let soil = dry_sand();
    let (b, l, w) = (p.track_width, p.contact_length, 0.5 * p.weight());
    assert_eq!(janosi_hanamoto_thrust(&soil, b, l, w, 0.0).unwrap(), 0.0);
    let strength = b * l * soil.cohesion + w * soil.friction_angle.tan();
    // dF/di at 0 = strength·l/(2K)
    let i = 1e-9;
    assert_relative_eq!(
        janosi_hanamoto_thrust(&soil, b, l, w, i).unwrap() / i,
        strength * l / (2.0 * soil.shear_modulus),
        max_relative = 1e-6
    );
    let switch = 1.0e-4 * soil.shear_modulus / l;
    let below = janosi_hanamoto_thrust(&soil, b, l, w, switch * (1.0 - 1e-9)).unwrap();
    let above = janosi_hanamoto_thrust(&soil, b, l, w, switch * (1.0 + 1e-9)).unwrap();
    assert_relative_eq!(below, above, max_relative = 1e-6);
    // braking mirrors driving
    assert_relative_eq!(
        janosi_hanamoto_thrust(&soil, b, l, w, -0.3).unwrap(),
        -janosi_hanamoto_thrust(&soil, b, l, w, 0.3).unwrap()
    );
}

#[test]
fn thrust_approaches_the_shear_strength_on_a_long_track_at_full_slip() {
    let soil = dry_sand();
    let (b, l, w) = (0.2, 50.0, 1000.0);
    let f = janosi_hanamoto_thrust(&soil, b, l, w, 1.0).unwrap();
    let strength = b * l * soil.cohesion + w * soil.friction_angle.tan();
    // 1 − K/l exactly (e^(−l/K) negligible)
    assert_relative_eq!(
        f,
        strength * (1.0 - soil.shear_modulus / l),
        max_relative = 1e-12
    );
}

#[test]
fn transverse_coefficient_is_the_positive_root_of_eq_35() {
    let (w, l, g) = (1700.0, 0.6, 9.81);
    for (mr, ay) in [(80.0, 0.0), (80.0, 0.5), (10.0, 2.0), (150.0, 1.0)] {
        let mu = transverse_resistance_coefficient(mr, w, l, ay, g).unwrap();
        let residual = mu * mu - 4.0 * mr / (w * l) * mu - (ay / g).powi(2);
        assert!(residual.abs() < 1e-12, "residual {residual}");
        assert!(mu > 0.0);
        // and eq. 23 (corrected) gives the moment back
        assert_relative_eq!(
            turning_resisting_moment(mu, w, l, ay, g).unwrap(),
            mr,
            max_relative = 1e-12
        );
    }
    assert!(transverse_resistance_coefficient(-1.0, w, l, 0.0, g).is_err());
}

#[test]
fn turning_thrusts_balance_force_and_moment_of_eq_22() {
    let (mu_r, mu_t, w, l, tread, h, radius, speed, g) =
        (0.05, 0.5, 1700.0, 0.6, 0.55, 0.3, 4.0, 0.8, 9.81);
    let (fo, fi) = turning_thrusts(mu_r, mu_t, w, l, tread, h, radius, speed, g).unwrap();
    let ay = speed * speed / radius;
    let s0 = l * ay / (2.0 * mu_t * g);
    let mr = mu_t * w * l / 4.0 * (1.0 - (ay / (g * mu_t)).powi(2));
    let ro = 0.5 * w * (1.0 + 2.0 * h * ay / (tread * g)) * mu_r;
    let ri = 0.5 * w * (1.0 - 2.0 * h * ay / (tread * g)) * mu_r;
    // longitudinal balance: thrusts = resistances + rearward component of the centrifugal force
    assert_relative_eq!(
        fo + fi,
        ro + ri + w / g * ay * s0 / radius,
        max_relative = 1e-12
    );
    // yaw balance about the CG
    assert_relative_eq!(
        (fo - fi) * tread / 2.0,
        mr + (ro - ri) * tread / 2.0,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        turning_centre_shift(l, ay, mu_t, g).unwrap(),
        s0,
        max_relative = 1e-14
    );
}

#[test]
fn resistance_coefficients_follow_seed_003() {
    let p = params();
    let soil = dry_sand();
    let w = p.weight();
    let rc = compaction_resistance(&soil, p.track_width, p.contact_length, 0.5 * w).unwrap();
    assert_relative_eq!(
        longitudinal_resistance_coefficient(&soil, p.track_width, p.contact_length, w).unwrap(),
        2.0 * rc / w
    );
    let ci = 300.0e3;
    let cn = 2.0 * ci * p.track_width * p.contact_length / w;
    assert_relative_eq!(
        longitudinal_resistance_coefficient_cone_index(ci, p.track_width, p.contact_length, w)
            .unwrap(),
        4.45 / cn + 0.045
    );
}

#[test]
fn shear_field_in_straight_running_reproduces_janosi_hanamoto() {
    let p = params();
    for (_, soil) in soils() {
        let vehicle_s = TrackedVehicle::new(p.clone(), soil).unwrap();
        let load = 0.5 * p.weight();
        for slip in SLIPS {
            let belt_speed = 0.5;
            let motion = TrackMotion {
                u: (1.0 - slip) * belt_speed,
                v: 0.0,
                r: 0.0,
                belt_speed,
            };
            for side in 0..2 {
                let f = vehicle_s.track_forces(side, load, &motion);
                let jh = janosi_hanamoto_thrust(&soil, p.track_width, p.contact_length, load, slip)
                    .unwrap();
                assert_relative_eq!(f.longitudinal, jh, max_relative = 1e-8);
                assert!(f.lateral.abs() < 1e-9 * jh);
                // dissipation = thrust × slip velocity
                assert_relative_eq!(f.dissipation, jh * slip * belt_speed, max_relative = 1e-8);
            }
        }
    }
}

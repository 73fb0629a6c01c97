//! Straight running: the dynamic vehicle driven at a constant sprocket speed
//! settles at the slip where the Janosi–Hanamoto thrust (eq. 21) balances the
//! compaction resistance (eq. 21) plus the drawbar load.

mod common;

use common::*;
use contact::Soil;
use tracked::*;

/// Independent closed form of the seed's eq. 21 (corrected bracket), both tracks.
fn net_force(soil: &Soil, p: &TrackedParams, slip: f64, drawbar: f64) -> f64 {
    let (b, l) = (p.track_width, p.contact_length);
    let w = 0.5 * p.weight();
    let k = soil.kc / b + soil.kphi;
    let rc =
        b * (w / (b * l)).powf((soil.n + 1.0) / soil.n) / ((soil.n + 1.0) * k.powf(1.0 / soil.n));
    let x = slip * l / soil.shear_modulus;
    let f =
        (b * l * soil.cohesion + w * soil.friction_angle.tan()) * (1.0 - (1.0 - (-x).exp()) / x);
    2.0 * f - 2.0 * rc - drawbar
}

fn equilibrium_slip(soil: &Soil, p: &TrackedParams, drawbar: f64) -> f64 {
    let (mut lo, mut hi) = (1e-12, 0.99);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if net_force(soil, p, mid, drawbar) < 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn constant_sprocket_speed_settles_where_thrust_equals_resistance_plus_drawbar_load() {
    let p = params();
    for (name, soil) in soils() {
        let vehicle = TrackedVehicle::new(p.clone(), soil).unwrap();
        let strength = 2.0
            * (p.track_width * p.contact_length * soil.cohesion
                + 0.5 * p.weight() * soil.friction_angle.tan());
        for fraction in [0.0, 0.2, 0.5, 0.8] {
            let drawbar = fraction * strength;
            let omega = 5.0;
            let input = TrackedInput {
                left: omega,
                right: omega,
                drawbar_force: drawbar,
            };
            let mut state = vehicle.initial_state();
            for _ in 0..400 {
                vehicle.step(&mut state, &input, 0.01).unwrap();
            }
            let out = vehicle.outputs(&state, &input).unwrap();
            let expected = equilibrium_slip(&soil, &p, drawbar);
            let v_t = p.sprocket_radius * omega;
            let slip = (v_t - state.u) / v_t;
            assert!(
                (slip - expected).abs() < 1e-6 * expected.max(1e-3),
                "{name}, drawbar {drawbar:.1} N: slip {slip} vs closed form {expected}"
            );
            assert!((out.left.slip - slip).abs() < 1e-12 && (out.right.slip - slip).abs() < 1e-12);
            assert!(state.v.abs() < 1e-9 && state.yaw_rate.abs() < 1e-9 && state.y.abs() < 1e-9);
            // thrust reported = closed form at that slip
            let ss = straight_line_steady_state(&p, &soil, slip).unwrap();
            let thrust = out.left.thrust + out.right.thrust;
            assert!(
                (thrust - ss.thrust).abs() < 1e-6 * ss.thrust.max(1.0),
                "{thrust} vs {}",
                ss.thrust
            );
            assert!(
                (ss.drawbar_pull - drawbar).abs() < 1e-4 * strength,
                "{} vs {drawbar}",
                ss.drawbar_pull
            );
        }
    }
}

#[test]
fn straight_line_helper_gives_drawbar_pull_as_thrust_minus_compaction() {
    let p = params();
    for (_, soil) in soils() {
        for slip in [0.05, 0.1, 0.2, 0.3, 0.4, 0.5] {
            let ss = straight_line_steady_state(&p, &soil, slip).unwrap();
            assert!((ss.drawbar_pull - net_force(&soil, &p, slip, 0.0)).abs() < 1e-9 * ss.thrust);
            assert!(ss.thrust > 0.0 && ss.resistance > 0.0 && ss.sinkage > 0.0);
        }
    }
}

#[test]
fn reverse_driving_mirrors_forward_driving() {
    let p = params();
    let vehicle = TrackedVehicle::new(p, dry_sand()).unwrap();
    let fwd = TrackedInput {
        left: 4.0,
        right: 4.0,
        drawbar_force: 0.0,
    };
    let rev = TrackedInput {
        left: -4.0,
        right: -4.0,
        drawbar_force: 0.0,
    };
    let (mut a, mut b) = (vehicle.initial_state(), vehicle.initial_state());
    for _ in 0..200 {
        vehicle.step(&mut a, &fwd, 0.01).unwrap();
        vehicle.step(&mut b, &rev, 0.01).unwrap();
    }
    assert!(
        (a.u + b.u).abs() < 1e-9 && (a.x + b.x).abs() < 1e-9,
        "{} {}",
        a.u,
        b.u
    );
}

//! Static equilibrium on flat ground against seed 000's quasi-static normal
//! force distribution.

mod common;

use rover::{RoverInput, quasi_static_normal_forces, static_normal_forces};
use terrain::Profile;

#[test]
fn flat_ground_normal_forces_match_the_lever_rule_of_seed_000() {
    for name in ["tohoku", "ed4060", "mer"] {
        let p = common::params(name);
        let weight = p.total_mass() * p.gravity;
        let exact = static_normal_forces(&p);
        let r = common::rover(p.clone(), Profile::flat(0.0).unwrap());
        let st = r.initial_state(0.0, 0.0, 0.0).unwrap();
        let out = r.outputs(&st, &RoverInput::default()).unwrap();
        let n: Vec<f64> = out.wheels.iter().map(|w| w.normal_force).collect();
        let sum: f64 = n.iter().sum();
        println!(
            "{name}: N = {n:?}, exact = {exact:?}, seed000 = {:?}",
            quasi_static_normal_forces(&p)
        );
        assert!(
            (sum - weight).abs() < 1e-3 * weight,
            "{name}: sum {sum} vs weight {weight}"
        );
        for side in 0..2 {
            for k in 0..3 {
                let rel = (n[3 * side + k] - exact[k]).abs() / exact[k];
                assert!(
                    rel < 0.01,
                    "{name}: wheel {k} side {side}: {} vs {} ({rel})",
                    n[3 * side + k],
                    exact[k]
                );
            }
        }
    }
}

#[test]
fn with_massless_links_and_the_weight_over_the_pivot_the_rover_obeys_seed_000_exactly() {
    // seed 000's assumptions: all weight at the rocker pivot, massless links
    let mut p = common::params("mer");
    p.geometry.pivot_x = 0.0; // chassis centre of mass straight above the pivot
    let tiny = 1e-6 * p.chassis.mass;
    p.rocker.mass = tiny;
    p.bogie.mass = tiny;
    p.wheel.mass = tiny;
    p.wheel.spin_inertia = 0.5 * tiny * p.geometry.wheel_radius.powi(2);
    p.wheel.transverse_inertia = p.wheel.spin_inertia;
    let seed = quasi_static_normal_forces(&p);
    let r = common::rover(p.clone(), Profile::flat(0.0).unwrap());
    let st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    let out = r.outputs(&st, &RoverInput::default()).unwrap();
    // mer: rocker wheel in front, so [front, middle, rear] = [N1, N2, N3]
    for (k, (w, expected)) in out.wheels.iter().zip(seed).enumerate() {
        let n = w.normal_force;
        println!("wheel {k}: {n:.3} N, seed 000 {expected:.3} N");
        assert!((n - expected).abs() < 0.01 * expected);
    }
    // and the lever rule itself: N1 + N2 + N3 = mg/2
    let half = 0.5 * p.total_mass() * p.gravity;
    assert!((seed.iter().sum::<f64>() - half).abs() < 1e-9 * half);
}

#[test]
fn parameter_files_load_and_bad_values_are_refused_with_name_value_and_range() {
    for name in ["tohoku", "ed4060", "mer"] {
        let p = common::params(name);
        assert_eq!(p.name, name);
    }
    assert!(
        (common::params("tohoku").total_mass() - 8.0).abs() < 1e-9,
        "seed 004: 8.0 kg"
    );
    assert!(
        (common::params("mer").total_mass() - 174.0).abs() < 1e-9,
        "seed 002: 174 kg"
    );
    let mut p = common::params("tohoku");
    p.geometry.wheel_radius = -0.045;
    let err = p.validate().unwrap_err().to_string();
    assert!(
        err.contains("geometry.wheel_radius") && err.contains("-0.045") && err.contains("> 0"),
        "{err}"
    );
    let mut p = common::params("tohoku");
    p.chassis.inertia = [1.0, 0.1, 0.1];
    assert!(p.validate().unwrap_err().to_string().contains("triangle"));
    let mut p = common::params("tohoku");
    p.contact.damping = f64::NAN;
    assert!(p.validate().is_err());
    let mut p = common::params("tohoku");
    p.limits.max_tilt = 2.0;
    assert!(p.validate().is_err());
    let text =
        include_str!("../../../models/rover/tohoku.toml").replace("mass = 5.2", "mass = -5.2");
    let err = rover::RoverParams::from_toml_str(&text)
        .unwrap_err()
        .to_string();
    assert!(err.contains("chassis.mass"), "{err}");
    let err = rover::RoverParams::from_toml_str("name = 3").unwrap_err();
    assert!(matches!(err, rover::RoverError::Toml(_)));
}

#[test]
fn jacobian_reuse_settings_default_to_a_fresh_jacobian_and_are_range_checked() {
    // a parameter file without them (the format before the reuse) loads with
    // a fresh contact Jacobian at every step
    let text = include_str!("../../../models/rover/tohoku.toml")
        .lines()
        .filter(|l| !l.starts_with("jacobian_reuse"))
        .collect::<Vec<_>>()
        .join("\n");
    let p = rover::RoverParams::from_toml_str(&text).unwrap();
    assert_eq!(p.numerics.jacobian_reuse, 1);
    assert_eq!(p.numerics.jacobian_tolerance, 0.2);
    let mut p = common::params("tohoku");
    p.numerics.jacobian_reuse = 0;
    let err = p.validate().unwrap_err().to_string();
    assert!(
        err.contains("numerics.jacobian_reuse") && err.contains("1 <="),
        "{err}"
    );
    let mut p = common::params("tohoku");
    p.numerics.jacobian_tolerance = 0.0;
    let err = p.validate().unwrap_err().to_string();
    assert!(err.contains("numerics.jacobian_tolerance"), "{err}");
}

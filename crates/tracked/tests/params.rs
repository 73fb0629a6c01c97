//! Non-physical parameters and inputs are refused with a message naming the
//! parameter, its value and the allowed range.

mod common;

use common::*;
use tracked::*;

#[test]
fn default_parameter_file_loads_and_validates() {
    let p = params();
    assert_eq!(p.mass, 174.0);
    assert!(TrackedVehicle::new(p, dry_sand()).is_ok());
}

type Mutation = Box<dyn Fn(&mut TrackedParams)>;

#[test]
fn non_physical_parameters_are_refused_with_name_value_and_range() {
    let cases: Vec<(&str, Mutation, &str)> = vec![
        (
            "contact_length",
            Box::new(|p| p.contact_length = -0.6),
            "-0.6",
        ),
        ("track_width", Box::new(|p| p.track_width = 0.0), "0"),
        ("tread", Box::new(|p| p.tread = 0.1), "0.1"),
        ("mass", Box::new(|p| p.mass = f64::NAN), "NaN"),
        ("yaw_inertia", Box::new(|p| p.yaw_inertia = -1.0), "-1"),
        (
            "cg_longitudinal_offset",
            Box::new(|p| p.cg_longitudinal_offset = 0.2),
            "0.2",
        ),
        ("cg_height", Box::new(|p| p.cg_height = -0.1), "-0.1"),
        (
            "sprocket_radius",
            Box::new(|p| p.sprocket_radius = 0.0),
            "0",
        ),
        (
            "max_sprocket_speed",
            Box::new(|p| p.max_sprocket_speed = 0.0),
            "0",
        ),
        (
            "max_sprocket_torque",
            Box::new(|p| p.max_sprocket_torque = -5.0),
            "-5",
        ),
        ("drive_inertia", Box::new(|p| p.drive_inertia = 0.0), "0"),
        ("gravity", Box::new(|p| p.gravity = f64::INFINITY), "inf"),
        (
            "quadrature_points_length",
            Box::new(|p| p.quadrature_points_length = 1),
            "1",
        ),
        ("max_substep", Box::new(|p| p.max_substep = 1.0), "1"),
    ];
    for (name, mutate, value) in cases {
        let mut p = params();
        mutate(&mut p);
        let err = TrackedVehicle::new(p, dry_sand()).unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, TrackedError::Parameter { .. }), "{msg}");
        assert!(msg.contains(name) && msg.contains(value), "{msg}");
        assert!(msg.contains("range"), "{msg}");
    }
}

#[test]
fn non_physical_soil_is_refused() {
    let mut soil = dry_sand();
    soil.shear_modulus = -0.01;
    let err = TrackedVehicle::new(params(), soil).unwrap_err();
    assert!(err.to_string().contains("shear_modulus"), "{err}");
    let mut soil = dry_sand();
    soil.kphi = -1.0e6;
    soil.kc = 1.0;
    assert!(TrackedVehicle::new(params(), soil).is_err());
}

#[test]
fn bad_inputs_and_step_sizes_are_refused_without_panicking() {
    let vehicle = TrackedVehicle::new(params(), dry_sand()).unwrap();
    let mut state = vehicle.initial_state();
    let ok = TrackedInput {
        left: 1.0,
        right: 1.0,
        drawbar_force: 0.0,
    };
    for h in [0.0, -0.01, f64::NAN] {
        let err = vehicle.step(&mut state, &ok, h).unwrap_err();
        assert!(err.to_string().contains('h'), "{err}");
    }
    let bad = TrackedInput {
        left: f64::NAN,
        ..ok
    };
    assert!(
        vehicle
            .step(&mut state, &bad, 0.01)
            .unwrap_err()
            .to_string()
            .contains("left")
    );
    assert_eq!(state, vehicle.initial_state());
    assert!(straight_line_steady_state(&params(), &dry_sand(), 1.5).is_err());
    assert!(steady_turn(&params(), &dry_sand(), 0.5, 0.1).is_err());
    assert!(janosi_hanamoto_thrust(&dry_sand(), 0.1, 0.5, -1.0, 0.1).is_err());
}

#[test]
fn unknown_or_malformed_toml_is_refused() {
    let text = format!("{DEFAULT_TOML}\nwheel_count = 4\n");
    assert!(matches!(
        TrackedParams::from_toml_str(&text),
        Err(TrackedError::Parse(_))
    ));
    let text = DEFAULT_TOML.replace("mass = 174.0", "mass = -174.0");
    let err = TrackedParams::from_toml_str(&text).unwrap_err();
    assert!(err.to_string().contains("mass = -174"), "{err}");
}

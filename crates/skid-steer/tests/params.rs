//! Non-physical parameters and inputs are refused with a message naming the
//! parameter, its value and the allowed range.

mod common;

use common::*;
use skid_steer::*;

type Mutation = Box<dyn Fn(&mut SkidSteerParams)>;

#[test]
fn non_physical_parameters_are_refused_with_name_value_and_range() {
    let cases: Vec<(&str, Mutation, &str)> = vec![
        ("mass", Box::new(|p| p.mass = 0.0), "0"),
        ("yaw_inertia", Box::new(|p| p.yaw_inertia = -2.0), "-2"),
        ("wheelbase", Box::new(|p| p.wheelbase = f64::NAN), "NaN"),
        (
            "cg_to_front_axle",
            Box::new(|p| p.cg_to_front_axle = 1.5),
            "1.5",
        ),
        ("half_tread", Box::new(|p| p.half_tread = 0.0), "0"),
        ("wheel_radius", Box::new(|p| p.wheel_radius = -0.1), "-0.1"),
        (
            "rolling_resistance",
            Box::new(|p| p.rolling_resistance = 1.2),
            "1.2",
        ),
        (
            "lateral_coulomb",
            Box::new(|p| p.lateral_coulomb = -0.3),
            "-0.3",
        ),
        (
            "lateral_viscous",
            Box::new(|p| p.lateral_viscous = -1.0),
            "-1",
        ),
        ("sign_velocity", Box::new(|p| p.sign_velocity = 0.0), "0"),
        (
            "max_wheel_torque",
            Box::new(|p| p.max_wheel_torque = 0.0),
            "0",
        ),
        ("max_substep", Box::new(|p| p.max_substep = 0.5), "0.5"),
    ];
    for (name, mutate, value) in cases {
        let mut p = params();
        mutate(&mut p);
        let err = SkidSteerVehicle::new(p).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains(name) && msg.contains(value) && msg.contains("range"),
            "{msg}"
        );
    }
}

#[test]
fn bad_inputs_are_refused_and_leave_the_state_untouched() {
    let vehicle = SkidSteerVehicle::new(params()).unwrap();
    let mut state = vehicle.initial_state();
    assert!(
        vehicle
            .step(
                &mut state,
                &SkidSteerInput {
                    left: f64::NAN,
                    right: 0.0
                },
                0.01
            )
            .is_err()
    );
    assert!(
        vehicle
            .step(&mut state, &SkidSteerInput::default(), -1.0)
            .is_err()
    );
    assert_eq!(state, vehicle.initial_state());
}

#[test]
fn unknown_fields_in_the_toml_are_refused() {
    let text = format!("{DEFAULT_TOML}\ntrack_width = 0.2\n");
    assert!(matches!(
        SkidSteerParams::from_toml_str(&text),
        Err(SkidSteerError::Parse(_))
    ));
}

#[test]
fn failing_contact_model_is_reported_with_the_wheel_number() {
    #[derive(Debug)]
    struct Broken;
    impl contact::ContactModel for Broken {
        fn name(&self) -> &str {
            "broken"
        }
        fn evaluate(
            &self,
            _: &contact::ContactInput,
        ) -> Result<contact::ContactOutput, contact::ContactError> {
            Ok(contact::ContactOutput {
                lateral_force: f64::NAN,
                ..contact::ContactOutput::NONE
            })
        }
    }
    let models: [Box<dyn contact::ContactModel>; 4] = [
        Box::new(RegularisedCoulomb {
            mu: 0.5,
            rolling: 0.0,
            v0: 0.01,
        }),
        Box::new(Broken),
        Box::new(RegularisedCoulomb {
            mu: 0.5,
            rolling: 0.0,
            v0: 0.01,
        }),
        Box::new(RegularisedCoulomb {
            mu: 0.5,
            rolling: 0.0,
            v0: 0.01,
        }),
    ];
    let vehicle = SkidSteerVehicle::with_contact_models(params(), models).unwrap();
    let mut state = vehicle.initial_state();
    let err = vehicle
        .step(
            &mut state,
            &SkidSteerInput {
                left: 1.0,
                right: 1.0,
            },
            0.01,
        )
        .unwrap_err();
    assert!(
        err.to_string().contains("wheel 2") && err.to_string().contains("lateral_force"),
        "{err}"
    );
}

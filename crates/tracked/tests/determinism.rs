//! The state is complete: continuing from a clone (or a serialized copy) is
//! bit-identical.

mod common;

use common::*;
use tracked::*;

#[test]
fn continuing_from_a_cloned_or_serialized_state_is_bit_identical() {
    let mut p = params();
    for mode in [DriveMode::Speed, DriveMode::Torque] {
        p.drive = mode;
        let vehicle = TrackedVehicle::new(p.clone(), lete_sand()).unwrap();
        let mut state = vehicle.initial_state();
        let input = TrackedInput {
            left: 5.0,
            right: 7.0,
            drawbar_force: 0.0,
        };
        for _ in 0..37 {
            vehicle.step(&mut state, &input, 0.0137).unwrap();
        }
        let mut copy = state.clone();
        let bytes = postcard::to_allocvec(&state).unwrap();
        let mut restored: TrackedState = postcard::from_bytes(&bytes).unwrap();
        assert_eq!(restored, state);
        let input2 = TrackedInput {
            left: -3.0,
            right: 6.0,
            drawbar_force: 10.0,
        };
        for _ in 0..50 {
            vehicle.step(&mut state, &input2, 0.02).unwrap();
            vehicle.step(&mut copy, &input2, 0.02).unwrap();
            vehicle.step(&mut restored, &input2, 0.02).unwrap();
        }
        assert_eq!(state, copy);
        assert_eq!(state, restored);
        assert_eq!(
            vehicle.outputs(&state, &input2).unwrap(),
            vehicle.outputs(&copy, &input2).unwrap()
        );
    }
}

//! Power balance: drive power = dT/dt + shear and compaction dissipation +
//! drawbar power, instantaneously and integrated over transients.

mod common;

use common::*;
use tracked::*;

fn check_instantaneous(vehicle: &TrackedVehicle, state: &TrackedState, input: &TrackedInput) {
    let o = vehicle.outputs(state, input).unwrap();
    let rhs =
        o.kinetic_energy_rate + o.shear_dissipation + o.compaction_dissipation + o.drawbar_power;
    let scale = o.drive_power.abs() + o.shear_dissipation + 1.0;
    assert!(
        (o.drive_power - rhs).abs() < 1e-9 * scale,
        "P = {} vs {}",
        o.drive_power,
        rhs
    );
    assert!(o.shear_dissipation >= 0.0 && o.compaction_dissipation >= 0.0);
}

#[test]
fn drive_power_equals_kinetic_energy_rate_plus_dissipation_at_any_state() {
    let mut p = params();
    for mode in [DriveMode::Speed, DriveMode::Torque] {
        p.drive = mode;
        let vehicle = TrackedVehicle::new(p.clone(), clayey_soil()).unwrap();
        for (u, v, r, wl, wr) in [
            (0.3, 0.02, 0.1, 2.0, 5.0),
            (-0.2, -0.05, -0.4, -3.0, 1.0),
            (0.0, 0.0, 0.8, -4.0, 4.0),
            (0.5, 0.1, 0.0, 0.0, 0.0),
        ] {
            let state = TrackedState {
                u,
                v,
                yaw_rate: r,
                sprocket_speed_left: wl,
                sprocket_speed_right: wr,
                ..TrackedState::at_rest()
            };
            check_instantaneous(
                &vehicle,
                &state,
                &TrackedInput {
                    left: 30.0,
                    right: -10.0,
                    drawbar_force: 50.0,
                },
            );
        }
    }
}

fn integrated_balance(mode: DriveMode, commands: [(f64, f64); 3]) {
    let mut p = params();
    p.drive = mode;
    let vehicle = TrackedVehicle::new(p, dry_sand()).unwrap();
    let mut state = vehicle.initial_state();
    let mut input = TrackedInput {
        left: 0.0,
        right: 0.0,
        drawbar_force: 40.0,
    };
    let ke0 = vehicle.outputs(&state, &input).unwrap().kinetic_energy;
    for (left, right) in commands {
        input.left = left;
        input.right = right;
        for _ in 0..100 {
            vehicle.step(&mut state, &input, 0.01).unwrap();
        }
    }
    let o = vehicle.outputs(&state, &input).unwrap();
    let balance = o.kinetic_energy - ke0 + o.dissipated_energy + o.drawbar_work;
    assert!(o.drive_energy > 1.0);
    assert!(
        (o.drive_energy - balance).abs() < 5e-3 * o.drive_energy,
        "{mode:?}: drive {} J vs ΔT + dissipation + drawbar {} J",
        o.drive_energy,
        balance
    );
    check_instantaneous(&vehicle, &state, &input);
}

#[test]
fn integrated_drive_energy_equals_kinetic_energy_gain_plus_dissipation_speed_mode() {
    integrated_balance(DriveMode::Speed, [(4.0, 4.0), (3.0, 6.0), (6.0, 6.0)]);
}

#[test]
fn integrated_drive_energy_equals_kinetic_energy_gain_plus_dissipation_torque_mode() {
    integrated_balance(
        DriveMode::Torque,
        [(40.0, 40.0), (20.0, 60.0), (-30.0, -30.0)],
    );
}

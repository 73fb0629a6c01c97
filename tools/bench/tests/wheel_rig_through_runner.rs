//! The bundled wheel_rig FMU driven by the Rust runner (an importer written
//! independently of the FMI layer): the same published magic-formula values
//! the pytest suite checks through fmpy, an input table, and a serialized
//! FMU-state round trip. Needs `target/fmu/wheel_rig.fmu` (tools/test.sh
//! bundles before running the cargo tests).

use fmu_bench::{initialized, load, real_outputs, vr};
use fmu_runner::{InputTable, SimulationOptions, StepSchedule, simulate};

#[test]
fn dry_tarmac_magic_formula_values_through_the_runner() {
    let fmu = load("wheel_rig");
    for (slip, expected) in [(0.05, 0.73562), (0.1, 0.95584), (0.2, 0.99918)] {
        let options = SimulationOptions {
            stop_time: Some(0.05),
            step: Some(StepSchedule::Fixed(0.01)),
            start_values: vec![
                ("contact.model".into(), "pacejka".into()),
                ("cmd.slip".into(), slip.to_string()),
            ],
            ..SimulationOptions::default()
        };
        let result = simulate(&fmu, &options).expect("simulate");
        let dp = result.column("drawbar_pull_coefficient").expect("column");
        assert!(
            (dp.last().unwrap() - expected).abs() < 1e-5,
            "slip {slip}: {dp:?}"
        );
    }
}

#[test]
fn input_table_drives_the_slip() {
    let fmu = load("wheel_rig");
    let table =
        InputTable::from_csv_str("time,cmd.slip\n0,0\n1,0.5\n", "inline table").expect("table");
    let options = SimulationOptions {
        stop_time: Some(1.0),
        step: Some(StepSchedule::Fixed(0.1)),
        input: Some(table),
        ..SimulationOptions::default()
    };
    let result = simulate(&fmu, &options).expect("simulate");
    let slip = result.column("slip_ratio_drive_positive").expect("column");
    assert!(
        slip.windows(2).all(|w| w[1] >= w[0]),
        "slip follows the ramp: {slip:?}"
    );
    assert!(*slip.last().unwrap() > 0.4);
}

#[test]
fn serialized_state_round_trip_is_bit_identical() {
    let fmu = load("wheel_rig");
    let outs = real_outputs(&fmu);
    let slip = vr(&fmu, "cmd.slip");
    let mut a = initialized(&fmu, &[("contact.model", 4)]);
    let mut t = 0.0;
    let run = |inst: &mut fmu_runner::Instance, t0: f64| {
        let mut rows = Vec::new();
        let mut t = t0;
        for i in 0..20 {
            inst.set_real(&[slip], &[0.1 + 0.01 * i as f64]).unwrap();
            inst.do_step(t, 0.01, true).unwrap();
            t += 0.01;
            rows.push(inst.get_real(&outs).unwrap());
        }
        rows
    };
    run(&mut a, t);
    t += 0.2;
    let state = a.get_state().unwrap();
    let bytes = a.serialize_state(&state).unwrap();
    let first = run(&mut a, t);
    let mut b = initialized(&fmu, &[("contact.model", 4)]);
    let restored = b.deserialize_state(&bytes).unwrap();
    b.set_state(&restored).unwrap();
    let second = run(&mut b, t);
    assert_eq!(first, second);
}

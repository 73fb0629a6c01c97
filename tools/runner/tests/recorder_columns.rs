//! The recorder reads the Real columns straight into the row when they are
//! one run of columns and through a buffer otherwise, copied run of columns
//! by run: whatever the order of
//! the requested outputs, every column holds the variable it names (checked
//! against the default run's columns, read by name).

use fmu_runner::{SimulationOptions, StepSchedule, simulate};

mod common;
use common::fixture;

#[test]
fn every_order_of_outputs_records_the_named_variables() {
    let (_dir, fmu) = fixture();
    let run = |outputs: Option<&[&str]>| {
        simulate(
            &fmu,
            &SimulationOptions {
                stop_time: Some(1.0),
                step: Some(StepSchedule::Fixed(0.05)),
                outputs: outputs.map(|o| o.iter().map(|s| (*s).to_owned()).collect()),
                ..Default::default()
            },
        )
        .unwrap()
    };
    let reference = run(None);
    assert_eq!(reference.columns, ["time", "x", "v", "steps"]);
    let column = |name: &str| -> Vec<f64> {
        let j = reference.columns.iter().position(|c| c == name).unwrap();
        reference.rows.iter().map(|r| r[j]).collect()
    };
    for order in [
        &["steps", "x", "v"][..],               // a run of Reals after an Integer
        &["x", "steps", "v"][..],               // Reals apart
        &["v", "x"][..],                        // a run, in another order
        &["steps", "v", "steps", "x", "v"][..], // repeated, apart
        &["x", "v", "steps", "v", "x", "steps"][..], // two runs of two, apart
        &["v"][..],
    ] {
        let r = run(Some(order));
        assert_eq!(r.rows.len(), reference.rows.len());
        for (j, name) in order.iter().enumerate() {
            let got: Vec<f64> = r.rows.iter().map(|row| row[j + 1]).collect();
            let want = column(name);
            assert!(
                got.iter()
                    .zip(&want)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "{order:?}: column {name} differs"
            );
        }
    }
}

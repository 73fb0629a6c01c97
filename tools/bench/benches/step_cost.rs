//! Cost of one communication step of the wheel_rig FMU through the Rust
//! runner (fmi2SetReal of the slip, alternating so that every step does
//! real work, + fmi2DoStep + fmi2GetReal of every output) for each contact
//! model, next to the cost of the same physics called directly. The
//! difference is the price of the FMI layer; `tools/bench/fmpy_step.py`
//! measures the same step through fmpy.

use std::hint::black_box;

use contact::ContactModel;
use contact_registry::{ContactChoice, ContactConfig};
use criterion::{Criterion, criterion_group, criterion_main};
use fmu_bench::{initialized, load, real_outputs, vr};
use single_wheel_rig::{DriveMode, RigInput, RigParams, WheelRig};

const H: f64 = 0.01;

fn wheel_rig_step(c: &mut Criterion) {
    let fmu = load("wheel_rig");
    let outs = real_outputs(&fmu);
    let slip = vr(&fmu, "cmd.slip");
    let mut group = c.benchmark_group("wheel_rig");
    for (choice, name, _) in ContactChoice::ALL
        .iter()
        .filter(|(c, _, _)| *c != ContactChoice::Plugin)
    {
        let mut inst = initialized(&fmu, &[("contact.model", *choice as i32)]);
        inst.set_real(&[slip], &[0.2]).expect("slip");
        let mut t = 0.0;
        let mut i = 0u64;
        group.bench_function(format!("runner_set_step_get/{name}"), |b| {
            b.iter(|| {
                i += 1;
                inst.set_real(&[slip], &[if i.is_multiple_of(2) { 0.2 } else { 0.21 }])
                    .expect("slip");
                inst.do_step(t, H, true).expect("step");
                t += H;
                black_box(inst.get_real(&outs).expect("outputs"))
            })
        });
        let model: Box<dyn ContactModel> = contact_registry::build(&ContactConfig {
            choice: *choice,
            ..ContactConfig::default()
        })
        .expect("model");
        let rig = WheelRig::new(
            RigParams {
                radius: 0.1,
                width: 0.1,
                mode: DriveMode::ImposedSlip,
            },
            model,
        )
        .expect("rig");
        let input = RigInput {
            load: 100.0,
            slip: 0.2,
            reference_speed: 0.1,
            omega: 1.0,
            carriage_speed: 0.1,
        };
        group.bench_function(format!("physics_only/{name}"), |b| {
            b.iter(|| black_box(rig.evaluate(black_box(&input)).expect("evaluate")))
        });
    }
    group.finish();
}

criterion_group!(benches, wheel_rig_step);
criterion_main!(benches);

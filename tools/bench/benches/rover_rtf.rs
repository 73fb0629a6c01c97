//! Real-time factor of the rover FMUs through the Rust runner: the cost of
//! one 10 ms communication step (set the wheel-speed command, fmi2DoStep,
//! read every Real output) on flat and on bumpy (sinusoidal) terrain, for
//! each contact model. Real-time factor = 10 ms / (time per iteration).
//! Group `<rover>_init`: fmi2Instantiate, the start values, setup and
//! fmi2Enter/ExitInitializationMode (the rover brought to rest on the ground)
//! and fmi2FreeInstance, per contact model on flat ground.

use std::hint::black_box;
use std::time::Duration;

use contact_registry::ContactChoice;
use criterion::{Criterion, criterion_group, criterion_main};
use fmu_bench::{initialized, load, real_outputs, vr};

const H: f64 = 0.01;
/// terrain.profile values: 1 flat, 6 sinusoid.
const TERRAINS: [(&str, i32); 2] = [("flat", 1), ("bumpy", 6)];

fn rover(c: &mut Criterion) {
    for id in ["rover_mer", "rover_tohoku"] {
        let fmu = load(id);
        let outs = real_outputs(&fmu);
        let speed = vr(&fmu, "cmd.speed.all");
        let mut group = c.benchmark_group(id);
        group.sample_size(20);
        for (terrain, profile) in TERRAINS {
            for (choice, name, _) in ContactChoice::ALL
                .iter()
                .filter(|(c, _, _)| *c != ContactChoice::Plugin)
            {
                let mut inst = initialized(
                    &fmu,
                    &[
                        ("contact.model", *choice as i32),
                        ("terrain.profile", profile),
                        ("motor.mode", 2),
                    ],
                );
                let mut t = 0.0;
                let mut i = 0u64;
                group.bench_function(format!("{terrain}/{name}/10ms_step"), |b| {
                    b.iter(|| {
                        i += 1;
                        inst.set_real(&[speed], &[if i.is_multiple_of(2) { 1.0 } else { 1.01 }])
                            .expect("speed");
                        inst.do_step(t, H, true).expect("step");
                        t += H;
                        black_box(inst.get_real(&outs).expect("outputs"))
                    })
                });
            }
        }
        group.finish();
    }
}

fn init(c: &mut Criterion) {
    for id in ["rover_mer", "rover_tohoku"] {
        let fmu = load(id);
        let mut group = c.benchmark_group(format!("{id}_init"));
        group.sample_size(10);
        group.warm_up_time(Duration::from_millis(500));
        group.measurement_time(Duration::from_secs(2));
        for (choice, name, _) in ContactChoice::ALL
            .iter()
            .filter(|(c, _, _)| *c != ContactChoice::Plugin)
        {
            group.bench_function(format!("flat/{name}/initialize"), |b| {
                b.iter(|| {
                    black_box(initialized(
                        &fmu,
                        &[
                            ("contact.model", *choice as i32),
                            ("terrain.profile", 1),
                            ("motor.mode", 2),
                        ],
                    ))
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, rover, init);
criterion_main!(benches);

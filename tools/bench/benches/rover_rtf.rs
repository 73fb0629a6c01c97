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
use fmu_runner::Instance;

const H: f64 = 0.01;
/// terrain.profile values: 1 flat, 6 sinusoid.
const TERRAINS: [(&str, i32); 2] = [("flat", 1), ("bumpy", 6)];

/// One communication step: the wheel-speed command (alternating between two
/// values so that every step does real work, even step count 1.0 rad/s, odd
/// 1.01) and fmi2DoStep from `t`, which it advances.
fn set_step(inst: &mut Instance<'_>, speed: u32, t: &mut f64) {
    let k = (*t / H).round() as u64;
    inst.set_real(&[speed], &[if k.is_multiple_of(2) { 1.0 } else { 1.01 }])
        .expect("speed");
    inst.do_step(*t, H, true).expect("step");
    *t += H;
}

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
                group.bench_function(format!("{terrain}/{name}/10ms_step"), |b| {
                    b.iter(|| {
                        set_step(&mut inst, speed, &mut t);
                        black_box(inst.get_real(&outs).expect("outputs"))
                    })
                });
            }
        }
        group.finish();
    }
}

/// Where the time of one step goes, MER Pacejka flat: the same set + step
/// without the read (`set_step`), and fmi2GetReal of every Real output
/// alone on outputs already computed (`get_only`: the layer's dispatch and
/// copy). The full step minus `set_step` is the price of reading.
fn layer(c: &mut Criterion) {
    let fmu = load("rover_mer");
    let outs = real_outputs(&fmu);
    let speed = vr(&fmu, "cmd.speed.all");
    let mut group = c.benchmark_group("rover_mer_layer");
    group.sample_size(20);
    let start = [
        ("contact.model", ContactChoice::Pacejka as i32),
        ("terrain.profile", TERRAINS[0].1),
        ("motor.mode", 2),
    ];
    let mut inst = initialized(&fmu, &start);
    let mut t = 0.0;
    group.bench_function("flat/pacejka/set_step", |b| {
        b.iter(|| set_step(&mut inst, speed, &mut t))
    });
    let mut out = vec![0.0; outs.len()];
    group.bench_function("flat/pacejka/get_only", |b| {
        b.iter(|| {
            inst.get_real_into(&outs, &mut out).expect("outputs");
            black_box(&out);
        })
    });
    group.finish();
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

criterion_group!(benches, rover, layer, init);
criterion_main!(benches);

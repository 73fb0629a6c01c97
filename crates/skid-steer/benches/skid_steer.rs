//! Criterion bench: the skid-steer vehicle's cost per simulated second
//! (real-time factor = 1 s / measured time), seed forces.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use skid_steer::{SkidSteerInput, SkidSteerParams, SkidSteerVehicle};

fn bench(c: &mut Criterion) {
    let params =
        SkidSteerParams::from_toml_str(include_str!("../../../models/skid_steer/default.toml"))
            .unwrap();
    let vehicle = SkidSteerVehicle::new(params).unwrap();
    let input = SkidSteerInput {
        left: -45.0,
        right: 65.0,
    };
    let mut warm = vehicle.initial_state();
    for _ in 0..50 {
        vehicle.step(&mut warm, &input, 0.01).unwrap();
    }
    c.bench_function("skid_steer_seed_1s_sim_h10ms_sub1ms", |b| {
        b.iter(|| {
            let mut state = warm.clone();
            for _ in 0..100 {
                vehicle.step(&mut state, black_box(&input), 0.01).unwrap();
            }
            state
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);

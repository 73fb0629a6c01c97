//! Real-time factor of the rover: simulated seconds per wall-clock second,
//! Tohoku test bed (tohoku.toml) with the Pacejka contact model, speed
//! control at 4 rad/s, 10 ms communication steps, 1 ms and 1.5 ms internal steps (MER
//! on a 5 cm / 1 m sinusoid as well). `examples/rtf.rs` prints the same
//! figure for any internal step.
//! Criterion reports the wall time of one simulated second; the real-time
//! factor is its inverse.

use contact::NormalCompliance;
use contact_pacejka::{Pacejka, PacejkaParams};
use criterion::{Criterion, criterion_group, criterion_main};
use rover::{Rover, RoverInput, RoverParams};
use terrain::Profile;

fn rover(terrain: Profile, name: &str, max_step: f64) -> Rover {
    let text = match name {
        "tohoku" => include_str!("../../../models/rover/tohoku.toml"),
        _ => include_str!("../../../models/rover/mer.toml"),
    };
    let mut p = RoverParams::from_toml_str(text).unwrap();
    p.numerics.max_step = max_step;
    let contact = Pacejka::new(PacejkaParams {
        compliance: NormalCompliance {
            stiffness: p.contact.stiffness,
            damping: p.contact.damping,
        },
        ..PacejkaParams::default()
    })
    .unwrap();
    Rover::new(p, Box::new(contact), Box::new(terrain)).unwrap()
}

fn one_simulated_second(c: &mut Criterion) {
    let cases = [
        (
            "tohoku_flat_1ms",
            "tohoku",
            Profile::flat(0.0).unwrap(),
            1e-3,
        ),
        (
            "tohoku_bumpy_1ms",
            "tohoku",
            Profile::sinusoid(0.02, 0.3).unwrap(),
            1e-3,
        ),
        (
            "mer_bumpy_1ms",
            "mer",
            Profile::sinusoid(0.05, 1.0).unwrap(),
            1e-3,
        ),
        (
            "tohoku_flat_1_5ms",
            "tohoku",
            Profile::flat(0.0).unwrap(),
            1.5e-3,
        ),
        (
            "tohoku_bumpy_1_5ms",
            "tohoku",
            Profile::sinusoid(0.02, 0.3).unwrap(),
            1.5e-3,
        ),
        (
            "mer_bumpy_1_5ms",
            "mer",
            Profile::sinusoid(0.05, 1.0).unwrap(),
            1.5e-3,
        ),
    ];
    for (label, name, terrain, max_step) in cases {
        let r = rover(terrain, name, max_step);
        let start = r.initial_state(0.0, 0.0, 0.0).unwrap();
        let input = RoverInput {
            wheel: [4.0; 6],
            steering: [0.0; 4],
        };
        c.bench_function(&format!("rover_1_simulated_second_{label}"), |b| {
            b.iter(|| {
                let mut st = start.clone();
                for _ in 0..100 {
                    r.step(&mut st, &input, 0.01).unwrap();
                }
                st.position[0]
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = one_simulated_second
}
criterion_main!(benches);

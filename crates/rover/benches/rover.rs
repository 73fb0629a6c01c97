//! Real-time factor of the rover: simulated seconds per wall-clock second,
//! Tohoku test bed (tohoku.toml) with the Pacejka contact model, speed
//! control at 4 rad/s, 10 ms communication steps, 1 ms and 1.5 ms internal steps (MER
//! on a 5 cm / 1 m sinusoid as well), with the parameter files' contact
//! Jacobian reuse and, for comparison, with a fresh Jacobian at every step
//! (`_fresh_jacobian`, the integrator before the reuse); MER on flat dry
//! sand with Bekker–Wong; MER at fixed 2 ms (the step-size control, MER's default since 17 Dec, is measured by `examples/rtf.rs` with its `rtol` argument and through the runner). `examples/rtf.rs` prints the same figure for
//! every parameter set, contact model and ground, at any internal step.
//! Criterion reports the wall time of one simulated second; the real-time
//! factor is its inverse.

use contact::{ContactModel, NormalCompliance};
use contact_bekker::{BekkerWong, BekkerWongParams};
use contact_pacejka::{Pacejka, PacejkaParams};
use criterion::{Criterion, criterion_group, criterion_main};
use rover::{Rover, RoverInput, RoverParams};
use terrain::Profile;

fn rover(terrain: Profile, name: &str, max_step: f64, reuse: Option<u32>, soft: bool) -> Rover {
    let text = match name {
        "tohoku" => include_str!("../../../models/rover/tohoku.toml"),
        _ => include_str!("../../../models/rover/mer.toml"),
    };
    let mut p = RoverParams::from_toml_str(text).unwrap();
    // fixed internal steps of `max_step` (the labels' figure), whatever the
    // preset's step-size control
    p.numerics.max_step = max_step;
    p.numerics.rtol = 0.0;
    if let Some(n) = reuse {
        p.numerics.jacobian_reuse = n;
    }
    let contact: Box<dyn ContactModel> = if soft {
        Box::new(
            BekkerWong::new(BekkerWongParams::with_soil(
                soil::by_key("dry_sand").unwrap().soil,
            ))
            .unwrap(),
        )
    } else {
        Box::new(
            Pacejka::new(PacejkaParams {
                compliance: NormalCompliance {
                    stiffness: p.contact.stiffness,
                    damping: p.contact.damping,
                },
                ..PacejkaParams::default()
            })
            .unwrap(),
        )
    };
    Rover::new(p, contact, Box::new(terrain)).unwrap()
}

fn one_simulated_second(c: &mut Criterion) {
    let cases = [
        (
            "tohoku_flat_1ms",
            "tohoku",
            Profile::flat(0.0).unwrap(),
            1e-3,
            None,
            false,
        ),
        (
            "tohoku_bumpy_1ms",
            "tohoku",
            Profile::sinusoid(0.02, 0.3).unwrap(),
            1e-3,
            None,
            false,
        ),
        (
            "mer_bumpy_1ms",
            "mer",
            Profile::sinusoid(0.05, 1.0).unwrap(),
            1e-3,
            None,
            false,
        ),
        (
            "tohoku_flat_1_5ms",
            "tohoku",
            Profile::flat(0.0).unwrap(),
            1.5e-3,
            None,
            false,
        ),
        (
            "tohoku_bumpy_1_5ms",
            "tohoku",
            Profile::sinusoid(0.02, 0.3).unwrap(),
            1.5e-3,
            None,
            false,
        ),
        (
            "mer_bumpy_1_5ms",
            "mer",
            Profile::sinusoid(0.05, 1.0).unwrap(),
            1.5e-3,
            None,
            false,
        ),
        (
            "tohoku_bumpy_1ms_fresh_jacobian",
            "tohoku",
            Profile::sinusoid(0.02, 0.3).unwrap(),
            1e-3,
            Some(1),
            false,
        ),
        (
            "mer_bumpy_1ms_fresh_jacobian",
            "mer",
            Profile::sinusoid(0.05, 1.0).unwrap(),
            1e-3,
            Some(1),
            false,
        ),
        (
            "mer_bumpy_2ms",
            "mer",
            Profile::sinusoid(0.05, 1.0).unwrap(),
            2e-3,
            None,
            false,
        ),
        (
            "mer_flat_2ms_bekker_dry_sand",
            "mer",
            Profile::flat(0.0).unwrap(),
            2e-3,
            None,
            true,
        ),
        (
            "mer_flat_1ms_bekker_dry_sand",
            "mer",
            Profile::flat(0.0).unwrap(),
            1e-3,
            None,
            true,
        ),
    ];
    for (label, name, terrain, max_step, reuse, soft) in cases {
        let r = rover(terrain, name, max_step, reuse, soft);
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

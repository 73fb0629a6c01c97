//! Cost of one contact evaluation for every built-in contact model, as a
//! vehicle calls it (penetration given: the rover) and as the test rig does
//! (load given: the model finds the sinkage). One table for all models, so
//! their costs compare directly.
#![allow(missing_docs)]

use std::hint::black_box;

use contact::{ContactInput, Support};
use contact_registry::{ContactChoice, ContactConfig, build};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    // A MER-class wheel driving at 20 % slip with a little side slip.
    let moving = |support| ContactInput {
        radius: 0.13,
        width: 0.16,
        omega: 4.0,
        v_x: 0.416,
        v_y: 0.02,
        support,
    };
    let cases = [
        // rigid-ground laws: 1 mm of spring penetration; Bekker-Wong: 2 cm of sinkage
        (
            "penetration",
            Support::Penetration {
                depth: 1e-3,
                rate: 0.0,
            },
            Support::Penetration {
                depth: 0.02,
                rate: 0.0,
            },
        ),
        ("load", Support::Load(107.6), Support::Load(107.6)),
    ];
    let mut group = c.benchmark_group("contact_evaluate");
    for (choice, name, _) in ContactChoice::ALL
        .iter()
        .filter(|(c, _, _)| *c != ContactChoice::Plugin)
    {
        let model = build(&ContactConfig {
            choice: *choice,
            ..ContactConfig::default()
        })
        .expect("default model");
        for (case, rigid, soft) in cases {
            let input = moving(if *choice == ContactChoice::BekkerWong {
                soft
            } else {
                rigid
            });
            group.bench_function(format!("{name}/{case}"), |b| {
                b.iter(|| model.evaluate(black_box(&input)))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

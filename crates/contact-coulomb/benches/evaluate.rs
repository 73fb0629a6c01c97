//! Cost of one `Coulomb::evaluate` call.
#![allow(missing_docs)]

use contact::{ContactInput, ContactModel, Support};
use contact_coulomb::{Coulomb, CoulombParams};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = Coulomb::new(CoulombParams::default()).unwrap();
    let input = ContactInput {
        radius: 0.1,
        width: 0.05,
        omega: 5.5,
        v_x: 0.5,
        v_y: 0.02,
        support: Support::Penetration {
            depth: 1e-3,
            rate: 0.0,
        },
    };
    c.bench_function("coulomb_evaluate", |b| {
        b.iter(|| model.evaluate(black_box(&input)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);

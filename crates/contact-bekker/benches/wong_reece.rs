//! Cost of one Bekker/Wong–Reece evaluation: under a penetration (one stress
//! integral) and under an imposed load (Brent search for the sinkage, one
//! integral per iteration). Dry sand, r = 0.25 m, b = 0.125 m, slip 0.3,
//! slip angle 5°.

use std::hint::black_box;

use contact::{ContactInput, ContactModel, Support};
use contact_bekker::{BekkerWong, BekkerWongParams, DEFAULT_QUADRATURE_ORDER};
use criterion::{Criterion, criterion_group, criterion_main};

fn wheel(support: Support) -> ContactInput {
    ContactInput {
        radius: 0.25,
        width: 0.125,
        omega: 0.4,
        v_x: 0.07,
        v_y: 0.07 * 5f64.to_radians().tan(),
        support,
    }
}

fn bench(c: &mut Criterion) {
    for order in [8, DEFAULT_QUADRATURE_ORDER, 24] {
        let Ok(model) = BekkerWong::new(BekkerWongParams {
            quadrature_order: order,
            ..BekkerWongParams::default()
        }) else {
            return;
        };
        let pen = wheel(Support::Penetration {
            depth: 0.02,
            rate: 0.01,
        });
        c.bench_function(&format!("penetration_N{order}"), |b| {
            b.iter(|| model.evaluate(black_box(&pen)))
        });
        let load = wheel(Support::Load(150.0));
        c.bench_function(&format!("load_N{order}"), |b| {
            b.iter(|| model.evaluate(black_box(&load)))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);

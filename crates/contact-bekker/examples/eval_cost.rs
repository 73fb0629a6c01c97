//! Wall-clock cost of one Bekker–Wong evaluation, for side-by-side runs of
//! two builds on a shared machine (criterion's statistics need a quiet one):
//! the MER-class wheel of `cargo bench -p contact-registry` (r 0.13 m,
//! b 0.16 m, 20 % slip, v_y 0.02 m/s), penetration 2 cm and load 107.6 N,
//! 15 batches of 20 000 calls each; prints the median and the min–max of
//! the batch means, µs per call.
//! `cargo run --release -p contact-bekker --example eval_cost [order]`.

use std::hint::black_box;
use std::time::Instant;

use contact::{ContactInput, ContactModel, Support};
use contact_bekker::{BekkerWong, BekkerWongParams, DEFAULT_QUADRATURE_ORDER};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let order = match std::env::args().nth(1) {
        Some(a) => a.parse()?,
        None => DEFAULT_QUADRATURE_ORDER,
    };
    let model = BekkerWong::new(BekkerWongParams {
        quadrature_order: order,
        ..BekkerWongParams::default()
    })?;
    let mer = ContactInput {
        radius: 0.13,
        width: 0.16,
        omega: 4.0,
        v_x: 0.416,
        v_y: 0.02,
        support: Support::Load(107.6),
    };
    let wheel = |support| ContactInput { support, ..mer };
    for (name, input) in [
        (
            "penetration",
            wheel(Support::Penetration {
                depth: 0.02,
                rate: 0.0,
            }),
        ),
        ("load", wheel(Support::Load(107.6))),
    ] {
        let calls = 20_000;
        let mut batches: Vec<f64> = (0..15)
            .map(|_| {
                let start = Instant::now();
                for _ in 0..calls {
                    let _ = black_box(model.evaluate(black_box(&input)));
                }
                start.elapsed().as_secs_f64() * 1e6 / calls as f64
            })
            .collect();
        batches.sort_by(f64::total_cmp);
        println!(
            "order {order} {name}: median {:.3} µs (min {:.3}, max {:.3})",
            batches[7], batches[0], batches[14]
        );
    }
    Ok(())
}

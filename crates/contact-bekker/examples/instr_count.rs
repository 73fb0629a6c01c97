//! Instruction-count harness for `valgrind --tool=callgrind` (deterministic
//! on a loaded machine): `instr_count pen|load calls [order]`.
use std::hint::black_box;

use contact::{ContactInput, ContactModel, Support};
use contact_bekker::{BekkerWong, BekkerWongParams, DEFAULT_QUADRATURE_ORDER};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let what = args.next().unwrap_or_else(|| "pen".into());
    let calls: usize = args.next().map_or(Ok(1000), |a| a.parse())?;
    let order = args
        .next()
        .map_or(Ok(DEFAULT_QUADRATURE_ORDER), |a| a.parse())?;
    let model = BekkerWong::new(BekkerWongParams {
        quadrature_order: order,
        ..BekkerWongParams::default()
    })?;
    let support = if what == "pen" {
        Support::Penetration {
            depth: 0.02,
            rate: 0.0,
        }
    } else {
        Support::Load(107.6)
    };
    let input = ContactInput {
        radius: 0.13,
        width: 0.16,
        omega: 4.0,
        v_x: 0.416,
        v_y: 0.02,
        support,
    };
    let mut acc = 0.0;
    for _ in 0..calls {
        acc += black_box(model.evaluate(black_box(&input)))?.normal_force;
    }
    println!("{acc}");
    Ok(())
}

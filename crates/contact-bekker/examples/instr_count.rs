//! Instruction-count harness for `valgrind --tool=callgrind` (deterministic
//! on a loaded machine): `instr_count pen|load|rut|loadrut calls [order]`
//! (`rut`, `loadrut`: in a uniform 15 mm rut of an earlier pass); the
//! partials under the penetration: `partials-pen`, `partials-rut` (the
//! law's `ContactModel::partials`) and `fd-pen`, `fd-rut` (the forward
//! differences, the trait's default, which Bekker–Wong used before).
use std::hint::black_box;

use contact::{ContactInput, ContactModel, SoilMemory, Support};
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
    let support = if what.ends_with("pen") || (what.ends_with("rut") && !what.starts_with("load")) {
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
    let memory = SoilMemory::uniform(0.015);
    let rut = what.contains("rut");
    let mut acc = 0.0;
    let memory_arg = rut.then_some(&memory);
    if what.starts_with("partials") || what.starts_with("fd") {
        let at = match memory_arg {
            Some(m) => model.evaluate_with_memory(&input, m)?,
            None => model.evaluate(&input)?,
        };
        for _ in 0..calls {
            let p = if what.starts_with("fd") {
                contact::forward_difference_partials(
                    &model,
                    black_box(&input),
                    black_box(memory_arg),
                    &at,
                    true,
                )
            } else {
                model.partials(black_box(&input), black_box(memory_arg), &at)
            };
            acc += black_box(p)?.d_depth[2];
        }
        println!("{acc}");
        return Ok(());
    }
    for _ in 0..calls {
        let out = if rut {
            model.evaluate_with_memory(black_box(&input), black_box(&memory))
        } else {
            model.evaluate(black_box(&input))
        };
        acc += black_box(out)?.normal_force;
    }
    println!("{acc}");
    Ok(())
}

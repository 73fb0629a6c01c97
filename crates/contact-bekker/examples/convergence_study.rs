//! Quadrature convergence study behind `DEFAULT_QUADRATURE_ORDER`: for each
//! order N, the largest relative change of (W, DP, T/r) — relative to W —
//! when the order is doubled. Run with
//! `cargo run --release -p contact-bekker --example convergence_study`.

use contact::{ContactInput, ContactModel, Support};
use contact_bekker::{BekkerWong, BekkerWongParams};

fn forces(m: &BekkerWong, r: f64) -> Result<[f64; 3], Box<dyn std::error::Error>> {
    // slip 0.3: rω = 0.1 m/s, v = 0.07 m/s
    let out = m.evaluate(&ContactInput {
        radius: r,
        width: 0.125,
        omega: 0.1 / r,
        v_x: 0.07,
        v_y: 0.0,
        support: Support::Penetration {
            depth: 0.02,
            rate: 0.0,
        },
    })?;
    Ok([
        out.normal_force,
        out.longitudinal_force,
        out.resistance_torque / r,
    ])
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let r = 0.25;
    let keys = [
        "sandy_loam_lll_22",
        "heavy_clay_wes_40",
        "lean_clay_wes_32",
        "dry_sand",
        "lete_sand",
        "lunar_nominal",
        "sandy_loam_lll_15",
        "heavy_clay_wes_25",
    ];
    print!("| N |");
    for k in keys {
        print!(
            " {k} (n {}) |",
            soil::by_key(k).ok_or("missing soil")?.soil.n
        );
    }
    println!();
    for order in [4usize, 6, 8, 12, 16, 24, 32] {
        print!("| {order} |");
        for k in keys {
            let s = soil::by_key(k).ok_or("missing soil")?.soil;
            let p = |q| {
                BekkerWong::new(BekkerWongParams {
                    quadrature_order: q,
                    ..BekkerWongParams::with_soil(s)
                })
            };
            let a = forces(&p(order)?, r)?;
            let b = forces(&p(2 * order)?, r)?;
            let change = (0..3)
                .map(|i| (a[i] - b[i]).abs() / b[0])
                .fold(0.0, f64::max);
            print!(" {change:.1e} |");
        }
        println!();
    }
    Ok(())
}

//! Compares the Wong–Reece motion resistance at zero slip with Bekker's
//! closed-form compaction resistance at the same load (r = 0.25 m,
//! b = 0.125 m). Run with
//! `cargo run --release -p contact-bekker --example rc_ratio`.

use contact::{ContactInput, ContactModel, Support};
use contact_bekker::{
    BekkerWong, BekkerWongParams, bekker_compaction_resistance, bekker_static_sinkage,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (r, b) = (0.25, 0.125);
    println!(
        "| soil | load N | z WR mm | z0 Bekker mm | -DP(s=0) N | Rc Bekker N | ratio s=0 | towed slip | ratio towed |"
    );
    for key in ["dry_sand", "lete_sand", "lunar_nominal", "toyoura_sand"] {
        let soil = soil::by_key(key).ok_or("missing soil")?.soil;
        let m = BekkerWong::new(BekkerWongParams::with_soil(soil))?;
        for load in [50.0, 150.0, 400.0] {
            let out = m.evaluate(&ContactInput {
                radius: r,
                width: b,
                omega: 0.1 / r,
                v_x: 0.1,
                v_y: 0.0,
                support: Support::Load(load),
            })?;
            let rc = bekker_compaction_resistance(load, &soil, r, b)?;
            // towed wheel: the braking slip at which the torque vanishes (bisection)
            let at = |s: f64| {
                m.evaluate(&ContactInput {
                    radius: r,
                    width: b,
                    omega: 0.1 * (1.0 + s) / r,
                    v_x: 0.1,
                    v_y: 0.0,
                    support: Support::Load(load),
                })
            };
            let (mut lo, mut hi) = (-0.99, 0.0);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if at(mid)?.resistance_torque > 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let towed = at(0.5 * (lo + hi))?;
            let z0 = bekker_static_sinkage(load, &soil, r, b)?;
            println!(
                "| {key} | {load} | {:.2} | {:.2} | {:.2} | {:.2} | {:.3} | {:.3} | {:.3} |",
                out.sinkage * 1e3,
                z0 * 1e3,
                -out.longitudinal_force,
                rc,
                -out.longitudinal_force / rc,
                0.5 * (lo + hi),
                -towed.longitudinal_force / rc
            );
        }
    }
    println!("\ndry sand, 150 N: slip -> DP, T");
    let m = BekkerWong::new(BekkerWongParams::default())?;
    for s in [0.0, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9] {
        let out = m.evaluate(&ContactInput {
            radius: r,
            width: b,
            omega: 0.1 / r,
            v_x: 0.1 * (1.0 - s),
            v_y: 0.0,
            support: Support::Load(150.0),
        })?;
        println!(
            "s {s:.2}: DP {:8.3} N  T {:7.3} N*m  z {:.2} mm",
            out.longitudinal_force,
            out.resistance_torque,
            out.sinkage * 1e3
        );
    }
    Ok(())
}

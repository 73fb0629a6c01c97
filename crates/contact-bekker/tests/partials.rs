//! `BekkerWong::partials` (analytic on virgin soil, differences of the
//! stress resultants on remembered ground and split arcs) against central
//! differences of `evaluate` / `evaluate_with_memory` (an independent
//! computation: the forces only, through the public interface), over many
//! soils and options, slips from braking to spinning, near-zero speeds in
//! the direction-of-travel blend, side slip, sinkages, penetration rates,
//! and ruts: shallower and deeper than the sinkage (virgin branch,
//! reloading line), the wheel's own imprint, a rut ahead or behind.
//!
//! Points sit clear of the law's kinks (module docs of `partials`): `s = 0`
//! exactly, the edges of the blend band, `v_y = 0` for the slip columns of
//! `Fy` are avoided or checked one-sided where stated.

use contact::{ContactInput, ContactModel, ContactOutput, Soil, SoilMemory, Support};
use contact_bekker::{BekkerWong, BekkerWongParams};

fn wrench(o: &ContactOutput) -> [f64; 4] {
    [
        o.longitudinal_force,
        o.lateral_force,
        o.normal_force,
        o.resistance_torque,
    ]
}

/// `s = (v_x, v_y, ω, rate, depth)` on a wheel of radius `r`, width `b`.
fn input(r: f64, b: f64, s: [f64; 5]) -> ContactInput {
    let [v_x, v_y, omega, rate, depth] = s;
    ContactInput {
        radius: r,
        width: b,
        omega,
        v_x,
        v_y,
        support: Support::Penetration { depth, rate },
    }
}

fn answer(law: &BekkerWong, i: &ContactInput, memory: Option<&SoilMemory>) -> ContactOutput {
    match memory {
        Some(m) => law.evaluate_with_memory(i, m).unwrap(),
        None => law.evaluate(i).unwrap(),
    }
}

/// Central differences `(w(s + h e_k) − w(s − h e_k))/2h`, `h = 1e-7·(1 +
/// |s_k|)` (the depth's `1e-7·(1 + depth)`).
fn central(
    law: &BekkerWong,
    r: f64,
    b: f64,
    s: [f64; 5],
    memory: Option<&SoilMemory>,
) -> [[f64; 5]; 4] {
    let mut d = [[0.0; 5]; 4];
    for k in 0..5 {
        let h = 1e-7 * (1.0 + s[k].abs());
        let at = |e: f64| {
            let mut p = s;
            p[k] += e;
            wrench(&answer(law, &input(r, b, p), memory))
        };
        let (a, c) = (at(h), at(-h));
        for m in 0..4 {
            d[m][k] = (a[m] - c[m]) / (2.0 * h);
        }
    }
    d
}

/// Worst `|partial − central|` relative to the row's largest central
/// partial (floored at 1 N per unit), and the number of non-zero partials.
#[allow(clippy::needless_range_loop)] // m, k index both tables alike
fn compare(
    law: &BekkerWong,
    r: f64,
    b: f64,
    s: [f64; 5],
    memory: Option<&SoilMemory>,
) -> (f64, usize, String) {
    let i = input(r, b, s);
    let at = answer(law, &i, memory);
    if at.normal_force == 0.0 {
        // out of contact (above a rebounded rut): the kink of `Fn > 0`
        return (0.0, 0, String::new());
    }
    let p = law.partials(&i, memory, &at).unwrap();
    let c = central(law, r, b, s, memory);
    let mut worst = (0.0_f64, String::new());
    let mut nonzero = 0;
    for m in 0..4 {
        let scale = c[m].iter().fold(1.0_f64, |a, v| a.max(v.abs()));
        for k in 0..5 {
            let a = if k < 4 { p.d_slip[m][k] } else { p.d_depth[m] };
            let e = (a - c[m][k]).abs() / scale;
            nonzero += usize::from(a != 0.0);
            if e > worst.0 {
                worst = (
                    e,
                    format!(
                        "at {s:?} memory {memory:?}: d w{m}/d s{k}: partials {a}, central {}",
                        c[m][k]
                    ),
                );
            }
        }
    }
    (worst.0, nonzero, worst.1)
}

fn soils() -> Vec<(String, Soil)> {
    let mut v: Vec<(String, Soil)> = [
        "dry_sand",
        "lete_sand",
        "lunar_nominal",
        "heavy_clay_wes_25",
        "sandy_loam_lll_22",
        "snow_us",
        "toyoura_sand",
    ]
    .iter()
    .map(|k| (k.to_string(), soil::by_key(k).unwrap().soil))
    .collect();
    // an exit angle behind bottom dead centre, which no library soil has
    let mut rear = soil::by_key("sandy_loam_lll_15").unwrap().soil;
    rear.rear_angle_ratio = 0.3;
    v.push(("sandy_loam_lll_15 + rear angle 0.3".into(), rear));
    v
}

fn laws() -> Vec<(String, BekkerWong)> {
    let mut v = Vec::new();
    for (name, soil) in soils() {
        v.push((
            name.clone(),
            BekkerWong::new(BekkerWongParams::with_soil(soil)).unwrap(),
        ));
    }
    // the options: slip-sinkage, a lateral modulus of its own, no damping,
    // another quadrature order (several blocks)
    let sand = soil::by_key("dry_sand").unwrap().soil;
    v.push((
        "dry_sand n1 0.4 Ky 0.04 damping 0".into(),
        BekkerWong::new(BekkerWongParams {
            slip_sinkage_n1: 0.4,
            lateral_shear_modulus: Some(0.04),
            damping: 0.0,
            ..BekkerWongParams::with_soil(sand)
        })
        .unwrap(),
    ));
    v.push((
        "dry_sand order 16".into(),
        BekkerWong::new(BekkerWongParams {
            quadrature_order: 16,
            ..BekkerWongParams::with_soil(sand)
        })
        .unwrap(),
    ));
    v
}

/// `(v_x, v_y, ω, rate)` on a wheel of radius `r`: driving, spinning,
/// braking (split arcs when sunk deep), reversing, side slip both ways,
/// creeping inside the direction-of-travel blend.
fn motions(r: f64) -> Vec<[f64; 4]> {
    let drive = |slip: f64, v_y: f64, rate: f64| {
        let (r_omega, v) = if slip >= 0.0 {
            (0.1, 0.1 * (1.0 - slip))
        } else {
            (0.1 * (1.0 + slip), 0.1)
        };
        [v, v_y, r_omega / r, rate]
    };
    vec![
        drive(0.2, 0.0, 0.0),
        drive(0.6, 0.02, 0.01),
        drive(0.05, -0.01, -0.002),
        drive(-0.15, 0.0, 0.0),
        drive(-0.4, 0.015, 0.0),
        // reversing, driven backwards at 30 % slip
        [-0.07, 0.01, -0.1 / r, 0.0],
        // creeping inside the blend band: forward, stalled and spinning
        [0.002, 0.0005, 0.01 / r, 0.0],
        [-0.001, 0.0, 0.05 / r, 0.001],
    ]
}

/// Virgin soil: the analytic partials (the braked deep points take the
/// split arc's differences). Braking at `s = −0.1` is left out on purpose:
/// at `depth = 0.1 r` the entry angle is exactly `acos(1/ρ)`, where the
/// split appears and the quadrature (graded rule, then split pieces)
/// changes, so the computed forces jump by their quadrature error and no
/// derivative exists (a property of the law's quadrature, not of the
/// partials).
#[test]
fn partials_match_central_differences_on_virgin_soil() {
    let mut worst = (0.0_f64, String::new());
    let mut nonzero = 0;
    let mut points = 0;
    for (name, law) in laws() {
        for (r, b) in [(0.25, 0.125), (0.13, 0.16)] {
            for frac in [0.02, 0.1, 0.3] {
                for m in motions(r) {
                    let s = [m[0], m[1], m[2], m[3], frac * r];
                    let (e, nz, what) = compare(&law, r, b, s, None);
                    nonzero += nz;
                    points += 1;
                    if e > worst.0 {
                        worst = (e, format!("{name}, r {r}: {what}"));
                    }
                }
            }
        }
    }
    println!("virgin: {points} points, worst {:.2e} {}", worst.0, worst.1);
    // a check over a table of zeros would pass: it must see partials
    assert!(nonzero > 10 * points, "{nonzero} non-zero partials");
    // the worst, 2.2e-5, is Fy's v_y column at v_y = 0, where the central
    // differences' own error is O(h): −L(h/D)/h = −L'(0)/D − ½L''(0)h/D²
    assert!(worst.0 <= 5e-5, "{:.3e}: {}", worst.0, worst.1);
}

/// Remembered ground (Wong's reloading law): differences of the
/// resultants, against central differences of `evaluate_with_memory`.
#[test]
fn partials_match_central_differences_in_ruts() {
    let mut worst = (0.0_f64, String::new());
    let mut nonzero = 0;
    let mut points = 0;
    for (name, law) in laws() {
        for (r, b) in [(0.25, 0.125), (0.13, 0.16)] {
            for frac in [0.02, 0.1] {
                let z = frac * r;
                for memory in [
                    // an earlier, shallower rut: virgin beyond its floor
                    SoilMemory::uniform(0.5 * z),
                    // a deeper rut: the reloading line everywhere
                    SoilMemory::uniform(1.5 * z),
                    // the wheel's own imprint, a shallower rut ahead
                    SoilMemory {
                        under: 1.2 * z,
                        ahead: 0.3 * z,
                        behind: z,
                    },
                    // a rut ahead deeper than behind (the rear edge leads)
                    SoilMemory {
                        under: 0.8 * z,
                        ahead: 1.3 * z,
                        behind: 0.2 * z,
                    },
                ] {
                    for m in motions(r) {
                        let s = [m[0], m[1], m[2], m[3], z];
                        let (e, nz, what) = compare(&law, r, b, s, Some(&memory));
                        if nz == 0 {
                            continue;
                        }
                        nonzero += nz;
                        points += 1;
                        if e > worst.0 {
                            worst = (e, format!("{name}, r {r}: {what}"));
                        }
                    }
                }
            }
        }
    }
    println!("ruts: {points} points, worst {:.2e} {}", worst.0, worst.1);
    assert!(nonzero > 10 * points, "{nonzero} non-zero partials");
    // found 2.2e-5 (the differences of the resultants: their truncation)
    assert!(worst.0 <= 1e-4, "{:.3e}: {}", worst.0, worst.1);
}

/// The partials' `v_y` column at `v_y = 0`: `Fy = −sgn(v_y)·L(|v_y|)` is
/// odd and smooth through 0, so its derivative there is the one-sided
/// difference `−L(h)/h`; a wheel out of the soil, and one leaving it faster
/// than the damping allows, has zero partials.
#[test]
fn lateral_column_at_zero_side_slip_and_no_contact() {
    let law = BekkerWong::new(BekkerWongParams::default()).unwrap();
    let (r, b) = (0.13, 0.16);
    let s = [0.08, 0.0, 0.1 / r, 0.0, 0.01];
    let i = input(r, b, s);
    let p = law.partials(&i, None, &law.evaluate(&i).unwrap()).unwrap();
    let h = 1e-7;
    let mut q = s;
    q[1] = h;
    let one_sided = law.evaluate(&input(r, b, q)).unwrap().lateral_force / h;
    assert!(one_sided < 0.0);
    let e = (p.d_slip[1][1] - one_sided).abs() / one_sided.abs();
    assert!(e < 1e-5, "{} vs {one_sided}: {e:e}", p.d_slip[1][1]);
    for s in [
        [0.08, 0.01, 0.1 / r, 0.0, -0.001],
        [0.08, 0.01, 0.1 / r, -100.0, 0.01],
    ] {
        let i = input(r, b, s);
        let p = law.partials(&i, None, &law.evaluate(&i).unwrap()).unwrap();
        assert!(
            p.d_slip
                .iter()
                .flatten()
                .chain(&p.d_depth)
                .all(|v| *v == 0.0),
            "{s:?}: {p:?}"
        );
    }
}

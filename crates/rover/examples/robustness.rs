//! Robustness sweep of the integrator: 72 runs of 40 simulated seconds
//! (10 ms calls) on split sinusoids (left and right differ: amplitude ×0.7,
//! wavelength ×1.3), amplitudes 5-25 mm and wavelengths 0.2-0.5 m (×2.5 for
//! MER, ×5 for ED4060), wheel speeds 1, 4, 8 rad/s (÷√scale), with and without 0.3 rad
//! of front steering; prints each run's distance and largest tilt, tip-overs,
//! and placements that did not settle.
//! `cargo run --release -p rover --example robustness -- <max_step> <jacobian_reuse> <tohoku|mer|ed4060> <pacejka|coulomb|bekker_wong> [rtol]`
//! (`ROBUSTNESS_CASE="<amp> <wl> <w> <steer>"`, e.g. `"0.025 0.5 4 0"`, runs
//! only that case; bekker_wong: on the FMUs' default soils, dry sand for the Tohoku and
//! ED4060, Mars Pathfinder soil for MER)
//! (`ROBUSTNESS_MIN_STEP`: `numerics.min_step`, default the parameter file's)
//! (`ROBUSTNESS_ITERATION_TOLERANCE`: `numerics.iteration_joint_tolerance`,
//! default the parameter file's)
//! (`rtol`: `numerics.rtol`, 0 = fixed steps of `max_step`; default the
//! parameter file's).
//! (`ROBUSTNESS_CALL`: the communication step, s, default 0.01; the runs
//! stay 40 s long. With `max_step` above 10 ms the internal steps can grow
//! past 10 ms only at calls longer than that.)
//! (`ROBUSTNESS_LOAD_TOLERANCE`: `numerics.load_tolerance`, the curvature
//! limit, default the parameter file's, 0 = off.)
use contact::{ContactModel, NormalCompliance};
use contact_bekker::{BekkerWong, BekkerWongParams};
use contact_coulomb::{Coulomb, CoulombParams};
use contact_pacejka::{Pacejka, PacejkaParams};
use rover::{DriveMode, Rover, RoverInput, RoverParams};
use terrain::Profile;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let h: f64 = a[1].parse().unwrap();
    let reuse: u32 = a[2].parse().unwrap();
    let name = a[3].as_str();
    let model = a[4].as_str();
    let rtol: Option<f64> = a.get(5).and_then(|x| x.parse().ok());
    let text = match name {
        "tohoku" => include_str!("../../../models/rover/tohoku.toml"),
        "ed4060" => include_str!("../../../models/rover/ed4060.toml"),
        _ => include_str!("../../../models/rover/mer.toml"),
    };
    // lengths scale with the wheel radius (Tohoku 45 mm, MER 125 mm, ED4060 250 mm)
    let scale = match name {
        "tohoku" => 1.0,
        "ed4060" => 5.0,
        _ => 2.5,
    };
    let call: f64 = std::env::var("ROBUSTNESS_CALL")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(0.01);
    let calls = (40.0 / call).round() as usize;
    let mut fails = 0;
    let (mut accepted, mut rejected, mut sim) = (0u64, 0u64, 0.0);
    for amp in [0.005, 0.01, 0.02, 0.025] {
        for wl in [0.2, 0.3, 0.5] {
            for w in [1.0, 4.0, 8.0] {
                for steer in [0.0, 0.3] {
                    if std::env::var("ROBUSTNESS_CASE")
                        .is_ok_and(|o| o != format!("{amp} {wl} {w} {steer}"))
                    {
                        continue;
                    }
                    let mut p = RoverParams::from_toml_str(text).unwrap();
                    p.numerics.max_step = h;
                    p.numerics.jacobian_reuse = reuse;
                    // wheel-speed commands for every rover (ED4060's file drives with torques)
                    p.motor.mode = DriveMode::Speed;
                    if let Some(r) = rtol {
                        p.numerics.rtol = r;
                    }
                    if let Some(m) = std::env::var("ROBUSTNESS_MIN_STEP")
                        .ok()
                        .and_then(|m| m.parse().ok())
                    {
                        p.numerics.min_step = m;
                    }
                    if let Some(t) = std::env::var("ROBUSTNESS_LOAD_TOLERANCE")
                        .ok()
                        .and_then(|t| t.parse().ok())
                    {
                        p.numerics.load_tolerance = t;
                    }
                    if let Some(t) = std::env::var("ROBUSTNESS_ITERATION_TOLERANCE")
                        .ok()
                        .and_then(|t| t.parse().ok())
                    {
                        p.numerics.iteration_joint_tolerance = t;
                    }
                    let comp = NormalCompliance {
                        stiffness: p.contact.stiffness,
                        damping: p.contact.damping,
                    };
                    let c: Box<dyn ContactModel> = if model == "bekker_wong" {
                        // the FMUs' default soils (fmu/rover_*/src/lib.rs)
                        let key = if name != "mer" {
                            "dry_sand"
                        } else {
                            "mars_pathfinder"
                        };
                        Box::new(
                            BekkerWong::new(BekkerWongParams::with_soil(
                                soil::by_key(key).unwrap().soil,
                            ))
                            .unwrap(),
                        )
                    } else if model == "pacejka" {
                        Box::new(
                            Pacejka::new(PacejkaParams {
                                compliance: comp,
                                ..PacejkaParams::default()
                            })
                            .unwrap(),
                        )
                    } else {
                        Box::new(
                            Coulomb::new(CoulombParams {
                                compliance: comp,
                                friction: p.contact.friction,
                                ..CoulombParams::default()
                            })
                            .unwrap(),
                        )
                    };
                    let terrain = Profile::split(
                        Profile::sinusoid(amp * scale, wl * scale).unwrap(),
                        Profile::sinusoid(amp * scale * 0.7, wl * scale * 1.3).unwrap(),
                    )
                    .unwrap();
                    let r = Rover::new(p, c, Box::new(terrain)).unwrap();
                    let Ok(mut st) = r.initial_state(0.0, 0.0, 0.0) else {
                        println!("amp {amp} wl {wl}: no equilibrium");
                        continue;
                    };
                    let inp = RoverInput {
                        wheel: [w / scale.sqrt(); 6],
                        steering: [steer, steer, 0.0, 0.0],
                    };
                    let mut maxp: f64 = 0.0;
                    let mut res = String::new();
                    for _ in 0..calls {
                        if let Err(e) = r.step(&mut st, &inp, call) {
                            res = format!("FAIL {e}");
                            fails += 1;
                            break;
                        }
                        let o = r.outputs(&st, &inp).unwrap();
                        maxp = maxp.max(o.pitch.abs()).max(o.roll.abs());
                    }
                    let ctl = &st.jacobian.control;
                    accepted += ctl.accepted;
                    rejected += ctl.rejected;
                    sim += st.time;
                    println!(
                        "amp {amp} wl {wl} w {w} steer {steer}: x {:.3} y {:.3} maxtilt {:.4} mean step {:.3} ms {res}",
                        st.position[0],
                        st.position[1],
                        maxp,
                        1e3 * st.time / ctl.accepted.max(1) as f64
                    );
                }
            }
        }
    }
    println!(
        "{name} {model} h {h} reuse {reuse} rtol {rtol:?} call {call}: {fails} failures; mean step {:.3} ms, {accepted} accepted, {rejected} rejected",
        1e3 * sim / accepted.max(1) as f64
    );
}

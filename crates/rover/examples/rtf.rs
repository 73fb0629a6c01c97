//! Real-time factor (simulated seconds per wall-clock second, one core) of
//! the rover over 20 simulated seconds at 10 ms communication steps, speed
//! control at 4 rad/s (Tohoku) or 2 rad/s (MER), for every combination of
//! parameter set (Tohoku, MER), contact model (Pacejka dry tarmac, Coulomb,
//! Bekker–Wong on dry sand) and ground (flat; sinusoid 2 cm / 0.3 m for
//! Tohoku, 5 cm / 1 m for MER). Each row also prints the distance driven, as
//! a check that the run did something.
//!
//! `cargo run --release -p rover --example rtf -- [max_step] [jacobian_reuse] [case] [rtol]`
//! (defaults: the parameter files' values; `-` keeps a default; `case`, e.g.
//! `tohoku/pacejka/sinusoid`, runs only the cases containing it; `rtol`
//! sets `numerics.rtol`, 0 = fixed steps). Each row also prints the mean
//! internal step (simulated time / accepted internal steps) and the number of
//! steps the error control rejected. With `RTF_EXACT=1` in the environment
//! each row is followed by the final state's position, orientation and
//! velocity in full (round-trip) precision: the check that a change meant to
//! be only faster leaves every result bit-identical.

use contact::{ContactModel, NormalCompliance};
use contact_bekker::{BekkerWong, BekkerWongParams};
use contact_coulomb::{Coulomb, CoulombParams};
use contact_pacejka::{Pacejka, PacejkaParams};
use rover::{Rover, RoverInput, RoverParams};
use terrain::Profile;

fn contact(name: &str, p: &RoverParams) -> Box<dyn ContactModel> {
    let compliance = NormalCompliance {
        stiffness: p.contact.stiffness,
        damping: p.contact.damping,
    };
    match name {
        "pacejka" => Box::new(
            Pacejka::new(PacejkaParams {
                compliance,
                ..PacejkaParams::default()
            })
            .unwrap(),
        ),
        "coulomb" => Box::new(
            Coulomb::new(CoulombParams {
                friction: p.contact.friction,
                compliance,
                ..CoulombParams::default()
            })
            .unwrap(),
        ),
        _ => Box::new(
            BekkerWong::new(BekkerWongParams::with_soil(
                soil::by_key("dry_sand").unwrap().soil,
            ))
            .unwrap(),
        ),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let max_step: Option<f64> = args.get(1).and_then(|a| a.parse().ok());
    let reuse: Option<u32> = args.get(2).and_then(|a| a.parse().ok());
    let only = args.get(3).cloned().unwrap_or_default();
    let rtol: Option<f64> = args.get(4).and_then(|a| a.parse().ok());
    for name in ["tohoku", "mer"] {
        let text = match name {
            "tohoku" => include_str!("../../../models/rover/tohoku.toml"),
            _ => include_str!("../../../models/rover/mer.toml"),
        };
        for model in ["pacejka", "coulomb", "bekker_wong"] {
            for ground in ["flat", "sinusoid"] {
                if !format!("{name}/{model}/{ground}").contains(&only) {
                    continue;
                }
                let mut p = RoverParams::from_toml_str(text).unwrap();
                if let Some(h) = max_step {
                    p.numerics.max_step = h;
                }
                if let Some(n) = reuse {
                    p.numerics.jacobian_reuse = n;
                }
                if let Some(r) = rtol {
                    p.numerics.rtol = r;
                }
                let terrain = match (ground, name) {
                    ("flat", _) => Profile::flat(0.0).unwrap(),
                    (_, "tohoku") => Profile::sinusoid(0.02, 0.3).unwrap(),
                    _ => Profile::sinusoid(0.05, 1.0).unwrap(),
                };
                let (h, n, tol) = (
                    p.numerics.max_step,
                    p.numerics.jacobian_reuse,
                    p.numerics.rtol,
                );
                let c = contact(model, &p);
                let r = Rover::new(p, c, Box::new(terrain)).unwrap();
                let mut st = match r.initial_state(0.0, 0.0, 0.0) {
                    Ok(s) => s,
                    Err(e) => {
                        println!("{name:7} {model:12} {ground:9}: initial state: {e}");
                        continue;
                    }
                };
                let w = if name == "tohoku" { 4.0 } else { 2.0 };
                let input = RoverInput {
                    wheel: [w; 6],
                    steering: [0.0; 4],
                };
                let t0 = std::time::Instant::now();
                let mut err = None;
                let exact = std::env::var_os("RTF_EXACT").is_some();
                for _ in 0..2000 {
                    if let Err(e) = r.step(&mut st, &input, 0.01) {
                        err = Some(e);
                        break;
                    }
                }
                let wall = t0.elapsed().as_secs_f64();
                let sim = st.time;
                let ctl = &st.jacobian.control;
                let mean_ms = 1e3 * sim / ctl.accepted.max(1) as f64;
                let rej = ctl.rejected;
                match err {
                    None => {
                        println!(
                            "{name:7} {model:12} {ground:9} max_step {h} s reuse {n:2} rtol {tol}: real-time factor {:5.0} (x = {:.2} m) mean step {mean_ms:.3} ms, {rej} rejected",
                            sim / wall,
                            st.position[0]
                        );
                        if exact {
                            println!(
                                "  final state: position {:?} orientation {:?} velocity {:?}",
                                st.position, st.orientation, st.velocity
                            );
                        }
                    }
                    Some(e) => println!(
                        "{name:7} {model:12} {ground:9} max_step {h} s reuse {n:2} rtol {tol}: FAILED after {sim:.2} s: {e} (mean step {mean_ms:.3} ms, {rej} rejected)"
                    ),
                }
            }
        }
    }
}

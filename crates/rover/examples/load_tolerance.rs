//! The curvature limit `numerics.load_tolerance` (crate docs, "Steps past
//! 10 ms"): 10 s from rest at a wheel-speed command on a sinusoid, at a
//! communication step `call`, against fixed 1 ms steps; for each setting
//! (`max_step` up to the call, alone and with the limit at 0.05 and 0.02)
//! the distance, the largest wheel-load deviation at any call as a share of
//! the fine run's mean wheel load, and the accepted internal steps.
//!
//! `cargo run --release -p rover --example load_tolerance -- <mer|tohoku> <pacejka|coulomb> <amplitude m> <wavelength m> <call s> <wheel speed rad/s>`
//! (the README's table: `mer pacejka 0.02 1 0.1 2` and `mer coulomb 0.02 1 0.1 2`; the Tohoku case
//! at 10 ms calls: `tohoku pacejka 0.02 0.3 0.01 4`).
use contact::{ContactModel, NormalCompliance};
use contact_coulomb::{Coulomb, CoulombParams};
use contact_pacejka::{Pacejka, PacejkaParams};
use rover::{DriveMode, Rover, RoverInput, RoverParams};
use terrain::Profile;

/// One run's distance, wheel loads after every call, accepted steps.
struct Run {
    x: f64,
    loads: Vec<[f64; 6]>,
    steps: u64,
}

fn run(p: RoverParams, model: &str, ground: Profile, call: f64, speed: f64) -> Run {
    let compliance = NormalCompliance {
        stiffness: p.contact.stiffness,
        damping: p.contact.damping,
    };
    let c: Box<dyn ContactModel> = if model == "coulomb" {
        Box::new(
            Coulomb::new(CoulombParams {
                friction: p.contact.friction,
                compliance,
                ..CoulombParams::default()
            })
            .unwrap(),
        )
    } else {
        Box::new(
            Pacejka::new(PacejkaParams {
                compliance,
                ..PacejkaParams::default()
            })
            .unwrap(),
        )
    };
    let rover = Rover::new(p, c, Box::new(ground)).unwrap();
    let mut st = rover.static_equilibrium(0.0, 0.0, 0.0).unwrap().state;
    let input = RoverInput {
        wheel: [speed; 6],
        ..RoverInput::default()
    };
    let loads = (0..(10.0 / call).round() as usize)
        .map(|_| {
            rover.step(&mut st, &input, call).unwrap();
            let o = rover.outputs(&st, &input).unwrap();
            std::array::from_fn(|i| o.wheels[i].normal_force)
        })
        .collect();
    Run {
        x: st.position[0],
        loads,
        steps: st.jacobian.control.accepted,
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let name = a[1].as_str();
    let model = a[2].as_str();
    let (amp, wl, call, speed): (f64, f64, f64, f64) = (
        a[3].parse().unwrap(),
        a[4].parse().unwrap(),
        a[5].parse().unwrap(),
        a[6].parse().unwrap(),
    );
    let text = match name {
        "tohoku" => include_str!("../../../models/rover/tohoku.toml"),
        _ => include_str!("../../../models/rover/mer.toml"),
    };
    let params = |max_step: f64, rtol: Option<f64>, tol: f64| {
        let mut p = RoverParams::from_toml_str(text).unwrap();
        p.motor.mode = DriveMode::Speed;
        p.numerics.max_step = max_step;
        if let Some(r) = rtol {
            p.numerics.rtol = r;
        }
        p.numerics.load_tolerance = tol;
        p
    };
    let ground = || Profile::sinusoid(amp, wl).unwrap();
    // the fine reference: fixed 1 ms steps, sampled at the same calls
    let fine = run(params(0.001, Some(0.0), 0.0), model, ground(), call, speed);
    let mean =
        fine.loads.iter().flatten().map(|f| f.abs()).sum::<f64>() / (6 * fine.loads.len()) as f64;
    println!(
        "{name} {model}, sinusoid {amp} m / {wl} m, {speed} rad/s, {call} s calls: fixed 1 ms x = {:.5} m, mean wheel load {mean:.2} N",
        fine.x
    );
    let mut settings: Vec<(f64, f64)> = [0.01, 0.02, 0.05, 0.1]
        .into_iter()
        .filter(|&h| h <= call + 1e-12)
        .map(|h| (h, 0.0))
        .collect();
    let longest = settings.last().map_or(0.01, |s| s.0);
    settings.extend([(longest, 0.05), (longest, 0.02)]);
    for (max_step, tol) in settings {
        let r = run(params(max_step, None, tol), model, ground(), call, speed);
        let dev = r
            .loads
            .iter()
            .zip(&fine.loads)
            .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
            .fold(0.0, f64::max)
            / mean;
        println!(
            "  max_step {:5.1} ms, load_tolerance {tol:4}: x {:.5} m ({:+.4} %), wheel loads within {:6.2} % of the mean load, {} steps",
            max_step * 1e3,
            r.x,
            (r.x / fine.x - 1.0) * 100.0,
            dev * 100.0,
            r.steps
        );
    }
}

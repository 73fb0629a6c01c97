//! The cost of the rut memory under the step-size control: MER on
//! Bekker–Wong (dry sand, speed mode 2 rad/s, 20 simulated seconds at 10 ms
//! communication steps) on flat ground, on the shipped 20 m × 5 m map at
//! 2 cm (`models/terrain/traverse_20x5.png`, the placement of the README's
//! issue-12 runner benchmark) and on the map with ruts (2 cm cells), with
//! the numerics of `models/rover/mer.toml` and `numerics.rtol` /
//! `numerics.max_step` set from the command line (rtol 0: fixed steps).
//!
//! `cargo run --release -p rover --example rut_control -- [case] [rtol] [max_step] [repeats]`
//! (`case`: `flat`, `map`, `ruts` or `all`; defaults `all 1e-4 0.01 1`).
//! Each row prints the real-time factor (wall clock: compare cases within
//! one run), the distance driven (a check that the run did something), the
//! accepted and rejected internal steps, the restarts of the control (steps
//! taken at `event_step` because the active-contact pattern changed), the
//! mean accepted step and, with ruts, the rut grid's memory.

use rover::{Rover, RoverInput};
#[path = "../tests/common/mod.rs"]
mod common;

fn rover(case: &str, rtol: f64, max_step: f64) -> Rover {
    let mut p = common::params("mer");
    p.numerics.rtol = rtol;
    p.numerics.max_step = max_step;
    common::dry_sand_case(case, p)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).cloned().unwrap_or_else(|| "all".into());
    let rtol: f64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(1e-4);
    let max_step: f64 = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(0.01);
    let repeats: usize = args.get(4).and_then(|a| a.parse().ok()).unwrap_or(1);
    let input = RoverInput {
        wheel: [2.0; 6],
        steering: [0.0; 4],
    };
    for _ in 0..repeats {
        for case in ["flat", "map", "ruts"] {
            if which != "all" && which != case {
                continue;
            }
            let r = rover(case, rtol, max_step);
            let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
            let (a0, j0, s0) = (
                st.jacobian.control.accepted,
                st.jacobian.control.rejected,
                st.jacobian.control.restarts,
            );
            let time0 = st.time;
            let t0 = std::time::Instant::now();
            for _ in 0..2000 {
                r.step(&mut st, &input, 0.01).unwrap();
            }
            let wall = t0.elapsed().as_secs_f64();
            let c = &st.jacobian.control;
            println!(
                "{case:5}: real-time factor {:6.1} (x = {:.3} m, z = {:.4} m), {} accepted, {} rejected, {} restarts, mean step {:.3} ms, rut grid {} bytes",
                (st.time - time0) / wall,
                st.position[0],
                st.position[2],
                c.accepted - a0,
                c.rejected - j0,
                c.restarts - s0,
                1e3 * (st.time - time0) / (c.accepted - a0) as f64,
                st.ruts.bytes()
            );
        }
    }
}

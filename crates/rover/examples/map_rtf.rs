//! Real-time factor of the MER rover on Bekker–Wong (dry sand, speed mode
//! 2 rad/s, 20 simulated seconds at 10 ms communication steps) on flat
//! ground, on the shipped 20 m × 5 m map at 2 cm
//! (`models/terrain/traverse_20x5.png`, the placement of the README's
//! issue-12 runner benchmark) and on the map with ruts (2 cm cells): the
//! runner benchmark's three cases without the FMI layer, for profiling
//! (`perf record`) and for interleaved before/after comparisons.
//!
//! `cargo run --release -p rover --example map_rtf -- [case] [repeats]`
//! (`case`: `flat`, `map`, `ruts` or `all`, default `all`). Each row prints
//! the real-time factor, the distance driven (a check that the run did
//! something), the accepted internal steps and, with ruts, the rut grid's
//! memory.

use rover::{Rover, RoverInput};
#[path = "../tests/common/mod.rs"]
mod common;

fn rover(case: &str) -> Rover {
    common::dry_sand_case(case, common::params("mer"))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).cloned().unwrap_or_else(|| "all".into());
    let repeats: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(1);
    let input = RoverInput {
        wheel: [2.0; 6],
        steering: [0.0; 4],
    };
    for _ in 0..repeats {
        for case in ["flat", "map", "ruts"] {
            if which != "all" && which != case {
                continue;
            }
            let r = rover(case);
            let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
            let t0 = std::time::Instant::now();
            for _ in 0..2000 {
                r.step(&mut st, &input, 0.01).unwrap();
            }
            let wall = t0.elapsed().as_secs_f64();
            println!(
                "{case:5}: real-time factor {:6.1} (x = {:.3} m, z = {:.4} m), {} accepted steps, {} rejected, rut grid {} bytes",
                st.time / wall,
                st.position[0],
                st.position[2],
                st.jacobian.control.accepted,
                st.jacobian.control.rejected,
                st.ruts.bytes()
            );
        }
    }
}

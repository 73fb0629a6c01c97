//! Static equilibrium on flat ground against seed 000's quasi-static normal
//! force distribution.

mod common;

use rover::{RoverInput, quasi_static_normal_forces, static_normal_forces};
use terrain::Profile;

#[test]
fn flat_ground_normal_forces_match_the_lever_rule_of_seed_000() {
    for name in ["tohoku", "ed4060", "mer"] {
        let p = common::params(name);
        let weight = p.total_mass() * p.gravity;
        let exact = static_normal_forces(&p);
        let r = common::rover(p.clone(), Profile::flat(0.0).unwrap());
        let st = r.initial_state(0.0, 0.0, 0.0).unwrap();
        let out = r.outputs(&st, &RoverInput::default()).unwrap();
        let n: Vec<f64> = out.wheels.iter().map(|w| w.normal_force).collect();
        let sum: f64 = n.iter().sum();
        println!(
            "{name}: N = {n:?}, exact = {exact:?}, seed000 = {:?}",
            quasi_static_normal_forces(&p)
        );
        assert!(
            (sum - weight).abs() < 1e-3 * weight,
            "{name}: sum {sum} vs weight {weight}"
        );
        for side in 0..2 {
            for k in 0..3 {
                let rel = (n[3 * side + k] - exact[k]).abs() / exact[k];
                assert!(
                    rel < 0.01,
                    "{name}: wheel {k} side {side}: {} vs {} ({rel})",
                    n[3 * side + k],
                    exact[k]
                );
            }
        }
    }
}

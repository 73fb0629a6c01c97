mod common;
use rover::*;
use terrain::Profile;
#[test]
fn explore() {
    for (mu, h, tq) in [
        (3.0, 1e-3, 140.0),
        (3.0, 2.5e-4, 140.0),
        (0.3, 1e-3, 140.0),
        (3.0, 1e-3, 20.0),
    ] {
        let mut p = common::params("ed4060");
        p.contact.friction = mu;
        p.numerics.max_step = h;
        let r = common::rover(p, Profile::flat(0.0).unwrap());
        let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
        let input = RoverInput {
            wheel: [tq, 25.0, 25.0, tq, 25.0, 25.0],
            steering: [0.0; 4],
        };
        let mut line = String::new();
        for k in 0..100 {
            r.step(&mut st, &input, 0.01).unwrap();
            if k % 20 == 0 {
                let o = r.outputs(&st, &input).unwrap();
                line += &format!(
                    " [x {:.3} vx {:.3} z {:.3} N {:.0?}]",
                    o.position[0],
                    o.velocity[0],
                    o.position[2],
                    o.wheels
                        .iter()
                        .take(3)
                        .map(|w| w.normal_force)
                        .collect::<Vec<_>>()
                );
            }
        }
        println!("mu {mu} h {h} tq {tq}:{line}");
    }
}

//! Real-time factor over 20 simulated seconds (Tohoku test bed, Pacejka
//! contact, bumpy ground), printing simulated seconds per CPU-busy second.
//! `cargo run --release -p rover --example rtf -- <max_step>`

use contact::NormalCompliance;
use contact_pacejka::{Pacejka, PacejkaParams};
use rover::{Rover, RoverInput, RoverParams};
use terrain::Profile;

fn main() {
    let max_step: f64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1e-3);
    let mut p =
        RoverParams::from_toml_str(include_str!("../../../models/rover/tohoku.toml")).unwrap();
    p.numerics.max_step = max_step;
    let contact = Pacejka::new(PacejkaParams {
        compliance: NormalCompliance {
            stiffness: p.contact.stiffness,
            damping: p.contact.damping,
        },
        ..PacejkaParams::default()
    })
    .unwrap();
    let r = Rover::new(
        p,
        Box::new(contact),
        Box::new(Profile::sinusoid(0.02, 0.3).unwrap()),
    )
    .unwrap();
    let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    let input = RoverInput {
        wheel: [4.0; 6],
        steering: [0.0; 4],
    };
    let t0 = std::time::Instant::now();
    for _ in 0..2000 {
        r.step(&mut st, &input, 0.01).unwrap();
    }
    let wall = t0.elapsed().as_secs_f64();
    println!(
        "max_step {max_step} s: 20 simulated s in {wall:.3} s wall: real-time factor {:.0} (x = {:.2} m)",
        20.0 / wall,
        st.position[0]
    );
}

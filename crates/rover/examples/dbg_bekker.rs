use contact_bekker::{BekkerWong, BekkerWongParams};
use rover::{Rover, RoverInput, RoverParams};
use terrain::Profile;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let name = a[1].as_str();
    let soilk = a[2].as_str();
    let text = match name { "tohoku" => include_str!("../../../models/rover/tohoku.toml"), "ed4060" => include_str!("../../../models/rover/ed4060.toml"), _ => include_str!("../../../models/rover/mer.toml") };
    let p = RoverParams::from_toml_str(text).unwrap();
    let c = BekkerWong::new(BekkerWongParams::with_soil(soil::by_key(soilk).unwrap().soil)).unwrap();
    let r = Rover::new(p, Box::new(c), Box::new(Profile::flat(0.0).unwrap())).unwrap();
    match r.initial_state(0.0, 0.0, 0.0) {
        Ok(st) => { let o = r.outputs(&st, &RoverInput::default()).unwrap();
          println!("ok z {} fn {:?} sink {:?}", st.position[2], o.wheels.map(|w| w.normal_force), o.wheels.map(|w| w.sinkage));
          let mut st = st; let w = if name=="tohoku" {4.0} else {2.0};
          let inp = RoverInput{wheel:[w;6], steering:[0.0;4]};
          for k in 0..300 { r.step(&mut st, &inp, 0.01).unwrap(); if k%30==0 { let o = r.outputs(&st,&inp).unwrap(); println!("t {:.2} x {:.4} vx {:.4} slip {:.3} fx {:.3} T {:.3} motor {:.3} w {:.3}", st.time, st.position[0], o.velocity[0], o.wheels[1].slip_drive_positive, o.wheels[1].longitudinal_force, o.wheels[1].resistance_torque, o.wheels[1].motor_torque, o.wheels[1].spin_rate); } }
        }
        Err(e) => println!("{e}"),
    }
}

//! Temporary debugging example.
fn main() {
    let p = tracked::TrackedParams::from_toml_str(include_str!("../../../models/tracked/default.toml")).unwrap();
    let soil = contact::Soil { n: 1.1, kc: 990.0, kphi: 1528430.0, cohesion: 1040.0, friction_angle: 28f64.to_radians(), shear_modulus: 0.025, a0: 0.4, a1: 0.15, rear_angle_ratio: 0.0 };
    for r in [3.0, 2.0, 1.6, 1.5, 1.2, 1.0, 0.8, 0.6, 0.4, -0.4, -1.0] {
        match tracked::steady_turn(&p, &soil, 0.5, r) {
            Ok(t) => println!("R {r}: w {:?} slip {:?} s0 {} thrust {:?}", t.sprocket_speed, t.slip, t.turning_centre_shift, t.thrust),
            Err(e) => println!("R {r}: {e}"),
        }
    }
}

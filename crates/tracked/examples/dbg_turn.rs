//! Temporary debugging example.
fn main() {
    let p = tracked::TrackedParams::from_toml_str(include_str!("../../../models/tracked/default.toml")).unwrap();
    let soil = contact::Soil { n: 1.1, kc: 990.0, kphi: 1528430.0, cohesion: 1040.0, friction_angle: 28f64.to_radians(), shear_modulus: 0.025, a0: 0.4, a1: 0.15, rear_angle_ratio: 0.0 };
    let v = tracked::TrackedVehicle::new(p.clone(), soil).unwrap();
    let r = 0.5 / 1.6;
    let z0 = [3.96047, 6.08925, 0.010038];
    for dir in 0..3 {
        let mut prev = [f64::NAN; 8]; let mut prevd = [f64::NAN; 8];
        for k in 0..20000 {
            let mut z = z0;
            z[dir] += (k as f64 - 10000.0) * if dir == 2 { 1e-7 } else { 2e-6 };
            let (u, vv) = (0.5 * z[2].cos(), 0.5 * z[2].sin());
            let loads = v.track_loads(u * r);
            let mut vals = [0.0; 8];
            for side in 0..2 {
                let f = v.track_forces(side, loads[side], &tracked::TrackMotion { u, v: vv, r, belt_speed: 0.1 * z[side] });
                vals[4*side] = f.longitudinal; vals[4*side+1] = f.lateral; vals[4*side+2] = f.moment_longitudinal; vals[4*side+3] = f.moment_lateral;
            }
            for q in 0..8 {
                let d = vals[q] - prev[q];
                if k > 1 && (d - prevd[q]).abs() > 0.5 * prevd[q].abs() + 1e-3 { println!("dir {dir} k {k} q {q} val {:.6} d {d:.3e} prevd {:.3e}", vals[q], prevd[q]); }
                prev[q] = vals[q]; prevd[q] = d;
            }
        }
    }
}

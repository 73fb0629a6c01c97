//! Temporary debugging example.
fn main() {
    let p = tracked::TrackedParams::from_toml_str(include_str!("../../../models/tracked/default.toml")).unwrap();
    let soil = contact::Soil { n: 1.1, kc: 990.0, kphi: 1528430.0, cohesion: 1040.0, friction_angle: 28f64.to_radians(), shear_modulus: 0.025, a0: 0.4, a1: 0.15, rear_angle_ratio: 0.0 };
    let v = tracked::TrackedVehicle::new(p.clone(), soil).unwrap();
    let r = 0.5 / 1.6;
    let za = [3.96338, 6.08778, 0.014541];
    let zb = [3.96173, 6.08868, 0.008976];
    let n = 200000;
    let mut prev = [f64::NAN; 3];
    let mut prevd = [f64::NAN; 3];
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let z: Vec<f64> = (0..3).map(|i| za[i] + t * (zb[i] - za[i])).collect();
        let (u, vv) = (0.5 * z[2].cos(), 0.5 * z[2].sin());
        let a = v.evaluate_accel([u, vv, r, z[0], z[1]], &Default::default()).unwrap();
        let f = [a[0], a[1], a[2] * 0.275];
        for q in 0..3 {
            let d = f[q] - prev[q];
            if k > 1 && (d - prevd[q]).abs() > 2.0 * prevd[q].abs() + 1e-6 { println!("t {t:.6} q {q} f {:.6} d {d:.3e} prevd {:.3e}", f[q], prevd[q]); }
            prev[q] = f[q]; prevd[q] = d;
        }
        if k % 20000 == 0 { println!("t {t:.3} f {f:?}"); }
    }
}

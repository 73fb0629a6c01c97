mod common;
use rover::*;
use terrain::Profile;

#[test]
fn explore() {
    for (v, fric) in [(1.0, 0.3), (1.5, 0.3), (2.0, 0.3), (1.5, 0.6)] {
        let mut p = common::params("ed4060");
        p.gravity = 9.8;
        p.contact.friction = fric;
        let rad = p.geometry.wheel_radius;
        let r = common::rover(p, Profile::step(0.07, 2.2).unwrap());
        let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
        st.velocity[0] = v;
        for i in 0..6 {
            st.velocity[rover::I_SPIN + i] = v / rad;
        }
        let input = RoverInput { wheel: [3.0; 6], steering: [0.0; 4] };
        let mut peaks = [0.0f64; 3];
        let mut xs = vec![];
        for k in 0..1500 {
            r.step(&mut st, &input, 0.002).unwrap();
            let o = r.outputs(&st, &input).unwrap();
            for w in 0..3 {
                peaks[w] = peaks[w].max(o.wheels[w].normal_force + o.wheels[w].normal_force_secondary);
            }
            if k % 100 == 0 { xs.push((o.position[0], o.velocity[0])); }
        }
        println!("v {v} mu {fric}: peaks {peaks:?} xs {xs:.2?}");
    }
}

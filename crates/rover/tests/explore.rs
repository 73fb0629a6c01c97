mod common;
use rover::*;
use terrain::Profile;

#[test]
fn explore() {
    let p = common::params("tohoku");
    let r = common::rover(p.clone(), Profile::bump(0.045, 0.2, 0.5).unwrap());
    let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    let input = RoverInput { wheel: [3.0; 6], steering: [0.0; 4] };
    let t0 = std::time::Instant::now();
    for k in 0..1000 {
        r.step(&mut st, &input, 0.01).unwrap();
        if k % 25 == 0 {
            let o = r.outputs(&st, &input).unwrap();
            println!("t={:.2} x={:.3} z={:.4} pitch={:.4} roll={:.2e} d={:.4} b={:.4?} N={:.2?} Ft={:.2?} a={:.3?} E={:.4}", o.time, o.position[0], o.position[2], o.pitch, o.roll, o.differential, o.bogie,
                o.wheels.iter().map(|w| w.normal_force).collect::<Vec<_>>(), o.wheels.iter().map(|w| w.longitudinal_force).collect::<Vec<_>>(), o.wheels.iter().map(|w| w.contact_angle).collect::<Vec<_>>(), o.total_energy);
        }
    }
    println!("wall {:?} for 10 s", t0.elapsed());
}

use rover::wall_climb::*;
#[test]
fn explore() {
    let p = WallClimbParams::seed_002();
    println!("{p:?}");
    let th0 = p.start_angle().unwrap();
    println!("theta0 {th0} = {} deg", th0.to_degrees());
    let r = simulate(&p, th0, 1e-3, 10.0);
    for k in (0..r.time.len()).step_by(200) {
        println!(
            "t {:.2} th {:.4} w {:.4} y {:.4} lam {:.1?}",
            r.time[k], r.theta[k], r.theta_dot[k], r.wheel1_height[k], r.normal_forces[k]
        );
    }
    println!("leave {:?} (n={})", r.leave_time, r.time.len());
    let mut p1 = p.clone();
    p1.i_box = 1.0;
    println!("I=1: leave {:?}", simulate(&p1, th0, 1e-3, 10.0).leave_time);
}

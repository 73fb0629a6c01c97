//! Seed 002 §6.5: the rocker-bogie climbing a wall, planar analysis with
//! Lagrange multipliers, and the 3D compliant model on a vertical wall.

mod common;

use rover::wall_climb::{WallClimbParams, simulate};
use rover::{I_SPIN, RoverInput};
use terrain::Profile;

#[test]
fn wheel_1_leaves_the_wall_at_2_73_s_as_in_seed_002() {
    let p = WallClimbParams::seed_002();
    let th0 = p.start_angle().unwrap();
    // with delta = gamma = 90 deg and l1 = 2 l2 = 2 l3 the start is at 45 deg
    assert!((th0 - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    let res = simulate(&p, th0, 1e-3, 10.0);
    let t = res.leave_time.expect("wheel 1 leaves the wall");
    let fine = simulate(&p, th0, 2.5e-4, 10.0).leave_time.unwrap();
    println!(
        "wheel 1 leaves the wall at t = {t:.4} s (dt 1 ms), {fine:.4} s (dt 0.25 ms); seed 002 §6.5.2: 2.73 s; lambda(0) = {:?}",
        res.normal_forces[0]
    );
    assert!((t - 2.73).abs() < 0.01);
    assert!((t - fine).abs() < 1e-4);
    // all three normal forces push until then, and wheel 1 climbed
    assert!(
        res.normal_forces
            .iter()
            .take(res.time.len() - 1)
            .all(|l| l.iter().all(|&v| v > 0.0))
    );
    assert!(res.wheel1_height.last().unwrap() > &(p.r + 0.5));
}

#[test]
fn motor_work_equals_the_gain_in_mechanical_energy_during_the_climb() {
    let p = WallClimbParams::seed_002();
    let th0 = p.start_angle().unwrap();
    let res = simulate(&p, th0, 1e-3, 10.0);
    let n = res.time.len() - 1;
    let (th1, w1) = (res.theta[n], res.theta_dot[n]);
    let de = p.energy(th1, w1) - p.energy(th0, 0.0);
    let work = p.drive_work(th0, th1);
    println!("motor work {work:.3} J, energy gain {de:.3} J");
    assert!(work > 0.0);
    assert!((work - de).abs() < 1e-6 * work);
}

#[test]
fn compliant_3d_model_on_a_vertical_wall_compared_with_the_planar_analysis() {
    // ed4060.toml carries the §6.5.2 geometry and masses; per-wheel torques
    // are half the pair torques; pure rolling is approximated by friction 3.
    let mut p = common::params("ed4060");
    p.contact.friction = 3.0;
    let rad = p.geometry.wheel_radius;
    // front wheel centre is 2 l_1 sin(45 deg) ahead of the chassis; 1 mm gap
    let front = p.geometry.pivot_x + p.geometry.l1 * (0.5 * p.geometry.gamma).sin();
    let wall_x = 2.0;
    let r = common::rover(p, Profile::wall(3.0, wall_x).unwrap());
    let mut st = r
        .initial_state(wall_x - front - rad - 1e-3, 0.0, 0.0)
        .unwrap();
    let input = RoverInput {
        wheel: [140.0, 25.0, 25.0, 140.0, 25.0, 25.0],
        steering: [0.0; 4],
    };
    let mut leave = None;
    let mut touched = false;
    let mut wall_force = vec![];
    for k in 0..800 {
        r.step(&mut st, &input, 0.005).unwrap();
        let o = r.outputs(&st, &input).unwrap();
        let w = &o.wheels[0];
        // the wall contact is the one whose normal is nearly horizontal
        let f_wall = if w.contact_angle > 1.2 {
            w.normal_force
        } else if w.contact_angle_secondary > 1.2 {
            w.normal_force_secondary
        } else {
            0.0
        };
        wall_force.push(f_wall);
        if f_wall > 0.0 {
            touched = true;
        } else if touched && leave.is_none() && r.wheel_centres(&st, &input)[0][2] > rad + 0.3 {
            leave = Some(o.time);
        }
        if k % 40 == 0 {
            let c0 = r.wheel_centres(&st, &input)[0];
            println!(
                "t {:.2} wheel-1 x {:.4} (wall {wall_x}) z {:.3}, wall force {:.0} N; contacts {:.0} N at {:.2} rad, {:.0} N at {:.2} rad; floor {:.0} {:.0}; spin {:.2}, chassis x {:.4}",
                o.time,
                c0[0],
                c0[2],
                f_wall,
                w.normal_force,
                w.contact_angle,
                w.normal_force_secondary,
                w.contact_angle_secondary,
                o.wheels[1].normal_force,
                o.wheels[2].normal_force,
                st.velocity[I_SPIN],
                o.position[0]
            );
        }
        if leave.is_some() {
            break;
        }
    }
    let planar = simulate(
        &WallClimbParams::seed_002(),
        std::f64::consts::FRAC_PI_4,
        1e-3,
        10.0,
    )
    .leave_time
    .unwrap();
    println!(
        "3D compliant model: wheel 1 leaves the wall at {leave:?} s; planar rigid analysis {planar:.3} s"
    );
    let t = leave.expect("the 3D rover's front wheels climb the wall and leave it");
    assert!((t - planar).abs() < 0.5, "3D {t} vs planar {planar}");
}

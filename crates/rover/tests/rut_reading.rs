//! What a wheel reads of the rut memory (issue 12 open items): the law is
//! given no memory of the wheel's own pass (the strip it pressed at its last
//! accepted steps), and the `rut_depth` output under a moving front wheel is
//! the bilinear reading of its own fresh rut, `7/8` of its sinkage on
//! average (closed form below). Run in release mode.

mod common;

use contact_bekker::{BekkerWong, BekkerWongParams};
use rover::{Rover, RoverInput, RoverState};
use terrain::{Profile, Terrain};

fn mer(ground: Box<dyn Terrain>, ruts: bool) -> Rover {
    let s = soil::by_key("dry_sand").expect("soil").soil;
    let law = BekkerWong::new(BekkerWongParams::with_soil(s)).expect("law");
    let r = Rover::new(common::params("mer"), Box::new(law), ground).unwrap();
    if ruts { r.with_ruts(0.02).unwrap() } else { r }
}

const SPEED: RoverInput = RoverInput {
    wheel: [2.0; 6],
    steering: [0.0; 4],
};

/// On the rough map the sinkage of every wheel changes from step to step.
/// Until the middle wheels reach the ground the front wheels pressed, every
/// wheel meets ground no earlier pass touched: with ruts on, the run must be
/// the run without ruts bit for bit (the law is given no memory of the
/// wheel's own fresh rut). Before the reading ahead of the lowest point
/// (`Rover::rut_reading`) it was not: the wheels read their own strips at
/// the point and rode on them (Wong's reloading line) over half of each
/// cell, and the runs parted at the first step the sinkage fell below the
/// own reading.
#[test]
fn on_ground_no_earlier_pass_touched_ruts_change_nothing() {
    let on = mer(common::traverse_map(), true);
    let off = mer(common::traverse_map(), false);
    let mut a = on.initial_state(0.0, 0.0, 0.0).unwrap();
    let mut b = off.initial_state(0.0, 0.0, 0.0).unwrap();
    let centres = |r: &Rover, s: &RoverState| r.wheel_centres(s, &SPEED);
    // x of the front wheels at the start: where their ruts begin
    let start = centres(&on, &a)[0][0].min(centres(&on, &a)[3][0]);
    let mut steps = 0;
    // until a middle wheel's contact patch (entry ≤ 7 cm ahead of its
    // centre, plus the 5 cm lead of the reading) comes within 15 cm of the
    // start of the front wheels' ruts
    while centres(&on, &a)[1][0].max(centres(&on, &a)[4][0]) < start - 0.15 {
        on.step(&mut a, &SPEED, 0.01).unwrap();
        off.step(&mut b, &SPEED, 0.01).unwrap();
        steps += 1;
        assert_eq!(a.position, b.position, "at t = {}", a.time);
        assert_eq!(a.velocity, b.velocity, "at t = {}", a.time);
    }
    assert!(steps > 100, "{steps} steps compared");
    assert!(a.ruts.max_depth() > 0.01, "the front wheels left ruts");
    let (oa, ob) = (
        on.outputs(&a, &SPEED).unwrap(),
        off.outputs(&b, &SPEED).unwrap(),
    );
    for (wa, wb) in oa.wheels.iter().zip(&ob.wheels) {
        assert_eq!(wa.normal_force, wb.normal_force);
        assert_eq!(wa.motor_torque, wb.motor_torque);
    }
    println!(
        "{steps} communication steps (x = {:.3} m) identical with and without ruts",
        a.position[0]
    );
}

/// `rut_depth` of a front wheel on flat virgin sand: the memory at its lowest
/// point, bilinear between cell centres. Closed form for a steady sinkage
/// `z` and a wheel advancing across the cells: the cells up to the one
/// holding the point carry `z`, those ahead 0; over the first half of a cell
/// the point's stencil holds two pressed cells (`z`), over the second half
/// the pressed cell and the unpressed one ahead (`z(1 − f)`, `f` from 0 to
/// ½): the mean is `½·z + ½·(3/4)·z = 7/8·z`. Model output vs definition:
/// the output reads the wheel's own fresh rut, below its sinkage by the
/// interpolation towards the cells not pressed yet (the README's "~86 %").
#[test]
fn a_front_wheel_s_rut_depth_is_seven_eighths_of_its_sinkage() {
    let r = mer(Box::new(Profile::flat(0.0).unwrap()), true);
    let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    let (mut ratio, mut n) = (0.0, 0);
    for k in 0..400 {
        r.step(&mut st, &SPEED, 0.01).unwrap();
        if k >= 100 {
            let o = r.outputs(&st, &SPEED).unwrap();
            for w in [o.wheels[0], o.wheels[3]] {
                ratio += w.rut_depth / w.sinkage;
                n += 1;
            }
        }
    }
    let mean = ratio / f64::from(n);
    println!("front wheels, 1-4 s: mean rut_depth / sinkage {mean:.4} (closed form 0.875)");
    // 300 samples of a sawtooth of period 2 cm / 0.8 mm per sample: the
    // sampling of the period leaves < 1 %
    assert!((mean - 0.875).abs() < 0.01, "{mean}");
}

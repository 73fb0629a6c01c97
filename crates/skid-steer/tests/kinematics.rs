//! ICR kinematics, seed 003 eqs. 5–8, and the static loads of eq. 11.

mod common;

use approx::assert_relative_eq;
use common::*;
use skid_steer::kinematics::{icr, side_velocities, static_wheel_loads, wheel_velocities};

const TWISTS: [(f64, f64, f64); 5] = [
    (0.5, 0.02, 0.3),
    (0.3, -0.05, -0.8),
    (-0.4, 0.1, 0.2),
    (0.0, 0.0, 1.0),
    (1.0, 0.3, -0.05),
];

#[test]
fn every_wheel_velocity_is_perpendicular_to_its_ray_from_the_icr_with_ratio_omega() {
    let g = params().geometry();
    for (vx, vy, w) in TWISTS {
        let c = icr(vx, vy, w).unwrap();
        // eq. 5 for the CG: v_x/(−d_Cy) = ω, and v_y/d_Cx = ω (the seed prints
        // −d_Cx, contradicting its own ω = −v_y/x_ICR), d_C = −ICR
        let (dcx, dcy) = (-c.x, -c.y);
        assert_relative_eq!(vx, -dcy * w, epsilon = 1e-12);
        assert_relative_eq!(vy, dcx * w, epsilon = 1e-12);
        if vx != 0.0 {
            assert_relative_eq!(w, vx / c.y, max_relative = 1e-12);
        }
        if vy != 0.0 {
            assert_relative_eq!(w, -vy / c.x, max_relative = 1e-12);
        }
        for ((vix, viy), (x, y)) in wheel_velocities(&g, vx, vy, w)
            .into_iter()
            .zip(g.wheel_positions())
        {
            // d_i: wheel centre relative to the ICR (eq. 6: d_i = d_C + wheel position)
            let (dix, diy) = (x - c.x, y - c.y);
            // eq. 5: v_ix/(−d_iy) = v_iy/d_ix = ω
            assert_relative_eq!(vix, -diy * w, epsilon = 1e-12);
            assert_relative_eq!(viy, dix * w, epsilon = 1e-12);
            assert!((vix * dix + viy * diy).abs() < 1e-12);
        }
    }
    assert!(icr(1.0, 0.0, 0.0).is_none());
}

#[test]
fn wheels_of_a_side_share_v_x_and_wheels_of_an_axle_share_v_y_eqs_7_and_8() {
    let g = params().geometry();
    for (vx, vy, w) in TWISTS {
        let v = wheel_velocities(&g, vx, vy, w);
        let x_icr = icr(vx, vy, w).unwrap().x;
        let s = side_velocities(&g, vx, w, x_icr);
        // eq. 7
        assert_relative_eq!(v[0].0, s.left, epsilon = 1e-12);
        assert_relative_eq!(v[2].0, s.left, epsilon = 1e-12);
        assert_relative_eq!(v[1].0, s.right, epsilon = 1e-12);
        assert_relative_eq!(v[3].0, s.right, epsilon = 1e-12);
        assert_relative_eq!(v[0].1, s.front, epsilon = 1e-12);
        assert_relative_eq!(v[1].1, s.front, epsilon = 1e-12);
        assert_relative_eq!(v[2].1, s.back, epsilon = 1e-12);
        assert_relative_eq!(v[3].1, s.back, epsilon = 1e-12);
        // eq. 8 rows written out: v_L = v_x − c·ω, v_R = v_x + c·ω
        assert_relative_eq!(s.left, vx - g.half_tread * w, epsilon = 1e-12);
        assert_relative_eq!(s.right, vx + g.half_tread * w, epsilon = 1e-12);
        // the side speeds recover the twist: ω = (v_R − v_L)/(2c)
        assert_relative_eq!(
            (s.right - s.left) / (2.0 * g.half_tread),
            w,
            epsilon = 1e-12
        );
    }
}

#[test]
fn static_loads_carry_the_weight_and_balance_pitch_eq_11() {
    let mut p = params();
    p.cg_to_front_axle = 0.35;
    let g = p.geometry();
    let w = p.weight();
    let n = static_wheel_loads(&g, w);
    assert_relative_eq!(n.iter().sum::<f64>(), w, max_relative = 1e-14);
    // eq. 10: N1·a = N3·(L − a)
    assert_relative_eq!(
        n[0] * g.cg_to_front_axle,
        n[2] * (g.wheelbase - g.cg_to_front_axle),
        max_relative = 1e-14
    );
    assert_eq!(n[0], n[1]);
    assert_eq!(n[2], n[3]);
}

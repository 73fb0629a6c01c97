//! The rover on Bekker–Wong soft soil (`contact_bekker`, soils of
//! `models/soils.toml`): static equilibrium, sinkage, driving slip and the
//! seed 004 §3 EXP-1 slope climb. Run in release mode.

mod common;

use contact::{ContactInput, ContactModel, Support};
use contact_bekker::{BekkerWong, BekkerWongParams};
use rover::{Rover, RoverInput, RoverParams, static_normal_forces};
use terrain::Profile;

fn bekker(soil: &str) -> BekkerWong {
    let s = soil::by_key(soil).expect("soil in the library").soil;
    BekkerWong::new(BekkerWongParams::with_soil(s)).expect("valid Bekker-Wong model")
}

fn rover_on(p: RoverParams, soil: &str, terrain: Profile) -> Rover {
    Rover::new(p, Box::new(bekker(soil)), Box::new(terrain)).expect("valid rover")
}

fn speed_input(w: f64) -> RoverInput {
    RoverInput {
        wheel: [w; 6],
        steering: [0.0; 4],
    }
}

#[test]
fn at_rest_on_soft_soil_the_normal_forces_are_static_and_the_sinkage_carries_the_load() {
    for name in ["tohoku", "mer", "ed4060"] {
        for soil in ["dry_sand", "lete_sand", "lunar_nominal", "mars_pathfinder"] {
            let p = common::params(name);
            let weight = p.total_mass() * p.gravity;
            let exact = static_normal_forces(&p);
            let (radius, width) = (p.geometry.wheel_radius, p.geometry.wheel_width);
            let r = rover_on(p, soil, Profile::flat(0.0).unwrap());
            let st = r
                .initial_state(0.0, 0.0, 0.0)
                .unwrap_or_else(|e| panic!("{name} on {soil}: {e}"));
            let out = r.outputs(&st, &RoverInput::default()).unwrap();
            let sum: f64 = out.wheels.iter().map(|w| w.normal_force).sum();
            assert!(
                (sum - weight).abs() < 1e-3 * weight,
                "{name} on {soil}: sum {sum} vs weight {weight}"
            );
            let model = bekker(soil);
            for (i, w) in out.wheels.iter().enumerate() {
                let rel = (w.normal_force - exact[i % 3]).abs() / exact[i % 3];
                assert!(
                    rel < 0.01,
                    "{name} on {soil}, wheel {i}: {} vs static {} N",
                    w.normal_force,
                    exact[i % 3]
                );
                // the sinkage that carries this load on its own (Brent's
                // method of contact_bekker under Support::Load), wheel at rest
                let alone = model
                    .evaluate(&ContactInput {
                        radius,
                        width,
                        omega: 0.0,
                        v_x: 0.0,
                        v_y: 0.0,
                        support: Support::Load(w.normal_force),
                    })
                    .unwrap();
                assert!(w.sinkage > 0.0 && w.sinkage < radius, "{name} on {soil}");
                assert!(
                    (w.sinkage - alone.sinkage).abs() < 1e-3 * alone.sinkage,
                    "{name} on {soil}, wheel {i}: sinkage {} vs {} for the load alone",
                    w.sinkage,
                    alone.sinkage
                );
                assert!((w.penetration - w.sinkage).abs() < 1e-12);
            }
            println!(
                "{name} on {soil}: N = {:?} (static {exact:?}), sinkage = {:?} mm",
                out.wheels.map(|w| (w.normal_force * 100.0).round() / 100.0),
                out.wheels.map(|w| (w.sinkage * 1e4).round() / 10.0)
            );
        }
    }
}

#[test]
fn driving_on_flat_dry_sand_the_rover_moves_forward_with_positive_slip() {
    let p = common::params("mer");
    let r_w = p.geometry.wheel_radius;
    let r = rover_on(p, "dry_sand", Profile::flat(0.0).unwrap());
    let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    let w = 2.0;
    let input = speed_input(w);
    for _ in 0..300 {
        r.step(&mut st, &input, 0.01).unwrap();
    }
    let out = r.outputs(&st, &input).unwrap();
    let v = out.velocity[0];
    let slip: Vec<f64> = out.wheels.iter().map(|w| w.slip_drive_positive).collect();
    println!(
        "MER on dry sand at {w} rad/s: x = {:.3} m, v = {v:.4} m/s (r w = {:.3}), seed-000 slip {slip:?}",
        st.position[0],
        r_w * w
    );
    assert!(st.position[0] > 0.2 && v > 0.0, "it drives forward");
    assert!(v < r_w * w, "slower than the wheel rim");
    for (i, wo) in out.wheels.iter().enumerate() {
        assert!(
            wo.slip_drive_positive > 0.0 && wo.slip_drive_positive < 1.0,
            "wheel {i}: slip {}",
            wo.slip_drive_positive
        );
        assert!((wo.spin_rate - w).abs() < 0.05 * w, "speed control holds");
        assert!(wo.sinkage > 0.0);
    }
}

/// Largest drawbar-pull coefficient DP/W of one wheel alone on `soil` under
/// the load `load`, over seed-000 slips 0..1 (`rω` = 0.25 m/s).
fn dp_over_w_max(soil: &str, radius: f64, width: f64, load: f64) -> (f64, f64) {
    let model = bekker(soil);
    let omega = 0.25 / radius;
    (0..=100)
        .map(|k| {
            let s = k as f64 / 100.0;
            let o = model
                .evaluate(&ContactInput {
                    radius,
                    width,
                    omega,
                    v_x: radius * omega * (1.0 - s),
                    v_y: 0.0,
                    support: Support::Load(load),
                })
                .unwrap();
            (o.longitudinal_force / load, s)
        })
        .fold(
            (f64::NEG_INFINITY, 0.0),
            |a, b| if b.0 > a.0 { b } else { a },
        )
}

#[test]
fn slope_climb_on_soft_soil_stalls_near_atan_dp_over_w_and_slip_tends_to_minus_one() {
    // seed 004 §3 EXP-1 (Fig. 8): increasing slope, constant commanded wheel
    // speed; the body slows and stops while the wheels keep turning, s -> -1
    let p = common::params("mer");
    let (radius, width) = (p.geometry.wheel_radius, p.geometry.wheel_width);
    let per_wheel = p.total_mass() * p.gravity / 6.0;
    for soil in ["dry_sand", "lete_sand", "lunar_nominal"] {
        let (dpw, s_at) = dp_over_w_max(soil, radius, width, per_wheel);
        let estimate = dpw.atan();
        let r = rover_on(
            p.clone(),
            soil,
            Profile::increasing_slope(0.5, 0.25, 1.0).unwrap(),
        );
        let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
        let input = speed_input(2.0);
        let mut x_half = 0.0;
        for k in 0..2500 {
            r.step(&mut st, &input, 0.01).unwrap();
            if k == 1250 {
                x_half = st.position[0];
            }
        }
        let last = r.outputs(&st, &input).unwrap();
        let sn: f64 = last
            .wheels
            .iter()
            .map(|w| w.normal_force * w.contact_angle.sin())
            .sum();
        let cn: f64 = last
            .wheels
            .iter()
            .map(|w| w.normal_force * w.contact_angle.cos())
            .sum();
        let stall = (sn / cn).atan();
        let speed = (last.velocity[0].powi(2) + last.velocity[2].powi(2)).sqrt();
        let slip: Vec<f64> = last.wheels.iter().map(|w| w.slip_drive_negative).collect();
        println!(
            "{soil}: stall at x = {:.3} m (x at 12.5 s {x_half:.3}), load-weighted slope {:.2} deg, chassis pitch {:.2} deg; \
             single wheel atan(DP_max/W) = {:.2} deg (DP/W = {dpw:.3} at slip {s_at}); speed {speed:e}, seed-004 slip {slip:?}",
            st.position[0],
            stall.to_degrees(),
            (-last.pitch).to_degrees(),
            estimate.to_degrees()
        );
        assert!(st.position[0] > 0.5, "{soil}: it climbed onto the slope");
        assert!(speed < 1e-3, "{soil}: the body stopped");
        assert!(
            last.wheels.iter().all(|w| w.spin_rate > 1.9),
            "{soil}: the wheels keep turning"
        );
        assert!(
            slip.iter().all(|s| *s < -0.95),
            "{soil}: seed 004 slip -> -1"
        );
        assert!(
            (stall - estimate).abs() < 3f64.to_radians(),
            "{soil}: stall {} deg vs estimate {} deg",
            stall.to_degrees(),
            estimate.to_degrees()
        );
    }
}

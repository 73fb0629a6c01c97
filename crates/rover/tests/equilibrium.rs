//! The static solve of the initial condition (`rover::equilibrium`): its
//! residual, agreement with the former dynamic settling
//! (`Rover::settle_dynamically`), the weight balance and seed 000's
//! quasi-static normal-force split. Run in release mode.

mod common;

use contact_bekker::{BekkerWong, BekkerWongParams};
use rover::equilibrium::TOLERANCE;
use rover::{
    Differential, Rover, RoverInput, RoverParams, RoverState, quasi_static_normal_forces,
    static_normal_forces,
};
use terrain::Profile;

fn bekker_rover(p: RoverParams, soil: &str, terrain: Profile) -> Rover {
    let s = soil::by_key(soil).expect("soil in the library").soil;
    let c = BekkerWong::new(BekkerWongParams::with_soil(s)).expect("valid Bekker-Wong model");
    Rover::new(p, Box::new(c), Box::new(terrain))
        .expect("valid rover")
        .with_spring_contact(false)
}

fn terrains() -> Vec<(&'static str, Profile)> {
    vec![
        ("flat", Profile::flat(0.0).unwrap()),
        ("sinusoid", Profile::sinusoid(0.03, 1.5).unwrap()),
        (
            "split",
            Profile::split(
                Profile::sinusoid(0.02, 1.0).unwrap(),
                Profile::flat(0.0).unwrap(),
            )
            .unwrap(),
        ),
        ("slope", Profile::slope(10f64.to_radians(), -20.0).unwrap()),
    ]
}

fn euler(st: &RoverState) -> (f64, f64, f64) {
    let o = st.orientation;
    nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(o[0], o[1], o[2], o[3]))
        .euler_angles()
}

fn normals(r: &Rover, st: &RoverState) -> [f64; 6] {
    let out = r.outputs(st, &RoverInput::default()).unwrap();
    std::array::from_fn(|i| out.wheels[i].normal_force + out.wheels[i].normal_force_secondary)
}

/// Solves at the settled `x`, `y`, yaw of the former settling and compares.
fn compare(label: &str, r: &Rover) -> (f64, f64, f64) {
    let old = r.settle_dynamically(0.0, 0.0, 0.0).unwrap();
    let (_, _, yaw) = euler(&old);
    let eq = r
        .static_equilibrium(old.position[0], old.position[1], yaw)
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    assert!(
        eq.residual.iter().all(|v| v.abs() <= TOLERANCE),
        "{label}: residual {:?}",
        eq.residual
    );
    let new = &eq.state;
    let (r0, p0, _) = euler(&old);
    let (r1, p1, _) = euler(new);
    let dz = (new.position[2] - old.position[2]).abs();
    let da = [
        r1 - r0,
        p1 - p0,
        new.differential - old.differential,
        new.bogie[0] - old.bogie[0],
        new.bogie[1] - old.bogie[1],
    ]
    .iter()
    .fold(0.0f64, |m, v| m.max(v.abs()));
    let n0 = normals(r, &old);
    let n1 = normals(r, new);
    let weight = r.params().total_mass() * r.params().gravity;
    let dn = n0
        .iter()
        .zip(&n1)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / weight;
    println!(
        "{label}: {} iterations, {} evaluations, dz {dz:.2e} m, dangle {da:.2e} rad, dN/W {dn:.2e}, moved {:.3} m",
        eq.iterations,
        eq.evaluations,
        old.position[0].hypot(old.position[1])
    );
    (dz, da, dn)
}

/// Maximum deviations from the former settling, stated: height 1e-6 m,
/// angles 1e-4 rad, normal forces 1e-3 W on the split terrain (the settling's
/// yaw pin is a world-z torque, not the reaction of a held yaw angle, and
/// differs where the seam makes the yaw moment non-zero), 1e-6 W elsewhere.
fn assert_close(label: &str, (dz, da, dn): (f64, f64, f64), split: bool) {
    let dn_max = if split { 1e-3 } else { 1e-6 };
    assert!(
        dz < 1e-6 && da < 1e-4 && dn < dn_max,
        "{label}: dz {dz}, dangle {da}, dN/W {dn}"
    );
}

#[test]
fn the_static_solve_matches_the_former_settling_on_rigid_ground() {
    for name in ["tohoku", "ed4060", "mer", "mtv"] {
        for (tname, terrain) in terrains() {
            if name == "ed4060" && tname != "flat" {
                continue; // mtv runs the ed4060 model; keep the test short
            }
            let label = format!("{name} coulomb {tname}");
            let d = compare(&label, &common::rover(common::params(name), terrain));
            assert_close(&label, d, tname == "split");
        }
    }
}

#[test]
fn the_static_solve_matches_the_former_settling_on_soil() {
    for (name, soil, tname) in [
        ("mer", "dry_sand", "flat"),
        ("mer", "lunar_nominal", "slope"),
        ("tohoku", "dry_sand", "sinusoid"),
        ("ed4060", "mars_pathfinder", "split"),
    ] {
        let terrain = terrains().into_iter().find(|t| t.0 == tname).unwrap().1;
        let label = format!("{name} bekker {soil} {tname}");
        let d = compare(&label, &bekker_rover(common::params(name), soil, terrain));
        assert_close(&label, d, tname == "split");
    }
}

#[test]
fn on_flat_ground_the_normal_forces_carry_the_weight_in_the_static_split() {
    for name in ["tohoku", "ed4060", "mer", "mtv"] {
        let p = common::params(name);
        let weight = p.total_mass() * p.gravity;
        let exact = static_normal_forces(&p);
        for (model, r) in [
            (
                "coulomb",
                common::rover(p.clone(), Profile::flat(0.0).unwrap()),
            ),
            (
                "bekker",
                bekker_rover(p.clone(), "dry_sand", Profile::flat(0.0).unwrap()),
            ),
        ] {
            let eq = r.static_equilibrium(0.0, 0.0, 0.3).unwrap();
            // from the contact outputs, not the solver's record
            let n = normals(&r, &eq.state);
            let sum: f64 = n.iter().sum();
            assert!(
                (sum - weight).abs() < 1e-6 * weight,
                "{name} {model}: sum {sum} vs weight {weight}"
            );
            for (i, ni) in n.iter().enumerate() {
                let rel = (ni - exact[i % 3]).abs() / exact[i % 3];
                // soil: the sunk wheel's contact is not quite under its centre
                let bound = if model == "bekker" { 1e-2 } else { 1e-3 };
                println!("{name} {model} wheel {i}: {rel:.2e}");
                assert!(
                    rel < bound,
                    "{name} {model} wheel {i}: {ni} vs {}",
                    exact[i % 3]
                );
            }
            // x, y and the heading stay as given, the rover level
            let (roll, pitch, yaw) = euler(&eq.state);
            assert!(
                // soil: unequal sinkage front and rear pitches it (1 mrad)
                (yaw - 0.3).abs() < 1e-12 && roll.abs() < 1e-9 && pitch.abs() < 1e-2,
                "{name} {model}: roll {roll}, pitch {pitch}, yaw {yaw}"
            );
            assert_eq!(&eq.state.position[..2], &[0.0, 0.0]);
        }
    }
}

#[test]
fn with_massless_links_the_static_solve_gives_seed_000s_split() {
    // seed 000's assumptions: all weight at the rocker pivot, massless links
    let mut p = common::params("mer");
    p.geometry.pivot_x = 0.0;
    let m = 1e-6 * p.chassis.mass;
    (p.rocker.mass, p.bogie.mass, p.wheel.mass) = (m, m, m);
    let ring = m * p.geometry.wheel_radius * p.geometry.wheel_radius;
    (p.wheel.spin_inertia, p.wheel.transverse_inertia) = (0.5 * ring, 0.5 * ring);
    let seed = quasi_static_normal_forces(&p);
    let r = common::rover(p, Profile::flat(0.0).unwrap());
    let eq = r.static_equilibrium(0.0, 0.0, 0.0).unwrap();
    let n = normals(&r, &eq.state);
    for (i, ni) in n.iter().enumerate() {
        let rel = (ni - seed[i % 3]).abs() / seed[i % 3];
        assert!(rel < 1e-3, "wheel {i}: {ni} vs seed 000 {}", seed[i % 3]);
    }
}

#[test]
fn the_residual_is_below_its_tolerance_and_stays_so_at_rest() {
    // the record's residual, and the dynamics: one 10 ms step from the
    // solution barely moves the rover (no transient; measured 0.7 and
    // 1.3 mm/s for MER and Tohoku on the 3 cm sinusoid)
    for (name, locked) in [
        ("mer", false),
        ("tohoku", false),
        ("mer", true),
        ("ed4060", true),
    ] {
        let mut p = common::params(name);
        if locked {
            p.differential = Differential::Locked;
        }
        // locked rockers: flat ground (on the 3 cm sinusoid the locked
        // Tohoku start is refused, as the former settling refused it too:
        // `settle_dynamically` ends in NoEquilibrium there as well)
        let terrain = if locked {
            Profile::flat(0.0).unwrap()
        } else {
            Profile::sinusoid(0.03, 1.5).unwrap()
        };
        let r = common::rover(p, terrain);
        let eq = r.static_equilibrium(0.4, 0.1, 0.2).unwrap();
        assert_eq!(eq.residual.len(), if locked { 5 } else { 6 });
        assert!(
            eq.residual.iter().all(|v| v.abs() <= TOLERANCE),
            "{:?}",
            eq.residual
        );
        if locked {
            assert_eq!(eq.state.differential, 0.0);
        }
        let mut st = eq.state.clone();
        r.step(&mut st, &RoverInput::default(), 0.01).unwrap();
        let vmax = st.velocity[..9].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        println!("{name}: |u| after 10 ms {vmax:.2e}");
        // the slope's tangential load passes from the held x, y to the
        // (regularised) friction, which needs a creep speed: < 5 mm/s
        assert!(vmax < 5e-3, "{name}: velocity {vmax} after 10 ms");
    }
}

#[test]
fn contacts_too_soft_for_the_weight_are_refused() {
    let mut p = common::params("mer");
    p.contact.stiffness = 10.0;
    let r = common::rover(p, Profile::flat(0.0).unwrap());
    let e = r.initial_state(0.0, 0.0, 0.0).unwrap_err();
    assert!(e.to_string().contains("no static equilibrium"), "{e}");
}

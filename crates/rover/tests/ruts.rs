//! Ruts (issue 12): the rut memory in the rover state, written by each wheel
//! and read by the wheels that follow. Run in release mode.

mod common;

use contact_bekker::{BekkerWong, BekkerWongParams};
use rover::{Rover, RoverInput, RoverState};
use terrain::Profile;

fn bekker(soil: &str) -> BekkerWong {
    let s = soil::by_key(soil).expect("soil in the library").soil;
    BekkerWong::new(BekkerWongParams::with_soil(s)).expect("valid Bekker-Wong model")
}

fn mer_on(soil: &str, ruts: bool) -> Rover {
    let r = Rover::new(
        common::params("mer"),
        Box::new(bekker(soil)),
        Box::new(Profile::flat(0.0).unwrap()),
    )
    .unwrap();
    if ruts { r.with_ruts(0.02).unwrap() } else { r }
}

fn speed(w: f64) -> RoverInput {
    RoverInput {
        wheel: [w; 6],
        steering: [0.0; 4],
    }
}

/// The state with ruts round-trips bit for bit through serde (postcard, the
/// FMI layer's format) and a clone, and the copies continue identically.
#[test]
fn the_rut_memory_round_trips_through_serialization_bit_for_bit() {
    let r = mer_on("dry_sand", true);
    let input = speed(2.0);
    let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    assert!(
        st.ruts.is_on() && st.ruts.tiles.is_empty(),
        "virgin ground at the start"
    );
    for _ in 0..50 {
        r.step(&mut st, &input, 0.01).unwrap();
    }
    assert!(!st.ruts.tiles.is_empty(), "the wheels left ruts");
    assert!(st.ruts.max_depth() > 1e-3, "{}", st.ruts.max_depth());
    let bytes = postcard::to_allocvec(&st).unwrap();
    let back: RoverState = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(back, st);
    assert_eq!(postcard::to_allocvec(&back).unwrap(), bytes);
    let mut a = st.clone();
    let mut b = back;
    for _ in 0..20 {
        r.step(&mut a, &input, 0.01).unwrap();
        r.step(&mut b, &input, 0.01).unwrap();
    }
    assert_eq!(a, b, "the restored state continues bit for bit");
    // and the original, untouched by the clones' writes (copy on write)
    assert_ne!(a.ruts, st.ruts);
    let mut c = st;
    for _ in 0..20 {
        r.step(&mut c, &input, 0.01).unwrap();
    }
    assert_eq!(c, a);
    // a corrupt tile is refused, not a panic
    let mut bad = a.clone();
    std::sync::Arc::make_mut(&mut bad.ruts.tiles[0].depth).pop();
    let bytes = postcard::to_allocvec(&bad).unwrap();
    assert!(postcard::from_bytes::<RoverState>(&bytes).is_err());
}

/// What the front wheel leaves is what the middle wheel then finds: the
/// memory at a point of the left track after the front wheel passed it
/// equals the sinkage the front wheel reported there (f32 storage), and the
/// middle wheel's `rut_depth` over that point is at least that. Without
/// ruts the state holds no memory and `rut_depth` is 0.
#[test]
fn a_following_wheel_reads_the_sinkage_the_front_wheel_left() {
    let r = mer_on("dry_sand", true);
    let input = speed(2.0);
    let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    // (x of the front wheel, its sinkage) once per step
    let mut front: Vec<(f64, f64, f64)> = Vec::new();
    let mut checked_memory = 0;
    let mut checked_middle = 0;
    let mut checked_steady = 0;
    for _ in 0..800 {
        let before = r.outputs(&st, &input).unwrap();
        let lf = before.wheels[0];
        r.step(&mut st, &input, 0.01).unwrap();
        front.push((lf.centre[0], lf.centre[1], lf.sinkage));
        let out = r.outputs(&st, &input).unwrap();
        // the left middle wheel over a point the front wheel passed
        let lm = out.wheels[1];
        if let Some(&(x, y, z)) = front
            .iter()
            .find(|(x, _, _)| (x - lm.centre[0]).abs() < 2e-3)
        {
            let _ = (x, y);
            assert!(
                lm.rut_depth >= f64::from(z as f32) * 0.98,
                "middle wheel at x = {} reads {} under it, front wheel left {z}",
                lm.centre[0],
                lm.rut_depth
            );
            checked_middle += 1;
        }
        // memory on the front wheel's track 6 cm behind it (clear of the
        // contact patch it is pressing now)
        let behind = front.len().saturating_sub(40);
        let (x, y, z) = front[behind];
        if out.wheels[0].centre[0] - x > 0.06 && out.wheels[1].centre[0] < x - 0.2 {
            let m = st.ruts.depth_at(x, y);
            // the cell holds the largest sinkage of the internal steps that
            // pressed it: the front wheel's around x (±1 cell; sampled here
            // once per 10 ms communication step of five internal steps, so
            // within 1 % of the sampled range)
            let near: Vec<f64> = front
                .iter()
                .filter(|(xf, _, _)| (xf - x).abs() < 0.03)
                .map(|f| f.2)
                .collect();
            let hi = near.iter().fold(0.0f64, |a, &b| a.max(b));
            let lo = near.iter().fold(f64::INFINITY, |a, &b| a.min(b));
            assert!(
                m <= hi * 1.01 && m >= lo * 0.99,
                "memory {m} at x = {x}, front sinkage {lo} .. {hi}"
            );
            // and, where the front wheel's sinkage was steady over those
            // ±3 cm (sampled range within 5 %), the one sinkage sampled at x
            // (the range above bounds it everywhere; while the middle wheels
            // drop into the start of the rut, 4.2-4.7 s, the front wheel's
            // sinkage swings by ±5 % within a cell)
            if hi <= 1.05 * lo {
                assert!(
                    (m - z).abs() < 0.05 * z,
                    "memory {m} vs sinkage {z} at x = {x}"
                );
                checked_steady += 1;
            }
            checked_memory += 1;
        }
    }
    assert!(checked_middle > 10, "{checked_middle}");
    assert!(checked_memory > 10, "{checked_memory}");
    assert!(checked_steady > 10, "{checked_steady}");
    let lm = r.outputs(&st, &input).unwrap().wheels[1];
    println!(
        "after 8 s: memory {} tiles, {} bytes, deepest rut {:.2} mm; middle wheel sinkage {:.2} mm over a rut of {:.2} mm",
        st.ruts.tiles.len(),
        st.ruts.bytes(),
        st.ruts.max_depth() * 1e3,
        lm.sinkage * 1e3,
        lm.rut_depth * 1e3
    );

    let r0 = mer_on("dry_sand", false);
    let mut s0 = r0.initial_state(0.0, 0.0, 0.0).unwrap();
    for _ in 0..100 {
        r0.step(&mut s0, &input, 0.01).unwrap();
    }
    assert!(!s0.ruts.is_on() && s0.ruts.tiles.is_empty());
    assert!(
        r0.outputs(&s0, &input)
            .unwrap()
            .wheels
            .iter()
            .all(|w| w.rut_depth == 0.0)
    );
}

/// Mean `(motor torque, sinkage)` of the front, middle and rear wheel pairs
/// over the last `avg` s of `total` s of straight driving at `w` rad/s.
fn straight_run(soil: &str, ruts: bool, w: f64, total: f64, avg: f64) -> [(f64, f64); 3] {
    let r = mer_on(soil, ruts);
    let input = speed(w);
    let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    let n = (total / 0.01).round() as usize;
    let n_avg = (avg / 0.01).round() as usize;
    let mut acc = [(0.0, 0.0); 3];
    for k in 0..n {
        r.step(&mut st, &input, 0.01).unwrap();
        if k + n_avg >= n {
            let out = r.outputs(&st, &input).unwrap();
            for (p, a) in acc.iter_mut().enumerate() {
                for side in [0, 3] {
                    let wo = out.wheels[side + p];
                    a.0 += wo.motor_torque / (2 * n_avg) as f64;
                    a.1 += wo.sinkage / (2 * n_avg) as f64;
                }
            }
        }
    }
    acc
}

/// The multi-pass effect on the rover (issue 12 item 5; model output):
/// straight driving on flat dry sand at 2 rad/s, with and without ruts.
/// Without memory every wheel meets virgin soil: the middle and rear wheels
/// need about the front wheels' torque (their loads differ by the lever
/// rule only). With ruts the middle and rear wheels run in the front
/// wheels' ruts and reload compacted soil (Wong's repetitive loading,
/// `contact-bekker`): they need less torque than the front wheels, and
/// less than the same wheels without memory, while the front wheels, on
/// virgin soil either way, are nearly unchanged.
#[test]
fn in_the_front_wheels_ruts_the_rear_wheels_need_less_torque() {
    let without = straight_run("dry_sand", false, 2.0, 6.0, 2.0);
    let with = straight_run("dry_sand", true, 2.0, 6.0, 2.0);
    for (name, v) in [("without ruts", without), ("with ruts", with)] {
        println!(
            "MER, dry sand, 2 rad/s, {name}: torque front/middle/rear {:.3} / {:.3} / {:.3} N m, sinkage {:.2} / {:.2} / {:.2} mm",
            v[0].0,
            v[1].0,
            v[2].0,
            v[0].1 * 1e3,
            v[1].1 * 1e3,
            v[2].1 * 1e3
        );
    }
    // front wheels: virgin soil in both runs
    assert!(
        (with[0].0 - without[0].0).abs() < 0.1 * without[0].0.abs(),
        "front torque {} vs {}",
        with[0].0,
        without[0].0
    );
    for p in [1, 2] {
        assert!(
            with[p].0 < with[0].0,
            "wheel pair {p}: {} vs front {}",
            with[p].0,
            with[0].0
        );
        assert!(
            with[p].0 < without[p].0,
            "wheel pair {p}: {} vs {} without ruts",
            with[p].0,
            without[p].0
        );
    }
}

//! The error-controlled internal step (`numerics.rtol > 0`, crate docs
//! "Step-size control"): accuracy against a fine fixed-step reference,
//! communication grid, bit-identical continuation, the `min_step` floor and
//! the parameter checks.

mod common;

use contact_bekker::{BekkerWong, BekkerWongParams};
use rover::{DriveMode, I_SPIN, Rover, RoverError, RoverInput, RoverParams, RoverState};
use terrain::Profile;

/// Largest fraction rejected / accepted asserted on rough ground.
const REJECTED_MAX: f64 = 0.02;

/// MER (test Coulomb contact, `common::rover`) from rest over a 7 cm × 0.3 m
/// bump centred at x = 0.4 m, wheels at 2 rad/s, with `numerics` set by `f`.
fn bump_rover(f: impl Fn(&mut RoverParams)) -> (Rover, RoverState) {
    let mut p = common::params("mer");
    f(&mut p);
    let r = common::rover(p, Profile::bump(0.07, 0.3, 0.4).unwrap());
    let st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    (r, st)
}

const INPUT: RoverInput = RoverInput {
    wheel: [2.0; 6],
    steering: [0.0; 4],
};

/// Runs `total` s in `call` s communication steps; the states at every call.
fn run(r: &Rover, st: &mut RoverState, call: f64, total: f64) -> Vec<RoverState> {
    let n = (total / call).round() as usize;
    (0..n)
        .map(|_| {
            r.step(st, &INPUT, call).unwrap();
            st.clone()
        })
        .collect()
}

/// The step control at mer.toml's absolute tolerances (rtol 1e-4, up to
/// 10 ms steps).
fn controlled(p: &mut RoverParams) {
    p.numerics.rtol = 1e-4;
    p.numerics.max_step = 0.01;
}

fn fixed(h: f64) -> impl Fn(&mut RoverParams) {
    move |p: &mut RoverParams| {
        p.numerics.rtol = 0.0;
        p.numerics.max_step = h;
    }
}

/// Largest chassis position and pitch-rate differences between two runs
/// sampled at the same calls.
fn max_diff(a: &[RoverState], b: &[RoverState]) -> (f64, f64) {
    let mut dp: f64 = 0.0;
    let mut dw: f64 = 0.0;
    for (x, y) in a.iter().zip(b) {
        for k in 0..3 {
            dp = dp.max((x.position[k] - y.position[k]).abs());
        }
        dw = dw.max((x.velocity[4] - y.velocity[4]).abs());
    }
    (dp, dw)
}

#[test]
fn controlled_steps_are_as_accurate_as_the_fixed_2_ms_step_over_a_bump_with_larger_steps() {
    // reference: fixed 0.25 ms steps (first order: its own error is ~1/8 of
    // the 2 ms one)
    let (r_ref, mut s_ref) = bump_rover(fixed(2.5e-4));
    let reference = run(&r_ref, &mut s_ref, 0.01, 6.0);
    let rear = r_ref.wheel_centres(&s_ref, &INPUT)[2][0];
    assert!(rear > 0.55, "every wheel crossed the bump: rear x = {rear}");
    let (r2, mut s2) = bump_rover(fixed(2e-3));
    let fixed2 = run(&r2, &mut s2, 0.01, 6.0);
    // the controlled step at mer.toml's tolerances, rtol 1e-4, max_step 10 ms
    let (rc, mut sc) = bump_rover(controlled);
    let controlled = run(&rc, &mut sc, 0.01, 6.0);
    let (dp2, dw2) = max_diff(&fixed2, &reference);
    let (dpc, dwc) = max_diff(&controlled, &reference);
    let ctl = &sc.jacobian.control;
    let mean = 6.0 / ctl.accepted as f64;
    println!(
        "vs 0.25 ms: fixed 2 ms |dpos| {dp2:e} m |dω_y| {dw2:e}; controlled |dpos| {dpc:e} m |dω_y| {dwc:e} rad/s; mean step {mean:e} s, {} rejected",
        ctl.rejected
    );
    assert!(dpc <= dp2 && dwc <= dw2, "controlled at least as accurate");
    assert!(mean > 2e-3, "and with larger steps on average: {mean}");
    assert!(ctl.rejected > 0, "the bump made the control reject steps");
}

#[test]
fn controlled_steps_end_on_the_communication_grid_and_continue_bit_identically() {
    let (r, mut st) = bump_rover(controlled);
    let states = run(&r, &mut st, 0.01, 1.0);
    for (k, s) in states.iter().enumerate() {
        // the last internal step of a call ends exactly at t0 + H
        let t0 = if k == 0 { 0.0 } else { states[k - 1].time };
        assert_eq!(s.time, t0 + 0.01);
    }
    let snapshot = st.clone();
    let text = toml::to_string(&snapshot).unwrap();
    let restored: RoverState = toml::from_str(&text).unwrap();
    assert_eq!(restored, snapshot);
    assert!(snapshot.jacobian.control.next_step > 0.0);
    let (mut a, mut b) = (st, restored);
    let ra = run(&r, &mut a, 0.01, 1.0);
    let rb = run(&r, &mut b, 0.01, 1.0);
    assert_eq!(ra, rb);
    // a different communication step gives different internal steps, but
    // the same motion to within the controlled error (< 1 mm)
    let (r2, mut s2) = bump_rover(controlled);
    let states2 = run(&r2, &mut s2, 0.0025, 1.0);
    let dx = (states2.last().unwrap().position[0] - states.last().unwrap().position[0]).abs();
    println!("10 ms vs 2.5 ms calls, controlled: |dx| = {dx:e} m");
    assert!(dx < 1e-3);
}

#[test]
fn a_step_below_min_step_ends_the_run_with_an_error_naming_it() {
    // tolerances no step can meet: the control halves down to min_step
    let (r, mut st) = bump_rover(|p| {
        controlled(p);
        p.numerics.rtol = 1e-9;
        p.numerics.atol_linear = 1e-12;
        p.numerics.atol_angular = 1e-12;
        p.numerics.atol_joint = 1e-12;
        p.numerics.atol_spin = 1e-12;
        p.numerics.min_step = 1e-5;
    });
    let mut err = None;
    for _ in 0..100 {
        if let Err(e) = r.step(&mut st, &INPUT, 0.01) {
            err = Some(e);
            break;
        }
    }
    let e = err.expect("the step control gave up");
    assert!(matches!(e, RoverError::StepTooSmall { .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("numerics.min_step = 0.00001 s"), "{msg}");
    // the state stays at the last accepted step
    assert!(st.time < 1.0 && st.position.iter().all(|v| v.is_finite()));
}

#[test]
fn step_control_parameters_are_range_checked_naming_the_parameter() {
    type Edit = fn(&mut RoverParams);
    let cases: [(&str, Edit); 4] = [
        ("numerics.rtol", |p| p.numerics.rtol = 0.5),
        ("numerics.atol_spin", |p| p.numerics.atol_spin = 0.0),
        ("numerics.min_step", |p| p.numerics.min_step = 0.02),
        ("numerics.event_step", |p| p.numerics.event_step = 0.02),
    ];
    for (name, f) in cases {
        let mut p = common::params("mer");
        f(&mut p);
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains(name), "{name}: {e}");
    }
    // absent from a parameter file: fixed steps (rtol 0), as in the MTV
    // preset; MER, the Tohoku and ED4060 default to the control at 10 ms
    // (models/rover/*.toml [numerics])
    assert_eq!(common::params("mtv").numerics.rtol, 0.0);
    for name in ["mer", "tohoku", "ed4060"] {
        let n = common::params(name).numerics;
        assert_eq!((n.rtol, n.max_step), (1e-4, 0.01), "{name}");
    }
    let text = include_str!("../../../models/rover/tohoku.toml").replace("rtol = 1e-4", "");
    let p = RoverParams::from_toml_str(&text).unwrap();
    assert_eq!(p.numerics.rtol, 0.0);
}

/// The Tohoku test bed (8 kg) on its FMU's default soil (dry sand,
/// Bekker–Wong), wheels commanded from rest to 4 rad/s, with the control at
/// mer.toml's tolerances: it used to end at t = 0.001 s below `min_step`
/// (the estimate `½(Δu − h a_prev)` shrinks only like `h · h_prev` after a
/// rejection, so the start-up's jump in acceleration was never resolved).
/// With the divided difference it falls like `h²`: the run goes on.
#[test]
fn the_tohoku_starts_on_dry_sand_with_the_control_at_mer_tolerances() {
    let mut p = common::params("tohoku");
    let mer = common::params("mer").numerics;
    p.numerics.rtol = 1e-4;
    p.numerics.max_step = 0.01;
    p.numerics.atol_linear = mer.atol_linear;
    p.numerics.atol_angular = mer.atol_angular;
    p.numerics.atol_joint = mer.atol_joint;
    p.numerics.atol_spin = mer.atol_spin;
    p.motor.mode = DriveMode::Speed;
    let soil = soil::by_key("dry_sand").unwrap().soil;
    let c = BekkerWong::new(BekkerWongParams::with_soil(soil)).unwrap();
    let r = Rover::new(p, Box::new(c), Box::new(Profile::flat(0.0).unwrap())).unwrap();
    let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    let input = RoverInput {
        wheel: [4.0; 6],
        steering: [0.0; 4],
    };
    for _ in 0..50 {
        r.step(&mut st, &input, 0.01).unwrap();
    }
    let ctl = &st.jacobian.control;
    println!(
        "Tohoku on dry sand, 0.5 s: {} accepted, {} rejected",
        ctl.accepted, ctl.rejected
    );
    assert!(
        st.velocity[I_SPIN] > 3.0,
        "the wheels spun up: {:?}",
        st.velocity
    );
}

/// MER (test Coulomb contact) on the roughest split sinusoid of the
/// robustness example (6.25 cm / 1.25 m left, 4.4 cm / 1.6 m right), 4 /
/// √2.5 rad/s, 10 s: the predictive controller on the variable-step
/// estimate with a fresh contact Jacobian rejects few steps. (The former
/// control: 1 174 rejections against 13 800 accepted steps over 40 s of
/// this run with Pacejka, a third of all attempts over the 72 runs.)
#[test]
fn on_rough_ground_the_control_rejects_few_steps() {
    let mut p = common::params("mer");
    p.numerics.rtol = 1e-4;
    p.numerics.max_step = 0.01;
    let terrain = Profile::split(
        Profile::sinusoid(0.0625, 1.25).unwrap(),
        Profile::sinusoid(0.0625 * 0.7, 1.25 * 1.3).unwrap(),
    )
    .unwrap();
    let r = common::rover(p, terrain);
    let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    let input = RoverInput {
        wheel: [4.0 / 2.5f64.sqrt(); 6],
        steering: [0.0; 4],
    };
    for _ in 0..1000 {
        r.step(&mut st, &input, 0.01).unwrap();
    }
    let ctl = &st.jacobian.control;
    let frac = ctl.rejected as f64 / ctl.accepted as f64;
    let mean = st.time / ctl.accepted as f64;
    println!(
        "rough ground, 10 s: {} accepted (mean step {mean:e} s), {} rejected ({frac:.4})",
        ctl.accepted, ctl.rejected
    );
    assert!(frac < REJECTED_MAX, "rejected fraction {frac}");
    assert!(mean > 3e-3, "mean step {mean}");
}

/// Chassis pitch, rad (Z-Y-X Euler angles of the orientation quaternion).
fn pitch(s: &RoverState) -> f64 {
    let [w, x, y, z] = s.orientation;
    (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin()
}

/// The Tohoku test bed and ED4060 with their presets' numerics (the control,
/// rtol 1e-4, max_step 10 ms, since 17 Dec 2026) over a bump scaled to the
/// wheel (0.56 r high, 2.4 r wide, centred at 3.2 r: MER's 7 cm × 0.3 m at
/// 0.4 m), test Coulomb contact, speed mode, 2 rad/s for 6 s, against a fixed
/// 0.25 ms reference. The control costs accuracy against the fixed 1 ms step
/// these presets used before (measured: Tohoku |dpos| 1.2e-4 m vs 7.6e-5 m
/// at fixed 1 ms and 1.7e-4 m at fixed 2 ms; ED4060 1.6e-3 m vs 2.3e-4 m and
/// 6.0e-4 m). The pitch rate differs most where the chassis' pitching stops
/// against the bump within a few ms (Tohoku at 0.46 s: 0.235 → 0.077 rad/s
/// in one 10 ms call): the filtered error estimate does not see that stiff
/// event, so the control places it to within its step (Tohoku 0.156 rad/s of
/// a 0.25 rad/s peak, fixed 1 ms 0.019). Asserted: the position within 0.1 %
/// of the distance driven, the pitch angle within 2 % of its range, larger
/// steps on average than 1 ms, and 10 ms and 2.5 ms calls agreeing within
/// 0.05 % of the distance driven (measured: Tohoku 56 µm of 0.54 m, ED4060
/// 1.0 mm of 2.9 m; MER's control test above asserts 1 mm over 0.25 m,
/// tests/numerics.rs 2 mm for the Tohoku's fixed 1 ms step).
#[test]
fn the_tohoku_and_ed4060_presets_control_stays_within_stated_bounds_over_a_bump() {
    for name in ["tohoku", "ed4060"] {
        let make = |f: &dyn Fn(&mut RoverParams)| {
            let mut p = common::params(name);
            p.motor.mode = DriveMode::Speed;
            f(&mut p);
            let r0 = p.geometry.wheel_radius;
            let r = common::rover(p, Profile::bump(0.56 * r0, 2.4 * r0, 3.2 * r0).unwrap());
            let st = r.initial_state(0.0, 0.0, 0.0).unwrap();
            (r, st, r0)
        };
        let (r_ref, mut s_ref, r0) = make(&fixed(2.5e-4));
        let x0 = s_ref.position[0];
        let reference = run(&r_ref, &mut s_ref, 0.01, 6.0);
        let rear = r_ref.wheel_centres(&s_ref, &INPUT)[2][0];
        assert!(
            rear > 4.4 * r0,
            "{name}: every wheel crossed the bump: rear x = {rear}"
        );
        let distance = s_ref.position[0] - x0;
        let peak = reference
            .iter()
            .fold(0.0f64, |m, s| m.max(s.velocity[4].abs()));
        let range = reference.iter().fold(0.0f64, |m, s| m.max(pitch(s)))
            - reference.iter().fold(0.0f64, |m, s| m.min(pitch(s)));
        let dpitch = |a: &[RoverState]| {
            a.iter()
                .zip(&reference)
                .fold(0.0f64, |m, (x, y)| m.max((pitch(x) - pitch(y)).abs()))
        };
        let (r1, mut s1, _) = make(&fixed(1e-3));
        let run1 = run(&r1, &mut s1, 0.01, 6.0);
        let (dp1, dw1) = max_diff(&run1, &reference);
        let (r2, mut s2, _) = make(&fixed(2e-3));
        let run2 = run(&r2, &mut s2, 0.01, 6.0);
        let (dp2, dw2) = max_diff(&run2, &reference);
        let (rc, mut sc, _) = make(&|_: &mut RoverParams| {});
        assert_eq!(
            rc.params().numerics.rtol,
            1e-4,
            "{name}: the preset's control"
        );
        let ctl_run = run(&rc, &mut sc, 0.01, 6.0);
        let (dpc, dwc) = max_diff(&ctl_run, &reference);
        let (da1, da2, dac) = (dpitch(&run1), dpitch(&run2), dpitch(&ctl_run));
        let ctl = &sc.jacobian.control;
        let mean = 6.0 / ctl.accepted as f64;
        let mut sq = rc.initial_state(0.0, 0.0, 0.0).unwrap();
        let quarter = run(&rc, &mut sq, 0.0025, 6.0);
        let dx = (quarter.last().unwrap().position[0] - ctl_run.last().unwrap().position[0]).abs();
        println!(
            "{name}, {distance:.3} m, pitch range {range:.4} rad, peak pitch rate {peak:.3} rad/s; vs 0.25 ms |dpos| m / |dpitch| rad / |dω_y| rad/s: fixed 1 ms {dp1:.2e} / {da1:.2e} / {dw1:.2e}; fixed 2 ms {dp2:.2e} / {da2:.2e} / {dw2:.2e}; controlled {dpc:.2e} / {dac:.2e} / {dwc:.2e}, mean step {mean:.2e} s, {} rejected; 10 ms vs 2.5 ms calls |dx| {dx:.2e} m",
            ctl.rejected
        );
        assert!(
            dpc <= 1e-3 * distance,
            "{name}: position {dpc} m over {distance} m"
        );
        assert!(
            dac <= 0.02 * range,
            "{name}: pitch {dac} rad of a {range} rad range"
        );
        assert!(mean > 1e-3, "{name}: with larger steps on average: {mean}");
        assert!(dx < 5e-4 * distance, "{name}: 10 ms vs 2.5 ms calls {dx} m");
    }
}

#[test]
fn the_controlled_step_reuses_the_jacobian_on_the_flat_and_stays_as_accurate_over_a_bump() {
    // reference: fixed 0.25 ms steps, as above
    let (r_ref, mut s_ref) = bump_rover(fixed(2.5e-4));
    let reference = run(&r_ref, &mut s_ref, 0.01, 6.0);
    let with_reuse = |n: u32| {
        move |p: &mut RoverParams| {
            controlled(p);
            p.numerics.jacobian_reuse = n;
        }
    };
    let (rf, mut sf) = bump_rover(with_reuse(1));
    let fresh = run(&rf, &mut sf, 0.01, 6.0);
    let (rr, mut sr) = bump_rover(with_reuse(10));
    let reused = run(&rr, &mut sr, 0.01, 6.0);
    let (dpf, dwf) = max_diff(&fresh, &reference);
    let (dpr, dwr) = max_diff(&reused, &reference);
    let oldest = reused.iter().map(|s| s.jacobian.age).max().unwrap();
    println!(
        "vs 0.25 ms: fresh |dpos| {dpf:e} m |dω_y| {dwf:e}; reused |dpos| {dpr:e} m |dω_y| {dwr:e}; oldest Jacobian {oldest} steps; rejected {} / {}",
        sf.jacobian.control.rejected, sr.jacobian.control.rejected
    );
    // with jacobian_reuse = 1 no state keeps one
    assert!(fresh.iter().all(|s| s.jacobian.damping.is_empty()));
    // the flat approach and run-out reuse it up to jacobian_reuse steps
    assert_eq!(oldest, 10, "a Jacobian served 10 steps");
    // and the bump is crossed as accurately (within 20 % of the fresh
    // Jacobian's error against the reference, which is itself small)
    assert!(
        dpr <= 1.2 * dpf && dwr <= 1.2 * dwf,
        "reuse as accurate as fresh"
    );
    assert!(
        sr.jacobian.control.rejected <= sf.jacobian.control.rejected + 5,
        "and rejects about as few steps"
    );
}

/// ED4060 on Pacejka tarmac at rest, motors off (torque mode, no torque), on
/// a 7.5 cm × 2 m sinusoid: it rolls slowly down the slope, `numerics` set
/// by `f`; the chassis x every 10 ms over 6 s.
fn parked_ed4060(f: impl Fn(&mut RoverParams)) -> Vec<f64> {
    use contact::NormalCompliance;
    use contact_pacejka::{Pacejka, PacejkaParams};
    let mut p = common::params("ed4060");
    p.motor.mode = DriveMode::Torque;
    f(&mut p);
    let law = Pacejka::new(PacejkaParams {
        compliance: NormalCompliance {
            stiffness: p.contact.stiffness,
            damping: p.contact.damping,
        },
        ..PacejkaParams::default()
    })
    .unwrap();
    let r = Rover::new(
        p,
        Box::new(law),
        Box::new(Profile::sinusoid(0.075, 2.0).unwrap()),
    )
    .unwrap();
    let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    let off = RoverInput::default();
    (0..600)
        .map(|_| {
            r.step(&mut st, &off, 0.01).unwrap();
            st.position[0]
        })
        .collect()
}

#[test]
fn a_parked_rover_creeps_down_a_slope_as_with_a_fresh_jacobian() {
    let reference = parked_ed4060(fixed(1e-3));
    let err = |n: u32| {
        let x = parked_ed4060(move |p| {
            controlled(p);
            p.numerics.jacobian_reuse = n;
        });
        x.iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let (fresh, reused) = (err(1), err(5));
    println!(
        "parked ED4060, |x - x_ref| over 6 s: fresh {fresh:e} m, reused {reused:e} m; moved {:e} m",
        reference[599] - reference[0]
    );
    assert!(
        reused <= 1.2 * fresh + 1e-4,
        "as accurate as a fresh Jacobian"
    );
}

/// The kept iteration matrix (crate docs, "The kept iteration matrix"): the
/// MER over the bump (flat approach and run-out, where the joints hold
/// still, and the bump, where they do not) with the default
/// `numerics.iteration_joint_tolerance` against 0 (`A` formed at every
/// step, the former step), both against the fixed 0.25 ms reference; and
/// the parked ED4060 creeping down a slope (joints moving slowly).
#[test]
fn the_kept_iteration_matrix_changes_results_far_below_the_step_error() {
    let reference = {
        let (r, mut s) = bump_rover(fixed(2.5e-4));
        run(&r, &mut s, 0.01, 6.0)
    };
    let with_tol = |tol: f64| {
        move |p: &mut RoverParams| {
            controlled(p);
            p.numerics.iteration_joint_tolerance = tol;
        }
    };
    let (r0, mut s0) = bump_rover(with_tol(0.0));
    let formed = run(&r0, &mut s0, 0.01, 6.0);
    let (rk, mut sk) = bump_rover(with_tol(1e-6));
    let kept = run(&rk, &mut sk, 0.01, 6.0);
    assert!(
        formed
            .iter()
            .all(|s| s.jacobian.iteration.matrix.is_empty())
    );
    let keeping = kept
        .iter()
        .filter(|s| s.jacobian.iteration.matrix.len() == 15 * 15)
        .count();
    let (dp0, dw0) = max_diff(&formed, &reference);
    let (dpk, dwk) = max_diff(&kept, &reference);
    let (dp, dw) = max_diff(&kept, &formed);
    println!(
        "bump, vs 0.25 ms: formed |dpos| {dp0:e} m |dω_y| {dw0:e}; kept |dpos| {dpk:e} m |dω_y| {dwk:e}; \
         kept vs formed |dpos| {dp:e} m |dω_y| {dw:e}; {keeping} of {} states keep A; rejected {} / {}",
        kept.len(),
        s0.jacobian.control.rejected,
        sk.jacobian.control.rejected
    );
    // where the joints hold still (before the bump, and once its swing has
    // died down) states keep it: 79 of the 600
    assert!(keeping >= 50, "{keeping} states keep an iteration matrix");
    // the two runs differ by far less than either differs from the reference
    assert!(dp <= 1e-3 * dp0 && dw <= 1e-3 * dw0, "kept vs formed");
    assert_eq!(sk.jacobian.control.rejected, s0.jacobian.control.rejected);

    let creep = |tol: f64| parked_ed4060(with_tol(tol));
    let (x0, xk) = (creep(0.0), creep(1e-6));
    let ref_1ms = parked_ed4060(fixed(1e-3));
    let worst = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let (e0, ek, d) = (worst(&x0, &ref_1ms), worst(&xk, &ref_1ms), worst(&xk, &x0));
    println!(
        "parked ED4060, |x - x_ref(1 ms)|: formed {e0:e} m, kept {ek:e} m; kept vs formed {d:e} m"
    );
    assert!(d <= 1e-3 * e0, "kept vs formed on the creep");
}

/// A state that keeps an iteration matrix continues bit for bit on a new
/// rover (whose factorization cache is empty) as on the one that made it,
/// and after a serde round trip.
#[test]
fn a_kept_iteration_matrix_continues_bit_identically_on_another_rover() {
    let make = || {
        let mut p = common::params("mer");
        controlled(&mut p);
        common::rover(p, Profile::flat(0.0).unwrap())
    };
    let (a, b) = (make(), make());
    let mut st = a.initial_state(0.0, 0.0, 0.0).unwrap();
    for _ in 0..100 {
        a.step(&mut st, &INPUT, 0.01).unwrap();
    }
    assert_eq!(st.jacobian.iteration.matrix.len(), 15 * 15);
    let bytes = postcard::to_allocvec(&st).unwrap();
    let mut on_b: RoverState = postcard::from_bytes(&bytes).unwrap();
    let mut on_a = st.clone();
    for _ in 0..100 {
        a.step(&mut on_a, &INPUT, 0.01).unwrap();
        b.step(&mut on_b, &INPUT, 0.01).unwrap();
        assert!(on_a.same_bits(&on_b), "t = {}", on_a.time);
    }
}

/// MER (test Coulomb contact) from rest at 2 rad/s on `terrain` with the
/// control (rtol 1e-4) up to `max_step`, run `total` s in `call` s calls:
/// the final state.
fn long_call_run(terrain: Profile, max_step: f64, call: f64, total: f64) -> RoverState {
    let mut p = common::params("mer");
    controlled(&mut p);
    p.numerics.max_step = max_step;
    let r = common::rover(p, terrain);
    let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    run(&r, &mut st, call, total);
    st
}

/// Fixed 0.25 ms steps (the reference of the tests above) at 10 ms calls.
fn fine_run(terrain: Profile, total: f64) -> RoverState {
    let mut p = common::params("mer");
    fixed(2.5e-4)(&mut p);
    let r = common::rover(p, terrain);
    let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    run(&r, &mut st, 0.01, total);
    st
}

/// `numerics.max_step` above 10 ms ([`rover::MAX_CONTROLLED_STEP`]): at
/// 100 ms calls the controlled step grows past 10 ms where the ground lets
/// it, and the run stays as close to the fine reference (fixed 0.25 ms) as
/// with the 10 ms bound at the same calls: on the flat and on a 2 cm / 1 m
/// sinusoid (10 s from rest), and over the 7 cm bump (6 s).
///
/// Measured (18 Dec 2026; x error against the reference, the 10 ms bound's
/// in brackets): flat 294 / 202 steps at `max_step` 50 / 100 ms against
/// 1069, 1.04e-3 m [0.97e-3]; sinusoid 301 / 253 against 1071, 0.70e-3 /
/// 0.31e-3 m [0.86e-3], pitch rate 1.3e-3 / 3.1e-3 rad/s off at the end
/// [0.08e-3] (the rate swings by ±0.2 rad/s there); bump 720 / 780 against
/// 901, 0.04e-3 / 0.10e-3 m [0.71e-3]. Most of the steps on the flat are
/// the first second's (the wheels spun up from rest): from 2 s on, one step
/// per call.
#[test]
fn at_100_ms_calls_the_controlled_step_grows_past_10_ms_as_accurate_as_at_the_10_ms_bound() {
    for (name, terrain, total, fewer) in [
        ("flat", Profile::flat(0.0).unwrap(), 10.0, 0.4),
        (
            "sinusoid 2 cm / 1 m",
            Profile::sinusoid(0.02, 1.0).unwrap(),
            10.0,
            0.4,
        ),
        ("bump", Profile::bump(0.07, 0.3, 0.4).unwrap(), 6.0, 0.9),
    ] {
        let fine = fine_run(terrain.clone(), total);
        let bound = long_call_run(terrain.clone(), 0.01, 0.1, total);
        let err = |s: &RoverState| (s.position[0] - fine.position[0]).abs();
        for max_step in [0.05, rover::MAX_CONTROLLED_STEP] {
            let st = long_call_run(terrain.clone(), max_step, 0.1, total);
            let (n, n_bound) = (
                st.jacobian.control.accepted,
                bound.jacobian.control.accepted,
            );
            let d_rate = (st.velocity[4] - fine.velocity[4]).abs();
            println!(
                "{name}, max_step {max_step}: {n} steps (10 ms bound {n_bound}), x error {:.2e} m \
                 (10 ms bound {:.2e}), pitch rate {d_rate:.2e} rad/s off",
                err(&st),
                err(&bound)
            );
            assert!(
                (n as f64) < fewer * n_bound as f64,
                "{name}, max_step {max_step}: {n} steps, not fewer than {fewer} × {n_bound}"
            );
            assert!(
                err(&st) <= 1.5 * err(&bound) && err(&st) < 2e-3,
                "{name}, max_step {max_step}: x {:.3e} m off the reference, the 10 ms bound {:.3e}",
                err(&st),
                err(&bound)
            );
            assert!(
                d_rate < 5e-3,
                "{name}, max_step {max_step}: pitch rate {d_rate:e} rad/s off"
            );
        }
    }
}

#[test]
fn max_step_is_bounded_by_10_ms_with_fixed_steps_and_by_100_ms_under_the_control() {
    let check = |rtol: f64, max_step: f64| {
        let mut p = common::params("mer");
        p.numerics.rtol = rtol;
        p.numerics.max_step = max_step;
        p.validate().map_err(|e| e.to_string())
    };
    for (rtol, ok, refused, bound) in [(0.0, 0.01, 0.02, "0.01 s"), (1e-4, 0.1, 0.2, "0.1 s")] {
        assert!(
            check(rtol, ok).is_ok(),
            "rtol {rtol}: max_step {ok} allowed"
        );
        let e = check(rtol, refused).unwrap_err();
        assert!(
            e.contains("numerics.max_step")
                && e.contains(&refused.to_string())
                && e.contains(bound),
            "rtol {rtol}: {e}"
        );
    }
    assert_eq!(
        (rover::MAX_FIXED_STEP, rover::MAX_CONTROLLED_STEP),
        (0.01, 0.1)
    );
}

/// The six wheels' normal forces after every `call` s of 10 s from rest
/// (MER, test Coulomb contact, 2 rad/s) on `terrain`, with `numerics` set
/// by `f`; also the accepted internal steps.
fn wheel_loads(terrain: &Profile, call: f64, f: impl Fn(&mut RoverParams)) -> (Vec<[f64; 6]>, u64) {
    let mut p = common::params("mer");
    f(&mut p);
    let r = common::rover(p, terrain.clone());
    let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    let loads = run(&r, &mut st, call, 10.0)
        .iter()
        .map(|s| {
            let o = r.outputs(s, &INPUT).unwrap();
            std::array::from_fn(|i| o.wheels[i].normal_force)
        })
        .collect();
    (loads, st.jacobian.control.accepted)
}

/// The largest difference of any wheel's load at any call from the
/// reference's, as a share of the reference's mean wheel load.
fn load_deviation(run: &[[f64; 6]], reference: &[[f64; 6]]) -> f64 {
    let mean =
        reference.iter().flatten().map(|f| f.abs()).sum::<f64>() / (6 * reference.len()) as f64;
    run.iter()
        .zip(reference)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max)
        / mean
}

/// `numerics.load_tolerance` (crate docs, "Steps past 10 ms"): at 100 ms
/// calls on the 2 cm / 1 m sinusoid a `max_step` of 100 ms drives the
/// distance but shifts the wheel loads (the steps' linearization misses the
/// ground's curvature); the curvature limit keeps them, with fewer steps
/// than the 10 ms bound, and on the flat (no curvature) it changes nothing,
/// bit for bit. The reference: fixed 1 ms steps at 100 ms calls.
///
/// Measured (18 Dec 2026, nineteenth pass of issue 10; test Coulomb
/// contact): without the limit the loads are off by 57.5 % of the mean
/// wheel load; with 0.02 by 3.4 % in 667 steps (the 10 ms bound: 1.5 % in
/// 1071); with 0.05 by 6.6 % in 495.
#[test]
fn the_curvature_limit_keeps_the_wheel_loads_of_long_steps_on_undulating_ground() {
    let waves = Profile::sinusoid(0.02, 1.0).unwrap();
    let long = |tol: f64| {
        move |p: &mut RoverParams| {
            controlled(p);
            p.numerics.max_step = rover::MAX_CONTROLLED_STEP;
            p.numerics.load_tolerance = tol;
        }
    };
    let (fine, _) = wheel_loads(&waves, 0.1, fixed(1e-3));
    let (bound, n_bound) = wheel_loads(&waves, 0.1, controlled);
    let (off, _) = wheel_loads(&waves, 0.1, long(0.0));
    let (kept, n_kept) = wheel_loads(&waves, 0.1, long(0.02));
    let (loose, n_loose) = wheel_loads(&waves, 0.1, long(0.05));
    let dev = |r: &[[f64; 6]]| load_deviation(r, &fine);
    println!(
        "wheel loads off the fixed 1 ms run by: 10 ms bound {:.2} % ({n_bound} steps), max_step 100 ms \
         {:.2} %, with load_tolerance 0.02 {:.2} % ({n_kept} steps), 0.05 {:.2} % ({n_loose} steps)",
        dev(&bound) * 100.0,
        dev(&off) * 100.0,
        dev(&kept) * 100.0,
        dev(&loose) * 100.0
    );
    assert!(
        dev(&off) > 0.3,
        "without the limit the loads are off: {}",
        dev(&off)
    );
    assert!(dev(&kept) < 0.05, "load_tolerance 0.02: {}", dev(&kept));
    assert!(dev(&loose) < 0.10, "load_tolerance 0.05: {}", dev(&loose));
    assert!(
        (n_kept as f64) < 0.75 * n_bound as f64 && n_loose < n_kept,
        "steps: {n_kept} (0.02), {n_loose} (0.05), the 10 ms bound {n_bound}"
    );
    let flat = Profile::flat(0.0).unwrap();
    let (a, _) = wheel_loads(&flat, 0.1, long(0.0));
    let (b, _) = wheel_loads(&flat, 0.1, long(0.02));
    assert!(
        a.iter()
            .flatten()
            .zip(b.iter().flatten())
            .all(|(x, y)| x.to_bits() == y.to_bits()),
        "on the flat the limit changed the run"
    );
}

#[test]
fn load_tolerance_is_refused_outside_0_1_and_with_fixed_steps() {
    let check = |rtol: f64, tol: f64| {
        let mut p = common::params("mer");
        p.numerics.rtol = rtol;
        p.numerics.load_tolerance = tol;
        p.validate().map_err(|e| e.to_string())
    };
    assert!(check(1e-4, 0.0).is_ok() && check(1e-4, 1.0).is_ok() && check(0.0, 0.0).is_ok());
    for (rtol, tol, rule) in [
        (1e-4, -0.01, "0 <= load_tolerance <= 1"),
        (1e-4, 1.5, "0 <= load_tolerance <= 1"),
        (1e-4, f64::NAN, "0 <= load_tolerance <= 1"),
        (0.0, 0.02, "with fixed steps"),
    ] {
        let e = check(rtol, tol).unwrap_err();
        assert!(
            e.contains("numerics.load_tolerance")
                && e.contains(&tol.to_string())
                && e.contains(rule),
            "rtol {rtol}, load_tolerance {tol}: {e}"
        );
    }
}

/// The curvature limit reads the last step's ground geometry from the state
/// (`StepControl::step_geometry`): a run continued from a clone or from the
/// state serialized (postcard, as the FMU's state) is bit for bit the
/// original; one continued with that geometry cleared is not (the geometry
/// is what the next step's limit is computed from; without it the next step
/// goes uncapped).
#[test]
fn the_curvature_limit_continues_bit_for_bit_from_a_saved_state() {
    let mut p = common::params("mer");
    controlled(&mut p);
    p.numerics.max_step = rover::MAX_CONTROLLED_STEP;
    p.numerics.load_tolerance = 0.02;
    let r = common::rover(p, Profile::sinusoid(0.02, 1.0).unwrap());
    let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    run(&r, &mut st, 0.1, 2.0);
    let bytes = postcard::to_allocvec(&st).unwrap();
    let mut restored: RoverState = postcard::from_bytes(&bytes).unwrap();
    let mut cloned = st.clone();
    let mut cleared = st.clone();
    assert_eq!(cleared.jacobian.control.step_geometry.len(), 12 * 3 + 6 * 3);
    cleared.jacobian.control.step_geometry.clear();
    for s in [&mut st, &mut restored, &mut cloned, &mut cleared] {
        run(&r, s, 0.1, 1.0);
    }
    assert!(st.same_bits(&restored) && st.same_bits(&cloned));
    assert!(
        !st.same_bits(&cleared),
        "the kept geometry made no difference"
    );
}

//! The outputs' evaluation, kept for the next internal step (`Rover::outputs`
//! and the evaluation cache of `model.rs`): stepping with outputs after every
//! communication step gives the same states bit for bit as stepping without
//! them, costs no contact evaluations of its own, and a state or input that
//! is not the one the evaluation was made at never uses it.

mod common;

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use contact::{ContactError, ContactInput, ContactModel, ContactOutput};
use rover::{Rover, RoverInput, RoverState};
use terrain::Profile;

/// The test Coulomb law, counting its evaluations (shared counter).
#[derive(Debug)]
struct Counted {
    law: common::TestCoulomb,
    calls: Arc<AtomicUsize>,
}

impl ContactModel for Counted {
    fn name(&self) -> &str {
        "counted-test-coulomb"
    }
    fn evaluate(&self, input: &ContactInput) -> Result<ContactOutput, ContactError> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        self.law.evaluate(input)
    }
}

/// MER on a 5 cm / 1 m sinusoid (contacts move, so the contact Jacobian is
/// formed again now and then), with a counter of contact-law calls: the
/// parameter file's step-size control.
fn counted_mer() -> (Rover, Arc<AtomicUsize>) {
    counted_mer_with(false)
}

/// [`counted_mer`], with `fixed`: fixed 2 ms steps (`numerics.rtol = 0`),
/// where the state keeps the contact Jacobian and reuses it.
fn counted_mer_with(fixed: bool) -> (Rover, Arc<AtomicUsize>) {
    let mut p = common::params("mer");
    assert!(p.numerics.rtol > 0.0, "mer.toml's default is the control");
    if fixed {
        p.numerics.rtol = 0.0;
        p.numerics.max_step = 0.002;
    }
    let calls = Arc::new(AtomicUsize::new(0));
    let law = Counted {
        law: common::TestCoulomb::from_params(&p),
        calls: Arc::clone(&calls),
    };
    let r = Rover::new(
        p,
        Box::new(law),
        Box::new(Profile::sinusoid(0.05, 1.0).unwrap()),
    )
    .unwrap();
    (r, calls)
}

fn drive() -> RoverInput {
    RoverInput {
        wheel: [3.0, 2.5, 3.0, 3.5, 3.0, 2.0],
        steering: [0.05, 0.0, -0.05, 0.0],
    }
}

const STEPS: usize = 150;

#[test]
fn outputs_after_every_step_change_no_state_and_cost_no_contact_evaluation() {
    for fixed in [false, true] {
        outputs_change_no_state_and_cost_no_contact_evaluation(fixed);
    }
}

fn outputs_change_no_state_and_cost_no_contact_evaluation(fixed: bool) {
    let counted_mer = || counted_mer_with(fixed);
    let input = drive();
    // without outputs
    let (bare, bare_calls) = counted_mer();
    let mut a = bare.initial_state(0.0, 0.0, 0.0).unwrap();
    let mut states = Vec::new();
    bare_calls.store(0, Ordering::Relaxed);
    for _ in 0..STEPS {
        bare.step(&mut a, &input, 0.01).unwrap();
        states.push(a.clone());
    }
    let n_bare = bare_calls.load(Ordering::Relaxed);

    // with outputs at the start and after every step (as the FMU does)
    let (with, with_calls) = counted_mer();
    let mut b = with.initial_state(0.0, 0.0, 0.0).unwrap();
    with_calls.store(0, Ordering::Relaxed);
    let mut outputs = vec![with.outputs(&b, &input).unwrap()];
    for s in &states {
        with.step(&mut b, &input, 0.01).unwrap();
        assert!(b.same_bits(s), "state at t = {} differs", s.time);
        assert_eq!(&b, s);
        outputs.push(with.outputs(&b, &input).unwrap());
    }
    let n_with = with_calls.load(Ordering::Relaxed);
    // at most one evaluation more than the bare run: the one at the end
    // state (12 contact slots, each with 5 finite-difference probes if the
    // Jacobian is formed there); outputs evaluated apart would cost at
    // least 6 calls (six wheels on the ground) per step
    assert!(
        n_with <= n_bare + 12 * 6,
        "{n_with} contact evaluations with outputs against {n_bare} without"
    );

    // the same outputs asked again, of a copy of the state restored through
    // serde into a rover whose cache holds another state: identical
    let text = toml::to_string(&states[STEPS / 2]).unwrap();
    let restored: RoverState = toml::from_str(&text).unwrap();
    let (other, _) = counted_mer();
    other.outputs(&states[0], &input).unwrap();
    assert_eq!(
        other.outputs(&restored, &input).unwrap(),
        outputs[STEPS / 2 + 1]
    );

    // outputs asked with another input than the step's: the next step must
    // evaluate again (the counter sees those evaluations, so it can tell)
    let (miss, miss_calls) = counted_mer();
    let mut c = miss.initial_state(0.0, 0.0, 0.0).unwrap();
    let other_input = RoverInput {
        wheel: [1.0; 6],
        steering: [0.0; 4],
    };
    miss_calls.store(0, Ordering::Relaxed);
    for s in &states {
        miss.step(&mut c, &input, 0.01).unwrap();
        assert_eq!(&c, s);
        miss.outputs(&c, &other_input).unwrap();
    }
    let n_miss = miss_calls.load(Ordering::Relaxed);
    assert!(
        n_miss >= n_bare + 6 * STEPS,
        "{n_miss} contact evaluations with outputs at another input, {n_bare} without"
    );
}

#[test]
fn a_changed_restored_or_other_input_state_never_uses_the_kept_evaluation() {
    for fixed in [false, true] {
        changed_restored_or_other_input_never_uses_the_kept_evaluation(fixed);
    }
}

fn changed_restored_or_other_input_never_uses_the_kept_evaluation(fixed: bool) {
    let counted_mer = || counted_mer_with(fixed);
    let input = drive();
    let (r, _) = counted_mer();
    let mut st = r.initial_state(0.0, 0.0, 0.0).unwrap();
    for _ in 0..60 {
        r.step(&mut st, &input, 0.01).unwrap();
    }
    let early = st.clone();
    for _ in 0..40 {
        r.step(&mut st, &input, 0.01).unwrap();
    }
    // the reference: a fresh rover for every question (nothing kept)
    let fresh = || counted_mer().0;

    // (a) a state changed after its outputs were evaluated
    let o = r.outputs(&st, &input).unwrap();
    let mut changed = st.clone();
    changed.velocity[0] += 1e-3;
    let oc = r.outputs(&changed, &input).unwrap();
    assert_ne!(oc.kinetic_energy, o.kinetic_energy);
    assert_eq!(oc, fresh().outputs(&changed, &input).unwrap());

    // (b) an earlier state restored after the outputs of a later one: the
    // continuation equals a fresh rover's from the same state
    r.outputs(&st, &input).unwrap();
    let mut x = early.clone();
    let mut y = early.clone();
    let f = fresh();
    for _ in 0..20 {
        r.step(&mut x, &input, 0.01).unwrap();
        f.step(&mut y, &input, 0.01).unwrap();
    }
    assert!(x.same_bits(&y));

    // (c) outputs at the state with input A, then a step with input B
    let b_input = RoverInput {
        wheel: [-1.0, 0.5, 2.0, 0.0, 4.0, 1.0],
        steering: [0.2, 0.1, -0.2, 0.0],
    };
    r.outputs(&st, &input).unwrap();
    let mut x = st.clone();
    let mut y = st.clone();
    r.step(&mut x, &b_input, 0.01).unwrap();
    fresh().step(&mut y, &b_input, 0.01).unwrap();
    assert!(x.same_bits(&y));

    // (d) an input that differs from the kept one only in the sign of a zero
    let mut minus_zero = input;
    minus_zero.steering[1] = -0.0;
    r.outputs(&st, &input).unwrap();
    let mut x = st.clone();
    let mut y = st.clone();
    r.step(&mut x, &minus_zero, 0.01).unwrap();
    fresh().step(&mut y, &minus_zero, 0.01).unwrap();
    assert!(x.same_bits(&y));

    // (e) two steps from one state after its outputs (a host that steps,
    // restores the state with fmi2SetFMUstate and steps again): the first
    // takes the kept evaluation, the second evaluates again, and both
    // equal a fresh rover's step
    r.outputs(&st, &input).unwrap();
    let (mut x, mut y, mut z) = (st.clone(), st.clone(), st.clone());
    r.step(&mut x, &input, 0.01).unwrap();
    r.step(&mut y, &input, 0.01).unwrap();
    fresh().step(&mut z, &input, 0.01).unwrap();
    assert!(x.same_bits(&z) && y.same_bits(&z));
}

#[test]
fn copy_from_equals_a_clone_and_same_bits_sees_every_field() {
    let input = drive();
    // the step-size control keeps its contact Jacobian transposed, with the
    // contact normals it was formed at (mer.toml: jacobian_reuse = 10);
    // fixed steps keep theirs column-major and no normals; the copy and the
    // comparison below must carry both
    let (controlled, _) = counted_mer();
    let start = controlled.initial_state(0.0, 0.0, 0.0).unwrap();
    let mut st = start.clone();
    for _ in 0..5 {
        controlled.step(&mut st, &input, 0.01).unwrap();
    }
    assert_eq!(st.jacobian.damping.len(), 15 * 15);
    assert!(st.jacobian.transposed && st.jacobian.normal.len() == 36);
    assert!(st.jacobian.control.accepted >= 5);
    let mut dst = start.clone();
    dst.copy_from(&st);
    assert!(dst == st && dst.same_bits(&st));
    type Change = fn(&mut RoverState);
    // ... and the iteration matrix it keeps with its Jacobian where the
    // joints hold still (flat ground, after the first steps from rest)
    let p = common::params("mer");
    let law = common::TestCoulomb::from_params(&p);
    let flat = Rover::new(p, Box::new(law), Box::new(Profile::flat(0.0).unwrap())).unwrap();
    let mut st = flat.initial_state(0.0, 0.0, 0.0).unwrap();
    let straight = RoverInput {
        wheel: [2.0; 6],
        steering: [0.0; 4],
    };
    for _ in 0..100 {
        flat.step(&mut st, &straight, 0.01).unwrap();
    }
    assert_eq!(
        st.jacobian.iteration.matrix.len(),
        15 * 15,
        "t = {}",
        st.time
    );
    assert!(st.jacobian.iteration.step > 0.0);
    let mut dst = start.clone();
    dst.copy_from(&st);
    assert!(dst == st && dst.same_bits(&st));
    let kept: [(&str, Change); 7] = [
        ("jacobian.normal", |s| s.jacobian.normal[7] += 1e-12),
        ("jacobian.transposed", |s| s.jacobian.transposed = false),
        ("iteration.matrix", |s| {
            s.jacobian.iteration.matrix.make_mut()[16] += 1e-12
        }),
        ("iteration.joints", |s| {
            s.jacobian.iteration.joints[1] += 1e-12
        }),
        ("iteration.steer", |s| s.jacobian.iteration.steer[2] = -0.0),
        ("iteration.damping", |s| {
            s.jacobian.iteration.damping[9] += 1e-12
        }),
        ("iteration.step", |s| s.jacobian.iteration.step += 1e-15),
    ];
    for (what, change) in kept {
        let mut other = st.clone();
        change(&mut other);
        assert!(!st.same_bits(&other) && !other.same_bits(&st), "{what}");
    }
    let (r, _) = counted_mer_with(true);
    let fresh = r.initial_state(0.0, 0.0, 0.0).unwrap();
    let mut st = fresh.clone();
    for _ in 0..5 {
        r.step(&mut st, &input, 0.01).unwrap();
    }
    assert_eq!(st.jacobian.damping.len(), 15 * 15);
    let mut dst = fresh.clone();
    dst.copy_from(&st);
    assert_eq!(dst, st);
    assert!(dst.same_bits(&st) && st.same_bits(&dst));
    dst.copy_from(&fresh);
    assert_eq!(dst, fresh);
    assert!(!dst.same_bits(&st));

    // one field changed at a time: never the same bits
    let changes: [(&str, Change); 20] = [
        ("time", |s| s.time += 1e-12),
        ("position", |s| s.position[2] += 1e-12),
        ("orientation", |s| s.orientation[1] = -s.orientation[1]),
        ("differential", |s| s.differential += 1e-12),
        ("bogie", |s| s.bogie[1] += 1e-12),
        ("spin_angle", |s| s.spin_angle[5] += 1e-9),
        ("velocity", |s| s.velocity[14] += 1e-12),
        ("motor_integral", |s| s.motor_integral[0] += 1e-12),
        ("jacobian.damping", |s| {
            s.jacobian.damping.make_mut()[17] += 1.0
        }),
        ("jacobian.stiffness", |s| {
            s.jacobian.stiffness.make_mut()[3] += 1.0
        }),
        ("jacobian.age", |s| s.jacobian.age += 1),
        ("jacobian.pattern", |s| s.jacobian.pattern ^= 1),
        ("jacobian.normal_force", |s| {
            s.jacobian.normal_force[0] += 1.0
        }),
        ("jacobian.speed", |s| s.jacobian.speed.push(0.0)),
        ("control.next_step", |s| {
            s.jacobian.control.next_step += 1e-3
        }),
        ("control.accel", |s| s.jacobian.control.accel[2] += 1.0),
        ("control.has_accel", |s| {
            s.jacobian.control.has_accel = !s.jacobian.control.has_accel
        }),
        ("control.pattern", |s| s.jacobian.control.pattern ^= 2),
        ("control.accepted", |s| s.jacobian.control.accepted += 1),
        ("control.rejected", |s| s.jacobian.control.rejected += 1),
    ];
    for (what, change) in changes {
        let mut other = st.clone();
        change(&mut other);
        assert!(!st.same_bits(&other), "{what}");
        assert!(!other.same_bits(&st), "{what}");
    }
    // -0 against 0 (equal under ==, not the same bits)
    let mut zero = st.clone();
    zero.bogie = [0.0, 0.0];
    let mut minus = zero.clone();
    minus.bogie[0] = -0.0;
    assert_eq!(zero, minus);
    assert!(!zero.same_bits(&minus));
}

//! Bounded and finite: a non-finite computed value never leaves the layer
//! under fmi2OK (fmi2Discard for a step, keeping the last good outputs;
//! fmi2Error at initialization), a model that cannot start answers
//! fmi2Error (not fmi2Discard), and the work budget of one call.

mod common;

use common::*;
use fmi2::ffi::*;
use fmi2::{ModelError, api};

type M = Oscillator;

fn status_real(h: &Host) -> f64 {
    let mut last = -1.0;
    let s = unsafe { api::get_real_status::<M>(h.c, fmi2LastSuccessfulTime, &mut last) };
    assert_eq!(s, fmi2OK);
    last
}

#[test]
fn non_finite_output_after_a_step_is_a_discard_and_the_last_good_outputs_stay() {
    let h = Host::new("a");
    assert_eq!(h.set_real(MASS, 1e-6), fmi2OK);
    assert_eq!(h.set_real(STIFFNESS, 1e-3), fmi2OK, "<= 1000 * mass");
    h.init();
    let mut t = 0.0;
    for _ in 0..3 {
        assert_eq!(h.step(t, 0.01), fmi2OK);
        t += 0.01;
    }
    let (x_good, v_good) = (h.real(X), h.real(V));
    assert!(x_good.is_finite() && v_good.is_finite());
    // a = 1e308 / 1e-6 overflows: v = inf, then inf - inf = NaN, which the
    // model's own |x| > limit test does not catch (NaN compares false).
    assert_eq!(h.set_real(FORCE, 1e308), fmi2OK);
    assert_eq!(h.step(t, 0.01), fmi2Discard, "{}", h.last());
    assert!(
        h.last().contains("x = NaN is not finite"),
        "names the variable: {}",
        h.last()
    );
    assert_eq!(h.real(X).to_bits(), x_good.to_bits(), "last good x kept");
    assert_eq!(h.real(V).to_bits(), v_good.to_bits(), "last good v kept");
    assert!((status_real(&h) - t).abs() < 1e-15, "last successful time");
    let mut term = 0;
    unsafe {
        assert_eq!(
            api::get_boolean_status::<M>(h.c, fmi2Terminated, &mut term),
            fmi2OK
        );
    }
    assert_eq!(term, fmi2True);
    assert_eq!(h.step(t, 0.01), fmi2Error, "no stepping after a discard");
}

#[test]
fn non_finite_calculated_parameter_at_initialization_is_an_error() {
    let h = Host::new("a");
    assert_eq!(h.set_real(STIFFNESS, 0.0), fmi2OK, "0 is inside [0, inf)");
    assert_eq!(h.setup(), fmi2OK);
    assert_eq!(h.enter(), fmi2OK);
    assert_eq!(h.exit(), fmi2Error);
    assert!(
        h.last().contains("period = inf is not finite"),
        "{}",
        h.last()
    );
    // never handed out under fmi2OK
    let (s, _) = h.get_real(PERIOD);
    assert_ne!(s, fmi2OK);
    assert_eq!(h.step(0.0, 0.01), fmi2Error);
    assert_eq!(unsafe { api::reset::<M>(h.c) }, fmi2OK, "not stuck");
    h.init();
    let period = h.real(PERIOD);
    let expected = 2.0 * std::f64::consts::PI * (1.0f64 / 10.0).sqrt();
    assert_eq!(period, expected);
}

#[test]
fn a_model_that_cannot_start_answers_error_not_discard_and_can_be_reset() {
    let h = Host::new("a");
    assert_eq!(h.set_real(LIMIT, 0.5), fmi2OK);
    assert_eq!(h.setup(), fmi2OK);
    assert_eq!(h.enter(), fmi2OK);
    assert_eq!(h.exit(), fmi2Error, "FMI 2.0 ties fmi2Discard to stepping");
    assert!(h.last().contains("beyond limit = 0.5 m"), "{}", h.last());
    assert!(h.last().starts_with("initialization: "), "{}", h.last());
    // not stuck in initialization mode: the Error phase allows reset
    assert_eq!(h.exit(), fmi2Error, "not in initialization mode any more");
    assert_eq!(unsafe { api::reset::<M>(h.c) }, fmi2OK);
    h.init();
    assert_eq!(h.step(0.0, 0.01), fmi2OK);
}

#[test]
fn work_budget_refuses_a_step_with_too_many_internal_steps() {
    let h = Host::new("a");
    assert_eq!(h.set_real(SUBSTEP, 1e-9), fmi2OK);
    h.init();
    let x0 = h.real(X);
    assert_eq!(h.step(0.0, 0.01), fmi2Discard);
    let m = h.last();
    assert!(m.contains("10000000 internal steps"), "{m}");
    assert!(m.contains("work budget of 10000"), "{m}");
    assert!(m.contains("increase substep"), "{m}");
    assert_eq!(h.real(X), x0, "nothing was computed");

    // exactly at the budget: accepted
    let h = Host::new("b");
    assert_eq!(h.set_real(SUBSTEP, 1e-6), fmi2OK);
    h.init();
    assert_eq!(h.step(0.0, 0.01), fmi2OK, "{}", h.last());
}

#[test]
fn internal_steps_counts_equal_steps_and_refuses_above_the_budget() {
    let n = |h: f64, s: f64| fmi2::internal_steps("a step", h, s, "p", 1000);
    assert_eq!(
        n(0.01, 0.001),
        Ok(10),
        "an exact multiple is not rounded up"
    );
    assert_eq!(n(0.0105, 0.001), Ok(11));
    assert_eq!(n(1e-6, 0.001), Ok(1), "at least one step");
    assert_eq!(n(1.0, 0.001), Ok(1000), "at the budget");
    match n(1.0, 0.0009) {
        Err(ModelError::Discard(m)) => {
            assert!(
                m.contains("1112 internal steps of at most p = 0.0009 s"),
                "{m}"
            );
            assert!(m.contains("work budget of 1000"), "{m}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    assert!(n(1.0, 0.0).is_err(), "max_step 0 is an infinite count");
    assert!(n(1.0, f64::NAN).is_err());
}

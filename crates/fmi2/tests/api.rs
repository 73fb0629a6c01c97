//! In-process tests of the FMI 2.0 layer: the state machine, every kind of
//! bad input, FMU state round trips, independence and threads. They call the
//! same generic entry points the exported C symbols forward to.

mod common;

use common::*;
use fmi2::ffi::*;
use fmi2::{Model, api};
use std::ffi::{CStr, CString};

type M = Oscillator;

#[test]
fn full_lifecycle_steps_and_outputs() {
    let h = Host::new("a");
    assert!(!h.c.is_null());
    h.init();
    assert_eq!(h.real(X), 1.0);
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(h.step(t, 0.01), fmi2OK);
        t += 0.01;
    }
    assert!(h.real(X) < 1.0, "spring pulls back");
    assert_eq!(unsafe { api::terminate::<M>(h.c) }, fmi2OK);
}

#[test]
fn calls_in_the_wrong_state_are_refused_and_name_the_allowed_states() {
    let h = Host::new("a");
    assert_eq!(h.step(0.0, 0.1), fmi2Error);
    assert!(
        h.last()
            .contains("fmi2DoStep is not allowed in phase Instantiated"),
        "{}",
        h.last()
    );
    assert!(h.last().contains("StepComplete"), "{}", h.last());
    assert_eq!(h.exit(), fmi2Error);
    h.init();
    assert_eq!(h.setup(), fmi2Error);
    assert_eq!(h.enter(), fmi2Error);
    // the refused calls changed nothing: stepping still works
    assert_eq!(h.step(0.0, 0.1), fmi2OK);
}

#[test]
fn unknown_value_reference_is_refused() {
    let h = Host::new("a");
    assert_eq!(h.set_real(999, 1.0), fmi2Error);
    assert!(
        h.last().contains("unknown value reference 999"),
        "{}",
        h.last()
    );
    h.init();
    assert_eq!(h.get_real(999).0, fmi2Error);
}

#[test]
fn wrong_type_is_refused_with_the_variable_name() {
    let h = Host::new("a");
    assert_eq!(h.set_int(MASS, 3), fmi2Error);
    assert!(
        h.last().contains("'mass'") && h.last().contains("Real"),
        "{}",
        h.last()
    );
    h.init();
    assert_eq!(h.get_int(X).0, fmi2Error);
}

#[test]
fn nan_and_infinite_values_are_refused() {
    let h = Host::new("a");
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(h.set_real(FORCE, bad), fmi2Error);
        assert!(
            h.last().contains("force") && h.last().contains("finite"),
            "{}",
            h.last()
        );
    }
    h.init();
    assert_eq!(h.set_real(FORCE, f64::NAN), fmi2Error);
    // nothing lost: the instance still steps
    assert_eq!(h.step(0.0, 0.01), fmi2OK);
}

#[test]
fn out_of_range_parameter_names_value_and_range() {
    let h = Host::new("a");
    assert_eq!(h.set_real(MASS, -2.0), fmi2Error);
    let m = h.last();
    assert!(
        m.contains("mass = -2 kg") && m.contains("[1e-6, 1000000] kg"),
        "{m}"
    );
    assert_eq!(h.set_int(MODE, 7), fmi2Error);
    assert!(
        h.last().contains("not an item of enumeration Integrator"),
        "{}",
        h.last()
    );
    // the refused value was not applied
    h.init();
    let x0 = h.real(X);
    assert_eq!(x0, 1.0);
}

#[test]
fn fixed_parameter_after_initialization_is_refused() {
    let h = Host::new("a");
    h.init();
    assert_eq!(h.set_real(MASS, 2.0), fmi2Error);
    assert!(
        h.last().contains("parameter 'mass' is fixed"),
        "{}",
        h.last()
    );
    // tunable parameters may change
    assert_eq!(h.set_real(STIFFNESS, 20.0), fmi2OK);
    // outputs cannot be set at all
    assert_eq!(h.set_real(X, 0.0), fmi2Error);
    assert!(h.last().contains("causality Output"), "{}", h.last());
}

#[test]
fn model_rule_on_tunable_change_keeps_previous_values() {
    let h = Host::new("a");
    h.init();
    assert_eq!(h.set_real(STIFFNESS, 5000.0), fmi2Error);
    assert!(
        h.last().contains("stiffness = 5000") && h.last().contains("previous values are kept"),
        "{}",
        h.last()
    );
    assert_eq!(h.real(STIFFNESS), 10.0);
    assert_eq!(h.step(0.0, 0.01), fmi2OK);
}

#[test]
fn model_rule_at_initialization_gives_error() {
    let h = Host::new("a");
    assert_eq!(
        h.set_real(STIFFNESS, 5000.0),
        fmi2OK,
        "range ok, cross rule checked at init"
    );
    assert_eq!(h.setup(), fmi2OK);
    assert_eq!(h.enter(), fmi2OK);
    assert_eq!(h.exit(), fmi2Error);
    assert!(h.last().contains("stiffness = 5000"), "{}", h.last());
    // after an error: get allowed, step not; reset recovers
    assert_eq!(h.step(0.0, 0.1), fmi2Error);
    assert_eq!(unsafe { api::reset::<M>(h.c) }, fmi2OK);
    h.init();
    assert_eq!(h.step(0.0, 0.1), fmi2OK);
}

#[test]
fn non_positive_step_and_wrong_communication_point_are_refused() {
    let h = Host::new("a");
    h.init();
    assert_eq!(h.step(0.0, 0.0), fmi2Error);
    assert!(
        h.last().contains("communicationStepSize = 0"),
        "{}",
        h.last()
    );
    assert_eq!(h.step(0.0, -0.1), fmi2Error);
    assert_eq!(h.step(0.0, f64::NAN), fmi2Error);
    assert_eq!(h.step(0.5, 0.1), fmi2Error);
    assert!(
        h.last().contains("currentCommunicationPoint = 0.5"),
        "{}",
        h.last()
    );
    assert_eq!(h.step(0.0, 0.1), fmi2OK);
}

#[test]
fn step_past_stop_time_is_refused() {
    let h = Host::new("a");
    unsafe {
        assert_eq!(
            api::setup_experiment::<M>(h.c, 0, 0.0, 0.0, 1, 0.05),
            fmi2OK
        )
    };
    assert_eq!(h.enter(), fmi2OK);
    assert_eq!(h.exit(), fmi2OK);
    assert_eq!(h.step(0.0, 0.1), fmi2Error);
    assert!(h.last().contains("stopTime"), "{}", h.last());
    assert_eq!(h.step(0.0, 0.05), fmi2OK);
}

#[test]
fn guid_mismatch_and_wrong_fmu_type_give_null_with_a_message() {
    let h = Host::with_guid("a", "{not-the-guid}");
    assert!(h.c.is_null());
    assert!(h.last().contains("does not match"), "{}", h.last());
    let log = leak_log();
    let cb = callbacks(log);
    let guid = CString::new(M::description().guid()).unwrap();
    let c = unsafe {
        api::instantiate::<M>(
            c"x".as_ptr(),
            fmi2ModelExchange,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert!(
        last_message(log).contains("Co-Simulation"),
        "{}",
        last_message(log)
    );
    let c = unsafe {
        api::instantiate::<M>(
            c"x".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null());
}

#[test]
fn logger_gets_the_component_environment_and_instance_name() {
    let h = Host::new("my instance");
    let _ = h.set_real(999, 1.0);
    let log = h.log.lock().unwrap();
    let (env, name, status, category, _) = log.last().unwrap().clone();
    assert_eq!(env, h.log as *const Log as usize);
    assert_eq!(name, "my instance");
    assert_eq!(status, fmi2Error);
    assert_eq!(category, "logStatusError");
}

#[test]
fn null_pointers_are_handled() {
    unsafe {
        api::free_instance::<M>(std::ptr::null_mut());
        assert_eq!(
            api::do_step::<M>(std::ptr::null_mut(), 0.0, 0.1, 0),
            fmi2Error
        );
    }
    let h = Host::new("a");
    h.init();
    unsafe {
        let mut x = 0.0;
        assert_eq!(
            api::get_real::<M>(h.c, std::ptr::null(), 1, &mut x),
            fmi2Error
        );
        assert_eq!(
            api::get_real::<M>(h.c, std::ptr::null(), 0, std::ptr::null_mut()),
            fmi2OK
        );
        assert_eq!(api::free_fmu_state::<M>(h.c, std::ptr::null_mut()), fmi2OK);
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(api::free_fmu_state::<M>(h.c, &mut s), fmi2OK);
        assert_eq!(
            api::set_fmu_state::<M>(h.c, std::ptr::null_mut()),
            fmi2Error
        );
    }
}

#[test]
fn panic_becomes_fatal_and_never_crosses_the_boundary() {
    let h = Host::new("a");
    h.init();
    assert_eq!(h.set_real(FORCE, PANIC_FORCE), fmi2OK);
    assert_eq!(h.step(0.0, 0.01), fmi2Fatal);
    assert!(h.last().contains("panic: test panic"), "{}", h.last());
    // after fatal only free is allowed
    assert_eq!(h.get_real(X).0, fmi2Error);
    assert_eq!(unsafe { api::reset::<M>(h.c) }, fmi2Error);
}

#[test]
fn discard_reports_terminated_and_last_successful_time() {
    let h = Host::new("a");
    assert_eq!(h.set_real(LIMIT, 1.5), fmi2OK);
    h.init();
    assert_eq!(h.set_real(FORCE, 1000.0), fmi2OK);
    let mut t = 0.0;
    let mut status = fmi2OK;
    while status == fmi2OK && t < 10.0 {
        status = h.step(t, 0.01);
        if status == fmi2OK {
            t += 0.01;
        }
    }
    assert_eq!(status, fmi2Discard);
    assert!(h.last().contains("exceeds limit"), "{}", h.last());
    unsafe {
        let mut term = 0;
        assert_eq!(
            api::get_boolean_status::<M>(h.c, fmi2Terminated, &mut term),
            fmi2OK
        );
        assert_eq!(term, fmi2True);
        let mut last = -1.0;
        assert_eq!(
            api::get_real_status::<M>(h.c, fmi2LastSuccessfulTime, &mut last),
            fmi2OK
        );
        assert!((last - t).abs() < 1e-12, "{last} vs {t}");
        // outputs still readable, holding the last good state
        assert!(h.real(X).abs() <= 1.5);
        assert_eq!(h.step(t, 0.01), fmi2Error, "no stepping after discard");
        assert_eq!(api::terminate::<M>(h.c), fmi2OK);
    }
}

#[test]
fn ended_early_keeps_the_partial_step_and_reports_its_time() {
    let h = Host::new("a");
    let vr = PARTIAL;
    let on = fmi2True;
    unsafe { assert_eq!(api::set_boolean::<M>(h.c, &vr, 1, &on), fmi2OK) };
    assert_eq!(h.set_real(LIMIT, 1.5), fmi2OK);
    h.init();
    assert_eq!(h.set_real(FORCE, 1000.0), fmi2OK);
    let mut t = 0.0;
    while h.step(t, 0.1) == fmi2OK {
        t += 0.1;
        assert!(t < 10.0, "never exceeded the limit");
    }
    let mut last = -1.0;
    unsafe {
        assert_eq!(
            api::get_real_status::<M>(h.c, fmi2LastSuccessfulTime, &mut last),
            fmi2OK
        )
    };
    assert!(
        last > t && last < t + 0.1,
        "partial time {last} inside the step from {t}"
    );
    assert!(h.real(X).abs() > 1.5, "the partly advanced state is kept");
}

fn run(h: &Host, t0: f64, n: usize) -> Vec<f64> {
    let mut t = t0;
    let mut xs = Vec::new();
    for i in 0..n {
        assert_eq!(h.set_real(FORCE, (i as f64 * 0.3).sin()), fmi2OK);
        assert_eq!(h.step(t, 0.01), fmi2OK);
        t += 0.01;
        xs.push(h.real(X));
        xs.push(h.real(V));
    }
    xs
}

#[test]
fn fmu_state_round_trip_continues_bit_identically() {
    let h = Host::new("a");
    h.init();
    run(&h, 0.0, 20);
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    unsafe { assert_eq!(api::get_fmu_state::<M>(h.c, &mut s), fmi2OK) };
    let first = run(&h, 0.2, 30);
    unsafe { assert_eq!(api::set_fmu_state::<M>(h.c, s), fmi2OK) };
    let second = run(&h, 0.2, 30);
    assert_eq!(first, second);
    // reuse of an existing state object
    unsafe {
        assert_eq!(api::get_fmu_state::<M>(h.c, &mut s), fmi2OK);
        assert_eq!(api::free_fmu_state::<M>(h.c, &mut s), fmi2OK);
        assert!(s.is_null());
    }
}

#[test]
fn serialized_state_round_trip_continues_bit_identically() {
    let h = Host::new("a");
    h.init();
    run(&h, 0.0, 20);
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    let bytes = unsafe {
        assert_eq!(api::get_fmu_state::<M>(h.c, &mut s), fmi2OK);
        let mut size = 0usize;
        assert_eq!(
            api::serialized_fmu_state_size::<M>(h.c, s, &mut size),
            fmi2OK
        );
        let mut buf = vec![0i8; size];
        assert_eq!(
            api::serialize_fmu_state::<M>(h.c, s, buf.as_mut_ptr(), size),
            fmi2OK
        );
        // a too-small buffer is refused
        assert_eq!(
            api::serialize_fmu_state::<M>(h.c, s, buf.as_mut_ptr(), size - 1),
            fmi2Error
        );
        api::free_fmu_state::<M>(h.c, &mut s);
        buf
    };
    let first = run(&h, 0.2, 30);
    // restore into a *different* instance
    let h2 = Host::new("b");
    unsafe {
        let mut s2: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            api::de_serialize_fmu_state::<M>(h2.c, bytes.as_ptr(), bytes.len(), &mut s2),
            fmi2OK
        );
        assert_eq!(api::set_fmu_state::<M>(h2.c, s2), fmi2OK);
        api::free_fmu_state::<M>(h2.c, &mut s2);
    }
    let second = run(&h2, 0.2, 30);
    assert_eq!(first, second);
}

#[test]
fn corrupt_or_truncated_serialized_state_is_refused() {
    let h = Host::new("a");
    h.init();
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    let bytes = unsafe {
        api::get_fmu_state::<M>(h.c, &mut s);
        let mut size = 0usize;
        api::serialized_fmu_state_size::<M>(h.c, s, &mut size);
        let mut buf = vec![0i8; size];
        api::serialize_fmu_state::<M>(h.c, s, buf.as_mut_ptr(), size);
        api::free_fmu_state::<M>(h.c, &mut s);
        buf
    };
    unsafe {
        let mut out: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            api::de_serialize_fmu_state::<M>(h.c, bytes.as_ptr(), bytes.len() / 2, &mut out),
            fmi2Error
        );
        assert!(h.last().contains("truncated"), "{}", h.last());
        let mut bad = bytes.clone();
        bad[0] = b'X' as i8;
        assert_eq!(
            api::de_serialize_fmu_state::<M>(h.c, bad.as_ptr(), bad.len(), &mut out),
            fmi2Error
        );
        assert!(h.last().contains("magic"), "{}", h.last());
        let mut bad = bytes.clone();
        let n = bad.len();
        bad[n - 12] ^= 1;
        assert_eq!(
            api::de_serialize_fmu_state::<M>(h.c, bad.as_ptr(), bad.len(), &mut out),
            fmi2Error
        );
        assert!(
            h.last().contains("corrupt") || h.last().contains("decoded"),
            "{}",
            h.last()
        );
        assert!(out.is_null());
        // the instance is still usable
    }
    assert_eq!(h.step(0.0, 0.01), fmi2OK);
}

#[test]
fn two_instances_are_independent() {
    let a = Host::new("a");
    let b = Host::new("b");
    a.init();
    b.init();
    assert_eq!(a.set_real(FORCE, 5.0), fmi2OK);
    let mut t = 0.0;
    for _ in 0..50 {
        assert_eq!(a.step(t, 0.01), fmi2OK);
        assert_eq!(b.step(t, 0.01), fmi2OK);
        t += 0.01;
    }
    let solo = Host::new("c");
    solo.init();
    let mut t = 0.0;
    for _ in 0..50 {
        solo.step(t, 0.01);
        t += 0.01;
    }
    assert_eq!(b.real(X), solo.real(X), "b unaffected by a's input");
    assert_ne!(a.real(X), b.real(X));
}

#[test]
fn instances_run_on_several_threads() {
    let reference = {
        let h = Host::new("ref");
        h.init();
        run(&h, 0.0, 100)
    };
    let handles: Vec<_> = (0..4)
        .map(|i| {
            std::thread::spawn(move || {
                let h = Host::new(&format!("t{i}"));
                h.init();
                run(&h, 0.0, 100)
            })
        })
        .collect();
    for handle in handles {
        assert_eq!(handle.join().unwrap(), reference);
    }
    // created on one thread, stepped and freed on another
    let h = Host::new("moved");
    h.init();
    let out = std::thread::spawn(move || run(&h, 0.0, 100))
        .join()
        .unwrap();
    assert_eq!(out, reference);
}

#[test]
fn strings_stay_valid_until_the_next_get_string() {
    let h = Host::new("a");
    let vr = LABEL;
    let v = CString::new("hello wheel").unwrap();
    let p = v.as_ptr();
    unsafe { assert_eq!(api::set_string::<M>(h.c, &vr, 1, &p), fmi2OK) };
    h.init();
    let mut out: fmi2String = std::ptr::null();
    unsafe {
        assert_eq!(api::get_string::<M>(h.c, &vr, 1, &mut out), fmi2OK);
        // other calls in between do not invalidate it
        h.step(0.0, 0.01);
        h.real(X);
        assert_eq!(CStr::from_ptr(out).to_str().unwrap(), "hello wheel");
        let vrs = [LABEL, LABEL_OUT];
        let mut outs: [fmi2String; 2] = [std::ptr::null(); 2];
        assert_eq!(
            api::get_string::<M>(h.c, vrs.as_ptr(), 2, outs.as_mut_ptr()),
            fmi2OK
        );
        assert_eq!(CStr::from_ptr(outs[1]).to_str().unwrap(), "hello wheel!");
    }
}

#[test]
fn set_debug_logging_checks_categories() {
    let h = Host::new("a");
    let cats = [c"logEvents".as_ptr()];
    unsafe {
        assert_eq!(
            api::set_debug_logging::<M>(h.c, 1, 1, cats.as_ptr()),
            fmi2OK
        );
        let bad = [c"logNonsense".as_ptr()];
        assert_eq!(
            api::set_debug_logging::<M>(h.c, 1, 1, bad.as_ptr()),
            fmi2Error
        );
        assert!(
            h.last().contains("unknown log category 'logNonsense'"),
            "{}",
            h.last()
        );
    }
    h.init();
    assert!(
        h.log
            .lock()
            .unwrap()
            .iter()
            .any(|m| m.3 == "logEvents" && m.4.contains("initialized"))
    );
}

#[test]
fn unsupported_functions_answer_error_with_a_message() {
    let h = Host::new("a");
    h.init();
    unsafe {
        assert_eq!(
            api::unsupported::<M>(h.c, "fmi2CancelStep", "no async"),
            fmi2Error
        );
        assert!(h.last().contains("fmi2CancelStep is not supported"));
        let mut st = 0;
        assert_eq!(
            api::get_boolean_status::<M>(h.c, fmi2PendingStatus, &mut st),
            fmi2Discard
        );
    }
    assert_eq!(
        h.step(0.0, 0.01),
        fmi2OK,
        "refusals do not break the instance"
    );
}

#[test]
fn outputs_are_available_in_initialization_mode() {
    let h = Host::new("a");
    assert_eq!(h.setup(), fmi2OK);
    assert_eq!(h.enter(), fmi2OK);
    assert_eq!(h.real(X), 1.0);
}

#[test]
fn model_description_is_generated_with_units_types_and_structure() {
    let xml = M::description().xml();
    for needle in [
        "fmiVersion=\"2.0\"",
        "canHandleVariableCommunicationStepSize=\"true\"",
        "canGetAndSetFMUstate=\"true\"",
        "canSerializeFMUstate=\"true\"",
        "canNotUseMemoryManagementFunctions=\"true\"",
        "<Unit name=\"N/m\">",
        "<SimpleType name=\"Integrator\"",
        "<Category name=\"logStatusError\"",
        "<DefaultExperiment",
        "<Outputs>",
        "<InitialUnknowns>",
        M::description().guid(),
    ] {
        assert!(xml.contains(needle), "missing {needle} in\n{xml}");
    }
    // outputs have no start value
    let x_line = xml
        .lines()
        .skip_while(|l| !l.contains("name=\"x\""))
        .nth(1)
        .unwrap();
    assert!(!x_line.contains("start"), "{x_line}");
}

/// The list of value references a get passed last is remembered per type
/// (a host reading the same outputs at every step is checked once), but a
/// changed list is checked again: an unknown reference or one of another
/// type after a good list is still refused, and the good list still reads.
#[test]
fn a_get_after_a_good_list_of_the_same_type_is_checked_again() {
    let h = Host::new("a");
    h.init();
    let read = |vrs: &[u32]| {
        let mut out = vec![0.0; vrs.len()];
        let status = unsafe { api::get_real::<M>(h.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (status, out)
    };
    assert_eq!(read(&[X, V]).0, fmi2OK);
    assert_eq!(read(&[X, V]).0, fmi2OK);
    // the same length, one reference of another type (Boolean)
    assert_eq!(read(&[X, MOVING]).0, fmi2Error);
    assert!(
        h.last().contains("'moving'") && h.last().contains("Boolean"),
        "{}",
        h.last()
    );
    // one reference more, unknown
    assert_eq!(read(&[X, V, 999]).0, fmi2Error);
    assert!(
        h.last().contains("unknown value reference 999"),
        "{}",
        h.last()
    );
    let (status, values) = read(&[X, V]);
    assert_eq!(status, fmi2OK);
    assert_eq!(values, [h.get_real(X).1, h.get_real(V).1]);
    // an Integer get does not take the Real list as checked
    let mut ints = [0; 2];
    let status = unsafe { api::get_integer::<M>(h.c, [X, V].as_ptr(), 2, ints.as_mut_ptr()) };
    assert_eq!(status, fmi2Error);
}

/// fmi2GetReal copies the checked list run by run of consecutive value
/// references: every order, repeat and gap reads what one-at-a-time gets
/// read, in the host's order.
#[test]
fn a_get_of_any_order_and_repeats_reads_each_value_in_place() {
    let h = Host::new("a");
    h.init();
    assert_eq!(h.step(0.0, 0.05), fmi2OK);
    let read = |vrs: &[u32]| {
        let mut out = vec![f64::NAN; vrs.len()];
        let status = unsafe { api::get_real::<M>(h.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        assert_eq!(status, fmi2OK, "{vrs:?}: {}", h.last());
        out
    };
    let lists: [&[u32]; 7] = [
        &[MASS, STIFFNESS, LIMIT],
        &[X, V],
        &[V, X],
        &[X, X, V, V],
        &[MASS, X, V, STIFFNESS, PERIOD],
        &[PERIOD, V, X, LIMIT, STIFFNESS, MASS],
        &[STIFFNESS, LIMIT, X, V, X],
    ];
    for vrs in lists {
        let one_by_one: Vec<f64> = vrs.iter().map(|&vr| h.real(vr)).collect();
        // twice: checked, then from the remembered list and its runs
        for _ in 0..2 {
            assert_eq!(read(vrs), one_by_one, "{vrs:?}");
        }
        assert!(
            one_by_one.iter().all(|x| x.is_finite()),
            "{vrs:?}: {one_by_one:?}"
        );
    }
}

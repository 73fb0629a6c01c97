//! fmi2FreeInstance frees the FMU states the host got and never freed. One
//! test in its own binary: it counts the process's live states.

mod common;

use common::*;
use fmi2::api;
use fmi2::ffi::*;

type M = Oscillator;

fn get_state(h: &Host) -> fmi2FMUstate {
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { api::get_fmu_state::<M>(h.c, &mut s) }, fmi2OK);
    assert!(!s.is_null());
    s
}

#[test]
fn free_instance_frees_states_the_host_never_freed() {
    let base = api::live_fmu_states();
    let a = Host::new("a");
    let b = Host::new("b");
    a.init();
    b.init();
    let mut s1 = get_state(&a);
    let _s2 = get_state(&a);
    let _s3 = get_state(&a);
    let mut t = get_state(&b);
    // a serialized and deserialized state is one more
    let mut size = 0usize;
    unsafe {
        assert_eq!(
            api::serialized_fmu_state_size::<M>(a.c, s1, &mut size),
            fmi2OK
        );
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(
            api::serialize_fmu_state::<M>(a.c, s1, bytes.as_mut_ptr(), size),
            fmi2OK
        );
        let mut d: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            api::de_serialize_fmu_state::<M>(a.c, bytes.as_ptr(), size, &mut d),
            fmi2OK
        );
        assert!(!d.is_null());
    }
    assert_eq!(api::live_fmu_states(), base + 5);

    // a state of another instance is refused, not freed twice later
    let mut foreign = t;
    unsafe {
        assert_eq!(api::free_fmu_state::<M>(a.c, &mut foreign), fmi2Error);
        assert!(
            a.last().contains("not created by this instance"),
            "{}",
            a.last()
        );
        assert_eq!(api::set_fmu_state::<M>(a.c, t), fmi2Error);
    }
    assert_eq!(api::live_fmu_states(), base + 5);

    // freeing one removes it from the instance's set: a second free is refused
    let copy = s1;
    unsafe {
        assert_eq!(api::free_fmu_state::<M>(a.c, &mut s1), fmi2OK);
        assert!(s1.is_null());
        let mut again = copy;
        assert_eq!(api::free_fmu_state::<M>(a.c, &mut again), fmi2Error);
    }
    assert_eq!(api::live_fmu_states(), base + 4);

    // the host forgets the other three of a: fmi2FreeInstance frees them
    drop(a);
    assert_eq!(api::live_fmu_states(), base + 1);
    unsafe {
        assert_eq!(api::free_fmu_state::<M>(b.c, &mut t), fmi2OK);
    }
    assert_eq!(api::live_fmu_states(), base);
    drop(b);
    assert_eq!(api::live_fmu_states(), base);
}

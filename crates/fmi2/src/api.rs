//! The FMI 2.0 C functions, generic over the model. Every function goes
//! through [`guard`]: null check → state-machine mask → `catch_unwind` →
//! fmi2Status. A panic never unwinds into the host: it is logged, the
//! instance becomes Fatal and the call returns fmi2Fatal.
//!
//! The `export_fmu!` macro turns these into the 34 `#[no_mangle]` symbols.

#![allow(clippy::missing_safety_doc)]

use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::ffi::*;
use crate::instance::{Failure, Instance, Logger, Mask, Phase, Snapshot, Status};
use crate::model::{Environment, Model};
use crate::variables::{Value, ValueRef};

const fn mask(phases: &[Phase]) -> Mask {
    let mut bits = 0u8;
    let mut i = 0;
    while i < phases.len() {
        bits |= phases[i].bit();
        i += 1;
    }
    Mask(bits)
}

use Phase::*;
const M_SETUP: Mask = mask(&[Instantiated]);
const M_ENTER_INIT: Mask = mask(&[Instantiated]);
const M_EXIT_INIT: Mask = mask(&[InitializationMode]);
const M_GET: Mask = mask(&[
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
]);
const M_SET: Mask = mask(&[Instantiated, InitializationMode, StepComplete]);
const M_DO_STEP: Mask = mask(&[StepComplete]);
const M_TERMINATE: Mask = mask(&[StepComplete, StepFailed, Error]);
const M_STATUS: Mask = mask(&[StepComplete, StepFailed, Terminated, Error]);
const M_ANY: Mask = Mask::NOT_FATAL;

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_owned()
    }
}

/// The single guard every instance function goes through.
///
/// # Safety
/// `c` must be NULL or a pointer returned by [`instantiate`] for the same `M`
/// and not yet freed.
unsafe fn guard<M: Model>(
    c: fmi2Component,
    func: &str,
    allowed: Mask,
    f: impl FnOnce(&mut Instance<M>) -> Result<Status, Failure>,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Error;
    }
    // SAFETY: per the contract above, c points to a live Instance<M>; FMI
    // forbids concurrent calls on one instance, so the &mut is unique.
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
    if !allowed.allows(inst.phase) {
        let msg = format!(
            "{func} is not allowed in phase {:?}; it may be called in: {}",
            inst.phase,
            allowed.describe()
        );
        inst.log(Status::Error, &msg);
        return fmi2Error;
    }
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(Ok(status)) => status.to_c(),
        Ok(Err(failure)) => {
            inst.log(failure.status, &failure.message);
            if failure.enter_error {
                inst.phase = Phase::Error;
            }
            failure.status.to_c()
        }
        Err(payload) => {
            inst.phase = Phase::Fatal;
            let msg = format!(
                "{func}: internal error (panic: {}); the instance is unusable, only fmi2FreeInstance is allowed",
                panic_message(payload.as_ref())
            );
            inst.log(Status::Fatal, &msg);
            fmi2Fatal
        }
    }
}

/// A slice from a C array, refusing NULL with a non-zero length.
///
/// # Safety
/// `ptr` must point to `n` valid elements when non-NULL.
unsafe fn slice<'a, T>(
    func: &str,
    what: &str,
    ptr: *const T,
    n: usize,
) -> Result<&'a [T], Failure> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(Failure::refused(format!(
            "{func}: {what} is NULL but its length is {n}"
        )));
    }
    // SAFETY: non-null and the caller guarantees n elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// # Safety
/// As [`slice`], for writing.
unsafe fn slice_mut<'a, T>(
    func: &str,
    what: &str,
    ptr: *mut T,
    n: usize,
) -> Result<&'a mut [T], Failure> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(Failure::refused(format!(
            "{func}: {what} is NULL but its length is {n}"
        )));
    }
    // SAFETY: non-null and the caller guarantees n writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// # Safety
/// `p` must be NULL or a valid NUL-terminated string.
unsafe fn text<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-null, NUL-terminated per the caller.
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

/// fmi2GetTypesPlatform.
pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion.
pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2Instantiate.
///
/// # Safety
/// Pointers as in the FMI 2.0 standard.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-null; copied because it is valid only during this call.
    let callbacks = unsafe { *functions };
    // SAFETY: strings from the host are NULL or NUL-terminated.
    let (name, guid, resources) =
        unsafe { (text(instance_name), text(guid), text(resource_location)) };
    let logger = Logger::new(
        callbacks.logger,
        callbacks.componentEnvironment,
        name.unwrap_or(""),
        logging_on != fmi2False,
    );
    let result = catch_unwind(AssertUnwindSafe(|| -> Result<Box<Instance<M>>, String> {
        let desc = M::description();
        let name = name
            .filter(|n| !n.is_empty())
            .ok_or("fmi2Instantiate: instanceName must be a non-empty string")?;
        if fmu_type != fmi2CoSimulation {
            return Err(format!(
                "fmi2Instantiate: fmuType = {fmu_type} is not supported; {} is a Co-Simulation FMU (fmi2CoSimulation = 1)",
                desc.info.model_identifier
            ));
        }
        match guid {
            Some(g) if g == desc.guid() => {}
            other => {
                return Err(format!(
                    "fmi2Instantiate: fmuGUID {:?} does not match this binary's guid {} (modelDescription.xml and binary differ)",
                    other.unwrap_or("NULL"),
                    desc.guid()
                ));
            }
        }
        let resource_dir = match resources.map(crate::uri::file_uri_to_path) {
            Some(Ok(p)) => Some(p),
            Some(Err(e)) => {
                logger.log(
                    Status::Warning,
                    "logStatusWarning",
                    &format!("{e}; resources are unavailable"),
                );
                None
            }
            None => None,
        };
        let env = Environment {
            instance_name: name.to_owned(),
            resource_dir,
        };
        Ok(Box::new(Instance::<M>::new(logger, env)))
    }));
    match result {
        Ok(Ok(inst)) => {
            inst.event("instantiated");
            Box::into_raw(inst) as fmi2Component
        }
        Ok(Err(msg)) => {
            Logger::new(
                callbacks.logger,
                callbacks.componentEnvironment,
                name.unwrap_or(""),
                true,
            )
            .log(Status::Error, "logStatusError", &msg);
            std::ptr::null_mut()
        }
        Err(payload) => {
            Logger::new(
                callbacks.logger,
                callbacks.componentEnvironment,
                name.unwrap_or(""),
                true,
            )
            .log(
                Status::Fatal,
                "logStatusFatal",
                &format!(
                    "fmi2Instantiate: internal error (panic: {})",
                    panic_message(payload.as_ref())
                ),
            );
            std::ptr::null_mut()
        }
    }
}

/// fmi2FreeInstance. NULL does nothing.
///
/// # Safety
/// `c` is NULL or a live instance of `M`; it is invalid afterwards.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: c came from Box::into_raw in instantiate.
    let inst = unsafe { Box::from_raw(c as *mut Instance<M>) };
    let _ = catch_unwind(AssertUnwindSafe(move || {
        // The standard: fmi2FreeInstance frees everything the instance
        // allocated, FMU states the host never freed included.
        for &address in &inst.fmu_states {
            // SAFETY: every address in the set came from Box::into_raw of a
            // StateBox<M::State> of this instance and is removed from the set
            // when fmi2FreeFMUstate frees it, so each is live and freed once.
            drop(unsafe { Box::from_raw(address as *mut StateBox<M::State>) });
        }
        drop(inst)
    }));
}

/// fmi2SetDebugLogging.
///
/// # Safety
/// Pointers as in the standard.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2SetDebugLogging", M_ANY, |inst| {
            let cats = slice("fmi2SetDebugLogging", "categories", categories, n)?;
            let mut names = Vec::new();
            for &p in cats {
                let name = text(p)
                    .ok_or_else(|| Failure::refused("fmi2SetDebugLogging: a category is NULL"))?;
                if !crate::description::LOG_CATEGORIES
                    .iter()
                    .any(|(c, _)| *c == name)
                {
                    let known: Vec<&str> = crate::description::LOG_CATEGORIES
                        .iter()
                        .map(|(c, _)| *c)
                        .collect();
                    return Err(Failure::refused(format!(
                        "fmi2SetDebugLogging: unknown log category '{name}'; known: {}",
                        known.join(", ")
                    )));
                }
                names.push(name.to_owned());
            }
            inst.logger.debug = logging_on != fmi2False;
            inst.logger.categories = names;
            Ok(Status::Ok)
        })
    }
}

/// fmi2SetupExperiment.
///
/// # Safety
/// `c` as in [`guard`].
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start: fmi2Real,
    stop_defined: fmi2Boolean,
    stop: fmi2Real,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2SetupExperiment", M_SETUP, |inst| {
            inst.setup_experiment(start, (stop_defined != fmi2False).then_some(stop))
        })
    }
}

/// fmi2EnterInitializationMode.
///
/// # Safety
/// `c` as in [`guard`].
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2EnterInitializationMode", M_ENTER_INIT, |i| {
            i.enter_initialization()
        })
    }
}

/// fmi2ExitInitializationMode.
///
/// # Safety
/// `c` as in [`guard`].
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2ExitInitializationMode", M_EXIT_INIT, |i| {
            i.exit_initialization()
        })
    }
}

/// fmi2Terminate.
///
/// # Safety
/// `c` as in [`guard`].
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { guard::<M>(c, "fmi2Terminate", M_TERMINATE, |i| i.terminate()) }
}

/// fmi2Reset.
///
/// # Safety
/// `c` as in [`guard`].
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { guard::<M>(c, "fmi2Reset", M_ANY, |i| i.reset()) }
}

/// fmi2GetReal / Integer / Boolean / String share this shape.
///
/// # Safety
/// Arrays of `n` elements as in the standard.
unsafe fn get_typed<M: Model, T>(
    c: fmi2Component,
    func: &str,
    type_name: &str,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut T,
    convert: impl Fn(&Value) -> T,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, func, M_GET, |inst| {
            let vrs: &[ValueRef] = slice(func, "vr", vr, n)?;
            let out = slice_mut(func, "value", out, n)?;
            inst.get_into(func, type_name, vrs, out, convert)?;
            Ok(Status::Ok)
        })
    }
}

/// fmi2GetReal.
///
/// # Safety
/// Arrays of `n` elements.
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2GetReal", M_GET, |inst| {
            let vrs: &[ValueRef] = slice("fmi2GetReal", "vr", vr, n)?;
            let out = slice_mut("fmi2GetReal", "value", value, n)?;
            inst.get_reals_into(vrs, out)?;
            Ok(Status::Ok)
        })
    }
}

/// fmi2GetInteger (also Enumerations).
///
/// # Safety
/// Arrays of `n` elements.
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        get_typed::<M, i32>(c, "fmi2GetInteger", "Integer", vr, n, value, |v| match v {
            Value::Integer(x) => *x,
            _ => 0,
        })
    }
}

/// fmi2GetBoolean.
///
/// # Safety
/// Arrays of `n` elements.
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        get_typed::<M, fmi2Boolean>(c, "fmi2GetBoolean", "Boolean", vr, n, value, |v| match v {
            Value::Boolean(true) => fmi2True,
            _ => fmi2False,
        })
    }
}

/// fmi2GetString. The returned strings stay valid until the next call of
/// fmi2GetString on the same instance.
///
/// # Safety
/// Arrays of `n` elements.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2GetString", M_GET, |inst| {
            let vrs: &[ValueRef] = slice("fmi2GetString", "vr", vr, n)?;
            let out = slice_mut("fmi2GetString", "value", value, n)?;
            let values = inst.get_values("fmi2GetString", "String", vrs)?;
            inst.string_cache = values
                .into_iter()
                .map(|v| match v {
                    Value::String(s) => CString::new(s.replace('\0', " ")).unwrap_or_default(),
                    _ => CString::default(),
                })
                .collect();
            for (slot, s) in out.iter_mut().zip(&inst.string_cache) {
                *slot = s.as_ptr();
            }
            Ok(Status::Ok)
        })
    }
}

/// # Safety
/// Arrays of `n` elements.
unsafe fn set_typed<M: Model, T: Copy>(
    c: fmi2Component,
    func: &str,
    type_name: &str,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const T,
    convert: impl Fn(T) -> Result<Value, Failure>,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, func, M_SET, |inst| {
            let vrs: &[ValueRef] = slice(func, "vr", vr, n)?;
            let vals = slice(func, "value", value, n)?;
            let values = vals
                .iter()
                .map(|v| convert(*v))
                .collect::<Result<Vec<_>, _>>()?;
            inst.set_values(func, type_name, vrs, values)
        })
    }
}

/// fmi2SetReal.
///
/// # Safety
/// Arrays of `n` elements.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        set_typed::<M, f64>(c, "fmi2SetReal", "Real", vr, n, value, |x| {
            Ok(Value::Real(x))
        })
    }
}

/// fmi2SetInteger (also Enumerations).
///
/// # Safety
/// Arrays of `n` elements.
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        set_typed::<M, i32>(c, "fmi2SetInteger", "Integer", vr, n, value, |x| {
            Ok(Value::Integer(x))
        })
    }
}

/// fmi2SetBoolean.
///
/// # Safety
/// Arrays of `n` elements.
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        set_typed::<M, fmi2Boolean>(c, "fmi2SetBoolean", "Boolean", vr, n, value, |x| {
            Ok(Value::Boolean(x != fmi2False))
        })
    }
}

/// fmi2SetString.
///
/// # Safety
/// Arrays of `n` elements of NUL-terminated strings.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        set_typed::<M, fmi2String>(c, "fmi2SetString", "String", vr, n, value, |p| {
            if p.is_null() {
                return Err(Failure::refused("fmi2SetString: a value is NULL"));
            }
            // SAFETY: non-null NUL-terminated string from the host.
            let s = CStr::from_ptr(p)
                .to_str()
                .map_err(|_| Failure::refused("fmi2SetString: a value is not valid UTF-8"))?;
            Ok(Value::String(s.to_owned()))
        })
    }
}

/// fmi2DoStep.
///
/// # Safety
/// `c` as in [`guard`].
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe { guard::<M>(c, "fmi2DoStep", M_DO_STEP, |i| i.do_step(t, h)) }
}

/// A heap FMU state with a tag naming the model it belongs to.
#[repr(C)]
struct StateBox<S> {
    tag: u64,
    snapshot: Snapshot<S>,
}

/// FMU states alive in this process (every instance and model).
static LIVE_STATES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// The number of FMU states alive in this process, all instances and models
/// together: a leak check for tests (fmi2GetFMUstate and
/// fmi2DeSerializeFMUstate add one, fmi2FreeFMUstate and fmi2FreeInstance
/// take away the ones they free).
pub fn live_fmu_states() -> usize {
    LIVE_STATES.load(std::sync::atomic::Ordering::SeqCst)
}

impl<S> Drop for StateBox<S> {
    fn drop(&mut self) {
        LIVE_STATES.fetch_sub(1, std::sync::atomic::Ordering::SeqCst);
    }
}

/// A new heap state owned by `inst` (freed by fmi2FreeFMUstate or, at the
/// latest, by fmi2FreeInstance).
fn new_state<M: Model>(inst: &mut Instance<M>, snapshot: Snapshot<M::State>) -> fmi2FMUstate {
    LIVE_STATES.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    let p = Box::into_raw(Box::new(StateBox {
        tag: tag_of::<M>(),
        snapshot,
    }));
    inst.fmu_states.insert(p as usize);
    p as fmi2FMUstate
}

fn tag_of<M: Model>() -> u64 {
    M::description()
        .guid()
        .bytes()
        .fold(0xcbf29ce484222325u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x100000001b3)
        })
}

/// The state behind `state`, which must be one `inst` handed out and the
/// host has not freed: anything else (a state of another instance, one
/// already freed, a stray pointer) is refused without being dereferenced.
///
/// # Safety
/// The states in `inst.fmu_states` are live (see [`new_state`]).
unsafe fn state_ref<'a, M: Model>(
    inst: &Instance<M>,
    func: &str,
    state: fmi2FMUstate,
) -> Result<&'a mut StateBox<M::State>, Failure> {
    if state.is_null() {
        return Err(Failure::refused(format!("{func}: FMUstate is NULL")));
    }
    if !inst.fmu_states.contains(&(state as usize)) {
        return Err(Failure::refused(format!(
            "{func}: this FMUstate was not created by this instance, or it was freed already"
        )));
    }
    // SAFETY: a live StateBox of this instance (checked above); the tag
    // (first field, repr(C)) is checked before the rest is trusted.
    let b = unsafe { &mut *(state as *mut StateBox<M::State>) };
    if b.tag != tag_of::<M>() {
        return Err(Failure::refused(format!(
            "{func}: FMUstate was not created by this model"
        )));
    }
    Ok(b)
}

/// fmi2GetFMUstate: reuses `*state` when it is non-NULL.
///
/// # Safety
/// `state` points to a writable fmi2FMUstate.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2GetFMUstate", M_ANY, |inst| {
            if state.is_null() {
                return Err(Failure::refused(
                    "fmi2GetFMUstate: FMUstate pointer is NULL",
                ));
            }
            let snapshot = inst.snapshot();
            if (*state).is_null() {
                *state = new_state(inst, snapshot);
            } else {
                state_ref::<M>(inst, "fmi2GetFMUstate", *state)?.snapshot = snapshot;
            }
            Ok(Status::Ok)
        })
    }
}

/// fmi2SetFMUstate.
///
/// # Safety
/// `state` from fmi2GetFMUstate / fmi2DeSerializeFMUstate of this model.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2SetFMUstate", M_ANY, |inst| {
            let b = state_ref::<M>(inst, "fmi2SetFMUstate", state)?;
            inst.restore(&b.snapshot)
        })
    }
}

/// fmi2FreeFMUstate: NULL or *NULL does nothing.
///
/// # Safety
/// `state` NULL or pointing to a state of this model.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2FreeFMUstate", M_ANY, |inst| {
            if state.is_null() || (*state).is_null() {
                return Ok(Status::Ok);
            }
            state_ref::<M>(inst, "fmi2FreeFMUstate", *state)?;
            inst.fmu_states.remove(&(*state as usize));
            drop(Box::from_raw(*state as *mut StateBox<M::State>));
            *state = std::ptr::null_mut();
            Ok(Status::Ok)
        })
    }
}

fn encode_state<M: Model>(func: &str, b: &StateBox<M::State>) -> Result<Vec<u8>, Failure> {
    crate::state::encode(M::description().guid(), &b.snapshot)
        .map_err(|e| Failure::refused(format!("{func}: {e}")))
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// Pointers as in the standard.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2SerializedFMUstateSize", M_ANY, |inst| {
            let b = state_ref::<M>(inst, "fmi2SerializedFMUstateSize", state)?;
            if size.is_null() {
                return Err(Failure::refused(
                    "fmi2SerializedFMUstateSize: size pointer is NULL",
                ));
            }
            *size = encode_state::<M>("fmi2SerializedFMUstateSize", b)?.len();
            Ok(Status::Ok)
        })
    }
}

/// fmi2SerializeFMUstate.
///
/// # Safety
/// `bytes` has room for `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2SerializeFMUstate", M_ANY, |inst| {
            let b = state_ref::<M>(inst, "fmi2SerializeFMUstate", state)?;
            let data = encode_state::<M>("fmi2SerializeFMUstate", b)?;
            if size < data.len() {
                return Err(Failure::refused(format!(
                    "fmi2SerializeFMUstate: buffer of {size} bytes is too small; {} needed (ask fmi2SerializedFMUstateSize)",
                    data.len()
                )));
            }
            let out = slice_mut(
                "fmi2SerializeFMUstate",
                "serializedState",
                bytes as *mut u8,
                data.len(),
            )?;
            out.copy_from_slice(&data);
            Ok(Status::Ok)
        })
    }
}

/// fmi2DeSerializeFMUstate: checks magic, version, guid, sizes and checksum.
///
/// # Safety
/// `bytes` holds `size` bytes; `state` is writable.
pub unsafe fn de_serialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2DeSerializeFMUstate", M_ANY, |inst| {
            if state.is_null() {
                return Err(Failure::refused(
                    "fmi2DeSerializeFMUstate: FMUstate pointer is NULL",
                ));
            }
            let data = slice(
                "fmi2DeSerializeFMUstate",
                "serializedState",
                bytes as *const u8,
                size,
            )?;
            let snapshot: Snapshot<M::State> = crate::state::decode(M::description().guid(), data)
                .map_err(|e| Failure::refused(format!("fmi2DeSerializeFMUstate: {e}")))?;
            if !(*state).is_null()
                && let Ok(b) = state_ref::<M>(inst, "fmi2DeSerializeFMUstate", *state)
            {
                b.snapshot = snapshot;
                return Ok(Status::Ok);
            }
            *state = new_state(inst, snapshot);
            Ok(Status::Ok)
        })
    }
}

/// A function this FMU does not provide: fmi2Error with a message.
///
/// # Safety
/// `c` as in [`guard`].
pub unsafe fn unsupported<M: Model>(c: fmi2Component, func: &str, why: &str) -> fmi2Status {
    unsafe {
        guard::<M>(c, func, M_ANY, |_| {
            Err(Failure::refused(format!("{func} is not supported: {why}")))
        })
    }
}

/// fmi2GetStatus / fmi2GetIntegerStatus / fmi2GetStringStatus: nothing is
/// asynchronous here, so these answer fmi2Discard (the spec's answer for a
/// status that is not available).
///
/// # Safety
/// `c` as in [`guard`].
pub unsafe fn status_unavailable<M: Model>(
    c: fmi2Component,
    func: &str,
    kind: fmi2StatusKind,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, func, M_STATUS, |_| {
            Err(Failure {
                status: Status::Discard,
                message: format!(
                    "{func}: status kind {kind} is not available (this FMU never steps asynchronously)"
                ),
                enter_error: false,
            })
        })
    }
}

/// fmi2GetRealStatus: fmi2LastSuccessfulTime.
///
/// # Safety
/// `value` writable.
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2GetRealStatus", M_STATUS, |inst| {
            if kind != fmi2LastSuccessfulTime {
                return Err(Failure {
                    status: Status::Discard,
                    message: format!(
                        "fmi2GetRealStatus: only fmi2LastSuccessfulTime (2) is available, not {kind}"
                    ),
                    enter_error: false,
                });
            }
            *slice_mut("fmi2GetRealStatus", "value", value, 1)?
                .first_mut()
                .expect("1") = inst.last_successful_time();
            Ok(Status::Ok)
        })
    }
}

/// fmi2GetBooleanStatus: fmi2Terminated.
///
/// # Safety
/// `value` writable.
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        guard::<M>(c, "fmi2GetBooleanStatus", M_STATUS, |inst| {
            if kind != fmi2Terminated {
                return Err(Failure {
                    status: Status::Discard,
                    message: format!(
                        "fmi2GetBooleanStatus: only fmi2Terminated (3) is available, not {kind}"
                    ),
                    enter_error: false,
                });
            }
            *slice_mut("fmi2GetBooleanStatus", "value", value, 1)?
                .first_mut()
                .expect("1") = if inst.terminated() {
                fmi2True
            } else {
                fmi2False
            };
            Ok(Status::Ok)
        })
    }
}

//! All raw-pointer and foreign-function code of the importer.
//!
//! This is the only module of `fmu-runner` that uses `unsafe`. An importer
//! cannot avoid it: it loads a shared library it did not build, calls C
//! functions through pointers resolved by name, and hands C callbacks to the
//! FMU. Each `unsafe` block carries a SAFETY comment naming the invariant it
//! relies on. Everything this module exports is a safe API.
//!
//! The variadic `fmi2CallbackLogger` and the memory callbacks are written in C
//! (`csrc/callbacks.c`, compiled by `build.rs`): the logger formats the message
//! with `vsnprintf` and forwards the finished text to [`forward_log`] through a
//! function pointer stored at the start of the component environment.

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::fmt;
use std::path::{Path, PathBuf};
use std::ptr::{self, NonNull};
use std::sync::Arc;

use crate::error::{Error, Result};

/// An `fmi2Status` value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// fmi2OK.
    Ok,
    /// fmi2Warning.
    Warning,
    /// fmi2Discard.
    Discard,
    /// fmi2Error.
    Error,
    /// fmi2Fatal.
    Fatal,
    /// fmi2Pending.
    Pending,
}

impl Status {
    /// Converts the C enum value; unknown values count as fmi2Error.
    pub fn from_raw(raw: c_int) -> Self {
        match raw {
            0 => Self::Ok,
            1 => Self::Warning,
            2 => Self::Discard,
            4 => Self::Fatal,
            5 => Self::Pending,
            _ => Self::Error,
        }
    }

    /// The C name, e.g. "fmi2Warning".
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Ok => "fmi2OK",
            Self::Warning => "fmi2Warning",
            Self::Discard => "fmi2Discard",
            Self::Error => "fmi2Error",
            Self::Fatal => "fmi2Fatal",
            Self::Pending => "fmi2Pending",
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One message the FMU sent to the logger callback (or the importer logged
/// about a call, e.g. a warning status).
#[derive(Debug, Clone, PartialEq)]
pub struct LogMessage {
    /// The instance name the FMU passed.
    pub instance: String,
    /// The status the FMU passed.
    pub status: Status,
    /// The log category the FMU passed ("" when NULL).
    pub category: String,
    /// The formatted message.
    pub message: String,
}

impl fmt::Display for LogMessage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "[{}] {} [{}] {}",
            self.instance, self.status, self.category, self.message
        )
    }
}

/// Where log messages go. The default prints each message to stderr.
pub type LogSink = Arc<dyn Fn(&LogMessage) + Send + Sync>;

/// The default sink: one line per message on stderr.
pub fn stderr_sink() -> LogSink {
    Arc::new(|m: &LogMessage| eprintln!("{m}"))
}

type Component = *mut c_void;
type RawState = *mut c_void;
type ForwardFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);
type LoggerFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

unsafe extern "C" {
    fn fmu_runner_logger(
        env: *mut c_void,
        instance: *const c_char,
        status: c_int,
        category: *const c_char,
        format: *const c_char,
        ...
    );
    fn fmu_runner_allocate(nobj: usize, size: usize) -> *mut c_void;
    fn fmu_runner_free(obj: *mut c_void);
}

/// `fmi2CallbackFunctions`.
#[repr(C)]
struct CallbackFunctions {
    logger: LoggerFn,
    allocate_memory: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    free_memory: unsafe extern "C" fn(*mut c_void),
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    component_environment: *mut c_void,
}

/// The component environment. `forward` must stay the first field: the C
/// logger reads it through a pointer to this struct.
#[repr(C)]
struct LogContext {
    forward: ForwardFn,
    sink: LogSink,
}

/// Turns a possibly-NULL C string into an owned String (lossy UTF-8).
///
/// # Safety
/// `p` must be NULL or point to a NUL-terminated string valid for the call.
unsafe fn owned_str(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the caller guarantees a valid NUL-terminated string.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// Called by the C logger with the formatted message.
unsafe extern "C" fn forward_log(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: env is the componentEnvironment we passed to fmi2Instantiate: a
    // pointer to a LogContext boxed inside the Instance, which outlives every
    // call the FMU can make (it is freed after fmi2FreeInstance returns).
    let ctx = unsafe { &*(env as *const LogContext) };
    // SAFETY: the FMI standard requires NUL-terminated strings (or NULL, which
    // owned_str handles); the C side passes its formatted buffer as message.
    let msg = unsafe {
        LogMessage {
            instance: owned_str(instance),
            status: Status::from_raw(status),
            category: owned_str(category),
            message: owned_str(message),
        }
    };
    // A panicking sink must not unwind into C.
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| (ctx.sink)(&msg)));
}

macro_rules! api {
    (
        required { $($rname:ident : $rsym:literal => fn($($rarg:ty),*) $(-> $rret:ty)?;)* }
        optional { $($oname:ident : $osym:literal => fn($($oarg:ty),*) $(-> $oret:ty)?;)* }
    ) => {
        /// The fmi2 functions resolved from one shared library.
        pub(crate) struct Api {
            $($rname: unsafe extern "C" fn($($rarg),*) $(-> $rret)?,)*
            $($oname: Option<unsafe extern "C" fn($($oarg),*) $(-> $oret)?>,)*
            path: PathBuf,
            // Declared last so that it is dropped (unloaded) after the pointers.
            _library: libloading::Library,
        }

        impl Api {
            /// Loads the library and resolves all functions.
            pub(crate) fn load(path: &Path) -> Result<Self> {
                // SAFETY: loading a library runs its initialisers. That is the
                // point of an importer: the user asked to run this FMU.
                let library = unsafe { libloading::Library::new(path) }.map_err(|source| {
                    Error::LoadLibrary { path: path.to_path_buf(), source }
                })?;
                $(
                    // SAFETY: the symbol is the fmi2 function of this name; its C
                    // signature is fixed by the FMI 2.0 standard and matches the
                    // declared Rust type. The pointer stays valid while `library`
                    // is loaded, and `library` is stored in the same struct.
                    let $rname = unsafe {
                        library.get::<unsafe extern "C" fn($($rarg),*) $(-> $rret)?>($rsym)
                    }
                    .map(|s| *s)
                    .map_err(|_| Error::MissingSymbol {
                        symbol: $rsym.to_owned(),
                        path: path.to_path_buf(),
                    })?;
                )*
                $(
                    // SAFETY: as above; an absent optional function becomes None.
                    let $oname = unsafe {
                        library.get::<unsafe extern "C" fn($($oarg),*) $(-> $oret)?>($osym)
                    }
                    .ok()
                    .map(|s| *s);
                )*
                Ok(Self { $($rname,)* $($oname,)* path: path.to_path_buf(), _library: library })
            }
        }
    };
}

api! {
    required {
        instantiate: "fmi2Instantiate" => fn(*const c_char, c_int, *const c_char, *const c_char, *const CallbackFunctions, c_int, c_int) -> Component;
        free_instance: "fmi2FreeInstance" => fn(Component);
        setup_experiment: "fmi2SetupExperiment" => fn(Component, c_int, f64, f64, c_int, f64) -> c_int;
        enter_initialization_mode: "fmi2EnterInitializationMode" => fn(Component) -> c_int;
        exit_initialization_mode: "fmi2ExitInitializationMode" => fn(Component) -> c_int;
        terminate: "fmi2Terminate" => fn(Component) -> c_int;
        get_real: "fmi2GetReal" => fn(Component, *const u32, usize, *mut f64) -> c_int;
        get_integer: "fmi2GetInteger" => fn(Component, *const u32, usize, *mut c_int) -> c_int;
        get_boolean: "fmi2GetBoolean" => fn(Component, *const u32, usize, *mut c_int) -> c_int;
        get_string: "fmi2GetString" => fn(Component, *const u32, usize, *mut *const c_char) -> c_int;
        set_real: "fmi2SetReal" => fn(Component, *const u32, usize, *const f64) -> c_int;
        set_integer: "fmi2SetInteger" => fn(Component, *const u32, usize, *const c_int) -> c_int;
        set_boolean: "fmi2SetBoolean" => fn(Component, *const u32, usize, *const c_int) -> c_int;
        set_string: "fmi2SetString" => fn(Component, *const u32, usize, *const *const c_char) -> c_int;
        do_step: "fmi2DoStep" => fn(Component, f64, f64, c_int) -> c_int;
    }
    optional {
        get_types_platform: "fmi2GetTypesPlatform" => fn() -> *const c_char;
        get_version: "fmi2GetVersion" => fn() -> *const c_char;
        set_debug_logging: "fmi2SetDebugLogging" => fn(Component, c_int, usize, *const *const c_char) -> c_int;
        reset: "fmi2Reset" => fn(Component) -> c_int;
        get_fmu_state: "fmi2GetFMUstate" => fn(Component, *mut RawState) -> c_int;
        set_fmu_state: "fmi2SetFMUstate" => fn(Component, RawState) -> c_int;
        free_fmu_state: "fmi2FreeFMUstate" => fn(Component, *mut RawState) -> c_int;
        serialized_fmu_state_size: "fmi2SerializedFMUstateSize" => fn(Component, RawState, *mut usize) -> c_int;
        serialize_fmu_state: "fmi2SerializeFMUstate" => fn(Component, RawState, *mut u8, usize) -> c_int;
        deserialize_fmu_state: "fmi2DeSerializeFMUstate" => fn(Component, *const u8, usize, *mut RawState) -> c_int;
        cancel_step: "fmi2CancelStep" => fn(Component) -> c_int;
        get_status: "fmi2GetStatus" => fn(Component, c_int, *mut c_int) -> c_int;
        get_real_status: "fmi2GetRealStatus" => fn(Component, c_int, *mut f64) -> c_int;
        get_integer_status: "fmi2GetIntegerStatus" => fn(Component, c_int, *mut c_int) -> c_int;
        get_boolean_status: "fmi2GetBooleanStatus" => fn(Component, c_int, *mut c_int) -> c_int;
        get_string_status: "fmi2GetStringStatus" => fn(Component, c_int, *mut *const c_char) -> c_int;
        get_directional_derivative: "fmi2GetDirectionalDerivative" => fn(Component, *const u32, usize, *const u32, usize, *const f64, *mut f64) -> c_int;
        set_real_input_derivatives: "fmi2SetRealInputDerivatives" => fn(Component, *const u32, usize, *const c_int, *const f64) -> c_int;
        get_real_output_derivatives: "fmi2GetRealOutputDerivatives" => fn(Component, *const u32, usize, *const c_int, *mut f64) -> c_int;
    }
}

impl Api {
    /// The path of the loaded library.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// `fmi2GetTypesPlatform()`, when exported.
    pub(crate) fn types_platform(&self) -> Option<String> {
        let f = self.get_types_platform?;
        // SAFETY: the function takes no arguments and returns a static string.
        Some(unsafe { owned_str(f()) })
    }

    /// `fmi2GetVersion()`, when exported.
    pub(crate) fn version(&self) -> Option<String> {
        let f = self.get_version?;
        // SAFETY: the function takes no arguments and returns a static string.
        Some(unsafe { owned_str(f()) })
    }
}

/// `fmi2StatusKind` values.
const FMI2_DO_STEP_STATUS: c_int = 0;
const FMI2_PENDING_STATUS: c_int = 1;
const FMI2_LAST_SUCCESSFUL_TIME: c_int = 2;
const FMI2_TERMINATED: c_int = 3;

/// An opaque FMU state (`fmi2FMUstate`) owned by the [`Instance`] that made it.
///
/// Free it with [`Instance::free_state`]; states still alive are freed when
/// the instance is dropped.
#[derive(Debug, PartialEq, Eq)]
pub struct FmuState {
    ptr: usize,
}

/// Options for [`crate::Fmu::instantiate`].
#[derive(Clone)]
pub struct InstanceOptions {
    /// `visible` argument of fmi2Instantiate.
    pub visible: bool,
    /// `loggingOn` argument of fmi2Instantiate; also enables all categories
    /// through fmi2SetDebugLogging.
    pub logging_on: bool,
    /// Where log messages go (default: stderr).
    pub log_sink: LogSink,
}

impl Default for InstanceOptions {
    fn default() -> Self {
        Self {
            visible: false,
            logging_on: false,
            log_sink: stderr_sink(),
        }
    }
}

/// A live FMU instance (an `fmi2Component`), freed with fmi2FreeInstance on drop.
pub struct Instance<'fmu> {
    fmu: &'fmu crate::Fmu,
    component: NonNull<c_void>,
    name: String,
    states: Vec<usize>,
    // Both boxes are referenced by the FMU through raw pointers: keep them
    // alive (and unmoved) until fmi2FreeInstance has returned.
    _callbacks: Box<CallbackFunctions>,
    log: Box<LogContext>,
}

impl fmt::Debug for Instance<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .field("model", &self.fmu.model_description().model_name)
            .finish_non_exhaustive()
    }
}

fn cstring(what: &str, text: &str) -> Result<CString> {
    CString::new(text).map_err(|_| Error::InvalidValue {
        name: what.to_owned(),
        value: text.to_owned(),
        reason: "contains a NUL character".to_owned(),
    })
}

impl<'fmu> Instance<'fmu> {
    pub(crate) fn new(
        fmu: &'fmu crate::Fmu,
        name: &str,
        options: &InstanceOptions,
    ) -> Result<Self> {
        let md = fmu.model_description();
        let api = fmu.api();
        let c_name = cstring("instanceName", name)?;
        let c_guid = cstring("guid", &md.guid)?;
        let c_uri = cstring("fmuResourceLocation", &fmu.resource_uri())?;
        let mut log = Box::new(LogContext {
            forward: forward_log,
            sink: options.log_sink.clone(),
        });
        let callbacks = Box::new(CallbackFunctions {
            logger: fmu_runner_logger,
            allocate_memory: fmu_runner_allocate,
            free_memory: fmu_runner_free,
            step_finished: None,
            component_environment: (&mut *log as *mut LogContext).cast(),
        });
        // SAFETY: all strings are NUL-terminated and live across the call; the
        // callbacks struct and the environment it points to are boxed and kept
        // in the returned Instance until after fmi2FreeInstance.
        let raw = unsafe {
            (api.instantiate)(
                c_name.as_ptr(),
                1, // fmi2CoSimulation
                c_guid.as_ptr(),
                c_uri.as_ptr(),
                &*callbacks,
                c_int::from(options.visible),
                c_int::from(options.logging_on),
            )
        };
        let component = NonNull::new(raw).ok_or_else(|| Error::InstantiateFailed {
            instance: name.to_owned(),
            model: md.model_name.clone(),
        })?;
        let inst = Self {
            fmu,
            component,
            name: name.to_owned(),
            states: Vec::new(),
            _callbacks: callbacks,
            log,
        };
        if options.logging_on
            && let Some(f) = api.set_debug_logging
        {
            // SAFETY: valid component; nCategories = 0 with NULL means "all".
            let st = unsafe { f(inst.c(), 1, 0, ptr::null()) };
            inst.check("fmi2SetDebugLogging", st)?;
        }
        Ok(inst)
    }

    fn c(&self) -> Component {
        self.component.as_ptr()
    }

    fn api(&self) -> &crate::ffi::Api {
        self.fmu.api()
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The FMU this instance belongs to.
    pub fn fmu(&self) -> &'fmu crate::Fmu {
        self.fmu
    }

    /// Sends a message to this instance's log sink (used for importer notes).
    pub fn log(&self, status: Status, category: &str, message: &str) {
        (self.log.sink)(&LogMessage {
            instance: self.name.clone(),
            status,
            category: category.to_owned(),
            message: message.to_owned(),
        });
    }

    /// Maps a raw status: OK and Warning pass (Warning is logged), Discard and
    /// worse become errors.
    pub(crate) fn check(&self, function: &'static str, raw: c_int) -> Result<Status> {
        match Status::from_raw(raw) {
            Status::Ok => Ok(Status::Ok),
            Status::Warning => {
                self.log(
                    Status::Warning,
                    "fmu-runner",
                    &format!("{function} returned fmi2Warning"),
                );
                Ok(Status::Warning)
            }
            Status::Discard => Err(Error::Discard { function }),
            status => Err(Error::Status { function, status }),
        }
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<Status> {
        // SAFETY: valid component; scalar arguments only.
        let st = unsafe {
            (self.api().setup_experiment)(
                self.c(),
                c_int::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", st)
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Result<Status> {
        // SAFETY: valid component.
        let st = unsafe { (self.api().enter_initialization_mode)(self.c()) };
        self.check("fmi2EnterInitializationMode", st)
    }

    /// fmi2ExitInitializationMode.
    pub fn exit_initialization_mode(&mut self) -> Result<Status> {
        // SAFETY: valid component.
        let st = unsafe { (self.api().exit_initialization_mode)(self.c()) };
        self.check("fmi2ExitInitializationMode", st)
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Result<Status> {
        // SAFETY: valid component.
        let st = unsafe { (self.api().terminate)(self.c()) };
        self.check("fmi2Terminate", st)
    }

    /// fmi2Reset (optional function).
    pub fn reset(&mut self) -> Result<Status> {
        let f = self.api().reset.ok_or(Error::Unsupported {
            symbol: "fmi2Reset",
            purpose: "resetting an instance",
        })?;
        // SAFETY: valid component.
        let st = unsafe { f(self.c()) };
        self.check("fmi2Reset", st)
    }

    /// fmi2DoStep. Returns `Err(Error::Discard)` when the FMU discards the step.
    pub fn do_step(
        &mut self,
        current_time: f64,
        step: f64,
        no_set_fmu_state_prior: bool,
    ) -> Result<Status> {
        // SAFETY: valid component; scalar arguments only.
        let st = unsafe {
            (self.api().do_step)(
                self.c(),
                current_time,
                step,
                c_int::from(no_set_fmu_state_prior),
            )
        };
        self.check("fmi2DoStep", st)
    }

    /// fmi2CancelStep (optional function).
    pub fn cancel_step(&mut self) -> Result<Status> {
        let f = self.api().cancel_step.ok_or(Error::Unsupported {
            symbol: "fmi2CancelStep",
            purpose: "cancelling an asynchronous step",
        })?;
        // SAFETY: valid component.
        let st = unsafe { f(self.c()) };
        self.check("fmi2CancelStep", st)
    }

    fn lengths(vrs: usize, values: usize) -> Result<()> {
        if vrs == values {
            Ok(())
        } else {
            Err(Error::Options(format!(
                "{vrs} value references but {values} values"
            )))
        }
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[u32]) -> Result<Vec<f64>> {
        let mut out = vec![0.0; vrs.len()];
        // SAFETY: vrs and out both hold vrs.len() elements.
        let st =
            unsafe { (self.api().get_real)(self.c(), vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmi2GetReal", st)?;
        Ok(out)
    }

    /// fmi2GetReal into a buffer of the caller's (no allocation).
    pub fn get_real_into(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<Status> {
        Self::lengths(vrs.len(), out.len())?;
        // SAFETY: vrs and out both hold vrs.len() elements.
        let st =
            unsafe { (self.api().get_real)(self.c(), vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmi2GetReal", st)
    }

    /// fmi2GetInteger (also for Enumeration variables).
    pub fn get_integer(&mut self, vrs: &[u32]) -> Result<Vec<i32>> {
        let mut out: Vec<c_int> = vec![0; vrs.len()];
        // SAFETY: vrs and out both hold vrs.len() elements.
        let st = unsafe {
            (self.api().get_integer)(self.c(), vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        self.check("fmi2GetInteger", st)?;
        Ok(out)
    }

    /// fmi2GetInteger into a buffer of the caller's (no allocation).
    pub fn get_integer_into(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<Status> {
        Self::lengths(vrs.len(), out.len())?;
        // SAFETY: vrs and out both hold vrs.len() elements (fmi2Integer is a C int).
        let st = unsafe {
            (self.api().get_integer)(self.c(), vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        self.check("fmi2GetInteger", st)
    }

    /// fmi2GetBoolean into a buffer of the caller's (no allocation), as the
    /// C values (0 false, anything else true).
    pub fn get_boolean_into(&mut self, vrs: &[u32], out: &mut [c_int]) -> Result<Status> {
        Self::lengths(vrs.len(), out.len())?;
        // SAFETY: vrs and out both hold vrs.len() elements (fmi2Boolean is a C int).
        let st = unsafe {
            (self.api().get_boolean)(self.c(), vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        self.check("fmi2GetBoolean", st)
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[u32]) -> Result<Vec<bool>> {
        let mut out: Vec<c_int> = vec![0; vrs.len()];
        // SAFETY: vrs and out both hold vrs.len() elements.
        let st = unsafe {
            (self.api().get_boolean)(self.c(), vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        self.check("fmi2GetBoolean", st)?;
        Ok(out.into_iter().map(|b| b != 0).collect())
    }

    /// fmi2GetString (the strings are copied immediately).
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>> {
        let mut out: Vec<*const c_char> = vec![ptr::null(); vrs.len()];
        // SAFETY: vrs and out both hold vrs.len() elements.
        let st =
            unsafe { (self.api().get_string)(self.c(), vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmi2GetString", st)?;
        // SAFETY: the FMU returns NUL-terminated strings (or NULL) valid until
        // the next call on this instance; we copy them before any other call.
        Ok(out.into_iter().map(|p| unsafe { owned_str(p) }).collect())
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<Status> {
        Self::lengths(vrs.len(), values.len())?;
        // SAFETY: both slices hold vrs.len() elements.
        let st =
            unsafe { (self.api().set_real)(self.c(), vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check("fmi2SetReal", st)
    }

    /// fmi2SetInteger (also for Enumeration variables).
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<Status> {
        Self::lengths(vrs.len(), values.len())?;
        // SAFETY: both slices hold vrs.len() elements; i32 is c_int here.
        let st =
            unsafe { (self.api().set_integer)(self.c(), vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check("fmi2SetInteger", st)
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<Status> {
        Self::lengths(vrs.len(), values.len())?;
        let raw: Vec<c_int> = values.iter().map(|&b| c_int::from(b)).collect();
        // SAFETY: both slices hold vrs.len() elements.
        let st =
            unsafe { (self.api().set_boolean)(self.c(), vrs.as_ptr(), vrs.len(), raw.as_ptr()) };
        self.check("fmi2SetBoolean", st)
    }

    /// fmi2SetString.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<Status> {
        Self::lengths(vrs.len(), values.len())?;
        let owned = values
            .iter()
            .map(|v| cstring("string value", v))
            .collect::<Result<Vec<CString>>>()?;
        let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: both arrays hold vrs.len() elements; the CStrings outlive the call.
        let st =
            unsafe { (self.api().set_string)(self.c(), vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) };
        self.check("fmi2SetString", st)
    }

    /// fmi2SetRealInputDerivatives (optional function): `orders[i]`-th time
    /// derivative of input `vrs[i]`.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<Status> {
        Self::lengths(vrs.len(), orders.len())?;
        Self::lengths(vrs.len(), values.len())?;
        let f = self
            .api()
            .set_real_input_derivatives
            .ok_or(Error::Unsupported {
                symbol: "fmi2SetRealInputDerivatives",
                purpose: "setting input derivatives",
            })?;
        // SAFETY: all three slices hold vrs.len() elements.
        let st = unsafe {
            f(
                self.c(),
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        };
        self.check("fmi2SetRealInputDerivatives", st)
    }

    /// fmi2GetRealOutputDerivatives (optional function).
    pub fn get_real_output_derivatives(&mut self, vrs: &[u32], orders: &[i32]) -> Result<Vec<f64>> {
        Self::lengths(vrs.len(), orders.len())?;
        let f = self
            .api()
            .get_real_output_derivatives
            .ok_or(Error::Unsupported {
                symbol: "fmi2GetRealOutputDerivatives",
                purpose: "reading output derivatives",
            })?;
        let mut out = vec![0.0; vrs.len()];
        // SAFETY: vrs, orders and out all hold vrs.len() elements.
        let st = unsafe {
            f(
                self.c(),
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        self.check("fmi2GetRealOutputDerivatives", st)?;
        Ok(out)
    }

    /// fmi2GetDirectionalDerivative (optional function): the derivative of the
    /// `unknowns` along the seed `seed` of the `knowns`.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
    ) -> Result<Vec<f64>> {
        Self::lengths(knowns.len(), seed.len())?;
        let f = self
            .api()
            .get_directional_derivative
            .ok_or(Error::Unsupported {
                symbol: "fmi2GetDirectionalDerivative",
                purpose: "computing directional derivatives",
            })?;
        let mut out = vec![0.0; unknowns.len()];
        // SAFETY: unknowns/out and knowns/seed have matching lengths.
        let st = unsafe {
            f(
                self.c(),
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        self.check("fmi2GetDirectionalDerivative", st)?;
        Ok(out)
    }

    /// fmi2GetFMUstate into a new state.
    pub fn get_state(&mut self) -> Result<FmuState> {
        let f = self.api().get_fmu_state.ok_or(Error::Unsupported {
            symbol: "fmi2GetFMUstate",
            purpose: "saving the FMU state",
        })?;
        let mut raw: RawState = ptr::null_mut();
        // SAFETY: valid component; `raw` is NULL so the FMU allocates a new state.
        let st = unsafe { f(self.c(), &mut raw) };
        self.check("fmi2GetFMUstate", st)?;
        self.adopt(raw, "fmi2GetFMUstate")
    }

    /// fmi2GetFMUstate into an existing state (the FMU overwrites it).
    pub fn update_state(&mut self, state: &FmuState) -> Result<Status> {
        self.own(state)?;
        let f = self.api().get_fmu_state.ok_or(Error::Unsupported {
            symbol: "fmi2GetFMUstate",
            purpose: "saving the FMU state",
        })?;
        let mut raw: RawState = state.ptr as RawState;
        // SAFETY: valid component; `raw` is a state this instance made.
        let st = unsafe { f(self.c(), &mut raw) };
        let status = self.check("fmi2GetFMUstate", st)?;
        if raw as usize != state.ptr {
            return Err(Error::Options(
                "fmi2GetFMUstate replaced an existing state pointer".to_owned(),
            ));
        }
        Ok(status)
    }

    /// fmi2SetFMUstate.
    pub fn set_state(&mut self, state: &FmuState) -> Result<Status> {
        self.own(state)?;
        let f = self.api().set_fmu_state.ok_or(Error::Unsupported {
            symbol: "fmi2SetFMUstate",
            purpose: "restoring the FMU state",
        })?;
        // SAFETY: valid component; the state was made by this instance and not freed.
        let st = unsafe { f(self.c(), state.ptr as RawState) };
        self.check("fmi2SetFMUstate", st)
    }

    /// fmi2FreeFMUstate.
    pub fn free_state(&mut self, state: FmuState) -> Result<Status> {
        self.own(&state)?;
        self.states.retain(|&p| p != state.ptr);
        let f = self.api().free_fmu_state.ok_or(Error::Unsupported {
            symbol: "fmi2FreeFMUstate",
            purpose: "freeing an FMU state",
        })?;
        let mut raw = state.ptr as RawState;
        // SAFETY: valid component; the state was made by this instance and is
        // removed from the live list, so it is freed exactly once.
        let st = unsafe { f(self.c(), &mut raw) };
        self.check("fmi2FreeFMUstate", st)
    }

    /// fmi2SerializedFMUstateSize + fmi2SerializeFMUstate.
    pub fn serialize_state(&mut self, state: &FmuState) -> Result<Vec<u8>> {
        self.own(state)?;
        let size_fn = self
            .api()
            .serialized_fmu_state_size
            .ok_or(Error::Unsupported {
                symbol: "fmi2SerializedFMUstateSize",
                purpose: "serializing the FMU state",
            })?;
        let ser_fn = self.api().serialize_fmu_state.ok_or(Error::Unsupported {
            symbol: "fmi2SerializeFMUstate",
            purpose: "serializing the FMU state",
        })?;
        let mut size = 0usize;
        // SAFETY: valid component and state; `size` is a valid out pointer.
        let st = unsafe { size_fn(self.c(), state.ptr as RawState, &mut size) };
        self.check("fmi2SerializedFMUstateSize", st)?;
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` holds exactly `size` bytes as the FMU asked for.
        let st = unsafe { ser_fn(self.c(), state.ptr as RawState, bytes.as_mut_ptr(), size) };
        self.check("fmi2SerializeFMUstate", st)?;
        Ok(bytes)
    }

    /// fmi2DeSerializeFMUstate into a new state.
    pub fn deserialize_state(&mut self, bytes: &[u8]) -> Result<FmuState> {
        let f = self.api().deserialize_fmu_state.ok_or(Error::Unsupported {
            symbol: "fmi2DeSerializeFMUstate",
            purpose: "deserializing an FMU state",
        })?;
        let mut raw: RawState = ptr::null_mut();
        // SAFETY: `bytes` is valid for bytes.len() bytes; `raw` is NULL so the
        // FMU allocates a new state.
        let st = unsafe { f(self.c(), bytes.as_ptr(), bytes.len(), &mut raw) };
        self.check("fmi2DeSerializeFMUstate", st)?;
        self.adopt(raw, "fmi2DeSerializeFMUstate")
    }

    fn adopt(&mut self, raw: RawState, function: &'static str) -> Result<FmuState> {
        if raw.is_null() {
            return Err(Error::Status {
                function,
                status: Status::Error,
            });
        }
        let ptr = raw as usize;
        if !self.states.contains(&ptr) {
            self.states.push(ptr);
        }
        Ok(FmuState { ptr })
    }

    fn own(&self, state: &FmuState) -> Result<()> {
        if self.states.contains(&state.ptr) {
            Ok(())
        } else {
            Err(Error::ForeignState {
                instance: self.name.clone(),
            })
        }
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime); None when not exported or refused.
    pub fn last_successful_time(&mut self) -> Option<f64> {
        let f = self.api().get_real_status?;
        let mut t = 0.0;
        // SAFETY: valid component; `t` is a valid out pointer.
        let st = unsafe { f(self.c(), FMI2_LAST_SUCCESSFUL_TIME, &mut t) };
        (Status::from_raw(st) == Status::Ok).then_some(t)
    }

    /// fmi2GetBooleanStatus(fmi2Terminated); None when not exported or refused.
    pub fn terminated(&mut self) -> Option<bool> {
        let f = self.api().get_boolean_status?;
        let mut b: c_int = 0;
        // SAFETY: valid component; `b` is a valid out pointer.
        let st = unsafe { f(self.c(), FMI2_TERMINATED, &mut b) };
        (Status::from_raw(st) == Status::Ok).then_some(b != 0)
    }

    /// fmi2GetStatus(fmi2DoStepStatus); None when not exported or refused.
    pub fn do_step_status(&mut self) -> Option<Status> {
        let f = self.api().get_status?;
        let mut s: c_int = 0;
        // SAFETY: valid component; `s` is a valid out pointer.
        let st = unsafe { f(self.c(), FMI2_DO_STEP_STATUS, &mut s) };
        (Status::from_raw(st) == Status::Ok).then(|| Status::from_raw(s))
    }

    /// fmi2GetStringStatus(fmi2PendingStatus); None when not exported or refused.
    pub fn pending_status(&mut self) -> Option<String> {
        let f = self.api().get_string_status?;
        let mut p: *const c_char = ptr::null();
        // SAFETY: valid component; `p` is a valid out pointer.
        let st = unsafe { f(self.c(), FMI2_PENDING_STATUS, &mut p) };
        // SAFETY: on success the FMU returns a NUL-terminated string or NULL.
        (Status::from_raw(st) == Status::Ok).then(|| unsafe { owned_str(p) })
    }

    /// fmi2GetIntegerStatus for a raw status kind; None when not exported or refused.
    pub fn integer_status(&mut self, kind: i32) -> Option<i32> {
        let f = self.api().get_integer_status?;
        let mut v: c_int = 0;
        // SAFETY: valid component; `v` is a valid out pointer.
        let st = unsafe { f(self.c(), kind, &mut v) };
        (Status::from_raw(st) == Status::Ok).then_some(v)
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        if let Some(free_state) = self.api().free_fmu_state {
            for ptr in std::mem::take(&mut self.states) {
                let mut raw = ptr as RawState;
                // SAFETY: each pointer is a live state made by this instance.
                unsafe { free_state(self.c(), &mut raw) };
            }
        }
        // SAFETY: the component is valid and freed exactly once, here; the
        // callback boxes are dropped only after this call returns.
        unsafe { (self.api().free_instance)(self.c()) };
    }
}

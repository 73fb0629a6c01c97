//! One FMU instance: the FMI 2.0 state machine, checked get/set, stepping,
//! FMU state snapshots. Pure Rust apart from calling the host's logger.

use std::ffi::CString;

use serde::{Deserialize, Serialize};

use crate::ffi;
use crate::model::{Environment, Model, ModelError};
use crate::values::Values;
use crate::variables::{Causality, Kind, Value, ValueRef, Variability, Variable};

/// Status of an FMI call, as seen by the Rust side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// fmi2OK
    Ok,
    /// fmi2Warning
    Warning,
    /// fmi2Discard
    Discard,
    /// fmi2Error
    Error,
    /// fmi2Fatal
    Fatal,
}

impl Status {
    /// The C value.
    pub fn to_c(self) -> ffi::fmi2Status {
        match self {
            Status::Ok => ffi::fmi2OK,
            Status::Warning => ffi::fmi2Warning,
            Status::Discard => ffi::fmi2Discard,
            Status::Error => ffi::fmi2Error,
            Status::Fatal => ffi::fmi2Fatal,
        }
    }

    fn category(self) -> &'static str {
        match self {
            Status::Ok => "logEvents",
            Status::Warning => "logStatusWarning",
            Status::Discard => "logStatusDiscard",
            Status::Error => "logStatusError",
            Status::Fatal => "logStatusFatal",
        }
    }
}

/// The states of the FMI 2.0 Co-Simulation state machine (spec §4.2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// Ready for fmi2DoStep.
    StepComplete,
    /// fmi2DoStep returned fmi2Discard: the model cannot go on.
    StepFailed,
    /// After fmi2Terminate.
    Terminated,
    /// A call failed with fmi2Error: only get, reset, set-state and free.
    Error,
    /// A call failed with fmi2Fatal (a caught panic): only free.
    Fatal,
}

impl Phase {
    /// Bit of this phase in a [`Mask`].
    pub const fn bit(self) -> u8 {
        1 << (self as u8)
    }
}

/// A set of phases in which a function may be called.
#[derive(Debug, Clone, Copy)]
pub struct Mask(pub u8);

impl Mask {
    /// Every phase but Fatal.
    pub const NOT_FATAL: Mask = Mask(0x7F & !Phase::Fatal.bit());

    /// Whether `phase` is in the mask.
    pub fn allows(self, phase: Phase) -> bool {
        self.0 & phase.bit() != 0
    }

    /// The phases in the mask, for error messages.
    pub fn describe(self) -> String {
        use Phase::*;
        [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            Terminated,
            Error,
            Fatal,
        ]
        .into_iter()
        .filter(|p| self.allows(*p))
        .map(|p| format!("{p:?}"))
        .collect::<Vec<_>>()
        .join(", ")
    }
}

/// A failed call: status and message. `enter_error` moves the instance to
/// the Error phase (the model's state is no longer trustworthy); a call that
/// was refused before it changed anything leaves the instance as it was.
#[derive(Debug, Clone)]
pub struct Failure {
    /// The status to return.
    pub status: Status,
    /// The log message.
    pub message: String,
    /// Whether the instance moves to the Error phase.
    pub enter_error: bool,
}

impl Failure {
    /// A refused call: fmi2Error, nothing changed.
    pub fn refused(message: impl Into<String>) -> Self {
        Failure {
            status: Status::Error,
            message: message.into(),
            enter_error: false,
        }
    }

    /// A failed computation: fmi2Error, instance enters the Error phase.
    pub fn error(message: impl Into<String>) -> Self {
        Failure {
            status: Status::Error,
            message: message.into(),
            enter_error: true,
        }
    }
}

/// The host's logger and the categories it wants.
pub(crate) struct Logger {
    callback: ffi::fmi2CallbackLogger,
    env: ffi::fmi2ComponentEnvironment,
    instance_name: CString,
    /// Debug logging switched on (fmi2Instantiate loggingOn / fmi2SetDebugLogging).
    pub(crate) debug: bool,
    /// Categories enabled by fmi2SetDebugLogging (empty: all of them).
    pub(crate) categories: Vec<String>,
}

fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

impl Logger {
    pub(crate) fn new(
        callback: ffi::fmi2CallbackLogger,
        env: ffi::fmi2ComponentEnvironment,
        instance_name: &str,
        debug: bool,
    ) -> Self {
        Logger {
            callback,
            env,
            instance_name: c_text(instance_name),
            debug,
            categories: Vec::new(),
        }
    }

    /// Sends a message to the host. Warnings and worse are always sent;
    /// other messages only when debug logging is on for their category.
    pub(crate) fn log(&self, status: Status, category: &str, message: &str) {
        let wanted = status >= Status::Warning
            || (self.debug
                && (self.categories.is_empty()
                    || self
                        .categories
                        .iter()
                        .any(|c| c == category || c == "logAll")));
        if !wanted {
            return;
        }
        if let Some(callback) = self.callback {
            let category = c_text(category);
            let message = c_text(message);
            // SAFETY: the callback was given by the host for exactly this use;
            // all strings are valid NUL-terminated C strings that outlive the
            // call; the format is the literal "%s" so host printf never
            // interprets user text.
            unsafe {
                callback(
                    self.env,
                    self.instance_name.as_ptr(),
                    status.to_c(),
                    category.as_ptr(),
                    c"%s".as_ptr(),
                    message.as_ptr(),
                );
            }
        }
    }
}

/// A copy of everything needed to continue: fmi2GetFMUstate / serialization.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Snapshot<S> {
    pub(crate) phase: Phase,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) values: Values,
    pub(crate) state: Option<S>,
    pub(crate) terminated: bool,
    pub(crate) last_successful_time: f64,
}

/// One FMU instance.
pub struct Instance<M: Model> {
    pub(crate) phase: Phase,
    pub(crate) logger: Logger,
    env: Environment,
    values: Values,
    model: Option<M>,
    state: Option<M::State>,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    /// A parameter changed since the model was built.
    model_stale: bool,
    /// Something changed since the outputs were computed.
    outputs_stale: bool,
    terminated: bool,
    last_successful_time: f64,
    /// Strings handed out by fmi2GetString; valid until the next call.
    pub(crate) string_cache: Vec<CString>,
    /// The last good values of the computed variables other than Reals
    /// ([`computed_slots`]) while the outputs are computed (kept here so
    /// that the copy reuses its memory: no allocation per step).
    backup: Vec<crate::variables::Value>,
    /// The last good values of the computed Reals, likewise.
    real_backup: Vec<f64>,
    /// The computed variables other than Reals ([`computed_slots`]): with
    /// `computed`, the only ones [`Model::outputs`] writes, so the only ones
    /// to save and put back.
    slots: Vec<ValueRef>,
    /// The computed Reals, which must stay finite ([`computed_reals`]).
    computed: Vec<ValueRef>,
    /// `computed` as runs of consecutive value references, for the bulk
    /// save, restore and finiteness check of every step.
    computed_runs: Vec<std::ops::Range<usize>>,
    /// The FMI type of every variable, by value reference ([`type_tag`]):
    /// a get checks its value references against it, one load each.
    tags: Vec<u8>,
    /// The value references of the last get of each type (Real, Integer,
    /// Boolean, String) that passed [`Instance::check_types`]: a host that
    /// reads the same list at every step is checked by one comparison of
    /// the lists (the types never change).
    checked: [Vec<ValueRef>; 4],
    /// The checked Real list (`checked[0]`) as runs of consecutive value
    /// references, for fmi2GetReal to copy run by run.
    checked_real_runs: Vec<std::ops::Range<usize>>,
    /// The state before the step, reused from step to step
    /// ([`Model::copy_state`]: no allocation per step for a model that
    /// implements it).
    spare: Option<M::State>,
    /// Addresses of the FMU states this instance handed out and the host has
    /// not freed yet; fmi2FreeInstance frees them.
    pub(crate) fmu_states: std::collections::HashSet<usize>,
}

/// Tolerance when comparing a communication point with the instance's time.
fn time_tolerance(t: f64) -> f64 {
    1e-9 * (1.0 + t.abs())
}

/// Name of the initialization phase in messages (fmi2ExitInitializationMode
/// and gets during initialization mode).
const INITIALIZATION: &str = "initialization";

/// The value references of every computed variable (outputs, calculated
/// parameters and locals) that is not a Real (those are
/// [`computed_reals`]), listed once per instance.
fn computed_slots(desc: &crate::ModelDescription) -> Vec<ValueRef> {
    desc.variables
        .iter()
        .filter(|v| {
            !matches!(v.kind, Kind::Real { .. })
                && matches!(
                    v.causality,
                    Causality::Output | Causality::CalculatedParameter | Causality::Local
                )
        })
        .map(|v| v.vr)
        .collect()
}

/// The FMI type a get or set of `kind` must name, as one byte: the
/// functions' type names `Real`, `Integer` (Enumerations included),
/// `Boolean`, `String` by their first letter.
fn type_tag(kind: &Kind) -> u8 {
    match kind {
        Kind::Real { .. } => b'R',
        Kind::Integer { .. } | Kind::Enumeration { .. } => b'I',
        Kind::Boolean => b'B',
        Kind::String => b'S',
    }
}

/// The value references of the computed Reals (outputs, calculated
/// parameters and locals), listed once per instance.
fn computed_reals(desc: &crate::ModelDescription) -> Vec<ValueRef> {
    desc.variables
        .iter()
        .filter(|v| {
            matches!(v.kind, Kind::Real { .. })
                && matches!(
                    v.causality,
                    Causality::Output | Causality::CalculatedParameter | Causality::Local
                )
        })
        .map(|v| v.vr)
        .collect()
}

/// The first computed Real (of `computed`, [`computed_reals`]) that is not
/// finite, as a message naming it; `None` when all are finite. The FMI
/// layer never hands out a non-finite value under fmi2OK.
fn non_finite_output(
    desc: &crate::ModelDescription,
    computed: &[ValueRef],
    runs: &[std::ops::Range<usize>],
    values: &Values,
) -> Option<String> {
    if values.finite_runs(runs) {
        return None;
    }
    let reals = values.reals();
    computed.iter().find_map(|&vr| {
        let x = reals[vr as usize];
        (!x.is_finite())
            .then(|| format!("{} = {x} is not finite", desc.variables[vr as usize].name))
    })
}

/// A number as a user reads it: `10`, `0.001`, `1e-9`, `1e300` (Rust's
/// `Display` writes 1e300 with 301 digits, `Debug` writes 10 as `10.0`).
fn number(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e16).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Largest rounding of a master's clock that [`nominal_step`] removes, s:
/// far below the nanosecond it snaps to, so that no step is ambiguous.
const CLOCK_ROUNDING_MAX: f64 = 1e-10;

/// The communication step `h` from the FMU's time `t` as the master meant
/// it: a whole number of nanoseconds when `h` is one up to the rounding of
/// the master's two time points, otherwise `h` unchanged. fmi2DoStep gives
/// the model this step and advances the FMU's time by it.
///
/// Masters pass the same grid with different last bits: libcosim counts
/// integer nanoseconds and passes `fl(t_{k+1}) − fl(t_k)` of their
/// conversions to seconds (the difference is exact, Sterbenz' lemma, so it
/// is off the nanosecond by the rounding of the two time points, at most
/// `ε·max(|t_k|, |t_{k+1}|)`; Goldberg 1991, *ACM Computing Surveys* 23(1),
/// Theorem 11); fmpy and ecos pass the step size itself. A model whose
/// internal steps are `h / n`, or are chosen by an error control from what
/// remains of `h`, and a controller integrating over `h`, took those last
/// bits into every step: on seed 004 EXP-1 in closed loop (traction
/// control, the start from rest on sand) the controller's slip estimate
/// differed by 0.7e-9 (the rover's fixed steps) to 1.9e-9 (its step-size
/// control, rtol 1e-4) between libcosim and fmpy, now 0
/// (`tests/test_master_clock.py`). The window is `4 ε (|t| + |h|)`; where
/// it reaches [`CLOCK_ROUNDING_MAX`] (|t| beyond about 10⁵ s) `h` is kept.
/// For a decimal step size passed as such (`0.01`), the nominal step is the
/// same double (`1e7 / 1e9` and `0.01` round to one value).
pub fn nominal_step(t: f64, h: f64) -> f64 {
    let ns = (h * 1e9).round();
    let nominal = ns / 1e9;
    let window = 4.0 * f64::EPSILON * (t.abs() + h.abs());
    if ns >= 1.0 && window < CLOCK_ROUNDING_MAX && (h - nominal).abs() <= window {
        nominal
    } else {
        h
    }
}

/// The number of equal internal steps of at most `max_step` that cover a
/// step of `h` (at least 1), refused when it exceeds `budget`: the work a
/// single FMI call may do is bounded whatever the parameters. The refusal
/// is a [`ModelError::Discard`] naming the budget and the parameter to
/// change (fmi2DoStep answers fmi2Discard; during initialization the layer
/// answers fmi2Error). `what` says which call needs the steps, e.g. "a
/// communication step of 0.01 s".
pub fn internal_steps(
    what: &str,
    h: f64,
    max_step: f64,
    parameter: &str,
    budget: u64,
) -> Result<u64, ModelError> {
    let n = (h / max_step - 1e-9).ceil().max(1.0);
    if max_step > 0.0 && n.is_finite() && n <= budget as f64 {
        Ok(n as u64)
    } else {
        Err(ModelError::Discard(format!(
            "{what} needs {n:.0} internal steps of at most {parameter} = {} s, more than the work budget of {budget} internal steps per call: increase {parameter} or make the communication step shorter",
            number(max_step)
        )))
    }
}

impl<M: Model> Instance<M> {
    pub(crate) fn new(logger: Logger, env: Environment) -> Self {
        let desc = M::description();
        let computed = computed_reals(desc);
        Instance {
            phase: Phase::Instantiated,
            logger,
            env,
            values: Values::from_start(M::description()),
            model: None,
            state: None,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            model_stale: true,
            outputs_stale: true,
            terminated: false,
            last_successful_time: 0.0,
            string_cache: Vec::new(),
            backup: Vec::new(),
            real_backup: Vec::new(),
            slots: computed_slots(desc),
            computed_runs: crate::values::runs_of(&computed),
            computed,
            tags: desc.variables.iter().map(|v| type_tag(&v.kind)).collect(),
            checked: Default::default(),
            checked_real_runs: Vec::new(),
            spare: None,
            fmu_states: std::collections::HashSet::new(),
        }
    }

    /// The current communication time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    pub(crate) fn log(&self, status: Status, message: &str) {
        self.logger.log(status, status.category(), message);
    }

    pub(crate) fn event(&self, message: &str) {
        self.logger.log(Status::Ok, "logEvents", message);
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<Status, Failure> {
        if !start.is_finite() {
            return Err(Failure::refused(format!(
                "fmi2SetupExperiment: startTime = {start} must be finite"
            )));
        }
        if let Some(stop) = stop
            && !(stop.is_finite() && stop >= start)
        {
            return Err(Failure::refused(format!(
                "fmi2SetupExperiment: stopTime = {stop} must be finite and >= startTime = {start}"
            )));
        }
        self.start_time = start;
        self.time = start;
        self.last_successful_time = start;
        self.stop_time = stop;
        Ok(Status::Ok)
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization(&mut self) -> Result<Status, Failure> {
        self.phase = Phase::InitializationMode;
        Ok(Status::Ok)
    }

    /// fmi2ExitInitializationMode: builds the model, computes the initial state
    /// and outputs.
    pub fn exit_initialization(&mut self) -> Result<Status, Failure> {
        self.model_stale = true;
        self.refresh()?;
        self.phase = Phase::StepComplete;
        self.event(&format!("initialized at t = {} s", self.time));
        Ok(Status::Ok)
    }

    fn model_failure(func: &str, e: ModelError) -> Failure {
        match e {
            // FMI 2.0 ties fmi2Discard to stepping: a model that cannot start
            // answers fmi2Error (the instance can still be reset or freed).
            ModelError::Discard(m) | ModelError::EndedEarly { message: m, .. }
                if func == INITIALIZATION =>
            {
                Failure::error(format!("{func}: {m}"))
            }
            ModelError::Invalid(m) => Failure::error(format!("{func}: {m}")),
            ModelError::Discard(m) | ModelError::EndedEarly { message: m, .. } => Failure {
                status: Status::Discard,
                message: format!("{func}: {m}"),
                enter_error: false,
            },
        }
    }

    /// Brings model, state and outputs up to date with the values.
    fn refresh(&mut self) -> Result<(), Failure> {
        self.ensure_model_and_state()?;
        if self.outputs_stale {
            self.compute_outputs()?;
        }
        Ok(())
    }

    /// Computes the outputs of the current state into the values and checks
    /// that every computed Real is finite. A non-finite one is refused
    /// naming the variable, and the last good values are kept: fmi2Error
    /// during initialization (the model cannot start), a refused get later
    /// (the current inputs are outside what the model can evaluate).
    fn compute_outputs(&mut self) -> Result<(), Failure> {
        let init = matches!(self.phase, Phase::Instantiated | Phase::InitializationMode);
        let (Some(model), Some(state)) = (&self.model, &self.state) else {
            return Ok(());
        };
        // (as Instance::save_computed, field by field: `model` is borrowed)
        self.values
            .save_real_runs(&self.computed_runs, &mut self.real_backup);
        self.values.save(&self.slots, &mut self.backup);
        let checked = model
            .outputs(state, &mut self.values)
            .map_err(|e| {
                Self::model_failure(if init { INITIALIZATION } else { "computing outputs" }, e)
            })
            .and_then(|()| {
                non_finite_output(M::description(), &self.computed, &self.computed_runs, &self.values).map_or(Ok(()), |why| {
                    Err(if init {
                        Failure::error(format!("{INITIALIZATION}: {why}"))
                    } else {
                        Failure::refused(format!(
                            "computing outputs at t = {} s: {why} with the current inputs; the last finite values are kept",
                            self.time
                        ))
                    })
                })
            });
        match checked {
            Ok(()) => {
                self.outputs_stale = false;
                Ok(())
            }
            Err(f) => {
                self.restore_computed();
                Err(f)
            }
        }
    }

    /// Builds the model if a parameter changed and, during initialization,
    /// recomputes the initial state. Outputs are left alone: a step does not
    /// need them, and computing them before it would be wasted work.
    fn ensure_model_and_state(&mut self) -> Result<(), Failure> {
        let init = matches!(self.phase, Phase::Instantiated | Phase::InitializationMode);
        if self.model_stale || self.model.is_none() {
            let model = M::build(&self.values, &self.env)
                .map_err(|e| Self::model_failure(INITIALIZATION, e))?;
            for notice in M::notices(&self.values) {
                self.log(Status::Warning, &format!("initialization: {notice}"));
            }
            for event in model.events() {
                self.event(&format!("initialization: {event}"));
            }
            self.model = Some(model);
            self.model_stale = false;
            self.outputs_stale = true;
            if init {
                self.state = None;
            }
        }
        let model = self.model.as_ref().expect("built above");
        if init && (self.state.is_none() || self.outputs_stale) {
            let s = model
                .initial_state(&self.values, self.start_time)
                .map_err(|e| Self::model_failure(INITIALIZATION, e))?;
            self.state = Some(s);
            self.outputs_stale = true;
        }
        Ok(())
    }

    /// Makes outputs current before a get (no-op in phases without a model).
    pub(crate) fn prepare_get(&mut self) -> Result<(), Failure> {
        match self.phase {
            Phase::InitializationMode | Phase::StepComplete => self.refresh(),
            _ => {
                if self.outputs_stale {
                    self.compute_outputs()?;
                }
                Ok(())
            }
        }
    }

    /// The variable of `vr`, or a refusal naming the function.
    fn variable(func: &str, vr: ValueRef) -> Result<&'static Variable, Failure> {
        M::description().variable(vr).ok_or_else(|| {
            Failure::refused(format!(
                "{func}: unknown value reference {vr} (this model has {} variables)",
                M::description().variables.len()
            ))
        })
    }

    fn check_type(func: &str, var: &Variable, expected: &str) -> Result<(), Failure> {
        let actual = match var.kind {
            Kind::Enumeration { .. } => "Integer",
            _ => var.type_name(),
        };
        if actual == expected {
            Ok(())
        } else {
            Err(Failure::refused(format!(
                "{func}: variable '{}' (vr {}) is of type {}, not {expected}",
                var.name,
                var.vr,
                var.type_name()
            )))
        }
    }

    /// Checks that every value reference names a variable of type
    /// `expected`: one table look-up each ([`Instance::tags`]); a refusal
    /// names the first bad one (as [`Instance::check_type`] words it).
    fn check_types(&mut self, func: &str, expected: &str, vrs: &[ValueRef]) -> Result<(), Failure> {
        let tag = expected.as_bytes().first().copied().unwrap_or(0);
        let slot = match tag {
            b'R' => 0,
            b'I' => 1,
            b'B' => 2,
            _ => 3,
        };
        if self.checked[slot].as_slice() == vrs {
            return Ok(());
        }
        if vrs
            .iter()
            .all(|&vr| self.tags.get(vr as usize) == Some(&tag))
        {
            let checked = &mut self.checked[slot];
            checked.clear();
            checked.extend_from_slice(vrs);
            if slot == 0 {
                self.checked_real_runs = crate::values::runs_of(vrs);
            }
            return Ok(());
        }
        for &vr in vrs {
            Self::check_type(func, Self::variable(func, vr)?, expected)?;
        }
        Ok(())
    }

    /// Reads values of one FMI type straight into the host's array (no
    /// intermediate copy): every value reference is checked first, then the
    /// outputs are brought up to date once, then `convert` fills `out`.
    pub(crate) fn get_into<T>(
        &mut self,
        func: &str,
        expected: &str,
        vrs: &[ValueRef],
        out: &mut [T],
        convert: impl Fn(&Value) -> T,
    ) -> Result<(), Failure> {
        self.check_types(func, expected, vrs)?;
        self.prepare_get()?;
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            *slot = self.values.read_with(vr, &convert).expect("checked above");
        }
        Ok(())
    }

    /// fmi2GetReal's [`Instance::get_into`]: the numbers copied from the
    /// dense Real store ([`Values::reals`]).
    pub(crate) fn get_reals_into(
        &mut self,
        vrs: &[ValueRef],
        out: &mut [f64],
    ) -> Result<(), Failure> {
        self.check_types("fmi2GetReal", "Real", vrs)?;
        self.prepare_get()?;
        let reals = self.values.reals();
        // (every vr names a Real, and the list is the checked one, whose
        // runs are kept: copied run by run, the host's order)
        let mut at = 0;
        for r in &self.checked_real_runs {
            let n = r.len();
            if let (Some(dst), Some(src)) = (out.get_mut(at..at + n), reals.get(r.clone())) {
                dst.copy_from_slice(src);
            }
            at += n;
        }
        Ok(())
    }

    /// Reads values of one FMI type.
    pub(crate) fn get_values(
        &mut self,
        func: &str,
        expected: &str,
        vrs: &[ValueRef],
    ) -> Result<Vec<Value>, Failure> {
        self.check_types(func, expected, vrs)?;
        self.prepare_get()?;
        Ok(vrs
            .iter()
            .map(|&vr| self.values.get(vr).expect("checked above"))
            .collect())
    }

    /// Checks one value for one variable in the current phase.
    fn check_set(&self, func: &str, var: &Variable, value: &Value) -> Result<(), Failure> {
        let name = var.name;
        let early = matches!(self.phase, Phase::Instantiated | Phase::InitializationMode);
        let allowed = match var.causality {
            Causality::Input => true,
            Causality::Parameter => early || var.variability == Variability::Tunable,
            _ => false,
        };
        if !allowed {
            let why = match var.causality {
                Causality::Parameter => format!(
                    "parameter '{name}' is fixed: set it before fmi2ExitInitializationMode (it may not change in phase {:?})",
                    self.phase
                ),
                c => format!("variable '{name}' has causality {c:?} and cannot be set"),
            };
            return Err(Failure::refused(format!("{func}: {why}")));
        }
        match (&var.kind, value) {
            (Kind::Real { min, max, unit, .. }, Value::Real(x)) => {
                if !x.is_finite() {
                    return Err(Failure::refused(format!(
                        "{func}: {name} = {x} is not allowed: values must be finite"
                    )));
                }
                if min.is_some_and(|m| *x < m) || max.is_some_and(|m| *x > m) {
                    return Err(Failure::refused(format!(
                        "{func}: {name} = {} {unit} is out of range: allowed [{}, {}] {unit}",
                        number(*x),
                        min.map_or("-inf".into(), number),
                        max.map_or("+inf".into(), number),
                    )));
                }
            }
            (Kind::Integer { min, max }, Value::Integer(x))
                if (min.is_some_and(|m| *x < m) || max.is_some_and(|m| *x > m)) =>
            {
                return Err(Failure::refused(format!(
                    "{func}: {name} = {x} is out of range: allowed [{}, {}]",
                    min.map_or("-inf".into(), |m| m.to_string()),
                    max.map_or("+inf".into(), |m| m.to_string()),
                )));
            }
            (Kind::Enumeration { type_name }, Value::Integer(x)) => {
                let e = M::description()
                    .enum_type(type_name)
                    .expect("checked by ModelDescription::new");
                if !e.contains(*x) {
                    let items: Vec<String> = e
                        .items
                        .iter()
                        .map(|i| format!("{}={}", i.value, i.name))
                        .collect();
                    return Err(Failure::refused(format!(
                        "{func}: {name} = {x} is not an item of enumeration {type_name}: allowed {}",
                        items.join(", ")
                    )));
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// Writes values of one FMI type: every value is checked before any is
    /// applied, so a refused call changes nothing. A tunable-parameter change
    /// during the simulation rebuilds the model; if the model refuses the new
    /// combination, the old values are restored.
    pub(crate) fn set_values(
        &mut self,
        func: &str,
        expected: &str,
        vrs: &[ValueRef],
        new: Vec<Value>,
    ) -> Result<Status, Failure> {
        for (&vr, value) in vrs.iter().zip(&new) {
            let var = Self::variable(func, vr)?;
            Self::check_type(func, var, expected)?;
            self.check_set(func, var, value)?;
        }
        let desc = M::description();
        let parameter_changed = vrs.iter().zip(&new).any(|(&vr, v)| {
            desc.variables[vr as usize].causality == Causality::Parameter
                && !self.values.holds(vr, v)
        });
        // The previous values are needed only to undo a refused rebuild:
        // an input set (once per step in a co-simulation) copies nothing.
        let old =
            (parameter_changed && self.phase == Phase::StepComplete).then(|| self.values.clone());
        for (&vr, value) in vrs.iter().zip(new) {
            self.values.set_from_host(vr, value);
        }
        self.outputs_stale = true;
        if parameter_changed {
            if self.phase == Phase::StepComplete {
                match M::build(&self.values, &self.env) {
                    Ok(model) => {
                        self.model = Some(model);
                        self.event(&format!(
                            "{func}: tunable parameters changed at t = {} s",
                            self.time
                        ));
                    }
                    Err(e) => {
                        self.values = old.expect("kept for a rebuild");
                        return Err(Failure::refused(format!(
                            "{func}: {e}; the previous values are kept"
                        )));
                    }
                }
            } else {
                self.model_stale = true;
            }
        }
        Ok(Status::Ok)
    }

    /// fmi2DoStep.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Status, Failure> {
        if !(h.is_finite() && h > 0.0) {
            return Err(Failure::refused(format!(
                "fmi2DoStep: communicationStepSize = {h} s is not allowed: it must be finite and > 0"
            )));
        }
        if !t.is_finite() || (t - self.time).abs() > time_tolerance(self.time) {
            return Err(Failure::refused(format!(
                "fmi2DoStep: currentCommunicationPoint = {t} s does not match the FMU's time {} s",
                self.time
            )));
        }
        if let Some(stop) = self.stop_time
            && t + h > stop + time_tolerance(stop)
        {
            return Err(Failure::refused(format!(
                "fmi2DoStep: step to {} s would pass stopTime = {stop} s set by fmi2SetupExperiment",
                t + h
            )));
        }
        // the step as the master meant it, free of its clock's rounding:
        // masters that agree on the grid give the model the same steps
        let h = nominal_step(self.time, h);
        self.ensure_model_and_state()?;
        let model = self.model.as_ref().expect("refreshed");
        let current = self.state.as_ref().expect("refreshed");
        let mut next = match self.spare.take() {
            Some(mut spare) => {
                M::copy_state(&mut spare, current);
                spare
            }
            None => current.clone(),
        };
        match model.do_step(&mut next, &self.values, self.time, h) {
            Ok(()) => {
                if let Err(why) = self.outputs_of(&next) {
                    self.spare = Some(next);
                    return Err(self.discard_step(format!(
                        "fmi2DoStep: {why} at the end of the step from t = {t} s; the state and the outputs are those of t = {t} s, the last successful time"
                    )));
                }
                self.spare = self.state.replace(next);
                self.time += h;
                self.last_successful_time = self.time;
                Ok(Status::Ok)
            }
            Err(ModelError::Discard(m)) => Err(self.discard_step(format!(
                "fmi2DoStep: {m} (during the step from t = {t} s; the last successful time is {t} s)"
            ))),
            Err(ModelError::EndedEarly { message, time }) => {
                let reached = time.clamp(self.time, self.time + h);
                let outputs = self.outputs_of(&next);
                self.state = Some(next);
                self.time = reached;
                let mut message = format!(
                    "fmi2DoStep: {message} (the step from t = {t} s ended at {reached} s)"
                );
                if let Err(why) = outputs {
                    message.push_str(&format!(
                        "; {why} there, so the outputs keep their last finite values"
                    ));
                }
                let failure = self.discard_step(message);
                self.last_successful_time = reached;
                Err(failure)
            }
            Err(ModelError::Invalid(m)) => {
                Err(Failure::error(format!("fmi2DoStep at t = {t} s: {m}")))
            }
        }
    }

    /// Ends the run after a failed step: fmi2Discard, terminated, the last
    /// successful time is the current time.
    fn discard_step(&mut self, message: String) -> Failure {
        self.terminated = true;
        self.last_successful_time = self.time;
        self.phase = Phase::StepFailed;
        Failure {
            status: Status::Discard,
            message,
            enter_error: false,
        }
    }

    /// Computes the outputs of `state` (the state a step reached) into the
    /// values. When one of them is not finite, the values are put back as
    /// they were (the last good outputs) and the reason is returned. A model
    /// that cannot evaluate its outputs leaves them stale, so that the next
    /// get reports why.
    fn outputs_of(&mut self, state: &M::State) -> Result<(), String> {
        self.save_computed();
        let model = self.model.as_ref().expect("built before stepping");
        match model.outputs(state, &mut self.values) {
            Ok(()) => match non_finite_output(
                M::description(),
                &self.computed,
                &self.computed_runs,
                &self.values,
            ) {
                None => {
                    self.outputs_stale = false;
                    Ok(())
                }
                Some(why) => {
                    self.restore_computed();
                    self.outputs_stale = false;
                    Err(why)
                }
            },
            Err(_) => {
                self.restore_computed();
                self.outputs_stale = true;
                Ok(())
            }
        }
    }

    /// Saves the computed variables' values (the last good outputs) before
    /// the model writes new ones: the Reals as numbers, the few others as
    /// values.
    fn save_computed(&mut self) {
        self.values
            .save_real_runs(&self.computed_runs, &mut self.real_backup);
        self.values.save(&self.slots, &mut self.backup);
    }

    /// Puts back what [`Instance::save_computed`] saved.
    fn restore_computed(&mut self) {
        self.values
            .restore_real_runs(&self.computed_runs, &self.real_backup);
        self.values.restore(&self.slots, &mut self.backup);
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Result<Status, Failure> {
        self.phase = Phase::Terminated;
        if let (Some(model), Some(state)) = (&self.model, &self.state) {
            model
                .terminate(state)
                .map_err(|e| Self::model_failure("fmi2Terminate", e))?;
        }
        Ok(Status::Ok)
    }

    /// fmi2Reset: back to the state right after fmi2Instantiate.
    pub fn reset(&mut self) -> Result<Status, Failure> {
        self.values = Values::from_start(M::description());
        self.model = None;
        self.state = None;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.model_stale = true;
        self.outputs_stale = true;
        self.terminated = false;
        self.last_successful_time = 0.0;
        self.phase = Phase::Instantiated;
        Ok(Status::Ok)
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }

    /// fmi2GetBooleanStatus(fmi2Terminated).
    pub fn terminated(&self) -> bool {
        self.terminated
    }

    /// A snapshot of everything needed to continue.
    pub fn snapshot(&self) -> Snapshot<M::State> {
        Snapshot {
            phase: self.phase,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            values: self.values.clone(),
            state: self.state.clone(),
            terminated: self.terminated,
            last_successful_time: self.last_successful_time,
        }
    }

    /// Restores a snapshot. The model is rebuilt only when the parameters
    /// differ from the current ones.
    pub fn restore(&mut self, snap: &Snapshot<M::State>) -> Result<Status, Failure> {
        if snap.values.len() != self.values.len() {
            return Err(Failure::refused(format!(
                "fmi2SetFMUstate: the state holds {} variables, this model has {}",
                snap.values.len(),
                self.values.len()
            )));
        }
        let desc = M::description();
        let same_parameters = desc
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
            .all(|v| self.values.get(v.vr) == snap.values.get(v.vr));
        let needs_model = !matches!(snap.phase, Phase::Instantiated | Phase::InitializationMode);
        if needs_model && (!same_parameters || self.model.is_none()) {
            let model = M::build(&snap.values, &self.env)
                .map_err(|e| Failure::refused(format!("fmi2SetFMUstate: {e}")))?;
            self.model = Some(model);
            self.model_stale = false;
        } else if !same_parameters {
            self.model_stale = true;
        }
        self.phase = snap.phase;
        self.time = snap.time;
        self.start_time = snap.start_time;
        self.stop_time = snap.stop_time;
        self.values = snap.values.clone();
        self.state = snap.state.clone();
        self.terminated = snap.terminated;
        self.last_successful_time = snap.last_successful_time;
        self.outputs_stale = true;
        Ok(Status::Ok)
    }
}

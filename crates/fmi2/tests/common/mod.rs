//! A small test model (a mass on a spring with a force input) and helpers
//! that drive the generic C entry points in-process, the way a host does.
#![allow(dead_code, missing_docs)]

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::sync::{Mutex, OnceLock};

use fmi2::ffi::*;
use fmi2::{
    Causality, EnumItem, EnumType, Environment, Model, ModelDescription, ModelError, ModelInfo,
    Values, Variable,
};
use serde::{Deserialize, Serialize};

pub const MASS: u32 = 0;
pub const STIFFNESS: u32 = 1;
pub const LIMIT: u32 = 2;
pub const MODE: u32 = 3;
pub const LABEL: u32 = 4;
pub const FORCE: u32 = 5;
pub const X: u32 = 6;
pub const V: u32 = 7;
pub const MOVING: u32 = 8;
pub const LABEL_OUT: u32 = 9;
pub const PARTIAL: u32 = 10;
pub const PERIOD: u32 = 11;
pub const SUBSTEP: u32 = 12;

/// Internal steps the test model may take in one fmi2DoStep.
pub const BUDGET: u64 = 10_000;

/// Force value that makes the test model panic inside do_step.
pub const PANIC_FORCE: f64 = 12345.0;

pub struct Oscillator {
    partial: bool,
    mass: f64,
    stiffness: f64,
    limit: f64,
    semi_implicit: bool,
    substep: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OscState {
    pub x: f64,
    pub v: f64,
}

fn description() -> ModelDescription {
    use Causality::*;
    ModelDescription::new(
        ModelInfo {
            model_name: "Oscillator",
            model_identifier: "oscillator",
            description: "Test model",
            version: "1",
            author: "tests",
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.01,
        },
        vec![EnumType {
            name: "Integrator",
            description: "integration scheme",
            items: vec![
                EnumItem {
                    name: "explicit",
                    value: 1,
                    description: "explicit Euler",
                },
                EnumItem {
                    name: "semi_implicit",
                    value: 2,
                    description: "symplectic Euler",
                },
            ],
        }],
        vec![
            Variable::real(MASS, "mass", Parameter, "kg", 1.0)
                .range(1e-6, 1e6)
                .describe("mass"),
            Variable::real(STIFFNESS, "stiffness", Parameter, "N/m", 10.0)
                .min(0.0)
                .tunable()
                .describe("spring stiffness"),
            Variable::real(LIMIT, "limit", Parameter, "m", 10.0)
                .min(0.0)
                .tunable()
                .describe("travel beyond which the model gives up"),
            Variable::enumeration(MODE, "integrator", Parameter, "Integrator", 2)
                .describe("integrator"),
            Variable::string(LABEL, "label", Parameter, "osc").describe("a label"),
            Variable::real(FORCE, "force", Input, "N", 0.0).describe("applied force"),
            Variable::real(X, "x", Output, "m", 0.0).describe("position"),
            Variable::real(V, "v", Output, "m/s", 0.0).describe("velocity"),
            Variable::boolean(MOVING, "moving", Output, false).describe("|v| > 0"),
            Variable::string(LABEL_OUT, "label_out", Output, "")
                .describe("label echo")
                .variability(fmi2::Variability::Discrete),
            Variable::boolean(PARTIAL, "partial_discard", Parameter, false).describe(
                "end a failing step where it fails (EndedEarly) instead of discarding it",
            ),
            Variable::real(PERIOD, "period", CalculatedParameter, "s", 0.0)
                .describe("2 pi sqrt(mass / stiffness): infinite for stiffness = 0"),
            Variable::real(SUBSTEP, "substep", Parameter, "s", 0.001)
                .range(1e-9, 0.1)
                .describe("largest internal step"),
        ],
    )
    .expect("valid test description")
}

impl Model for Oscillator {
    type State = OscState;

    fn description() -> &'static ModelDescription {
        static D: OnceLock<ModelDescription> = OnceLock::new();
        D.get_or_init(description)
    }

    fn build(values: &Values, _env: &Environment) -> Result<Self, ModelError> {
        let mass = values.real(MASS);
        let stiffness = values.real(STIFFNESS);
        if stiffness > 1e3 * mass {
            return Err(ModelError::out_of_range(
                "stiffness",
                stiffness,
                "must be <= 1000 * mass for this test integrator",
            ));
        }
        Ok(Oscillator {
            partial: values.boolean(PARTIAL),
            mass,
            stiffness,
            limit: values.real(LIMIT),
            semi_implicit: values.integer(MODE) == 2,
            substep: values.real(SUBSTEP),
        })
    }

    fn initial_state(&self, _values: &Values, _t: f64) -> Result<OscState, ModelError> {
        if self.limit < 1.0 {
            return Err(ModelError::Discard(format!(
                "the start position x = 1 m is beyond limit = {} m",
                self.limit
            )));
        }
        Ok(OscState { x: 1.0, v: 0.0 })
    }

    fn do_step(&self, s: &mut OscState, values: &Values, t: f64, h: f64) -> Result<(), ModelError> {
        let f = values.real(FORCE);
        if f == PANIC_FORCE {
            panic!("test panic");
        }
        let n = fmi2::internal_steps(
            &format!("a communication step of {h} s"),
            h,
            self.substep,
            "substep",
            BUDGET,
        )?
        .max(10);
        let dt = h / n as f64;
        for k in 0..n {
            if self.partial && s.x.abs() > self.limit {
                return Err(ModelError::EndedEarly {
                    message: format!("|x| = {} m exceeds limit", s.x.abs()),
                    time: t + dt * k as f64,
                });
            }
            let a = (f - self.stiffness * s.x) / self.mass;
            if self.semi_implicit {
                s.v += dt * a;
                s.x += dt * s.v;
            } else {
                s.x += dt * s.v;
                s.v += dt * a;
            }
        }
        if s.x.abs() > self.limit {
            return Err(ModelError::Discard(format!(
                "|x| = {} m exceeds limit {} m",
                s.x.abs(),
                self.limit
            )));
        }
        Ok(())
    }

    fn outputs(&self, s: &OscState, values: &mut Values) -> Result<(), ModelError> {
        values.set_real(X, s.x);
        values.set_real(V, s.v);
        values.set_boolean(MOVING, s.v != 0.0);
        let label = format!("{}!", values.string(LABEL));
        values.set_string(LABEL_OUT, &label);
        let period = 2.0 * std::f64::consts::PI * (self.mass / self.stiffness).sqrt();
        values.set_real(PERIOD, period);
        Ok(())
    }
}

// ---- host side -------------------------------------------------------------

/// Messages the logger received: (env pointer, instance, status, category, message).
pub type Log = Mutex<Vec<(usize, String, i32, String, String)>>;

/// A non-variadic logger with the first six arguments of the variadic
/// `fmi2CallbackLogger`. The layer always calls the logger as
/// `(env, name, status, category, "%s", message)`, and on the x86-64 System V
/// ABI those six arguments arrive in the same registers either way, so this
/// stand-in reads them exactly (stable Rust cannot define variadic functions).
extern "C" fn logger6(
    env: *mut c_void,
    name: *const c_char,
    status: c_int,
    category: *const c_char,
    fmt: *const c_char,
    msg: *const c_char,
) {
    // SAFETY: the layer passes valid C strings; env is our &Log.
    unsafe {
        let log = &*(env as *const Log);
        let s = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
        assert_eq!(s(fmt), "%s", "user text must never be the format");
        log.lock()
            .unwrap()
            .push((env as usize, s(name), status, s(category), s(msg)));
    }
}

pub fn callbacks(log: &'static Log) -> fmi2CallbackFunctions {
    // SAFETY: see logger6.
    let logger: unsafe extern "C" fn(
        *mut c_void,
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        ...
    ) = unsafe { std::mem::transmute(logger6 as extern "C" fn(_, _, _, _, _, _)) };
    fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    }
}

pub fn leak_log() -> &'static Log {
    Box::leak(Box::new(Mutex::new(Vec::new())))
}

pub fn last_message(log: &Log) -> String {
    log.lock()
        .unwrap()
        .last()
        .map(|m| m.4.clone())
        .unwrap_or_default()
}

pub struct Host {
    pub c: fmi2Component,
    pub log: &'static Log,
}

unsafe impl Send for Host {}

impl Host {
    pub fn new(name: &str) -> Host {
        Self::with_guid(name, <Oscillator as Model>::description().guid())
    }

    pub fn with_guid(name: &str, guid: &str) -> Host {
        let log = leak_log();
        let cb = callbacks(log);
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid).unwrap();
        let res = CString::new("file:///tmp/res%20dir/").unwrap();
        let c = unsafe {
            fmi2::api::instantiate::<Oscillator>(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                res.as_ptr(),
                &cb,
                0,
                0,
            )
        };
        Host { c, log }
    }

    pub fn setup(&self) -> i32 {
        unsafe { fmi2::api::setup_experiment::<Oscillator>(self.c, 0, 0.0, 0.0, 0, 0.0) }
    }
    pub fn enter(&self) -> i32 {
        unsafe { fmi2::api::enter_initialization_mode::<Oscillator>(self.c) }
    }
    pub fn exit(&self) -> i32 {
        unsafe { fmi2::api::exit_initialization_mode::<Oscillator>(self.c) }
    }
    pub fn init(&self) {
        assert_eq!(self.setup(), fmi2OK);
        assert_eq!(self.enter(), fmi2OK);
        assert_eq!(self.exit(), fmi2OK);
    }
    pub fn step(&self, t: f64, h: f64) -> i32 {
        unsafe { fmi2::api::do_step::<Oscillator>(self.c, t, h, 1) }
    }
    pub fn set_real(&self, vr: u32, x: f64) -> i32 {
        unsafe { fmi2::api::set_real::<Oscillator>(self.c, &vr, 1, &x) }
    }
    pub fn set_int(&self, vr: u32, x: i32) -> i32 {
        unsafe { fmi2::api::set_integer::<Oscillator>(self.c, &vr, 1, &x) }
    }
    pub fn get_real(&self, vr: u32) -> (i32, f64) {
        let mut x = f64::NAN;
        let s = unsafe { fmi2::api::get_real::<Oscillator>(self.c, &vr, 1, &mut x) };
        (s, x)
    }
    pub fn get_int(&self, vr: u32) -> (i32, i32) {
        let mut x = -1;
        let s = unsafe { fmi2::api::get_integer::<Oscillator>(self.c, &vr, 1, &mut x) };
        (s, x)
    }
    pub fn real(&self, vr: u32) -> f64 {
        let (s, x) = self.get_real(vr);
        assert_eq!(s, fmi2OK, "{}", last_message(self.log));
        x
    }
    pub fn last(&self) -> String {
        last_message(self.log)
    }
}

impl Drop for Host {
    fn drop(&mut self) {
        unsafe { fmi2::api::free_instance::<Oscillator>(self.c) }
    }
}

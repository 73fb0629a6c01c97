//! Example contact plugin: a linear slip-stiffness traction law with
//! saturation on a linear normal spring, written in Rust against
//! `crates/contact-plugin/include/rover_contact.h` (ABI version 2).
//!
//! It is built as a `cdylib` (`libcontact_plugin_example.so`) and loaded by
//! `contact_plugin::PluginContact`. It depends on nothing: the structs below
//! mirror the header, which is the only contract.
//!
//! # Model
//! * Normal force: `Fn = max(0, Kw·depth + Dw·rate)` when `depth > 0`, zero
//!   otherwise (the spring–damper of seed 004 eq. 3); under an imposed load
//!   `Fn = load` on rigid ground. Sinkage is always 0.
//! * Slip: seed-000 slip ratio `σ = (rω − v_x)/max(|rω|, |v_x|, 1 mm/s)`
//!   (positive when driving) and slip angle `α = atan2(v_y, max(|v_x|, 1 mm/s))`.
//! * Forces, each saturated at the friction limit μ:
//!   `Fx = Fn·clamp(Cσ·σ, −μ, μ)`, `Fy = −Fn·clamp(Cα·α, −μ, μ)`;
//!   resistance torque `Fx·r`.
//!
//! # Parameters (declared through `rover_contact_parameter_info`)
//! | # | name | unit | default | range |
//! |---|---|---|---|---|
//! | 0 | `normal_stiffness` Kw | N/m | 2e5 | [1, 1e9] |
//! | 1 | `normal_damping` Dw | N.s/m | 2e3 | [0, 1e7] |
//! | 2 | `slip_stiffness` Cσ | 1 | 5 | [0, 1e3] |
//! | 3 | `cornering_stiffness` Cα | 1/rad | 5 | [0, 1e3] |
//! | 4 | `friction` μ | 1 | 0.6 | [0, 10] |
//!
//! The host checks every value against these ranges before `create`, so
//! `create` trusts them (it still refuses a wrong count).
//!
//! # The torque rule
//! The resistance torque is `Fx·r`, the moment about the axle of the
//! traction acting at the contact point (header section 2): the motor pays
//! `Fx·r·ω = Fx·v + Fx·(rω − v)`, the traction's power plus the slip loss.
//!
//! # Safety
//! The exported functions are the only places with `unsafe` blocks: they turn
//! the host's raw pointers into references, relying on the header's
//! "GUARANTEES MADE BY THE HOST" (valid, aligned pointers; `err` holds
//! `err_len` bytes; handles are live and destroyed once). NULL pointers are
//! refused. Every body runs inside `catch_unwind`, so no panic crosses the C
//! boundary.

use std::ffi::{CStr, c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// `ROVER_CONTACT_ABI_VERSION`.
const ABI_VERSION: u32 = 2;
const SUPPORT_PENETRATION: i32 = 0;
const SUPPORT_LOAD: i32 = 1;
const SPEED_FLOOR: f64 = 1.0e-3;

/// `rc_input` of the header.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct RcInput {
    /// Wheel radius, m.
    pub radius: f64,
    /// Wheel width, m.
    pub width: f64,
    /// Spin rate, rad/s.
    pub omega: f64,
    /// Longitudinal velocity, m/s.
    pub v_x: f64,
    /// Lateral velocity, m/s.
    pub v_y: f64,
    /// 0 = penetration, 1 = load.
    pub support_mode: i32,
    /// Reserved, 0.
    pub reserved: u32,
    /// Penetration depth, m.
    pub depth: f64,
    /// Penetration rate, m/s.
    pub rate: f64,
    /// Imposed load, N.
    pub load: f64,
}

/// `rc_output` of the header.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct RcOutput {
    /// N.
    pub normal_force: f64,
    /// N.
    pub longitudinal_force: f64,
    /// N.
    pub lateral_force: f64,
    /// N·m.
    pub resistance_torque: f64,
    /// m.
    pub sinkage: f64,
    /// rad.
    pub entry_angle: f64,
    /// rad.
    pub exit_angle: f64,
}

/// `rc_parameter_info` of the header.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct RcParameterInfo {
    /// Identifier (static NUL-terminated text).
    pub name: *const c_char,
    /// Unit (static NUL-terminated text).
    pub unit: *const c_char,
    /// Description (static NUL-terminated text).
    pub description: *const c_char,
    /// Default value.
    pub default_value: f64,
    /// Inclusive lower bound.
    pub min: f64,
    /// Inclusive upper bound.
    pub max: f64,
}

/// One declared parameter: name, unit, description, default, min, max.
type Declaration = (&'static CStr, &'static CStr, &'static CStr, f64, f64, f64);

/// The declarations, in `params` order.
const PARAMETERS: [Declaration; 5] = [
    (
        c"normal_stiffness",
        c"N/m",
        c"Normal spring stiffness Kw: Fn = Kw*depth + Dw*rate under penetration",
        2.0e5,
        1.0,
        1.0e9,
    ),
    (
        c"normal_damping",
        c"N.s/m",
        c"Normal damping Dw",
        2.0e3,
        0.0,
        1.0e7,
    ),
    (
        c"slip_stiffness",
        c"1",
        c"Longitudinal slip stiffness C_sigma: Fx/Fn = clamp(C_sigma*sigma, -mu, mu)",
        5.0,
        0.0,
        1.0e3,
    ),
    (
        c"cornering_stiffness",
        c"1/rad",
        c"Lateral slip stiffness C_alpha: -Fy/Fn = clamp(C_alpha*alpha, -mu, mu)",
        5.0,
        0.0,
        1.0e3,
    ),
    (
        c"friction",
        c"1",
        c"Friction limit mu of both forces",
        0.6,
        0.0,
        10.0,
    ),
];

/// The validated parameters of one instance.
#[derive(Debug, Clone, Copy)]
struct Model {
    stiffness: f64,
    damping: f64,
    slip_stiffness: f64,
    cornering_stiffness: f64,
    friction: f64,
}

impl Model {
    fn from_params(p: &[f64]) -> Result<Model, String> {
        // The host has checked each value against its declared range.
        let &[
            stiffness,
            damping,
            slip_stiffness,
            cornering_stiffness,
            friction,
        ] = p
        else {
            return Err(format!(
                "linear-slip declares {} parameters, got {}",
                PARAMETERS.len(),
                p.len()
            ));
        };
        Ok(Model {
            stiffness,
            damping,
            slip_stiffness,
            cornering_stiffness,
            friction,
        })
    }

    fn evaluate(&self, i: &RcInput) -> Result<RcOutput, String> {
        let normal_force = match i.support_mode {
            SUPPORT_PENETRATION if i.depth > 0.0 => {
                (self.stiffness * i.depth + self.damping * i.rate).max(0.0)
            }
            SUPPORT_PENETRATION => 0.0,
            SUPPORT_LOAD => i.load,
            other => return Err(format!("unknown support_mode {other} (expected 0 or 1)")),
        };
        let r_omega = i.radius * i.omega;
        let sigma = (r_omega - i.v_x) / r_omega.abs().max(i.v_x.abs()).max(SPEED_FLOOR);
        let alpha = i.v_y.atan2(i.v_x.abs().max(SPEED_FLOOR));
        let mu = self.friction;
        let fx = normal_force * (self.slip_stiffness * sigma).clamp(-mu, mu);
        let fy = -normal_force * (self.cornering_stiffness * alpha).clamp(-mu, mu);
        Ok(RcOutput {
            normal_force,
            longitudinal_force: fx,
            lateral_force: fy,
            resistance_torque: fx * i.radius,
            ..RcOutput::default()
        })
    }
}

/// Copies `msg` into the host's buffer, NUL-terminated and truncated.
///
/// # Safety
/// `err` is NULL or points to `err_len` writable bytes (header guarantee).
unsafe fn write_err(err: *mut c_char, err_len: usize, msg: &str) {
    if err.is_null() || err_len == 0 {
        return;
    }
    let bytes = msg.as_bytes();
    let n = bytes.len().min(err_len - 1);
    // SAFETY: caller guarantees `err_len` writable bytes at `err`.
    let buf = unsafe { std::slice::from_raw_parts_mut(err.cast::<u8>(), err_len) };
    buf[..n].copy_from_slice(&bytes[..n]);
    buf[n] = 0;
}

/// `uint32_t rover_contact_abi_version(void)`.
#[unsafe(no_mangle)]
pub extern "C" fn rover_contact_abi_version() -> u32 {
    ABI_VERSION
}

/// `const char* rover_contact_name(void)`: a static string.
#[unsafe(no_mangle)]
pub extern "C" fn rover_contact_name() -> *const c_char {
    c"linear-slip".as_ptr()
}

/// `uint32_t rover_contact_parameter_count(void)`.
#[unsafe(no_mangle)]
pub extern "C" fn rover_contact_parameter_count() -> u32 {
    PARAMETERS.len() as u32
}

/// `int32_t rover_contact_parameter_info(uint32_t, rc_parameter_info*)`:
/// 0 and `*info` filled, or 1 for an index out of range or a NULL `info`.
///
/// # Safety
/// Header contract: `info` is NULL (refused) or a valid, aligned, writable
/// `rc_parameter_info`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rover_contact_parameter_info(
    index: u32,
    info: *mut RcParameterInfo,
) -> i32 {
    let Some(&(name, unit, description, default_value, min, max)) = PARAMETERS.get(index as usize)
    else {
        return 1;
    };
    // SAFETY: header contract; `as_mut` maps NULL to None.
    let Some(info) = (unsafe { info.as_mut() }) else {
        return 1;
    };
    *info = RcParameterInfo {
        name: name.as_ptr(),
        unit: unit.as_ptr(),
        description: description.as_ptr(),
        default_value,
        min,
        max,
    };
    0
}

/// `void* rover_contact_create(const double*, size_t, char*, size_t)`.
///
/// # Safety
/// Header contract: `params` holds `n_params` doubles (or is NULL with
/// `n_params == 0`); `err` is NULL or holds `err_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rover_contact_create(
    params: *const f64,
    n_params: usize,
    err: *mut c_char,
    err_len: usize,
) -> *mut c_void {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let p: &[f64] = if n_params == 0 {
            &[]
        } else if params.is_null() {
            return Err("params is NULL but n_params > 0".to_owned());
        } else {
            // SAFETY: header contract, `params` holds `n_params` doubles.
            unsafe { std::slice::from_raw_parts(params, n_params) }
        };
        Model::from_params(p)
    }));
    let msg = match result {
        Ok(Ok(model)) => return Box::into_raw(Box::new(model)).cast(),
        Ok(Err(msg)) => msg,
        Err(_) => "linear-slip: internal panic in create".to_owned(),
    };
    // SAFETY: header contract on `err`.
    unsafe { write_err(err, err_len, &msg) };
    std::ptr::null_mut()
}

/// `int32_t rover_contact_evaluate(void*, const rc_input*, rc_output*, char*, size_t)`.
/// Returns 0 on success, 1 on a reported error, 2 on an internal panic.
///
/// # Safety
/// Header contract: `handle` is live (from `rover_contact_create`), `input`
/// and `output` valid and aligned (NULL is refused), `err` NULL or holding
/// `err_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rover_contact_evaluate(
    handle: *mut c_void,
    input: *const RcInput,
    output: *mut RcOutput,
    err: *mut c_char,
    err_len: usize,
) -> i32 {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: header contract; `as_ref`/`as_mut` map NULL to None. The
        // model is only read, so concurrent calls on one handle are sound.
        let (model, input, output) = unsafe {
            (
                handle.cast::<Model>().cast_const().as_ref(),
                input.as_ref(),
                output.as_mut(),
            )
        };
        let (Some(model), Some(input), Some(output)) = (model, input, output) else {
            return Err("NULL handle, input or output".to_owned());
        };
        *output = model.evaluate(input)?;
        Ok(())
    }));
    let (status, msg) = match result {
        Ok(Ok(())) => return 0,
        Ok(Err(msg)) => (1, msg),
        Err(_) => (2, "linear-slip: internal panic in evaluate".to_owned()),
    };
    // SAFETY: header contract on `err`.
    unsafe { write_err(err, err_len, &msg) };
    status
}

/// `void rover_contact_destroy(void*)`; NULL is a no-op.
///
/// # Safety
/// Header contract: `handle` is NULL or came from `rover_contact_create` and
/// is destroyed exactly once.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rover_contact_destroy(handle: *mut c_void) {
    if handle.is_null() {
        return;
    }
    // A panic in a destructor cannot be reported; it is swallowed.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: header contract — a live handle from `Box::into_raw`.
        drop(unsafe { Box::from_raw(handle.cast::<Model>()) });
    }));
}

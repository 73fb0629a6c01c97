//! SAFETY: the only module of this crate with `unsafe` code.
//!
//! It is here because loading a shared library and calling C functions
//! through pointers found in it cannot be expressed in safe Rust. The
//! compiler cannot check what the library does; the invariants relied on are
//! the promises of the plugin contract written in `include/rover_contact.h`:
//!
//! 1. The exported symbols have exactly the C signatures of the header
//!    (checked as far as possible: `rover_contact_abi_version` is resolved
//!    and called first, and nothing else is called unless it returns
//!    [`ABI_VERSION`](crate::ABI_VERSION)).
//! 2. `rover_contact_name` returns a NUL-terminated string that lives as long
//!    as the library; so do the non-NULL strings of the `rc_parameter_info`
//!    that `rover_contact_parameter_info` fills (copied at once here).
//! 3. A non-NULL handle from `rover_contact_create` stays valid until it is
//!    passed to `rover_contact_destroy`, which this module does exactly once
//!    (in [`Drop`]), after which the handle is never used.
//! 4. `rover_contact_evaluate` is thread-safe on one handle (the header's
//!    THREAD SAFETY clause); this is what justifies `Send`/`Sync` for
//!    [`Instance`].
//! 5. No panic, exception or longjmp unwinds out of a plugin function.
//!
//! The function pointers are copied out of the [`Library`] and stored next
//! to it in the same struct; the library is dropped (unloaded) only after
//! `destroy` has run, so no pointer outlives the code it points into.

use std::ffi::{CStr, c_char, c_void};
use std::path::Path;
use std::ptr::NonNull;

use libloading::Library;

/// `rc_input` of the header: 72 bytes, no implicit padding.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct RcInput {
    pub radius: f64,
    pub width: f64,
    pub omega: f64,
    pub v_x: f64,
    pub v_y: f64,
    pub support_mode: i32,
    pub reserved: u32,
    pub depth: f64,
    pub rate: f64,
    pub load: f64,
}

/// `rc_output` of the header: 56 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct RcOutput {
    pub normal_force: f64,
    pub longitudinal_force: f64,
    pub lateral_force: f64,
    pub resistance_torque: f64,
    pub sinkage: f64,
    pub entry_angle: f64,
    pub exit_angle: f64,
}

/// `rc_parameter_info` of the header: three string pointers, three doubles.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub(crate) struct RcParameterInfo {
    pub name: *const c_char,
    pub unit: *const c_char,
    pub description: *const c_char,
    pub default_value: f64,
    pub min: f64,
    pub max: f64,
}

impl Default for RcParameterInfo {
    fn default() -> Self {
        RcParameterInfo {
            name: std::ptr::null(),
            unit: std::ptr::null(),
            description: std::ptr::null(),
            default_value: f64::NAN,
            min: f64::NAN,
            max: f64::NAN,
        }
    }
}

const _: () = assert!(std::mem::size_of::<RcInput>() == 72);
const _: () = assert!(std::mem::size_of::<RcOutput>() == 56);
const _: () =
    assert!(std::mem::size_of::<RcParameterInfo>() == 3 * std::mem::size_of::<usize>() + 24);

type AbiVersionFn = unsafe extern "C" fn() -> u32;
type NameFn = unsafe extern "C" fn() -> *const c_char;
type CountFn = unsafe extern "C" fn() -> u32;
type InfoFn = unsafe extern "C" fn(u32, *mut RcParameterInfo) -> i32;
type CreateFn = unsafe extern "C" fn(*const f64, usize, *mut c_char, usize) -> *mut c_void;
type EvaluateFn =
    unsafe extern "C" fn(*mut c_void, *const RcInput, *mut RcOutput, *mut c_char, usize) -> i32;
type DestroyFn = unsafe extern "C" fn(*mut c_void);

/// Size of the error-message buffer handed to plugins, bytes.
const ERR_LEN: usize = 1024;

/// Why the low-level steps failed; turned into `PluginError` by the caller,
/// which knows the path.
pub(crate) enum LoadFailure {
    /// `dlopen` refused the file.
    NotALibrary(String),
    /// A symbol is absent.
    MissingSymbol(&'static str, String),
    /// `rover_contact_abi_version` returned another version.
    Version(u32),
    /// `rover_contact_name` returned NULL or non-UTF-8 text.
    BadName,
    /// A parameter declaration is unusable: its index and why.
    BadDeclaration(Option<u32>, String),
}

/// One parameter declaration as the plugin gave it, strings copied.
pub(crate) struct RawDeclaration {
    pub name: String,
    pub unit: String,
    pub description: String,
    pub default_value: f64,
    pub min: f64,
    pub max: f64,
}

/// An opened library whose version has been checked, whose seven symbols
/// are resolved and whose parameter declarations have been read.
pub(crate) struct Opened {
    name: String,
    declarations: Vec<RawDeclaration>,
    create: CreateFn,
    evaluate: EvaluateFn,
    destroy: DestroyFn,
    library: Library,
}

/// Resolves `symbol` as a value of type `T`.
///
/// # Safety
/// `T` must be the exact (function pointer) type of the symbol.
unsafe fn symbol<T: Copy>(library: &Library, symbol: &'static str) -> Result<T, LoadFailure> {
    // SAFETY: forwarded to the caller (T is the symbol's true type).
    match unsafe { library.get::<T>(symbol) } {
        Ok(s) => Ok(*s),
        Err(e) => Err(LoadFailure::MissingSymbol(symbol, e.to_string())),
    }
}

/// Opens the library, checks its ABI version and resolves its symbols.
pub(crate) fn open(path: &Path, expected_version: u32) -> Result<Opened, LoadFailure> {
    // SAFETY: loading runs the library's initialisers; a contact plugin is
    // trusted code by contract (the user chose to load it). The path is a
    // file the caller checked exists.
    let library =
        unsafe { Library::new(path) }.map_err(|e| LoadFailure::NotALibrary(e.to_string()))?;
    // SAFETY: header signature `uint32_t rover_contact_abi_version(void)`.
    let abi_version: AbiVersionFn = unsafe { symbol(&library, "rover_contact_abi_version")? };
    // SAFETY: invariant 1 — the header requires this function to be callable
    // first and side-effect free.
    let found = unsafe { abi_version() };
    if found != expected_version {
        return Err(LoadFailure::Version(found));
    }
    // SAFETY (all four): the version matched, so the header's signatures hold.
    let name_fn: NameFn = unsafe { symbol(&library, "rover_contact_name")? };
    let create: CreateFn = unsafe { symbol(&library, "rover_contact_create")? };
    let evaluate: EvaluateFn = unsafe { symbol(&library, "rover_contact_evaluate")? };
    let destroy: DestroyFn = unsafe { symbol(&library, "rover_contact_destroy")? };
    let count_fn: CountFn = unsafe { symbol(&library, "rover_contact_parameter_count")? };
    let info_fn: InfoFn = unsafe { symbol(&library, "rover_contact_parameter_info")? };
    // SAFETY: invariant 2 — a NUL-terminated string valid while `library`
    // is loaded (or NULL, refused by `text`); it is copied at once.
    let name = unsafe { text(name_fn()) }.ok_or(LoadFailure::BadName)?;
    // SAFETY: header signature, a pure function.
    let count = unsafe { count_fn() };
    if count > crate::MAX_PARAMETERS {
        return Err(LoadFailure::BadDeclaration(
            None,
            format!(
                "rover_contact_parameter_count returned {count}; at most {} parameters are allowed",
                crate::MAX_PARAMETERS
            ),
        ));
    }
    let mut declarations = Vec::with_capacity(count as usize);
    for index in 0..count {
        let mut info = RcParameterInfo::default();
        // SAFETY: `info` is a valid, aligned, writable rc_parameter_info for
        // the call; signature per invariant 1.
        let status = unsafe { info_fn(index, &mut info) };
        if status != 0 {
            return Err(LoadFailure::BadDeclaration(
                Some(index),
                format!("rover_contact_parameter_info returned {status}"),
            ));
        }
        let field = |what: &str, ptr| {
            // SAFETY: invariant 2 — NULL or a string that lives as long as
            // the library; copied at once.
            unsafe { text(ptr) }.ok_or_else(|| {
                LoadFailure::BadDeclaration(Some(index), format!("its {what} is NULL or not UTF-8"))
            })
        };
        declarations.push(RawDeclaration {
            name: field("name", info.name)?,
            unit: field("unit", info.unit)?,
            description: field("description", info.description)?,
            default_value: info.default_value,
            min: info.min,
            max: info.max,
        });
    }
    Ok(Opened {
        name,
        declarations,
        create,
        evaluate,
        destroy,
        library,
    })
}

/// Copies a C string; `None` for NULL or non-UTF-8 text.
///
/// # Safety
/// `ptr` is NULL or points to a NUL-terminated string valid for the call.
unsafe fn text(ptr: *const c_char) -> Option<String> {
    if ptr.is_null() {
        return None;
    }
    // SAFETY: forwarded to the caller.
    let c = unsafe { CStr::from_ptr(ptr) };
    c.to_str().ok().map(str::to_owned)
}

/// The message a plugin wrote into `buf` (up to the first NUL).
fn message(buf: &[u8]) -> String {
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    let text = String::from_utf8_lossy(&buf[..end]).trim().to_owned();
    if text.is_empty() {
        "(the plugin gave no message)".to_owned()
    } else {
        text
    }
}

impl Opened {
    /// The plugin's self-reported name.
    pub(crate) fn name(&self) -> &str {
        &self.name
    }

    /// The parameter declarations, in order.
    pub(crate) fn declarations(&self) -> &[RawDeclaration] {
        &self.declarations
    }

    /// Creates an instance; on failure, the plugin's message.
    pub(crate) fn create(self, params: &[f64]) -> Result<Instance, String> {
        let mut err = [0u8; ERR_LEN];
        let params_ptr = if params.is_empty() {
            std::ptr::null()
        } else {
            params.as_ptr()
        };
        // SAFETY: `params_ptr` points to `params.len()` doubles (or is NULL
        // with length 0) and `err` to ERR_LEN writable bytes, both alive for
        // the call; signature per invariant 1.
        let handle = unsafe {
            (self.create)(
                params_ptr,
                params.len(),
                err.as_mut_ptr().cast::<c_char>(),
                ERR_LEN,
            )
        };
        match NonNull::new(handle) {
            Some(handle) => Ok(Instance {
                handle,
                evaluate: self.evaluate,
                destroy: self.destroy,
                _library: self.library,
            }),
            None => Err(message(&err)),
        }
    }
}

/// A live plugin model instance. Field order matters only for clarity:
/// [`Drop`] destroys the handle before any field (the library) is dropped.
pub(crate) struct Instance {
    handle: NonNull<c_void>,
    evaluate: EvaluateFn,
    destroy: DestroyFn,
    _library: Library,
}

// SAFETY: invariant 4 — the header obliges plugins to accept calls on one
// handle from any thread, concurrently, and create/destroy from any thread.
// The other fields are plain function pointers and a `Library` (Send + Sync).
unsafe impl Send for Instance {}
// SAFETY: see `Send` above.
unsafe impl Sync for Instance {}

impl Instance {
    /// Calls `rover_contact_evaluate`; on a non-zero status, the status and
    /// the plugin's message.
    pub(crate) fn evaluate(&self, input: &RcInput) -> Result<RcOutput, (i32, String)> {
        let mut out = RcOutput::default();
        let mut err = [0u8; ERR_LEN];
        // SAFETY: invariant 3 — `handle` is live (destroyed only in Drop);
        // `input`, `out` and `err` are valid for the call; invariant 4 makes
        // the call from `&self` on any thread sound.
        let status = unsafe {
            (self.evaluate)(
                self.handle.as_ptr(),
                input,
                &mut out,
                err.as_mut_ptr().cast::<c_char>(),
                ERR_LEN,
            )
        };
        if status == 0 {
            Ok(out)
        } else {
            Err((status, message(&err)))
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: invariant 3 — the handle came from a successful create and
        // is destroyed exactly once, here; no evaluate call can be running
        // because we hold `&mut self`.
        unsafe { (self.destroy)(self.handle.as_ptr()) };
    }
}

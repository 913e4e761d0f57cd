//! The shared library of bristle's FMU: the FMI 2.0 Co-Simulation C functions
//! (`fmi2Instantiate`, `fmi2DoStep`, the FMU-state functions, …), each a thin shell over
//! [`bristle::fmi::Instance`], which decides everything in safe Rust.
//!
//! Every function catches panics (a panic is reported as `fmi2Fatal` through the logger,
//! never unwinds into the master), checks its pointers, and reports a refusal as
//! `fmi2Error` with the message — naming the variable or parameter and its allowed range —
//! through the master's logger callback (category `logStatusError`; errors are always
//! logged, other messages only with debug logging on).
//!
//! `bristle fmu` packs this library as `binaries/<platform>/bristle_tire.<so|dll|dylib>`
//! with `resources/fmu.toml` and `resources/params.toml`, read by `fmi2Instantiate`.

#![allow(
    non_snake_case,
    non_camel_case_types,
    non_upper_case_globals,
    reason = "the FMI 2.0 standard's C names"
)]

use bristle::fmi::{FmuConfig, Instance, Kind, Saved, CONFIG_FILE, PARAMS_FILE};
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// fmi2Status (fmi2FunctionTypes.h).
pub type fmi2Status = c_int;
/// The call succeeded.
pub const fmi2OK: fmi2Status = 0;
/// The call succeeded with a warning.
pub const fmi2Warning: fmi2Status = 1;
/// The call was refused; the state is as before.
pub const fmi2Discard: fmi2Status = 2;
/// The call failed (the message says why).
pub const fmi2Error: fmi2Status = 3;
/// The instance is unusable.
pub const fmi2Fatal: fmi2Status = 4;

/// fmi2Component: an instance.
pub type fmi2Component = *mut c_void;
/// fmi2ComponentEnvironment: the master's pointer given back to its callbacks.
pub type fmi2ComponentEnvironment = *mut c_void;
/// fmi2FMUstate: a saved state.
pub type fmi2FMUstate = *mut c_void;
/// fmi2ValueReference.
pub type fmi2ValueReference = c_uint;
/// fmi2Real.
pub type fmi2Real = f64;
/// fmi2Integer.
pub type fmi2Integer = c_int;
/// fmi2Boolean.
pub type fmi2Boolean = c_int;
/// fmi2String.
pub type fmi2String = *const c_char;
/// fmi2Byte.
pub type fmi2Byte = c_char;
/// fmi2Type: 0 Model Exchange, 1 Co-Simulation.
pub type fmi2Type = c_int;
/// fmi2StatusKind.
pub type fmi2StatusKind = c_int;

/// The logger callback (variadic in C: bristle passes the message as the format, with `%`
/// doubled, and no arguments).
pub type fmi2CallbackLogger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    /// The logger.
    pub logger: Option<fmi2CallbackLogger>,
    /// Memory allocation (not used: canNotUseMemoryManagementFunctions).
    pub allocateMemory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// Memory release (not used).
    pub freeMemory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// Asynchronous step end (not used: steps are synchronous).
    pub stepFinished: Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>,
    /// The master's environment pointer.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// One instance behind an fmi2Component.
struct Component {
    inst: Instance,
    name: CString,
    logger: Option<fmi2CallbackLogger>,
    env: fmi2ComponentEnvironment,
    debug: bool,
}

impl Component {
    fn log(&self, status: fmi2Status, category: &str, message: &str) {
        if status == fmi2OK && !self.debug {
            return;
        }
        log_to(self.logger, self.env, &self.name, status, category, message);
    }
}

/// Calls `logger` (if any) with `message` (its `%` doubled: the logger's message is a
/// printf format).
fn log_to(
    logger: Option<fmi2CallbackLogger>,
    env: fmi2ComponentEnvironment,
    name: &CStr,
    status: fmi2Status,
    category: &str,
    message: &str,
) {
    let Some(logger) = logger else { return };
    let text = |s: &str| CString::new(s.replace('\0', " ")).unwrap_or_default();
    let (category, message) = (text(category), text(&message.replace('%', "%%")));
    // SAFETY: the master's logger, called with valid NUL-terminated strings that live
    // through the call, as fmi2CallbackLogger is declared.
    unsafe {
        logger(
            env,
            name.as_ptr(),
            status,
            category.as_ptr(),
            message.as_ptr(),
        )
    }
}

/// The panic's message.
fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown".into())
}

/// Runs `f` on the instance `c`: a refusal is logged and returns fmi2Error, a panic
/// fmi2Fatal.
///
/// # Safety
/// `c` is null or a pointer returned by [`fmi2Instantiate`] and not yet freed.
unsafe fn with(
    c: fmi2Component,
    call: &str,
    f: impl FnOnce(&mut Component) -> Result<(), String>,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Error;
    }
    // SAFETY: the caller's contract: a live instance, used by one thread at a time (FMI 2.0
    // sect. 2.1.5).
    let comp = unsafe { &mut *(c as *mut Component) };
    match catch_unwind(AssertUnwindSafe(|| f(comp))) {
        Ok(Ok(())) => fmi2OK,
        Ok(Err(message)) => {
            comp.log(fmi2Error, "logStatusError", &format!("{call}: {message}"));
            fmi2Error
        }
        Err(p) => {
            let message = format!(
                "{call}: internal error (a bug; please report it): {}",
                panic_text(&*p)
            );
            comp.log(fmi2Fatal, "logStatusError", &message);
            fmi2Fatal
        }
    }
}

/// A slice of `n` elements at `p` (empty for n = 0, whatever p); refused for null.
///
/// # Safety
/// For n > 0, `p` points to `n` valid elements.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(format!("{what} is a null pointer"));
    }
    // SAFETY: the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A mutable slice of `n` elements at `p`, like [`slice`].
///
/// # Safety
/// For n > 0, `p` points to `n` valid, writable elements.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(format!("{what} is a null pointer"));
    }
    // SAFETY: the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// A C string, or `None` for null.
///
/// # Safety
/// `p` is null or a NUL-terminated string.
unsafe fn text(p: fmi2String) -> Option<String> {
    if p.is_null() {
        return None;
    }
    // SAFETY: the caller's contract.
    Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

/// The directory of a resource location URI (`file:///dir`, `file:/dir`,
/// `file://localhost/dir`, percent-encoded; a plain path is taken as it is).
fn resource_dir(uri: &str) -> Result<PathBuf, String> {
    let Some(rest) = uri.strip_prefix("file:") else {
        return Ok(PathBuf::from(uri));
    };
    let path = match rest.strip_prefix("//") {
        Some(r) => {
            let slash = r.find('/').unwrap_or(r.len());
            let host = &r[..slash];
            if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
                return Err(format!("the resource location `{uri}` is on another host"));
            }
            &r[slash..]
        }
        None => rest,
    };
    let bytes = path.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        match (
            bytes[i],
            bytes.get(i + 1).and_then(|&b| hex(b)),
            bytes.get(i + 2).and_then(|&b| hex(b)),
        ) {
            (b'%', Some(h), Some(l)) => {
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            (b, _, _) => {
                out.push(b);
                i += 1;
            }
        }
    }
    let mut p = String::from_utf8(out)
        .map_err(|_| format!("the resource location `{uri}` is not UTF-8"))?;
    // file:///C:/dir on Windows.
    if cfg!(windows) && p.len() > 2 && p.as_bytes()[0] == b'/' && p.as_bytes()[2] == b':' {
        p.remove(0);
    }
    Ok(PathBuf::from(p))
}

/// The instance of the FMU whose resources are at `uri`, checked against `guid`.
fn open_instance(uri: Option<&str>, guid: Option<&str>) -> Result<Instance, String> {
    let uri = uri.ok_or("fmuResourceLocation is null: the FMU's resources are needed")?;
    let dir = resource_dir(uri)?;
    let read = |f: &str| {
        std::fs::read_to_string(dir.join(f)).map_err(|e| {
            format!(
                "cannot read the FMU's resource `{}`: {e}",
                dir.join(f).display()
            )
        })
    };
    let config = FmuConfig::from_toml_str(&read(CONFIG_FILE)?).map_err(|e| e.to_string())?;
    if let Some(g) = guid {
        if g != config.guid {
            return Err(format!(
                "fmuGUID `{g}` is not this FMU's `{}` (the modelDescription.xml and the binary are from different FMUs)",
                config.guid
            ));
        }
    }
    Instance::new(config, &read(PARAMS_FILE)?)
}

/// `fmi2GetTypesPlatform`: "default".
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`: "2.0".
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`: a Co-Simulation instance of the FMU whose resources are at
/// `fmuResourceLocation`; null (with the reason logged) where it cannot be made.
///
/// # Safety
/// The strings are null or NUL-terminated; `functions` is null or valid for the
/// instance's life.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let made = catch_unwind(|| {
        // SAFETY: the caller's contract.
        let (logger, env) = match unsafe { functions.as_ref() } {
            Some(f) => (f.logger, f.componentEnvironment),
            None => (None, std::ptr::null_mut()),
        };
        // SAFETY: the caller's contract.
        let name = unsafe { text(instanceName) }.unwrap_or_else(|| "bristle_tire".into());
        let name = CString::new(name).unwrap_or_default();
        let fail = |m: String| {
            log_to(
                logger,
                env,
                &name,
                fmi2Error,
                "logStatusError",
                &format!("fmi2Instantiate: {m}"),
            );
            std::ptr::null_mut()
        };
        if fmuType != 1 {
            return fail("this FMU is for Co-Simulation only (fmuType = fmi2CoSimulation)".into());
        }
        // SAFETY: the caller's contract.
        let (uri, guid) = unsafe { (text(fmuResourceLocation), text(fmuGUID)) };
        match open_instance(uri.as_deref(), guid.as_deref()) {
            Ok(inst) => Box::into_raw(Box::new(Component {
                inst,
                name,
                logger,
                env,
                debug: loggingOn != 0,
            })) as fmi2Component,
            Err(m) => fail(m),
        }
    });
    made.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `c` is null or an instance not yet freed; it is not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if !c.is_null() {
        // SAFETY: made by Box::into_raw in fmi2Instantiate.
        let _ = catch_unwind(|| drop(unsafe { Box::from_raw(c as *mut Component) }));
    }
}

/// `fmi2SetDebugLogging`: debug messages on or off (errors are always logged).
///
/// # Safety
/// `c` is an instance; `categories` points to `nCategories` strings.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    _nCategories: usize,
    _categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2SetDebugLogging", |comp| {
            comp.debug = loggingOn != 0;
            Ok(())
        })
    }
}

/// `fmi2SetupExperiment`: the start time must be 0 (the rolling distance starts there);
/// the tolerance and the stop time are not used.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    _stopTimeDefined: fmi2Boolean,
    _stopTime: fmi2Real,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2SetupExperiment", |comp| {
            if !startTime.is_finite() {
                return Err(format!("startTime = {startTime}: allowed a finite time"));
            }
            comp.inst.set_start_time(startTime)
        })
    }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2EnterInitializationMode", |comp| {
            comp.inst.enter_initialization()
        })
    }
}

/// `fmi2ExitInitializationMode`: the tire and grid from the parameters, checked.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2ExitInitializationMode", |comp| {
            comp.inst.exit_initialization()
        })
    }
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { with(c, "fmi2Terminate", |comp| comp.inst.terminate()) }
}

/// `fmi2Reset`.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2Reset", |comp| {
            comp.inst.reset();
            Ok(())
        })
    }
}

/// Reads `nvr` variables of `kind` into `out` through `put`.
///
/// # Safety
/// `c` is an instance; `vr` and `value` point to `nvr` elements.
unsafe fn get_values<T>(
    c: fmi2Component,
    call: &str,
    kind: Kind,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    put: impl Fn(f64) -> T,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, call, |comp| {
            let vrs = slice(vr, nvr, "vr")?;
            let out = slice_mut(value, nvr, "value")?;
            for (o, &r) in out.iter_mut().zip(vrs) {
                *o = put(comp.inst.get(r, kind)?);
            }
            Ok(())
        })
    }
}

/// Sets `nvr` variables of `kind` from `value` through `get`.
///
/// # Safety
/// `c` is an instance; `vr` and `value` point to `nvr` elements.
unsafe fn set_values<T: Copy>(
    c: fmi2Component,
    call: &str,
    kind: Kind,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    get: impl Fn(T) -> f64,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, call, |comp| {
            let vrs = slice(vr, nvr, "vr")?;
            let vals = slice(value, nvr, "value")?;
            for (&r, &v) in vrs.iter().zip(vals) {
                comp.inst.set(r, kind, get(v))?;
            }
            Ok(())
        })
    }
}

/// `fmi2GetReal`.
///
/// # Safety
/// `c` is an instance; `vr` and `value` point to `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { get_values(c, "fmi2GetReal", Kind::Real, vr, nvr, value, |x| x) }
}

/// `fmi2GetInteger`.
///
/// # Safety
/// `c` is an instance; `vr` and `value` point to `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        get_values(c, "fmi2GetInteger", Kind::Integer, vr, nvr, value, |x| {
            x as fmi2Integer
        })
    }
}

/// `fmi2GetBoolean`.
///
/// # Safety
/// `c` is an instance; `vr` and `value` point to `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        get_values(c, "fmi2GetBoolean", Kind::Boolean, vr, nvr, value, |x| {
            fmi2Boolean::from(x != 0.0)
        })
    }
}

/// `fmi2GetString`: the FMU has no String variables.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { with(c, "fmi2GetString", |_| no_strings(nvr)) }
}

fn no_strings(nvr: usize) -> Result<(), String> {
    match nvr {
        0 => Ok(()),
        _ => Err("this FMU has no String variables".into()),
    }
}

/// `fmi2SetReal`: inputs (finite) at any time, parameters before initialization ends.
///
/// # Safety
/// `c` is an instance; `vr` and `value` point to `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { set_values(c, "fmi2SetReal", Kind::Real, vr, nvr, value, |x| x) }
}

/// `fmi2SetInteger`: the grid's parameters.
///
/// # Safety
/// `c` is an instance; `vr` and `value` point to `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        set_values(
            c,
            "fmi2SetInteger",
            Kind::Integer,
            vr,
            nvr,
            value,
            f64::from,
        )
    }
}

/// `fmi2SetBoolean`: `from_steady`.
///
/// # Safety
/// `c` is an instance; `vr` and `value` point to `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        set_values(c, "fmi2SetBoolean", Kind::Boolean, vr, nvr, value, |b| {
            f64::from(u8::from(b != 0))
        })
    }
}

/// `fmi2SetString`: the FMU has no String variables.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { with(c, "fmi2SetString", |_| no_strings(nvr)) }
}

/// `fmi2GetFMUstate`: the state now, into `*state` (a new one where it is null).
///
/// # Safety
/// `c` is an instance; `state` points to null or to a state of this library not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2GetFMUstate", |comp| {
            let slot = state.as_mut().ok_or("FMUstate is a null pointer")?;
            put_state(slot, comp.inst.save());
            Ok(())
        })
    }
}

/// Stores `saved` in `*slot`: over the state there, or a new one.
///
/// # Safety
/// `*slot` is null or a state of this library not yet freed.
unsafe fn put_state(slot: &mut fmi2FMUstate, saved: Saved) {
    if slot.is_null() {
        *slot = Box::into_raw(Box::new(saved)) as fmi2FMUstate;
    } else {
        // SAFETY: the caller's contract.
        unsafe { *(*slot as *mut Saved) = saved };
    }
}

/// `fmi2SetFMUstate`: back to a saved state.
///
/// # Safety
/// `c` is an instance; `state` a state of this library not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2SetFMUstate", |comp| {
            let saved = (state as *const Saved)
                .as_ref()
                .ok_or("FMUstate is a null pointer")?;
            comp.inst.restore(saved)
        })
    }
}

/// `fmi2FreeFMUstate`: frees `*state` and sets it null.
///
/// # Safety
/// `c` is an instance; `state` points to null or a state of this library not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2FreeFMUstate", |_| {
            if let Some(slot) = state.as_mut() {
                if !slot.is_null() {
                    drop(Box::from_raw(*slot as *mut Saved));
                    *slot = std::ptr::null_mut();
                }
            }
            Ok(())
        })
    }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `c` is an instance; `state` a state of this library; `size` writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2SerializedFMUstateSize", |comp| {
            let saved = (state as *const Saved)
                .as_ref()
                .ok_or("FMUstate is a null pointer")?;
            let size = size.as_mut().ok_or("size is a null pointer")?;
            *size = comp.inst.serialize(saved).len();
            Ok(())
        })
    }
}

/// `fmi2SerializeFMUstate`: the state's bytes into `serializedState` (`size` of them, as
/// `fmi2SerializedFMUstateSize` said).
///
/// # Safety
/// `c` is an instance; `state` a state of this library; `serializedState` points to
/// `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2SerializeFMUstate", |comp| {
            let saved = (state as *const Saved)
                .as_ref()
                .ok_or("FMUstate is a null pointer")?;
            let bytes = comp.inst.serialize(saved);
            if bytes.len() != size {
                return Err(format!(
                    "size = {size}: the state has {} bytes (fmi2SerializedFMUstateSize)",
                    bytes.len()
                ));
            }
            let out = slice_mut(serializedState as *mut u8, size, "serializedState")?;
            out.copy_from_slice(&bytes);
            Ok(())
        })
    }
}

/// `fmi2DeSerializeFMUstate`: a state from its bytes, into `*state`.
///
/// # Safety
/// `c` is an instance; `serializedState` points to `size` bytes; `state` points to null or
/// a state of this library not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2DeSerializeFMUstate", |comp| {
            let bytes = slice(serializedState as *const u8, size, "serializedState")?;
            let slot = state.as_mut().ok_or("FMUstate is a null pointer")?;
            put_state(slot, comp.inst.deserialize(bytes)?);
            Ok(())
        })
    }
}

/// `fmi2GetDirectionalDerivative`: not provided (providesDirectionalDerivative is false).
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2GetDirectionalDerivative", |_| {
            Err("not provided by this FMU (providesDirectionalDerivative = false)".into())
        })
    }
}

/// `fmi2SetRealInputDerivatives`: not supported (canInterpolateInputs is false: the inputs
/// are held over each step).
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2SetRealInputDerivatives", |_| {
            Err(
                "not supported: the inputs are held over each step (canInterpolateInputs = false)"
                    .into(),
            )
        })
    }
}

/// `fmi2GetRealOutputDerivatives`: not provided (maxOutputDerivativeOrder is 0).
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2GetRealOutputDerivatives", |_| {
            Err("not provided (maxOutputDerivativeOrder = 0)".into())
        })
    }
}

/// `fmi2DoStep`: advances from `currentCommunicationPoint` by `communicationStepSize` (s)
/// with the inputs held ([`Instance::do_step`]).
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2DoStep", |comp| {
            comp.inst
                .do_step(currentCommunicationPoint, communicationStepSize)
        })
    }
}

/// `fmi2CancelStep`: steps are synchronous, there is nothing to cancel.
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2CancelStep", |_| {
            Err("steps are synchronous: nothing to cancel".into())
        })
    }
}

/// `fmi2GetStatus`: steps are synchronous, so no status is pending (fmi2Discard).
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    let _ = c;
    fmi2Discard
}

/// `fmi2GetRealStatus`: fmi2LastSuccessfulTime (2) is the time reached; other kinds
/// fmi2Discard.
///
/// # Safety
/// `c` is an instance; `value` writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    if s != 2 {
        return fmi2Discard;
    }
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2GetRealStatus", |comp| {
            *value.as_mut().ok_or("value is a null pointer")? = comp.inst.time();
            Ok(())
        })
    }
}

/// `fmi2GetIntegerStatus`: no integer status (fmi2Discard).
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    _c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    fmi2Discard
}

/// `fmi2GetBooleanStatus`: fmi2Terminated (3) is false (the FMU never ends a simulation);
/// other kinds fmi2Discard.
///
/// # Safety
/// `c` is an instance; `value` writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    if s != 3 {
        return fmi2Discard;
    }
    // SAFETY: the caller's contract.
    unsafe {
        with(c, "fmi2GetBooleanStatus", |_| {
            *value.as_mut().ok_or("value is a null pointer")? = 0;
            Ok(())
        })
    }
}

/// `fmi2GetStringStatus`: no string status (fmi2Discard).
///
/// # Safety
/// `c` is an instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    _c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    fmi2Discard
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_locations() {
        assert_eq!(
            resource_dir("file:///tmp/a%20b/resources").unwrap(),
            PathBuf::from("/tmp/a b/resources")
        );
        assert_eq!(
            resource_dir("file:/tmp/r").unwrap(),
            PathBuf::from("/tmp/r")
        );
        assert_eq!(
            resource_dir("file://localhost/tmp/r").unwrap(),
            PathBuf::from("/tmp/r")
        );
        assert!(resource_dir("file://elsewhere/tmp/r").is_err());
        assert_eq!(resource_dir("/tmp/r").unwrap(), PathBuf::from("/tmp/r"));
    }
}

//! The C ABI of FMI 2.0 Model Exchange and Co-Simulation: the types of `fmi2TypesPlatform.h` and `fmi2FunctionTypes.h`,
//! and one generic implementation per entry point. This is the only module with `unsafe`: every
//! host pointer is checked (NULL, alignment, length) before a reference or slice is made, and every
//! entry point runs inside `boundary`, which catches panics and turns errors into a status and one
//! log line. [`crate::export_fmu!`] instantiates these functions for a model as `#[no_mangle]` symbols.

#![allow(non_camel_case_types)] // The C type names of the standard.

pub mod fmi3;

use crate::instance::{CallResult, Instance};
use crate::logging::{LogSink, Logger, Status};
use crate::model::FmuModel;
use crate::state_machine::{Func, Interface, Standard, State};
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// fmi2Component.
pub type fmi2Component = *mut c_void;
/// fmi2ComponentEnvironment.
pub type fmi2ComponentEnvironment = *mut c_void;
/// fmi2FMUstate.
pub type fmi2FMUstate = *mut c_void;
/// fmi2ValueReference.
pub type fmi2ValueReference = c_uint;
/// fmi2Real.
pub type fmi2Real = f64;
/// fmi2Integer.
pub type fmi2Integer = c_int;
/// fmi2Boolean: a C int, fmi2True = 1, fmi2False = 0.
pub type fmi2Boolean = c_int;
/// fmi2String.
pub type fmi2String = *const c_char;
/// fmi2Byte.
pub type fmi2Byte = c_char;
/// fmi2Status, as returned to the host.
pub type fmi2Status = Status;
/// fmi2True.
pub const FMI2_TRUE: fmi2Boolean = 1;
/// fmi2False.
pub const FMI2_FALSE: fmi2Boolean = 0;
/// fmi2Type fmi2ModelExchange.
pub const FMI2_MODEL_EXCHANGE: c_int = 0;
/// fmi2Type fmi2CoSimulation.
pub const FMI2_CO_SIMULATION: c_int = 1;

/// fmi2EventInfo.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct fmi2EventInfo {
    /// The FMU needs another fmi2NewDiscreteStates.
    pub new_discrete_states_needed: fmi2Boolean,
    /// The FMU asks to end the simulation.
    pub terminate_simulation: fmi2Boolean,
    /// The nominals of the states changed.
    pub nominals_of_continuous_states_changed: fmi2Boolean,
    /// The values of the states changed.
    pub values_of_continuous_states_changed: fmi2Boolean,
    /// `next_event_time` is defined.
    pub next_event_time_defined: fmi2Boolean,
    /// The time of the next time event.
    pub next_event_time: fmi2Real,
}
/// fmi2StatusKind values.
pub const FMI2_DO_STEP_STATUS: c_int = 0;
/// fmi2PendingStatus.
pub const FMI2_PENDING_STATUS: c_int = 1;
/// fmi2LastSuccessfulTime.
pub const FMI2_LAST_SUCCESSFUL_TIME: c_int = 2;
/// fmi2Terminated.
pub const FMI2_TERMINATED: c_int = 3;

/// fmi2CallbackLogger (variadic, printf-style).
pub type fmi2CallbackLogger =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, c_int, fmi2String, fmi2String, ...);

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    /// Message sink.
    pub logger: Option<fmi2CallbackLogger>,
    /// calloc-like allocator (unused: canNotUseMemoryManagementFunctions).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// free-like deallocator (unused).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// Asynchronous step notification (unused).
    pub step_finished: Option<unsafe extern "C" fn(fmi2ComponentEnvironment, c_int)>,
    /// Passed back to the logger.
    pub component_environment: fmi2ComponentEnvironment,
}

/// The host's logger, as a sink for [`Logger`].
struct HostLogger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
}

/// Text for C: interior NUL bytes (impossible in our messages, possible in names) become '?'.
fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', "?")).unwrap_or_default()
}

impl LogSink for HostLogger {
    fn emit(&self, status: Status, category: &str, message: &str) {
        let category = c_text(category);
        let message = c_text(message);
        // SAFETY: the callback and environment come from the host's fmi2CallbackFunctions, which the
        // standard requires to stay valid for the instance's life. The message goes through a "%s"
        // format, so '%' in it is not interpreted; every string is NUL-terminated and outlives the call.
        unsafe {
            (self.callback)(
                self.environment,
                self.instance_name.as_ptr(),
                status as c_int,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

/// Runs `f`, turning a panic into `on_panic`: no panic crosses the C boundary.
#[inline]
fn boundary<R>(on_panic: R, f: impl FnOnce() -> R) -> R {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(on_panic)
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// The instance behind a component pointer.
///
/// # Safety
/// `c` is NULL or a pointer returned by [`instantiate`] for the same `M` and not yet freed.
#[inline]
unsafe fn instance<'a, M: FmuModel>(c: fmi2Component) -> Option<&'a mut Instance<M>> {
    // SAFETY: by this function's contract a non-NULL `c` points to a live `Instance<M>` that the host
    // does not use from another thread during this call (FMI 2.0 section 2.1.5).
    unsafe { c.cast::<Instance<M>>().as_mut() }
}

/// The common path of every FMI 2.0 entry point that takes an instance: see [`call_in`].
///
/// # Safety
/// As for `instance`.
#[inline]
unsafe fn call<M: FmuModel>(
    c: fmi2Component,
    func: Func,
    trace: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance<M>) -> CallResult<Status>,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe { call_in(Standard::Fmi2, c, func, trace, body) }
}

/// The common path of every entry point of `standard` that takes an instance: NULL check, fatal
/// check, standard check (an instance of the other standard's functions is refused), call trace,
/// state-machine check, panic catch, and the error log line.
///
/// # Safety
/// As for `instance`.
pub(crate) unsafe fn call_in<M: FmuModel>(
    standard: Standard,
    c: fmi2Component,
    func: Func,
    trace: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance<M>) -> CallResult<Status>,
) -> Status {
    boundary(Status::Fatal, || {
        // SAFETY: forwarded from this function's contract.
        let Some(inst) = (unsafe { instance::<M>(c) }) else {
            return Status::Error;
        };
        // Named only where a message is written: not on the per-step path.
        let name = || func.name_in(standard);
        if inst.state == State::Fatal {
            inst.logger.status(
                Status::Error,
                &format!(
                    "{}: the instance failed fatally; only {} is allowed",
                    name(),
                    Func::FreeInstance.name_in(standard)
                ),
            );
            return Status::Error;
        }
        if inst.standard != standard {
            inst.logger.status(
                Status::Error,
                &format!(
                    "{}: an {standard} function, and this instance was instantiated through {}",
                    name(),
                    inst.standard
                ),
            );
            return Status::Error;
        }
        inst.logger.call(|| format!("{}({})", name(), trace()));
        if !func.allowed(standard, inst.interface).contains(inst.state) {
            let why = match func.interface() {
                Some(i) if i != inst.interface => format!(
                    "a {i} function, and this instance was instantiated for {}",
                    inst.interface
                ),
                _ => format!("not allowed in state {}", inst.state.name_in(standard)),
            };
            inst.logger
                .status(Status::Error, &format!("{}: {why}", name()));
            return Status::Error;
        }
        match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
            Ok(Ok(status)) => status,
            Ok(Err(message)) => {
                inst.logger
                    .status(Status::Error, &format!("{}: {message}", name()));
                Status::Error
            }
            Err(p) => {
                inst.state = State::Fatal;
                inst.logger.status(
                    Status::Fatal,
                    &format!(
                        "{}: internal error, the instance is unusable: {}",
                        name(),
                        panic_text(&*p)
                    ),
                );
                Status::Fatal
            }
        }
    })
}

/// A read-only slice from a host array.
///
/// # Safety
/// A non-NULL `ptr` points to `n` readable values of `T` that stay valid during the call.
#[inline]
unsafe fn slice_in<'a, T>(ptr: *const T, n: usize, what: &str) -> CallResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    check_array(ptr, n, what)?;
    // SAFETY: non-NULL, aligned and not overflowing (checked above); readable for `n` values by the
    // contract.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// A writable slice into a host array.
///
/// # Safety
/// A non-NULL `ptr` points to `n` writable values of `T`, not aliased during the call.
#[inline]
unsafe fn slice_out<'a, T>(ptr: *mut T, n: usize, what: &str) -> CallResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    check_array(ptr, n, what)?;
    // SAFETY: as in `slice_in`, and unaliased by the contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

#[inline]
fn check_array<T>(ptr: *const T, n: usize, what: &str) -> CallResult {
    if ptr.is_null() {
        return Err(format!("{what} is NULL with {n} elements"));
    }
    if !(ptr as usize).is_multiple_of(std::mem::align_of::<T>()) {
        return Err(format!("{what} {ptr:p} is misaligned"));
    }
    if n.checked_mul(std::mem::size_of::<T>())
        .is_none_or(|b| b > isize::MAX as usize)
    {
        return Err(format!("{what}: {n} elements overflow the address space"));
    }
    Ok(())
}

/// One host string.
///
/// # Safety
/// A non-NULL `s` points to a NUL-terminated string valid during the call.
unsafe fn text<'a>(s: fmi2String, what: &str) -> CallResult<&'a str> {
    if s.is_null() {
        return Err(format!("{what} is NULL"));
    }
    // SAFETY: non-NULL and NUL-terminated by the contract.
    let c = unsafe { CStr::from_ptr(s) };
    c.to_str().map_err(|_| format!("{what} is not UTF-8"))
}

#[inline]
fn bool_from_c(b: fmi2Boolean, what: &str) -> CallResult<bool> {
    match b {
        FMI2_TRUE => Ok(true),
        FMI2_FALSE => Ok(false),
        other => Err(format!(
            "{what} = {other} is neither true (1) nor false (0)"
        )),
    }
}

#[inline]
fn ok(r: CallResult) -> CallResult<Status> {
    r.map(|()| Status::Ok)
}

/// fmi2GetTypesPlatform.
pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion.
pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2Instantiate. Returns NULL, after logging why where a logger is given, when the arguments are
/// wrong: NULL callbacks or logger, a NULL name, an fmuType other than Co-Simulation, a GUID of
/// another FMU, a resource location that is not a local `file:` URI (NULL and "" mean none), or a
/// model that cannot start.
///
/// # Safety
/// Every pointer argument is NULL or valid as the standard describes.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate<M: FmuModel>(
    instance_name: fmi2String,
    fmu_type: c_int,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    boundary(std::ptr::null_mut(), || {
        // SAFETY: NULL or valid per the contract; only read.
        let Some(functions) = (unsafe { functions.as_ref() }) else {
            return std::ptr::null_mut();
        };
        let Some(callback) = functions.logger else {
            return std::ptr::null_mut();
        };
        // SAFETY: NULL or a NUL-terminated string per the contract.
        let name = unsafe { text(instance_name, "instanceName") };
        let sink = HostLogger {
            callback,
            environment: functions.component_environment,
            instance_name: c_text(name.as_deref().unwrap_or("?")),
        };
        let logger = Logger::new(Box::new(sink), logging_on != FMI2_FALSE);
        let fail = |logger: &Logger, message: String| {
            logger.status(Status::Error, &format!("fmi2Instantiate: {message}"));
            std::ptr::null_mut()
        };
        if let Err(e) = name {
            return fail(&logger, e);
        }
        let interface = match fmu_type {
            FMI2_MODEL_EXCHANGE => Interface::ModelExchange,
            FMI2_CO_SIMULATION => Interface::CoSimulation,
            other => {
                return fail(
                    &logger,
                    format!("fmuType {other} is neither fmi2ModelExchange ({FMI2_MODEL_EXCHANGE}) nor fmi2CoSimulation ({FMI2_CO_SIMULATION})"),
                )
            }
        };
        let expected = match Instance::<M>::guid() {
            Ok(g) => g,
            Err(e) => {
                return fail(
                    &logger,
                    format!("the FMU's own variable table is invalid: {e}"),
                )
            }
        };
        // SAFETY: NULL or a NUL-terminated string per the contract.
        match unsafe { text(guid, "fmuGUID") } {
            Ok(g) if g == expected => {}
            Ok(g) => {
                return fail(
                    &logger,
                    format!("fmuGUID {g} does not match this FMU's GUID {expected}"),
                )
            }
            Err(e) => return fail(&logger, e),
        }
        let resources = if resource_location.is_null() {
            None
        } else {
            // SAFETY: non-NULL and NUL-terminated per the contract.
            let uri = match unsafe { text(resource_location, "fmuResourceLocation") } {
                Ok(u) => u,
                Err(e) => return fail(&logger, e),
            };
            match crate::resources::file_uri_to_path(uri) {
                Ok(p) => crate::resources::folder::<M>(p),
                // Hosts with nothing to pass pass "" as often as NULL: no resources either. A model
                // that needs one says so when it looks for it.
                Err(_) if uri.is_empty() => None,
                Err(e) => return fail(&logger, e),
            }
        };
        match Instance::<M>::new(logger, resources, interface) {
            Ok(inst) => Box::into_raw(Box::new(inst)).cast(),
            Err(e) => {
                // The logger moved into the failed constructor; report through a new one.
                let sink = HostLogger {
                    callback,
                    environment: functions.component_environment,
                    instance_name: c_text(name.as_deref().unwrap_or("?")),
                };
                fail(&Logger::new(Box::new(sink), true), e)
            }
        }
    })
}

/// fmi2FreeInstance and fmi3FreeInstance (either frees an instance of either standard): allowed in
/// every state, also after a fatal error; NULL is ignored.
///
/// # Safety
/// As for `instance`; `c` is not used afterwards.
pub unsafe fn free_instance<M: FmuModel>(c: fmi2Component) {
    boundary((), || {
        if c.is_null() {
            return;
        }
        // SAFETY: `c` came from `Box::into_raw` in `instantiate` for this `M` (the contract) and the
        // host gives up the pointer with this call, so the box is reclaimed exactly once.
        let inst = unsafe { Box::from_raw(c.cast::<Instance<M>>()) };
        inst.logger
            .call(|| format!("{}()", Func::FreeInstance.name_in(inst.standard)));
        drop(inst);
    })
}

/// fmi2SetDebugLogging.
///
/// # Safety
/// As for `instance`; `categories` NULL or `n` valid strings.
pub unsafe fn set_debug_logging<M: FmuModel>(
    standard: Standard,
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            standard,
            c,
            Func::SetDebugLogging,
            || format!("loggingOn={logging_on}, nCategories={n}"),
            |inst| {
                let on = bool_from_c(logging_on, "loggingOn")?;
                // SAFETY: NULL or `n` readable pointers per the contract.
                let ptrs = slice_in(categories, n, "categories")?;
                let names = ptrs
                    .iter()
                    // SAFETY: each is NULL or a NUL-terminated string per the contract.
                    .map(|&p| text(p, "category"))
                    .collect::<CallResult<Vec<_>>>()?;
                ok(inst.logger.configure(on, &names))
            },
        )
    }
}

/// fmi2SetupExperiment.
///
/// # Safety
/// As for `instance`.
pub unsafe fn setup_experiment<M: FmuModel>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> Status {
    let trace = || {
        format!("toleranceDefined={tolerance_defined}, tolerance={tolerance}, startTime={start_time}, stopTimeDefined={stop_time_defined}, stopTime={stop_time}")
    };
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Func::SetupExperiment, trace, |inst| {
            let tolerance =
                bool_from_c(tolerance_defined, "toleranceDefined")?.then_some(tolerance);
            let stop = bool_from_c(stop_time_defined, "stopTimeDefined")?.then_some(stop_time);
            ok(inst.setup_experiment(tolerance, start_time, stop))
        })
    }
}

macro_rules! simple_call {
    ($(#[$doc:meta])* $fn_name:ident, $func:expr, $method:ident) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// As for `instance`.
        pub unsafe fn $fn_name<M: FmuModel>(standard: Standard, c: fmi2Component) -> Status {
            // SAFETY: forwarded contract.
            unsafe { call_in::<M>(standard, c, $func, String::new, |inst| ok(inst.$method())) }
        }
    };
}

simple_call!(
    /// fmi2EnterInitializationMode.
    enter_initialization_mode, Func::EnterInitializationMode, enter_initialization
);
simple_call!(
    /// fmi2ExitInitializationMode.
    exit_initialization_mode, Func::ExitInitializationMode, exit_initialization
);
simple_call!(
    /// fmi2Terminate.
    terminate, Func::Terminate, terminate
);
simple_call!(
    /// fmi2Reset.
    reset, Func::Reset, reset
);

/// The getters and setters of a base type whose C type is its Rust type (fmi2Real, fmi2Integer):
/// the host's arrays are used in place, with no copy and no allocation.
macro_rules! get_set_in_place {
    ($get:ident, $set:ident, $gfunc:expr, $sfunc:expr, $c_type:ty, $inst_get:ident, $inst_set:ident) => {
        /// fmi2Get* of this type.
        ///
        /// # Safety
        /// As for `instance`; `vr` and `value` NULL or `n` valid elements.
        pub unsafe fn $get<M: FmuModel>(
            standard: Standard,
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            n: usize,
            value: *mut $c_type,
        ) -> Status {
            // SAFETY: forwarded contract.
            unsafe {
                call_in::<M>(
                    standard,
                    c,
                    $gfunc,
                    || format!("nvr={n}"),
                    |inst| {
                        let vr = slice_in(vr, n, "vr")?;
                        let out = slice_out(value, n, "value")?;
                        ok(inst.$inst_get(vr, out))
                    },
                )
            }
        }

        /// fmi2Set* of this type.
        ///
        /// # Safety
        /// As for `instance`; `vr` and `value` NULL or `n` valid elements.
        pub unsafe fn $set<M: FmuModel>(
            standard: Standard,
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            n: usize,
            value: *const $c_type,
        ) -> Status {
            // SAFETY: forwarded contract.
            unsafe {
                call_in::<M>(
                    standard,
                    c,
                    $sfunc,
                    || format!("nvr={n}"),
                    |inst| {
                        let vr = slice_in(vr, n, "vr")?;
                        inst.$inst_set(vr, slice_in(value, n, "value")?)
                    },
                )
            }
        }
    };
}

get_set_in_place!(
    get_real,
    set_real,
    Func::GetReal,
    Func::SetReal,
    fmi2Real,
    get_real,
    set_real
);
get_set_in_place!(
    get_integer,
    set_integer,
    Func::GetInteger,
    Func::SetInteger,
    fmi2Integer,
    get_integer,
    set_integer
);

/// fmi2GetBoolean.
///
/// # Safety
/// As for `instance`; `vr` and `value` NULL or `n` valid elements.
pub unsafe fn get_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Boolean,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(
            c,
            Func::GetBoolean,
            || format!("nvr={n}"),
            |inst| {
                let vr = slice_in(vr, n, "vr")?;
                let out = slice_out(value, n, "value")?;
                let mut values = vec![false; n];
                inst.get_boolean(vr, &mut values)?;
                for (o, v) in out.iter_mut().zip(values) {
                    *o = if v { FMI2_TRUE } else { FMI2_FALSE };
                }
                Ok(Status::Ok)
            },
        )
    }
}

/// fmi2SetBoolean: values other than fmi2True and fmi2False are refused.
///
/// # Safety
/// As for `instance`; `vr` and `value` NULL or `n` valid elements.
pub unsafe fn set_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Boolean,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(
            c,
            Func::SetBoolean,
            || format!("nvr={n}"),
            |inst| {
                let vr = slice_in(vr, n, "vr")?;
                let values = slice_in(value, n, "value")?
                    .iter()
                    .map(|&v| bool_from_c(v, "Boolean value"))
                    .collect::<CallResult<Vec<bool>>>()?;
                inst.set_boolean(vr, &values)
            },
        )
    }
}

/// fmi2GetString: the pointers stay valid until the next fmi2GetString on this instance.
///
/// # Safety
/// As for `instance`; `vr` and `value` NULL or `n` valid elements.
pub unsafe fn get_string<M: FmuModel>(
    standard: Standard,
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2String,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            standard,
            c,
            Func::GetString,
            || format!("nvr={n}"),
            |inst| {
                let vr = slice_in(vr, n, "vr")?;
                let out = slice_out(value, n, "value")?;
                let strings = inst.get_string(vr)?;
                for (o, s) in out.iter_mut().zip(strings) {
                    *o = s.as_ptr();
                }
                Ok(Status::Ok)
            },
        )
    }
}

/// fmi2SetString.
///
/// # Safety
/// As for `instance`; `vr` and `value` NULL or `n` valid elements, each string NUL-terminated.
pub unsafe fn set_string<M: FmuModel>(
    standard: Standard,
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2String,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            standard,
            c,
            Func::SetString,
            || format!("nvr={n}"),
            |inst| {
                let vr = slice_in(vr, n, "vr")?;
                let values = slice_in(value, n, "value")?
                    .iter()
                    // SAFETY: each string is NULL or NUL-terminated per the contract.
                    .map(|&s| text(s, "String value"))
                    .collect::<CallResult<Vec<&str>>>()?;
                inst.set_string(vr, &values)
            },
        )
    }
}

/// fmi2GetFMUstate.
///
/// # Safety
/// As for `instance`; `state` NULL or valid for reading and writing one pointer.
pub unsafe fn get_fmu_state<M: FmuModel>(
    standard: Standard,
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(standard, c, Func::GetFMUstate, String::new, |inst| {
            let slot = slice_out(state, 1, "FMUstate")?;
            slot[0] = inst
                .get_fmu_state(slot[0].cast_const().cast())?
                .cast_mut()
                .cast();
            Ok(Status::Ok)
        })
    }
}

/// fmi2SetFMUstate: only states this instance handed out are accepted.
///
/// # Safety
/// As for `instance`. `state` is only compared, never dereferenced unless it is one of ours.
pub unsafe fn set_fmu_state<M: FmuModel>(
    standard: Standard,
    c: fmi2Component,
    state: fmi2FMUstate,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            standard,
            c,
            Func::SetFMUstate,
            || format!("FMUstate={state:p}"),
            |inst| ok(inst.set_fmu_state(state.cast_const().cast())),
        )
    }
}

/// fmi2FreeFMUstate: frees and sets `*state` to NULL.
///
/// # Safety
/// As for `instance`; `state` NULL or valid for one pointer.
pub unsafe fn free_fmu_state<M: FmuModel>(
    standard: Standard,
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(standard, c, Func::FreeFMUstate, String::new, |inst| {
            if state.is_null() {
                return Ok(Status::Ok);
            }
            let slot = slice_out(state, 1, "FMUstate")?;
            inst.free_fmu_state(slot[0].cast_const().cast())?;
            slot[0] = std::ptr::null_mut();
            Ok(Status::Ok)
        })
    }
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// As for `instance`; `size` valid for one `size_t`.
pub unsafe fn serialized_fmu_state_size<M: FmuModel>(
    standard: Standard,
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            standard,
            c,
            Func::SerializedFMUstateSize,
            || format!("FMUstate={state:p}"),
            |inst| {
                let out = slice_out(size, 1, "size")?;
                out[0] = inst.serialize(state.cast_const().cast())?.len();
                Ok(Status::Ok)
            },
        )
    }
}

/// fmi2SerializeFMUstate.
///
/// # Safety
/// As for `instance`; `bytes` NULL or valid for `size` bytes.
pub unsafe fn serialize_fmu_state<M: FmuModel>(
    standard: Standard,
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            standard,
            c,
            Func::SerializeFMUstate,
            || format!("FMUstate={state:p}, size={size}"),
            |inst| {
                let data = inst.serialize(state.cast_const().cast())?;
                if size < data.len() {
                    return Err(format!(
                        "size {size} is too small: the state needs {} bytes",
                        data.len()
                    ));
                }
                let out = slice_out(bytes.cast::<u8>(), data.len(), "serializedState")?;
                out.copy_from_slice(&data);
                Ok(Status::Ok)
            },
        )
    }
}

/// fmi2DeSerializeFMUstate.
///
/// # Safety
/// As for `instance`; `bytes` NULL or `size` readable bytes; `state` valid for one pointer.
pub unsafe fn deserialize_fmu_state<M: FmuModel>(
    standard: Standard,
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            standard,
            c,
            Func::DeSerializeFMUstate,
            || format!("size={size}"),
            |inst| {
                let data = slice_in(bytes.cast::<u8>(), size, "serializedState")?;
                let slot = slice_out(state, 1, "FMUstate")?;
                slot[0] = inst
                    .deserialize(data, slot[0].cast_const().cast())?
                    .cast_mut()
                    .cast();
                Ok(Status::Ok)
            },
        )
    }
}

/// fmi2DoStep.
///
/// # Safety
/// As for `instance`.
pub unsafe fn do_step<M: FmuModel>(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    no_set_prior: fmi2Boolean,
) -> Status {
    let trace = || {
        format!("currentCommunicationPoint={current_communication_point}, communicationStepSize={communication_step_size}, noSetFMUStatePriorToCurrentPoint={no_set_prior}")
    };
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Func::DoStep, trace, |inst| {
            bool_from_c(no_set_prior, "noSetFMUStatePriorToCurrentPoint")?;
            ok(inst.do_step(current_communication_point, communication_step_size))
        })
    }
}

simple_call!(
    /// fmi2EnterEventMode.
    enter_event_mode, Func::EnterEventMode, enter_event_mode
);
simple_call!(
    /// fmi2EnterContinuousTimeMode.
    enter_continuous_time_mode, Func::EnterContinuousTimeMode, enter_continuous_time_mode
);

fn c_bool(b: bool) -> fmi2Boolean {
    if b {
        FMI2_TRUE
    } else {
        FMI2_FALSE
    }
}

/// fmi2NewDiscreteStates.
///
/// # Safety
/// As for `instance`; `info` valid for one fmi2EventInfo.
pub unsafe fn new_discrete_states<M: FmuModel>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, Func::NewDiscreteStates, String::new, |inst| {
            let out = slice_out(info, 1, "fmi2EventInfo")?;
            let e = inst.new_discrete_states()?;
            out[0] = fmi2EventInfo {
                new_discrete_states_needed: c_bool(e.new_discrete_states_needed),
                terminate_simulation: c_bool(e.terminate_simulation),
                nominals_of_continuous_states_changed: c_bool(e.nominals_changed),
                values_of_continuous_states_changed: c_bool(e.values_changed),
                next_event_time_defined: c_bool(e.next_event_time.is_some()),
                next_event_time: e.next_event_time.unwrap_or(0.0),
            };
            Ok(Status::Ok)
        })
    }
}

/// fmi2CompletedIntegratorStep.
///
/// # Safety
/// As for `instance`; both out pointers valid for one fmi2Boolean.
pub unsafe fn completed_integrator_step<M: FmuModel>(
    c: fmi2Component,
    no_set_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(
            c,
            Func::CompletedIntegratorStep,
            || format!("noSetFMUStatePriorToCurrentPoint={no_set_prior}"),
            |inst| {
                bool_from_c(no_set_prior, "noSetFMUStatePriorToCurrentPoint")?;
                let event = slice_out(enter_event_mode, 1, "enterEventMode")?;
                let terminate = slice_out(terminate_simulation, 1, "terminateSimulation")?;
                let (e, t) = inst.completed_integrator_step()?;
                event[0] = c_bool(e);
                terminate[0] = c_bool(t);
                Ok(Status::Ok)
            },
        )
    }
}

/// fmi2SetTime.
///
/// # Safety
/// As for `instance`.
pub unsafe fn set_time<M: FmuModel>(
    standard: Standard,
    c: fmi2Component,
    time: fmi2Real,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            standard,
            c,
            Func::SetTime,
            || format!("time={time}"),
            |inst| ok(inst.set_time(time)),
        )
    }
}

/// fmi2SetContinuousStates.
///
/// # Safety
/// As for `instance`; `x` NULL or `nx` readable values.
pub unsafe fn set_continuous_states<M: FmuModel>(
    standard: Standard,
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            standard,
            c,
            Func::SetContinuousStates,
            || format!("nx={nx}"),
            |inst| ok(inst.set_continuous_states(slice_in(x, nx, "x")?)),
        )
    }
}

/// The Model Exchange getters of one Real array: states, derivatives, event indicators, nominals.
macro_rules! real_array_out {
    ($(#[$doc:meta])* $fn_name:ident, $func:expr, $method:ident, $what:literal) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// As for `instance`; the array NULL or `n` writable values.
        pub unsafe fn $fn_name<M: FmuModel>(
            standard: Standard,
            c: fmi2Component,
            values: *mut fmi2Real,
            n: usize,
        ) -> Status {
            // SAFETY: forwarded contract.
            unsafe {
                call_in::<M>(
                    standard,
                    c,
                    $func,
                    || format!("n={n}"),
                    |inst| ok(inst.$method(slice_out(values, n, $what)?)),
                )
            }
        }
    };
}

real_array_out!(
    /// fmi2GetDerivatives.
    get_derivatives, Func::GetDerivatives, get_derivatives, "derivatives"
);
real_array_out!(
    /// fmi2GetEventIndicators.
    get_event_indicators, Func::GetEventIndicators, get_event_indicators, "eventIndicators"
);
real_array_out!(
    /// fmi2GetContinuousStates.
    get_continuous_states, Func::GetContinuousStates, get_continuous_states, "x"
);
real_array_out!(
    /// fmi2GetNominalsOfContinuousStates.
    get_nominals_of_continuous_states,
    Func::GetNominalsOfContinuousStates,
    get_nominals,
    "x_nominal"
);

/// fmi2GetDirectionalDerivative.
///
/// # Safety
/// As for `instance`; each array NULL or of the length given.
#[allow(clippy::too_many_arguments)] // The standard's arguments and which standard's.
pub unsafe fn get_directional_derivative<M: FmuModel>(
    standard: Standard,
    c: fmi2Component,
    unknown: *const fmi2ValueReference,
    n_unknown: usize,
    known: *const fmi2ValueReference,
    n_known: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            standard,
            c,
            Func::GetDirectionalDerivative,
            || format!("nUnknown={n_unknown}, nKnown={n_known}"),
            |inst| {
                let unknown = slice_in(unknown, n_unknown, "vUnknown_ref")?;
                let known = slice_in(known, n_known, "vKnown_ref")?;
                let dv_known = slice_in(dv_known, n_known, "dvKnown")?;
                let dv_unknown = slice_out(dv_unknown, n_unknown, "dvUnknown")?;
                ok(inst.get_directional_derivative(unknown, known, dv_known, dv_unknown))
            },
        )
    }
}

/// fmi2SetRealInputDerivatives.
///
/// # Safety
/// As for `instance`; each array NULL or `n` values.
pub unsafe fn set_real_input_derivatives<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(
            c,
            Func::SetRealInputDerivatives,
            || format!("nvr={n}"),
            |inst| {
                let vr = slice_in(vr, n, "vr")?;
                let order = slice_in(order, n, "order")?;
                ok(inst.set_input_derivatives(vr, order, slice_in(value, n, "value")?))
            },
        )
    }
}

/// fmi2GetRealOutputDerivatives.
///
/// # Safety
/// As for `instance`; each array NULL or `n` values.
pub unsafe fn get_real_output_derivatives<M: FmuModel>(
    standard: Standard,
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            standard,
            c,
            Func::GetRealOutputDerivatives,
            || format!("nvr={n}"),
            |inst| {
                let vr = slice_in(vr, n, "vr")?;
                let order = slice_in(order, n, "order")?;
                ok(inst.get_output_derivatives(vr, order, slice_out(value, n, "value")?))
            },
        )
    }
}

/// An entry point of a capability this FMU does not declare: fmi2Error with the reason.
///
/// # Safety
/// As for `instance`.
pub unsafe fn unsupported<M: FmuModel>(c: fmi2Component, func: Func, why: &'static str) -> Status {
    // SAFETY: forwarded contract.
    unsafe { call::<M>(c, func, String::new, |_| Err(why.to_string())) }
}

/// fmi2GetStatus, fmi2GetIntegerStatus and fmi2GetStringStatus: no status of those kinds exists
/// without asynchronous steps.
///
/// # Safety
/// As for `instance`.
pub unsafe fn no_status<M: FmuModel>(c: fmi2Component, func: Func, kind: c_int) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(
            c,
            func,
            || format!("kind={kind}"),
            |_| {
                Err(format!(
                    "status kind {kind} is not available: this FMU never returns fmi2Pending"
                ))
            },
        )
    }
}

/// fmi2GetRealStatus: fmi2LastSuccessfulTime is the FMU's time.
///
/// # Safety
/// As for `instance`; `value` valid for one value.
pub unsafe fn get_real_status<M: FmuModel>(
    c: fmi2Component,
    kind: c_int,
    value: *mut fmi2Real,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(
            c,
            Func::GetRealStatus,
            || format!("kind={kind}"),
            |inst| {
                if kind != FMI2_LAST_SUCCESSFUL_TIME {
                    return Err(format!("status kind {kind} is not fmi2LastSuccessfulTime ({FMI2_LAST_SUCCESSFUL_TIME})"));
                }
                slice_out(value, 1, "value")?[0] = inst.time();
                Ok(Status::Ok)
            },
        )
    }
}

/// fmi2GetBooleanStatus: fmi2Terminated is false (the FMU never ends a simulation by itself).
///
/// # Safety
/// As for `instance`; `value` valid for one value.
pub unsafe fn get_boolean_status<M: FmuModel>(
    c: fmi2Component,
    kind: c_int,
    value: *mut fmi2Boolean,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(
            c,
            Func::GetBooleanStatus,
            || format!("kind={kind}"),
            |_| {
                if kind != FMI2_TERMINATED {
                    return Err(format!(
                        "status kind {kind} is not fmi2Terminated ({FMI2_TERMINATED})"
                    ));
                }
                slice_out(value, 1, "value")?[0] = FMI2_FALSE;
                Ok(Status::Ok)
            },
        )
    }
}

/// The description text for the packager: modelDescription.xml, or `error: ...`.
pub fn model_description_text<M: FmuModel>() -> *const c_char {
    description_or_error::<M>(|d| d.xml.as_ptr())
}

/// documentation/index.html for the packager, or `error: ...`.
pub fn documentation_text<M: FmuModel>() -> *const c_char {
    description_or_error::<M>(|d| d.html.as_ptr())
}

fn description_or_error<M: FmuModel>(
    pick: fn(&crate::describe::Texts) -> *const c_char,
) -> *const c_char {
    boundary(c"error: panic while describing the model".as_ptr(), || {
        match crate::describe::texts_or_reason::<M>() {
            Ok(d) => pick(d),
            Err(reason) => reason.as_ptr(),
        }
    })
}

/// A value kept until the library is unloaded, with the function that frees it.
struct Kept {
    value: *mut (),
    free: unsafe fn(*mut ()),
}

// SAFETY: the pointer is only ever used by `unload`, which frees each value once; the values
// themselves are `Send + Sync` (required by `keep_until_unload`).
unsafe impl Send for Kept {}

/// What [`keep_until_unload`] handed out.
static KEPT: std::sync::Mutex<Vec<Kept>> = std::sync::Mutex::new(Vec::new());

/// Moves `value` to the heap for the rest of the library's life: it is freed by [`unload`] when the
/// host unloads the binary, so that a host that loads and unloads an FMU per run loses nothing.
pub fn keep_until_unload<T: Send + Sync + 'static>(value: T) -> &'static T {
    unsafe fn free<T>(p: *mut ()) {
        // SAFETY: `p` came from `Box::into_raw` of a `Box<T>` below and is freed only here, once.
        drop(unsafe { Box::from_raw(p.cast::<T>()) });
    }
    let raw = Box::into_raw(Box::new(value));
    if let Ok(mut kept) = KEPT.lock() {
        kept.push(Kept {
            value: raw.cast(),
            free: free::<T>,
        });
    }
    // SAFETY: the box is freed only by `unload`, when no caller can use the library any more.
    unsafe { &*raw }
}

/// Frees what [`keep_until_unload`] kept: registered by [`crate::export_fmu!`] to run when the
/// binary is unloaded (dlclose, or the end of the process).
pub extern "C" fn unload() {
    let kept = KEPT.lock().map(|mut k| std::mem::take(&mut *k));
    for k in kept.unwrap_or_default() {
        // SAFETY: each value was kept once and is freed once; after unload nothing of the library
        // runs, so no reference to it is used again.
        unsafe { (k.free)(k.value) };
    }
}

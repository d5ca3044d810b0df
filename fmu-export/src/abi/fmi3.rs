//! The C ABI of FMI 3.0 Model Exchange and Co-Simulation (`fmi3PlatformTypes.h`,
//! `fmi3FunctionTypes.h`), on the same instance, checks and panic boundary as FMI 2.0: the
//! functions both standards share are the FMI 2.0 module's, called with [`Standard::Fmi3`]; this
//! module has what FMI 3.0 changed (instantiation, the C `bool`, array lengths, the step's flags,
//! the discrete-state update) and what it added. [`crate::export_fmu!`] exports them all.

use super::{bool_from_c, boundary, c_text, call_in, ok, slice_in, slice_out, text};
use crate::instance::{CallResult, Instance};
use crate::logging::{LogSink, Logger, Status};
use crate::model::FmuModel;
use crate::state_machine::{always_refused, Func, Interface, Standard};
use std::ffi::{c_char, c_int, c_void};
use std::path::PathBuf;

/// fmi3Instance.
pub type fmi3Instance = *mut c_void;
/// fmi3InstanceEnvironment.
pub type fmi3InstanceEnvironment = *mut c_void;
/// fmi3FMUState.
pub type fmi3FMUState = *mut c_void;
/// fmi3ValueReference.
pub type fmi3ValueReference = u32;
/// fmi3Float64.
pub type fmi3Float64 = f64;
/// fmi3Int32.
pub type fmi3Int32 = i32;
/// fmi3Boolean: a C `bool`, taken as its byte so that a value other than 0 or 1 is refused
/// rather than undefined behaviour.
pub type fmi3Boolean = u8;
/// fmi3String.
pub type fmi3String = *const c_char;
/// fmi3Byte.
pub type fmi3Byte = u8;
/// fmi3Status: the values of fmi2Status (fmi3 has no Pending).
pub type fmi3Status = Status;

/// fmi3LogMessageCallback.
pub type fmi3LogMessageCallback =
    unsafe extern "C" fn(fmi3InstanceEnvironment, c_int, fmi3String, fmi3String);

/// The host's FMI 3.0 logger.
struct HostLogger3 {
    callback: Option<fmi3LogMessageCallback>,
    environment: fmi3InstanceEnvironment,
}

impl LogSink for HostLogger3 {
    fn emit(&self, status: Status, category: &str, message: &str) {
        let Some(callback) = self.callback else {
            return;
        };
        let category = c_text(category);
        let message = c_text(message);
        // SAFETY: the callback and environment were given to fmi3Instantiate*, which the standard
        // requires to stay valid for the instance's life; both strings are NUL-terminated and
        // outlive the call. FMI 3.0's callback is not variadic: the message is passed as it is.
        unsafe {
            callback(
                self.environment,
                status as c_int,
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

#[inline]
fn bool3(b: fmi3Boolean, what: &str) -> CallResult<bool> {
    bool_from_c(c_int::from(b), what)
}

#[inline]
fn c_bool3(b: bool) -> fmi3Boolean {
    u8::from(b)
}

/// The standard asks for a length per value array; where every variable concerned is a scalar it
/// is the number of references.
fn same_length(n_values: usize, nvr: usize, what: &str) -> CallResult {
    if n_values != nvr {
        return Err(format!(
            "{what} = {n_values} differs from nValueReferences = {nvr}: one value per reference"
        ));
    }
    Ok(())
}

/// A call whose array lengths disagree: refused through the usual path (state check, log line)
/// with `check`'s reason.
///
/// # Safety
/// As for `instance`.
unsafe fn lengths_refused<M: FmuModel>(
    c: fmi3Instance,
    func: Func,
    check: impl FnOnce() -> CallResult,
) -> Status {
    // SAFETY: forwarded contract; nothing but the instance is read.
    unsafe { call_in::<M>(Standard::Fmi3, c, func, String::new, |_| ok(check())) }
}

/// fmi3GetVersion.
pub fn get_version() -> *const c_char {
    c"3.0".as_ptr()
}

/// What fmi3InstantiateModelExchange and fmi3InstantiateCoSimulation share: the logger, the
/// name, the token and the resource path, then the instance.
///
/// # Safety
/// Every pointer argument is NULL or valid as the standard describes.
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate<M: FmuModel>(
    func: &str,
    interface: Interface,
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log_message: Option<fmi3LogMessageCallback>,
    interface_checks: impl FnOnce() -> CallResult,
) -> fmi3Instance {
    boundary(std::ptr::null_mut(), || {
        let sink = || HostLogger3 {
            callback: log_message,
            environment,
        };
        let fail = |logger: &Logger, message: String| {
            logger.status(Status::Error, &format!("{func}: {message}"));
            std::ptr::null_mut()
        };
        let logger = Logger::new(Box::new(sink()), logging_on != 0);
        // SAFETY: NULL or a NUL-terminated string per the contract.
        let name = unsafe { text(instance_name, "instanceName") };
        match &name {
            Ok(n) if n.trim().is_empty() => {
                return fail(&logger, "instanceName is empty".into());
            }
            Ok(_) => {}
            Err(e) => return fail(&logger, e.clone()),
        }
        if let Err(e) = bool3(logging_on, "loggingOn").and_then(|_| interface_checks()) {
            return fail(&logger, e);
        }
        let expected = match Instance::<M>::token() {
            Ok(t) => t,
            Err(e) => {
                return fail(
                    &logger,
                    format!("the FMU's own variable table is invalid: {e}"),
                )
            }
        };
        // SAFETY: NULL or a NUL-terminated string per the contract.
        match unsafe { text(token, "instantiationToken") } {
            Ok(t) if t == expected => {}
            Ok(t) => {
                return fail(
                    &logger,
                    format!(
                        "instantiationToken {t} does not match this FMU's token {expected} \
                         (the FMI 3.0 modelDescription.xml of this build)"
                    ),
                )
            }
            Err(e) => return fail(&logger, e),
        }
        // FMI 3.0 passes a path (with a trailing separator), not a URI; NULL means none.
        let resources = if resource_path.is_null() {
            None
        } else {
            // SAFETY: non-NULL and NUL-terminated per the contract.
            match unsafe { text(resource_path, "resourcePath") } {
                Ok("") => None,
                Ok(p) => crate::resources::folder::<M>(PathBuf::from(p)),
                Err(e) => return fail(&logger, e),
            }
        };
        match Instance::<M>::new(logger, resources, interface) {
            Ok(mut inst) => {
                inst.standard = Standard::Fmi3;
                Box::into_raw(Box::new(inst)).cast()
            }
            Err(e) => fail(&Logger::new(Box::new(sink()), true), e),
        }
    })
}

/// fmi3InstantiateModelExchange.
///
/// # Safety
/// Every pointer argument is NULL or valid as the standard describes.
pub unsafe fn instantiate_model_exchange<M: FmuModel>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log_message: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    // SAFETY: forwarded contract.
    unsafe {
        instantiate::<M>(
            "fmi3InstantiateModelExchange",
            Interface::ModelExchange,
            instance_name,
            token,
            resource_path,
            logging_on,
            environment,
            log_message,
            || Ok(()),
        )
    }
}

/// fmi3InstantiateCoSimulation: without event mode, early return or intermediate updates, so
/// `eventModeUsed` must be false and no intermediate variables can be required.
///
/// # Safety
/// Every pointer argument is NULL or valid as the standard describes.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: FmuModel>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    early_return_allowed: fmi3Boolean,
    _required: *const fmi3ValueReference,
    n_required: usize,
    environment: fmi3InstanceEnvironment,
    log_message: Option<fmi3LogMessageCallback>,
    _intermediate_update: *const c_void,
) -> fmi3Instance {
    let checks = || {
        if bool3(event_mode_used, "eventModeUsed")? {
            return Err(
                "eventModeUsed is true, and this FMU's Co-Simulation has no event mode \
                        (hasEventMode = false)"
                    .into(),
            );
        }
        bool3(early_return_allowed, "earlyReturnAllowed")?;
        if n_required != 0 {
            return Err(format!(
                "{n_required} required intermediate variables: this FMU provides no intermediate \
                 update (providesIntermediateUpdate = false)"
            ));
        }
        Ok(())
    };
    // SAFETY: forwarded contract.
    unsafe {
        instantiate::<M>(
            "fmi3InstantiateCoSimulation",
            Interface::CoSimulation,
            instance_name,
            token,
            resource_path,
            logging_on,
            environment,
            log_message,
            checks,
        )
    }
}

/// fmi3InstantiateScheduledExecution: not provided; NULL, with a log line where a logger is given.
///
/// # Safety
/// `log_message` NULL or a valid callback; `environment` is passed back to it.
pub unsafe fn instantiate_scheduled_execution(
    environment: fmi3InstanceEnvironment,
    log_message: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    boundary(std::ptr::null_mut(), || {
        let sink = HostLogger3 {
            callback: log_message,
            environment,
        };
        sink.emit(
            Status::Error,
            "logStatusError",
            "fmi3InstantiateScheduledExecution: this FMU provides Model Exchange and \
             Co-Simulation only (no ScheduledExecution element)",
        );
        std::ptr::null_mut()
    })
}

/// fmi3SetDebugLogging.
///
/// # Safety
/// As for `instance`; `categories` NULL or `n` valid strings.
pub unsafe fn set_debug_logging<M: FmuModel>(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> Status {
    // SAFETY: forwarded contract; the FMI 2.0 implementation takes the value as a C int.
    unsafe {
        super::set_debug_logging::<M>(Standard::Fmi3, c, c_int::from(logging_on), n, categories)
    }
}

/// fmi3EnterInitializationMode: FMI 2.0's fmi2SetupExperiment and fmi2EnterInitializationMode
/// in one call.
///
/// # Safety
/// As for `instance`.
pub unsafe fn enter_initialization_mode<M: FmuModel>(
    c: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> Status {
    let trace = || {
        format!("toleranceDefined={tolerance_defined}, tolerance={tolerance}, startTime={start_time}, stopTimeDefined={stop_time_defined}, stopTime={stop_time}")
    };
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            Standard::Fmi3,
            c,
            Func::EnterInitializationMode,
            trace,
            |inst| {
                let tolerance = bool3(tolerance_defined, "toleranceDefined")?.then_some(tolerance);
                let stop = bool3(stop_time_defined, "stopTimeDefined")?.then_some(stop_time);
                inst.setup_experiment(tolerance, start_time, stop)?;
                ok(inst.enter_initialization())
            },
        )
    }
}

/// The getters and setters whose C type is the Rust type (Float64, Int32): an array's reference
/// stands for its elements (see [`Instance::elements3`]); the host's value array is used in
/// place.
macro_rules! get_set_in_place3 {
    ($get:ident, $set:ident, $gfunc:expr, $sfunc:expr, $c_type:ty, $inst_get:ident, $inst_set:ident) => {
        /// fmi3Get* of this type.
        ///
        /// # Safety
        /// As for `instance`; `vr` NULL or `nvr` and `value` NULL or `n_values` elements.
        pub unsafe fn $get<M: FmuModel>(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            value: *mut $c_type,
            n_values: usize,
        ) -> Status {
            // SAFETY: forwarded contract.
            unsafe {
                call_in::<M>(
                    Standard::Fmi3,
                    c,
                    $gfunc,
                    || format!("nvr={nvr}, nValues={n_values}"),
                    |inst| {
                        let vr = slice_in(vr, nvr, "valueReferences")?;
                        let rows = inst.elements3(vr, n_values, "nValues")?;
                        let out = slice_out(value, n_values, "values")?;
                        ok(inst.$inst_get(&rows, out))
                    },
                )
            }
        }

        /// fmi3Set* of this type.
        ///
        /// # Safety
        /// As for `instance`; `vr` NULL or `nvr` and `value` NULL or `n_values` elements.
        pub unsafe fn $set<M: FmuModel>(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            value: *const $c_type,
            n_values: usize,
        ) -> Status {
            // SAFETY: forwarded contract.
            unsafe {
                call_in::<M>(
                    Standard::Fmi3,
                    c,
                    $sfunc,
                    || format!("nvr={nvr}, nValues={n_values}"),
                    |inst| {
                        let vr = slice_in(vr, nvr, "valueReferences")?;
                        let rows = inst.elements3(vr, n_values, "nValues")?;
                        inst.$inst_set(&rows, slice_in(value, n_values, "values")?)
                    },
                )
            }
        }
    };
}

get_set_in_place3!(
    get_float64,
    set_float64,
    Func::GetReal,
    Func::SetReal,
    fmi3Float64,
    get_real,
    set_real
);
get_set_in_place3!(
    get_int32,
    set_int32,
    Func::GetInteger,
    Func::SetInteger,
    fmi3Int32,
    get_integer,
    set_integer
);

/// fmi3GetString.
///
/// # Safety
/// As for `instance`; `vr` NULL or `nvr` and `value` NULL or `n_values` elements.
pub unsafe fn get_string<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3String,
    n_values: usize,
) -> Status {
    if n_values != nvr {
        // SAFETY: forwarded contract.
        return unsafe {
            lengths_refused::<M>(c, Func::GetString, || {
                same_length(n_values, nvr, "nValues (no String is an array)")
            })
        };
    }
    // SAFETY: forwarded contract, `value` holds `nvr` elements.
    unsafe { super::get_string::<M>(Standard::Fmi3, c, vr, nvr, value) }
}

/// fmi3SetString.
///
/// # Safety
/// As for `instance`; `vr` NULL or `nvr` and `value` NULL or `n_values` elements.
pub unsafe fn set_string<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3String,
    n_values: usize,
) -> Status {
    if n_values != nvr {
        // SAFETY: forwarded contract.
        return unsafe {
            lengths_refused::<M>(c, Func::SetString, || {
                same_length(n_values, nvr, "nValues (no String is an array)")
            })
        };
    }
    // SAFETY: forwarded contract, `value` holds `nvr` elements.
    unsafe { super::set_string::<M>(Standard::Fmi3, c, vr, nvr, value) }
}

/// fmi3GetBoolean.
///
/// # Safety
/// As for `instance`; `vr` NULL or `nvr` and `value` NULL or `n_values` elements.
pub unsafe fn get_boolean<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3Boolean,
    n_values: usize,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            Standard::Fmi3,
            c,
            Func::GetBoolean,
            || format!("nvr={nvr}"),
            |inst| {
                let vr = slice_in(vr, nvr, "valueReferences")?;
                let rows = inst.elements3(vr, n_values, "nValues")?;
                let out = slice_out(value, n_values, "values")?;
                let mut values = vec![false; n_values];
                inst.get_boolean(&rows, &mut values)?;
                for (o, v) in out.iter_mut().zip(values) {
                    *o = c_bool3(v);
                }
                Ok(Status::Ok)
            },
        )
    }
}

/// fmi3SetBoolean: bytes other than 0 and 1 are refused.
///
/// # Safety
/// As for `instance`; `vr` NULL or `nvr` and `value` NULL or `n_values` elements.
pub unsafe fn set_boolean<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3Boolean,
    n_values: usize,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            Standard::Fmi3,
            c,
            Func::SetBoolean,
            || format!("nvr={nvr}"),
            |inst| {
                let vr = slice_in(vr, nvr, "valueReferences")?;
                let rows = inst.elements3(vr, n_values, "nValues")?;
                let values = slice_in(value, n_values, "values")?
                    .iter()
                    .map(|&v| bool3(v, "Boolean value"))
                    .collect::<CallResult<Vec<bool>>>()?;
                inst.set_boolean(&rows, &values)
            },
        )
    }
}

/// fmi3GetInt64: the values of enumerations (FMI 3.0 reads an Enumeration as an Int64).
///
/// # Safety
/// As for `instance`; `vr` NULL or `nvr` and `value` NULL or `n_values` elements.
pub unsafe fn get_int64<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut i64,
    n_values: usize,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            Standard::Fmi3,
            c,
            Func::GetInt64,
            || format!("nvr={nvr}"),
            |inst| {
                let vr = slice_in(vr, nvr, "valueReferences")?;
                let rows = inst.elements3(vr, n_values, "nValues")?;
                let out = slice_out(value, n_values, "values")?;
                inst.get_enumeration(&rows, out)?;
                Ok(Status::Ok)
            },
        )
    }
}

/// fmi3SetInt64: the values of enumerations, each refused unless it is an item.
///
/// # Safety
/// As for `instance`; `vr` NULL or `nvr` and `value` NULL or `n_values` elements.
pub unsafe fn set_int64<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const i64,
    n_values: usize,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            Standard::Fmi3,
            c,
            Func::SetInt64,
            || format!("nvr={nvr}"),
            |inst| {
                let vr = slice_in(vr, nvr, "valueReferences")?;
                let rows = inst.elements3(vr, n_values, "nValues")?;
                let values = slice_in(value, n_values, "values")?;
                inst.set_enumeration(&rows, values)
            },
        )
    }
}

/// The getters and setters of the types this FMU has no variable of (Float32, the other
/// integers but Int64, Binary): no reference is valid, so only an empty call succeeds.
///
/// # Safety
/// As for `instance`; `vr` NULL or `nvr` elements.
pub unsafe fn no_variables<M: FmuModel>(
    c: fmi3Instance,
    func: Func,
    vr: *const fmi3ValueReference,
    nvr: usize,
    n_values: usize,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            Standard::Fmi3,
            c,
            func,
            || format!("nvr={nvr}"),
            |_| {
                same_length(n_values, nvr, "nValues")?;
                let vr = slice_in(vr, nvr, "valueReferences")?;
                match vr.first() {
                    None => Ok(Status::Ok),
                    Some(first) => Err(format!(
                        "value reference {first}: this FMU has no variable of this type (its \
                         variables are Float64, Int32, Boolean, String and Enumeration, an \
                         Int64)"
                    )),
                }
            },
        )
    }
}

/// A function of a feature this FMU does not provide, in a state where the standard allows it:
/// fmi3Error with the reason of [`always_refused`].
///
/// # Safety
/// As for `instance`.
pub unsafe fn not_provided<M: FmuModel>(c: fmi3Instance, func: Func) -> Status {
    let why = always_refused(func).unwrap_or("not provided by this FMU");
    // SAFETY: forwarded contract.
    unsafe { call_in::<M>(Standard::Fmi3, c, func, String::new, |_| Err(why.into())) }
}

/// fmi3GetDirectionalDerivative: `sensitivity = J seed`, an array's reference standing for its
/// elements in both lists.
///
/// # Safety
/// As for `instance`; each array NULL or of the length given.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_directional_derivative<M: FmuModel>(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            Standard::Fmi3,
            c,
            Func::GetDirectionalDerivative,
            || format!("nUnknowns={n_unknowns}, nKnowns={n_knowns}"),
            |inst| {
                let unknowns = slice_in(unknowns, n_unknowns, "unknowns")?;
                let knowns = slice_in(knowns, n_knowns, "knowns")?;
                let knowns = inst.elements3(knowns, n_seed, "nSeed (the values of the knowns)")?;
                let unknowns = inst.elements3(
                    unknowns,
                    n_sensitivity,
                    "nSensitivity (the values of the unknowns)",
                )?;
                let seed = slice_in(seed, n_seed, "seed")?;
                let out = slice_out(sensitivity, n_sensitivity, "sensitivity")?;
                ok(inst.get_directional_derivative(&unknowns, &knowns, seed, out))
            },
        )
    }
}

/// fmi3GetAdjointDerivative: `sensitivity = Jᵀ seed`, one directional derivative per known value
/// (the models here have a handful of knowns, so the columns cost what a transposed product
/// would).
///
/// # Safety
/// As for `instance`; each array NULL or of the length given.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_adjoint_derivative<M: FmuModel>(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            Standard::Fmi3,
            c,
            Func::GetAdjointDerivative,
            || format!("nUnknowns={n_unknowns}, nKnowns={n_knowns}"),
            |inst| {
                let unknowns = slice_in(unknowns, n_unknowns, "unknowns")?;
                let knowns = slice_in(knowns, n_knowns, "knowns")?;
                let unknowns =
                    inst.elements3(unknowns, n_seed, "nSeed (the values of the unknowns)")?;
                let knowns = inst.elements3(
                    knowns,
                    n_sensitivity,
                    "nSensitivity (the values of the knowns)",
                )?;
                let seed = slice_in(seed, n_seed, "seed")?;
                let out = slice_out(sensitivity, n_sensitivity, "sensitivity")?;
                if let Some(bad) = seed.iter().find(|s| !s.is_finite()) {
                    return Err(format!("seed {bad} must be finite"));
                }
                let mut column = vec![0.0; unknowns.len()];
                let mut result = vec![0.0; knowns.len()];
                for (k, slot) in knowns.iter().zip(&mut result) {
                    inst.get_directional_derivative(&unknowns, &[*k], &[1.0], &mut column)?;
                    *slot = column.iter().zip(seed).map(|(j, s)| j * s).sum();
                }
                out.copy_from_slice(&result);
                Ok(Status::Ok)
            },
        )
    }
}

/// fmi3GetOutputDerivatives: one order per reference, which holds for each of an array's
/// elements.
///
/// # Safety
/// As for `instance`; each array NULL or of the length given.
pub unsafe fn get_output_derivatives<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    order: *const fmi3Int32,
    value: *mut fmi3Float64,
    n_values: usize,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            Standard::Fmi3,
            c,
            Func::GetRealOutputDerivatives,
            || format!("nvr={nvr}, nValues={n_values}"),
            |inst| {
                let vr = slice_in(vr, nvr, "valueReferences")?;
                let order = slice_in(order, nvr, "orders")?;
                let rows = inst.elements3(vr, n_values, "nValues")?;
                let orders: Vec<i32> = vr
                    .iter()
                    .zip(order)
                    .flat_map(|(&r, &o)| std::iter::repeat_n(o, inst.values_of(r) as usize))
                    .collect();
                let out = slice_out(value, n_values, "values")?;
                ok(inst.get_output_derivatives(&rows, &orders, out))
            },
        )
    }
}

/// fmi3DoStep: the whole step, never early, no event to handle, nothing terminates.
///
/// # Safety
/// As for `instance`; each out pointer valid for one value.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: FmuModel>(
    c: fmi3Instance,
    current_communication_point: fmi3Float64,
    communication_step_size: fmi3Float64,
    no_set_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> Status {
    let trace = || {
        format!("currentCommunicationPoint={current_communication_point}, communicationStepSize={communication_step_size}, noSetFMUStatePriorToCurrentPoint={no_set_prior}")
    };
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(Standard::Fmi3, c, Func::DoStep, trace, |inst| {
            bool3(no_set_prior, "noSetFMUStatePriorToCurrentPoint")?;
            let event = slice_out(event_handling_needed, 1, "eventHandlingNeeded")?;
            let terminate = slice_out(terminate_simulation, 1, "terminateSimulation")?;
            let early = slice_out(early_return, 1, "earlyReturn")?;
            let last = slice_out(last_successful_time, 1, "lastSuccessfulTime")?;
            let result = inst.do_step(current_communication_point, communication_step_size);
            // Where the step failed the time is where it was: the last successful time.
            event[0] = c_bool3(false);
            terminate[0] = c_bool3(false);
            early[0] = c_bool3(false);
            last[0] = inst.time();
            ok(result)
        })
    }
}

/// fmi3UpdateDiscreteStates: FMI 2.0's fmi2NewDiscreteStates with its fields as out pointers.
///
/// # Safety
/// As for `instance`; each out pointer valid for one value.
#[allow(clippy::too_many_arguments)]
pub unsafe fn update_discrete_states<M: FmuModel>(
    c: fmi3Instance,
    discrete_states_need_update: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_event_time_defined: *mut fmi3Boolean,
    next_event_time: *mut fmi3Float64,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            Standard::Fmi3,
            c,
            Func::NewDiscreteStates,
            String::new,
            |inst| {
                let need = slice_out(discrete_states_need_update, 1, "discreteStatesNeedUpdate")?;
                let terminate = slice_out(terminate_simulation, 1, "terminateSimulation")?;
                let nominals = slice_out(nominals_changed, 1, "nominalsOfContinuousStatesChanged")?;
                let values = slice_out(values_changed, 1, "valuesOfContinuousStatesChanged")?;
                let defined = slice_out(next_event_time_defined, 1, "nextEventTimeDefined")?;
                let time = slice_out(next_event_time, 1, "nextEventTime")?;
                let e = inst.new_discrete_states()?;
                need[0] = c_bool3(e.new_discrete_states_needed);
                terminate[0] = c_bool3(e.terminate_simulation);
                nominals[0] = c_bool3(e.nominals_changed);
                values[0] = c_bool3(e.values_changed);
                defined[0] = c_bool3(e.next_event_time.is_some());
                time[0] = e.next_event_time.unwrap_or(0.0);
                Ok(Status::Ok)
            },
        )
    }
}

/// fmi3CompletedIntegratorStep.
///
/// # Safety
/// As for `instance`; both out pointers valid for one value.
pub unsafe fn completed_integrator_step<M: FmuModel>(
    c: fmi3Instance,
    no_set_prior: fmi3Boolean,
    enter_event_mode: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(
            Standard::Fmi3,
            c,
            Func::CompletedIntegratorStep,
            || format!("noSetFMUStatePriorToCurrentPoint={no_set_prior}"),
            |inst| {
                bool3(no_set_prior, "noSetFMUStatePriorToCurrentPoint")?;
                let event = slice_out(enter_event_mode, 1, "enterEventMode")?;
                let terminate = slice_out(terminate_simulation, 1, "terminateSimulation")?;
                let (e, t) = inst.completed_integrator_step()?;
                event[0] = c_bool3(e);
                terminate[0] = c_bool3(t);
                Ok(Status::Ok)
            },
        )
    }
}

/// fmi3GetNumberOfContinuousStates and fmi3GetNumberOfEventIndicators.
///
/// # Safety
/// As for `instance`; `n` valid for one `size_t`.
pub unsafe fn get_number_of<M: FmuModel>(c: fmi3Instance, func: Func, n: *mut usize) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call_in::<M>(Standard::Fmi3, c, func, String::new, |inst| {
            let out = slice_out(n, 1, "n")?;
            out[0] = match func {
                Func::GetNumberOfEventIndicators => M::info().capabilities.event_indicators,
                _ => inst.number_of_states(),
            };
            Ok(Status::Ok)
        })
    }
}

/// fmi3EnterStepMode, fmi3ExitConfigurationMode, fmi3ActivateModelPartition and the other
/// functions that no state of this FMU allows: refused by the state machine with the state named.
///
/// # Safety
/// As for `instance`.
pub unsafe fn never_allowed<M: FmuModel>(c: fmi3Instance, func: Func) -> Status {
    // SAFETY: forwarded contract. The body is reached only if the table allows the call.
    unsafe { call_in::<M>(Standard::Fmi3, c, func, String::new, |_| Ok(Status::Ok)) }
}

/// The FMI 3.0 modelDescription.xml for the packager, or `error: ...`.
pub fn model_description_text<M: FmuModel>() -> *const c_char {
    super::description_or_error::<M>(|d| d.xml3.as_ptr())
}

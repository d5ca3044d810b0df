//! FMI 3.0 at the C ABI, written from the standard's headers (fmi3FunctionTypes.h): the types, the
//! table of a binary's functions and the log message callback (not variadic in FMI 3.0: the FMU
//! formats the message itself).

#![allow(non_camel_case_types)] // The standard's C type names.

use crate::log::{LogLine, LogStore, Status};
use std::ffi::{c_char, c_int, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// fmi3Status.
pub type fmi3Status = c_int;
/// fmi3Instance.
pub type fmi3Instance = *mut c_void;
/// fmi3FMUState.
pub type fmi3FMUState = *mut c_void;
/// fmi3ValueReference.
pub type fmi3ValueReference = u32;
/// fmi3Boolean (C's bool: one byte).
pub type fmi3Boolean = bool;
/// fmi3IntervalQualifier (a C enum: 0 not yet known, 1 unchanged, 2 changed).
pub type fmi3IntervalQualifier = c_int;
/// fmi3LogMessageCallback.
pub type fmi3LogMessageCallback =
    unsafe extern "C" fn(*mut c_void, fmi3Status, *const c_char, *const c_char);

type Vrs = *const fmi3ValueReference;

/// fmi3ClockUpdateCallback: a Scheduled Execution FMU tells the host that an output clock ticked
/// or a countdown clock's interval is known.
pub type fmi3ClockUpdateCallback = unsafe extern "C" fn(*mut c_void);
/// fmi3LockPreemptionCallback and fmi3UnlockPreemptionCallback.
pub type fmi3PreemptionCallback = unsafe extern "C" fn();

/// The clock update callback every Scheduled Execution instance gets: it marks the
/// [`LogStore`] that `instanceEnvironment` points to (NULL: nothing to mark).
///
/// # Safety
/// Called by an FMU: `env` is NULL or the LogStore of a live instance.
pub unsafe extern "C" fn clock_update(env: *mut c_void) {
    // SAFETY: NULL or the LogStore the instance boxed and keeps alive (this function's contract).
    if let Some(store) = unsafe { env.cast::<LogStore>().as_ref() } {
        store.clock_update();
    }
}

/// The preemption lock callbacks: this host activates one model partition at a time on one
/// thread, so no partition preempts another and there is nothing to lock.
pub extern "C" fn no_preemption() {}

crate::table::function_table! {
    Api, "FMI 3.0";
    common {
        fmi3GetVersion: fn() -> *const c_char;
        fmi3SetDebugLogging: fn(fmi3Instance, fmi3Boolean, usize, *const *const c_char) -> fmi3Status;
        fmi3FreeInstance: fn(fmi3Instance);
        fmi3EnterInitializationMode: fn(fmi3Instance, fmi3Boolean, f64, f64, fmi3Boolean, f64) -> fmi3Status;
        fmi3ExitInitializationMode: fn(fmi3Instance) -> fmi3Status;
        fmi3EnterEventMode: fn(fmi3Instance) -> fmi3Status;
        fmi3Terminate: fn(fmi3Instance) -> fmi3Status;
        fmi3Reset: fn(fmi3Instance) -> fmi3Status;
        fmi3GetFloat64: fn(fmi3Instance, Vrs, usize, *mut f64, usize) -> fmi3Status;
        fmi3GetInt32: fn(fmi3Instance, Vrs, usize, *mut i32, usize) -> fmi3Status;
        fmi3GetInt64: fn(fmi3Instance, Vrs, usize, *mut i64, usize) -> fmi3Status;
        fmi3GetBoolean: fn(fmi3Instance, Vrs, usize, *mut fmi3Boolean, usize) -> fmi3Status;
        fmi3GetString: fn(fmi3Instance, Vrs, usize, *mut *const c_char, usize) -> fmi3Status;
        fmi3SetFloat64: fn(fmi3Instance, Vrs, usize, *const f64, usize) -> fmi3Status;
        fmi3SetInt32: fn(fmi3Instance, Vrs, usize, *const i32, usize) -> fmi3Status;
        fmi3SetInt64: fn(fmi3Instance, Vrs, usize, *const i64, usize) -> fmi3Status;
        fmi3SetBoolean: fn(fmi3Instance, Vrs, usize, *const fmi3Boolean, usize) -> fmi3Status;
        fmi3SetString: fn(fmi3Instance, Vrs, usize, *const *const c_char, usize) -> fmi3Status;
        fmi3UpdateDiscreteStates: fn(fmi3Instance, *mut fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut f64) -> fmi3Status;
    }
    optional {
        fmi3GetFloat32: fn(fmi3Instance, Vrs, usize, *mut f32, usize) -> fmi3Status;
        fmi3GetInt8: fn(fmi3Instance, Vrs, usize, *mut i8, usize) -> fmi3Status;
        fmi3GetUInt8: fn(fmi3Instance, Vrs, usize, *mut u8, usize) -> fmi3Status;
        fmi3GetInt16: fn(fmi3Instance, Vrs, usize, *mut i16, usize) -> fmi3Status;
        fmi3GetUInt16: fn(fmi3Instance, Vrs, usize, *mut u16, usize) -> fmi3Status;
        fmi3GetUInt32: fn(fmi3Instance, Vrs, usize, *mut u32, usize) -> fmi3Status;
        fmi3GetUInt64: fn(fmi3Instance, Vrs, usize, *mut u64, usize) -> fmi3Status;
        fmi3SetFloat32: fn(fmi3Instance, Vrs, usize, *const f32, usize) -> fmi3Status;
        fmi3SetInt8: fn(fmi3Instance, Vrs, usize, *const i8, usize) -> fmi3Status;
        fmi3SetUInt8: fn(fmi3Instance, Vrs, usize, *const u8, usize) -> fmi3Status;
        fmi3SetInt16: fn(fmi3Instance, Vrs, usize, *const i16, usize) -> fmi3Status;
        fmi3SetUInt16: fn(fmi3Instance, Vrs, usize, *const u16, usize) -> fmi3Status;
        fmi3SetUInt32: fn(fmi3Instance, Vrs, usize, *const u32, usize) -> fmi3Status;
        fmi3SetUInt64: fn(fmi3Instance, Vrs, usize, *const u64, usize) -> fmi3Status;
        fmi3GetBinary: fn(fmi3Instance, Vrs, usize, *mut usize, *mut *const u8, usize) -> fmi3Status;
        fmi3SetBinary: fn(fmi3Instance, Vrs, usize, *const usize, *const *const u8, usize) -> fmi3Status;
        fmi3GetFMUState: fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status;
        fmi3SetFMUState: fn(fmi3Instance, fmi3FMUState) -> fmi3Status;
        fmi3FreeFMUState: fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status;
        fmi3SerializedFMUStateSize: fn(fmi3Instance, fmi3FMUState, *mut usize) -> fmi3Status;
        fmi3SerializeFMUState: fn(fmi3Instance, fmi3FMUState, *mut u8, usize) -> fmi3Status;
        fmi3DeserializeFMUState: fn(fmi3Instance, *const u8, usize, *mut fmi3FMUState) -> fmi3Status;
        fmi3GetDirectionalDerivative: fn(fmi3Instance, Vrs, usize, Vrs, usize, *const f64, usize, *mut f64, usize) -> fmi3Status;
        fmi3GetClock: fn(fmi3Instance, Vrs, usize, *mut fmi3Boolean) -> fmi3Status;
        fmi3SetClock: fn(fmi3Instance, Vrs, usize, *const fmi3Boolean) -> fmi3Status;
        fmi3GetIntervalDecimal: fn(fmi3Instance, Vrs, usize, *mut f64, *mut fmi3IntervalQualifier) -> fmi3Status;
        fmi3GetIntervalFraction: fn(fmi3Instance, Vrs, usize, *mut u64, *mut u64, *mut fmi3IntervalQualifier) -> fmi3Status;
        fmi3GetShiftDecimal: fn(fmi3Instance, Vrs, usize, *mut f64) -> fmi3Status;
        fmi3GetShiftFraction: fn(fmi3Instance, Vrs, usize, *mut u64, *mut u64) -> fmi3Status;
        fmi3SetIntervalDecimal: fn(fmi3Instance, Vrs, usize, *const f64) -> fmi3Status;
        fmi3SetIntervalFraction: fn(fmi3Instance, Vrs, usize, *const u64, *const u64) -> fmi3Status;
        fmi3SetShiftDecimal: fn(fmi3Instance, Vrs, usize, *const f64) -> fmi3Status;
        fmi3SetShiftFraction: fn(fmi3Instance, Vrs, usize, *const u64, *const u64) -> fmi3Status;
        fmi3EnterConfigurationMode: fn(fmi3Instance) -> fmi3Status;
        fmi3ExitConfigurationMode: fn(fmi3Instance) -> fmi3Status;
    }
    cs {
        fmi3InstantiateCoSimulation: fn(*const c_char, *const c_char, *const c_char, fmi3Boolean, fmi3Boolean, fmi3Boolean, fmi3Boolean, Vrs, usize, *mut c_void, Option<fmi3LogMessageCallback>, *const c_void) -> fmi3Instance;
        fmi3EnterStepMode: fn(fmi3Instance) -> fmi3Status;
        fmi3DoStep: fn(fmi3Instance, f64, f64, fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut f64) -> fmi3Status;
    }
    se {
        fmi3InstantiateScheduledExecution: fn(*const c_char, *const c_char, *const c_char, fmi3Boolean, fmi3Boolean, *mut c_void, Option<fmi3LogMessageCallback>, Option<fmi3ClockUpdateCallback>, Option<fmi3PreemptionCallback>, Option<fmi3PreemptionCallback>) -> fmi3Instance;
        fmi3ActivateModelPartition: fn(fmi3Instance, fmi3ValueReference, f64) -> fmi3Status;
    }
    me {
        fmi3InstantiateModelExchange: fn(*const c_char, *const c_char, *const c_char, fmi3Boolean, fmi3Boolean, *mut c_void, Option<fmi3LogMessageCallback>) -> fmi3Instance;
        fmi3EnterContinuousTimeMode: fn(fmi3Instance) -> fmi3Status;
        fmi3CompletedIntegratorStep: fn(fmi3Instance, fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean) -> fmi3Status;
        fmi3SetTime: fn(fmi3Instance, f64) -> fmi3Status;
        fmi3SetContinuousStates: fn(fmi3Instance, *const f64, usize) -> fmi3Status;
        fmi3GetContinuousStateDerivatives: fn(fmi3Instance, *mut f64, usize) -> fmi3Status;
        fmi3GetEventIndicators: fn(fmi3Instance, *mut f64, usize) -> fmi3Status;
        fmi3GetContinuousStates: fn(fmi3Instance, *mut f64, usize) -> fmi3Status;
        fmi3GetNominalsOfContinuousStates: fn(fmi3Instance, *mut f64, usize) -> fmi3Status;
        fmi3GetNumberOfEventIndicators: fn(fmi3Instance, *mut usize) -> fmi3Status;
        fmi3GetNumberOfContinuousStates: fn(fmi3Instance, *mut usize) -> fmi3Status;
    }
}

/// The log message callback every instance gets: it stores the message in the [`LogStore`] that
/// `instanceEnvironment` points to (NULL: the message is dropped).
///
/// # Safety
/// Called by an FMU: `env` is NULL or the LogStore of a live instance, the strings are NULL or
/// NUL-terminated.
pub unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: fmi3Status,
    category: *const c_char,
    message: *const c_char,
) {
    // Nothing may unwind into the FMU.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: NULL or the LogStore the instance boxed and keeps alive (this function's contract).
        let Some(store) = (unsafe { env.cast::<LogStore>().as_ref() }) else {
            return;
        };
        store.receive(LogLine {
            status: Status::from_raw(status, true),
            // SAFETY: NULL or NUL-terminated, by this function's contract.
            category: unsafe { crate::fmi2::abi::text(category) }.unwrap_or_default(),
            // SAFETY: as above.
            message: unsafe { crate::fmi2::abi::text(message) }
                .unwrap_or_else(|| "(NULL message)".into()),
        });
    }));
}

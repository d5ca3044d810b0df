//! [`export_fmu!`]: the `#[no_mangle]` FMI 2.0 and FMI 3.0 Model Exchange and Co-Simulation
//! symbols of one model, each a one-line call into [`crate::abi`] (and [`crate::abi::fmi3`]),
//! where the checks and the panic boundary live.

/// Exports every FMI 2.0 and FMI 3.0 Model Exchange and Co-Simulation entry point for the model
/// type given, plus `fmu_export_model_description`, `fmu_export_model_description3` and
/// `fmu_export_documentation`, which the packager reads. The function names of the two standards
/// differ (fmi2*, fmi3*), so one binary serves both archives.
/// Use it once, at the root of the model's `cdylib` crate.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        #[doc(hidden)]
        pub type __FmuExportModel = $model;

        /// The FMI 2.0 entry points of this FMU.
        // Each function is the FMI 2.0 function of its name (or an fmu_export_* text for the packager).
        #[allow(
            non_snake_case,
            missing_docs,
            clippy::missing_safety_doc,
            clippy::not_unsafe_ptr_arg_deref
        )]
        pub mod fmi2_entry_points {
            use super::__FmuExportModel as M;
            use std::ffi::{c_char, c_int};
            use $crate::abi::*;
            use $crate::state_machine::{Func, Standard};

            // Each function forwards the host's arguments unchanged to its checked implementation in
            // fmu_export::abi, whose contract is the FMI 2.0 calling convention the host keeps.

            /// Frees what the binary built once (descriptions, tables) when the host unloads it.
            #[cfg(target_os = "linux")]
            #[used]
            #[link_section = ".fini_array"]
            static FREE_ON_UNLOAD: extern "C" fn() = unload;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                get_types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                get_version()
            }
            #[no_mangle]
            pub extern "C" fn fmu_export_model_description() -> *const c_char {
                model_description_text::<M>()
            }
            #[no_mangle]
            pub extern "C" fn fmu_export_documentation() -> *const c_char {
                documentation_text::<M>()
            }
            #[no_mangle]
            pub extern "C" fn fmi2Instantiate(
                name: fmi2String,
                fmu_type: c_int,
                guid: fmi2String,
                resources: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                // SAFETY: host arguments forwarded; see fmu_export::abi::instantiate.
                unsafe {
                    instantiate::<M>(
                        name, fmu_type, guid, resources, functions, visible, logging_on,
                    )
                }
            }
            #[no_mangle]
            pub extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                // SAFETY: host arguments forwarded.
                unsafe { free_instance::<M>(c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                categories: *const fmi2String,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { set_debug_logging::<M>(Standard::Fmi2, c, on, n, categories) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tolerance_defined: fmi2Boolean,
                tolerance: fmi2Real,
                start: fmi2Real,
                stop_defined: fmi2Boolean,
                stop: fmi2Real,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe {
                    setup_experiment::<M>(
                        c,
                        tolerance_defined,
                        tolerance,
                        start,
                        stop_defined,
                        stop,
                    )
                }
            }
            #[no_mangle]
            pub extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { enter_initialization_mode::<M>(Standard::Fmi2, c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { exit_initialization_mode::<M>(Standard::Fmi2, c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { terminate::<M>(Standard::Fmi2, c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { reset::<M>(Standard::Fmi2, c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_real::<M>(Standard::Fmi2, c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_integer::<M>(Standard::Fmi2, c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_boolean::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_string::<M>(Standard::Fmi2, c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Real,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { set_real::<M>(Standard::Fmi2, c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Integer,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { set_integer::<M>(Standard::Fmi2, c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { set_boolean::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { set_string::<M>(Standard::Fmi2, c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_fmu_state::<M>(Standard::Fmi2, c, s) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { set_fmu_state::<M>(Standard::Fmi2, c, s) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { free_fmu_state::<M>(Standard::Fmi2, c, s) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { serialized_fmu_state_size::<M>(Standard::Fmi2, c, s, size) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                bytes: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { serialize_fmu_state::<M>(Standard::Fmi2, c, s, bytes, size) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                bytes: *const fmi2Byte,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { deserialize_fmu_state::<M>(Standard::Fmi2, c, bytes, size, s) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                unknown: *const fmi2ValueReference,
                n_unknown: usize,
                known: *const fmi2ValueReference,
                n_known: usize,
                dv_known: *const fmi2Real,
                dv_unknown: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe {
                    get_directional_derivative::<M>(Standard::Fmi2, c, unknown, n_unknown, known, n_known, dv_known, dv_unknown,
                    )
                }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                order: *const fmi2Integer,
                value: *const fmi2Real,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { set_real_input_derivatives::<M>(c, vr, n, order, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                order: *const fmi2Integer,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_real_output_derivatives::<M>(Standard::Fmi2, c, vr, n, order, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { enter_event_mode::<M>(Standard::Fmi2, c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2NewDiscreteStates(
                c: fmi2Component,
                info: *mut fmi2EventInfo,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { new_discrete_states::<M>(c, info) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { enter_continuous_time_mode::<M>(Standard::Fmi2, c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                no_prior: fmi2Boolean,
                enter_event_mode: *mut fmi2Boolean,
                terminate: *mut fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { completed_integrator_step::<M>(c, no_prior, enter_event_mode, terminate) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { set_time::<M>(Standard::Fmi2, c, time) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetContinuousStates(
                c: fmi2Component,
                x: *const fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { set_continuous_states::<M>(Standard::Fmi2, c, x, nx) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetDerivatives(
                c: fmi2Component,
                dx: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_derivatives::<M>(Standard::Fmi2, c, dx, nx) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                z: *mut fmi2Real,
                ni: usize,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_event_indicators::<M>(Standard::Fmi2, c, z, ni) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_continuous_states::<M>(Standard::Fmi2, c, x, nx) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x_nominal: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_nominals_of_continuous_states::<M>(Standard::Fmi2, c, x_nominal, nx) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                no_prior: fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { do_step::<M>(c, t, h, no_prior) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe {
                    unsupported::<M>(
                        c,
                        Func::CancelStep,
                        "no step is in progress: steps are synchronous",
                    )
                }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                kind: c_int,
                _value: *mut c_int,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { no_status::<M>(c, Func::GetStatus, kind) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                kind: c_int,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_real_status::<M>(c, kind, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                kind: c_int,
                _value: *mut fmi2Integer,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { no_status::<M>(c, Func::GetIntegerStatus, kind) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                kind: c_int,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_boolean_status::<M>(c, kind, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                kind: c_int,
                _value: *mut fmi2String,
            ) -> fmi2Status {
                // SAFETY: host arguments forwarded.
                unsafe { no_status::<M>(c, Func::GetStringStatus, kind) }
            }
        }

        /// The FMI 3.0 entry points of this FMU (the same binary serves both standards).
        // Each function is the FMI 3.0 function of its name.
        #[allow(
            non_snake_case,
            missing_docs,
            clippy::missing_safety_doc,
            clippy::not_unsafe_ptr_arg_deref,
            clippy::too_many_arguments
        )]
        pub mod fmi3_entry_points {
            use super::__FmuExportModel as M;
            use std::ffi::{c_char, c_void};
            use $crate::abi::fmi3::*;
            use $crate::abi::{self as fmi2};
            use $crate::state_machine::{Func, Standard};

            // Each function forwards the host's arguments unchanged to its checked implementation
            // in fmu_export::abi::fmi3 (or the FMI 2.0 one both standards share), whose contract is
            // the FMI 3.0 calling convention the host keeps.

            $crate::__fmi3_no_variables_of_type!(
                M;
                fmi3GetFloat32 GetFloat32, fmi3GetInt8 GetInt8, fmi3GetUInt8 GetUInt8,
                fmi3GetInt16 GetInt16, fmi3GetUInt16 GetUInt16, fmi3GetUInt32 GetUInt32,
                fmi3GetUInt64 GetUInt64, fmi3SetFloat32 SetFloat32,
                fmi3SetInt8 SetInt8, fmi3SetUInt8 SetUInt8, fmi3SetInt16 SetInt16,
                fmi3SetUInt16 SetUInt16, fmi3SetUInt32 SetUInt32, fmi3SetUInt64 SetUInt64,
            );

            #[no_mangle]
            pub extern "C" fn fmi3GetInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *mut i64,
                n_values: usize,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_int64::<M>(c, vr, nvr, values, n_values) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3SetInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                values: *const i64,
                n_values: usize,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe { set_int64::<M>(c, vr, nvr, values, n_values) }
            }

            $crate::__fmi3_not_provided_here!(
                M;
                fmi3GetClock GetClock(vr: *const u32, n: usize, v: *mut c_void),
                fmi3SetClock SetClock(vr: *const u32, n: usize, v: *const c_void),
                fmi3GetIntervalDecimal GetIntervalDecimal(vr: *const u32, n: usize, a: *mut c_void, b: *mut c_void),
                fmi3GetIntervalFraction GetIntervalFraction(vr: *const u32, n: usize, a: *mut c_void, b: *mut c_void, q: *mut c_void),
                fmi3GetShiftDecimal GetShiftDecimal(vr: *const u32, n: usize, a: *mut c_void),
                fmi3GetShiftFraction GetShiftFraction(vr: *const u32, n: usize, a: *mut c_void, b: *mut c_void),
                fmi3SetIntervalDecimal SetIntervalDecimal(vr: *const u32, n: usize, a: *const c_void),
                fmi3SetIntervalFraction SetIntervalFraction(vr: *const u32, n: usize, a: *const c_void, b: *const c_void),
                fmi3SetShiftDecimal SetShiftDecimal(vr: *const u32, n: usize, a: *const c_void),
                fmi3SetShiftFraction SetShiftFraction(vr: *const u32, n: usize, a: *const c_void, b: *const c_void),
                fmi3EvaluateDiscreteStates EvaluateDiscreteStates(),
                fmi3EnterConfigurationMode EnterConfigurationMode(),
                fmi3GetNumberOfVariableDependencies GetNumberOfVariableDependencies(vr: u32, n: *mut usize),
                fmi3GetVariableDependencies GetVariableDependencies(vr: u32, a: *mut usize, b: *mut u32, d: *mut usize, k: *mut c_void, n: usize),
            );

            $crate::__fmi3_never_in_any_state!(
                M;
                fmi3ExitConfigurationMode ExitConfigurationMode(),
                fmi3EnterStepMode EnterStepMode(),
                fmi3ActivateModelPartition ActivateModelPartition(clock: u32, t: f64),
            );

            #[no_mangle]
            pub extern "C" fn fmi3GetBinary(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _sizes: *mut usize,
                _values: *mut c_void,
                n_values: usize,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded; the arrays are never touched.
                unsafe { no_variables::<M>(c, Func::GetBinary, vr, nvr, n_values) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3SetBinary(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _sizes: *const usize,
                _values: *const c_void,
                n_values: usize,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded; the arrays are never touched.
                unsafe { no_variables::<M>(c, Func::SetBinary, vr, nvr, n_values) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                get_version()
            }
            #[no_mangle]
            pub extern "C" fn fmu_export_model_description3() -> *const c_char {
                model_description_text::<M>()
            }
            #[no_mangle]
            pub extern "C" fn fmi3SetDebugLogging(
                c: fmi3Instance,
                on: fmi3Boolean,
                n: usize,
                categories: *const fmi3String,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe { set_debug_logging::<M>(c, on, n, categories) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3InstantiateModelExchange(
                name: fmi3String,
                token: fmi3String,
                resources: fmi3String,
                visible: fmi3Boolean,
                logging_on: fmi3Boolean,
                environment: fmi3InstanceEnvironment,
                log: Option<fmi3LogMessageCallback>,
            ) -> fmi3Instance {
                // SAFETY: host arguments forwarded.
                unsafe {
                    instantiate_model_exchange::<M>(
                        name, token, resources, visible, logging_on, environment, log,
                    )
                }
            }
            #[no_mangle]
            pub extern "C" fn fmi3InstantiateCoSimulation(
                name: fmi3String,
                token: fmi3String,
                resources: fmi3String,
                visible: fmi3Boolean,
                logging_on: fmi3Boolean,
                event_mode_used: fmi3Boolean,
                early_return_allowed: fmi3Boolean,
                required: *const fmi3ValueReference,
                n_required: usize,
                environment: fmi3InstanceEnvironment,
                log: Option<fmi3LogMessageCallback>,
                intermediate_update: *const c_void,
            ) -> fmi3Instance {
                // SAFETY: host arguments forwarded.
                unsafe {
                    instantiate_co_simulation::<M>(
                        name,
                        token,
                        resources,
                        visible,
                        logging_on,
                        event_mode_used,
                        early_return_allowed,
                        required,
                        n_required,
                        environment,
                        log,
                        intermediate_update,
                    )
                }
            }
            #[no_mangle]
            pub extern "C" fn fmi3InstantiateScheduledExecution(
                _name: fmi3String,
                _token: fmi3String,
                _resources: fmi3String,
                _visible: fmi3Boolean,
                _logging_on: fmi3Boolean,
                environment: fmi3InstanceEnvironment,
                log: Option<fmi3LogMessageCallback>,
                _clock_update: *const c_void,
                _lock: *const c_void,
                _unlock: *const c_void,
            ) -> fmi3Instance {
                // SAFETY: host arguments forwarded.
                unsafe { instantiate_scheduled_execution(environment, log) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
                // SAFETY: host arguments forwarded.
                unsafe { fmi2::free_instance::<M>(c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3EnterInitializationMode(
                c: fmi3Instance,
                tolerance_defined: fmi3Boolean,
                tolerance: fmi3Float64,
                start: fmi3Float64,
                stop_defined: fmi3Boolean,
                stop: fmi3Float64,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe {
                    enter_initialization_mode::<M>(
                        c,
                        tolerance_defined,
                        tolerance,
                        start,
                        stop_defined,
                        stop,
                    )
                }
            }

            $crate::__fmi3_as_in_fmi2!(
                M;
                fmi3ExitInitializationMode exit_initialization_mode,
                fmi3EnterEventMode enter_event_mode,
                fmi3Terminate terminate,
                fmi3Reset reset,
                fmi3EnterContinuousTimeMode enter_continuous_time_mode,
            );

            $crate::__fmi3_values!(
                M;
                fmi3GetFloat64 get_float64 mut fmi3Float64,
                fmi3GetInt32 get_int32 mut fmi3Int32,
                fmi3GetBoolean get_boolean mut fmi3Boolean,
                fmi3GetString get_string mut fmi3String,
                fmi3SetFloat64 set_float64 const fmi3Float64,
                fmi3SetInt32 set_int32 const fmi3Int32,
                fmi3SetBoolean set_boolean const fmi3Boolean,
                fmi3SetString set_string const fmi3String,
            );

            #[no_mangle]
            pub extern "C" fn fmi3GetFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe { fmi2::get_fmu_state::<M>(Standard::Fmi3, c, s) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3SetFMUState(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe { fmi2::set_fmu_state::<M>(Standard::Fmi3, c, s) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3FreeFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe { fmi2::free_fmu_state::<M>(Standard::Fmi3, c, s) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3SerializedFMUStateSize(
                c: fmi3Instance,
                s: fmi3FMUState,
                size: *mut usize,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe { fmi2::serialized_fmu_state_size::<M>(Standard::Fmi3, c, s, size) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3SerializeFMUState(
                c: fmi3Instance,
                s: fmi3FMUState,
                bytes: *mut fmi3Byte,
                size: usize,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe { fmi2::serialize_fmu_state::<M>(Standard::Fmi3, c, s, bytes.cast(), size) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3DeserializeFMUState(
                c: fmi3Instance,
                bytes: *const fmi3Byte,
                size: usize,
                s: *mut fmi3FMUState,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe { fmi2::deserialize_fmu_state::<M>(Standard::Fmi3, c, bytes.cast(), size, s) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetDirectionalDerivative(
                c: fmi3Instance,
                unknowns: *const fmi3ValueReference,
                n_unknowns: usize,
                knowns: *const fmi3ValueReference,
                n_knowns: usize,
                seed: *const fmi3Float64,
                n_seed: usize,
                sensitivity: *mut fmi3Float64,
                n_sensitivity: usize,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe {
                    get_directional_derivative::<M>(
                        c, unknowns, n_unknowns, knowns, n_knowns, seed, n_seed, sensitivity,
                        n_sensitivity,
                    )
                }
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetAdjointDerivative(
                c: fmi3Instance,
                unknowns: *const fmi3ValueReference,
                n_unknowns: usize,
                knowns: *const fmi3ValueReference,
                n_knowns: usize,
                seed: *const fmi3Float64,
                n_seed: usize,
                sensitivity: *mut fmi3Float64,
                n_sensitivity: usize,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe {
                    get_adjoint_derivative::<M>(
                        c, unknowns, n_unknowns, knowns, n_knowns, seed, n_seed, sensitivity,
                        n_sensitivity,
                    )
                }
            }
            #[no_mangle]
            pub extern "C" fn fmi3UpdateDiscreteStates(
                c: fmi3Instance,
                need_update: *mut fmi3Boolean,
                terminate: *mut fmi3Boolean,
                nominals_changed: *mut fmi3Boolean,
                values_changed: *mut fmi3Boolean,
                next_defined: *mut fmi3Boolean,
                next: *mut fmi3Float64,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe {
                    update_discrete_states::<M>(
                        c,
                        need_update,
                        terminate,
                        nominals_changed,
                        values_changed,
                        next_defined,
                        next,
                    )
                }
            }
            #[no_mangle]
            pub extern "C" fn fmi3CompletedIntegratorStep(
                c: fmi3Instance,
                no_prior: fmi3Boolean,
                enter_event_mode: *mut fmi3Boolean,
                terminate: *mut fmi3Boolean,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe { completed_integrator_step::<M>(c, no_prior, enter_event_mode, terminate) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3SetTime(c: fmi3Instance, time: fmi3Float64) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe { fmi2::set_time::<M>(Standard::Fmi3, c, time) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3SetContinuousStates(
                c: fmi3Instance,
                x: *const fmi3Float64,
                nx: usize,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe { fmi2::set_continuous_states::<M>(Standard::Fmi3, c, x, nx) }
            }

            $crate::__fmi3_arrays!(
                M;
                fmi3GetContinuousStateDerivatives get_derivatives,
                fmi3GetEventIndicators get_event_indicators,
                fmi3GetContinuousStates get_continuous_states,
                fmi3GetNominalsOfContinuousStates get_nominals_of_continuous_states,
            );
            #[no_mangle]
            pub extern "C" fn fmi3GetNumberOfEventIndicators(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_number_of::<M>(c, Func::GetNumberOfEventIndicators, n) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetNumberOfContinuousStates(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_number_of::<M>(c, Func::GetNumberOfContinuousStates, n) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetOutputDerivatives(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                order: *const fmi3Int32,
                values: *mut fmi3Float64,
                n_values: usize,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe { get_output_derivatives::<M>(c, vr, nvr, order, values, n_values) }
            }
            #[no_mangle]
            pub extern "C" fn fmi3DoStep(
                c: fmi3Instance,
                t: fmi3Float64,
                h: fmi3Float64,
                no_prior: fmi3Boolean,
                event_handling_needed: *mut fmi3Boolean,
                terminate: *mut fmi3Boolean,
                early_return: *mut fmi3Boolean,
                last_successful_time: *mut fmi3Float64,
            ) -> fmi3Status {
                // SAFETY: host arguments forwarded.
                unsafe {
                    do_step::<M>(
                        c,
                        t,
                        h,
                        no_prior,
                        event_handling_needed,
                        terminate,
                        early_return,
                        last_successful_time,
                    )
                }
            }
        }
    };
}

/// The getters and setters of the types this FMU has no variables of.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_no_variables_of_type {
    ($m:ty; $($name:ident $func:ident,)*) => {$(
        #[no_mangle]
        pub extern "C" fn $name(
            c: $crate::abi::fmi3::fmi3Instance,
            vr: *const $crate::abi::fmi3::fmi3ValueReference,
            nvr: usize,
            _values: *mut ::std::ffi::c_void,
            n_values: usize,
        ) -> $crate::abi::fmi3::fmi3Status {
            // SAFETY: host arguments forwarded; `values` is never touched.
            unsafe { $crate::abi::fmi3::no_variables::<$m>(c, $crate::state_machine::Func::$func, vr, nvr, n_values) }
        }
    )*};
}

/// Functions of features this FMU does not provide: fmi3Error and the reason.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_not_provided_here {
    ($m:ty; $($name:ident $func:ident ($($arg:ident: $t:ty),*),)*) => {$(
        #[no_mangle]
        pub extern "C" fn $name(c: $crate::abi::fmi3::fmi3Instance, $(_: $t),*) -> $crate::abi::fmi3::fmi3Status {
            // SAFETY: host arguments forwarded; the others are never touched.
            unsafe { $crate::abi::fmi3::not_provided::<$m>(c, $crate::state_machine::Func::$func) }
        }
    )*};
}

/// Functions no state of this FMU allows: refused with the state named.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_never_in_any_state {
    ($m:ty; $($name:ident $func:ident ($($arg:ident: $t:ty),*),)*) => {$(
        #[no_mangle]
        pub extern "C" fn $name(c: $crate::abi::fmi3::fmi3Instance, $(_: $t),*) -> $crate::abi::fmi3::fmi3Status {
            // SAFETY: host arguments forwarded; the others are never touched.
            unsafe { $crate::abi::fmi3::never_allowed::<$m>(c, $crate::state_machine::Func::$func) }
        }
    )*};
}

/// The functions with the FMI 2.0 signature (but the FMI 3.0 names and rules).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_as_in_fmi2 {
    ($m:ty; $($name:ident $inner:ident,)*) => {$(
        #[no_mangle]
        pub extern "C" fn $name(c: $crate::abi::fmi3::fmi3Instance) -> $crate::abi::fmi3::fmi3Status {
            // SAFETY: host arguments forwarded.
            unsafe { $crate::abi::$inner::<$m>($crate::state_machine::Standard::Fmi3, c) }
        }
    )*};
}

/// The getters and setters of the types this FMU has.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_values {
    ($m:ty; $($name:ident $inner:ident $mutability:ident $t:ty,)*) => {$(
        #[no_mangle]
        pub extern "C" fn $name(
            c: $crate::abi::fmi3::fmi3Instance,
            vr: *const $crate::abi::fmi3::fmi3ValueReference,
            nvr: usize,
            values: *$mutability $t,
            n_values: usize,
        ) -> $crate::abi::fmi3::fmi3Status {
            // SAFETY: host arguments forwarded.
            unsafe { $crate::abi::fmi3::$inner::<$m>(c, vr, nvr, values, n_values) }
        }
    )*};
}

/// The Model Exchange arrays, as in FMI 2.0.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_arrays {
    ($m:ty; $($name:ident $inner:ident,)*) => {$(
        #[no_mangle]
        pub extern "C" fn $name(c: $crate::abi::fmi3::fmi3Instance, v: *mut $crate::abi::fmi3::fmi3Float64, n: usize) -> $crate::abi::fmi3::fmi3Status {
            // SAFETY: host arguments forwarded.
            unsafe { $crate::abi::$inner::<$m>($crate::state_machine::Standard::Fmi3, c, v, n) }
        }
    )*};
}

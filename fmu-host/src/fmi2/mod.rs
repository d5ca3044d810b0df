//! FMI 2.0: [`Fmu`] loads an archive, [`Instance`] drives one instance of it, [`State`] is a saved
//! FMU state.

pub mod abi;

use crate::archive::{self, Unpacked};
pub use crate::instance::State;
use crate::instance::{with_raw_booleans, Core, Plain, RealArray, StateFunctions};
use crate::loaded::{Binary, Loaded};
use crate::log::{LogLine, LogStore};
use crate::variables::{lengths, split, Variables};
use crate::{c_string, Error, Interface, Options};
use abi::*;
use model_description::{ModelDescription, ScalarVariable, VariableKind};
use std::ffi::{c_char, c_int, c_void};
use std::path::Path;

/// An FMI 2.0 FMU, unpacked and loaded. The folder it was unpacked to is removed on drop.
pub struct Fmu {
    description: ModelDescription,
    loaded: Loaded<Api>,
}

fn type_index(kind: &VariableKind) -> usize {
    match kind {
        VariableKind::Real(_) => 0,
        // An enumeration is an fmi2Integer, read and set as one.
        VariableKind::Integer(_) | VariableKind::Enumeration(_) => 1,
        VariableKind::Boolean(_) => 2,
        VariableKind::String(_) => 3,
    }
}

const TYPE_NAMES: [&str; 4] = ["Real", "Integer", "Boolean", "String"];

impl Fmu {
    /// Unpacks the `.fmu` at `path`, reads its model description and loads the binary of each
    /// interface it declares for this platform.
    pub fn load(path: impl AsRef<Path>) -> Result<Fmu, Error> {
        let unpacked = Unpacked::open(path.as_ref())?;
        let (xml_path, xml) = unpacked.description()?;
        let version = archive::fmi_version(&xml);
        if !version.starts_with("2.") {
            return Err(Error::Description {
                path: xml_path,
                reason: format!(
                    "fmiVersion is {version:?}, not 2.0: load it with fmu_host::fmi3::Fmu"
                ),
            });
        }
        let description = model_description::from_xml(&xml).map_err(|e| Error::Description {
            path: xml_path.clone(),
            reason: format!("not a valid FMI 2.0 model description: {e}"),
        })?;
        let variables = Variables::new(
            &description.model_name,
            &TYPE_NAMES,
            description.model_variables.variables.iter().map(|v| {
                (
                    v.name.as_str(),
                    v.value_reference,
                    type_index(&v.kind),
                    Some(1),
                )
            }),
        );
        let loaded = Loaded::new(
            unpacked,
            [
                description
                    .co_simulation
                    .as_ref()
                    .map(|c| c.model_identifier.as_str()),
                description
                    .model_exchange
                    .as_ref()
                    .map(|m| m.model_identifier.as_str()),
                None,
            ],
            false,
            Api::load,
            variables,
            &xml_path,
        )?;
        Ok(Fmu {
            description,
            loaded,
        })
    }

    /// The parsed modelDescription.xml.
    pub fn description(&self) -> &ModelDescription {
        &self.description
    }

    /// The folder the archive was unpacked to (removed when the Fmu is dropped).
    pub fn dir(&self) -> &Path {
        self.loaded.unpacked.path()
    }

    /// The `file:` URI of the unpacked resources folder, as instances get it.
    pub fn resource_uri(&self) -> String {
        self.loaded.unpacked.resource_uri()
    }

    fn binary(&self, interface: Interface) -> Result<&Binary<Api>, Error> {
        self.loaded.binary(interface)
    }

    /// The path of the binary an interface uses.
    pub fn binary_path(&self, interface: Interface) -> Result<&Path, Error> {
        Ok(&self.binary(interface)?.path)
    }

    /// The raw function table of an interface's binary, for calls this API does not make (a
    /// conformance test calling out of order, say). Every call through it is `unsafe`: the
    /// standard's rules on pointers and states are the caller's.
    pub fn api(&self, interface: Interface) -> Result<&Api, Error> {
        Ok(&self.binary(interface)?.api)
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Result<&ScalarVariable, Error> {
        self.description
            .variable(name)
            .map(|(_, v)| v)
            .ok_or_else(|| Error::UnknownVariable {
                name: name.to_string(),
                model: self.description.model_name.clone(),
            })
    }

    /// The value reference of the variable called `name`.
    pub fn value_reference(&self, name: &str) -> Result<u32, Error> {
        self.loaded.variables.reference(name)
    }

    /// Instantiates with the default [`Options`] (no debug logging; messages kept for errors).
    pub fn instantiate(&self, name: &str, interface: Interface) -> Result<Instance<'_>, Error> {
        self.instantiate_with(name, interface, Options::default())
    }

    /// Instantiates with `options`.
    pub fn instantiate_with(
        &self,
        name: &str,
        interface: Interface,
        options: Options,
    ) -> Result<Instance<'_>, Error> {
        let binary = self.binary(interface)?;
        let log = LogStore::new(options.on_message);
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: logger(),
            allocate_memory: calloc as *const c_void,
            free_memory: free as *const c_void,
            step_finished: std::ptr::null(),
            component_environment: log.environment(),
        });
        let c_name = c_string("the instance name", name)?;
        let guid = c_string(
            "the GUID",
            options.token.as_deref().unwrap_or(&self.description.guid),
        )?;
        let uri = options.resources.unwrap_or_else(|| self.resource_uri());
        let uri = c_string("the resource URI", &uri)?;
        let kind = match interface {
            Interface::CoSimulation => FMI2_CO_SIMULATION,
            Interface::ModelExchange => FMI2_MODEL_EXCHANGE,
            Interface::ScheduledExecution => {
                return Err(Error::NoInterface {
                    model: self.description.model_name.clone(),
                    interface: interface.name(),
                })
            }
        };
        // SAFETY: every string is NUL-terminated and outlives the call; the callbacks and the log
        // they point to are boxed and live as long as the instance.
        let component = unsafe {
            (binary.api.fmi2Instantiate)(
                c_name.as_ptr(),
                kind,
                guid.as_ptr(),
                uri.as_ptr(),
                &*callbacks,
                c_int::from(options.visible),
                c_int::from(options.logging_on),
            )
        };
        if component.is_null() {
            return Err(Error::Instantiation {
                name: name.to_string(),
                log: log.all(),
            });
        }
        let api = &binary.api;
        let states = StateFunctions {
            get: api.fmi2GetFMUstate,
            set: api.fmi2SetFMUstate,
            free: api.fmi2FreeFMUstate,
            size: api.fmi2SerializedFMUstateSize,
            serialize: api.fmi2SerializeFMUstate,
            deserialize: api.fmi2DeSerializeFMUstate,
            names: [
                "fmi2GetFMUstate",
                "fmi2SetFMUstate",
                "fmi2SerializedFMUstateSize",
                "fmi2SerializeFMUstate",
                "fmi2DeSerializeFMUstate",
            ],
        };
        Ok(Instance {
            fmu: self,
            api,
            interface,
            core: Core::new(component, log, false, states, api.fmi2FreeInstance),
            _callbacks: callbacks,
        })
    }
}

extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// What fmi2NewDiscreteStates tells the host.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventInfo {
    /// Another event iteration is needed.
    pub new_discrete_states_needed: bool,
    /// The FMU asks to stop.
    pub terminate_simulation: bool,
    /// The nominals of the continuous states changed.
    pub nominals_changed: bool,
    /// The continuous states changed (read them again).
    pub values_changed: bool,
    /// The time of the next time event, if there is one.
    pub next_event_time: Option<f64>,
}

/// One live instance, freed (fmi2FreeInstance) on drop.
pub struct Instance<'a> {
    fmu: &'a Fmu,
    api: &'a Api,
    interface: Interface,
    /// Dropped first: the instance is freed before the callbacks it was given.
    core: Core<'a>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

impl<'a> Instance<'a> {
    /// The FMU this is an instance of.
    pub fn fmu(&self) -> &'a Fmu {
        self.fmu
    }

    /// The interface it was instantiated for.
    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// The raw function table and component, for calls this API does not make: every call
    /// through them is `unsafe` (see [`Fmu::api`]).
    pub fn raw(&self) -> (&'a Api, fmi2Component) {
        (self.api, self.core.component)
    }

    /// Every message kept so far (the newest [`crate::KEPT_LINES`]).
    pub fn log(&self) -> Vec<LogLine> {
        self.core.log()
    }

    /// Forgets the kept messages.
    pub fn clear_log(&self) {
        self.core.clear_log()
    }

    fn check(&self, call: &'static str, f: impl FnOnce() -> fmi2Status) -> Result<(), Error> {
        self.core.check(call, f)
    }

    /// fmi2SetDebugLogging: `categories` empty means all.
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> Result<(), Error> {
        let owned = categories
            .iter()
            .map(|c| c_string("the log category", c))
            .collect::<Result<Vec<_>, _>>()?;
        let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: a live component; the strings outlive the call.
        self.check("fmi2SetDebugLogging", || unsafe {
            (self.api.fmi2SetDebugLogging)(
                self.core.component,
                c_int::from(on),
                pointers.len(),
                pointers.as_ptr(),
            )
        })
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), Error> {
        // SAFETY: a live component.
        self.check("fmi2SetupExperiment", || unsafe {
            (self.api.fmi2SetupExperiment)(
                self.core.component,
                c_int::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        })
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&self) -> Result<(), Error> {
        self.plain(
            "fmi2EnterInitializationMode",
            self.api.fmi2EnterInitializationMode,
        )
    }

    /// fmi2ExitInitializationMode.
    pub fn exit_initialization_mode(&self) -> Result<(), Error> {
        self.plain(
            "fmi2ExitInitializationMode",
            self.api.fmi2ExitInitializationMode,
        )
    }

    /// Setup (no tolerance), enter and exit initialization: ready to step, with the start values.
    pub fn initialize(&self, start: f64, stop: Option<f64>) -> Result<(), Error> {
        self.setup_experiment(None, start, stop)?;
        self.enter_initialization_mode()?;
        self.exit_initialization_mode()
    }

    /// fmi2Terminate.
    pub fn terminate(&self) -> Result<(), Error> {
        self.plain("fmi2Terminate", self.api.fmi2Terminate)
    }

    /// fmi2Reset.
    pub fn reset(&self) -> Result<(), Error> {
        self.plain("fmi2Reset", self.api.fmi2Reset)
    }

    fn plain(&self, call: &'static str, f: Plain) -> Result<(), Error> {
        self.core.plain(call, f)
    }

    /// fmi2DoStep from `t` over `h` (noSetFMUStatePriorToCurrentPoint true: the host will not
    /// go back before `t`).
    pub fn do_step(&self, t: f64, h: f64) -> Result<(), Error> {
        self.do_step_with(t, h, true)
    }

    /// fmi2DoStep with noSetFMUStatePriorToCurrentPoint given.
    pub fn do_step_with(&self, t: f64, h: f64, no_set_prior: bool) -> Result<(), Error> {
        // SAFETY: a live component.
        self.check("fmi2DoStep", || unsafe {
            (self.api.fmi2DoStep)(self.core.component, t, h, c_int::from(no_set_prior))
        })
    }

    /// fmi2CancelStep.
    pub fn cancel_step(&self) -> Result<(), Error> {
        self.plain("fmi2CancelStep", self.api.fmi2CancelStep)
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime): where a discarded step stopped.
    pub fn last_successful_time(&self) -> Result<f64, Error> {
        let mut t = f64::NAN;
        // SAFETY: a live component and a writable value.
        self.check("fmi2GetRealStatus", || unsafe {
            (self.api.fmi2GetRealStatus)(self.core.component, 2, &mut t)
        })?;
        Ok(t)
    }

    /// fmi2GetBooleanStatus(fmi2Terminated): whether the FMU that discarded a step asks the
    /// master to end the simulation there.
    pub fn terminated(&self) -> Result<bool, Error> {
        let mut flag: fmi2Boolean = 0;
        // SAFETY: a live component and a writable value.
        self.check("fmi2GetBooleanStatus", || unsafe {
            (self.api.fmi2GetBooleanStatus)(self.core.component, 3, &mut flag)
        })?;
        Ok(flag != 0)
    }

    /// fmi2SetReal by value reference, each checked to be a Real's (no allocation: for a
    /// master's inner loop).
    pub fn set_real_refs(&self, refs: &[u32], values: &[f64]) -> Result<(), Error> {
        lengths("fmi2SetReal", refs.len(), values.len())?;
        self.fmu.loaded.variables.check(refs, 0)?;
        // SAFETY: a live component; both arrays hold `refs.len()` elements.
        self.check("fmi2SetReal", || unsafe {
            (self.api.fmi2SetReal)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                values.as_ptr(),
            )
        })
    }

    /// fmi2GetReal by value reference into `out`, each checked to be a Real's.
    pub fn get_real_refs(&self, refs: &[u32], out: &mut [f64]) -> Result<(), Error> {
        lengths("fmi2GetReal", refs.len(), out.len())?;
        self.fmu.loaded.variables.check(refs, 0)?;
        // SAFETY: a live component; both arrays hold `refs.len()` elements.
        self.check("fmi2GetReal", || unsafe {
            (self.api.fmi2GetReal)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                out.as_mut_ptr(),
            )
        })
    }

    /// fmi2SetInteger by value reference, each checked to be an Integer's.
    pub fn set_integer_refs(&self, refs: &[u32], values: &[i32]) -> Result<(), Error> {
        lengths("fmi2SetInteger", refs.len(), values.len())?;
        self.fmu.loaded.variables.check(refs, 1)?;
        // SAFETY: a live component; both arrays hold `refs.len()` elements.
        self.check("fmi2SetInteger", || unsafe {
            (self.api.fmi2SetInteger)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                values.as_ptr(),
            )
        })
    }

    /// fmi2GetInteger by value reference into `out`, each checked to be an Integer's.
    pub fn get_integer_refs(&self, refs: &[u32], out: &mut [i32]) -> Result<(), Error> {
        lengths("fmi2GetInteger", refs.len(), out.len())?;
        self.fmu.loaded.variables.check(refs, 1)?;
        // SAFETY: a live component; both arrays hold `refs.len()` elements.
        self.check("fmi2GetInteger", || unsafe {
            (self.api.fmi2GetInteger)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                out.as_mut_ptr(),
            )
        })
    }

    /// fmi2SetBoolean by value reference, each checked to be a Boolean's.
    pub fn set_boolean_refs(&self, refs: &[u32], values: &[bool]) -> Result<(), Error> {
        lengths("fmi2SetBoolean", refs.len(), values.len())?;
        self.fmu.loaded.variables.check(refs, 2)?;
        let values: Vec<fmi2Boolean> = values.iter().map(|&b| c_int::from(b)).collect();
        // SAFETY: a live component; both arrays hold `refs.len()` elements.
        self.check("fmi2SetBoolean", || unsafe {
            (self.api.fmi2SetBoolean)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                values.as_ptr(),
            )
        })
    }

    /// fmi2GetBoolean by value reference, each checked to be a Boolean's.
    pub fn get_boolean_refs(&self, refs: &[u32]) -> Result<Vec<bool>, Error> {
        let mut out = vec![false; refs.len()];
        self.get_boolean_refs_into(refs, &mut out)?;
        Ok(out)
    }

    /// fmi2GetBoolean by value reference into `out`, a value per reference (no allocation once
    /// the thread has read as many before: for a master's inner loop).
    pub fn get_boolean_refs_into(&self, refs: &[u32], out: &mut [bool]) -> Result<(), Error> {
        lengths("fmi2GetBoolean", refs.len(), out.len())?;
        self.fmu.loaded.variables.check(refs, 2)?;
        with_raw_booleans(refs.len(), |raw| {
            // SAFETY: a live component; both arrays hold `refs.len()` elements.
            self.check("fmi2GetBoolean", || unsafe {
                (self.api.fmi2GetBoolean)(
                    self.core.component,
                    refs.as_ptr(),
                    refs.len(),
                    raw.as_mut_ptr(),
                )
            })?;
            for (b, &r) in out.iter_mut().zip(raw.iter()) {
                *b = r != 0;
            }
            Ok(())
        })
    }

    /// fmi2SetString by value reference, each checked to be a String's.
    pub fn set_string_refs(&self, refs: &[u32], values: &[&str]) -> Result<(), Error> {
        lengths("fmi2SetString", refs.len(), values.len())?;
        self.fmu.loaded.variables.check(refs, 3)?;
        let owned = values
            .iter()
            .map(|v| c_string("the String value", v))
            .collect::<Result<Vec<_>, _>>()?;
        let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: a live component; both arrays hold `refs.len()` elements, the strings outlive
        // the call (the FMU copies them).
        self.check("fmi2SetString", || unsafe {
            (self.api.fmi2SetString)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                pointers.as_ptr(),
            )
        })
    }

    /// fmi2GetString by value reference, each checked to be a String's.
    pub fn get_string_refs(&self, refs: &[u32]) -> Result<Vec<String>, Error> {
        self.fmu.loaded.variables.check(refs, 3)?;
        let mut out: Vec<*const c_char> = vec![std::ptr::null(); refs.len()];
        // SAFETY: a live component; both arrays hold `refs.len()` elements.
        self.check("fmi2GetString", || unsafe {
            (self.api.fmi2GetString)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                out.as_mut_ptr(),
            )
        })?;
        // SAFETY: the FMU's strings stay valid until its next call on this instance; copied now.
        Ok(out
            .into_iter()
            .map(|p| unsafe { text(p) }.unwrap_or_default())
            .collect())
    }

    /// fmi2SetReal of named Real variables.
    pub fn set_real(&self, values: &[(&str, f64)]) -> Result<(), Error> {
        let (refs, values) = split(&self.fmu.loaded.variables, values, 0)?;
        self.set_real_refs(&refs, &values)
    }

    /// fmi2GetReal of named Real variables.
    pub fn get_real(&self, names: &[&str]) -> Result<Vec<f64>, Error> {
        let refs = self.fmu.loaded.variables.all_typed(names, 0)?;
        let mut out = vec![f64::NAN; refs.len()];
        self.get_real_refs(&refs, &mut out)?;
        Ok(out)
    }

    /// One Real by name.
    pub fn real(&self, name: &str) -> Result<f64, Error> {
        Ok(self.get_real(&[name])?[0])
    }

    /// fmi2SetInteger of named Integer variables.
    pub fn set_integer(&self, values: &[(&str, i32)]) -> Result<(), Error> {
        let (refs, values) = split(&self.fmu.loaded.variables, values, 1)?;
        self.set_integer_refs(&refs, &values)
    }

    /// One Integer by name.
    pub fn integer(&self, name: &str) -> Result<i32, Error> {
        let mut out = [0];
        self.get_integer_refs(&[self.fmu.loaded.variables.typed(name, 1)?], &mut out)?;
        Ok(out[0])
    }

    /// fmi2SetBoolean of named Boolean variables.
    pub fn set_boolean(&self, values: &[(&str, bool)]) -> Result<(), Error> {
        let (refs, values) = split(&self.fmu.loaded.variables, values, 2)?;
        self.set_boolean_refs(&refs, &values)
    }

    /// One Boolean by name.
    pub fn boolean(&self, name: &str) -> Result<bool, Error> {
        Ok(self.get_boolean_refs(&[self.fmu.loaded.variables.typed(name, 2)?])?[0])
    }

    /// fmi2SetString of named String variables.
    pub fn set_string(&self, values: &[(&str, &str)]) -> Result<(), Error> {
        let (refs, values) = split(&self.fmu.loaded.variables, values, 3)?;
        self.set_string_refs(&refs, &values)
    }

    /// One String by name.
    pub fn string(&self, name: &str) -> Result<String, Error> {
        Ok(self
            .get_string_refs(&[self.fmu.loaded.variables.typed(name, 3)?])?
            .remove(0))
    }

    /// fmi2GetFMUstate: a copy of the instance's state.
    pub fn get_state(&self) -> Result<State<'_, 'a>, Error> {
        self.core.get_state()
    }

    /// fmi2SetFMUstate: back to a state of this instance.
    pub fn set_state(&self, state: &State<'_, '_>) -> Result<(), Error> {
        self.core.set_state(state)
    }

    /// fmi2SerializedFMUstateSize and fmi2SerializeFMUstate: the state's bytes.
    pub fn serialize(&self, state: &State<'_, '_>) -> Result<Vec<u8>, Error> {
        self.core.serialize(state)
    }

    /// fmi2DeSerializeFMUstate: a state of this instance from bytes that an instance of the same
    /// FMU serialized.
    pub fn deserialize(&self, bytes: &[u8]) -> Result<State<'_, 'a>, Error> {
        self.core.deserialize(bytes)
    }

    /// fmi2GetDirectionalDerivative: the derivatives of `unknowns` along `seed` over `knowns`,
    /// all Reals.
    pub fn directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
    ) -> Result<Vec<f64>, Error> {
        lengths("fmi2GetDirectionalDerivative", knowns.len(), seed.len())?;
        self.fmu.loaded.variables.check(unknowns, 0)?;
        self.fmu.loaded.variables.check(knowns, 0)?;
        let mut out = vec![f64::NAN; unknowns.len()];
        // SAFETY: a live component; each array holds the length passed with it.
        self.check("fmi2GetDirectionalDerivative", || unsafe {
            (self.api.fmi2GetDirectionalDerivative)(
                self.core.component,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        })?;
        Ok(out)
    }

    /// fmi2SetRealInputDerivatives: the `order`-th time derivatives of Real inputs.
    pub fn set_real_input_derivatives(
        &self,
        refs: &[u32],
        order: i32,
        values: &[f64],
    ) -> Result<(), Error> {
        lengths("fmi2SetRealInputDerivatives", refs.len(), values.len())?;
        self.fmu.loaded.variables.check(refs, 0)?;
        let orders = vec![order; refs.len()];
        // SAFETY: a live component; every array holds `refs.len()` elements.
        self.check("fmi2SetRealInputDerivatives", || unsafe {
            (self.api.fmi2SetRealInputDerivatives)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        })
    }

    /// fmi2GetRealOutputDerivatives: the `order`-th time derivatives of Real outputs.
    pub fn real_output_derivatives(&self, refs: &[u32], order: i32) -> Result<Vec<f64>, Error> {
        self.fmu.loaded.variables.check(refs, 0)?;
        let orders = vec![order; refs.len()];
        let mut out = vec![f64::NAN; refs.len()];
        // SAFETY: a live component; every array holds `refs.len()` elements.
        self.check("fmi2GetRealOutputDerivatives", || unsafe {
            (self.api.fmi2GetRealOutputDerivatives)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                orders.as_ptr(),
                out.as_mut_ptr(),
            )
        })?;
        Ok(out)
    }

    /// Model Exchange: fmi2SetTime.
    pub fn set_time(&self, t: f64) -> Result<(), Error> {
        // SAFETY: a live component.
        self.check("fmi2SetTime", || unsafe {
            (self.api.fmi2SetTime)(self.core.component, t)
        })
    }

    /// Model Exchange: fmi2SetContinuousStates.
    pub fn set_continuous_states(&self, x: &[f64]) -> Result<(), Error> {
        self.core.set_array(
            "fmi2SetContinuousStates",
            self.api.fmi2SetContinuousStates,
            x,
        )
    }

    fn array(&self, call: &'static str, f: RealArray, out: &mut [f64]) -> Result<(), Error> {
        self.core.array(call, f, out)
    }

    /// Model Exchange: fmi2GetContinuousStates into `out` (one value per state).
    pub fn get_continuous_states(&self, out: &mut [f64]) -> Result<(), Error> {
        self.array(
            "fmi2GetContinuousStates",
            self.api.fmi2GetContinuousStates,
            out,
        )
    }

    /// Model Exchange: fmi2GetDerivatives into `out`.
    pub fn get_derivatives(&self, out: &mut [f64]) -> Result<(), Error> {
        self.array("fmi2GetDerivatives", self.api.fmi2GetDerivatives, out)
    }

    /// Model Exchange: fmi2GetEventIndicators into `out`.
    pub fn get_event_indicators(&self, out: &mut [f64]) -> Result<(), Error> {
        self.array(
            "fmi2GetEventIndicators",
            self.api.fmi2GetEventIndicators,
            out,
        )
    }

    /// Model Exchange: fmi2GetNominalsOfContinuousStates into `out`.
    pub fn get_nominals_of_continuous_states(&self, out: &mut [f64]) -> Result<(), Error> {
        self.array(
            "fmi2GetNominalsOfContinuousStates",
            self.api.fmi2GetNominalsOfContinuousStates,
            out,
        )
    }

    /// Model Exchange: fmi2EnterEventMode.
    pub fn enter_event_mode(&self) -> Result<(), Error> {
        self.plain("fmi2EnterEventMode", self.api.fmi2EnterEventMode)
    }

    /// Model Exchange: fmi2NewDiscreteStates, one event iteration.
    pub fn new_discrete_states(&self) -> Result<EventInfo, Error> {
        let mut info = fmi2EventInfo::default();
        // SAFETY: a live component and a writable event info.
        self.check("fmi2NewDiscreteStates", || unsafe {
            (self.api.fmi2NewDiscreteStates)(self.core.component, &mut info)
        })?;
        Ok(EventInfo {
            new_discrete_states_needed: info.new_discrete_states_needed != 0,
            terminate_simulation: info.terminate_simulation != 0,
            nominals_changed: info.nominals_of_continuous_states_changed != 0,
            values_changed: info.values_of_continuous_states_changed != 0,
            next_event_time: (info.next_event_time_defined != 0).then_some(info.next_event_time),
        })
    }

    /// Model Exchange: fmi2EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&self) -> Result<(), Error> {
        self.plain(
            "fmi2EnterContinuousTimeMode",
            self.api.fmi2EnterContinuousTimeMode,
        )
    }

    /// Model Exchange: fmi2CompletedIntegratorStep; gives (enter event mode, terminate).
    pub fn completed_integrator_step(&self, no_set_prior: bool) -> Result<(bool, bool), Error> {
        let (mut event, mut terminate) = (0, 0);
        // SAFETY: a live component and writable flags.
        self.check("fmi2CompletedIntegratorStep", || unsafe {
            (self.api.fmi2CompletedIntegratorStep)(
                self.core.component,
                c_int::from(no_set_prior),
                &mut event,
                &mut terminate,
            )
        })?;
        Ok((event != 0, terminate != 0))
    }
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("model", &self.description.model_name)
            .field("dir", &self.dir())
            .finish_non_exhaustive()
    }
}

impl std::fmt::Debug for Instance<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("model", &self.fmu.description.model_name)
            .field("interface", &self.interface)
            .field("component", &self.core.component)
            .finish_non_exhaustive()
    }
}

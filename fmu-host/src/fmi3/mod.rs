//! FMI 3.0: [`Fmu`] loads an archive, [`Instance`] drives one instance of it (Co-Simulation or
//! Model Exchange), [`State`] is a saved FMU state. Every variable of the description is known by
//! its name and its aliases; the get and set calls take every numeric type (Float32, Float64, Int8
//! to UInt64), Boolean, String, Binary and Enumeration; Clock variables are named but not read.

pub mod abi;
mod clocks;

use crate::archive::{self, Unpacked};
use crate::fmi2::abi::text;
pub use crate::instance::State;
use crate::instance::{with_raw_booleans, Core, Plain, RealArray, StateFunctions};
use crate::loaded::{Binary, Loaded};
use crate::log::{LogLine, LogStore};
use crate::variables::{split, Variables};
use crate::{c_string, Error, Interface, Options};
use abi::*;
pub use clocks::IntervalQualifier;
use model_description::fmi3::{ModelDescription3, Variable3};
use std::cell::{Ref, RefCell};
use std::collections::hash_map::{Entry, HashMap};
use std::ffi::{c_char, c_int};
use std::path::Path;

/// The index of a variable's type in [`TYPE_NAMES`], by which each get and set call checks the
/// references it is given (a call of another type refused naming the variable's).
/// The sizes of `v`'s dimensions: each given, or its structural parameter's from `values`, else
/// that parameter's start (`None` where neither says).
fn dimensions_in_force(
    d: &ModelDescription3,
    v: &Variable3,
    values: &HashMap<u32, u64>,
) -> Option<Vec<u64>> {
    v.common()
        .dimensions
        .iter()
        .map(|dim| match (dim.start, dim.value_reference) {
            (Some(size), _) => Some(size),
            (None, Some(vr)) => values
                .get(&vr)
                .copied()
                .or_else(|| d.variable(vr)?.integer_start()),
            (None, None) => None,
        })
        .collect()
}

/// Every variable of `d` by its name and by each of its aliases, each array with the number of
/// elements `size` gives it.
fn table(d: &ModelDescription3, size: impl Fn(&Variable3) -> Option<u64>) -> Variables {
    Variables::new(
        &d.model_name,
        &TYPE_NAMES,
        d.model_variables.variables.iter().flat_map(|v| {
            let c = v.common();
            let size = size(v).and_then(|n| usize::try_from(n).ok());
            let (vr, ty) = (c.value_reference, type_index(v));
            std::iter::once(c.name)
                .chain(c.aliases.iter().map(|a| a.name.as_str()))
                .map(move |name| (name, vr, ty, size))
        }),
    )
}

fn type_index(v: &Variable3) -> usize {
    let name = v.type_name();
    TYPE_NAMES
        .iter()
        .position(|&t| t == name)
        .expect("TYPE_NAMES names every type of Variable3")
}

// An Enumeration is read and set with fmi3GetInt64 and fmi3SetInt64.
const TYPE_NAMES: [&str; 15] = [
    "Float64",
    "Int32",
    "Boolean",
    "String",
    "Enumeration",
    "Float32",
    "Int8",
    "UInt8",
    "Int16",
    "UInt16",
    "UInt32",
    "Int64",
    "UInt64",
    "Binary",
    "Clock",
];

/// The get and set calls of the numeric types beyond Float64 and Int32, by value reference (each
/// checked to be of the type, the values counted against the references' elements) and by name (an
/// array's elements in row-major order).
macro_rules! numeric_access {
    ($($ty:ident($t:ty, $index:expr, $get:ident, $set:ident):
        $get_refs:ident, $set_refs:ident, $get_named:ident, $set_named:ident;)*) => {$(
        #[doc = concat!(stringify!($get), " by value reference into `out`, each checked to be a ",
            stringify!($ty), "'s.")]
        pub fn $get_refs(&self, refs: &[u32], out: &mut [$t]) -> Result<(), Error> {
            self.variables().values(stringify!($get), refs, $index, out.len())?;
            // SAFETY: a live instance; each array holds the length passed with it.
            self.check(stringify!($get), || unsafe {
                (self.api.$get)(self.core.component, refs.as_ptr(), refs.len(), out.as_mut_ptr(), out.len())
            })
        }

        #[doc = concat!(stringify!($set), " by value reference, each checked to be a ",
            stringify!($ty), "'s.")]
        pub fn $set_refs(&self, refs: &[u32], values: &[$t]) -> Result<(), Error> {
            self.variables().values(stringify!($set), refs, $index, values.len())?;
            // SAFETY: a live instance; each array holds the length passed with it.
            self.check(stringify!($set), || unsafe {
                (self.api.$set)(self.core.component, refs.as_ptr(), refs.len(), values.as_ptr(), values.len())
            })
        }

        #[doc = concat!(stringify!($get), " of named ", stringify!($ty),
            " variables: their values in order, an array's elements in row-major order.")]
        pub fn $get_named(&self, names: &[&str]) -> Result<Vec<$t>, Error> {
            let variables = self.variables();
            let refs = variables.all_typed(names, $index)?;
            let mut out = vec![<$t>::default(); variables.check(&refs, $index)?];
            self.$get_refs(&refs, &mut out)?;
            Ok(out)
        }

        #[doc = concat!(stringify!($set), " of named ", stringify!($ty),
            " variables, a value each (an array's elements by reference: `", stringify!($set_refs), "`).")]
        pub fn $set_named(&self, values: &[(&str, $t)]) -> Result<(), Error> {
            let (refs, values) = split(&self.variables(), values, $index)?;
            self.$set_refs(&refs, &values)
        }
    )*};
}

/// An FMI 3.0 FMU, unpacked and loaded. The folder it was unpacked to is removed on drop.
pub struct Fmu {
    description: ModelDescription3,
    loaded: Loaded<Api>,
}

impl Fmu {
    /// Unpacks the `.fmu` at `path`, reads its model description and loads the binary of each
    /// interface it declares for this platform.
    pub fn load(path: impl AsRef<Path>) -> Result<Fmu, Error> {
        let unpacked = Unpacked::open(path.as_ref())?;
        let (xml_path, xml) = unpacked.description()?;
        let version = archive::fmi_version(&xml);
        if !version.starts_with("3.") {
            return Err(Error::Description {
                path: xml_path,
                reason: format!("fmiVersion is {version:?}, not 3.0: load it with fmu_host::Fmu"),
            });
        }
        let description =
            model_description::fmi3::from_xml3(&xml).map_err(|e| Error::Description {
                path: xml_path.clone(),
                reason: format!("not a valid FMI 3.0 model description: {e}"),
            })?;
        let variables = table(&description, |v| description.element_count(v));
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
                description
                    .scheduled_execution
                    .as_ref()
                    .map(|s| s.model_identifier.as_str()),
            ],
            true,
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
    pub fn description(&self) -> &ModelDescription3 {
        &self.description
    }

    /// The folder the archive was unpacked to (removed when the Fmu is dropped).
    pub fn dir(&self) -> &Path {
        self.loaded.unpacked.path()
    }

    /// The unpacked resources folder with a trailing separator, as instances get it.
    pub fn resource_path(&self) -> String {
        let mut path = self.dir().join("resources").display().to_string();
        path.push(std::path::MAIN_SEPARATOR);
        path
    }

    fn binary(&self, interface: Interface) -> Result<&Binary<Api>, Error> {
        self.loaded.binary(interface)
    }

    /// The path of the binary an interface uses.
    pub fn binary_path(&self, interface: Interface) -> Result<&Path, Error> {
        Ok(&self.binary(interface)?.path)
    }

    /// The raw function table of an interface's binary (see [`crate::Fmu::api`]).
    pub fn api(&self, interface: Interface) -> Result<&Api, Error> {
        Ok(&self.binary(interface)?.api)
    }

    /// The value reference of the variable called `name`.
    pub fn value_reference(&self, name: &str) -> Result<u32, Error> {
        self.loaded.variables.reference(name)
    }

    /// `name` as an element of an array variable of fixed dimensions, named as FMI 2.0 names
    /// elements (`T[3]`, `A[2,1]`: 1-based, row-major): the array's name and the element's
    /// position among its values.
    pub fn element<'n>(&self, name: &'n str) -> Option<(&'n str, usize)> {
        let open = name.strip_suffix(']')?.rfind('[')?;
        let (array, index) = (&name[..open], &name[open + 1..name.len() - 1]);
        let v = self
            .description
            .model_variables
            .variables
            .iter()
            .find(|v| v.common().name == array)?;
        let dims = v.common().dimensions;
        let index: Vec<u64> = index
            .split(',')
            .map(|i| i.trim().parse().ok())
            .collect::<Option<_>>()?;
        if dims.is_empty() || index.len() != dims.len() {
            return None;
        }
        let mut k = 0u64;
        for (i, d) in index.iter().zip(dims) {
            let size = d.start?;
            if !(1..=size).contains(i) {
                return None;
            }
            k = k * size + (i - 1);
        }
        usize::try_from(k).ok().map(|k| (array, k))
    }

    /// Instantiates with the default [`Options`].
    pub fn instantiate(&self, name: &str, interface: Interface) -> Result<Instance<'_>, Error> {
        self.instantiate_with(name, interface, Options::default())
    }

    /// Instantiates with `options` (Co-Simulation without early return, with Event Mode where
    /// `options.event_mode` asks for it).
    pub fn instantiate_with(
        &self,
        name: &str,
        interface: Interface,
        options: Options,
    ) -> Result<Instance<'_>, Error> {
        let binary = self.binary(interface)?;
        let api = &binary.api;
        let log = LogStore::new(options.on_message);
        let c_name = c_string("the instance name", name)?;
        let token = options
            .token
            .as_deref()
            .unwrap_or(&self.description.instantiation_token);
        let token = c_string("the instantiation token", token)?;
        let resources = options.resources.unwrap_or_else(|| self.resource_path());
        let resources = c_string("the resource path", &resources)?;
        let callback: fmi3LogMessageCallback = log_message;
        // SAFETY: every string is NUL-terminated and outlives the call; the log that the
        // environment points to is boxed and lives as long as the instance.
        let instance = unsafe {
            match interface {
                Interface::CoSimulation => (api.fmi3InstantiateCoSimulation)(
                    c_name.as_ptr(),
                    token.as_ptr(),
                    resources.as_ptr(),
                    options.visible,
                    options.logging_on,
                    options.event_mode,
                    false,
                    std::ptr::null(),
                    0,
                    log.environment(),
                    Some(callback),
                    std::ptr::null(),
                ),
                Interface::ModelExchange => (api.fmi3InstantiateModelExchange)(
                    c_name.as_ptr(),
                    token.as_ptr(),
                    resources.as_ptr(),
                    options.visible,
                    options.logging_on,
                    log.environment(),
                    Some(callback),
                ),
                Interface::ScheduledExecution => (api.fmi3InstantiateScheduledExecution)(
                    c_name.as_ptr(),
                    token.as_ptr(),
                    resources.as_ptr(),
                    options.visible,
                    options.logging_on,
                    log.environment(),
                    Some(callback),
                    Some(clock_update),
                    Some(no_preemption),
                    Some(no_preemption),
                ),
            }
        };
        if instance.is_null() {
            return Err(Error::Instantiation {
                name: name.to_string(),
                log: log.all(),
            });
        }
        let states = StateFunctions {
            get: api.fmi3GetFMUState,
            set: api.fmi3SetFMUState,
            free: api.fmi3FreeFMUState,
            size: api.fmi3SerializedFMUStateSize,
            serialize: api.fmi3SerializeFMUState,
            deserialize: api.fmi3DeserializeFMUState,
            names: [
                "fmi3GetFMUState",
                "fmi3SetFMUState",
                "fmi3SerializedFMUStateSize",
                "fmi3SerializeFMUState",
                "fmi3DeserializeFMUState",
            ],
        };
        Ok(Instance {
            fmu: self,
            api,
            interface,
            core: Core::new(instance, log, true, states, api.fmi3FreeInstance),
            configured: RefCell::new(None),
        })
    }
}

/// What fmi3DoStep tells the host besides its status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// eventHandlingNeeded.
    pub event_handling_needed: bool,
    /// terminateSimulation: the FMU asks to stop.
    pub terminate_simulation: bool,
    /// earlyReturn.
    pub early_return: bool,
    /// lastSuccessfulTime: where the step ended.
    pub last_successful_time: f64,
}

/// What fmi3UpdateDiscreteStates tells the host.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteStatesUpdate {
    /// discreteStatesNeedUpdate: iterate again.
    pub discrete_states_need_update: bool,
    /// terminateSimulation.
    pub terminate_simulation: bool,
    /// nominalsOfContinuousStatesChanged.
    pub nominals_changed: bool,
    /// valuesOfContinuousStatesChanged.
    pub values_changed: bool,
    /// The time of the next time event, if there is one.
    pub next_event_time: Option<f64>,
}

/// One live FMI 3.0 instance, freed (fmi3FreeInstance) on drop.
pub struct Instance<'a> {
    fmu: &'a Fmu,
    api: &'a Api,
    interface: Interface,
    core: Core<'a>,
    /// After Configuration Mode: the structural parameters that size arrays, by value
    /// reference, with the values they have now, and the variables' table of the sizes in force.
    configured: RefCell<Option<(HashMap<u32, u64>, Variables)>>,
}

/// The variables' table an instance checks its calls against: the FMU's, or the instance's own
/// where Configuration Mode changed the sizes of arrays.
enum Table<'i> {
    Shared(&'i Variables),
    Own(Ref<'i, Variables>),
}

impl std::ops::Deref for Table<'_> {
    type Target = Variables;

    fn deref(&self) -> &Variables {
        match self {
            Table::Shared(v) => v,
            Table::Own(v) => v,
        }
    }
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

    /// The raw function table and instance pointer (see [`crate::Instance::raw`]).
    pub fn raw(&self) -> (&'a Api, fmi3Instance) {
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

    fn check(&self, call: &'static str, f: impl FnOnce() -> fmi3Status) -> Result<(), Error> {
        self.core.check(call, f)
    }

    fn plain(&self, call: &'static str, f: Plain) -> Result<(), Error> {
        self.core.plain(call, f)
    }

    /// fmi3SetDebugLogging: `categories` empty means all.
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> Result<(), Error> {
        let owned = categories
            .iter()
            .map(|c| c_string("the log category", c))
            .collect::<Result<Vec<_>, _>>()?;
        let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: a live instance; the strings outlive the call.
        self.check("fmi3SetDebugLogging", || unsafe {
            (self.api.fmi3SetDebugLogging)(
                self.core.component,
                on,
                pointers.len(),
                pointers.as_ptr(),
            )
        })
    }

    /// fmi3EnterInitializationMode.
    pub fn enter_initialization_mode(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), Error> {
        // SAFETY: a live instance.
        self.check("fmi3EnterInitializationMode", || unsafe {
            (self.api.fmi3EnterInitializationMode)(
                self.core.component,
                tolerance.is_some(),
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        })
    }

    /// fmi3EnterConfigurationMode (from Instantiated; Reconfiguration Mode from Event or Step
    /// Mode): the structural parameters may be set until [`Instance::exit_configuration_mode`].
    pub fn enter_configuration_mode(&self) -> Result<(), Error> {
        self.plain(
            "fmi3EnterConfigurationMode",
            self.api.fmi3EnterConfigurationMode,
        )
    }

    /// fmi3ExitConfigurationMode, and then the sizes in force: each array sized by a structural
    /// parameter takes that parameter's value now, read from the FMU, and the instance's calls
    /// count their values against it.
    pub fn exit_configuration_mode(&self) -> Result<(), Error> {
        self.plain(
            "fmi3ExitConfigurationMode",
            self.api.fmi3ExitConfigurationMode,
        )?;
        let d = &self.fmu.description;
        let mut values = HashMap::new();
        for v in &d.model_variables.variables {
            for vr in v
                .common()
                .dimensions
                .iter()
                .filter_map(|x| x.value_reference)
            {
                if let Entry::Vacant(slot) = values.entry(vr) {
                    if let Some(size) = self.size_parameter(vr)? {
                        slot.insert(size);
                    }
                }
            }
        }
        let in_force = table(d, |v| {
            dimensions_in_force(d, v, &values)
                .and_then(|dims| dims.iter().try_fold(1u64, |n, &size| n.checked_mul(size)))
        });
        *self.configured.borrow_mut() = Some((values, in_force));
        Ok(())
    }

    /// The sizes of `name`'s dimensions as they are now (none for a scalar): the description's,
    /// or after Configuration Mode the structural parameters' values then.
    pub fn dimensions(&self, name: &str) -> Result<Vec<u64>, Error> {
        let d = &self.fmu.description;
        let vr = self.variables().reference(name)?;
        let v = d.variable(vr).ok_or_else(|| Error::UnknownVariable {
            name: name.to_string(),
            model: d.model_name.clone(),
        })?;
        let configured = self.configured.borrow();
        let none = HashMap::new();
        let values = configured.as_ref().map_or(&none, |(values, _)| values);
        dimensions_in_force(d, v, values).ok_or_else(|| Error::ArrayVariable {
            name: name.to_string(),
            elements: None,
        })
    }

    /// The current value of the integer variable `vr`, which sizes an array, read from the FMU.
    fn size_parameter(&self, vr: u32) -> Result<Option<u64>, Error> {
        macro_rules! read {
            ($get:ident, $t:ty) => {{
                let mut x: [$t; 1] = [0];
                self.$get(&[vr], &mut x)?;
                u64::try_from(x[0]).ok()
            }};
        }
        Ok(match self.fmu.description.variable(vr) {
            Some(Variable3::Int8(_)) => read!(get_int8_refs, i8),
            Some(Variable3::UInt8(_)) => read!(get_uint8_refs, u8),
            Some(Variable3::Int16(_)) => read!(get_int16_refs, i16),
            Some(Variable3::UInt16(_)) => read!(get_uint16_refs, u16),
            Some(Variable3::Int32(_)) => read!(get_int32_refs, i32),
            Some(Variable3::UInt32(_)) => read!(get_uint32_refs, u32),
            Some(Variable3::Int64(_)) => read!(get_int64_refs, i64),
            Some(Variable3::UInt64(_)) => read!(get_uint64_refs, u64),
            _ => None,
        })
    }

    /// The table this instance's calls are checked against.
    fn variables(&self) -> Table<'_> {
        match Ref::filter_map(self.configured.borrow(), |c| c.as_ref().map(|(_, t)| t)) {
            Ok(own) => Table::Own(own),
            Err(_) => Table::Shared(&self.fmu.loaded.variables),
        }
    }

    /// fmi3ActivateModelPartition (Scheduled Execution, in Clock Activation Mode): runs the
    /// model partition of the input clock `vr` for its tick at `t`.
    pub fn activate_model_partition(&self, vr: u32, t: f64) -> Result<(), Error> {
        self.variables()
            .values("fmi3ActivateModelPartition", &[vr], clocks::CLOCK, 1)?;
        // SAFETY: a live instance.
        self.check("fmi3ActivateModelPartition", || unsafe {
            (self.api.fmi3ActivateModelPartition)(self.core.component, vr, t)
        })
    }

    /// Whether the FMU called fmi3ClockUpdateCallback (Scheduled Execution) since this was last
    /// asked: an output clock ticked (ask it with [`Instance::get_clock_refs`]) or a countdown
    /// clock's interval is known ([`Instance::get_interval_decimal_refs`]).
    pub fn clock_update_requested(&self) -> bool {
        self.core.store().take_clock_update()
    }

    /// fmi3ExitInitializationMode.
    pub fn exit_initialization_mode(&self) -> Result<(), Error> {
        self.plain(
            "fmi3ExitInitializationMode",
            self.api.fmi3ExitInitializationMode,
        )
    }

    /// Enter and exit initialization (no tolerance): ready to step (Co-Simulation) or to handle
    /// the initial event (Model Exchange), with the start values.
    pub fn initialize(&self, start: f64, stop: Option<f64>) -> Result<(), Error> {
        self.enter_initialization_mode(None, start, stop)?;
        self.exit_initialization_mode()
    }

    /// fmi3EnterEventMode.
    pub fn enter_event_mode(&self) -> Result<(), Error> {
        self.plain("fmi3EnterEventMode", self.api.fmi3EnterEventMode)
    }

    /// fmi3EnterStepMode (Co-Simulation, after an event).
    pub fn enter_step_mode(&self) -> Result<(), Error> {
        self.plain("fmi3EnterStepMode", self.api.fmi3EnterStepMode)
    }

    /// fmi3Terminate.
    pub fn terminate(&self) -> Result<(), Error> {
        self.plain("fmi3Terminate", self.api.fmi3Terminate)
    }

    /// fmi3Reset.
    pub fn reset(&self) -> Result<(), Error> {
        self.plain("fmi3Reset", self.api.fmi3Reset)
    }

    /// fmi3DoStep from `t` over `h` (noSetFMUStatePriorToCurrentPoint true).
    pub fn do_step(&self, t: f64, h: f64) -> Result<StepOutcome, Error> {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
        // SAFETY: a live instance and writable results.
        self.check("fmi3DoStep", || unsafe {
            (self.api.fmi3DoStep)(
                self.core.component,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        })?;
        Ok(StepOutcome {
            event_handling_needed: event,
            terminate_simulation: terminate,
            early_return: early,
            last_successful_time: last,
        })
    }

    /// fmi3UpdateDiscreteStates, one event iteration.
    pub fn update_discrete_states(&self) -> Result<DiscreteStatesUpdate, Error> {
        let mut flags = [false; 5];
        let mut next = 0.0;
        let [a, b, c, d, e] = &mut flags;
        // SAFETY: a live instance and writable results.
        self.check("fmi3UpdateDiscreteStates", || unsafe {
            (self.api.fmi3UpdateDiscreteStates)(self.core.component, a, b, c, d, e, &mut next)
        })?;
        Ok(DiscreteStatesUpdate {
            discrete_states_need_update: flags[0],
            terminate_simulation: flags[1],
            nominals_changed: flags[2],
            values_changed: flags[3],
            next_event_time: flags[4].then_some(next),
        })
    }

    /// fmi3SetFloat64 by value reference, each checked to be a Float64's.
    pub fn set_float64_refs(&self, refs: &[u32], values: &[f64]) -> Result<(), Error> {
        self.variables()
            .values("fmi3SetFloat64", refs, 0, values.len())?;
        // SAFETY: a live instance; each array holds the length passed with it.
        self.check("fmi3SetFloat64", || unsafe {
            (self.api.fmi3SetFloat64)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                values.as_ptr(),
                values.len(),
            )
        })
    }

    /// fmi3GetFloat64 by value reference into `out`, each checked to be a Float64's.
    pub fn get_float64_refs(&self, refs: &[u32], out: &mut [f64]) -> Result<(), Error> {
        self.variables()
            .values("fmi3GetFloat64", refs, 0, out.len())?;
        // SAFETY: a live instance; each array holds the length passed with it.
        self.check("fmi3GetFloat64", || unsafe {
            (self.api.fmi3GetFloat64)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        })
    }

    /// fmi3SetInt32 by value reference, each checked to be an Int32's.
    pub fn set_int32_refs(&self, refs: &[u32], values: &[i32]) -> Result<(), Error> {
        self.variables()
            .values("fmi3SetInt32", refs, 1, values.len())?;
        // SAFETY: a live instance; each array holds the length passed with it.
        self.check("fmi3SetInt32", || unsafe {
            (self.api.fmi3SetInt32)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                values.as_ptr(),
                values.len(),
            )
        })
    }

    /// fmi3GetInt32 by value reference into `out`, each checked to be an Int32's.
    pub fn get_int32_refs(&self, refs: &[u32], out: &mut [i32]) -> Result<(), Error> {
        self.variables()
            .values("fmi3GetInt32", refs, 1, out.len())?;
        // SAFETY: a live instance; each array holds the length passed with it.
        self.check("fmi3GetInt32", || unsafe {
            (self.api.fmi3GetInt32)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        })
    }

    /// fmi3SetInt64 by value reference, each checked to be an Enumeration's.
    pub fn set_enumeration_refs(&self, refs: &[u32], values: &[i64]) -> Result<(), Error> {
        self.variables()
            .values("fmi3SetInt64", refs, 4, values.len())?;
        // SAFETY: a live instance; each array holds the length passed with it.
        self.check("fmi3SetInt64", || unsafe {
            (self.api.fmi3SetInt64)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                values.as_ptr(),
                values.len(),
            )
        })
    }

    /// fmi3GetInt64 by value reference into `out`, each checked to be an Enumeration's.
    pub fn get_enumeration_refs(&self, refs: &[u32], out: &mut [i64]) -> Result<(), Error> {
        self.variables()
            .values("fmi3GetInt64", refs, 4, out.len())?;
        // SAFETY: a live instance; each array holds the length passed with it.
        self.check("fmi3GetInt64", || unsafe {
            (self.api.fmi3GetInt64)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        })
    }

    /// fmi3SetBoolean by value reference, each checked to be a Boolean's.
    pub fn set_boolean_refs(&self, refs: &[u32], values: &[bool]) -> Result<(), Error> {
        self.variables()
            .values("fmi3SetBoolean", refs, 2, values.len())?;
        // SAFETY: a live instance; each array holds the length passed with it (Rust's bool is C's).
        self.check("fmi3SetBoolean", || unsafe {
            (self.api.fmi3SetBoolean)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                values.as_ptr(),
                values.len(),
            )
        })
    }

    /// fmi3GetBoolean by value reference, each checked to be a Boolean's.
    pub fn get_boolean_refs(&self, refs: &[u32]) -> Result<Vec<bool>, Error> {
        let mut out = vec![false; self.variables().check(refs, 2)?];
        self.get_boolean_refs_into(refs, &mut out)?;
        Ok(out)
    }

    /// fmi3GetBoolean by value reference into `out`, its length the references' elements (no
    /// allocation once the thread has read as many before: for a master's inner loop).
    pub fn get_boolean_refs_into(&self, refs: &[u32], out: &mut [bool]) -> Result<(), Error> {
        let n = out.len();
        self.variables().values("fmi3GetBoolean", refs, 2, n)?;
        // Read as bytes: a C bool other than 0 or 1 would be undefined behaviour as a Rust bool.
        with_raw_booleans(n.div_ceil(std::mem::size_of::<c_int>()), |raw| {
            // SAFETY: the scratch buffer's words hold at least `n` bytes, and u8 has no alignment.
            let bytes = unsafe { std::slice::from_raw_parts_mut(raw.as_mut_ptr().cast::<u8>(), n) };
            // SAFETY: a live instance; each array holds the length passed with it of C's bool's
            // size.
            self.check("fmi3GetBoolean", || unsafe {
                (self.api.fmi3GetBoolean)(
                    self.core.component,
                    refs.as_ptr(),
                    refs.len(),
                    bytes.as_mut_ptr().cast(),
                    n,
                )
            })?;
            for (b, &x) in out.iter_mut().zip(bytes.iter()) {
                *b = x != 0;
            }
            Ok(())
        })
    }

    /// fmi3SetString by value reference, each checked to be a String's.
    pub fn set_string_refs(&self, refs: &[u32], values: &[&str]) -> Result<(), Error> {
        self.variables()
            .values("fmi3SetString", refs, 3, values.len())?;
        let owned = values
            .iter()
            .map(|v| c_string("the String value", v))
            .collect::<Result<Vec<_>, _>>()?;
        let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: a live instance; each array holds the length passed with it; the FMU copies the strings.
        self.check("fmi3SetString", || unsafe {
            (self.api.fmi3SetString)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                pointers.as_ptr(),
                pointers.len(),
            )
        })
    }

    /// fmi3GetString by value reference, each checked to be a String's.
    pub fn get_string_refs(&self, refs: &[u32]) -> Result<Vec<String>, Error> {
        let n = self.variables().check(refs, 3)?;
        let mut out: Vec<*const c_char> = vec![std::ptr::null(); n];
        // SAFETY: a live instance; each array holds the length passed with it.
        self.check("fmi3GetString", || unsafe {
            (self.api.fmi3GetString)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        })?;
        // SAFETY: the FMU's strings stay valid until its next call on this instance; copied now.
        Ok(out
            .into_iter()
            .map(|p| unsafe { text(p) }.unwrap_or_default())
            .collect())
    }

    /// fmi3SetFloat64 of named Float64 variables.
    pub fn set_float64(&self, values: &[(&str, f64)]) -> Result<(), Error> {
        let (refs, values) = split(&self.variables(), values, 0)?;
        self.set_float64_refs(&refs, &values)
    }

    /// fmi3GetFloat64 of named Float64 variables: their values in order, an array's elements in
    /// row-major order. A name may also be an element of an array, as FMI 2.0 would name it
    /// (`T[3]`, `A[2,1]`): the array is read and the element taken.
    pub fn get_float64(&self, names: &[&str]) -> Result<Vec<f64>, Error> {
        let variables = self.variables();
        if names.iter().all(|n| variables.has(n)) {
            let refs = variables.all_typed(names, 0)?;
            let mut out = vec![f64::NAN; variables.check(&refs, 0)?];
            self.get_float64_refs(&refs, &mut out)?;
            return Ok(out);
        }
        let mut out = vec![];
        for &name in names {
            match self.fmu.element(name) {
                Some((array, k)) if !variables.has(name) => {
                    out.push(self.float64_array(array)?[k]);
                }
                _ => out.extend(self.float64_array(name)?),
            }
        }
        Ok(out)
    }

    /// One Float64 by name.
    pub fn float64(&self, name: &str) -> Result<f64, Error> {
        let mut out = [f64::NAN];
        self.get_float64_refs(&[self.variables().scalar(name, 0)?], &mut out)?;
        Ok(out[0])
    }

    /// A Float64 array by name: its elements in row-major order.
    pub fn float64_array(&self, name: &str) -> Result<Vec<f64>, Error> {
        let (vr, n) = self.variables().array(name, 0)?;
        let mut out = vec![f64::NAN; n];
        self.get_float64_refs(&[vr], &mut out)?;
        Ok(out)
    }

    /// fmi3SetFloat64 of a whole Float64 array, its elements in row-major order.
    pub fn set_float64_array(&self, name: &str, values: &[f64]) -> Result<(), Error> {
        self.set_float64_refs(&[self.variables().typed(name, 0)?], values)
    }

    /// An Int32 array by name: its elements in row-major order.
    pub fn int32_array(&self, name: &str) -> Result<Vec<i32>, Error> {
        let (vr, n) = self.variables().array(name, 1)?;
        let mut out = vec![0; n];
        self.get_int32_refs(&[vr], &mut out)?;
        Ok(out)
    }

    /// fmi3SetInt32 of a whole Int32 array, its elements in row-major order.
    pub fn set_int32_array(&self, name: &str, values: &[i32]) -> Result<(), Error> {
        self.set_int32_refs(&[self.variables().typed(name, 1)?], values)
    }

    /// A Boolean array by name: its elements in row-major order.
    pub fn boolean_array(&self, name: &str) -> Result<Vec<bool>, Error> {
        self.get_boolean_refs(&[self.variables().typed(name, 2)?])
    }

    /// fmi3SetBoolean of a whole Boolean array, its elements in row-major order.
    pub fn set_boolean_array(&self, name: &str, values: &[bool]) -> Result<(), Error> {
        self.set_boolean_refs(&[self.variables().typed(name, 2)?], values)
    }

    /// fmi3SetInt32 of named Int32 variables.
    pub fn set_int32(&self, values: &[(&str, i32)]) -> Result<(), Error> {
        let (refs, values) = split(&self.variables(), values, 1)?;
        self.set_int32_refs(&refs, &values)
    }

    /// One Int32 by name.
    pub fn int32(&self, name: &str) -> Result<i32, Error> {
        let mut out = [0];
        self.get_int32_refs(&[self.variables().scalar(name, 1)?], &mut out)?;
        Ok(out[0])
    }

    /// fmi3SetInt64 of named Enumeration variables (the items' values).
    pub fn set_enumeration(&self, values: &[(&str, i64)]) -> Result<(), Error> {
        let (refs, values) = split(&self.variables(), values, 4)?;
        self.set_enumeration_refs(&refs, &values)
    }

    /// One Enumeration by name: its item's value.
    pub fn enumeration(&self, name: &str) -> Result<i64, Error> {
        let mut out = [0];
        self.get_enumeration_refs(&[self.variables().scalar(name, 4)?], &mut out)?;
        Ok(out[0])
    }

    /// fmi3SetBoolean of named Boolean variables.
    pub fn set_boolean(&self, values: &[(&str, bool)]) -> Result<(), Error> {
        let (refs, values) = split(&self.variables(), values, 2)?;
        self.set_boolean_refs(&refs, &values)
    }

    /// One Boolean by name.
    pub fn boolean(&self, name: &str) -> Result<bool, Error> {
        Ok(self.get_boolean_refs(&[self.variables().scalar(name, 2)?])?[0])
    }

    /// fmi3SetString of named String variables.
    pub fn set_string(&self, values: &[(&str, &str)]) -> Result<(), Error> {
        let (refs, values) = split(&self.variables(), values, 3)?;
        self.set_string_refs(&refs, &values)
    }

    /// One String by name.
    pub fn string(&self, name: &str) -> Result<String, Error> {
        Ok(self
            .get_string_refs(&[self.variables().scalar(name, 3)?])?
            .remove(0))
    }

    numeric_access! {
        Float32(f32, 5, fmi3GetFloat32, fmi3SetFloat32):
            get_float32_refs, set_float32_refs, get_float32, set_float32;
        Int8(i8, 6, fmi3GetInt8, fmi3SetInt8): get_int8_refs, set_int8_refs, get_int8, set_int8;
        UInt8(u8, 7, fmi3GetUInt8, fmi3SetUInt8):
            get_uint8_refs, set_uint8_refs, get_uint8, set_uint8;
        Int16(i16, 8, fmi3GetInt16, fmi3SetInt16):
            get_int16_refs, set_int16_refs, get_int16, set_int16;
        UInt16(u16, 9, fmi3GetUInt16, fmi3SetUInt16):
            get_uint16_refs, set_uint16_refs, get_uint16, set_uint16;
        UInt32(u32, 10, fmi3GetUInt32, fmi3SetUInt32):
            get_uint32_refs, set_uint32_refs, get_uint32, set_uint32;
        Int64(i64, 11, fmi3GetInt64, fmi3SetInt64):
            get_int64_refs, set_int64_refs, get_int64, set_int64;
        UInt64(u64, 12, fmi3GetUInt64, fmi3SetUInt64):
            get_uint64_refs, set_uint64_refs, get_uint64, set_uint64;
    }

    /// fmi3GetBinary by value reference, each checked to be a Binary's: a copy of each value's
    /// bytes (an array's elements in row-major order).
    pub fn get_binary_refs(&self, refs: &[u32]) -> Result<Vec<Vec<u8>>, Error> {
        let n = self.variables().check(refs, 13)?;
        let mut sizes = vec![0usize; n];
        let mut values: Vec<*const u8> = vec![std::ptr::null(); n];
        // SAFETY: a live instance; each array holds the length passed with it.
        self.check("fmi3GetBinary", || unsafe {
            (self.api.fmi3GetBinary)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                sizes.as_mut_ptr(),
                values.as_mut_ptr(),
                values.len(),
            )
        })?;
        sizes
            .iter()
            .zip(&values)
            .map(|(&size, &p)| match (p.is_null(), size) {
                (_, 0) => Ok(vec![]),
                // The FMU broke the call's contract: said so as the host's own log line.
                (true, _) => Err(Error::broken(
                    "fmi3GetBinary",
                    format!("the FMU gave a value of {size} bytes at NULL"),
                )),
                // SAFETY: the FMU's bytes stay valid until its next call on this instance (the
                // standard's rule for fmi3GetBinary); copied now.
                (false, _) => Ok(unsafe { std::slice::from_raw_parts(p, size) }.to_vec()),
            })
            .collect()
    }

    /// fmi3SetBinary by value reference, each checked to be a Binary's.
    pub fn set_binary_refs(&self, refs: &[u32], values: &[&[u8]]) -> Result<(), Error> {
        self.variables()
            .values("fmi3SetBinary", refs, 13, values.len())?;
        let sizes: Vec<usize> = values.iter().map(|v| v.len()).collect();
        let pointers: Vec<*const u8> = values.iter().map(|v| v.as_ptr()).collect();
        // SAFETY: a live instance; each array holds the length passed with it, each pointer its
        // size's bytes (the FMU copies them).
        self.check("fmi3SetBinary", || unsafe {
            (self.api.fmi3SetBinary)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                sizes.as_ptr(),
                pointers.as_ptr(),
                pointers.len(),
            )
        })
    }

    /// fmi3GetBinary of named Binary variables.
    pub fn get_binary(&self, names: &[&str]) -> Result<Vec<Vec<u8>>, Error> {
        self.get_binary_refs(&self.variables().all_typed(names, 13)?)
    }

    /// fmi3SetBinary of named Binary variables, a value each.
    pub fn set_binary(&self, values: &[(&str, &[u8])]) -> Result<(), Error> {
        let (refs, values) = split(&self.variables(), values, 13)?;
        self.set_binary_refs(&refs, &values)
    }

    /// fmi3GetFMUState: a copy of the instance's state.
    pub fn get_state(&self) -> Result<State<'_, 'a>, Error> {
        self.core.get_state()
    }

    /// fmi3SetFMUState: back to a state of this instance.
    pub fn set_state(&self, state: &State<'_, '_>) -> Result<(), Error> {
        self.core.set_state(state)
    }

    /// fmi3SerializedFMUStateSize and fmi3SerializeFMUState: the state's bytes.
    pub fn serialize(&self, state: &State<'_, '_>) -> Result<Vec<u8>, Error> {
        self.core.serialize(state)
    }

    /// fmi3DeserializeFMUState: a state of this instance from bytes that an instance of the same
    /// FMU serialized.
    pub fn deserialize(&self, bytes: &[u8]) -> Result<State<'_, 'a>, Error> {
        self.core.deserialize(bytes)
    }

    /// fmi3GetDirectionalDerivative: the derivatives of `unknowns` along `seed` over `knowns`
    /// (Float64s; an array stands for its elements in both, in row-major order).
    pub fn directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
    ) -> Result<Vec<f64>, Error> {
        let v = self.variables();
        v.values("fmi3GetDirectionalDerivative", knowns, 0, seed.len())?;
        let mut out = vec![f64::NAN; v.check(unknowns, 0)?];
        // SAFETY: a live instance; each array holds the length passed with it.
        self.check("fmi3GetDirectionalDerivative", || unsafe {
            (self.api.fmi3GetDirectionalDerivative)(
                self.core.component,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        })?;
        Ok(out)
    }

    /// Model Exchange: fmi3EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&self) -> Result<(), Error> {
        self.plain(
            "fmi3EnterContinuousTimeMode",
            self.api.fmi3EnterContinuousTimeMode,
        )
    }

    /// Model Exchange: fmi3CompletedIntegratorStep; gives (enter event mode, terminate).
    pub fn completed_integrator_step(&self, no_set_prior: bool) -> Result<(bool, bool), Error> {
        let (mut event, mut terminate) = (false, false);
        // SAFETY: a live instance and writable flags.
        self.check("fmi3CompletedIntegratorStep", || unsafe {
            (self.api.fmi3CompletedIntegratorStep)(
                self.core.component,
                no_set_prior,
                &mut event,
                &mut terminate,
            )
        })?;
        Ok((event, terminate))
    }

    /// Model Exchange: fmi3SetTime.
    pub fn set_time(&self, t: f64) -> Result<(), Error> {
        // SAFETY: a live instance.
        self.check("fmi3SetTime", || unsafe {
            (self.api.fmi3SetTime)(self.core.component, t)
        })
    }

    /// Model Exchange: fmi3SetContinuousStates.
    pub fn set_continuous_states(&self, x: &[f64]) -> Result<(), Error> {
        self.core.set_array(
            "fmi3SetContinuousStates",
            self.api.fmi3SetContinuousStates,
            x,
        )
    }

    fn array(&self, call: &'static str, f: RealArray, out: &mut [f64]) -> Result<(), Error> {
        self.core.array(call, f, out)
    }

    /// Model Exchange: fmi3GetContinuousStates into `out`.
    pub fn get_continuous_states(&self, out: &mut [f64]) -> Result<(), Error> {
        self.array(
            "fmi3GetContinuousStates",
            self.api.fmi3GetContinuousStates,
            out,
        )
    }

    /// Model Exchange: fmi3GetContinuousStateDerivatives into `out`.
    pub fn get_derivatives(&self, out: &mut [f64]) -> Result<(), Error> {
        self.array(
            "fmi3GetContinuousStateDerivatives",
            self.api.fmi3GetContinuousStateDerivatives,
            out,
        )
    }

    /// Model Exchange: fmi3GetEventIndicators into `out`.
    pub fn get_event_indicators(&self, out: &mut [f64]) -> Result<(), Error> {
        self.array(
            "fmi3GetEventIndicators",
            self.api.fmi3GetEventIndicators,
            out,
        )
    }

    /// Model Exchange: fmi3GetNominalsOfContinuousStates into `out`.
    pub fn get_nominals_of_continuous_states(&self, out: &mut [f64]) -> Result<(), Error> {
        self.array(
            "fmi3GetNominalsOfContinuousStates",
            self.api.fmi3GetNominalsOfContinuousStates,
            out,
        )
    }

    fn count(
        &self,
        call: &'static str,
        f: unsafe extern "C" fn(fmi3Instance, *mut usize) -> fmi3Status,
    ) -> Result<usize, Error> {
        let mut n = 0;
        // SAFETY: a live instance and a writable count.
        self.check(call, || unsafe { f(self.core.component, &mut n) })?;
        Ok(n)
    }

    /// Model Exchange: fmi3GetNumberOfContinuousStates.
    pub fn number_of_continuous_states(&self) -> Result<usize, Error> {
        self.count(
            "fmi3GetNumberOfContinuousStates",
            self.api.fmi3GetNumberOfContinuousStates,
        )
    }

    /// Model Exchange: fmi3GetNumberOfEventIndicators.
    pub fn number_of_event_indicators(&self) -> Result<usize, Error> {
        self.count(
            "fmi3GetNumberOfEventIndicators",
            self.api.fmi3GetNumberOfEventIndicators,
        )
    }
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("fmi3::Fmu")
            .field("model", &self.description.model_name)
            .field("dir", &self.dir())
            .finish_non_exhaustive()
    }
}

impl std::fmt::Debug for Instance<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("fmi3::Instance")
            .field("model", &self.fmu.description.model_name)
            .field("interface", &self.interface)
            .finish_non_exhaustive()
    }
}

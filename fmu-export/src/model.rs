//! What a model provides to be exported: one table of variables, and a few hooks.

use model_description::{Causality, DependencyKind, Initial, Variability};
use std::fmt;
use std::path::Path;

/// An error of the model, in words that name the value and the rule it broke.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelError(pub String);

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ModelError {}

impl ModelError {
    /// From any displayable error.
    pub fn from_display(e: impl fmt::Display) -> Self {
        ModelError(e.to_string())
    }
}

/// Result of a model hook.
pub type ModelResult<T = ()> = Result<T, ModelError>;

/// The most passes of the model's event handling at one instant (see [`settle_events`]).
pub const MAX_EVENT_ITERATIONS: usize = 100;

/// The event iteration at the instant `time`: calls `handle`, one pass of the model's event
/// handling that says whether it changed anything, until a pass changes nothing. Every event of
/// every interface goes through here (the end of a Co-Simulation initialization, a crossing inside
/// a step, a Model Exchange host's event mode), so that both interfaces continue from the same
/// state. Returns whether any pass changed something; a model still changing after
/// [`MAX_EVENT_ITERATIONS`] passes is refused.
pub fn settle_events(
    time: f64,
    mut handle: impl FnMut() -> ModelResult<bool>,
) -> ModelResult<bool> {
    let mut changed = false;
    for _ in 0..MAX_EVENT_ITERATIONS {
        if !handle()? {
            return Ok(changed);
        }
        changed = true;
    }
    Err(ModelError(format!(
        "the event iteration at t = {time} does not settle: the model's event handling \
         (Continuous::on_event, FmuModel::event_update) still changed something on each of its \
         {MAX_EVENT_ITERATIONS} passes; its switching conditions send it back and forth at one \
         instant (a hysteresis whose switch-on level is above its switch-off level?)"
    )))
}

/// The instant a model gave as its next time event at `time` ([`FmuModel::next_time_event`]),
/// checked: a finite instant later than `time`. One at or before it would hold the host (or the
/// built-in solver) at the present instant for ever: the model's event handling did not move it on.
#[inline]
pub fn next_time_event(time: f64, next: Option<f64>) -> ModelResult<Option<f64>> {
    match next {
        Some(at) if !(at.is_finite() && at > time) => Err(ModelError(format!(
            "the model's next time event is at t = {at}, given at t = {time}: a time event must be \
             a finite instant later than the present one (the model's event handling must move it \
             on past each time event it handled; None when there is none)"
        ))),
        next => Ok(next),
    }
}

/// How a variable's value is read and written. The setter, where there is one, validates the value
/// and may refuse it; the exporter has already checked that the variable may be set now.
pub enum Value<M> {
    /// A Real, with its unit (declared automatically in UnitDefinitions).
    Real {
        /// Unit, in the Modelica/FMI unit syntax (`"N.s/m"`, `"W/(m2.K)"`, `"degC"`); `"1"` for
        /// dimensionless. See [`model_description::units`].
        unit: &'static str,
        /// The unit a tool shows the value in by default (`"degC"` of `"K"`, `"bar"` of `"Pa"`):
        /// declared as a DisplayUnit of `unit`, which it must convert to.
        display_unit: Option<&'static str>,
        /// Start value.
        start: Option<f64>,
        /// Lower bound, enforced on set.
        min: Option<f64>,
        /// The lower bound itself is refused (a mass > 0), not allowed (a damping >= 0). FMI's
        /// `min` attribute has no such flag: the documentation page and the set checks have it.
        min_exclusive: bool,
        /// Upper bound, enforced on set.
        max: Option<f64>,
        /// Typical magnitude (the `nominal` attribute; for a state, what a solver scales its error
        /// by). `None` is the standard's default, 1.
        nominal: Option<f64>,
        /// Reads the value.
        get: fn(&M) -> f64,
        /// Writes the value.
        set: Option<fn(&mut M, f64) -> ModelResult>,
    },
    /// An Integer, or an enumeration's value (an Integer at FMI 2.0's C ABI, an Int64 at FMI
    /// 3.0's).
    Integer {
        /// The enumeration whose items are the only values, for an enumeration variable.
        enumeration: Option<&'static EnumType>,
        /// Start value.
        start: Option<i32>,
        /// Lower bound, enforced on set.
        min: Option<i32>,
        /// Upper bound, enforced on set.
        max: Option<i32>,
        /// Reads the value.
        get: fn(&M) -> i32,
        /// Writes the value.
        set: Option<fn(&mut M, i32) -> ModelResult>,
    },
    /// A Boolean.
    Boolean {
        /// Start value.
        start: Option<bool>,
        /// Reads the value.
        get: fn(&M) -> bool,
        /// Writes the value.
        set: Option<fn(&mut M, bool) -> ModelResult>,
    },
    /// A String.
    String {
        /// Start value.
        start: Option<&'static str>,
        /// Reads the value.
        get: fn(&M) -> String,
        /// Writes the value.
        set: Option<fn(&mut M, &str) -> ModelResult>,
    },
}

/// An enumeration type: FMI 2.0's `SimpleType` with an `Enumeration`, FMI 3.0's
/// `EnumerationType`.
#[derive(Debug, PartialEq, Eq)]
pub struct EnumType {
    /// Its name, the `declaredType` of its variables.
    pub name: &'static str,
    /// What it is.
    pub description: &'static str,
    /// The items, in declaration order.
    pub items: &'static [EnumItem],
}

/// One item of an [`EnumType`].
#[derive(Debug, PartialEq, Eq)]
pub struct EnumItem {
    /// Its name.
    pub name: &'static str,
    /// Its value at the C ABI.
    pub value: i32,
    /// What it means.
    pub description: &'static str,
}

impl EnumType {
    /// The item of value `value`.
    pub fn item(&self, value: i32) -> Option<&EnumItem> {
        self.items.iter().find(|i| i.value == value)
    }

    /// The items as a message lists them: `Off = 1, Heat = 2`.
    pub fn listing(&self) -> String {
        let items: Vec<String> = self
            .items
            .iter()
            .map(|i| format!("{} = {}", i.name, i.value))
            .collect();
        items.join(", ")
    }
}

/// A Rust enum that is an FMI enumeration: `#[derive(FmuEnum)]` on a fieldless enum writes it.
/// A field of such a type is an Enumeration variable.
#[diagnostic::on_unimplemented(
    message = "`{Self}` is not a type a variable can have",
    label = "not f64, i32, bool, String or an enum with #[derive(FmuEnum)]",
    note = "a variable is an f64 (Real), i32 (Integer), bool (Boolean), String (String), or a \
            fieldless enum with #[derive(FmuEnum)] (Enumeration)"
)]
pub trait FmuEnum: Copy + 'static {
    /// The type, with its items.
    const TYPE: &'static EnumType;
    /// The first item: a field's start when it is given none.
    const FIRST: Self;
    /// The item's value.
    fn to_value(self) -> i32;
    /// The item of value `value`.
    fn from_value(value: i32) -> Option<Self>;
}

/// The lower limit of a Real parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Lower {
    /// Any finite value.
    Unbounded,
    /// The value or more (a damping: >= 0).
    AtLeast(f64),
    /// More than the value (a mass: > 0).
    Above(f64),
}

/// The FMI base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BaseType {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
    /// fmi2String.
    String,
    /// FMI 3.0's Enumeration (fmi3Int64 at the C ABI). FMI 2.0 has no such base type: there an
    /// enumeration is an fmi2Integer, numbered with the Integers.
    Enumeration,
}

impl BaseType {
    /// Every base type, in the order of their discriminants.
    pub const ALL: [BaseType; 5] = [
        BaseType::Real,
        BaseType::Integer,
        BaseType::Boolean,
        BaseType::String,
        BaseType::Enumeration,
    ];

    /// The FMI 3.0 name of the type: fmi2Real is Float64 there, fmi2Integer Int32.
    pub const fn fmi3_name(self) -> &'static str {
        match self {
            BaseType::Real => "Float64",
            BaseType::Integer => "Int32",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
            BaseType::Enumeration => "Enumeration",
        }
    }
}

impl<M> Value<M> {
    /// The type of its FMI 3.0 element: the base type, or Enumeration.
    pub fn fmi3_type(&self) -> BaseType {
        match self {
            Value::Integer {
                enumeration: Some(_),
                ..
            } => BaseType::Enumeration,
            _ => self.base_type(),
        }
    }

    /// The base type (FMI 2.0's: an enumeration is an Integer).
    pub fn base_type(&self) -> BaseType {
        match self {
            Value::Real { .. } => BaseType::Real,
            Value::Integer { .. } => BaseType::Integer,
            Value::Boolean { .. } => BaseType::Boolean,
            Value::String { .. } => BaseType::String,
        }
    }

    /// The present value in `m`, written as a log line shows values (strings quoted).
    pub fn present(&self, m: &M) -> String {
        match self {
            Value::Real { get, .. } => format!("{:?}", get(m)),
            Value::Integer { get, .. } => format!("{:?}", get(m)),
            Value::Boolean { get, .. } => format!("{:?}", get(m)),
            Value::String { get, .. } => format!("{:?}", get(m)),
        }
    }

    /// Whether the model can write this variable at all.
    pub fn has_setter(&self) -> bool {
        match self {
            Value::Real { set, .. } => set.is_some(),
            Value::Integer { set, .. } => set.is_some(),
            Value::Boolean { set, .. } => set.is_some(),
            Value::String { set, .. } => set.is_some(),
        }
    }
}

/// One row of the variable table: everything the exporter, the modelDescription and the
/// documentation need to know about a variable.
pub struct Variable<M> {
    /// Unique structured name, e.g. `hub.z`.
    pub name: &'static str,
    /// What it means, with the sign convention where there is one.
    pub description: &'static str,
    /// FMI causality.
    pub causality: Causality,
    /// FMI variability.
    pub variability: Variability,
    /// FMI initial, only where it differs from the default.
    pub initial: Option<Initial>,
    /// Type, start, bounds and accessors.
    pub value: Value<M>,
    /// What the value is computed from, by name: inputs, continuous states and parameters, each with
    /// the kind of dependency (how a Real known enters: constant, fixed, tunable or discrete factor;
    /// `Dependent` otherwise). Outputs and state derivatives list what they depend on directly;
    /// ModelStructure takes the inputs and states for Outputs and Derivatives, and the inputs,
    /// states and parameters with `initial = exact` for InitialUnknowns. Calculated parameters list
    /// the parameters they are computed from.
    pub depends_on: &'static [(&'static str, DependencyKind)],
    /// For a state derivative: the name of the continuous state it is the derivative of (that
    /// state's row gets no entry here). The rows with this set define the states, in table order.
    pub derivative_of: Option<&'static str>,
}

impl<M> Variable<M> {
    /// A computed Real with no start, bounds or nominal: an output, a local (with `derivative_of`,
    /// a state derivative) or a calculated parameter, read by `get`.
    #[allow(clippy::too_many_arguments)]
    pub fn computed(
        name: &'static str,
        description: &'static str,
        causality: Causality,
        variability: Variability,
        unit: &'static str,
        get: fn(&M) -> f64,
        depends_on: &'static [(&'static str, DependencyKind)],
        derivative_of: Option<&'static str>,
    ) -> Self {
        let row = (name, description, causality, variability, None);
        Self::real(
            row,
            unit,
            (None, None, None),
            get,
            None,
            depends_on,
            derivative_of,
        )
    }

    /// A Real parameter stored by the model (fixed or tunable), with its start value and lower bound.
    #[allow(clippy::too_many_arguments)]
    pub fn real_parameter(
        name: &'static str,
        description: &'static str,
        variability: Variability,
        unit: &'static str,
        start: f64,
        lower: Lower,
        get: fn(&M) -> f64,
        set: fn(&mut M, f64) -> ModelResult,
    ) -> Self {
        let (min, exclusive) = match lower {
            Lower::Unbounded => (None, false),
            Lower::AtLeast(m) => (Some(m), false),
            Lower::Above(m) => (Some(m), true),
        };
        let row = (name, description, Causality::Parameter, variability, None);
        let mut row = Self::real(
            row,
            unit,
            (Some(start), min, None),
            get,
            Some(set),
            &[],
            None,
        );
        if let Value::Real { min_exclusive, .. } = &mut row.value {
            *min_exclusive = exclusive;
        }
        row
    }

    /// A continuous Real input with its start value.
    pub fn real_input(
        name: &'static str,
        description: &'static str,
        unit: &'static str,
        start: f64,
        get: fn(&M) -> f64,
        set: fn(&mut M, f64) -> ModelResult,
    ) -> Self {
        let row = (
            name,
            description,
            Causality::Input,
            Variability::Continuous,
            None,
        );
        Self::real(
            row,
            unit,
            (Some(start), None, None),
            get,
            Some(set),
            &[],
            None,
        )
    }

    /// A continuous state exposed as an output: `initial = exact` at `start`, settable before
    /// initialization ends and by a Model Exchange solver; `depends_on` is usually the row itself.
    #[allow(clippy::too_many_arguments)]
    pub fn state(
        name: &'static str,
        description: &'static str,
        unit: &'static str,
        start: f64,
        nominal: f64,
        get: fn(&M) -> f64,
        set: fn(&mut M, f64) -> ModelResult,
        depends_on: &'static [(&'static str, DependencyKind)],
    ) -> Self {
        let exact = Some(Initial::Exact);
        let row = (
            name,
            description,
            Causality::Output,
            Variability::Continuous,
            exact,
        );
        let numbers = (Some(start), None, Some(nominal));
        Self::real(row, unit, numbers, get, Some(set), depends_on, None)
    }

    /// The one Real row the constructors above make: `row` is name, description, causality,
    /// variability and initial; `numbers` are start, min and nominal (no row here has a max).
    fn real(
        (name, description, causality, variability, initial): (
            &'static str,
            &'static str,
            Causality,
            Variability,
            Option<Initial>,
        ),
        unit: &'static str,
        (start, min, nominal): (Option<f64>, Option<f64>, Option<f64>),
        get: fn(&M) -> f64,
        set: Option<fn(&mut M, f64) -> ModelResult>,
        depends_on: &'static [(&'static str, DependencyKind)],
        derivative_of: Option<&'static str>,
    ) -> Self {
        Variable {
            name,
            description,
            causality,
            variability,
            initial,
            value: Value::Real {
                unit,
                display_unit: None,
                start,
                min,
                min_exclusive: false,
                max: None,
                nominal,
                get,
                set,
            },
            depends_on,
            derivative_of,
        }
    }

    /// Its `initial`: the one given, else the standard's default for its causality and variability
    /// (`None` for inputs and the independent variable).
    pub fn effective_initial(&self) -> Option<Initial> {
        self.initial
            .or_else(|| model_description::rules::default_initial(self.causality, self.variability))
    }
}

/// A suggested experiment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    /// Start time, s.
    pub start_time: f64,
    /// Stop time, s.
    pub stop_time: f64,
    /// Communication step, s.
    pub step_size: f64,
    /// The relative tolerance a solver inside the FMU uses unless fmi2SetupExperiment gives one;
    /// `None` for a model without one (an exact stepper).
    pub tolerance: Option<f64>,
}

/// Static facts of a model.
pub struct ModelInfo<M> {
    /// Model name (modelDescription modelName).
    pub model_name: &'static str,
    /// Model identifier: the binary's name.
    pub model_identifier: &'static str,
    /// One-line description.
    pub description: &'static str,
    /// Author.
    pub author: &'static str,
    /// Model version.
    pub version: &'static str,
    /// The suggested experiment.
    pub default_experiment: Experiment,
    /// The variable table, in the order of ModelVariables.
    pub variables: Vec<Variable<M>>,
    /// Model-specific documentation: an HTML fragment (the model, its equations, how to use it) put
    /// into documentation/index.html before the generated variable table.
    pub documentation_html: &'static str,
    /// What the model offers beyond plain stepping.
    pub capabilities: Capabilities,
    /// What the exporter derives from this table once (the description, its GUID, the lookups).
    pub derived: crate::describe::DerivedCache,
}

/// What a model offers beyond plain Co-Simulation stepping.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Capabilities {
    /// Number of event indicators ([`FmuModel::event_indicator`]) for Model Exchange.
    pub event_indicators: usize,
    /// [`FmuModel::partial_derivative`] is exact for every output and state derivative with
    /// respect to every continuous state and Real input: `providesDirectionalDerivative`.
    pub directional_derivatives: bool,
    /// [`FmuModel::do_step`] ramps the continuous Real inputs with the rates it is given:
    /// `canInterpolateInputs` (first order).
    pub interpolates_inputs: bool,
    /// [`FmuModel::output_rate`] gives the first time derivative of every continuous output:
    /// `maxOutputDerivativeOrder` 1.
    pub output_derivatives: bool,
    /// [`FmuModel::solve_step`] reports what its solver did: the log category logSolver.
    pub solver_statistics: bool,
}

/// What a solver did over one communication step (for the log category logSolver).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SolverStatistics {
    /// Steps the error control accepted.
    pub accepted_steps: u32,
    /// Steps it rejected and retried smaller.
    pub rejected_steps: u32,
    /// Evaluations of the right-hand side.
    pub evaluations: u32,
    /// State events located inside the step.
    pub events: u32,
}

impl fmt::Display for SolverStatistics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} steps accepted, {} rejected, {} evaluations of the derivatives, {} events located",
            self.accepted_steps, self.rejected_steps, self.evaluations, self.events
        )
    }
}

/// What a model's solver carries from one Co-Simulation step to the next: kept by the instance
/// (and in its FMU states, so that a restored state continues bit for bit), not by the model. The
/// instance forgets it where the integration must start afresh: a parameter, discrete input or
/// state set, a reset, the end of initialization; a continuous input set leaves the step size
/// (the error control still holds it to the tolerance) but not the derivative, which it changed.
#[derive(Default)]
pub struct SolverMemory {
    /// The step size the controller proposed at the end of the last step (none: start afresh),
    /// kept as what it comes from until it is needed ([`crate::derive::Proposal`]).
    pub next_step: crate::derive::Proposal,
    /// The state derivatives at the point the last step reached (Dormand-Prince's first stage of
    /// the next step: first same as last), when `derivative_valid`. Its buffer is kept, so that
    /// carrying it allocates nothing after the first step.
    pub derivative: Vec<f64>,
    /// Nothing the derivatives depend on was set since the last step ended: `derivative`, when
    /// it holds one, is the one at the present point, and `implicit` may go on from here.
    pub derivative_valid: bool,
    /// Radau IIA's integration as it reached the present point (its step size, Jacobian,
    /// decompositions and collocation polynomial), to go on from when `derivative_valid`. An FMU
    /// state keeps a copy, and a serialized one its numbers.
    pub implicit: Option<Box<dyn CarriedIntegration>>,
    /// What the solver did over the last step. Left here, not returned: read right after the
    /// call as a whole, its parts would still be on their way to memory (on x86_64, a wait of
    /// some 15 cycles a step).
    pub last_step: SolverStatistics,
}

/// A solver's integration kept from one step to the next ([`SolverMemory::implicit`]). The memory
/// knows no state count: the solver downcasts it to its own type.
pub trait CarriedIntegration: std::any::Any + Send {
    /// A copy, boxed (for an FMU state).
    fn boxed_clone(&self) -> Box<dyn CarriedIntegration>;
    /// Its numbers, for a serialized FMU state, which restores them as a [`SavedIntegration`]
    /// for the solver to read back.
    fn words(&self) -> Vec<f64>;
}

/// A carried integration as a deserialized FMU state holds it, until the solver reads it back.
#[derive(Clone, Debug)]
pub struct SavedIntegration(pub Vec<f64>);

impl CarriedIntegration for SavedIntegration {
    fn boxed_clone(&self) -> Box<dyn CarriedIntegration> {
        Box::new(self.clone())
    }
    fn words(&self) -> Vec<f64> {
        self.0.clone()
    }
}

impl Clone for SolverMemory {
    fn clone(&self) -> Self {
        SolverMemory {
            next_step: self.next_step,
            derivative: self.derivative.clone(),
            derivative_valid: self.derivative_valid,
            implicit: self.implicit.as_ref().map(|c| c.boxed_clone()),
            last_step: self.last_step,
        }
    }
}

impl std::fmt::Debug for SolverMemory {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SolverMemory")
            .field("next_step", &self.next_step)
            .field("derivative", &self.derivative)
            .field("derivative_valid", &self.derivative_valid)
            .field("implicit", &self.implicit.is_some())
            .field("last_step", &self.last_step)
            .finish()
    }
}

impl SolverMemory {
    /// Starts the next step afresh.
    pub fn forget(&mut self) {
        self.next_step = crate::derive::Proposal::Afresh;
        self.derivative_valid = false;
        self.implicit = None;
    }
}

/// A value built once per loaded binary, such as a model's [`ModelInfo`], and freed when the
/// binary is unloaded (see [`crate::abi::keep_until_unload`]).
pub struct Once<T: 'static>(std::sync::OnceLock<&'static T>);

impl<T: Send + Sync + 'static> Once<T> {
    /// Empty.
    pub const fn new() -> Self {
        Once(std::sync::OnceLock::new())
    }

    /// The value, built by `f` on first use.
    pub fn get_or_init(&'static self, f: impl FnOnce() -> T) -> &'static T {
        self.0.get_or_init(|| crate::abi::keep_until_unload(f()))
    }
}

impl<T: Send + Sync + 'static> Default for Once<T> {
    fn default() -> Self {
        Self::new()
    }
}

/// A model the exporter can turn into an FMU.
pub trait FmuModel: Clone + Sized + 'static {
    /// The model's static facts; built once.
    fn info() -> &'static ModelInfo<Self>;

    /// Whether the model reads the FMU's resources folder. Where it does not (the derive's models),
    /// instantiation does not ask the file system whether the host's folder exists, which is the
    /// largest part of a process's first fmi2Instantiate after the code's first faults (some
    /// 10 us here), and [`Self::instantiate`] and [`Self::restore`] get None.
    const READS_RESOURCES: bool = true;

    /// A new model with every variable at its start value. `resources` is the FMU's resources
    /// folder, when the host gave one that exists (and the model [reads
    /// one](Self::READS_RESOURCES)).
    fn instantiate(resources: Option<&Path>) -> ModelResult<Self>;

    /// Brings computed values up to date after parameters or discrete inputs were set (called, when
    /// one was, before values are read and before a step, and always at the end of initialization).
    /// Continuous inputs do not call for it: the model reads them as they are. Refuses inconsistent
    /// parameters.
    fn update(&mut self) -> ModelResult;

    /// Advances the model from `time` by `step` seconds, with the inputs as set. `input_rates[i]`
    /// is the time derivative of the `i`-th continuous Real input (in table order) over the step,
    /// all zero unless the host set them and [`Capabilities::interpolates_inputs`] is declared:
    /// input `i` is then `value + input_rates[i] (t - time)`.
    fn do_step(&mut self, time: f64, step: f64, input_rates: &[f64]) -> ModelResult;

    /// [`FmuModel::do_step`] for a model stepped by a solver: `tolerance` is the relative
    /// tolerance fmi2SetupExperiment defined, if it did. `memory` is what the solver keeps from
    /// the last step ([`SolverMemory`]); the solver leaves in its `last_step` what it did (logged
    /// under logSolver when [`Capabilities::solver_statistics`] is declared). The exporter steps
    /// through this; the default is `do_step`, for models with no solver.
    fn solve_step(
        &mut self,
        time: f64,
        step: f64,
        input_rates: &[f64],
        tolerance: Option<f64>,
        memory: &mut SolverMemory,
    ) -> ModelResult {
        let _ = (tolerance, memory);
        self.do_step(time, step, input_rates)
    }

    /// The FMU's time is now `time` (fmi2SetupExperiment's start, fmi2SetTime, the end of a
    /// Co-Simulation step, fmi2Reset), for a model whose equations depend on it. Nothing by
    /// default.
    fn set_time(&mut self, _time: f64) {}

    /// The `i`-th event indicator at the present state and inputs (Model Exchange): a function
    /// whose sign change marks an event. Called for `i` below [`Capabilities::event_indicators`].
    fn event_indicator(&self, _i: usize) -> f64 {
        f64::NAN
    }

    /// An event at `time`: the end of initialization (in both interfaces: a Co-Simulation
    /// instance runs it inside fmi2ExitInitializationMode, a Model Exchange host through
    /// fmi2NewDiscreteStates), or, in Model Exchange, a state, time or input event the host
    /// handles. The model resets its states and discrete values where its own conditions say so,
    /// and returns whether it changed anything; the exporter calls it again until it changes
    /// nothing ([`settle_events`]), so it must act only where its conditions hold. The models
    /// without events keep the default: nothing changes.
    fn event_update(&mut self, _time: f64) -> ModelResult<bool> {
        Ok(false)
    }

    /// The instant of the model's next time event after `time`, if it has one: a Model Exchange
    /// host is told it when an event iteration ends (nextEventTime) and calls
    /// [`FmuModel::event_update`] there; a model stepped by the built-in solver lands on it inside
    /// a Co-Simulation step. It must be later than `time`, and `event_update` at it must move it on
    /// (an instant not later than `time` is refused). None by default.
    fn next_time_event(&self, _time: f64) -> Option<f64> {
        None
    }

    /// The exact partial derivative of the variable in table row `unknown` (an output or a state
    /// derivative) with respect to the one in row `known` (a continuous state or a Real input), at
    /// the present state and inputs. Called only when [`Capabilities::directional_derivatives`]
    /// is declared.
    fn partial_derivative(&self, _unknown: usize, _known: usize) -> f64 {
        f64::NAN
    }

    /// The first time derivative of the output in table row `output`, with the continuous Real
    /// inputs changing at `input_rates` (as in [`FmuModel::do_step`]). Called only when
    /// [`Capabilities::output_derivatives`] is declared.
    fn output_rate(&self, _output: usize, _input_rates: &[f64]) -> f64 {
        f64::NAN
    }

    /// Writes everything needed to continue exactly from here (parameters, inputs, states).
    fn save(&self, out: &mut crate::bytes::Writer);

    /// Reads what [`FmuModel::save`] wrote, validating every value; on error nothing is changed.
    fn restore(
        reader: &mut crate::bytes::Reader<'_>,
        resources: Option<&Path>,
    ) -> ModelResult<Self>;
}

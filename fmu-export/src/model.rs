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

/// How a variable's value is read and written. The setter, where there is one, validates the value
/// and may refuse it; the exporter has already checked that the variable may be set now.
pub enum Value<M> {
    /// A Real, with its unit (declared automatically in UnitDefinitions).
    Real {
        /// Unit name, e.g. `"N.s/m"`; `"1"` for dimensionless.
        unit: &'static str,
        /// Start value.
        start: Option<f64>,
        /// Lower bound, enforced on set.
        min: Option<f64>,
        /// Upper bound, enforced on set.
        max: Option<f64>,
        /// Reads the value.
        get: fn(&M) -> f64,
        /// Writes the value.
        set: Option<fn(&mut M, f64) -> ModelResult>,
    },
    /// An Integer.
    Integer {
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
}

impl<M> Value<M> {
    /// The base type.
    pub fn base_type(&self) -> BaseType {
        match self {
            Value::Real { .. } => BaseType::Real,
            Value::Integer { .. } => BaseType::Integer,
            Value::Boolean { .. } => BaseType::Boolean,
            Value::String { .. } => BaseType::String,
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
    /// For outputs: the inputs (by name) it depends on directly, with the kind of dependency. An
    /// output whose value at a time does not change when an input is set there depends on none.
    pub direct_inputs: &'static [(&'static str, DependencyKind)],
}

impl<M> Variable<M> {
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
    /// What the exporter derives from this table once (the description, its GUID, the lookups).
    pub derived: crate::describe::DerivedCache,
}

/// A model the exporter can turn into an FMU.
pub trait FmuModel: Clone + Sized + 'static {
    /// The model's static facts; built once.
    fn info() -> &'static ModelInfo<Self>;

    /// A new model with every variable at its start value. `resources` is the FMU's resources
    /// folder, when the host gave one.
    fn instantiate(resources: Option<&Path>) -> ModelResult<Self>;

    /// Brings computed values up to date after parameters or discrete inputs were set (called, when
    /// one was, before values are read and before a step, and always at the end of initialization).
    /// Continuous inputs do not call for it: the model reads them as they are. Refuses inconsistent
    /// parameters.
    fn update(&mut self) -> ModelResult;

    /// Advances the model from `time` by `step` seconds, with the inputs as set.
    fn do_step(&mut self, time: f64, step: f64) -> ModelResult;

    /// Writes everything needed to continue exactly from here (parameters, inputs, states).
    fn save(&self, out: &mut crate::bytes::Writer);

    /// Reads what [`FmuModel::save`] wrote, validating every value; on error nothing is changed.
    fn restore(
        reader: &mut crate::bytes::Reader<'_>,
        resources: Option<&Path>,
    ) -> ModelResult<Self>;
}

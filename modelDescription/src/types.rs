//! The FMI 2.0 modelDescription vocabulary as serde types. Field order follows the XSD sequence, so
//! the serialized XML is schema-ordered. Attributes are the fields renamed `@...`.

#[cfg(feature = "read")]
use serde::{Deserialize, Deserializer};
use serde::{Serialize, Serializer};

/// `fmiModelDescription`, the root element.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
#[serde(rename = "fmiModelDescription")]
pub struct ModelDescription {
    /// Always "2.0".
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    /// The model's name.
    #[serde(rename = "@modelName")]
    pub model_name: String,
    /// The GUID the binary checks in fmi2Instantiate.
    #[serde(rename = "@guid")]
    pub guid: String,
    /// One line about the model.
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    /// Who wrote the model.
    #[serde(rename = "@author", default, skip_serializing_if = "Option::is_none")]
    pub author: Option<String>,
    /// The model's version.
    #[serde(rename = "@version", default, skip_serializing_if = "Option::is_none")]
    pub version: Option<String>,
    /// The tool that wrote this file.
    #[serde(
        rename = "@generationTool",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub generation_tool: Option<String>,
    /// `flat` or `structured`.
    #[serde(
        rename = "@variableNamingConvention",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub variable_naming_convention: Option<NamingConvention>,
    /// Number of event indicators (Model Exchange).
    #[serde(
        rename = "@numberOfEventIndicators",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub number_of_event_indicators: Option<u32>,
    /// Model Exchange capabilities, if the FMU provides that interface.
    #[serde(
        rename = "ModelExchange",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub model_exchange: Option<ModelExchange>,
    /// Co-Simulation capabilities, if the FMU provides that interface.
    #[serde(
        rename = "CoSimulation",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub co_simulation: Option<CoSimulation>,
    /// Units used by the variables.
    #[serde(
        rename = "UnitDefinitions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub unit_definitions: Option<UnitDefinitions>,
    /// Types the variables declare (`declaredType`): the enumerations.
    #[serde(
        rename = "TypeDefinitions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub type_definitions: Option<TypeDefinitions>,
    /// Log categories accepted by fmi2SetDebugLogging.
    #[serde(
        rename = "LogCategories",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub log_categories: Option<LogCategories>,
    /// Suggested experiment.
    #[serde(
        rename = "DefaultExperiment",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub default_experiment: Option<DefaultExperiment>,
    /// The variables, in index order (index = position + 1).
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables,
    /// Outputs, derivatives and initial unknowns by index.
    #[serde(rename = "ModelStructure")]
    pub model_structure: ModelStructure,
    /// The vendor annotations of the model and of its variables, as their XML: read by
    /// [`crate::from_xml`] and written back by [`crate::to_xml`].
    #[serde(skip)]
    pub annotations: crate::annotations::Annotations,
}

/// Variable naming convention.
#[derive(Serialize, Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
#[serde(rename_all = "camelCase")]
pub enum NamingConvention {
    /// Any name.
    Flat,
    /// `a.b`, `a[1]`, `der(x)`.
    Structured,
}

// The capability flags shared by both interfaces are spelled out in each element: quick-xml's serde
// reads flattened attributes as strings, which breaks the Boolean ones.

/// `CoSimulation` element.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct CoSimulation {
    /// Name of the binary.
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    /// Needs an external tool.
    #[serde(rename = "@needsExecutionTool", default)]
    pub needs_execution_tool: bool,
    /// Only one instance per process.
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default)]
    pub can_be_instantiated_only_once_per_process: bool,
    /// Does not use the host's memory callbacks.
    #[serde(rename = "@canNotUseMemoryManagementFunctions", default)]
    pub can_not_use_memory_management_functions: bool,
    /// fmi2Get/SetFMUstate work.
    #[serde(rename = "@canGetAndSetFMUstate", default)]
    pub can_get_and_set_fmu_state: bool,
    /// fmi2(De)SerializeFMUstate work.
    #[serde(rename = "@canSerializeFMUstate", default)]
    pub can_serialize_fmu_state: bool,
    /// fmi2GetDirectionalDerivative works.
    #[serde(rename = "@providesDirectionalDerivative", default)]
    pub provides_directional_derivative: bool,
    /// The step size may change between steps.
    #[serde(rename = "@canHandleVariableCommunicationStepSize", default)]
    pub can_handle_variable_communication_step_size: bool,
    /// fmi2SetRealInputDerivatives is supported.
    #[serde(rename = "@canInterpolateInputs", default)]
    pub can_interpolate_inputs: bool,
    /// Highest order of fmi2GetRealOutputDerivatives.
    #[serde(rename = "@maxOutputDerivativeOrder", default)]
    pub max_output_derivative_order: u32,
    /// fmi2DoStep may return fmi2Pending.
    #[serde(rename = "@canRunAsynchronuously", default)]
    pub can_run_asynchronuously: bool,
}

/// `ModelExchange` element.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct ModelExchange {
    /// Name of the binary.
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    /// Needs an external tool.
    #[serde(rename = "@needsExecutionTool", default)]
    pub needs_execution_tool: bool,
    /// Only one instance per process.
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default)]
    pub can_be_instantiated_only_once_per_process: bool,
    /// Does not use the host's memory callbacks.
    #[serde(rename = "@canNotUseMemoryManagementFunctions", default)]
    pub can_not_use_memory_management_functions: bool,
    /// fmi2Get/SetFMUstate work.
    #[serde(rename = "@canGetAndSetFMUstate", default)]
    pub can_get_and_set_fmu_state: bool,
    /// fmi2(De)SerializeFMUstate work.
    #[serde(rename = "@canSerializeFMUstate", default)]
    pub can_serialize_fmu_state: bool,
    /// fmi2GetDirectionalDerivative works.
    #[serde(rename = "@providesDirectionalDerivative", default)]
    pub provides_directional_derivative: bool,
    /// The FMU does not need fmi2CompletedIntegratorStep calls.
    #[serde(rename = "@completedIntegratorStepNotNeeded", default)]
    pub completed_integrator_step_not_needed: bool,
}

/// `UnitDefinitions`.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct UnitDefinitions {
    /// Every unit.
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

/// One `Unit`, with its SI base-unit exponents.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct Unit {
    /// Unit name as used in `unit` attributes.
    #[serde(rename = "@name")]
    pub name: String,
    /// Exponents of the SI base units.
    #[serde(rename = "BaseUnit", default, skip_serializing_if = "Option::is_none")]
    pub base_unit: Option<BaseUnit>,
    /// Units a tool may show values in (the same element in FMI 2.0 and FMI 3.0).
    #[serde(rename = "DisplayUnit", default, skip_serializing_if = "Vec::is_empty")]
    pub display_units: Vec<DisplayUnit>,
}

/// `DisplayUnit`: shown value = factor * value + offset.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct DisplayUnit {
    /// Its name.
    #[serde(rename = "@name")]
    pub name: String,
    /// The factor from the unit to this one.
    #[serde(rename = "@factor", default = "one", skip_serializing_if = "is_one")]
    pub factor: f64,
    /// The offset from the unit to this one (degC of K: -273.15).
    #[serde(rename = "@offset", default, skip_serializing_if = "is_zero_f64")]
    pub offset: f64,
}

#[cfg(feature = "read")]
fn one() -> f64 {
    1.0
}

fn is_one(v: &f64) -> bool {
    *v == 1.0
}

/// SI base-unit exponents of a unit, with its factor and offset (zero exponents, a factor of 1
/// and an offset of 0 are left out).
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct BaseUnit {
    /// Kilogram exponent.
    #[serde(rename = "@kg", default, skip_serializing_if = "is_zero")]
    pub kg: i32,
    /// Metre exponent.
    #[serde(rename = "@m", default, skip_serializing_if = "is_zero")]
    pub m: i32,
    /// Second exponent.
    #[serde(rename = "@s", default, skip_serializing_if = "is_zero")]
    pub s: i32,
    /// Ampere exponent.
    #[serde(rename = "@A", default, skip_serializing_if = "is_zero")]
    pub a: i32,
    /// Kelvin exponent.
    #[serde(rename = "@K", default, skip_serializing_if = "is_zero")]
    pub k: i32,
    /// Mole exponent.
    #[serde(rename = "@mol", default, skip_serializing_if = "is_zero")]
    pub mol: i32,
    /// Candela exponent.
    #[serde(rename = "@cd", default, skip_serializing_if = "is_zero")]
    pub cd: i32,
    /// Radian exponent.
    #[serde(rename = "@rad", default, skip_serializing_if = "is_zero")]
    pub rad: i32,
    /// Value in SI units = factor * value + offset.
    #[serde(rename = "@factor", default = "one", skip_serializing_if = "is_one")]
    pub factor: f64,
    /// See `factor` (degC: 273.15).
    #[serde(rename = "@offset", default, skip_serializing_if = "is_zero_f64")]
    pub offset: f64,
}

impl Default for BaseUnit {
    fn default() -> Self {
        BaseUnit {
            kg: 0,
            m: 0,
            s: 0,
            a: 0,
            k: 0,
            mol: 0,
            cd: 0,
            rad: 0,
            factor: 1.0,
            offset: 0.0,
        }
    }
}

fn is_zero_f64(v: &f64) -> bool {
    *v == 0.0
}

fn is_zero(v: &i32) -> bool {
    *v == 0
}

/// `TypeDefinitions` of FMI 2.0.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct TypeDefinitions {
    /// Every type.
    #[serde(rename = "SimpleType", default)]
    pub types: Vec<SimpleType>,
}

/// One `SimpleType`: a name for a type with its attributes.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct SimpleType {
    /// The name variables declare.
    #[serde(rename = "@name")]
    pub name: String,
    /// What it is.
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    /// The type element.
    #[serde(rename = "$value")]
    pub kind: SimpleTypeKind,
}

/// The element of a `SimpleType`.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub enum SimpleTypeKind {
    /// `Real`, with the attributes its variables inherit.
    Real(TypeAttributes),
    /// `Integer`.
    Integer(TypeAttributes),
    /// `Boolean`.
    Boolean(TypeAttributes),
    /// `String`.
    String(TypeAttributes),
    /// `Enumeration`, with its items.
    Enumeration(EnumerationType),
}

/// The attributes of a non-enumeration type definition, kept as written.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct TypeAttributes {
    /// Physical quantity.
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// Unit.
    #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// Display unit.
    #[serde(
        rename = "@displayUnit",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub display_unit: Option<String>,
    /// Lower bound, as written.
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<String>,
    /// Upper bound, as written.
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<String>,
    /// Nominal value, as written.
    #[serde(rename = "@nominal", default, skip_serializing_if = "Option::is_none")]
    pub nominal: Option<String>,
    /// Real: whether values are differences, as written.
    #[serde(
        rename = "@relativeQuantity",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub relative_quantity: Option<String>,
    /// Real: whether values may grow without bound, as written.
    #[serde(
        rename = "@unbounded",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub unbounded: Option<String>,
}

/// An enumeration's items (the same `Item` in FMI 2.0 and FMI 3.0).
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct EnumerationType {
    /// Physical quantity.
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// The items, in declaration order.
    #[serde(rename = "Item", default)]
    pub items: Vec<Item>,
}

/// One `Item` of an enumeration.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct Item {
    /// Its name.
    #[serde(rename = "@name")]
    pub name: String,
    /// Its value (what fmi2GetInteger / fmi3GetInt64 pass).
    #[serde(rename = "@value")]
    pub value: i64,
    /// What it means.
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
}

/// `LogCategories`.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct LogCategories {
    /// Every category.
    #[serde(rename = "Category", default)]
    pub categories: Vec<Category>,
}

/// One log `Category`.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct Category {
    /// Category name, as passed to fmi2SetDebugLogging.
    #[serde(rename = "@name")]
    pub name: String,
    /// What it logs.
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
}

/// `DefaultExperiment`.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct DefaultExperiment {
    /// Start time, s.
    #[serde(
        rename = "@startTime",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub start_time: Option<f64>,
    /// Stop time, s.
    #[serde(rename = "@stopTime", default, skip_serializing_if = "Option::is_none")]
    pub stop_time: Option<f64>,
    /// Relative tolerance.
    #[serde(
        rename = "@tolerance",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub tolerance: Option<f64>,
    /// Suggested communication step size, s.
    #[serde(rename = "@stepSize", default, skip_serializing_if = "Option::is_none")]
    pub step_size: Option<f64>,
}

/// `ModelVariables`.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct ModelVariables {
    /// Every variable; its 1-based position is its index in ModelStructure.
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

/// Causality of a variable.
#[derive(Serialize, Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "read", derive(Deserialize))]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    /// Set by the host before initialization (fixed) or also later (tunable).
    Parameter,
    /// Computed from parameters.
    CalculatedParameter,
    /// Set by the host.
    Input,
    /// Read by the host.
    Output,
    /// Internal.
    Local,
    /// Time.
    Independent,
    /// FMI 3.0 only: a parameter that sets the structure, such as an array's size (section
    /// 2.4.7.4); FMI 2.0 has none, and the FMI 2.0 rules refuse it.
    StructuralParameter,
}

/// Variability of a variable.
#[derive(Serialize, Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "read", derive(Deserialize))]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Fixed after initialization.
    Fixed,
    /// Changes only at event instants or communication points, when set.
    Tunable,
    /// Changes only at events.
    Discrete,
    /// Changes continuously (Real only).
    Continuous,
}

/// How the start value is used.
#[derive(Serialize, Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "read", derive(Deserialize))]
#[serde(rename_all = "camelCase")]
pub enum Initial {
    /// The start value is the initial value.
    Exact,
    /// The start value is a guess.
    Approx,
    /// Computed during initialization; no start value.
    Calculated,
}

/// `ScalarVariable`.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct ScalarVariable {
    /// Unique name.
    #[serde(rename = "@name")]
    pub name: String,
    /// Handle used in fmi2Get/Set calls, unique per type.
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    /// Meaning of the variable.
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    /// Causality (default local).
    #[serde(
        rename = "@causality",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub causality: Option<Causality>,
    /// Variability (default continuous).
    #[serde(
        rename = "@variability",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub variability: Option<Variability>,
    /// Initial (default from causality and variability).
    #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<Initial>,
    /// The type element with its attributes.
    #[serde(rename = "$value")]
    pub kind: VariableKind,
}

impl ScalarVariable {
    /// Causality with the standard's default.
    pub fn causality(&self) -> Causality {
        self.causality.unwrap_or(Causality::Local)
    }

    /// Variability with the standard's default.
    pub fn variability(&self) -> Variability {
        self.variability.unwrap_or(Variability::Continuous)
    }
}

/// The type of a variable with its type-specific attributes.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub enum VariableKind {
    /// `Real`.
    Real(RealAttributes),
    /// `Integer`.
    Integer(IntegerAttributes),
    /// `Boolean`.
    Boolean(BooleanAttributes),
    /// `String`.
    String(StringAttributes),
    /// `Enumeration` (an Integer at the C ABI).
    Enumeration(EnumerationAttributes),
}

impl VariableKind {
    /// The element name.
    pub fn type_name(&self) -> &'static str {
        match self {
            VariableKind::Real(_) => "Real",
            VariableKind::Integer(_) => "Integer",
            VariableKind::Boolean(_) => "Boolean",
            VariableKind::String(_) => "String",
            VariableKind::Enumeration(_) => "Enumeration",
        }
    }

    /// The start value as written, where one is given.
    pub fn start_text(&self) -> Option<String> {
        match self {
            VariableKind::Real(r) => r.start.map(|x| x.to_text()),
            VariableKind::Integer(i) => i.start.map(|x| x.to_text()),
            VariableKind::Boolean(b) => b.start.map(|x| x.to_text()),
            VariableKind::String(s) => s.start.clone(),
            VariableKind::Enumeration(e) => e.start.map(|x| x.to_text()),
        }
    }

    /// Whether a start value is given.
    pub fn has_start(&self) -> bool {
        match self {
            VariableKind::Real(r) => r.start.is_some(),
            VariableKind::Integer(i) => i.start.is_some(),
            VariableKind::Boolean(b) => b.start.is_some(),
            VariableKind::String(s) => s.start.is_some(),
            VariableKind::Enumeration(e) => e.start.is_some(),
        }
    }
}

/// Attributes of `Real`.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct RealAttributes {
    /// The SimpleType of TypeDefinitions it refers to.
    #[serde(
        rename = "@declaredType",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub declared_type: Option<String>,
    /// Physical quantity.
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// Unit, declared in UnitDefinitions.
    #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// The unit a tool shows the value in by default: one of the unit's DisplayUnits.
    #[serde(
        rename = "@displayUnit",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub display_unit: Option<String>,
    /// Whether the value is a difference, to which a display unit's offset does not apply.
    #[serde(
        rename = "@relativeQuantity",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub relative_quantity: Option<bool>,
    /// Lower bound.
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// Upper bound.
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// Nominal value.
    #[serde(rename = "@nominal", default, skip_serializing_if = "Option::is_none")]
    pub nominal: Option<f64>,
    /// Whether the value may grow without bound (for a solver's error control).
    #[serde(
        rename = "@unbounded",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub unbounded: Option<bool>,
    /// Start value.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
    /// Index of the state this is the derivative of.
    #[serde(
        rename = "@derivative",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub derivative: Option<u32>,
    /// Whether a state may be reinitialized at an event (a state only).
    #[serde(rename = "@reinit", default, skip_serializing_if = "Option::is_none")]
    pub reinit: Option<bool>,
}

/// Attributes of `Integer`.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct IntegerAttributes {
    /// The SimpleType of TypeDefinitions it refers to.
    #[serde(
        rename = "@declaredType",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub declared_type: Option<String>,
    /// Physical quantity.
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// Lower bound.
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    /// Upper bound.
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
    /// Start value.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// Attributes of `Enumeration`.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct EnumerationAttributes {
    /// The `SimpleType` with the items.
    #[serde(rename = "@declaredType")]
    pub declared_type: String,
    /// Lower bound.
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    /// Upper bound.
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
    /// Start value.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// Attributes of `Boolean`.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct BooleanAttributes {
    /// The SimpleType of TypeDefinitions it refers to.
    #[serde(
        rename = "@declaredType",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub declared_type: Option<String>,
    /// Start value.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<bool>,
}

/// Attributes of `String`.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct StringAttributes {
    /// The SimpleType of TypeDefinitions it refers to.
    #[serde(
        rename = "@declaredType",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub declared_type: Option<String>,
    /// Start value.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<String>,
}

/// `ModelStructure`.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct ModelStructure {
    /// Every output.
    #[serde(rename = "Outputs", default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<UnknownList>,
    /// Every state derivative (Model Exchange).
    #[serde(
        rename = "Derivatives",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub derivatives: Option<UnknownList>,
    /// Every unknown of initialization.
    #[serde(
        rename = "InitialUnknowns",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub initial_unknowns: Option<UnknownList>,
}

/// A list of `Unknown` elements.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct UnknownList {
    /// The unknowns, in index order.
    #[serde(rename = "Unknown", default)]
    pub unknowns: Vec<Unknown>,
}

/// One `Unknown`: a variable by 1-based index, with what it depends on.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct Unknown {
    /// 1-based index into ModelVariables.
    #[serde(rename = "@index")]
    pub index: u32,
    /// Indices it depends on; `None` means "on everything".
    #[serde(
        rename = "@dependencies",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub dependencies: Option<SpaceList<u32>>,
    /// Kind of each dependency.
    #[serde(
        rename = "@dependenciesKind",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub dependencies_kind: Option<SpaceList<DependencyKind>>,
}

/// How an unknown depends on another variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DependencyKind {
    /// Any dependency.
    Dependent,
    /// Linear with a constant factor.
    Constant,
    /// Linear with a factor that depends on fixed parameters.
    Fixed,
    /// Linear with a factor that depends on tunable parameters.
    Tunable,
    /// Linear with a factor that changes only at events.
    Discrete,
}

impl DependencyKind {
    const NAMES: [(DependencyKind, &'static str); 5] = [
        (DependencyKind::Dependent, "dependent"),
        (DependencyKind::Constant, "constant"),
        (DependencyKind::Fixed, "fixed"),
        (DependencyKind::Tunable, "tunable"),
        (DependencyKind::Discrete, "discrete"),
    ];
}

/// A space-separated attribute list, such as `dependencies="3 5"`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct SpaceList<T>(pub Vec<T>);

/// A value that can stand in a space-separated attribute.
pub trait ListItem: Sized {
    /// Its text.
    fn to_text(&self) -> String;
    /// Parses its text.
    fn from_text(s: &str) -> Option<Self>;
}

impl<T: ListItem> From<T> for SpaceList<T> {
    /// The list of one value (a scalar's start).
    fn from(x: T) -> Self {
        SpaceList(vec![x])
    }
}

impl<T> SpaceList<T> {
    /// Its only value, when it has exactly one.
    pub fn single(&self) -> Option<&T> {
        match self.0.as_slice() {
            [x] => Some(x),
            _ => None,
        }
    }
}

/// A float's text: XML Schema's INF, -INF and NaN, else `finite` (Rust's shortest round-trip text
/// of the float's own type).
fn float_text(x: f64, finite: String) -> String {
    match x {
        x if x.is_nan() => "NaN".into(),
        f64::INFINITY => "INF".into(),
        f64::NEG_INFINITY => "-INF".into(),
        _ => finite,
    }
}

/// XML Schema's `xs:double`: Rust's shortest round-trip text, and INF, -INF, NaN.
impl ListItem for f64 {
    fn to_text(&self) -> String {
        float_text(*self, self.to_string())
    }
    fn from_text(s: &str) -> Option<Self> {
        s.parse().ok()
    }
}

/// XML Schema's `xs:float`, as `xs:double` above.
impl ListItem for f32 {
    fn to_text(&self) -> String {
        float_text(f64::from(*self), self.to_string())
    }
    fn from_text(s: &str) -> Option<Self> {
        s.parse().ok()
    }
}

/// The integers, in the decimal text of XML Schema's integer types.
macro_rules! integer_items {
    ($($t:ty),*) => {$(
        impl ListItem for $t {
            fn to_text(&self) -> String {
                self.to_string()
            }
            fn from_text(s: &str) -> Option<Self> {
                s.parse().ok()
            }
        }
    )*};
}

integer_items!(i8, u8, i16, u16, i32, u32, i64, u64);

/// XML Schema's `xs:boolean`: written `true`/`false`, read also as `1`/`0`.
impl ListItem for bool {
    fn to_text(&self) -> String {
        self.to_string()
    }
    fn from_text(s: &str) -> Option<Self> {
        match s {
            "true" | "1" => Some(true),
            "false" | "0" => Some(false),
            _ => None,
        }
    }
}

impl ListItem for DependencyKind {
    fn to_text(&self) -> String {
        let name = DependencyKind::NAMES.iter().find(|(k, _)| k == self);
        name.map_or("dependent", |(_, n)| n).to_string()
    }
    fn from_text(s: &str) -> Option<Self> {
        DependencyKind::NAMES
            .iter()
            .find(|(_, n)| *n == s)
            .map(|(k, _)| *k)
    }
}

impl<T: ListItem> Serialize for SpaceList<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let parts: Vec<String> = self.0.iter().map(ListItem::to_text).collect();
        s.serialize_str(&parts.join(" "))
    }
}

#[cfg(feature = "read")]
impl<'de, T: ListItem> Deserialize<'de> for SpaceList<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        text.split_whitespace()
            .map(|w| {
                T::from_text(w).ok_or_else(|| {
                    let ty = std::any::type_name::<T>()
                        .rsplit("::")
                        .next()
                        .unwrap_or("item");
                    serde::de::Error::custom(format!(
                        "'{w}' is no {ty} (an item of a space-separated list)"
                    ))
                })
            })
            .collect::<Result<Vec<T>, _>>()
            .map(SpaceList)
    }
}

//! The FMI 3.0 modelDescription vocabulary, for the subset this exporter writes (Float64, Int32,
//! Boolean and String scalars; Model Exchange and Co-Simulation). Field order follows the XSD
//! sequence of fmi3ModelDescription.xsd, so the serialized XML is schema-ordered. The vocabulary
//! shared with FMI 2.0 (causality, variability, initial, units, log categories, the default
//! experiment, dependency kinds) is the FMI 2.0 module's.

use crate::types::{
    Category, Causality, DefaultExperiment, DependencyKind, Initial, Item, NamingConvention,
    SpaceList, Unit, Variability,
};
use crate::xml::XmlError;
#[cfg(feature = "read")]
use serde::Deserialize;
use serde::Serialize;

/// `fmiModelDescription` of FMI 3.0.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
#[serde(rename = "fmiModelDescription")]
pub struct ModelDescription3 {
    /// "3.0".
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    /// The model's name.
    #[serde(rename = "@modelName")]
    pub model_name: String,
    /// The token the binary checks in fmi3Instantiate*.
    #[serde(rename = "@instantiationToken")]
    pub instantiation_token: String,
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
    /// Model Exchange capabilities.
    #[serde(
        rename = "ModelExchange",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub model_exchange: Option<ModelExchange3>,
    /// Co-Simulation capabilities.
    #[serde(
        rename = "CoSimulation",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub co_simulation: Option<CoSimulation3>,
    /// Scheduled Execution capabilities.
    #[serde(
        rename = "ScheduledExecution",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub scheduled_execution: Option<ScheduledExecution3>,
    /// Units used by the variables.
    #[serde(
        rename = "UnitDefinitions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub unit_definitions: Option<UnitDefinitions3>,
    /// Types the variables declare (`declaredType`).
    #[serde(
        rename = "TypeDefinitions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub type_definitions: Option<TypeDefinitions3>,
    /// Log categories accepted by fmi3SetDebugLogging.
    #[serde(
        rename = "LogCategories",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub log_categories: Option<LogCategories3>,
    /// Suggested experiment.
    #[serde(
        rename = "DefaultExperiment",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub default_experiment: Option<DefaultExperiment>,
    /// The variables.
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables3,
    /// Outputs, derivatives, initial unknowns and event indicators, by value reference.
    #[serde(rename = "ModelStructure")]
    pub model_structure: ModelStructure3,
    /// The annotations of the model and of its variables, as their XML: read by [`from_xml3`]
    /// and written back by [`to_xml3`].
    #[serde(skip)]
    pub annotations: crate::annotations::Annotations,
}

/// Declares an FMI 3.0 element struct with the attributes every variable (or every interface)
/// has, then its own: written out rather than `#[serde(flatten)]`, which quick-xml cannot read
/// back (flattened attributes arrive as strings).
macro_rules! with_fields {
    ($common:ident; $(#[$m:meta])* pub struct $name:ident { $($(#[$fm:meta])* pub $f:ident: $t:ty,)* }) => {
        with_fields!(@$common $(#[$m])* pub struct $name { $($(#[$fm])* pub $f: $t,)* });
    };
    (@interface $(#[$m:meta])* pub struct $name:ident { $($(#[$fm:meta])* pub $f:ident: $t:ty,)* }) => {
        $(#[$m])*
        #[derive(Serialize, Debug, Clone, PartialEq, Default)]
        #[cfg_attr(feature = "read", derive(Deserialize))]
        pub struct $name {
            /// Name of the binary.
            #[serde(rename = "@modelIdentifier")]
            pub model_identifier: String,
            /// Whether the FMU can be instantiated once per process only.
            #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default)]
            pub can_be_instantiated_only_once_per_process: bool,
            /// fmi3GetFMUState and fmi3SetFMUState.
            #[serde(rename = "@canGetAndSetFMUState", default)]
            pub can_get_and_set_fmu_state: bool,
            /// FMU state serialization.
            #[serde(rename = "@canSerializeFMUState", default)]
            pub can_serialize_fmu_state: bool,
            /// fmi3GetDirectionalDerivative.
            #[serde(rename = "@providesDirectionalDerivatives", default)]
            pub provides_directional_derivatives: bool,
            /// fmi3GetAdjointDerivative.
            #[serde(rename = "@providesAdjointDerivatives", default)]
            pub provides_adjoint_derivatives: bool,
            /// Whether the FMU needs its tool to run.
            #[serde(rename = "@needsExecutionTool", default, skip_serializing_if = "Option::is_none")]
            pub needs_execution_tool: Option<bool>,
            /// fmi3GetNumberOfVariableDependencies and fmi3GetVariableDependencies per element.
            #[serde(rename = "@providesPerElementDependencies", default, skip_serializing_if = "Option::is_none")]
            pub provides_per_element_dependencies: Option<bool>,
            $($(#[$fm])* pub $f: $t,)*
        }
    };
    (@variable $(#[$m:meta])* pub struct $name:ident { $($(#[$fm:meta])* pub $f:ident: $t:ty,)* }) => {
        $(#[$m])*
        #[derive(Serialize, Debug, Clone, PartialEq, Default)]
        #[cfg_attr(feature = "read", derive(Deserialize))]
        pub struct $name {
            /// Unique name.
            #[serde(rename = "@name")]
            pub name: String,
            /// Handle used in fmi3Get/Set calls, unique among all variables.
            #[serde(rename = "@valueReference")]
            pub value_reference: u32,
            /// Meaning of the variable.
            #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
            pub description: Option<String>,
            /// Causality (default local).
            #[serde(rename = "@causality", default, skip_serializing_if = "Option::is_none")]
            pub causality: Option<Causality>,
            /// Variability (default continuous for Float64, discrete for the others).
            #[serde(rename = "@variability", default, skip_serializing_if = "Option::is_none")]
            pub variability: Option<Variability>,
            /// Initial (default from causality and variability).
            #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
            pub initial: Option<Initial>,
            /// Whether it may be set more than once per super-dense time instant (inputs of
            /// Model Exchange).
            #[serde(
                rename = "@canHandleMultipleSetPerTimeInstant",
                default,
                skip_serializing_if = "Option::is_none"
            )]
            pub can_handle_multiple_set_per_time_instant: Option<bool>,
            /// The value references of the clocks it belongs to.
            #[serde(rename = "@clocks", default, skip_serializing_if = "Option::is_none")]
            pub clocks: Option<SpaceList<u32>>,
            /// Whether it may be read or written in intermediate update mode.
            #[serde(
                rename = "@intermediateUpdate",
                default,
                skip_serializing_if = "Option::is_none"
            )]
            pub intermediate_update: Option<bool>,
            /// The value reference of the variable holding its value at the previous clock tick.
            #[serde(rename = "@previous", default, skip_serializing_if = "Option::is_none")]
            pub previous: Option<u32>,
            $($(#[$fm])* pub $f: $t,)*
            /// Other names of the same variable (`<Alias>`).
            #[serde(rename = "Alias", default, skip_serializing_if = "Vec::is_empty")]
            pub aliases: Vec<Alias3>,
        }
    };
}

/// `<Alias>` of an FMI 3.0 variable: another name for the same variable (and, for a float, the
/// unit it is shown in under that name).
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct Alias3 {
    /// The other name.
    #[serde(rename = "@name")]
    pub name: String,
    /// What it means.
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    /// Float variables: the display unit under this name.
    #[serde(
        rename = "@displayUnit",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub display_unit: Option<String>,
}

with_fields!(interface;
    /// `ModelExchange` of FMI 3.0.
    pub struct ModelExchange3 {
        /// Whether fmi3CompletedIntegratorStep must be called.
        #[serde(rename = "@needsCompletedIntegratorStep", default)]
        pub needs_completed_integrator_step: bool,
        /// fmi3EvaluateDiscreteStates.
        #[serde(rename = "@providesEvaluateDiscreteStates", default, skip_serializing_if = "Option::is_none")]
        pub provides_evaluate_discrete_states: Option<bool>,
    }
);

with_fields!(interface;
    /// `CoSimulation` of FMI 3.0.
    pub struct CoSimulation3 {
        /// Steps of any size.
        #[serde(rename = "@canHandleVariableCommunicationStepSize", default)]
        pub can_handle_variable_communication_step_size: bool,
        /// Highest order of fmi3GetOutputDerivatives.
        #[serde(rename = "@maxOutputDerivativeOrder", default)]
        pub max_output_derivative_order: u32,
        /// Whether fmi3DoStep may return before the end of the step.
        #[serde(rename = "@mightReturnEarlyFromDoStep", default)]
        pub might_return_early_from_do_step: bool,
        /// Whether the Co-Simulation has an event mode.
        #[serde(rename = "@hasEventMode", default)]
        pub has_event_mode: bool,
        /// The FMU's own fixed step, in seconds.
        #[serde(rename = "@fixedInternalStepSize", default, skip_serializing_if = "Option::is_none")]
        pub fixed_internal_step_size: Option<f64>,
        /// How smooth the inputs between communication points should be (derivative order).
        #[serde(rename = "@recommendedIntermediateInputSmoothness", default, skip_serializing_if = "Option::is_none")]
        pub recommended_intermediate_input_smoothness: Option<i32>,
        /// Whether the FMU calls the intermediate update callback.
        #[serde(rename = "@providesIntermediateUpdate", default, skip_serializing_if = "Option::is_none")]
        pub provides_intermediate_update: Option<bool>,
        /// Whether the FMU can return early from fmi3DoStep after an intermediate update.
        #[serde(rename = "@canReturnEarlyAfterIntermediateUpdate", default, skip_serializing_if = "Option::is_none")]
        pub can_return_early_after_intermediate_update: Option<bool>,
        /// fmi3EvaluateDiscreteStates.
        #[serde(rename = "@providesEvaluateDiscreteStates", default, skip_serializing_if = "Option::is_none")]
        pub provides_evaluate_discrete_states: Option<bool>,
    }
);

with_fields!(interface;
    /// `ScheduledExecution` of FMI 3.0: the host activates each model partition (an input
    /// clock's) with fmi3ActivateModelPartition.
    pub struct ScheduledExecution3 {}
);

/// `UnitDefinitions` of FMI 3.0: the same units as FMI 2.0's.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct UnitDefinitions3 {
    /// The units.
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

/// `TypeDefinitions` of FMI 3.0.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct TypeDefinitions3 {
    /// The types, in document order.
    #[serde(rename = "$value", default)]
    pub types: Vec<TypeDefinition3>,
}

/// One type definition of FMI 3.0.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub enum TypeDefinition3 {
    /// `Float32Type`.
    Float32Type(SimpleType3),
    /// `Float64Type`.
    Float64Type(SimpleType3),
    /// `Int8Type`.
    Int8Type(SimpleType3),
    /// `UInt8Type`.
    UInt8Type(SimpleType3),
    /// `Int16Type`.
    Int16Type(SimpleType3),
    /// `UInt16Type`.
    UInt16Type(SimpleType3),
    /// `Int32Type`.
    Int32Type(SimpleType3),
    /// `UInt32Type`.
    UInt32Type(SimpleType3),
    /// `Int64Type`.
    Int64Type(SimpleType3),
    /// `UInt64Type`.
    UInt64Type(SimpleType3),
    /// `BooleanType`.
    BooleanType(SimpleType3),
    /// `StringType`.
    StringType(SimpleType3),
    /// `BinaryType`.
    BinaryType(SimpleType3),
    /// `EnumerationType`, with its items.
    EnumerationType(EnumerationType3),
    /// `ClockType`.
    ClockType(SimpleType3),
}

/// A non-enumeration type definition of FMI 3.0, its attributes kept as written.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct SimpleType3 {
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
    /// Float types: whether values are differences, as written.
    #[serde(
        rename = "@relativeQuantity",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub relative_quantity: Option<String>,
    /// Float types: whether values may grow without bound, as written.
    #[serde(
        rename = "@unbounded",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub unbounded: Option<String>,
    /// BinaryType: the MIME type.
    #[serde(rename = "@mimeType", default, skip_serializing_if = "Option::is_none")]
    pub mime_type: Option<String>,
    /// BinaryType: the most bytes a value has, as written.
    #[serde(rename = "@maxSize", default, skip_serializing_if = "Option::is_none")]
    pub max_size: Option<String>,
    /// ClockType: the clock attributes of [`Clock3`], as written.
    #[serde(
        rename = "@canBeDeactivated",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_be_deactivated: Option<String>,
    /// ClockType: priority, as written.
    #[serde(rename = "@priority", default, skip_serializing_if = "Option::is_none")]
    pub priority: Option<String>,
    /// ClockType: how the interval is known (required there).
    #[serde(
        rename = "@intervalVariability",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub interval_variability: Option<IntervalVariability>,
    /// ClockType: the interval in seconds, as written.
    #[serde(
        rename = "@intervalDecimal",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub interval_decimal: Option<String>,
    /// ClockType: the shift in seconds, as written.
    #[serde(
        rename = "@shiftDecimal",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub shift_decimal: Option<String>,
    /// ClockType: whether counters are used, as written.
    #[serde(
        rename = "@supportsFraction",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub supports_fraction: Option<String>,
    /// ClockType: ticks per second of the counters, as written.
    #[serde(
        rename = "@resolution",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub resolution: Option<String>,
    /// ClockType: the interval in ticks, as written.
    #[serde(
        rename = "@intervalCounter",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub interval_counter: Option<String>,
    /// ClockType: the shift in ticks, as written.
    #[serde(
        rename = "@shiftCounter",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub shift_counter: Option<String>,
}

/// `EnumerationType` of FMI 3.0.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct EnumerationType3 {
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
    /// Physical quantity.
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// The items, in declaration order.
    #[serde(rename = "Item", default)]
    pub items: Vec<Item>,
}

/// `LogCategories` of FMI 3.0.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct LogCategories3 {
    /// The categories.
    #[serde(rename = "Category", default)]
    pub categories: Vec<Category>,
}

/// `ModelVariables` of FMI 3.0: typed elements, in value-reference order here.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct ModelVariables3 {
    /// Every variable.
    #[serde(rename = "$value", default)]
    pub variables: Vec<Variable3>,
}

/// Declares the float variable types, which differ only in the type of their values.
macro_rules! float_variables {
    ($($(#[$m:meta])* $name:ident($t:ty);)*) => {$(
        with_fields!(variable;
            $(#[$m])*
            pub struct $name {
                /// The type definition it refers to.
                #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
                pub declared_type: Option<String>,
                /// Physical quantity.
                #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
                pub quantity: Option<String>,
                /// Unit, declared in UnitDefinitions.
                #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
                pub unit: Option<String>,
                /// The unit a tool shows the value in by default: one of the unit's DisplayUnits.
                #[serde(rename = "@displayUnit", default, skip_serializing_if = "Option::is_none")]
                pub display_unit: Option<String>,
                /// Whether the value is relative (a difference), so that an offset of a display
                /// unit does not apply.
                #[serde(
                    rename = "@relativeQuantity",
                    default,
                    skip_serializing_if = "Option::is_none"
                )]
                pub relative_quantity: Option<bool>,
                /// Whether the value may grow without bound (for a solver's error control).
                #[serde(rename = "@unbounded", default, skip_serializing_if = "Option::is_none")]
                pub unbounded: Option<bool>,
                /// Lower bound.
                #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
                pub min: Option<$t>,
                /// Upper bound.
                #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
                pub max: Option<$t>,
                /// Nominal value.
                #[serde(rename = "@nominal", default, skip_serializing_if = "Option::is_none")]
                pub nominal: Option<$t>,
                /// Start value: one per element, in row-major order, for an array.
                #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
                pub start: Option<SpaceList<$t>>,
                /// The value reference of the state this is the derivative of.
                #[serde(rename = "@derivative", default, skip_serializing_if = "Option::is_none")]
                pub derivative: Option<u32>,
                /// Whether the state may be reinitialized at an event (a state only).
                #[serde(rename = "@reinit", default, skip_serializing_if = "Option::is_none")]
                pub reinit: Option<bool>,
                /// Its dimensions, for an array (empty for a scalar).
                #[serde(rename = "Dimension", default, skip_serializing_if = "Vec::is_empty")]
                pub dimensions: Vec<Dimension>,
            }
        );
    )*};
}

float_variables! {
    /// `Float64`.
    Float64(f64);
    /// `Float32`.
    Float32(f32);
}

/// Declares the integer variable types, which differ only in the type of their values.
macro_rules! integer_variables {
    ($($(#[$m:meta])* $name:ident($t:ty);)*) => {$(
        with_fields!(variable;
            $(#[$m])*
            pub struct $name {
                /// The type definition it refers to.
                #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
                pub declared_type: Option<String>,
                /// Physical quantity.
                #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
                pub quantity: Option<String>,
                /// Lower bound.
                #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
                pub min: Option<$t>,
                /// Upper bound.
                #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
                pub max: Option<$t>,
                /// Start value: one per element, in row-major order, for an array.
                #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
                pub start: Option<SpaceList<$t>>,
                /// Its dimensions, for an array (empty for a scalar).
                #[serde(rename = "Dimension", default, skip_serializing_if = "Vec::is_empty")]
                pub dimensions: Vec<Dimension>,
            }
        );
    )*};
}

integer_variables! {
    /// `Int8`.
    Int8(i8);
    /// `UInt8`.
    UInt8(u8);
    /// `Int16`.
    Int16(i16);
    /// `UInt16`.
    UInt16(u16);
    /// `Int32`.
    Int32(i32);
    /// `UInt32`.
    UInt32(u32);
    /// `Int64`.
    Int64(i64);
    /// `UInt64`.
    UInt64(u64);
}

with_fields!(variable;
    /// `Boolean`.
    pub struct Boolean3 {
        /// Start value: one per element, in row-major order, for an array.
        #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
        pub start: Option<SpaceList<bool>>,
        /// Its dimensions, for an array (empty for a scalar).
        #[serde(rename = "Dimension", default, skip_serializing_if = "Vec::is_empty")]
        pub dimensions: Vec<Dimension>,
    }
);

with_fields!(variable;
    /// `String`: its start value is a child element (one per element, for an array).
    pub struct String3 {
        /// Its dimensions, for an array (empty for a scalar).
        #[serde(rename = "Dimension", default, skip_serializing_if = "Vec::is_empty")]
        pub dimensions: Vec<Dimension>,
        /// Start value.
        #[serde(rename = "Start", default, skip_serializing_if = "Vec::is_empty")]
        pub start: Vec<StringStart>,
    }
);

with_fields!(variable;
    /// `Enumeration`: an Int64 at the C ABI (fmi3GetInt64, fmi3SetInt64).
    pub struct Enumeration3 {
        /// The `EnumerationType` with the items.
        #[serde(rename = "@declaredType")]
        pub declared_type: String,
        /// Lower bound.
        #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
        pub min: Option<i64>,
        /// Upper bound.
        #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
        pub max: Option<i64>,
        /// Start value: one per element, in row-major order, for an array.
        #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
        pub start: Option<SpaceList<i64>>,
        /// Its dimensions, for an array (empty for a scalar).
        #[serde(rename = "Dimension", default, skip_serializing_if = "Vec::is_empty")]
        pub dimensions: Vec<Dimension>,
    }
);

with_fields!(variable;
    /// `Binary`: its start value is a child element of hex digits (one per element, for an array).
    pub struct Binary3 {
        /// The type definition it refers to.
        #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
        pub declared_type: Option<String>,
        /// The MIME type of the bytes (default application/octet-stream).
        #[serde(rename = "@mimeType", default, skip_serializing_if = "Option::is_none")]
        pub mime_type: Option<String>,
        /// The most bytes a value has.
        #[serde(rename = "@maxSize", default, skip_serializing_if = "Option::is_none")]
        pub max_size: Option<u64>,
        /// Its dimensions, for an array (empty for a scalar).
        #[serde(rename = "Dimension", default, skip_serializing_if = "Vec::is_empty")]
        pub dimensions: Vec<Dimension>,
        /// Start value, as hex digits.
        #[serde(rename = "Start", default, skip_serializing_if = "Vec::is_empty")]
        pub start: Vec<BinaryStart>,
    }
);

/// `<Start value="..."/>` of a Binary: the bytes as hex digits.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct BinaryStart {
    /// Two hex digits per byte.
    #[serde(rename = "@value")]
    pub value: String,
}

impl BinaryStart {
    /// The bytes, or None where the text is not an even number of hex digits.
    pub fn bytes(&self) -> Option<Vec<u8>> {
        let digits = self.value.trim().as_bytes();
        if !digits.len().is_multiple_of(2) {
            return None;
        }
        digits
            .chunks(2)
            .map(|pair| u8::from_str_radix(std::str::from_utf8(pair).ok()?, 16).ok())
            .collect()
    }
}

/// How a clock's interval is known (FMI 3.0 section 2.4.7.5).
#[derive(Serialize, Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
#[serde(rename_all = "lowercase")]
pub enum IntervalVariability {
    /// Periodic, its interval fixed by the description (the default of a [`Clock3`] built in
    /// code; a description must name one).
    #[default]
    Constant,
    /// Periodic, its interval set once before the run.
    Fixed,
    /// Periodic, its interval changed at the clock's ticks.
    Tunable,
    /// Aperiodic, the FMU gives each next interval.
    Changing,
    /// Aperiodic, counting down to the next tick, which the FMU gives.
    Countdown,
    /// Ticking when the host or the FMU triggers it.
    Triggered,
}

with_fields!(variable;
    /// `Clock`: the value is whether it ticks now (fmi3GetClock, fmi3SetClock).
    pub struct Clock3 {
        /// The type definition it refers to.
        #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
        pub declared_type: Option<String>,
        /// Whether the host may deactivate it.
        #[serde(rename = "@canBeDeactivated", default, skip_serializing_if = "Option::is_none")]
        pub can_be_deactivated: Option<bool>,
        /// Its priority among the clocks (0 the highest).
        #[serde(rename = "@priority", default, skip_serializing_if = "Option::is_none")]
        pub priority: Option<u32>,
        /// How its interval is known.
        #[serde(rename = "@intervalVariability")]
        pub interval_variability: IntervalVariability,
        /// The interval, in seconds.
        #[serde(rename = "@intervalDecimal", default, skip_serializing_if = "Option::is_none")]
        pub interval_decimal: Option<f32>,
        /// The shift of its first tick, in seconds.
        #[serde(rename = "@shiftDecimal", default, skip_serializing_if = "Option::is_none")]
        pub shift_decimal: Option<f32>,
        /// Whether the interval and shift are given as counters of a resolution.
        #[serde(rename = "@supportsFraction", default, skip_serializing_if = "Option::is_none")]
        pub supports_fraction: Option<bool>,
        /// Ticks per second of the counters.
        #[serde(rename = "@resolution", default, skip_serializing_if = "Option::is_none")]
        pub resolution: Option<u64>,
        /// The interval, in ticks of the resolution.
        #[serde(rename = "@intervalCounter", default, skip_serializing_if = "Option::is_none")]
        pub interval_counter: Option<u64>,
        /// The shift, in ticks of the resolution.
        #[serde(rename = "@shiftCounter", default, skip_serializing_if = "Option::is_none")]
        pub shift_counter: Option<u64>,
        /// Always empty in a valid description: a clock is no array (kept to refuse it with a
        /// message where a description gives one).
        #[serde(rename = "Dimension", default, skip_serializing_if = "Vec::is_empty")]
        pub dimensions: Vec<Dimension>,
    }
);

/// The attributes every variable has, whatever its type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Common3<'a> {
    /// Its name.
    pub name: &'a str,
    /// Its value reference.
    pub value_reference: u32,
    /// Its causality as written.
    pub causality: Option<Causality>,
    /// Its variability as written.
    pub variability: Option<Variability>,
    /// Its dimensions (empty for a scalar).
    pub dimensions: &'a [Dimension],
    /// Its other names.
    pub aliases: &'a [Alias3],
}

/// `<Dimension>` of an array variable: its size, given as a number or as the value reference of
/// the structural parameter that holds it.
#[derive(Serialize, Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct Dimension {
    /// The size.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<u64>,
    /// The structural parameter that holds the size.
    #[serde(
        rename = "@valueReference",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub value_reference: Option<u32>,
}

impl Dimension {
    /// A dimension of fixed size `n`.
    pub fn fixed(n: u64) -> Dimension {
        Dimension {
            start: Some(n),
            value_reference: None,
        }
    }
}

/// `<Start value="..."/>` of a String.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct StringStart {
    /// The text.
    #[serde(rename = "@value")]
    pub value: String,
}

/// One FMI 3.0 variable element.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub enum Variable3 {
    // The first five in this order: the content digest of the instantiation token hashes each
    // variant's index, and the exporter's descriptions use only these (new types go after them).
    /// `Float64`.
    Float64(Float64),
    /// `Int32`.
    Int32(Int32),
    /// `Boolean`.
    Boolean(Boolean3),
    /// `String`.
    String(String3),
    /// `Enumeration`.
    Enumeration(Enumeration3),
    /// `Float32`.
    Float32(Float32),
    /// `Int8`.
    Int8(Int8),
    /// `UInt8`.
    UInt8(UInt8),
    /// `Int16`.
    Int16(Int16),
    /// `UInt16`.
    UInt16(UInt16),
    /// `UInt32`.
    UInt32(UInt32),
    /// `Int64`.
    Int64(Int64),
    /// `UInt64`.
    UInt64(UInt64),
    /// `Binary`.
    Binary(Binary3),
    /// `Clock`.
    Clock(Clock3),
}

/// `$body` with `$v` bound to the variable of whichever type `$var` is.
macro_rules! each_type {
    ($var:expr, $v:ident => $body:expr) => {
        match $var {
            Variable3::Float32($v) => $body,
            Variable3::Float64($v) => $body,
            Variable3::Int8($v) => $body,
            Variable3::UInt8($v) => $body,
            Variable3::Int16($v) => $body,
            Variable3::UInt16($v) => $body,
            Variable3::Int32($v) => $body,
            Variable3::UInt32($v) => $body,
            Variable3::Int64($v) => $body,
            Variable3::UInt64($v) => $body,
            Variable3::Boolean($v) => $body,
            Variable3::String($v) => $body,
            Variable3::Binary($v) => $body,
            Variable3::Enumeration($v) => $body,
            Variable3::Clock($v) => $body,
        }
    };
}

impl Variable3 {
    /// The attributes every variable has.
    pub fn common(&self) -> Common3<'_> {
        each_type!(self, v => Common3 {
            name: &v.name,
            value_reference: v.value_reference,
            causality: v.causality,
            variability: v.variability,
            dimensions: &v.dimensions,
            aliases: &v.aliases,
        })
    }

    /// The element's name: `Float64`, `UInt8`, `Clock`, ...
    pub fn type_name(&self) -> &'static str {
        match self {
            Variable3::Float32(_) => "Float32",
            Variable3::Float64(_) => "Float64",
            Variable3::Int8(_) => "Int8",
            Variable3::UInt8(_) => "UInt8",
            Variable3::Int16(_) => "Int16",
            Variable3::UInt16(_) => "UInt16",
            Variable3::Int32(_) => "Int32",
            Variable3::UInt32(_) => "UInt32",
            Variable3::Int64(_) => "Int64",
            Variable3::UInt64(_) => "UInt64",
            Variable3::Boolean(_) => "Boolean",
            Variable3::String(_) => "String",
            Variable3::Binary(_) => "Binary",
            Variable3::Enumeration(_) => "Enumeration",
            Variable3::Clock(_) => "Clock",
        }
    }
}

/// `fmi3Unknown`: an output, derivative, initial unknown or event indicator.
#[derive(Serialize, Debug, Clone, PartialEq)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct Unknown3 {
    /// The variable's value reference.
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    /// The value references it depends on (absent: on everything).
    #[serde(
        rename = "@dependencies",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub dependencies: Option<SpaceList<u32>>,
    /// The kind of each dependency.
    #[serde(
        rename = "@dependenciesKind",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub dependencies_kind: Option<SpaceList<DependencyKind>>,
}

/// `ModelStructure` of FMI 3.0.
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "read", derive(Deserialize))]
pub struct ModelStructure3 {
    /// Outputs.
    #[serde(rename = "Output", default)]
    pub outputs: Vec<Unknown3>,
    /// Continuous state derivatives.
    #[serde(rename = "ContinuousStateDerivative", default)]
    pub derivatives: Vec<Unknown3>,
    /// Clocked states (discrete states of Scheduled Execution and clocked Co-Simulation).
    #[serde(
        rename = "ClockedState",
        default,
        skip_serializing_if = "Vec::is_empty"
    )]
    pub clocked_states: Vec<Unknown3>,
    /// Initial unknowns.
    #[serde(rename = "InitialUnknown", default)]
    pub initial_unknowns: Vec<Unknown3>,
    /// Event indicators.
    #[serde(rename = "EventIndicator", default)]
    pub event_indicators: Vec<Unknown3>,
}

impl ModelDescription3 {
    /// The variable with value reference `vr`.
    pub fn variable(&self, vr: u32) -> Option<&Variable3> {
        self.model_variables
            .variables
            .iter()
            .find(|v| v.common().value_reference == vr)
    }

    /// The number of elements of `v` (1 for a scalar): the product of its dimensions, each a
    /// fixed size or the start of the structural parameter that holds it; `None` when a size is
    /// not known from the description.
    pub fn element_count(&self, v: &Variable3) -> Option<u64> {
        v.common().dimensions.iter().try_fold(1u64, |n, d| {
            let size = match (d.start, d.value_reference) {
                (Some(size), _) => size,
                (None, Some(vr)) => self.variable(vr)?.integer_start()?,
                (None, None) => return None,
            };
            n.checked_mul(size)
        })
    }
}

impl Variable3 {
    /// The start of an integer variable with one start value, as a size (`None` for another
    /// type, or a start that is no size).
    pub fn integer_start(&self) -> Option<u64> {
        let one = |x: Option<i128>| x.and_then(|x| u64::try_from(x).ok());
        macro_rules! single {
            ($v:expr) => {
                one($v
                    .start
                    .as_ref()
                    .and_then(|s| s.single())
                    .map(|&x| i128::from(x)))
            };
        }
        match self {
            Variable3::Int8(v) => single!(v),
            Variable3::UInt8(v) => single!(v),
            Variable3::Int16(v) => single!(v),
            Variable3::UInt16(v) => single!(v),
            Variable3::Int32(v) => single!(v),
            Variable3::UInt32(v) => single!(v),
            Variable3::Int64(v) => single!(v),
            Variable3::UInt64(v) => single!(v),
            _ => None,
        }
    }

    /// How many start values it declares.
    fn start_count(&self) -> usize {
        match self {
            Variable3::Float32(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::Float64(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::Int8(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::UInt8(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::Int16(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::UInt16(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::Int32(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::UInt32(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::Int64(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::UInt64(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::Boolean(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::Enumeration(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::String(v) => v.start.len(),
            Variable3::Binary(v) => v.start.len(),
            Variable3::Clock(_) => 0,
        }
    }
}

/// The sizes of `dims` as written, for messages.
fn sizes(dims: &[Dimension]) -> Vec<String> {
    dims.iter()
        .map(|d| match (d.start, d.value_reference) {
            (Some(n), _) => n.to_string(),
            (None, Some(vr)) => format!("vr {vr}"),
            (None, None) => "?".into(),
        })
        .collect()
}

/// What is wrong with `v`'s dimensions and its number of start values.
fn array_problems(md: &ModelDescription3, v: &Variable3) -> Vec<String> {
    let c = v.common();
    let mut problems = vec![];
    for d in c.dimensions {
        match (d.start, d.value_reference) {
            (Some(_), Some(_)) | (None, None) => problems.push(format!(
                "'{}': a Dimension has either start or valueReference, not {}",
                c.name,
                if d.start.is_some() { "both" } else { "neither" }
            )),
            (None, Some(vr)) if md.variable(vr).and_then(Variable3::integer_start).is_none() => {
                problems.push(format!(
                    "'{}': Dimension valueReference {vr} names no integer variable with a start",
                    c.name
                ))
            }
            _ => {}
        }
    }
    let starts = v.start_count();
    if starts > 0 {
        match md.element_count(v) {
            Some(_) if c.dimensions.is_empty() && starts != 1 => problems.push(format!(
                "'{}': a scalar has one start value, not {starts}",
                c.name
            )),
            Some(n) if !c.dimensions.is_empty() && starts as u64 != n => problems.push(format!(
                "'{}': {starts} start values for an array of {n} elements (one per element, in \
                 row-major order)",
                c.name
            )),
            _ => {}
        }
    }
    problems
}

/// Serializes to indented XML with the declaration.
pub fn to_xml3(md: &ModelDescription3) -> Result<String, XmlError> {
    Ok(crate::annotations::write(
        crate::xml::write_xml(md)?,
        &md.annotations,
        true,
    ))
}

/// Parses an FMI 3.0 modelDescription.xml.
#[cfg(feature = "read")]
pub fn from_xml3(xml: &str) -> Result<ModelDescription3, XmlError> {
    let (annotations, rest) = crate::annotations::read(xml);
    let mut md: ModelDescription3 = crate::xml::read_xml(&rest)?;
    md.annotations = annotations;
    Ok(md)
}

/// The instantiation token of `md`: derived from its content with an empty token, as the FMI 2.0
/// GUID is ([`crate::guid`]), so that the same table gives the same token and any change a new one.
pub fn derive_token(md: &ModelDescription3) -> Result<String, XmlError> {
    let mut blank = md.clone();
    blank.instantiation_token.clear();
    Ok(crate::guid::guid_of(crate::guid::content_digest(&blank)?))
}

/// Checks the FMI 3.0 rules this vocabulary can break: unique names and value references, the
/// references ModelStructure and `derivative` name, and the variabilities FMI 3.0 allows per type.
pub fn check3(md: &ModelDescription3) -> Vec<String> {
    let mut problems = vec![];
    let mut names = std::collections::BTreeSet::new();
    let mut refs = std::collections::BTreeMap::new();
    for v in &md.model_variables.variables {
        let c = v.common();
        for name in std::iter::once(c.name).chain(c.aliases.iter().map(|a| a.name.as_str())) {
            if !names.insert(name) {
                problems.push(format!("variable name '{name}' is used twice"));
            }
        }
        match v {
            Variable3::Clock(clock) if !clock.dimensions.is_empty() => problems.push(format!(
                "Clock '{}' has Dimension elements: a clock is no array",
                c.name
            )),
            Variable3::Binary(b) => {
                if let Some(bad) = b.start.iter().find(|s| s.bytes().is_none()) {
                    problems.push(format!(
                        "Binary '{}': start '{}' is no even number of hex digits",
                        c.name, bad.value
                    ));
                }
            }
            _ => {}
        }
        let float = matches!(v, Variable3::Float32(_) | Variable3::Float64(_));
        if c.aliases.iter().any(|a| a.display_unit.is_some()) && !float {
            problems.push(format!(
                "'{}': only a float's Alias has a displayUnit",
                c.name
            ));
        }
        if let Some(other) = refs.insert(c.value_reference, c.name) {
            problems.push(format!(
                "value reference {} is used by '{other}' and '{}'",
                c.value_reference, c.name
            ));
        }
        if let Variable3::Enumeration(e) = v {
            let items = md
                .type_definitions
                .iter()
                .flat_map(|t| &t.types)
                .find_map(|t| match t {
                    TypeDefinition3::EnumerationType(t) if t.name == e.declared_type => {
                        Some(&t.items)
                    }
                    _ => None,
                });
            match items {
                None => problems.push(format!(
                    "'{}': declaredType '{}' is no EnumerationType of TypeDefinitions",
                    c.name, e.declared_type
                )),
                Some(items) => {
                    let mut starts = e.start.iter().flat_map(|s| &s.0);
                    if let Some(x) = starts.find(|x| !items.iter().any(|i| i.value == **x)) {
                        problems.push(format!(
                            "'{}': start {x} is no item of '{}'",
                            c.name, e.declared_type
                        ));
                    }
                }
            }
        }
        problems.extend(array_problems(md, v));
        if !float && c.variability == Some(Variability::Continuous) {
            problems.push(format!(
                "'{}': only Float32 and Float64 variables can be continuous",
                c.name
            ));
        }
    }
    let is_float = |vr: u32| {
        md.variable(vr)
            .is_some_and(|v| matches!(v, Variable3::Float32(_) | Variable3::Float64(_)))
    };
    for v in &md.model_variables.variables {
        let (name, derivative, dimensions) = match v {
            Variable3::Float64(f) => (&f.name, f.derivative, &f.dimensions),
            Variable3::Float32(f) => (&f.name, f.derivative, &f.dimensions),
            _ => continue,
        };
        let Some(d) = derivative else { continue };
        if !is_float(d) {
            problems.push(format!(
                "'{name}': derivative = {d} names no Float32 or Float64 variable"
            ));
        } else if let Some(state) = md.variable(d) {
            let state = state.common();
            if state.dimensions != dimensions.as_slice() {
                problems.push(format!(
                    "'{name}': its dimensions {:?} differ from those of its state '{}', {:?}",
                    sizes(dimensions),
                    state.name,
                    sizes(state.dimensions)
                ));
            }
        }
    }
    let s = &md.model_structure;
    for (what, list) in [
        ("Output", &s.outputs),
        ("ContinuousStateDerivative", &s.derivatives),
        ("ClockedState", &s.clocked_states),
        ("InitialUnknown", &s.initial_unknowns),
        ("EventIndicator", &s.event_indicators),
    ] {
        for u in list {
            if !refs.contains_key(&u.value_reference) {
                problems.push(format!(
                    "{what} valueReference {} names no variable",
                    u.value_reference
                ));
            }
            for d in u.dependencies.iter().flat_map(|d| &d.0) {
                if !refs.contains_key(d) {
                    problems.push(format!(
                        "{what} {}: dependency {d} names no variable",
                        u.value_reference
                    ));
                }
            }
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    macro_rules! var {
        ($ty:ident { $name:expr, $vr:expr, $($f:ident: $v:expr),* }) => {
            $ty {
                name: $name.into(),
                value_reference: $vr,
                description: Some("d".into()),
                causality: Some(Causality::Output),
                variability: None,
                initial: None,
                dimensions: vec![],
                $($f: $v,)*
                ..Default::default()
            }
        };
    }

    fn sample() -> ModelDescription3 {
        ModelDescription3 {
            fmi_version: "3.0".into(),
            model_name: "M".into(),
            instantiation_token: "{x}".into(),
            description: None,
            author: None,
            version: None,
            generation_tool: None,
            variable_naming_convention: Some(NamingConvention::Structured),
            model_exchange: Some(ModelExchange3 {
                model_identifier: "M".into(),
                can_get_and_set_fmu_state: true,
                ..Default::default()
            }),
            co_simulation: None,
            scheduled_execution: None,
            unit_definitions: None,
            type_definitions: Some(TypeDefinitions3 {
                types: vec![
                    TypeDefinition3::Float64Type(SimpleType3 {
                        name: "Length".into(),
                        unit: Some("m".into()),
                        ..Default::default()
                    }),
                    TypeDefinition3::EnumerationType(EnumerationType3 {
                        name: "Mode".into(),
                        description: Some("on or off".into()),
                        quantity: None,
                        items: crate::tests::mode_items(),
                    }),
                ],
            }),
            log_categories: None,
            default_experiment: None,
            model_variables: ModelVariables3 {
                variables: vec![
                    Variable3::Float64(var!(Float64 { "time", 0,
                        unit: Some("s".into()),
                        display_unit: None,
                        min: None,
                        max: None,
                        nominal: None,
                        start: Some(1.5.into()),
                        derivative: None
                    })),
                    Variable3::Int32(var!(Int32 { "n", 1,
                        min: Some(0),
                        max: None,
                        start: Some(3.into())
                    })),
                    Variable3::String(var!(String3 { "s", 2,
                        start: vec![StringStart {
                            value: "a<b".into(),
                        }]
                    })),
                    Variable3::Boolean(var!(Boolean3 { "b", 3, start: Some(true.into()) })),
                    Variable3::Enumeration(var!(Enumeration3 { "mode", 4,
                        declared_type: "Mode".into(),
                        min: None,
                        max: None,
                        start: Some(2.into())
                    })),
                    Variable3::Float64(Float64 {
                        dimensions: vec![Dimension::fixed(2), Dimension::fixed(3)],
                        ..var!(Float64 { "A", 5,
                            unit: None,
                            display_unit: None,
                            min: None,
                            max: None,
                            nominal: None,
                            start: Some(SpaceList(vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0e-7])),
                            derivative: None
                        })
                    }),
                    Variable3::Float64(Float64 {
                        dimensions: vec![Dimension::fixed(2), Dimension::fixed(3)],
                        ..var!(Float64 { "der(A)", 6,
                            unit: None,
                            display_unit: None,
                            min: None,
                            max: None,
                            nominal: None,
                            start: None,
                            derivative: Some(5)
                        })
                    }),
                    Variable3::Boolean(Boolean3 {
                        dimensions: vec![Dimension {
                            start: None,
                            value_reference: Some(1),
                        }],
                        ..var!(Boolean3 { "flags", 7, start: Some(SpaceList(vec![true, false, true])) })
                    }),
                ],
            },
            model_structure: ModelStructure3 {
                outputs: vec![Unknown3 {
                    value_reference: 1,
                    dependencies: Some(SpaceList(vec![0])),
                    dependencies_kind: Some(SpaceList(vec![DependencyKind::Dependent])),
                }],
                ..Default::default()
            },
            annotations: Default::default(),
        }
    }

    #[test]
    fn writes_schema_shaped_xml_and_reads_it_back() {
        let md = sample();
        let xml = to_xml3(&md).unwrap();
        assert!(
            xml.contains(r#"<ModelExchange modelIdentifier="M""#),
            "{xml}"
        );
        assert!(
            xml.contains(r#"<Float64 name="time" valueReference="0""#),
            "{xml}"
        );
        assert!(xml.contains(r#"<Start value="a&lt;b"/>"#), "{xml}");
        assert!(
            xml.contains(r#"start="1 2 3 4 5 0.0000006">"#),
            "a list of starts: {xml}"
        );
        assert!(xml.contains(r#"<Dimension start="3"/>"#), "{xml}");
        assert!(xml.contains(r#"<Dimension valueReference="1"/>"#), "{xml}");
        assert_eq!(md.element_count(&md.model_variables.variables[5]), Some(6));
        // A dimension held by a structural parameter: Int32 'n', start 3.
        assert_eq!(md.element_count(&md.model_variables.variables[7]), Some(3));
        assert!(
            xml.contains(r#"<Output valueReference="1" dependencies="0""#),
            "{xml}"
        );
        assert_eq!(from_xml3(&xml).unwrap(), md);
        assert!(check3(&md).is_empty(), "{:?}", check3(&md));
    }

    #[test]
    fn every_type_of_the_standard_is_read_and_written_back() {
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="T" instantiationToken="{t}">
  <CoSimulation modelIdentifier="T"/>
  <TypeDefinitions>
    <BinaryType name="Blob" mimeType="text/plain" maxSize="4"/>
    <ClockType name="Tick" intervalVariability="tunable" intervalDecimal="0.5" resolution="1000"/>
  </TypeDefinitions>
  <ModelVariables>
    <Float32 name="f" valueReference="1" causality="input" start="0.1"/>
    <UInt64 name="n" valueReference="2" causality="structuralParameter" variability="fixed" start="18446744073709551615"/>
    <Int8 name="i" valueReference="3" causality="input" variability="discrete" start="-128"><Alias name="j"/></Int8>
    <Binary name="b" valueReference="4" causality="input" variability="discrete" declaredType="Blob"><Start value="00ff"/></Binary>
    <Clock name="c" valueReference="5" causality="input" declaredType="Tick" intervalVariability="tunable" canBeDeactivated="true"/>
    <Float64 name="x" valueReference="6" causality="output" variability="discrete" clocks="5" previous="7"/>
    <Float64 name="x_previous" valueReference="7" causality="local" variability="discrete"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="6"/>
    <ClockedState valueReference="6"/>
  </ModelStructure>
</fmiModelDescription>"#;
        let md = from_xml3(xml).unwrap();
        let v = &md.model_variables.variables;
        let names: Vec<&str> = v.iter().map(Variable3::type_name).collect();
        assert_eq!(
            names,
            ["Float32", "UInt64", "Int8", "Binary", "Clock", "Float64", "Float64"]
        );
        assert!(matches!(&v[0], Variable3::Float32(f) if f.start == Some(0.1f32.into())));
        assert!(
            matches!(&v[1], Variable3::UInt64(n) if n.start == Some(u64::MAX.into())
                && n.causality == Some(Causality::StructuralParameter))
        );
        assert_eq!(v[2].common().aliases[0].name, "j");
        assert!(matches!(&v[3], Variable3::Binary(b) if b.start[0].bytes() == Some(vec![0, 255])));
        assert!(
            matches!(&v[4], Variable3::Clock(c) if c.interval_variability == IntervalVariability::Tunable
                && c.can_be_deactivated == Some(true))
        );
        assert_eq!(md.model_structure.clocked_states[0].value_reference, 6);
        let clock_type = match &md.type_definitions.as_ref().unwrap().types[1] {
            TypeDefinition3::ClockType(t) => t,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            clock_type.interval_variability,
            Some(IntervalVariability::Tunable)
        );
        assert_eq!(check3(&md), Vec::<String>::new());
        let written = to_xml3(&md).unwrap();
        assert!(written.contains(r#"start="0.1""#), "{written}");
        assert!(
            written.contains(r#"mimeType="text/plain" maxSize="4""#),
            "{written}"
        );
        assert_eq!(from_xml3(&written).unwrap(), md);
        // Sizes from an unsigned structural parameter.
        let mut md = md;
        md.model_variables.variables[0] = Variable3::Float32(Float32 {
            name: "a".into(),
            value_reference: 1,
            dimensions: vec![Dimension {
                start: None,
                value_reference: Some(2),
            }],
            ..Default::default()
        });
        assert_eq!(
            md.element_count(&md.model_variables.variables[0]),
            Some(u64::MAX)
        );
    }

    #[test]
    fn check3_names_each_broken_rule() {
        let mut md = sample();
        if let Variable3::Int32(i) = &mut md.model_variables.variables[1] {
            i.value_reference = 0;
            i.variability = Some(Variability::Continuous);
        }
        md.model_structure.outputs[0].value_reference = 9;
        if let Variable3::Enumeration(e) = &mut md.model_variables.variables[4] {
            e.start = Some(7.into());
        }
        if let Variable3::Float64(f) = &mut md.model_variables.variables[5] {
            f.start = Some(SpaceList(vec![1.0; 5]));
        }
        if let Variable3::Float64(f) = &mut md.model_variables.variables[6] {
            f.dimensions.pop();
        }
        if let Variable3::Boolean(b) = &mut md.model_variables.variables[7] {
            b.dimensions[0].start = Some(3);
        }
        let problems = check3(&md).join("\n");
        assert!(
            problems.contains("'mode': start 7 is no item of 'Mode'"),
            "{problems}"
        );
        assert!(
            problems.contains("value reference 0 is used by 'time' and 'n'"),
            "{problems}"
        );
        assert!(
            problems.contains("'n': only Float32 and Float64 variables can be continuous"),
            "{problems}"
        );
        assert!(
            problems.contains("Output valueReference 9 names no variable"),
            "{problems}"
        );
        assert!(
            problems.contains("'A': 5 start values for an array of 6 elements"),
            "{problems}"
        );
        assert!(
            problems.contains(
                r#"'der(A)': its dimensions ["2"] differ from those of its state 'A', ["2", "3"]"#
            ),
            "{problems}"
        );
        assert!(
            problems.contains("'flags': a Dimension has either start or valueReference, not both"),
            "{problems}"
        );
    }
}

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
            $($(#[$fm])* pub $f: $t,)*
        }
    };
    (@variable $(#[$m:meta])* pub struct $name:ident { $($(#[$fm:meta])* pub $f:ident: $t:ty,)* }) => {
        $(#[$m])*
        #[derive(Serialize, Debug, Clone, PartialEq)]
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
            $($(#[$fm])* pub $f: $t,)*
        }
    };
}

with_fields!(interface;
    /// `ModelExchange` of FMI 3.0.
    pub struct ModelExchange3 {
        /// Whether fmi3CompletedIntegratorStep must be called.
        #[serde(rename = "@needsCompletedIntegratorStep", default)]
        pub needs_completed_integrator_step: bool,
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
    }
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

with_fields!(variable;
    /// `Float64`.
    pub struct Float64 {
        /// Unit, declared in UnitDefinitions.
        #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
        pub unit: Option<String>,
        /// The unit a tool shows the value in by default: one of the unit's DisplayUnits.
        #[serde(rename = "@displayUnit", default, skip_serializing_if = "Option::is_none")]
        pub display_unit: Option<String>,
        /// Lower bound.
        #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
        pub min: Option<f64>,
        /// Upper bound.
        #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
        pub max: Option<f64>,
        /// Nominal value.
        #[serde(rename = "@nominal", default, skip_serializing_if = "Option::is_none")]
        pub nominal: Option<f64>,
        /// Start value: one per element, in row-major order, for an array.
        #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
        pub start: Option<SpaceList<f64>>,
        /// The value reference of the state this is the derivative of.
        #[serde(rename = "@derivative", default, skip_serializing_if = "Option::is_none")]
        pub derivative: Option<u32>,
        /// Its dimensions, for an array (empty for a scalar).
        #[serde(rename = "Dimension", default, skip_serializing_if = "Vec::is_empty")]
        pub dimensions: Vec<Dimension>,
    }
);

with_fields!(variable;
    /// `Int32`.
    pub struct Int32 {
        /// Lower bound.
        #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
        pub min: Option<i32>,
        /// Upper bound.
        #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
        pub max: Option<i32>,
        /// Start value: one per element, in row-major order, for an array.
        #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
        pub start: Option<SpaceList<i32>>,
        /// Its dimensions, for an array (empty for a scalar).
        #[serde(rename = "Dimension", default, skip_serializing_if = "Vec::is_empty")]
        pub dimensions: Vec<Dimension>,
    }
);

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

/// The attributes every variable has, whatever its type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Common3<'a> {
    /// Its name.
    pub name: &'a str,
    /// Its value reference.
    pub value_reference: u32,
    /// Its variability as written.
    pub variability: Option<Variability>,
    /// Its dimensions (empty for a scalar).
    pub dimensions: &'a [Dimension],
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
}

impl Variable3 {
    /// The attributes every variable has.
    pub fn common(&self) -> Common3<'_> {
        macro_rules! of {
            ($v:expr) => {
                Common3 {
                    name: &$v.name,
                    value_reference: $v.value_reference,
                    variability: $v.variability,
                    dimensions: &$v.dimensions,
                }
            };
        }
        match self {
            Variable3::Float64(v) => of!(v),
            Variable3::Int32(v) => of!(v),
            Variable3::Boolean(v) => of!(v),
            Variable3::String(v) => of!(v),
            Variable3::Enumeration(v) => of!(v),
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
    /// The start of an integer variable with one start value, as a size.
    fn integer_start(&self) -> Option<u64> {
        match self {
            Variable3::Int32(i) => u64::try_from(*i.start.as_ref()?.single()?).ok(),
            _ => None,
        }
    }

    /// How many start values it declares.
    fn start_count(&self) -> usize {
        match self {
            Variable3::Float64(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::Int32(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::Boolean(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::Enumeration(v) => v.start.as_ref().map_or(0, |s| s.0.len()),
            Variable3::String(v) => v.start.len(),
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
    crate::xml::write_xml(md)
}

/// Parses an FMI 3.0 modelDescription.xml.
#[cfg(feature = "read")]
pub fn from_xml3(xml: &str) -> Result<ModelDescription3, XmlError> {
    crate::xml::read_xml(xml)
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
        if !names.insert(c.name) {
            problems.push(format!("variable name '{}' is used twice", c.name));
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
        if !matches!(v, Variable3::Float64(_)) && c.variability == Some(Variability::Continuous) {
            problems.push(format!(
                "'{}': only Float64 variables can be continuous",
                c.name
            ));
        }
    }
    let float = |vr: u32| {
        md.model_variables
            .variables
            .iter()
            .any(|v| matches!(v, Variable3::Float64(_)) && v.common().value_reference == vr)
    };
    for v in &md.model_variables.variables {
        if let Variable3::Float64(f) = v {
            if let Some(d) = f.derivative {
                if !float(d) {
                    problems.push(format!(
                        "'{}': derivative = {d} names no Float64 variable",
                        f.name
                    ));
                } else if let Some(state) = md.variable(d) {
                    let state = state.common();
                    if state.dimensions != f.dimensions.as_slice() {
                        problems.push(format!(
                            "'{}': its dimensions {:?} differ from those of its state '{}', {:?}",
                            f.name,
                            sizes(&f.dimensions),
                            state.name,
                            sizes(state.dimensions)
                        ));
                    }
                }
            }
        }
    }
    let s = &md.model_structure;
    for (what, list) in [
        ("Output", &s.outputs),
        ("ContinuousStateDerivative", &s.derivatives),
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
                $($f: $v),*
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
            problems.contains("'n': only Float64 variables can be continuous"),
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

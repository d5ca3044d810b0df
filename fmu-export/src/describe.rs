//! The modelDescription of a model, derived from its variable table alone.

use crate::logging::{Category, LOG_ALL};
use crate::model::{BaseType, FmuModel, ModelInfo, Value, Variable};
use model_description as md;
use model_description::{Causality, DependencyKind, SpaceList, Unknown, UnknownList};
use std::collections::BTreeSet;
use std::fmt;

/// SI base-unit exponents (kg, m, s, rad) of the units this exporter declares.
const SI_UNITS: &[(&str, [i32; 4])] = &[
    ("1", [0, 0, 0, 0]),
    ("kg", [1, 0, 0, 0]),
    ("m", [0, 1, 0, 0]),
    ("s", [0, 0, 1, 0]),
    ("rad", [0, 0, 0, 1]),
    ("Hz", [0, 0, -1, 0]),
    ("1/s", [0, 0, -1, 0]),
    ("rad/s", [0, 0, -1, 1]),
    ("m/s", [0, 1, -1, 0]),
    ("m/s2", [0, 1, -2, 0]),
    ("N", [1, 1, -2, 0]),
    ("N/m", [1, 0, -2, 0]),
    ("N.s/m", [1, 0, -1, 0]),
    ("N.m", [1, 2, -2, 0]),
    ("kg.m2", [1, 2, 0, 0]),
    ("J", [1, 2, -2, 0]),
    ("W", [1, 2, -3, 0]),
];

/// Why no description could be made.
#[derive(Debug, Clone, PartialEq)]
pub enum DescribeError {
    /// A variable uses a unit the exporter does not know.
    UnknownUnit {
        /// The variable.
        variable: &'static str,
        /// Its unit.
        unit: &'static str,
    },
    /// An output names a direct input that is no input.
    UnknownInput {
        /// The output.
        variable: &'static str,
        /// The name it gave.
        input: &'static str,
    },
    /// The description breaks FMI 2.0 rules.
    Rules(md::Violations),
    /// XML could not be written.
    Xml(md::XmlError),
}

impl fmt::Display for DescribeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DescribeError::UnknownUnit { variable, unit } => write!(
                f,
                "variable '{variable}': unit '{unit}' is unknown; known units: {}",
                SI_UNITS.iter().map(|u| u.0).collect::<Vec<_>>().join(", ")
            ),
            DescribeError::UnknownInput { variable, input } => {
                write!(
                    f,
                    "output '{variable}' depends on '{input}', which is no input"
                )
            }
            DescribeError::Rules(v) => v.fmt(f),
            DescribeError::Xml(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for DescribeError {}

/// A variable's value reference: its position among the variables of its base type.
pub fn value_references<M>(vars: &[Variable<M>]) -> Vec<u32> {
    let mut next = std::collections::HashMap::<BaseType, u32>::new();
    vars.iter()
        .map(|v| {
            let n = next.entry(v.value.base_type()).or_insert(0);
            *n += 1;
            *n - 1
        })
        .collect()
}

fn scalar_variable<M>(v: &Variable<M>, value_reference: u32) -> md::ScalarVariable {
    let kind = match &v.value {
        Value::Real {
            unit,
            start,
            min,
            max,
            ..
        } => md::VariableKind::Real(md::RealAttributes {
            unit: Some((*unit).to_string()),
            start: *start,
            min: *min,
            max: *max,
            ..Default::default()
        }),
        Value::Integer {
            start, min, max, ..
        } => md::VariableKind::Integer(md::IntegerAttributes {
            start: *start,
            min: *min,
            max: *max,
        }),
        Value::Boolean { start, .. } => {
            md::VariableKind::Boolean(md::BooleanAttributes { start: *start })
        }
        Value::String { start, .. } => md::VariableKind::String(md::StringAttributes {
            start: start.map(str::to_string),
        }),
    };
    md::ScalarVariable {
        name: v.name.to_string(),
        value_reference,
        description: Some(v.description.to_string()),
        causality: Some(v.causality),
        variability: Some(v.variability),
        initial: v.initial,
        kind,
    }
}

fn units<M>(info: &ModelInfo<M>) -> Result<md::UnitDefinitions, DescribeError> {
    let mut used = BTreeSet::new();
    for v in &info.variables {
        if let Value::Real { unit, .. } = &v.value {
            if !SI_UNITS.iter().any(|(n, _)| n == unit) {
                return Err(DescribeError::UnknownUnit {
                    variable: v.name,
                    unit,
                });
            }
            used.insert(*unit);
        }
    }
    let units = SI_UNITS
        .iter()
        .filter(|(n, _)| used.contains(n))
        .map(|(name, [kg, m, s, rad])| md::Unit {
            name: name.to_string(),
            base_unit: Some(md::BaseUnit {
                kg: *kg,
                m: *m,
                s: *s,
                rad: *rad,
            }),
        })
        .collect();
    Ok(md::UnitDefinitions { units })
}

fn structure<M>(info: &ModelInfo<M>) -> Result<md::ModelStructure, DescribeError> {
    let index_of = |name: &str| {
        (1u32..)
            .zip(&info.variables)
            .find(|(_, v)| v.name == name && v.causality == Causality::Input)
            .map(|(i, _)| i)
    };
    let mut outputs = vec![];
    let mut initial = vec![];
    for (index, v) in (1u32..).zip(&info.variables) {
        if v.causality == Causality::Output {
            let mut deps: Vec<(u32, DependencyKind)> = vec![];
            for (input, kind) in v.direct_inputs {
                let i = index_of(input).ok_or(DescribeError::UnknownInput {
                    variable: v.name,
                    input,
                })?;
                deps.push((i, *kind));
            }
            deps.sort_by_key(|d| d.0);
            let (ids, kinds): (Vec<u32>, Vec<DependencyKind>) = deps.into_iter().unzip();
            outputs.push(Unknown {
                index,
                dependencies: Some(SpaceList(ids)),
                dependencies_kind: (!kinds.is_empty()).then_some(SpaceList(kinds)),
            });
        }
        let calculated = v
            .effective_initial()
            .is_some_and(|i| i != md::Initial::Exact);
        if v.causality == Causality::CalculatedParameter
            || (v.causality == Causality::Output && calculated)
        {
            // No dependencies attribute: the unknown may depend on every input and parameter.
            initial.push(Unknown {
                index,
                dependencies: None,
                dependencies_kind: None,
            });
        }
    }
    Ok(md::ModelStructure {
        outputs: Some(UnknownList { unknowns: outputs }),
        derivatives: None,
        initial_unknowns: Some(UnknownList { unknowns: initial }),
    })
}

/// The modelDescription of `M`, with its GUID, checked against every rule.
pub fn describe<M: FmuModel>() -> Result<md::ModelDescription, DescribeError> {
    let info = M::info();
    let refs = value_references(&info.variables);
    let variables = info
        .variables
        .iter()
        .zip(refs)
        .map(|(v, r)| scalar_variable(v, r))
        .collect();
    let mut categories: Vec<md::Category> = Category::ALL
        .iter()
        .map(|c| md::Category {
            name: c.name().into(),
            description: Some(c.description().into()),
        })
        .collect();
    categories.push(md::Category {
        name: LOG_ALL.into(),
        description: Some("Every category".into()),
    });
    let e = info.default_experiment;
    let mut out = md::ModelDescription {
        fmi_version: "2.0".into(),
        model_name: info.model_name.into(),
        guid: String::new(),
        description: Some(info.description.into()),
        author: Some(info.author.into()),
        version: Some(info.version.into()),
        generation_tool: Some(concat!("fmu-export ", env!("CARGO_PKG_VERSION")).into()),
        variable_naming_convention: Some(md::NamingConvention::Structured),
        number_of_event_indicators: None,
        model_exchange: None,
        co_simulation: Some(md::CoSimulation {
            model_identifier: info.model_identifier.into(),
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            can_handle_variable_communication_step_size: true,
            ..Default::default()
        }),
        unit_definitions: Some(units(info)?),
        log_categories: Some(md::LogCategories { categories }),
        default_experiment: Some(md::DefaultExperiment {
            start_time: Some(e.start_time),
            stop_time: Some(e.stop_time),
            tolerance: None,
            step_size: Some(e.step_size),
        }),
        model_variables: md::ModelVariables { variables },
        model_structure: structure(info)?,
    };
    out.guid = md::derive_guid(&out).map_err(DescribeError::Xml)?;
    md::validate(&out).map_err(DescribeError::Rules)?;
    Ok(out)
}

/// The modelDescription.xml text of `M`.
pub fn description_xml<M: FmuModel>() -> Result<String, DescribeError> {
    md::to_xml(&describe::<M>()?).map_err(DescribeError::Xml)
}

/// What is derived from a variable table once per process: the description text, its GUID, the
/// documentation page, and the lookup from value reference to table row.
pub struct Derived {
    /// The GUID.
    pub guid: String,
    /// modelDescription.xml.
    pub xml: std::ffi::CString,
    /// documentation/index.html.
    pub html: std::ffi::CString,
    /// For each base type, the table row of each value reference.
    pub rows: std::collections::HashMap<BaseType, Vec<usize>>,
}

/// Holds [`Derived`] once computed, or the reason it could not be (as C text, `error: ...`).
#[derive(Default)]
pub struct DerivedCache(std::sync::OnceLock<Result<Derived, std::ffi::CString>>);

fn derive<M: FmuModel>() -> Result<Derived, String> {
    let description = describe::<M>().map_err(|e| e.to_string())?;
    let xml = md::to_xml(&description).map_err(|e| e.to_string())?;
    let html = crate::docs::documentation::<M>(&description);
    let mut rows = std::collections::HashMap::<BaseType, Vec<usize>>::new();
    for (row, v) in M::info().variables.iter().enumerate() {
        rows.entry(v.value.base_type()).or_default().push(row);
    }
    let c = |s: String| std::ffi::CString::new(s).map_err(|e| format!("text contains NUL: {e}"));
    Ok(Derived {
        guid: description.guid,
        xml: c(xml)?,
        html: c(html)?,
        rows,
    })
}

/// The derived facts of `M`, computed on first use; or the reason they cannot be.
pub fn derived_or_reason<M: FmuModel>() -> &'static Result<Derived, std::ffi::CString> {
    M::info().derived.0.get_or_init(|| {
        derive::<M>().map_err(|e| {
            let text = format!("error: {e}").replace('\0', "?");
            std::ffi::CString::new(text).unwrap_or_default()
        })
    })
}

/// The derived facts of `M`, computed on first use.
pub fn derived<M: FmuModel>() -> Result<&'static Derived, &'static str> {
    derived_or_reason::<M>()
        .as_ref()
        .map_err(|e| e.to_str().unwrap_or("error: invalid variable table"))
}

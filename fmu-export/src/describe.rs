//! The modelDescription of a model, derived from its variable table alone.

use crate::instance::SetRule;
use crate::logging::{Category, LOG_ALL};
use crate::model::{BaseType, EnumType, FmuModel, ModelInfo, Value, Variable};
use model_description as md;
use model_description::{Causality, DependencyKind, SpaceList, Unknown, UnknownList};
use std::collections::BTreeSet;
use std::fmt;

pub mod arrays;

/// The units: parsed from the Modelica/FMI unit syntax, with the parser the derive checks a
/// field's unit with at compile time.
pub use model_description::units::{is_known_unit, parse_unit, UnitError, CUSTOMARY_ORDER};

/// The display units offered with a unit: what engineers read values in. Declared in
/// UnitDefinitions of both standards with the factor and offset the unit parser gives; a
/// variable shows one by default only where its `display_unit` says so.
pub const DISPLAY_UNITS: &[(&str, &[&str])] = &[
    ("m", &["mm"]),
    ("s", &["ms"]),
    ("rad", &["deg"]),
    ("rad/s", &["deg/s", "rpm"]),
    ("m/s", &["mm/s", "km/h"]),
    ("N", &["kN"]),
    ("N/m", &["N/mm", "kN/m"]),
    ("N.s/m", &["kN.s/m"]),
    ("N.m", &["kN.m"]),
    ("K", &["degC"]),
    ("Pa", &["kPa", "bar", "MPa"]),
    ("W", &["kW"]),
    ("J", &["kJ", "kW.h"]),
    ("C", &["A.h"]),
    ("m3/s", &["l/min"]),
];

/// The UnitDefinitions entry of `name`, offering its conventional display units and `chosen`
/// (the display units variables of this unit show by default), or why it cannot be declared.
fn unit_definition(name: &str, chosen: &[&str]) -> Result<md::Unit, String> {
    let unit = parse_unit(name).map_err(|e| e.to_string())?;
    let conventional = DISPLAY_UNITS
        .iter()
        .find(|d| d.0 == name)
        .map_or(&[][..], |d| d.1);
    let mut display_units: Vec<md::DisplayUnit> = vec![];
    for &d in conventional.iter().chain(chosen) {
        if display_units.iter().any(|u| u.name == d) {
            continue;
        }
        let shown = parse_unit(d).map_err(|e| format!("display unit: {e}"))?;
        let (factor, offset) = unit
            .display(&shown)
            .map_err(|why| md::units::not_a_display_unit(d, name, &why))?;
        display_units.push(md::DisplayUnit {
            name: d.into(),
            factor,
            offset,
        });
    }
    Ok(md::Unit {
        name: name.to_string(),
        base_unit: Some(unit.base_unit()),
        display_units,
    })
}

/// Why no description could be made.
#[derive(Debug, Clone, PartialEq)]
pub enum DescribeError {
    /// A variable's unit (or display unit) is no unit, or the display unit is not one of the
    /// unit.
    BadUnit {
        /// The variable.
        variable: &'static str,
        /// Why.
        reason: String,
    },
    /// An enumeration type that cannot be declared.
    BadEnumeration {
        /// A variable of the type.
        variable: &'static str,
        /// Why.
        reason: String,
    },
    /// A dependency that names no variable, or one that cannot be depended on, or with a kind the
    /// standard does not allow for it.
    BadDependency {
        /// The variable whose dependency it is.
        variable: &'static str,
        /// The name it gave.
        dependency: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
    /// A state derivative row that does not point at a usable state.
    BadDerivative {
        /// The derivative row.
        variable: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The description breaks FMI 2.0 rules.
    Rules(md::Violations),
    /// The FMI 3.0 description breaks an FMI 3.0 rule.
    Fmi3(String),
    /// XML could not be written.
    Xml(md::XmlError),
}

impl fmt::Display for DescribeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DescribeError::BadUnit { variable, reason }
            | DescribeError::BadEnumeration { variable, reason } => {
                write!(f, "variable '{variable}': {reason}")
            }
            DescribeError::BadDependency {
                variable,
                dependency,
                reason,
            } => write!(f, "'{variable}' depends on '{dependency}': {reason}"),
            DescribeError::BadDerivative { variable, reason } => {
                write!(f, "state derivative '{variable}': {reason}")
            }
            DescribeError::Rules(v) => v.fmt(f),
            DescribeError::Fmi3(reason) => write!(f, "FMI 3.0 description: {reason}"),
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

/// Whether `v` is a continuous Real input (one that may be ramped and differentiated against).
pub fn is_continuous_input<M>(v: &Variable<M>) -> bool {
    v.causality == Causality::Input
        && v.variability == md::Variability::Continuous
        && v.value.base_type() == BaseType::Real
}

/// The rows of the state derivatives and of their states, in state-vector (table) order.
pub fn state_rows<M>(vars: &[Variable<M>]) -> Result<(Vec<usize>, Vec<usize>), DescribeError> {
    let mut derivatives = vec![];
    let mut states = vec![];
    for (i, v) in vars.iter().enumerate() {
        let Some(state) = v.derivative_of else {
            continue;
        };
        let bad = |reason: String| DescribeError::BadDerivative {
            variable: v.name,
            reason,
        };
        let j = vars
            .iter()
            .position(|s| s.name == state)
            .ok_or_else(|| bad(format!("'{state}' is no variable")))?;
        let s = &vars[j];
        if s.value.base_type() != BaseType::Real
            || s.variability != md::Variability::Continuous
            || v.value.base_type() != BaseType::Real
            || v.variability != md::Variability::Continuous
        {
            return Err(bad(format!(
                "it and its state '{state}' must be continuous Reals"
            )));
        }
        if states.contains(&j) {
            return Err(bad(format!("'{state}' has another derivative already")));
        }
        if !s.value.has_setter() {
            return Err(bad(format!(
                "state '{state}' has no setter, so fmi2SetContinuousStates could not set it"
            )));
        }
        derivatives.push(i);
        states.push(j);
    }
    Ok((derivatives, states))
}

fn scalar_variable<M>(
    v: &Variable<M>,
    value_reference: u32,
    derivative: Option<u32>,
) -> md::ScalarVariable {
    let kind = match &v.value {
        Value::Real {
            unit,
            display_unit,
            start,
            min,
            max,
            nominal,
            ..
        } => md::VariableKind::Real(md::RealAttributes {
            unit: Some((*unit).to_string()),
            display_unit: display_unit.map(str::to_string),
            start: *start,
            min: *min,
            max: *max,
            nominal: *nominal,
            derivative,
            ..Default::default()
        }),
        Value::Integer {
            enumeration: Some(e),
            start,
            min,
            max,
            ..
        } => md::VariableKind::Enumeration(md::EnumerationAttributes {
            declared_type: e.name.to_string(),
            start: *start,
            min: *min,
            max: *max,
        }),
        Value::Integer {
            start, min, max, ..
        } => md::VariableKind::Integer(md::IntegerAttributes {
            start: *start,
            min: *min,
            max: *max,
            ..Default::default()
        }),
        Value::Boolean { start, .. } => md::VariableKind::Boolean(md::BooleanAttributes {
            start: *start,
            ..Default::default()
        }),
        Value::String { start, .. } => md::VariableKind::String(md::StringAttributes {
            start: start.map(str::to_string),
            ..Default::default()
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

/// The UnitDefinitions of the table's Real variables and of `also` (units FMI 3.0 adds): those
/// of [`CUSTOMARY_ORDER`] in its order, then the others in the order of first use.
fn units<M>(info: &ModelInfo<M>, also: &[&'static str]) -> Result<Vec<md::Unit>, DescribeError> {
    // (unit, the display units its variables choose, the first variable using it)
    let mut used: Vec<(&'static str, Vec<&'static str>, &'static str)> = vec![];
    let reals = info.variables.iter().filter_map(|v| match &v.value {
        Value::Real {
            unit, display_unit, ..
        } => Some((*unit, *display_unit, v.name)),
        _ => None,
    });
    for (unit, display, variable) in reals.chain(also.iter().map(|&u| (u, None, "time"))) {
        let i = match used.iter().position(|u| u.0 == unit) {
            Some(i) => i,
            None => {
                used.push((unit, vec![], variable));
                used.len() - 1
            }
        };
        if let Some(d) = display.filter(|d| !used[i].1.contains(d)) {
            used[i].1.push(d);
        }
    }
    let order = |u: &str| CUSTOMARY_ORDER.iter().position(|k| *k == u);
    used.sort_by_key(|u| order(u.0).unwrap_or(usize::MAX));
    used.iter()
        .map(|(unit, chosen, variable)| {
            unit_definition(unit, chosen)
                .map_err(|reason| DescribeError::BadUnit { variable, reason })
        })
        .collect()
}

/// The enumeration types of the table's variables, each once, in the order of first use; two
/// different types of one name are refused.
fn enumerations<M>(info: &ModelInfo<M>) -> Result<Vec<&'static EnumType>, DescribeError> {
    let mut types: Vec<&'static EnumType> = vec![];
    for v in &info.variables {
        let Value::Integer {
            enumeration: Some(e),
            ..
        } = &v.value
        else {
            continue;
        };
        match types.iter().find(|t| t.name == e.name) {
            Some(t) if *t != *e => {
                return Err(DescribeError::BadEnumeration {
                    variable: v.name,
                    reason: format!(
                        "its type '{}' is not the type of that name another variable has",
                        e.name
                    ),
                })
            }
            Some(_) => {}
            None => types.push(e),
        }
    }
    for e in &types {
        for (i, item) in e.items.iter().enumerate() {
            if e.items[..i]
                .iter()
                .any(|o| o.value == item.value || o.name == item.name)
            {
                let variable = info.variables.iter().find(|v| {
                    matches!(v.value,
                    Value::Integer { enumeration: Some(t), .. } if t.name == e.name)
                });
                return Err(DescribeError::BadEnumeration {
                    variable: variable.map_or("", |v| v.name),
                    reason: format!(
                        "enumeration '{}': item '{}' = {} repeats a name or a value",
                        e.name, item.name, item.value
                    ),
                });
            }
        }
    }
    Ok(types)
}

fn items(e: &EnumType) -> Vec<md::Item> {
    e.items
        .iter()
        .map(|i| md::Item {
            name: i.name.into(),
            value: i64::from(i.value),
            description: (!i.description.is_empty()).then(|| i.description.into()),
        })
        .collect()
}

/// FMI 2.0's TypeDefinitions of the table: its enumerations.
fn type_definitions<M>(info: &ModelInfo<M>) -> Result<Option<md::TypeDefinitions>, DescribeError> {
    let types = enumerations(info)?;
    Ok((!types.is_empty()).then(|| md::TypeDefinitions {
        types: types
            .iter()
            .map(|e| md::SimpleType {
                name: e.name.into(),
                description: (!e.description.is_empty()).then(|| e.description.into()),
                kind: md::SimpleTypeKind::Enumeration(md::EnumerationType {
                    quantity: None,
                    items: items(e),
                }),
            })
            .collect(),
    }))
}

/// FMI 3.0's TypeDefinitions of the table: its enumerations.
fn type_definitions3<M>(
    info: &ModelInfo<M>,
) -> Result<Option<md::fmi3::TypeDefinitions3>, DescribeError> {
    use md::fmi3::{EnumerationType3, TypeDefinition3, TypeDefinitions3};
    let types = enumerations(info)?;
    Ok((!types.is_empty()).then(|| TypeDefinitions3 {
        types: types
            .iter()
            .map(|e| {
                TypeDefinition3::EnumerationType(EnumerationType3 {
                    name: e.name.into(),
                    description: (!e.description.is_empty()).then(|| e.description.into()),
                    quantity: None,
                    items: items(e),
                })
            })
            .collect(),
    }))
}

/// What a dependency names, as ModelStructure sees it.
#[derive(Clone, Copy, PartialEq)]
enum Known {
    /// An input or a continuous state: a known in continuous time and at communication points.
    Continuous,
    /// A parameter (or other variable) with `initial = exact`: a known at initialization only.
    Initial,
    /// Something computed at initialization (a calculated parameter, a calculated state): its own
    /// dependencies stand in for it there.
    Computed,
}

fn structure<M>(info: &ModelInfo<M>) -> Result<md::ModelStructure, DescribeError> {
    let vars = &info.variables;
    let (derivatives, states) = state_rows(vars)?;
    let initial_exact = |v: &Variable<M>| v.effective_initial() == Some(md::Initial::Exact);
    let classify = |owner: &'static str, name: &'static str| {
        let bad = |reason| DescribeError::BadDependency {
            variable: owner,
            dependency: name,
            reason,
        };
        let row = vars
            .iter()
            .position(|v| v.name == name)
            .ok_or(bad("no variable has that name"))?;
        let v = &vars[row];
        let known = if v.causality == Causality::Input || states.contains(&row) {
            Known::Continuous
        } else if v.causality == Causality::Parameter && initial_exact(v) {
            Known::Initial
        } else if v.causality == Causality::CalculatedParameter {
            Known::Computed
        } else {
            return Err(bad("only inputs, states and parameters can be depended on"));
        };
        Ok((row, known))
    };
    let index = |row: usize| row as u32 + 1;

    // Outputs and Derivatives: the inputs and states, with their kinds.
    let continuous = |row: usize| -> Result<Unknown, DescribeError> {
        let v = &vars[row];
        let mut deps = vec![];
        for &(name, kind) in v.depends_on {
            let (dep, known) = classify(v.name, name)?;
            if known != Known::Continuous {
                continue;
            }
            if vars[dep].value.base_type() != BaseType::Real && kind != DependencyKind::Dependent {
                return Err(DescribeError::BadDependency {
                    variable: v.name,
                    dependency: name,
                    reason: "a known that is not Real can only be 'dependent'",
                });
            }
            deps.push((index(dep), kind));
        }
        deps.sort_by_key(|d| d.0);
        deps.dedup_by_key(|d| d.0);
        let (ids, kinds): (Vec<u32>, Vec<DependencyKind>) = deps.into_iter().unzip();
        Ok(Unknown {
            index: index(row),
            dependencies: Some(SpaceList(ids)),
            dependencies_kind: (!kinds.is_empty()).then_some(SpaceList(kinds)),
        })
    };

    // InitialUnknowns: inputs, states with initial exact and parameters; what is itself computed
    // at initialization is replaced by what it depends on.
    fn initial_knowns<M>(
        row: usize,
        vars: &[Variable<M>],
        classify: &dyn Fn(&'static str, &'static str) -> Result<(usize, Known), DescribeError>,
        computed_states: &[usize],
        seen: &mut BTreeSet<usize>,
        out: &mut BTreeSet<u32>,
    ) -> Result<(), DescribeError> {
        if !seen.insert(row) {
            return Ok(());
        }
        for &(name, _) in vars[row].depends_on {
            let (dep, known) = classify(vars[row].name, name)?;
            if known == Known::Computed || computed_states.contains(&dep) {
                initial_knowns(dep, vars, classify, computed_states, seen, out)?;
            } else {
                out.insert(dep as u32 + 1);
            }
        }
        Ok(())
    }
    let calculated = |v: &Variable<M>| {
        v.effective_initial()
            .is_some_and(|i| i != md::Initial::Exact)
    };
    let computed_states: Vec<usize> = states
        .iter()
        .copied()
        .filter(|&r| calculated(&vars[r]))
        .collect();

    let mut outputs = vec![];
    let mut initial = vec![];
    for (row, v) in vars.iter().enumerate() {
        if v.causality == Causality::Output {
            outputs.push(continuous(row)?);
        }
        let state_or_derivative = states.contains(&row) || derivatives.contains(&row);
        if v.causality == Causality::CalculatedParameter
            || ((v.causality == Causality::Output || state_or_derivative) && calculated(v))
        {
            let mut deps = BTreeSet::new();
            initial_knowns(
                row,
                vars,
                &classify,
                &computed_states,
                &mut BTreeSet::new(),
                &mut deps,
            )?;
            initial.push(Unknown {
                index: index(row),
                dependencies: Some(SpaceList(deps.into_iter().collect())),
                dependencies_kind: None,
            });
        }
    }
    let derivative_list = derivatives
        .iter()
        .map(|&r| continuous(r))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(md::ModelStructure {
        outputs: Some(UnknownList { unknowns: outputs }),
        derivatives: (!derivative_list.is_empty()).then_some(UnknownList {
            unknowns: derivative_list,
        }),
        initial_unknowns: Some(UnknownList { unknowns: initial }),
    })
}

/// The modelDescription of `M`, with its GUID, checked against every rule.
pub fn describe<M: FmuModel>() -> Result<md::ModelDescription, DescribeError> {
    let info = M::info();
    let refs = value_references(&info.variables);
    let (derivatives, states) = state_rows(&info.variables)?;
    let variables = info
        .variables
        .iter()
        .enumerate()
        .zip(refs)
        .map(|((row, v), r)| {
            let derivative = derivatives
                .iter()
                .position(|&d| d == row)
                .map(|k| states[k] as u32 + 1);
            scalar_variable(v, r, derivative)
        })
        .collect();
    let caps = info.capabilities;
    let mut categories: Vec<md::Category> = Category::ALL
        .iter()
        .filter(|&&c| c != Category::Solver || caps.solver_statistics)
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
        number_of_event_indicators: Some(caps.event_indicators as u32),
        model_exchange: Some(md::ModelExchange {
            model_identifier: info.model_identifier.into(),
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: caps.directional_derivatives,
            // fmi2CompletedIntegratorStep does nothing here: no model needs it.
            completed_integrator_step_not_needed: true,
            ..Default::default()
        }),
        co_simulation: Some(md::CoSimulation {
            model_identifier: info.model_identifier.into(),
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            can_handle_variable_communication_step_size: true,
            provides_directional_derivative: caps.directional_derivatives,
            can_interpolate_inputs: caps.interpolates_inputs,
            max_output_derivative_order: u32::from(caps.output_derivatives),
            ..Default::default()
        }),
        unit_definitions: Some(md::UnitDefinitions {
            units: units(info, &[])?,
        }),
        type_definitions: type_definitions(info)?,
        log_categories: Some(md::LogCategories { categories }),
        default_experiment: Some(md::DefaultExperiment {
            start_time: Some(e.start_time),
            stop_time: Some(e.stop_time),
            tolerance: e.tolerance,
            step_size: Some(e.step_size),
        }),
        model_variables: md::ModelVariables { variables },
        model_structure: structure(info)?,
        annotations: Default::default(),
    };
    out.guid = md::derive_guid(&out).map_err(DescribeError::Xml)?;
    md::validate(&out).map_err(DescribeError::Rules)?;
    Ok(out)
}

/// The modelDescription.xml text of `M`.
pub fn description_xml<M: FmuModel>() -> Result<String, DescribeError> {
    md::to_xml(&describe::<M>()?).map_err(DescribeError::Xml)
}

/// The FMI 3.0 value references of a table of `rows` variables with `indicators` event
/// indicators: the independent variable `time` is 0 (unless the table has its own, which keeps its
/// row's reference), table row `r` is `r + 1` (so that a reference is the FMI 2.0 ModelStructure
/// index of the same variable), and event indicator `k` (from 0) is `rows + 1 + k`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fmi3References {
    /// Number of table rows.
    pub rows: usize,
    /// Number of event indicators.
    pub indicators: usize,
}

impl Fmi3References {
    /// The reference of `time`.
    pub const TIME: u32 = 0;

    /// The reference of table row `row`.
    pub const fn row(row: usize) -> u32 {
        row as u32 + 1
    }

    /// The reference of event indicator `k` (from 0).
    pub const fn indicator(self, k: usize) -> u32 {
        (self.rows + 1 + k) as u32
    }
}

/// Whether the table declares its own independent variable (then FMI 3.0 adds no `time`).
pub fn has_own_time<M>(vars: &[Variable<M>]) -> bool {
    vars.iter().any(|v| v.causality == Causality::Independent)
}

/// The name of event indicator `k` (from 0) as an FMI 3.0 variable.
pub fn event_indicator_name(k: usize) -> String {
    format!("event_indicator_{}", k + 1)
}

/// The FMI 3.0 variable of a group of table rows (one row, or the elements of an array): the
/// first row's attributes, every row's start value.
fn variable3<M>(
    rows: &[Variable<M>],
    group: &arrays::Group,
    vr: u32,
    derivative: Option<u32>,
) -> md::fmi3::Variable3 {
    use md::fmi3::Variable3;
    use md::fmi3::{Boolean3, Dimension, Enumeration3, Float64, Int32, String3, StringStart};
    let v = &rows[0];
    let (name, description) = (group.name.clone(), Some(v.description.to_string()));
    let (causality, variability, initial) = (Some(v.causality), Some(v.variability), v.initial);
    let dimensions: Vec<Dimension> = group.dims.iter().map(|&n| Dimension::fixed(n)).collect();
    // Every element's start, or none (the elements of an array have a start or not alike).
    fn starts<M, T>(
        rows: &[Variable<M>],
        of: impl Fn(&Value<M>) -> Option<T>,
    ) -> Option<SpaceList<T>> {
        rows.iter()
            .map(|r| of(&r.value))
            .collect::<Option<Vec<T>>>()
            .map(SpaceList)
    }
    macro_rules! element {
        ($ty:ident { $($f:ident: $x:expr),* }) => {
            $ty {
                name,
                value_reference: vr,
                description,
                causality,
                variability,
                initial,
                dimensions,
                $($f: $x,)*
                ..Default::default()
            }
        };
    }
    match &v.value {
        Value::Real {
            unit,
            display_unit,
            min,
            max,
            nominal,
            ..
        } => Variable3::Float64(element!(Float64 {
            unit: Some((*unit).to_string()),
            display_unit: display_unit.map(str::to_string),
            min: *min,
            max: *max,
            nominal: *nominal,
            start: starts(rows, |x| match x {
                Value::Real { start, .. } => *start,
                _ => None,
            }),
            derivative: derivative
        })),
        Value::Integer {
            enumeration: Some(e),
            min,
            max,
            ..
        } => Variable3::Enumeration(element!(Enumeration3 {
            declared_type: e.name.to_string(),
            min: min.map(i64::from),
            max: max.map(i64::from),
            start: starts(rows, |x| match x {
                Value::Integer { start, .. } => start.map(i64::from),
                _ => None,
            })
        })),
        Value::Integer { min, max, .. } => Variable3::Int32(element!(Int32 {
            min: *min,
            max: *max,
            start: starts(rows, |x| match x {
                Value::Integer { start, .. } => *start,
                _ => None,
            })
        })),
        Value::Boolean { .. } => Variable3::Boolean(element!(Boolean3 {
            start: starts(rows, |x| match x {
                Value::Boolean { start, .. } => *start,
                _ => None,
            })
        })),
        Value::String { start, .. } => Variable3::String(element!(String3 {
            start: start
                .map(|s| StringStart {
                    value: s.to_string(),
                })
                .into_iter()
                .collect()
        })),
    }
}

/// The FMI 3.0 modelDescription of `M`, from the same table as [`describe`] (whose checks it
/// relies on: call that first), with its instantiation token.
pub fn describe3<M: FmuModel>(
    fmi2: &md::ModelDescription,
) -> Result<md::fmi3::ModelDescription3, DescribeError> {
    use md::fmi3::*;
    let info = M::info();
    let caps = info.capabilities;
    let refs = Fmi3References {
        rows: info.variables.len(),
        indicators: caps.event_indicators,
    };
    let rule = DescribeError::Fmi3;
    let groups = arrays::groups(&info.variables)?;
    // The reference each row is known by to the host: its group's first row's.
    let mut host_ref = vec![0; info.variables.len()];
    for g in &groups {
        host_ref[g.first..g.first + g.len].fill(Fmi3References::row(g.first));
    }
    // A table with its own independent variable keeps it (at its row's reference); otherwise FMI
    // 3.0's required one is added as `time`, reference 0.
    let own_time = has_own_time(&info.variables);
    let added_time = (!own_time).then(|| "time".to_string());
    for reserved in added_time
        .into_iter()
        .chain((0..refs.indicators).map(event_indicator_name))
    {
        if info.variables.iter().any(|v| v.name == reserved) {
            return Err(rule(format!(
                "variable '{reserved}': FMI 3.0 gives this name to a variable of its own (the \
                 independent variable or an event indicator); rename it"
            )));
        }
    }
    // A continuous Float64 of FMI 3.0's own: the added time, the event indicators.
    let added = |name: String, vr: u32, causality, description: &str, unit: &str| {
        Variable3::Float64(Float64 {
            name,
            value_reference: vr,
            description: Some(description.to_string()),
            causality: Some(causality),
            variability: Some(md::Variability::Continuous),
            initial: None,
            unit: Some(unit.into()),
            ..Default::default()
        })
    };
    let mut variables = vec![];
    if !own_time {
        variables.push(added(
            "time".into(),
            Fmi3References::TIME,
            Causality::Independent,
            "Simulation time",
            "s",
        ));
    }
    // The `derivative` attribute names the state by its FMI 2.0 index, which is its FMI 3.0
    // reference (Fmi3References); an array's derivative, element by element, the elements of one
    // state array of its dimensions.
    let derivative_of = |row: usize| match &fmi2.model_variables.variables[row].kind {
        md::VariableKind::Real(r) => r.derivative,
        _ => None,
    };
    for g in &groups {
        let derivative = derivative_of(g.first);
        if let (Some(d), false) = (derivative, g.dims.is_empty()) {
            let state = groups.iter().find(|s| Fmi3References::row(s.first) == d);
            let elementwise = (0..g.len).all(|k| derivative_of(g.first + k) == Some(d + k as u32));
            if state.is_none_or(|s| s.dims != g.dims) || !elementwise {
                return Err(rule(format!(
                    "'{}': the elements of an array derivative are the derivatives of the \
                     elements of one state array of the same dimensions, in order",
                    g.name
                )));
            }
        }
        let rows = &info.variables[g.first..g.first + g.len];
        variables.push(variable3(rows, g, Fmi3References::row(g.first), derivative));
    }
    for k in 0..refs.indicators {
        variables.push(added(
            event_indicator_name(k),
            refs.indicator(k),
            Causality::Local,
            &format!(
                "Event indicator {} of Model Exchange: an event where it changes sign",
                k + 1
            ),
            "1",
        ));
    }
    // FMI 2.0's indices are the FMI 3.0 references of the same rows (Fmi3References); an array
    // is one unknown, which depends on what any of its elements depends on (on the whole array of
    // a dependency, dependent where its elements' kinds differ).
    let unknowns = |list: &Option<md::UnknownList>| -> Vec<Unknown3> {
        let mut out: Vec<Unknown3> = vec![];
        // The unknowns with an element that depends on everything (no dependency list).
        let mut on_all = BTreeSet::new();
        for u in list.iter().flat_map(|l| &l.unknowns) {
            let vr = host_ref[u.index as usize - 1];
            if u.dependencies.is_none() {
                on_all.insert(vr);
            }
            let at = match out.iter().position(|o| o.value_reference == vr) {
                Some(at) => at,
                None => {
                    out.push(Unknown3 {
                        value_reference: vr,
                        dependencies: u.dependencies.as_ref().map(|_| SpaceList(vec![])),
                        dependencies_kind: u.dependencies_kind.as_ref().map(|_| SpaceList(vec![])),
                    });
                    out.len() - 1
                }
            };
            let known = u.dependencies.iter().flat_map(|d| &d.0);
            for (k, &d) in known.enumerate() {
                let d = host_ref[d as usize - 1];
                let kind = u.dependencies_kind.as_ref().map(|k_| k_.0[k]);
                let o = &mut out[at];
                let deps = o.dependencies.get_or_insert_with(SpaceList::default);
                match deps.0.iter().position(|&x| x == d) {
                    Some(i) => {
                        if let (Some(kinds), Some(kind)) = (&mut o.dependencies_kind, kind) {
                            if kinds.0[i] != kind {
                                kinds.0[i] = DependencyKind::Dependent;
                            }
                        }
                    }
                    None => {
                        deps.0.push(d);
                        if let (Some(kinds), Some(kind)) = (&mut o.dependencies_kind, kind) {
                            kinds.0.push(kind);
                        }
                    }
                }
            }
        }
        for o in &mut out {
            if on_all.contains(&o.value_reference) {
                (o.dependencies, o.dependencies_kind) = (None, None);
            }
        }
        out
    };
    let s = &fmi2.model_structure;
    // Its added time is in s, its event indicators in 1.
    let also: &[&str] = if refs.indicators > 0 {
        &["s", "1"]
    } else {
        &["s"]
    };
    let units = units(info, also)?;
    let id = info.model_identifier.to_string();
    let derivatives_provided = caps.directional_derivatives;
    let mut out = ModelDescription3 {
        fmi_version: "3.0".into(),
        model_name: fmi2.model_name.clone(),
        instantiation_token: String::new(),
        description: fmi2.description.clone(),
        author: fmi2.author.clone(),
        version: fmi2.version.clone(),
        generation_tool: fmi2.generation_tool.clone(),
        variable_naming_convention: fmi2.variable_naming_convention,
        model_exchange: Some(ModelExchange3 {
            model_identifier: id.clone(),
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivatives: derivatives_provided,
            provides_adjoint_derivatives: derivatives_provided,
            ..Default::default()
        }),
        co_simulation: Some(CoSimulation3 {
            model_identifier: id,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivatives: derivatives_provided,
            provides_adjoint_derivatives: derivatives_provided,
            can_handle_variable_communication_step_size: true,
            max_output_derivative_order: u32::from(caps.output_derivatives),
            ..Default::default()
        }),
        scheduled_execution: None,
        unit_definitions: Some(UnitDefinitions3 { units }),
        type_definitions: type_definitions3(info)?,
        log_categories: fmi2.log_categories.clone().map(|c| LogCategories3 {
            categories: c.categories,
        }),
        default_experiment: fmi2.default_experiment.clone(),
        model_variables: ModelVariables3 { variables },
        model_structure: ModelStructure3 {
            outputs: unknowns(&s.outputs),
            derivatives: unknowns(&s.derivatives),
            initial_unknowns: unknowns(&s.initial_unknowns),
            event_indicators: (0..refs.indicators)
                .map(|k| Unknown3 {
                    value_reference: refs.indicator(k),
                    dependencies: None,
                    dependencies_kind: None,
                })
                .collect(),
            ..Default::default()
        },
        annotations: Default::default(),
    };
    out.instantiation_token = derive_token(&out).map_err(DescribeError::Xml)?;
    let problems = check3(&out);
    if !problems.is_empty() {
        return Err(rule(problems.join("; ")));
    }
    Ok(out)
}

/// What is derived from a variable table once per process for the instance's calls: the lookups
/// from value reference to table row. The descriptions of both standards ([`description`],
/// [`derived3`]) and the texts the packager reads ([`Texts`]) are built apart, when first asked
/// for: a host's first fmi2Instantiate of a stamped binary builds none of them (see
/// [`crate::stamp`]; building and hashing the description was 80 to 100 us of a cold process's
/// first run, in which a whole short run of a small model takes 60 us).
pub struct Derived {
    /// The base type of each table row (FMI 3.0 references are rows: see [`Fmi3References`]).
    pub types: Vec<BaseType>,
    /// Whether FMI 3.0 reference 0 is the added `time` (false: the table has its own).
    pub added_time: bool,
    /// For each base type (by discriminant), the table row of each value reference.
    pub rows: [Vec<usize>; BaseType::ALL.len()],
    /// For each table row, the states in which a set call sets it without further question.
    pub set_now: Vec<crate::state_machine::Mask>,
    /// For each table row, whether it is a continuous Real input.
    pub continuous_input: Vec<bool>,
    /// The table rows of the continuous states, in state-vector order.
    pub states: Vec<usize>,
    /// The table rows of their derivatives, in the same order.
    pub derivatives: Vec<usize>,
    /// The table rows of the continuous Real inputs, in table order.
    pub continuous_inputs: Vec<usize>,
    /// For each table row, the number of values its FMI 3.0 reference stands for: 1 for a scalar,
    /// N at the first row of an array of N elements, 0 at its other rows (which have no
    /// reference of the host's: see [`arrays`]).
    pub elements3: Vec<u32>,
    /// Whether any FMI 3.0 variable is an array (else each reference stands for one value).
    pub has_arrays: bool,
}

/// The texts of an FMU built from a model, for the packager, built on first use.
pub struct Texts {
    /// modelDescription.xml.
    pub xml: std::ffi::CString,
    /// The FMI 3.0 modelDescription.xml.
    pub xml3: std::ffi::CString,
    /// documentation/index.html.
    pub html: std::ffi::CString,
}

/// Holds [`Derived`], the descriptions ([`description`], [`derived3`]) and [`Texts`] once
/// computed, or the reason they could not be (as C text, `error: ...`).
#[derive(Default)]
pub struct DerivedCache {
    tables: std::sync::OnceLock<Result<Derived, std::ffi::CString>>,
    fmi2: std::sync::OnceLock<Result<md::ModelDescription, std::ffi::CString>>,
    fmi3: std::sync::OnceLock<Result<md::fmi3::ModelDescription3, std::ffi::CString>>,
    texts: std::sync::OnceLock<Result<Texts, std::ffi::CString>>,
}

fn derive<M: FmuModel>() -> Result<Derived, String> {
    let mut rows: [Vec<usize>; BaseType::ALL.len()] = Default::default();
    for (row, v) in M::info().variables.iter().enumerate() {
        rows[v.value.base_type() as usize].push(row);
    }
    let vars = &M::info().variables;
    let (derivatives, states) = state_rows(vars).map_err(|e| e.to_string())?;
    let continuous_inputs = (0..vars.len())
        .filter(|&i| is_continuous_input(&vars[i]))
        .collect();
    let set_now = vars
        .iter()
        .map(|v| {
            crate::state_machine::Mask::where_true(|state| {
                matches!(crate::instance::set_rule(v, state), SetRule::Apply)
            })
        })
        .collect();
    let mut elements3 = vec![0; vars.len()];
    let groups = arrays::groups(vars).map_err(|e| e.to_string())?;
    for g in &groups {
        elements3[g.first] = g.len as u32;
    }
    Ok(Derived {
        has_arrays: groups.iter().any(|g| !g.dims.is_empty()),
        elements3,
        types: vars.iter().map(|v| v.value.fmi3_type()).collect(),
        added_time: !has_own_time(vars),
        rows,
        set_now,
        continuous_input: vars.iter().map(is_continuous_input).collect(),
        states,
        derivatives,
        continuous_inputs,
    })
}

/// The reason of an error from [`picked`], without its `error: `.
fn unpicked(e: &str) -> String {
    e.strip_prefix("error: ").unwrap_or(e).to_string()
}

fn derive3<M: FmuModel>() -> Result<md::fmi3::ModelDescription3, String> {
    let d = description::<M>().map_err(unpicked)?;
    describe3::<M>(d).map_err(|e| e.to_string())
}

fn texts<M: FmuModel>() -> Result<Texts, String> {
    let d = description::<M>().map_err(unpicked)?;
    let d3 = derived3::<M>().map_err(unpicked)?;
    let c = |s: String| std::ffi::CString::new(s).map_err(|e| format!("text contains NUL: {e}"));
    Ok(Texts {
        xml: c(md::to_xml(d).map_err(|e| e.to_string())?)?,
        xml3: c(md::fmi3::to_xml3(d3).map_err(|e| e.to_string())?)?,
        html: c(crate::docs::documentation::<M>(d, d3))?,
    })
}

/// `error: {e}` as C text.
fn reason(e: String) -> std::ffi::CString {
    let text = format!("error: {e}").replace('\0', "?");
    std::ffi::CString::new(text).unwrap_or_default()
}

/// The derived facts of `M`, computed on first use; or the reason they cannot be.
pub fn derived_or_reason<M: FmuModel>() -> &'static Result<Derived, std::ffi::CString> {
    M::info()
        .derived
        .tables
        .get_or_init(|| derive::<M>().map_err(reason))
}

/// The derived facts of `M`, computed on first use.
pub fn derived<M: FmuModel>() -> Result<&'static Derived, &'static str> {
    picked(derived_or_reason::<M>())
}

/// The FMI 2.0 description of `M` (its `guid` the one an unstamped binary checks: see
/// [`crate::stamp`]), computed on first use.
pub fn description<M: FmuModel>() -> Result<&'static md::ModelDescription, &'static str> {
    picked(
        M::info()
            .derived
            .fmi2
            .get_or_init(|| describe::<M>().map_err(|e| reason(e.to_string()))),
    )
}

/// The FMI 3.0 description of `M` (its `instantiation_token` the one fmi3Instantiate checks),
/// computed on first use.
pub fn derived3<M: FmuModel>() -> Result<&'static md::fmi3::ModelDescription3, &'static str> {
    picked(
        M::info()
            .derived
            .fmi3
            .get_or_init(|| derive3::<M>().map_err(reason)),
    )
}

/// The texts of `M`'s FMU, computed on first use; or the reason they cannot be.
pub fn texts_or_reason<M: FmuModel>() -> &'static Result<Texts, std::ffi::CString> {
    M::info()
        .derived
        .texts
        .get_or_init(|| texts::<M>().map_err(reason))
}

fn picked<T>(r: &'static Result<T, std::ffi::CString>) -> Result<&'static T, &'static str> {
    r.as_ref()
        .map_err(|e| e.to_str().unwrap_or("error: invalid variable table"))
}

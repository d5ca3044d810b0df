//! The FMI 2.0 rules a modelDescription must keep, checked in code. Each broken rule is reported
//! with the rule's name, the variable (where there is one) and what is wrong.

use crate::types::*;
use std::collections::{BTreeSet, HashMap, HashSet};
use std::fmt;

/// A rule of the FMI 2.0 standard (section numbers of FMI 2.0.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Rule {
    /// 2.2.1: fmiVersion is "2.0" and at least one interface is described.
    Header,
    /// 2.2.1: modelIdentifier is a valid C identifier (it names the binary and the symbols).
    ModelIdentifier,
    /// 2.2.7: variable names are unique.
    UniqueName,
    /// 2.2.9: names follow the structured naming convention, if declared.
    StructuredName,
    /// 2.2.7: variables of one base type that share a value reference are aliases, with
    /// identical values: their start values agree.
    UniqueValueReference,
    /// 2.2.7: the combination of causality and variability is allowed.
    CausalityVariability,
    /// 2.2.7: only Real variables may be continuous.
    ContinuousReal,
    /// 2.2.7: the `initial` attribute is allowed for the causality and variability.
    InitialAllowed,
    /// 2.2.7: a start value is given exactly where it is required.
    StartValue,
    /// 2.2.7: min <= start <= max.
    Bounds,
    /// 2.2.2: every unit used is declared, and declared once.
    UnitDeclared,
    /// 2.2.3 / 2.2.7: an Enumeration declares a type of TypeDefinitions with its items, and its
    /// start is one of them.
    DeclaredType,
    /// 2.2.8: ModelStructure/Outputs lists every output, once, in index order.
    Outputs,
    /// 2.2.8: ModelStructure/Derivatives point at variables with a `derivative` attribute.
    Derivatives,
    /// 2.2.8: ModelStructure/InitialUnknowns lists exactly the initial unknowns, in index order.
    InitialUnknowns,
    /// 2.2.8: dependencies are valid indices of allowed variables, matched by dependenciesKind.
    Dependencies,
    /// 4.3.1 / 3.3.1: capability flags are consistent.
    Capabilities,
    /// 2.2.5: the default experiment is consistent.
    DefaultExperiment,
}

impl Rule {
    /// What the rule says, in a few words.
    pub fn summary(self) -> &'static str {
        match self {
            Rule::Header => "fmiVersion must be 2.0 and ModelExchange or CoSimulation present",
            Rule::ModelIdentifier => "modelIdentifier must be a C identifier",
            Rule::UniqueName => "variable names must be unique",
            Rule::StructuredName => "names must follow the structured naming convention",
            Rule::UniqueValueReference => {
                "variables sharing a value reference of one type are aliases: their starts agree"
            }
            Rule::CausalityVariability => "causality and variability must be an allowed pair",
            Rule::ContinuousReal => "only Real variables may be continuous",
            Rule::InitialAllowed => "initial must be allowed for the causality and variability",
            Rule::StartValue => {
                "start is required for initial exact/approx and inputs, forbidden otherwise"
            }
            Rule::Bounds => "min <= start <= max",
            Rule::UnitDeclared => "units must be declared once in UnitDefinitions",
            Rule::DeclaredType => {
                "an Enumeration's declaredType must be an enumeration of TypeDefinitions, its \
                 start one of the items"
            }
            Rule::Outputs => "ModelStructure/Outputs must list every output once, in index order",
            Rule::Derivatives => "Derivatives must point at variables with a derivative attribute",
            Rule::InitialUnknowns => {
                "InitialUnknowns must list exactly the initial unknowns, in index order"
            }
            Rule::Dependencies => "dependencies must be valid and match dependenciesKind",
            Rule::Capabilities => "capability flags must be consistent",
            Rule::DefaultExperiment => "DefaultExperiment must be consistent",
        }
    }
}

/// One broken rule.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// The rule.
    pub rule: Rule,
    /// The variable concerned, if any.
    pub variable: Option<String>,
    /// What is wrong.
    pub detail: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "rule {:?} ({})", self.rule, self.rule.summary())?;
        if let Some(v) = &self.variable {
            write!(f, ", variable '{v}'")?;
        }
        write!(f, ": {}", self.detail)
    }
}

/// Every rule broken by a description, reported together.
#[derive(Debug, Clone, PartialEq)]
pub struct Violations(pub Vec<Violation>);

impl fmt::Display for Violations {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{} FMI 2.0 rule(s) broken:", self.0.len())?;
        for v in &self.0 {
            writeln!(f, "  - {v}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Violations {}

/// Checks every rule; `Ok` when none is broken.
pub fn validate(md: &ModelDescription) -> Result<(), Violations> {
    let found = check(md);
    if found.is_empty() {
        Ok(())
    } else {
        Err(Violations(found))
    }
}

/// The initial value policy of the standard's table in 2.2.7: which `initial` values a causality and
/// variability allow, and the default. `None`: the pair takes no `initial` attribute.
fn initial_policy(c: Causality, v: Variability) -> Option<(&'static [Initial], Initial)> {
    use Causality::*;
    use Initial::*;
    use Variability::*;
    match (c, v) {
        (Parameter, Fixed | Tunable) | (Output | Local, Constant) => Some((&[Exact], Exact)),
        (CalculatedParameter, Fixed | Tunable) | (Local, Fixed | Tunable) => {
            Some((&[Approx, Calculated], Calculated))
        }
        (Output | Local, Discrete | Continuous) => Some((&[Exact, Approx, Calculated], Calculated)),
        _ => None,
    }
}

fn allowed_pair(c: Causality, v: Variability) -> bool {
    use Causality::*;
    use Variability::*;
    matches!(
        (c, v),
        (Parameter | CalculatedParameter | Local, Fixed | Tunable)
            | (Output | Local, Constant)
            | (Input | Output | Local, Discrete | Continuous)
            | (Independent, Continuous)
    )
}

/// The standard's default `initial` for a causality and variability, `None` where it takes none.
pub fn default_initial(c: Causality, v: Variability) -> Option<Initial> {
    initial_policy(c, v).map(|(_, d)| d)
}

/// The effective `initial` of a variable (explicit or default), `None` where it has none.
pub fn effective_initial(v: &ScalarVariable) -> Option<Initial> {
    v.initial
        .or_else(|| default_initial(v.causality(), v.variability()))
}

fn is_c_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c == '_' || c.is_ascii_alphabetic())
        && chars.all(|c| c == '_' || c.is_ascii_alphanumeric())
}

/// The structured naming grammar of 2.2.9, without quoted names:
/// `name = identifier | "der(" identifier ["," unsigned] ")"`,
/// `identifier = bname [indices] {"." bname [indices]}`.
pub fn is_structured_name(name: &str) -> bool {
    if let Some(inner) = name.strip_prefix("der(").and_then(|r| r.strip_suffix(')')) {
        let ident = match inner.rsplit_once(',') {
            Some((id, order)) if is_unsigned(order) => id,
            _ => inner,
        };
        return is_identifier(ident);
    }
    is_identifier(name)
}

fn is_unsigned(s: &str) -> bool {
    !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit())
}

fn is_identifier(s: &str) -> bool {
    !s.is_empty()
        && s.split('.').all(|part| {
            let (base, indices) = match part.find('[') {
                Some(i) => (&part[..i], Some(&part[i..])),
                None => (part, None),
            };
            let indices_ok = indices.is_none_or(|ix| {
                ix.strip_prefix('[')
                    .and_then(|r| r.strip_suffix(']'))
                    .is_some_and(|list| list.split(',').all(is_unsigned))
            });
            is_c_identifier(base) && indices_ok
        })
}

struct Checker<'a> {
    md: &'a ModelDescription,
    found: Vec<Violation>,
}

impl<'a> Checker<'a> {
    fn report(&mut self, rule: Rule, variable: Option<&str>, detail: String) {
        self.found.push(Violation {
            rule,
            variable: variable.map(str::to_string),
            detail,
        });
    }

    fn vars(&self) -> &'a [ScalarVariable] {
        &self.md.model_variables.variables
    }

    /// The unit of the SimpleType a Real declares, where it declares one with a unit.
    fn declared_unit(&self, r: &RealAttributes) -> Option<&'a String> {
        let name = r.declared_type.as_ref()?;
        self.md
            .type_definitions
            .iter()
            .flat_map(|t| &t.types)
            .find(|t| &t.name == name)
            .and_then(|t| match &t.kind {
                SimpleTypeKind::Real(a) => a.unit.as_ref(),
                _ => None,
            })
    }

    fn header(&mut self) {
        let md = self.md;
        if md.fmi_version != "2.0" {
            self.report(
                Rule::Header,
                None,
                format!("fmiVersion is '{}'", md.fmi_version),
            );
        }
        if md.model_exchange.is_none() && md.co_simulation.is_none() {
            self.report(
                Rule::Header,
                None,
                "neither ModelExchange nor CoSimulation".into(),
            );
        }
        let ids = [
            md.co_simulation.as_ref().map(|c| &c.model_identifier),
            md.model_exchange.as_ref().map(|m| &m.model_identifier),
        ];
        for id in ids.into_iter().flatten() {
            if !is_c_identifier(id) {
                self.report(Rule::ModelIdentifier, None, format!("'{id}'"));
            }
        }
        let state_flags = [
            md.co_simulation
                .as_ref()
                .map(|c| (c.can_get_and_set_fmu_state, c.can_serialize_fmu_state)),
            md.model_exchange
                .as_ref()
                .map(|m| (m.can_get_and_set_fmu_state, m.can_serialize_fmu_state)),
        ];
        for (get_and_set, serialize) in state_flags.into_iter().flatten() {
            if serialize && !get_and_set {
                self.report(
                    Rule::Capabilities,
                    None,
                    "canSerializeFMUstate is true but canGetAndSetFMUstate is false".into(),
                );
            }
        }
        if let Some(d) = &md.default_experiment {
            let positive = |x: Option<f64>| x.is_none_or(|v| v.is_finite() && v > 0.0);
            if let (Some(a), Some(b)) = (d.start_time, d.stop_time) {
                if !(a.is_finite() && b.is_finite() && b > a) {
                    self.report(
                        Rule::DefaultExperiment,
                        None,
                        format!("stopTime {b} <= startTime {a}"),
                    );
                }
            }
            if !positive(d.step_size) || !positive(d.tolerance) {
                self.report(
                    Rule::DefaultExperiment,
                    None,
                    "stepSize and tolerance must be finite and > 0".into(),
                );
            }
        }
    }

    fn variables(&mut self) {
        let structured = self.md.variable_naming_convention == Some(NamingConvention::Structured);
        let units: Vec<&str> = self
            .md
            .unit_definitions
            .iter()
            .flat_map(|u| u.units.iter().map(|u| u.name.as_str()))
            .collect();
        let mut unit_seen = HashSet::new();
        for u in &units {
            if !unit_seen.insert(*u) {
                self.report(
                    Rule::UnitDeclared,
                    None,
                    format!("unit '{u}' declared twice"),
                );
            }
        }
        let mut names = HashSet::new();
        let mut refs: HashMap<(&str, u32), (&str, Option<String>)> = HashMap::new();
        for v in self.vars() {
            let name = Some(v.name.as_str());
            let mut found = vec![];
            if !names.insert(v.name.as_str()) {
                found.push((Rule::UniqueName, "the name is used twice".to_string()));
            }
            if structured && !is_structured_name(&v.name) {
                found.push((Rule::StructuredName, "not a structured name".to_string()));
            }
            let key = (v.kind.type_name(), v.value_reference);
            let start = v.kind.start_text();
            match refs.get(&key) {
                // An alias of an earlier variable: the same value, so no other start.
                Some((other, Some(theirs))) if start.as_ref().is_some_and(|s| s != theirs) => {
                    found.push((
                        Rule::UniqueValueReference,
                        format!(
                            "{} valueReference {} is also '{other}' (an alias), whose start {theirs} \
                             differs from {}",
                            key.0,
                            key.1,
                            start.as_deref().unwrap_or_default()
                        ),
                    ))
                }
                Some((_, Some(_))) => {}
                _ => {
                    refs.insert(key, (&v.name, start));
                }
            }
            let (c, var) = (v.causality(), v.variability());
            if !allowed_pair(c, var) {
                found.push((Rule::CausalityVariability, format!("{c:?} with {var:?}")));
            }
            if var == Variability::Continuous && !matches!(v.kind, VariableKind::Real(_)) {
                found.push((
                    Rule::ContinuousReal,
                    format!("{} is continuous", v.kind.type_name()),
                ));
            }
            match (initial_policy(c, var), v.initial) {
                (None, Some(i)) => found.push((
                    Rule::InitialAllowed,
                    format!("initial {i:?} given for {c:?} {var:?}, which takes none"),
                )),
                (Some((allowed, _)), Some(i)) if !allowed.contains(&i) => found.push((
                    Rule::InitialAllowed,
                    format!("initial {i:?} for {c:?} {var:?}; allowed: {allowed:?}"),
                )),
                _ => {}
            }
            let needs_start = c == Causality::Input
                || matches!(effective_initial(v), Some(Initial::Exact | Initial::Approx));
            let forbids_start =
                c == Causality::Independent || effective_initial(v) == Some(Initial::Calculated);
            if needs_start && !v.kind.has_start() {
                found.push((Rule::StartValue, "a start value is required".to_string()));
            }
            if forbids_start && v.kind.has_start() {
                found.push((Rule::StartValue, "a start value is not allowed".to_string()));
            }
            let bounds = match &v.kind {
                VariableKind::Real(r) => bounds_ok(r.min, r.max, r.start),
                VariableKind::Integer(i) => bounds_ok(i.min, i.max, i.start),
                _ => Ok(()),
            };
            if let Err(d) = bounds {
                found.push((Rule::Bounds, d));
            }
            if let VariableKind::Enumeration(e) = &v.kind {
                let items = self
                    .md
                    .type_definitions
                    .iter()
                    .flat_map(|t| &t.types)
                    .find_map(|t| match &t.kind {
                        SimpleTypeKind::Enumeration(items) if t.name == e.declared_type => {
                            Some(&items.items)
                        }
                        _ => None,
                    });
                match items {
                    None => found.push((
                        Rule::DeclaredType,
                        format!(
                            "declaredType '{}' is no enumeration of TypeDefinitions",
                            e.declared_type
                        ),
                    )),
                    Some(items) => {
                        if let Some(x) = e
                            .start
                            .filter(|&x| !items.iter().any(|i| i.value == i64::from(x)))
                        {
                            found.push((
                                Rule::DeclaredType,
                                format!("start {x} is no item of '{}'", e.declared_type),
                            ));
                        }
                    }
                }
            }
            if let VariableKind::Real(r) = &v.kind {
                if let Some(u) = &r.unit {
                    if !units.contains(&u.as_str()) {
                        found.push((Rule::UnitDeclared, format!("unit '{u}' is not declared")));
                    }
                }
                if let Some(d) = &r.display_unit {
                    // The unit is the variable's own, else its declared type's.
                    let unit = r.unit.as_ref().or_else(|| self.declared_unit(r));
                    let offered = unit.is_some_and(|u| {
                        self.md
                            .unit_definitions
                            .iter()
                            .flat_map(|ud| &ud.units)
                            .any(|unit| {
                                &unit.name == u && unit.display_units.iter().any(|du| &du.name == d)
                            })
                    });
                    if !offered {
                        found.push((
                            Rule::UnitDeclared,
                            format!("display unit '{d}' is not a DisplayUnit of its unit"),
                        ));
                    }
                }
            }
            for (rule, detail) in found {
                self.found.push(Violation {
                    rule,
                    variable: name.map(str::to_string),
                    detail,
                });
            }
        }
    }

    fn name_of(&self, index: u32) -> Option<&'a str> {
        let i = usize::try_from(index).ok()?.checked_sub(1)?;
        self.vars().get(i).map(|v| v.name.as_str())
    }

    /// Indices (1-based) of the variables satisfying `pred`, in order.
    fn indices(&self, pred: impl Fn(&ScalarVariable) -> bool) -> Vec<u32> {
        (1u32..)
            .zip(self.vars())
            .filter(|(_, v)| pred(v))
            .map(|(i, _)| i)
            .collect()
    }

    fn list_matches(&mut self, rule: Rule, list: Option<&UnknownList>, want: &[u32]) {
        let got: Vec<u32> = list.map_or(vec![], |l| l.unknowns.iter().map(|u| u.index).collect());
        if got == want {
            return;
        }
        let (got_set, want_set): (BTreeSet<_>, BTreeSet<_>) = (
            got.iter().copied().collect(),
            want.iter().copied().collect(),
        );
        for missing in want_set.difference(&got_set) {
            let name = self.name_of(*missing).map(str::to_string);
            self.report(rule, name.as_deref(), format!("index {missing} is missing"));
        }
        for extra in got_set.difference(&want_set) {
            let name = self.name_of(*extra).map(str::to_string);
            self.report(
                rule,
                name.as_deref(),
                format!("index {extra} does not belong here"),
            );
        }
        if got_set == want_set {
            self.report(
                rule,
                None,
                format!("order or repetition wrong: {got:?}, want {want:?}"),
            );
        }
    }

    fn structure(&mut self) {
        let ms = &self.md.model_structure;
        let outputs = self.indices(|v| v.causality() == Causality::Output);
        self.list_matches(Rule::Outputs, ms.outputs.as_ref(), &outputs);

        // States are the variables that a derivative attribute points at.
        let mut states = BTreeSet::new();
        let mut derivative_indices = vec![];
        for (i, v) in (1u32..).zip(self.vars()) {
            if let VariableKind::Real(RealAttributes {
                derivative: Some(s),
                ..
            }) = &v.kind
            {
                states.insert(*s);
                derivative_indices.push(i);
                if self.name_of(*s).is_none() {
                    self.report(
                        Rule::Derivatives,
                        Some(&v.name),
                        format!("derivative={s} is no variable"),
                    );
                }
            }
        }
        if ms.derivatives.is_some() || !derivative_indices.is_empty() {
            self.list_matches(
                Rule::Derivatives,
                ms.derivatives.as_ref(),
                &derivative_indices,
            );
        }
        let is_me = self.md.model_exchange.is_some();
        let approx_or_calc = |v: &ScalarVariable| {
            matches!(
                effective_initial(v),
                Some(Initial::Approx | Initial::Calculated)
            )
        };
        let initial_unknowns: Vec<u32> = (1u32..)
            .zip(self.vars())
            .filter(|(i, v)| {
                (v.causality() == Causality::Output && approx_or_calc(v))
                    || v.causality() == Causality::CalculatedParameter
                    || (is_me
                        && (states.contains(i) || derivative_indices.contains(i))
                        && approx_or_calc(v))
            })
            .map(|(i, _)| i)
            .collect();
        self.list_matches(
            Rule::InitialUnknowns,
            ms.initial_unknowns.as_ref(),
            &initial_unknowns,
        );

        let inputs: BTreeSet<u32> = self
            .indices(|v| v.causality() == Causality::Input)
            .into_iter()
            .collect();
        let lists = [
            ("Outputs", ms.outputs.as_ref(), false),
            ("Derivatives", ms.derivatives.as_ref(), false),
            ("InitialUnknowns", ms.initial_unknowns.as_ref(), true),
        ];
        for (list_name, list, initial) in lists {
            for u in list.iter().flat_map(|l| l.unknowns.iter()) {
                self.dependencies(list_name, u, initial, &inputs, &states);
            }
        }
    }

    fn dependencies(
        &mut self,
        list: &str,
        u: &Unknown,
        initial: bool,
        inputs: &BTreeSet<u32>,
        states: &BTreeSet<u32>,
    ) {
        let name = self.name_of(u.index).map(str::to_string);
        let name = name.as_deref();
        let deps = u.dependencies.as_ref().map_or(&[][..], |d| &d.0[..]);
        match (&u.dependencies, &u.dependencies_kind) {
            (None, Some(_)) => {
                self.report(
                    Rule::Dependencies,
                    name,
                    format!("{list}: dependenciesKind without dependencies"),
                );
            }
            (Some(d), Some(k)) if d.0.len() != k.0.len() => self.report(
                Rule::Dependencies,
                name,
                format!("{list}: {} dependencies but {} kinds", d.0.len(), k.0.len()),
            ),
            _ => {}
        }
        if initial {
            let bad = u
                .dependencies_kind
                .iter()
                .flat_map(|k| k.0.iter())
                .any(|k| !matches!(k, DependencyKind::Dependent | DependencyKind::Constant));
            if bad {
                self.report(
                    Rule::Dependencies,
                    name,
                    format!("{list}: only dependent or constant kinds allowed"),
                );
            }
        }
        for d in deps {
            let Some(dep) = self.name_of(*d).map(str::to_string) else {
                self.report(
                    Rule::Dependencies,
                    name,
                    format!("{list}: dependency {d} is no variable"),
                );
                continue;
            };
            let ok = if initial {
                let v = &self.vars()[*d as usize - 1];
                v.causality() == Causality::Input
                    || states.contains(d)
                    || (v.causality() == Causality::Parameter
                        && effective_initial(v) == Some(Initial::Exact))
                    || v.causality() == Causality::Independent
            } else {
                inputs.contains(d) || states.contains(d)
            };
            if !ok {
                self.report(
                    Rule::Dependencies,
                    name,
                    format!("{list}: depends on '{dep}', which is neither an input nor a state"),
                );
            }
        }
    }
}

fn bounds_ok<T: PartialOrd + fmt::Display + Copy>(
    min: Option<T>,
    max: Option<T>,
    start: Option<T>,
) -> Result<(), String> {
    if let (Some(a), Some(b)) = (min, max) {
        if a > b {
            return Err(format!("min {a} > max {b}"));
        }
    }
    if let Some(s) = start {
        if min.is_some_and(|m| s < m) || max.is_some_and(|m| s > m) {
            return Err(format!("start {s} outside [min, max]"));
        }
    }
    Ok(())
}

/// Every rule broken by `md`.
pub fn check(md: &ModelDescription) -> Vec<Violation> {
    let mut c = Checker { md, found: vec![] };
    c.header();
    c.variables();
    c.structure();
    c.found
}

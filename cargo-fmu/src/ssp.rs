//! SSP packages (System Structure and Parameterization 1.0): a system of the workspace's FMUs,
//! described in a TOML file that the workspace lists in `[workspace.metadata.fmu] systems`, written
//! as `<name>.ssp` beside the FMUs it embeds: `SystemStructure.ssd` (the components with their
//! connectors, the connections, the units, the default experiment and the bound parameter sets),
//! `resources/<modelIdentifier>.fmu` and `resources/<parameter set>.ssv`. Every name in the file is
//! checked against the FMUs' model descriptions before anything is written; the archive is
//! byte-identical across builds of the same sources.
//!
//! The system file:
//! ```toml
//! name = "FullVehicle"                   # the .ssp's and the system's name
//! description = "..."
//! start-time = 0.0                       # the default experiment, s
//! stop-time = 60.0
//! step-size = 0.00025                    # the communication step (as the OSP annotation)
//! components = [{ name = "body", fmu = "VehicleBody" }, ...]
//! connections = [["body.fl.z", "fl.body.z"], ...]   # output -> input, "component.variable"
//! [[parameter-sets]]
//! name = "Vehicle"                       # resources/Vehicle.ssv
//! bind = true                            # bound to the system in the SSD (in file order)
//! values = { "fl.tyre.can_lift" = true, ... }       # "component.parameter" = value
//! ```

use crate::package::{write_archive, PackageResult};
use fmu_export::docs::escape;
use model_description as md;
use serde::Deserialize;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// A system file, as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct SystemFile {
    /// The system's name: the archive is `<name>.ssp`.
    pub name: String,
    /// What the system is.
    pub description: String,
    /// Default experiment start, s.
    #[serde(default)]
    pub start_time: f64,
    /// Default experiment stop, s.
    pub stop_time: f64,
    /// Communication step, s.
    pub step_size: f64,
    /// The components, in the order the SSD lists them.
    pub components: Vec<ComponentSpec>,
    /// `[from, to]`: an output and the input it drives, each `component.variable`.
    pub connections: Vec<[String; 2]>,
    /// Parameter sets, each written to `resources/<name>.ssv`.
    #[serde(default)]
    pub parameter_sets: Vec<ParameterSetSpec>,
}

/// One component: an instance of one of the workspace's FMUs.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComponentSpec {
    /// Instance name (no dots: a dot separates it from the variable in connections).
    pub name: String,
    /// The FMU's model identifier.
    pub fmu: String,
}

/// One parameter set.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterSetSpec {
    /// The set's name and file name.
    pub name: String,
    /// What it sets.
    #[serde(default)]
    pub description: Option<String>,
    /// Whether the SSD binds it to the system (the others are shipped for a user to bind).
    #[serde(default)]
    pub bind: bool,
    /// `component.parameter` = value.
    pub values: BTreeMap<String, toml::Value>,
}

/// The systems listed in the workspace's `[workspace.metadata.fmu] systems` (paths relative to
/// the workspace root), from `cargo metadata`'s output.
pub fn listed(meta: &serde_json::Value) -> PackageResult<Vec<PathBuf>> {
    let root = PathBuf::from(meta["workspace_root"].as_str().unwrap_or_default());
    let Some(list) = meta["metadata"]["fmu"].get("systems") else {
        return Ok(vec![]);
    };
    list.as_array()
        .ok_or("[workspace.metadata.fmu] systems must be a list of paths")?
        .iter()
        .map(|p| {
            p.as_str()
                .map(|p| root.join(p))
                .ok_or_else(|| format!("[workspace.metadata.fmu] systems: {p} is not a path"))
        })
        .collect()
}

/// An FMU the system may use: its archive and its description.
pub struct Built<'a> {
    /// The `.fmu` (FMI 2.0).
    pub path: &'a Path,
    /// Its description.
    pub description: &'a md::ModelDescription,
}

/// A checked value of a parameter set, typed as its variable.
enum Value {
    Real(f64, Option<String>),
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// `component.variable`, split at the first dot.
fn split(path: &str) -> Option<(&str, &str)> {
    path.split_once('.')
        .filter(|(c, v)| !c.is_empty() && !v.is_empty())
}

/// The system with every name resolved: what the SSD is written from.
struct Resolved<'a> {
    system: SystemFile,
    /// Each component's FMU.
    fmus: Vec<&'a Built<'a>>,
    /// Each parameter set's values, in name order.
    sets: Vec<Vec<(String, Value)>>,
}

fn variable<'a>(
    system: &SystemFile,
    fmus: &[&'a Built<'a>],
    path: &str,
    what: &str,
) -> PackageResult<&'a md::ScalarVariable> {
    let (component, name) = split(path)
        .ok_or_else(|| format!("{what} '{path}' is not of the form component.variable"))?;
    let i = system
        .components
        .iter()
        .position(|c| c.name == component)
        .ok_or_else(|| {
            format!(
                "{what} '{path}': there is no component '{component}' (the components: {})",
                system
                    .components
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })?;
    let d = fmus[i].description;
    d.model_variables
        .variables
        .iter()
        .find(|v| v.name == name)
        .ok_or_else(|| {
            format!(
                "{what} '{path}': {} has no variable '{name}'",
                system.components[i].fmu
            )
        })
}

fn unit_of(v: &md::ScalarVariable) -> Option<&str> {
    match &v.kind {
        md::VariableKind::Real(r) => r.unit.as_deref(),
        _ => None,
    }
}

/// Checks a parameter value against its variable: causality, type, range.
fn parameter_value(
    path: &str,
    v: &md::ScalarVariable,
    value: &toml::Value,
) -> PackageResult<Value> {
    if !matches!(
        v.causality(),
        md::Causality::Parameter | md::Causality::Input
    ) {
        return Err(format!(
            "parameter '{path}': the variable's causality is {:?}: a parameter set gives \
             parameters, and the start values of inputs",
            v.causality()
        ));
    }
    let wrong = |wanted: &str| format!("parameter '{path}' = {value}: the variable is {wanted}");
    let out_of_range = |min: Option<String>, max: Option<String>| {
        format!(
            "parameter '{path}' = {value} is out of the variable's range [{}, {}]",
            min.unwrap_or_else(|| "-inf".into()),
            max.unwrap_or_else(|| "inf".into())
        )
    };
    Ok(match (&v.kind, value) {
        (md::VariableKind::Real(r), toml::Value::Float(_) | toml::Value::Integer(_)) => {
            let x = match value {
                toml::Value::Float(x) => *x,
                toml::Value::Integer(i) => *i as f64,
                _ => unreachable!(),
            };
            if !x.is_finite() {
                return Err(format!(
                    "parameter '{path}' = {value} is not a finite number"
                ));
            }
            if r.min.is_some_and(|m| x < m) || r.max.is_some_and(|m| x > m) {
                return Err(out_of_range(
                    r.min.map(|m| m.to_string()),
                    r.max.map(|m| m.to_string()),
                ));
            }
            Value::Real(x, r.unit.clone())
        }
        (md::VariableKind::Real(_), _) => return Err(wrong("a Real: give a number")),
        (md::VariableKind::Integer(r), toml::Value::Integer(i)) => {
            let x = i32::try_from(*i).map_err(|_| {
                format!("parameter '{path}' = {value} does not fit an FMI Integer (32 bits)")
            })?;
            if r.min.is_some_and(|m| x < m) || r.max.is_some_and(|m| x > m) {
                return Err(out_of_range(
                    r.min.map(|m| m.to_string()),
                    r.max.map(|m| m.to_string()),
                ));
            }
            Value::Integer(x)
        }
        (md::VariableKind::Integer(_), _) => return Err(wrong("an Integer: give a whole number")),
        (md::VariableKind::Boolean(_), toml::Value::Boolean(b)) => Value::Boolean(*b),
        (md::VariableKind::Boolean(_), _) => return Err(wrong("a Boolean: give true or false")),
        (md::VariableKind::String(_), toml::Value::String(s)) => Value::String(s.clone()),
        (md::VariableKind::String(_), _) => return Err(wrong("a String: give a quoted text")),
        (md::VariableKind::Enumeration(_), _) => {
            return Err(wrong(
                "an Enumeration, which a system file cannot set yet (set it in the FMU's start)",
            ))
        }
    })
}

fn resolve<'a>(
    system: SystemFile,
    built: &'a BTreeMap<String, Built<'a>>,
) -> PackageResult<Resolved<'a>> {
    let mut names = BTreeSet::new();
    let mut fmus = vec![];
    for c in &system.components {
        if c.name.is_empty() || c.name.contains('.') {
            return Err(format!(
                "component '{}': a name must be non-empty and have no dot",
                c.name
            ));
        }
        if !names.insert(c.name.as_str()) {
            return Err(format!("component '{}' is declared twice", c.name));
        }
        let fmu = built.get(&c.fmu).ok_or_else(|| {
            format!(
                "component '{}': no FMU '{}' is built here (the workspace builds: {})",
                c.name,
                c.fmu,
                built.keys().cloned().collect::<Vec<_>>().join(", ")
            )
        })?;
        fmus.push(fmu);
    }
    for (what, t) in [
        ("start-time", system.start_time),
        ("stop-time", system.stop_time),
        ("step-size", system.step_size),
    ] {
        if !t.is_finite() {
            return Err(format!("{what} = {t} must be finite"));
        }
    }
    if !(system.stop_time > system.start_time && system.step_size > 0.0) {
        return Err(format!(
            "the default experiment must have stop-time > start-time and step-size > 0 \
             (start-time = {}, stop-time = {}, step-size = {})",
            system.start_time, system.stop_time, system.step_size
        ));
    }
    let mut driven = BTreeSet::new();
    for [from, to] in &system.connections {
        let a = variable(&system, &fmus, from, "connection from")?;
        let b = variable(&system, &fmus, to, "connection to")?;
        if a.causality() != md::Causality::Output {
            return Err(format!(
                "connection '{from}' -> '{to}': '{from}' is {:?}, not an output",
                a.causality()
            ));
        }
        if b.causality() != md::Causality::Input {
            return Err(format!(
                "connection '{from}' -> '{to}': '{to}' is {:?}, not an input",
                b.causality()
            ));
        }
        if a.kind.type_name() != b.kind.type_name() || unit_of(a) != unit_of(b) {
            return Err(format!(
                "connection '{from}' -> '{to}': {} {} to {} {}: the type and the unit must agree",
                a.kind.type_name(),
                unit_of(a).unwrap_or("(no unit)"),
                b.kind.type_name(),
                unit_of(b).unwrap_or("(no unit)")
            ));
        }
        if !driven.insert(to.as_str()) {
            return Err(format!("input '{to}' is connected twice"));
        }
    }
    let mut set_names = BTreeSet::new();
    let mut sets = vec![];
    for set in &system.parameter_sets {
        let ok_name = !set.name.is_empty()
            && set
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
        if !ok_name {
            return Err(format!(
                "parameter set '{}': a name must be non-empty ASCII letters, digits, '-' or '_' \
                 (it names the .ssv file)",
                set.name
            ));
        }
        if !set_names.insert(set.name.as_str()) {
            return Err(format!("parameter set '{}' is declared twice", set.name));
        }
        let mut values = vec![];
        for (path, value) in &set.values {
            let v = variable(&system, &fmus, path, "parameter")
                .map_err(|e| format!("parameter set '{}': {e}", set.name))?;
            if driven.contains(path.as_str()) {
                return Err(format!(
                    "parameter set '{}': '{path}' is an input a connection drives: a value \
                     given here would be overwritten",
                    set.name
                ));
            }
            let value = parameter_value(path, v, value)
                .map_err(|e| format!("parameter set '{}': {e}", set.name))?;
            values.push((path.clone(), value));
        }
        sets.push(values);
    }
    Ok(Resolved { system, fmus, sets })
}

const NAMESPACES: &str = "xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
    xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\"";

fn ssv(name: &str, description: Option<&str>, values: &[(String, Value)]) -> String {
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let description = description
        .map(|d| format!(" description=\"{}\"", escape(d)))
        .unwrap_or_default();
    let _ = writeln!(
        x,
        "<ssv:ParameterSet {NAMESPACES} version=\"1.0\" name=\"{}\"{description}>",
        escape(name)
    );
    x.push_str("  <ssv:Parameters>\n");
    for (path, value) in values {
        let typed = match value {
            Value::Real(v, Some(unit)) => {
                format!("<ssv:Real value=\"{v}\" unit=\"{}\"/>", escape(unit))
            }
            Value::Real(v, None) => format!("<ssv:Real value=\"{v}\"/>"),
            Value::Integer(v) => format!("<ssv:Integer value=\"{v}\"/>"),
            Value::Boolean(v) => format!("<ssv:Boolean value=\"{v}\"/>"),
            Value::String(v) => format!("<ssv:String value=\"{}\"/>", escape(v)),
        };
        let _ = writeln!(
            x,
            "    <ssv:Parameter name=\"{}\">{typed}</ssv:Parameter>",
            escape(path)
        );
    }
    x.push_str("  </ssv:Parameters>\n</ssv:ParameterSet>\n");
    x
}

/// The connector element of a variable: its kind, its type and unit.
fn connector(v: &md::ScalarVariable) -> String {
    let kind = match v.causality() {
        md::Causality::Input => "input",
        _ => "output",
    };
    let typed = match (&v.kind, unit_of(v)) {
        (md::VariableKind::Real(_), Some(unit)) => format!("<ssc:Real unit=\"{}\"/>", escape(unit)),
        (kind, _) => format!("<ssc:{}/>", kind.type_name()),
    };
    let description = v
        .description
        .as_deref()
        .map(|d| format!(" description=\"{}\"", escape(d)))
        .unwrap_or_default();
    format!(
        "          <ssd:Connector name=\"{}\" kind=\"{kind}\"{description}>{typed}</ssd:Connector>\n",
        escape(&v.name)
    )
}

fn ssd(r: &Resolved<'_>, generator: &str) -> String {
    let s = &r.system;
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        x,
        "<ssd:SystemStructureDescription xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" \
         {NAMESPACES} xmlns:osp=\"http://opensimulationplatform.com/SSP/OSPAnnotations\" version=\"1.0\" \
         name=\"{}\" description=\"{}\" generationTool=\"{}\">",
        escape(&s.name),
        escape(&s.description),
        escape(generator)
    );
    let _ = writeln!(
        x,
        "  <ssd:System name=\"{}\" description=\"{}\">",
        escape(&s.name),
        escape(&s.description)
    );
    let bound: Vec<_> = s.parameter_sets.iter().filter(|p| p.bind).collect();
    if !bound.is_empty() {
        x.push_str("    <ssd:ParameterBindings>\n");
        for p in bound {
            let _ = writeln!(
                x,
                "      <ssd:ParameterBinding source=\"resources/{}.ssv\"/>",
                p.name
            );
        }
        x.push_str("    </ssd:ParameterBindings>\n");
    }
    x.push_str("    <ssd:Elements>\n");
    let mut units = BTreeMap::new();
    for (c, fmu) in s.components.iter().zip(&r.fmus) {
        let _ = writeln!(
            x,
            "      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{}.fmu\">",
            escape(&c.name),
            escape(&c.fmu)
        );
        x.push_str("        <ssd:Connectors>\n");
        // The outputs, and the inputs a connection drives: an input nothing drives keeps the
        // value its parameter set gives (an importer that feeds every input connector, as
        // fmpy's does, would overwrite it with its own initial zero).
        for v in &fmu.description.model_variables.variables {
            let path = format!("{}.{}", c.name, v.name);
            let driven = r.system.connections.iter().any(|[_, to]| *to == path);
            if v.causality() == md::Causality::Output || driven {
                x.push_str(&connector(v));
                if let Some(u) = unit_of(v) {
                    units.insert(u.to_string(), fmu.description);
                }
            }
        }
        x.push_str("        </ssd:Connectors>\n      </ssd:Component>\n");
    }
    x.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    for [from, to] in &s.connections {
        let (a, va) = split(from).unwrap_or_default();
        let (b, vb) = split(to).unwrap_or_default();
        let _ = writeln!(
            x,
            "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>",
            escape(a),
            escape(va),
            escape(b),
            escape(vb)
        );
    }
    x.push_str("    </ssd:Connections>\n  </ssd:System>\n");
    for values in &r.sets {
        for (path, value) in values {
            if let Value::Real(_, Some(u)) = value {
                let (c, _) = split(path).unwrap_or_default();
                let i = s.components.iter().position(|k| k.name == c).unwrap_or(0);
                units.insert(u.clone(), r.fmus[i].description);
            }
        }
    }
    if !units.is_empty() {
        x.push_str("  <ssd:Units>\n");
        for (name, description) in &units {
            let base = description
                .unit_definitions
                .iter()
                .flat_map(|d| &d.units)
                .find(|u| &u.name == name)
                .and_then(|u| u.base_unit.clone())
                .unwrap_or_default();
            let mut attributes = String::new();
            let exponents = [
                base.kg, base.m, base.s, base.a, base.k, base.mol, base.cd, base.rad,
            ];
            for (key, e) in model_description::units::BASE_UNITS.iter().zip(exponents) {
                if e != 0 {
                    let _ = write!(attributes, " {key}=\"{e}\"");
                }
            }
            if base.factor != 1.0 {
                let _ = write!(attributes, " factor=\"{}\"", base.factor);
            }
            if base.offset != 0.0 {
                let _ = write!(attributes, " offset=\"{}\"", base.offset);
            }
            let _ = writeln!(
                x,
                "    <ssc:Unit name=\"{}\"><ssc:BaseUnit{attributes}/></ssc:Unit>",
                escape(name)
            );
        }
        x.push_str("  </ssd:Units>\n");
    }
    let _ = writeln!(
        x,
        "  <ssd:DefaultExperiment startTime=\"{}\" stopTime=\"{}\">",
        s.start_time, s.stop_time
    );
    // SSP 1.0 has no place for the communication step; the Open Simulation Platform's annotation
    // is the one its importers read.
    let _ = writeln!(
        x,
        "    <ssd:Annotations>\n      <ssc:Annotation type=\"com.opensimulationplatform\">\n        \
         <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize=\"{}\"/></osp:Algorithm>\n      \
         </ssc:Annotation>\n    </ssd:Annotations>",
        s.step_size
    );
    x.push_str("  </ssd:DefaultExperiment>\n</ssd:SystemStructureDescription>\n");
    x
}

/// Reads the system file at `path`, checks it against the built FMUs (by model identifier) and
/// writes `out_dir/<name>.ssp`.
pub fn package_system(
    path: &Path,
    built: &BTreeMap<String, Built<'_>>,
    out_dir: &Path,
) -> PackageResult<PathBuf> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let system: SystemFile =
        toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let resolved = resolve(system, built).map_err(|e| format!("{}: {e}", path.display()))?;
    let generator = format!("cargo fmu {}", env!("CARGO_PKG_VERSION"));
    let mut entries = vec![(
        "SystemStructure.ssd".to_string(),
        ssd(&resolved, &generator).into_bytes(),
        0o644,
    )];
    let used: BTreeSet<&str> = resolved
        .system
        .components
        .iter()
        .map(|c| c.fmu.as_str())
        .collect();
    for id in used {
        let file = built[id].path;
        let bytes = std::fs::read(file).map_err(|e| format!("{}: {e}", file.display()))?;
        entries.push((format!("resources/{id}.fmu"), bytes, 0o644));
    }
    for (set, values) in resolved.system.parameter_sets.iter().zip(&resolved.sets) {
        entries.push((
            format!("resources/{}.ssv", set.name),
            ssv(&set.name, set.description.as_deref(), values).into_bytes(),
            0o644,
        ));
    }
    let out = out_dir.join(format!("{}.ssp", resolved.system.name));
    write_archive(&out, &entries)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const PART: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Part" guid="{p}">
  <CoSimulation modelIdentifier="Part"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output" variability="continuous" description="a &lt;position&gt;"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="f" valueReference="2" causality="input" variability="continuous"><Real unit="N" start="0"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="3" causality="parameter" variability="fixed"><Real unit="N" min="0" start="1"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="4" causality="input" variability="discrete"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="5" causality="parameter" variability="fixed"><Boolean start="false"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/></Outputs></ModelStructure>
</fmiModelDescription>"#;

    const GOOD: &str = r#"
name = "Pair"
description = "two parts & a spring"
stop-time = 2.0
step-size = 0.001
components = [{ name = "a", fmu = "Part" }, { name = "b", fmu = "Part" }]
connections = [["a.x", "b.u"], ["b.x", "a.u"]]
[[parameter-sets]]
name = "Stiff"
bind = true
values = { "a.k" = 5, "b.k" = 2.5, "a.on" = true, "b.n" = 3 }
[[parameter-sets]]
name = "Soft"
values = { "a.k" = 0.5 }
"#;

    /// The SSD and the parameter sets of a system file over two `Part`s, or the error.
    fn written(system: &str) -> PackageResult<(String, Vec<String>)> {
        let description = md::from_xml(PART).expect("the test's description parses");
        let path = PathBuf::from("Part.fmu");
        let built = BTreeMap::from([(
            "Part".to_string(),
            Built {
                path: &path,
                description: &description,
            },
        )]);
        let file: SystemFile = toml::from_str(system).map_err(|e| e.to_string())?;
        let r = resolve(file, &built)?;
        let sets = r
            .system
            .parameter_sets
            .iter()
            .zip(&r.sets)
            .map(|(s, v)| ssv(&s.name, s.description.as_deref(), v))
            .collect();
        Ok((ssd(&r, "test"), sets))
    }

    fn refused(system: &str) -> String {
        written(system).expect_err("the system file is refused")
    }

    #[test]
    fn a_system_is_written_with_its_connections_units_and_bindings() {
        let (ssd, sets) = written(GOOD).unwrap();
        assert!(ssd.contains(r#"<ssd:Connection startElement="a" startConnector="x" endElement="b" endConnector="u"/>"#));
        assert!(ssd.contains(r#"<ssd:ParameterBinding source="resources/Stiff.ssv"/>"#));
        assert!(
            !ssd.contains("Soft.ssv"),
            "an unbound set is shipped, not bound"
        );
        // Connectors: the outputs and the driven inputs, typed, described, escaped.
        assert!(ssd.contains(r#"<ssd:Connector name="x" kind="output" description="a &lt;position&gt;"><ssc:Real unit="m"/></ssd:Connector>"#));
        assert!(ssd.contains(
            r#"<ssd:Connector name="u" kind="input"><ssc:Real unit="m"/></ssd:Connector>"#
        ));
        assert!(!ssd.contains(r#"name="f""#) && !ssd.contains(r#"name="n""#));
        assert!(
            ssd.contains(r#"<ssc:Unit name="N"><ssc:BaseUnit kg="1" m="1" s="-2"/></ssc:Unit>"#)
        );
        assert!(ssd.contains(r#"description="two parts &amp; a spring""#));
        assert!(ssd.contains(r#"<ssd:DefaultExperiment startTime="0" stopTime="2">"#));
        assert!(ssd.contains(r#"<osp:FixedStepAlgorithm baseStepSize="0.001"/>"#));
        // Values typed as their variables: an integer given for a Real is a Real.
        assert!(sets[0].contains(
            r#"<ssv:Parameter name="a.k"><ssv:Real value="5" unit="N"/></ssv:Parameter>"#
        ));
        assert!(sets[0]
            .contains(r#"<ssv:Parameter name="b.n"><ssv:Integer value="3"/></ssv:Parameter>"#));
        assert!(sets[0]
            .contains(r#"<ssv:Parameter name="a.on"><ssv:Boolean value="true"/></ssv:Parameter>"#));
    }

    #[test]
    fn every_wrong_name_type_unit_and_value_is_refused_with_what_is_wrong() {
        let cases = [
            (GOOD.replace(r#"fmu = "Part" }, { name = "b""#, r#"fmu = "Body" }, { name = "b""#),
             "component 'a': no FMU 'Body' is built here (the workspace builds: Part)"),
            (GOOD.replace(r#"name = "b", fmu"#, r#"name = "a", fmu"#), "component 'a' is declared twice"),
            (GOOD.replace(r#"name = "b", fmu"#, r#"name = "b.c", fmu"#),
             "component 'b.c': a name must be non-empty and have no dot"),
            (GOOD.replace(r#"["a.x", "b.u"]"#, r#"["c.x", "b.u"]"#),
             "connection from 'c.x': there is no component 'c' (the components: a, b)"),
            (GOOD.replace(r#"["a.x", "b.u"]"#, r#"["a.y", "b.u"]"#), "connection from 'a.y': Part has no variable 'y'"),
            (GOOD.replace(r#"["a.x", "b.u"]"#, r#"["a.u", "b.u"]"#), "connection 'a.u' -> 'b.u': 'a.u' is Input, not an output"),
            (GOOD.replace(r#"["a.x", "b.u"]"#, r#"["a.x", "b.f"]"#),
             "connection 'a.x' -> 'b.f': Real m to Real N: the type and the unit must agree"),
            (GOOD.replace(r#"["b.x", "a.u"]"#, r#"["b.x", "b.u"]"#), "input 'b.u' is connected twice"),
            (GOOD.replace(r#""a.k" = 5"#, r#""a.k" = -1"#),
             "parameter set 'Stiff': parameter 'a.k' = -1 is out of the variable's range [0, inf]"),
            (GOOD.replace(r#""a.on" = true"#, r#""a.on" = 1"#),
             "parameter set 'Stiff': parameter 'a.on' = 1: the variable is a Boolean: give true or false"),
            (GOOD.replace(r#""b.n" = 3"#, r#""b.n" = 3000000000"#),
             "parameter set 'Stiff': parameter 'b.n' = 3000000000 does not fit an FMI Integer (32 bits)"),
            (GOOD.replace(r#""b.n" = 3"#, r#""b.u" = 3"#),
             "parameter set 'Stiff': 'b.u' is an input a connection drives: a value given here would be overwritten"),
            (GOOD.replace(r#""b.n" = 3"#, r#""b.x" = 3"#),
             "parameter set 'Stiff': parameter 'b.x': the variable's causality is Output: a parameter set gives parameters, and the start values of inputs"),
            (GOOD.replace(r#"name = "Soft""#, r#"name = "So/ft""#),
             "parameter set 'So/ft': a name must be non-empty ASCII letters, digits, '-' or '_' (it names the .ssv file)"),
            (GOOD.replace("stop-time = 2.0", "stop-time = 0.0"),
             "the default experiment must have stop-time > start-time and step-size > 0 (start-time = 0, stop-time = 0, step-size = 0.001)"),
            (GOOD.replace("stop-time = 2.0", "stop-time = nan"), "stop-time = NaN must be finite"),
        ];
        for (system, message) in cases {
            assert_eq!(refused(&system), message);
        }
        // A misspelt key is the TOML reader's error, naming the key and the ones allowed.
        let e = refused(&GOOD.replace("step-size", "stepsize"));
        assert!(
            e.contains("unknown field `stepsize`") && e.contains("`step-size`"),
            "{e}"
        );
    }
}

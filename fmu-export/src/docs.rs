//! documentation/index.html: the model's own text, then everything derived from the variable table.

use crate::model::FmuModel;
use model_description as md;
use std::fmt::Write;

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The items of enumeration type `name` of `d`.
fn items_of<'a>(d: &'a md::ModelDescription, name: &str) -> &'a [md::Item] {
    d.type_definitions
        .iter()
        .flat_map(|t| &t.types)
        .find(|t| t.name == name)
        .map_or(&[], |t| match &t.kind {
            md::SimpleTypeKind::Enumeration(e) => &e.items[..],
            _ => &[],
        })
}

fn start_text(d: &md::ModelDescription, kind: &md::VariableKind) -> String {
    match kind {
        md::VariableKind::Enumeration(e) => e.start.map(|v| {
            let item = items_of(d, &e.declared_type)
                .iter()
                .find(|i| i.value == i64::from(v));
            item.map_or_else(|| v.to_string(), |i| format!("{} ({v})", i.name))
        }),
        md::VariableKind::Real(r) => r.start.map(|v| v.to_string()),
        md::VariableKind::Integer(i) => i.start.map(|v| v.to_string()),
        md::VariableKind::Boolean(b) => b.start.map(|v| v.to_string()),
        md::VariableKind::String(s) => s.start.as_ref().map(|v| format!("\"{v}\"")),
    }
    .unwrap_or_default()
}

/// The range of a variable; `min_exclusive` (from the table: FMI's `min` has no such flag)
/// marks a lower bound that is itself refused.
fn range_text(d: &md::ModelDescription, kind: &md::VariableKind, min_exclusive: bool) -> String {
    use crate::instance::range_text as text;
    match kind {
        md::VariableKind::Enumeration(e) => {
            let items: Vec<String> = items_of(d, &e.declared_type)
                .iter()
                .map(|i| format!("{} = {}", i.name, i.value))
                .collect();
            format!("{}: {}", e.declared_type, items.join(", "))
        }
        md::VariableKind::Real(r) if r.min.is_some() || r.max.is_some() => {
            text(r.min.map(|m| (m, min_exclusive)), r.max)
        }
        md::VariableKind::Integer(i) if i.min.is_some() || i.max.is_some() => {
            text(i.min.map(|m| (m, false)), i.max)
        }
        _ => String::new(),
    }
}

/// A Real's unit, with the display unit it is shown in by default: `K (shown in degC)`.
fn unit_text(kind: &md::VariableKind) -> String {
    match kind {
        md::VariableKind::Real(r) => {
            let unit = r.unit.clone().unwrap_or_default();
            match &r.display_unit {
                Some(d) => format!("{unit} (shown in {d})"),
                None => unit,
            }
        }
        _ => String::new(),
    }
}

/// The variable table in Markdown, for READMEs (the packager writes it beside each FMU).
pub fn variable_table_markdown(d: &md::ModelDescription) -> String {
    let mut t = String::from(
        "| name | causality | variability | type | unit | start | description |\n|---|---|---|---|---|---|---|\n",
    );
    for v in &d.model_variables.variables {
        let unit = unit_text(&v.kind);
        let _ = writeln!(
            t,
            "| `{}` | {:?} | {:?} | {} | {} | {} | {} |",
            v.name,
            v.causality(),
            v.variability(),
            v.kind.type_name(),
            unit,
            start_text(d, &v.kind),
            v.description.as_deref().unwrap_or("").replace('|', "\\|"),
        );
    }
    t
}

/// The variable table as an HTML table; `min_exclusive` names the rows whose lower bound is
/// itself refused.
pub fn variable_table(d: &md::ModelDescription, min_exclusive: impl Fn(&str) -> bool) -> String {
    let mut t = String::from(
        "<table>\n<tr><th>name</th><th>causality</th><th>variability</th><th>type</th><th>unit</th>\
         <th>start</th><th>range</th><th>value reference</th><th>description</th></tr>\n",
    );
    for v in &d.model_variables.variables {
        let unit = unit_text(&v.kind);
        let _ = writeln!(
            t,
            "<tr><td><code>{}</code></td><td>{:?}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&v.name),
            v.causality(),
            v.variability(),
            v.kind.type_name(),
            escape(&unit),
            escape(&start_text(d, &v.kind)),
            escape(&range_text(d, &v.kind, min_exclusive(&v.name))),
            v.value_reference,
            escape(v.description.as_deref().unwrap_or("")),
        );
    }
    t.push_str("</table>\n");
    t
}

/// The call matrix of [`crate::state_machine::call_matrix_markdown`], as an HTML table.
fn call_matrix_html(standard: crate::state_machine::Standard) -> String {
    use crate::state_machine::{expected, matrix_functions, short, Interface, MATRIX_STATES};
    let mut out = String::from("<table>\n<tr><th>function</th>");
    for (i, states) in MATRIX_STATES {
        let tag = if i == Interface::CoSimulation {
            "CS"
        } else {
            "ME"
        };
        for s in states {
            out += &format!("<th>{tag} {}</th>", short(*s, standard));
        }
    }
    out += "</tr>\n";
    for f in matrix_functions(standard) {
        out += &format!("<tr><td><code>{}</code></td>", f.name_in(standard));
        for (i, states) in MATRIX_STATES {
            for s in states {
                out += &format!("<td>{}</td>", expected(standard, f, i, *s));
            }
        }
        out += "</tr>\n";
    }
    out + "</table>\n"
}

/// Where the page names the platforms: the packager, which knows which binaries the archive
/// carries, puts them there (a page read from the binary alone has only this comment).
pub const PLATFORMS_MARKER: &str = "<!-- platforms -->";

/// Where the page shows the pictures of the model's responses: the packager, which draws them from
/// the packaged FMU, puts them there (`[package.metadata.fmu.pictures]`), or takes the marker out.
pub const PICTURES_MARKER: &str = "<!-- pictures -->";

/// The whole page.
pub fn documentation<M: FmuModel>(
    d: &md::ModelDescription,
    d3: &md::fmi3::ModelDescription3,
) -> String {
    let info = M::info();
    let cs = d.co_simulation.clone().unwrap_or_default();
    let e = info.default_experiment;
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{name}</title>
<style>
body {{ font-family: sans-serif; max-width: 60em; margin: 2em auto; line-height: 1.4; }}
table {{ border-collapse: collapse; font-size: 0.9em; }}
td, th {{ border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }}
code, pre {{ background: #f4f4f4; }}
</style>
</head>
<body>
<h1>{name}</h1>
<p>{description}</p>
<p>FMU for {interfaces}, model version {version}, in two archives from one build: FMI 2.0
(GUID <code>{guid}</code>) and FMI 3.0 (instantiation token <code>{token}</code>).{platforms}</p>
{model_html}
{pictures}
<h2>Variables</h2>
<p>Every Real carries its SI unit. Value references are those of FMI 2.0: per type, in table order
(FMI 3.0 numbers them together: see <a href='#fmi3'>FMI 2.0 or FMI 3.0</a>).</p>
{table}
<h2>Capabilities</h2>
<ul>
<li>Variable communication step size: {variable_step}; the FMU's time must match
<code>currentCommunicationPoint</code> (relative 1e-9) and the step must be finite and &gt; 0.</li>
<li>Get/set and serialization of the FMU state: {state}; serialized bytes carry a format tag, a
version, this FMU's GUID, their length and a checksum, and anything else is refused.</li>
<li>Input interpolation: {interpolate}; output derivatives up to order {out_der};
directional derivatives: {dir_der}.</li>
<li>Model Exchange: {states} continuous states, {indicators} event indicators; directional
derivatives: {me_dir_der}.</li>
<li>Default experiment: start {start} s, stop {stop} s, communication step {step} s.</li>
</ul>
<h2>Errors and logging</h2>
<p>Every call is checked against the FMI 2.0 state machine of its interface and its arguments; a
call refused for its state or its arguments returns <code>fmi2Error</code>, logs one line naming the
function, the value and the rule, and changes nothing. A model that cannot start leaves the instance
in state Error (fmi2Reset or fmi2SetFMUstate start again). Errors are logged whatever the
debug-logging settings; the category <code>logCalls</code> traces every call when debug logging is
on.</p>
<p>Model Exchange, continuous-time mode: hosts such as fmpy set every input wherever they evaluate
the model. A discrete input or tunable parameter set to the value it has, or (at the instant of an
event) to the value it had just before it, is no change. A call that would change one sets nothing
and returns <code>fmi2Warning</code> with a line naming the value: they change only in event mode
(FMI 2.0 section 3.2.3).</p>
<h2 id="fmi3">FMI 2.0 or FMI 3.0</h2>
<p>Both archives carry the same binary, which exports the functions of both standards, and give
the same results bit for bit. Pick FMI 3.0 where the host imports it (fmpy, fmusim and current
co-simulation tools do); FMI 2.0 for hosts that import nothing newer. What differs:</p>
<ul>
<li>Value references: FMI 2.0 numbers each base type from 0 (the table above); FMI 3.0 numbers all
variables together: <code>time</code> (the independent variable FMI 3.0 requires) is 0, the
variable of table row <i>r</i> (from 0) is <i>r</i> + 1, and the {indicators} event indicator(s)
of Model Exchange follow as Float64 variables <code>event_indicator_1</code>, ...</li>
<li>Types: Real is Float64, Integer is Int32; Boolean is a C <code>bool</code> and any byte other
than 0 or 1 is refused.</li>
<li>Co-Simulation in FMI 3.0 has no event mode (<code>hasEventMode = false</code>,
<code>eventModeUsed</code> is refused), never returns early and has no intermediate updates; FMI 3.0
has no input derivatives, so input interpolation is FMI 2.0 only. Adjoint derivatives
(fmi3GetAdjointDerivative) are offered wherever directional derivatives are.</li>
<li>Clocks, configuration mode, Scheduled Execution, per-element dependencies and the array and
binary types are not used: their functions return <code>fmi3Error</code> with a log line, and the
capability flags say so.</li>
</ul>
<h2>Calls and states</h2>
<p>What each function returns when called with valid arguments in each state (I Instantiated, IM
InitializationMode, SC StepComplete, EM EventMode, CT ContinuousTimeMode, T Terminated, E Error),
FMI 2.0:</p>
{matrix}
<p>FMI 3.0 (SM StepMode):</p>
{matrix3}
</body>
</html>
"#,
        name = escape(info.model_name),
        description = escape(info.description),
        version = escape(info.version),
        guid = escape(&d.guid),
        interfaces = if d.model_exchange.is_some() {
            "Co-Simulation and Model Exchange (one binary)"
        } else {
            "Co-Simulation"
        },
        platforms = PLATFORMS_MARKER,
        pictures = PICTURES_MARKER,
        model_html = info.documentation_html,
        table = variable_table(d, |name| {
            info.variables.iter().any(|v| {
                v.name == name
                    && matches!(
                        v.value,
                        crate::model::Value::Real {
                            min_exclusive: true,
                            ..
                        }
                    )
            })
        }),
        variable_step = cs.can_handle_variable_communication_step_size,
        state = cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state,
        interpolate = cs.can_interpolate_inputs,
        out_der = cs.max_output_derivative_order,
        dir_der = cs.provides_directional_derivative,
        states = d
            .model_structure
            .derivatives
            .as_ref()
            .map_or(0, |l| l.unknowns.len()),
        indicators = d.number_of_event_indicators.unwrap_or(0),
        me_dir_der = d
            .model_exchange
            .as_ref()
            .is_some_and(|m| m.provides_directional_derivative),
        matrix = call_matrix_html(crate::state_machine::Standard::Fmi2),
        matrix3 = call_matrix_html(crate::state_machine::Standard::Fmi3),
        token = escape(&d3.instantiation_token),
        start = e.start_time,
        stop = e.stop_time,
        step = e.step_size,
    )
}

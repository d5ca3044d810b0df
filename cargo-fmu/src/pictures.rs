//! Pictures of an FMU's responses at its default parameters, for its documentation page, drawn
//! when it is packaged from the packaged FMU itself (fmu-host runs its FMI 2.0 archive): a step
//! response (Co-Simulation, the default experiment's step) and a frequency response (the
//! magnitude of each output's transfer function from one input, of the Model Exchange
//! linearization that the FMU's directional derivatives give). A crate asks for them in
//! `[package.metadata.fmu.pictures]`:
//!
//! ```toml
//! [package.metadata.fmu.pictures.step-response]
//! title = "A 10 mm road step"
//! inputs = { "road.z" = 0.01 }         # set after initialization, held
//! outputs = ["body.z", "hub.z"]        # Reals of one unit
//! # stop-time, step-size: the default experiment's unless given
//!
//! [package.metadata.fmu.pictures.frequency-response]
//! title = "Transmissibility from the road"
//! input = "road.z"
//! input-rate = "road.v"                # optional: an input that carries the input's rate
//! outputs = ["body.z", "hub.z"]
//! from = 0.1                           # Hz
//! to = 100.0
//! ```
//!
//! plotters draws the SVG with an embedded font (DejaVu Sans) and integer pixel coordinates, so
//! the pictures are the same bytes on every machine; each comes with the numbers it plots (CSV).

use fmu_host::{Fmu, Instance, Interface};
use model_description as md;
use nalgebra::{Complex, DMatrix, DVector};
use plotters::prelude::*;
use serde::Deserialize;
use std::collections::BTreeMap;

/// `[package.metadata.fmu.pictures]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Pictures {
    /// The step response, if asked for.
    pub step_response: Option<StepResponse>,
    /// The frequency response, if asked for.
    pub frequency_response: Option<FrequencyResponse>,
}

/// `[package.metadata.fmu.pictures.step-response]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct StepResponse {
    /// The caption.
    pub title: String,
    /// Inputs set to these values after initialization, at the start time, and held.
    pub inputs: BTreeMap<String, f64>,
    /// The Real outputs drawn, of one unit.
    pub outputs: Vec<String>,
    /// The end of the run, s (default: the default experiment's stop time).
    pub stop_time: Option<f64>,
    /// The communication step, s (default: the default experiment's step size).
    pub step_size: Option<f64>,
}

/// `[package.metadata.fmu.pictures.frequency-response]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct FrequencyResponse {
    /// The caption.
    pub title: String,
    /// The Real input the transfer functions are from.
    pub input: String,
    /// An input that carries `input`'s rate (a road's velocity beside its height): moved with it,
    /// at j w times its amplitude.
    pub input_rate: Option<String>,
    /// The Real outputs, of one unit.
    pub outputs: Vec<String>,
    /// The lowest frequency, Hz.
    pub from: f64,
    /// The highest frequency, Hz.
    pub to: f64,
}

/// One picture of the documentation page.
#[derive(Debug, Clone, PartialEq)]
pub struct Picture {
    /// Its file name without extension: `step-response` or `frequency-response`.
    pub name: &'static str,
    /// The caption.
    pub title: String,
    /// The SVG file.
    pub svg: String,
    /// The numbers it plots, one row per point, with a header.
    pub csv: String,
}

/// Width and height of a picture, px.
const SIZE: (u32, u32) = (720, 420);
/// Points of a frequency response, log-spaced.
const FREQUENCIES: usize = 200;

impl Pictures {
    /// The pictures a crate's `[package.metadata.fmu]` asks for (none without `pictures`).
    pub fn from_metadata(package: &str, fmu: &serde_json::Value) -> Result<Pictures, String> {
        let Some(value) = fmu.get("pictures") else {
            return Ok(Pictures::default());
        };
        let pictures: Pictures = serde_json::from_value(value.clone())
            .map_err(|e| format!("package {package}: metadata.fmu.pictures: {e}"))?;
        let field = |table: &str, key: &str| {
            format!("package {package}: metadata.fmu.pictures.{table}.{key}")
        };
        if let Some(s) = &pictures.step_response {
            for (key, value) in [("stop-time", s.stop_time), ("step-size", s.step_size)] {
                if let Some(v) = value.filter(|v| !(v.is_finite() && *v > 0.0)) {
                    return Err(format!(
                        "{} = {v}: must be finite and > 0",
                        field("step-response", key)
                    ));
                }
            }
            if s.outputs.is_empty() {
                return Err(format!(
                    "{}: names no output",
                    field("step-response", "outputs")
                ));
            }
        }
        if let Some(f) = &pictures.frequency_response {
            if !(f.from.is_finite() && f.from > 0.0) {
                return Err(format!(
                    "{} = {}: must be finite and > 0",
                    field("frequency-response", "from"),
                    f.from
                ));
            }
            if !(f.to.is_finite() && f.to > f.from) {
                return Err(format!(
                    "{} = {}: must be finite and above from = {}",
                    field("frequency-response", "to"),
                    f.to,
                    f.from
                ));
            }
            if f.outputs.is_empty() {
                return Err(format!(
                    "{}: names no output",
                    field("frequency-response", "outputs")
                ));
            }
        }
        Ok(pictures)
    }

    /// Whether any picture is asked for.
    pub fn any(&self) -> bool {
        self.step_response.is_some() || self.frequency_response.is_some()
    }

    /// Runs `fmu` and draws each picture asked for.
    pub fn draw(&self, fmu: &Fmu) -> Result<Vec<Picture>, String> {
        let mut drawn = vec![];
        if let Some(s) = &self.step_response {
            drawn.push(step_response(fmu, s).map_err(|e| format!("step-response: {e}"))?);
        }
        if let Some(f) = &self.frequency_response {
            drawn.push(frequency_response(fmu, f).map_err(|e| format!("frequency-response: {e}"))?);
        }
        Ok(drawn)
    }
}

/// The section of the documentation page that shows `pictures` (files beside index.html).
pub fn html(pictures: &[Picture]) -> String {
    if pictures.is_empty() {
        return String::new();
    }
    let figures: String = pictures
        .iter()
        .map(|p| {
            let title = fmu_export::docs::escape(&p.title);
            format!(
                "<figure><img src=\"{name}.svg\" width=\"{w}\" height=\"{h}\" alt=\"{title}\">\
                 <figcaption>{title} ({name}.csv has the numbers)</figcaption></figure>\n",
                name = p.name,
                w = SIZE.0,
                h = SIZE.1
            )
        })
        .collect();
    format!(
        "<h2 id=\"responses\">Responses at the default parameters</h2>\n<p>Drawn from this FMU when \
         it was packaged: the step response in Co-Simulation at the default experiment's \
         communication step, the frequency response from the Model Exchange linearization at the \
         start (the FMU's directional derivatives).</p>\n{figures}"
    )
}

/// A Real variable of the description, by name, with its unit.
fn real<'d>(d: &'d md::ModelDescription, name: &str) -> Result<&'d md::ScalarVariable, String> {
    let v = d
        .model_variables
        .variables
        .iter()
        .find(|v| v.name == name)
        .ok_or_else(|| format!("the FMU has no variable named '{name}'"))?;
    match v.kind {
        md::VariableKind::Real(_) => Ok(v),
        _ => Err(format!(
            "'{name}' is a {} variable, not a Real one",
            v.kind.type_name()
        )),
    }
}

fn unit(v: &md::ScalarVariable) -> String {
    match &v.kind {
        md::VariableKind::Real(r) => r.unit.clone().unwrap_or_else(|| "1".into()),
        _ => "1".into(),
    }
}

/// The one unit of `outputs`.
fn common_unit(d: &md::ModelDescription, outputs: &[String]) -> Result<String, String> {
    let units: Vec<String> = outputs
        .iter()
        .map(|o| real(d, o).map(unit))
        .collect::<Result<_, _>>()?;
    if units.iter().any(|u| *u != units[0]) {
        return Err(format!(
            "the outputs {outputs:?} have different units {units:?}: one picture draws one unit"
        ));
    }
    Ok(units[0].clone())
}

fn input(d: &md::ModelDescription, name: &str) -> Result<u32, String> {
    let v = real(d, name)?;
    if v.causality() != md::Causality::Input {
        return Err(format!("'{name}' is not an input"));
    }
    Ok(v.value_reference)
}

fn step_response(fmu: &Fmu, s: &StepResponse) -> Result<Picture, String> {
    let d = fmu.description();
    let experiment = d.default_experiment.clone().unwrap_or_default();
    let start = experiment.start_time.unwrap_or(0.0);
    let stop = s
        .stop_time
        .or(experiment.stop_time)
        .ok_or("no stop-time, and the FMU has no default stop time")?;
    let h = s
        .step_size
        .or(experiment.step_size)
        .ok_or("no step-size, and the FMU has no default step size")?;
    let steps = ((stop - start) / h).round();
    if !(1.0..=1e6).contains(&steps) {
        return Err(format!(
            "from {start} s to {stop} s in steps of {h} s is {steps} steps: 1 to a million"
        ));
    }
    let unit = common_unit(d, &s.outputs)?;
    for name in s.inputs.keys() {
        input(d, name)?;
    }
    let refs: Vec<u32> = s
        .outputs
        .iter()
        .map(|o| real(d, o).map(|v| v.value_reference))
        .collect::<Result<_, _>>()?;
    let run = fmu
        .instantiate("pictures", Interface::CoSimulation)
        .map_err(|e| e.to_string())?;
    run.initialize(start, Some(stop))
        .map_err(|e| e.to_string())?;
    let inputs: Vec<(&str, f64)> = s.inputs.iter().map(|(k, v)| (k.as_str(), *v)).collect();
    run.set_real(&inputs).map_err(|e| e.to_string())?;
    let mut rows = Vec::with_capacity(steps as usize + 1);
    let mut values = vec![0.0; refs.len()];
    run.get_real_refs(&refs, &mut values)
        .map_err(|e| e.to_string())?;
    rows.push((start, values.clone()));
    for k in 0..steps as usize {
        run.do_step(start + k as f64 * h, h)
            .map_err(|e| e.to_string())?;
        run.get_real_refs(&refs, &mut values)
            .map_err(|e| e.to_string())?;
        rows.push((start + (k + 1) as f64 * h, values.clone()));
    }
    run.terminate().map_err(|e| e.to_string())?;
    let csv = table("time", &s.outputs, &rows);
    let svg = chart(
        &s.title,
        &s.outputs,
        &rows,
        Axes {
            x: "time [s]".into(),
            y: format!("[{unit}]"),
            log: false,
        },
    )?;
    Ok(Picture {
        name: "step-response",
        title: s.title.clone(),
        svg,
        csv,
    })
}

/// The states' value references and those of their derivatives, in ModelStructure's order.
fn states(d: &md::ModelDescription) -> Result<(Vec<u32>, Vec<u32>), String> {
    let vars = &d.model_variables.variables;
    let mut x = vec![];
    let mut dx = vec![];
    for u in d
        .model_structure
        .derivatives
        .iter()
        .flat_map(|l| &l.unknowns)
    {
        let der = vars
            .get(u.index as usize - 1)
            .ok_or("a derivative's index is past the variables")?;
        let md::VariableKind::Real(r) = &der.kind else {
            return Err(format!("the derivative '{}' is not a Real", der.name));
        };
        let state = r
            .derivative
            .and_then(|i| vars.get(i as usize - 1))
            .ok_or_else(|| format!("the derivative '{}' names no state", der.name))?;
        x.push(state.value_reference);
        dx.push(der.value_reference);
    }
    if x.is_empty() {
        return Err("the FMU has no continuous states to linearize".into());
    }
    Ok((x, dx))
}

/// The columns of the Jacobian of `unknowns` over each of `knowns`.
fn jacobian(run: &Instance<'_>, unknowns: &[u32], knowns: &[u32]) -> Result<DMatrix<f64>, String> {
    let mut m = DMatrix::zeros(unknowns.len(), knowns.len());
    for (j, &known) in knowns.iter().enumerate() {
        let column = run
            .directional_derivative(unknowns, &[known], &[1.0])
            .map_err(|e| e.to_string())?;
        m.set_column(j, &DVector::from_vec(column));
    }
    Ok(m)
}

fn frequency_response(fmu: &Fmu, f: &FrequencyResponse) -> Result<Picture, String> {
    let d = fmu.description();
    if !d
        .model_exchange
        .as_ref()
        .is_some_and(|me| me.provides_directional_derivative)
    {
        return Err("the FMU provides no Model Exchange with directional derivatives".into());
    }
    let unit = common_unit(d, &f.outputs)?;
    let input_unit = unit_of(d, &f.input)?;
    let mut inputs = vec![input(d, &f.input)?];
    if let Some(rate) = &f.input_rate {
        inputs.push(input(d, rate)?);
    }
    let outputs: Vec<u32> = f
        .outputs
        .iter()
        .map(|o| real(d, o).map(|v| v.value_reference))
        .collect::<Result<_, _>>()?;
    let (x, dx) = states(d)?;
    let start = d
        .default_experiment
        .as_ref()
        .and_then(|e| e.start_time)
        .unwrap_or(0.0);
    let run = fmu
        .instantiate("pictures", Interface::ModelExchange)
        .map_err(|e| e.to_string())?;
    run.initialize(start, None).map_err(|e| e.to_string())?;
    while run
        .new_discrete_states()
        .map_err(|e| e.to_string())?
        .new_discrete_states_needed
    {}
    run.enter_continuous_time_mode()
        .map_err(|e| e.to_string())?;
    let a = jacobian(&run, &dx, &x)?;
    let b = jacobian(&run, &dx, &inputs)?;
    let c = jacobian(&run, &outputs, &x)?;
    let dd = jacobian(&run, &outputs, &inputs)?;
    run.terminate().map_err(|e| e.to_string())?;
    let complex = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
    let (a, b, c, dd) = (complex(&a), complex(&b), complex(&c), complex(&dd));
    let n = x.len();
    let mut rows = Vec::with_capacity(FREQUENCIES);
    for k in 0..FREQUENCIES {
        let hz = f.from * (f.to / f.from).powf(k as f64 / (FREQUENCIES - 1) as f64);
        let jw = Complex::new(0.0, std::f64::consts::TAU * hz);
        // The input moves as e^(j w t), its rate input (if any) as j w e^(j w t).
        let u = DVector::from_iterator(
            inputs.len(),
            [Complex::new(1.0, 0.0), jw].into_iter().take(inputs.len()),
        );
        let system = DMatrix::<Complex<f64>>::identity(n, n) * jw - &a;
        let state = system
            .lu()
            .solve(&(&b * &u))
            .ok_or_else(|| format!("j w I - A is singular at {hz} Hz"))?;
        let response = &c * state + &dd * &u;
        rows.push((hz, response.iter().map(|z| z.norm()).collect::<Vec<f64>>()));
    }
    let csv = table("frequency", &f.outputs, &rows);
    let svg = chart(
        &f.title,
        &f.outputs,
        &rows,
        Axes {
            x: "frequency [Hz]".into(),
            y: format!("|output / {}| [{unit}/{input_unit}]", f.input),
            log: true,
        },
    )?;
    Ok(Picture {
        name: "frequency-response",
        title: f.title.clone(),
        svg,
        csv,
    })
}

fn unit_of(d: &md::ModelDescription, name: &str) -> Result<String, String> {
    real(d, name).map(unit)
}

fn table(x: &str, names: &[String], rows: &[(f64, Vec<f64>)]) -> String {
    let mut out = format!("{x},{}\n", names.join(","));
    for (t, values) in rows {
        out.push_str(&t.to_string());
        for v in values {
            out.push(',');
            out.push_str(&v.to_string());
        }
        out.push('\n');
    }
    out
}

struct Axes {
    x: String,
    y: String,
    log: bool,
}

/// Each column of `rows` over the first, one colour each, with a legend.
fn chart(
    title: &str,
    names: &[String],
    rows: &[(f64, Vec<f64>)],
    axes: Axes,
) -> Result<String, String> {
    crate::plot::embedded_font()?;
    let fail = |e: &dyn std::fmt::Display| format!("drawing '{title}': {e}");
    let values = rows.iter().flat_map(|(_, v)| v.iter().copied());
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
        (lo.min(y), hi.max(y))
    });
    if !(lo.is_finite() && hi.is_finite()) || (axes.log && lo <= 0.0) {
        return Err(format!("drawing '{title}': values from {lo} to {hi}"));
    }
    let (x0, x1) = (rows[0].0, rows[rows.len() - 1].0);
    let colours = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
    ];
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let mut builder = ChartBuilder::on(&root);
        builder
            .margin(12)
            // Room for the last tick label of the time or frequency axis.
            .margin_right(30)
            .caption(title, ("sans-serif", 18))
            .x_label_area_size(40)
            .y_label_area_size(70);
        let series = |k: usize| rows.iter().map(move |(x, v)| (*x, v[k]));
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart.map_err(|e| fail(&e))?;
                chart
                    .configure_mesh()
                    .x_desc(axes.x.as_str())
                    .y_desc(axes.y.as_str())
                    .label_style(("sans-serif", 12))
                    .draw()
                    .map_err(|e| fail(&e))?;
                for (k, name) in names.iter().enumerate() {
                    let colour = colours[k % colours.len()];
                    chart
                        .draw_series(LineSeries::new(series(k), colour.stroke_width(2)))
                        .map_err(|e| fail(&e))?
                        .label(name.as_str())
                        .legend(move |(x, y)| {
                            PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                        });
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 12))
                    .draw()
                    .map_err(|e| fail(&e))?;
            }};
        }
        if axes.log {
            draw!(
                builder.build_cartesian_2d((x0..x1).log_scale(), (lo / 1.5..hi * 1.5).log_scale())
            );
        } else {
            let pad = if hi > lo {
                0.05 * (hi - lo)
            } else {
                lo.abs().max(1.0) * 0.5
            };
            draw!(builder.build_cartesian_2d(x0..x1, lo - pad..hi + pad));
        }
        root.present().map_err(|e| fail(&e))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metadata(toml: &str) -> Result<Pictures, String> {
        let value: toml::Value = toml::from_str(toml).unwrap();
        Pictures::from_metadata("p", &serde_json::to_value(value).unwrap())
    }

    #[test]
    fn a_wrong_picture_table_is_refused_with_the_key_and_the_rule() {
        assert_eq!(
            metadata("model-identifier = 'M'").unwrap(),
            Pictures::default()
        );
        let e = metadata(
            "[pictures.step-response]\ntitle = 't'\ninputs = {}\noutputs = ['y']\nstop-time = -1.0",
        )
        .unwrap_err();
        assert_eq!(
            e,
            "package p: metadata.fmu.pictures.step-response.stop-time = -1: must be finite and > 0"
        );
        let e = metadata("[pictures.frequency-response]\ntitle = 't'\ninput = 'u'\noutputs = ['y']\nfrom = 10.0\nto = 1.0").unwrap_err();
        assert_eq!(e, "package p: metadata.fmu.pictures.frequency-response.to = 1: must be finite and above from = 10");
        let e = metadata("[pictures.frequency-response]\ntitle = 't'\ninput = 'u'\noutputs = []\nfrom = 1.0\nto = 10.0").unwrap_err();
        assert_eq!(
            e,
            "package p: metadata.fmu.pictures.frequency-response.outputs: names no output"
        );
        let e = metadata("[pictures.bode]\ntitle = 't'").unwrap_err();
        assert!(
            e.starts_with("package p: metadata.fmu.pictures: unknown field `bode`, expected"),
            "{e}"
        );
    }
}

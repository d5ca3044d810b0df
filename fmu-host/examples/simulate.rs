//! Runs any FMU (FMI 2.0 or 3.0, from any exporter) in Co-Simulation with fixed communication
//! steps and prints its outputs as CSV: a host in a page of code, and the way the tests drive FMUs
//! that this project did not make.
//!
//! `cargo run --release -p fmu-host --example simulate -- FILE.fmu [--stop s] [--step s]
//! [--set name=value]... [--output name]... [--log]`
//!
//! Defaults: the model description's default experiment (else 1 s in steps of 1 ms), and every
//! Real (Float64) output. `--set` gives a start value before initialization, parsed by the
//! variable's type (an FMI 3.0 array's, all its elements separated by spaces, row-major: `--set
//! "k=1 4 9"`), and an FMI 3.0 array output is a column per element, `x[1]`, `x[2]`, ...; `--log`
//! turns the FMU's debug logging on and prints every message to stderr.

use fmu_host::{fmi3, Error, Fmu, Interface, LogLine, Options};
use model_description::fmi3::Variable3;
use model_description::{Causality, DefaultExperiment};

struct Args {
    path: String,
    stop: Option<f64>,
    step: Option<f64>,
    set: Vec<(String, String)>,
    outputs: Vec<String>,
    log: bool,
}

fn parse() -> Result<Args, String> {
    let mut args = std::env::args().skip(1);
    let mut parsed = Args {
        path: String::new(),
        stop: None,
        step: None,
        set: vec![],
        outputs: vec![],
        log: false,
    };
    let number = |flag: &str, v: Option<String>| -> Result<f64, String> {
        let v = v.ok_or(format!("{flag} needs a value"))?;
        v.parse()
            .map_err(|_| format!("{flag} {v:?} is not a number"))
    };
    while let Some(a) = args.next() {
        match a.as_str() {
            "--stop" => parsed.stop = Some(number("--stop", args.next())?),
            "--step" => parsed.step = Some(number("--step", args.next())?),
            "--output" => parsed
                .outputs
                .push(args.next().ok_or("--output needs a name")?),
            "--log" => parsed.log = true,
            "--set" => {
                let pair = args.next().ok_or("--set needs name=value")?;
                let (name, value) = pair
                    .split_once('=')
                    .ok_or(format!("--set {pair:?} is not name=value"))?;
                parsed.set.push((name.to_string(), value.to_string()));
            }
            flag if flag.starts_with("--") => return Err(format!("unknown option {flag}")),
            path if parsed.path.is_empty() => parsed.path = path.to_string(),
            extra => return Err(format!("a second FMU {extra:?}: one at a time")),
        }
    }
    if parsed.path.is_empty() {
        return Err("usage: simulate FILE.fmu [--stop s] [--step s] [--set name=value]... [--output name]... [--log]".into());
    }
    Ok(parsed)
}

fn options(log: bool) -> Options {
    Options {
        logging_on: log,
        on_message: log
            .then(|| -> fmu_host::LogCallback { Box::new(|line: &LogLine| eprintln!("{line}")) }),
        ..Default::default()
    }
}

/// What the run needs of an instance, for either standard.
trait Driven {
    /// Sets `name` from text, parsed by the variable's type.
    fn set_text(&self, name: &str, value: &str) -> Result<(), String>;
    /// Reads Real (Float64) variables.
    fn reals(&self, names: &[&str]) -> Result<Vec<f64>, Error>;
    /// Debug logging of every category.
    fn log_everything(&self) -> Result<(), Error>;
    fn start(&self, stop: f64) -> Result<(), Error>;
    fn step(&self, t: f64, h: f64) -> Result<(), Error>;
    fn finish(&self) -> Result<(), Error>;
    /// The column names of `names`' values: the names, an FMI 3.0 array's as its elements.
    fn columns(&self, names: &[&str]) -> Vec<String> {
        names.iter().map(|n| n.to_string()).collect()
    }
}

fn parsed<T: std::str::FromStr>(name: &str, value: &str, ty: &str) -> Result<T, String> {
    value
        .parse()
        .map_err(|_| format!("--set {name}={value}: {value:?} is not of type {ty}"))
}

impl Driven for fmu_host::Instance<'_> {
    fn set_text(&self, name: &str, value: &str) -> Result<(), String> {
        let ty = self
            .fmu()
            .description()
            .variable(name)
            .map(|(_, v)| v.kind.type_name());
        match ty.ok_or(format!("--set {name}: no such variable"))? {
            "Real" => self.set_real(&[(name, parsed(name, value, "Real")?)]),
            // An enumeration is set as its item's value, an fmi2Integer.
            "Integer" | "Enumeration" => {
                self.set_integer(&[(name, parsed(name, value, "Integer")?)])
            }
            "Boolean" => self.set_boolean(&[(name, parsed(name, value, "Boolean")?)]),
            _ => self.set_string(&[(name, value)]),
        }
        .map_err(|e| e.to_string())
    }
    fn reals(&self, names: &[&str]) -> Result<Vec<f64>, Error> {
        self.get_real(names)
    }
    fn log_everything(&self) -> Result<(), Error> {
        self.set_debug_logging(true, &[])
    }
    fn start(&self, stop: f64) -> Result<(), Error> {
        self.initialize(0.0, Some(stop))
    }
    fn step(&self, t: f64, h: f64) -> Result<(), Error> {
        self.do_step(t, h)
    }
    fn finish(&self) -> Result<(), Error> {
        self.terminate()
    }
}

impl Driven for fmi3::Instance<'_> {
    fn set_text(&self, name: &str, value: &str) -> Result<(), String> {
        let variables = &self.fmu().description().model_variables.variables;
        let v = variables.iter().find(|v| v.common().name == name);
        let v = v.ok_or(format!("--set {name}: no such variable"))?;
        if !v.common().dimensions.is_empty() {
            fn all<T: std::str::FromStr>(
                name: &str,
                value: &str,
                ty: &str,
            ) -> Result<Vec<T>, String> {
                value
                    .split_whitespace()
                    .map(|x| parsed(name, x, ty))
                    .collect()
            }
            return match v {
                Variable3::Float64(_) => {
                    self.set_float64_array(name, &all(name, value, "Float64")?)
                }
                Variable3::Int32(_) => self.set_int32_array(name, &all(name, value, "Int32")?),
                Variable3::Boolean(_) => {
                    self.set_boolean_array(name, &all(name, value, "Boolean")?)
                }
                _ => {
                    return Err(format!(
                        "--set {name}: an array of this type is not set here"
                    ))
                }
            }
            .map_err(|e| e.to_string());
        }
        match v {
            Variable3::Float64(_) => self.set_float64(&[(name, parsed(name, value, "Float64")?)]),
            Variable3::Int32(_) => self.set_int32(&[(name, parsed(name, value, "Int32")?)]),
            Variable3::Boolean(_) => self.set_boolean(&[(name, parsed(name, value, "Boolean")?)]),
            Variable3::String(_) => self.set_string(&[(name, value)]),
            Variable3::Enumeration(_) => {
                self.set_enumeration(&[(name, parsed(name, value, "Enumeration")?)])
            }
            other => {
                return Err(format!(
                    "--set {name}: a {} variable is not set here",
                    other.type_name()
                ))
            }
        }
        .map_err(|e| e.to_string())
    }
    fn reals(&self, names: &[&str]) -> Result<Vec<f64>, Error> {
        self.get_float64(names)
    }
    fn columns(&self, names: &[&str]) -> Vec<String> {
        let d = self.fmu().description();
        let mut out = vec![];
        for &name in names {
            let v = d
                .model_variables
                .variables
                .iter()
                .find(|v| v.common().name == name);
            let dims: Vec<u64> = v
                .map(|v| {
                    v.common()
                        .dimensions
                        .iter()
                        .filter_map(|x| x.start)
                        .collect()
                })
                .unwrap_or_default();
            out.extend(fmu_host::simulation::element_names(name, &dims));
        }
        out
    }
    fn log_everything(&self) -> Result<(), Error> {
        self.set_debug_logging(true, &[])
    }
    fn start(&self, stop: f64) -> Result<(), Error> {
        self.initialize(0.0, Some(stop))
    }
    fn step(&self, t: f64, h: f64) -> Result<(), Error> {
        self.do_step(t, h).map(|_| ())
    }
    fn finish(&self) -> Result<(), Error> {
        self.terminate()
    }
}

/// Sets the start values, initializes and prints a row per communication point.
fn drive(
    inst: &dyn Driven,
    args: &Args,
    default_outputs: Vec<String>,
    default_experiment: Option<&DefaultExperiment>,
) -> Result<(), String> {
    let (stop, h) = (
        args.stop
            .or(default_experiment.and_then(|e| e.stop_time))
            .unwrap_or(1.0),
        args.step
            .or(default_experiment.and_then(|e| e.step_size))
            .unwrap_or(1e-3),
    );
    if args.log {
        inst.log_everything().map_err(|e| e.to_string())?;
    }
    for (name, value) in &args.set {
        inst.set_text(name, value)?;
    }
    let outputs = if args.outputs.is_empty() {
        default_outputs
    } else {
        args.outputs.clone()
    };
    let names: Vec<&str> = outputs.iter().map(String::as_str).collect();
    inst.start(stop).map_err(|e| e.to_string())?;
    println!("time,{}", inst.columns(&names).join(","));
    let steps = (stop / h).round() as u64;
    for k in 0..=steps {
        let t = k as f64 * h;
        let values = inst.reals(&names).map_err(|e| e.to_string())?;
        let row: Vec<String> = std::iter::once(t)
            .chain(values)
            .map(|v| format!("{v:e}"))
            .collect();
        println!("{}", row.join(","));
        if k < steps {
            inst.step(t, h).map_err(|e| e.to_string())?;
        }
    }
    inst.finish().map_err(|e| e.to_string())
}

fn run2(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let fmu = Fmu::load(&args.path)?;
    let d = fmu.description();
    let outputs = d
        .model_variables
        .variables
        .iter()
        .filter(|v| v.causality() == Causality::Output && v.kind.type_name() == "Real")
        .map(|v| v.name.clone())
        .collect();
    let inst = fmu.instantiate_with("simulate", Interface::CoSimulation, options(args.log))?;
    Ok(drive(&inst, args, outputs, d.default_experiment.as_ref())?)
}

fn run3(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let fmu = fmi3::Fmu::load(&args.path)?;
    let d = fmu.description();
    let outputs = d
        .model_variables
        .variables
        .iter()
        .filter_map(|v| match v {
            Variable3::Float64(f) if f.causality == Some(Causality::Output) => Some(f.name.clone()),
            _ => None,
        })
        .collect();
    let inst = fmu.instantiate_with("simulate", Interface::CoSimulation, options(args.log))?;
    Ok(drive(&inst, args, outputs, d.default_experiment.as_ref())?)
}

fn main() {
    let result = parse().and_then(|args| {
        let version = fmu_host::fmi_version(args.path.as_ref()).map_err(|e| e.to_string())?;
        if version.starts_with("3.") {
            run3(&args)
        } else {
            run2(&args)
        }
        .map_err(|e| e.to_string())
    });
    let code = match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("simulate: {e}");
            1
        }
    };
    // The FMU is dropped by now (freed, its folder removed); some FMUs' libraries crash in their
    // finalizers at process exit (pythonfmu3's do, now and then), so the process ends without them.
    fmu_host::exit_skipping_finalizers(code)
}

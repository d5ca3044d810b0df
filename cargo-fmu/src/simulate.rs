//! `cargo fmu simulate FILE.fmu`: a run of any FMU, as fmusim and fmpy's `simulate_fmu` make one
//! (fmu_host::simulation does the run; this is its command line and its files).

use fmu_host::simulation::{simulate, Inputs, Settings};
use fmu_host::{Interface, LogLine, Options};

pub(crate) const USAGE: &str =
    "  cargo fmu simulate FILE.fmu [--interface cs|me|se] [--start s] [--stop s]
      [--output-interval s] [--tolerance x] [--set name=value]... [--input FILE.csv]
      [--output name]... [--csv FILE] [--plot FILE.png] [--log]
      Runs an FMU of either standard from any exporter and writes its outputs as CSV (to stdout,
      or FILE): a row per output point, a column per output of every type (or each --output
      named; an array's elements as name[i]). Co-Simulation where the FMU has it (--interface me:
      Model Exchange, integrated here by Dormand-Prince 5(4) at the relative tolerance, default
      the FMU's default experiment's or 1e-6, state events located by the event indicators;
      an FMI 3.0 FMU's time-based input clocks activated at their ticks, in Co-Simulation too
      where the FMU has Event Mode, its output clocks' ticks listed on stderr; --interface se: FMI 3.0 Scheduled Execution, each time-based
      input clock's model partition activated at its ticks, in the order of the clocks'
      priorities where they tick together, a row at each output point; a triggered input
      clock has nothing in a run to trigger it).
      The start, stop time and output interval default to the default experiment's (else 0,
      1 s, a 500th of the run). --set gives a start value, parsed by the variable's type (an
      array's elements separated by spaces, a Boolean true or false, a Binary in hex; an FMI 3.0
      structural parameter is set first, in Configuration Mode, and sizes its arrays). --input
      reads fmpy's input format: a header time,name,..., then rows of numbers; a float input
      of continuous variability is interpolated linearly, the others held; a time given twice
      is a step; an array's elements are space-separated in one cell; in Co-Simulation a jump between output points is a communication point (and a
      row) of its own where the FMU takes steps of any size. --plot draws each numeric output
      over time into a PNG, a panel each (the same bytes for the same run on any machine: the
      font is embedded). --log turns the FMU's debug logging on and prints its messages to
      stderr. An FMU that asks to terminate (FMI 2.0: Discard and fmi2Terminated; the values at
      its last successful time the last row), or refuses a step with Discard, ends the run
      there: said on stderr, the rows until then written, and the exit status 0.";

struct Args {
    path: String,
    settings: Settings,
    csv: Option<String>,
    plot: Option<String>,
}

fn parse(args: &[String]) -> Result<Args, String> {
    let mut it = args.iter();
    let mut s = Settings::default();
    let (mut path, mut csv, mut plot, mut log) = (None, None, None, false);
    let value = |flag: &str, v: Option<&String>| -> Result<String, String> {
        v.cloned().ok_or(format!("{flag} needs a value"))
    };
    fn number(flag: &str, v: String) -> Result<f64, String> {
        v.parse()
            .map_err(|_| format!("{flag} {v:?} is not a number"))
    }
    while let Some(a) = it.next() {
        match a.as_str() {
            "--interface" => {
                s.interface = Some(match value(a, it.next())?.as_str() {
                    "cs" => Interface::CoSimulation,
                    "me" => Interface::ModelExchange,
                    "se" => Interface::ScheduledExecution,
                    other => {
                        return Err(format!(
                            "--interface {other:?}: cs (Co-Simulation), me (Model Exchange) or \
                             se (Scheduled Execution)"
                        ))
                    }
                })
            }
            "--start" => s.start_time = Some(number(a, value(a, it.next())?)?),
            "--stop" => s.stop_time = Some(number(a, value(a, it.next())?)?),
            "--output-interval" => s.output_interval = Some(number(a, value(a, it.next())?)?),
            "--tolerance" => s.tolerance = Some(number(a, value(a, it.next())?)?),
            "--set" => {
                let pair = value(a, it.next())?;
                let (name, v) = pair
                    .split_once('=')
                    .ok_or(format!("--set {pair:?} is not name=value"))?;
                s.start_values.push((name.to_string(), v.to_string()));
            }
            "--input" => {
                let file = value(a, it.next())?;
                let text =
                    std::fs::read_to_string(&file).map_err(|e| format!("--input {file}: {e}"))?;
                s.inputs = Some(Inputs::from_csv(&text).map_err(|e| format!("{file}: {e}"))?);
            }
            "--output" => s.outputs.push(value(a, it.next())?),
            "--csv" => csv = Some(value(a, it.next())?),
            "--plot" => plot = Some(value(a, it.next())?),
            "--log" => log = true,
            flag if flag.starts_with('-') => {
                return Err(format!("unknown option '{flag}'\nusage:\n{USAGE}"))
            }
            file if path.is_none() => path = Some(file.to_string()),
            extra => return Err(format!("a second FMU {extra:?}: one at a time")),
        }
    }
    if log {
        s.options = Options {
            logging_on: true,
            on_message: Some(Box::new(|line: &LogLine| eprintln!("{line}"))),
            ..Default::default()
        };
    }
    Ok(Args {
        path: path.ok_or(format!("which FMU?\nusage:\n{USAGE}"))?,
        settings: s,
        csv,
        plot,
    })
}

pub(crate) fn run(args: &[String]) -> Result<(), String> {
    let Args {
        path,
        settings,
        csv,
        plot,
    } = parse(args)?;
    let run = simulate(&path, settings).map_err(|e| format!("{path}: {e}"))?;
    for broken in &run.broken_rules {
        eprintln!(
            "cargo fmu simulate: warning: {path}: the model description breaks a rule of its \
             standard (the run went on): {broken}"
        );
    }
    let write = |out: &mut dyn std::io::Write| -> std::io::Result<()> {
        let mut out = std::io::BufWriter::new(out);
        run.write_csv(&mut out)?;
        std::io::Write::flush(&mut out)
    };
    match &csv {
        Some(file) => {
            let mut f = std::fs::File::create(file).map_err(|e| format!("{file}: {e}"))?;
            write(&mut f).map_err(|e| format!("{file}: {e}"))?;
        }
        None => write(&mut std::io::stdout().lock()).map_err(|e| format!("stdout: {e}"))?,
    }
    if let Some(file) = &plot {
        crate::plot::plot(&run, file.as_ref())?;
    }
    if let Some(why) = &run.ended_early {
        let last = run.time.last().copied().unwrap_or(f64::NAN);
        eprintln!(
            "cargo fmu simulate: {} ended at t = {last}: {why}",
            run.model
        );
    }
    for (clock, ticks) in &run.ticks {
        let shown: Vec<String> = ticks.iter().take(10).map(|t| t.to_string()).collect();
        let more = if ticks.len() > 10 { ", ..." } else { "" };
        eprintln!(
            "cargo fmu simulate: output clock {clock} ticked {} times: {}{more}",
            ticks.len(),
            shown.join(", ")
        );
    }
    if run.interface == Interface::ModelExchange {
        eprintln!(
            "cargo fmu simulate: {} in Model Exchange: {} rows, {} steps, {} events",
            run.model,
            run.time.len(),
            run.steps,
            run.events
        );
    }
    Ok(())
}

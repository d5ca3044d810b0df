//! The full-vehicle ride study: every damper setting of four ZenerCorner FMUs under a VehicleBody
//! FMU, on an ISO 8608 road, judged by ISO 2631-1 comfort and road holding.
//!
//! `cargo run --release --example ride` runs settings 0..=22 on a class C road at 20 m/s and writes
//! `target/ride/ride.csv` and `target/ride/ride.png`. Options (defaults in brackets):
//! `--class A..D [C]`, `--speed m/s [20]`, `--duration s [60]`, `--settle s [2]`, `--step s [0.00025]`,
//! `--seed N [2026]`, `--threads N [all cores]`, `--fmus DIR [target/fmu]`, `--out DIR [target/ride]`;
//! `--setting N --series FILE` runs one setting and writes its time series (CSV) instead;
//! `--setting N --json` runs one setting and prints its metrics as one JSON object (every column of
//! ride.csv and the variant's parameters, numbers in shortest round-trip form: the campaign
//! runner's task, examples/ride/campaign);
//! `--set body.NAME=VALUE` / `--set corner.NAME=VALUE` (repeatable) gives VehicleBody or all four
//! ZenerCorners a Real parameter value instead of its start value (a vehicle variant);
//! `--no-contacts` gives the corners the paper's linear tyre (which also pulls) and no travel stops,
//! instead of tyre lift-off and stops; `--exchange after-step` reads every output right after the
//! step, before any input is set, as SSP importers do (master::Exchange), instead of `in-order`.

use fmu_core::modal::exact_optimum;
use fmu_core::{Configuration, Params};
use indicatif::{ProgressBar, ProgressStyle};
use plotters::prelude::*;
use ride::master::{self, Exchange, Fmus, RunSpec, Vehicle};
use ride::road::{Road, RoadClass};
use ride::study::{self, Metrics, SettingResult, Sweep};
use std::error::Error;
use std::path::{Path, PathBuf};

// The default step: the coupling error falls with the step (first order), and at 0.25 ms the
// metrics of the settings whose wheels stay on the road are within 0.1 % of their limit; where
// they leave it a quarter of the time, the landings make them scatter by about 2 % between steps
// (docs/full-vehicle.md).

struct Options {
    class: RoadClass,
    speed: f64,
    duration: f64,
    settle: f64,
    step: f64,
    seed: u64,
    threads: usize,
    fmus: PathBuf,
    out: PathBuf,
    single: Option<(i32, Single)>,
    contacts: bool,
    exchange: Exchange,
    vehicle: Vehicle,
}

/// What a one-setting run writes.
enum Single {
    /// The time series, to a CSV file.
    Series(PathBuf),
    /// The metrics, as JSON on stdout.
    Json,
}

fn parse() -> Result<Options, String> {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let workspace = manifest.canonicalize().unwrap_or(manifest);
    let mut o = Options {
        class: RoadClass::C,
        speed: 20.0,
        duration: 60.0,
        settle: 2.0,
        step: 2.5e-4,
        seed: 2026,
        threads: std::thread::available_parallelism().map_or(2, |n| n.get()),
        fmus: workspace.join("target/fmu"),
        out: workspace.join("target/ride"),
        single: None,
        contacts: true,
        exchange: Exchange::InOrder,
        vehicle: Vehicle::default(),
    };
    let mut setting = None;
    let mut series = None;
    let mut json = false;
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let mut value = || args.next().ok_or(format!("{flag} needs a value"));
        let number = |v: String| {
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && *x > 0.0)
                .ok_or(format!("{flag} {v}: must be a number > 0"))
        };
        match flag.as_str() {
            "--class" => {
                let v = value()?;
                o.class =
                    RoadClass::parse(&v).ok_or(format!("--class {v}: must be A, B, C or D"))?
            }
            "--speed" => o.speed = number(value()?)?,
            "--duration" => o.duration = number(value()?)?,
            "--settle" => o.settle = value()?.parse().map_err(|e| format!("--settle: {e}"))?,
            "--step" => o.step = number(value()?)?,
            "--seed" => o.seed = value()?.parse().map_err(|e| format!("--seed: {e}"))?,
            "--threads" => o.threads = value()?.parse().map_err(|e| format!("--threads: {e}"))?,
            "--fmus" => o.fmus = value()?.into(),
            "--out" => o.out = value()?.into(),
            "--setting" => {
                let v = value()?;
                setting = Some(
                    v.parse::<i32>()
                        .ok()
                        .filter(|s| (0..=22).contains(s))
                        .ok_or(format!("--setting {v}: must be an integer 0..=22"))?,
                )
            }
            "--series" => series = Some(PathBuf::from(value()?)),
            "--json" => json = true,
            "--set" => o.vehicle.set(&value()?)?,
            "--no-contacts" => o.contacts = false,
            "--exchange" => {
                o.exchange = match value()?.as_str() {
                    "in-order" => Exchange::InOrder,
                    "after-step" => Exchange::AfterStep,
                    v => return Err(format!("--exchange {v}: must be in-order or after-step")),
                }
            }
            other => {
                return Err(format!(
                    "unknown option {other} (see the top of examples/ride/examples/ride.rs)"
                ))
            }
        }
    }
    if !(o.settle >= 0.0 && o.settle < o.duration) {
        return Err(format!(
            "--settle {}: must be >= 0 and less than --duration {}",
            o.settle, o.duration
        ));
    }
    o.single = match (setting, series, json) {
        (Some(s), Some(f), false) => Some((s, Single::Series(f))),
        (Some(s), None, true) => Some((s, Single::Json)),
        (None, None, false) => None,
        _ => return Err("--setting goes with one of --series FILE and --json".into()),
    };
    Ok(o)
}

fn main() {
    if let Err(e) = run() {
        eprintln!("ride: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn Error>> {
    let o = parse()?;
    let probe = Fmus::load(&o.fmus)?;
    o.vehicle.check(&probe)?;
    let wheelbase = master::wheelbase(&probe, &o.vehicle)?;
    let road = Road::generate(
        o.class,
        o.speed,
        wheelbase,
        o.duration,
        fmu_core::road::STUDY_DX,
        o.seed,
    );
    if let Some((setting, single)) = &o.single {
        let spec = RunSpec {
            setting: *setting,
            step: o.step,
            duration: o.duration,
            contacts: o.contacts,
            exchange: o.exchange,
        };
        let series = master::run(&probe, &road, spec, &o.vehicle, |_| {})?;
        let m = Metrics::of(&series, (o.settle / o.step).round() as usize, o.step);
        match single {
            Single::Series(file) => {
                std::fs::write(file, series.to_csv())?;
                println!("setting {setting}: {}", describe(&m));
                println!("wrote {}", file.display());
            }
            Single::Json => {
                let c_low = probe
                    .damper_map()?
                    .curve(*setting as usize)
                    .map_or(f64::NAN, |c| c.low_speed_mean());
                let r = SettingResult {
                    setting: *setting,
                    c_low,
                    metrics: m,
                };
                let fields: Vec<String> = result_columns(&r)
                    .into_iter()
                    .chain(series.parameters)
                    .map(|(name, v)| format!("\"{name}\": {}", json_number(v)))
                    .collect();
                println!("{{\"setting\": {setting}, {}}}", fields.join(", "));
            }
        }
        return Ok(());
    }
    let sweep = Sweep {
        settings: (0..=22).collect(),
        step: o.step,
        duration: o.duration,
        settle: o.settle,
        threads: o.threads,
        contacts: o.contacts,
        exchange: o.exchange,
        vehicle: o.vehicle.clone(),
    };
    let steps = (o.duration / o.step).round() as u64 * sweep.settings.len() as u64;
    let bar = ProgressBar::new(steps);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {percent}% {elapsed_precise} (eta {eta})")?
            .progress_chars("=> "),
    );
    bar.set_message(format!("{} settings", sweep.settings.len()));
    let started = std::time::Instant::now();
    let results = study::run(&o.fmus, &road, &sweep, &|n| bar.inc(n))?;
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    let front = study::pareto(&results);

    std::fs::create_dir_all(&o.out)?;
    let csv = o.out.join("ride.csv");
    std::fs::write(&csv, table_csv(&results, &front))?;
    let png = o.out.join("ride.png");
    plot(&png, &results, &front, &o)?;

    println!(
        "Ride study: ISO 8608 class {:?} road at {} m/s, {} s per setting ({} s settling), step {} s, seed {}, {}",
        o.class,
        o.speed,
        o.duration,
        o.settle,
        o.step,
        o.seed,
        if o.contacts {
            format!(
                "tyre lift-off, stops {} mm (bump) and {} mm (rebound)",
                1e3 * master::BUMP_STOP,
                1e3 * master::REBOUND_STOP
            )
        } else {
            "linear tyre, no stops".to_string()
        }
    );
    println!(
        "{:>7} {:>9} {:>10} {:>10} {:>10} {:>10} {:>11} {:>23} {:>23}  pareto",
        "setting",
        "c_low",
        "Wk rms",
        "tyre load",
        "travel",
        "travel",
        "front/rear",
        "airborne %",
        "on a stop %"
    );
    println!(
        "{:>7} {:>9} {:>10} {:>10} {:>10} {:>10} {:>11} {:>23} {:>23}",
        "",
        "N.s/m",
        "m/s2",
        "rms/static",
        "rms mm",
        "peak mm",
        "tyre load",
        "fl/fr/rl/rr",
        "fl/fr/rl/rr"
    );
    for r in &results {
        let m = &r.metrics;
        println!(
            "{:>7} {:>9.0} {:>10.4} {:>10.4} {:>10.2} {:>10.2} {:>5.3}/{:.3} {:>23} {:>23}  {}",
            r.setting,
            r.c_low,
            m.comfort,
            m.road_holding(),
            1e3 * m.travel_rms_max(),
            1e3 * m.travel_peak_max(),
            (m.tyre_load[0] + m.tyre_load[1]) / 2.0,
            (m.tyre_load[2] + m.tyre_load[3]) / 2.0,
            percentages(&m.airborne),
            percentages(&m.on_stop),
            if front.contains(&r.setting) { "*" } else { "" }
        );
    }
    println!("Pareto-optimal settings (comfort vs road holding): {front:?}");
    compare_with_optimum(&probe, &o.vehicle, &results, &front)?;
    println!(
        "{} settings in {elapsed:.1} s on {} threads; wrote {} and {}",
        results.len(),
        o.threads,
        csv.display(),
        png.display()
    );
    Ok(())
}

fn describe(m: &Metrics) -> String {
    format!(
        "Wk-weighted seat acceleration {:.4} m/s2 rms, dynamic tyre load {:.4} of static (worst corner), travel {:.2} mm rms, {:.2} mm peak, airborne {} %, on a stop {} % (fl/fr/rl/rr)",
        m.comfort,
        m.road_holding(),
        1e3 * m.travel_rms_max(),
        1e3 * m.travel_peak_max(),
        percentages(&m.airborne),
        percentages(&m.on_stop)
    )
}

/// Four fractions as percentages, fl/fr/rl/rr.
fn percentages(f: &[f64; 4]) -> String {
    let p: Vec<String> = f.iter().map(|v| format!("{:.2}", 100.0 * v)).collect();
    p.join("/")
}

/// fmu-core's optimal c_s (the hub mode's best damping ratio) for the corner on the rig and with
/// each axle's share of the body, set against the study's Pareto settings.
fn compare_with_optimum(
    fmus: &Fmus,
    vehicle: &Vehicle,
    results: &[SettingResult],
    front: &[i32],
) -> Result<(), Box<dyn Error>> {
    let body = master::vehicle_body(fmus, vehicle, None)?;
    let loads = body.get_real(&["fl.static_load", "rl.static_load"])?;
    let (front_share, rear_share) = (loads[0] / master::GRAVITY, loads[1] / master::GRAVITY);
    let cases = [
        (
            "body fixed (the corner on the paper's rig)",
            Params::default(),
            Configuration::BodyFixed,
        ),
        (
            "front quarter car",
            Params {
                m_s: front_share,
                ..Params::default()
            },
            Configuration::BodyFree,
        ),
        (
            "rear quarter car",
            Params {
                m_s: rear_share,
                ..Params::default()
            },
            Configuration::BodyFree,
        ),
    ];
    let nearest = |c: f64| {
        results
            .iter()
            .min_by(|a, b| {
                (a.c_low.ln() - c.ln())
                    .abs()
                    .total_cmp(&(b.c_low.ln() - c.ln()).abs())
            })
            .map_or(-1, |r| r.setting)
    };
    for (what, p, config) in cases {
        let o = exact_optimum(&p, config)?;
        println!(
            "fmu-core's optimal c_s, {what} (m_s {:.0} kg): {:.0} N.s/m (hub-mode damping ratio {:.3}); nearest setting {}",
            p.m_s,
            o.c_s,
            o.zeta_hub,
            nearest(o.c_s)
        );
    }
    let c_low: Vec<String> = front
        .iter()
        .filter_map(|s| results.iter().find(|r| r.setting == *s))
        .map(|r| format!("{}: {:.0}", r.setting, r.c_low))
        .collect();
    println!(
        "Pareto settings' low-speed damping (N.s/m): {}",
        c_low.join(", ")
    );
    Ok(())
}

/// A setting's low-speed damping and every metric, as named columns.
fn result_columns(r: &SettingResult) -> Vec<(String, f64)> {
    let mut out = vec![("c_low_N.s/m".to_string(), r.c_low)];
    out.extend(r.metrics.columns());
    out
}

/// A number as JSON and CSV write it here: the shortest text that reads back to the same bits
/// (Rust's `{:?}`, which Python's `float` and `json` parse exactly); JSON has no NaN, so `null`.
fn json_number(v: f64) -> String {
    if v.is_finite() {
        format!("{v:?}")
    } else {
        "null".to_string()
    }
}

/// ride.csv: a row per setting, every number to the bit (so that a campaign's table can be
/// compared with it exactly).
fn table_csv(results: &[SettingResult], front: &[i32]) -> String {
    let mut out = String::new();
    for (k, r) in results.iter().enumerate() {
        let columns = result_columns(r);
        if k == 0 {
            let names: Vec<&str> = columns.iter().map(|(n, _)| n.as_str()).collect();
            out.push_str(&format!("setting,{},pareto\n", names.join(",")));
        }
        let values: Vec<String> = columns.iter().map(|(_, v)| format!("{v:?}")).collect();
        out.push_str(&format!(
            "{},{},{}\n",
            r.setting,
            values.join(","),
            front.contains(&r.setting)
        ));
    }
    out
}

/// Comfort against road holding, one labelled point per setting, the Pareto front joined.
fn plot(
    path: &Path,
    results: &[SettingResult],
    front: &[i32],
    o: &Options,
) -> Result<(), Box<dyn Error>> {
    let xs = results.iter().map(|r| r.metrics.road_holding());
    let ys = results.iter().map(|r| r.metrics.comfort);
    let (x0, x1) = xs.fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    let (y0, y1) = ys.fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    let (px, py) = ((x1 - x0) * 0.08, (y1 - y0) * 0.08);
    let root = BitMapBackend::new(path, (1000, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Damper settings 0-22: ISO 8608 class {:?} road, {} m/s, {}",
                o.class,
                o.speed,
                if o.contacts {
                    "tyre lift-off and travel stops"
                } else {
                    "linear tyre, no stops"
                }
            ),
            ("sans-serif", 24),
        )
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d((x0 - px)..(x1 + px), (y0 - py)..(y1 + py))?;
    chart
        .configure_mesh()
        .x_desc("Road holding: RMS dynamic tyre load / static load, worst corner (lower is better)")
        .y_desc("Comfort: ISO 2631-1 Wk-weighted seat acceleration, m/s2 RMS (lower is better)")
        .draw()?;
    let mut pareto: Vec<(f64, f64)> = results
        .iter()
        .filter(|r| front.contains(&r.setting))
        .map(|r| (r.metrics.road_holding(), r.metrics.comfort))
        .collect();
    pareto.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart
        .draw_series(LineSeries::new(pareto, RED.stroke_width(2)))?
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    for r in results {
        let on_front = front.contains(&r.setting);
        let colour = if on_front { RED } else { BLUE };
        let at = (r.metrics.road_holding(), r.metrics.comfort);
        chart.draw_series(std::iter::once(Circle::new(at, 5, colour.filled())))?;
        chart.draw_series(std::iter::once(Text::new(
            r.setting.to_string(),
            at,
            ("sans-serif", 16).into_font().color(&BLACK),
        )))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

//! The sweep over the damper settings: one full-vehicle run per setting, in parallel, with the
//! metrics the field uses and the Pareto front of comfort against road holding.

use crate::comfort::weighted_rms;
use crate::master::{self, Fmus, RunSpec, Series, Vehicle, CORNERS};
use crate::road::Road;
use crate::{peak, rms};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// The ride metrics of one run, over the record after the settling time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// ISO 2631-1 Wk-weighted RMS of the vertical acceleration at the seat point, m/s2 (comfort).
    pub comfort: f64,
    /// RMS dynamic tyre load over static tyre load, per corner (road holding; lower holds better).
    pub tyre_load: [f64; 4],
    /// RMS suspension travel (damper stroke, spring.compression), per corner, m.
    pub travel_rms: [f64; 4],
    /// Peak suspension travel, per corner, m.
    pub travel_peak: [f64; 4],
    /// Fraction of the time the wheel is off the road, per corner (its total tyre load is zero).
    pub airborne: [f64; 4],
    /// Fraction of the time the suspension is on its bump or rebound stop, per corner.
    pub on_stop: [f64; 4],
}

impl Metrics {
    /// From a recorded run, ignoring the first `settle` samples (the start from rest).
    pub fn of(series: &Series, settle: usize, dt: f64) -> Metrics {
        let mut m = Metrics {
            comfort: weighted_rms(&series.column("seat.a", settle), dt),
            tyre_load: [0.0; 4],
            travel_rms: [0.0; 4],
            travel_peak: [0.0; 4],
            airborne: [0.0; 4],
            on_stop: [0.0; 4],
        };
        // Each column copied once (a run's record is a few hundred thousand wide rows).
        for (i, corner) in CORNERS.iter().enumerate() {
            let force = series.column(&format!("{corner}.tyre.force"), settle);
            let travel = series.column(&format!("{corner}.spring.compression"), settle);
            let load = series.static_tyre_loads[i];
            m.tyre_load[i] = rms(&force) / load;
            m.travel_rms[i] = rms(&travel);
            m.travel_peak[i] = peak(&travel);
            // Airborne, the corner's dynamic tyre force is exactly minus its static load.
            m.airborne[i] = fraction(&force, |f| load + f == 0.0);
            m.on_stop[i] = match series.stops {
                Some((bump, rebound)) => fraction(&travel, |s| s > bump || s < -rebound),
                None => 0.0,
            };
        }
        m
    }

    /// Road holding as one number: the worst corner's dynamic tyre load ratio.
    pub fn road_holding(&self) -> f64 {
        worst(&self.tyre_load)
    }

    /// The largest RMS suspension travel of the four corners, m.
    pub fn travel_rms_max(&self) -> f64 {
        worst(&self.travel_rms)
    }

    /// The largest peak suspension travel of the four corners, m.
    pub fn travel_peak_max(&self) -> f64 {
        worst(&self.travel_peak)
    }

    /// Every metric as a named column, the unit in the name (ride.csv's and the campaign
    /// table's columns), per corner in the order fl, fr, rl, rr.
    pub fn columns(&self) -> Vec<(String, f64)> {
        let mut out = vec![
            ("comfort_wk_rms_m/s2".to_string(), self.comfort),
            ("road_holding_worst".to_string(), self.road_holding()),
            ("travel_rms_max_m".to_string(), self.travel_rms_max()),
            ("travel_peak_max_m".to_string(), self.travel_peak_max()),
        ];
        let per_corner = [
            ("tyre_load", "", &self.tyre_load),
            ("travel_rms", "_m", &self.travel_rms),
            ("travel_peak", "_m", &self.travel_peak),
            ("airborne", "", &self.airborne),
            ("on_stop", "", &self.on_stop),
        ];
        for (name, unit, values) in per_corner {
            for (corner, v) in CORNERS.iter().zip(values) {
                out.push((format!("{name}_{corner}{unit}"), *v));
            }
        }
        out
    }
}

/// The fraction of `values` for which `test` holds (0 for none).
fn fraction(values: &[f64], test: impl Fn(f64) -> bool) -> f64 {
    let n = values.iter().filter(|&&v| test(v)).count();
    n as f64 / values.len().max(1) as f64
}

/// The largest of four non-negative per-corner values.
fn worst(per_corner: &[f64; 4]) -> f64 {
    per_corner.iter().fold(0.0, |m, &v| m.max(v))
}

/// One setting's result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SettingResult {
    /// Damper setting.
    pub setting: i32,
    /// The setting's low-speed damping (mean of compression and rebound), N.s/m.
    pub c_low: f64,
    /// Its metrics.
    pub metrics: Metrics,
}

/// The settings not dominated by another (no other is at least as good in comfort and in road
/// holding and better in one), in setting order.
pub fn pareto(results: &[SettingResult]) -> Vec<i32> {
    let key = |r: &SettingResult| (r.metrics.comfort, r.metrics.road_holding());
    results
        .iter()
        .filter(|r| {
            let (c, h) = key(r);
            !results.iter().any(|o| {
                let (oc, oh) = key(o);
                oc <= c && oh <= h && (oc < c || oh < h)
            })
        })
        .map(|r| r.setting)
        .collect()
}

/// What a sweep runs.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// Settings to run.
    pub settings: Vec<i32>,
    /// Communication step, s.
    pub step: f64,
    /// Simulated time per setting, s.
    pub duration: f64,
    /// Time discarded at the start (the start from rest), s.
    pub settle: f64,
    /// Worker threads.
    pub threads: usize,
    /// Tyre lift-off and travel stops ([`RunSpec::contacts`]).
    pub contacts: bool,
    /// The exchange scheme ([`RunSpec::exchange`]).
    pub exchange: crate::master::Exchange,
    /// The vehicle variant (the FMUs' own parameters where empty).
    pub vehicle: Vehicle,
}

/// Runs every setting of `sweep` on `road`, each worker with its own FMUs loaded from `fmu_dir`;
/// `progress` gets the number of steps done, from any worker.
pub fn run(
    fmu_dir: &Path,
    road: &Road,
    sweep: &Sweep,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<SettingResult>, String> {
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::new());
    let settle = (sweep.settle / sweep.step).round() as usize;
    std::thread::scope(|scope| {
        let workers: Vec<_> = (0..sweep.threads.max(1))
            .map(|_| {
                scope.spawn(|| -> Result<(), String> {
                    let fmus = Fmus::load(fmu_dir)?;
                    let map = fmus.damper_map()?;
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(&setting) = sweep.settings.get(i) else {
                            return Ok(());
                        };
                        let spec = RunSpec {
                            setting,
                            step: sweep.step,
                            duration: sweep.duration,
                            contacts: sweep.contacts,
                            exchange: sweep.exchange,
                        };
                        let series = master::run(&fmus, road, spec, &sweep.vehicle, progress)?;
                        let c_low = map
                            .curve(setting as usize)
                            .map_or(f64::NAN, |c| c.low_speed_mean());
                        let r = SettingResult {
                            setting,
                            c_low,
                            metrics: Metrics::of(&series, settle, sweep.step),
                        };
                        results.lock().map_err(|e| e.to_string())?.push(r);
                    }
                })
            })
            .collect();
        for w in workers {
            w.join().map_err(|_| "a worker panicked".to_string())??;
        }
        Ok::<(), String>(())
    })?;
    let mut all = results.into_inner().map_err(|e| e.to_string())?;
    all.sort_by_key(|r| r.setting);
    Ok(all)
}

//! The paper's experiments with the adjustable damper, repeated on the model: the body fixed (the
//! four-post rig), the road swept sinusoidally at a constant velocity amplitude of 0.1 and 0.06 m/s
//! from 5 to 50 Hz, for several settings of the damper map. Writes the transmissibility curves (as
//! Fig 3 a and b), the resonance frequency against setting (Fig 4 b) and the half-power-bandwidth
//! damping ratio against setting (Fig 5 b), and prints where the curves cross for each amplitude.
//!
//! `cargo run --release -p paper --example damper [map.csv] [output folder]`
//! (defaults: the FMU's shipped map `fmus/zener-quarter-car/resources/damper_map.csv`, `target/damper`).

use fmu_core::damper::DamperMap;
use fmu_core::model::Output;
use fmu_core::{Configuration, Input, Params, QuarterCar};
use std::error::Error;
use std::f64::consts::PI;
use std::path::PathBuf;

use paper::{line_chart, Series};

/// Settings swept, like the five of the paper's experiments.
const SETTINGS: [usize; 5] = [0, 5, 11, 16, 22];
/// Constant velocity amplitudes of the road input, m/s.
const AMPLITUDES: [f64; 2] = [0.1, 0.06];
/// Simulation step, s.
const DT: f64 = 1e-4;

/// Steady-state |X1/Y| at `f` Hz: simulate from rest until the free response has died out, then fit
/// the fundamental over whole periods by least squares.
fn transmissibility(
    map: &DamperMap,
    setting: usize,
    velocity: f64,
    f: f64,
) -> Result<f64, Box<dyn Error>> {
    let mut car = QuarterCar::with_map(Params::default(), Configuration::BodyFixed, map.clone())?;
    car.set_setting(setting)?;
    let w = 2.0 * PI * f;
    let y0 = velocity / w;
    let periods = (f * 0.5).ceil().max(4.0);
    let settle = 4.0;
    let n_settle = (settle / DT) as usize;
    let n_fit = (periods / f / DT).round() as usize;
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 0..n_settle + n_fit {
        let t = k as f64 * DT;
        let u = Input::new(y0 * (w * t).sin(), velocity * (w * t).cos());
        car.step_zoh(DT, &u)?;
        if k >= n_settle {
            // The state after the step is at t + DT.
            let (s, c) = ((w * (t + DT)).sin(), (w * (t + DT)).cos());
            let x = car.outputs(&u)[Output::HubZ.index()];
            ss += s * s;
            sc += s * c;
            cc += c * c;
            ys += x * s;
            yc += x * c;
        }
    }
    // Normal equations of x = a sin + b cos.
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    Ok(a.hypot(b) / y0)
}

/// Peak frequency (parabola through the three highest points) and the half-power damping ratio
/// `(f2 - f1) / (2 f_peak)`, with `f1`, `f2` where the curve crosses `peak / sqrt 2` (linear
/// interpolation). `None` where the curve does not fall that far on both sides inside the sweep.
fn resonance(curve: &[(f64, f64)]) -> (f64, Option<f64>) {
    let i = (1..curve.len() - 1)
        .max_by(|&a, &b| curve[a].1.total_cmp(&curve[b].1))
        .unwrap_or(1);
    let ((f0, y0), (f1, y1), (f2, y2)) = (curve[i - 1], curve[i], curve[i + 1]);
    let denom = (f0 - f1) * (f0 - f2) * (f1 - f2);
    let a = (f2 * (y1 - y0) + f1 * (y0 - y2) + f0 * (y2 - y1)) / denom;
    let b = (f2 * f2 * (y0 - y1) + f1 * f1 * (y2 - y0) + f0 * f0 * (y1 - y2)) / denom;
    let peak_f = if a < 0.0 { -b / (2.0 * a) } else { f1 };
    let half = y1 / 2f64.sqrt();
    let crossing = |j: usize| {
        let ((fa, ya), (fb, yb)) = (curve[j], curve[j + 1]);
        ((ya - half) * (yb - half) <= 0.0).then(|| fa + (half - ya) / (yb - ya) * (fb - fa))
    };
    let low = (0..i).rev().find_map(crossing);
    let high = (i..curve.len() - 1).find_map(crossing);
    let zeta = match (low, high) {
        (Some(l), Some(h)) => Some((h - l) / (2.0 * peak_f)),
        _ => None,
    };
    (peak_f, zeta)
}

/// Frequency where the softest and the hardest curve cross, between their peaks.
fn cross_over(soft: &[(f64, f64)], hard: &[(f64, f64)]) -> Option<(f64, f64)> {
    let d: Vec<f64> = soft.iter().zip(hard).map(|(s, h)| s.1 - h.1).collect();
    (0..d.len() - 1).find_map(|j| {
        (d[j] > 0.0 && d[j + 1] <= 0.0).then(|| {
            let t = d[j] / (d[j] - d[j + 1]);
            let f = soft[j].0 + t * (soft[j + 1].0 - soft[j].0);
            let y = soft[j].1 + t * (soft[j + 1].1 - soft[j].1);
            (f, y)
        })
    })
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let map_path = args
        .first()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("fmus/zener-quarter-car/resources/damper_map.csv"));
    let dir = args
        .get(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target/damper"));
    let text =
        std::fs::read_to_string(&map_path).map_err(|e| format!("{}: {e}", map_path.display()))?;
    let map = DamperMap::parse(&text, &map_path.display().to_string())?;
    std::fs::create_dir_all(&dir)?;
    let freqs: Vec<f64> = (0..=180).map(|i| 5.0 + 0.25 * i as f64).collect();

    println!(
        "Body fixed, damper map {}, settings {SETTINGS:?}",
        map_path.display()
    );
    let mut peaks: Vec<Series> = vec![];
    let mut zetas: Vec<Series> = vec![];
    for (figure, velocity) in ["fig3a", "fig3b"].iter().zip(AMPLITUDES) {
        let mut curves: Vec<Series> = vec![];
        for &s in &SETTINGS {
            let curve = freqs
                .iter()
                .map(|&f| Ok((f, transmissibility(&map, s, velocity, f)?)))
                .collect::<Result<Vec<_>, Box<dyn Error>>>()?;
            curves.push((format!("setting {s}"), curve));
        }
        line_chart(
            &dir.join(format!("{figure}_transmissibility_{velocity}ms.png")),
            &format!("Fig 3: body-fixed transmissibility, {velocity} m/s velocity amplitude"),
            ("frequency (Hz)", "|X1/Y|"),
            false,
            &curves,
        )?;
        println!("\nVelocity amplitude {velocity} m/s:");
        println!(
            "  {:>7} {:>30} {:>10} {:>20}",
            "setting", "c_low, mean comp./reb. (N.s/m)", "f_peak Hz", "zeta (half power)"
        );
        let (mut pk, mut zt) = (vec![], vec![]);
        for (&s, (_, curve)) in SETTINGS.iter().zip(&curves) {
            let (f, zeta) = resonance(curve);
            let c = map.curve(s).map_or(f64::NAN, |c| c.low_speed_mean());
            let z = zeta.map_or("outside the sweep".to_string(), |z| format!("{z:.4}"));
            println!("  {s:>7} {c:>30.0} {f:>10.3} {z:>20}");
            pk.push((s as f64, f));
            if let Some(z) = zeta {
                zt.push((s as f64, z));
            }
        }
        let last = curves.len() - 1;
        match cross_over(&curves[0].1, &curves[last].1) {
            Some((f, t)) => println!(
                "  cross-over of settings {} and {}: {f:.3} Hz, |X1/Y| = {t:.3}",
                SETTINGS[0], SETTINGS[last]
            ),
            None => println!("  no cross-over of the softest and hardest curves in 5-50 Hz"),
        }
        peaks.push((format!("{velocity} m/s"), pk));
        zetas.push((format!("{velocity} m/s"), zt));
    }
    line_chart(
        &dir.join("fig4b_resonance_frequency.png"),
        "Fig 4(b): resonance frequency against damper setting, body fixed",
        ("setting", "f_peak (Hz)"),
        false,
        &peaks,
    )?;
    line_chart(
        &dir.join("fig5b_damping_ratio.png"),
        "Fig 5(b): half-power damping ratio against damper setting, body fixed",
        ("setting", "zeta"),
        false,
        &zetas,
    )?;
    Ok(())
}

//! The ride study's measures against the standards and against independent computations: the Wk
//! weighting against ISO 2631-1's tabulated factors, the weighted RMS of a sine against its closed
//! form, the road's PSD (estimated here by Welch's method) against ISO 8608, the rear wheels' delay,
//! the independence of the tracks, and the Pareto front of a hand-made set.

use ride::comfort::{weighted_rms, wk};
use ride::road::{Road, RoadClass, Track, ISO_BAND, N0};
use ride::study::{pareto, Metrics, SettingResult};
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// ISO 2631-1:1997 Table 3, weighting Wk: one-third-octave band centre (Hz) and factor (the table
/// gives it times 1000), computed by the standard at the nominal centres.
const WK_TABLE: [(f64, f64); 23] = [
    (0.5, 418.0),
    (0.63, 459.0),
    (0.8, 477.0),
    (1.0, 482.0),
    (1.25, 484.0),
    (1.6, 494.0),
    (2.0, 531.0),
    (2.5, 631.0),
    (3.15, 804.0),
    (4.0, 967.0),
    (5.0, 1039.0),
    (6.3, 1054.0),
    (8.0, 1036.0),
    (10.0, 988.0),
    (12.5, 902.0),
    (16.0, 768.0),
    (20.0, 636.0),
    (25.0, 513.0),
    (31.5, 405.0),
    (40.0, 314.0),
    (50.0, 246.0),
    (63.0, 186.0),
    (80.0, 132.0),
];

#[test]
fn wk_matches_the_tabulated_factors() {
    for (nominal, factor) in WK_TABLE {
        let got = wk(nominal).norm() * 1000.0;
        // The table rounds to three figures, and the parameters behind it to two or three.
        assert!(
            (got - factor).abs() <= 1.0,
            "{nominal} Hz: {got:.1} vs the table's {factor}"
        );
    }
}

#[test]
fn the_weighted_rms_of_a_sine_is_its_amplitude_times_the_weighting_over_root_two() {
    let dt = 1e-3;
    for (f, a) in [(1.0, 2.0), (6.25, 0.5), (20.0, 1.0)] {
        let n = 40_000; // 40 s: a whole number of periods of each frequency
        let x: Vec<f64> = (0..n)
            .map(|k| a * (2.0 * PI * f * k as f64 * dt).sin())
            .collect();
        let want = a / 2f64.sqrt() * wk(f).norm();
        let got = weighted_rms(&x, dt);
        assert!((got - want).abs() < 1e-9 * want, "{f} Hz: {got} vs {want}");
    }
}

/// Welch's estimate of the one-sided PSD of `x` sampled every `dx`: Hann windows of `segment`
/// points overlapping by half, averaged. Returns (frequency, PSD) per bin and the segment count.
fn welch(x: &[f64], dx: f64, segment: usize) -> (Vec<(f64, f64)>, usize) {
    let window: Vec<f64> = (0..segment)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / segment as f64).cos())
        .collect();
    let power: f64 = window.iter().map(|w| w * w).sum();
    let fft = FftPlanner::new().plan_fft_forward(segment);
    let mut sum = vec![0.0; segment / 2 + 1];
    let mut count = 0;
    let mut start = 0;
    while start + segment <= x.len() {
        let mut buf: Vec<Complex64> = (0..segment)
            .map(|i| Complex64::new(x[start + i] * window[i], 0.0))
            .collect();
        fft.process(&mut buf);
        for (k, s) in sum.iter_mut().enumerate() {
            *s += buf[k].norm_sqr();
        }
        count += 1;
        start += segment / 2;
    }
    let df = 1.0 / (segment as f64 * dx);
    let bins = sum
        .iter()
        .enumerate()
        .skip(1)
        .take(segment / 2 - 1)
        .map(|(k, s)| (k as f64 * df, 2.0 * s * dx / power / count as f64))
        .collect();
    (bins, count)
}

#[test]
fn the_road_psd_is_the_iso_8608_class_within_its_statistical_tolerance() {
    for class in [RoadClass::A, RoadClass::C, RoadClass::D] {
        let dx = 0.05;
        let track = Track::generate(class, 40_000.0, dx, ISO_BAND, 7, 0);
        let segment = 4096; // 205 m: bins of 0.0049 cycles/m
        let (bins, segments) = welch(track.displacements(), dx, segment);
        // Octave bands from 0.025 to 1.6 cycles/m, clear of the band edges' half-filled bins.
        let mut log_ratios = vec![];
        let mut centre = 0.025;
        while centre <= 1.6 {
            let inside: Vec<&(f64, f64)> = bins
                .iter()
                .filter(|(n, _)| *n >= centre / 2f64.sqrt() && *n < centre * 2f64.sqrt())
                .collect();
            let mean_ratio =
                inside.iter().map(|(n, g)| g / class.psd(*n)).sum::<f64>() / inside.len() as f64;
            // Each bin of an average of `segments` half-overlapping Hann segments has a relative
            // standard deviation of about sqrt(1.06 / segments) (Welch); the band averages its
            // bins, which are correlated in pairs by the window: count half of them.
            let sigma =
                (1.06 / segments as f64).sqrt() / ((inside.len() as f64 / 2.0).max(1.0)).sqrt();
            assert!(
                (mean_ratio - 1.0).abs() < 4.0 * sigma,
                "{class:?} {centre} cycles/m: PSD / Gd = {mean_ratio:.3} (sigma {sigma:.3}, {} bins)",
                inside.len()
            );
            log_ratios.push(mean_ratio.ln());
            centre *= 2.0;
        }
        // Gd(n0) fitted with the standard's slope -2 lies inside the class.
        let fitted =
            class.gd_n0() * (log_ratios.iter().sum::<f64>() / log_ratios.len() as f64).exp();
        let (low, high) = class.gd_n0_bounds();
        assert!(
            low < fitted && fitted < high,
            "{class:?}: Gd(n0) = {fitted:e}"
        );
        assert!(
            (fitted / class.gd_n0() - 1.0).abs() < 0.05,
            "{class:?}: {fitted:e}"
        );
    }
    assert_eq!(N0, 0.1);
}

#[test]
fn the_rear_wheels_follow_the_front_ones_wheelbase_over_speed_later_and_tracks_are_independent() {
    let (speed, wheelbase) = (20.0, 2.7);
    let road = Road::generate(RoadClass::C, speed, wheelbase, 60.0, 0.005, 3);
    let delay = wheelbase / speed;
    for k in 0..500 {
        let t = delay + k as f64 * 0.013;
        let now = road.inputs(t);
        let earlier = road.inputs(t - delay);
        for (rear, front) in [(2, 0), (3, 1)] {
            assert!((now[rear].0 - earlier[front].0).abs() < 1e-12, "{t}");
            assert!((now[rear].1 - earlier[front].1).abs() < 1e-9, "{t}");
        }
    }
    // Displacements are dominated by a few long waves, so their sample correlation is coarse;
    // the vertical velocities are white (Gd ~ n^-2), with thousands of independent waves.
    let velocity = |wheel: usize| -> Vec<f64> {
        (0..60_000)
            .map(|k| road.inputs(k as f64 * 1e-3)[wheel].1)
            .collect()
    };
    let (left, right) = (velocity(0), velocity(1));
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let rho = dot(&left, &right) / (dot(&left, &left) * dot(&right, &right)).sqrt();
    assert!(rho.abs() < 0.03, "left and right correlate: {rho}");
    let left = road.tracks[0].displacements();
    // The same seed gives the same road; another seed another.
    let again = Road::generate(RoadClass::C, speed, wheelbase, 60.0, 0.005, 3);
    assert_eq!(again.tracks[0].displacements(), left);
    let other = Road::generate(RoadClass::C, speed, wheelbase, 60.0, 0.005, 4);
    assert_ne!(other.tracks[0].displacements(), left);
}

#[test]
fn the_road_velocity_is_the_derivative_of_the_displacement() {
    let road = Road::generate(RoadClass::B, 15.0, 2.7, 10.0, 0.005, 11);
    let dt = 1e-6;
    for k in 1..200 {
        let t = k as f64 * 0.037;
        let (before, after) = (road.inputs(t - dt), road.inputs(t + dt));
        let now = road.inputs(t);
        for i in 0..4 {
            let numeric = (after[i].0 - before[i].0) / (2.0 * dt);
            // Linear interpolation of displacement and slope on a 5 mm grid: agreement to the
            // grid's resolution of the short waves.
            assert!(
                (numeric - now[i].1).abs() < 0.05 * now[i].1.abs().max(0.01),
                "{t} {i}"
            );
        }
    }
}

#[test]
fn the_pareto_front_keeps_exactly_the_undominated_settings() {
    let at = |setting, comfort, holding| SettingResult {
        setting,
        c_low: 0.0,
        metrics: Metrics {
            comfort,
            tyre_load: [holding, 0.0, 0.0, 0.0],
            travel_rms: [0.0; 4],
            travel_peak: [0.0; 4],
            airborne: [0.0; 4],
            on_stop: [0.0; 4],
        },
    };
    let results = [
        at(0, 1.0, 5.0),
        at(1, 2.0, 4.0),
        at(2, 2.5, 4.5), // dominated by 1
        at(3, 3.0, 1.0),
        at(4, 3.0, 1.0), // ties with 3: neither dominates
        at(5, 4.0, 1.0), // dominated by 3
    ];
    assert_eq!(pareto(&results), vec![0, 1, 3, 4]);
}

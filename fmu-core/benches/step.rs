//! One exact step of the body-free model (5 states), through the cached discretization; one 1 ms
//! communication step with the nonlinear damper map on a random road; and the same with tyre
//! lift-off and travel stops, with the map and with the linear damper.
#![allow(missing_docs)] // criterion_group! generates undocumented public functions.

use criterion::{criterion_group, criterion_main, Criterion};
use fmu_core::damper::{DamperMap, HEADER};
use fmu_core::{Configuration, Contacts, Input, Params, QuarterCar, Stop};
use std::hint::black_box;

fn exact_step(c: &mut Criterion) {
    let mut car =
        QuarterCar::new(Params::default(), Configuration::BodyFree).expect("Table 1 is valid");
    let road = Input::new(0.01, 0.0);
    c.bench_function("exact_step_body_free_1ms", |b| {
        b.iter(|| {
            car.step_zoh(black_box(1e-3), black_box(&road))
                .expect("valid step");
            black_box(car.state()[0])
        })
    });
    // Keep the response bounded over the benchmark's millions of steps: the model is damped.
    assert!(car.state().iter().all(|v| v.is_finite()));
}

/// The shipped map's formula (fmus/zener-quarter-car/resources/damper_map.csv), written out here so
/// that fmu-core does not read another crate's files.
fn illustrative_map() -> DamperMap {
    let mut text = format!("{HEADER}\n");
    for s in 0..23 {
        let c = 400.0 * 20f64.powf(s as f64 / 22.0);
        text += &format!(
            "{s},{c},0.10,{},{},0.12,{}\n",
            0.35 * c,
            1.5 * c,
            0.35 * 1.5 * c
        );
    }
    DamperMap::parse(&text, "bench").expect("a valid map")
}

/// A random road: a sum of 200 cosines with a 1/n^2 displacement spectrum (ISO 8608 class C level)
/// at 20 m/s, sampled every 1 ms; deterministic phases from a small linear congruential generator.
fn random_road(samples: usize) -> Vec<f64> {
    let mut state = 8608u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let waves: Vec<(f64, f64, f64)> = (0..200)
        .map(|i| {
            let n = 0.011 * (2.83f64 / 0.011).powf(i as f64 / 199.0);
            let dn = n * (2.83f64 / 0.011).ln() / 199.0;
            let amplitude = (2.0 * 256e-6 * (n / 0.1).powi(-2) * dn).sqrt();
            (
                amplitude,
                2.0 * std::f64::consts::PI * n * 20.0,
                2.0 * std::f64::consts::PI * next(),
            )
        })
        .collect();
    (0..samples)
        .map(|k| {
            let t = k as f64 * 1e-3;
            waves.iter().map(|(a, w, p)| a * (w * t + p).cos()).sum()
        })
        .collect()
}

fn mapped_step(c: &mut Criterion) {
    let road = random_road(20_000);
    for setting in [0usize, 11, 22] {
        let mut car = QuarterCar::with_map(
            Params::default(),
            Configuration::BodyFree,
            illustrative_map(),
        )
        .expect("valid");
        car.set_setting(setting).expect("a valid setting");
        let mut k = 0;
        c.bench_function(
            &format!("map_step_random_road_1ms_setting_{setting}"),
            |b| {
                b.iter(|| {
                    let u = Input::new(road[k % road.len()], 0.0);
                    car.step_zoh(black_box(1e-3), &u).expect("valid step");
                    k += 1;
                    black_box(car.state()[0])
                })
            },
        );
    }
}

/// Lift-off and stops within reach of the random road at the softest setting: a light quarter car
/// (a static tyre load of 1500 N) and stops 15 mm away, so that every law switches often.
fn reachable_contacts() -> Contacts {
    let stop = Stop {
        clearance: 0.015,
        stiffness: 3e5,
    };
    Contacts {
        can_lift: true,
        static_load: 1500.0,
        bump: stop,
        rebound: stop,
    }
}

fn contact_step(c: &mut Criterion) {
    let road = random_road(20_000);
    for (name, map, setting) in [
        ("map_setting_0", true, 0usize),
        ("map_setting_11", true, 11),
        ("linear", false, 0),
    ] {
        let mut car = QuarterCar::with_contacts(
            Params::default(),
            Configuration::BodyFree,
            map.then(illustrative_map),
            reachable_contacts(),
        )
        .expect("valid");
        if map {
            car.set_setting(setting).expect("a valid setting");
        }
        // What is measured switches every law: over the road, the wheel leaves it and the stops
        // engage (counted on a copy, outside the timing).
        let (mut probe, mut airborne, mut stops) = (car.clone(), 0usize, 0usize);
        for &z in &road {
            let u = Input::new(z, 0.0);
            probe.step_zoh(1e-3, &u).expect("valid step");
            airborne += usize::from(!probe.in_contact(&u));
            stops += usize::from(probe.stop_side(&u) != fmu_core::StopSide::Free);
        }
        assert!(
            airborne > road.len() / 100 && stops > road.len() / 100,
            "{name}: airborne {airborne}, on a stop {stops} of {} steps",
            road.len()
        );
        let mut k = 0;
        c.bench_function(&format!("contact_step_random_road_1ms_{name}"), |b| {
            b.iter(|| {
                let u = Input::new(road[k % road.len()], 0.0);
                car.step_zoh(black_box(1e-3), &u).expect("valid step");
                k += 1;
                black_box(car.state()[0])
            })
        });
    }
}

criterion_group!(benches, exact_step, mapped_step, contact_step);
criterion_main!(benches);

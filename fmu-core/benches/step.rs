//! One exact step of the body-free model (5 states), through the cached discretization.
#![allow(missing_docs)] // criterion_group! generates undocumented public functions.

use criterion::{criterion_group, criterion_main, Criterion};
use fmu_core::{Configuration, Input, Params, QuarterCar};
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

criterion_group!(benches, exact_step);
criterion_main!(benches);

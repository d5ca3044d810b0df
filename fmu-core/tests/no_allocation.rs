//! A step, once the discretization is cached, allocates nothing. Counted by allocation-counter's
//! global allocator, which counts on the measuring thread only: the test harness's own threads
//! allocate while a test runs, and a process-wide count saw them one run in four.

use allocation_counter::measure;
use fmu_core::damper::{Curve, DamperMap};
use fmu_core::{Configuration, Input, Params, QuarterCar};

#[test]
fn stepping_does_not_allocate() {
    let mut car = QuarterCar::new(Params::default(), Configuration::BodyFree).unwrap();
    let road = Input::new(0.01, 0.0);
    car.step_zoh(1e-3, &road).unwrap();
    car.step(1e-3, &road, &Input::new(0.1, 0.0)).unwrap();
    let linear = measure(|| {
        for _ in 0..10_000 {
            car.step_zoh(1e-3, &road).unwrap();
            car.step(1e-3, &road, &Input::new(0.1, 0.0)).unwrap();
            std::hint::black_box(car.outputs(&road));
        }
    });
    assert_eq!(linear.count_total, 0, "linear damper: {linear:?}");
}

#[test]
fn stepping_with_the_damper_map_does_not_allocate() {
    let map = DamperMap::uniform(Curve {
        c_comp_low: 2000.0,
        v_comp_knee: 0.05,
        c_comp_high: 700.0,
        c_reb_low: 3000.0,
        v_reb_knee: 0.05,
        c_reb_high: 1000.0,
    });
    let mut mapped = QuarterCar::with_map(Params::default(), Configuration::BodyFree, map).unwrap();
    // The first step caches the setting's exponentials.
    mapped.step_zoh(1e-3, &Input::new(0.01, 0.0)).unwrap();
    let counted = measure(|| {
        for k in 0..2_000 {
            let u = Input::new(0.02 * (k as f64 * 0.05).sin(), 0.0);
            mapped.step_zoh(1e-3, &u).unwrap();
            std::hint::black_box(mapped.outputs(&u));
        }
    });
    assert_eq!(counted.count_total, 0, "damper map: {counted:?}");
}

#[test]
fn the_counter_sees_allocations_on_this_thread_only() {
    let here = measure(|| {
        std::hint::black_box(vec![1u8; 16]);
    });
    assert_eq!(here.count_total, 1);
    // Another thread's allocations, made while this one measures, are not counted (a barrier,
    // made beforehand, waits without allocating).
    let barrier = std::sync::Arc::new(std::sync::Barrier::new(2));
    let other = std::thread::spawn({
        let barrier = barrier.clone();
        move || {
            barrier.wait();
            for _ in 0..100 {
                std::hint::black_box(vec![0u8; 64]);
            }
            barrier.wait();
        }
    });
    let elsewhere = measure(|| {
        barrier.wait();
        barrier.wait();
    });
    other.join().unwrap();
    assert_eq!(elsewhere.count_total, 0, "{elsewhere:?}");
}

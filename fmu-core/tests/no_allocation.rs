//! A step, once the discretization is cached, allocates nothing: counted by a global allocator.

use fmu_core::{Configuration, Input, Params, QuarterCar};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded unchanged to the system allocator; only a counter is added.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: the caller's contract for `alloc` is passed through.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System.alloc` above with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn stepping_does_not_allocate() {
    let mut car = QuarterCar::new(Params::default(), Configuration::BodyFree).unwrap();
    let road = Input::new(0.01, 0.0);
    car.step_zoh(1e-3, &road).unwrap();
    car.step(1e-3, &road, &Input::new(0.1, 0.0)).unwrap();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..10_000 {
        car.step_zoh(1e-3, &road).unwrap();
        car.step(1e-3, &road, &Input::new(0.1, 0.0)).unwrap();
        std::hint::black_box(car.outputs(&road));
    }
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), before);
    // With the damper map, once the setting's exponentials are cached.
    let map = fmu_core::damper::DamperMap::uniform(fmu_core::damper::Curve {
        c_comp_low: 2000.0,
        v_comp_knee: 0.05,
        c_comp_high: 700.0,
        c_reb_low: 3000.0,
        v_reb_knee: 0.05,
        c_reb_high: 1000.0,
    });
    let mut mapped = QuarterCar::with_map(Params::default(), Configuration::BodyFree, map).unwrap();
    mapped.step_zoh(1e-3, &road).unwrap();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for k in 0..2_000 {
        let u = fmu_core::Input::new(0.02 * (k as f64 * 0.05).sin(), 0.0);
        mapped.step_zoh(1e-3, &u).unwrap();
        std::hint::black_box(mapped.outputs(&u));
    }
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), before);
    // The counter does see allocations.
    let v = vec![1u8; 16];
    std::hint::black_box(&v);
    assert!(ALLOCATIONS.load(Ordering::Relaxed) > before);
}

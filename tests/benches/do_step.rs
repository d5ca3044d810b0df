//! fmi2DoStep of the packaged ZenerQuarterCar.fmu through the C ABI, in process (libloading), body
//! free, 1 ms steps; and the three calls fmpy makes per communication step (fmi2SetReal of road.z,
//! fmi2DoStep, fmi2GetReal of hub.z and body.z), used by scripts/bench_fmpy.py.
#![allow(missing_docs)] // criterion_group! generates undocumented public functions.

use criterion::{criterion_group, criterion_main, Criterion};
use fmu_host_tests::{Fmu, OK};
use std::hint::black_box;

fn do_step(c: &mut Criterion) {
    let fmu = Fmu::packaged("ZenerQuarterCar");
    let inst = fmu.instantiate("bench", false);
    inst.initialize();
    assert_eq!(inst.set_real(&[("road.z", 0.01)]), OK);
    let (api, comp) = (&fmu.api, inst.c);
    let h = 1e-3;
    let mut t = 0.0;
    c.bench_function("fmi2DoStep_body_free_1ms", |b| {
        b.iter(|| {
            // SAFETY: a live, initialized instance.
            let s = unsafe { (api.fmi2DoStep)(comp, black_box(t), h, 1) };
            t += h;
            black_box(s)
        })
    });
    let road = [fmu.vr("road.z")];
    let outs = [fmu.vr("hub.z"), fmu.vr("body.z")];
    let mut values = [0.0f64; 2];
    c.bench_function("host_step_set1_do_get2", |b| {
        b.iter(|| {
            // SAFETY: a live, initialized instance; arrays of the lengths given.
            unsafe {
                (api.fmi2SetReal)(comp, road.as_ptr(), 1, [0.01].as_ptr());
                (api.fmi2DoStep)(comp, t, h, 1);
                (api.fmi2GetReal)(comp, outs.as_ptr(), 2, values.as_mut_ptr());
            }
            t += h;
            black_box(values[0])
        })
    });
    // Every step above was accepted: the time advanced with the FMU's.
    let mut fmu_time = 0.0;
    // SAFETY: a live instance and a valid out pointer.
    assert_eq!(
        unsafe { (api.fmi2GetRealStatus)(comp, 2, &mut fmu_time) },
        OK
    );
    assert!(
        (fmu_time - t).abs() <= 1e-9 * t.max(1.0),
        "{fmu_time} vs {t}"
    );
}

criterion_group!(benches, do_step);
criterion_main!(benches);

//! fmi2DoStep of the packaged ZenerQuarterCar.fmu through the C ABI, in process (libloading), body
//! free, 1 ms steps; and the three calls fmpy makes per communication step (fmi2SetReal of road.z,
//! fmi2DoStep, fmi2GetReal of hub.z and body.z), used by scripts/bench_fmpy.py; and, in the same
//! run, the yardstick of the first: fmi2DoStep of a C FMU binary of the Modelica Reference FMUs'
//! kind (tests/c/euler_vdp.c: van der Pol, forward Euler at a fixed 10 ms step, every call
//! checked against the instance's state), 1 ms steps; and the quarter car's physics alone
//! (fmu-core's `QuarterCar::step_zoh`, the same model, road and step), so that the FMI layers above
//! it are measured in the same run as the yardstick's.
#![allow(missing_docs)] // criterion_group! generates undocumented public functions.

use criterion::{criterion_group, criterion_main, Criterion};
use fmu_host_tests::{c_logger, CallbackFunctions, Component, Fmu, OK};
use std::ffi::{c_char, c_int};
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

fn physics_alone(c: &mut Criterion) {
    let mut car = fmu_core::QuarterCar::new(
        fmu_core::Params::default(),
        fmu_core::Configuration::BodyFree,
    )
    .expect("Table 1 is valid");
    let road = fmu_core::Input::new(0.01, 0.0);
    c.bench_function("zener_physics_step_body_free_1ms", |b| {
        b.iter(|| {
            car.step_zoh(black_box(1e-3), black_box(&road))
                .expect("valid step");
            black_box(car.state()[0])
        })
    });
    assert!(car.state().iter().all(|v| v.is_finite()));
}

type Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const CallbackFunctions,
    c_int,
    c_int,
) -> Component;
type Setup = unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int;
type Call = unsafe extern "C" fn(Component) -> c_int;
type DoStep = unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int;
type GetReal = unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> c_int;
type Free = unsafe extern "C" fn(Component);

fn c_euler_vanderpol(c: &mut Criterion) {
    // SAFETY: the C FMU binary tests/build.rs compiled; its constructors do nothing.
    let lib = unsafe { libloading::Library::new(env!("C_EULER_VDP")) }.expect("the C FMU loads");
    // SAFETY: the C file defines these functions with the FMI 2.0 signatures of the types above.
    let (instantiate, setup, enter, exit, do_step, get_real, free) = unsafe {
        (
            *lib.get::<Instantiate>(b"fmi2Instantiate\0").unwrap(),
            *lib.get::<Setup>(b"fmi2SetupExperiment\0").unwrap(),
            *lib.get::<Call>(b"fmi2EnterInitializationMode\0").unwrap(),
            *lib.get::<Call>(b"fmi2ExitInitializationMode\0").unwrap(),
            *lib.get::<DoStep>(b"fmi2DoStep\0").unwrap(),
            *lib.get::<GetReal>(b"fmi2GetReal\0").unwrap(),
            *lib.get::<Free>(b"fmi2FreeInstance\0").unwrap(),
        )
    };
    let callbacks = CallbackFunctions {
        logger: c_logger(),
        allocate_memory: std::ptr::null(),
        free_memory: std::ptr::null(),
        step_finished: std::ptr::null(),
        component_environment: std::ptr::null_mut(),
    };
    // SAFETY: valid strings and callbacks that outlive the instance; the calls in their order.
    let comp = unsafe {
        let comp = instantiate(
            c"bench".as_ptr(),
            1,
            c"".as_ptr(),
            c"".as_ptr(),
            &callbacks,
            0,
            0,
        );
        assert!(!comp.is_null());
        assert_eq!(setup(comp, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(enter(comp), OK);
        assert_eq!(exit(comp), OK);
        comp
    };
    let h = 1e-3;
    let mut t = 0.0;
    c.bench_function("c_euler_vanderpol_fmi2DoStep_1ms", |b| {
        b.iter(|| {
            // SAFETY: a live, initialized instance.
            let s = unsafe { do_step(comp, black_box(t), h, 1) };
            t += h;
            black_box(s)
        })
    });
    // Every step was accepted and the oscillator stayed near its limit cycle (|x0| <= about 2.1
    // for mu = 1 at this Euler step; `cargo test --benches` runs the closure once, criterion
    // millions of times).
    let mut x0 = f64::NAN;
    // SAFETY: a live instance; one value reference, one value.
    unsafe {
        assert_eq!(do_step(comp, t, h, 1), OK);
        assert_eq!(get_real(comp, [1u32].as_ptr(), 1, &mut x0), OK);
        free(comp);
    }
    assert!(x0.abs() <= 2.2 && t > 0.0, "x0 {x0} at t {t}");
}

criterion_group!(benches, do_step, physics_alone, c_euler_vanderpol);
criterion_main!(benches);

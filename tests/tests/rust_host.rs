//! The packaged ZenerQuarterCar.fmu and ExactOscillator.fmu driven through the C ABI by the Rust
//! host: the lifecycle, and every host mistake of issue 3 answered by fmi2Error and a log line with
//! the process alive.

use fmu_host_tests::{c_logger, CallbackFunctions, Fmu, Instance, LogStore, Status, ERROR, OK};
use std::ffi::{c_int, CStr};
use std::sync::OnceLock;

fn zqc() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| Fmu::packaged("ZenerQuarterCar"))
}

fn oscillator() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| Fmu::packaged("ExactOscillator"))
}

/// Asserts an fmi2Error whose last log line contains every fragment.
fn refused(inst: &Instance<'_>, status: c_int, fragments: &[&str]) {
    assert_eq!(status, ERROR, "expected fmi2Error; log: {:?}", inst.log());
    let line = inst.log().last().cloned().expect("a log line");
    assert_eq!(line.status, Status::Error);
    assert_eq!(line.category, "logStatusError");
    for f in fragments {
        assert!(line.message.contains(f), "'{f}' not in '{}'", line.message);
    }
}

#[test]
fn lifecycle_and_step_response() {
    let fmu = zqc();
    let inst = fmu.instantiate("life", false);
    inst.initialize();
    assert_eq!(inst.set_real(&[("road.z", 0.01)]), OK);
    let h = 1e-3;
    for k in 0..2000 {
        assert_eq!(inst.do_step(k as f64 * h, h), OK);
    }
    let z = inst.get_real(&["hub.z", "body.z", "mount.z"]);
    for v in z {
        assert!((v - 0.01).abs() < 1e-5, "settled near the road step: {v}");
    }
    assert_eq!(inst.terminate(), OK);
    assert!(
        inst.log().is_empty(),
        "a clean run logs nothing: {:?}",
        inst.log()
    );
}

#[test]
fn versions_and_platform() {
    let api = &zqc().api;
    // SAFETY: both return static strings.
    unsafe {
        assert_eq!(CStr::from_ptr((api.fmi2GetVersion)()).to_str(), Ok("2.0"));
        assert_eq!(
            CStr::from_ptr((api.fmi2GetTypesPlatform)()).to_str(),
            Ok("default")
        );
    }
}

#[test]
fn instantiate_refuses_a_wrong_guid_or_type_or_callbacks() {
    let fmu = zqc();
    let log = fmu
        .try_instantiate("g", "{00000000-0000-8000-8000-000000000000}", 1, false)
        .err()
        .unwrap();
    assert!(
        log[0].message.contains("does not match this FMU's GUID"),
        "{log:?}"
    );
    let guid = std::ffi::CString::new(fmu.description.guid.clone()).unwrap();
    let uri = std::ffi::CString::new(fmu.resource_uri()).unwrap();
    let store = LogStore::new(None);
    let callbacks = CallbackFunctions {
        logger: c_logger(),
        allocate_memory: std::ptr::null(),
        free_memory: std::ptr::null(),
        step_finished: std::ptr::null(),
        component_environment: store.environment(),
    };
    // SAFETY: valid strings and callbacks whose log outlives the (refused) instance.
    let c = unsafe {
        (fmu.api.fmi2Instantiate)(
            c"t".as_ptr(),
            7,
            guid.as_ptr(),
            uri.as_ptr(),
            &callbacks,
            0,
            0,
        )
    };
    assert!(c.is_null());
    let log = store.all();
    assert!(
        log[0]
            .message
            .contains("fmuType 7 is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"),
        "{log:?}"
    );
    // SAFETY: NULL callbacks are an allowed mistake to make; the FMU must refuse them.
    let c = unsafe {
        (fmu.api.fmi2Instantiate)(
            c"n".as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null());
}

#[test]
fn calls_in_the_wrong_state_are_refused_and_change_nothing() {
    let fmu = zqc();
    let inst = fmu.instantiate("state", false);
    refused(
        &inst,
        inst.do_step(0.0, 1e-3),
        &["fmi2DoStep", "not allowed in state Instantiated"],
    );
    refused(
        &inst,
        inst.exit_init(),
        &["fmi2ExitInitializationMode", "Instantiated"],
    );
    refused(&inst, inst.terminate(), &["fmi2Terminate", "Instantiated"]);
    let (s, _) = inst.try_get_real(&["hub.z"]);
    refused(&inst, s, &["fmi2GetReal", "Instantiated"]);
    assert_eq!(inst.setup(0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    refused(
        &inst,
        inst.enter_init(),
        &["fmi2EnterInitializationMode", "InitializationMode"],
    );
    refused(
        &inst,
        inst.setup(0.0, None),
        &["fmi2SetupExperiment", "InitializationMode"],
    );
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(
        inst.do_step(0.0, 1e-3),
        OK,
        "the refusals left the instance usable"
    );
    assert_eq!(inst.terminate(), OK);
    refused(
        &inst,
        inst.do_step(1e-3, 1e-3),
        &["fmi2DoStep", "Terminated"],
    );
    assert_eq!(inst.reset(), OK);
    inst.initialize();
}

#[test]
fn null_component_and_null_arrays() {
    let fmu = zqc();
    let api = &fmu.api;
    let mut v = [0.0f64; 2];
    // SAFETY: each call passes NULL where the FMU must check for it.
    unsafe {
        assert_eq!((api.fmi2DoStep)(std::ptr::null_mut(), 0.0, 1e-3, 1), ERROR);
        assert_eq!(
            (api.fmi2GetReal)(std::ptr::null_mut(), [0].as_ptr(), 1, v.as_mut_ptr()),
            ERROR
        );
        (api.fmi2FreeInstance)(std::ptr::null_mut());
    }
    let inst = fmu.instantiate("null", false);
    inst.initialize();
    // SAFETY: NULL arrays with n > 0 must be refused; with n = 0 they are fine.
    unsafe {
        let s = (api.fmi2GetReal)(inst.c, std::ptr::null(), 2, v.as_mut_ptr());
        refused(&inst, s, &["fmi2GetReal", "vr is NULL with 2 elements"]);
        let s = (api.fmi2GetReal)(inst.c, [0, 1].as_ptr(), 2, std::ptr::null_mut());
        refused(&inst, s, &["value is NULL"]);
        let s = (api.fmi2SetReal)(inst.c, [0].as_ptr(), 1, std::ptr::null());
        refused(&inst, s, &["fmi2SetReal", "value is NULL"]);
        assert_eq!(
            (api.fmi2GetReal)(inst.c, std::ptr::null(), 0, std::ptr::null_mut()),
            OK
        );
        let s = (api.fmi2GetFMUstate)(inst.c, std::ptr::null_mut());
        refused(&inst, s, &["FMUstate is NULL"]);
    }
}

#[test]
fn unknown_and_wrongly_typed_value_references() {
    let fmu = zqc();
    let inst = fmu.instantiate("vr", false);
    inst.initialize();
    let mut v = [0.0f64];
    let mut i = [0 as c_int];
    // SAFETY: valid arrays of length 1.
    unsafe {
        let s = (fmu.api.fmi2GetReal)(inst.c, [9999].as_ptr(), 1, v.as_mut_ptr());
        refused(&inst, s, &["unknown Real value reference 9999"]);
        // ZenerQuarterCar has six Booleans (body_fixed, damper.use_map, tyre.can_lift and the three
        // contact outputs) and one Integer.
        let s = (fmu.api.fmi2GetInteger)(inst.c, [1].as_ptr(), 1, i.as_mut_ptr());
        let why = [
            "value reference 1 is not a Integer variable",
            "Real 1 is 'm_s'",
            "Boolean 1 is 'damper.use_map'",
        ];
        refused(&inst, s, &why);
        let s = (fmu.api.fmi2GetBoolean)(inst.c, [6].as_ptr(), 1, i.as_mut_ptr());
        refused(&inst, s, &["is not a Boolean variable", "Real 6 is 'c_tm'"]);
    }
}

#[test]
fn what_may_be_set_when() {
    let fmu = zqc();
    let inst = fmu.instantiate("set", false);
    refused(
        &inst,
        inst.set_real(&[("hub.a", 1.0)]),
        &["'hub.a'", "Output", "may not be set"],
    );
    refused(
        &inst,
        inst.set_real(&[("analysis.f_hub", 1.0)]),
        &["'analysis.f_hub'", "CalculatedParameter"],
    );
    assert_eq!(inst.set_real(&[("k_s", 25e3), ("c_s", 2500.0)]), OK);
    inst.initialize();
    refused(
        &inst,
        inst.set_real(&[("k_s", 30e3)]),
        &[
            "'k_s'",
            "Fixed",
            "StepComplete",
            "only inputs and tunable parameters",
        ],
    );
    refused(
        &inst,
        inst.set_boolean(&[("body_fixed", true)]),
        &["'body_fixed'"],
    );
    assert_eq!(inst.real("k_s"), 25e3, "the refused value changed nothing");
    let f_before = inst.real("analysis.f_hub");
    assert_eq!(inst.set_real(&[("c_s", 6000.0)]), OK, "c_s is tunable");
    let f_after = inst.real("analysis.f_hub");
    assert!(
        f_after > f_before,
        "a harder damper raises the hub frequency: {f_before} -> {f_after}"
    );
    assert_eq!(inst.set_real(&[("road.z", 0.02), ("road.v", 0.1)]), OK);
}

#[test]
fn invalid_values_name_the_value_and_the_rule() {
    let fmu = zqc();
    let inst = fmu.instantiate("values", false);
    refused(
        &inst,
        inst.set_real(&[("k_s", -1.0)]),
        &["'k_s' = -1 is outside its range (0, inf)"],
    );
    refused(
        &inst,
        inst.set_real(&[("k_s", 0.0)]),
        &["'k_s' = 0 is outside its range (0, inf)"],
    );
    refused(
        &inst,
        inst.set_real(&[("m_u", 0.0)]),
        &["'m_u' = 0 is outside its range (0, inf)"],
    );
    refused(
        &inst,
        inst.set_real(&[("c_t", -540.0)]),
        &["'c_t' = -540 is outside its range"],
    );
    refused(
        &inst,
        inst.set_real(&[("road.z", f64::NAN)]),
        &["'road.z' = NaN is invalid: must be finite"],
    );
    refused(
        &inst,
        inst.set_real(&[("road.v", f64::INFINITY)]),
        &["'road.v' = inf"],
    );
    // All or nothing: the valid first value of a refused call is not kept.
    refused(
        &inst,
        inst.set_real(&[("k_s", 20e3), ("k_t", -1.0)]),
        &["k_t"],
    );
    assert_eq!(inst.setup(0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.real("k_s"), 30e3);
    // The rule between c_s and c_tm is checked when initialization ends.
    assert_eq!(inst.set_real(&[("c_s", 0.0)]), OK);
    refused(
        &inst,
        inst.exit_init(),
        &[
            "fmi2ExitInitializationMode",
            "c_s + c_tm = 0 is invalid",
            "massless",
            "the instance is in state Error",
        ],
    );
    // A model that cannot start leaves the instance in Error, from which fmi2Reset starts again.
    refused(
        &inst,
        inst.do_step(0.0, 1e-3),
        &["not allowed in state Error"],
    );
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.set_real(&[("c_s", 0.0), ("c_tm", 540.0)]), OK);
    inst.initialize();
}

#[test]
fn do_step_checks_its_arguments_and_a_refusal_changes_nothing() {
    let fmu = zqc();
    let inst = fmu.instantiate("step", false);
    inst.initialize();
    assert_eq!(inst.set_real(&[("road.z", 0.01)]), OK);
    refused(
        &inst,
        inst.do_step(0.0, 0.0),
        &["communicationStepSize 0 must be finite and > 0"],
    );
    refused(
        &inst,
        inst.do_step(0.0, -1e-3),
        &["communicationStepSize -0.001"],
    );
    refused(&inst, inst.do_step(0.0, f64::NAN), &["NaN"]);
    refused(
        &inst,
        inst.do_step(0.5, 1e-3),
        &["currentCommunicationPoint 0.5 does not match the FMU's time 0"],
    );
    let reference = fmu.instantiate("reference", false);
    reference.initialize();
    assert_eq!(reference.set_real(&[("road.z", 0.01)]), OK);
    for k in 0..10 {
        assert_eq!(inst.do_step(k as f64 * 1e-3, 1e-3), OK);
        assert_eq!(reference.do_step(k as f64 * 1e-3, 1e-3), OK);
    }
    assert_eq!(
        inst.get_real(&["hub.z", "body.z"]),
        reference.get_real(&["hub.z", "body.z"])
    );
    // Within the relative tolerance of 1e-9 the communication point is accepted.
    assert_eq!(inst.do_step(0.01 * (1.0 + 1e-12), 1e-3), OK);
    let mut t = 0.0;
    // SAFETY: a live component and a valid out pointer.
    assert_eq!(
        unsafe { (fmu.api.fmi2GetRealStatus)(inst.c, 2, &mut t) },
        OK
    );
    assert!((t - 0.011).abs() < 1e-12, "{t}");
    // With a stop time, a step past it is refused.
    let bounded = fmu.instantiate("bounded", false);
    assert_eq!(bounded.setup(0.0, Some(1e-3)), OK);
    assert_eq!(bounded.enter_init(), OK);
    assert_eq!(bounded.exit_init(), OK);
    refused(&bounded, bounded.do_step(0.0, 2e-3), &["stopTime 0.001"]);
    assert_eq!(bounded.do_step(0.0, 1e-3), OK);
}

#[test]
fn unsupported_functions_say_so() {
    let fmu = zqc();
    let inst = fmu.instantiate("unsupported", false);
    inst.initialize();
    let mut s = 0 as c_int;
    // SAFETY: valid pointers; the FMU refuses each call.
    unsafe {
        let st = (fmu.api.fmi2CancelStep)(inst.c);
        refused(&inst, st, &["fmi2CancelStep"]);
        let st = (fmu.api.fmi2GetStatus)(inst.c, 0, &mut s);
        refused(&inst, st, &["fmi2GetStatus", "never returns fmi2Pending"]);
        let st = (fmu.api.fmi2GetBooleanStatus)(inst.c, 3, &mut s);
        assert_eq!((st, s), (OK, 0), "fmi2Terminated is false");
    }
}

#[test]
fn logging_follows_set_debug_logging_but_errors_always_appear() {
    let fmu = zqc();
    let inst = fmu.instantiate("logging", false);
    inst.initialize();
    assert!(inst.log().is_empty());
    assert_eq!(inst.set_debug_logging(true, &["logCalls"]), OK);
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
    let calls: Vec<_> = inst
        .log()
        .into_iter()
        .filter(|l| l.category == "logCalls")
        .collect();
    assert!(
        calls.iter().any(|l| l
            .message
            .starts_with("fmi2DoStep(currentCommunicationPoint=0")),
        "{calls:?}"
    );
    refused(
        &inst,
        inst.set_debug_logging(true, &["logNothing"]),
        &["unknown log category 'logNothing'"],
    );
    assert_eq!(inst.set_debug_logging(false, &[]), OK);
    inst.clear_log();
    assert_eq!(inst.do_step(1e-3, 1e-3), OK);
    assert!(
        inst.log().is_empty(),
        "calls are not logged with debug logging off"
    );
    refused(&inst, inst.do_step(5.0, 1e-3), &["fmi2DoStep"]);
    // A message with printf directives in it reaches the host verbatim.
    refused(
        &inst,
        inst.set_debug_logging(true, &["%s%n%d"]),
        &["'%s%n%d'"],
    );
}

#[test]
fn fmu_state_round_trips_and_bad_bytes_are_refused() {
    let fmu = zqc();
    let inst = fmu.instantiate("state", false);
    inst.initialize();
    assert_eq!(inst.set_real(&[("road.z", 0.01)]), OK);
    let h = 1e-3;
    let run = |from: usize, to: usize| -> Vec<f64> {
        for k in from..to {
            assert_eq!(inst.do_step(k as f64 * h, h), OK);
        }
        inst.get_real(&["hub.z", "hub.v", "mount.z", "body.z", "body.v"])
    };
    run(0, 100);
    let saved = inst.get_state();
    let bytes = inst.serialize(saved);
    let straight = run(100, 300);
    assert_eq!(inst.set_state(saved), OK);
    assert_eq!(
        run(100, 300),
        straight,
        "set FMU state: bit-identical continuation"
    );
    let (s, restored) = inst.deserialize(&bytes);
    assert_eq!(s, OK);
    assert_eq!(inst.set_state(restored), OK);
    assert_eq!(
        run(100, 300),
        straight,
        "deserialized: bit-identical continuation"
    );
    // Into a fresh instance, which takes the time and the lifecycle state from the bytes.
    let other = fmu.instantiate("other", false);
    let (s, st) = other.deserialize(&bytes);
    assert_eq!(s, OK);
    assert_eq!(other.set_state(st), OK);
    for k in 100..300 {
        assert_eq!(other.do_step(k as f64 * h, h), OK);
    }
    assert_eq!(
        other.get_real(&["hub.z", "hub.v", "mount.z", "body.z", "body.v"]),
        straight
    );

    let mut truncated = bytes.clone();
    truncated.truncate(bytes.len() - 3);
    refused(
        &inst,
        inst.deserialize(&truncated).0,
        &["serialized state refused", "payload length"],
    );
    let mut corrupted = bytes.clone();
    let last = corrupted.len() - 9;
    corrupted[last] ^= 1;
    refused(&inst, inst.deserialize(&corrupted).0, &["checksum"]);
    let mut version = bytes.clone();
    version[8] = 99;
    refused(&inst, inst.deserialize(&version).0, &["format version 99"]);
    refused(
        &inst,
        inst.deserialize(b"not a state at all").0,
        &["format tag"],
    );
    refused(&inst, inst.deserialize(&[]).0, &["truncated"]);
    // A state of another FMU.
    let osc = oscillator().instantiate("osc", false);
    osc.initialize();
    let foreign = osc.serialize(osc.get_state());
    refused(
        &inst,
        inst.deserialize(&foreign).0,
        &["belongs to the FMU with GUID"],
    );
    // Pointers that are not live states of this instance.
    let bogus = 0x1234usize as *mut std::ffi::c_void;
    refused(
        &inst,
        inst.set_state(bogus),
        &["is not a live state of this instance"],
    );
    refused(
        &inst,
        inst.set_state(osc.get_state()),
        &["is not a live state"],
    );
    let mut s = saved;
    // SAFETY: a live component and a valid pointer to a state pointer.
    unsafe {
        assert_eq!((fmu.api.fmi2FreeFMUstate)(inst.c, &mut s), OK);
        assert!(s.is_null());
        let mut again = saved;
        refused(
            &inst,
            (fmu.api.fmi2FreeFMUstate)(inst.c, &mut again),
            &["not a live state"],
        );
    }
}

#[test]
fn reset_restores_start_values() {
    let fmu = zqc();
    let inst = fmu.instantiate("reset", false);
    assert_eq!(inst.set_real(&[("k_s", 12e3)]), OK);
    inst.initialize();
    assert_eq!(inst.set_real(&[("road.z", 0.01)]), OK);
    assert_eq!(inst.do_step(0.0, 0.1), OK);
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.setup(0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(
        inst.get_real(&["k_s", "road.z", "hub.z"]),
        vec![30e3, 0.0, 0.0]
    );
}

#[test]
fn the_second_fmu_works_through_the_same_machinery() {
    let fmu = oscillator();
    let inst = fmu.instantiate("osc", false);
    assert_eq!(inst.set_real(&[("x0", 1.0)]), OK);
    inst.initialize();
    // Undamped closed form: x = cos(w t) with c = 0 is not the default; the default c = 0.4 gives
    // x = e^{-zeta w t} (cos(w_d t) + zeta w / w_d sin(w_d t)).
    let (m, c, k) = (1.0f64, 0.4f64, 4.0f64);
    let w = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let h = 0.01;
    for n in 0..500 {
        assert_eq!(inst.do_step(n as f64 * h, h), OK);
    }
    let t = 5.0;
    let want = (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
    let got = inst.real("x");
    assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    // Strings: NUL-terminated, valid until the next fmi2GetString.
    let vr = [fmu.vr("note")];
    let mut p = [std::ptr::null::<std::ffi::c_char>()];
    // SAFETY: valid arrays of length 1; the returned pointer is read before the next call.
    unsafe {
        assert_eq!(
            (fmu.api.fmi2GetString)(inst.c, vr.as_ptr(), 1, p.as_mut_ptr()),
            OK
        );
        assert_eq!(CStr::from_ptr(p[0]).to_str(), Ok("mass-spring-damper"));
        let s = (fmu.api.fmi2SetString)(inst.c, vr.as_ptr(), 1, [c"x".as_ptr()].as_ptr());
        refused(
            &inst,
            s,
            &["'note'", "may not be set in state StepComplete"],
        );
    }
}

#[test]
fn variable_communication_steps_give_the_same_trajectory() {
    let fmu = zqc();
    let (a, b) = (
        fmu.instantiate("fixed", false),
        fmu.instantiate("variable", false),
    );
    for i in [&a, &b] {
        i.initialize();
        assert_eq!(i.set_real(&[("road.z", 0.01)]), OK);
    }
    let (mut ta, mut tb) = (0.0, 0.0);
    for _ in 0..100 {
        assert_eq!(a.do_step(ta, 1e-3), OK);
        ta += 1e-3;
        for h in [3e-4, 7e-4] {
            assert_eq!(b.do_step(tb, h), OK);
            tb += h;
        }
    }
    let (za, zb) = (
        a.get_real(&["hub.z", "body.z"]),
        b.get_real(&["hub.z", "body.z"]),
    );
    for (x, y) in za.iter().zip(&zb) {
        assert!((x - y).abs() < 1e-13, "{x} vs {y}");
    }
}

#[test]
fn misaligned_arrays_and_non_boolean_ints_are_refused() {
    let fmu = zqc();
    let inst = fmu.instantiate("abi", false);
    inst.initialize();
    let mut buffer = [0u8; 64];
    // SAFETY: the pointer is in bounds but misaligned for f64; the FMU must refuse it before use.
    unsafe {
        let misaligned = buffer.as_mut_ptr().add(1).cast::<f64>();
        let s = (fmu.api.fmi2GetReal)(inst.c, [0].as_ptr(), 1, misaligned);
        refused(&inst, s, &["value", "is misaligned"]);
    }
    let vr = [fmu.vr("body_fixed")];
    // SAFETY: valid arrays of length 1.
    unsafe {
        assert_eq!(inst.enter_init(), ERROR, "already initialized");
        assert_eq!(inst.reset(), OK);
        let s = (fmu.api.fmi2SetBoolean)(inst.c, vr.as_ptr(), 1, [2].as_ptr());
        refused(
            &inst,
            s,
            &["Boolean value = 2 is neither true (1) nor false (0)"],
        );
        assert_eq!(
            (fmu.api.fmi2SetBoolean)(inst.c, vr.as_ptr(), 1, [1].as_ptr()),
            OK
        );
    }
}

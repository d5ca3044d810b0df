//! Every kind of bad argument and bad value of the hardening issue, fired between the steps of a
//! run: each is answered with fmi2Error and a log line naming the function and what was wrong, and
//! the run ends bit for bit where a run without them ends. Plus what can only go wrong at
//! instantiation (GUID, fmuType, callbacks, resource URIs) and the huge step.

use fmu_host_tests::{c_logger, CallbackFunctions, Fmu, Instance, ERROR, OK};
use std::ffi::{c_int, CString};
use std::sync::OnceLock;

fn zqc() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| Fmu::packaged("ZenerQuarterCar"))
}

fn refused(inst: &Instance<'_>, status: c_int, fragments: &[&str]) {
    assert_eq!(status, ERROR, "{fragments:?}: {:?}", inst.log());
    let line = inst.last_message();
    for f in fragments {
        assert!(line.contains(f), "'{f}' not in '{line}'");
    }
}

/// Every bad call a host can make on a running Co-Simulation instance at time `t`.
fn bad_calls(inst: &Instance<'_>, t: f64, use_map: bool) {
    let fmu = inst.fmu;
    let api = &fmu.api;
    let c = inst.c;
    let mut v = [0.0f64; 2];
    let mut i = [0 as c_int; 2];
    let (road, setting) = ([fmu.vr("road.z")], [fmu.vr("damper.setting")]);
    // SAFETY: every pointer is valid or NULL, as each case says; the FMU must check them.
    unsafe {
        assert_eq!(
            (api.fmi2DoStep)(std::ptr::null_mut(), t, 1e-3, 1),
            ERROR,
            "NULL component"
        );
        assert_eq!(
            (api.fmi2SetReal)(std::ptr::null_mut(), road.as_ptr(), 1, v.as_ptr()),
            ERROR
        );
        refused(
            inst,
            (api.fmi2GetReal)(c, std::ptr::null(), 2, v.as_mut_ptr()),
            &["fmi2GetReal", "vr is NULL with 2 elements"],
        );
        refused(
            inst,
            (api.fmi2SetReal)(c, road.as_ptr(), 1, std::ptr::null()),
            &["fmi2SetReal", "value is NULL with 1 elements"],
        );
        assert_eq!(
            (api.fmi2SetReal)(c, std::ptr::null(), 0, std::ptr::null()),
            OK,
            "n = 0 with NULL is fine"
        );
        refused(
            inst,
            (api.fmi2SetReal)(c, [4321].as_ptr(), 1, v.as_ptr()),
            &["unknown Real value reference 4321"],
        );
        refused(
            inst,
            (api.fmi2SetInteger)(c, road.as_ptr(), 1, [3].as_ptr()),
            &["is not a Integer variable", "'road.z'"],
        );
        refused(
            inst,
            (api.fmi2SetInteger)(c, setting.as_ptr(), 1, [23].as_ptr()),
            &["'damper.setting' = 23 is outside its range [0, 22]"],
        );
        refused(
            inst,
            (api.fmi2SetInteger)(c, setting.as_ptr(), 1, [-1].as_ptr()),
            &["'damper.setting' = -1 is outside"],
        );
        refused(
            inst,
            (api.fmi2GetInteger)(c, [4321].as_ptr(), 1, i.as_mut_ptr()),
            &["fmi2GetInteger", "unknown Integer value reference 4321"],
        );
    }
    refused(
        inst,
        inst.set_real(&[("k_s", 20e3)]),
        &["'k_s'", "Fixed", "may not be set in state StepComplete"],
    );
    refused(
        inst,
        inst.set_real(&[("hub.a", 1.0)]),
        &["'hub.a'", "Output", "may not be set"],
    );
    refused(
        inst,
        inst.set_real(&[("analysis.f_hub", 1.0)]),
        &["'analysis.f_hub'", "CalculatedParameter"],
    );
    refused(
        inst,
        inst.set_real(&[("road.z", f64::NAN)]),
        &["'road.z' = NaN is invalid: must be finite"],
    );
    refused(
        inst,
        inst.set_real(&[("road.v", f64::INFINITY)]),
        &["'road.v' = inf is invalid: must be finite"],
    );
    // Several inputs in one call: one refused, none set (the first is not half-applied).
    let road_before = inst.get_real(&["road.z", "road.v"]);
    refused(
        inst,
        inst.set_real(&[("road.z", 0.02), ("road.v", 0.1), ("road.v", f64::NAN)]),
        &["'road.v' = NaN is invalid: must be finite"],
    );
    assert_eq!(inst.get_real(&["road.z", "road.v"]), road_before);
    refused(inst, inst.set_real(&[("c_s", f64::NAN)]), &["'c_s' = NaN"]);
    refused(
        inst,
        inst.set_real(&[("c_s", -5.0)]),
        &["'c_s' = -5 is outside its range [0, inf)"],
    );
    // Valid alone, but with the linear damper the node has no damping left: refused by the call,
    // nothing changed. (With the map c_s is not used, and 0 is fine: set it back.)
    if use_map {
        assert_eq!(inst.set_real(&[("c_s", 0.0)]), OK);
        assert_eq!(inst.set_real(&[("c_s", 3000.0)]), OK);
    } else {
        refused(
            inst,
            inst.set_real(&[("c_s", 0.0)]),
            &["refused, nothing changed", "c_s + c_tm"],
        );
        // Positive, but so small that the node's rate overflows (found by the fuzzer: it used to
        // send the eigenvalue solver into an endless loop).
        refused(
            inst,
            inst.set_real(&[("c_s", 1.7e-315)]),
            &[
                "refused, nothing changed",
                "the model's matrices must be finite",
            ],
        );
    }
    // A multi-value set with one bad value sets none of them.
    refused(
        inst,
        inst.set_real(&[("road.z", 0.5), ("c_s", -1.0)]),
        &["'c_s' = -1"],
    );
    refused(
        inst,
        inst.set_boolean(&[("body_fixed", true)]),
        &["'body_fixed'", "may not be set"],
    );
    refused(
        inst,
        inst.do_step(t, 0.0),
        &["communicationStepSize 0 must be finite and > 0"],
    );
    refused(
        inst,
        inst.do_step(t, -1e-3),
        &["communicationStepSize -0.001"],
    );
    refused(
        inst,
        inst.do_step(t, f64::NAN),
        &["communicationStepSize NaN"],
    );
    refused(
        inst,
        inst.do_step(t, f64::INFINITY),
        &["communicationStepSize inf"],
    );
    refused(
        inst,
        inst.do_step(t + 0.5, 1e-3),
        &["does not match the FMU's time"],
    );
    refused(
        inst,
        inst.do_step(f64::NAN, 1e-3),
        &["currentCommunicationPoint NaN"],
    );
    refused(
        inst,
        inst.set_input_derivatives(&[("road.z", f64::NAN)]),
        &["must be finite"],
    );
    refused(
        inst,
        inst.output_derivatives(&["hub.z"], 3).0,
        &["order 3 for Real"],
    );
    refused(
        inst,
        inst.setup(0.0, None),
        &["fmi2SetupExperiment", "not allowed in state StepComplete"],
    );
    refused(
        inst,
        inst.deserialize(b"RSFMUST\0garbage").0,
        &["serialized state refused"],
    );
    // SAFETY: a pointer the FMU never made is compared, never read.
    let foreign = unsafe { (api.fmi2SetFMUstate)(c, 0x1234 as *mut std::ffi::c_void) };
    refused(inst, foreign, &["is not a live state of this instance"]);
}

#[test]
fn bad_calls_between_steps_change_nothing() {
    let fmu = zqc();
    for use_map in [false, true] {
        let clean = fmu.instantiate("clean", false);
        let bad = fmu.instantiate("bad", false);
        for inst in [&clean, &bad] {
            assert_eq!(inst.set_boolean(&[("damper.use_map", use_map)]), OK);
            inst.initialize();
        }
        let h = 1e-3;
        for k in 0..200 {
            let t = k as f64 * h;
            let z = 0.02 * (9.0 * t).sin();
            if k % 20 == 5 {
                bad_calls(&bad, t, use_map);
            }
            for inst in [&clean, &bad] {
                assert_eq!(inst.set_real(&[("road.z", z)]), OK);
                assert_eq!(inst.do_step(t, h), OK);
            }
        }
        let names = [
            "hub.z",
            "hub.v",
            "mount.z",
            "body.z",
            "body.v",
            "damper.force",
            "c_s",
        ];
        let bits = |i: &Instance<'_>| {
            i.get_real(&names)
                .into_iter()
                .map(f64::to_bits)
                .collect::<Vec<_>>()
        };
        assert_eq!(
            bits(&bad),
            bits(&clean),
            "map={use_map}: the bad calls left a trace"
        );
        assert_eq!(
            bad.serialize(bad.get_state()),
            clean.serialize(clean.get_state())
        );
        assert!(clean.log().is_empty());
    }
}

#[test]
fn physically_invalid_parameters_are_refused_before_initialization() {
    let fmu = zqc();
    let inst = fmu.instantiate("params", false);
    refused(
        &inst,
        inst.set_real(&[("m_u", 0.0)]),
        &["'m_u' = 0 is outside its range (0, inf)"],
    );
    refused(
        &inst,
        inst.set_real(&[("k_s", -1.0)]),
        &["'k_s' = -1 is outside its range"],
    );
    refused(
        &inst,
        inst.set_real(&[("k_t", f64::NEG_INFINITY)]),
        &["'k_t' = -inf is invalid: must be finite"],
    );
    refused(&inst, inst.set_real(&[("c_t", -0.1)]), &["'c_t' = -0.1"]);
    // Valid alone, but too light for the model's matrices: refused when initialization ends.
    let light = fmu.instantiate("light", false);
    assert_eq!(light.set_real(&[("m_u", 1e-320)]), OK);
    assert_eq!(light.setup(0.0, None), OK);
    assert_eq!(light.enter_init(), OK);
    refused(
        &light,
        light.exit_init(),
        &["the model's matrices must be finite", "state Error"],
    );
    inst.initialize();
    assert_eq!(
        inst.get_real(&["m_u", "k_s"]),
        vec![37.0, 30e3],
        "the refused values changed nothing"
    );
}

fn callbacks(logger: bool) -> CallbackFunctions {
    CallbackFunctions {
        logger: if logger { c_logger() } else { std::ptr::null() },
        allocate_memory: std::ptr::null(),
        free_memory: std::ptr::null(),
        step_finished: std::ptr::null(),
        component_environment: std::ptr::null_mut(),
    }
}

#[test]
fn instantiation_refuses_what_it_cannot_work_with() {
    let fmu = zqc();
    let guid = CString::new(fmu.description.guid.clone()).unwrap();
    let instantiate = |uri: Option<&str>, cb: *const CallbackFunctions| {
        let uri = uri.map(|u| CString::new(u).unwrap());
        // SAFETY: valid strings (or NULL) and callbacks (or NULL), as each case says.
        unsafe {
            (fmu.api.fmi2Instantiate)(
                c"i".as_ptr(),
                1,
                guid.as_ptr(),
                uri.as_ref().map_or(std::ptr::null(), |u| u.as_ptr()),
                cb,
                0,
                0,
            )
        }
    };
    let with_logger = callbacks(true);
    assert!(
        instantiate(Some(&fmu.resource_uri()), &callbacks(false)).is_null(),
        "no logger"
    );
    assert!(
        instantiate(Some(&fmu.resource_uri()), std::ptr::null()).is_null(),
        "no callbacks"
    );
    for (uri, why) in [
        ("http://example.com/resources", "not a file: URI"),
        ("file://remote-host/resources", "host"),
        ("file:///tmp/%zz", "escape"),
    ] {
        let log = fmu
            .try_instantiate_with_uri("uri", uri)
            .err()
            .expect("refused");
        assert!(
            log.last()
                .is_some_and(|l| l.message.starts_with("fmi2Instantiate: ")),
            "{uri} ({why}): {log:?}"
        );
        assert!(instantiate(Some(uri), &with_logger).is_null());
    }
    // No resource location (NULL, or "" as many hosts pass), or a folder that does not exist: no
    // resource folder. The FMU starts and steps; only the model that needs a resource (the default
    // damper map) says, when it looks for it, that it has none.
    for uri in [None, Some(""), Some("file:///nowhere/at/all")] {
        let c = instantiate(uri, &with_logger);
        assert!(!c.is_null(), "{uri:?} refused");
        // SAFETY: `c` is a live instance made above, freed here (its logger has no buffer).
        unsafe { (fmu.api.fmi2FreeInstance)(c) };
        let uri = uri.unwrap_or("");
        let inst = fmu.try_instantiate_with_uri("linear", uri).expect("starts");
        inst.initialize();
        assert_eq!(inst.set_real(&[("road.z", 0.01)]), OK);
        assert_eq!(inst.do_step(0.0, 1e-3), OK);
        let inst = fmu.try_instantiate_with_uri("map", uri).expect("starts");
        assert_eq!(inst.set_boolean(&[("damper.use_map", true)]), OK);
        assert_eq!(inst.setup(0.0, None), OK);
        assert_eq!(inst.enter_init(), OK);
        refused(
            &inst,
            inst.exit_init(),
            &["damper.map 'damper_map.csv' is relative to the resources folder, but the host gave \
               no fmuResourceLocation (or it does not exist)"],
        );
    }
}

/// A derived model reads no resources (fmu-export's `READS_RESOURCES`), so its fmi2Instantiate
/// does not look the folder up; the location is checked all the same.
#[test]
fn a_derived_model_checks_the_resource_location_it_does_not_read() {
    let fmu = Fmu::packaged("VanDerPol");
    for uri in [
        "http://example.com/resources",
        "file://remote-host/resources",
    ] {
        let log = fmu
            .try_instantiate_with_uri("uri", uri)
            .err()
            .unwrap_or_else(|| panic!("{uri} accepted"));
        assert!(
            log.last().is_some_and(|l| l.message.contains(uri)),
            "{uri}: {log:?}"
        );
    }
    // A folder that exists (the temporary folder), one that does not, none.
    let existing = format!("file://{}", std::env::temp_dir().display());
    for uri in ["", "file:///nowhere/at/all", existing.as_str()] {
        let inst = fmu.try_instantiate_with_uri("vdp", uri).expect("starts");
        inst.initialize();
        assert_eq!(inst.do_step(0.0, 1e-3), OK, "{uri:?}");
    }
}

#[test]
fn a_step_too_long_to_compute_is_refused_and_keeps_the_state() {
    let fmu = zqc();
    for use_map in [false, true] {
        let inst = fmu.instantiate("overflow", false);
        assert_eq!(inst.set_boolean(&[("damper.use_map", use_map)]), OK);
        inst.initialize();
        assert_eq!(inst.set_real(&[("road.z", 0.01)]), OK);
        assert_eq!(inst.do_step(0.0, 1e-3), OK);
        let before = inst.get_real(&["hub.z", "hub.v"]);
        refused(
            &inst,
            inst.do_step(1e-3, 1e100),
            &["does not give a finite state (it was kept)"],
        );
        assert_eq!(
            inst.get_real(&["hub.z", "hub.v"]),
            before,
            "the state was kept"
        );
        refused(
            &inst,
            inst.do_step(1e-3, 1e-3),
            &["not allowed in state Error"],
        );
        assert_eq!(inst.reset(), OK);
    }
}

#[test]
fn a_huge_step_is_exact_and_settles() {
    let fmu = zqc();
    for (use_map, h) in [(false, 1e6), (true, 1e6), (false, 1e12), (true, 1e12)] {
        let inst = fmu.instantiate("huge", false);
        assert_eq!(inst.set_boolean(&[("damper.use_map", use_map)]), OK);
        inst.initialize();
        assert_eq!(inst.set_real(&[("road.z", 0.01)]), OK);
        assert_eq!(inst.do_step(0.0, h), OK, "{:?}", inst.log());
        for v in inst.get_real(&["hub.z", "mount.z", "body.z"]) {
            assert!(
                (v - 0.01).abs() < 1e-12,
                "map={use_map}: settled on the road after {h} s: {v}"
            );
        }
    }
}

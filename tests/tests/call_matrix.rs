//! The call matrix of docs/call-matrix.md, cell by cell: every function that takes an instance,
//! called with valid arguments in every state of both interfaces of ZenerQuarterCar.fmu, returns
//! what the table says; every fmi2Error logs a line naming the function and the state or reason;
//! and the instance can be reset and freed afterwards.

use fmu_host_tests::{fmu_dir, EventInfo, Fmu, Instance, CO_SIMULATION, ERROR, MODEL_EXCHANGE, OK};
use std::ffi::c_int;
use std::path::Path;

fn docs_table() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/call-matrix.md");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn the_documented_matrix_is_the_generated_one() {
    let generated = std::fs::read_to_string(fmu_dir().join("call-matrix.md"))
        .expect("target/fmu/call-matrix.md: run cargo run --release -p cargo-fmu -- build");
    assert!(
        docs_table() == generated,
        "docs/call-matrix.md is out of date: copy target/fmu/call-matrix.md over it"
    );
}

/// Drives a new instance of `fmu_type` into the state named `state`.
fn in_state<'a>(fmu: &'a Fmu, fmu_type: c_int, state: &str) -> Instance<'a> {
    let inst = fmu
        .try_instantiate("matrix", &fmu.description.guid, fmu_type, false)
        .expect("instantiation");
    let api = &fmu.api;
    match state {
        "I" => {}
        "IM" => {
            assert_eq!(inst.setup(0.0, None), OK);
            assert_eq!(inst.enter_init(), OK);
        }
        "SC" | "EM" => inst.initialize(),
        "CT" => {
            inst.initialize();
            assert_eq!(inst.new_discrete_states().0, OK);
            assert_eq!(inst.call(api.fmi2EnterContinuousTimeMode), OK);
        }
        "T" => {
            inst.initialize();
            assert_eq!(inst.terminate(), OK);
        }
        "E" => {
            // No damping at the node: the model cannot start, and the instance is in Error.
            assert_eq!(inst.set_real(&[("c_s", 0.0)]), OK);
            assert_eq!(inst.setup(0.0, None), OK);
            assert_eq!(inst.enter_init(), OK);
            assert_eq!(inst.exit_init(), ERROR);
            assert!(
                inst.last_message().contains("state Error"),
                "{:?}",
                inst.log()
            );
        }
        other => panic!("unknown state {other}"),
    }
    inst.clear_log();
    inst
}

/// One call of `function` with valid arguments.
fn call(inst: &Instance<'_>, fmu_type: c_int, function: &str) -> c_int {
    let fmu = inst.fmu;
    let api = &fmu.api;
    let c = inst.c;
    let null_vr = std::ptr::null();
    let (mut int, mut real) = (0 as c_int, 0.0f64);
    let mut text = std::ptr::null();
    let mut five = [0.0f64; 5];
    let mut six = [0.0f64; 6];
    let road = [fmu.vr("road.z")];
    let hub = [fmu.vr("hub.z")];
    // SAFETY: every pointer is valid (or NULL with a zero count) for the call.
    unsafe {
        match function {
            "fmi2SetDebugLogging" => (api.fmi2SetDebugLogging)(c, 0, 0, std::ptr::null()),
            "fmi2SetupExperiment" => (api.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi2EnterInitializationMode" => (api.fmi2EnterInitializationMode)(c),
            "fmi2ExitInitializationMode" => (api.fmi2ExitInitializationMode)(c),
            "fmi2Terminate" => (api.fmi2Terminate)(c),
            "fmi2Reset" => (api.fmi2Reset)(c),
            "fmi2GetReal" => (api.fmi2GetReal)(c, null_vr, 0, std::ptr::null_mut()),
            "fmi2GetInteger" => (api.fmi2GetInteger)(c, null_vr, 0, std::ptr::null_mut()),
            "fmi2GetBoolean" => (api.fmi2GetBoolean)(c, null_vr, 0, std::ptr::null_mut()),
            "fmi2GetString" => (api.fmi2GetString)(c, null_vr, 0, std::ptr::null_mut()),
            "fmi2SetReal" => (api.fmi2SetReal)(c, null_vr, 0, std::ptr::null()),
            "fmi2SetInteger" => (api.fmi2SetInteger)(c, null_vr, 0, std::ptr::null()),
            "fmi2SetBoolean" => (api.fmi2SetBoolean)(c, null_vr, 0, std::ptr::null()),
            "fmi2SetString" => (api.fmi2SetString)(c, null_vr, 0, std::ptr::null()),
            "fmi2GetFMUstate" => {
                let mut s = std::ptr::null_mut();
                (api.fmi2GetFMUstate)(c, &mut s)
            }
            "fmi2SetFMUstate"
            | "fmi2FreeFMUstate"
            | "fmi2SerializedFMUstateSize"
            | "fmi2SerializeFMUstate"
            | "fmi2DeSerializeFMUstate" => {
                let mut s = std::ptr::null_mut();
                assert_eq!((api.fmi2GetFMUstate)(c, &mut s), OK);
                let mut size = 0usize;
                assert_eq!((api.fmi2SerializedFMUstateSize)(c, s, &mut size), OK);
                let mut bytes = vec![0i8; size];
                assert_eq!(
                    (api.fmi2SerializeFMUstate)(c, s, bytes.as_mut_ptr().cast(), size),
                    OK
                );
                inst.clear_log();
                match function {
                    "fmi2SetFMUstate" => (api.fmi2SetFMUstate)(c, s),
                    "fmi2FreeFMUstate" => (api.fmi2FreeFMUstate)(c, &mut s),
                    "fmi2SerializedFMUstateSize" => {
                        (api.fmi2SerializedFMUstateSize)(c, s, &mut size)
                    }
                    "fmi2SerializeFMUstate" => {
                        (api.fmi2SerializeFMUstate)(c, s, bytes.as_mut_ptr().cast(), size)
                    }
                    _ => {
                        // A state saved by a healthy instance of the same interface (the state of
                        // an instance that cannot start is refused on reading, as it should be).
                        let healthy = fmu
                            .try_instantiate("healthy", &fmu.description.guid, fmu_type, false)
                            .expect("instantiation");
                        healthy.initialize();
                        let saved = healthy.get_state();
                        let bytes = healthy.serialize(saved);
                        let mut t = std::ptr::null_mut();
                        (api.fmi2DeSerializeFMUstate)(c, bytes.as_ptr().cast(), bytes.len(), &mut t)
                    }
                }
            }
            "fmi2GetDirectionalDerivative" => {
                let a = [fmu.vr("hub.a")];
                (api.fmi2GetDirectionalDerivative)(
                    c,
                    a.as_ptr(),
                    1,
                    road.as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    &mut real,
                )
            }
            "fmi2SetRealInputDerivatives" => {
                (api.fmi2SetRealInputDerivatives)(c, road.as_ptr(), 1, [1].as_ptr(), [0.0].as_ptr())
            }
            "fmi2GetRealOutputDerivatives" => {
                (api.fmi2GetRealOutputDerivatives)(c, hub.as_ptr(), 1, [1].as_ptr(), &mut real)
            }
            "fmi2DoStep" => (api.fmi2DoStep)(c, 0.0, 1e-3, 0),
            "fmi2CancelStep" => (api.fmi2CancelStep)(c),
            "fmi2GetStatus" => (api.fmi2GetStatus)(c, 0, &mut int),
            "fmi2GetRealStatus" => (api.fmi2GetRealStatus)(c, 2, &mut real),
            "fmi2GetIntegerStatus" => (api.fmi2GetIntegerStatus)(c, 0, &mut int),
            "fmi2GetBooleanStatus" => (api.fmi2GetBooleanStatus)(c, 3, &mut int),
            "fmi2GetStringStatus" => (api.fmi2GetStringStatus)(c, 0, &mut text),
            "fmi2EnterEventMode" => (api.fmi2EnterEventMode)(c),
            "fmi2NewDiscreteStates" => {
                let mut info = EventInfo::default();
                (api.fmi2NewDiscreteStates)(c, &mut info)
            }
            "fmi2EnterContinuousTimeMode" => (api.fmi2EnterContinuousTimeMode)(c),
            "fmi2CompletedIntegratorStep" => {
                let mut t = 0;
                (api.fmi2CompletedIntegratorStep)(c, 1, &mut int, &mut t)
            }
            "fmi2SetTime" => (api.fmi2SetTime)(c, 0.0),
            "fmi2SetContinuousStates" => (api.fmi2SetContinuousStates)(c, five.as_ptr(), 5),
            "fmi2GetDerivatives" => (api.fmi2GetDerivatives)(c, five.as_mut_ptr(), 5),
            "fmi2GetEventIndicators" => (api.fmi2GetEventIndicators)(c, six.as_mut_ptr(), 6),
            "fmi2GetContinuousStates" => (api.fmi2GetContinuousStates)(c, five.as_mut_ptr(), 5),
            "fmi2GetNominalsOfContinuousStates" => {
                (api.fmi2GetNominalsOfContinuousStates)(c, five.as_mut_ptr(), 5)
            }
            other => panic!("no canonical call for {other}"),
        }
    }
}

fn state_name(short: &str) -> &'static str {
    match short {
        "I" => "Instantiated",
        "IM" => "InitializationMode",
        "SC" => "StepComplete",
        "EM" => "EventMode",
        "CT" => "ContinuousTimeMode",
        "T" => "Terminated",
        "E" => "Error",
        _ => "?",
    }
}

#[test]
fn every_cell_of_the_call_matrix_holds() {
    let fmu = Fmu::packaged("ZenerQuarterCar");
    let table = docs_table();
    let rows: Vec<Vec<String>> = table
        .lines()
        .filter(|l| l.starts_with("| "))
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect();
    let header = &rows[0];
    let mut cells = 0;
    for row in &rows[1..] {
        let function = &row[0];
        for (col, expected) in row.iter().enumerate().skip(1) {
            let (interface, state) = header[col].split_once(' ').expect("CS I, ME EM, ...");
            let fmu_type = if interface == "CS" {
                CO_SIMULATION
            } else {
                MODEL_EXCHANGE
            };
            let inst = in_state(&fmu, fmu_type, state);
            let status = call(&inst, fmu_type, function);
            let where_ = format!("{function} in {interface} {state}");
            let last = inst.last_message();
            match expected.as_str() {
                "OK" => assert_eq!(status, OK, "{where_}: {:?}", inst.log()),
                reason => {
                    assert_eq!(status, ERROR, "{where_} must be refused ({reason})");
                    assert!(last.starts_with(function.as_str()), "{where_}: '{last}'");
                    let fragment = match reason {
                        "refused" => format!("not allowed in state {}", state_name(state)),
                        "other interface" => {
                            "function, and this instance was instantiated for".into()
                        }
                        "no such status" => "not available".into(),
                        other => panic!("unknown cell '{other}'"),
                    };
                    assert!(
                        last.contains(&fragment),
                        "{where_}: '{last}' lacks '{fragment}'"
                    );
                }
            }
            // Whatever happened, the instance can start again and be freed.
            assert_eq!(
                inst.reset(),
                OK,
                "{where_}: reset afterwards: {:?}",
                inst.log()
            );
            cells += 1;
        }
    }
    assert_eq!(cells, 40 * 11, "every function in every state");
}

#[test]
fn every_function_refuses_a_null_component() {
    let fmu = Fmu::packaged("ZenerQuarterCar");
    let table = docs_table();
    for fmu_type in [CO_SIMULATION, MODEL_EXCHANGE] {
        let mut inst = in_state(&fmu, fmu_type, "SC");
        let real = inst.c;
        for line in table.lines().filter(|l| l.starts_with("| fmi2")) {
            let function = line
                .trim_matches('|')
                .split('|')
                .next()
                .unwrap_or("")
                .trim();
            if function.contains("FMUstate") {
                // These first take a state from the instance itself; the NULL case is below.
                continue;
            }
            inst.c = std::ptr::null_mut();
            assert_eq!(call(&inst, fmu_type, function), ERROR, "{function}(NULL)");
            inst.c = real;
        }
        let mut state = std::ptr::null_mut();
        // SAFETY: a NULL component with valid other arguments.
        unsafe {
            assert_eq!(
                (fmu.api.fmi2GetFMUstate)(std::ptr::null_mut(), &mut state),
                ERROR
            );
            assert_eq!(
                (fmu.api.fmi2SetFMUstate)(std::ptr::null_mut(), state),
                ERROR
            );
            assert_eq!(
                (fmu.api.fmi2FreeFMUstate)(std::ptr::null_mut(), &mut state),
                ERROR
            );
            (fmu.api.fmi2FreeInstance)(std::ptr::null_mut());
        }
        assert_eq!(inst.reset(), OK, "the real instance is untouched");
    }
}

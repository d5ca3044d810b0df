//! fmu-host on this project's FMUs (built by `cargo run --release -p cargo-fmu -- build`): loading,
//! both interfaces, typed access, errors with the FMU's log lines, the host's callback, FMU states.

use fmu_host::{Error, Fmu, Interface, LogLine, Options, Status};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

fn fmu_path(name: &str) -> PathBuf {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../target/fmu/{name}.fmu"));
    assert!(
        path.is_file(),
        "{} is missing: build the FMUs first (cargo run --release -p cargo-fmu -- build)",
        path.display()
    );
    path
}

fn car() -> Fmu {
    Fmu::load(fmu_path("ZenerQuarterCar")).unwrap_or_else(|e| panic!("{e}"))
}

/// The quarter car's states after `seconds` of a 10 mm road step in Co-Simulation.
fn step_response(fmu: &Fmu, seconds: f64, h: f64) -> Vec<f64> {
    let inst = fmu.instantiate("cs", Interface::CoSimulation).unwrap();
    inst.initialize(0.0, None).unwrap();
    inst.set_real(&[("road.z", 0.01)]).unwrap();
    let steps = (seconds / h).round() as usize;
    for k in 0..steps {
        inst.do_step(k as f64 * h, h).unwrap();
    }
    inst.get_real(&["hub.z", "hub.v", "mount.z", "body.z", "body.v"])
        .unwrap()
}

#[test]
fn a_road_step_settles_where_statics_put_it() {
    // A rise of the road by 10 mm lifts every mass by 10 mm at rest (the springs carry the same
    // loads as before): the closed form the host's values must reach.
    let x = step_response(&car(), 20.0, 1e-3);
    for (name, value, want) in [
        ("hub.z", x[0], 0.01),
        ("hub.v", x[1], 0.0),
        ("mount.z", x[2], 0.01),
        ("body.z", x[3], 0.01),
        ("body.v", x[4], 0.0),
    ] {
        assert!((value - want).abs() < 1e-9, "{name} = {value}, not {want}");
    }
}

#[test]
fn model_exchange_integrated_by_the_test_agrees_with_co_simulation() {
    let fmu = car();
    let me = fmu.instantiate("me", Interface::ModelExchange).unwrap();
    me.initialize(0.0, None).unwrap();
    me.set_real(&[("road.z", 0.01)]).unwrap();
    let info = me.new_discrete_states().unwrap();
    assert!(!info.new_discrete_states_needed && !info.terminate_simulation);
    me.enter_continuous_time_mode().unwrap();
    let n = fmu
        .description()
        .model_structure
        .derivatives
        .as_ref()
        .map_or(0, |d| d.unknowns.len());
    assert_eq!(n, 5);
    let mut x = vec![0.0; n];
    me.get_continuous_states(&mut x).unwrap();
    let mut nominals = vec![0.0; n];
    me.get_nominals_of_continuous_states(&mut nominals).unwrap();
    assert!(nominals.iter().all(|&v| v > 0.0));
    let derivative = |t: f64, x: &[f64]| {
        me.set_time(t).unwrap();
        me.set_continuous_states(x).unwrap();
        let mut dx = vec![0.0; x.len()];
        me.get_derivatives(&mut dx).unwrap();
        dx
    };
    // Classical RK4 of the test's own at 0.1 ms: for a linear system, within 1e-9 m of the
    // exact stepping of Co-Simulation after 0.5 s.
    let (h, steps) = (1e-4, 5000);
    for k in 0..steps {
        let t = k as f64 * h;
        let k1 = derivative(t, &x);
        let at =
            |k: &[f64], s: f64| -> Vec<f64> { x.iter().zip(k).map(|(x, k)| x + s * k).collect() };
        let k2 = derivative(t + h / 2.0, &at(&k1, h / 2.0));
        let k3 = derivative(t + h / 2.0, &at(&k2, h / 2.0));
        let k4 = derivative(t + h, &at(&k3, h));
        for i in 0..x.len() {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        let (event, terminate) = me.completed_integrator_step(true).unwrap();
        assert!(!event && !terminate);
    }
    me.set_continuous_states(&x).unwrap();
    let mut indicators = [0.0; 6];
    me.get_event_indicators(&mut indicators).unwrap();
    let me_hub = me.real("hub.z").unwrap();
    let cs_hub = step_response(&fmu, 0.5, 1e-3)[0];
    assert!((me_hub - cs_hub).abs() < 1e-9, "ME {me_hub} vs CS {cs_hub}");
    me.terminate().unwrap();
}

#[test]
fn every_type_is_checked_before_the_fmu_sees_a_call() {
    let fmu = car();
    let inst = fmu.instantiate("types", Interface::CoSimulation).unwrap();
    let e = inst.set_real(&[("damper.setting", 3.0)]).unwrap_err();
    assert_eq!(
        e,
        Error::WrongType {
            name: "damper.setting".into(),
            expected: "Real",
            actual: "Integer"
        }
    );
    assert_eq!(
        e.to_string(),
        "damper.setting is an Integer variable, not a Real one"
    );
    let e = inst.real("hub.zz").unwrap_err();
    assert_eq!(
        e.to_string(),
        "ZenerQuarterCar has no variable named \"hub.zz\""
    );
    let setting = fmu.value_reference("damper.setting").unwrap();
    let hub = fmu.value_reference("hub.z").unwrap();
    let e = inst.get_real_refs(&[hub, 9999], &mut [0.0; 2]).unwrap_err();
    assert!(
        matches!(
            e,
            Error::UnknownReference {
                value_reference: 9999,
                expected: "Real",
                ..
            }
        ),
        "{e}"
    );
    let e = inst.get_integer_refs(&[hub], &mut [0]).unwrap_err();
    if fmu
        .description()
        .model_variables
        .variables
        .iter()
        .any(|v| v.value_reference == hub && v.kind.type_name() == "Integer")
    {
        panic!("hub.z's reference is also an Integer's: pick another");
    }
    assert!(
        matches!(
            e,
            Error::UnknownReference {
                expected: "Integer",
                ..
            }
        ),
        "{e}"
    );
    let e = inst.set_real_refs(&[hub], &[1.0, 2.0]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "fmi2SetReal: 1 value references but 2 values (one value per reference)"
    );
    assert!(
        inst.log().is_empty(),
        "the FMU was never called: {:?}",
        inst.log()
    );
    // The right types pass.
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.set_integer_refs(&[setting], &[3]).unwrap();
    assert_eq!(inst.integer("damper.setting").unwrap(), 3);
    inst.set_boolean(&[("damper.use_map", true)]).unwrap();
    assert!(inst.boolean("damper.use_map").unwrap());
    assert_eq!(inst.string("damper.map").unwrap(), "damper_map.csv");
    inst.set_string(&[("damper.map", "damper_map.csv")])
        .unwrap();
    let e = inst.set_string(&[("damper.map", "a\0b")]).unwrap_err();
    assert!(matches!(e, Error::NulInString { .. }), "{e}");
}

#[test]
fn a_refused_call_is_an_error_with_the_lines_the_fmu_logged_during_it() {
    let fmu = car();
    let inst = fmu.instantiate("refusal", Interface::CoSimulation).unwrap();
    inst.initialize(0.0, None).unwrap();
    inst.do_step(0.0, 1e-3).unwrap();
    let e = inst.set_real(&[("c_s", -5.0)]).unwrap_err();
    let Error::Status { call, status, log } = &e else {
        panic!("{e:?}")
    };
    assert_eq!((*call, *status), ("fmi2SetReal", Status::Error));
    assert_eq!(log.len(), 1, "{log:?}");
    assert_eq!(log[0].status, Status::Error);
    assert_eq!(log[0].category, "logStatusError");
    assert!(
        log[0].message.contains("c_s") && log[0].message.contains("-5"),
        "{}",
        log[0].message
    );
    let text = e.to_string();
    assert!(
        text.starts_with("fmi2SetReal returned Error\n  [Error] logStatusError: "),
        "{text}"
    );
    // The next refusal carries its own line only.
    let e = inst.do_step(0.5, 1e-3).unwrap_err();
    assert_eq!(e.log().len(), 1, "{e}");
    assert!(e.log()[0].message.contains("fmi2DoStep"), "{e}");
    assert_eq!(inst.log().len(), 2, "both kept");
}

#[test]
fn the_hosts_callback_sees_every_line_as_the_log_keeps_it() {
    let fmu = car();
    let seen: Arc<Mutex<Vec<LogLine>>> = Arc::default();
    let sink = Arc::clone(&seen);
    let options = Options {
        logging_on: true,
        on_message: Some(Box::new(move |line| {
            sink.lock().unwrap().push(line.clone())
        })),
        ..Default::default()
    };
    let inst = fmu
        .instantiate_with("logged", Interface::CoSimulation, options)
        .unwrap();
    inst.set_debug_logging(true, &["logCalls"]).unwrap();
    inst.initialize(0.0, None).unwrap();
    inst.do_step(0.0, 1e-3).unwrap();
    let lines = inst.log();
    assert!(
        lines
            .iter()
            .any(|l| l.category == "logCalls" && l.message.starts_with("fmi2DoStep(")),
        "{lines:?}"
    );
    assert_eq!(*seen.lock().unwrap(), lines);
    let e = inst.set_debug_logging(true, &["logNothing"]).unwrap_err();
    assert!(
        e.log().iter().any(|l| l.message.contains("logNothing")),
        "{e}"
    );
    inst.clear_log();
    assert!(inst.log().is_empty());
}

#[test]
fn states_go_back_and_travel_between_instances_as_bytes() {
    let fmu = car();
    let h = 1e-3;
    let a = fmu.instantiate("a", Interface::CoSimulation).unwrap();
    a.initialize(0.0, None).unwrap();
    a.set_real(&[("road.z", 0.01)]).unwrap();
    for k in 0..100 {
        a.do_step(k as f64 * h, h).unwrap();
    }
    let saved = a.get_state().unwrap();
    let run = |inst: &fmu_host::Instance<'_>| {
        for k in 100..200 {
            inst.do_step(k as f64 * h, h).unwrap();
        }
        inst.get_real(&["hub.z", "body.z"]).unwrap()
    };
    let first = run(&a);
    a.set_state(&saved).unwrap();
    assert_eq!(run(&a), first, "the same bits after going back");
    let bytes = a.serialize(&saved).unwrap();
    let b = fmu.instantiate("b", Interface::CoSimulation).unwrap();
    b.initialize(0.0, None).unwrap();
    let restored = b.deserialize(&bytes).unwrap();
    b.set_state(&restored).unwrap();
    assert_eq!(run(&b), first, "the same bits in another instance");
    assert_eq!(
        a.set_state(&restored).unwrap_err(),
        Error::ForeignState {
            call: "fmi2SetFMUstate"
        }
    );
    let e = b.deserialize(b"not a state").unwrap_err();
    assert_eq!(e.status(), Some(Status::Error));
    assert!(!e.log().is_empty(), "{e}");
}

#[test]
fn loading_failures_name_the_file_and_what_is_wrong() {
    let missing = PathBuf::from("/nonexistent/X.fmu");
    let e = Fmu::load(&missing).err().unwrap();
    assert!(
        matches!(&e, Error::Archive { path, .. } if *path == missing),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    let not_zip = dir.path().join("text.fmu");
    std::fs::write(&not_zip, "not a zip").unwrap();
    let e = Fmu::load(&not_zip).err().unwrap();
    assert!(
        e.to_string().starts_with(&format!(
            "{}: not a readable FMU archive",
            not_zip.display()
        )),
        "{e}"
    );
    let empty = dir.path().join("empty.fmu");
    zip::ZipWriter::new(std::fs::File::create(&empty).unwrap())
        .finish()
        .unwrap();
    let e = Fmu::load(&empty).err().unwrap();
    assert!(
        matches!(e, Error::Description { .. }) && e.to_string().contains("modelDescription.xml"),
        "{e}"
    );
    let fmi3 =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/fmi3/ZenerQuarterCar.fmu");
    let e = Fmu::load(&fmi3).err().unwrap();
    assert!(e.to_string().contains("fmu_host::fmi3::Fmu"), "{e}");
}

#[test]
fn the_unpacked_folder_lives_as_long_as_the_fmu() {
    let fmu = car();
    let dir = fmu.dir().to_path_buf();
    assert!(dir.join("modelDescription.xml").is_file());
    assert!(fmu.resource_uri().starts_with("file:///"));
    assert!(fmu
        .binary_path(Interface::CoSimulation)
        .unwrap()
        .starts_with(&dir));
    assert!(fmu
        .api(Interface::ModelExchange)
        .unwrap()
        .exports("fmi2GetDerivatives"));
    drop(fmu);
    assert!(!dir.exists(), "{} left behind", dir.display());
}

#[test]
fn the_book_shows_this_crates_example() {
    // The book's example (docs/fmu-host.md) is this crate's doc test (fmu-host/README.md),
    // minus its hidden line.
    let ours = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let block = |text: &str| -> String {
        let start = text.find("```rust\nuse fmu_host::").expect("the example") + 8;
        let end = start + text[start..].find("```").unwrap();
        text[start..end]
            .lines()
            .filter(|l| !l.trim_start().starts_with("# "))
            .map(|l| format!("{l}\n"))
            .collect()
    };
    let main = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/fmu-host.md"))
        .unwrap();
    assert_eq!(block(&main), block(&ours));
}

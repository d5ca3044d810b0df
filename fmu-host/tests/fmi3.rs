//! fmu-host's FMI 3.0 side on this project's FMI 3.0 FMUs (target/fmu/fmi3).

use fmu_host::{fmi3, Error, Interface, Status};
use std::path::PathBuf;

fn path(name: &str, fmi3: bool) -> PathBuf {
    let folder = if fmi3 {
        "target/fmu/fmi3"
    } else {
        "target/fmu"
    };
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../{folder}/{name}.fmu"));
    assert!(
        path.is_file(),
        "{} is missing: build the FMUs first (cargo run --release -p cargo-fmu -- build)",
        path.display()
    );
    path
}

fn car3() -> fmi3::Fmu {
    fmi3::Fmu::load(path("ZenerQuarterCar", true)).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn co_simulation_gives_the_fmi2_fmus_numbers_to_the_bit() {
    let h = 1e-3;
    let fmu3 = car3();
    let cs3 = fmu3.instantiate("cs3", Interface::CoSimulation).unwrap();
    cs3.initialize(0.0, None).unwrap();
    cs3.set_float64(&[("road.z", 0.01)]).unwrap();
    let fmu2 = fmu_host::Fmu::load(path("ZenerQuarterCar", false)).unwrap();
    let cs2 = fmu2.instantiate("cs2", Interface::CoSimulation).unwrap();
    cs2.initialize(0.0, None).unwrap();
    cs2.set_real(&[("road.z", 0.01)]).unwrap();
    let names = ["hub.z", "body.z", "tyre.force"];
    for k in 0..500 {
        let t = k as f64 * h;
        let outcome = cs3.do_step(t, h).unwrap();
        assert!(
            !outcome.event_handling_needed
                && !outcome.terminate_simulation
                && !outcome.early_return
        );
        assert!((outcome.last_successful_time - (t + h)).abs() < 1e-12);
        cs2.do_step(t, h).unwrap();
        assert_eq!(
            cs3.get_float64(&names).unwrap(),
            cs2.get_real(&names).unwrap(),
            "t = {t}"
        );
    }
}

#[test]
fn model_exchange_counts_its_states_and_indicators_and_iterates_events() {
    let fmu = car3();
    let me = fmu.instantiate("me3", Interface::ModelExchange).unwrap();
    me.initialize(0.0, None).unwrap();
    let update = me.update_discrete_states().unwrap();
    assert!(!update.discrete_states_need_update && !update.terminate_simulation);
    me.enter_continuous_time_mode().unwrap();
    let n = me.number_of_continuous_states().unwrap();
    assert_eq!(n, 5);
    assert_eq!(me.number_of_event_indicators().unwrap(), 6);
    let mut x = vec![f64::NAN; n];
    me.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, vec![0.0; n], "static equilibrium");
    me.set_float64(&[("road.z", 0.01)]).unwrap();
    let mut dx = vec![f64::NAN; n];
    me.get_derivatives(&mut dx).unwrap();
    // A road raised by 10 mm under a car at rest: only the hub feels it, k_t * 0.01 / m_u.
    let (k_t, m_u) = (me.float64("k_t").unwrap(), me.float64("m_u").unwrap());
    assert!(
        dx.iter().any(|&d| (d - k_t * 0.01 / m_u).abs() < 1e-9),
        "{dx:?}"
    );
    me.set_time(1e-3).unwrap();
    me.set_continuous_states(&x).unwrap();
    assert_eq!(me.completed_integrator_step(true).unwrap(), (false, false));
    let mut indicators = [0.0; 6];
    me.get_event_indicators(&mut indicators).unwrap();
    let mut nominals = vec![0.0; n];
    me.get_nominals_of_continuous_states(&mut nominals).unwrap();
    me.enter_event_mode().unwrap();
    me.terminate().unwrap();
}

#[test]
fn types_errors_states_and_strings() {
    let fmu = car3();
    let inst = fmu.instantiate("checks", Interface::CoSimulation).unwrap();
    let e = inst.set_float64(&[("damper.setting", 1.0)]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "damper.setting is an Int32 variable, not a Float64 one"
    );
    inst.initialize(0.0, None).unwrap();
    let e = inst.set_float64(&[("c_s", -1.0)]).unwrap_err();
    assert_eq!(e.status(), Some(Status::Error));
    assert!(e.log().iter().any(|l| l.message.contains("c_s")), "{e}");
    assert_eq!(inst.string("damper.map").unwrap(), "damper_map.csv");
    assert!(!inst.boolean("damper.use_map").unwrap());
    assert_eq!(inst.int32("damper.setting").unwrap(), 11);
    inst.set_int32(&[("damper.setting", 4)]).unwrap();
    inst.set_float64(&[("road.z", 0.02)]).unwrap();
    let saved = inst.get_state().unwrap();
    inst.do_step(0.0, 0.01).unwrap();
    let after = inst.float64("hub.z").unwrap();
    inst.set_state(&saved).unwrap();
    inst.do_step(0.0, 0.01).unwrap();
    assert_eq!(inst.float64("hub.z").unwrap(), after);
    let bytes = inst.serialize(&saved).unwrap();
    let other = fmu.instantiate("other", Interface::CoSimulation).unwrap();
    other.initialize(0.0, None).unwrap();
    let restored = other.deserialize(&bytes).unwrap();
    other.set_state(&restored).unwrap();
    other.do_step(0.0, 0.01).unwrap();
    assert_eq!(other.float64("hub.z").unwrap(), after);
    assert_eq!(
        inst.set_state(&restored).unwrap_err(),
        Error::ForeignState {
            call: "fmi3SetFMUState"
        }
    );
    let e = fmi3::Fmu::load(path("ZenerQuarterCar", false))
        .err()
        .unwrap();
    assert!(
        e.to_string()
            .contains("not 3.0: load it with fmu_host::Fmu"),
        "{e}"
    );
    let refused = fmu
        .instantiate_with(
            "bad token",
            Interface::CoSimulation,
            fmu_host::Options {
                token: Some("{not-the-token}".into()),
                ..Default::default()
            },
        )
        .unwrap_err();
    assert!(
        matches!(&refused, Error::Instantiation { log, .. } if !log.is_empty()),
        "{refused}"
    );
}

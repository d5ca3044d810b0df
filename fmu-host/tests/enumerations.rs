//! fmu-host on an FMU with enumerations (Room.fmu, examples/room): the types and items read from
//! both standards' descriptions, the variables set and read as FMI 2.0 Integers and FMI 3.0
//! Int64s, a value that is no item refused, and the runs against the closed form.

use fmu_host::{fmi3, Fmu, Interface};
use model_description::fmi3::TypeDefinition3;
use model_description::{SimpleTypeKind, VariableKind};
use std::path::PathBuf;

fn path(fmi3: bool) -> PathBuf {
    let folder = if fmi3 {
        "target/fmu/fmi3"
    } else {
        "target/fmu"
    };
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../{folder}/Room.fmu"));
    assert!(
        path.is_file(),
        "{} is missing: build the FMUs first (cargo run --release -p cargo-fmu -- build)",
        path.display()
    );
    path
}

/// Off = 1, Boost = 2, Thermostat = 3; Idle = 10, Heating = 20.
const MODE: [(&str, i64); 3] = [("Off", 1), ("Boost", 2), ("Thermostat", 3)];
const HEATER: [(&str, i64); 2] = [("Idle", 10), ("Heating", 20)];

/// The room from 288.15 K with the heater off (towards 273.15 K) or on all the time (towards
/// 313.15 K): c der(T) = p_heat on - g (T - t_out), c / g = 1e4 s.
fn closed_form(t: f64, heating: bool) -> f64 {
    let target = if heating { 313.15 } else { 273.15 };
    target + (288.15 - target) * (-t / 1e4).exp()
}

#[test]
fn both_descriptions_declare_the_types_with_their_items() {
    let fmu = Fmu::load(path(false)).unwrap();
    let types = &fmu.description().type_definitions.as_ref().unwrap().types;
    let items = |name: &str| -> Vec<(String, i64)> {
        let t = types.iter().find(|t| t.name == name).unwrap();
        let SimpleTypeKind::Enumeration(e) = &t.kind else {
            panic!("{name} is an enumeration")
        };
        e.items.iter().map(|i| (i.name.clone(), i.value)).collect()
    };
    let expected = |list: &[(&str, i64)]| -> Vec<(String, i64)> {
        list.iter().map(|(n, v)| (n.to_string(), *v)).collect()
    };
    assert_eq!(items("Mode"), expected(&MODE));
    assert_eq!(items("Heater"), expected(&HEATER));
    let VariableKind::Enumeration(mode) = &fmu.variable("mode").unwrap().kind else {
        panic!("mode is an Enumeration")
    };
    assert_eq!((mode.declared_type.as_str(), mode.start), ("Mode", Some(3)));

    let fmu3 = fmi3::Fmu::load(path(true)).unwrap();
    let types3 = &fmu3.description().type_definitions.as_ref().unwrap().types;
    let names: Vec<(&str, usize)> = types3
        .iter()
        .map(|t| match t {
            TypeDefinition3::EnumerationType(e) => (e.name.as_str(), e.items.len()),
            _ => panic!("only enumerations"),
        })
        .collect();
    assert_eq!(names, [("Heater", 2), ("Mode", 3)]);
}

#[test]
fn each_mode_runs_as_the_closed_form_says_in_both_standards() {
    let fmu = Fmu::load(path(false)).unwrap();
    let fmu3 = fmi3::Fmu::load(path(true)).unwrap();
    for (mode, heating) in [(1, false), (2, true)] {
        let cs = fmu.instantiate("cs", Interface::CoSimulation).unwrap();
        cs.set_integer(&[("mode", mode)]).unwrap();
        cs.initialize(0.0, None).unwrap();
        let cs3 = fmu3.instantiate("cs3", Interface::CoSimulation).unwrap();
        cs3.set_enumeration(&[("mode", i64::from(mode))]).unwrap();
        cs3.initialize(0.0, None).unwrap();
        let heater = if heating { 20 } else { 10 };
        for k in 0..60 {
            let t = f64::from(k) * 10.0;
            cs.do_step(t, 10.0).unwrap();
            cs3.do_step(t, 10.0).unwrap();
            let exact = closed_form(t + 10.0, heating);
            assert!((cs.real("T").unwrap() - exact).abs() < 1e-8, "mode {mode}");
            assert_eq!(cs.real("T").unwrap(), cs3.float64("T").unwrap());
            assert_eq!(cs.integer("heater").unwrap(), heater);
            assert_eq!(cs3.enumeration("heater").unwrap(), i64::from(heater));
        }
        assert_eq!(cs3.enumeration("mode").unwrap(), i64::from(mode));
    }
}

#[test]
fn a_value_that_is_no_item_is_refused_with_the_items_and_changes_nothing() {
    let items = "no item of the enumeration Mode: Off = 1, Boost = 2, Thermostat = 3";
    let fmu = Fmu::load(path(false)).unwrap();
    let cs = fmu.instantiate("cs", Interface::CoSimulation).unwrap();
    let e = cs.set_integer(&[("mode", 7)]).unwrap_err().to_string();
    assert!(
        e.contains(&format!("'mode' = 7 is refused: it is {items}")),
        "{e}"
    );
    cs.setup_experiment(None, 0.0, None).unwrap();
    cs.enter_initialization_mode().unwrap();
    assert_eq!(cs.integer("mode").unwrap(), 3);

    let fmu3 = fmi3::Fmu::load(path(true)).unwrap();
    let cs3 = fmu3.instantiate("cs3", Interface::CoSimulation).unwrap();
    // Beyond an i32 too: refused, not truncated to an item.
    for bad in [0, 1 << 32 | 1] {
        let e = cs3
            .set_enumeration(&[("mode", bad)])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("'mode' = {bad} is refused: it is {items}")),
            "{e}"
        );
    }
    cs3.initialize(0.0, None).unwrap();
    assert_eq!(cs3.enumeration("mode").unwrap(), 3);
    // An Enumeration is no Int32: the host refuses before the FMU is called.
    let e = cs3.set_int32(&[("mode", 1)]).unwrap_err().to_string();
    assert_eq!(e, "mode is an Enumeration variable, not an Int32 one");
}

//! fmu-host's get and set calls of every FMI 3.0 numeric type and Binary, on an FMU this project's exporter
//! cannot write: tests/c/every_type3.c (each input fed through to its output, compiled by the build
//! script against fmpy's FMI 3.0 header) with tests/c/every_type3.xml, packed here. Each type's
//! extremes go in and come out the same; a value of one type on another's reference, and a wrong
//! count of values, are refused by the host before the FMU is called. And an array whose size is a
//! structural parameter (tests/c/sized3.c with tests/c/sized3.xml): counted as its parameter's
//! start says until Configuration Mode sets another, then as that one. And a whole run of
//! `fmu_host::simulation` recording every numeric and Boolean output allocates nothing per step,
//! in Co-Simulation and in Model Exchange with the host's solver (this project's VanDerPol and
//! BouncingBall, state events included); counted by allocation-counter, on the test's own thread
//! only.

mod c_fmu;

use fmu_host::fmi3::Fmu as Fmu3;
use fmu_host::Interface;

/// The archive of the C FMU, in `dir`.
fn packed(dir: &std::path::Path) -> Fmu3 {
    let path = c_fmu::pack(dir, "every_type3.xml", env!("C_EVERY_TYPE3"), "EveryType");
    Fmu3::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_numeric_type_goes_in_and_comes_out_at_its_extremes() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let fmu = packed(dir.path());
    let inst = fmu
        .instantiate("every type", Interface::CoSimulation)
        .expect("instantiated");
    inst.initialize(0.0, Some(1.0)).expect("initialized");
    // The start values, fed through at initialization.
    assert_eq!(inst.get_float32(&["Float32_output"]).unwrap(), [1.5]);
    assert_eq!(inst.get_float64(&["Float64_output"]).unwrap(), [2.5]);
    macro_rules! round_trip {
        ($($set:ident, $get:ident, $input:literal, $output:literal, [$($x:expr),*];)*) => {$(
            for x in [$($x),*] {
                inst.$set(&[($input, x)]).unwrap();
                inst.do_step(0.0, 0.5).unwrap();
                assert_eq!(inst.$get(&[$output]).unwrap(), [x], "{}", $input);
            }
        )*};
    }
    round_trip! {
        set_float32, get_float32, "Float32_input", "Float32_output", [f32::MIN_POSITIVE, f32::MAX, -0.1];
        set_int8, get_int8, "Int8_input", "Int8_output", [i8::MIN, i8::MAX];
        set_uint8, get_uint8, "UInt8_input", "UInt8_output", [u8::MIN, u8::MAX];
        set_int16, get_int16, "Int16_input", "Int16_output", [i16::MIN, i16::MAX];
        set_uint16, get_uint16, "UInt16_input", "UInt16_output", [u16::MIN, u16::MAX];
        set_uint32, get_uint32, "UInt32_input", "UInt32_output", [u32::MIN, u32::MAX];
        set_int64, get_int64, "Int64_input", "Int64_output", [i64::MIN, i64::MAX];
        set_uint64, get_uint64, "UInt64_input", "UInt64_output", [u64::MIN, u64::MAX];
    }
    for x in [i32::MIN, i32::MAX] {
        inst.set_int32(&[("Int32_input", x)]).unwrap();
        inst.do_step(0.0, 0.5).unwrap();
        assert_eq!(inst.int32("Int32_output").unwrap(), x);
    }
    // Binary: the start fed through, then values of 0 to 16 bytes; 17 is the FMU's to refuse.
    assert_eq!(
        inst.get_binary(&["Binary_output"]).unwrap(),
        [vec![0x0b, 0xad, 0xca, 0xfe]]
    );
    for bytes in [&[][..], &[0u8, 255, 1][..], &[7u8; 16][..]] {
        inst.set_binary(&[("Binary_input", bytes)]).unwrap();
        inst.do_step(0.0, 0.5).unwrap();
        assert_eq!(
            inst.get_binary(&["Binary_output"]).unwrap(),
            [bytes.to_vec()]
        );
    }
    let e = inst
        .set_binary(&[("Binary_input", &[0u8; 17][..])])
        .unwrap_err();
    assert!(e.to_string().contains("more than 16 bytes"), "{e}");
    // A value of another type, and another count of values, are the host's to refuse.
    let e = inst
        .set_uint8(&[("Int8_input", 1)])
        .unwrap_err()
        .to_string();
    assert!(e.contains("Int8") && e.contains("UInt8"), "{e}");
    let vr = fmu.value_reference("UInt64_input").unwrap();
    let e = inst
        .set_uint64_refs(&[vr], &[1, 2])
        .unwrap_err()
        .to_string();
    assert!(e.contains("fmi3SetUInt64"), "{e}");
}

#[test]
fn an_array_sized_by_a_structural_parameter_takes_its_size_from_configuration_mode() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = c_fmu::pack(dir.path(), "sized3.xml", env!("C_SIZED3"), "Sized");
    let fmu = Fmu3::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let y = fmu.value_reference("y").unwrap();
    let configured = |n: u64| {
        let inst = fmu
            .instantiate("sized", Interface::CoSimulation)
            .expect("instantiated");
        inst.enter_configuration_mode().unwrap();
        inst.set_uint64(&[("n", n)]).unwrap();
        inst.exit_configuration_mode().unwrap();
        inst
    };
    // Before any configuration: n's start, 3.
    let inst = fmu
        .instantiate("sized", Interface::CoSimulation)
        .expect("instantiated");
    assert_eq!(inst.dimensions("y").unwrap(), [3]);
    assert_eq!(inst.dimensions("n").unwrap(), Vec::<u64>::new());
    inst.initialize(0.0, Some(1.0)).unwrap();
    inst.do_step(0.0, 0.5).unwrap();
    assert_eq!(inst.get_float64(&["y"]).unwrap(), [0.5, 1.0, 1.5]);
    // n = 5 set in Configuration Mode: five values, each call counted against five.
    let inst = configured(5);
    assert_eq!(inst.dimensions("y").unwrap(), [5]);
    inst.initialize(0.0, Some(1.0)).unwrap();
    inst.do_step(0.0, 0.5).unwrap();
    assert_eq!(
        inst.get_float64(&["time", "y"]).unwrap(),
        [0.5, 0.5, 1.0, 1.5, 2.0, 2.5]
    );
    let mut three = [0.0; 3];
    let e = inst
        .get_float64_refs(&[y], &mut three)
        .unwrap_err()
        .to_string();
    assert!(e.contains("1 value reference stands for 5 values"), "{e}");
    // Another instance of the same FMU keeps the description's size.
    let other = fmu
        .instantiate("unconfigured", Interface::CoSimulation)
        .expect("instantiated");
    assert_eq!(other.dimensions("y").unwrap(), [3]);
    // The FMU's own refusals: n outside Configuration Mode, and a size it does not take.
    let e = other.set_uint64(&[("n", 4)]).unwrap_err().to_string();
    assert!(
        e.contains("n is a structural parameter, set only in Configuration Mode"),
        "{e}"
    );
    let inst = fmu
        .instantiate("too big", Interface::CoSimulation)
        .expect("instantiated");
    inst.enter_configuration_mode().unwrap();
    let e = inst.set_uint64(&[("n", 9)]).unwrap_err().to_string();
    assert!(e.contains("n = 9 is not 1 to 8"), "{e}");
}

#[test]
fn a_run_recording_every_numeric_and_boolean_output_allocates_nothing_per_step() {
    use fmu_host::simulation::{simulate3, Settings};
    let dir = tempfile::tempdir().expect("a temporary folder");
    let fmu = packed(dir.path());
    let outputs: Vec<String> = [
        "Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64",
        "UInt64", "Boolean",
    ]
    .iter()
    .map(|t| format!("{t}_output"))
    .collect();
    let run = |rows: u32| {
        let settings = Settings {
            stop_time: Some(1.0),
            output_interval: Some(1.0 / f64::from(rows)),
            outputs: outputs.clone(),
            ..Default::default()
        };
        let mut rows_recorded = 0;
        let counted = allocation_counter::measure(|| {
            rows_recorded = simulate3(&fmu, settings).expect("the run").time.len();
        });
        assert_eq!(rows_recorded, rows as usize + 1);
        counted.count_total
    };
    // The first run on this thread grows what later runs reuse.
    run(10);
    let (few, many) = (run(10), run(10_000));
    assert!(few > 0, "the counter counts");
    assert_eq!(
        few, many,
        "a run of 10 steps allocated {few} times, one of 10000 steps {many} times"
    );
}

#[test]
fn model_exchange_integrated_by_the_host_allocates_nothing_per_step() {
    use fmu_host::simulation::{simulate3, Settings};
    for name in ["VanDerPol", "BouncingBall"] {
        let path = fmu_host_tests::fmu_dir()
            .join("fmi3")
            .join(format!("{name}.fmu"));
        let fmu = Fmu3::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let run = |rows: u32| {
            let settings = Settings {
                stop_time: Some(3.0),
                output_interval: Some(3.0 / f64::from(rows)),
                interface: Some(Interface::ModelExchange),
                ..Default::default()
            };
            let (mut steps, mut events) = (0, 0);
            let counted = allocation_counter::measure(|| {
                let run = simulate3(&fmu, settings).expect("the run");
                (steps, events) = (run.steps, run.events);
            });
            (steps, events, counted.count_total)
        };
        run(10);
        let (few, many) = (run(10), run(1000));
        // A step each output point at least: the longer run takes many more steps, the same
        // events, and allocates as often.
        assert!(
            many.0 >= 1000 && many.0 > 2 * few.0,
            "{name}: {few:?} {many:?}"
        );
        assert_eq!(few.1, many.1, "{name}: the events");
        assert_eq!(
            few.2, many.2,
            "{name}: {} steps allocated {} times, {} steps {} times",
            few.0, few.2, many.0, many.2
        );
    }
}

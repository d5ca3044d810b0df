//! fmu-host's FMI 3.0 clock calls on an FMU this project's exporter does not write:
//! tests/c/clocks3.c (Model Exchange, a periodic input clock `tick` of tunable interval `period`
//! and shift `offset`, counted by `count`, and an output clock `third` at every `every`-th tick,
//! counted by `thirds`), compiled by the build script, with tests/c/clocks3.xml. The host asks
//! the interval and shift, activates the input clock at each of its ticks and reads the output
//! clock; the counts follow from the schedule; wrong calls are refused before the FMU sees them.
//! And Scheduled Execution (tests/c/scheduled3.c with tests/c/scheduled3.xml): the host activates
//! model partitions, the FMU's clock update callback reaches it, the countdown interval and the
//! output clock are read after it.

mod c_fmu;

use fmu_host::fmi3::{Fmu, IntervalQualifier};
use fmu_host::{Error, Interface};

fn ticker(dir: &std::path::Path) -> Fmu {
    let path = c_fmu::pack(dir, "clocks3.xml", env!("C_CLOCKS3"), "Ticker");
    Fmu::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_host_asks_the_schedule_and_activates_the_input_clock_at_each_tick() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let fmu = ticker(dir.path());
    let inst = fmu
        .instantiate("ticker", Interface::ModelExchange)
        .expect("instantiated");
    inst.initialize(0.0, Some(1.0))
        .expect("initialized, in Event Mode");
    let tick = fmu.value_reference("tick").unwrap();
    assert_eq!(
        inst.interval_decimal("tick").unwrap(),
        (0.1, IntervalQualifier::Changed)
    );
    assert_eq!(
        inst.get_interval_fraction_refs(&[tick]).unwrap(),
        [(100, 1000, IntervalQualifier::Unchanged)]
    );
    assert_eq!(inst.shift_decimal("tick").unwrap(), 0.05);
    assert_eq!(inst.get_shift_fraction_refs(&[tick]).unwrap(), [(50, 1000)]);
    inst.update_discrete_states().unwrap();
    inst.enter_continuous_time_mode().unwrap();
    // The schedule the FMU told: a tick at 0.05 + 0.1 k; every third one ticks `third`.
    for k in 0..10 {
        let t = 0.05 + 0.1 * f64::from(k);
        inst.set_time(t).unwrap();
        inst.enter_event_mode().unwrap();
        inst.set_clock(&[("tick", true)]).unwrap();
        assert!(inst.clock("tick").unwrap());
        let update = inst.update_discrete_states().unwrap();
        assert!(!update.discrete_states_need_update && update.next_event_time.is_none());
        assert_eq!(inst.int32("count").unwrap(), k + 1, "at {t}");
        assert_eq!(inst.clock("third").unwrap(), (k + 1) % 3 == 0, "at {t}");
        assert_eq!(inst.int32("thirds").unwrap(), (k + 1) / 3, "at {t}");
        inst.enter_continuous_time_mode().unwrap();
    }
    // An event without the tick counts nothing; a new period is a changed interval.
    inst.enter_event_mode().unwrap();
    inst.set_float64(&[("period", 0.25)]).unwrap();
    inst.update_discrete_states().unwrap();
    assert_eq!(inst.int32("count").unwrap(), 10);
    assert!(!inst.clock("third").unwrap());
    assert_eq!(
        inst.interval_decimal("tick").unwrap(),
        (0.25, IntervalQualifier::Changed)
    );
}

#[test]
fn wrong_clock_calls_are_refused_by_the_host_and_the_fmus_refusals_carry_its_line() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let fmu = ticker(dir.path());
    let inst = fmu
        .instantiate("ticker", Interface::ModelExchange)
        .expect("instantiated");
    inst.initialize(0.0, Some(1.0)).expect("initialized");
    let tick = fmu.value_reference("tick").unwrap();
    let e = inst.clock("count").unwrap_err();
    assert_eq!(e.to_string(), "count is an Int32 variable, not a Clock one");
    let e = inst.get_clock_refs(&[99]).unwrap_err();
    assert!(
        matches!(
            e,
            Error::UnknownReference {
                value_reference: 99,
                ..
            }
        ),
        "{e}"
    );
    let e = inst.set_clock_refs(&[tick], &[true, false]).unwrap_err();
    assert!(matches!(e, Error::LengthMismatch { .. }), "{e}");
    let e = inst.get_interval_decimal_refs(&[4]).unwrap_err();
    assert!(
        matches!(
            e,
            Error::UnknownReference {
                value_reference: 4,
                ..
            }
        ),
        "{e}"
    );
    // The FMU's own refusals: an interval it tells and does not take, a clock set outside Event
    // Mode.
    let e = inst.set_interval_decimal_refs(&[tick], &[0.5]).unwrap_err();
    assert!(
        e.to_string()
            .contains("fmi3SetIntervalDecimal returned Error")
            && e.to_string()
                .contains("tick's interval is set by its parameter period"),
        "{e}"
    );
    inst.update_discrete_states().unwrap();
    inst.enter_continuous_time_mode().unwrap();
    let e = inst.set_clock(&[("tick", true)]).unwrap_err();
    assert!(
        e.to_string().contains("a clock is set in Event Mode"),
        "{e}"
    );
}

#[test]
fn scheduled_execution_activates_partitions_and_hears_the_clock_update() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = c_fmu::pack(
        dir.path(),
        "scheduled3.xml",
        env!("C_SCHEDULED3"),
        "Partitions",
    );
    let fmu = Fmu::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let Err(e) = fmu.instantiate("partitions", Interface::CoSimulation) else {
        panic!("an instance of an interface the FMU does not have");
    };
    let e = e.to_string();
    assert!(
        e.contains("Partitions has no Co-Simulation interface"),
        "{e}"
    );
    let inst = fmu
        .instantiate("partitions", Interface::ScheduledExecution)
        .expect("instantiated");
    inst.initialize(0.0, Some(1.0)).expect("initialized");
    let vr = |name: &str| fmu.value_reference(name).unwrap();
    let (fast, later, done) = (vr("fast"), vr("later"), vr("done"));
    for k in 0..3 {
        inst.activate_model_partition(fast, 0.05 + 0.1 * f64::from(k))
            .unwrap();
        assert!(!inst.clock_update_requested(), "tick {k}");
    }
    // The fourth tick sets the countdown clock and calls the clock update callback.
    inst.activate_model_partition(fast, 0.35).unwrap();
    assert!(inst.clock_update_requested());
    assert!(!inst.clock_update_requested(), "asked once, cleared");
    assert_eq!(
        inst.get_interval_decimal_refs(&[later]).unwrap(),
        [(0.02, IntervalQualifier::Changed)]
    );
    inst.activate_model_partition(later, 0.37).unwrap();
    assert!(inst.clock_update_requested());
    assert_eq!(inst.get_clock_refs(&[done]).unwrap(), [true]);
    assert_eq!(inst.int32("fast_ticks").unwrap(), 4);
    assert_eq!(inst.int32("later_ticks").unwrap(), 1);
    assert_eq!(inst.float64("at").unwrap(), 0.37);
    // Only a Clock has a partition; the FMU refuses a clock without one.
    let e = inst
        .activate_model_partition(vr("fast_ticks"), 0.4)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("Partitions has no Clock variable with value reference 10"),
        "{e}"
    );
    let e = inst
        .activate_model_partition(done, 0.4)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not an input clock with a partition"), "{e}");
    inst.terminate().unwrap();
}

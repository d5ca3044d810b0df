//! A derived model whose equations depend on the time: its field of causality independent follows
//! the FMU's time in both interfaces, inside the built-in solver's steps too, its outputs follow
//! the time, and an event indicator on the time makes a time event.

use fmu_export::derive::Continuous;
use fmu_export::instance::Instance;
use fmu_export::logging::{LogSink, Logger, Status};
use fmu_export::state_machine::Interface;
use fmu_export::FmuModel;
use serde::{Deserialize, Serialize};

/// der(x) = cos(w t), and x jumps by 1 at t = 1 s
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
#[fmu(tolerance = 1e-10, event_indicators = 1)]
pub struct Driven {
    /// The state
    #[variable(causality = output, state, unit = "1")]
    x: f64,
    /// The time
    #[variable(causality = independent, unit = "s")]
    time: f64,
    /// The phase of the drive, w t
    #[variable(causality = output, unit = "rad")]
    phase: f64,
    /// Angular frequency of the drive
    #[variable(causality = parameter, variability = tunable, unit = "rad/s", start = 3.0)]
    w: f64,
    /// Period of the drive, 2 pi / w
    #[variable(causality = calculated_parameter, variability = tunable, unit = "s")]
    period: f64,
    /// The jump at t = 1 s happened.
    kicked: bool,
}

impl Continuous for Driven {
    fn derivatives(&self, der: &mut [f64]) {
        der[0] = (self.w * self.time).cos();
    }
    fn outputs(&mut self) {
        self.phase = self.w * self.time;
        self.period = std::f64::consts::TAU / self.w;
    }
    fn event_indicators(&self, z: &mut [f64]) {
        z[0] = self.time - 1.0;
    }
    fn on_event(&mut self, _time: f64) -> bool {
        let kick = self.time >= 1.0 && !self.kicked;
        if kick {
            self.kicked = true;
            self.x += 1.0;
        }
        kick
    }
}

struct Quiet;
impl LogSink for Quiet {
    fn emit(&self, _: Status, _: &str, _: &str) {}
}

fn instance(interface: Interface) -> Instance<Driven> {
    let mut i = Instance::new(Logger::new(Box::new(Quiet), false), None, interface).unwrap();
    i.setup_experiment(None, 0.5, None).unwrap();
    i.enter_initialization().unwrap();
    i.exit_initialization().unwrap();
    i
}

/// (x, time, phase, der(x)): value references 0, 1, 2 and 5 (w is 3, period 4; the der rows come
/// last).
fn reals(i: &mut Instance<Driven>) -> [f64; 4] {
    let mut out = [0.0; 4];
    i.get_real(&[0, 1, 2, 5], &mut out).unwrap();
    out
}

#[test]
fn a_calculated_parameter_follows_the_parameters() {
    let md = fmu_export::describe::description_xml::<Driven>().unwrap();
    assert!(md.contains(r#"name="period""#) && md.contains(r#"causality="calculatedParameter""#));
    let mut i = instance(Interface::CoSimulation);
    let mut period = [0.0];
    i.get_real(&[4], &mut period).unwrap();
    assert_eq!(period[0], std::f64::consts::TAU / 3.0);
    // A tunable parameter set between steps: the period follows at once.
    i.do_step(0.5, 0.1).unwrap();
    i.set_real(&[3], &[2.0]).unwrap();
    i.get_real(&[4], &mut period).unwrap();
    assert_eq!(period[0], std::f64::consts::PI);
}

#[test]
fn the_time_is_a_variable_of_causality_independent() {
    let md = fmu_export::describe::description_xml::<Driven>().unwrap();
    assert!(
        md.contains(r#"name="time""#) && md.contains(r#"causality="independent""#),
        "{md}"
    );
}

#[test]
fn co_simulation_integrates_a_right_hand_side_that_depends_on_the_time() {
    let w = 3.0_f64;
    let mut i = instance(Interface::CoSimulation);
    assert_eq!(reals(&mut i)[1], 0.5);
    // From t = 0.5 with x = 0: x(t) = (sin(w t) - sin(w / 2)) / w, plus 1 after t = 1 s (inside
    // the step from 0.95 s, where the solver locates the indicator's crossing).
    for k in 0..20 {
        i.do_step(0.5 + 0.15 * k as f64, 0.15).unwrap();
    }
    let [x, time, phase, der_x] = reals(&mut i);
    let t = 3.5_f64;
    assert!((time - t).abs() < 1e-14, "{time}");
    let exact = ((w * t).sin() - (w * 0.5).sin()) / w + 1.0;
    assert!((x - exact).abs() < 1e-9, "{x} vs {exact}");
    assert!((phase - w * t).abs() < 1e-12);
    assert!(
        (der_x - (w * t).cos()).abs() < 1e-12,
        "{der_x} vs {}",
        (w * t).cos()
    );
}

#[test]
fn model_exchange_evaluates_at_the_time_the_host_sets() {
    let mut i = instance(Interface::ModelExchange);
    i.new_discrete_states().unwrap();
    i.enter_continuous_time_mode().unwrap();
    for t in [0.5, 1.25, 7.0] {
        i.set_time(t).unwrap();
        let mut der = [0.0];
        i.get_derivatives(&mut der).unwrap();
        assert_eq!(der[0], (3.0 * t).cos());
        let [_, time, phase, _] = reals(&mut i);
        assert_eq!((time, phase), (t, 3.0 * t));
    }
}

/// In FMI 3.0 the table's own independent variable is the FMU's: no second `time` is added,
/// reference 0 is no variable, and the rows keep their references (row + 1).
#[test]
fn fmi3_keeps_the_tables_own_independent_variable() {
    let d2 = fmu_export::describe::describe::<Driven>().unwrap();
    let d3 = fmu_export::describe::describe3::<Driven>(&d2).unwrap();
    let vars: Vec<_> = d3
        .model_variables
        .variables
        .iter()
        .map(|v| v.common())
        .collect();
    let independent: Vec<_> = d3
        .model_variables
        .variables
        .iter()
        .filter(|v| match v {
            model_description::fmi3::Variable3::Float64(f) => {
                f.causality == Some(fmu_export::Causality::Independent)
            }
            _ => false,
        })
        .map(|v| (v.common().name, v.common().value_reference))
        .collect();
    assert_eq!(independent, [("time", 2)]);
    assert_eq!(vars[0].name, "x");
    assert_eq!(vars.last().map(|v| v.name), Some("event_indicator_1"));

    let mut i = instance(Interface::CoSimulation);
    i.standard = fmu_export::state_machine::Standard::Fmi3;
    let mut t = [0.0];
    i.get_real(&[2], &mut t).unwrap();
    assert_eq!(t[0], 0.5);
    assert_eq!(
        i.get_real(&[0], &mut t).unwrap_err(),
        "unknown Float64 value reference 0"
    );
    // The event indicator (after the six rows: reference 7) reads as a variable: t - 1.
    assert_eq!(vars.last().map(|v| v.value_reference), Some(7));
    let mut z = [0.0];
    i.get_real(&[7], &mut z).unwrap();
    assert_eq!(z[0], -0.5);
    assert!(i
        .set_real(&[7], &[0.0])
        .unwrap_err()
        .contains("event indicator 1"));
    assert!(i
        .get_integer(&[0], &mut [0])
        .unwrap_err()
        .contains("unknown Int32 value reference 0"));
}

/// der(x) = 1 with a time event at `at`, where the model notes the instant it was called at and
/// x there; `stuck`: its event handling forgets to move the instant on (an author's bug).
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
#[fmu(tolerance = 1e-10)]
pub struct Scheduled {
    /// The state
    #[variable(causality = output, state, unit = "s")]
    x: f64,
    /// The instant of the time event
    #[variable(causality = parameter, unit = "s", start = 0.3)]
    at: f64,
    /// Its event handling does not move the instant on.
    #[variable(causality = parameter)]
    stuck: bool,
    /// The instant `on_event` was called at for the time event, and x there
    seen: Option<(f64, f64)>,
}

impl Continuous for Scheduled {
    fn derivatives(&self, der: &mut [f64]) {
        der[0] = 1.0;
    }
    fn next_time_event(&self, _time: f64) -> Option<f64> {
        (self.seen.is_none() || self.stuck).then_some(self.at)
    }
    fn on_event(&mut self, time: f64) -> bool {
        let due = time >= self.at && self.seen.is_none();
        if due {
            self.seen = Some((time, self.x));
        }
        due
    }
}

fn scheduled(interface: Interface, stuck: bool) -> Instance<Scheduled> {
    let mut i = Instance::new(Logger::new(Box::new(Quiet), false), None, interface).unwrap();
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization().unwrap();
    i.set_boolean(&[0], &[stuck]).unwrap();
    i.exit_initialization().unwrap();
    i
}

#[test]
fn co_simulation_lands_on_a_time_event_inside_a_step() {
    let mut i = scheduled(Interface::CoSimulation, false);
    i.do_step(0.0, 0.25).unwrap();
    assert_eq!(i.model().seen, None);
    i.do_step(0.25, 0.25).unwrap();
    // At the instant itself, not at the step's end or a solver's point near it: x = t there.
    let (time, x) = i.model().seen.unwrap();
    assert_eq!(time, 0.3);
    assert!((x - 0.3).abs() < 1e-15, "{x}");
}

#[test]
fn model_exchange_reports_the_next_time_event() {
    let mut i = scheduled(Interface::ModelExchange, false);
    assert_eq!(i.new_discrete_states().unwrap().next_event_time, Some(0.3));
    i.enter_continuous_time_mode().unwrap();
    i.set_time(0.3).unwrap();
    i.enter_event_mode().unwrap();
    let after = i.new_discrete_states().unwrap();
    assert_eq!(after.next_event_time, None);
    assert!(after.values_changed);
    assert_eq!(i.model().seen.map(|s| s.0), Some(0.3));
}

#[test]
fn a_time_event_that_is_not_moved_on_is_refused_in_both_interfaces() {
    let rule = "a time event must be a finite instant later than the present one";
    let mut i = scheduled(Interface::CoSimulation, true);
    let e = i.do_step(0.0, 0.5).unwrap_err();
    assert!(
        e.contains("the model's next time event is at t = 0.3, given at t = 0.3")
            && e.contains(rule),
        "{e}"
    );
    let mut i = scheduled(Interface::ModelExchange, true);
    i.new_discrete_states().unwrap();
    i.enter_continuous_time_mode().unwrap();
    i.set_time(0.3).unwrap();
    i.enter_event_mode().unwrap();
    let e = i.new_discrete_states().unwrap_err();
    assert!(e.contains(rule) && e.contains("state Error"), "{e}");
    assert_eq!(i.state, fmu_export::state_machine::State::Error);
}

//! A derived model whose start contradicts its mode starts from the same state in both
//! interfaces: Co-Simulation runs the event iteration at the end of initialization, as a Model
//! Exchange host does through fmi2NewDiscreteStates; a model that never settles is refused in
//! both.

use fmu_export::derive::Continuous;
use fmu_export::instance::Instance;
use fmu_export::logging::{LogSink, Logger, Status};
use fmu_export::model::MAX_EVENT_ITERATIONS;
use fmu_export::state_machine::{Interface, State};
use fmu_export::FmuModel;
use serde::{Deserialize, Serialize};

/// A heated mass with a two-level thermostat: C der(T) = P heater_on - G (T - T_amb)
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
#[fmu(event_indicators = 1)]
pub struct Heated {
    /// Temperature
    #[variable(causality = output, state, unit = "1", start = 300.0)]
    t: f64,
    /// The heater is on
    #[variable(causality = output, variability = discrete, initial = exact, start = true)]
    heater_on: bool,
    /// The heater switches off at or above this temperature
    #[variable(causality = parameter, unit = "1", start = 295.0)]
    t_off: f64,
    /// The heater switches on at or below this temperature
    #[variable(causality = parameter, unit = "1", start = 290.0)]
    t_on: f64,
    /// How many passes of on_event changed something (not a variable)
    passes: u32,
}

impl Continuous for Heated {
    fn derivatives(&self, der: &mut [f64]) {
        let power = if self.heater_on { 30.0 } else { 0.0 };
        der[0] = power - (self.t - 280.0);
    }
    fn event_indicators(&self, z: &mut [f64]) {
        z[0] = if self.heater_on {
            self.t_off - self.t
        } else {
            self.t - self.t_on
        };
    }
    fn on_event(&mut self, _time: f64) -> bool {
        let switch = if self.heater_on {
            self.t >= self.t_off
        } else {
            self.t <= self.t_on
        };
        if switch {
            self.heater_on = !self.heater_on;
            self.passes += 1;
        }
        switch
    }
}

struct Quiet;
impl LogSink for Quiet {
    fn emit(&self, _: Status, _: &str, _: &str) {}
}

/// Value references: t 0, heater_on 0 (Boolean), t_off 1, t_on 2.
fn started(interface: Interface, t0: f64, heater_on: bool, band: (f64, f64)) -> Instance<Heated> {
    let mut i = Instance::new(Logger::new(Box::new(Quiet), false), None, interface).unwrap();
    i.set_real(&[0, 1, 2], &[t0, band.0, band.1]).unwrap();
    i.set_boolean(&[0], &[heater_on]).unwrap();
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization().unwrap();
    i
}

fn heater(i: &mut Instance<Heated>) -> bool {
    let mut on = [false];
    i.get_boolean(&[0], &mut on).unwrap();
    on[0]
}

#[test]
fn a_start_that_contradicts_the_mode_is_settled_alike_in_both_interfaces() {
    // Above the switch-off level with the heater on: off at t = 0, in Co-Simulation at the end
    // of initialization, in Model Exchange at the host's first fmi2NewDiscreteStates.
    let mut cs = started(Interface::CoSimulation, 300.0, true, (295.0, 290.0));
    cs.exit_initialization().unwrap();
    assert!(!heater(&mut cs));
    let mut me = started(Interface::ModelExchange, 300.0, true, (295.0, 290.0));
    me.exit_initialization().unwrap();
    let event = me.new_discrete_states().unwrap();
    assert!(!heater(&mut me) && event.values_changed && !event.new_discrete_states_needed);
    // From there both cool alike: T = 280 + 20 exp(-t) while above 290 K.
    cs.do_step(0.0, 0.5).unwrap();
    let mut t = [0.0];
    cs.get_real(&[0], &mut t).unwrap();
    let exact = 280.0 + 20.0 * (-0.5_f64).exp();
    assert!((t[0] - exact).abs() < 1e-6, "{} vs {exact}", t[0]);
}

#[test]
fn a_start_that_agrees_with_the_mode_is_left_as_it_is() {
    for interface in [Interface::CoSimulation, Interface::ModelExchange] {
        let mut i = started(interface, 285.0, true, (295.0, 290.0));
        i.exit_initialization().unwrap();
        if interface == Interface::ModelExchange {
            let event = i.new_discrete_states().unwrap();
            assert!(!event.values_changed);
        }
        assert!(heater(&mut i), "{interface:?}");
    }
}

#[test]
fn a_model_that_never_settles_is_refused_in_both_interfaces() {
    // The band the wrong way round: at 292 K the heater is to be both off (>= 291) and on
    // (<= 293).
    for interface in [Interface::CoSimulation, Interface::ModelExchange] {
        let mut i = started(interface, 292.0, true, (291.0, 293.0));
        let refusal = match interface {
            Interface::CoSimulation => i.exit_initialization().unwrap_err(),
            Interface::ModelExchange => {
                i.exit_initialization().unwrap();
                i.new_discrete_states().unwrap_err()
            }
        };
        assert!(
            refusal.contains("t = 0 does not settle")
                && refusal.contains(&format!("each of its {MAX_EVENT_ITERATIONS} passes"))
                && refusal.contains("state Error"),
            "{refusal}"
        );
        assert_eq!(i.state, State::Error);
    }
}

#[test]
fn each_pass_that_changes_something_counts_and_a_quiet_one_ends_the_iteration() {
    let mut m = Heated::instantiate(None).unwrap();
    assert!(fmu_export::model::settle_events(0.0, || m.event_update(0.0)).unwrap());
    assert_eq!(m.passes, 1);
    assert!(!fmu_export::model::settle_events(0.0, || m.event_update(0.0)).unwrap());
    assert_eq!(m.passes, 1);
}

#[test]
fn a_derived_model_reads_no_resources_so_instantiation_looks_none_up() {
    const { assert!(!<Heated as FmuModel>::READS_RESOURCES) };
    // The host's folder exists, and the model gets None all the same: its instantiate starts
    // from Default and never opens a file.
    let existing = std::env::temp_dir();
    assert_eq!(fmu_export::resources::folder::<Heated>(existing), None);
}

//! A set call of several continuous inputs (a host's per-step inputs) is all or nothing: a value
//! refused by its checks sets none, and one refused by the model's own setter after others went in
//! puts those back, in both interfaces.

use fmu_export::bytes::{Reader, Writer};
use fmu_export::instance::Instance;
use fmu_export::logging::{LogSink, Logger, Status};
use fmu_export::state_machine::Interface;
use fmu_export::{
    Capabilities, Experiment, FmuModel, ModelError, ModelInfo, ModelResult, Once, Variable,
};
use std::path::Path;

/// Two inputs; the flow's setter refuses a negative value (no bound declares it: only the setter
/// knows).
#[derive(Clone, Debug)]
struct Valve {
    /// Pressure, Pa.
    pressure: f64,
    /// Flow, m3/s.
    flow: f64,
}

impl FmuModel for Valve {
    fn info() -> &'static ModelInfo<Self> {
        static INFO: Once<ModelInfo<Valve>> = Once::new();
        INFO.get_or_init(|| ModelInfo {
            model_name: "Valve",
            model_identifier: "Valve",
            description: "Two inputs, one with a setter that refuses",
            author: "zener-fmu contributors",
            version: "0.1.0",
            default_experiment: Experiment {
                start_time: 0.0,
                stop_time: 1.0,
                step_size: 0.1,
                tolerance: None,
            },
            variables: vec![
                Variable::real_input(
                    "pressure",
                    "Pressure",
                    "Pa",
                    1.0,
                    |m: &Valve| m.pressure,
                    |m: &mut Valve, v| {
                        m.pressure = v;
                        Ok(())
                    },
                ),
                Variable::real_input(
                    "flow",
                    "Flow, not negative",
                    "m3/s",
                    2.0,
                    |m: &Valve| m.flow,
                    |m: &mut Valve, v| {
                        if v < 0.0 {
                            return Err(ModelError(format!("flow = {v} is invalid: must be >= 0")));
                        }
                        m.flow = v;
                        Ok(())
                    },
                ),
            ],
            documentation_html: "",
            capabilities: Capabilities {
                event_indicators: 0,
                directional_derivatives: false,
                interpolates_inputs: false,
                output_derivatives: false,
                solver_statistics: false,
            },
            derived: Default::default(),
        })
    }

    fn instantiate(_resources: Option<&Path>) -> ModelResult<Self> {
        Ok(Valve {
            pressure: 1.0,
            flow: 2.0,
        })
    }

    fn update(&mut self) -> ModelResult {
        Ok(())
    }

    fn do_step(&mut self, _time: f64, _step: f64, _input_rates: &[f64]) -> ModelResult {
        Ok(())
    }

    fn save(&self, out: &mut Writer) {
        out.f64(self.pressure);
        out.f64(self.flow);
    }

    fn restore(r: &mut Reader<'_>, resources: Option<&Path>) -> ModelResult<Self> {
        let mut m = Self::instantiate(resources)?;
        m.pressure = r.f64()?;
        m.flow = r.f64()?;
        Ok(m)
    }
}

struct Quiet;
impl LogSink for Quiet {
    fn emit(&self, _: Status, _: &str, _: &str) {}
}

#[test]
fn a_refused_input_sets_none_of_its_call() {
    for interface in [Interface::CoSimulation, Interface::ModelExchange] {
        let mut i: Instance<Valve> =
            Instance::new(Logger::new(Box::new(Quiet), false), None, interface).unwrap();
        i.setup_experiment(None, 0.0, None).unwrap();
        i.enter_initialization().unwrap();
        i.exit_initialization().unwrap();
        if interface == Interface::ModelExchange {
            i.enter_continuous_time_mode().unwrap();
        }
        let read = |i: &mut Instance<Valve>| {
            let mut out = [0.0; 2];
            i.get_real(&[0, 1], &mut out).unwrap();
            out
        };
        // Refused by the checks: nothing applied.
        let e = i.set_real(&[0, 1], &[5.0, f64::NAN]).unwrap_err();
        assert!(e.contains("'flow' = NaN is invalid"), "{e}");
        assert_eq!(read(&mut i), [1.0, 2.0]);
        // Refused by the setter after the pressure went in: the pressure is put back.
        let e = i.set_real(&[0, 1], &[5.0, -1.0]).unwrap_err();
        assert_eq!(e, "flow = -1 is invalid: must be >= 0");
        assert_eq!(read(&mut i), [1.0, 2.0], "{interface:?}");
        let e = i.set_real(&[0, 0, 1], &[5.0, 6.0, -1.0]).unwrap_err();
        assert!(e.starts_with("flow = -1"), "{e}");
        assert_eq!(read(&mut i), [1.0, 2.0], "{interface:?}");
        // Accepted: both in.
        i.set_real(&[1, 0], &[3.0, 4.0]).unwrap();
        assert_eq!(read(&mut i), [4.0, 3.0]);
    }
}

#[test]
fn a_model_that_reads_resources_gets_the_hosts_folder_where_it_exists() {
    const { assert!(<Valve as FmuModel>::READS_RESOURCES, "the trait's default") };
    let existing = std::env::temp_dir();
    assert_eq!(
        fmu_export::resources::folder::<Valve>(existing.clone()),
        Some(existing.clone())
    );
    let missing = existing.join("no folder of fmu-export's input_sets test");
    assert_eq!(fmu_export::resources::folder::<Valve>(missing), None);
}

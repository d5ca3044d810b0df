//! A model that panics inside a step: the entry point returns fmi2Fatal with a log line instead of
//! unwinding into the host, the instance then refuses everything but fmi2FreeInstance, and other
//! instances are unaffected.

use fmu_export::abi;
use fmu_export::bytes::{Reader, Writer};
use fmu_export::instance::Instance;
use fmu_export::logging::{LogSink, Logger, Status};
use fmu_export::state_machine::Standard;
use fmu_export::{
    Causality, Experiment, FmuModel, ModelInfo, ModelResult, Value, Variability, Variable,
};
use std::path::Path;
use std::sync::{Arc, Mutex, OnceLock};

#[derive(Clone)]
struct Boom {
    armed: bool,
    y: f64,
}

impl FmuModel for Boom {
    fn info() -> &'static ModelInfo<Self> {
        static INFO: OnceLock<ModelInfo<Boom>> = OnceLock::new();
        INFO.get_or_init(|| ModelInfo {
            model_name: "Boom",
            model_identifier: "Boom",
            description: "panics in a step when armed",
            author: "tests",
            version: "1",
            default_experiment: Experiment {
                start_time: 0.0,
                stop_time: 1.0,
                step_size: 0.1,
                tolerance: None,
            },
            variables: vec![
                Variable {
                    name: "armed",
                    description: "panic in the next step",
                    causality: Causality::Parameter,
                    variability: Variability::Tunable,
                    initial: None,
                    value: Value::Boolean {
                        start: Some(false),
                        get: |m| m.armed,
                        set: Some(|m, v| {
                            m.armed = v;
                            Ok(())
                        }),
                    },
                    depends_on: &[],
                    derivative_of: None,
                },
                Variable {
                    name: "y",
                    description: "steps taken",
                    causality: Causality::Output,
                    variability: Variability::Continuous,
                    initial: None,
                    value: Value::Real {
                        unit: "1",
                        display_unit: None,
                        start: None,
                        min: None,
                        min_exclusive: false,
                        max: None,
                        nominal: None,
                        get: |m| m.y,
                        set: None,
                    },
                    depends_on: &[],
                    derivative_of: None,
                },
            ],
            documentation_html: "",
            capabilities: Default::default(),
            derived: Default::default(),
        })
    }
    fn instantiate(_: Option<&Path>) -> ModelResult<Self> {
        Ok(Boom {
            armed: false,
            y: 0.0,
        })
    }
    fn update(&mut self) -> ModelResult {
        Ok(())
    }
    fn do_step(&mut self, _: f64, _: f64, _: &[f64]) -> ModelResult {
        assert!(!self.armed, "boom");
        self.y += 1.0;
        Ok(())
    }
    fn save(&self, out: &mut Writer) {
        out.bool(self.armed);
        out.f64(self.y);
    }
    fn restore(r: &mut Reader<'_>, _: Option<&Path>) -> ModelResult<Self> {
        Ok(Boom {
            armed: r.bool()?,
            y: r.f64()?,
        })
    }
}

#[derive(Clone, Default)]
struct Capture(Arc<Mutex<Vec<(Status, String)>>>);

impl LogSink for Capture {
    fn emit(&self, status: Status, _category: &str, message: &str) {
        self.0.lock().unwrap().push((status, message.to_string()));
    }
}

fn new_instance(log: &Capture) -> abi::fmi2Component {
    let inst = Instance::<Boom>::new(
        Logger::new(Box::new(log.clone()), false),
        None,
        fmu_export::state_machine::Interface::CoSimulation,
    )
    .unwrap();
    Box::into_raw(Box::new(inst)).cast()
}

#[test]
fn a_panic_becomes_fatal_and_stays_inside() {
    let (log, other_log) = (Capture::default(), Capture::default());
    let (c, other) = (new_instance(&log), new_instance(&other_log));
    // SAFETY: both components come from `new_instance` and are freed once, at the end.
    unsafe {
        for comp in [c, other] {
            assert_eq!(
                abi::enter_initialization_mode::<Boom>(Standard::Fmi2, comp),
                Status::Ok
            );
            assert_eq!(
                abi::exit_initialization_mode::<Boom>(Standard::Fmi2, comp),
                Status::Ok
            );
        }
        let armed = 1;
        assert_eq!(
            abi::set_boolean::<Boom>(c, [0].as_ptr(), 1, &armed),
            Status::Ok
        );
        // The default panic hook prints to stderr; the test is about what the host sees.
        assert_eq!(abi::do_step::<Boom>(c, 0.0, 0.1, 1), Status::Fatal);
        let lines = log.0.lock().unwrap().clone();
        let (status, message) = lines.last().unwrap();
        assert_eq!(*status, Status::Fatal);
        assert!(
            message.contains("fmi2DoStep: internal error") && message.contains("boom"),
            "{message}"
        );
        assert_eq!(abi::do_step::<Boom>(c, 0.0, 0.1, 1), Status::Error);
        assert_eq!(abi::reset::<Boom>(Standard::Fmi2, c), Status::Error);
        assert!(log
            .0
            .lock()
            .unwrap()
            .last()
            .unwrap()
            .1
            .contains("only fmi2FreeInstance"));
        // The other instance goes on.
        assert_eq!(abi::do_step::<Boom>(other, 0.0, 0.1, 1), Status::Ok);
        abi::free_instance::<Boom>(c);
        abi::free_instance::<Boom>(other);
    }
    assert!(other_log.0.lock().unwrap().is_empty());
}

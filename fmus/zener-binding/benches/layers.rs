//! The per-step path of ZenerQuarterCar.fmu taken apart, one layer per benchmark (body free, road
//! held, 1 ms steps): the exact stepper (the product, the input check and the cached
//! discretization's lookup), the car's step (the finite-state check, the damper's branch), the binding's `FmuModel::do_step` (input rates), and the instance's `do_step` (the
//! time, stop-time and finiteness rules, the logging check, the time's update). fmi2DoStep through
//! the C ABI (`tests/benches/do_step.rs`) adds the entry point: NULL and state-mask checks and the
//! panic boundary. The differences of the medians are each layer's cost (docs/speed.md).
#![allow(missing_docs)] // criterion_group! generates undocumented public functions.

use criterion::{criterion_group, criterion_main, Criterion};
use fmu_core::{Configuration, ExactStepper, Input, Params, QuarterCar, State, StateSpace};
use fmu_export::instance::Instance;
use fmu_export::logging::{LogSink, Logger, Status};
use fmu_export::model::{BaseType, FmuModel, Value};
use fmu_export::state_machine::Interface;
use std::hint::black_box;
use zener_binding::ZenerQuarterCar;

struct Quiet;

impl LogSink for Quiet {
    fn emit(&self, _: Status, _: &str, _: &str) {}
}

/// The value reference of the Real variable `name`: its position among the Reals.
fn real_vr(name: &str) -> u32 {
    let vars = &ZenerQuarterCar::info().variables;
    let mut reals = vars
        .iter()
        .filter(|v| v.value.base_type() == BaseType::Real);
    reals.position(|v| v.name == name).expect("a Real variable") as u32
}

fn layers(c: &mut Criterion) {
    let h = 1e-3;
    let road = Input::new(0.01, 0.0);
    let mut stepper =
        ExactStepper::new(StateSpace::new(&Params::default(), Configuration::BodyFree));
    let mut x = State::zeros();
    c.bench_function("layer_1_exact_stepper", |b| {
        b.iter(|| {
            stepper
                .step_zoh(&mut x, black_box(h), black_box(&road))
                .expect("valid step");
            black_box(x[0])
        })
    });

    let mut car = QuarterCar::new(Params::default(), Configuration::BodyFree).expect("valid");
    c.bench_function("layer_2_quarter_car_step", |b| {
        b.iter(|| {
            car.step_zoh(black_box(h), black_box(&road))
                .expect("valid step");
            black_box(car.state()[0])
        })
    });

    let mut model = ZenerQuarterCar::instantiate(None).expect("starts");
    model.update().expect("valid defaults");
    let road_z = ZenerQuarterCar::info()
        .variables
        .iter()
        .find(|v| v.name == "road.z")
        .expect("road.z");
    if let Value::Real { set: Some(set), .. } = road_z.value {
        set(&mut model, 0.01).expect("a valid road");
    }
    c.bench_function("layer_3_model_do_step", |b| {
        b.iter(|| {
            model
                .do_step(0.0, black_box(h), &[0.0, 0.0])
                .expect("valid step");
            black_box(&model);
        })
    });

    let logger = Logger::new(Box::new(Quiet), false);
    let mut inst = Instance::<ZenerQuarterCar>::new(logger, None, Interface::CoSimulation)
        .expect("instantiates");
    inst.setup_experiment(None, 0.0, None).expect("valid");
    inst.enter_initialization().expect("valid");
    inst.exit_initialization().expect("valid");
    inst.set_real(&[real_vr("road.z")], &[0.01]).expect("valid");
    let mut t = 0.0;
    c.bench_function("layer_4_instance_do_step", |b| {
        b.iter(|| {
            inst.do_step(black_box(t), h).expect("valid step");
            t += h;
        })
    });
}

criterion_group!(benches, layers);
criterion_main!(benches);

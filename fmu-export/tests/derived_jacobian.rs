//! A derived stiff model that declares its exact partial derivatives
//! (`#[fmu(solver = radau5, directional_derivatives)]`): the derive names its states and their
//! derivatives for the solver, and Radau IIA builds its Jacobian from the author's
//! `partial_derivative`, reaching the closed form in Co-Simulation.

use fmu_export::derive::{Continuous, States};
use fmu_export::instance::Instance;
use fmu_export::logging::{LogSink, Logger, Status};
use fmu_export::state_machine::Interface;
use fmu_export::FmuModel;
use serde::{Deserialize, Serialize};
use std::cell::Cell;

/// Two coupled modes, one a hundred thousand times faster than the other: der(y) = A y
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
#[fmu(solver = radau5, directional_derivatives, stop_time = 1.0, step_size = 0.1)]
pub struct StiffPair {
    /// The first coordinate
    #[variable(causality = output, state, unit = "1", start = 1.0)]
    y0: f64,
    /// The second coordinate
    #[variable(causality = output, state, unit = "1", start = 0.0)]
    y1: f64,
    /// How many partial derivatives the solver asked for (not a variable)
    asked: Cell<u32>,
}

/// The diagonal and off-diagonal entries of A: eigenvalues -1 (along (1, 1)) and -1e5.
const P: f64 = (-1.0 - 1e5) / 2.0;
const Q: f64 = (-1.0 + 1e5) / 2.0;

impl Continuous for StiffPair {
    fn derivatives(&self, der: &mut [f64]) {
        der[0] = P * self.y0 + Q * self.y1;
        der[1] = Q * self.y0 + P * self.y1;
    }
    fn partial_derivative(&self, unknown: &str, known: &str) -> f64 {
        self.asked.set(self.asked.get() + 1);
        match (unknown, known) {
            ("der(y0)", "y0") | ("der(y1)", "y1") => P,
            ("der(y0)", "y1") | ("der(y1)", "y0") => Q,
            // The outputs are the states themselves.
            ("y0", "y0") | ("y1", "y1") => 1.0,
            ("y0", "y1") | ("y1", "y0") => 0.0,
            _ => f64::NAN,
        }
    }
}

struct Quiet;
impl LogSink for Quiet {
    fn emit(&self, _: Status, _: &str, _: &str) {}
}

#[test]
fn the_derive_names_the_pairs_the_solver_asks_for() {
    assert_eq!(StiffPair::STATE_NAMES, ["y0", "y1"]);
    assert_eq!(StiffPair::DERIVATIVE_NAMES, ["der(y0)", "der(y1)"]);
    const { assert!(StiffPair::EXACT_PARTIALS) };
}

#[test]
fn radau_reaches_the_closed_form_on_the_authors_jacobian() {
    let mut i: Instance<StiffPair> = Instance::new(
        Logger::new(Box::new(Quiet), false),
        None,
        Interface::CoSimulation,
    )
    .unwrap();
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization().unwrap();
    i.exit_initialization().unwrap();
    for k in 0..10 {
        i.do_step(k as f64 * 0.1, 0.1).unwrap();
    }
    let mut y = [0.0; 2];
    i.get_real(&[0, 1], &mut y).unwrap();
    // From (1, 0): half along each mode; the fast one is gone by t = 1.
    let slow = (-1.0_f64).exp() / 2.0;
    for got in y {
        assert!((got - slow).abs() < 1e-8 * slow, "{got} vs {slow}");
    }
    assert!(
        i.model().asked.get() >= 4,
        "the solver asked {} partial derivatives",
        i.model().asked.get()
    );
}

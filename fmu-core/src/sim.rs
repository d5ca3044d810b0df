//! A quarter car in time: parameters, configuration, state and its exact stepper.

use crate::model::{Input, Outputs, State, StateSpace};
use crate::params::{Configuration, ParamError, Params};
use crate::stepper::{ExactStepper, StepError};

/// One simulated quarter car, starting at rest in static equilibrium.
#[derive(Clone, Debug)]
pub struct QuarterCar {
    params: Params,
    config: Configuration,
    stepper: ExactStepper,
    x: State,
}

impl QuarterCar {
    /// A quarter car at rest; fails on invalid parameters.
    pub fn new(params: Params, config: Configuration) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(QuarterCar {
            params,
            config,
            stepper: ExactStepper::new(StateSpace::new(&params, config)),
            x: State::zeros(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The configuration.
    pub fn config(&self) -> Configuration {
        self.config
    }

    /// The linear model.
    pub fn model(&self) -> &StateSpace {
        self.stepper.model()
    }

    /// Changes the parameters, keeping the state; invalid ones are refused and change nothing.
    pub fn set_params(&mut self, params: Params) -> Result<(), ParamError> {
        params.validate()?;
        self.params = params;
        self.stepper
            .set_model(StateSpace::new(&params, self.config));
        Ok(())
    }

    /// The state `[x1, x1', x2, xb, xb']`.
    pub fn state(&self) -> &State {
        &self.x
    }

    /// Replaces the state.
    pub fn set_state(&mut self, x: State) {
        self.x = x;
    }

    /// Advances by `h` seconds with the road input `u0 + slope t` over the step.
    pub fn step(&mut self, h: f64, u0: &Input, slope: &Input) -> Result<(), StepError> {
        self.stepper.step(&mut self.x, h, u0, slope)
    }

    /// Advances by `h` seconds with the road input held at `u`.
    pub fn step_zoh(&mut self, h: f64, u: &Input) -> Result<(), StepError> {
        self.stepper.step_zoh(&mut self.x, h, u)
    }

    /// The outputs for the present state and road input `u`.
    pub fn outputs(&self, u: &Input) -> Outputs {
        self.model().outputs(&self.x, u)
    }
}

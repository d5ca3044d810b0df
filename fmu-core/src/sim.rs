//! A quarter car in time: parameters, configuration, state and its exact stepper.

use crate::contact::{Contacts, StopSide};
use crate::damper::DamperMap;
use crate::model::{Input, Output, Outputs, State, StateSpace};
use crate::params::{Configuration, ParamError, Params};
use crate::piecewise::{Damper, PiecewiseStepper, SWITCHES};
use crate::stepper::{ExactStepper, StepError};

/// One simulated quarter car, starting at rest in static equilibrium, with the linear shock absorber
/// `c_s` or, when built [`QuarterCar::with_map`], the nonlinear curves of a damper map; with
/// [`QuarterCar::with_contacts`], also a tyre that can lift and travel stops.
#[derive(Clone, Debug)]
pub struct QuarterCar {
    params: Params,
    config: Configuration,
    contacts: Contacts,
    stepper: ExactStepper,
    /// The stepper across switches, when the model has any (a map, lift-off, a stop in reach).
    piecewise: Option<PiecewiseStepper>,
    x: State,
}

impl QuarterCar {
    /// A quarter car at rest; fails on invalid parameters.
    pub fn new(params: Params, config: Configuration) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(QuarterCar {
            params,
            config,
            contacts: Contacts::default(),
            stepper: ExactStepper::new(StateSpace::new(&params, config)),
            piecewise: None,
            x: State::zeros(),
        })
    }

    /// A quarter car at rest whose shock absorber follows `map` (at its middle setting, 11); `c_s`
    /// is then only used by the linear model of [`QuarterCar::model`].
    pub fn with_map(
        params: Params,
        config: Configuration,
        map: DamperMap,
    ) -> Result<Self, ParamError> {
        Self::with_contacts(params, config, Some(map), Contacts::default())
    }

    /// A quarter car at rest with `contacts` (tyre lift-off, travel stops) and the shock absorber
    /// of `map` or, without one, the linear `c_s`; fails on invalid parameters or contacts.
    pub fn with_contacts(
        params: Params,
        config: Configuration,
        map: Option<DamperMap>,
        contacts: Contacts,
    ) -> Result<Self, ParamError> {
        contacts.validate()?;
        let mut car = QuarterCar::new(params, config)?;
        car.contacts = contacts;
        let damper = match map {
            Some(map) => Damper::Map(Box::new(map)),
            None if contacts.engaged() => Damper::Linear(params.c_s),
            None => return Ok(car),
        };
        car.piecewise = Some(PiecewiseStepper::with_contacts(
            &params, config, damper, contacts,
        ));
        Ok(car)
    }

    /// The map stepper, when the shock absorber follows a map.
    pub fn mapped(&self) -> Option<&PiecewiseStepper> {
        self.piecewise.as_ref().filter(|p| p.map().is_some())
    }

    /// The contacts.
    pub fn contacts(&self) -> &Contacts {
        &self.contacts
    }

    /// Selects the map's curve for `setting` (0..=22) from the next step on; the state is kept.
    /// Without a map there is nothing to select and this is an error.
    pub fn set_setting(&mut self, setting: usize) -> Result<(), StepError> {
        match &mut self.piecewise {
            Some(m) => m.set_setting(setting),
            None => Err(StepError::NoMap),
        }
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
        if let Some(p) = &mut self.piecewise {
            if p.map().is_none() {
                *p = PiecewiseStepper::with_contacts(
                    &params,
                    self.config,
                    Damper::Linear(params.c_s),
                    self.contacts,
                );
            }
        }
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

    /// Advances by `h` seconds with the road input `u0 + slope t` over the step (first-order hold).
    /// A step that would not end in a finite state is refused, and the state stays as it was.
    #[inline]
    pub fn step(&mut self, h: f64, u0: &Input, slope: &Input) -> Result<(), StepError> {
        let before = self.x;
        match &mut self.piecewise {
            Some(m) => m.step_ramp(&mut self.x, h, u0, slope),
            None => self.stepper.step(&mut self.x, h, u0, slope),
        }?;
        self.keep_finite(before, h)
    }

    /// Advances by `h` seconds with the road input held at `u`.
    #[inline]
    pub fn step_zoh(&mut self, h: f64, u: &Input) -> Result<(), StepError> {
        let before = self.x;
        match &mut self.piecewise {
            Some(m) => m.step(&mut self.x, h, u),
            None => self.stepper.step_zoh(&mut self.x, h, u),
        }?;
        self.keep_finite(before, h)
    }

    /// Puts `before` back when a step did not give a finite state. (Checking the new state before
    /// storing it, in the stepper, measured slower: 13 against 9 ns in exact_step.)
    #[inline]
    fn keep_finite(&mut self, before: State, h: f64) -> Result<(), StepError> {
        if self.x.iter().all(|v| v.is_finite()) {
            return Ok(());
        }
        self.x = before;
        Err(StepError::NotFinite(h))
    }

    /// `x'` at the present state with road input `u` (in the present piece of the damper map, if any).
    pub fn derivative(&self, u: &Input) -> State {
        match &self.piecewise {
            Some(m) => m.derivative(&self.x, u),
            None => self.model().derivative(&self.x, u),
        }
    }

    /// The exact Jacobians `A`, `B`, `C`, `D` at the present state and road input `u`: those of the
    /// linear model, or of the present piece.
    pub fn jacobian(&self, u: &Input) -> &StateSpace {
        match &self.piecewise {
            Some(m) => m.jacobian(&self.x, u),
            None => self.model(),
        }
    }

    /// The time derivatives of the outputs, `C x' + D u'`, with road input `u` and its rate `u_rate`.
    pub fn output_rates(&self, u: &Input, u_rate: &Input) -> Outputs {
        let j = self.jacobian(u);
        j.c * self.derivative(u) + j.d * u_rate
    }

    /// One output for the present state and road input `u`: bit for bit `outputs(u)[o]`.
    pub fn output(&self, o: Output, u: &Input) -> f64 {
        match &self.piecewise {
            Some(m) => m.output(o, &self.x, u),
            None => self.model().output(o, &self.x, u),
        }
    }

    /// The outputs for the present state and road input `u`.
    pub fn outputs(&self, u: &Input) -> Outputs {
        match &self.piecewise {
            Some(m) => m.outputs(&self.x, u),
            None => self.model().outputs(&self.x, u),
        }
    }

    /// The tyre's total load with road input `u`, N: the static load plus the dynamic tyre force
    /// (zero when airborne; negative where a tyre that cannot lift pulls).
    pub fn tyre_load(&self, u: &Input) -> f64 {
        self.contacts.static_load + self.output(Output::TyreForce, u)
    }

    /// Whether the tyre is on the road (always, for a tyre that cannot lift).
    pub fn in_contact(&self, u: &Input) -> bool {
        self.piecewise
            .as_ref()
            .is_none_or(|m| !m.mode(&self.x, u).airborne)
    }

    /// Whether the tyre was on the road and which stop was engaged at the end of the last step, as
    /// the step found them (no search, unlike [`QuarterCar::in_contact`]).
    pub fn last_step_ended(&self) -> (bool, StopSide) {
        self.piecewise.as_ref().map_or((true, StopSide::Free), |m| {
            let mode = m.last_mode();
            (!mode.airborne, mode.stop)
        })
    }

    /// Which stop, if any, the suspension is on.
    pub fn stop_side(&self, u: &Input) -> StopSide {
        self.piecewise
            .as_ref()
            .map_or(StopSide::Free, |m| m.mode(&self.x, u).stop)
    }

    /// The event indicators of [`PiecewiseStepper::switch_functions`] (constant 1 without switches).
    pub fn switch_functions(&self, u: &Input) -> [f64; SWITCHES] {
        self.piecewise
            .as_ref()
            .map_or([1.0; SWITCHES], |m| m.switch_functions(&self.x, u))
    }
}

//! The continuous-time side of an instance: Model Exchange (states, derivatives, event
//! indicators, events), directional derivatives, and the Co-Simulation input and output
//! derivatives. Every method checks its arguments completely before it changes anything.

use super::{CallResult, EventInfo, Instance};
use crate::describe::is_continuous_input;
use crate::model::{BaseType, FmuModel, Value, Variable};
use crate::state_machine::{Standard, State};
use model_description::Causality;

/// The one derivative order this exporter interpolates inputs with and differentiates outputs to.
const DERIVATIVE_ORDER: i32 = 1;

fn real_get<M>(v: &Variable<M>) -> fn(&M) -> f64 {
    match v.value {
        Value::Real { get, .. } => get,
        _ => unreachable!("states and derivatives are Reals (checked by describe::state_rows)"),
    }
}

impl<M: FmuModel> Instance<M> {
    fn check_count(&self, what: &str, n: usize, expected: usize) -> CallResult {
        if n != expected {
            return Err(format!("{what}: {n} values given, this FMU has {expected}"));
        }
        Ok(())
    }

    /// fmi2EnterEventMode.
    pub fn enter_event_mode(&mut self) -> CallResult {
        // What event mode changed at an earlier instant is no longer a value before this event.
        if !super::near(self.event_time, self.time) {
            self.before_event.clear();
        }
        self.state = State::EventMode;
        Ok(())
    }

    /// fmi2NewDiscreteStates: parameters or discrete inputs set in event mode take effect, and the
    /// model handles the event (it may reset its states: `valuesOfContinuousStatesChanged`). The
    /// whole event iteration runs inside this call, as at the end of a Co-Simulation
    /// initialization, so one call settles an event; one that does not settle leaves the instance
    /// in state Error. The model's next time event, when it has one, is the nextEventTime.
    pub fn new_discrete_states(&mut self) -> CallResult<EventInfo> {
        self.refresh()?;
        let changed = self.settle_events().map_err(|e| {
            self.state = State::Error;
            format!(
                "the event at t = {} failed: {e}; the instance is in state Error (Reset, \
                 SetFMUState or FreeInstance)",
                self.time
            )
        })?;
        let next = crate::model::next_time_event(self.time, self.model.next_time_event(self.time))
            .map_err(|e| {
                self.state = State::Error;
                format!("{e}; the instance is in state Error (Reset, SetFMUState or FreeInstance)")
            })?;
        Ok(EventInfo {
            values_changed: changed,
            next_event_time: next,
            ..EventInfo::default()
        })
    }

    /// fmi2EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self) -> CallResult {
        self.refresh()?;
        self.state = State::ContinuousTimeMode;
        Ok(())
    }

    /// fmi2CompletedIntegratorStep: no step event is ever asked for, and nothing terminates.
    pub fn completed_integrator_step(&mut self) -> CallResult<(bool, bool)> {
        Ok((false, false))
    }

    /// fmi2SetTime.
    pub fn set_time(&mut self, t: f64) -> CallResult {
        if !t.is_finite() {
            return Err(format!("time {t} must be finite"));
        }
        self.time = t;
        self.model.set_time(t);
        Ok(())
    }

    /// fmi2SetContinuousStates: all or nothing.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> CallResult {
        let rows = &self.derived.states;
        self.check_count("nx", x.len(), rows.len())?;
        let vars = Self::variables();
        for (&row, &value) in rows.iter().zip(x) {
            if !value.is_finite() {
                return Err(format!(
                    "state '{}' = {value} is invalid: must be finite",
                    vars[row].name
                ));
            }
        }
        self.solver.forget();
        for (slot, &row) in self.saved_states.iter_mut().zip(rows) {
            *slot = real_get(&vars[row])(&self.model);
        }
        for (k, (&row, &value)) in rows.iter().zip(x).enumerate() {
            let Value::Real { set: Some(set), .. } = vars[row].value else {
                unreachable!("states have setters (checked by describe::state_rows)");
            };
            if let Err(e) = set(&mut self.model, value) {
                // Put back the states already set.
                for (&r, &old) in rows.iter().zip(&self.saved_states).take(k) {
                    if let Value::Real { set: Some(set), .. } = vars[r].value {
                        // The old values were accepted before, so this cannot fail.
                        let _ = set(&mut self.model, old);
                    }
                }
                return Err(format!("state '{}' = {value} refused: {e}", vars[row].name));
            }
        }
        Ok(())
    }

    /// Reads the variables of `rows` into `out`, whose length must match.
    fn read_rows(&mut self, what: &str, rows: &'static [usize], out: &mut [f64]) -> CallResult {
        self.check_count(what, out.len(), rows.len())?;
        self.refresh()?;
        let vars = Self::variables();
        for (slot, &row) in out.iter_mut().zip(rows) {
            *slot = real_get(&vars[row])(&self.model);
        }
        Ok(())
    }

    /// fmi2GetContinuousStates.
    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> CallResult {
        let d = self.derived;
        self.read_rows("nx", &d.states, out)
    }

    /// fmi2GetDerivatives.
    pub fn get_derivatives(&mut self, out: &mut [f64]) -> CallResult {
        let d = self.derived;
        self.read_rows("nx", &d.derivatives, out)
    }

    /// fmi2GetNominalsOfContinuousStates: the states' `nominal` attributes (1 where none is given).
    pub fn get_nominals(&self, out: &mut [f64]) -> CallResult {
        let rows = &self.derived.states;
        self.check_count("nx", out.len(), rows.len())?;
        for (slot, &row) in out.iter_mut().zip(rows) {
            *slot = match Self::variables()[row].value {
                Value::Real { nominal, .. } => nominal.unwrap_or(1.0),
                _ => 1.0,
            };
        }
        Ok(())
    }

    /// fmi2GetEventIndicators.
    pub fn get_event_indicators(&mut self, out: &mut [f64]) -> CallResult {
        self.check_count("ni", out.len(), M::info().capabilities.event_indicators)?;
        self.refresh()?;
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = self.model.event_indicator(i);
        }
        Ok(())
    }

    /// The row of `vr` as a Real of the kind `allowed` accepts, or an error saying what it is.
    fn real_row(
        &self,
        vr: u32,
        role: &str,
        allowed: impl Fn(usize, &Variable<M>) -> bool,
    ) -> CallResult<usize> {
        let row = self.row_index(vr, BaseType::Real)?;
        let v = &Self::variables()[row];
        if !allowed(row, v) {
            return Err(format!(
                "'{}' ({} {vr}, {:?}) is not {role}",
                v.name,
                self.real_name(),
                v.causality
            ));
        }
        Ok(row)
    }

    /// fmi2GetDirectionalDerivative: `dv_unknown = J dv_known`, with `J` the exact partial
    /// derivatives of the unknowns (outputs, state derivatives) with respect to the knowns
    /// (continuous states, continuous Real inputs) at the present state and inputs.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> CallResult {
        if !M::info().capabilities.directional_derivatives {
            return Err("not supported: providesDirectionalDerivative is false".into());
        }
        let d = self.derived;
        let is_unknown = |row: usize, v: &Variable<M>| {
            v.causality == Causality::Output || d.derivatives.contains(&row)
        };
        let is_known =
            |row: usize, v: &Variable<M>| d.states.contains(&row) || is_continuous_input(v);
        // Check everything before the first value is written.
        for &vr in unknowns {
            self.real_row(vr, "an output or a state derivative", is_unknown)?;
        }
        for (&vr, &dv) in knowns.iter().zip(dv_known) {
            self.real_row(vr, "a continuous state or a continuous input", is_known)?;
            if !dv.is_finite() {
                let (seed, real) = match self.standard {
                    Standard::Fmi2 => ("dvKnown", "Real"),
                    Standard::Fmi3 => ("seed", "Float64"),
                };
                return Err(format!("{seed} {dv} for {real} {vr} must be finite"));
            }
        }
        self.refresh()?;
        for (slot, &u) in dv_unknown.iter_mut().zip(unknowns) {
            let ur = self.real_row(u, "", is_unknown)?;
            let mut sum = 0.0;
            for (&k, &dv) in knowns.iter().zip(dv_known) {
                let kr = self.real_row(k, "", is_known)?;
                sum += self.model.partial_derivative(ur, kr) * dv;
            }
            *slot = sum;
        }
        Ok(())
    }

    /// Checks derivative orders: only [`DERIVATIVE_ORDER`] is offered.
    fn check_order(&self, vr: u32, order: i32, what: &str) -> CallResult {
        if order != DERIVATIVE_ORDER {
            return Err(format!(
                "order {order} for {} {vr}: this FMU {what} of order {DERIVATIVE_ORDER} only",
                self.real_name()
            ));
        }
        Ok(())
    }

    /// fmi2SetRealInputDerivatives: the first time derivatives of continuous inputs at the
    /// present communication point, used by the next fmi2DoStep to ramp the inputs, and then
    /// cleared (a step without them holds the inputs). All or nothing.
    pub fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> CallResult {
        if !M::info().capabilities.interpolates_inputs {
            return Err("not supported: canInterpolateInputs is false".into());
        }
        let inputs = &self.derived.continuous_inputs;
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            self.real_row(vr, "a continuous input", |r, _| inputs.contains(&r))?;
            self.check_order(vr, order, "interpolates inputs with derivatives")?;
            if !value.is_finite() {
                return Err(format!(
                    "derivative {value} for {} {vr} must be finite",
                    self.real_name()
                ));
            }
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            let row = self.real_row(vr, "", |r, _| inputs.contains(&r))?;
            let k = inputs.iter().position(|&r| r == row).unwrap_or_default();
            self.input_rates[k] = value;
        }
        Ok(())
    }

    /// fmi2GetRealOutputDerivatives: the first time derivatives of outputs at the present
    /// communication point, with the inputs changing at the rates set for the next step (zero
    /// unless set since the last step).
    pub fn get_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        out: &mut [f64],
    ) -> CallResult {
        if !M::info().capabilities.output_derivatives {
            return Err("not supported: maxOutputDerivativeOrder is 0".into());
        }
        let is_output = |_: usize, v: &Variable<M>| {
            v.causality == Causality::Output
                && v.variability == model_description::Variability::Continuous
        };
        for (&vr, &order) in vrs.iter().zip(orders) {
            self.real_row(vr, "a continuous output", is_output)?;
            self.check_order(vr, order, "gives output derivatives")?;
        }
        self.refresh()?;
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            let row = self.real_row(vr, "", is_output)?;
            *slot = self.model.output_rate(row, &self.input_rates);
        }
        Ok(())
    }
}

//! Exact time stepping of the linear model.
//!
//! Over a step of length `h` with the input `u(t) = u0 + s t` (s = 0 is the zero-order hold, s given is
//! the first-order hold), the solution is `x(h) = Phi x0 + Gamma0 u0 + Gamma1 s` with
//! `Phi = e^{A h}`, `Gamma0 = int_0^h e^{A (h - t)} B dt`, `Gamma1 = int_0^h e^{A (h - t)} B t dt`.
//! All three are blocks of one matrix exponential of the augmented system
//! `[x, u, s]' = [[A, B, 0], [0, 0, I], [0, 0, 0]] [x, u, s]`, so the step is exact to rounding for any
//! `h`, also where the node's time constant is microseconds.

use crate::model::{Input, MatA, MatB, State, StateSpace, N_INPUTS, N_STATES};
use nalgebra::SMatrix;
use std::fmt;

const N_AUG: usize = N_STATES + 2 * N_INPUTS;

/// The discrete-time matrices of one step size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Discretization {
    /// Step size h, s.
    pub h: f64,
    /// State transition `e^{A h}`.
    pub phi: MatA,
    /// Response to an input held over the step.
    pub gamma0: MatB,
    /// Response to the input's slope over the step.
    pub gamma1: MatB,
}

impl Discretization {
    /// Computes the exact discretization of `ss` for step `h` (> 0, finite).
    pub fn new(ss: &StateSpace, h: f64) -> Self {
        let mut m = SMatrix::<f64, N_AUG, N_AUG>::zeros();
        m.fixed_view_mut::<N_STATES, N_STATES>(0, 0)
            .copy_from(&(ss.a * h));
        m.fixed_view_mut::<N_STATES, N_INPUTS>(0, N_STATES)
            .copy_from(&(ss.b * h));
        for i in 0..N_INPUTS {
            m[(N_STATES + i, N_STATES + N_INPUTS + i)] = h;
        }
        let e = m.exp();
        Discretization {
            h,
            phi: e.fixed_view::<N_STATES, N_STATES>(0, 0).into_owned(),
            gamma0: e.fixed_view::<N_STATES, N_INPUTS>(0, N_STATES).into_owned(),
            gamma1: e
                .fixed_view::<N_STATES, N_INPUTS>(0, N_STATES + N_INPUTS)
                .into_owned(),
        }
    }

    /// One step from `x` with input `u0` at the start of the step and slope `slope` (units per second).
    #[inline]
    pub fn advance(&self, x: &State, u0: &Input, slope: &Input) -> State {
        self.phi * x + self.gamma0 * u0 + self.gamma1 * slope
    }

    /// One zero-order-hold step: the input is held at `u` over the step.
    #[inline]
    pub fn advance_zoh(&self, x: &State, u: &Input) -> State {
        self.phi * x + self.gamma0 * u
    }
}

/// Why a step was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepError {
    /// The step size must be finite and > 0, s.
    StepSize(f64),
    /// A damper setting outside 0..=22.
    Setting(usize),
    /// A damper setting was selected, but the shock absorber is linear (no map).
    NoMap,
    /// The step of this size from this state does not give a finite state (a step far longer than
    /// any time constant can overflow the matrix exponential); the state was kept.
    NotFinite(f64),
    /// Input `index` (0 road displacement, 1 road velocity, then their slopes) must be finite.
    Input {
        /// Which input.
        index: usize,
        /// Its value.
        value: f64,
    },
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::StepSize(h) => {
                write!(f, "step size {h} s is invalid: must be finite and > 0")
            }
            StepError::Setting(s) => {
                write!(f, "damper setting {s} is invalid: must be from 0 to 22")
            }
            StepError::NoMap => {
                f.write_str("no damper map is in use, so there is no setting to select")
            }
            StepError::NotFinite(h) => write!(
                f,
                "a step of {h} s from this state does not give a finite state (it was kept): \
                 use shorter steps"
            ),
            StepError::Input { index, value } => {
                write!(f, "input {index} = {value} is invalid: must be finite")
            }
        }
    }
}

impl std::error::Error for StepError {}

/// Integrates one model exactly, caching the discretization for the last step size used.
#[derive(Clone, Debug)]
pub struct ExactStepper {
    ss: StateSpace,
    cache: Option<Discretization>,
}

impl ExactStepper {
    /// A stepper for `ss`; the discretization is built on the first step.
    pub fn new(ss: StateSpace) -> Self {
        ExactStepper { ss, cache: None }
    }

    /// The model being stepped.
    pub fn model(&self) -> &StateSpace {
        &self.ss
    }

    /// Replaces the model; the cached discretization is dropped.
    pub fn set_model(&mut self, ss: StateSpace) {
        if ss != self.ss {
            self.ss = ss;
            self.cache = None;
        }
    }

    /// The discretization for `h`, rebuilt only when `h` differs from the cached one.
    #[inline]
    pub fn discretization(&mut self, h: f64) -> Result<&Discretization, StepError> {
        check_step_size(h)?;
        match &self.cache {
            Some(d) if d.h == h => Ok(self.cache.as_ref().unwrap_or_else(|| unreachable!())),
            _ => Ok(self.rebuild(h)),
        }
    }

    /// Fills the cache for `h`: once per step size, off the per-step path (inlined, the
    /// exponential's frame cost every step 3 ns).
    #[cold]
    #[inline(never)]
    fn rebuild(&mut self, h: f64) -> &Discretization {
        self.cache.insert(Discretization::new(&self.ss, h))
    }

    /// Advances `x` by `h` with the input `u0 + slope t` (first-order hold).
    #[inline(never)]
    pub fn step(
        &mut self,
        x: &mut State,
        h: f64,
        u0: &Input,
        slope: &Input,
    ) -> Result<(), StepError> {
        check_finite(u0, 0)?;
        check_finite(slope, N_INPUTS)?;
        let d = self.discretization(h)?;
        *x = d.advance(x, u0, slope);
        Ok(())
    }

    /// Advances `x` by `h` with the input held at `u` (zero-order hold).
    // Never inlined, like `step`: as a function of its own the product reads `x` element by
    // element and writes the new state in place; inlined into a caller that holds the state in a
    // struct, LLVM loads pairs of elements that straddle the last step's stores, and the store
    // forwarding stall on the state's critical path costs more than the call (11.7 against 9.2 ns
    // in the exact_step benchmark, measured side by side).
    #[inline(never)]
    pub fn step_zoh(&mut self, x: &mut State, h: f64, u: &Input) -> Result<(), StepError> {
        check_finite(u, 0)?;
        let d = self.discretization(h)?;
        *x = d.advance_zoh(x, u);
        Ok(())
    }
}

/// Refuses a step size that is not finite and > 0.
#[inline]
pub(crate) fn check_step_size(h: f64) -> Result<(), StepError> {
    // Finite and > 0 in two comparisons (NaN fails both), cheaper than `is_finite()`'s bit test.
    if h > 0.0 && h <= f64::MAX {
        Ok(())
    } else {
        Err(StepError::StepSize(h))
    }
}

/// Refuses a non-finite input; `first` numbers the inputs in error messages.
#[inline]
pub(crate) fn check_finite(u: &Input, first: usize) -> Result<(), StepError> {
    match u.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(StepError::Input {
            index: first + i,
            value: u[i],
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Configuration, Params};

    #[test]
    fn cache_is_rebuilt_only_on_change() {
        let ss = StateSpace::new(&Params::default(), Configuration::BodyFree);
        let mut s = ExactStepper::new(ss);
        let d1 = *s.discretization(1e-3).unwrap();
        let d2 = *s.discretization(1e-3).unwrap();
        assert_eq!(d1, d2);
        let d3 = *s.discretization(2e-3).unwrap();
        assert_ne!(d1.phi, d3.phi);
        s.set_model(StateSpace::new(
            &Params::default().with_c_s(1000.0),
            Configuration::BodyFree,
        ));
        let d4 = *s.discretization(2e-3).unwrap();
        assert_ne!(d3.phi, d4.phi);
    }

    #[test]
    fn bad_step_and_input_are_refused_and_change_nothing() {
        let ss = StateSpace::new(&Params::default(), Configuration::BodyFree);
        let mut s = ExactStepper::new(ss);
        let mut x = State::new(0.01, 0.0, 0.0, 0.0, 0.0);
        let before = x;
        let u = Input::zeros();
        for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            let e = s.step(&mut x, h, &u, &u).unwrap_err();
            assert!(matches!(e, StepError::StepSize(v) if v.to_bits() == h.to_bits()));
        }
        let e = s
            .step(&mut x, 1e-3, &Input::new(0.0, f64::NAN), &u)
            .unwrap_err();
        assert!(matches!(e, StepError::Input { index: 1, .. }));
        let e = s
            .step(&mut x, 1e-3, &u, &Input::new(f64::INFINITY, 0.0))
            .unwrap_err();
        assert!(matches!(e, StepError::Input { index: 2, .. }));
        assert_eq!(x, before);
    }
}

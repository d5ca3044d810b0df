//! What `#[derive(FmuModel)]` builds on: the author's [`Continuous`] model, the built-in solver that
//! steps it for Co-Simulation, and FMU states through serde.
//!
//! ```
//! use fmu_export::derive::Continuous;
//! use fmu_export::{export_fmu, FmuModel};
//! use serde::{Deserialize, Serialize};
//!
//! /// der(x) = -k x, the Dahlquist test equation
//! #[derive(Clone, Serialize, Deserialize, FmuModel)]
//! #[fmu(stop_time = 10.0, step_size = 0.1)]
//! pub struct Dahlquist {
//!     /// The decaying quantity
//!     #[variable(causality = output, state, unit = "1")]
//!     x: f64,
//!     /// Its rate of decay
//!     #[variable(causality = parameter, variability = tunable, unit = "1/s")]
//!     k: f64,
//! }
//! impl Default for Dahlquist {
//!     fn default() -> Self {
//!         Dahlquist { x: 1.0, k: 1.0 }
//!     }
//! }
//! impl Continuous for Dahlquist {
//!     fn derivatives(&self, der: &mut [f64]) {
//!         der[0] = -self.k * self.x;
//!     }
//! }
//! export_fmu!(Dahlquist);
//! # fn main() {
//! #     use fmu_export::FmuModel as _;
//! #     assert_eq!(<Dahlquist as fmu_export::FmuModel>::info().variables.len(), 3);
//! # }
//! ```
//!
//! # Attributes
//! The guide, docs/export-your-own-model.md in this repository, has the reference with defaults
//! and what each capability costs. On the struct, `#[fmu(...)]`, each optional:
//! `model_identifier`, `name`, `version`, `author`, `start_time`, `stop_time`, `step_size` (the
//! default experiment), `tolerance` (the built-in solver's relative tolerance unless
//! fmi2SetupExperiment gives one; 1e-8), `solver = dopri5 | radau5` ([`Method`]),
//! `event_indicators = N`, `stepper = builtin | own` (`own`:
//! the model implements [`OwnStepper`]), `directional_derivatives` (the author's
//! [`Continuous::partial_derivative`] is exact). The struct's doc comment is the FMU's description.
//!
//! On a field, `#[variable(...)]`: `causality = parameter | calculated_parameter | input | output |
//! local | independent` (required; `independent`: the time, which the exporter and the solver keep
//! up to date); `variability`, `initial` (as FMI 2.0 allows; the standard's defaults);
//! `start = ...` (with it on any field the derive writes `Default`); `unit = "..."` (required for
//! f64: any unit of the Modelica/FMI syntax, `W/(m2.K)`, `kW.h`, `degC`, parsed at compile time
//! by [`model_description::units::parse_unit`]); `display_unit = "..."` (the unit a tool shows
//! the value in, convertible to the unit); `min`, `max`, `min_exclusive`, `nominal`; `state` (a
//! continuous f64 output or local; its `der(...)` row is made, in `der_unit`);
//! `depends_on = "x, u"` (the states and inputs a computed output or a state's derivative
//! depends on); `name = "..."`. A calculated parameter, and a
//! continuous output or local that is not a state, is computed by [`Continuous::outputs`]. The
//! field's doc comment is the description. f64 is Real, i32 Integer, bool Boolean, String String,
//! an enum with `#[derive(FmuEnum)]` ([`crate::FmuEnum`]) Enumeration.

use crate::bytes::{Reader, Writer};
use crate::model::{CarriedIntegration, ModelError, ModelResult, SolverMemory, SolverStatistics};
use model_description::{Causality, Initial, Variability};
use std::cell::RefCell;

mod dopri5;
mod radau;

pub use dopri5::Proposal;
/// How many numbers a serialized FMU state holds for Radau IIA's carried integration of a model
/// of `n` states.
pub(crate) use radau::words as carried_words;

/// The weighted RMS norm of `v` with the scales `sc` (DOPRI5's and RADAU5's error norm).
fn weighted_rms<const N: usize>(v: &[f64; N], sc: &[f64; N]) -> f64 {
    if N == 0 {
        return 0.0;
    }
    let sum: f64 = v.iter().zip(sc).map(|(v, s)| (v / s) * (v / s)).sum();
    (sum / N as f64).sqrt()
}

/// A model given by the time derivatives of its states.
pub trait Continuous {
    /// The time derivatives of the states, in the order their fields are declared, at the
    /// present values of every field.
    fn derivatives(&self, der: &mut [f64]);

    /// Checks the parameters when they were set (at the end of initialization, and when a
    /// tunable one is set after it); an error names the value and the rule. Accepts everything
    /// by default.
    fn check(&self) -> ModelResult {
        Ok(())
    }

    /// The event indicators (`#[fmu(event_indicators = N)]`): a state event is where one of them
    /// crosses zero. None by default.
    fn event_indicators(&self, _z: &mut [f64]) {}

    /// At an event instant `time`: the end of initialization (in both interfaces), a crossing
    /// the built-in solver located, or an event a Model Exchange host handles. Resets the states
    /// and discrete fields where the model's conditions say so, and returns whether it changed
    /// any; it is called again until it returns false (at most
    /// [`crate::model::MAX_EVENT_ITERATIONS`] times, or the FMU refuses to go on), so it must
    /// change nothing where its conditions do not hold. Nothing by default.
    fn on_event(&mut self, _time: f64) -> bool {
        false
    }

    /// The instant of the model's next time event after `time`, if it has one: a sampling
    /// instant, a scheduled switch. In Co-Simulation the built-in solver stops there and calls
    /// [`Continuous::on_event`] with that very instant; a Model Exchange host is told it
    /// (nextEventTime) and calls `on_event` when it gets there. It must be later than `time`, and
    /// `on_event` at it must move it on: an instant not later than `time` is refused with a
    /// message. None (no time events) by default.
    fn next_time_event(&self, _time: f64) -> Option<f64> {
        None
    }

    /// Computes the calculated parameters and the continuous outputs that are not states (their
    /// fields) from the states, inputs and parameters. Called after anything of those changed: a
    /// set, a step, an event, the time. Nothing by default.
    fn outputs(&mut self) {}

    /// The exact partial derivative of the output or state derivative named `unknown` with respect
    /// to the state or Real input named `known`, at the present values
    /// (`#[fmu(directional_derivatives)]`: the host's Jacobians are then built from these). A
    /// model that declares them must answer every such pair.
    fn partial_derivative(&self, _unknown: &str, _known: &str) -> f64 {
        f64::NAN
    }
}

/// The states of a derived model as a vector: generated by the derive, in field order.
pub trait States {
    /// How many states.
    const COUNT: usize;
    /// How many event indicators (`#[fmu(event_indicators = ...)]`).
    const INDICATORS: usize;
    /// The built-in solver (`#[fmu(solver = ...)]`).
    const METHOD: Method;
    /// Writes the states into `out` (`COUNT` long).
    fn states(&self, out: &mut [f64]);
    /// Sets the states from `x` (`COUNT` long).
    fn set_states(&mut self, x: &[f64]);
    /// Sets the field of causality independent, the time, if the model has one.
    fn set_time(&mut self, _time: f64) {}
    /// Writes the continuous Real inputs (their elements), in table order, into `out`.
    fn inputs(&self, _out: &mut [f64]) {}
    /// Sets the continuous Real inputs from `u`, in table order.
    fn set_inputs(&mut self, _u: &[f64]) {}
    /// The states' names, in state order, and their derivatives' (`der(x)`): the pairs the
    /// implicit solver asks [`Continuous::partial_derivative`] for.
    const STATE_NAMES: &'static [&'static str] = &[];
    /// See [`States::STATE_NAMES`].
    const DERIVATIVE_NAMES: &'static [&'static str] = &[];
    /// The author's partial derivatives are exact (`#[fmu(directional_derivatives)]`): Radau IIA
    /// builds its Jacobian from them instead of from finite differences of the derivatives.
    const EXACT_PARTIALS: bool = false;
}

/// The continuous inputs over one communication step as the host gave them: each its value at
/// the step's start plus its rate times the time since (FMI 2.0 canInterpolateInputs, first
/// order). `I` is the number of continuous Real inputs.
#[derive(Clone, Copy)]
struct Ramp<const I: usize> {
    from: f64,
    base: [f64; I],
    rates: [f64; I],
    /// Some rate is not zero: otherwise the inputs are held, and never written.
    ramped: bool,
}

impl<const I: usize> Ramp<I> {
    fn new<M: States>(m: &M, from: f64, rates: &[f64]) -> Self {
        let mut ramp = Ramp {
            from,
            base: [0.0; I],
            rates: [0.0; I],
            ramped: rates.iter().any(|&r| r != 0.0),
        };
        if ramp.ramped {
            m.inputs(&mut ramp.base);
            for (slot, &rate) in ramp.rates.iter_mut().zip(rates) {
                *slot = rate;
            }
        }
        ramp
    }

    /// Puts `m` at the time `t`: its time field, and its inputs where they ramp.
    fn at<M: States>(&self, m: &mut M, t: f64) {
        m.set_time(t);
        if self.ramped {
            let mut u = self.base;
            for (u, &rate) in u.iter_mut().zip(&self.rates) {
                *u += rate * (t - self.from);
            }
            m.set_inputs(&u);
        }
    }
}

/// A model that steps itself (`#[fmu(stepper = own)]`), such as one with an exact solution.
pub trait OwnStepper {
    /// Advances the model from `time` by `step` seconds (see [`crate::FmuModel::do_step`]).
    fn step(&mut self, time: f64, step: f64, input_rates: &[f64]) -> ModelResult;
}

/// Whether a row of this causality, variability and initial has a start value.
pub fn start(causality: Causality, variability: Variability, initial: Option<Initial>) -> bool {
    causality == Causality::Input
        || matches!(
            initial.or_else(|| model_description::rules::default_initial(causality, variability)),
            Some(Initial::Exact | Initial::Approx)
        )
}

/// A String start value for the variable table, which lives as long as the loaded binary.
pub fn static_text(s: &str) -> &'static str {
    Box::leak(s.to_string().into_boxed_str())
}

/// State derivative `i` of `m` (for the `der(...)` rows).
pub fn derivative<M: Continuous, const N: usize>(m: &M, i: usize) -> f64 {
    let mut der = [0.0; N];
    m.derivatives(&mut der);
    der[i]
}

/// Event indicator `i` of `m` (for the Model Exchange host).
pub fn indicator<M: Continuous, const N: usize>(m: &M, i: usize) -> f64 {
    let mut z = [0.0; N];
    m.event_indicators(&mut z);
    z[i]
}

/// Whether an indicator crossed zero from `before` to `after`: left a sign for the other or for
/// zero. Leaving zero is no crossing (a state reset at an event puts an indicator there).
fn crossed(before: &[f64], after: &[f64]) -> bool {
    before
        .iter()
        .zip(after)
        .any(|(&b, &a)| (b > 0.0 && a <= 0.0) || (b < 0.0 && a >= 0.0))
}

/// The most state events one communication step may hold (more is taken as chattering). Time
/// events need no limit: each is later than the one before.
const MAX_EVENTS_PER_STEP: usize = 1000;

/// The right-hand side for both solvers: the working model, whose time, inputs and states it sets
/// before each evaluation (shared with [`Watch`], which never runs at the same time).
struct RightHandSide<'a, 'm, M, const I: usize> {
    model: &'a RefCell<&'m mut M>,
    ramp: Ramp<I>,
}

impl<M: Continuous + States, const I: usize> RightHandSide<'_, '_, M, I> {
    fn diff<const N: usize>(&self, t: f64, y: &[f64; N], dydt: &mut [f64; N]) {
        let mut m = self.model.borrow_mut();
        self.ramp.at(&mut **m, t);
        m.set_states(y);
        m.derivatives(dydt);
    }
}

/// The right-hand side as Radau IIA sees it, with the author's exact Jacobian where the model
/// declares one (`#[fmu(directional_derivatives)]`): d der(x_i) / d x_k from
/// [`Continuous::partial_derivative`] at the point, where finite differences would evaluate the
/// derivatives once more per state. A partial derivative that is not finite (a pair the model
/// does not answer) is kept, with the pair, for the step's error.
struct Implicit<'r, 'a, 'm, M, const I: usize> {
    rhs: &'r RightHandSide<'a, 'm, M, I>,
    unanswered: Option<(usize, usize, f64)>,
}

impl<M: Continuous + States, const N: usize, const I: usize> radau::Equations<N>
    for Implicit<'_, '_, '_, M, I>
{
    fn derivatives(&mut self, t: f64, y: &[f64; N], dy: &mut [f64; N]) {
        self.rhs.diff(t, y, dy);
    }

    fn jacobian(&mut self, t: f64, y: &[f64; N], j: &mut [[f64; N]; N]) -> bool {
        if !M::EXACT_PARTIALS {
            return false;
        }
        let mut m = self.rhs.model.borrow_mut();
        self.rhs.ramp.at(&mut **m, t);
        m.set_states(y);
        for (row, der) in M::DERIVATIVE_NAMES.iter().enumerate() {
            for (column, state) in M::STATE_NAMES.iter().enumerate() {
                let p = m.partial_derivative(der, state);
                if !p.is_finite() && self.unanswered.is_none() {
                    self.unanswered = Some((row, column, p));
                }
                j[row][column] = p;
            }
        }
        true
    }
}

/// Sees every accepted step: keeps its end, and, watching the event indicators, stops the
/// integration at the first step across which one of them crossed zero.
struct Watch<const N: usize> {
    /// The indicators at the last accepted point (empty: not watching).
    before: Vec<f64>,
    z: Vec<f64>,
    /// The last accepted point.
    last: (f64, [f64; N]),
    crossing: Option<Crossing<N>>,
}

/// (start, state at the start, end, state at the end) of an accepted step across which an
/// indicator crossed zero.
type Crossing<const N: usize> = (f64, [f64; N], f64, [f64; N]);

impl<const N: usize> Watch<N> {
    /// The step to (`t`, `y`) was accepted: whether an indicator crossed zero across it (the
    /// integration stops there).
    fn accepted<M: Continuous + States, const I: usize>(
        &mut self,
        model: &mut M,
        ramp: &Ramp<I>,
        t: f64,
        y: &[f64; N],
    ) -> bool {
        if !self.before.is_empty() {
            ramp.at(model, t);
            model.set_states(y);
            model.event_indicators(&mut self.z);
            if crossed(&self.before, &self.z) {
                self.crossing = Some((self.last.0, self.last.1, t, *y));
                return true;
            }
            self.before.copy_from_slice(&self.z);
        }
        self.last = (t, *y);
        false
    }
}

/// The built-in solvers (`#[fmu(solver = ...)]`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Dormand-Prince 5(4), explicit: for non-stiff models (the default).
    Dopri5,
    /// Radau IIA of order 5, implicit (Newton iterations on a finite-difference Jacobian): for
    /// stiff models, whose fast decaying modes would hold an explicit method to tiny steps. It
    /// reads the tolerance as Hairer's RADAU5 does (its local error is held to 0.1 rtol^(2/3)), so
    /// at the same tolerance its error is larger than Dopri5's.
    Radau5,
}

impl Method {
    fn name(self) -> &'static str {
        match self {
            Method::Dopri5 => "Dopri5",
            Method::Radau5 => "Radau5",
        }
    }
}

/// What one integration starts from beyond its initial point: the step size to try first (none:
/// the solver's own guess) and the derivative at the initial point, when it is known; or the
/// implicit solver's integration that reached it. The step size is kept where the next step
/// reads it ([`SolverMemory::next_step`], for the integration that ends a communication step),
/// not copied there: a proposal just written field by field and then copied as a whole is read
/// back in one piece, and the read waits until the writes have reached memory (on x86_64 the
/// store buffer forwards no load wider than the store it reads; some 15 cycles a step).
struct Start<'p, const N: usize> {
    first_step: &'p mut Proposal,
    derivative: Option<[f64; N]>,
    /// Radau IIA's integration that reached the initial point ([`radau::Radau`]).
    implicit: Option<Box<dyn CarriedIntegration>>,
}

impl<const N: usize> Start<'_, N> {
    /// Forgets what was carried: the next integration starts afresh.
    fn afresh(&mut self) {
        *self.first_step = Proposal::Afresh;
        self.derivative = None;
        self.implicit = None;
    }
}

/// Integrates the working model `m`'s equations from (`t0`, `y`) to `t1`, and leaves in `y` the
/// state at `t1` and in `carried` what the next integration from there starts with (see
/// [`Start`]); or, watching the event indicators, leaves in `crossing` the first accepted step
/// that crossed, and returns true (`y` and `carried` then of no use). All are written in place,
/// not returned: see [`dopri5::integrate`]. `m`'s time, inputs and states are those of the last
/// evaluation afterwards.
#[allow(clippy::too_many_arguments)]
fn integrate<M: Continuous + States, const N: usize, const I: usize>(
    m: &mut M,
    ramp: &Ramp<I>,
    t0: f64,
    y: &mut [f64; N],
    t1: f64,
    watch_events: bool,
    tolerance: f64,
    carried: &mut Start<'_, N>,
    crossing: &mut Crossing<N>,
    work: &mut SolverStatistics,
) -> ModelResult<bool> {
    // Not watching events: no indicators (the author's function is only ever given all of them).
    let n = if watch_events { M::INDICATORS } else { 0 };
    let mut watch = Watch {
        before: vec![0.0; n],
        z: vec![0.0; n],
        last: (t0, *y),
        crossing: None,
    };
    if n > 0 {
        ramp.at(m, t0);
        m.set_states(y);
        m.event_indicators(&mut watch.before);
    }
    let (rtol, atol) = (tolerance, tolerance * 1e-2);
    let failed = |why: String| {
        ModelError(format!(
            "the built-in solver ({}, relative tolerance {tolerance}) failed from t = {t0} to \
             {t1}: {why}",
            M::METHOD.name()
        ))
    };
    match M::METHOD {
        Method::Dopri5 => {
            let model = RefCell::new(m);
            let rhs = RightHandSide {
                model: &model,
                ramp: *ramp,
            };
            let mut f = |t: f64, y: &[f64; N], d: &mut [f64; N]| rhs.diff(t, y, d);
            let mut accepted = |t: f64, y: &[f64; N]| {
                let mut m = model.borrow_mut();
                watch.accepted(&mut **m, ramp, t, y)
            };
            let reached = dopri5::integrate(
                &mut f,
                t0,
                y,
                &mut carried.derivative,
                t1,
                carried.first_step,
                (rtol, atol),
                &mut accepted,
            )
            .map_err(|e| {
                failed(match e {
                    dopri5::Failure::TooManySteps(t) => {
                        format!("too many steps (stopped at t = {t})")
                    }
                    dopri5::Failure::StepSize(t) => {
                        format!("the step size fell to nothing at t = {t}")
                    }
                    dopri5::Failure::Stiff(t) => format!(
                        "the model is stiff at t = {t}: #[fmu(solver = radau5)] is the solver \
                         for it"
                    ),
                })
            })?;
            work.accepted_steps += reached.accepted;
            work.rejected_steps += reached.rejected;
            work.evaluations += reached.evaluations;
        }
        Method::Radau5 => {
            let model = RefCell::new(m);
            let rhs = RightHandSide {
                model: &model,
                ramp: *ramp,
            };
            let mut accepted = |t: f64, y: &[f64; N]| {
                let mut m = model.borrow_mut();
                watch.accepted(&mut **m, ramp, t, y)
            };
            let mut eq = Implicit {
                rhs: &rhs,
                unanswered: None,
            };
            // Go on with the integration that reached this point, if this is where and what it
            // reached; else start afresh at a millionth of the interval, as Hairer's RADAU5
            // does: from the last step size, after a change of the problem at the point, the
            // first step's error estimate misses what a large step costs on a stiff model
            // (Robertson at 0.4 s steps: 1.4e-5 off, 7e-10 with this).
            let resumed = carried
                .implicit
                .take()
                .and_then(radau::Radau::resumed)
                .filter(|r| r.at() == (t0, *y));
            let mut method = match resumed {
                Some(r) => r,
                None => Box::new(radau::Radau::start(
                    &mut eq,
                    t0,
                    y,
                    (t1 - t0) * 1e-6,
                    (rtol, atol),
                    &mut work.evaluations,
                )),
            };
            let solved = method.integrate(&mut eq, t1, &mut accepted);
            if let Some((row, column, p)) = eq.unanswered {
                return Err(failed(format!(
                    "the partial derivative of {} with respect to {} is {p}: a model with \
                     #[fmu(directional_derivatives)] answers every pair of a state's derivative \
                     and a state (Continuous::partial_derivative)",
                    M::DERIVATIVE_NAMES[row],
                    M::STATE_NAMES[column]
                )));
            }
            let reached = solved.map_err(|radau::Failure(why)| failed(why))?;
            work.accepted_steps += reached.accepted;
            work.rejected_steps += reached.rejected;
            work.evaluations += reached.evaluations;
            *y = reached.y;
            *carried.first_step = Proposal::Afresh;
            carried.derivative = None;
            if !reached.stopped {
                carried.implicit = Some(method as Box<dyn CarriedIntegration>);
            }
        }
    }
    if let Some(bad) = y.iter().position(|v| !v.is_finite()) {
        return Err(ModelError(format!(
            "the built-in solver reached a non-finite state {bad} after t = {t0}; the states are kept"
        )));
    }
    match watch.crossing {
        Some(found) => {
            *crossing = found;
            Ok(true)
        }
        None => Ok(false),
    }
}

/// A time event this close to the end of a communication step (relative to the larger of the
/// end and 1 s) is handled at the end: the model's instants (`k * period`, sums of periods) and
/// the host's communication points (`t + h`, `t0 + n h`) are the same instant rounded apart.
const SAME_INSTANT: f64 = 1e-12;

/// Advances `m` from `time` by `step` with the built-in solver ([`States::METHOD`]: our
/// Dormand-Prince 5(4), or our Radau IIA of order 5) at relative
/// tolerance `tolerance`, absolute tolerance a hundredth of it. The step stops at each of the
/// model's time events ([`Continuous::next_time_event`]) and the model handles it there
/// ([`Continuous::on_event`]); one at the step's end is handled before the step returns. A zero
/// crossing of an event indicator is located inside the step by bisection (re-integrating from
/// the last accepted point, to about 1e-13 relative in time); there `on_event` may reset the
/// states, and the step goes on. The continuous inputs ramp at `input_rates` (in table order, as
/// [`crate::FmuModel::do_step`] gives them) wherever the model is evaluated inside the step; the
/// step leaves them at their values at its start, for the exporter to ramp (the outputs are
/// computed with the ramped values). Dormand-Prince starts from what `memory` carried from the
/// last step (the controller's step size, the derivative at the point), Radau IIA from the
/// integration that reached the point (its step size, Jacobian, decompositions and collocation
/// polynomial), and each leaves there what the next one needs; after an event, or where the host
/// set anything the derivatives depend on, they start afresh (Dormand-Prince with Hairer's initial
/// step, Radau at a millionth of the interval, as RADAU5). Leaves what the solver did in
/// `memory.last_step`; the states are kept when the step fails. `N` is [`States::COUNT`] and `I`
/// the number of continuous Real inputs (the derive writes both): the solver's states live on the
/// stack, and the model is copied once per step (to keep it when the step fails), never per
/// evaluation.
pub fn solve<M: Continuous + States + Clone, const N: usize, const I: usize>(
    m: &mut M,
    time: f64,
    step: f64,
    input_rates: &[f64],
    tolerance: f64,
    memory: &mut SolverMemory,
) -> ModelResult {
    let solved = advance::<M, N, I>(m, time, step, input_rates, tolerance, memory);
    if solved.is_err() {
        memory.forget();
    }
    solved
}

/// [`solve`], but for forgetting what the solver carried when the step fails.
fn advance<M: Continuous + States + Clone, const N: usize, const I: usize>(
    m: &mut M,
    time: f64,
    step: f64,
    input_rates: &[f64],
    tolerance: f64,
    memory: &mut SolverMemory,
) -> ModelResult {
    let ramp = Ramp::<I>::new(m, time, input_rates);
    let mut work = SolverStatistics::default();
    let end = time + step;
    let same_instant = SAME_INSTANT * end.abs().max(1.0);
    let mut t = time;
    let mut y = [0.0; N];
    m.states(&mut y);
    let mut start = Start {
        derivative: (memory.derivative_valid && memory.derivative.len() == N).then(|| {
            let mut d = [0.0; N];
            d.copy_from_slice(&memory.derivative);
            d
        }),
        implicit: memory.implicit.take().filter(|_| memory.derivative_valid),
        first_step: &mut memory.next_step,
    };
    // Until this step has ended well, nothing else is carried to the next (and a failure
    // forgets the step size: see `solve`).
    memory.derivative_valid = false;
    let mut next = m.clone();
    let mut state_events = 0;
    let mut crossing: Crossing<N> = (0.0, [0.0; N], 0.0, [0.0; N]);
    loop {
        let timed = crate::model::next_time_event(t, next.next_time_event(t))?
            .filter(|&at| at <= end + same_instant);
        // Up to the time event, or to the end when the event is at the end.
        let until = match timed {
            Some(at) if at < end - same_instant => at,
            _ => end,
        };
        // A time event at the present instant (rounding apart) needs no integration.
        let integrates = until - t > same_instant;
        if !integrates {
            start.afresh();
        }
        let found_crossing = integrates
            && integrate(
                &mut next,
                &ramp,
                t,
                &mut y,
                until,
                true,
                tolerance,
                &mut start,
                &mut crossing,
                &mut work,
            )?;
        if found_crossing {
            let (mut lo, mut y_lo, mut hi, mut y_hi) = crossing;
            state_events += 1;
            if state_events > MAX_EVENTS_PER_STEP {
                return Err(ModelError(format!(
                    "more than {MAX_EVENTS_PER_STEP} state events in the step from t = {time} \
                     over {step} s: the model chatters (a Zeno behaviour?); the states are kept"
                )));
            }
            let indicators = |time: f64, state: &[f64; N], model: &mut M| {
                let mut z = vec![0.0; M::INDICATORS];
                ramp.at(model, time);
                model.set_states(state);
                model.event_indicators(&mut z);
                z
            };
            let mut z_lo = indicators(lo, &y_lo, &mut next);
            while hi - lo > 1e-13 * hi.abs().max(1.0) {
                let mid = 0.5 * (lo + hi);
                let mut half = y_lo;
                let (mut proposal, mut unwatched) = (Proposal::Afresh, crossing);
                let mut fresh = Start {
                    first_step: &mut proposal,
                    derivative: None,
                    implicit: None,
                };
                integrate(
                    &mut next,
                    &ramp,
                    lo,
                    &mut half,
                    mid,
                    false,
                    tolerance,
                    &mut fresh,
                    &mut unwatched,
                    &mut work,
                )?;
                let z_mid = indicators(mid, &half, &mut next);
                if crossed(&z_lo, &z_mid) {
                    (hi, y_hi) = (mid, half);
                } else {
                    (lo, y_lo, z_lo) = (mid, half, z_mid);
                }
            }
            // Just past the crossing: the model handles its event there.
            ramp.at(&mut next, hi);
            next.set_states(&y_hi);
            crate::model::settle_events(hi, || Ok(next.on_event(hi)))?;
            work.events += 1;
            next.states(&mut y);
            t = hi;
            start.afresh();
        } else {
            next.set_states(&y);
            if let Some(at) = timed {
                // The model sees the instant it asked for, the step's end being the same one.
                ramp.at(&mut next, at);
                crate::model::settle_events(at, || Ok(next.on_event(at)))?;
                work.events += 1;
                next.states(&mut y);
                start.afresh();
            }
            t = until;
        }
        if t >= end - same_instant {
            ramp.at(&mut next, end);
            next.outputs();
            if ramp.ramped {
                next.set_inputs(&ramp.base);
            }
            *m = next;
            // The derivative at the end was the ramped inputs'; the exporter sets them again.
            if !ramp.ramped {
                if let Some(d) = &start.derivative {
                    memory.derivative.clear();
                    memory.derivative.extend(d.iter().copied());
                    memory.derivative_valid = true;
                }
                if start.implicit.is_some() {
                    memory.implicit = start.implicit;
                    memory.derivative_valid = true;
                }
            }
            memory.last_step = work;
            return Ok(());
        }
    }
}

/// The first time derivative of the output in table row `output` (see
/// [`crate::FmuModel::output_rate`]): a state's is its derivative; a computed output's is built
/// from the author's exact partial derivatives ([`Continuous::partial_derivative`]),
/// dy/dt = sum of dy/dx der(x) over the states plus dy/du du/dt over the continuous inputs, whose
/// rates are `input_rates`. `names` are the table's rows, `states` and `inputs` the rows of the
/// states and of the continuous Real inputs, in table order.
pub fn output_rate<M: Continuous, const N: usize>(
    m: &M,
    output: usize,
    names: &[&str],
    states: &[usize],
    inputs: &[usize],
    input_rates: &[f64],
) -> f64 {
    let mut der = [0.0; N];
    m.derivatives(&mut der);
    if let Some(k) = states.iter().position(|&row| row == output) {
        return der[k];
    }
    let y = names[output];
    let through_states: f64 = states
        .iter()
        .zip(&der)
        .map(|(&x, &rate)| m.partial_derivative(y, names[x]) * rate)
        .sum();
    let through_inputs: f64 = inputs
        .iter()
        .zip(input_rates)
        .filter(|(_, &rate)| rate != 0.0)
        .map(|(&u, &rate)| m.partial_derivative(y, names[u]) * rate)
        .sum();
    through_states + through_inputs
}

/// Writes `m` with serde (postcard), as the payload of the serialized FMU state.
pub fn save_serde<M: serde::Serialize>(m: &M, out: &mut Writer) {
    // Serializing plain fields into memory cannot fail; an empty payload would be refused on
    // restore, so a failure is never silent.
    let bytes = postcard::to_allocvec(m).unwrap_or_default();
    out.u64(bytes.len() as u64);
    out.raw(&bytes);
}

/// Reads what [`save_serde`] wrote, and checks the model's parameters.
pub fn restore_serde<M: serde::de::DeserializeOwned + Continuous>(
    r: &mut Reader<'_>,
) -> ModelResult<M> {
    let n = r.u64()?;
    let n = usize::try_from(n)
        .ok()
        .filter(|&n| n <= r.remaining())
        .ok_or_else(|| ModelError(format!("serialized model of {n} bytes: more than is left")))?;
    let m: M = postcard::from_bytes(r.raw(n)?)
        .map_err(|e| ModelError(format!("the serialized model does not decode: {e}")))?;
    m.check()?;
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone)]
    struct Decay {
        x: f64,
        k: f64,
    }
    impl Continuous for Decay {
        fn derivatives(&self, der: &mut [f64]) {
            der[0] = -self.k * self.x;
        }
    }
    impl States for Decay {
        const COUNT: usize = 1;
        const INDICATORS: usize = 0;
        const METHOD: Method = Method::Dopri5;
        fn states(&self, out: &mut [f64]) {
            out[0] = self.x;
        }
        fn set_states(&mut self, x: &[f64]) {
            self.x = x[0];
        }
    }

    /// A body falling from 1 m under 9.81 m/s2, with the height as its event indicator; it stops
    /// where it lands.
    #[derive(Clone)]
    struct Falling {
        h: f64,
        v: f64,
        landed_at: Option<f64>,
    }
    impl Continuous for Falling {
        fn derivatives(&self, der: &mut [f64]) {
            let moving = if self.landed_at.is_some() { 0.0 } else { 1.0 };
            der[0] = moving * self.v;
            der[1] = -moving * 9.81;
        }
        fn event_indicators(&self, z: &mut [f64]) {
            z[0] = self.h;
        }
        fn on_event(&mut self, time: f64) -> bool {
            if self.landed_at.is_some() {
                return false;
            }
            self.landed_at = Some(time);
            self.v = 0.0;
            true
        }
    }
    impl States for Falling {
        const COUNT: usize = 2;
        const INDICATORS: usize = 1;
        const METHOD: Method = Method::Dopri5;
        fn states(&self, out: &mut [f64]) {
            out.copy_from_slice(&[self.h, self.v]);
        }
        fn set_states(&mut self, x: &[f64]) {
            (self.h, self.v) = (x[0], x[1]);
        }
    }

    #[test]
    fn a_zero_crossing_is_located_inside_the_step() {
        let exact = (2.0 / 9.81_f64).sqrt();
        for h in [0.01, 0.1, 1.0] {
            let mut m = Falling {
                h: 1.0,
                v: 0.0,
                landed_at: None,
            };
            let mut t = 0.0;
            while t < 1.0 {
                solve::<_, 2, 0>(&mut m, t, h, &[], 1e-10, &mut SolverMemory::default()).unwrap();
                t += h;
            }
            let landed = m.landed_at.expect("it landed");
            assert!(
                (landed - exact).abs() < 1e-9,
                "step {h}: {landed} vs {exact}"
            );
            assert!(m.h.abs() < 1e-9 && m.v == 0.0, "step {h}: {} {}", m.h, m.v);
        }
    }

    /// y' = A y with the eigenvalues -1 and -1e5 (A = V diag(-1, -1e5) V^-1 with
    /// V = [[1, 1], [1, -1]]): stiff, with a closed form.
    #[derive(Clone)]
    struct Stiff<const RADAU: bool> {
        y: [f64; 2],
    }
    impl<const RADAU: bool> Continuous for Stiff<RADAU> {
        fn derivatives(&self, der: &mut [f64]) {
            let (fast, slow) = (-1e5, -1.0);
            let (p, q) = ((slow + fast) / 2.0, (slow - fast) / 2.0);
            der[0] = p * self.y[0] + q * self.y[1];
            der[1] = q * self.y[0] + p * self.y[1];
        }
    }
    impl<const RADAU: bool> States for Stiff<RADAU> {
        const COUNT: usize = 2;
        const INDICATORS: usize = 0;
        const METHOD: Method = if RADAU {
            Method::Radau5
        } else {
            Method::Dopri5
        };
        fn states(&self, out: &mut [f64]) {
            out.copy_from_slice(&self.y);
        }
        fn set_states(&mut self, x: &[f64]) {
            self.y.copy_from_slice(x);
        }
    }

    fn stiff_run<const RADAU: bool>() -> ModelResult<(Stiff<RADAU>, SolverStatistics)> {
        let mut m = Stiff::<RADAU> { y: [1.0, 0.0] };
        let mut work = SolverStatistics::default();
        for k in 0..10 {
            let mut memory = SolverMemory::default();
            solve::<_, 2, 0>(&mut m, k as f64 * 0.1, 0.1, &[], 1e-8, &mut memory)?;
            let w = memory.last_step;
            work.accepted_steps += w.accepted_steps;
            work.evaluations += w.evaluations;
        }
        Ok((m, work))
    }

    #[test]
    fn the_implicit_solver_takes_a_stiff_model_in_large_steps() {
        // y(1) from y(0) = (1, 0): half of each mode, (e^-1 +- e^-1e5) / 2.
        let slow = (-1.0_f64).exp() / 2.0;
        let (radau, work) = stiff_run::<true>().unwrap();
        for (got, want) in radau.y.iter().zip([slow, slow]) {
            assert!((got - want).abs() < 1e-8 * want, "{got} vs {want}");
        }
        assert!(work.accepted_steps < 400, "{work}");
        // The explicit one is held to steps of about 3e-5 s by the fast mode's stability limit.
        match stiff_run::<false>() {
            Ok((_, explicit)) => assert!(
                explicit.accepted_steps > 10_000 && explicit.evaluations > 10 * work.evaluations,
                "{explicit} vs {work}"
            ),
            Err(e) => assert!(e.0.contains("Dopri5"), "{e}"),
        }
    }

    /// The stiff pair again, for Radau IIA, counting its evaluations; with `EXACT` it declares
    /// its partial derivatives (d der(y0)/d y0 = p, ...), and `broken` leaves one unanswered.
    #[derive(Default, Clone)]
    struct Counted<const EXACT: bool> {
        y: [f64; 2],
        evaluations: std::cell::Cell<u32>,
        partials: std::cell::Cell<u32>,
        broken: bool,
    }
    const FAST_SLOW: (f64, f64) = ((-1.0 - 1e5) / 2.0, (-1.0 + 1e5) / 2.0);
    impl<const EXACT: bool> Continuous for Counted<EXACT> {
        fn derivatives(&self, der: &mut [f64]) {
            self.evaluations.set(self.evaluations.get() + 1);
            let (p, q) = FAST_SLOW;
            der[0] = p * self.y[0] + q * self.y[1];
            der[1] = q * self.y[0] + p * self.y[1];
        }
        fn partial_derivative(&self, unknown: &str, known: &str) -> f64 {
            self.partials.set(self.partials.get() + 1);
            let (p, q) = FAST_SLOW;
            match (unknown, known) {
                ("der(y0)", "y0") | ("der(y1)", "y1") => p,
                ("der(y1)", "y0") if self.broken => f64::NAN,
                ("der(y0)", "y1") | ("der(y1)", "y0") => q,
                _ => f64::NAN,
            }
        }
    }
    impl<const EXACT: bool> States for Counted<EXACT> {
        const COUNT: usize = 2;
        const INDICATORS: usize = 0;
        const METHOD: Method = Method::Radau5;
        const STATE_NAMES: &'static [&'static str] = &["y0", "y1"];
        const DERIVATIVE_NAMES: &'static [&'static str] = &["der(y0)", "der(y1)"];
        const EXACT_PARTIALS: bool = EXACT;
        fn states(&self, out: &mut [f64]) {
            out.copy_from_slice(&self.y);
        }
        fn set_states(&mut self, x: &[f64]) {
            self.y.copy_from_slice(x);
        }
    }

    fn counted_run<const EXACT: bool>(broken: bool) -> ModelResult<Counted<EXACT>> {
        let mut m = Counted::<EXACT> {
            y: [1.0, 0.0],
            broken,
            ..Default::default()
        };
        for k in 0..10 {
            let memory = &mut SolverMemory::default();
            solve::<_, 2, 0>(&mut m, k as f64 * 0.1, 0.1, &[], 1e-8, memory)?;
        }
        Ok(m)
    }

    #[test]
    fn radau_takes_the_authors_exact_jacobian_where_the_model_declares_one() {
        let slow = (-1.0_f64).exp() / 2.0;
        let exact = counted_run::<true>(false).unwrap();
        let differenced = counted_run::<false>(false).unwrap();
        for m in [&exact.y, &differenced.y] {
            for &got in m {
                assert!((got - slow).abs() < 1e-8 * slow, "{got} vs {slow}");
            }
        }
        // Each Jacobian by differences costs the derivatives at the point and once per state;
        // the exact one none of them, four partial derivatives instead.
        assert_eq!(differenced.partials.get(), 0);
        assert!(exact.partials.get() >= 4 && exact.partials.get().is_multiple_of(4));
        let jacobians = exact.partials.get() / 4;
        // The guide quotes this line (`cargo test -p fmu-export --lib radau_takes -- --nocapture`).
        println!(
            "Radau IIA on the stiff pair: {} evaluations with {jacobians} exact Jacobians, {} by \
             finite differences",
            exact.evaluations.get(),
            differenced.evaluations.get()
        );
        assert!(
            exact.evaluations.get() + 3 * jacobians <= differenced.evaluations.get(),
            "{} evaluations with {jacobians} exact Jacobians against {} by differences",
            exact.evaluations.get(),
            differenced.evaluations.get()
        );
        // A pair the model leaves unanswered is the step's error, named.
        let e = counted_run::<true>(true)
            .err()
            .expect("a NaN partial derivative fails the step");
        assert!(
            e.0.contains("the partial derivative of der(y1) with respect to y0 is NaN"),
            "{e}"
        );
    }

    #[test]
    fn one_step_of_the_built_in_solver_meets_its_tolerance() {
        for (k, h) in [(1.0, 0.1), (3.5, 0.1), (3.5, 1.0), (50.0, 0.1)] {
            let mut m = Decay { x: 1.0, k };
            solve::<_, 1, 0>(&mut m, 0.0, h, &[], 1e-8, &mut SolverMemory::default()).unwrap();
            let exact = (-k * h).exp();
            assert!(
                (m.x - exact).abs() < 1e-8,
                "k {k}, h {h}: {} vs {exact}",
                m.x
            );
        }
    }
}

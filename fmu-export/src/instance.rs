//! One FMU instance: the FMI-level state (lifecycle, time, logging, string buffers, FMU states) and
//! the model it owns. Everything here is safe Rust; the ABI module turns host pointers into the
//! slices and values these methods take, and their `Err` strings into fmi2Error and a log line.

use crate::bytes::{Reader, Writer};
use crate::describe::{derived, Derived};
use crate::logging::{Category, Logger, Status};
use crate::model::{BaseType, FmuModel, SolverMemory, Value, Variable};
use crate::state_machine::{Func, Interface, Standard, State};
use model_description::{Causality, Initial, Variability};
use std::ffi::CString;
use std::path::PathBuf;

mod continuous;

/// How many values one set call can put back by reading them (more: the model is copied).
const READ_BACK: usize = 16;
/// Result of an instance method: the error text becomes the log line.
pub type CallResult<T = ()> = Result<T, String>;

/// Tag at the start of every serialized FMU state.
pub const STATE_MAGIC: &[u8; 8] = b"RSFMUST\0";
/// Version of the serialized format.
pub const STATE_FORMAT_VERSION: u32 = 4;

/// What fmi2NewDiscreteStates reports (fmi2EventInfo).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventInfo {
    /// Another fmi2NewDiscreteStates is needed.
    pub new_discrete_states_needed: bool,
    /// The model asks to end the simulation.
    pub terminate_simulation: bool,
    /// The nominals of the states changed.
    pub nominals_changed: bool,
    /// The values of the states changed.
    pub values_changed: bool,
    /// The time of the next time event, if there is one.
    pub next_event_time: Option<f64>,
}

/// What a set call does with one of its values (see `Instance::may_set`).
enum Setting {
    /// Sets it.
    Apply,
    /// Leaves it: it is no change.
    Unchanged,
    /// Leaves it, and the call sets nothing: a change that only event mode may make.
    NotInThisMode,
}

/// What the standard lets a set call do with a variable in a state (FMI 2.0 sections 3.2.3 and
/// 4.2.4); [`Instance::may_set`] explains the continuous-time case.
pub(crate) enum SetRule {
    /// The value is set.
    Apply,
    /// Only event mode may change it: the value it has is no change, another is not set.
    InEventMode,
    /// Refused.
    Refused,
}

/// The rule for `v` in `state`.
pub(crate) fn set_rule<M>(v: &Variable<M>, state: State) -> SetRule {
    let initial = v.effective_initial();
    let settable = v.value.has_setter() && v.variability != Variability::Constant;
    let changes_in_event_mode = v.causality == Causality::Input
        || (v.causality == Causality::Parameter && v.variability == Variability::Tunable);
    let apply = settable
        && match state {
            State::Instantiated => {
                v.causality == Causality::Input
                    || matches!(initial, Some(Initial::Exact | Initial::Approx))
            }
            State::InitializationMode => {
                v.causality == Causality::Input || initial == Some(Initial::Exact)
            }
            State::StepComplete | State::EventMode => changes_in_event_mode,
            State::ContinuousTimeMode => crate::describe::is_continuous_input(v),
            _ => false,
        };
    if apply {
        SetRule::Apply
    } else if settable && state == State::ContinuousTimeMode && changes_in_event_mode {
        SetRule::InEventMode
    } else {
        SetRule::Refused
    }
}

/// A copy of an instance's state (fmi2GetFMUstate): the model and the FMI time, never aliased.
#[derive(Clone)]
pub struct Snapshot<M> {
    model: M,
    time: f64,
    state: State,
    dirty: bool,
    input_rates: Vec<f64>,
    solver: SolverMemory,
}

/// FNV-1a, 64 bit: detects corruption of a serialized state (not an integrity guarantee against
/// tampering, which a simulation state does not need).
fn checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn state_code(s: State) -> u32 {
    State::ALL.iter().position(|&x| x == s).unwrap_or(0) as u32
}

/// An FMU instance.
pub struct Instance<M: FmuModel> {
    /// The logger, with the host's callback behind it.
    pub logger: Logger,
    /// Lifecycle state.
    pub state: State,
    /// The interface it was instantiated for.
    pub interface: Interface,
    /// The standard it was instantiated through: its value references, names and state rules.
    pub standard: Standard,
    time: f64,
    stop_time: Option<f64>,
    /// The relative tolerance fmi2SetupExperiment defined, for a model stepped by a solver.
    tolerance: Option<f64>,
    model: M,
    resources: Option<PathBuf>,
    /// A parameter was set since the model last brought its computed values up to date.
    dirty: bool,
    /// Strings handed to the host by fmi2GetString, valid until the next call of it.
    strings: Vec<CString>,
    /// FMU states handed to the host, owned here.
    snapshots: Vec<Box<Snapshot<M>>>,
    derived: &'static Derived,
    /// The time derivatives of the continuous Real inputs (in table order) for the next step, as
    /// set by fmi2SetRealInputDerivatives; zero after each step.
    input_rates: Vec<f64>,
    /// What the model's solver carries from one Co-Simulation step to the next.
    solver: SolverMemory,
    /// Room for the states while fmi2SetContinuousStates applies new ones (no allocation there).
    saved_states: Vec<f64>,
    /// Model Exchange: the discrete inputs and tunable parameters that event mode changed at the
    /// present event instant, with the value each had before (table row, written as
    /// [`Value::present`] writes it), and that instant. Back in continuous-time mode at that same
    /// instant the value before the event is accepted as no change: the input had both values
    /// there, and a host that samples its signal from the left (fmpy in its root function) sets
    /// the earlier one.
    before_event: Vec<(usize, String)>,
    event_time: f64,
}

/// Relative tolerance of the communication-point check.
const TIME_TOLERANCE: f64 = 1e-9;

#[inline]
fn near(a: f64, b: f64) -> bool {
    // Comparisons rather than f64::max, whose NaN rule costs a dozen instructions on every step:
    // a NaN makes the difference NaN and the answer false all the same.
    let (a_abs, b_abs) = (a.abs(), b.abs());
    let larger = if a_abs > b_abs { a_abs } else { b_abs };
    let scale = if larger > 1.0 { larger } else { 1.0 };
    (a - b).abs() <= TIME_TOLERANCE * scale
}

impl<M: FmuModel> Instance<M> {
    /// A new instance in state Instantiated.
    pub fn new(
        logger: Logger,
        resources: Option<PathBuf>,
        interface: Interface,
    ) -> CallResult<Self> {
        let derived = derived::<M>()?;
        let model = M::instantiate(resources.as_deref()).map_err(|e| e.to_string())?;
        Ok(Instance {
            logger,
            state: State::Instantiated,
            interface,
            standard: Standard::Fmi2,
            time: 0.0,
            stop_time: None,
            tolerance: None,
            model,
            resources,
            dirty: true,
            strings: vec![],
            snapshots: vec![],
            derived,
            input_rates: vec![0.0; derived.continuous_inputs.len()],
            solver: SolverMemory::default(),
            saved_states: vec![0.0; derived.states.len()],
            before_event: vec![],
            event_time: 0.0,
        })
    }

    /// The GUID this binary was built for: the packager's stamp, or where there is none the
    /// description's (see [`crate::stamp`]).
    pub fn guid() -> CallResult<&'static str> {
        match crate::stamp::written().and_then(|s| s.guid()) {
            Some(guid) => Ok(guid),
            None => Ok(crate::describe::description::<M>()?.guid.as_str()),
        }
    }

    /// The FMI 3.0 instantiation token: the stamp's, else derived from the FMI 3.0 description
    /// (see [`Self::guid`]).
    pub fn token() -> CallResult<&'static str> {
        match crate::stamp::written().and_then(|s| s.token()) {
            Some(token) => Ok(token),
            None => Ok(crate::describe::derived3::<M>()?
                .instantiation_token
                .as_str()),
        }
    }

    /// The number of continuous states (Model Exchange).
    pub fn number_of_states(&self) -> usize {
        self.derived.states.len()
    }

    /// The FMU's own time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The model, read-only (for tests and benchmarks of bindings).
    pub fn model(&self) -> &M {
        &self.model
    }

    #[inline]
    fn variables() -> &'static [Variable<M>] {
        &M::info().variables
    }

    /// The table row of value reference `vr` of type `t`, or an error naming what it is instead.
    fn row(&self, vr: u32, t: BaseType) -> CallResult<&'static Variable<M>> {
        Ok(&Self::variables()[self.row_index(vr, t)?])
    }

    /// The position in the table of value reference `vr` of type `t`. FMI 2.0 numbers each base
    /// type from 0; FMI 3.0 numbers every row from 1 (0 is the independent variable `time`, and the
    /// event indicators follow the rows; see [`crate::describe::Fmi3References`]).
    #[inline]
    fn row_index(&self, vr: u32, t: BaseType) -> CallResult<usize> {
        let found = match self.standard {
            Standard::Fmi2 => self.derived.rows[t as usize].get(vr as usize).copied(),
            Standard::Fmi3 => (vr as usize)
                .checked_sub(1)
                .filter(|&row| self.derived.types.get(row) == Some(&t)),
        };
        match found {
            Some(row) => Ok(row),
            None => Err(self.unknown_reference(vr, t)),
        }
    }

    /// The table references that the references `vrs` of an FMI 3.0 call stand for, checked
    /// against the call's number of values `n_values` (called `what` in the message): an array's
    /// reference stands for its elements, which are its own row and the next ones (row-major).
    /// References that are no variable pass through, for the call to name them.
    pub fn elements3<'v>(
        &self,
        vrs: &'v [u32],
        n_values: usize,
        what: &str,
    ) -> CallResult<std::borrow::Cow<'v, [u32]>> {
        let nvr = vrs.len();
        if !self.derived.has_arrays {
            if n_values != nvr {
                return Err(format!(
                    "{what} = {n_values} differs from nValueReferences = {nvr}: every variable \
                     of this FMU is a scalar"
                ));
            }
            return Ok(std::borrow::Cow::Borrowed(vrs));
        }
        let mut out = Vec::with_capacity(n_values);
        for &vr in vrs {
            let n = self.values_of(vr);
            if n == 0 {
                return Err(self.inside_array(vr));
            }
            out.extend(vr..vr + n);
        }
        if out.len() != n_values {
            let counts: Vec<String> = vrs
                .iter()
                .map(|&vr| format!("{vr}: {}", self.values_of(vr)))
                .collect();
            return Err(format!(
                "{what} = {n_values}, but the {nvr} value references stand for {} values \
                 ({}): an array's reference stands for all its elements",
                out.len(),
                counts.join(", ")
            ));
        }
        Ok(std::borrow::Cow::Owned(out))
    }

    /// How many values FMI 3.0 reference `vr` stands for (0 inside an array).
    pub fn values_of(&self, vr: u32) -> u32 {
        match (vr as usize).checked_sub(1) {
            Some(row) if row < self.derived.elements3.len() => self.derived.elements3[row],
            _ => 1,
        }
    }

    /// Why `vr`, a row inside an array, is refused.
    #[cold]
    fn inside_array(&self, vr: u32) -> String {
        let row = vr as usize - 1;
        let head = (0..row)
            .rev()
            .find(|&r| self.derived.elements3[r] != 0)
            .unwrap_or(0);
        format!(
            "value reference {vr} is no variable of this FMU: it lies inside the array of \
             value reference {} (as its element '{}'); FMI 3.0 reads and sets an array whole, \
             by the array's reference",
            head + 1,
            Self::variables()[row].name
        )
    }

    /// Why `vr` is no `t` variable.
    #[cold]
    #[inline(never)]
    fn unknown_reference(&self, vr: u32, t: BaseType) -> String {
        if self.standard == Standard::Fmi3 {
            let name = t.fmi3_name();
            let rows = self.derived.types.len();
            let indicators = M::info().capabilities.event_indicators;
            return match vr as usize {
                0 if self.derived.added_time => {
                    "value reference 0 is the independent variable 'time' (a Float64: \
                      fmi3GetFloat64 reads it; fmi3EnterInitializationMode, fmi3DoStep and \
                      fmi3SetTime set it)"
                        .to_string()
                }
                r if (1..=rows).contains(&r) => {
                    let v = &Self::variables()[r - 1];
                    format!(
                        "value reference {vr} is '{}', of type {}, not {name}",
                        v.name,
                        v.value.fmi3_type().fmi3_name()
                    )
                }
                r if r > rows && r <= rows + indicators => format!(
                    "value reference {vr} is event indicator {} (a local Float64: it can be \
                     read, not set), not a settable {name} variable",
                    r - rows
                ),
                _ => format!("unknown {name} value reference {vr}"),
            };
        }
        let others: Vec<String> = BaseType::ALL
            .into_iter()
            .filter_map(|ty| {
                self.derived.rows[ty as usize]
                    .get(vr as usize)
                    .map(|&row| format!("{ty:?} {vr} is '{}'", Self::variables()[row].name))
            })
            .collect();
        if others.is_empty() {
            format!("unknown {t:?} value reference {vr}")
        } else {
            format!(
                "value reference {vr} is not a {t:?} variable ({})",
                others.join(", ")
            )
        }
    }

    #[inline]
    fn refresh(&mut self) -> CallResult {
        // In state Error the values are read as they are, for debugging.
        if self.dirty && self.state != State::Error {
            self.update()?;
        }
        Ok(())
    }

    #[cold]
    fn update(&mut self) -> CallResult {
        self.model.update().map_err(|e| e.to_string())?;
        self.dirty = false;
        Ok(())
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> CallResult {
        if let Some(t) = tolerance {
            if !(t.is_finite() && t > 0.0 && t < 1.0) {
                return Err(format!(
                    "tolerance {t} must be a relative tolerance: finite, > 0 and < 1"
                ));
            }
        }
        if !start.is_finite() {
            return Err(format!("startTime {start} must be finite"));
        }
        if let Some(s) = stop {
            if !(s.is_finite() && s >= start) {
                return Err(format!(
                    "stopTime {s} must be finite and >= startTime {start}"
                ));
            }
        }
        self.time = start;
        self.model.set_time(start);
        self.stop_time = stop;
        self.tolerance = tolerance;
        self.solver.forget();
        Ok(())
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization(&mut self) -> CallResult {
        self.state = State::InitializationMode;
        Ok(())
    }

    /// fmi2ExitInitializationMode: the model checks its parameters and computes what depends on
    /// them. A Co-Simulation instance then runs the event iteration a Model Exchange host runs
    /// next (fmi2NewDiscreteStates), so that a start that contradicts the model's mode is settled
    /// the same way in both interfaces before the first step.
    pub fn exit_initialization(&mut self) -> CallResult {
        self.dirty = true;
        self.solver.forget();
        let start = self.refresh().and_then(|()| match self.interface {
            Interface::CoSimulation => self.settle_events().map(drop),
            Interface::ModelExchange => Ok(()),
        });
        if let Err(e) = start {
            self.state = State::Error;
            return Err(format!(
                "the model cannot start: {e}; the instance is in state Error (Reset, \
                 SetFMUState or FreeInstance)"
            ));
        }
        self.state = match self.interface {
            Interface::CoSimulation => State::StepComplete,
            Interface::ModelExchange => State::EventMode,
        };
        self.before_event.clear();
        Ok(())
    }

    /// The model's event iteration at the present time (see [`crate::model::settle_events`]):
    /// whether it changed anything.
    fn settle_events(&mut self) -> CallResult<bool> {
        let (model, time) = (&mut self.model, self.time);
        crate::model::settle_events(time, || model.event_update(time)).map_err(|e| e.to_string())
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> CallResult {
        self.state = State::Terminated;
        Ok(())
    }

    /// fmi2Reset: back to Instantiated with every start value.
    pub fn reset(&mut self) -> CallResult {
        self.model = M::instantiate(self.resources.as_deref()).map_err(|e| e.to_string())?;
        self.state = State::Instantiated;
        self.time = 0.0;
        self.model.set_time(0.0);
        self.stop_time = None;
        self.tolerance = None;
        self.dirty = true;
        self.input_rates.fill(0.0);
        self.solver.forget();
        self.before_event.clear();
        Ok(())
    }

    /// fmi2DoStep.
    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult {
        // Two comparisons (NaN fails both); `is_finite() && h > 0.0` compiles to a dozen integer
        // instructions on every step.
        if !(h > 0.0 && h <= f64::MAX) {
            return Err(format!("communicationStepSize {h} must be finite and > 0"));
        }
        if !t.is_finite() || !near(t, self.time) {
            return Err(format!(
                "currentCommunicationPoint {t} does not match the FMU's time {} (relative tolerance {TIME_TOLERANCE})",
                self.time
            ));
        }
        if let Some(stop) = self.stop_time {
            if self.time + h > stop && !near(self.time + h, stop) {
                return Err(format!(
                    "the step to {} would pass the stopTime {stop} given at the start of the experiment",
                    self.time + h
                ));
            }
        }
        self.refresh()?;
        match self.model.solve_step(
            self.time,
            h,
            &self.input_rates,
            self.tolerance,
            &mut self.solver,
        ) {
            Ok(()) => {
                if self.logger.logs(Category::Solver) && M::info().capabilities.solver_statistics {
                    let work = self.solver.last_step;
                    self.logger.debug(Category::Solver, || {
                        format!("the step from t = {} over {h} s: {work}", self.time)
                    });
                }
            }
            Err(e) => {
                self.state = State::Error;
                return Err(format!("the step from t = {} failed: {e}", self.time));
            }
        }
        self.time += h;
        self.model.set_time(self.time);
        // A ramped input ends the step at its ramped value, and is held from there unless the
        // host sets it again: the rates described the inputs at the point just left.
        if self.input_rates.iter().all(|&r| r == 0.0) {
            return Ok(());
        }
        let vars = Self::variables();
        for (&row, rate) in self
            .derived
            .continuous_inputs
            .iter()
            .zip(&mut self.input_rates)
        {
            if let Value::Real {
                get,
                set: Some(set),
                ..
            } = vars[row].value
            {
                if *rate != 0.0 {
                    let end = get(&self.model) + *rate * h;
                    set(&mut self.model, end).map_err(|e| {
                        format!(
                            "'{}' could not take its ramped value {end}: {e}",
                            vars[row].name
                        )
                    })?;
                }
            }
            *rate = 0.0;
        }
        Ok(())
    }

    /// What a set call does with a value for `v` in the present state (FMI 2.0 sections 3.2.3 and
    /// 4.2.4), or why it is refused. In continuous-time mode a discrete input or tunable parameter
    /// changes only in event mode, but hosts set every input wherever they evaluate the model
    /// (fmpy in its root function, at the instant of an input's change too): the value it has, or
    /// had before the event at this instant, is no change; another is not set, with a warning.
    /// `unchanged` says whether the value is no change (asked only in continuous-time mode).
    fn may_set(
        &self,
        row: usize,
        v: &Variable<M>,
        unchanged: impl FnOnce() -> bool,
    ) -> CallResult<Setting> {
        // The per-step case, decided once per row and state when the FMU was described.
        if self.derived.set_now[row].contains(self.state) {
            return Ok(Setting::Apply);
        }
        match set_rule(v, self.state) {
            SetRule::Apply => return Ok(Setting::Apply),
            SetRule::InEventMode => {
                return Ok(if unchanged() {
                    Setting::Unchanged
                } else {
                    Setting::NotInThisMode
                });
            }
            SetRule::Refused => {}
        }
        let rule = match self.state {
            State::StepComplete | State::EventMode => {
                "after initialization only inputs and tunable parameters may be set"
            }
            State::ContinuousTimeMode => {
                "in continuous-time mode only continuous inputs may be set (discrete inputs and tunable parameters in event mode)"
            }
            State::InitializationMode => {
                "in initialization mode only inputs and variables with initial=exact may be set"
            }
            _ => "only inputs and variables with a start value may be set",
        };
        Err(format!(
            "'{}' ({:?}, {:?}) may not be set in state {}: {rule}",
            v.name, v.causality, v.variability, self.state
        ))
    }

    /// In event mode, before row `row` takes `value`: keeps the value it has, if the event changes
    /// it for the first time at this instant (only here, off the per-step path, is a value written
    /// out).
    fn record_before_event(&mut self, row: usize, value: &dyn std::fmt::Debug) {
        if !near(self.event_time, self.time) {
            self.before_event.clear();
            self.event_time = self.time;
        }
        if self.before_event.iter().any(|(r, _)| *r == row) {
            return;
        }
        let present = Self::variables()[row].value.present(&self.model);
        if present != format!("{value:?}") {
            self.before_event.push((row, present));
        }
    }

    /// Whether `value` is what row `row` had before the event at the present instant.
    fn had_before_event(&self, row: usize, value: &dyn std::fmt::Debug) -> bool {
        near(self.event_time, self.time)
            && self
                .before_event
                .iter()
                .any(|(r, before)| *r == row && *before == format!("{value:?}"))
    }

    /// The name of the floating-point type in this instance's standard, for log lines.
    pub(crate) fn real_name(&self) -> &'static str {
        match self.standard {
            Standard::Fmi2 => "Real",
            Standard::Fmi3 => BaseType::Real.fmi3_name(),
        }
    }

    /// The name of the set function of `t` in this instance's standard, for log lines.
    fn set_function(&self, t: BaseType) -> &'static str {
        let f = match t {
            BaseType::Real => Func::SetReal,
            BaseType::Integer => Func::SetInteger,
            BaseType::Boolean => Func::SetBoolean,
            BaseType::String => Func::SetString,
            BaseType::Enumeration => Func::SetInt64,
        };
        f.name_in(self.standard)
    }

    /// Sets `values` at `vrs` of base type `t`, all or nothing: every value is checked first, and the
    /// model is restored if one of its setters refuses a value.
    fn set<T: Copy + PartialEq + std::fmt::Debug>(
        &mut self,
        t: BaseType,
        vrs: &[u32],
        values: &[T],
        check: impl Fn(&Variable<M>, T) -> CallResult,
        apply: impl Fn(&Variable<M>, &mut M, T) -> CallResult,
        read: impl Fn(&Variable<M>, &M) -> Option<T>,
    ) -> CallResult<Status> {
        // A host's per-step inputs: continuous inputs that may be set now, each checked, then
        // applied (one refused by its setter puts back those before it by their old values): no
        // update, no event bookkeeping, no second lookup.
        if vrs.len() <= READ_BACK {
            let mut rows = [0; READ_BACK];
            let mut all_inputs = true;
            for (row, &vr) in rows.iter_mut().zip(vrs) {
                *row = self.row_index(vr, t)?;
                all_inputs &= self.derived.continuous_input[*row]
                    && self.derived.set_now[*row].contains(self.state);
            }
            let rows = &rows[..vrs.len()];
            if all_inputs {
                for (&row, &value) in rows.iter().zip(values) {
                    check(&Self::variables()[row], value)?;
                }
                let mut old: [Option<T>; READ_BACK] = [None; READ_BACK];
                for (i, (&row, &value)) in rows.iter().zip(values).enumerate() {
                    let v = &Self::variables()[row];
                    if i + 1 < rows.len() {
                        old[i] = read(v, &self.model);
                    }
                    if let Err(e) = apply(v, &mut self.model, value) {
                        Self::put_back(&mut self.model, &rows[..i], &old, &apply);
                        return Err(e);
                    }
                }
                // The derivative the solver carried was the one at the old inputs.
                self.solver.derivative_valid = false;
                return Ok(Status::Ok);
            }
        }
        // What the call does with each row: in continuous-time mode a discrete value that it has,
        // or had just before the event at this instant, is no change.
        let setting = |inst: &Self, row: usize, value: T| {
            let v = &Self::variables()[row];
            inst.may_set(row, v, || {
                // A value that cannot be read back (a string) is compared as the log writes it.
                let has = read(v, &inst.model).map_or_else(
                    || v.value.present(&inst.model) == format!("{value:?}"),
                    |old| old == value,
                );
                has || inst.had_before_event(row, &value)
            })
        };
        // Check everything first (no allocation: rows are looked up again below). Continuous
        // inputs are read as they are; parameters and discrete inputs (which may switch what the
        // model computes) go through the model's update.
        let mut needs_update = false;
        let mut not_now = None;
        for (&vr, &value) in vrs.iter().zip(values) {
            let row = self.row_index(vr, t)?;
            let v = &Self::variables()[row];
            match setting(self, row, value)? {
                Setting::Apply => {}
                Setting::Unchanged => {
                    self.logger.call(|| {
                        let present = v.value.present(&self.model);
                        let what = if present == format!("{value:?}") {
                            "the value it has".to_string()
                        } else {
                            format!("its value before the event at t = {}", self.time)
                        };
                        format!(
                            "{}: '{}' = {value:?} in state ContinuousTimeMode is {what}: \
                             no change, it stays {present}",
                            self.set_function(t),
                            v.name
                        )
                    });
                    continue;
                }
                Setting::NotInThisMode => {
                    not_now.get_or_insert((v, value));
                }
            }
            check(v, value)?;
            needs_update |= !self.derived.continuous_input[row];
        }
        // A change that must wait for event mode: the call sets nothing, and says so.
        if let Some((v, value)) = not_now {
            self.logger.status(
                Status::Warning,
                &format!(
                    "{}: '{}' ({:?}, {:?}) = {value:?} not set in state \
                     ContinuousTimeMode at t = {} (it stays {}): discrete inputs and tunable \
                     parameters change only in event mode ({}); nothing of this \
                     call was set",
                    self.set_function(t),
                    v.name,
                    v.causality,
                    v.variability,
                    self.time,
                    v.value.present(&self.model),
                    Func::EnterEventMode.name_in(self.standard),
                ),
            );
            return Ok(Status::Warning);
        }
        // After initialization the model's own rules (between parameters, say) are checked at once,
        // so that a refused value is refused by the call that set it and changes nothing.
        let check_now =
            needs_update && matches!(self.state, State::StepComplete | State::EventMode);
        // A setter that refuses a value after others went in: the earlier ones are put back, by
        // their old values where a few rows can be read back (a host's per-step inputs: no copy
        // of the model), else from a copy of the model.
        // Every row of one call has the base type `t`, so the first tells whether `t` reads back.
        let read_back = !check_now
            && (2..=READ_BACK).contains(&vrs.len())
            && self
                .row(vrs[0], t)
                .is_ok_and(|v| read(v, &self.model).is_some());
        let backup =
            (!read_back && (vrs.len() > 1 || check_now)).then(|| (self.model.clone(), self.dirty));
        let restore = |inst: &mut Self, backup: Option<(M, bool)>| {
            if let Some((model, dirty)) = backup {
                inst.model = model;
                inst.dirty = dirty;
            }
        };
        let dirty_before = self.dirty;
        let recorded_before = self.before_event.len();
        let mut old: [Option<T>; READ_BACK] = [None; READ_BACK];
        let mut applied = [0; READ_BACK];
        for (i, (&vr, &value)) in vrs.iter().zip(values).enumerate() {
            let row = self.row_index(vr, t)?;
            let v = &Self::variables()[row];
            match self.state {
                // Continuous-time mode sets its continuous inputs only: past the checks above, every
                // other row of the call is no change.
                State::ContinuousTimeMode if !self.derived.continuous_input[row] => continue,
                State::EventMode if !self.derived.continuous_input[row] => {
                    self.record_before_event(row, &value);
                }
                _ => {}
            }
            if read_back {
                old[i] = read(v, &self.model);
                applied[i] = row;
            }
            if let Err(e) = apply(v, &mut self.model, value) {
                if read_back {
                    Self::put_back(&mut self.model, &applied[..i], &old, &apply);
                    self.dirty = dirty_before;
                } else {
                    restore(self, backup);
                }
                self.before_event.truncate(recorded_before);
                return Err(e);
            }
        }
        self.dirty |= needs_update;
        // What the solver carried was the derivative at the old values; a parameter or discrete
        // input may change the problem itself.
        self.solver.derivative_valid = false;
        if needs_update {
            self.solver.forget();
        }
        if check_now {
            if let Err(e) = self.refresh() {
                restore(self, backup);
                self.before_event.truncate(recorded_before);
                return Err(format!("refused, nothing changed: {e}"));
            }
        }
        Ok(Status::Ok)
    }

    /// Puts back the values a set call applied at `rows` before a setter refused the next one, last
    /// first, each by its old value (`None`: a row the call did not apply). An old value was
    /// accepted before, so it is accepted again.
    fn put_back<T: Copy>(
        model: &mut M,
        rows: &[usize],
        old: &[Option<T>],
        apply: &impl Fn(&Variable<M>, &mut M, T) -> CallResult,
    ) {
        for (&row, was) in rows.iter().zip(old).rev() {
            if let Some(was) = *was {
                let _ = apply(&Self::variables()[row], model, was);
            }
        }
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult<Status> {
        self.set(
            BaseType::Real,
            vrs,
            values,
            |v, x| {
                let Value::Real {
                    min,
                    min_exclusive,
                    max,
                    ..
                } = v.value
                else {
                    unreachable!("row() returned a Real");
                };
                if !x.is_finite() {
                    return Err(format!("'{}' = {x} is invalid: must be finite", v.name));
                }
                bounds(v.name, x, (min, min_exclusive), max)
            },
            |v, m, x| match v.value {
                Value::Real { set: Some(set), .. } => set(m, x).map_err(|e| e.to_string()),
                _ => Err(format!("'{}' cannot be set", v.name)),
            },
            |v, m| match v.value {
                Value::Real { get, .. } => Some(get(m)),
                _ => None,
            },
        )
    }

    /// fmi2SetInteger (an enumeration's too: FMI 2.0 numbers them with the Integers), fmi3SetInt32.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> CallResult<Status> {
        self.set_integers(BaseType::Integer, vrs, values)
    }

    /// fmi3SetInt64 of enumerations: a value that is no item is refused, with the items.
    pub fn set_enumeration(&mut self, vrs: &[u32], values: &[i64]) -> CallResult<Status> {
        let mut narrow = Vec::with_capacity(values.len());
        for (&vr, &x) in vrs.iter().zip(values) {
            match i32::try_from(x) {
                Ok(x) => narrow.push(x),
                Err(_) => {
                    let v = self.row(vr, BaseType::Enumeration)?;
                    return Err(no_item(v, x));
                }
            }
        }
        self.set_integers(BaseType::Enumeration, vrs, &narrow)
    }

    fn set_integers(&mut self, t: BaseType, vrs: &[u32], values: &[i32]) -> CallResult<Status> {
        self.set(
            t,
            vrs,
            values,
            |v, x| match v.value {
                Value::Integer {
                    enumeration: Some(e),
                    ..
                } if e.item(x).is_none() => Err(no_item(v, i64::from(x))),
                Value::Integer { min, max, .. } => bounds(v.name, x, (min, false), max),
                _ => unreachable!("row() returned an Integer"),
            },
            |v, m, x| match v.value {
                Value::Integer { set: Some(set), .. } => set(m, x).map_err(|e| e.to_string()),
                _ => Err(format!("'{}' cannot be set", v.name)),
            },
            |v, m| match v.value {
                Value::Integer { get, .. } => Some(get(m)),
                _ => None,
            },
        )
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> CallResult<Status> {
        self.set(
            BaseType::Boolean,
            vrs,
            values,
            |_, _| Ok(()),
            |v, m, x| match v.value {
                Value::Boolean { set: Some(set), .. } => set(m, x).map_err(|e| e.to_string()),
                _ => Err(format!("'{}' cannot be set", v.name)),
            },
            |v, m| match v.value {
                Value::Boolean { get, .. } => Some(get(m)),
                _ => None,
            },
        )
    }

    /// fmi2SetString.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> CallResult<Status> {
        self.set(
            BaseType::String,
            vrs,
            values,
            |_, _| Ok(()),
            |v, m, x| match v.value {
                Value::String { set: Some(set), .. } => set(m, x).map_err(|e| e.to_string()),
                _ => Err(format!("'{}' cannot be set", v.name)),
            },
            // A string's old value is owned, not a `&str` of the host's: the model is copied.
            |_, _| None,
        )
    }

    fn get<T>(
        &mut self,
        t: BaseType,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&Variable<M>, &M) -> T,
    ) -> CallResult {
        self.refresh()?;
        // Every reference is checked before anything is written.
        for &vr in vrs {
            self.row(vr, t)?;
        }
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            *slot = read(self.row(vr, t)?, &self.model);
        }
        Ok(())
    }

    /// fmi2GetReal and fmi3GetFloat64.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        if self.standard == Standard::Fmi3 {
            let rows = self.derived.types.len() as u32;
            if vrs
                .iter()
                .any(|&vr| (vr == 0 && self.derived.added_time) || vr > rows)
            {
                return self.get_float64_beyond_rows(vrs, out);
            }
        }
        self.get(BaseType::Real, vrs, out, |v, m| match v.value {
            Value::Real { get, .. } => get(m),
            _ => unreachable!("row() returned a Real"),
        })
    }

    /// fmi3GetFloat64 of references that include `time` (0) or the event indicators (after the
    /// rows): FMI 3.0 makes both variables.
    #[cold]
    fn get_float64_beyond_rows(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        let rows = self.derived.types.len();
        let indicators = M::info().capabilities.event_indicators;
        for &vr in vrs {
            let r = vr as usize;
            if (r == 0 && !self.derived.added_time) || r > rows + indicators {
                return Err(self.unknown_reference(vr, BaseType::Real));
            }
            if (1..=rows).contains(&r) {
                self.row(vr, BaseType::Real)?;
            }
        }
        self.refresh()?;
        let mut z = vec![0.0; indicators];
        if vrs.iter().any(|&vr| vr as usize > rows) {
            self.get_event_indicators(&mut z)?;
        }
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            let r = vr as usize;
            *slot = if r == 0 {
                self.time
            } else if r > rows {
                z[r - rows - 1]
            } else {
                match self.row(vr, BaseType::Real)?.value {
                    Value::Real { get, .. } => get(&self.model),
                    _ => unreachable!("row() returned a Real"),
                }
            };
        }
        Ok(())
    }

    /// fmi2GetInteger.
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        self.get(BaseType::Integer, vrs, out, |v, m| match v.value {
            Value::Integer { get, .. } => get(m),
            _ => unreachable!("row() returned an Integer"),
        })
    }

    /// fmi3GetInt64 of enumerations: their items' values.
    pub fn get_enumeration(&mut self, vrs: &[u32], out: &mut [i64]) -> CallResult {
        self.get(BaseType::Enumeration, vrs, out, |v, m| match v.value {
            Value::Integer { get, .. } => i64::from(get(m)),
            _ => unreachable!("row() returned an Enumeration"),
        })
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> CallResult {
        self.get(BaseType::Boolean, vrs, out, |v, m| match v.value {
            Value::Boolean { get, .. } => get(m),
            _ => unreachable!("row() returned a Boolean"),
        })
    }

    /// fmi2GetString: the strings stay owned by the instance until its next fmi2GetString.
    pub fn get_string(&mut self, vrs: &[u32]) -> CallResult<&[CString]> {
        let mut texts = vec![String::new(); vrs.len()];
        self.get(BaseType::String, vrs, &mut texts, |v, m| match v.value {
            Value::String { get, .. } => get(m),
            _ => unreachable!("row() returned a String"),
        })?;
        self.strings = texts
            .into_iter()
            .map(|s| CString::new(s).map_err(|e| format!("string value contains NUL: {e}")))
            .collect::<CallResult<_>>()?;
        Ok(&self.strings)
    }

    fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            model: self.model.clone(),
            time: self.time,
            state: self.state,
            dirty: self.dirty,
            input_rates: self.input_rates.clone(),
            solver: self.solver.clone(),
        }
    }

    fn restore_snapshot(&mut self, s: &Snapshot<M>) {
        self.model = s.model.clone();
        self.time = s.time;
        self.state = s.state;
        self.dirty = s.dirty;
        self.input_rates.copy_from_slice(&s.input_rates);
        self.solver.clone_from(&s.solver);
        self.before_event.clear();
    }

    /// Whether `ptr` is an FMU state this instance handed out and has not freed.
    fn owned_snapshot(&self, ptr: *const ()) -> Option<usize> {
        self.snapshots
            .iter()
            .position(|b| std::ptr::eq(&**b as *const Snapshot<M> as *const (), ptr))
    }

    /// fmi2GetFMUstate: a new state, or `existing` overwritten when it is one of ours.
    pub fn get_fmu_state(&mut self, existing: *const ()) -> CallResult<*const ()> {
        let snap = self.snapshot();
        self.store_snapshot(snap, existing)
    }

    /// Keeps `snap` as a new FMU state, or in place of `existing` when that is one of ours.
    fn store_snapshot(&mut self, snap: Snapshot<M>, existing: *const ()) -> CallResult<*const ()> {
        let boxed = match self.owned_snapshot(existing) {
            Some(i) => {
                *self.snapshots[i] = snap;
                &self.snapshots[i]
            }
            None if existing.is_null() => {
                self.snapshots.push(Box::new(snap));
                &self.snapshots[self.snapshots.len() - 1]
            }
            None => {
                return Err(format!(
                "FMUstate {existing:p} was not created by this instance (pass NULL for a new one)"
            ))
            }
        };
        Ok(&**boxed as *const Snapshot<M> as *const ())
    }

    fn known_snapshot(&self, ptr: *const ()) -> CallResult<usize> {
        self.owned_snapshot(ptr)
            .ok_or_else(|| format!("FMUstate {ptr:p} is not a live state of this instance"))
    }

    /// fmi2SetFMUstate.
    pub fn set_fmu_state(&mut self, ptr: *const ()) -> CallResult {
        let i = self.known_snapshot(ptr)?;
        let s = (*self.snapshots[i]).clone();
        self.restore_snapshot(&s);
        Ok(())
    }

    /// fmi2FreeFMUstate (NULL is fine and does nothing).
    pub fn free_fmu_state(&mut self, ptr: *const ()) -> CallResult {
        if ptr.is_null() {
            return Ok(());
        }
        let i = self.known_snapshot(ptr)?;
        self.snapshots.swap_remove(i);
        Ok(())
    }

    /// The serialized bytes of one of our FMU states.
    pub fn serialize(&self, ptr: *const ()) -> CallResult<Vec<u8>> {
        let s = &self.snapshots[self.known_snapshot(ptr)?];
        let mut payload = Writer::new();
        payload.f64(s.time);
        payload.u32(state_code(s.state));
        for &r in &s.input_rates {
            payload.f64(r);
        }
        payload.f64(s.solver.next_step.value());
        let carried = if s.solver.derivative_valid {
            &s.solver.derivative[..]
        } else {
            &[]
        };
        payload.u64(carried.len() as u64);
        for &d in carried {
            payload.f64(d);
        }
        let words = match &s.solver.implicit {
            Some(c) if s.solver.derivative_valid => c.words(),
            _ => vec![],
        };
        payload.u64(words.len() as u64);
        for &w in &words {
            payload.f64(w);
        }
        s.model.save(&mut payload);
        let payload = payload.into_bytes();
        let mut w = Writer::new();
        w.raw(STATE_MAGIC);
        w.u32(STATE_FORMAT_VERSION);
        w.str(Self::guid()?);
        w.u64(payload.len() as u64);
        w.u64(checksum(&payload));
        w.raw(&payload);
        Ok(w.into_bytes())
    }

    /// fmi2DeSerializeFMUstate: checks the header, then the payload, before anything is kept.
    pub fn deserialize(&mut self, bytes: &[u8], existing: *const ()) -> CallResult<*const ()> {
        let snap = self
            .parse_state(bytes)
            .map_err(|e| format!("serialized state refused: {e}"))?;
        self.store_snapshot(snap, existing)
    }

    fn parse_state(&self, bytes: &[u8]) -> CallResult<Snapshot<M>> {
        let e = |e: crate::model::ModelError| e.to_string();
        let mut r = Reader::new(bytes);
        if r.raw(STATE_MAGIC.len()).map_err(e)? != STATE_MAGIC {
            return Err("it does not start with the format tag of this exporter".into());
        }
        let version = r.u32().map_err(e)?;
        if version != STATE_FORMAT_VERSION {
            return Err(format!(
                "format version {version}, this FMU reads version {STATE_FORMAT_VERSION}"
            ));
        }
        let guid = r.str().map_err(e)?;
        let own = Self::guid()?;
        if guid != own {
            return Err(format!(
                "it belongs to the FMU with GUID {guid}, this is {own}"
            ));
        }
        let len = r.u64().map_err(e)?;
        let sum = r.u64().map_err(e)?;
        if len != r.remaining() as u64 {
            return Err(format!(
                "payload length {len} does not match the {} bytes that follow",
                r.remaining()
            ));
        }
        let payload = r.raw(r.remaining()).map_err(e)?;
        if checksum(payload) != sum {
            return Err("checksum mismatch: the bytes are corrupted".into());
        }
        let mut p = Reader::new(payload);
        let time = p.f64().map_err(e)?;
        if !time.is_finite() {
            return Err(format!("time {time} is not finite"));
        }
        let code = p.u32().map_err(e)?;
        let state = *State::ALL
            .get(code as usize)
            .ok_or_else(|| format!("lifecycle state code {code} is unknown"))?;
        if !state.belongs_to(self.interface) || state == State::Fatal {
            return Err(format!(
                "lifecycle state {state} cannot be restored into a {} instance",
                self.interface
            ));
        }
        let mut input_rates = vec![0.0; self.input_rates.len()];
        for r in input_rates.iter_mut() {
            *r = p.f64().map_err(e)?;
            if !r.is_finite() {
                return Err(format!("input derivative {r} is not finite"));
            }
        }
        let next_step = p.f64().map_err(e)?;
        if !(next_step.is_finite() && next_step >= 0.0) {
            return Err(format!(
                "the solver's next step {next_step} is not a step size (finite, >= 0)"
            ));
        }
        let states = self.derived.states.len();
        let carried = p.u64().map_err(e)?;
        if carried != 0 && carried != states as u64 {
            return Err(format!(
                "{carried} carried state derivatives for a model of {states} states"
            ));
        }
        let mut derivative = Vec::with_capacity(states);
        for _ in 0..carried {
            let d = p.f64().map_err(e)?;
            if !d.is_finite() {
                return Err(format!("carried state derivative {d} is not finite"));
            }
            derivative.push(d);
        }
        let count = p.u64().map_err(e)?;
        let expected = crate::derive::carried_words(states) as u64;
        if count != 0 && count != expected {
            return Err(format!(
                "{count} numbers of a carried implicit integration, which has {expected} for a \
                 model of {states} states"
            ));
        }
        let mut words = Vec::with_capacity(count as usize);
        for _ in 0..count {
            words.push(p.f64().map_err(e)?);
        }
        let solver = SolverMemory {
            next_step: crate::derive::Proposal::of(next_step),
            derivative_valid: carried != 0 || count != 0,
            derivative,
            implicit: (count != 0).then(|| {
                Box::new(crate::model::SavedIntegration(words))
                    as Box<dyn crate::model::CarriedIntegration>
            }),
            last_step: Default::default(),
        };
        let model = M::restore(&mut p, self.resources.as_deref()).map_err(e)?;
        p.finish().map_err(e)?;
        Ok(Snapshot {
            model,
            time,
            state,
            dirty: true,
            input_rates,
            solver,
        })
    }
}

/// Why `x` is refused for the enumeration variable `v`: it is no item.
fn no_item<M>(v: &Variable<M>, x: i64) -> String {
    let listing = match v.value {
        Value::Integer {
            enumeration: Some(e),
            ..
        } => format!("{}: {}", e.name, e.listing()),
        _ => String::new(),
    };
    format!(
        "'{}' = {x} is refused: it is no item of the enumeration {listing}",
        v.name
    )
}

/// Checks `x` against the row's range; `min_exclusive` refuses `min` itself.
fn bounds<T: PartialOrd + std::fmt::Display + Copy>(
    name: &str,
    x: T,
    (min, min_exclusive): (Option<T>, bool),
    max: Option<T>,
) -> CallResult {
    let low = min.is_some_and(|m| x < m || (min_exclusive && x == m));
    let high = max.is_some_and(|m| x > m);
    if low || high {
        return Err(format!(
            "'{name}' = {x} is outside its range {}",
            range_text(min.map(|m| (m, min_exclusive)), max)
        ));
    }
    Ok(())
}

/// A range as the log lines and the documentation write it: `[0, inf)`, `(0, inf)`, `[0, 22]`.
pub fn range_text<T: std::fmt::Display>(min: Option<(T, bool)>, max: Option<T>) -> String {
    let (open, low) = match min {
        Some((m, true)) => ('(', m.to_string()),
        Some((m, false)) => ('[', m.to_string()),
        None => ('(', "-inf".to_string()),
    };
    let (high, close) = max.map_or(("inf".to_string(), ')'), |m| (m.to_string(), ']'));
    format!("{open}{low}, {high}{close}")
}

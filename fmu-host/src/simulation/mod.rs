//! A whole run of an FMU of either standard in any interface, as fmpy's `simulate_fmu` and
//! fmusim make one: start values, an input table, results at every output point of every output
//! of every type. Model Exchange is integrated here, by the Dormand-Prince 5(4) of the crate
//! differential-equations under error control, its state events located on the solver's dense
//! output by the FMU's event indicators, its time and step events handled where they fall. FMI
//! 3.0's Scheduled Execution has each time-based input clock's model partition activated at its
//! ticks.
//!
//! ```no_run
//! use fmu_host::simulation::{simulate, Settings};
//! let run = simulate("BouncingBall.fmu", Settings { stop_time: Some(3.0), ..Default::default() })?;
//! let h = run.column("h").expect("an output");
//! println!("{} rows; h at the end {:?}", run.time.len(), h.number(run.time.len() - 1));
//! # Ok::<(), fmu_host::Error>(())
//! ```

mod adapters;
mod clocks;
mod inputs;
mod states;
mod values;

pub use inputs::{Cell, Inputs};
pub use values::Series;

use crate::{Error, Interface, Options, Status};
use differential_equations::interpolate::Interpolation;
use differential_equations::methods::ExplicitRungeKutta;
use differential_equations::ode::{OrdinaryNumericalMethod, ODE};
use differential_equations::traits::State;
use model_description::{Causality, DefaultExperiment};
use states::States;
use std::cell::RefCell;
use std::path::Path;
use values::{Buffer, Kind};

/// What a run is asked to do; every field has the default fmpy gives it.
#[derive(Default)]
pub struct Settings {
    /// The interface; by default Co-Simulation where the FMU has it, else Model Exchange, else
    /// Scheduled Execution.
    pub interface: Option<Interface>,
    /// The start time; by default the description's default experiment's, else 0.
    pub start_time: Option<f64>,
    /// The stop time; by default the default experiment's, else 1 s after the start.
    pub stop_time: Option<f64>,
    /// The time between output points (Co-Simulation's communication step); by default the
    /// default experiment's step size, else a 500th of the run.
    pub output_interval: Option<f64>,
    /// The relative tolerance of Model Exchange's solver (also given to the FMU); by default the
    /// default experiment's, else 1e-6.
    pub tolerance: Option<f64>,
    /// Start values as text, set before initialization: parsed by the variable's type (an
    /// array's elements separated by white space, a Boolean true or false, a Binary in hex).
    /// FMI 3.0's structural parameters are set first, in Configuration Mode; the arrays they size
    /// have the sizes in force after it for the rest of the run.
    pub start_values: Vec<(String, String)>,
    /// Input signals.
    pub inputs: Option<Inputs>,
    /// The variables to record; by default every output (clocks aside).
    pub outputs: Vec<String>,
    /// How the instance is made (logging, a callback for its messages).
    pub options: Options,
}

/// A finished run: a row per output point.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The model's name.
    pub model: String,
    /// The interface it ran in.
    pub interface: Interface,
    /// The column names: each variable's name, an array's elements as `name[i,j]` (1-based).
    pub names: Vec<String>,
    /// The time of each row.
    pub time: Vec<f64>,
    /// Each column's values, one per row.
    pub columns: Vec<Series>,
    /// Why the run ended before the stop time, where it did: the FMU asked to terminate, or
    /// refused a step with Discard (what it logged included).
    pub ended_early: Option<String>,
    /// Model Exchange: the solver's accepted steps.
    pub steps: u64,
    /// Model Exchange: the events handled after initialization (state, time, step, input and
    /// clock events).
    pub events: u64,
    /// Each output clock of an FMI 3.0 FMU with the times it ticked.
    pub ticks: Vec<(String, Vec<f64>)>,
    /// The rules of its standard that the model description breaks (fmpy refuses such an FMU;
    /// a run goes on where it can, and says so).
    pub broken_rules: Vec<String>,
}

impl Run {
    /// The values of the column called `name`.
    pub fn column(&self, name: &str) -> Option<&Series> {
        let k = self.names.iter().position(|n| n == name)?;
        Some(&self.columns[k])
    }

    /// The results as CSV: a header `time,name,...` (a name with a comma or quote quoted), then
    /// a row per output point.
    pub fn write_csv(&self, out: &mut impl std::io::Write) -> std::io::Result<()> {
        let quote = |n: &str| {
            if n.contains([',', '"']) {
                format!("\"{}\"", n.replace('"', "\"\""))
            } else {
                n.to_string()
            }
        };
        let header: Vec<String> = std::iter::once("time".to_string())
            .chain(self.names.iter().map(|n| quote(n)))
            .collect();
        writeln!(out, "{}", header.join(","))?;
        for (row, t) in self.time.iter().enumerate() {
            write!(out, "{t:?}")?;
            for c in &self.columns {
                write!(out, ",{}", quote(&c.text(row)))?;
            }
            writeln!(out)?;
        }
        Ok(())
    }
}

/// Runs the FMU at `path`, of whichever standard it is.
pub fn simulate(path: impl AsRef<Path>, settings: Settings) -> Result<Run, Error> {
    let path = path.as_ref();
    if crate::fmi_version(path)?.starts_with("3.") {
        simulate3(&crate::fmi3::Fmu::load(path)?, settings)
    } else {
        simulate2(&crate::Fmu::load(path)?, settings)
    }
}

/// Runs an FMI 2.0 FMU.
pub fn simulate2(fmu: &crate::Fmu, settings: Settings) -> Result<Run, Error> {
    let d = fmu.description();
    let about = About {
        model: &d.model_name,
        co_simulation: d.co_simulation.is_some(),
        variable_steps: d
            .co_simulation
            .as_ref()
            .is_some_and(|c| c.can_handle_variable_communication_step_size),
        has_event_mode: false,
        model_exchange: d.model_exchange.is_some(),
        scheduled_execution: false,
        experiment: d.default_experiment.as_ref(),
        variables: adapters::variables2(d),
        broken_rules: model_description::validate(d)
            .err()
            .map(|v| vec![v.to_string()])
            .unwrap_or_default(),
    };
    about.run(settings, |interface, options| {
        fmu.instantiate_with("simulation", interface, options)
    })
}

/// Runs an FMI 3.0 FMU.
pub fn simulate3(fmu: &crate::fmi3::Fmu, settings: Settings) -> Result<Run, Error> {
    let d = fmu.description();
    let about = About {
        model: &d.model_name,
        co_simulation: d.co_simulation.is_some(),
        variable_steps: d
            .co_simulation
            .as_ref()
            .is_some_and(|c| c.can_handle_variable_communication_step_size),
        has_event_mode: d.co_simulation.as_ref().is_some_and(|c| c.has_event_mode),
        model_exchange: d.model_exchange.is_some(),
        scheduled_execution: d.scheduled_execution.is_some(),
        experiment: d.default_experiment.as_ref(),
        variables: adapters::variables3(d),
        broken_rules: model_description::fmi3::check3(d),
    };
    about.run(settings, |interface, options| {
        fmu.instantiate_with("simulation", interface, options)
    })
}

/// What a run needs of a description, of either standard.
struct About<'a> {
    model: &'a str,
    co_simulation: bool,
    /// canHandleVariableCommunicationStepSize of its Co-Simulation.
    variable_steps: bool,
    /// FMI 3.0: hasEventMode of its Co-Simulation.
    has_event_mode: bool,
    model_exchange: bool,
    scheduled_execution: bool,
    experiment: Option<&'a DefaultExperiment>,
    variables: Vec<Var>,
    broken_rules: Vec<String>,
}

impl About<'_> {
    /// The instance made for the interface chosen, and its run.
    fn run<I: Driver>(
        &self,
        mut settings: Settings,
        instantiate: impl FnOnce(Interface, Options) -> Result<I, Error>,
    ) -> Result<Run, Error> {
        let interface = choose(
            self.model,
            settings.interface,
            [
                self.co_simulation,
                self.model_exchange,
                self.scheduled_execution,
            ],
        )?;
        let mut options = std::mem::take(&mut settings.options);
        // A Co-Simulation runs with Event Mode where the FMU has it and clocks to activate or
        // read.
        options.event_mode = interface == Interface::CoSimulation
            && self.has_event_mode
            && clocks::Clocks::new(&self.variables).any();
        let event_mode = options.event_mode;
        let instance = instantiate(interface, options)?;
        run(&instance, self, interface, event_mode, settings)
    }
}

fn choose(model: &str, asked: Option<Interface>, offered: [bool; 3]) -> Result<Interface, Error> {
    const ORDER: [Interface; 3] = [
        Interface::CoSimulation,
        Interface::ModelExchange,
        Interface::ScheduledExecution,
    ];
    let interface = asked
        .or_else(|| (0..3).find(|&k| offered[k]).map(|k| ORDER[k]))
        .unwrap_or(Interface::CoSimulation);
    if !offered[ORDER.iter().position(|&i| i == interface).unwrap_or(0)] {
        return Err(Error::NoInterface {
            model: model.to_string(),
            interface: interface.name(),
        });
    }
    Ok(interface)
}

/// A variable as a run sees it, of either standard (an alias is a variable of its own name).
#[derive(Clone)]
pub(crate) struct Var {
    pub(crate) name: String,
    pub(crate) vr: u32,
    pub(crate) kind: Kind,
    /// The type's name in the FMU's own standard (`Real`, `UInt8`, ...), for messages.
    pub(crate) type_name: &'static str,
    pub(crate) causality: Causality,
    /// Of continuous variability (a float input then varies between rows).
    pub(crate) continuous: bool,
    /// The number of values (1 for a scalar); `None` for an array sized by a structural
    /// parameter the description does not resolve.
    pub(crate) elements: Option<usize>,
    /// An FMI 3.0 array's dimensions in force, for the names of its elements.
    pub(crate) dims: Vec<u64>,
    /// A clock's schedule.
    pub(crate) clock: Option<ClockInfo>,
}

/// What the description says of a clock's ticks.
#[derive(Clone, Copy)]
pub(crate) struct ClockInfo {
    pub(crate) variability: model_description::fmi3::IntervalVariability,
    /// intervalDecimal and shiftDecimal (a constant clock's are given here, not asked).
    pub(crate) interval: Option<f64>,
    pub(crate) shift: Option<f64>,
    /// Among clocks that tick together, the smaller the earlier activated.
    pub(crate) priority: Option<u32>,
}

impl Var {
    pub(crate) fn causality_name(&self) -> &'static str {
        match self.causality {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
            Causality::StructuralParameter => "structuralParameter",
        }
    }

    /// The columns of its values: its name, or an array's elements.
    fn column_names(&self) -> Vec<String> {
        element_names(&self.name, &self.dims)
    }
}

/// The names of the elements of an array `name` of dimensions `dims`, row-major and 1-based as
/// FMI 2.0 names them (`x[1,2]`); `name` itself for a scalar (no dimensions).
pub fn element_names(name: &str, dims: &[u64]) -> Vec<String> {
    if dims.is_empty() {
        return vec![name.to_string()];
    }
    let count: u64 = dims.iter().product();
    (0..count)
        .map(|k| {
            let (mut rest, mut index) = (k, vec![0; dims.len()]);
            for (slot, &n) in index.iter_mut().zip(dims).rev() {
                *slot = rest % n + 1;
                rest /= n;
            }
            let index: Vec<String> = index.iter().map(u64::to_string).collect();
            format!("{name}[{}]", index.join(","))
        })
        .collect()
}

pub(crate) fn find<'v>(variables: &'v [Var], name: &str) -> Result<&'v Var, Error> {
    variables
        .iter()
        .find(|v| v.name == name)
        .ok_or_else(|| Error::Simulation(format!("the model has no variable named {name:?}")))
}

/// What an event iteration ended with.
pub(crate) struct Update {
    pub(crate) again: bool,
    pub(crate) terminate: bool,
    pub(crate) next_time: Option<f64>,
}

/// How a Co-Simulation step ended.
pub(crate) struct StepEnd {
    /// The FMU asks to end the run.
    pub(crate) stop: Option<Stop>,
    /// FMI 3.0 with Event Mode: eventHandlingNeeded.
    pub(crate) event: bool,
}

/// A Co-Simulation FMU's request to end the run.
pub(crate) struct Stop {
    /// The time the FMU's values are of.
    pub(crate) at: f64,
    /// What the FMU said, for the message.
    pub(crate) why: String,
}

/// The calls a run makes, the same for both standards.
pub(crate) trait Driver {
    fn fmi3(&self) -> bool;
    fn get(&self, kind: Kind, refs: &[u32], into: &mut Buffer) -> Result<(), Error>;
    fn set(&self, kind: Kind, refs: &[u32], from: &Buffer) -> Result<(), Error>;
    fn enter_initialization(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: f64,
    ) -> Result<(), Error>;
    fn exit_initialization(&self) -> Result<(), Error>;
    /// A Co-Simulation step: whether the FMU asks to terminate, or for Event Mode.
    fn do_step(&self, t: f64, h: f64) -> Result<StepEnd, Error>;
    /// FMI 3.0 Co-Simulation with Event Mode: back to Step Mode.
    fn enter_step(&self) -> Result<(), Error>;
    fn terminate(&self) -> Result<(), Error>;
    /// The numbers of continuous states and event indicators (FMI 3.0's from the instance).
    fn counts(&self) -> Result<(usize, usize), Error>;
    fn set_time(&self, t: f64) -> Result<(), Error>;
    fn set_states(&self, x: &[f64]) -> Result<(), Error>;
    fn get_states(&self, x: &mut [f64]) -> Result<(), Error>;
    fn derivatives(&self, dx: &mut [f64]) -> Result<(), Error>;
    fn indicators(&self, z: &mut [f64]) -> Result<(), Error>;
    /// The continuous states' nominal values (their scale).
    fn nominals(&self, x: &mut [f64]) -> Result<(), Error>;
    fn enter_event_mode(&self) -> Result<(), Error>;
    fn update(&self) -> Result<Update, Error>;
    fn enter_continuous(&self) -> Result<(), Error>;
    /// fmi*CompletedIntegratorStep: (enter event mode, terminate).
    fn completed_step(&self) -> Result<(bool, bool), Error>;
    /// FMI 3.0's Configuration Mode, and the sizes of an array's dimensions in force after it
    /// (an FMI 2.0 FMU has no structural parameters to set).
    fn enter_configuration(&self) -> Result<(), Error>;
    fn exit_configuration(&self) -> Result<(), Error>;
    fn dimensions(&self, name: &str) -> Result<Vec<u64>, Error>;
    /// FMI 3.0's clocks (an FMI 2.0 FMU has none for a run to call these on).
    fn clock_interval(&self, vr: u32) -> Result<(f64, crate::fmi3::IntervalQualifier), Error>;
    fn clock_shift(&self, vr: u32) -> Result<f64, Error>;
    fn set_clock(&self, vr: u32, active: bool) -> Result<(), Error>;
    fn get_clock(&self, vr: u32) -> Result<bool, Error>;
    /// FMI 3.0's Scheduled Execution.
    fn activate_partition(&self, vr: u32, t: f64) -> Result<(), Error>;
    fn clock_update_requested(&self) -> bool;
}

/// The outputs to record, in groups of one type read in one call each.
struct Recorder {
    groups: Vec<(Kind, Vec<u32>, Buffer, Vec<usize>)>,
    time: Vec<f64>,
    columns: Vec<Series>,
}

impl Recorder {
    fn new(names: &[&Var], fmi3: bool) -> Result<(Recorder, Vec<String>), Error> {
        let mut groups: Vec<(Kind, Vec<u32>, Vec<usize>)> = vec![];
        let mut columns = vec![];
        let mut column_names = vec![];
        for v in names {
            if v.kind == Kind::Clock {
                return Err(Error::Simulation(format!(
                    "{} is a Clock: a run records the values of variables, not clock ticks",
                    v.name
                )));
            }
            let n = v.elements.ok_or_else(|| Error::ArrayVariable {
                name: v.name.clone(),
                elements: None,
            })?;
            let first = columns.len();
            let probe = v.kind.buffer(1, fmi3);
            for name in v.column_names().into_iter().take(n) {
                columns.push(probe.series());
                column_names.push(name);
            }
            let slots = first..first + n;
            match groups.iter_mut().find(|g| g.0 == v.kind) {
                Some(g) => {
                    g.1.push(v.vr);
                    g.2.extend(slots);
                }
                None => groups.push((v.kind, vec![v.vr], slots.collect())),
            }
        }
        let groups = groups
            .into_iter()
            .map(|(kind, refs, slots)| {
                let buffer = kind.buffer(slots.len(), fmi3);
                (kind, refs, buffer, slots)
            })
            .collect();
        Ok((
            Recorder {
                groups,
                time: vec![],
                columns,
            },
            column_names,
        ))
    }

    fn reserve(&mut self, rows: usize) {
        self.time.reserve(rows);
        for c in &mut self.columns {
            c.reserve(rows);
        }
    }

    fn record(&mut self, d: &dyn Driver, t: f64) -> Result<(), Error> {
        for (kind, refs, buffer, slots) in &mut self.groups {
            d.get(*kind, refs, buffer)?;
            buffer.append_to(&mut self.columns, slots);
        }
        self.time.push(t);
        Ok(())
    }
}

/// The span of the run and its output points.
struct Span {
    start: f64,
    stop: f64,
    interval: f64,
}

impl Span {
    fn new(s: &Settings, e: Option<&DefaultExperiment>) -> Result<Span, Error> {
        let start = s.start_time.or(e.and_then(|e| e.start_time)).unwrap_or(0.0);
        let stop = s
            .stop_time
            .or(e.and_then(|e| e.stop_time))
            .unwrap_or(start + 1.0);
        let interval = s
            .output_interval
            .or(e.and_then(|e| e.step_size))
            .unwrap_or((stop - start) / 500.0);
        if !(start.is_finite() && stop.is_finite() && stop > start) {
            return Err(Error::Simulation(format!(
                "the run from {start} to {stop}: the stop time must be finite and after the start"
            )));
        }
        if !(interval.is_finite() && interval > 0.0) {
            return Err(Error::Simulation(format!(
                "the output interval {interval} must be a positive number"
            )));
        }
        Ok(Span {
            start,
            stop,
            interval,
        })
    }

    /// The number of output points, the start and the stop included.
    fn points(&self) -> usize {
        let n = ((self.stop - self.start) / self.interval).ceil();
        // A run of more points than memory holds fails when it records, not here.
        if n.is_finite() && n < 1e9 {
            n as usize + 1
        } else {
            0
        }
    }

    /// Output point `k` (0 the start), the stop time the last.
    fn point(&self, k: u64) -> f64 {
        (self.start + k as f64 * self.interval).min(self.stop)
    }

    /// Whether `t` is the stop time, up to the rounding of the points' sum.
    fn done(&self, t: f64) -> bool {
        t >= self.stop - 1e-9 * self.interval
    }
}

/// A run of the instance `d`, instantiated for `interface` (with Event Mode where `event_mode`).
fn run(
    d: &dyn Driver,
    about: &About,
    interface: Interface,
    event_mode: bool,
    settings: Settings,
) -> Result<Run, Error> {
    let (model, experiment) = (about.model, about.experiment);
    let fmi3 = d.fmi3();
    let span = Span::new(&settings, experiment)?;
    let tolerance = settings
        .tolerance
        .or(experiment.and_then(|e| e.tolerance))
        .unwrap_or(1e-6);
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(Error::Simulation(format!(
            "the tolerance {tolerance} must be a positive number"
        )));
    }
    // The structural parameters first, in Configuration Mode: the arrays they size have their
    // new sizes for everything after.
    let structural = |name: &String| {
        find(&about.variables, name).is_ok_and(|v| v.causality == Causality::StructuralParameter)
    };
    let resized;
    let variables = if settings.start_values.iter().any(|(n, _)| structural(n)) {
        d.enter_configuration()?;
        for (name, text) in settings.start_values.iter().filter(|(n, _)| structural(n)) {
            set_start(d, &about.variables, name, text)?;
        }
        d.exit_configuration()?;
        let mut in_force = about.variables.clone();
        for v in in_force
            .iter_mut()
            .filter(|v| !v.dims.is_empty() || v.elements.is_none())
        {
            v.dims = d.dimensions(&v.name)?;
            v.elements = v
                .dims
                .iter()
                .try_fold(1u64, |n, &size| n.checked_mul(size))
                .and_then(|n| usize::try_from(n).ok());
        }
        resized = in_force;
        &resized
    } else {
        &about.variables
    };
    let recorded: Vec<&Var> = if settings.outputs.is_empty() {
        variables
            .iter()
            .filter(|v| v.causality == Causality::Output && v.kind != Kind::Clock)
            // An alias of an output shares its reference: recorded once, by its first name.
            .fold(vec![], |mut kept: Vec<&Var>, v| {
                if !kept.iter().any(|k| k.vr == v.vr && k.kind == v.kind) {
                    kept.push(v);
                }
                kept
            })
    } else {
        settings
            .outputs
            .iter()
            .map(|n| find(variables, n))
            .collect::<Result<_, _>>()?
    };
    let (mut recorder, names) = Recorder::new(&recorded, fmi3)?;
    // Every output point's row, so that recording one allocates nothing (events add rows beyond).
    recorder.reserve(span.points());
    let mut inputs = match settings.inputs {
        Some(table) => Some(inputs::Bound::new(table, variables, fmi3)?),
        None => None,
    };
    for (name, text) in settings.start_values.iter().filter(|(n, _)| !structural(n)) {
        set_start(d, variables, name, text)?;
    }
    d.enter_initialization(
        (interface == Interface::ModelExchange || settings.tolerance.is_some())
            .then_some(tolerance),
        span.start,
        span.stop,
    )?;
    if let Some(inputs) = &mut inputs {
        inputs.apply(d, span.start, true, true, false)?;
    }
    d.exit_initialization()?;
    let mut outcome = Run {
        model: model.to_string(),
        interface,
        names,
        time: vec![],
        columns: vec![],
        ended_early: None,
        steps: 0,
        events: 0,
        ticks: vec![],
        broken_rules: about.broken_rules.clone(),
    };
    let ended = match interface {
        Interface::CoSimulation => {
            let mut clocks = clocks::Clocks::new(variables);
            let ended = co_simulation(
                d,
                &span,
                &mut recorder,
                inputs.as_mut(),
                about.variable_steps,
                event_mode.then_some(&mut clocks),
            )?;
            outcome.ticks = clocks.ticks();
            ended
        }
        Interface::ModelExchange => {
            let mut me = ModelExchange {
                d,
                span: &span,
                tolerance,
                inputs: RefCell::new(inputs),
                failure: RefCell::new(None),
                since: std::cell::Cell::new(span.start),
                atol: vec![],
                steps: 0,
                events: 0,
                clocks: clocks::Clocks::new(variables),
            };
            let ended = me.run(&mut recorder)?;
            (outcome.steps, outcome.events) = (me.steps, me.events);
            outcome.ticks = me.clocks.ticks();
            ended
        }
        Interface::ScheduledExecution => {
            let mut clocks = clocks::Clocks::new(variables);
            scheduled(d, &span, &mut recorder, inputs.as_mut(), &mut clocks)?;
            outcome.ticks = clocks.ticks();
            None
        }
    };
    d.terminate()?;
    outcome.ended_early = ended;
    outcome.time = recorder.time;
    outcome.columns = recorder.columns;
    Ok(outcome)
}

/// A start value given as text, parsed by its variable's type and set.
fn set_start(d: &dyn Driver, variables: &[Var], name: &str, text: &str) -> Result<(), Error> {
    let v = find(variables, name)?;
    if v.kind == Kind::Clock {
        return Err(Error::Simulation(format!(
            "start value {name}: a Clock has none"
        )));
    }
    let n = v.elements.ok_or_else(|| Error::ArrayVariable {
        name: v.name.clone(),
        elements: None,
    })?;
    let mut buffer = v.kind.buffer(n, d.fmi3());
    buffer.parse(text).map_err(|rule| {
        Error::Simulation(format!(
            "start value {name}={text}: {rule} ({} {})",
            if n == 1 { "a" } else { "an array of" },
            v.type_name
        ))
    })?;
    d.set(v.kind, &[v.vr], &buffer)
}

fn co_simulation(
    d: &dyn Driver,
    span: &Span,
    recorder: &mut Recorder,
    mut inputs: Option<&mut inputs::Bound>,
    variable_steps: bool,
    mut clocks: Option<&mut clocks::Clocks>,
) -> Result<Option<String>, Error> {
    // FMI 3.0 with Event Mode: the FMU is in Event Mode after initialization, the clocks due at
    // the start are activated there.
    if let Some(clocks) = clocks.as_deref_mut() {
        clocks.start(d, span.start)?;
        if let Err(why) = iterate(d)? {
            recorder.record(d, span.start)?;
            return Ok(Some(format!("{why} at t = {}", span.start)));
        }
        clocks.after_iteration(d, span.start)?;
        d.enter_step()?;
    }
    recorder.record(d, span.start)?;
    let (mut k, mut t) = (0, span.start);
    while !span.done(t) {
        let regular = span.point(k + 1);
        let close = 1e-12 * regular.abs().max(1.0);
        let before = |e: Option<f64>| e.filter(|&e| variable_steps && e < regular - close);
        // A jump of the inputs before the next output point is a communication point of its own
        // (and a row), where the FMU takes steps of any size: fmpy's rule. So is an input
        // clock's tick (without a row: the rows are those of the output points).
        let input_event = before(inputs.as_deref().and_then(|i| i.next_event(t)));
        let tick = before(clocks.as_deref().and_then(|c| c.next()));
        let next = [input_event, tick]
            .into_iter()
            .flatten()
            .fold(regular, f64::min);
        // The values after a step in the table at `t`, for the step that starts there (fmpy's
        // choice too).
        if let Some(inputs) = inputs.as_deref_mut() {
            inputs.apply(d, t, true, true, true)?;
        }
        let event = match d.do_step(t, next - t) {
            Ok(StepEnd { stop: None, event }) => event,
            Ok(StepEnd {
                stop: Some(stop), ..
            }) => {
                // Values of a time after the last row's (none where the FMU went nowhere).
                if stop.at > t {
                    recorder.record(d, stop.at)?;
                }
                return Ok(Some(stop.why));
            }
            // A step the FMU refused ends the run with its message; any other failure is an
            // error.
            Err(
                e @ Error::Status {
                    status: Status::Discard,
                    ..
                },
            ) => return Ok(Some(format!("the step from t = {t}: {e}"))),
            Err(e) => return Err(e),
        };
        t = next;
        if let Some(clocks) = clocks.as_deref_mut() {
            // A tick at `t` (the step was cut there, or it is the output point's), or the FMU's
            // own event: handled in Event Mode before the row.
            if event || clocks.next().is_some_and(|e| e <= t + close) {
                d.enter_event_mode()?;
                if let Some(inputs) = inputs.as_deref_mut() {
                    inputs.apply(d, t, true, true, true)?;
                }
                clocks.activate(d, t, close)?;
                if let Err(why) = iterate(d)? {
                    recorder.record(d, t)?;
                    return Ok(Some(format!("{why} at t = {t}")));
                }
                clocks.after_iteration(d, t)?;
                d.enter_step()?;
            }
        }
        if next == regular {
            recorder.record(d, t)?;
            k += 1;
        } else if input_event == Some(next) {
            recorder.record(d, t)?;
        }
    }
    Ok(None)
}

/// The event iteration: fmi*NewDiscreteStates / UpdateDiscreteStates until the FMU needs no
/// more: the next time event it gives, or why it asks to terminate.
fn iterate(d: &dyn Driver) -> Result<Result<Option<f64>, String>, Error> {
    loop {
        let u = d.update()?;
        if u.terminate {
            return Ok(Err(
                "the FMU asked to terminate in an event iteration".into()
            ));
        }
        if !u.again {
            return Ok(Ok(u.next_time));
        }
    }
}

/// Scheduled Execution: at each output point, every tick of an input clock up to it activated in
/// time order (the inputs set first, as they stand after the table's steps at that time), then
/// the row recorded.
fn scheduled(
    d: &dyn Driver,
    span: &Span,
    recorder: &mut Recorder,
    mut inputs: Option<&mut inputs::Bound>,
    clocks: &mut clocks::Clocks,
) -> Result<(), Error> {
    clocks.schedule(d, span.start)?;
    let mut k = 0;
    loop {
        let t_out = span.point(k);
        let close = 1e-12 * t_out.abs().max(1.0);
        while let Some(t) = clocks.next().filter(|&t| t <= t_out + close) {
            // A tick within rounding of the output point is the output point's.
            let t = if (t - t_out).abs() <= close { t_out } else { t };
            if let Some(inputs) = inputs.as_deref_mut() {
                inputs.apply(d, t, true, true, true)?;
            }
            clocks.activate_scheduled(d, t, close)?;
        }
        if let Some(inputs) = inputs.as_deref_mut() {
            inputs.apply(d, t_out, true, true, true)?;
        }
        recorder.record(d, t_out)?;
        if span.done(t_out) {
            return Ok(());
        }
        k += 1;
    }
}

/// Model Exchange integrated by the host.
struct ModelExchange<'a> {
    d: &'a dyn Driver,
    span: &'a Span,
    tolerance: f64,
    inputs: RefCell<Option<inputs::Bound>>,
    /// The first failure of a call inside the solver's evaluations, reported after its step.
    failure: RefCell<Option<Error>>,
    /// Each state's absolute tolerance: the relative one times the state's nominal (as fmpy's
    /// CVode has it), set after initialization and after each event.
    atol: Vec<f64>,
    /// The time of the last event (or the start): an evaluation there sees the inputs after a
    /// step of the table at that time, every later one the values before the next.
    since: std::cell::Cell<f64>,
    steps: u64,
    events: u64,
    clocks: clocks::Clocks,
}

impl ODE<f64, States> for ModelExchange<'_> {
    fn diff(&self, t: f64, y: &States, dydt: &mut States) {
        let (y, dydt) = (y.as_slice(), dydt.as_mut_slice());
        if self.failure.borrow().is_some() {
            dydt.fill(f64::NAN);
            return;
        }
        let result = self
            .evaluate(t, y)
            .and_then(|()| self.d.derivatives(dydt))
            .and_then(|()| match dydt.iter().position(|d| !d.is_finite()) {
                None => Ok(()),
                Some(k) => Err(Error::Simulation(format!(
                    "the FMU's derivatives at t = {t} are not finite: derivative {k} of the \
                     continuous states is {} (a solver cannot go on)",
                    dydt[k]
                ))),
            });
        if let Err(e) = result {
            // NaN fails the solver's step; the FMU's error is what is reported.
            dydt.fill(f64::NAN);
            *self.failure.borrow_mut() = Some(e);
        }
    }
}

/// Whether an event indicator changed its sign from `before` to `after` (reaching zero from
/// either side counts; leaving zero does not, so a state reset onto zero is no new event).
fn crossed(before: &[f64], after: &[f64]) -> bool {
    before
        .iter()
        .zip(after)
        .any(|(&a, &b)| (a < 0.0 && b >= 0.0) || (a > 0.0 && b <= 0.0))
}

type SolverError = differential_equations::error::Error<f64, States>;

type Dopri = ExplicitRungeKutta<
    differential_equations::methods::Ordinary,
    differential_equations::methods::DormandPrince,
    f64,
    States,
    5,
    7,
    7,
>;

impl ModelExchange<'_> {
    /// Time, continuous inputs and states set for an evaluation at `t`.
    fn evaluate(&self, t: f64, x: &[f64]) -> Result<(), Error> {
        self.d.set_time(t)?;
        if let Some(inputs) = self.inputs.borrow_mut().as_mut() {
            if inputs.has_continuous() {
                inputs.apply(self.d, t, true, false, t <= self.since.get())?;
            }
        }
        if !x.is_empty() {
            self.d.set_states(x)?;
        }
        Ok(())
    }

    fn solver(&self) -> Dopri {
        ExplicitRungeKutta::dopri5()
            .rtol(self.tolerance)
            .atol(self.atol.clone())
            .max_steps(usize::MAX)
    }

    /// The absolute tolerances from the FMU's nominals of its `n` states; a nominal that is no
    /// positive number (or an FMU that gives none) counts as 1.
    fn scale(&mut self, n: usize) -> Result<(), Error> {
        let mut nominals = vec![1.0; n];
        if n > 0 {
            self.d.nominals(&mut nominals)?;
        }
        self.atol = nominals
            .iter()
            .map(|&x| self.tolerance * if x.is_finite() && x > 0.0 { x } else { 1.0 })
            .collect();
        Ok(())
    }

    /// The error of a failed solver step: the FMU's, if a call failed inside it.
    fn failed(&self, t: f64, e: SolverError) -> Error {
        let why = match e {
            SolverError::StepSize { t, .. } => {
                format!("its step size fell below 1e-14 of the last at t = {t}")
            }
            SolverError::Stiffness { t, .. } => format!("the problem became stiff at t = {t}"),
            SolverError::BadInput { msg } => msg,
            other => format!("{other:?}"),
        };
        self.failure
            .borrow_mut()
            .take()
            .unwrap_or_else(|| Error::Simulation(format!("the solver failed after t = {t}: {why}")))
    }

    fn run(&mut self, recorder: &mut Recorder) -> Result<Option<String>, Error> {
        let d = self.d;
        let (n, m) = d.counts()?;
        if self.clocks.any() {
            self.clocks.start(d, self.span.start)?;
        }
        let mut next_time = match iterate(self.d)? {
            Ok(next) => next,
            Err(why) => return Ok(Some(why)),
        };
        if self.clocks.any() {
            self.clocks.after_iteration(d, self.span.start)?;
        }
        d.enter_continuous()?;
        let mut x = vec![0.0; n];
        d.get_states(&mut x)?;
        let (mut z, mut z_new) = (vec![0.0; m], vec![0.0; m]);
        let mut t = self.span.start;
        self.evaluate(t, &x)?;
        d.indicators(&mut z)?;
        recorder.record(d, t)?;
        self.scale(n)?;
        let mut solver = self.solver();
        if n > 0 {
            solver
                .init(&*self, t, self.span.stop, &States::from_slice(&x))
                .map_err(|e| self.failed(t, e))?;
        }
        let mut k = 1;
        while !self.span.done(t) {
            let t_out = self.span.point(k);
            let input_event = self.inputs.borrow().as_ref().and_then(|i| i.next_event(t));
            let tick = self.clocks.next();
            let close = 1e-12 * t_out.abs().max(1.0);
            // An event within rounding of the output point happens at it (a clock's tick at
            // 0.05 + 0.1 and the output point 0.15 are one instant), recorded after it.
            let target = [next_time, input_event, tick]
                .into_iter()
                .flatten()
                .filter(|&e| e > t && e < t_out - close)
                .fold(t_out, f64::min);
            let at_target = |e: Option<f64>| e.is_some_and(|e| (e - target).abs() <= close);
            // Integrate to `target`, or to the first state or step event before it.
            let mut event = false;
            while t < target - close {
                let t0 = t;
                if n > 0 {
                    if solver.t() + solver.h() > target {
                        solver.set_h(target - solver.t());
                    }
                    solver.step(&*self).map_err(|e| self.failed(t0, e))?;
                    if let Some(e) = self.failure.borrow_mut().take() {
                        return Err(e);
                    }
                    if solver.t() == t0 {
                        continue;
                    }
                    t = solver.t();
                    x.copy_from_slice(solver.y().as_slice());
                } else {
                    t = target;
                }
                self.steps += 1;
                self.evaluate(t, &x)?;
                d.indicators(&mut z_new)?;
                if crossed(&z, &z_new) {
                    t = self.locate(&mut solver, t0, t, &z, &mut x, &mut z_new)?;
                    event = true;
                    break;
                }
                let (step_event, terminate) = d.completed_step()?;
                if terminate {
                    recorder.record(d, t)?;
                    return Ok(Some(format!(
                        "the FMU asked to terminate after the integrator's step to t = {t}"
                    )));
                }
                std::mem::swap(&mut z, &mut z_new);
                if step_event {
                    event = true;
                    break;
                }
            }
            if !event && t >= target - close {
                t = target;
                self.evaluate(t, &x)?;
                event = [next_time, input_event, tick].into_iter().any(at_target);
            }
            if event {
                self.events += 1;
                self.since.set(t);
                d.enter_event_mode()?;
                if let Some(inputs) = self.inputs.borrow_mut().as_mut() {
                    inputs.apply(d, t, true, true, true)?;
                }
                self.clocks.activate(d, t, close)?;
                next_time = match iterate(self.d)? {
                    Ok(next) => next,
                    Err(why) => {
                        // The values at the end, as the FMU left them, are the last row.
                        recorder.record(d, t)?;
                        return Ok(Some(format!("{why} at t = {t}")));
                    }
                };
                if self.clocks.any() {
                    self.clocks.after_iteration(d, t)?;
                }
                d.enter_continuous()?;
                d.get_states(&mut x)?;
                self.evaluate(t, &x)?;
                d.indicators(&mut z)?;
                if n > 0 && !self.span.done(t) {
                    self.scale(n)?;
                    solver = self.solver();
                    solver
                        .init(&*self, t, self.span.stop, &States::from_slice(&x))
                        .map_err(|e| self.failed(t, e))?;
                }
            }
            // The FMU holds the time and states of `t` already: set at the target above, or after
            // the event.
            if t >= t_out - 1e-12 * t_out.abs().max(1.0) {
                recorder.record(d, t_out)?;
                k += 1;
            }
        }
        Ok(None)
    }

    /// The earliest time in (t0, t1] at which an indicator has crossed, by bisection on the
    /// solver's dense output to a relative 1e-12; the FMU left there (time and states) and `z`
    /// the indicators at that time.
    fn locate(
        &self,
        solver: &mut Dopri,
        t0: f64,
        t1: f64,
        before: &[f64],
        x: &mut [f64],
        z: &mut [f64],
    ) -> Result<f64, Error> {
        let (mut a, mut b) = (t0, t1);
        let mut at_b = States::from_slice(x);
        for _ in 0..200 {
            if b - a <= 1e-12 * b.abs().max(1.0) {
                break;
            }
            let mid = 0.5 * (a + b);
            let y = if x.is_empty() {
                States::zeros()
            } else {
                solver.interpolate(mid).map_err(|e| self.failed(mid, e))?
            };
            self.evaluate(mid, y.as_slice())?;
            self.d.indicators(z)?;
            if crossed(before, z) {
                (b, at_b) = (mid, y);
            } else {
                a = mid;
            }
        }
        x.copy_from_slice(at_b.as_slice());
        self.evaluate(b, x)?;
        self.d.indicators(z)?;
        Ok(b)
    }
}

//! The clocks of an FMI 3.0 run in every interface: the time-based input
//! clocks the host activates at their ticks (periodic ones at shift + k interval, aperiodic ones at
//! the interval the FMU gives after each tick; a constant clock's interval and shift those of the
//! description), in Model Exchange and Co-Simulation by fmi3SetClock in Event Mode, in Scheduled
//! Execution by
//! fmi3ActivateModelPartition, one partition at a time in the order of their priorities; and the
//! output clocks whose ticks it records.

use super::values::Kind;
use super::{Driver, Var};
use crate::fmi3::IntervalQualifier;
use crate::Error;
use model_description::fmi3::IntervalVariability;
use model_description::Causality;

/// An input clock the host schedules.
struct InputClock {
    name: String,
    vr: u32,
    periodic: bool,
    /// A constant clock's interval and shift from the description.
    described: Option<(f64, f64)>,
    priority: u32,
    /// Start plus shift: the first tick of a periodic clock.
    first: f64,
    interval: Option<f64>,
    /// The ticks so far (a periodic clock's next is `first + ticks interval`, without drift).
    ticks: u64,
    next: Option<f64>,
}

impl InputClock {
    /// After a tick: a periodic clock's next, without drift; an aperiodic one's is asked of the
    /// FMU after the event.
    fn ticked(&mut self) {
        self.ticks += 1;
        self.next = match (self.periodic, self.interval) {
            (true, Some(h)) => Some(self.first + self.ticks as f64 * h),
            _ => None,
        };
    }
}

/// The clocks of a run.
pub(crate) struct Clocks {
    inputs: Vec<InputClock>,
    /// Each output clock's name, reference and the times it ticked.
    pub(crate) outputs: Vec<(String, u32, Vec<f64>)>,
}

impl Clocks {
    /// The input clocks with a time-based schedule (a triggered one has no source in a run) and
    /// the output clocks of `variables`.
    pub(crate) fn new(variables: &[Var]) -> Clocks {
        let mut inputs = vec![];
        let mut outputs: Vec<(String, u32, Vec<f64>)> = vec![];
        for v in variables.iter().filter(|v| v.kind == Kind::Clock) {
            match (v.causality, v.clock) {
                (Causality::Input, Some(info))
                    if info.variability != IntervalVariability::Triggered
                        && !inputs.iter().any(|c: &InputClock| c.vr == v.vr) =>
                {
                    let constant = info.variability == IntervalVariability::Constant;
                    inputs.push(InputClock {
                        name: v.name.clone(),
                        vr: v.vr,
                        periodic: matches!(
                            info.variability,
                            IntervalVariability::Constant
                                | IntervalVariability::Fixed
                                | IntervalVariability::Tunable
                        ),
                        described: info
                            .interval
                            .filter(|_| constant)
                            .map(|h| (h, info.shift.unwrap_or(0.0))),
                        priority: info.priority.unwrap_or(u32::MAX),
                        first: 0.0,
                        interval: None,
                        ticks: 0,
                        next: None,
                    })
                }
                (Causality::Output, _) if !outputs.iter().any(|c| c.1 == v.vr) => {
                    outputs.push((v.name.clone(), v.vr, vec![]))
                }
                _ => {}
            }
        }
        // Clocks that tick together are activated in the order of their priorities.
        inputs.sort_by_key(|c| c.priority);
        Clocks { inputs, outputs }
    }

    /// Each output clock's name and the times it ticked, for the run's outcome.
    pub(crate) fn ticks(self) -> Vec<(String, Vec<f64>)> {
        self.outputs
            .into_iter()
            .map(|(name, _, ticks)| (name, ticks))
            .collect()
    }

    /// Whether the run has any clock to handle.
    pub(crate) fn any(&self) -> bool {
        !self.inputs.is_empty() || !self.outputs.is_empty()
    }

    /// In the Event Mode after initialization: each input clock's interval and shift asked of the
    /// FMU, and the clocks due at the start activated.
    pub(crate) fn start(&mut self, d: &dyn Driver, start: f64) -> Result<(), Error> {
        self.schedule(d, start)?;
        self.activate(d, start, 0.0)?;
        Ok(())
    }

    /// Each input clock's first tick: its interval and shift from the description (a constant
    /// clock's) or asked of the FMU (Scheduled Execution's start; `start` does the same and
    /// activates those due).
    pub(crate) fn schedule(&mut self, d: &dyn Driver, start: f64) -> Result<(), Error> {
        for c in &mut self.inputs {
            let (interval, shift) = match c.described {
                Some((h, shift)) => (Some(h), shift),
                None => {
                    let (interval, qualifier) = d.clock_interval(c.vr)?;
                    let known = qualifier != IntervalQualifier::NotYetKnown;
                    let shift = if c.periodic {
                        d.clock_shift(c.vr)?
                    } else {
                        0.0
                    };
                    (known.then_some(interval), shift)
                }
            };
            c.interval = interval;
            c.first = start + shift;
            c.next = match (c.periodic, c.interval) {
                (true, Some(_)) => Some(c.first),
                (false, Some(h)) => Some(start + h),
                (_, None) => None,
            };
            if let (Some(h), true) = (c.interval, c.periodic) {
                if !(h > 0.0 && h.is_finite()) {
                    return Err(Error::Simulation(format!(
                        "input clock {}: the FMU gave the interval {h}, which is no positive number",
                        c.name
                    )));
                }
            }
        }
        Ok(())
    }

    /// Scheduled Execution: the model partition of each input clock due at `t` (within `close`)
    /// activated, one at a time, the one of the highest priority first; after a partition that
    /// called the clock update callback, the output clocks that ticked recorded and each
    /// countdown clock's next tick asked (which may be `t` again).
    pub(crate) fn activate_scheduled(
        &mut self,
        d: &dyn Driver,
        t: f64,
        close: f64,
    ) -> Result<(), Error> {
        // A partition that keeps its own clock or another ticking at `t` would never end.
        for _ in 0..10_000 {
            let due = self
                .inputs
                .iter_mut()
                .find(|c| c.next.is_some_and(|next| (next - t).abs() <= close));
            let Some(c) = due else { return Ok(()) };
            d.activate_partition(c.vr, t)?;
            c.ticked();
            if d.clock_update_requested() {
                self.after_iteration(d, t)?;
            }
        }
        Err(Error::Simulation(format!(
            "the input clocks ticked 10000 times at t = {t}: the FMU keeps scheduling a tick at \
             the same time"
        )))
    }

    /// The next tick of an input clock.
    pub(crate) fn next(&self) -> Option<f64> {
        self.inputs.iter().filter_map(|c| c.next).reduce(f64::min)
    }

    /// Activates the input clocks due at `t` (within `close`, or overdue: a Co-Simulation that
    /// cannot cut its steps at a tick has it at the next communication point); whether any was.
    pub(crate) fn activate(&mut self, d: &dyn Driver, t: f64, close: f64) -> Result<bool, Error> {
        let mut any = false;
        for c in &mut self.inputs {
            if c.next.is_some_and(|next| next <= t + close) {
                d.set_clock(c.vr, true)?;
                c.ticked();
                any = true;
            }
        }
        Ok(any)
    }

    /// After an event iteration at `t`: the output clocks that ticked recorded, each aperiodic
    /// input clock's next tick asked.
    pub(crate) fn after_iteration(&mut self, d: &dyn Driver, t: f64) -> Result<(), Error> {
        for (_, vr, ticks) in &mut self.outputs {
            if d.get_clock(*vr)? {
                ticks.push(t);
            }
        }
        for c in self.inputs.iter_mut().filter(|c| !c.periodic) {
            let (interval, qualifier) = d.clock_interval(c.vr)?;
            if qualifier == IntervalQualifier::Changed {
                c.next = Some(t + interval);
            }
        }
        Ok(())
    }
}

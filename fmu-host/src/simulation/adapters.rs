//! The run's calls made by each standard's instance, and its variables read from each standard's
//! description.

use super::values::{Buffer, Kind};
use super::{Driver, StepEnd, Stop, Update, Var};
use crate::{fmi2, fmi3, Error};
use model_description::fmi3::{ModelDescription3, Variable3};
use model_description::{Causality, ModelDescription, Variability, VariableKind};

/// Every variable of an FMI 2.0 description (aliases are variables of their own there).
pub(crate) fn variables2(d: &ModelDescription) -> Vec<Var> {
    d.model_variables
        .variables
        .iter()
        .map(|v| Var {
            name: v.name.clone(),
            vr: v.value_reference,
            type_name: v.kind.type_name(),
            kind: match v.kind {
                VariableKind::Real(_) => Kind::Float64,
                VariableKind::Integer(_) => Kind::Int32,
                VariableKind::Boolean(_) => Kind::Boolean,
                VariableKind::String(_) => Kind::String,
                VariableKind::Enumeration(_) => Kind::Enumeration,
            },
            causality: v.causality(),
            continuous: v.variability() == Variability::Continuous,
            elements: Some(1),
            dims: vec![],
            clock: None,
        })
        .collect()
}

/// Every variable of an FMI 3.0 description, and each alias under its own name.
pub(crate) fn variables3(d: &ModelDescription3) -> Vec<Var> {
    let mut out = vec![];
    for v in &d.model_variables.variables {
        let c = v.common();
        let kind = match v {
            Variable3::Float64(_) => Kind::Float64,
            Variable3::Float32(_) => Kind::Float32,
            Variable3::Int8(_) => Kind::Int8,
            Variable3::UInt8(_) => Kind::UInt8,
            Variable3::Int16(_) => Kind::Int16,
            Variable3::UInt16(_) => Kind::UInt16,
            Variable3::Int32(_) => Kind::Int32,
            Variable3::UInt32(_) => Kind::UInt32,
            Variable3::Int64(_) => Kind::Int64,
            Variable3::UInt64(_) => Kind::UInt64,
            Variable3::Boolean(_) => Kind::Boolean,
            Variable3::String(_) => Kind::String,
            Variable3::Binary(_) => Kind::Binary,
            Variable3::Enumeration(_) => Kind::Enumeration,
            Variable3::Clock(_) => Kind::Clock,
        };
        // The standard's default variability: continuous for a float, discrete otherwise.
        let continuous = c
            .variability
            .map_or(kind.is_float(), |x| x == Variability::Continuous);
        let dims: Option<Vec<u64>> = c
            .dimensions
            .iter()
            .map(|dim| {
                dim.start
                    .or_else(|| d.variable(dim.value_reference?)?.integer_start())
            })
            .collect();
        let elements = d.element_count(v).and_then(|n| usize::try_from(n).ok());
        // A decimal of the description as written (its f32 in shortest form: 0.1, not
        // 0.100000001).
        let decimal = |x: Option<f32>| x.and_then(|x| x.to_string().parse::<f64>().ok());
        let clock = match v {
            Variable3::Clock(k) => Some(super::ClockInfo {
                variability: k.interval_variability,
                interval: decimal(k.interval_decimal),
                shift: decimal(k.shift_decimal),
                priority: k.priority,
            }),
            _ => None,
        };
        let names = std::iter::once(c.name).chain(c.aliases.iter().map(|a| a.name.as_str()));
        for name in names {
            out.push(Var {
                name: name.to_string(),
                vr: c.value_reference,
                kind,
                type_name: v.type_name(),
                causality: c.causality.unwrap_or(Causality::Local),
                continuous,
                elements,
                dims: dims.clone().unwrap_or_default(),
                clock,
            });
        }
    }
    out
}

fn no_structural_parameters() -> Error {
    Error::Simulation("FMI 2.0 has no structural parameters".into())
}

fn no_clocks() -> Error {
    Error::Simulation("FMI 2.0 has no clocks".into())
}

/// A buffer of another type than the call's (none is made: each comes from its kind).
fn unsupported(kind: Kind) -> Error {
    Error::Simulation(format!("a {kind:?} value is not read or set by this run"))
}

/// The calls both standards' instances make by the same names.
macro_rules! same_calls {
    ($instance:ty) => {
        fn exit_initialization(&self) -> Result<(), Error> {
            self.exit_initialization_mode()
        }

        fn terminate(&self) -> Result<(), Error> {
            <$instance>::terminate(self)
        }

        fn set_time(&self, t: f64) -> Result<(), Error> {
            <$instance>::set_time(self, t)
        }

        fn set_states(&self, x: &[f64]) -> Result<(), Error> {
            self.set_continuous_states(x)
        }

        fn get_states(&self, x: &mut [f64]) -> Result<(), Error> {
            self.get_continuous_states(x)
        }

        fn derivatives(&self, dx: &mut [f64]) -> Result<(), Error> {
            self.get_derivatives(dx)
        }

        fn indicators(&self, z: &mut [f64]) -> Result<(), Error> {
            self.get_event_indicators(z)
        }

        fn nominals(&self, x: &mut [f64]) -> Result<(), Error> {
            self.get_nominals_of_continuous_states(x)
        }

        fn enter_event_mode(&self) -> Result<(), Error> {
            <$instance>::enter_event_mode(self)
        }

        fn enter_continuous(&self) -> Result<(), Error> {
            self.enter_continuous_time_mode()
        }

        fn completed_step(&self) -> Result<(bool, bool), Error> {
            self.completed_integrator_step(true)
        }
    };
}

impl Driver for fmi2::Instance<'_> {
    same_calls!(fmi2::Instance<'_>);

    fn fmi3(&self) -> bool {
        false
    }

    fn get(&self, kind: Kind, refs: &[u32], into: &mut Buffer) -> Result<(), Error> {
        match into {
            Buffer::F64(v) => self.get_real_refs(refs, v),
            Buffer::I32(v) => self.get_integer_refs(refs, v),
            Buffer::Bool(v) => self.get_boolean_refs_into(refs, v),
            Buffer::Text(v) => {
                *v = self.get_string_refs(refs)?;
                Ok(())
            }
            _ => Err(unsupported(kind)),
        }
    }

    fn set(&self, kind: Kind, refs: &[u32], from: &Buffer) -> Result<(), Error> {
        match from {
            Buffer::F64(v) => self.set_real_refs(refs, v),
            Buffer::I32(v) => self.set_integer_refs(refs, v),
            Buffer::Bool(v) => self.set_boolean_refs(refs, v),
            Buffer::Text(v) => {
                let texts: Vec<&str> = v.iter().map(String::as_str).collect();
                self.set_string_refs(refs, &texts)
            }
            _ => Err(unsupported(kind)),
        }
    }

    fn enter_initialization(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: f64,
    ) -> Result<(), Error> {
        self.setup_experiment(tolerance, start, Some(stop))?;
        self.enter_initialization_mode()
    }

    fn do_step(&self, t: f64, h: f64) -> Result<StepEnd, Error> {
        self.step2(t, h).map(|stop| StepEnd { stop, event: false })
    }

    fn enter_step(&self) -> Result<(), Error> {
        Err(Error::Simulation("FMI 2.0 has no Step Mode".into()))
    }

    fn counts(&self) -> Result<(usize, usize), Error> {
        let d = self.fmu().description();
        let states = d
            .model_structure
            .derivatives
            .as_ref()
            .map_or(0, |l| l.unknowns.len());
        Ok((states, d.number_of_event_indicators.unwrap_or(0) as usize))
    }

    fn enter_configuration(&self) -> Result<(), Error> {
        Err(no_structural_parameters())
    }

    fn exit_configuration(&self) -> Result<(), Error> {
        Err(no_structural_parameters())
    }

    fn dimensions(&self, _: &str) -> Result<Vec<u64>, Error> {
        Err(no_structural_parameters())
    }

    fn clock_interval(&self, _: u32) -> Result<(f64, fmi3::IntervalQualifier), Error> {
        Err(no_clocks())
    }

    fn activate_partition(&self, _: u32, _: f64) -> Result<(), Error> {
        Err(no_clocks())
    }

    fn clock_update_requested(&self) -> bool {
        false
    }

    fn clock_shift(&self, _: u32) -> Result<f64, Error> {
        Err(no_clocks())
    }

    fn set_clock(&self, _: u32, _: bool) -> Result<(), Error> {
        Err(no_clocks())
    }

    fn get_clock(&self, _: u32) -> Result<bool, Error> {
        Err(no_clocks())
    }

    fn update(&self) -> Result<Update, Error> {
        let info = self.new_discrete_states()?;
        Ok(Update {
            again: info.new_discrete_states_needed,
            terminate: info.terminate_simulation,
            next_time: info.next_event_time,
        })
    }
}

impl Driver for fmi3::Instance<'_> {
    same_calls!(fmi3::Instance<'_>);

    fn fmi3(&self) -> bool {
        true
    }

    fn get(&self, kind: Kind, refs: &[u32], into: &mut Buffer) -> Result<(), Error> {
        match (kind, into) {
            (Kind::Enumeration, Buffer::I64(v)) => self.get_enumeration_refs(refs, v),
            (_, Buffer::F64(v)) => self.get_float64_refs(refs, v),
            (_, Buffer::F32(v)) => self.get_float32_refs(refs, v),
            (_, Buffer::I8(v)) => self.get_int8_refs(refs, v),
            (_, Buffer::U8(v)) => self.get_uint8_refs(refs, v),
            (_, Buffer::I16(v)) => self.get_int16_refs(refs, v),
            (_, Buffer::U16(v)) => self.get_uint16_refs(refs, v),
            (_, Buffer::I32(v)) => self.get_int32_refs(refs, v),
            (_, Buffer::U32(v)) => self.get_uint32_refs(refs, v),
            (_, Buffer::I64(v)) => self.get_int64_refs(refs, v),
            (_, Buffer::U64(v)) => self.get_uint64_refs(refs, v),
            (Kind::Boolean, Buffer::Bool(v)) => self.get_boolean_refs_into(refs, v),
            (_, Buffer::Text(v)) => {
                *v = self.get_string_refs(refs)?;
                Ok(())
            }
            (_, Buffer::Bytes(v)) => {
                *v = self.get_binary_refs(refs)?;
                Ok(())
            }
            _ => Err(unsupported(kind)),
        }
    }

    fn set(&self, kind: Kind, refs: &[u32], from: &Buffer) -> Result<(), Error> {
        match (kind, from) {
            (Kind::Enumeration, Buffer::I64(v)) => self.set_enumeration_refs(refs, v),
            (_, Buffer::F64(v)) => self.set_float64_refs(refs, v),
            (_, Buffer::F32(v)) => self.set_float32_refs(refs, v),
            (_, Buffer::I8(v)) => self.set_int8_refs(refs, v),
            (_, Buffer::U8(v)) => self.set_uint8_refs(refs, v),
            (_, Buffer::I16(v)) => self.set_int16_refs(refs, v),
            (_, Buffer::U16(v)) => self.set_uint16_refs(refs, v),
            (_, Buffer::I32(v)) => self.set_int32_refs(refs, v),
            (_, Buffer::U32(v)) => self.set_uint32_refs(refs, v),
            (_, Buffer::I64(v)) => self.set_int64_refs(refs, v),
            (_, Buffer::U64(v)) => self.set_uint64_refs(refs, v),
            (Kind::Boolean, Buffer::Bool(v)) => self.set_boolean_refs(refs, v),
            (_, Buffer::Text(v)) => {
                let texts: Vec<&str> = v.iter().map(String::as_str).collect();
                self.set_string_refs(refs, &texts)
            }
            (_, Buffer::Bytes(v)) => {
                let bytes: Vec<&[u8]> = v.iter().map(Vec::as_slice).collect();
                self.set_binary_refs(refs, &bytes)
            }
            _ => Err(unsupported(kind)),
        }
    }

    fn enter_initialization(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: f64,
    ) -> Result<(), Error> {
        self.enter_initialization_mode(tolerance, start, Some(stop))
    }

    fn do_step(&self, t: f64, h: f64) -> Result<StepEnd, Error> {
        let step = fmi3::Instance::do_step(self, t, h)?;
        // The row at the step's end, as fmpy records it (no early return was allowed).
        Ok(StepEnd {
            stop: step.terminate_simulation.then(|| Stop {
                at: t + h,
                why: format!("the FMU asked to terminate in the step from t = {t}"),
            }),
            event: step.event_handling_needed,
        })
    }

    fn enter_step(&self) -> Result<(), Error> {
        self.enter_step_mode()
    }

    fn counts(&self) -> Result<(usize, usize), Error> {
        Ok((
            self.number_of_continuous_states()?,
            self.number_of_event_indicators()?,
        ))
    }

    fn enter_configuration(&self) -> Result<(), Error> {
        self.enter_configuration_mode()
    }

    fn exit_configuration(&self) -> Result<(), Error> {
        self.exit_configuration_mode()
    }

    fn dimensions(&self, name: &str) -> Result<Vec<u64>, Error> {
        fmi3::Instance::dimensions(self, name)
    }

    fn clock_interval(&self, vr: u32) -> Result<(f64, fmi3::IntervalQualifier), Error> {
        Ok(self.get_interval_decimal_refs(&[vr])?[0])
    }

    fn activate_partition(&self, vr: u32, t: f64) -> Result<(), Error> {
        self.activate_model_partition(vr, t)
    }

    fn clock_update_requested(&self) -> bool {
        fmi3::Instance::clock_update_requested(self)
    }

    fn clock_shift(&self, vr: u32) -> Result<f64, Error> {
        Ok(self.get_shift_decimal_refs(&[vr])?[0])
    }

    fn set_clock(&self, vr: u32, active: bool) -> Result<(), Error> {
        self.set_clock_refs(&[vr], &[active])
    }

    fn get_clock(&self, vr: u32) -> Result<bool, Error> {
        Ok(self.get_clock_refs(&[vr])?[0])
    }

    fn update(&self) -> Result<Update, Error> {
        let u = self.update_discrete_states()?;
        Ok(Update {
            again: u.discrete_states_need_update,
            terminate: u.terminate_simulation,
            next_time: u.next_event_time,
        })
    }
}

impl fmi2::Instance<'_> {
    /// fmi2DoStep, and FMI 2.0's way of asking to stop inside a step.
    fn step2(&self, t: f64, h: f64) -> Result<Option<Stop>, Error> {
        match fmi2::Instance::do_step(self, t, h) {
            Ok(()) => Ok(None),
            // FMI 2.0 says "stop here" as a Discard with fmi2Terminated set, the values at the
            // last successful time (fmpy records that row too). A Discard without it, or an
            // FMU that cannot say, stays the refused step it is.
            Err(
                e @ Error::Status {
                    status: crate::Status::Discard,
                    ..
                },
            ) => match self.terminated() {
                Ok(true) => Ok(Some(Stop {
                    at: self.last_successful_time()?,
                    why: format!("the step from t = {t}: {e}, and fmi2Terminated is true"),
                })),
                _ => Err(e),
            },
            Err(e) => Err(e),
        }
    }
}

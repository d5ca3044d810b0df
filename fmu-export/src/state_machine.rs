//! The Co-Simulation state machine of FMI 2.0 section 4.2.4: the instance states and, for every
//! function, the states in which it may be called.

use std::fmt;

/// Lifecycle state of an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum State {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// Ready for fmi2DoStep.
    StepComplete,
    /// After fmi2Terminate.
    Terminated,
    /// A model computation failed; only debugging calls, fmi2Reset, fmi2SetFMUstate and
    /// fmi2FreeInstance remain. (A call refused for its arguments or its state changes nothing and
    /// does not lead here.) The standard's StepFailed and StepInProgress are never entered: this
    /// exporter's fmi2DoStep returns neither fmi2Discard nor fmi2Pending.
    Error,
    /// A panic or other fatal failure; only fmi2FreeInstance remains.
    Fatal,
}

impl State {
    const fn bit(self) -> u8 {
        1 << self as u8
    }

    /// Every state, for tables and tests.
    pub const ALL: [State; 6] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "InitializationMode",
            State::StepComplete => "StepComplete",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
        })
    }
}

/// A set of states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mask(u8);

impl Mask {
    const fn of(states: &[State]) -> Mask {
        let mut bits = 0;
        let mut i = 0;
        while i < states.len() {
            bits |= states[i].bit();
            i += 1;
        }
        Mask(bits)
    }

    /// Whether `state` is in the set.
    pub fn contains(self, state: State) -> bool {
        self.0 & state.bit() != 0
    }
}

use State::*;

const ANY_ALIVE: Mask = Mask::of(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
]);
const GETTABLE: Mask = Mask::of(&[InitializationMode, StepComplete, Terminated, Error]);
const STATUS: Mask = Mask::of(&[StepComplete, Terminated]);

/// The functions of the FMI 2.0 Co-Simulation interface that take an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[allow(missing_docs)] // Each variant is the FMI function of that name.
pub enum Func {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Func {
    /// Every function, in the order of the standard's header.
    pub const ALL: [Func; 31] = [
        Func::SetDebugLogging,
        Func::FreeInstance,
        Func::SetupExperiment,
        Func::EnterInitializationMode,
        Func::ExitInitializationMode,
        Func::Terminate,
        Func::Reset,
        Func::GetReal,
        Func::GetInteger,
        Func::GetBoolean,
        Func::GetString,
        Func::SetReal,
        Func::SetInteger,
        Func::SetBoolean,
        Func::SetString,
        Func::GetFMUstate,
        Func::SetFMUstate,
        Func::FreeFMUstate,
        Func::SerializedFMUstateSize,
        Func::SerializeFMUstate,
        Func::DeSerializeFMUstate,
        Func::GetDirectionalDerivative,
        Func::SetRealInputDerivatives,
        Func::GetRealOutputDerivatives,
        Func::DoStep,
        Func::CancelStep,
        Func::GetStatus,
        Func::GetRealStatus,
        Func::GetIntegerStatus,
        Func::GetBooleanStatus,
        Func::GetStringStatus,
    ];

    /// The C name.
    pub fn name(self) -> &'static str {
        match self {
            Func::SetDebugLogging => "fmi2SetDebugLogging",
            Func::FreeInstance => "fmi2FreeInstance",
            Func::SetupExperiment => "fmi2SetupExperiment",
            Func::EnterInitializationMode => "fmi2EnterInitializationMode",
            Func::ExitInitializationMode => "fmi2ExitInitializationMode",
            Func::Terminate => "fmi2Terminate",
            Func::Reset => "fmi2Reset",
            Func::GetReal => "fmi2GetReal",
            Func::GetInteger => "fmi2GetInteger",
            Func::GetBoolean => "fmi2GetBoolean",
            Func::GetString => "fmi2GetString",
            Func::SetReal => "fmi2SetReal",
            Func::SetInteger => "fmi2SetInteger",
            Func::SetBoolean => "fmi2SetBoolean",
            Func::SetString => "fmi2SetString",
            Func::GetFMUstate => "fmi2GetFMUstate",
            Func::SetFMUstate => "fmi2SetFMUstate",
            Func::FreeFMUstate => "fmi2FreeFMUstate",
            Func::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Func::SerializeFMUstate => "fmi2SerializeFMUstate",
            Func::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Func::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Func::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Func::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Func::DoStep => "fmi2DoStep",
            Func::CancelStep => "fmi2CancelStep",
            Func::GetStatus => "fmi2GetStatus",
            Func::GetRealStatus => "fmi2GetRealStatus",
            Func::GetIntegerStatus => "fmi2GetIntegerStatus",
            Func::GetBooleanStatus => "fmi2GetBooleanStatus",
            Func::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The states in which the standard allows the call. fmi2CancelStep is allowed only in
    /// StepInProgress, which this exporter never enters (no asynchronous steps).
    pub fn allowed(self) -> Mask {
        match self {
            Func::SetDebugLogging
            | Func::FreeInstance
            | Func::Reset
            | Func::GetFMUstate
            | Func::SetFMUstate
            | Func::FreeFMUstate
            | Func::SerializedFMUstateSize
            | Func::SerializeFMUstate
            | Func::DeSerializeFMUstate => ANY_ALIVE,
            Func::SetupExperiment | Func::EnterInitializationMode => Mask::of(&[Instantiated]),
            Func::ExitInitializationMode => Mask::of(&[InitializationMode]),
            Func::Terminate => Mask::of(&[StepComplete]),
            Func::GetReal
            | Func::GetInteger
            | Func::GetBoolean
            | Func::GetString
            | Func::GetDirectionalDerivative => GETTABLE,
            Func::SetReal | Func::SetInteger | Func::SetBoolean | Func::SetString => {
                Mask::of(&[Instantiated, InitializationMode, StepComplete])
            }
            Func::SetRealInputDerivatives => {
                Mask::of(&[Instantiated, InitializationMode, StepComplete])
            }
            Func::GetRealOutputDerivatives => Mask::of(&[StepComplete, Terminated, Error]),
            Func::DoStep => Mask::of(&[StepComplete]),
            Func::CancelStep => Mask::of(&[]),
            Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => STATUS,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fatal_allows_no_call_free_instance_is_checked_apart() {
        for f in Func::ALL {
            assert!(!f.allowed().contains(Fatal), "{}", f.name());
        }
    }

    #[test]
    fn spot_checks_against_the_standard_table() {
        assert!(Func::DoStep.allowed().contains(StepComplete));
        assert!(!Func::DoStep.allowed().contains(InitializationMode));
        assert!(!Func::GetReal.allowed().contains(Instantiated));
        assert!(Func::Terminate.allowed().contains(StepComplete));
        assert!(!Func::Terminate.allowed().contains(Instantiated));
        assert!(Func::Reset.allowed().contains(Error));
        assert!(!Func::SetReal.allowed().contains(Terminated));
        assert!(Func::ALL.iter().all(|f| f.name().starts_with("fmi2")));
    }
}

//! The state machines of FMI 2.0 Model Exchange (section 3.2.3) and Co-Simulation (section 4.2.4):
//! the instance states and, for every function and interface, the states in which it may be called.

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
    /// Model Exchange: after fmi2ExitInitializationMode or fmi2EnterEventMode.
    EventMode,
    /// Model Exchange: between fmi2EnterContinuousTimeMode and the next event.
    ContinuousTimeMode,
}

/// The interface an instance was instantiated for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Interface {
    /// fmi2ModelExchange: the host integrates the states.
    ModelExchange,
    /// fmi2CoSimulation: the FMU steps itself.
    CoSimulation,
}

impl fmt::Display for Interface {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Interface::ModelExchange => "Model Exchange",
            Interface::CoSimulation => "Co-Simulation",
        })
    }
}

/// The standard an instance was instantiated through: the same machinery serves both, with the
/// names, value references and state rules of each.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Standard {
    /// FMI 2.0: fmi2Instantiate.
    Fmi2,
    /// FMI 3.0: fmi3InstantiateModelExchange or fmi3InstantiateCoSimulation.
    Fmi3,
}

impl Standard {
    /// Both, in table order.
    pub const ALL: [Standard; 2] = [Standard::Fmi2, Standard::Fmi3];
}

impl fmt::Display for Standard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Standard::Fmi2 => "FMI 2.0",
            Standard::Fmi3 => "FMI 3.0",
        })
    }
}

impl State {
    /// The standard's name of the state: FMI 3.0 calls StepComplete StepMode.
    pub fn name_in(self, standard: Standard) -> &'static str {
        match (self, standard) {
            (State::StepComplete, Standard::Fmi3) => "StepMode",
            _ => self.name(),
        }
    }

    const fn bit(self) -> u8 {
        1 << self as u8
    }

    /// Every state, for tables and tests. The position is the state's code in a serialized FMU
    /// state, so new states go at the end.
    pub const ALL: [State; 8] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::Terminated,
        State::Error,
        State::Fatal,
        State::EventMode,
        State::ContinuousTimeMode,
    ];

    /// Whether an instance of `interface` can be in this state.
    pub const fn belongs_to(self, interface: Interface) -> bool {
        match self {
            State::StepComplete => matches!(interface, Interface::CoSimulation),
            State::EventMode | State::ContinuousTimeMode => {
                matches!(interface, Interface::ModelExchange)
            }
            _ => true,
        }
    }
}

impl State {
    /// The FMI 2.0 name of the state.
    pub const fn name(self) -> &'static str {
        match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "InitializationMode",
            State::StepComplete => "StepComplete",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
            State::EventMode => "EventMode",
            State::ContinuousTimeMode => "ContinuousTimeMode",
        }
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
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
    #[inline]
    pub const fn contains(self, state: State) -> bool {
        self.0 & state.bit() != 0
    }

    /// The states for which `holds` is true.
    pub fn where_true(holds: impl Fn(State) -> bool) -> Mask {
        Mask(
            State::ALL
                .into_iter()
                .filter(|&s| holds(s))
                .fold(0, |bits, s| bits | s.bit()),
        )
    }

    /// The states of the set that an instance of `interface` can be in.
    const fn within(self, interface: Interface) -> Mask {
        let mut bits = 0;
        let mut i = 0;
        while i < State::ALL.len() {
            let s = State::ALL[i];
            if self.contains(s) && s.belongs_to(interface) {
                bits |= s.bit();
            }
            i += 1;
        }
        Mask(bits)
    }
}

use State::*;

const ANY_ALIVE: Mask = Mask::of(&[
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepComplete,
    Terminated,
    Error,
]);
const GETTABLE: Mask = Mask::of(&[
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepComplete,
    Terminated,
    Error,
]);
const STATUS: Mask = Mask::of(&[StepComplete, Terminated]);

/// The functions of FMI 2.0 and FMI 3.0 (Model Exchange and Co-Simulation) that take an instance.
/// A function that exists in one standard only is refused everywhere by the other's rules; the
/// shared ones (fmi2GetReal and fmi3GetFloat64, fmi2NewDiscreteStates and
/// fmi3UpdateDiscreteStates) are one variant with the name of each standard.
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
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    // FMI 3.0 only.
    GetFloat32,
    GetInt8,
    GetUInt8,
    GetInt16,
    GetUInt16,
    GetUInt32,
    GetInt64,
    GetUInt64,
    GetBinary,
    SetFloat32,
    SetInt8,
    SetUInt8,
    SetInt16,
    SetUInt16,
    SetUInt32,
    SetInt64,
    SetUInt64,
    SetBinary,
    GetNumberOfVariableDependencies,
    GetVariableDependencies,
    GetAdjointDerivative,
    EnterConfigurationMode,
    ExitConfigurationMode,
    GetClock,
    SetClock,
    GetIntervalDecimal,
    GetIntervalFraction,
    GetShiftDecimal,
    GetShiftFraction,
    SetIntervalDecimal,
    SetIntervalFraction,
    SetShiftDecimal,
    SetShiftFraction,
    EvaluateDiscreteStates,
    GetNumberOfEventIndicators,
    GetNumberOfContinuousStates,
    EnterStepMode,
    ActivateModelPartition,
}

impl Func {
    /// Every function: FMI 2.0's in the order of its header, then FMI 3.0's own.
    pub const ALL: [Func; 79] = [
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
        Func::EnterEventMode,
        Func::NewDiscreteStates,
        Func::EnterContinuousTimeMode,
        Func::CompletedIntegratorStep,
        Func::SetTime,
        Func::SetContinuousStates,
        Func::GetDerivatives,
        Func::GetEventIndicators,
        Func::GetContinuousStates,
        Func::GetNominalsOfContinuousStates,
        Func::GetFloat32,
        Func::GetInt8,
        Func::GetUInt8,
        Func::GetInt16,
        Func::GetUInt16,
        Func::GetUInt32,
        Func::GetInt64,
        Func::GetUInt64,
        Func::GetBinary,
        Func::SetFloat32,
        Func::SetInt8,
        Func::SetUInt8,
        Func::SetInt16,
        Func::SetUInt16,
        Func::SetUInt32,
        Func::SetInt64,
        Func::SetUInt64,
        Func::SetBinary,
        Func::GetNumberOfVariableDependencies,
        Func::GetVariableDependencies,
        Func::GetAdjointDerivative,
        Func::EnterConfigurationMode,
        Func::ExitConfigurationMode,
        Func::GetClock,
        Func::SetClock,
        Func::GetIntervalDecimal,
        Func::GetIntervalFraction,
        Func::GetShiftDecimal,
        Func::GetShiftFraction,
        Func::SetIntervalDecimal,
        Func::SetIntervalFraction,
        Func::SetShiftDecimal,
        Func::SetShiftFraction,
        Func::EvaluateDiscreteStates,
        Func::GetNumberOfEventIndicators,
        Func::GetNumberOfContinuousStates,
        Func::EnterStepMode,
        Func::ActivateModelPartition,
    ];

    /// The FMI 2.0 C name (of an FMI 3.0-only function: its FMI 3.0 name).
    pub fn name(self) -> &'static str {
        self.fmi2_name()
            .unwrap_or_else(|| self.fmi3_name().unwrap_or("?"))
    }

    /// The C name in `standard`.
    pub fn name_in(self, standard: Standard) -> &'static str {
        match standard {
            Standard::Fmi2 => self.name(),
            Standard::Fmi3 => self.fmi3_name().unwrap_or_else(|| self.name()),
        }
    }

    /// Whether `standard` has this function.
    pub fn exists_in(self, standard: Standard) -> bool {
        match standard {
            Standard::Fmi2 => self.fmi2_name().is_some(),
            Standard::Fmi3 => self.fmi3_name().is_some(),
        }
    }

    const fn fmi2_name(self) -> Option<&'static str> {
        Some(match self {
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
            Func::EnterEventMode => "fmi2EnterEventMode",
            Func::NewDiscreteStates => "fmi2NewDiscreteStates",
            Func::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
            Func::CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
            Func::SetTime => "fmi2SetTime",
            Func::SetContinuousStates => "fmi2SetContinuousStates",
            Func::GetDerivatives => "fmi2GetDerivatives",
            Func::GetEventIndicators => "fmi2GetEventIndicators",
            Func::GetContinuousStates => "fmi2GetContinuousStates",
            Func::GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
            _ => return None,
        })
    }

    const fn fmi3_name(self) -> Option<&'static str> {
        Some(match self {
            Func::SetDebugLogging => "fmi3SetDebugLogging",
            Func::FreeInstance => "fmi3FreeInstance",
            Func::EnterInitializationMode => "fmi3EnterInitializationMode",
            Func::ExitInitializationMode => "fmi3ExitInitializationMode",
            Func::Terminate => "fmi3Terminate",
            Func::Reset => "fmi3Reset",
            Func::GetReal => "fmi3GetFloat64",
            Func::GetInteger => "fmi3GetInt32",
            Func::GetBoolean => "fmi3GetBoolean",
            Func::GetString => "fmi3GetString",
            Func::SetReal => "fmi3SetFloat64",
            Func::SetInteger => "fmi3SetInt32",
            Func::SetBoolean => "fmi3SetBoolean",
            Func::SetString => "fmi3SetString",
            Func::GetFMUstate => "fmi3GetFMUState",
            Func::SetFMUstate => "fmi3SetFMUState",
            Func::FreeFMUstate => "fmi3FreeFMUState",
            Func::SerializedFMUstateSize => "fmi3SerializedFMUStateSize",
            Func::SerializeFMUstate => "fmi3SerializeFMUState",
            Func::DeSerializeFMUstate => "fmi3DeserializeFMUState",
            Func::GetDirectionalDerivative => "fmi3GetDirectionalDerivative",
            Func::GetRealOutputDerivatives => "fmi3GetOutputDerivatives",
            Func::DoStep => "fmi3DoStep",
            Func::EnterEventMode => "fmi3EnterEventMode",
            Func::NewDiscreteStates => "fmi3UpdateDiscreteStates",
            Func::EnterContinuousTimeMode => "fmi3EnterContinuousTimeMode",
            Func::CompletedIntegratorStep => "fmi3CompletedIntegratorStep",
            Func::SetTime => "fmi3SetTime",
            Func::SetContinuousStates => "fmi3SetContinuousStates",
            Func::GetDerivatives => "fmi3GetContinuousStateDerivatives",
            Func::GetEventIndicators => "fmi3GetEventIndicators",
            Func::GetContinuousStates => "fmi3GetContinuousStates",
            Func::GetNominalsOfContinuousStates => "fmi3GetNominalsOfContinuousStates",
            Func::GetFloat32 => "fmi3GetFloat32",
            Func::GetInt8 => "fmi3GetInt8",
            Func::GetUInt8 => "fmi3GetUInt8",
            Func::GetInt16 => "fmi3GetInt16",
            Func::GetUInt16 => "fmi3GetUInt16",
            Func::GetUInt32 => "fmi3GetUInt32",
            Func::GetInt64 => "fmi3GetInt64",
            Func::GetUInt64 => "fmi3GetUInt64",
            Func::GetBinary => "fmi3GetBinary",
            Func::SetFloat32 => "fmi3SetFloat32",
            Func::SetInt8 => "fmi3SetInt8",
            Func::SetUInt8 => "fmi3SetUInt8",
            Func::SetInt16 => "fmi3SetInt16",
            Func::SetUInt16 => "fmi3SetUInt16",
            Func::SetUInt32 => "fmi3SetUInt32",
            Func::SetInt64 => "fmi3SetInt64",
            Func::SetUInt64 => "fmi3SetUInt64",
            Func::SetBinary => "fmi3SetBinary",
            Func::GetNumberOfVariableDependencies => "fmi3GetNumberOfVariableDependencies",
            Func::GetVariableDependencies => "fmi3GetVariableDependencies",
            Func::GetAdjointDerivative => "fmi3GetAdjointDerivative",
            Func::EnterConfigurationMode => "fmi3EnterConfigurationMode",
            Func::ExitConfigurationMode => "fmi3ExitConfigurationMode",
            Func::GetClock => "fmi3GetClock",
            Func::SetClock => "fmi3SetClock",
            Func::GetIntervalDecimal => "fmi3GetIntervalDecimal",
            Func::GetIntervalFraction => "fmi3GetIntervalFraction",
            Func::GetShiftDecimal => "fmi3GetShiftDecimal",
            Func::GetShiftFraction => "fmi3GetShiftFraction",
            Func::SetIntervalDecimal => "fmi3SetIntervalDecimal",
            Func::SetIntervalFraction => "fmi3SetIntervalFraction",
            Func::SetShiftDecimal => "fmi3SetShiftDecimal",
            Func::SetShiftFraction => "fmi3SetShiftFraction",
            Func::EvaluateDiscreteStates => "fmi3EvaluateDiscreteStates",
            Func::GetNumberOfEventIndicators => "fmi3GetNumberOfEventIndicators",
            Func::GetNumberOfContinuousStates => "fmi3GetNumberOfContinuousStates",
            Func::EnterStepMode => "fmi3EnterStepMode",
            Func::ActivateModelPartition => "fmi3ActivateModelPartition",
            Func::SetupExperiment
            | Func::SetRealInputDerivatives
            | Func::CancelStep
            | Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => return None,
        })
    }

    /// The interface the function belongs to, or `None` for the common ones.
    pub const fn interface(self) -> Option<Interface> {
        match self {
            Func::SetRealInputDerivatives
            | Func::GetRealOutputDerivatives
            | Func::DoStep
            | Func::CancelStep
            | Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus
            | Func::EnterStepMode => Some(Interface::CoSimulation),
            Func::NewDiscreteStates
            | Func::EnterContinuousTimeMode
            | Func::CompletedIntegratorStep
            | Func::SetTime
            | Func::SetContinuousStates
            | Func::GetDerivatives
            | Func::GetEventIndicators
            | Func::GetContinuousStates
            | Func::GetNominalsOfContinuousStates
            | Func::GetNumberOfEventIndicators
            | Func::GetNumberOfContinuousStates => Some(Interface::ModelExchange),
            // FMI 2.0 has it in Model Exchange only; FMI 3.0 in every interface with event mode,
            // which this exporter's Co-Simulation does not have (hasEventMode = false).
            Func::EnterEventMode => Some(Interface::ModelExchange),
            _ => None,
        }
    }

    /// The states in which `standard` allows the call on an instance of `interface`: none for a
    /// function of the other interface or of the other standard. fmi2CancelStep is allowed only
    /// in StepInProgress, which this exporter never enters (no asynchronous steps). A lookup in
    /// a table that the compiler builds from `Func::rule`, so that every entry point pays one
    /// load for its check.
    #[inline]
    pub fn allowed(self, standard: Standard, interface: Interface) -> Mask {
        ALLOWED[standard as usize][self as usize][interface as usize]
    }

    /// The rule behind [`Func::allowed`].
    const fn rule(self, standard: Standard, interface: Interface) -> Mask {
        let me = matches!(interface, Interface::ModelExchange);
        let fmi3 = matches!(standard, Standard::Fmi3);
        let exists = match standard {
            Standard::Fmi2 => self.fmi2_name().is_some(),
            Standard::Fmi3 => self.fmi3_name().is_some(),
        };
        if !exists {
            return Mask::of(&[]);
        }
        match self.interface() {
            Some(Interface::ModelExchange) if !me => return Mask::of(&[]),
            Some(Interface::CoSimulation) if me => return Mask::of(&[]),
            _ => {}
        }
        let mask = match self {
            Func::SetDebugLogging
            | Func::FreeInstance
            | Func::Reset
            | Func::GetFMUstate
            | Func::SetFMUstate
            | Func::FreeFMUstate
            | Func::SerializedFMUstateSize
            | Func::SerializeFMUstate
            | Func::DeSerializeFMUstate
            | Func::GetNumberOfVariableDependencies
            | Func::GetVariableDependencies
            | Func::GetNumberOfEventIndicators
            | Func::GetNumberOfContinuousStates => ANY_ALIVE,
            Func::SetupExperiment | Func::EnterInitializationMode => Mask::of(&[Instantiated]),
            // Configuration mode is entered from Instantiated (and StepMode in Co-Simulation);
            // with no structural parameters this FMU refuses to enter it (always_refused).
            Func::EnterConfigurationMode if me => Mask::of(&[Instantiated]),
            Func::EnterConfigurationMode => Mask::of(&[Instantiated, StepComplete]),
            Func::ExitConfigurationMode => Mask::of(&[]),
            Func::ExitInitializationMode => Mask::of(&[InitializationMode]),
            Func::Terminate if me => Mask::of(&[EventMode, ContinuousTimeMode]),
            Func::Terminate => Mask::of(&[StepComplete]),
            Func::GetReal
            | Func::GetInteger
            | Func::GetBoolean
            | Func::GetString
            | Func::GetFloat32
            | Func::GetInt8
            | Func::GetUInt8
            | Func::GetInt16
            | Func::GetUInt16
            | Func::GetUInt32
            | Func::GetInt64
            | Func::GetUInt64
            | Func::GetBinary
            | Func::GetDirectionalDerivative
            | Func::GetAdjointDerivative => GETTABLE,
            // In continuous-time mode the instance sets continuous inputs only; a discrete value
            // is no change or waits for event mode (instance::Instance::may_set).
            Func::SetReal
            | Func::SetInteger
            | Func::SetBoolean
            | Func::SetString
            | Func::SetFloat32
            | Func::SetInt8
            | Func::SetUInt8
            | Func::SetInt16
            | Func::SetUInt16
            | Func::SetUInt32
            | Func::SetInt64
            | Func::SetUInt64
            | Func::SetBinary => {
                if me {
                    Mask::of(&[
                        Instantiated,
                        InitializationMode,
                        EventMode,
                        ContinuousTimeMode,
                    ])
                } else {
                    Mask::of(&[Instantiated, InitializationMode, StepComplete])
                }
            }
            Func::SetRealInputDerivatives => {
                Mask::of(&[Instantiated, InitializationMode, StepComplete])
            }
            Func::GetRealOutputDerivatives => Mask::of(&[StepComplete, Terminated, Error]),
            Func::DoStep => Mask::of(&[StepComplete]),
            // Entered from event mode, which this Co-Simulation never has.
            Func::EnterStepMode => Mask::of(&[]),
            Func::CancelStep => Mask::of(&[]),
            Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => STATUS,
            Func::EnterEventMode => Mask::of(&[EventMode, ContinuousTimeMode]),
            Func::NewDiscreteStates | Func::EnterContinuousTimeMode => Mask::of(&[EventMode]),
            Func::CompletedIntegratorStep | Func::SetContinuousStates => {
                Mask::of(&[ContinuousTimeMode])
            }
            Func::SetTime => Mask::of(&[EventMode, ContinuousTimeMode]),
            // FMI 3.0 adds initialization mode, where the initial derivatives are known.
            Func::GetDerivatives if fmi3 => Mask::of(&[
                InitializationMode,
                EventMode,
                ContinuousTimeMode,
                Terminated,
                Error,
            ]),
            Func::GetDerivatives => Mask::of(&[EventMode, ContinuousTimeMode, Terminated, Error]),
            Func::GetEventIndicators | Func::GetContinuousStates => Mask::of(&[
                InitializationMode,
                EventMode,
                ContinuousTimeMode,
                Terminated,
                Error,
            ]),
            Func::GetNominalsOfContinuousStates => Mask::of(&[
                Instantiated,
                EventMode,
                ContinuousTimeMode,
                Terminated,
                Error,
            ]),
            // Clocks live in event mode and in the clock-activation mode of scheduled execution;
            // this FMU has no clocks (always_refused says so wherever the call could be made).
            Func::GetClock
            | Func::GetIntervalDecimal
            | Func::GetIntervalFraction
            | Func::GetShiftDecimal
            | Func::GetShiftFraction => GETTABLE,
            Func::SetClock
            | Func::SetIntervalDecimal
            | Func::SetIntervalFraction
            | Func::SetShiftDecimal
            | Func::SetShiftFraction => Mask::of(&[Instantiated, InitializationMode, EventMode]),
            Func::EvaluateDiscreteStates => Mask::of(&[EventMode, ContinuousTimeMode]),
            // Scheduled Execution only, which this FMU does not provide.
            Func::ActivateModelPartition => Mask::of(&[]),
        };
        mask.within(interface)
    }
}

/// [`Func::rule`] for every standard, function (by discriminant) and interface.
const ALLOWED: [[[Mask; 2]; Func::ALL.len()]; 2] = {
    let mut table = [[[Mask(0); 2]; Func::ALL.len()]; 2];
    let mut k = 0;
    while k < Standard::ALL.len() {
        let standard = Standard::ALL[k];
        let mut i = 0;
        while i < Func::ALL.len() {
            let f = Func::ALL[i];
            let row = &mut table[standard as usize][f as usize];
            row[Interface::ModelExchange as usize] = f.rule(standard, Interface::ModelExchange);
            row[Interface::CoSimulation as usize] = f.rule(standard, Interface::CoSimulation);
            i += 1;
        }
        k += 1;
    }
    table
};

/// Why a function allowed in a state still returns an error with valid arguments, if it always
/// does: the status kinds that only asynchronous steps have, and the FMI 3.0 features this FMU
/// does not declare (clocks, configuration mode, per-element dependencies).
pub fn always_refused(f: Func) -> Option<&'static str> {
    match f {
        Func::GetStatus | Func::GetIntegerStatus | Func::GetStringStatus => {
            Some("no such status: steps are synchronous")
        }
        Func::GetClock
        | Func::SetClock
        | Func::GetIntervalDecimal
        | Func::GetIntervalFraction
        | Func::GetShiftDecimal
        | Func::GetShiftFraction
        | Func::SetIntervalDecimal
        | Func::SetIntervalFraction
        | Func::SetShiftDecimal
        | Func::SetShiftFraction
        | Func::EvaluateDiscreteStates => {
            Some("this FMU has no clocks (providesEvaluateDiscreteStates = false)")
        }
        Func::EnterConfigurationMode => Some("this FMU has no structural parameters to configure"),
        Func::GetNumberOfVariableDependencies | Func::GetVariableDependencies => Some(
            "this FMU gives its dependencies in ModelStructure only (providesPerElementDependencies = false)",
        ),
        _ => None,
    }
}

/// The states of each interface, in the order of the call matrix.
pub const MATRIX_STATES: [(Interface, &[State]); 2] = [
    (
        Interface::CoSimulation,
        &[
            State::Instantiated,
            State::InitializationMode,
            State::StepComplete,
            State::Terminated,
            State::Error,
        ],
    ),
    (
        Interface::ModelExchange,
        &[
            State::Instantiated,
            State::InitializationMode,
            State::EventMode,
            State::ContinuousTimeMode,
            State::Terminated,
            State::Error,
        ],
    ),
];

/// What a call with valid arguments returns in a state: `OK`, or the reason for the error.
pub fn expected(standard: Standard, f: Func, interface: Interface, state: State) -> &'static str {
    if f.interface().is_some_and(|i| i != interface) {
        "other interface"
    } else if !f.allowed(standard, interface).contains(state) {
        "refused"
    } else if always_refused(f).is_some() {
        match standard {
            Standard::Fmi2 => "no such status",
            Standard::Fmi3 => "not provided",
        }
    } else {
        "OK"
    }
}

/// The short name of a state in the call matrix headers.
pub fn short(s: State, standard: Standard) -> &'static str {
    match s {
        State::Instantiated => "I",
        State::InitializationMode => "IM",
        State::StepComplete if standard == Standard::Fmi3 => "SM",
        State::StepComplete => "SC",
        State::Terminated => "T",
        State::Error => "E",
        State::Fatal => "F",
        State::EventMode => "EM",
        State::ContinuousTimeMode => "CT",
    }
}

/// The functions of `standard` in its call matrix: every one that takes an instance, except
/// FreeInstance, which is allowed everywhere.
pub fn matrix_functions(standard: Standard) -> impl Iterator<Item = Func> {
    Func::ALL
        .into_iter()
        .filter(move |&f| f != Func::FreeInstance && f.exists_in(standard))
}

/// The call matrix of `standard` as a Markdown table: every function that takes an instance, in
/// every state of both interfaces, with what a call with valid arguments returns.
pub fn call_matrix_markdown(standard: Standard) -> String {
    let mut out = match standard {
        Standard::Fmi2 => String::from(
            "What each FMI 2.0 function returns when called with valid arguments in each state: `OK`, or \
             `fmi2Error` because it is `refused` in that state, belongs to the `other interface`, or \
             asks for a status that does not exist (`no such status`). Every `fmi2Error` logs one line \
             naming the function and the state or the reason; the instance can still be reset and freed.\n\
             States: I Instantiated, IM InitializationMode, SC StepComplete, EM EventMode, \
             CT ContinuousTimeMode, T Terminated, E Error. fmi2FreeInstance is allowed in every state, \
             after a fatal error too; fmi2GetVersion and fmi2GetTypesPlatform take no instance. In ME \
             CT the set functions change continuous inputs only: a discrete input or tunable \
             parameter set to the value it has (or had before the event at that instant) is no \
             change, and a call with any other value for one sets nothing and returns fmi2Warning. \
             Generated by fmu-export (`state_machine::call_matrix_markdown`); a test drives every cell \
             through the C ABI of ZenerQuarterCar.fmu.\n\n",
        ),
        Standard::Fmi3 => String::from(
            "What each FMI 3.0 function returns when called with valid arguments in each state: `OK`, or \
             `fmi3Error` because it is `refused` in that state, belongs to the `other interface`, or \
             is a feature this FMU does not declare (`not provided`: clocks, configuration mode, \
             per-element dependencies). Every `fmi3Error` logs one line naming the function and the \
             state or the reason; the instance can still be reset and freed.\n\
             States: I Instantiated, IM InitializationMode, SM StepMode, EM EventMode, \
             CT ContinuousTimeMode, T Terminated, E Error (after a failed model computation). \
             Co-Simulation has no event mode (hasEventMode = false: fmi3InstantiateCoSimulation \
             refuses eventModeUsed) and never returns early. fmi3FreeInstance is allowed in every \
             state; fmi3GetVersion and fmi3InstantiateScheduledExecution take no instance (the \
             latter returns NULL: no Scheduled Execution). In ME CT the set functions change \
             continuous inputs only, as in FMI 2.0. Generated by fmu-export \
             (`state_machine::call_matrix_markdown`); a test drives every cell through the C ABI of \
             the FMI 3.0 ZenerQuarterCar.fmu.\n\n",
        ),
    };
    let mut header = String::from("| function |");
    let mut rule = String::from("|---|");
    for (i, states) in MATRIX_STATES {
        let tag = match i {
            Interface::CoSimulation => "CS",
            Interface::ModelExchange => "ME",
        };
        for s in states {
            header += &format!(" {tag} {} |", short(*s, standard));
            rule += "---|";
        }
    }
    out += &format!("{header}\n{rule}\n");
    for f in matrix_functions(standard) {
        out += &format!("| {} |", f.name_in(standard));
        for (i, states) in MATRIX_STATES {
            for s in states {
                out += &format!(" {} |", expected(standard, f, i, *s));
            }
        }
        out += "\n";
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table is indexed by discriminant: `Func::ALL` must list every function once, in
    /// declaration order, or some function would be refused everywhere.
    #[test]
    fn the_table_holds_the_rule_of_every_function() {
        for (i, f) in Func::ALL.into_iter().enumerate() {
            assert_eq!(f as usize, i, "{}", f.name());
            for standard in Standard::ALL {
                for interface in [Interface::ModelExchange, Interface::CoSimulation] {
                    assert_eq!(
                        f.allowed(standard, interface),
                        f.rule(standard, interface),
                        "{}",
                        f.name()
                    );
                }
            }
        }
        assert_eq!(Func::ActivateModelPartition as usize + 1, Func::ALL.len());
    }

    #[test]
    fn fatal_allows_no_call_free_instance_is_checked_apart() {
        for f in Func::ALL {
            for standard in Standard::ALL {
                for i in [Interface::ModelExchange, Interface::CoSimulation] {
                    let allowed = f.allowed(standard, i);
                    assert!(!allowed.contains(Fatal), "{}", f.name());
                    // No function is allowed in a state the interface never enters, and none
                    // anywhere by a standard that lacks it.
                    for s in State::ALL {
                        if allowed.contains(s) {
                            assert!(s.belongs_to(i), "{} {s} {i}", f.name());
                            assert!(f.exists_in(standard), "{} {standard}", f.name());
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn spot_checks_against_the_standard_table() {
        let cs = Interface::CoSimulation;
        let me = Interface::ModelExchange;
        let allowed = |f: Func, i| f.allowed(Standard::Fmi2, i);
        assert!(allowed(Func::DoStep, cs).contains(StepComplete));
        assert!(!allowed(Func::DoStep, cs).contains(InitializationMode));
        assert!(!allowed(Func::GetReal, cs).contains(Instantiated));
        assert!(allowed(Func::Terminate, cs).contains(StepComplete));
        assert!(!allowed(Func::Terminate, cs).contains(Instantiated));
        assert!(allowed(Func::Reset, cs).contains(Error));
        assert!(!allowed(Func::SetReal, cs).contains(Terminated));
        assert!(matrix_functions(Standard::Fmi2).all(|f| f.name().starts_with("fmi2")));
        assert!(
            matrix_functions(Standard::Fmi3).all(|f| f.name_in(Standard::Fmi3).starts_with("fmi3"))
        );
        // Model Exchange (FMI 2.0 section 3.2.3).
        assert!(allowed(Func::GetDerivatives, me).contains(ContinuousTimeMode));
        assert!(!allowed(Func::GetDerivatives, me).contains(Instantiated));
        assert!(allowed(Func::SetInteger, me).contains(EventMode));
        // Per variable: a discrete value only if it stays the same (instance tests).
        assert!(allowed(Func::SetInteger, me).contains(ContinuousTimeMode));
        assert!(allowed(Func::SetReal, me).contains(ContinuousTimeMode));
        assert!(allowed(Func::Terminate, me).contains(EventMode));
        assert!(!allowed(Func::NewDiscreteStates, me).contains(ContinuousTimeMode));
        // Each interface refuses the other's functions everywhere.
        assert!(State::ALL
            .iter()
            .all(|&s| !allowed(Func::DoStep, me).contains(s)));
        assert!(State::ALL
            .iter()
            .all(|&s| !allowed(Func::SetTime, cs).contains(s)));
    }

    #[test]
    fn fmi3_spot_checks() {
        let cs = Interface::CoSimulation;
        let me = Interface::ModelExchange;
        let allowed = |f: Func, i| f.allowed(Standard::Fmi3, i);
        assert!(allowed(Func::DoStep, cs).contains(StepComplete));
        assert!(!allowed(Func::SetupExperiment, cs).contains(Instantiated));
        assert!(!allowed(Func::SetRealInputDerivatives, cs).contains(StepComplete));
        assert!(!allowed(Func::GetRealStatus, cs).contains(StepComplete));
        assert!(allowed(Func::GetDerivatives, me).contains(InitializationMode));
        assert!(!Func::GetDerivatives
            .allowed(Standard::Fmi2, me)
            .contains(InitializationMode));
        assert!(allowed(Func::GetNumberOfContinuousStates, me).contains(Instantiated));
        assert!(State::ALL
            .iter()
            .all(|&s| !allowed(Func::EnterStepMode, cs).contains(s)));
        assert!(State::ALL
            .iter()
            .all(|&s| !Func::GetFloat32.allowed(Standard::Fmi2, cs).contains(s)));
        assert_eq!(
            Func::NewDiscreteStates.name_in(Standard::Fmi3),
            "fmi3UpdateDiscreteStates"
        );
        assert_eq!(StepComplete.name_in(Standard::Fmi3), "StepMode");
    }
}

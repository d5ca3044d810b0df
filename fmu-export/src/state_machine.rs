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

impl State {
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

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "InitializationMode",
            State::StepComplete => "StepComplete",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
            State::EventMode => "EventMode",
            State::ContinuousTimeMode => "ContinuousTimeMode",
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

/// The functions of FMI 2.0 Model Exchange and Co-Simulation that take an instance.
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
}

impl Func {
    /// Every function, in the order of the standard's header.
    pub const ALL: [Func; 41] = [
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
        }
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
            | Func::GetStringStatus => Some(Interface::CoSimulation),
            Func::EnterEventMode
            | Func::NewDiscreteStates
            | Func::EnterContinuousTimeMode
            | Func::CompletedIntegratorStep
            | Func::SetTime
            | Func::SetContinuousStates
            | Func::GetDerivatives
            | Func::GetEventIndicators
            | Func::GetContinuousStates
            | Func::GetNominalsOfContinuousStates => Some(Interface::ModelExchange),
            _ => None,
        }
    }

    /// The states in which the standard allows the call on an instance of `interface`: none for a
    /// function of the other interface. fmi2CancelStep is allowed only in StepInProgress, which this
    /// exporter never enters (no asynchronous steps). A lookup in a table that the compiler builds
    /// from [`Func::rule`], so that every entry point pays one load for its check.
    #[inline]
    pub fn allowed(self, interface: Interface) -> Mask {
        ALLOWED[self as usize][interface as usize]
    }

    /// The rule behind [`Func::allowed`].
    const fn rule(self, interface: Interface) -> Mask {
        let me = matches!(interface, Interface::ModelExchange);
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
            | Func::DeSerializeFMUstate => ANY_ALIVE,
            Func::SetupExperiment | Func::EnterInitializationMode => Mask::of(&[Instantiated]),
            Func::ExitInitializationMode => Mask::of(&[InitializationMode]),
            Func::Terminate if me => Mask::of(&[EventMode, ContinuousTimeMode]),
            Func::Terminate => Mask::of(&[StepComplete]),
            Func::GetReal
            | Func::GetInteger
            | Func::GetBoolean
            | Func::GetString
            | Func::GetDirectionalDerivative => GETTABLE,
            // In continuous-time mode the instance sets continuous inputs only; a discrete value
            // is no change or waits for event mode (instance::Instance::may_set).
            Func::SetReal | Func::SetInteger | Func::SetBoolean | Func::SetString if me => {
                Mask::of(&[
                    Instantiated,
                    InitializationMode,
                    EventMode,
                    ContinuousTimeMode,
                ])
            }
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
            Func::EnterEventMode => Mask::of(&[EventMode, ContinuousTimeMode]),
            Func::NewDiscreteStates | Func::EnterContinuousTimeMode => Mask::of(&[EventMode]),
            Func::CompletedIntegratorStep | Func::SetContinuousStates => {
                Mask::of(&[ContinuousTimeMode])
            }
            Func::SetTime => Mask::of(&[EventMode, ContinuousTimeMode]),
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
        };
        mask.within(interface)
    }
}

/// [`Func::rule`] for every function (by its discriminant) and interface (likewise).
const ALLOWED: [[Mask; 2]; Func::ALL.len()] = {
    let mut table = [[Mask(0); 2]; Func::ALL.len()];
    let mut i = 0;
    while i < Func::ALL.len() {
        let f = Func::ALL[i];
        table[f as usize][Interface::ModelExchange as usize] = f.rule(Interface::ModelExchange);
        table[f as usize][Interface::CoSimulation as usize] = f.rule(Interface::CoSimulation);
        i += 1;
    }
    table
};

/// Why a function allowed in a state still returns fmi2Error with valid arguments, if it always
/// does: the status kinds that only asynchronous steps have.
pub fn always_refused(f: Func) -> Option<&'static str> {
    match f {
        Func::GetStatus | Func::GetIntegerStatus | Func::GetStringStatus => {
            Some("no such status: steps are synchronous")
        }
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

/// What a call with valid arguments returns in a state: `OK`, or `Error` with the reason.
pub fn expected(f: Func, interface: Interface, state: State) -> &'static str {
    if f.interface().is_some_and(|i| i != interface) {
        "other interface"
    } else if !f.allowed(interface).contains(state) {
        "refused"
    } else if always_refused(f).is_some() {
        "no such status"
    } else {
        "OK"
    }
}

fn short(s: State) -> &'static str {
    match s {
        State::Instantiated => "I",
        State::InitializationMode => "IM",
        State::StepComplete => "SC",
        State::Terminated => "T",
        State::Error => "E",
        State::Fatal => "F",
        State::EventMode => "EM",
        State::ContinuousTimeMode => "CT",
    }
}

/// The call matrix as a Markdown table: every function that takes an instance, in every state of
/// both interfaces, with what a call with valid arguments returns.
pub fn call_matrix_markdown() -> String {
    let mut out = String::from(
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
    );
    let mut header = String::from("| function |");
    let mut rule = String::from("|---|");
    for (i, states) in MATRIX_STATES {
        let tag = match i {
            Interface::CoSimulation => "CS",
            Interface::ModelExchange => "ME",
        };
        for s in states {
            header += &format!(" {tag} {} |", short(*s));
            rule += "---|";
        }
    }
    out += &format!("{header}\n{rule}\n");
    for f in Func::ALL {
        if f == Func::FreeInstance {
            continue;
        }
        out += &format!("| {} |", f.name());
        for (i, states) in MATRIX_STATES {
            for s in states {
                out += &format!(" {} |", expected(f, i, *s));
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
            for interface in [Interface::ModelExchange, Interface::CoSimulation] {
                assert_eq!(f.allowed(interface), f.rule(interface), "{}", f.name());
            }
        }
        assert_eq!(
            Func::GetNominalsOfContinuousStates as usize + 1,
            Func::ALL.len()
        );
    }

    #[test]
    fn fatal_allows_no_call_free_instance_is_checked_apart() {
        for f in Func::ALL {
            for i in [Interface::ModelExchange, Interface::CoSimulation] {
                assert!(!f.allowed(i).contains(Fatal), "{}", f.name());
                // No function is allowed in a state the interface never enters.
                for s in State::ALL {
                    if f.allowed(i).contains(s) {
                        assert!(s.belongs_to(i), "{} {s} {i}", f.name());
                    }
                }
            }
        }
    }

    #[test]
    fn spot_checks_against_the_standard_table() {
        let cs = Interface::CoSimulation;
        let me = Interface::ModelExchange;
        assert!(Func::DoStep.allowed(cs).contains(StepComplete));
        assert!(!Func::DoStep.allowed(cs).contains(InitializationMode));
        assert!(!Func::GetReal.allowed(cs).contains(Instantiated));
        assert!(Func::Terminate.allowed(cs).contains(StepComplete));
        assert!(!Func::Terminate.allowed(cs).contains(Instantiated));
        assert!(Func::Reset.allowed(cs).contains(Error));
        assert!(!Func::SetReal.allowed(cs).contains(Terminated));
        assert!(Func::ALL.iter().all(|f| f.name().starts_with("fmi2")));
        // Model Exchange (FMI 2.0 section 3.2.3).
        assert!(Func::GetDerivatives
            .allowed(me)
            .contains(ContinuousTimeMode));
        assert!(!Func::GetDerivatives.allowed(me).contains(Instantiated));
        assert!(Func::SetInteger.allowed(me).contains(EventMode));
        // Per variable: a discrete value only if it stays the same (instance tests).
        assert!(Func::SetInteger.allowed(me).contains(ContinuousTimeMode));
        assert!(Func::SetReal.allowed(me).contains(ContinuousTimeMode));
        assert!(Func::Terminate.allowed(me).contains(EventMode));
        assert!(!Func::NewDiscreteStates
            .allowed(me)
            .contains(ContinuousTimeMode));
        // Each interface refuses the other's functions everywhere.
        assert!(State::ALL
            .iter()
            .all(|&s| !Func::DoStep.allowed(me).contains(s)));
        assert!(State::ALL
            .iter()
            .all(|&s| !Func::SetTime.allowed(cs).contains(s)));
    }
}

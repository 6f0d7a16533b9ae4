//! The state machines of FMI 2.0 (Model Exchange §3.2.3, Co-Simulation §4.2.4): which function may be called in
//! which state.

use std::fmt;

/// The states of a Co-Simulation instance (FMI 2.0 §4.2.4). `stepInProgress` is absent: `fmi2DoStep` always
/// completes before it returns (this FMU never answers fmi2Pending).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelState {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode,
    /// Model Exchange: at an event (after initialization or `fmi2EnterEventMode`).
    EventMode,
    /// Model Exchange: the importer integrates (after `fmi2EnterContinuousTimeMode`).
    ContinuousTimeMode,
    /// At a communication point, ready for `fmi2DoStep`.
    StepComplete,
    /// A step was discarded; only status queries, reads, `fmi2Terminate` and `fmi2Reset` remain.
    StepFailed,
    /// A step was cancelled (unreachable here, kept for the standard's table).
    StepCanceled,
    /// After `fmi2Terminate`.
    Terminated,
    /// After a call failed in a way that leaves the instance unusable until `fmi2Reset` (a caught panic).
    Error,
    /// Unrecoverable; only `fmi2FreeInstance` is allowed.
    Fatal,
}

impl ModelState {
    /// The number serialized FMU states store for the state: fixed here, not the enum's order, so that reordering
    /// the enum cannot change the format (a unit test pins them).
    pub const fn code(self) -> u8 {
        match self {
            ModelState::Instantiated => 0,
            ModelState::InitializationMode => 1,
            ModelState::EventMode => 2,
            ModelState::ContinuousTimeMode => 3,
            ModelState::StepComplete => 4,
            ModelState::StepFailed => 5,
            ModelState::StepCanceled => 6,
            ModelState::Terminated => 7,
            ModelState::Error => 8,
            ModelState::Fatal => 9,
        }
    }

    /// The state of [`ModelState::code`] `code`.
    pub fn from_code(code: u8) -> Option<ModelState> {
        ALL_STATES.into_iter().find(|s| s.code() == code)
    }
}

impl fmt::Display for ModelState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            ModelState::Instantiated => "instantiated",
            ModelState::InitializationMode => "initializationMode",
            ModelState::EventMode => "eventMode",
            ModelState::ContinuousTimeMode => "continuousTimeMode",
            ModelState::StepComplete => "stepComplete",
            ModelState::StepFailed => "stepFailed",
            ModelState::StepCanceled => "stepCanceled",
            ModelState::Terminated => "terminated",
            ModelState::Error => "error",
            ModelState::Fatal => "fatal",
        };
        f.write_str(name)
    }
}

/// The exported FMI 2.0 functions whose legality depends on the state (`fmi2FreeInstance` is legal everywhere).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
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
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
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

/// The interface an instance was created for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmuKind {
    /// fmi2ModelExchange.
    ModelExchange,
    /// fmi2CoSimulation.
    CoSimulation,
}

use ModelState as S;

/// A set of states, one bit each: the state-machine check runs on every call, twice per communication step.
pub type StateSet = u16;

/// Every state, in declaration order (also the order of their codes in serialized FMU states).
pub const ALL_STATES: [ModelState; 10] = [
    S::Instantiated,
    S::InitializationMode,
    S::EventMode,
    S::ContinuousTimeMode,
    S::StepComplete,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
    S::Error,
    S::Fatal,
];

#[inline]
const fn bit(state: ModelState) -> StateSet {
    1 << state as u16
}

/// The set of these states.
pub const fn set(states: &[ModelState]) -> StateSet {
    let (mut mask, mut i) = (0, 0);
    while i < states.len() {
        mask |= bit(states[i]);
        i += 1;
    }
    mask
}

const AFTER_INIT: StateSet = set(&[
    S::StepComplete,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
    S::Error,
]);
const READABLE: StateSet = set(&[
    S::InitializationMode,
    S::StepComplete,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
    S::Error,
]);
const STATUS_QUERIES: StateSet = set(&[
    S::StepComplete,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
]);
const WRITABLE: StateSet = set(&[S::Instantiated, S::InitializationMode, S::StepComplete]);
const ME_READABLE: StateSet = set(&[
    S::InitializationMode,
    S::EventMode,
    S::ContinuousTimeMode,
    S::Terminated,
    S::Error,
]);
const ME_WRITABLE: StateSet = set(&[
    S::Instantiated,
    S::InitializationMode,
    S::EventMode,
    S::ContinuousTimeMode,
]);
const ME_ALIVE: StateSet = set(&[
    S::Instantiated,
    S::InitializationMode,
    S::EventMode,
    S::ContinuousTimeMode,
    S::Terminated,
    S::Error,
]);
const ALIVE: StateSet = set(&[
    S::Instantiated,
    S::InitializationMode,
    S::StepComplete,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
    S::Error,
]);

impl Call {
    /// The C name, for log messages.
    pub fn name(self) -> &'static str {
        match self {
            Call::SetDebugLogging => "fmi2SetDebugLogging",
            Call::SetupExperiment => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::Terminate => "fmi2Terminate",
            Call::Reset => "fmi2Reset",
            Call::GetReal => "fmi2GetReal",
            Call::GetInteger => "fmi2GetInteger",
            Call::GetBoolean => "fmi2GetBoolean",
            Call::GetString => "fmi2GetString",
            Call::SetReal => "fmi2SetReal",
            Call::SetInteger => "fmi2SetInteger",
            Call::SetBoolean => "fmi2SetBoolean",
            Call::SetString => "fmi2SetString",
            Call::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Call::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Call::DoStep => "fmi2DoStep",
            Call::CancelStep => "fmi2CancelStep",
            Call::GetStatus => "fmi2GetStatus",
            Call::GetRealStatus => "fmi2GetRealStatus",
            Call::GetIntegerStatus => "fmi2GetIntegerStatus",
            Call::GetBooleanStatus => "fmi2GetBooleanStatus",
            Call::GetStringStatus => "fmi2GetStringStatus",
            Call::GetFMUstate => "fmi2GetFMUstate",
            Call::SetFMUstate => "fmi2SetFMUstate",
            Call::FreeFMUstate => "fmi2FreeFMUstate",
            Call::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Call::SerializeFMUstate => "fmi2SerializeFMUstate",
            Call::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Call::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Call::EnterEventMode => "fmi2EnterEventMode",
            Call::NewDiscreteStates => "fmi2NewDiscreteStates",
            Call::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
            Call::CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
            Call::SetTime => "fmi2SetTime",
            Call::SetContinuousStates => "fmi2SetContinuousStates",
            Call::GetDerivatives => "fmi2GetDerivatives",
            Call::GetEventIndicators => "fmi2GetEventIndicators",
            Call::GetContinuousStates => "fmi2GetContinuousStates",
            Call::GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
        }
    }

    /// The states in which the standard allows the call for this interface. SetXXX is allowed where *some*
    /// variable may be set; which ones is decided per variable.
    #[inline]
    pub fn allowed_states(self, kind: FmuKind) -> StateSet {
        match kind {
            FmuKind::CoSimulation => self.cs_states(),
            FmuKind::ModelExchange => self.me_states(),
        }
    }

    /// FMI 2.0 §3.2.3, the table of the ME state machine; lenient where FMPy and CVode-based importers read
    /// states and derivatives one mode early.
    #[inline]
    fn me_states(self) -> StateSet {
        match self {
            Call::SetDebugLogging | Call::Reset => ME_ALIVE,
            Call::SetupExperiment | Call::EnterInitializationMode => set(&[S::Instantiated]),
            Call::ExitInitializationMode => set(&[S::InitializationMode]),
            Call::Terminate | Call::EnterEventMode | Call::SetTime => {
                set(&[S::EventMode, S::ContinuousTimeMode])
            }
            Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString => ME_READABLE,
            Call::GetDerivatives | Call::GetEventIndicators | Call::GetContinuousStates => {
                ME_READABLE
            }
            Call::GetNominalsOfContinuousStates => ME_ALIVE,
            // In Continuous-Time Mode only continuous inputs may change, and they are Real.
            Call::SetReal => ME_WRITABLE,
            Call::SetInteger | Call::SetBoolean | Call::SetString => {
                set(&[S::Instantiated, S::InitializationMode, S::EventMode])
            }
            Call::NewDiscreteStates | Call::EnterContinuousTimeMode => set(&[S::EventMode]),
            Call::CompletedIntegratorStep => set(&[S::ContinuousTimeMode]),
            Call::SetContinuousStates => set(&[S::EventMode, S::ContinuousTimeMode]),
            Call::GetFMUstate
            | Call::SetFMUstate
            | Call::FreeFMUstate
            | Call::SerializedFMUstateSize
            | Call::SerializeFMUstate
            | Call::DeSerializeFMUstate => ME_ALIVE,
            Call::GetDirectionalDerivative => ME_READABLE,
            Call::SetRealInputDerivatives
            | Call::GetRealOutputDerivatives
            | Call::DoStep
            | Call::CancelStep
            | Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => 0,
        }
    }

    /// FMI 2.0 §4.2.4, the table of the CS state machine.
    #[inline]
    fn cs_states(self) -> StateSet {
        match self {
            Call::SetDebugLogging | Call::Reset => ALIVE,
            Call::SetupExperiment | Call::EnterInitializationMode => set(&[S::Instantiated]),
            Call::ExitInitializationMode => set(&[S::InitializationMode]),
            Call::Terminate => set(&[S::StepComplete, S::StepFailed]),
            Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString => READABLE,
            Call::SetReal | Call::SetInteger | Call::SetBoolean | Call::SetString => WRITABLE,
            Call::SetRealInputDerivatives => WRITABLE,
            Call::GetRealOutputDerivatives => AFTER_INIT,
            Call::DoStep => set(&[S::StepComplete]),
            // Only legal while a step is in progress, which never happens here.
            Call::CancelStep => 0,
            Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => STATUS_QUERIES,
            Call::GetFMUstate
            | Call::SetFMUstate
            | Call::FreeFMUstate
            | Call::SerializedFMUstateSize
            | Call::SerializeFMUstate
            | Call::DeSerializeFMUstate => ALIVE,
            Call::GetDirectionalDerivative => READABLE,
            Call::EnterEventMode
            | Call::NewDiscreteStates
            | Call::EnterContinuousTimeMode
            | Call::CompletedIntegratorStep
            | Call::SetTime
            | Call::SetContinuousStates
            | Call::GetDerivatives
            | Call::GetEventIndicators
            | Call::GetContinuousStates
            | Call::GetNominalsOfContinuousStates => 0,
        }
    }

    /// Whether the call is legal in `state` for this interface.
    #[inline]
    pub fn allowed_in(self, kind: FmuKind, state: ModelState) -> bool {
        self.allowed_states(kind) & bit(state) != 0
    }
}

impl ModelState {
    /// FMI 3.0's name of the state (FMI 3.0 calls stepComplete Step Mode and stepFailed Step Discarded).
    pub fn fmi3_name(self) -> &'static str {
        match self {
            ModelState::Instantiated => "Instantiated",
            ModelState::InitializationMode => "Initialization Mode",
            ModelState::EventMode => "Event Mode",
            ModelState::ContinuousTimeMode => "Continuous-Time Mode",
            ModelState::StepComplete => "Step Mode",
            ModelState::StepFailed | ModelState::StepCanceled => "Step Discarded",
            ModelState::Terminated => "Terminated",
            ModelState::Error => "the error state",
            ModelState::Fatal => "the fatal state",
        }
    }
}

/// "a, b or c" of the states' names, for the message that lists where a call would have been legal.
pub fn list_states(states: StateSet, name: impl Fn(ModelState) -> String) -> String {
    let names: Vec<String> = ALL_STATES
        .into_iter()
        .filter(|s| states & bit(*s) != 0)
        .map(name)
        .collect();
    match names.as_slice() {
        [] => "no state this FMU reaches".to_owned(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The codes are part of the serialized FMU state's format: changing one must be a deliberate format change.
    #[test]
    fn state_codes_are_pinned_and_round_trip() {
        let pinned = [
            (S::Instantiated, 0),
            (S::InitializationMode, 1),
            (S::EventMode, 2),
            (S::ContinuousTimeMode, 3),
            (S::StepComplete, 4),
            (S::StepFailed, 5),
            (S::StepCanceled, 6),
            (S::Terminated, 7),
            (S::Error, 8),
            (S::Fatal, 9),
        ];
        assert_eq!(pinned.len(), ALL_STATES.len());
        for (state, code) in pinned {
            assert_eq!(state.code(), code, "{state}");
            assert_eq!(ModelState::from_code(code), Some(state));
        }
        assert_eq!(ModelState::from_code(10), None);
        assert_eq!(ModelState::from_code(255), None);
    }

    #[test]
    fn the_standard_sequence_is_legal_and_do_step_is_not_legal_before_initialization() {
        let sequence = [
            (Call::SetupExperiment, S::Instantiated),
            (Call::EnterInitializationMode, S::Instantiated),
            (Call::SetReal, S::InitializationMode),
            (Call::ExitInitializationMode, S::InitializationMode),
            (Call::DoStep, S::StepComplete),
            (Call::GetReal, S::StepComplete),
            (Call::GetBooleanStatus, S::StepFailed),
            (Call::Terminate, S::StepComplete),
            (Call::Reset, S::Terminated),
        ];
        for (call, state) in sequence {
            assert!(
                call.allowed_in(FmuKind::CoSimulation, state),
                "{call:?} in {state}"
            );
        }
        for state in [
            S::Instantiated,
            S::InitializationMode,
            S::StepFailed,
            S::Terminated,
            S::Error,
            S::Fatal,
        ] {
            assert!(
                !Call::DoStep.allowed_in(FmuKind::CoSimulation, state),
                "DoStep in {state}"
            );
        }
        let cs = FmuKind::CoSimulation;
        assert!(!Call::GetReal.allowed_in(cs, S::Instantiated));
        assert!(!Call::Reset.allowed_in(cs, S::Fatal));
        assert!(!Call::Terminate.allowed_in(cs, S::Instantiated));
        assert!(
            !Call::GetDerivatives.allowed_in(cs, S::StepComplete),
            "ME calls are illegal in a CS instance"
        );
    }

    #[test]
    fn the_model_exchange_sequence_is_legal_and_cs_calls_are_not() {
        let me = FmuKind::ModelExchange;
        let sequence = [
            (Call::EnterInitializationMode, S::Instantiated),
            (Call::ExitInitializationMode, S::InitializationMode),
            (Call::NewDiscreteStates, S::EventMode),
            (Call::EnterContinuousTimeMode, S::EventMode),
            (Call::SetTime, S::ContinuousTimeMode),
            (Call::SetContinuousStates, S::ContinuousTimeMode),
            (Call::GetDerivatives, S::ContinuousTimeMode),
            (Call::CompletedIntegratorStep, S::ContinuousTimeMode),
            (Call::EnterEventMode, S::ContinuousTimeMode),
            (Call::Terminate, S::EventMode),
        ];
        for (call, state) in sequence {
            assert!(call.allowed_in(me, state), "{call:?} in {state}");
        }
        assert!(!Call::NewDiscreteStates.allowed_in(me, S::ContinuousTimeMode));
        assert!(!Call::CompletedIntegratorStep.allowed_in(me, S::EventMode));
        assert!(!Call::DoStep.allowed_in(me, S::EventMode));
    }

    #[test]
    fn state_lists_read_as_english() {
        assert_eq!(
            list_states(set(&[S::StepComplete]), |s| s.to_string()),
            "stepComplete"
        );
        assert_eq!(
            list_states(set(&[S::StepComplete, S::StepFailed, S::Terminated]), |s| s
                .to_string()),
            "stepComplete, stepFailed or terminated"
        );
    }
}

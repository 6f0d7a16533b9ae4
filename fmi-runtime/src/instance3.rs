//! One FMI 3.0 instance in safe Rust: FMI 3.0's state machine (§3.2, §4.2) over the same [`Instance`] and model
//! the FMI 2.0 front end uses, the Co-Simulation options of `fmi3InstantiateCoSimulation` (Event Mode, early
//! return), the variables FMI 3.0 adds (`time` and the event indicators), and the adjoint derivatives.
//!
//! The states map onto the runtime's [`ModelState`]: Step Mode is stepComplete, Step Discarded is stepFailed, and
//! a Co-Simulation instance in Event Mode is in eventMode (FMU states record it, so a state saved there restores
//! there).

use crate::instance::{EventOptions, Instance};
use crate::model::{Fmu, StepEnd};
use crate::problem::Problem;
use crate::state_machine::{set, FmuKind, ModelState, StateSet};

use ModelState as S;

/// The FMI 3.0 functions whose legality depends on the state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call3 {
    SetDebugLogging,
    EnterInitializationMode,
    ExitInitializationMode,
    EnterEventMode,
    Terminate,
    Reset,
    /// Any fmi3GetXXX of variable values.
    Get,
    /// fmi3SetFloat64 (continuous inputs may change in Continuous-Time Mode).
    SetFloat,
    /// The other fmi3SetXXX.
    SetDiscrete,
    GetNumberOfVariableDependencies,
    GetVariableDependencies,
    GetFMUState,
    SetFMUState,
    FreeFMUState,
    SerializedFMUStateSize,
    SerializeFMUState,
    DeserializeFMUState,
    GetDirectionalDerivative,
    GetAdjointDerivative,
    EnterConfigurationMode,
    ExitConfigurationMode,
    Clock,
    EvaluateDiscreteStates,
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetContinuousStateDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    GetNumberOfEventIndicators,
    GetNumberOfContinuousStates,
    EnterStepMode,
    GetOutputDerivatives,
    DoStep,
    ActivateModelPartition,
}

/// Every state an instance lives in (fatal: only fmi3FreeInstance).
const ALIVE: StateSet = set(&[
    S::Instantiated,
    S::InitializationMode,
    S::EventMode,
    S::ContinuousTimeMode,
    S::StepComplete,
    S::StepFailed,
    S::Terminated,
    S::Error,
]);
const READABLE: StateSet = set(&[
    S::InitializationMode,
    S::EventMode,
    S::ContinuousTimeMode,
    S::StepComplete,
    S::StepFailed,
    S::Terminated,
    S::Error,
]);
const ME_EVALUATION: StateSet = set(&[
    S::InitializationMode,
    S::EventMode,
    S::ContinuousTimeMode,
    S::Terminated,
]);

impl Call3 {
    /// The C name, for log messages.
    pub fn name(self) -> &'static str {
        match self {
            Call3::SetDebugLogging => "fmi3SetDebugLogging",
            Call3::EnterInitializationMode => "fmi3EnterInitializationMode",
            Call3::ExitInitializationMode => "fmi3ExitInitializationMode",
            Call3::EnterEventMode => "fmi3EnterEventMode",
            Call3::Terminate => "fmi3Terminate",
            Call3::Reset => "fmi3Reset",
            Call3::Get => "fmi3Get",
            Call3::SetFloat => "fmi3SetFloat64",
            Call3::SetDiscrete => "fmi3Set",
            Call3::GetNumberOfVariableDependencies => "fmi3GetNumberOfVariableDependencies",
            Call3::GetVariableDependencies => "fmi3GetVariableDependencies",
            Call3::GetFMUState => "fmi3GetFMUState",
            Call3::SetFMUState => "fmi3SetFMUState",
            Call3::FreeFMUState => "fmi3FreeFMUState",
            Call3::SerializedFMUStateSize => "fmi3SerializedFMUStateSize",
            Call3::SerializeFMUState => "fmi3SerializeFMUState",
            Call3::DeserializeFMUState => "fmi3DeserializeFMUState",
            Call3::GetDirectionalDerivative => "fmi3GetDirectionalDerivative",
            Call3::GetAdjointDerivative => "fmi3GetAdjointDerivative",
            Call3::EnterConfigurationMode => "fmi3EnterConfigurationMode",
            Call3::ExitConfigurationMode => "fmi3ExitConfigurationMode",
            Call3::Clock => "fmi3 clock function",
            Call3::EvaluateDiscreteStates => "fmi3EvaluateDiscreteStates",
            Call3::UpdateDiscreteStates => "fmi3UpdateDiscreteStates",
            Call3::EnterContinuousTimeMode => "fmi3EnterContinuousTimeMode",
            Call3::CompletedIntegratorStep => "fmi3CompletedIntegratorStep",
            Call3::SetTime => "fmi3SetTime",
            Call3::SetContinuousStates => "fmi3SetContinuousStates",
            Call3::GetContinuousStateDerivatives => "fmi3GetContinuousStateDerivatives",
            Call3::GetEventIndicators => "fmi3GetEventIndicators",
            Call3::GetContinuousStates => "fmi3GetContinuousStates",
            Call3::GetNominalsOfContinuousStates => "fmi3GetNominalsOfContinuousStates",
            Call3::GetNumberOfEventIndicators => "fmi3GetNumberOfEventIndicators",
            Call3::GetNumberOfContinuousStates => "fmi3GetNumberOfContinuousStates",
            Call3::EnterStepMode => "fmi3EnterStepMode",
            Call3::GetOutputDerivatives => "fmi3GetOutputDerivatives",
            Call3::DoStep => "fmi3DoStep",
            Call3::ActivateModelPartition => "fmi3ActivateModelPartition",
        }
    }

    /// The states in which FMI 3.0 allows the call for this interface (the state-machine figures of §3.2 and
    /// §4.2; reads are also allowed in Step Discarded and after an error, as FMI 2.0 allows, so that a master can
    /// see the last valid values).
    #[inline]
    pub fn allowed_states(self, kind: FmuKind) -> StateSet {
        let me = kind == FmuKind::ModelExchange;
        let reachable = if me {
            !set(&[S::StepComplete, S::StepFailed])
        } else {
            !set(&[S::ContinuousTimeMode])
        };
        self.states(me) & reachable
    }

    #[inline]
    fn states(self, me: bool) -> StateSet {
        let only = |yes: bool, states: StateSet| if yes { states } else { 0 };
        match self {
            Call3::SetDebugLogging | Call3::Reset => ALIVE,
            Call3::GetNumberOfVariableDependencies | Call3::GetVariableDependencies => ALIVE,
            Call3::GetNumberOfEventIndicators | Call3::GetNumberOfContinuousStates => ALIVE,
            Call3::GetFMUState
            | Call3::SetFMUState
            | Call3::FreeFMUState
            | Call3::SerializedFMUStateSize
            | Call3::SerializeFMUState
            | Call3::DeserializeFMUState => ALIVE,
            Call3::EnterInitializationMode => set(&[S::Instantiated]),
            Call3::ExitInitializationMode => set(&[S::InitializationMode]),
            Call3::EnterEventMode => set(&[S::ContinuousTimeMode, S::StepComplete]),
            Call3::Terminate => set(&[
                S::EventMode,
                S::ContinuousTimeMode,
                S::StepComplete,
                S::StepFailed,
            ]),
            Call3::Get => READABLE,
            Call3::SetFloat => set(&[
                S::Instantiated,
                S::InitializationMode,
                S::EventMode,
                S::ContinuousTimeMode,
                S::StepComplete,
            ]),
            Call3::SetDiscrete => set(&[
                S::Instantiated,
                S::InitializationMode,
                S::EventMode,
                S::StepComplete,
            ]),
            Call3::GetDirectionalDerivative | Call3::GetAdjointDerivative => set(&[
                S::InitializationMode,
                S::EventMode,
                S::ContinuousTimeMode,
                S::StepComplete,
                S::Terminated,
            ]),
            Call3::EnterConfigurationMode => set(&[S::Instantiated, S::EventMode, S::StepComplete]),
            // There is no Configuration Mode to leave: entering it is refused.
            Call3::ExitConfigurationMode => 0,
            Call3::Clock | Call3::ActivateModelPartition => 0,
            Call3::EvaluateDiscreteStates | Call3::UpdateDiscreteStates => set(&[S::EventMode]),
            Call3::EnterContinuousTimeMode => only(me, set(&[S::EventMode])),
            Call3::CompletedIntegratorStep | Call3::SetContinuousStates => {
                only(me, set(&[S::ContinuousTimeMode]))
            }
            Call3::SetTime => only(me, set(&[S::EventMode, S::ContinuousTimeMode])),
            Call3::GetContinuousStateDerivatives
            | Call3::GetEventIndicators
            | Call3::GetContinuousStates
            | Call3::GetNominalsOfContinuousStates => only(me, ME_EVALUATION),
            // From Initialization Mode only through fmi3ExitInitializationMode, which initializes the model (the
            // Reference FMUs also accept it there).
            Call3::EnterStepMode => only(!me, set(&[S::EventMode])),
            Call3::GetOutputDerivatives => {
                only(!me, set(&[S::StepComplete, S::StepFailed, S::Terminated]))
            }
            Call3::DoStep => only(!me, set(&[S::StepComplete])),
        }
    }
}

/// What `fmi3DoStep` reports besides its status.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// The master must handle an event at `last_successful_time` in Event Mode.
    pub event_handling_needed: bool,
    /// The step ended before its end.
    pub early_return: bool,
    /// Where the step ended.
    pub last_successful_time: f64,
}

/// One FMI 3.0 instance of an FMU with model `M`.
#[derive(Debug)]
pub struct Instance3<M> {
    inner: Instance<M>,
    options: EventOptions,
}

impl<M: Fmu> Instance3<M> {
    /// A Model Exchange instance, or a Co-Simulation one with the options of `fmi3InstantiateCoSimulation`.
    pub fn new(inner: Instance<M>, event_mode_used: bool, early_return_allowed: bool) -> Self {
        Instance3 {
            inner,
            options: EventOptions {
                event_mode_used,
                early_return_allowed,
            },
        }
    }

    /// The FMI-version-neutral instance underneath.
    pub fn inner(&self) -> &Instance<M> {
        &self.inner
    }

    /// See [`Instance3::inner`].
    pub fn inner_mut(&mut self) -> &mut Instance<M> {
        &mut self.inner
    }

    /// The options the instance was created with (FMU states record them).
    pub fn options(&self) -> EventOptions {
        self.options
    }

    /// Whether the importer asked for early return (`earlyReturnAllowed`).
    pub fn early_return_allowed(&self) -> bool {
        self.options.early_return_allowed
    }

    /// Refuses a call FMI 3.0 does not allow in the current state; the state is left as it is.
    #[inline]
    pub fn check(&self, call: Call3) -> Result<(), Problem> {
        let allowed = call.allowed_states(self.inner.kind());
        if allowed & set(&[self.inner.state()]) != 0 {
            return Ok(());
        }
        Err(self.inner.not_allowed(allowed))
    }

    /// `fmi3EnterInitializationMode`: the experiment, then Initialization Mode. A warning (a clamped tolerance)
    /// still enters it.
    pub fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), Problem> {
        let experiment = self.inner.setup_experiment(tolerance, start, stop);
        if let Err(problem) = &experiment {
            if problem.status != crate::problem::Status::Warning {
                return experiment;
            }
        }
        self.inner.enter_initialization_mode()?;
        experiment
    }

    /// `fmi3ExitInitializationMode`: Model Exchange and a Co-Simulation with `eventModeUsed` go to Event Mode,
    /// other Co-Simulation instances to Step Mode (§4.2.1).
    pub fn exit_initialization_mode(&mut self) -> Result<(), Problem> {
        self.inner.exit_initialization_mode()?;
        if self.inner.kind() == FmuKind::CoSimulation && self.options.event_mode_used {
            self.inner.enter_event_mode()?;
        }
        Ok(())
    }

    /// `fmi3EnterEventMode`; a Co-Simulation instance needs `eventModeUsed`.
    pub fn enter_event_mode(&mut self) -> Result<(), Problem> {
        if self.inner.kind() == FmuKind::CoSimulation && !self.options.event_mode_used {
            return Err(Problem::error(
                "the instance was created with eventModeUsed = false, so it has no Event Mode",
            ));
        }
        self.inner.enter_event_mode()
    }

    /// `fmi3UpdateDiscreteStates`: returns terminateSimulation. In Model Exchange the region becomes the one the
    /// state is in; in Co-Simulation the event the step returned at is completed.
    pub fn update_discrete_states(&mut self) -> Result<bool, Problem> {
        match self.inner.kind() {
            FmuKind::ModelExchange => self.inner.new_discrete_states(),
            FmuKind::CoSimulation => {
                self.inner.complete_event();
                Ok(false)
            }
        }
    }

    /// `fmi3EnterStepMode`. An event not yet completed by `fmi3UpdateDiscreteStates` is completed here (the
    /// standard's sequence calls it, but the values after the event must not depend on that).
    pub fn enter_step_mode(&mut self) {
        self.inner.complete_event();
        self.inner.enter_step_mode();
    }

    /// `fmi3DoStep`. With `eventModeUsed` and `earlyReturnAllowed` the step returns at each event, for the master
    /// to handle in Event Mode. Otherwise `intermediate_update` is asked at each event whether to return there
    /// (the importer's intermediate-update callback), and events are handled inside the step as FMI 2.0 does.
    #[inline]
    pub fn do_step<U: FnMut(f64) -> bool>(
        &mut self,
        tc: f64,
        h: f64,
        mut intermediate_update: U,
    ) -> Result<StepReport, Problem> {
        let in_event_mode = self.options.event_mode_used && self.options.early_return_allowed;
        let early = self.options.early_return_allowed;
        let stop = |t: f64| {
            let requested = intermediate_update(t);
            in_event_mode || (early && requested)
        };
        let end = self.inner.do_step(tc, h, stop)?;
        let last_successful_time = self.inner.model().time();
        Ok(match end {
            StepEnd::Reached => StepReport {
                event_handling_needed: false,
                early_return: false,
                last_successful_time,
            },
            StepEnd::Event(t) => {
                if !in_event_mode {
                    self.inner.complete_event();
                }
                StepReport {
                    event_handling_needed: in_event_mode,
                    // An event on the step's end is handled there, but the step did not end early.
                    early_return: t < tc + h,
                    last_successful_time,
                }
            }
        })
    }

    /// `fmi3GetFloat64`: the model's variables, `time` and the event indicators (in both interfaces) that FMI 3.0
    /// numbers after them.
    #[inline]
    pub fn get_float64(&self, vrs: &[u32], values: &mut [f64]) -> Result<(), Problem> {
        let last = M::DESCRIPTION.last_value_reference;
        if vrs.iter().all(|&vr| vr <= last) {
            return self.inner.get_real(vrs, values);
        }
        let mut indicators = None;
        for (value, &vr) in values.iter_mut().zip(vrs) {
            *value = if vr <= last {
                self.inner.model().get_real(vr, self.inner.state())?
            } else if vr == M::DESCRIPTION.time_vr() {
                self.inner.model().time()
            } else {
                self.event_indicator(vr, &mut indicators)?
            };
        }
        Ok(())
    }

    /// The event indicator with value reference `vr`, from all of them evaluated once per call into `cache`.
    fn event_indicator(&self, vr: u32, cache: &mut Option<Vec<f64>>) -> Result<f64, Problem> {
        let Some(i) = M::DESCRIPTION.event_indicator_index(vr) else {
            return Err(M::unknown_reference(vr, "Float64"));
        };
        if cache.is_none() {
            let mut z = vec![0.0; M::DESCRIPTION.event_indicators];
            self.inner.get_event_indicators(&mut z)?;
            *cache = Some(z);
        }
        Ok(cache.as_ref().map_or(0.0, |z| z[i]))
    }

    /// `fmi3SetFloat64`: all or nothing. `time` and the event indicators are the FMU's to compute.
    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Problem> {
        let last = M::DESCRIPTION.last_value_reference;
        if let Some(&vr) = vrs.iter().find(|&&vr| vr > last) {
            let what = if vr == M::DESCRIPTION.time_vr() {
                "time, the independent variable (fmi3SetTime sets it in Model Exchange)"
            } else {
                "not a variable that can be set"
            };
            return Err(Problem::error(format!(
                "value reference {vr} refused: it is {what}"
            )));
        }
        self.inner.set_real(vrs, values)
    }

    /// `fmi3GetAdjointDerivative`: sensitivity_j = Σ_i seed_i ∂unknown_i/∂known_j, one column of the model's
    /// (analytic) directional derivative per known.
    pub fn adjoint_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), Problem> {
        let mut column = vec![0.0; unknowns.len()];
        for (s, &known) in sensitivity.iter_mut().zip(knowns) {
            self.inner
                .directional_derivative(unknowns, &[known], &[1.0], &mut column)?;
            *s = seed.iter().zip(&column).map(|(a, b)| a * b).sum();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state_machine::list_states;

    #[test]
    fn the_standard_sequences_are_legal_and_the_other_interfaces_calls_are_not() {
        let (cs, me) = (FmuKind::CoSimulation, FmuKind::ModelExchange);
        for (kind, call, state, legal) in [
            (cs, Call3::EnterInitializationMode, S::Instantiated, true),
            (
                cs,
                Call3::ExitInitializationMode,
                S::InitializationMode,
                true,
            ),
            (cs, Call3::UpdateDiscreteStates, S::EventMode, true),
            (cs, Call3::EnterStepMode, S::EventMode, true),
            (cs, Call3::DoStep, S::StepComplete, true),
            (cs, Call3::EnterEventMode, S::StepComplete, true),
            (cs, Call3::Get, S::StepFailed, true),
            (cs, Call3::Terminate, S::StepFailed, true),
            (cs, Call3::DoStep, S::EventMode, false),
            (cs, Call3::EnterStepMode, S::InitializationMode, false),
            (cs, Call3::SetTime, S::EventMode, false),
            (cs, Call3::Reset, S::Fatal, false),
            (me, Call3::UpdateDiscreteStates, S::EventMode, true),
            (me, Call3::EnterContinuousTimeMode, S::EventMode, true),
            (me, Call3::SetContinuousStates, S::ContinuousTimeMode, true),
            (
                me,
                Call3::CompletedIntegratorStep,
                S::ContinuousTimeMode,
                true,
            ),
            (me, Call3::EnterEventMode, S::ContinuousTimeMode, true),
            (me, Call3::EnterStepMode, S::EventMode, false),
            (me, Call3::SetDiscrete, S::ContinuousTimeMode, false),
        ] {
            let allowed = call.allowed_states(kind) & set(&[state]) != 0;
            assert_eq!(allowed, legal, "{kind:?} {call:?} in {state}");
        }
    }

    #[test]
    fn refusals_name_the_states_in_fmi3_terms() {
        assert_eq!(
            list_states(
                Call3::Terminate.allowed_states(FmuKind::CoSimulation),
                |s| s.fmi3_name().to_owned()
            ),
            "Event Mode, Step Mode or Step Discarded"
        );
    }
}

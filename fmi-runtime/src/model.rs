//! What the runtime asks of a model: the model side of an FMU, as one trait. Nothing in it is FMI 2.0's own
//! (no C types, no fmi2 names), so an FMI 3.0 front end can sit over the same implementation. The runtime calls
//! it only after the state machine has allowed the call, with its arguments checked (lengths, NULL pointers), and
//! is generic over it: every call is monomorphised, with no dynamic dispatch on the step path.

use crate::logger::Category;
use crate::problem::Problem;
use crate::state_machine::{FmuKind, ModelState};

/// Where log messages go: the importer's logger, filtered by category.
pub trait Log {
    /// Whether a message of `category` would be delivered (so that callers can skip formatting it).
    fn enabled(&self, category: Category) -> bool;
    /// Delivers `message` under `category`.
    fn log(&self, category: Category, message: &str);
}

/// What `SetupExperiment` fixed, or the DefaultExperiment when it was not called.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    /// Start time, s.
    pub start: f64,
    /// Stop time, s, when the importer defined one.
    pub stop: Option<f64>,
    /// Relative tolerance, already clamped to [`Model::TOLERANCE_RANGE`].
    pub tolerance: f64,
}

/// How a Co-Simulation step ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepEnd {
    /// At the step's target time.
    Reached,
    /// Early, at a switching event at this time (FMI 3.0's early return). The discrete states are still the ones
    /// before it until [`Model::complete_event`].
    Event(f64),
}

/// The model side of an FMU.
pub trait Model: Sized {
    /// The GUID (FMI 2.0) or instantiation token (FMI 3.0) of modelDescription.xml.
    const GUID: &'static str;
    /// `modelIdentifier`: the name of the shared library.
    const MODEL_IDENTIFIER: &'static str;
    /// The first eight bytes of a serialized FMU state, so that another model's bytes are told apart at once.
    const STATE_MAGIC: [u8; 8];
    /// The version of the model's part of the serialized state; bump it when [`Model::save`] changes.
    const STATE_VERSION: u64;
    /// The DefaultExperiment's start time and tolerance.
    const DEFAULT_START_TIME: f64;
    /// See [`Model::DEFAULT_START_TIME`].
    const DEFAULT_TOLERANCE: f64;
    /// Tolerances outside this range are clamped, with a warning.
    const TOLERANCE_RANGE: (f64, f64);
    /// Whether the FMU offers Model Exchange as well as Co-Simulation.
    const MODEL_EXCHANGE: bool = true;
    /// Number of continuous states (Model Exchange).
    const STATES: usize;
    /// Number of event indicators (Model Exchange).
    const EVENT_INDICATORS: usize;
    /// The largest value reference of modelDescription.xml. The FMI 3.0 description adds `time` at the next one
    /// and the event indicators after it (so that ModelStructure can name them).
    const LAST_VALUE_REFERENCE: u32;

    /// The model as instantiated: every variable at its start value.
    fn new() -> Self;

    /// The refusal of a value reference that is not a variable of `type_name` ("Real", "Boolean", ...), saying
    /// what it is instead.
    fn unknown_reference(vr: u32, type_name: &str) -> Problem;

    /// The value of a Real variable; `state` is the instance's state (values can depend on the mode).
    fn get_real(&self, vr: u32, state: ModelState) -> Result<f64, Problem>;
    /// The values of several Real variables, in one pass (a master's hot path: override it where the model
    /// can share work between the values). On an unknown reference the call fails and the values are unspecified.
    fn get_reals(&self, vrs: &[u32], values: &mut [f64], state: ModelState) -> Result<(), Problem> {
        for (value, &vr) in values.iter_mut().zip(vrs) {
            *value = self.get_real(vr, state)?;
        }
        Ok(())
    }
    /// The value of an Integer variable.
    fn get_integer(&self, vr: u32, state: ModelState) -> Result<i32, Problem>;
    /// Whether `value` may be set for `vr` in `state`; changes nothing. The runtime checks every value of a call
    /// before it sets any, so that a refused call changes nothing.
    fn check_real(&self, vr: u32, value: f64, state: ModelState) -> Result<(), Problem>;
    /// Sets a value [`Model::check_real`] accepted.
    fn set_real(&mut self, vr: u32, value: f64);
    /// Whether `value` may be set for the Integer `vr` in `state`.
    fn check_integer(&self, vr: u32, value: i32, state: ModelState) -> Result<(), Problem>;
    /// Sets a value [`Model::check_integer`] accepted.
    fn set_integer(&mut self, vr: u32, value: i32);

    /// The highest order of input derivatives the model takes (`canInterpolateInputs`: at least 1).
    const MAX_INPUT_DERIVATIVE_ORDER: i32 = 0;
    /// `maxOutputDerivativeOrder`.
    const MAX_OUTPUT_DERIVATIVE_ORDER: i32 = 0;

    /// Whether `value` may be the first time derivative of the input `vr` (Co-Simulation).
    fn check_input_derivative(&self, vr: u32, _value: f64) -> Result<(), Problem> {
        Err(Problem::error(format!(
            "value reference {vr}: the model takes no input derivatives"
        )))
    }
    /// Sets the first derivative of an input, which holds for the next communication step: within it the input
    /// follows u + u'·(t − tc).
    fn set_input_derivative(&mut self, _vr: u32, _value: f64) {}
    /// The first time derivative of the output `vr` at the communication point.
    fn output_derivative(&self, vr: u32) -> Result<f64, Problem> {
        Err(Problem::error(format!(
            "value reference {vr}: the model provides no output derivatives"
        )))
    }

    /// Leaves Initialization Mode: validates the values set as a whole and starts the model for `kind`. On an
    /// error the model stays as it was, so the master can correct the values.
    fn initialize(&mut self, kind: FmuKind, experiment: &Experiment) -> Result<(), Problem>;

    /// Co-Simulation: integrates to `target`, logging events through `log`. A step the model cannot complete
    /// returns a Discard problem and leaves the last valid state; the runtime then enters stepFailed.
    fn do_step<L: Log>(&mut self, target: f64, log: &L) -> Result<(), Problem>;
    /// Co-Simulation with early return (FMI 3.0): integrates towards `target` as [`Model::do_step`] does, asking
    /// `stop` at each switching event inside the step whether to return at its time. The default is a model
    /// without events.
    fn do_step_until<L: Log>(
        &mut self,
        target: f64,
        log: &L,
        _stop: &mut dyn FnMut(f64) -> bool,
    ) -> Result<StepEnd, Problem> {
        self.do_step(target, log).map(|()| StepEnd::Reached)
    }
    /// Co-Simulation, FMI 3.0 Event Mode after a step returned at an event: the discrete states take their values
    /// after it. Returns whether any changed.
    fn complete_event(&mut self) -> bool {
        false
    }
    /// The model's time: in Co-Simulation the communication time (after a discarded step: the last valid time),
    /// in Model Exchange the time the importer set last.
    fn time(&self) -> f64;

    /// Model Exchange: the importer sets the time.
    fn set_time(&mut self, time: f64) -> Result<(), Problem>;
    /// Model Exchange: the continuous state (in Initialization Mode: the initial one).
    fn continuous_states(&self, state: ModelState, x: &mut [f64]) -> Result<(), Problem>;
    /// Model Exchange: the importer sets the continuous state.
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), Problem>;
    /// Model Exchange: the state derivatives.
    fn derivatives(&mut self, state: ModelState, dx: &mut [f64]) -> Result<(), Problem>;
    /// The event indicators: called by Model Exchange's `GetEventIndicators`, and in both interfaces by FMI 3.0,
    /// which declares them as local variables that an importer may read wherever it reads variables.
    fn event_indicators(&self, state: ModelState, z: &mut [f64]) -> Result<(), Problem>;
    /// Model Exchange: the nominal values of the continuous states.
    fn nominals(&self, nominals: &mut [f64]);
    /// Model Exchange, at an event: updates the discrete states; returns whether the simulation must end.
    fn update_discrete_states<L: Log>(&mut self, log: &L) -> Result<bool, Problem>;
    /// Model Exchange, after an accepted integrator step: returns whether the simulation must end.
    fn completed_integrator_step<L: Log>(&mut self, log: &L) -> Result<bool, Problem>;

    /// The directional derivative Σ ∂unknown/∂known · seed, for each unknown.
    fn directional_derivative(
        &self,
        state: ModelState,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), Problem>;

    /// Appends everything of the model to `out`, so that [`Model::load`] restores it exactly.
    fn save(&self, out: &mut Vec<u8>);
    /// The model [`Model::save`] wrote, checked for consistency with the instance's interface and state.
    fn load(bytes: &[u8], kind: FmuKind, state: ModelState) -> Result<Self, String>;

    /// The model's work so far, as logged under logStatistics.
    fn statistics(&self) -> String;
}

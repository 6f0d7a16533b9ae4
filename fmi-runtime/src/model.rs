//! What the runtime asks of a model: the model side of an FMU, as three traits by interface — [`Model`] (what
//! every FMU has), [`CoSimulation`] and [`ModelExchange`] — and [`Fmu`], all three together, which the exports
//! take. Nothing in them is a standard's own (no C types, no fmi2 or fmi3 names), so the FMI 2.0 and FMI 3.0
//! front ends sit over the same implementation. The runtime calls them only after the state machine has allowed
//! the call, with its arguments checked (lengths, NULL pointers), and is generic over them: every call is
//! monomorphised, with no dynamic dispatch on the step path.

use crate::description::Description;
use crate::logger::Category;
use crate::persist::Persist;
use crate::problem::Problem;
use crate::state_machine::{FmuKind, ModelState};

/// Where log messages go: the importer's logger, filtered by category.
pub trait Log {
    /// Whether a message of `category` would be delivered (so that callers can skip formatting it).
    fn enabled(&self, category: Category) -> bool;
    /// Delivers `message` under `category`.
    fn log(&self, category: Category, message: &str);
}

/// A [`Log`] that logs nothing, for calling a model outside an instance (its tests, a master of its own).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoLog;

impl Log for NoLog {
    fn enabled(&self, _category: Category) -> bool {
        false
    }
    fn log(&self, _category: Category, _message: &str) {}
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

/// What every FMU's model has, whatever the interface: its description, its variables, initialization, its
/// FMU state and its directional derivatives. Its FMU state is its [`Persist`] encoding (a struct's, written by
/// [`persist_fields!`](crate::persist_fields) from the list of its fields), checked on the way back in by
/// [`Model::check_restored`].
pub trait Model: Sized + Persist {
    /// The facts of modelDescription.xml and the declaration: the generated `variables::DESCRIPTION`.
    const DESCRIPTION: Description;
    /// The first eight bytes of a serialized FMU state, so that another model's bytes are told apart at once.
    const STATE_MAGIC: [u8; 8];
    /// The version of the model's part of the serialized state; bump it when [`Model::save_state`] changes.
    const STATE_VERSION: u64;
    /// Tolerances outside this range are clamped, with a warning.
    const TOLERANCE_RANGE: (f64, f64);

    /// The model as instantiated: every variable at its start value.
    fn new() -> Self;

    /// The refusal of a value reference that is not a variable of `type_name` ("Real", "Boolean", ...), saying
    /// what it is instead (from the description's variables).
    fn unknown_reference(vr: u32, type_name: &str) -> Problem {
        crate::values::unknown_reference(&Self::DESCRIPTION, vr, type_name)
    }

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
    /// The value of an Integer variable (a model without Integer variables keeps the default refusal).
    fn get_integer(&self, vr: u32, _state: ModelState) -> Result<i32, Problem> {
        Err(Self::unknown_reference(vr, "Integer"))
    }
    /// Whether `value` may be set for `vr` in `state` by the model's own rules (a mass > 0); changes nothing.
    /// The runtime has checked before that `vr` is a Real variable that may be set in `state` and that `value`
    /// is finite ([`values::check_settable`](crate::values::check_settable)), and checks every value of a call
    /// before it sets any, so that a refused call changes nothing.
    fn check_real(&self, _vr: u32, _value: f64, _state: ModelState) -> Result<(), Problem> {
        Ok(())
    }
    /// Sets a value [`Model::check_real`] accepted.
    fn set_real(&mut self, vr: u32, value: f64);
    /// Whether `value` may be set for the Integer `vr` in `state` by the model's own rules; the runtime has
    /// checked its settability as for [`Model::check_real`].
    fn check_integer(&self, _vr: u32, _value: i32, _state: ModelState) -> Result<(), Problem> {
        Ok(())
    }
    /// Sets a value [`Model::check_integer`] accepted (a model without settable Integers keeps the default).
    fn set_integer(&mut self, _vr: u32, _value: i32) {}

    /// Leaves Initialization Mode: validates the values set as a whole and starts the model for `kind`. On an
    /// error the model stays as it was, so the master can correct the values.
    fn initialize(&mut self, kind: FmuKind, experiment: &Experiment) -> Result<(), Problem>;

    /// The model's time: in Co-Simulation the communication time (after a discarded step: the last valid time),
    /// in Model Exchange the time the importer set last.
    fn time(&self) -> f64;

    /// The event indicators (as many as [`Description::event_indicators`]): called by Model Exchange's
    /// `GetEventIndicators`, and in both interfaces by FMI 3.0, which declares them as local variables that an
    /// importer may read wherever it reads variables. A model without events has none to write.
    fn event_indicators(&self, _state: ModelState, _z: &mut [f64]) -> Result<(), Problem> {
        Ok(())
    }

    /// Whether a model without continuous states takes, in Initialization Mode, the variables with
    /// initial="exact" (its parameters) as knowns of [`Model::directional_derivative`]. Without, the runtime
    /// refuses them and the knowns are the inputs. A model with states checks its references itself.
    const PARAMETER_PARTIALS: bool = false;

    /// The directional derivative Σ ∂unknown/∂known · seed, for each unknown. The runtime has checked the
    /// references ([`values::check_directional`](crate::values::check_directional)): of a model without
    /// continuous states every unknown is an output or a calculated parameter and every known an input (or, with
    /// [`Model::PARAMETER_PARTIALS`], initializing, an initial="exact" variable).
    fn directional_derivative(
        &self,
        state: ModelState,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), Problem>;

    /// Appends everything of the model to `out`, so that [`Model::load_state`] restores it exactly.
    fn save_state(&self, out: &mut Vec<u8>) {
        crate::persist::save_into(self, out);
    }
    /// The model [`Model::save_state`] wrote, checked by [`Model::check_restored`].
    fn load_state(bytes: &[u8], kind: FmuKind, state: ModelState) -> Result<Self, String> {
        let model: Self = crate::persist::load_all(bytes).map_err(|e| e.to_string())?;
        model
            .check_restored(kind, state)
            .map_err(|what| format!("no instance can be in this state: {what}"))?;
        Ok(model)
    }
    /// Whether a model read back from FMU-state bytes is one an instance of `kind` in `state` could hold: every
    /// value one `fmi2SetReal` would accept, the model of the interface present exactly after initialization. The
    /// envelope's checksum catches damage; this catches bytes forged with a matching checksum, and says what is
    /// wrong.
    fn check_restored(&self, kind: FmuKind, state: ModelState) -> Result<(), String>;

    /// The model's work so far, as logged under logStatistics.
    fn statistics(&self) -> String;
}

/// Co-Simulation, which every FMU of the runtime offers: stepping, and the input and output derivatives of
/// [`Description::max_input_derivative_order`] and [`Description::max_output_derivative_order`].
pub trait CoSimulation: Model {
    /// Integrates towards `target`, logging events through `log` and asking `stop` at each switching event
    /// inside the step whether to return at its time (FMI 3.0's early return; FMI 2.0 never stops). A step the
    /// model cannot complete returns a Discard problem and leaves the last valid state; the runtime then enters
    /// stepFailed.
    fn do_step<L: Log, S: FnMut(f64) -> bool>(
        &mut self,
        target: f64,
        log: &L,
        stop: S,
    ) -> Result<StepEnd, Problem>;
    /// FMI 3.0 Event Mode after a step returned at an event: the discrete states take their values after it.
    /// Returns whether any changed. A model without events has nothing to complete.
    fn complete_event(&mut self) -> bool {
        false
    }

    /// Whether `value` may be the first time derivative of the input `vr` by the model's own rules; the runtime
    /// has checked that `vr` is a Real input and `value` finite
    /// ([`values::check_input_derivative`](crate::values::check_input_derivative)).
    fn check_input_derivative(&self, _vr: u32, _value: f64) -> Result<(), Problem> {
        Ok(())
    }
    /// Sets the first derivative of an input, which holds for the next communication step: within it the input
    /// follows u + u'·(t − tc).
    fn set_input_derivative(&mut self, _vr: u32, _value: f64) {}
    /// The first time derivative of the output `vr` at the communication point; the runtime has checked that `vr`
    /// is a Real output.
    fn output_derivative(&self, vr: u32) -> Result<f64, Problem> {
        Err(Problem::error(format!(
            "value reference {vr}: the model provides no output derivatives"
        )))
    }
}

/// Model Exchange. A Co-Simulation-only FMU ([`Description::model_exchange`] false) implements it with no items:
/// the runtime refuses to instantiate it for Model Exchange, so these defaults are never reached from an importer.
pub trait ModelExchange: Model {
    /// The importer sets the time.
    fn set_time(&mut self, _time: f64) -> Result<(), Problem> {
        Err(no_model_exchange())
    }
    /// The continuous state (in Initialization Mode: the initial one).
    fn continuous_states(&self, _state: ModelState, _x: &mut [f64]) -> Result<(), Problem> {
        Err(no_model_exchange())
    }
    /// The importer sets the continuous state.
    fn set_continuous_states(&mut self, _x: &[f64]) -> Result<(), Problem> {
        Err(no_model_exchange())
    }
    /// The state derivatives.
    fn derivatives(&mut self, _state: ModelState, _dx: &mut [f64]) -> Result<(), Problem> {
        Err(no_model_exchange())
    }
    /// The nominal values of the continuous states.
    fn nominals(&self, _nominals: &mut [f64]) {}
    /// At an event: updates the discrete states; returns whether the simulation must end.
    fn update_discrete_states<L: Log>(&mut self, _log: &L) -> Result<bool, Problem> {
        Err(no_model_exchange())
    }
    /// After an accepted integrator step: returns whether the simulation must end.
    fn completed_integrator_step<L: Log>(&mut self, _log: &L) -> Result<bool, Problem> {
        Err(no_model_exchange())
    }
}

fn no_model_exchange() -> Problem {
    Problem::error("this FMU offers Co-Simulation only")
}

/// A model the exports serve: both interfaces' traits and `Clone` (for FMU states).
pub trait Fmu: CoSimulation + ModelExchange + Clone {}

impl<M: CoSimulation + ModelExchange + Clone> Fmu for M {}

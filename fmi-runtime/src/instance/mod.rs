//! One FMU instance in safe Rust, for any [`Model`]: the state machines of Co-Simulation and Model Exchange, the
//! experiment, all-or-nothing setters, the checks every step needs, status queries and FMU states. The C entry
//! points in [`crate::fmi2`] convert pointers to slices and call these methods; every method answers with a
//! `Result` whose error carries the status and the message to log.
//!
//! Here: the instance, its lifecycle (instantiation to reset) and its status queries. Beside it:
//! [`values`](self::values) (getters, all-or-nothing setters, input and output derivatives, directional
//! derivatives), `co_simulation` (the step and FMI 3.0's events in it), `model_exchange` (time, states,
//! derivatives, indicators, event iteration), `fmu_state` (saving and restoring; the bytes are
//! [`crate::saved`]'s).

use std::path::PathBuf;

use crate::logger::{Category, Logger};
use crate::model::{Experiment, Log, Model};
use crate::problem::Problem;
use crate::state_machine::{list_states, Call, FmuKind, ModelState, StateSet};

mod co_simulation;
mod fmu_state;
mod model_exchange;
mod values;

pub use crate::saved::{EventOptions, Saved, Standard};
/// A communication point within this relative distance (of max(|t|, 1 s)) of the FMU's own time is accepted as
/// that time: masters that accumulate `t += h` drift by a few ulps per step (OMSimulator, for one).
pub const TIME_TOLERANCE: f64 = 1e-9;

/// The kinds of `fmi2StatusKind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    /// fmi2DoStepStatus.
    DoStepStatus,
    /// fmi2PendingStatus.
    PendingStatus,
    /// fmi2LastSuccessfulTime.
    LastSuccessfulTime,
    /// fmi2Terminated.
    Terminated,
}

impl Log for Logger {
    fn enabled(&self, category: Category) -> bool {
        Logger::enabled(self, category)
    }
    fn log(&self, category: Category, message: &str) {
        Logger::log(self, category, message);
    }
}

/// The words of the standard an instance serves, for its messages. Each front end passes its own at
/// instantiation ([`crate::fmi2::DIALECT`], [`crate::fmi3::DIALECT`]), so the shared instance names the
/// importer's functions without branching on the standard.
#[derive(Debug)]
pub struct Dialect {
    /// The standard: what an FMU state records, and what decides the states an instance can reach.
    pub standard: Standard,
    /// The step function.
    pub do_step: &'static str,
    /// The reset function.
    pub reset: &'static str,
    /// The function that sets the stop time.
    pub stop_time_from: &'static str,
    /// Where the importer reads the last successful time of a discarded step.
    pub last_successful_time: &'static str,
    /// Where the importer reads that the simulation must end.
    pub terminated: &'static str,
    /// A state of the state machine, as the standard names it.
    pub state_name: fn(ModelState) -> String,
    /// What precedes the current state's name in a refusal ("state " in FMI 2.0's lower-case names).
    pub state_prefix: &'static str,
    /// The instantiate argument that carries the GUID or instantiation token.
    pub token: &'static str,
    /// The refusal of a Model Exchange instance of a Co-Simulation-only FMU.
    pub model_exchange_refused: &'static str,
}

/// One instance of an FMU with model `M`.
#[derive(Debug)]
pub struct Instance<M> {
    dialect: &'static Dialect,
    logger: Logger,
    kind: FmuKind,
    state: ModelState,
    experiment: Experiment,
    model: M,
    resource_dir: Option<PathBuf>,
}

fn default_experiment<M: Model>() -> Experiment {
    Experiment {
        start: M::DESCRIPTION.default_start_time,
        stop: None,
        tolerance: M::DESCRIPTION.default_tolerance,
    }
}

/// `fmi2GetStatus`, `fmi2GetIntegerStatus`, `fmi2GetStringStatus` and the kinds the other two do not answer:
/// no step ever runs asynchronously, so there is nothing to report (FMI 2.0 §4.2.3: fmi2Discard).
pub fn status_not_provided(kind: StatusKind, type_name: &str) -> Problem {
    Problem::discard(format!(
        "status kind {kind:?} is not provided as {type_name} (steps always complete synchronously; \
         fmi2LastSuccessfulTime and fmi2Terminated are)"
    ))
}

impl<M: Model> Instance<M> {
    /// A freshly instantiated FMU with the start values of modelDescription.xml, behind the C functions whose
    /// names `dialect` gives.
    pub fn new(
        dialect: &'static Dialect,
        logger: Logger,
        kind: FmuKind,
        resource_dir: Option<PathBuf>,
    ) -> Instance<M> {
        Instance {
            dialect,
            logger,
            kind,
            state: ModelState::Instantiated,
            experiment: default_experiment::<M>(),
            model: M::new(),
            resource_dir,
        }
    }

    /// The one instantiate of both standards, after the front end decoded its arguments: refuses an empty name,
    /// an interface `kind` the front end could not decode or the FMU does not offer, and a token of another
    /// build; then asks the front end for the resource directory (which may log through the logger).
    pub fn create(
        dialect: &'static Dialect,
        logger: Logger,
        name: Option<String>,
        kind: Result<FmuKind, String>,
        token: Option<String>,
        resource_dir: impl FnOnce(&Logger) -> Option<PathBuf>,
    ) -> Result<Instance<M>, (Logger, String)> {
        if name.as_deref().is_none_or(str::is_empty) {
            return Err((logger, "instanceName is NULL or empty".to_owned()));
        }
        let kind = match kind {
            Ok(FmuKind::ModelExchange) if !M::DESCRIPTION.model_exchange => {
                return Err((logger, dialect.model_exchange_refused.to_owned()))
            }
            Ok(kind) => kind,
            Err(why) => return Err((logger, why)),
        };
        let guid = M::DESCRIPTION.guid;
        if token.as_deref() != Some(guid) {
            return Err((
                logger,
                format!(
                    "{} = {:?} does not match this binary's {guid}: the modelDescription.xml belongs to another \
                     build",
                    dialect.token,
                    token.unwrap_or_default(),
                ),
            ));
        }
        let dir = resource_dir(&logger);
        Ok(Instance::new(dialect, logger, kind, dir))
    }

    /// The logger, for messages the entry points write themselves.
    pub fn logger(&self) -> &Logger {
        &self.logger
    }

    /// The interface the instance was created for.
    pub fn kind(&self) -> FmuKind {
        self.kind
    }

    /// The state of the state machine.
    pub fn state(&self) -> ModelState {
        self.state
    }

    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The directory of the unpacked `resources/` folder, if the importer gave a usable URI.
    pub fn resource_dir(&self) -> Option<&PathBuf> {
        self.resource_dir.as_ref()
    }

    /// Refuses a call that is illegal in the current state; the state is left as it is, so the master can go on
    /// with a legal call (nothing is lost to a misordered call).
    #[inline]
    pub fn check(&self, call: Call) -> Result<(), Problem> {
        if call.allowed_in(self.kind, self.state) {
            return Ok(());
        }
        Err(self.not_allowed(call.allowed_states(self.kind)))
    }

    /// The refusal of a call that is legal only in `allowed`, naming the current state and those, in the terms of
    /// the instance's standard.
    pub fn not_allowed(&self, allowed: StateSet) -> Problem {
        let interface = match self.kind {
            FmuKind::CoSimulation => "Co-Simulation",
            FmuKind::ModelExchange => "Model Exchange",
        };
        let name = self.dialect.state_name;
        let (state, allowed) = (
            format!("{}{}", self.dialect.state_prefix, name(self.state)),
            list_states(allowed, name),
        );
        Problem::error(format!(
            "not allowed in {state} of a {interface} instance; it is allowed in {allowed}"
        ))
    }

    /// Logs `message()` under logAll when that category is on (the closure keeps formatting off the hot path).
    #[inline]
    pub fn trace(&self, message: impl FnOnce() -> String) {
        if self.logger.enabled(Category::All) {
            self.logger.log(Category::All, &message());
        }
    }

    /// A caught panic in the function `name`: the instance may be half-updated, so only the standard's reset and
    /// reads remain.
    pub fn poison(&mut self, name: &str, panic_message: &str) -> Problem {
        self.state = ModelState::Error;
        self.trace(|| format!("{name} panicked"));
        Problem::error(format!(
            "internal error (panic: {panic_message}); the instance is in the error state, call {}",
            self.dialect.reset
        ))
    }

    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(
        &mut self,
        logging_on: bool,
        categories: &[&str],
    ) -> Result<(), Problem> {
        self.logger
            .set_debug_logging(logging_on, categories)
            .map_err(Problem::error)
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), Problem> {
        if !start.is_finite() {
            return Err(Problem::error(format!(
                "startTime = {start} refused: it must be finite"
            )));
        }
        if let Some(stop) = stop {
            if !stop.is_finite() || stop < start {
                return Err(Problem::error(format!(
                    "stopTime = {stop} refused: it must be finite and not before startTime = {start}"
                )));
            }
        }
        let requested = tolerance.unwrap_or(M::DESCRIPTION.default_tolerance);
        if !(requested.is_finite() && requested > 0.0) {
            return Err(Problem::error(format!(
                "tolerance = {requested} refused: it must be finite and > 0"
            )));
        }
        let (lo, hi) = M::TOLERANCE_RANGE;
        let used = requested.clamp(lo, hi);
        self.experiment = Experiment {
            start,
            stop,
            tolerance: used,
        };
        if used != requested {
            return Err(Problem::warning(format!(
                "tolerance = {requested:e} is outside [{lo:e}, {hi:e}]; using {used:e}"
            )));
        }
        Ok(())
    }

    /// The experiment in force.
    pub fn experiment(&self) -> &Experiment {
        &self.experiment
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<(), Problem> {
        self.state = ModelState::InitializationMode;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: the model validates its values as a whole and starts. On a refusal the
    /// instance stays in Initialization Mode, so the master can correct the values.
    pub fn exit_initialization_mode(&mut self) -> Result<(), Problem> {
        self.model.initialize(self.kind, &self.experiment)?;
        self.state = match self.kind {
            FmuKind::CoSimulation => ModelState::StepComplete,
            FmuKind::ModelExchange => ModelState::EventMode,
        };
        Ok(())
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), Problem> {
        self.state = ModelState::Terminated;
        if self.logger.enabled(Category::Statistics) {
            self.logger
                .log(Category::Statistics, &self.model.statistics());
        }
        Ok(())
    }

    /// `fmi2Reset`: back to the state after `fmi2Instantiate`, with every variable at its start value. The
    /// logging settings are kept: they are the importer's, not the model's.
    pub fn reset(&mut self) -> Result<(), Problem> {
        self.model = M::new();
        self.experiment = default_experiment::<M>();
        self.state = ModelState::Instantiated;
        Ok(())
    }

    /// `fmi2GetRealStatus`.
    pub fn real_status(&self, kind: StatusKind) -> Result<f64, Problem> {
        match kind {
            // Where the last step ended, or the last valid point of a discarded one.
            StatusKind::LastSuccessfulTime => Ok(self.model.time()),
            other => Err(status_not_provided(other, "Real")),
        }
    }

    /// `fmi2GetBooleanStatus`.
    pub fn boolean_status(&self, kind: StatusKind) -> Result<bool, Problem> {
        match kind {
            // Only a discarded step (stepFailed) or fmi2Terminate ends the simulation for good.
            StatusKind::Terminated => Ok(matches!(
                self.state,
                ModelState::StepFailed | ModelState::Terminated
            )),
            other => Err(status_not_provided(other, "Boolean")),
        }
    }
}

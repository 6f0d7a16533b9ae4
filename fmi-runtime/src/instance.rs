//! One FMU instance in safe Rust, for any [`Model`]: the state machines of Co-Simulation and Model Exchange, the
//! experiment, all-or-nothing setters, the checks every step needs, status queries and FMU states. The C entry
//! points in [`crate::fmi2`] convert pointers to slices and call these methods; every method answers with a
//! `Result` whose error carries the status and the message to log.

use std::path::PathBuf;

use crate::description::ValueType;
use crate::envelope;
use crate::logger::{Category, Logger};
use crate::model::{CoSimulation, Experiment, Log, Model, ModelExchange, StepEnd};
use crate::problem::Problem;
use crate::state_machine::{list_states, Call, FmuKind, ModelState, StateSet};
use crate::values;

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

/// What an FMU state holds: everything of an instance but the importer's logger and resource directory, and
/// what decides which states that instance could reach (its standard and Co-Simulation options).
#[derive(Clone, Debug)]
pub struct Saved<M> {
    kind: FmuKind,
    standard: Standard,
    options: EventOptions,
    state: ModelState,
    experiment: Experiment,
    model: M,
}

impl<M> Saved<M> {
    /// The interface of the instance it was taken from.
    pub fn kind(&self) -> FmuKind {
        self.kind
    }
}

/// The options of `fmi3InstantiateCoSimulation` that change which states a Co-Simulation instance reaches. FMI
/// 2.0 and Model Exchange instances have neither (both false).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EventOptions {
    /// `eventModeUsed`: the instance has an Event Mode, and a step may end with an event for it to handle.
    pub event_mode_used: bool,
    /// `earlyReturnAllowed`: a step may end before its end.
    pub early_return_allowed: bool,
}

impl EventOptions {
    fn code(self) -> u8 {
        u8::from(self.event_mode_used) | (u8::from(self.early_return_allowed) << 1)
    }

    fn from_code(code: u8) -> EventOptions {
        EventOptions {
            event_mode_used: code & 1 != 0,
            early_return_allowed: code & 2 != 0,
        }
    }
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

    /// `fmi2GetReal`. One pass: on an unknown reference the call fails and the values are unspecified.
    #[inline]
    pub fn get_real(&self, vrs: &[u32], values: &mut [f64]) -> Result<(), Problem> {
        self.model.get_reals(vrs, values, self.state)
    }

    /// `fmi2GetInteger`.
    pub fn get_integer(&self, vrs: &[u32], values: &mut [i32]) -> Result<(), Problem> {
        for (value, &vr) in values.iter_mut().zip(vrs) {
            *value = self.model.get_integer(vr, self.state)?;
        }
        Ok(())
    }

    /// `fmi2SetReal`: all or nothing. Every value is checked before any is applied, so a refused call leaves the
    /// instance exactly as it was.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Problem> {
        for (&vr, &value) in vrs.iter().zip(values) {
            values::check_settable(
                &M::DESCRIPTION,
                vr,
                ValueType::Real,
                &value,
                value.is_finite(),
                self.state,
            )?;
            self.model.check_real(vr, value, self.state)?;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.model.set_real(vr, value);
        }
        Ok(())
    }

    /// `fmi2SetInteger`: all or nothing.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Problem> {
        for (&vr, &value) in vrs.iter().zip(values) {
            values::check_settable(
                &M::DESCRIPTION,
                vr,
                ValueType::Integer,
                &value,
                true,
                self.state,
            )?;
            self.model.check_integer(vr, value, self.state)?;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.model.set_integer(vr, value);
        }
        Ok(())
    }

    /// `fmi2SetRealInputDerivatives`: all or nothing, orders up to [`Description::max_input_derivative_order`](crate::Description::max_input_derivative_order).
    pub fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<(), Problem>
    where
        M: CoSimulation,
    {
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            if !(1..=M::DESCRIPTION.max_input_derivative_order).contains(&order) {
                return Err(Problem::error(format!(
                    "order = {order} for value reference {vr} refused: input derivatives of order 1 to {} are \
                     supported",
                    M::DESCRIPTION.max_input_derivative_order
                )));
            }
            values::check_input_derivative(&M::DESCRIPTION, vr, value)?;
            self.model.check_input_derivative(vr, value)?;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.model.set_input_derivative(vr, value);
        }
        Ok(())
    }

    /// `fmi2GetRealOutputDerivatives`, orders up to [`Description::max_output_derivative_order`](crate::Description::max_output_derivative_order).
    pub fn get_output_derivatives(
        &self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Result<(), Problem>
    where
        M: CoSimulation,
    {
        for ((value, &vr), &order) in values.iter_mut().zip(vrs).zip(orders) {
            if !(1..=M::DESCRIPTION.max_output_derivative_order).contains(&order) {
                return Err(Problem::error(format!(
                    "order = {order} for value reference {vr} refused: output derivatives of order 1 to {} are \
                     provided",
                    M::DESCRIPTION.max_output_derivative_order
                )));
            }
            values::check_output(&M::DESCRIPTION, vr)?;
            *value = self.model.output_derivative(vr)?;
        }
        Ok(())
    }

    /// `fmi2GetBoolean`, `fmi2SetBoolean`, `fmi2GetString`, `fmi2SetString`: the runtime's models have no such
    /// variables.
    pub fn no_variables_of_type(&self, type_name: &str, vrs: &[u32]) -> Result<(), Problem> {
        match vrs.first() {
            Some(&vr) => Err(M::unknown_reference(vr, type_name)),
            None => Ok(()),
        }
    }

    /// `fmi2DoStep` and `fmi3DoStep`: checks the step against the FMU's time and the stop time, then lets the
    /// model integrate; `stop` decides at each event inside the step whether the step returns there (FMI 3.0's
    /// early return; FMI 2.0 passes a policy that never stops).
    #[inline]
    pub fn do_step<S: FnMut(f64) -> bool>(
        &mut self,
        tc: f64,
        h: f64,
        stop: S,
    ) -> Result<StepEnd, Problem>
    where
        M: CoSimulation,
    {
        let dialect = self.dialect;
        self.trace(|| {
            format!(
                "{}(currentCommunicationPoint = {tc}, communicationStepSize = {h})",
                dialect.do_step
            )
        });
        if !(h.is_finite() && h > 0.0) {
            return Err(Problem::error(format!(
                "communicationStepSize = {h} refused: it must be finite and > 0"
            )));
        }
        let now = self.model.time();
        if !tc.is_finite() || (tc - now).abs() > TIME_TOLERANCE * now.abs().max(1.0) {
            return Err(Problem::error(format!(
                "currentCommunicationPoint = {tc} refused: the FMU is at t = {now}; a step must start where the \
                 last one ended"
            )));
        }
        let target = tc + h;
        if let Some(stop) = self.experiment.stop {
            if target > stop + TIME_TOLERANCE * stop.abs().max(1.0) {
                return Err(Problem::error(format!(
                    "step to t = {target} refused: it goes past stopTime = {stop} of {}",
                    dialect.stop_time_from
                )));
            }
        }
        // A communication point a few ulps ahead of the FMU's time can make tc + h fall behind it.
        self.model
            .do_step(target.max(now), &self.logger, stop)
            .map_err(|problem| {
                self.state = ModelState::StepFailed;
                Problem {
                    message: format!(
                        "step from t = {tc} to {target} discarded: {}. The outputs hold the last valid state, at \
                         t = {} ({}); {} is true",
                        problem.message,
                        self.model.time(),
                        dialect.last_successful_time,
                        dialect.terminated,
                    ),
                    ..problem
                }
            })
    }

    /// `fmi2EnterEventMode` (and FMI 3.0's, also in Co-Simulation).
    pub fn enter_event_mode(&mut self) -> Result<(), Problem> {
        self.state = ModelState::EventMode;
        Ok(())
    }

    /// FMI 3.0's `fmi3EnterStepMode` (Co-Simulation): the discrete states of an event the last step returned at
    /// take their values after it. Returns whether any changed.
    pub fn complete_event(&mut self) -> bool
    where
        M: CoSimulation,
    {
        self.model.complete_event()
    }

    /// FMI 3.0's `fmi3EnterStepMode` (Co-Simulation).
    pub fn enter_step_mode(&mut self) {
        self.state = ModelState::StepComplete;
    }

    /// `fmi2NewDiscreteStates`: returns whether the simulation must end.
    pub fn new_discrete_states(&mut self) -> Result<bool, Problem>
    where
        M: ModelExchange,
    {
        self.model.update_discrete_states(&self.logger)
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), Problem> {
        self.state = ModelState::ContinuousTimeMode;
        Ok(())
    }

    /// `fmi2CompletedIntegratorStep`: no step event is ever needed; returns terminateSimulation.
    pub fn completed_integrator_step(&mut self) -> Result<bool, Problem>
    where
        M: ModelExchange,
    {
        self.model.completed_integrator_step(&self.logger)
    }

    /// `fmi2SetTime`.
    pub fn set_time(&mut self, time: f64) -> Result<(), Problem>
    where
        M: ModelExchange,
    {
        if !time.is_finite() {
            return Err(Problem::error(format!(
                "time = {time} refused: it must be finite"
            )));
        }
        self.model.set_time(time)
    }

    fn check_length(what: &str, n: usize, want: usize) -> Result<(), Problem> {
        if n == want {
            Ok(())
        } else {
            Err(Problem::error(format!(
                "{what} = {n} refused: the model has {want}"
            )))
        }
    }

    /// `fmi2SetContinuousStates`.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), Problem>
    where
        M: ModelExchange,
    {
        Self::check_length("nx", x.len(), M::DESCRIPTION.states)?;
        self.model.set_continuous_states(x)
    }

    /// `fmi2GetContinuousStates`.
    pub fn get_continuous_states(&self, x: &mut [f64]) -> Result<(), Problem>
    where
        M: ModelExchange,
    {
        Self::check_length("nx", x.len(), M::DESCRIPTION.states)?;
        self.model.continuous_states(self.state, x)
    }

    /// `fmi2GetDerivatives`.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), Problem>
    where
        M: ModelExchange,
    {
        Self::check_length("nx", dx.len(), M::DESCRIPTION.states)?;
        self.model.derivatives(self.state, dx)
    }

    /// `fmi2GetEventIndicators`.
    pub fn get_event_indicators(&self, z: &mut [f64]) -> Result<(), Problem> {
        Self::check_length("ni", z.len(), M::DESCRIPTION.event_indicators)?;
        self.model.event_indicators(self.state, z)
    }

    /// `fmi2GetNominalsOfContinuousStates`.
    pub fn get_nominals(&self, nominals: &mut [f64]) -> Result<(), Problem>
    where
        M: ModelExchange,
    {
        Self::check_length("nx", nominals.len(), M::DESCRIPTION.states)?;
        self.model.nominals(nominals);
        Ok(())
    }

    /// `fmi2GetDirectionalDerivative`.
    pub fn directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), Problem> {
        crate::values::check_directional(
            &M::DESCRIPTION,
            self.state,
            M::PARAMETER_PARTIALS,
            unknowns,
            knowns,
        )?;
        self.model
            .directional_derivative(self.state, unknowns, knowns, dv_known, dv_unknown)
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

impl<M: Model + Clone> Instance<M> {
    /// `fmi2GetFMUstate`: a copy of everything the model is.
    pub fn save_state(&self) -> Saved<M> {
        self.save_state_with(EventOptions::default())
    }

    /// [`Instance::save_state`] for an FMI 3.0 instance created with `options`.
    pub fn save_state_with(&self, options: EventOptions) -> Saved<M> {
        Saved {
            kind: self.kind,
            standard: self.dialect.standard,
            options,
            state: self.state,
            experiment: self.experiment,
            model: self.model.clone(),
        }
    }

    /// `fmi2SetFMUstate`: the instance becomes exactly what it was when `saved` was taken.
    pub fn restore_state(&mut self, saved: &Saved<M>) -> Result<(), Problem> {
        self.restore_state_with(saved, EventOptions::default())
    }

    /// [`Instance::restore_state`] into an FMI 3.0 instance created with `options`.
    pub fn restore_state_with(
        &mut self,
        saved: &Saved<M>,
        options: EventOptions,
    ) -> Result<(), Problem> {
        self.admits(saved, options)?;
        self.state = saved.state;
        self.experiment = saved.experiment;
        self.model = saved.model.clone();
        Ok(())
    }
}

impl<M> Instance<M> {
    /// Whether this instance, created with `options`, can be in the state `saved` was taken in: the same
    /// interface and standard, and Event Mode only where the instance has one. A state of an instance with
    /// `eventModeUsed` may be in Event Mode or hold an event a step returned at, which only Event Mode handles, so
    /// it is refused by an instance without; the reverse is fine, since such an instance's states are states of
    /// one with Event Mode too.
    pub fn admits(&self, saved: &Saved<M>, options: EventOptions) -> Result<(), Problem> {
        if saved.kind != self.kind {
            return Err(Problem::error(format!(
                "the FMU state was taken from a {:?} instance; this one is {:?}",
                saved.kind, self.kind
            )));
        }
        if saved.standard != self.dialect.standard {
            return Err(Problem::error(format!(
                "the FMU state was taken from an instance of {}; this one is an instance of {}",
                saved.standard, self.dialect.standard
            )));
        }
        if saved.options.event_mode_used && !options.event_mode_used {
            return Err(Problem::error(format!(
                "the FMU state was taken from an instance created with eventModeUsed = true (in state {}); this \
                 one was created with eventModeUsed = false and has no Event Mode to handle its events in",
                saved.state
            )));
        }
        Ok(())
    }
}

/// The standard whose state machine an FMU state was taken under.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standard {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0, whose Co-Simulation also has an Event Mode.
    Fmi3,
}

impl Standard {
    /// The number serialized FMU states store: the standard's major version.
    const fn code(self) -> u8 {
        match self {
            Standard::Fmi2 => 2,
            Standard::Fmi3 => 3,
        }
    }

    fn from_code(code: u8) -> Option<Standard> {
        [Standard::Fmi2, Standard::Fmi3]
            .into_iter()
            .find(|s| s.code() == code)
    }
}

impl std::fmt::Display for Standard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Standard::Fmi2 => "FMI 2.0",
            Standard::Fmi3 => "FMI 3.0",
        })
    }
}

/// A state the runtime's state machines enter for this interface, standard and options: stepCanceled and fatal
/// never, each interface only its own modes, Co-Simulation's Event Mode only in FMI 3.0 with `eventModeUsed`.
fn reachable(kind: FmuKind, state: ModelState, standard: Standard, options: EventOptions) -> bool {
    use ModelState as S;
    let cs = kind == FmuKind::CoSimulation;
    match state {
        S::Instantiated | S::InitializationMode | S::Terminated | S::Error => true,
        S::StepComplete | S::StepFailed => cs,
        S::EventMode => !cs || (standard == Standard::Fmi3 && options.event_mode_used),
        S::ContinuousTimeMode => !cs,
        S::StepCanceled | S::Fatal => false,
    }
}

impl<M: Model> Saved<M> {
    /// The serialized form: the runtime's envelope around the interface, the state, the experiment and the model.
    pub fn encode(&self) -> Vec<u8> {
        let mut body = vec![
            u8::from(self.kind == FmuKind::CoSimulation),
            self.state.code(),
            self.standard.code(),
            self.options.code(),
        ];
        body.extend_from_slice(&self.experiment.start.to_le_bytes());
        match self.experiment.stop {
            Some(stop) => {
                body.push(1);
                body.extend_from_slice(&stop.to_le_bytes());
            }
            None => body.push(0),
        }
        body.extend_from_slice(&self.experiment.tolerance.to_le_bytes());
        self.model.save_state(&mut body);
        envelope::seal::<M>(&body)
    }

    /// Reads bytes written by [`Saved::encode`], refusing anything else with a message that says what is wrong.
    pub fn decode(bytes: &[u8]) -> Result<Saved<M>, String> {
        let body = envelope::open::<M>(bytes)?;
        let malformed = |what: &str| format!("the FMU state's body is malformed: {what}");
        let mut r = envelope::Cursor::new(body);
        let mut field = |what: &str| r.u8(what).map_err(|e| malformed(&e));
        let impossible =
            |what: &str, v: u8| malformed(&format!("{what} has the impossible value {v}"));
        let kind = match field("the interface")? {
            1 => FmuKind::CoSimulation,
            0 => FmuKind::ModelExchange,
            v => return Err(impossible("the interface", v)),
        };
        let code = field("the state-machine state")?;
        let state = ModelState::from_code(code)
            .ok_or_else(|| impossible("the state-machine state", code))?;
        let code = field("the standard")?;
        let standard = Standard::from_code(code).ok_or_else(|| impossible("the standard", code))?;
        let code = field("the Co-Simulation options")?;
        // Only an FMI 3.0 Co-Simulation instance has options; two flags.
        let has_options = standard == Standard::Fmi3 && kind == FmuKind::CoSimulation;
        if code > 3 || (code != 0 && !has_options) {
            return Err(impossible("the Co-Simulation options", code));
        }
        let options = EventOptions::from_code(code);
        let inconsistent =
            |what: String| malformed(&format!("no instance can be in this state: {what}"));
        let not_finite = || inconsistent("the experiment's times are not finite".to_owned());
        let start = r.f64("the start time").map_err(|e| malformed(&e))?;
        if !start.is_finite() {
            return Err(not_finite());
        }
        // Checked where it is read: a check of the Option afterwards compiles to a read of None's payload,
        // which valgrind reports as a jump on an uninitialised value.
        let stop = match r.u8("the stop-time flag").map_err(|e| malformed(&e))? {
            0 => None,
            1 => match r.f64("the stop time").map_err(|e| malformed(&e))? {
                stop if stop.is_finite() => Some(stop),
                _ => return Err(not_finite()),
            },
            v => {
                return Err(malformed(&format!(
                    "the stop-time flag has the impossible value {v}"
                )))
            }
        };
        let tolerance = r.f64("the tolerance").map_err(|e| malformed(&e))?;
        let experiment = Experiment {
            start,
            stop,
            tolerance,
        };
        if !reachable(kind, state, standard, options) {
            return Err(inconsistent(format!(
                "a {kind:?} instance of {standard} ({options:?}) is never in state {state}"
            )));
        }
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(inconsistent(format!(
                "the tolerance {tolerance} is not positive"
            )));
        }
        let model = M::load_state(r.rest(), kind, state).map_err(|e| malformed(&e))?;
        Ok(Saved {
            kind,
            standard,
            options,
            state,
            experiment,
            model,
        })
    }
}

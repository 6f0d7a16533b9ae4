//! One FMU instance in safe Rust: the state machines of Co-Simulation and Model Exchange, the variables as the importer sees them, and
//! `fmi2DoStep`. The C entry points in [`super`] convert pointers to slices and call these methods; every method
//! answers with a `Result` whose error carries the status and the message to log.

use std::borrow::Cow;
use std::path::PathBuf;

use crate::dynamics::{Dynamics, State, PSI, QL};
use crate::model_exchange::ContinuousModel;
use crate::params::Parameters;
use crate::simulation::{Event, Simulation, NOMINALS};
use crate::snapshot::{Persist, Reader, SnapshotError, Writer};
use crate::tyre::{Region, Tyre};
use crate::variables::{
    derivative_index, start_speed, start_state, state_index, Causality, IntegerVar, RealVar,
    ValueSource, DEFAULT_START_TIME, DEFAULT_TOLERANCE, NUMBER_OF_EVENT_INDICATORS,
};

use super::logger::{Category, Logger};
use super::state_machine::{list_states, Call, FmuKind, ModelState, ALL_STATES};

/// A communication point within this relative distance of the FMU's own time is accepted as that time: masters
/// that accumulate `t += h` drift by a few ulps per step (OMSimulator, for one: docs/importers.md).
pub const TIME_TOLERANCE: f64 = 1e-9;

/// Tolerances outside this range are clamped: below it round-off dominates DOP853's error estimate, above it the
/// event location and the dense output are too coarse to be of use.
pub const TOLERANCE_RANGE: (f64, f64) = (1e-13, 1e-2);

/// The status of a call that did not simply succeed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Done, with something the importer should know.
    Warning,
    /// The step was not completed; status queries say why.
    Discard,
    /// The call was refused or failed; the instance is as before unless the state says otherwise.
    Error,
    /// The instance cannot be used any more.
    Fatal,
}

/// What a call reports back instead of success: a status and the message that is logged with it.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// The status returned to the importer.
    pub status: Status,
    /// The log message (the entry point prefixes the function name).
    pub message: String,
}

impl Problem {
    /// A refused or failed call.
    pub fn error(message: impl Into<String>) -> Problem {
        Problem {
            status: Status::Error,
            message: message.into(),
        }
    }

    /// A call that was carried out with a caveat.
    pub fn warning(message: impl Into<String>) -> Problem {
        Problem {
            status: Status::Warning,
            message: message.into(),
        }
    }

    /// A step that could not be completed.
    pub fn discard(message: impl Into<String>) -> Problem {
        Problem {
            status: Status::Discard,
            message: message.into(),
        }
    }

    /// The log category the message goes to.
    pub fn category(&self) -> Category {
        match self.status {
            Status::Warning => Category::Warning,
            Status::Discard => Category::Discard,
            Status::Error => Category::Error,
            Status::Fatal => Category::Fatal,
        }
    }
}

/// What `fmi2SetupExperiment` fixed (or the DefaultExperiment when it was not called).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    /// Start time, s.
    pub start: f64,
    /// Stop time, s, when the importer defined one.
    pub stop: Option<f64>,
    /// Relative tolerance of the integrator.
    pub tolerance: f64,
}

impl Default for Experiment {
    fn default() -> Experiment {
        Experiment {
            start: DEFAULT_START_TIME,
            stop: None,
            tolerance: DEFAULT_TOLERANCE,
        }
    }
}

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

/// Everything that starts over at `fmi2Reset`.
#[derive(Clone, Debug)]
struct Setup {
    params: Parameters,
    x0: State,
    speed: f64,
    experiment: Experiment,
}

impl Default for Setup {
    fn default() -> Setup {
        Setup {
            params: Parameters::default(),
            x0: start_state(),
            speed: start_speed(),
            experiment: Experiment::default(),
        }
    }
}

/// One instance of the FMU.
#[derive(Debug)]
pub struct Instance {
    logger: Logger,
    kind: FmuKind,
    state: ModelState,
    setup: Setup,
    sim: Option<Simulation>,
    me: Option<ContinuousModel>,
    resource_dir: Option<PathBuf>,
    /// fmi2GetDerivatives calls (the importer's right-hand-side evaluations), for logStatistics.
    derivative_calls: u64,
}

impl Instance {
    /// A freshly instantiated FMU with the start values of modelDescription.xml.
    pub fn new(logger: Logger, kind: FmuKind, resource_dir: Option<PathBuf>) -> Instance {
        Instance {
            logger,
            kind,
            state: ModelState::Instantiated,
            setup: Setup::default(),
            sim: None,
            me: None,
            resource_dir,
            derivative_calls: 0,
        }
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

    /// The directory of the unpacked `resources/` folder, if the importer gave a usable URI.
    pub fn resource_dir(&self) -> Option<&PathBuf> {
        self.resource_dir.as_ref()
    }

    /// The simulation, once initialization has ended.
    pub fn simulation(&self) -> Option<&Simulation> {
        self.sim.as_ref()
    }

    /// Refuses a call that is illegal in the current state; the state is left as it is, so the master can go on
    /// with a legal call (nothing is lost to a misordered call).
    pub fn check(&self, call: Call) -> Result<(), Problem> {
        if call.allowed_in(self.kind, self.state) {
            return Ok(());
        }
        let interface = match self.kind {
            FmuKind::CoSimulation => "Co-Simulation",
            FmuKind::ModelExchange => "Model Exchange",
        };
        Err(Problem::error(format!(
            "not allowed in state {} of a {interface} instance; it is allowed in {}",
            self.state,
            list_states(call.allowed_states(self.kind))
        )))
    }

    /// Logs `message()` under logAll when that category is on (the closure keeps formatting off the hot path).
    pub fn trace(&self, message: impl FnOnce() -> String) {
        if self.logger.enabled(Category::All) {
            self.logger.log(Category::All, &message());
        }
    }

    /// A caught panic: the instance may be half-updated, so only `fmi2Reset` and reads remain.
    pub fn poison(&mut self, call: Call, panic_message: &str) -> Problem {
        self.state = ModelState::Error;
        self.trace(|| format!("{} panicked", call.name()));
        Problem::error(format!(
            "internal error (panic: {panic_message}); the instance is in the error state, call fmi2Reset"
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
        let requested = tolerance.unwrap_or(DEFAULT_TOLERANCE);
        if !(requested.is_finite() && requested > 0.0) {
            return Err(Problem::error(format!(
                "tolerance = {requested} refused: it must be finite and > 0"
            )));
        }
        let (lo, hi) = TOLERANCE_RANGE;
        let used = requested.clamp(lo, hi);
        self.setup.experiment = Experiment {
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

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<(), Problem> {
        self.state = ModelState::InitializationMode;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: validates the parameters and the initial state as a whole, then starts the
    /// simulation. On a refusal the instance stays in initialization mode, so the master can correct the values.
    pub fn exit_initialization_mode(&mut self) -> Result<(), Problem> {
        let Setup {
            params,
            x0,
            speed,
            experiment,
        } = self.setup.clone();
        params
            .validate()
            .map_err(|e| Problem::error(format!("parameters refused: {e}")))?;
        let dynamics = Dynamics::new(params);
        if !dynamics.ql_in_domain(x0[QL]) {
            let limit = dynamics.ql_limit();
            return Err(Problem::error(format!(
                "qL = {} refused: |qL| must not exceed {limit} m (100 relaxation lengths sigma), the model's domain",
                x0[QL]
            )));
        }
        match self.kind {
            FmuKind::CoSimulation => {
                let sim =
                    Simulation::new(params, speed, x0, experiment.start, experiment.tolerance);
                self.sim = Some(sim);
                self.state = ModelState::StepComplete;
            }
            FmuKind::ModelExchange => {
                self.me = Some(ContinuousModel::new(params, speed, x0, experiment.start));
                self.state = ModelState::EventMode;
            }
        }
        Ok(())
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), Problem> {
        self.state = ModelState::Terminated;
        if self.logger.enabled(Category::Statistics) {
            self.logger.log(Category::Statistics, &self.statistics());
        }
        Ok(())
    }

    /// The integrator work so far, as logged under logStatistics.
    pub fn statistics(&self) -> String {
        if let Some(sim) = &self.sim {
            let s = sim.stats();
            format!(
                "statistics at t = {} s: {} right-hand-side evaluations, {} accepted steps, {} rejected steps, {} events",
                sim.time(),
                s.rhs_evals,
                s.accepted,
                s.rejected,
                sim.event_count()
            )
        } else if let Some(me) = &self.me {
            format!(
                "statistics at t = {} s: {} right-hand-side evaluations (fmi2GetDerivatives), {} region changes",
                me.time,
                self.derivative_calls,
                me.event_count()
            )
        } else {
            "statistics: not initialized".to_owned()
        }
    }

    /// `fmi2Reset`: back to the state after `fmi2Instantiate`, with every variable at its start value. The
    /// logging settings are kept: they are the importer's, not the model's.
    pub fn reset(&mut self) -> Result<(), Problem> {
        self.setup = Setup::default();
        self.sim = None;
        self.me = None;
        self.derivative_calls = 0;
        self.state = ModelState::Instantiated;
        Ok(())
    }

    fn values(&self) -> ValueSource<'_> {
        if let Some(me) = &self.me {
            return ValueSource {
                params: &me.dynamics().params,
                speed: me.speed,
                state: &me.state,
                region: me.region(),
            };
        }
        match &self.sim {
            Some(sim) => ValueSource {
                params: &sim.dynamics().params,
                speed: sim.speed(),
                state: sim.state(),
                region: sim.region(),
            },
            None => {
                let s = &self.setup;
                ValueSource {
                    params: &s.params,
                    speed: s.speed,
                    state: &s.x0,
                    region: Region::of(s.x0[QL], s.params.q_crit()),
                }
            }
        }
    }

    /// `fmi2GetReal`. One pass: on an unknown reference the call fails and the values are unspecified.
    pub fn get_real(&self, vrs: &[u32], values: &mut [f64]) -> Result<(), Problem> {
        let source = self.values();
        for (value, &vr) in values.iter_mut().zip(vrs) {
            let var = RealVar::from_vr(vr).ok_or_else(|| unknown_reference(vr, "Real"))?;
            *value = source.real(var);
        }
        Ok(())
    }

    /// `fmi2GetInteger`.
    pub fn get_integer(&self, vrs: &[u32], values: &mut [i32]) -> Result<(), Problem> {
        let source = self.values();
        for (value, &vr) in values.iter_mut().zip(vrs) {
            let var = IntegerVar::from_vr(vr).ok_or_else(|| unknown_reference(vr, "Integer"))?;
            *value = source.integer(var);
        }
        Ok(())
    }

    /// `fmi2SetReal`: all or nothing. Every value is checked before any is applied, so a refused call leaves the
    /// instance exactly as it was.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Problem> {
        let vars = resolve(vrs, RealVar::from_vr, "Real")?;
        for (var, &value) in vars.clone().zip(values) {
            self.check_settable(var, value)?;
        }
        for (var, &value) in vars.zip(values) {
            match var.causality() {
                Causality::Parameter => {
                    self.setup.params.set(var, value);
                }
                Causality::Input => {
                    self.setup.speed = value;
                    if let Some(sim) = &mut self.sim {
                        sim.set_speed(value);
                    }
                    if let Some(me) = &mut self.me {
                        me.speed = value;
                    }
                }
                _ => {
                    let index = state_index(var)
                        .expect("check_settable admits only states among the outputs");
                    self.setup.x0[index] = value;
                }
            }
        }
        Ok(())
    }

    fn check_settable(&self, var: RealVar, value: f64) -> Result<(), Problem> {
        let name = var.name();
        let before_init = matches!(
            self.state,
            ModelState::Instantiated | ModelState::InitializationMode
        );
        match var.causality() {
            Causality::Parameter if !before_init => Err(Problem::error(format!(
                "{name} = {value} refused: {name} is a fixed parameter, settable only before \
                 fmi2ExitInitializationMode (the instance is in state {})",
                self.state
            ))),
            Causality::Parameter => Parameters::check_one(var, value).map_err(|e| {
                Problem::error(format!("{name} = {value} refused: {name} {}", e.rule))
            }),
            Causality::Input if value.is_finite() && value >= 0.0 => Ok(()),
            Causality::Input => Err(Problem::error(format!(
                "{name} = {value} refused: the towing speed must be finite and >= 0 m/s"
            ))),
            Causality::Output if state_index(var).is_some() => {
                if !before_init {
                    Err(Problem::error(format!(
                        "{name} = {value} refused: {name} is a state with initial=\"exact\", settable only before \
                         fmi2ExitInitializationMode (the instance is in state {})",
                        self.state
                    )))
                } else if !value.is_finite() {
                    Err(Problem::error(format!(
                        "{name} = {value} refused: the initial state must be finite"
                    )))
                } else {
                    Ok(())
                }
            }
            Causality::Output | Causality::CalculatedParameter | Causality::Local => {
                Err(Problem::error(format!(
                    "{name} = {value} refused: {name} is computed by the FMU and cannot be set"
                )))
            }
        }
    }

    /// `fmi2SetInteger`: the only Integer variable, `regime`, is an output.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Problem> {
        let mut vars = resolve(vrs, IntegerVar::from_vr, "Integer")?;
        match vars.next().zip(values.first()) {
            Some((var, value)) => Err(Problem::error(format!(
                "{} = {value} refused: {} is computed by the FMU and cannot be set",
                var.name(),
                var.name()
            ))),
            None => Ok(()),
        }
    }

    /// `fmi2GetBoolean`, `fmi2SetBoolean`, `fmi2GetString`, `fmi2SetString`: the model has no such variables.
    pub fn no_variables_of_type(&self, type_name: &str, vrs: &[u32]) -> Result<(), Problem> {
        match vrs.first() {
            Some(&vr) => Err(unknown_reference(vr, type_name)),
            None => Ok(()),
        }
    }

    /// `fmi2DoStep`: integrates from the communication point `tc` to exactly `tc + h`.
    pub fn do_step(&mut self, tc: f64, h: f64) -> Result<(), Problem> {
        self.trace(|| {
            format!("fmi2DoStep(currentCommunicationPoint = {tc}, communicationStepSize = {h})")
        });
        let Some(sim) = self.sim.as_mut() else {
            return Err(Problem::error(
                "no simulation although the state is stepComplete (internal error)",
            ));
        };
        if !(h.is_finite() && h > 0.0) {
            return Err(Problem::error(format!(
                "communicationStepSize = {h} refused: it must be finite and > 0"
            )));
        }
        let now = sim.time();
        if !tc.is_finite() || (tc - now).abs() > TIME_TOLERANCE * now.abs().max(1.0) {
            return Err(Problem::error(format!(
                "currentCommunicationPoint = {tc} refused: the FMU is at t = {now}; a step must start where the \
                 last one ended"
            )));
        }
        let target = tc + h;
        if let Some(stop) = self.setup.experiment.stop {
            if target > stop + TIME_TOLERANCE * stop.abs().max(1.0) {
                return Err(Problem::error(format!(
                    "step to t = {target} refused: it goes past stopTime = {stop} of fmi2SetupExperiment"
                )));
            }
        }
        let logger = &self.logger;
        let log_events = logger.enabled(Category::Events);
        let mut on_event = |e: &Event| {
            if log_events {
                logger.log(Category::Events, &describe_event(e));
            }
        };
        // A communication point a few ulps ahead of the FMU's time can make tc + h fall behind it.
        let result = sim.advance_to(target.max(now), &mut on_event);
        match result {
            Ok(()) => Ok(()),
            Err(e) => {
                self.state = ModelState::StepFailed;
                Err(Problem::discard(format!(
                    "step from t = {tc} to {target} discarded: {e}. The outputs hold the last valid state, at \
                     t = {} (fmi2LastSuccessfulTime); fmi2Terminated is true",
                    sim.time()
                )))
            }
        }
    }

    /// The continuous model the importer integrates; in Initialization Mode, the one the start values give
    /// (x0 and the region are known there, so states, derivatives and indicators can be read).
    fn model(&self) -> Result<Cow<'_, ContinuousModel>, Problem> {
        if let Some(me) = &self.me {
            return Ok(Cow::Borrowed(me));
        }
        if self.state == ModelState::InitializationMode {
            let s = &self.setup;
            return Ok(Cow::Owned(ContinuousModel::new(
                s.params,
                s.speed,
                s.x0,
                s.experiment.start,
            )));
        }
        Err(Problem::error(
            "the model is not initialized yet (call fmi2EnterInitializationMode)",
        ))
    }

    fn model_mut(&mut self) -> Result<&mut ContinuousModel, Problem> {
        self.me.as_mut().ok_or_else(|| {
            Problem::error("the model is not initialized yet (call fmi2ExitInitializationMode)")
        })
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> Result<(), Problem> {
        self.state = ModelState::EventMode;
        Ok(())
    }

    /// `fmi2NewDiscreteStates`: the region becomes the one q_L is in; returns whether the simulation must end
    /// (the state left the model's domain).
    pub fn new_discrete_states(&mut self) -> Result<bool, Problem> {
        let me = self
            .me
            .as_mut()
            .ok_or_else(|| Problem::error("the model is not initialized"))?;
        if let Some((from, to)) = me.update_region() {
            if self.logger.enabled(Category::Events) {
                self.logger.log(
                    Category::Events,
                    &format!(
                        "t = {:.15} s: regime {} -> {} (qL = {:.6e} m)",
                        me.time,
                        from.code(),
                        to.code(),
                        me.state[QL]
                    ),
                );
            }
        }
        Ok(self.check_domain())
    }

    /// Logs and reports a state at or outside the model's domain limit (terminateSimulation for the importer).
    fn check_domain(&self) -> bool {
        let Some(me) = &self.me else { return false };
        let outside = me.at_domain_limit();
        if outside {
            self.logger.log(
                Category::Warning,
                &format!(
                    "t = {}: qL = {} reached the limit of the model's domain (|qL| < {} m, 100 relaxation lengths: \
                     the finite-time blow-up of eq. (4)); terminateSimulation is set",
                    me.time,
                    me.state[QL],
                    me.dynamics().ql_limit()
                ),
            );
        }
        outside
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), Problem> {
        self.state = ModelState::ContinuousTimeMode;
        Ok(())
    }

    /// `fmi2CompletedIntegratorStep`: no step event is ever needed; returns terminateSimulation.
    pub fn completed_integrator_step(&mut self) -> Result<bool, Problem> {
        Ok(self.check_domain())
    }

    /// `fmi2SetTime`.
    pub fn set_time(&mut self, time: f64) -> Result<(), Problem> {
        if !time.is_finite() {
            return Err(Problem::error(format!(
                "time = {time} refused: it must be finite"
            )));
        }
        self.model_mut()?.time = time;
        Ok(())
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
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), Problem> {
        Self::check_length("nx", x.len(), 3)?;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            let name = [RealVar::psi, RealVar::Omega, RealVar::qL][i].name();
            return Err(Problem::error(format!(
                "{name} = {} refused: the state must be finite",
                x[i]
            )));
        }
        self.model_mut()?.state = State::from_column_slice(x);
        Ok(())
    }

    /// `fmi2GetContinuousStates`.
    pub fn get_continuous_states(&self, x: &mut [f64]) -> Result<(), Problem> {
        Self::check_length("nx", x.len(), 3)?;
        x.copy_from_slice(self.model()?.state.as_slice());
        Ok(())
    }

    /// `fmi2GetDerivatives`.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), Problem> {
        Self::check_length("nx", dx.len(), 3)?;
        self.derivative_calls += 1;
        dx.copy_from_slice(self.model()?.derivatives().as_slice());
        Ok(())
    }

    /// `fmi2GetEventIndicators`: [`ContinuousModel::event_indicators`].
    pub fn get_event_indicators(&self, z: &mut [f64]) -> Result<(), Problem> {
        const _: () = assert!(NUMBER_OF_EVENT_INDICATORS == crate::model_exchange::INDICATORS);
        Self::check_length("ni", z.len(), NUMBER_OF_EVENT_INDICATORS)?;
        z.copy_from_slice(&self.model()?.event_indicators());
        Ok(())
    }

    /// `fmi2GetNominalsOfContinuousStates`: the scales of [`NOMINALS`], which the FMU's own error control uses
    /// too (a shimmy reaches about 0.1 rad, 1 rad/s and 0.01 m), so that an importer's absolute tolerance means
    /// the same for all three states.
    pub fn get_nominals(&self, nominals: &mut [f64]) -> Result<(), Problem> {
        Self::check_length("nx", nominals.len(), 3)?;
        nominals.copy_from_slice(&NOMINALS);
        Ok(())
    }

    /// `fmi2GetDirectionalDerivative`: dv_unknown = (∂unknowns/∂knowns) dv_known. With respect to the states
    /// ψ, Ω, q_L and the input V from the analytic Jacobian; in Initialization Mode also with respect to the
    /// parameters (FMI 2.0 §2.1.9: there the knowns are the inputs and the initial="exact" variables), by central
    /// differences of the model's own formulas at a step of 1e-6 of the parameter (about 1e-10 relative).
    pub fn directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), Problem> {
        let knowns: Vec<RealVar> = resolve(knowns, RealVar::from_vr, "Real")?.collect();
        let unknowns: Vec<RealVar> = resolve(unknowns, RealVar::from_vr, "Real")?.collect();
        let initializing = self.state == ModelState::InitializationMode;
        for &k in &knowns {
            let parameter = k.causality() == Causality::Parameter;
            if state_index(k).is_none() && k != RealVar::V && !(parameter && initializing) {
                return Err(Problem::error(format!(
                    "{} refused as a known: directional derivatives are with respect to psi, Omega, qL and V, and \
                     in Initialization Mode also the parameters",
                    k.name()
                )));
            }
        }
        let src = self.values();
        let dynamics = Dynamics::new(*src.params);
        let jacobian = dynamics.jacobian(src.region, src.speed, src.state);
        let d_speed = dynamics.d_rhs_d_speed(src.state);
        let tyre = Tyre::new(src.params).forces(src.region, src.state[QL]);
        let q_over_sigma = src.state[QL] / src.params.sigma;
        let d_alpha = 1.0 / (src.params.sigma * (1.0 + q_over_sigma * q_over_sigma));
        // ∂(unknown)/∂(parameter) by central differences, in the region of the unperturbed parameters.
        let by_parameter = |u: RealVar, k: RealVar| -> f64 {
            let p0 = src.params.get(k).unwrap_or(f64::NAN);
            let h = 1e-6 * p0.abs().max(1e-3);
            let at = |value: f64| {
                let mut p = *src.params;
                p.set(k, value);
                ValueSource { params: &p, ..src }.real(u)
            };
            (at(p0 + h) - at(p0 - h)) / (2.0 * h)
        };
        // ∂(unknown)/∂(known), row by row.
        let partial = |u: RealVar, k: RealVar| -> Result<f64, Problem> {
            if k.causality() == Causality::Parameter {
                return Ok(by_parameter(u, k));
            }
            let column = state_index(k);
            let on_ql = if column == Some(QL) { 1.0 } else { 0.0 };
            Ok(match u {
                _ if derivative_index(u).is_some() => {
                    let row = derivative_index(u).unwrap_or(PSI);
                    column.map_or(d_speed[row], |c| jacobian[(row, c)])
                }
                RealVar::psi | RealVar::Omega | RealVar::qL => f64::from(u8::from(state_index(u) == column)),
                RealVar::F => tyre.dforce * on_ql,
                RealVar::M => tyre.dtorque * on_ql,
                RealVar::alpha => d_alpha * on_ql,
                RealVar::q_crit | RealVar::muFz => 0.0,
                _ => {
                    return Err(Problem::error(format!(
                        "{} refused as an unknown: directional derivatives are provided for the outputs, the \
                         state derivatives and the calculated parameters",
                        u.name()
                    )))
                }
            })
        };
        let mut out = Vec::with_capacity(unknowns.len());
        for &u in &unknowns {
            let mut sum = 0.0;
            for (&k, &dv) in knowns.iter().zip(dv_known) {
                sum += partial(u, k)? * dv;
            }
            out.push(sum);
        }
        dv_unknown.copy_from_slice(&out);
        Ok(())
    }

    /// `fmi2GetRealStatus`.
    pub fn real_status(&self, kind: StatusKind) -> Result<f64, Problem> {
        match kind {
            // The simulation's time is where the last step ended, or the last valid point of a discarded one.
            StatusKind::LastSuccessfulTime => Ok(self
                .sim
                .as_ref()
                .map_or(self.setup.experiment.start, Simulation::time)),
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

/// What an FMU state holds: everything of an instance but the importer's logger and resource directory.
#[derive(Clone, Debug)]
pub struct Saved {
    kind: FmuKind,
    state: ModelState,
    setup: Setup,
    sim: Option<Simulation>,
    me: Option<ContinuousModel>,
}

impl Saved {
    /// The interface of the instance it was taken from.
    pub fn kind(&self) -> FmuKind {
        self.kind
    }
}

impl Persist for Saved {
    fn save(&self, w: &mut Writer) {
        w.put_u8(u8::from(self.kind == FmuKind::CoSimulation));
        w.put_u8(
            ALL_STATES
                .iter()
                .position(|s| *s == self.state)
                .expect("every state is listed") as u8,
        );
        let Setup {
            params,
            x0,
            speed,
            experiment,
        } = &self.setup;
        params.save(w);
        x0.save(w);
        speed.save(w);
        experiment.start.save(w);
        experiment.stop.save(w);
        experiment.tolerance.save(w);
        self.sim.save(w);
        self.me.save(w);
    }

    fn load(r: &mut Reader) -> Result<Saved, SnapshotError> {
        let kind = if r.bool("the interface")? {
            FmuKind::CoSimulation
        } else {
            FmuKind::ModelExchange
        };
        let index = r.u8("the state-machine state")?;
        let state = *ALL_STATES
            .get(usize::from(index))
            .ok_or(SnapshotError::BadValue {
                what: "the state-machine state",
                value: index.into(),
            })?;
        let setup = Setup {
            params: Parameters::load(r)?,
            x0: State::load(r)?,
            speed: f64::load(r)?,
            experiment: Experiment {
                start: f64::load(r)?,
                stop: Option::load(r)?,
                tolerance: f64::load(r)?,
            },
        };
        let saved = Saved {
            kind,
            state,
            setup,
            sim: Option::load(r)?,
            me: Option::load(r)?,
        };
        saved.check().map_err(SnapshotError::Inconsistent)?;
        Ok(saved)
    }
}

impl Saved {
    /// Whether the fields fit together as in an instance that was saved: start values that `fmi2SetReal`
    /// would accept, and after initialization exactly the model of the interface, sound.
    fn check(&self) -> Result<(), String> {
        let Setup {
            params,
            x0,
            speed,
            experiment,
        } = &self.setup;
        for var in RealVar::ALL
            .into_iter()
            .filter(|v| v.causality() == Causality::Parameter)
        {
            let value = params.get(var).unwrap_or(f64::NAN);
            Parameters::check_one(var, value)
                .map_err(|e| format!("the start value {} = {value}: {}", var.name(), e.rule))?;
        }
        let finite =
            x0.iter().all(|x| x.is_finite()) && speed.is_finite() && experiment.start.is_finite();
        if !finite || experiment.stop.is_some_and(|s| !s.is_finite()) {
            return Err("a start value or the experiment's times are not finite".to_owned());
        }
        if !(experiment.tolerance.is_finite() && experiment.tolerance > 0.0) {
            return Err(format!(
                "the tolerance {} is not positive",
                experiment.tolerance
            ));
        }
        // Only states this FMU enters, of the instance's own interface (never stepCanceled or fatal).
        let reachable = match self.kind {
            FmuKind::CoSimulation => matches!(
                self.state,
                ModelState::StepComplete | ModelState::StepFailed
            ),
            FmuKind::ModelExchange => matches!(
                self.state,
                ModelState::EventMode | ModelState::ContinuousTimeMode
            ),
        } || matches!(
            self.state,
            ModelState::Instantiated
                | ModelState::InitializationMode
                | ModelState::Terminated
                | ModelState::Error
        );
        if !reachable {
            return Err(format!(
                "a {:?} instance is never in state {}",
                self.kind, self.state
            ));
        }
        // Only the interface's own model, present exactly after initialization (in the error state either way).
        let models = (self.sim.is_some(), self.me.is_some());
        let initialized = match self.state {
            ModelState::Instantiated | ModelState::InitializationMode => false,
            ModelState::Error => models != (false, false),
            _ => true,
        };
        let expected = match self.kind {
            FmuKind::CoSimulation => (initialized, false),
            FmuKind::ModelExchange => (false, initialized),
        };
        if models != expected {
            return Err(format!(
                "a {:?} instance in state {} holds the wrong model",
                self.kind, self.state
            ));
        }
        if let Some(sim) = &self.sim {
            sim.check_restored()?;
        }
        if let Some(me) = &self.me {
            me.check_restored()?;
        }
        Ok(())
    }
}

impl Instance {
    /// `fmi2GetFMUstate`: a copy of everything the model is.
    pub fn save_state(&self) -> Saved {
        Saved {
            kind: self.kind,
            state: self.state,
            setup: self.setup.clone(),
            sim: self.sim.clone(),
            me: self.me,
        }
    }

    /// `fmi2SetFMUstate`: the instance becomes exactly what it was when `saved` was taken.
    pub fn restore_state(&mut self, saved: &Saved) -> Result<(), Problem> {
        if saved.kind != self.kind {
            return Err(Problem::error(format!(
                "the FMU state was taken from a {:?} instance; this one is {:?}",
                saved.kind, self.kind
            )));
        }
        self.state = saved.state;
        self.setup = saved.setup.clone();
        self.sim = saved.sim.clone();
        self.me = saved.me;
        Ok(())
    }
}

/// The message of a located event, under logEvents.
fn describe_event(e: &Event) -> String {
    format!(
        "t = {:.15} s: crossed {}, regime {} -> {} (psi = {:.6e} rad, Omega = {:.6e} rad/s)",
        e.time,
        e.surface.describe(),
        e.from.code(),
        e.to.code(),
        e.state[0],
        e.state[1]
    )
}

/// `fmi2GetStatus`, `fmi2GetIntegerStatus`, `fmi2GetStringStatus` and the kinds the other two do not answer:
/// no step ever runs asynchronously, so there is nothing to report (FMI 2.0 §4.2.3: fmi2Discard).
pub fn status_not_provided(kind: StatusKind, type_name: &str) -> Problem {
    Problem::discard(format!(
        "status kind {kind:?} is not provided as {type_name} (steps always complete synchronously; \
         fmi2LastSuccessfulTime and fmi2Terminated are)"
    ))
}

/// Checks every value reference first, so that an unknown one refuses the whole call, then yields the
/// variables (without allocating: GetReal is on the master's hot path).
fn resolve<'a, V: 'a>(
    vrs: &'a [u32],
    from_vr: fn(u32) -> Option<V>,
    type_name: &str,
) -> Result<impl Iterator<Item = V> + Clone + 'a, Problem> {
    if let Some(&vr) = vrs.iter().find(|&&vr| from_vr(vr).is_none()) {
        return Err(unknown_reference(vr, type_name));
    }
    Ok(vrs.iter().filter_map(move |&vr| from_vr(vr)))
}

fn unknown_reference(vr: u32, type_name: &str) -> Problem {
    let actually = if let Some(v) = RealVar::from_vr(vr) {
        format!("it belongs to the Real variable {}", v.name())
    } else if let Some(v) = IntegerVar::from_vr(vr) {
        format!("it belongs to the Integer variable {}", v.name())
    } else {
        "no variable has it".to_owned()
    };
    Problem::error(format!(
        "value reference {vr} is not a {type_name} variable of this model: {actually}"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn instance() -> Instance {
        Instance::new(
            Logger::new(None, std::ptr::null_mut(), "test", false),
            FmuKind::CoSimulation,
            None,
        )
    }

    fn initialized() -> Instance {
        let mut i = instance();
        i.setup_experiment(None, 0.0, Some(10.0)).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        i
    }

    fn real(i: &Instance, var: RealVar) -> f64 {
        let mut v = [0.0];
        i.get_real(&[var.vr()], &mut v).unwrap();
        v[0]
    }

    #[test]
    fn set_real_is_all_or_nothing() {
        let mut i = instance();
        let err = i
            .set_real(&[RealVar::d_t.vr(), RealVar::m.vr()], &[2.0, -1.0])
            .unwrap_err();
        assert_eq!(err.status, Status::Error);
        assert!(err.message.contains("m = -1"), "{}", err.message);
        i.enter_initialization_mode().unwrap();
        assert_eq!(
            real(&i, RealVar::d_t),
            0.61,
            "the valid value before the bad one must not be applied"
        );
    }

    #[test]
    fn fixed_parameters_and_states_are_refused_after_initialization_but_the_input_is_not() {
        let mut i = initialized();
        for var in [RealVar::d_t, RealVar::psi] {
            let err = i.set_real(&[var.vr()], &[0.5]).unwrap_err();
            assert!(
                err.message.contains("before fmi2ExitInitializationMode"),
                "{}",
                err.message
            );
        }
        i.set_real(&[RealVar::V.vr()], &[1.5]).unwrap();
        assert_eq!(real(&i, RealVar::V), 1.5);
        for bad in [-0.1, f64::NAN, f64::INFINITY] {
            assert!(i
                .set_real(&[RealVar::V.vr()], &[bad])
                .unwrap_err()
                .message
                .starts_with("V = "));
        }
        assert!(i
            .set_real(&[RealVar::F.vr()], &[1.0])
            .unwrap_err()
            .message
            .contains("computed by the FMU"));
    }

    #[test]
    fn unknown_references_name_what_they_are() {
        let i = initialized();
        let mut out = [0.0];
        let err = i
            .get_real(&[IntegerVar::regime.vr()], &mut out)
            .unwrap_err();
        assert!(
            err.message.contains("Integer variable regime"),
            "{}",
            err.message
        );
        assert!(i
            .get_real(&[999], &mut out)
            .unwrap_err()
            .message
            .contains("no variable has it"));
    }

    #[test]
    fn do_step_ends_exactly_at_tc_plus_h_and_checks_its_arguments() {
        let mut i = initialized();
        let mut t = 0.0;
        for h in [1e-3, 0.37, 1e-9, 2.0] {
            i.do_step(t, h).unwrap();
            t += h;
            assert_eq!(i.simulation().unwrap().time(), t);
        }
        assert_eq!(i.real_status(StatusKind::LastSuccessfulTime).unwrap(), t);
        for (tc, h) in [
            (t, 0.0),
            (t, -1.0),
            (t, f64::NAN),
            (t + 0.1, 0.1),
            (t, 100.0),
        ] {
            assert_eq!(
                i.do_step(tc, h).unwrap_err().status,
                Status::Error,
                "tc = {tc}, h = {h}"
            );
        }
        assert_eq!(
            i.simulation().unwrap().time(),
            t,
            "refused steps leave the time as it was"
        );
        // A drifted communication point is accepted and the step still ends at tc + h.
        let drifted = t * (1.0 + 1e-12);
        i.do_step(drifted, 0.25).unwrap();
        assert_eq!(i.simulation().unwrap().time(), drifted + 0.25);
    }

    #[test]
    fn blow_up_is_a_discard_with_terminated_and_the_last_valid_time() {
        let mut i = instance();
        i.set_real(
            &[RealVar::psi.vr(), RealVar::Omega.vr(), RealVar::V.vr()],
            &[1.5, 10.0, 6.0],
        )
        .unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        let err = i.do_step(0.0, 5.0).unwrap_err();
        assert_eq!(err.status, Status::Discard);
        assert_eq!(i.state(), ModelState::StepFailed);
        assert!(i.boolean_status(StatusKind::Terminated).unwrap());
        let last = i.real_status(StatusKind::LastSuccessfulTime).unwrap();
        assert!(last > 0.0 && last < 5.0, "{last}");
        assert!(real(&i, RealVar::qL).is_finite());
        assert_eq!(i.check(Call::DoStep).unwrap_err().status, Status::Error);
        i.check(Call::Reset).unwrap();
    }

    #[test]
    fn reset_restores_every_start_value() {
        let mut i = instance();
        i.set_real(&[RealVar::d_t.vr(), RealVar::psi.vr()], &[3.0, 0.2])
            .unwrap();
        i.reset().unwrap();
        i.enter_initialization_mode().unwrap();
        assert_eq!(real(&i, RealVar::d_t), 0.61);
        assert_eq!(real(&i, RealVar::psi), 0.01);
    }

    #[test]
    fn tolerance_outside_the_range_is_clamped_with_a_warning() {
        let mut i = instance();
        assert_eq!(
            i.setup_experiment(Some(1e-20), 0.0, None)
                .unwrap_err()
                .status,
            Status::Warning
        );
        assert_eq!(i.setup.experiment.tolerance, TOLERANCE_RANGE.0);
        let upper = i.setup_experiment(Some(0.5), 0.0, None).unwrap_err();
        assert_eq!(upper.status, Status::Warning);
        assert!(
            upper.message.contains("tolerance = 5e-1"),
            "{}",
            upper.message
        );
        assert_eq!(i.setup.experiment.tolerance, TOLERANCE_RANGE.1);
        assert_eq!(
            i.setup_experiment(Some(1e-6), 0.0, None)
                .map_err(|e| e.message),
            Ok(())
        );
        assert_eq!(i.setup.experiment.tolerance, 1e-6);
        assert_eq!(
            i.setup_experiment(Some(-1.0), 0.0, None)
                .unwrap_err()
                .status,
            Status::Error
        );
    }
}

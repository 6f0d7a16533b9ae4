//! The caster wheel as the runtime's [`Model`]: the one place where the physics meets the FMU. It maps the
//! variables of modelDescription.xml to the parameters, the input and the states, validates what the importer
//! sets, runs [`Simulation`] for Co-Simulation and [`ContinuousModel`] for Model Exchange, and computes the
//! directional derivatives from the analytic Jacobian.

use std::borrow::Cow;

use fmi_runtime::logger::Category;
use fmi_runtime::{
    Causality, CoSimulation, Description, Experiment, FmuKind, Log, Model, ModelExchange,
    ModelState, Problem, StepEnd,
};

use super::variables::{
    derivative_index, input_index, parameter, parameter_mut, start_carrier, start_state,
    state_index, IntegerVar, Parameter, RealVar, ValueSource, DEFAULT_START_TIME, DESCRIPTION,
};
use crate::dynamics::{Carrier, Dynamics, State, PSI, QL};
use crate::model_exchange::ContinuousModel;
use crate::params::Parameters;
use crate::simulation::{Event, Simulation, NOMINALS};
use crate::snapshot::{Persist, Reader, SnapshotError, Writer};
use crate::tyre::Region;

/// Tolerances outside this range are clamped: below it round-off dominates DOP853's error estimate, above it the
/// event location and the dense output are too coarse to be of use.
pub const TOLERANCE_RANGE: (f64, f64) = (1e-13, 1e-2);

/// The values the importer sets before initialization; everything that starts over at a reset.
#[derive(Clone, Debug)]
struct Setup {
    params: Parameters,
    x0: State,
    carrier: Carrier,
}

impl Default for Setup {
    fn default() -> Setup {
        Setup {
            params: Parameters::default(),
            x0: start_state(),
            carrier: start_carrier(),
        }
    }
}

/// The caster wheel behind one FMU instance: the start values, and once initialized the Co-Simulation or the
/// Model Exchange model.
#[derive(Clone, Debug)]
pub struct CasterWheel {
    setup: Setup,
    /// The experiment's start time, where a simulation starts.
    start: f64,
    sim: Option<Simulation>,
    me: Option<ContinuousModel>,
    /// fmi2GetDerivatives calls (the importer's right-hand-side evaluations), for logStatistics.
    derivative_calls: u64,
    /// Input derivatives set before initialization, for the first step.
    rate: Carrier,
}

#[cfg(test)]
thread_local! {
    /// The test-only path into a panic inside a model call, after the state machine allowed it.
    pub(crate) static PANIC_NEXT: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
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

/// Checks every value reference first, so that an unknown one refuses the whole call, then yields the
/// variables.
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

fn real_var(vr: u32) -> Result<RealVar, Problem> {
    RealVar::from_vr(vr).ok_or_else(|| unknown_reference(vr, "Real"))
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

/// The position of a known of the continuous-time directional derivatives among (ψ, Ω, q_L, V, V_y, a_x, a_y, θ,
/// θ̇).
fn known_index(var: RealVar) -> Option<usize> {
    state_index(var).or_else(|| input_index(var).map(|i| 3 + i))
}

/// ∂(unknown)/∂(ψ, Ω, q_L, V, V_y, a_x, a_y, θ, θ̇) at `src`: from the analytic Jacobian for the state derivatives,
/// the tyre's slopes for F, M and alpha, [`Dynamics::loads_partials`] for the loads. `None` for a variable that is
/// not an output, a state derivative or a calculated parameter.
fn sensitivity(src: &ValueSource, u: RealVar) -> Option<[f64; 9]> {
    let dynamics = Dynamics::new(*src.params);
    let (region, carrier, x) = (src.region, &src.carrier, src.state);
    let mut row = [0.0; 9];
    let on_ql = |slope: f64| {
        let mut r = [0.0; 9];
        r[QL] = slope;
        r
    };
    match u {
        _ if derivative_index(u).is_some() => {
            let i = derivative_index(u)?;
            let jacobian = dynamics.jacobian_carried(region, carrier, x);
            for c in 0..3 {
                row[c] = jacobian[(i, c)];
            }
            for (k, column) in dynamics.d_rhs_d_carrier(x).iter().enumerate() {
                row[3 + k] = column[i];
            }
        }
        RealVar::psi | RealVar::Omega | RealVar::qL => row[state_index(u)?] = 1.0,
        RealVar::F => row = on_ql(dynamics.tyre.forces(region, x[QL]).dforce),
        RealVar::M => row = on_ql(dynamics.tyre.forces(region, x[QL]).dtorque),
        RealVar::alpha => {
            let q_over_sigma = x[QL] / src.params.sigma;
            row = on_ql(1.0 / (src.params.sigma * (1.0 + q_over_sigma * q_over_sigma)));
        }
        RealVar::F_x | RealVar::F_y | RealVar::T_z => {
            let (states, inputs) = dynamics.loads_partials(region, carrier, x);
            let i = [RealVar::F_x, RealVar::F_y, RealVar::T_z]
                .iter()
                .position(|v| *v == u)?;
            row[..3].copy_from_slice(&states[i]);
            row[3..].copy_from_slice(&inputs[i]);
        }
        RealVar::psi_rel => {
            row[PSI] = 1.0;
            row[3 + 4] = -1.0;
        }
        RealVar::q_crit | RealVar::muFz => {}
        _ => return None,
    }
    Some(row)
}

impl CasterWheel {
    /// The simulation, once a Co-Simulation instance is initialized.
    pub fn simulation(&self) -> Option<&Simulation> {
        self.sim.as_ref()
    }

    fn values(&self) -> ValueSource<'_> {
        if let Some(me) = &self.me {
            return ValueSource {
                params: &me.dynamics().params,
                carrier: me.carrier,
                state: &me.state,
                region: me.region(),
            };
        }
        match &self.sim {
            Some(sim) => ValueSource {
                params: &sim.dynamics().params,
                carrier: sim.carrier(),
                state: sim.state(),
                region: sim.region(),
            },
            None => {
                let s = &self.setup;
                ValueSource {
                    params: &s.params,
                    carrier: s.carrier,
                    state: &s.x0,
                    region: Region::of(s.x0[QL], s.params.q_crit()),
                }
            }
        }
    }

    fn check_settable(&self, var: RealVar, value: f64, state: ModelState) -> Result<(), Problem> {
        let name = var.name();
        let before_init = matches!(
            state,
            ModelState::Instantiated | ModelState::InitializationMode
        );
        match var.causality() {
            Causality::Parameter if !before_init => Err(Problem::error(format!(
                "{name} = {value} refused: {name} is a fixed parameter, settable only before \
                 ExitInitializationMode (the instance is in state {})",
                state
            ))),
            Causality::Parameter => {
                let which = var.parameter().expect("a parameter");
                Parameters::check_one(|p| *parameter_mut(p, which) = value).map_err(|e| {
                    Problem::error(format!("{name} = {value} refused: {name} {}", e.rule))
                })
            }
            // Any heading: what must hold is a positive rolling speed, which the step checks.
            Causality::Input if value.is_finite() => Ok(()),
            Causality::Input => Err(Problem::error(format!(
                "{name} = {value} refused: the carrier's motion must be finite"
            ))),
            Causality::Output if state_index(var).is_some() => {
                if !before_init {
                    Err(Problem::error(format!(
                        "{name} = {value} refused: {name} is a state with initial=\"exact\", settable only before \
                         ExitInitializationMode (the instance is in state {})",
                        state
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

    /// The continuous model the importer integrates; in Initialization Mode, the one the start values give
    /// (x0 and the region are known there, so states, derivatives and indicators can be read).
    fn continuous(&self, state: ModelState) -> Result<Cow<'_, ContinuousModel>, Problem> {
        if let Some(me) = &self.me {
            return Ok(Cow::Borrowed(me));
        }
        if state == ModelState::InitializationMode {
            let s = &self.setup;
            return Ok(Cow::Owned(ContinuousModel::new(
                s.params, s.carrier, s.x0, self.start,
            )));
        }
        Err(Problem::error(
            "the model is not initialized yet (call EnterInitializationMode)",
        ))
    }

    fn continuous_mut(&mut self) -> Result<&mut ContinuousModel, Problem> {
        self.me.as_mut().ok_or_else(|| {
            Problem::error("the model is not initialized yet (call ExitInitializationMode)")
        })
    }

    /// Logs and reports a state at or outside the model's domain limit (terminateSimulation for the importer).
    fn check_domain<L: Log>(&self, log: &L) -> bool {
        let Some(me) = &self.me else { return false };
        let outside = me.at_domain_limit();
        if outside && me.rolling_backwards() {
            log.log(
                Category::Warning,
                &format!(
                    "t = {}: the wheel's rolling speed u = V cos(psi) + V_y sin(psi) = {} m/s reached 0: it would \
                     roll backwards, outside the stretched-string tyre model; terminateSimulation is set",
                    me.time,
                    me.rolling_speed()
                ),
            );
        } else if outside {
            log.log(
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

    /// Whether the fields fit together as in an instance that was saved: start values that `fmi2SetReal`
    /// would accept, and after initialization exactly the model of the interface, sound.
    fn check(&self, kind: FmuKind, state: ModelState) -> Result<(), String> {
        let Setup {
            params,
            x0,
            carrier,
        } = &self.setup;
        for which in Parameter::ALL {
            let value = parameter(params, which);
            Parameters::check_one(|p| *parameter_mut(p, which) = value)
                .map_err(|e| format!("the start value {} = {value}: {}", which.name(), e.rule))?;
        }
        let inputs = carrier.as_array().into_iter().chain(self.rate.as_array());
        if !(x0.iter().all(|x| x.is_finite()) && inputs.chain([self.start]).all(f64::is_finite)) {
            return Err("a start value is not finite".to_owned());
        }
        // Only the interface's own model, present exactly after initialization (in the error state either way).
        let models = (self.sim.is_some(), self.me.is_some());
        let initialized = match state {
            ModelState::Instantiated | ModelState::InitializationMode => false,
            ModelState::Error => models != (false, false),
            _ => true,
        };
        let expected = match kind {
            FmuKind::CoSimulation => (initialized, false),
            FmuKind::ModelExchange => (false, initialized),
        };
        if models != expected {
            return Err(format!(
                "a {kind:?} instance in state {state} holds the wrong model"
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

impl Persist for CasterWheel {
    fn save(&self, w: &mut Writer) {
        let Setup {
            params,
            x0,
            carrier,
        } = &self.setup;
        params.save(w);
        x0.save(w);
        carrier.save(w);
        self.rate.save(w);
        self.start.save(w);
        self.sim.save(w);
        self.me.save(w);
        self.derivative_calls.save(w);
    }

    fn load(r: &mut Reader) -> Result<CasterWheel, SnapshotError> {
        Ok(CasterWheel {
            setup: Setup {
                params: Parameters::load(r)?,
                x0: State::load(r)?,
                carrier: Carrier::load(r)?,
            },
            rate: Carrier::load(r)?,
            start: f64::load(r)?,
            sim: Option::load(r)?,
            me: Option::load(r)?,
            derivative_calls: u64::load(r)?,
        })
    }
}

impl Model for CasterWheel {
    const DESCRIPTION: Description = DESCRIPTION;
    const STATE_MAGIC: [u8; 8] = *b"CWSTATE\0";
    const STATE_VERSION: u64 = 6;
    const TOLERANCE_RANGE: (f64, f64) = TOLERANCE_RANGE;

    fn new() -> CasterWheel {
        CasterWheel {
            setup: Setup::default(),
            start: DEFAULT_START_TIME,
            sim: None,
            me: None,
            derivative_calls: 0,
            rate: Carrier::default(),
        }
    }

    fn unknown_reference(vr: u32, type_name: &str) -> Problem {
        unknown_reference(vr, type_name)
    }

    fn get_real(&self, vr: u32, _state: ModelState) -> Result<f64, Problem> {
        Ok(self.values().real(real_var(vr)?))
    }

    /// One look-up of where the values come from for all of them.
    fn get_reals(
        &self,
        vrs: &[u32],
        values: &mut [f64],
        _state: ModelState,
    ) -> Result<(), Problem> {
        let source = self.values();
        for (value, &vr) in values.iter_mut().zip(vrs) {
            *value = source.real(real_var(vr)?);
        }
        Ok(())
    }

    fn get_integer(&self, vr: u32, _state: ModelState) -> Result<i32, Problem> {
        let var = IntegerVar::from_vr(vr).ok_or_else(|| unknown_reference(vr, "Integer"))?;
        Ok(self.values().integer(var))
    }

    fn check_real(&self, vr: u32, value: f64, state: ModelState) -> Result<(), Problem> {
        self.check_settable(real_var(vr)?, value, state)
    }

    fn set_real(&mut self, vr: u32, value: f64) {
        let Some(var) = RealVar::from_vr(vr) else {
            return;
        };
        match var.causality() {
            Causality::Parameter => {
                if let Some(which) = var.parameter() {
                    *parameter_mut(&mut self.setup.params, which) = value;
                }
            }
            Causality::Input => {
                let Some(i) = input_index(var) else { return };
                self.setup.carrier = self.setup.carrier.with_input(i, value);
                if let Some(sim) = &mut self.sim {
                    let rate = sim.carrier_rate();
                    sim.set_carrier(sim.carrier().with_input(i, value), rate);
                }
                if let Some(me) = &mut self.me {
                    me.carrier = me.carrier.with_input(i, value);
                }
            }
            _ => {
                if let Some(index) = state_index(var) {
                    self.setup.x0[index] = value;
                }
            }
        }
    }

    fn check_integer(&self, vr: u32, value: i32, _state: ModelState) -> Result<(), Problem> {
        let var = IntegerVar::from_vr(vr).ok_or_else(|| unknown_reference(vr, "Integer"))?;
        Err(Problem::error(format!(
            "{} = {value} refused: {} is computed by the FMU and cannot be set",
            var.name(),
            var.name()
        )))
    }

    fn set_integer(&mut self, _vr: u32, _value: i32) {}

    fn initialize(&mut self, kind: FmuKind, experiment: &Experiment) -> Result<(), Problem> {
        let Setup {
            params,
            x0,
            carrier,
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
        self.start = experiment.start;
        match kind {
            FmuKind::CoSimulation => {
                let mut sim = Simulation::new(
                    params,
                    carrier.v,
                    x0,
                    experiment.start,
                    experiment.tolerance,
                );
                sim.set_carrier(carrier, self.rate);
                self.sim = Some(sim);
            }
            FmuKind::ModelExchange => {
                self.me = Some(ContinuousModel::new(params, carrier, x0, experiment.start));
            }
        }
        Ok(())
    }

    #[inline]
    fn time(&self) -> f64 {
        match (&self.sim, &self.me) {
            (Some(sim), _) => sim.time(),
            (None, Some(me)) => me.time,
            (None, None) => self.start,
        }
    }

    fn event_indicators(&self, state: ModelState, z: &mut [f64]) -> Result<(), Problem> {
        const _: () = assert!(DESCRIPTION.event_indicators == crate::model_exchange::INDICATORS);
        // Co-Simulation evaluates them too: FMI 3.0 declares them as local variables, which importers read
        // at every communication point (fmusim, OMSimulator).
        let values = match &self.sim {
            Some(sim) => crate::model_exchange::event_indicators(
                sim.dynamics(),
                sim.region(),
                &sim.carrier(),
                sim.state(),
            ),
            None => self.continuous(state)?.event_indicators(),
        };
        z.copy_from_slice(&values);
        Ok(())
    }

    /// dv_unknown = (∂unknowns/∂knowns) dv_known. With respect to the states ψ, Ω, q_L and the input V from the
    /// analytic Jacobian; in Initialization Mode also with respect to the parameters (FMI 2.0 §2.1.9: there the
    /// knowns are the inputs and the initial="exact" variables), by central differences of the model's own
    /// formulas at a step of 1e-6 of the parameter (about 1e-10 relative).
    fn directional_derivative(
        &self,
        state: ModelState,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), Problem> {
        // Resolved lazily, without collecting: masters call this at every communication point.
        let knowns = resolve(knowns, RealVar::from_vr, "Real")?;
        let unknowns = resolve(unknowns, RealVar::from_vr, "Real")?;
        let initializing = state == ModelState::InitializationMode;
        for k in knowns.clone() {
            if known_index(k).is_none() && !(k.parameter().is_some() && initializing) {
                return Err(Problem::error(format!(
                    "{} refused as a known: directional derivatives are with respect to psi, Omega, qL and the \
                     inputs, and in Initialization Mode also the parameters",
                    k.name()
                )));
            }
        }
        let src = self.values();
        // ∂(unknown)/∂(parameter) by central differences, in the region of the unperturbed parameters.
        let by_parameter = |u: RealVar, k: Parameter| -> f64 {
            let p0 = parameter(src.params, k);
            let h = 1e-6 * p0.abs().max(1e-3);
            let at = |value: f64| {
                let mut p = *src.params;
                *parameter_mut(&mut p, k) = value;
                ValueSource { params: &p, ..src }.real(u)
            };
            (at(p0 + h) - at(p0 - h)) / (2.0 * h)
        };
        for (u, out) in unknowns.zip(dv_unknown.iter_mut()) {
            let row = sensitivity(&src, u).ok_or_else(|| {
                Problem::error(format!(
                    "{} refused as an unknown: directional derivatives are provided for the outputs, the \
                     state derivatives and the calculated parameters",
                    u.name()
                ))
            })?;
            *out = knowns
                .clone()
                .zip(dv_known)
                .map(|(k, &dv)| {
                    let partial = match (known_index(k), k.parameter()) {
                        (Some(j), _) => row[j],
                        (None, Some(q)) => by_parameter(u, q),
                        // Refused above: every known is a state, an input or (initializing) a parameter.
                        (None, None) => f64::NAN,
                    };
                    partial * dv
                })
                .sum();
        }
        Ok(())
    }

    fn save(&self, out: &mut Vec<u8>) {
        let mut w = Writer::new();
        Persist::save(self, &mut w);
        out.extend_from_slice(&w.into_bytes());
    }

    fn load(bytes: &[u8], kind: FmuKind, state: ModelState) -> Result<CasterWheel, String> {
        let mut r = Reader::new(bytes);
        let model = <CasterWheel as Persist>::load(&mut r).map_err(|e| e.to_string())?;
        r.finish().map_err(|e| e.to_string())?;
        model
            .check(kind, state)
            .map_err(|what| format!("no instance can be in this state: {what}"))?;
        Ok(model)
    }

    fn statistics(&self) -> String {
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
                "statistics at t = {} s: {} right-hand-side evaluations (GetDerivatives calls), {} region changes",
                me.time,
                self.derivative_calls,
                me.event_count()
            )
        } else {
            "statistics: not initialized".to_owned()
        }
    }
}

impl CoSimulation for CasterWheel {
    fn check_input_derivative(&self, vr: u32, value: f64) -> Result<(), Problem> {
        let var = real_var(vr)?;
        if input_index(var).is_none() {
            return Err(Problem::error(format!(
                "{} refused: input derivatives are for the inputs V, V_y, a_x, a_y, theta and theta_dot",
                var.name()
            )));
        }
        if !value.is_finite() {
            return Err(Problem::error(format!(
                "d{}/dt = {value} refused: it must be finite",
                var.name()
            )));
        }
        Ok(())
    }

    /// The rate holds for the next step only (see [`Model::do_step`]): without a new one an input is held.
    fn set_input_derivative(&mut self, vr: u32, value: f64) {
        let Some(i) = RealVar::from_vr(vr).and_then(input_index) else {
            return;
        };
        match &mut self.sim {
            Some(sim) => {
                let (carrier, rate) = (sim.carrier(), sim.carrier_rate().with_input(i, value));
                sim.set_carrier(carrier, rate);
            }
            None => self.rate = self.rate.with_input(i, value),
        }
    }

    /// d/dt of an output at the communication point: its sensitivity times the state derivative plus times the
    /// input rates.
    fn output_derivative(&self, vr: u32) -> Result<f64, Problem> {
        let var = real_var(vr)?;
        let sim = self
            .sim
            .as_ref()
            .ok_or_else(|| Problem::error("not initialized"))?;
        if var.causality() != Causality::Output {
            return Err(Problem::error(format!(
                "{} refused: output derivatives are provided for the outputs",
                var.name()
            )));
        }
        let src = self.values();
        let row = sensitivity(&src, var)
            .ok_or_else(|| Problem::error(format!("{}: no output derivative", var.name())))?;
        let x_dot = sim
            .dynamics()
            .rhs_carried(src.region, &src.carrier, src.state);
        let rate = sim.carrier_rate().as_array();
        Ok((0..3).map(|i| row[i] * x_dot[i]).sum::<f64>()
            + (0..6).map(|k| row[3 + k] * rate[k]).sum::<f64>())
    }

    /// Events are logged in the step whose interval holds them (one located past the step's end waits for the
    /// next).
    #[inline]
    fn do_step<L: Log, S: FnMut(f64) -> bool>(
        &mut self,
        target: f64,
        log: &L,
        mut stop: S,
    ) -> Result<StepEnd, Problem> {
        #[cfg(test)]
        if PANIC_NEXT.with(|p| p.replace(false)) {
            panic!("provoked by a test");
        }
        let Some(sim) = self.sim.as_mut() else {
            return Err(Problem::error(
                "no simulation although the state is stepComplete (internal error)",
            ));
        };
        let log_events = log.enabled(Category::Events);
        let on_event = |e: &Event| {
            if log_events {
                log.log(Category::Events, &describe_event(e));
            }
            stop(e.time)
        };
        let result = sim.advance_to(target, on_event);
        // Input derivatives hold for one step: from here on the inputs are held at the values they reached.
        sim.hold_carrier();
        match result {
            Ok(None) => Ok(StepEnd::Reached),
            Ok(Some(event)) => Ok(StepEnd::Event(event.time)),
            Err(e) => Err(Problem::discard(e.to_string())),
        }
    }

    fn complete_event(&mut self) -> bool {
        self.sim.as_mut().is_some_and(Simulation::complete_event)
    }
}

impl ModelExchange for CasterWheel {
    fn set_time(&mut self, time: f64) -> Result<(), Problem> {
        self.continuous_mut()?.time = time;
        Ok(())
    }

    fn continuous_states(&self, state: ModelState, x: &mut [f64]) -> Result<(), Problem> {
        x.copy_from_slice(self.continuous(state)?.state.as_slice());
        Ok(())
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), Problem> {
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            let name = [RealVar::psi, RealVar::Omega, RealVar::qL][i].name();
            return Err(Problem::error(format!(
                "{name} = {} refused: the state must be finite",
                x[i]
            )));
        }
        self.continuous_mut()?.state = State::from_column_slice(x);
        Ok(())
    }

    fn derivatives(&mut self, state: ModelState, dx: &mut [f64]) -> Result<(), Problem> {
        self.derivative_calls += 1;
        dx.copy_from_slice(self.continuous(state)?.derivatives().as_slice());
        Ok(())
    }

    /// The scales of [`NOMINALS`], which the FMU's own error control uses too (a shimmy reaches about 0.1 rad,
    /// 1 rad/s and 0.01 m), so that an importer's absolute tolerance means the same for all three states.
    fn nominals(&self, nominals: &mut [f64]) {
        nominals.copy_from_slice(&NOMINALS);
    }

    /// The region becomes the one q_L is in; the simulation must end where the state reached the domain limit.
    fn update_discrete_states<L: Log>(&mut self, log: &L) -> Result<bool, Problem> {
        let me = self
            .me
            .as_mut()
            .ok_or_else(|| Problem::error("the model is not initialized"))?;
        if let Some((from, to)) = me.update_region() {
            if log.enabled(Category::Events) {
                log.log(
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
        Ok(self.check_domain(log))
    }

    fn completed_integrator_step<L: Log>(&mut self, log: &L) -> Result<bool, Problem> {
        Ok(self.check_domain(log))
    }
}

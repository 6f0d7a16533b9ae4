//! The caster wheel as the runtime's [`Model`]: the one place where the physics meets the FMU. It maps the
//! variables of modelDescription.xml to the parameters, the input and the states, validates what the importer
//! sets, runs [`Simulation`] for Co-Simulation and [`ContinuousModel`] for Model Exchange, and computes the
//! directional derivatives from the analytic Jacobian.

use fmi_runtime::{Causality, Description, Experiment, FmuKind, Model, ModelState, Problem};

use super::variables::{
    input_index, parameter_mut, start_carrier, start_load, start_state, state_index, IntegerVar,
    MemoryContact, RealVar, ValueSource, DEFAULT_START_TIME, DESCRIPTION,
};
use crate::dynamics::{Carrier, Driven, Dynamics, State, QL};
use crate::memory_simulation::MemorySimulation;
use crate::model_exchange::ContinuousModel;
use crate::params::{Settings, TyreInput};
use crate::shimmy::Shimmy;
use crate::simulation::Simulation;
use crate::tyre::Region;

/// Tolerances outside this range are clamped: below it round-off dominates DOP853's error estimate, above it the
/// event location and the dense output are too coarse to be of use.
pub const TOLERANCE_RANGE: (f64, f64) = (1e-13, 1e-2);

/// The values the importer sets before initialization; everything that starts over at a reset.
#[derive(Clone, Debug)]
pub(super) struct Setup {
    pub(super) settings: Settings,
    pub(super) x0: State,
    pub(super) carrier: Carrier,
    /// The vertical load input F_z, N (kept here before and after initialization).
    pub(super) load: f64,
}

impl Default for Setup {
    fn default() -> Setup {
        Setup {
            settings: Settings::default(),
            x0: start_state(),
            carrier: start_carrier(),
            load: start_load(),
        }
    }
}

/// The caster wheel behind one FMU instance: the start values, and once initialized the Co-Simulation or the
/// Model Exchange model.
#[derive(Clone, Debug)]
pub struct CasterWheel {
    pub(super) setup: Setup,
    /// The experiment's start time, where a simulation starts.
    pub(super) start: f64,
    pub(super) phase: Phase,
    /// fmi2GetDerivatives calls (the importer's right-hand-side evaluations), for logStatistics.
    pub(super) derivative_calls: u64,
    /// Input derivatives set before initialization, for the first step.
    pub(super) rate: Carrier,
    /// dF_z/dt for the next step (the master's input derivative of F_z), N/s; 0 while the load is held.
    pub(super) load_rate: f64,
}

/// What an instance runs: nothing before initialization, then its interface's model.
// One per instance, inline as the two options it replaces were: boxing would add an indirection to every step.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub(super) enum Phase {
    Setup,
    CoSimulation(Simulation),
    /// Co-Simulation with the memory tyre (`tyre_input` = 2).
    Memory(MemorySimulation),
    ModelExchange(ContinuousModel),
}

impl Phase {
    pub(super) fn simulation(&self) -> Option<&Simulation> {
        match self {
            Phase::CoSimulation(sim) => Some(sim),
            _ => None,
        }
    }

    pub(super) fn simulation_mut(&mut self) -> Option<&mut Simulation> {
        match self {
            Phase::CoSimulation(sim) => Some(sim),
            _ => None,
        }
    }

    pub(super) fn memory(&self) -> Option<&MemorySimulation> {
        match self {
            Phase::Memory(sim) => Some(sim),
            _ => None,
        }
    }

    pub(super) fn memory_mut(&mut self) -> Option<&mut MemorySimulation> {
        match self {
            Phase::Memory(sim) => Some(sim),
            _ => None,
        }
    }

    /// The Co-Simulation run, whichever tyre's, for the inputs.
    pub(super) fn driven_mut(&mut self) -> Option<&mut dyn Driven> {
        match self {
            Phase::CoSimulation(sim) => Some(sim),
            Phase::Memory(sim) => Some(sim),
            _ => None,
        }
    }

    pub(super) fn exchange(&self) -> Option<&ContinuousModel> {
        match self {
            Phase::ModelExchange(me) => Some(me),
            _ => None,
        }
    }

    pub(super) fn exchange_mut(&mut self) -> Option<&mut ContinuousModel> {
        match self {
            Phase::ModelExchange(me) => Some(me),
            _ => None,
        }
    }
}

#[cfg(test)]
thread_local! {
    /// The test-only path into a panic inside a model call, after the state machine allowed it.
    pub(crate) static PANIC_NEXT: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

pub(super) fn unknown_reference(vr: u32, type_name: &str) -> Problem {
    fmi_runtime::values::unknown_reference(&DESCRIPTION, vr, type_name)
}

/// Checks every value reference first, so that an unknown one refuses the whole call, then yields the
/// variables.
pub(super) fn resolve<'a, V: 'a>(
    vrs: &'a [u32],
    from_vr: fn(u32) -> Option<V>,
    type_name: &str,
) -> Result<impl Iterator<Item = V> + Clone + 'a, Problem> {
    if let Some(&vr) = vrs.iter().find(|&&vr| from_vr(vr).is_none()) {
        return Err(unknown_reference(vr, type_name));
    }
    Ok(vrs.iter().filter_map(move |&vr| from_vr(vr)))
}

pub(super) fn real_var(vr: u32) -> Result<RealVar, Problem> {
    RealVar::lookup(vr)
}

impl CasterWheel {
    /// The simulation, once a Co-Simulation instance is initialized.
    pub fn simulation(&self) -> Option<&Simulation> {
        self.phase.simulation()
    }

    pub(super) fn values(&self) -> ValueSource<'_> {
        let load = self.setup.load;
        if let Some(me) = self.phase.exchange() {
            return ValueSource {
                settings: &self.setup.settings,
                params: me.dynamics().params,
                carrier: me.carrier,
                state: &me.state,
                region: me.region(),
                shimmy: me.shimmy(),
                start: self.start,
                memory: None,
                load,
                lifted: me.dynamics().is_lifted(),
            };
        }
        if let Some(sim) = self.phase.memory() {
            return ValueSource {
                settings: &self.setup.settings,
                params: sim.dynamics().params,
                carrier: sim.carrier(),
                state: sim.state(),
                region: Region::AdhesionPos,
                shimmy: sim.shimmy(),
                start: self.start,
                memory: Some(MemoryContact {
                    loads: sim.contact(),
                    run: Some(sim),
                }),
                load,
                lifted: sim.is_lifted(),
            };
        }
        match self.phase.simulation() {
            Some(sim) => ValueSource {
                settings: &self.setup.settings,
                params: sim.dynamics().params,
                carrier: sim.carrier(),
                state: sim.state(),
                region: sim.region(),
                shimmy: sim.shimmy(),
                start: self.start,
                memory: None,
                load,
                lifted: sim.dynamics().is_lifted(),
            },
            None => {
                let s = &self.setup;
                let loaded = s.settings.resolved_at(s.load);
                ValueSource {
                    settings: &s.settings,
                    params: loaded.params,
                    carrier: s.carrier,
                    state: &s.x0,
                    region: Region::of(s.x0[QL], loaded.params.q_crit()),
                    shimmy: &Shimmy::NONE,
                    start: self.start,
                    memory: (s.settings.tyre_input == TyreInput::Memory)
                        .then(MemoryContact::undeformed),
                    load,
                    lifted: loaded.lifted,
                }
            }
        }
    }

    /// The parameters' own rules on a single value; the runtime has checked what may be set when, and that the
    /// value is finite (`fmi_runtime::values`). The rules on several parameters wait for the whole set.
    pub(super) fn check_settable(&self, var: RealVar, value: f64) -> Result<(), Problem> {
        if var == RealVar::F_z {
            return self.check_load(value);
        }
        match var.parameter() {
            Some(which) => Settings::check_one(|s| *parameter_mut(s, which) = value).map_err(|e| {
                Problem::error(format!("{} = {value} refused: {}", var.name(), e.rule))
            }),
            None => Ok(()),
        }
    }
}

/// own_loads = 1 needs Co-Simulation and a tyre that follows its load inside the FMU's own state: in Model
/// Exchange the load would be a function of the state, which the Jacobian and the directional derivatives do not
/// carry; the memory tyre follows the input F_z only (its brush is checked against the load in force when an FMU
/// state is restored, and an own load is the one of the communication point before).
fn own_loads_allowed(settings: &Settings, kind: FmuKind) -> Result<(), Problem> {
    if !settings.pitch.on {
        return Ok(());
    }
    if kind == FmuKind::ModelExchange {
        return Err(Problem::error(
            "own_loads = 1 refused in Model Exchange: the load would be a function of the state, which the \
             Jacobian and the directional derivatives do not carry (use Co-Simulation, or own_loads = 0 with the \
             load as the input F_z)",
        ));
    }
    if settings.tyre_input == TyreInput::Memory {
        return Err(Problem::error(
            "own_loads = 1 refused with tyre_input = 2: the memory tyre follows the input F_z, not its own \
             axle load (docs/load.md); use tyre_input = 1, or own_loads = 0 with the load as F_z",
        ));
    }
    Ok(())
}

impl CasterWheel {
    /// With own_loads = 1, the Co-Simulation's tyre at the axle load of the state and carrier it has at this
    /// communication point, held over the step as a set F_z is ([`Simulation::set_dynamics`]); the load, for the
    /// messages. A load at which the tyre breaks a rule is refused and nothing changes.
    pub(super) fn follow_own_load(&mut self) -> Result<Option<f64>, Problem> {
        if !self.setup.settings.pitch.on || self.phase.simulation().is_none() {
            return Ok(None);
        }
        let axle = self.values().own_loads().axle;
        let loaded = self.setup.settings.resolved_at(axle);
        loaded.params.validate().map_err(|e| {
            Problem::discard(format!(
                "own_loads = 1: the axle load {axle} N breaks a rule of the tyre at it ({e})"
            ))
        })?;
        if let Some(sim) = self.phase.simulation_mut() {
            sim.set_dynamics(Dynamics::new(loaded.params).with_lifted(loaded.lifted));
        }
        Ok(Some(axle))
    }

    /// The vertical load input: kept, and once initialized the model at it ([`Settings::resolved_at`]): from this
    /// communication point on in Co-Simulation, at once in Model Exchange; the memory tyre's patch reloaded
    /// there ([`MemorySimulation::set_load`]).
    fn set_load(&mut self, value: f64) {
        self.setup.load = value;
        if self.setup.settings.pitch.on {
            // The tyre follows the caster's own axle load: the input is kept, and not read.
            return;
        }
        let loaded = self.setup.settings.resolved_at(value);
        let dynamics = Dynamics::new(loaded.params).with_lifted(loaded.lifted);
        if let Some(sim) = self.phase.simulation_mut() {
            sim.set_dynamics(dynamics);
        }
        if let Some(me) = self.phase.exchange_mut() {
            me.set_dynamics(dynamics);
        }
        if let Some(memory) = self.phase.memory_mut() {
            memory.set_load(self.setup.settings.memory_at(value));
        }
    }

    /// What a load must satisfy once the model runs: its brush coefficients keep the rules.
    fn check_load(&self, value: f64) -> Result<(), Problem> {
        let settings = &self.setup.settings;
        if self.phase.simulation().is_some()
            || self.phase.exchange().is_some()
            || self.phase.memory().is_some()
        {
            settings.resolved_at(value).params.validate().map_err(|e| {
                Problem::error(format!(
                    "F_z = {value} refused: the tyre at that load breaks a rule ({e})"
                ))
            })?;
        }
        Ok(())
    }

    /// Initialization with the memory tyre: Co-Simulation only, from q_L = 0 (it has none), the patch undeformed.
    fn initialize_memory(
        &mut self,
        kind: FmuKind,
        settings: &Settings,
        (x0, carrier): (State, Carrier),
        start: f64,
    ) -> Result<(), Problem> {
        if kind == FmuKind::ModelExchange {
            return Err(Problem::error(
                "tyre_input = 2 refused in Model Exchange: the memory tyre's state is its contact patch, bristles \
                 laid at the leading edge and dropped at the trailing edge as the wheel rolls, which no fixed \
                 vector of continuous states holds with its sliding exact; use the Co-Simulation interface \
                 (docs/memory.md)",
            ));
        }
        if x0[QL] != 0.0 {
            return Err(Problem::error(format!(
                "qL = {} refused: with tyre_input = 2 there is no leading-edge deformation qL (the patch starts \
                 undeformed); leave it at 0",
                x0[QL]
            )));
        }
        let params = settings.resolved();
        let sim = MemorySimulation::new(
            params,
            settings.memory_brush(),
            (carrier, self.rate),
            x0,
            start,
        );
        self.phase = Phase::Memory(sim);
        Ok(())
    }
}

impl Model for CasterWheel {
    const DESCRIPTION: Description = DESCRIPTION;
    const STATE_MAGIC: [u8; 8] = *b"CWSTATE\0";
    const STATE_VERSION: u64 = 13;
    const TOLERANCE_RANGE: (f64, f64) = TOLERANCE_RANGE;

    fn new() -> CasterWheel {
        CasterWheel {
            setup: Setup::default(),
            start: DEFAULT_START_TIME,
            phase: Phase::Setup,
            derivative_calls: 0,
            rate: Carrier::default(),
            load_rate: 0.0,
        }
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

    fn check_real(&self, vr: u32, value: f64, _state: ModelState) -> Result<(), Problem> {
        self.check_settable(real_var(vr)?, value)
    }

    fn set_real(&mut self, vr: u32, value: f64) {
        let Some(var) = RealVar::from_vr(vr) else {
            return;
        };
        match var.causality() {
            Causality::Parameter => {
                if let Some(which) = var.parameter() {
                    *parameter_mut(&mut self.setup.settings, which) = value;
                }
            }
            Causality::Input if var == RealVar::F_z => self.set_load(value),
            Causality::Input => {
                let Some(i) = input_index(var) else { return };
                self.setup.carrier = self.setup.carrier.with_input(i, value);
                if let Some(run) = self.phase.driven_mut() {
                    run.set_input(i, value);
                }
                if let Some(me) = self.phase.exchange_mut() {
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

    /// `tyre_input` takes 0, 1 or 2 and `patch_cells` 2 to 2000; the runtime refuses the computed Integers and a
    /// fixed parameter after initialization.
    fn check_integer(&self, vr: u32, value: i32, _state: ModelState) -> Result<(), Problem> {
        let (lo, hi) = crate::params::PATCH_CELLS_RANGE;
        match IntegerVar::from_vr(vr) {
            Some(IntegerVar::tyre_input) if TyreInput::from_code(value).is_none() => {
                Err(Problem::error(format!(
                    "tyre_input = {value} refused: it must be 0 (the coefficients f1-m4), 1 (the brush model's \
                     C_alpha, F_slide, a and sigma) or 2 (the brush tyre with contact memory)"
                )))
            }
            Some(IntegerVar::patch_cells)
                if !u32::try_from(value).is_ok_and(|n| (lo..=hi).contains(&n)) =>
            {
                Err(Problem::error(format!(
                    "patch_cells = {value} refused: the memory tyre's patch takes {lo} to {hi} cells"
                )))
            }
            Some(IntegerVar::own_loads) if !(0..=1).contains(&value) => Err(Problem::error(format!(
                "own_loads = {value} refused: it must be 0 (the tyre at the input F_z) or 1 (at the caster's own \
                 axle load)"
            ))),
            _ => Ok(()),
        }
    }

    fn set_integer(&mut self, vr: u32, value: i32) {
        let settings = &mut self.setup.settings;
        match IntegerVar::from_vr(vr) {
            Some(IntegerVar::tyre_input) => {
                if let Some(input) = TyreInput::from_code(value) {
                    settings.tyre_input = input;
                }
            }
            Some(IntegerVar::patch_cells) => {
                if let Ok(cells) = u32::try_from(value) {
                    settings.patch_cells = cells;
                }
            }
            Some(IntegerVar::own_loads) => settings.pitch.on = value == 1,
            _ => {}
        }
    }

    fn initialize(&mut self, kind: FmuKind, experiment: &Experiment) -> Result<(), Problem> {
        let Setup {
            settings,
            x0,
            carrier,
            load,
        } = self.setup.clone();
        settings.validate().map_err(|e| {
            Problem::error(format!(
                "{e}; the parameters are checked as a set at ExitInitializationMode"
            ))
        })?;
        own_loads_allowed(&settings, kind)?;
        // With own_loads = 1 the tyre starts at the axle load of the start state, and the input F_z is not read.
        let load = match settings.pitch.on {
            true => settings.pitch.loads(&settings.params, &carrier, &x0).axle,
            false => load,
        };
        let loaded = settings.resolved_at(load);
        // At a load other than the nominal, the brush model's coefficients are those of its parameters there.
        loaded.params.validate().map_err(|e| {
            Problem::error(format!(
                "F_z = {load} refused: the tyre at that load breaks a rule ({e})"
            ))
        })?;
        let params = loaded.params;
        let dynamics = Dynamics::new(params).with_lifted(loaded.lifted);
        if !dynamics.ql_in_domain(x0[QL]) {
            let limit = dynamics.ql_limit();
            return Err(Problem::error(format!(
                "qL = {} refused: |qL| must not exceed {limit} m (100 relaxation lengths sigma), the model's domain",
                x0[QL]
            )));
        }
        self.start = experiment.start;
        if settings.tyre_input == TyreInput::Memory {
            if loaded.lifted {
                return Err(Problem::error(format!(
                    "F_z = {load} refused: with tyre_input = 2 the wheel starts on the ground (the memory tyre's \
                     patch has no lifted state); give a load of at least {} N",
                    tyre::load::LIFT_FRACTION * settings.f_z0
                )));
            }
            let at_load = settings.at_load(&settings.load_law(), load);
            return self.initialize_memory(kind, &at_load, (x0, carrier), experiment.start);
        }
        match kind {
            FmuKind::CoSimulation => {
                let mut sim = Simulation::new(
                    params,
                    carrier.v,
                    x0,
                    experiment.start,
                    experiment.tolerance,
                );
                sim.set_dynamics(dynamics);
                sim.set_carrier(carrier, self.rate);
                self.phase = Phase::CoSimulation(sim);
            }
            FmuKind::ModelExchange => {
                let mut me = ContinuousModel::new(params, carrier, x0, experiment.start);
                me.set_dynamics(dynamics);
                self.phase = Phase::ModelExchange(me);
            }
        }
        Ok(())
    }

    #[inline]
    fn time(&self) -> f64 {
        match &self.phase {
            Phase::CoSimulation(sim) => sim.time(),
            Phase::Memory(sim) => sim.time(),
            Phase::ModelExchange(me) => me.time,
            Phase::Setup => self.start,
        }
    }

    fn event_indicators(&self, state: ModelState, z: &mut [f64]) -> Result<(), Problem> {
        const _: () = assert!(DESCRIPTION.event_indicators == crate::model_exchange::INDICATORS);
        // Co-Simulation evaluates them too: FMI 3.0 declares them as local variables, which importers read
        // at every communication point (fmusim, OMSimulator).
        // The memory tyre crosses no switching surface: its indicators are those of the polynomial at q_L = 0,
        // constant but for the rolling speed and the extrema.
        let values = match (self.phase.simulation(), self.phase.memory()) {
            (Some(sim), _) => crate::model_exchange::event_indicators(
                sim.dynamics(),
                sim.region(),
                &sim.carrier(),
                sim.state(),
            ),
            (None, Some(sim)) => crate::model_exchange::event_indicators(
                sim.dynamics(),
                Region::AdhesionPos,
                &sim.carrier(),
                sim.state(),
            ),
            (None, None) => self.continuous(state)?.event_indicators(),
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
        self.directional(state, unknowns, knowns, dv_known, dv_unknown)
    }

    fn check_restored(&self, kind: FmuKind, state: ModelState) -> Result<(), String> {
        self.check(kind, state)
    }

    fn statistics(&self) -> String {
        if let Some(sim) = self.phase.simulation() {
            let s = sim.stats();
            format!(
                "statistics at t = {} s: {} right-hand-side evaluations, {} accepted steps, {} rejected steps, {} events",
                sim.time(),
                s.rhs_evals,
                s.accepted,
                s.rejected,
                sim.event_count()
            )
        } else if let Some(sim) = self.phase.memory() {
            format!(
                "statistics at t = {} s: {} RK4 steps of the memory tyre ({} cells)",
                sim.time(),
                sim.steps(),
                sim.brush().cells
            )
        } else if let Some(me) = self.phase.exchange() {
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

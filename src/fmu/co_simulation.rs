//! The caster wheel in Co-Simulation: the step (a [`Simulation`] advanced to the communication point, logging
//! its events), the input derivatives, and the output derivatives.

use fmi_runtime::logger::Category;
use fmi_runtime::{CoSimulation, Log, Problem, StepEnd};

use super::adapter::{real_var, CasterWheel};
use super::derivatives::{load_partial, sensitivity};
use super::variables::*;
use crate::memory_simulation::MemorySimulation;
use crate::simulation::{Event, LoadRamp, SimError, Simulation};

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

impl CoSimulation for CasterWheel {
    /// The rate holds for the next step only (see [`Model::do_step`]): without a new one an input is held. The
    /// load's moves the tyre inside the step ([`LoadRamp`]).
    fn set_input_derivative(&mut self, vr: u32, value: f64) {
        if RealVar::from_vr(vr) == Some(RealVar::F_z) {
            self.load_rate = value;
            return;
        }
        let Some(i) = RealVar::from_vr(vr).and_then(input_index) else {
            return;
        };
        match self.phase.driven_mut() {
            Some(run) => run.set_input_rate(i, value),
            None => self.rate = self.rate.with_input(i, value),
        }
    }

    /// d/dt of an output at the communication point (the runtime has checked that `vr` is one): its sensitivity
    /// times the state derivative plus times the input rates, the load's among them.
    fn output_derivative(&self, vr: u32) -> Result<f64, Problem> {
        let var = real_var(vr)?;
        if let Some(sim) = self.phase.memory() {
            return memory_output_derivative(sim, &self.values(), var);
        }
        let sim = self
            .phase
            .simulation()
            .ok_or_else(|| Problem::error("not initialized"))?;
        let src = self.values();
        let row = sensitivity(&src, var)
            .ok_or_else(|| Problem::error(format!("{}: no output derivative", var.name())))?;
        let x_dot = sim
            .dynamics()
            .rhs_carried(src.region, &src.carrier, src.state);
        let rate = sim.carrier_rate().as_array();
        let by_load = match self.follows_load_rate() {
            true => load_partial(&src, var) * self.load_rate,
            false => 0.0,
        };
        Ok((0..3).map(|i| row[i] * x_dot[i]).sum::<f64>()
            + (0..6).map(|k| row[3 + k] * rate[k]).sum::<f64>()
            + by_load)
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
        if super::adapter::PANIC_NEXT.with(|p| p.replace(false)) {
            panic!("provoked by a test");
        }
        if let Some(sim) = self.phase.memory_mut() {
            self.load_rate = 0.0;
            // No events: nothing is located, and a step is never cut short.
            let result = sim.advance_to(target);
            sim.hold_carrier();
            return match result {
                Ok(()) => Ok(StepEnd::Reached),
                Err(e) => Err(Problem::discard(e.to_string())),
            };
        }
        let (own_load, f_z) = (self.follow_own_load()?, self.setup.load);
        let ramp = self.load_ramp(target)?;
        self.load_rate = 0.0;
        let Some(sim) = self.phase.simulation_mut() else {
            return Err(Problem::error(
                "no simulation although the state is stepComplete (internal error)",
            ));
        };
        if let Some(ramp) = ramp {
            sim.ramp_load(ramp);
        }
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
        if let Some(ramp) = &ramp {
            // The model held is the ramp's at the load reached, the one `F_z` now reads.
            self.setup.load = ramp.load(sim.time());
            sim.hold_load();
        }
        let (start, f_z) = (f_z, self.setup.load);
        match result {
            Ok(None) => Ok(StepEnd::Reached),
            Ok(Some(event)) => Ok(StepEnd::Event(event.time)),
            // The load is the input that moved the domain: named first.
            Err(e @ SimError::OutsideNewDomain { .. }) => Err(Problem::discard(match own_load {
                Some(axle) => format!("the axle load of own_loads = 1, {axle} N: {e}"),
                None => format!("F_z = {f_z} N: {e}"),
            })),
            // The domain moves with a ramping load (σ with C): the load is named.
            Err(e) => Err(Problem::discard(match ramp {
                Some(ramp) => format!(
                    "F_z ramping from {start} N at its derivative {} N/s, {f_z} N at t = {} s: {e}",
                    ramp.rate(),
                    sim.time()
                ),
                None => e.to_string(),
            })),
        }
    }

    fn complete_event(&mut self) -> bool {
        self.phase
            .simulation_mut()
            .is_some_and(Simulation::complete_event)
    }
}

impl CasterWheel {
    /// Whether the load's input derivative moves the model: the other tyres than the memory tyre, at the input
    /// F_z (not their own loads). The memory tyre's patch is reloaded at communication points only.
    fn follows_load_rate(&self) -> bool {
        self.load_rate != 0.0 && self.phase.simulation().is_some() && !self.setup.settings.pitch.on
    }

    /// The load over the step to `target` when the master gave its derivative: refused (nothing changes) where the
    /// load it reaches breaks a rule of the tyre at it.
    fn load_ramp(&self, target: f64) -> Result<Option<LoadRamp>, Problem> {
        let Some(sim) = self.phase.simulation().filter(|_| self.follows_load_rate()) else {
            return Ok(None);
        };
        let (settings, f_z, rate) = (self.setup.settings, self.setup.load, self.load_rate);
        let ramp = LoadRamp::new(settings, f_z, rate, sim.time());
        let end = ramp.load(target);
        if !settings.load_law().lifted(end) {
            settings.resolved_at(end).params.validate().map_err(|e| {
                Problem::discard(format!(
                    "the derivative of F_z, {rate} N/s, takes the load from {f_z} N to {end} N at t = {target} s, \
                     where the tyre breaks a rule ({e})"
                ))
            })?;
        }
        Ok(Some(ramp))
    }
}

/// The time step of the memory tyre's output derivatives, s.
const MEMORY_DERIVATIVE_STEP: f64 = 1e-6;

/// d/dt of an output with the memory tyre, by the three-point forward difference (second order) along the motion:
/// the state and the inputs on their tangents, the patch's loads at the poses ahead (its loads depend on the
/// pin's path, which no state holds). Forward: the patch lays its bristles ahead, not behind.
fn memory_output_derivative(
    sim: &MemorySimulation,
    src: &ValueSource,
    var: RealVar,
) -> Result<f64, Problem> {
    if sensitivity(src, var).is_none() {
        return Err(Problem::error(format!(
            "{}: no output derivative",
            var.name()
        )));
    }
    let (x_dot, rate) = (sim.rhs(), sim.carrier_rate());
    let h = MEMORY_DERIVATIVE_STEP;
    let at = |k: f64| {
        let x = src.state + x_dot * (k * h);
        let carrier = src.carrier.advanced(&rate, k * h);
        src.real_at(var, &x, carrier, sim.contact_ahead(k * h, &x))
    };
    Ok((-3.0 * at(0.0) + 4.0 * at(1.0) - at(2.0)) / (2.0 * h))
}

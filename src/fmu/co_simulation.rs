//! The caster wheel in Co-Simulation: the step (a [`Simulation`] advanced to the communication point, logging
//! its events), the input derivatives, and the output derivatives.

use fmi_runtime::logger::Category;
use fmi_runtime::{CoSimulation, Log, Problem, StepEnd};

use super::adapter::{real_var, CasterWheel};
use super::derivatives::sensitivity;
use super::variables::*;
use crate::simulation::{Event, Simulation};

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
    /// The rate holds for the next step only (see [`Model::do_step`]): without a new one an input is held.
    fn set_input_derivative(&mut self, vr: u32, value: f64) {
        let Some(i) = RealVar::from_vr(vr).and_then(input_index) else {
            return;
        };
        match self.phase.simulation_mut() {
            Some(sim) => {
                let (carrier, rate) = (sim.carrier(), sim.carrier_rate().with_input(i, value));
                sim.set_carrier(carrier, rate);
            }
            None => self.rate = self.rate.with_input(i, value),
        }
    }

    /// d/dt of an output at the communication point (the runtime has checked that `vr` is one): its sensitivity
    /// times the state derivative plus times the input rates.
    fn output_derivative(&self, vr: u32) -> Result<f64, Problem> {
        let var = real_var(vr)?;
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
        if super::adapter::PANIC_NEXT.with(|p| p.replace(false)) {
            panic!("provoked by a test");
        }
        let Some(sim) = self.phase.simulation_mut() else {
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
        self.phase
            .simulation_mut()
            .is_some_and(Simulation::complete_event)
    }
}

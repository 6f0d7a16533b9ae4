//! The byte form of a run ([`crate::snapshot`]): a restored run continues exactly as the saved one would have.

use super::*;
use crate::snapshot::{persist_fields, Persist, Reader, SnapshotError, Writer};

persist_fields!(Event {
    time,
    surface,
    from,
    to,
    state
});

persist_fields!(Disarmed { surface, side });

persist_fields!(LoadRamp {
    settings,
    f_z,
    rate,
    at,
    lifted
});

impl Persist for SimError {
    fn save(&self, w: &mut Writer) {
        match *self {
            SimError::LeftDomain {
                time,
                state,
                ql_limit,
            } => {
                w.put_u8(0);
                time.save(w);
                state.save(w);
                ql_limit.save(w);
            }
            SimError::Stalled { time, h } => {
                w.put_u8(1);
                time.save(w);
                h.save(w);
            }
            SimError::Chattering { time } => {
                w.put_u8(2);
                time.save(w);
            }
            SimError::OutsideNewDomain { time, ql, ql_limit } => {
                w.put_u8(4);
                time.save(w);
                ql.save(w);
                ql_limit.save(w);
            }
            SimError::RollingBackwards { time, state, u } => {
                w.put_u8(3);
                time.save(w);
                state.save(w);
                u.save(w);
            }
        }
    }
    fn load(r: &mut Reader) -> Result<SimError, SnapshotError> {
        match r.u8("a simulation error")? {
            0 => Ok(SimError::LeftDomain {
                time: f64::load(r)?,
                state: State::load(r)?,
                ql_limit: f64::load(r)?,
            }),
            1 => Ok(SimError::Stalled {
                time: f64::load(r)?,
                h: f64::load(r)?,
            }),
            2 => Ok(SimError::Chattering {
                time: f64::load(r)?,
            }),
            3 => Ok(SimError::RollingBackwards {
                time: f64::load(r)?,
                state: State::load(r)?,
                u: f64::load(r)?,
            }),
            4 => Ok(SimError::OutsideNewDomain {
                time: f64::load(r)?,
                ql: f64::load(r)?,
                ql_limit: f64::load(r)?,
            }),
            v => Err(SnapshotError::BadValue {
                what: "a simulation error",
                value: v.into(),
            }),
        }
    }
}

impl Simulation {
    /// Whether a restored simulation is one that [`Simulation::new`] and stepping can produce: valid parameters,
    /// finite speed, time and state, a sound integrator. Names what is not.
    pub fn check_restored(&self) -> Result<(), String> {
        self.dynamics
            .params
            .validate()
            .map_err(|e| format!("the simulation's parameters: {e}"))?;
        let inputs = self
            .carrier
            .as_array()
            .into_iter()
            .chain(self.carrier_rate().as_array());
        if !inputs.chain([self.inputs_at]).all(f64::is_finite)
            || !self.time.is_finite()
            || !self.state.iter().all(|x| x.is_finite())
        {
            return Err("the simulation's speed, time or state is not finite".to_owned());
        }
        // Stepping never leaves a state outside the domain: a failed step keeps the last valid one, and the
        // integrator's own position is the end of an accepted step or a point located inside one.
        if !self.dynamics.ql_in_domain(self.integrator.y()[QL]) {
            return Err(format!(
                "the integrator's qL = {} is outside the model's domain",
                self.integrator.y()[QL]
            ));
        }
        if !self.dynamics.ql_in_domain(self.state[QL]) {
            return Err(format!(
                "qL = {} is outside the model's domain",
                self.state[QL]
            ));
        }
        // A disarmed surface is one of the three, with q_L on one side of it; anything else could make the event
        // search find the same crossing again at the same time, forever.
        if self.disarmed.is_some_and(|d| d.side.abs() != 1.0) {
            return Err("the disarmed surface has no side".to_owned());
        }
        // A load ramp gives the model at the communication time.
        if let Some(ramp) = &self.ramp {
            if !ramp.is_sound() || ramp.dynamics(self.time) != self.dynamics {
                return Err(
                    "the load ramp does not give the model at the communication time".to_owned(),
                );
            }
        }
        if self.chatter.0.is_nan() {
            return Err("the last crossing's time is NaN".to_owned());
        }
        // A deferred crossing is where the integrator restarted, ahead of the communication time, into the region
        // it integrates with.
        if let Some(e) = self.deferred {
            let consistent = e.time == self.integrator.t()
                && e.time > self.time
                && e.to == self.active_region
                && e.state.iter().all(|x| x.is_finite());
            if !consistent {
                return Err(format!(
                    "the crossing deferred to t = {} does not belong to the integrator at t = {}",
                    e.time,
                    self.integrator.t()
                ));
            }
        }
        self.integrator.soundness()?;
        // The integrator is at the communication time or ahead of it by one step whose dense output covers it.
        let t = self.integrator.t();
        let covered = self
            .integrator
            .dense()
            .is_some_and(|d| d.t_start() <= self.time && self.time <= d.t_end() && d.t_end() == t);
        if t < self.time || (t > self.time && !covered) {
            return Err(format!(
                "the integrator is at t = {t}, which does not cover the communication time {}",
                self.time
            ));
        }
        if !self.budget.is_sound() {
            return Err("the step budget holds a value that no run produces".to_owned());
        }
        self.monitor.check_restored()
    }
}

persist_fields!(StepBudget { credit, at });

// The whole simulation, integrator included: a restored one continues exactly as the saved one would have.
persist_fields!(Simulation {
    dynamics,
    carrier,
    rate,
    inputs_at,
    active_region,
    dense_region,
    integrator,
    disarmed,
    domain_exit,
    time,
    state,
    state_region,
    events,
    replaced,
    retuned,
    ramp,
    deferred,
    chatter,
    monitor,
    budget,
});

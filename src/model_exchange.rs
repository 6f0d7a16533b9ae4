//! The model as a Model Exchange importer integrates it: the importer owns time and the continuous state
//! (ψ, Ω, q_L); the tyre region is a discrete state that changes only at events, so that between events the
//! derivatives are the smooth right-hand side of one region's polynomial (paper eqs. 1, 4, 5, 6).

use crate::dynamics::{Dynamics, State, QL};
use crate::params::Parameters;
use crate::snapshot::{Persist, Reader, SnapshotError, Writer};
use crate::tyre::{switching_functions, Region};

/// What the importer sees of the model between `fmi2ExitInitializationMode` and `fmi2Terminate`.
#[derive(Clone, Copy, Debug)]
pub struct ContinuousModel {
    dynamics: Dynamics,
    /// Towing speed V, m/s.
    pub speed: f64,
    /// Time set by the importer, s.
    pub time: f64,
    /// Continuous state set by the importer.
    pub state: State,
    region: Region,
    events: u64,
}

impl ContinuousModel {
    /// The model at `time` in `state`, for validated parameters; the region is the one that contains q_L.
    pub fn new(params: Parameters, speed: f64, state: State, time: f64) -> ContinuousModel {
        let dynamics = Dynamics::new(params);
        let region = Region::of(state[QL], dynamics.tyre.q_crit);
        ContinuousModel {
            dynamics,
            speed,
            time,
            state,
            region,
            events: 0,
        }
    }

    /// The equations.
    pub fn dynamics(&self) -> &Dynamics {
        &self.dynamics
    }

    /// The active region (the discrete state).
    pub fn region(&self) -> Region {
        self.region
    }

    /// Region changes so far.
    pub fn event_count(&self) -> u64 {
        self.events
    }

    /// dx/dt with the active region's polynomial, even where q_L has crossed its boundary (eqs. 1, 4).
    pub fn derivatives(&self) -> State {
        self.dynamics.rhs(self.region, self.speed, &self.state)
    }

    /// The event indicators q_L, q_L − q_crit, q_L + q_crit: a sign change of one is a region change.
    pub fn event_indicators(&self) -> [f64; 3] {
        switching_functions(self.state[QL], self.dynamics.tyre.q_crit)
    }

    /// At an event: the region becomes the one that contains q_L. Returns the change, if there is one.
    pub fn update_region(&mut self) -> Option<(Region, Region)> {
        let new = Region::of(self.state[QL], self.dynamics.tyre.q_crit);
        let old = std::mem::replace(&mut self.region, new);
        (new != old).then(|| {
            self.events += 1;
            (old, new)
        })
    }

    /// Whether the state has left the model's domain (|q_L| beyond [`Dynamics::ql_limit`], or not finite).
    pub fn outside_domain(&self) -> bool {
        !self.state.iter().all(|x| x.is_finite()) || !self.dynamics.ql_in_domain(self.state[QL])
    }
}

impl Persist for ContinuousModel {
    fn save(&self, w: &mut Writer) {
        self.dynamics.params.save(w);
        self.speed.save(w);
        self.time.save(w);
        self.state.save(w);
        self.region.save(w);
        self.events.save(w);
    }
    fn load(r: &mut Reader) -> Result<ContinuousModel, SnapshotError> {
        Ok(ContinuousModel {
            dynamics: Dynamics::new(Parameters::load(r)?),
            speed: f64::load(r)?,
            time: f64::load(r)?,
            state: State::load(r)?,
            region: Region::load(r)?,
            events: u64::load(r)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_region_changes_only_when_asked_and_derivatives_stay_on_the_old_polynomial_until_then() {
        let p = Parameters::default();
        let mut m = ContinuousModel::new(p, 1.0, State::new(0.01, 0.0, 1e-3), 0.0);
        assert_eq!(m.region(), Region::AdhesionPos);
        m.state[QL] = -1e-3;
        let before = m.derivatives();
        assert_eq!(before, m.dynamics().rhs(Region::AdhesionPos, 1.0, &m.state));
        assert!(m.event_indicators()[0] < 0.0);
        assert_eq!(
            m.update_region(),
            Some((Region::AdhesionPos, Region::AdhesionNeg))
        );
        assert_eq!(m.update_region(), None);
        assert_eq!(m.event_count(), 1);
        // Two crossings the importer did not see leave q_L on the same side: nothing to change.
        m.state[QL] = -2e-3;
        assert_eq!(m.update_region(), None);
    }
}

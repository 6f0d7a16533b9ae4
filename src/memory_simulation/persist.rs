//! The byte form of a run with the memory tyre ([`crate::snapshot`]), and the check that a restored one is one
//! that stepping produces.

use super::*;
use crate::snapshot::{persist_fields, Persist, Reader, SnapshotError, Writer};

impl MemorySimulation {
    /// Whether a restored run is one that [`MemorySimulation::new`] and stepping can produce: valid parameters,
    /// a tyre of them, finite inputs, time and yaw, a sound patch whose loads are the ones held. Names what is
    /// not.
    pub fn check_restored(&self) -> Result<(), String> {
        let p = &self.dynamics.params;
        p.validate()
            .map_err(|e| format!("the simulation's parameters: {e}"))?;
        let b = &self.brush;
        let (lo, hi) = crate::params::PATCH_CELLS_RANGE;
        let cells_ok = (lo as usize..=hi as usize).contains(&b.cells);
        if !(cells_ok
            && b.a == p.a
            && b.k > 0.0
            && b.k.is_finite()
            && b.q_peak > 0.0
            && b.q_peak.is_finite())
        {
            return Err(format!(
                "the memory tyre (k = {}, a = {}, q_peak = {}, {} cells) is not one of the parameters (a = {})",
                b.k, b.a, b.q_peak, b.cells, p.a
            ));
        }
        let values = self
            .carrier
            .as_array()
            .into_iter()
            .chain(self.rate.as_array())
            .chain([self.inputs_at, self.time, self.pin[0], self.pin[1]])
            .chain(self.state.iter().copied())
            .chain(self.hopf.0.get().into_iter().flat_map(|h| [h.0, h.1]));
        if !values.into_iter().all(f64::is_finite) || self.state[2] != 0.0 {
            return Err(
                "the simulation's inputs, time, pin or yaw are not finite (or qL is not 0)"
                    .to_owned(),
            );
        }
        self.patch
            .check(b)
            .map_err(|e| format!("the memory tyre's patch: {e}"))?;
        if self.patch.pose() != pose_at(p, self.pin, self.state[PSI]) {
            return Err("the memory tyre's patch is not at the wheel's pose".to_owned());
        }
        if self.patch.loads(b, self.patch.pose()) != self.now {
            return Err("the memory tyre's loads are not its patch's".to_owned());
        }
        if !self.budget.is_sound() {
            return Err("the step budget holds a value that no run produces".to_owned());
        }
        self.monitor.check_restored()
    }
}

/// As an optional pair: computed or not yet.
impl Persist for Hopf {
    fn save(&self, w: &mut Writer) {
        self.0.get().copied().save(w);
    }
    fn load(r: &mut Reader) -> Result<Hopf, SnapshotError> {
        let cell = std::cell::OnceCell::new();
        if let Some(h) = Option::<(f64, f64)>::load(r)? {
            let _ = cell.set(h);
        }
        Ok(Hopf(cell))
    }
}

persist_fields!(MemorySimulation {
    dynamics,
    brush,
    carrier,
    rate,
    inputs_at,
    time,
    state,
    pin,
    patch,
    now,
    monitor,
    budget,
    steps,
    hopf,
});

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
            .chain([self.inputs_at, self.time, self.t_int])
            .chain(self.pin.into_iter().chain(self.pin_now))
            .chain(
                self.state
                    .iter()
                    .chain(&self.x_int)
                    .chain(&self.f_int)
                    .copied(),
            )
            .chain(self.hopf.0.get().into_iter().flat_map(|h| [h.0, h.1]));
        if !values.into_iter().all(f64::is_finite) || self.state[2] != 0.0 || self.x_int[2] != 0.0 {
            return Err(
                "the simulation's inputs, time, pin or yaw are not finite (or qL is not 0)"
                    .to_owned(),
            );
        }
        // A lifted wheel's patch is not advanced (it is laid again at the touch-down): sound, at no pose.
        let checked =
            |patch: &Patch, pin: [f64; 2], psi: f64, what: &str| -> Result<PatchLoads, String> {
                patch
                    .check(b)
                    .map_err(|e| format!("the memory tyre's patch {what}: {e}"))?;
                let pose = pose_at(p, pin, psi);
                if self.lifted {
                    return Ok(PatchLoads::default());
                }
                if patch.pose() != pose {
                    return Err(format!(
                        "the memory tyre's patch {what} is not at the wheel's pose"
                    ));
                }
                Ok(patch.loads(b, pose))
            };
        if checked(&self.patch, self.pin, self.x_int[PSI], "at the integrator")? != self.loads_int {
            return Err("the memory tyre's loads are not its patch's".to_owned());
        }
        match &self.behind {
            Some(behind) => {
                checked(&behind.patch, behind.pin, behind.x[PSI], "behind")?;
                if self.patch_loads(&behind.patch, self.pin_now, self.state[PSI]) != self.now {
                    return Err("the memory tyre's loads are not its patch's".to_owned());
                }
                let inside = behind.t <= self.time && self.time < self.t_int;
                if !inside
                    || !behind
                        .x
                        .iter()
                        .chain(&behind.f)
                        .chain(&behind.pin)
                        .chain(&[behind.t])
                        .all(|v| v.is_finite())
                {
                    return Err(format!(
                        "the step behind the integrator (from t = {} to {}) does not hold the communication time {}",
                        behind.t, self.t_int, self.time
                    ));
                }
            }
            None => {
                if self.t_int != self.time || self.x_int != self.state || self.loads_int != self.now
                {
                    return Err(
                        "the integrator is not at the communication time, and no step is behind it"
                            .to_owned(),
                    );
                }
            }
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

persist_fields!(Behind {
    t,
    x,
    f,
    pin,
    patch
});

persist_fields!(MemorySimulation {
    dynamics,
    brush,
    carrier,
    rate,
    inputs_at,
    time,
    state,
    pin_now,
    now,
    t_int,
    x_int,
    f_int,
    pin,
    patch,
    loads_int,
    behind,
    monitor,
    budget,
    steps,
    hopf,
    lifted,
});

//! The caster wheel's part of an FMU state: every field in one list (`persist_fields!`), and the check that a
//! restored model is one an instance of the interface and state could hold.

use fmi_runtime::{FmuKind, ModelState};

use super::adapter::{CasterWheel, Phase, Setup};
use super::variables::*;
use crate::params::Settings;
use crate::snapshot::{persist_fields, save_optional, Persist, Reader, SnapshotError, Writer};

impl CasterWheel {
    /// Whether the fields fit together as in an instance that was saved: start values that `fmi2SetReal`
    /// would accept, and after initialization exactly the model of the interface, sound.
    pub(super) fn check(&self, kind: FmuKind, state: ModelState) -> Result<(), String> {
        let Setup {
            settings,
            x0,
            carrier,
            load,
        } = &self.setup;
        for which in Parameter::ALL {
            let value = parameter(settings, which);
            Settings::check_one(|s| *parameter_mut(s, which) = value)
                .map_err(|e| format!("the start value {} = {value}: {}", which.name(), e.rule))?;
        }
        let inputs = carrier.as_array().into_iter().chain(self.rate.as_array());
        if !(x0.iter().all(|x| x.is_finite())
            && inputs
                .chain([self.start, *load, self.load_rate])
                .all(f64::is_finite))
        {
            return Err("a start value is not finite".to_owned());
        }
        // Only the interface's own model, present exactly after initialization (in the error state either way).
        let models = (
            self.phase.simulation().is_some() || self.phase.memory().is_some(),
            self.phase.exchange().is_some(),
        );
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
        if let Some(sim) = self.phase.simulation() {
            sim.check_restored()?;
            // A load ramp lives inside a step (the rate is the instance's until then).
            if sim.load_ramp().is_some() {
                return Err("the simulation holds a load ramp between steps".to_owned());
            }
        }
        // The run is the tyre's that the settings choose, resolved as they set it.
        let memory_chosen = settings.tyre_input == crate::params::TyreInput::Memory;
        if let Some(sim) = self.phase.memory() {
            sim.check_restored()?;
            // The brush at the load in force (a lifted wheel keeps the one it left the ground with).
            let lifted = settings.load_law().lifted(*load);
            let at_load = settings.at_load(&settings.load_law(), *load);
            let brush_ok = lifted || *sim.brush() == at_load.memory_brush();
            if !memory_chosen || !brush_ok || sim.is_lifted() != lifted {
                return Err(
                    "the memory tyre's run does not belong to the settings (tyre_input, C_alpha, F_slide, a, \
                     patch_cells, F_z, the wheel lifted or not)"
                        .to_owned(),
                );
            }
        }
        if memory_chosen && self.phase.simulation().is_some() {
            return Err("tyre_input = 2 with the other tyres' simulation".to_owned());
        }
        if let Some(me) = self.phase.exchange() {
            me.check_restored()?;
        }
        Ok(())
    }
}

persist_fields!(Setup {
    settings,
    x0,
    carrier,
    load
});
persist_fields!(CasterWheel {
    setup,
    rate,
    load_rate,
    start,
    phase,
    derivative_calls
});

/// As the three models' options, one of which at most is there.
impl Persist for Phase {
    fn save(&self, w: &mut Writer) {
        // Each model as an optional value (none before initialization), without copying it.
        save_optional(self.simulation(), w);
        save_optional(self.memory(), w);
        save_optional(self.exchange(), w);
    }

    fn load(r: &mut Reader) -> Result<Phase, SnapshotError> {
        match (Option::load(r)?, Option::load(r)?, Option::load(r)?) {
            (None, None, None) => Ok(Phase::Setup),
            (Some(sim), None, None) => Ok(Phase::CoSimulation(sim)),
            (None, Some(sim), None) => Ok(Phase::Memory(sim)),
            (None, None, Some(me)) => Ok(Phase::ModelExchange(me)),
            _ => Err(SnapshotError::BadValue {
                what: "more than one model",
                value: 2,
            }),
        }
    }
}

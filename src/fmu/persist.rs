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
        } = &self.setup;
        for which in Parameter::ALL {
            let value = parameter(settings, which);
            Settings::check_one(|s| *parameter_mut(s, which) = value)
                .map_err(|e| format!("the start value {} = {value}: {}", which.name(), e.rule))?;
        }
        let inputs = carrier.as_array().into_iter().chain(self.rate.as_array());
        if !(x0.iter().all(|x| x.is_finite()) && inputs.chain([self.start]).all(f64::is_finite)) {
            return Err("a start value is not finite".to_owned());
        }
        // Only the interface's own model, present exactly after initialization (in the error state either way).
        let models = (
            self.phase.simulation().is_some(),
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
    carrier
});
persist_fields!(CasterWheel {
    setup,
    rate,
    start,
    phase,
    derivative_calls
});

/// As the two models' options, one of which at most is there.
impl Persist for Phase {
    fn save(&self, w: &mut Writer) {
        // The model of each interface as an optional value (none before initialization), without copying it.
        save_optional(self.simulation(), w);
        save_optional(self.exchange(), w);
    }

    fn load(r: &mut Reader) -> Result<Phase, SnapshotError> {
        match (Option::load(r)?, Option::load(r)?) {
            (None, None) => Ok(Phase::Setup),
            (Some(sim), None) => Ok(Phase::CoSimulation(sim)),
            (None, Some(me)) => Ok(Phase::ModelExchange(me)),
            (Some(_), Some(_)) => Err(SnapshotError::BadValue {
                what: "the models of both interfaces",
                value: 2,
            }),
        }
    }
}

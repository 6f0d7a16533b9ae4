//! Saving an instance into an FMU state and restoring one: what an instance may take back ([`Instance::admits`]).
//! The bytes of a saved state are [`crate::saved`]'s.

use super::{EventOptions, Instance, Saved};
use crate::model::Model;
use crate::problem::Problem;

impl<M: Model + Clone> Instance<M> {
    /// `fmi2GetFMUstate`: a copy of everything the model is.
    pub fn save_state(&self) -> Saved<M> {
        self.save_state_with(EventOptions::default())
    }

    /// [`Instance::save_state`] for an FMI 3.0 instance created with `options`.
    pub fn save_state_with(&self, options: EventOptions) -> Saved<M> {
        Saved {
            kind: self.kind,
            standard: self.dialect.standard,
            options,
            state: self.state,
            experiment: self.experiment,
            model: self.model.clone(),
        }
    }

    /// `fmi2SetFMUstate`: the instance becomes exactly what it was when `saved` was taken.
    pub fn restore_state(&mut self, saved: &Saved<M>) -> Result<(), Problem> {
        self.restore_state_with(saved, EventOptions::default())
    }

    /// [`Instance::restore_state`] into an FMI 3.0 instance created with `options`.
    pub fn restore_state_with(
        &mut self,
        saved: &Saved<M>,
        options: EventOptions,
    ) -> Result<(), Problem> {
        self.admits(saved, options)?;
        self.state = saved.state;
        self.experiment = saved.experiment;
        self.model = saved.model.clone();
        Ok(())
    }
}

impl<M> Instance<M> {
    /// Whether this instance, created with `options`, can be in the state `saved` was taken in: the same
    /// interface and standard, and Event Mode only where the instance has one. A state of an instance with
    /// `eventModeUsed` may be in Event Mode or hold an event a step returned at, which only Event Mode handles, so
    /// it is refused by an instance without; the reverse is fine, since such an instance's states are states of
    /// one with Event Mode too.
    pub fn admits(&self, saved: &Saved<M>, options: EventOptions) -> Result<(), Problem> {
        if saved.kind != self.kind {
            return Err(Problem::error(format!(
                "the FMU state was taken from a {:?} instance; this one is {:?}",
                saved.kind, self.kind
            )));
        }
        if saved.standard != self.dialect.standard {
            return Err(Problem::error(format!(
                "the FMU state was taken from an instance of {}; this one is an instance of {}",
                saved.standard, self.dialect.standard
            )));
        }
        if saved.options.event_mode_used && !options.event_mode_used {
            return Err(Problem::error(format!(
                "the FMU state was taken from an instance created with eventModeUsed = true (in state {}); this \
                 one was created with eventModeUsed = false and has no Event Mode to handle its events in",
                saved.state
            )));
        }
        Ok(())
    }
}

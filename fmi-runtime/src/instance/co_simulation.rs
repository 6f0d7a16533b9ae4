//! The Co-Simulation step, and the events a step of FMI 3.0 may end at.

use super::{Instance, TIME_TOLERANCE};
use crate::model::{CoSimulation, Model, StepEnd};
use crate::problem::Problem;
use crate::state_machine::ModelState;

impl<M: Model> Instance<M> {
    /// `fmi2DoStep` and `fmi3DoStep`: checks the step against the FMU's time and the stop time, then lets the
    /// model integrate; `stop` decides at each event inside the step whether the step returns there (FMI 3.0's
    /// early return; FMI 2.0 passes a policy that never stops).
    #[inline]
    pub fn do_step<S: FnMut(f64) -> bool>(
        &mut self,
        tc: f64,
        h: f64,
        stop: S,
    ) -> Result<StepEnd, Problem>
    where
        M: CoSimulation,
    {
        let dialect = self.dialect;
        self.trace(|| {
            format!(
                "{}(currentCommunicationPoint = {tc}, communicationStepSize = {h})",
                dialect.do_step
            )
        });
        if !(h.is_finite() && h > 0.0) {
            return Err(Problem::error(format!(
                "communicationStepSize = {h} refused: it must be finite and > 0"
            )));
        }
        let now = self.model.time();
        if !tc.is_finite() || (tc - now).abs() > TIME_TOLERANCE * now.abs().max(1.0) {
            return Err(Problem::error(format!(
                "currentCommunicationPoint = {tc} refused: the FMU is at t = {now}; a step must start where the \
                 last one ended"
            )));
        }
        let target = tc + h;
        if let Some(stop) = self.experiment.stop {
            if target > stop + TIME_TOLERANCE * stop.abs().max(1.0) {
                return Err(Problem::error(format!(
                    "step to t = {target} refused: it goes past stopTime = {stop} of {}",
                    dialect.stop_time_from
                )));
            }
        }
        // A communication point a few ulps ahead of the FMU's time can make tc + h fall behind it.
        self.model
            .do_step(target.max(now), &self.logger, stop)
            .map_err(|problem| {
                self.state = ModelState::StepFailed;
                Problem {
                    message: format!(
                        "step from t = {tc} to {target} discarded: {}. The outputs hold the last valid state, at \
                         t = {} ({}); {} is true",
                        problem.message,
                        self.model.time(),
                        dialect.last_successful_time,
                        dialect.terminated,
                    ),
                    ..problem
                }
            })
    }

    /// `fmi2EnterEventMode` (and FMI 3.0's, also in Co-Simulation).
    pub fn enter_event_mode(&mut self) -> Result<(), Problem> {
        self.state = ModelState::EventMode;
        Ok(())
    }

    /// FMI 3.0's `fmi3EnterStepMode` (Co-Simulation): the discrete states of an event the last step returned at
    /// take their values after it. Returns whether any changed.
    pub fn complete_event(&mut self) -> bool
    where
        M: CoSimulation,
    {
        self.model.complete_event()
    }

    /// FMI 3.0's `fmi3EnterStepMode` (Co-Simulation).
    pub fn enter_step_mode(&mut self) {
        self.state = ModelState::StepComplete;
    }
}

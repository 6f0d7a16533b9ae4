//! Model Exchange: the time, the continuous states, their derivatives and nominals, the event indicators and the
//! event iteration.

use super::Instance;
use crate::model::{Model, ModelExchange};
use crate::problem::Problem;
use crate::state_machine::ModelState;

impl<M: Model> Instance<M> {
    /// `fmi2NewDiscreteStates`: returns whether the simulation must end.
    pub fn new_discrete_states(&mut self) -> Result<bool, Problem>
    where
        M: ModelExchange,
    {
        self.model.update_discrete_states(&self.logger)
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), Problem> {
        self.state = ModelState::ContinuousTimeMode;
        Ok(())
    }

    /// `fmi2CompletedIntegratorStep`: no step event is ever needed; returns terminateSimulation.
    pub fn completed_integrator_step(&mut self) -> Result<bool, Problem>
    where
        M: ModelExchange,
    {
        self.model.completed_integrator_step(&self.logger)
    }

    /// `fmi2SetTime`.
    pub fn set_time(&mut self, time: f64) -> Result<(), Problem>
    where
        M: ModelExchange,
    {
        if !time.is_finite() {
            return Err(Problem::error(format!(
                "time = {time} refused: it must be finite"
            )));
        }
        self.model.set_time(time)
    }

    fn check_length(what: &str, n: usize, want: usize) -> Result<(), Problem> {
        if n == want {
            Ok(())
        } else {
            Err(Problem::error(format!(
                "{what} = {n} refused: the model has {want}"
            )))
        }
    }

    /// `fmi2SetContinuousStates`.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), Problem>
    where
        M: ModelExchange,
    {
        Self::check_length("nx", x.len(), M::DESCRIPTION.states)?;
        self.model.set_continuous_states(x)
    }

    /// `fmi2GetContinuousStates`.
    pub fn get_continuous_states(&self, x: &mut [f64]) -> Result<(), Problem>
    where
        M: ModelExchange,
    {
        Self::check_length("nx", x.len(), M::DESCRIPTION.states)?;
        self.model.continuous_states(self.state, x)
    }

    /// `fmi2GetDerivatives`.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), Problem>
    where
        M: ModelExchange,
    {
        Self::check_length("nx", dx.len(), M::DESCRIPTION.states)?;
        self.model.derivatives(self.state, dx)
    }

    /// `fmi2GetEventIndicators`.
    pub fn get_event_indicators(&self, z: &mut [f64]) -> Result<(), Problem> {
        Self::check_length("ni", z.len(), M::DESCRIPTION.event_indicators)?;
        self.model.event_indicators(self.state, z)
    }

    /// `fmi2GetNominalsOfContinuousStates`.
    pub fn get_nominals(&self, nominals: &mut [f64]) -> Result<(), Problem>
    where
        M: ModelExchange,
    {
        Self::check_length("nx", nominals.len(), M::DESCRIPTION.states)?;
        self.model.nominals(nominals);
        Ok(())
    }
}

//! The caster wheel in Model Exchange: the importer integrates [`ContinuousModel`], whose region changes only in
//! Event Mode; the domain limit ends the simulation.

use std::borrow::Cow;

use fmi_runtime::logger::Category;
use fmi_runtime::{Log, ModelExchange, ModelState, Problem};

use super::adapter::CasterWheel;
use super::variables::RealVar;
use crate::dynamics::{State, QL};
use crate::model_exchange::ContinuousModel;
use crate::simulation::NOMINALS;

impl CasterWheel {
    /// The continuous model the importer integrates; in Initialization Mode, the one the start values give
    /// (x0 and the region are known there, so states, derivatives and indicators can be read).
    pub(super) fn continuous(
        &self,
        state: ModelState,
    ) -> Result<Cow<'_, ContinuousModel>, Problem> {
        if let Some(me) = self.phase.exchange() {
            return Ok(Cow::Borrowed(me));
        }
        if state == ModelState::InitializationMode {
            let s = &self.setup;
            return Ok(Cow::Owned(ContinuousModel::new(
                s.settings.resolved(),
                s.carrier,
                s.x0,
                self.start,
            )));
        }
        Err(Problem::error(
            "the model is not initialized yet (call EnterInitializationMode)",
        ))
    }

    fn continuous_mut(&mut self) -> Result<&mut ContinuousModel, Problem> {
        self.phase.exchange_mut().ok_or_else(|| {
            Problem::error("the model is not initialized yet (call ExitInitializationMode)")
        })
    }

    /// Logs and reports a state at or outside the model's domain limit (terminateSimulation for the importer).
    fn check_domain<L: Log>(&self, log: &L) -> bool {
        let Some(me) = self.phase.exchange() else {
            return false;
        };
        let outside = me.at_domain_limit();
        if outside && me.rolling_backwards() {
            log.log(
                Category::Warning,
                &format!(
                    "t = {}: the wheel's rolling speed u = V cos(psi) + V_y sin(psi) = {} m/s reached 0: it would \
                     roll backwards, outside the stretched-string tyre model; terminateSimulation is set",
                    me.time,
                    me.rolling_speed()
                ),
            );
        } else if outside {
            log.log(
                Category::Warning,
                &format!(
                    "t = {}: qL = {} reached the limit of the model's domain (|qL| < {} m, 100 relaxation lengths: \
                     the finite-time blow-up of eq. (4)); terminateSimulation is set",
                    me.time,
                    me.state[QL],
                    me.dynamics().ql_limit()
                ),
            );
        }
        outside
    }
}

impl ModelExchange for CasterWheel {
    fn set_time(&mut self, time: f64) -> Result<(), Problem> {
        self.continuous_mut()?.time = time;
        Ok(())
    }

    fn continuous_states(&self, state: ModelState, x: &mut [f64]) -> Result<(), Problem> {
        x.copy_from_slice(self.continuous(state)?.state.as_slice());
        Ok(())
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), Problem> {
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            let name = [RealVar::psi, RealVar::Omega, RealVar::qL][i].name();
            return Err(Problem::error(format!(
                "{name} = {} refused: the state must be finite",
                x[i]
            )));
        }
        self.continuous_mut()?.state = State::from_column_slice(x);
        Ok(())
    }

    fn derivatives(&mut self, state: ModelState, dx: &mut [f64]) -> Result<(), Problem> {
        self.derivative_calls += 1;
        dx.copy_from_slice(self.continuous(state)?.derivatives().as_slice());
        Ok(())
    }

    /// The scales of [`NOMINALS`], which the FMU's own error control uses too (a shimmy reaches about 0.1 rad,
    /// 1 rad/s and 0.01 m), so that an importer's absolute tolerance means the same for all three states.
    fn nominals(&self, nominals: &mut [f64]) {
        nominals.copy_from_slice(&NOMINALS);
    }

    /// The region becomes the one q_L is in; the simulation must end where the state reached the domain limit.
    fn update_discrete_states<L: Log>(&mut self, log: &L) -> Result<bool, Problem> {
        let me = self
            .phase
            .exchange_mut()
            .ok_or_else(|| Problem::error("the model is not initialized"))?;
        let change = me.update_region();
        me.observe();
        if let Some((from, to)) = change {
            if log.enabled(Category::Events) {
                log.log(
                    Category::Events,
                    &format!(
                        "t = {:.15} s: regime {} -> {} (qL = {:.6e} m)",
                        me.time,
                        from.code(),
                        to.code(),
                        me.state[QL]
                    ),
                );
            }
        }
        Ok(self.check_domain(log))
    }

    fn completed_integrator_step<L: Log>(&mut self, log: &L) -> Result<bool, Problem> {
        self.continuous_mut()?.observe();
        Ok(self.check_domain(log))
    }
}

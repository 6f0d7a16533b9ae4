//! The tyre's vertical load changing inside a step: the master's input derivative of F_z (FMI 2.0's
//! `fmi2SetRealInputDerivatives`), so that the tyre at every instant is the one at the load then and the switching
//! surfaces |q_L| = q_crit(F_z(t)) move in the step (docs/load.md, "The load inside a step").

use crate::dynamics::Dynamics;
use crate::params::Settings;

/// The load from a communication point on, F_z(t) = F_z + Ḟ_z (t − t_0), on one side of the lift threshold
/// ([`tyre::load::LIFT_FRACTION`] of the nominal load): the crossing of the threshold, where the wheel lifts or
/// touches down, is an event in time ([`LoadRamp::switch_time`]), and the run switches to [`LoadRamp::switched`]
/// there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadRamp {
    /// The settings the tyre follows its load by ([`Settings::resolved_at`]).
    pub(super) settings: Settings,
    /// F_z at `at`, N.
    pub(super) f_z: f64,
    /// dF_z/dt, N/s.
    pub(super) rate: f64,
    /// The time the load and its rate were given at, s.
    pub(super) at: f64,
    /// The side of the lift threshold the run is on.
    pub(super) lifted: bool,
}

impl LoadRamp {
    /// The load `f_z` at `at`, changing at `rate` (N/s), with the settings' load law.
    pub fn new(settings: Settings, f_z: f64, rate: f64, at: f64) -> LoadRamp {
        LoadRamp {
            settings,
            f_z,
            rate,
            at,
            lifted: settings.load_law().lifted(f_z),
        }
    }

    /// dF_z/dt, N/s.
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// F_z at time `t`, N.
    pub fn load(&self, t: f64) -> f64 {
        self.f_z + self.rate * (t - self.at)
    }

    /// The load below which the wheel is off the ground, N.
    fn threshold(&self) -> f64 {
        tyre::load::LIFT_FRACTION * self.settings.f_z0
    }

    /// The model at time `t` on this ramp's side of the threshold: the tyre at the load then, held at the threshold
    /// past it (where only a step that ends on the crossing samples it), or lifted.
    pub fn dynamics(&self, t: f64) -> Dynamics {
        if self.lifted {
            // A lifted wheel's parameters are the nominal ones, whatever the load, as [`Settings::resolved_at`]'s.
            return Dynamics::new(self.settings.resolved()).with_lifted(true);
        }
        let loaded = self
            .settings
            .resolved_at(self.load(t).max(self.threshold()));
        Dynamics::new(loaded.params).with_lifted(loaded.lifted)
    }

    /// When the load crosses the lift threshold from this ramp's side, if it heads there: the wheel lifts
    /// (falling) or touches down (rising).
    pub fn switch_time(&self) -> Option<f64> {
        let heading = if self.lifted {
            self.rate > 0.0
        } else {
            self.rate < 0.0
        };
        heading.then(|| self.at + (self.threshold() - self.f_z) / self.rate)
    }

    /// The ramp on the other side of the threshold, from its crossing on.
    pub fn switched(self) -> LoadRamp {
        LoadRamp {
            lifted: !self.lifted,
            ..self
        }
    }

    /// Whether the ramp is one [`LoadRamp::new`] gives for finite values.
    pub(super) fn is_sound(&self) -> bool {
        [self.f_z, self.rate, self.at].iter().all(|x| x.is_finite())
    }
}

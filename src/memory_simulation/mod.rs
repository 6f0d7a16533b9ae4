//! The caster wheel in time with the brush tyre with contact memory (`tyre_input` = 2, docs/memory.md): what
//! `fmi2DoStep` and `fmi3DoStep` call for that tyre.
//!
//! The state is the yaw (ψ, Ω), the king pin's ground position J (the integral of the carrier's velocity
//! inputs, from J = 0 at the start) and the contact patch ([`Patch`]): the bristles' tips on the ground. The
//! patch's loads are a continuous function of the wheel's pose P = J − l e_t, ψ ([`Patch::loads`]: committing a
//! pose does not change them), so the yaw is integrated by classical RK4 with the patch's trial loads at the
//! stages, and the pose committed at the end of each step. The step is a quarter of the time the king pin takes
//! to travel a cell (2a/N), shorter where the yaw's own time scale asks for it: the method is of order 2 in the
//! cells and the step together (tyre::memory's tests; docs/memory.md, "Resolution and cost").
//!
//! The steps do not depend on the communication points: as the other tyres' DOP853, the integrator runs ahead
//! by at most one step, and a communication point inside it is served from the step's cubic Hermite
//! interpolant, its loads the trial loads of the patch at the step's start. Inputs changed there send the
//! integrator back: the patch of the step's start is committed at the communication point's pose, and the
//! integration restarts there. A new vertical load does the same, then reloads the patch at that pose
//! ([`MemorySimulation::set_load`], docs/load.md).
//!
//! No switching surface is crossed: where a sliding zone opens or closes the right-hand side is continuous, with
//! a kink (the patch's piecewise shape is its state), so there are no events to locate and the steps are not cut
//! there. The shimmy monitors are fed as the other tyres': the extrema of ψ − θ located on each step's cubic
//! Hermite interpolant, and the periods between upward crossings of F = 0 (where the other tyres use q_L = 0,
//! the same section: F has the sign of q_L there).

use tyre::memory::{MemoryBrush, Patch, PatchLoads, Pose};

use crate::dynamics::{Carrier, Dynamics, State, OMEGA, PSI};
use crate::integrator::short_step::{classical_rk4, ShortDense};
use crate::integrator::Interpolant;
use crate::params::Parameters;
use crate::shimmy::{CarrierYaw, Mark, Monitor, Shimmy};
use crate::simulation::{SimError, StepBudget, MIN_STEP_IN_SECONDS};
use crate::tyre::TyreForces;

mod persist;

/// RK4 steps per cell: the step is a quarter of the time the king pin takes to travel 2a/N.
pub const STEPS_PER_CELL: f64 = 4.0;

/// The step is at most this fraction of the yaw's fastest time scale 1/ω (ω² = (C (|l| + a) + |k_t|)/J, the
/// patch's static stiffness about the pin): at low speeds a cell takes long to roll, and the step is kept where
/// RK4 is accurate for the yaw itself.
pub const STEP_IN_YAW_TIME: f64 = 0.05;

/// The patch's loads as the other tyres' forces, for the yaw equation (their slopes in q_L are zero: this tyre
/// has no q_L).
pub fn forces(loads: &PatchLoads) -> TyreForces {
    TyreForces {
        force: loads.force,
        torque: loads.torque,
        dforce: 0.0,
        dtorque: 0.0,
    }
}

/// The caster wheel with the memory tyre in time. The outputs are at [`MemorySimulation::time`]; the integrator
/// may be a step ahead of it.
#[derive(Clone, Debug)]
pub struct MemorySimulation {
    dynamics: Dynamics,
    brush: MemoryBrush,
    /// The carrier's motion at `inputs_at`, and how fast each input changes (zero: held).
    carrier: Carrier,
    rate: Carrier,
    inputs_at: f64,
    time: f64,
    /// (ψ, Ω, 0) at the communication time: the yaw, in the state vector of the other tyres (q_L stays 0).
    state: State,
    /// The king pin's ground position at the communication time, m.
    pin_now: [f64; 2],
    /// The patch's loads at the communication time.
    now: PatchLoads,
    /// Where the integrator is: its time, state, dx/dt with the inputs in force, the pin, and the patch
    /// committed there.
    t_int: f64,
    x_int: State,
    f_int: State,
    pin: [f64; 2],
    patch: Patch,
    /// The patch's loads at the integrator's point.
    loads_int: PatchLoads,
    /// The start of the step the integrator is ahead by, while the communication time lies inside it.
    behind: Option<Behind>,
    monitor: Monitor,
    budget: StepBudget,
    /// RK4 steps taken.
    steps: u64,
    /// The straight line's critical speeds of this tyre (`V_hopf_lower`, `V_hopf_upper`), computed when first
    /// asked for (tens of milliseconds: a sweep that does not read them does not pay), at the start load.
    hopf: Hopf,
    /// Whether the wheel is off the ground ([`MemorySimulation::set_load`]): no loads, and the patch, laid
    /// again undeformed where the wheel touches down, not advanced.
    lifted: bool,
}

impl MemorySimulation {
    /// A run at `t0` from the yaw of `x0` (its q_L must be 0: this tyre has none) on `carrier`, changing at
    /// `rate`, for parameters that passed [`Parameters::validate`], with the patch undeformed: as if the wheel
    /// had rolled along its heading before the start.
    pub fn new(
        params: Parameters,
        brush: MemoryBrush,
        (carrier, rate): (Carrier, Carrier),
        x0: State,
        t0: f64,
    ) -> MemorySimulation {
        let dynamics = Dynamics::new(params);
        let state = State::new(x0[PSI], x0[OMEGA], 0.0);
        let pin = [0.0, 0.0];
        let pose = pose_at(&params, pin, state[PSI]);
        let patch = Patch::undeformed(&brush, pose);
        let now = patch.loads(&brush, pose);
        let f_int = dynamics.rhs_with_forces(&carrier, &state, &forces(&now));
        MemorySimulation {
            dynamics,
            brush,
            carrier,
            rate,
            inputs_at: t0,
            time: t0,
            state,
            pin_now: pin,
            now,
            t_int: t0,
            x_int: state,
            f_int,
            pin,
            patch,
            loads_int: now,
            behind: None,
            monitor: Monitor::default(),
            budget: StepBudget::new(t0),
            steps: 0,
            hopf: Hopf::default(),
            lifted: false,
        }
    }

    /// The yaw equation's parameters.
    pub fn dynamics(&self) -> &Dynamics {
        &self.dynamics
    }

    /// The tyre.
    pub fn brush(&self) -> &MemoryBrush {
        &self.brush
    }

    /// The patch the integrator has committed (at the communication time, or ahead of it by one step).
    pub fn patch(&self) -> &Patch {
        &self.patch
    }

    /// The patch whose trial loads give the communication time's: the one at the start of the step the
    /// integrator is ahead by, or the integrator's.
    fn patch_behind(&self) -> &Patch {
        self.behind.as_ref().map_or(&self.patch, |b| &b.patch)
    }

    /// Communication time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// (ψ, Ω, 0) at the communication time.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The carrier's motion at the communication time.
    pub fn carrier(&self) -> Carrier {
        self.carrier_at(self.time)
    }

    /// The rates the inputs change at (zero while they are held).
    pub fn carrier_rate(&self) -> Carrier {
        self.rate
    }

    /// Changes the inputs from the communication time on: `carrier` there, changing at `rate`. An integrator
    /// ahead goes back: the patch of its step's start is committed at the communication point's pose, and the
    /// integration restarts there.
    pub fn set_carrier(&mut self, carrier: Carrier, rate: Carrier) {
        if carrier == self.carrier() && rate == self.rate {
            return;
        }
        self.rewind();
        (self.carrier, self.rate, self.inputs_at) = (carrier, rate, self.time);
        self.f_int = self.rhs();
        debug_assert!(self.behind.is_none() || self.t_int > self.time);
    }

    /// An integrator ahead of the communication time goes back to it: the patch of its step's start committed
    /// at the communication point's pose.
    fn rewind(&mut self) {
        if let Some(mut behind) = self.behind.take() {
            if !self.lifted {
                let pose = pose_at(&self.dynamics.params, self.pin_now, self.state[PSI]);
                behind.patch.advance(&self.brush, pose);
            }
            self.patch = behind.patch;
            (self.t_int, self.x_int, self.pin) = (self.time, self.state, self.pin_now);
            self.loads_int = self.now;
            self.monitor.forget_after(self.time);
        }
    }

    /// The tyre at a new vertical load from the communication time on (docs/load.md, "The memory tyre's
    /// load"): `Some` the yaw equation's parameters and the brush at the load, `None` a lifted wheel. On the
    /// ground the patch is [`Patch::reload`]ed at the communication point's pose (the tips stay where they are
    /// on the ground, the patch's length and limit are the new load's); lifted, the tyre passes nothing and the
    /// patch is forgotten: the wheel touches down on an undeformed one. The critical speeds stay those of the
    /// start load. The same tyre changes nothing, bit for bit.
    pub fn set_load(&mut self, at: Option<(Parameters, MemoryBrush)>) {
        let same = match &at {
            Some((params, brush)) => {
                !self.lifted && *params == self.dynamics.params && *brush == self.brush
            }
            None => self.lifted,
        };
        if same {
            return;
        }
        // A calculated parameter: taken at the start load before the load moves it.
        let _ = self.critical_speeds();
        self.rewind();
        if let Some((params, brush)) = at {
            let pose = pose_at(&params, self.pin_now, self.state[PSI]);
            if self.lifted {
                self.patch = Patch::undeformed(&brush, pose);
            } else {
                self.patch.reload(&self.brush, &brush);
            }
            (self.dynamics, self.brush, self.lifted) = (Dynamics::new(params), brush, false);
        } else {
            self.lifted = true;
        }
        self.now = self.patch_loads(&self.patch, self.pin_now, self.state[PSI]);
        self.loads_int = self.now;
        self.f_int = self.rhs();
    }

    /// Whether the wheel is off the ground.
    pub fn is_lifted(&self) -> bool {
        self.lifted
    }

    /// The loads of `patch` at the wheel's pose with the pin at `pin` and the yaw `psi`: none while lifted.
    fn patch_loads(&self, patch: &Patch, pin: [f64; 2], psi: f64) -> PatchLoads {
        if self.lifted {
            return PatchLoads::default();
        }
        patch.loads(&self.brush, pose_at(&self.dynamics.params, pin, psi))
    }

    /// Holds the inputs from the communication time on at the values they have reached.
    pub fn hold_carrier(&mut self) {
        if self.rate != Carrier::default() {
            self.set_carrier(self.carrier(), Carrier::default());
        }
    }

    /// The shimmy monitors at the communication time.
    pub fn shimmy(&self) -> &Shimmy {
        self.monitor.shimmy()
    }

    /// RK4 steps so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The straight line's critical speeds with this tyre: (`V_hopf_lower`, `V_hopf_upper`).
    pub fn critical_speeds(&self) -> (f64, f64) {
        *self.hopf.0.get_or_init(|| {
            let tyre = crate::memory_stability::MemoryTyre {
                cornering_stiffness: 2.0 * self.brush.k * self.brush.a * self.brush.a,
                a: self.brush.a,
            };
            crate::memory_stability::critical_speeds(&self.dynamics.params, &tyre)
        })
    }

    /// The patch's loads at the communication time.
    pub fn contact(&self) -> PatchLoads {
        self.now
    }

    /// The patch's loads at the yaw of `x` with the king pin where it is now (the trial loads: the patch as
    /// committing that pose would leave it). For derivatives with respect to the state.
    pub fn contact_at(&self, x: &State) -> PatchLoads {
        self.patch_loads(self.patch_behind(), self.pin_now, x[PSI])
    }

    /// The patch's loads `dt` ahead of the communication time along the motion: the pin moved on by the
    /// carrier's velocity and the yaw by `x` (the state there). For derivatives in time.
    pub fn contact_ahead(&self, dt: f64, x: &State) -> PatchLoads {
        let pin = self.pin_after(self.pin_now, self.time, dt);
        self.patch_loads(self.patch_behind(), pin, x[PSI])
    }

    /// dx/dt at the communication time.
    pub fn rhs(&self) -> State {
        self.dynamics
            .rhs_with_forces(&self.carrier(), &self.state, &forces(&self.contact()))
    }

    /// The loads on the carrier at the communication time.
    pub fn loads(&self) -> crate::dynamics::Loads {
        let c = self.carrier();
        let contact = self.contact();
        let omega_dot = self
            .dynamics
            .rhs_with_forces(&c, &self.state, &forces(&contact))[OMEGA];
        self.dynamics
            .loads_with_force(&c, &self.state, contact.force, omega_dot)
    }

    /// The carrier's motion at time `t`.
    fn carrier_at(&self, t: f64) -> Carrier {
        self.carrier.advanced(&self.rate, t - self.inputs_at)
    }

    /// The king pin `dt` after time `t` (≥ the inputs' time), from `pin` there, the velocity inputs integrated
    /// exactly over their linear change.
    fn pin_after(&self, pin: [f64; 2], t: f64, dt: f64) -> [f64; 2] {
        let c = self.carrier_at(t);
        let r = &self.rate;
        [
            pin[0] + (c.v + 0.5 * r.v * dt) * dt,
            pin[1] + (c.v_y + 0.5 * r.v_y * dt) * dt,
        ]
    }

    /// The step the resolution asks for: a quarter of the time the king pin takes to travel a cell at the speed
    /// `u`, at most [`STEP_IN_YAW_TIME`] of the yaw's time scale.
    fn natural_step(&self, u: f64) -> f64 {
        let p = &self.dynamics.params;
        let c = 2.0 * self.brush.k * self.brush.a * self.brush.a;
        let stiffness = c * (p.l.abs() + self.brush.a) + p.k_t.abs();
        let omega = (stiffness / p.inertia()).sqrt() + p.d_t.abs() / p.inertia();
        (self.brush.spacing() / (STEPS_PER_CELL * u)).min(STEP_IN_YAW_TIME / omega)
    }

    /// Integrates to `target` (≥ the communication time) and makes it the communication time. On error the
    /// communication time, the state and the patch are the last valid ones: the integrator's last point.
    pub fn advance_to(&mut self, target: f64) -> Result<(), SimError> {
        let result = self.integrate_to(target);
        let reached = if result.is_ok() {
            target
        } else {
            self.t_int.max(self.time)
        };
        self.serve(reached);
        self.monitor.advance(reached);
        result
    }

    /// Steps until the integrator is at or past `target`.
    fn integrate_to(&mut self, target: f64) -> Result<(), SimError> {
        while self.t_int < target {
            let c = self.carrier_at(self.t_int);
            let u = c.rolling_speed(self.x_int[PSI]);
            // NaN too: nothing rolls at an undefined speed.
            if u.is_nan() || u <= 0.0 {
                return Err(SimError::RollingBackwards {
                    time: self.t_int,
                    state: self.x_int,
                    u,
                });
            }
            let h = self.natural_step(c.v.hypot(c.v_y));
            // Steps this short on the model's time scale (a towing speed or a stiffness far beyond the physical)
            // would take for ever: the run stalls instead, as the other tyres' does.
            let too_short = h.is_nan() || h < MIN_STEP_IN_SECONDS * self.t_int.abs().max(1.0);
            if too_short || !self.budget.take(self.t_int) {
                return Err(SimError::Stalled {
                    time: self.t_int,
                    h,
                });
            }
            self.step(h)?;
        }
        Ok(())
    }

    /// Makes `target` (in the step the integrator is ahead by, or its own time) the communication time.
    fn serve(&mut self, target: f64) {
        self.time = target;
        match &self.behind {
            Some(b) if target < self.t_int => {
                let h = self.t_int - b.t;
                let dense = ShortDense::hermite((b.t, h), (&b.x, &self.x_int), (&b.f, &self.f_int));
                let x = dense.eval(target);
                self.state = State::new(x[PSI], x[OMEGA], 0.0);
                self.pin_now = self.pin_after(b.pin, b.t, target - b.t);
                self.now = self.patch_loads(&b.patch, self.pin_now, self.state[PSI]);
            }
            _ => {
                self.behind = None;
                (self.state, self.pin_now, self.now) = (self.x_int, self.pin, self.loads_int);
            }
        }
    }

    /// One RK4 step of h from the integrator's point, the pose committed at its end; the monitors fed from its
    /// Hermite interpolant. Nothing changes where it fails.
    fn step(&mut self, h: f64) -> Result<(), SimError> {
        let (t, x, f0, pin0) = (self.t_int, self.x_int, self.f_int, self.pin);
        let rhs = |s: f64, y: &State| -> Result<State, SimError> {
            let loads = self.patch_loads(&self.patch, self.pin_after(pin0, t, s - t), y[PSI]);
            let f = self
                .dynamics
                .rhs_with_forces(&self.carrier_at(s), y, &forces(&loads));
            if f.iter().all(|v| v.is_finite()) {
                Ok(f)
            } else {
                Err(SimError::Stalled { time: t, h })
            }
        };
        let (x1, _) = classical_rk4(t, &x, f0, h, &mut { rhs })?;
        let x1 = State::new(x1[PSI], x1[OMEGA], 0.0);
        if !x1.iter().all(|v| v.is_finite()) {
            return Err(SimError::Stalled { time: t, h });
        }
        // A step that ends rolling backwards is not taken: the run stops where the wheel still rolled forwards.
        let u1 = self.carrier_at(t + h).rolling_speed(x1[PSI]);
        if u1.is_nan() || u1 <= 0.0 {
            return Err(SimError::RollingBackwards {
                time: t,
                state: x,
                u: u1,
            });
        }
        let pin = self.pin_after(pin0, t, h);
        let pose = pose_at(&self.dynamics.params, pin, x1[PSI]);
        // The patch of the step's start is kept for the communication points inside the step (its buffer
        // reused: no allocation on the step path once running).
        let mut start = match self.behind.take() {
            Some(b) => b.patch,
            None => self.patch.clone(),
        };
        start.clone_from(&self.patch);
        let force0 = self.loads_int.force;
        if !self.lifted {
            self.patch.advance(&self.brush, pose);
        }
        let loads1 = self.patch_loads(&self.patch, pin, x1[PSI]);
        let f1 = self
            .dynamics
            .rhs_with_forces(&self.carrier_at(t + h), &x1, &forces(&loads1));
        self.behind = Some(Behind {
            t,
            x,
            f: f0,
            pin: pin0,
            patch: start,
        });
        (self.t_int, self.x_int, self.f_int, self.pin) = (t + h, x1, f1, pin);
        self.loads_int = loads1;
        self.steps += 1;
        let yaw = CarrierYaw::new(&self.carrier, Some(&self.rate), self.inputs_at);
        let dense = ShortDense::hermite((t, h), (&x, &x1), (&f0, &f1));
        self.monitor.scan(&dense, &yaw, (t, t + h), 1);
        let force1 = loads1.force;
        if force0 < 0.0 && force1 >= 0.0 {
            // The section F = 0 upwards, F linear over the step.
            let time = t + h * force0 / (force0 - force1);
            let angle = dense.eval_component(time, PSI) - yaw.theta(time);
            self.monitor.note(Mark::Section { time, angle });
        }
        Ok(())
    }
}

/// The start of the step the integrator is ahead by: time, state, dx/dt, the pin and the patch there.
#[derive(Clone, Debug, PartialEq)]
pub struct Behind {
    t: f64,
    x: State,
    f: State,
    pin: [f64; 2],
    patch: Patch,
}

/// The critical speeds once computed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Hopf(std::cell::OnceCell<(f64, f64)>);

/// The wheel's pose with the king pin at `pin` and the yaw `psi`: the contact centre P = J − l e_t.
pub(crate) fn pose_at(p: &Parameters, pin: [f64; 2], psi: f64) -> Pose {
    let (sin, cos) = psi.sin_cos();
    Pose {
        p: [pin[0] - p.l * cos, pin[1] - p.l * sin],
        heading: psi,
    }
}

impl crate::dynamics::Driven for MemorySimulation {
    fn carrier(&self) -> Carrier {
        MemorySimulation::carrier(self)
    }
    fn carrier_rate(&self) -> Carrier {
        MemorySimulation::carrier_rate(self)
    }
    fn set_carrier(&mut self, carrier: Carrier, rate: Carrier) {
        MemorySimulation::set_carrier(self, carrier, rate)
    }
}

#[cfg(test)]
mod tests;

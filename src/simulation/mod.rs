//! A simulation of the caster wheel in time: the DOP853 integrator driven across the tyre's switching surfaces,
//! with each crossing located on the dense output and the integration restarted on the other side.
//!
//! This is the model-side half of Co-Simulation: `fmi2DoStep` and `fmi3DoStep` are [`Simulation::advance_to`]. The internal step
//! sequence does not depend on the communication points: a target inside the current step is served from the
//! dense output, and integration restarts only at events and when the towing speed changes.
//!
//! - this file: the state of a run and stepping ([`Simulation::advance_to`]);
//! - [`events`]: the crossings of the switching surfaces, the model's domain and the rolling speed, located on
//!   the dense output;
//! - [`load`]: the tyre's load changing inside a step ([`LoadRamp`]);
//! - [`error`]: why a run cannot go on ([`SimError`]);
//! - `persist`: the byte form of a run, for FMU states.

use nalgebra::Vector3;

use crate::dynamics::{Carrier, Dynamics, NearAngle, State, PSI, QL};
use crate::integrator::{bisect, Dop853, Interpolant, Stats, StepError, Tolerances};
use crate::params::Parameters;
use crate::shimmy::{CarrierYaw, Monitor, Shimmy};
use crate::tyre::{Region, Surface};

/// Events are located to this many seconds (the bracket width of the bisection).
pub const EVENT_TIME_TOLERANCE: f64 = 1e-13;

/// After a crossing, the crossed surface counts again only once q_L has been this far (m) on the new side: a
/// trajectory that grazes a surface then switches once, not at every round-off wiggle.
pub const REARM_DISTANCE: f64 = 1e-12;

/// Crossings closer together than this (s) count as chattering; more than [`CHATTER_EVENTS`] of them in a row
/// stop the simulation. A shimmy crosses q_L = 0 twice a period (about 1 s); three surfaces can be crossed at
/// one instant.
pub const CHATTER_SPACING: f64 = 1e-9;
/// See [`CHATTER_SPACING`].
pub const CHATTER_EVENTS: u32 = 16;
/// The shortest internal step, relative to max(|t|, 1 s): below it the run stalls ([`SimError::Stalled`]).
pub const MIN_STEP_IN_SECONDS: f64 = 16.0 * f64::EPSILON;
/// The most internal steps a run may take in any simulated second, across calls ([`StepBudget`]): beyond it the
/// run stalls ([`SimError::Stalled`]).
pub const MAX_STEPS_PER_SECOND: f64 = 100_000.0;

/// The internal steps a run may still take: a bucket of [`MAX_STEPS_PER_SECOND`] steps, refilled at that rate
/// by the simulated time the integrator advances, emptied by one at each step. Like CVODE's mxstep, but counted
/// across calls: an importer's 1 ms communication steps leave a stiff run no more room than one long call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepBudget {
    /// Steps left.
    credit: f64,
    /// The integrator's time when it was last counted.
    at: f64,
}

impl StepBudget {
    /// A full bucket at `t0`.
    pub fn new(t0: f64) -> StepBudget {
        StepBudget {
            credit: MAX_STEPS_PER_SECOND,
            at: t0,
        }
    }

    /// Takes one step at integrator time `t`; false once the bucket is empty.
    #[inline]
    pub fn take(&mut self, t: f64) -> bool {
        let refilled = self.credit + MAX_STEPS_PER_SECOND * (t - self.at);
        self.credit = refilled.min(MAX_STEPS_PER_SECOND) - 1.0;
        self.at = t;
        self.credit >= 0.0
    }

    /// Whether a restored budget is one that [`StepBudget::new`] and [`StepBudget::take`] produce.
    pub fn is_sound(&self) -> bool {
        self.at.is_finite() && self.credit >= -1.0 && self.credit <= MAX_STEPS_PER_SECOND
    }
}

/// Sub-intervals of each DOP853 step in which the switching functions are sampled, so that two crossings of one
/// surface inside a single step (same sign at both ends) are not missed. A step cut short by a communication point
/// gets as many as keep the samples no farther apart.
const EVENT_SAMPLES: usize = 8;

/// Scale of each state component for the absolute tolerance: atol = tol × nominal. Shimmy at Table 1 reaches
/// |ψ| ≈ 0.1–0.3 rad, |Ω| ≈ 1–5 rad/s and |q_L| ≈ 0.01–0.05 m.
pub const NOMINALS: [f64; 3] = [0.1, 1.0, 0.01];

mod error;
mod events;
mod load;
mod persist;

pub use error::SimError;
use events::Disarmed;
pub use events::Event;
pub use load::LoadRamp;

/// The caster wheel in time. Outputs are at the communication time [`Simulation::time`]; the integrator may be
/// ahead of it.
#[derive(Clone, Debug)]
pub struct Simulation {
    dynamics: Dynamics,
    /// The carrier's motion at [`Simulation::inputs_at`] (the paper's model: [`Carrier::towed`]).
    carrier: Carrier,
    /// How fast each input changes within a step (the master's input derivatives); `None` while they are held,
    /// so that held inputs, the common case, cost no extrapolation.
    rate: Option<Carrier>,
    /// The time the inputs were given at.
    inputs_at: f64,
    /// The region the integrator integrates with, at its own time.
    active_region: Region,
    /// The region of the polynomial the current dense output was computed with.
    dense_region: Region,
    integrator: Dop853<3>,
    disarmed: Option<Disarmed>,
    /// Where the solution left the domain, once found: nothing past it can be computed.
    domain_exit: Option<SimError>,
    time: f64,
    state: State,
    state_region: Region,
    events: u64,
    /// The inputs at the communication time before they changed there, until the integrator restarts there with
    /// the new ones (at the next step).
    replaced: Option<Carrier>,
    /// The parameters changed at the communication time (the tyre's load): q_crit before the change, until the
    /// next step restarts there.
    retuned: Option<f64>,
    /// The tyre's load changing from the communication time on (the master's input derivative of F_z): the model
    /// at each instant is the ramp's there, and [`Simulation::dynamics`] is the one at the communication time.
    ramp: Option<LoadRamp>,
    /// A crossing located past the communication time, in the step that overshot it: the integrator restarted
    /// there, and the crossing is reported in the call whose interval holds it.
    deferred: Option<Event>,
    /// The last crossing's time and how many crossings in a row came within [`CHATTER_SPACING`] of the one
    /// before. Kept across calls: a master that returns at every event (FMI 3.0) must still see chattering end.
    chatter: (f64, u32),
    /// The shimmy's extrema and periods, as of [`Simulation::time`].
    monitor: Monitor,
    /// The internal steps left in this simulated second.
    budget: StepBudget,
}

/// dx/dt in `region` with the inputs `carrier` given at `inputs_at`, ramping at `rate` if any, and the model
/// `dynamics` or, with a load ramp, the ramp's at each instant; with `near`, sin ψ and cos ψ come from it.
fn carried_rhs<'a>(
    (dynamics, ramp): (&'a Dynamics, Option<&'a LoadRamp>),
    region: Region,
    (carrier, rate, inputs_at): (Carrier, Option<Carrier>, f64),
    near: Option<NearAngle>,
) -> impl FnMut(f64, &State) -> State + 'a {
    move |t: f64, x: &State| {
        let at = match &rate {
            Some(rate) => carrier.advanced(rate, t - inputs_at),
            None => carrier,
        };
        let trig = match &near {
            Some(near) => near.sin_cos(x[PSI]),
            None => x[PSI].sin_cos(),
        };
        match ramp {
            Some(ramp) => ramp.dynamics(t).rhs_with_trig(region, &at, x, trig),
            None => dynamics.rhs_with_trig(region, &at, x, trig),
        }
    }
}

impl Simulation {
    /// A simulation at `t0` from `x0` with towing speed `speed`, for parameters that passed
    /// [`Parameters::validate`], with relative tolerance `tol` (atol = tol × [`NOMINALS`]).
    pub fn new(params: Parameters, speed: f64, x0: State, t0: f64, tol: f64) -> Simulation {
        let dynamics = Dynamics::new(params);
        let region = Region::of(x0[QL], dynamics.tyre.q_crit);
        let carrier = Carrier::towed(speed);
        let f0 = dynamics.rhs_carried(region, &carrier, &x0);
        let tol = Tolerances {
            rtol: tol,
            atol: Vector3::from(NOMINALS) * tol,
        };
        Simulation {
            dynamics,
            carrier,
            rate: None,
            inputs_at: t0,
            active_region: region,
            dense_region: region,
            integrator: Dop853::new(t0, x0, f0, tol),
            disarmed: None,
            domain_exit: None,
            time: t0,
            state: x0,
            state_region: region,
            events: 0,
            replaced: None,
            retuned: None,
            ramp: None,
            deferred: None,
            chatter: (f64::NEG_INFINITY, 0),
            monitor: Monitor::default(),
            budget: StepBudget::new(t0),
        }
    }

    /// The equations being integrated.
    pub fn dynamics(&self) -> &Dynamics {
        &self.dynamics
    }

    /// Communication time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// State at the communication time.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Tyre region at the communication time.
    pub fn region(&self) -> Region {
        self.state_region
    }

    /// Towing speed, m/s.
    pub fn speed(&self) -> f64 {
        self.carrier.v
    }

    /// The carrier's motion at the communication time (the inputs advanced by their rates).
    pub fn carrier(&self) -> Carrier {
        self.carrier_at(self.time)
    }

    /// The rates the inputs change at (zero while they are held).
    pub fn carrier_rate(&self) -> Carrier {
        self.rate.unwrap_or_default()
    }

    /// Holds the inputs from the communication time on at the values they have reached.
    pub fn hold_carrier(&mut self) {
        if self.rate.is_some() {
            self.set_carrier(self.carrier(), Carrier::default());
        }
    }

    /// Number of located events so far.
    pub fn event_count(&self) -> u64 {
        self.events
    }

    /// Integrator work so far.
    pub fn stats(&self) -> Stats {
        self.integrator.stats()
    }

    /// The shimmy monitors at the communication time: the latest extrema of ψ, and the last complete period with
    /// its amplitude (`crate::shimmy`).
    pub fn shimmy(&self) -> &Shimmy {
        self.monitor.shimmy()
    }

    /// F, M and the slip angle at the communication time.
    pub fn outputs(&self) -> (f64, f64, f64) {
        self.dynamics.outputs(self.state_region, &self.state)
    }

    /// Changes the towing speed from the communication time on, keeping the other inputs.
    pub fn set_speed(&mut self, speed: f64) {
        let carrier = Carrier {
            v: speed,
            ..self.carrier()
        };
        self.set_carrier(carrier, self.carrier_rate());
    }

    /// Changes the inputs from the communication time on: `carrier` there, changing at `rate` (zero: held). At the
    /// next [`Simulation::advance_to`] the integrator, which may be ahead, goes back to the communication point and
    /// restarts there with the new inputs (its step-size history is kept).
    pub fn set_carrier(&mut self, carrier: Carrier, rate: Carrier) {
        let rate = (rate != Carrier::default()).then_some(rate);
        if carrier == self.carrier() && rate == self.rate {
            return;
        }
        // The restart waits for the next step: a master that sets its inputs one call at a time pays for one.
        if self.replaced.is_none() {
            self.replaced = Some(self.carrier());
        }
        (self.carrier, self.rate, self.inputs_at) = (carrier, rate, self.time);
    }

    /// Changes the model from the communication time on (the tyre at another load, or lifted), held there (a load
    /// ramp ends): q_L's region is the one of the new q_crit at once (the outputs follow it), and at the next
    /// [`Simulation::advance_to`] the integrator goes back to the communication point and restarts there. A q_L
    /// outside the new domain makes that step fail with nothing changed.
    pub fn set_dynamics(&mut self, dynamics: Dynamics) {
        // What the integrator has ahead followed the ramp.
        let ramped = self.ramp.take().is_some() && self.integrator.t() != self.time;
        if dynamics == self.dynamics && !ramped {
            return;
        }
        self.retuned.get_or_insert(self.dynamics.tyre.q_crit);
        if dynamics != self.dynamics {
            self.dynamics = dynamics;
            self.state_region = Region::of(self.state[QL], dynamics.tyre.q_crit);
        }
    }

    /// The tyre's load changes from the communication time on along `ramp` (given there): the model follows it
    /// inside the steps, the switching surfaces |q_L| = q_crit moving with it, until [`Simulation::hold_load`] or
    /// [`Simulation::set_dynamics`]. The model at the communication time becomes the ramp's there.
    pub fn ramp_load(&mut self, ramp: LoadRamp) {
        self.set_dynamics(ramp.dynamics(self.time));
        if self.integrator.t() != self.time {
            self.retuned.get_or_insert(self.dynamics.tyre.q_crit);
        }
        self.ramp = Some(ramp);
    }

    /// The load ramp in force, if any.
    pub fn load_ramp(&self) -> Option<&LoadRamp> {
        self.ramp.as_ref()
    }

    /// Holds the load from the communication time on at the value the ramp has reached.
    pub fn hold_load(&mut self) {
        if self.ramp.is_some() {
            self.set_dynamics(self.dynamics);
        }
    }

    /// The model at time `t`: the load ramp's there, or the one held.
    fn model_at(&self, t: f64) -> Dynamics {
        match &self.ramp {
            Some(ramp) => ramp.dynamics(t),
            None => self.dynamics,
        }
    }

    /// The communication time moved: the model there is the ramp's.
    fn follow_ramp(&mut self) {
        if let Some(ramp) = &self.ramp {
            self.dynamics = ramp.dynamics(self.time);
        }
    }

    /// The integrator has reached the time the ramp's load crosses the lift threshold: it restarts there on the
    /// other side, `ramp`, the wheel lifted (no force, q_L held) or touched down (in the region of q_L at the new
    /// q_crit). A q_L outside the new domain ends the run there.
    fn switch_contact(&mut self, ramp: LoadRamp) -> Result<(), SimError> {
        let (t, y) = (self.integrator.t(), *self.integrator.y());
        let after = ramp.dynamics(t);
        if !after.ql_in_domain(y[QL]) {
            return Err(self.fail_at(SimError::OutsideNewDomain {
                time: t,
                ql: y[QL],
                ql_limit: after.ql_limit(),
            }));
        }
        self.ramp = Some(ramp);
        self.active_region = Region::of(y[QL], after.tyre.q_crit);
        self.disarmed = None;
        let f = after.rhs_carried(self.active_region, &self.carrier_at(t), &y);
        self.integrator.restart(t, y, f);
        Ok(())
    }

    /// The restart of [`Simulation::set_dynamics`]: nothing ahead of the communication point holds, and the
    /// right-hand side there is the new one.
    fn restart_retuned(&mut self, q_crit_before: f64) -> NearAngle {
        let kept = self.dynamics.tyre.q_crit == q_crit_before;
        let at_time = self.integrator.t() == self.time;
        // A surface disarmed here stays so only if it is still there (q_L = 0 is, at any load).
        self.disarmed = self
            .disarmed
            .filter(|d| at_time && (kept || d.surface == Surface::Zero));
        self.domain_exit = None;
        self.deferred = None;
        self.monitor.forget_after(self.time);
        self.active_region = self.state_region;
        let near = NearAngle::new(self.state[PSI]);
        let trig = near.sin_cos(self.state[PSI]);
        let f = self
            .dynamics
            .rhs_with_trig(self.active_region, &self.carrier, &self.state, trig);
        self.integrator.restart(self.time, self.state, f);
        near
    }

    /// Brings the integrator back to the communication point, where the inputs changed from `before`, and
    /// restarts it there; returns sin and cos near ψ there for the step that follows.
    fn restart_with_new_inputs(&mut self, before: Carrier) -> NearAngle {
        if self.integrator.t() != self.time {
            // The crossing that disarmed a surface lies ahead of the point we go back to.
            self.disarmed = None;
            self.domain_exit = None;
            self.deferred = None;
            self.active_region = self.state_region;
            // So do the monitors' marks the old inputs' trajectory had ahead: the new one finds its own.
            self.monitor.forget_after(self.time);
        }
        let near = NearAngle::new(self.state[PSI]);
        // At ψ0 itself `near` gives libm's sin and cos.
        let trig = near.sin_cos(self.state[PSI]);
        // Where the integrator stopped here, its f is the right-hand side with the inputs it had: the rhs is affine
        // in the inputs, and the change is its input Jacobian times theirs (FSAL across the change).
        let f = if self.integrator.t() == self.time {
            let columns = self.dynamics.d_rhs_d_carrier_with_trig(&self.state, trig);
            let (to, from) = (self.carrier.as_array(), before.as_array());
            let mut f = *self.integrator.f();
            for (column, (a, b)) in columns.iter().zip(to.iter().zip(from)) {
                if a != &b {
                    f += column * (a - b);
                }
            }
            f
        } else {
            self.dynamics
                .rhs_with_trig(self.active_region, &self.carrier, &self.state, trig)
        };
        self.integrator.restart(self.time, self.state, f);
        near
    }

    /// The carrier's yaw over the current step, for the shimmy monitors' articulation ψ − θ.
    fn carrier_yaw(&self) -> CarrierYaw {
        CarrierYaw::new(&self.carrier, self.rate.as_ref(), self.inputs_at)
    }

    /// The carrier's motion at time `t`.
    fn carrier_at(&self, t: f64) -> Carrier {
        match &self.rate {
            Some(rate) => self.carrier.advanced(rate, t - self.inputs_at),
            None => self.carrier,
        }
    }

    /// The loads on the carrier at the communication time.
    pub fn loads(&self) -> crate::dynamics::Loads {
        self.dynamics
            .loads(self.state_region, &self.carrier(), &self.state)
    }

    /// Integrates to `target` (≥ the communication time) and makes it the communication time, calling `stop`
    /// for every located crossing: `stop` returning true returns there (FMI 3.0's early return). Stopped, the
    /// communication time is the crossing's and the state is continuous there, but [`Simulation::region`] and
    /// the outputs still belong to the region before it (the left limit) until [`Simulation::complete_event`];
    /// the integrator already goes on in the new region. Returns the crossing stopped at, if any. On error the
    /// communication time and state are the last valid ones.
    pub fn advance_to<S: FnMut(&Event) -> bool>(
        &mut self,
        target: f64,
        mut stop: S,
    ) -> Result<Option<Event>, SimError> {
        if self.retuned.is_some() && !self.dynamics.ql_in_domain(self.state[QL]) {
            return Err(SimError::OutsideNewDomain {
                time: self.time,
                ql: self.state[QL],
                ql_limit: self.dynamics.ql_limit(),
            });
        }
        let mut near = if let Some(q_crit_before) = self.retuned.take() {
            // The full restart covers inputs changed at the same point.
            self.replaced = None;
            Some(self.restart_retuned(q_crit_before))
        } else {
            self.replaced
                .take()
                .map(|before| self.restart_with_new_inputs(before))
        };
        if let Some(event) = self.deferred.take_if(|e| e.time <= target) {
            if stop(&event) {
                return Ok(Some(self.stop_at(event)));
            }
        }
        while self.integrator.t() < target {
            // The wheel lifts or touches down at a time the ramp gives: no step passes it.
            let switch = self.ramp.and_then(|r| Some((r, r.switch_time()?)));
            let min_step = MIN_STEP_IN_SECONDS * self.integrator.t().abs().max(1.0);
            if let Some((ramp, _)) = switch.filter(|(_, t_s)| t_s - self.integrator.t() <= min_step)
            {
                self.switch_contact(ramp.switched())?;
                continue;
            }
            let cap = switch.map_or(f64::INFINITY, |(_, t_s)| t_s);
            // More internal steps in a simulated second than any physical run needs (measured: about 22 a second
            // at the default tolerance) mean parameters that make the model too stiff to integrate, and the run
            // ends instead of running for hours, however the importer cuts it into calls.
            if !self.budget.take(self.integrator.t()) {
                let (time, h) = (self.integrator.t(), self.integrator.next_step_size());
                return Err(self.fail_at(SimError::Stalled { time, h }));
            }
            // Crossings in a row, each within CHATTER_SPACING of the one before: the solution chatters on the
            // switching surfaces (Zeno-like), and stepping on would take ever more events for ever less time.
            if self.chatter.1 > CHATTER_EVENTS {
                return Err(self.fail_at(SimError::Chattering {
                    time: self.chatter.0,
                }));
            }
            if let Some(exit) = self.domain_exit {
                return Err(self.fail_at(exit));
            }
            // Steps this short on the model's time scale (seconds) mean a stiffness no explicit method can
            // integrate: parameters far outside the physical (a cornering stiffness f1 of 1e297 N/m needs steps of
            // about 1e-297 s, which a fuzzed FMU state held). The run stalls instead of taking them for ever.
            let h = self.integrator.next_step_size();
            if h > 0.0 && h < MIN_STEP_IN_SECONDS * self.integrator.t().abs().max(1.0) {
                let time = self.integrator.t();
                return Err(self.fail_at(SimError::Stalled { time, h }));
            }
            // Inputs set at this communication point will likely change again at the next: a DOP853 step past it
            // would be thrown away there, so a step that it cuts short is taken by the cheaper pair.
            let cut_short = near.take().filter(|_| {
                target - self.time <= self.integrator.next_step_size() && target <= cap
            });
            if let Some(near) = cut_short {
                // Samples no farther apart than DOP853's own over the step it would have taken.
                let natural = self.integrator.next_step_size();
                let samples =
                    (EVENT_SAMPLES as f64 * (target - self.time) / natural).ceil() as usize;
                let samples = samples.clamp(1, EVENT_SAMPLES);
                let taken = {
                    let inputs = (self.carrier, self.rate, self.inputs_at);
                    let model = (&self.dynamics, self.ramp.as_ref());
                    let mut rhs = carried_rhs(model, self.active_region, inputs, Some(near));
                    self.integrator.try_short_step(target, &mut rhs)
                };
                // A crossing inside would be located on the short step's cubic or quartic interpolant, whose
                // error its estimate does not bound (with V changed every 5 ms at tolerance 1e-10 it made the
                // largest error, 1.2e-10 against 2.2e-11 now): such a step is DOP853's, located on its 7th-order
                // dense output.
                let clear = taken
                    .map(|t| (self.scan(&t.dense, samples), t))
                    .filter(|((found, _), _)| found.is_none());
                if let Some(((_, disarmed), taken)) = clear {
                    let dense = self.integrator.accept_short_step(target, taken);
                    self.dense_region = self.active_region;
                    if !self.leaves_domain(&dense, samples) {
                        self.disarmed = disarmed;
                        let yaw = self.carrier_yaw();
                        self.monitor
                            .scan(&dense, &yaw, (dense.t_start(), dense.t_end()), samples);
                    }
                    continue;
                }
            }
            let stepped = {
                let inputs = (self.carrier, self.rate, self.inputs_at);
                let model = (&self.dynamics, self.ramp.as_ref());
                let mut rhs = carried_rhs(model, self.active_region, inputs, None);
                self.integrator.step_until(cap, &mut rhs)
            };
            if let Err(StepError::StepSizeUnderflow { t, h }) = stepped {
                return Err(self.fail_at(SimError::Stalled { time: t, h }));
            }
            let dense = *self
                .integrator
                .dense()
                .expect("an accepted step has a dense output");
            let event = self.settle(&dense, EVENT_SAMPLES);
            if let Some(event) = self.report(event, target, &mut stop) {
                return Ok(Some(event));
            }
        }
        self.time = target;
        self.follow_ramp();
        self.monitor.advance(target);
        if target == self.integrator.t() {
            self.state = *self.integrator.y();
            self.state_region = self.active_region;
        } else {
            let dense = self
                .integrator
                .dense()
                .expect("the integrator is ahead only after a step");
            self.state = dense.eval(target);
            self.state_region = self.dense_region;
        }
        Ok(None)
    }

    /// A crossing just located: deferred when it lies past `target`, else offered to `stop`; returns it when the
    /// step stops there.
    fn report<S: FnMut(&Event) -> bool>(
        &mut self,
        event: Option<Event>,
        target: f64,
        stop: &mut S,
    ) -> Option<Event> {
        let event = event?;
        if event.time > target {
            self.deferred = Some(event);
            return None;
        }
        stop(&event).then(|| self.stop_at(event))
    }

    /// The communication time becomes the crossing's, where the integrator restarted; the region stays the one
    /// before until [`Simulation::complete_event`].
    fn stop_at(&mut self, event: Event) -> Event {
        self.time = event.time;
        self.follow_ramp();
        self.monitor.advance(event.time);
        self.state = event.state;
        self.state_region = event.from;
        event
    }

    /// Event Mode after a stop at a crossing: the region and the outputs become the ones after it. Returns whether
    /// they changed.
    pub fn complete_event(&mut self) -> bool {
        let pending = self.integrator.t() == self.time && self.state_region != self.active_region;
        if pending {
            self.state_region = self.active_region;
        }
        pending
    }
}

impl crate::dynamics::Driven for Simulation {
    fn carrier(&self) -> Carrier {
        Simulation::carrier(self)
    }
    fn carrier_rate(&self) -> Carrier {
        Simulation::carrier_rate(self)
    }
    fn set_carrier(&mut self, carrier: Carrier, rate: Carrier) {
        Simulation::set_carrier(self, carrier, rate)
    }
}

#[cfg(test)]
mod tests;

//! A simulation of the caster wheel in time: the DOP853 integrator driven across the tyre's switching surfaces,
//! with each crossing located on the dense output and the integration restarted on the other side.
//!
//! This is the model-side half of Co-Simulation: `fmi2DoStep` and `fmi3DoStep` are [`Simulation::advance_to`]. The internal step
//! sequence does not depend on the communication points: a target inside the current step is served from the
//! dense output, and integration restarts only at events and when the towing speed changes.

use std::fmt;

use nalgebra::Vector3;

use crate::dynamics::{Carrier, Dynamics, NearAngle, State, PSI, QL};
use crate::integrator::{bisect, Dop853, Interpolant, Stats, StepError, Tolerances};
use crate::params::Parameters;
use crate::snapshot::{Persist, Reader, SnapshotError, Writer};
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
/// The most internal steps one call may take, per simulated second (at least one second's worth): beyond it the
/// run stalls ([`SimError::Stalled`]).
pub const MAX_STEPS_PER_SECOND: f64 = 100_000.0;

/// Sub-intervals of each DOP853 step in which the switching functions are sampled, so that two crossings of one
/// surface inside a single step (same sign at both ends) are not missed. A step cut short by a communication point
/// gets as many as keep the samples no farther apart.
const EVENT_SAMPLES: usize = 8;

/// Scale of each state component for the absolute tolerance: atol = tol × nominal. Shimmy at Table 1 reaches
/// |ψ| ≈ 0.1–0.3 rad, |Ω| ≈ 1–5 rad/s and |q_L| ≈ 0.01–0.05 m.
pub const NOMINALS: [f64; 3] = [0.1, 1.0, 0.01];

/// A located switching-surface crossing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Event {
    /// Time of the crossing (first point on the new side), s.
    pub time: f64,
    /// The surface crossed.
    pub surface: Surface,
    /// Region before.
    pub from: Region,
    /// Region after.
    pub to: Region,
    /// State at the crossing.
    pub state: State,
}

/// Why the simulation could not reach a requested time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SimError {
    /// The state left the model's domain (|q_L| beyond [`Dynamics::ql_limit`], the finite-time blow-up of eq. 4).
    LeftDomain {
        /// Last time inside the domain, s.
        time: f64,
        /// State there.
        state: State,
        /// The limit on |q_L|, m.
        ql_limit: f64,
    },
    /// The integrator could not make progress.
    Stalled {
        /// Last time reached, s.
        time: f64,
        /// Step size that still failed, s.
        h: f64,
    },
    /// The wheel's rolling speed u = v_J·e_t reached zero: it would roll backwards, outside the stretched-string
    /// model (docs/coupling.md).
    RollingBackwards {
        /// Last time the rolling speed was positive, s.
        time: f64,
        /// State there.
        state: State,
        /// The rolling speed there, m/s.
        u: f64,
    },
    /// The solution chatters on the switching surfaces: more than [`CHATTER_EVENTS`] crossings in a row, each
    /// within [`CHATTER_SPACING`] of the one before.
    Chattering {
        /// Time of the last located crossing, s.
        time: f64,
    },
}

impl SimError {
    /// The last time the solution is valid at.
    pub fn last_time(&self) -> f64 {
        match *self {
            SimError::LeftDomain { time, .. }
            | SimError::Stalled { time, .. }
            | SimError::RollingBackwards { time, .. }
            | SimError::Chattering { time } => time,
        }
    }
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::LeftDomain { time, state, ql_limit } => write!(
                f,
                "the state left the model's domain at t = {time}: |qL| reaches {ql_limit} m (100 relaxation lengths) \
                 with psi = {}, Omega = {}; the leading-edge deformation of eq. (4) grows without bound here \
                 (finite-time blow-up when qL*Omega > V*cos(psi))",
                state[0], state[1]
            ),
            SimError::Stalled { time, h } => write!(
                f,
                "the integrator stalled at t = {time}: steps of {h:e} s cannot reach the end of the communication \
                 step (the step size underflows, or the parameters make the model stiffer than an explicit method \
                 can follow)"
            ),
            SimError::RollingBackwards { time, u, .. } => write!(
                f,
                "the wheel's rolling speed u = V cos(psi) + V_y sin(psi) falls to {u:e} m/s at t = {time}: it would roll \
                 backwards, outside the stretched-string tyre model"
            ),
            SimError::Chattering { time } => write!(
                f,
                "the solution chatters on the switching surfaces at t = {time}: more than {CHATTER_EVENTS} \
                 crossings in a row, each less than {CHATTER_SPACING:e} s after the one before"
            ),
        }
    }
}

impl std::error::Error for SimError {}

/// The surface a region change must cross again before it counts, and the side q_L is on.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Disarmed {
    level: f64,
    side: f64,
}

/// A region change found between two samples of a step, before it is located.
#[derive(Clone, Copy, Debug)]
struct Exit {
    /// The surface the active region is left through.
    surface: Surface,
    /// The region beyond it.
    to: Region,
    /// The samples it lies between.
    bracket: (f64, f64),
}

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
    /// A crossing located past the communication time, in the step that overshot it: the integrator restarted
    /// there, and the crossing is reported in the call whose interval holds it.
    deferred: Option<Event>,
    /// The last crossing's time and how many crossings in a row came within [`CHATTER_SPACING`] of the one
    /// before. Kept across calls: a master that returns at every event (FMI 3.0) must still see chattering end.
    chatter: (f64, u32),
}

/// dx/dt in `region` with the inputs `carrier` given at `inputs_at`, ramping at `rate` if any; with `near`, sin ψ
/// and cos ψ come from it.
fn carried_rhs(
    dynamics: &Dynamics,
    region: Region,
    (carrier, rate, inputs_at): (Carrier, Option<Carrier>, f64),
    near: Option<NearAngle>,
) -> impl FnMut(f64, &State) -> State + '_ {
    move |t: f64, x: &State| {
        let at = match &rate {
            Some(rate) => carrier.advanced(rate, t - inputs_at),
            None => carrier,
        };
        let trig = match &near {
            Some(near) => near.sin_cos(x[PSI]),
            None => x[PSI].sin_cos(),
        };
        dynamics.rhs_with_trig(region, &at, x, trig)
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
            deferred: None,
            chatter: (f64::NEG_INFINITY, 0),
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

    /// Brings the integrator back to the communication point, where the inputs changed from `before`, and
    /// restarts it there; returns sin and cos near ψ there for the step that follows.
    fn restart_with_new_inputs(&mut self, before: Carrier) -> NearAngle {
        if self.integrator.t() != self.time {
            // The crossing that disarmed a surface lies ahead of the point we go back to.
            self.disarmed = None;
            self.domain_exit = None;
            self.deferred = None;
            self.active_region = self.state_region;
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
        let mut near = self
            .replaced
            .take()
            .map(|before| self.restart_with_new_inputs(before));
        if let Some(event) = self.deferred.take_if(|e| e.time <= target) {
            if stop(&event) {
                return Ok(Some(self.stop_at(event)));
            }
        }
        let start = self.time;
        let mut steps = 0u64;
        while self.integrator.t() < target {
            // Like CVODE's mxstep: more internal steps than any physical run needs (measured: about 22 a second
            // at the default tolerance) mean parameters that make the model too stiff to integrate, and the call
            // ends instead of running for hours.
            steps += 1;
            // The budget is at least a second's worth; only past that is it worked out (not on every call).
            if steps > MAX_STEPS_PER_SECOND as u64
                && steps as f64 > MAX_STEPS_PER_SECOND * (target - start).max(1.0)
            {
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
            let cut_short = near
                .take()
                .filter(|_| target - self.time <= self.integrator.next_step_size());
            if let Some(near) = cut_short {
                // Samples no farther apart than DOP853's own over the step it would have taken.
                let natural = self.integrator.next_step_size();
                let samples =
                    (EVENT_SAMPLES as f64 * (target - self.time) / natural).ceil() as usize;
                let samples = samples.clamp(1, EVENT_SAMPLES);
                let taken = {
                    let inputs = (self.carrier, self.rate, self.inputs_at);
                    let mut rhs =
                        carried_rhs(&self.dynamics, self.active_region, inputs, Some(near));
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
                    }
                    continue;
                }
            }
            let stepped = {
                let inputs = (self.carrier, self.rate, self.inputs_at);
                let mut rhs = carried_rhs(&self.dynamics, self.active_region, inputs, None);
                self.integrator.step(&mut rhs)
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

    /// After an accepted step with continuous extension `dense`: notes where the solution leaves the domain, or
    /// locates the first region change, restarts the integrator there in the new region and returns it.
    fn settle<D: Interpolant<3>>(&mut self, dense: &D, samples: usize) -> Option<Event> {
        self.dense_region = self.active_region;
        if self.leaves_domain(dense, samples) {
            return None;
        }
        let event = self.find_event(dense, samples);
        if let Some(event) = event {
            self.active_region = event.to;
            let f = self
                .dynamics
                .rhs_carried(event.to, &self.carrier_at(event.time), &event.state);
            self.integrator.restart(event.time, event.state, f);
            self.events += 1;
            let chatter = self.chatter;
            self.chatter = if event.time - chatter.0 < CHATTER_SPACING {
                (event.time, chatter.1 + 1)
            } else {
                (event.time, 1)
            };
        }
        event
    }

    /// Whether the step with continuous extension `dense` leaves the domain; if so, notes where and restarts the
    /// integrator there, so that the next call reports it.
    fn leaves_domain<D: Interpolant<3>>(&mut self, dense: &D, samples: usize) -> bool {
        let Some(exit) = self.find_domain_exit(dense, samples) else {
            return false;
        };
        self.domain_exit = Some(exit);
        let (t, y) = (exit.last_time(), dense.eval(exit.last_time()));
        let f = self
            .dynamics
            .rhs_carried(self.active_region, &self.carrier_at(t), &y);
        self.integrator.restart(t, y, f);
        true
    }

    fn fail_at(&mut self, err: SimError) -> SimError {
        let t = err.last_time();
        if t >= self.time {
            let state = match (self.integrator.dense(), err) {
                (
                    _,
                    SimError::LeftDomain { state, .. } | SimError::RollingBackwards { state, .. },
                ) => state,
                (Some(d), _) if d.t_start() <= t && t <= d.t_end() => d.eval(t),
                _ => *self.integrator.y(),
            };
            // Only a sound state becomes the last valid one (a forged FMU state can hold an integrator that is
            // not); otherwise the communication state stays.
            if state.iter().all(|x| x.is_finite()) {
                self.state = state;
                self.state_region = Region::of(self.state[QL], self.dynamics.tyre.q_crit);
                self.time = t;
            }
        }
        err
    }

    /// The first time in the step where |q_L| passes the domain limit, the interpolant stops being finite, or the
    /// wheel's rolling speed reaches 0; the rolling speed is scanned at the `samples` points region changes are
    /// found at, so that a dip below 0 that recovers within the step is found too.
    fn find_domain_exit<D: Interpolant<3>>(&self, dense: &D, samples: usize) -> Option<SimError> {
        let outside = |t: f64| !self.dynamics.ql_in_domain(dense.eval_component(t, QL));
        let rolling = |t: f64| {
            self.carrier_at(t)
                .rolling_speed(dense.eval_component(t, PSI))
        };
        if let Some((before, at)) = self.first_backwards_sample(dense, samples) {
            let (t_in, _) = bisect(before, at, EVENT_TIME_TOLERANCE, |t| {
                outside(t) || rolling(t) <= 0.0
            });
            if !outside(t_in) {
                return Some(SimError::RollingBackwards {
                    time: t_in,
                    state: dense.eval(t_in),
                    u: rolling(t_in),
                });
            }
        }
        let (t0, t1) = (dense.t_start(), dense.t_end());
        if !outside(t1) {
            return None;
        }
        let (t_in, _) = bisect(t0, t1, EVENT_TIME_TOLERANCE, outside);
        Some(SimError::LeftDomain {
            time: t_in,
            state: dense.eval(t_in),
            ql_limit: self.dynamics.ql_limit(),
        })
    }

    /// The first of `samples` equally spaced points of the step (its end included) where the rolling speed
    /// u = v_J·e_t(ψ) is ≤ 0, with the point before it. Most steps are cleared without a sine: u(t) ≥ u(t1) −
    /// |v_J(t) − v_J(t1)| − |v_J(t1)|·|ψ(t) − ψ(t1)|, since e_t is a unit vector that turns at the rate of ψ.
    fn first_backwards_sample<D: Interpolant<3>>(
        &self,
        dense: &D,
        samples: usize,
    ) -> Option<(f64, f64)> {
        let (t0, t1) = (dense.t_start(), dense.t_end());
        let at_end = self.carrier_at(t1);
        let psi_end = dense.eval_component(t1, PSI);
        let u_end = at_end.rolling_speed(psi_end);
        let sample = |k: usize| t0 + (t1 - t0) * (k as f64 / samples as f64);
        if u_end > 0.0 {
            // |v|₁ ≥ |v|₂ bounds both without a square root.
            let speed = at_end.v.abs() + at_end.v_y.abs();
            let drift = self
                .rate
                .map_or(0.0, |r| (r.v.abs() + r.v_y.abs()) * (t1 - t0));
            let turn = (1..samples)
                .map(|k| (dense.eval_component(sample(k), PSI) - psi_end).abs())
                .fold(0.0, f64::max);
            if u_end - drift - speed * turn > 0.0 {
                return None;
            }
        }
        let mut before = t0;
        for k in 1..=samples {
            let t = if k == samples { t1 } else { sample(k) };
            if self
                .carrier_at(t)
                .rolling_speed(dense.eval_component(t, PSI))
                <= 0.0
            {
                return Some((before, t));
            }
            before = t;
        }
        None
    }

    /// The surface the current region is left through at `q`, with the region beyond, if q is outside.
    fn exit(&self, q: f64, disarmed: Option<Disarmed>) -> Option<(Surface, Region)> {
        let qc = self.dynamics.tyre.q_crit;
        // A disarmed surface is moved REARM_DISTANCE towards the side q_L came from.
        let shift = |level: f64| match disarmed {
            Some(d) if d.level == level => -d.side * REARM_DISTANCE,
            _ => 0.0,
        };
        if let Some((s, beyond)) = self.active_region.lower() {
            let level = s.level(qc);
            if q < level + shift(level) {
                return Some((s, beyond));
            }
        }
        if let Some((s, beyond)) = self.active_region.upper() {
            let level = s.level(qc);
            if q >= level + shift(level) {
                return Some((s, beyond));
            }
        }
        None
    }

    /// The first region change among `samples` equally spaced points of the step, and which surface is disarmed
    /// after the points scanned. Changes nothing.
    fn scan<D: Interpolant<3>>(
        &self,
        dense: &D,
        samples: usize,
    ) -> (Option<Exit>, Option<Disarmed>) {
        let (t0, t1) = (dense.t_start(), dense.t_end());
        let mut disarmed = self.disarmed;
        let mut t_prev = t0;
        for k in 1..=samples {
            let t = if k == samples {
                t1
            } else {
                t0 + (t1 - t0) * (k as f64 / samples as f64)
            };
            let q = dense.eval_component(t, QL);
            if let Some((surface, to)) = self.exit(q, disarmed) {
                return (
                    Some(Exit {
                        surface,
                        to,
                        bracket: (t_prev, t),
                    }),
                    disarmed,
                );
            }
            if let Some(d) = disarmed {
                if d.side * (q - d.level) >= REARM_DISTANCE {
                    disarmed = None;
                }
            }
            t_prev = t;
        }
        (None, disarmed)
    }

    /// Scans the last step at `samples` equally spaced points for the first region change and locates it;
    /// updates which surface is disarmed.
    fn find_event<D: Interpolant<3>>(&mut self, dense: &D, samples: usize) -> Option<Event> {
        let (found, disarmed) = self.scan(dense, samples);
        let Some(Exit {
            surface,
            to,
            bracket: (t_prev, t),
        }) = found
        else {
            self.disarmed = disarmed;
            return None;
        };
        let (_, t_hit) = bisect(t_prev, t, EVENT_TIME_TOLERANCE, |s| {
            self.exit(dense.eval_component(s, QL), disarmed).is_some()
        });
        let level = surface.level(self.dynamics.tyre.q_crit);
        let side = if to.code() > self.active_region.code() {
            1.0
        } else {
            -1.0
        };
        self.disarmed = Some(Disarmed { level, side });
        Some(Event {
            time: t_hit,
            surface,
            from: self.active_region,
            to,
            state: dense.eval(t_hit),
        })
    }
}

impl Persist for Event {
    fn save(&self, w: &mut Writer) {
        self.time.save(w);
        self.surface.save(w);
        self.from.save(w);
        self.to.save(w);
        self.state.save(w);
    }
    fn load(r: &mut Reader) -> Result<Event, SnapshotError> {
        Ok(Event {
            time: f64::load(r)?,
            surface: Surface::load(r)?,
            from: Region::load(r)?,
            to: Region::load(r)?,
            state: State::load(r)?,
        })
    }
}

impl Persist for Disarmed {
    fn save(&self, w: &mut Writer) {
        self.level.save(w);
        self.side.save(w);
    }
    fn load(r: &mut Reader) -> Result<Disarmed, SnapshotError> {
        Ok(Disarmed {
            level: f64::load(r)?,
            side: f64::load(r)?,
        })
    }
}

impl Persist for SimError {
    fn save(&self, w: &mut Writer) {
        match *self {
            SimError::LeftDomain {
                time,
                state,
                ql_limit,
            } => {
                w.put_u8(0);
                time.save(w);
                state.save(w);
                ql_limit.save(w);
            }
            SimError::Stalled { time, h } => {
                w.put_u8(1);
                time.save(w);
                h.save(w);
            }
            SimError::Chattering { time } => {
                w.put_u8(2);
                time.save(w);
            }
            SimError::RollingBackwards { time, state, u } => {
                w.put_u8(3);
                time.save(w);
                state.save(w);
                u.save(w);
            }
        }
    }
    fn load(r: &mut Reader) -> Result<SimError, SnapshotError> {
        match r.u8("a simulation error")? {
            0 => Ok(SimError::LeftDomain {
                time: f64::load(r)?,
                state: State::load(r)?,
                ql_limit: f64::load(r)?,
            }),
            1 => Ok(SimError::Stalled {
                time: f64::load(r)?,
                h: f64::load(r)?,
            }),
            2 => Ok(SimError::Chattering {
                time: f64::load(r)?,
            }),
            3 => Ok(SimError::RollingBackwards {
                time: f64::load(r)?,
                state: State::load(r)?,
                u: f64::load(r)?,
            }),
            v => Err(SnapshotError::BadValue {
                what: "a simulation error",
                value: v.into(),
            }),
        }
    }
}

/// The whole simulation, integrator included: a restored one continues exactly as the saved one would have.
/// The equations are rebuilt from the parameters, which gives the same bits.
impl Simulation {
    /// Whether a restored simulation is one that [`Simulation::new`] and stepping can produce: valid parameters,
    /// finite speed, time and state, a sound integrator. Names what is not.
    pub fn check_restored(&self) -> Result<(), String> {
        self.dynamics
            .params
            .validate()
            .map_err(|e| format!("the simulation's parameters: {e}"))?;
        let inputs = self
            .carrier
            .as_array()
            .into_iter()
            .chain(self.carrier_rate().as_array());
        if !inputs.chain([self.inputs_at]).all(f64::is_finite)
            || !self.time.is_finite()
            || !self.state.iter().all(|x| x.is_finite())
        {
            return Err("the simulation's speed, time or state is not finite".to_owned());
        }
        // Stepping never leaves a state outside the domain: a failed step keeps the last valid one, and the
        // integrator's own position is the end of an accepted step or a point located inside one.
        if !self.dynamics.ql_in_domain(self.integrator.y()[QL]) {
            return Err(format!(
                "the integrator's qL = {} is outside the model's domain",
                self.integrator.y()[QL]
            ));
        }
        if !self.dynamics.ql_in_domain(self.state[QL]) {
            return Err(format!(
                "qL = {} is outside the model's domain",
                self.state[QL]
            ));
        }
        // A disarmed surface is one of the three, with q_L on one side of it; anything else could make the event
        // search find the same crossing again at the same time, forever.
        let qc = self.dynamics.tyre.q_crit;
        let is_surface = |level: f64| Surface::ALL.iter().any(|s| s.level(qc) == level);
        if self
            .disarmed
            .is_some_and(|d| !is_surface(d.level) || d.side.abs() != 1.0)
        {
            return Err("the disarmed surface is not one of the switching surfaces".to_owned());
        }
        if self.chatter.0.is_nan() {
            return Err("the last crossing's time is NaN".to_owned());
        }
        // A deferred crossing is where the integrator restarted, ahead of the communication time, into the region
        // it integrates with.
        if let Some(e) = self.deferred {
            let consistent = e.time == self.integrator.t()
                && e.time > self.time
                && e.to == self.active_region
                && e.state.iter().all(|x| x.is_finite());
            if !consistent {
                return Err(format!(
                    "the crossing deferred to t = {} does not belong to the integrator at t = {}",
                    e.time,
                    self.integrator.t()
                ));
            }
        }
        self.integrator.soundness()?;
        // The integrator is at the communication time or ahead of it by one step whose dense output covers it.
        let t = self.integrator.t();
        let covered = self
            .integrator
            .dense()
            .is_some_and(|d| d.t_start() <= self.time && self.time <= d.t_end() && d.t_end() == t);
        if t < self.time || (t > self.time && !covered) {
            return Err(format!(
                "the integrator is at t = {t}, which does not cover the communication time {}",
                self.time
            ));
        }
        Ok(())
    }
}

impl Persist for Simulation {
    fn save(&self, w: &mut Writer) {
        self.dynamics.params.save(w);
        self.carrier.save(w);
        self.rate.save(w);
        self.inputs_at.save(w);
        self.active_region.save(w);
        self.dense_region.save(w);
        self.integrator.save(w);
        self.disarmed.save(w);
        self.domain_exit.save(w);
        self.time.save(w);
        self.state.save(w);
        self.state_region.save(w);
        self.events.save(w);
        self.replaced.save(w);
        self.deferred.save(w);
        self.chatter.0.save(w);
        u64::from(self.chatter.1).save(w);
    }
    fn load(r: &mut Reader) -> Result<Simulation, SnapshotError> {
        Ok(Simulation {
            dynamics: Dynamics::new(Parameters::load(r)?),
            carrier: Carrier::load(r)?,
            rate: Option::load(r)?,
            inputs_at: f64::load(r)?,
            active_region: Region::load(r)?,
            dense_region: Region::load(r)?,
            integrator: Dop853::load(r)?,
            disarmed: Option::load(r)?,
            domain_exit: Option::load(r)?,
            time: f64::load(r)?,
            state: State::load(r)?,
            state_region: Region::load(r)?,
            events: u64::load(r)?,
            replaced: Option::load(r)?,
            deferred: Option::load(r)?,
            chatter: (f64::load(r)?, {
                let count = u64::load(r)?;
                u32::try_from(count).map_err(|_| SnapshotError::BadValue {
                    what: "the chattering count",
                    value: count,
                })?
            }),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{OMEGA, PSI};

    fn run(speed: f64, x0: State, t_end: f64, tol: f64) -> (Simulation, Vec<Event>) {
        let mut sim = Simulation::new(Parameters::default(), speed, x0, 0.0, tol);
        let mut events = Vec::new();
        sim.advance_to(t_end, |e| {
            events.push(*e);
            false
        })
        .unwrap();
        (sim, events)
    }

    #[test]
    fn events_alternate_and_sit_on_their_surfaces() {
        let (sim, events) = run(1.0, State::new(0.01, 0.0, 0.0), 10.0, 1e-10);
        assert!(events.len() > 20, "{} events", events.len());
        let qc = sim.dynamics().tyre.q_crit;
        for w in events.windows(2) {
            assert_eq!(w[0].to, w[1].from);
            assert!(w[1].time > w[0].time);
        }
        for e in &events {
            assert!((e.state[QL] - e.surface.level(qc)).abs() < 1e-11, "{e:?}");
            assert_eq!(Region::of(e.state[QL], qc), e.to, "{e:?}");
        }
    }

    #[test]
    fn straight_line_motion_stays_put() {
        // The origin is an equilibrium: no events, no drift, at any speed.
        for v in [0.5, 1.0, 6.5] {
            let (sim, events) = run(v, State::zeros(), 10.0, 1e-9);
            assert!(events.is_empty());
            assert_eq!(*sim.state(), State::zeros());
        }
    }

    #[test]
    fn grazing_start_does_not_chatter() {
        // Start on q_L = 0 with dq_L/dt = 0: V sin ψ = (a − l) Ω. The trajectory leaves the surface tangentially.
        let p = Parameters::default();
        let v = 1.0;
        let psi: f64 = 0.02;
        let omega = v * psi.sin() / (p.a - p.l);
        let (sim, events) = run(v, State::new(psi, omega, 0.0), 2.0, 1e-10);
        // Compare with a start a hair off the surface: the same trajectory to tolerance, a similar event count.
        let (near, near_events) = run(v, State::new(psi, omega, 1e-15), 2.0, 1e-10);
        assert!(
            (sim.state() - near.state()).norm() < 1e-7,
            "{} vs {}",
            sim.state(),
            near.state()
        );
        assert!(
            events.len() <= near_events.len() + 2,
            "{} vs {}",
            events.len(),
            near_events.len()
        );
        assert!(sim.stats().accepted < 5_000);
    }

    #[test]
    fn blow_up_is_reported_with_the_last_valid_state() {
        // docs/model.md: from (1.5, 10, 0) at V between 4 and 8 m/s q_L grows without bound.
        // From (0, 20, 0.1) at V = 2: qL Omega exceeds the rolling speed and eq. (4) blows up while the wheel
        // still rolls forwards. (The classic start (1.5, 10, 0) at V = 6 swings the wheel past 90 degrees first:
        // see the next test.)
        let mut sim = Simulation::new(
            Parameters::default(),
            2.0,
            State::new(0.0, 20.0, 0.1),
            0.0,
            1e-9,
        );
        let err = sim.advance_to(10.0, |_| false).unwrap_err();
        let SimError::LeftDomain {
            time,
            state,
            ql_limit,
        } = err
        else {
            panic!("{err}")
        };
        assert!(time > 0.0 && time < 10.0);
        assert_eq!(sim.time(), time);
        assert!(sim.state().iter().all(|x| x.is_finite()));
        assert!((state[QL].abs() - ql_limit).abs() < 1e-6 * ql_limit);
        assert!(state[PSI].is_finite() && state[OMEGA].is_finite());
        // Further steps fail at the same point.
        let again = sim.advance_to(11.0, |_| false).unwrap_err();
        assert_eq!(again.last_time(), time);
    }

    #[test]
    fn parameters_too_stiff_for_any_step_stall_instead_of_hanging() {
        // f1 = 1e297 N/m passes the parameters' checks (finite, positive) but needs steps of about 1e-297 s.
        let p = Parameters {
            f1: 1e297,
            ..Parameters::default()
        };
        assert!(p.validate().is_ok());
        let mut sim = Simulation::new(p, 1.0, State::new(0.1, 0.0, 0.0), 0.0, 1e-9);
        let err = sim.advance_to(0.01, |_| false).unwrap_err();
        let SimError::Stalled { time, h } = err else {
            panic!("{err}")
        };
        assert!(h < MIN_STEP_IN_SECONDS && time < 1e-9, "{err}");
        assert!(err.to_string().contains("stalled"), "{err}");
        // A stiffness whose steps stay above the floor but need far more of them than any physical run ends at
        // the step budget.
        let stiff = Parameters {
            f1: 1e16,
            ..Parameters::default()
        };
        let mut sim = Simulation::new(stiff, 1.0, State::new(0.1, 0.0, 0.0), 0.0, 1e-9);
        let err = sim.advance_to(0.01, |_| false).unwrap_err();
        assert!(matches!(err, SimError::Stalled { .. }), "{err}");
        // The default run never comes near the floor or the budget.
        let (sim, _) = run(1.0, State::new(0.01, 0.0, 0.0), 40.0, 1e-12);
        assert!(sim.time() == 40.0);
    }

    #[test]
    fn a_wheel_turned_past_ninety_degrees_would_roll_backwards_and_the_run_stops_there() {
        let mut sim = Simulation::new(
            Parameters::default(),
            6.0,
            State::new(1.5, 10.0, 0.0),
            0.0,
            1e-9,
        );
        let err = sim.advance_to(10.0, |_| false).unwrap_err();
        let SimError::RollingBackwards { time, state, u } = err else {
            panic!("{err}")
        };
        // u = V cos(psi) reaches 0 where psi reaches pi/2, located to the bisection's bracket.
        assert!(
            (state[PSI] - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
            "{}",
            state[PSI]
        );
        assert!(u.abs() < 1e-8, "{u}");
        assert_eq!(sim.time(), time);
        assert_eq!(sim.state(), &state);
        assert!(err.to_string().contains("rolling speed u"), "{err}");
        // A carrier heading the other way (V < 0) is fine as long as the wheel trails behind it: psi = pi.
        let mut reversed = Simulation::new(
            Parameters::default(),
            -1.0,
            State::new(std::f64::consts::PI, 0.0, 0.0),
            0.0,
            1e-9,
        );
        reversed.advance_to(1.0, |_| false).unwrap();
    }

    /// A step of length h in which the yaw swings out and back: ψ(t) = base + 0.2 sin(π t / h), towed straight
    /// (u = V cos ψ).
    struct Swing {
        h: f64,
        base: f64,
    }

    impl Interpolant<3> for Swing {
        fn t_start(&self) -> f64 {
            0.0
        }
        fn t_end(&self) -> f64 {
            self.h
        }
        fn eval(&self, t: f64) -> State {
            State::new(self.eval_component(t, PSI), 0.0, 0.0)
        }
        fn eval_component(&self, t: f64, i: usize) -> f64 {
            if i == PSI {
                self.base + 0.2 * (std::f64::consts::PI * t / self.h).sin()
            } else {
                0.0
            }
        }
    }

    #[test]
    fn a_rolling_speed_that_dips_below_zero_inside_a_step_is_found_where_it_first_reaches_zero() {
        use std::f64::consts::{FRAC_PI_2, PI};
        let sim = Simulation::new(Parameters::default(), 1.0, State::zeros(), 0.0, 1e-9);
        // From 1.5 rad out to 1.7 and back: u > 0 at both ends of the step, < 0 in its middle.
        let dip = Swing { h: 0.05, base: 1.5 };
        assert!(
            sim.carrier_at(dip.h)
                .rolling_speed(dip.eval_component(dip.h, PSI))
                > 0.0
        );
        let Some(SimError::RollingBackwards { time, u, .. }) =
            sim.find_domain_exit(&dip, EVENT_SAMPLES)
        else {
            panic!("the dip inside the step is missed")
        };
        // Closed form: ψ = π/2 first at sin(π t / h) = (π/2 − 1.5)/0.2.
        let expected = dip.h / PI * ((FRAC_PI_2 - 1.5) / 0.2).asin();
        assert!((time - expected).abs() < 1e-12, "{time} vs {expected}");
        assert!(u.abs() < 1e-11, "{u}");
        // A swing that stays short of 90° is no exit.
        let shallow = Swing { h: 0.05, base: 1.0 };
        assert!(sim.find_domain_exit(&shallow, EVENT_SAMPLES).is_none());
    }

    #[test]
    fn stopping_at_every_event_finds_the_events_of_an_uninterrupted_run_and_defers_those_past_a_point(
    ) {
        let x0 = State::new(0.1, 0.0, 0.0);
        let (one, events) = run(1.0, x0, 3.0, 1e-9);
        assert!(events.len() > 5, "{} events", events.len());
        let mut cut = Simulation::new(Parameters::default(), 1.0, x0, 0.0, 1e-9);
        let (mut stops, mut deferred, mut k) = (Vec::new(), 0, 1);
        while cut.time() < 3.0 {
            let target = (k as f64 * 1e-3).min(3.0);
            match cut.advance_to(target, |_| true).unwrap() {
                Some(e) => {
                    assert_eq!(cut.time(), e.time);
                    assert_eq!(
                        cut.region(),
                        e.from,
                        "the left limit until the event is completed"
                    );
                    assert!(cut.complete_event() && cut.region() == e.to);
                    assert!(!cut.complete_event(), "an event completes once");
                    stops.push(e);
                }
                None => {
                    k += 1;
                    deferred += usize::from(cut.deferred.is_some());
                }
            }
        }
        assert_eq!(stops, events);
        assert!(
            deferred > 0,
            "some crossings lie past a communication point"
        );
        assert_eq!(one.stats(), cut.stats());
        assert_eq!(one.state(), cut.state());
    }

    #[test]
    fn communication_points_do_not_change_the_internal_steps() {
        let x0 = State::new(0.01, 0.0, 0.0);
        let (one, _) = run(1.0, x0, 10.0, 1e-9);
        let mut cut = Simulation::new(Parameters::default(), 1.0, x0, 0.0, 1e-9);
        let mut t = 0.0;
        for i in 0..10_000 {
            t = (i + 1) as f64 * 1e-3;
            cut.advance_to(t, |_| false).unwrap();
        }
        assert_eq!(t, 10.0);
        assert_eq!(one.stats(), cut.stats());
        assert!((one.state() - cut.state()).norm() < 1e-12);
    }

    #[test]
    fn a_restored_state_whose_surfaces_lie_too_close_is_refused_and_chattering_ends_the_run() {
        let mut sim = Simulation::new(
            Parameters::default(),
            1.0,
            State::new(0.01, 0.0, 0.0),
            0.0,
            1e-9,
        );
        sim.advance_to(0.3, |_| false).unwrap();
        assert_eq!(sim.check_restored(), Ok(()));
        let mut w = Writer::new();
        sim.save(&mut w);
        let mut bytes = w.into_bytes();
        // f2 (the eighth parameter) with its exponent byte changed: q_crit ≈ 5e-30 m, below the re-arm distance,
        // and the saved region no longer the one q_L is in.
        bytes[7 * 8 + 7] = 58;
        let mut forged = Simulation::load(&mut Reader::new(&bytes)).unwrap();
        assert!(forged.dynamics().tyre.q_crit < 1e-20);
        assert!(forged.check_restored().unwrap_err().contains("q_crit"));
        // Run anyway: the event search chatters between the surfaces, and the guard ends it.
        let mut copy = forged.clone();
        let mut events = 0;
        let err = forged
            .advance_to(0.35, |_| {
                events += 1;
                false
            })
            .unwrap_err();
        assert!(matches!(err, SimError::Chattering { .. }), "{err}");
        assert!(events <= CHATTER_EVENTS as usize + 3, "{events} events");
        assert!(forged.state().iter().all(|x| x.is_finite()));
        // Returning at every crossing (FMI 3.0's Event Mode) ends the same way: the count spans the calls.
        let mut calls = 0;
        let err = loop {
            calls += 1;
            match copy.advance_to(0.35, |_| true) {
                Ok(Some(_)) => assert!(copy.complete_event()),
                Ok(None) => panic!("the forged run reached its end"),
                Err(e) => break e,
            }
        };
        assert!(matches!(err, SimError::Chattering { .. }), "{err}");
        assert!(calls <= CHATTER_EVENTS as usize + 3, "{calls} calls");
    }
}

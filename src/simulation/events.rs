//! The events of a run: crossings of the tyre's switching surfaces, found by sampling the switching functions
//! on each step's dense output and located by bisection; leaving the model's domain; the wheel rolling
//! backwards.

use super::*;
use crate::dynamics::PSI;
use crate::shimmy::Mark;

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

/// The surface a region change must cross again before it counts, and the side q_L is on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Disarmed {
    pub(super) surface: Surface,
    pub(super) side: f64,
}

/// A region change found between two samples of a step, before it is located.
#[derive(Clone, Copy, Debug)]
pub(super) struct Exit {
    /// The surface the active region is left through.
    pub(super) surface: Surface,
    /// The region beyond it.
    pub(super) to: Region,
    /// The samples it lies between.
    pub(super) bracket: (f64, f64),
}

impl Simulation {
    /// After an accepted step with continuous extension `dense`: notes where the solution leaves the domain, or
    /// locates the first region change, restarts the integrator there in the new region and returns it.
    pub(super) fn settle<D: Interpolant<3>>(&mut self, dense: &D, samples: usize) -> Option<Event> {
        self.dense_region = self.active_region;
        if self.leaves_domain(dense, samples) {
            return None;
        }
        let event = self.find_event(dense, samples);
        // The step's solution holds up to the event, where the integrator restarts.
        let end = event.map_or(dense.t_end(), |e| e.time);
        let yaw = self.carrier_yaw();
        self.monitor
            .scan(dense, &yaw, (dense.t_start(), end), samples);
        if let Some(event) = event {
            if event.surface == Surface::Zero && event.to == Region::AdhesionPos {
                self.monitor.note(Mark::Section {
                    time: event.time,
                    angle: event.state[PSI] - yaw.theta(event.time),
                });
            }
            self.active_region = event.to;
            let f = self.model_at(event.time).rhs_carried(
                event.to,
                &self.carrier_at(event.time),
                &event.state,
            );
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
    pub(super) fn leaves_domain<D: Interpolant<3>>(&mut self, dense: &D, samples: usize) -> bool {
        let Some(exit) = self.find_domain_exit(dense, samples) else {
            return false;
        };
        self.domain_exit = Some(exit);
        let (t, y) = (exit.last_time(), dense.eval(exit.last_time()));
        let f = self
            .model_at(t)
            .rhs_carried(self.active_region, &self.carrier_at(t), &y);
        self.integrator.restart(t, y, f);
        true
    }

    pub(super) fn fail_at(&mut self, err: SimError) -> SimError {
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
                self.time = t;
                self.follow_ramp();
                self.state_region = Region::of(self.state[QL], self.dynamics.tyre.q_crit);
            }
        }
        err
    }

    /// The first time in the step where |q_L| passes the domain limit, the interpolant stops being finite, or the
    /// wheel's rolling speed reaches 0; the rolling speed is scanned at the `samples` points region changes are
    /// found at, so that a dip below 0 that recovers within the step is found too.
    pub(super) fn find_domain_exit<D: Interpolant<3>>(
        &self,
        dense: &D,
        samples: usize,
    ) -> Option<SimError> {
        let outside = |t: f64| !self.model_at(t).ql_in_domain(dense.eval_component(t, QL));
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
            ql_limit: self.model_at(t_in).ql_limit(),
        })
    }

    /// The first of `samples` equally spaced points of the step (its end included) where the rolling speed
    /// u = v_J·e_t(ψ) is ≤ 0, with the point before it. Most steps are cleared without a sine: u(t) ≥ u(t1) −
    /// |v_J(t) − v_J(t1)| − |v_J(t1)|·|ψ(t) − ψ(t1)|, since e_t is a unit vector that turns at the rate of ψ.
    pub(super) fn first_backwards_sample<D: Interpolant<3>>(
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

    /// The surface the current region is left through at `q` when the surfaces are at `qc` (the q_crit of the
    /// model at that instant), with the region beyond, if q is outside.
    pub(super) fn exit(
        &self,
        qc: f64,
        q: f64,
        disarmed: Option<Disarmed>,
    ) -> Option<(Surface, Region)> {
        // A disarmed surface is moved REARM_DISTANCE towards the side q_L came from.
        let shift = |surface: Surface| match disarmed {
            Some(d) if d.surface == surface => -d.side * REARM_DISTANCE,
            _ => 0.0,
        };
        if let Some((s, beyond)) = self.active_region.lower() {
            if q < s.level(qc) + shift(s) {
                return Some((s, beyond));
            }
        }
        if let Some((s, beyond)) = self.active_region.upper() {
            if q >= s.level(qc) + shift(s) {
                return Some((s, beyond));
            }
        }
        None
    }

    /// q_crit at time `t`: where the switching surfaces are then.
    fn q_crit_at(&self, t: f64) -> f64 {
        match &self.ramp {
            Some(ramp) => ramp.dynamics(t).tyre.q_crit,
            None => self.dynamics.tyre.q_crit,
        }
    }

    /// The first region change among `samples` equally spaced points of the step, and which surface is disarmed
    /// after the points scanned. Changes nothing.
    pub(super) fn scan<D: Interpolant<3>>(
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
            let (q, qc) = (dense.eval_component(t, QL), self.q_crit_at(t));
            if let Some((surface, to)) = self.exit(qc, q, disarmed) {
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
                if d.side * (q - d.surface.level(qc)) >= REARM_DISTANCE {
                    disarmed = None;
                }
            }
            t_prev = t;
        }
        (None, disarmed)
    }

    /// Scans the last step at `samples` equally spaced points for the first region change and locates it;
    /// updates which surface is disarmed.
    pub(super) fn find_event<D: Interpolant<3>>(
        &mut self,
        dense: &D,
        samples: usize,
    ) -> Option<Event> {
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
            let q = dense.eval_component(s, QL);
            self.exit(self.q_crit_at(s), q, disarmed).is_some()
        });
        let side = if to.code() > self.active_region.code() {
            1.0
        } else {
            -1.0
        };
        self.disarmed = Some(Disarmed { surface, side });
        Some(Event {
            time: t_hit,
            surface,
            from: self.active_region,
            to,
            state: dense.eval(t_hit),
        })
    }
}

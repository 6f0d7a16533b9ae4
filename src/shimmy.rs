//! The shimmy as it happens: each extremum of the articulation ψ − θ, the caster's yaw relative to its carrier
//! (where Ω − θ̇ changes sign), located on the integrator's dense output, and the periods between upward crossings
//! of the section q_L = 0 (a switching surface, which the run locates anyway), with max|ψ − θ| over each period and
//! its change from the period before. On the paper's fixed carrier θ = 0 and the articulation is ψ; on a carrier
//! that yaws (a trailer behind a car that turns or snakes) the shimmy is the motion relative to it. These are monitors, not switching
//! surfaces: locating them restarts nothing, so the run's steps and results are the same with them as without
//! (docs/model.md, "Shimmy monitors"). In Model Exchange the importer's events on Ω feed the same monitor
//! (`crate::model_exchange::ContinuousModel::observe`).

use crate::dynamics::{Carrier, OMEGA, PSI};
use crate::integrator::{bisect, Interpolant};
use crate::snapshot::{persist_fields, Persist, Reader, SnapshotError, Writer};

/// Extrema are located to this many seconds (the bracket of the bisection on the dense output).
pub const EXTREMUM_TIME_TOLERANCE: f64 = 1e-12;

/// What the monitor hears of, at its time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mark {
    /// ψ − θ has an extremum: a maximum where Ω − θ̇ goes from positive to negative.
    Extremum {
        /// Time, s.
        time: f64,
        /// ψ − θ there, rad.
        angle: f64,
        /// Whether it is a maximum.
        maximum: bool,
    },
    /// q_L crosses 0 upwards (into the positive adhesion region), where ψ − θ is `angle`.
    Section {
        /// Time, s.
        time: f64,
        /// ψ there, rad.
        angle: f64,
    },
}

impl Mark {
    fn time(&self) -> f64 {
        match *self {
            Mark::Extremum { time, .. } | Mark::Section { time, .. } => time,
        }
    }
}

/// What the monitors show at the communication time. `None` where a value is not defined yet: no extremum of that
/// kind so far, or fewer than one (for `growth` two) complete periods.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Shimmy {
    /// The latest maximum of the articulation ψ − θ: (time, ψ − θ).
    pub max: Option<(f64, f64)>,
    /// The latest minimum of ψ − θ: (time, ψ − θ).
    pub min: Option<(f64, f64)>,
    /// The last complete period, from one upward crossing of q_L = 0 to the next, s.
    pub period: Option<f64>,
    /// max|ψ − θ| over that period, rad.
    pub amplitude: Option<f64>,
    /// The amplitude over the period before's, minus 1.
    pub growth: Option<f64>,
    /// Complete periods so far.
    pub periods: u64,
}

impl Shimmy {
    /// Nothing seen yet.
    pub const NONE: Shimmy = Shimmy {
        max: None,
        min: None,
        period: None,
        amplitude: None,
        growth: None,
        periods: 0,
    };
}

/// The carrier's yaw over a step, which the articulation ψ − θ is measured from: θ and θ̇ as the inputs were set
/// at `at`, advanced at their rates where the master gave them (held otherwise, as the step's right-hand side
/// holds them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarrierYaw {
    theta: f64,
    theta_dot: f64,
    theta_rate: f64,
    theta_dot_rate: f64,
    at: f64,
}

impl CarrierYaw {
    /// The yaw of `carrier` set at `at`, changing at the rates in `rate`.
    pub fn new(carrier: &Carrier, rate: Option<&Carrier>, at: f64) -> CarrierYaw {
        let (theta_rate, theta_dot_rate) = rate.map_or((0.0, 0.0), |r| (r.theta, r.theta_dot));
        CarrierYaw {
            theta: carrier.theta,
            theta_dot: carrier.theta_dot,
            theta_rate,
            theta_dot_rate,
            at,
        }
    }

    /// θ at `t`, rad.
    pub fn theta(&self, t: f64) -> f64 {
        self.theta + self.theta_rate * (t - self.at)
    }

    /// θ̇ at `t`, rad/s.
    pub fn theta_dot(&self, t: f64) -> f64 {
        self.theta_dot + self.theta_dot_rate * (t - self.at)
    }
}

/// The monitor. Marks are noted as the integrator finds them, possibly ahead of the communication time, and take
/// effect in time order once the communication time reaches them: the outputs at a time do not depend on how the
/// run was cut into communication steps.
#[derive(Clone, Debug, PartialEq)]
pub struct Monitor {
    shown: Shimmy,
    /// The last upward crossing of q_L = 0.
    section: Option<f64>,
    /// max|ψ − θ| since then.
    running: f64,
    /// Marks past the communication time, in the order found.
    pending: Vec<Mark>,
    /// The earliest of their times (infinity when there are none): most communication steps end before it, and
    /// then cost one comparison.
    next_due: f64,
}

impl Default for Monitor {
    /// Nothing seen yet. Room for the marks is made here, so that stepping allocates nothing.
    fn default() -> Monitor {
        Monitor {
            shown: Shimmy::default(),
            section: None,
            running: 0.0,
            pending: Vec::with_capacity(MAX_PENDING),
            next_due: f64::INFINITY,
        }
    }
}

impl Monitor {
    /// What the monitors show.
    pub fn shimmy(&self) -> &Shimmy {
        &self.shown
    }

    /// Notes a mark found by the integrator.
    pub fn note(&mut self, mark: Mark) {
        self.next_due = self.next_due.min(mark.time());
        self.pending.push(mark);
    }

    /// Notes the extrema of ψ − θ on `dense` over [`from`, `to`], with the carrier's yaw from `yaw`: the sign of
    /// Ω − θ̇ at `samples` + 1 evenly spaced points, each change bisected to [`EXTREMUM_TIME_TOLERANCE`].
    pub fn scan<D: Interpolant<3>>(
        &mut self,
        dense: &D,
        yaw: &CarrierYaw,
        (from, to): (f64, f64),
        samples: usize,
    ) {
        let samples = samples.max(1);
        let at = |k: usize| from + (to - from) * k as f64 / samples as f64;
        let rate = |t: f64| dense.eval_component(t, OMEGA) - yaw.theta_dot(t);
        let mut before = rate(from);
        for k in 1..=samples {
            let t = if k == samples { to } else { at(k) };
            let omega = rate(t);
            let maximum = before > 0.0 && omega <= 0.0;
            if maximum || (before < 0.0 && omega >= 0.0) {
                let (t_in, t_out) = bisect(at(k - 1), t, EXTREMUM_TIME_TOLERANCE, |s| {
                    let w = rate(s);
                    if maximum {
                        w <= 0.0
                    } else {
                        w >= 0.0
                    }
                });
                let time = 0.5 * (t_in + t_out);
                let angle = dense.eval_component(time, PSI) - yaw.theta(time);
                self.note(Mark::Extremum {
                    time,
                    angle,
                    maximum,
                });
            }
            before = omega;
        }
    }

    /// Drops the marks past `time`: the integrator goes back there with new inputs, and the trajectory they lay
    /// on is no longer the run's.
    pub fn forget_after(&mut self, time: f64) {
        self.pending.retain(|m| m.time() <= time);
        self.next_due = self.earliest_pending();
    }

    /// The earliest time of the pending marks (infinity when there are none), what `next_due` holds.
    fn earliest_pending(&self) -> f64 {
        self.pending
            .iter()
            .map(Mark::time)
            .fold(f64::INFINITY, f64::min)
    }

    /// Applies the marks up to `time`, in time order.
    #[inline]
    pub fn advance(&mut self, time: f64) {
        if time >= self.next_due {
            self.apply_due(time);
        }
    }

    #[cold]
    fn apply_due(&mut self, time: f64) {
        // In place and unstable: neither allocates on the step path (two marks never share a time).
        self.pending
            .sort_unstable_by(|a, b| a.time().total_cmp(&b.time()));
        let due = self.pending.iter().take_while(|m| m.time() <= time).count();
        for i in 0..due {
            let mark = self.pending[i];
            self.apply(mark);
        }
        self.pending.drain(..due);
        self.next_due = self.pending.first().map_or(f64::INFINITY, Mark::time);
    }

    fn apply(&mut self, mark: Mark) {
        match mark {
            Mark::Extremum {
                time,
                angle,
                maximum,
            } => {
                if maximum {
                    self.shown.max = Some((time, angle));
                } else {
                    self.shown.min = Some((time, angle));
                }
                self.running = self.running.max(angle.abs());
            }
            Mark::Section { time, angle } => {
                self.running = self.running.max(angle.abs());
                if let Some(start) = self.section {
                    let amplitude = self.running;
                    self.shown.growth = self.shown.amplitude.map(|before| amplitude / before - 1.0);
                    self.shown.amplitude = Some(amplitude);
                    self.shown.period = Some(time - start);
                    self.shown.periods += 1;
                }
                self.section = Some(time);
                self.running = angle.abs();
            }
        }
    }

    /// Whether a restored monitor is one a run produces: finite values, and no more pending marks than a few
    /// steps find.
    pub fn check_restored(&self) -> Result<(), String> {
        let s = &self.shown;
        let values = [s.max, s.min]
            .into_iter()
            .flatten()
            .flat_map(|(t, p)| [t, p])
            .chain([s.period, s.amplitude, s.growth].into_iter().flatten())
            .chain(self.section)
            .chain([self.running])
            .chain(self.pending.iter().map(Mark::time));
        if values.into_iter().all(f64::is_finite)
            && self.pending.len() <= MAX_PENDING
            && self.next_due.to_bits() == self.earliest_pending().to_bits()
        {
            Ok(())
        } else {
            Err("the shimmy monitor holds a value that no run produces".to_owned())
        }
    }
}

/// More marks than can lie ahead of the communication time: those of the one internal step the integrator may be
/// ahead by, and one event.
const MAX_PENDING: usize = 64;

impl Persist for Mark {
    fn save(&self, w: &mut Writer) {
        match *self {
            Mark::Extremum {
                time,
                angle,
                maximum,
            } => {
                w.put_u8(if maximum { 1 } else { 0 });
                time.save(w);
                angle.save(w);
            }
            Mark::Section { time, angle } => {
                w.put_u8(2);
                time.save(w);
                angle.save(w);
            }
        }
    }
    fn load(r: &mut Reader) -> Result<Mark, SnapshotError> {
        let tag = r.u8("a monitor mark's kind")?;
        let (time, angle) = (f64::load(r)?, f64::load(r)?);
        match tag {
            0 | 1 => Ok(Mark::Extremum {
                time,
                angle,
                maximum: tag == 1,
            }),
            2 => Ok(Mark::Section { time, angle }),
            other => Err(SnapshotError::BadValue {
                what: "a monitor mark's kind",
                value: u64::from(other),
            }),
        }
    }
}

persist_fields!(Shimmy {
    max,
    min,
    period,
    amplitude,
    growth,
    periods
});
persist_fields!(Monitor {
    shown,
    section,
    running,
    pending,
    next_due
});

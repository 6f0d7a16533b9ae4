//! The DOP853 method: one adaptive step at a time with its 7th-order dense output, and the policy that hands a
//! step a communication point cuts short to the cheaper methods of [`super::short_step`].

use nalgebra::SVector;

use super::short_step;
use super::tableau::*;
use super::{Interpolant, Stats, StepError, Tolerances};

/// The order that sets the step-size exponent (the error estimator of DOP853 is treated as order 7).
const ERROR_ORDER: f64 = 7.0;
const SAFETY: f64 = 0.9;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;
/// Short steps taken by the Dormand–Prince pair, after RK4's estimate refused one, before RK4 is tried again.
pub const RK4_PAUSE: u64 = 32;

impl<const N: usize> Interpolant<N> for DenseOutput<N> {
    fn t_start(&self) -> f64 {
        DenseOutput::t_start(self)
    }
    fn t_end(&self) -> f64 {
        DenseOutput::t_end(self)
    }
    fn eval(&self, t: f64) -> SVector<f64, N> {
        DenseOutput::eval(self, t)
    }
    fn eval_component(&self, t: f64, i: usize) -> f64 {
        DenseOutput::eval_component(self, t, i)
    }
}

/// The 7th-order continuous extension of one accepted step, valid on [t_old, t_end] (t_end is the step's end,
/// or the time the step was cut at).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenseOutput<const N: usize> {
    pub(super) t_old: f64,
    pub(super) h: f64,
    pub(super) t_end: f64,
    pub(super) y_old: SVector<f64, N>,
    pub(super) coeffs: [SVector<f64, N>; 7],
}

impl<const N: usize> DenseOutput<N> {
    /// Start of the interval.
    pub fn t_start(&self) -> f64 {
        self.t_old
    }

    /// End of the interval.
    pub fn t_end(&self) -> f64 {
        self.t_end
    }

    /// The interpolant at t (extrapolates outside [t_start, t_end]).
    pub fn eval(&self, t: f64) -> SVector<f64, N> {
        let x = (t - self.t_old) / self.h;
        let c = &self.coeffs;
        let (x, y) = (x, 1.0 - x);
        // y_old + x (c0 + y (c1 + x (c2 + y (c3 + x (c4 + y (c5 + x c6))))))
        let mut acc = c[6] * x;
        acc = (acc + c[5]) * y;
        acc = (acc + c[4]) * x;
        acc = (acc + c[3]) * y;
        acc = (acc + c[2]) * x;
        acc = (acc + c[1]) * y;
        acc = (acc + c[0]) * x;
        self.y_old + acc
    }

    /// One component of the interpolant at t: what event location needs, at a seventh of the cost.
    pub fn eval_component(&self, t: f64, i: usize) -> f64 {
        let x = (t - self.t_old) / self.h;
        let y = 1.0 - x;
        let c = |k: usize| self.coeffs[k][i];
        let acc = (((((c(6) * x + c(5)) * y + c(4)) * x + c(3)) * y + c(2)) * x + c(1)) * y;
        self.y_old[i] + (acc + c(0)) * x
    }
}

/// A DOP853 integrator positioned at (t, y).
#[derive(Clone, Debug, PartialEq)]
pub struct Dop853<const N: usize> {
    pub(super) t: f64,
    pub(super) y: SVector<f64, N>,
    pub(super) f: SVector<f64, N>,
    /// The next step size to try; 0 means "choose one" (at the start).
    pub(super) h: f64,
    pub(super) tol: Tolerances<N>,
    pub(super) dense: Option<DenseOutput<N>>,
    pub(super) stats: Stats,
    /// Short steps to go before RK4 is tried again, after its estimate refused one.
    pub(super) rk4_paused_for: u64,
}

impl<const N: usize> Dop853<N> {
    /// Whether every number an integrator can hold is sound (a restored one must be): finite time, state,
    /// derivative and dense output, a non-negative finite step, positive finite tolerances. Names the first
    /// that is not.
    pub fn soundness(&self) -> Result<(), &'static str> {
        let finite = |v: &SVector<f64, N>| v.iter().all(|x| x.is_finite());
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !self.t.is_finite() || !finite(&self.y) || !finite(&self.f) {
            return Err("the integrator's time, state or derivative is not finite");
        }
        if !(self.h.is_finite() && self.h >= 0.0) {
            return Err("the integrator's step size is not finite and non-negative");
        }
        if self.rk4_paused_for > RK4_PAUSE {
            return Err("the integrator's pause of RK4 is longer than it ever is");
        }
        let controlled = |a: f64| positive(a) || a == f64::INFINITY;
        if !positive(self.tol.rtol)
            || !self.tol.atol.iter().all(|&a| controlled(a))
            || self.tol.controlled() == 0.0
        {
            return Err("the integrator's tolerances are not positive (finite, or infinite for a component left out)");
        }
        let Some(d) = &self.dense else {
            return Ok(());
        };
        if ![d.t_old, d.h, d.t_end].iter().all(|x| x.is_finite())
            || !finite(&d.y_old)
            || !d.coeffs.iter().all(finite)
        {
            return Err("the integrator's dense output is not finite");
        }
        // A step's interpolant spans [t_old, t_old + h] and is read only there (cut at t_end ≤ t_old + h); with
        // its coefficients summing to a finite bound, it cannot overflow inside, and it meets the state at t_end.
        let span_ok = d.h > 0.0 && d.t_old <= d.t_end && d.t_end - d.t_old <= d.h * (1.0 + 1e-12);
        let bounded = (0..N).all(|i| {
            (d.y_old[i].abs() + d.coeffs.iter().map(|c| c[i].abs()).sum::<f64>()).is_finite()
        });
        let meets = (d.eval(d.t_end) - self.y)
            .iter()
            .zip(self.y.iter())
            .all(|(e, y)| e.abs() <= 1e-9 * (1.0 + y.abs()));
        if !(span_ok && bounded && meets) {
            return Err("the integrator's dense output does not belong to its last step");
        }
        Ok(())
    }
}

/// The root mean square over `n` components (the controlled ones: the others are 0 in `v`).
fn rms<const N: usize>(v: &SVector<f64, N>, n: f64) -> f64 {
    (v.norm_squared() / n).sqrt()
}

impl<const N: usize> Dop853<N> {
    /// An integrator at (t0, y0) with f0 = f(t0, y0) already evaluated by the caller.
    pub fn new(t0: f64, y0: SVector<f64, N>, f0: SVector<f64, N>, tol: Tolerances<N>) -> Self {
        Dop853 {
            t: t0,
            y: y0,
            f: f0,
            h: 0.0,
            tol,
            dense: None,
            stats: Stats::default(),
            rk4_paused_for: 0,
        }
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn y(&self) -> &SVector<f64, N> {
        &self.y
    }

    /// f(t, y) at the current point.
    pub fn f(&self) -> &SVector<f64, N> {
        &self.f
    }

    /// The step size the next step will try (0 before the first step).
    pub fn next_step_size(&self) -> f64 {
        self.h
    }

    /// The dense output of the last accepted step.
    pub fn dense(&self) -> Option<&DenseOutput<N>> {
        self.dense.as_ref()
    }

    /// Work done so far.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// The tolerances.
    pub fn tolerances(&self) -> Tolerances<N> {
        self.tol
    }

    /// Moves the integrator to (t, y) with f = f(t, y), typically at an event inside the last step or at a
    /// communication point where an input changed. The step-size history is kept; the dense output of the last
    /// step stays usable up to t if t lies inside it.
    pub fn restart(&mut self, t: f64, y: SVector<f64, N>, f: SVector<f64, N>) {
        self.dense = match self.dense {
            Some(mut d) if d.t_old <= t && t <= d.t_end => {
                d.t_end = t;
                Some(d)
            }
            _ => None,
        };
        self.t = t;
        self.y = y;
        self.f = f;
    }

    fn scale(&self, a: &SVector<f64, N>, b: &SVector<f64, N>) -> SVector<f64, N> {
        self.tol.atol + a.abs().sup(&b.abs()) * self.tol.rtol
    }

    /// Hairer's starting step (Solving ODEs I, §II.4).
    fn initial_step(
        &mut self,
        rhs: &mut impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    ) -> f64 {
        let scale = self.scale(&self.y, &self.y);
        let n = self.tol.controlled();
        let d0 = rms(&self.y.component_div(&scale), n);
        let d1 = rms(&self.f.component_div(&scale), n);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let y1 = self.y + self.f * h0;
        let f1 = rhs(self.t + h0, &y1);
        self.stats.rhs_evals += 1;
        let d2 = rms(&(f1 - self.f).component_div(&scale), n) / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / (ERROR_ORDER + 1.0))
        };
        let h = (100.0 * h0).min(h1);
        if h.is_finite() && h > 0.0 {
            h
        } else {
            1e-6
        }
    }

    /// Takes one accepted step (retrying with smaller steps as the error control demands) and computes its
    /// dense output. A trial whose stages are not finite counts as rejected.
    pub fn step(
        &mut self,
        rhs: &mut impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    ) -> Result<(), StepError> {
        self.step_until(f64::INFINITY, rhs)
    }

    /// As [`Dop853::step`], but ending at `t_max` at the latest, exactly there if it reaches it: a time where the
    /// right-hand side changes (a time event), which no stage passes. Reaching it does not shorten the step size
    /// the next step tries.
    pub fn step_until(
        &mut self,
        t_max: f64,
        rhs: &mut impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    ) -> Result<(), StepError> {
        if self.h == 0.0 {
            self.h = self.initial_step(rhs);
        }
        let exponent = -1.0 / (ERROR_ORDER + 1.0);
        let mut k = [SVector::<f64, N>::zeros(); STAGES_DENSE];
        let mut rejected = false;
        loop {
            let room = t_max - self.t;
            let capped = self.h >= room;
            let h = if capped { room } else { self.h };
            let min_h = 16.0 * f64::EPSILON * self.t.abs().max(h.abs().min(1.0));
            if h.is_nan() || h <= min_h {
                return Err(StepError::StepSizeUnderflow { t: self.t, h });
            }
            k[0] = self.f;
            for s in 1..=STAGES {
                let mut dy = SVector::<f64, N>::zeros();
                for (j, kj) in k.iter().enumerate().take(s) {
                    let a = A[s][j];
                    if a != 0.0 {
                        dy += kj * a;
                    }
                }
                k[s] = rhs(self.t + C[s] * h, &(self.y + dy * h));
            }
            self.stats.rhs_evals += STAGES as u64;
            // Stage 12 was evaluated at y + h Σ b_j k_j: the new solution.
            let mut incr = SVector::<f64, N>::zeros();
            for (j, kj) in k.iter().enumerate().take(STAGES) {
                incr += kj * A[STAGES][j];
            }
            let y_new = self.y + incr * h;
            let f_new = k[STAGES];
            let scale = self.scale(&self.y, &y_new);
            let mut err5 = SVector::<f64, N>::zeros();
            let mut err3 = SVector::<f64, N>::zeros();
            for (j, kj) in k.iter().enumerate().take(STAGES) {
                err5 += kj * E5[j];
                err3 += kj * E3[j];
            }
            let e5 = err5.component_div(&scale).norm_squared();
            let e3 = err3.component_div(&scale).norm_squared();
            let err = if e5 == 0.0 && e3 == 0.0 {
                0.0
            } else {
                h.abs() * e5 / ((e5 + 0.01 * e3) * self.tol.controlled()).sqrt()
            };
            let finite = err.is_finite()
                && y_new.iter().all(|v| v.is_finite())
                && f_new.iter().all(|v| v.is_finite());
            // The dense output's three extra stages must be finite too, or its interpolant is not (near the
            // blow-up an accepted step's extra stages can overflow).
            let dense = (finite && err < 1.0)
                .then(|| self.dense_output(&mut k, h, &y_new, &f_new, rhs))
                .map(|d| DenseOutput {
                    t_end: if capped { t_max } else { d.t_end },
                    ..d
                })
                .filter(|d| d.coeffs.iter().all(|c| c.iter().all(|v| v.is_finite())));
            let finite = finite && (err >= 1.0 || dense.is_some());
            if let Some(dense) = dense {
                let mut factor = if err == 0.0 {
                    MAX_FACTOR
                } else {
                    MAX_FACTOR.min(SAFETY * err.powf(exponent))
                };
                if rejected {
                    factor = factor.min(1.0);
                }
                self.dense = Some(dense);
                self.h = if capped {
                    self.h.max(h * factor)
                } else {
                    h * factor
                };
                self.t = if capped { t_max } else { self.t + h };
                self.y = y_new;
                self.f = f_new;
                self.stats.accepted += 1;
                return Ok(());
            }
            let factor = if finite {
                MIN_FACTOR.max(SAFETY * err.powf(exponent))
            } else {
                MIN_FACTOR
            };
            self.h = h * factor;
            self.stats.rejected += 1;
            rejected = true;
        }
    }

    /// A step from the current time exactly to `t_end` (before the step DOP853 would take next), tried with
    /// classical RK4 with its FSAL third-order estimate, or, where that estimate refuses the step, the
    /// Dormand–Prince 5(4) pair (and for the next [`RK4_PAUSE`] short steps, which are likely as hard). Returns the
    /// step if its estimate meets the tolerances, for [`Dop853::accept_short_step`]; nothing moves either way
    /// (a refusal counts as a rejection).
    pub fn try_short_step(
        &mut self,
        t_end: f64,
        rhs: &mut impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    ) -> Option<short_step::Taken<N>> {
        let start = short_step::Start {
            t: self.t,
            y: &self.y,
            f: &self.f,
            h: t_end - self.t,
            tol: &self.tol,
        };
        // A non-finite stage makes an error estimate NaN or infinite: `meets` refuses it too.
        let meets = |taken: &short_step::Taken<N>| taken.error <= 1.0;
        if self.rk4_paused_for == 0 {
            let rk4 = start.rk4(rhs);
            self.stats.rhs_evals += 4;
            if meets(&rk4) {
                return Some(rk4);
            }
            self.stats.rejected += 1;
            self.rk4_paused_for = RK4_PAUSE;
        } else {
            self.rk4_paused_for -= 1;
        }
        let dopri5 = start.dopri5(rhs);
        self.stats.rhs_evals += 6;
        if !meets(&dopri5) {
            self.stats.rejected += 1;
            return None;
        }
        Some(dopri5)
    }

    /// Moves the integrator to `t_end`, the end of the step [`Dop853::try_short_step`] returned for it (f there
    /// from its last stage, FSAL; the step size DOP853 would try next is kept), and returns the step's dense output.
    pub fn accept_short_step(
        &mut self,
        t_end: f64,
        taken: short_step::Taken<N>,
    ) -> short_step::ShortDense<N> {
        self.stats.accepted += 1;
        self.t = t_end;
        self.y = taken.y;
        self.f = taken.f;
        self.dense = None;
        taken.dense
    }

    fn dense_output(
        &mut self,
        k: &mut [SVector<f64, N>; STAGES_DENSE],
        h: f64,
        y_new: &SVector<f64, N>,
        f_new: &SVector<f64, N>,
        rhs: &mut impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    ) -> DenseOutput<N> {
        for s in STAGES + 1..STAGES_DENSE {
            let mut dy = SVector::<f64, N>::zeros();
            for (j, kj) in k.iter().enumerate().take(s) {
                let a = A[s][j];
                if a != 0.0 {
                    dy += kj * a;
                }
            }
            k[s] = rhs(self.t + C[s] * h, &(self.y + dy * h));
        }
        self.stats.rhs_evals += (STAGES_DENSE - STAGES - 1) as u64;
        let dy = y_new - self.y;
        let mut coeffs = [SVector::<f64, N>::zeros(); 7];
        coeffs[0] = dy;
        coeffs[1] = self.f * h - dy;
        coeffs[2] = dy * 2.0 - (f_new + self.f) * h;
        for (i, row) in D.iter().enumerate() {
            let mut c = SVector::<f64, N>::zeros();
            for (j, kj) in k.iter().enumerate() {
                if row[j] != 0.0 {
                    c += kj * row[j];
                }
            }
            coeffs[3 + i] = c * h;
        }
        DenseOutput {
            t_old: self.t,
            h,
            t_end: self.t + h,
            y_old: self.y,
            coeffs,
        }
    }
}

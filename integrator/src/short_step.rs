//! Steps that a communication point cuts short. When a master changes an input at every communication point, the
//! solution is only continuous there, and every step must end at the next point: DOP853's long steps are cut to
//! the communication step and restarted. Over such a short step lower orders meet the tolerance with far fewer
//! stages than DOP853's 11 new ones and 3 more for its dense output:
//!
//! - classical RK4 (Hairer, Nørsett & Wanner, Solving ODEs I, §II.1) with the third-order estimate that its FSAL
//!   stage f(t + h, y_new) allows, and the cubic Hermite dense output: 4 new stages;
//! - the Dormand–Prince 5(4) pair ("DOPRI5", §II.5, Table 5.2) with its 4th-order dense output (§II.6, the
//!   coefficients of Hairer's `dopri5.f`): 6 new stages.
//!
//! Each one's own error estimate decides; a step neither accepts is left to DOP853.

use std::convert::Infallible;

use nalgebra::SVector;

use super::{Interpolant, Tolerances};

/// Nodes c_i.
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];

/// The Butcher matrix; row 6 holds the 5th-order weights b (the last stage is f(t + h, y_new): FSAL).
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];

/// b − b̂: the 5th-order weights minus the embedded 4th-order ones.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// The dense output's weights of stages 1, 3, 4, 5, 6 and 7.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// The 4th-order continuous extension of a short step on [t_old, t_old + h].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShortDense<const N: usize> {
    t_old: f64,
    h: f64,
    /// y_old, y_new − y_old, and the three correction terms of §II.6.
    r: [SVector<f64, N>; 5],
}

impl<const N: usize> Interpolant<N> for ShortDense<N> {
    fn t_start(&self) -> f64 {
        self.t_old
    }

    fn t_end(&self) -> f64 {
        self.t_old + self.h
    }

    fn eval(&self, t: f64) -> SVector<f64, N> {
        let s = (t - self.t_old) / self.h;
        let u = 1.0 - s;
        let r = &self.r;
        r[0] + (r[1] + (r[2] + (r[3] + r[4] * u) * s) * u) * s
    }

    fn eval_component(&self, t: f64, i: usize) -> f64 {
        let s = (t - self.t_old) / self.h;
        let u = 1.0 - s;
        let r = |k: usize| self.r[k][i];
        r(0) + (r(1) + (r(2) + (r(3) + r(4) * u) * s) * u) * s
    }
}

/// A short step taken: the solution at its end, f there (FSAL), the dense output and the scaled error (≤ 1 meets
/// the tolerances).
pub struct Taken<const N: usize> {
    pub y: SVector<f64, N>,
    pub f: SVector<f64, N>,
    pub dense: ShortDense<N>,
    pub error: f64,
}

/// Where a short step starts: (t, y) with f = f(t, y), the step h to take exactly, and the tolerances.
pub struct Start<'a, const N: usize> {
    pub t: f64,
    pub y: &'a SVector<f64, N>,
    pub f: &'a SVector<f64, N>,
    pub h: f64,
    pub tol: &'a Tolerances<N>,
}

impl<const N: usize> Taken<N> {
    /// The step from (t, y) over h to y_new, with f at both ends, the local error estimate `err` and the dense
    /// output's last correction term (zero: the cubic Hermite interpolant).
    fn new(
        (t, h): (f64, f64),
        (y, y_new): (&SVector<f64, N>, SVector<f64, N>),
        (f0, f1): (SVector<f64, N>, SVector<f64, N>),
        err: SVector<f64, N>,
        correction: SVector<f64, N>,
        tol: &Tolerances<N>,
    ) -> Taken<N> {
        let scale = tol.atol + y.abs().sup(&y_new.abs()) * tol.rtol;
        let error = (err.component_div(&scale).norm_squared() / N as f64).sqrt();
        let mut dense = ShortDense::hermite((t, h), (y, &y_new), (&f0, &f1));
        dense.r[4] = correction;
        Taken {
            y: y_new,
            f: f1,
            dense,
            error,
        }
    }
}

impl<const N: usize> ShortDense<N> {
    /// The cubic Hermite interpolant on [t, t + h] through y0 and y1 with slopes f0 and f1 (the dense output of a
    /// one-step method that gives f at both ends).
    pub fn hermite(
        (t, h): (f64, f64),
        (y0, y1): (&SVector<f64, N>, &SVector<f64, N>),
        (f0, f1): (&SVector<f64, N>, &SVector<f64, N>),
    ) -> ShortDense<N> {
        let dy = y1 - y0;
        let bspl = f0 * h - dy;
        ShortDense {
            t_old: t,
            h,
            r: [*y0, dy, bspl, dy - f1 * h - bspl, SVector::zeros()],
        }
    }
}

impl<const N: usize> Start<'_, N> {
    /// One Dormand–Prince 5(4) step. Six evaluations of `rhs`.
    pub fn dopri5(
        &self,
        rhs: &mut impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    ) -> Taken<N> {
        let Start { t, y, f, h, tol } = *self;
        // The stages written out: the zeros of the tableau cost nothing.
        let a = &A;
        let k1 = *f;
        let k2 = rhs(t + C[1] * h, &(y + k1 * (a[1][0] * h)));
        let k3 = rhs(t + C[2] * h, &(y + (k1 * a[2][0] + k2 * a[2][1]) * h));
        let k4 = rhs(
            t + C[3] * h,
            &(y + (k1 * a[3][0] + k2 * a[3][1] + k3 * a[3][2]) * h),
        );
        let k5 = rhs(
            t + C[4] * h,
            &(y + (k1 * a[4][0] + k2 * a[4][1] + k3 * a[4][2] + k4 * a[4][3]) * h),
        );
        let k6 = rhs(
            t + C[5] * h,
            &(y + (k1 * a[5][0] + k2 * a[5][1] + k3 * a[5][2] + k4 * a[5][3] + k5 * a[5][4]) * h),
        );
        let incr = k1 * a[6][0] + k3 * a[6][2] + k4 * a[6][3] + k5 * a[6][4] + k6 * a[6][5];
        let y_new = y + incr * h;
        let k7 = rhs(t + h, &y_new);
        let err = k1 * E[0] + k3 * E[2] + k4 * E[3] + k5 * E[4] + k6 * E[5] + k7 * E[6];
        let dense = k1 * D[0] + k3 * D[2] + k4 * D[3] + k5 * D[4] + k6 * D[5] + k7 * D[6];
        Taken::new((t, h), (y, y_new), (k1, k7), err * h, dense * h, tol)
    }

    /// One classical RK4 step, with the cubic Hermite dense output and the embedded estimate
    /// b̂ = b + (0, 0, 0, −1/6, 1/6) over (k1, k2, k3, k4, f(t + h, y_new)): it satisfies the four third-order
    /// conditions whatever the weight moved from k4 to the FSAL stage, so y − ŷ = h (k4 − k5)/6 estimates the
    /// third-order error. Four evaluations of `rhs`.
    pub fn rk4(&self, rhs: &mut impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>) -> Taken<N> {
        let Start { t, y, f, h, tol } = *self;
        let Ok((y_new, k4)) =
            classical_rk4(t, y, *f, h, &mut |t, y| Ok::<_, Infallible>(rhs(t, y)));
        let k5 = rhs(t + h, &y_new);
        let err = (k4 - k5) * (h / 6.0);
        Taken::new((t, h), (y, y_new), (*f, k5), err, SVector::zeros(), tol)
    }
}

/// One step of classical RK4 (Hairer, Nørsett & Wanner, §II.1, Table 1.2) from (t, y) over h, with k1 = f(t, y)
/// given: the solution at t + h and the last stage k4. Three evaluations of `rhs`, which may refuse a state (the
/// error is returned at once): the fixed substeps of an FMU whose right-hand side has a domain, and
/// [`Start::rk4`].
pub fn classical_rk4<const N: usize, E>(
    t: f64,
    y: &SVector<f64, N>,
    k1: SVector<f64, N>,
    h: f64,
    rhs: &mut impl FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
) -> Result<(SVector<f64, N>, SVector<f64, N>), E> {
    let k2 = rhs(t + 0.5 * h, &(y + k1 * (0.5 * h)))?;
    let k3 = rhs(t + 0.5 * h, &(y + k2 * (0.5 * h)))?;
    let k4 = rhs(t + h, &(y + k3 * h))?;
    Ok((y + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0), k4))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: Tolerances<1> = Tolerances {
        rtol: 1e-12,
        atol: SVector::<f64, 1>::new(1e-12),
    };

    /// From y(0) = y0 with f = y (the exponential).
    fn start<'a>(y0: &'a SVector<f64, 1>, h: f64, tol: &'a Tolerances<1>) -> Start<'a, 1> {
        Start {
            t: 0.0,
            y: y0,
            f: y0,
            h,
            tol,
        }
    }

    #[test]
    fn the_step_is_fifth_order_and_the_dense_output_fourth_order_on_the_exponential() {
        // y' = y from 1: e^h. The local error of the 5th-order solution falls by 2^6, the dense output's at the
        // middle by 2^5, when h halves.
        let mut rhs = |_t: f64, y: &SVector<f64, 1>| *y;
        let one = SVector::from([1.0]);
        let mut errors = |h: f64| {
            let s = start(&one, h, &TOL).dopri5(&mut rhs);
            (
                (s.y[0] - h.exp()).abs(),
                (s.dense.eval_component(h / 2.0, 0) - (h / 2.0).exp()).abs(),
                s.error,
            )
        };
        let (coarse, fine) = (errors(0.2), errors(0.1));
        let step_order = (coarse.0 / fine.0).log2() - 1.0;
        let dense_order = (coarse.1 / fine.1).log2() - 1.0;
        assert!((step_order - 5.0).abs() < 0.2, "{step_order}");
        assert!((dense_order - 4.0).abs() < 0.3, "{dense_order}");
        // The estimate is of the 4th-order solution's error: it falls by about 2^5.
        let estimate_order = (coarse.2 / fine.2).log2() - 1.0;
        assert!((estimate_order - 4.0).abs() < 0.3, "{estimate_order}");
        // The dense output meets the solution at both ends.
        let s = start(&one, 0.1, &TOL).dopri5(&mut rhs);
        assert_eq!(s.dense.eval(0.0)[0], 1.0);
        assert!((s.dense.eval(0.1)[0] - s.y[0]).abs() < 1e-15);
        assert_eq!(s.f, s.y);
    }

    #[test]
    fn rk4_is_fourth_order_with_a_third_order_estimate_and_a_hermite_dense_output() {
        let mut rhs = |_t: f64, y: &SVector<f64, 1>| *y;
        let one = SVector::from([1.0]);
        let errors = |h: f64, rhs: &mut dyn FnMut(f64, &SVector<f64, 1>) -> SVector<f64, 1>| {
            let s = start(&one, h, &TOL).rk4(&mut |t, y| rhs(t, y));
            (
                (s.y[0] - h.exp()).abs(),
                (s.dense.eval_component(h / 2.0, 0) - (h / 2.0).exp()).abs(),
                s.error,
            )
        };
        let (coarse, fine) = (errors(0.2, &mut rhs), errors(0.1, &mut rhs));
        let order = |c: f64, f: f64| (c / f).log2() - 1.0;
        assert!((order(coarse.0, fine.0) - 4.0).abs() < 0.2, "step");
        // The Hermite cubic interpolates to third order; the estimate falls like the third-order error.
        assert!((order(coarse.1, fine.1) - 3.0).abs() < 0.3, "dense");
        assert!((order(coarse.2, fine.2) - 3.0).abs() < 0.3, "estimate");
        let s = start(&one, 0.1, &TOL).rk4(&mut rhs);
        assert_eq!(s.dense.eval(0.0)[0], 1.0);
        assert!((s.dense.eval(0.1)[0] - s.y[0]).abs() < 1e-15);
        assert_eq!(s.f, s.y);
    }
}

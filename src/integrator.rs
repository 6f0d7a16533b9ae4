//! Dormand–Prince 8(5,3) ("DOP853", Hairer, Nørsett & Wanner, Solving ODEs I, §II.10) with its 7th-order dense
//! output, adaptive step-size control, and bisection on the dense output for locating events.
//!
//! The coefficients are the published ones (as used by Hairer's `dop853.f` and scipy's `DOP853`). The integrator
//! knows nothing of the caster wheel: it advances `dy/dt = f(t, y)` one accepted step at a time and keeps the
//! dense output of that step, so that the caller can look for switching-surface crossings inside it and cut the
//! step there ([`Dop853::restart`]).

pub mod short_step;

use nalgebra::SVector;

use crate::snapshot::{Persist, Reader, SnapshotError, Writer};

/// Number of stages of the 8th-order step (the 13th, f(t+h, y_new), is the next step's first: FSAL).
const STAGES: usize = 12;
/// Stages including the three extra ones of the dense output.
const STAGES_DENSE: usize = 16;
/// The order that sets the step-size exponent (the error estimator of DOP853 is treated as order 7).
const ERROR_ORDER: f64 = 7.0;
const SAFETY: f64 = 0.9;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;
/// Short steps taken by the Dormand–Prince pair, after RK4's estimate refused one, before RK4 is tried again.
pub const RK4_PAUSE: u64 = 32;

#[allow(clippy::excessive_precision)] // the published digits, kept as published
const C: [f64; STAGES_DENSE] = [
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510,
    0.281649658092772603273242802490,
    0.333333333333333333333333333333,
    0.25,
    0.307692307692307692307692307692,
    0.651282051282051282051282051282,
    0.6,
    0.857142857142857142857142857142,
    1.0,
    1.0,
    0.1,
    0.2,
    0.777777777777777777777777777778,
];

/// The Butcher matrix, row s holding the coefficients of stages 0..s; row 12 is the solution weights b.
#[allow(clippy::excessive_precision)] // the published digits, kept as published
const A: [[f64; STAGES_DENSE]; STAGES_DENSE] = {
    let mut a = [[0.0; STAGES_DENSE]; STAGES_DENSE];
    a[1][0] = 5.26001519587677318785587544488e-2;
    a[2][0] = 1.97250569845378994544595329183e-2;
    a[2][1] = 5.91751709536136983633785987549e-2;
    a[3][0] = 2.95875854768068491816892993775e-2;
    a[3][2] = 8.87627564304205475450678981324e-2;
    a[4][0] = 2.41365134159266685502369798665e-1;
    a[4][2] = -8.84549479328286085344864962717e-1;
    a[4][3] = 9.24834003261792003115737966543e-1;
    a[5][0] = 3.7037037037037037037037037037e-2;
    a[5][3] = 1.70828608729473871279604482173e-1;
    a[5][4] = 1.25467687566822425016691814123e-1;
    a[6][0] = 3.7109375e-2;
    a[6][3] = 1.70252211019544039314978060272e-1;
    a[6][4] = 6.02165389804559606850219397283e-2;
    a[6][5] = -1.7578125e-2;
    a[7][0] = 3.70920001185047927108779319836e-2;
    a[7][3] = 1.70383925712239993810214054705e-1;
    a[7][4] = 1.07262030446373284651809199168e-1;
    a[7][5] = -1.53194377486244017527936158236e-2;
    a[7][6] = 8.27378916381402288758473766002e-3;
    a[8][0] = 6.24110958716075717114429577812e-1;
    a[8][3] = -3.36089262944694129406857109825;
    a[8][4] = -8.68219346841726006818189891453e-1;
    a[8][5] = 2.75920996994467083049415600797e1;
    a[8][6] = 2.01540675504778934086186788979e1;
    a[8][7] = -4.34898841810699588477366255144e1;
    a[9][0] = 4.77662536438264365890433908527e-1;
    a[9][3] = -2.48811461997166764192642586468;
    a[9][4] = -5.90290826836842996371446475743e-1;
    a[9][5] = 2.12300514481811942347288949897e1;
    a[9][6] = 1.52792336328824235832596922938e1;
    a[9][7] = -3.32882109689848629194453265587e1;
    a[9][8] = -2.03312017085086261358222928593e-2;
    a[10][0] = -9.3714243008598732571704021658e-1;
    a[10][3] = 5.18637242884406370830023853209;
    a[10][4] = 1.09143734899672957818500254654;
    a[10][5] = -8.14978701074692612513997267357;
    a[10][6] = -1.85200656599969598641566180701e1;
    a[10][7] = 2.27394870993505042818970056734e1;
    a[10][8] = 2.49360555267965238987089396762;
    a[10][9] = -3.0467644718982195003823669022;
    a[11][0] = 2.27331014751653820792359768449;
    a[11][3] = -1.05344954667372501984066689879e1;
    a[11][4] = -2.00087205822486249909675718444;
    a[11][5] = -1.79589318631187989172765950534e1;
    a[11][6] = 2.79488845294199600508499808837e1;
    a[11][7] = -2.85899827713502369474065508674;
    a[11][8] = -8.87285693353062954433549289258;
    a[11][9] = 1.23605671757943030647266201528e1;
    a[11][10] = 6.43392746015763530355970484046e-1;
    a[12][0] = 5.42937341165687622380535766363e-2;
    a[12][5] = 4.45031289275240888144113950566;
    a[12][6] = 1.89151789931450038304281599044;
    a[12][7] = -5.8012039600105847814672114227;
    a[12][8] = 3.1116436695781989440891606237e-1;
    a[12][9] = -1.52160949662516078556178806805e-1;
    a[12][10] = 2.01365400804030348374776537501e-1;
    a[12][11] = 4.47106157277725905176885569043e-2;
    a[13][0] = 5.61675022830479523392909219681e-2;
    a[13][6] = 2.53500210216624811088794765333e-1;
    a[13][7] = -2.46239037470802489917441475441e-1;
    a[13][8] = -1.24191423263816360469010140626e-1;
    a[13][9] = 1.5329179827876569731206322685e-1;
    a[13][10] = 8.20105229563468988491666602057e-3;
    a[13][11] = 7.56789766054569976138603589584e-3;
    a[13][12] = -8.298e-3;
    a[14][0] = 3.18346481635021405060768473261e-2;
    a[14][5] = 2.83009096723667755288322961402e-2;
    a[14][6] = 5.35419883074385676223797384372e-2;
    a[14][7] = -5.49237485713909884646569340306e-2;
    a[14][10] = -1.08347328697249322858509316994e-4;
    a[14][11] = 3.82571090835658412954920192323e-4;
    a[14][12] = -3.40465008687404560802977114492e-4;
    a[14][13] = 1.41312443674632500278074618366e-1;
    a[15][0] = -4.28896301583791923408573538692e-1;
    a[15][5] = -4.69762141536116384314449447206;
    a[15][6] = 7.68342119606259904184240953878;
    a[15][7] = 4.06898981839711007970213554331;
    a[15][8] = 3.56727187455281109270669543021e-1;
    a[15][12] = -1.39902416515901462129418009734e-3;
    a[15][13] = 2.9475147891527723389556272149;
    a[15][14] = -9.15095847217987001081870187138;
    a
};

/// Third-order error weights: b minus the embedded 3rd-order weights.
#[allow(clippy::excessive_precision)] // the published digits, kept as published
const E3: [f64; STAGES] = {
    let mut e = [0.0; STAGES];
    let mut j = 0;
    while j < STAGES {
        e[j] = A[STAGES][j];
        j += 1;
    }
    e[0] -= 0.244094488188976377952755905512;
    e[8] -= 0.733846688281611857341361741547;
    e[11] -= 0.220588235294117647058823529412e-1;
    e
};

/// Fifth-order error weights.
#[allow(clippy::excessive_precision)] // the published digits, kept as published
const E5: [f64; STAGES] = [
    0.1312004499419488073250102996e-1,
    0.0,
    0.0,
    0.0,
    0.0,
    -0.1225156446376204440720569753e1,
    -0.4957589496572501915214079952,
    0.1664377182454986536961530415e1,
    -0.3503288487499736816886487290,
    0.3341791187130174790297318841,
    0.8192320648511571246570742613e-1,
    -0.2235530786388629525884427845e-1,
];

/// Weights of the four highest dense-output coefficients (the first three follow from the step's end points).
#[allow(clippy::excessive_precision)] // the published digits, kept as published
const D: [[f64; STAGES_DENSE]; 4] = [
    [
        -0.84289382761090128651353491142e1,
        0.0,
        0.0,
        0.0,
        0.0,
        0.56671495351937776962531783590,
        -0.30689499459498916912797304727e1,
        0.23846676565120698287728149680e1,
        0.21170345824450282767155149946e1,
        -0.87139158377797299206789907490,
        0.22404374302607882758541771650e1,
        0.63157877876946881815570249290,
        -0.88990336451333310820698117400e-1,
        0.18148505520854727256656404962e2,
        -0.91946323924783554000451984436e1,
        -0.44360363875948939664310572000e1,
    ],
    [
        0.10427508642579134603413151009e2,
        0.0,
        0.0,
        0.0,
        0.0,
        0.24228349177525818288430175319e3,
        0.16520045171727028198505394887e3,
        -0.37454675472269020279518312152e3,
        -0.22113666853125306036270938578e2,
        0.77334326684722638389603898808e1,
        -0.30674084731089398182061213626e2,
        -0.93321305264302278729567221706e1,
        0.15697238121770843886131091075e2,
        -0.31139403219565177677282850411e2,
        -0.93529243588444783865713862664e1,
        0.35816841486394083752465898540e2,
    ],
    [
        0.19985053242002433820987653617e2,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.38703730874935176555105901742e3,
        -0.18917813819516756882830838328e3,
        0.52780815920542364900561016686e3,
        -0.11573902539959630126141871134e2,
        0.68812326946963000169666922661e1,
        -0.10006050966910838403183860980e1,
        0.77771377980534432092869265740,
        -0.27782057523535084065932004339e1,
        -0.60196695231264120758267380846e2,
        0.84320405506677161018159903784e2,
        0.11992291136182789328035130030e2,
    ],
    [
        -0.25693933462703749003312586129e2,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.15418974869023643374053993627e3,
        -0.23152937917604549567536039109e3,
        0.35763911791061412378285349910e3,
        0.93405324183624310003907691704e2,
        -0.37458323136451633156875139351e2,
        0.10409964950896230045147246184e3,
        0.29840293426660503123344363579e2,
        -0.43533456590011143754432175058e2,
        0.96324553959188282948394950600e2,
        -0.39177261675615439165231486172e2,
        -0.14972683625798562581422125276e3,
    ],
];

/// Relative tolerance and per-component absolute tolerance of the step-size control.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances<const N: usize> {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance of each component.
    pub atol: SVector<f64, N>,
}

/// Work counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected step attempts.
    pub rejected: u64,
}

/// Why a step could not be taken.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepError {
    /// The step size shrank below what the time's floating-point resolution allows.
    StepSizeUnderflow {
        /// Time of the last accepted point.
        t: f64,
        /// The step size that was still too large.
        h: f64,
    },
}

/// A continuous extension of one step: what event location reads.
pub trait Interpolant<const N: usize> {
    /// Start of the interval.
    fn t_start(&self) -> f64;
    /// End of the interval.
    fn t_end(&self) -> f64;
    /// The interpolant at t.
    fn eval(&self, t: f64) -> SVector<f64, N>;
    /// One component of the interpolant at t.
    fn eval_component(&self, t: f64, i: usize) -> f64;
}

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
    t_old: f64,
    h: f64,
    t_end: f64,
    y_old: SVector<f64, N>,
    coeffs: [SVector<f64, N>; 7],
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
    t: f64,
    y: SVector<f64, N>,
    f: SVector<f64, N>,
    /// The next step size to try; 0 means "choose one" (at the start).
    h: f64,
    tol: Tolerances<N>,
    dense: Option<DenseOutput<N>>,
    stats: Stats,
    /// Short steps to go before RK4 is tried again, after its estimate refused one.
    rk4_paused_for: u64,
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
        if !positive(self.tol.rtol) || !self.tol.atol.iter().all(|&a| positive(a)) {
            return Err("the integrator's tolerances are not positive and finite");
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

fn rms<const N: usize>(v: &SVector<f64, N>) -> f64 {
    (v.norm_squared() / N as f64).sqrt()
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
        let d0 = rms(&self.y.component_div(&scale));
        let d1 = rms(&self.f.component_div(&scale));
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let y1 = self.y + self.f * h0;
        let f1 = rhs(self.t + h0, &y1);
        self.stats.rhs_evals += 1;
        let d2 = rms(&(f1 - self.f).component_div(&scale)) / h0;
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
        if self.h == 0.0 {
            self.h = self.initial_step(rhs);
        }
        let exponent = -1.0 / (ERROR_ORDER + 1.0);
        let mut k = [SVector::<f64, N>::zeros(); STAGES_DENSE];
        let mut rejected = false;
        loop {
            let h = self.h;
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
                h.abs() * e5 / ((e5 + 0.01 * e3) * N as f64).sqrt()
            };
            let finite = err.is_finite()
                && y_new.iter().all(|v| v.is_finite())
                && f_new.iter().all(|v| v.is_finite());
            // The dense output's three extra stages must be finite too, or its interpolant is not (near the
            // blow-up an accepted step's extra stages can overflow).
            let dense = (finite && err < 1.0)
                .then(|| self.dense_output(&mut k, h, &y_new, &f_new, rhs))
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
                self.t += h;
                self.y = y_new;
                self.f = f_new;
                self.h = h * factor;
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

/// Bisection for the time where `outside` turns true, given `!outside(t_in)` and `outside(t_out)`. Returns
/// `(t_last_in, t_first_out)`, at most `t_tol` apart (or adjacent floating-point numbers).
pub fn bisect(
    mut t_in: f64,
    mut t_out: f64,
    t_tol: f64,
    outside: impl Fn(f64) -> bool,
) -> (f64, f64) {
    while (t_out - t_in).abs() > t_tol {
        let mid = 0.5 * (t_in + t_out);
        if mid == t_in || mid == t_out {
            break;
        }
        if outside(mid) {
            t_out = mid;
        } else {
            t_in = mid;
        }
    }
    (t_in, t_out)
}

impl Persist for Stats {
    fn save(&self, w: &mut Writer) {
        [self.rhs_evals, self.accepted, self.rejected]
            .iter()
            .for_each(|n| n.save(w));
    }
    fn load(r: &mut Reader) -> Result<Stats, SnapshotError> {
        Ok(Stats {
            rhs_evals: u64::load(r)?,
            accepted: u64::load(r)?,
            rejected: u64::load(r)?,
        })
    }
}

impl<const N: usize> Persist for Tolerances<N> {
    fn save(&self, w: &mut Writer) {
        self.rtol.save(w);
        self.atol.save(w);
    }
    fn load(r: &mut Reader) -> Result<Self, SnapshotError> {
        Ok(Tolerances {
            rtol: f64::load(r)?,
            atol: SVector::load(r)?,
        })
    }
}

impl<const N: usize> Persist for DenseOutput<N> {
    fn save(&self, w: &mut Writer) {
        [self.t_old, self.h, self.t_end]
            .iter()
            .for_each(|x| x.save(w));
        self.y_old.save(w);
        self.coeffs.iter().for_each(|c| c.save(w));
    }
    fn load(r: &mut Reader) -> Result<Self, SnapshotError> {
        let (t_old, h, t_end, y_old) = (
            f64::load(r)?,
            f64::load(r)?,
            f64::load(r)?,
            SVector::load(r)?,
        );
        let mut coeffs = [SVector::zeros(); 7];
        for c in coeffs.iter_mut() {
            *c = SVector::load(r)?;
        }
        Ok(DenseOutput {
            t_old,
            h,
            t_end,
            y_old,
            coeffs,
        })
    }
}

/// Everything, so that a restored integrator takes the same steps as the one that was saved.
impl<const N: usize> Persist for Dop853<N> {
    fn save(&self, w: &mut Writer) {
        self.t.save(w);
        self.y.save(w);
        self.f.save(w);
        self.h.save(w);
        self.tol.save(w);
        self.dense.save(w);
        self.stats.save(w);
        self.rk4_paused_for.save(w);
    }
    fn load(r: &mut Reader) -> Result<Self, SnapshotError> {
        Ok(Dop853 {
            t: f64::load(r)?,
            y: SVector::load(r)?,
            f: SVector::load(r)?,
            h: f64::load(r)?,
            tol: Tolerances::load(r)?,
            dense: Option::load(r)?,
            stats: Stats::load(r)?,
            rk4_paused_for: u64::load(r)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    fn tol(t: f64) -> Tolerances<2> {
        Tolerances {
            rtol: t,
            atol: Vector2::repeat(t),
        }
    }

    /// The harmonic oscillator y'' = −y with y = (sin t, cos t).
    fn oscillator(_t: f64, y: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(y[1], -y[0])
    }

    #[test]
    fn row_sums_equal_nodes() {
        // Consistency of the published tableau: Σ_j a_sj = c_s for every stage, and Σ b = 1.
        for s in 1..STAGES_DENSE {
            let sum: f64 = A[s].iter().sum();
            assert!((sum - C[s]).abs() < 1e-13, "stage {s}: {sum} vs {}", C[s]);
        }
        assert!((E5.iter().sum::<f64>()).abs() < 1e-13);
        assert!((E3.iter().sum::<f64>()).abs() < 1e-13);
    }

    /// Fixed steps of size h over [0, 10]: the error must fall like h^8 (steps large enough to stay clear of
    /// round-off).
    #[test]
    fn eighth_order_convergence_on_a_smooth_problem() {
        let mut errors = Vec::new();
        for n in [10, 20, 40] {
            let h = 10.0 / n as f64;
            let y0 = Vector2::new(0.0, 1.0);
            let mut rk = Dop853::new(0.0, y0, oscillator(0.0, &y0), tol(1e30));
            for _ in 0..n {
                rk.h = h;
                rk.step(&mut oscillator).unwrap();
            }
            let exact = Vector2::new(10f64.sin(), 10f64.cos());
            errors.push((rk.y() - exact).norm());
        }
        for w in errors.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(
                (7.5..9.0).contains(&order),
                "observed order {order} from {errors:?}"
            );
        }
    }

    #[test]
    fn adaptive_error_follows_the_tolerance_and_dense_output_is_accurate() {
        for t in [1e-6, 1e-9, 1e-12] {
            let y0 = Vector2::new(0.0, 1.0);
            let mut rk = Dop853::new(0.0, y0, oscillator(0.0, &y0), tol(t));
            let mut worst_dense: f64 = 0.0;
            while rk.t() < 10.0 {
                rk.step(&mut oscillator).unwrap();
                let d = rk.dense().unwrap();
                for i in 1..8 {
                    let ti = d.t_start() + (d.t_end() - d.t_start()) * i as f64 / 8.0;
                    let e = (d.eval(ti) - Vector2::new(ti.sin(), ti.cos())).norm();
                    worst_dense = worst_dense.max(e);
                    assert_eq!(d.eval_component(ti, 0), d.eval(ti)[0]);
                }
            }
            let d = rk.dense().unwrap();
            let err = (d.eval(10.0) - Vector2::new(10f64.sin(), 10f64.cos())).norm();
            assert!(
                err < 200.0 * t && worst_dense < 200.0 * t,
                "tol {t}: end {err}, dense {worst_dense}"
            );
        }
    }

    #[test]
    fn event_located_to_1e_12_seconds() {
        // sin t crosses 1/2 upwards at t = π/6 and 13π/6.
        let y0 = Vector2::new(0.0, 1.0);
        // A tolerance well below the 1e-12 s asked of the location, so the test measures the location.
        let mut rk = Dop853::new(0.0, y0, oscillator(0.0, &y0), tol(1e-14));
        let mut found = Vec::new();
        while rk.t() < 8.0 {
            let (t0, above0) = (rk.t(), rk.y()[0] >= 0.5);
            rk.step(&mut oscillator).unwrap();
            let d = *rk.dense().unwrap();
            if !above0 && d.eval_component(d.t_end(), 0) >= 0.5 {
                let (lo, hi) = bisect(t0, d.t_end(), 1e-13, |t| d.eval_component(t, 0) >= 0.5);
                found.push(hi);
                assert!(hi - lo <= 1e-13);
            }
        }
        let exact = [
            std::f64::consts::PI / 6.0,
            13.0 * std::f64::consts::PI / 6.0,
        ];
        assert_eq!(found.len(), 2);
        for (f, e) in found.iter().zip(exact) {
            assert!((f - e).abs() < 1e-12, "{f} vs {e}: {}", f - e);
        }
    }

    #[test]
    fn non_finite_trial_is_rejected_and_underflow_reported() {
        // y' = y² blows up at t = 1 from y(0) = 1: steps shrink, then the step size underflows.
        let mut f = |_t: f64, y: &Vector2<f64>| Vector2::new(y[0] * y[0], 0.0);
        let y0 = Vector2::new(1.0, 0.0);
        let mut rk = Dop853::new(0.0, y0, f(0.0, &y0), tol(1e-8));
        let err = loop {
            if let Err(e) = rk.step(&mut f) {
                break e;
            }
            assert!(rk.y()[0].is_finite());
        };
        let StepError::StepSizeUnderflow { t, .. } = err;
        assert!((t - 1.0).abs() < 1e-6, "stopped at {t}");
    }
}

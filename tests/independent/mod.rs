//! A reference that shares none of the crate's code: Table 1 and the paper's eqs. 4-6 typed in again, the yaw
//! equation derived once more (Newton–Euler about the centre of gravity, with the pin force solved for, instead
//! of the crate's angular-momentum balance about the accelerating pin), integrated by classical RK4 with
//! Richardson extrapolation, and crossings of the tyre's switching surfaces bisected by this module itself.
//! An error in the crate's right-hand side, tyre law, loads, region logic or event location shows against it.
#![allow(dead_code)]

/// Table 1 of the paper.
pub const M: f64 = 5.236;
pub const J_C: f64 = 0.164;
pub const D_T: f64 = 0.61;
pub const A: f64 = 0.04;
pub const SIGMA: f64 = 0.12;
pub const F: [f64; 3] = [1502.64, 4181.35, 3878.44];
pub const MT: [f64; 4] = [19.78, 165.16, 459.60, 426.30];
pub const L: f64 = 0.069;

/// What the tests vary of Table 1: the distance of the centre of gravity behind the pin and the pin's torsional
/// spring.
#[derive(Clone, Copy, Debug)]
pub struct Caster {
    pub l_c: f64,
    pub k_t: f64,
}

/// Table 1: l_C = l, no spring.
pub const TABLE_1: Caster = Caster { l_c: L, k_t: 0.0 };

/// The king pin's motion at one time: velocity and acceleration in ground axes, the carrier's yaw and yaw rate.
#[derive(Clone, Copy, Debug, Default)]
pub struct Pin {
    pub v: [f64; 2],
    pub a: [f64; 2],
    pub theta: f64,
    pub theta_dot: f64,
}

impl Pin {
    /// The paper's towing along X at speed `v`.
    pub fn towed(v: f64) -> Pin {
        Pin {
            v: [v, 0.0],
            ..Pin::default()
        }
    }
}

/// The pin's motion as a function of time.
pub type Motion<'a> = &'a dyn Fn(f64) -> Pin;

/// q_crit = f2/(3 f3): the force's maximum of the brush model (docs/model.md).
pub fn q_crit() -> f64 {
    F[1] / (3.0 * F[2])
}

/// The region code of eqs. 5-6 for q_L: −2, −1, 1, 2.
pub fn region(q: f64) -> i32 {
    let qc = q_crit();
    if q < -qc {
        -2
    } else if q < 0.0 {
        -1
    } else if q < qc {
        1
    } else {
        2
    }
}

/// F and M of eqs. 5-6 with the polynomial of region `r`.
pub fn tyre(r: i32, q: f64) -> (f64, f64) {
    let [f1, f2, f3] = F;
    let [m1, m2, m3, m4] = MT;
    let qc = q_crit();
    let mu_fz = f3 * qc.powi(3) - f2 * qc.powi(2) + f1 * qc;
    match r {
        -2 => (-mu_fz, 0.0),
        -1 => (
            f3 * q.powi(3) + f2 * q.powi(2) + f1 * q,
            -m4 * q.powi(4) - m3 * q.powi(3) - m2 * q.powi(2) - m1 * q,
        ),
        1 => (
            f3 * q.powi(3) - f2 * q.powi(2) + f1 * q,
            m4 * q.powi(4) - m3 * q.powi(3) + m2 * q.powi(2) - m1 * q,
        ),
        _ => (mu_fz, 0.0),
    }
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// a × b, the z component.
fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn scaled(s: f64, a: [f64; 2]) -> [f64; 2] {
    [s * a[0], s * a[1]]
}

fn sum(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

/// The caster's yaw acceleration and the pin's force R on the caster, at state (ψ, Ω, q_L) in region `r`.
///
/// Newton for the centre of gravity C = J − l_C e_t, whose acceleration is a_J − l_C Ω̇ e_n + l_C Ω² e_t:
/// m a_C = F e_n + R. Euler about C: J_C Ω̇ = M + (W − C) × F e_n + (J − C) × R − k_t (ψ − θ) − d_t (Ω − θ̇), with
/// W − C = −(l − l_C) e_t and J − C = l_C e_t. Three linear equations in (Ω̇, R_x, R_y), solved by elimination.
pub fn yaw_and_pin_force(c: &Caster, r: i32, pin: &Pin, x: [f64; 3]) -> (f64, [f64; 2]) {
    let [psi, omega, q] = x;
    let e_t = [psi.cos(), psi.sin()];
    let e_n = [-psi.sin(), psi.cos()];
    let (force, torque) = tyre(r, q);
    let tyre_force = scaled(force, e_n);
    // R = m (a_J + l_C Ω² e_t) − F e_n − m l_C Ω̇ e_n: R = R0 + Ω̇ R1.
    let r0 = sum(
        scaled(M, sum(pin.a, scaled(c.l_c * omega * omega, e_t))),
        scaled(-1.0, tyre_force),
    );
    let r1 = scaled(-M * c.l_c, e_n);
    let w_c = scaled(-(L - c.l_c), e_t);
    let j_c = scaled(c.l_c, e_t);
    let restoring = -c.k_t * (psi - pin.theta) - D_T * (omega - pin.theta_dot);
    // J_C Ω̇ = M + (W − C) × F e_n + (J − C) × (R0 + Ω̇ R1) + restoring.
    let omega_dot =
        (torque + cross(w_c, tyre_force) + cross(j_c, r0) + restoring) / (J_C - cross(j_c, r1));
    (omega_dot, sum(r0, scaled(omega_dot, r1)))
}

/// dx/dt: the yaw as above, and eq. 4 for the leading edge P = J + (a − l) e_t of the contact patch, whose
/// velocity along the wheel is v_P·e_t and across it v_P·e_n: dq_L/dt = −v_P·e_n + (q_L/σ)(q_L Ω − v_P·e_t).
pub fn rhs(c: &Caster, r: i32, pin: &Pin, x: [f64; 3]) -> [f64; 3] {
    let [psi, omega, q] = x;
    let e_t = [psi.cos(), psi.sin()];
    let e_n = [-psi.sin(), psi.cos()];
    let v_p = sum(pin.v, scaled((A - L) * omega, e_n));
    let (omega_dot, _) = yaw_and_pin_force(c, r, pin, x);
    [
        omega,
        omega_dot,
        -dot(v_p, e_n) + q / SIGMA * (q * omega - dot(v_p, e_t)),
    ]
}

/// The caster's loads on the carrier at the pin: (F_x, F_y) = −R, and T_z, the reaction to the spring and
/// damper, k_t (ψ − θ) + d_t (Ω − θ̇).
pub fn loads(c: &Caster, r: i32, pin: &Pin, x: [f64; 3]) -> [f64; 3] {
    let (_, pin_force) = yaw_and_pin_force(c, r, pin, x);
    [
        -pin_force[0],
        -pin_force[1],
        c.k_t * (x[0] - pin.theta) + D_T * (x[1] - pin.theta_dot),
    ]
}

fn axpy(x: [f64; 3], a: f64, k: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| x[i] + a * k[i])
}

/// `n` classical RK4 steps over [t, t + span] in region `r`.
fn rk4(
    c: &Caster,
    r: i32,
    mut y: [f64; 3],
    (t, span): (f64, f64),
    n: usize,
    pin: Motion,
) -> [f64; 3] {
    let h = span / n as f64;
    let f = |s: f64, y: [f64; 3]| rhs(c, r, &pin(s), y);
    for i in 0..n {
        let s = t + i as f64 * h;
        let k1 = f(s, y);
        let k2 = f(s + h / 2.0, axpy(y, h / 2.0, k1));
        let k3 = f(s + h / 2.0, axpy(y, h / 2.0, k2));
        let k4 = f(s + h, axpy(y, h, k3));
        y = std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    y
}

/// One RK4 step over [t, t + span] and two of half the length, extrapolated (the h⁴ error term cancels).
fn step(c: &Caster, r: i32, y: [f64; 3], interval: (f64, f64), pin: Motion) -> [f64; 3] {
    let (coarse, fine) = (
        rk4(c, r, y, interval, 1, pin),
        rk4(c, r, y, interval, 2, pin),
    );
    std::array::from_fn(|i| fine[i] + (fine[i] - coarse[i]) / 15.0)
}

/// A crossing the reference found: time, state, regions before and after.
#[derive(Clone, Copy, Debug)]
pub struct Crossing {
    pub time: f64,
    pub state: [f64; 3],
    pub from: i32,
    pub to: i32,
}

/// The reference's state: (ψ, Ω, q_L) and the region whose polynomial it integrates with.
#[derive(Clone, Copy, Debug)]
pub struct Reference {
    pub caster: Caster,
    pub y: [f64; 3],
    pub region: i32,
}

impl Reference {
    /// At `x0`, in the region q_L lies in.
    pub fn new(caster: Caster, x0: [f64; 3]) -> Reference {
        Reference {
            caster,
            y: x0,
            region: region(x0[2]),
        }
    }

    /// Integrates over [t0, t_end] at steps of at most `h` with the pin moving as `pin` (of absolute time); where
    /// q_L leaves the region within a step, the crossing is bisected on the step length to 1e-14 s and the
    /// integration restarts there in the new region.
    pub fn across(
        &mut self,
        (t0, t_end): (f64, f64),
        h: f64,
        pin: Motion,
        crossings: &mut Vec<Crossing>,
    ) {
        let c = self.caster;
        let mut t = t0;
        while t < t_end {
            let s = h.min(t_end - t);
            let next = step(&c, self.region, self.y, (t, s), pin);
            if region(next[2]) == self.region {
                (t, self.y) = (if s < h { t_end } else { t + s }, next);
                continue;
            }
            let (mut lo, mut hi) = (0.0, s);
            while hi - lo > 1e-14 {
                let mid = 0.5 * (lo + hi);
                if region(step(&c, self.region, self.y, (t, mid), pin)[2]) == self.region {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            self.y = step(&c, self.region, self.y, (t, hi), pin);
            t += hi;
            let to = region(self.y[2]);
            crossings.push(Crossing {
                time: t,
                state: self.y,
                from: self.region,
                to,
            });
            self.region = to;
        }
    }

    /// The loads at the current state with the pin's motion `pin`.
    pub fn loads(&self, pin: &Pin) -> [f64; 3] {
        loads(&self.caster, self.region, pin, self.y)
    }
}

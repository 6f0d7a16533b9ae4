//! The model against a reference that shares none of its code: the paper's eqs. 1 and 4-6 and Table 1 typed in
//! again here, integrated by classical RK4 with Richardson extrapolation, with crossings found by this file's
//! own bisection. An error in the crate's right-hand side, tyre law, region logic or event location shows here.

use caster_wheel::dynamics::{Dynamics, State};
use caster_wheel::params::Parameters;
use caster_wheel::simulation::Simulation;
use caster_wheel::tyre::{Region, Tyre};

/// Table 1 of the paper, with l = l_C = 0.069 m.
const M: f64 = 5.236;
const J_C: f64 = 0.164;
const K_T: f64 = 0.0;
const D_T: f64 = 0.61;
const A: f64 = 0.04;
const SIGMA: f64 = 0.12;
const F: [f64; 3] = [1502.64, 4181.35, 3878.44];
const MT: [f64; 4] = [19.78, 165.16, 459.60, 426.30];
const L: f64 = 0.069;
const L_C: f64 = 0.069;
/// The default experiment's speed and initial state (psi = 0.01 rad).
const V: f64 = 1.0;
const X0: [f64; 3] = [0.01, 0.0, 0.0];

/// q_crit = f2/(3 f3): the force's maximum of the brush model (docs/model.md).
fn q_crit() -> f64 {
    F[1] / (3.0 * F[2])
}

/// The region code of eqs. 5-6 for q_L: −2, −1, 1, 2.
fn region(q: f64) -> i32 {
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
fn tyre(r: i32, q: f64) -> (f64, f64) {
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

/// Eqs. 1 and 4 with the tyre polynomial of region `r`, at the default speed.
fn rhs(r: i32, x: [f64; 3]) -> [f64; 3] {
    rhs_at(r, V, x)
}

/// Eqs. 1 and 4 with the tyre polynomial of region `r`, at speed `v`.
fn rhs_at(r: i32, v: f64, x: [f64; 3]) -> [f64; 3] {
    let [psi, omega, q] = x;
    let (force, torque) = tyre(r, q);
    [
        omega,
        (torque - L * force - D_T * omega - K_T * psi) / (J_C + M * L_C * L_C),
        v * psi.sin() - (A - L) * omega + q / SIGMA * (q * omega - v * psi.cos()),
    ]
}

fn axpy(x: [f64; 3], a: f64, k: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| x[i] + a * k[i])
}

/// The speed as a function of the time since the start of the step.
type Speed<'a> = &'a dyn Fn(f64) -> f64;

fn rk4(r: i32, mut y: [f64; 3], t: f64, n: usize, v: Speed) -> [f64; 3] {
    let h = t / n as f64;
    for i in 0..n {
        let s = i as f64 * h;
        let k1 = rhs_at(r, v(s), y);
        let k2 = rhs_at(r, v(s + h / 2.0), axpy(y, h / 2.0, k1));
        let k3 = rhs_at(r, v(s + h / 2.0), axpy(y, h / 2.0, k2));
        let k4 = rhs_at(r, v(s + h), axpy(y, h, k3));
        y = std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    y
}

/// One RK4 step of length `t` and two of `t/2`, extrapolated (the h⁴ error term cancels), with the speed `v`
/// a function of the time since the step's start.
fn step_at(r: i32, y: [f64; 3], t: f64, v: Speed) -> [f64; 3] {
    let (coarse, fine) = (rk4(r, y, t, 1, v), rk4(r, y, t, 2, v));
    std::array::from_fn(|i| fine[i] + (fine[i] - coarse[i]) / 15.0)
}

/// A crossing the reference found: time, state, regions before and after.
struct Crossing {
    time: f64,
    state: [f64; 3],
    from: i32,
    to: i32,
}

/// Fixed steps of `h` in one region's polynomial; where q_L leaves the region within a step, the crossing is
/// bisected on the step length to 1e-14 s and the integration restarts there in the new region.
fn reference(t_end: f64, h: f64) -> ([f64; 3], Vec<Crossing>) {
    let (mut y, mut r) = (X0, region(X0[2]));
    let mut crossings = Vec::new();
    across(&mut y, &mut r, (0.0, t_end), h, &|_| V, &mut crossings);
    (y, crossings)
}

/// Integrates (y, region r) over `span` at steps of at most `h`, the speed `v` a function of the time since the
/// span's start, bisecting crossings as [`reference`] does.
fn across(
    y: &mut [f64; 3],
    r: &mut i32,
    (t0, t_end): (f64, f64),
    h: f64,
    v: Speed,
    crossings: &mut Vec<Crossing>,
) {
    let mut t = t0;
    while t < t_end {
        let s = h.min(t_end - t);
        let since = t - t0;
        let at = |tau: f64| v(since + tau);
        let next = step_at(*r, *y, s, &at);
        if region(next[2]) == *r {
            (t, *y) = (if s < h { t_end } else { t + s }, next);
            continue;
        }
        let (mut lo, mut hi) = (0.0, s);
        while hi - lo > 1e-14 {
            let mid = 0.5 * (lo + hi);
            if region(step_at(*r, *y, mid, &at)[2]) == *r {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        *y = step_at(*r, *y, hi, &at);
        t += hi;
        let to = region(y[2]);
        crossings.push(Crossing {
            time: t,
            state: *y,
            from: *r,
            to,
        });
        *r = to;
    }
}

#[test]
fn dop853_with_events_agrees_with_an_independent_extrapolated_rk4_over_10_s() {
    let mut sim = Simulation::new(Parameters::default(), V, State::from(X0), 0.0, 1e-12);
    let mut events = Vec::new();
    sim.advance_to(10.0, &mut |e| events.push(*e)).unwrap();
    let (y_end, crossings) = reference(10.0, 2e-4);

    assert_eq!(crossings.len(), 23);
    assert_eq!(events.len(), crossings.len());
    let (mut dt, mut dx): (f64, f64) = (0.0, 0.0);
    for (e, c) in events.iter().zip(&crossings) {
        assert_eq!(
            (e.from.code(), e.to.code()),
            (c.from, c.to),
            "t = {}",
            c.time
        );
        dt = dt.max((e.time - c.time).abs());
        dx = dx.max(
            (0..3)
                .map(|i| (e.state[i] - c.state[i]).abs())
                .fold(0.0, f64::max),
        );
    }
    let end = (0..3)
        .map(|i| (sim.state()[i] - y_end[i]).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "DOP853 (tol 1e-12) vs independent RK4+Richardson, {} crossings: event times {dt:e} s, states at the \
         events {dx:e}, final state {end:e}",
        crossings.len()
    );
    // Measured: 4.8e-12 s, 5.8e-12 and 1.0e-11; the bars leave a factor of about 5.
    assert!(dt < 2.5e-11, "event times differ by {dt:e} s");
    assert!(dx < 3e-11, "states at the events differ by {dx:e}");
    assert!(end < 5e-11, "final states differ by {end:e}");
}

#[test]
fn the_right_hand_side_and_the_tyre_law_equal_the_paper_s_formulas_in_every_region() {
    let p = Parameters::default();
    let dynamics = Dynamics::new(p);
    let tyre_law = Tyre::new(&p);
    let qc = q_crit();
    assert_eq!(p.q_crit(), qc);
    for (q, code) in [
        (-0.9, -2),
        (-qc - 1e-9, -2),
        (-0.2, -1),
        (-1e-4, -1),
        (0.0, 1),
        (3e-3, 1),
        (0.3, 1),
        (qc, 2),
        (0.7, 2),
    ] {
        let r = Region::of(q, qc);
        assert_eq!(r.code(), code, "qL = {q}");
        assert_eq!(region(q), code);
        let (force, torque) = tyre(code, q);
        let t = tyre_law.forces(r, q);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * b.abs().max(1.0);
        assert!(close(t.force, force), "F({q}): {} vs {force}", t.force);
        assert!(close(t.torque, torque), "M({q}): {} vs {torque}", t.torque);
        for (psi, omega) in [(0.3, -2.0), (-1.1, 4.0), (0.05, 0.5)] {
            let want = rhs(code, [psi, omega, q]);
            let got = dynamics.rhs(r, V, &State::new(psi, omega, q));
            for i in 0..3 {
                assert!(
                    close(got[i], want[i]),
                    "rhs[{i}] at ({psi}, {omega}, {q}): {} vs {}",
                    got[i],
                    want[i]
                );
            }
        }
    }
}

/// The speed a master sets at the communication point t_k: V = 1 + 0.1 sin t_k, and its rate 0.1 cos t_k.
fn master_speed(t_k: f64) -> (f64, f64) {
    (1.0 + 0.1 * t_k.sin(), 0.1 * t_k.cos())
}

#[test]
fn inputs_changed_at_every_step_agree_with_the_independent_reference_restarted_at_each_point() {
    // A master that sets V at every 1 ms step, held over the step or ramping with its derivative. The reference
    // restarts at each communication point with the same inputs, in 1/8 ms steps.
    let (comm, t_end): (f64, f64) = (1e-3, 5.0);
    let steps = (t_end / comm).round() as usize;
    for ramp in [false, true] {
        let mut sim = Simulation::new(Parameters::default(), V, State::from(X0), 0.0, 1e-9);
        let (mut y, mut r) = (X0, region(X0[2]));
        let mut crossings = Vec::new();
        let mut worst: f64 = 0.0;
        for k in 0..steps {
            let (t, t_next) = (k as f64 * comm, (k + 1) as f64 * comm);
            let (v, rate) = master_speed(t);
            let rate = if ramp { rate } else { 0.0 };
            let carrier = |v: f64| caster_wheel::dynamics::Carrier::towed(v);
            sim.set_carrier(carrier(v), carrier(rate));
            sim.advance_to(t_next, &mut |_| {}).unwrap();
            across(
                &mut y,
                &mut r,
                (t, t_next),
                comm / 8.0,
                &|s| v + rate * s,
                &mut crossings,
            );
            worst = (0..3)
                .map(|i| (sim.state()[i] - y[i]).abs())
                .fold(worst, f64::max);
        }
        eprintln!(
            "inputs changed at every 1 ms step ({}), default tolerance: {} crossings, largest difference from the \
             reference {worst:e}",
            if ramp { "ramping" } else { "held" },
            crossings.len()
        );
        assert!(crossings.len() >= 10, "the run crosses the surfaces");
        assert!(worst < 1e-8, "{worst:e}");
    }
}

//! The model against a reference that shares none of its code (`independent`: Table 1 and the paper's eqs. 1
//! and 4-6 typed in again, the yaw equation derived once more, RK4 with Richardson extrapolation, its own
//! bisection of the crossings). An error in the crate's right-hand side, tyre law, region logic or event location
//! shows here.

mod independent;
mod support;

use caster_wheel::dynamics::{Dynamics, State};
use caster_wheel::params::Parameters;
use caster_wheel::simulation::Simulation;
use caster_wheel::tyre::Region;
use caster_wheel::variables::RealVar;
use independent::{q_crit, region, tyre, Caster, Crossing, Pin, Reference, TABLE_1};

/// The default experiment's speed and initial state (psi = 0.01 rad).
const V: f64 = 1.0;
const X0: [f64; 3] = [0.01, 0.0, 0.0];

/// The paper's towing at the default speed, from X0 over [0, t_end] at steps of `h`.
fn reference(t_end: f64, h: f64) -> ([f64; 3], Vec<Crossing>) {
    let mut reference = Reference::new(TABLE_1, X0);
    let mut crossings = Vec::new();
    reference.across((0.0, t_end), h, &|_| Pin::towed(V), &mut crossings);
    (reference.y, crossings)
}

/// Eqs. 1 and 4 with the tyre polynomial of region `r`, towed at the default speed.
fn rhs(r: i32, x: [f64; 3]) -> [f64; 3] {
    independent::rhs(&TABLE_1, r, &Pin::towed(V), x)
}

#[test]
fn dop853_with_events_agrees_with_an_independent_extrapolated_rk4_over_10_s() {
    let mut sim = Simulation::new(Parameters::default(), V, State::from(X0), 0.0, 1e-12);
    let mut events = Vec::new();
    sim.advance_to(10.0, |e| {
        events.push(*e);
        false
    })
    .unwrap();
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
    let tyre_law = p.tyre();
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
        let mut reference = Reference::new(TABLE_1, X0);
        let mut crossings = Vec::new();
        let mut worst: f64 = 0.0;
        for k in 0..steps {
            let (t, t_next) = (k as f64 * comm, (k + 1) as f64 * comm);
            let (v, rate) = master_speed(t);
            let rate = if ramp { rate } else { 0.0 };
            let carrier = |v: f64| caster_wheel::dynamics::Carrier::towed(v);
            sim.set_carrier(carrier(v), carrier(rate));
            sim.advance_to(t_next, |_| false).unwrap();
            reference.across(
                (t, t_next),
                comm / 8.0,
                &|s| Pin::towed(v + rate * (s - t)),
                &mut crossings,
            );
            worst = (0..3)
                .map(|i| (sim.state()[i] - reference.y[i]).abs())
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

#[test]
fn inputs_changed_every_5_to_20_ms_at_a_tight_tolerance_stay_close_to_the_reference_through_the_c_abi(
) {
    // A master that sets V and its rate every 5, 10 or 20 ms, tolerance 1e-10, with l_C ≠ l: each step the next
    // point cuts short is taken by the short-step pair, whose error estimate must hold the tolerance; the
    // reference restarts at each point with the same inputs, in steps of 0.25 ms.
    use fmi_sys::fmi2::fmi2Status_fmi2OK as OK;
    let caster = Caster {
        l_c: 0.05,
        k_t: 0.0,
    };
    let t_end: f64 = 5.0;
    for comm in [5e-3, 1e-2, 2e-2] {
        let inst = support::fmi2::raw::Inst::new(false);
        let (psi, l_c) = (RealVar::psi.vr(), RealVar::l_C.vr());
        assert_eq!(inst.set_real(&[psi, l_c], &[X0[0], caster.l_c]), OK);
        assert_eq!(inst.setup_with(Some(1e-10), None), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), OK);
        let mut reference = Reference::new(caster, X0);
        let mut crossings = Vec::new();
        let mut worst: f64 = 0.0;
        for k in 0..(t_end / comm).round() as usize {
            let (t, t_next) = (k as f64 * comm, (k + 1) as f64 * comm);
            let (v, rate) = master_speed(t);
            assert_eq!(inst.set_real(&[RealVar::V.vr()], &[v]), OK);
            let (vr, order) = (RealVar::V.vr(), 1);
            // SAFETY: one element each.
            let status = unsafe {
                support::fmi2::raw::lib().fmi2SetRealInputDerivatives(inst.c, &vr, 1, &order, &rate)
            };
            assert_eq!(status, OK);
            assert_eq!(inst.do_step(t, t_next - t), OK);
            reference.across(
                (t, t_next),
                2.5e-4,
                &|s| Pin::towed(v + rate * (s - t)),
                &mut crossings,
            );
            let (_, x) = inst.get_real(&[psi, RealVar::Omega.vr(), RealVar::qL.vr()]);
            worst = (0..3)
                .map(|i| (x[i] - reference.y[i]).abs())
                .fold(worst, f64::max);
        }
        eprintln!(
            "V and its rate set every {} ms, tolerance 1e-10, l_C = {}: {} crossings, largest difference from the \
             reference {worst:e}",
            comm * 1e3,
            caster.l_c,
            crossings.len()
        );
        assert!(crossings.len() >= 10, "the run crosses the surfaces");
        // Measured: 2.2e-11, 9.5e-10 and 2.0e-8. Where the short-step pair takes the steps (5 and 10 ms) its
        // estimate must hold the error within a few tolerances; at 20 ms DOP853 takes them, each step's local
        // error up to the tolerance, and 250 of them add up to within 250 tolerances.
        let steps = t_end / comm;
        let bar = if comm < 0.015 {
            20.0 * 1e-10
        } else {
            steps * 1e-10
        };
        assert!(worst < bar, "{worst:e} against {bar:e}");
    }
}

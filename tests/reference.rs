//! DOP853 with event location against an independent method on the shimmy model: classical fixed-step RK4
//! with Richardson extrapolation, restarted at the same events with the same region switch.

use caster_wheel::dynamics::{Dynamics, State, QL};
use caster_wheel::params::Parameters;
use caster_wheel::simulation::{Event, Simulation};
use caster_wheel::tyre::Region;
use caster_wheel::variables::{start_speed, start_state};

fn rk4(f: &dyn Fn(&State) -> State, y0: State, t0: f64, t1: f64, n: usize) -> State {
    let h = (t1 - t0) / n as f64;
    let mut y = y0;
    for _ in 0..n {
        let k1 = f(&y);
        let k2 = f(&(y + k1 * (h / 2.0)));
        let k3 = f(&(y + k2 * (h / 2.0)));
        let k4 = f(&(y + k3 * h));
        y += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    y
}

/// RK4 at steps of about `h` and `h/2` over [t0, t1], extrapolated: the h⁴ error term cancels.
fn richardson(f: &dyn Fn(&State) -> State, y0: State, t0: f64, t1: f64, h: f64) -> State {
    let n = ((t1 - t0) / h).ceil().max(1.0) as usize;
    let coarse = rk4(f, y0, t0, t1, n);
    let fine = rk4(f, y0, t0, t1, 2 * n);
    fine + (fine - coarse) / 15.0
}

#[test]
fn dop853_with_events_agrees_with_extrapolated_rk4_to_1e_9_over_10_s() {
    let params = Parameters::default();
    let (v, x0, t_end) = (start_speed(), start_state(), 10.0);
    let mut sim = Simulation::new(params, v, x0, 0.0, 1e-12);
    let mut events: Vec<Event> = Vec::new();
    sim.advance_to(t_end, &mut |e| events.push(*e)).unwrap();
    assert!(events.len() >= 20, "only {} crossings", events.len());

    let dynamics = Dynamics::new(params);
    let mut region = Region::of(x0[QL], dynamics.tyre.q_crit);
    let (mut t, mut y) = (0.0, x0);
    let mut worst: f64 = 0.0;
    for e in &events {
        let f = |x: &State| dynamics.rhs(region, v, x);
        y = richardson(&f, y, t, e.time, 2e-4);
        worst = worst.max((y - e.state).amax());
        assert_eq!(e.from, region);
        (t, region) = (e.time, e.to);
        // The located crossing lies on its surface to the accuracy a 1e-13 s bracket gives.
        let level = e.surface.level(dynamics.tyre.q_crit);
        let dq = dynamics.rhs(e.from, v, &e.state)[QL].abs();
        assert!((e.state[QL] - level).abs() <= 1e-13 * dq + 1e-15, "{e:?}");
    }
    let f = |x: &State| dynamics.rhs(region, v, x);
    y = richardson(&f, y, t, t_end, 2e-4);
    worst = worst.max((y - sim.state()).amax());
    eprintln!(
        "DOP853 (tol 1e-12) vs RK4+Richardson over {} events: largest difference {worst:e}",
        events.len()
    );
    assert!(worst < 1e-9, "largest difference {worst:e}");
}

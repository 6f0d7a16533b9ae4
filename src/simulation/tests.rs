//! The simulation's own tests: crossings, restarts, the domain and persistence.

use super::*;
use crate::dynamics::{OMEGA, PSI};
use crate::snapshot::{Persist, Reader, Writer};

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

/// The budget is per simulated second across calls: at an importer's 1 ms steps a run far too stiff to finish
/// (f1 = 1e16 N/m takes about 21,000 internal steps a millisecond) stalls within one bucket of steps, as one long
/// call does. Counted per call, as it once was, every 1 ms call fitted and 0.1 s took 2.1 million steps.
#[test]
fn the_step_budget_holds_across_calls_at_an_importers_step() {
    let stiff = Parameters {
        f1: 1e16,
        ..Parameters::default()
    };
    let mut sim = Simulation::new(stiff, 1.0, State::new(0.1, 0.0, 0.0), 0.0, 1e-9);
    let mut calls = 0;
    let err = loop {
        calls += 1;
        assert!(calls <= 50, "no stall by t = 0.05 s");
        if let Err(e) = sim.advance_to(f64::from(calls) * 1e-3, |_| false) {
            break e;
        }
    };
    let SimError::Stalled { time, .. } = err else {
        panic!("{err}")
    };
    let steps = sim.stats().accepted;
    // One bucket, and what the simulated time refilled.
    let allowed = MAX_STEPS_PER_SECOND * (1.0 + time);
    assert!(
        (steps as f64) <= allowed && (steps as f64) > 0.5 * MAX_STEPS_PER_SECOND,
        "{steps} steps by t = {time}"
    );
    // A run that takes a step per millisecond for ever never runs out: the bucket refills faster.
    let mut budget = StepBudget::new(0.0);
    assert!((0..1_000_000).all(|k| budget.take(f64::from(k) * 1e-3)));
    // Steps at one instant empty it after exactly one bucket.
    let mut budget = StepBudget::new(0.0);
    let taken = (0..200_000).take_while(|_| budget.take(0.0)).count();
    assert_eq!(taken as f64, MAX_STEPS_PER_SECOND);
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
fn stopping_at_every_event_finds_the_events_of_an_uninterrupted_run_and_defers_those_past_a_point()
{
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

/// The brush tyre (whose q_crit follows the load), twenty times as stiff as Table 1's (q_crit 18 mm at 180 N, not
/// 0.36 m, so that a shimmy slides), and a ramp of its load from 180 N at `rate` N/s from t = 0.
fn brush_ramp(rate: f64) -> (crate::params::Settings, LoadRamp) {
    let settings = crate::params::Settings {
        tyre_input: crate::params::TyreInput::Brush,
        c_alpha: 20.0 * 180.3,
        ..Default::default()
    };
    (settings, LoadRamp::new(settings, 180.0, rate, 0.0))
}

/// q_crit of the brush tyre at `f_z`, apart from the ramp: the settings resolved at that load.
fn q_crit_at_load(settings: &crate::params::Settings, f_z: f64) -> f64 {
    settings.resolved_at(f_z).params.tyre().q_crit
}

#[test]
fn with_the_load_ramping_every_crossing_sits_on_the_surface_of_the_load_at_its_time() {
    // Lightening from 180 N to 60 N: q_crit shrinks, and the tyre slides more and more.
    let (settings, ramp) = brush_ramp(-20.0);
    let mut sim = Simulation::new(
        settings.resolved(),
        1.0,
        State::new(0.2, 0.0, 0.0),
        0.0,
        1e-10,
    );
    sim.ramp_load(ramp);
    let mut events = Vec::new();
    sim.advance_to(6.0, |e| {
        events.push(*e);
        false
    })
    .unwrap();
    let crit: Vec<_> = events
        .iter()
        .filter(|e| e.surface != Surface::Zero)
        .collect();
    assert!(crit.len() > 10, "{} crossings of |qL| = q_crit", crit.len());
    let qc0 = q_crit_at_load(&settings, 180.0);
    let mut moved: f64 = 0.0;
    for e in &events {
        let qc = q_crit_at_load(&settings, ramp.load(e.time));
        assert!(
            (e.state[QL] - e.surface.level(qc)).abs() < 1e-11,
            "{e:?}, q_crit {qc}"
        );
        assert_eq!(Region::of(e.state[QL], qc), e.to, "{e:?}");
        moved = moved.max((e.surface.level(qc) - e.surface.level(qc0)).abs());
    }
    // The surfaces moved by far more than the location's accuracy: the held load's would fail the check above.
    assert!(moved > 1e-3 * qc0, "the surfaces moved by {moved} m only");
    // The model at the communication time is the one at the load reached.
    assert_eq!(
        sim.dynamics().params,
        settings.resolved_at(ramp.load(6.0)).params
    );
}

#[test]
fn a_load_ramp_through_the_lift_threshold_lifts_the_wheel_there_and_a_rising_one_sets_it_down() {
    let (settings, down) = brush_ramp(-180.0);
    // The load reaches LIFT_FRACTION F_z0 = 0.18 N at t = 0.999 s.
    let t_lift = (tyre::load::LIFT_FRACTION * settings.f_z0 - 180.0) / -180.0;
    assert_eq!(down.switch_time(), Some(t_lift));
    let run = |cuts: &[f64]| {
        let x0 = State::new(0.05, 0.0, 0.0);
        let mut sim = Simulation::new(settings.resolved(), 1.0, x0, 0.0, 1e-11);
        sim.ramp_load(down);
        for &t in cuts {
            sim.advance_to(t, |_| false).unwrap();
        }
        sim
    };
    // Cut anywhere, the same run: the lift is located in time, not at a communication point.
    let coarse = run(&[0.4, 1.6]);
    let fine = run(&(1..=160).map(|k| k as f64 * 0.01).collect::<Vec<_>>());
    assert!(
        (coarse.state() - fine.state()).norm() < 1e-9,
        "{} against {}",
        coarse.state(),
        fine.state()
    );
    assert!(coarse.dynamics().is_lifted());
    // Lifted from t_lift: qL held, and Ω decays on the damper alone (no king-pin spring by default).
    let mut sim = run(&[t_lift]);
    let at_lift = *sim.state();
    sim.advance_to(1.6, |_| false).unwrap();
    let p = settings.resolved();
    assert_eq!(p.k_t, 0.0);
    let decay = (-p.d_t * (1.6 - t_lift) / p.inertia()).exp();
    let (x, x_lift) = (sim.state(), at_lift);
    assert_eq!(x[QL], x_lift[QL]);
    assert!(
        (x[OMEGA] - x_lift[OMEGA] * decay).abs() < 1e-9,
        "{} against {}",
        x[OMEGA],
        x_lift[OMEGA] * decay
    );
    assert!(
        x_lift[OMEGA].abs() > 1e-2,
        "the yaw rate at the lift, {}",
        x_lift[OMEGA]
    );
    // Rising again from 0 N at 360 N/s: on the ground from 0.5 ms on, in the region of qL at the new q_crit.
    let up = LoadRamp::new(settings, 0.0, 360.0, 1.6);
    assert_eq!(up.switch_time(), Some(1.6 + 0.18 / 360.0));
    sim.ramp_load(up);
    sim.advance_to(1.7, |_| false).unwrap();
    assert!(!sim.dynamics().is_lifted());
    assert_eq!(
        sim.dynamics().params,
        settings.resolved_at(up.load(1.7)).params
    );
}

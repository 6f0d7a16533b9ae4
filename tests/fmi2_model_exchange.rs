//! The Model Exchange interface of the packaged FMU through its C ABI, driven by an importer of our own: RK4 at
//! a fixed step, event detection on the sign of the event indicators, crossings located by bisection on the
//! step, event mode at each crossing. Its result must match the Co-Simulation run.

mod support;

use caster_wheel::model_exchange::{INDICATORS, OMEGA_INDICATOR};
use caster_wheel::params::Parameters;
use caster_wheel::simulation::Simulation;
use caster_wheel::variables::{start_speed, start_state, IntegerVar, RealVar};
use fmi::fmi2::instance::{Common as _, InstanceME, ModelExchange as _};
use fmi::EventFlags;

fn instance(name: &str) -> InstanceME {
    let mut inst = support::fmi2::packaged()
        .instantiate_me(&support::unique_name(name), false, false)
        .unwrap();
    inst.setup_experiment(None, 0.0, Some(10.0)).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    event_iteration(&mut inst);
    inst.enter_continuous_time_mode().unwrap();
    inst
}

fn event_iteration(inst: &mut InstanceME) {
    let mut flags = EventFlags::default();
    loop {
        flags.reset();
        inst.new_discrete_states(&mut flags).unwrap();
        assert!(!flags.terminate_simulation);
        if !flags.discrete_states_need_update {
            break;
        }
    }
}

fn regime(inst: &mut InstanceME) -> i32 {
    let mut r = [0];
    inst.get_integer(&[IntegerVar::regime.vr()], &mut r)
        .unwrap();
    r[0]
}

fn indicators(inst: &mut InstanceME, t: f64, x: &[f64; 3]) -> [f64; INDICATORS] {
    inst.set_time(t).unwrap();
    inst.set_continuous_states(x).unwrap();
    let mut z = [0.0; INDICATORS];
    inst.get_event_indicators(&mut z).unwrap();
    z
}

fn derivatives(inst: &mut InstanceME, t: f64, x: &[f64; 3]) -> [f64; 3] {
    inst.set_time(t).unwrap();
    inst.set_continuous_states(x).unwrap();
    let mut dx = [0.0; 3];
    inst.get_derivatives(&mut dx).unwrap();
    dx
}

/// One classical RK4 step of the importer, through fmi2GetDerivatives.
fn rk4(inst: &mut InstanceME, t: f64, x: [f64; 3], h: f64) -> [f64; 3] {
    let add =
        |x: [f64; 3], k: [f64; 3], s: f64| [x[0] + s * k[0], x[1] + s * k[1], x[2] + s * k[2]];
    let k1 = derivatives(inst, t, &x);
    let k2 = derivatives(inst, t + h / 2.0, &add(x, k1, h / 2.0));
    let k3 = derivatives(inst, t + h / 2.0, &add(x, k2, h / 2.0));
    let k4 = derivatives(inst, t + h, &add(x, k3, h));
    std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

fn sign_changed(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).any(|(a, b)| (*a >= 0.0) != (*b >= 0.0))
}

#[test]
fn an_rk4_importer_with_event_location_matches_co_simulation() {
    let mut inst = instance("me-rk4");
    let (t_end, h): (f64, f64) = (10.0, 1e-3);
    let s = start_state();
    let (mut t, mut x) = (0.0, [s[0], s[1], s[2]]);
    let mut z = indicators(&mut inst, t, &x);
    let mut changes = Vec::new();
    let mut extrema = 0;
    while t < t_end - 1e-12 {
        let step = h.min(t_end - t);
        let next = rk4(&mut inst, t, x, step);
        let z_next = indicators(&mut inst, t + step, &next);
        if !sign_changed(&z, &z_next) {
            let mut enter = false;
            let mut terminate = false;
            inst.completed_integrator_step(true, &mut enter, &mut terminate)
                .unwrap();
            assert!(!enter && !terminate);
            (t, x, z) = (t + step, next, z_next);
            continue;
        }
        // Bisect the step length until the crossing is bracketed to 1e-12 s, then take the step past it.
        let (mut lo, mut hi) = (0.0, step);
        while hi - lo > 1e-12 {
            let mid = 0.5 * (lo + hi);
            let xm = rk4(&mut inst, t, x, mid);
            if sign_changed(&z, &indicators(&mut inst, t + mid, &xm)) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let before = regime(&mut inst);
        x = rk4(&mut inst, t, x, hi);
        t += hi;
        let z_event = indicators(&mut inst, t, &x);
        // Which indicators crossed: a switching surface changes the region, Omega alone (an extremum of psi,
        // for the shimmy monitors) changes nothing.
        let crossed: Vec<usize> = (0..INDICATORS)
            .filter(|&i| (z[i] >= 0.0) != (z_event[i] >= 0.0))
            .collect();
        z = z_event;
        inst.enter_event_mode().unwrap();
        event_iteration(&mut inst);
        inst.enter_continuous_time_mode().unwrap();
        let after = regime(&mut inst);
        if crossed == [OMEGA_INDICATOR] {
            assert_eq!(
                after, before,
                "an extremum of psi changes no region, t = {t}"
            );
            extrema += 1;
        } else {
            assert_ne!(
                after, before,
                "the region changes at the located crossing, t = {t}"
            );
            changes.push((t, after));
        }
    }

    let mut sim = Simulation::new(
        Parameters::default(),
        start_speed(),
        start_state(),
        0.0,
        1e-11,
    );
    let mut events = Vec::new();
    sim.advance_to(t_end, |e| {
        events.push((e.time, e.to.code()));
        false
    })
    .unwrap();
    assert_eq!(events.len(), 23);
    assert_eq!(changes.len(), events.len());
    let mut worst_time: f64 = 0.0;
    for (got, want) in changes.iter().zip(&events) {
        assert_eq!(got.1, want.1, "region after the change at t = {}", want.0);
        worst_time = worst_time.max((got.0 - want.0).abs());
    }
    eprintln!("ME (RK4, 1 ms) vs CS: region-change times differ by at most {worst_time:e} s");
    // RK4's global error at 1 ms shifts the crossings (measured 1.8e-10 s).
    assert!(worst_time < 1e-9, "{worst_time:e}");
    // docs/measured.md's figure: 1.6e-9 (Omega), measured with tol 1e-11 for CS.
    for (i, (got, want)) in x.iter().zip(sim.state().iter()).enumerate() {
        eprintln!(
            "ME (RK4, 1 ms) vs CS, state {i}: difference {:e}",
            got - want
        );
        assert!((got - want).abs() < 3e-9, "state {i}: {got} vs {want}");
    }
    // The shimmy monitors in ME, fed at the importer's events (Omega's zeros located to 1e-12 s), are the CS
    // run's, which locates the extrema on its dense output: to RK4's accuracy at 1 ms.
    let cs = sim.shimmy();
    assert!(extrema >= 2 * cs.periods as usize, "{extrema} extrema");
    let monitors = [
        RealVar::psi_max,
        RealVar::t_psi_max,
        RealVar::psi_min,
        RealVar::t_psi_min,
        RealVar::shimmy_amplitude,
        RealVar::shimmy_period,
    ];
    let mut me = [0.0; 6];
    inst.get_real(&monitors.map(RealVar::vr), &mut me).unwrap();
    let (max, min) = (cs.max.unwrap(), cs.min.unwrap());
    let want = [
        max.1,
        max.0,
        min.1,
        min.0,
        cs.amplitude.unwrap(),
        cs.period.unwrap(),
    ];
    for ((var, got), want) in monitors.iter().zip(me).zip(want) {
        eprintln!(
            "ME (RK4, 1 ms) vs CS, {}: difference {:e}",
            var.name(),
            got - want
        );
        // Measured: 1.8e-10 s in the times, 3e-11 rad in the angles.
        assert!((got - want).abs() < 1e-9, "{}: {got} vs {want}", var.name());
    }
    let mut periods = [0];
    inst.get_integer(&[IntegerVar::shimmy_periods.vr()], &mut periods)
        .unwrap();
    assert_eq!(periods[0] as u64, cs.periods);
}

#[test]
fn crossings_an_importer_step_skips_over_leave_the_region_consistent_with_ql() {
    let mut inst = instance("me-double");
    let at = |inst: &mut InstanceME, q: f64| -> i32 {
        indicators(inst, 0.0, &[0.01, 0.0, q]);
        inst.enter_event_mode().unwrap();
        event_iteration(inst);
        inst.enter_continuous_time_mode().unwrap();
        regime(inst)
    };
    assert_eq!(at(&mut inst, 0.01), 1);
    // One crossing seen by the importer: the indicator changed sign, the region follows.
    assert_eq!(at(&mut inst, -0.01), -1);
    // Two crossings within one importer step: the sign at the step's ends is the same and so is the region,
    // which is still the one that contains qL.
    indicators(&mut inst, 0.0, &[0.01, 0.0, 0.02]);
    assert_eq!(at(&mut inst, -0.02), -1);
    // And a jump across q_crit and zero at once lands in the sliding region.
    assert_eq!(at(&mut inst, 0.5), 2);
    let dx = derivatives(&mut inst, 0.0, &[0.01, 0.0, 0.5]);
    let want = caster_wheel::dynamics::Dynamics::new(Parameters::default()).rhs(
        caster_wheel::tyre::Region::SlidingPos,
        start_speed(),
        &caster_wheel::dynamics::State::new(0.01, 0.0, 0.5),
    );
    for i in 0..3 {
        assert!(
            (dx[i] - want[i]).abs() <= 1e-12 * want[i].abs().max(1.0),
            "{i}: {} vs {}",
            dx[i],
            want[i]
        );
    }
}

/// The FMU Compliance Checker's way of finding events: forward Euler, an event where `z * z_prev < 0`, and
/// `z_prev` refreshed only at initialization and after an event. From the default start, q_L = 0, it must see
/// the region changes Co-Simulation sees: an indicator that were exactly 0 there would hide the first crossing
/// and every one after it.
#[test]
fn a_product_test_importer_from_the_default_start_sees_the_region_changes_of_co_simulation() {
    let mut inst = instance("me-product");
    let (t_end, h): (f64, f64) = (10.0, 1e-4);
    let s = start_state();
    let (mut t, mut x) = (0.0, [s[0], s[1], s[2]]);
    let mut z_prev = indicators(&mut inst, t, &x);
    let regime_start = regime(&mut inst);
    let mut seen = Vec::new();
    for k in 1..=(t_end / h).round() as usize {
        let dx = derivatives(&mut inst, t, &x);
        x = std::array::from_fn(|i| x[i] + h * dx[i]);
        t = k as f64 * h;
        let z = indicators(&mut inst, t, &x);
        if z.iter().zip(&z_prev).any(|(z, p)| z * p < 0.0) {
            inst.enter_event_mode().unwrap();
            event_iteration(&mut inst);
            inst.enter_continuous_time_mode().unwrap();
            // Omega's zeros are events too, which change no region.
            let now = regime(&mut inst);
            if seen.last().map_or(regime_start, |e: &(f64, i32)| e.1) != now {
                seen.push((t, now));
            }
            z_prev = indicators(&mut inst, t, &x);
        }
    }
    let mut sim = Simulation::new(
        Parameters::default(),
        start_speed(),
        start_state(),
        0.0,
        1e-11,
    );
    let mut located = Vec::new();
    sim.advance_to(t_end, |e| {
        located.push((e.time, e.to.code()));
        false
    })
    .unwrap();
    assert_eq!(located.len(), 23);
    let regions = |v: &[(f64, i32)]| v.iter().map(|e| e.1).collect::<Vec<_>>();
    assert_eq!(regions(&seen), regions(&located));
    let worst = seen
        .iter()
        .zip(&located)
        .map(|(a, b)| (a.0 - b.0).abs())
        .fold(0.0, f64::max);
    eprintln!("product-test importer (Euler, 0.1 ms): largest event-time difference {worst:e} s");
    // Forward Euler's phase error over 10 s of growing shimmy: 1.4e-3 s measured.
    assert!(worst < 3e-3, "{worst}");
}

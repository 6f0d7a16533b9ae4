//! The shimmy monitors (`caster_wheel::shimmy`) against computations of their own: the extrema of a run sampled
//! every 1 ms, refined by a quartic through five samples, and the periodic orbits found by shooting
//! (`analysis::periodic::limit_cycle`); and the monitors' independence of how the run is cut into communication
//! steps, their values through the FMU's C ABI and across an FMU state.

mod support;

use caster_wheel::analysis::periodic::limit_cycle;
use caster_wheel::dynamics::{Carrier, State};
use caster_wheel::params::Parameters;
use caster_wheel::shimmy::Shimmy;
use caster_wheel::simulation::Simulation;
use caster_wheel::variables::{IntegerVar, RealVar};
use fmi_sys::fmi2::*;
use support::fmi2::raw::{lib, Inst};

const TOL: f64 = 1e-10;

fn run(v: f64) -> Simulation {
    Simulation::new(
        Parameters::default(),
        v,
        State::new(0.01, 0.0, 0.0),
        0.0,
        TOL,
    )
}

/// The extremum of the quartic through five samples h apart centred on sample i: (time, value).
fn quartic_extremum(t: &[f64], p: &[f64], i: usize, h: f64) -> (f64, f64) {
    // Newton on the derivative of the interpolating polynomial in s = (t - t_i)/h, from s = 0.
    let y = [p[i - 2], p[i - 1], p[i], p[i + 1], p[i + 2]];
    let value = |s: f64| -> f64 {
        // Lagrange on the nodes -2..2.
        let nodes = [-2.0, -1.0, 0.0, 1.0, 2.0];
        (0..5)
            .map(|j| {
                let l: f64 = (0..5)
                    .filter(|&k| k != j)
                    .map(|k| (s - nodes[k]) / (nodes[j] - nodes[k]))
                    .product();
                y[j] * l
            })
            .sum()
    };
    let d = 1e-4;
    let mut s = 0.0;
    for _ in 0..50 {
        let (f0, fp, fm) = (value(s), value(s + d), value(s - d));
        let first = (fp - fm) / (2.0 * d);
        let second = (fp - 2.0 * f0 + fm) / (d * d);
        let step = first / second;
        s -= step;
        if step.abs() < 1e-13 {
            break;
        }
    }
    (t[i] + s * h, value(s))
}

/// The cubic through four samples, at `x`.
fn cubic_at(t: &[f64], y: &[f64], x: f64) -> f64 {
    (0..4)
        .map(|j| {
            let l: f64 = (0..4)
                .filter(|&k| k != j)
                .map(|k| (x - t[k]) / (t[j] - t[k]))
                .product();
            y[j] * l
        })
        .sum()
}

/// The root between the middle two of four samples, of the cubic through them (bisection).
fn cubic_root(t: &[f64], y: &[f64]) -> f64 {
    let value = |x: f64| cubic_at(t, y, x);
    let (mut a, mut b) = (t[1], t[2]);
    for _ in 0..80 {
        let m = 0.5 * (a + b);
        if value(m) < 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Runs 20 s at 1 ms communication steps on the carrier `carrier(t)` (the inputs and their rates set at each
/// communication point t) and holds every monitor the run shows to the same quantities computed from the samples
/// alone of the articulation psi - theta: each extremum from a quartic through five samples, each period from the
/// upward crossings of qL = 0 by a cubic through four, and for every complete period its max|psi - theta| from
/// the fitted extrema and the period's ends, and its change from the period before. Returns the fitted extrema.
fn holds_to_the_samples(
    label: &str,
    carrier: impl Fn(f64) -> (Carrier, Carrier),
) -> Vec<(f64, f64)> {
    let mut sim = run(carrier(0.0).0.v);
    let (c0, r0) = carrier(0.0);
    sim.set_carrier(c0, r0);
    let h = 1e-3;
    let (mut times, mut psi, mut ql) = (vec![0.0], vec![0.01 - c0.theta], vec![0.0]);
    let mut shown: Vec<Shimmy> = vec![*sim.shimmy()];
    for k in 1..=20_000 {
        let t = k as f64 * h;
        sim.advance_to(t, |_| false).unwrap();
        let (c, r) = carrier(t);
        times.push(t);
        psi.push(sim.state()[0] - c.theta);
        ql.push(sim.state()[2]);
        shown.push(*sim.shimmy());
        sim.set_carrier(c, r);
    }
    let mut extrema = Vec::new();
    for i in 2..psi.len() - 3 {
        let (a, b, c) = (psi[i - 1], psi[i], psi[i + 1]);
        if !((b > a && b >= c) || (b < a && b <= c)) {
            continue;
        }
        let (t_fit, p_fit) = quartic_extremum(&times, &psi, i, h);
        extrema.push((t_fit, p_fit));
        // What the monitors show two samples later, when the extremum lies behind the communication time.
        let s = shown[i + 2];
        let (t_m, p_m) = if b > a {
            s.max.unwrap()
        } else {
            s.min.unwrap()
        };
        assert!(
            (t_m - t_fit).abs() < 1e-7 && (p_m - p_fit).abs() < 1e-9 * p_fit.abs().max(1e-3),
            "{label}: extremum at {t_fit} s, psi {p_fit}; the monitor shows {t_m} s, psi {p_m}"
        );
    }
    assert!(extrema.len() > 20, "{label}: {} extrema", extrema.len());
    let crossings: Vec<(usize, f64)> = (2..ql.len() - 1)
        .filter(|&i| ql[i - 1] < 0.0 && ql[i] >= 0.0)
        .map(|i| (i, cubic_root(&times[i - 2..i + 2], &ql[i - 2..i + 2])))
        .collect();
    // |psi - theta| at a crossing, by the cubic through the four samples around it.
    let end = |i: usize, t: f64| cubic_at(&times[i - 2..i + 2], &psi[i - 2..i + 2], t).abs();
    let amplitude = |(i_from, from): (usize, f64), (i_to, to): (usize, f64)| {
        extrema
            .iter()
            .filter(|(t, _)| *t > from && *t < to)
            .map(|(_, p)| p.abs())
            .fold(end(i_from, from).max(end(i_to, to)), f64::max)
    };
    // Every complete period, as shown two samples after the crossing that completes it.
    let mut before: Option<f64> = None;
    for (k, pair) in crossings.windows(2).enumerate() {
        let [(i_from, from), (i, to)] = [pair[0], pair[1]];
        let Some(s) = shown.get(i + 2) else { break };
        let last = amplitude((i_from, from), (i, to));
        assert_eq!(s.periods, k as u64 + 1, "{label}");
        assert!(
            (s.period.unwrap() - (to - from)).abs() < 1e-7,
            "{label}: period ending at {to}"
        );
        assert!(
            (s.amplitude.unwrap() - last).abs() < 1e-9,
            "{label}: period ending at {to} s: amplitude {} against {last} from the samples",
            s.amplitude.unwrap()
        );
        if let Some(before) = before {
            let growth = last / before - 1.0;
            assert!(
                (s.growth.unwrap() - growth).abs() < 1e-8,
                "{label}: growth {} against {growth}",
                s.growth.unwrap()
            );
        }
        before = Some(last);
    }
    assert!(
        crossings.len() > 10,
        "{label}: {} crossings",
        crossings.len()
    );
    extrema
}

#[test]
fn each_extremum_and_period_is_what_the_1_ms_samples_give_on_a_growing_shimmy() {
    for v in [0.5, 1.0, 1.5] {
        let extrema = holds_to_the_samples(&format!("V = {v}"), |_| {
            (Carrier::towed(v), Carrier::default())
        });
        // The oscillation grows from psi = 0.01: its extrema differ in size.
        let first = extrema[1].1.abs();
        let last = extrema[extrema.len() - 1].1.abs();
        assert!(last > 3.0 * first, "V = {v}: {first} -> {last}");
    }
}

/// Towed at an angle (V_y = ±0.1 m/s) the wheel shimmies about psi = ±atan(0.1): its maxima and minima differ in
/// size, so the largest |psi| over a period is not the last extremum's.
#[test]
fn about_an_offset_the_amplitude_is_the_largest_angle_of_the_period() {
    for v_y in [0.1, -0.1] {
        let carrier = Carrier {
            v_y,
            ..Carrier::towed(1.0)
        };
        let extrema =
            holds_to_the_samples(&format!("V_y = {v_y}"), |_| (carrier, Carrier::default()));
        let tail = &extrema[extrema.len() - 4..];
        let (max, min) = tail.iter().fold((f64::MIN, f64::MAX), |(hi, lo), &(_, p)| {
            (hi.max(p), lo.min(p))
        });
        // The offset: the cycle's centre is on the side of V_y, by more than a tenth of it.
        assert!(
            (0.5 * (max + min)) * v_y.signum() > 0.01,
            "V_y = {v_y}: extrema {max} and {min}"
        );
    }
}

/// On a carrier that turns on a circle (J at 1 m/s along its heading theta = 0.2 t, with the centripetal
/// acceleration), the caster follows the heading and shimmies about it: the monitors follow the articulation
/// psi - theta. Psi itself grows by 4 rad over the run and, while the shimmy is small (Omega - theta_dot of a few
/// hundredths of a rad/s against theta_dot = 0.2), has no extrema at all.
#[test]
fn on_a_turning_carrier_the_monitors_follow_the_articulation() {
    let (speed, rate) = (1.0, 0.2);
    let extrema = holds_to_the_samples("a carrier turning at 0.2 rad/s", |t| {
        let theta = rate * t;
        let (sin, cos) = theta.sin_cos();
        let (a_x, a_y) = (-speed * rate * sin, speed * rate * cos);
        let carrier = Carrier {
            v: speed * cos,
            v_y: speed * sin,
            a_x,
            a_y,
            theta,
            theta_dot: rate,
        };
        // The rates: d(V)/dt = a_x, d(V_y)/dt = a_y, the acceleration's turn, theta_dot, no yaw acceleration.
        let rates = Carrier {
            v: a_x,
            v_y: a_y,
            a_x: -rate * a_y,
            a_y: rate * a_x,
            theta: rate,
            theta_dot: 0.0,
        };
        (carrier, rates)
    });
    let first = extrema[1].1.abs();
    let last = extrema[extrema.len() - 1].1.abs();
    assert!(last > 3.0 * first && last < 1.0, "{first} -> {last}");
}

#[test]
fn on_the_limit_cycle_the_amplitude_and_period_are_the_shooting_orbit_s() {
    let p = Parameters::default();
    for v in [0.3, 0.6, 1.0, 1.5] {
        let orbit = limit_cycle(&p, v).unwrap();
        let mut sim = run(v);
        sim.advance_to(300.0, |_| false).unwrap();
        let s = sim.shimmy();
        let (amplitude, period) = (s.amplitude.unwrap(), s.period.unwrap());
        let rel = (amplitude - orbit.max_psi).abs() / orbit.max_psi;
        println!(
            "V = {v}: amplitude {amplitude} against {} ({rel:.1e} relative), period {period} against {} ({:.1e} s), growth {:.1e}, {} periods",
            orbit.max_psi,
            orbit.period,
            (period - orbit.period).abs(),
            s.growth.unwrap(),
            s.periods
        );
        assert!(rel < 5e-6, "V = {v}: {rel}");
        assert!((period - orbit.period).abs() < 1e-7, "V = {v}");
        assert!(s.growth.unwrap().abs() < 1e-6, "V = {v}");
    }
}

#[test]
fn the_monitors_do_not_depend_on_the_communication_steps() {
    let whole = {
        let mut sim = run(1.0);
        sim.advance_to(40.0, |_| false).unwrap();
        *sim.shimmy()
    };
    for h in [1e-3, 0.01, 0.37, 1.0_f64] {
        let mut sim = run(1.0);
        let n = (40.0 / h).round() as usize;
        for k in 1..=n {
            sim.advance_to((k as f64 * h).min(40.0), |_| false).unwrap();
        }
        sim.advance_to(40.0, |_| false).unwrap();
        assert_eq!(*sim.shimmy(), whole, "h = {h}");
    }
}

#[test]
fn before_the_first_period_completes_nothing_is_shown() {
    let mut sim = run(1.0);
    assert_eq!(*sim.shimmy(), Shimmy::default());
    sim.advance_to(0.3, |_| false).unwrap();
    let s = sim.shimmy();
    assert_eq!(
        (s.periods, s.period, s.amplitude, s.growth),
        (0, None, None, None)
    );
}

/// The monitors' variables, in the order of [`shown`].
const MONITORS: [RealVar; 7] = [
    RealVar::psi_max,
    RealVar::t_psi_max,
    RealVar::psi_min,
    RealVar::t_psi_min,
    RealVar::shimmy_amplitude,
    RealVar::shimmy_period,
    RealVar::shimmy_growth,
];

/// What the rlib's monitors give for the monitors' variables: 0 where nothing is shown, and the start time (0)
/// for a time.
fn shown(s: &Shimmy) -> [f64; 7] {
    let (max, min) = (s.max.unwrap_or((0.0, 0.0)), s.min.unwrap_or((0.0, 0.0)));
    [
        max.1,
        max.0,
        min.1,
        min.0,
        s.amplitude.unwrap_or(0.0),
        s.period.unwrap_or(0.0),
        s.growth.unwrap_or(0.0),
    ]
}

fn read(inst: &Inst) -> ([f64; 7], i32) {
    let (status, values) = inst.get_real(&MONITORS.map(RealVar::vr));
    assert_eq!(status, fmi2Status_fmi2OK);
    let mut periods = -1;
    // SAFETY: one value reference, one value.
    let status =
        unsafe { lib().fmi2GetInteger(inst.c, &IntegerVar::shimmy_periods.vr(), 1, &mut periods) };
    assert_eq!(status, fmi2Status_fmi2OK);
    (values.try_into().unwrap(), periods)
}

fn bits(values: &[f64; 7]) -> [u64; 7] {
    values.map(f64::to_bits)
}

#[test]
fn through_the_c_abi_the_monitors_are_the_model_s_at_any_step_and_across_an_fmu_state() {
    let mut sim = Simulation::new(
        Parameters::default(),
        1.0,
        State::new(0.01, 0.0, 0.0),
        0.0,
        1e-9,
    );
    for h in [1e-3, 0.25, 1.0_f64] {
        let inst = Inst::new(false);
        assert_eq!(inst.setup(None), fmi2Status_fmi2OK);
        assert_eq!(inst.enter_init(), fmi2Status_fmi2OK);
        assert_eq!(inst.exit_init(), fmi2Status_fmi2OK);
        let (before, periods) = read(&inst);
        assert!(
            before.iter().all(|&x| x == 0.0) && periods == 0,
            "{before:?}"
        );
        let n = (20.0 / h).round() as usize;
        for k in 0..n {
            assert_eq!(inst.do_step(k as f64 * h, h), fmi2Status_fmi2OK);
        }
        sim.advance_to(20.0, |_| false).unwrap();
        let (values, periods) = read(&inst);
        assert_eq!(bits(&values), bits(&shown(sim.shimmy())), "h = {h}");
        assert_eq!(periods as u64, sim.shimmy().periods);
        assert!(periods > 15, "{periods}");
    }
    // Saved at 10.3 s (ahead of the communication time the integrator may hold marks not yet shown), restored
    // into a new instance, both continued to 20 s: the same monitors.
    let inst = Inst::new(false);
    let (mut bytes, mut size) = (Vec::new(), 0usize);
    for (i, stop) in [(0, 10.3), (1, 20.0)] {
        if i == 0 {
            assert_eq!(inst.setup(None), fmi2Status_fmi2OK);
            assert_eq!(inst.enter_init(), fmi2Status_fmi2OK);
            assert_eq!(inst.exit_init(), fmi2Status_fmi2OK);
            assert_eq!(inst.do_step(0.0, stop), fmi2Status_fmi2OK);
            let mut state: fmi2FMUstate = std::ptr::null_mut();
            // SAFETY: the instance is live; the state handle and the size slot are ours.
            unsafe {
                assert_eq!(lib().fmi2GetFMUstate(inst.c, &mut state), fmi2Status_fmi2OK);
                assert_eq!(
                    lib().fmi2SerializedFMUstateSize(inst.c, state, &mut size),
                    fmi2Status_fmi2OK
                );
                bytes.resize(size, 0);
                assert_eq!(
                    lib().fmi2SerializeFMUstate(inst.c, state, bytes.as_mut_ptr().cast(), size),
                    fmi2Status_fmi2OK
                );
                lib().fmi2FreeFMUstate(inst.c, &mut state);
            }
        } else {
            assert_eq!(inst.do_step(10.3, stop - 10.3), fmi2Status_fmi2OK);
        }
    }
    let restored = Inst::new(false);
    assert_eq!(restored.setup(None), fmi2Status_fmi2OK);
    assert_eq!(restored.enter_init(), fmi2Status_fmi2OK);
    assert_eq!(restored.exit_init(), fmi2Status_fmi2OK);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: the bytes are a serialized state of this FMU, `size` long.
    unsafe {
        assert_eq!(
            lib().fmi2DeSerializeFMUstate(restored.c, bytes.as_ptr().cast(), size, &mut state),
            fmi2Status_fmi2OK
        );
        assert_eq!(lib().fmi2SetFMUstate(restored.c, state), fmi2Status_fmi2OK);
        lib().fmi2FreeFMUstate(restored.c, &mut state);
    }
    assert_eq!(restored.do_step(10.3, 20.0 - 10.3), fmi2Status_fmi2OK);
    let (a, pa) = read(&inst);
    let (b, pb) = read(&restored);
    assert_eq!((bits(&a), pa), (bits(&b), pb));
}

/// An input that changes while the integrator is ahead of the communication time sends it back there: the marks
/// it had found ahead lay on the old inputs' trajectory and are forgotten, or the new trajectory's would count
/// each period twice. The speed changed by 1e-12 relative at every communication point leaves the monitors as
/// they are without the changes, to the integrator's tolerance.
#[test]
fn marks_found_ahead_of_an_input_change_are_forgotten() {
    let steady = {
        let mut sim = run(1.0);
        sim.advance_to(40.0, |_| false).unwrap();
        *sim.shimmy()
    };
    let mut sim = run(1.0);
    let h = 0.05;
    for k in 1..=800 {
        sim.advance_to(k as f64 * h, |_| false).unwrap();
        sim.set_speed(1.0 + 1e-12 * f64::from(k % 2));
    }
    let changed = *sim.shimmy();
    assert_eq!(
        changed.periods, steady.periods,
        "{changed:?} against {steady:?}"
    );
    let (a, b) = (changed.amplitude.unwrap(), steady.amplitude.unwrap());
    assert!((a - b).abs() < 1e-7, "{a} against {b}");
    assert!((changed.period.unwrap() - steady.period.unwrap()).abs() < 1e-7);
}

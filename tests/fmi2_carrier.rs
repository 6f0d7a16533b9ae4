//! The caster on a moving carrier, each property against something independent (docs/coupling.md):
//! - rotation invariance: a yawed carrier towed along its own axis gives the straight-towing run in psi - theta;
//! - a monolithic model of the caster on a laterally flexible strut, from the Lagrangian (`systems::strut_caster`),
//!   integrated with the project's DOP853 and its own event location; the loads equal the tyre force minus the rate of change of the
//!   caster's momentum, by finite differences of that solution;
//! - the packaged FMU coupled to a strut in this file's own master: Jacobi with held values converges to the
//!   monolithic solution at order 1, with the input and output derivatives at order 2;
//! - a carrier that turns on a circle and one that yaws back and forth, with l_C ≠ l and a torsional spring,
//!   against the independent Newton–Euler reference (`independent`), the inputs set through the C ABI with their
//!   derivatives: the states and loads converge to it at order 2;
//! - the output derivatives against differences in time; the rolling speed falling to zero is a Discard.

mod independent;
mod support;

use caster_wheel::dynamics::{Carrier, Dynamics, State, OMEGA, PSI, QL};
use caster_wheel::params::Parameters;
use caster_wheel::tyre::Region;
use caster_wheel::variables::RealVar;
use fmi_sys::fmi2::*;
use nalgebra::SVector;
use support::fmi2::raw::{lib, Inst};
use systems::strut_caster::{Strut, StrutCaster};
use systems::PiecewiseSystem;

const OK: fmi2Status = fmi2Status_fmi2OK;

fn started(start: &[(RealVar, f64)]) -> Inst {
    let inst = Inst::new(false);
    let (vrs, values): (Vec<u32>, Vec<f64>) = start.iter().map(|(v, x)| (v.vr(), *x)).unzip();
    assert_eq!(inst.set_real(&vrs, &values), OK);
    assert_eq!(inst.setup(None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    inst
}

fn real(inst: &Inst, var: RealVar) -> f64 {
    let (status, v) = inst.get_real(&[var.vr()]);
    assert_eq!(status, OK);
    v[0]
}

fn set_input_derivatives(inst: &Inst, vars: &[RealVar], rates: &[f64]) {
    let vrs: Vec<u32> = vars.iter().map(|v| v.vr()).collect();
    let status = inst.set_input_derivatives(&vrs, rates);
    assert_eq!(status, OK, "{:?}", inst.log());
}

fn output_derivative(inst: &Inst, var: RealVar) -> f64 {
    let (status, value) = inst.output_derivative(var.vr());
    assert_eq!(status, OK, "{:?}", inst.log());
    value
}

#[test]
fn a_yawed_carrier_towed_along_its_axis_gives_the_straight_run_in_the_relative_yaw() {
    let (u_speed, steps, h) = (1.0, 3000, 1e-3);
    let run = |beta: f64, k_t: f64| -> Vec<f64> {
        let inst = started(&[
            (RealVar::k_t, k_t),
            (RealVar::theta, beta),
            (RealVar::V, u_speed * beta.cos()),
            (RealVar::V_y, u_speed * beta.sin()),
            (RealVar::psi, beta + 0.01),
        ]);
        (0..steps)
            .map(|k| {
                let t = k as f64 * h;
                assert_eq!(inst.do_step(t, (k + 1) as f64 * h - t), OK);
                real(&inst, RealVar::psi_rel)
            })
            .collect()
    };
    for k_t in [0.0, 2.0] {
        let straight = run(0.0, k_t);
        assert!(
            straight.iter().any(|p| p.abs() > 0.011),
            "the straight run shimmies"
        );
        for beta in [0.3, -1.2, 2.5, std::f64::consts::PI] {
            let yawed = run(beta, k_t);
            let worst = yawed
                .iter()
                .zip(&straight)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            // The same equations in psi - theta; what differs is round-off in cos(psi) against cos(psi - beta) and
            // the error control's scale, relative to |psi| rather than |psi - theta|.
            assert!(worst < 1e-8, "beta = {beta}, k_t = {k_t}: {worst:e}");
        }
    }
}

/// The strut of the coupled examples: m_s y'' + c_s y' + k_s y = F_y.
const STRUT: (f64, f64, f64) = (50.0, 30.0, 20_000.0);
const SPEED: f64 = 1.0;

/// The caster on the laterally flexible strut from the Lagrangian of (y, psi) (`systems::strut_caster`, derived
/// independently of the FMU's Newton–Euler loads).
fn strut_caster() -> StrutCaster {
    let (m_s, c_s, k_s) = STRUT;
    StrutCaster::new(Parameters::default(), Strut { m_s, c_s, k_s }, SPEED)
}

/// The monolithic solution from psi = 0.01 at the times `at` (increasing).
fn monolithic(at: &[f64]) -> Vec<SVector<f64, 5>> {
    let z0 = SVector::<f64, 5>::from([0.0, 0.0, 0.01, 0.0, 0.0]);
    strut_caster().solve(z0, at, 1e-12).unwrap()
}

#[test]
fn the_loads_are_the_tyre_force_minus_the_rate_of_change_of_the_caster_s_momentum() {
    let d = Dynamics::new(Parameters::default());
    let p = d.params;
    let qc = d.tyre.q_crit;
    let dt = 1e-4;
    for t in [0.5, 1.3, 2.7] {
        let z = monolithic(&[t - dt, t, t + dt]);
        // Momentum m v_C, with v_C = v_J − l_C Omega e_n and v_J = (V, y').
        let momentum = |z: &SVector<f64, 5>| {
            let (sin, cos) = z[2].sin_cos();
            [
                p.m * (SPEED + p.l_c * z[3] * sin),
                p.m * (z[1] - p.l_c * z[3] * cos),
            ]
        };
        let (before, after) = (momentum(&z[0]), momentum(&z[2]));
        let rate = [
            (after[0] - before[0]) / (2.0 * dt),
            (after[1] - before[1]) / (2.0 * dt),
        ];
        let x = State::new(z[1][2], z[1][3], z[1][4]);
        let region = Region::of(x[QL], qc);
        let force = d.tyre.forces(region, x[QL]).force;
        let (sin, cos) = x[PSI].sin_cos();
        let carrier = Carrier {
            v: SPEED,
            v_y: z[1][1],
            a_y: strut_caster().rhs(0.0, region, &z[1])[1],
            ..Carrier::default()
        };
        let loads = d.loads(region, &carrier, &x);
        let want = [-force * sin - rate[0], force * cos - rate[1]];
        for (got, want) in [loads.f_x, loads.f_y].iter().zip(want) {
            assert!(
                (got - want).abs() < 1e-5 * (1.0 + want.abs()),
                "t = {t}: {got} vs {want}"
            );
        }
    }
}

/// The strut over one step of `h` under the force `f0 + f1 (t − t0)`, by classical RK4 in 20 substeps (its own
/// integrator: the strut is the master's, not the FMU's).
fn strut_step(y: [f64; 2], f0: f64, f1: f64, h: f64) -> [f64; 2] {
    let (m_s, c_s, k_s) = STRUT;
    let f = |s: f64, y: [f64; 2]| [y[1], (f0 + f1 * s - c_s * y[1] - k_s * y[0]) / m_s];
    let n = 20;
    let dh = h / n as f64;
    let mut y = y;
    for i in 0..n {
        let s = i as f64 * dh;
        let k1 = f(s, y);
        let k2 = f(
            s + dh / 2.0,
            [y[0] + dh / 2.0 * k1[0], y[1] + dh / 2.0 * k1[1]],
        );
        let k3 = f(
            s + dh / 2.0,
            [y[0] + dh / 2.0 * k2[0], y[1] + dh / 2.0 * k2[1]],
        );
        let k4 = f(s + dh, [y[0] + dh * k3[0], y[1] + dh * k3[1]]);
        y = std::array::from_fn(|j| y[j] + dh / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
    }
    y
}

/// ∂F_y/∂a_y of the FMU, by its directional derivative: the caster's inertia that F_y feeds straight through.
fn feedthrough(inst: &Inst) -> f64 {
    let (u, k, seed, mut out) = (RealVar::F_y.vr(), RealVar::a_y.vr(), 1.0, f64::NAN);
    // SAFETY: one element each.
    let status =
        unsafe { lib().fmi2GetDirectionalDerivative(inst.c, &u, 1, &k, 1, &seed, &mut out) };
    assert_eq!(status, OK);
    out
}

/// Jacobi co-simulation of the FMU and the strut to `t_end` at step `h`: the strut gets F_y, the FMU gets V_y
/// and a_y, each held over the step. With `extrapolate`, the FMU also gets the rates of V_y and a_y, and the strut
/// F_y's rate: the jerk a_y' = (F_y' − c_s a_y − k_s y')/m_s depends on F_y', which depends on it through the
/// feedthrough ∂F_y/∂a_y, so the master solves for it with the directional derivative. Returns (y, psi) at
/// `t_end`.
fn cosimulate(h: f64, t_end: f64, extrapolate: bool) -> (f64, f64) {
    let (m_s, c_s, k_s) = STRUT;
    let inst = started(&[(RealVar::V, SPEED), (RealVar::psi, 0.01)]);
    let mut y = [0.0, 0.0];
    let steps = (t_end / h).round() as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        // The FMU's output at t, with the inputs it was last given (extrapolated to t, or held).
        let f_y = real(&inst, RealVar::F_y);
        let a_y = (f_y - c_s * y[1] - k_s * y[0]) / m_s;
        assert_eq!(
            inst.set_real(&[RealVar::V_y.vr(), RealVar::a_y.vr()], &[y[1], a_y]),
            OK
        );
        let (mut force, mut force_rate) = (f_y, 0.0);
        if extrapolate {
            set_input_derivatives(&inst, &[RealVar::V_y, RealVar::a_y], &[a_y, 0.0]);
            let rate_without_jerk = output_derivative(&inst, RealVar::F_y);
            let jerk = (rate_without_jerk - c_s * a_y - k_s * y[1]) / (m_s - feedthrough(&inst));
            set_input_derivatives(&inst, &[RealVar::V_y, RealVar::a_y], &[a_y, jerk]);
            force = real(&inst, RealVar::F_y);
            force_rate = output_derivative(&inst, RealVar::F_y);
        }
        assert_eq!(
            inst.do_step(t, (k + 1) as f64 * h - t),
            OK,
            "{:?}",
            inst.log()
        );
        y = strut_step(y, force, force_rate, h);
    }
    (y[0], real(&inst, RealVar::psi))
}

#[test]
fn the_fmu_on_a_strut_converges_to_the_monolithic_model_at_order_1_and_with_derivatives_at_order_2()
{
    let t_end = 3.0;
    let reference = monolithic(&[t_end])[0];
    let error = |h: f64, extrapolate: bool| {
        let (y, psi) = cosimulate(h, t_end, extrapolate);
        // In units of the shimmy: y against its scale 1e-4 m, psi against 0.1 rad.
        ((y - reference[0]) / 1e-4)
            .abs()
            .max(((psi - reference[2]) / 0.1).abs())
    };
    let steps = [4e-3, 2e-3, 1e-3];
    for (extrapolate, order) in [(false, 1.0), (true, 2.0)] {
        let errors: Vec<f64> = steps.iter().map(|&h| error(h, extrapolate)).collect();
        let orders: Vec<f64> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
        eprintln!(
            "Jacobi{}: errors {errors:?} at h = {steps:?}, orders {orders:.2?}",
            if extrapolate { " with derivatives" } else { "" }
        );
        for o in &orders {
            assert!(
                (o - order).abs() < 0.3,
                "order {o} where {order} is expected: {errors:?}"
            );
        }
    }
}

#[test]
fn output_derivatives_equal_differences_in_time_with_the_inputs_ramping() {
    let inst = started(&[
        (RealVar::k_t, 1.5),
        (RealVar::theta, 0.1),
        (RealVar::a_x, 0.3),
    ]);
    assert_eq!(inst.do_step(0.0, 1.7), OK);
    let rates = [0.2, -0.4, 1.1, 0.5];
    let ramped = [
        RealVar::V_y,
        RealVar::a_y,
        RealVar::theta,
        RealVar::theta_dot,
    ];
    let outputs = [
        RealVar::F_x,
        RealVar::F_y,
        RealVar::T_z,
        RealVar::psi_rel,
        RealVar::F,
        RealVar::Omega,
    ];
    set_input_derivatives(&inst, &ramped, &rates);
    let analytic: Vec<f64> = outputs
        .iter()
        .map(|&v| output_derivative(&inst, v))
        .collect();
    let at = |inst: &Inst| outputs.map(|v| real(inst, v));
    let f0 = at(&inst);
    // Two steps of delta, each with the inputs ramping at the same rates (they hold for one step).
    let delta = 1e-5;
    assert_eq!(inst.do_step(1.7, delta), OK);
    let f1 = at(&inst);
    set_input_derivatives(&inst, &ramped, &rates);
    assert_eq!(inst.do_step(1.7 + delta, delta), OK);
    let f2 = at(&inst);
    for (i, var) in outputs.iter().enumerate() {
        let fd = (-3.0 * f0[i] + 4.0 * f1[i] - f2[i]) / (2.0 * delta);
        assert!(
            (analytic[i] - fd).abs() < 1e-5 * (1.0 + fd.abs()),
            "d{}/dt: {} vs {fd}",
            var.name(),
            analytic[i]
        );
    }
}

#[test]
fn a_wheel_that_would_roll_backwards_ends_the_step_with_a_discard_naming_u() {
    // A carrier heading backwards with the wheel trailing forwards: u = V cos(psi) < 0 from the start.
    let inst = started(&[(RealVar::V, -1.0)]);
    assert_eq!(inst.do_step(0.0, 0.1), fmi2Status_fmi2Discard);
    let log = inst.log();
    assert!(log.iter().any(|m| m.contains("rolling speed u")), "{log:?}");
    // Heading backwards with the wheel turned round trails as it should.
    let turned = started(&[
        (RealVar::V, -1.0),
        (RealVar::psi, std::f64::consts::PI + 0.01),
    ]);
    assert_eq!(turned.do_step(0.0, 1.0), OK);
    assert!((real(&turned, RealVar::psi) - std::f64::consts::PI).abs() < 0.05);
    let _ = OMEGA;
}

/// The caster of the yawing-carrier tests: l_C ≠ l and a torsional spring, so that every term that involves the
/// carrier's yaw, its rate or the centre of gravity shows.
const YAWED: independent::Caster = independent::Caster {
    l_c: 0.045,
    k_t: 2.0,
};

/// A carrier that turns on a circle of radius 2 m at 1 m/s: J = R (sin ωt, 1 − cos ωt), θ = ωt, ω = V/R.
fn turning(t: f64) -> independent::Pin {
    let (v, radius) = (1.0, 2.0);
    let w = v / radius;
    let (sin, cos) = (w * t).sin_cos();
    independent::Pin {
        v: [v * cos, v * sin],
        a: [-v * w * sin, v * w * cos],
        theta: w * t,
        theta_dot: w,
    }
}

/// A carrier towed straight at 1 m/s that yaws back and forth: θ = 0.2 sin 2t.
fn yawing(t: f64) -> independent::Pin {
    independent::Pin {
        v: [1.0, 0.0],
        a: [0.0, 0.0],
        theta: 0.2 * (2.0 * t).sin(),
        theta_dot: 0.4 * (2.0 * t).cos(),
    }
}

/// The FMU's six carrier inputs, in the order of [`pin_inputs`]: V, V_y, a_x, a_y, theta, theta_dot.
const PIN_INPUTS: [RealVar; 6] = caster_wheel::variables::CARRIER_INPUTS;

fn pin_inputs(pin: &independent::Pin) -> [f64; 6] {
    [
        pin.v[0],
        pin.v[1],
        pin.a[0],
        pin.a[1],
        pin.theta,
        pin.theta_dot,
    ]
}

/// The packaged FMU with `caster`, from ψ = θ(0) + 0.05, its inputs set at every communication point of `h` from
/// `motion` with their time derivatives (central differences of the motion, order 1), against the reference
/// integrated with the exact motion. Returns the largest differences over the run in the states (scaled by
/// their nominals) and in the loads F_x, F_y, T_z (scaled by the largest of each).
fn against_reference(motion: independent::Motion, h: f64, t_end: f64) -> (f64, f64) {
    let c = YAWED;
    let x0 = [motion(0.0).theta + 0.05, 0.0, 0.0];
    let mut start = vec![
        (RealVar::l_C, c.l_c),
        (RealVar::k_t, c.k_t),
        (RealVar::psi, x0[0]),
    ];
    start.extend(PIN_INPUTS.into_iter().zip(pin_inputs(&motion(0.0))));
    let inst = started(&start);
    let mut reference = independent::Reference::new(c, x0);
    let mut crossings = Vec::new();
    let (mut states, mut loads) = (0.0f64, [0.0f64; 3]);
    let mut largest = [0.0f64; 3];
    let steps = (t_end / h).round() as usize;
    for k in 0..=steps {
        let t = k as f64 * h;
        let pin = motion(t);
        let x: Vec<f64> = [RealVar::psi, RealVar::Omega, RealVar::qL]
            .iter()
            .map(|&v| real(&inst, v))
            .collect();
        for (i, nominal) in [0.1, 1.0, 0.01].iter().enumerate() {
            states = states.max((x[i] - reference.y[i]).abs() / nominal);
        }
        let want = reference.loads(&pin);
        for (i, var) in [RealVar::F_x, RealVar::F_y, RealVar::T_z]
            .iter()
            .enumerate()
        {
            loads[i] = loads[i].max((real(&inst, *var) - want[i]).abs());
            largest[i] = largest[i].max(want[i].abs());
        }
        if k == steps {
            break;
        }
        let delta = 1e-5;
        let (later, earlier) = (
            pin_inputs(&motion(t + delta)),
            pin_inputs(&motion(t - delta)),
        );
        let rates: Vec<f64> = (0..6)
            .map(|i| (later[i] - earlier[i]) / (2.0 * delta))
            .collect();
        let vrs: Vec<u32> = PIN_INPUTS.iter().map(|v| v.vr()).collect();
        assert_eq!(inst.set_real(&vrs, &pin_inputs(&pin)), OK);
        set_input_derivatives(&inst, &PIN_INPUTS, &rates);
        assert_eq!(
            inst.do_step(t, (k + 1) as f64 * h - t),
            OK,
            "{:?}",
            inst.log()
        );
        reference.across((t, (k + 1) as f64 * h), h / 4.0, motion, &mut crossings);
    }
    assert!(
        crossings.len() >= 4,
        "the caster shimmies: {} crossings",
        crossings.len()
    );
    let loads = (0..3).map(|i| loads[i] / largest[i]).fold(0.0, f64::max);
    (states, loads)
}

#[test]
fn a_carrier_that_turns_and_one_that_yaws_follow_the_newton_euler_reference_at_order_2() {
    for (name, motion) in [
        ("turning", &turning as independent::Motion),
        ("yawing", &yawing as independent::Motion),
    ] {
        let (coarse, fine) = (
            against_reference(motion, 4e-3, 4.0),
            against_reference(motion, 2e-3, 4.0),
        );
        let orders = ((coarse.0 / fine.0).log2(), (coarse.1 / fine.1).log2());
        eprintln!(
            "{name} carrier: states within {:e} / {:e}, loads within {:e} / {:e} (relative) at h = 4 / 2 ms: \
             orders {:.2} and {:.2}",
            coarse.0, fine.0, coarse.1, fine.1, orders.0, orders.1
        );
        // Measured at 2 ms: states 7.3e-7 and 1.9e-6, loads 1.0e-6 and 7.1e-6.
        assert!(fine.0 < 5e-6 && fine.1 < 2e-5, "{name}: {fine:?}");
        assert!(
            (orders.0 - 2.0).abs() < 0.3,
            "{name}: states at order {}",
            orders.0
        );
        assert!(
            (orders.1 - 2.0).abs() < 0.3,
            "{name}: loads at order {}",
            orders.1
        );
    }
}

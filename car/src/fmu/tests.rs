//! The car through its `Model`: Co-Simulation's steps with their located events against a Model Exchange loop
//! of the test's own (classical RK4, each crossing of an event indicator bisected), the output derivatives
//! against differences of the step, a restored state, bad values.

use fmi_runtime::{Causality, CoSimulation, ModelExchange, NoLog, Status};

use super::*;

const H: f64 = 0.01;

/// The sine steer of the manoeuvre, strong enough to slide the front tyre: δ(t) = A sin(πt) for
/// 0 ≤ t ≤ 2 s, sampled at the communication points and linear in between (what a master's input derivative
/// gives the step).
const A: f64 = 0.35;

fn steer(t: f64) -> f64 {
    if t <= 2.0 {
        A * (std::f64::consts::PI * t).sin()
    } else {
        0.0
    }
}

fn experiment(tolerance: f64) -> Experiment {
    Experiment {
        start: 0.0,
        stop: None,
        tolerance,
    }
}

fn value(c: &CarFmu, var: RealVar) -> f64 {
    c.get_real(var.vr(), ModelState::StepComplete).unwrap()
}

fn saved(c: &CarFmu) -> Vec<u8> {
    let mut bytes = Vec::new();
    c.save_state(&mut bytes);
    bytes
}

/// The steered run in Co-Simulation, `steps` steps of [`H`], with the regions each step ends in.
fn co_simulation(steps: usize) -> (CarFmu, Vec<[Region; 2]>) {
    co_simulation_of(CarFmu::new(), steps)
}

/// `c` driven (drive = 1) by a traction of 2500 N, about 1.4 m/s^2 on the car alone.
fn pulled(mut c: CarFmu) -> CarFmu {
    c.set_integer(IntegerVar::drive.vr(), 1);
    c.set_real(RealVar::X_t.vr(), 2500.0);
    c
}

/// [`co_simulation`] from the instance `c` before its initialization.
fn co_simulation_of(mut c: CarFmu, steps: usize) -> (CarFmu, Vec<[Region; 2]>) {
    c.initialize(FmuKind::CoSimulation, &experiment(1e-11))
        .unwrap();
    let mut visited = Vec::new();
    for k in 0..steps {
        let t = k as f64 * H;
        c.set_real(RealVar::delta.vr(), steer(t));
        c.set_input_derivative(RealVar::delta.vr(), (steer(t + H) - steer(t)) / H);
        c.do_step(t + H, &NoLog, |_| false).unwrap();
        visited.push(c.regions);
    }
    (c, visited)
}

/// The same run through Model Exchange, integrated here: RK4 at `dt`, and where an event indicator changes
/// sign within a step, the step is bisected to 1e-13 s, taken to the crossing and the discrete states
/// updated there (the importer's event iteration).
fn model_exchange(mut c: CarFmu, steps: usize, dt: f64) -> CarFmu {
    c.initialize(FmuKind::ModelExchange, &experiment(1e-9))
        .unwrap();
    let state = ModelState::ContinuousTimeMode;
    let derivative = |c: &mut CarFmu, k: f64, t: f64, x: &[f64; 8]| {
        let t_k = k * H;
        let rate = (steer(t_k + H) - steer(t_k)) / H;
        // What a master's input derivative is in Co-Simulation: δ and δ' set together.
        c.inputs[0] = steer(t_k) + rate * (t - t_k);
        c.rates[0] = rate;
        c.set_time(t).unwrap();
        c.set_continuous_states(x).unwrap();
        let mut dx = [0.0; 8];
        c.derivatives(state, &mut dx).unwrap();
        dx
    };
    // A step within communication interval k (its last stage may be at the interval's end).
    let rk4 = |c: &mut CarFmu, k: f64, t: f64, x: [f64; 8], h: f64| {
        let at = |x: &[f64; 8], k: &[f64; 8], s: f64| std::array::from_fn(|i| x[i] + s * k[i]);
        let k1 = derivative(c, k, t, &x);
        let k2 = derivative(c, k, t + h / 2.0, &at(&x, &k1, h / 2.0));
        let k3 = derivative(c, k, t + h / 2.0, &at(&x, &k2, h / 2.0));
        let k4 = derivative(c, k, t + h, &at(&x, &k3, h));
        let x: [f64; 8] =
            std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        c.set_time(t + h).unwrap();
        c.set_continuous_states(&x).unwrap();
        x
    };
    let indicators = |c: &CarFmu| {
        let mut z = [0.0; 6];
        c.event_indicators(state, &mut z).unwrap();
        z.map(|z| z >= 0.0)
    };
    let mut x: [f64; 8] = c.step_state().into();
    // Steps end at each communication point, where δ' jumps (the right-hand side with it).
    for k in 0..steps {
        let k = k as f64;
        let (mut t, end) = (k * H, (k + 1.0) * H);
        while end - t > 1e-13 {
            let h = dt.min(end - t);
            let before = indicators(&c);
            let mut trial = c.clone();
            rk4(&mut trial, k, t, x, h);
            let mut taken = h;
            if indicators(&trial) == before {
                c = trial;
            } else {
                let (mut lo, mut hi) = (0.0, h);
                while hi - lo > 1e-13 {
                    let mid = 0.5 * (lo + hi);
                    let mut probe = c.clone();
                    rk4(&mut probe, k, t, x, mid);
                    if indicators(&probe) == before {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                rk4(&mut c, k, t, x, hi);
                taken = hi;
            }
            assert!(!c.update_discrete_states(&NoLog).unwrap());
            x = c.step_state().into();
            t += taken;
        }
    }
    c
}

#[test]
fn co_simulation_s_located_events_match_a_model_exchange_loop_of_rk4_through_sliding() {
    let steps = 300;
    // At the speed held, and driven by a traction (the steer's tyre drag outweighs it: 19.33 m/s at 3 s).
    for start in [CarFmu::new(), pulled(CarFmu::new())] {
        let (cs, visited) = co_simulation_of(start.clone(), steps);
        // The steer slides the front tyre both ways and crosses q = 0 on both axles: every surface is met.
        for code in [-2, -1, 1, 2] {
            assert!(
                visited.iter().any(|r| r[0].code() == code),
                "front regime {code} never reached"
            );
        }
        assert!(cs.events >= 6, "{} events", cs.events);
        let me = model_exchange(start, steps, 1e-4);
        assert_eq!(me.regions, cs.regions);
        let (me_y, cs_y) = (me.step_state(), cs.step_state());
        for (k, var) in ALL_STATES.iter().enumerate() {
            // They agree to 3e-11 (RK4 at 2e-4, 1e-4 and 5e-5 s alike: the step's tolerance of 1e-11 is the
            // limit); the bisected crossings keep RK4's order.
            let scale = NOMINALS[k].max(cs_y[k].abs());
            assert!(
                (me_y[k] - cs_y[k]).abs() < 1e-9 * scale,
                "{}: Co-Simulation {} vs Model Exchange {}",
                var.name(),
                cs_y[k],
                me_y[k]
            );
        }
        if cs.driven {
            assert!((cs.car.params.u - 20.0).abs() > 0.5, "{}", cs.car.params.u);
        } else {
            assert_eq!(cs.car.params.u, 20.0);
        }
    }
}

/// A car steered and loaded at the hitch, with input rates for the next step.
fn moving() -> CarFmu {
    let (mut c, _) = co_simulation(50);
    c.inputs[..4].copy_from_slice(&[0.03, -150.0, 2_000.0, -300.0]);
    c.rates[..4].copy_from_slice(&[0.05, 40.0, -900.0, 120.0]);
    c
}

/// [`moving`] with hitch_loads = 1 and a trailer's linear model of its loads (2000 kg, kappa = 0.84, at 0.2 rad
/// of articulation from the car's heading), the acceleration they were computed at along a rate.
fn following() -> CarFmu {
    let mut c = moving();
    c.set_integer(IntegerVar::hitch_loads.vr(), 1);
    let psi = c.x[2] + 0.2;
    let (s, k) = psi.sin_cos();
    let (m, kappa) = (2000.0, 0.84);
    c.inputs[4..10].copy_from_slice(&[
        0.3,
        -0.8,
        -m * (1.0 - kappa * s * s),
        -m * kappa * s * k,
        -m * kappa * s * k,
        -m * (1.0 - kappa * k * k),
    ]);
    c.rates[4] = 2.0;
    c.rates[5] = -1.5;
    c
}

#[test]
fn with_hitch_loads_the_step_follows_the_loads_and_without_it_their_model_changes_nothing() {
    // Off (the default): the loads' linear model is read and ignored, bit for bit.
    let plain = moving();
    let mut ignored = plain.clone();
    ignored.inputs[4..10].copy_from_slice(&[0.3, -0.8, -1500.0, -100.0, -100.0, -400.0]);
    let (mut a, mut b) = (plain.clone(), ignored.clone());
    a.do_step(a.time + H, &NoLog, |_| false).unwrap();
    b.do_step(b.time + H, &NoLog, |_| false).unwrap();
    assert_eq!(a.x, b.x);
    assert_eq!(value(&a, RealVar::a_y), value(&b, RealVar::a_y));
    // On: the hitch's acceleration is the one whose loads, F + dF_da (a - loads_a), give it.
    let c = following();
    let a = [value(&c, RealVar::a_x), value(&c, RealVar::a_y)];
    let mut given = c.clone();
    given.set_integer(IntegerVar::hitch_loads.vr(), 0);
    let (at, m) = (
        [c.inputs[4], c.inputs[5]],
        [[c.inputs[6], c.inputs[7]], [c.inputs[8], c.inputs[9]]],
    );
    given.inputs[1] += m[0][0] * (a[0] - at[0]) + m[0][1] * (a[1] - at[1]);
    given.inputs[2] += m[1][0] * (a[0] - at[0]) + m[1][1] * (a[1] - at[1]);
    for var in [
        RealVar::a_x,
        RealVar::a_y,
        RealVar::der_v,
        RealVar::der_r,
        RealVar::F_t,
    ] {
        let (got, want) = (value(&c, var), value(&given, var));
        assert!(
            (got - want).abs() < 1e-9 * want.abs().max(1.0),
            "{}: {got} vs {want}",
            var.name()
        );
    }
    assert!((value(&c, RealVar::a_y) - value(&moving(), RealVar::a_y)).abs() > 0.1);
    assert_eq!(
        c.get_integer(IntegerVar::hitch_loads.vr(), ModelState::StepComplete)
            .unwrap(),
        1
    );
}

#[test]
fn hitch_loads_refuses_what_is_not_a_mode_or_not_an_effective_mass() {
    let c = following();
    let err = c
        .check_integer(IntegerVar::hitch_loads.vr(), 2, ModelState::Instantiated)
        .unwrap_err();
    assert!(
        err.message.contains("hitch_loads = 2 refused"),
        "{}",
        err.message
    );
    // A "mass" that pushes the car: the step is refused by the values and changes nothing.
    let mut pushing = c.clone();
    pushing.set_real(RealVar::dFx_da_x.vr(), 800.0);
    let before = saved(&pushing);
    let err = pushing.do_step(c.time + H, &NoLog, |_| false).unwrap_err();
    assert_eq!(err.status, Status::Error);
    assert!(err.message.contains("dFx_da_x = 800"), "{}", err.message);
    assert_eq!(saved(&pushing), before);
}

#[test]
fn output_derivatives_are_differences_of_the_step_in_time() {
    for c in [
        moving(),
        driven(moving()),
        driven(following()),
        axle_loaded(),
    ] {
        output_derivatives_are_differences(&c);
    }
}

/// `c` driven (drive = 1) by a traction along a rate.
fn driven(mut c: CarFmu) -> CarFmu {
    c.driven = true;
    c.inputs[TRACTION] = 2500.0;
    c.rates[TRACTION] = 300.0;
    c
}

fn output_derivatives_are_differences(c: &CarFmu) {
    let dt = 1e-5;
    // Steps of dt and 2 dt along the same rates: the second-order one-sided difference (−3 y0 + 4 y1 − y2)/(2 dt).
    // Each one step, so that the axle loads are those of the communication point in both, as over one step.
    let mut one = c.clone();
    one.do_step(c.time + dt, &NoLog, |_| false).unwrap();
    let mut two = c.clone();
    two.do_step(c.time + 2.0 * dt, &NoLog, |_| false).unwrap();
    // The values at the start of the step ahead: with axle_loads = 1 its tyres at this point's loads (the outputs
    // at the communication point are still those the step before ended with).
    let mut start = c.clone();
    start.follow_axle_loads().unwrap();
    let outputs = RealVar::ALL
        .into_iter()
        .filter(|o| o.causality() == Causality::Output);
    for o in outputs {
        let rate = c.output_derivative(o.vr()).unwrap();
        let fd = (-3.0 * value(&start, o) + 4.0 * value(&one, o) - value(&two, o)) / (2.0 * dt);
        assert!(
            (fd - rate).abs() < 1e-5 * (1.0 + rate.abs()),
            "d{}/dt: {rate} vs {fd}",
            o.name()
        );
    }
    assert!(c.output_derivative(RealVar::u.vr()).is_err());
}

#[test]
fn directional_derivatives_are_the_change_of_the_outputs_with_a_load_and_the_steer() {
    for c in [
        moving(),
        following(),
        driven(moving()),
        driven(following()),
        axle_loaded(),
    ] {
        directional_derivatives_are_differences(&c);
    }
}

fn directional_derivatives_are_differences(c: &CarFmu) {
    let unknowns: Vec<RealVar> = RealVar::ALL
        .into_iter()
        .filter(|o| {
            o.causality() == Causality::Output
                || index_of(&DERIVATIVES, *o).is_some()
                || *o == RealVar::der_speed
        })
        .collect();
    let vrs: Vec<u32> = unknowns.iter().map(|o| o.vr()).collect();
    for (known, push) in [
        (RealVar::F_y, 1.0),
        (RealVar::delta, 1e-6),
        (RealVar::r, 1e-7),
        (RealVar::loads_a_y, 1e-4),
        (RealVar::dFy_da_y, 1e-2),
        (RealVar::dFx_da_y, 1e-2),
        (RealVar::X_t, 1.0),
        (RealVar::speed, 1e-5),
        (RealVar::F_hz, 1.0),
    ] {
        let mut out = vec![0.0; vrs.len()];
        c.directional_derivative(
            ModelState::StepComplete,
            &vrs,
            &[known.vr()],
            &[1.0],
            &mut out,
        )
        .unwrap();
        let nudged = |by: f64| {
            let mut c = c.clone();
            if known == RealVar::speed {
                c.car = c.car.at_speed(c.car.params.u + by);
            } else {
                c.set_real(known.vr(), value(&c, known) + by);
            }
            c
        };
        let (up, down) = (nudged(push), nudged(-push));
        for (o, d) in unknowns.iter().zip(out) {
            let fd = (value(&up, *o) - value(&down, *o)) / (2.0 * push);
            assert!(
                (d - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                "d{}/d{}: {d} vs {fd}",
                o.name(),
                known.name()
            );
        }
    }
    let mut out = [0.0];
    let refused = c.directional_derivative(
        ModelState::StepComplete,
        &[RealVar::V.vr()],
        &[RealVar::m.vr()],
        &[1.0],
        &mut out,
    );
    assert!(refused.unwrap_err().message.contains("parameters"));
}

#[test]
fn initializing_the_partials_in_the_parameters_are_the_outputs_differences_through_set_real() {
    // FMI 2.0 §2.1.9: in Initialization Mode the knowns are also the initial="exact" variables (OMSimulator asks
    // for them where the initial unknowns' dependencies list them). A car pulled, braked and loaded at the hitch
    // before initialization, against differences of what fmi2GetReal gives there after fmi2SetReal.
    let mut c = loaded(CarFmu::new());
    c.set_real(RealVar::delta.vr(), 0.02);
    c.set_real(RealVar::F_y.vr(), -400.0);
    let unknowns = [
        RealVar::a_x,
        RealVar::a_y,
        RealVar::F_zf,
        RealVar::F_zr,
        RealVar::der_r,
    ];
    let vrs: Vec<u32> = unknowns.iter().map(|o| o.vr()).collect();
    let init = ModelState::InitializationMode;
    for known in [
        RealVar::m,
        RealVar::l_f,
        RealVar::h_G,
        RealVar::g,
        RealVar::I_z,
    ] {
        let mut out = vec![0.0; vrs.len()];
        c.directional_derivative(init, &vrs, &[known.vr()], &[1.0], &mut out)
            .unwrap();
        let base = value(&c, known);
        let h = 1e-4 * base.abs();
        let at = |v: f64| {
            let mut moved = c.clone();
            moved.set_real(known.vr(), v);
            unknowns.map(|o| moved.get_real(o.vr(), init).unwrap())
        };
        let (up, down) = (at(base + h), at(base - h));
        let mut moves = false;
        for (k, (o, d)) in unknowns.iter().zip(out).enumerate() {
            let fd = (up[k] - down[k]) / (2.0 * h);
            moves |= fd.abs() > 1e-6;
            assert!(
                (d - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                "d{}/d{}: {d} vs {fd}",
                o.name(),
                known.name()
            );
        }
        assert!(moves, "{} moves an output", known.name());
    }
    // Once initialized they are refused, as the standard has it.
    let mut out = [0.0];
    let refused = c.directional_derivative(
        ModelState::StepComplete,
        &[RealVar::a_x.vr()],
        &[RealVar::m.vr()],
        &[1.0],
        &mut out,
    );
    assert!(refused
        .unwrap_err()
        .message
        .contains("in Initialization Mode also the parameters"));
}

#[test]
fn a_state_restores_bit_for_bit_and_goes_on_the_same_and_forged_bytes_are_refused() {
    let c = moving();
    let bytes = saved(&c);
    let restored =
        CarFmu::load_state(&bytes, FmuKind::CoSimulation, ModelState::StepComplete).unwrap();
    assert_eq!(saved(&restored), bytes);
    let (mut a, mut b) = (c.clone(), restored);
    a.do_step(c.time + 0.5, &NoLog, |_| false).unwrap();
    b.do_step(c.time + 0.5, &NoLog, |_| false).unwrap();
    assert_eq!(saved(&a), saved(&b));
    assert!(CarFmu::load_state(
        &bytes[..100],
        FmuKind::CoSimulation,
        ModelState::StepComplete
    )
    .is_err());
    // The mass is the first number saved: a negative one breaks its rule as fmi2SetReal's would.
    let mut forged = bytes.clone();
    forged[..8].copy_from_slice(&(-1.0f64).to_le_bytes());
    let err =
        CarFmu::load_state(&forged, FmuKind::CoSimulation, ModelState::StepComplete).unwrap_err();
    assert!(err.contains("m = -1"), "{err}");
}

#[test]
fn bad_values_are_refused_with_their_name_and_a_step_out_of_the_domain_changes_nothing() {
    let c = moving();
    let err = c
        .check_real(RealVar::m.vr(), -1.0, ModelState::StepComplete)
        .unwrap_err();
    assert!(err.message.contains("m = -1 refused"), "{}", err.message);
    assert!(c
        .check_real(RealVar::sigma_r.vr(), 0.0, ModelState::StepComplete)
        .is_err());
    // A car at rest has no rolling tyres: u below the description's min is refused, the min itself taken.
    let min = car_physics::MIN_SPEED;
    for u in [0.0, 0.5 * min, -20.0] {
        let err = c
            .check_real(RealVar::u.vr(), u, ModelState::Instantiated)
            .unwrap_err();
        assert!(
            err.message.contains("u = ") && err.message.contains("roll forwards"),
            "{}",
            err.message
        );
    }
    assert!(c
        .check_real(RealVar::u.vr(), min, ModelState::Instantiated)
        .is_ok());
    // Steered at 3 rad the front wheel rolls backwards.
    let mut steered = c.clone();
    steered.set_real(RealVar::delta.vr(), 3.0);
    let before = saved(&steered);
    let err = steered.do_step(c.time + H, &NoLog, |_| false).unwrap_err();
    assert_eq!(err.status, Status::Discard);
    assert!(err.message.contains("front wheel"), "{}", err.message);
    assert_eq!(saved(&steered), before);
}

#[test]
fn a_stiff_car_exhausts_the_step_budget_and_is_discarded() {
    // A relaxation length of a micrometre makes the tyres' modes −u/σ = −2e7/s: DOP853 is explicit.
    let mut c = CarFmu::new();
    c.set_real(RealVar::sigma_f.vr(), 1e-6);
    c.initialize(FmuKind::CoSimulation, &experiment(1e-9))
        .unwrap();
    c.set_real(RealVar::delta.vr(), 0.01);
    let err = c.do_step(0.01, &NoLog, |_| false).unwrap_err();
    assert!(err.message.contains("stalled"), "{}", err.message);
    assert_eq!(c.time, 0.0);
}

#[test]
fn the_physics_default_car_is_the_description_s_start_values() {
    // What the monolithic car–trailer model takes as the default car is the FMU's.
    assert_eq!(CarParameters::default(), CarFmu::new().car.params);
}

/// [`loaded`] after the steered run's first 50 steps, its loads' and steer's rates set.
fn axle_loaded() -> CarFmu {
    let (mut c, _) = co_simulation_of(loaded(CarFmu::new()), 50);
    c.rates[..4].copy_from_slice(&[0.05, 40.0, -900.0, 120.0]);
    c.rates[NOSE] = 200.0;
    c
}

/// `c` braking at 4000 N, pushed by a trailer's 800 N along X and a nose load of 1300 N on the hitch, its tyres
/// at the axle loads.
fn loaded(mut c: CarFmu) -> CarFmu {
    c.set_integer(IntegerVar::axle_loads.vr(), 1);
    c.set_real(RealVar::F_x.vr(), 800.0);
    c.set_integer(IntegerVar::drive.vr(), 1);
    c.set_real(RealVar::X_t.vr(), -4000.0);
    c.set_real(RealVar::F_hz.vr(), 1300.0);
    c
}

#[test]
fn with_axle_loads_each_tyre_is_at_its_axle_s_load_taken_at_each_communication_point() {
    let mut a = loaded(CarFmu::new());
    a.initialize(FmuKind::CoSimulation, &experiment(1e-11))
        .unwrap();
    // The same car with its tyres set by the test from the load law at the loads a reports, step by step.
    let mut b = a.clone();
    let p = b.given;
    let law = |k: usize| tyre::LoadLaw {
        nominal_load: [8900.0, 9400.0][k],
        peak_load_ratio: 1.7,
    };
    let mut fronts = Vec::new();
    for k in 0..150 {
        let t = k as f64 * H;
        for c in [&mut a, &mut b] {
            c.set_real(RealVar::delta.vr(), steer(t));
            c.set_input_derivative(RealVar::delta.vr(), (steer(t + H) - steer(t)) / H);
        }
        // The loads the step ahead takes: those at the communication point with its inputs.
        let [front, rear] = [RealVar::F_zf, RealVar::F_zr].map(|var| value(&a, var));
        fronts.push(front);
        // The loads against the moments about the rear axle's contact.
        let (x, g, big_l) = (a.x, 9.80665, p.l_f + p.l_r);
        let accel = value(&a, RealVar::der_speed) - x[3] * x[4];
        let f_h = x[2].cos() * a.inputs[1] + x[2].sin() * a.inputs[2];
        let want =
            (p.m * g * p.l_r - 1300.0 * (p.l_h - p.l_r) - p.m * accel * 0.55 + f_h * 0.45) / big_l;
        assert!(
            (front - want).abs() < 1e-9 * want,
            "step {k}: {front} against {want}"
        );
        assert!((front + rear - p.m * g - 1300.0).abs() < 1e-9 * rear);
        b.car = Car::new(CarParameters {
            front: law(0).brush_at(&p.front, front),
            rear: law(1).brush_at(&p.rear, rear),
            ..p
        })
        .at_speed(b.car.params.u);
        b.regions = b.car.regions(&b.x);
        b.axle_loads.on = false;
        for c in [&mut a, &mut b] {
            c.do_step(t + H, &NoLog, |_| false).unwrap();
        }
        b.axle_loads.on = true;
        assert_eq!(a.x, b.x, "step {k}");
        assert_eq!(a.car.params.u, b.car.params.u);
    }
    // Braking loads the front; the steer moves the load with the yaw.
    let (lo, hi) = fronts
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), &f| (l.min(f), h.max(f)));
    assert!(lo > 8900.0 && hi - lo > 10.0, "{lo} .. {hi}");
}

#[test]
fn axle_loads_are_refused_in_model_exchange_and_where_a_wheel_would_lift() {
    let mut me = loaded(CarFmu::new());
    let err = me
        .initialize(FmuKind::ModelExchange, &experiment(1e-9))
        .unwrap_err();
    assert!(
        err.message
            .contains("axle_loads = 1 refused in Model Exchange"),
        "{}",
        err.message
    );
    let mut lifting = loaded(CarFmu::new());
    lifting
        .initialize(FmuKind::CoSimulation, &experiment(1e-9))
        .unwrap();
    lifting.set_real(RealVar::F_hz.vr(), -20_000.0);
    let before = saved(&lifting);
    let err = lifting.do_step(H, &NoLog, |_| false).unwrap_err();
    assert_eq!(err.status, Status::Discard);
    assert!(
        err.message.contains("the rear axle's load"),
        "{}",
        err.message
    );
    assert_eq!(saved(&lifting), before);
    let c = CarFmu::new();
    assert!(c
        .check_integer(IntegerVar::axle_loads.vr(), 2, ModelState::Instantiated)
        .is_err());
    assert!(c
        .check_real(RealVar::h_G.vr(), -1.0, ModelState::Instantiated)
        .is_err());
    assert_eq!(value(&c, RealVar::F_zf), 0.0);
}

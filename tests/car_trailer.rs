//! The bundled car towing its trailer (`target/systems/car_trailer/`: Car.fmu and CasterWheel.fmu with a
//! trailer's parameters) in the project's own master, against the monolithic model (`systems::car_trailer`,
//! whose Newton–Euler form Lagrange's equations check): each scheme converges at its order for the car's yaw
//! and the trailer's, straight, in the single sine steer and in the smooth steer.

mod support;

use support::car_trailer::{orders, Run, SCHEMES};
use systems::car_trailer::Steer;

#[test]
fn the_car_and_trailer_converge_to_the_monolithic_model_at_each_scheme_s_order() {
    let runs = [
        Run::BUNDLED,
        Run {
            steer: Steer::SingleSine {
                amplitude: 0.02,
                duration: 2.0,
            },
            ..Run::BUNDLED
        },
        Run {
            steer: Steer::Smootherstep {
                to: 0.03,
                start: 0.5,
                end: 1.5,
            },
            psi_0: 0.0,
            ..Run::BUNDLED
        },
    ];
    for run in runs {
        for (name, options, order) in SCHEMES {
            let (errors, orders) = orders(run, options, 3.0);
            eprintln!(
                "{:?}, {name}: errors (phi, psi) {errors:.3?}, orders {orders:.3?}",
                run.steer
            );
            for k in 0..2 {
                assert!(
                    (orders[1][k] - order).abs() < 0.25,
                    "{name}: {orders:?} vs {order}"
                );
            }
            // Measured at 1 ms: held 3.6e-4 rad (the smooth steer's trailer), extrapolated 3.9e-7 at most.
            let bound = if order == 1.0 { 1e-3 } else { 2e-6 };
            assert!(errors[2][0].max(errors[2][1]) < bound, "{name}: {errors:?}");
        }
    }
}

/// With the car's speed a state (drive = 1) and a constant traction or braking force X_t, the co-simulation
/// converges to the monolithic model driven by the same force (`systems::car_trailer::drive::Driven`, itself
/// checked by Lagrange's equations without the speed's constraint) at each scheme's order: braking through the
/// single sine steer, and pulling the trailer straight from its start angle. The car follows the trailer's
/// loads (hitch_loads = 1): held over a step, the longitudinal loop's gain m_trailer / m is 1.16 and the
/// delayed schemes diverge. The extrapolated schemes reach their order only with the master's loop matrix taken
/// at the inputs its Newton step starts from: at the old ones, where the effective mass the car reads is still
/// 0, the first exchange leaves the trailer's a_x 0.86 m/s² off the car's, an error of order 1.
#[test]
fn with_the_speed_driven_the_car_and_trailer_converge_to_the_driven_model_at_each_scheme_s_order() {
    let runs = [
        Run {
            steer: Steer::SingleSine {
                amplitude: 0.02,
                duration: 2.0,
            },
            traction: Some(-6000.0),
            ..Run::BUNDLED
        },
        Run {
            traction: Some(3000.0),
            ..Run::BUNDLED
        },
    ];
    for run in runs {
        let reference = support::car_trailer::monolithic(run, &[0.0, 3.0]);
        // The speed changes by u' t = X_t t / (m + m_trailer) on a straight line: by 2.4 and 4.8 m/s here.
        let travelled = reference[1][0] - reference[0][0];
        assert!(
            (travelled - 3.0 * run.u).abs() > 3.0,
            "{run:?}: {travelled} m"
        );
        for (name, options, order) in SCHEMES {
            let (errors, orders) = orders(run, options, 3.0);
            eprintln!(
                "{:?} {:?}, {name}: errors (phi, psi) {errors:?}, orders {orders:.3?}",
                run.steer, run.traction
            );
            for k in 0..2 {
                assert!(
                    (orders[1][k] - order).abs() < 0.25,
                    "{name}: {orders:?} vs {order}"
                );
            }
            // Measured at 1 ms: held 1.1e-3 rad (the trailer braking through the steer), extrapolated 2.5e-7.
            let bound = if order == 1.0 { 2e-3 } else { 5e-7 };
            assert!(errors[2][0].max(errors[2][1]) < bound, "{name}: {errors:?}");
        }
    }
}

/// Through the snaking speed with the speed changing (`support::car_trailer::through_the_snaking_speed`: 0.95 to
/// 1.22 u_crit, and 1.05 to 0.9 u_crit): the co-simulation converges to the driven monolithic model at each
/// scheme's order.
#[test]
fn through_the_snaking_speed_the_car_and_trailer_converge_to_the_driven_model_at_each_scheme_s_order(
) {
    let (runs, u_c) = support::car_trailer::through_the_snaking_speed();
    let t_end = support::car_trailer::THROUGH_THE_SNAKING_SPEED;
    for (run, accel) in runs {
        // The straight line's speed at the end (the swing takes a few parts in 1e6 of the traction): past u_crit.
        let to = run.u + accel * t_end;
        assert!(
            (run.u - u_c) * (to - u_c) < 0.0,
            "{} to {to} m/s, u_crit {u_c}",
            run.u
        );
        for (name, options, order) in SCHEMES {
            let (errors, orders) = orders(run, options, t_end);
            eprintln!(
                "{} m/s at {accel} m/s^2, {name}: errors (phi, psi) {errors:?}, orders {orders:.3?}",
                run.u
            );
            for k in 0..2 {
                assert!(
                    (orders[1][k] - order).abs() < 0.25,
                    "{name}: {orders:?} vs {order}"
                );
            }
        }
    }
}

/// With the axle loads following the motion (the trailer's own loads, its nose load on the car's hitch through
/// `F_hz`, the car's axle loads), braking at 6000 N through the single sine steer, the co-simulation converges to
/// the monolithic model with its loads following (`Driven` with a `Transfer`) at order 1 in every scheme: each FMU
/// takes its loads at a communication point and holds them over the step (inside it the loads, the tyres and the
/// accelerations are an algebraic loop). The bundled tyres are given at the static loads the monolithic model's
/// are, and the loads move the run by far more than the co-simulation's error.
#[test]
fn with_the_loads_following_the_car_and_trailer_converge_to_the_monolithic_model_at_order_1() {
    let rest = systems::car_trailer::loads::static_loads(
        &systems::car_trailer::CarParameters::default(),
        &systems::car_trailer::trailer_parameters(),
    );
    for (simulator, variable, load) in [
        ("car", "F_z0_f", rest.front),
        ("car", "F_z0_r", rest.rear),
        ("trailer", "F_z0", rest.trailer),
        ("trailer", "F_z", rest.trailer),
    ] {
        let given = support::car_trailer::bundled_value(simulator, variable);
        assert!(
            (given / load - 1.0).abs() < 1e-15,
            "{simulator}.{variable} = {given}, the static load {load}"
        );
    }
    let braking = Run {
        steer: Steer::SingleSine {
            amplitude: 0.02,
            duration: 2.0,
        },
        traction: Some(-6000.0),
        ..Run::BUNDLED
    };
    let run = Run {
        loads: true,
        ..braking
    };
    let (held, following) = (
        support::car_trailer::monolithic(braking, &[3.0])[0],
        support::car_trailer::monolithic(run, &[3.0])[0],
    );
    let moved = (held[2] - following[2])
        .abs()
        .max((held[4] - following[4]).abs());
    for (name, options, _) in SCHEMES {
        let (errors, orders) = orders(run, options, 3.0);
        eprintln!("loads following, {name}: errors (phi, psi) {errors:?}, orders {orders:.3?}, the loads move phi, psi by {moved:.3e}");
        for k in 0..2 {
            assert!((orders[1][k] - 1.0).abs() < 0.25, "{name}: {orders:?}");
        }
        assert!(
            errors[2][0].max(errors[2][1]) < 0.05 * moved,
            "{name}: {errors:?} against {moved}"
        );
    }
}

/// Behind the car the trailer's carrier yaws with the snaking: the CasterWheel's shimmy monitors follow the
/// articulation psi - theta (psi_rel), not the trailer's heading. At 1.1 u_crit from 0.3 rad, after 60 s on the
/// large snaking, the monitors' amplitude is the largest |psi_rel| of the 1 ms samples between the last two upward
/// crossings of the trailer tyre's q_L = 0, and the latest maximum is the samples' largest psi_rel near it. The
/// trailer's own heading is far from it: on the asymmetric snaking the whole combination turns (measured: max
/// |psi| 3.48 rad over that period, against 0.377 rad of articulation).
#[test]
fn the_trailer_s_shimmy_monitors_follow_the_articulation_on_the_snaking_car() {
    use fmi_master::{Algorithm, Master, Options};
    use systems::car_trailer::{trailer_parameters, CarParameters, CarTrailer};
    let u_crit =
        CarTrailer::critical_speeds(CarParameters::default(), trailer_parameters(), 1.0, 60.0)[0].0;
    let run = Run {
        u: 1.1 * u_crit,
        psi_0: 0.3,
        ..Run::BUNDLED
    };
    let options = Options {
        algorithm: Algorithm::Jacobi,
        extrapolate: true,
        solve_loops: true,
    };
    let mut master = Master::new(&support::car_trailer::system(run), options).unwrap();
    let probe = |name: &str| master.probe("trailer", name).unwrap();
    let (psi, psi_rel, ql) = (probe("psi"), probe("psi_rel"), probe("qL"));
    let monitors = ["shimmy_amplitude", "psi_max", "t_psi_max"].map(probe);
    let h = 1e-3;
    let mut samples = Vec::new();
    for k in 1..=60_000 {
        master.advance_to(k as f64 * h).unwrap();
        let read = |p| master.value(p).unwrap();
        samples.push((k as f64 * h, read(psi_rel), read(ql), read(psi)));
    }
    let [amplitude, psi_max, t_max] = monitors.map(|p| master.value(p).unwrap());
    let ups: Vec<usize> = (1..samples.len())
        .filter(|&i| samples[i - 1].2 < 0.0 && samples[i].2 >= 0.0)
        .collect();
    let last = &samples[ups[ups.len() - 2]..ups[ups.len() - 1]];
    let largest = last.iter().map(|s| s.1.abs()).fold(0.0, f64::max);
    let heading = last.iter().map(|s| s.3.abs()).fold(0.0, f64::max);
    eprintln!(
        "1.1 u_crit: shimmy_amplitude {amplitude}, max |psi_rel| {largest}, max |psi| {heading} over the last period"
    );
    assert!(largest > 0.3, "on the large snaking: {largest}");
    // The 1 ms samples miss the peak by at most (2 pi / 2.5 s)^2 0.4 rad (0.5 ms)^2 / 2 = 3e-7 rad.
    assert!(
        (amplitude - largest).abs() < 1e-5,
        "{amplitude} against {largest}"
    );
    assert!(
        (heading - largest).abs() > 0.1,
        "{heading} against {largest}"
    );
    let near = samples
        .iter()
        .filter(|s| (s.0 - t_max).abs() < 2e-3)
        .map(|s| s.1)
        .fold(f64::MIN, f64::max);
    assert!((psi_max - near).abs() < 1e-5, "{psi_max} against {near}");
}

/// The bistable case of docs/car-trailer.md (0.95 u_crit from 0.2 rad, where the large snaking is stable) with
/// the loop through the hitch delayed, as libcosim runs it. With the car's hitch_loads = 0 the delayed loop's gain
/// passes 1 once the articulation passes 0.182 rad and the run is discarded before 14 s (measured 13.347 s); with
/// hitch_loads = 1 the car follows the trailer's loads in its own acceleration, the loop is solved inside its step,
/// and the run goes on, converging to the monolithic model at order 1 (measured at 10 s: 1.5e-2, 7.6e-3,
/// 3.8e-3 rad at 4, 2, 1 ms).
#[test]
fn with_hitch_loads_the_delayed_loop_runs_the_large_snaking() {
    use fmi_master::{Error, Master};
    use support::car_trailer::monolithic;
    use systems::car_trailer::{trailer_parameters, CarParameters, CarTrailer};
    let u_crit =
        CarTrailer::critical_speeds(CarParameters::default(), trailer_parameters(), 1.0, 60.0)[0].0;
    let run = Run {
        u: 0.95 * u_crit,
        psi_0: 0.2,
        ..Run::BUNDLED
    };
    let (_, held_delayed, _) = SCHEMES[0];
    let master = |hitch_loads: f64| {
        let mut system = support::car_trailer::system(run);
        system
            .set_initial("car", "hitch_loads", hitch_loads)
            .unwrap();
        Master::new(&system, held_delayed).unwrap()
    };
    // Off: discarded once the articulation has grown past the gain's limit.
    let mut off = master(0.0);
    let failed = (1..=14_000).find_map(|k| off.advance_to(k as f64 * 1e-3).err().map(|e| (k, e)));
    let (k, error) = failed.expect("the delayed loop diverges with hitch_loads = 0");
    assert!((13_000..14_000).contains(&k), "discarded at step {k}");
    assert!(matches!(error, Error::Discard { .. }), "{error:?}");
    // On: past it, and at order 1 against the monolithic model.
    let want = monolithic(run, &[10.0])[0];
    let mut errors = Vec::new();
    for h in support::car_trailer::ORDER_STEPS {
        let mut on = master(1.0);
        let steps = (10.0 / h).round() as usize;
        for k in 1..=steps {
            on.advance_to(k as f64 * h).unwrap();
        }
        let got = ["phi", "psi"].map(|v| {
            let p = on
                .probe(if v == "phi" { "car" } else { "trailer" }, v)
                .unwrap();
            on.value(p).unwrap()
        });
        errors.push((got[0] - want[2]).abs().max((got[1] - want[4]).abs()));
    }
    eprintln!("hitch_loads = 1, held, delayed: errors at 10 s {errors:?}");
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!((order - 1.0).abs() < 0.1, "{errors:?}");
    }
    assert!(errors[2] < 5e-3, "{errors:?}");
}

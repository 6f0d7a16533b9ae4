//! The bundled trolley with two casters (`target/systems/trolley_casters/`: the Trolley FMU and one
//! CasterWheel.fmu instantiated twice) in the project's own master, against the monolithic model
//! (`systems::trolley_casters`, Lagrange's equations): each scheme converges at its order, straight and in a turn.

mod support;

use caster_wheel::params::Parameters;
use fmi_master::{Algorithm, Master, Options};
use support::trolley::{orders, system, trajectory, SCHEMES, STRAIGHT, TURN};
use systems::trolley_casters::delayed_loop::{DelayedLoop, Exchange};
use systems::trolley_casters::{Body, ModeKind, Rig, TrolleyCasters, Tug};

#[test]
fn the_trolley_system_converges_to_the_monolithic_model_at_each_scheme_s_order() {
    // Measured at 1 ms: held 1.1e-5 (straight) and 6.0e-5 rad (turning), extrapolated 4.5e-8 and 1.6e-8.
    for ((name, options), (order, bound)) in
        SCHEMES
            .into_iter()
            .zip([(1.0, 1e-4), (2.0, 1e-6), (1.0, 1e-4), (2.0, 1e-6)])
    {
        for path in [STRAIGHT, TURN] {
            let (errors, orders) = orders(options, path);
            let which = if path.curvature != 0.0 {
                "turning"
            } else {
                "straight"
            };
            eprintln!("{name}, {which}: errors {errors:?}, orders {orders:.3?}");
            assert!(errors[2] < bound, "{name}: {errors:?}");
            // The order between 2 and 1 ms (between 4 and 2 ms the turn is not yet asymptotic: 1.38).
            assert!(
                (orders[1] - order).abs() < 0.25,
                "{name}: {orders:?} vs {order}"
            );
        }
    }
}

#[test]
fn either_side_of_each_caster_mode_s_boundary_the_co_simulation_grows_and_decays_at_its_rate() {
    // Small starts that excite one motion each: in anti-phase (the trolley's symmetry keeps it so) and in
    // phase. The envelope of that part of the casters' motion, (psi_1 -/+ psi_2)/2, from [1, 4] s to [7, 10] s
    // grows at the real part of its mode's eigenvalue in the monolithic linearisation (measured: within 4.8%).
    let options = Options {
        algorithm: Algorithm::Jacobi,
        extrapolate: true,
        solve_loops: true,
    };
    for (kind, sign, speeds) in [
        (ModeKind::AntiPhase, -1.0, [0.155, 0.175, 1.60, 1.72]),
        (ModeKind::InPhase, 1.0, [0.165, 0.185, 1.45, 1.56]),
    ] {
        for v in speeds {
            let mut s = system(STRAIGHT, sign * 1e-3);
            s.set_initial("trolley", "speed", v).unwrap();
            s.set_initial("caster_1", "psi", 1e-3).unwrap();
            let run = trajectory(&s, options, 1e-3, 10.0).unwrap();
            let window = |a: f64, b: f64| {
                run.iter()
                    .filter(|(t, _)| (a..=b).contains(t))
                    .map(|(_, x)| (0.5 * (x[0] + sign * x[1])).abs())
                    .fold(0.0, f64::max)
            };
            let measured = (window(7.0, 10.0) / window(1.0, 4.0)).ln() / 6.0;
            let predicted = TrolleyCasters::straight(v).leading(kind).unwrap().re;
            eprintln!(
                "{kind:?} at V = {v}: measured {measured:.5}/s, linearisation {predicted:.5}/s"
            );
            assert_eq!(measured > 0.0, predicted > 0.0, "{kind:?} at V = {v}");
            assert!(
                (measured - predicted).abs() < 0.1 * predicted.abs(),
                "{kind:?} at V = {v}: {measured} vs {predicted}"
            );
        }
    }
}

/// A light trolley (10 kg at b = 1 m, so I_H = 10 + I_b kg m²) on the bundled system, both casters straight and
/// the trolley yawing at 1e-5 rad/s: run delayed (held) with `exchange` at step `h` for `steps`, the trolley's
/// a_y_1 at every communication point, the start included.
fn kicked_light_trolley(inertia: f64, exchange: Exchange, h: f64, steps: usize) -> Vec<f64> {
    let mut s = system(STRAIGHT, 0.0);
    for (simulator, variable, value) in [
        ("caster_1", "psi", 0.0),
        ("trolley", "m_b", 10.0),
        ("trolley", "b", 1.0),
        ("trolley", "I_b", inertia - 10.0),
        ("trolley", "theta_dot", 1e-5),
    ] {
        s.set_initial(simulator, variable, value).unwrap();
    }
    let algorithm = match exchange {
        Exchange::Jacobi => Algorithm::Jacobi,
        Exchange::GaussSeidelTrolleyFirst => Algorithm::GaussSeidel,
    };
    let options = Options {
        algorithm,
        extrapolate: false,
        solve_loops: false,
    };
    let mut master = Master::new(&s, options).unwrap();
    master
        .set_order(&["trolley", "caster_1", "caster_2"])
        .unwrap();
    let a_y = master.probe("trolley", "a_y_1").unwrap();
    let mut out = vec![master.value(a_y).unwrap()];
    master
        .run(steps as f64 * h, h, |m| {
            out.push(m.value(a_y)?);
            Ok(())
        })
        .unwrap();
    out
}

#[test]
fn the_delayed_loop_diverges_below_the_closed_form_s_inertia_at_its_eigenvalue_s_rate() {
    // The loop's motion is what changes from one communication point to the next (the physical motion hardly
    // moves in a step): the envelope of the pins' acceleration's first difference, from steps [50, 150] to
    // [250, 350], against the modulus of the loop's eigenvalues in the closed form (DelayedLoop). Jacobi at
    // 0.2 ms, Gauss-Seidel at the default 1 ms (Jacobi needs no solve there at any inertia).
    for (exchange, h) in [
        (Exchange::Jacobi, 2e-4),
        (Exchange::GaussSeidelTrolleyFirst, 1e-3),
    ] {
        let light = |inertia: f64| {
            let body = Body {
                m_b: 10.0,
                i_b: inertia - 10.0,
                ..Rig::default().body
            };
            DelayedLoop::straight(&TrolleyCasters::new(
                Parameters::default(),
                body,
                Tug::straight(1.0),
            ))
        };
        let limit = light(100.0).limit(h, exchange).unwrap();
        for factor in [0.95, 1.05] {
            let inertia = factor * limit;
            let predicted = light(inertia).modulus(h, exchange);
            let a = kicked_light_trolley(inertia, exchange, h, 351);
            let envelope = |from: usize, to: usize| {
                (from..to)
                    .map(|k| (a[k + 1] - a[k]).abs())
                    .fold(0.0, f64::max)
            };
            let measured = (envelope(250, 350) / envelope(50, 150)).powf(1.0 / 200.0);
            eprintln!(
                "{exchange:?} at h = {h}, I_H = {inertia:.3} kg m2 ({factor} x the limit {limit:.3}): \
                 {measured:.5} per step, closed form {predicted:.5}"
            );
            assert_eq!(measured > 1.0, factor < 1.0, "{exchange:?} at {inertia}");
            assert!(
                (measured - predicted).abs() < 1e-3,
                "{exchange:?} at {inertia}: {measured} vs {predicted}"
            );
        }
    }
}

/// The trolley system with every simulator's source the FMI 3.0 archive of its FMU (`fmu/fmi3/`).
fn fmi3_system(tug: Tug, psi_2: f64) -> fmi_master::System {
    let mut s = system(tug, psi_2);
    for sim in &mut s.simulators {
        let file = sim.source.file_name().unwrap().to_owned();
        let fmi3 = support::archive("fmi3/CasterWheel.fmu")
            .parent()
            .unwrap()
            .join(&file);
        sim.source = support::bundled(fmi3);
    }
    s
}

#[test]
fn the_master_couples_the_fmi3_archives_as_it_does_the_fmi2_ones_bit_for_bit() {
    // The same libraries behind both standards' front ends: with held inputs (FMI 3.0 has no input
    // derivatives), Jacobi with the loop delayed and Gauss-Seidel with it solved by the directional
    // derivatives give the same numbers at every communication point, in a turn.
    for options in [SCHEMES[0].1, SCHEMES[2].1] {
        for options in [
            options,
            Options {
                solve_loops: true,
                ..options
            },
        ] {
            let fmi2 = trajectory(&system(TURN, 0.0), options, 2e-3, 1.5).unwrap();
            let fmi3 = trajectory(&fmi3_system(TURN, 0.0), options, 2e-3, 1.5).unwrap();
            assert_eq!(fmi2.len(), fmi3.len());
            for ((t2, v2), (t3, v3)) in fmi2.iter().zip(&fmi3) {
                assert_eq!(t2.to_bits(), t3.to_bits());
                assert_eq!(
                    v2.map(f64::to_bits),
                    v3.map(f64::to_bits),
                    "{options:?} at t = {t2}"
                );
            }
            // And the run is a run: the casters moved.
            assert!(fmi3.last().unwrap().1[0] != 0.01, "{options:?}");
        }
    }
}

//! The bundled trolley with two casters (`target/systems/trolley_casters/`: the Trolley FMU and one
//! CasterWheel.fmu instantiated twice) in the project's own master, against the monolithic model
//! (`caster_wheel::trolley`, Lagrange's equations): each scheme converges at its order, straight and in a turn.

mod support;

use caster_wheel::trolley::{ModeKind, TrolleyCasters, Turn};
use fmi_master::{Algorithm, Options};
use support::trolley::{cosimulate, monolithic, system, trajectory};

const T_END: f64 = 3.0;

/// The errors against the monolithic model at h = 4, 2 and 1 ms (the largest of the three angles, rad), and
/// the orders between them.
fn orders(options: Options, turn: Option<Turn>) -> (Vec<f64>, Vec<f64>) {
    // From psi_1 = 0.01 rad and psi_2 = 0: both the in-phase and the anti-phase motions are excited.
    let system = system(turn, 0.0);
    let reference = monolithic(turn, 0.0, T_END);
    let errors: Vec<f64> = [4e-3, 2e-3, 1e-3]
        .iter()
        .map(|&h| {
            let got = cosimulate(&system, options, h, T_END).unwrap();
            (0..3)
                .map(|k| (got[k] - reference[k]).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    let orders = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    (errors, orders)
}

#[test]
fn the_trolley_system_converges_to_the_monolithic_model_at_each_scheme_s_order() {
    let turn = Some(Turn {
        radius: 10.0,
        start: 0.5,
        ramp: 1.0,
    });
    for (name, options, order, bound) in [
        (
            "Jacobi, held, loop delayed",
            Options {
                algorithm: Algorithm::Jacobi,
                extrapolate: false,
                solve_loops: false,
            },
            1.0,
            1e-4,
        ),
        (
            "Jacobi, extrapolated, loop solved",
            Options {
                algorithm: Algorithm::Jacobi,
                extrapolate: true,
                solve_loops: true,
            },
            2.0,
            1e-6,
        ),
        (
            "Gauss-Seidel (the trolley first), held, loop delayed",
            Options {
                algorithm: Algorithm::GaussSeidel,
                extrapolate: false,
                solve_loops: false,
            },
            1.0,
            1e-4,
        ),
        (
            "Gauss-Seidel (the trolley first), extrapolated, loop solved",
            Options {
                algorithm: Algorithm::GaussSeidel,
                extrapolate: true,
                solve_loops: true,
            },
            2.0,
            1e-6,
        ),
    ] {
        for path in [None, turn] {
            let (errors, orders) = orders(options, path);
            let which = if path.is_some() {
                "turning"
            } else {
                "straight"
            };
            eprintln!("{name}, {which}: errors {errors:?}, orders {orders:.3?}");
            // Measured at 1 ms: held 1.1e-5 (straight) and 6.0e-5 rad (turning), extrapolated 4.5e-8 and 1.6e-8.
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
    // grows at the real part of its mode's eigenvalue in the monolithic linearisation (measured: within 3.3%).
    let options = Options {
        algorithm: Algorithm::Jacobi,
        extrapolate: true,
        solve_loops: true,
    };
    for (kind, sign, speeds) in [
        (ModeKind::AntiPhase, -1.0, [1.60, 1.72]),
        (ModeKind::InPhase, 1.0, [1.45, 1.56]),
    ] {
        for v in speeds {
            let mut s = system(None, sign * 1e-3);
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

//! The bundled trolley with two casters (`target/systems/trolley_casters/`: the Trolley FMU and one
//! CasterWheel.fmu instantiated twice) in the project's own master, against the monolithic model
//! (`caster_wheel::trolley`, Lagrange's equations): each scheme converges at its order, straight and in a turn.

mod support;

use caster_wheel::trolley::Turn;
use fmi_master::{Algorithm, Options};
use support::trolley::{cosimulate, monolithic, system};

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

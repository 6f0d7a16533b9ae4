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

//! The bundled car towing its trailer (`target/systems/car_trailer/`: Car.fmu and CasterWheel.fmu with a
//! trailer's parameters) in the project's own master, against the monolithic model (`systems::car_trailer`,
//! whose Newton–Euler form Lagrange's equations check): each scheme converges at its order, in a snaking run
//! and in a steered one.

mod support;

use std::path::PathBuf;

use fmi_master::{Algorithm, Error, Master, Options, System};
use systems::car_trailer::{CarTrailer, CarTrailerState, Steer, TRAILER};
use systems::PiecewiseSystem;

/// The trailer's start angle in the bundled system (the CasterWheel's start value of psi), rad.
const PSI_0: f64 = 0.01;

/// What is compared: the car's heading and yaw rate, the trailer's yaw, rad and rad/s.
const COMPARED: [(&str, &str); 3] = [("car", "phi"), ("car", "r"), ("trailer", "psi")];

/// Their indices in the monolithic state.
const INDICES: [usize; 3] = [2, 4, TRAILER];

fn system() -> System {
    let path = support::bundled(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("target/systems/car_trailer/OspSystemStructure.xml"),
    );
    System::from_osp_file(&path).unwrap()
}

/// [`COMPARED`] at `t_end` in the own master at step `h`, the car steered by `steer` (set at each communication
/// point with its rate over the step, as a driver's input).
fn cosimulate(options: Options, steer: Steer, h: f64, t_end: f64) -> Result<[f64; 3], Error> {
    let mut master = Master::new(&system(), options)?;
    let delta = master.probe("car", "delta")?;
    let steps = (t_end / h).round() as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        let next = steer.at(t + h).0;
        let now = steer.at(t).0;
        master.set_input(delta, now, (next - now) / h)?;
        master.advance_to(t + h)?;
    }
    let mut out = [0.0; 3];
    for (o, (simulator, variable)) in out.iter_mut().zip(COMPARED) {
        *o = master.value(master.probe(simulator, variable)?)?;
    }
    Ok(out)
}

/// [`COMPARED`] at `t_end` from the monolithic model (tolerance 1e-12), from the bundled system's start.
fn monolithic(steer: Steer, t_end: f64) -> [f64; 3] {
    let model = CarTrailer {
        steer,
        ..CarTrailer::at_speed(20.0)
    };
    let mut z0 = CarTrailerState::zeros();
    z0[TRAILER] = PSI_0;
    let z = model.solve(z0, &[t_end], 1e-12).unwrap()[0];
    INDICES.map(|k| z[k])
}

const SCHEMES: [(&str, Options, f64); 4] = [
    (
        "Jacobi, held, loop delayed",
        Options {
            algorithm: Algorithm::Jacobi,
            extrapolate: false,
            solve_loops: false,
        },
        1.0,
    ),
    (
        "Jacobi, extrapolated, loop solved",
        Options {
            algorithm: Algorithm::Jacobi,
            extrapolate: true,
            solve_loops: true,
        },
        2.0,
    ),
    (
        "Gauss-Seidel (the car first), held, loop delayed",
        Options {
            algorithm: Algorithm::GaussSeidel,
            extrapolate: false,
            solve_loops: false,
        },
        1.0,
    ),
    (
        "Gauss-Seidel (the car first), extrapolated, loop solved",
        Options {
            algorithm: Algorithm::GaussSeidel,
            extrapolate: true,
            solve_loops: true,
        },
        2.0,
    ),
];

#[test]
fn the_car_and_trailer_converge_to_the_monolithic_model_at_each_scheme_s_order() {
    let t_end = 3.0;
    let sine = Steer::SingleSine {
        amplitude: 0.02,
        duration: 2.0,
    };
    for steer in [Steer::Straight, sine] {
        let reference = monolithic(steer, t_end);
        for (name, options, order) in SCHEMES {
            let errors: Vec<f64> = [4e-3, 2e-3, 1e-3]
                .iter()
                .map(|&h| {
                    let got = cosimulate(options, steer, h, t_end).unwrap();
                    (0..3)
                        .map(|k| (got[k] - reference[k]).abs())
                        .fold(0.0, f64::max)
                })
                .collect();
            let orders: Vec<f64> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
            let shown: Vec<String> = errors.iter().map(|e| format!("{e:.2e}")).collect();
            eprintln!("{steer:?}, {name}: errors {shown:?}, orders {orders:.3?}");
            // Measured at 1 ms: held 2.9e-4 (steered) and extrapolated 3.9e-7 at most (rad, rad/s).
            let bound = if order == 1.0 { 1e-3 } else { 1e-5 };
            assert!(errors[2] < bound, "{name}: {errors:?}");
            assert!(
                (orders[1] - order).abs() < 0.25,
                "{name}: {orders:?} vs {order}"
            );
        }
    }
}

//! The car towing its trailer as the bundle writes it (`target/systems/car_trailer/`: Car.fmu and
//! CasterWheel.fmu with a trailer's parameters, the trailer from the CasterWheel's psi = 0.01 rad), run in the
//! project's own master, and the monolithic reference (`systems::car_trailer`) with the same start. Shared by
//! `tests/car_trailer.rs` and the `car_trailer` example.

use std::path::PathBuf;

use fmi_master::{Algorithm, Error, Master, Options, System};
use systems::car_trailer::drive::{Driven, Traction, Transfer};
use systems::car_trailer::{CarTrailer, CarTrailerState, Steer, TRAILER};
use systems::PiecewiseSystem;

/// The trailer's start angle in the bundled system (the CasterWheel's start value of psi), rad.
pub const PSI_0: f64 = 0.01;

/// What is compared: the car's position, heading and yaw rate, the trailer's yaw.
pub const COMPARED: [(&str, &str); 5] = [
    ("car", "X"),
    ("car", "Y"),
    ("car", "phi"),
    ("car", "r"),
    ("trailer", "psi"),
];

/// Their indices in the monolithic state.
pub const INDICES: [usize; 5] = [0, 1, 2, 4, TRAILER];

/// The schemes whose orders are measured: name, options, order.
pub const SCHEMES: [(&str, Options, f64); 4] = [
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

/// A run of the car and trailer: its speed, the trailer's start angle, the steer, a constant traction X_t that
/// drives the speed (the Car's drive = 1; none: the speed held), and whether the axle loads follow the motion (the
/// CasterWheel's own_loads = 1 and the Car's axle_loads = 1, with a traction).
#[derive(Clone, Copy, Debug)]
pub struct Run {
    pub u: f64,
    pub psi_0: f64,
    pub steer: Steer,
    pub traction: Option<f64>,
    pub loads: bool,
}

impl Run {
    /// The bundled system's own start: 20 m/s, the trailer at 0.01 rad, unsteered.
    pub const BUNDLED: Run = Run {
        u: 20.0,
        psi_0: PSI_0,
        steer: Steer::Straight,
        traction: None,
        loads: false,
    };
}

/// Through the snaking speed with the speed changing (docs/car-trailer.md, "Speed that changes"), from the
/// trailer turned by 0.01 rad, each over [`THROUGH_THE_SNAKING_SPEED`] seconds with the traction force M u' (M the
/// car's and the trailer's mass): accelerating at 2 m/s² from 0.95 u_crit (to 1.22 u_crit), and braking at
/// 1.1 m/s² from 1.05 u_crit (to 0.9 u_crit). Each with its u', and u_crit.
pub fn through_the_snaking_speed() -> ([(Run, f64); 2], f64) {
    let coasting = Driven::new(CarTrailer::at_speed(20.0), Traction::NONE);
    let u_c = coasting
        .frozen_snaking_speed(0.0, (15.0, 30.0))
        .expect("a snaking speed on 15-30 m/s");
    let mass = coasting.total_mass();
    let run = |from: f64, accel: f64| {
        let run = Run {
            u: from * u_c,
            psi_0: 0.01,
            traction: Some(accel * mass),
            ..Run::BUNDLED
        };
        (run, accel)
    };
    ([run(0.95, 2.0), run(1.05, -1.1)], u_c)
}

/// How long the runs of [`through_the_snaking_speed`] last, s.
pub const THROUGH_THE_SNAKING_SPEED: f64 = 3.0;

/// `target/systems/car_trailer/OspSystemStructure.xml`.
pub fn system_path() -> PathBuf {
    super::bundled(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("target/systems/car_trailer/OspSystemStructure.xml"),
    )
}

/// The bundled system for `run`.
pub fn system(run: Run) -> System {
    let mut system = System::from_osp_file(&system_path()).unwrap();
    system.set_initial("car", "u", run.u).unwrap();
    system.set_initial("trailer", "psi", run.psi_0).unwrap();
    if let Some(force) = run.traction {
        // The hitch's longitudinal loop has the gain m_trailer / m = 1.16 held over a step: it diverges unless the
        // car takes the trailer's loads as their linear model in the hitch's acceleration.
        system.set_initial("car", "drive", 1.0).unwrap();
        system.set_initial("car", "X_t", force).unwrap();
        system.set_initial("car", "hitch_loads", 1.0).unwrap();
    }
    if run.loads {
        system.set_initial("trailer", "own_loads", 1.0).unwrap();
        system.set_initial("car", "axle_loads", 1.0).unwrap();
    }
    system
}

/// The initial value the bundled system gives `variable` of `simulator`.
pub fn bundled_value(simulator: &str, variable: &str) -> f64 {
    let system = System::from_osp_file(&system_path()).unwrap();
    let sim = system
        .simulators
        .iter()
        .find(|s| s.name == simulator)
        .unwrap();
    sim.initial_values
        .iter()
        .find(|(v, _)| v == variable)
        .unwrap_or_else(|| panic!("{simulator}.{variable} has no initial value"))
        .1
}

/// [`COMPARED`] every `every` steps to `t_end` in the own master at step `h` (the start included), the car
/// steered by `run.steer`: set at each communication point with its rate over the step, as a driver's input.
pub fn cosimulate(
    run: Run,
    options: Options,
    h: f64,
    t_end: f64,
    every: usize,
) -> Result<Vec<(f64, [f64; 5])>, Error> {
    let mut master = Master::new(&system(run), options)?;
    let delta = master.probe("car", "delta")?;
    let probes = COMPARED
        .iter()
        .map(|(s, v)| master.probe(s, v))
        .collect::<Result<Vec<_>, _>>()?;
    let record = |m: &Master| -> Result<(f64, [f64; 5]), Error> {
        let mut v = [0.0; 5];
        for (v, p) in v.iter_mut().zip(&probes) {
            *v = m.value(*p)?;
        }
        Ok((m.time(), v))
    };
    let mut out = vec![record(&master)?];
    let steps = (t_end / h).round() as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        let (now, next) = (run.steer.at(t).0, run.steer.at(t + h).0);
        master.set_input(delta, now, (next - now) / h)?;
        master.advance_to((k + 1) as f64 * h)?;
        if (k + 1) % every == 0 {
            out.push(record(&master)?);
        }
    }
    Ok(out)
}

/// The monolithic model of `run`.
pub fn model(run: Run) -> CarTrailer {
    CarTrailer {
        steer: run.steer,
        ..CarTrailer::at_speed(run.u)
    }
}

/// [`COMPARED`] at the times `at` from the monolithic model (tolerance 1e-12): driven by the run's traction
/// ([`Driven`]) where it has one.
pub fn monolithic(run: Run, at: &[f64]) -> Vec<[f64; 5]> {
    let mut z0 = CarTrailerState::zeros();
    z0[TRAILER] = run.psi_0;
    let states = match run.traction {
        None => model(run).solve(z0, at, 1e-12).unwrap(),
        Some(force) => Driven {
            transfer: run.loads.then(Transfer::default),
            ..Driven::new(model(run), Traction::constant(force))
        }
        .solve(Driven::join(&z0, run.u), at, 1e-12)
        .unwrap()
        .iter()
        .map(|z| Driven::split(z).0)
        .collect(),
    };
    states.iter().map(|z| INDICES.map(|k| z[k])).collect()
}

/// The steps the orders are measured at, s.
pub const ORDER_STEPS: [f64; 3] = [4e-3, 2e-3, 1e-3];

/// The largest error of the car's yaw φ and of the trailer's yaw ψ against the monolithic model at `t_end`, at
/// each of [`ORDER_STEPS`], and the orders between them.
pub fn orders(run: Run, options: Options, t_end: f64) -> ([[f64; 2]; 3], [[f64; 2]; 2]) {
    let reference = monolithic(run, &[t_end])[0];
    let errors: Vec<[f64; 2]> = ORDER_STEPS
        .iter()
        .map(|&h| {
            let steps = (t_end / h).round() as usize;
            let got = cosimulate(run, options, h, t_end, steps).unwrap();
            let v = got.last().expect("the start and the end").1;
            [(v[2] - reference[2]).abs(), (v[4] - reference[4]).abs()]
        })
        .collect();
    let order = |a: [f64; 2], b: [f64; 2]| [(a[0] / b[0]).log2(), (a[1] / b[1]).log2()];
    (
        [errors[0], errors[1], errors[2]],
        [order(errors[0], errors[1]), order(errors[1], errors[2])],
    )
}

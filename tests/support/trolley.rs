//! The trolley with two casters as the bundle writes it (`target/systems/trolley_casters/`, both casters at the
//! FMU's psi = 0.01 rad), run in the project's own master, and the monolithic reference (`systems::trolley_casters`)
//! with the same start: caster 1 at psi = 0.01 rad, caster 2 at a given psi, the trolley straight, towed at
//! 1 m/s. Shared by `tests/trolley_casters.rs` and the `trolley` example.

use std::path::PathBuf;

use caster_wheel::params::Parameters;
use fmi_master::{Algorithm, Error, Master, Options, System};
use systems::trolley_casters::{caster, Rig, TrolleyCasters, TrolleyState, Tug, THETA};
use systems::PiecewiseSystem;

/// What is compared: psi of caster 1 and of caster 2, and theta of the trolley, rad.
pub const COMPARED: [(&str, &str); 3] = [
    ("caster_1", "psi"),
    ("caster_2", "psi"),
    ("trolley", "theta"),
];

/// The schemes whose orders are measured, by name.
pub const SCHEMES: [(&str, Options); 4] = [
    (
        "Jacobi, held, loop delayed",
        Options {
            algorithm: Algorithm::Jacobi,
            extrapolate: false,
            solve_loops: false,
        },
    ),
    (
        "Jacobi, extrapolated, loop solved",
        Options {
            algorithm: Algorithm::Jacobi,
            extrapolate: true,
            solve_loops: true,
        },
    ),
    (
        "Gauss-Seidel (the trolley first), held, loop delayed",
        Options {
            algorithm: Algorithm::GaussSeidel,
            extrapolate: false,
            solve_loops: false,
        },
    ),
    (
        "Gauss-Seidel (the trolley first), extrapolated, loop solved",
        Options {
            algorithm: Algorithm::GaussSeidel,
            extrapolate: true,
            solve_loops: true,
        },
    ),
];

/// The tug of the straight runs: 1 m/s along X.
pub const STRAIGHT: Tug = Tug {
    speed: 1.0,
    curvature: 0.0,
    start: 0.0,
    ramp: 1.0,
};

/// The turn the orders are measured in: R = 10 m, from 0.5 s over 1 s, at 1 m/s.
pub const TURN: Tug = Tug {
    curvature: 0.1,
    start: 0.5,
    ramp: 1.0,
    ..STRAIGHT
};

/// When the orders are measured, s.
pub const ORDERS_AT: f64 = 3.0;

/// The steps the orders are measured at, s.
pub const ORDER_STEPS: [f64; 3] = [4e-3, 2e-3, 1e-3];

/// The errors against the monolithic model at [`ORDER_STEPS`] (the largest of [`COMPARED`] at [`ORDERS_AT`],
/// rad), and the orders between them, from psi_1 = 0.01 rad and psi_2 = 0 (both the in-phase and the anti-phase
/// motions excited).
pub fn orders(options: Options, tug: Tug) -> (Vec<f64>, Vec<f64>) {
    let system = system(tug, 0.0);
    let reference = monolithic(tug, 0.0, ORDERS_AT);
    let errors: Vec<f64> = ORDER_STEPS
        .iter()
        .map(|&h| {
            let got = cosimulate(&system, options, h, ORDERS_AT).unwrap();
            (0..3)
                .map(|k| (got[k] - reference[k]).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    let orders = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    (errors, orders)
}

/// `target/systems/trolley_casters/OspSystemStructure.xml`.
pub fn system_path() -> PathBuf {
    super::bundled(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("target/systems/trolley_casters/OspSystemStructure.xml"),
    )
}

/// The bundled system with caster 2 starting at `psi_2`, and the trolley's tug on the path of `tug`.
pub fn system(tug: Tug, psi_2: f64) -> System {
    let mut system = System::from_osp_file(&system_path()).unwrap();
    system.set_initial("caster_2", "psi", psi_2).unwrap();
    for (name, value) in [
        ("speed", tug.speed),
        ("turn_curvature", tug.curvature),
        ("turn_start", tug.start),
        ("turn_ramp", tug.ramp),
    ] {
        system.set_initial("trolley", name, value).unwrap();
    }
    system
}

/// [`COMPARED`] at `t_end` in the own master at step `h`.
pub fn cosimulate(
    system: &System,
    options: Options,
    h: f64,
    t_end: f64,
) -> Result<[f64; 3], Error> {
    let mut master = Master::new(system, options)?;
    master.run(t_end, h, |_| Ok(()))?;
    let mut out = [0.0; 3];
    for (o, (simulator, variable)) in out.iter_mut().zip(COMPARED) {
        *o = master.value(master.probe(simulator, variable)?)?;
    }
    Ok(out)
}

/// [`COMPARED`] at `t_end` from the monolithic model (tolerance 1e-12), caster 2 from `psi_2`.
pub fn monolithic(tug: Tug, psi_2: f64, t_end: f64) -> [f64; 3] {
    let model = TrolleyCasters::new(Parameters::default(), Rig::default().body, tug);
    let mut z0 = TrolleyState::zeros();
    z0[caster(0)] = 0.01;
    z0[caster(1)] = psi_2;
    let z = model.solve(z0, &[t_end], 1e-12).unwrap()[0];
    [z[caster(0)], z[caster(1)], z[THETA]]
}

/// [`COMPARED`] at every communication point to `t_end` in the own master at step `h`, the start included.
pub fn trajectory(
    system: &System,
    options: Options,
    h: f64,
    t_end: f64,
) -> Result<Vec<(f64, [f64; 3])>, Error> {
    let mut master = Master::new(system, options)?;
    let probes = COMPARED
        .iter()
        .map(|(s, v)| master.probe(s, v))
        .collect::<Result<Vec<_>, _>>()?;
    let mut out = Vec::new();
    let mut record = |m: &Master| -> Result<(), Error> {
        let mut v = [0.0; 3];
        for (v, p) in v.iter_mut().zip(&probes) {
            *v = m.value(*p)?;
        }
        out.push((m.time(), v));
        Ok(())
    };
    record(&master)?;
    master.run(t_end, h, &mut record)?;
    Ok(out)
}

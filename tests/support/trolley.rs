//! The trolley with two casters as the bundle writes it (`target/systems/trolley_casters/`, both casters at the
//! FMU's psi = 0.01 rad), run in the project's own master, and the monolithic reference (`caster_wheel::trolley`)
//! with the same start: caster 1 at psi = 0.01 rad, caster 2 at a given psi, the trolley straight, towed at
//! 1 m/s. Shared by `tests/trolley_casters.rs` and the `trolley` example.

use std::path::PathBuf;

use caster_wheel::params::Parameters;
use caster_wheel::trolley::{caster, Body, TrolleyCasters, TrolleyState, Tug, Turn, THETA};
use fmi_master::{Error, Master, Options, System};

/// What is compared: psi of caster 1 and of caster 2, and theta of the trolley, rad.
pub const COMPARED: [(&str, &str); 3] = [
    ("caster_1", "psi"),
    ("caster_2", "psi"),
    ("trolley", "theta"),
];

/// `target/systems/trolley_casters/OspSystemStructure.xml`.
pub fn system_path() -> PathBuf {
    super::bundled(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("target/systems/trolley_casters/OspSystemStructure.xml"),
    )
}

/// The bundled system with caster 2 starting at `psi_2`, and the tug entering `turn` if given.
pub fn system(turn: Option<Turn>, psi_2: f64) -> System {
    let mut system = System::from_osp_file(&system_path()).unwrap();
    system.set_initial("caster_2", "psi", psi_2).unwrap();
    if let Some(turn) = turn {
        for (name, value) in [
            ("turn_curvature", 1.0 / turn.radius),
            ("turn_start", turn.start),
            ("turn_ramp", turn.ramp),
        ] {
            system.set_initial("trolley", name, value).unwrap();
        }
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
pub fn monolithic(turn: Option<Turn>, psi_2: f64, t_end: f64) -> [f64; 3] {
    let tug = Tug { speed: 1.0, turn };
    let model = TrolleyCasters::new(Parameters::default(), Body::default(), tug);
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

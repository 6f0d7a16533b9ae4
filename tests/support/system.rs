//! The caster on its strut as the bundle writes it (`target/systems/strut_caster/`), run in the project's own
//! master, and the monolithic reference with the same parameters. Shared by `tests/strut_caster.rs` and the
//! `cosim` example (`cargo xtask cosim`), which includes this file by path.

use std::path::PathBuf;

use caster_wheel::params::Parameters;
use fmi_master::{Error, Master, Options, System};
use systems::strut_caster::{CoupledState, Strut, StrutCaster, PSI, Y};
use systems::PiecewiseSystem;

/// The scales of the shimmy the errors are measured in: y against 1e-4 m, psi against 0.1 rad.
pub const SCALES: (f64, f64) = (1e-4, 0.1);

/// `target/systems/strut_caster/OspSystemStructure.xml`, or `$STRUT_CASTER_SYSTEM`.
pub fn system_path() -> PathBuf {
    super::bundled(
        std::env::var_os("STRUT_CASTER_SYSTEM")
            .map(PathBuf::from)
            .unwrap_or_else(|| {
                PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                    .join("target/systems/strut_caster/OspSystemStructure.xml")
            }),
    )
}

/// The bundled system.
pub fn system() -> System {
    System::from_osp_file(&system_path()).unwrap()
}

/// y(t) and psi(t) at every communication point, the start included.
#[derive(Clone, Debug, Default)]
pub struct Trajectory {
    pub t: Vec<f64>,
    pub y: Vec<f64>,
    pub psi: Vec<f64>,
}

impl Trajectory {
    /// The last point's (y, psi).
    pub fn end(&self) -> (f64, f64) {
        (*self.y.last().unwrap(), *self.psi.last().unwrap())
    }

    /// max |psi| over t >= `from`.
    pub fn amplitude_after(&self, from: f64) -> f64 {
        self.t
            .iter()
            .zip(&self.psi)
            .filter(|(t, _)| **t >= from)
            .map(|(_, p)| p.abs())
            .fold(0.0, f64::max)
    }
}

/// The system in the own master to `t_end` at step `h`, in the Gauss–Seidel order `order` if given.
pub fn cosimulate(
    system: &System,
    options: Options,
    order: Option<&[&str]>,
    h: f64,
    t_end: f64,
) -> Result<Trajectory, Error> {
    let mut master = Master::new(system, options)?;
    if let Some(order) = order {
        master.set_order(order)?;
    }
    let (y, psi) = (master.probe("strut", "y")?, master.probe("caster", "psi")?);
    let mut run = Trajectory::default();
    let mut record = |m: &Master| -> Result<(), Error> {
        run.t.push(m.time());
        run.y.push(m.value(y)?);
        run.psi.push(m.value(psi)?);
        Ok(())
    };
    record(&master)?;
    master.run(t_end, h, record)?;
    Ok(run)
}

/// An initial value of the system, or `default`.
fn initial(system: &System, simulator: &str, variable: &str, default: f64) -> f64 {
    system
        .simulators
        .iter()
        .find(|s| s.name == simulator)
        .and_then(|s| s.initial_values.iter().find(|(v, _)| v == variable))
        .map_or(default, |(_, x)| *x)
}

/// The monolithic model of the same system: the strut's parameters and speed, the caster's start psi.
pub fn monolithic_model(system: &System) -> (StrutCaster, CoupledState) {
    let d = Strut::default();
    let strut = Strut {
        m_s: initial(system, "strut", "m_s", d.m_s),
        c_s: initial(system, "strut", "c_s", d.c_s),
        k_s: initial(system, "strut", "k_s", d.k_s),
    };
    let speed = initial(system, "strut", "speed", 1.0);
    let mut z0 = CoupledState::zeros();
    z0[PSI] = initial(system, "caster", "psi", 0.0);
    (StrutCaster::new(Parameters::default(), strut, speed), z0)
}

/// The monolithic solution at the times `at`, tolerance 1e-12.
pub fn monolithic(system: &System, at: &[f64]) -> Vec<CoupledState> {
    let (model, z0) = monolithic_model(system);
    model.solve(z0, at, 1e-12).unwrap()
}

/// The error of (y, psi) against the reference, in units of the shimmy's scales, whichever is larger.
pub fn shimmy_error((y, psi): (f64, f64), reference: &CoupledState) -> f64 {
    ((y - reference[Y]) / SCALES.0)
        .abs()
        .max(((psi - reference[PSI]) / SCALES.1).abs())
}

/// A co-simulation (Jacobi, extrapolated, 1 ms) of 10 s from psi = 0.001, small enough to stay linear, with the
/// strut's speed and stiffness set: the growth rate of max|psi| from the window [1, 4] s to [7, 10] s, 1/s. It
/// compares with the real part of the leading eigenvalue of the linearisation.
pub fn growth_rate(system: &System, speed: f64, k_s: f64) -> Result<f64, Error> {
    let mut s = system.clone();
    s.set_initial("strut", "speed", speed)?;
    s.set_initial("strut", "k_s", k_s)?;
    s.set_initial("caster", "psi", 1e-3)?;
    let options = Options {
        extrapolate: true,
        ..Options::default()
    };
    let run = cosimulate(&s, options, None, 1e-3, 10.0)?;
    let window = |a: f64, b: f64| {
        run.t
            .iter()
            .zip(&run.psi)
            .filter(|(t, _)| (a..=b).contains(*t))
            .map(|(_, p)| p.abs())
            .fold(0.0, f64::max)
    };
    Ok((window(7.0, 10.0) / window(1.0, 4.0)).ln() / 6.0)
}

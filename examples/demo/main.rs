//! The main job: the default experiment of the packaged FMU through its C ABI, written to CSV, with a summary
//! of the shimmy against the limit cycle the analysis predicts, and a figure (PNG and SVG) beside the CSV. Run by
//! `cargo xtask demo`, which bundles the FMU and installs the figure's font first.
//!
//! Usage: `demo <CasterWheel.fmu> <out.csv> [font.ttf]`

#[path = "../../tests/support/mod.rs"]
mod support;

mod figure;

use std::fmt::Write as _;
use std::time::Instant;

use caster_wheel::analysis::periodic::limit_cycle;
use caster_wheel::dynamics::{OMEGA, PSI};
use caster_wheel::params::Parameters;
use caster_wheel::signal::oscillation;
use caster_wheel::variables::{RealVar, DEFAULT_STEP_SIZE};
use support::fmi2::{Options, RECORDED};

/// The font of the figure (Debian's fonts-dejavu-core, which `cargo xtask demo` installs).
const DEFAULT_FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Whole periods at the end of the run over which the reached amplitude is measured.
const MEASURED_PERIODS: usize = 5;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (fmu, csv, font) = match args.as_slice() {
        [fmu, csv] => (fmu, csv, DEFAULT_FONT),
        [fmu, csv, font] => (fmu, csv, font.as_str()),
        _ => return Err("usage: demo <CasterWheel.fmu> <out.csv> [font.ttf]".to_owned()),
    };
    let import = support::fmi2::import(fmu.as_ref())?;
    let opts = Options::default_experiment();
    let started = Instant::now();
    let traj = support::fmi2::simulate(&import, &opts)?;
    let wall = started.elapsed().as_secs_f64();
    if let Some((status, t, _)) = &traj.stopped {
        return Err(format!("the run stopped at t = {t}: {status}"));
    }
    write_csv(csv, &traj)?;

    let column = |i: usize| -> Vec<f64> { traj.values.iter().map(|r| r[i]).collect() };
    let (psi, omega, ql) = (column(0), column(1), column(2));
    let speed = RealVar::V.start().unwrap_or(f64::NAN);
    println!(
        "CasterWheel, default experiment: V = {speed} m/s, {} s in steps of {} s",
        opts.stop, DEFAULT_STEP_SIZE
    );
    match oscillation(&traj.time, &psi, MEASURED_PERIODS) {
        Some(o) => println!(
            "shimmy over the last {} periods: amplitude of psi {:.4} rad ({:.2} deg), frequency {:.4} Hz",
            o.periods,
            o.amplitude,
            o.amplitude.to_degrees(),
            o.frequency
        ),
        None => println!("no sustained oscillation at the end of the run"),
    }
    // The limit cycle at this speed, from the model itself (caster_wheel::analysis), not from the FMU run.
    let params = Parameters::default();
    let cycle = limit_cycle(&params, speed).and_then(|orbit| {
        println!(
            "limit cycle at V = {speed} m/s (shooting): max|psi| {:.4} rad ({:.2} deg), frequency {:.4} Hz",
            orbit.max_psi,
            orbit.max_psi.to_degrees(),
            1.0 / orbit.period
        );
        orbit.trace(&params, 400)
    });
    let cycle: Vec<(f64, f64)> = match cycle {
        Ok(states) => states.iter().map(|x| (x[PSI], x[OMEGA])).collect(),
        Err(why) => {
            println!("no limit cycle at V = {speed} m/s: {why}");
            Vec::new()
        }
    };
    let switches = traj.event_times();
    println!(
        "located events (switching-surface crossings): {}",
        switches.len()
    );
    println!(
        "wall time {:.3} s ({:.0}x real time); wrote {csv}",
        wall,
        opts.stop / wall
    );

    figure::use_font(font)?;
    let stem = std::path::Path::new(csv).with_extension("");
    figure::Figure {
        title: format!("CasterWheel.fmu, default experiment (V = {speed} m/s)"),
        time: &traj.time,
        psi: &psi,
        omega: &omega,
        ql: &ql,
        switches: &switches,
        cycle: &cycle,
    }
    .write(&stem)?;
    println!("wrote {0}.png and {0}.svg", stem.display());
    Ok(())
}

fn write_csv(csv: &str, traj: &support::fmi2::Trajectory) -> Result<(), String> {
    let mut out = String::from("time");
    for v in RECORDED {
        let _ = write!(out, ",{}", v.name());
    }
    out.push_str(",regime\n");
    for ((t, row), regime) in traj.time.iter().zip(&traj.values).zip(&traj.regime) {
        let _ = write!(out, "{t}");
        for x in row {
            let _ = write!(out, ",{x:e}");
        }
        let _ = writeln!(out, ",{regime}");
    }
    if let Some(dir) = std::path::Path::new(csv).parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    std::fs::write(csv, out).map_err(|e| format!("{csv}: {e}"))
}

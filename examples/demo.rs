//! The main job: the default experiment of the packaged FMU through its C ABI, written to CSV, with a summary
//! of the shimmy. Run by `cargo xtask demo`, which bundles the FMU first.
//!
//! Usage: `demo <CasterWheel.fmu> <out.csv>`

#[path = "../tests/support/mod.rs"]
mod support;

use std::fmt::Write as _;
use std::time::Instant;

use caster_wheel::signal::oscillation;
use caster_wheel::variables::{
    RealVar, DEFAULT_START_TIME, DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME, DEFAULT_TOLERANCE,
};
use support::{Options, Steps, RECORDED};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [fmu, csv] = args.as_slice() else {
        return Err("usage: demo <CasterWheel.fmu> <out.csv>".to_owned());
    };
    let import = support::import(fmu.as_ref())?;
    let opts = Options {
        tolerance: Some(DEFAULT_TOLERANCE),
        start: DEFAULT_START_TIME,
        stop: DEFAULT_STOP_TIME,
        steps: Steps::Fixed(DEFAULT_STEP_SIZE),
        ..Options::default()
    };
    let started = Instant::now();
    let traj = support::simulate(&import, &opts)?;
    let wall = started.elapsed().as_secs_f64();
    if let Some((status, t, _)) = &traj.stopped {
        return Err(format!("the run stopped at t = {t}: {status}"));
    }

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
    std::fs::write(csv, out).map_err(|e| format!("{csv}: {e}"))?;

    let psi: Vec<f64> = traj.values.iter().map(|r| r[0]).collect();
    let half = traj.time.len() / 2;
    let speed = RealVar::V.start().unwrap_or(f64::NAN);
    println!(
        "CasterWheel, default experiment: V = {speed} m/s, {} s in steps of {} s",
        opts.stop, DEFAULT_STEP_SIZE
    );
    match oscillation(&traj.time[half..], &psi[half..], 10) {
        Some(o) => println!(
            "shimmy over the last {} periods: amplitude of psi {:.4} rad ({:.2} deg), frequency {:.4} Hz",
            o.periods,
            o.amplitude,
            o.amplitude.to_degrees(),
            o.frequency
        ),
        None => println!("no sustained oscillation in the second half of the run"),
    }
    println!(
        "located events (switching-surface crossings): {}",
        traj.events().len()
    );
    println!(
        "wall time {:.3} s ({:.0}x real time); wrote {csv}",
        wall,
        opts.stop / wall
    );
    Ok(())
}

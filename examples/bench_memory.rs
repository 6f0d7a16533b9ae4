//! `cargo xtask bench`'s memory-tyre case (docs/memory.md, "Resolution and cost"): the FMU's cost per simulated
//! second with `tyre_input` = 2 against the semi-stationary brush tyre (`tyre_input` = 1) in the same run, through
//! the C ABI at 1 ms communication steps, 10 s from ψ = 0.05 rad (the memory tyre at d_t = 0.1, with a shimmy band
//! at 0.1285–0.1758 m/s; the semi-stationary one at Table 1's 0.61, where it shimmies from 0.16 to 1.66 m/s),
//! at towing speeds where the patch is long in time (2a/V of 0.08 to 0.8 s); and the error–cost study of
//! `patch_cells` at 0.15 m/s, in the band: the largest |ψ − ψ_ref| over the run against the rlib's run at 640 cells.
//!
//! Usage: `bench_memory <CasterWheel.fmu> <out.json> [repeats]`, or `bench_memory <CasterWheel.fmu> --profile
//! [cells] [V]` for one run under callgrind.

#[path = "../tests/support/mod.rs"]
mod support;

use std::fmt::Write as _;
use std::time::Instant;

use caster_wheel::dynamics::{Carrier, State};
use caster_wheel::memory_simulation::MemorySimulation;
use caster_wheel::params::{Settings, TyreInput};
use caster_wheel::variables::{IntegerVar, RealVar};
use fmi_sys::fmi2::fmi2Status_fmi2OK;
use support::fmi2::raw::Inst;

const STOP: f64 = 10.0;
const STEP: f64 = 1e-3;
const PSI0: f64 = 0.05;
const D_T: f64 = 0.1;

/// ψ at every communication point of one FMU run with `tyre_input` at `v`, and its wall time in seconds.
fn fmu_run(tyre_input: i32, cells: i32, v: f64) -> (Vec<f64>, f64) {
    // The semi-stationary tyre at Table 1's damping, which shimmies from 0.16 to 1.66 m/s (at d_t = 0.1 its
    // shimmy turns the wheel round); the memory tyre at 0.1, where it has its bands.
    let d_t = if tyre_input == 2 { D_T } else { 0.61 };
    let inst = Inst::new(false);
    let ok = fmi2Status_fmi2OK;
    let reals = [RealVar::V, RealVar::psi, RealVar::d_t].map(RealVar::vr);
    assert_eq!(inst.set_real(&reals, &[v, PSI0, d_t]), ok);
    let integers = [IntegerVar::tyre_input.vr(), IntegerVar::patch_cells.vr()];
    assert_eq!(inst.set_integer(&integers, &[tyre_input, cells]), ok);
    assert_eq!(inst.setup(Some(STOP)), ok);
    assert_eq!(inst.enter_init(), ok);
    assert_eq!(inst.exit_init(), ok);
    let n = (STOP / STEP).round() as usize;
    let mut psi = Vec::with_capacity(n);
    let start = Instant::now();
    for k in 0..n {
        let status = inst.do_step(k as f64 * STEP, STEP);
        assert_eq!(
            status,
            ok,
            "tyre_input {tyre_input} at {v}: {:?}",
            inst.log()
        );
        psi.push(inst.get_real(&[RealVar::psi.vr()]).1[0]);
    }
    (psi, start.elapsed().as_secs_f64())
}

/// The median wall time of `repeats` runs, with the ψ of the last.
fn timed(repeats: usize, run: impl Fn() -> (Vec<f64>, f64)) -> (Vec<f64>, f64) {
    let mut times = Vec::new();
    let mut psi = Vec::new();
    for _ in 0..repeats {
        let (p, t) = run();
        times.push(t);
        psi = p;
    }
    times.sort_by(f64::total_cmp);
    (psi, times[times.len() / 2])
}

/// ψ at every communication point of the rlib's run at `cells`.
fn rlib_run(cells: u32, v: f64) -> Vec<f64> {
    let mut s = Settings {
        tyre_input: TyreInput::Memory,
        patch_cells: cells,
        ..Settings::default()
    };
    s.params.d_t = D_T;
    let mut sim = MemorySimulation::new(
        s.validate().expect("valid"),
        s.memory_brush(),
        (Carrier::towed(v), Carrier::default()),
        State::new(PSI0, 0.0, 0.0),
        0.0,
    );
    let n = (STOP / STEP).round() as usize;
    (0..n)
        .map(|k| {
            sim.advance_to(k as f64 * STEP + STEP).expect("runs");
            sim.state()[0]
        })
        .collect()
}

fn worst(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(fmu), Some(out)) = (args.get(1), args.get(2)) else {
        eprintln!("usage: bench_memory <CasterWheel.fmu> <out.json> [repeats]");
        std::process::exit(2);
    };
    std::env::set_var("CASTER_WHEEL_FMU", fmu);
    // `--profile CELLS V`: one run of the memory tyre, for callgrind.
    if out == "--profile" {
        let cells = args.get(3).and_then(|c| c.parse().ok()).unwrap_or(40);
        let v = args.get(4).and_then(|v| v.parse().ok()).unwrap_or(0.15);
        fmu_run(2, cells, v);
        return;
    }
    let repeats: usize = args.get(3).and_then(|r| r.parse().ok()).unwrap_or(5);
    let cells = Settings::default().patch_cells as i32;
    let speeds = [0.15, 0.2, 0.5, 1.0];
    // The references first (seconds of work): the timed runs after them find the clock as warm as each other.
    let references: Vec<Vec<f64>> = speeds.iter().map(|&v| rlib_run(640, v)).collect();
    let mut json = String::from("{\n  \"speeds\": [\n");
    println!("memory tyre ({cells} cells) against the semi-stationary brush tyre, 10 s at 1 ms, median of {repeats}:");
    println!("  V m/s | memory s | x real time | brush s | memory/brush | max |psi - psi_640| rad");
    for (i, &v) in speeds.iter().enumerate() {
        let (psi, memory) = timed(repeats, || fmu_run(2, cells, v));
        let (_, brush) = timed(repeats, || fmu_run(1, cells, v));
        let error = worst(&psi, &references[i]);
        println!(
            "  {v:5} | {memory:8.4} | {:11.0} | {brush:7.4} | {:12.1} | {error:.2e}",
            STOP / memory,
            memory / brush
        );
        let _ = writeln!(
            json,
            "    {{\"V\": {v}, \"memory_s\": {memory}, \"brush_s\": {brush}, \"real_time\": {}, \"error\": {error}}}{}",
            STOP / memory,
            if i + 1 < speeds.len() { "," } else { "" }
        );
    }
    json.push_str("  ],\n  \"cells\": [\n");
    println!("patch_cells at 0.15 m/s: error against 640 cells, cost");
    let reference = &references[0];
    let counts = [10, 20, 40, 80, 160];
    for (i, &n) in counts.iter().enumerate() {
        let (psi, wall) = timed(repeats, || fmu_run(2, n, 0.15));
        let error = worst(&psi, reference);
        println!(
            "  {n:4} cells: max |psi - psi_640| {error:.2e} rad, {wall:.4} s ({:.0}x real time)",
            STOP / wall
        );
        let _ = writeln!(
            json,
            "    {{\"cells\": {n}, \"error\": {error}, \"seconds\": {wall}}}{}",
            if i + 1 < counts.len() { "," } else { "" }
        );
    }
    json.push_str("  ]\n}\n");
    std::fs::write(out, json).expect("writes the JSON");
}

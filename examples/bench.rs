//! The Rust contenders of `cargo xtask bench`: the FMU through its C ABI, the rlib called directly, and a
//! fixed-step forward-Euler co-simulation as the FMI Reference FMUs step; plus the reference solution, the cost
//! of a communication step that needs no new internal step, and the cost of one right-hand-side evaluation.
//!
//! Usage: `bench <CasterWheel.fmu> <out.json> [repeats]`, or `bench <CasterWheel.fmu> --profile` for a profiler. Writes JSON records; `bench/report.py` makes the table.

#[path = "../tests/support/mod.rs"]
mod support;

use std::fmt::Write as _;
use std::hint::black_box;
use std::time::Instant;

use caster_wheel::dynamics::{Dynamics, State, QL};
use caster_wheel::params::Parameters;
use caster_wheel::simulation::Simulation;
use caster_wheel::tyre::{switching_functions, Region};
use caster_wheel::variables::{start_state, RealVar};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _};

const SPEEDS: [f64; 2] = [1.0, 1.6];
const COMM_STEPS: [f64; 3] = [1e-3, 1e-2, 10.0];
const TOLERANCES: [f64; 3] = [1e-6, 1e-8, 1e-10];
const STOP: f64 = 10.0;

/// One measured configuration.
struct Record {
    contender: String,
    speed: f64,
    comm_step: f64,
    tol: Option<f64>,
    wall: f64,
    rhs_evals: u64,
    events: u64,
    final_state: State,
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// Runs `f` `repeats` times; the median wall time and the last result.
fn timed<T>(repeats: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut times = Vec::with_capacity(repeats);
    let mut last = None;
    for _ in 0..repeats {
        let start = Instant::now();
        last = Some(black_box(f()));
        times.push(start.elapsed().as_secs_f64());
    }
    (median(times), last.expect("at least one repeat"))
}

fn comm_points(h: f64) -> Vec<f64> {
    let n = (STOP / h).round() as usize;
    (0..=n).map(|k| (k as f64 * h).min(STOP)).collect()
}

/// Classical RK4 at a fixed step `h` with every crossing bisected to 1e-15 s and the integration restarted in
/// the new region. Independent of DOP853 and of the event code of `simulation`.
fn rk4_with_events(speed: f64, h: f64) -> State {
    let dynamics = Dynamics::new(Parameters::default());
    let qc = dynamics.tyre.q_crit;
    let rk4 = |region: Region, x: &State, h: f64| {
        let f = |x: &State| dynamics.rhs(region, speed, x);
        let k1 = f(x);
        let k2 = f(&(x + k1 * (h / 2.0)));
        let k3 = f(&(x + k2 * (h / 2.0)));
        let k4 = f(&(x + k3 * h));
        x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
    };
    // Times are segment start + k h, not accumulated: a million additions would drift by 1e-10 s.
    let (mut start, mut k, mut x) = (0.0, 0u64, start_state());
    let mut region = Region::of(x[QL], qc);
    loop {
        let t = start + k as f64 * h;
        if t >= STOP {
            break;
        }
        let step = (start + (k + 1) as f64 * h).min(STOP) - t;
        let next = rk4(region, &x, step);
        if Region::of(next[QL], qc) == region {
            (x, k) = (next, k + 1);
            continue;
        }
        let (mut lo, mut hi) = (0.0, step);
        while hi - lo > 1e-15 {
            let mid = 0.5 * (lo + hi);
            if Region::of(rk4(region, &x, mid)[QL], qc) == region {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        x = rk4(region, &x, hi);
        (start, k) = (t + hi, 0);
        region = Region::of(x[QL], qc);
    }
    x
}

fn fmu_run(import: &Fmi2Import, speed: f64, comm: f64, tol: f64) -> (State, u64, u64) {
    let name = support::unique_name("bench");
    let mut inst = import.instantiate_cs(&name, false, false).unwrap();
    inst.set_debug_logging(true, &["logStatistics"]).unwrap();
    inst.setup_experiment(Some(tol), 0.0, Some(STOP)).unwrap();
    inst.set_real(&[RealVar::V.vr()], &[speed]).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let vrs = [RealVar::psi.vr(), RealVar::Omega.vr(), RealVar::qL.vr()];
    let mut x = [0.0; 3];
    // As a master does: a step, then the outputs it connects.
    for w in comm_points(comm).windows(2) {
        inst.do_step(w[0], w[1] - w[0], true).unwrap();
        inst.get_real(&vrs, &mut x).unwrap();
    }
    inst.terminate().unwrap();
    let log = support::fmi2::take_messages(&name);
    let stats = log
        .iter()
        .map(|(_, m)| m)
        .find(|m| m.starts_with("statistics"))
        .expect("logStatistics line");
    let number_before = |what: &str| -> u64 {
        let head = &stats[..stats.find(what).expect("field in the statistics line")];
        head.split_whitespace().last().unwrap().parse().unwrap()
    };
    (
        State::from(x),
        number_before(" right-hand-side"),
        number_before(" events"),
    )
}

fn rlib_run(speed: f64, comm: f64, tol: f64) -> (State, u64, u64) {
    let mut sim = Simulation::new(Parameters::default(), speed, start_state(), 0.0, tol);
    for t in comm_points(comm).into_iter().skip(1) {
        sim.advance_to(t, |_| false).unwrap();
        black_box(sim.outputs());
    }
    (*sim.state(), sim.stats().rhs_evals, sim.event_count())
}

/// Forward Euler at a fixed `h` inside each communication step, the region switched when the sign check at
/// the end of an Euler step sees a crossing (no location), as the Reference FMUs' co-simulation wrapper does.
fn euler_run(speed: f64, comm: f64, h: f64) -> (State, u64, u64) {
    let dynamics = Dynamics::new(Parameters::default());
    let qc = dynamics.tyre.q_crit;
    let (mut x, mut t) = (start_state(), 0.0);
    let mut region = Region::of(x[QL], qc);
    let (mut evals, mut events) = (0, 0);
    for target in comm_points(comm).into_iter().skip(1) {
        while t < target - 1e-12 * target {
            let step = h.min(target - t);
            x += dynamics.rhs(region, speed, &x) * step;
            evals += 1;
            t += step;
            let now = Region::of(x[QL], qc);
            if now != region {
                (region, events) = (now, events + 1);
            }
        }
        black_box(switching_functions(x[QL], qc));
    }
    (x, evals, events)
}

/// Mean cost of a fmi2DoStep whose end lies inside the current internal step (served from the dense output),
/// through rust-fmi, and of one right-hand-side evaluation.
fn micro_costs(import: &Fmi2Import) -> (f64, f64, u64) {
    let mut inst = import
        .instantiate_cs(&support::unique_name("micro"), false, false)
        .unwrap();
    inst.setup_experiment(Some(1e-8), 0.0, Some(STOP)).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    // Warm up to a point where internal steps are some milliseconds long.
    inst.do_step(0.0, 1.0, true).unwrap();
    let n = 200_000;
    let h = 1e-9;
    let start = Instant::now();
    let mut t = 1.0;
    for _ in 0..n {
        inst.do_step(t, h, true).unwrap();
        t += h;
    }
    let per_step = start.elapsed().as_secs_f64() / n as f64;
    let dynamics = Dynamics::new(Parameters::default());
    let mut x = State::new(0.05, 0.3, 0.01);
    let m = 10_000_000;
    let start = Instant::now();
    for _ in 0..m {
        x = black_box(x) + dynamics.rhs(Region::AdhesionPos, 1.0, &black_box(x)) * 1e-300;
    }
    black_box(x);
    (per_step, start.elapsed().as_secs_f64() / m as f64, n)
}

fn json_state(x: &State) -> String {
    format!("[{:e}, {:e}, {:e}]", x[0], x[1], x[2])
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (fmu, out) = match args.as_slice() {
        [fmu, out, ..] => (fmu, out),
        _ => return Err("usage: bench <CasterWheel.fmu> <out.json> [repeats]".to_owned()),
    };
    let import = support::fmi2::import(fmu.as_ref())?;
    if args.get(1).map(String::as_str) == Some("--profile") {
        // For `valgrind --tool=callgrind`: only the C-ABI run at 1 ms steps, V = 1.6 m/s, tol 1e-10.
        for _ in 0..20 {
            black_box(fmu_run(&import, 1.6, 1e-3, 1e-10));
        }
        return Ok(());
    }
    let repeats: usize = args.get(2).and_then(|r| r.parse().ok()).unwrap_or(21);
    // Warm up (page cache, CPU frequency) before anything is timed.
    for _ in 0..50 {
        black_box(fmu_run(&import, 1.0, 1e-3, 1e-8));
    }
    let mut records = Vec::new();
    let mut references = String::new();
    for speed in SPEEDS {
        // Richardson's extrapolation of RK4 (the h⁴ term cancels), checked against the same at twice the step.
        let [coarse, mid, fine] = [4e-5, 2e-5, 1e-5].map(|h| rk4_with_events(speed, h));
        let x = fine + (fine - mid) / 15.0;
        let check = mid + (mid - coarse) / 15.0;
        eprintln!(
            "reference V = {speed}: {x:?} (at twice the steps it differs by {:e})",
            (x - check).amax()
        );
        let _ = write!(
            references,
            "{}\"{speed}\": {{\"state\": {}, \"uncertainty\": {:e}}}",
            if references.is_empty() { "" } else { ", " },
            json_state(&x),
            (x - check).amax()
        );
        for comm in COMM_STEPS {
            let mut record =
                |contender: String, tol: Option<f64>, measured: (f64, (State, u64, u64))| {
                    let (wall, (final_state, rhs_evals, events)) = measured;
                    records.push(Record {
                        contender,
                        speed,
                        comm_step: comm,
                        tol,
                        wall,
                        rhs_evals,
                        events,
                        final_state,
                    });
                };
            for tol in TOLERANCES {
                record(
                    "FMU via C ABI (Rust)".into(),
                    Some(tol),
                    timed(repeats, || fmu_run(&import, speed, comm, tol)),
                );
                record(
                    "rlib (Rust)".into(),
                    Some(tol),
                    timed(repeats, || rlib_run(speed, comm, tol)),
                );
            }
            for h in [1e-3, 1e-4].into_iter().filter(|&h| comm >= h) {
                let contender = format!("forward Euler co-sim h={h:e}");
                record(
                    contender,
                    None,
                    timed(repeats, || euler_run(speed, comm, h)),
                );
            }
        }
    }
    let (no_step, rhs_cost, n) = micro_costs(&import);
    eprintln!(
        "DoStep without a new internal step: {:.0} ns ({n} calls); one rhs evaluation: {:.1} ns",
        no_step * 1e9,
        rhs_cost * 1e9
    );

    let mut json = String::from("{\n  \"references\": {");
    json.push_str(&references);
    let _ = writeln!(
        json,
        "}},\n  \"do_step_without_new_internal_step_s\": {no_step:e},\n  \"rhs_evaluation_s\": {rhs_cost:e},\n  \"records\": [\n"
    );
    for (i, r) in records.iter().enumerate() {
        let _ = write!(
            json,
            "    {{\"contender\": \"{}\", \"speed\": {}, \"comm_step\": {}, \"tol\": {}, \"wall_s\": {:e}, \"rhs_evals\": {}, \"events\": {}, \"final_state\": {}}}{}",
            r.contender,
            r.speed,
            r.comm_step,
            r.tol.map_or("null".to_owned(), |t| format!("{t:e}")),
            r.wall,
            r.rhs_evals,
            r.events,
            json_state(&r.final_state),
            if i + 1 < records.len() { "," } else { "" }
        );
    }
    json.push_str("  ]\n}\n");
    std::fs::write(out, json).map_err(|e| format!("{out}: {e}"))?;
    Ok(())
}

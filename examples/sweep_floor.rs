//! The floor a shimmy map is measured against: the same runs as the sweep's settled points, made through the
//! packaged FMU's C ABI alone on one core, no Python and no Dask. Each run is what a master that samples ψ itself
//! would make: fmi2Reset, the point's parameters, initialization, then 10 ms communication steps from 0 to the
//! point's `t_end` with an fmi2GetReal of ψ after each. It prints that time beside the sum of the workers' own
//! per-point times in the map (`run_s` + `overhead_s`: steps, reset, parameters and initialization) and their
//! ratio (docs/sweeps.md, "What a map costs").
//!
//! Usage: `sweep_floor <shimmy_map.csv>` (`cargo xtask sweep` runs it after the map).

#[path = "../tests/support/mod.rs"]
mod support;

use std::time::Instant;

use caster_wheel::variables::RealVar;
use support::fmi2::raw::Inst;

/// The floor's communication step, s.
const STEP: f64 = 0.01;

/// One settled point of the map: its parameters (value references and values), its `t_end` and what the
/// worker spent on it.
struct Run {
    parameters: Vec<(u32, f64)>,
    t_end: f64,
    worker_s: f64,
}

/// The fields of one CSV line as Python's `csv` writes them: quoted where they hold a comma or a quote.
fn fields(line: &str) -> Vec<String> {
    let mut out = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                chars.next();
                out.last_mut().unwrap().push('"');
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(String::new()),
            _ => out.last_mut().unwrap().push(c),
        }
    }
    out
}

fn settled_runs(csv: &str) -> Result<Vec<Run>, String> {
    let mut lines = csv.lines();
    let header = fields(lines.next().ok_or("the map is empty")?);
    let column = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or(format!("the map has no column {name}"))
    };
    // The point's parameters are the columns before the results, which start with max_psi.
    let results = column("max_psi")?;
    let vrs = header[..results]
        .iter()
        .map(|name| {
            RealVar::ALL
                .iter()
                .find(|v| v.name() == name)
                .map(|v| v.vr())
                .ok_or(format!("the map's column {name} is no variable of the FMU"))
        })
        .collect::<Result<Vec<u32>, String>>()?;
    let (status, settled, t_end) = (column("status")?, column("settled")?, column("t_end")?);
    let (run_s, overhead_s) = (column("run_s")?, column("overhead_s")?);
    let mut runs = Vec::new();
    for (n, line) in lines.enumerate() {
        let f = fields(line);
        let number = |i: usize| {
            f.get(i).and_then(|s| s.parse::<f64>().ok()).ok_or(format!(
                "line {}: column {} is not a number",
                n + 2,
                header[i]
            ))
        };
        if f.get(status).map(String::as_str) != Some("ok")
            || f.get(settled).map(String::as_str) != Some("True")
        {
            continue;
        }
        let parameters = (0..results)
            .map(|i| Ok((vrs[i], number(i)?)))
            .collect::<Result<Vec<_>, String>>()?;
        runs.push(Run {
            parameters,
            t_end: number(t_end)?,
            worker_s: number(run_s)? + number(overhead_s)?,
        });
    }
    Ok(runs)
}

/// The runs through the C ABI, one after another on one instance; the seconds they took.
fn floor(runs: &[Run]) -> Result<f64, String> {
    let inst = Inst::new(false);
    let psi = [RealVar::psi.vr()];
    let started = Instant::now();
    let mut sum = 0.0;
    for (i, run) in runs.iter().enumerate() {
        let fail = |what: &str| format!("run {i}: {what} failed");
        if i > 0 && inst.reset() != 0 {
            return Err(fail("fmi2Reset"));
        }
        let (vrs, values): (Vec<u32>, Vec<f64>) = run.parameters.iter().copied().unzip();
        if inst.set_real(&vrs, &values) != 0
            || inst.setup(None) != 0
            || inst.enter_init() != 0
            || inst.exit_init() != 0
        {
            return Err(fail("initialization"));
        }
        let steps = (run.t_end / STEP).round() as u64;
        for k in 0..steps {
            let t = k as f64 * STEP;
            if inst.do_step(t, (k + 1) as f64 * STEP - t) != 0 {
                return Err(fail(&format!("fmi2DoStep at t = {t}")));
            }
            sum += inst.get_real(&psi).1[0];
        }
        inst.terminate();
    }
    let seconds = started.elapsed().as_secs_f64();
    // The sum of ψ keeps the reads from being optimized away.
    std::hint::black_box(sum);
    Ok(seconds)
}

fn main() -> Result<(), String> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: sweep_floor <shimmy_map.csv>")?;
    let csv = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
    let runs = settled_runs(&csv)?;
    let simulated: f64 = runs.iter().map(|r| r.t_end).sum();
    let workers: f64 = runs.iter().map(|r| r.worker_s).sum();
    let floor = floor(&runs)?;
    println!(
        "floor: {} settled runs, {simulated:.0} s simulated, {floor:.2} s through the C ABI on one core \
         (10 ms steps, psi read after each)",
        runs.len()
    );
    println!(
        "workers: {workers:.2} s for the same runs (steps, reset, parameters and initialization), {:.2}x the floor",
        workers / floor
    );
    Ok(())
}

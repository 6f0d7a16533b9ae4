//! `cargo xtask bench`'s case of inputs that change at every communication step (docs/performance.md): the
//! default parameters from psi = 0.01 rad for 10 s, at 1 ms and 0.1 ms steps, with
//! - V held at 1 m/s (set once);
//! - V = 1 + 0.1 sin t_k set at every communication point t_k, held over the step;
//! - the same with its derivative 0.1 cos t_k (`fmi2SetRealInputDerivatives`), so that V ramps within the step;
//! - and with the brush tyre (`tyre_input` = 1) at V = 1 m/s, its load F_z held at 180 N, F_z = 180 + 20 sin t_k N
//!   set at every communication point, and the same with its derivative 20 cos t_k, so that the tyre follows the
//!   load within the step (docs/load.md, "The load inside a step").
//!
//! Each runs through the FMU's C ABI (fmi2SetReal, fmi2SetRealInputDerivatives, fmi2DoStep) and through the rlib
//! (`Simulation::set_carrier`, `advance_to`), the floor. The error is the largest state difference over the run
//! from the rlib at tolerance 1e-13 with the same inputs.
//!
//! Usage: `bench_inputs <CasterWheel.fmu> <out.json> [repeats]`, or `bench_inputs <CasterWheel.fmu> --profile
//! <case> <fmu|rlib>` to run one case of one contender once under callgrind (`cargo xtask bench` counts its
//! instructions per step).

#[path = "../tests/support/mod.rs"]
mod support;

use std::fmt::Write as _;
use std::hint::black_box;
use std::time::Instant;

use caster_wheel::dynamics::Dynamics;
use caster_wheel::dynamics::{Carrier, State};
use caster_wheel::params::{Settings, TyreInput};
use caster_wheel::simulation::{LoadRamp, Simulation};
use caster_wheel::variables::{start_state, IntegerVar, RealVar};
use fmi_sys::fmi2::fmi2Status_fmi2OK;
use support::fmi2::raw::Inst;

const STOP: f64 = 10.0;

/// How the master sets V, or the brush tyre's load F_z.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Inputs {
    Held,
    Changed,
    Ramping,
    LoadHeld,
    LoadChanged,
    LoadRamping,
}

impl Inputs {
    const ALL: [Inputs; 6] = [
        Inputs::Held,
        Inputs::Changed,
        Inputs::Ramping,
        Inputs::LoadHeld,
        Inputs::LoadChanged,
        Inputs::LoadRamping,
    ];

    fn name(self) -> &'static str {
        match self {
            Inputs::Held => "held",
            Inputs::Changed => "changed at every step",
            Inputs::Ramping => "changed, with derivative",
            Inputs::LoadHeld => "brush, F_z held",
            Inputs::LoadChanged => "brush, F_z changed",
            Inputs::LoadRamping => "brush, F_z with derivative",
        }
    }

    /// The variable set, its value and its rate at the communication point t, if the master sets them there.
    fn at(self, t: f64) -> Option<(RealVar, f64, f64)> {
        match self {
            Inputs::Held | Inputs::LoadHeld => None,
            Inputs::Changed => Some((RealVar::V, 1.0 + 0.1 * t.sin(), 0.0)),
            Inputs::Ramping => Some((RealVar::V, 1.0 + 0.1 * t.sin(), 0.1 * t.cos())),
            Inputs::LoadChanged => Some((RealVar::F_z, 180.0 + 20.0 * t.sin(), 0.0)),
            Inputs::LoadRamping => Some((RealVar::F_z, 180.0 + 20.0 * t.sin(), 20.0 * t.cos())),
        }
    }

    /// Whether the tyre is the brush tyre, which follows its load.
    fn brush(self) -> bool {
        matches!(
            self,
            Inputs::LoadHeld | Inputs::LoadChanged | Inputs::LoadRamping
        )
    }

    /// The settings of the run.
    fn settings(self) -> Settings {
        match self.brush() {
            true => Settings {
                tyre_input: TyreInput::Brush,
                ..Settings::default()
            },
            false => Settings::default(),
        }
    }
}

/// One case: inputs, communication step.
#[derive(Clone, Copy, Debug)]
struct Case {
    inputs: Inputs,
    step: f64,
}

fn cases() -> Vec<Case> {
    [1e-3, 1e-4]
        .into_iter()
        .flat_map(|step| Inputs::ALL.map(|inputs| Case { inputs, step }))
        .collect()
}

fn steps(case: Case) -> usize {
    (STOP / case.step).round() as usize
}

/// Through the C ABI; returns the final state.
fn fmu_run(case: Case) -> State {
    let inst = Inst::new(false);
    if case.inputs.brush() {
        let status = inst.set_integer(&[IntegerVar::tyre_input.vr()], &[1]);
        assert_eq!(status, fmi2Status_fmi2OK);
    }
    assert_eq!(inst.setup(None), fmi2Status_fmi2OK);
    assert_eq!(inst.enter_init(), fmi2Status_fmi2OK);
    assert_eq!(inst.exit_init(), fmi2Status_fmi2OK);
    for k in 0..steps(case) {
        let t = k as f64 * case.step;
        if let Some((var, value, rate)) = case.inputs.at(t) {
            assert_eq!(inst.set_real(&[var.vr()], &[value]), fmi2Status_fmi2OK);
            if rate != 0.0 {
                let status = inst.set_input_derivatives(&[var.vr()], &[rate]);
                assert_eq!(status, fmi2Status_fmi2OK);
            }
        }
        let next = (k + 1) as f64 * case.step;
        assert_eq!(inst.do_step(t, next - t), fmi2Status_fmi2OK);
    }
    let states = [RealVar::psi.vr(), RealVar::Omega.vr(), RealVar::qL.vr()];
    State::from_column_slice(&inst.get_real(&states).1)
}

/// The rlib at tolerance `tol`; the states at every communication point.
fn rlib_run(case: Case, tol: f64) -> Vec<State> {
    let settings = case.inputs.settings();
    let mut sim = Simulation::new(settings.resolved(), 1.0, start_state(), 0.0, tol);
    let mut states = Vec::with_capacity(steps(case));
    for k in 0..steps(case) {
        let t = k as f64 * case.step;
        match case.inputs.at(t) {
            Some((RealVar::F_z, load, rate)) if rate != 0.0 => {
                sim.ramp_load(LoadRamp::new(settings, load, rate, t))
            }
            Some((RealVar::F_z, load, _)) => {
                sim.set_dynamics(Dynamics::new(settings.resolved_at(load).params))
            }
            Some((_, speed, rate)) => sim.set_carrier(Carrier::towed(speed), Carrier::towed(rate)),
            None => {}
        }
        sim.advance_to((k + 1) as f64 * case.step, |_| false)
            .unwrap();
        states.push(*sim.state());
    }
    states
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// The median wall time per communication step of `repeats` runs, interleaved with the other contender's so that
/// a slow spell of the shared machine hits both alike.
fn per_step(case: Case, repeats: usize) -> (f64, f64) {
    let (mut fmu, mut rlib) = (Vec::new(), Vec::new());
    for _ in 0..repeats {
        let start = Instant::now();
        black_box(fmu_run(case));
        fmu.push(start.elapsed().as_secs_f64());
        let start = Instant::now();
        black_box(rlib_run(case, 1e-9));
        rlib.push(start.elapsed().as_secs_f64());
    }
    let n = steps(case) as f64;
    (median(fmu) / n, median(rlib) / n)
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(fmu) = args.first() {
        // The C-ABI runs load the FMU the support code finds there.
        std::env::set_var("CASTER_WHEEL_FMU", fmu);
    }
    if let [_, flag, name, contender] = args.as_slice() {
        if flag == "--profile" {
            let case = cases()
                .into_iter()
                .find(|c| format!("{}@{:e}", c.inputs.name(), c.step) == *name)
                .ok_or_else(|| format!("no case {name}"))?;
            match contender.as_str() {
                "fmu" => drop(black_box(fmu_run(case))),
                "rlib" => drop(black_box(rlib_run(case, 1e-9))),
                _ => return Err(format!("no contender {contender}: fmu or rlib")),
            }
            return Ok(());
        }
    }
    let [_, out, rest @ ..] = args.as_slice() else {
        return Err("usage: bench_inputs <CasterWheel.fmu> <out.json> [repeats]".to_owned());
    };
    let repeats: usize = rest.first().and_then(|r| r.parse().ok()).unwrap_or(11);
    let mut json = String::from("[\n");
    println!(
        "inputs that change at every step: 10 s from psi = 0.01, wall time per communication step (median of {repeats})"
    );
    println!(
        "{:<28} {:>8} {:>12} {:>12} {:>14}",
        "inputs", "step", "FMU (ns)", "rlib (ns)", "error (rad)"
    );
    for (i, case) in cases().into_iter().enumerate() {
        let (fmu, rlib) = per_step(case, repeats);
        let (got, tight) = (rlib_run(case, 1e-9), rlib_run(case, 1e-13));
        let error = got
            .iter()
            .zip(&tight)
            .map(|(a, b)| (a - b).amax())
            .fold(0.0, f64::max);
        println!(
            "{:<28} {:>8.0e} {:>12.1} {:>12.1} {:>14.2e}",
            case.inputs.name(),
            case.step,
            fmu * 1e9,
            rlib * 1e9,
            error
        );
        let _ = writeln!(
            json,
            "  {{\"case\": \"{}@{:e}\", \"inputs\": \"{}\", \"step\": {:e}, \"fmu_s_per_step\": {fmu:e}, \
             \"rlib_s_per_step\": {rlib:e}, \"error\": {error:e}}}{}",
            case.inputs.name(),
            case.step,
            case.inputs.name(),
            case.step,
            if i + 1 < cases().len() { "," } else { "" }
        );
    }
    json.push_str("]\n");
    std::fs::write(out, json).map_err(|e| format!("{out}: {e}"))
}

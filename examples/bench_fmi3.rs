//! `cargo xtask bench`'s comparison of the two front ends: the same run through the FMI 2.0 FMU and the FMI 3.0
//! FMU (the same library), 10 s at 1 ms steps from psi = 0.1 rad with an fmi*GetFloat64/GetReal of the states at
//! every point, and through the FMI 3.0 FMU with Event Mode and early return (each event handled with
//! EnterEventMode, UpdateDiscreteStates and EnterStepMode). The rounds alternate, and each contender's best round
//! counts; the figures are wall time per communication point, and the ratios against FMI 2.0 in the same run.
//!
//! Usage: `bench_fmi3 <CasterWheel.fmu> <out.json> [rounds]` (the FMI 3.0 FMU is `fmi3/CasterWheel.fmu` in
//! `target/fmu`).

#[path = "../tests/support/mod.rs"]
mod support;

use std::hint::black_box;
use std::time::Instant;

use caster_wheel::variables::RealVar;
use fmi_sys::fmi2::fmi2Status_fmi2OK;
use support::fmi2::raw::Inst;
use support::fmi3::{CsOptions, Fmu, OK};

const STOP: f64 = 10.0;
const H: f64 = 1e-3;
const STATES: [RealVar; 3] = [RealVar::psi, RealVar::Omega, RealVar::qL];

/// The FMI 2.0 run: seconds per point, and the final states.
fn fmi2() -> (f64, Vec<f64>) {
    let inst = Inst::new(false);
    assert_eq!(inst.setup(Some(STOP)), fmi2Status_fmi2OK);
    assert_eq!(inst.enter_init(), fmi2Status_fmi2OK);
    assert_eq!(
        inst.set_real(&[RealVar::psi.vr()], &[0.1]),
        fmi2Status_fmi2OK
    );
    assert_eq!(inst.exit_init(), fmi2Status_fmi2OK);
    let vrs = STATES.map(RealVar::vr);
    let n = (STOP / H).round() as usize;
    let started = Instant::now();
    let mut x = Vec::new();
    for k in 0..n {
        assert_eq!(inst.do_step(k as f64 * H, H), fmi2Status_fmi2OK);
        x = black_box(inst.get_real(&vrs).1);
    }
    (started.elapsed().as_secs_f64() / n as f64, x)
}

/// The FMI 3.0 run, with or without Event Mode: seconds per point (early returns included), the final states
/// and the number of early returns.
fn fmi3(event_mode: bool) -> (f64, Vec<f64>, usize) {
    let fmu = Fmu::co_simulation(CsOptions {
        event_mode,
        early_return: event_mode,
        request_return: false,
    });
    // The harness's instances log every call (logAll); the FMI 2.0 instance here logs nothing but errors.
    // SAFETY: a live instance; no categories.
    let status = unsafe {
        support::fmi3::lib().fmi3SetDebugLogging(fmu.instance, false, 0, std::ptr::null())
    };
    assert_eq!(status, OK);
    fmu.init(&[(RealVar::psi, 0.1)], STOP);
    if event_mode {
        fmu.leave_event_mode();
    }
    let vrs = STATES.map(RealVar::vr);
    let n = (STOP / H).round() as usize;
    let (mut t, mut k, mut returns, mut points) = (0.0, 1, 0, 0);
    let started = Instant::now();
    let mut x = Vec::new();
    while k <= n {
        let target = k as f64 * H;
        let (status, event, _, _, last) = fmu.step(t, target - t);
        assert_eq!(status, OK);
        x = black_box(fmu.get(&vrs));
        points += 1;
        if event {
            fmu.handle_event();
            returns += 1;
        } else {
            k += 1;
        }
        t = last;
    }
    (started.elapsed().as_secs_f64() / points as f64, x, returns)
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [fmu, out, rest @ ..] = args.as_slice() else {
        return Err("usage: bench_fmi3 <CasterWheel.fmu> <out.json> [rounds]".to_owned());
    };
    std::env::set_var("CASTER_WHEEL_FMU", fmu);
    let rounds: usize = rest.first().and_then(|r| r.parse().ok()).unwrap_or(11);
    let (mut best2, mut best3, mut best3e) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut returns = 0;
    for _ in 0..rounds {
        let (a, x2) = fmi2();
        let (b, x3, _) = fmi3(false);
        let (c, x3e, r) = fmi3(true);
        assert_eq!(
            x2, x3,
            "the FMI 3.0 run without Event Mode equals FMI 2.0's bit for bit"
        );
        let worst = x2
            .iter()
            .zip(&x3e)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 1e-12,
            "with Event Mode the states differ by {worst:e}"
        );
        (best2, best3, best3e, returns) = (best2.min(a), best3.min(b), best3e.min(c), r);
    }
    println!("the two front ends: 10 s at 1 ms from psi = 0.1, a step and a read of the states per point (best of {rounds})");
    println!(
        "  FMI 2.0                        {:>7.1} ns a point",
        best2 * 1e9
    );
    println!(
        "  FMI 3.0                        {:>7.1} ns a point ({:.2}x FMI 2.0)",
        best3 * 1e9,
        best3 / best2
    );
    println!(
        "  FMI 3.0, Event Mode            {:>7.1} ns a point ({:.2}x FMI 2.0; {returns} early returns among {} points)",
        best3e * 1e9,
        best3e / best2,
        (STOP / H).round() as usize + returns
    );
    let json = format!(
        "{{\"fmi2_ns\": {:.2}, \"fmi3_ns\": {:.2}, \"fmi3_event_mode_ns\": {:.2}, \"early_returns\": {returns}}}\n",
        best2 * 1e9,
        best3 * 1e9,
        best3e * 1e9
    );
    std::fs::write(out, json).map_err(|e| format!("{out}: {e}"))
}

//! The trolley with two casters (docs/coupling.md, "The trolley"): what the libcosim tests compare with, and the
//! figures of the docs.
//!
//! Usage: `trolley OUT_DIR [--reference]` (after `cargo xtask bundle`). Writes into OUT_DIR:
//! - trolley-reference.json: psi_1, psi_2 and theta at 3 s from the monolithic model and from the own master
//!   (Jacobi, held, the loop delayed, 1 ms) for the bundled system (both casters from psi = 0.01 rad);
//!
//! and unless `--reference`:
//! - trolley_limit_cycles.csv: the monolithic model at V = 1 m/s from psi_1 = 0.01 rad and from psi_1 = psi_2 =
//!   0.01 rad, every 10 ms to 240 s, with which cycle each ends on, in which phase, and when (printed);
//! - trolley_turn.csv: the same vehicle entering a turn of R = 10 m, with H's path;
//! - trolley_orders.csv: each scheme's error against the monolithic model at 4, 2 and 1 ms, straight and turning,
//!   as `tests/trolley_casters.rs` measures it;
//! - trolley_modes.csv: where each mode of the straight line changes stability, V from 0.05 to 4 m/s;
//! - trolley_loop.csv: the trolley's inertia about H below which the delayed loop diverges, by step and scheme
//!   (the closed form, `systems::trolley_casters::delayed_loop`);
//!
//! printing each table too. `analysis/trolley_plots.py` draws the figures.

#[path = "../tests/support/mod.rs"]
mod support;

use std::fmt::Write as _;

use caster_wheel::params::Parameters;
use fmi_master::Options;
use support::trolley::{cosimulate, monolithic, system, ORDER_STEPS, SCHEMES, STRAIGHT, TURN};
use systems::trolley_casters::delayed_loop::{DelayedLoop, Exchange};
use systems::trolley_casters::{caster, ModeKind, Rig, TrolleyCasters, TrolleyState, Tug, THETA};
use systems::PiecewiseSystem;

const T_END: f64 = 3.0;

/// The monolithic run from (psi_1, psi_2) at the times `at` behind `tug`.
fn run(psi: (f64, f64), tug: Tug, at: &[f64]) -> Result<Vec<TrolleyState>, String> {
    let model = TrolleyCasters::new(Parameters::default(), Rig::default().body, tug);
    let mut z0 = TrolleyState::zeros();
    z0[caster(0)] = psi.0;
    z0[caster(1)] = psi.1;
    model.solve(z0, at, 1e-10).map_err(|e| format!("{e:?}"))
}

/// Over each second: max |psi_1|, max |psi_1 + psi_2| / 2 and max |psi_1 − psi_2| / 2 (the in-phase and the
/// anti-phase parts), max |theta|.
fn envelopes(at: &[f64], run: &[TrolleyState]) -> Vec<(f64, [f64; 4])> {
    let seconds = at.last().copied().unwrap_or(0.0).floor() as usize;
    let mut out = vec![[0.0f64; 4]; seconds];
    for (t, z) in at.iter().zip(run) {
        let Some(m) = out.get_mut(*t as usize) else {
            continue;
        };
        let (a, b) = (z[caster(0)], z[caster(1)]);
        for (k, v) in [a, 0.5 * (a + b), 0.5 * (a - b), z[THETA]]
            .into_iter()
            .enumerate()
        {
            m[k] = m[k].max(v.abs());
        }
    }
    out.into_iter()
        .enumerate()
        .map(|(s, m)| (s as f64, m))
        .collect()
}

fn main() -> Result<(), String> {
    let out = std::env::args()
        .nth(1)
        .ok_or("usage: trolley OUT_DIR [--reference]")?;
    let reference_only = std::env::args().any(|a| a == "--reference");
    let out = std::path::PathBuf::from(out);
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    // The bundled system as it is: both casters from the FMU's psi = 0.01 rad.
    let mono = monolithic(STRAIGHT, 0.01, T_END);
    let own = cosimulate(&system(STRAIGHT, 0.01), Options::default(), 1e-3, T_END)
        .map_err(|e| e.to_string())?;
    let list = |v: [f64; 3]| format!("[{:e}, {:e}, {:e}]", v[0], v[1], v[2]);
    let json = format!(
        "{{\"t\": {T_END:e}, \"compared\": [\"caster_1.psi\", \"caster_2.psi\", \"trolley.theta\"],\n \
         \"monolithic\": {},\n \"own_jacobi_held_1ms\": {}}}\n",
        list(mono),
        list(own)
    );
    let path = out.join("trolley-reference.json");
    std::fs::write(&path, json).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    // What a 10 s run of the three FMUs costs in the own master (Jacobi, held, 1 ms), best of 3.
    let cost = (0..3)
        .map(|_| {
            let started = std::time::Instant::now();
            cosimulate(&system(STRAIGHT, 0.01), Options::default(), 1e-3, 10.0)
                .map(|_| started.elapsed().as_secs_f64())
        })
        .collect::<Result<Vec<f64>, _>>()
        .map_err(|e| e.to_string())?
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    println!(
        "a 10 s run in the own master (Jacobi, held, 1 ms): {:.0} ms",
        cost * 1e3
    );
    modes(&out)?;
    if !reference_only {
        limit_cycles(&out)?;
        turn(&out)?;
        delayed_loop(&out)?;
        orders(&out)?;
    }
    Ok(())
}

/// Where each mode of the straight line changes stability, V from 0.05 to 4 m/s.
fn modes(out: &std::path::Path) -> Result<(), String> {
    println!("the straight line's modes change stability at (V from 0.05 to 4 m/s):");
    let mut csv = String::from("mode,speed,frequency,unstable_above\n");
    for b in TrolleyCasters::straight(1.0).mode_boundaries(0.05, 4.0, 400) {
        let kind = match b.kind {
            ModeKind::Trolley => "the trolley",
            ModeKind::InPhase => "the casters in phase",
            ModeKind::AntiPhase => "the casters in anti-phase",
        };
        let above = if b.unstable_above {
            "unstable"
        } else {
            "stable"
        };
        println!(
            "  V = {:.5} m/s, {kind}, {:.4} rad/s: {above} above",
            b.speed, b.frequency
        );
        let _ = writeln!(
            csv,
            "{kind},{},{},{}",
            b.speed, b.frequency, b.unstable_above
        );
    }
    write(out, "trolley_modes.csv", &csv)
}

/// The delayed loop's limit in the trolley's inertia about H, by step and scheme, at V = 1 m/s.
fn delayed_loop(out: &std::path::Path) -> Result<(), String> {
    let model = TrolleyCasters::straight(1.0);
    let lp = DelayedLoop::straight(&model);
    println!(
        "the delayed loop (I_H = {:.1} kg m2, the casters' {:.2} kg m2 through it, the axle's {:.0} N m s/rad): \
         the trolley must be heavier about H than",
        lp.inertia, lp.loop_inertia, lp.damping
    );
    let mut csv = String::from("scheme,h,limit_inertia,default_modulus\n");
    for h in [1e-3, 5e-4, 2e-4, 1e-4, 1e-5] {
        for (name, exchange) in [
            ("Jacobi", Exchange::Jacobi),
            (
                "Gauss-Seidel, the trolley first",
                Exchange::GaussSeidelTrolleyFirst,
            ),
        ] {
            let limit = lp.limit(h, exchange);
            let modulus = lp.modulus(h, exchange);
            println!(
                "  h = {h:e} s, {name}: {} (the default trolley's loop modulus {modulus:.4} per step)",
                limit.map_or("any inertia".to_owned(), |l| format!("{l:.3} kg m2"))
            );
            let _ = writeln!(
                csv,
                "{name},{h:e},{},{modulus}",
                limit.map_or("".to_owned(), |l| l.to_string())
            );
        }
    }
    write(out, "trolley_loop.csv", &csv)
}

/// Each scheme's errors and orders against the monolithic model, straight and turning.
fn orders(out: &std::path::Path) -> Result<(), String> {
    println!("the co-simulation's errors at 3 s (rad) and orders:");
    let mut csv = String::from("scheme,path,h,error,order\n");
    for (name, options) in SCHEMES {
        for (path, turn) in [("straight", STRAIGHT), ("turn", TURN)] {
            let (errors, orders) = support::trolley::orders(options, turn);
            let shown: Vec<String> = errors.iter().map(|e| format!("{e:.2e}")).collect();
            println!(
                "  {name}, {path}: {}, orders {orders:.2?}",
                shown.join(", ")
            );
            for (k, (h, e)) in ORDER_STEPS.iter().zip(&errors).enumerate() {
                let order = k
                    .checked_sub(1)
                    .map_or(String::new(), |j| orders[j].to_string());
                let _ = writeln!(csv, "{name},{path},{h:e},{e:e},{order}");
            }
        }
    }
    write(out, "trolley_orders.csv", &csv)
}

/// Where the two starts end at V = 1 m/s, and when: the in-phase or the anti-phase part of the casters' motion
/// stays below 1e-3 of the other from then on.
fn limit_cycles(out: &std::path::Path) -> Result<(), String> {
    let at: Vec<f64> = (0..=24_000).map(|k| k as f64 * 1e-2).collect();
    let mut csv = String::from("start,t,psi_1,psi_2,theta\n");
    for (name, psi) in [("psi_1", (0.01, 0.0)), ("both", (0.01, 0.01))] {
        let run = run(psi, STRAIGHT, &at)?;
        for (t, z) in at.iter().zip(&run) {
            let _ = writeln!(
                csv,
                "{name},{t},{:e},{:e},{:e}",
                z[caster(0)],
                z[caster(1)],
                z[THETA]
            );
        }
        let env = envelopes(&at, &run);
        let (_, last) = env.last().copied().ok_or("no run")?;
        let anti = last[2] > last[1];
        let settled = env
            .iter()
            .rev()
            .take_while(|(_, m)| {
                if anti {
                    m[1] < 1e-3 * m[2]
                } else {
                    m[2] < 1e-3 * m[1]
                }
            })
            .last()
            .map_or(f64::NAN, |(t, _)| *t);
        println!(
            "from {name} = 0.01 rad: ends on the {} limit cycle, |psi| = {:.5} rad, |theta| = {:.1e} rad; the {} \
             part below 1e-3 of it from t = {settled} s",
            if anti { "anti-phase" } else { "in-phase" },
            last[0],
            last[3],
            if anti { "in-phase" } else { "anti-phase" },
        );
        // How long the other motion dominated: seconds with the in-phase part above 0.1 rad and ten times the
        // anti-phase one.
        let in_phase_for = env
            .iter()
            .filter(|(_, m)| m[1] > 10.0 * m[2] && m[1] > 0.1)
            .count();
        let in_phase_amplitude = env
            .iter()
            .filter(|(_, m)| m[1] > 10.0 * m[2] && m[1] > 0.1)
            .map(|(_, m)| m[1])
            .fold(0.0, f64::max);
        println!(
            "  {in_phase_for} s of an in-phase motion above 0.1 rad and ten times the anti-phase part (at most \
             {in_phase_amplitude:.4} rad)"
        );
    }
    write(out, "trolley_limit_cycles.csv", &csv)
}

/// The vehicle entering a turn of R = 10 m from 2 s over 2 s, from psi_1 = psi_2 = 0.01: H's path, the trolley's
/// yaw and the casters'.
fn turn(out: &std::path::Path) -> Result<(), String> {
    let tug = Tug {
        curvature: 0.1,
        start: 2.0,
        ramp: 2.0,
        ..STRAIGHT
    };
    let at: Vec<f64> = (0..=3000).map(|k| k as f64 * 1e-2).collect();
    let run = run((0.01, 0.01), tug, &at)?;
    // H's position: the trapezoidal integral of its velocity on the 10 ms grid (its heading is closed-form).
    let (mut x, mut y) = (0.0, 0.0);
    let mut csv = String::from("t,x_H,y_H,theta,psi_1,psi_2\n");
    for (k, (t, z)) in at.iter().zip(&run).enumerate() {
        if k > 0 {
            let (a, b) = (tug.motion(at[k - 1])[0], tug.motion(*t)[0]);
            x += 0.5 * (t - at[k - 1]) * (a.x + b.x);
            y += 0.5 * (t - at[k - 1]) * (a.y + b.y);
        }
        let _ = writeln!(
            csv,
            "{t},{x:e},{y:e},{:e},{:e},{:e}",
            z[THETA],
            z[caster(0)],
            z[caster(1)]
        );
    }
    write(out, "trolley_turn.csv", &csv)
}

fn write(out: &std::path::Path, name: &str, text: &str) -> Result<(), String> {
    let path = out.join(name);
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

//! The trolley with two casters (docs/coupling.md, "The trolley"): what the libcosim tests compare with, and the
//! figures of the docs.
//!
//! Usage: `trolley OUT_DIR` (after `cargo xtask bundle`). Writes OUT_DIR/trolley-reference.json: psi_1, psi_2 and
//! theta at 3 s from the monolithic model and from the own master (Jacobi, held, the loop delayed, 1 ms) for the
//! bundled system (both casters from psi = 0.01 rad); prints the straight line's mode boundaries in V.

#[path = "../tests/support/mod.rs"]
mod support;

use caster_wheel::trolley::{ModeKind, TrolleyCasters};
use fmi_master::Options;
use support::trolley::{cosimulate, monolithic, system};

const T_END: f64 = 3.0;

fn main() -> Result<(), String> {
    let out = std::env::args().nth(1).ok_or("usage: trolley OUT_DIR")?;
    let out = std::path::PathBuf::from(out);
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    // The bundled system as it is: both casters from the FMU's psi = 0.01 rad.
    let mono = monolithic(None, 0.01, T_END);
    let own = cosimulate(&system(None, 0.01), Options::default(), 1e-3, T_END)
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
    println!("the straight line's modes change stability at (V from 0.05 to 4 m/s):");
    for b in TrolleyCasters::straight(1.0).mode_boundaries(0.05, 4.0, 400) {
        let kind = match b.kind {
            ModeKind::Trolley => "the trolley",
            ModeKind::InPhase => "the casters in phase",
            ModeKind::AntiPhase => "the casters in anti-phase",
        };
        println!(
            "  V = {:.5} m/s, {kind}, {:.4} rad/s: {} above",
            b.speed,
            b.frequency,
            if b.unstable_above {
                "unstable"
            } else {
                "stable"
            }
        );
    }
    Ok(())
}

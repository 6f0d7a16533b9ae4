//! What `cargo xtask sweep` draws and tests its map against, from the model itself:
//! - the oscillatory stability boundary of the straight line in the (V, l) plane with l_C = l, from the closed
//!   form (`caster_wheel::stability::hopf_boundary_in_caster_length`), at 2,001 caster lengths and the folds, as
//!   curves to draw;
//! - the limit cycle at given speeds with Table 1's l = 0.069 m, by shooting with Floquet multipliers
//!   (`caster_wheel::analysis::periodic::limit_cycle`, the branch of `cargo xtask analyse`).
//!
//! Usage: `sweep_reference <out.json> <l_min> <l_max> [V ...]`.

use std::fmt::Write as _;

use caster_wheel::analysis::periodic::limit_cycle;
use caster_wheel::params::Parameters;
use caster_wheel::stability::hopf_boundary_in_caster_length;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [out, l_min, l_max, speeds @ ..] = args.as_slice() else {
        return Err("usage: sweep_reference <out.json> <l_min> <l_max> [V ...]".to_owned());
    };
    let number = |s: &String| {
        s.parse::<f64>()
            .map_err(|_| format!("{s:?} is not a number"))
    };
    let (l_min, l_max) = (number(l_min)?, number(l_max)?);
    let p = Parameters::default();
    let boundary: Vec<String> = hopf_boundary_in_caster_length(&p, (l_min, l_max), 2001)
        .into_iter()
        .map(|(l, speeds)| {
            let speeds: Vec<String> = speeds.iter().map(|v| format!("{v:e}")).collect();
            format!("{{\"l\": {l:e}, \"V\": [{}]}}", speeds.join(", "))
        })
        .collect();
    let mut cycles = Vec::new();
    for v in speeds {
        let v = number(v)?;
        let orbit = limit_cycle(&p, v)?;
        cycles.push(format!(
            "{{\"V\": {v:e}, \"l\": {:e}, \"max_psi\": {:e}, \"period\": {:e}, \"stable\": {}}}",
            p.l,
            orbit.max_psi,
            orbit.period,
            orbit.is_stable()
        ));
    }
    let mut json = String::new();
    let _ = write!(
        json,
        "{{\"boundary\": [{}],\n \"limit_cycles\": [{}]}}\n",
        boundary.join(",\n  "),
        cycles.join(", ")
    );
    std::fs::write(out, json).map_err(|e| format!("{out}: {e}"))
}

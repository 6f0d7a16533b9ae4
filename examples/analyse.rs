//! `cargo xtask analyse`: the paper's analysis from the model, checked against simulations of the packaged FMU.
//! Writes `analysis.json` (hopf_points, limit_cycles, stability_chart and the data of every figure);
//! `analysis/plots.py` draws the figures from it.
//!
//! Usage: `analyse <CasterWheel.fmu> <out.json>`

#[path = "../tests/support/mod.rs"]
mod support;

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::io::Write as _;

use caster_wheel::analysis::galerkin::{exact_psi_amplitude, Cycle};
use caster_wheel::analysis::periodic::{continue_branch, settle, shoot, PeriodicOrbit};
use caster_wheel::analysis::{critical_real_part, hopf_points, HopfPoint};
use caster_wheel::dynamics::{OMEGA, PSI};
use caster_wheel::params::Parameters;
use caster_wheel::signal::oscillation;
use caster_wheel::stability::{
    hopf_boundary_in_caster_length, is_stable, static_boundary_caster_length,
};
use caster_wheel::variables::RealVar;
use fmi::fmi2::import::Fmi2Import;
use nalgebra::Vector3;
use support::fmi2::{Options, Steps};

fn list(xs: impl IntoIterator<Item = f64>) -> String {
    let items: Vec<String> = xs
        .into_iter()
        .map(|x| {
            if x.is_finite() {
                format!("{x:e}")
            } else {
                "null".into()
            }
        })
        .collect();
    format!("[{}]", items.join(", "))
}

fn progress(label: &str, done: usize, total: usize, note: &str) {
    let width = 30;
    let filled = done * width / total.max(1);
    eprint!(
        "\r{label} [{}{}] {done}/{total} {note}        ",
        "#".repeat(filled),
        " ".repeat(width - filled)
    );
    if done == total {
        eprintln!();
    }
    let _ = std::io::stderr().flush();
}

/// The branch of periodic orbits between the two boundaries, continued outwards from V = 1 m/s.
fn branch(p: &Parameters, hopf: &[HopfPoint]) -> Result<Vec<PeriodicOrbit>, String> {
    let (guess, period) = settle(p, 1.0, 60.0)?;
    let middle = shoot(p, 1.0, guess, period)?;
    let (lo, hi) = (hopf[0].speed, hopf[1].speed);
    // Finer towards the boundaries, where the amplitude changes fastest.
    let towards = |end: f64, n: usize| -> Vec<f64> {
        (1..=n)
            .map(|i| end + (1.0 - end) * (1.0 - i as f64 / n as f64).powi(2))
            .filter(|v| (v - end).abs() > 2e-4)
            .collect()
    };
    let (down, up) = (towards(lo, 40), towards(hi, 40));
    let total = down.len() + up.len();
    let mut done = 0;
    let mut tick = |o: &PeriodicOrbit| {
        done += 1;
        progress(
            "periodic orbits",
            done,
            total,
            &format!("V = {:.4} m/s", o.speed),
        );
    };
    let mut lower = continue_branch(p, &middle, &down, &mut tick);
    let upper = continue_branch(p, &middle, &up, &mut tick);
    progress("periodic orbits", total, total, "");
    lower.reverse();
    lower.push(middle);
    lower.extend(upper);
    Ok(lower)
}

/// Long FMU runs from a small disturbance, transient discarded: max|ψ| and the (ψ, Ω, qL) samples of the run.
fn fmu_amplitude(
    import: &Fmi2Import,
    v: f64,
    stop: f64,
) -> Result<(f64, support::fmi2::Trajectory), String> {
    let opts = Options {
        start_values: vec![(RealVar::V, v)],
        stop,
        steps: Steps::Fixed(5e-3),
        categories: vec![],
        ..Options::default()
    };
    let run = support::fmi2::simulate(import, &opts)?;
    let tail = run.time.len() * 3 / 4;
    let psi: Vec<f64> = run.values[tail..].iter().map(|r| r[0]).collect();
    let amplitude = oscillation(&run.time[tail..], &psi, 20).map_or(0.0, |o| o.amplitude);
    Ok((amplitude, run))
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [fmu, out] = args.as_slice() else {
        return Err("usage: analyse <CasterWheel.fmu> <out.json>".to_owned());
    };
    let import = support::fmi2::import(fmu.as_ref())?;
    let p = Parameters::default();
    let hopf = hopf_points(&p)?;
    if hopf.len() != 2 {
        return Err(format!(
            "expected two oscillatory boundaries, found {}",
            hopf.len()
        ));
    }
    let mut json = String::from("{\n");

    // Hopf points and their normal forms.
    let points: Vec<String> = hopf
        .iter()
        .map(|h| {
            let nf = &h.normal_form;
            format!(
                "{{\"V\": {:e}, \"omega\": {:e}, \"dmu_dV\": {:e}, \"delta\": {:e}, \"phi0\": {:e}, \"criticality\": \"{}\", \"psi_amplitude_slope\": {:e}}}",
                h.speed,
                h.omega,
                h.dmu_dv,
                nf.delta(),
                nf.phi0,
                if nf.is_supercritical() { "supercritical" } else { "subcritical" },
                h.psi_amplitude_slope()
            )
        })
        .collect();
    let _ = writeln!(json, "  \"hopf_points\": [{}],", points.join(", "));

    // The branch of periodic orbits.
    let orbits = branch(&p, &hopf)?;
    let cycles: Vec<String> = orbits
        .iter()
        .map(|o| {
            let m: Vec<String> = o.multipliers.iter().map(|z| format!("[{:e}, {:e}]", z.re, z.im)).collect();
            format!(
                "{{\"V\": {:e}, \"period\": {:e}, \"max_psi\": {:e}, \"max_qL\": {:e}, \"max_Omega\": {:e}, \"residual\": {:e}, \"floquet_multipliers\": [{}], \"stable\": {}}}",
                o.speed, o.period, o.max_psi, o.max_ql, o.max_omega, o.residual, m.join(", "), o.is_stable()
            )
        })
        .collect();
    let _ = writeln!(
        json,
        "  \"limit_cycles\": [\n    {}\n  ],",
        cycles.join(",\n    ")
    );

    // Normal-form predictions along V near each boundary: constant radius, first harmonic, exact normal form.
    let mut predictions = Vec::new();
    for h in &hopf {
        let inside = if h.dmu_dv > 0.0 { 1.0 } else { -1.0 };
        let reach = if h.normal_form.delta() < 0.2 {
            0.01
        } else {
            0.25
        };
        let speeds: Vec<f64> = (1..=60)
            .map(|i| h.speed + inside * reach * i as f64 / 60.0)
            .collect();
        let nf = &h.normal_form;
        let mus: Vec<f64> = speeds.iter().map(|&v| critical_real_part(&p, v)).collect();
        let cr: Vec<f64> = mus
            .iter()
            .map(|&mu| Cycle::constant_radius(nf, mu).psi_amplitude(nf))
            .collect();
        let fh: Vec<f64> = mus
            .iter()
            .map(|&mu| Cycle::first_harmonic(nf, mu).map_or(f64::NAN, |c| c.psi_amplitude(nf)))
            .collect();
        let exact: Vec<f64> = mus
            .iter()
            .map(|&mu| exact_psi_amplitude(nf, mu).unwrap_or(f64::NAN))
            .collect();
        predictions.push(format!(
            "{{\"V_hopf\": {:e}, \"V\": {}, \"mu\": {}, \"constant_radius\": {}, \"first_harmonic\": {}, \"exact_normal_form\": {}}}",
            h.speed,
            list(speeds),
            list(mus),
            list(cr),
            list(fh),
            list(exact)
        ));
    }
    let _ = writeln!(
        json,
        "  \"normal_form_branches\": [{}],",
        predictions.join(", ")
    );

    // Stability chart in (V, l) with l = l_C, as in the paper's Fig. 5: the shading from a grid finer than the
    // figure's pixels, the boundary from the closed form at 2,001 lengths, to be drawn as curves.
    let (nv, nl) = (601, 401);
    let l_at = |i: usize, n: usize| -0.2 + 0.5 * i as f64 / (n - 1) as f64;
    let ls: Vec<f64> = (0..nl).map(|i| l_at(i, nl)).collect();
    let vs: Vec<f64> = (0..nv).map(|i| 3.0 * i as f64 / (nv - 1) as f64).collect();
    let mut rows = Vec::new();
    for &l in &ls {
        let q = Parameters { l, l_c: l, ..p };
        rows.push(format!(
            "[{}]",
            vs.iter()
                .map(|&v| if is_stable(&q, v) { "1" } else { "0" })
                .collect::<Vec<_>>()
                .join(",")
        ));
    }
    let boundary: Vec<String> = hopf_boundary_in_caster_length(&p, (l_at(0, 2), l_at(1, 2)), 2001)
        .into_iter()
        .map(|(l, speeds)| format!("{{\"l\": {l:e}, \"V\": {}}}", list(speeds)))
        .collect();
    let _ = writeln!(
        json,
        "  \"stability_chart\": {{\"V\": {}, \"l\": {}, \"stable\": [{}], \"oscillatory_boundary\": [{}], \"static_boundaries\": {{\"V\": 0.0, \"l\": {:e}}}}},",
        list(vs.iter().copied()),
        list(ls.iter().copied()),
        rows.join(","),
        boundary.join(", "),
        static_boundary_caster_length(&p)
    );

    // Tyre characteristics and their second derivatives (Figs. 2–3).
    let tyre = p.tyre();
    let qs: Vec<f64> = (0..801).map(|i| -0.5 + i as f64 / 800.0).collect();
    let forces: Vec<_> = qs.iter().map(|&q| tyre.evaluate(q)).collect();
    let second: Vec<(f64, f64)> = qs
        .iter()
        .map(|&q| tyre.second_derivatives(caster_wheel::tyre::Region::of(q, tyre.q_crit), q))
        .collect();
    let _ = writeln!(
        json,
        "  \"tyre\": {{\"q\": {}, \"F\": {}, \"M\": {}, \"F2\": {}, \"M2\": {}, \"q_crit\": {:e}}},",
        list(qs.iter().copied()),
        list(forces.iter().map(|f| f.force)),
        list(forces.iter().map(|f| f.torque)),
        list(second.iter().map(|s| s.0)),
        list(second.iter().map(|s| s.1)),
        tyre.q_crit
    );

    // Long FMU simulations: amplitude points for the bifurcation diagram (Fig. 8).
    let sim_speeds: Vec<f64> = vec![0.3, 0.5, 0.7, 0.9, 1.1, 1.3, 1.45, 1.55, 1.62];
    let mut sims = Vec::new();
    for (i, &v) in sim_speeds.iter().enumerate() {
        progress(
            "FMU simulations",
            i,
            sim_speeds.len(),
            &format!("V = {v} m/s"),
        );
        // Long enough for the amplitude to settle: the approach to the cycle goes like e^(−|μ| t) near a boundary.
        let stop = (12.0 / critical_real_part(&p, v).abs()).clamp(200.0, 2000.0);
        let (amplitude, _) = fmu_amplitude(&import, v, stop)?;
        sims.push(format!("{{\"V\": {v:e}, \"max_psi\": {amplitude:e}}}"));
    }
    progress("FMU simulations", sim_speeds.len(), sim_speeds.len(), "");
    let _ = writeln!(json, "  \"fmu_simulations\": [{}],", sims.join(", "));

    // Phase portraits at two speeds near the upper boundary: an FMU run converging to the cycle, the orbit by
    // shooting, and the constant-radius and first-harmonic approximations mapped back to (ψ, Ω).
    let mut portraits = Vec::new();
    let upper = &hopf[1];
    for v in [1.55, 1.62] {
        let (_, run) = fmu_amplitude(
            &import,
            v,
            (12.0 / critical_real_part(&p, v).abs()).clamp(60.0, 800.0),
        )?;
        let orbit = orbits
            .iter()
            .min_by(|a, b| (a.speed - v).abs().total_cmp(&(b.speed - v).abs()))
            .expect("a branch");
        let nf = &upper.normal_form;
        let mu = critical_real_part(&p, v);
        let curve = |cycle: Option<Cycle>| -> (Vec<f64>, Vec<f64>) {
            let Some(c) = cycle else {
                return (vec![], vec![]);
            };
            (0..=360)
                .map(|i| {
                    let phi = i as f64 * PI / 180.0;
                    let x = nf.t
                        * Vector3::new(c.radius(phi) * phi.cos(), c.radius(phi) * phi.sin(), 0.0);
                    (x[PSI], x[OMEGA])
                })
                .unzip()
        };
        let (cr_psi, cr_omega) = curve(Some(Cycle::constant_radius(nf, mu)));
        let (fh_psi, fh_omega) = curve(Cycle::first_harmonic(nf, mu));
        let exact = shoot(
            &p,
            v,
            nalgebra::Vector2::new(orbit.start[PSI], orbit.start[OMEGA]),
            orbit.period,
        )?;
        let mut sim = caster_wheel::simulation::Simulation::new(p, v, exact.start, 0.0, 1e-10);
        let (mut op, mut oo) = (Vec::new(), Vec::new());
        for i in 1..=400 {
            sim.advance_to(exact.period * i as f64 / 400.0, |_| false)
                .map_err(|e| e.to_string())?;
            op.push(sim.state()[PSI]);
            oo.push(sim.state()[OMEGA]);
        }
        let every = (run.values.len() / 4000).max(1);
        portraits.push(format!(
            "{{\"V\": {v:e}, \"simulation\": {{\"psi\": {}, \"Omega\": {}}}, \"orbit\": {{\"psi\": {}, \"Omega\": {}}}, \"constant_radius\": {{\"psi\": {}, \"Omega\": {}}}, \"first_harmonic\": {{\"psi\": {}, \"Omega\": {}}}}}",
            list(run.values.iter().step_by(every).map(|r| r[0])),
            list(run.values.iter().step_by(every).map(|r| r[1])),
            list(op),
            list(oo),
            list(cr_psi),
            list(cr_omega),
            list(fh_psi),
            list(fh_omega)
        ));
    }
    let _ = writeln!(json, "  \"phase_portraits\": [{}]", portraits.join(", "));
    json.push_str("}\n");
    std::fs::write(out, json).map_err(|e| format!("{out}: {e}"))?;
    eprintln!("wrote {out}");
    Ok(())
}

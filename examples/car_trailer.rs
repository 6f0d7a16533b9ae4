//! The car towing its trailer (docs/car-trailer.md): the paper's investigation method on the vehicle, from the
//! monolithic model, and the co-simulations of Car.fmu and CasterWheel.fmu against it.
//!
//! Usage: `car_trailer OUT_DIR [--reference]` (after `cargo xtask bundle`). Writes into OUT_DIR:
//! - car_trailer-reference.json: the car's X, Y, φ, r and the trailer's ψ at 3 s from the monolithic model and
//!   from the own master (each scheme at 1 ms) for the bundled system, the steady circular test's yaw rate and
//!   articulation (15 m/s, 0.01 rad), and the snaking speed and frequency of
//!   the default car with the default trailer and with the caravan of docs/vehicle-engineers.md, and the same
//!   run braking at 6000 N with the speed driven (the monolithic model and each scheme at 1 ms);
//!
//! and unless `--reference`:
//! - car_trailer_stability.csv: the straight line's seven eigenvalues against u (1–60 m/s), and the same for the
//!   textbook model of the σ → 0 limit; the snaking speed and frequency, the mode shape (printed);
//! - car_trailer_chart_dt.csv, car_trailer_chart_lc.csv: the leading eigenvalue on the (u, d_t) and (u, l_C)
//!   grids, and car_trailer_boundaries.csv: where the stability changes on each grid line, with the frequency;
//! - car_trailer_branches.csv: the snaking cycles (symmetric from the Hopf point through its fold, and the
//!   asymmetric pair that branches off it), amplitude, period and multipliers against u;
//! - car_trailer_long_runs.csv: the articulation's envelope in runs of 400 s from small and large starts;
//! - car_trailer_snaking.csv, car_trailer_manoeuvres.csv: the snaking runs at 0.9 and 1.1 u_crit from 0.02 rad
//!   and the two steers at 20 m/s, monolithic and co-simulated, with the paths of both bodies;
//! - car_trailer_orders.csv: each scheme's errors and orders for the car's yaw and the trailer's;
//! - car_trailer_cost.json: a 10 s run in the own master against the FMUs' doStep calls alone;
//!
//! printing each result. `analysis/car_trailer_plots.py` draws the figures.

#[path = "car_trailer/speed.rs"]
mod speed;
#[path = "../tests/support/mod.rs"]
mod support;

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use caster_wheel::params::Parameters;
use fmi_master::{Algorithm, Master, Options, Slave};
use support::car_trailer::{cosimulate, monolithic, orders, Run, ORDER_STEPS, SCHEMES};
use systems::car_trailer::orbits::{self, Fixed, Orbit};
use systems::car_trailer::{
    textbook_eigenvalues, trailer_parameters, CarParameters, CarTrailer, CarTrailerState,
    RelativeState, SteadyTyres, Steer, ARTICULATION, TRAILER,
};
use systems::PiecewiseSystem;

/// The default car at forward speed `u`.
fn car_at(u: f64) -> CarParameters {
    CarParameters {
        u,
        ..CarParameters::default()
    }
}

fn write(out: &Path, name: &str, text: &str) -> Result<(), String> {
    let path = out.join(name);
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

/// The caravan of docs/vehicle-engineers.md (the Python package's `CARAVAN`): 1500 kg, 4000 kg m², the axle
/// 4.0 m and G 3.7 m behind the hitch, C = 70,000 N/rad, muF_z = 14,000 N, the brush's a and sigma of the
/// default trailer.
fn caravan() -> Parameters {
    let default = trailer_parameters();
    let brush = tyre::Brush {
        cornering_stiffness: 70_000.0,
        sliding_force: 14_000.0,
        a: default.a,
        sigma: default.sigma,
    };
    Parameters {
        m: 1500.0,
        j_c: 4000.0,
        l: 4.0,
        l_c: 3.7,
        ..default
    }
    .with_brush(&brush)
}

/// The snaking speed of the default car with `trailer` and the snaking mode's frequency there, rad/s.
fn snaking(trailer: Parameters) -> Result<(f64, f64), String> {
    let changes = CarTrailer::critical_speeds(CarParameters::default(), trailer, 1.0, 60.0);
    let u = changes.first().ok_or("no loss of stability on 1-60 m/s")?.0;
    let lead = CarTrailer::new(car_at(u), trailer).leading_eigenvalue();
    Ok((u, lead.im.abs()))
}

/// The braking force of the reference's driven run, N (−1.61 m/s² for the car and the trailer together).
const BRAKING: f64 = -6000.0;

fn reference(out: &Path) -> Result<(), String> {
    let t_end = 3.0;
    let mono = monolithic(Run::BUNDLED, &[t_end])[0];
    let steps = (t_end / 1e-3).round() as usize;
    let mut schemes = Vec::new();
    for (name, options, _) in SCHEMES {
        let own =
            cosimulate(Run::BUNDLED, options, 1e-3, t_end, steps).map_err(|e| e.to_string())?;
        let own = own.last().ok_or("no run")?.1;
        schemes.push(format!("\"{name}\": {own:?}"));
    }
    let (u_default, w_default) = snaking(trailer_parameters())?;
    let (u_caravan, w_caravan) = snaking(caravan())?;
    // The steady-state circular test the package runs (`iso9815.circular`): 15 m/s, the steer brought to
    // 0.01 rad over 5 s and held, at 60 s.
    let (u_circle, steer, ramp, t_circle) = (15.0, 0.01, 5.0, 60.0);
    let circle = Run {
        u: u_circle,
        psi_0: 0.0,
        steer: Steer::Smootherstep {
            to: steer,
            start: 0.0,
            end: ramp,
        },
        traction: None,
        loads: false,
    };
    let [_, _, phi, r, psi] = monolithic(circle, &[t_circle])[0];
    let circular = format!(
        "{{\"u\": {u_circle:?}, \"steer\": {steer:?}, \"ramp\": {ramp:?}, \"t\": {t_circle:?}, \"r\": {r:?}, \
         \"psi_rel\": {:?}}}",
        psi - phi
    );
    // The bistable case of docs/car-trailer.md: 0.95 u_crit from 0.2 rad, at 10 s, and the largest articulation
    // over its last 10 s of 300 (the large cycle's amplitude), for the runs of a master that delays the loop.
    let bistable = Run {
        u: 0.95 * u_default,
        psi_0: 0.2,
        steer: Steer::Straight,
        traction: None,
        loads: false,
    };
    let at_10 = monolithic(bistable, &[10.0])[0];
    let tail: Vec<f64> = (0..=10_000).map(|k| 290.0 + 1e-3 * f64::from(k)).collect();
    let amplitude = monolithic(bistable, &tail)
        .iter()
        .map(|z| (z[4] - z[2]).abs())
        .fold(0.0, f64::max);
    let bistable = format!(
        "{{\"u\": {:?}, \"psi_0\": 0.2, \"t\": 10.0, \"monolithic\": {at_10:?}, \"amplitude_290_300\": {amplitude:?}}}",
        bistable.u
    );
    // The caravan by the CasterWheel's names, for the Python package's test to hold its caravan.ssv to.
    let c = caravan();
    let caravan_set = format!(
        "{{\"m\": {:?}, \"J_C\": {:?}, \"l\": {:?}, \"l_C\": {:?}, \"a\": {:?}, \"sigma\": {:?}, \"f1\": {:?}, \"f2\": {:?}}}",
        c.m, c.j_c, c.l, c.l_c, c.a, c.sigma, c.f1, c.f2
    );
    // Braking straight from the bundled start with the speed driven (drive = 1, hitch_loads = 1): the
    // monolithic driven model and the own master's schemes at 1 ms, at 3 s, for the libcosim and package tests.
    let braking = Run {
        traction: Some(BRAKING),
        ..Run::BUNDLED
    };
    let mut braking_schemes = Vec::new();
    for (name, options, _) in SCHEMES {
        let own = cosimulate(braking, options, 1e-3, t_end, steps).map_err(|e| e.to_string())?;
        let own = own.last().ok_or("no run")?.1;
        braking_schemes.push(format!("\"{name}\": {own:?}"));
    }
    let braking = format!(
        "{{\"X_t\": {BRAKING:?}, \"u\": {:?}, \"psi_0\": {:?}, \"t\": {t_end}, \"monolithic\": {:?}, \
         \"own_master_1ms\": {{{}}}}}",
        braking.u,
        braking.psi_0,
        monolithic(braking, &[t_end])[0],
        braking_schemes.join(", ")
    );
    // The same braking with the axle loads following (the trailer's own_loads = 1, its nose load to the car's
    // axle_loads = 1), against the monolithic model with its loads following, for the libcosim and OMSimulator
    // tests.
    let held_loads = Run {
        traction: Some(BRAKING),
        ..Run::BUNDLED
    };
    let braking_loads = Run {
        loads: true,
        ..held_loads
    };
    let mut loads_schemes = Vec::new();
    for (name, options, _) in SCHEMES {
        let own =
            cosimulate(braking_loads, options, 1e-3, t_end, steps).map_err(|e| e.to_string())?;
        let own = own.last().ok_or("no run")?.1;
        loads_schemes.push(format!("\"{name}\": {own:?}"));
    }
    let braking_loads = format!(
        "{{\"X_t\": {BRAKING:?}, \"u\": {:?}, \"psi_0\": {:?}, \"t\": {t_end}, \"monolithic\": {:?}, \
         \"held_loads\": {:?}, \"own_master_1ms\": {{{}}}}}",
        braking_loads.u,
        braking_loads.psi_0,
        monolithic(braking_loads, &[t_end])[0],
        monolithic(held_loads, &[t_end])[0],
        loads_schemes.join(", ")
    );
    // Through the snaking speed with the speed changing (tests/car_trailer.rs's runs), for the libcosim and
    // OMSimulator tests.
    let (runs, _) = support::car_trailer::through_the_snaking_speed();
    let t_through = support::car_trailer::THROUGH_THE_SNAKING_SPEED;
    let through: Vec<String> = runs
        .iter()
        .map(|(run, _)| {
            format!(
                "{{\"u\": {:?}, \"psi_0\": {:?}, \"X_t\": {:?}, \"t\": {t_through:?}, \"monolithic\": {:?}}}",
                run.u,
                run.psi_0,
                run.traction.unwrap_or(0.0),
                monolithic(*run, &[t_through])[0]
            )
        })
        .collect();
    let through = through.join(", ");
    let turn_braking = turn_braking_reference()?;
    let json = format!(
        "{{\"t\": {t_end}, \"names\": [\"X\", \"Y\", \"phi\", \"r\", \"psi\"], \"monolithic\": {mono:?}, \
         \"own_master_1ms\": {{{}}}, \"snaking\": {{\"default\": [{u_default:?}, {w_default:?}], \
         \"caravan\": [{u_caravan:?}, {w_caravan:?}]}}, \"caravan\": {caravan_set}, \
         \"circular\": {circular}, \"bistable\": {bistable}, \"braking\": {braking}, \
         \"braking_loads\": {braking_loads}, \"turn_braking\": {turn_braking}, \
         \"through_the_snaking_speed\": [{through}]}}\n",
        schemes.join(", ")
    );
    write(out, "car_trailer-reference.json", &json)
}

/// Braking in a turn for the package's manoeuvre (`casterwheel.manoeuvres.braking_in_a_turn`, its test): at
/// 16 m/s from straight running, the steer brought to 0.04 rad over 2 s, braking at 8 s at 6 m/s² to 7 m/s under
/// the speed controller X_t = M (u_ref' + (u_ref − u)), to 12 s; the monolithic model with its loads held and
/// following: (phi, psi_rel, r, u) at 12 s and the car's largest yaw rate after 8 s (0.001 s samples).
fn turn_braking_reference() -> Result<String, String> {
    use systems::car_trailer::drive::{kicked, Driven, Traction, Transfer};
    let (u0, u1, steer, ramp, t_brake, decel, t_end) = (16.0, 7.0, 0.04, 2.0, 8.0, 6.0, 12.0);
    let mut entries = Vec::new();
    for (name, transfer) in [("held", None), ("following", Some(Transfer::default()))] {
        let driven = Driven {
            system: CarTrailer {
                steer: Steer::Smootherstep {
                    to: steer,
                    start: 0.0,
                    end: ramp,
                },
                ..CarTrailer::at_speed(u0)
            },
            traction: Traction::Track {
                from: u0,
                start: t_brake,
                rate: -decel,
                to: u1,
                gain: 1.0,
            },
            transfer,
        };
        let (samples, states) = driven.run(kicked(u0, 0.0), 1e-3, t_end)?;
        let peak = samples
            .iter()
            .zip(&states)
            .filter(|(q, _)| q.0 > t_brake)
            .fold(0.0f64, |r, (_, z)| r.max(z[4].abs()));
        let (last, z) = (
            samples.last().ok_or("no samples")?,
            states.last().ok_or("no states")?,
        );
        entries.push(format!(
            "\"{name}\": {{\"final\": [{:?}, {:?}, {:?}, {:?}], \"peak_yaw_rate\": {peak:?}}}",
            z[2], last.2, z[4], last.1
        ));
    }
    Ok(format!(
        "{{\"u\": {u0:?}, \"to\": {u1:?}, \"steer\": {steer:?}, \"ramp\": {ramp:?}, \"brake_at\": {t_brake:?}, \
         \"deceleration\": {decel:?}, \"t\": {t_end:?}, \"names\": [\"phi\", \"psi_rel\", \"r\", \"speed\"], {}}}",
        entries.join(", ")
    ))
}

/// The first loss of stability on 1-60 m/s of the steady-tyre model `tyres` ([`textbook_eigenvalues`]) with
/// the default car and trailer: (speed, angular frequency).
fn steady_snaking(tyres: SteadyTyres) -> Result<(f64, f64), String> {
    let lead = |u: f64| textbook_eigenvalues(&car_at(u), &trailer_parameters(), 80_000.0, tyres)[0];
    let changes = systems::stability_changes(1.0, 60.0, 118, 1e-9, |u| lead(u).re > 0.0);
    let u = changes
        .first()
        .ok_or(format!("{tyres:?}: stable on 1-60 m/s"))?
        .0;
    Ok((u, lead(u).im.abs()))
}

/// What the relaxation, the aligning torques and the slip at the leading point each do to the snaking speed:
/// the full model (`full`, at its snaking speed) against its σ → 0 limit and the steady-tyre models
/// (docs/car-trailer.md, "What the tyre's relaxation does").
fn relaxation(full: &CarTrailer) -> Result<(), String> {
    let u_full =
        CarTrailer::critical_speeds(CarParameters::default(), trailer_parameters(), 1.0, 60.0)
            .first()
            .ok_or("no loss of stability")?
            .0;
    let w_full = full.leading_eigenvalue().im.abs();
    println!("the snaking speed with each tyre model (default car and trailer), m/s and rad/s:");
    println!("  full model, sigma = 0.5 m:                     {u_full:.4} {w_full:.4}");
    for (name, tyres) in [
        (
            "steady tyres, trail a/3, slip at the leading point (the sigma -> 0 limit)",
            SteadyTyres::BRUSH_LIMIT,
        ),
        (
            "steady tyres, trail a/3, slip at the axle centre",
            SteadyTyres {
                aligning_torque: true,
                slip_at_leading_point: false,
            },
        ),
        (
            "steady tyres, no trail, slip at the leading point",
            SteadyTyres {
                aligning_torque: false,
                slip_at_leading_point: true,
            },
        ),
        (
            "steady tyres, no trail, slip at the axle centre (the textbook's)",
            SteadyTyres::TEXTBOOK,
        ),
    ] {
        let (u, w) = steady_snaking(tyres)?;
        println!("  {name}: {u:.4} {w:.4}");
    }
    Ok(())
}

/// The eigenvalues against u, the textbook's, the snaking speed and its mode.
fn stability(out: &Path) -> Result<f64, String> {
    let mut csv = String::from("model,u,k,re,im\n");
    for i in 0..=236 {
        let u = 1.0 + 0.25 * f64::from(i);
        for (k, ev) in CarTrailer::at_speed(u).eigenvalues().iter().enumerate() {
            let _ = writeln!(csv, "full,{u},{k},{:e},{:e}", ev.re, ev.im);
        }
        let car = car_at(u);
        for (k, ev) in
            textbook_eigenvalues(&car, &trailer_parameters(), 80_000.0, SteadyTyres::TEXTBOOK)
                .iter()
                .enumerate()
        {
            let _ = writeln!(csv, "textbook,{u},{k},{:e},{:e}", ev.re, ev.im);
        }
    }
    write(out, "car_trailer_stability.csv", &csv)?;
    let changes =
        CarTrailer::critical_speeds(CarParameters::default(), trailer_parameters(), 1.0, 60.0);
    println!("the straight line's stability changes on 1-60 m/s: {changes:?}");
    let u_c = changes.first().ok_or("no loss of stability on 1-60 m/s")?.0;
    let at = CarTrailer::at_speed(u_c);
    let lead = at.leading_eigenvalue();
    println!(
        "snaking speed {u_c:.4} m/s ({:.1} km/h), {:.4} rad/s = {:.4} Hz; the other eigenvalues there: {:?}",
        u_c * 3.6,
        lead.im.abs(),
        lead.im.abs() / std::f64::consts::TAU,
        &at.eigenvalues()[2..]
    );
    relaxation(&at)?;
    let hopf = at.hopf()?;
    let names = ["v", "r", "q_f", "q_r", "psi-phi", "Omega", "q_t"];
    let p_theta = hopf.p[ARTICULATION];
    let shape: Vec<String> = names
        .iter()
        .zip(hopf.p.iter())
        .map(|(n, p)| {
            format!(
                "{n}: {:.4} at {:+.1} deg",
                (p / p_theta).norm(),
                (p / p_theta).arg().to_degrees()
            )
        })
        .collect();
    println!(
        "the snaking mode per rad of articulation: {}",
        shape.join(", ")
    );
    println!(
        "the Hopf point's normal form: kappa = {:.5} ({})",
        hopf.kappa,
        if hopf.is_supercritical() {
            "supercritical"
        } else {
            "subcritical: an unstable cycle below the snaking speed"
        }
    );
    Ok(u_c)
}

/// The leading eigenvalue on the (u, d_t) and (u, l_C) grids, and each grid line's stability changes.
fn charts(out: &Path) -> Result<(), String> {
    let speeds: Vec<f64> = (0..=118).map(|i| 1.0 + 0.5 * f64::from(i)).collect();
    let mut boundaries = String::from("chart,value,u,unstable_above,omega\n");
    for (chart, name, values) in [
        (
            "dt",
            "car_trailer_chart_dt.csv",
            (0..=40).map(|i| 500.0 * f64::from(i)).collect::<Vec<_>>(),
        ),
        (
            "lc",
            "car_trailer_chart_lc.csv",
            (0..=55).map(|i| 2.4 + 0.01 * f64::from(i)).collect(),
        ),
    ] {
        let trailer = |value: f64| {
            let mut p = trailer_parameters();
            if chart == "dt" {
                p.d_t = value;
            } else {
                p.l_c = value;
            }
            p
        };
        let mut csv = format!("{chart},u,re,im\n");
        for &value in &values {
            for &u in &speeds {
                let car = car_at(u);
                let lead = CarTrailer::new(car, trailer(value)).leading_eigenvalue();
                let _ = writeln!(csv, "{value},{u},{:e},{:e}", lead.re, lead.im.abs());
            }
            for (u, up) in
                CarTrailer::critical_speeds(CarParameters::default(), trailer(value), 1.0, 60.0)
            {
                let car = car_at(u);
                let omega = CarTrailer::new(car, trailer(value))
                    .leading_eigenvalue()
                    .im
                    .abs();
                let _ = writeln!(boundaries, "{chart},{value},{u},{up},{omega}");
            }
        }
        write(out, name, &csv)?;
    }
    for line in boundaries.lines().filter(|l| {
        [
            "dt,0,", "dt,500,", "dt,1000,", "dt,1500,", "dt,2000,", "lc,2.4,", "lc,2.6,",
            "lc,2.8,", "lc,2.95,",
        ]
        .iter()
        .any(|p| l.starts_with(p))
    }) {
        println!("  boundary {line}");
    }
    write(out, "car_trailer_boundaries.csv", &boundaries)
}

/// `--loads`: the (u, l_C) chart's stability changes with the axle loads held (as `charts`) and following the
/// nose load (`systems::car_trailer::loads`): car_trailer_loads.csv.
fn loads_following(out: &Path) -> Result<(), String> {
    use systems::car_trailer::loads::{static_loads, FollowingLoads};
    let following = FollowingLoads::default();
    let mut csv =
        String::from("l_c,loads,u,unstable_above,omega,front_load,rear_load,trailer_load\n");
    for i in 0..=55 {
        let l_c = 2.4 + 0.01 * f64::from(i);
        let held = Parameters {
            l_c,
            ..trailer_parameters()
        };
        let loads = static_loads(&CarParameters::default(), &held);
        for (kind, (car, trailer)) in [
            ("held", (CarParameters::default(), held)),
            (
                "following",
                following.apply(&CarParameters::default(), &held),
            ),
        ] {
            // Each change with the leading eigenvalue's frequency there (0: a divergence).
            let changes: Vec<(f64, bool, f64)> =
                CarTrailer::critical_speeds(car, trailer, 1.0, 60.0)
                    .into_iter()
                    .map(|(u, up)| {
                        let lead = CarTrailer::new(CarParameters { u, ..car }, trailer)
                            .leading_eigenvalue();
                        (u, up, lead.im.abs())
                    })
                    .collect();
            for &(u, up, omega) in &changes {
                let _ = writeln!(
                    csv,
                    "{l_c},{kind},{u},{up},{omega},{},{},{}",
                    loads.front, loads.rear, loads.trailer
                );
            }
            if i % 5 == 0 {
                let first = changes.iter().find(|c| c.1).map(|c| (c.0, c.2));
                println!(
                    "l_C {l_c:.2} (nose load {:.0} N, rear axle {:.0} N), loads {kind}: first loss {}",
                    loads.nose,
                    loads.rear,
                    first.map_or("none to 60 m/s".to_owned(), |(u, w)| format!(
                        "{u:.2} m/s ({})",
                        if w > 1e-6 { format!("snaking, {w:.2} rad/s") } else { "divergence".to_owned() }
                    ))
                );
            }
        }
    }
    write(out, "car_trailer_loads.csv", &csv)
}

/// The articulation's peaks (time, value) in a monolithic run from articulation `start` at `u`, every 10 ms to
/// `t_end`.
fn peaks(u: f64, start: f64, t_end: f64) -> Result<Vec<(f64, f64, f64)>, String> {
    let mut z0 = CarTrailerState::zeros();
    z0[TRAILER] = start;
    let n = (t_end / 0.01).round() as usize;
    let at: Vec<f64> = (0..=n).map(|k| k as f64 * 0.01).collect();
    let run = CarTrailer::at_speed(u)
        .solve(z0, &at, 1e-10)
        .map_err(|e| format!("u = {u} from {start}: {e:?}"))?;
    let theta: Vec<f64> = run.iter().map(CarTrailer::articulation).collect();
    Ok((1..theta.len() - 1)
        .filter(|&k| theta[k] > theta[k - 1] && theta[k] >= theta[k + 1] && theta[k] > 0.0)
        .map(|k| (at[k], theta[k], run[k][2]))
        .collect())
}

/// The symmetric branch from the Hopf point, and the asymmetric one from a long run at 1.05 u_crit.
fn branches(out: &Path, u_c: f64) -> Result<(), String> {
    let template = CarTrailer::at_speed(u_c);
    let symmetric = orbits::branch(&template, u_c, 0.005, 1.3 * u_c)?;
    // The asymmetric cycle: where a run at 1.05 u_crit settles (the articulation's last peak, in w), shot at
    // that speed and continued both ways in u.
    let u = 1.05 * u_c;
    let mut z0 = CarTrailerState::zeros();
    z0[TRAILER] = 0.3;
    let run = CarTrailer::at_speed(u)
        .solve(
            z0,
            &(0..=40_000)
                .map(|k| f64::from(k) * 0.01)
                .collect::<Vec<_>>(),
            1e-10,
        )
        .map_err(|e| format!("{e:?}"))?;
    let w: Vec<RelativeState> = run.iter().map(CarTrailer::relative).collect();
    let k = (w.len() - 400..w.len() - 1)
        .find(|&k| {
            w[k][ARTICULATION] > w[k - 1][ARTICULATION]
                && w[k][ARTICULATION] >= w[k + 1][ARTICULATION]
        })
        .ok_or("no peak in the last 4 s")?;
    let next = (k + 10..w.len() - 1)
        .find(|&j| {
            w[j][ARTICULATION] > w[j - 1][ARTICULATION]
                && w[j][ARTICULATION] >= w[j + 1][ARTICULATION]
        })
        .unwrap_or(k + 250);
    let first = orbits::shoot(
        &template,
        Fixed::Speed(u),
        (w[k], (next - k) as f64 * 0.01, u),
    )?;
    let mut asymmetric = vec![first.clone()];
    for direction in [-1.0, 1.0] {
        let mut line: Vec<Orbit> = vec![first.clone()];
        for step in 1..=40 {
            let target = u + direction * 0.25 * f64::from(step);
            if target > 1.3 * u_c {
                break;
            }
            let guess = match line.as_slice() {
                [only] => (only.w0, only.period, target),
                [.., a, b] => {
                    let s = (target - b.u) / (b.u - a.u);
                    (
                        b.w0 + (b.w0 - a.w0) * s,
                        b.period + (b.period - a.period) * s,
                        target,
                    )
                }
                [] => unreachable!(),
            };
            match orbits::shoot(&template, Fixed::Speed(target), guess) {
                // Where it merges with the symmetric branch (its peaks equal and opposite) the two are one:
                // stop there.
                Ok(o) if (o.amplitude() + orbit_minimum(&template, &o)?).abs() > 1e-3 => {
                    line.push(o)
                }
                _ => break,
            }
        }
        if direction < 0.0 {
            line.reverse();
            line.pop();
            asymmetric.splice(0..0, line);
        } else {
            asymmetric.extend(line.into_iter().skip(1));
        }
    }
    let mut csv = String::from(
        "branch,u,amplitude,min_articulation,period,lead_abs,lead_re,lead_im,stable\n",
    );
    for (name, branch) in [("symmetric", &symmetric), ("asymmetric", &asymmetric)] {
        for o in branch.iter() {
            let m = o.leading_multiplier();
            let low = orbit_minimum(&template, o)?;
            let _ = writeln!(
                csv,
                "{name},{},{},{low},{},{},{},{},{}",
                o.u,
                o.amplitude(),
                o.period,
                m.norm(),
                m.re,
                m.im,
                o.is_stable()
            );
        }
    }
    let fold = symmetric.iter().map(|o| o.u).fold(f64::INFINITY, f64::min);
    println!(
        "the symmetric branch's fold at u = {fold:.4} m/s ({:.4} u_crit)",
        fold / u_c
    );
    for (name, branch) in [("symmetric", &symmetric), ("asymmetric", &asymmetric)] {
        let lost = branch
            .windows(2)
            .filter(|w| w[0].is_stable() != w[1].is_stable())
            .map(|w| {
                let m = w[1].leading_multiplier();
                format!(
                    "u = {:.3} m/s (multiplier {:.4}{:+.4}i after)",
                    0.5 * (w[0].u + w[1].u),
                    m.re,
                    m.im
                )
            })
            .collect::<Vec<_>>();
        println!("the {name} branch's stability changes: {}", lost.join(", "));
    }
    println!(
        "the asymmetric branch: u from {:.3} to {:.3} m/s",
        asymmetric.first().map_or(f64::NAN, |o| o.u),
        asymmetric.last().map_or(f64::NAN, |o| o.u)
    );
    for factor in [0.95, 0.98, 1.02, 1.05, 1.1, 1.2] {
        let u = factor * u_c;
        for (name, branch) in [("symmetric", &symmetric), ("asymmetric", &asymmetric)] {
            for (a, t, stable) in orbits::at_speed(branch, u) {
                println!(
                    "  {factor} u_crit = {u:.3} m/s: {name} cycle, articulation {a:.4} rad, period {t:.4} s, {}",
                    if stable { "stable" } else { "unstable" }
                );
            }
        }
    }
    write(out, "car_trailer_branches.csv", &csv)
}

/// The articulation's least value over an orbit (its negative peak).
fn orbit_minimum(template: &CarTrailer, o: &Orbit) -> Result<f64, String> {
    let mut m = *template;
    m.car.params.u = o.u;
    let at: Vec<f64> = (1..=200).map(|k| o.period * f64::from(k) / 200.0).collect();
    let run = m
        .solve(CarTrailer::from_relative(&o.w0), &at, 1e-10)
        .map_err(|e| format!("{e:?}"))?;
    Ok(run
        .iter()
        .map(CarTrailer::articulation)
        .fold(f64::INFINITY, f64::min))
}

/// Long monolithic runs from 0.02 and 0.3 rad at several speeds: the last peaks and the mean yaw rate.
fn long_runs(out: &Path, u_c: f64) -> Result<(), String> {
    let mut csv = String::from("factor,start,t,peak,phi\n");
    for factor in [0.9, 0.95, 1.02, 1.05, 1.1, 1.2] {
        for start in [0.02, 0.3] {
            match peaks(factor * u_c, start, 400.0) {
                Ok(p) => {
                    for (t, a, phi) in &p {
                        let _ = writeln!(csv, "{factor},{start},{t},{a},{phi}");
                    }
                    let last = p.last().copied().unwrap_or((0.0, 0.0, 0.0));
                    println!(
                        "  {factor} u_crit from {start} rad: last peak {:.4} rad at {:.1} s, car heading {:.3} rad",
                        last.1, last.0, last.2
                    );
                }
                Err(e) => {
                    println!("  {factor} u_crit from {start} rad: the run leaves the model ({e})")
                }
            }
        }
    }
    write(out, "car_trailer_long_runs.csv", &csv)
}

/// Positions of the hitch H and the trailer's axle from the car's (X, Y, φ) and the trailer's ψ.
fn bodies(x: f64, y: f64, phi: f64, psi: f64) -> [f64; 4] {
    let car = CarParameters::default();
    let trailer = trailer_parameters();
    let h = (x - car.l_h * phi.cos(), y - car.l_h * phi.sin());
    [
        h.0,
        h.1,
        h.0 - trailer.l * psi.cos(),
        h.1 - trailer.l * psi.sin(),
    ]
}

/// The co-simulated runs (Jacobi, extrapolated, loop solved, 1 ms) against the monolithic model, with both
/// bodies' paths.
fn runs(out: &Path, u_c: f64) -> Result<(), String> {
    let scheme = SCHEMES[1].1;
    let sine = Steer::SingleSine {
        amplitude: 0.02,
        duration: 2.0,
    };
    let smooth = Steer::Smootherstep {
        to: 0.03,
        start: 0.5,
        end: 1.5,
    };
    for (file, cases, t_end) in [
        (
            "car_trailer_snaking.csv",
            vec![
                (
                    "0.9 u_crit",
                    Run {
                        u: 0.9 * u_c,
                        psi_0: 0.02,
                        steer: Steer::Straight,
                        traction: None,
                        loads: false,
                    },
                ),
                (
                    "1.1 u_crit",
                    Run {
                        u: 1.1 * u_c,
                        psi_0: 0.02,
                        steer: Steer::Straight,
                        traction: None,
                        loads: false,
                    },
                ),
            ],
            300.0,
        ),
        (
            "car_trailer_manoeuvres.csv",
            vec![
                (
                    "single sine",
                    Run {
                        u: 20.0,
                        psi_0: 0.0,
                        steer: sine,
                        traction: None,
                        loads: false,
                    },
                ),
                (
                    "smooth step",
                    Run {
                        u: 20.0,
                        psi_0: 0.0,
                        steer: smooth,
                        traction: None,
                        loads: false,
                    },
                ),
            ],
            10.0,
        ),
    ] {
        let mut csv = String::from("case,source,t,X,Y,phi,r,psi,articulation,x_H,y_H,x_A,y_A\n");
        for (name, run) in cases {
            let started = Instant::now();
            let co = cosimulate(run, scheme, 1e-3, t_end, 50).map_err(|e| e.to_string())?;
            let wall = started.elapsed().as_secs_f64();
            let at: Vec<f64> = co.iter().map(|(t, _)| *t).collect();
            let mono = monolithic(run, &at);
            let mut worst = [0.0f64; 2];
            for ((t, c), m) in co.iter().zip(&mono) {
                for (source, v) in [("co-simulation", c), ("monolithic", m)] {
                    let b = bodies(v[0], v[1], v[2], v[4]);
                    let _ = writeln!(
                        csv,
                        "{name},{source},{t},{},{},{},{},{},{},{},{},{},{}",
                        v[0],
                        v[1],
                        v[2],
                        v[3],
                        v[4],
                        v[4] - v[2],
                        b[0],
                        b[1],
                        b[2],
                        b[3]
                    );
                }
                worst[0] = worst[0].max((c[2] - m[2]).abs());
                worst[1] = worst[1].max((c[4] - m[4]).abs());
            }
            println!(
                "  {name}: {t_end} s co-simulated in {wall:.2} s (own master, Jacobi extrapolated, 1 ms); the largest \
                 difference from the monolithic model: car yaw {:.2e} rad, trailer yaw {:.2e} rad",
                worst[0], worst[1]
            );
        }
        write(out, file, &csv)?;
    }
    // The orders of the car's yaw and the trailer's at 3 s.
    let mut csv = String::from("run,scheme,h,error_phi,error_psi,order_phi,order_psi\n");
    for (name, run) in [
        ("snaking from 0.01 rad at 20 m/s", Run::BUNDLED),
        (
            "single sine",
            Run {
                u: 20.0,
                psi_0: 0.0,
                steer: sine,
                traction: None,
                loads: false,
            },
        ),
        (
            "smooth step",
            Run {
                u: 20.0,
                psi_0: 0.0,
                steer: smooth,
                traction: None,
                loads: false,
            },
        ),
    ] {
        for (scheme, options, _) in SCHEMES {
            let (errors, order) = orders(run, options, 3.0);
            println!(
                "  {name}, {scheme}: errors (phi, psi) at 4, 2, 1 ms {}, orders {order:.3?}",
                errors
                    .iter()
                    .map(|e| format!("({:.2e}, {:.2e})", e[0], e[1]))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
            for (k, (h, e)) in ORDER_STEPS.iter().zip(&errors).enumerate() {
                let o = k.checked_sub(1).map(|j| order[j]);
                let _ = writeln!(
                    csv,
                    "{name},{scheme},{h},{:e},{:e},{},{}",
                    e[0],
                    e[1],
                    o.map_or(String::new(), |o| o[0].to_string()),
                    o.map_or(String::new(), |o| o[1].to_string())
                );
            }
        }
    }
    write(out, "car_trailer_orders.csv", &csv)
}

/// A 10 s run at 1 ms in the own master (Jacobi, held), against the same 10,000 doStep calls of the two FMUs
/// with their inputs fixed (no exchange): what the master adds.
fn cost(out: &Path) -> Result<(), String> {
    let system = support::car_trailer::system(Run::BUNDLED);
    let options = Options {
        algorithm: Algorithm::Jacobi,
        extrapolate: false,
        solve_loops: false,
    };
    let mut best_master = f64::INFINITY;
    let mut best_steps = f64::INFINITY;
    for _ in 0..3 {
        let started = Instant::now();
        let mut master = Master::new(&system, options).map_err(|e| e.to_string())?;
        master
            .run(10.0, 1e-3, |_| Ok(()))
            .map_err(|e| e.to_string())?;
        best_master = best_master.min(started.elapsed().as_secs_f64());
        let mut slaves = Vec::new();
        for sim in &system.simulators {
            let mut s = Slave::instantiate(&sim.source, &sim.name).map_err(|e| e.to_string())?;
            for (name, value) in &sim.initial_values {
                s.set_initial(name, *value).map_err(|e| e.to_string())?;
            }
            s.initialize(0.0).map_err(|e| e.to_string())?;
            slaves.push(s);
        }
        // The trailer towed straight at 20 m/s, as the car's hitch moves on the straight line.
        let v = slaves[1].variable("V").map_err(|e| e.to_string())?.vr;
        slaves[1]
            .set_reals(&[v], &[20.0])
            .map_err(|e| e.to_string())?;
        let started = Instant::now();
        for k in 0..10_000 {
            for s in &mut slaves {
                s.do_step(f64::from(k) * 1e-3, 1e-3)
                    .map_err(|e| e.to_string())?;
            }
        }
        best_steps = best_steps.min(started.elapsed().as_secs_f64());
    }
    println!(
        "a 10 s run at 1 ms: own master {best_master:.3} s, the FMUs' 2 x 10,000 doStep calls alone {best_steps:.3} s \
         (ratio {:.2}; best of 3)",
        best_master / best_steps
    );
    let json = format!("{{\"own_master_s\": {best_master}, \"do_steps_alone_s\": {best_steps}}}\n");
    write(out, "car_trailer_cost.json", &json)
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = Path::new(
        args.first()
            .ok_or("usage: car_trailer OUT_DIR [--reference | --loads | --speed]")?,
    );
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    if args.iter().any(|a| a == "--loads") {
        return loads_following(out);
    }
    if args.iter().any(|a| a == "--speed") {
        return speed::speed(out);
    }
    reference(out)?;
    if args.iter().any(|a| a == "--reference") {
        return Ok(());
    }
    let u_c = stability(out)?;
    charts(out)?;
    branches(out, u_c)?;
    long_runs(out, u_c)?;
    runs(out, u_c)?;
    cost(out)?;
    Ok(())
}

//! The analysis of `caster_wheel::analysis` against long simulations of the packaged FMU.

mod support;

use caster_wheel::analysis::periodic::{settle, shoot};
use caster_wheel::analysis::{critical_real_part, hopf_points, HopfPoint};
use caster_wheel::dynamics::{OMEGA, PSI};
use caster_wheel::params::Parameters;
use caster_wheel::variables::RealVar;
use support::fmi2::{Options, Steps};

/// max|ψ| over the last `periods` periods of an FMU run at `v` started on the constant-radius cycle of `hopf`,
/// long enough (8/μ) for the amplitude to settle; and the prediction.
fn settled_amplitude(p: &Parameters, hopf: &HopfPoint, v: f64) -> (f64, f64) {
    let nf = &hopf.normal_form;
    let mu = critical_real_part(p, v);
    let a0 = mu * std::f64::consts::PI / nf.delta();
    // The predicted cycle's point on the section qL = 0, at the angle φ0 of the switching line.
    let x = nf.t * nalgebra::Vector3::new(a0 * nf.phi0.cos(), a0 * nf.phi0.sin(), 0.0);
    let stop = (8.0 / mu).ceil();
    let opts = Options {
        start_values: vec![
            (RealVar::V, v),
            (RealVar::psi, x[PSI]),
            (RealVar::Omega, x[OMEGA]),
        ],
        stop,
        steps: Steps::Fixed(0.01),
        categories: vec![],
        ..Options::default()
    };
    let run = support::fmi2::simulate(support::fmi2::packaged(), &opts).unwrap();
    assert!(run.stopped.is_none(), "{:?}", run.stopped);
    let window = stop - 20.0 * 2.0 * std::f64::consts::PI / nf.omega;
    let amplitude = run
        .time
        .iter()
        .zip(&run.values)
        .filter(|(t, _)| **t >= window)
        .map(|(_, r)| r[0].abs())
        .fold(0.0, f64::max);
    (amplitude, hopf.predicted_psi(p, v).unwrap())
}

#[test]
fn near_each_hopf_point_the_simulated_amplitude_over_the_constant_radius_prediction_tends_to_one() {
    let p = Parameters::default();
    let hopf = hopf_points(&p).unwrap();
    // The unstable side is above the lower boundary and below the upper one. The lower one has a small δ, so
    // its conical branch holds only very close to the boundary.
    // docs/analysis.md's ratios: 0.57 and 0.69 at the lower boundary, 0.990 and 0.997 ("within 1%") at the upper one.
    for (h, distances, readme, within) in [
        (&hopf[0], [1e-3, 5e-4], [0.57, 0.69], 0.005),
        (&hopf[1], [-0.02, -0.005], [0.990, 0.997], 0.0005),
    ] {
        let ratios: Vec<f64> = distances
            .iter()
            .map(|d| {
                let (simulated, predicted) = settled_amplitude(&p, h, h.speed + d);
                simulated / predicted
            })
            .collect();
        eprintln!(
            "V_H = {:.4}: simulated / A0 at distances {distances:?}: {ratios:?}",
            h.speed
        );
        assert!(
            (ratios[1] - 1.0).abs() < (ratios[0] - 1.0).abs(),
            "{ratios:?}"
        );
        for (got, want) in ratios.iter().zip(readme) {
            assert!(
                (got - want).abs() < within,
                "{ratios:?} against docs/analysis.md's {readme:?}"
            );
        }
    }
    // Within 1% at the upper boundary up to 0.02 m/s away.
    assert!(hopf[1].speed > 1.0);
}

#[test]
fn the_shooting_orbit_is_what_a_long_fmu_simulation_settles_to() {
    let p = Parameters::default();
    let v = 1.0;
    let (guess, period) = settle(&p, v, 60.0).unwrap();
    let orbit = shoot(&p, v, guess, period).unwrap();
    assert!(orbit.residual < 1e-10);
    assert!(orbit.is_stable(), "{:?}", orbit.multipliers);

    let opts = Options {
        stop: 120.0,
        steps: Steps::Fixed(0.1),
        ..Options::default()
    };
    let run = support::fmi2::simulate(support::fmi2::packaged(), &opts).unwrap();
    // Upward crossings of qL = 0, from the FMU's logEvents lines "t = … s: crossed qL = 0, regime -1 -> 1 …".
    let upward: Vec<f64> = run
        .events()
        .iter()
        .filter(|m| m.contains("crossed qL = 0, regime -1 -> 1"))
        .map(|m| {
            m.trim_start_matches("t = ")
                .split(' ')
                .next()
                .unwrap()
                .parse()
                .unwrap()
        })
        .collect();
    let n = upward.len();
    assert!(n > 100, "{n} upward crossings");
    let simulated_period = upward[n - 1] - upward[n - 2];
    assert!(
        (simulated_period - orbit.period).abs() < 1e-6 * orbit.period,
        "period {simulated_period} simulated, {} by shooting",
        orbit.period
    );
    // Stability seen by simulation: from psi = 0.01 the FMU ends on the orbit (its last crossing point there).
    let last = run
        .events()
        .into_iter()
        .rev()
        .find(|m| m.contains("regime -1 -> 1"))
        .unwrap()
        .to_owned();
    let psi: f64 = last
        .split("psi = ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (psi - orbit.start[PSI]).abs() < 1e-5,
        "psi at the section: {psi} simulated, {} by shooting",
        orbit.start[PSI]
    );
}

#[test]
fn the_readme_table_of_the_two_hopf_points_is_what_the_model_gives() {
    let hopf = hopf_points(&Parameters::default()).unwrap();
    assert_eq!(hopf.len(), 2);
    // (V_H, ω, dμ/dV, δ, max|ψ| per m/s) as the README prints them, to the digits it prints.
    let readme = [
        (0.1646, 4.835, 3.759, 0.0964, 122.5),
        (1.6581, 7.973, -0.473, 1.104, 1.345),
    ];
    for (h, (v, omega, slope, delta, psi)) in hopf.iter().zip(readme) {
        let near = |got: f64, want: f64, digits: f64| (got - want).abs() <= 0.5 * digits;
        assert!(near(h.speed, v, 1e-4), "V_H {}", h.speed);
        assert!(near(h.omega, omega, 1e-3), "omega {}", h.omega);
        assert!(near(h.dmu_dv, slope, 1e-3), "dmu/dV {}", h.dmu_dv);
        assert!(
            near(
                h.normal_form.delta(),
                delta,
                if delta < 1.0 { 1e-4 } else { 1e-3 }
            ),
            "delta {}",
            h.normal_form.delta()
        );
        assert!(
            near(
                h.psi_amplitude_slope(),
                psi,
                if psi > 100.0 { 0.1 } else { 1e-3 }
            ),
            "slope {}",
            h.psi_amplitude_slope()
        );
        assert!(h.normal_form.is_supercritical());
    }
}

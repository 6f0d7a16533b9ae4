//! The analysis of `caster_wheel::analysis` against long simulations of the packaged FMU.

mod support;

use caster_wheel::analysis::periodic::{settle, shoot};
use caster_wheel::analysis::{critical_real_part, hopf_points, HopfPoint};
use caster_wheel::dynamics::{OMEGA, PSI};
use caster_wheel::params::Parameters;
use caster_wheel::variables::RealVar;
use support::{Options, Steps};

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
    let run = support::simulate(support::packaged(), &opts).unwrap();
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
    for (h, distances) in [(&hopf[0], [1e-3, 5e-4]), (&hopf[1], [-0.02, -0.005])] {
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
        assert!((0.5..1.5).contains(&ratios[1]), "{ratios:?}");
    }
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
    let run = support::simulate(support::packaged(), &opts).unwrap();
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

//! The packaged FMU through its C ABI, with rust-fmi's importer: the full Co-Simulation sequence, independence
//! of the communication steps, and agreement with the same model called as a Rust library.
//!
//! Needs `target/fmu/CasterWheel.fmu` (`cargo xtask bundle`; `cargo xtask test` bundles first).

mod support;

use caster_wheel::analysis::periodic::limit_cycle;
use caster_wheel::params::Parameters;
use caster_wheel::signal::oscillation;
use caster_wheel::simulation::Simulation;
use caster_wheel::variables::{start_speed, start_state, RealVar, DEFAULT_TOLERANCE};
use support::fmi2::{Options, Steps, Trajectory};

fn default_run(steps: Steps) -> Trajectory {
    let traj = support::fmi2::simulate(
        support::fmi2::packaged(),
        &Options {
            steps,
            tolerance: Some(DEFAULT_TOLERANCE),
            ..Options::default()
        },
    )
    .unwrap();
    assert!(traj.stopped.is_none(), "{:?}", traj.stopped);
    traj
}

/// atol of the FMU's error control for each state at the default tolerance (tol × nominal).
fn state_tolerance() -> [f64; 3] {
    caster_wheel::simulation::NOMINALS.map(|n| n * DEFAULT_TOLERANCE)
}

#[test]
fn full_sequence_runs_the_default_experiment_without_complaint() {
    let traj = default_run(Steps::Fixed(1e-3));
    assert_eq!(traj.time.len(), 10_001);
    assert_eq!(*traj.time.last().unwrap(), 10.0);
    let errors: Vec<_> = traj
        .log
        .iter()
        .filter(|(l, _)| *l <= log::Level::Warn)
        .collect();
    assert!(errors.is_empty(), "{errors:?}");
    // V = 1 m/s lies in the unstable band: the 0.01 rad disturbance grows into a shimmy that crosses qL = 0.
    let max_psi = traj.values.iter().map(|r| r[0].abs()).fold(0.0, f64::max);
    assert!(max_psi > 0.05, "{max_psi}");
    // docs/measured.md's figures for the first 10 s: 23 located events, max|psi| over the last second 0.169 rad and
    // still growing.
    assert_eq!(traj.events().len(), 23);
    let late = traj.time.partition_point(|&t| t < 9.0);
    let late_psi = traj.values[late..]
        .iter()
        .map(|r| r[0].abs())
        .fold(0.0, f64::max);
    assert!((late_psi - 0.1686).abs() < 5e-4, "{late_psi}");
    // The regime output follows qL.
    for (row, regime) in traj.values.iter().zip(&traj.regime) {
        let q_crit = Parameters::default().q_crit();
        assert_eq!(
            *regime,
            caster_wheel::tyre::Region::of(row[2], q_crit).code()
        );
    }
}

/// Typical sizes of psi, Omega, qL, F, M, alpha in the default run: the units differences are measured in.
const SCALES: [f64; 6] = [0.1, 1.0, 0.01, 10.0, 1.0, 0.1];

/// Reproducible pseudo-random numbers in [0, 1) (xorshift64).
fn uniform(seed: &mut u64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// Step lengths from `draw` until they cover the 10 s run.
fn covering(mut draw: impl FnMut() -> f64) -> Vec<f64> {
    let (mut lengths, mut total) = (Vec::new(), 0.0);
    while total < 10.0 {
        lengths.push(draw());
        total += lengths.last().unwrap();
    }
    lengths
}

#[test]
fn results_do_not_depend_on_how_the_run_is_cut_into_communication_steps() {
    let reference = default_run(Steps::Fixed(1e-3));
    let at = |t: f64| -> [f64; 6] { reference.values[(t / 1e-3).round() as usize] };
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    // Whole milliseconds, 1 to 9 at random: every communication point is on the reference's grid.
    let on_grid = covering(|| (1.0 + (9.0 * uniform(&mut seed)).floor()) * 1e-3);
    // Anything from 0.1 ms to 9.9 ms.
    let anywhere = covering(|| 1e-4 + 9.8e-3 * uniform(&mut seed));
    assert!(on_grid.len() > 1800 && anywhere.len() > 1800);
    let mut worst: f64 = 0.0;
    for steps in [
        Steps::Fixed(7e-3),
        Steps::Fixed(10.0),
        Steps::Lengths(on_grid),
    ] {
        let run = default_run(steps.clone());
        for (t, row) in run.time.iter().zip(&run.values) {
            let k = (t / 1e-3).round();
            if (t / 1e-3 - k).abs() > 1e-6 {
                continue;
            }
            let want = at(*t);
            for i in 0..6 {
                worst = worst.max((row[i] - want[i]).abs() / SCALES[i]);
            }
        }
        assert_eq!(*run.time.last().unwrap(), 10.0, "{steps:?}");
    }
    // The internal steps are the same; only the last bits of the communication times differ (a sum of step
    // lengths against k·1 ms).
    eprintln!("cut into other steps: largest difference on the 1 ms grid, in units of the scales, {worst:e}");
    assert!(worst < 5e-12, "{worst:e}");
    // Off the grid, every point against the Rust library advanced continuously to the same times.
    let run = default_run(Steps::Lengths(anywhere));
    assert!(run.time.len() > 1800);
    let mut sim = Simulation::new(
        Parameters::default(),
        start_speed(),
        start_state(),
        0.0,
        DEFAULT_TOLERANCE,
    );
    let tol = state_tolerance();
    for (t, row) in run.time.iter().zip(&run.values).skip(1) {
        sim.advance_to(*t, |_| false).unwrap();
        for i in 0..3 {
            assert!(
                (row[i] - sim.state()[i]).abs() <= 1e-3 * tol[i],
                "t = {t}, state {i}: {} vs {}",
                row[i],
                sim.state()[i]
            );
        }
    }
}

#[test]
fn the_fmu_equals_the_rust_library_called_directly() {
    let traj = default_run(Steps::Fixed(1e-3));
    let mut sim = Simulation::new(
        Parameters::default(),
        start_speed(),
        start_state(),
        0.0,
        DEFAULT_TOLERANCE,
    );
    let mut events = 0;
    for (k, row) in traj.values.iter().enumerate().skip(1) {
        sim.advance_to(k as f64 * 1e-3, |_| {
            events += 1;
            false
        })
        .unwrap();
        let x = sim.state();
        let (f, m, alpha) = sim.outputs();
        let want = [x[0], x[1], x[2], f, m, alpha];
        for (i, (got, want)) in row.iter().zip(want).enumerate() {
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1e-3),
                "t = {}, {}: {got} vs {want}",
                k,
                i
            );
        }
    }
    assert_eq!(traj.events().len(), events);
}

#[test]
fn start_values_set_before_initialization_take_effect() {
    let base = default_run(Steps::Fixed(1e-2));
    let opts = Options {
        start_values: vec![(RealVar::psi, 0.05), (RealVar::d_t, 2.0)],
        steps: Steps::Fixed(1e-2),
        ..Options::default()
    };
    let damped = support::fmi2::simulate(support::fmi2::packaged(), &opts).unwrap();
    assert_eq!(damped.values[0][0], 0.05);
    let tail = |t: &Trajectory| {
        t.values[900..]
            .iter()
            .map(|r| r[0].abs())
            .fold(0.0, f64::max)
    };
    // With d_t = 2 the Routh-Hurwitz quadratic has no real root: no unstable band, the disturbance dies out.
    assert!(tail(&damped) < 0.1 * 0.05, "{}", tail(&damped));
    assert!(tail(&base) > 0.05);
}

#[test]
fn eight_threads_with_their_own_instances_give_the_sequential_results_bit_for_bit() {
    let opts = |i: usize| Options {
        start_values: vec![
            (RealVar::V, 0.5 + 0.15 * i as f64),
            (RealVar::psi, 0.01 + 0.01 * i as f64),
        ],
        steps: Steps::Fixed(1e-3),
        ..Options::default()
    };
    let bits =
        |t: &Trajectory| -> Vec<u64> { t.values.iter().flatten().map(|x| x.to_bits()).collect() };
    let sequential: Vec<Vec<u64>> = (0..8)
        .map(|i| bits(&support::fmi2::simulate(support::fmi2::packaged(), &opts(i)).unwrap()))
        .collect();
    let parallel: Vec<Vec<u64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..8)
            .map(|i| {
                s.spawn(move || {
                    bits(&support::fmi2::simulate(support::fmi2::packaged(), &opts(i)).unwrap())
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, (p, q)) in parallel.iter().zip(&sequential).enumerate() {
        assert!(p == q, "thread {i} differs from its sequential run");
    }
}

#[test]
fn the_default_experiment_ends_on_the_limit_cycle_the_analysis_finds() {
    let opts = Options::default_experiment();
    let traj = support::fmi2::simulate(support::fmi2::packaged(), &opts).unwrap();
    assert!(traj.stopped.is_none(), "{:?}", traj.stopped);
    let psi: Vec<f64> = traj.values.iter().map(|r| r[0]).collect();
    let reached = oscillation(&traj.time, &psi, 5).unwrap();
    // The cycle by shooting on the model itself, not through the FMU.
    let cycle = limit_cycle(&Parameters::default(), start_speed()).unwrap();
    // README: within 1e-4 after 35 s; the 1 ms samples resolve the peak to about 1e-6 relative.
    assert!(
        (reached.amplitude - cycle.max_psi).abs() < 1e-4 * cycle.max_psi,
        "{} vs {}",
        reached.amplitude,
        cycle.max_psi
    );
    assert!(
        (reached.frequency * cycle.period - 1.0).abs() < 1e-3,
        "{} Hz vs period {} s",
        reached.frequency,
        cycle.period
    );
    assert!((cycle.max_psi - 0.6712).abs() < 5e-5, "{}", cycle.max_psi);
    assert_eq!(traj.events().len(), 89);
    assert_eq!(traj.event_times().len(), 89);
}

/// The recording of the paper's model made before the moving carrier was added: every 100th point of the 40 s
/// default experiment, psi, Omega, qL, F, M, alpha as the bits of their f64 values. `CASTER_WHEEL_RECORD=1`
/// writes it anew (only ever from the FMU before a change of the model).
#[test]
fn the_paper_s_model_is_bit_identical_to_the_recording_made_before_the_carrier_inputs() {
    let opts = Options::default_experiment();
    let traj = support::fmi2::simulate(support::fmi2::packaged(), &opts).unwrap();
    let rows: Vec<String> = traj
        .values
        .iter()
        .step_by(100)
        .map(|r| {
            r.iter()
                .map(|v| format!("{:016x}", v.to_bits()))
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/paper_model.txt");
    if std::env::var_os("CASTER_WHEEL_RECORD").is_some() {
        std::fs::write(&path, rows.join("\n") + "\n").unwrap();
    }
    let recorded = std::fs::read_to_string(&path).unwrap();
    let recorded: Vec<&str> = recorded.lines().collect();
    assert_eq!(recorded.len(), 401);
    // Rust's sin and cos are the C runtime's. The recording is glibc's, bit for bit on both Linux platforms;
    // MinGW's msvcrt may round them differently in the last bit, which the solution carries along within a small
    // multiple of the tolerance (measured 3.5e-12 of the nominals over 40 s): there the bar is 1e-10 of each
    // variable's scale.
    let bit_for_bit = cfg!(target_os = "linux");
    let scales = [0.1, 1.0, 0.01, 10.0, 0.1, 0.1];
    for (k, (got, want)) in rows.iter().zip(&recorded).enumerate() {
        if bit_for_bit {
            assert_eq!(got, want, "row {k} (t = {} s)", k as f64 * 0.1);
            continue;
        }
        let value = |hex: &str| f64::from_bits(u64::from_str_radix(hex, 16).unwrap());
        for ((g, w), scale) in got.split(' ').zip(want.split(' ')).zip(scales) {
            let (g, w) = (value(g), value(w));
            assert!(
                (g - w).abs() <= 1e-10 * scale,
                "row {k} (t = {} s): {g} against {w}",
                k as f64 * 0.1
            );
        }
    }
}

//! The memory tyre's characteristic function against its definition integrated by quadrature, its static limit,
//! and its Hopf points against growth rates of the patch (`tyre::memory`, exact geometry) in simulation.

use super::*;

fn caster() -> (Parameters, MemoryTyre) {
    let p = Parameters::default();
    (
        p,
        MemoryTyre {
            cornering_stiffness: 180.3,
            a: p.a,
        },
    )
}

/// D by its definition: q(x) for ψ = e^{λt} integrated by Simpson's rule on 4000 intervals.
fn by_quadrature(p: &Parameters, t: &MemoryTyre, v: f64, lambda: Complex<f64>) -> Complex<f64> {
    let (a, l) = (t.a, p.l);
    let k = t.cornering_stiffness / (2.0 * a * a);
    let q = |x: f64| (a - l) * (-lambda * (a - x) / v).exp() + l - x;
    let n = 4000;
    let h = 2.0 * a / n as f64;
    let (mut f, mut m) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
    for i in 0..=n {
        let x = -a + i as f64 * h;
        let w = crate::analysis::simpson_weight(i, n);
        f += w * q(x);
        m += w * x * q(x);
    }
    let (f, m) = (k * f * h / 3.0, k * m * h / 3.0);
    p.inertia() * lambda * lambda + p.d_t * lambda + p.k_t - m + l * f
}

#[test]
fn the_characteristic_function_is_its_definition_integrated() {
    let (p, t) = caster();
    for (v, lambda) in [
        (0.05, Complex::new(-0.3, 12.0)),
        (1.0, Complex::new(0.2, 25.0)),
        (7.0, Complex::new(-1.0, 3.0)),
        (2.0, Complex::new(1e-7, 1e-6)),
    ] {
        let (closed, quad) = (
            characteristic(&p, &t, v, lambda),
            by_quadrature(&p, &t, v, lambda),
        );
        assert!(
            (closed - quad).norm() < 1e-9 * quad.norm().max(1.0),
            "V {v}, {lambda}: {closed} vs {quad}"
        );
    }
    // Static: k_t + C (l + a/3).
    let d0 = characteristic(&p, &t, 1.0, Complex::new(0.0, 0.0));
    assert!(
        (d0.re - (p.k_t + t.cornering_stiffness * (p.l + t.a / 3.0))).abs() < 1e-12 && d0.im == 0.0
    );
}

/// ψ of the caster towed at `v` from ψ0 on the patch of `cells` cells with nothing sliding: (t, ψ).
fn simulate(
    p: &Parameters,
    t: &MemoryTyre,
    v: f64,
    psi0: f64,
    cells: usize,
    t_end: f64,
) -> Vec<(f64, f64)> {
    let brush = tyre::Brush {
        cornering_stiffness: t.cornering_stiffness,
        sliding_force: 1e9,
        a: t.a,
        sigma: 1.0,
    };
    towed_run(p, &tyre::MemoryBrush::new(&brush, cells), v, psi0, t_end)
        .into_iter()
        .map(|(time, psi, _)| (time, psi))
        .collect()
}

/// The envelope's growth rate over the run's second half: the log slope of |ψ|'s peaks, 1/s.
fn growth(run: &[(f64, f64)]) -> f64 {
    let half = &run[run.len() / 2..];
    let peaks: Vec<(f64, f64)> = half
        .windows(3)
        .filter(|w| w[1].1.abs() > w[0].1.abs() && w[1].1.abs() >= w[2].1.abs())
        .map(|w| (w[1].0, w[1].1.abs().ln()))
        .collect();
    let (first, last) = (peaks[0], peaks[peaks.len() - 1]);
    (last.1 - first.1) / (last.0 - first.0)
}

#[test]
fn the_unstable_bands_are_where_the_patch_grows_in_simulation() {
    // A lightly damped caster (d_t = 0.1 N m s/rad) on a longer trail (l = 0.1 m): the memory tyre's delay opens
    // narrow unstable bands at low speed (measured: 0.0992-0.1060 and 0.1741-0.2528 m/s, about 16 rad/s).
    let (mut p, t) = caster();
    p.d_t = 0.1;
    p.l = 0.1;
    let points = hopf_points(&p, &t, 0.05, 10.0, 60);
    eprintln!("d_t 0.1, l 0.1: {points:?}");
    let bands: Vec<(f64, f64, f64)> = points
        .windows(2)
        .filter(|w| w[0].2 && !w[1].2)
        .map(|w| (w[0].0, w[1].0, w[0].1))
        .collect();
    assert_eq!(bands.len(), 2, "{points:?}");
    // In a band and between them: the simulated envelope (the tracked patch, exact geometry, nothing sliding)
    // grows where a root pair is in the right half-plane, at the rate of its real part.
    let (lo, hi, w) = bands[1];
    for (v, unstable) in [(0.5 * (lo + hi), true), (0.14, false), (0.3, false)] {
        let rate = growth(&simulate(&p, &t, v, 1e-5, 80, 6.0));
        assert_eq!(rate > 0.0, unstable, "V {v}: growth {rate}");
        assert_eq!(
            unstable_roots(&p, &t, v),
            Some(if unstable { 2 } else { 0 })
        );
        if unstable {
            let root = root_near(&p, &t, v, Complex::new(0.0, w)).expect("the unstable pair");
            eprintln!("V {v}: root {root}, simulated growth {rate}");
            assert!(
                (root.re - rate).abs() < 0.05 * root.re,
                "V {v}: root {root} against growth {rate}"
            );
        }
    }
}

#[test]
fn with_table_1_the_memory_tyre_keeps_straight_towing_stable_where_the_semi_stationary_tyre_shimmies(
) {
    // Table 1's caster shimmies on the semi-stationary tyre from 0.165 to 1.658 m/s; on the memory tyre (the same
    // C = f1 sigma and a) the straight line is stable from 0.05 to 10 m/s, and a simulated start decays.
    let (p, t) = caster();
    let (lower, upper) = crate::stability::critical_speeds(&p);
    assert!((lower - 0.1646).abs() < 1e-4 && (upper - 1.6581).abs() < 1e-4);
    assert!(hopf_points(&p, &t, 0.05, 10.0, 60).is_empty());
    for v in [0.1, 1.0, 5.0] {
        assert_eq!(unstable_roots(&p, &t, v), Some(0), "V {v}");
    }
    assert!(growth(&simulate(&p, &t, 1.0, 1e-4, 40, 3.0)) < -1.0);
}

/// ψ at `t_end` of the caster towed at `v` from `psi0` with sliding at μF_z = `slide`, on the grid patch of
/// `eulerian` (`n` intervals), by the same RK4 as [`towed_run`] (a quarter cell a step).
fn grid_run(
    p: &Parameters,
    t: &MemoryTyre,
    slide: f64,
    v: f64,
    psi0: f64,
    n: usize,
    t_end: f64,
) -> f64 {
    use super::eulerian::{Frame, GridPatch};
    let frame = |time: f64, psi: f64| Frame {
        p: [v * time - p.l * psi.cos(), -p.l * psi.sin()],
        psi,
    };
    let mut patch = GridPatch::new(t.cornering_stiffness, slide, t.a, n, frame(0.0, psi0));
    let rate = |patch: &GridPatch, time: f64, x: [f64; 2]| {
        let (f, m) = patch.loads(frame(time, x[0]));
        [
            x[1],
            (m - p.l * f - p.d_t * x[1] - p.k_t * x[0]) / p.inertia(),
        ]
    };
    let h = 2.0 * t.a / n as f64 / (4.0 * v);
    let steps = (t_end / h).round() as usize;
    let mut x = [psi0, 0.0];
    for i in 0..steps {
        let time = i as f64 * h;
        x = rk4_step(x, time, h, |s, y| rate(&patch, s, y));
        patch.advance(frame(time + h, x[0]));
    }
    x[0]
}

#[test]
fn the_grid_patch_and_the_tracked_bristles_agree_through_sliding() {
    // The lightly damped caster in its band from 0.3 rad with a third of Table 1's μF_z, sliding over up to 9% of
    // the patch: ψ at 2 s from the tracked bristles (tyre::memory) and from the grid patch (semi-Lagrangian, no
    // shared code), each by the same RK4. Measured: tracked −0.0071744, −0.0072302, −0.0072418, −0.0072444 at
    // 40–320 cells (order 2.2, Richardson −0.0072453); grid −0.0074809, −0.0074862, −0.0073886, −0.0073223
    // (order about 1, towards the same limit): the two differ by 3.1e-4, 2.6e-4, 1.5e-4, 7.8e-5.
    let (mut p, t) = caster();
    p.d_t = 0.1;
    let (v, psi0, t_end, slide) = (0.15, 0.3, 2.0, 60.0);
    let brush = tyre::Brush {
        cornering_stiffness: t.cornering_stiffness,
        sliding_force: slide,
        a: t.a,
        sigma: 1.0,
    };
    let (mut tracked, mut grid, mut sliding) = (Vec::new(), Vec::new(), 0.0_f64);
    for n in [40, 80, 160, 320] {
        let run = towed_run(&p, &tyre::MemoryBrush::new(&brush, n), v, psi0, t_end);
        let at = run
            .iter()
            .min_by(|a, b| (a.0 - t_end).abs().total_cmp(&(b.0 - t_end).abs()))
            .unwrap();
        assert!((at.0 - t_end).abs() < 1e-9, "{}", at.0);
        sliding = run.iter().fold(sliding, |s, r| s.max(r.2));
        tracked.push(at.1);
        grid.push(grid_run(&p, &t, slide, v, psi0, n, t_end));
    }
    eprintln!("psi at {t_end} s: tracked {tracked:?}, grid {grid:?}, sliding up to {sliding}");
    assert!(sliding > 0.05, "{sliding}");
    let steps: Vec<f64> = tracked.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    for w in steps.windows(2) {
        assert!((w[0] / w[1]).log2() > 1.7, "tracked: {tracked:?}");
    }
    let apart: Vec<f64> = tracked
        .iter()
        .zip(&grid)
        .map(|(a, b)| (a - b).abs())
        .collect();
    for w in apart[1..].windows(2) {
        assert!(w[1] < 0.6 * w[0], "apart {apart:?}");
    }
    assert!(apart[3] < 1e-4, "{apart:?}");
}

#[test]
fn the_fmu_s_critical_speeds_are_the_first_onset_and_the_last_end_of_the_bands() {
    // d_t = 0.1: one band, 0.1285–0.1758 m/s; Table 1: none.
    let (mut p, t) = caster();
    assert_eq!(critical_speeds(&p, &t), (0.0, 0.0));
    p.d_t = 0.1;
    let points = hopf_points(&p, &t, 0.05, 10.0, 200);
    assert_eq!(points.len(), 2, "{points:?}");
    let (lower, upper) = critical_speeds(&p, &t);
    assert!(
        (lower - points[0].0).abs() < 1e-8 && points[0].2,
        "{lower} {points:?}"
    );
    assert!(
        (upper - points[1].0).abs() < 1e-8 && !points[1].2,
        "{upper} {points:?}"
    );
    assert!((0.12..0.13).contains(&lower) && (0.17..0.18).contains(&upper));
}

#[test]
fn below_the_band_s_onset_the_straight_line_and_a_sliding_shimmy_are_both_stable() {
    // d_t = 0.1: the band's onset 0.1285 m/s; 0.8% below it the straight line is linearly stable and a start at
    // 0.01 rad dies out, while one at 0.535 rad ends on the large sliding shimmy of the band (`examples/memory.rs
    // --fold`: followed down from the onset it lives to 0.1159 m/s; from an undeformed patch it is reached to
    // 0.1265).
    use crate::dynamics::{Carrier, State};
    use crate::memory_simulation::MemorySimulation;
    let (mut p, t) = caster();
    p.d_t = 0.1;
    let v = 0.1275;
    assert_eq!(unstable_roots(&p, &t, v), Some(0));
    let brush = tyre::MemoryBrush::new(
        &tyre::Brush {
            cornering_stiffness: t.cornering_stiffness,
            sliding_force: 180.0,
            a: t.a,
            sigma: 1.0,
        },
        40,
    );
    let largest = |psi0: f64, from: f64, to: f64| {
        let mut sim = MemorySimulation::new(
            p,
            brush,
            (Carrier::towed(v), Carrier::default()),
            State::new(psi0, 0.0, 0.0),
            0.0,
        );
        let mut m = 0.0_f64;
        for i in 1..=(to / 0.01).round() as usize {
            let time = 0.01 * i as f64;
            sim.advance_to(time).unwrap();
            if time > from {
                m = m.max(sim.state()[0].abs());
            }
        }
        m
    };
    let (small, large) = (largest(0.01, 140.0, 150.0), largest(0.535, 140.0, 150.0));
    assert!(small < 0.003 && large > 0.5, "{small} {large}");
}

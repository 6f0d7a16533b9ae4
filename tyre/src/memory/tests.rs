//! The memory brush against the brush model's closed form in steady rolling (eqs. 5-6 with the brush
//! coefficients and tan α for q_L / σ), its convergence order in the cells, and the consistency of its two
//! halves (the trial loads and the committed patch).

use super::*;
use crate::Region;

use crate::brush::caster_brush as brush;

/// The patch after rolling long enough (5 patch lengths) at constant heading `heading` and slip `alpha`
/// (the contact centre's velocity at −alpha from the heading, so q grows as tan α towards the trailing edge),
/// advanced at `per_cell` poses a cell.
fn steady(cells: usize, alpha: f64, heading: f64, per_cell: usize) -> (MemoryBrush, Patch) {
    let m = MemoryBrush::new(&brush(), cells);
    let pose = Pose {
        p: [1.0, -2.0],
        heading,
    };
    let mut patch = Patch::undeformed(&m, pose);
    roll(&m, &mut patch, alpha, per_cell);
    (m, patch)
}

/// `patch` rolled on 5 patch lengths of `m` at its heading and slip `alpha`, at `per_cell` poses a cell.
fn roll(m: &MemoryBrush, patch: &mut Patch, alpha: f64, per_cell: usize) {
    let mut pose = patch.pose();
    let dir = pose.heading - alpha;
    let ds = m.spacing() / per_cell as f64;
    let steps = (10.0 * m.a / ds).ceil() as usize;
    for _ in 0..steps {
        pose.p = [pose.p[0] + ds * dir.cos(), pose.p[1] + ds * dir.sin()];
        patch.advance(m, pose);
    }
}

/// The brush model's force and torque at slip tan α: the semi-stationary tyre's polynomial at q_L = σ tan α.
fn closed_form(alpha: f64) -> (f64, f64) {
    closed_form_of(&brush(), alpha)
}

/// [`closed_form`] of the brush `b`.
fn closed_form_of(b: &Brush, alpha: f64) -> (f64, f64) {
    let tyre = b.tyre();
    let q = b.sigma * alpha.tan();
    let t = tyre.forces(Region::of(q, tyre.q_crit), q);
    (t.force, t.torque)
}

#[test]
fn steady_rolling_is_the_brush_model_through_partial_to_full_sliding() {
    let b = brush();
    let full = (3.0 * b.sliding_force / b.cornering_stiffness).atan();
    for fraction in [-1.1, -0.7, -0.2, 0.05, 0.3, 0.6, 0.9, 1.1] {
        let alpha = fraction * full;
        // Exact at any resolution: the sticking part is straight, and the kink and the sliding part are
        // integrated as what they are.
        for cells in [5, 17, 80] {
            let (m, patch) = steady(cells, alpha, 0.3, 3);
            let got = patch.loads(&m, patch.pose());
            let (f, t) = closed_form(alpha);
            let scale = b.sliding_force;
            assert!(
                (got.force - f).abs() < 1e-9 * scale,
                "alpha {alpha}, {cells}: F {} vs {f}",
                got.force
            );
            assert!(
                (got.torque - t).abs() < 1e-9 * scale * b.a,
                "alpha {alpha}, {cells}: M {} vs {t}",
                got.torque
            );
        }
        let (m, patch) = steady(80, alpha, 0.3, 3);
        let got = patch.loads(&m, patch.pose());
        // The sliding zone of the closed form: from x_s = 4 a³ k tan α / (3 μF_z) − a back to the trailing edge.
        let x_s =
            (4.0 * m.a.powi(3) * m.k * alpha.tan().abs() / (3.0 * b.sliding_force) - m.a).min(m.a);
        let sliding = (x_s + m.a) / (2.0 * m.a);
        assert!(
            (got.sliding_fraction - sliding).abs() < 2.0 / 80.0,
            "{} vs {sliding}",
            got.sliding_fraction
        );
    }
}

/// The heading swinging as ψ = A sin(ω t) while P moves along X at V, advanced at `per_cell` poses a cell, to
/// time `t_end`: the loads there.
fn swinging(cells: usize, amplitude: f64, per_cell: usize, t_end: f64) -> PatchLoads {
    let m = MemoryBrush::new(&brush(), cells);
    let (v, w) = (1.0, 2.0 * std::f64::consts::PI * 3.0);
    let at = |t: f64| Pose {
        p: [v * t, 0.0],
        heading: amplitude * (w * t).sin(),
    };
    let mut patch = Patch::undeformed(&m, at(0.0));
    let dt = m.spacing() / (v * per_cell as f64);
    let steps = (t_end / dt).round() as usize;
    for k in 1..=steps {
        patch.advance(&m, at(k as f64 * dt));
    }
    patch.loads(&m, at(steps as f64 * dt))
}

#[test]
fn a_swinging_wheel_converges_at_second_order_in_the_cells_and_the_pose_step() {
    // 3 Hz at 1 m/s with 0.4 rad of swing: the patch slides over part of each swing (7% of it at the end).
    // Self-convergence at a fixed time: successive differences fall by 4 as the cell or the pose step halves
    // (measured: cells 10 to 320 at 8 poses a cell, differences 4.9e-2, 1.6e-2, 4.1e-3, 9.4e-4, 2.5e-4 N of
    // 40.838 N; poses 2 to 32 a cell at 80 cells, 2.5e-4, 6.3e-5, 1.6e-5, 4.6e-6 N).
    let forces = |runs: Vec<PatchLoads>| runs.iter().map(|r| r.force).collect::<Vec<_>>();
    let by_cells = forces(
        [10, 20, 40, 80, 160, 320]
            .iter()
            .map(|&n| swinging(n, 0.4, 8, 0.5))
            .collect(),
    );
    let by_step = forces(
        [2, 4, 8, 16, 32]
            .iter()
            .map(|&p| swinging(80, 0.4, p, 0.5))
            .collect(),
    );
    eprintln!("swinging, F by cells {by_cells:?}; by poses a cell {by_step:?}");
    assert!(swinging(80, 0.4, 8, 0.5).sliding_fraction > 0.03);
    for (name, f) in [("cells", &by_cells), ("pose step", &by_step)] {
        let diffs: Vec<f64> = f.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
        let orders: Vec<f64> = diffs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        let last = &orders[orders.len() - 2..];
        assert!(
            last.iter().all(|o| (1.6..2.6).contains(o)),
            "{name}: {diffs:?}, orders {orders:?}"
        );
    }
}

#[test]
fn advancing_to_a_pose_keeps_the_loads_the_trial_gave_there() {
    // The trial takes the trace since the last pose as straight and each bristle as sticking from where it was,
    // held to its limit; the commit lays bristles on that trace and projects the sliding ones onto the same
    // limit: the loads at the pose do not jump when it is committed (the integrator's right-hand side is
    // continuous across its steps).
    for alpha in [0.02, 0.2, 0.6] {
        let (m, mut patch) = steady(40, alpha, 0.1, 3);
        let before = patch.pose();
        let pose = Pose {
            p: [
                before.p[0] + 0.2 * m.spacing(),
                before.p[1] + 0.05 * m.spacing(),
            ],
            heading: before.heading + 0.01,
        };
        let trial = patch.loads(&m, pose);
        patch.advance(&m, pose);
        let committed = patch.loads(&m, pose);
        assert!(
            (trial.force - committed.force).abs() < 1e-9 * trial.force.abs(),
            "{trial:?} {committed:?}"
        );
        assert!(
            (trial.torque - committed.torque).abs() < 1e-9 * trial.torque.abs(),
            "{trial:?} {committed:?}"
        );
    }
}

#[test]
fn a_sticking_bristle_stays_where_it_was_laid() {
    // At a small slip nothing slides: every tip keeps its ground point, whatever the wheel does meanwhile.
    let (m, mut patch) = steady(20, 0.01, 0.0, 2);
    let tips: Vec<[f64; 2]> = patch.tips().to_vec();
    let pose = Pose {
        p: [patch.pose().p[0] + 1e-3, patch.pose().p[1]],
        heading: 0.002,
    };
    patch.advance(&m, pose);
    let kept = tips.iter().filter(|g| patch.tips().contains(g)).count();
    assert!(kept + 1 >= tips.len() - 1, "{kept} of {} kept", tips.len());
}

#[test]
fn an_undeformed_patch_and_every_advanced_one_pass_the_check_a_restored_one_gets() {
    // At any resolution and heading the start patch is one `advance` could have left (with rounding the
    // cells-th bristle may already lie past the trailing edge: it is then the last), and so is every patch
    // a rolling, swinging wheel leaves.
    for cells in 2..=120 {
        let b = MemoryBrush::new(&brush(), cells);
        for heading in [0.0, 0.3, -2.0] {
            let pose = Pose {
                p: [1.7, -0.4],
                heading,
            };
            let mut patch = Patch::undeformed(&b, pose);
            patch
                .check(&b)
                .unwrap_or_else(|e| panic!("{cells} cells at {heading}: {e}"));
            for k in 1..=3 * cells {
                let s = k as f64 * b.spacing() / 3.0;
                let psi = heading + 0.2 * (5.0 * s).sin();
                let p = [1.7 + s * heading.cos(), -0.4 + s * heading.sin()];
                patch.advance(&b, Pose { p, heading: psi });
                patch
                    .check(&b)
                    .unwrap_or_else(|e| panic!("{cells} cells, step {k}: {e}"));
            }
        }
    }
}

/// The caster's brush at `ratio` times its nominal load (μ = 1), by the load law.
fn loaded(ratio: f64) -> Brush {
    let b = brush();
    crate::LoadLaw {
        nominal_load: b.sliding_force,
        peak_load_ratio: crate::load::DEFAULT_PEAK_LOAD_RATIO,
    }
    .brush_at(&b, ratio * b.sliding_force)
}

#[test]
fn reloading_the_same_tyre_changes_nothing() {
    let (m, mut patch) = steady(40, 0.3, 0.2, 3);
    let before = patch.clone();
    patch.reload(&m, &m);
    assert_eq!(patch, before);
}

#[test]
fn a_heavier_load_keeps_the_tips_on_the_ground_and_lays_the_new_tread_undeformed() {
    // At a small slip only a sliver at the trailing edge slides before, and nothing after (the limit grows with
    // the load): the deformation of the old patch is kept on the ground and the tread that touches down ahead of
    // +a0 and behind −a0 carries none, so the loads are the old integrals with the new stiffness, the old loads
    // times k1 / k0. Exact for the straight part and the kink; the sliver's arc (1e-4 m) is kept as chords a new
    // cell apart at most, here one: 1.6e-6 of the loads at every resolution.
    for (cells, ratio, heading) in [
        (10, 1.5, 0.2),
        (20, 1.05, -1.0),
        (40, 3.0, 2.5),
        (80, 1.5, 0.2),
    ] {
        let (m0, mut patch) = steady(cells, 0.004, heading, 3);
        let old = patch.loads(&m0, patch.pose());
        let m1 = MemoryBrush::new(&loaded(ratio), cells);
        assert!(m1.a > m0.a && m1.k != m0.k && old.sliding_fraction > 0.0);
        patch.reload(&m0, &m1);
        patch.check(&m1).unwrap();
        let new = patch.loads(&m1, patch.pose());
        let scale = m1.k / m0.k;
        let error = [
            new.force / (scale * old.force) - 1.0,
            new.torque / (scale * old.torque) - 1.0,
        ];
        assert!(
            error.iter().all(|e| e.abs() < 3e-6),
            "{cells} cells, x{ratio}: {error:?}"
        );
        assert_eq!(new.sliding_fraction, 0.0);
        // The ends laid again are resolved: a bristle every new spacing (a quarter more past the trailing edge).
        let spacing = patch
            .tips()
            .windows(2)
            .map(|w| (w[0][0] - w[1][0]).hypot(w[0][1] - w[1][1]))
            .fold(0.0f64, f64::max);
        assert!(spacing <= 1.25 * m1.spacing() * (1.0 + 1e-9), "{spacing}");
    }
}

#[test]
fn a_lighter_load_lifts_the_ends_and_holds_the_rest_to_the_new_limit() {
    // The old sticking deformation q = (a0 − x) tan α over the shorter patch [−a1, a1], held to the new limit,
    // which is 0 at the new edges: the loads against the integrals of min(q, q_max1) by a fine midpoint rule.
    let alpha: f64 = 0.01;
    let (m0, mut patch) = steady(40, alpha, 0.4, 3);
    for ratio in [0.6, 0.3] {
        let m1 = MemoryBrush::new(&loaded(ratio), 40);
        let mut shrunk = patch.clone();
        shrunk.reload(&m0, &m1);
        shrunk.check(&m1).unwrap();
        let got = shrunk.loads(&m1, shrunk.pose());
        let n = 200_000;
        let (mut f, mut t) = (0.0, 0.0);
        for i in 0..n {
            let x = -m1.a + (i as f64 + 0.5) * 2.0 * m1.a / n as f64;
            let q = ((m0.a - x) * alpha.tan()).min(m1.q_max(x));
            f += q;
            t += x * q;
        }
        let dx = 2.0 * m1.a / n as f64;
        let (f, t) = (m1.k * f * dx, m1.k * t * dx);
        assert!(
            (got.force - f).abs() < 1e-6 * f.abs(),
            "{ratio}: {} vs {f}",
            got.force
        );
        assert!(
            (got.torque - t).abs() < 1e-6 * t.abs(),
            "{ratio}: {} vs {t}",
            got.torque
        );
        assert!(got.sliding_fraction > 0.0);
    }
    // Rolled on, the patch is the new load's.
    let m1 = MemoryBrush::new(&loaded(0.6), 40);
    patch.reload(&m0, &m1);
    roll(&m1, &mut patch, alpha, 3);
    patch.check(&m1).unwrap();
}

#[test]
fn rolled_on_after_a_load_step_the_patch_is_the_brush_model_at_the_new_load() {
    // The memory of the old load leaves with its bristles: 5 patch lengths on, the loads are eqs. 5-6 with the
    // brush coefficients at the new load, through partial to full sliding, growing and shrinking.
    let full = (3.0 * brush().sliding_force / brush().cornering_stiffness).atan();
    for ratio in [0.4, 0.9, 1.3, 2.5] {
        let b1 = loaded(ratio);
        for fraction in [-0.8, 0.1, 0.5, 1.2] {
            let alpha = fraction * full;
            for cells in [9, 40] {
                let (m0, mut patch) = steady(cells, alpha, -0.7, 3);
                let m1 = MemoryBrush::new(&b1, cells);
                patch.reload(&m0, &m1);
                roll(&m1, &mut patch, alpha, 3);
                let got = patch.loads(&m1, patch.pose());
                let (f, t) = closed_form_of(&b1, alpha);
                let scale = b1.sliding_force;
                assert!(
                    (got.force - f).abs() < 1e-9 * scale,
                    "{ratio} {alpha} {cells}: {got:?} vs {f}"
                );
                assert!(
                    (got.torque - t).abs() < 1e-9 * scale * b1.a,
                    "{ratio} {alpha} {cells}: {got:?} vs {t}"
                );
            }
        }
    }
}

#[test]
fn a_reloaded_patch_passes_the_check_a_restored_one_gets() {
    // Loads a rounding apart, far apart, each way, at any resolution and heading; and rolled on from there.
    for cells in [2, 3, 11, 40, 120] {
        for heading in [0.0, 0.3, -2.0] {
            for ratio in [1.0 + 1e-15, 1.0 - 1e-15, 1.0 + 1e-7, 0.999, 0.2, 1.7, 4.0] {
                let (m0, mut patch) = steady(cells, 0.05, heading, 2);
                let m1 = MemoryBrush::new(&loaded(ratio), cells);
                patch.reload(&m0, &m1);
                patch
                    .check(&m1)
                    .unwrap_or_else(|e| panic!("{cells} cells at {heading}, x{ratio}: {e}"));
                roll(&m1, &mut patch, 0.05, 2);
                patch.check(&m1).unwrap_or_else(|e| {
                    panic!("{cells} cells at {heading}, x{ratio}, rolled: {e}")
                });
            }
        }
    }
}

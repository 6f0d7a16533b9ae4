//! DOP853 against closed forms and its own persistence.

use super::tableau::*;
use super::*;
use nalgebra::Vector2;

fn tol(t: f64) -> Tolerances<2> {
    Tolerances {
        rtol: t,
        atol: Vector2::repeat(t),
    }
}

/// The harmonic oscillator y'' = −y with y = (sin t, cos t).
fn oscillator(_t: f64, y: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(y[1], -y[0])
}

#[test]
fn row_sums_equal_nodes() {
    // Consistency of the published tableau: Σ_j a_sj = c_s for every stage, and Σ b = 1.
    for s in 1..STAGES_DENSE {
        let sum: f64 = A[s].iter().sum();
        assert!((sum - C[s]).abs() < 1e-13, "stage {s}: {sum} vs {}", C[s]);
    }
    assert!((E5.iter().sum::<f64>()).abs() < 1e-13);
    assert!((E3.iter().sum::<f64>()).abs() < 1e-13);
}

/// Fixed steps of size h over [0, 10]: the error must fall like h^8 (steps large enough to stay clear of
/// round-off).
#[test]
fn eighth_order_convergence_on_a_smooth_problem() {
    let mut errors = Vec::new();
    for n in [10, 20, 40] {
        let h = 10.0 / n as f64;
        let y0 = Vector2::new(0.0, 1.0);
        let mut rk = Dop853::new(0.0, y0, oscillator(0.0, &y0), tol(1e30));
        for _ in 0..n {
            rk.h = h;
            rk.step(&mut oscillator).unwrap();
        }
        let exact = Vector2::new(10f64.sin(), 10f64.cos());
        errors.push((rk.y() - exact).norm());
    }
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (7.5..9.0).contains(&order),
            "observed order {order} from {errors:?}"
        );
    }
}

#[test]
fn adaptive_error_follows_the_tolerance_and_dense_output_is_accurate() {
    for t in [1e-6, 1e-9, 1e-12] {
        let y0 = Vector2::new(0.0, 1.0);
        let mut rk = Dop853::new(0.0, y0, oscillator(0.0, &y0), tol(t));
        let mut worst_dense: f64 = 0.0;
        while rk.t() < 10.0 {
            rk.step(&mut oscillator).unwrap();
            let d = rk.dense().unwrap();
            for i in 1..8 {
                let ti = d.t_start() + (d.t_end() - d.t_start()) * i as f64 / 8.0;
                let e = (d.eval(ti) - Vector2::new(ti.sin(), ti.cos())).norm();
                worst_dense = worst_dense.max(e);
                assert_eq!(d.eval_component(ti, 0), d.eval(ti)[0]);
            }
        }
        let d = rk.dense().unwrap();
        let err = (d.eval(10.0) - Vector2::new(10f64.sin(), 10f64.cos())).norm();
        assert!(
            err < 200.0 * t && worst_dense < 200.0 * t,
            "tol {t}: end {err}, dense {worst_dense}"
        );
    }
}

#[test]
fn event_located_to_1e_12_seconds() {
    // sin t crosses 1/2 upwards at t = π/6 and 13π/6.
    let y0 = Vector2::new(0.0, 1.0);
    // A tolerance well below the 1e-12 s asked of the location, so the test measures the location.
    let mut rk = Dop853::new(0.0, y0, oscillator(0.0, &y0), tol(1e-14));
    let mut found = Vec::new();
    while rk.t() < 8.0 {
        let (t0, above0) = (rk.t(), rk.y()[0] >= 0.5);
        rk.step(&mut oscillator).unwrap();
        let d = *rk.dense().unwrap();
        if !above0 && d.eval_component(d.t_end(), 0) >= 0.5 {
            let (lo, hi) = bisect(t0, d.t_end(), 1e-13, |t| d.eval_component(t, 0) >= 0.5);
            found.push(hi);
            assert!(hi - lo <= 1e-13);
        }
    }
    let exact = [
        std::f64::consts::PI / 6.0,
        13.0 * std::f64::consts::PI / 6.0,
    ];
    assert_eq!(found.len(), 2);
    for (f, e) in found.iter().zip(exact) {
        assert!((f - e).abs() < 1e-12, "{f} vs {e}: {}", f - e);
    }
}

#[test]
fn non_finite_trial_is_rejected_and_underflow_reported() {
    // y' = y² blows up at t = 1 from y(0) = 1: steps shrink, then the step size underflows.
    let mut f = |_t: f64, y: &Vector2<f64>| Vector2::new(y[0] * y[0], 0.0);
    let y0 = Vector2::new(1.0, 0.0);
    let mut rk = Dop853::new(0.0, y0, f(0.0, &y0), tol(1e-8));
    let err = loop {
        if let Err(e) = rk.step(&mut f) {
            break e;
        }
        assert!(rk.y()[0].is_finite());
    };
    let StepError::StepSizeUnderflow { t, .. } = err;
    assert!((t - 1.0).abs() < 1e-6, "stopped at {t}");
}

/// A component with an infinite absolute tolerance is left out of the error control: the oscillator with a
/// constant third component (a speed held) takes the oscillator's own steps, bit for bit, and the state is sound.
#[test]
fn a_component_with_infinite_tolerance_leaves_the_steps_unchanged() {
    use nalgebra::Vector3;
    let y0 = Vector2::new(0.0, 1.0);
    let mut alone = Dop853::new(0.0, y0, oscillator(0.0, &y0), tol(1e-9));
    let held = |_t: f64, y: &Vector3<f64>| Vector3::new(y[1], -y[0], 0.0);
    let z0 = Vector3::new(0.0, 1.0, 20.0);
    let tol3 = Tolerances {
        rtol: 1e-9,
        atol: Vector3::new(1e-9, 1e-9, f64::INFINITY),
    };
    let mut with = Dop853::new(0.0, z0, held(0.0, &z0), tol3);
    for _ in 0..50 {
        alone.step(&mut oscillator).unwrap();
        with.step(&mut |t, y| held(t, y)).unwrap();
        assert_eq!(alone.t(), with.t());
        assert_eq!(
            (alone.y()[0], alone.y()[1], 20.0),
            (with.y()[0], with.y()[1], with.y()[2])
        );
    }
    assert_eq!(with.soundness(), Ok(()));
    // Counted as a controlled component the steps change (the norms' means over three).
    let mut counted = Dop853::new(
        0.0,
        z0,
        held(0.0, &z0),
        Tolerances {
            atol: Vector3::repeat(1e-9),
            ..tol3
        },
    );
    counted.step(&mut |t, y| held(t, y)).unwrap();
    counted.step(&mut |t, y| held(t, y)).unwrap();
    let mut two = Dop853::new(0.0, y0, oscillator(0.0, &y0), tol(1e-9));
    two.step(&mut oscillator).unwrap();
    two.step(&mut oscillator).unwrap();
    assert_ne!(counted.t(), two.t());
}

/// y' = 1 before t = 1/3 and y' = −2 y after: stepped up to the jump with `step_until`, the run is accurate to the
/// tolerance across it, lands on it exactly and no stage samples the other side (which would leave an error of the
/// jump's size); stepped across it with `step`, the error control has to find the jump.
#[test]
fn a_step_until_a_time_event_lands_on_it_and_samples_nothing_past_it() {
    let t_s = 1.0 / 3.0;
    let mut jump = |t: f64, y: &Vector2<f64>| {
        if t <= t_s {
            Vector2::new(1.0, 0.0)
        } else {
            -2.0 * y
        }
    };
    let exact = |t: f64| Vector2::new(t_s * (-2.0 * (t - t_s)).exp(), 0.0);
    let y0 = Vector2::zeros();
    let mut rk = Dop853::new(0.0, y0, jump(0.0, &y0), tol(1e-10));
    let mut reached = false;
    let mut past = false;
    while rk.t() < t_s {
        let mut rhs = |t: f64, y: &Vector2<f64>| {
            past |= t > t_s;
            jump(t, y)
        };
        rk.step_until(t_s, &mut rhs).unwrap();
        reached |= rk.t() == t_s;
    }
    assert!(reached && !past, "reached {reached}, sampled past {past}");
    assert_eq!(rk.dense().unwrap().t_end(), t_s);
    assert!(
        rk.next_step_size() > 1e-3,
        "the step size shrank to {}",
        rk.next_step_size()
    );
    // The integrator restarts on the other side, as at an event.
    let y = *rk.y();
    rk.restart(t_s, y, -2.0 * y);
    while rk.t() < 2.0 {
        rk.step(&mut jump).unwrap();
    }
    let err = (rk.dense().unwrap().eval(2.0) - exact(2.0)).norm();
    assert!(err < 1e-9, "error {err:e} at t = 2");
    // An unlimited step tried past the jump is not taken there (the limit holds only when it is reached).
    let mut free = Dop853::new(0.0, y0, jump(0.0, &y0), tol(1e-10));
    free.step_until(f64::INFINITY, &mut jump).unwrap();
    let mut plain = Dop853::new(0.0, y0, jump(0.0, &y0), tol(1e-10));
    plain.step(&mut jump).unwrap();
    assert_eq!((free.t(), free.y()), (plain.t(), plain.y()));
}

/// Wherever the time event lies, the capped step ends on it exactly: t0 + (t_max − t0) need not round to t_max
/// where the step starts before t_max / 2 (a first step from near 0, long at a loose tolerance).
#[test]
fn a_capped_step_ends_on_its_time_event_exactly() {
    let mut oscillator = oscillator;
    let mut inexact = 0;
    for k in 1..200 {
        let (t0, t_max) = (1e-3 * f64::from(k) / 7.3, 0.05 + f64::from(k) / 730.0);
        inexact += usize::from(t0 + (t_max - t0) != t_max);
        let y0 = Vector2::new(0.0, 1.0);
        let mut rk = Dop853::new(t0, y0, oscillator(t0, &y0), tol(1e-3));
        rk.h = 1.0;
        rk.step_until(t_max, &mut oscillator).unwrap();
        assert_eq!(rk.t(), t_max, "k = {k}");
        assert_eq!(rk.dense().unwrap().t_end(), t_max, "k = {k}");
    }
    assert!(inexact > 0, "no start whose sum rounds off t_max");
}

//! The FMU's run with the memory tyre against the reference run of `memory_stability` on the paper's carrier, and
//! against the grid patch (`memory_stability::eulerian`, no code shared with `tyre::memory`) on a carrier that
//! turns, through sliding; its FMU state round trip and the checks on a forged one.

use super::*;
use crate::memory_stability::eulerian::{Frame, GridPatch};
use crate::memory_stability::towed_run;
use crate::snapshot::{Persist, Reader, Writer};

/// Table 1 with the brush model's C = 180.3 N/rad, `slide` for μF_z, and `d_t`.
fn caster(slide: f64, d_t: f64) -> (Parameters, tyre::Brush) {
    let p = Parameters {
        d_t,
        ..Parameters::default()
    };
    let brush = tyre::Brush {
        cornering_stiffness: 180.3,
        sliding_force: slide,
        a: p.a,
        sigma: p.sigma,
    };
    (p.with_brush(&brush), brush)
}

#[test]
fn on_the_paper_s_carrier_the_run_is_the_reference_run() {
    // Towed at 0.15 m/s from 0.3 rad with a third of the sliding force (sliding over several % of the patch):
    // the FMU's run, given towed_run's steps as communication steps, takes the same steps and the same patch.
    let (p, b) = caster(60.0, 0.1);
    let brush = MemoryBrush::new(&b, 40);
    let (v, psi0, t_end) = (0.15, 0.3, 1.0);
    let reference = towed_run(&p, &brush, v, psi0, t_end);
    let mut sim = MemorySimulation::new(
        p,
        brush,
        (Carrier::towed(v), Carrier::default()),
        State::new(psi0, 0.0, 0.0),
        0.0,
    );
    let (mut worst, mut sliding) = (0.0_f64, 0.0_f64);
    for &(t, psi, slides) in &reference[1..] {
        sim.advance_to(t).unwrap();
        worst = worst.max((sim.state()[PSI] - psi).abs());
        sliding = sliding.max(slides);
        assert!((sim.contact().sliding_fraction - slides).abs() < 1e-9);
    }
    assert!(sliding > 0.03, "{sliding}");
    assert!(worst < 1e-12, "{worst}");
    assert_eq!(sim.steps() as usize, reference.len() - 1);
}

/// The king pin on a circle of radius U/w from the origin, heading along X at t = 0, and the carrier's inputs.
fn circling(u: f64, w: f64, t: f64) -> ([f64; 2], Carrier) {
    let (s, c) = (w * t).sin_cos();
    let pin = [u / w * s, u / w * (1.0 - c)];
    let carrier = Carrier {
        v: u * c,
        v_y: u * s,
        a_x: -u * w * s,
        a_y: u * w * c,
        theta: w * t,
        theta_dot: w,
    };
    (pin, carrier)
}

/// ψ at `t_end` on the circling carrier from ψ = `psi0` relative to it, with the grid patch of `n` intervals on
/// the exact path, by RK4 at a quarter cell a step.
fn grid_on_circle(
    p: &Parameters,
    b: &tyre::Brush,
    (u, w): (f64, f64),
    psi0: f64,
    n: usize,
    t_end: f64,
) -> f64 {
    let dynamics = Dynamics::new(*p);
    let frame = |t: f64, psi: f64| {
        let pin = circling(u, w, t).0;
        Frame {
            p: [pin[0] - p.l * psi.cos(), pin[1] - p.l * psi.sin()],
            psi,
        }
    };
    let mut patch = GridPatch::new(
        b.cornering_stiffness,
        b.sliding_force,
        b.a,
        n,
        frame(0.0, psi0),
    );
    let h = 2.0 * b.a / n as f64 / (4.0 * u);
    let steps = (t_end / h).round() as usize;
    let h = t_end / steps as f64;
    let mut x = State::new(psi0, 0.0, 0.0);
    for i in 0..steps {
        let t = i as f64 * h;
        let mut rhs = |s: f64, y: &State| -> Result<State, ()> {
            let (force, torque) = patch.loads(frame(s, y[PSI]));
            let t = TyreForces {
                force,
                torque,
                dforce: 0.0,
                dtorque: 0.0,
            };
            Ok(dynamics.rhs_with_forces(&circling(u, w, s).1, y, &t))
        };
        let k1 = rhs(t, &x).unwrap();
        x = classical_rk4(t, &x, k1, h, &mut rhs).unwrap().0;
        patch.advance(frame(t + h, x[PSI]));
    }
    x[PSI]
}

/// The FMU's run on the circling carrier, its inputs set at every 5 ms communication point with their rates (as
/// a master with input derivatives gives them): (ψ at `t_end`, the most of the patch that slid).
fn run_on_circle(
    p: &Parameters,
    brush: MemoryBrush,
    (u, w): (f64, f64),
    psi0: f64,
    t_end: f64,
) -> (f64, f64) {
    let rate = |t: f64| {
        let (h, c0) = (1e-7, circling(u, w, t).1.as_array());
        let c1 = circling(u, w, t + h).1.as_array();
        Carrier::from_array(std::array::from_fn(|i| (c1[i] - c0[i]) / h))
    };
    let mut sim = MemorySimulation::new(
        *p,
        brush,
        (circling(u, w, 0.0).1, rate(0.0)),
        State::new(psi0, 0.0, 0.0),
        0.0,
    );
    let mut sliding = 0.0_f64;
    let dt = 5e-3;
    let steps = (t_end / dt).round() as usize;
    for i in 1..=steps {
        let t = i as f64 * dt;
        sim.advance_to(t).unwrap();
        sim.set_carrier(circling(u, w, t).1, rate(t));
        sliding = sliding.max(sim.contact().sliding_fraction);
    }
    (sim.state()[PSI], sliding)
}

#[test]
fn on_a_turning_carrier_the_run_converges_to_the_grid_patch_through_sliding() {
    // A caster circling at 0.3 m/s on a 1 m radius from 0.3 rad off its carrier, with a third of the sliding
    // force (up to 18% of the patch slides). The FMU's run (tracked bristles, the pin integrated from the inputs)
    // at 20–160 cells against the grid patch on the exact path (Richardson of 320 and 640 intervals, its order
    // 1): measured (inputs set every 5 ms) apart 7.2e-5, 1.9e-5, 5.3e-6, 2.2e-6 rad of ψ(0.5 s) = 0.0527 (order 1.9, 1.8, then the
    // grid's own error).
    let (p, b) = caster(60.0, 0.1);
    let (motion, psi0, t_end) = ((0.3, 0.3), 0.3, 0.5);
    let grids: Vec<f64> = [320, 640]
        .map(|n| grid_on_circle(&p, &b, motion, psi0, n, t_end))
        .to_vec();
    eprintln!("grid {grids:?}");
    // The grid converges at order 1 (memory_stability's tests): its Richardson limit.
    let grid = 2.0 * grids[1] - grids[0];
    let mut apart = Vec::new();
    let mut sliding = 0.0_f64;
    for n in [20, 40, 80, 160] {
        let (psi, slid) = run_on_circle(&p, MemoryBrush::new(&b, n), motion, psi0, t_end);
        sliding = sliding.max(slid);
        apart.push((psi - grid).abs());
    }
    eprintln!("circling: grid psi {grid}, apart {apart:?}, sliding up to {sliding}");
    assert!(sliding > 0.03, "{sliding}");
    // Second order down to 80 cells (0.26 and 0.28 a halving measured), then the grid's own error shows.
    assert!(
        apart[1] < 0.35 * apart[0] && apart[2] < 0.35 * apart[1],
        "{apart:?}"
    );
    assert!(apart[3] < apart[2] && apart[2] < 1e-5, "{apart:?}");
}

#[test]
fn a_restored_run_goes_on_as_the_saved_one_and_a_forged_patch_is_refused() {
    let (p, b) = caster(60.0, 0.1);
    let mut sim = MemorySimulation::new(
        p,
        MemoryBrush::new(&b, 20),
        (Carrier::towed(0.2), Carrier::default()),
        State::new(0.3, 0.0, 0.0),
        0.0,
    );
    sim.advance_to(0.4).unwrap();
    let mut w = Writer::new();
    sim.save(&mut w);
    let bytes = w.into_bytes();
    let mut restored = MemorySimulation::load(&mut Reader::new(&bytes)).unwrap();
    restored.check_restored().unwrap();
    sim.advance_to(0.8).unwrap();
    restored.advance_to(0.8).unwrap();
    assert_eq!(sim.state(), restored.state());
    assert_eq!(sim.contact(), restored.contact());
    // A bristle moved off its limit: the patch check names it.
    let mut forged = sim.clone();
    let pose = forged.patch.pose();
    let (x, _) = pose.local(forged.patch.tips()[3]);
    let mut tips = forged.patch.tips().to_vec();
    tips[3] = pose.ground(x, 10.0 * forged.brush.q_max(x) + 1e-6);
    forged.patch = Patch::from_tips(tips, pose);
    let error = forged.check_restored().unwrap_err();
    assert!(
        error.contains("bristle 3") && error.contains("beyond its limit"),
        "{error}"
    );
    // The loads held are not the patch's.
    let mut forged = sim.clone();
    forged.now.force += 1.0;
    assert!(forged.check_restored().unwrap_err().contains("loads"));
}

#[test]
fn a_wheel_that_would_roll_backwards_is_refused_and_keeps_its_state() {
    let (p, b) = caster(180.0, 0.5);
    let mut sim = MemorySimulation::new(
        p,
        MemoryBrush::new(&b, 20),
        (Carrier::towed(0.5), Carrier::default()),
        State::new(0.1, 0.0, 0.0),
        0.0,
    );
    sim.advance_to(0.1).unwrap();
    let before = (sim.time(), *sim.state(), sim.contact());
    sim.set_carrier(Carrier::towed(-0.5), Carrier::default());
    let error = sim.advance_to(0.2).unwrap_err();
    assert!(
        matches!(error, SimError::RollingBackwards { .. }),
        "{error}"
    );
    assert_eq!(before, (sim.time(), *sim.state(), sim.contact()));
}

#[test]
fn a_towing_speed_far_beyond_the_physical_stalls_at_once() {
    // 1e300 m/s asks for steps of 1e-303 s: refused before the first, the state kept.
    let (p, b) = caster(180.0, 0.5);
    let mut sim = MemorySimulation::new(
        p,
        MemoryBrush::new(&b, 20),
        (Carrier::towed(1e300), Carrier::default()),
        State::new(0.1, 0.0, 0.0),
        0.0,
    );
    let error = sim.advance_to(0.01).unwrap_err();
    assert!(matches!(error, SimError::Stalled { .. }), "{error}");
    assert_eq!((sim.time(), sim.steps()), (0.0, 0));
}

#[test]
fn a_run_that_fails_after_some_steps_stops_at_its_last_valid_point_and_stays_sound() {
    // Braking at 1 m/s² from 0.5 m/s: the wheel stops rolling at 0.5 s, several steps into a call to 1 s. The
    // communication time is then the end of the last step that still ends rolling forwards, within a step of
    // 0.51 s, and the run is one a restore accepts.
    let (p, b) = caster(180.0, 0.5);
    let mut sim = MemorySimulation::new(
        p,
        MemoryBrush::new(&b, 20),
        (Carrier::towed(0.5), Carrier::default()),
        State::new(0.1, 0.0, 0.0),
        0.0,
    );
    sim.advance_to(0.0101).unwrap();
    sim.set_carrier(
        sim.carrier(),
        Carrier {
            v: -1.0,
            ..Carrier::default()
        },
    );
    let error = sim.advance_to(1.0).unwrap_err();
    assert!(
        matches!(error, SimError::RollingBackwards { .. }),
        "{error}"
    );
    assert!(sim.time() > 0.5 && sim.time() <= 0.5101, "{}", sim.time());
    assert!(sim.carrier().rolling_speed(sim.state()[0]) > 0.0);
    sim.check_restored().unwrap();
}

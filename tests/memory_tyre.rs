//! The memory tyre (`tyre_input` = 2) through the packaged FMU's C ABI: its run is the library's, bit for bit;
//! its FMU state restores and continues exactly; Model Exchange refuses it by name; its derivatives agree with
//! the outputs that state them in closed form.

mod support;

use caster_wheel::dynamics::{Carrier, State};
use caster_wheel::memory_simulation::MemorySimulation;
use caster_wheel::params::{Settings, TyreInput};
use caster_wheel::variables::{IntegerVar, RealVar};
use fmi::fmi2::instance::{CoSimulation as _, Common as _, InstanceCS};
use fmi::traits::FmiStatus as _;

const H: f64 = 1e-3;

/// The case: towed at 0.15 m/s from 0.3 rad, lightly damped, a third of the sliding force, 20 cells.
const REALS: [(RealVar, f64); 4] = [
    (RealVar::V, 0.15),
    (RealVar::psi, 0.3),
    (RealVar::d_t, 0.1),
    (RealVar::F_slide, 60.0),
];
const CELLS: i32 = 20;

fn settings() -> Settings {
    let mut s = Settings {
        tyre_input: TyreInput::Memory,
        f_slide: 60.0,
        patch_cells: CELLS as u32,
        ..Settings::default()
    };
    s.params.d_t = 0.1;
    s
}

/// A Co-Simulation instance of the case, initialized; from `psi0` where given.
fn instance_from(psi0: Option<f64>) -> InstanceCS {
    let mut reals = REALS.to_vec();
    reals.extend(psi0.map(|p| (RealVar::psi, p)));
    instance_with(&reals)
}

/// A Co-Simulation instance with the memory tyre at `CELLS` and these Reals, initialized.
fn instance_with(reals: &[(RealVar, f64)]) -> InstanceCS {
    let name = support::unique_name("memory");
    let mut inst = support::fmi2::packaged()
        .instantiate_cs(&name, false, false)
        .unwrap();
    inst.setup_experiment(None, 0.0, Some(100.0)).unwrap();
    inst.enter_initialization_mode().unwrap();
    let (vrs, values): (Vec<u32>, Vec<f64>) = reals.iter().map(|(v, x)| (v.vr(), *x)).unzip();
    inst.set_real(&vrs, &values).unwrap();
    inst.set_integer(
        &[IntegerVar::tyre_input.vr(), IntegerVar::patch_cells.vr()],
        &[2, CELLS],
    )
    .unwrap();
    inst.exit_initialization_mode().unwrap();
    inst
}

fn instance() -> InstanceCS {
    instance_from(None)
}

fn step(inst: &mut InstanceCS, from: usize, to: usize) {
    for k in from..to {
        if let Err(e) = inst.do_step(k as f64 * H, H, true) {
            panic!("fmi2DoStep at {}: {e}", k as f64 * H);
        }
    }
}

fn real(inst: &mut InstanceCS, var: RealVar) -> f64 {
    let mut x = [0.0];
    inst.get_real(&[var.vr()], &mut x).unwrap();
    x[0]
}

#[test]
fn the_fmu_s_run_is_the_library_s_bit_for_bit() {
    let mut inst = instance();
    let s = settings();
    let mut sim = MemorySimulation::new(
        s.validate().unwrap(),
        s.memory_brush(),
        (Carrier::towed(0.15), Carrier::default()),
        State::new(0.3, 0.0, 0.0),
        0.0,
    );
    let mut slid = 0.0_f64;
    for k in 0..1000 {
        step(&mut inst, k, k + 1);
        sim.advance_to(k as f64 * H + H).unwrap();
        assert_eq!(real(&mut inst, RealVar::psi), sim.state()[0], "at step {k}");
        assert_eq!(real(&mut inst, RealVar::F), sim.contact().force);
        slid = slid.max(real(&mut inst, RealVar::sliding_fraction));
    }
    assert!(slid > 0.03, "{slid}");
    assert_eq!(real(&mut inst, RealVar::qL), 0.0);
    // dF/dpsi: the patch's loads at the perturbed heading, the pin where it is (not the other tyres' 0).
    let mut d = [0.0];
    inst.get_directional_derivative(&[RealVar::F.vr()], &[RealVar::psi.vr()], &[1.0], &mut d)
        .unwrap();
    let psi = sim.state()[0];
    let h = 1e-6 * psi.abs().max(1e-2);
    let at = |dpsi: f64| {
        sim.contact_at(&State::new(psi + dpsi, sim.state()[1], 0.0))
            .force
    };
    let by_patch = (at(h) - at(-h)) / (2.0 * h);
    assert!(by_patch.abs() > 1.0, "{by_patch}");
    assert!(
        (d[0] - by_patch).abs() < 1e-9 * by_patch.abs(),
        "{} against {by_patch}",
        d[0]
    );
    let mut regime = [0];
    inst.get_integer(&[IntegerVar::regime.vr()], &mut regime)
        .unwrap();
    assert_eq!(regime[0].abs(), 1, "part of the patch sticks");
    assert_eq!(regime[0].signum() as f64, sim.contact().force.signum());
}

#[test]
fn restore_and_continue_equals_the_uninterrupted_run() {
    let mut inst = instance();
    step(&mut inst, 0, 300);
    let saved = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&saved).unwrap();
    let run = |inst: &mut InstanceCS| -> Vec<u64> {
        (300..600)
            .map(|k| {
                step(inst, k, k + 1);
                real(inst, RealVar::psi).to_bits()
            })
            .collect()
    };
    let uninterrupted = run(&mut inst);
    inst.set_fmu_state(&saved).ok().unwrap();
    assert_eq!(run(&mut inst), uninterrupted, "same instance");
    let mut other = instance();
    let restored = other.deserialize_fmu_state(&bytes).unwrap();
    other.set_fmu_state(&restored).ok().unwrap();
    assert_eq!(run(&mut other), uninterrupted, "another instance");
}

#[test]
fn model_exchange_refuses_the_memory_tyre_and_says_why() {
    let name = support::unique_name("memory-me");
    let mut inst = support::fmi2::packaged()
        .instantiate_me(&name, false, true)
        .unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.set_integer(&[IntegerVar::tyre_input.vr()], &[2])
        .unwrap();
    assert!(inst.exit_initialization_mode().is_err());
    let log = support::fmi2::take_messages(&name);
    assert!(
        log.iter()
            .any(|(_, m)| m.contains("tyre_input = 2 refused in Model Exchange")),
        "{log:?}"
    );
}

#[test]
fn bad_integers_are_refused_by_name() {
    let name = support::unique_name("memory-bad");
    let mut inst = support::fmi2::packaged()
        .instantiate_cs(&name, false, true)
        .unwrap();
    for (var, value) in [(IntegerVar::tyre_input, 3), (IntegerVar::patch_cells, 1)] {
        assert!(inst.set_integer(&[var.vr()], &[value]).is_err());
        let log = support::fmi2::take_messages(&name);
        let said = format!("{} = {value} refused", var.name());
        assert!(log.iter().any(|(_, m)| m.contains(&said)), "{log:?}");
    }
}

#[test]
fn the_derivatives_agree_with_the_closed_forms() {
    use support::fmi2::raw::Inst;
    const OK: u32 = 0;
    let inst = Inst::new(false);
    let (vrs, values): (Vec<u32>, Vec<f64>) = REALS.iter().map(|(v, x)| (v.vr(), *x)).unzip();
    assert_eq!(inst.set_real(&vrs, &values), OK);
    let integers = [IntegerVar::tyre_input.vr(), IntegerVar::patch_cells.vr()];
    assert_eq!(inst.set_integer(&integers, &[2, CELLS]), OK);
    assert_eq!(inst.setup(None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    for k in 0..250 {
        assert_eq!(inst.do_step(k as f64 * H, H), OK);
    }
    let real = |var: RealVar| inst.get_real(&[var.vr()]).1[0];
    // dF_y/da_y by the memory tyre's central differences against the effective-mass output.
    let (status, d) = inst.directional(&[RealVar::F_y.vr()], &[RealVar::a_y.vr()], &[1.0]);
    assert_eq!(status, OK);
    let closed = real(RealVar::dFy_da_y);
    assert!(
        (d[0] - closed).abs() < 1e-6 * closed.abs(),
        "{} against {closed}",
        d[0]
    );
    // d psi/dt is Omega; dF/dt against the difference of F over a short step ahead.
    let (omega, f0) = (real(RealVar::Omega), real(RealVar::F));
    let (psi_rate, f_rate) = (
        inst.output_derivative(RealVar::psi.vr()).1,
        inst.output_derivative(RealVar::F.vr()).1,
    );
    assert!(
        (psi_rate - omega).abs() < 1e-9 * omega.abs().max(1.0),
        "{psi_rate} {omega}"
    );
    let h = 1e-5;
    assert_eq!(inst.do_step(0.25, h), OK);
    let ahead = (real(RealVar::F) - f0) / h;
    assert!(
        (f_rate - ahead).abs() < 1e-2 * ahead.abs().max(1.0),
        "dF/dt {f_rate} against {ahead}"
    );
}

#[test]
fn the_shimmy_monitors_see_the_memory_tyre_s_shimmy() {
    // Towed at 0.15 m/s in the memory tyre's band (d_t = 0.1) from 0.05 rad the shimmy grows. The monitors' period
    // is the time between the last two upward crossings of F = 0, each where F, linear over the internal step
    // (4.7 ms), is 0: against the crossings of the recorded F, linear over each 1 ms, to 1e-5 s (the two
    // interpolations' difference). And it is the shimmy's: the time between the last two maxima of the recorded
    // psi (parabolas through the samples) to 2%.
    let mut inst = instance_from(Some(0.05));
    let (mut psi, mut maxima, mut crossings) = (Vec::new(), Vec::new(), Vec::new());
    let mut force = real(&mut inst, RealVar::F);
    for k in 0..8000 {
        step(&mut inst, k, k + 1);
        psi.push(real(&mut inst, RealVar::psi));
        let now = real(&mut inst, RealVar::F);
        if force < 0.0 && now >= 0.0 {
            crossings.push(k as f64 * H + H * force / (force - now));
        }
        force = now;
        let n = psi.len();
        if n >= 3 && psi[n - 2] > psi[n - 3] && psi[n - 2] >= psi[n - 1] {
            let (a, b, c) = (psi[n - 3], psi[n - 2], psi[n - 1]);
            let offset = 0.5 * (a - c) / (a - 2.0 * b + c);
            maxima.push((n as f64 - 1.0 + offset) * H);
        }
    }
    let mut periods = [0];
    inst.get_integer(&[IntegerVar::shimmy_periods.vr()], &mut periods)
        .unwrap();
    assert_eq!(periods[0] as usize, crossings.len() - 1, "{crossings:?}");
    let period = real(&mut inst, RealVar::shimmy_period);
    let last = crossings[crossings.len() - 1] - crossings[crossings.len() - 2];
    assert!((period - last).abs() < 1e-5, "{period} against {last}");
    let from_maxima = maxima[maxima.len() - 1] - maxima[maxima.len() - 2];
    assert!(
        (period - from_maxima).abs() < 0.02 * from_maxima,
        "{period} against {from_maxima} ({maxima:?})"
    );
}

#[test]
fn the_slip_angle_is_the_one_the_patch_s_steady_force_follows() {
    // A carrier circling at 1 m/s on a 10 m radius: the caster settles to a steady turn, the patch's force holding
    // its mass on the circle. In a steady turn a sticking bristle laid at x = a has dq/dx = −tan(alpha) + Omega x/u
    // (the wheel turns under it), so q = (a − x) tan(alpha) − Omega (a² − x²)/(2u) and F = C (tan(alpha) − a Omega/(3u)):
    // the brush's force with turn slip, at the contact centre's slip alpha (nearly nothing slides): to 0.1%.
    let (u, w) = (1.0, 0.1);
    let circling = |t: f64| {
        let (s, c) = (w * t).sin_cos();
        [u * c, u * s, -u * w * s, u * w * c, w * t, w]
    };
    let inputs = [
        RealVar::V,
        RealVar::V_y,
        RealVar::a_x,
        RealVar::a_y,
        RealVar::theta,
        RealVar::theta_dot,
    ]
    .map(RealVar::vr);
    let start: Vec<(RealVar, f64)> = [RealVar::V, RealVar::V_y, RealVar::a_x, RealVar::a_y]
        .into_iter()
        .zip(circling(0.5 * H))
        .chain([
            (RealVar::theta_dot, w),
            (RealVar::psi, 0.0),
            (RealVar::d_t, 0.61),
            (RealVar::F_slide, 180.0),
        ])
        .collect();
    let mut inst = instance_with(&start);
    for k in 0..20_000 {
        step(&mut inst, k, k + 1);
        // Held over each step at its midpoint's values: the pin's chords then follow the circle to second order.
        inst.set_real(&inputs, &circling((k as f64 + 1.5) * H))
            .unwrap();
    }
    // The slip at the end, with the velocity there (not the last step's midpoint's, which it was held at).
    inst.set_real(&inputs, &circling(20_000.0 * H)).unwrap();
    let (f, alpha) = (real(&mut inst, RealVar::F), real(&mut inst, RealVar::alpha));
    let (omega, relative) = (
        real(&mut inst, RealVar::Omega),
        real(&mut inst, RealVar::psi_rel),
    );
    let s = Settings::default();
    let rolling = u * relative.cos();
    let steady = s.c_alpha * (alpha.tan() - s.params.a * omega / (3.0 * rolling));
    assert!(f.abs() > 0.1 && (omega - w).abs() < 1e-6, "{f} {omega}");
    assert!(
        (f - steady).abs() < 1e-3 * f.abs(),
        "F = {f} against the steady brush's {steady} at alpha = {alpha}"
    );
}

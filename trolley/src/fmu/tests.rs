//! The trolley through its `Model`: output and directional derivatives against differences of the step, a
//! restored state, a jackknife.
use super::*;
use fmi_runtime::NoLog;

/// A trolley off the straight line, in a turn, with loads and load rates on both pins.
fn loaded() -> Trolley {
    let mut t = Trolley::new();
    t.rig.tug.curvature = 0.1;
    t.rig.tug.start = 0.2;
    t.state[0] = 0.05;
    t.state[1] = -0.2;
    t.loads = [3.0, -40.0, 1.5, -2.0, 25.0, -0.7];
    t.do_step(0.5, &NoLog, |_| false).unwrap();
    t.rates = [10.0, -200.0, 5.0, 4.0, 150.0, -3.0];
    t
}

fn saved(t: &Trolley) -> Vec<u8> {
    let mut bytes = Vec::new();
    t.save_state(&mut bytes);
    bytes
}

fn value(t: &Trolley, v: RealVar) -> f64 {
    t.get_real(v.vr(), ModelState::StepComplete).unwrap()
}

/// Every output of the description.
fn outputs() -> Vec<RealVar> {
    RealVar::ALL
        .into_iter()
        .filter(|v| v.causality() == fmi_runtime::Causality::Output)
        .collect()
}

#[test]
fn output_derivatives_are_central_differences_of_the_step_in_time() {
    let t = loaded();
    // Central differences of 1e-6 s: the trolley's fast mode (about -81/s here) makes the third derivatives
    // large, and the differences' own error is delta² f'''/6: 1.7e-5 relative in F_a at 1e-5 s, 2e-7 at 1e-6.
    let delta = 1e-6;
    let mut ahead = t.clone();
    ahead.do_step(t.time + delta, &NoLog, |_| false).unwrap();
    // Backwards: the same RK4 with a negative step and the loads along their rates.
    let mut back = t.clone();
    back.do_step(t.time - delta, &NoLog, |_| false).unwrap();
    for v in outputs() {
        let rate = t.output_derivative(v.vr()).unwrap();
        let fd = (value(&ahead, v) - value(&back, v)) / (2.0 * delta);
        assert!(
            (fd - rate).abs() < 1e-6 * (1.0 + rate.abs()),
            "d{}/dt: {rate} vs {fd}",
            v.name()
        );
    }
}

#[test]
fn directional_derivatives_are_the_change_of_the_outputs_with_each_load() {
    let t = loaded();
    let unknowns: Vec<u32> = outputs().into_iter().map(RealVar::vr).collect();
    for load in LOADS {
        let mut out = vec![0.0; unknowns.len()];
        t.directional_derivative(
            ModelState::StepComplete,
            &unknowns,
            &[load.vr()],
            &[1.0],
            &mut out,
        )
        .unwrap();
        let mut pushed = t.clone();
        pushed.set_real(load.vr(), value(&t, load) + 1.0);
        for (v, d) in outputs().iter().zip(out) {
            // The outputs are affine in the loads: the difference is the derivative.
            let fd = value(&pushed, *v) - value(&t, *v);
            assert!(
                (d - fd).abs() < 1e-12,
                "d{}/d{}: {d} vs {fd}",
                v.name(),
                load.name()
            );
        }
    }
}

#[test]
fn a_state_restores_bit_for_bit_and_goes_on_the_same_and_truncated_bytes_are_refused() {
    let t = loaded();
    let bytes = saved(&t);
    let restored =
        Trolley::load_state(&bytes, FmuKind::CoSimulation, ModelState::StepComplete).unwrap();
    assert_eq!(saved(&restored), bytes);
    let (mut a, mut b) = (t.clone(), restored);
    a.do_step(t.time + 0.3, &NoLog, |_| false).unwrap();
    b.do_step(t.time + 0.3, &NoLog, |_| false).unwrap();
    assert_eq!(saved(&a), saved(&b));
    assert!(Trolley::load_state(
        &bytes[..200],
        FmuKind::CoSimulation,
        ModelState::StepComplete
    )
    .is_err());
    // Each parameter's rule holds for a restored state as for fmi2SetReal: the speed is the eighth number.
    for (field, value) in [(7, 0.0), (2, -1.0), (0, f64::NAN)] {
        let mut forged = bytes.clone();
        forged[8 * field..8 * field + 8].copy_from_slice(&f64::to_le_bytes(value));
        let refused = Trolley::load_state(&forged, FmuKind::CoSimulation, ModelState::StepComplete);
        assert!(refused.is_err(), "field {field} = {value} accepted");
    }
}

#[test]
fn a_jackknife_is_discarded_with_the_axle_s_speed_named() {
    let mut t = Trolley::new();
    t.state[0] = 2.0;
    let err = t.do_step(0.1, &NoLog, |_| false).unwrap_err();
    assert!(
        err.message.contains("forward speed") && err.status == fmi_runtime::Status::Discard,
        "{err:?}"
    );
    assert_eq!(t.time, 0.0, "a discarded step changes nothing");
}

#[test]
fn the_physics_default_rig_is_the_description_s_start_values() {
    // What the monolithic model (systems::trolley_casters) takes as the default trolley is the FMU's.
    assert_eq!(Rig::default(), Trolley::new().rig);
}

#[test]
fn the_inputs_are_the_six_loads() {
    // The directional derivatives take every known the runtime passes (an input) as a load.
    let inputs: Vec<RealVar> = RealVar::ALL
        .into_iter()
        .filter(|v| v.causality() == fmi_runtime::Causality::Input)
        .collect();
    assert_eq!(inputs, LOADS);
}

#[test]
fn a_trolley_without_inertia_about_h_is_refused_at_initialization_and_in_a_state() {
    let mut t = Trolley::new();
    t.set_real(RealVar::I_b.vr(), 0.0);
    t.set_real(RealVar::b.vr(), 0.0);
    let experiment = Experiment {
        start: 0.0,
        stop: None,
        tolerance: 1e-9,
    };
    let err = t
        .initialize(FmuKind::CoSimulation, &experiment)
        .unwrap_err();
    assert!(err.message.contains("inertia about H"), "{}", err.message);
    assert!(t.check().unwrap_err().contains("I_b + m_b b^2 = 0"));
}

#[test]
fn a_step_that_overflows_is_discarded() {
    // A torque far beyond any caster's, on a light trolley: the yaw rate overflows within the step.
    let mut t = Trolley::new();
    t.rig.body.m_b = 1e-300;
    t.rig.body.i_b = 1e-300;
    t.loads[2] = 1e300;
    let before = saved(&t);
    let err = t.do_step(0.01, &NoLog, |_| false).unwrap_err();
    assert_eq!(err.status, fmi_runtime::Status::Discard);
    assert_eq!(saved(&t), before);
}

//! The strut through its `Model`: the output derivatives and the feedthrough against differences of the exact
//! step, and a restored state.

use super::*;
use fmi_runtime::NoLog;

#[test]
fn output_derivatives_and_the_feedthrough_match_differences_of_the_exact_step() {
    let mut s = Strut::new();
    s.set_real(RealVar::F_y.vr(), 120.0);
    s.do_step(0.05, &NoLog, |_| false).unwrap();
    s.set_input_derivative(RealVar::F_y.vr(), -800.0);
    let outputs = [RealVar::y, RealVar::V_y, RealVar::a_y, RealVar::V];
    let rates: Vec<f64> = outputs
        .iter()
        .map(|v| s.output_derivative(v.vr()).unwrap())
        .collect();
    let value = |s: &Strut, v: RealVar| s.get_real(v.vr(), ModelState::StepComplete).unwrap();
    // Central difference in time of the exact solution under the same ramp, backwards and forwards.
    let delta = 1e-6;
    let mut ahead = s.clone();
    ahead.do_step(0.05 + delta, &NoLog, |_| false).unwrap();
    let mut back = s.clone();
    back.oscillator.state = (s.oscillator.params.system() * -delta).exp() * s.oscillator.state;
    for (v, rate) in outputs.iter().zip(&rates) {
        let fd = (value(&ahead, *v) - value(&back, *v)) / (2.0 * delta);
        assert!(
            (fd - rate).abs() < 1e-6 * (1.0 + rate.abs()),
            "d{}/dt: {rate} vs {fd}",
            v.name()
        );
    }
    // ∂a_y/∂F_y by perturbing the input.
    let mut out = [0.0; 4];
    let unknowns = outputs.map(|v| v.vr());
    s.directional_derivative(
        ModelState::StepComplete,
        &unknowns,
        &[RealVar::F_y.vr()],
        &[1.0],
        &mut out,
    )
    .unwrap();
    let mut pushed = s.clone();
    pushed.set_real(RealVar::F_y.vr(), value(&s, RealVar::F_y) + 1.0);
    for (v, d) in outputs.iter().zip(out) {
        let fd = value(&pushed, *v) - value(&s, *v);
        assert!((d - fd).abs() < 1e-14, "d{}/dF_y: {d} vs {fd}", v.name());
    }
}

#[test]
fn a_saved_state_goes_on_bit_for_bit_and_one_no_instance_can_hold_is_refused() {
    let mut s = Strut::new();
    s.set_real(RealVar::F_y.vr(), 80.0);
    s.do_step(0.1, &NoLog, |_| false).unwrap();
    let mut bytes = Vec::new();
    s.save_state(&mut bytes);
    let mut restored =
        Strut::load_state(&bytes, FmuKind::CoSimulation, ModelState::StepComplete).unwrap();
    s.do_step(0.2, &NoLog, |_| false).unwrap();
    restored.do_step(0.2, &NoLog, |_| false).unwrap();
    assert_eq!(s.oscillator.state, restored.oscillator.state);
    // k_s is the second number: a negative stiffness, and a cut, are refused.
    let mut forged = bytes.clone();
    forged[8..16].copy_from_slice(&(-1.0f64).to_bits().to_le_bytes());
    let refused =
        Strut::load_state(&forged, FmuKind::CoSimulation, ModelState::StepComplete).unwrap_err();
    assert!(refused.contains("k_s = -1"), "{refused}");
    assert!(Strut::load_state(
        &bytes[..bytes.len() - 1],
        FmuKind::CoSimulation,
        ModelState::StepComplete
    )
    .is_err());
}

#[test]
fn a_step_that_overflows_is_discarded_and_keeps_the_last_valid_state() {
    // Legal masses far below any strut's: at 1e-300 kg the matrix exponential overflows, at 1e-30 kg its power
    // estimates do (where forming it never ended), at 5e-324 kg the rates themselves are infinite. Each step runs
    // in a thread of its own, so that a regression fails here instead of hanging the suite.
    for m_s in [1e-300, 1e-30, 5e-324] {
        let (done, outcome) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut s = Strut::new();
            s.set_real(RealVar::m_s.vr(), m_s);
            let experiment = Experiment {
                start: 0.0,
                stop: None,
                tolerance: 1e-9,
            };
            s.initialize(FmuKind::CoSimulation, &experiment).unwrap();
            let before = s.oscillator.state;
            let err = s.do_step(0.01, &NoLog, |_| false).unwrap_err();
            let _ = done.send((err, s.oscillator.state == before, s.time()));
        });
        let (err, kept, time) = outcome
            .recv_timeout(std::time::Duration::from_secs(20))
            .unwrap_or_else(|e| panic!("m_s = {m_s:e}: no Discard within 20 s ({e:?})"));
        assert_eq!(err.status, fmi_runtime::Status::Discard);
        assert!(
            err.message.contains("overflows") && err.message.contains(&format!("m_s = {m_s:?}")),
            "{}",
            err.message
        );
        assert!(kept && time == 0.0, "m_s = {m_s:e}");
    }
}

#[test]
fn outputs_that_would_be_infinite_are_refused_at_initialization_after_it_and_in_a_state() {
    let experiment = Experiment {
        start: 0.0,
        stop: None,
        tolerance: 1e-9,
    };
    // A force on a mass of 1e-300 kg: a_y's rate is infinite.
    let mut s = Strut::new();
    s.set_real(RealVar::m_s.vr(), 1e-300);
    s.set_real(RealVar::F_y.vr(), 10.0);
    let err = s
        .initialize(FmuKind::CoSimulation, &experiment)
        .unwrap_err();
    assert!(
        err.message.starts_with("a_y = (F_y - c_s V_y - k_s y)/m_s"),
        "{}",
        err.message
    );
    assert!(s.check().is_err());
    // After initialization, an input that would make a_y infinite is refused, and the strut keeps its own.
    let mut s = Strut::new();
    s.set_real(RealVar::m_s.vr(), 1e-20);
    s.initialize(FmuKind::CoSimulation, &experiment).unwrap();
    let err = s
        .check_real(RealVar::F_y.vr(), 1e300, ModelState::StepComplete)
        .unwrap_err();
    assert!(
        err.message.starts_with("F_y = 1e300 refused: a_y"),
        "{}",
        err.message
    );
    assert!(s
        .check_real(RealVar::F_y.vr(), 1.0, ModelState::StepComplete)
        .is_ok());
}

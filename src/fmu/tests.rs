//! The instance through the runtime, for the caster wheel: setters, steps, status queries and clamping through
//! the safe API, and the exported functions with a panic provoked inside a model call.

use fmi_runtime::state_machine::Call;
use fmi_runtime::sys::*;
use fmi_runtime::{FmuKind, Instance, Logger, ModelState, Status, StatusKind};

use super::adapter::{CasterWheel, TOLERANCE_RANGE};
use super::variables::{IntegerVar, RealVar, GUID};
use super::*;

const OK: fmi2Status = fmi2Status_fmi2OK;

fn instance() -> Instance<CasterWheel> {
    Instance::new(
        &fmi_runtime::fmi2::DIALECT,
        Logger::new(None, std::ptr::null_mut(), "test", false),
        FmuKind::CoSimulation,
        None,
    )
}

fn initialized() -> Instance<CasterWheel> {
    let mut i = instance();
    i.setup_experiment(None, 0.0, Some(10.0)).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    i
}

fn real(i: &Instance<CasterWheel>, var: RealVar) -> f64 {
    let mut v = [0.0];
    i.get_real(&[var.vr()], &mut v).unwrap();
    v[0]
}

#[test]
fn set_real_is_all_or_nothing() {
    let mut i = instance();
    let err = i
        .set_real(&[RealVar::d_t.vr(), RealVar::m.vr()], &[2.0, -1.0])
        .unwrap_err();
    assert_eq!(err.status, Status::Error);
    assert!(err.message.contains("m = -1"), "{}", err.message);
    i.enter_initialization_mode().unwrap();
    assert_eq!(
        real(&i, RealVar::d_t),
        0.61,
        "the valid value before the bad one must not be applied"
    );
}

#[test]
fn fixed_parameters_and_states_are_refused_after_initialization_but_the_input_is_not() {
    let mut i = initialized();
    for var in [RealVar::d_t, RealVar::psi] {
        let err = i.set_real(&[var.vr()], &[0.5]).unwrap_err();
        assert!(
            err.message.contains("before ExitInitializationMode"),
            "{}",
            err.message
        );
    }
    i.set_real(&[RealVar::V.vr()], &[1.5]).unwrap();
    assert_eq!(real(&i, RealVar::V), 1.5);
    // Any heading: a negative V is a carrier heading the other way (the rolling speed is checked when stepping).
    i.set_real(&[RealVar::V.vr()], &[-0.1]).unwrap();
    for bad in [f64::NAN, f64::INFINITY] {
        assert!(i
            .set_real(&[RealVar::V.vr()], &[bad])
            .unwrap_err()
            .message
            .starts_with("V = "));
    }
    assert!(i
        .set_real(&[RealVar::F.vr()], &[1.0])
        .unwrap_err()
        .message
        .contains("computed by the FMU"));
}

#[test]
fn unknown_references_name_what_they_are() {
    let i = initialized();
    let mut out = [0.0];
    let err = i
        .get_real(&[IntegerVar::regime.vr()], &mut out)
        .unwrap_err();
    assert!(
        err.message.contains("Integer variable regime"),
        "{}",
        err.message
    );
    assert!(i
        .get_real(&[999], &mut out)
        .unwrap_err()
        .message
        .contains("no variable has it"));
}

#[test]
fn do_step_ends_exactly_at_tc_plus_h_and_checks_its_arguments() {
    let mut i = initialized();
    let mut t = 0.0;
    for h in [1e-3, 0.37, 1e-9, 2.0] {
        i.do_step(t, h, |_| false).unwrap();
        t += h;
        assert_eq!(i.model().simulation().unwrap().time(), t);
    }
    assert_eq!(i.real_status(StatusKind::LastSuccessfulTime).unwrap(), t);
    for (tc, h) in [
        (t, 0.0),
        (t, -1.0),
        (t, f64::NAN),
        (t + 0.1, 0.1),
        (t, 100.0),
    ] {
        assert_eq!(
            i.do_step(tc, h, |_| false).unwrap_err().status,
            Status::Error,
            "tc = {tc}, h = {h}"
        );
    }
    assert_eq!(
        i.model().simulation().unwrap().time(),
        t,
        "refused steps leave the time as it was"
    );
    // A drifted communication point is accepted and the step still ends at tc + h.
    let drifted = t * (1.0 + 1e-12);
    i.do_step(drifted, 0.25, |_| false).unwrap();
    assert_eq!(i.model().simulation().unwrap().time(), drifted + 0.25);
}

#[test]
fn blow_up_is_a_discard_with_terminated_and_the_last_valid_time() {
    let mut i = instance();
    i.set_real(
        &[RealVar::psi.vr(), RealVar::Omega.vr(), RealVar::V.vr()],
        &[1.5, 10.0, 6.0],
    )
    .unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    let err = i.do_step(0.0, 5.0, |_| false).unwrap_err();
    assert_eq!(err.status, Status::Discard);
    assert_eq!(i.state(), ModelState::StepFailed);
    assert!(i.boolean_status(StatusKind::Terminated).unwrap());
    let last = i.real_status(StatusKind::LastSuccessfulTime).unwrap();
    assert!(last > 0.0 && last < 5.0, "{last}");
    assert!(real(&i, RealVar::qL).is_finite());
    assert_eq!(i.check(Call::DoStep).unwrap_err().status, Status::Error);
    i.check(Call::Reset).unwrap();
}

#[test]
fn reset_restores_every_start_value() {
    let mut i = instance();
    i.set_real(&[RealVar::d_t.vr(), RealVar::psi.vr()], &[3.0, 0.2])
        .unwrap();
    i.reset().unwrap();
    i.enter_initialization_mode().unwrap();
    assert_eq!(real(&i, RealVar::d_t), 0.61);
    assert_eq!(real(&i, RealVar::psi), 0.01);
}

#[test]
fn tolerance_outside_the_range_is_clamped_with_a_warning() {
    let mut i = instance();
    assert_eq!(
        i.setup_experiment(Some(1e-20), 0.0, None)
            .unwrap_err()
            .status,
        Status::Warning
    );
    assert_eq!(i.experiment().tolerance, TOLERANCE_RANGE.0);
    let upper = i.setup_experiment(Some(0.5), 0.0, None).unwrap_err();
    assert_eq!(upper.status, Status::Warning);
    assert!(
        upper.message.contains("tolerance = 5e-1"),
        "{}",
        upper.message
    );
    assert_eq!(i.experiment().tolerance, TOLERANCE_RANGE.1);
    assert_eq!(
        i.setup_experiment(Some(1e-6), 0.0, None)
            .map_err(|e| e.message),
        Ok(())
    );
    assert_eq!(i.experiment().tolerance, 1e-6);
    assert_eq!(
        i.setup_experiment(Some(-1.0), 0.0, None)
            .unwrap_err()
            .status,
        Status::Error
    );
}

/// The messages the importer's logger received, by instance name (fmi-sys forwards them to `log`).
static LOGGED: std::sync::Mutex<Vec<(String, String)>> = std::sync::Mutex::new(Vec::new());

struct Capture;

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        let mut logged = LOGGED.lock().unwrap_or_else(|e| e.into_inner());
        logged.push((record.target().to_owned(), record.args().to_string()));
    }
    fn flush(&self) {}
}

fn messages_of(name: &str) -> Vec<String> {
    let logged = LOGGED.lock().unwrap_or_else(|e| e.into_inner());
    logged
        .iter()
        .filter(|(n, _)| n == name)
        .map(|(_, m)| m.clone())
        .collect()
}

fn instantiate() -> fmi2Component {
    static CAPTURE: std::sync::Once = std::sync::Once::new();
    CAPTURE.call_once(|| {
        if log::set_logger(&Capture).is_ok() {
            log::set_max_level(log::LevelFilter::Trace);
        }
    });
    let callbacks = fmi2CallbackFunctions {
        logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let guid = std::ffi::CString::new(GUID).unwrap();
    // SAFETY: every pointer is valid for the call.
    unsafe {
        fmi2Instantiate(
            c"panic".as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        )
    }
}

#[test]
fn a_panic_inside_an_entry_point_is_an_error_status_and_reset_recovers() {
    let c = instantiate();
    assert!(!c.is_null());
    // SAFETY: `c` is live until fmi2FreeInstance; arrays are valid for their lengths.
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        // A refused call never reaches the model: the panic waits for one that passes the state machine.
        super::adapter::PANIC_NEXT.with(|p| p.set(true));
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Status_fmi2Error);
        assert_eq!(
            (*(c as *mut Instance<CasterWheel>)).state(),
            ModelState::StepComplete
        );
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), fmi2Status_fmi2Error);
        let log = messages_of("panic");
        assert!(
            log.iter().any(|m| m
                == "fmi2DoStep: internal error (panic: provoked by a test); the instance is in the error \
                    state, call fmi2Reset"),
            "{log:?}"
        );
        assert_eq!(
            (*(c as *mut Instance<CasterWheel>)).state(),
            ModelState::Error
        );
        assert_eq!(
            fmi2DoStep(c, 0.0, 0.1, 1),
            fmi2Status_fmi2Error,
            "no stepping in the error state"
        );
        let (vr, mut psi) = ([RealVar::psi.vr()], [f64::NAN]);
        assert_eq!(
            fmi2GetReal(c, vr.as_ptr(), 1, psi.as_mut_ptr()),
            OK,
            "reads stay possible"
        );
        assert_eq!(psi[0], 0.01);
        assert_eq!(fmi2Reset(c), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), OK);
        fmi2FreeInstance(c);
    }
}

#[test]
fn the_logger_delivers_percent_signs_as_they_are() {
    let c = instantiate();
    let odd = c"log%n%s%%d";
    // SAFETY: `c` is live; the category array holds one valid string.
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(c, 1, 1, [odd.as_ptr()].as_ptr()),
            fmi2Status_fmi2Error
        );
        fmi2FreeInstance(c);
    }
    let log = messages_of("panic");
    assert!(
        log.iter()
            .any(|m| m.starts_with("fmi2SetDebugLogging: ") && m.contains("log%n%s%%d")),
        "{log:?}"
    );
}

//! The raw C ABI of the packaged library, called the way a careless master might: every function in every state
//! of the Co-Simulation state machine, and a table of bad inputs. Statuses are checked against this file's own
//! reading of the FMI 2.0 standard (§4.2.4), not against the FMU's table; each refusal must be logged.

mod support;

use std::ffi::c_char;
use std::ptr::{null, null_mut};

use caster_wheel::variables::{IntegerVar, RealVar, GUID};
use fmi_sys::fmi2::*;
use support::raw::{callbacks, instantiate, lib, Inst};

const OK: fmi2Status = fmi2Status_fmi2OK;
const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

/// The states a master can drive a CS instance into.
#[derive(Clone, Copy, Debug, PartialEq)]
enum St {
    Instantiated,
    Init,
    StepComplete,
    StepFailed,
    Terminated,
}

use St::*;

const ALL: [St; 5] = [Instantiated, Init, StepComplete, StepFailed, Terminated];

fn reach(state: St) -> Inst {
    let inst = Inst::new(false);
    if state == StepFailed {
        // The finite-time blow-up of docs/model.md.
        let vr = [RealVar::psi.vr(), RealVar::Omega.vr(), RealVar::V.vr()];
        assert_eq!(inst.set_real(&vr, &[1.5, 10.0, 6.0]), OK);
    }
    if state == Instantiated {
        return inst;
    }
    assert_eq!(inst.setup(Some(10.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    if state == Init {
        return inst;
    }
    assert_eq!(inst.exit_init(), OK);
    match state {
        StepFailed => assert_eq!(inst.do_step(0.0, 5.0), DISCARD),
        // SAFETY: `c` is live.
        Terminated => assert_eq!(unsafe { lib().fmi2Terminate(inst.c) }, OK),
        _ => {}
    }
    inst.log();
    inst
}

type Call = fn(&Inst) -> fmi2Status;

/// Each exported function with valid arguments, and the states where the standard allows it with the status
/// it then returns (everywhere else: fmi2Error).
fn calls() -> Vec<(&'static str, Call, &'static [St], fmi2Status)> {
    const READ: &[St] = &[Init, StepComplete, StepFailed, Terminated];
    const WRITE: &[St] = &[Instantiated, Init, StepComplete];
    const AFTER: &[St] = &[StepComplete, StepFailed, Terminated];
    // SAFETY (for every closure): `c` is live and each array is valid for the length passed with it.
    unsafe {
        vec![
            (
                "fmi2SetDebugLogging",
                |i: &Inst| lib().fmi2SetDebugLogging(i.c, 1, 0, null()),
                &ALL,
                OK,
            ),
            (
                "fmi2SetupExperiment",
                |i: &Inst| i.setup(None),
                &[Instantiated],
                OK,
            ),
            (
                "fmi2EnterInitializationMode",
                |i: &Inst| i.enter_init(),
                &[Instantiated],
                OK,
            ),
            (
                "fmi2ExitInitializationMode",
                |i: &Inst| i.exit_init(),
                &[Init],
                OK,
            ),
            (
                "fmi2Terminate",
                |i: &Inst| lib().fmi2Terminate(i.c),
                &[StepComplete, StepFailed],
                OK,
            ),
            ("fmi2Reset", |i: &Inst| lib().fmi2Reset(i.c), &ALL, OK),
            (
                "fmi2GetReal",
                |i: &Inst| i.get_real(&[RealVar::psi.vr()]).0,
                READ,
                OK,
            ),
            (
                "fmi2GetInteger",
                |i: &Inst| {
                    let mut v = [0];
                    lib().fmi2GetInteger(i.c, &IntegerVar::regime.vr(), 1, v.as_mut_ptr())
                },
                READ,
                OK,
            ),
            (
                "fmi2GetBoolean",
                |i: &Inst| lib().fmi2GetBoolean(i.c, null(), 0, null_mut()),
                READ,
                OK,
            ),
            (
                "fmi2GetString",
                |i: &Inst| lib().fmi2GetString(i.c, null(), 0, null_mut()),
                READ,
                OK,
            ),
            (
                "fmi2SetReal",
                |i: &Inst| i.set_real(&[RealVar::V.vr()], &[1.0]),
                WRITE,
                OK,
            ),
            (
                "fmi2SetInteger",
                |i: &Inst| lib().fmi2SetInteger(i.c, null(), 0, null()),
                WRITE,
                OK,
            ),
            (
                "fmi2SetBoolean",
                |i: &Inst| lib().fmi2SetBoolean(i.c, null(), 0, null()),
                WRITE,
                OK,
            ),
            (
                "fmi2SetString",
                |i: &Inst| lib().fmi2SetString(i.c, null(), 0, null()),
                WRITE,
                OK,
            ),
            (
                "fmi2SetRealInputDerivatives",
                |i: &Inst| lib().fmi2SetRealInputDerivatives(i.c, null(), 0, null(), null()),
                WRITE,
                OK,
            ),
            (
                "fmi2GetRealOutputDerivatives",
                |i: &Inst| lib().fmi2GetRealOutputDerivatives(i.c, null(), 0, null(), null_mut()),
                AFTER,
                OK,
            ),
            (
                "fmi2DoStep",
                |i: &Inst| i.do_step(0.0, 0.01),
                &[StepComplete],
                OK,
            ),
            (
                "fmi2CancelStep",
                |i: &Inst| lib().fmi2CancelStep(i.c),
                &[],
                OK,
            ),
            (
                "fmi2GetStatus",
                |i: &Inst| {
                    let mut s = OK;
                    lib().fmi2GetStatus(i.c, fmi2StatusKind_fmi2DoStepStatus, &mut s)
                },
                AFTER,
                DISCARD,
            ),
            (
                "fmi2GetRealStatus",
                |i: &Inst| {
                    let mut t = f64::NAN;
                    lib().fmi2GetRealStatus(i.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t)
                },
                AFTER,
                OK,
            ),
            (
                "fmi2GetIntegerStatus",
                |i: &Inst| {
                    let mut v = 0;
                    lib().fmi2GetIntegerStatus(i.c, fmi2StatusKind_fmi2DoStepStatus, &mut v)
                },
                AFTER,
                DISCARD,
            ),
            (
                "fmi2GetBooleanStatus",
                |i: &Inst| {
                    let mut v = 0;
                    lib().fmi2GetBooleanStatus(i.c, fmi2StatusKind_fmi2Terminated, &mut v)
                },
                AFTER,
                OK,
            ),
            (
                "fmi2GetStringStatus",
                |i: &Inst| {
                    let mut v: fmi2String = null();
                    lib().fmi2GetStringStatus(i.c, fmi2StatusKind_fmi2PendingStatus, &mut v)
                },
                AFTER,
                DISCARD,
            ),
            (
                "fmi2GetFMUstate/fmi2FreeFMUstate",
                |i: &Inst| {
                    let mut s: fmi2FMUstate = null_mut();
                    let got = lib().fmi2GetFMUstate(i.c, &mut s);
                    let freed = lib().fmi2FreeFMUstate(i.c, &mut s);
                    assert!(s.is_null(), "fmi2FreeFMUstate sets the handle to NULL");
                    got.max(freed)
                },
                &ALL,
                OK,
            ),
            (
                "fmi2SetFMUstate",
                |i: &Inst| {
                    let mut s: fmi2FMUstate = null_mut();
                    assert_eq!(lib().fmi2GetFMUstate(i.c, &mut s), OK);
                    let set = lib().fmi2SetFMUstate(i.c, s);
                    lib().fmi2FreeFMUstate(i.c, &mut s);
                    set
                },
                &ALL,
                OK,
            ),
            (
                "fmi2SerializeFMUstate/fmi2DeSerializeFMUstate",
                |i: &Inst| {
                    let mut s: fmi2FMUstate = null_mut();
                    assert_eq!(lib().fmi2GetFMUstate(i.c, &mut s), OK);
                    let mut size = 0;
                    let sized = lib().fmi2SerializedFMUstateSize(i.c, s, &mut size);
                    let mut bytes = vec![0 as c_char; size];
                    let written = lib().fmi2SerializeFMUstate(i.c, s, bytes.as_mut_ptr(), size);
                    let mut back: fmi2FMUstate = null_mut();
                    let read = lib().fmi2DeSerializeFMUstate(i.c, bytes.as_ptr(), size, &mut back);
                    lib().fmi2FreeFMUstate(i.c, &mut s);
                    lib().fmi2FreeFMUstate(i.c, &mut back);
                    sized.max(written).max(read)
                },
                &ALL,
                OK,
            ),
            (
                "fmi2GetDirectionalDerivative",
                |i: &Inst| {
                    let (u, k, dk, mut du) = ([RealVar::F.vr()], [RealVar::qL.vr()], [1.0], [0.0]);
                    lib().fmi2GetDirectionalDerivative(
                        i.c,
                        u.as_ptr(),
                        1,
                        k.as_ptr(),
                        1,
                        dk.as_ptr(),
                        du.as_mut_ptr(),
                    )
                },
                READ,
                OK,
            ),
            (
                "fmi2EnterEventMode",
                |i: &Inst| lib().fmi2EnterEventMode(i.c),
                &[],
                OK,
            ),
            (
                "fmi2EnterContinuousTimeMode",
                |i: &Inst| lib().fmi2EnterContinuousTimeMode(i.c),
                &[],
                OK,
            ),
            (
                "fmi2SetTime",
                |i: &Inst| lib().fmi2SetTime(i.c, 0.0),
                &[],
                OK,
            ),
            (
                "fmi2GetDerivatives",
                |i: &Inst| {
                    let mut dx = [0.0; 3];
                    lib().fmi2GetDerivatives(i.c, dx.as_mut_ptr(), 3)
                },
                &[],
                OK,
            ),
        ]
    }
}

#[test]
fn every_function_in_every_state_returns_what_the_standard_says_and_reset_always_recovers() {
    for (name, call, allowed, status) in calls() {
        for state in ALL {
            let inst = reach(state);
            let want = if allowed.contains(&state) {
                status
            } else {
                ERROR
            };
            assert_eq!(call(&inst), want, "{name} in {state:?}");
            let log = inst.log();
            if want == ERROR {
                assert!(
                    log.iter().any(|m| m.contains("not allowed in state")
                        && m.contains(name.split('/').next().unwrap())),
                    "{name} in {state:?}: {log:?}"
                );
            }
            // SAFETY: `c` is live.
            assert_eq!(
                unsafe { lib().fmi2Reset(inst.c) },
                OK,
                "fmi2Reset after {name} in {state:?}"
            );
            assert_eq!(inst.setup(None), OK);
        }
    }
}

/// `value` as the FMU prints it.
fn shown(value: f64) -> String {
    format!("{value}")
}

#[test]
fn each_bad_parameter_value_is_refused_with_the_call_the_variable_and_the_value() {
    let positive = [
        RealVar::m,
        RealVar::J_C,
        RealVar::a,
        RealVar::sigma,
        RealVar::f1,
        RealVar::f2,
        RealVar::f3,
        RealVar::m1,
    ];
    let non_negative = [
        RealVar::k_t,
        RealVar::d_t,
        RealVar::m2,
        RealVar::m3,
        RealVar::m4,
    ];
    let mut cases: Vec<(RealVar, f64)> = Vec::new();
    for v in positive
        .iter()
        .chain(&non_negative)
        .chain(&[RealVar::l, RealVar::l_C])
    {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            cases.push((*v, bad));
        }
    }
    cases.extend(positive.iter().flat_map(|v| [(*v, 0.0), (*v, -1.0)]));
    cases.extend(non_negative.iter().map(|v| (*v, -1e-3)));
    cases.extend([
        (RealVar::l_C, 1e200),
        (RealVar::V, -1.0),
        (RealVar::V, f64::NAN),
        (RealVar::psi, f64::INFINITY),
    ]);
    for (var, bad) in cases {
        let inst = Inst::new(false);
        assert_eq!(inst.enter_init(), OK);
        let before = inst.get_real(&[var.vr()]).1[0];
        assert_eq!(
            inst.set_real(&[var.vr()], &[bad]),
            ERROR,
            "{} = {bad}",
            var.name()
        );
        let log = inst.log();
        let want = format!("fmi2SetReal: {} = {}", var.name(), shown(bad));
        assert!(
            log.iter().any(|m| m.starts_with(&want)),
            "{want:?} not in {log:?}"
        );
        assert_eq!(
            inst.get_real(&[var.vr()]).1[0].to_bits(),
            before.to_bits(),
            "{} changed",
            var.name()
        );
    }
}

#[test]
fn bad_arguments_to_set_get_and_do_step_are_refused_and_logged() {
    let inst = Inst::new(false);
    assert_eq!(inst.setup(Some(1.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    let expect = |status: fmi2Status, needle: &str| {
        assert_eq!(status, ERROR, "{needle}");
        let log = inst.log();
        assert!(
            log.iter().any(|m| m.contains(needle)),
            "{needle:?} not in {log:?}"
        );
    };
    expect(
        inst.set_real(&[999], &[1.0]),
        "fmi2SetReal: value reference 999 is not a Real variable",
    );
    expect(
        inst.get_real(&[IntegerVar::regime.vr()]).0,
        "it belongs to the Integer variable regime",
    );
    // SAFETY: NULL arrays with nvr > 0 are what is under test; the FMU must not read them.
    unsafe {
        expect(
            lib().fmi2SetReal(inst.c, &RealVar::d_t.vr(), 1, null()),
            "fmi2SetReal: value is NULL",
        );
        expect(
            lib().fmi2GetReal(inst.c, null(), 2, null_mut()),
            "fmi2GetReal: vr is NULL",
        );
    }
    assert_eq!(inst.exit_init(), OK);
    expect(
        inst.set_real(&[RealVar::d_t.vr()], &[0.5]),
        "fmi2SetReal: d_t = 0.5 refused: d_t is a fixed parameter",
    );
    for h in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        expect(
            inst.do_step(0.0, h),
            &format!("fmi2DoStep: communicationStepSize = {}", shown(h)),
        );
    }
    expect(
        inst.do_step(5.0, 0.1),
        "fmi2DoStep: currentCommunicationPoint = 5 refused",
    );
    expect(inst.do_step(0.0, 2.0), "goes past stopTime = 1");
    assert_eq!(inst.do_step(0.0, 0.5), OK, "the refusals changed nothing");
}

#[test]
fn instantiate_refuses_what_it_cannot_use_and_accepts_every_resource_uri_spelling() {
    let refused = |name: Option<&str>, kind: fmi2Type, guid: &str, key: &str, needle: &str| {
        let c = instantiate(name, kind, guid, None, &callbacks(), false);
        assert!(c.is_null(), "{needle}");
        let log = support::take_messages(key);
        assert!(
            log.iter()
                .any(|(_, m)| m.starts_with("fmi2Instantiate: ") && m.contains(needle)),
            "{log:?}"
        );
    };
    let name = support::unique_name("guid");
    refused(
        Some(&name),
        fmi2Type_fmi2CoSimulation,
        "{00000000-0000-0000-0000-000000000000}",
        &name,
        "fmuGUID",
    );
    let name = support::unique_name("type");
    refused(Some(&name), 7, GUID, &name, "fmuType = 7");
    refused(
        None,
        fmi2Type_fmi2CoSimulation,
        GUID,
        "",
        "instanceName is NULL or empty",
    );
    refused(
        Some(""),
        fmi2Type_fmi2CoSimulation,
        GUID,
        "",
        "instanceName is NULL or empty",
    );
    // A NULL logger logs nowhere; the instance works, and refuses bad input without a logger to tell.
    let no_logger = fmi2CallbackFunctions {
        logger: None,
        ..callbacks()
    };
    for kind in [fmi2Type_fmi2CoSimulation, fmi2Type_fmi2ModelExchange] {
        let c = instantiate(Some("quiet"), kind, GUID, None, &no_logger, true);
        assert!(!c.is_null());
        let quiet = Inst {
            c,
            name: "quiet".to_owned(),
        };
        assert_eq!(quiet.set_real(&[RealVar::m.vr()], &[-1.0]), ERROR);
        assert_eq!(quiet.setup(Some(1.0)), OK);
        assert_eq!(quiet.enter_init(), OK);
        assert_eq!(quiet.exit_init(), OK);
        if kind == fmi2Type_fmi2CoSimulation {
            assert_eq!(quiet.do_step(0.0, 0.5), OK);
            assert_eq!(quiet.do_step(0.0, 0.5), ERROR, "a far communication point");
        }
        assert!(quiet.log().is_empty());
    }
    assert!(instantiate(
        Some("x"),
        fmi2Type_fmi2CoSimulation,
        GUID,
        None,
        null(),
        false
    )
    .is_null());

    for uri in [
        "file:///tmp/my%20fmu/resources",
        "file:////tmp/my%20fmu/resources",
        "file:/tmp/my%20fmu/resources",
    ] {
        let name = support::unique_name("uri");
        let c = instantiate(
            Some(&name),
            fmi2Type_fmi2CoSimulation,
            GUID,
            Some(uri),
            &callbacks(),
            true,
        );
        assert!(!c.is_null(), "{uri}");
        let log = support::take_messages(&name);
        assert!(
            log.iter()
                .any(|(_, m)| m.contains("\"/tmp/my fmu/resources\"")),
            "{uri}: {log:?}"
        );
        // SAFETY: `c` is live and freed once.
        unsafe { lib().fmi2FreeInstance(c) };
    }
    // SAFETY: freeing NULL is a no-op by the standard.
    unsafe { lib().fmi2FreeInstance(null_mut()) };
}

/// The states of a Model Exchange instance a master can reach.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Me {
    Instantiated,
    Init,
    Event,
    Continuous,
    Terminated,
}

fn reach_me(state: Me) -> Inst {
    let name = support::unique_name("abi-me");
    let c = instantiate(
        Some(&name),
        fmi2Type_fmi2ModelExchange,
        GUID,
        None,
        &callbacks(),
        false,
    );
    let inst = Inst { c, name };
    // SAFETY: `c` is live.
    unsafe {
        if state != Me::Instantiated {
            assert_eq!(inst.setup(None), OK);
            assert_eq!(inst.enter_init(), OK);
        }
        if matches!(state, Me::Event | Me::Continuous | Me::Terminated) {
            assert_eq!(inst.exit_init(), OK);
        }
        match state {
            Me::Continuous => assert_eq!(lib().fmi2EnterContinuousTimeMode(c), OK),
            Me::Terminated => assert_eq!(lib().fmi2Terminate(c), OK),
            _ => {}
        }
    }
    inst.log();
    inst
}

#[test]
fn model_exchange_functions_follow_the_me_state_machine() {
    use Me::*;
    const READ: &[Me] = &[Init, Event, Continuous, Terminated];
    const MODES: &[Me] = &[Event, Continuous];
    type MeCall = fn(&Inst) -> fmi2Status;
    // SAFETY (for every closure): `c` is live and each array is valid for the length passed with it.
    let table: Vec<(&str, MeCall, &[Me])> = unsafe {
        vec![
            (
                "fmi2EnterEventMode",
                |i: &Inst| lib().fmi2EnterEventMode(i.c),
                MODES,
            ),
            (
                "fmi2NewDiscreteStates",
                |i: &Inst| {
                    let mut info = fmi2EventInfo::default();
                    lib().fmi2NewDiscreteStates(i.c, &mut info)
                },
                &[Event],
            ),
            (
                "fmi2EnterContinuousTimeMode",
                |i: &Inst| lib().fmi2EnterContinuousTimeMode(i.c),
                &[Event],
            ),
            (
                "fmi2CompletedIntegratorStep",
                |i: &Inst| {
                    let (mut enter, mut stop) = (0, 0);
                    lib().fmi2CompletedIntegratorStep(i.c, 1, &mut enter, &mut stop)
                },
                &[Continuous],
            ),
            ("fmi2SetTime", |i: &Inst| lib().fmi2SetTime(i.c, 0.5), MODES),
            // Lenient: also in event mode, where FMPy re-sets the states after an event.
            (
                "fmi2SetContinuousStates",
                |i: &Inst| lib().fmi2SetContinuousStates(i.c, [0.0, 0.1, 0.001].as_ptr(), 3),
                MODES,
            ),
            // Also in Initialization Mode, where x0 and the region are known (as the Reference FMUs allow).
            (
                "fmi2GetDerivatives",
                |i: &Inst| {
                    let mut dx = [0.0; 3];
                    lib().fmi2GetDerivatives(i.c, dx.as_mut_ptr(), 3)
                },
                &[Init, Event, Continuous, Terminated],
            ),
            (
                "fmi2GetEventIndicators",
                |i: &Inst| {
                    let mut z = [0.0; 4];
                    lib().fmi2GetEventIndicators(i.c, z.as_mut_ptr(), 4)
                },
                &[Init, Event, Continuous, Terminated],
            ),
            (
                "fmi2GetContinuousStates",
                |i: &Inst| {
                    let mut x = [0.0; 3];
                    lib().fmi2GetContinuousStates(i.c, x.as_mut_ptr(), 3)
                },
                &[Init, Event, Continuous, Terminated],
            ),
            (
                "fmi2GetNominalsOfContinuousStates",
                |i: &Inst| {
                    let mut n = [0.0; 3];
                    lib().fmi2GetNominalsOfContinuousStates(i.c, n.as_mut_ptr(), 3)
                },
                &[Instantiated, Init, Event, Continuous, Terminated],
            ),
            (
                "fmi2GetReal",
                |i: &Inst| i.get_real(&[RealVar::der_qL.vr()]).0,
                READ,
            ),
            ("fmi2Terminate", |i: &Inst| lib().fmi2Terminate(i.c), MODES),
            ("fmi2DoStep", |i: &Inst| i.do_step(0.0, 0.1), &[]),
        ]
    };
    for (name, call, allowed) in table {
        for state in [Instantiated, Init, Event, Continuous, Terminated] {
            let inst = reach_me(state);
            let want = if allowed.contains(&state) { OK } else { ERROR };
            assert_eq!(call(&inst), want, "{name} in {state:?}: {:?}", inst.log());
            // SAFETY: `c` is live.
            assert_eq!(
                unsafe { lib().fmi2Reset(inst.c) },
                OK,
                "fmi2Reset after {name} in {state:?}"
            );
        }
    }
}

/// Resident set size of this process, bytes (Linux).
fn resident_bytes() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: u64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

#[test]
fn ten_thousand_instantiate_free_cycles_do_not_grow_resident_memory() {
    let cycle = || {
        let inst = Inst::new(false);
        assert_eq!(inst.setup(None), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), OK);
        assert_eq!(inst.do_step(0.0, 0.01), OK);
        let mut s: fmi2FMUstate = null_mut();
        // SAFETY: `c` is live; the state is freed in the same cycle.
        unsafe {
            assert_eq!(lib().fmi2GetFMUstate(inst.c, &mut s), OK);
            assert_eq!(lib().fmi2FreeFMUstate(inst.c, &mut s), OK);
        }
    };
    // Warm up: allocator arenas, the log capture's map, lazily loaded pages of the library.
    (0..1000).for_each(|_| cycle());
    let before = resident_bytes();
    (0..10_000).for_each(|_| cycle());
    let grown = resident_bytes().saturating_sub(before);
    eprintln!("resident memory: {before} bytes before 10,000 cycles, grown by {grown}");
    // A leak of even 100 bytes a cycle would show as 1 MB.
    assert!(
        grown < 512 * 1024,
        "resident memory grew by {grown} bytes over 10,000 cycles"
    );
}

//! Every state-dependent export of the packaged library, in every state of both state machines, against this
//! file's own transcription of the FMI 2.0 tables (Model Exchange §3.2.3, Co-Simulation §4.2.4) and the list of
//! places where the FMU is deliberately more lenient. A refused call must return fmi2Error, log why, and leave
//! the instance in its state: the state is read back from a serialized FMU state, and a call that is legal there
//! must still work. Then every export with a NULL component, and NULL output pointers.
//!
//! The Error state is reached through the C ABI as an importer could: an FMU state saved in the Error state
//! (here: a state's bytes with the state field changed and the checksum recomputed) and restored.

mod support;

use std::ffi::c_char;
use std::ptr::{null, null_mut};

use caster_wheel::model_exchange::INDICATORS;
use caster_wheel::variables::{IntegerVar, RealVar, GUID};
use fmi_sys::fmi2::*;
use support::fmi2::raw::{callbacks, instantiate, lib, Inst};

const OK: fmi2Status = fmi2Status_fmi2OK;
const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Cs,
    Me,
}

/// The states of FMI 2.0 a master can drive this FMU into (stepInProgress and stepCanceled need an
/// asynchronous step, which this FMU never takes; fatal is never entered).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum S {
    Instantiated,
    Init,
    Event,
    Continuous,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}
use S::*;

const CS_STATES: [S; 6] = [
    Instantiated,
    Init,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
];
const ME_STATES: [S; 6] = [Instantiated, Init, Event, Continuous, Terminated, Error];

/// Where the standard's tables allow each function (the union over both interfaces; a state of the other
/// interface never occurs). Transcribed from FMI 2.0 §3.2.3 and §4.2.4, not from the FMU's code.
fn standard(name: &str) -> &'static [S] {
    const ALIVE: &[S] = &[
        Instantiated,
        Init,
        Event,
        Continuous,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ];
    const READ: &[S] = &[
        Init,
        Event,
        Continuous,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ];
    match name {
        "fmi2SetDebugLogging" | "fmi2Reset" => ALIVE,
        "fmi2GetFMUstate" | "fmi2SetFMUstate" | "fmi2FreeFMUstate" => ALIVE,
        "fmi2SerializedFMUstateSize" | "fmi2SerializeFMUstate" | "fmi2DeSerializeFMUstate" => ALIVE,
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => &[Instantiated],
        "fmi2ExitInitializationMode" => &[Init],
        "fmi2Terminate" => &[Event, Continuous, StepComplete, StepFailed],
        "fmi2GetReal" | "fmi2GetInteger" | "fmi2GetBoolean" | "fmi2GetString" => READ,
        "fmi2GetDirectionalDerivative" => READ,
        "fmi2SetReal" => &[Instantiated, Init, Event, Continuous, StepComplete],
        "fmi2SetInteger" | "fmi2SetBoolean" | "fmi2SetString" => {
            &[Instantiated, Init, Event, StepComplete]
        }
        // Model Exchange only.
        "fmi2EnterEventMode" | "fmi2SetTime" => &[Event, Continuous],
        "fmi2NewDiscreteStates" | "fmi2EnterContinuousTimeMode" => &[Event],
        "fmi2CompletedIntegratorStep" | "fmi2SetContinuousStates" => &[Continuous],
        "fmi2GetEventIndicators" | "fmi2GetContinuousStates" => {
            &[Init, Event, Continuous, Terminated, Error]
        }
        "fmi2GetDerivatives" => &[Event, Continuous, Terminated, Error],
        "fmi2GetNominalsOfContinuousStates" => {
            &[Instantiated, Event, Continuous, Terminated, Error]
        }
        // Co-Simulation only.
        "fmi2SetRealInputDerivatives" => &[Instantiated, Init, StepComplete],
        "fmi2GetRealOutputDerivatives" => &[StepComplete, StepFailed, Terminated, Error],
        "fmi2DoStep" => &[StepComplete],
        "fmi2CancelStep" => &[],
        "fmi2GetStatus"
        | "fmi2GetRealStatus"
        | "fmi2GetIntegerStatus"
        | "fmi2GetBooleanStatus"
        | "fmi2GetStringStatus" => &[StepComplete, StepFailed, Terminated],
        other => panic!("{other} is not in the tables"),
    }
}

/// Where the FMU allows more than the table, and why (docs/guarantees.md, "Behaviour at the C boundary, in detail").
const LENIENT: &[(Kind, &str, S, &str)] = &[
    (
        Kind::Me,
        "fmi2SetContinuousStates",
        Event,
        "FMPy re-sets the states after an event",
    ),
    (
        Kind::Me,
        "fmi2GetDerivatives",
        Init,
        "x0 and the region are known",
    ),
    (
        Kind::Me,
        "fmi2GetNominalsOfContinuousStates",
        Init,
        "constant nominals",
    ),
];

fn is_me_only(name: &str) -> bool {
    matches!(
        name,
        "fmi2EnterEventMode"
            | "fmi2SetTime"
            | "fmi2NewDiscreteStates"
            | "fmi2EnterContinuousTimeMode"
            | "fmi2CompletedIntegratorStep"
            | "fmi2SetContinuousStates"
            | "fmi2GetEventIndicators"
            | "fmi2GetContinuousStates"
            | "fmi2GetDerivatives"
            | "fmi2GetNominalsOfContinuousStates"
    )
}

fn is_cs_only(name: &str) -> bool {
    matches!(
        name,
        "fmi2SetRealInputDerivatives"
            | "fmi2GetRealOutputDerivatives"
            | "fmi2DoStep"
            | "fmi2CancelStep"
            | "fmi2GetStatus"
            | "fmi2GetRealStatus"
            | "fmi2GetIntegerStatus"
            | "fmi2GetBooleanStatus"
            | "fmi2GetStringStatus"
    )
}

/// The status the FMU must answer `name` with in `state` of a `kind` instance.
fn expected(kind: Kind, name: &str, state: S) -> fmi2Status {
    let other_interface = match kind {
        Kind::Cs => is_me_only(name),
        Kind::Me => is_cs_only(name),
    };
    let allowed = !other_interface
        && (standard(name).contains(&state)
            || LENIENT
                .iter()
                .any(|(k, n, s, _)| *k == kind && *n == name && *s == state));
    match name {
        _ if !allowed => ERROR,
        // No step runs asynchronously: there is no such status to give (FMI 2.0 §4.2.3).
        "fmi2GetStatus" | "fmi2GetIntegerStatus" | "fmi2GetStringStatus" => DISCARD,
        _ => OK,
    }
}

type Export = fn(fmi2Component) -> fmi2Status;

/// Takes an FMU state of `c` and frees it; the status of the worse of the two calls.
///
/// # Safety
/// `c` is NULL or live.
unsafe fn with_state(c: fmi2Component, f: impl FnOnce(fmi2FMUstate) -> fmi2Status) -> fmi2Status {
    let mut s: fmi2FMUstate = null_mut();
    // SAFETY: per the function's contract; `s` is a valid out-pointer.
    unsafe {
        let got = lib().fmi2GetFMUstate(c, &mut s);
        let result = f(s);
        lib().fmi2FreeFMUstate(c, &mut s);
        got.max(result)
    }
}

/// Each state-dependent export (all but fmi2GetTypesPlatform, fmi2GetVersion, fmi2Instantiate and
/// fmi2FreeInstance), called with valid arguments.
fn exports() -> Vec<(&'static str, Export)> {
    // SAFETY (for every closure): `c` is NULL or live, and each array is valid for the length passed with it.
    unsafe {
        vec![
            ("fmi2SetDebugLogging", |c| {
                lib().fmi2SetDebugLogging(c, 1, 0, null())
            }),
            ("fmi2SetupExperiment", |c| {
                lib().fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 10.0)
            }),
            ("fmi2EnterInitializationMode", |c| {
                lib().fmi2EnterInitializationMode(c)
            }),
            ("fmi2ExitInitializationMode", |c| {
                lib().fmi2ExitInitializationMode(c)
            }),
            ("fmi2Terminate", |c| lib().fmi2Terminate(c)),
            ("fmi2Reset", |c| lib().fmi2Reset(c)),
            ("fmi2GetReal", |c| {
                let mut v = [0.0];
                lib().fmi2GetReal(c, &RealVar::psi.vr(), 1, v.as_mut_ptr())
            }),
            ("fmi2GetInteger", |c| {
                let mut v = [0];
                lib().fmi2GetInteger(c, &IntegerVar::regime.vr(), 1, v.as_mut_ptr())
            }),
            ("fmi2GetBoolean", |c| {
                lib().fmi2GetBoolean(c, null(), 0, null_mut())
            }),
            ("fmi2GetString", |c| {
                lib().fmi2GetString(c, null(), 0, null_mut())
            }),
            ("fmi2SetReal", |c| {
                lib().fmi2SetReal(c, &RealVar::V.vr(), 1, &1.0)
            }),
            ("fmi2SetInteger", |c| {
                lib().fmi2SetInteger(c, null(), 0, null())
            }),
            ("fmi2SetBoolean", |c| {
                lib().fmi2SetBoolean(c, null(), 0, null())
            }),
            ("fmi2SetString", |c| {
                lib().fmi2SetString(c, null(), 0, null())
            }),
            ("fmi2GetFMUstate", |c| with_state(c, |_| OK)),
            ("fmi2SetFMUstate", |c| {
                with_state(c, |s| lib().fmi2SetFMUstate(c, s))
            }),
            ("fmi2FreeFMUstate", |c| {
                let mut s: fmi2FMUstate = null_mut();
                let got = lib().fmi2GetFMUstate(c, &mut s);
                got.max(lib().fmi2FreeFMUstate(c, &mut s))
            }),
            ("fmi2SerializedFMUstateSize", |c| {
                with_state(c, |s| {
                    let mut size = 0;
                    lib().fmi2SerializedFMUstateSize(c, s, &mut size)
                })
            }),
            ("fmi2SerializeFMUstate", |c| {
                with_state(c, |s| {
                    let mut bytes = vec![0 as c_char; 4096];
                    let mut size = 0;
                    let sized = lib().fmi2SerializedFMUstateSize(c, s, &mut size);
                    sized.max(lib().fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), size))
                })
            }),
            ("fmi2DeSerializeFMUstate", |c| {
                let bytes = state_bytes(c).unwrap_or_default();
                let mut back: fmi2FMUstate = null_mut();
                let read = lib().fmi2DeSerializeFMUstate(c, bytes.as_ptr(), bytes.len(), &mut back);
                lib().fmi2FreeFMUstate(c, &mut back);
                read
            }),
            ("fmi2GetDirectionalDerivative", |c| {
                let mut du = [0.0];
                lib().fmi2GetDirectionalDerivative(
                    c,
                    &RealVar::F.vr(),
                    1,
                    &RealVar::qL.vr(),
                    1,
                    &1.0,
                    du.as_mut_ptr(),
                )
            }),
            ("fmi2EnterEventMode", |c| lib().fmi2EnterEventMode(c)),
            ("fmi2NewDiscreteStates", |c| {
                let mut info = fmi2EventInfo::default();
                lib().fmi2NewDiscreteStates(c, &mut info)
            }),
            ("fmi2EnterContinuousTimeMode", |c| {
                lib().fmi2EnterContinuousTimeMode(c)
            }),
            ("fmi2CompletedIntegratorStep", |c| {
                let (mut enter, mut stop) = (0, 0);
                lib().fmi2CompletedIntegratorStep(c, 1, &mut enter, &mut stop)
            }),
            ("fmi2SetTime", |c| lib().fmi2SetTime(c, 0.0)),
            ("fmi2SetContinuousStates", |c| {
                lib().fmi2SetContinuousStates(c, [0.01, 0.0, 0.0].as_ptr(), 3)
            }),
            ("fmi2GetDerivatives", |c| {
                let mut dx = [0.0; 3];
                lib().fmi2GetDerivatives(c, dx.as_mut_ptr(), 3)
            }),
            ("fmi2GetEventIndicators", |c| {
                let mut z = [0.0; INDICATORS];
                lib().fmi2GetEventIndicators(c, z.as_mut_ptr(), INDICATORS)
            }),
            ("fmi2GetContinuousStates", |c| {
                let mut x = [0.0; 3];
                lib().fmi2GetContinuousStates(c, x.as_mut_ptr(), 3)
            }),
            ("fmi2GetNominalsOfContinuousStates", |c| {
                let mut n = [0.0; 3];
                lib().fmi2GetNominalsOfContinuousStates(c, n.as_mut_ptr(), 3)
            }),
            ("fmi2SetRealInputDerivatives", |c| {
                lib().fmi2SetRealInputDerivatives(c, null(), 0, null(), null())
            }),
            ("fmi2GetRealOutputDerivatives", |c| {
                lib().fmi2GetRealOutputDerivatives(c, null(), 0, null(), null_mut())
            }),
            ("fmi2DoStep", |c| lib().fmi2DoStep(c, 0.0, 0.01, 1)),
            ("fmi2CancelStep", |c| lib().fmi2CancelStep(c)),
            ("fmi2GetStatus", |c| {
                let mut s = OK;
                lib().fmi2GetStatus(c, fmi2StatusKind_fmi2DoStepStatus, &mut s)
            }),
            ("fmi2GetRealStatus", |c| {
                let mut t = f64::NAN;
                lib().fmi2GetRealStatus(c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t)
            }),
            ("fmi2GetIntegerStatus", |c| {
                let mut v = 0;
                lib().fmi2GetIntegerStatus(c, fmi2StatusKind_fmi2DoStepStatus, &mut v)
            }),
            ("fmi2GetBooleanStatus", |c| {
                let mut v = 0;
                lib().fmi2GetBooleanStatus(c, fmi2StatusKind_fmi2Terminated, &mut v)
            }),
            ("fmi2GetStringStatus", |c| {
                let mut v: fmi2String = null();
                lib().fmi2GetStringStatus(c, fmi2StatusKind_fmi2PendingStatus, &mut v)
            }),
        ]
    }
}

/// The serialized bytes of a state of `c`, if the FMU gives them.
///
/// # Safety
/// `c` is NULL or live.
unsafe fn state_bytes(c: fmi2Component) -> Option<Vec<c_char>> {
    let mut bytes = None;
    // SAFETY: per the function's contract; the buffer holds `size` bytes.
    unsafe {
        with_state(c, |s| {
            let mut size = 0;
            if lib().fmi2SerializedFMUstateSize(c, s, &mut size) != OK {
                return ERROR;
            }
            let mut buffer = vec![0 as c_char; size];
            let status = lib().fmi2SerializeFMUstate(c, s, buffer.as_mut_ptr(), size);
            bytes = Some(buffer);
            status
        });
    }
    bytes
}

/// Offset of the state-machine byte in a serialized state: magic, version, GUID length and GUID, body length,
/// then the body, whose first byte is the interface and second the state (docs/guarantees.md, "FMU state").
fn state_byte_offset() -> usize {
    support::state_body_offset() + 1
}

/// The position of each state in the FMU's serialized state field (the order of FMI 2.0's state list).
fn code(state: S) -> u8 {
    match state {
        Instantiated => 0,
        Init => 1,
        Event => 2,
        Continuous => 3,
        StepComplete => 4,
        StepFailed => 5,
        Terminated => 7,
        Error => 8,
    }
}

/// The state `c` is in, read from a serialized FMU state.
fn state_of(c: fmi2Component) -> u8 {
    // SAFETY: `c` is live.
    let bytes = unsafe { state_bytes(c) }.expect("an FMU state can be taken in every state");
    bytes[state_byte_offset()] as u8
}

/// Puts `inst` into `state` by restoring a copy of its own FMU state with the state field changed.
fn force_state(inst: &Inst, state: S) {
    // SAFETY: `c` is live; the buffers hold the lengths passed.
    unsafe {
        let mut bytes: Vec<u8> = state_bytes(inst.c)
            .unwrap()
            .iter()
            .map(|b| *b as u8)
            .collect();
        bytes[state_byte_offset()] = code(state);
        let bytes = support::reseal(bytes);
        let raw: Vec<c_char> = bytes.iter().map(|b| *b as c_char).collect();
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(
            lib().fmi2DeSerializeFMUstate(inst.c, raw.as_ptr(), raw.len(), &mut s),
            OK
        );
        assert_eq!(lib().fmi2SetFMUstate(inst.c, s), OK);
        lib().fmi2FreeFMUstate(inst.c, &mut s);
    }
}

fn new_instance(kind: Kind) -> Inst {
    let name = support::unique_name("sm");
    let fmu_type = match kind {
        Kind::Cs => fmi2Type_fmi2CoSimulation,
        Kind::Me => fmi2Type_fmi2ModelExchange,
    };
    let c = instantiate(Some(&name), fmu_type, GUID, None, &callbacks(), false);
    assert!(!c.is_null());
    Inst { c, name }
}

/// A fresh instance driven into `state` by the calls a master makes.
fn reach(kind: Kind, state: S) -> Inst {
    let inst = new_instance(kind);
    if state == StepFailed {
        // The finite-time blow-up of docs/model.md.
        let vr = [RealVar::psi.vr(), RealVar::Omega.vr(), RealVar::V.vr()];
        assert_eq!(inst.set_real(&vr, &[1.5, 10.0, 6.0]), OK);
    }
    if state != Instantiated {
        assert_eq!(inst.setup(Some(10.0)), OK);
        assert_eq!(inst.enter_init(), OK);
    }
    if !matches!(state, Instantiated | Init) {
        assert_eq!(inst.exit_init(), OK);
    }
    // SAFETY: `c` is live.
    unsafe {
        match (kind, state) {
            (_, StepFailed) => assert_eq!(inst.do_step(0.0, 5.0), DISCARD),
            (Kind::Me, Continuous) => assert_eq!(lib().fmi2EnterContinuousTimeMode(inst.c), OK),
            (_, Terminated) => assert_eq!(lib().fmi2Terminate(inst.c), OK),
            (_, Error) => force_state(&inst, Error),
            _ => {}
        }
    }
    assert_eq!(state_of(inst.c), code(state), "{kind:?} {state:?} reached");
    inst.log();
    inst
}

/// A call that is legal in `state` and checks, by working, that the instance is still there.
fn still_works(kind: Kind, state: S, inst: &Inst) {
    let name = match (kind, state) {
        (_, Instantiated) => "fmi2EnterInitializationMode",
        (_, Init) => "fmi2ExitInitializationMode",
        (_, StepComplete) => "fmi2DoStep",
        (_, StepFailed) | (_, Terminated) | (_, Error) => "fmi2GetReal",
        (_, Event) => "fmi2NewDiscreteStates",
        (_, Continuous) => "fmi2CompletedIntegratorStep",
    };
    let call = exports().into_iter().find(|(n, _)| *n == name).unwrap().1;
    assert_eq!(
        call(inst.c),
        OK,
        "{name} after a refusal in {kind:?} {state:?}"
    );
}

#[test]
fn every_export_in_every_state_of_both_interfaces_answers_as_the_standard_says() {
    let exports = exports();
    assert_eq!(exports.len(), 40);
    let mut refusals = 0;
    for (kind, states) in [(Kind::Cs, CS_STATES), (Kind::Me, ME_STATES)] {
        for state in states {
            for (name, call) in &exports {
                let inst = reach(kind, state);
                let want = expected(kind, name, state);
                assert_eq!(
                    call(inst.c),
                    want,
                    "{name} in {kind:?} {state:?}: {:?}",
                    inst.log()
                );
                if want != ERROR {
                    continue;
                }
                refusals += 1;
                let log = inst.log();
                assert!(
                    log.iter().any(|m| m.starts_with(&format!("{name}: "))
                        && m.contains("not allowed in state")),
                    "{name} in {kind:?} {state:?}: {log:?}"
                );
                assert_eq!(
                    state_of(inst.c),
                    code(state),
                    "{name} in {kind:?} {state:?} moved the state"
                );
                still_works(kind, state, &inst);
            }
        }
    }
    // 2 interfaces × 6 states × 40 exports, most of them refused somewhere.
    assert!(refusals > 200, "{refusals}");
}

#[test]
fn reset_recovers_from_every_state_of_both_interfaces() {
    for (kind, states) in [(Kind::Cs, CS_STATES), (Kind::Me, ME_STATES)] {
        for state in states {
            let inst = reach(kind, state);
            // SAFETY: `c` is live.
            assert_eq!(unsafe { lib().fmi2Reset(inst.c) }, OK, "{kind:?} {state:?}");
            assert_eq!(state_of(inst.c), code(Instantiated));
            assert_eq!(inst.setup(None), OK);
            assert_eq!(inst.enter_init(), OK);
            assert_eq!(inst.exit_init(), OK);
        }
    }
}

#[test]
fn a_null_component_is_an_error_for_every_export_and_free_instance_ignores_it() {
    for (name, call) in exports() {
        assert_eq!(call(null_mut()), ERROR, "{name}");
    }
    // SAFETY: NULL is what is under test.
    unsafe { lib().fmi2FreeInstance(null_mut()) };
}

#[test]
fn null_output_pointers_are_refused_with_a_log_line() {
    let cs = reach(Kind::Cs, StepComplete);
    let me = reach(Kind::Me, Event);
    let expect = |inst: &Inst, status: fmi2Status, needle: &str| {
        assert_eq!(status, ERROR, "{needle}");
        let log = inst.log();
        assert!(
            log.iter().any(|m| m.contains(needle)),
            "{needle:?} not in {log:?}"
        );
    };
    // SAFETY: `c` is live; NULL pointers are what is under test.
    unsafe {
        let c = cs.c;
        expect(
            &cs,
            lib().fmi2GetStatus(c, fmi2StatusKind_fmi2DoStepStatus, null_mut()),
            "NULL",
        );
        expect(
            &cs,
            lib().fmi2GetRealStatus(c, fmi2StatusKind_fmi2LastSuccessfulTime, null_mut()),
            "NULL",
        );
        expect(
            &cs,
            lib().fmi2GetBooleanStatus(c, fmi2StatusKind_fmi2Terminated, null_mut()),
            "NULL",
        );
        expect(
            &cs,
            lib().fmi2GetIntegerStatus(c, fmi2StatusKind_fmi2DoStepStatus, null_mut()),
            "NULL",
        );
        expect(
            &cs,
            lib().fmi2GetStringStatus(c, fmi2StatusKind_fmi2PendingStatus, null_mut()),
            "NULL",
        );
        expect(&cs, lib().fmi2GetFMUstate(c, null_mut()), "NULL");
        expect(&cs, lib().fmi2SetFMUstate(c, null_mut()), "NULL");
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(lib().fmi2GetFMUstate(c, &mut s), OK);
        expect(
            &cs,
            lib().fmi2SerializedFMUstateSize(c, s, null_mut()),
            "NULL",
        );
        let mut size = 0;
        assert_eq!(lib().fmi2SerializedFMUstateSize(c, s, &mut size), OK);
        expect(
            &cs,
            lib().fmi2SerializeFMUstate(c, s, null_mut(), size),
            "NULL",
        );
        expect(
            &cs,
            lib().fmi2DeSerializeFMUstate(c, null(), 16, &mut s),
            "NULL",
        );
        let bytes = [0 as c_char; 16];
        expect(
            &cs,
            lib().fmi2DeSerializeFMUstate(c, bytes.as_ptr(), 16, null_mut()),
            "NULL",
        );
        assert_eq!(lib().fmi2FreeFMUstate(c, &mut s), OK);
        assert_eq!(
            lib().fmi2FreeFMUstate(c, null_mut()),
            OK,
            "freeing nothing is a no-op"
        );
        expect(&me, lib().fmi2NewDiscreteStates(me.c, null_mut()), "NULL");
        expect(&me, lib().fmi2GetDerivatives(me.c, null_mut(), 3), "NULL");
        expect(
            &me,
            lib().fmi2GetEventIndicators(me.c, null_mut(), INDICATORS),
            "NULL",
        );
        expect(
            &me,
            lib().fmi2GetContinuousStates(me.c, null_mut(), 3),
            "NULL",
        );
        expect(
            &me,
            lib().fmi2GetNominalsOfContinuousStates(me.c, null_mut(), 3),
            "NULL",
        );
        expect(&me, lib().fmi2SetContinuousStates(me.c, null(), 3), "NULL");
        assert_eq!(lib().fmi2EnterContinuousTimeMode(me.c), OK);
        let mut enter = 0;
        expect(
            &me,
            lib().fmi2CompletedIntegratorStep(me.c, 1, &mut enter, null_mut()),
            "NULL",
        );
        expect(
            &me,
            lib().fmi2CompletedIntegratorStep(me.c, 1, null_mut(), &mut enter),
            "NULL",
        );
    }
    // Neither instance lost its state.
    assert_eq!(state_of(cs.c), code(StepComplete));
    assert_eq!(cs.do_step(0.0, 0.01), OK);
    assert_eq!(state_of(me.c), code(Continuous));
}

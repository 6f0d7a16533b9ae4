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

use caster_wheel::variables::RealVar;
use fmi_sys::fmi2::*;
use support::fmi2::raw::{archives, callbacks, instantiate_in, Archive, Inst};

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

type Export = fn(&'static Archive, fmi2Component) -> fmi2Status;

/// Takes an FMU state of `c` and frees it; the status of the worse of the two calls.
///
/// # Safety
/// `c` is NULL or a live instance of `a`.
unsafe fn with_state(
    a: &Archive,
    c: fmi2Component,
    f: impl FnOnce(fmi2FMUstate) -> fmi2Status,
) -> fmi2Status {
    let mut s: fmi2FMUstate = null_mut();
    // SAFETY: per the function's contract; `s` is a valid out-pointer.
    unsafe {
        let got = a.binding().fmi2GetFMUstate(c, &mut s);
        let result = f(s);
        a.binding().fmi2FreeFMUstate(c, &mut s);
        got.max(result)
    }
}

/// Each state-dependent export (all but fmi2GetTypesPlatform, fmi2GetVersion, fmi2Instantiate and
/// fmi2FreeInstance), called with valid arguments.
fn exports() -> Vec<(&'static str, Export)> {
    // SAFETY (for every closure): `c` is NULL or a live instance of `a`, and each array is valid for the length
    // passed with it.
    unsafe {
        vec![
            ("fmi2SetDebugLogging", |a, c| {
                a.binding().fmi2SetDebugLogging(c, 1, 0, null())
            }),
            ("fmi2SetupExperiment", |a, c| {
                a.binding().fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 10.0)
            }),
            ("fmi2EnterInitializationMode", |a, c| {
                a.binding().fmi2EnterInitializationMode(c)
            }),
            ("fmi2ExitInitializationMode", |a, c| {
                a.binding().fmi2ExitInitializationMode(c)
            }),
            ("fmi2Terminate", |a, c| a.binding().fmi2Terminate(c)),
            ("fmi2Reset", |a, c| a.binding().fmi2Reset(c)),
            ("fmi2GetReal", |a, c| {
                let mut v = [0.0];
                a.binding().fmi2GetReal(c, &a.output, 1, v.as_mut_ptr())
            }),
            ("fmi2GetInteger", |a, c| {
                let mut v = [0];
                match &a.integer {
                    Some(vr) => a.binding().fmi2GetInteger(c, vr, 1, v.as_mut_ptr()),
                    None => a.binding().fmi2GetInteger(c, null(), 0, null_mut()),
                }
            }),
            ("fmi2GetBoolean", |a, c| {
                a.binding().fmi2GetBoolean(c, null(), 0, null_mut())
            }),
            ("fmi2GetString", |a, c| {
                a.binding().fmi2GetString(c, null(), 0, null_mut())
            }),
            ("fmi2SetReal", |a, c| {
                a.binding().fmi2SetReal(c, &a.input, 1, &1.0)
            }),
            ("fmi2SetInteger", |a, c| {
                a.binding().fmi2SetInteger(c, null(), 0, null())
            }),
            ("fmi2SetBoolean", |a, c| {
                a.binding().fmi2SetBoolean(c, null(), 0, null())
            }),
            ("fmi2SetString", |a, c| {
                a.binding().fmi2SetString(c, null(), 0, null())
            }),
            ("fmi2GetFMUstate", |a, c| with_state(a, c, |_| OK)),
            ("fmi2SetFMUstate", |a, c| {
                with_state(a, c, |s| a.binding().fmi2SetFMUstate(c, s))
            }),
            ("fmi2FreeFMUstate", |a, c| {
                let mut s: fmi2FMUstate = null_mut();
                let got = a.binding().fmi2GetFMUstate(c, &mut s);
                got.max(a.binding().fmi2FreeFMUstate(c, &mut s))
            }),
            ("fmi2SerializedFMUstateSize", |a, c| {
                with_state(a, c, |s| {
                    let mut size = 0;
                    a.binding().fmi2SerializedFMUstateSize(c, s, &mut size)
                })
            }),
            ("fmi2SerializeFMUstate", |a, c| {
                with_state(a, c, |s| {
                    let mut bytes = vec![0 as c_char; 4096];
                    let mut size = 0;
                    let sized = a.binding().fmi2SerializedFMUstateSize(c, s, &mut size);
                    sized.max(
                        a.binding()
                            .fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), size),
                    )
                })
            }),
            ("fmi2DeSerializeFMUstate", |a, c| {
                let bytes = state_bytes(a, c).unwrap_or_default();
                let mut back: fmi2FMUstate = null_mut();
                let read =
                    a.binding()
                        .fmi2DeSerializeFMUstate(c, bytes.as_ptr(), bytes.len(), &mut back);
                a.binding().fmi2FreeFMUstate(c, &mut back);
                read
            }),
            ("fmi2GetDirectionalDerivative", |a, c| {
                let mut du = [0.0];
                a.binding().fmi2GetDirectionalDerivative(
                    c,
                    &a.derivative.0,
                    1,
                    &a.derivative.1,
                    1,
                    &1.0,
                    du.as_mut_ptr(),
                )
            }),
            ("fmi2EnterEventMode", |a, c| {
                a.binding().fmi2EnterEventMode(c)
            }),
            ("fmi2NewDiscreteStates", |a, c| {
                let mut info = fmi2EventInfo::default();
                a.binding().fmi2NewDiscreteStates(c, &mut info)
            }),
            ("fmi2EnterContinuousTimeMode", |a, c| {
                a.binding().fmi2EnterContinuousTimeMode(c)
            }),
            ("fmi2CompletedIntegratorStep", |a, c| {
                let (mut enter, mut stop) = (0, 0);
                a.binding()
                    .fmi2CompletedIntegratorStep(c, 1, &mut enter, &mut stop)
            }),
            ("fmi2SetTime", |a, c| a.binding().fmi2SetTime(c, 0.0)),
            ("fmi2SetContinuousStates", |a, c| {
                let x = vec![0.01; a.states];
                a.binding().fmi2SetContinuousStates(c, x.as_ptr(), a.states)
            }),
            ("fmi2GetDerivatives", |a, c| {
                let mut dx = vec![0.0; a.states];
                a.binding().fmi2GetDerivatives(c, dx.as_mut_ptr(), a.states)
            }),
            ("fmi2GetEventIndicators", |a, c| {
                let mut z = vec![0.0; a.indicators];
                a.binding()
                    .fmi2GetEventIndicators(c, z.as_mut_ptr(), a.indicators)
            }),
            ("fmi2GetContinuousStates", |a, c| {
                let mut x = vec![0.0; a.states];
                a.binding()
                    .fmi2GetContinuousStates(c, x.as_mut_ptr(), a.states)
            }),
            ("fmi2GetNominalsOfContinuousStates", |a, c| {
                let mut n = vec![0.0; a.states];
                a.binding()
                    .fmi2GetNominalsOfContinuousStates(c, n.as_mut_ptr(), a.states)
            }),
            ("fmi2SetRealInputDerivatives", |a, c| {
                a.binding()
                    .fmi2SetRealInputDerivatives(c, null(), 0, null(), null())
            }),
            ("fmi2GetRealOutputDerivatives", |a, c| {
                a.binding()
                    .fmi2GetRealOutputDerivatives(c, null(), 0, null(), null_mut())
            }),
            ("fmi2DoStep", |a, c| a.binding().fmi2DoStep(c, 0.0, 0.01, 1)),
            ("fmi2CancelStep", |a, c| a.binding().fmi2CancelStep(c)),
            ("fmi2GetStatus", |a, c| {
                let mut s = OK;
                a.binding()
                    .fmi2GetStatus(c, fmi2StatusKind_fmi2DoStepStatus, &mut s)
            }),
            ("fmi2GetRealStatus", |a, c| {
                let mut t = f64::NAN;
                a.binding()
                    .fmi2GetRealStatus(c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t)
            }),
            ("fmi2GetIntegerStatus", |a, c| {
                let mut v = 0;
                a.binding()
                    .fmi2GetIntegerStatus(c, fmi2StatusKind_fmi2DoStepStatus, &mut v)
            }),
            ("fmi2GetBooleanStatus", |a, c| {
                let mut v = 0;
                a.binding()
                    .fmi2GetBooleanStatus(c, fmi2StatusKind_fmi2Terminated, &mut v)
            }),
            ("fmi2GetStringStatus", |a, c| {
                let mut v: fmi2String = null();
                a.binding()
                    .fmi2GetStringStatus(c, fmi2StatusKind_fmi2PendingStatus, &mut v)
            }),
        ]
    }
}

/// The serialized bytes of a state of `c`, if the FMU gives them.
///
/// # Safety
/// `c` is NULL or a live instance of `a`.
unsafe fn state_bytes(a: &Archive, c: fmi2Component) -> Option<Vec<c_char>> {
    let mut bytes = None;
    // SAFETY: per the function's contract; the buffer holds `size` bytes.
    unsafe {
        with_state(a, c, |s| {
            let mut size = 0;
            if a.binding().fmi2SerializedFMUstateSize(c, s, &mut size) != OK {
                return ERROR;
            }
            let mut buffer = vec![0 as c_char; size];
            let status = a
                .binding()
                .fmi2SerializeFMUstate(c, s, buffer.as_mut_ptr(), size);
            bytes = Some(buffer);
            status
        });
    }
    bytes
}

/// Offset of the state-machine byte in a serialized state: magic, version, GUID length and GUID, body length,
/// then the body, whose first byte is the interface and second the state (docs/guarantees.md, "FMU state").
fn state_byte_offset(a: &Archive) -> usize {
    a.state_body_offset() + 1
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

/// The state `inst` is in, read from a serialized FMU state.
fn state_of(inst: &Inst) -> u8 {
    // SAFETY: `c` is live.
    let bytes =
        unsafe { state_bytes(inst.fmu, inst.c) }.expect("an FMU state can be taken in every state");
    bytes[state_byte_offset(inst.fmu)] as u8
}

/// Puts `inst` into `state` by restoring a copy of its own FMU state with the state field changed.
fn force_state(inst: &Inst, state: S) {
    // SAFETY: `c` is live; the buffers hold the lengths passed.
    unsafe {
        let lib = inst.fmu.binding();
        let mut bytes: Vec<u8> = state_bytes(inst.fmu, inst.c)
            .unwrap()
            .iter()
            .map(|b| *b as u8)
            .collect();
        bytes[state_byte_offset(inst.fmu)] = code(state);
        let bytes = support::reseal(bytes);
        let raw: Vec<c_char> = bytes.iter().map(|b| *b as c_char).collect();
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(
            lib.fmi2DeSerializeFMUstate(inst.c, raw.as_ptr(), raw.len(), &mut s),
            OK
        );
        assert_eq!(lib.fmi2SetFMUstate(inst.c, s), OK);
        lib.fmi2FreeFMUstate(inst.c, &mut s);
    }
}

fn new_instance(a: &'static Archive, kind: Kind) -> Inst {
    let name = support::unique_name("sm");
    let fmu_type = match kind {
        Kind::Cs => fmi2Type_fmi2CoSimulation,
        Kind::Me => fmi2Type_fmi2ModelExchange,
    };
    let c = instantiate_in(a, Some(&name), fmu_type, &a.guid, None, &callbacks(), false);
    assert!(!c.is_null(), "{}", a.file);
    Inst { c, name, fmu: a }
}

/// Whether `a` is the caster wheel, the one archive whose run can be made to fail (the others' steps cannot
/// fail from legal values: their failed state is reached through a restored FMU state, as the Error state is).
fn is_caster(a: &Archive) -> bool {
    a.file == "CasterWheel.fmu"
}

/// A fresh instance of `a` driven into `state` by the calls a master makes.
fn reach(a: &'static Archive, kind: Kind, state: S) -> Inst {
    reach_with(a, kind, state, false)
}

/// [`reach`], with the caster's memory tyre (`tyre_input` = 2, Co-Simulation) where `memory`.
fn reach_with(a: &'static Archive, kind: Kind, state: S, memory: bool) -> Inst {
    let inst = new_instance(a, kind);
    if memory {
        let vr = [caster_wheel::variables::IntegerVar::tyre_input.vr()];
        assert_eq!(inst.set_integer(&vr, &[2]), OK);
    }
    if state == StepFailed && is_caster(a) && memory {
        // A wheel towed backwards: the memory tyre's run refuses it at the first step.
        assert_eq!(inst.set_real(&[RealVar::V.vr()], &[-1.0]), OK);
    } else if state == StepFailed && is_caster(a) {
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
            (_, StepFailed) if is_caster(a) => assert_eq!(inst.do_step(0.0, 5.0), DISCARD),
            (_, StepFailed) => force_state(&inst, StepFailed),
            (Kind::Me, Continuous) => {
                assert_eq!(a.binding().fmi2EnterContinuousTimeMode(inst.c), OK)
            }
            (_, Terminated) => assert_eq!(a.binding().fmi2Terminate(inst.c), OK),
            (_, Error) => force_state(&inst, Error),
            _ => {}
        }
    }
    assert_eq!(
        state_of(&inst),
        code(state),
        "{} {kind:?} {state:?} reached",
        a.file
    );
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
        call(inst.fmu, inst.c),
        OK,
        "{name} after a refusal in {} {kind:?} {state:?}",
        inst.fmu.file
    );
}

/// The interfaces an archive offers, with their states.
fn interfaces(a: &Archive) -> Vec<(Kind, [S; 6])> {
    let mut out = vec![(Kind::Cs, CS_STATES)];
    if a.model_exchange {
        out.push((Kind::Me, ME_STATES));
    }
    out
}

#[test]
fn every_export_in_every_state_of_every_archive_answers_as_the_standard_says() {
    let exports = exports();
    assert_eq!(exports.len(), 40);
    for a in archives() {
        let mut refusals = 0;
        for (kind, states) in interfaces(a) {
            for state in states {
                for (name, call) in &exports {
                    let inst = reach(a, kind, state);
                    let want = expected(kind, name, state);
                    assert_eq!(
                        call(a, inst.c),
                        want,
                        "{name} in {} {kind:?} {state:?}: {:?}",
                        a.file,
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
                        "{name} in {} {kind:?} {state:?}: {log:?}",
                        a.file
                    );
                    assert_eq!(
                        state_of(&inst),
                        code(state),
                        "{name} in {} {kind:?} {state:?} moved the state",
                        a.file
                    );
                    still_works(kind, state, &inst);
                }
            }
        }
        // 6 states × 40 exports per interface, most of them refused somewhere.
        assert!(
            refusals > 100 * interfaces(a).len(),
            "{}: {refusals}",
            a.file
        );
    }
}

#[test]
fn with_the_memory_tyre_every_export_in_every_co_simulation_state_answers_as_the_standard_says() {
    let a = archives()
        .iter()
        .find(|a| is_caster(a))
        .expect("the caster");
    for state in CS_STATES {
        for (name, call) in &exports() {
            let inst = reach_with(a, Kind::Cs, state, true);
            let want = expected(Kind::Cs, name, state);
            assert_eq!(
                call(a, inst.c),
                want,
                "{name} with the memory tyre in {state:?}: {:?}",
                inst.log()
            );
            if want == ERROR {
                assert_eq!(
                    state_of(&inst),
                    code(state),
                    "{name} in {state:?} moved the state"
                );
                still_works(Kind::Cs, state, &inst);
            }
        }
    }
}

#[test]
fn an_archive_without_model_exchange_refuses_to_instantiate_for_it() {
    for a in archives().iter().filter(|a| !a.model_exchange) {
        let name = support::unique_name("no-me");
        let c = instantiate_in(
            a,
            Some(&name),
            fmi2Type_fmi2ModelExchange,
            &a.guid,
            None,
            &callbacks(),
            false,
        );
        assert!(c.is_null(), "{} instantiated for Model Exchange", a.file);
    }
}

#[test]
fn reset_recovers_from_every_state_of_every_archive() {
    for a in archives() {
        for (kind, states) in interfaces(a) {
            for state in states {
                let inst = reach(a, kind, state);
                // SAFETY: `c` is live.
                assert_eq!(
                    unsafe { a.binding().fmi2Reset(inst.c) },
                    OK,
                    "{} {kind:?} {state:?}",
                    a.file
                );
                assert_eq!(state_of(&inst), code(Instantiated));
                assert_eq!(inst.setup(None), OK);
                assert_eq!(inst.enter_init(), OK);
                assert_eq!(inst.exit_init(), OK);
            }
        }
    }
}

#[test]
fn a_null_component_is_an_error_for_every_export_of_every_archive_and_free_instance_ignores_it() {
    for a in archives() {
        for (name, call) in exports() {
            assert_eq!(call(a, null_mut()), ERROR, "{name} of {}", a.file);
        }
        // SAFETY: NULL is what is under test.
        unsafe { a.binding().fmi2FreeInstance(null_mut()) };
    }
}

#[test]
fn null_output_pointers_are_refused_with_a_log_line() {
    let caster = &archives()[0];
    let lib = caster.binding();
    let cs = reach(caster, Kind::Cs, StepComplete);
    let me = reach(caster, Kind::Me, Event);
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
            lib.fmi2GetStatus(c, fmi2StatusKind_fmi2DoStepStatus, null_mut()),
            "NULL",
        );
        expect(
            &cs,
            lib.fmi2GetRealStatus(c, fmi2StatusKind_fmi2LastSuccessfulTime, null_mut()),
            "NULL",
        );
        expect(
            &cs,
            lib.fmi2GetBooleanStatus(c, fmi2StatusKind_fmi2Terminated, null_mut()),
            "NULL",
        );
        expect(
            &cs,
            lib.fmi2GetIntegerStatus(c, fmi2StatusKind_fmi2DoStepStatus, null_mut()),
            "NULL",
        );
        expect(
            &cs,
            lib.fmi2GetStringStatus(c, fmi2StatusKind_fmi2PendingStatus, null_mut()),
            "NULL",
        );
        expect(&cs, lib.fmi2GetFMUstate(c, null_mut()), "NULL");
        expect(&cs, lib.fmi2SetFMUstate(c, null_mut()), "NULL");
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(lib.fmi2GetFMUstate(c, &mut s), OK);
        expect(
            &cs,
            lib.fmi2SerializedFMUstateSize(c, s, null_mut()),
            "NULL",
        );
        let mut size = 0;
        assert_eq!(lib.fmi2SerializedFMUstateSize(c, s, &mut size), OK);
        expect(
            &cs,
            lib.fmi2SerializeFMUstate(c, s, null_mut(), size),
            "NULL",
        );
        expect(
            &cs,
            lib.fmi2DeSerializeFMUstate(c, null(), 16, &mut s),
            "NULL",
        );
        let bytes = [0 as c_char; 16];
        expect(
            &cs,
            lib.fmi2DeSerializeFMUstate(c, bytes.as_ptr(), 16, null_mut()),
            "NULL",
        );
        assert_eq!(lib.fmi2FreeFMUstate(c, &mut s), OK);
        assert_eq!(
            lib.fmi2FreeFMUstate(c, null_mut()),
            OK,
            "freeing nothing is a no-op"
        );
        expect(&me, lib.fmi2NewDiscreteStates(me.c, null_mut()), "NULL");
        expect(&me, lib.fmi2GetDerivatives(me.c, null_mut(), 3), "NULL");
        expect(
            &me,
            lib.fmi2GetEventIndicators(me.c, null_mut(), caster.indicators),
            "NULL",
        );
        expect(
            &me,
            lib.fmi2GetContinuousStates(me.c, null_mut(), 3),
            "NULL",
        );
        expect(
            &me,
            lib.fmi2GetNominalsOfContinuousStates(me.c, null_mut(), 3),
            "NULL",
        );
        expect(&me, lib.fmi2SetContinuousStates(me.c, null(), 3), "NULL");
        assert_eq!(lib.fmi2EnterContinuousTimeMode(me.c), OK);
        let mut enter = 0;
        expect(
            &me,
            lib.fmi2CompletedIntegratorStep(me.c, 1, &mut enter, null_mut()),
            "NULL",
        );
        expect(
            &me,
            lib.fmi2CompletedIntegratorStep(me.c, 1, null_mut(), &mut enter),
            "NULL",
        );
    }
    // Neither instance lost its state.
    assert_eq!(state_of(&cs), code(StepComplete));
    assert_eq!(cs.do_step(0.0, 0.01), OK);
    assert_eq!(state_of(&me), code(Continuous));
}

//! Property-based tests with shrinking (proptest) over the C ABI and over the FMU-state deserializer.
//!
//! CI runs proptest's default number of cases; run longer with e.g.
//! `PROPTEST_CASES=20000 cargo test --release --test properties`.

mod support;

use std::ffi::c_char;
use std::ptr::null_mut;

use caster_wheel::params::Parameters;
use caster_wheel::variables::RealVar;
use fmi_sys::fmi2::*;
use proptest::prelude::*;
use support::fmi2::raw::{lib, Inst};

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const DISCARD: fmi2Status = fmi2Status_fmi2Discard;

#[derive(Clone, Copy, Debug)]
enum Op {
    Setup,
    /// fmi2SetupExperiment with a stop time this far after the start.
    SetupWithStop(f64),
    EnterInit,
    ExitInit,
    DoStep(f64),
    /// A step whose communication point is off the FMU's time by this much.
    DoStepAt(f64),
    SetSpeed(f64),
    SetDamping(f64),
    /// Start values that run into the finite-time blow-up (psi = 1.5, Omega = 10, V = 6).
    BlowUpStart,
    GetPsi,
    Terminate,
    Reset,
    SaveAndRestore,
    SerializeRoundTrip,
    /// Take an FMU state and remember it with the outputs and the shadow state.
    Save,
    /// Restore the remembered state with this index (modulo their number).
    RestoreOlder(usize),
    /// Put the instance into the Error state through a restored state whose state field says so.
    ForceError,
}

fn op() -> impl Strategy<Value = Op> {
    let value = prop_oneof![
        Just(f64::NAN),
        Just(-1.0),
        Just(0.0),
        0.1..3.0f64,
        Just(f64::INFINITY)
    ];
    prop_oneof![
        Just(Op::Setup),
        prop_oneof![Just(0.05), 0.5..2.0f64].prop_map(Op::SetupWithStop),
        Just(Op::EnterInit),
        Just(Op::ExitInit),
        prop_oneof![
            Just(0.0),
            Just(-1e-3),
            1e-6..0.5f64,
            0.5..3.0f64,
            Just(f64::NAN)
        ]
        .prop_map(Op::DoStep),
        prop_oneof![Just(1e-12), Just(-0.1), 0.01..1.0f64].prop_map(Op::DoStepAt),
        value.clone().prop_map(Op::SetSpeed),
        value.prop_map(Op::SetDamping),
        Just(Op::BlowUpStart),
        Just(Op::GetPsi),
        Just(Op::Terminate),
        Just(Op::Reset),
        Just(Op::SaveAndRestore),
        Just(Op::SerializeRoundTrip),
        Just(Op::Save),
        any::<usize>().prop_map(Op::RestoreOlder),
        Just(Op::ForceError),
    ]
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum St {
    Instantiated,
    Init,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

/// What this file expects of the FMU, kept beside it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Shadow {
    state: St,
    /// The communication time the FMU is at.
    time: f64,
    stop: Option<f64>,
    /// The start values run into the blow-up, or V was set to roll the wheel backwards: a step may be discarded.
    blows_up: bool,
}

impl Shadow {
    fn new() -> Shadow {
        Shadow {
            state: St::Instantiated,
            time: 0.0,
            stop: None,
            blows_up: false,
        }
    }
}

/// This file's own reading of the standard: the statuses each operation may get, and the next shadow for the
/// status it got.
fn predict(sh: &Shadow, op: Op) -> (Vec<fmi2Status>, Box<dyn Fn(fmi2Status) -> Shadow>) {
    let valid = |v: f64| v.is_finite() && v >= 0.0;
    // A carrier may head any way; with V <= 0 the wheel rolls backwards and a step is discarded.
    let valid_speed = |v: f64| v.is_finite();
    let before_init = matches!(sh.state, St::Instantiated | St::Init);
    let stepping = sh.state == St::StepComplete;
    let same = *sh;
    let to = move |state: St| Shadow { state, ..same };
    let ok_then = |next: Shadow| -> (Vec<fmi2Status>, Box<dyn Fn(fmi2Status) -> Shadow>) {
        (vec![OK], Box::new(move |_| next))
    };
    let refused = (
        vec![ERROR],
        Box::new(move |_| same) as Box<dyn Fn(fmi2Status) -> Shadow>,
    );
    match op {
        Op::Setup if sh.state == St::Instantiated => ok_then(Shadow { stop: None, ..same }),
        Op::SetupWithStop(d) if sh.state == St::Instantiated => ok_then(Shadow {
            stop: Some(d),
            ..same
        }),
        Op::EnterInit if sh.state == St::Instantiated => ok_then(to(St::Init)),
        Op::ExitInit if sh.state == St::Init => ok_then(to(St::StepComplete)),
        Op::DoStep(_) | Op::DoStepAt(_) if stepping => {
            let (offset, h) = match op {
                Op::DoStepAt(offset) => (offset, 0.01),
                Op::DoStep(h) => (0.0, h),
                _ => unreachable!(),
            };
            // README: a communication point within 1e-9 (relative to max(|t|, 1 s)) of the FMU's time is
            // accepted, and so is a stop time overshot by as little.
            let window = |t: f64| 1e-9 * t.abs().max(1.0);
            let end = sh.time + offset + h;
            if !(h.is_finite() && h > 0.0)
                || offset.abs() > window(sh.time)
                || sh.stop.is_some_and(|stop| end > stop + window(stop))
            {
                return refused;
            }
            let done = Shadow { time: end, ..same };
            if sh.blows_up {
                // Where in the step the blow-up comes is the model's business: OK or Discard, and then stepFailed.
                (
                    vec![OK, DISCARD],
                    Box::new(move |s| {
                        if s == OK {
                            done
                        } else {
                            Shadow {
                                state: St::StepFailed,
                                ..done
                            }
                        }
                    }),
                )
            } else {
                ok_then(done)
            }
        }
        Op::SetSpeed(v) if valid_speed(v) && (before_init || stepping) => ok_then(Shadow {
            blows_up: sh.blows_up || v <= 0.0,
            ..same
        }),
        // Less damping than Table 1's lets the shimmy grow past 90°, where the wheel would roll backwards and a
        // step ends in Discard (with none at all it does within 4 s); the model decides where.
        Op::SetDamping(v) if valid(v) && before_init => ok_then(Shadow {
            blows_up: sh.blows_up || v < Parameters::default().d_t,
            ..same
        }),
        Op::BlowUpStart if before_init => ok_then(Shadow {
            blows_up: true,
            ..same
        }),
        Op::GetPsi if sh.state != St::Instantiated => ok_then(same),
        Op::Terminate if matches!(sh.state, St::StepComplete | St::StepFailed) => {
            ok_then(to(St::Terminated))
        }
        Op::Reset => ok_then(Shadow::new()),
        Op::SaveAndRestore | Op::SerializeRoundTrip | Op::Save | Op::ForceError => {
            ok_then(match op {
                Op::ForceError => to(St::Error),
                _ => same,
            })
        }
        // Restoring decides the shadow itself (the remembered one).
        Op::RestoreOlder(_) => ok_then(same),
        _ => refused,
    }
}

/// A remembered FMU state: the handle, the outputs then, and the shadow then.
struct Remembered {
    handle: fmi2FMUstate,
    outputs: Vec<u64>,
    shadow: Shadow,
}

const OUTPUTS: [u32; 4] = [
    RealVar::psi.vr(),
    RealVar::Omega.vr(),
    RealVar::qL.vr(),
    RealVar::F.vr(),
];

fn outputs(inst: &Inst) -> Vec<u64> {
    inst.get_real(&OUTPUTS)
        .1
        .iter()
        .map(|v| v.to_bits())
        .collect()
}

/// The bytes of the instance's current state with its state field set to Error and the checksum resealed.
///
/// # Safety
/// `c` is live.
unsafe fn error_state_bytes(c: fmi2Component) -> Vec<c_char> {
    // SAFETY: per the function's contract; buffers hold the sizes passed.
    unsafe {
        let mut s: fmi2FMUstate = null_mut();
        lib().fmi2GetFMUstate(c, &mut s);
        let mut size = 0;
        lib().fmi2SerializedFMUstateSize(c, s, &mut size);
        let mut raw = vec![0 as c_char; size];
        lib().fmi2SerializeFMUstate(c, s, raw.as_mut_ptr(), size);
        lib().fmi2FreeFMUstate(c, &mut s);
        let mut bytes: Vec<u8> = raw.iter().map(|b| *b as u8).collect();
        // The state field is the second byte of the body; Error is the ninth state.
        bytes[support::state_body_offset() + 1] = 8;
        let bytes = support::reseal(bytes);
        bytes.iter().map(|b| *b as c_char).collect()
    }
}

fn apply(inst: &Inst, sh: &Shadow, op: Op, saved: &mut Vec<Remembered>) -> fmi2Status {
    // SAFETY: `c` is live; every array is valid for the length passed with it.
    unsafe {
        match op {
            Op::Setup => inst.setup(None),
            Op::SetupWithStop(d) => inst.setup(Some(d)),
            Op::EnterInit => inst.enter_init(),
            Op::ExitInit => inst.exit_init(),
            Op::DoStep(h) => inst.do_step(sh.time, h),
            Op::DoStepAt(offset) => inst.do_step(sh.time + offset, 0.01),
            Op::SetSpeed(v) => inst.set_real(&[RealVar::V.vr()], &[v]),
            Op::SetDamping(v) => inst.set_real(&[RealVar::d_t.vr()], &[v]),
            Op::BlowUpStart => inst.set_real(
                &[RealVar::psi.vr(), RealVar::Omega.vr(), RealVar::V.vr()],
                &[1.5, 10.0, 6.0],
            ),
            Op::GetPsi => inst.get_real(&[RealVar::psi.vr()]).0,
            Op::Terminate => lib().fmi2Terminate(inst.c),
            Op::Reset => lib().fmi2Reset(inst.c),
            Op::SaveAndRestore => {
                let mut s: fmi2FMUstate = null_mut();
                let got = lib().fmi2GetFMUstate(inst.c, &mut s);
                let set = lib().fmi2SetFMUstate(inst.c, s);
                let freed = lib().fmi2FreeFMUstate(inst.c, &mut s);
                got.max(set).max(freed)
            }
            Op::SerializeRoundTrip => {
                let mut s: fmi2FMUstate = null_mut();
                let got = lib().fmi2GetFMUstate(inst.c, &mut s);
                let mut size = 0;
                let sized = lib().fmi2SerializedFMUstateSize(inst.c, s, &mut size);
                let mut bytes = vec![0 as c_char; size];
                let written = lib().fmi2SerializeFMUstate(inst.c, s, bytes.as_mut_ptr(), size);
                // Deserialize into the existing state (overwrite), then restore it.
                let read = lib().fmi2DeSerializeFMUstate(inst.c, bytes.as_ptr(), size, &mut s);
                let set = lib().fmi2SetFMUstate(inst.c, s);
                let freed = lib().fmi2FreeFMUstate(inst.c, &mut s);
                [got, sized, written, read, set, freed]
                    .into_iter()
                    .max()
                    .unwrap()
            }
            Op::Save => {
                let mut handle: fmi2FMUstate = null_mut();
                let got = lib().fmi2GetFMUstate(inst.c, &mut handle);
                saved.push(Remembered {
                    handle,
                    outputs: outputs(inst),
                    shadow: *sh,
                });
                got
            }
            Op::RestoreOlder(i) if !saved.is_empty() => {
                let r = &saved[i % saved.len()];
                lib().fmi2SetFMUstate(inst.c, r.handle)
            }
            Op::RestoreOlder(_) => OK,
            Op::ForceError => {
                let bytes = error_state_bytes(inst.c);
                let mut s: fmi2FMUstate = null_mut();
                let read =
                    lib().fmi2DeSerializeFMUstate(inst.c, bytes.as_ptr(), bytes.len(), &mut s);
                let set = lib().fmi2SetFMUstate(inst.c, s);
                lib().fmi2FreeFMUstate(inst.c, &mut s);
                read.max(set)
            }
        }
    }
}

proptest! {
    #[test]
    fn random_call_sequences_get_the_statuses_the_standard_prescribes(
        tail in prop::collection::vec(op(), 1..40),
        from_blow_up in any::<bool>(),
    ) {
        // Half the sequences start initialized into the blow-up, so that steps get discarded (stepFailed).
        let prefix: &[Op] = if from_blow_up { &[Op::BlowUpStart, Op::Setup, Op::EnterInit, Op::ExitInit] } else { &[] };
        let ops: Vec<Op> = prefix.iter().copied().chain(tail).collect();
        let inst = Inst::new(false);
        let mut sh = Shadow::new();
        let mut saved: Vec<Remembered> = Vec::new();
        for (i, &op) in ops.iter().enumerate() {
            let (allowed, next) = predict(&sh, op);
            let got = apply(&inst, &sh, op, &mut saved);
            prop_assert!(allowed.contains(&got), "call {} ({:?}) in {:?} got {}; log: {:?}", i, op, sh, got, inst.log());
            sh = next(got);
            if let Op::RestoreOlder(k) = op {
                if !saved.is_empty() {
                    let r = &saved[k % saved.len()];
                    sh = r.shadow;
                    if sh.state != St::Instantiated {
                        prop_assert_eq!(&outputs(&inst), &r.outputs, "outputs after restoring state {}", k % saved.len());
                    }
                }
            }
            if got == DISCARD {
                // After a discarded step: terminated, and the last valid time inside the step.
                let (mut terminated, mut last) = (0, f64::NAN);
                // SAFETY: `c` is live; the out-pointers are valid.
                unsafe {
                    lib().fmi2GetBooleanStatus(inst.c, fmi2StatusKind_fmi2Terminated, &mut terminated);
                    lib().fmi2GetRealStatus(inst.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut last);
                }
                prop_assert!(terminated == 1 && last < sh.time, "terminated {} at {} for a step to {}", terminated, last, sh.time);
            }
            if sh.state != St::Instantiated {
                let (s, psi) = inst.get_real(&[RealVar::psi.vr()]);
                prop_assert!(s == OK && psi[0].is_finite(), "psi = {:?} after {:?}", psi, op);
            }
            inst.log();
        }
        for mut r in saved {
            // SAFETY: `c` is live; each handle is freed once.
            unsafe { lib().fmi2FreeFMUstate(inst.c, &mut r.handle) };
        }
    }

    #[test]
    fn the_deserializer_refuses_every_damaged_state_and_never_crashes(
        cut in any::<prop::sample::Index>(),
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..6),
        truncate in any::<bool>(),
    ) {
        let inst = Inst::new(false);
        prop_assert_eq!(inst.setup(None), OK);
        prop_assert_eq!(inst.enter_init(), OK);
        prop_assert_eq!(inst.exit_init(), OK);
        prop_assert_eq!(inst.do_step(0.0, 0.3), OK);
        // SAFETY: `c` is live; the buffers are valid for the sizes passed.
        unsafe {
            let mut s: fmi2FMUstate = null_mut();
            prop_assert_eq!(lib().fmi2GetFMUstate(inst.c, &mut s), OK);
            let mut size = 0;
            lib().fmi2SerializedFMUstateSize(inst.c, s, &mut size);
            let mut good = vec![0 as c_char; size];
            lib().fmi2SerializeFMUstate(inst.c, s, good.as_mut_ptr(), size);
            lib().fmi2FreeFMUstate(inst.c, &mut s);

            let mut bad = good.clone();
            for (at, byte) in &edits {
                bad[at.index(size)] = *byte as c_char;
            }
            if truncate {
                bad.truncate(cut.index(size));
            }
            let before = inst.get_real(&[RealVar::psi.vr(), RealVar::qL.vr()]).1;
            let mut back: fmi2FMUstate = null_mut();
            let status = lib().fmi2DeSerializeFMUstate(inst.c, bad.as_ptr(), bad.len(), &mut back);
            if bad == good {
                prop_assert_eq!(status, OK);
                lib().fmi2FreeFMUstate(inst.c, &mut back);
            } else {
                prop_assert_eq!(status, ERROR, "accepted damaged bytes");
                prop_assert!(back.is_null(), "a refused state must not hand out a handle");
            }
            prop_assert_eq!(inst.get_real(&[RealVar::psi.vr(), RealVar::qL.vr()]).1, before);
        }
    }
}

proptest! {
    /// Edits inside the body with the checksum made to match again: the body parser and the consistency
    /// checks see the garbage. Whatever they let through must restore into an instance that still answers
    /// sanely: finite outputs, and a step that ends in OK, Discard or Error, never a crash or a hang.
    #[test]
    fn forged_bodies_with_a_matching_checksum_are_refused_or_restore_into_a_sane_instance(
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..4),
    ) {
        let inst = Inst::new(false);
        prop_assert_eq!(inst.setup(None), OK);
        prop_assert_eq!(inst.enter_init(), OK);
        prop_assert_eq!(inst.exit_init(), OK);
        prop_assert_eq!(inst.do_step(0.0, 0.3), OK);
        let outputs = [RealVar::psi.vr(), RealVar::Omega.vr(), RealVar::qL.vr(), RealVar::F.vr()];
        // SAFETY: `c` is live; the buffers are valid for the sizes passed.
        unsafe {
            let mut s: fmi2FMUstate = null_mut();
            prop_assert_eq!(lib().fmi2GetFMUstate(inst.c, &mut s), OK);
            let mut size = 0;
            lib().fmi2SerializedFMUstateSize(inst.c, s, &mut size);
            let mut bytes = vec![0 as c_char; size];
            lib().fmi2SerializeFMUstate(inst.c, s, bytes.as_mut_ptr(), size);
            let mut forged: Vec<u8> = bytes.iter().map(|b| *b as u8).collect();
            let body = support::state_body_offset()..size - 8;
            for (at, byte) in &edits {
                forged[body.start + at.index(body.len())] = *byte;
            }
            if std::env::var_os("FORGE_TRACE").is_some() {
                let at: Vec<(usize, u8)> = edits.iter().map(|(i, b)| (i.index(body.len()), *b)).collect();
                eprintln!("forging {at:?}");
            }
            let forged = support::reseal(forged);
            let raw: Vec<c_char> = forged.iter().map(|b| *b as c_char).collect();
            let before = inst.get_real(&outputs).1;
            // Into the existing handle: a refusal must leave it as it was.
            let status = lib().fmi2DeSerializeFMUstate(inst.c, raw.as_ptr(), raw.len(), &mut s);
            prop_assert!(status == OK || status == ERROR, "status {}", status);
            prop_assert!(!s.is_null());
            if status == ERROR {
                let log = inst.log();
                prop_assert!(log.iter().any(|m| m.contains("fmi2DeSerializeFMUstate: ")), "{:?}", log);
            }
            let set = lib().fmi2SetFMUstate(inst.c, s);
            prop_assert!(set == OK || set == ERROR);
            // Whatever was restored, the handle can still be freed (a state no instance enters, such as
            // fatal, would forbid that and leak it).
            prop_assert_eq!(lib().fmi2FreeFMUstate(inst.c, &mut s), OK);
            if status == ERROR || set == ERROR {
                // The old state is still the instance's.
                prop_assert_eq!(inst.get_real(&outputs).1, before);
            }
            let (read, values) = inst.get_real(&outputs);
            if read == OK {
                prop_assert!(values.iter().all(|v| v.is_finite()), "{:?}", values);
            }
            let mut t = f64::NAN;
            lib().fmi2GetRealStatus(inst.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t);
            if t.is_finite() {
                let stepped = inst.do_step(t, 0.05);
                prop_assert!([OK, fmi2Status_fmi2Discard, ERROR].contains(&stepped));
                let (read, values) = inst.get_real(&outputs);
                if read == OK {
                    prop_assert!(values.iter().all(|v| v.is_finite()), "{:?} after a step", values);
                }
            }
        }
    }
}

//! Property-based tests with shrinking (proptest) over the C ABI and over the FMU-state deserializer.
//!
//! CI runs proptest's default number of cases; run longer with e.g.
//! `PROPTEST_CASES=20000 cargo test --release --test properties`.

mod support;

use std::ffi::c_char;
use std::ptr::null_mut;

use caster_wheel::variables::RealVar;
use fmi_sys::fmi2::*;
use proptest::prelude::*;
use support::raw::{lib, Inst};

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

#[derive(Clone, Copy, Debug)]
enum Op {
    Setup,
    EnterInit,
    ExitInit,
    DoStep(f64),
    SetSpeed(f64),
    SetDamping(f64),
    GetPsi,
    Terminate,
    Reset,
    SaveAndRestore,
    SerializeRoundTrip,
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
        Just(Op::EnterInit),
        Just(Op::ExitInit),
        prop_oneof![Just(0.0), Just(-1e-3), 1e-6..0.5f64, Just(f64::NAN)].prop_map(Op::DoStep),
        value.clone().prop_map(Op::SetSpeed),
        value.prop_map(Op::SetDamping),
        Just(Op::GetPsi),
        Just(Op::Terminate),
        Just(Op::Reset),
        Just(Op::SaveAndRestore),
        Just(Op::SerializeRoundTrip),
    ]
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum St {
    Instantiated,
    Init,
    StepComplete,
    Terminated,
}

/// This file's own reading of the standard: the status each operation must get, and the next state.
fn predict(state: St, op: Op) -> (fmi2Status, St) {
    let valid = |v: f64| v.is_finite() && v >= 0.0;
    let before_init = matches!(state, St::Instantiated | St::Init);
    match op {
        Op::Setup if state == St::Instantiated => (OK, state),
        Op::EnterInit if state == St::Instantiated => (OK, St::Init),
        Op::ExitInit if state == St::Init => (OK, St::StepComplete),
        Op::DoStep(h) if state == St::StepComplete && h.is_finite() && h > 0.0 => (OK, state),
        Op::SetSpeed(v) if valid(v) && (before_init || state == St::StepComplete) => (OK, state),
        Op::SetDamping(v) if valid(v) && before_init => (OK, state),
        Op::GetPsi if state != St::Instantiated => (OK, state),
        Op::Terminate if state == St::StepComplete => (OK, St::Terminated),
        Op::Reset => (OK, St::Instantiated),
        Op::SaveAndRestore | Op::SerializeRoundTrip => (OK, state),
        _ => (ERROR, state),
    }
}

fn apply(inst: &Inst, time: &mut f64, op: Op) -> fmi2Status {
    // SAFETY: `c` is live; every array is valid for the length passed with it.
    unsafe {
        match op {
            Op::Setup => inst.setup(None),
            Op::EnterInit => inst.enter_init(),
            Op::ExitInit => inst.exit_init(),
            Op::DoStep(h) => {
                let s = inst.do_step(*time, h);
                if s == OK {
                    *time += h;
                }
                s
            }
            Op::SetSpeed(v) => inst.set_real(&[RealVar::V.vr()], &[v]),
            Op::SetDamping(v) => inst.set_real(&[RealVar::d_t.vr()], &[v]),
            Op::GetPsi => inst.get_real(&[RealVar::psi.vr()]).0,
            Op::Terminate => lib().fmi2Terminate(inst.c),
            Op::Reset => {
                *time = 0.0;
                lib().fmi2Reset(inst.c)
            }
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
        }
    }
}

proptest! {
    #[test]
    fn random_call_sequences_get_the_statuses_the_standard_prescribes(ops in prop::collection::vec(op(), 1..40)) {
        let inst = Inst::new(false);
        let (mut state, mut time) = (St::Instantiated, 0.0);
        for (i, &op) in ops.iter().enumerate() {
            let (want, next) = predict(state, op);
            let got = apply(&inst, &mut time, op);
            prop_assert_eq!(got, want, "call {} ({:?}) in {:?}; log: {:?}", i, op, state, inst.log());
            state = next;
            if state != St::Instantiated {
                let (s, psi) = inst.get_real(&[RealVar::psi.vr()]);
                prop_assert!(s == OK && psi[0].is_finite(), "psi = {:?} after {:?}", psi, op);
            }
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

/// FNV-1a 64 as the envelope uses it, so that edits to the body can be resealed.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Where the body starts: magic, version, GUID length and GUID, body length.
fn body_offset() -> usize {
    8 + 8 + 8 + caster_wheel::variables::GUID.len() + 8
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
            let body = body_offset()..size - 8;
            for (at, byte) in &edits {
                forged[body.start + at.index(body.len())] = *byte;
            }
            if std::env::var_os("FORGE_TRACE").is_some() {
                let at: Vec<(usize, u8)> = edits.iter().map(|(i, b)| (i.index(body.len()), *b)).collect();
                eprintln!("forging {at:?}");
            }
            let sum = fnv1a(&forged[..size - 8]);
            forged[size - 8..].copy_from_slice(&sum.to_le_bytes());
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
            lib().fmi2FreeFMUstate(inst.c, &mut s);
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

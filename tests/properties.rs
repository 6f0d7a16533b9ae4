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

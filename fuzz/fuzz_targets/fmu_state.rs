//! fmi2DeSerializeFMUstate and fmi3DeserializeFMUState of every FMU (the first byte chooses: the caster, the
//! strut, the trolley, the car; the second's high bit the caster's memory tyre) on untrusted bytes: raw, and as bodies sealed with a
//! matching length and checksum (so that the fuzzer gets past the envelope to the body's parser and the
//! consistency checks). Whatever the bytes, the call returns a legal status; a refusal leaves the instance as it
//! was; a state that is accepted restores into an instance that answers the next step with a legal status and
//! finite states.
#![no_main]

use caster_wheel_fuzz::{body, checked, for_target, sealed, Fmi2, Fmi3, Fmu, Target, OK};
use fmi_runtime::fmi2 as f2;
use fmi_runtime::fmi3 as f3;
use fmi_sys::fmi2::*;
use libfuzzer_sys::fuzz_target;

/// The bytes to deserialize, from the fuzzer's `data` and a valid state `template`, by `how`.
fn forge(how: u8, template: &[u8], data: &[u8]) -> Vec<u8> {
    match how % 4 {
        0 => data.to_vec(),
        // Bit flips and byte changes within a valid body.
        1 => {
            let mut b = body(template).to_vec();
            for (i, x) in data.iter().enumerate() {
                let n = b.len();
                if n > 0 {
                    b[i % n] ^= x;
                }
            }
            sealed(template, &b)
        }
        2 => sealed(template, data),
        // A valid body cut or extended.
        _ => {
            let mut b = body(template).to_vec();
            let keep = usize::from(data.first().copied().unwrap_or(0)) * b.len() / 255;
            b.truncate(keep);
            b.extend_from_slice(data.get(1..).unwrap_or_default());
            sealed(template, &b)
        }
    }
}

/// Restores `bytes` into `target` (checked: a legal status, a refusal changes nothing); then, if the state was
/// accepted, one step (`step`, checked the same way) and a read of the watched values, which must be finite.
fn restore_and_step<F: Fmu>(
    target: &F,
    bytes: &[u8],
    step: impl FnOnce() -> u32,
    read: impl FnOnce(&mut [f64]) -> u32,
    watched: usize,
) {
    if checked(target, "restore", || target.restore(bytes)) != OK {
        return;
    }
    checked(target, "the first step after a restore", step);
    let mut x = vec![0.0; watched];
    if read(&mut x) == OK {
        assert!(x.iter().all(|v| v.is_finite()), "{x:?}");
    }
}

fn fmi2<M: Target>(mode: u8, data: &[u8]) {
    let me = mode & 2 != 0 && M::MODEL_EXCHANGE;
    let steps = [0, 3, 50, 120][usize::from(mode >> 5 & 3)];
    // The high bit: the caster's memory tyre (in Co-Simulation).
    let variant = mode >> 7;
    let template = Fmi2::<M>::started(me, steps, variant)
        .serialize()
        .expect("a started instance saves");
    let bytes = forge(mode >> 3, &template, data);
    let target = Fmi2::<M>::started(me, 7, variant);
    let c = target.c;
    // SAFETY: a live instance; the outputs hold what the calls write.
    let step = || unsafe {
        let mut t = f64::NAN;
        f2::fmi2GetRealStatus::<M>(c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t);
        if me {
            let n = M::DESCRIPTION.states;
            f2::fmi2GetDerivatives::<M>(c, vec![0.0; n].as_mut_ptr(), n)
        } else {
            f2::fmi2DoStep::<M>(c, t, 0.01, 1)
        }
    };
    // SAFETY: as above.
    let watched = M::WATCHED;
    let read = |x: &mut [f64]| unsafe {
        f2::fmi2GetReal::<M>(c, watched.as_ptr(), watched.len(), x.as_mut_ptr())
    };
    restore_and_step(&target, &bytes, step, read, watched.len());
}

fn fmi3<M: Target>(mode: u8, data: &[u8]) {
    let me = mode & 2 != 0 && M::MODEL_EXCHANGE;
    let event_mode = mode & 4 != 0 && M::event_mode();
    let steps = [0, 3, 50, 120][usize::from(mode >> 5 & 3)];
    let variant = mode >> 7;
    let template = Fmi3::<M>::started(me, event_mode, steps, variant)
        .serialize()
        .expect("a started instance saves");
    let bytes = forge(mode >> 3, &template, data);
    // The target's own Event Mode from the data: a state of one with Event Mode must be refused by one without.
    let target_event_mode = data.last().is_some_and(|b| b & 1 != 0) && M::event_mode();
    let target = Fmi3::<M>::started(me, target_event_mode, 7, variant);
    let i = target.instance;
    // SAFETY: a live instance; the outputs hold what the calls write.
    let step = || unsafe {
        let mut t = f64::NAN;
        f3::fmi3GetFloat64::<M>(i, &M::DESCRIPTION.time_vr(), 1, &mut t, 1);
        if me {
            let n = M::DESCRIPTION.states;
            f3::fmi3GetContinuousStateDerivatives::<M>(i, vec![0.0; n].as_mut_ptr(), n)
        } else {
            target.step(t, 0.01).0
        }
    };
    // SAFETY: as above.
    let watched = M::WATCHED;
    let read = |x: &mut [f64]| unsafe {
        f3::fmi3GetFloat64::<M>(i, watched.as_ptr(), watched.len(), x.as_mut_ptr(), x.len())
    };
    restore_and_step(&target, &bytes, step, read, watched.len());
}

fuzz_target!(|data: &[u8]| {
    let [which, mode, rest @ ..] = data else {
        return;
    };
    for_target!(*which, M => {
        if mode & 1 == 0 {
            fmi2::<M>(*mode, rest);
        } else {
            fmi3::<M>(*mode, rest);
        }
    });
});

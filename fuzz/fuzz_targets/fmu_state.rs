//! fmi2DeSerializeFMUstate and fmi3DeserializeFMUState on untrusted bytes: raw, and as bodies sealed with a
//! matching length and checksum (so that the fuzzer gets past the envelope to the body's parser and the
//! consistency checks). Whatever the bytes, the call returns a legal status; a refusal leaves the instance as it
//! was; a state that is accepted restores into an instance that answers the next step with a legal status and
//! finite states.
#![no_main]

use caster_wheel::fmu as abi;
use caster_wheel::fmu::fmi3_exports as abi3;
use caster_wheel::variables::{RealVar, TIME_VR};
use caster_wheel_fuzz::{body, checked, sealed, Fmi2, Fmi3, Fmu, OK};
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

const STATES: [u32; 3] = [RealVar::psi.vr(), RealVar::Omega.vr(), RealVar::qL.vr()];

/// Restores `bytes` into `target` (checked: a legal status, a refusal changes nothing); then, if the state was
/// accepted, one step (`step`, checked the same way) and a read of the states, which must be finite.
fn restore_and_step<F: Fmu>(
    target: &F,
    bytes: &[u8],
    step: impl FnOnce() -> u32,
    read: impl FnOnce(&mut [f64; 3]) -> u32,
) {
    if checked(target, "restore", || target.restore(bytes)) != OK {
        return;
    }
    checked(target, "the first step after a restore", step);
    let mut x = [0.0; 3];
    if read(&mut x) == OK {
        assert!(x.iter().all(|v| v.is_finite()), "{x:?}");
    }
}

fn fmi2(mode: u8, data: &[u8]) {
    let me = mode & 2 != 0;
    let steps = [0, 3, 50, 120][usize::from(mode >> 5 & 3)];
    let template = Fmi2::started(me, steps)
        .serialize()
        .expect("a started instance saves");
    let bytes = forge(mode >> 3, &template, data);
    let target = Fmi2::started(me, 7);
    let c = target.c;
    // SAFETY: a live instance; the outputs hold what the calls write.
    let step = || unsafe {
        let mut t = f64::NAN;
        abi::fmi2GetRealStatus(c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t);
        if me {
            abi::fmi2GetDerivatives(c, [0.0; 3].as_mut_ptr(), 3)
        } else {
            abi::fmi2DoStep(c, t, 0.01, 1)
        }
    };
    // SAFETY: as above.
    let read =
        |x: &mut [f64; 3]| unsafe { abi::fmi2GetReal(c, STATES.as_ptr(), 3, x.as_mut_ptr()) };
    restore_and_step(&target, &bytes, step, read);
}

fn fmi3(mode: u8, data: &[u8]) {
    let me = mode & 2 != 0;
    let event_mode = mode & 4 != 0;
    let steps = [0, 3, 50, 120][usize::from(mode >> 5 & 3)];
    let template = Fmi3::started(me, event_mode, steps)
        .serialize()
        .expect("a started instance saves");
    let bytes = forge(mode >> 3, &template, data);
    // The target's own Event Mode from the data: a state of one with Event Mode must be refused by one without.
    let target_event_mode = data.last().is_some_and(|b| b & 1 != 0);
    let target = Fmi3::started(me, target_event_mode, 7);
    let i = target.instance;
    // SAFETY: a live instance; the outputs hold what the calls write.
    let step = || unsafe {
        let mut t = f64::NAN;
        abi3::fmi3GetFloat64(i, &TIME_VR, 1, &mut t, 1);
        if me {
            abi3::fmi3GetContinuousStateDerivatives(i, [0.0; 3].as_mut_ptr(), 3)
        } else {
            target.step(t, 0.01).0
        }
    };
    // SAFETY: as above.
    let read = |x: &mut [f64; 3]| unsafe {
        abi3::fmi3GetFloat64(i, STATES.as_ptr(), 3, x.as_mut_ptr(), 3)
    };
    restore_and_step(&target, &bytes, step, read);
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    if mode & 1 == 0 {
        fmi2(mode, rest);
    } else {
        fmi3(mode, rest);
    }
});

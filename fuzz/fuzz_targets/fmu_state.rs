//! fmi2DeSerializeFMUstate and fmi3DeserializeFMUState on untrusted bytes: raw, and as bodies sealed with a
//! matching length and checksum (so that the fuzzer gets past the envelope to the body's parser and the
//! consistency checks). Whatever the bytes, the call returns a legal status; a refusal leaves the instance as it
//! was; a state that is accepted restores into an instance that answers the next step with a legal status and
//! finite states.
#![no_main]

use caster_wheel::variables::{RealVar, LAST_VALUE_REFERENCE};
use caster_wheel_fuzz::{body, legal2, legal3, sealed, Fmi2, Fmi3};
use fmi_sys::fmi2::*;
use fmi_sys::fmi3::*;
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

fn fmi2(mode: u8, data: &[u8]) {
    let me = mode & 2 != 0;
    let steps = [0, 3, 50, 120][usize::from(mode >> 5 & 3)];
    let template = Fmi2::started(me, steps)
        .serialize()
        .expect("a started instance saves");
    let bytes = forge(mode >> 3, &template, data);
    let target = Fmi2::started(me, 7);
    let before = target.serialize();
    let status = target.restore(&bytes);
    assert!(legal2(status), "status {status}");
    if status != fmi2Status_fmi2OK {
        assert_eq!(
            target.serialize(),
            before,
            "a refused state changed the instance"
        );
        return;
    }
    // SAFETY: a live instance; the outputs hold what the calls write.
    unsafe {
        let mut t = f64::NAN;
        let at = caster_wheel::fmu::fmi2GetRealStatus(
            target.c,
            fmi2StatusKind_fmi2LastSuccessfulTime,
            &mut t,
        );
        let before = target.serialize();
        let step = if me {
            let mut dx = [0.0; 3];
            caster_wheel::fmu::fmi2GetDerivatives(target.c, dx.as_mut_ptr(), 3)
        } else {
            caster_wheel::fmu::fmi2DoStep(target.c, t, 0.01, 1)
        };
        assert!(legal2(at) && legal2(step), "{at} {step}");
        if step == fmi2Status_fmi2Error {
            assert_eq!(
                target.serialize(),
                before,
                "a refused step changed the instance"
            );
        }
        let mut x = [0.0; 3];
        if caster_wheel::fmu::fmi2GetReal(target.c, STATES.as_ptr(), 3, x.as_mut_ptr())
            == fmi2Status_fmi2OK
        {
            assert!(x.iter().all(|v| v.is_finite()), "{x:?}");
        }
    }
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
    let before = target.serialize();
    let status = target.restore(&bytes);
    assert!(legal3(status), "status {status}");
    if status != fmi3Status_fmi3OK {
        assert_eq!(
            target.serialize(),
            before,
            "a refused state changed the instance"
        );
        return;
    }
    // SAFETY: a live instance; the outputs hold what the calls write.
    unsafe {
        let time = LAST_VALUE_REFERENCE + 1;
        let mut t = f64::NAN;
        let read =
            caster_wheel::fmu::fmi3_exports::fmi3GetFloat64(target.instance, &time, 1, &mut t, 1);
        let before = target.serialize();
        let step = if me {
            let mut dx = [0.0; 3];
            caster_wheel::fmu::fmi3_exports::fmi3GetContinuousStateDerivatives(
                target.instance,
                dx.as_mut_ptr(),
                3,
            )
        } else {
            let (mut need, mut terminate, mut early, mut last) = (false, false, false, 0.0);
            caster_wheel::fmu::fmi3_exports::fmi3DoStep(
                target.instance,
                t,
                0.01,
                true,
                &mut need,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        assert!(legal3(read) && legal3(step), "{read} {step}");
        if step == fmi3Status_fmi3Error {
            assert_eq!(
                target.serialize(),
                before,
                "a refused step changed the instance"
            );
        }
        let mut x = [0.0; 3];
        if caster_wheel::fmu::fmi3_exports::fmi3GetFloat64(
            target.instance,
            STATES.as_ptr(),
            3,
            x.as_mut_ptr(),
            3,
        ) == fmi3Status_fmi3OK
        {
            assert!(x.iter().all(|v| v.is_finite()), "{x:?}");
        }
    }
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

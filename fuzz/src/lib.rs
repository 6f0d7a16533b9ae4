//! What the fuzz targets share: instances of the caster wheel through its exported FMI 2.0 and FMI 3.0
//! functions (called in process, so that libFuzzer sees their coverage), their serialized FMU states, and the
//! statuses a function may legally return.

use std::ffi::CString;
use std::ptr::{null, null_mut};

use caster_wheel::fmu as abi;
use caster_wheel::fmu::fmi3_exports as abi3;
use caster_wheel::variables::GUID;
use fmi_sys::fmi2::*;
use fmi_sys::fmi3::*;

/// fmi2Status and fmi3Status share their codes for these.
pub const OK: u32 = 0;
pub const ERROR: u32 = 3;

/// The statuses a function of this FMU may return, in either standard: OK, Warning, Discard, Error; never
/// Pending (no step runs asynchronously) and never Fatal (nothing corrupts an instance for good).
pub fn legal(status: u32) -> bool {
    status <= ERROR
}

/// What the targets ask of an instance of either standard.
pub trait Fmu {
    /// The serialized FMU state, or None where the FMU refuses to take one.
    fn serialize(&self) -> Option<Vec<u8>>;
    /// Deserializes `bytes` and, where that succeeds, sets the state: the status of the first call that did not
    /// return OK, or OK.
    fn restore(&self, bytes: &[u8]) -> u32;
}

/// `call` on `fmu`, checked: its status is legal, and a refusal (Error) leaves the instance as its serialized
/// state was.
pub fn checked<F: Fmu>(fmu: &F, what: impl std::fmt::Debug, call: impl FnOnce() -> u32) -> u32 {
    let before = fmu.serialize();
    let status = call();
    assert!(legal(status), "{what:?}: status {status}");
    if status == ERROR {
        assert_eq!(
            fmu.serialize(),
            before,
            "{what:?} was refused but changed the instance"
        );
    }
    status
}

/// An FMI 2.0 instance, freed on drop.
pub struct Fmi2 {
    pub c: fmi2Component,
    /// The callbacks must outlive the instance in importers that do not copy them (this FMU does).
    _callbacks: Box<fmi2CallbackFunctions>,
}

impl Fmi2 {
    /// A Co-Simulation or Model Exchange instance with the logger on (every message is formatted, which is
    /// code under test too) and every category enabled.
    pub fn new(model_exchange: bool) -> Fmi2 {
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        });
        let (name, guid) = (CString::new("fuzz").unwrap(), CString::new(GUID).unwrap());
        let kind = if model_exchange {
            fmi2Type_fmi2ModelExchange
        } else {
            fmi2Type_fmi2CoSimulation
        };
        // SAFETY: the strings and the callbacks are valid for the call; the FMU copies what it keeps.
        let c = unsafe {
            abi::fmi2Instantiate(
                name.as_ptr(),
                kind,
                guid.as_ptr(),
                null(),
                &*callbacks,
                0,
                1,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate");
        Fmi2 {
            c,
            _callbacks: callbacks,
        }
    }

    /// Set up, initialized, and (Co-Simulation) stepped for `steps` steps of 10 ms from ψ = 0.1.
    pub fn started(model_exchange: bool, steps: usize) -> Fmi2 {
        let fmu = Fmi2::new(model_exchange);
        let psi = caster_wheel::variables::RealVar::psi.vr();
        // SAFETY: a live instance; the arrays hold one element.
        unsafe {
            assert_eq!(abi::fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!(abi::fmi2EnterInitializationMode(fmu.c), 0);
            assert_eq!(abi::fmi2SetReal(fmu.c, &psi, 1, &0.1), 0);
            assert_eq!(abi::fmi2ExitInitializationMode(fmu.c), 0);
            for k in 0..steps {
                if !model_exchange {
                    assert_eq!(abi::fmi2DoStep(fmu.c, k as f64 * 0.01, 0.01, 1), 0);
                }
            }
        }
        fmu
    }
}

impl Fmu for Fmi2 {
    fn serialize(&self) -> Option<Vec<u8>> {
        let mut state: fmi2FMUstate = null_mut();
        // SAFETY: a live instance; the slots and the buffer are valid; the state is freed again.
        unsafe {
            if abi::fmi2GetFMUstate(self.c, &mut state) != 0 {
                return None;
            }
            let mut size = 0;
            assert_eq!(abi::fmi2SerializedFMUstateSize(self.c, state, &mut size), 0);
            let mut bytes = vec![0u8; size];
            assert_eq!(
                abi::fmi2SerializeFMUstate(self.c, state, bytes.as_mut_ptr().cast(), size),
                0
            );
            assert_eq!(abi::fmi2FreeFMUstate(self.c, &mut state), 0);
            Some(bytes)
        }
    }

    fn restore(&self, bytes: &[u8]) -> u32 {
        let mut state: fmi2FMUstate = null_mut();
        // SAFETY: a live instance; the bytes and the slot are valid; the state is freed again.
        unsafe {
            let status = abi::fmi2DeSerializeFMUstate(
                self.c,
                bytes.as_ptr().cast(),
                bytes.len(),
                &mut state,
            );
            if status != 0 {
                assert!(state.is_null(), "a refused state leaves the slot empty");
                return status;
            }
            let status = abi::fmi2SetFMUstate(self.c, state);
            assert_eq!(abi::fmi2FreeFMUstate(self.c, &mut state), 0);
            status
        }
    }
}

impl Drop for Fmi2 {
    fn drop(&mut self) {
        // SAFETY: the instance came from fmi2Instantiate and is freed once.
        unsafe { abi::fmi2FreeInstance(self.c) }
    }
}

unsafe extern "C" fn log3(
    _env: fmi3InstanceEnvironment,
    _status: fmi3Status,
    _category: fmi3String,
    _message: fmi3String,
) {
}

unsafe extern "C" fn update3(
    _env: fmi3InstanceEnvironment,
    _time: fmi3Float64,
    _set: fmi3Boolean,
    _get: fmi3Boolean,
    _finished: fmi3Boolean,
    can_return_early: fmi3Boolean,
    requested: *mut fmi3Boolean,
    at: *mut fmi3Float64,
) {
    // SAFETY: the FMU passes valid outputs.
    unsafe {
        *requested = can_return_early;
        *at = 0.0;
    }
}

/// An FMI 3.0 instance, freed on drop.
pub struct Fmi3 {
    pub instance: fmi3Instance,
}

impl Fmi3 {
    /// Model Exchange, or Co-Simulation with the two options.
    pub fn new(model_exchange: bool, event_mode: bool, early_return: bool) -> Fmi3 {
        let (name, token) = (CString::new("fuzz").unwrap(), CString::new(GUID).unwrap());
        // SAFETY: the strings are valid for the call; the callbacks are functions.
        let instance = unsafe {
            if model_exchange {
                abi3::fmi3InstantiateModelExchange(
                    name.as_ptr(),
                    token.as_ptr(),
                    null(),
                    false,
                    true,
                    null_mut(),
                    Some(log3),
                )
            } else {
                abi3::fmi3InstantiateCoSimulation(
                    name.as_ptr(),
                    token.as_ptr(),
                    null(),
                    false,
                    true,
                    event_mode,
                    early_return,
                    null(),
                    0,
                    null_mut(),
                    Some(log3),
                    Some(update3),
                )
            }
        };
        assert!(!instance.is_null(), "fmi3Instantiate");
        Fmi3 { instance }
    }

    /// Initialized (and, with Event Mode, in Step Mode) and stepped for `steps` steps of 10 ms from ψ = 0.1.
    pub fn started(model_exchange: bool, event_mode: bool, steps: usize) -> Fmi3 {
        let fmu = Fmi3::new(model_exchange, event_mode, event_mode);
        let psi = caster_wheel::variables::RealVar::psi.vr();
        let ok = fmi3Status_fmi3OK;
        // SAFETY: a live instance; the arrays hold one element; the outputs are valid.
        unsafe {
            assert_eq!(
                abi3::fmi3EnterInitializationMode(fmu.instance, false, 0.0, 0.0, false, 0.0),
                ok
            );
            assert_eq!(abi3::fmi3SetFloat64(fmu.instance, &psi, 1, &0.1, 1), ok);
            assert_eq!(abi3::fmi3ExitInitializationMode(fmu.instance), ok);
            if model_exchange {
                return fmu;
            }
            if event_mode {
                assert_eq!(abi3::fmi3EnterStepMode(fmu.instance), ok);
            }
            let mut t = 0.0;
            for _ in 0..steps {
                let (status, need, last) = fmu.step(t, 0.01);
                assert_eq!(status, ok);
                t = last;
                if need {
                    assert_eq!(abi3::fmi3EnterEventMode(fmu.instance), ok);
                    let mut flags = [false; 5];
                    let mut next = 0.0;
                    let [a, b, c, d, e] = &mut flags;
                    assert_eq!(
                        abi3::fmi3UpdateDiscreteStates(fmu.instance, a, b, c, d, e, &mut next),
                        ok
                    );
                    assert_eq!(abi3::fmi3EnterStepMode(fmu.instance), ok);
                }
            }
        }
        fmu
    }

    /// One fmi3DoStep of `h` from `t`: its status, whether an event needs handling, and where the step ended.
    pub fn step(&self, t: f64, h: f64) -> (u32, bool, f64) {
        let (mut need, mut terminate, mut early, mut last) = (false, false, false, t);
        // SAFETY: a live instance; the four outputs are valid locals.
        let status = unsafe {
            abi3::fmi3DoStep(
                self.instance,
                t,
                h,
                true,
                &mut need,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        (status, need, last)
    }
}

impl Fmu for Fmi3 {
    fn serialize(&self) -> Option<Vec<u8>> {
        let mut state: fmi3FMUState = null_mut();
        let ok = fmi3Status_fmi3OK;
        // SAFETY: a live instance; the slots and the buffer are valid; the state is freed again.
        unsafe {
            if abi3::fmi3GetFMUState(self.instance, &mut state) != ok {
                return None;
            }
            let mut size = 0;
            assert_eq!(
                abi3::fmi3SerializedFMUStateSize(self.instance, state, &mut size),
                ok
            );
            let mut bytes = vec![0u8; size];
            assert_eq!(
                abi3::fmi3SerializeFMUState(self.instance, state, bytes.as_mut_ptr(), size),
                ok
            );
            assert_eq!(abi3::fmi3FreeFMUState(self.instance, &mut state), ok);
            Some(bytes)
        }
    }

    fn restore(&self, bytes: &[u8]) -> u32 {
        let mut state: fmi3FMUState = null_mut();
        let ok = fmi3Status_fmi3OK;
        // SAFETY: a live instance; the bytes and the slot are valid; the state is freed again.
        unsafe {
            let status = abi3::fmi3DeserializeFMUState(
                self.instance,
                bytes.as_ptr(),
                bytes.len(),
                &mut state,
            );
            if status != ok {
                assert!(state.is_null(), "a refused state leaves the slot empty");
                return status;
            }
            let status = abi3::fmi3SetFMUState(self.instance, state);
            assert_eq!(abi3::fmi3FreeFMUState(self.instance, &mut state), ok);
            status
        }
    }
}

impl Drop for Fmi3 {
    fn drop(&mut self) {
        // SAFETY: the instance came from an fmi3Instantiate* call and is freed once.
        unsafe { abi3::fmi3FreeInstance(self.instance) }
    }
}

/// FNV-1a 64, the envelope's checksum (written again here, so that the fuzzer's forged bodies are sealed
/// without the runtime's own code).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Where the body of a serialized state starts: magic, version, GUID length and GUID, body length.
pub fn body_offset() -> usize {
    8 + 8 + 8 + GUID.len() + 8
}

/// `template` (a valid serialized state) with its body replaced by `body`, its length and checksum made to
/// match: bytes that pass the envelope and reach the body's parser and the consistency checks.
pub fn sealed(template: &[u8], body: &[u8]) -> Vec<u8> {
    let at = body_offset();
    let mut bytes = template[..at - 8].to_vec();
    bytes.extend_from_slice(&(body.len() as u64).to_le_bytes());
    bytes.extend_from_slice(body);
    let sum = fnv1a(&bytes);
    bytes.extend_from_slice(&sum.to_le_bytes());
    bytes
}

/// The body of a valid serialized state.
pub fn body(template: &[u8]) -> &[u8] {
    &template[body_offset()..template.len() - 8]
}

//! What the fuzz targets share: instances of every FMU of the workspace (the caster wheel, the strut, the
//! trolley, the car) through the runtime's FMI 2.0 and FMI 3.0 functions for its model (called in process, so that
//! libFuzzer sees their coverage; the FMU crates are built without their exports, which could not all link into
//! one binary), their serialized FMU states, and the statuses a function may legally return.

use std::ffi::CString;
use std::marker::PhantomData;
use std::ptr::{null, null_mut};

use car::CarFmu;
use caster_wheel::fmu::CasterWheel;
use fmi_runtime::fmi2 as f2;
use fmi_runtime::fmi3 as f3;
use fmi_sys::fmi2::*;
use fmi_sys::fmi3::*;
use strut::Strut;
use trolley::Trolley;

/// An FMU under fuzzing: its model, and what starts it off its rest and must stay finite.
pub trait Target: fmi_runtime::Fmu + 'static {
    /// A variable set in Initialization Mode, and its value: the run leaves the rest state.
    const START: (u32, f64);
    /// Reals that stay finite in any state an instance accepts.
    const WATCHED: &'static [u32];
    /// Whether it offers Model Exchange, and Co-Simulation's Event Mode.
    const MODEL_EXCHANGE: bool = Self::DESCRIPTION.model_exchange;
    fn event_mode() -> bool {
        Self::DESCRIPTION.fmi3.is_some_and(|f| f.event_mode)
    }
    /// Integers set in Initialization Mode for the `variant` (a byte of the fuzzer's): the caster's memory
    /// tyre, say. Co-Simulation only where the variant is one that Model Exchange refuses.
    fn integers(_variant: u8, _model_exchange: bool) -> &'static [(u32, i32)] {
        &[]
    }
}

impl Target for CasterWheel {
    const START: (u32, f64) = (caster_wheel::variables::RealVar::psi.vr(), 0.1);
    const WATCHED: &'static [u32] = {
        use caster_wheel::variables::RealVar;
        &[RealVar::psi.vr(), RealVar::Omega.vr(), RealVar::qL.vr()]
    };
    /// Odd variants in Co-Simulation run the memory tyre (`tyre_input` = 2) on a coarse patch.
    fn integers(variant: u8, model_exchange: bool) -> &'static [(u32, i32)] {
        use caster_wheel::variables::IntegerVar;
        const MEMORY: [(u32, i32); 2] = [
            (IntegerVar::tyre_input.vr(), 2),
            (IntegerVar::patch_cells.vr(), 8),
        ];
        if variant & 1 == 1 && !model_exchange {
            &MEMORY
        } else {
            &[]
        }
    }
}

impl Target for Strut {
    const START: (u32, f64) = (strut::variables::RealVar::y.vr(), 0.01);
    const WATCHED: &'static [u32] = {
        use strut::variables::RealVar;
        &[RealVar::y.vr(), RealVar::V_y.vr(), RealVar::a_y.vr()]
    };
}

impl Target for Trolley {
    const START: (u32, f64) = (trolley::variables::RealVar::theta.vr(), 0.05);
    const WATCHED: &'static [u32] = {
        use trolley::variables::RealVar;
        &[
            RealVar::theta.vr(),
            RealVar::theta_dot.vr(),
            RealVar::a_y_1.vr(),
        ]
    };
}

impl Target for CarFmu {
    const START: (u32, f64) = (car::variables::RealVar::r.vr(), 0.1);
    const WATCHED: &'static [u32] = {
        use car::variables::RealVar;
        &[RealVar::r.vr(), RealVar::q_f.vr(), RealVar::a_y.vr()]
    };
}

/// Runs `$body` with `$m` the model chosen by the byte `$which`: the caster, the strut, the trolley, the car.
#[macro_export]
macro_rules! for_target {
    ($which:expr, $m:ident => $body:expr) => {
        match $which % 4 {
            0 => {
                type $m = caster_wheel::fmu::CasterWheel;
                $body
            }
            1 => {
                type $m = strut::Strut;
                $body
            }
            2 => {
                type $m = trolley::Trolley;
                $body
            }
            _ => {
                type $m = car::CarFmu;
                $body
            }
        }
    };
}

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

/// An FMI 2.0 instance of `M`, freed on drop.
pub struct Fmi2<M: Target> {
    pub c: fmi2Component,
    /// The callbacks must outlive the instance in importers that do not copy them (this FMU does).
    _callbacks: Box<fmi2CallbackFunctions>,
    model: PhantomData<M>,
}

impl<M: Target> Fmi2<M> {
    /// A Co-Simulation or Model Exchange instance with the logger on (every message is formatted, which is
    /// code under test too) and every category enabled.
    pub fn new(model_exchange: bool) -> Fmi2<M> {
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        });
        let (name, guid) = (
            CString::new("fuzz").unwrap(),
            CString::new(M::DESCRIPTION.guid).unwrap(),
        );
        let kind = if model_exchange {
            fmi2Type_fmi2ModelExchange
        } else {
            fmi2Type_fmi2CoSimulation
        };
        // SAFETY: the strings and the callbacks are valid for the call; the FMU copies what it keeps.
        let c = unsafe {
            f2::fmi2Instantiate::<M>(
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
            model: PhantomData,
        }
    }

    /// Set up, initialized from [`Target::START`], and (Co-Simulation) stepped for `steps` steps of 10 ms.
    pub fn started(model_exchange: bool, steps: usize, variant: u8) -> Fmi2<M> {
        let fmu = Fmi2::<M>::new(model_exchange);
        let (start, value) = M::START;
        // SAFETY: a live instance; the arrays hold one element.
        unsafe {
            assert_eq!(f2::fmi2SetupExperiment::<M>(fmu.c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!(f2::fmi2EnterInitializationMode::<M>(fmu.c), 0);
            assert_eq!(f2::fmi2SetReal::<M>(fmu.c, &start, 1, &value), 0);
            for (vr, value) in M::integers(variant, model_exchange) {
                assert_eq!(f2::fmi2SetInteger::<M>(fmu.c, vr, 1, value), 0);
            }
            assert_eq!(f2::fmi2ExitInitializationMode::<M>(fmu.c), 0);
            for k in 0..steps {
                if !model_exchange {
                    assert_eq!(f2::fmi2DoStep::<M>(fmu.c, k as f64 * 0.01, 0.01, 1), 0);
                }
            }
        }
        fmu
    }
}

impl<M: Target> Fmu for Fmi2<M> {
    fn serialize(&self) -> Option<Vec<u8>> {
        let mut state: fmi2FMUstate = null_mut();
        // SAFETY: a live instance; the slots and the buffer are valid; the state is freed again.
        unsafe {
            if f2::fmi2GetFMUstate::<M>(self.c, &mut state) != 0 {
                return None;
            }
            let mut size = 0;
            assert_eq!(
                f2::fmi2SerializedFMUstateSize::<M>(self.c, state, &mut size),
                0
            );
            let mut bytes = vec![0u8; size];
            assert_eq!(
                f2::fmi2SerializeFMUstate::<M>(self.c, state, bytes.as_mut_ptr().cast(), size),
                0
            );
            assert_eq!(f2::fmi2FreeFMUstate::<M>(self.c, &mut state), 0);
            Some(bytes)
        }
    }

    fn restore(&self, bytes: &[u8]) -> u32 {
        let mut state: fmi2FMUstate = null_mut();
        // SAFETY: a live instance; the bytes and the slot are valid; the state is freed again.
        unsafe {
            let status = f2::fmi2DeSerializeFMUstate::<M>(
                self.c,
                bytes.as_ptr().cast(),
                bytes.len(),
                &mut state,
            );
            if status != 0 {
                assert!(state.is_null(), "a refused state leaves the slot empty");
                return status;
            }
            let status = f2::fmi2SetFMUstate::<M>(self.c, state);
            assert_eq!(f2::fmi2FreeFMUstate::<M>(self.c, &mut state), 0);
            status
        }
    }
}

impl<M: Target> Drop for Fmi2<M> {
    fn drop(&mut self) {
        // SAFETY: the instance came from fmi2Instantiate and is freed once.
        unsafe { f2::fmi2FreeInstance::<M>(self.c) }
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

/// An FMI 3.0 instance of `M`, freed on drop.
pub struct Fmi3<M: Target> {
    pub instance: fmi3Instance,
    model: PhantomData<M>,
}

impl<M: Target> Fmi3<M> {
    /// Model Exchange, or Co-Simulation with the two options.
    pub fn new(model_exchange: bool, event_mode: bool, early_return: bool) -> Fmi3<M> {
        let (name, token) = (
            CString::new("fuzz").unwrap(),
            CString::new(M::DESCRIPTION.guid).unwrap(),
        );
        // SAFETY: the strings are valid for the call; the callbacks are functions.
        let instance = unsafe {
            if model_exchange {
                f3::fmi3InstantiateModelExchange::<M>(
                    name.as_ptr(),
                    token.as_ptr(),
                    null(),
                    false,
                    true,
                    null_mut(),
                    Some(log3),
                )
            } else {
                f3::fmi3InstantiateCoSimulation::<M>(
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
        Fmi3 {
            instance,
            model: PhantomData,
        }
    }

    /// Initialized from [`Target::START`] (and, with Event Mode, in Step Mode) and stepped for `steps` steps of
    /// 10 ms.
    pub fn started(model_exchange: bool, event_mode: bool, steps: usize, variant: u8) -> Fmi3<M> {
        let fmu = Fmi3::<M>::new(model_exchange, event_mode, event_mode);
        let (start, value) = M::START;
        let ok = fmi3Status_fmi3OK;
        // SAFETY: a live instance; the arrays hold one element; the outputs are valid.
        unsafe {
            assert_eq!(
                f3::fmi3EnterInitializationMode::<M>(fmu.instance, false, 0.0, 0.0, false, 0.0),
                ok
            );
            assert_eq!(
                f3::fmi3SetFloat64::<M>(fmu.instance, &start, 1, &value, 1),
                ok
            );
            for (vr, value) in M::integers(variant, model_exchange) {
                assert_eq!(f3::fmi3SetInt32::<M>(fmu.instance, vr, 1, value, 1), ok);
            }
            assert_eq!(f3::fmi3ExitInitializationMode::<M>(fmu.instance), ok);
            if model_exchange {
                return fmu;
            }
            if event_mode {
                assert_eq!(f3::fmi3EnterStepMode::<M>(fmu.instance), ok);
            }
            let mut t = 0.0;
            for _ in 0..steps {
                let (status, need, last) = fmu.step(t, 0.01);
                assert_eq!(status, ok);
                t = last;
                if need {
                    assert_eq!(f3::fmi3EnterEventMode::<M>(fmu.instance), ok);
                    let mut flags = [false; 5];
                    let mut next = 0.0;
                    let [a, b, c, d, e] = &mut flags;
                    assert_eq!(
                        f3::fmi3UpdateDiscreteStates::<M>(fmu.instance, a, b, c, d, e, &mut next),
                        ok
                    );
                    assert_eq!(f3::fmi3EnterStepMode::<M>(fmu.instance), ok);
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
            f3::fmi3DoStep::<M>(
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

impl<M: Target> Fmu for Fmi3<M> {
    fn serialize(&self) -> Option<Vec<u8>> {
        let mut state: fmi3FMUState = null_mut();
        let ok = fmi3Status_fmi3OK;
        // SAFETY: a live instance; the slots and the buffer are valid; the state is freed again.
        unsafe {
            if f3::fmi3GetFMUState::<M>(self.instance, &mut state) != ok {
                return None;
            }
            let mut size = 0;
            assert_eq!(
                f3::fmi3SerializedFMUStateSize::<M>(self.instance, state, &mut size),
                ok
            );
            let mut bytes = vec![0u8; size];
            assert_eq!(
                f3::fmi3SerializeFMUState::<M>(self.instance, state, bytes.as_mut_ptr(), size),
                ok
            );
            assert_eq!(f3::fmi3FreeFMUState::<M>(self.instance, &mut state), ok);
            Some(bytes)
        }
    }

    fn restore(&self, bytes: &[u8]) -> u32 {
        let mut state: fmi3FMUState = null_mut();
        let ok = fmi3Status_fmi3OK;
        // SAFETY: a live instance; the bytes and the slot are valid; the state is freed again.
        unsafe {
            let status = f3::fmi3DeserializeFMUState::<M>(
                self.instance,
                bytes.as_ptr(),
                bytes.len(),
                &mut state,
            );
            if status != ok {
                assert!(state.is_null(), "a refused state leaves the slot empty");
                return status;
            }
            let status = f3::fmi3SetFMUState::<M>(self.instance, state);
            assert_eq!(f3::fmi3FreeFMUState::<M>(self.instance, &mut state), ok);
            status
        }
    }
}

impl<M: Target> Drop for Fmi3<M> {
    fn drop(&mut self) {
        // SAFETY: the instance came from an fmi3Instantiate* call and is freed once.
        unsafe { f3::fmi3FreeInstance::<M>(self.instance) }
    }
}

/// FNV-1a 64, the envelope's checksum (written again here, so that the fuzzer's forged bodies are sealed
/// without the runtime's own code).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Where the body of the serialized state `template` starts: magic, version, GUID length and GUID, body length
/// (the GUID's length read from its place, so that one function serves every FMU).
pub fn body_offset(template: &[u8]) -> usize {
    let len = u64::from_le_bytes(template[16..24].try_into().expect("8 bytes"));
    8 + 8 + 8 + len as usize + 8
}

/// `template` (a valid serialized state) with its body replaced by `body`, its length and checksum made to
/// match: bytes that pass the envelope and reach the body's parser and the consistency checks.
pub fn sealed(template: &[u8], body: &[u8]) -> Vec<u8> {
    let at = body_offset(template);
    let mut bytes = template[..at - 8].to_vec();
    bytes.extend_from_slice(&(body.len() as u64).to_le_bytes());
    bytes.extend_from_slice(body);
    let sum = fnv1a(&bytes);
    bytes.extend_from_slice(&sum.to_le_bytes());
    bytes
}

/// The body of a valid serialized state.
pub fn body(template: &[u8]) -> &[u8] {
    &template[body_offset(template)..template.len() - 8]
}

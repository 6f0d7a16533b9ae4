//! FMI 3.0: an archive's library ([`Fmu`]) and its Co-Simulation instances ([`Instance`]), with the logger
//! forwarding to the `log` crate as FMI 2.0's does. `binding` and `instance` are there for tests that pass what
//! a safe call would not.

// The C enums' Rust type differs by target (u32 with glibc, i32 with MinGW): `as u32` is a cast on some.
#![allow(clippy::unnecessary_cast)]

use std::ffi::{CStr, CString};
use std::path::Path;
use std::ptr::null;
use std::sync::Arc;

use fmi_sys::fmi3::*;

use crate::{check, CallError, Standard};

/// An FMI 3.0 archive with its library loaded.
pub type Fmu = crate::Fmu<Fmi3Binding>;

impl crate::Binding for Fmi3Binding {
    const STANDARD: Standard = Standard::Fmi3;

    unsafe fn load(library: &Path) -> Result<Self, String> {
        // SAFETY: the caller's: the library exports the fmi3 functions with the standard's signatures.
        unsafe { Fmi3Binding::new(library) }.map_err(|e| e.to_string())
    }
}

/// The instance's name, the target its messages are logged under.
struct Environment {
    name: String,
}

unsafe extern "C" fn log_message(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the environment is the instance's `Environment`, alive as long as it; the strings are C strings
    // (the category may be NULL).
    let (env, message) = unsafe { (&*(env as *const Environment), CStr::from_ptr(message)) };
    let category = if category.is_null() {
        String::new()
    } else {
        // SAFETY: a C string, as above.
        unsafe { CStr::from_ptr(category) }
            .to_string_lossy()
            .into_owned()
    };
    let level = match status {
        s if s == fmi3Status_fmi3OK => log::Level::Info,
        s if s == fmi3Status_fmi3Warning => log::Level::Warn,
        _ => log::Level::Error,
    };
    log::log!(target: env.name.as_str(), level, "{category}: {}", message.to_string_lossy());
}

/// A Co-Simulation instance (without Event Mode: events are handled inside the step), freed on drop.
pub struct Instance {
    pub instance: fmi3Instance,
    pub fmu: Arc<Fmu>,
    env: Box<Environment>,
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: the instance came from fmi3InstantiateCoSimulation of this binding and is freed once, here.
        unsafe { self.fmu.binding.fmi3FreeInstance(self.instance) }
    }
}

impl Instance {
    /// `fmi3InstantiateCoSimulation` of `fmu` as `name`, with the archive's token and resources, without Event
    /// Mode or early return.
    pub fn co_simulation(fmu: &Arc<Fmu>, name: &str, logging: bool) -> Result<Instance, String> {
        let env = Box::new(Environment {
            name: name.to_owned(),
        });
        let cstr = |s: &str| CString::new(s).map_err(|_| format!("{s:?} holds a NUL"));
        let (c_name, token) = (cstr(name)?, cstr(&fmu.archive.description.token)?);
        let resources = cstr(&format!(
            "{}/",
            fmu.archive.dir().join("resources").display()
        ))?;
        // SAFETY: the strings live for the call; the environment outlives the instance (both owned by it).
        let instance = unsafe {
            fmu.binding.fmi3InstantiateCoSimulation(
                c_name.as_ptr(),
                token.as_ptr(),
                resources.as_ptr(),
                false,
                logging,
                false,
                false,
                null(),
                0,
                &*env as *const Environment as fmi3InstanceEnvironment,
                Some(log_message),
                None,
            )
        };
        if instance.is_null() {
            return Err(format!(
                "fmi3InstantiateCoSimulation of {name} ({}) failed",
                fmu.archive.path.display()
            ));
        }
        Ok(Instance {
            instance,
            fmu: Arc::clone(fmu),
            env,
        })
    }

    /// The instance's name.
    pub fn name(&self) -> &str {
        &self.env.name
    }

    fn b(&self) -> &Fmi3Binding {
        &self.fmu.binding
    }

    /// `fmi3EnterInitializationMode`.
    pub fn enter_initialization_mode(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), CallError> {
        // SAFETY: a live instance.
        let s = unsafe {
            self.b().fmi3EnterInitializationMode(
                self.instance,
                tolerance.is_some(),
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        };
        check("fmi3EnterInitializationMode", s as u32)
    }

    /// `fmi3ExitInitializationMode`.
    pub fn exit_initialization_mode(&self) -> Result<(), CallError> {
        // SAFETY: a live instance.
        let s = unsafe { self.b().fmi3ExitInitializationMode(self.instance) };
        check("fmi3ExitInitializationMode", s as u32)
    }

    /// `fmi3SetFloat64` of scalars.
    pub fn set_float64(&self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
        // SAFETY: a live instance of this binding.
        check("fmi3SetFloat64", unsafe {
            set_float64(self.b(), self.instance, vrs, values)
        })
    }

    /// `fmi3SetInt32` of scalars.
    pub fn set_int32(&self, vrs: &[u32], values: &[i32]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both arrays hold vrs.len() elements; a live instance.
        let s = unsafe {
            self.b().fmi3SetInt32(
                self.instance,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        };
        check("fmi3SetInt32", s as u32)
    }

    /// `fmi3GetFloat64` of scalars.
    pub fn get_float64(&self, vrs: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        // SAFETY: a live instance of this binding.
        check("fmi3GetFloat64", unsafe {
            get_float64(self.b(), self.instance, vrs, values)
        })
    }

    /// `fmi3GetOutputDerivatives` of order 1.
    pub fn output_rates(&self, vrs: &[u32], rates: &mut [f64]) -> Result<(), CallError> {
        let orders = vec![1; vrs.len()];
        // SAFETY: the arrays hold their lengths.
        let s = unsafe {
            self.b().fmi3GetOutputDerivatives(
                self.instance,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                rates.as_mut_ptr(),
                rates.len(),
            )
        };
        check("fmi3GetOutputDerivatives", s as u32)
    }

    /// `fmi3GetDirectionalDerivative`: Σ ∂unknown/∂known · seed for each unknown.
    pub fn directional(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), CallError> {
        let Ok(call) = self.b().fmi3GetDirectionalDerivative.as_ref() else {
            return Err(CallError {
                function: "fmi3GetDirectionalDerivative",
                status: 3,
            });
        };
        // SAFETY: the arrays hold the lengths passed with them.
        let s = unsafe {
            call(
                self.instance,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        check("fmi3GetDirectionalDerivative", s as u32)
    }

    /// `fmi3DoStep` from `t` over `h`, with noSetFMUStatePriorToCurrentPoint. Without Event Mode the step ends at
    /// its end or is discarded; terminateSimulation is an error of the step.
    pub fn do_step(&self, t: f64, h: f64) -> Result<(), CallError> {
        // SAFETY: a live instance of this binding.
        let step = unsafe { do_step(self.b(), self.instance, t, h, true) };
        check("fmi3DoStep", step.status)?;
        if step.terminate {
            return Err(CallError {
                function: "fmi3DoStep",
                status: 2,
            });
        }
        Ok(())
    }
}

/// What `fmi3DoStep` answered.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    pub status: u32,
    pub event_handling_needed: bool,
    pub terminate: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

/// `fmi3DoStep` of `instance` from `t` over `h`, with `no_set_prior` as noSetFMUStatePriorToCurrentPoint, as it
/// came: for the tests of Event Mode and early return too.
///
/// # Safety
/// `instance` is a live instance of `binding`.
pub unsafe fn do_step(
    binding: &Fmi3Binding,
    instance: fmi3Instance,
    t: f64,
    h: f64,
    no_set_prior: bool,
) -> Step {
    let (mut event, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
    // SAFETY: the four outputs are valid locals; the instance is the caller's.
    let s = unsafe {
        binding.fmi3DoStep(
            instance,
            t,
            h,
            no_set_prior,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
    };
    Step {
        status: s as u32,
        event_handling_needed: event,
        terminate,
        early_return: early,
        last_successful_time: last,
    }
}

/// `fmi3SetFloat64` of `instance` with slices (their lengths passed as they are), its status as it came.
///
/// # Safety
/// `instance` is a live instance of `binding`.
pub unsafe fn set_float64(
    binding: &Fmi3Binding,
    instance: fmi3Instance,
    vrs: &[u32],
    values: &[f64],
) -> u32 {
    // SAFETY: the arrays hold the lengths passed with them; the instance is the caller's.
    unsafe {
        binding.fmi3SetFloat64(
            instance,
            vrs.as_ptr(),
            vrs.len(),
            values.as_ptr(),
            values.len(),
        ) as u32
    }
}

/// `fmi3GetFloat64` of `instance` with slices (their lengths passed as they are), its status as it came.
///
/// # Safety
/// `instance` is a live instance of `binding`.
pub unsafe fn get_float64(
    binding: &Fmi3Binding,
    instance: fmi3Instance,
    vrs: &[u32],
    values: &mut [f64],
) -> u32 {
    // SAFETY: the arrays hold the lengths passed with them; the instance is the caller's.
    unsafe {
        binding.fmi3GetFloat64(
            instance,
            vrs.as_ptr(),
            vrs.len(),
            values.as_mut_ptr(),
            values.len(),
        ) as u32
    }
}

/// `fmi3GetInt32` of `instance` with slices (their lengths passed as they are), its status as it came.
///
/// # Safety
/// `instance` is a live instance of `binding`.
pub unsafe fn get_int32(
    binding: &Fmi3Binding,
    instance: fmi3Instance,
    vrs: &[u32],
    values: &mut [i32],
) -> u32 {
    // SAFETY: the arrays hold the lengths passed with them; the instance is the caller's.
    unsafe {
        binding.fmi3GetInt32(
            instance,
            vrs.as_ptr(),
            vrs.len(),
            values.as_mut_ptr(),
            values.len(),
        ) as u32
    }
}

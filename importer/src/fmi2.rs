//! FMI 2.0: an archive's library ([`Fmu`]) and its instances ([`Instance`]). Every call of an instance goes
//! through here; `binding` and `component` are there for tests that pass what a safe call would not.

// The C enums' Rust type differs by target (u32 with glibc, i32 with MinGW): `as u32` is a cast on some.
#![allow(clippy::unnecessary_cast)]

use std::ffi::CString;
use std::path::Path;
use std::ptr::null_mut;
use std::sync::Arc;

use fmi_sys::fmi2::*;

use crate::{check, CallError, Standard};

/// An FMI 2.0 archive with its library loaded.
pub type Fmu = crate::Fmu<Fmi2Binding>;

impl crate::Binding for Fmi2Binding {
    const STANDARD: Standard = Standard::Fmi2;

    unsafe fn load(library: &Path) -> Result<Self, String> {
        // SAFETY: the caller's: the library exports the fmi2 functions with the standard's signatures.
        unsafe { Fmi2Binding::new(library) }.map_err(|e| e.to_string())
    }
}

/// The interface an instance is of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    CoSimulation,
    ModelExchange,
}

/// An instance, freed on drop. Its messages go to the `log` crate with the instance name as target (fmi-sys's
/// logger callback).
pub struct Instance {
    pub component: fmi2Component,
    pub name: String,
    pub fmu: Arc<Fmu>,
    // The FMU may keep the pointer to its callbacks: they live as long as the instance.
    _callbacks: Box<fmi2CallbackFunctions>,
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: `component` came from fmi2Instantiate of this binding and is freed once, here.
        unsafe { self.fmu.binding.fmi2FreeInstance(self.component) }
    }
}

impl Instance {
    /// `fmi2Instantiate` of `fmu` as `name`, with the archive's GUID and resources.
    pub fn new(fmu: &Arc<Fmu>, name: &str, kind: Kind, logging: bool) -> Result<Instance, String> {
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: Some(libc::calloc),
            freeMemory: Some(libc::free),
            stepFinished: None,
            componentEnvironment: null_mut(),
        });
        let cstr = |s: &str| CString::new(s).map_err(|_| format!("{s:?} holds a NUL"));
        let description = &fmu.archive.description;
        let (c_name, guid) = (cstr(name)?, cstr(&description.token)?);
        let resources = cstr(&fmu.archive.resource_uri())?;
        let kind = match kind {
            Kind::CoSimulation => fmi2Type_fmi2CoSimulation,
            Kind::ModelExchange => fmi2Type_fmi2ModelExchange,
        };
        // SAFETY: the strings and the callbacks outlive the call (the callbacks the instance, too).
        let component = unsafe {
            fmu.binding.fmi2Instantiate(
                c_name.as_ptr(),
                kind,
                guid.as_ptr(),
                resources.as_ptr(),
                &*callbacks,
                0,
                i32::from(logging),
            )
        };
        if component.is_null() {
            return Err(format!(
                "fmi2Instantiate of {name} ({}) failed",
                fmu.archive.path.display()
            ));
        }
        Ok(Instance {
            component,
            name: name.to_owned(),
            fmu: Arc::clone(fmu),
            _callbacks: callbacks,
        })
    }

    fn b(&self) -> &Fmi2Binding {
        &self.fmu.binding
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), CallError> {
        let (tol, stop_at) = (tolerance.unwrap_or(0.0), stop.unwrap_or(0.0));
        // SAFETY: a live instance.
        let s = unsafe {
            self.b().fmi2SetupExperiment(
                self.component,
                i32::from(tolerance.is_some()),
                tol,
                start,
                i32::from(stop.is_some()),
                stop_at,
            )
        };
        check("fmi2SetupExperiment", s as u32)
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&self) -> Result<(), CallError> {
        // SAFETY: a live instance.
        let s = unsafe { self.b().fmi2EnterInitializationMode(self.component) };
        check("fmi2EnterInitializationMode", s as u32)
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&self) -> Result<(), CallError> {
        // SAFETY: a live instance.
        let s = unsafe { self.b().fmi2ExitInitializationMode(self.component) };
        check("fmi2ExitInitializationMode", s as u32)
    }

    /// `fmi2SetReal`.
    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
        // SAFETY: a live instance of this binding.
        check("fmi2SetReal", unsafe {
            set_real(self.b(), self.component, vrs, values)
        })
    }

    /// `fmi2SetInteger`.
    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both arrays hold vrs.len() elements; a live instance.
        let s = unsafe {
            self.b()
                .fmi2SetInteger(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        check("fmi2SetInteger", s as u32)
    }

    /// `fmi2GetReal`.
    pub fn get_real(&self, vrs: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        // SAFETY: a live instance of this binding.
        check("fmi2GetReal", unsafe {
            get_real(self.b(), self.component, vrs, values)
        })
    }

    /// `fmi2SetRealInputDerivatives` of order 1.
    pub fn set_input_rates(&self, vrs: &[u32], rates: &[f64]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), rates.len());
        let orders = vec![1; vrs.len()];
        // SAFETY: the three arrays hold vrs.len() elements.
        let s = unsafe {
            self.b().fmi2SetRealInputDerivatives(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                rates.as_ptr(),
            )
        };
        check("fmi2SetRealInputDerivatives", s as u32)
    }

    /// `fmi2GetRealOutputDerivatives` of order 1.
    pub fn output_rates(&self, vrs: &[u32], rates: &mut [f64]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), rates.len());
        let orders = vec![1; vrs.len()];
        // SAFETY: the three arrays hold vrs.len() elements.
        let s = unsafe {
            self.b().fmi2GetRealOutputDerivatives(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                rates.as_mut_ptr(),
            )
        };
        check("fmi2GetRealOutputDerivatives", s as u32)
    }

    /// `fmi2GetDirectionalDerivative`: Σ ∂unknown/∂known · seed for each unknown.
    pub fn directional(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), CallError> {
        // SAFETY: a live instance of this binding.
        let s = unsafe { directional(self.b(), self.component, unknowns, knowns, seed, out) };
        check("fmi2GetDirectionalDerivative", s)
    }

    /// `fmi2DoStep` from `t` over `h`, with noSetFMUStatePriorToCurrentPoint.
    pub fn do_step(&self, t: f64, h: f64) -> Result<(), CallError> {
        // SAFETY: a live instance.
        let s = unsafe { self.b().fmi2DoStep(self.component, t, h, 1) };
        check("fmi2DoStep", s as u32)
    }
}

/// `fmi2GetDirectionalDerivative` of `c` with slices, its status as it came: for the misuse tests too, which call
/// it in states where it must be refused.
///
/// # Safety
/// `c` is a live instance of `binding` (or NULL, which the FMU must refuse).
pub unsafe fn directional(
    binding: &Fmi2Binding,
    c: fmi2Component,
    unknowns: &[u32],
    knowns: &[u32],
    seed: &[f64],
    out: &mut [f64],
) -> u32 {
    assert_eq!((knowns.len(), unknowns.len()), (seed.len(), out.len()));
    // SAFETY: the arrays hold the lengths passed with them; `c` is the caller's.
    let s = unsafe {
        binding.fmi2GetDirectionalDerivative(
            c,
            unknowns.as_ptr(),
            unknowns.len(),
            knowns.as_ptr(),
            knowns.len(),
            seed.as_ptr(),
            out.as_mut_ptr(),
        )
    };
    s as u32
}

/// `fmi2SetReal` of `c` with slices, its status as it came.
///
/// # Safety
/// `c` is a live instance of `binding` (or NULL, which the FMU must refuse).
pub unsafe fn set_real(
    binding: &Fmi2Binding,
    c: fmi2Component,
    vrs: &[u32],
    values: &[f64],
) -> u32 {
    assert_eq!(vrs.len(), values.len());
    // SAFETY: both arrays hold vrs.len() elements; `c` is the caller's.
    unsafe { binding.fmi2SetReal(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) as u32 }
}

/// `fmi2GetReal` of `c` with slices, its status as it came.
///
/// # Safety
/// `c` is a live instance of `binding` (or NULL, which the FMU must refuse).
pub unsafe fn get_real(
    binding: &Fmi2Binding,
    c: fmi2Component,
    vrs: &[u32],
    values: &mut [f64],
) -> u32 {
    assert_eq!(vrs.len(), values.len());
    // SAFETY: both arrays hold vrs.len() elements; `c` is the caller's.
    unsafe { binding.fmi2GetReal(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) as u32 }
}

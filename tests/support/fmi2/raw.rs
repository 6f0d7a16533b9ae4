//! The packaged library through raw fmi-sys bindings, for tests that must pass what rust-fmi's safe importer
//! would not (NULL pointers, wrong GUIDs, calls in any state).

use std::ffi::CString;
use std::ptr::{null, null_mut};
use std::sync::OnceLock;

use caster_wheel::variables::GUID;
use fmi::fmi2::import::Fmi2Import;
use fmi::traits::FmiImport as _;
use fmi_sys::fmi2::*;

pub fn lib() -> &'static Fmi2Binding {
    // The import owns the unpacked directory the library is loaded from: it lives as long as the binding.
    static LIB: OnceLock<(Fmi2Import, Fmi2Binding)> = OnceLock::new();
    &LIB.get_or_init(|| {
        let import = super::import(&super::packaged_path()).unwrap();
        let so = import
            .archive_path()
            .join(import.shared_lib_path("CasterWheel").unwrap());
        // SAFETY: the library is this project's FMU, whose symbols have the fmi2 signatures (checked at its build).
        let binding = unsafe { Fmi2Binding::new(so) }.unwrap();
        (import, binding)
    })
    .1
}

pub fn callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }
}

/// An instance, freed on drop, with its name (the log's key).
pub struct Inst {
    pub c: fmi2Component,
    pub name: String,
}

impl Drop for Inst {
    fn drop(&mut self) {
        // SAFETY: `c` came from fmi2Instantiate and is freed once.
        unsafe { lib().fmi2FreeInstance(self.c) }
    }
}

impl Inst {
    pub fn new(logging: bool) -> Inst {
        let name = super::super::unique_name("abi");
        let c = instantiate(
            Some(&name),
            fmi2Type_fmi2CoSimulation,
            GUID,
            None,
            &callbacks(),
            logging,
        );
        assert!(!c.is_null());
        Inst { c, name }
    }

    pub fn log(&self) -> Vec<String> {
        super::take_messages(&self.name)
            .into_iter()
            .map(|(_, m)| m)
            .collect()
    }

    pub fn set_real(&self, vr: &[u32], v: &[f64]) -> fmi2Status {
        // SAFETY: both arrays hold vr.len() elements.
        unsafe { lib().fmi2SetReal(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }

    pub fn get_real(&self, vr: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut v = vec![0.0; vr.len()];
        // SAFETY: both arrays hold vr.len() elements.
        let s = unsafe { lib().fmi2GetReal(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        (s, v)
    }

    pub fn setup(&self, stop: Option<f64>) -> fmi2Status {
        self.setup_with(None, stop)
    }

    /// `fmi2SetupExperiment` from 0 with a relative tolerance and a stop time, where given.
    pub fn setup_with(&self, tolerance: Option<f64>, stop: Option<f64>) -> fmi2Status {
        // SAFETY: `c` is live.
        unsafe {
            lib().fmi2SetupExperiment(
                self.c,
                i32::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                0.0,
                i32::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn enter_init(&self) -> fmi2Status {
        // SAFETY: `c` is live.
        unsafe { lib().fmi2EnterInitializationMode(self.c) }
    }

    pub fn exit_init(&self) -> fmi2Status {
        // SAFETY: `c` is live.
        unsafe { lib().fmi2ExitInitializationMode(self.c) }
    }

    pub fn do_step(&self, tc: f64, h: f64) -> fmi2Status {
        // SAFETY: `c` is live.
        unsafe { lib().fmi2DoStep(self.c, tc, h, 1) }
    }

    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: `c` is live.
        unsafe { lib().fmi2Terminate(self.c) }
    }

    pub fn reset(&self) -> fmi2Status {
        // SAFETY: `c` is live.
        unsafe { lib().fmi2Reset(self.c) }
    }
}

pub fn instantiate(
    name: Option<&str>,
    kind: fmi2Type,
    guid: &str,
    resources: Option<&str>,
    callbacks: *const fmi2CallbackFunctions,
    logging: bool,
) -> fmi2Component {
    let name = name.map(|n| CString::new(n).unwrap());
    let guid = CString::new(guid).unwrap();
    let resources = resources.map(|r| CString::new(r).unwrap());
    let ptr = |s: &Option<CString>| s.as_ref().map_or(null(), |s| s.as_ptr());
    // SAFETY: the strings and the callbacks outlive the call; NULLs are what is under test.
    unsafe {
        lib().fmi2Instantiate(
            ptr(&name),
            kind,
            guid.as_ptr(),
            ptr(&resources),
            callbacks,
            0,
            i32::from(logging),
        )
    }
}

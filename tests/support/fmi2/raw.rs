//! The packaged library through raw fmi-sys bindings, for tests that must pass what rust-fmi's safe importer
//! would not (NULL pointers, wrong GUIDs, calls in any state).

use std::ffi::CString;
use std::ptr::{null, null_mut};
use std::sync::OnceLock;

use fmi_sys::fmi2::*;

/// One packaged FMI 2.0 archive as the conformance tests drive it: its library, loaded once, and what they need
/// of its modelDescription.xml (read with rust-fmi, not from the model's code).
pub struct Archive {
    /// The file name in `target/fmu`.
    pub file: &'static str,

    /// The GUID.
    pub guid: String,
    /// Whether it offers Model Exchange.
    pub model_exchange: bool,
    /// Continuous states and event indicators.
    pub states: usize,
    pub indicators: usize,
    /// A Real output, a Real input, an Integer variable (if any), and an output with a known it depends on (the
    /// first of `<ModelStructure><Outputs>` with dependencies).
    pub output: u32,
    pub input: u32,
    pub integer: Option<u32>,
    pub derivative: (u32, u32),
    /// Every Real variable's value reference, every output's and every input's, and a fixed parameter's.
    pub reals: Vec<u32>,
    pub outputs: Vec<u32>,
    pub inputs: Vec<u32>,
    pub parameter: u32,
    /// The unpacked archive and its library (the workspace's importer).
    pub fmu: std::sync::Arc<fmi_import::fmi2::Fmu>,
}

/// The archives the bundle writes, the caster wheel's first.
pub const ARCHIVES: [&str; 4] = ["CasterWheel.fmu", "Strut.fmu", "Trolley.fmu", "Car.fmu"];

impl Archive {
    fn open(file: &'static str) -> Archive {
        use fmi_import::{Causality, ValueType};
        // The FMUs' messages reach the `log` crate: captured by instance name.
        super::install_capture();
        let path = super::packaged_path().with_file_name(file);
        let fmu = fmi_import::fmi2::Fmu::open(&path).unwrap();
        // Opened once for the process, in a static that is never dropped.
        fmi_import::remove_at_exit(fmu.archive.dir());
        let md = &fmu.archive.description;
        let first = |c: Causality| md.references(ValueType::Real, c).first().copied();
        let integer = md
            .variables
            .iter()
            .find(|v| v.value_type == ValueType::Integer)
            .map(|v| v.vr);
        Archive {
            file,
            guid: md.token.clone(),
            model_exchange: md.model_exchange,
            states: md.states,
            indicators: md.indicators,
            output: first(Causality::Output).expect("a Real output"),
            input: first(Causality::Input).expect("a Real input"),
            integer,
            derivative: md
                .fed_through()
                .expect("an output that depends on something"),
            reals: md
                .variables
                .iter()
                .filter(|v| v.value_type == ValueType::Real)
                .map(|v| v.vr)
                .collect(),
            outputs: md.references(ValueType::Real, Causality::Output),
            inputs: md.references(ValueType::Real, Causality::Input),
            parameter: first(Causality::Parameter).expect("a Real parameter"),
            fmu: fmu.clone(),
        }
    }

    /// The library's functions.
    pub fn binding(&self) -> &Fmi2Binding {
        &self.fmu.binding
    }

    /// Where the body of a serialized FMU state starts (docs/guarantees.md, "FMU state").
    pub fn state_body_offset(&self) -> usize {
        8 + 8 + 8 + self.guid.len() + 8
    }
}

/// Every archive of [`ARCHIVES`], opened once.
pub fn archives() -> &'static [Archive] {
    static ALL: OnceLock<Vec<Archive>> = OnceLock::new();
    ALL.get_or_init(|| ARCHIVES.iter().map(|f| Archive::open(f)).collect())
}

/// The caster wheel's.
pub fn caster() -> &'static Archive {
    &archives()[0]
}

/// The caster wheel's library.
pub fn lib() -> &'static Fmi2Binding {
    caster().binding()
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

/// An instance of one archive, freed on drop, with its name (the log's key).
pub struct Inst {
    pub c: fmi2Component,
    pub name: String,
    pub fmu: &'static Archive,
}

impl Drop for Inst {
    fn drop(&mut self) {
        // SAFETY: `c` came from fmi2Instantiate and is freed once.
        unsafe { self.fmu.binding().fmi2FreeInstance(self.c) }
    }
}

impl Inst {
    /// A Co-Simulation instance of the caster wheel.
    pub fn new(logging: bool) -> Inst {
        Inst::of(caster(), fmi2Type_fmi2CoSimulation, logging)
    }

    /// An instance of `fmu` for `kind`.
    pub fn of(fmu: &'static Archive, kind: fmi2Type, logging: bool) -> Inst {
        let name = super::super::unique_name("abi");
        let c = instantiate_in(
            fmu,
            Some(&name),
            kind,
            &fmu.guid,
            None,
            &callbacks(),
            logging,
        );
        assert!(!c.is_null(), "{} refused to instantiate", fmu.file);
        Inst { c, name, fmu }
    }

    fn lib(&self) -> &'static Fmi2Binding {
        self.fmu.binding()
    }

    pub fn log(&self) -> Vec<String> {
        super::take_messages(&self.name)
            .into_iter()
            .map(|(_, m)| m)
            .collect()
    }

    pub fn set_real(&self, vr: &[u32], v: &[f64]) -> fmi2Status {
        // SAFETY: `c` is this binding's live instance.
        unsafe { fmi_import::fmi2::set_real(self.lib(), self.c, vr, v) }
    }

    pub fn get_real(&self, vr: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut v = vec![0.0; vr.len()];
        // SAFETY: `c` is this binding's live instance.
        let s = unsafe { fmi_import::fmi2::get_real(self.lib(), self.c, vr, &mut v) };
        (s, v)
    }

    pub fn set_integer(&self, vr: &[u32], v: &[i32]) -> fmi2Status {
        assert_eq!(vr.len(), v.len());
        // SAFETY: `c` is live; both arrays hold vr.len() elements.
        unsafe {
            self.lib()
                .fmi2SetInteger(self.c, vr.as_ptr(), vr.len(), v.as_ptr())
        }
    }

    /// `fmi2SetRealInputDerivatives`, first order.
    pub fn set_input_derivatives(&self, vr: &[u32], rates: &[f64]) -> fmi2Status {
        assert_eq!(vr.len(), rates.len());
        let orders = vec![1; vr.len()];
        // SAFETY: `c` is live; the three arrays hold vr.len() elements.
        unsafe {
            self.lib().fmi2SetRealInputDerivatives(
                self.c,
                vr.as_ptr(),
                vr.len(),
                orders.as_ptr(),
                rates.as_ptr(),
            )
        }
    }

    /// `fmi2GetRealOutputDerivatives` of one variable, first order.
    pub fn output_derivative(&self, vr: u32) -> (fmi2Status, f64) {
        let (order, mut value) = (1, f64::NAN);
        // SAFETY: `c` is live; one element each.
        let s = unsafe {
            self.lib()
                .fmi2GetRealOutputDerivatives(self.c, &vr, 1, &order, &mut value)
        };
        (s, value)
    }

    /// `fmi2GetDirectionalDerivative` of `unknowns` along `seed` over `knowns`.
    pub fn directional(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
    ) -> (fmi2Status, Vec<f64>) {
        let mut out = vec![0.0; unknowns.len()];
        // SAFETY: `c` is this binding's live instance.
        let s = unsafe {
            fmi_import::fmi2::directional(self.lib(), self.c, unknowns, knowns, seed, &mut out)
        };
        (s, out)
    }

    pub fn setup(&self, stop: Option<f64>) -> fmi2Status {
        self.setup_with(None, stop)
    }

    /// `fmi2SetupExperiment` from 0 with a relative tolerance and a stop time, where given.
    pub fn setup_with(&self, tolerance: Option<f64>, stop: Option<f64>) -> fmi2Status {
        self.setup_from(0.0, tolerance, stop)
    }

    /// `fmi2SetupExperiment` from `start` with a relative tolerance and a stop time, where given.
    pub fn setup_from(&self, start: f64, tolerance: Option<f64>, stop: Option<f64>) -> fmi2Status {
        // SAFETY: `c` is live.
        unsafe {
            self.lib().fmi2SetupExperiment(
                self.c,
                i32::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                i32::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn enter_init(&self) -> fmi2Status {
        // SAFETY: `c` is live.
        unsafe { self.lib().fmi2EnterInitializationMode(self.c) }
    }

    pub fn exit_init(&self) -> fmi2Status {
        // SAFETY: `c` is live.
        unsafe { self.lib().fmi2ExitInitializationMode(self.c) }
    }

    pub fn do_step(&self, tc: f64, h: f64) -> fmi2Status {
        // SAFETY: `c` is live.
        unsafe { self.lib().fmi2DoStep(self.c, tc, h, 1) }
    }

    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: `c` is live.
        unsafe { self.lib().fmi2Terminate(self.c) }
    }

    /// The serialized bytes of a state taken now.
    pub fn serialize(&self) -> Vec<u8> {
        let lib = self.lib();
        let mut s: fmi2FMUstate = null_mut();
        // SAFETY: `c` is live; the buffer holds `size` bytes; the state is freed here.
        unsafe {
            assert_eq!(lib.fmi2GetFMUstate(self.c, &mut s), 0);
            let mut size = 0;
            assert_eq!(lib.fmi2SerializedFMUstateSize(self.c, s, &mut size), 0);
            let mut bytes = vec![0u8; size];
            assert_eq!(
                lib.fmi2SerializeFMUstate(self.c, s, bytes.as_mut_ptr().cast(), size),
                0
            );
            lib.fmi2FreeFMUstate(self.c, &mut s);
            bytes
        }
    }

    /// Deserializes `bytes` and, if that works, sets the instance to them: the worse status of the two.
    pub fn restore(&self, bytes: &[u8]) -> fmi2Status {
        let lib = self.lib();
        let mut s: fmi2FMUstate = null_mut();
        // SAFETY: `c` is live; `bytes` holds its length; the state is freed here.
        unsafe {
            let read =
                lib.fmi2DeSerializeFMUstate(self.c, bytes.as_ptr().cast(), bytes.len(), &mut s);
            if read != 0 {
                return read;
            }
            let set = lib.fmi2SetFMUstate(self.c, s);
            lib.fmi2FreeFMUstate(self.c, &mut s);
            set
        }
    }

    pub fn reset(&self) -> fmi2Status {
        // SAFETY: `c` is live.
        unsafe { self.lib().fmi2Reset(self.c) }
    }
}

/// `fmi2Instantiate` of the caster wheel.
pub fn instantiate(
    name: Option<&str>,
    kind: fmi2Type,
    guid: &str,
    resources: Option<&str>,
    callbacks: *const fmi2CallbackFunctions,
    logging: bool,
) -> fmi2Component {
    instantiate_in(caster(), name, kind, guid, resources, callbacks, logging)
}

/// `fmi2Instantiate` of `fmu`.
pub fn instantiate_in(
    fmu: &Archive,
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
        fmu.binding().fmi2Instantiate(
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

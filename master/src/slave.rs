//! One FMU instance through its C ABI: the only module of the master that touches raw pointers.

use std::collections::HashMap;
use std::ffi::CString;
use std::path::Path;
use std::ptr::null_mut;

use fmi::fmi2::import::Fmi2Import;
use fmi::schema::fmi2::{Causality, Fmi2ModelDescription};
use fmi::traits::FmiImport as _;
use fmi_sys::fmi2::*;

use crate::Error;

/// A variable of the FMU's modelDescription.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Its value reference.
    pub vr: u32,
    /// Whether it is an input, an output, a parameter…
    pub causality: Causality,
}

/// What the CoSimulation element declares, as far as the master uses it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capabilities {
    /// `canInterpolateInputs`: the FMU takes first-order input derivatives.
    pub interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder`.
    pub output_derivative_order: u32,
    /// `providesDirectionalDerivative`.
    pub directional_derivatives: bool,
}

/// An instantiated Co-Simulation FMU, freed on drop.
pub struct Slave {
    name: String,
    binding: Fmi2Binding,
    component: fmi2Component,
    // The FMU may keep the pointer to its callbacks: they live as long as the instance.
    _callbacks: Box<fmi2CallbackFunctions>,
    variables: HashMap<String, Variable>,
    feedthrough: HashMap<u32, Vec<u32>>,
    capabilities: Capabilities,
    // The unpacked archive the library is loaded from; dropped after the instance is freed.
    _import: Fmi2Import,
}

impl Drop for Slave {
    fn drop(&mut self) {
        // SAFETY: `component` came from fmi2Instantiate of this binding and is freed once, here.
        unsafe { self.binding.fmi2FreeInstance(self.component) }
    }
}

/// The direct dependencies of each output on inputs, from ModelStructure/Outputs (indices are 1-based).
fn feedthrough(md: &Fmi2ModelDescription) -> HashMap<u32, Vec<u32>> {
    let vars = &md.model_variables.variables;
    let input = |i: &u32| {
        vars.get(*i as usize - 1)
            .filter(|v| matches!(v.causality, Causality::Input))
            .map(|v| v.value_reference)
    };
    md.model_structure
        .outputs
        .unknowns
        .iter()
        .filter_map(|u| {
            let out = vars.get(u.index as usize - 1)?;
            Some((
                out.value_reference,
                u.dependencies.iter().filter_map(input).collect(),
            ))
        })
        .collect()
}

impl Slave {
    /// Unpacks the FMU at `fmu` and instantiates it for Co-Simulation as `name`.
    pub fn instantiate(fmu: &Path, name: &str) -> Result<Slave, Error> {
        let config = |what: String| Error::Config(format!("{}: {what}", fmu.display()));
        let import: Fmi2Import = fmi::import::from_path(fmu).map_err(|e| config(e.to_string()))?;
        let md = import.model_description();
        let cs = md
            .co_simulation
            .as_ref()
            .ok_or_else(|| config("no CoSimulation interface".into()))?;
        let capabilities = Capabilities {
            interpolate_inputs: cs.can_interpolate_inputs.unwrap_or(false),
            output_derivative_order: cs.max_output_derivative_order.unwrap_or(0),
            directional_derivatives: cs.provides_directional_derivative.unwrap_or(false),
        };
        let variables = md
            .model_variables
            .variables
            .iter()
            .map(|v| {
                (
                    v.name.clone(),
                    Variable {
                        vr: v.value_reference,
                        causality: v.causality.clone(),
                    },
                )
            })
            .collect();
        let feedthrough = feedthrough(md);
        let library = import.archive_path().join(
            import
                .shared_lib_path(&cs.model_identifier)
                .map_err(|e| config(e.to_string()))?,
        );
        // SAFETY: an FMI 2.0 binary exports the fmi2 functions with the standard's signatures.
        let binding = unsafe { Fmi2Binding::new(&library) }
            .map_err(|e| config(format!("{}: {e}", library.display())))?;
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: Some(libc::calloc),
            freeMemory: Some(libc::free),
            stepFinished: None,
            componentEnvironment: null_mut(),
        });
        let cstr = |s: &str| CString::new(s).map_err(|_| config(format!("{s:?} holds a NUL")));
        let (c_name, guid) = (cstr(name)?, cstr(&md.guid)?);
        let resources = cstr(&import.canonical_resource_path_string())?;
        // SAFETY: the strings and the callbacks outlive the call (the callbacks the instance, too).
        let component = unsafe {
            binding.fmi2Instantiate(
                c_name.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                resources.as_ptr(),
                &*callbacks,
                0,
                0,
            )
        };
        if component.is_null() {
            return Err(config(format!("fmi2Instantiate of {name} failed")));
        }
        Ok(Slave {
            name: name.to_owned(),
            binding,
            component,
            _callbacks: callbacks,
            variables,
            feedthrough,
            capabilities,
            _import: import,
        })
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// What the FMU declares.
    pub fn capabilities(&self) -> Capabilities {
        self.capabilities
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Result<Variable, Error> {
        self.variables
            .get(name)
            .cloned()
            .ok_or_else(|| Error::Config(format!("{} has no variable called {name:?}", self.name)))
    }

    /// Whether `output` depends directly on `input` (ModelStructure/Outputs).
    pub fn feeds_through(&self, output: u32, input: u32) -> bool {
        self.feedthrough
            .get(&output)
            .is_some_and(|deps| deps.contains(&input))
    }

    /// Whether the variable is an output.
    pub fn is_output(v: &Variable) -> bool {
        v.causality == Causality::Output
    }

    /// Whether the variable is an input.
    pub fn is_input(v: &Variable) -> bool {
        v.causality == Causality::Input
    }

    fn check(&self, function: &'static str, status: fmi2Status) -> Result<(), Error> {
        match status {
            s if s == fmi2Status_fmi2OK || s == fmi2Status_fmi2Warning => Ok(()),
            s if s == fmi2Status_fmi2Discard => Err(Error::Discard {
                instance: self.name.clone(),
                function,
            }),
            status => Err(Error::Fmi {
                instance: self.name.clone(),
                function,
                status: status as i64,
            }),
        }
    }

    /// fmi2SetupExperiment (no tolerance, no stop time), then Initialization Mode entered and left.
    pub fn initialize(&mut self, start: f64) -> Result<(), Error> {
        let c = self.component;
        // SAFETY: `c` is this binding's live instance.
        let status = unsafe { self.binding.fmi2SetupExperiment(c, 0, 0.0, start, 0, 0.0) };
        self.check("fmi2SetupExperiment", status)?;
        // SAFETY: as above.
        let status = unsafe { self.binding.fmi2EnterInitializationMode(c) };
        self.check("fmi2EnterInitializationMode", status)?;
        // SAFETY: as above.
        let status = unsafe { self.binding.fmi2ExitInitializationMode(c) };
        self.check("fmi2ExitInitializationMode", status)
    }

    /// fmi2SetReal.
    pub fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Error> {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both arrays hold vrs.len() elements.
        let status = unsafe {
            self.binding
                .fmi2SetReal(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.check("fmi2SetReal", status)
    }

    /// fmi2GetReal.
    pub fn get_reals(&self, vrs: &[u32], values: &mut [f64]) -> Result<(), Error> {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both arrays hold vrs.len() elements.
        let status = unsafe {
            self.binding
                .fmi2GetReal(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        self.check("fmi2GetReal", status)
    }

    /// One value, for observers.
    pub fn get_real(&self, vr: u32) -> Result<f64, Error> {
        let mut v = [f64::NAN];
        self.get_reals(&[vr], &mut v)?;
        Ok(v[0])
    }

    /// fmi2SetRealInputDerivatives of order 1.
    pub fn set_input_rates(&mut self, vrs: &[u32], rates: &[f64]) -> Result<(), Error> {
        assert_eq!(vrs.len(), rates.len());
        let orders = vec![1; vrs.len()];
        // SAFETY: the three arrays hold vrs.len() elements.
        let status = unsafe {
            self.binding.fmi2SetRealInputDerivatives(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                rates.as_ptr(),
            )
        };
        self.check("fmi2SetRealInputDerivatives", status)
    }

    /// fmi2GetRealOutputDerivatives of order 1.
    pub fn output_rates(&self, vrs: &[u32], rates: &mut [f64]) -> Result<(), Error> {
        assert_eq!(vrs.len(), rates.len());
        let orders = vec![1; vrs.len()];
        // SAFETY: the three arrays hold vrs.len() elements.
        let status = unsafe {
            self.binding.fmi2GetRealOutputDerivatives(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                rates.as_mut_ptr(),
            )
        };
        self.check("fmi2GetRealOutputDerivatives", status)
    }

    /// ∂unknown/∂known by fmi2GetDirectionalDerivative with a unit seed.
    pub fn partial(&self, unknown: u32, known: u32) -> Result<f64, Error> {
        let (seed, mut out) = (1.0, f64::NAN);
        // SAFETY: one element in each array.
        let status = unsafe {
            self.binding.fmi2GetDirectionalDerivative(
                self.component,
                &unknown,
                1,
                &known,
                1,
                &seed,
                &mut out,
            )
        };
        self.check("fmi2GetDirectionalDerivative", status)?;
        Ok(out)
    }

    /// fmi2DoStep from `t` over `h`, with noSetFMUStatePriorToCurrentPoint.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), Error> {
        // SAFETY: `component` is this binding's live instance.
        let status = unsafe { self.binding.fmi2DoStep(self.component, t, h, 1) };
        self.check("fmi2DoStep", status)
    }
}

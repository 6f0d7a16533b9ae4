//! One FMU instance of either standard, through the workspace's importer (`fmi-import`): what the master asks of
//! a Co-Simulation FMU, with FMI 2.0's and FMI 3.0's calls behind one face.

use std::path::Path;

use fmi_import::{fmi2, fmi3, Archive, CallError, Causality, Description, Standard, ValueType};

use crate::Error;

/// A variable of the FMU's modelDescription.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Its value reference.
    pub vr: u32,
    /// Whether it is an input, an output, a parameter…
    pub causality: Causality,
    /// Real or Integer (or another type, which the master does not set).
    pub value_type: ValueType,
}

impl Variable {
    fn of(v: &fmi_import::Variable) -> Variable {
        Variable {
            vr: v.vr,
            causality: v.causality,
            value_type: v.value_type,
        }
    }
}

/// What the CoSimulation element declares, as far as the master uses it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capabilities {
    /// `canInterpolateInputs` (FMI 2.0; FMI 3.0 has no input derivatives): the FMU takes first-order input
    /// derivatives.
    pub interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder`.
    pub output_derivative_order: u32,
    /// `providesDirectionalDerivative(s)`.
    pub directional_derivatives: bool,
}

/// The instance, of its standard.
enum Instance {
    Fmi2(fmi2::Instance),
    Fmi3(fmi3::Instance),
}

/// An instantiated Co-Simulation FMU of FMI 2.0 or FMI 3.0, freed on drop.
pub struct Slave {
    name: String,
    instance: Instance,
    description: Description,
    capabilities: Capabilities,
}

impl Slave {
    /// Unpacks the FMU at `fmu` (either standard: its description says) and instantiates it for Co-Simulation
    /// as `name`.
    pub fn instantiate(fmu: &Path, name: &str) -> Result<Slave, Error> {
        let config = |what: String| Error::Config(format!("{}: {what}", fmu.display()));
        let archive = Archive::open(fmu).map_err(Error::Config)?;
        let description = archive.description.clone();
        let cs = description
            .co_simulation
            .ok_or_else(|| config("no CoSimulation interface".into()))?;
        let capabilities = Capabilities {
            interpolate_inputs: cs.interpolate_inputs,
            output_derivative_order: cs.output_derivative_order,
            directional_derivatives: cs.directional_derivatives,
        };
        let instance = match description.standard {
            Standard::Fmi2 => {
                let fmu = fmi2::Fmu::load(archive).map_err(Error::Config)?;
                Instance::Fmi2(
                    fmi2::Instance::new(&fmu, name, fmi2::Kind::CoSimulation, false)
                        .map_err(config)?,
                )
            }
            Standard::Fmi3 => {
                let fmu = fmi3::Fmu::load(archive).map_err(Error::Config)?;
                Instance::Fmi3(fmi3::Instance::co_simulation(&fmu, name, false).map_err(config)?)
            }
        };
        Ok(Slave {
            name: name.to_owned(),
            instance,
            description,
            capabilities,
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
        self.description
            .variable(name)
            .map(Variable::of)
            .ok_or_else(|| Error::Config(format!("{} has no variable called {name:?}", self.name)))
    }

    /// The Real variable with value reference `vr`, if there is one.
    pub fn description_variable(&self, vr: u32) -> Option<Variable> {
        self.description
            .variables
            .iter()
            .find(|v| v.vr == vr && v.value_type == ValueType::Real)
            .map(Variable::of)
    }

    /// Whether `output` depends directly on the input `input` (ModelStructure).
    pub fn feeds_through(&self, output: u32, input: u32) -> bool {
        let is_input = self
            .description
            .references(ValueType::Real, Causality::Input)
            .contains(&input);
        is_input
            && self
                .description
                .dependencies(output)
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

    /// The master's error for a call the FMU refused.
    fn fail(&self, e: CallError) -> Error {
        if e.is_discard() {
            Error::Discard {
                instance: self.name.clone(),
                function: e.function,
            }
        } else {
            Error::Fmi {
                instance: self.name.clone(),
                function: e.function,
                status: i64::from(e.status),
            }
        }
    }

    /// The experiment from `start` (no tolerance, no stop time), Initialization Mode entered and left.
    pub fn initialize(&mut self, start: f64) -> Result<(), Error> {
        let result = match &self.instance {
            Instance::Fmi2(i) => i
                .setup_experiment(None, start, None)
                .and_then(|()| i.enter_initialization_mode())
                .and_then(|()| i.exit_initialization_mode()),
            Instance::Fmi3(i) => i
                .enter_initialization_mode(None, start, None)
                .and_then(|()| i.exit_initialization_mode()),
        };
        result.map_err(|e| self.fail(e))
    }

    /// Sets Real (Float64) values.
    pub fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Error> {
        match &self.instance {
            Instance::Fmi2(i) => i.set_real(vrs, values),
            Instance::Fmi3(i) => i.set_float64(vrs, values),
        }
        .map_err(|e| self.fail(e))
    }

    /// Sets Integer (Int32) values.
    pub fn set_integers(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Error> {
        match &self.instance {
            Instance::Fmi2(i) => i.set_integer(vrs, values),
            Instance::Fmi3(i) => i.set_int32(vrs, values),
        }
        .map_err(|e| self.fail(e))
    }

    /// Sets the variable `name` before initialization by its type: a Real, or an Integer given as an integral
    /// number (what an OSP file's initial values are).
    pub fn set_initial(&mut self, name: &str, value: f64) -> Result<(), Error> {
        let var = self.variable(name)?;
        match var.value_type {
            ValueType::Integer if value.fract() == 0.0 && value.abs() <= i32::MAX as f64 => {
                self.set_integers(&[var.vr], &[value as i32])
            }
            ValueType::Real => self.set_reals(&[var.vr], &[value]),
            _ => Err(Error::Config(format!(
                "{}: initial value {name} = {value} does not fit its type ({:?})",
                self.name, var.value_type
            ))),
        }
    }

    /// Reads Real (Float64) values.
    pub fn get_reals(&self, vrs: &[u32], values: &mut [f64]) -> Result<(), Error> {
        match &self.instance {
            Instance::Fmi2(i) => i.get_real(vrs, values),
            Instance::Fmi3(i) => i.get_float64(vrs, values),
        }
        .map_err(|e| self.fail(e))
    }

    /// One value, for observers.
    pub fn get_real(&self, vr: u32) -> Result<f64, Error> {
        let mut v = [f64::NAN];
        self.get_reals(&[vr], &mut v)?;
        Ok(v[0])
    }

    /// First-order input derivatives (FMI 2.0 only: [`Capabilities::interpolate_inputs`]).
    pub fn set_input_rates(&mut self, vrs: &[u32], rates: &[f64]) -> Result<(), Error> {
        match &self.instance {
            Instance::Fmi2(i) => i.set_input_rates(vrs, rates).map_err(|e| self.fail(e)),
            Instance::Fmi3(_) => Err(Error::Config(format!(
                "{}: FMI 3.0 has no input derivatives",
                self.name
            ))),
        }
    }

    /// First-order output derivatives.
    pub fn output_rates(&self, vrs: &[u32], rates: &mut [f64]) -> Result<(), Error> {
        match &self.instance {
            Instance::Fmi2(i) => i.output_rates(vrs, rates),
            Instance::Fmi3(i) => i.output_rates(vrs, rates),
        }
        .map_err(|e| self.fail(e))
    }

    /// ∂unknown/∂known by the directional derivative with a unit seed.
    pub fn partial(&self, unknown: u32, known: u32) -> Result<f64, Error> {
        let mut out = [f64::NAN];
        match &self.instance {
            Instance::Fmi2(i) => i.directional(&[unknown], &[known], &[1.0], &mut out),
            Instance::Fmi3(i) => i.directional(&[unknown], &[known], &[1.0], &mut out),
        }
        .map_err(|e| self.fail(e))?;
        Ok(out[0])
    }

    /// A step from `t` over `h`, with noSetFMUStatePriorToCurrentPoint.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), Error> {
        match &self.instance {
            Instance::Fmi2(i) => i.do_step(t, h),
            Instance::Fmi3(i) => i.do_step(t, h),
        }
        .map_err(|e| self.fail(e))
    }
}

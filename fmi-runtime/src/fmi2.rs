//! The FMI 2.0 C ABI for any [`Model`]: every common, Model Exchange and Co-Simulation `fmi2*` function, as a
//! generic function here and exported unmangled by one [`export_fmi2!`](crate::export_fmi2) invocation in the FMU
//! crate.
//!
//! This is the only module that touches raw pointers. Each entry point checks its pointers, turns them into
//! slices, runs the safe [`Instance`] method inside `catch_unwind` (no panic crosses the C boundary) and turns the
//! method's `Result` into a status and a log line. The safety contract of every function is the one the FMI 2.0
//! standard places on the importer: a component is one this library returned and has not freed, and an array is
//! valid for the length passed with it.
#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

use fmi_sys::fmi2::*;

use crate::ffi::{
    deserialize, free_state, guard, handle, input, output, serialize, serialized_size, store, text,
    Guarded,
};
use crate::instance::{Dialect, EventOptions, Instance, Standard, StatusKind};
use crate::logger::{Category, Logger};
use crate::model::{Fmu, Model};
use crate::problem::Problem;
use crate::state_machine::{Call, FmuKind};

/// The FMI 2.0 words of the shared instance's messages.
pub static DIALECT: Dialect = Dialect {
    standard: Standard::Fmi2,
    do_step: "fmi2DoStep",
    reset: "fmi2Reset",
    stop_time_from: "fmi2SetupExperiment",
    last_successful_time: "fmi2LastSuccessfulTime",
    terminated: "fmi2Terminated",
    state_name: |s| s.to_string(),
    state_prefix: "state ",
    token: "fmuGUID",
    model_exchange_refused:
        "fmuType = fmi2ModelExchange refused: this FMU offers Co-Simulation only",
};

impl<M: Model> Guarded for Instance<M> {
    type Call = Call;
    #[inline]
    fn allow(&mut self, call: Call) -> Result<(), Problem> {
        self.check(call)
    }
    fn name(call: Call) -> &'static str {
        call.name()
    }
    fn logger(&self) -> &Logger {
        Instance::logger(self)
    }
    fn poison(&mut self, name: &str, panic_message: &str) -> Problem {
        Instance::poison(self, name, panic_message)
    }
}

/// Runs `body` on the instance behind `c` once the state machine allows `call`, and reports the outcome.
#[inline]
unsafe fn with_instance<M: Model>(
    c: fmi2Component,
    call: Call,
    body: impl FnOnce(&mut Instance<M>) -> Result<(), Problem>,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance of ours (the importer's contract).
    unsafe { guard::<Instance<M>>(c, call, body) }
}

fn status_kind(kind: fmi2StatusKind) -> Result<StatusKind, Problem> {
    #[allow(non_upper_case_globals)]
    match kind {
        fmi2StatusKind_fmi2DoStepStatus => Ok(StatusKind::DoStepStatus),
        fmi2StatusKind_fmi2PendingStatus => Ok(StatusKind::PendingStatus),
        fmi2StatusKind_fmi2LastSuccessfulTime => Ok(StatusKind::LastSuccessfulTime),
        fmi2StatusKind_fmi2Terminated => Ok(StatusKind::Terminated),
        other => Err(Problem::error(format!("unknown fmi2StatusKind {other}"))),
    }
}

// ---- Common functions (FMI 2.0 §2.1) ----

pub fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

pub fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

pub unsafe fn fmi2Instantiate<M: Fmu>(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let created = catch_unwind(|| {
        if functions.is_null() {
            eprintln!(
                "{}: fmi2Instantiate: functions is NULL; no instance created",
                M::DESCRIPTION.model_identifier
            );
            return std::ptr::null_mut();
        }
        // A NULL logger is accepted and logs nowhere, as the Reference FMUs do: a minimal C master still gets
        // an instance.
        // SAFETY: non-NULL, and valid during this call; copied, not kept (FMI 2.0 §2.1.5).
        let callbacks = unsafe { *functions };
        // SAFETY: the three strings are NULL or NUL-terminated, valid during this call.
        let (name, guid, resources) =
            unsafe { (text(instanceName), text(fmuGUID), text(fmuResourceLocation)) };
        let logger = Logger::new(
            callbacks.logger,
            callbacks.componentEnvironment,
            name.as_deref().unwrap_or(""),
            loggingOn != 0,
        );
        match instantiate::<M>(logger, name, fmuType, guid, resources) {
            Ok(instance) => Box::into_raw(Box::new(instance)) as fmi2Component,
            Err((logger, message)) => {
                logger.log(
                    Category::Error,
                    &format!("fmi2Instantiate: {message}; no instance created"),
                );
                std::ptr::null_mut()
            }
        }
    });
    created.unwrap_or(std::ptr::null_mut())
}

fn instantiate<M: Model>(
    logger: Logger,
    name: Option<String>,
    fmu_type: fmi2Type,
    guid: Option<String>,
    resources: Option<String>,
) -> Result<Instance<M>, (Logger, String)> {
    #[allow(non_upper_case_globals)]
    let kind = match fmu_type {
        fmi2Type_fmi2CoSimulation => Ok(FmuKind::CoSimulation),
        fmi2Type_fmi2ModelExchange => Ok(FmuKind::ModelExchange),
        other => Err(format!(
            "fmuType = {other} refused: it is neither Model Exchange nor Co-Simulation"
        )),
    };
    let resource_dir = |logger: &Logger| match resources
        .as_deref()
        .map(crate::resource::directory_from_uri)
    {
        Some(Ok(dir)) => Some(dir),
        Some(Err(message)) => {
            logger.log(
                Category::Warning,
                &format!("fmi2Instantiate: {message}; the FMU needs no resources and goes on"),
            );
            None
        }
        None => None,
    };
    let instance = Instance::create(&DIALECT, logger, name, kind, guid, resource_dir)?;
    // One line an instance, with the statistics: what the FMU made of the importer's arguments is worth knowing
    // without the call trace.
    let logger = instance.logger();
    if logger.enabled(Category::Statistics) {
        logger.log(
            Category::Statistics,
            &format!(
                "fmi2Instantiate: {} instance created (resources: {:?})",
                match instance.kind() {
                    FmuKind::CoSimulation => "Co-Simulation",
                    FmuKind::ModelExchange => "Model Exchange",
                },
                instance.resource_dir()
            ),
        );
    }
    Ok(instance)
}

pub unsafe fn fmi2FreeInstance<M: Fmu>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: a non-NULL component is a live `Box<Instance>` from fmi2Instantiate, freed exactly once here.
    let instance = unsafe { Box::from_raw(c as *mut Instance<M>) };
    // Dropping runs no code of ours that can panic, but a panic must not escape even so.
    let _ = catch_unwind(AssertUnwindSafe(move || drop(instance)));
}

pub unsafe fn fmi2SetDebugLogging<M: Fmu>(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `categories` is valid for nCategories strings (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::SetDebugLogging, |inst| {
            let pointers = input(categories, nCategories, "categories")?;
            let names = pointers
                .iter()
                .enumerate()
                .map(|(i, &p)| {
                    text(p).ok_or_else(|| Problem::error(format!("categories[{i}] is NULL")))
                })
                .collect::<Result<Vec<String>, Problem>>()?;
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            inst.set_debug_logging(loggingOn != 0, &names)
        })
    }
}

pub unsafe fn fmi2SetupExperiment<M: Fmu>(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    let tolerance = (toleranceDefined != 0).then_some(tolerance);
    let stop = (stopTimeDefined != 0).then_some(stopTime);
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::SetupExperiment, |inst| {
            inst.setup_experiment(tolerance, startTime, stop)
        })
    }
}

pub unsafe fn fmi2EnterInitializationMode<M: Fmu>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance::<M>(
            c,
            Call::EnterInitializationMode,
            Instance::<M>::enter_initialization_mode,
        )
    }
}

pub unsafe fn fmi2ExitInitializationMode<M: Fmu>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance::<M>(
            c,
            Call::ExitInitializationMode,
            Instance::<M>::exit_initialization_mode,
        )
    }
}

pub unsafe fn fmi2Terminate<M: Fmu>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance::<M>(c, Call::Terminate, Instance::<M>::terminate) }
}

pub unsafe fn fmi2Reset<M: Fmu>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance::<M>(c, Call::Reset, Instance::<M>::reset) }
}

pub unsafe fn fmi2GetReal<M: Fmu>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are valid for nvr elements (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::GetReal, |inst| {
            inst.get_real(input(vr, nvr, "vr")?, output(value, nvr, "value")?)
        })
    }
}

pub unsafe fn fmi2GetInteger<M: Fmu>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are valid for nvr elements (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::GetInteger, |inst| {
            inst.get_integer(input(vr, nvr, "vr")?, output(value, nvr, "value")?)
        })
    }
}

pub unsafe fn fmi2GetBoolean<M: Fmu>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `vr` is valid for nvr elements (the importer's contract); nothing is written.
    unsafe {
        with_instance::<M>(c, Call::GetBoolean, |inst| {
            inst.no_variables_of_type("Boolean", input(vr, nvr, "vr")?)
        })
    }
}

pub unsafe fn fmi2GetString<M: Fmu>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `vr` is valid for nvr elements (the importer's contract); nothing is written.
    unsafe {
        with_instance::<M>(c, Call::GetString, |inst| {
            inst.no_variables_of_type("String", input(vr, nvr, "vr")?)
        })
    }
}

pub unsafe fn fmi2SetReal<M: Fmu>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are valid for nvr elements (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::SetReal, |inst| {
            inst.set_real(input(vr, nvr, "vr")?, input(value, nvr, "value")?)
        })
    }
}

pub unsafe fn fmi2SetInteger<M: Fmu>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are valid for nvr elements (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::SetInteger, |inst| {
            inst.set_integer(input(vr, nvr, "vr")?, input(value, nvr, "value")?)
        })
    }
}

pub unsafe fn fmi2SetBoolean<M: Fmu>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `vr` is valid for nvr elements (the importer's contract); the values are not read.
    unsafe {
        with_instance::<M>(c, Call::SetBoolean, |inst| {
            inst.no_variables_of_type("Boolean", input(vr, nvr, "vr")?)
        })
    }
}

pub unsafe fn fmi2SetString<M: Fmu>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `vr` is valid for nvr elements (the importer's contract); the values are not read.
    unsafe {
        with_instance::<M>(c, Call::SetString, |inst| {
            inst.no_variables_of_type("String", input(vr, nvr, "vr")?)
        })
    }
}

pub unsafe fn fmi2GetFMUstate<M: Fmu>(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: `FMUstate` points to one writable handle slot (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::GetFMUstate, |inst| {
            store(FMUstate, inst.save_state())
        })
    }
}

pub unsafe fn fmi2SetFMUstate<M: Fmu>(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    // SAFETY: `FMUstate` is a handle of ours (the importer's contract; checked by its tag).
    unsafe {
        with_instance::<M>(c, Call::SetFMUstate, |inst| {
            inst.restore_state(&handle::<M>(FMUstate)?.saved)
        })
    }
}

pub unsafe fn fmi2FreeFMUstate<M: Fmu>(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `FMUstate` is NULL or points to a handle slot (the importer's contract).
    unsafe { with_instance::<M>(c, Call::FreeFMUstate, |_| free_state::<M>(FMUstate)) }
}

pub unsafe fn fmi2SerializedFMUstateSize<M: Fmu>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: `FMUstate` is a handle of ours and `size` one writable usize (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::SerializedFMUstateSize, |_| {
            serialized_size::<M>(FMUstate, size)
        })
    }
}

pub unsafe fn fmi2SerializeFMUstate<M: Fmu>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: `FMUstate` is a handle of ours and `serializedState` valid for `size` bytes (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::SerializeFMUstate, |_| {
            serialize::<M>(
                FMUstate,
                serializedState as *mut u8,
                size,
                "fmi2SerializedFMUstateSize",
            )
        })
    }
}

pub unsafe fn fmi2DeSerializeFMUstate<M: Fmu>(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `serializedState` is valid for `size` bytes and `FMUstate` one handle slot (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::DeSerializeFMUstate, |inst| {
            deserialize::<M>(serializedState as *const u8, size, FMUstate, |saved| {
                inst.admits(saved, EventOptions::default())
            })
        })
    }
}

pub unsafe fn fmi2GetDirectionalDerivative<M: Fmu>(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the four arrays are valid for their lengths (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::GetDirectionalDerivative, |inst| {
            inst.directional_derivative(
                input(vUnknown_ref, nUnknown, "vUnknown_ref")?,
                input(vKnown_ref, nKnown, "vKnown_ref")?,
                input(dvKnown, nKnown, "dvKnown")?,
                output(dvUnknown, nUnknown, "dvUnknown")?,
            )
        })
    }
}

// ---- Model Exchange functions (FMI 2.0 §3.2) ----

pub unsafe fn fmi2EnterEventMode<M: Fmu>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance::<M>(c, Call::EnterEventMode, Instance::<M>::enter_event_mode) }
}

pub unsafe fn fmi2NewDiscreteStates<M: Fmu>(
    c: fmi2Component,
    eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    // SAFETY: `eventInfo` is NULL or points to one writable struct (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::NewDiscreteStates, |inst| {
            let info = output(eventInfo, 1, "eventInfo")?;
            let terminate = inst.new_discrete_states()?;
            info[0] = fmi2EventInfo {
                newDiscreteStatesNeeded: 0,
                terminateSimulation: fmi2Boolean::from(terminate),
                nominalsOfContinuousStatesChanged: 0,
                valuesOfContinuousStatesChanged: 0,
                nextEventTimeDefined: 0,
                nextEventTime: 0.0,
            };
            Ok(())
        })
    }
}

pub unsafe fn fmi2EnterContinuousTimeMode<M: Fmu>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance::<M>(
            c,
            Call::EnterContinuousTimeMode,
            Instance::<M>::enter_continuous_time_mode,
        )
    }
}

pub unsafe fn fmi2CompletedIntegratorStep<M: Fmu>(
    c: fmi2Component,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: both flags point to one writable fmi2Boolean each (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::CompletedIntegratorStep, |inst| {
            let enter = output(enterEventMode, 1, "enterEventMode")?;
            let terminate = output(terminateSimulation, 1, "terminateSimulation")?;
            terminate[0] = fmi2Boolean::from(inst.completed_integrator_step()?);
            enter[0] = 0;
            Ok(())
        })
    }
}

pub unsafe fn fmi2SetTime<M: Fmu>(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance::<M>(c, Call::SetTime, |inst| inst.set_time(time)) }
}

pub unsafe fn fmi2SetContinuousStates<M: Fmu>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: `x` is valid for nx elements (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::SetContinuousStates, |inst| {
            inst.set_continuous_states(input(x, nx, "x")?)
        })
    }
}

pub unsafe fn fmi2GetDerivatives<M: Fmu>(
    c: fmi2Component,
    derivatives: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: `derivatives` is valid for nx elements (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::GetDerivatives, |inst| {
            inst.get_derivatives(output(derivatives, nx, "derivatives")?)
        })
    }
}

pub unsafe fn fmi2GetEventIndicators<M: Fmu>(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    // SAFETY: `eventIndicators` is valid for ni elements (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::GetEventIndicators, |inst| {
            inst.get_event_indicators(output(eventIndicators, ni, "eventIndicators")?)
        })
    }
}

pub unsafe fn fmi2GetContinuousStates<M: Fmu>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: `x` is valid for nx elements (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::GetContinuousStates, |inst| {
            inst.get_continuous_states(output(x, nx, "x")?)
        })
    }
}

pub unsafe fn fmi2GetNominalsOfContinuousStates<M: Fmu>(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: `x_nominal` is valid for nx elements (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::GetNominalsOfContinuousStates, |inst| {
            inst.get_nominals(output(x_nominal, nx, "x_nominal")?)
        })
    }
}

// ---- Co-Simulation functions (FMI 2.0 §4.2) ----

pub unsafe fn fmi2SetRealInputDerivatives<M: Fmu>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: the three arrays are valid for nvr elements (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::SetRealInputDerivatives, |inst| {
            inst.set_input_derivatives(
                input(vr, nvr, "vr")?,
                input(order, nvr, "order")?,
                input(value, nvr, "value")?,
            )
        })
    }
}

pub unsafe fn fmi2GetRealOutputDerivatives<M: Fmu>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the three arrays are valid for nvr elements (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::GetRealOutputDerivatives, |inst| {
            inst.get_output_derivatives(
                input(vr, nvr, "vr")?,
                input(order, nvr, "order")?,
                output(value, nvr, "value")?,
            )
        })
    }
}

pub unsafe fn fmi2DoStep<M: Fmu>(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::DoStep, |inst| {
            // FMI 2.0 has no early return: every event is handled inside the step.
            inst.do_step(currentCommunicationPoint, communicationStepSize, |_| false)
                .map(|_| ())
        })
    }
}

pub unsafe fn fmi2CancelStep<M: Fmu>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance::<M>(c, Call::CancelStep, |_| Ok(())) }
}

pub unsafe fn fmi2GetStatus<M: Fmu>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    // SAFETY: `value` is valid for one element (the importer's contract); it is only checked, never written.
    unsafe {
        with_instance::<M>(c, Call::GetStatus, |_| {
            output(value, 1, "value")?;
            Err(crate::instance::status_not_provided(
                status_kind(s)?,
                "fmi2Status",
            ))
        })
    }
}

pub unsafe fn fmi2GetRealStatus<M: Fmu>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `value` is valid for one element (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::GetRealStatus, |inst| {
            let out = output(value, 1, "value")?;
            out[0] = inst.real_status(status_kind(s)?)?;
            Ok(())
        })
    }
}

pub unsafe fn fmi2GetIntegerStatus<M: Fmu>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: `value` is valid for one element (the importer's contract); it is only checked, never written.
    unsafe {
        with_instance::<M>(c, Call::GetIntegerStatus, |_| {
            output(value, 1, "value")?;
            Err(crate::instance::status_not_provided(
                status_kind(s)?,
                "Integer",
            ))
        })
    }
}

pub unsafe fn fmi2GetBooleanStatus<M: Fmu>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `value` is valid for one element (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::GetBooleanStatus, |inst| {
            let out = output(value, 1, "value")?;
            out[0] = fmi2Boolean::from(inst.boolean_status(status_kind(s)?)?);
            Ok(())
        })
    }
}

pub unsafe fn fmi2GetStringStatus<M: Fmu>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `value` is valid for one element (the importer's contract); it is only checked, never written.
    unsafe {
        with_instance::<M>(c, Call::GetStringStatus, |_| {
            output(value, 1, "value")?;
            Err(crate::instance::status_not_provided(
                status_kind(s)?,
                "String",
            ))
        })
    }
}

/// Exports every FMI 2.0 function, unmangled, for the model type `$model` (an implementation of
/// [`Fmu`](crate::model::Fmu)): one invocation per FMU crate, at its root. Each export is checked at compile time
/// against its type in the official headers (through fmi-sys).
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        #[no_mangle]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::ffi::c_char {
            $crate::fmi2::fmi2GetTypesPlatform()
        }
        #[no_mangle]
        pub extern "C" fn fmi2GetVersion() -> *const ::std::ffi::c_char {
            $crate::fmi2::fmi2GetVersion()
        }
        const _: $crate::sys::fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
        const _: $crate::sys::fmi2GetVersionTYPE = Some(fmi2GetVersion);
        $crate::__exports! { fmi2_exports, Fmi2Model, sys, fmi2; $model;
            fmi2Instantiate, fmi2InstantiateTYPE (instanceName: fmi2String, fmuType: fmi2Type, fmuGUID: fmi2String, fmuResourceLocation: fmi2String, functions: *const fmi2CallbackFunctions, _visible: fmi2Boolean, loggingOn: fmi2Boolean) -> fmi2Component;
            fmi2FreeInstance, fmi2FreeInstanceTYPE (c: fmi2Component) -> ();
            fmi2SetDebugLogging, fmi2SetDebugLoggingTYPE (c: fmi2Component, loggingOn: fmi2Boolean, nCategories: usize, categories: *const fmi2String) -> fmi2Status;
            fmi2SetupExperiment, fmi2SetupExperimentTYPE (c: fmi2Component, toleranceDefined: fmi2Boolean, tolerance: fmi2Real, startTime: fmi2Real, stopTimeDefined: fmi2Boolean, stopTime: fmi2Real) -> fmi2Status;
            fmi2EnterInitializationMode, fmi2EnterInitializationModeTYPE (c: fmi2Component) -> fmi2Status;
            fmi2ExitInitializationMode, fmi2ExitInitializationModeTYPE (c: fmi2Component) -> fmi2Status;
            fmi2Terminate, fmi2TerminateTYPE (c: fmi2Component) -> fmi2Status;
            fmi2Reset, fmi2ResetTYPE (c: fmi2Component) -> fmi2Status;
            fmi2GetReal, fmi2GetRealTYPE (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) -> fmi2Status;
            fmi2GetInteger, fmi2GetIntegerTYPE (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer) -> fmi2Status;
            fmi2GetBoolean, fmi2GetBooleanTYPE (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, _value: *mut fmi2Boolean) -> fmi2Status;
            fmi2GetString, fmi2GetStringTYPE (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, _value: *mut fmi2String) -> fmi2Status;
            fmi2SetReal, fmi2SetRealTYPE (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) -> fmi2Status;
            fmi2SetInteger, fmi2SetIntegerTYPE (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer) -> fmi2Status;
            fmi2SetBoolean, fmi2SetBooleanTYPE (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, _value: *const fmi2Boolean) -> fmi2Status;
            fmi2SetString, fmi2SetStringTYPE (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, _value: *const fmi2String) -> fmi2Status;
            fmi2GetFMUstate, fmi2GetFMUstateTYPE (c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status;
            fmi2SetFMUstate, fmi2SetFMUstateTYPE (c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status;
            fmi2FreeFMUstate, fmi2FreeFMUstateTYPE (c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status;
            fmi2SerializedFMUstateSize, fmi2SerializedFMUstateSizeTYPE (c: fmi2Component, FMUstate: fmi2FMUstate, size: *mut usize) -> fmi2Status;
            fmi2SerializeFMUstate, fmi2SerializeFMUstateTYPE (c: fmi2Component, FMUstate: fmi2FMUstate, serializedState: *mut fmi2Byte, size: usize) -> fmi2Status;
            fmi2DeSerializeFMUstate, fmi2DeSerializeFMUstateTYPE (c: fmi2Component, serializedState: *const fmi2Byte, size: usize, FMUstate: *mut fmi2FMUstate) -> fmi2Status;
            fmi2GetDirectionalDerivative, fmi2GetDirectionalDerivativeTYPE (c: fmi2Component, vUnknown_ref: *const fmi2ValueReference, nUnknown: usize, vKnown_ref: *const fmi2ValueReference, nKnown: usize, dvKnown: *const fmi2Real, dvUnknown: *mut fmi2Real) -> fmi2Status;
            fmi2EnterEventMode, fmi2EnterEventModeTYPE (c: fmi2Component) -> fmi2Status;
            fmi2NewDiscreteStates, fmi2NewDiscreteStatesTYPE (c: fmi2Component, eventInfo: *mut fmi2EventInfo) -> fmi2Status;
            fmi2EnterContinuousTimeMode, fmi2EnterContinuousTimeModeTYPE (c: fmi2Component) -> fmi2Status;
            fmi2CompletedIntegratorStep, fmi2CompletedIntegratorStepTYPE (c: fmi2Component, _noSetFMUStatePriorToCurrentPoint: fmi2Boolean, enterEventMode: *mut fmi2Boolean, terminateSimulation: *mut fmi2Boolean) -> fmi2Status;
            fmi2SetTime, fmi2SetTimeTYPE (c: fmi2Component, time: fmi2Real) -> fmi2Status;
            fmi2SetContinuousStates, fmi2SetContinuousStatesTYPE (c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status;
            fmi2GetDerivatives, fmi2GetDerivativesTYPE (c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status;
            fmi2GetEventIndicators, fmi2GetEventIndicatorsTYPE (c: fmi2Component, eventIndicators: *mut fmi2Real, ni: usize) -> fmi2Status;
            fmi2GetContinuousStates, fmi2GetContinuousStatesTYPE (c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status;
            fmi2GetNominalsOfContinuousStates, fmi2GetNominalsOfContinuousStatesTYPE (c: fmi2Component, x_nominal: *mut fmi2Real, nx: usize) -> fmi2Status;
            fmi2SetRealInputDerivatives, fmi2SetRealInputDerivativesTYPE (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *const fmi2Real) -> fmi2Status;
            fmi2GetRealOutputDerivatives, fmi2GetRealOutputDerivativesTYPE (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *mut fmi2Real) -> fmi2Status;
            fmi2DoStep, fmi2DoStepTYPE (c: fmi2Component, currentCommunicationPoint: fmi2Real, communicationStepSize: fmi2Real, _noSetFMUStatePriorToCurrentPoint: fmi2Boolean) -> fmi2Status;
            fmi2CancelStep, fmi2CancelStepTYPE (c: fmi2Component) -> fmi2Status;
            fmi2GetStatus, fmi2GetStatusTYPE (c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status;
            fmi2GetRealStatus, fmi2GetRealStatusTYPE (c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status;
            fmi2GetIntegerStatus, fmi2GetIntegerStatusTYPE (c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Integer) -> fmi2Status;
            fmi2GetBooleanStatus, fmi2GetBooleanStatusTYPE (c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status;
            fmi2GetStringStatus, fmi2GetStringStatusTYPE (c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2String) -> fmi2Status;
        }
        pub use self::fmi2_exports::*;
    };
}

/// The body of [`export_fmi2!`] and [`export_fmi3!`](crate::export_fmi3): in a module `$module`, one unmangled
/// wrapper per signature that calls the front end `$front::$name` for the model, and a constant that holds it as
/// the header's function type (`$crate::$sys`), so a signature that drifts from the standard's fails to compile.
#[doc(hidden)]
#[macro_export]
macro_rules! __exports {
    ($module:ident, $alias:ident, $sys:ident, $front:ident; $model:ty;
     $($name:ident, $ty:ident ($($arg:ident: $argty:ty),*) -> $ret:ty;)*) => {
        /// The model type the exports are for (named here, where the invocation's paths resolve).
        type $alias = $model;

        /// The unmangled exports.
        #[allow(non_snake_case, clippy::too_many_arguments, clippy::missing_safety_doc, clippy::unused_unit)]
        pub mod $module {
            use $crate::$sys::*;
            $(
                #[no_mangle]
                pub unsafe extern "C" fn $name($($arg: $argty),*) -> $ret {
                    // SAFETY: the importer's contract, passed on unchanged.
                    unsafe { $crate::$front::$name::<super::$alias>($($arg),*) }
                }
                const _: $ty = Some($name);
            )*
        }
    };
}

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
    deserialize, free_state, handle, input, output, panic_text, report, serialize, serialized_size,
    store, text,
};
use crate::instance::{EventOptions, Instance, StatusKind};
use crate::logger::{Category, Logger};
use crate::model::Model;
use crate::problem::Problem;
use crate::state_machine::{Call, FmuKind};

/// Runs `body` on the instance behind `c` once the state machine allows `call`, and reports the outcome.
#[inline]
unsafe fn with_instance<M: Model>(
    c: fmi2Component,
    call: Call,
    body: impl FnOnce(&mut Instance<M>) -> Result<(), Problem>,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Status_fmi2Error;
    }
    // SAFETY: a non-NULL component is a live `Box<Instance>` from fmi2Instantiate (the importer's contract), and
    // the standard forbids calling one instance from two threads at once, so this is the only reference.
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let result = inst.check(call).and_then(|()| body(inst));
        report(inst.logger(), || call.name(), result)
    }));
    outcome.unwrap_or_else(|payload| {
        let problem = inst.poison(call.name(), &panic_text(&*payload));
        catch_unwind(AssertUnwindSafe(|| {
            report(inst.logger(), || call.name(), Err(problem))
        }))
        .unwrap_or(fmi2Status_fmi2Error)
    })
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

pub unsafe fn fmi2Instantiate<M: Model + Clone>(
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
                M::MODEL_IDENTIFIER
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
    if name.as_deref().is_none_or(str::is_empty) {
        return Err((logger, "instanceName is NULL or empty".to_owned()));
    }
    #[allow(non_upper_case_globals)]
    let kind = match fmu_type {
        fmi2Type_fmi2CoSimulation => FmuKind::CoSimulation,
        fmi2Type_fmi2ModelExchange if M::MODEL_EXCHANGE => FmuKind::ModelExchange,
        fmi2Type_fmi2ModelExchange => {
            return Err((
                logger,
                "fmuType = fmi2ModelExchange refused: this FMU offers Co-Simulation only"
                    .to_owned(),
            ))
        }
        other => {
            return Err((
                logger,
                format!(
                    "fmuType = {other} refused: it is neither Model Exchange nor Co-Simulation"
                ),
            ))
        }
    };
    if guid.as_deref() != Some(M::GUID) {
        return Err((
            logger,
            format!(
                "fmuGUID = {:?} does not match this binary's {}: the modelDescription.xml belongs to another build",
                guid.unwrap_or_default(),
                M::GUID
            ),
        ));
    }
    let resource_dir = match resources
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
    let instance = Instance::new(logger, kind, resource_dir);
    instance.trace(|| {
        format!(
            "fmi2Instantiate: {} instance created (resources: {:?})",
            match instance.kind() {
                FmuKind::CoSimulation => "Co-Simulation",
                FmuKind::ModelExchange => "Model Exchange",
            },
            instance.resource_dir()
        )
    });
    Ok(instance)
}

pub unsafe fn fmi2FreeInstance<M: Model + Clone>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: a non-NULL component is a live `Box<Instance>` from fmi2Instantiate, freed exactly once here.
    let instance = unsafe { Box::from_raw(c as *mut Instance<M>) };
    // Dropping runs no code of ours that can panic, but a panic must not escape even so.
    let _ = catch_unwind(AssertUnwindSafe(move || drop(instance)));
}

pub unsafe fn fmi2SetDebugLogging<M: Model + Clone>(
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

pub unsafe fn fmi2SetupExperiment<M: Model + Clone>(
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

pub unsafe fn fmi2EnterInitializationMode<M: Model + Clone>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance::<M>(
            c,
            Call::EnterInitializationMode,
            Instance::<M>::enter_initialization_mode,
        )
    }
}

pub unsafe fn fmi2ExitInitializationMode<M: Model + Clone>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance::<M>(
            c,
            Call::ExitInitializationMode,
            Instance::<M>::exit_initialization_mode,
        )
    }
}

pub unsafe fn fmi2Terminate<M: Model + Clone>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance::<M>(c, Call::Terminate, Instance::<M>::terminate) }
}

pub unsafe fn fmi2Reset<M: Model + Clone>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance::<M>(c, Call::Reset, Instance::<M>::reset) }
}

pub unsafe fn fmi2GetReal<M: Model + Clone>(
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

pub unsafe fn fmi2GetInteger<M: Model + Clone>(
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

pub unsafe fn fmi2GetBoolean<M: Model + Clone>(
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

pub unsafe fn fmi2GetString<M: Model + Clone>(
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

pub unsafe fn fmi2SetReal<M: Model + Clone>(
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

pub unsafe fn fmi2SetInteger<M: Model + Clone>(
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

pub unsafe fn fmi2SetBoolean<M: Model + Clone>(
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

pub unsafe fn fmi2SetString<M: Model + Clone>(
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

pub unsafe fn fmi2GetFMUstate<M: Model + Clone>(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `FMUstate` points to one writable handle slot (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::GetFMUstate, |inst| {
            store(FMUstate, inst.save_state())
        })
    }
}

pub unsafe fn fmi2SetFMUstate<M: Model + Clone>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `FMUstate` is a handle of ours (the importer's contract; checked by its tag).
    unsafe {
        with_instance::<M>(c, Call::SetFMUstate, |inst| {
            inst.restore_state(&handle::<M>(FMUstate)?.saved)
        })
    }
}

pub unsafe fn fmi2FreeFMUstate<M: Model + Clone>(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `FMUstate` is NULL or points to a handle slot (the importer's contract).
    unsafe { with_instance::<M>(c, Call::FreeFMUstate, |_| free_state::<M>(FMUstate)) }
}

pub unsafe fn fmi2SerializedFMUstateSize<M: Model + Clone>(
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

pub unsafe fn fmi2SerializeFMUstate<M: Model + Clone>(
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

pub unsafe fn fmi2DeSerializeFMUstate<M: Model + Clone>(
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

pub unsafe fn fmi2GetDirectionalDerivative<M: Model + Clone>(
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

pub unsafe fn fmi2EnterEventMode<M: Model + Clone>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance::<M>(c, Call::EnterEventMode, Instance::<M>::enter_event_mode) }
}

pub unsafe fn fmi2NewDiscreteStates<M: Model + Clone>(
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

pub unsafe fn fmi2EnterContinuousTimeMode<M: Model + Clone>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance::<M>(
            c,
            Call::EnterContinuousTimeMode,
            Instance::<M>::enter_continuous_time_mode,
        )
    }
}

pub unsafe fn fmi2CompletedIntegratorStep<M: Model + Clone>(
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

pub unsafe fn fmi2SetTime<M: Model + Clone>(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance::<M>(c, Call::SetTime, |inst| inst.set_time(time)) }
}

pub unsafe fn fmi2SetContinuousStates<M: Model + Clone>(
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

pub unsafe fn fmi2GetDerivatives<M: Model + Clone>(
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

pub unsafe fn fmi2GetEventIndicators<M: Model + Clone>(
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

pub unsafe fn fmi2GetContinuousStates<M: Model + Clone>(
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

pub unsafe fn fmi2GetNominalsOfContinuousStates<M: Model + Clone>(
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

pub unsafe fn fmi2SetRealInputDerivatives<M: Model + Clone>(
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

pub unsafe fn fmi2GetRealOutputDerivatives<M: Model + Clone>(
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

pub unsafe fn fmi2DoStep<M: Model + Clone>(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance::<M>(c, Call::DoStep, |inst| {
            inst.do_step(currentCommunicationPoint, communicationStepSize)
        })
    }
}

pub unsafe fn fmi2CancelStep<M: Model + Clone>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance::<M>(c, Call::CancelStep, |_| Ok(())) }
}

pub unsafe fn fmi2GetStatus<M: Model + Clone>(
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

pub unsafe fn fmi2GetRealStatus<M: Model + Clone>(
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

pub unsafe fn fmi2GetIntegerStatus<M: Model + Clone>(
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

pub unsafe fn fmi2GetBooleanStatus<M: Model + Clone>(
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

pub unsafe fn fmi2GetStringStatus<M: Model + Clone>(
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
/// [`Model`](crate::Model)): one invocation per FMU crate, at its root. Each export is checked at compile time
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
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2Instantiate(
            instanceName: $crate::sys::fmi2String,
            fmuType: $crate::sys::fmi2Type,
            fmuGUID: $crate::sys::fmi2String,
            fmuResourceLocation: $crate::sys::fmi2String,
            functions: *const $crate::sys::fmi2CallbackFunctions,
            _visible: $crate::sys::fmi2Boolean,
            loggingOn: $crate::sys::fmi2Boolean,
        ) -> $crate::sys::fmi2Component {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe {
                $crate::fmi2::fmi2Instantiate::<$model>(
                    instanceName,
                    fmuType,
                    fmuGUID,
                    fmuResourceLocation,
                    functions,
                    _visible,
                    loggingOn,
                )
            }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2FreeInstance(c: $crate::sys::fmi2Component) {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2FreeInstance::<$model>(c) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetDebugLogging(
            c: $crate::sys::fmi2Component,
            loggingOn: $crate::sys::fmi2Boolean,
            nCategories: usize,
            categories: *const $crate::sys::fmi2String,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe {
                $crate::fmi2::fmi2SetDebugLogging::<$model>(c, loggingOn, nCategories, categories)
            }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetupExperiment(
            c: $crate::sys::fmi2Component,
            toleranceDefined: $crate::sys::fmi2Boolean,
            tolerance: $crate::sys::fmi2Real,
            startTime: $crate::sys::fmi2Real,
            stopTimeDefined: $crate::sys::fmi2Boolean,
            stopTime: $crate::sys::fmi2Real,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe {
                $crate::fmi2::fmi2SetupExperiment::<$model>(
                    c,
                    toleranceDefined,
                    tolerance,
                    startTime,
                    stopTimeDefined,
                    stopTime,
                )
            }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2EnterInitializationMode(
            c: $crate::sys::fmi2Component,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2EnterInitializationMode::<$model>(c) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2ExitInitializationMode(
            c: $crate::sys::fmi2Component,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2ExitInitializationMode::<$model>(c) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2Terminate(
            c: $crate::sys::fmi2Component,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2Terminate::<$model>(c) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2Reset(
            c: $crate::sys::fmi2Component,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2Reset::<$model>(c) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetReal(
            c: $crate::sys::fmi2Component,
            vr: *const $crate::sys::fmi2ValueReference,
            nvr: usize,
            value: *mut $crate::sys::fmi2Real,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2GetReal::<$model>(c, vr, nvr, value) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetInteger(
            c: $crate::sys::fmi2Component,
            vr: *const $crate::sys::fmi2ValueReference,
            nvr: usize,
            value: *mut $crate::sys::fmi2Integer,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2GetInteger::<$model>(c, vr, nvr, value) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetBoolean(
            c: $crate::sys::fmi2Component,
            vr: *const $crate::sys::fmi2ValueReference,
            nvr: usize,
            _value: *mut $crate::sys::fmi2Boolean,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2GetBoolean::<$model>(c, vr, nvr, _value) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetString(
            c: $crate::sys::fmi2Component,
            vr: *const $crate::sys::fmi2ValueReference,
            nvr: usize,
            _value: *mut $crate::sys::fmi2String,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2GetString::<$model>(c, vr, nvr, _value) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetReal(
            c: $crate::sys::fmi2Component,
            vr: *const $crate::sys::fmi2ValueReference,
            nvr: usize,
            value: *const $crate::sys::fmi2Real,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2SetReal::<$model>(c, vr, nvr, value) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetInteger(
            c: $crate::sys::fmi2Component,
            vr: *const $crate::sys::fmi2ValueReference,
            nvr: usize,
            value: *const $crate::sys::fmi2Integer,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2SetInteger::<$model>(c, vr, nvr, value) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetBoolean(
            c: $crate::sys::fmi2Component,
            vr: *const $crate::sys::fmi2ValueReference,
            nvr: usize,
            _value: *const $crate::sys::fmi2Boolean,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2SetBoolean::<$model>(c, vr, nvr, _value) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetString(
            c: $crate::sys::fmi2Component,
            vr: *const $crate::sys::fmi2ValueReference,
            nvr: usize,
            _value: *const $crate::sys::fmi2String,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2SetString::<$model>(c, vr, nvr, _value) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetFMUstate(
            c: $crate::sys::fmi2Component,
            FMUstate: *mut $crate::sys::fmi2FMUstate,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2GetFMUstate::<$model>(c, FMUstate) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetFMUstate(
            c: $crate::sys::fmi2Component,
            FMUstate: $crate::sys::fmi2FMUstate,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2SetFMUstate::<$model>(c, FMUstate) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2FreeFMUstate(
            c: $crate::sys::fmi2Component,
            FMUstate: *mut $crate::sys::fmi2FMUstate,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2FreeFMUstate::<$model>(c, FMUstate) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
            c: $crate::sys::fmi2Component,
            FMUstate: $crate::sys::fmi2FMUstate,
            size: *mut usize,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2SerializedFMUstateSize::<$model>(c, FMUstate, size) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SerializeFMUstate(
            c: $crate::sys::fmi2Component,
            FMUstate: $crate::sys::fmi2FMUstate,
            serializedState: *mut $crate::sys::fmi2Byte,
            size: usize,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe {
                $crate::fmi2::fmi2SerializeFMUstate::<$model>(c, FMUstate, serializedState, size)
            }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
            c: $crate::sys::fmi2Component,
            serializedState: *const $crate::sys::fmi2Byte,
            size: usize,
            FMUstate: *mut $crate::sys::fmi2FMUstate,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe {
                $crate::fmi2::fmi2DeSerializeFMUstate::<$model>(c, serializedState, size, FMUstate)
            }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
            c: $crate::sys::fmi2Component,
            vUnknown_ref: *const $crate::sys::fmi2ValueReference,
            nUnknown: usize,
            vKnown_ref: *const $crate::sys::fmi2ValueReference,
            nKnown: usize,
            dvKnown: *const $crate::sys::fmi2Real,
            dvUnknown: *mut $crate::sys::fmi2Real,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe {
                $crate::fmi2::fmi2GetDirectionalDerivative::<$model>(
                    c,
                    vUnknown_ref,
                    nUnknown,
                    vKnown_ref,
                    nKnown,
                    dvKnown,
                    dvUnknown,
                )
            }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2EnterEventMode(
            c: $crate::sys::fmi2Component,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2EnterEventMode::<$model>(c) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2NewDiscreteStates(
            c: $crate::sys::fmi2Component,
            eventInfo: *mut $crate::sys::fmi2EventInfo,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2NewDiscreteStates::<$model>(c, eventInfo) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(
            c: $crate::sys::fmi2Component,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2EnterContinuousTimeMode::<$model>(c) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
            c: $crate::sys::fmi2Component,
            _noSetFMUStatePriorToCurrentPoint: $crate::sys::fmi2Boolean,
            enterEventMode: *mut $crate::sys::fmi2Boolean,
            terminateSimulation: *mut $crate::sys::fmi2Boolean,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe {
                $crate::fmi2::fmi2CompletedIntegratorStep::<$model>(
                    c,
                    _noSetFMUStatePriorToCurrentPoint,
                    enterEventMode,
                    terminateSimulation,
                )
            }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetTime(
            c: $crate::sys::fmi2Component,
            time: $crate::sys::fmi2Real,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2SetTime::<$model>(c, time) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetContinuousStates(
            c: $crate::sys::fmi2Component,
            x: *const $crate::sys::fmi2Real,
            nx: usize,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2SetContinuousStates::<$model>(c, x, nx) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetDerivatives(
            c: $crate::sys::fmi2Component,
            derivatives: *mut $crate::sys::fmi2Real,
            nx: usize,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2GetDerivatives::<$model>(c, derivatives, nx) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetEventIndicators(
            c: $crate::sys::fmi2Component,
            eventIndicators: *mut $crate::sys::fmi2Real,
            ni: usize,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2GetEventIndicators::<$model>(c, eventIndicators, ni) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetContinuousStates(
            c: $crate::sys::fmi2Component,
            x: *mut $crate::sys::fmi2Real,
            nx: usize,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2GetContinuousStates::<$model>(c, x, nx) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
            c: $crate::sys::fmi2Component,
            x_nominal: *mut $crate::sys::fmi2Real,
            nx: usize,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2GetNominalsOfContinuousStates::<$model>(c, x_nominal, nx) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
            c: $crate::sys::fmi2Component,
            vr: *const $crate::sys::fmi2ValueReference,
            nvr: usize,
            _order: *const $crate::sys::fmi2Integer,
            _value: *const $crate::sys::fmi2Real,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe {
                $crate::fmi2::fmi2SetRealInputDerivatives::<$model>(c, vr, nvr, _order, _value)
            }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
            c: $crate::sys::fmi2Component,
            vr: *const $crate::sys::fmi2ValueReference,
            nvr: usize,
            _order: *const $crate::sys::fmi2Integer,
            _value: *mut $crate::sys::fmi2Real,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe {
                $crate::fmi2::fmi2GetRealOutputDerivatives::<$model>(c, vr, nvr, _order, _value)
            }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2DoStep(
            c: $crate::sys::fmi2Component,
            currentCommunicationPoint: $crate::sys::fmi2Real,
            communicationStepSize: $crate::sys::fmi2Real,
            _noSetFMUStatePriorToCurrentPoint: $crate::sys::fmi2Boolean,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe {
                $crate::fmi2::fmi2DoStep::<$model>(
                    c,
                    currentCommunicationPoint,
                    communicationStepSize,
                    _noSetFMUStatePriorToCurrentPoint,
                )
            }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2CancelStep(
            c: $crate::sys::fmi2Component,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2CancelStep::<$model>(c) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetStatus(
            c: $crate::sys::fmi2Component,
            s: $crate::sys::fmi2StatusKind,
            value: *mut $crate::sys::fmi2Status,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2GetStatus::<$model>(c, s, value) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetRealStatus(
            c: $crate::sys::fmi2Component,
            s: $crate::sys::fmi2StatusKind,
            value: *mut $crate::sys::fmi2Real,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2GetRealStatus::<$model>(c, s, value) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetIntegerStatus(
            c: $crate::sys::fmi2Component,
            s: $crate::sys::fmi2StatusKind,
            value: *mut $crate::sys::fmi2Integer,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2GetIntegerStatus::<$model>(c, s, value) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetBooleanStatus(
            c: $crate::sys::fmi2Component,
            s: $crate::sys::fmi2StatusKind,
            value: *mut $crate::sys::fmi2Boolean,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2GetBooleanStatus::<$model>(c, s, value) }
        }
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetStringStatus(
            c: $crate::sys::fmi2Component,
            s: $crate::sys::fmi2StatusKind,
            value: *mut $crate::sys::fmi2String,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: the importer's contract, passed on unchanged.
            unsafe { $crate::fmi2::fmi2GetStringStatus::<$model>(c, s, value) }
        }
        const _: () = {
            let _: $crate::sys::fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
            let _: $crate::sys::fmi2GetVersionTYPE = Some(fmi2GetVersion);
            let _: $crate::sys::fmi2InstantiateTYPE = Some(fmi2Instantiate);
            let _: $crate::sys::fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);
            let _: $crate::sys::fmi2SetDebugLoggingTYPE = Some(fmi2SetDebugLogging);
            let _: $crate::sys::fmi2SetupExperimentTYPE = Some(fmi2SetupExperiment);
            let _: $crate::sys::fmi2EnterInitializationModeTYPE = Some(fmi2EnterInitializationMode);
            let _: $crate::sys::fmi2ExitInitializationModeTYPE = Some(fmi2ExitInitializationMode);
            let _: $crate::sys::fmi2TerminateTYPE = Some(fmi2Terminate);
            let _: $crate::sys::fmi2ResetTYPE = Some(fmi2Reset);
            let _: $crate::sys::fmi2GetRealTYPE = Some(fmi2GetReal);
            let _: $crate::sys::fmi2GetIntegerTYPE = Some(fmi2GetInteger);
            let _: $crate::sys::fmi2GetBooleanTYPE = Some(fmi2GetBoolean);
            let _: $crate::sys::fmi2GetStringTYPE = Some(fmi2GetString);
            let _: $crate::sys::fmi2SetRealTYPE = Some(fmi2SetReal);
            let _: $crate::sys::fmi2SetIntegerTYPE = Some(fmi2SetInteger);
            let _: $crate::sys::fmi2SetBooleanTYPE = Some(fmi2SetBoolean);
            let _: $crate::sys::fmi2SetStringTYPE = Some(fmi2SetString);
            let _: $crate::sys::fmi2GetFMUstateTYPE = Some(fmi2GetFMUstate);
            let _: $crate::sys::fmi2SetFMUstateTYPE = Some(fmi2SetFMUstate);
            let _: $crate::sys::fmi2FreeFMUstateTYPE = Some(fmi2FreeFMUstate);
            let _: $crate::sys::fmi2SerializedFMUstateSizeTYPE = Some(fmi2SerializedFMUstateSize);
            let _: $crate::sys::fmi2SerializeFMUstateTYPE = Some(fmi2SerializeFMUstate);
            let _: $crate::sys::fmi2DeSerializeFMUstateTYPE = Some(fmi2DeSerializeFMUstate);
            let _: $crate::sys::fmi2GetDirectionalDerivativeTYPE =
                Some(fmi2GetDirectionalDerivative);
            let _: $crate::sys::fmi2EnterEventModeTYPE = Some(fmi2EnterEventMode);
            let _: $crate::sys::fmi2NewDiscreteStatesTYPE = Some(fmi2NewDiscreteStates);
            let _: $crate::sys::fmi2EnterContinuousTimeModeTYPE = Some(fmi2EnterContinuousTimeMode);
            let _: $crate::sys::fmi2CompletedIntegratorStepTYPE = Some(fmi2CompletedIntegratorStep);
            let _: $crate::sys::fmi2SetTimeTYPE = Some(fmi2SetTime);
            let _: $crate::sys::fmi2SetContinuousStatesTYPE = Some(fmi2SetContinuousStates);
            let _: $crate::sys::fmi2GetDerivativesTYPE = Some(fmi2GetDerivatives);
            let _: $crate::sys::fmi2GetEventIndicatorsTYPE = Some(fmi2GetEventIndicators);
            let _: $crate::sys::fmi2GetContinuousStatesTYPE = Some(fmi2GetContinuousStates);
            let _: $crate::sys::fmi2GetNominalsOfContinuousStatesTYPE =
                Some(fmi2GetNominalsOfContinuousStates);
            let _: $crate::sys::fmi2SetRealInputDerivativesTYPE = Some(fmi2SetRealInputDerivatives);
            let _: $crate::sys::fmi2GetRealOutputDerivativesTYPE =
                Some(fmi2GetRealOutputDerivatives);
            let _: $crate::sys::fmi2DoStepTYPE = Some(fmi2DoStep);
            let _: $crate::sys::fmi2CancelStepTYPE = Some(fmi2CancelStep);
            let _: $crate::sys::fmi2GetStatusTYPE = Some(fmi2GetStatus);
            let _: $crate::sys::fmi2GetRealStatusTYPE = Some(fmi2GetRealStatus);
            let _: $crate::sys::fmi2GetIntegerStatusTYPE = Some(fmi2GetIntegerStatus);
            let _: $crate::sys::fmi2GetBooleanStatusTYPE = Some(fmi2GetBooleanStatus);
            let _: $crate::sys::fmi2GetStringStatusTYPE = Some(fmi2GetStringStatus);
        };
    };
}

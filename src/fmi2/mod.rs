//! The FMI 2.0 C ABI: every common, Model Exchange and Co-Simulation `fmi2*` function, exported unmangled.
//!
//! This is the only module that touches raw pointers. Each entry point checks its pointers, turns them into
//! slices, runs the safe [`instance::Instance`] method inside `catch_unwind` (no panic crosses the C boundary)
//! and turns the method's `Result` into a status and a log line. The safety contract of every function is the
//! one the FMI 2.0 standard places on the importer: a component is one this library returned and has not freed,
//! and an array is valid for the length passed with it.
#![allow(non_snake_case, clippy::missing_safety_doc)]

pub mod fmu_state;
pub mod instance;
pub mod logger;
pub mod resource;
pub mod state_machine;

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use fmi_sys::fmi2::*;

use crate::variables::{GUID, MODEL_IDENTIFIER};
use instance::{Instance, Problem, Status, StatusKind};
use logger::{Category, Logger};
use state_machine::{Call, FmuKind};

const OK: fmi2Status = fmi2Status_fmi2OK;

fn to_status(status: Status) -> fmi2Status {
    match status {
        Status::Warning => fmi2Status_fmi2Warning,
        Status::Discard => fmi2Status_fmi2Discard,
        Status::Error => fmi2Status_fmi2Error,
        Status::Fatal => fmi2Status_fmi2Fatal,
    }
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown payload".to_owned())
}

/// Runs `body` on the instance behind `c` once the state machine allows `call`, and reports the outcome.
unsafe fn with_instance(
    c: fmi2Component,
    call: Call,
    body: impl FnOnce(&mut Instance) -> Result<(), Problem>,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Status_fmi2Error;
    }
    // SAFETY: a non-NULL component is a live `Box<Instance>` from fmi2Instantiate (the importer's contract), and
    // the standard forbids calling one instance from two threads at once, so this is the only reference.
    let inst = unsafe { &mut *(c as *mut Instance) };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let result = inst.check(call).and_then(|()| {
            #[cfg(test)]
            tests::panic_if_asked();
            body(inst)
        });
        report(inst, call, result)
    }));
    outcome.unwrap_or_else(|payload| {
        let problem = inst.poison(call, &panic_text(&*payload));
        catch_unwind(AssertUnwindSafe(|| report(inst, call, Err(problem))))
            .unwrap_or(fmi2Status_fmi2Error)
    })
}

fn report(inst: &Instance, call: Call, result: Result<(), Problem>) -> fmi2Status {
    match result {
        Ok(()) => OK,
        Err(problem) => {
            inst.logger().log(
                problem.category(),
                &format!("{}: {}", call.name(), problem.message),
            );
            to_status(problem.status)
        }
    }
}

/// The `n` elements at `ptr`, refusing NULL when `n > 0`.
unsafe fn input<'a, T>(ptr: *const T, n: usize, what: &str) -> Result<&'a [T], Problem> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(Problem::error(format!("{what} is NULL with {n} elements")));
    }
    // SAFETY: non-NULL and, by the caller's contract, valid for n elements for the duration of the call.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// The `n` writable elements at `ptr`, refusing NULL when `n > 0`.
unsafe fn output<'a, T>(ptr: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Problem> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(Problem::error(format!("{what} is NULL with {n} elements")));
    }
    // SAFETY: non-NULL and, by the caller's contract, valid and exclusively ours for n elements during the call.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// A C string as Rust text (invalid UTF-8 replaced), `None` for NULL.
unsafe fn text(ptr: *const c_char) -> Option<String> {
    if ptr.is_null() {
        return None;
    }
    // SAFETY: non-NULL strings passed by the importer are NUL-terminated (FMI 2.0 §2.1.2).
    Some(
        unsafe { CStr::from_ptr(ptr) }
            .to_string_lossy()
            .into_owned(),
    )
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

fn unsupported(capability: &str) -> Problem {
    Problem::error(format!(
        "not supported: modelDescription.xml declares {capability}"
    ))
}

// ---- Common functions (FMI 2.0 §2.1) ----

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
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
                "{MODEL_IDENTIFIER}: fmi2Instantiate: functions is NULL; no instance created"
            );
            return std::ptr::null_mut();
        }
        // SAFETY: non-NULL, and the struct is valid during this call; it is copied, not kept (FMI 2.0 §2.1.5: the callbacks are valid only during fmi2Instantiate).
        // A NULL logger is accepted and logs nowhere, as the Reference FMUs do: a minimal C master still gets
        // an instance.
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
        match instantiate(logger, name, fmuType, guid, resources) {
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

fn instantiate(
    logger: Logger,
    name: Option<String>,
    fmu_type: fmi2Type,
    guid: Option<String>,
    resources: Option<String>,
) -> Result<Instance, (Logger, String)> {
    if name.as_deref().is_none_or(str::is_empty) {
        return Err((logger, "instanceName is NULL or empty".to_owned()));
    }
    #[allow(non_upper_case_globals)]
    let kind = match fmu_type {
        fmi2Type_fmi2CoSimulation => FmuKind::CoSimulation,
        fmi2Type_fmi2ModelExchange => FmuKind::ModelExchange,
        other => {
            return Err((
                logger,
                format!(
                    "fmuType = {other} refused: it is neither Model Exchange nor Co-Simulation"
                ),
            ))
        }
    };
    if guid.as_deref() != Some(GUID) {
        return Err((
            logger,
            format!("fmuGUID = {:?} does not match this binary's {GUID}: the modelDescription.xml belongs to another build", guid.unwrap_or_default()),
        ));
    }
    let resource_dir = match resources.as_deref().map(resource::directory_from_uri) {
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

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: a non-NULL component is a live `Box<Instance>` from fmi2Instantiate, freed exactly once here.
    let instance = unsafe { Box::from_raw(c as *mut Instance) };
    // Dropping runs no code of ours that can panic, but a panic must not escape even so.
    let _ = catch_unwind(AssertUnwindSafe(move || drop(instance)));
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `categories` is valid for nCategories strings (the importer's contract).
    unsafe {
        with_instance(c, Call::SetDebugLogging, |inst| {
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

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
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
        with_instance(c, Call::SetupExperiment, |inst| {
            inst.setup_experiment(tolerance, startTime, stop)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance(
            c,
            Call::EnterInitializationMode,
            Instance::enter_initialization_mode,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance(
            c,
            Call::ExitInitializationMode,
            Instance::exit_initialization_mode,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance(c, Call::Terminate, Instance::terminate) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance(c, Call::Reset, Instance::reset) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are valid for nvr elements (the importer's contract).
    unsafe {
        with_instance(c, Call::GetReal, |inst| {
            inst.get_real(input(vr, nvr, "vr")?, output(value, nvr, "value")?)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are valid for nvr elements (the importer's contract).
    unsafe {
        with_instance(c, Call::GetInteger, |inst| {
            inst.get_integer(input(vr, nvr, "vr")?, output(value, nvr, "value")?)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `vr` is valid for nvr elements (the importer's contract); nothing is written.
    unsafe {
        with_instance(c, Call::GetBoolean, |inst| {
            inst.no_variables_of_type("Boolean", input(vr, nvr, "vr")?)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `vr` is valid for nvr elements (the importer's contract); nothing is written.
    unsafe {
        with_instance(c, Call::GetString, |inst| {
            inst.no_variables_of_type("String", input(vr, nvr, "vr")?)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are valid for nvr elements (the importer's contract).
    unsafe {
        with_instance(c, Call::SetReal, |inst| {
            inst.set_real(input(vr, nvr, "vr")?, input(value, nvr, "value")?)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: `vr` and `value` are valid for nvr elements (the importer's contract).
    unsafe {
        with_instance(c, Call::SetInteger, |inst| {
            inst.set_integer(input(vr, nvr, "vr")?, input(value, nvr, "value")?)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `vr` is valid for nvr elements (the importer's contract); the values are not read.
    unsafe {
        with_instance(c, Call::SetBoolean, |inst| {
            inst.no_variables_of_type("Boolean", input(vr, nvr, "vr")?)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `vr` is valid for nvr elements (the importer's contract); the values are not read.
    unsafe {
        with_instance(c, Call::SetString, |inst| {
            inst.no_variables_of_type("String", input(vr, nvr, "vr")?)
        })
    }
}

/// The handle behind an `fmi2FMUstate`, refusing NULL and pointers without our tag.
unsafe fn handle<'a>(state: fmi2FMUstate) -> Result<&'a mut fmu_state::Handle, Problem> {
    if state.is_null() {
        return Err(Problem::error("FMUstate is NULL"));
    }
    // SAFETY: a non-NULL FMUstate is one this library returned and the importer has not freed (its contract);
    // the tag check catches some violations of that contract.
    let handle = unsafe { &mut *(state as *mut fmu_state::Handle) };
    if handle.is_valid() {
        Ok(handle)
    } else {
        Err(Problem::error("FMUstate is not a live state of this FMU"))
    }
}

/// Stores `saved` in `*slot`: a new handle if it is NULL, else the existing handle is overwritten (FMI 2.0
/// §2.1.8: "If *FMUstate is not NULL, the state is overwritten").
unsafe fn store(slot: *mut fmi2FMUstate, saved: instance::Saved) -> Result<(), Problem> {
    let slot = unsafe { output(slot, 1, "FMUstate") }?;
    if slot[0].is_null() {
        slot[0] = Box::into_raw(Box::new(fmu_state::Handle::new(saved))) as fmi2FMUstate;
    } else {
        // SAFETY: a non-NULL *FMUstate passed to be overwritten is one of ours (the importer's contract).
        unsafe { handle(slot[0]) }?.saved = saved;
    }
    Ok(())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `FMUstate` points to one writable handle slot (the importer's contract).
    unsafe {
        with_instance(c, Call::GetFMUstate, |inst| {
            store(FMUstate, inst.save_state())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    // SAFETY: `FMUstate` is a handle of ours (the importer's contract; checked by its tag).
    unsafe {
        with_instance(c, Call::SetFMUstate, |inst| {
            inst.restore_state(&handle(FMUstate)?.saved)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `FMUstate` is NULL or points to a handle slot (the importer's contract).
    unsafe {
        with_instance(c, Call::FreeFMUstate, |_| {
            // Freeing nothing is a no-op (FMI 2.0 §2.1.5, §2.1.8: NULL is allowed and ignored).
            if FMUstate.is_null() || (*FMUstate).is_null() {
                return Ok(());
            }
            handle(*FMUstate)?.invalidate();
            drop(Box::from_raw(*FMUstate as *mut fmu_state::Handle));
            *FMUstate = std::ptr::null_mut();
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: `FMUstate` is a handle of ours and `size` one writable usize (the importer's contract).
    unsafe {
        with_instance(c, Call::SerializedFMUstateSize, |_| {
            let bytes = fmu_state::encode(&handle(FMUstate)?.saved);
            output(size, 1, "size")?[0] = bytes.len();
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: `FMUstate` is a handle of ours and `serializedState` valid for `size` bytes (the importer's contract).
    unsafe {
        with_instance(c, Call::SerializeFMUstate, |_| {
            let bytes = fmu_state::encode(&handle(FMUstate)?.saved);
            if size < bytes.len() {
                return Err(Problem::error(format!(
                    "size = {size} refused: the state needs {} bytes (fmi2SerializedFMUstateSize)",
                    bytes.len()
                )));
            }
            let out = output(serializedState as *mut u8, bytes.len(), "serializedState")?;
            out.copy_from_slice(&bytes);
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `serializedState` is valid for `size` bytes and `FMUstate` one handle slot (the importer's contract).
    unsafe {
        with_instance(c, Call::DeSerializeFMUstate, |inst| {
            let bytes = input(serializedState as *const u8, size, "serializedState")?;
            if FMUstate.is_null() {
                return Err(Problem::error(
                    "FMUstate is NULL: there is no slot for the state",
                ));
            }
            let saved = fmu_state::decode(bytes).map_err(Problem::error)?;
            if saved.kind() != inst.kind() {
                return Err(Problem::error(format!(
                    "the FMU state was taken from a {:?} instance; this one is not",
                    saved.kind()
                )));
            }
            store(FMUstate, saved)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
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
        with_instance(c, Call::GetDirectionalDerivative, |inst| {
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

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance(c, Call::EnterEventMode, Instance::enter_event_mode) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: fmi2Component,
    eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    // SAFETY: `eventInfo` is NULL or points to one writable struct (the importer's contract).
    unsafe {
        with_instance(c, Call::NewDiscreteStates, |inst| {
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

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance(
            c,
            Call::EnterContinuousTimeMode,
            Instance::enter_continuous_time_mode,
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: both flags point to one writable fmi2Boolean each (the importer's contract).
    unsafe {
        with_instance(c, Call::CompletedIntegratorStep, |inst| {
            let enter = output(enterEventMode, 1, "enterEventMode")?;
            let terminate = output(terminateSimulation, 1, "terminateSimulation")?;
            terminate[0] = fmi2Boolean::from(inst.completed_integrator_step()?);
            enter[0] = 0;
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance(c, Call::SetTime, |inst| inst.set_time(time)) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: `x` is valid for nx elements (the importer's contract).
    unsafe {
        with_instance(c, Call::SetContinuousStates, |inst| {
            inst.set_continuous_states(input(x, nx, "x")?)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: fmi2Component,
    derivatives: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: `derivatives` is valid for nx elements (the importer's contract).
    unsafe {
        with_instance(c, Call::GetDerivatives, |inst| {
            inst.get_derivatives(output(derivatives, nx, "derivatives")?)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    // SAFETY: `eventIndicators` is valid for ni elements (the importer's contract).
    unsafe {
        with_instance(c, Call::GetEventIndicators, |inst| {
            inst.get_event_indicators(output(eventIndicators, ni, "eventIndicators")?)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: `x` is valid for nx elements (the importer's contract).
    unsafe {
        with_instance(c, Call::GetContinuousStates, |inst| {
            inst.get_continuous_states(output(x, nx, "x")?)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: `x_nominal` is valid for nx elements (the importer's contract).
    unsafe {
        with_instance(c, Call::GetNominalsOfContinuousStates, |inst| {
            inst.get_nominals(output(x_nominal, nx, "x_nominal")?)
        })
    }
}

// ---- Co-Simulation functions (FMI 2.0 §4.2) ----

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: `vr` is valid for nvr elements (the importer's contract).
    unsafe {
        with_instance(c, Call::SetRealInputDerivatives, |_| {
            match input(vr, nvr, "vr")? {
                [] => Ok(()),
                _ => Err(unsupported("canInterpolateInputs=\"false\"")),
            }
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `vr` is valid for nvr elements (the importer's contract).
    unsafe {
        with_instance(c, Call::GetRealOutputDerivatives, |_| {
            match input(vr, nvr, "vr")? {
                [] => Ok(()),
                _ => Err(unsupported("maxOutputDerivativeOrder=\"0\"")),
            }
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance(c, Call::DoStep, |inst| {
            inst.do_step(currentCommunicationPoint, communicationStepSize)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance(c, Call::CancelStep, |_| Ok(())) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    // SAFETY: `value` is valid for one element (the importer's contract); it is only checked, never written.
    unsafe {
        with_instance(c, Call::GetStatus, |_| {
            output(value, 1, "value")?;
            Err(instance::status_not_provided(status_kind(s)?, "fmi2Status"))
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `value` is valid for one element (the importer's contract).
    unsafe {
        with_instance(c, Call::GetRealStatus, |inst| {
            let out = output(value, 1, "value")?;
            out[0] = inst.real_status(status_kind(s)?)?;
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: `value` is valid for one element (the importer's contract); it is only checked, never written.
    unsafe {
        with_instance(c, Call::GetIntegerStatus, |_| {
            output(value, 1, "value")?;
            Err(instance::status_not_provided(status_kind(s)?, "Integer"))
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `value` is valid for one element (the importer's contract).
    unsafe {
        with_instance(c, Call::GetBooleanStatus, |inst| {
            let out = output(value, 1, "value")?;
            out[0] = fmi2Boolean::from(inst.boolean_status(status_kind(s)?)?);
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `value` is valid for one element (the importer's contract); it is only checked, never written.
    unsafe {
        with_instance(c, Call::GetStringStatus, |_| {
            output(value, 1, "value")?;
            Err(instance::status_not_provided(status_kind(s)?, "String"))
        })
    }
}

/// Every export against its type in the official headers (through fmi-sys): a wrong signature fails the build.
const _: () = {
    let _: fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
    let _: fmi2GetVersionTYPE = Some(fmi2GetVersion);
    let _: fmi2SetDebugLoggingTYPE = Some(fmi2SetDebugLogging);
    let _: fmi2InstantiateTYPE = Some(fmi2Instantiate);
    let _: fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);
    let _: fmi2SetupExperimentTYPE = Some(fmi2SetupExperiment);
    let _: fmi2EnterInitializationModeTYPE = Some(fmi2EnterInitializationMode);
    let _: fmi2ExitInitializationModeTYPE = Some(fmi2ExitInitializationMode);
    let _: fmi2TerminateTYPE = Some(fmi2Terminate);
    let _: fmi2ResetTYPE = Some(fmi2Reset);
    let _: fmi2GetRealTYPE = Some(fmi2GetReal);
    let _: fmi2GetIntegerTYPE = Some(fmi2GetInteger);
    let _: fmi2GetBooleanTYPE = Some(fmi2GetBoolean);
    let _: fmi2GetStringTYPE = Some(fmi2GetString);
    let _: fmi2SetRealTYPE = Some(fmi2SetReal);
    let _: fmi2SetIntegerTYPE = Some(fmi2SetInteger);
    let _: fmi2SetBooleanTYPE = Some(fmi2SetBoolean);
    let _: fmi2SetStringTYPE = Some(fmi2SetString);
    let _: fmi2GetFMUstateTYPE = Some(fmi2GetFMUstate);
    let _: fmi2SetFMUstateTYPE = Some(fmi2SetFMUstate);
    let _: fmi2FreeFMUstateTYPE = Some(fmi2FreeFMUstate);
    let _: fmi2SerializedFMUstateSizeTYPE = Some(fmi2SerializedFMUstateSize);
    let _: fmi2SerializeFMUstateTYPE = Some(fmi2SerializeFMUstate);
    let _: fmi2DeSerializeFMUstateTYPE = Some(fmi2DeSerializeFMUstate);
    let _: fmi2GetDirectionalDerivativeTYPE = Some(fmi2GetDirectionalDerivative);
    let _: fmi2EnterEventModeTYPE = Some(fmi2EnterEventMode);
    let _: fmi2NewDiscreteStatesTYPE = Some(fmi2NewDiscreteStates);
    let _: fmi2EnterContinuousTimeModeTYPE = Some(fmi2EnterContinuousTimeMode);
    let _: fmi2CompletedIntegratorStepTYPE = Some(fmi2CompletedIntegratorStep);
    let _: fmi2SetTimeTYPE = Some(fmi2SetTime);
    let _: fmi2SetContinuousStatesTYPE = Some(fmi2SetContinuousStates);
    let _: fmi2GetDerivativesTYPE = Some(fmi2GetDerivatives);
    let _: fmi2GetEventIndicatorsTYPE = Some(fmi2GetEventIndicators);
    let _: fmi2GetContinuousStatesTYPE = Some(fmi2GetContinuousStates);
    let _: fmi2GetNominalsOfContinuousStatesTYPE = Some(fmi2GetNominalsOfContinuousStates);
    let _: fmi2SetRealInputDerivativesTYPE = Some(fmi2SetRealInputDerivatives);
    let _: fmi2GetRealOutputDerivativesTYPE = Some(fmi2GetRealOutputDerivatives);
    let _: fmi2DoStepTYPE = Some(fmi2DoStep);
    let _: fmi2CancelStepTYPE = Some(fmi2CancelStep);
    let _: fmi2GetStatusTYPE = Some(fmi2GetStatus);
    let _: fmi2GetRealStatusTYPE = Some(fmi2GetRealStatus);
    let _: fmi2GetIntegerStatusTYPE = Some(fmi2GetIntegerStatus);
    let _: fmi2GetBooleanStatusTYPE = Some(fmi2GetBooleanStatus);
    let _: fmi2GetStringStatusTYPE = Some(fmi2GetStringStatus);
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::RealVar;
    use std::cell::Cell;

    thread_local! {
        static PANIC_NEXT: Cell<bool> = const { Cell::new(false) };
    }

    /// The test-only path into a panic inside an entry point.
    pub(super) fn panic_if_asked() {
        if PANIC_NEXT.with(|p| p.replace(false)) {
            panic!("provoked by a test");
        }
    }

    /// The messages the importer's logger received, by instance name (fmi-sys forwards them to `log`).
    static LOGGED: std::sync::Mutex<Vec<(String, String)>> = std::sync::Mutex::new(Vec::new());

    struct Capture;

    impl log::Log for Capture {
        fn enabled(&self, _: &log::Metadata) -> bool {
            true
        }
        fn log(&self, record: &log::Record) {
            let mut logged = LOGGED.lock().unwrap_or_else(|e| e.into_inner());
            logged.push((record.target().to_owned(), record.args().to_string()));
        }
        fn flush(&self) {}
    }

    fn messages_of(name: &str) -> Vec<String> {
        let logged = LOGGED.lock().unwrap_or_else(|e| e.into_inner());
        logged
            .iter()
            .filter(|(n, _)| n == name)
            .map(|(_, m)| m.clone())
            .collect()
    }

    fn instantiate() -> fmi2Component {
        static CAPTURE: std::sync::Once = std::sync::Once::new();
        CAPTURE.call_once(|| {
            if log::set_logger(&Capture).is_ok() {
                log::set_max_level(log::LevelFilter::Trace);
            }
        });
        let callbacks = fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        let guid = std::ffi::CString::new(GUID).unwrap();
        // SAFETY: every pointer is valid for the call.
        unsafe {
            fmi2Instantiate(
                c"panic".as_ptr(),
                fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                std::ptr::null(),
                &callbacks,
                0,
                0,
            )
        }
    }

    #[test]
    fn a_panic_inside_an_entry_point_is_an_error_status_and_reset_recovers() {
        let c = instantiate();
        assert!(!c.is_null());
        // SAFETY: `c` is live until fmi2FreeInstance; arrays are valid for their lengths.
        unsafe {
            assert_eq!(fmi2EnterInitializationMode(c), OK);
            assert_eq!(fmi2ExitInitializationMode(c), OK);
            // A refused call never reaches the model: the panic waits for one that passes the state machine.
            PANIC_NEXT.with(|p| p.set(true));
            assert_eq!(fmi2EnterInitializationMode(c), fmi2Status_fmi2Error);
            assert_eq!(
                (*(c as *mut Instance)).state(),
                state_machine::ModelState::StepComplete
            );
            assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), fmi2Status_fmi2Error);
            let log = messages_of("panic");
            assert!(
                log.iter().any(|m| m
                    == "fmi2DoStep: internal error (panic: provoked by a test); the instance is in the error \
                        state, call fmi2Reset"),
                "{log:?}"
            );
            assert_eq!(
                (*(c as *mut Instance)).state(),
                state_machine::ModelState::Error
            );
            assert_eq!(
                fmi2DoStep(c, 0.0, 0.1, 1),
                fmi2Status_fmi2Error,
                "no stepping in the error state"
            );
            let (vr, mut psi) = ([RealVar::psi.vr()], [f64::NAN]);
            assert_eq!(
                fmi2GetReal(c, vr.as_ptr(), 1, psi.as_mut_ptr()),
                OK,
                "reads stay possible"
            );
            assert_eq!(psi[0], 0.01);
            assert_eq!(fmi2Reset(c), OK);
            assert_eq!(fmi2EnterInitializationMode(c), OK);
            assert_eq!(fmi2ExitInitializationMode(c), OK);
            assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), OK);
            fmi2FreeInstance(c);
        }
    }

    #[test]
    fn the_logger_delivers_percent_signs_as_they_are() {
        let c = instantiate();
        let odd = c"log%n%s%%d";
        // SAFETY: `c` is live; the category array holds one valid string.
        unsafe {
            assert_eq!(
                fmi2SetDebugLogging(c, 1, 1, [odd.as_ptr()].as_ptr()),
                fmi2Status_fmi2Error
            );
            fmi2FreeInstance(c);
        }
        let log = messages_of("panic");
        assert!(
            log.iter()
                .any(|m| m.starts_with("fmi2SetDebugLogging: ") && m.contains("log%n%s%%d")),
            "{log:?}"
        );
    }
}

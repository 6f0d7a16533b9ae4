//! The FMI 3.0 C ABI for any [`Model`]: every `fmi3*` function of Model Exchange and Co-Simulation, as a generic
//! function here, exported unmangled by one [`export_fmi3!`](crate::export_fmi3) invocation in the FMU crate. It
//! sits beside [`crate::fmi2`] over the same [`Instance`] and model; [`Instance3`] adds FMI 3.0's state machine.
//!
//! As in the FMI 2.0 front end, each entry point checks its pointers, runs the safe method inside `catch_unwind`
//! and turns its `Result` into a status and a log line. The safety contract of every function is the one FMI 3.0
//! places on the importer: an instance is one this library returned and has not freed, and an array is valid for
//! the length passed with it.
//!
//! Not offered, each refused with an error that says so: Scheduled Execution, clocks, Configuration Mode
//! (there are no structural parameters), variable types other than Float64 and Int32, and
//! `fmi3GetVariableDependencies` (the XML's ModelStructure states the dependencies).
#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

use fmi_sys::fmi3::*;

use crate::ffi::{
    deserialize, free_state, guard, handle, input, output, serialize, serialized_size, store, text,
    Guarded,
};
use crate::instance::{Dialect, Instance, Standard};
use crate::instance3::{Call3, Instance3};
use crate::logger::{Category, Logger};
use crate::model::Fmu;
use crate::problem::{Problem, Status};
use crate::state_machine::FmuKind;

/// What an `fmi3Instance` points to: the instance and the importer's intermediate-update callback.
#[derive(Debug)]
pub struct Fmu3<M> {
    instance: Instance3<M>,
    intermediate_update: fmi3IntermediateUpdateCallback,
    environment: fmi3InstanceEnvironment,
}

/// The FMI 3.0 words of the shared instance's messages.
pub static DIALECT: Dialect = Dialect {
    standard: Standard::Fmi3,
    do_step: "fmi3DoStep",
    reset: "fmi3Reset",
    stop_time_from: "fmi3EnterInitializationMode",
    last_successful_time: "lastSuccessfulTime",
    terminated: "terminateSimulation",
    state_name: |s| s.fmi3_name().to_owned(),
    state_prefix: "",
    token: "instantiationToken",
    model_exchange_refused: "this FMU offers Co-Simulation only",
};

impl<M: Fmu> Guarded for Fmu3<M> {
    type Call = Call3;
    #[inline]
    fn allow(&mut self, call: Call3) -> Result<(), Problem> {
        self.instance.check(call)
    }
    fn name(call: Call3) -> &'static str {
        call.name()
    }
    fn logger(&self) -> &Logger {
        self.instance.inner().logger()
    }
    fn poison(&mut self, name: &str, panic_message: &str) -> Problem {
        self.instance.inner_mut().poison(name, panic_message)
    }
}

/// Runs `body` on the FMU behind `instance` once FMI 3.0's state machine allows `call`, and reports the outcome.
#[inline]
unsafe fn with_fmu<M: Fmu>(
    instance: fmi3Instance,
    call: Call3,
    body: impl FnOnce(&mut Fmu3<M>) -> Result<(), Problem>,
) -> fmi3Status {
    // SAFETY: `instance` is NULL or a live instance of ours (the importer's contract).
    unsafe { guard::<Fmu3<M>>(instance, call, body) }
}

/// [`with_fmu`] for a body that needs only the instance.
#[inline]
unsafe fn with_instance<M: Fmu>(
    instance: fmi3Instance,
    call: Call3,
    body: impl FnOnce(&mut Instance3<M>) -> Result<(), Problem>,
) -> fmi3Status {
    // SAFETY: passed on unchanged.
    unsafe { with_fmu::<M>(instance, call, |fmu| body(&mut fmu.instance)) }
}

/// FMI 3.0's arrays of scalar variables hold one value per value reference.
fn check_values(n_vrs: usize, n_values: usize) -> Result<(), Problem> {
    if n_vrs == n_values {
        Ok(())
    } else {
        Err(Problem::error(format!(
            "nValues = {n_values} refused: the {n_vrs} variables are scalars, so {n_vrs} values are expected"
        )))
    }
}

/// Writes `value` through `ptr` where the importer passed one (some leave optional outputs NULL).
unsafe fn put<T>(ptr: *mut T, value: T) {
    if !ptr.is_null() {
        // SAFETY: non-NULL and, by the importer's contract, valid for one element.
        unsafe { *ptr = value };
    }
}

// ---- Common functions (FMI 3.0 §2.3) ----

pub fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

pub unsafe fn fmi3SetDebugLogging<M: Fmu>(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    // SAFETY: `categories` is valid for nCategories NUL-terminated strings (the importer's contract).
    unsafe {
        with_instance::<M>(instance, Call3::SetDebugLogging, |inst| {
            let names = input(categories, nCategories, "categories")?
                .iter()
                .map(|&c| text(c).unwrap_or_default())
                .collect::<Vec<String>>();
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            inst.inner_mut().set_debug_logging(loggingOn, &names)
        })
    }
}

/// The instance both instantiate functions create, or why not (logged through `logger`).
fn instantiate<M: Fmu>(
    logger: Logger,
    name: Option<String>,
    kind: FmuKind,
    token: Option<String>,
    resources: Option<String>,
) -> Result<Instance<M>, (Logger, String)> {
    // FMI 3.0 passes a file path (with a trailing separator), not a URI.
    let resource_dir = |_: &Logger| {
        resources
            .filter(|path| !path.is_empty())
            .map(std::path::PathBuf::from)
    };
    Instance::create(&DIALECT, logger, name, Ok(kind), token, resource_dir)
}

/// Boxes a created instance for the importer, or logs why there is none and returns NULL.
fn into_handle<M: Fmu>(
    created: Result<Instance<M>, (Logger, String)>,
    call: &str,
    make: impl FnOnce(Instance<M>) -> Fmu3<M>,
) -> fmi3Instance {
    match created {
        Ok(instance) => {
            instance.trace(|| format!("{call}: instance created"));
            Box::into_raw(Box::new(make(instance))) as fmi3Instance
        }
        Err((logger, message)) => {
            logger.log(
                Category::Error,
                &format!("{call}: {message}; no instance created"),
            );
            std::ptr::null_mut()
        }
    }
}

pub unsafe fn fmi3InstantiateModelExchange<M: Fmu>(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    catch_unwind(|| {
        // SAFETY: the three strings are NULL or NUL-terminated, valid during this call.
        let (name, token, resources) = unsafe {
            (
                text(instanceName),
                text(instantiationToken),
                text(resourcePath),
            )
        };
        let logger = Logger::fmi3(
            logMessage,
            instanceEnvironment,
            name.as_deref().unwrap_or(""),
            loggingOn,
        );
        let created = instantiate::<M>(logger, name, FmuKind::ModelExchange, token, resources);
        into_handle(created, "fmi3InstantiateModelExchange", |inst| Fmu3 {
            instance: Instance3::new(inst, false, false),
            intermediate_update: None,
            environment: instanceEnvironment,
        })
    })
    .unwrap_or(std::ptr::null_mut())
}

pub unsafe fn fmi3InstantiateCoSimulation<M: Fmu>(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    catch_unwind(|| {
        // SAFETY: the three strings are NULL or NUL-terminated, valid during this call.
        let (name, token, resources) =
            unsafe { (text(instanceName), text(instantiationToken), text(resourcePath)) };
        let logger = Logger::fmi3(
            logMessage,
            instanceEnvironment,
            name.as_deref().unwrap_or(""),
            loggingOn,
        );
        if nRequiredIntermediateVariables > 0 {
            logger.log(
                Category::Warning,
                &format!(
                    "fmi3InstantiateCoSimulation: {nRequiredIntermediateVariables} required intermediate variables \
                     ignored: the intermediate-update callback is called at each event with \
                     intermediateVariableGetAllowed = false (the outputs are those of communication points)"
                ),
            );
        }
        let created = if eventModeUsed && !M::DESCRIPTION.has_event_mode() {
            Err((
                logger,
                "eventModeUsed = true refused: this FMU has no Event Mode (hasEventMode = false: its steps have \
                 no events to stop at)"
                    .to_owned(),
            ))
        } else {
            instantiate::<M>(logger, name, FmuKind::CoSimulation, token, resources)
        };
        into_handle(created, "fmi3InstantiateCoSimulation", |inst| Fmu3 {
            instance: Instance3::new(inst, eventModeUsed, earlyReturnAllowed),
            intermediate_update: intermediateUpdate,
            environment: instanceEnvironment,
        })
    })
    .unwrap_or(std::ptr::null_mut())
}

pub unsafe fn fmi3InstantiateScheduledExecution<M: Fmu>(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    catch_unwind(|| {
        // SAFETY: the string is NULL or NUL-terminated, valid during this call.
        let name = unsafe { text(instanceName) }.unwrap_or_default();
        Logger::fmi3(logMessage, instanceEnvironment, &name, false).log(
            Category::Error,
            "fmi3InstantiateScheduledExecution: this FMU offers Model Exchange and Co-Simulation only; no instance \
             created",
        );
    })
    .ok();
    std::ptr::null_mut()
}

pub unsafe fn fmi3FreeInstance<M: Fmu>(instance: fmi3Instance) {
    if instance.is_null() {
        return;
    }
    // SAFETY: a non-NULL instance is a live `Box<Fmu3>` from an fmi3Instantiate* call, freed exactly once here.
    let fmu = unsafe { Box::from_raw(instance as *mut Fmu3<M>) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(fmu)));
}

pub unsafe fn fmi3EnterInitializationMode<M: Fmu>(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    // SAFETY: `instance` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance::<M>(instance, Call3::EnterInitializationMode, |inst| {
            inst.enter_initialization_mode(
                toleranceDefined.then_some(tolerance),
                startTime,
                stopTimeDefined.then_some(stopTime),
            )
        })
    }
}

pub unsafe fn fmi3ExitInitializationMode<M: Fmu>(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: `instance` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance::<M>(
            instance,
            Call3::ExitInitializationMode,
            Instance3::exit_initialization_mode,
        )
    }
}

pub unsafe fn fmi3EnterEventMode<M: Fmu>(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: `instance` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance::<M>(instance, Call3::EnterEventMode, Instance3::enter_event_mode) }
}

pub unsafe fn fmi3Terminate<M: Fmu>(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: `instance` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance::<M>(instance, Call3::Terminate, |inst| {
            inst.inner_mut().terminate()
        })
    }
}

pub unsafe fn fmi3Reset<M: Fmu>(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: `instance` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance::<M>(instance, Call3::Reset, |inst| inst.inner_mut().reset()) }
}

// ---- Getting and setting variable values (FMI 3.0 §2.3.3) ----

/// A getter of scalar variables: checks `nValues`, turns the arrays into slices and lets `get` fill the values.
unsafe fn get_values<M: Fmu, T>(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut T,
    nValues: usize,
    get: impl FnOnce(&Instance3<M>, &[u32], &mut [T]) -> Result<(), Problem>,
) -> fmi3Status {
    // SAFETY: both arrays are valid for their lengths (the importer's contract).
    unsafe {
        with_instance::<M>(instance, Call3::Get, |inst| {
            check_values(nValueReferences, nValues)?;
            get(
                inst,
                input(valueReferences, nValueReferences, "valueReferences")?,
                output(values, nValues, "values")?,
            )
        })
    }
}

/// A setter of scalar variables, as [`get_values`] for a getter; `call` says which state table applies.
unsafe fn set_values<M: Fmu, T>(
    instance: fmi3Instance,
    call: Call3,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const T,
    nValues: usize,
    set: impl FnOnce(&mut Instance3<M>, &[u32], &[T]) -> Result<(), Problem>,
) -> fmi3Status {
    // SAFETY: both arrays are valid for their lengths (the importer's contract).
    unsafe {
        with_instance::<M>(instance, call, |inst| {
            check_values(nValueReferences, nValues)?;
            set(
                inst,
                input(valueReferences, nValueReferences, "valueReferences")?,
                input(values, nValues, "values")?,
            )
        })
    }
}

pub unsafe fn fmi3GetFloat64<M: Fmu>(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: passed on unchanged.
    unsafe {
        get_values(
            instance,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            Instance3::<M>::get_float64,
        )
    }
}

pub unsafe fn fmi3SetFloat64<M: Fmu>(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: passed on unchanged.
    unsafe {
        set_values(
            instance,
            Call3::SetFloat,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            Instance3::<M>::set_float64,
        )
    }
}

pub unsafe fn fmi3GetInt32<M: Fmu>(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: passed on unchanged.
    unsafe {
        get_values(
            instance,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            |inst: &Instance3<M>, vrs, out| inst.inner().get_integer(vrs, out),
        )
    }
}

pub unsafe fn fmi3SetInt32<M: Fmu>(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: passed on unchanged.
    unsafe {
        set_values(
            instance,
            Call3::SetDiscrete,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            |inst: &mut Instance3<M>, vrs, values| inst.inner_mut().set_integer(vrs, values),
        )
    }
}

/// A getter or setter of a type the model has no variables of: any value reference is refused.
unsafe fn absent_type<M: Fmu>(
    instance: fmi3Instance,
    call: Call3,
    type_name: &str,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
) -> fmi3Status {
    // SAFETY: `valueReferences` is valid for its length (the importer's contract); the values are not touched.
    unsafe {
        with_instance::<M>(instance, call, |inst| {
            inst.inner().no_variables_of_type(
                type_name,
                input(valueReferences, nValueReferences, "valueReferences")?,
            )
        })
    }
}

/// The getters and setters of the types the runtime's models have no variables of.
macro_rules! absent_types {
    ($($get:ident, $set:ident, $ty:ty, $name:literal;)*) => {$(
        pub unsafe fn $get<M: Fmu>(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            _values: *mut $ty,
            _nValues: usize,
        ) -> fmi3Status {
            // SAFETY: passed on unchanged.
            unsafe { absent_type::<M>(instance, Call3::Get, $name, valueReferences, nValueReferences) }
        }

        pub unsafe fn $set<M: Fmu>(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            _values: *const $ty,
            _nValues: usize,
        ) -> fmi3Status {
            // SAFETY: passed on unchanged.
            unsafe {
                absent_type::<M>(instance, Call3::SetDiscrete, $name, valueReferences, nValueReferences)
            }
        }
    )*};
}

absent_types! {
    fmi3GetFloat32, fmi3SetFloat32, fmi3Float32, "Float32";
    fmi3GetInt8, fmi3SetInt8, fmi3Int8, "Int8";
    fmi3GetUInt8, fmi3SetUInt8, fmi3UInt8, "UInt8";
    fmi3GetInt16, fmi3SetInt16, fmi3Int16, "Int16";
    fmi3GetUInt16, fmi3SetUInt16, fmi3UInt16, "UInt16";
    fmi3GetUInt32, fmi3SetUInt32, fmi3UInt32, "UInt32";
    fmi3GetInt64, fmi3SetInt64, fmi3Int64, "Int64";
    fmi3GetUInt64, fmi3SetUInt64, fmi3UInt64, "UInt64";
    fmi3GetBoolean, fmi3SetBoolean, fmi3Boolean, "Boolean";
    fmi3GetString, fmi3SetString, fmi3String, "String";
}

pub unsafe fn fmi3GetBinary<M: Fmu>(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *mut usize,
    _values: *mut fmi3Binary,
    _nValues: usize,
) -> fmi3Status {
    // SAFETY: passed on unchanged.
    unsafe {
        absent_type::<M>(
            instance,
            Call3::Get,
            "Binary",
            valueReferences,
            nValueReferences,
        )
    }
}

pub unsafe fn fmi3SetBinary<M: Fmu>(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *const usize,
    _values: *const fmi3Binary,
    _nValues: usize,
) -> fmi3Status {
    // SAFETY: passed on unchanged.
    unsafe {
        absent_type::<M>(
            instance,
            Call3::SetDiscrete,
            "Binary",
            valueReferences,
            nValueReferences,
        )
    }
}

// ---- Variable dependencies, Configuration Mode, clocks: not offered ----

/// The refusal of a function the FMU does not offer.
unsafe fn not_offered<M: Fmu>(instance: fmi3Instance, call: Call3, why: &str) -> fmi3Status {
    // SAFETY: `instance` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance::<M>(instance, call, |_| Err(Problem::error(why.to_owned()))) }
}

const NO_DEPENDENCIES: &str =
    "not provided (providesPerElementDependencies = false): modelDescription.xml's ModelStructure lists them";
const NO_CLOCKS: &str = "the FMU has no clocks";

/// The functions of what the FMU does not offer: each refuses with `why`, after the state machine's check.
macro_rules! not_offered {
    ($($name:ident($($arg:ident: $ty:ty),*) => $call:ident, $why:expr;)*) => {$(
        pub unsafe fn $name<M: Fmu>(instance: fmi3Instance, $($arg: $ty),*) -> fmi3Status {
            // SAFETY: passed on unchanged.
            unsafe { not_offered::<M>(instance, Call3::$call, $why) }
        }
    )*};
}

not_offered! {
    fmi3GetNumberOfVariableDependencies(_valueReference: fmi3ValueReference, _nDependencies: *mut usize) => GetNumberOfVariableDependencies, NO_DEPENDENCIES;
    fmi3GetVariableDependencies(_dependent: fmi3ValueReference, _elementIndicesOfDependent: *mut usize, _independents: *mut fmi3ValueReference, _elementIndicesOfIndependents: *mut usize, _dependencyKinds: *mut fmi3DependencyKind, _nDependencies: usize) => GetVariableDependencies, NO_DEPENDENCIES;
    fmi3EnterConfigurationMode() => EnterConfigurationMode, "the FMU has no structural parameters, so no Configuration Mode";
    fmi3ExitConfigurationMode() => ExitConfigurationMode, "the FMU has no Configuration Mode";
    fmi3GetClock(_valueReferences: *const fmi3ValueReference, _nValueReferences: usize, _values: *mut fmi3Clock) => Clock, NO_CLOCKS;
    fmi3SetClock(_valueReferences: *const fmi3ValueReference, _nValueReferences: usize, _values: *const fmi3Clock) => Clock, NO_CLOCKS;
    fmi3GetIntervalDecimal(_valueReferences: *const fmi3ValueReference, _nValueReferences: usize, _intervals: *mut fmi3Float64, _qualifiers: *mut fmi3IntervalQualifier) => Clock, NO_CLOCKS;
    fmi3GetIntervalFraction(_valueReferences: *const fmi3ValueReference, _nValueReferences: usize, _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64, _qualifiers: *mut fmi3IntervalQualifier) => Clock, NO_CLOCKS;
    fmi3GetShiftDecimal(_valueReferences: *const fmi3ValueReference, _nValueReferences: usize, _shifts: *mut fmi3Float64) => Clock, NO_CLOCKS;
    fmi3GetShiftFraction(_valueReferences: *const fmi3ValueReference, _nValueReferences: usize, _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64) => Clock, NO_CLOCKS;
    fmi3SetIntervalDecimal(_valueReferences: *const fmi3ValueReference, _nValueReferences: usize, _intervals: *const fmi3Float64) => Clock, NO_CLOCKS;
    fmi3SetIntervalFraction(_valueReferences: *const fmi3ValueReference, _nValueReferences: usize, _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64) => Clock, NO_CLOCKS;
    fmi3SetShiftDecimal(_valueReferences: *const fmi3ValueReference, _nValueReferences: usize, _shifts: *const fmi3Float64) => Clock, NO_CLOCKS;
    fmi3SetShiftFraction(_valueReferences: *const fmi3ValueReference, _nValueReferences: usize, _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64) => Clock, NO_CLOCKS;
    fmi3ActivateModelPartition(_clockReference: fmi3ValueReference, _activationTime: fmi3Float64) => ActivateModelPartition, "Scheduled Execution is not offered";
}

// ---- FMU states (FMI 3.0 §2.3.6), in the runtime's self-checking envelope ----

pub unsafe fn fmi3GetFMUState<M: Fmu>(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: `FMUState` points to one writable handle slot (the importer's contract).
    unsafe {
        with_instance::<M>(instance, Call3::GetFMUState, |inst| {
            store(FMUState, inst.inner().save_state_with(inst.options()))
        })
    }
}

pub unsafe fn fmi3SetFMUState<M: Fmu>(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    // SAFETY: `FMUState` is a handle of ours (the importer's contract; checked by its tag).
    unsafe {
        with_instance::<M>(instance, Call3::SetFMUState, |inst| {
            let options = inst.options();
            inst.inner_mut()
                .restore_state_with(&handle::<M>(FMUState)?.saved, options)
        })
    }
}

pub unsafe fn fmi3FreeFMUState<M: Fmu>(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: `FMUState` is NULL or points to a handle slot (the importer's contract).
    unsafe { with_instance::<M>(instance, Call3::FreeFMUState, |_| free_state::<M>(FMUState)) }
}

pub unsafe fn fmi3SerializedFMUStateSize<M: Fmu>(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    // SAFETY: `FMUState` is a handle of ours and `size` one writable usize (the importer's contract).
    unsafe {
        with_instance::<M>(instance, Call3::SerializedFMUStateSize, |_| {
            serialized_size::<M>(FMUState, size)
        })
    }
}

pub unsafe fn fmi3SerializeFMUState<M: Fmu>(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: `FMUState` is a handle of ours and `serializedState` valid for `size` bytes (the importer's contract).
    unsafe {
        with_instance::<M>(instance, Call3::SerializeFMUState, |_| {
            serialize::<M>(
                FMUState,
                serializedState,
                size,
                "fmi3SerializedFMUStateSize",
            )
        })
    }
}

pub unsafe fn fmi3DeserializeFMUState<M: Fmu>(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: `serializedState` is valid for `size` bytes and `FMUState` one handle slot (the importer's contract).
    unsafe {
        with_instance::<M>(instance, Call3::DeserializeFMUState, |inst| {
            deserialize::<M>(serializedState, size, FMUState, |saved| {
                inst.inner().admits(saved, inst.options())
            })
        })
    }
}

// ---- Partial derivatives (FMI 3.0 §2.3.11) ----

/// The directional or the adjoint derivative: `seed` has as many elements as `n_seed_of` the unknowns and knowns
/// says, `sensitivity` as many as `n_sensitivity_of`.
unsafe fn partial_derivatives<M: Fmu>(
    instance: fmi3Instance,
    call: Call3,
    (unknowns, nUnknowns): (*const fmi3ValueReference, usize),
    (knowns, nKnowns): (*const fmi3ValueReference, usize),
    (seed, nSeed, n_seed): (*const fmi3Float64, usize, usize),
    (sensitivity, nSensitivity, n_sensitivity): (*mut fmi3Float64, usize, usize),
    derivative: impl FnOnce(&Instance3<M>, &[u32], &[u32], &[f64], &mut [f64]) -> Result<(), Problem>,
) -> fmi3Status {
    // SAFETY: the four arrays are valid for their lengths (the importer's contract).
    unsafe {
        with_instance::<M>(instance, call, |inst| {
            check_values(n_seed, nSeed)?;
            check_values(n_sensitivity, nSensitivity)?;
            derivative(
                inst,
                input(unknowns, nUnknowns, "unknowns")?,
                input(knowns, nKnowns, "knowns")?,
                input(seed, nSeed, "seed")?,
                output(sensitivity, nSensitivity, "sensitivity")?,
            )
        })
    }
}

pub unsafe fn fmi3GetDirectionalDerivative<M: Fmu>(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    // SAFETY: passed on unchanged; the seed is per known, the sensitivity per unknown.
    unsafe {
        partial_derivatives(
            instance,
            Call3::GetDirectionalDerivative,
            (unknowns, nUnknowns),
            (knowns, nKnowns),
            (seed, nSeed, nKnowns),
            (sensitivity, nSensitivity, nUnknowns),
            |inst: &Instance3<M>, u, k, s, out| inst.inner().directional_derivative(u, k, s, out),
        )
    }
}

pub unsafe fn fmi3GetAdjointDerivative<M: Fmu>(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    // SAFETY: passed on unchanged; the seed is per unknown, the sensitivity per known.
    unsafe {
        partial_derivatives(
            instance,
            Call3::GetAdjointDerivative,
            (unknowns, nUnknowns),
            (knowns, nKnowns),
            (seed, nSeed, nUnknowns),
            (sensitivity, nSensitivity, nKnowns),
            Instance3::<M>::adjoint_derivative,
        )
    }
}

// ---- Event Mode (FMI 3.0 §3.2.2, §4.2.2) ----

pub unsafe fn fmi3EvaluateDiscreteStates<M: Fmu>(instance: fmi3Instance) -> fmi3Status {
    // Without clocks there is nothing to evaluate before fmi3UpdateDiscreteStates.
    // SAFETY: `instance` is NULL or an instance of ours (the importer's contract).
    unsafe { with_instance::<M>(instance, Call3::EvaluateDiscreteStates, |_| Ok(())) }
}

pub unsafe fn fmi3UpdateDiscreteStates<M: Fmu>(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: each output is NULL or valid for one element (the importer's contract).
    unsafe {
        with_instance::<M>(instance, Call3::UpdateDiscreteStates, |inst| {
            let terminate = inst.update_discrete_states()?;
            // One update settles the event: the region change moves no continuous state and no nominal, and
            // the model has no time events.
            put(discreteStatesNeedUpdate, false);
            put(terminateSimulation, terminate);
            put(nominalsOfContinuousStatesChanged, false);
            put(valuesOfContinuousStatesChanged, false);
            put(nextEventTimeDefined, false);
            put(nextEventTime, 0.0);
            Ok(())
        })
    }
}

// ---- Model Exchange (FMI 3.0 §3.2) ----

pub unsafe fn fmi3EnterContinuousTimeMode<M: Fmu>(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: `instance` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance::<M>(instance, Call3::EnterContinuousTimeMode, |inst| {
            inst.inner_mut().enter_continuous_time_mode()
        })
    }
}

pub unsafe fn fmi3CompletedIntegratorStep<M: Fmu>(
    instance: fmi3Instance,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    // SAFETY: both outputs are valid for one element (the importer's contract).
    unsafe {
        with_instance::<M>(instance, Call3::CompletedIntegratorStep, |inst| {
            let (enter, terminate) = (
                output(enterEventMode, 1, "enterEventMode")?,
                output(terminateSimulation, 1, "terminateSimulation")?,
            );
            // The model has no step events.
            enter[0] = false;
            terminate[0] = inst.inner_mut().completed_integrator_step()?;
            Ok(())
        })
    }
}

pub unsafe fn fmi3SetTime<M: Fmu>(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    // SAFETY: `instance` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance::<M>(instance, Call3::SetTime, |inst| {
            inst.inner_mut().set_time(time)
        })
    }
}

pub unsafe fn fmi3SetContinuousStates<M: Fmu>(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: the array is valid for its length (the importer's contract).
    unsafe {
        with_instance::<M>(instance, Call3::SetContinuousStates, |inst| {
            inst.inner_mut().set_continuous_states(input(
                continuousStates,
                nContinuousStates,
                "continuousStates",
            )?)
        })
    }
}

/// One of Model Exchange's arrays (`n` elements at `values`, the argument `what`), filled by `fill`.
unsafe fn model_array<M: Fmu>(
    instance: fmi3Instance,
    call: Call3,
    values: *mut fmi3Float64,
    n: usize,
    what: &str,
    fill: impl FnOnce(&mut Instance<M>, &mut [f64]) -> Result<(), Problem>,
) -> fmi3Status {
    // SAFETY: the array is valid for its length (the importer's contract).
    unsafe {
        with_instance::<M>(instance, call, |inst| {
            fill(inst.inner_mut(), output(values, n, what)?)
        })
    }
}

pub unsafe fn fmi3GetContinuousStateDerivatives<M: Fmu>(
    instance: fmi3Instance,
    derivatives: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: passed on unchanged.
    unsafe {
        model_array::<M>(
            instance,
            Call3::GetContinuousStateDerivatives,
            derivatives,
            nContinuousStates,
            "derivatives",
            |inst, out| inst.get_derivatives(out),
        )
    }
}

pub unsafe fn fmi3GetEventIndicators<M: Fmu>(
    instance: fmi3Instance,
    eventIndicators: *mut fmi3Float64,
    nEventIndicators: usize,
) -> fmi3Status {
    // SAFETY: passed on unchanged.
    unsafe {
        model_array::<M>(
            instance,
            Call3::GetEventIndicators,
            eventIndicators,
            nEventIndicators,
            "eventIndicators",
            |inst, out| inst.get_event_indicators(out),
        )
    }
}

pub unsafe fn fmi3GetContinuousStates<M: Fmu>(
    instance: fmi3Instance,
    continuousStates: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: passed on unchanged.
    unsafe {
        model_array::<M>(
            instance,
            Call3::GetContinuousStates,
            continuousStates,
            nContinuousStates,
            "continuousStates",
            |inst, out| inst.get_continuous_states(out),
        )
    }
}

pub unsafe fn fmi3GetNominalsOfContinuousStates<M: Fmu>(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: passed on unchanged.
    unsafe {
        model_array::<M>(
            instance,
            Call3::GetNominalsOfContinuousStates,
            nominals,
            nContinuousStates,
            "nominals",
            |inst, out| inst.get_nominals(out),
        )
    }
}

/// One of the counts (`value` into `*count`, the argument `what`).
unsafe fn count<M: Fmu>(
    instance: fmi3Instance,
    call: Call3,
    count: *mut usize,
    what: &str,
    value: usize,
) -> fmi3Status {
    // SAFETY: the output is valid for one element (the importer's contract).
    unsafe {
        with_instance::<M>(instance, call, |_| {
            output(count, 1, what)?[0] = value;
            Ok(())
        })
    }
}

pub unsafe fn fmi3GetNumberOfEventIndicators<M: Fmu>(
    instance: fmi3Instance,
    nEventIndicators: *mut usize,
) -> fmi3Status {
    // SAFETY: passed on unchanged.
    unsafe {
        count::<M>(
            instance,
            Call3::GetNumberOfEventIndicators,
            nEventIndicators,
            "nEventIndicators",
            M::DESCRIPTION.event_indicators,
        )
    }
}

pub unsafe fn fmi3GetNumberOfContinuousStates<M: Fmu>(
    instance: fmi3Instance,
    nContinuousStates: *mut usize,
) -> fmi3Status {
    // SAFETY: passed on unchanged.
    unsafe {
        count::<M>(
            instance,
            Call3::GetNumberOfContinuousStates,
            nContinuousStates,
            "nContinuousStates",
            M::DESCRIPTION.states,
        )
    }
}

// ---- Co-Simulation (FMI 3.0 §4.2) ----

pub unsafe fn fmi3EnterStepMode<M: Fmu>(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: `instance` is NULL or an instance of ours (the importer's contract).
    unsafe {
        with_instance::<M>(instance, Call3::EnterStepMode, |inst| {
            inst.enter_step_mode();
            Ok(())
        })
    }
}

pub unsafe fn fmi3GetOutputDerivatives<M: Fmu>(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: the three arrays are valid for their lengths (the importer's contract).
    unsafe {
        with_instance::<M>(instance, Call3::GetOutputDerivatives, |inst| {
            check_values(nValueReferences, nValues)?;
            inst.inner().get_output_derivatives(
                input(valueReferences, nValueReferences, "valueReferences")?,
                input(orders, nValueReferences, "orders")?,
                output(values, nValues, "values")?,
            )
        })
    }
}

/// Tells the importer's intermediate-update callback, if any, that the step reached an event at `t` (where the
/// integrator restarted: an internal step finished there); returns whether it asks the step to return there. The
/// outputs are those of communication points, so intermediate values are neither offered nor taken.
fn intermediate_update(
    callback: fmi3IntermediateUpdateCallback,
    environment: fmi3InstanceEnvironment,
    t: f64,
    can_return_early: bool,
) -> bool {
    let Some(callback) = callback else {
        return false;
    };
    let (mut requested, mut at) = (false, t);
    // SAFETY: the importer's callback with its own environment, as fmi3InstantiateCoSimulation received them;
    // the two outputs live for the call.
    unsafe {
        callback(
            environment,
            t,
            false,
            false,
            true,
            can_return_early,
            &mut requested,
            &mut at,
        )
    };
    // A requested return time later than the event is allowed to be met at the event (FMI 3.0 §4.2.2: "may
    // integrate up to"); one earlier cannot be, since the step has passed it.
    requested
}

pub unsafe fn fmi3DoStep<M: Fmu>(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: the four outputs are valid for one element each (the importer's contract).
    unsafe {
        with_fmu::<M>(instance, Call3::DoStep, |fmu| {
            let event = output(eventHandlingNeeded, 1, "eventHandlingNeeded")?;
            let terminate = output(terminateSimulation, 1, "terminateSimulation")?;
            let early = output(earlyReturn, 1, "earlyReturn")?;
            let last = output(lastSuccessfulTime, 1, "lastSuccessfulTime")?;
            let (tc, h) = (currentCommunicationPoint, communicationStepSize);
            let (callback, environment) = (fmu.intermediate_update, fmu.environment);
            let can_return_early = fmu.instance.early_return_allowed();
            let ask = |t: f64| intermediate_update(callback, environment, t, can_return_early);
            match fmu.instance.do_step(tc, h, ask) {
                Ok(report) => {
                    event[0] = report.event_handling_needed;
                    terminate[0] = false;
                    early[0] = report.early_return;
                    last[0] = report.last_successful_time;
                    Ok(())
                }
                Err(problem) => {
                    // A discarded step cannot be continued; the outputs hold the last valid state.
                    event[0] = false;
                    terminate[0] = problem.status == Status::Discard;
                    early[0] = false;
                    last[0] = fmu.instance.inner().model().time();
                    Err(problem)
                }
            }
        })
    }
}

/// Exports every FMI 3.0 function, unmangled, for the model type `$model`: one invocation per FMU crate, at its
/// root, beside [`export_fmi2!`](crate::export_fmi2). Each export is checked at compile time against its type in
/// the official headers (through fmi-sys).
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        #[no_mangle]
        pub extern "C" fn fmi3GetVersion() -> *const ::std::ffi::c_char {
            $crate::fmi3::fmi3GetVersion()
        }
        $crate::__exports! { fmi3_exports, Fmi3Model, sys3, fmi3; $model;
            fmi3SetDebugLogging, fmi3SetDebugLoggingTYPE (instance: fmi3Instance, loggingOn: fmi3Boolean, nCategories: usize, categories: *const fmi3String) -> fmi3Status;
            fmi3InstantiateModelExchange, fmi3InstantiateModelExchangeTYPE (instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean, loggingOn: fmi3Boolean, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback) -> fmi3Instance;
            fmi3InstantiateCoSimulation, fmi3InstantiateCoSimulationTYPE (instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean, loggingOn: fmi3Boolean, eventModeUsed: fmi3Boolean, earlyReturnAllowed: fmi3Boolean, requiredIntermediateVariables: *const fmi3ValueReference, nRequiredIntermediateVariables: usize, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback, intermediateUpdate: fmi3IntermediateUpdateCallback) -> fmi3Instance;
            fmi3InstantiateScheduledExecution, fmi3InstantiateScheduledExecutionTYPE (instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean, loggingOn: fmi3Boolean, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback, clockUpdate: fmi3ClockUpdateCallback, lockPreemption: fmi3LockPreemptionCallback, unlockPreemption: fmi3UnlockPreemptionCallback) -> fmi3Instance;
            fmi3FreeInstance, fmi3FreeInstanceTYPE (instance: fmi3Instance) -> ();
            fmi3EnterInitializationMode, fmi3EnterInitializationModeTYPE (instance: fmi3Instance, toleranceDefined: fmi3Boolean, tolerance: fmi3Float64, startTime: fmi3Float64, stopTimeDefined: fmi3Boolean, stopTime: fmi3Float64) -> fmi3Status;
            fmi3ExitInitializationMode, fmi3ExitInitializationModeTYPE (instance: fmi3Instance) -> fmi3Status;
            fmi3EnterEventMode, fmi3EnterEventModeTYPE (instance: fmi3Instance) -> fmi3Status;
            fmi3Terminate, fmi3TerminateTYPE (instance: fmi3Instance) -> fmi3Status;
            fmi3Reset, fmi3ResetTYPE (instance: fmi3Instance) -> fmi3Status;
            fmi3GetFloat32, fmi3GetFloat32TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Float32, nValues: usize) -> fmi3Status;
            fmi3GetFloat64, fmi3GetFloat64TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Float64, nValues: usize) -> fmi3Status;
            fmi3GetInt8, fmi3GetInt8TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int8, nValues: usize) -> fmi3Status;
            fmi3GetUInt8, fmi3GetUInt8TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt8, nValues: usize) -> fmi3Status;
            fmi3GetInt16, fmi3GetInt16TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int16, nValues: usize) -> fmi3Status;
            fmi3GetUInt16, fmi3GetUInt16TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt16, nValues: usize) -> fmi3Status;
            fmi3GetInt32, fmi3GetInt32TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int32, nValues: usize) -> fmi3Status;
            fmi3GetUInt32, fmi3GetUInt32TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt32, nValues: usize) -> fmi3Status;
            fmi3GetInt64, fmi3GetInt64TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int64, nValues: usize) -> fmi3Status;
            fmi3GetUInt64, fmi3GetUInt64TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt64, nValues: usize) -> fmi3Status;
            fmi3GetBoolean, fmi3GetBooleanTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Boolean, nValues: usize) -> fmi3Status;
            fmi3GetString, fmi3GetStringTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3String, nValues: usize) -> fmi3Status;
            fmi3GetBinary, fmi3GetBinaryTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, valueSizes: *mut usize, values: *mut fmi3Binary, nValues: usize) -> fmi3Status;
            fmi3GetClock, fmi3GetClockTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Clock) -> fmi3Status;
            fmi3SetFloat32, fmi3SetFloat32TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Float32, nValues: usize) -> fmi3Status;
            fmi3SetFloat64, fmi3SetFloat64TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Float64, nValues: usize) -> fmi3Status;
            fmi3SetInt8, fmi3SetInt8TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int8, nValues: usize) -> fmi3Status;
            fmi3SetUInt8, fmi3SetUInt8TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt8, nValues: usize) -> fmi3Status;
            fmi3SetInt16, fmi3SetInt16TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int16, nValues: usize) -> fmi3Status;
            fmi3SetUInt16, fmi3SetUInt16TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt16, nValues: usize) -> fmi3Status;
            fmi3SetInt32, fmi3SetInt32TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int32, nValues: usize) -> fmi3Status;
            fmi3SetUInt32, fmi3SetUInt32TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt32, nValues: usize) -> fmi3Status;
            fmi3SetInt64, fmi3SetInt64TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int64, nValues: usize) -> fmi3Status;
            fmi3SetUInt64, fmi3SetUInt64TYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt64, nValues: usize) -> fmi3Status;
            fmi3SetBoolean, fmi3SetBooleanTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Boolean, nValues: usize) -> fmi3Status;
            fmi3SetString, fmi3SetStringTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3String, nValues: usize) -> fmi3Status;
            fmi3SetBinary, fmi3SetBinaryTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, valueSizes: *const usize, values: *const fmi3Binary, nValues: usize) -> fmi3Status;
            fmi3SetClock, fmi3SetClockTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Clock) -> fmi3Status;
            fmi3GetNumberOfVariableDependencies, fmi3GetNumberOfVariableDependenciesTYPE (instance: fmi3Instance, valueReference: fmi3ValueReference, nDependencies: *mut usize) -> fmi3Status;
            fmi3GetVariableDependencies, fmi3GetVariableDependenciesTYPE (instance: fmi3Instance, dependent: fmi3ValueReference, elementIndicesOfDependent: *mut usize, independents: *mut fmi3ValueReference, elementIndicesOfIndependents: *mut usize, dependencyKinds: *mut fmi3DependencyKind, nDependencies: usize) -> fmi3Status;
            fmi3GetFMUState, fmi3GetFMUStateTYPE (instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status;
            fmi3SetFMUState, fmi3SetFMUStateTYPE (instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status;
            fmi3FreeFMUState, fmi3FreeFMUStateTYPE (instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status;
            fmi3SerializedFMUStateSize, fmi3SerializedFMUStateSizeTYPE (instance: fmi3Instance, FMUState: fmi3FMUState, size: *mut usize) -> fmi3Status;
            fmi3SerializeFMUState, fmi3SerializeFMUStateTYPE (instance: fmi3Instance, FMUState: fmi3FMUState, serializedState: *mut fmi3Byte, size: usize) -> fmi3Status;
            fmi3DeserializeFMUState, fmi3DeserializeFMUStateTYPE (instance: fmi3Instance, serializedState: *const fmi3Byte, size: usize, FMUState: *mut fmi3FMUState) -> fmi3Status;
            fmi3GetDirectionalDerivative, fmi3GetDirectionalDerivativeTYPE (instance: fmi3Instance, unknowns: *const fmi3ValueReference, nUnknowns: usize, knowns: *const fmi3ValueReference, nKnowns: usize, seed: *const fmi3Float64, nSeed: usize, sensitivity: *mut fmi3Float64, nSensitivity: usize) -> fmi3Status;
            fmi3GetAdjointDerivative, fmi3GetAdjointDerivativeTYPE (instance: fmi3Instance, unknowns: *const fmi3ValueReference, nUnknowns: usize, knowns: *const fmi3ValueReference, nKnowns: usize, seed: *const fmi3Float64, nSeed: usize, sensitivity: *mut fmi3Float64, nSensitivity: usize) -> fmi3Status;
            fmi3EnterConfigurationMode, fmi3EnterConfigurationModeTYPE (instance: fmi3Instance) -> fmi3Status;
            fmi3ExitConfigurationMode, fmi3ExitConfigurationModeTYPE (instance: fmi3Instance) -> fmi3Status;
            fmi3GetIntervalDecimal, fmi3GetIntervalDecimalTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status;
            fmi3GetIntervalFraction, fmi3GetIntervalFractionTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status;
            fmi3GetShiftDecimal, fmi3GetShiftDecimalTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *mut fmi3Float64) -> fmi3Status;
            fmi3GetShiftFraction, fmi3GetShiftFractionTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64) -> fmi3Status;
            fmi3SetIntervalDecimal, fmi3SetIntervalDecimalTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *const fmi3Float64) -> fmi3Status;
            fmi3SetIntervalFraction, fmi3SetIntervalFractionTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status;
            fmi3SetShiftDecimal, fmi3SetShiftDecimalTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *const fmi3Float64) -> fmi3Status;
            fmi3SetShiftFraction, fmi3SetShiftFractionTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status;
            fmi3EvaluateDiscreteStates, fmi3EvaluateDiscreteStatesTYPE (instance: fmi3Instance) -> fmi3Status;
            fmi3UpdateDiscreteStates, fmi3UpdateDiscreteStatesTYPE (instance: fmi3Instance, discreteStatesNeedUpdate: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean, nominalsOfContinuousStatesChanged: *mut fmi3Boolean, valuesOfContinuousStatesChanged: *mut fmi3Boolean, nextEventTimeDefined: *mut fmi3Boolean, nextEventTime: *mut fmi3Float64) -> fmi3Status;
            fmi3EnterContinuousTimeMode, fmi3EnterContinuousTimeModeTYPE (instance: fmi3Instance) -> fmi3Status;
            fmi3CompletedIntegratorStep, fmi3CompletedIntegratorStepTYPE (instance: fmi3Instance, noSetFMUStatePriorToCurrentPoint: fmi3Boolean, enterEventMode: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean) -> fmi3Status;
            fmi3SetTime, fmi3SetTimeTYPE (instance: fmi3Instance, time: fmi3Float64) -> fmi3Status;
            fmi3SetContinuousStates, fmi3SetContinuousStatesTYPE (instance: fmi3Instance, continuousStates: *const fmi3Float64, nContinuousStates: usize) -> fmi3Status;
            fmi3GetContinuousStateDerivatives, fmi3GetContinuousStateDerivativesTYPE (instance: fmi3Instance, derivatives: *mut fmi3Float64, nContinuousStates: usize) -> fmi3Status;
            fmi3GetEventIndicators, fmi3GetEventIndicatorsTYPE (instance: fmi3Instance, eventIndicators: *mut fmi3Float64, nEventIndicators: usize) -> fmi3Status;
            fmi3GetContinuousStates, fmi3GetContinuousStatesTYPE (instance: fmi3Instance, continuousStates: *mut fmi3Float64, nContinuousStates: usize) -> fmi3Status;
            fmi3GetNominalsOfContinuousStates, fmi3GetNominalsOfContinuousStatesTYPE (instance: fmi3Instance, nominals: *mut fmi3Float64, nContinuousStates: usize) -> fmi3Status;
            fmi3GetNumberOfEventIndicators, fmi3GetNumberOfEventIndicatorsTYPE (instance: fmi3Instance, nEventIndicators: *mut usize) -> fmi3Status;
            fmi3GetNumberOfContinuousStates, fmi3GetNumberOfContinuousStatesTYPE (instance: fmi3Instance, nContinuousStates: *mut usize) -> fmi3Status;
            fmi3EnterStepMode, fmi3EnterStepModeTYPE (instance: fmi3Instance) -> fmi3Status;
            fmi3GetOutputDerivatives, fmi3GetOutputDerivativesTYPE (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, orders: *const fmi3Int32, values: *mut fmi3Float64, nValues: usize) -> fmi3Status;
            fmi3DoStep, fmi3DoStepTYPE (instance: fmi3Instance, currentCommunicationPoint: fmi3Float64, communicationStepSize: fmi3Float64, noSetFMUStatePriorToCurrentPoint: fmi3Boolean, eventHandlingNeeded: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean, earlyReturn: *mut fmi3Boolean, lastSuccessfulTime: *mut fmi3Float64) -> fmi3Status;
            fmi3ActivateModelPartition, fmi3ActivateModelPartitionTYPE (instance: fmi3Instance, clockReference: fmi3ValueReference, activationTime: fmi3Float64) -> fmi3Status;
        }
    };
}

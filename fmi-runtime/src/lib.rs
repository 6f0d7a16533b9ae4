//! The generic part of an FMI 2.0 and FMI 3.0 FMU in Rust: everything an FMU needs that is not its model.
//!
//! - [`Model`]: the model side, as one trait (FMI-version-agnostic), implemented once per FMU.
//! - [`fmi2`] and [`export_fmi2!`]: the FMI 2.0 C ABI, exported by one macro invocation per FMU crate.
//! - [`fmi3`] and [`export_fmi3!`]: the FMI 3.0 C ABI beside it, over the same model, with [`instance3`]'s
//!   state machine.
//! - [`Instance`]: one instance in safe Rust, with the state machines of [`state_machine`].
//! - [`logger`], [`envelope`] (serialized FMU states) and [`persist`] (their body), [`resource`] (resource URIs),
//!   [`problem`], [`values`] (what may be set when).
//! - [`description`]: what an FMU declares beside its XML, and what the runtime reads of both.
//! - `codegen` (feature `build`): modelDescription.xml and the declaration to Rust and to the FMI 3.0
//!   description, for the FMU crate's `build.rs`.

#[cfg(feature = "ffi")]
pub mod envelope;
#[cfg(feature = "ffi")]
mod ffi;
#[cfg(feature = "ffi")]
pub mod fmi2;
#[cfg(feature = "ffi")]
pub mod fmi3;
#[cfg(feature = "ffi")]
pub mod instance;
#[cfg(feature = "ffi")]
pub mod instance3;
#[cfg(feature = "ffi")]
pub mod logger;
#[cfg(feature = "ffi")]
pub mod model;
#[cfg(feature = "ffi")]
pub mod persist;
#[cfg(feature = "ffi")]
pub mod problem;
#[cfg(feature = "ffi")]
pub mod resource;
#[cfg(feature = "ffi")]
pub mod saved;
#[cfg(feature = "ffi")]
pub mod state_machine;
#[cfg(feature = "ffi")]
pub mod values;

#[cfg(feature = "build")]
pub mod codegen;
pub mod description;

pub use description::{Declaration, Description, Fmi3, Structure};

/// The C types of the FMI 2.0 headers, for the exports [`export_fmi2!`] writes.
#[cfg(feature = "ffi")]
pub use fmi_sys::fmi2 as sys;
/// The C types of the FMI 3.0 headers, for the exports [`export_fmi3!`] writes.
#[cfg(feature = "ffi")]
pub use fmi_sys::fmi3 as sys3;

#[cfg(feature = "ffi")]
pub use instance::{Dialect, EventOptions, Instance, Saved, Standard, StatusKind, TIME_TOLERANCE};
#[cfg(feature = "ffi")]
pub use logger::{Category, Logger};
#[cfg(feature = "ffi")]
pub use model::{CoSimulation, Experiment, Fmu, Log, Model, ModelExchange, NoLog, StepEnd};
#[cfg(feature = "ffi")]
pub use problem::{Problem, Status};
#[cfg(feature = "ffi")]
pub use state_machine::{FmuKind, ModelState};

/// Exports the FMI 2.0 and FMI 3.0 functions for the model type `$model` ([`export_fmi2!`] and
/// [`export_fmi3!`]); with `co_simulation_only`, also the empty `ModelExchange` of a model without it (the runtime
/// refuses to instantiate it for Model Exchange, so the trait's refusals are never reached).
///
/// The exports exist where the FMU crate's feature `exports` (on by default) is: every FMU crate declares it. Two
/// FMU crates' libraries cannot link into one binary with their exports (each has an `fmi2GetVersion`); the fuzz
/// targets link all of them without, and call the runtime's generic functions for each model.
#[cfg(feature = "ffi")]
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        #[cfg(feature = "exports")]
        $crate::export_fmi2!($model);
        #[cfg(feature = "exports")]
        $crate::export_fmi3!($model);
    };
    ($model:ty, co_simulation_only) => {
        impl $crate::ModelExchange for $model {}
        $crate::export_fmu!($model);
    };
}

/// The log categories every FMU of the runtime declares in `<LogCategories>`, in order (the names of
/// `logger::Category`).
pub const LOG_CATEGORIES: [&str; 7] = [
    "logEvents",
    "logStatusWarning",
    "logStatusDiscard",
    "logStatusError",
    "logStatusFatal",
    "logStatistics",
    "logAll",
];

/// Causality of a variable (FMI 2.0 §2.2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set by the importer before initialization.
    Parameter,
    /// Computed from parameters during initialization.
    CalculatedParameter,
    /// Set by the importer at communication points.
    Input,
    /// Computed by the FMU.
    Output,
    /// Computed by the FMU and not meant for connections (for example the state derivatives).
    Local,
}

/// Variability of a variable (FMI 2.0 §2.2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// Constant after initialization.
    Fixed,
    /// Changeable at event instants.
    Tunable,
    /// Changes only at events.
    Discrete,
    /// Changes continuously in time.
    Continuous,
}

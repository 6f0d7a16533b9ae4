//! A small Co-Simulation master for FMUs of FMI 2.0 and FMI 3.0 (mixed as they come, through the workspace's
//! importer `fmi-import`). It knows no particular model: it reads an OSP system structure
//! ([`System`]), instantiates its FMUs ([`Slave`]) and steps them at a fixed communication step ([`Master`]):
//!
//! - Jacobi (every FMU from the same inputs) or Gauss–Seidel (in order, each taking the outputs its predecessors
//!   just reached);
//! - inputs held over the step, or extrapolated from the output derivatives with `fmi2SetRealInputDerivatives`
//!   (FMI 3.0 has no input derivatives: its inputs are held);
//! - algebraic loops through direct feedthrough delayed by one step, as most masters do, or solved at each
//!   communication point with the FMUs' directional derivatives.
//!
//! The coupling of the caster wheel to its strut (docs/coupling.md in the workspace) is the worked example.

pub mod master;
pub mod slave;
pub mod system;

pub use master::{Algorithm, Master, Options, Probe};
pub use slave::Slave;
pub use system::System;

/// What can go wrong in a co-simulation.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// A bad system description or FMU, or a coupling the FMUs do not support.
    Config(String),
    /// An FMU function returned fmi2Error or fmi2Fatal.
    Fmi {
        /// The instance.
        instance: String,
        /// The function.
        function: &'static str,
        /// Its status.
        status: i64,
    },
    /// An FMU refused the step (fmi2Discard): its model left its domain.
    Discard {
        /// The instance.
        instance: String,
        /// The function.
        function: &'static str,
    },
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            Error::Config(what) => f.write_str(what),
            Error::Fmi {
                instance,
                function,
                status,
            } => write!(f, "{instance}: {function} returned status {status}"),
            Error::Discard { instance, function } => {
                write!(f, "{instance}: {function} returned fmi2Discard")
            }
        }
    }
}

impl std::error::Error for Error {}

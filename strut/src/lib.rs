//! A laterally flexible strut as an FMI 2.0 and FMI 3.0 Co-Simulation FMU: m_s y'' + c_s y' + k_s y = F_y, the
//! king pin's mount in the caster wheel's coupled examples (docs/coupling.md). The second FMU on the runtime, laid
//! out as the caster is:
//!
//! - [`physics`]: the oscillator and its exact step, which knows nothing of FMI;
//! - [`fmu`]: the variables, the declaration and the runtime's `Model` for it.

pub mod fmu;
pub mod physics;

pub use fmu::variables;
pub use fmu::Strut;
pub use physics::StrutParameters;

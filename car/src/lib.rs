//! The car of the car-trailer combination as an FMI 2.0 and FMI 3.0 FMU, Co-Simulation and Model Exchange: the
//! bicycle model at a constant forward speed with the paper's tyre on each axle ([`physics`]), steered by δ and
//! loaded at its hitch by a trailer, the CasterWheel FMU, which takes the hitch's motion as its carrier
//! (docs/car-trailer.md). The fourth FMU on the runtime, laid out as the others.
//!
//! - [`physics`]: the car's mechanics and its tyres, which know nothing of FMI;
//! - [`fmu`]: the variables, the declaration and the runtime's `Model`. Its tyres switch regions as the caster's
//!   do: a Co-Simulation step locates each crossing of either tyre's switching surfaces on DOP853's dense
//!   output and restarts there; Model Exchange offers the six surfaces as event indicators.

pub mod fmu;
/// The car's mechanics (the `car-physics` crate).
pub use car_physics as physics;

pub use fmu::variables;
pub use fmu::CarFmu;

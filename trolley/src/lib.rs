//! A trolley with two swivel casters as an FMI 2.0 and FMI 3.0 Co-Simulation FMU: the vehicle of the caster
//! wheel's two-caster example (docs/coupling.md, "The trolley"). The third FMU on the runtime, laid out as the
//! caster is; the casters are two instances of the CasterWheel FMU.
//!
//! A tug moves the drawbar eye H along X at a constant speed, or into a turn ([`physics::Tug`]). The trolley is
//! pinned at H: its one degree of freedom is its yaw θ, under the casters' loads at their king pins (the inputs)
//! and the lateral force of a fixed axle. Its outputs are each pin's motion, the six inputs of a caster. The pins'
//! accelerations contain θ'', which contains the loads: they are fed through, and with the casters (whose loads
//! contain their pins' accelerations) they close an algebraic loop.
//!
//! - [`physics`]: the body, the tug's path and the yaw about H, which know nothing of FMI;
//! - [`fmu`]: the variables, the declaration and the runtime's `Model`. Within a communication step the loads
//!   are held, or follow their input derivatives, and (θ, θ', x_H, y_H) move by classical RK4 in substeps of at
//!   most [`fmu::SUBSTEP`]: its error stays below the coupling's own, of order h or h² in the communication step
//!   h (the extrapolated schemes keep their second order down to 1.6e-8 rad at 1 ms against the monolithic
//!   model, docs/coupling.md).

pub mod fmu;
/// The trolley's mechanics (the `trolley-physics` crate).
pub use trolley_physics as physics;

pub use fmu::variables;
pub use fmu::Trolley;
pub use physics::{Body, Rig, Tug};

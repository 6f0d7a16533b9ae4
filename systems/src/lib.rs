//! Monolithic models of the coupled systems that the workspace's FMUs build, each derived independently of the
//! FMUs' own equations: the references their co-simulations are measured against (docs/coupling.md), and the
//! linear stability of their straight-line motion.
//!
//! - [`piecewise`]: what every such model is, a piecewise-smooth system (its regions, right-hand side and state
//!   scales), and what follows from that alone: the reference solution with every switching surface located,
//!   the straight line's linearisation and eigenvalues, and where a stability changes with a parameter;
//! - [`car_trailer`]: the car towing a single-axle trailer (Newton–Euler composition of the Car and CasterWheel
//!   equations against Lagrange's equations with the constant-speed constraint), and the textbook model of its
//!   σ → 0 limit;
//! - [`hopf`]: the paper's non-smooth Hopf normal form for any number of states and tyres;
//! - [`strut_caster`]: the caster on a laterally flexible strut (Lagrange's equations in (y, ψ));
//! - [`trolley_casters`]: a towed trolley with two casters (Lagrange's equations in (θ, ψ_1, ψ_2) against the
//!   Newton–Euler composition of the FMUs' equations), and the closed form of its delayed coupling loop.
//!
//! The crate knows nothing of FMI: the caster's physics comes from the `caster-wheel` library, the trolley's body
//! and the tug's path from the Trolley FMU's `physics` (its defaults are the FMU's start values).

pub mod car_trailer;
pub mod hopf;
pub mod piecewise;
pub mod strut_caster;
pub mod trolley_casters;

pub use piecewise::{stability_changes, PiecewiseSystem};

//! The byte form of the integrator, on the runtime's FMU-state encoding ([`fmi_runtime::persist`]).

use super::{DenseOutput, Dop853, Stats, Tolerances};
use fmi_runtime::persist_fields;

persist_fields!(Stats {
    rhs_evals,
    accepted,
    rejected
});

persist_fields!(Tolerances<const N: usize> { rtol, atol });

persist_fields!(DenseOutput<const N: usize> {
    t_old,
    h,
    t_end,
    y_old,
    coeffs
});

// Everything, so that a restored integrator takes the same steps as the one that was saved.
persist_fields!(Dop853<const N: usize> {
    t,
    y,
    f,
    h,
    tol,
    dense,
    stats,
    rk4_paused_for
});

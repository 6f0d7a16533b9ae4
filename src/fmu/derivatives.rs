//! The caster wheel's derivatives for the importer: the directional derivatives of the outputs and state
//! derivatives (from the analytic Jacobian, and in Initialization Mode by central differences in the
//! parameters) and the sensitivities behind the output derivatives of Co-Simulation.

use fmi_runtime::{ModelState, Problem};

use super::adapter::{resolve, CasterWheel};
use super::variables::*;
use crate::dynamics::{PSI, QL};
use crate::memory_simulation::MemorySimulation;
use tyre::memory::PatchLoads;

/// The position of a known of the continuous-time directional derivatives among (ψ, Ω, q_L, V, V_y, a_x, a_y, θ,
/// θ̇).
pub(super) fn known_index(var: RealVar) -> Option<usize> {
    state_index(var).or_else(|| input_index(var).map(|i| 3 + i))
}

/// ∂(unknown)/∂(ψ, Ω, q_L, V, V_y, a_x, a_y, θ, θ̇) at `src`: from the analytic Jacobian for the state derivatives,
/// the tyre's slopes for F, M and alpha, [`Dynamics::loads_partials`] for the loads. `None` for a variable that is
/// not an output, a state derivative or a calculated parameter.
pub(super) fn sensitivity(src: &ValueSource, u: RealVar) -> Option<[f64; 9]> {
    let dynamics = src.dynamics();
    let (region, carrier, x) = (src.region, &src.carrier, src.state);
    let mut row = [0.0; 9];
    let on_ql = |slope: f64| {
        let mut r = [0.0; 9];
        r[QL] = slope;
        r
    };
    match u {
        _ if derivative_index(u).is_some() => {
            let i = derivative_index(u)?;
            let jacobian = dynamics.jacobian_carried(region, carrier, x);
            for c in 0..3 {
                row[c] = jacobian[(i, c)];
            }
            for (k, column) in dynamics.d_rhs_d_carrier(x).iter().enumerate() {
                row[3 + k] = column[i];
            }
        }
        RealVar::psi | RealVar::Omega | RealVar::qL => row[state_index(u)?] = 1.0,
        RealVar::F => row = on_ql(dynamics.tyre_forces(region, x[QL]).dforce),
        RealVar::M => row = on_ql(dynamics.tyre_forces(region, x[QL]).dtorque),
        RealVar::alpha => {
            let q_over_sigma = x[QL] / src.params.sigma;
            row = on_ql(1.0 / (src.params.sigma * (1.0 + q_over_sigma * q_over_sigma)));
        }
        RealVar::F_x | RealVar::F_y | RealVar::T_z => {
            let (states, inputs) = dynamics.loads_partials(region, carrier, x);
            let i = [RealVar::F_x, RealVar::F_y, RealVar::T_z]
                .iter()
                .position(|v| *v == u)?;
            row[..3].copy_from_slice(&states[i]);
            row[3..].copy_from_slice(&inputs[i]);
        }
        RealVar::sliding_fraction => {
            let (q, q_crit) = (x[QL], src.params.q_crit());
            // min(|q_L|/q_crit, 1): flat beyond q_crit, and 0 at q_L = 0 as a central difference has it.
            if !src.lifted && q != 0.0 && q.abs() < q_crit {
                row = on_ql(q.signum() / q_crit);
            }
        }
        RealVar::loads_a_x => row[3 + 2] = 1.0,
        RealVar::loads_a_y => row[3 + 3] = 1.0,
        RealVar::dFx_da_x | RealVar::dFx_da_y | RealVar::dFy_da_x | RealVar::dFy_da_y => {
            let (i, j) = effective_mass_entry(u)?;
            row[PSI] = dynamics.acceleration_partials(x[PSI]).1[i][j];
        }
        RealVar::psi_rel => {
            row[PSI] = 1.0;
            row[3 + 4] = -1.0;
        }
        // m g − N, off: 0.
        RealVar::F_hz if src.settings.pitch.on => {
            let d = src.settings.pitch.axle_partials(&src.params, carrier, x);
            (row[PSI], row[1], row[3 + 2], row[3 + 3]) = (-d[0], -d[1], -d[2], -d[3]);
        }
        RealVar::F_hz => {}
        RealVar::q_crit | RealVar::muFz | RealVar::V_hopf_lower | RealVar::V_hopf_upper => {}
        // The shimmy monitors hold between the instants they change at: no instantaneous dependence.
        RealVar::psi_max
        | RealVar::t_psi_max
        | RealVar::psi_min
        | RealVar::t_psi_min
        | RealVar::shimmy_amplitude
        | RealVar::shimmy_period
        | RealVar::shimmy_growth => {}
        _ => return None,
    }
    Some(row)
}

/// The memory tyre's patch loads at ψ ± h, the step of its differences in ψ: its loads depend on the state only
/// through ψ (the trial loads at the perturbed pose, [`MemorySimulation::contact_at`]) and on no input at the
/// instant, so one pair serves every unknown of a call.
struct PatchDifferences {
    h: f64,
    plus: PatchLoads,
    minus: PatchLoads,
}

impl PatchDifferences {
    fn new(sim: &MemorySimulation, src: &ValueSource) -> PatchDifferences {
        let h = difference_step(src.state[PSI]);
        let at = |d: f64| {
            let mut x = *src.state;
            x[PSI] += d;
            sim.contact_at(&x)
        };
        PatchDifferences {
            h,
            plus: at(h),
            minus: at(-h),
        }
    }
}

/// The step of a central difference at `base`.
fn difference_step(base: f64) -> f64 {
    1e-6 * base.abs().max(1e-2)
}

/// ∂(unknown)/∂(ψ, Ω, q_L, V, V_y, a_x, a_y, θ, θ̇) with the memory tyre, by central differences (`patch`: its
/// loads at the perturbed ψ); there is no q_L (its column is 0).
fn memory_sensitivity(patch: &PatchDifferences, src: &ValueSource, u: RealVar) -> [f64; 9] {
    let loads = src.memory.expect("the memory tyre's values").loads;
    let mut row = [0.0; 9];
    for (j, entry) in row.iter_mut().enumerate() {
        if j == QL {
            continue;
        }
        let base = if j < 3 {
            src.state[j]
        } else {
            src.carrier.as_array()[j - 3]
        };
        let h = if j == PSI {
            patch.h
        } else {
            difference_step(base)
        };
        let at = |d: f64, loads: PatchLoads| {
            let (mut x, mut carrier) = (*src.state, src.carrier);
            if j < 3 {
                x[j] = base + d;
            } else {
                carrier = carrier.with_input(j - 3, base + d);
            }
            src.real_at(u, &x, carrier, loads)
        };
        let (plus, minus) = if j == PSI {
            (patch.plus, patch.minus)
        } else {
            (loads, loads)
        };
        *entry = (at(h, plus) - at(-h, minus)) / (2.0 * h);
    }
    row
}

/// ∂(unknown)/∂F_z by central differences: the model at the load (the load law's parameters), in the same
/// region, at a step of 1e-6 of the load.
pub(super) fn load_partial(src: &ValueSource, u: RealVar) -> f64 {
    if u.variability() == Variability::Discrete {
        return 0.0;
    }
    let f0 = src.load;
    let h = 1e-6 * f0.abs().max(1e-3 * src.settings.f_z0);
    let at = |value: f64| {
        let loaded = src.settings.resolved_at(value);
        ValueSource {
            params: loaded.params,
            lifted: loaded.lifted,
            load: value,
            ..*src
        }
        .real(u)
    };
    (at(f0 + h) - at(f0 - h)) / (2.0 * h)
}

impl CasterWheel {
    /// dv_unknown = (∂unknowns/∂knowns) dv_known. With respect to the states ψ, Ω, q_L and the input V from the
    /// analytic Jacobian; in Initialization Mode also with respect to the parameters (FMI 2.0 §2.1.9: there the
    /// knowns are the inputs and the initial="exact" variables), by central differences of the model's own
    /// formulas at a step of 1e-6 of the parameter (about 1e-10 relative).
    pub(super) fn directional(
        &self,
        state: ModelState,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), Problem> {
        // Resolved lazily, without collecting: masters call this at every communication point.
        let knowns = resolve(knowns, RealVar::from_vr, "Real")?;
        let unknowns = resolve(unknowns, RealVar::from_vr, "Real")?;
        let initializing = state == ModelState::InitializationMode;
        for k in knowns.clone() {
            if k == RealVar::F_z && self.phase.memory().is_some() {
                return Err(Problem::error(
                    "F_z refused as a known: with tyre_input = 2 the loads are not differentiable in the load (a \
                     lighter load takes the sliding bristles down with their limit, a heavier one leaves them \
                     sticking where they are; docs/load.md)",
                ));
            }
            if known_index(k).is_none()
                && k != RealVar::F_z
                && !(k.parameter().is_some() && initializing)
            {
                return Err(Problem::error(format!(
                    "{} refused as a known: directional derivatives are with respect to psi, Omega, qL and the \
                     inputs, and in Initialization Mode also the parameters",
                    k.name()
                )));
            }
        }
        let src = self.values();
        // ∂(unknown)/∂(parameter) by central differences, in the region of the unperturbed parameters.
        let by_parameter = |u: RealVar, k: Parameter| -> f64 {
            // The monitors (the discrete Real outputs) depend on no parameter at the instant.
            if u.variability() == Variability::Discrete {
                return 0.0;
            }
            let p0 = parameter(src.settings, k);
            let h = 1e-6 * p0.abs().max(1e-3);
            let at = |value: f64| {
                let mut s = *src.settings;
                *parameter_mut(&mut s, k) = value;
                let loaded = s.resolved_at(src.load);
                ValueSource {
                    settings: &s,
                    params: loaded.params,
                    lifted: loaded.lifted,
                    ..src
                }
                .real(u)
            };
            (at(p0 + h) - at(p0 - h)) / (2.0 * h)
        };
        let patch = self
            .phase
            .memory()
            .map(|sim| PatchDifferences::new(sim, &src));
        for (u, out) in unknowns.zip(dv_unknown.iter_mut()) {
            let row = sensitivity(&src, u).map(|row| match &patch {
                Some(patch) => memory_sensitivity(patch, &src, u),
                None => row,
            });
            let row = row.ok_or_else(|| {
                Problem::error(format!(
                    "{} refused as an unknown: directional derivatives are provided for the outputs, the \
                     state derivatives and the calculated parameters",
                    u.name()
                ))
            })?;
            *out = knowns
                .clone()
                .zip(dv_known)
                .map(|(k, &dv)| {
                    let partial = match (known_index(k), k.parameter()) {
                        (Some(j), _) => row[j],
                        (None, None) if k == RealVar::F_z => load_partial(&src, u),
                        (None, Some(q)) => by_parameter(u, q),
                        // Refused above: every known is a state, an input or (initializing) a parameter.
                        (None, None) => f64::NAN,
                    };
                    partial * dv
                })
                .sum();
        }
        Ok(())
    }
}

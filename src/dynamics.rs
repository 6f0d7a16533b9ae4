//! The equations of motion: yaw dynamics (eq. 1) and the leading-edge tyre deformation (eq. 4).

use nalgebra::{Matrix3, Vector3};

use crate::params::Parameters;
use crate::tyre::{Region, Tyre, TyreForces};

/// The state x = (ψ, Ω, q_L): yaw angle (rad), yaw rate (rad/s), leading-edge deformation (m).
pub type State = Vector3<f64>;

/// Index of ψ in [`State`].
pub const PSI: usize = 0;
/// Index of Ω in [`State`].
pub const OMEGA: usize = 1;
/// Index of q_L in [`State`].
pub const QL: usize = 2;

/// |q_L| beyond this many relaxation lengths (a slip angle atan(100) ≈ 89.4°) is outside the model's domain: it
/// is where the finite-time blow-up of eq. (4) is heading, not a tyre state.
pub const QL_LIMIT_IN_SIGMA: f64 = 100.0;

/// The right-hand side of eqs. (1) and (4) for one validated parameter set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dynamics {
    /// The parameters (validated).
    pub params: Parameters,
    /// The tyre characteristic they define.
    pub tyre: Tyre,
    inertia: f64,
}

impl Dynamics {
    /// The dynamics of a parameter set that has passed [`Parameters::validate`].
    pub fn new(params: Parameters) -> Dynamics {
        Dynamics {
            params,
            tyre: Tyre::new(&params),
            inertia: params.inertia(),
        }
    }

    /// The largest |q_L| inside the model's domain, m.
    pub fn ql_limit(&self) -> f64 {
        QL_LIMIT_IN_SIGMA * self.params.sigma
    }

    /// Whether q_L lies in the model's domain (false for NaN): beyond it eq. (4) is in its finite-time blow-up.
    pub fn ql_in_domain(&self, q: f64) -> bool {
        q.abs() <= self.ql_limit()
    }

    fn yaw_acceleration(&self, x: &State, t: &TyreForces) -> f64 {
        let p = &self.params;
        (t.torque - p.l * t.force - p.d_t * x[OMEGA] - p.k_t * x[PSI]) / self.inertia
    }

    /// dx/dt at towing speed `v`, with the tyre polynomial of `region` (eqs. 1 and 4).
    pub fn rhs(&self, region: Region, v: f64, x: &State) -> State {
        let p = &self.params;
        let (psi, omega, q) = (x[PSI], x[OMEGA], x[QL]);
        let t = self.tyre.forces(region, q);
        let (sin, cos) = psi.sin_cos();
        State::new(
            omega,
            self.yaw_acceleration(x, &t),
            v * sin - (p.a - p.l) * omega + q / p.sigma * (q * omega - v * cos),
        )
    }

    /// The Jacobian ∂(dx/dt)/∂x of [`Dynamics::rhs`]; at the origin it is the matrix of docs/model.md (paper eq. 8 with
    /// the sign of the last entry corrected to −V/σ).
    pub fn jacobian(&self, region: Region, v: f64, x: &State) -> Matrix3<f64> {
        let p = &self.params;
        let (psi, omega, q) = (x[PSI], x[OMEGA], x[QL]);
        let t = self.tyre.forces(region, q);
        let (sin, cos) = psi.sin_cos();
        let j = self.inertia;
        Matrix3::new(
            0.0,
            1.0,
            0.0,
            -p.k_t / j,
            -p.d_t / j,
            (t.dtorque - p.l * t.dforce) / j,
            v * cos + q / p.sigma * v * sin,
            -(p.a - p.l) + q * q / p.sigma,
            (2.0 * q * omega - v * cos) / p.sigma,
        )
    }

    /// ∂(dx/dt)/∂V of [`Dynamics::rhs`].
    pub fn d_rhs_d_speed(&self, x: &State) -> State {
        let (sin, cos) = x[PSI].sin_cos();
        State::new(0.0, 0.0, sin - x[QL] / self.params.sigma * cos)
    }

    /// Lateral force, aligning torque and slip angle atan(q_L/σ) at a state, by the given region.
    pub fn outputs(&self, region: Region, x: &State) -> (f64, f64, f64) {
        let t = self.tyre.forces(region, x[QL]);
        (t.force, t.torque, (x[QL] / self.params.sigma).atan())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_matches_finite_differences_in_every_region() {
        let d = Dynamics::new(Parameters::default());
        let qc = d.tyre.q_crit;
        for (v, x) in [
            (1.0, State::new(0.1, -0.7, 0.02)),
            (2.5, State::new(-0.3, 1.3, -0.05)),
            (0.3, State::new(0.6, 2.0, 1.3 * qc)),
            (7.0, State::new(-1.1, -4.0, -1.2 * qc)),
        ] {
            let r = Region::of(x[QL], qc);
            let jac = d.jacobian(r, v, &x);
            for k in 0..3 {
                let h = 1e-6 * (1.0 + x[k].abs());
                let mut e = State::zeros();
                e[k] = h;
                let fd = (d.rhs(r, v, &(x + e)) - d.rhs(r, v, &(x - e))) / (2.0 * h);
                for i in 0..3 {
                    let err = (jac[(i, k)] - fd[i]).abs();
                    assert!(
                        err < 1e-6 * (1.0 + fd[i].abs()),
                        "J[{i},{k}] = {} vs {} in {r:?}",
                        jac[(i, k)],
                        fd[i]
                    );
                }
            }
            let h = 1e-6;
            let fdv = (d.rhs(r, v + h, &x) - d.rhs(r, v - h, &x)) / (2.0 * h);
            assert!((d.d_rhs_d_speed(&x) - fdv).norm() < 1e-8);
        }
    }

    #[test]
    fn jacobian_at_origin_is_model_md() {
        let d = Dynamics::new(Parameters::default());
        let p = d.params;
        let j = p.inertia();
        let v = 1.7;
        let jac = d.jacobian(Region::AdhesionPos, v, &State::zeros());
        let expected = Matrix3::new(
            0.0,
            1.0,
            0.0,
            -p.k_t / j,
            -p.d_t / j,
            -(p.f1 * p.l + p.m1) / j,
            v,
            p.l - p.a,
            -v / p.sigma,
        );
        assert!((jac - expected).norm() < 1e-12);
        // The origin is an equilibrium in both adhesion regions.
        assert_eq!(
            d.rhs(Region::AdhesionPos, v, &State::zeros()),
            State::zeros()
        );
    }
}

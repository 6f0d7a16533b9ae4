//! The caster on a laterally flexible strut as one monolithic model: the reference of the coupled co-simulations
//! and the linear stability of the coupled straight-line motion (docs/coupling.md).
//!
//! The king pin rides on a strut of mass m_s, stiffness k_s and damping c_s that moves only along Y, towed at V
//! along X. The equations come from the Lagrangian of (y, ψ) with the tyre's virtual work, independently of the
//! Newton–Euler loads that the FMU computes:
//!
//! ```text
//! (m_s + m) y'' − m l_C cos ψ Ω' = F cos ψ − m l_C Ω² sin ψ − c_s y' − k_s y
//! −m l_C cos ψ y'' + (J_C + m l_C²) Ω' = M − l F − d_t Ω − k_t ψ
//! ```
//!
//! with eq. (4) on the moving carrier, V_y = y'. The state is z = (y, y', ψ, Ω, q_L).

use caster_wheel::dynamics::Dynamics;
use caster_wheel::params::Parameters;
use caster_wheel::tyre::Region;
use nalgebra::{SMatrix, SVector};

use crate::piecewise::{stability_changes, PiecewiseSystem};

/// The coupled state (y, y', ψ, Ω, q_L).
pub type CoupledState = SVector<f64, 5>;

/// Index of the strut's displacement y in [`CoupledState`].
pub const Y: usize = 0;
/// Index of ψ in [`CoupledState`].
pub const PSI: usize = 2;

/// The strut: m_s y'' + c_s y' + k_s y = F_y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strut {
    /// Mass of the strut's moving part, kg.
    pub m_s: f64,
    /// Lateral damping, N s/m.
    pub c_s: f64,
    /// Lateral stiffness, N/m.
    pub k_s: f64,
}

impl Default for Strut {
    /// The strut of the coupled examples: 50 kg, 30 N s/m, 20,000 N/m.
    fn default() -> Strut {
        Strut {
            m_s: 50.0,
            c_s: 30.0,
            k_s: 20_000.0,
        }
    }
}

/// The caster of `params` on `strut`, towed at `speed`.
#[derive(Clone, Copy, Debug)]
pub struct StrutCaster {
    dynamics: Dynamics,
    /// The strut.
    pub strut: Strut,
    /// Towing speed V along X, m/s.
    pub speed: f64,
}

/// A boundary of the straight line's stability in V: an eigenvalue pair crossing the imaginary axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boundary {
    /// The speed, m/s.
    pub speed: f64,
    /// |Im λ| of the crossing eigenvalue, rad/s (0 for a real eigenvalue: a static boundary).
    pub frequency: f64,
}

impl StrutCaster {
    /// The coupled model. The parameters are validated already ([`Parameters::validate`]).
    pub fn new(params: Parameters, strut: Strut, speed: f64) -> StrutCaster {
        StrutCaster {
            dynamics: Dynamics::new(params),
            strut,
            speed,
        }
    }

    /// Table 1's caster on the default strut, stiffened or softened to `k_s`, towed at `speed`.
    pub fn with_stiffness(k_s: f64, speed: f64) -> StrutCaster {
        let strut = Strut {
            k_s,
            ..Strut::default()
        };
        StrutCaster::new(Parameters::default(), strut, speed)
    }

    /// The speeds in (0, `v_max`] where the leading eigenvalue crosses the imaginary axis: sign changes of its
    /// real part on `samples` equal steps, each refined by bisection to 1e-12 m/s.
    pub fn boundaries(&self, v_max: f64, samples: usize) -> Vec<Boundary> {
        let at = |v: f64| StrutCaster { speed: v, ..*self };
        let first = v_max / samples as f64;
        stability_changes(first, v_max, samples - 1, 1e-12, |v| !at(v).is_stable())
            .into_iter()
            .map(|(speed, _)| Boundary {
                speed,
                frequency: at(speed).leading_eigenvalue().im.abs(),
            })
            .collect()
    }
}

impl PiecewiseSystem<5> for StrutCaster {
    type Regions = Region;
    const SCALES: [f64; 5] = [1e-4, 1e-3, 0.1, 1.0, 0.01];

    fn regions(&self, z: &CoupledState) -> Region {
        Region::of(z[4], self.dynamics.tyre.q_crit)
    }

    /// dz/dt (autonomous) with the tyre polynomial of `region`: the two Lagrange equations solved for (y'', Ω'), and eq. (4)
    /// with the king pin's velocity (V, y').
    fn rhs(&self, _t: f64, region: Region, z: &CoupledState) -> CoupledState {
        let p = &self.dynamics.params;
        let Strut { m_s, c_s, k_s } = self.strut;
        let (y, yd, psi, omega, q) = (z[0], z[1], z[2], z[3], z[4]);
        let (sin, cos) = psi.sin_cos();
        let t = self.dynamics.tyre.forces(region, q);
        let a11 = m_s + p.m;
        let a12 = -p.m * p.l_c * cos;
        let a22 = p.inertia();
        let b1 = t.force * cos - p.m * p.l_c * omega * omega * sin - c_s * yd - k_s * y;
        let b2 = t.torque - p.l * t.force - p.d_t * omega - p.k_t * psi;
        let det = a11 * a22 - a12 * a12;
        let u = self.speed * cos + yd * sin;
        let w = self.speed * sin - yd * cos;
        CoupledState::from([
            yd,
            (b1 * a22 - a12 * b2) / det,
            omega,
            (a11 * b2 - a12 * b1) / det,
            w - (p.a - p.l) * omega + q / p.sigma * (q * omega - u),
        ])
    }

    fn straight_regions(&self) -> Region {
        Region::AdhesionPos
    }

    /// The Jacobian of [`StrutCaster`]'s right-hand side at the straight line z = 0, where the tyre is linear: F ≈ f1 q_L,
    /// M ≈ −m1 q_L (eqs. 5-6). With the mass matrix A = [[m_s + m, −m l_C], [−m l_C, J]] (J = J_C + m l_C²) and
    /// the linearised generalised forces B, the rows of y'' and Ω' are A⁻¹ B (docs/coupling.md).
    fn linearization(&self) -> SMatrix<f64, 5, 5> {
        let p = &self.dynamics.params;
        let Strut { m_s, c_s, k_s } = self.strut;
        let (a11, a12, a22) = (m_s + p.m, -p.m * p.l_c, p.inertia());
        let det = a11 * a22 - a12 * a12;
        // Rows of B over (y, y', ψ, Ω, q_L): the strut's force and the yaw moment.
        let b1 = [-k_s, -c_s, 0.0, 0.0, p.f1];
        let b2 = [0.0, 0.0, -p.k_t, -p.d_t, -p.m1 - p.l * p.f1];
        let v = self.speed;
        let mut jac = SMatrix::<f64, 5, 5>::zeros();
        jac[(0, 1)] = 1.0;
        jac[(2, 3)] = 1.0;
        for k in 0..5 {
            jac[(1, k)] = (a22 * b1[k] - a12 * b2[k]) / det;
            jac[(3, k)] = (a11 * b2[k] - a12 * b1[k]) / det;
        }
        // dq_L/dt ≈ V ψ − y' − (a − l) Ω − V q_L/σ.
        jac[(4, 1)] = -1.0;
        jac[(4, 2)] = v;
        jac[(4, 3)] = -(p.a - p.l);
        jac[(4, 4)] = -v / p.sigma;
        jac
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use caster_wheel::stability;

    #[test]
    fn the_linearization_is_the_jacobian_of_the_right_hand_side_at_the_straight_line() {
        for k_t in [0.0, 1.3] {
            let p = Parameters {
                k_t,
                ..Parameters::default()
            };
            let m = StrutCaster::new(p, Strut::default(), 0.7);
            let jac = m.linearization();
            // Central differences of the nonlinear rhs, in the adhesion region on either side of q_L = 0.
            let h = 1e-7;
            for k in 0..5 {
                let mut e = CoupledState::zeros();
                e[k] = h;
                let region = if k == 4 {
                    Region::AdhesionPos
                } else {
                    Region::of(0.0, 1.0)
                };
                let fd = (m.rhs(0.0, region, &e) - m.rhs(0.0, region, &-e)) / (2.0 * h);
                for i in 0..5 {
                    let scale = 1.0 + jac[(i, k)].abs();
                    assert!(
                        (fd[i] - jac[(i, k)]).abs() < 1e-6 * scale,
                        "({i}, {k}): {} vs {}",
                        fd[i],
                        jac[(i, k)]
                    );
                }
            }
        }
    }

    #[test]
    fn a_stiff_strut_recovers_the_rigid_hopf_speeds() {
        let rigid = stability::hopf_speeds(&Parameters::default());
        assert_eq!(rigid.len(), 2);
        let coupled: Vec<f64> = StrutCaster::with_stiffness(1e9, 1.0)
            .boundaries(3.0, 600)
            .iter()
            .map(|b| b.speed)
            .collect();
        assert_eq!(coupled.len(), 2, "{coupled:?}");
        for (c, r) in coupled.iter().zip(&rigid) {
            // The strut's compliance 1/k_s moves them by O(1e-9 m/N × f1) relative.
            assert!((c - r).abs() < 1e-5, "{c} vs {r}");
        }
        // The limit is approached as 1/k_s: ten times stiffer, ten times closer.
        let upper = |k_s: f64| {
            StrutCaster::with_stiffness(k_s, 1.0).boundaries(3.0, 600)[1].speed - rigid[1]
        };
        let ratio = upper(1e6) / upper(1e7);
        assert!((ratio - 10.0).abs() < 0.5, "{ratio}");
        // The rigid model's own eigenvalues agree on the side of each boundary.
        for v in [0.1, 0.5, 1.0, 2.0] {
            assert_eq!(
                StrutCaster::with_stiffness(1e9, v).is_stable(),
                stability::is_stable(&Parameters::default(), v),
                "V = {v}"
            );
        }
    }
}

//! Limit cycles of the normal form ṙ = μ r ± r² f(φ) by the Galerkin technique (paper §6): the constant radius
//! A0 = μπ/δ (eq. 31) and the first even harmonic r(φ) = A0 + A1 cos 2φ + B1 sin 2φ (eqs. 32–35), with the
//! stability of each approximate cycle (eqs. 36–42).
//!
//! On the half-plane (φ0 − π, φ0), where q_L < 0 and φ̇ ≈ −ω, the cycle satisfies G(φ) = −ω r′ − μ r + r² f = 0;
//! Galerkin asks G to be orthogonal to 1, cos 2φ and sin 2φ there. Only even harmonics appear because the
//! vector field is odd under ξ → −ξ.

use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector3};

use super::normal_form::NormalForm;

/// A cycle r(φ) = a0 + a1 cos 2φ + b1 sin 2φ of the normal form.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cycle {
    /// Mean radius.
    pub a0: f64,
    /// cos 2φ coefficient.
    pub a1: f64,
    /// sin 2φ coefficient.
    pub b1: f64,
}

const NODES: usize = 400;

/// ∫ over (φ0 − π, φ0) by composite Simpson.
fn half_plane_integral(nf: &NormalForm, g: impl Fn(f64) -> f64) -> f64 {
    let (a, h) = (nf.phi0 - PI, PI / NODES as f64);
    let sum: f64 = (0..=NODES)
        .map(|i| {
            let w = if i == 0 || i == NODES {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * g(a + i as f64 * h)
        })
        .sum();
    sum * h / 3.0
}

impl Cycle {
    /// The constant-radius cycle A0 = μπ/δ (eq. 31).
    pub fn constant_radius(nf: &NormalForm, mu: f64) -> Cycle {
        Cycle {
            a0: mu * PI / nf.delta(),
            a1: 0.0,
            b1: 0.0,
        }
    }

    /// r(φ).
    pub fn radius(&self, phi: f64) -> f64 {
        let (s, c) = (2.0 * phi).sin_cos();
        self.a0 + self.a1 * c + self.b1 * s
    }

    fn slope(&self, phi: f64) -> f64 {
        let (s, c) = (2.0 * phi).sin_cos();
        2.0 * (self.b1 * c - self.a1 * s)
    }

    /// The three Galerkin residuals (eqs. 33–35).
    fn residuals(&self, nf: &NormalForm, mu: f64) -> Vector3<f64> {
        let g = |phi: f64| {
            let r = self.radius(phi);
            -nf.omega * self.slope(phi) - mu * r + r * r * nf.f(phi)
        };
        Vector3::new(
            half_plane_integral(nf, g),
            half_plane_integral(nf, |phi| g(phi) * (2.0 * phi).cos()),
            half_plane_integral(nf, |phi| g(phi) * (2.0 * phi).sin()),
        )
    }

    fn newton_step(&self, nf: &NormalForm, mu: f64) -> Option<Cycle> {
        let x = Vector3::new(self.a0, self.a1, self.b1);
        let r0 = self.residuals(nf, mu);
        let h = 1e-7 * self.a0.abs().max(1e-12);
        let mut jac = Matrix3::zeros();
        for j in 0..3 {
            let mut e = x;
            e[j] += h;
            jac.set_column(
                j,
                &((Cycle {
                    a0: e[0],
                    a1: e[1],
                    b1: e[2],
                }
                .residuals(nf, mu)
                    - r0)
                    / h),
            );
        }
        let dx = jac.lu().solve(&(-r0))?;
        let x = x + dx;
        Some(Cycle {
            a0: x[0],
            a1: x[1],
            b1: x[2],
        })
    }

    /// The first-harmonic equations linearised about the constant-radius cycle: one Newton step from it.
    pub fn first_harmonic_linearised(nf: &NormalForm, mu: f64) -> Option<Cycle> {
        Cycle::constant_radius(nf, mu).newton_step(nf, mu)
    }

    /// The full nonlinear first-harmonic solution, by Newton's method from the constant-radius cycle.
    pub fn first_harmonic(nf: &NormalForm, mu: f64) -> Option<Cycle> {
        let mut cycle = Cycle::constant_radius(nf, mu);
        for _ in 0..50 {
            let next = cycle.newton_step(nf, mu)?;
            let change = (next.a0 - cycle.a0).abs()
                + (next.a1 - cycle.a1).abs()
                + (next.b1 - cycle.b1).abs();
            cycle = next;
            if change <= 1e-14 * cycle.a0.abs() {
                return Some(cycle);
            }
        }
        None
    }

    /// max |ψ| along the cycle: ψ = r(φ)(T_ψ1 cos φ + T_ψ2 sin φ) on the centre manifold.
    pub fn psi_amplitude(&self, nf: &NormalForm) -> f64 {
        let (u, v) = (nf.t[(0, 0)], nf.t[(0, 1)]);
        (0..3600)
            .map(|i| {
                let phi = i as f64 * 2.0 * PI / 3600.0;
                (self.radius(phi) * (u * phi.cos() + v * phi.sin())).abs()
            })
            .fold(0.0, f64::max)
    }

    /// The exponent of the radius perturbation over a half-turn, (1/ω)∫(μ − 2 r f) dφ (eqs. 41–42): the cycle is
    /// stable when it is negative. For the constant radius it is −μπ/ω.
    pub fn stability_exponent(&self, nf: &NormalForm, mu: f64) -> f64 {
        half_plane_integral(nf, |phi| mu - 2.0 * self.radius(phi) * nf.f(phi)) / nf.omega
    }
}

/// The exact periodic solution of the normal form (the reference of the paper's Fig. 6). With u = 1/r the
/// half-plane equation −ω r′ = μ r − r² f becomes linear, u′ = (μ u − f)/ω, whose solution with
/// u(φ0 − π) = u(φ0) is found by quadrature. Returns r at `points` angles spread over the half-plane
/// (φ0 − π, φ0), or `None` where no cycle exists.
pub fn exact_cycle(nf: &NormalForm, mu: f64, points: usize) -> Option<Vec<(f64, f64)>> {
    let (a, k) = (nf.phi0 - PI, mu / nf.omega);
    // u(a + s) = e^{k s} (u(a) − ∫_0^s e^{−k σ} f(a + σ)/ω dσ), integrated by the trapezoidal rule on a fine grid.
    let fine = 64 * NODES;
    let hf = PI / fine as f64;
    let mut integral = vec![0.0; fine + 1];
    for i in 1..=fine {
        let g = |j: usize| (-k * j as f64 * hf).exp() * nf.f(a + j as f64 * hf) / nf.omega;
        integral[i] = integral[i - 1] + 0.5 * hf * (g(i - 1) + g(i));
    }
    let growth = (k * PI).exp();
    let u0 = growth * integral[fine] / (growth - 1.0);
    let u = |i: usize| (k * i as f64 * hf).exp() * (u0 - integral[i]);
    if !(0..=fine).all(|i| u(i) > 0.0) {
        return None;
    }
    let stride = fine / points.max(1);
    Some(
        (0..=fine)
            .step_by(stride.max(1))
            .map(|i| (a + i as f64 * hf, 1.0 / u(i)))
            .collect(),
    )
}

/// max |ψ| along the exact normal-form cycle.
pub fn exact_psi_amplitude(nf: &NormalForm, mu: f64) -> Option<f64> {
    let (u, v) = (nf.t[(0, 0)], nf.t[(0, 1)]);
    let cycle = exact_cycle(nf, mu, 3600)?;
    // The other half-plane is the same curve turned by π: |ψ| is the same there.
    Some(
        cycle
            .iter()
            .map(|(phi, r)| (r * (u * phi.cos() + v * phi.sin())).abs())
            .fold(0.0, f64::max),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Parameters;
    use crate::stability::hopf_speeds;
    use nalgebra::Complex;

    #[test]
    fn the_first_harmonic_solves_its_galerkin_equations_and_both_cycles_are_stable_when_supercritical(
    ) {
        let p = Parameters::default();
        let v = hopf_speeds(&p)[1];
        let nf = NormalForm::at(&p, v, Complex::new(1.0, 0.0)).unwrap();
        let mu = 0.05 * nf.delta().signum();
        let cr = Cycle::constant_radius(&nf, mu);
        let fh = Cycle::first_harmonic(&nf, mu).unwrap();
        // The size of each term of the mean equation, μπA0.
        let scale = mu.abs() * PI * cr.a0.abs();
        assert!(
            fh.residuals(&nf, mu).amax() < 1e-10 * scale,
            "{:?}",
            fh.residuals(&nf, mu)
        );
        // The constant radius satisfies the mean equation (to the quadrature's accuracy, against δ's closed form).
        assert!(
            cr.residuals(&nf, mu)[0].abs() < 1e-7 * scale,
            "{}",
            cr.residuals(&nf, mu)[0]
        );
        assert!((cr.stability_exponent(&nf, mu) + mu * PI / nf.omega).abs() < 1e-9);
        if nf.is_supercritical() {
            assert!(fh.stability_exponent(&nf, mu) < 0.0);
        }
        let lin = Cycle::first_harmonic_linearised(&nf, mu).unwrap();
        // The harmonics are small next to the mean, so the linearised solve already has them to 1%.
        let harmonic = fh.a1.hypot(fh.b1);
        assert!(harmonic > 1e-4 * fh.a0 && harmonic < 0.1 * fh.a0, "{fh:?}");
        assert!(
            (lin.a1 - fh.a1).hypot(lin.b1 - fh.b1) < 0.01 * harmonic,
            "{lin:?} vs {fh:?}"
        );
    }

    #[test]
    fn the_first_harmonic_is_closer_to_the_exact_normal_form_cycle_than_the_constant_radius() {
        // The paper's Fig. 6 claim, at both boundaries and small amplitudes.
        let p = Parameters::default();
        for v in hopf_speeds(&p) {
            let nf = NormalForm::at(&p, v, Complex::new(1.0, 0.0)).unwrap();
            for mu in [1e-3, 1e-2, 5e-2].map(|m| m * nf.delta().signum()) {
                let exact = exact_psi_amplitude(&nf, mu).unwrap();
                let cr = Cycle::constant_radius(&nf, mu).psi_amplitude(&nf);
                let fh = Cycle::first_harmonic(&nf, mu).unwrap().psi_amplitude(&nf);
                assert!(
                    (fh - exact).abs() < (cr - exact).abs(),
                    "V = {v}, mu = {mu}: exact {exact}, cr {cr}, fh {fh}"
                );
            }
        }
    }
}

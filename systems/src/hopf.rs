//! The paper's non-smooth Hopf normal form (§4–§6.1), generalised to a system of any dimension with several
//! tyres: dx/dt = J x + Σ_i b_i sgn(q_i) q_i² + (smooth terms of second order and higher), where q_i = x[k_i] is
//! tyre i's deformation and b_i its sign-dependent quadratic term (eqs. 5–6 have q|q| terms; docs/car-trailer.md).
//!
//! At a pair λ = μ ± iω near the imaginary axis, with right eigenvector p and left eigenvector w (w^H p = 1),
//! x = 2 Re(z p) + … and z' = λ z + w^H g(x). With z = ρ e^{iθ}, averaging over θ (the paper's integral over the
//! half-planes of each sign of q) gives
//!
//! ```text
//! ρ' = μ ρ + κ ρ²,   κ = (1/2π) ∫ Re(e^{−iθ} w^H Σ_i b_i sgn(q_i) q_i²) dθ,   q_i = 2 Re(e^{iθ} p_{k_i}).
//! ```
//!
//! Smooth quadratic terms add nothing at this order (their harmonics are 0 and ±2). With q_i = A cos(θ + α),
//! A e^{iα} = 2 p_k, the integral is closed: ∫ e^{−iθ} |cos(θ+α)| cos(θ+α) A² dθ = (8/3) A² e^{iα}, so
//! κ = (16 / 3π) Σ_i |p_k| Re(p_k w^H b_i). κ < 0: supercritical (stable cycles of radius ρ = −μ/κ where the
//! straight line is unstable); κ > 0: subcritical. For the single caster (p = s1/2, so that ρ is the paper's r)
//! κ is −δ/π of eq. (23), which a test checks.

use nalgebra::{Complex, DMatrix, DVector};

/// The normal form at one parameter value.
#[derive(Clone, Debug, PartialEq)]
pub struct NonSmoothHopf {
    /// The critical eigenvalue μ + iω (ω > 0).
    pub lambda: Complex<f64>,
    /// Its right eigenvector, scaled so that its largest entry (by modulus) is real and 1/2 (so that
    /// x = 2 Re(z p) has that entry's amplitude 2ρ |p| = ρ).
    pub p: DVector<Complex<f64>>,
    /// Its left eigenvector, w^H p = 1.
    pub w: DVector<Complex<f64>>,
    /// The coefficient κ of ρ' = μ ρ + κ ρ².
    pub kappa: f64,
    kinks: Vec<(usize, DVector<f64>)>,
}

/// A null vector of the complex square matrix `a` (which has a simple zero eigenvalue), by inverse iteration.
fn null_vector(a: &DMatrix<Complex<f64>>) -> Result<DVector<Complex<f64>>, String> {
    let n = a.nrows();
    // Shifted off the exact eigenvalue by a relative 1e-10 so that the solve is regular; two steps converge.
    let shift = Complex::new(1e-10 * a.norm().max(1.0), 0.0);
    let shifted = a - DMatrix::<Complex<f64>>::identity(n, n) * shift;
    let lu = shifted.lu();
    let mut v = DVector::from_element(n, Complex::new(1.0, 0.3));
    for _ in 0..3 {
        v = lu.solve(&v).ok_or("the shifted matrix is singular")?;
        let scale = v.norm();
        v /= Complex::new(scale, 0.0);
    }
    Ok(v)
}

impl NonSmoothHopf {
    /// The normal form of dx/dt = `jac` x + Σ b sgn(x[k]) x[k]² over `kinks` = [(k, b)], at its complex pair with
    /// the largest real part.
    pub fn new(
        jac: &DMatrix<f64>,
        kinks: &[(usize, DVector<f64>)],
    ) -> Result<NonSmoothHopf, String> {
        let n = jac.nrows();
        let lambda = jac
            .complex_eigenvalues()
            .iter()
            .copied()
            .filter(|z| z.im > 1e-9)
            .max_by(|a, b| a.re.total_cmp(&b.re))
            .ok_or("no complex eigenvalue pair: the loss of stability is not oscillatory")?;
        let complex = jac.map(|x| Complex::new(x, 0.0));
        let identity = DMatrix::<Complex<f64>>::identity(n, n);
        let mut p = null_vector(&(&complex - &identity * lambda))?;
        let biggest = p
            .iter()
            .copied()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .expect("n > 0");
        p *= Complex::new(0.5, 0.0) / biggest;
        // The left eigenvector: a null vector of (J − λ I)^H, normalised so that w^H p = 1.
        let mut w = null_vector(&(&complex - &identity * lambda).adjoint())?;
        let wp = w.dotc(&p);
        w /= wp.conj();
        let mut hopf = NonSmoothHopf {
            lambda,
            p,
            w,
            kappa: 0.0,
            kinks: kinks.to_vec(),
        };
        hopf.kappa = hopf.kappa_closed_form();
        Ok(hopf)
    }

    fn kappa_closed_form(&self) -> f64 {
        self.kinks
            .iter()
            .map(|(k, b)| {
                let pk = self.p[*k];
                let wb = self.w.dotc(&b.map(|x| Complex::new(x, 0.0)));
                pk.norm() * (pk * wb).re
            })
            .sum::<f64>()
            * 16.0
            / (3.0 * std::f64::consts::PI)
    }

    /// κ by the midpoint rule over `n` points of θ (the integrand is continuous, with kinks where a q_i is
    /// zero): what the closed form is checked against.
    pub fn kappa_by_quadrature(&self, n: usize) -> f64 {
        let sum: f64 = (0..n)
            .map(|j| {
                let theta = (j as f64 + 0.5) / n as f64 * std::f64::consts::TAU;
                let e = Complex::from_polar(1.0, theta);
                let g: DVector<Complex<f64>> =
                    self.kinks
                        .iter()
                        .fold(DVector::zeros(self.p.len()), |acc, (k, b)| {
                            let q = 2.0 * (e * self.p[*k]).re;
                            acc + b.map(|x| Complex::new(x * q.signum() * q * q, 0.0))
                        });
                (e.conj() * self.w.dotc(&g)).re
            })
            .sum();
        sum / n as f64
    }

    /// Supercritical (a stable cycle grows out of the boundary on its unstable side) when κ < 0.
    pub fn is_supercritical(&self) -> bool {
        self.kappa < 0.0
    }

    /// The amplitude of state `k` on the normal form's cycle at growth rate `mu` (ρ = −μ/κ, amplitude
    /// 2ρ|p_k|), where there is one (μ/κ < 0).
    pub fn amplitude(&self, k: usize, mu: f64) -> Option<f64> {
        let rho = -mu / self.kappa;
        (rho > 0.0).then(|| 2.0 * rho * self.p[k].norm())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use caster_wheel::analysis::normal_form::NormalForm;
    use caster_wheel::dynamics::{Dynamics, State, PSI, QL};
    use caster_wheel::params::Parameters;
    use caster_wheel::stability::hopf_speeds;
    use caster_wheel::tyre::Region;

    #[test]
    fn for_the_single_caster_kappa_is_the_paper_s_delta_over_minus_pi_at_both_boundaries() {
        let p = Parameters::default();
        let d = Dynamics::new(p);
        for v in hopf_speeds(&p) {
            let jac = d.jacobian(Region::AdhesionPos, v, &State::zeros());
            // The caster's only sign-dependent term, sgn(q_L) k q_L² in Ω' (paper eq. 7), from the regions'
            // polynomials differenced as the vehicle's are.
            let h = 1e-5;
            let second = |region: Region| {
                let at = |q: f64| d.rhs(region, v, &State::new(0.0, 0.0, q));
                (at(h) - 2.0 * at(0.0) + at(-h)) / (h * h)
            };
            let b = (second(Region::AdhesionPos) - second(Region::AdhesionNeg)) / 4.0;
            let hopf = NonSmoothHopf::new(
                &DMatrix::from_column_slice(3, 3, jac.as_slice()),
                &[(QL, DVector::from_column_slice(b.as_slice()))],
            )
            .unwrap();
            let quadrature = hopf.kappa_by_quadrature(200_000);
            assert!(
                (hopf.kappa - quadrature).abs() < 1e-6 * hopf.kappa.abs(),
                "{} vs {quadrature}",
                hopf.kappa
            );
            let nf = NormalForm::at(&p, v, Complex::new(1.0, 0.0)).unwrap();
            // The same cycle: ψ's amplitude per unit of the growth rate, A0 = μπ/δ in the paper's radius.
            let mu = 1e-3;
            let ours = hopf.amplitude(PSI, -mu * hopf.kappa.signum());
            let theirs = nf.constant_radius_psi(mu * nf.delta().signum());
            let (ours, theirs) = (ours.unwrap(), theirs.unwrap());
            assert!(
                (ours - theirs).abs() < 1e-6 * theirs,
                "V = {v}: {ours} vs {theirs}"
            );
            assert_eq!(hopf.is_supercritical(), nf.is_supercritical(), "V = {v}");
        }
    }
}

//! When the trolley's co-simulation needs its algebraic loop solved: the loop a_pin → loads → θ'' → a_pin,
//! closed by a master that reads each FMU's outputs at the communication point with the inputs it last set
//! (delayed by one exchange) and holds them over the step (docs/coupling.md, "The loop").
//!
//! At the straight line the loop is linear. Write α = θ'' as the trolley reports it through its pins'
//! accelerations, ℓ the casters' moment about H, L = [`TrolleyCasters::loop_inertia`] (ℓ falls by L per unit of
//! the α the casters were given), I the trolley's inertia about H, and K = c² C_a / V the axle's damping of the
//! yaw rate. Over a step h with ℓ held, I θ'' = ℓ − K θ' gives θ'(t + h) = E θ' + (1 − E) ℓ / K with
//! E = exp(−K h / I), and the trolley reports α = (ℓ − K θ'(t + h)) / I = E (ℓ − K θ') / I. With the casters' ℓ
//! from the α they hold:
//! - **Jacobi** (every FMU from the last exchange): ℓ_k = −L α_{k−1}, so (θ'_k, α_{k−1}, α_k) maps by
//!   θ'_{k+1} = E θ'_k − (1 − E) L α_{k−1} / K and α_{k+1} = −E (K θ'_k + L α_{k−1}) / I;
//! - **Gauss–Seidel, the trolley first** (the casters take the α just reached): ℓ_k = −L α_k, so (θ'_k, α_k)
//!   maps by θ'_{k+1} = E θ'_k − (1 − E) L α_k / K and α_{k+1} = −E (K θ'_k + L α_k) / I.
//!
//! One eigenvalue is the physical decay of the yaw rate, positive and below 1. The others are the loop's own:
//! ±i √(L / I) (Jacobi) and −L / I (Gauss–Seidel) as h → 0, so a short step needs the solve once the trolley
//! is lighter than the casters it carries (I < L). A longer step is helped by the axle: within the step it
//! damps the yaw that the stale loads would drive, by E; at 1 ms no inertia makes Jacobi diverge.

use nalgebra::{Complex, DMatrix};

use super::{TrolleyCasters, TrolleyState};
use integrator::bisect;

/// How the master orders the FMUs' steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exchange {
    /// Every FMU steps from the values of the last exchange.
    Jacobi,
    /// The trolley steps first and the casters take its outputs just reached.
    GaussSeidelTrolleyFirst,
}

/// The straight line's delayed loop: the three figures its stability depends on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DelayedLoop {
    /// The trolley's inertia about H, kg m².
    pub inertia: f64,
    /// The casters' inertia through the loop, kg m² ([`TrolleyCasters::loop_inertia`]).
    pub loop_inertia: f64,
    /// The axle's damping of the trolley's yaw rate, c² C_a / V, N m s/rad.
    pub damping: f64,
}

impl DelayedLoop {
    /// The loop of `model` towed straight.
    pub fn straight(model: &TrolleyCasters) -> DelayedLoop {
        let body = &model.body;
        DelayedLoop {
            inertia: body.inertia_about_h(),
            loop_inertia: model.loop_inertia(0.0, &TrolleyState::zeros()),
            damping: body.c * body.c * body.c_a / model.tug.speed,
        }
    }

    /// The map of one communication step h (the module's equations).
    fn step_map(&self, h: f64, exchange: Exchange) -> DMatrix<f64> {
        let (i, l, k) = (self.inertia, self.loop_inertia, self.damping);
        let e = (-k * h / i).exp();
        match exchange {
            Exchange::Jacobi => DMatrix::from_row_slice(
                3,
                3,
                &[
                    e,
                    -(1.0 - e) * l / k,
                    0.0,
                    0.0,
                    0.0,
                    1.0,
                    -e * k / i,
                    -e * l / i,
                    0.0,
                ],
            ),
            Exchange::GaussSeidelTrolleyFirst => {
                DMatrix::from_row_slice(2, 2, &[e, -(1.0 - e) * l / k, -e * k / i, -e * l / i])
            }
        }
    }

    /// The loop's own eigenvalues at step `h`: the step map's, without the physical decay of the yaw rate (the
    /// positive real one nearest exp(−K h / (I + L)), which the solved loop has too).
    pub fn eigenvalues(&self, h: f64, exchange: Exchange) -> Vec<Complex<f64>> {
        let mut all: Vec<Complex<f64>> = self
            .step_map(h, exchange)
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect();
        let physical = (-self.damping * h / (self.inertia + self.loop_inertia)).exp();
        let nearest = (0..all.len())
            .filter(|&n| all[n].im == 0.0 && all[n].re > 0.0)
            .min_by(|&a, &b| {
                (all[a].re - physical)
                    .abs()
                    .total_cmp(&(all[b].re - physical).abs())
            });
        if let Some(n) = nearest {
            all.remove(n);
        }
        all
    }

    /// The largest modulus of the loop's own eigenvalues at step `h`: above 1 the delayed loop diverges.
    pub fn modulus(&self, h: f64, exchange: Exchange) -> f64 {
        self.eigenvalues(h, exchange)
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    }

    /// The largest inertia of the trolley about H at which the delayed loop diverges at step `h`, kg m²: the
    /// trolley must be heavier than this (bisected to 1e-10 relative), if it diverges at any inertia between
    /// 1e-3 and 1e3 times the loop's. A much lighter trolley is stable again: the axle then all but fixes its
    /// yaw rate within the step (E → 0).
    pub fn limit(&self, h: f64, exchange: Exchange) -> Option<f64> {
        let diverges = |inertia: f64| DelayedLoop { inertia, ..*self }.modulus(h, exchange) > 1.0;
        let grid: Vec<f64> = (0..=600)
            .map(|n| self.loop_inertia * 10f64.powf(3.0 - 0.01 * n as f64))
            .collect();
        let first = grid.iter().position(|&i| diverges(i))?;
        if first == 0 {
            return None;
        }
        // From the stable side (heavier) to the divergent one, on the inertia's log.
        let (_, log_limit) = bisect(grid[first - 1].ln(), grid[first].ln(), 1e-10, |x| {
            diverges(x.exp())
        });
        Some(log_limit.exp())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn as_the_step_shrinks_the_loop_s_eigenvalues_are_the_algebraic_loop_s() {
        let lp = DelayedLoop::straight(&TrolleyCasters::straight(1.0));
        let ratio = lp.loop_inertia / lp.inertia;
        let h = 1e-9;
        let jacobi = lp.eigenvalues(h, Exchange::Jacobi);
        assert_eq!(jacobi.len(), 2);
        for z in jacobi {
            assert!(
                (z.norm() - ratio.sqrt()).abs() < 1e-6 && z.re.abs() < 1e-6,
                "{z}"
            );
        }
        let gs = lp.eigenvalues(h, Exchange::GaussSeidelTrolleyFirst);
        assert_eq!(gs.len(), 1);
        assert!(
            (gs[0].re + ratio).abs() < 1e-6 && gs[0].im == 0.0,
            "{}",
            gs[0]
        );
        for exchange in [Exchange::Jacobi, Exchange::GaussSeidelTrolleyFirst] {
            let limit = lp.limit(h, exchange).unwrap();
            assert!(
                (limit / lp.loop_inertia - 1.0).abs() < 1e-5,
                "{exchange:?}: {limit}"
            );
        }
    }

    #[test]
    fn the_axle_s_damping_within_a_step_keeps_the_jacobi_loop_stable_at_the_default_step() {
        // Jacobi's E L / I is largest at I = K h, where it is L / (e K h): below 1 for h > L / (e K), and then
        // no inertia makes it diverge. Gauss-Seidel closes the loop within the step, and a light trolley
        // diverges there still.
        let lp = DelayedLoop::straight(&TrolleyCasters::straight(1.0));
        let h_min = lp.loop_inertia / (std::f64::consts::E * lp.damping);
        assert!(h_min < 1e-3);
        assert_eq!(lp.limit(1e-3, Exchange::Jacobi), None);
        assert!(lp.limit(0.5 * h_min, Exchange::Jacobi).is_some());
        let gs = lp.limit(1e-3, Exchange::GaussSeidelTrolleyFirst).unwrap();
        assert!(gs < lp.loop_inertia && gs < 0.2 * lp.inertia, "{gs}");
    }
}

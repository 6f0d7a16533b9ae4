//! The snaking cycles of the car and trailer: periodic orbits of the full nonlinear model in the relative state
//! w (periodic there, while the pair drifts and turns as a whole), by shooting with Newton's method, their
//! Floquet multipliers, and their branch against the forward speed.
//!
//! An orbit is found where its articulation peaks: w0 with ψ − φ = A (the amplitude, fixed) and (ψ − φ)' = Ω − r
//! = 0. The unknowns are w0's other five entries, the period T and the speed u; the equations are
//! φ_T(w0) = w0 (seven, one of them redundant with the phase condition but kept: Newton solves the system in the
//! least-squares sense). Taking the amplitude as the branch's parameter passes the folds in u, where the speed
//! turns back. The tyres' forces are continuous across every switching surface, so the saltation matrices are
//! the identity and the monodromy matrix is the flow's Jacobian, by central differences.

use nalgebra::{Complex, DMatrix, DVector};

use super::{CarTrailer, RelativeState, ARTICULATION};
use crate::piecewise::PiecewiseSystem;

/// A periodic orbit.
#[derive(Clone, Debug, PartialEq)]
pub struct Orbit {
    /// The forward speed, m/s.
    pub u: f64,
    /// The period, s.
    pub period: f64,
    /// The relative state where the articulation peaks.
    pub w0: RelativeState,
    /// The Floquet multipliers, by decreasing modulus (one is the trivial 1, the orbit's own direction).
    pub multipliers: Vec<Complex<f64>>,
}

impl Orbit {
    /// The articulation angle's amplitude, rad.
    pub fn amplitude(&self) -> f64 {
        self.w0[ARTICULATION]
    }

    /// The non-trivial multiplier of largest modulus: the one of the six that are not the multiplier nearest 1.
    pub fn leading_multiplier(&self) -> Complex<f64> {
        let trivial = self
            .multipliers
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - 1.0).norm().total_cmp(&(b.1 - 1.0).norm()))
            .map(|(i, _)| i)
            .expect("seven multipliers");
        self.multipliers
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != trivial)
            .map(|(_, m)| *m)
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .expect("six others")
    }

    /// Orbitally stable: every non-trivial multiplier inside the unit circle.
    pub fn is_stable(&self) -> bool {
        self.leading_multiplier().norm() < 1.0
    }
}

/// The relative tolerance of the shooting's integrations.
const RTOL: f64 = 1e-11;

/// w after time `t` from `w0` at speed `u` (`template` gives every other parameter).
pub fn flow(
    template: &CarTrailer,
    u: f64,
    w0: &RelativeState,
    t: f64,
) -> Result<RelativeState, String> {
    let mut model = *template;
    model.car.params.u = u;
    let z = model
        .solve(CarTrailer::from_relative(w0), &[t], RTOL)
        .map_err(|e| format!("the flow from {w0:?} at u = {u} failed: {e:?}"))?;
    Ok(CarTrailer::relative(&z[0]))
}

/// What fixes an orbit on its branch: its articulation amplitude (the free unknown is then the speed), or its
/// speed (the free unknown the amplitude), where the branch is steep in u.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fixed {
    Amplitude(f64),
    Speed(f64),
}

/// w0's entries other than the articulation and Ω (set to r by the phase condition).
const FREE: [usize; 5] = [0, 1, 2, 3, 6];

/// The unknowns (w0's five free entries, T, and u or A) as a vector.
fn pack(fixed: Fixed, w0: &RelativeState, period: f64, u: f64) -> DVector<f64> {
    let last = match fixed {
        Fixed::Amplitude(_) => u,
        Fixed::Speed(_) => w0[ARTICULATION],
    };
    DVector::from_iterator(7, FREE.iter().map(|&k| w0[k]).chain([period, last]))
}

/// (w0, T, u) of the unknowns.
fn unpack(fixed: Fixed, x: &DVector<f64>) -> (RelativeState, f64, f64) {
    let mut w0 = RelativeState::zeros();
    for (i, &k) in FREE.iter().enumerate() {
        w0[k] = x[i];
    }
    w0[5] = w0[1];
    let u = match fixed {
        Fixed::Amplitude(a) => {
            w0[ARTICULATION] = a;
            x[6]
        }
        Fixed::Speed(u) => {
            w0[ARTICULATION] = x[6];
            u
        }
    };
    (w0, x[5], u)
}

/// The scale of each unknown, for the differences and the convergence test.
fn scales() -> DVector<f64> {
    DVector::from_vec(vec![0.1, 0.01, 1e-3, 1e-3, 1e-3, 1.0, 0.1])
}

/// The periodic orbit fixed by `fixed` near the guess (w0, T, u), by Newton's method on φ_T(w0) − w0 = 0 (its
/// Jacobian by central differences), then its multipliers.
pub fn shoot(
    template: &CarTrailer,
    fixed: Fixed,
    guess: (RelativeState, f64, f64),
) -> Result<Orbit, String> {
    let residual = |x: &DVector<f64>| -> Result<DVector<f64>, String> {
        let (w0, period, u) = unpack(fixed, x);
        let w1 = flow(template, u, &w0, period)?;
        Ok(DVector::from_column_slice((w1 - w0).as_slice()))
    };
    let scale = scales();
    let mut x = pack(fixed, &guess.0, guess.1, guess.2);
    for _ in 0..12 {
        let r = residual(&x)?;
        let mut jac = DMatrix::zeros(7, 7);
        for j in 0..7 {
            let h = 1e-6 * scale[j];
            let mut up = x.clone();
            up[j] += h;
            let mut down = x.clone();
            down[j] -= h;
            jac.set_column(j, &((residual(&up)? - residual(&down)?) / (2.0 * h)));
        }
        let step = jac
            .svd(true, true)
            .solve(&(-&r), 1e-12)
            .map_err(|e| format!("the shooting's Newton step failed: {e}"))?;
        x += &step;
        if step
            .iter()
            .zip(scale.iter())
            .all(|(s, c)| s.abs() < 1e-9 * c)
            || r.amax() < 1e-13
        {
            let (w0, period, u) = unpack(fixed, &x);
            return Ok(Orbit {
                u,
                period,
                w0,
                multipliers: multipliers(template, u, &w0, period)?,
            });
        }
    }
    Err(format!(
        "the shooting at {fixed:?} did not converge from {guess:?}"
    ))
}

/// The monodromy matrix's eigenvalues, by decreasing modulus: ∂φ_T/∂w0 by central differences.
fn multipliers(
    template: &CarTrailer,
    u: f64,
    w0: &RelativeState,
    period: f64,
) -> Result<Vec<Complex<f64>>, String> {
    let nominal = [0.1, 0.01, 1e-3, 1e-3, 0.01, 0.01, 1e-3];
    let mut m = DMatrix::zeros(7, 7);
    for j in 0..7 {
        let h = 1e-6 * nominal[j];
        let mut up = *w0;
        up[j] += h;
        let mut down = *w0;
        down[j] -= h;
        let column =
            (flow(template, u, &up, period)? - flow(template, u, &down, period)?) / (2.0 * h);
        m.set_column(j, &DVector::from_column_slice(column.as_slice()));
    }
    let mut values: Vec<_> = m.complex_eigenvalues().iter().copied().collect();
    values.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    Ok(values)
}

/// The orbit the normal form predicts near the Hopf point of `template` ([`CarTrailer::hopf`]): at articulation
/// amplitude `amplitude`, the speed where −μ/κ gives it, the state on the critical mode where the articulation
/// peaks, the period 2π/ω.
pub fn from_normal_form(
    template: &CarTrailer,
    critical_speed: f64,
    amplitude: f64,
) -> Result<(RelativeState, f64, f64), String> {
    let at = |u: f64| {
        let mut m = *template;
        m.car.params.u = u;
        m
    };
    let hopf = at(critical_speed).hopf()?;
    let p_theta = hopf.p[ARTICULATION];
    let rho = amplitude / (2.0 * p_theta.norm());
    let turn = p_theta.conj() / p_theta.norm();
    let w0 = RelativeState::from_fn(|k, _| 2.0 * rho * (turn * hopf.p[k]).re);
    // μ(u) ≈ μ'(u_c) (u − u_c) and μ = −κ ρ.
    let h = 1e-4 * critical_speed;
    let dmu = (at(critical_speed + h).leading_eigenvalue().re
        - at(critical_speed - h).leading_eigenvalue().re)
        / (2.0 * h);
    let u = critical_speed - hopf.kappa * rho / dmu;
    Ok((w0, std::f64::consts::TAU / hopf.lambda.im, u))
}

/// The branch of orbits from the Hopf point at `critical_speed` to the speed `u_end`: first with the amplitude
/// as its parameter (by factors of 1.17 from `first_amplitude`, through the fold in u), then, where the branch
/// has turned steep in u (more than 10 m/s per rad), with the speed (by steps of 0.5 m/s); each orbit shot from
/// the two before, extrapolated linearly.
pub fn branch(
    template: &CarTrailer,
    critical_speed: f64,
    first_amplitude: f64,
    u_end: f64,
) -> Result<Vec<Orbit>, String> {
    let mut orbits: Vec<Orbit> = Vec::new();
    let first = from_normal_form(template, critical_speed, first_amplitude)?;
    orbits.push(shoot(template, Fixed::Amplitude(first_amplitude), first)?);
    let mut fixed = Fixed::Amplitude(first_amplitude * 1.17);
    loop {
        let guess = match orbits.as_slice() {
            [only] => {
                let a = match fixed {
                    Fixed::Amplitude(a) => a,
                    Fixed::Speed(_) => unreachable!("the branch starts by amplitude"),
                };
                (only.w0 * (a / only.amplitude()), only.period, only.u)
            }
            [.., before, last] => {
                let s = match fixed {
                    Fixed::Amplitude(a) => {
                        (a - last.amplitude()) / (last.amplitude() - before.amplitude())
                    }
                    Fixed::Speed(u) => (u - last.u) / (last.u - before.u),
                };
                (
                    last.w0 + (last.w0 - before.w0) * s,
                    last.period + (last.period - before.period) * s,
                    last.u + (last.u - before.u) * s,
                )
            }
            [] => unreachable!("the first orbit is shot above"),
        };
        let orbit = shoot(template, fixed, guess)?;
        let (u, a) = (orbit.u, orbit.amplitude());
        let last = orbits.last().expect("one orbit at least");
        let steep = ((u - last.u) / (a - last.amplitude())).abs() > 10.0 && u > last.u;
        orbits.push(orbit);
        if u >= u_end {
            return Ok(orbits);
        }
        fixed = match fixed {
            Fixed::Amplitude(a) if !steep => Fixed::Amplitude(a * 1.17),
            _ => Fixed::Speed((u + 0.5).min(u_end)),
        };
    }
}

/// The orbits of `branch` at speed `u`: for each pair of neighbours that brackets it, the amplitude and the
/// period interpolated linearly, and whether the nearer of the two is stable.
pub fn at_speed(branch: &[Orbit], u: f64) -> Vec<(f64, f64, bool)> {
    branch
        .windows(2)
        // Half-open, so that a speed at an orbit of the branch is found once on each side of it that is not an
        // end.
        .filter(|w| (w[0].u <= u && u < w[1].u) || (w[1].u < u && u <= w[0].u))
        .map(|w| {
            let s = (u - w[0].u) / (w[1].u - w[0].u);
            let nearer = if s < 0.5 { &w[0] } else { &w[1] };
            (
                w[0].amplitude() + s * (w[1].amplitude() - w[0].amplitude()),
                w[0].period + s * (w[1].period - w[0].period),
                nearer.is_stable(),
            )
        })
        .collect()
}

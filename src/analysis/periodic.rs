//! Periodic orbits of the full nonlinear model (the shimmy limit cycles) by shooting on the Poincaré section
//! q_L = 0 crossed upwards, with Newton's method on the return map, and their Floquet multipliers from the
//! variational equations.
//!
//! The section is a switching surface, so the event-aware integration of [`Simulation`] locates the return
//! exactly. The vector field is continuous across q_L = 0 (F and M are C¹ there), so the saltation matrix at
//! that crossing is the identity and the monodromy matrix is the variational flow itself.

use nalgebra::{Complex, Matrix2, Matrix3, SVector, Vector2};

use crate::dynamics::{Dynamics, State, OMEGA, PSI, QL};
use crate::integrator::{bisect, Dop853, Tolerances};
use crate::params::Parameters;
use crate::simulation::{Simulation, NOMINALS};
use crate::tyre::{Region, Surface};

/// A periodic orbit at one speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodicOrbit {
    /// Towing speed, m/s.
    pub speed: f64,
    /// The point where the orbit crosses q_L = 0 upwards.
    pub start: State,
    /// Period, s.
    pub period: f64,
    /// |P(y) − y| of the return map at the solution.
    pub residual: f64,
    /// max |ψ|, rad.
    pub max_psi: f64,
    /// max |Ω|, rad/s.
    pub max_omega: f64,
    /// max |q_L|, m.
    pub max_ql: f64,
    /// Eigenvalues of the monodromy matrix.
    pub multipliers: [Complex<f64>; 3],
}

impl PeriodicOrbit {
    /// The multiplier that belongs to the flow direction (closest to 1).
    pub fn trivial_multiplier(&self) -> Complex<f64> {
        *self
            .multipliers
            .iter()
            .min_by(|a, b| (**a - 1.0).norm().total_cmp(&(**b - 1.0).norm()))
            .expect("three multipliers")
    }

    /// Orbitally stable when every non-trivial multiplier lies inside the unit circle.
    pub fn is_stable(&self) -> bool {
        let trivial = self.trivial_multiplier();
        let mut skipped = false;
        self.multipliers.iter().all(|m| {
            if !skipped && *m == trivial {
                skipped = true;
                true
            } else {
                m.norm() < 1.0
            }
        })
    }
}

/// Integration tolerance of the shooting (the residual it can reach is a few times this).
pub const SHOOTING_TOLERANCE: f64 = 1e-12;

/// One return to the section from (ψ0, Ω0, 0): the return point, the time it takes and the maxima on the way
/// (sampled every `period_guess`/4000).
fn first_return(
    p: &Parameters,
    v: f64,
    y: Vector2<f64>,
    period_guess: f64,
) -> Result<(State, f64, [f64; 3]), String> {
    let mut sim = Simulation::new(*p, v, State::new(y[0], y[1], 0.0), 0.0, SHOOTING_TOLERANCE);
    let dt = period_guess / 4000.0;
    let mut maxima = [0.0f64; 3];
    let mut returned: Option<(f64, State)> = None;
    let mut k = 0u64;
    while returned.is_none() {
        k += 1;
        if k as f64 * dt > 20.0 * period_guess {
            return Err(format!(
                "no return to qL = 0 within {} s at V = {v}",
                20.0 * period_guess
            ));
        }
        sim.advance_to(k as f64 * dt, |e| {
            if returned.is_none() && e.surface == Surface::Zero && e.to == Region::AdhesionPos {
                returned = Some((e.time, e.state));
            }
            false
        })
        .map_err(|e| e.to_string())?;
        let x = sim.state();
        for (m, i) in maxima.iter_mut().zip([PSI, OMEGA, QL]) {
            *m = m.max(x[i].abs());
        }
    }
    let (t, x) = returned.expect("loop ends on a return");
    Ok((x, t, maxima))
}

/// The monodromy matrix: the variational equations Φ′ = J(x)Φ integrated with x′ = f(x) over `t_end`, with
/// the region switched at each crossing located on the dense output.
pub fn monodromy(p: &Parameters, v: f64, x0: State, t_end: f64) -> Matrix3<f64> {
    let dynamics = Dynamics::new(*p);
    let qc = dynamics.tyre.q_crit;
    let pack = |x: &State, phi: &Matrix3<f64>| -> SVector<f64, 12> {
        SVector::<f64, 12>::from_iterator(x.iter().chain(phi.iter()).copied())
    };
    let rhs = |region: Region| {
        move |_t: f64, z: &SVector<f64, 12>| -> SVector<f64, 12> {
            let x = State::new(z[0], z[1], z[2]);
            let phi = Matrix3::from_iterator(z.iter().skip(3).copied());
            pack(
                &dynamics.rhs(region, v, &x),
                &(dynamics.jacobian(region, v, &x) * phi),
            )
        }
    };
    let mut atol = SVector::<f64, 12>::repeat(SHOOTING_TOLERANCE);
    for i in 0..3 {
        atol[i] = NOMINALS[i] * SHOOTING_TOLERANCE;
    }
    let tol = Tolerances {
        rtol: SHOOTING_TOLERANCE,
        atol,
    };
    let mut region = Region::of(x0[QL], qc);
    let z0 = pack(&x0, &Matrix3::identity());
    let mut rk = Dop853::new(0.0, z0, rhs(region)(0.0, &z0), tol);
    loop {
        let mut f = rhs(region);
        rk.step(&mut f)
            .expect("the variational flow of a periodic orbit stays finite");
        let dense = *rk.dense().expect("an accepted step has a dense output");
        // A crossing of one of the region's boundaries inside the step, located on the dense output.
        let outside = |t: f64| Region::of(dense.eval_component(t, QL), qc) != region;
        let t_cross = (1..=8)
            .map(|i| dense.t_start() + (dense.t_end() - dense.t_start()) * i as f64 / 8.0)
            .find(|&t| outside(t) && t <= t_end);
        if let Some(t_hit) = t_cross {
            let (_, t_new) = bisect(dense.t_start(), t_hit, 1e-14, outside);
            let z = dense.eval(t_new);
            region = Region::of(z[QL], qc);
            rk.restart(t_new, z, rhs(region)(t_new, &z));
            continue;
        }
        if dense.t_end() >= t_end {
            let z = dense.eval(t_end);
            return Matrix3::from_iterator(z.iter().skip(3).copied());
        }
    }
}

/// The periodic orbit through the section near (ψ0, Ω0), by Newton's method on the return map (Jacobian by
/// central differences), with its Floquet multipliers.
pub fn shoot(
    p: &Parameters,
    v: f64,
    guess: Vector2<f64>,
    period_guess: f64,
) -> Result<PeriodicOrbit, String> {
    let map = |y: Vector2<f64>| -> Result<(Vector2<f64>, f64, [f64; 3]), String> {
        let (x, t, maxima) = first_return(p, v, y, period_guess)?;
        Ok((Vector2::new(x[PSI], x[OMEGA]), t, maxima))
    };
    let mut y = guess;
    for _ in 0..40 {
        let (py, period, maxima) = map(y)?;
        let residual = py - y;
        if residual.norm() < 1e-11 {
            let start = State::new(y[0], y[1], 0.0);
            let multipliers = monodromy(p, v, start, period).complex_eigenvalues();
            return Ok(PeriodicOrbit {
                speed: v,
                start,
                period,
                residual: residual.norm(),
                max_psi: maxima[0],
                max_omega: maxima[1],
                max_ql: maxima[2],
                multipliers: [multipliers[0], multipliers[1], multipliers[2]],
            });
        }
        let mut jac = Matrix2::zeros();
        for j in 0..2 {
            let h = 1e-6 * y[j].abs().max(1e-4);
            let mut e = Vector2::zeros();
            e[j] = h;
            let (plus, ..) = map(y + e)?;
            let (minus, ..) = map(y - e)?;
            jac.set_column(j, &((plus - minus) / (2.0 * h) - e / h));
        }
        y -= jac
            .lu()
            .solve(&residual)
            .ok_or_else(|| format!("singular return-map Jacobian at V = {v}"))?;
    }
    Err(format!(
        "Newton's method on the return map did not converge at V = {v}"
    ))
}

/// A starting point for [`shoot`]: the section point of a long simulation from a small disturbance, with the
/// period between its last two returns.
pub fn settle(p: &Parameters, v: f64, duration: f64) -> Result<(Vector2<f64>, f64), String> {
    let mut sim = Simulation::new(*p, v, State::new(0.05, 0.0, 0.0), 0.0, 1e-10);
    let mut returns: Vec<(f64, State)> = Vec::new();
    sim.advance_to(duration, |e| {
        if e.surface == Surface::Zero && e.to == Region::AdhesionPos {
            returns.push((e.time, e.state));
        }
        false
    })
    .map_err(|e| e.to_string())?;
    match returns.as_slice() {
        [.., (t0, _), (t1, x)] => Ok((Vector2::new(x[PSI], x[OMEGA]), t1 - t0)),
        _ => Err(format!(
            "no sustained oscillation at V = {v} within {duration} s"
        )),
    }
}

/// The limit cycle at speed `v`: [`settle`] for 60 s from a small disturbance, then [`shoot`].
pub fn limit_cycle(p: &Parameters, v: f64) -> Result<PeriodicOrbit, String> {
    let (guess, period) = settle(p, v, 60.0)?;
    shoot(p, v, guess, period)
}

impl PeriodicOrbit {
    /// `points` states evenly spaced in time over one period, from [`PeriodicOrbit::start`].
    pub fn trace(&self, p: &Parameters, points: usize) -> Result<Vec<State>, String> {
        let mut sim = Simulation::new(*p, self.speed, self.start, 0.0, SHOOTING_TOLERANCE);
        let mut out = vec![self.start];
        for k in 1..points {
            let t = self.period * k as f64 / (points - 1).max(1) as f64;
            sim.advance_to(t, |_| false).map_err(|e| e.to_string())?;
            out.push(*sim.state());
        }
        Ok(out)
    }
}

/// Natural-parameter continuation: the orbit at each of `speeds` in turn, each started from the one before.
/// Stops at the first speed where Newton fails (the branch ends or turns) and returns what it found.
pub fn continue_branch(
    p: &Parameters,
    from: &PeriodicOrbit,
    speeds: &[f64],
    progress: &mut dyn FnMut(&PeriodicOrbit),
) -> Vec<PeriodicOrbit> {
    let mut last = *from;
    let mut out = Vec::with_capacity(speeds.len());
    for &v in speeds {
        let guess = Vector2::new(last.start[PSI], last.start[OMEGA]);
        match shoot(p, v, guess, last.period) {
            Ok(orbit) => {
                progress(&orbit);
                out.push(orbit);
                last = orbit;
            }
            Err(_) => break,
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_shimmy_is_a_stable_periodic_orbit_with_a_trivial_multiplier_of_one() {
        let p = Parameters::default();
        let (guess, period) = settle(&p, 1.0, 60.0).unwrap();
        let orbit = shoot(&p, 1.0, guess, period).unwrap();
        assert!(orbit.residual < 1e-10, "{}", orbit.residual);
        assert!(
            (orbit.trivial_multiplier() - 1.0).norm() < 1e-8,
            "{:?}",
            orbit.multipliers
        );
        assert!(orbit.is_stable(), "{:?}", orbit.multipliers);
        // The period a long simulation settles to (the other multipliers, 0.67 and 3e-5, make 60 s plenty).
        assert!(
            (orbit.period - period).abs() < 1e-6 * period,
            "{} vs {period}",
            orbit.period
        );
    }
}

//! The strut: a damped linear oscillator m_s y'' + c_s y' + k_s y = F under a force that is held, or ramps at a
//! given rate, over a step. Each step is exact: (y, y', F, F') moves by the matrix exponential of the linear
//! system.

use nalgebra::{Matrix4, Vector4};

/// The largest norm of the system matrix times the step the exact step takes on. nalgebra's exponential picks
/// its scaling from norms of the matrix's 10th power: beyond about 1e30 they overflow, the number of squarings
/// becomes 2⁶⁴ and the step never ends (the fuzzer found a strut state that hung there). A step with the
/// oscillator's rates this far beyond its length is discarded instead.
pub const MAX_RATES_TIMES_STEP: f64 = 1e25;

/// A step whose matrix exponential cannot be formed: the oscillator's rates times the step overflow.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Overflow;

/// The strut's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrutParameters {
    /// Mass, kg.
    pub m_s: f64,
    /// Stiffness, N/m.
    pub k_s: f64,
    /// Damping, N s/m.
    pub c_s: f64,
    /// Towing speed passed on as V, m/s.
    pub speed: f64,
}

impl StrutParameters {
    /// d/dt (y, y', F, F') = A (y, y', F, F'): the oscillator with an affine force.
    pub fn system(&self) -> Matrix4<f64> {
        let (m, k, c) = (self.m_s, self.k_s, self.c_s);
        #[rustfmt::skip]
        let a = Matrix4::new(
            0.0, 1.0, 0.0, 0.0,
            -k / m, -c / m, 1.0 / m, 0.0,
            0.0, 0.0, 0.0, 1.0,
            0.0, 0.0, 0.0, 0.0,
        );
        a
    }

    /// The rule a parameter's value breaks, if any: a positive mass, a stiffness and a damping not negative.
    pub fn rule(name: &str, value: f64) -> Option<&'static str> {
        match name {
            "m_s" if value <= 0.0 => Some("it must be > 0"),
            "k_s" | "c_s" if value < 0.0 => Some("it must be >= 0"),
            _ => None,
        }
    }
}

/// The oscillator's state (y, y', F, F') and the propagator of the step it last took.
#[derive(Clone, Debug)]
pub struct Oscillator {
    /// The parameters.
    pub params: StrutParameters,
    /// (y, y', F, F'): F' is the force's rate over the next step.
    pub state: Vector4<f64>,
    /// The step and its propagator exp(A h), kept while the master keeps its step.
    pub propagator: Propagator,
}

/// exp(A h) for the last step h: a cache, rebuilt when the step or the parameters change, and not part of an FMU
/// state.
#[derive(Clone, Debug, Default)]
pub struct Propagator(Option<(f64, Matrix4<f64>)>);

impl Propagator {
    /// Forgets the cached step (the parameters changed).
    pub fn clear(&mut self) {
        self.0 = None;
    }
}

/// y'' and y''' (the force ramping at F') of the oscillator of `p` in `state` (y, y', F, F').
fn rates(p: &StrutParameters, state: &Vector4<f64>) -> (f64, f64) {
    let a = (state[2] - p.c_s * state[1] - p.k_s * state[0]) / p.m_s;
    (a, (state[3] - p.c_s * a - p.k_s * state[1]) / p.m_s)
}

/// Whether `state` and what the outputs compute from it (y'', y''') are finite: they overflow under legal but
/// extreme values (a mass of 1e-310 kg).
fn finite(p: &StrutParameters, state: &Vector4<f64>) -> bool {
    let (a, jerk) = rates(p, state);
    state.iter().all(|x| x.is_finite()) && a.is_finite() && jerk.is_finite()
}

impl Oscillator {
    /// The lateral acceleration y''.
    pub fn acceleration(&self) -> f64 {
        rates(&self.params, &self.state).0
    }

    /// The jerk y''' with the force ramping at F'.
    pub fn jerk(&self) -> f64 {
        rates(&self.params, &self.state).1
    }

    /// Whether the state and the outputs computed from it are finite.
    pub fn is_finite(&self) -> bool {
        finite(&self.params, &self.state)
    }

    /// Moves the state `h` on, exactly; the force is then held at the value it reached (a rate holds for one
    /// step). `at` is the time reached, which says how finely two steps can differ and still be the same. Legal
    /// but extreme parameters (a mass of 1e-320 kg) can make the rates times the step too large for the matrix
    /// exponential, or the state it reaches not finite ([`Oscillator::is_finite`]): then nothing moves.
    pub fn step(&mut self, h: f64, at: f64) -> Result<(), Overflow> {
        // Steps between communication points t_k = t_0 + k h differ by the round-off of t; a step that close is
        // the same step (the difference is below what the time itself resolves).
        let same = |step: f64| (step - h).abs() <= 4.0 * f64::EPSILON * at.abs().max(h.abs());
        let propagator = match self.propagator.0 {
            Some((step, p)) if same(step) => p,
            _ => {
                let a = self.params.system() * h;
                let norm: f64 = a.iter().map(|x| x.abs()).sum();
                if !norm.is_finite() || norm > MAX_RATES_TIMES_STEP {
                    return Err(Overflow);
                }
                let p = a.exp();
                self.propagator.0 = Some((h, p));
                p
            }
        };
        let mut next = propagator * self.state;
        next[3] = 0.0;
        if !finite(&self.params, &next) {
            return Err(Overflow);
        }
        self.state = next;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// modelDescription.xml's start values.
    fn table() -> StrutParameters {
        StrutParameters {
            m_s: 50.0,
            k_s: 2.0e4,
            c_s: 30.0,
            speed: 1.0,
        }
    }

    /// The closed form of the underdamped oscillator from rest under a constant force F.
    fn step_response(p: &StrutParameters, force: f64, t: f64) -> f64 {
        let omega_n = (p.k_s / p.m_s).sqrt();
        let zeta = p.c_s / (2.0 * (p.k_s * p.m_s).sqrt());
        let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
        let decay = (-zeta * omega_n * t).exp();
        force / p.k_s
            * (1.0 - decay * ((omega_d * t).cos() + zeta * omega_n / omega_d * (omega_d * t).sin()))
    }

    #[test]
    fn a_held_force_gives_the_closed_form_step_response_at_any_step() {
        for h in [1e-3, 0.037, 0.5] {
            let mut s = Oscillator {
                params: table(),
                state: Vector4::new(0.0, 0.0, 100.0, 0.0),
                propagator: Propagator::default(),
            };
            let mut t = 0.0;
            while t < 2.0 {
                t += h;
                s.step(h, t).unwrap();
                let want = step_response(&s.params, 100.0, t);
                assert!(
                    (s.state[0] - want).abs() < 1e-12,
                    "h = {h}, t = {t}: {} vs {want}",
                    s.state[0]
                );
            }
        }
    }

    #[test]
    fn a_ramping_force_is_exact_within_one_step_and_held_after_it() {
        // F = 100 t over [0, 0.3]: the response from rest against 3,000 small steps of the same ramp, each exact.
        let start = |force: f64| Oscillator {
            params: table(),
            state: Vector4::new(0.0, 0.0, force, 100.0),
            propagator: Propagator::default(),
        };
        let mut one = start(0.0);
        one.step(0.3, 0.3).unwrap();
        assert_eq!(one.state[2], 30.0, "the force reached 100 N/s × 0.3 s");
        assert_eq!(one.state[3], 0.0, "and is held after the step");
        let mut fine = start(0.0);
        let n = 3000;
        for k in 0..n {
            fine.state[2] = 100.0 * 0.3 * k as f64 / n as f64;
            fine.state[3] = 100.0;
            fine.step(0.3 / n as f64, 0.3 * (k + 1) as f64 / n as f64)
                .unwrap();
        }
        assert!((one.state[0] - fine.state[0]).abs() < 1e-12 * (1.0 + fine.state[0].abs()));
    }
}

//! The trolley's mechanics, which know nothing of FMI: its body, axle and pins ([`Body`]), the tug's path
//! ([`Tug`]), and the yaw about the drawbar eye H under the casters' loads ([`Rig`]): θ'' from the moment balance
//! about H, the pins' motion, the axle's lateral force.

use std::fmt;

use nalgebra::{Vector2, Vector4};

/// The trolley's body, axle and pins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// Mass, kg.
    pub m_b: f64,
    /// Centre of mass behind H, m.
    pub b: f64,
    /// Moment of inertia about the centre of mass, kg m².
    pub i_b: f64,
    /// Axle behind H, m.
    pub c: f64,
    /// The axle's cornering stiffness, N.
    pub c_a: f64,
    /// King pins behind H, m.
    pub d: f64,
    /// King pins' lateral offset, m: caster 1 at +w, caster 2 at −w.
    pub w: f64,
}

impl Body {
    /// The moment of inertia about H, I_b + m_b b², kg m².
    pub fn inertia_about_h(&self) -> f64 {
        self.i_b + self.m_b * self.b * self.b
    }
}

/// The tug's path: H moves at `speed`, along X until `start`, then its heading's rate ramps to speed × curvature
/// over `ramp` seconds by the smootherstep s(τ) = 6τ⁵ − 15τ⁴ + 10τ³.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tug {
    /// Speed of H, m/s.
    pub speed: f64,
    /// Curvature of the final circle, 1/m (0: straight).
    pub curvature: f64,
    /// Start of the ramp, s.
    pub start: f64,
    /// Its length, s.
    pub ramp: f64,
}

impl Tug {
    /// The heading χ, χ' and χ'' at `t`.
    pub fn heading(&self, t: f64) -> [f64; 3] {
        let rate = self.speed * self.curvature;
        let elapsed = t - self.start;
        if rate == 0.0 || elapsed <= 0.0 {
            return [0.0; 3];
        }
        if elapsed >= self.ramp {
            return [rate * (0.5 * self.ramp + elapsed - self.ramp), rate, 0.0];
        }
        let tau = elapsed / self.ramp;
        let tau2 = tau * tau;
        // ∫ s dt = ramp (τ⁶ − 3τ⁵ + 5τ⁴/2); ds/dt = 30 τ² (1 − τ)² / ramp.
        let integral = self.ramp * tau2 * tau2 * (tau2 - 3.0 * tau + 2.5);
        let s = tau2 * tau * (6.0 * tau2 - 15.0 * tau + 10.0);
        let ds = 30.0 * tau2 * (1.0 - tau) * (1.0 - tau) / self.ramp;
        [rate * integral, rate * s, rate * ds]
    }

    /// H's velocity, acceleration and jerk in ground axes at `t`.
    pub fn motion(&self, t: f64) -> [Vector2<f64>; 3] {
        let [chi, chi_d, chi_dd] = self.heading(t);
        let (sin, cos) = chi.sin_cos();
        let (along, across) = (Vector2::new(cos, sin), Vector2::new(-sin, cos));
        [
            self.speed * along,
            self.speed * chi_d * across,
            self.speed * (chi_dd * across - chi_d * chi_d * along),
        ]
    }
}

/// The axle does not roll forwards: the trolley has jackknifed, outside the axle's linear tyre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jackknife {
    /// When.
    pub t: f64,
    /// The axle centre's forward speed, m/s.
    pub forward: f64,
    /// The trolley's yaw, rad.
    pub theta: f64,
}

impl fmt::Display for Jackknife {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "t = {}: the axle's forward speed is {} m/s (theta = {} rad): the trolley has jackknifed, outside the \
             axle's linear tyre",
            self.t, self.forward, self.theta
        )
    }
}

/// k × a.
pub fn perp(a: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-a.y, a.x)
}

/// The trolley on its tug's path: the yaw θ about H and H's position, (θ, θ', x_H, y_H), under the casters'
/// loads (F_x, F_y, T_z of caster 1, then of caster 2) at the king pins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rig {
    /// The body.
    pub body: Body,
    /// The tug's path.
    pub tug: Tug,
}

impl Rig {
    /// The rule a parameter's value breaks, if any: a positive mass, speed and ramp, an inertia, axle stiffness
    /// and pin distance not negative.
    pub fn rule(name: &str, value: f64) -> Option<&'static str> {
        match name {
            "m_b" | "speed" | "turn_ramp" if value <= 0.0 => Some("it must be > 0"),
            "I_b" | "C_a" | "d" if value < 0.0 => Some("it must be >= 0"),
            _ => None,
        }
    }

    /// Pin `i` relative to H in ground axes, at yaw `theta`.
    pub fn pin(&self, theta: f64, i: usize) -> Vector2<f64> {
        let (sin, cos) = theta.sin_cos();
        let (along, across) = (Vector2::new(cos, sin), Vector2::new(-sin, cos));
        let w = if i == 0 { self.body.w } else { -self.body.w };
        -self.body.d * along + w * across
    }

    /// The axle's lateral force, N: −C_a × (lateral / forward velocity of the axle centre, in trolley axes).
    pub fn axle_force(&self, t: f64, x: &Vector4<f64>) -> Result<f64, Jackknife> {
        let (sin, cos) = x[0].sin_cos();
        let (along, across) = (Vector2::new(cos, sin), Vector2::new(-sin, cos));
        let v = self.tug.motion(t)[0] - self.body.c * x[1] * across;
        let forward = v.dot(&along);
        if forward <= 0.0 || !forward.is_finite() {
            return Err(Jackknife {
                t,
                forward,
                theta: x[0],
            });
        }
        Ok(-self.body.c_a * v.dot(&across) / forward)
    }

    /// θ'' from the moment balance about H: (I_b + m_b b²) θ'' = Σ (r_i × F_i + T_z,i) − c F_a + m_b b a_H·n_b.
    pub fn yaw_acceleration(
        &self,
        t: f64,
        x: &Vector4<f64>,
        loads: &[f64; 6],
    ) -> Result<f64, Jackknife> {
        let body = &self.body;
        let across = Vector2::new(-x[0].sin(), x[0].cos());
        let mut moment = -body.c * self.axle_force(t, x)?
            + body.m_b * body.b * self.tug.motion(t)[1].dot(&across);
        for i in 0..2 {
            let r = self.pin(x[0], i);
            let load = &loads[3 * i..3 * i + 3];
            moment += r.x * load[1] - r.y * load[0] + load[2];
        }
        Ok(moment / self.body.inertia_about_h())
    }

    /// d/dt (θ, θ', x_H, y_H).
    pub fn derivative(
        &self,
        t: f64,
        x: &Vector4<f64>,
        loads: &[f64; 6],
    ) -> Result<Vector4<f64>, Jackknife> {
        let v = self.tug.motion(t)[0];
        Ok(Vector4::new(
            x[1],
            self.yaw_acceleration(t, x, loads)?,
            v.x,
            v.y,
        ))
    }

    /// ∂θ''/∂(each load) at yaw `theta`: r_i × (∂F) and 1 for the torques, over the inertia about H.
    pub fn yaw_acceleration_per_load(&self, theta: f64) -> [f64; 6] {
        let inertia = self.body.inertia_about_h();
        let mut out = [0.0; 6];
        for i in 0..2 {
            let r = self.pin(theta, i);
            out[3 * i] = -r.y / inertia;
            out[3 * i + 1] = r.x / inertia;
            out[3 * i + 2] = 1.0 / inertia;
        }
        out
    }
}

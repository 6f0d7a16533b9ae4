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

    /// Pin `i` relative to H in the trolley's axes (forward, left), m.
    pub fn pin(&self, i: usize) -> Vector2<f64> {
        Vector2::new(-self.d, if i == 0 { self.w } else { -self.w })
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
    /// Straight along X at `speed`.
    pub fn straight(speed: f64) -> Tug {
        Tug {
            speed,
            curvature: 0.0,
            start: 0.0,
            ramp: 1.0,
        }
    }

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

impl Default for Rig {
    /// The trolley of the two-caster example, behind a tug going straight at 1 m/s: 100 kg, its centre 1 m
    /// behind H, 30 kg m², the axle 0.8 m behind H with C_a = 20,000 N, the pins 1.6 m behind H at ±0.3 m. The
    /// Trolley FMU's start values (its tests hold the two equal).
    fn default() -> Rig {
        Rig {
            body: Body {
                m_b: 100.0,
                b: 1.0,
                i_b: 30.0,
                c: 0.8,
                c_a: 20_000.0,
                d: 1.6,
                w: 0.3,
            },
            tug: Tug::straight(1.0),
        }
    }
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

    /// The rule the parameters break together, if any: the trolley must have an inertia about H (I_b and b not
    /// both 0, since m_b > 0).
    pub fn combined_rule(&self) -> Option<String> {
        let inertia = self.body.inertia_about_h();
        (inertia <= 0.0).then(|| {
            format!(
                "I_b + m_b b^2 = {inertia} (I_b = {}, m_b = {}, b = {}): the trolley must have an inertia about H",
                self.body.i_b, self.body.m_b, self.body.b
            )
        })
    }

    /// Pin `i` relative to H in ground axes, at yaw `theta`.
    pub fn pin(&self, theta: f64, i: usize) -> Vector2<f64> {
        let (sin, cos) = theta.sin_cos();
        let (along, across) = (Vector2::new(cos, sin), Vector2::new(-sin, cos));
        let local = self.body.pin(i);
        local.x * along + local.y * across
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

#[cfg(feature = "persist")]
mod persist {
    use super::{Body, Rig, Tug};
    use fmi_runtime::persist_fields;

    persist_fields!(Body {
        m_b,
        b,
        i_b,
        c,
        c_a,
        d,
        w
    });
    persist_fields!(Tug {
        speed,
        curvature,
        start,
        ramp
    });
    persist_fields!(Rig { body, tug });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tug_s_heading_is_the_integral_of_its_rate_and_its_motion_the_derivatives_of_its_heading()
    {
        let tug = Tug {
            speed: 2.0,
            curvature: 0.1,
            start: 1.0,
            ramp: 3.0,
        };
        let h = 1e-5;
        for t in [0.5, 1.0, 1.3, 2.5, 3.9, 4.0, 6.0] {
            let [chi, rate, accel] = tug.heading(t);
            let (lo, hi) = (tug.heading(t - h), tug.heading(t + h));
            assert!(((hi[0] - lo[0]) / (2.0 * h) - rate).abs() < 1e-8, "t = {t}");
            assert!(
                ((hi[1] - lo[1]) / (2.0 * h) - accel).abs() < 1e-7,
                "t = {t}"
            );
            assert!(chi >= 0.0);
            // The velocity's derivative is the acceleration, the acceleration's the jerk.
            let (m_lo, m, m_hi) = (tug.motion(t - h), tug.motion(t), tug.motion(t + h));
            for k in 0..2 {
                let fd = (m_hi[k] - m_lo[k]) / (2.0 * h);
                assert!(
                    (fd - m[k + 1]).norm() < 1e-6,
                    "t = {t}, {k}: {fd} vs {}",
                    m[k + 1]
                );
            }
        }
        // After the ramp: on the circle, V κ.
        assert!((tug.heading(6.0)[1] - 0.2).abs() < 1e-15);
        assert_eq!(Tug::straight(2.0).heading(5.0), [0.0; 3]);
    }

    #[test]
    fn the_pins_sit_d_behind_h_and_w_to_either_side_at_any_yaw() {
        let rig = Rig::default();
        let theta = 0.4_f64;
        let forward = Vector2::new(theta.cos(), theta.sin());
        for (i, side) in [(0, 1.0), (1, -1.0)] {
            let r = rig.pin(theta, i);
            assert!((r.dot(&forward) + 1.6).abs() < 1e-15);
            assert!((perp(forward).dot(&r) - side * 0.3).abs() < 1e-15);
        }
    }
}

//! Eq. (4) for any wheel in the plane: the stretched string's leading-edge deformation q_L moves with the
//! leading edge's lateral velocity and relaxes over the relaxation length σ as the wheel rolls.
//!
//! The paper writes eq. (4) for the towed caster, q_L' = V sin ψ − (a − l) ψ' + (q_L/σ)(q_L ψ' − V cos ψ). For a
//! wheel with heading e_t = (cos χ, sin χ), e_n = k × e_t, yaw rate ω and contact centre P moving at v_P, the
//! leading edge L = P + a e_t moves at v_L = v_P + a ω e_n, and the same law reads
//! q_L' = −v_L·e_n + (q_L/σ)(q_L ω − v_P·e_t): the lateral slip of the leading edge, and the relaxation at the
//! rolling speed v_P·e_t (docs/model.md; for the caster, P is l behind the king pin J, so v_P = v_J − l ω e_n,
//! which gives the paper's form back).

/// A wheel's motion in the plane, in ground axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wheel {
    /// The heading χ of the wheel's rolling direction e_t, rad.
    pub heading: f64,
    /// Its yaw rate ω = χ', rad/s.
    pub yaw_rate: f64,
    /// The velocity of the contact centre P, m/s.
    pub contact_velocity: [f64; 2],
}

/// dq_L/dt by eq. (4) for `wheel`, with the contact patch's half-length `a` and the relaxation length `sigma`.
pub fn deformation_rate(q: f64, sigma: f64, a: f64, wheel: &Wheel) -> f64 {
    let (sin, cos) = wheel.heading.sin_cos();
    let [vx, vy] = wheel.contact_velocity;
    let rolling = vx * cos + vy * sin;
    // v_L·e_n = v_P·e_n + a ω, with e_n = (−sin χ, cos χ).
    let lateral_leading = -vx * sin + vy * cos + a * wheel.yaw_rate;
    -lateral_leading + q / sigma * (q * wheel.yaw_rate - rolling)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wheel_rolling_straight_relaxes_at_its_rolling_speed_and_one_sliding_sideways_deforms() {
        // Rolling along its heading at 2 m/s: q' = −(2/σ) q, the relaxation over σ.
        let rolling = Wheel {
            heading: 0.3,
            yaw_rate: 0.0,
            contact_velocity: [2.0 * 0.3f64.cos(), 2.0 * 0.3f64.sin()],
        };
        let q = 0.01;
        assert!((deformation_rate(q, 0.5, 0.07, &rolling) + 2.0 / 0.5 * q).abs() < 1e-15);
        // Sliding sideways (along e_n) at 1 m/s with no deformation: the leading edge drags the string back.
        let sideways = Wheel {
            heading: 0.3,
            yaw_rate: 0.0,
            contact_velocity: [-0.3f64.sin(), 0.3f64.cos()],
        };
        assert!((deformation_rate(0.0, 0.5, 0.07, &sideways) + 1.0).abs() < 1e-15);
        // Turning on the spot: the leading edge a ahead of P moves at a ω across.
        let turning = Wheel {
            heading: 1.0,
            yaw_rate: 2.0,
            contact_velocity: [0.0, 0.0],
        };
        assert!((deformation_rate(0.0, 0.5, 0.07, &turning) + 0.07 * 2.0).abs() < 1e-15);
    }

    #[test]
    fn the_law_does_not_depend_on_the_ground_axes() {
        // Rotating the whole motion by any angle changes nothing.
        let w = Wheel {
            heading: 0.4,
            yaw_rate: -0.7,
            contact_velocity: [3.0, 0.5],
        };
        let base = deformation_rate(0.013, 0.5, 0.07, &w);
        for turn in [0.5f64, 2.0, -2.8] {
            let (s, c) = turn.sin_cos();
            let [x, y] = w.contact_velocity;
            let turned = Wheel {
                heading: w.heading + turn,
                contact_velocity: [c * x - s * y, s * x + c * y],
                ..w
            };
            let got = deformation_rate(0.013, 0.5, 0.07, &turned);
            assert!((got - base).abs() < 1e-14 * base.abs(), "{got} vs {base}");
        }
    }
}

//! The caster's own vertical loads (issue 39; docs/load.md, "The trailer's own loads"): a trailer on its axle and
//! its hitch, pitching quasi-statically as the carrier accelerates it. No suspension, no pitch dynamics: the
//! moments about the king pin J in the vertical plane of the heading.

use crate::dynamics::{Carrier, State, OMEGA, PSI};
use crate::params::Parameters;

/// What the own loads need beyond the caster's mass and lengths: whether they are on (`own_loads` = 1), the
/// heights above the ground of the centre of gravity C (`h_C`) and of the hitch point J (`h_H`), and gravity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pitch {
    pub on: bool,
    pub h_c: f64,
    pub h_h: f64,
    pub gravity: f64,
}

impl Default for Pitch {
    /// Off, with the heights 0 and standard gravity.
    fn default() -> Pitch {
        Pitch {
            on: false,
            h_c: 0.0,
            h_h: 0.0,
            gravity: tyre::load::STANDARD_GRAVITY,
        }
    }
}

/// The axle's load on the ground and the caster's vertical load on the carrier at J, N.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OwnLoads {
    pub axle: f64,
    pub hitch: f64,
}

impl Pitch {
    /// The loads at the caster's yaw ψ and yaw rate Ω on carrier `c`. The free-rolling wheel takes no force along
    /// the heading, so about J only the weight at l_C, the axle's reaction at l and the inertial force −m a_t at
    /// the height h_C − h_H above J turn the caster: N l = m g l_C + m a_t (h_C − h_H), where
    /// a_t = a_J·e_t + l_C Ω² is C's acceleration along the heading e_t = (cos ψ, sin ψ) (C = J − l_C e_t, the
    /// loads' kinematics of docs/coupling.md). The hitch carries the rest, m g − N: braking (a_t < 0) with C above
    /// J moves load from the axle onto the hitch.
    pub fn loads(&self, p: &Parameters, c: &Carrier, x: &State) -> OwnLoads {
        let (sin, cos) = x[PSI].sin_cos();
        let a_t = c.a_x * cos + c.a_y * sin + p.l_c * x[OMEGA] * x[OMEGA];
        self.balance(p, a_t)
    }

    /// [`Pitch::loads`] from the centre of gravity's acceleration `a_t` along the heading: the balance itself,
    /// which the monolithic car and trailer share (`systems::car_trailer::loads`).
    pub fn balance(&self, p: &Parameters, a_t: f64) -> OwnLoads {
        let weight = p.m * self.gravity;
        let axle = (weight * p.l_c + p.m * a_t * (self.h_c - self.h_h)) / p.l;
        OwnLoads {
            axle,
            hitch: weight - axle,
        }
    }

    /// ∂N/∂(ψ, Ω, a_x, a_y) of the axle load N of [`Pitch::loads`] (the hitch's load is m g − N).
    pub fn axle_partials(&self, p: &Parameters, c: &Carrier, x: &State) -> [f64; 4] {
        let (sin, cos) = x[PSI].sin_cos();
        let lever = p.m * (self.h_c - self.h_h) / p.l;
        [
            lever * (c.a_y * cos - c.a_x * sin),
            lever * 2.0 * p.l_c * x[OMEGA],
            lever * cos,
            lever * sin,
        ]
    }
}

//! The car's and the trailer's axle loads at rest, and the tyres at them (issue 39; docs/load.md,
//! docs/car-trailer.md "Loads that follow the nose load").
//!
//! The trailer rests on its axle and on the hitch: about the hitch, its axle carries m_T g l_C / l and the hitch
//! the rest, the nose load N = m_T g (l − l_C) / l. The car carries its weight and N at the hitch, l_h behind G;
//! about the front axle its rear axle carries (m g l_f + N (l_f + l_h)) / (l_f + l_r), the front the rest. The
//! axles' brush parameters are given at the loads of a reference combination (the issue's, at l_C = 2.8 m: the
//! μF_z of the issue are these loads with μ = 1, to 0.2%) and follow the load by [`LoadLaw`] elsewhere. At the
//! reference combination every tyre is the one given, bit for bit.

use caster_wheel::params::Parameters;
use caster_wheel::tyre::{Brush, LoadLaw};

use super::{trailer_brush, trailer_parameters, CarParameters};

/// Standard gravity, m/s².
pub const GRAVITY: f64 = caster_wheel::tyre::load::STANDARD_GRAVITY;

/// Vertical loads at rest, N.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxleLoads {
    pub front: f64,
    pub rear: f64,
    pub trailer: f64,
    /// The trailer's nose load on the hitch.
    pub nose: f64,
}

/// The loads of the car `car` towing `trailer`, at rest on level ground (the module's balance).
pub fn static_loads(car: &CarParameters, trailer: &Parameters) -> AxleLoads {
    loads_in_motion(car, trailer, &Heights::default(), &Longitudinal::default())
}

/// The heights of the quasi-static pitch balance above the ground, m: the car's centre of gravity, the hitch, the
/// trailer's centre of gravity. Not the (it gives none): a passenger car's 0.55 m, a tow ball's 0.45 m and
/// a loaded caravan's 1.0 m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Heights {
    pub car: f64,
    pub hitch: f64,
    pub trailer: f64,
}

impl Default for Heights {
    fn default() -> Heights {
        Heights {
            car: 0.55,
            hitch: 0.45,
            trailer: 1.0,
        }
    }
}

/// What moves the loads off their static values, each along its own body's axis: the car's centre of gravity's
/// acceleration u' − v r (m/s²), the trailer's centre of gravity's (m/s²), and the trailer's force on the car
/// at the hitch along the car's axis (N; negative pulls the car back).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Longitudinal {
    pub car: f64,
    pub trailer: f64,
    pub hitch: f64,
}

/// The axle loads with the bodies accelerating, by quasi-static pitch (no suspension dynamics; each body's moments
/// in its own vertical plane, the articulation's effect on the lever arms left out). The trailer, about its axle's
/// contact in its own plane: N l = m_T g (l − l_C) − m_T a_T (h_T − h_H), since its free-rolling axle takes no force
/// along its axis and the hitch's force along it is m_T a_T (the trailer pitches nose up by m_T a_T (h_T − h_H) / l
/// when pulled; the CasterWheel's `own_loads` balance, [`caster_wheel::pitch::Pitch::balance`]). The car, about the ground below G, with F_H
/// the hitch's force on the car along the car's axis: its rear axle carries
/// (m g l_f + N (l_f + l_h) + m a h − F_H h_H) / L, the front the rest of m g + N: accelerating loads the rear,
/// braking the front. At rest these are [`static_loads`].
pub fn loads_in_motion(
    car: &CarParameters,
    trailer: &Parameters,
    heights: &Heights,
    motion: &Longitudinal,
) -> AxleLoads {
    let own = caster_wheel::pitch::Pitch {
        on: true,
        h_c: heights.trailer,
        h_h: heights.hitch,
        gravity: GRAVITY,
    }
    .balance(trailer, motion.trailer);
    let nose = own.hitch;
    let pitch = car_physics::AxleLoads {
        h_g: heights.car,
        h_h: heights.hitch,
        gravity: GRAVITY,
        ..car_physics::AxleLoads::default()
    };
    let [front, rear] = pitch.balance(car, motion.car, motion.hitch, nose);
    AxleLoads {
        front,
        rear,
        trailer: own.axle,
        nose,
    }
}

/// The combination's tyres following the axle loads: each axle's brush given at the reference loads, the law's
/// p_Ky2 shared.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FollowingLoads {
    pub reference: AxleLoads,
    pub front: Brush,
    pub rear: Brush,
    pub trailer: Brush,
    pub peak_load_ratio: f64,
}

impl Default for FollowingLoads {
    /// The car and trailer: their tyres at the loads of the default combination (l_C = 2.8 m).
    fn default() -> FollowingLoads {
        let car = CarParameters::default();
        FollowingLoads {
            reference: static_loads(&car, &trailer_parameters()),
            front: car.front,
            rear: car.rear,
            trailer: trailer_brush(),
            peak_load_ratio: caster_wheel::tyre::load::DEFAULT_PEAK_LOAD_RATIO,
        }
    }
}

impl FollowingLoads {
    /// `car` and `trailer` with each axle's tyre at its load in this combination.
    pub fn apply(&self, car: &CarParameters, trailer: &Parameters) -> (CarParameters, Parameters) {
        self.at_loads(car, trailer, &static_loads(car, trailer))
    }

    /// `car` and `trailer` with each axle's tyre at `loads`.
    pub fn at_loads(
        &self,
        car: &CarParameters,
        trailer: &Parameters,
        loads: &AxleLoads,
    ) -> (CarParameters, Parameters) {
        let at = |brush: &Brush, nominal: f64, load: f64| {
            LoadLaw {
                nominal_load: nominal,
                peak_load_ratio: self.peak_load_ratio,
            }
            .brush_at(brush, load)
        };
        let car = CarParameters {
            front: at(&self.front, self.reference.front, loads.front),
            rear: at(&self.rear, self.reference.rear, loads.rear),
            ..*car
        };
        let trailer = trailer.with_brush(&at(&self.trailer, self.reference.trailer, loads.trailer));
        (car, trailer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_loads_balance_the_weights_and_their_moments() {
        let (car, trailer) = (CarParameters::default(), trailer_parameters());
        let loads = static_loads(&car, &trailer);
        // Vertical balance of the whole combination, and the moments of each body about its own centre of
        // gravity (the car's: the axles' loads up ahead of and behind G, the nose load down behind; the
        // trailer's: the hitch l_C ahead of C, the axle l − l_C behind).
        let weight = (car.m + trailer.m) * GRAVITY;
        assert!((loads.front + loads.rear + loads.trailer - weight).abs() < 1e-9 * weight);
        let car_moment = loads.front * car.l_f - loads.rear * car.l_r + loads.nose * car.l_h;
        assert!(car_moment.abs() < 1e-9 * weight, "{car_moment}");
        let trailer_moment = loads.nose * trailer.l_c - loads.trailer * (trailer.l - trailer.l_c);
        assert!(trailer_moment.abs() < 1e-9 * weight, "{trailer_moment}");
        // The μF_z are these loads with μ = 1, to 0.2%.
        for (load, given) in [
            (loads.front, car.front.sliding_force),
            (loads.rear, car.rear.sliding_force),
            (loads.trailer, trailer_brush().sliding_force),
        ] {
            assert!((load / given - 1.0).abs() < 2e-3, "{load} against {given}");
        }
    }

    #[test]
    fn in_motion_the_loads_balance_each_body_s_moments_about_its_centre_of_gravity() {
        // Written about the ground below G and the trailer's axle; checked about each centre of gravity, where
        // the d'Alembert forces have no moment and the ground's longitudinal forces do: the car's X_t = m a − F_H
        // at its axles, none at the free-rolling trailer axle, whose balance along its axis is −F_H = m_T a_T.
        let (car, trailer, h) = (
            CarParameters::default(),
            trailer_parameters(),
            Heights::default(),
        );
        for (a, a_t) in [(2.5, 2.0), (-6.0, -6.5), (0.7, -1.2)] {
            let f_h = -trailer.m * a_t;
            let motion = Longitudinal {
                car: a,
                trailer: a_t,
                hitch: f_h,
            };
            let loads = loads_in_motion(&car, &trailer, &h, &motion);
            let weight = (car.m + trailer.m) * GRAVITY;
            assert!((loads.front + loads.rear + loads.trailer - weight).abs() < 1e-9 * weight);
            let x_t = car.m * a - f_h;
            let car_moment = -h.car * x_t - car.l_f * loads.front
                + car.l_r * loads.rear
                + (h.hitch - h.car) * f_h
                - car.l_h * loads.nose;
            assert!(car_moment.abs() < 1e-9 * weight, "car {car_moment}");
            let trailer_moment = -(h.hitch - h.trailer) * f_h - trailer.l_c * loads.nose
                + (trailer.l - trailer.l_c) * loads.trailer;
            assert!(
                trailer_moment.abs() < 1e-9 * weight,
                "trailer {trailer_moment}"
            );
        }
        // Braking loads the car's front and, the trailer's centre of gravity above the hitch, the nose.
        let braking = loads_in_motion(
            &car,
            &trailer,
            &h,
            &Longitudinal {
                car: -5.0,
                trailer: -5.0,
                hitch: trailer.m * 5.0,
            },
        );
        let rest = static_loads(&car, &trailer);
        assert!(braking.front > rest.front && braking.rear < rest.rear && braking.nose > rest.nose);
    }

    #[test]
    fn off_the_straight_line_the_trailer_pitches_as_the_caster_wheel_s_own_loads_say() {
        // The trailer's balance in its own plane, against caster_wheel::pitch's loads from the hitch's acceleration
        // and the yaw rate (the centre of gravity's acceleration along the heading that the monolithic model
        // passes): the car's pull along its own axis does not enter it.
        let (car, trailer, h) = (
            CarParameters::default(),
            trailer_parameters(),
            Heights::default(),
        );
        let pitch = caster_wheel::pitch::Pitch {
            on: true,
            h_c: h.trailer,
            h_h: h.hitch,
            gravity: GRAVITY,
        };
        for (a_x, a_y, psi, omega) in [(-4.0, 1.5, 0.3, 0.2), (2.0, -3.0, -0.1, -0.5)] {
            let x = caster_wheel::dynamics::State::new(psi, omega, 0.0);
            let carrier = caster_wheel::dynamics::Carrier {
                a_x,
                a_y,
                ..Default::default()
            };
            let own = pitch.loads(&trailer, &carrier, &x);
            let a_t = a_x * psi.cos() + a_y * psi.sin() + trailer.l_c * omega * omega;
            for hitch in [0.0, 5000.0, -trailer.m * a_t / psi.cos()] {
                let motion = Longitudinal {
                    car: a_x,
                    trailer: a_t,
                    hitch,
                };
                let loads = loads_in_motion(&car, &trailer, &h, &motion);
                assert!(
                    (loads.nose - own.hitch).abs() < 1e-9 * own.hitch.abs(),
                    "{loads:?} {own:?}"
                );
                assert!(
                    (loads.trailer - own.axle).abs() < 1e-9 * own.axle,
                    "{loads:?} {own:?}"
                );
            }
        }
    }

    #[test]
    fn at_the_reference_combination_the_tyres_are_the_ones_given() {
        let following = FollowingLoads::default();
        let (car, trailer) = (CarParameters::default(), trailer_parameters());
        assert_eq!(following.apply(&car, &trailer), (car, trailer));
        // A centre of gravity further back: less nose load, a lighter car rear and a heavier trailer axle.
        let back = Parameters {
            l_c: 2.9,
            ..trailer
        };
        let (car_back, trailer_back) = following.apply(&car, &back);
        assert!(car_back.rear.sliding_force < car.rear.sliding_force);
        assert!(car_back.front.sliding_force > car.front.sliding_force);
        assert!(trailer_back.f1 == trailer.f1 && trailer_back.q_crit() > trailer.q_crit());
    }
}

#[cfg(test)]
mod stability {
    use super::*;
    use crate::car_trailer::CarTrailer;
    use crate::PiecewiseSystem;

    /// The first loss of stability on 1–60 m/s, and whether it is a divergence (a real eigenvalue).
    fn first_loss(car: CarParameters, trailer: Parameters) -> (f64, bool) {
        let u = CarTrailer::critical_speeds(car, trailer, 1.0, 60.0)
            .into_iter()
            .find(|c| c.1)
            .expect("a loss of stability")
            .0;
        let lead = CarTrailer::new(CarParameters { u, ..car }, trailer).leading_eigenvalue();
        (u, lead.im.abs() < 1e-6)
    }

    #[test]
    fn a_nose_load_that_loads_the_car_s_rear_axle_delays_its_divergence() {
        // l_C = 2.5 m: a nose load of 17% of the trailer's weight. Held loads let it push the car's rear sideways
        // without the vertical load that stiffens the rear tyre, and the car diverges (oversteer); with the loads
        // following, the rear axle carries it (C up by the load law's rising side) and the front is unloaded
        // (C down): more understeer, a later divergence.
        let car = CarParameters::default();
        let trailer = Parameters {
            l_c: 2.5,
            ..trailer_parameters()
        };
        let (held, held_diverges) = first_loss(car, trailer);
        let (car_f, trailer_f) = FollowingLoads::default().apply(&car, &trailer);
        let (following, following_diverges) = first_loss(car_f, trailer_f);
        assert!(held_diverges && following_diverges, "{held} {following}");
        assert!(
            following > held + 3.0,
            "held {held} m/s, following {following} m/s"
        );
        assert!(car_f.rear.cornering_stiffness > car.rear.cornering_stiffness);
        assert!(car_f.front.cornering_stiffness < car.front.cornering_stiffness);
    }
}

//! A towed trolley with two swivel casters, as one monolithic model: the reference of the trolley's
//! co-simulations and the linear stability of its straight-line motion (docs/coupling.md, "The trolley").
//!
//! Ground axes x forward, y left, yaw counter-clockwise. A tug moves the drawbar eye H on a prescribed path
//! ([`Tug`], the Trolley FMU's). The trolley is a rigid body pinned at H: one degree of freedom, its yaw θ. It carries a fixed axle
//! c behind H, whose linear tyre pushes along the trolley's lateral axis, and two casters (Table 1's) whose king
//! pins sit d behind H and w to either side. Each caster has its yaw ψ_i, Ω_i and its tyre's q_L,i (eq. 4 with
//! its pin's velocity). The state is z = (θ, θ', ψ_1, Ω_1, q_L1, ψ_2, Ω_2, q_L2).
//!
//! The equations are written twice, independently:
//! - [`TrolleyCasters::rhs_lagrange`]: Lagrange's equations in (θ, ψ_1, ψ_2) with H's motion prescribed: the
//!   kinetic energy of the trolley and both casters, the generalised forces of the tyres, the axle and the king
//!   pins by virtual work, and the 3 × 3 mass matrix solved;
//! - [`TrolleyCasters::rhs_newton_euler`]: what the co-simulation computes: each caster as the FMU's own model on
//!   its pin's motion ([`Dynamics::rhs_carried`], [`Dynamics::loads`]), and the trolley's moment balance about H
//!   with those loads; the pins' accelerations contain θ'', which the loads then contain too, so the balance is
//!   solved for θ''.

use caster_wheel::dynamics::{Carrier, Dynamics, State, OMEGA, PSI, QL};
use caster_wheel::params::Parameters;
use caster_wheel::tyre::Region;
use nalgebra::{Complex, Matrix3, SMatrix, SVector, Vector2, Vector3};
use trolley_physics::perp;
/// The trolley's body, the tug's path and their defaults (the Trolley FMU's start values), as the FMU has them.
pub use trolley_physics::{Body, Rig, Tug};

use crate::piecewise::{stability_changes, PiecewiseSystem};

pub mod delayed_loop;

/// The state (θ, θ', ψ_1, Ω_1, q_L1, ψ_2, Ω_2, q_L2).
pub type TrolleyState = SVector<f64, 8>;

/// Index of the trolley's yaw θ in [`TrolleyState`] (θ' follows).
pub const THETA: usize = 0;

/// Index of caster `i`'s ψ in [`TrolleyState`] (Ω and q_L follow).
pub const fn caster(i: usize) -> usize {
    2 + 3 * i
}

/// The 2-D cross product a × b (its z component).
fn cross(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The unit vectors along and across a body at yaw `angle`.
fn axes(angle: f64) -> (Vector2<f64>, Vector2<f64>) {
    let (sin, cos) = angle.sin_cos();
    (Vector2::new(cos, sin), Vector2::new(-sin, cos))
}

/// The trolley with its two casters behind the tug.
#[derive(Clone, Copy, Debug)]
pub struct TrolleyCasters {
    caster: Dynamics,
    /// The trolley.
    pub body: Body,
    /// The tug's path.
    pub tug: Tug,
}

impl TrolleyCasters {
    /// Casters of `params` (validated already, [`Parameters::validate`]) on `body` behind `tug`.
    pub fn new(params: Parameters, body: Body, tug: Tug) -> TrolleyCasters {
        TrolleyCasters {
            caster: Dynamics::new(params),
            body,
            tug,
        }
    }

    /// Table 1's casters on the Trolley FMU's default trolley, towed straight at `speed`.
    pub fn straight(speed: f64) -> TrolleyCasters {
        TrolleyCasters::new(
            Parameters::default(),
            Rig::default().body,
            Tug::straight(speed),
        )
    }

    /// The casters' equations.
    pub fn caster_dynamics(&self) -> &Dynamics {
        &self.caster
    }

    /// Caster `i`'s king pin: its position relative to H, its velocity and its acceleration (given θ''), in
    /// ground axes.
    fn pin_motion(
        &self,
        t: f64,
        z: &TrolleyState,
        i: usize,
        theta_ddot: f64,
    ) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
        let (theta, theta_dot) = (z[THETA], z[THETA + 1]);
        let (t_b, n_b) = axes(theta);
        let local = self.body.pin(i);
        let r = local.x * t_b + local.y * n_b;
        let v = self.tug.motion(t)[0] + theta_dot * perp(r);
        let a = self.tug.motion(t)[1] + theta_ddot * perp(r) - theta_dot * theta_dot * r;
        (r, v, a)
    }

    /// Caster `i`'s carrier: what its FMU's inputs would be (its pin's velocity and acceleration, the
    /// trolley's yaw and yaw rate).
    pub fn carrier(&self, t: f64, z: &TrolleyState, i: usize, theta_ddot: f64) -> Carrier {
        let (_, v, a) = self.pin_motion(t, z, i, theta_ddot);
        Carrier {
            v: v.x,
            v_y: v.y,
            a_x: a.x,
            a_y: a.y,
            theta: z[THETA],
            theta_dot: z[THETA + 1],
        }
    }

    /// The axle's lateral force along the trolley's lateral axis, N: −C_a × lateral / forward velocity of the
    /// axle centre in trolley axes.
    pub fn axle_force(&self, t: f64, z: &TrolleyState) -> f64 {
        let (t_b, n_b) = axes(z[THETA]);
        let v = self.tug.motion(t)[0] - self.body.c * z[THETA + 1] * n_b;
        -self.body.c_a * v.dot(&n_b) / v.dot(&t_b)
    }

    /// Caster `i`'s (ψ, Ω, q_L).
    fn caster_state(z: &TrolleyState, i: usize) -> State {
        State::new(z[caster(i)], z[caster(i) + 1], z[caster(i) + 2])
    }

    /// dz/dt from Lagrange's equations in (θ, ψ_1, ψ_2) (docs/coupling.md, "The trolley"):
    /// Σ m a·∂r/∂q_j + (rotational inertia terms) = Q_j, with the acceleration of each mass centre written out
    /// from its position as a function of θ, ψ_i and H(t); the generalised forces by virtual work: the tyre's F_i
    /// at the contact point l behind the pin and its M_i, the axle's force at c behind H, and the king pin's
    /// spring and damper between caster and trolley. q_L by eq. (4) with the pin's velocity.
    pub fn rhs_lagrange(&self, t: f64, regions: [Region; 2], z: &TrolleyState) -> TrolleyState {
        let p = &self.caster.params;
        let body = &self.body;
        let theta_dot = z[THETA + 1];
        let (_, n_b) = axes(z[THETA]);
        let a_h = self.tug.motion(t)[1];
        let mut mass = Matrix3::zeros();
        let mut force = Vector3::zeros();
        // The trolley: its centre B = H − b t_b, ∂B/∂θ = −b n_b, a_B = a_H − b θ'' n_b + b θ'² t_b.
        mass[(0, 0)] = body.inertia_about_h();
        force[0] += body.m_b * body.b * a_h.dot(&n_b);
        // The axle's force at A = H − c t_b, ∂A/∂θ = −c n_b.
        force[0] -= body.c * self.axle_force(t, z);
        let mut rates = [0.0; 2];
        for i in 0..2 {
            let x = Self::caster_state(z, i);
            let (psi, omega, q) = (x[PSI], x[OMEGA], x[QL]);
            let (e_t, e_n) = axes(psi);
            let (r, v_pin, _) = self.pin_motion(t, z, i, 0.0);
            // ∂C/∂θ = ∂P/∂θ = k × r; ∂C/∂ψ = −l_C e_n, with C = P − l_C e_t.
            let s = perp(r);
            let g = -p.l_c * e_n;
            // a_C = a_H + θ'' s + ψ'' g − θ'² r + l_C Ω² e_t: the part without the second derivatives.
            let a_known = a_h - theta_dot * theta_dot * r + p.l_c * omega * omega * e_t;
            let j = 1 + i;
            mass[(0, 0)] += p.m * s.dot(&s);
            mass[(0, j)] += p.m * s.dot(&g);
            mass[(j, 0)] += p.m * g.dot(&s);
            mass[(j, j)] += p.m * g.dot(&g) + p.j_c;
            force[0] -= p.m * a_known.dot(&s);
            force[j] -= p.m * a_known.dot(&g);
            // The tyre's force F e_n at K = P − l e_t (∂K/∂θ = s, ∂K/∂ψ = −l e_n) and its torque M.
            let tyre = self.caster.tyre.forces(regions[i], q);
            force[0] += tyre.force * e_n.dot(&s);
            force[j] += -p.l * tyre.force + tyre.torque;
            // The king pin's spring and damper: on the caster, and the opposite on the trolley.
            let pin = -p.k_t * (psi - z[THETA]) - p.d_t * (omega - theta_dot);
            force[j] += pin;
            force[0] -= pin;
            // Eq. (4) with the pin's rolling speed u = v_P·e_t and lateral speed w = −v_P·e_n.
            let (u, w) = (v_pin.dot(&e_t), -v_pin.dot(&e_n));
            rates[i] = w - (p.a - p.l) * omega + q / p.sigma * (q * omega - u);
        }
        let acc = mass
            .cholesky()
            .expect("the mass matrix of a physical system is positive definite")
            .solve(&force);
        TrolleyState::from([
            theta_dot,
            acc[0],
            z[caster(0) + 1],
            acc[1],
            rates[0],
            z[caster(1) + 1],
            acc[2],
            rates[1],
        ])
    }

    /// dz/dt as the co-simulation composes it: each caster is the FMU's model on its pin's motion, and the
    /// trolley turns about H under the casters' loads at the pins, the axle's force and H's acceleration,
    /// (I_b + m_b b²) θ'' = Σ (r_i × F_i + T_z,i) − c F_a + m_b b a_H·n_b. The loads contain θ'' through the
    /// pins' accelerations, affinely, so two trial values of θ'' give it exactly.
    pub fn rhs_newton_euler(&self, t: f64, regions: [Region; 2], z: &TrolleyState) -> TrolleyState {
        let body = &self.body;
        let (_, n_b) = axes(z[THETA]);
        let external =
            -body.c * self.axle_force(t, z) + body.m_b * body.b * self.tug.motion(t)[1].dot(&n_b);
        let residual = |theta_ddot: f64| {
            let mut moment = external;
            for (i, &region) in regions.iter().enumerate() {
                let (r, _, _) = self.pin_motion(t, z, i, theta_ddot);
                let c = self.carrier(t, z, i, theta_ddot);
                let loads = self.caster.loads(region, &c, &Self::caster_state(z, i));
                moment += cross(&r, &Vector2::new(loads.f_x, loads.f_y)) + loads.t_z;
            }
            body.inertia_about_h() * theta_ddot - moment
        };
        let (g0, g1) = (residual(0.0), residual(1.0));
        let theta_ddot = -g0 / (g1 - g0);
        let mut dz = TrolleyState::zeros();
        dz[THETA] = z[THETA + 1];
        dz[THETA + 1] = theta_ddot;
        for (i, &region) in regions.iter().enumerate() {
            let c = self.carrier(t, z, i, theta_ddot);
            let dx = self
                .caster
                .rhs_carried(region, &c, &Self::caster_state(z, i));
            dz.fixed_rows_mut::<3>(caster(i)).copy_from(&dx);
        }
        dz
    }

    /// The casters' inertia as the trolley feels it through the pins' accelerations, kg m²: how much the moment
    /// of their loads about H falls per unit of θ'' (the loads contain m a_C, and a_C the pin's acceleration
    /// θ'' k × r): the casters' side of the loop a_pin → loads → θ'' that a co-simulation closes.
    pub fn loop_inertia(&self, t: f64, z: &TrolleyState) -> f64 {
        let regions = self.regions(z);
        let moment = |theta_ddot: f64| -> f64 {
            (0..2)
                .map(|i| {
                    let (r, _, _) = self.pin_motion(t, z, i, theta_ddot);
                    let c = self.carrier(t, z, i, theta_ddot);
                    let loads = self.caster.loads(regions[i], &c, &Self::caster_state(z, i));
                    cross(&r, &Vector2::new(loads.f_x, loads.f_y)) + loads.t_z
                })
                .sum()
        };
        moment(0.0) - moment(1.0)
    }

    /// The straight line's modes: the eigenvalues of its linearisation ([`PiecewiseSystem::linearization`]), each with what moves in
    /// it. By the trolley's symmetry the casters move in phase (with the trolley) or in anti-phase (the trolley
    /// still: its yaw and the casters' sum are exactly zero in such an eigenvector).
    pub fn modes(&self) -> Vec<Mode> {
        let jac = self.linearization();
        // In (θ, θ', ψ_s, Ω_s, q_s, ψ_a, Ω_a, q_a) with s = (1 + 2)/2 and a = (1 − 2)/2 the Jacobian is block
        // diagonal: a 5 × 5 block of the trolley with the casters in phase and a 3 × 3 one of them in anti-phase.
        let mut to = SMatrix::<f64, 8, 8>::zeros();
        to[(0, 0)] = 1.0;
        to[(1, 1)] = 1.0;
        for k in 0..3 {
            to[(2 + k, 2 + k)] = 0.5;
            to[(2 + k, 5 + k)] = 0.5;
            to[(5 + k, 2 + k)] = 0.5;
            to[(5 + k, 5 + k)] = -0.5;
        }
        let back = to
            .try_inverse()
            .expect("the change of variables is invertible");
        let split = to * jac * back;
        let in_phase = split.fixed_view::<5, 5>(0, 0).into_owned();
        let anti_phase = split.fixed_view::<3, 3>(5, 5).into_owned();
        let mut modes: Vec<Mode> = in_phase
            .complex_eigenvalues()
            .iter()
            .map(|&eigenvalue| Mode {
                eigenvalue,
                kind: symmetric_kind(
                    &in_phase,
                    eigenvalue,
                    self.body.inertia_about_h(),
                    2.0 * self.caster.params.inertia(),
                ),
            })
            .chain(
                anti_phase
                    .complex_eigenvalues()
                    .iter()
                    .map(|&eigenvalue| Mode {
                        eigenvalue,
                        kind: ModeKind::AntiPhase,
                    }),
            )
            .collect();
        modes.sort_by(|a, b| b.eigenvalue.re.total_cmp(&a.eigenvalue.re));
        modes
    }
}

/// In the symmetric block over (θ, θ', ψ_s, Ω_s, q_s): whether the eigenvector of `eigenvalue` (the null vector
/// of A − λI, from its smallest singular value) is the trolley's or the casters': which holds more of the motion's
/// kinetic energy, the trolley turning about H (`trolley_inertia` |θ|²) or the two casters turning about their
/// pins (`casters_inertia` |ψ_s|²). In the trolley's own modes the casters follow it; in the casters' shimmy the
/// trolley hardly yaws.
fn symmetric_kind(
    block: &SMatrix<f64, 5, 5>,
    eigenvalue: Complex<f64>,
    trolley_inertia: f64,
    casters_inertia: f64,
) -> ModeKind {
    let shifted = block.map(|a| Complex::new(a, 0.0))
        - SMatrix::<Complex<f64>, 5, 5>::identity() * eigenvalue;
    let svd = shifted.svd(false, true);
    let v_t = svd.v_t.expect("asked for");
    let smallest = (0..5)
        .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
        .expect("five singular values");
    let vector = v_t.row(smallest);
    if trolley_inertia * vector[0].norm_sqr() > casters_inertia * vector[2].norm_sqr() {
        ModeKind::Trolley
    } else {
        ModeKind::InPhase
    }
}

/// A speed where a mode of the straight line changes stability.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeBoundary {
    /// The mode.
    pub kind: ModeKind,
    /// The speed, m/s.
    pub speed: f64,
    /// |Im λ| there, rad/s (0 for a real eigenvalue).
    pub frequency: f64,
    /// Whether the mode is unstable above this speed.
    pub unstable_above: bool,
}

impl TrolleyCasters {
    /// The largest real part among the modes of `kind` at the straight line, with its eigenvalue.
    pub fn leading(&self, kind: ModeKind) -> Option<Complex<f64>> {
        self.modes()
            .into_iter()
            .filter(|m| m.kind == kind)
            .map(|m| m.eigenvalue)
            .max_by(|a, b| a.re.total_cmp(&b.re))
    }

    /// Where each kind of mode changes stability on (v_min, v_max]: sign changes of its leading real part on
    /// `samples` equal steps, each bisected to 1e-10 m/s.
    pub fn mode_boundaries(&self, v_min: f64, v_max: f64, samples: usize) -> Vec<ModeBoundary> {
        let at = |v: f64| TrolleyCasters {
            tug: Tug::straight(v),
            ..*self
        };
        [ModeKind::Trolley, ModeKind::InPhase, ModeKind::AntiPhase]
            .into_iter()
            .flat_map(|kind| {
                let unstable = move |v: f64| at(v).leading(kind).is_some_and(|l| l.re > 0.0);
                stability_changes(v_min, v_max, samples, 1e-10, unstable)
                    .into_iter()
                    .map(move |(speed, unstable_above)| ModeBoundary {
                        kind,
                        speed,
                        frequency: at(speed).leading(kind).map_or(0.0, |l| l.im.abs()),
                        unstable_above,
                    })
            })
            .collect()
    }
}

impl PiecewiseSystem<8> for TrolleyCasters {
    type Regions = [Region; 2];
    const SCALES: [f64; 8] = [0.1, 1.0, 0.1, 1.0, 0.01, 0.1, 1.0, 0.01];

    /// The regions both casters' q_L lie in.
    fn regions(&self, z: &TrolleyState) -> [Region; 2] {
        let qc = self.caster.tyre.q_crit;
        [0, 1].map(|i| Region::of(z[caster(i) + 2], qc))
    }

    /// [`TrolleyCasters::rhs_lagrange`].
    fn rhs(&self, t: f64, regions: [Region; 2], z: &TrolleyState) -> TrolleyState {
        self.rhs_lagrange(t, regions, z)
    }

    fn straight_regions(&self) -> [Region; 2] {
        [Region::AdhesionPos; 2]
    }
}

/// Which motion an eigenvalue of the straight line belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeKind {
    /// The trolley yaws, and the casters follow it.
    Trolley,
    /// The casters swing together, and the trolley yaws a little with them.
    InPhase,
    /// The casters swing against each other; the trolley does not yaw.
    AntiPhase,
}

/// An eigenvalue of the straight line and its kind.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// The eigenvalue, 1/s.
    pub eigenvalue: Complex<f64>,
    /// What moves.
    pub kind: ModeKind,
}

#[cfg(test)]
mod tests {
    use super::*;
    use caster_wheel::stability;

    /// A state off the straight line, with each caster's q_L in `regions`.
    fn state(regions: [Region; 2], seed: f64) -> TrolleyState {
        let qc = Parameters::default().q_crit();
        let q = |r: Region, k: f64| match r {
            Region::SlidingNeg => -qc * (1.3 + 0.2 * k),
            Region::AdhesionNeg => -qc * (0.4 + 0.1 * k),
            Region::AdhesionPos => qc * (0.3 + 0.2 * k),
            Region::SlidingPos => qc * (1.6 + 0.1 * k),
        };
        TrolleyState::from([
            0.07 * seed,
            -0.3 * seed,
            0.2,
            -1.1 * seed,
            q(regions[0], seed),
            -0.15 * seed,
            0.8,
            q(regions[1], 1.0 - seed),
        ])
    }

    #[test]
    fn lagrange_s_equations_and_the_newton_euler_composition_agree_in_every_region_straight_and_turning(
    ) {
        let turning = Tug {
            speed: 1.3,
            curvature: 0.1,
            start: 0.5,
            ramp: 2.0,
        };
        let all = [
            Region::SlidingNeg,
            Region::AdhesionNeg,
            Region::AdhesionPos,
            Region::SlidingPos,
        ];
        for tug in [Tug::straight(0.9), turning] {
            let model = TrolleyCasters::new(Parameters::default(), Rig::default().body, tug);
            for t in [0.0, 1.0, 1.7, 4.0] {
                for &r1 in &all {
                    for &r2 in &all {
                        for seed in [0.3, 1.0] {
                            let z = state([r1, r2], seed);
                            let a = model.rhs_lagrange(t, [r1, r2], &z);
                            let b = model.rhs_newton_euler(t, [r1, r2], &z);
                            for k in 0..8 {
                                assert!(
                                    (a[k] - b[k]).abs() <= 1e-11 * (1.0 + a[k].abs()),
                                    "t = {t}, {r1:?}/{r2:?}, component {k}: {} vs {}",
                                    a[k],
                                    b[k]
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_anti_phase_boundaries_are_the_single_caster_s_and_the_in_phase_band_lies_inside_them() {
        // With the trolley still, each caster rides a pin that moves straight at V: the anti-phase block is the
        // single caster's linearisation, whose Hopf speeds are the closed form's (0.1646 and 1.6581 m/s).
        let hopf = stability::hopf_speeds(&Parameters::default());
        let boundaries = TrolleyCasters::straight(1.0).mode_boundaries(0.05, 4.0, 400);
        let of = |kind: ModeKind| -> Vec<ModeBoundary> {
            boundaries
                .iter()
                .copied()
                .filter(|b| b.kind == kind)
                .collect()
        };
        let anti = of(ModeKind::AntiPhase);
        assert_eq!(anti.len(), 2, "{boundaries:?}");
        for (b, v) in anti.iter().zip(&hopf) {
            // The central differences of the Jacobian (1e-7) move the speed by about 1e-9.
            assert!((b.speed - v).abs() < 1e-7, "{} vs {v}", b.speed);
        }
        assert!(anti[0].unstable_above && !anti[1].unstable_above);
        // In phase, the casters' lateral forces yaw the trolley, whose axle damps it: a narrower band.
        let in_phase = of(ModeKind::InPhase);
        assert_eq!(in_phase.len(), 2, "{boundaries:?}");
        assert!(
            in_phase[0].speed > anti[0].speed + 1e-3 && in_phase[1].speed < anti[1].speed - 1e-3
        );
        assert!(in_phase.iter().all(|b| b.frequency > 4.0));
        // The trolley's own modes never lose stability here.
        assert!(of(ModeKind::Trolley).is_empty());
        for v in [0.05, 0.5, 1.0, 2.0, 4.0] {
            let lead = TrolleyCasters::straight(v)
                .leading(ModeKind::Trolley)
                .unwrap();
            assert!(lead.re < 0.0, "V = {v}: {lead}");
        }
    }

    #[test]
    fn started_in_anti_phase_the_trolley_stays_still_and_each_caster_is_the_single_towed_caster() {
        // Mirror-symmetric starts stay so: θ = 0 (to round-off), and each caster rides a pin moving straight at
        // V, as in the paper's model, across all its events.
        let v = 1.0;
        let model = TrolleyCasters::straight(v);
        let mut z0 = TrolleyState::zeros();
        z0[caster(0)] = 0.01;
        z0[caster(1)] = -0.01;
        let at: Vec<f64> = (1..=40).map(|k| 0.25 * k as f64).collect();
        let run = model.solve(z0, &at, 1e-11).unwrap();
        let mut single = caster_wheel::simulation::Simulation::new(
            Parameters::default(),
            v,
            State::new(0.01, 0.0, 0.0),
            0.0,
            1e-11,
        );
        for (t, z) in at.iter().zip(&run) {
            single.advance_to(*t, |_| false).unwrap();
            let x = single.state();
            assert!(
                z[THETA].abs() < 1e-13 && z[THETA + 1].abs() < 1e-12,
                "t = {t}: {z}"
            );
            for k in 0..3 {
                assert!(
                    (z[caster(0) + k] - x[k]).abs() < 1e-8,
                    "t = {t}, {k}: {} vs {}",
                    z[caster(0) + k],
                    x[k]
                );
                assert!((z[caster(1) + k] + x[k]).abs() < 1e-8, "t = {t}, {k}");
            }
        }
    }

    #[test]
    fn a_small_in_phase_shimmy_grows_at_the_in_phase_mode_s_rate() {
        // From 1e-6 rad in phase the motion is linear for seconds: its envelope grows as exp(Re λ t) of the
        // in-phase mode, which is slower than the anti-phase one (the trolley's axle takes energy out).
        let v = 1.0;
        let model = TrolleyCasters::straight(v);
        let rate = model.leading(ModeKind::InPhase).unwrap().re;
        let anti = model.leading(ModeKind::AntiPhase).unwrap().re;
        assert!(0.0 < rate && rate < anti);
        let mut z0 = TrolleyState::zeros();
        z0[caster(0)] = 1e-6;
        z0[caster(1)] = 1e-6;
        let at: Vec<f64> = (0..=4000).map(|k| 1e-3 * k as f64 + 2.0).collect();
        let run = model.solve(z0, &at, 1e-11).unwrap();
        // The largest |ψ_1| over a second, three seconds apart, once the faster-decaying modes are gone.
        let peak = |from: f64| {
            at.iter()
                .zip(&run)
                .filter(|(t, _)| **t >= from && **t < from + 1.0)
                .map(|(_, z)| z[caster(0)].abs())
                .fold(0.0, f64::max)
        };
        let measured = (peak(5.0) / peak(2.0)).ln() / 3.0;
        assert!((measured / rate - 1.0).abs() < 0.02, "{measured} vs {rate}");
    }

    #[test]
    fn the_loop_inertia_at_the_straight_line_is_the_casters_effective_inertia_about_h() {
        // At the straight line each caster resists a lateral pin acceleration a with m a − (m l_C)² a / J (its
        // yaw gives way: eq. 1's m l_C a_y term) and a longitudinal one with m; θ'' k × r has the components
        // (−w_i θ'', −d θ'') in trolley axes, and the moment arms are the same.
        let p = Parameters::default();
        let lateral = p.m - (p.m * p.l_c).powi(2) / p.inertia();
        let body = Rig::default().body;
        let want = 2.0 * (lateral * body.d * body.d + p.m * body.w * body.w);
        let got = TrolleyCasters::straight(1.0).loop_inertia(0.0, &TrolleyState::zeros());
        assert!((got / want - 1.0).abs() < 1e-12, "{got} vs {want}");
        assert!(body.inertia_about_h() > 5.0 * got);
    }

    #[test]
    fn the_slow_trolley_mode_is_the_trailer_s_kinematic_one() {
        // A trailer on one axle c behind the hitch, its inertia aside, turns back to the path at the rate V/c.
        for v in [0.05, 0.1, 0.2] {
            let modes = TrolleyCasters::straight(v).modes();
            let slow = modes
                .iter()
                .filter(|m| m.kind == ModeKind::Trolley)
                .map(|m| m.eigenvalue)
                .max_by(|a, b| a.re.total_cmp(&b.re))
                .unwrap();
            let kinematic = -v / Rig::default().body.c;
            assert!(
                slow.im == 0.0 && (slow.re / kinematic - 1.0).abs() < 0.01,
                "V = {v}: {slow}"
            );
        }
    }
}

//! The brush tyre with contact memory (issue 38; docs/memory.md): a rigid carcass whose bristles along the
//! wheel's centre line are laid on the ground at the contact patch's leading edge, stick where they were laid and
//! slide where the parabolic pressure cannot hold them. It has no relaxation length: the patch itself is the
//! memory, the leading edge's ground trace over the 2a of the patch.
//!
//! The patch coordinate x runs along the wheel's heading e_t from the contact centre P (x = +a at the leading
//! edge), the deformation q along e_n (to the left). A bristle whose tip is at ground point G has
//! x = (G − P)·e_t and q = (G − P)·e_n, exact planar geometry. Pressure p(x) = (3 F_z / 4a)(1 − x²/a²) and
//! bristle stiffness k per unit length (C = 2 k a²) bound a bristle to |q| ≤ q_max(x) = μ p(x) / k; where sticking
//! would take it past, the tip slides along e_n and holds |q| = q_max(x), and it sticks again as soon as the
//! sticking motion would take it back inside. The loads on the wheel are F = k ∫ q dx along e_n at P and
//! M = k ∫ x q dx about P.
//!
//! **The discretisation: bristles tracked on the ground** (a Lagrangian grid, the characteristics of the patch's
//! transport equation). One bristle is laid each time the wheel has rolled a cell 2a / N, on the leading edge's
//! ground trace, and is followed by its tip's ground point until it has left the patch. A sticking bristle needs no
//! integration at all: its q and x are those of a fixed point seen from the wheel's present pose, exact for any
//! motion. A sliding one is projected onto its limit along e_n at each pose the patch is advanced to. The loads are
//! the integral of the piecewise-linear q between the bristles (the leading edge's q = 0 and the trace since the
//! last laid bristle included), the parabola itself where both ends of a piece slide on one side. In steady rolling
//! the trace is straight and the projection exact, so the only error is the quadrature's, second order in the
//! cell (`tests`).

use crate::Brush;

/// The memory brush's parameters: bristle stiffness, contact half-length, the limit's peak, and the number of
/// cells the patch is resolved in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MemoryBrush {
    /// Lateral bristle stiffness per unit length k = C / (2 a²), N/m².
    pub k: f64,
    /// Half-length of the contact patch a, m.
    pub a: f64,
    /// The deformation limit at the patch centre, q_max(0) = 3 μF_z / (4 a k), m.
    pub q_peak: f64,
    /// Cells along the patch: a bristle is laid every 2a / cells of rolling.
    pub cells: usize,
}

impl MemoryBrush {
    /// The memory brush of `brush` (its cornering stiffness, sliding force and a; σ is not used: the carcass is
    /// rigid) resolved in `cells` cells.
    pub fn new(brush: &Brush, cells: usize) -> MemoryBrush {
        let a = brush.a;
        let k = brush.cornering_stiffness / (2.0 * a * a);
        MemoryBrush {
            k,
            a,
            q_peak: 3.0 * brush.sliding_force / (4.0 * a * k),
            cells,
        }
    }

    /// The parabolic deformation limit q_max(x), 0 outside the patch.
    pub fn q_max(&self, x: f64) -> f64 {
        let s = x / self.a;
        if s.abs() >= 1.0 {
            0.0
        } else {
            self.q_peak * (1.0 - s * s)
        }
    }

    /// The most bristles a patch holds: one a cell, the one past the trailing edge, and those a yawing wheel
    /// crowds in (a bristle moves along the patch at −v_P·e_t + q ψ', not at the rolling speed).
    pub fn max_bristles(&self) -> usize {
        4 * self.cells + 8
    }

    /// The rolled distance between two bristles, m.
    pub fn spacing(&self) -> f64 {
        2.0 * self.a / self.cells as f64
    }

    /// `q` held to the limit at `x`: (the deformation, whether it is at the limit: past it, or on it to rounding
    /// as a bristle just projected is).
    fn limited(&self, x: f64, q: f64) -> (f64, bool) {
        let limit = self.q_max(x);
        if q.abs() >= limit * (1.0 - 1e-12) {
            (limit.copysign(q), true)
        } else {
            (q, false)
        }
    }
}

/// The wheel's contact centre P (ground axes, m) and heading ψ (rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub p: [f64; 2],
    pub heading: f64,
}

impl Pose {
    /// (x, q) of ground point `g` in the patch: (g − P)·e_t and (g − P)·e_n.
    pub fn local(&self, g: [f64; 2]) -> (f64, f64) {
        self.frame().local(g)
    }

    /// The ground point at (x, q) of the patch: P + x e_t + q e_n.
    pub fn ground(&self, x: f64, q: f64) -> [f64; 2] {
        self.frame().ground(x, q)
    }

    /// The pose with sin ψ and cos ψ computed once, for the many bristles of a patch.
    fn frame(&self) -> Frame {
        let (sin, cos) = self.heading.sin_cos();
        Frame {
            p: self.p,
            sin,
            cos,
        }
    }
}

/// A [`Pose`] with its heading's sine and cosine.
#[derive(Clone, Copy, Debug)]
struct Frame {
    p: [f64; 2],
    sin: f64,
    cos: f64,
}

impl Frame {
    fn local(&self, g: [f64; 2]) -> (f64, f64) {
        let (s, c) = (self.sin, self.cos);
        let (dx, dy) = (g[0] - self.p[0], g[1] - self.p[1]);
        (c * dx + s * dy, -s * dx + c * dy)
    }

    fn ground(&self, x: f64, q: f64) -> [f64; 2] {
        let (s, c) = (self.sin, self.cos);
        [self.p[0] + c * x - s * q, self.p[1] + s * x + c * q]
    }
}

/// A piece of the deformation the loads integrate, from (x, q) to (x, q) towards the trailing edge: straight, or
/// on the limit q = sign q_max(x).
#[derive(Clone, Copy, Debug)]
struct Piece {
    from: (f64, f64),
    to: (f64, f64),
    limit: Option<f64>,
}

/// The patch's loads on the wheel: lateral force F along e_n at P (N) and aligning torque M about P (N m), with
/// the part of the patch's length that slides. The default is none: a wheel off the ground.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PatchLoads {
    pub force: f64,
    pub torque: f64,
    pub sliding_fraction: f64,
}

/// The contact patch: the tips' ground points of the bristles in it, newest first (with the first one that has
/// left it, so that the trailing edge lies between two), and the pose it was last advanced to.
#[derive(Debug, PartialEq)]
pub struct Patch {
    tips: Vec<[f64; 2]>,
    pose: Pose,
}

/// By hand, for `clone_from` to reuse the tips' buffer (a run keeps the patch of each step's start).
impl Clone for Patch {
    fn clone(&self) -> Patch {
        Patch {
            tips: self.tips.clone(),
            pose: self.pose,
        }
    }

    fn clone_from(&mut self, source: &Patch) {
        self.tips.clone_from(&source.tips);
        self.pose = source.pose;
    }
}

impl Patch {
    /// The undeformed patch at `pose`, as if the wheel had rolled along its heading before: a bristle every
    /// spacing from the leading edge back past the trailing edge, each with q = 0.
    pub fn undeformed(brush: &MemoryBrush, pose: Pose) -> Patch {
        let h = brush.spacing();
        let frame = pose.frame();
        let mut tips: Vec<[f64; 2]> = (1..=brush.cells + 1)
            .map(|j| frame.ground(brush.a - j as f64 * h, 0.0))
            .collect();
        // As `advance` leaves a patch: up to the first bristle at or past the trailing edge (with rounding, the
        // cells-th may already be).
        if let Some(past) = tips.iter().position(|&g| frame.local(g).0 <= -brush.a) {
            tips.truncate(past + 1);
        }
        Patch { tips, pose }
    }

    /// Whether a patch (restored from bytes) is one that [`Patch::undeformed`] and [`Patch::advance`] make for
    /// `brush`: a finite pose and tips, at most the bristles a patch holds, every one inside the patch within its
    /// deformation limit, and the last one at or past the trailing edge. Names what is not.
    pub fn check(&self, brush: &MemoryBrush) -> Result<(), String> {
        let Pose { p, heading } = self.pose;
        if !(p.iter().chain(&[heading]).all(|v| v.is_finite())) {
            return Err("the patch's pose is not finite".to_owned());
        }
        if self.tips.len() < 2 || self.tips.len() > brush.max_bristles() {
            return Err(format!(
                "the patch holds {} bristles, where {} cells hold from 2 to {}",
                self.tips.len(),
                brush.cells,
                brush.max_bristles()
            ));
        }
        for (i, &g) in self.tips.iter().enumerate() {
            let (x, q) = self.pose.local(g);
            if !(x.is_finite() && q.is_finite()) {
                return Err(format!("bristle {i} of the patch is not finite"));
            }
            // Every bristle behind the leading edge; past the trailing edge the last one only, and it must be.
            let last = i + 1 == self.tips.len();
            if x > brush.a * (1.0 + 1e-9) || last != (x <= -brush.a) {
                return Err(format!(
                    "bristle {i} of the patch lies at x = {x} m, where the patch is [-{a}, {a}] and only its last \
                     bristle lies past the trailing edge",
                    a = brush.a
                ));
            }
            if q.abs() > brush.q_max(x) * (1.0 + 1e-9) + 1e-15 && x > -brush.a {
                return Err(format!(
                    "bristle {i} of the patch is deformed by q = {q} m at x = {x} m, beyond its limit {} m",
                    brush.q_max(x)
                ));
            }
        }
        Ok(())
    }

    /// The patch of these tips (newest first) at `pose`, as bytes restore one: unchecked ([`Patch::check`]).
    pub fn from_tips(tips: Vec<[f64; 2]>, pose: Pose) -> Patch {
        Patch { tips, pose }
    }

    /// The pose the patch was last advanced to.
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// The tips' ground points, newest first.
    pub fn tips(&self) -> &[[f64; 2]] {
        &self.tips
    }

    /// The bristles the patch lays when advanced to `pose`, newest first: where the leading edge's trace since
    /// the newest bristle (through it, the last pose's edge point and the new one's, straight between them)
    /// passes a spacing, two spacings, ... ahead of the newest, up to the edge.
    fn laid(&self, brush: &MemoryBrush, pose: Pose) -> Vec<[f64; 2]> {
        let h = brush.spacing();
        let frame = pose.frame();
        let mut trace = Vec::with_capacity(3);
        if let Some(&g) = self.tips.first() {
            trace.push((frame.local(g).0, g));
        }
        let from = self.pose.ground(brush.a, 0.0);
        trace.push((frame.local(from).0, from));
        trace.push((brush.a, frame.ground(brush.a, 0.0)));
        let mut laid = Vec::new();
        let mut x = trace[0].0 + h;
        while x <= brush.a {
            if let Some(w) = trace
                .windows(2)
                .find(|w| w[0].0 <= x && x <= w[1].0 && w[1].0 > w[0].0)
            {
                let ((xa, ga), (xb, gb)) = (w[0], w[1]);
                let s = (x - xa) / (xb - xa);
                laid.push([ga[0] + s * (gb[0] - ga[0]), ga[1] + s * (gb[1] - ga[1])]);
            }
            x += h;
        }
        laid.reverse();
        laid
    }

    /// The patch at a new pose, committed: the bristles of [`Patch::laid`] added, the sliding ones projected
    /// onto their limit along e_n, and those behind the first past the trailing edge dropped.
    pub fn advance(&mut self, brush: &MemoryBrush, pose: Pose) {
        let laid = self.laid(brush, pose);
        // In place: the buffer is kept from step to step.
        self.tips.splice(0..0, laid);
        let frame = pose.frame();
        let mut past = None;
        for (i, g) in self.tips.iter_mut().enumerate() {
            let (x, q) = frame.local(*g);
            let (held, sliding) = brush.limited(x, q);
            if sliding {
                *g = frame.ground(x, held);
            }
            if x <= -brush.a {
                past = Some(i);
                break;
            }
        }
        if let Some(past) = past {
            self.tips.truncate(past + 1);
        }
        self.pose = pose;
    }

    /// The patch at the same pose on the tyre at a new vertical load (docs/load.md, "The memory tyre's load"):
    /// `from` the brush it was laid with, `to` the one at the new load (a ∝ √F_z, k and the limit by the load
    /// law). The tips on the ground stay where they are; the carcass is rigid, so where the patch grows the
    /// tread that touches down does so undeformed (q = 0, from the old edges out to the new ones, a bristle every
    /// new spacing, the old edges' deformation kept up to them), and where it shrinks the bristles past the new
    /// edges leave the ground. Every bristle in the patch is then held to the new limit, as `advance` holds it:
    /// the limit is 0 at the edges, so a shrinking patch's edge bristles slide to it. The same brush leaves the
    /// patch as it is, bit for bit.
    pub fn reload(&mut self, from: &MemoryBrush, to: &MemoryBrush) {
        if from == to {
            return;
        }
        let (a0, a1, h) = (from.a, to.a, to.spacing());
        // The deformation as the loads at the old tyre take it, as points newest first: each piece's ends, a
        // piece on the old limit (a parabola, which the bristles between the ends slid onto) at least every new
        // spacing, so that the kinks and the sliding arcs stay where they were when the bristles stick again.
        let mut shape = Vec::with_capacity(self.tips.len() + 8);
        self.integrate(from, self.pose, Some(&mut shape));
        let mut local: Vec<(f64, f64)> = Vec::with_capacity(2 * self.tips.len() + 16);
        // A piece's end is the next one's start (an edge's cut may move its q a rounding).
        let push = |local: &mut Vec<(f64, f64)>, point: (f64, f64)| match local.last_mut() {
            Some(last) if last.0 == point.0 => *last = point,
            _ => local.push(point),
        };
        for p in &shape {
            match p.limit {
                Some(sign) => {
                    let on = |x: f64| (x, sign * from.q_max(x));
                    let arcs = ((p.from.0 - p.to.0).abs() / h).ceil().max(1.0);
                    for j in 0..=arcs as usize {
                        push(
                            &mut local,
                            on(p.from.0 + (p.to.0 - p.from.0) * j as f64 / arcs),
                        );
                    }
                }
                None => {
                    push(&mut local, p.from);
                    push(&mut local, p.to);
                }
            }
        }
        if a1 > a0 {
            // The tread that touches down, undeformed: ahead of the old leading edge up to the new one (excluded:
            // the leading edge is the loads' own point), behind the old trailing edge out to the first bristle
            // past the new one.
            let mut ahead = Vec::new();
            let mut x = a0 + h;
            while x < a1 {
                ahead.push((x, 0.0));
                x += h;
            }
            ahead.reverse();
            local.splice(0..0, ahead);
            // (The old limit held the old trailing edge at 0.)
            push(&mut local, (-a0, 0.0));
            let mut x = -a0 - h;
            while x > -a1 + 0.25 * h {
                local.push((x, 0.0));
                x -= h;
            }
        } else {
            // The bristles past the new edges leave the ground. At the edges the new limit is 0, so the kept
            // deformation meets it on the way there: where the piece out to the edge (towards the old
            // deformation at the edge) crosses the limit, a bristle on it, the rest of the way the limit's parabola
            // (as the loads take a piece with a sliding end).
            let at = |x: f64| value_at(&local, x);
            let (front, back) = (at(a1), at(-a1));
            local.retain(|p| p.0.abs() < a1);
            let kink = |inside: Option<&(f64, f64)>, edge: f64, q_edge: f64| {
                let &(xs, qs) = inside?;
                let sticks = qs.abs() < to.q_max(xs);
                sticks
                    .then(|| to.meets(edge, q_edge, xs, qs, edge, 0.0))
                    .flatten()
            };
            if let Some(k) = kink(local.first(), a1, front) {
                local.insert(0, k);
            }
            if let Some(k) = kink(local.last(), -a1, back) {
                local.push(k);
            }
        }
        local.push((-a1 - 0.25 * h, 0.0));
        let frame = self.pose.frame();
        self.tips.clear();
        self.tips.extend(local.into_iter().map(|(x, q)| {
            let held = if x > -a1 { to.limited(x, q).0 } else { q };
            frame.ground(x, held)
        }));
        // Past or not as the check and `advance` see it: from the ground points, as they will be read.
        if let Some(i) = self.tips.iter().position(|&g| frame.local(g).0 <= -a1) {
            self.tips.truncate(i + 1);
        }
    }

    /// The loads at `pose` without committing it, as [`Patch::advance`] would leave the patch there: the bristles
    /// it would lay, and each bristle as it would stick from its last committed ground point, held to its limit.
    /// Committing a pose does not change the loads at it, so the right-hand side of the wheel's equations is
    /// continuous across the poses the patch is advanced to.
    pub fn loads(&self, brush: &MemoryBrush, pose: Pose) -> PatchLoads {
        self.integrate(brush, pose, None)
    }

    /// [`Patch::loads`], and where `shape` is given the deformation they integrate, piece by piece from the
    /// leading edge back to the trailing edge.
    fn integrate(
        &self,
        brush: &MemoryBrush,
        pose: Pose,
        mut shape: Option<&mut Vec<Piece>>,
    ) -> PatchLoads {
        let a = brush.a;
        let laid = self.laid(brush, pose);
        let mut points = Vec::with_capacity(self.tips.len() + laid.len() + 1);
        points.push((a, 0.0, false));
        let frame = pose.frame();
        for &g in laid.iter().chain(&self.tips) {
            let (x, q) = frame.local(g);
            let (held, sliding) = brush.limited(x, q);
            points.push((x, held, sliding));
        }
        // The leading edge (q = 0 = q_max) is on the limit: where the bristle behind it slides, the piece between
        // slides too (each bristle in it slid as it was laid).
        if points.len() > 1 {
            points[0].1 = 0.0_f64.copysign(points[1].1);
            points[0].2 = points[1].2;
        }
        let (mut force, mut torque, mut sliding_length) = (0.0, 0.0, 0.0);
        for (i, pair) in points.windows(2).enumerate() {
            let (mut x0, mut q0, s0) = pair[0];
            let (mut x1, mut q1, s1) = pair[1];
            // The piece inside [−a, a], cut at the edges (where the limit, and so q, is 0 at a sliding end).
            let cut =
                |x: f64, xa: f64, qa: f64, xb: f64, qb: f64| qa + (qb - qa) * (x - xa) / (xb - xa);
            if x0 > a && x1 < a {
                q0 = cut(a, x0, q0, x1, q1);
                x0 = a;
            }
            if x1 < -a && x0 > -a {
                q1 = cut(-a, x0, q0, x1, q1);
                x1 = -a;
            }
            if x0.abs() > a || x1.abs() > a || x0 == x1 {
                continue;
            }
            // Where the piece passes from sticking to sliding, the sticking side's line (through its end and
            // the point before it) meets the limit inside the piece: each side integrated as what it is, so that
            // the kink costs nothing where the sticking part is straight (steady rolling).
            let before = |k: usize| points.get(k).filter(|p| !p.2).map(|p| (p.0, p.1));
            // (The sliding side's limit is the kink's: at an edge the sliding end's q is a signed 0.)
            let kink = match (s0, s1) {
                (false, true) if i >= 1 => {
                    before(i - 1).and_then(|(xp, qp)| brush.meets(xp, qp, x0, q0, x1, q1))
                }
                (true, false) => {
                    before(i + 2).and_then(|(xp, qp)| brush.meets(xp, qp, x1, q1, x0, q0))
                }
                _ => None,
            };
            let mut piece = |from: (f64, f64), to: (f64, f64), limit: Option<f64>| {
                if let Some(shape) = shape.as_deref_mut() {
                    shape.push(Piece { from, to, limit });
                }
            };
            let (f, m) = if s0 && s1 && q0.signum() == q1.signum() {
                sliding_length += (x0 - x1).abs();
                piece((x0, q0), (x1, q1), Some(q0.signum()));
                brush.limit_integrals(x1, x0, q0.signum())
            } else if let Some((xk, qk)) = kink {
                // From x1 to the kink, and from it to x0, as every piece is taken: one end sticks, the other slides.
                let ((fs, ms), (fl, ml)) = if s0 {
                    sliding_length += (x0 - xk).abs();
                    piece((x0, q0), (xk, qk), Some(qk.signum()));
                    piece((xk, qk), (x1, q1), None);
                    (
                        linear_integrals(x1, q1, xk, qk),
                        brush.limit_integrals(xk, x0, qk.signum()),
                    )
                } else {
                    sliding_length += (xk - x1).abs();
                    piece((x0, q0), (xk, qk), None);
                    piece((xk, qk), (x1, q1), Some(qk.signum()));
                    (
                        linear_integrals(xk, qk, x0, q0),
                        brush.limit_integrals(x1, xk, qk.signum()),
                    )
                };
                (fs + fl, ms + ml)
            } else {
                piece((x0, q0), (x1, q1), None);
                linear_integrals(x1, q1, x0, q0)
            };
            force += f;
            torque += m;
        }
        PatchLoads {
            force: brush.k * force,
            torque: brush.k * torque,
            sliding_fraction: sliding_length / (2.0 * a),
        }
    }
}

impl MemoryBrush {
    /// Where the line through the sticking points (xp, qp) and (xs, qs) meets the limit of the sliding end
    /// (xl, ql)'s side between xs and xl: (x, q) there, if it does.
    fn meets(&self, xp: f64, qp: f64, xs: f64, qs: f64, xl: f64, ql: f64) -> Option<(f64, f64)> {
        // The side of the limit the line meets: the sliding end's, or at an edge, where the limit and so that
        // end's q are 0, the sticking end's.
        let side = if ql != 0.0 { ql } else { qs };
        if xp == xs || side == 0.0 {
            return None;
        }
        let slope = (qs - qp) / (xs - xp);
        let c = side.signum() * self.q_peak;
        // c (1 − x²/a²) = qs + slope (x − xs): A x² + B x + C0 = 0.
        let (a2, b, c0) = (-c / (self.a * self.a), -slope, c - qs + slope * xs);
        let disc = b * b - 4.0 * a2 * c0;
        if disc < 0.0 {
            return None;
        }
        let (lo, hi) = (xs.min(xl), xs.max(xl));
        let root = [
            (-b + disc.sqrt()) / (2.0 * a2),
            (-b - disc.sqrt()) / (2.0 * a2),
        ]
        .into_iter()
        .find(|x| (lo..=hi).contains(x))?;
        // On the limit's side: a line all but vertical (two bristles a rounding apart) gives no root but noise.
        let q = qs + slope * (root - xs);
        (q * c >= 0.0).then_some((root, q))
    }

    /// (∫ q dx, ∫ x q dx) over [x0, x1] of q = sign q_max(x).
    fn limit_integrals(&self, x0: f64, x1: f64, sign: f64) -> (f64, f64) {
        let a2 = self.a * self.a;
        let f = |x: f64| x - x * x * x / (3.0 * a2);
        let m = |x: f64| x * x / 2.0 - x * x * x * x / (4.0 * a2);
        (
            sign * self.q_peak * (f(x1) - f(x0)),
            sign * self.q_peak * (m(x1) - m(x0)),
        )
    }
}

/// The deformation at `x` of the points (x, q), newest first, straight between them: the first piece that holds
/// `x` (0 where none does).
fn value_at(points: &[(f64, f64)], x: f64) -> f64 {
    points
        .windows(2)
        .find(|w| (w[0].0 - x) * (w[1].0 - x) <= 0.0 && w[0].0 != w[1].0)
        .map_or(0.0, |w| {
            let ((xa, qa), (xb, qb)) = (w[0], w[1]);
            qa + (qb - qa) * (x - xa) / (xb - xa)
        })
}

/// (∫ q dx, ∫ x q dx) over [x0, x1] of q linear from q0 to q1.
fn linear_integrals(x0: f64, q0: f64, x1: f64, q1: f64) -> (f64, f64) {
    let dx = x1 - x0;
    (
        0.5 * (q0 + q1) * dx,
        dx * (x0 * (2.0 * q0 + q1) + x1 * (q0 + 2.0 * q1)) / 6.0,
    )
}

#[cfg(test)]
mod tests;

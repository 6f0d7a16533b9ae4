//! Linear stability of the straight-line motion ψ = Ω = q_L = 0 (paper §3).

use nalgebra::Complex;

use crate::dynamics::{Dynamics, State};
use crate::params::Parameters;
use crate::tyre::Region;

/// Coefficients (a2, a1, a0) of the characteristic polynomial λ³ + a2 λ² + a1 λ + a0 of the Jacobian at the
/// origin (docs/model.md's matrix, paper eq. 8 corrected), at towing speed `v`.
pub fn characteristic_polynomial(p: &Parameters, v: f64) -> [f64; 3] {
    let j = p.inertia();
    let c = p.f1 * p.l + p.m1;
    [
        p.d_t / j + v / p.sigma,
        (p.k_t + p.d_t * v / p.sigma + c * (p.l - p.a)) / j,
        v * (p.k_t / p.sigma + c) / j,
    ]
}

/// The oscillatory (Hopf-type) stability boundaries in V from Routh–Hurwitz: a2 a1 = a0 with a1 > 0. Multiplied
/// by J this is the quadratic (d_t/σ²) V² + (d_t²/(Jσ) + c (l − a − σ)/σ) V + d_t (k_t + c (l − a))/J = 0 with
/// c = f1 l + m1. Returns the non-negative roots, ascending.
pub fn hopf_speeds(p: &Parameters) -> Vec<f64> {
    let [qa, qb, qc] = hurwitz_quadratic(p);
    let roots = if qa == 0.0 {
        if qb == 0.0 {
            vec![]
        } else {
            vec![-qc / qb]
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 {
            vec![]
        } else {
            // The numerically stable pair of roots.
            let s = -0.5 * (qb + qb.signum() * disc.sqrt());
            let mut r = vec![s / qa, qc / s];
            r.sort_by(f64::total_cmp);
            r
        }
    };
    roots
        .into_iter()
        .filter(|&v| v >= 0.0 && characteristic_polynomial(p, v)[1] > 0.0)
        .collect()
}

/// (qa, qb, qc) of J (a2 a1 − a0) = qa V² + qb V + qc, the quadratic of [`hopf_speeds`]: J > 0, so it has the sign
/// of the Routh–Hurwitz determinant.
fn hurwitz_quadratic(p: &Parameters) -> [f64; 3] {
    let j = p.inertia();
    let c = p.f1 * p.l + p.m1;
    [
        p.d_t / (p.sigma * p.sigma),
        p.d_t * p.d_t / (j * p.sigma) + c * (p.l - p.a - p.sigma) / p.sigma,
        p.d_t * (p.k_t + c * (p.l - p.a)) / j,
    ]
}

/// The straight line's critical speeds of the FMU's calculated parameters `V_hopf_lower` and `V_hopf_upper`: the
/// Hopf speed at which straight towing loses its stability as V grows (a2 a1 − a0 turns negative: a pair of
/// eigenvalues crosses into the right half-plane, shimmy sets in) and the one at which it regains it (the pair
/// crosses back). Each is 0 where there is no such speed; the lowest onset and the highest end are taken where the
/// quadratic of [`hopf_speeds`] has two of one kind (it cannot: its roots alternate, but a double root counts as
/// neither). With Table 1: 0.1646 and 1.6581 m/s.
pub fn critical_speeds(p: &Parameters) -> (f64, f64) {
    let [qa, qb, _] = hurwitz_quadratic(p);
    let (mut onset, mut end) = (None::<f64>, None::<f64>);
    for v in hopf_speeds(p).into_iter().filter(|&v| v > 0.0) {
        // The side the determinant leaves to: the quadratic's slope at its root.
        let slope = 2.0 * qa * v + qb;
        if slope < 0.0 {
            onset = Some(onset.map_or(v, |o| o.min(v)));
        } else if slope > 0.0 {
            end = Some(end.map_or(v, |e| e.max(v)));
        }
    }
    (onset.unwrap_or(0.0), end.unwrap_or(0.0))
}

/// The caster length of the static (non-oscillatory) stability boundary: a0 = V (k_t/σ + f1 l + m1)/J vanishes
/// at V = 0 and at l = −(m1 + k_t/σ)/f1, where a real eigenvalue crosses zero. (The paper quotes l = −σ; the
/// model's own a0 puts it here.)
pub fn static_boundary_caster_length(p: &Parameters) -> f64 {
    -(p.m1 + p.k_t / p.sigma) / p.f1
}

/// Eigenvalues of the Jacobian at the origin at speed `v`.
pub fn eigenvalues(p: &Parameters, v: f64) -> [Complex<f64>; 3] {
    let jac = Dynamics::new(*p).jacobian(Region::AdhesionPos, v, &State::zeros());
    let ev = jac.complex_eigenvalues();
    [ev[0], ev[1], ev[2]]
}

/// Whether the straight-line motion is asymptotically stable at speed `v` (Routh–Hurwitz).
pub fn is_stable(p: &Parameters, v: f64) -> bool {
    let [a2, a1, a0] = characteristic_polynomial(p, v);
    a2 > 0.0 && a0 > 0.0 && a2 * a1 > a0
}

/// The Hopf speeds of [`hopf_speeds`] along the caster length l = l_C from `l_min` to `l_max` at `n` equal
/// steps, for drawing the boundary in the (V, l) plane (paper Fig. 5) as curves. Where the number of speeds changes
/// between two lengths, the length where it changes is bisected to 1e-12 m and added with its double root, so
/// that the two branches meet at the fold instead of ending a step short of it.
pub fn hopf_boundary_in_caster_length(
    p: &Parameters,
    (l_min, l_max): (f64, f64),
    n: usize,
) -> Vec<(f64, Vec<f64>)> {
    let at = |l: f64| hopf_speeds(&Parameters { l, l_c: l, ..*p });
    let mut rows: Vec<(f64, Vec<f64>)> = Vec::with_capacity(n + 8);
    for i in 0..n {
        let l = l_min + (l_max - l_min) * i as f64 / (n - 1).max(1) as f64;
        let speeds = at(l);
        if let Some((l0, before)) = rows.last().cloned() {
            if before.len().abs_diff(speeds.len()) == 2 {
                // A pair of speeds appears or vanishes in between: bisect to where, and add the pair there and
                // the double root, in the order of l.
                let (mut a, mut b) = (l0, l);
                while b - a > 1e-12 {
                    let mid = 0.5 * (a + b);
                    if at(mid).len() == before.len() {
                        a = mid;
                    } else {
                        b = mid;
                    }
                }
                let vanishes = before.len() > speeds.len();
                let side = if vanishes { a } else { b };
                let pair = at(side);
                let v = 0.5 * (pair[0] + pair[pair.len() - 1]);
                let fold = (0.5 * (a + b), vec![v; pair.len()]);
                if vanishes {
                    rows.extend([(side, pair), fold]);
                } else {
                    rows.extend([fold, (side, pair)]);
                }
            }
        }
        rows.push((l, speeds));
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_boundary_in_the_caster_length_closes_at_its_fold() {
        let p = Parameters::default();
        let rows = hopf_boundary_in_caster_length(&p, (-0.05, 0.3), 351);
        for (l, speeds) in &rows {
            let here = hopf_speeds(&Parameters {
                l: *l,
                l_c: *l,
                ..p
            });
            if here.len() == speeds.len() {
                for (a, b) in here.iter().zip(speeds) {
                    assert!((a - b).abs() < 1e-3, "l = {l}: {here:?} vs {speeds:?}");
                }
            }
        }
        let folds: Vec<&(f64, Vec<f64>)> = rows
            .iter()
            .filter(|(_, v)| v.len() == 2 && v[0] == v[1])
            .collect();
        assert_eq!(folds.len(), 1, "{folds:?}");
        let (l, v) = (folds[0].0, folds[0].1[0]);
        // Just inside the fold the two speeds straddle the double root, a square root's distance apart.
        let inside = hopf_speeds(&Parameters {
            l: l - 1e-8,
            l_c: l - 1e-8,
            ..p
        });
        assert_eq!(inside.len(), 2);
        assert!(
            inside[0] < v && v < inside[1] && inside[1] - inside[0] < 1e-2,
            "{inside:?} around {v}"
        );
        // The rows are in the order of l.
        assert!(rows.windows(2).all(|w| w[0].0 <= w[1].0));
    }

    fn max_real(p: &Parameters, v: f64) -> f64 {
        eigenvalues(p, v)
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    #[test]
    fn eigenvalues_cross_the_imaginary_axis_at_the_routh_hurwitz_speeds() {
        let p = Parameters::default();
        let hopf = hopf_speeds(&p);
        assert_eq!(hopf.len(), 2, "{hopf:?}");
        // docs/model.md: an unstable band below about 2 m/s.
        assert!(hopf[0] > 0.0 && hopf[1] < 2.0, "{hopf:?}");
        for (k, &v) in hopf.iter().enumerate() {
            let dv = 1e-6;
            let (below, at, above) = (max_real(&p, v - dv), max_real(&p, v), max_real(&p, v + dv));
            assert!(at.abs() < 1e-8, "Re λ = {at} at V = {v}");
            // Unstable inside the band, stable outside it.
            if k == 0 {
                assert!(below < 0.0 && above > 0.0, "{below} {above}");
            } else {
                assert!(below > 0.0 && above < 0.0, "{below} {above}");
            }
            // The critical pair is complex: an oscillatory loss of stability.
            let ev = eigenvalues(&p, v);
            assert!(ev.iter().any(|z| z.re.abs() < 1e-8 && z.im.abs() > 1.0));
        }
        assert!(
            !is_stable(&p, 1.0) && is_stable(&p, 6.5) && is_stable(&p, 8.0) && is_stable(&p, 0.1)
        );
        // And the Routh–Hurwitz verdict agrees with the eigenvalues on a grid.
        for i in 1..400 {
            let v = i as f64 * 0.025;
            if hopf.iter().all(|h| (h - v).abs() > 1e-3) {
                assert_eq!(is_stable(&p, v), max_real(&p, v) < 0.0, "V = {v}");
            }
        }
    }

    #[test]
    fn the_papers_figure_7_speeds_are_stable_with_table_1() {
        // docs/model.md: Table 1 as printed does not reproduce the paper's Fig. 7 (V = 6.5 and 8.0 m/s).
        let p = Parameters::default();
        assert!(is_stable(&p, 6.5) && is_stable(&p, 8.0));
        assert!(max_real(&p, 6.5) < 0.0 && max_real(&p, 8.0) < 0.0);
    }

    #[test]
    fn a_real_eigenvalue_crosses_zero_at_the_static_boundary() {
        let p = Parameters::default();
        let l = static_boundary_caster_length(&p);
        for (dl, sign) in [(-1e-4, 1.0), (1e-4, -1.0)] {
            let q = Parameters {
                l: l + dl,
                l_c: l + dl,
                ..p
            };
            let real = eigenvalues(&q, 1.0)
                .iter()
                .filter(|z| z.im.abs() < 1e-12)
                .map(|z| z.re)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                real * sign > 0.0 && real.abs() < 1e-1,
                "l = {}: {real}",
                l + dl
            );
        }
    }
    /// Where max Re λ of the eigenvalues changes sign on V in (0, 60] m/s, bisected to 1e-11 m/s: the onsets
    /// (stable below) and the ends (unstable below). A second method: eigenvalues of the Jacobian, not
    /// Routh–Hurwitz.
    fn crossings_of_the_eigenvalues(p: &Parameters) -> (Vec<f64>, Vec<f64>) {
        let (mut onsets, mut ends) = (vec![], vec![]);
        let grid: Vec<f64> = (1..=6000).map(|i| i as f64 * 0.01).collect();
        for w in grid.windows(2) {
            let (mut a, mut b) = (w[0], w[1]);
            let stable_a = max_real(p, a) < 0.0;
            if stable_a == (max_real(p, b) < 0.0) {
                continue;
            }
            while b - a > 1e-11 {
                let mid = 0.5 * (a + b);
                if (max_real(p, mid) < 0.0) == stable_a {
                    a = mid;
                } else {
                    b = mid;
                }
            }
            if stable_a { &mut onsets } else { &mut ends }.push(0.5 * (a + b));
        }
        (onsets, ends)
    }

    #[test]
    fn the_critical_speeds_are_where_the_eigenvalues_cross_and_0_where_none_do() {
        let table_1 = Parameters::default();
        let (onset, end) = critical_speeds(&table_1);
        // The README's and the paper's band.
        assert!(
            (onset - 0.1646).abs() < 5e-5 && (end - 1.6581).abs() < 5e-5,
            "{onset} {end}"
        );
        let cases = [
            table_1,
            Parameters {
                k_t: 2.0,
                ..table_1
            },
            Parameters {
                d_t: 0.05,
                ..table_1
            },
            Parameters {
                l: 0.15,
                l_c: 0.15,
                ..table_1
            },
            // Damped enough to be stable at every speed, and undamped (a0 and a2 a1 both vanish at V = 0 only).
            Parameters {
                d_t: 2.0,
                ..table_1
            },
            Parameters {
                d_t: 0.0,
                ..table_1
            },
        ];
        let mut seen_none = false;
        for p in cases {
            let (onsets, ends) = crossings_of_the_eigenvalues(&p);
            assert!(onsets.len() <= 1 && ends.len() <= 1, "{onsets:?} {ends:?}");
            let want = (
                onsets.first().copied().unwrap_or(0.0),
                ends.first().copied().unwrap_or(0.0),
            );
            let got = critical_speeds(&p);
            seen_none |= got == (0.0, 0.0);
            assert!(
                (got.0 - want.0).abs() < 1e-8 && (got.1 - want.1).abs() < 1e-8,
                "{p:?}: {got:?} against the eigenvalues' {want:?}"
            );
        }
        assert!(seen_none, "a case without a Hopf speed");
    }
}

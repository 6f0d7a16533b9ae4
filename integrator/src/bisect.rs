//! Event location on a dense output.

/// Bisection for the time where `outside` turns true, given `!outside(t_in)` and `outside(t_out)`. Returns
/// `(t_last_in, t_first_out)`, at most `t_tol` apart (or adjacent floating-point numbers).
pub fn bisect(
    mut t_in: f64,
    mut t_out: f64,
    t_tol: f64,
    outside: impl Fn(f64) -> bool,
) -> (f64, f64) {
    while (t_out - t_in).abs() > t_tol {
        let mid = 0.5 * (t_in + t_out);
        if mid == t_in || mid == t_out {
            break;
        }
        if outside(mid) {
            t_out = mid;
        } else {
            t_in = mid;
        }
    }
    (t_in, t_out)
}

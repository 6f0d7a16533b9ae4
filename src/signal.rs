//! Amplitude and frequency of a sampled oscillation, as read off a simulation of the shimmy.

/// A periodic motion measured over whole periods.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oscillation {
    /// Half the peak-to-peak excursion over the measured periods.
    pub amplitude: f64,
    /// Mean frequency of the measured periods, Hz.
    pub frequency: f64,
    /// Number of whole periods measured.
    pub periods: usize,
}

/// The oscillation of `x(t)` over its last `max_periods` whole periods, from the upward crossings of its mean
/// (interpolated linearly between samples). `None` with fewer than two crossings.
pub fn oscillation(t: &[f64], x: &[f64], max_periods: usize) -> Option<Oscillation> {
    let n = t.len().min(x.len());
    if n < 3 || max_periods == 0 {
        return None;
    }
    let mean = x[..n].iter().sum::<f64>() / n as f64;
    let crossings: Vec<(usize, f64)> = (1..n)
        .filter(|&i| x[i - 1] < mean && x[i] >= mean)
        .map(|i| {
            let s = (mean - x[i - 1]) / (x[i] - x[i - 1]);
            (i, t[i - 1] + s * (t[i] - t[i - 1]))
        })
        .collect();
    if crossings.len() < 2 {
        return None;
    }
    let first = crossings.len().saturating_sub(max_periods + 1);
    let (i0, t0) = crossings[first];
    let (i1, t1) = *crossings.last()?;
    let periods = crossings.len() - 1 - first;
    let window = &x[i0..i1];
    let max = window.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let min = window.iter().cloned().fold(f64::INFINITY, f64::min);
    Some(Oscillation {
        amplitude: 0.5 * (max - min),
        frequency: periods as f64 / (t1 - t0),
        periods,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sampled_sine_gives_back_its_amplitude_and_frequency() {
        let (a, f) = (0.3, 2.7);
        let t: Vec<f64> = (0..20_000).map(|k| k as f64 * 1e-3).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|t| 0.05 + a * (2.0 * std::f64::consts::PI * f * t + 0.4).sin())
            .collect();
        let o = oscillation(&t, &x, 10).unwrap();
        assert_eq!(o.periods, 10);
        assert!((o.frequency - f).abs() < 1e-6 * f, "{}", o.frequency);
        assert!((o.amplitude - a).abs() < 1e-4 * a, "{}", o.amplitude);
    }

    #[test]
    fn a_decay_to_rest_has_no_oscillation() {
        let t: Vec<f64> = (0..1000).map(|k| k as f64 * 1e-2).collect();
        let x: Vec<f64> = t.iter().map(|t| (-t).exp()).collect();
        assert_eq!(oscillation(&t, &x, 5), None);
    }
}

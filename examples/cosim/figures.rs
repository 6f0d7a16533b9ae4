//! The coupling study's figures (PNG), drawn with plotters.

use std::path::Path;

use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;

use super::{Confirmation, Series};
use crate::support::system::Trajectory;

#[path = "../demo/figure.rs"]
#[allow(dead_code)]
mod demo_figure;
pub use demo_figure::use_font;

type Failure = Box<dyn std::error::Error>;

/// A labelled signal of a trajectory.
type Signal = (&'static str, fn(&Trajectory) -> &[f64]);

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Draws into `path` (PNG) with `draw`, turning plotters' errors into the study's.
fn png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> Result<(), Failure>,
) -> Result<(), String> {
    let area = BitMapBackend::new(path, size).into_drawing_area();
    area.fill(&WHITE)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    draw(&area).map_err(|e| format!("{}: {e}", path.display()))?;
    area.present()
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// The legend of the labelled series, boxed, at `position`.
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), Failure>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// A labelled line through `points` with a dot at each.
fn line_with_markers<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    points: &[(f64, f64)],
    c: RGBColor,
    label: String,
) -> Result<(), Failure>
where
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    chart
        .draw_series(LineSeries::new(points.iter().copied(), c.stroke_width(2)))?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, c.filled())))?;
    Ok(())
}

/// (min, max) of the positive values, widened by a factor for a log axis.
fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo.is_finite() {
        (lo / 2.0, hi * 2.0)
    } else {
        (1e-3, 1.0)
    }
}

/// Log-log error against the step, one line with markers per master.
pub fn accuracy(path: &Path, series: &[Series]) -> Result<(), String> {
    let (hmin, hmax) = log_range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
    let (emin, emax) = log_range(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
    png(path, (1100, 750), |area| {
        let mut chart = ChartBuilder::on(area)
            .caption(
                "Error at 3 s against the monolithic model (max of |dy|/1e-4 m, |dpsi|/0.1 rad)",
                ("sans-serif", 22),
            )
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d((hmin..hmax).log_scale(), (emin..emax).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("communication step h (s)")
            .y_desc("error")
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()?;
        for (i, s) in series.iter().enumerate() {
            let c = colour(i);
            let orders: Vec<String> = s.orders().iter().map(|o| format!("{o:.2}")).collect();
            let label = format!("{} (orders {})", s.name, orders.join(", "));
            line_with_markers(&mut chart, &s.points, c, label)?;
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        Ok(())
    })
}

/// y(t), psi(t) and |psi − psi_monolithic| over the runs (the first is the monolithic reference).
pub fn trajectories(path: &Path, runs: &[(String, Trajectory)]) -> Result<(), String> {
    let reference = &runs[0].1;
    let t_end = *reference.t.last().unwrap_or(&1.0);
    png(path, (1200, 1100), |area| {
        let area = area.titled(
            "The caster on its strut, h = 1 ms: co-simulation against the monolithic model",
            ("sans-serif", 22),
        )?;
        let panels = area.split_evenly((3, 1));
        let signals: [Signal; 2] = [("y (m)", |r| &r.y), ("psi (rad)", |r| &r.psi)];
        for (panel, (label, signal)) in panels.iter().zip(signals) {
            let bound = 1.1 * signal(reference).iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let mut chart = ChartBuilder::on(panel)
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(80)
                .build_cartesian_2d(0.0..t_end, -bound..bound)?;
            chart
                .configure_mesh()
                .x_desc("t (s)")
                .y_desc(label)
                .draw()?;
            for (i, (name, r)) in runs.iter().enumerate() {
                let c = colour(i);
                let width = if i == 0 { 3 } else { 1 };
                chart
                    .draw_series(LineSeries::new(
                        r.t.iter().copied().zip(signal(r).iter().copied()),
                        c.stroke_width(width),
                    ))?
                    .label(name.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
            legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        let errors: Vec<Vec<(f64, f64)>> = runs[1..]
            .iter()
            .map(|(_, r)| {
                r.t.iter()
                    .zip(r.psi.iter().zip(&reference.psi))
                    .map(|(t, (p, q))| (*t, (p - q).abs().max(1e-12)))
                    .collect()
            })
            .collect();
        let (lo, hi) = log_range(errors.iter().flatten().map(|p| p.1));
        let mut chart = ChartBuilder::on(&panels[2])
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..t_end, (lo.max(1e-9)..hi).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc("|psi - psi monolithic| (rad)")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()?;
        for (i, e) in errors.iter().enumerate() {
            chart.draw_series(LineSeries::new(e.iter().copied(), colour(i + 1)))?;
        }
        Ok(())
    })
}

/// The largest mass ratio each scheme survives, against the step, with the limit for h → 0.
pub fn added_mass(path: &Path, series: &[Series], limit: f64) -> Result<(), String> {
    let (hmin, hmax) = log_range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
    let top = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold(limit, f64::max);
    let (bottom, top) = (limit - 0.5 * (top - limit), top + 0.5 * (top - limit));
    png(path, (1100, 700), |area| {
        let mut chart = ChartBuilder::on(area)
            .caption(
                "Added-mass limit of explicit coupling: the largest m/m_s that survives 5 s (stable below)",
                ("sans-serif", 22),
            )
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d((hmin..hmax).log_scale(), bottom..top)?;
        chart
            .configure_mesh()
            .x_desc("communication step h (s)")
            .y_desc("critical m / m_s")
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .draw()?;
        chart
            .draw_series(DashedLineSeries::new(
                [(hmin, limit), (hmax, limit)],
                8,
                5,
                BLACK.stroke_width(1),
            ))?
            .label(format!("m / m_eff = {limit:.3}: |dF_y/da_y| = m_s"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        for (i, s) in series.iter().filter(|s| !s.points.is_empty()).enumerate() {
            let c = colour(i);
            line_with_markers(&mut chart, &s.points, c, s.name.clone())?;
        }
        legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
        Ok(())
    })
}

/// The (V, k_s) plane: the unstable region shaded (`growth(V, k_s)`, the leading eigenvalue's real part, > 0), the
/// Hopf curves, the rigid strut's speeds dashed, and the
/// confirmation runs (filled: growth, hollow: decay).
pub fn stability_chart(
    path: &Path,
    (k_lo, k_hi): (f64, f64),
    rigid: &[f64],
    checks: &[Confirmation],
    growth: impl Fn(f64, f64) -> f64,
    v_max: f64,
) -> Result<(), String> {
    png(path, (1100, 800), |area| {
        let mut chart = ChartBuilder::on(area)
            .caption(
                "Straight-line stability of the caster on a strut of stiffness k_s (m_s = 50 kg, c_s = 30 N s/m)",
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..v_max, (k_lo..k_hi).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("towing speed V (m/s)")
            .y_desc("strut stiffness k_s (N/m)")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()?;
        // The leading eigenvalue's real part on a grid (log-spaced in k_s): the cells where it is positive are
        // shaded, and its zero contour, by marching squares with linear interpolation, is the boundary.
        let (nv, nk) = (360, 240);
        let v_at = |i: usize| v_max * i as f64 / nv as f64;
        let k_at = |j: f64| k_lo * (k_hi / k_lo).powf(j / nk as f64);
        let alpha: Vec<Vec<f64>> = (0..=nv)
            .map(|i| {
                (0..=nk)
                    .map(|j| growth(v_at(i).max(1e-6), k_at(j as f64)))
                    .collect()
            })
            .collect();
        let shade = RGBColor(255, 200, 200).filled();
        let mut cells = Vec::new();
        let mut segments = Vec::new();
        for i in 0..nv {
            for j in 0..nk {
                let corners = [
                    (alpha[i][j], 0.0, 0.0),
                    (alpha[i + 1][j], 1.0, 0.0),
                    (alpha[i + 1][j + 1], 1.0, 1.0),
                    (alpha[i][j + 1], 0.0, 1.0),
                ];
                let centre = corners.iter().map(|c| c.0).sum::<f64>() / 4.0;
                if centre > 0.0 {
                    cells.push(Rectangle::new(
                        [
                            (v_at(i), k_at(j as f64)),
                            (v_at(i + 1), k_at((j + 1) as f64)),
                        ],
                        shade,
                    ));
                }
                let crossings: Vec<(f64, f64)> = (0..4)
                    .filter_map(|e| {
                        let (a, b) = (corners[e], corners[(e + 1) % 4]);
                        ((a.0 > 0.0) != (b.0 > 0.0)).then(|| {
                            let s = a.0 / (a.0 - b.0);
                            let x = i as f64 + a.1 + s * (b.1 - a.1);
                            let y = j as f64 + a.2 + s * (b.2 - a.2);
                            (v_max * x / nv as f64, k_at(y))
                        })
                    })
                    .collect();
                for pair in crossings.chunks(2).filter(|p| p.len() == 2) {
                    segments.push(vec![pair[0], pair[1]]);
                }
            }
        }
        chart
            .draw_series(cells)?
            .label("unstable straight line")
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], shade));
        let line = BLACK.stroke_width(2);
        chart
            .draw_series(segments.into_iter().map(|s| PathElement::new(s, line)))?
            .label("Hopf boundary, Re lambda = 0 (5-state linearisation)")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], line));
        let dashed = RGBColor(31, 119, 180).stroke_width(2);
        for (i, &v) in rigid.iter().enumerate() {
            let s =
                chart.draw_series(DashedLineSeries::new([(v, k_lo), (v, k_hi)], 8, 6, dashed))?;
            if i == 0 {
                s.label(format!(
                    "rigid strut: V = {}",
                    rigid
                        .iter()
                        .map(|v| format!("{v:.4}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], dashed));
            }
        }
        let mark = RGBColor(214, 39, 40);
        chart
            .draw_series(checks.iter().map(|c| {
                let style = if c.measured > 0.0 {
                    mark.filled()
                } else {
                    mark.stroke_width(2)
                };
                Circle::new((c.speed, c.k_s), 7, style)
            }))?
            .label("co-simulation: filled grows, hollow decays")
            .legend(move |(x, y)| Circle::new((x + 10, y), 6, mark.filled()));
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    })
}

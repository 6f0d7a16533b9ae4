//! The demo's picture: ψ(t) and q_L(t) with the tyre-region switches marked, and the (ψ, Ω) phase portrait with
//! the limit cycle the analysis predicts. Drawn once as PNG and once as SVG from the same code.

use plotters::coord::Shift;
use plotters::prelude::*;

/// What the figure shows.
pub struct Figure<'a> {
    pub title: String,
    pub time: &'a [f64],
    pub psi: &'a [f64],
    pub omega: &'a [f64],
    pub ql: &'a [f64],
    /// Times of the located switching-surface crossings.
    pub switches: &'a [f64],
    /// The limit cycle from the analysis, as (ψ, Ω) points, if there is one at this speed.
    pub cycle: &'a [(f64, f64)],
}

const SIZE: (u32, u32) = (1400, 800);
const TRAJECTORY: RGBColor = RGBColor(31, 119, 180);
const SWITCH: RGBColor = RGBColor(214, 39, 40);
const CYCLE: RGBColor = RGBColor(44, 160, 44);

type Failure = Box<dyn std::error::Error>;

/// Registers the TrueType font all text is drawn with (plotters' pure-Rust `ab_glyph` text, no system
/// font lookup).
pub fn use_font(path: &str) -> Result<(), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("font {path}: {e}"))?;
    plotters::style::register_font("sans-serif", FontStyle::Normal, Box::leak(bytes.into()))
        .map_err(|_| format!("font {path}: not a TrueType or OpenType font"))
}

impl Figure<'_> {
    /// Writes `stem.png` and `stem.svg`.
    pub fn write(&self, stem: &std::path::Path) -> Result<(), String> {
        let png = stem.with_extension("png");
        let svg = stem.with_extension("svg");
        let bitmap = BitMapBackend::new(&png, SIZE).into_drawing_area();
        self.draw(&bitmap)
            .map_err(|e| format!("{}: {e}", png.display()))?;
        let vector = SVGBackend::new(&svg, SIZE).into_drawing_area();
        self.draw(&vector)
            .map_err(|e| format!("{}: {e}", svg.display()))?;
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), Failure>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let root = root.titled(&self.title, ("sans-serif", 24))?;
        let (left, right) = root.split_horizontally(SIZE.0 * 3 / 5);
        let panels = left.split_evenly((2, 1));
        self.time_series(&panels[0], self.psi, "psi (rad)")?;
        self.time_series(&panels[1], self.ql, "qL (m)")?;
        self.phase_portrait(&right)?;
        root.present()?;
        Ok(())
    }

    /// One signal against time, with a marker where each switch happens (on the curve, interpolated).
    fn time_series<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        y: &[f64],
        label: &str,
    ) -> Result<(), Failure>
    where
        DB::ErrorType: 'static,
    {
        let t_end = *self.time.last().unwrap_or(&1.0);
        let bound = padded_bound(y);
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(self.time[0]..t_end, -bound..bound)?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc(label)
            .label_style(("sans-serif", 15))
            .draw()?;
        chart
            .draw_series(LineSeries::new(
                self.time.iter().copied().zip(y.iter().copied()),
                TRAJECTORY.stroke_width(1),
            ))?
            .label(label)
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], TRAJECTORY));
        chart
            .draw_series(
                self.switches
                    .iter()
                    .map(|&t| Circle::new((t, interpolate(self.time, y, t)), 3, SWITCH.filled())),
            )?
            .label("tyre-region switch")
            .legend(|(x, y)| Circle::new((x + 10, y), 3, SWITCH.filled()));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()?;
        Ok(())
    }

    fn phase_portrait<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), Failure>
    where
        DB::ErrorType: 'static,
    {
        let psi_bound = padded_bound(self.psi);
        let omega_bound = padded_bound(self.omega);
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(-psi_bound..psi_bound, -omega_bound..omega_bound)?;
        chart
            .configure_mesh()
            .x_desc("psi (rad)")
            .y_desc("Omega (rad/s)")
            .label_style(("sans-serif", 15))
            .draw()?;
        chart
            .draw_series(LineSeries::new(
                self.psi.iter().copied().zip(self.omega.iter().copied()),
                TRAJECTORY.stroke_width(1),
            ))?
            .label("FMU run")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], TRAJECTORY));
        if !self.cycle.is_empty() {
            chart
                .draw_series(LineSeries::new(
                    self.cycle.iter().copied(),
                    CYCLE.stroke_width(3),
                ))?
                .label("limit cycle (shooting)")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], CYCLE.stroke_width(3)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()?;
        Ok(())
    }
}

/// A symmetric axis bound 10% beyond the largest |value|.
fn padded_bound(values: &[f64]) -> f64 {
    let max = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if max > 0.0 {
        1.1 * max
    } else {
        1.0
    }
}

/// y at time t, linear between the samples around it.
fn interpolate(time: &[f64], y: &[f64], t: f64) -> f64 {
    let i = time.partition_point(|&s| s < t).clamp(1, time.len() - 1);
    let s = (t - time[i - 1]) / (time[i] - time[i - 1]);
    y[i - 1] + s * (y[i] - y[i - 1])
}

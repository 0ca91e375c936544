//! Line charts of benchmark results, written as PNG and SVG (plotters, the embedded font).

use anyhow::{anyhow, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

/// The font family of every text: the embedded DejaVu Sans (no system fonts needed).
const FONT: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font; a failure would only lose the text.
        let _ =
            plotters::style::register_font(FONT, FontStyle::Normal, include_bytes!("../../../assets/DejaVuSans.ttf"));
    });
}

/// One line of a chart: its legend name and its points.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// A chart: title, axis labels, lines; optionally logarithmic on both axes.
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub log_log: bool,
}

const SIZE: (u32, u32) = (900, 560);

impl Chart {
    /// Writes `stem.png` and `stem.svg` into `dir`.
    pub fn write(&self, dir: &Path, stem: &str) -> Result<()> {
        register_font();
        let png = dir.join(format!("{stem}.png"));
        let svg = dir.join(format!("{stem}.svg"));
        let area = BitMapBackend::new(&png, SIZE).into_drawing_area();
        self.draw(&area).with_context(|| format!("writing {}", png.display()))?;
        let area = SVGBackend::new(&svg, SIZE).into_drawing_area();
        self.draw(&area).with_context(|| format!("writing {}", svg.display()))
    }

    /// The data's range on each axis, padded (multiplicatively on a log axis).
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let pts = || self.series.iter().flat_map(|s| s.points.iter());
        let span = |v: Vec<f64>| {
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if !lo.is_finite() {
                return (0.0, 1.0);
            }
            if self.log_log {
                (lo / 1.3, hi * 1.3)
            } else {
                // Non-negative data starts at zero, so that ratios read true.
                let pad = ((hi - lo) * 0.06).max(1e-9);
                (if lo >= 0.0 { 0.0 } else { lo - pad }, hi + pad)
            }
        };
        (span(pts().map(|p| p.0).collect()), span(pts().map(|p| p.1).collect()))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("{e}");
        root.fill(&WHITE).map_err(err)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut builder = ChartBuilder::on(root);
        builder.caption(&self.title, (FONT, 22)).margin(18).x_label_area_size(46).y_label_area_size(70);
        let font = (FONT, 15);
        if self.log_log {
            let mut chart = builder.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale()).map_err(err)?;
            chart
                .configure_mesh()
                .x_labels(12)
                .y_labels(12)
                .x_desc(&self.x_label)
                .y_desc(&self.y_label)
                .label_style(font)
                .draw()
                .map_err(err)?;
            self.lines(&mut chart).map_err(err)?;
            legend(&mut chart).map_err(err)
        } else {
            let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?;
            chart.configure_mesh().x_desc(&self.x_label).y_desc(&self.y_label).label_style(font).draw().map_err(err)?;
            self.lines(&mut chart).map_err(err)?;
            legend(&mut chart).map_err(err)
        }?;
        root.present().map_err(err)
    }

    fn lines<'a, DB: DrawingBackend + 'a, X, Y>(
        &self,
        chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
    where
        X: Ranged<ValueType = f64>,
        Y: Ranged<ValueType = f64>,
    {
        for (k, s) in self.series.iter().enumerate() {
            // The pictures' palette (the core's), so that charts and scenes read alike.
            let [r, g, b] = pushgrasp_core::TAB10[k % pushgrasp_core::TAB10.len()];
            let color = RGBColor(r, g, b);
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), color.stroke_width(2)))?
                .label(s.name.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
            chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
        }
        Ok(())
    }
}

fn legend<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
}

//! Table metres to picture pixels, and where the parts of a picture go.
//!
//! A picture is a title band on top, the drawing of the table (equal aspect, y up) with
//! its axes left and below, and the legend on the right.

use pushgrasp_core::math::{Point, Real};

/// Pixels above the drawing for the title lines.
pub(super) const TITLE_BAND: u32 = 50;
/// Pixels around the parts.
pub(super) const MARGIN: u32 = 16;
/// Pixels left of the drawing for the y axis's numbers.
const AXIS_LEFT: u32 = 44;
/// Pixels below the drawing for the x axis's numbers and name.
const AXIS_BOTTOM: u32 = 34;
/// The legend's width in pixels.
pub(super) const LEGEND_WIDTH: u32 = 300;

/// How large a picture may be.
#[derive(Clone, Copy, Debug)]
pub(super) struct Size {
    /// Widest drawing of the table, pixels.
    pub plot_width: u32,
    /// Tallest drawing of the table (very tall scenes are drawn smaller).
    pub plot_height: u32,
    /// Narrowest picture (room for the titles).
    pub min_width: u32,
}

/// Pictures written as files.
pub(super) const PICTURE: Size = Size { plot_width: 900, plot_height: 1000, min_width: 1000 };
/// Frames of an animated GIF: smaller, for READMEs and issues.
pub(super) const ANIMATION: Size = Size { plot_width: 560, plot_height: 620, min_width: 900 };

/// Axis-aligned bounds of what is drawn, in metres.
#[derive(Clone, Copy, Debug)]
pub(super) struct Bounds {
    pub lo: Point,
    pub hi: Point,
}

impl Bounds {
    pub fn empty() -> Bounds {
        Bounds {
            lo: Point::new(Real::INFINITY, Real::INFINITY),
            hi: Point::new(Real::NEG_INFINITY, Real::NEG_INFINITY),
        }
    }

    pub fn add(&mut self, p: &Point) {
        if p.x.is_finite() && p.y.is_finite() {
            self.lo = Point::new(self.lo.x.min(p.x), self.lo.y.min(p.y));
            self.hi = Point::new(self.hi.x.max(p.x), self.hi.y.max(p.y));
        }
    }

    /// Padded, and at least half a metre across either way.
    pub fn padded(&self) -> Bounds {
        let (mut lo, mut hi) = (self.lo, self.hi);
        if !(lo.x <= hi.x && lo.y <= hi.y) {
            lo = Point::new(-0.5, -0.5);
            hi = Point::new(0.5, 0.5);
        }
        let c = Point::new((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0);
        let w = (hi.x - lo.x).max(0.5);
        let h = (hi.y - lo.y).max(0.5);
        let pad = 0.04 * w.max(h) + 0.03;
        Bounds {
            lo: Point::new(c.x - w / 2.0 - pad, c.y - h / 2.0 - pad),
            hi: Point::new(c.x + w / 2.0 + pad, c.y + h / 2.0 + pad),
        }
    }
}

/// Where everything goes: table metres to pixels (equal aspect, y up), the drawing's
/// pixel rectangle, the legend's corner and the picture's size.
#[derive(Clone, Copy, Debug)]
pub(super) struct View {
    /// What the drawing shows, in metres.
    pub bounds: Bounds,
    /// Pixels per metre.
    pub scale: Real,
    /// Pixel of `bounds.lo.x` and of `bounds.hi.y`: the drawing's top left.
    pub left: Real,
    pub top: Real,
    /// The drawing's size in pixels.
    pub plot_width: i32,
    pub plot_height: i32,
    /// The legend's top left.
    pub legend: (i32, i32),
    pub width: u32,
    pub height: u32,
}

impl View {
    /// The view of `bounds` (padded) for a legend `legend_height` pixels tall.
    pub fn new(bounds: Bounds, size: Size, legend_height: u32) -> View {
        let b = bounds.padded();
        let (w, h) = (b.hi.x - b.lo.x, b.hi.y - b.lo.y);
        let scale = (Real::from(size.plot_width) / w).min(Real::from(size.plot_height) / h);
        let (plot_width, plot_height) = ((w * scale).ceil() as i32, (h * scale).ceil() as i32);
        let left = MARGIN + AXIS_LEFT;
        let top = TITLE_BAND + MARGIN;
        let legend_x = (left as i32 + plot_width + 2 * MARGIN as i32)
            .max(size.min_width as i32 - LEGEND_WIDTH as i32 - MARGIN as i32);
        let width = legend_x as u32 + LEGEND_WIDTH + MARGIN;
        let height = (top + plot_height as u32 + AXIS_BOTTOM + MARGIN).max(top + legend_height + MARGIN);
        View {
            bounds: b,
            scale,
            left: Real::from(left),
            top: Real::from(top),
            plot_width,
            plot_height,
            legend: (legend_x, top as i32),
            width,
            height,
        }
    }

    /// The pixel of table point `p`.
    pub fn px(&self, p: &Point) -> (i32, i32) {
        let x = self.left + (p.x - self.bounds.lo.x) * self.scale;
        let y = self.top + (self.bounds.hi.y - p.y) * self.scale;
        (x.round().clamp(-1e6, 1e6) as i32, y.round().clamp(-1e6, 1e6) as i32)
    }

    /// Whether table point `p` is in the drawing.
    pub fn inside(&self, p: &Point) -> bool {
        let b = &self.bounds;
        p.x >= b.lo.x && p.x <= b.hi.x && p.y >= b.lo.y && p.y <= b.hi.y
    }

    /// The axes' tick spacing in metres: 1, 2 or 5 times a power of ten, the smallest at
    /// least 60 pixels apart (room for a number).
    pub fn tick(&self) -> Real {
        let min = 60.0 / self.scale;
        let mut p = 10f64.powi(min.log10().floor() as i32 - 1);
        loop {
            for m in [1.0, 2.0, 5.0] {
                if m * p >= min {
                    return m * p;
                }
            }
            p *= 10.0;
        }
    }

    /// The ticks of the axis from `lo` to `hi`: (metres, text).
    pub fn ticks(&self, lo: Real, hi: Real) -> Vec<(Real, String)> {
        let step = self.tick();
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        let first = (lo / step).ceil() as i64;
        let last = (hi / step).floor() as i64;
        (first..=last)
            .map(|k| {
                let v = k as Real * step;
                // `+ 0.0` turns -0 into 0, so that no tick reads "-0.0".
                (v, format!("{:.*}", decimals, v + 0.0))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view(w: Real) -> View {
        let mut b = Bounds::empty();
        b.add(&Point::new(-w / 2.0, 0.0));
        b.add(&Point::new(w / 2.0, 1.0));
        View::new(b, PICTURE, 200)
    }

    #[test]
    fn ticks_are_round_numbers_far_enough_apart() {
        for w in [0.3, 1.0, 2.5, 7.0, 40.0, 300.0] {
            let v = view(w);
            let step = v.tick();
            assert!(step * v.scale >= 60.0, "{w}: {step} m is {} px", step * v.scale);
            assert!(step * v.scale < 60.0 * 2.5 + 1e-9, "{w}: {step} m is {} px, too sparse", step * v.scale);
            let ticks = v.ticks(v.bounds.lo.x, v.bounds.hi.x);
            assert!(ticks.len() >= 2, "{w}: {ticks:?}");
            assert!(
                ticks.iter().any(|(m, t)| *m == 0.0 && t.parse::<f64>() == Ok(0.0) && !t.starts_with('-')),
                "{ticks:?}"
            );
            assert!(ticks.windows(2).all(|p| (p[1].0 - p[0].0 - step).abs() < 1e-9 * step.max(1.0)), "{ticks:?}");
        }
        // 2.5 m padded to 2.76 m across 900 pixels: 326 px/m, so 0.2 m is the first step of 60 pixels.
        let v = view(2.5);
        assert_eq!(v.tick(), 0.2);
        let texts: Vec<String> = v.ticks(-0.5, 0.5).into_iter().map(|(_, t)| t).collect();
        assert_eq!(texts, ["-0.4", "-0.2", "0.0", "0.2", "0.4"]);
    }

    #[test]
    fn the_drawing_the_axes_and_the_legend_fit_in_the_picture() {
        for w in [0.1, 1.0, 3.0, 50.0] {
            let v = view(w);
            let (x0, y0) = v.px(&v.bounds.lo);
            let (x1, y1) = v.px(&v.bounds.hi);
            assert!(x0 as Real >= v.left - 1.0 && x1 < v.legend.0, "{w}");
            assert!(y1 as Real >= v.top - 1.0 && (y0 as u32) < v.height, "{w}");
            assert!(v.legend.0 as u32 + LEGEND_WIDTH <= v.width && v.width >= PICTURE.min_width);
            assert!(v.height >= v.legend.1 as u32 + 200);
        }
    }
}

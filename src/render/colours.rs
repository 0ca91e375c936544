//! Colours: of categories, of regions by what they accept, and of the action glyphs.
//!
//! With up to ten categories an object has its category's colour and a region the tint of
//! the categories it accepts (their colours mixed by capacity). With more (C = N, fully
//! labelled) no palette tells categories apart, so an object has the colour of the region
//! that accepts its category, and each region its own colour.

use plotters::style::{Color, HSLColor, RGBColor};
use pushgrasp_core::scene::Scene;

/// The tab10 palette, for up to ten categories (or regions).
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];
pub(super) const INK: RGBColor = RGBColor(40, 40, 40);
pub(super) const MUTED: RGBColor = RGBColor(110, 110, 110);
pub(super) const REACH: RGBColor = RGBColor(150, 150, 150);
pub(super) const TRANSIT: RGBColor = RGBColor(120, 120, 120);
pub(super) const GRASP: RGBColor = RGBColor(20, 90, 200);
pub(super) const PUSH: RGBColor = RGBColor(210, 50, 30);
pub(super) const HIGHLIGHT: RGBColor = RGBColor(230, 0, 120);
/// Objects whose category several regions accept, when objects are coloured by region.
pub(super) const SHARED: RGBColor = RGBColor(60, 60, 70);
/// A region that accepts nothing.
const NEUTRAL: RGBColor = RGBColor(170, 190, 210);

/// Colour `k` of `n` distinct ones: tab10 for up to ten, else a hue wheel.
fn distinct(k: usize, n: usize) -> RGBColor {
    if n <= PALETTE.len() {
        PALETTE[k % PALETTE.len()]
    } else {
        let (r, g, b) = HSLColor(k as f64 / n as f64, 0.65, 0.5).rgb();
        RGBColor(r, g, b)
    }
}

/// `c` moved towards white by `t` (0: unchanged, 1: white).
pub(super) fn lighten(c: RGBColor, t: f64) -> RGBColor {
    let f = |v: u8| (f64::from(v) + (255.0 - f64::from(v)) * t).round() as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

/// `c` moved towards black by `t`.
pub(super) fn darken(c: RGBColor, t: f64) -> RGBColor {
    let f = |v: u8| (f64::from(v) * (1.0 - t)).round() as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

/// `#rrggbb`, for the replay page.
pub(crate) fn hex(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// How a scene's objects and regions are coloured.
#[derive(Clone, Debug)]
pub(crate) struct Colours {
    /// Objects have the colour of the region that accepts their category (C > 10), not
    /// their category's.
    pub by_region: bool,
    /// Per category: its colour (by category), or its region's ([`SHARED`] when several
    /// regions accept it).
    pub category: Vec<RGBColor>,
    /// Per region: its own colour (by region), or its categories' mixed by capacity.
    pub region: Vec<RGBColor>,
    pub region_fill: Vec<RGBColor>,
    pub region_edge: Vec<RGBColor>,
    /// Per category, the regions that accept it (capacity above 0).
    pub takers: Vec<Vec<usize>>,
}

impl Colours {
    pub fn of(scene: &Scene) -> Colours {
        let c = scene.categories.max(1);
        let t = scene.regions.len();
        let by_region = c > PALETTE.len();
        let takers: Vec<Vec<usize>> =
            (0..c).map(|k| (0..t).filter(|&j| scene.regions[j].capacity.get(k).is_some_and(|&n| n > 0)).collect()).collect();
        let region: Vec<RGBColor> = if by_region {
            (0..t).map(|j| distinct(j, t)).collect()
        } else {
            scene.regions.iter().map(|r| mix(&r.capacity, |k| distinct(k, c))).collect()
        };
        let category = if by_region {
            takers.iter().map(|ts| if ts.len() == 1 { region[ts[0]] } else { SHARED }).collect()
        } else {
            (0..c).map(|k| distinct(k, c)).collect()
        };
        Colours {
            by_region,
            category,
            region_fill: region.iter().map(|&r| lighten(r, 0.8)).collect(),
            region_edge: region.iter().map(|&r| darken(r, 0.25)).collect(),
            region,
            takers,
        }
    }

    /// The colour of object `i`.
    pub fn object(&self, scene: &Scene, i: usize) -> RGBColor {
        self.category.get(scene.objects[i].category).copied().unwrap_or(SHARED)
    }
}

/// Colours mixed by weights (capacities); [`NEUTRAL`] when all are 0.
fn mix(weights: &[usize], colour: impl Fn(usize) -> RGBColor) -> RGBColor {
    let total: f64 = weights.iter().map(|&w| w as f64).sum();
    if total <= 0.0 {
        return NEUTRAL;
    }
    let mut rgb = [0.0; 3];
    for (k, &w) in weights.iter().enumerate() {
        let c = colour(k);
        for (s, v) in rgb.iter_mut().zip([c.0, c.1, c.2]) {
            *s += f64::from(v) * w as f64 / total;
        }
    }
    RGBColor(rgb[0].round() as u8, rgb[1].round() as u8, rgb[2].round() as u8)
}

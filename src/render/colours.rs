//! Colours: of categories, of regions by what they accept, and of the action glyphs.
//!
//! With up to ten categories an object has its category's colour and a region the tint of
//! the categories it accepts (their colours mixed by capacity). With more (C = N, fully
//! labelled) no palette tells categories apart, so an object has the colour of the region
//! that accepts its category, and each region its own colour.

use plotters::style::{Color, HSLColor, RGBColor};
use pushgrasp_core::State;

/// The tab10 palette, for up to ten categories (or regions): the core's, which the bench
/// crate's charts share.
pub(crate) const PALETTE: [RGBColor; 10] = rgb(pushgrasp_core::TAB10);

/// `colours` as plotters' colours.
const fn rgb(colours: [[u8; 3]; 10]) -> [RGBColor; 10] {
    let mut out = [RGBColor(0, 0, 0); 10];
    let mut k = 0;
    while k < out.len() {
        out[k] = RGBColor(colours[k][0], colours[k][1], colours[k][2]);
        k += 1;
    }
    out
}
pub(super) const INK: RGBColor = RGBColor(40, 40, 40);
pub(super) const MUTED: RGBColor = RGBColor(110, 110, 110);
pub(super) const REACH: RGBColor = RGBColor(150, 150, 150);
pub(super) const TRANSIT: RGBColor = RGBColor(120, 120, 120);
pub(super) const GRASP: RGBColor = RGBColor(20, 90, 200);
pub(super) const PUSH: RGBColor = RGBColor(210, 50, 30);
pub(super) const HIGHLIGHT: RGBColor = RGBColor(230, 0, 120);
/// The arm's faint silhouette (the replay page's #5a6478).
pub(super) const ARM: RGBColor = RGBColor(90, 100, 120);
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
    pub fn of(scene: &State) -> Colours {
        let c = scene.categories().max(1);
        let t = scene.regions().len();
        let by_region = c > PALETTE.len();
        let takers: Vec<Vec<usize>> = (0..c)
            .map(|k| (0..t).filter(|&j| scene.regions()[j].capacity.get(k).is_some_and(|&n| n > 0)).collect())
            .collect();
        let region: Vec<RGBColor> = if by_region {
            (0..t).map(|j| distinct(j, t)).collect()
        } else {
            scene.regions().iter().map(|r| mix(&r.capacity, |k| distinct(k, c))).collect()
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
    pub fn object(&self, scene: &State, i: usize) -> RGBColor {
        self.category.get(scene.objects()[i].category).copied().unwrap_or(SHARED)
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

#[cfg(test)]
mod tests {
    use super::*;
    use pushgrasp_core::{generate, GenParams, Labels, Shapes};

    fn scene(labels: Labels, regions: usize) -> State {
        let params = GenParams { n: 30, regions, labels, shapes: Shapes::Cubes, ..GenParams::default() };
        State::new(&generate(&params).unwrap()).unwrap()
    }

    /// With C = N no palette tells categories apart: each object has the colour of the one
    /// region that accepts it, and regions have distinct colours.
    #[test]
    fn fully_labelled_scenes_are_coloured_by_region() {
        let s = scene(Labels::Labelled, 3);
        let c = Colours::of(&s);
        assert!(c.by_region);
        for (i, o) in s.objects().iter().enumerate() {
            let takers: Vec<usize> =
                (0..s.regions().len()).filter(|&j| s.regions()[j].capacity[o.category] > 0).collect();
            assert_eq!(takers.len(), 1, "object {i}");
            assert_eq!(c.object(&s, i), c.region[takers[0]], "object {i}");
        }
        assert!(c.region[0] != c.region[1] && c.region[1] != c.region[2] && c.region[0] != c.region[2]);
        assert!(c.region_fill.iter().zip(&c.region).all(|(f, r)| *f == lighten(*r, 0.8)));
    }

    /// With few categories each has its own colour, and a region's tint mixes the colours of
    /// what it accepts by capacity.
    #[test]
    fn few_categories_have_their_own_colours_and_regions_their_mix() {
        let s = scene(Labels::Mixed, 2);
        let c = Colours::of(&s);
        assert!(!c.by_region);
        assert_eq!(c.category, [PALETTE[0], PALETTE[1]]);
        for (i, o) in s.objects().iter().enumerate() {
            assert_eq!(c.object(&s, i), PALETTE[o.category]);
        }
        // 80/20 capacities: the tint is nearer category 0's colour than category 1's.
        let d = |a: RGBColor, b: RGBColor| {
            (0..3).map(|k| (f64::from([a.0, a.1, a.2][k]) - f64::from([b.0, b.1, b.2][k])).abs()).sum::<f64>()
        };
        assert!(d(c.region[0], PALETTE[0]) < d(c.region[0], PALETTE[1]), "{:?}", c.region[0]);
        assert_eq!(mix(&[0, 0], |_| PALETTE[3]), NEUTRAL);
        assert_eq!(mix(&[5], |_| PALETTE[3]), PALETTE[3]);
    }

    #[test]
    fn lighten_and_darken_reach_white_and_black() {
        let c = RGBColor(31, 119, 180);
        assert_eq!(lighten(c, 0.0), c);
        assert_eq!(lighten(c, 1.0), RGBColor(255, 255, 255));
        assert_eq!(darken(c, 1.0), RGBColor(0, 0, 0));
        assert_eq!(hex(c), "#1f77b4");
    }
}

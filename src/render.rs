//! Pictures of scenes and plans (SVG or PNG by the output's extension).
//!
//! Everything is drawn in table coordinates (metres, x right, y away from the robot) with
//! equal aspect: the reach annulus, the robot base and home, the regions with their
//! capacities, the objects coloured by category and, with a plan, the end effector's path
//! (transit thin and grey, grasps dashed, pushes as thick arrows with the bar at its start).

use anyhow::{bail, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;
use pushgrasp_core::cost::Cost;
use pushgrasp_core::math::{Point, Pose, Real, Vector};
use pushgrasp_core::plan::{Action, Plan, Status};
use pushgrasp_core::reach::Reach;
use pushgrasp_core::scene::Scene;
use std::path::Path;
use std::sync::Once;

/// The font family every text uses (the embedded DejaVu Sans, no system fonts needed).
pub(crate) const FONT: &str = "sans-serif";
/// Picture width in pixels.
const WIDTH: u32 = 1000;
/// Tallest picture in pixels (very tall scenes are drawn smaller).
const MAX_HEIGHT: u32 = 1200;
/// Pixels above the drawing for the title lines.
const TITLE_BAND: u32 = 50;
/// Pixels around the drawing.
const MARGIN: u32 = 16;

/// The tab10 palette, for up to ten categories.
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
const INK: RGBColor = RGBColor(40, 40, 40);
const REACH: RGBColor = RGBColor(150, 150, 150);
const REGION_FILL: RGBColor = RGBColor(200, 222, 240);
const REGION_EDGE: RGBColor = RGBColor(90, 130, 170);
const TRANSIT: RGBColor = RGBColor(120, 120, 120);
const GRASP: RGBColor = RGBColor(20, 90, 200);
const PUSH: RGBColor = RGBColor(210, 50, 30);
const HIGHLIGHT: RGBColor = RGBColor(230, 0, 120);

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font; a failure would only lose the text.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, include_bytes!("../assets/DejaVuSans.ttf"));
    });
}

/// The colour of category `k` of `c`: tab10 for up to ten categories, else a hue wheel.
fn category_color(k: usize, c: usize) -> RGBColor {
    if c <= PALETTE.len() {
        PALETTE[k % PALETTE.len()]
    } else {
        let (r, g, b) = HSLColor(k as f64 / c as f64, 0.65, 0.5).rgb();
        RGBColor(r, g, b)
    }
}

/// The picture format of a path, by its extension.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Format {
    Svg,
    Png,
}

fn format_of(ext: &str) -> Option<Format> {
    match ext.trim_start_matches('.').to_ascii_lowercase().as_str() {
        "svg" => Some(Format::Svg),
        "png" => Some(Format::Png),
        _ => None,
    }
}

/// Axis-aligned bounds of what is drawn, in metres.
#[derive(Clone, Copy, Debug)]
struct Bounds {
    lo: Point,
    hi: Point,
}

impl Bounds {
    fn empty() -> Bounds {
        Bounds {
            lo: Point::new(Real::INFINITY, Real::INFINITY),
            hi: Point::new(Real::NEG_INFINITY, Real::NEG_INFINITY),
        }
    }
    fn add(&mut self, p: &Point) {
        if p.x.is_finite() && p.y.is_finite() {
            self.lo = Point::new(self.lo.x.min(p.x), self.lo.y.min(p.y));
            self.hi = Point::new(self.hi.x.max(p.x), self.hi.y.max(p.y));
        }
    }
    /// Padded, and at least half a metre across either way.
    fn padded(&self) -> Bounds {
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

/// Table metres to picture pixels, equal aspect, y up.
#[derive(Clone, Copy, Debug)]
struct View {
    bounds: Bounds,
    /// Pixels per metre.
    scale: Real,
    /// Pixel of `bounds.lo.x` and of `bounds.hi.y`.
    left: Real,
    top: Real,
    width: u32,
    height: u32,
}

impl View {
    fn new(bounds: Bounds) -> View {
        let b = bounds.padded();
        let (w, h) = (b.hi.x - b.lo.x, b.hi.y - b.lo.y);
        let inner_w = Real::from(WIDTH - 2 * MARGIN);
        let max_inner_h = Real::from(MAX_HEIGHT - TITLE_BAND - 2 * MARGIN);
        let scale = (inner_w / w).min(max_inner_h / h);
        let height = TITLE_BAND + 2 * MARGIN + (h * scale).ceil() as u32;
        let left = Real::from(MARGIN) + (inner_w - w * scale) / 2.0;
        View { bounds: b, scale, left, top: Real::from(TITLE_BAND + MARGIN), width: WIDTH, height }
    }
    fn px(&self, p: &Point) -> (i32, i32) {
        let x = self.left + (p.x - self.bounds.lo.x) * self.scale;
        let y = self.top + (self.bounds.hi.y - p.y) * self.scale;
        (x.round().clamp(-1e6, 1e6) as i32, y.round().clamp(-1e6, 1e6) as i32)
    }
    fn inside(&self, p: &Point) -> bool {
        let b = &self.bounds;
        p.x >= b.lo.x && p.x <= b.hi.x && p.y >= b.lo.y && p.y <= b.hi.y
    }
}

/// How a step's action is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Emphasis {
    Normal,
    Faint,
    Highlight,
}

/// One picture: a state, optionally a faint earlier state, actions and titles.
struct Frame<'a> {
    scene: &'a Scene,
    state: &'a [Pose],
    faint: Option<&'a [Pose]>,
    /// The end effector's start point and the actions in order.
    home: Point,
    actions: Vec<(&'a Action, Emphasis)>,
    title: String,
    subtitle: String,
}

fn placed(scene: &Scene, i: usize, pose: &Pose) -> Vec<Point> {
    let shape = &scene.shapes[scene.objects[i].shape];
    shape.vertices().iter().map(|v| pose.apply(v)).collect()
}

/// The bar of a push at its start: `width` across the direction, `thickness` along it.
fn bar(scene: &Scene, start: &Point, direction: &Vector) -> [Point; 4] {
    let d = if direction.norm() > 1e-12 { direction.normalize() } else { Vector::new(0.0, 1.0) };
    let across = Vector::new(-d.y, d.x) * (scene.pusher.width / 2.0);
    let along = d * (scene.pusher.thickness / 2.0);
    [start - across - along, start + across - along, start + across + along, start - across + along]
}

/// Bounds of everything a picture of the scene with these states and actions shows.
fn bounds<'a>(scene: &Scene, states: impl IntoIterator<Item = &'a [Pose]>, actions: &[&Action]) -> Bounds {
    let mut b = Bounds::empty();
    for r in &scene.regions {
        r.polygon.vertices().iter().for_each(|p| b.add(p));
    }
    b.add(&scene.reach.base());
    b.add(&scene.home);
    for state in states {
        for (i, pose) in state.iter().enumerate().take(scene.objects.len()) {
            placed(scene, i, pose).iter().for_each(|p| b.add(p));
        }
    }
    for a in actions {
        b.add(&a.start());
        b.add(&a.end());
        if let Action::Push { start, direction, .. } = a {
            bar(scene, start, direction).iter().for_each(|p| b.add(p));
        }
    }
    b
}

/// A region's capacities: the list for a few categories, else the total and a second line.
fn capacity_label(cap: &[usize]) -> (String, Option<String>) {
    if cap.len() <= 8 {
        let list: Vec<String> = cap.iter().map(usize::to_string).collect();
        (format!("[{}]", list.join(", ")), None)
    } else {
        let total: usize = cap.iter().fold(0, |a, &c| a.saturating_add(c));
        let used = cap.iter().filter(|&&c| c > 0).count();
        (total.to_string(), Some(format!("in {used} of {} categories", cap.len())))
    }
}

type Area<DB> = DrawingArea<DB, Shift>;

/// Text of `size` pixels, anchored at its top left.
fn text(size: u32, color: &RGBColor) -> TextStyle<'_> {
    TextStyle::from((FONT, size).into_font()).color(color).pos(Pos::new(HPos::Left, VPos::Top))
}

/// The reach: the annulus's two circles, or the outline of an arm's reachable set (and of
/// its resolved set, where pushes may go), dashed and clipped to the view.
fn draw_reach<DB: DrawingBackend>(
    root: &Area<DB>,
    view: &View,
    scene: &Scene,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let style = REACH.mix(0.8).stroke_width(1);
    match &scene.reach {
        Reach::Annulus(reach) => {
            for r in [reach.r_min, reach.r_max] {
                if r <= 0.0 {
                    continue;
                }
                let steps = ((r * view.scale * 0.5) as usize).clamp(64, 4096);
                let mut run: Vec<(i32, i32)> = Vec::new();
                for k in 0..=steps {
                    let a = std::f64::consts::TAU * k as Real / steps as Real;
                    let p = reach.base + Vector::new(a.cos(), a.sin()) * r;
                    if view.inside(&p) {
                        run.push(view.px(&p));
                    } else if !run.is_empty() {
                        dashed(root, &std::mem::take(&mut run), style, 8, 5)?;
                    }
                }
                if !run.is_empty() {
                    dashed(root, &run, style, 8, 5)?;
                }
            }
        }
        Reach::Arm(arm) => {
            // Cell edges between a reached cell and one that is not: the set's outline.
            for (resolved_only, s) in [(false, style), (true, REACH.mix(0.45).stroke_width(1))] {
                let inside = |p: &Point| if resolved_only { arm.push.resolved(p) } else { arm.grasp.reach(p) };
                let cells: Box<dyn Iterator<Item = (Point, Real, bool)>> = if resolved_only {
                    Box::new(arm.push.cells_reached())
                } else {
                    Box::new(arm.grasp.cells_reached())
                };
                for (lo, h, resolved) in cells {
                    if resolved_only && !resolved {
                        continue;
                    }
                    let c = lo + Vector::new(h / 2.0, h / 2.0);
                    let corners = [lo, lo + Vector::new(h, 0.0), lo + Vector::new(h, h), lo + Vector::new(0.0, h)];
                    for (k, n) in [Vector::new(0.0, -h), Vector::new(h, 0.0), Vector::new(0.0, h), Vector::new(-h, 0.0)]
                        .iter()
                        .enumerate()
                    {
                        let (a, b) = (corners[k], corners[(k + 1) % 4]);
                        if !inside(&(c + n)) && view.inside(&a) && view.inside(&b) {
                            root.draw(&PathElement::new(vec![view.px(&a), view.px(&b)], s))?;
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

/// Draws the frame on any backend.
fn draw<DB: DrawingBackend>(root: &Area<DB>, view: &View, f: &Frame, raster: bool) -> Result<()> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("drawing failed: {e}");
    let scene = f.scene;
    root.fill(&WHITE).map_err(e)?;
    let ink = INK;

    draw_reach(root, view, scene).map_err(e)?;

    // Regions and their capacities.
    let label_size = 13;
    for r in &scene.regions {
        let pts: Vec<(i32, i32)> = r.polygon.vertices().iter().map(|p| view.px(p)).collect();
        root.draw(&Polygon::new(pts.clone(), REGION_FILL.mix(0.55).filled())).map_err(e)?;
        let mut ring = pts.clone();
        ring.push(pts[0]);
        root.draw(&PathElement::new(ring, REGION_EDGE.stroke_width(2))).map_err(e)?;
        let (lo, hi) = r.polygon.aabb();
        let corner = view.px(&Point::new(lo.x, hi.y));
        let (first, second) = capacity_label(&r.capacity);
        let (x, y) = (corner.0 + 5, corner.1 + 4);
        label(root, raster, &format!("{}: cap {first}", r.id), (x, y), label_size, &REGION_EDGE).map_err(e)?;
        if let Some(second) = second {
            label(root, raster, &second, (x, y + label_size as i32 + 3), label_size - 2, &REGION_EDGE).map_err(e)?;
        }
    }

    // Robot base and home.
    let base = view.px(&scene.reach.base());
    root.draw(&Rectangle::new([(base.0 - 6, base.1 - 6), (base.0 + 6, base.1 + 6)], ink.filled())).map_err(e)?;
    label(root, raster, "base", (base.0 + 9, base.1 - 7), 12, &ink).map_err(e)?;
    let home = view.px(&scene.home);
    root.draw(&Cross::new(home, 5, ink.stroke_width(2))).map_err(e)?;
    label(root, raster, "home", (home.0 + 8, home.1 + 2), 12, &ink).map_err(e)?;

    // Objects: the faint earlier state, then the current one.
    let c = scene.categories.max(1);
    let object = |pose: &Pose, i: usize, fill: f64, edge: f64| -> Result<()> {
        let pts: Vec<(i32, i32)> = placed(scene, i, pose).iter().map(|p| view.px(p)).collect();
        let color = category_color(scene.objects[i].category, c);
        root.draw(&Polygon::new(pts.clone(), color.mix(fill).filled())).map_err(e)?;
        let mut ring = pts.clone();
        ring.push(pts[0]);
        root.draw(&PathElement::new(ring, INK.mix(edge).stroke_width(1))).map_err(e)?;
        Ok(())
    };
    if let Some(faint) = f.faint {
        for (i, pose) in faint.iter().enumerate().take(scene.objects.len()) {
            object(pose, i, 0.18, 0.25)?;
        }
    }
    for (i, pose) in f.state.iter().enumerate().take(scene.objects.len()) {
        object(pose, i, 0.9, 0.85)?;
    }

    // The end effector's path: transit to each action's start, then the action.
    let mut ee = f.home;
    for &(a, emphasis) in &f.actions {
        let (alpha, boost) = match emphasis {
            Emphasis::Faint => (0.3, 0),
            Emphasis::Normal => (0.9, 0),
            Emphasis::Highlight => (1.0, 1),
        };
        let (from, to) = (view.px(&ee), view.px(&a.start()));
        let transit_style = TRANSIT.mix(alpha * 0.55).stroke_width(1 + boost);
        root.draw(&PathElement::new(vec![from, to], transit_style)).map_err(e)?;
        match a {
            Action::Grasp { from, to, .. } => {
                let color = if emphasis == Emphasis::Highlight { HIGHLIGHT } else { GRASP };
                let (p, q) = (view.px(&from.point()), view.px(&to.point()));
                dashed(root, &[p, q], color.mix(alpha * 0.8).stroke_width(1 + 2 * boost), 6, 4).map_err(e)?;
                root.draw(&Circle::new(p, 2 + boost, color.mix(alpha).stroke_width(1))).map_err(e)?;
                root.draw(&Circle::new(q, 2 + boost, color.mix(alpha).filled())).map_err(e)?;
            }
            Action::Push { start, direction, .. } => {
                let color = if emphasis == Emphasis::Highlight { HIGHLIGHT } else { PUSH };
                let corners: Vec<(i32, i32)> = bar(scene, start, direction).iter().map(|p| view.px(p)).collect();
                root.draw(&Polygon::new(corners, color.mix(alpha * 0.9).filled())).map_err(e)?;
                let (p, q) = (view.px(start), view.px(&a.end()));
                arrow(root, p, q, color.mix(alpha).stroke_width(3 + 2 * boost), 8.0 + 4.0 * boost as Real)
                    .map_err(e)?;
            }
        }
        ee = a.end();
    }

    // Scale bar, bottom left.
    let span = view.bounds.hi.x - view.bounds.lo.x;
    let metres = [0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0]
        .into_iter()
        .rev()
        .find(|&m| m <= span / 5.0)
        .unwrap_or(0.05);
    let y = (view.height - MARGIN / 2 - 6) as i32;
    let x0 = MARGIN as i32;
    let x1 = x0 + (metres * view.scale).round() as i32;
    root.draw(&PathElement::new(vec![(x0, y - 4), (x0, y), (x1, y), (x1, y - 4)], ink.stroke_width(2))).map_err(e)?;
    let words = if metres < 1.0 { format!("{:.0} cm", metres * 100.0) } else { format!("{metres:.0} m") };
    label(root, raster, &words, (x1 + 6, y - 9), 12, &ink).map_err(e)?;

    // Titles.
    label(root, raster, &f.title, (MARGIN as i32, 8), 17, &ink).map_err(e)?;
    label(root, raster, &f.subtitle, (MARGIN as i32, 30), 13, &TRANSIT).map_err(e)?;
    Ok(())
}

/// DejaVu Sans advance widths and left bearings (glyph xMin), in font units, for ' '..='~'.
///
/// plotters' ab_glyph text drops every glyph's left bearing (so "17" reads "1 7" and
/// "objects" reads "ob jects"); bitmap text is therefore set glyph by glyph from these.
const GLYPHS: [(u16, i16); 95] = [
    (651, 0),
    (821, 309),
    (942, 197),
    (1716, 158),
    (1303, 170),
    (1946, 113),
    (1597, 129),
    (563, 197),
    (799, 176),
    (799, 164),
    (1024, 61),
    (1716, 217),
    (651, 158),
    (739, 100),
    (651, 219),
    (690, 0),
    (1303, 135),
    (1303, 225),
    (1303, 150),
    (1303, 156),
    (1303, 100),
    (1303, 158),
    (1303, 143),
    (1303, 168),
    (1303, 139),
    (1303, 129),
    (690, 240),
    (690, 158),
    (1716, 217),
    (1716, 217),
    (1716, 217),
    (1087, 147),
    (2048, 135),
    (1401, 16),
    (1405, 201),
    (1430, 115),
    (1577, 201),
    (1294, 201),
    (1178, 201),
    (1587, 115),
    (1540, 201),
    (604, 201),
    (604, -106),
    (1343, 201),
    (1141, 201),
    (1767, 201),
    (1532, 201),
    (1612, 115),
    (1235, 201),
    (1612, 115),
    (1423, 201),
    (1300, 135),
    (1251, -6),
    (1499, 178),
    (1401, 16),
    (2025, 68),
    (1403, 61),
    (1251, -4),
    (1403, 92),
    (799, 176),
    (690, 0),
    (799, 199),
    (1716, 217),
    (1024, -20),
    (1024, 170),
    (1255, 123),
    (1300, 186),
    (1126, 113),
    (1300, 113),
    (1260, 113),
    (721, 47),
    (1300, 113),
    (1298, 186),
    (569, 193),
    (569, -37),
    (1186, 186),
    (569, 193),
    (1995, 186),
    (1298, 186),
    (1253, 113),
    (1300, 186),
    (1300, 113),
    (842, 186),
    (1067, 111),
    (803, 55),
    (1298, 174),
    (1212, 61),
    (1675, 86),
    (1212, 59),
    (1212, 61),
    (1075, 88),
    (1303, 256),
    (690, 260),
    (1303, 256),
    (1716, 217),
];
/// ab_glyph's pixel scale is per ascender - descender (1901 + 483 units), not per em.
const FONT_HEIGHT: Real = 2384.0;

/// Text at `pos` (top left): whole strings in SVG, glyph by glyph in bitmaps (see [`GLYPHS`]).
fn label<DB: DrawingBackend>(
    root: &Area<DB>,
    raster: bool,
    words: &str,
    pos: (i32, i32),
    size: u32,
    color: &RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let style = text(size, color);
    if !raster {
        return root.draw(&Text::new(words, pos, style));
    }
    let k = Real::from(size) / FONT_HEIGHT;
    let mut pen = Real::from(pos.0);
    let mut buf = [0u8; 4];
    for ch in words.chars() {
        let glyph = (ch as usize).checked_sub(32).and_then(|i| GLYPHS.get(i));
        let (advance, bearing) = match glyph {
            Some(&(a, b)) => (Real::from(a) * k, (Real::from(b) * k).floor()),
            None => {
                let c: &str = ch.encode_utf8(&mut buf);
                (Real::from(root.estimate_text_size(c, &style)?.0), 0.0)
            }
        };
        if !ch.is_whitespace() {
            let c: &str = ch.encode_utf8(&mut buf);
            root.draw(&Text::new(c, ((pen + bearing).round() as i32, pos.1), style.clone()))?;
        }
        pen += advance;
    }
    Ok(())
}

/// A dashed polyline in pixels: dashes `dash` long, `gap` apart, continuing across vertices.
fn dashed<DB: DrawingBackend>(
    root: &Area<DB>,
    pts: &[(i32, i32)],
    style: ShapeStyle,
    dash: i32,
    gap: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (dash, gap) = (Real::from(dash.max(1)), Real::from(gap.max(1)));
    let f = |p: (i32, i32)| (Real::from(p.0), Real::from(p.1));
    let px = |p: (Real, Real)| (p.0.round() as i32, p.1.round() as i32);
    let (mut on, mut left) = (true, dash);
    let mut current: Vec<(i32, i32)> = pts.first().map(|&p| vec![p]).unwrap_or_default();
    for w in pts.windows(2) {
        let (mut a, b) = (f(w[0]), f(w[1]));
        let mut len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        while len > 0.0 {
            let s = left.min(len);
            let p = (a.0 + (b.0 - a.0) * s / len, a.1 + (b.1 - a.1) * s / len);
            if on {
                current.push(px(p));
            }
            (a, len, left) = (p, len - s, left - s);
            if left <= 0.0 {
                if on && current.len() > 1 {
                    root.draw(&PathElement::new(std::mem::take(&mut current), style))?;
                }
                current.clear();
                on = !on;
                left = if on { dash } else { gap };
                if on {
                    current.push(px(a));
                }
            }
        }
    }
    if on && current.len() > 1 {
        root.draw(&PathElement::new(current, style))?;
    }
    Ok(())
}

/// A line from `p` to `q` with an arrowhead at `q`.
fn arrow<DB: DrawingBackend>(
    root: &Area<DB>,
    p: (i32, i32),
    q: (i32, i32),
    style: ShapeStyle,
    head: Real,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.draw(&PathElement::new(vec![p, q], style))?;
    let (dx, dy) = (Real::from(q.0 - p.0), Real::from(q.1 - p.1));
    let len = (dx * dx + dy * dy).sqrt();
    if len < 1.0 {
        return Ok(());
    }
    let head = head.min(0.6 * len).max(4.0);
    let (ux, uy) = (dx / len, dy / len);
    let wing = |side: Real| {
        let (c, s) = (0.5f64.cos(), side * 0.5f64.sin());
        let (rx, ry) = (ux * c - uy * s, ux * s + uy * c);
        ((Real::from(q.0) - rx * head).round() as i32, (Real::from(q.1) - ry * head).round() as i32)
    };
    root.draw(&Polygon::new(vec![q, wing(1.0), wing(-1.0)], style.color.filled()))?;
    Ok(())
}

/// Draws `frame` to `out` in the format its extension names.
fn write(view: &View, frame: &Frame, out: &Path) -> Result<()> {
    register_font();
    let ext = out.extension().and_then(|s| s.to_str()).unwrap_or("");
    let Some(format) = format_of(ext) else {
        bail!("{}: unknown picture format {ext:?} (use .svg or .png)", out.display());
    };
    let size = (view.width, view.height);
    match format {
        Format::Svg => {
            let root = SVGBackend::new(out, size).into_drawing_area();
            draw(&root, view, frame, format == Format::Png)?;
            root.present().map_err(|e| anyhow::anyhow!("{e}"))
        }
        Format::Png => {
            let root = BitMapBackend::new(out, size).into_drawing_area();
            draw(&root, view, frame, format == Format::Png)?;
            root.present().map_err(|e| anyhow::anyhow!("{e}"))
        }
    }
    .with_context(|| format!("writing {}", out.display()))
}

fn cost_of(scene: &Scene) -> Option<Real> {
    Cost::of(scene).map(|c| c.total)
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

fn scene_words(scene: &Scene) -> String {
    format!(
        "{}, {}",
        plural(scene.objects.len(), "object", "objects"),
        plural(scene.regions.len(), "region", "regions")
    )
}

fn status_words(plan: &Plan) -> String {
    match &plan.status {
        Status::Solved => "solved".to_string(),
        Status::OutOfActions { limit } => {
            format!("not solved: stopped at the limit of {limit} actions")
        }
        Status::Stuck { reason } => format!("not solved: stuck ({reason})"),
        other => format!("{other:?}"),
    }
}

fn action_words(scene: &Scene, a: &Action) -> String {
    match a {
        Action::Grasp { object, from, to } => {
            let id = scene.objects.get(*object).map_or("?", |o| o.id.as_str());
            format!("grasp {id} {:.2} m", (to.point() - from.point()).norm())
        }
        Action::Push { distance, .. } => format!("push {distance:.2} m"),
    }
}

/// Draws the scene (at its current poses) and, with a plan, the end effector's path and
/// the final state, to `out` (`.svg` or `.png`).
pub fn render(scene: &Scene, plan: Option<&Plan>, out: &Path) -> Result<()> {
    let initial = scene.poses();
    let frame = match plan {
        None => Frame {
            scene,
            state: &initial,
            faint: None,
            home: scene.home,
            actions: Vec::new(),
            title: format!(
                "{}, {}, J = {}",
                scene_words(scene),
                plural(scene.categories, "category", "categories"),
                cost_of(scene).map_or("?".to_string(), |j| format!("{j:.3}"))
            ),
            subtitle: "initial state".to_string(),
        },
        Some(plan) => {
            let last = plan.steps.last().map_or(&initial[..], |s| &s.state[..]);
            Frame {
                scene,
                state: last,
                faint: (!plan.steps.is_empty()).then_some(&initial[..]),
                home: scene.home,
                actions: plan.steps.iter().map(|s| (&s.action, Emphasis::Normal)).collect(),
                title: format!(
                    "{}, J = {:.3} -> {:.3}, {} ({}, {}), transit {:.2} m",
                    scene_words(scene),
                    plan.initial_cost,
                    plan.final_cost(),
                    plural(plan.steps.len(), "action", "actions"),
                    plural(plan.grasps(), "grasp", "grasps"),
                    plural(plan.pushes(), "push", "pushes"),
                    plan.transit()
                ),
                subtitle: format!(
                    "{}; final state solid, initial faint; grey: transit, blue dashed: grasps, red arrows: pushes",
                    status_words(plan)
                ),
            }
        }
    };
    let actions: Vec<&Action> = frame.actions.iter().map(|(a, _)| *a).collect();
    let view = View::new(bounds(scene, [&initial[..], frame.state], &actions));
    write(&view, &frame, out)
}

/// One picture per step into `dir` (`step-000.png` is the initial state, then one per step).
pub fn render_steps(scene: &Scene, plan: &Plan, dir: &Path, ext: &str) -> Result<()> {
    let ext = ext.trim_start_matches('.');
    if format_of(ext).is_none() {
        bail!("{}: unknown picture format {ext:?} (use svg or png)", dir.display());
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let initial = scene.poses();
    let actions: Vec<&Action> = plan.steps.iter().map(|s| &s.action).collect();
    let states = std::iter::once(&initial[..]).chain(plan.steps.iter().map(|s| &s.state[..]));
    let view = View::new(bounds(scene, states, &actions));
    let digits = plan.steps.len().to_string().len().max(3);
    let total = plan.steps.len();
    for k in 0..=total {
        let (state, faint) = match k {
            0 => (&initial[..], None),
            1 => (&plan.steps[0].state[..], Some(&initial[..])),
            _ => (&plan.steps[k - 1].state[..], Some(&plan.steps[k - 2].state[..])),
        };
        let shown: Vec<(&Action, Emphasis)> = plan.steps[..k]
            .iter()
            .enumerate()
            .map(|(q, s)| (&s.action, if q + 1 == k { Emphasis::Highlight } else { Emphasis::Faint }))
            .collect();
        let (title, subtitle) = if k == 0 {
            let j = cost_of(scene).map_or(plan.initial_cost, |j| j);
            (
                format!("{}, J = {j:.3}", scene_words(scene)),
                format!("initial state; the plan has {}", plural(total, "action", "actions")),
            )
        } else {
            let step = &plan.steps[k - 1];
            let before = if k == 1 { plan.initial_cost } else { plan.steps[k - 2].cost_after };
            let transit: Real = plan.steps[..k].iter().map(|s| s.transit).sum();
            (
                format!(
                    "step {k} of {total}: {}, J = {before:.3} -> {:.3}",
                    action_words(scene, &step.action),
                    step.cost_after
                ),
                format!(
                    "{}; transit {:.2} m this step, {transit:.2} m so far{}",
                    scene_words(scene),
                    step.transit,
                    if k == total { format!("; {}", status_words(plan)) } else { String::new() }
                ),
            )
        };
        let frame = Frame { scene, state, faint, home: scene.home, actions: shown, title, subtitle };
        let out = dir.join(format!("step-{k:0digits$}.{}", ext.to_ascii_lowercase()));
        write(&view, &frame, &out)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use pushgrasp_core::plan::Step;
    use pushgrasp_core::scene::{ObjectDesc, ReachDesc, RegionDesc, SceneDesc, ShapeDesc};

    fn scene() -> Scene {
        let rect = |x0: f64, x1: f64| vec![[x0, 1.15], [x1, 1.15], [x1, 1.65], [x0, 1.65]];
        let object = |k: usize, category: i64, shape: ShapeDesc, pose: [f64; 3]| ObjectDesc {
            id: format!("o{k}"),
            category,
            shape,
            pose,
        };
        let d = SceneDesc {
            categories: 2,
            objects: vec![
                object(0, 0, ShapeDesc::Box { w: 0.05, h: 0.05 }, [0.1, 0.7, 0.0]),
                object(1, 1, ShapeDesc::Polygon(vec![[-0.03, -0.02], [0.03, -0.02], [0.0, 0.03]]), [0.2, 0.65, 0.4]),
                object(2, 0, ShapeDesc::Box { w: 0.05, h: 0.03 }, [-0.3, 0.9, 1.0]),
            ],
            regions: vec![
                RegionDesc { id: "r0".into(), polygon: rect(-1.05, -0.05), capacity: vec![2, 0] },
                RegionDesc { id: "r1".into(), polygon: rect(0.05, 1.05), capacity: vec![0, 1] },
            ],
            base: [0.0, -0.1],
            reach: ReachDesc::Annulus([0.2, 2.0]),
            home: Some([0.0, 0.5]),
            pusher_width: 0.08,
            pusher_thickness: 0.02,
            friction: None,
        };
        Scene::new(&d).unwrap()
    }

    fn plan(scene: &Scene) -> Plan {
        let mut state = scene.poses();
        let grasp = Action::Grasp { object: 1, from: state[1], to: Pose::new(0.5, 1.3, 0.4) };
        state[1] = Pose::new(0.5, 1.3, 0.4);
        let s1 = state.clone();
        let push = Action::Push { start: Point::new(-0.3, 0.6), direction: Vector::new(0.0, 1.0), distance: 0.6 };
        state[0] = Pose::new(0.1, 0.7, 0.0);
        state[2] = Pose::new(-0.3, 1.4, 1.0);
        let step = |action: Action, state: Vec<Pose>, cost: f64| Step {
            transit: action.transit_from(&scene.home),
            action,
            cost_after: cost,
            predicted_cost: cost,
            planning_seconds: 0.01,
            state,
            out_of_time: false,
            motion: None,
        };
        Plan {
            initial_cost: 1.2,
            steps: vec![step(grasp, s1, 0.9), step(push, state, 0.4)],
            status: Status::OutOfActions { limit: 2 },
        }
    }

    #[test]
    fn renders_svg_and_png_with_and_without_a_plan() {
        let scene = scene();
        let plan = plan(&scene);
        let dir = tempfile::tempdir().unwrap();
        for (name, plan) in [("plan", Some(&plan)), ("scene", None)] {
            let svg = dir.path().join(format!("{name}.svg"));
            let png = dir.path().join(format!("{name}.png"));
            render(&scene, plan, &svg).unwrap();
            render(&scene, plan, &png).unwrap();
            let text = std::fs::read_to_string(&svg).unwrap();
            assert!(text.contains("<svg") && text.contains("r0") && text.contains("r1: cap [0, 1]"), "{text}");
            assert!(text.contains("3 objects, 2 regions"));
            let bytes = std::fs::read(&png).unwrap();
            assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG");
        }
        let text = std::fs::read_to_string(dir.path().join("plan.svg")).unwrap();
        assert!(text.contains("2 actions (1 grasp, 1 push), transit"), "{text}");
        assert!(render(&scene, None, &dir.path().join("x.jpg")).is_err());
        assert!(render(&scene, None, &dir.path().join("noext")).is_err());
    }

    #[test]
    fn renders_one_picture_per_step() {
        let scene = scene();
        let plan = plan(&scene);
        let dir = tempfile::tempdir().unwrap();
        let steps = dir.path().join("steps");
        render_steps(&scene, &plan, &steps, "svg").unwrap();
        render_steps(&scene, &plan, &steps, ".png").unwrap();
        for k in 0..=2 {
            for ext in ["svg", "png"] {
                assert!(steps.join(format!("step-{k:03}.{ext}")).is_file(), "step {k} {ext}");
            }
        }
        assert!(!steps.join("step-003.svg").exists());
        let text = std::fs::read_to_string(steps.join("step-002.svg")).unwrap();
        assert!(text.contains("step 2 of 2: push 0.60 m"), "{text}");
        assert!(render_steps(&scene, &plan, &steps, "gif").is_err());
    }

    #[test]
    fn degenerate_scenes_render() {
        let dir = tempfile::tempdir().unwrap();
        let one_region = SceneDesc {
            categories: 1,
            objects: Vec::new(),
            regions: vec![RegionDesc {
                id: "r0".into(),
                polygon: vec![[0.0, 1.0], [0.2, 1.0], [0.1, 1.2]],
                capacity: vec![3],
            }],
            base: [0.0, 0.0],
            reach: ReachDesc::Annulus([0.2, 2.0]),
            home: None,
            pusher_width: 0.08,
            pusher_thickness: 0.02,
            friction: None,
        };
        let scene = Scene::new(&one_region).unwrap();
        let empty = Plan { initial_cost: 0.0, steps: Vec::new(), status: Status::Solved };
        for ext in ["svg", "png"] {
            render(&scene, None, &dir.path().join(format!("a.{ext}"))).unwrap();
            render(&scene, Some(&empty), &dir.path().join(format!("b.{ext}"))).unwrap();
            render_steps(&scene, &empty, &dir.path().join("s"), ext).unwrap();
            assert!(dir.path().join(format!("s/step-000.{ext}")).is_file());
        }
        let none = Scene::new(&SceneDesc { regions: Vec::new(), ..one_region }).unwrap();
        render(&none, None, &dir.path().join("c.png")).unwrap();
    }
}

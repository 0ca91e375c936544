//! Pictures of scenes and plans: SVG or PNG by the output's extension, and animated GIFs.
//!
//! Everything is drawn in table coordinates (metres, x right, y away from the robot) with
//! equal aspect and axes in metres: the reach, the robot base and home, the regions tinted
//! by what they accept with their capacities in words, the objects coloured by category
//! (or by region, see `colours`) with their reference points, and with a plan the end
//! effector's path (transit thin and grey, grasps dashed, pushes as thick arrows with the
//! bar at its start), the actions numbered. A legend on the right explains all of it.

mod colours;
mod gif;
mod legend;
mod reach;
mod strokes;
mod text;
mod view;

use anyhow::{bail, Context, Result};
pub(crate) use colours::{hex, Colours};
use colours::{ARM, GRASP, HIGHLIGHT, INK, PUSH, TRANSIT};
pub(crate) use legend::LegendEntry;
use legend::{capacity_words, plural, Kind, Legend, Numbering};
use plotters::prelude::*;
use plotters::style::RGBColor;
use pushgrasp_core::math::{Point, Pose, Real, Vector};
use pushgrasp_core::Cost;
use pushgrasp_core::{Action, Plan, Status};
use pushgrasp_core::{Region, State};
use reach::{draw_reach, reach_outline};
use std::path::Path;
use strokes::{arrow, dashed};
use text::register_font;
use text::{boxed_label, label, text_width, wrap, Area};
use view::{Bounds, Size, View, ANIMATION, MARGIN, PICTURE};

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

/// How a step's action is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Emphasis {
    Normal,
    Faint,
    Highlight,
}

/// One picture's content: a state, optionally a faint earlier state, actions and titles.
struct Frame<'a> {
    state: &'a [Pose],
    faint: Option<&'a [Pose]>,
    /// The actions in order from the end effector's start, `home`.
    actions: Vec<(&'a Action, Emphasis)>,
    /// The arm as each action begins (an arm plan's), drawn where the action is numbered.
    arms: Vec<Option<Silhouette>>,
    title: String,
    subtitle: String,
}

/// What every frame of a picture or an animation shares: the scene, its colours, the
/// legend and where everything goes.
struct Layout<'a> {
    scene: &'a State,
    colours: Colours,
    legend: Legend,
    numbering: Option<Numbering>,
    view: View,
}

impl<'a> Layout<'a> {
    /// Room for `states` and `actions` in a picture of `size`.
    fn new<'s>(
        scene: &'a State,
        kind: Kind,
        states: impl IntoIterator<Item = &'s [Pose]>,
        actions: &[&Action],
        size: Size,
    ) -> Layout<'a> {
        let colours = Colours::of(scene);
        let legend = Legend::new(scene, &colours, kind);
        let numbering = match kind {
            Kind::Scene | Kind::Replay => None,
            Kind::Plan(n) | Kind::Steps(n) => Some(n),
        };
        let view = View::new(bounds(scene, states, actions), size, legend.height());
        Layout { scene, colours, legend, numbering, view }
    }
}

fn placed(scene: &State, i: usize, pose: &Pose) -> Vec<Point> {
    let shape = &scene.shapes()[scene.objects()[i].shape];
    shape.vertices().iter().map(|v| pose.apply(v)).collect()
}

/// The bar of a push at its start: `width` across the direction, `thickness` along it.
fn bar(scene: &State, start: &Point, direction: &Vector) -> [Point; 4] {
    let d = if direction.norm() > 1e-12 { direction.normalize() } else { Vector::new(0.0, 1.0) };
    let across = Vector::new(-d.y, d.x) * (scene.pusher().width / 2.0);
    let along = d * (scene.pusher().thickness / 2.0);
    [start - across - along, start + across - along, start + across + along, start - across + along]
}

/// Bounds of everything a picture of the scene with these states and actions shows.
fn bounds<'a>(scene: &State, states: impl IntoIterator<Item = &'a [Pose]>, actions: &[&Action]) -> Bounds {
    let mut b = Bounds::empty();
    for r in scene.regions() {
        r.polygon.vertices().iter().for_each(|p| b.add(p));
    }
    b.add(&scene.reach().base());
    b.add(&scene.home());
    for state in states {
        for (i, pose) in state.iter().enumerate().take(scene.objects().len()) {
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

/// The arm seen from above: its links as `(from, to, radius)` on the table plane.
type Silhouette = Vec<(Point, Point, Real)>;

/// The arm of an arm plan's steps as each action begins (forward kinematics of the step's
/// joints at its pick, or its push's first instant on the line); none without joints.
fn silhouettes(scene: &State, steps: &[pushgrasp_core::Step]) -> Vec<Option<Silhouette>> {
    let figure = crate::arm_figure::Figure::of(scene);
    steps
        .iter()
        .map(|step| {
            let f = figure.as_ref()?;
            let track = f.track(step)?;
            let q = track.joints_at(crate::arm_figure::action_window(f, &track, step).0)?;
            let p = f.points(&q);
            let flat = |k: usize| Point::new(p[k].x, p[k].y);
            Some(f.links().iter().map(|&(a, b, r)| (flat(a), flat(b), r)).collect())
        })
        .collect()
}

/// Draws the arm faintly: each link seen from above a stroke as wide as it is (the
/// pedestal, upright, is the base's mark already).
fn draw_silhouette<DB: DrawingBackend>(root: &Area<DB>, view: &View, arm: &Silhouette) -> DrawResult<DB> {
    let colour = ARM.mix(0.1);
    for (a, b, r) in arm {
        if (b - a).norm() < 1e-3 {
            continue;
        }
        let w = (2.0 * r * view.scale).round().max(1.0);
        root.draw(&PathElement::new(vec![view.px(a), view.px(b)], colour.stroke_width(w as u32)))?;
    }
    Ok(())
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Light grid lines at the ticks (under everything) and the drawing's frame.
fn draw_grid<DB: DrawingBackend>(root: &Area<DB>, view: &View) -> DrawResult<DB> {
    let (x0, y0) = (view.left.round() as i32, view.top.round() as i32);
    let (x1, y1) = (x0 + view.plot_width, y0 + view.plot_height);
    let b = view.bounds;
    let grid = INK.mix(0.07).stroke_width(1);
    for (m, _) in view.ticks(b.lo.x, b.hi.x) {
        let x = view.px(&Point::new(m, b.lo.y)).0;
        root.draw(&PathElement::new(vec![(x, y0), (x, y1)], grid))?;
    }
    for (m, _) in view.ticks(b.lo.y, b.hi.y) {
        let y = view.px(&Point::new(b.lo.x, m)).1;
        root.draw(&PathElement::new(vec![(x0, y), (x1, y)], grid))?;
    }
    root.draw(&Rectangle::new([(x0, y0), (x1, y1)], INK.mix(0.3).stroke_width(1)))
}

/// The axes' ticks and numbers (metres), left and below the drawing.
fn draw_axes<DB: DrawingBackend>(root: &Area<DB>, view: &View, raster: bool) -> DrawResult<DB> {
    let (x0, y0) = (view.left.round() as i32, view.top.round() as i32);
    let y1 = y0 + view.plot_height;
    let b = view.bounds;
    let tick = INK.mix(0.6).stroke_width(1);
    let size = 11;
    for (m, words) in view.ticks(b.lo.x, b.hi.x) {
        let x = view.px(&Point::new(m, b.lo.y)).0;
        root.draw(&PathElement::new(vec![(x, y1), (x, y1 + 4)], tick))?;
        let w = text_width(&words, size).round() as i32;
        label(root, raster, &words, (x - w / 2, y1 + 6), size, &INK)?;
    }
    for (m, words) in view.ticks(b.lo.y, b.hi.y) {
        let y = view.px(&Point::new(b.lo.x, m)).1;
        root.draw(&PathElement::new(vec![(x0 - 4, y), (x0, y)], tick))?;
        let w = text_width(&words, size).round() as i32;
        label(root, raster, &words, (x0 - 6 - w, y - 6), size, &INK)?;
    }
    let x_name = "x (m)";
    let w = text_width(x_name, 12).round() as i32;
    label(root, raster, x_name, (x0 + view.plot_width - w, y1 + 19), 12, &INK)?;
    label(root, raster, "y (m)", (MARGIN as i32, y0 - 16), 12, &INK)
}

/// Where a region's words go: inside its top left corner when that is in the region (a
/// rectangle), else centred on its vertices' mean (inside, for it is convex).
fn label_anchor(region: &Region) -> (Point, bool) {
    let polygon = &region.polygon;
    let (lo, hi) = polygon.aabb();
    let corner = Point::new(lo.x, hi.y);
    let nudged = Point::new(lo.x + 0.02 * (hi.x - lo.x), hi.y - 0.02 * (hi.y - lo.y));
    if polygon.contains(&nudged, 0.0) {
        return (corner, false);
    }
    let v = polygon.vertices();
    let n = v.len().max(1) as Real;
    let mean = v.iter().fold(Vector::zeros(), |a, p| a + p.coords) / n;
    (Point::from(mean), true)
}

/// The strip under a region's words, when it accepts several categories that have their
/// own colours: each accepted category's colour and its share of the capacity.
fn strip(colours: &Colours, capacity: &[usize]) -> Option<Vec<(RGBColor, Real)>> {
    let taken = capacity.iter().filter(|&&n| n > 0).count();
    if colours.by_region || taken < 2 {
        return None;
    }
    let total: Real = capacity.iter().map(|&n| n as Real).sum();
    let shares = capacity.iter().enumerate().filter(|&(_, &n)| n > 0);
    Some(shares.map(|(k, &n)| (colours.category[k], n as Real / total)).collect())
}

/// Draws the frame on any backend.
fn draw<DB: DrawingBackend>(root: &Area<DB>, layout: &Layout, f: &Frame, raster: bool) -> Result<()> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("drawing failed: {e}");
    let (scene, view, colours) = (layout.scene, &layout.view, &layout.colours);
    root.fill(&WHITE).map_err(e)?;
    draw_grid(root, view).map_err(e)?;
    draw_reach(root, view, scene).map_err(e)?;

    // Regions, tinted by what they accept.
    for (j, r) in scene.regions().iter().enumerate() {
        let pts: Vec<(i32, i32)> = r.polygon.vertices().iter().map(|p| view.px(p)).collect();
        root.draw(&Polygon::new(pts.clone(), colours.region_fill[j].filled())).map_err(e)?;
        let mut ring = pts.clone();
        ring.push(pts[0]);
        root.draw(&PathElement::new(ring, colours.region_edge[j].stroke_width(2))).map_err(e)?;
    }

    // Robot base and home.
    let base = view.px(&scene.reach().base());
    root.draw(&Rectangle::new([(base.0 - 6, base.1 - 6), (base.0 + 6, base.1 + 6)], INK.filled())).map_err(e)?;
    label(root, raster, "base", (base.0 + 9, base.1 - 7), 12, &INK).map_err(e)?;
    let home = view.px(&scene.home());
    root.draw(&Cross::new(home, 5, INK.stroke_width(2))).map_err(e)?;
    label(root, raster, "home", (home.0 + 8, home.1 + 2), 12, &INK).map_err(e)?;

    // Under the objects, the arm where an action is numbered (a step's picture: its own
    // action only).
    if let Some(numbering) = layout.numbering {
        for (i, (&(_, emphasis), arm)) in f.actions.iter().zip(&f.arms).enumerate() {
            let shown = match emphasis {
                Emphasis::Faint => false,
                Emphasis::Highlight => true,
                Emphasis::Normal => numbering.shows(i),
            };
            if let (true, Some(arm)) = (shown, arm) {
                draw_silhouette(root, view, arm).map_err(e)?;
            }
        }
    }

    // Objects: the faint earlier state, then the current one with its reference points.
    let object = |pose: &Pose, i: usize, fill: f64, edge: f64| -> Result<()> {
        let pts: Vec<(i32, i32)> = placed(scene, i, pose).iter().map(|p| view.px(p)).collect();
        root.draw(&Polygon::new(pts.clone(), colours.object(scene, i).mix(fill).filled())).map_err(e)?;
        let mut ring = pts.clone();
        ring.push(pts[0]);
        root.draw(&PathElement::new(ring, INK.mix(edge).stroke_width(1))).map_err(e)?;
        Ok(())
    };
    if let Some(faint) = f.faint {
        for (i, pose) in faint.iter().enumerate().take(scene.objects().len()) {
            object(pose, i, 0.18, 0.25)?;
        }
    }
    let objects = f.state.iter().enumerate().take(scene.objects().len());
    for (i, pose) in objects.clone() {
        object(pose, i, 0.9, 0.85)?;
    }
    for (i, pose) in objects {
        let size = scene.shapes()[scene.objects()[i].shape].bounding_radius() * view.scale;
        let r = (size * 0.12).clamp(1.0, 2.5).round() as i32;
        root.draw(&Circle::new(view.px(&pose.point()), r, INK.filled())).map_err(e)?;
    }

    // Region labels over the objects: the id and the capacities in words.
    for (j, r) in scene.regions().iter().enumerate() {
        let (lo, hi) = r.polygon.aabb();
        let room = ((hi.x - lo.x) * view.scale - 10.0).max(110.0);
        let words = format!("{}: {}", r.id, capacity_words(scene, j));
        let lines = wrap(&words, 12, room);
        let width = lines.iter().map(|l| text_width(l, 12)).fold(0.0, Real::max);
        let (anchor, centred) = label_anchor(r);
        let (ax, ay) = view.px(&anchor);
        let (x, y) = if centred {
            (ax - (width / 2.0).round() as i32 - 5, ay - 5 - 15 * lines.len() as i32 / 2)
        } else {
            (ax, ay)
        };
        for (k, line) in lines.iter().enumerate() {
            let dx = if centred { ((width - text_width(line, 12)) / 2.0).round() as i32 } else { 0 };
            boxed_label(root, raster, line, (x + 5 + dx, y + 5 + 15 * k as i32), 12, &colours.region_edge[j])
                .map_err(e)?;
        }
        // Under the words, the accepted categories' colours in proportion to the capacities
        // (the tint alone mixes them).
        if let Some(shares) = strip(colours, &r.capacity) {
            let (top, mut pen) = (y + 5 + 15 * lines.len() as i32 + 1, Real::from(x + 5));
            for (colour, share) in shares {
                let next = pen + width * share;
                let rect = [(pen.round() as i32, top), (next.round() as i32, top + 5)];
                root.draw(&Rectangle::new(rect, colour.filled())).map_err(e)?;
                pen = next;
            }
        }
    }

    // The end effector's path: transit to each action's start, then the action.
    let mut ee = scene.home();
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
                root.draw(&Circle::new(p, 3 + boost, color.mix(alpha).stroke_width(1))).map_err(e)?;
                root.draw(&Circle::new(q, 3 + boost, color.mix(alpha).filled())).map_err(e)?;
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

    // Numbers at where the actions begin (thinned when crowded; this step's always).
    if let Some(numbering) = layout.numbering {
        for (i, &(a, emphasis)) in f.actions.iter().enumerate() {
            if !(numbering.shows(i) || emphasis == Emphasis::Highlight) {
                continue;
            }
            let (sx, sy) = view.px(&a.start());
            let (cx, cy) = match a {
                // Behind the bar, on the side it comes from.
                Action::Push { direction, .. } if direction.norm() > 1e-12 => {
                    let d = direction.normalize();
                    (Real::from(sx) - d.x * 16.0, Real::from(sy) + d.y * 16.0)
                }
                _ => (Real::from(sx) - 10.0, Real::from(sy) - 10.0),
            };
            let words = (i + 1).to_string();
            let w = text_width(&words, 11);
            let color = if emphasis == Emphasis::Highlight { HIGHLIGHT } else { INK };
            let pos = ((cx - w / 2.0).round() as i32, (cy - 6.0).round() as i32);
            boxed_label(root, raster, &words, pos, 11, &color).map_err(e)?;
        }
    }

    draw_axes(root, view, raster).map_err(e)?;
    layout.legend.draw(root, raster, view.legend).map_err(e)?;
    label(root, raster, &f.title, (MARGIN as i32, 8), 17, &INK).map_err(e)?;
    label(root, raster, &f.subtitle, (MARGIN as i32, 30), 13, &TRANSIT).map_err(e)?;
    Ok(())
}

/// Draws `frame` to `out` in the format its extension names.
fn write(layout: &Layout, frame: &Frame, out: &Path) -> Result<()> {
    register_font();
    let ext = out.extension().and_then(|s| s.to_str()).unwrap_or("");
    let Some(format) = format_of(ext) else {
        bail!("{}: unknown picture format {ext:?} (use .svg or .png)", out.display());
    };
    let size = (layout.view.width, layout.view.height);
    match format {
        Format::Svg => {
            let root = SVGBackend::new(out, size).into_drawing_area();
            draw(&root, layout, frame, false)?;
            root.present().map_err(|e| anyhow::anyhow!("{e}"))
        }
        Format::Png => {
            let root = BitMapBackend::new(out, size).into_drawing_area();
            draw(&root, layout, frame, true)?;
            root.present().map_err(|e| anyhow::anyhow!("{e}"))
        }
    }
    .with_context(|| format!("writing {}", out.display()))
}

fn cost_of(scene: &State) -> Option<Real> {
    Cost::of(scene).map(|c| c.total)
}

fn scene_words(scene: &State) -> String {
    format!(
        "{}, {}",
        plural(scene.objects().len(), "object", "objects"),
        plural(scene.regions().len(), "region", "regions")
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

fn action_words(scene: &State, a: &Action) -> String {
    match a {
        Action::Grasp { object, from, to } => {
            let id = scene.objects().get(*object).map_or("?", |o| o.id.as_str());
            format!("grasp {id} {:.2} m", (to.point() - from.point()).norm())
        }
        Action::Push { distance, .. } => format!("push {distance:.2} m"),
    }
}

/// Draws the scene (at its current poses) and, with a plan, the end effector's path and
/// the final state, to `out` (`.svg` or `.png`).
pub fn render(scene: &State, plan: Option<&Plan>, out: &Path) -> Result<()> {
    let initial = scene.poses();
    let (frame, kind) = match plan {
        None => (
            Frame {
                state: initial,
                faint: None,
                actions: Vec::new(),
                arms: Vec::new(),
                title: format!(
                    "{}, {}, J = {}",
                    scene_words(scene),
                    plural(scene.categories(), "category", "categories"),
                    cost_of(scene).map_or("?".to_string(), |j| format!("{j:.3}"))
                ),
                subtitle: "initial state".to_string(),
            },
            Kind::Scene,
        ),
        Some(plan) => {
            let last = plan.steps.last().map_or(initial, |s| &s.state[..]);
            let frame = Frame {
                state: last,
                faint: (!plan.steps.is_empty()).then_some(initial),
                actions: plan.steps.iter().map(|s| (&s.action, Emphasis::Normal)).collect(),
                arms: silhouettes(scene, &plan.steps),
                title: format!(
                    "{}, J = {:.3} -> {:.3}, {} ({}, {}), transit {:.2} m{}",
                    scene_words(scene),
                    plan.initial_cost,
                    plan.final_cost(),
                    plural(plan.steps.len(), "action", "actions"),
                    plural(plan.grasps(), "grasp", "grasps"),
                    plural(plan.pushes(), "push", "pushes"),
                    plan.transit(),
                    crate::talk::arm_motion(plan).trim_end_matches(',').replace(" arm", ", arm")
                ),
                subtitle: format!("{}; the final state, where the objects started faint", status_words(plan)),
            };
            (frame, Kind::Plan(Numbering::new(plan.steps.len())))
        }
    };
    let actions: Vec<&Action> = frame.actions.iter().map(|(a, _)| *a).collect();
    let layout = Layout::new(scene, kind, [initial, frame.state], &actions, PICTURE);
    write(&layout, &frame, out)
}

/// The layout every step of `plan` is drawn in at `size`.
fn steps_layout<'a>(scene: &'a State, plan: &Plan, initial: &[Pose], size: Size) -> Layout<'a> {
    let actions: Vec<&Action> = plan.steps.iter().map(|s| &s.action).collect();
    let states = std::iter::once(initial).chain(plan.steps.iter().map(|s| &s.state[..]));
    Layout::new(scene, Kind::Steps(Numbering::new(plan.steps.len())), states, &actions, size)
}

/// The picture after `k` steps of `plan` (0: the initial state).
fn step_frame<'a>(scene: &State, plan: &'a Plan, initial: &'a [Pose], k: usize) -> Frame<'a> {
    let total = plan.steps.len();
    let (state, faint) = match k {
        0 => (initial, None),
        1 => (&plan.steps[0].state[..], Some(initial)),
        _ => (&plan.steps[k - 1].state[..], Some(&plan.steps[k - 2].state[..])),
    };
    let actions: Vec<(&Action, Emphasis)> = plan.steps[..k]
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
    let arms = silhouettes(scene, &plan.steps[..k]);
    Frame { state, faint, actions, arms, title, subtitle }
}

/// One picture per step into `dir` (`step-000.png` is the initial state, then one per step).
pub fn render_steps(scene: &State, plan: &Plan, dir: &Path, ext: &str) -> Result<()> {
    let ext = ext.trim_start_matches('.');
    if format_of(ext).is_none() {
        bail!("{}: unknown picture format {ext:?} (use svg or png)", dir.display());
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let initial = scene.poses();
    let layout = steps_layout(scene, plan, initial, PICTURE);
    let digits = plan.steps.len().to_string().len().max(3);
    for k in 0..=plan.steps.len() {
        let frame = step_frame(scene, plan, initial, k);
        let out = dir.join(format!("step-{k:0digits$}.{}", ext.to_ascii_lowercase()));
        write(&layout, &frame, &out)?;
    }
    Ok(())
}

/// What the replay page shows as the pictures do: the same colours, words and legend.
pub(crate) struct Look {
    /// The table's part to show (every state and action, padded), metres.
    pub lo: Point,
    pub hi: Point,
    /// Per object.
    pub object: Vec<RGBColor>,
    /// Per region: fill, edge, and "r0: 41 of category 0, 10 of category 1" in lines that
    /// fit the region at 15 px on a page 1000 px wide.
    pub region_fill: Vec<RGBColor>,
    pub region_edge: Vec<RGBColor>,
    pub region_words: Vec<Vec<String>>,
    /// Where the words go: the top left corner of the first line, or the centre of them all.
    pub region_anchor: Vec<(Point, bool)>,
    /// Per region, the strip under its words: its width in metres (as the words' at 15 px
    /// on a page 1000 px wide) and the accepted categories' colours with their shares;
    /// empty where the pictures draw none.
    pub region_strip: Vec<(Real, Vec<(RGBColor, Real)>)>,
    /// The reach's edge, polylines in metres.
    pub reach: Vec<Vec<Point>>,
    /// Legend items: glyph name, its fill and edge colours if any, words.
    pub legend: Vec<LegendEntry>,
}

/// The look of `plan` over `scene` for the replay page.
pub(crate) fn look(scene: &State, plan: &Plan) -> Look {
    let initial = scene.poses();
    let actions: Vec<&Action> = plan.steps.iter().map(|s| &s.action).collect();
    let states = std::iter::once(initial).chain(plan.steps.iter().map(|s| &s.state[..]));
    let b = bounds(scene, states, &actions).padded();
    let colours = Colours::of(scene);
    let inside = |p: &Point| p.x >= b.lo.x && p.x <= b.hi.x && p.y >= b.lo.y && p.y <= b.hi.y;
    // Pixels per metre on a page 1000 px wide.
    let density = 1000.0 / (b.hi.x - b.lo.x).max(1e-9);
    Look {
        lo: b.lo,
        hi: b.hi,
        object: (0..scene.objects().len()).map(|i| colours.object(scene, i)).collect(),
        region_words: (0..scene.regions().len())
            .map(|j| {
                let r = &scene.regions()[j];
                let (lo, hi) = r.polygon.aabb();
                let room = ((hi.x - lo.x) * density - 10.0).max(110.0);
                wrap(&format!("{}: {}", r.id, capacity_words(scene, j)), 15, room)
            })
            .collect(),
        region_anchor: scene.regions().iter().map(label_anchor).collect(),
        region_strip: scene
            .regions()
            .iter()
            .enumerate()
            .map(|(j, r)| match strip(&colours, &r.capacity) {
                None => (0.0, Vec::new()),
                Some(shares) => {
                    let (lo, hi) = r.polygon.aabb();
                    let room = ((hi.x - lo.x) * density - 10.0).max(110.0);
                    let words = format!("{}: {}", r.id, capacity_words(scene, j));
                    let width = wrap(&words, 15, room).iter().map(|l| text_width(l, 15)).fold(0.0, Real::max);
                    (width / density, shares)
                }
            })
            .collect(),
        reach: reach_outline(scene, inside, density),
        legend: Legend::new(scene, &colours, Kind::Replay).entries(),
        region_fill: colours.region_fill,
        region_edge: colours.region_edge,
    }
}

/// An animated GIF of `plan` to `out`: the initial state, then one frame per step, looping.
pub fn render_gif(scene: &State, plan: &Plan, out: &Path) -> Result<()> {
    register_font();
    let initial = scene.poses();
    let layout = steps_layout(scene, plan, initial, ANIMATION);
    let (w, h) = (layout.view.width, layout.view.height);
    let mut gif = gif::Animation::create(out, w, h).with_context(|| format!("writing {}", out.display()))?;
    let total = plan.steps.len();
    // About 40 s for the whole plan, 0.2-0.8 s a step; the ends held longer.
    let per_step = (4000 / total.max(1)).clamp(20, 80) as u16;
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    for k in 0..=total {
        let frame = step_frame(scene, plan, initial, k);
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            draw(&root, &layout, &frame, true)?;
            root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
        }
        let delay = if k == total {
            300
        } else if k == 0 {
            120
        } else {
            per_step
        };
        gif.add(&buf, delay).with_context(|| format!("writing {}", out.display()))?;
    }
    gif.finish().with_context(|| format!("writing {}", out.display()))
}
#[cfg(test)]
mod tests {
    use super::*;
    use pushgrasp_core::{ObjectDesc, RegionDesc, SceneDesc, ShapeDesc, Step};

    fn scene() -> State {
        let rect = |x0: f64, x1: f64| vec![[x0, 1.15], [x1, 1.15], [x1, 1.65], [x0, 1.65]];
        let object = |k: usize, category: i64, shape: ShapeDesc, pose: [f64; 3]| ObjectDesc {
            id: format!("o{k}"),
            category,
            shape,
            pose,
            height: None,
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
            reach: pushgrasp_core::ReachDesc::Annulus([0.2, 2.0]),
            home: Some([0.0, 0.5]),
            pusher_width: 0.08,
            pusher_thickness: 0.02,
            friction: None,
        };
        State::new(&d).unwrap()
    }

    fn plan(scene: &State) -> Plan {
        let mut state = scene.poses().to_vec();
        let grasp = Action::Grasp { object: 1, from: state[1], to: Pose::new(0.5, 1.3, 0.4) };
        state[1] = Pose::new(0.5, 1.3, 0.4);
        let s1 = state.clone();
        let push = Action::Push { start: Point::new(-0.3, 0.6), direction: Vector::new(0.0, 1.0), distance: 0.6 };
        state[0] = Pose::new(0.1, 0.7, 0.0);
        state[2] = Pose::new(-0.3, 1.4, 1.0);
        let step = |action: Action, state: Vec<Pose>, cost: f64| Step {
            transit: action.transit_from(&scene.home()),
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
            rating: None,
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
            assert!(
                text.contains("<svg")
                    && text.contains("r0")
                    && text.contains("r1: 1 of category 1")
                    && text.contains("r0 accepts 2 of category 0"),
                "{text}"
            );
            assert!(text.contains("3 objects, 2 regions"));
            // The legend, the axes and the membership note.
            for words in [
                "x (m)",
                "y (m)",
                "category 1: 1 object",
                "the reference point",
                "reach: the end effector acts from 0.20 to 2.00 m",
            ] {
                assert!(text.contains(words), "{name}: no {words:?}");
            }
            let plan_only =
                ["grasp: lifted at the ring", "push: the bar (8 x 2 cm", "faint: where the objects started"];
            assert!(plan_only.iter().all(|w| text.contains(w) == plan.is_some()), "{name}");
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
            reach: pushgrasp_core::ReachDesc::Annulus([0.2, 2.0]),
            home: None,
            pusher_width: 0.08,
            pusher_thickness: 0.02,
            friction: None,
        };
        let scene = State::new(&one_region).unwrap();
        let empty = Plan { initial_cost: 0.0, steps: Vec::new(), status: Status::Solved, rating: None };
        for ext in ["svg", "png"] {
            render(&scene, None, &dir.path().join(format!("a.{ext}"))).unwrap();
            render(&scene, Some(&empty), &dir.path().join(format!("b.{ext}"))).unwrap();
            render_steps(&scene, &empty, &dir.path().join("s"), ext).unwrap();
            assert!(dir.path().join(format!("s/step-000.{ext}")).is_file());
        }
        let none = State::new(&SceneDesc { regions: Vec::new(), ..one_region }).unwrap();
        render(&none, None, &dir.path().join("c.png")).unwrap();
    }
}

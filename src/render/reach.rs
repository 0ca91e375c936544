//! The reach: where the end effector can act, drawn on the table and named in the legend.
//!
//! The one place that knows what `scene.reach()` is (the annulus about the base, or an arm's
//! map): `reach_outline` (which the replay page draws too), `draw_reach` and `reach_words`.

use super::colours::REACH;
use super::strokes::dashed;
use super::text::Area;
use super::view::View;
use plotters::prelude::*;
use pushgrasp_core::math::{Point, Real, Vector};
use pushgrasp_core::Annulus;
use pushgrasp_core::State;

/// The edge of the reachable set as polylines in table metres, cut where they leave
/// `inside` (the picture): the annulus's two circles, or for an arm the edges between the
/// map's reachable cells and the others.
pub(crate) fn reach_outline(scene: &State, inside: impl Fn(&Point) -> bool, pixels_per_metre: Real) -> Vec<Vec<Point>> {
    if let Some(arm) = scene.reach().arm() {
        cell_outline(arm.grasp.cells_reached().map(|(lo, h, _)| (lo, h)), |p| arm.grasp.reach(p), inside)
    } else if let Some(reach) = scene.reach().annulus() {
        annulus_outline(reach, inside, pixels_per_metre)
    } else {
        // A model of the reach this picture does not know: no outline.
        Vec::new()
    }
}

fn annulus_outline(reach: &Annulus, inside: impl Fn(&Point) -> bool, pixels_per_metre: Real) -> Vec<Vec<Point>> {
    let mut runs = Vec::new();
    for r in [reach.r_min, reach.r_max] {
        if r <= 0.0 {
            continue;
        }
        let steps = ((r * pixels_per_metre * 0.5) as usize).clamp(64, 4096);
        let mut run: Vec<Point> = Vec::new();
        for k in 0..=steps {
            let a = std::f64::consts::TAU * k as Real / steps as Real;
            let p = reach.base + Vector::new(a.cos(), a.sin()) * r;
            if inside(&p) {
                run.push(p);
            } else if !run.is_empty() {
                runs.push(std::mem::take(&mut run));
            }
        }
        if !run.is_empty() {
            runs.push(run);
        }
    }
    runs
}

/// The sides of grid cells `(lower corner, side)` whose neighbour across is not `member`.
fn cell_outline(
    cells: impl Iterator<Item = (Point, Real)>,
    member: impl Fn(&Point) -> bool,
    inside: impl Fn(&Point) -> bool,
) -> Vec<Vec<Point>> {
    let mut out = Vec::new();
    for (lo, h) in cells {
        let c = lo + Vector::new(h / 2.0, h / 2.0);
        let corners = [lo, lo + Vector::new(h, 0.0), lo + Vector::new(h, h), lo + Vector::new(0.0, h)];
        let across = [Vector::new(0.0, -h), Vector::new(h, 0.0), Vector::new(0.0, h), Vector::new(-h, 0.0)];
        for (k, n) in across.iter().enumerate() {
            let (a, b) = (corners[k], corners[(k + 1) % 4]);
            if !member(&(c + n)) && inside(&a) && inside(&b) {
                out.push(vec![a, b]);
            }
        }
    }
    out
}

/// Draws the edge of the reachable set, dashed and clipped to the view; for an arm also,
/// fainter, the edge of the resolved set where pushes may go.
pub(super) fn draw_reach<DB: DrawingBackend>(
    root: &Area<DB>,
    view: &View,
    scene: &State,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let style = REACH.mix(0.9).stroke_width(1);
    if let Some(arm) = scene.reach().arm() {
        // Cell sides are short: solid lines read better than dashes.
        for run in reach_outline(scene, |p| view.inside(p), view.scale) {
            root.draw(&PathElement::new(run.iter().map(|p| view.px(p)).collect::<Vec<_>>(), style))?;
        }
        let resolved = arm.push.cells_reached().filter(|c| c.2).map(|(lo, h, _)| (lo, h));
        for run in cell_outline(resolved, |p| arm.push.resolved(p), |p| view.inside(p)) {
            let px: Vec<(i32, i32)> = run.iter().map(|p| view.px(p)).collect();
            root.draw(&PathElement::new(px, REACH.mix(0.4).stroke_width(1)))?;
        }
    } else {
        for run in reach_outline(scene, |p| view.inside(p), view.scale) {
            let px: Vec<(i32, i32)> = run.iter().map(|p| view.px(p)).collect();
            dashed(root, &px, style, 8, 5)?;
        }
    }
    Ok(())
}

/// The legend's words for the reach's edge.
pub(super) fn reach_words(scene: &State) -> String {
    if let Some(reach) = scene.reach().annulus() {
        format!(
            "reach: the end effector acts from {:.2} to {:.2} m from the base (dashed arcs)",
            reach.r_min, reach.r_max
        )
    } else if scene.reach().arm().is_some() {
        "reach: where the arm's tool reaches pointing down (outline); fainter: where it can push".into()
    } else {
        "reach: a model this picture does not draw".into()
    }
}

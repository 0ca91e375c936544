//! The reach: where the end effector can act, drawn on the table and named in the legend.
//!
//! The one place that knows what `scene.reach` is (today the annulus about the base), so
//! that another reach model changes `reach_outline` (which the replay page draws too) and
//! `reach_words`, and nothing else.

use super::colours::REACH;
use super::strokes::dashed;
use super::text::Area;
use super::view::View;
use plotters::prelude::*;
use pushgrasp_core::math::{Point, Real, Vector};
use pushgrasp_core::scene::Scene;

/// The edge of the reachable set as polylines in table metres, cut where they leave
/// `inside` (the picture): today the annulus's two circles.
pub(crate) fn reach_outline(scene: &Scene, inside: impl Fn(&Point) -> bool, pixels_per_metre: Real) -> Vec<Vec<Point>> {
    let reach = scene.reach;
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

/// Draws the edge of the reachable set, dashed and clipped to the view.
pub(super) fn draw_reach<DB: DrawingBackend>(
    root: &Area<DB>,
    view: &View,
    scene: &Scene,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let style = REACH.mix(0.9).stroke_width(1);
    for run in reach_outline(scene, |p| view.inside(p), view.scale) {
        let px: Vec<(i32, i32)> = run.iter().map(|p| view.px(p)).collect();
        dashed(root, &px, style, 8, 5)?;
    }
    Ok(())
}

/// The legend's words for the reach's dashed edge.
pub(super) fn reach_words(scene: &Scene) -> String {
    let reach = scene.reach;
    format!("reach: the end effector acts from {:.2} to {:.2} m from the base (dashed arcs)", reach.r_min, reach.r_max)
}

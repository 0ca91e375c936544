//! The fallback's finer last resort (issue 22): the overhang searched again, along the
//! region's border and over a finer grid, every orientation of a full turn, and with a
//! clearance lowered down to touching.
//!
//! Diagnosed on the fuzzer's stuck cases (docs/results/fuzz.md): in a tiny region already
//! holding most of its capacity, the free poses for one more object are a strip along the
//! border (its reference point just inside, the rest sticking out), a few millimetres
//! wide, which the overhang's grid (a quarter of the object's width apart) steps over, or
//! poses of a triangle or pentagon turned by more than the half turn the overhang tries,
//! or poses that clear the neighbours by less than the 2 mm clearance.

use super::cells::{SETTLE, SLACK};
use super::fine::fine_grid;
use super::make_room::RoomMove;
use super::overhang::BestOverhang;
use crate::cost::Cost;
use crate::math::{Point, Pose, Real, Vector};
use crate::obstacles::Obstacles;
use crate::plan::Action;
use crate::polygon::ConvexPolygon;
use crate::reach::Reachability;
use crate::scene::State;

/// Orientations per position: every 15 degrees of a full turn (a triangle or a pentagon
/// does not repeat after the half turn the overhang's boxes do).
pub(crate) const FULL_TURNS: usize = 24;
/// Positions across a region's larger extent in the interior grid: about 1.5 mm in a
/// 10 cm region, the size of the tiny regions that got stuck.
const ACROSS: Real = 64.0;
/// The spacing of positions along the border (m), the arm's placement precision; coarser
/// where the border is longer than [`MOST_ALONG`] of them.
const ALONG: Real = 1e-3;
/// Border positions at most.
const MOST_ALONG: Real = 4096.0;

/// The clearances tried, in order: the options' (`gap`), a quarter of it, then touching
/// (a micrometre, so that rounding never counts an overlap); the contract lets objects
/// touch, and a region so tight that nothing else fits gets them only here.
pub(crate) fn clearances(gap: Real) -> [Real; 3] {
    [gap, gap / 4.0, SLACK]
}

/// Candidate reference points for an object set down overhanging region `j`, nearest
/// `near` first (ties in the order below): the region's border moved 2 [`SETTLE`] inwards
/// every [`ALONG`], then a grid over its box [`ACROSS`] positions wide; each at least
/// [`SETTLE`] inside the region and reachable.
pub(crate) fn positions(scene: &State, j: usize, near: &Point) -> Vec<Point> {
    let region = &scene.regions()[j].polygon;
    let v = region.vertices();
    let perimeter: Real = (0..v.len()).map(|k| (v[(k + 1) % v.len()] - v[k]).norm()).sum();
    let along = ALONG.max(perimeter / MOST_ALONG);
    let mut out: Vec<Point> = Vec::new();
    for k in 0..v.len() {
        let e = v[(k + 1) % v.len()] - v[k];
        // Counter-clockwise polygons: the inward normal is the edge turned left.
        let inward = Vector::new(-e.y, e.x) / e.norm();
        let steps = (e.norm() / along).ceil().max(1.0) as usize;
        out.extend((0..steps).map(|s| v[k] + e * (s as Real / steps as Real) + inward * (2.0 * SETTLE)));
    }
    let (lo, hi) = region.aabb();
    let grid = fine_grid(scene, region, ((hi.x - lo.x).max(hi.y - lo.y) / ACROSS).max(1e-4));
    let (origin, step, nx, ny) = grid;
    for a in 0..=nx {
        for b in 0..=ny {
            out.push(Point::new(origin.x + a as Real * step, origin.y + b as Real * step));
        }
    }
    out.retain(|p| region.contains(p, -SETTLE) && scene.reach().reach(p));
    let key = |p: &Point| (p - near).norm();
    out.sort_by(|a, b| key(a).total_cmp(&key(b)));
    out
}

/// Up to `most` poses of `shape` at `positions` (in order; the first free orientation of
/// [`FULL_TURNS`] from `theta0` ends a position) whose footprint comes within `gap` of no
/// object but those in `ignore`, nor of `also`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn free_poses(
    obstacles: &Obstacles,
    shape: &ConvexPolygon,
    theta0: Real,
    positions: &[Point],
    gap: Real,
    ignore: &[usize],
    also: Option<&ConvexPolygon>,
    most: usize,
) -> Vec<Pose> {
    scan_turns(positions, theta0, most, |_, pose| {
        let hits = obstacles.touching(shape, pose, gap, ignore.len() + 1);
        !hits.iter().any(|h| !ignore.contains(h))
            && !also.is_some_and(|o| shape.transformed(&pose.isometry()).closer_than(o, gap))
    })
}

/// Up to `most` poses at `positions` (in order) that `free` takes, each position's first of
/// [`FULL_TURNS`] orientations from `theta0`; `free` is told the pose's index in the scan
/// (position by position, then orientation), so that a caller can keep what it learns.
pub(crate) fn scan_turns(
    positions: &[Point],
    theta0: Real,
    most: usize,
    mut free: impl FnMut(usize, &Pose) -> bool,
) -> Vec<Pose> {
    let mut out = Vec::new();
    for (n, p) in positions.iter().enumerate() {
        for k in 0..FULL_TURNS {
            let pose = Pose::new(p.x, p.y, theta0 + k as Real * std::f64::consts::TAU / FULL_TURNS as Real);
            if free(n * FULL_TURNS + k, &pose) {
                out.push(pose);
                break;
            }
        }
        if out.len() >= most {
            break;
        }
    }
    out
}

/// The finer last resort: a misplaced object set down overhanging its assigned region as
/// [`super::overhang`] does (reference point at least [`SETTLE`] inside, J dropping), at a
/// pose of [`positions`] x [`FULL_TURNS`], at the first of [`clearances`] that finds one;
/// the best J_rate among each object's first `most` free poses.
pub(crate) fn overhang_fine(
    scene: &State,
    cost: &Cost,
    spent: &dyn Fn(&Action) -> Real,
    gap: Real,
    most: usize,
) -> Option<RoomMove> {
    let n = scene.objects().len();
    if scene.regions().is_empty() || n == 0 || cost.total <= 0.0 {
        return None;
    }
    let obstacles = Obstacles::new(scene);
    let misplaced: Vec<usize> = (0..n).filter(|&i| cost.share(i) > 0.0).collect();
    let places: Vec<Vec<Point>> =
        misplaced.iter().map(|&i| positions(scene, cost.region[i], &scene.pose(i).point())).collect();
    for g in clearances(gap) {
        let mut best = BestOverhang::new(scene, cost, spent);
        for (&i, at) in misplaced.iter().zip(&places) {
            let shape = &scene.shapes()[scene.objects()[i].shape];
            let from = scene.pose(i);
            for to in free_poses(&obstacles, shape, from.theta, at, g, &[i], None, most) {
                best.offer(i, from, to);
            }
        }
        if let Some(m) = best.into_move() {
            return Some(m);
        }
    }
    None
}

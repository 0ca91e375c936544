//! The repack's grid (`repack.rs`): the poses a repack sets objects down at in a region,
//! and whether an object lies on one.
//!
//! An object on it counts as settled, as one on a cell does: V (`make_room.rs`) leaves it
//! out and no tidy move takes it. Seed 6250 (issue 22): a repack's move aside took an
//! object from the grasp planner's pose onto this grid, off the cells, which raised V; the
//! next decision's parking of it, played out, put it back where it was with V lower, so
//! the repack's play-out went round that loop and never got past its first move. A
//! parking may still take such an object where its play-out lowers J (seed 3081's repack
//! needs one). Like a parked object's buffer pose, the grid depends on the region alone,
//! so the answer needs no memory of the plan.

use super::cells::SETTLE;
use super::fine::fine_grid;
use crate::math::{Point, Pose, Real};
use crate::polygon::ConvexPolygon;
use crate::reach::Reachability;
use crate::scene::State;

/// Orientations tried per position: every 15 degrees of a full turn.
pub(crate) const TURNS: usize = 24;
/// Positions across a region's larger extent: 2 mm in a 10 cm region (the greedy packing
/// of every stuck case was found at 2 mm and 24 turns).
const ACROSS: Real = 48.0;

/// The grid's step in `region`: [`ACROSS`] positions across its larger extent, at least 1 mm.
pub(crate) fn grid_step(region: &ConvexPolygon) -> Real {
    let (lo, hi) = region.aabb();
    ((hi.x - lo.x).max(hi.y - lo.y) / ACROSS).max(1e-3)
}

/// Orientation `t` of [`TURNS`] at `p`.
pub(crate) fn turned(p: &Point, t: usize) -> Pose {
    Pose::new(p.x, p.y, t as Real * std::f64::consts::TAU / TURNS as Real)
}

/// The grid's positions in region `j`: [`grid_step`] apart, each at least [`SETTLE`]
/// inside and reachable.
pub(crate) fn grid_positions(scene: &State, j: usize) -> Vec<Point> {
    let region = &scene.regions()[j].polygon;
    let (origin, step, nx, ny) = fine_grid(scene, region, grid_step(region));
    (0..=nx)
        .flat_map(|a| (0..=ny).map(move |b| Point::new(origin.x + a as Real * step, origin.y + b as Real * step)))
        .filter(|p| region.contains(p, -SETTLE) && scene.reach().reach(p))
        .collect()
}

/// Whether object `k` lies, bit for bit, on a pose of the grid of the region holding its
/// reference point ([`grid_positions`], [`TURNS`] orientations): where a repack move set it.
pub(crate) fn on_repack_grid(scene: &State, k: usize) -> bool {
    let pose = scene.pose(k);
    let Some(j) = scene.region_of(&pose.point()) else { return false };
    let region = &scene.regions()[j].polygon;
    let (origin, step, nx, ny) = fine_grid(scene, region, grid_step(region));
    let (a, b) = (((pose.x - origin.x) / step).round(), ((pose.y - origin.y) / step).round());
    let t = (pose.theta / (std::f64::consts::TAU / TURNS as Real)).round();
    if !(0.0..=nx as Real).contains(&a) || !(0.0..=ny as Real).contains(&b) || !(0.0..TURNS as Real).contains(&t) {
        return false;
    }
    let p = Point::new(origin.x + a as i64 as Real * step, origin.y + b as i64 as Real * step);
    turned(&p, t as usize).bits() == pose.bits() && region.contains(&p, -SETTLE) && scene.reach().reach(&p)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pose of the grid is recognised, and a pose a micrometre or a degree off one is
    /// not (nor one outside every region).
    #[test]
    fn poses_on_the_grid_are_recognised() {
        let region = vec![[-0.05, 0.95], [0.05, 0.95], [0.05, 1.05], [-0.05, 1.05]];
        let mut s = crate::scene::boxes_scene(0.02, &[[0.0, 1.0, 0.0]], region, [0.1, 2.0]);
        let positions = grid_positions(&s, 0);
        assert!(positions.len() > 1000, "{} positions", positions.len());
        for (n, p) in positions.iter().enumerate().step_by(97) {
            let at = turned(p, n % TURNS);
            s.set_pose(0, at);
            assert!(on_repack_grid(&s, 0), "{at:?}");
            s.set_pose(0, Pose::new(at.x + 1e-6, at.y, at.theta));
            assert!(!on_repack_grid(&s, 0));
            s.set_pose(0, Pose::new(at.x, at.y, at.theta + 1.0f64.to_radians()));
            assert!(!on_repack_grid(&s, 0));
        }
        s.set_pose(0, turned(&Point::new(0.2, 1.0), 0));
        assert!(!on_repack_grid(&s, 0), "outside the region");
    }
}

//! The fallback's two-move (issue 22): an object in place shifted within its region so
//! that a misplaced one can then be set down overhanging its own.
//!
//! Diagnosed on the fuzzer's stuck cases (docs/results/fuzz.md): a tiny region holds
//! small objects scattered so that the one large object still to come fits nowhere, at
//! any pose, beside them as they lie; moved once, one of them leaves room.

use super::fine_overhang::{clearances, free_poses, positions, scan_turns, FULL_TURNS};
use super::make_room::RoomMove;
use crate::cost::Cost;
use crate::math::{Pose, Real};
use crate::obstacles::Obstacles;
use crate::polygon::ConvexPolygon;
use crate::scene::State;

/// Candidate first moves of a two-move, at most `most`: object m, in place (share 0) and
/// within its bounding diameter of a misplaced object i's assigned region, set down at a
/// pose of its own assigned region ([`positions`], reference point inside, J not rising,
/// re-solved) clear of every other object and of i at a pose that then is clear of every
/// object but m's old footprint (i's own overhang pose, among the first two found, the
/// orientations of [`super::fine_overhang::FULL_TURNS`]); at the first of [`clearances`]
/// with any. The caller plays each out: the two-move is taken only when the planner's own
/// next decision from the state it leaves lowers J (`planner::fallback`).
pub(crate) fn shift_candidates(scene: &State, cost: &Cost, gap: Real, most: usize) -> Vec<RoomMove> {
    let n = scene.objects().len();
    if scene.regions().is_empty() || n < 2 || cost.total <= 0.0 {
        return Vec::new();
    }
    let obstacles = Obstacles::new(scene);
    let misplaced: Vec<usize> = (0..n).filter(|&i| cost.share(i) > 0.0).collect();
    let mut out: Vec<RoomMove> = Vec::new();
    for g in clearances(gap) {
        for &i in &misplaced {
            let (j, shape) = (cost.region[i], &scene.shapes()[scene.objects()[i].shape]);
            let region = &scene.regions()[j].polygon;
            let at = positions(scene, j, &scene.pose(i).point());
            let reach = 2.0 * shape.bounding_radius();
            let movable =
                (0..n).filter(|&m| m != i && cost.share(m) <= 0.0 && region.distance_to(&scene.placed(m)) < reach + g);
            let mut blockers = Blockers::new(&obstacles, shape, g, i, at.len());
            for m in movable {
                let m_shape = &scene.shapes()[scene.objects()[m].shape];
                let m_at: Vec<_> = positions(scene, cost.region[m], &scene.pose(m).point());
                // i's poses clear of every object but i and m (`free_poses` ignoring both).
                let free_i = scan_turns(&at, scene.pose(i).theta, 2, |k, pose| blockers.only(k, pose, m));
                for to_i in free_i {
                    let placed_i = shape.transformed(&to_i.isometry());
                    let theta = scene.pose(m).theta;
                    let Some(to) = free_poses(&obstacles, m_shape, theta, &m_at, g, &[m], Some(&placed_i), 1).pop()
                    else {
                        continue;
                    };
                    let mut s = scene.clone();
                    s.set_pose(m, to);
                    let cost_after = crate::cost::cost(&s);
                    if cost_after <= cost.total && !out.iter().any(|o| o.object == m && same(&o.to, &to)) {
                        out.push(RoomMove { object: m, to, region: Some(cost.region[m]), cost_after });
                        if out.len() >= most {
                            return out;
                        }
                        break;
                    }
                }
            }
        }
        if !out.is_empty() {
            return out;
        }
    }
    out
}

/// What blocks each pose of a misplaced object i's scan (by its index in [`scan_turns`]),
/// found when first asked and kept for every object m the two-move tries beside i: a pose
/// is free of all but i and m when the objects `touching` finds there, i left out, are
/// none or m alone (three hits at most, as `free_poses` ignoring i and m asks for, so the
/// same ones).
struct Blockers<'a> {
    obstacles: &'a Obstacles,
    shape: &'a ConvexPolygon,
    gap: Real,
    i: usize,
    /// Per pose: `None` not yet looked at, else the blockers but i (up to two).
    seen: Vec<Option<Vec<usize>>>,
}

impl<'a> Blockers<'a> {
    fn new(obstacles: &'a Obstacles, shape: &'a ConvexPolygon, gap: Real, i: usize, positions: usize) -> Self {
        Blockers { obstacles, shape, gap, i, seen: vec![None; positions * FULL_TURNS] }
    }

    /// Whether pose `k` of the scan (`pose`) is blocked by nothing but i and m.
    fn only(&mut self, k: usize, pose: &Pose, m: usize) -> bool {
        let (obstacles, shape, gap, i) = (self.obstacles, self.shape, self.gap, self.i);
        let others = self.seen[k]
            .get_or_insert_with(|| obstacles.touching(shape, pose, gap, 3).into_iter().filter(|&h| h != i).collect());
        others.iter().all(|&h| h == m)
    }
}

fn same(a: &Pose, b: &Pose) -> bool {
    a.x == b.x && a.y == b.y && a.theta == b.theta
}

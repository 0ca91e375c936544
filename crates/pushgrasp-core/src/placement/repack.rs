//! The fallback's repack (issue 22): a tight region's objects moved, one a decision, onto a
//! packing that leaves room for the misplaced object assigned to it.
//!
//! Diagnosed on the fuzzer's last stuck cases (docs/results/fuzz.md): a large object must
//! go into a small region that already holds 8 or 9 objects, every pose overlaps them as
//! they lie, and no single shift makes room; a packing of all of them, the large ones
//! overhanging the border at the corners, exists (found greedily). The packing is a
//! function of what the moves leave unchanged (the region, the objects assigned to it, the
//! other objects' poses), so each decision along the way finds the same one and its next
//! move. Where every packed pose is blocked and the region has no room aside (seed 3081:
//! the misplaced object itself lies across a packed pose that overhangs the border), a
//! blocker is set down out of the region beside it, J free to rise: a buffer outside.
//! `planner::fallback` takes the first move only when its own next decisions (repack moves
//! of the same packing, its key) then bring J below every J on the way.

use super::cells::SLACK;
use super::make_room::RoomMove;
use super::repack_grid::{grid_positions, grid_step, turned, TURNS};
use crate::cost::Cost;
use crate::math::{Point, Pose, Real};
use crate::obstacles::Obstacles;
use crate::polygon::ConvexPolygon;
use crate::reach::Reachability;
use crate::scene::State;

/// A packing of region `j`'s assigned objects `objects` (largest first, ties by index),
/// clear of every other object as it lies by `gap` and of each other: each object in turn
/// at the free pose of the grid ([`grid_positions`], [`TURNS`] orientations) with the least of its area inside the region (the
/// first such), so that the large ones overhang the border and leave the inside to the
/// rest. `None` if some object has no free pose.
fn packing(scene: &State, obstacles: &Obstacles, j: usize, objects: &[usize], gap: Real) -> Option<Vec<Pose>> {
    let region = &scene.regions()[j].polygon;
    let positions = grid_positions(scene, j);
    let mut placed: Vec<ConvexPolygon> = Vec::new();
    let mut poses = Vec::new();
    for &k in objects {
        let shape = &scene.shapes()[scene.objects()[k].shape];
        let mut best: Option<(Real, Pose, ConvexPolygon)> = None;
        for p in &positions {
            for t in 0..TURNS {
                let pose = turned(p, t);
                let hits = obstacles.touching(shape, &pose, gap, objects.len() + 1);
                if hits.iter().any(|h| !objects.contains(h)) {
                    continue;
                }
                let f = shape.transformed(&pose.isometry());
                if placed.iter().any(|o| f.closer_than(o, gap)) {
                    continue;
                }
                let inside = f.area_inside(region);
                if best.as_ref().is_none_or(|b| inside < b.0) {
                    best = Some((inside, pose, f));
                }
            }
        }
        let (_, pose, f) = best?;
        placed.push(f);
        poses.push(pose);
    }
    Some(poses)
}

/// The repack's next move, with the repack's key: for the first misplaced object i (by
/// index) whose assigned region j has a [`packing`] of every object assigned to j (at the
/// first of the options' clearance `gap`, a quarter of it, touching): the first of them (in
/// the packing's order) not at its packed pose whose packed pose is free now (clear of
/// every other object by that clearance); else, for the first packed pose not yet taken
/// that only objects of j not at theirs block (not i), the first of them set down aside: a
/// pose of the grid clear of every other object and of every packed pose not yet taken.
/// Kept if it is i and J drops by more than the progress threshold, or another and J stays
/// exactly as it is. Else, where no such move exists, one of the first blocked packed
/// pose's blockers (the misplaced ones first) set down *out*: outside every region, beside
/// j ([`out`]), J free to change: a buffer outside the region, which the planner takes only
/// when its play-out brings J down. `None` otherwise.
///
/// The key is a hash of what the packing depends on (j, the objects assigned to it, every
/// other object's pose, bits): the same along a repack, whatever J does on the way.
pub(crate) fn repack_move(scene: &State, cost: &Cost, gap: Real) -> Option<(RoomMove, u64)> {
    let n = scene.objects().len();
    if scene.regions().is_empty() || n < 2 || cost.total <= 0.0 {
        return None;
    }
    let obstacles = Obstacles::new(scene);
    let area = |k: usize| scene.shapes()[scene.objects()[k].shape].area();
    let shape = |k: usize| &scene.shapes()[scene.objects()[k].shape];
    for i in (0..n).filter(|&i| cost.share(i) > 0.0) {
        let j = cost.region[i];
        let mut objects: Vec<usize> = (0..n).filter(|&k| cost.region[k] == j).collect();
        objects.sort_by(|&a, &b| area(b).total_cmp(&area(a)).then(a.cmp(&b)));
        let Some((g, poses)) = [gap, gap / 4.0, SLACK]
            .into_iter()
            .find_map(|g| packing(scene, &obstacles, j, &objects, g).map(|p| (g, p)))
        else {
            continue;
        };
        let open: Vec<(usize, Pose)> =
            objects.iter().zip(&poses).filter(|&(&k, &to)| scene.pose(k) != to).map(|(&k, &to)| (k, to)).collect();
        let blockers = |k: usize, to: &Pose| -> Vec<usize> {
            obstacles.touching(shape(k), to, g, n).into_iter().filter(|&h| h != k).collect()
        };
        // The packed poses not yet taken, but object `except`'s, as polygons.
        let open_but = |except: usize| -> Vec<ConvexPolygon> {
            open.iter().filter(|o| o.0 != except).map(|(o, p)| shape(*o).transformed(&p.isometry())).collect()
        };
        // J with object `k` at `to`.
        let cost_with = |k: usize, to: Pose| {
            let mut s = scene.clone();
            s.set_pose(k, to);
            crate::cost::cost(&s)
        };
        let chosen = open.iter().find(|(k, to)| blockers(*k, to).is_empty()).copied().or_else(|| {
            // Aside: a blocker of an open packed pose that only open objects block (not i)
            // moved clear of that pose and of as few other open ones as can be.
            open.iter().find_map(|(k, to)| {
                let b = blockers(*k, to);
                if !b.iter().all(|h| *h != i && open.iter().any(|o| o.0 == *h)) {
                    return None;
                }
                let here = shape(*k).transformed(&to.isometry());
                let others = open_but(*k);
                b.iter().find_map(|&h| aside(scene, &obstacles, j, h, g, &here, &others).map(|p| (h, p)))
            })
        });
        let key = || {
            use std::hash::{Hash, Hasher};
            let mut h = std::hash::DefaultHasher::new();
            (j, &objects).hash(&mut h);
            for k in (0..n).filter(|k| !objects.contains(k)) {
                let p = scene.pose(k);
                (p.x.to_bits(), p.y.to_bits(), p.theta.to_bits()).hash(&mut h);
            }
            h.finish()
        };
        if let Some((k, to)) = chosen {
            let cost_after = cost_with(k, to);
            let keeps = if k == i {
                cost_after < cost.total - crate::cost::progress_eps(cost.total)
            } else {
                cost_after.to_bits() == cost.total.to_bits()
            };
            return keeps.then(|| (RoomMove { object: k, to, region: Some(j), cost_after }, key()));
        }
        // Out: the first blocked packed pose's blockers, the misplaced first, set down
        // beside the region clear of every packed pose not yet taken.
        let (k0, to0) = open.first()?;
        let mut b = blockers(*k0, to0);
        b.sort_by_key(|&h| cost.share(h) <= 0.0);
        let (k, to) = b.iter().find_map(|&h| out(scene, &obstacles, j, h, g, &open_but(h)).map(|p| (h, p)))?;
        return Some((RoomMove { object: k, to, region: None, cost_after: cost_with(k, to) }, key()));
    }
    None
}

/// A pose for object `k` outside every region, beside region `j`: of a grid of [`grid_step`]
/// over j's box widened by k's bounding diameter and `gap`, the positions outside every
/// region and reachable, [`TURNS`] orientations each, clear of every other object and of
/// `targets` by `gap`, the nearest j (the least J rise; the first of equals).
fn out(scene: &State, obstacles: &Obstacles, j: usize, k: usize, gap: Real, targets: &[ConvexPolygon]) -> Option<Pose> {
    let region = &scene.regions()[j].polygon;
    let shape = &scene.shapes()[scene.objects()[k].shape];
    let (lo, hi) = region.aabb();
    let step = grid_step(region);
    let margin = 2.0 * shape.bounding_radius() + gap;
    let (nx, ny) = (((hi.x - lo.x + 2.0 * margin) / step) as i64, ((hi.y - lo.y + 2.0 * margin) / step) as i64);
    let mut best: Option<(Real, Pose)> = None;
    for a in 0..=nx {
        for b in 0..=ny {
            let p = Point::new(lo.x - margin + a as Real * step, lo.y - margin + b as Real * step);
            let d = region.distance(&p);
            if best.as_ref().is_some_and(|x| d >= x.0) || scene.region_of(&p).is_some() || !scene.reach().reach(&p) {
                continue;
            }
            for t in 0..TURNS {
                let pose = turned(&p, t);
                if obstacles.touching(shape, &pose, gap, 2).iter().any(|&h| h != k) {
                    continue;
                }
                let f = shape.transformed(&pose.isometry());
                if targets.iter().any(|o| f.closer_than(o, gap)) {
                    continue;
                }
                best = Some((d, pose));
                break;
            }
        }
    }
    best.map(|b| b.1)
}

/// A pose for object `k` in region `j` out of the packing's way: of the grid's
/// (positions, then orientations) clear of every other object and of `blocked` by `gap`,
/// the first that comes within `gap` of the fewest of `targets`.
fn aside(
    scene: &State,
    obstacles: &Obstacles,
    j: usize,
    k: usize,
    gap: Real,
    blocked: &ConvexPolygon,
    targets: &[ConvexPolygon],
) -> Option<Pose> {
    let shape = &scene.shapes()[scene.objects()[k].shape];
    let mut best: Option<(usize, Pose)> = None;
    for p in grid_positions(scene, j) {
        for t in 0..TURNS {
            let pose = turned(&p, t);
            if obstacles.touching(shape, &pose, gap, 2).iter().any(|&h| h != k) {
                continue;
            }
            let f = shape.transformed(&pose.isometry());
            if f.closer_than(blocked, gap) {
                continue;
            }
            let hit = targets.iter().filter(|o| f.closer_than(o, gap)).count();
            if best.as_ref().is_none_or(|b| hit < b.0) {
                best = Some((hit, pose));
            }
        }
    }
    best.map(|b| b.1)
}

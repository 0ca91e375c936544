//! A packing search (issue 22's stuck fuzz cases, docs/results/fuzz.md): poses for the
//! objects a region must hold, each reference point at least `settle` inside it and reachable, the
//! footprints clear of each other and of fixed obstacles by `gap`, so that a sorted state
//! is witnessed. Depth first, largest objects first, each object's free poses on a grid of
//! positions x orientations ranked by how little of the footprint lies inside the region
//! (overhanging leaves the inside to the rest), the first `branch` distinct ones tried.
//! A found arrangement is a witness that the sorted state exists; finding none proves
//! nothing (the search is not exhaustive).

use pushgrasp_core::{ConvexPolygon, Point, Pose, Reachability, Real, State};

/// A packing problem: region `region` of `scene` must hold `objects` (indices), clear of
/// the objects `fixed` as they lie.
pub struct Packing<'a> {
    /// The scene (its poses: where the fixed objects lie).
    pub scene: &'a State,
    /// The region's index.
    pub region: usize,
    /// The objects to place.
    pub objects: Vec<usize>,
    /// The objects that stay where they are.
    pub fixed: Vec<usize>,
    /// Grid step of reference points (m).
    pub step: Real,
    /// Orientations per position (a full turn).
    pub turns: usize,
    /// Least depth of a reference point inside the region (m).
    pub settle: Real,
    /// Least clearance between footprints (m).
    pub gap: Real,
    /// Free poses tried per object at each of the first `wide` levels (then 1).
    pub branch: usize,
    /// Levels (objects, largest first) that branch.
    pub wide: usize,
}

impl Packing<'_> {
    /// A witnessed arrangement (poses in `objects`' order), if the search finds one, and the
    /// number of nodes searched.
    pub fn solve(&self, node_limit: usize) -> (Option<Vec<Pose>>, usize) {
        let s = self.scene;
        let region = &s.regions()[self.region].polygon;
        let (lo, hi) = region.aabb();
        let mut positions = Vec::new();
        let (nx, ny) = (((hi.x - lo.x) / self.step) as usize, ((hi.y - lo.y) / self.step) as usize);
        for a in 0..=nx {
            for b in 0..=ny {
                let p = Point::new(lo.x + a as Real * self.step, lo.y + b as Real * self.step);
                if region.contains(&p, -self.settle) && s.reach().reach(&p) {
                    positions.push(p);
                }
            }
        }
        let mut order = self.objects.clone();
        let shape = |i: usize| &s.shapes()[s.objects()[i].shape];
        order.sort_by(|&a, &b| shape(b).area().total_cmp(&shape(a).area()));
        let fixed: Vec<ConvexPolygon> = self.fixed.iter().map(|&i| s.placed(i)).collect();
        let mut placed: Vec<ConvexPolygon> = Vec::new();
        let mut poses: Vec<Pose> = Vec::new();
        let mut nodes = 0;
        let found = self.dfs(&order, &positions, &fixed, &mut placed, &mut poses, &mut nodes, node_limit);
        let result =
            found.then(|| self.objects.iter().map(|i| poses[order.iter().position(|o| o == i).unwrap()]).collect());
        (result, nodes)
    }

    #[allow(clippy::too_many_arguments)]
    fn dfs(
        &self,
        order: &[usize],
        positions: &[Point],
        fixed: &[ConvexPolygon],
        placed: &mut Vec<ConvexPolygon>,
        poses: &mut Vec<Pose>,
        nodes: &mut usize,
        limit: usize,
    ) -> bool {
        let level = poses.len();
        if level == order.len() {
            return true;
        }
        *nodes += 1;
        if *nodes > limit {
            return false;
        }
        let s = self.scene;
        let region = &s.regions()[self.region].polygon;
        let shape = &s.shapes()[s.objects()[order[level]].shape];
        let r = shape.bounding_radius();
        let mut free: Vec<(Real, Pose, ConvexPolygon)> = Vec::new();
        for p in positions {
            let near: Vec<&ConvexPolygon> = fixed
                .iter()
                .chain(placed.iter())
                .filter(|o| {
                    let (c, rr) = o.bounding_disc();
                    (c - p).norm() < r + rr + self.gap
                })
                .collect();
            for k in 0..self.turns {
                let pose = Pose::new(p.x, p.y, k as Real * std::f64::consts::TAU / self.turns as Real);
                let f = shape.transformed(&pose.isometry());
                if near.iter().any(|o| f.closer_than(o, self.gap)) {
                    continue;
                }
                free.push((f.area_inside(region), pose, f));
            }
        }
        free.sort_by(|a, b| a.0.total_cmp(&b.0));
        let branch = if level < self.wide { self.branch } else { 1 };
        let mut tried: Vec<Point> = Vec::new();
        for (_, pose, f) in free {
            if tried.len() >= branch {
                break;
            }
            if tried.iter().any(|t| (t - pose.point()).norm() < 3.0 * self.step.max(1e-3)) {
                continue;
            }
            tried.push(pose.point());
            placed.push(f);
            poses.push(pose);
            if self.dfs(order, positions, fixed, placed, poses, nodes, limit) {
                return true;
            }
            placed.pop();
            poses.pop();
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fuzz::case;
    use pushgrasp_core::{is_sorted, Cost};

    /// The fuzz case that ended stuck with a large object outside a tiny region until
    /// issue 22's session 4 (seed 6250; docs/results/fuzz.md has the others, solved by the
    /// repack): a packing of every object assigned to that region exists at the planner's
    /// 2 mm clearance (each witness checked here: sorted, every pair at least 2 mm apart).
    /// Its scene has one region, so the packing depends on the region and the objects
    /// alone: the case's first state serves as well as the one where the planner stopped.
    /// Catches a search that accepts overlapping or outside poses (the checks).
    #[test]
    fn the_stuck_cases_have_a_witnessed_sorted_arrangement() {
        for seed in [6250] {
            let c = case(seed, 10);
            assert_eq!(c.scene.regions().len(), 1, "seed {seed}");
            let mut s = c.scene.clone();
            let cost = Cost::of(&s).unwrap();
            let n = s.objects().len();
            let j = cost.region[(0..n).find(|&i| cost.share(i) > 0.0).unwrap()];
            let objects: Vec<usize> = (0..n).filter(|&k| cost.region[k] == j).collect();
            let fixed = (0..n).filter(|&k| cost.region[k] != j).collect();
            let packing = Packing {
                scene: &s,
                region: j,
                objects: objects.clone(),
                fixed,
                step: 2e-3,
                turns: 24,
                settle: 1e-3,
                gap: 2e-3,
                branch: 3,
                wide: 3,
            };
            let poses = packing.solve(500).0.unwrap_or_else(|| panic!("seed {seed}: no witness"));
            for (k, &o) in objects.iter().enumerate() {
                s.set_pose(o, poses[k]);
            }
            assert!(is_sorted(&s), "seed {seed}");
            for a in 0..n {
                for b in a + 1..n {
                    assert!(s.placed(a).distance_to(&s.placed(b)) >= 2e-3 - 1e-12, "seed {seed}: {a} and {b}");
                }
            }
        }
    }
}

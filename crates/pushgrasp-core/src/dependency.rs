//! The dependency graph of a state whose regions are full (issue 22): which objects lie
//! in the region another misplaced object is assigned to, and so must leave before it can
//! enter. Its cycles are what buffer moves break (`feedback.rs`).

use crate::cost::Cost;
use crate::math::{Point, Pose, Real};
use crate::polygon::ConvexPolygon;
use crate::scene::{State, MEMBERSHIP_TOL};

/// Whether every region holds exactly as many objects, by its capacities, as the optimal
/// assignment sends it: no region has room to spare, so each misplaced object has one
/// place to go (a labelled rearrangement, C = N, is the extreme case).
pub fn regions_full(scene: &State, cost: &Cost) -> bool {
    let mut assigned = vec![0usize; scene.regions().len()];
    for &j in &cost.region {
        assigned[j] += 1;
    }
    scene.regions().iter().zip(&assigned).all(|(r, &a)| r.capacity.iter().sum::<usize>() == a)
}

/// Whether object `i` at `pose` has its reference point in the region it is assigned to.
pub fn in_place(scene: &State, cost: &Cost, i: usize, pose: &Pose) -> bool {
    scene.regions()[cost.region[i]].polygon.distance(&pose.point()) <= MEMBERSHIP_TOL
}

/// The graph: `succ[i]` are the objects, other than i and not assigned to i's region,
/// whose footprint overlaps the region of object i, for every object that must move:
/// the misplaced ones, and, in the *closed* graph, those in place but in the way of one
/// that must move (one reaching into another's goal must be set down again, within its
/// region, and whoever lies in that region is in its way; without these edges such a wait
/// is a cycle the graph does not see). `misplaced[i]` says which objects are out of place.
///
/// The closed graph has more edges that an object set down beside its neighbour proves
/// needless (a region is larger than its object), so the layer asks for it only when the
/// plain one gives no move.
#[derive(Clone, Debug)]
pub struct Dependencies {
    /// Per object, the objects in its way, ascending (empty for one that need not move).
    pub succ: Vec<Vec<usize>>,
    /// Whether each object is out of its assigned region.
    pub misplaced: Vec<bool>,
    /// Whether each object must move: misplaced, or (closed) in the way of one that must.
    pub moving: Vec<bool>,
}

impl Dependencies {
    /// The graph of the scene's state, `closed` or not.
    pub fn of(scene: &State, cost: &Cost, closed: bool) -> Dependencies {
        let n = scene.objects().len();
        let misplaced: Vec<bool> = (0..n).map(|i| !in_place(scene, cost, i, &scene.pose(i))).collect();
        let placed: Vec<_> = (0..n).map(|k| scene.placed(k)).collect();
        let discs: Vec<(Point, Real)> = placed.iter().map(ConvexPolygon::bounding_disc).collect();
        let in_way = |i: usize| -> Vec<usize> {
            let region = &scene.regions()[cost.region[i]].polygon;
            let (centre, radius) = region.bounding_disc();
            // Discs apart by a micrometre hold polygons apart by as much, which
            // `closer_than` answers `false`: most pairs of a large scene, skipped.
            let near = |k: usize| (discs[k].0 - centre).norm() <= discs[k].1 + radius + 1e-6;
            (0..n)
                .filter(|&k| {
                    k != i && cost.region[k] != cost.region[i] && near(k) && placed[k].closer_than(region, 0.0)
                })
                .collect()
        };
        let mut moving = misplaced.clone();
        let mut succ = vec![Vec::new(); n];
        // The misplaced first, then whoever in place they find in their way, until none is new.
        let mut next: Vec<usize> = (0..n).filter(|&i| misplaced[i]).collect();
        while !next.is_empty() {
            let mut found = Vec::new();
            for i in next {
                succ[i] = in_way(i);
                found.extend(succ[i].iter().copied().filter(|&k| !moving[k]));
            }
            found.sort_unstable();
            found.dedup();
            if !closed {
                break;
            }
            for &k in &found {
                moving[k] = true;
            }
            next = found;
        }
        Dependencies { succ, misplaced, moving }
    }

    /// Whether object `k` is in some moving object's way.
    pub fn blocks(&self, k: usize) -> bool {
        self.succ.iter().any(|s| s.contains(&k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
        /// Twin: the graph with far pairs skipped by bounding discs, grown from the misplaced,
        /// is the one testing every object against every moving object's region, the moving
        /// set the misplaced or (closed) the least set holding them closed under "in the
        /// way of".
        #[test]
        fn skipping_far_pairs_keeps_the_graph(seed in 0u64..1000, n in 2usize..40, d in 0.2..0.6f64, closed: bool) {
            let p = crate::rearrangement::RearrangeParams { n, density: d, seed, ..Default::default() };
            let scene = State::new(&crate::rearrangement::rearrangement(&p).expect("separable").scene).expect("valid");
            let cost = Cost::of(&scene).expect("feasible");
            let g = Dependencies::of(&scene, &cost, closed);
            let overlapping = |i: usize| -> Vec<usize> {
                let region = &scene.regions()[cost.region[i]].polygon;
                (0..n).filter(|&k| k != i && cost.region[k] != cost.region[i] && scene.placed(k).closer_than(region, 0.0)).collect()
            };
            // Moving: the misplaced, or (closed) the least set holding them and closed under
            // "in the way of".
            let mut moving = g.misplaced.clone();
            let mut more = closed;
            while more {
                let found: Vec<usize> = (0..n).filter(|&i| moving[i]).flat_map(overlapping).filter(|&k| !moving[k]).collect();
                more = !found.is_empty();
                for k in found {
                    moving[k] = true;
                }
            }
            proptest::prop_assert_eq!(&g.moving, &moving);
            for (i, &m) in moving.iter().enumerate() {
                let want: Vec<usize> = if m { overlapping(i) } else { Vec::new() };
                proptest::prop_assert_eq!(&g.succ[i], &want, "object {}", i);
            }
        }
    }
}

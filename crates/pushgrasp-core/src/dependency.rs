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
/// whose footprint overlaps the region of misplaced object i; `misplaced[i]` says which
/// objects are out of place.
#[derive(Clone, Debug)]
pub struct Dependencies {
    /// Per object, the objects in its way, ascending.
    pub succ: Vec<Vec<usize>>,
    /// Whether each object is out of its assigned region.
    pub misplaced: Vec<bool>,
}

impl Dependencies {
    /// The graph of the scene's state.
    pub fn of(scene: &State, cost: &Cost) -> Dependencies {
        let n = scene.objects().len();
        let misplaced: Vec<bool> = (0..n).map(|i| !in_place(scene, cost, i, &scene.pose(i))).collect();
        let placed: Vec<_> = (0..n).map(|k| scene.placed(k)).collect();
        let discs: Vec<(Point, Real)> = placed.iter().map(ConvexPolygon::bounding_disc).collect();
        let succ = (0..n)
            .map(|i| {
                if !misplaced[i] {
                    return Vec::new();
                }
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
            })
            .collect();
        Dependencies { succ, misplaced }
    }

    /// Whether object `k` is in some misplaced object's way.
    pub fn blocks(&self, k: usize) -> bool {
        self.succ.iter().any(|s| s.contains(&k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
        /// Twin: the graph with far pairs skipped by bounding discs is the one testing every
        /// object against every misplaced object's region.
        #[test]
        fn skipping_far_pairs_keeps_the_graph(seed in 0u64..1000, n in 2usize..40, d in 0.2..0.6f64) {
            let p = crate::rearrangement::RearrangeParams { n, density: d, seed, ..Default::default() };
            let scene = State::new(&crate::rearrangement::rearrangement(&p).expect("separable").scene).expect("valid");
            let cost = Cost::of(&scene).expect("feasible");
            let g = Dependencies::of(&scene, &cost);
            for i in 0..n {
                let want: Vec<usize> = if g.misplaced[i] {
                    let region = &scene.regions()[cost.region[i]].polygon;
                    (0..n).filter(|&k| k != i && cost.region[k] != cost.region[i] && scene.placed(k).closer_than(region, 0.0)).collect()
                } else {
                    Vec::new()
                };
                proptest::prop_assert_eq!(&g.succ[i], &want, "object {}", i);
            }
        }
    }
}

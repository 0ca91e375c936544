//! What a decision's placements need that depends on the problem alone (its regions, reach
//! and shapes, never the poses), computed once per problem instead of once per decision: a
//! rearrangement has a region per object, and these were most of its decisions (issue 22).
//! Entries are pure functions of their keys, so a hit changes no result. Beside them, the
//! push planner's memory of its last decision (`push/memory.rs`), keyed by that decision's
//! poses, which it checks itself.

use crate::math::{Point, Pose, Real};
use std::collections::HashMap;
use std::hash::Hash;
use std::sync::{Arc, Mutex, OnceLock};

/// Buffer sample poses per (shape, clearance bits, samples), best first.
type Pools = Mutex<HashMap<(usize, u64, usize), Arc<Vec<Pose>>>>;
/// A region's best-clearance fit per (region, shape): the pose and its slack.
type Fits = Mutex<HashMap<(usize, usize), Option<(Pose, Real)>>>;
/// The fine search's positions inside a region per (region, shape, clearance bits, step
/// bits): (position number, pose) in scan order. Neither key holds the turn `theta0` the
/// fits and positions start from: their one caller (placement/grid.rs) derives it from the
/// region and the shape alone; a caller with another turn needs it in the key.
type Positions = Mutex<HashMap<(usize, usize, u64, u64), Arc<Vec<(usize, Pose)>>>>;

/// A problem's cache. Cloning gives an empty one (it refills), so that a cloned problem
/// never shares entries it did not compute.
#[derive(Default)]
pub(crate) struct SceneCache {
    separations: OnceLock<Vec<Real>>,
    discs: OnceLock<Vec<(Point, Real)>>,
    pools: Pools,
    fits: Fits,
    positions: Positions,
    /// The push planner's last decision's memory: taken by a decision, put back after it
    /// (a decision on another thread meanwhile starts without one).
    pushes: Mutex<Option<Box<crate::push::memory::Memory>>>,
}

impl Clone for SceneCache {
    fn clone(&self) -> Self {
        SceneCache::default()
    }
}

impl std::fmt::Debug for SceneCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SceneCache")
    }
}

/// The entry for `key`, computed by `make` outside the lock when missing (two threads may
/// both compute it; they get the same value).
fn entry<K: Hash + Eq, V: Clone>(map: &Mutex<HashMap<K, V>>, key: K, make: impl FnOnce() -> V) -> V {
    if let Some(v) = map.lock().expect("cache").get(&key) {
        return v.clone();
    }
    let v = make();
    map.lock().expect("cache").entry(key).or_insert(v).clone()
}

impl SceneCache {
    /// The push planner's memory, if another decision is not using it.
    pub(crate) fn take_push_memory(&self) -> Option<Box<crate::push::memory::Memory>> {
        self.pushes.lock().expect("cache").take()
    }

    /// Keeps the push planner's memory for the next decision.
    pub(crate) fn put_push_memory(&self, memory: Box<crate::push::memory::Memory>) {
        *self.pushes.lock().expect("cache") = Some(memory);
    }

    /// Per region, the distance to its nearest other region.
    pub(crate) fn separations(&self, make: impl FnOnce() -> Vec<Real>) -> &[Real] {
        self.separations.get_or_init(make)
    }

    /// Per region, a disc holding it.
    pub(crate) fn region_discs(&self, make: impl FnOnce() -> Vec<(Point, Real)>) -> &[(Point, Real)] {
        self.discs.get_or_init(make)
    }

    /// Buffer sample poses of shape `shape`, best first.
    pub(crate) fn pool(
        &self,
        shape: usize,
        clearance: Real,
        samples: usize,
        make: impl FnOnce() -> Vec<Pose>,
    ) -> Arc<Vec<Pose>> {
        entry(&self.pools, (shape, clearance.to_bits(), samples), || Arc::new(make()))
    }

    /// Region `region`'s best-clearance fit of shape `shape`.
    pub(crate) fn fit(
        &self,
        region: usize,
        shape: usize,
        make: impl FnOnce() -> Option<(Pose, Real)>,
    ) -> Option<(Pose, Real)> {
        entry(&self.fits, (region, shape), make)
    }

    /// The fine search's positions of shape `shape` inside region `region`.
    pub(crate) fn positions(
        &self,
        region: usize,
        shape: usize,
        clearance: Real,
        step: Real,
        make: impl FnOnce() -> Vec<(usize, Pose)>,
    ) -> Arc<Vec<(usize, Pose)>> {
        entry(&self.positions, (region, shape, clearance.to_bits(), step.to_bits()), || Arc::new(make()))
    }
}

#[cfg(test)]
mod tests {
    use crate::math::{Point, Real};
    use crate::obstacles::Obstacles;
    use crate::placement::{placements, PlacementOptions};
    use crate::rearrangement::{rearrangement, RearrangeParams};
    use crate::scene::{State, MEMBERSHIP_TOL};
    use proptest::prelude::*;

    /// A crowded mixed scene or a labelled rearrangement (a region per object).
    fn scene(seed: u64, n: usize, labelled: bool) -> State {
        if labelled {
            let p = RearrangeParams { n, density: 0.2 + (seed % 5) as Real * 0.1, seed, ..RearrangeParams::default() };
            State::new(&rearrangement(&p).expect("separable").scene).expect("valid")
        } else {
            crate::scene::crowded_scene(seed, n, 1 + seed as usize % 4, (seed % 7) as Real / 7.0)
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        /// Twin: placements through the cache (cold, then warm) are those computed without
        /// it (a copy of the shape, which the cache does not know), bit for bit.
        #[test]
        fn cached_placements_are_uncached_ones(seed in 0u64..1000, n in 2usize..40, labelled in any::<bool>()) {
            let scene = scene(seed, n, labelled);
            let obstacles = Obstacles::new(&scene);
            let opts = PlacementOptions::default();
            for shape in scene.shapes().iter().take(3) {
                let copy = shape.clone();
                prop_assert!(scene.shape_index(&copy).is_none());
                let fresh = placements(&scene, &obstacles, &copy, &opts);
                for _ in 0..2 {
                    let cached = placements(&scene, &obstacles, shape, &opts);
                    prop_assert_eq!(&cached.poses, &fresh.poses);
                    prop_assert_eq!(&cached.region, &fresh.region);
                    prop_assert_eq!(&cached.blocker, &fresh.blocker);
                    prop_assert_eq!(&cached.clearance, &fresh.clearance);
                }
            }
        }

        /// Twin: `region_of`, which skips regions by their bounding discs, is the first
        /// region within the membership tolerance of every region's distance, at points on
        /// and about the regions' borders.
        #[test]
        fn region_of_skips_only_far_regions(seed in 0u64..1000, n in 2usize..40, labelled in any::<bool>(), s in 0.0..1.0f64, off in -0.01..0.01f64) {
            let scene = scene(seed, n, labelled);
            for r in scene.regions() {
                let v = r.polygon.vertices();
                let p = v[0] + (v[1] - v[0]) * s;
                for q in [p, p + crate::math::Vector::new(off, -off), Point::new(p.x + 1e-9, p.y)] {
                    let want = scene.regions().iter().position(|r| r.polygon.distance(&q) <= MEMBERSHIP_TOL);
                    prop_assert_eq!(scene.region_of(&q), want);
                }
            }
        }
    }
}

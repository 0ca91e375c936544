//! What a decision's placements need that depends on the problem alone (its regions, reach
//! and shapes, never the poses), computed once per problem instead of once per decision: a
//! rearrangement has a region per object, and these were most of its decisions (issue 22).
//! Entries are pure functions of their keys, so a hit changes no result.

use crate::math::{Point, Pose, Real};
use std::collections::HashMap;
use std::hash::Hash;
use std::sync::{Arc, Mutex, OnceLock};

/// Buffer sample poses per (shape, clearance bits, samples), best first.
type Pools = Mutex<HashMap<(usize, u64, usize), Arc<Vec<Pose>>>>;
/// A region's best-clearance fit per (region, shape): the pose and its slack.
type Fits = Mutex<HashMap<(usize, usize), Option<(Pose, Real)>>>;
/// The fine search's positions inside a region per (region, shape, clearance bits, step
/// bits): (position number, pose) in scan order.
type Positions = Mutex<HashMap<(usize, usize, u64, u64), Arc<Vec<(usize, Pose)>>>>;

/// A problem's cache. Cloning gives an empty one (it refills), so that a cloned problem
/// never shares entries it did not compute.
#[derive(Default)]
pub(crate) struct ProblemCache {
    separations: OnceLock<Vec<Real>>,
    discs: OnceLock<Vec<(Point, Real)>>,
    pools: Pools,
    fits: Fits,
    positions: Positions,
}

impl Clone for ProblemCache {
    fn clone(&self) -> Self {
        ProblemCache::default()
    }
}

impl std::fmt::Debug for ProblemCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ProblemCache")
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

impl ProblemCache {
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

//! The candidate set of placements for one shape, and the settings that shape it.

use crate::math::{Pose, Real};
use crate::scene::State;

/// Placement settings.
#[derive(Clone, Debug)]
pub struct PlacementOptions {
    /// Free space kept between a set-down object and its neighbours and the region border.
    pub clearance: Real,
    /// Buffer locations kept per shape (the best by distance to the regions).
    pub max_buffers: usize,
    /// Buffer sample points tried at most, per shape.
    pub buffer_samples: usize,
    /// Fine search step, as a fraction of the object's smallest width.
    pub fine_step: Real,
    /// The fine search stops after this many placements free for everyone.
    pub max_fine: usize,
}

impl Default for PlacementOptions {
    fn default() -> Self {
        Self { clearance: 0.002, max_buffers: 8, buffer_samples: 4096, fine_step: 0.25, max_fine: 16 }
    }
}

/// Candidate placements for one shape, struct-of-arrays.
#[derive(Clone, Debug, Default)]
pub struct Placements {
    /// Where the object would be set down.
    pub poses: Vec<Pose>,
    /// The region the placement is in, `None` for a buffer location.
    pub region: Vec<Option<usize>>,
    /// The one object in the way (free for it alone), or `None` when free for all.
    pub blocker: Vec<Option<usize>>,
    /// The clearance a placement keeps when less than the options' (a region's own best
    /// fit, where nothing else fits), `None` for the options' own.
    pub clearance: Vec<Option<Real>>,
}

impl Placements {
    /// The number of placements.
    pub fn len(&self) -> usize {
        self.poses.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }

    /// Whether candidate `c` may take object `i`.
    pub fn free_for(&self, c: usize, i: usize) -> bool {
        self.blocker[c].is_none_or(|b| b == i)
    }

    /// The distance from candidate `c`'s reference point to region `j` (computed when
    /// asked: most candidates' distances to other regions never matter).
    pub fn dist(&self, scene: &State, c: usize, j: usize) -> Real {
        if self.region[c] == Some(j) {
            0.0
        } else {
            scene.regions()[j].polygon.distance(&self.poses[c].point())
        }
    }

    pub(crate) fn push(&mut self, pose: Pose, region: Option<usize>, blocker: Option<usize>) {
        self.poses.push(pose);
        self.region.push(region);
        self.blocker.push(blocker);
        self.clearance.push(None);
    }
}

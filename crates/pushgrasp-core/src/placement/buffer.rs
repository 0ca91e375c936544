//! Buffer locations (appendix): sample points outside every region on a grid that depends
//! on the regions and the shape only, reachable and free, the strict condition preferred.

use super::candidates::{PlacementOptions, Placements};
use super::footprint::fits;
use super::lattice::tight_box_rotation;
use crate::math::{Point, Pose, Real, Vector};
use crate::obstacles::Obstacles;
use crate::polygon::ConvexPolygon;
use crate::reach::Reachability;
use crate::scene::State;

/// Per region, the distance to its nearest other region (+inf alone).
pub(crate) fn region_separations(scene: &State) -> Vec<Real> {
    let t = scene.regions().len();
    let compute = || {
        (0..t)
            .map(|j| {
                (0..t)
                    .filter(|&i| i != j)
                    .map(|i| scene.regions()[i].polygon.distance_to(&scene.regions()[j].polygon))
                    .fold(Real::INFINITY, Real::min)
            })
            .collect()
    };
    // The regions alone decide them: once per problem (`scene_cache.rs`).
    scene.cache().separations(compute).to_vec()
}

/// The sample points of buffer locations for one shape: a fixed grid over the regions'
/// bounding box widened by a margin, the shape turned to its tightest box. It depends on
/// the scene's regions and the shape only, never on the objects, so that a pose on it can
/// be recognised later (the buffer fallback, [`super::park`], parks objects there).
pub(crate) struct BufferGrid {
    lo: Point,
    step: Real,
    nx: i64,
    ny: i64,
    theta: Real,
    /// Per region, the distance to its nearest other region.
    pub sep: Vec<Real>,
}

impl BufferGrid {
    pub(crate) fn new(scene: &State, shape: &ConvexPolygon, opts: &PlacementOptions) -> Option<BufferGrid> {
        BufferGrid::with_sep(scene, shape, opts, region_separations(scene))
    }

    /// [`BufferGrid::new`], given [`region_separations`].
    pub(crate) fn with_sep(
        scene: &State,
        shape: &ConvexPolygon,
        opts: &PlacementOptions,
        sep: Vec<Real>,
    ) -> Option<BufferGrid> {
        if scene.regions().is_empty() {
            return None;
        }
        let r = shape.bounding_radius();
        let margin = sep.iter().copied().filter(|s| s.is_finite()).fold(8.0 * r, Real::max);
        let (mut lo, mut hi) = scene.regions()[0].polygon.aabb();
        for reg in scene.regions() {
            let (a, b) = reg.polygon.aabb();
            lo = lo.inf(&a);
            hi = hi.sup(&b);
        }
        lo -= Vector::new(margin, margin);
        hi += Vector::new(margin, margin);
        let area = (hi.x - lo.x) * (hi.y - lo.y);
        let step = (2.0 * r + opts.clearance).max((area / opts.buffer_samples as Real).sqrt());
        let theta = tight_box_rotation(shape);
        let (nx, ny) = (((hi.x - lo.x) / step) as i64 + 1, ((hi.y - lo.y) / step) as i64 + 1);
        Some(BufferGrid { lo, step, nx, ny, theta, sep })
    }

    /// Every sample pose, in scan order.
    pub(crate) fn poses(&self) -> impl Iterator<Item = Pose> + '_ {
        (0..self.nx).flat_map(move |a| (0..self.ny).map(move |b| self.pose(a, b)))
    }

    fn pose(&self, a: i64, b: i64) -> Pose {
        Pose::new(self.lo.x + a as Real * self.step, self.lo.y + b as Real * self.step, self.theta)
    }

    /// Whether `pose` is one of the sample poses, bit for bit.
    pub(crate) fn holds(&self, pose: &Pose) -> bool {
        let a = ((pose.x - self.lo.x) / self.step).round() as i64;
        let b = ((pose.y - self.lo.y) / self.step).round() as i64;
        (0..self.nx).contains(&a) && (0..self.ny).contains(&b) && self.pose(a, b) == *pose
    }
}

/// Buffer locations for `shape` (appendix): outside every region, reachable and free,
/// nearer to each region than any other region is (the strict condition) when such places
/// exist, else simply the free places nearest to all regions. At most `max_buffers`.
pub(crate) fn buffer_candidates(
    scene: &State,
    obstacles: &Obstacles,
    shape: &ConvexPolygon,
    opts: &PlacementOptions,
    out: &mut Placements,
) {
    let pool = ranked_pool(scene, shape, opts);
    let mut kept = 0;
    for pose in pool.iter() {
        if kept >= opts.max_buffers {
            break;
        }
        if let Some(blocker) = fits(scene, obstacles, shape, pose, opts.clearance) {
            out.push(*pose, None, blocker);
            kept += 1;
        }
    }
}

/// Every free sample pose of `shape`'s buffer pool, in the pool's order, with the one
/// object in its way if any (as [`Placements::blocker`]): the dependency layer
/// (`rearrange.rs`) looks past the `max_buffers` nearest for places that block no goal
/// still to be filled, which in a dense arrangement lie beyond it.
pub(crate) fn free_buffers(
    scene: &State,
    obstacles: &Obstacles,
    shape: &ConvexPolygon,
    opts: &PlacementOptions,
) -> Vec<(Pose, Option<usize>)> {
    ranked_pool(scene, shape, opts)
        .iter()
        .filter_map(|pose| fits(scene, obstacles, shape, pose, opts.clearance).map(|b| (*pose, b)))
        .collect()
}

/// `shape`'s ranked buffer sample poses ([`buffer_pool`]). They depend on the regions, the
/// reach and the shape alone: ranked once per problem (`scene_cache.rs`); only which are
/// free is the state's.
fn ranked_pool(scene: &State, shape: &ConvexPolygon, opts: &PlacementOptions) -> std::sync::Arc<Vec<Pose>> {
    match scene.shape_index(shape) {
        Some(s) => scene.cache().pool(s, opts.clearance, opts.buffer_samples, || buffer_pool(scene, shape, opts)),
        None => std::sync::Arc::new(buffer_pool(scene, shape, opts)),
    }
}

/// Buffer sample poses for `shape`, best first: the strict ones if any, else the others,
/// by their largest distance to a region.
fn buffer_pool(scene: &State, shape: &ConvexPolygon, opts: &PlacementOptions) -> Vec<Pose> {
    let Some(grid) = BufferGrid::new(scene, shape, opts) else {
        return Vec::new();
    };
    let mut strict = Vec::new();
    let mut loose = Vec::new();
    for pose in grid.poses() {
        let p = pose.point();
        let d: Vec<Real> = scene.regions().iter().map(|reg| reg.polygon.distance(&p)).collect();
        if d.iter().any(|&x| x <= 0.0) || !scene.reach().reach(&p) {
            continue;
        }
        let worst = d.iter().copied().fold(0.0, Real::max);
        if d.iter().zip(&grid.sep).all(|(x, s)| x < s) {
            strict.push((worst, pose));
        } else {
            loose.push((worst, pose));
        }
    }
    let mut pool = if strict.is_empty() { loose } else { strict };
    pool.sort_by(|a, b| a.0.total_cmp(&b.0));
    pool.into_iter().map(|(_, pose)| pose).collect()
}

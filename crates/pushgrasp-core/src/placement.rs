//! Where a lifted object may be set down (paper §4 sample set S_j, notes 7-8; appendix
//! buffer locations).
//!
//! The paper's sqrt(2)R grid of discs cannot hold its own capacities (note 7), so the
//! candidates here are a grid aligned with the region's longest edge, spaced by the
//! object's own extents, the object turned about z to align its tightest bounding box with
//! the grid; a second grid offset by half a cell and both grids turned by 90 degrees give
//! alternatives where physics has left objects askew. A candidate is kept when the footprint
//! lies wholly inside the region, its reference point is reachable, and it clears every
//! other object by a real polygon test; a candidate blocked by exactly one object is kept
//! for that object only (it may be set down where it already partly stands).
//!
//! Public for [`PlacementOptions`] (part of `GraspOptions`) and the grasp planner's
//! brute-force twin (`tests/grasp.rs`).
//!
//! Internal: public only for the grasp planner's twin in the tests; not part of the API (lib.rs
//! is the front door).

use crate::math::{perp, unit, Point, Pose, Real, Vector};
use crate::obstacles::{compressed_rows, Obstacles};
use crate::polygon::ConvexPolygon;
use crate::reach::Reachability;
use crate::scene::Scene;

/// The most grid cells per region and orientation, at least (8 per object above this).
const MIN_GRID_CELLS: usize = 4096;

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
    pub fn dist(&self, scene: &Scene, c: usize, j: usize) -> Real {
        if self.region[c] == Some(j) {
            0.0
        } else {
            scene.regions()[j].polygon.distance(&self.poses[c].point())
        }
    }

    fn push(&mut self, pose: Pose, region: Option<usize>, blocker: Option<usize>) {
        self.poses.push(pose);
        self.region.push(region);
        self.blocker.push(blocker);
        self.clearance.push(None);
    }
}

/// The rotation (radians) turning `shape` so that its smallest-area bounding box is
/// axis-aligned; optimal boxes of convex polygons have a side on an edge.
pub(crate) fn tight_box_rotation(shape: &ConvexPolygon) -> Real {
    let v = shape.vertices();
    let mut best = (Real::INFINITY, 0.0);
    for k in 0..v.len() {
        let e = v[(k + 1) % v.len()] - v[k];
        let a = e.y.atan2(e.x);
        let (u, w) = (unit(a), perp(&unit(a)));
        let (u0, u1) = shape.support(&u);
        let (w0, w1) = shape.support(&w);
        let area = (u1 - u0) * (w1 - w0);
        if area < best.0 - 1e-12 {
            best = (area, -a);
        }
    }
    best.1
}

/// Where a turned footprint may be centred in a region: wholly inside it by `margin`, its
/// centre inside too. For every edge, the centre's distance to the edge's line must cover
/// the footprint's extent behind the centre (convex in convex), O(edges) per position
/// instead of testing every vertex against every edge.
struct Inset {
    /// Per edge: inward unit normal, the line's offset along it, the footprint's extent.
    edges: Vec<(Vector, Real, Real)>,
    margin: Real,
}

impl Inset {
    /// `footprint` is the shape turned as it will be placed, centred at the origin.
    fn new(region: &ConvexPolygon, footprint: &ConvexPolygon, margin: Real) -> Inset {
        let rv = region.vertices();
        let edges = (0..rv.len())
            .map(|k| {
                let e = rv[(k + 1) % rv.len()] - rv[k];
                let n = Vector::new(-e.y, e.x) / e.norm();
                let behind = footprint.vertices().iter().map(|w| n.dot(&w.coords)).fold(Real::INFINITY, Real::min);
                (n, n.dot(&rv[k].coords), behind)
            })
            .collect();
        Inset { edges, margin }
    }

    fn holds(&self, centre: &Vector) -> bool {
        self.edges.iter().all(|(n, at, behind)| {
            let d = n.dot(centre) - at;
            d >= 0.0 && d + behind >= self.margin
        })
    }
}

/// A grid of footprint centres: cell (a, b) is `centre(a, b)`, `origin + (a step_u, b
/// step_v)` in the (u, v) frame.
struct Lattice<'a> {
    centre: &'a dyn Fn(usize, usize) -> Vector,
    na: usize,
    nb: usize,
    u: Vector,
    v: Vector,
    origin: (Real, Real),
    step: (Real, Real),
}

impl Lattice<'_> {
    /// For every cell, the objects (ascending) that `Obstacles::is_near` a footprint of
    /// bounding radius `radius` centred there, as compressed rows (`starts`, `objects`):
    /// each object marks the few cells around it, instead of every cell asking the
    /// obstacle grid, and most cells of a region have none.
    fn near_objects(&self, obstacles: &Obstacles, radius: Real, gap: Real) -> (Vec<usize>, Vec<usize>) {
        let cells = self.na * self.nb;
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        if cells > 0 {
            let reach = (radius + obstacles.max_radius() + gap).max(0.0);
            let corners = [(0, 0), (self.na - 1, 0), (0, self.nb - 1), (self.na - 1, self.nb - 1)]
                .map(|(a, b)| (self.centre)(a, b));
            let lo = corners
                .iter()
                .fold(Point::new(Real::INFINITY, Real::INFINITY), |m, c| Point::new(m.x.min(c.x), m.y.min(c.y)));
            let hi = corners.iter().fold(Point::new(Real::NEG_INFINITY, Real::NEG_INFINITY), |m, c| {
                Point::new(m.x.max(c.x), m.y.max(c.y))
            });
            let (lo, hi) = (lo - Vector::new(reach, reach), hi + Vector::new(reach, reach));
            // The cells whose centre can be within `r` of `p` along one axis, with a cell of
            // slack on each side for rounding; the exact test decides.
            let span = |p: Real, origin: Real, step: Real, r: Real, n: usize| {
                let (f0, f1) = ((p - r - origin) / step, (p + r - origin) / step);
                let first = if f0.is_finite() { (f0.floor() - 1.0).max(0.0) as usize } else { 0 };
                let last =
                    if f1.is_finite() { (f1.ceil() + 1.0).max(0.0).min((n - 1) as Real) as usize } else { n - 1 };
                (first, last)
            };
            for i in obstacles.around_box(&lo, &hi) {
                let (p, r) = obstacles.disc(i);
                let r = r + radius + gap;
                let (a0, a1) = span(p.coords.dot(&self.u), self.origin.0, self.step.0, r, self.na);
                let (b0, b1) = span(p.coords.dot(&self.v), self.origin.1, self.step.1, r, self.nb);
                for a in a0..=a1 {
                    for b in b0..=b1 {
                        let c = (self.centre)(a, b);
                        if obstacles.is_near(i, &Point::new(c.x, c.y), radius, gap) {
                            pairs.push((a * self.nb + b, i));
                        }
                    }
                }
            }
        }
        // Objects were visited in ascending order, and the rows keep it per cell.
        compressed_rows(cells, &pairs)
    }
}

/// Tests one footprint of `shape` at `pose`; returns the blocker state if usable.
pub(crate) fn fits(
    scene: &Scene,
    obstacles: &Obstacles,
    shape: &ConvexPolygon,
    pose: &Pose,
    gap: Real,
) -> Option<Option<usize>> {
    if !scene.reach().reach(&pose.point()) {
        return None;
    }
    usable(&obstacles.touching(shape, pose, gap, BLOCKERS_SEEN))
}

/// How many touching objects a footprint test looks for: `usable` tells none, one and more.
const BLOCKERS_SEEN: usize = 2;

/// A footprint touching nothing is free for everyone, one touching a single object is
/// free for that object alone, and one touching more is not a candidate.
fn usable(hits: &[usize]) -> Option<Option<usize>> {
    match hits {
        [] => Some(None),
        [b] => Some(Some(*b)),
        _ => None,
    }
}

/// The most cells a region's grid may have, per orientation.
pub(crate) fn max_cells(scene: &Scene) -> Real {
    (8 * scene.objects().len()).max(MIN_GRID_CELLS) as Real
}

/// The region's extent along `u` and `v`, clipped to the reach's bounding square when the
/// grid of `cell_area` cells over it would exceed the cap (only then, so that ordinary
/// grids stay centred on their region).
pub(crate) fn bounded_extent(
    scene: &Scene,
    (u0, u1): (Real, Real),
    (v0, v1): (Real, Real),
    u: &Vector,
    v: &Vector,
    cell_area: Real,
) -> (Real, Real, Real, Real) {
    if (u1 - u0) * (v1 - v0) / cell_area.max(1e-18) <= max_cells(scene) {
        return (u0, u1, v0, v1);
    }
    let (b, r) = scene.reach().bounding_disc();
    let (cu, cv) = (b.coords.dot(u), b.coords.dot(v));
    (u0.max(cu - r), u1.min(cu + r), v0.max(cv - r), v1.min(cv + r))
}

/// The angle of the region's longest edge (the first of equal ones): its grids align with it.
pub(crate) fn longest_edge_angle(region: &ConvexPolygon) -> Real {
    let rv = region.vertices();
    let longest = (0..rv.len())
        .max_by(|&a, &b| {
            let la = (rv[(a + 1) % rv.len()] - rv[a]).norm();
            let lb = (rv[(b + 1) % rv.len()] - rv[b]).norm();
            la.total_cmp(&lb).then(b.cmp(&a))
        })
        .unwrap_or(0);
    let e = rv[(longest + 1) % rv.len()] - rv[longest];
    e.y.atan2(e.x)
}

/// Free placements of `shape` inside region `j`.
pub(crate) fn region_candidates(
    scene: &Scene,
    obstacles: &Obstacles,
    shape: &ConvexPolygon,
    j: usize,
    opts: &PlacementOptions,
    out: &mut Placements,
) {
    let region = &scene.regions()[j].polygon;
    let axis = longest_edge_angle(region);
    let gap = opts.clearance;
    let base_turn = tight_box_rotation(shape);
    let first = out.len();
    for quarter in 0..2 {
        let grid_angle = axis + quarter as Real * std::f64::consts::FRAC_PI_2;
        let (u, v) = (unit(grid_angle), perp(&unit(grid_angle)));
        let theta = grid_angle + base_turn;
        let at_origin = shape.transformed(&Pose::new(0.0, 0.0, theta).isometry());
        let (su0, su1) = at_origin.support(&u);
        let (sv0, sv1) = at_origin.support(&v);
        let (ru0, ru1) = region.support(&u);
        let (rv0, rv1) = region.support(&v);
        let (mut step_u, mut step_v) = (su1 - su0 + gap, sv1 - sv0 + gap);
        let (ru0, ru1, rv0, rv1) = bounded_extent(scene, (ru0, ru1), (rv0, rv1), &u, &v, step_u * step_v);
        let (span_u, span_v) = (ru1 - ru0 - gap, rv1 - rv0 - gap);
        if span_u < step_u - gap || span_v < step_v - gap {
            continue;
        }
        let count = |step: Real, span: Real, size: Real| ((span - size) / step).floor() as i64 + 1;
        let (mut nu, mut nv) = (count(step_u, span_u, su1 - su0), count(step_v, span_v, sv1 - sv0));
        // A huge region and a tiny object would still make a huge grid: beyond what any
        // capacity can use, spread the cells out, each axis by what it has too many of.
        let max_cells = max_cells(scene);
        let side = max_cells.sqrt();
        for _ in 0..2 {
            if (nu as Real) * (nv as Real) <= max_cells {
                break;
            }
            let (over_u, over_v) = (nu as Real / side, nv as Real / side);
            // A thin axis (fewer cells than `side`) keeps its cells; the other takes it all.
            let (fu, fv) = match (over_u > 1.0, over_v > 1.0) {
                (true, true) => (over_u, over_v),
                (true, false) => ((nu * nv) as Real / max_cells, 1.0),
                _ => (1.0, (nu * nv) as Real / max_cells),
            };
            (step_u, step_v) = (step_u * fu.max(1.0), step_v * fv.max(1.0));
            (nu, nv) = (count(step_u, span_u, su1 - su0), count(step_v, span_v, sv1 - sv0));
        }
        if nu < 1 || nv < 1 {
            continue;
        }
        // Centre the grid in the region's extent so the leftover border is even.
        let off_u = ru0 + (ru1 - ru0 - ((nu - 1) as Real * step_u + (su1 - su0))) / 2.0 - su0;
        let off_v = rv0 + (rv1 - rv0 - ((nv - 1) as Real * step_v + (sv1 - sv0))) / 2.0 - sv0;
        let inset = Inset::new(region, &at_origin, gap / 2.0);
        // The second grid sits midway between the first one's cells.
        for (shift, less) in [(0.0, 0), (0.5, 1)] {
            let (na, nb) = ((nu - less) as usize, (nv - less) as usize);
            let centre = |a: usize, b: usize| {
                u * (off_u + (a as Real + shift) * step_u) + v * (off_v + (b as Real + shift) * step_v)
            };
            let lattice = Lattice {
                centre: &centre,
                na,
                nb,
                u,
                v,
                origin: (off_u + shift * step_u, off_v + shift * step_v),
                step: (step_u, step_v),
            };
            let near = lattice.near_objects(obstacles, shape.bounding_radius(), gap);
            for a in 0..na {
                for b in 0..nb {
                    let c = centre(a, b);
                    if !inset.holds(&c) {
                        continue;
                    }
                    let pose = Pose::new(c.x, c.y, theta);
                    if !scene.reach().reach(&pose.point()) {
                        continue;
                    }
                    let k = a * nb + b;
                    let hits =
                        obstacles.touching_among(shape, &pose, gap, BLOCKERS_SEEN, &near.1[near.0[k]..near.0[k + 1]]);
                    if let Some(blocker) = usable(&hits) {
                        out.push(pose, Some(j), blocker);
                    }
                }
            }
        }
    }
    if !(first..out.len()).any(|c| out.blocker[c].is_none()) {
        fine_search(scene, obstacles, shape, j, axis + base_turn, opts, out);
    }
    if !(first..out.len()).any(|c| out.blocker[c].is_none()) {
        best_fit(scene, obstacles, shape, j, axis + base_turn, opts, out);
    }
}

/// Where the grids and the fine search found no room free for everyone (a region hardly
/// larger than the object, as a rearrangement's goal): the region's own fit, the pose of
/// most clearance from the border (per orientation of the fine search, the best kept),
/// set down with that clearance to its neighbours too when it is below the options' (down
/// to touching: the contract lets objects touch).
fn best_fit(
    scene: &Scene,
    obstacles: &Obstacles,
    shape: &ConvexPolygon,
    j: usize,
    theta0: Real,
    opts: &PlacementOptions,
    out: &mut Placements,
) {
    let region = &scene.regions()[j].polygon;
    // The region and the shape alone decide the fit: once per problem (`problem_cache.rs`).
    let fit = || {
        (0..8)
            .filter_map(|k| {
                let theta = theta0 + k as Real * std::f64::consts::PI / 8.0;
                let footprint = shape.transformed(&Pose::new(0.0, 0.0, theta).isometry());
                deepest_centre(&Inset::new(region, &footprint, 0.0)).map(|(c, s)| (Pose::new(c.x, c.y, theta), s))
            })
            .fold(None, |b: Option<(Pose, Real)>, (p, s)| if b.is_none_or(|(_, bs)| s > bs) { Some((p, s)) } else { b })
    };
    let best = match scene.shape_index(shape) {
        Some(s) => scene.cache().fit(j, s, fit),
        None => fit(),
    };
    let Some((pose, slack)) = best else { return };
    if slack < 0.0 || !region.contains(&pose.point(), 0.0) {
        return;
    }
    let gap = opts.clearance.min(slack);
    if let Some(blocker) = fits(scene, obstacles, shape, &pose, gap) {
        out.push(pose, Some(j), blocker);
        *out.clearance.last_mut().expect("just pushed") = (gap < opts.clearance).then_some(gap);
    }
}

/// The centre maximising the least margin `n . c - at + behind` over the inset's edges
/// (a 3-variable linear programme, solved at the vertices its constraints meet in: a
/// region has few edges), with that margin.
fn deepest_centre(inset: &Inset) -> Option<(Vector, Real)> {
    let e = &inset.edges;
    let mut best: Option<(Vector, Real)> = None;
    for a in 0..e.len() {
        for b in a + 1..e.len() {
            for c in b + 1..e.len() {
                // n . x - s = at - behind for the three edges.
                let m = nalgebra::Matrix3::new(
                    e[a].0.x, e[a].0.y, -1.0, e[b].0.x, e[b].0.y, -1.0, e[c].0.x, e[c].0.y, -1.0,
                );
                let rhs = nalgebra::Vector3::new(e[a].1 - e[a].2, e[b].1 - e[b].2, e[c].1 - e[c].2);
                let Some(sol) = m.lu().solve(&rhs) else { continue };
                let (x, s) = (Vector::new(sol.x, sol.y), sol.z);
                if !s.is_finite() || best.as_ref().is_some_and(|(_, bs)| s <= *bs) {
                    continue;
                }
                let margin = e.iter().map(|(n, at, behind)| n.dot(&x) - at + behind).fold(Real::INFINITY, Real::min);
                if margin >= s - 1e-12 {
                    best = Some((x, margin));
                }
            }
        }
    }
    best
}

/// When a region's grids have no room free for everyone (objects left askew by physics or
/// a cluttered start), a finer search: positions a quarter of the object's smallest width
/// apart, eight orientations, until `max_fine` free placements are found.
fn fine_search(
    scene: &Scene,
    obstacles: &Obstacles,
    shape: &ConvexPolygon,
    j: usize,
    theta0: Real,
    opts: &PlacementOptions,
    out: &mut Placements,
) {
    let region = &scene.regions()[j].polygon;
    let gap = opts.clearance;
    let v = shape.vertices();
    let width = (0..v.len())
        .map(|k| {
            let e = v[(k + 1) % v.len()] - v[k];
            let (lo, hi) = shape.support(&perp(&e.normalize()));
            hi - lo
        })
        .fold(Real::INFINITY, Real::min);
    // The poses inside the region depend on it and the shape alone: listed once per
    // problem (`problem_cache.rs`), each with its position's number.
    let inside = || {
        let (lo, step, nx, ny) = fine_grid(scene, region, (width * opts.fine_step).max(1e-3));
        let mut list = Vec::new();
        for a in 0..=nx {
            for b in 0..=ny {
                for k in 0..8 {
                    let theta = theta0 + k as Real * std::f64::consts::PI / 8.0;
                    let pose = Pose::new(lo.x + a as Real * step, lo.y + b as Real * step, theta);
                    let inside = v.iter().all(|q| region.contains(&pose.apply(q), -gap / 2.0));
                    if inside && region.contains(&pose.point(), 0.0) {
                        list.push(((a * (ny + 1) + b) as usize, pose));
                    }
                }
            }
        }
        list
    };
    let list = match scene.shape_index(shape) {
        Some(s) => scene.cache().positions(j, s, gap, opts.fine_step, inside),
        None => std::sync::Arc::new(inside()),
    };
    let mut found = 0;
    // A position already given an orientation free for everyone.
    let mut done = None;
    for &(position, pose) in list.iter() {
        if done == Some(position) {
            continue;
        }
        if let Some(blocker) = fits(scene, obstacles, shape, &pose, gap) {
            out.push(pose, Some(j), blocker);
            if blocker.is_none() {
                found += 1;
                if found >= opts.max_fine {
                    return;
                }
                done = Some(position); // one orientation free for everyone per position is enough
            }
        }
    }
}

/// Per region, the distance to its nearest other region (+inf alone).
pub(crate) fn region_separations(scene: &Scene) -> Vec<Real> {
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
    // The regions alone decide them: once per problem (`problem_cache.rs`).
    scene.cache().separations(compute).to_vec()
}

/// The sample points of buffer locations for one shape: a fixed grid over the regions'
/// bounding box widened by a margin, the shape turned to its tightest box. It depends on
/// the scene's regions and the shape only, never on the objects, so that a pose on it can
/// be recognised later (`make_room` parks objects there).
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
    pub(crate) fn new(scene: &Scene, shape: &ConvexPolygon, opts: &PlacementOptions) -> Option<BufferGrid> {
        BufferGrid::with_sep(scene, shape, opts, region_separations(scene))
    }

    /// [`BufferGrid::new`], given [`region_separations`].
    pub(crate) fn with_sep(
        scene: &Scene,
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

/// Positions of the fine search at most, as a multiple of `max_cells`: more than a grid's,
/// since it only runs where the grids found no room.
const FINE_CELLS: Real = 16.0;

/// The fine search's positions `lo + (a, b) step`, `0 <= a <= nx`, `0 <= b <= ny`, over the
/// region's bounding box; beyond `FINE_CELLS` grids' worth (a huge region, a tiny object)
/// the box is first clipped to the reach's bounding square, then the step widened to fit.
pub(crate) fn fine_grid(scene: &Scene, region: &ConvexPolygon, step: Real) -> (Point, Real, i64, i64) {
    let most = FINE_CELLS * max_cells(scene);
    let (mut lo, mut hi) = region.aabb();
    let count = |lo: &Point, hi: &Point, step: Real| ((hi.x - lo.x) / step + 1.0) * ((hi.y - lo.y) / step + 1.0);
    let mut step = step;
    if count(&lo, &hi, step) > most {
        let (rlo, rhi) = scene.reach().bounds();
        lo = Point::new(lo.x.max(rlo.x), lo.y.max(rlo.y));
        hi = Point::new(hi.x.min(rhi.x).max(lo.x), hi.y.min(rhi.y).max(lo.y));
        let over = count(&lo, &hi, step) / most;
        if over > 1.0 {
            // Both axes spread by the root, and a little more for the `+ 1` of each count.
            step *= over.sqrt() * 1.01;
            while count(&lo, &hi, step) > most {
                step *= 1.01;
            }
        }
    }
    let (nx, ny) = (((hi.x - lo.x) / step) as i64, ((hi.y - lo.y) / step) as i64);
    (lo, step, nx, ny)
}

/// Buffer locations for `shape` (appendix): outside every region, reachable and free,
/// nearer to each region than any other region is (the strict condition) when such places
/// exist, else simply the free places nearest to all regions. At most `max_buffers`.
pub(crate) fn buffer_candidates(
    scene: &Scene,
    obstacles: &Obstacles,
    shape: &ConvexPolygon,
    opts: &PlacementOptions,
    out: &mut Placements,
) {
    // The sample points depend on the regions, the reach and the shape alone: ranked once
    // per problem (`problem_cache.rs`); only which are free is the state's.
    let pool = match scene.shape_index(shape) {
        Some(s) => scene.cache().pool(s, opts.clearance, opts.buffer_samples, || buffer_pool(scene, shape, opts)),
        None => std::sync::Arc::new(buffer_pool(scene, shape, opts)),
    };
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

/// Buffer sample poses for `shape`, best first: the strict ones if any, else the others,
/// by their largest distance to a region.
fn buffer_pool(scene: &Scene, shape: &ConvexPolygon, opts: &PlacementOptions) -> Vec<Pose> {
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

/// Every candidate for `shape`: each region's, then buffer locations, which only matter
/// when some region has no room that is free for every object (appendix, case III-B).
pub fn placements(scene: &Scene, obstacles: &Obstacles, shape: &ConvexPolygon, opts: &PlacementOptions) -> Placements {
    let mut out = Placements::default();
    for j in 0..scene.regions().len() {
        region_candidates(scene, obstacles, shape, j, opts, &mut out);
    }
    let full = (0..scene.regions().len())
        .any(|j| !(0..out.len()).any(|c| out.region[c] == Some(j) && out.blocker[c].is_none()));
    if full {
        buffer_candidates(scene, obstacles, shape, opts, &mut out);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One 5 mm object and one region; the reach is an annulus of radius 2 m about (0, 0).
    fn scene(polygon: Vec<[Real; 2]>) -> Scene {
        crate::scene::boxes_scene(0.005, &[[0.0, 0.5, 0.0]], polygon, [0.1, 2.0])
    }

    fn grid(scene: &Scene) -> Placements {
        let mut out = Placements::default();
        region_candidates(scene, &Obstacles::new(scene), &scene.shapes()[0], 0, &PlacementOptions::default(), &mut out);
        out
    }

    proptest::proptest! {
        /// Twin: the inset test agrees with testing every turned vertex against every edge
        /// (away from rounding: positions within 1e-9 m of the limit are skipped).
        #[test]
        fn inset_matches_every_vertex(
            n in 3usize..8, m in 3usize..7, r in 0.2..1.0f64, s in 0.01..0.2f64, a0 in 0.0..6.3f64,
            theta in 0.0..6.3f64, edge in 0usize..8, along in 0.0..1.0f64, inward in -0.15..0.4f64,
            margin in 0.0..0.05f64, ox in -2.0..2.0f64, oy in -2.0..2.0f64,
        ) {
            let ring = |k: usize, count: usize, radius: Real, squash: Real| {
                let a = a0 + std::f64::consts::TAU * k as Real / count as Real;
                crate::math::Point::new(radius * a.cos(), squash * radius * a.sin())
            };
            let region = ConvexPolygon::new(&(0..n).map(|k| ring(k, n, r, 0.6)).collect::<Vec<_>>()).unwrap();
            // Reference points may lie off the shape (an offset polygon).
            let off = Vector::new(ox * s, oy * s);
            let shape = ConvexPolygon::new(&(0..m).map(|k| ring(k, m, s, 0.8) + off).collect::<Vec<_>>()).unwrap();
            let footprint = shape.transformed(&Pose::new(0.0, 0.0, theta).isometry());
            // Centres near the border, where the answer turns: a point of an edge moved inwards.
            let (p0, p1) = (ring(edge % n, n, r, 0.6), ring((edge + 1) % n, n, r, 0.6));
            let c = (p0 + (p1 - p0) * along).coords * (1.0 - inward);
            let (x, y) = (c.x, c.y);
            let pose = Pose::new(x, y, theta);
            // The least signed distance to the edges' lines (positive inside).
            let rv = region.vertices();
            let depth = |p: &crate::math::Point| {
                (0..n)
                    .map(|k| {
                        let e = rv[(k + 1) % n] - rv[k];
                        crate::math::cross(&e, &(p - rv[k])) / e.norm()
                    })
                    .fold(Real::INFINITY, Real::min)
            };
            let close = shape.vertices().iter().any(|v| (depth(&pose.apply(v)) - margin).abs() < 1e-9);
            proptest::prop_assume!(!close && depth(&pose.point()).abs() > 1e-9);
            let vertices = shape.vertices().iter().all(|v| region.contains(&pose.apply(v), -margin))
                && region.contains(&pose.point(), 0.0);
            let inset = Inset::new(&region, &footprint, margin);
            proptest::prop_assert_eq!(inset.holds(&Vector::new(x, y)), vertices);
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// Twin: each cell's near objects are exactly those of a test of every object
        /// (ascending), for lattices at any angle, spacing and offset over a pile.
        #[test]
        fn lattice_cells_list_every_near_object(
            seed in 0u64..1000, n in 1usize..80, angle in 0.0..6.3f64, su in 0.005..0.2f64, sv in 0.005..0.2f64,
            du in 0.0..1.0f64, dv in 0.0..1.0f64, at in 0usize..1000, na in 1usize..40, nb in 1usize..40,
            gap in 0.0..0.03f64, radius in 0.001..0.08f64,
        ) {
            use crate::generate::{generate, GenParams, Shapes};
            let p = GenParams { n, shapes: Shapes::Mixed, seed, ..GenParams::default() };
            let scene = Scene::new(&generate(&p).unwrap()).unwrap();
            let obstacles = Obstacles::new(&scene);
            let (u, v) = (unit(angle), perp(&unit(angle)));
            // The lattice over one object, so that cells near objects are the common case.
            let p = scene.pose(at % n).point().coords;
            let (ou, ov) = (p.dot(&u) - du * na as Real * su, p.dot(&v) - dv * nb as Real * sv);
            let centre = |a: usize, b: usize| u * (ou + a as Real * su) + v * (ov + b as Real * sv);
            let lattice = Lattice { centre: &centre, na, nb, u, v, origin: (ou, ov), step: (su, sv) };
            let (starts, objects) = lattice.near_objects(&obstacles, radius, gap);
            for a in 0..na {
                for b in 0..nb {
                    let c = centre(a, b);
                    let want: Vec<usize> = (0..n).filter(|&i| obstacles.is_near(i, &Point::new(c.x, c.y), radius, gap)).collect();
                    let k = a * nb + b;
                    proptest::prop_assert_eq!(&objects[starts[k]..starts[k + 1]], &want[..], "cell ({}, {})", a, b);
                }
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(32))]
        /// Twin of the candidates' meaning: a candidate free for everyone clears every
        /// object by the clearance, one free for object b alone touches b and nothing else
        /// (tested against every object), and each lies inside its region.
        #[test]
        fn candidates_clear_every_other_object(seed in 0u64..1000, n in 2usize..60, t in 1usize..4, cluster in 0.0..1.0f64) {
            let scene = crate::scene::crowded_scene(seed, n, t, cluster);
            let obstacles = Obstacles::new(&scene);
            let opts = PlacementOptions::default();
            for shape in scene.shapes().iter().take(3) {
                let cands = placements(&scene, &obstacles, shape, &opts);
                for c in 0..cands.len() {
                    let placed = shape.transformed(&cands.poses[c].isometry());
                    let gap = cands.clearance[c].unwrap_or(opts.clearance);
                    let touched: Vec<usize> = (0..n).filter(|&i| placed.closer_than(&scene.placed(i), gap)).collect();
                    proptest::prop_assert_eq!(touched, cands.blocker[c].into_iter().collect::<Vec<_>>(), "candidate {}", c);
                    if let Some(j) = cands.region[c] {
                        proptest::prop_assert!(scene.regions()[j].polygon.contains_polygon(&placed, 1e-9));
                    }
                }
            }
        }
    }

    /// A region far larger than its objects gets a bounded grid, clipped to the reach
    /// first so that the reachable part keeps a fine one.
    #[test]
    fn huge_regions_get_bounded_grids() {
        let out = grid(&scene(vec![[-20.0, 1.0], [20.0, 1.0], [20.0, 40.0], [-20.0, 40.0]]));
        // Two orientations, two offset grids each, every kept cell reachable.
        assert!(out.len() <= 4 * MIN_GRID_CELLS, "{} candidates", out.len());
        assert!(out.poses.iter().all(|p| scene(vec![[-1.0, 1.0], [1.0, 1.0], [1.0, 2.0]]).reach().reach(&p.point())));
        assert!(out.len() > 1000, "only {} candidates in the reachable part", out.len());
    }

    /// Regression (issue 15): the fine search's positions were a grid over the region's
    /// bounding box at a quarter of the object's width, unbounded: 40 x 40 m and a 5 mm
    /// object made 32000 x 32000 positions (eight orientations each). Now at most
    /// `FINE_CELLS` grids' worth, inside the reach's bounding square when clipped.
    #[test]
    fn huge_regions_get_a_bounded_fine_search() {
        let s = scene(vec![[-20.0, 1.0], [20.0, 1.0], [20.0, 40.0], [-20.0, 40.0]]);
        let (lo, step, nx, ny) = fine_grid(&s, &s.regions()[0].polygon, 0.00125);
        assert!(((nx + 1) * (ny + 1)) as Real <= FINE_CELLS * max_cells(&s), "{} x {} positions", nx + 1, ny + 1);
        let (hi_x, hi_y) = (lo.x + nx as Real * step, lo.y + ny as Real * step);
        assert!(
            lo.x >= -2.0 - step && lo.y >= 1.0 && hi_x <= 2.0 + step && hi_y <= 2.0 + step,
            "{lo} to {hi_x}, {hi_y}"
        );
        // An ordinary region keeps its fine grid.
        let s = scene(vec![[-0.5, 1.0], [0.5, 1.0], [0.5, 1.5], [-0.5, 1.5]]);
        assert_eq!(fine_grid(&s, &s.regions()[0].polygon, 0.005), (Point::new(-0.5, 1.0), 0.005, 200, 100));
    }

    /// A long thin region: the thin axis keeps its cells, the long one is clipped.
    #[test]
    fn long_thin_regions_get_bounded_grids() {
        let out = grid(&scene(vec![[-1e4, 1.0], [1e4, 1.0], [1e4, 1.012], [-1e4, 1.012]]));
        assert!(!out.is_empty() && out.len() <= 4 * MIN_GRID_CELLS, "{} candidates", out.len());
    }
}

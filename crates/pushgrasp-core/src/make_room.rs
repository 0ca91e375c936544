//! Making room when no free placement takes a misplaced object (issue 15; the paper's
//! appendix, whose lemma assumes 9 times more sample points per region than its capacity).
//!
//! In a crowded region the free space is there but fragmented by objects lying askew, so
//! no footprint of the candidate grids is free. Every region is then tiled by one lattice
//! of cells, each a box that holds every shape of the scene turned to its tightest
//! bounding box, spaced by the clearance (and a micrometre, so that objects on
//! neighbouring cells never count as touching by rounding). A cell is free for object k
//! when its box comes within the clearance of no object but k; whatever shape is set down
//! there is then clear of every other object.
//!
//! When the planner finds no action that lowers J, [`make_room`] returns, in this order:
//! 1. **progress**: an object set down at a free cell of a region, if J drops (the cells
//!    are not all among the grasp planner's candidates: mixed shapes, and cells between
//!    its grids);
//! 2. **tidy**: an object that lies in a region but not on a cell of it, set down at a cell
//!    free for it (of its region or another one) where J does not rise (checked by
//!    re-solving J): J does not penalise it, and it frees the cells its old footprint
//!    blocked. Tidy moves that free a cell that a misplaced object can take go first.
//!
//! When neither exists and parking does not help either, [`overhang`] sets a misplaced
//! object down with only its reference point inside its region (J lowers).
//!
//! Termination: let V be the sum, over objects whose reference point lies in a region but
//! not on one of its cells (to [`SETTLE`]), of 1 + the number of that region's cells they block. A tidy
//! move lowers V by at least 1 and does not raise J; a progress move lowers J and does
//! not raise V (the object moved ends on a cell, and what other objects block depends
//! only on their own poses). Every other move of the planner lowers J by more than
//! `progress_eps(J)`. So (J, V) falls lexicographically at every step; V is a natural
//! number at most N (1 + cells per region), and J can only fall by that much finitely
//! often before it is at most 1e-9 (sorted), so the plan ends. (The buffer fallback, which
//! raises J, is argued in `planner::fallback`.)

use crate::cost::Cost;
use crate::math::{perp, unit, Point, Pose, Real, Vector};
use crate::obstacles::Obstacles;
use crate::placement::{
    bounded_extent, longest_edge_angle, max_cells, region_separations, tight_box_rotation, BufferGrid, PlacementOptions,
};
use crate::plan::Action;
use crate::polygon::ConvexPolygon;
use crate::reach::Reachability;
use crate::scene::Scene;

/// Extra spacing of the cells beyond the clearance (m): neighbouring footprints are then
/// clear by more than rounding.
const SLACK: Real = 1e-6;
/// The most objects a cell's box can touch that are looked for.
const MOST_BLOCKERS: usize = 32;
/// How far an object's footprint may lie from a cell's pose (every vertex within this of
/// the cell pose's vertices, m) and still count as on that cell. An arm sets objects down
/// to about a millimetre: a tidied object that settled a fraction of one off its cell
/// would otherwise count as askew again and be tidied back and forth for ever. Blockers
/// are found with such objects at their cells' poses, so placements keep at least the
/// clearance less this from them.
pub(crate) const SETTLE: Real = 1e-3;
/// Candidate tidy moves re-solved at most before giving up.
const MOST_TRIES: usize = 64;

/// A lattice of cells over one region.
struct Cells {
    /// The grid's angle: cell boxes are `w x h` along (unit(angle), its perpendicular).
    angle: Real,
    centres: Vec<Point>,
    /// Per cell, the objects (ascending) whose polygon comes within the clearance of its box.
    blockers: Vec<Vec<usize>>,
}

/// Per shape: its turn onto the grid's axes and the offset of its tight box's centre from
/// its reference point in the turned frame (u, v coordinates).
struct Fit {
    turn: Real,
    box_centre: (Real, Real),
}

/// The cell lattices of every region and where every shape sits in a cell.
pub(crate) struct Lattices {
    fits: Vec<Fit>,
    regions: Vec<Cells>,
    /// Per object, the (region, cell) it is on, to [`SETTLE`].
    on: Vec<Option<(usize, usize)>>,
}

impl Lattices {
    pub(crate) fn new(scene: &Scene, obstacles: &Obstacles, gap: Real) -> Lattices {
        let fits: Vec<Fit> = scene
            .shapes()
            .iter()
            .map(|s| {
                let turn = tight_box_rotation(s);
                let at = s.transformed(&Pose::new(0.0, 0.0, turn).isometry());
                let ((u0, u1), (v0, v1)) = (at.support(&Vector::x()), at.support(&Vector::y()));
                Fit { turn, box_centre: ((u0 + u1) / 2.0, (v0 + v1) / 2.0) }
            })
            .collect();
        let extent = |k: usize| {
            scene
                .shapes()
                .iter()
                .zip(&fits)
                .map(|(s, f)| {
                    let at = s.transformed(&Pose::new(0.0, 0.0, f.turn).isometry());
                    let (lo, hi) = at.support(&if k == 0 { Vector::x() } else { Vector::y() });
                    hi - lo
                })
                .fold(0.0, Real::max)
        };
        let (w, h) = (extent(0), extent(1));
        let regions: Vec<Cells> = (0..scene.regions().len())
            .map(|j| {
                let axis = longest_edge_angle(&scene.regions()[j].polygon);
                // Both orientations; the one with more cells (the first of equal ones).
                let a = cells(scene, j, axis, w, h, gap);
                let b = cells(scene, j, axis + std::f64::consts::FRAC_PI_2, w, h, gap);
                if b.centres.len() > a.centres.len() {
                    b
                } else {
                    a
                }
            })
            .collect();
        let mut lat = Lattices { fits, regions, on: Vec::new() };
        lat.on = (0..scene.objects().len()).map(|k| lat.settled_on(scene, k)).collect();
        // Objects a fraction of a millimetre off their cells block as if on them.
        let snapped;
        let obstacles =
            if lat.on.iter().enumerate().any(|(k, c)| c.is_some_and(|c| lat.pose_of(scene, k, c) != scene.pose(k))) {
                let mut at = scene.clone();
                for k in 0..scene.objects().len() {
                    if let Some(c) = lat.on[k] {
                        at.set_pose(k, lat.pose_of(scene, k, c));
                    }
                }
                snapped = Obstacles::new(&at);
                &snapped
            } else {
                obstacles
            };
        let boxed = ConvexPolygon::rectangle(w, h).expect("positive extents");
        for c in &mut lat.regions {
            c.blockers = c
                .centres
                .iter()
                .map(|p| obstacles.touching(&boxed, &Pose::new(p.x, p.y, c.angle), gap, MOST_BLOCKERS))
                .collect();
        }
        lat
    }

    /// Object `k` set down at `(region, cell)`.
    fn pose_of(&self, scene: &Scene, k: usize, (j, c): (usize, usize)) -> Pose {
        self.pose(scene.objects()[k].shape, j, c)
    }

    /// The cell of the region holding object `k`'s reference point whose pose its footprint
    /// lies within [`SETTLE`] of, if any.
    fn settled_on(&self, scene: &Scene, k: usize) -> Option<(usize, usize)> {
        let (o, at) = (&scene.objects()[k], scene.pose(k));
        let j = scene.region_of(&at.point())?;
        let shape = &scene.shapes()[o.shape];
        let here = shape.transformed(&at.isometry());
        let cells = &self.regions[j];
        (0..cells.centres.len())
            .find(|&c| {
                let cell = self.pose(o.shape, j, c);
                // Cheap test first: the reference points.
                (cell.point() - at.point()).norm() <= SETTLE && {
                    let there = shape.transformed(&cell.isometry());
                    here.vertices().iter().all(|v| there.vertices().iter().any(|w| (v - w).norm() <= SETTLE))
                }
            })
            .map(|c| (j, c))
    }

    /// Object shape `s` set down in cell `c` of region `j`.
    fn pose(&self, s: usize, j: usize, c: usize) -> Pose {
        let cells = &self.regions[j];
        let (u, v) = (unit(cells.angle), perp(&unit(cells.angle)));
        let f = &self.fits[s];
        let p = cells.centres[c] - u * f.box_centre.0 - v * f.box_centre.1;
        Pose::new(p.x, p.y, cells.angle + f.turn)
    }

    /// Whether cell `c` of region `j` is free for object `i` (its box touches no other).
    fn free_for(&self, j: usize, c: usize, i: usize) -> bool {
        self.regions[j].blockers[c].iter().all(|&b| b == i)
    }
}

/// A region's lattice before its cells are tested: the first cell's centre in (u, v)
/// coordinates, the spacing and the counts along u and v.
struct Grid {
    origin: (Real, Real),
    step: (Real, Real),
    count: (usize, usize),
}

/// The lattice of region `j` at `angle` for `w x h` boxes, centred in the region's extent.
fn grid(scene: &Scene, j: usize, angle: Real, w: Real, h: Real, gap: Real) -> Grid {
    let region = &scene.regions()[j].polygon;
    let (u, v) = (unit(angle), perp(&unit(angle)));
    let (mut su, mut sv) = (w + gap + SLACK, h + gap + SLACK);
    // Huge regions and tiny objects: clipped to the reach's square, then spread out, as the
    // placement grids are (spread cells are only further apart).
    let (u0, u1, v0, v1) = bounded_extent(scene, region.support(&u), region.support(&v), &u, &v, su * sv);
    let count = |lo: Real, hi: Real, size: Real, step: Real| {
        let span = hi - lo - gap - size;
        if span < 0.0 {
            0
        } else {
            (span / step).floor() as usize + 1
        }
    };
    let (mut nu, mut nv) = (count(u0, u1, w, su), count(v0, v1, h, sv));
    while (nu * nv) as Real > max_cells(scene) {
        let f = ((nu * nv) as Real / max_cells(scene)).sqrt().max(1.01);
        (su, sv) = (su * f, sv * f);
        (nu, nv) = (count(u0, u1, w, su), count(v0, v1, h, sv));
    }
    let (ou, ov) = ((u0 + u1 - (nu.max(1) - 1) as Real * su) / 2.0, (v0 + v1 - (nv.max(1) - 1) as Real * sv) / 2.0);
    Grid { origin: (ou, ov), step: (su, sv), count: (nu, nv) }
}

/// The cells of region `j` for a grid at `angle`: boxes wholly inside the region by half
/// the clearance, with reachable centres.
fn cells(scene: &Scene, j: usize, angle: Real, w: Real, h: Real, gap: Real) -> Cells {
    let region = &scene.regions()[j].polygon;
    let (u, v) = (unit(angle), perp(&unit(angle)));
    let g = grid(scene, j, angle, w, h, gap);
    let corners = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)];
    let mut centres = Vec::new();
    for a in 0..g.count.0 {
        for b in 0..g.count.1 {
            let c = Point::from(u * (g.origin.0 + a as Real * g.step.0) + v * (g.origin.1 + b as Real * g.step.1));
            let inside = corners.iter().all(|(x, y)| region.contains(&(c + u * (x * w) + v * (y * h)), -gap / 2.0));
            if inside && scene.reach().reach(&c) {
                centres.push(c);
            }
        }
    }
    Cells { angle, centres, blockers: Vec::new() }
}

/// Whether object `k` is on a cell (to [`SETTLE`]).
fn on_cell(lat: &Lattices, k: usize) -> bool {
    lat.on[k].is_some()
}

/// A move of the fallback: object `object` set down at `to`, leaving J = `cost_after`.
#[derive(Clone, Debug)]
pub(crate) struct RoomMove {
    pub object: usize,
    pub to: Pose,
    /// The region of `to`, `None` for a buffer location.
    pub region: Option<usize>,
    pub cost_after: Real,
}

/// A move of the fallback, before its outcome is known.
struct Move {
    object: usize,
    region: usize,
}

/// The fallback's move when no action lowers J (see the module's header): a progress
/// move if one exists, else a tidy move; `None` when neither exists. `spent` is what a move
/// costs from where the arm is (J_rate's denominator: transit or seconds).
pub(crate) fn make_room(
    scene: &Scene,
    cost: &Cost,
    spent: &dyn Fn(&Action) -> Real,
    gap: Real,
    parked: &[bool],
) -> Option<RoomMove> {
    let t = scene.regions().len();
    let n = scene.objects().len();
    if t == 0 || n == 0 || cost.total <= 0.0 {
        return None;
    }
    let obstacles = Obstacles::new(scene);
    let lat = Lattices::new(scene, &obstacles, gap);
    let delta = cost.move_deltas();
    let eps = crate::cost::progress_eps(cost.total);
    // The exact J after object i is set down at pose p: J + min_j' (dist(p, t_j') + delta).
    let after = |i: usize, p: &Pose| -> Real {
        let q = p.point();
        let v = (0..t)
            .map(|jj| scene.regions()[jj].polygon.distance(&q) + delta[i * t + jj])
            .fold(Real::INFINITY, Real::min);
        cost.total + v
    };
    let valid = |j: usize, p: &Pose| {
        let q = p.point();
        scene.reach().reach(&q) && scene.regions()[j].polygon.distance(&q) <= 0.0
    };
    let outcome =
        |m: &Move, to: Pose, cost_after: Real| RoomMove { object: m.object, to, region: Some(m.region), cost_after };

    // 1. Progress: the best J_rate of an object set down at a free cell, J dropping.
    let mut progress: Option<(Real, Move, Pose, Real)> = None;
    for j in 0..t {
        for c in 0..lat.regions[j].centres.len() {
            let blockers = &lat.regions[j].blockers[c];
            let candidates: Vec<usize> = if blockers.is_empty() { (0..n).collect() } else { blockers.clone() };
            if blockers.len() > 1 {
                continue;
            }
            for i in candidates {
                // A parked object only leaves its buffer for its own region.
                if parked[i] && cost.region[i] != j {
                    continue;
                }
                let pose = lat.pose(scene.objects()[i].shape, j, c);
                if !valid(j, &pose) {
                    continue;
                }
                let j_post = after(i, &pose);
                if j_post >= cost.total - eps {
                    continue;
                }
                let spent = spent(&Action::Grasp { object: i, from: scene.pose(i), to: pose });
                let rate = (cost.total - j_post) / spent.max(1e-12);
                if progress.as_ref().is_none_or(|b| rate > b.0) {
                    progress = Some((rate, Move { object: i, region: j }, pose, j_post));
                }
            }
        }
    }
    if let Some((_, m, pose, _)) = progress {
        let mut s = scene.clone();
        s.set_pose(m.object, pose);
        let j_post = crate::cost::cost(&s);
        if j_post < cost.total - eps {
            return Some(outcome(&m, pose, j_post));
        }
    }

    // 2. Tidy: objects in a region, not on its cells, to a cell free for them.
    let misplaced: Vec<usize> = (0..n).filter(|&i| cost.share(i) > 0.0).collect();
    // Whether a cell freed in region j can take some misplaced object with J dropping.
    let wanted = |j: usize, c: usize| {
        misplaced.iter().any(|&i| {
            let pose = lat.pose(scene.objects()[i].shape, j, c);
            valid(j, &pose) && after(i, &pose) < cost.total - eps
        })
    };
    let mut wanted_cache: std::collections::HashMap<(usize, usize), bool> = std::collections::HashMap::new();
    let mut wanted = |j: usize, c: usize| *wanted_cache.entry((j, c)).or_insert_with(|| wanted(j, c));
    // (enables a progress move, cells freed, cells blocked), what it spends, the move.
    type Tidy = ((bool, usize, usize), Real, Move, Pose);
    let mut tidy: Vec<Tidy> = Vec::new();
    for k in 0..n {
        let (o, o_pose) = (&scene.objects()[k], scene.pose(k));
        let Some(home) = scene.region_of(&o_pose.point()) else { continue };
        if on_cell(&lat, k) {
            continue;
        }
        let blocked: Vec<usize> =
            (0..lat.regions[home].centres.len()).filter(|&c| lat.regions[home].blockers[c].contains(&k)).collect();
        // Cells k alone blocks, which its move frees.
        let freed: Vec<usize> = blocked.iter().copied().filter(|&c| lat.regions[home].blockers[c] == [k]).collect();
        for j in 0..t {
            for c in (0..lat.regions[j].centres.len()).filter(|&c| lat.free_for(j, c, k)) {
                let pose = lat.pose(o.shape, j, c);
                if !valid(j, &pose) || after(k, &pose) > cost.total {
                    continue;
                }
                let frees = freed.iter().filter(|&&f| !(j == home && f == c)).count();
                let enables = freed.iter().any(|&f| !(j == home && f == c) && wanted(home, f));
                let spent = spent(&Action::Grasp { object: k, from: o_pose, to: pose });
                tidy.push(((enables, frees, blocked.len()), spent, Move { object: k, region: j }, pose));
            }
        }
    }
    // Enabling first, then the most cells freed, the most blocked, the least spent.
    tidy.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.total_cmp(&b.1)));
    for (_, _, m, pose) in tidy.into_iter().take(MOST_TRIES) {
        let mut s = scene.clone();
        s.set_pose(m.object, pose);
        // Re-solved, so that J not rising is exact, not a prediction.
        let j_post = crate::cost::cost(&s);
        if j_post <= cost.total {
            return Some(outcome(&m, pose, j_post));
        }
    }
    None
}

/// Positions of the overhang search at most per object, and free ones kept for the best.
const OVERHANG_FREE: usize = 16;

/// The last resort when neither a progress nor a tidy move nor parking helps (issue 15):
/// a misplaced object set down with its reference point inside its assigned region (by
/// [`SLACK`]) and its footprint clear of every other object by the clearance, but not
/// wholly inside the region. J counts reference points, so a region narrower than an
/// object, or too full for the lattice's uniform cells, can still take it; the grasp
/// grids and the lattice never place it there. (A departure: the paper's sample points
/// are footprints in the region.) Tried first, the object's own pose moved just inside;
/// then a fine grid of positions over the region, 8 turns each; the best J_rate among the
/// first free ones. J drops by the object's share (its assignment stays feasible), so the
/// termination argument of the module's header holds: J falls.
pub(crate) fn overhang(scene: &Scene, cost: &Cost, spent: &dyn Fn(&Action) -> Real, gap: Real) -> Option<RoomMove> {
    let n = scene.objects().len();
    if scene.regions().is_empty() || n == 0 || cost.total <= 0.0 {
        return None;
    }
    let obstacles = Obstacles::new(scene);
    let eps = crate::cost::progress_eps(cost.total);
    let mut best: Option<(Real, RoomMove)> = None;
    for i in (0..n).filter(|&i| cost.share(i) > 0.0) {
        let j = cost.region[i];
        let region = &scene.regions()[j].polygon;
        let shape = &scene.shapes()[scene.objects()[i].shape];
        let at = scene.pose(i);
        let free = |p: &Pose| {
            region.contains(&p.point(), -SLACK)
                && crate::placement::fits(scene, &obstacles, shape, p, gap).is_some_and(|b| b.is_none_or(|b| b == i))
        };
        let (closest, _, _) = region.closest_point(&at.point());
        let centroid =
            region.vertices().iter().fold(Vector::zeros(), |a, v| a + v.coords) / region.vertices().len() as Real;
        let inward = (Point::from(centroid) - closest).try_normalize(0.0).unwrap_or_else(Vector::zeros);
        let nudged = closest + inward * (2.0 * SLACK);
        let nudge = Pose::new(nudged.x, nudged.y, at.theta);
        let mut found: Vec<Pose> = Vec::new();
        if free(&nudge) {
            found.push(nudge);
        } else {
            let width = shape.support(&Vector::x()).1 - shape.support(&Vector::x()).0;
            let height = shape.support(&Vector::y()).1 - shape.support(&Vector::y()).0;
            let (lo, step, nx, ny) = crate::placement::fine_grid(scene, region, (width.min(height) / 4.0).max(1e-3));
            'grid: for a in 0..=nx {
                for b in 0..=ny {
                    for k in 0..8 {
                        let theta = at.theta + k as Real * std::f64::consts::PI / 8.0;
                        let pose = Pose::new(lo.x + a as Real * step, lo.y + b as Real * step, theta);
                        if free(&pose) {
                            found.push(pose);
                            if found.len() >= OVERHANG_FREE {
                                break 'grid;
                            }
                            break;
                        }
                    }
                }
            }
        }
        for to in found {
            let mut s = scene.clone();
            s.set_pose(i, to);
            let j_post = crate::cost::cost(&s);
            if j_post >= cost.total - eps {
                continue;
            }
            let rate = (cost.total - j_post) / spent(&Action::Grasp { object: i, from: at, to }).max(1e-12);
            if best.as_ref().is_none_or(|b| rate > b.0) {
                best = Some((rate, RoomMove { object: i, to, region: Some(j), cost_after: j_post }));
            }
        }
    }
    best.map(|b| b.1)
}

/// V of the module's header: over objects whose reference point lies in a region but not
/// on one of its cells, 1 + the number of that region's cells they block.
pub(crate) fn potential(scene: &Scene, gap: Real) -> usize {
    let obstacles = Obstacles::new(scene);
    let lat = Lattices::new(scene, &obstacles, gap);
    (0..scene.objects().len())
        .filter_map(|k| {
            let j = scene.region_of(&scene.pose(k).point())?;
            if on_cell(&lat, k) {
                return None;
            }
            Some(1 + lat.regions[j].blockers.iter().filter(|b| b.contains(&k)).count())
        })
        .sum()
}

/// Which objects are parked: set down by the buffer fallback at a buffer sample pose
/// ([`BufferGrid`], which depends on the regions and the shape only, so the answer needs
/// no memory of the plan).
pub(crate) fn parked(scene: &Scene, opts: &PlacementOptions) -> Vec<bool> {
    let sep = region_separations(scene);
    let mut grids: Vec<Option<Option<BufferGrid>>> = (0..scene.shapes().len()).map(|_| None).collect();
    scene
        .objects()
        .iter()
        .zip(scene.poses())
        .map(|(o, o_pose)| {
            // Buffer poses lie outside every region: most objects are answered here.
            if scene.region_of(&o_pose.point()).is_some() {
                return false;
            }
            let grid = grids[o.shape]
                .get_or_insert_with(|| BufferGrid::with_sep(scene, &scene.shapes()[o.shape], opts, sep.clone()));
            grid.as_ref().is_some_and(|g| g.holds(o_pose))
        })
        .collect()
}

/// Buffers kept per object to park, nearest to its assigned region and nearest to itself.
const PARK_SPOTS: usize = 2;
/// Objects tried for parking at most.
const PARK_OBJECTS: usize = 6;

/// The buffer fallback (appendix): objects to lift out of a region onto a free buffer
/// location, best first. Every buffer sample point counts as a buffer whether or not it
/// meets the strict condition, with its distances treated as 0 (the appendix's
/// "pretend"): the MILP's value of parking object i is then `min_j delta_i(j)`, so the
/// misplaced objects lying in a region (a cyclic dependency, case III-B) come first, by
/// that value; then objects lying askew in a region, most cells blocked first (a region
/// jammed so that no cell is free for any of them). The caller plays each out before it
/// takes one, because parking raises the true J.
pub(crate) fn park_candidates(scene: &Scene, cost: &Cost, opts: &PlacementOptions) -> Vec<(usize, Pose)> {
    let t = scene.regions().len();
    let n = scene.objects().len();
    if t == 0 || n == 0 {
        return Vec::new();
    }
    let gap = opts.clearance;
    let obstacles = Obstacles::new(scene);
    let lat = Lattices::new(scene, &obstacles, gap);
    let delta = cost.move_deltas();
    let value = |i: usize| delta[i * t..(i + 1) * t].iter().copied().fold(Real::INFINITY, Real::min);
    let inside: Vec<(usize, usize)> =
        (0..n).filter_map(|i| scene.region_of(&scene.pose(i).point()).map(|j| (i, j))).collect();
    let mut cycle: Vec<usize> = inside.iter().filter(|(i, _)| cost.share(*i) > 0.0).map(|&(i, _)| i).collect();
    cycle.sort_by(|&a, &b| value(a).total_cmp(&value(b)).then(a.cmp(&b)));
    let mut askew: Vec<(usize, usize)> = inside
        .iter()
        .filter(|&&(i, _)| cost.share(i) <= 0.0 && !on_cell(&lat, i))
        .map(|&(i, j)| (lat.regions[j].blockers.iter().filter(|b| b.contains(&i)).count(), i))
        .collect();
    askew.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    let objects = cycle.into_iter().chain(askew.into_iter().map(|(_, i)| i)).take(PARK_OBJECTS);
    let sep = region_separations(scene);
    let mut out = Vec::new();
    for i in objects {
        let o = &scene.objects()[i];
        let shape = &scene.shapes()[o.shape];
        let Some(grid) = BufferGrid::with_sep(scene, shape, opts, sep.clone()) else { continue };
        let target = &scene.regions()[cost.region[i]].polygon;
        let spots: Vec<Pose> =
            grid.poses().filter(|p| scene.region_of(&p.point()).is_none() && scene.reach().reach(&p.point())).collect();
        let mut kept: Vec<Pose> = Vec::new();
        let key_region = |p: &Pose| target.distance(&p.point());
        let key_self = |p: &Pose| (p.point() - scene.pose(i).point()).norm();
        for key in [&key_region as &dyn Fn(&Pose) -> Real, &key_self] {
            let mut order: Vec<&Pose> = spots.iter().collect();
            order.sort_by(|a, b| key(a).total_cmp(&key(b)));
            let mut found = 0;
            for p in order {
                if found >= PARK_SPOTS {
                    break;
                }
                let free =
                    crate::placement::fits(scene, &obstacles, shape, p, gap).is_some_and(|b| b.is_none_or(|b| b == i));
                if free {
                    found += 1;
                    if !kept.contains(p) {
                        kept.push(*p);
                    }
                }
            }
        }
        out.extend(kept.into_iter().map(|p| (i, p)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression (issue 15): a region far larger than its objects gets a bounded lattice
    /// (it was capped at 4096 cells per axis, 16.7 million in all), clipped to the reach so
    /// that the reachable part keeps cells.
    #[test]
    fn huge_regions_get_bounded_lattices() {
        let s = crate::scene::boxes_scene(
            0.005,
            &[[0.0, 1.5, 0.0]],
            vec![[-20.0, 1.0], [20.0, 1.0], [20.0, 40.0], [-20.0, 40.0]],
            [0.1, 2.0],
        );
        let g = grid(&s, 0, 0.0, 0.005, 0.005, 0.002);
        assert!((g.count.0 * g.count.1) as Real <= max_cells(&s), "{:?} cells", g.count);
        let c = cells(&s, 0, 0.0, 0.005, 0.005, 0.002);
        assert!(c.centres.len() > 1000, "only {} reachable cells", c.centres.len());
        // An ordinary region keeps its lattice: 19 x 9 cells of 5 cm cubes.
        let s = crate::scene::boxes_scene(
            0.05,
            &[[0.0, 1.5, 0.0]],
            vec![[-0.5, 1.0], [0.5, 1.0], [0.5, 1.5], [-0.5, 1.5]],
            [0.1, 2.0],
        );
        assert_eq!(grid(&s, 0, 0.0, 0.05, 0.05, 0.002).count, (19, 9));
    }

    /// Regression (issue 15): an object wider than its region (J counts reference points)
    /// is set down with its reference point inside and its footprint overhanging; no grasp
    /// grid, lattice cell or buffer took it before, and grasp-only planning was stuck.
    #[test]
    fn an_object_wider_than_its_region_overhangs_it() {
        let region = vec![[-0.25, 1.0], [0.25, 1.0], [0.25, 1.04], [-0.25, 1.04]];
        let s = crate::scene::boxes_scene(0.05, &[[0.0, 1.3, 0.3]], region.clone(), [0.1, 2.0]);
        let opts = crate::options::PlanOptions { grasp_only: true, record_time: false, ..Default::default() };
        let plan = crate::planner::plan(&s, &opts, &crate::simulate::KinematicModel);
        assert!(plan.solved(), "{:?}", plan.status);
        crate::fuzz::check(&s, &opts, &plan, false).unwrap();
        let mut end = s.clone();
        end.set_poses(&plan.steps.last().unwrap().state);
        let inside = end.regions()[0].polygon.contains_polygon(&end.placed(0), 0.0);
        assert!(!inside && end.regions()[0].polygon.contains(&end.pose(0).point(), 0.0));
    }

    /// Regression (issue 12): an object set down on a cell that settled a fraction of a
    /// millimetre off it (an arm in a 3D world) is on that cell: it adds nothing to V and is
    /// not tidied (it was, back and forth between two cells, for 1000 grasps); one that lies
    /// further off, or turned, still counts.
    #[test]
    fn an_object_settled_near_its_cell_is_on_it() {
        let region = vec![[-0.5, 1.0], [0.5, 1.0], [0.5, 1.5], [-0.5, 1.5]];
        let mut s = crate::scene::boxes_scene(0.05, &[[0.0, 1.2, 0.0]], region, [0.1, 2.0]);
        let lat = Lattices::new(&s, &Obstacles::new(&s), 0.002);
        let exact = lat.pose(0, 0, 3);
        let at = |s: &mut Scene, dx: Real, turn: Real| {
            s.set_pose(0, Pose::new(exact.x + dx, exact.y, exact.theta + turn));
            potential(s, 0.002)
        };
        assert_eq!(at(&mut s, 0.0, 0.0), 0);
        assert_eq!(at(&mut s, 0.4e-3, 0.0), 0, "0.4 mm off its cell");
        assert_eq!(at(&mut s, 0.0, std::f64::consts::FRAC_PI_2), 0, "a quarter turn of a square");
        assert!(at(&mut s, 3e-3, 0.0) > 0, "3 mm off its cell");
        assert!(at(&mut s, 0.0, 0.1) > 0, "turned by 0.1 rad");
    }
}

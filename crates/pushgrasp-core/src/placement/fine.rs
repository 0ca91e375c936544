//! Where a region's grids hold no room free for everyone: the fine search (positions a
//! fraction of the object's width apart, several orientations each), then the region's own
//! best fit; and the fine grid, its poses and the scan they share with the overhang move.

use super::candidates::{PlacementOptions, Placements};
use super::footprint::{fits, Inset};
use super::lattice::max_cells;
use crate::math::{perp, Point, Pose, Real, Vector};
use crate::obstacles::Obstacles;
use crate::polygon::ConvexPolygon;
use crate::reach::Reachability;
use crate::scene::State;

/// Orientations per position of the fine searches (the fine search, the best fit and the
/// overhang): every eighth of a half turn, 22.5 degrees apart. A box, the commonest shape,
/// repeats after a half turn, and at this spacing a turned box's footprint differs from
/// the nearest one tried by at most 11.25 degrees.
pub(crate) const TURNS: usize = 8;

/// The fine searches' orientations, [`TURNS`] of them from `theta0`.
pub(crate) fn turns(theta0: Real) -> impl Iterator<Item = Real> {
    (0..TURNS).map(move |k| theta0 + k as Real * std::f64::consts::PI / TURNS as Real)
}

/// A [`fine_grid`]'s poses in the fine searches' order, each with its position's number:
/// positions `lo + (a, b) step` (`a` outer), at each its [`turns`] from `theta0`.
pub(crate) fn grid_poses(
    (lo, step, nx, ny): (Point, Real, i64, i64),
    theta0: Real,
) -> impl Iterator<Item = (usize, Pose)> {
    (0..=nx).flat_map(move |a| {
        (0..=ny).flat_map(move |b| {
            let position = (a * (ny + 1) + b) as usize;
            turns(theta0)
                .map(move |theta| (position, Pose::new(lo.x + a as Real * step, lo.y + b as Real * step, theta)))
        })
    })
}

/// The scan of the fine searches (the fine search over its cached list, the overhang over
/// [`grid_poses`]): `poses` in order, grouped by position number, each pose shown to
/// `counts`; the first pose it counts ends its position's poses, and the scan ends once
/// `most` were counted.
pub(crate) fn scan(poses: impl IntoIterator<Item = (usize, Pose)>, most: usize, mut counts: impl FnMut(Pose) -> bool) {
    let mut counted = 0;
    let mut done = None;
    for (position, pose) in poses {
        if done == Some(position) {
            continue;
        }
        if counts(pose) {
            counted += 1;
            if counted >= most {
                return;
            }
            done = Some(position);
        }
    }
}

/// Positions of the fine search at most, as a multiple of `max_cells`: more than a grid's,
/// since it only runs where the grids found no room.
pub(crate) const FINE_CELLS: Real = 16.0;

/// The fine search's positions `lo + (a, b) step`, `0 <= a <= nx`, `0 <= b <= ny`, over the
/// region's bounding box; beyond `FINE_CELLS` grids' worth (a huge region, a tiny object)
/// the box is first clipped to the reach's bounding square, then the step widened to fit.
pub(crate) fn fine_grid(scene: &State, region: &ConvexPolygon, step: Real) -> (Point, Real, i64, i64) {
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

/// Where the grids and the fine search found no room free for everyone (a region hardly
/// larger than the object, as a rearrangement's goal): the region's own fit, the pose of
/// most clearance from the border (per orientation of the fine search, the best kept),
/// set down with that clearance to its neighbours too when it is below the options' (down
/// to touching: the contract lets objects touch).
pub(crate) fn best_fit(
    scene: &State,
    obstacles: &Obstacles,
    shape: &ConvexPolygon,
    j: usize,
    theta0: Real,
    opts: &PlacementOptions,
    out: &mut Placements,
) {
    let region = &scene.regions()[j].polygon;
    // The region and the shape alone decide the fit: once per problem (`scene_cache.rs`).
    let fit = || {
        turns(theta0)
            .filter_map(|theta| {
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

/// Positions per axis of [`tight_fit`]'s grid.
pub(crate) const TIGHT_STEPS: usize = 12;

/// The dependency layer's last look for room in a tight region before it spends a buffer
/// move (`rearrange.rs`): a region hardly larger than its object gives the fine search,
/// a quarter of the object's width apart, one position or none, and an object reaching in
/// from beside blocks it. Here, per orientation of the fine search, the centres that keep
/// the footprint inside region `j` by half the clearance, on a `TIGHT_STEPS` square grid
/// over their bounding box; of those free for `object`, the one nearest the box's middle
/// (the turns in order, positions in grid order on ties). `in_way` are the objects
/// reaching into the region: an orientation is skipped without a query when one of them
/// comes nearer the box's middle than the footprint's inradius less the box's half
/// diagonal (it then lies under the footprint wherever it is centred).
pub(crate) fn tight_fit(
    scene: &State,
    obstacles: &Obstacles,
    shape: &ConvexPolygon,
    j: usize,
    object: usize,
    in_way: &[usize],
    opts: &PlacementOptions,
) -> Option<Pose> {
    let region = &scene.regions()[j].polygon;
    let gap = opts.clearance;
    let (rlo, rhi) = region.aabb();
    let v = shape.vertices();
    // The largest disc about the reference point inside the shape (convex, holding it).
    let inradius = (0..v.len())
        .map(|k| {
            let e = v[(k + 1) % v.len()] - v[k];
            crate::math::cross(&e, &(-v[k].coords)) / e.norm()
        })
        .fold(Real::INFINITY, Real::min)
        .max(0.0);
    let blockers: Vec<ConvexPolygon> = in_way.iter().map(|&k| scene.placed(k)).collect();
    let mut best: Option<(Real, Pose)> = None;
    for theta in turns(0.0) {
        let footprint = shape.transformed(&Pose::new(0.0, 0.0, theta).isometry());
        let inset = Inset::new(region, &footprint, gap / 2.0);
        let (flo, fhi) = footprint.aabb();
        let (lo, hi) = (rlo - flo.coords, rhi - fhi.coords);
        if lo.x > hi.x || lo.y > hi.y {
            continue;
        }
        let mid = nalgebra::center(&lo, &hi);
        let covered = inradius - (hi - lo).norm() / 2.0;
        if blockers.iter().any(|b| b.distance(&mid) < covered) {
            continue;
        }
        let steps = TIGHT_STEPS as Real - 1.0;
        for a in 0..TIGHT_STEPS {
            for b in 0..TIGHT_STEPS {
                let c = Point::new(lo.x + (hi.x - lo.x) * a as Real / steps, lo.y + (hi.y - lo.y) * b as Real / steps);
                let d = (c - mid).norm();
                if best.as_ref().is_some_and(|(bd, _)| d >= *bd) || !inset.holds(&c.coords) {
                    continue;
                }
                let pose = Pose::new(c.x, c.y, theta);
                if super::footprint::fits_for(scene, obstacles, shape, &pose, gap, object) {
                    best = Some((d, pose));
                }
            }
        }
    }
    best.map(|(_, pose)| pose)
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
pub(crate) fn fine_search(
    scene: &State,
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
    // problem (`scene_cache.rs`), each with its position's number, in `grid_poses`' order.
    let inside = || {
        let grid = fine_grid(scene, region, (width * opts.fine_step).max(1e-3));
        grid_poses(grid, theta0)
            .filter(|(_, pose)| {
                v.iter().all(|q| region.contains(&pose.apply(q), -gap / 2.0)) && region.contains(&pose.point(), 0.0)
            })
            .collect::<Vec<_>>()
    };
    let list = match scene.shape_index(shape) {
        Some(s) => scene.cache().positions(j, s, gap, opts.fine_step, inside),
        None => std::sync::Arc::new(inside()),
    };
    // One orientation free for everyone per position is enough; blocked ones are kept too.
    scan(list.iter().copied(), opts.max_fine, |pose| {
        let Some(blocker) = fits(scene, obstacles, shape, &pose, gap) else { return false };
        out.push(pose, Some(j), blocker);
        blocker.is_none()
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One 5 mm object and one region; the reach is an annulus of radius 2 m about (0, 0).
    fn scene(polygon: Vec<[Real; 2]>) -> State {
        crate::scene::boxes_scene(0.005, &[[0.0, 0.5, 0.0]], polygon, [0.1, 2.0])
    }

    /// The scan's rule on a sequence: the first pose counted ends its position (the rest of
    /// position 1 and 3 is not shown), and the scan ends at `most` counted (position 4 is
    /// never shown). A pose is counted when its x is odd.
    #[test]
    fn scan_ends_a_position_at_its_first_count_and_stops_at_most() {
        let poses = [(0, 0.0), (0, 2.0), (1, 4.0), (1, 5.0), (1, 7.0), (2, 8.0), (3, 9.0), (3, 11.0), (4, 13.0)];
        let mut shown = Vec::new();
        scan(poses.map(|(k, x)| (k, Pose::new(x, 0.0, 0.0))), 2, |p| {
            shown.push(p.x);
            p.x as i64 % 2 == 1
        });
        assert_eq!(shown, [0.0, 2.0, 4.0, 5.0, 8.0, 9.0]);
    }

    /// `grid_poses` numbers positions as the scan's grid order: `a` outer, `b` inner,
    /// [`TURNS`] poses each from `theta0`.
    #[test]
    fn grid_poses_number_positions_in_order() {
        let poses: Vec<(usize, Pose)> = grid_poses((Point::new(1.0, 2.0), 0.5, 1, 2), 0.25).collect();
        assert_eq!(poses.len(), 2 * 3 * TURNS);
        for (k, &(position, pose)) in poses.iter().enumerate() {
            let (a, b) = (position / 3, position % 3);
            assert_eq!(position, k / TURNS);
            assert_eq!((pose.x, pose.y), (1.0 + 0.5 * a as Real, 2.0 + 0.5 * b as Real), "{k}");
            assert_eq!(pose.theta, 0.25 + (k % TURNS) as Real * std::f64::consts::PI / TURNS as Real);
        }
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
}

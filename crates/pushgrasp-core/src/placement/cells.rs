//! Every region's lattice of cells for the fallback when no action lowers J (issue 15;
//! [`super::make_room`]).
//!
//! In a crowded region the free space is there but fragmented by objects lying askew, so
//! no footprint of the candidate grids is free. Every region is then tiled by one lattice
//! of cells, each a box that holds every shape of the scene turned to its tightest
//! bounding box, spaced by the clearance (and a micrometre, so that objects on
//! neighbouring cells never count as touching by rounding). A cell is free for object k
//! when its box comes within the clearance of no object but k; whatever shape is set down
//! there is then clear of every other object.

use super::lattice::{bounded_extent, longest_edge_angle, max_cells, tight_box_rotation, Lattice};
use crate::math::{perp, unit, Point, Pose, Real, Vector};
use crate::obstacles::Obstacles;
use crate::polygon::ConvexPolygon;
use crate::reach::Reachability;
use crate::scene::State;

/// Extra spacing of the cells beyond the clearance (m): neighbouring footprints are then
/// clear by more than rounding.
pub(crate) const SLACK: Real = 1e-6;
/// The most objects a cell's box can touch that are looked for.
const MOST_BLOCKERS: usize = 32;
/// How far an object's footprint may lie from a cell's pose (every vertex within this of
/// the cell pose's vertices, m) and still count as on that cell. An arm sets objects down
/// to about a millimetre: a tidied object that settled a fraction of one off its cell
/// would otherwise count as askew again and be tidied back and forth for ever. Blockers
/// are found with such objects at their cells' poses, so placements keep at least the
/// clearance less this from them.
pub(crate) const SETTLE: Real = 1e-3;

/// A lattice of cells over one region.
pub(crate) struct RegionCells {
    /// The grid's angle: cell boxes are `w x h` along (unit(angle), its perpendicular).
    angle: Real,
    /// The cells' centres.
    pub centres: Vec<Point>,
    /// Per cell, the objects (ascending) whose polygon comes within the clearance of its box.
    pub blockers: Vec<Vec<usize>>,
}

/// Per shape: its turn onto the grid's axes and the offset of its tight box's centre from
/// its reference point in the turned frame (u, v coordinates).
struct Fit {
    turn: Real,
    box_centre: (Real, Real),
}

/// The cell lattices of every region and where every shape sits in a cell.
pub(crate) struct Cells {
    fits: Vec<Fit>,
    /// Per region, its cells.
    pub regions: Vec<RegionCells>,
    /// Per object, the (region, cell) it is on, to [`SETTLE`].
    on: Vec<Option<(usize, usize)>>,
}

impl Cells {
    pub(crate) fn new(scene: &State, obstacles: &Obstacles, gap: Real) -> Cells {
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
        let regions: Vec<RegionCells> = (0..scene.regions().len())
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
        let mut lat = Cells { fits, regions, on: Vec::new() };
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
    fn pose_of(&self, scene: &State, k: usize, (j, c): (usize, usize)) -> Pose {
        self.pose(scene.objects()[k].shape, j, c)
    }

    /// The cell of the region holding object `k`'s reference point whose pose its footprint
    /// lies within [`SETTLE`] of, if any.
    fn settled_on(&self, scene: &State, k: usize) -> Option<(usize, usize)> {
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
    pub(crate) fn pose(&self, s: usize, j: usize, c: usize) -> Pose {
        let cells = &self.regions[j];
        let (u, v) = (unit(cells.angle), perp(&unit(cells.angle)));
        let f = &self.fits[s];
        let p = cells.centres[c] - u * f.box_centre.0 - v * f.box_centre.1;
        Pose::new(p.x, p.y, cells.angle + f.turn)
    }

    /// Whether cell `c` of region `j` is free for object `i` (its box touches no other).
    pub(crate) fn free_for(&self, j: usize, c: usize, i: usize) -> bool {
        self.regions[j].blockers[c].iter().all(|&b| b == i)
    }
}

/// The lattice of region `j` at `angle` for `w x h` boxes, centred in the region's extent,
/// before its cells are tested.
fn grid(scene: &State, j: usize, angle: Real, w: Real, h: Real, gap: Real) -> Lattice {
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
    Lattice { u, v, origin: (ou, ov), shift: 0.0, step: (su, sv), count: (nu, nv) }
}

/// The cells of region `j` for a grid at `angle`: boxes wholly inside the region by half
/// the clearance, with reachable centres.
fn cells(scene: &State, j: usize, angle: Real, w: Real, h: Real, gap: Real) -> RegionCells {
    let region = &scene.regions()[j].polygon;
    let (u, v) = (unit(angle), perp(&unit(angle)));
    let g = grid(scene, j, angle, w, h, gap);
    let corners = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)];
    let mut centres = Vec::new();
    for a in 0..g.count.0 {
        for b in 0..g.count.1 {
            let c = Point::from(g.centre(a, b));
            let inside = corners.iter().all(|(x, y)| region.contains(&(c + u * (x * w) + v * (y * h)), -gap / 2.0));
            if inside && scene.reach().reach(&c) {
                centres.push(c);
            }
        }
    }
    RegionCells { angle, centres, blockers: Vec::new() }
}

/// Whether object `k` is on a cell (to [`SETTLE`]).
pub(crate) fn on_cell(lat: &Cells, k: usize) -> bool {
    lat.on[k].is_some()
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

    /// Regression (issue 12): an object set down on a cell that settled a fraction of a
    /// millimetre off it (an arm in a 3D world) is on that cell: it adds nothing to V and is
    /// not tidied (it was, back and forth between two cells, for 1000 grasps); one that lies
    /// further off, or turned, still counts.
    #[test]
    fn an_object_settled_near_its_cell_is_on_it() {
        let region = vec![[-0.5, 1.0], [0.5, 1.0], [0.5, 1.5], [-0.5, 1.5]];
        let mut s = crate::scene::boxes_scene(0.05, &[[0.0, 1.2, 0.0]], region, [0.1, 2.0]);
        let lat = Cells::new(&s, &Obstacles::new(&s), 0.002);
        let exact = lat.pose(0, 0, 3);
        let at = |s: &mut State, dx: Real, turn: Real| {
            s.set_pose(0, Pose::new(exact.x + dx, exact.y, exact.theta + turn));
            super::super::potential(s, 0.002)
        };
        assert_eq!(at(&mut s, 0.0, 0.0), 0);
        assert_eq!(at(&mut s, 0.4e-3, 0.0), 0, "0.4 mm off its cell");
        assert_eq!(at(&mut s, 0.0, std::f64::consts::FRAC_PI_2), 0, "a quarter turn of a square");
        assert!(at(&mut s, 3e-3, 0.0) > 0, "3 mm off its cell");
        assert!(at(&mut s, 0.0, 0.1) > 0, "turned by 0.1 rad");
    }
}

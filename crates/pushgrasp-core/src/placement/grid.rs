//! A region's grids of placements (note 7): aligned with its longest edge, spaced by the
//! object's own turned extents and the clearance, a second grid midway between the first
//! one's cells, both turned by 90 degrees; where they hold no room free for everyone, the
//! fine search and then the region's own best fit ([`super::fine`]).

use super::candidates::{PlacementOptions, Placements};
use super::fine::{best_fit, fine_search};
use super::footprint::{usable, Inset, BLOCKERS_SEEN};
use super::lattice::{bounded_extent, longest_edge_angle, max_cells, tight_box_rotation, Lattice};
use crate::math::{perp, unit, Pose, Real};
use crate::obstacles::Obstacles;
use crate::polygon::ConvexPolygon;
use crate::reach::Reachability;
use crate::scene::State;

/// Free placements of `shape` inside region `j`.
pub(crate) fn region_candidates(
    scene: &State,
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
            let lattice = Lattice { u, v, origin: (off_u, off_v), shift, step: (step_u, step_v), count: (na, nb) };
            let near = lattice.near_objects(obstacles, shape.bounding_radius(), gap);
            for a in 0..na {
                for b in 0..nb {
                    let c = lattice.centre(a, b);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::placement::lattice::MIN_GRID_CELLS;

    /// One 5 mm object and one region; the reach is an annulus of radius 2 m about (0, 0).
    fn scene(polygon: Vec<[Real; 2]>) -> State {
        crate::scene::boxes_scene(0.005, &[[0.0, 0.5, 0.0]], polygon, [0.1, 2.0])
    }

    fn grid(scene: &State) -> Placements {
        let mut out = Placements::default();
        region_candidates(scene, &Obstacles::new(scene), &scene.shapes()[0], 0, &PlacementOptions::default(), &mut out);
        out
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

    /// A long thin region: the thin axis keeps its cells, the long one is clipped.
    #[test]
    fn long_thin_regions_get_bounded_grids() {
        let out = grid(&scene(vec![[-1e4, 1.0], [1e4, 1.0], [1e4, 1.012], [-1e4, 1.012]]));
        assert!(!out.is_empty() && out.len() <= 4 * MIN_GRID_CELLS, "{} candidates", out.len());
    }
}

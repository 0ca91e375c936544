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
//! The family, one file a concept: `candidates.rs` the candidate set and its options;
//! `lattice.rs` the one lattice type and how regions and shapes turn onto it;
//! `footprint.rs` whether one footprint may be set down; `grid.rs` a region's grids;
//! `fine.rs` the fine search and best fit where the grids have no room; `buffer.rs` buffer
//! locations; and the fallback when no action lowers J: `cells.rs` every region's cell
//! lattice, `make_room.rs` its progress and tidy moves, `park.rs` the buffer fallback,
//! `overhang.rs` the last resort, `fine_overhang.rs` the same finer (border, full turn,
//! clearance down to touching), `shift.rs` the two-move (an object in place shifted so
//! that a misplaced one fits), `repack.rs` the repack (a tight region's objects moved onto
//! a packing with room for a misplaced one), `caps.rs` the caps on their searches.
//!
//! Public for [`PlacementOptions`] (part of `GraspOptions`) and the grasp planner's
//! brute-force twin (`tests/grasp.rs`).

mod buffer;
mod candidates;
mod caps;
mod cells;
mod fine;
mod fine_overhang;
mod footprint;
mod grid;
mod lattice;
mod make_room;
mod overhang;
mod park;
mod repack;
mod repack_grid;
mod shift;

use crate::obstacles::Obstacles;
use crate::polygon::ConvexPolygon;
use crate::scene::State;
use buffer::buffer_candidates;
use grid::region_candidates;

pub(crate) use buffer::free_buffers;
pub use candidates::{PlacementOptions, Placements};
#[cfg(test)]
pub(crate) use caps::cycle_row;
pub(crate) use caps::FallbackCaps;
pub(crate) use fine::tight_fit;
pub(crate) use fine_overhang::overhang_fine;
pub(crate) use make_room::{make_room, potential, RoomMove};
pub(crate) use overhang::overhang;
pub(crate) use park::{park_candidates, parked};
pub(crate) use repack::repack_move;
pub(crate) use shift::shift_candidates;

/// Every candidate for `shape`: each region's, then buffer locations, which only matter
/// when some region has no room that is free for every object (appendix, case III-B).
pub fn placements(scene: &State, obstacles: &Obstacles, shape: &ConvexPolygon, opts: &PlacementOptions) -> Placements {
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
}

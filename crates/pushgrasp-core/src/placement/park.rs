//! The buffer fallback (appendix): which objects are parked, and where to park one when
//! full regions hold each other's objects.

use super::buffer::{region_separations, BufferGrid};
use super::candidates::PlacementOptions;
use super::caps::FallbackCaps;
use super::cells::{on_cell, Cells};
use super::footprint::fits_for;
use crate::cost::Cost;
use crate::math::{Pose, Real};
use crate::obstacles::Obstacles;
use crate::reach::Reachability;
use crate::scene::State;

/// Which objects are parked: set down by the buffer fallback at a buffer sample pose
/// ([`BufferGrid`], which depends on the regions and the shape only, so the answer needs
/// no memory of the plan).
pub(crate) fn parked(scene: &State, opts: &PlacementOptions) -> Vec<bool> {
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

/// The buffer fallback (appendix): objects to lift out of a region onto a free buffer
/// location, best first. Every buffer sample point counts as a buffer whether or not it
/// meets the strict condition, with its distances treated as 0 (the appendix's
/// "pretend"): the MILP's value of parking object i is then `min_j delta_i(j)`, so the
/// misplaced objects lying in a region (a cyclic dependency, case III-B) come first, by
/// that value; then objects lying askew in a region, most cells blocked first (a region
/// jammed so that no cell is free for any of them). The caller plays each out before it
/// takes one, because parking raises the true J. At most `caps.park_objects` objects,
/// each with up to `caps.park_spots` spots by each of two orders.
pub(crate) fn park_candidates(
    scene: &State,
    cost: &Cost,
    opts: &PlacementOptions,
    caps: &FallbackCaps,
) -> Vec<(usize, Pose)> {
    let t = scene.regions().len();
    let n = scene.objects().len();
    if t == 0 || n == 0 {
        return Vec::new();
    }
    let gap = opts.clearance;
    let obstacles = Obstacles::new(scene);
    let lat = Cells::new(scene, &obstacles, gap);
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
    let objects = cycle.into_iter().chain(askew.into_iter().map(|(_, i)| i)).take(caps.park_objects);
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
                if found >= caps.park_spots {
                    break;
                }
                if fits_for(scene, &obstacles, shape, p, gap, i) {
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
    use crate::placement::caps::cycle_row;

    /// Objects per parked object in `cands`, in their order.
    fn spots(cands: &[(usize, Pose)]) -> Vec<(usize, usize)> {
        let mut out: Vec<(usize, usize)> = Vec::new();
        for &(i, _) in cands {
            match out.last_mut() {
                Some((o, n)) if *o == i => *n += 1,
                _ => out.push((i, 1)),
            }
        }
        out
    }

    /// `park_objects` (6): an 8-cycle's misplaced objects all lie in regions, yet only the
    /// first 6 by the value of parking them are tried; at 7 the seventh is too.
    #[test]
    fn parking_tries_six_objects() {
        let scene = cycle_row(8, 0.1);
        let cost = Cost::of(&scene).unwrap();
        let opts = PlacementOptions::default();
        let caps = FallbackCaps::DEFAULT;
        let six = spots(&park_candidates(&scene, &cost, &opts, &caps));
        assert_eq!(six.len(), 6, "{six:?}");
        let seven = spots(&park_candidates(&scene, &cost, &opts, &FallbackCaps { park_objects: 7, ..caps }));
        assert_eq!(seven.len(), 7, "{seven:?}");
        assert_eq!(seven[..6], six[..], "the next value adds an object, the first six as they were");
    }

    /// `park_spots` (2): each object keeps the 2 nearest free spots by each of two orders
    /// (its region, itself), 2 to 4 in all as the orders share some (here 3 or 4); at 3,
    /// up to 6, more in all.
    #[test]
    fn parking_keeps_two_spots_by_each_order() {
        let scene = cycle_row(4, 0.1);
        let cost = Cost::of(&scene).unwrap();
        let opts = PlacementOptions::default();
        let caps = FallbackCaps::DEFAULT;
        let two = spots(&park_candidates(&scene, &cost, &opts, &caps));
        assert_eq!(two.len(), 4, "{two:?}");
        assert!(two.iter().all(|&(_, n)| (2..=4).contains(&n)) && two.iter().any(|&(_, n)| n == 4), "{two:?}");
        let three = spots(&park_candidates(&scene, &cost, &opts, &FallbackCaps { park_spots: 3, ..caps }));
        assert!(two.iter().zip(&three).all(|(a, b)| a.0 == b.0 && b.1 >= a.1), "{two:?} then {three:?}");
        assert!(three.iter().any(|&(_, n)| n > 4), "{three:?}");
    }
}

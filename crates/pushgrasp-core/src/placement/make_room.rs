//! Making room when no free placement takes a misplaced object (issue 15; the paper's
//! appendix, whose lemma assumes 9 times more sample points per region than its capacity).
//!
//! Every region's lattice of cells is [`super::cells`]'s.
//!
//! When the planner finds no action that lowers J, [`make_room`] returns, in this order:
//! 1. **progress**: an object set down at a free cell of a region, if J drops (the cells
//!    are not all among the grasp planner's candidates: mixed shapes, and cells between
//!    its grids);
//! 2. **tidy**: an object that lies in a region but not on a cell of it (nor where a repack
//!    set it, [`super::repack_grid`]), set down at a cell
//!    free for it (of its region or another one) where J does not rise (checked by
//!    re-solving J): J does not penalise it, and it frees the cells its old footprint
//!    blocked. Tidy moves that free a cell that a misplaced object can take go first.
//!
//! When neither exists and parking does not help either, [`super::overhang`] sets a misplaced
//! object down with only its reference point inside its region (J lowers), then
//! [`super::fine_overhang`] searches the same finer, and last the two-move
//! ([`super::shift`]) shifts an object in place so that a misplaced one fits (taken only when
//! the next decision then lowers J: `planner::fallback`), then the repack ([`super::repack`]:
//! a tight region's objects moved onto a packing with room for a misplaced one, taken only
//! when the planner's own next decisions then lower J).
//!
//! Termination: let V be the sum, over objects whose reference point lies in a region but
//! not on one of its cells (to [`SETTLE`]) nor on the repack's grid
//! ([`super::repack_grid`]), of 1 + the number of that region's cells they block. A tidy
//! move lowers V by at least 1 and does not raise J; a progress move lowers J and does
//! not raise V (the object moved ends on a cell, and what other objects block depends
//! only on their own poses). Every other move of the planner lowers J by more than
//! `progress_eps(J)`. So (J, V) falls lexicographically at every step; V is a natural
//! number at most N (1 + cells per region), and J can only fall by that much finitely
//! often before it is at most 1e-9 (sorted), so the plan ends. (The buffer fallback, which
//! raises J, is argued in `planner::fallback`.)

use super::caps::FallbackCaps;
use super::cells::{on_cell, Cells};
use super::repack_grid::on_repack_grid;
use crate::cost::Cost;
use crate::math::{Pose, Real};
use crate::obstacles::Obstacles;
use crate::plan::Action;
use crate::reach::Reachability;
use crate::scene::State;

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
/// move if one exists, else a tidy move (at most `caps.most_tries` tried); `None` when neither exists. `spent` is what a move
/// costs from where the arm is (J_rate's denominator: transit or seconds).
pub(crate) fn make_room(
    scene: &State,
    cost: &Cost,
    spent: &dyn Fn(&Action) -> Real,
    gap: Real,
    parked: &[bool],
    caps: &FallbackCaps,
) -> Option<RoomMove> {
    make_room_with(scene, cost, spent, gap, parked, caps, &crate::cost::cost)
}

/// [`make_room`], a tidy move's J re-solved by `resolve` (`cost::cost`; a test
/// passes another to see where the tries stop).
fn make_room_with(
    scene: &State,
    cost: &Cost,
    spent: &dyn Fn(&Action) -> Real,
    gap: Real,
    parked: &[bool],
    caps: &FallbackCaps,
    resolve: &dyn Fn(&State) -> Real,
) -> Option<RoomMove> {
    let t = scene.regions().len();
    let n = scene.objects().len();
    if t == 0 || n == 0 || cost.total <= 0.0 {
        return None;
    }
    let obstacles = Obstacles::new(scene);
    let lat = Cells::new(scene, &obstacles, gap);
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
        // Settled: on a cell, or on the repack's grid (`repack_grid.rs`).
        if on_cell(&lat, k) || on_repack_grid(scene, k) {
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
    for (_, _, m, pose) in tidy.into_iter().take(caps.most_tries) {
        let mut s = scene.clone();
        s.set_pose(m.object, pose);
        // Re-solved, so that J not rising is exact, not a prediction.
        let j_post = resolve(&s);
        if j_post <= cost.total {
            return Some(outcome(&m, pose, j_post));
        }
    }
    None
}

/// V of the module's header: over objects whose reference point lies in a region but not
/// on one of its cells nor on the repack's grid, 1 + the number of that region's cells they
/// block.
pub(crate) fn potential(scene: &State, gap: Real) -> usize {
    let obstacles = Obstacles::new(scene);
    let lat = Cells::new(scene, &obstacles, gap);
    (0..scene.objects().len())
        .filter_map(|k| {
            let j = scene.region_of(&scene.pose(k).point())?;
            if on_cell(&lat, k) || on_repack_grid(scene, k) {
                return None;
            }
            Some(1 + lat.regions[j].blockers.iter().filter(|b| b.contains(&k)).count())
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ObjectDesc, ReachDesc, RegionDesc, SceneDesc, ShapeDesc};

    /// A 5 cm box of category 0 askew (turned 0.4) in a 50 cm region of its own with
    /// room for hundreds of cells, and one of category 1 outside a region too narrow for
    /// any cell: J > 0, no progress move, a tidy move to any of the big region's cells.
    fn askew_and_stranded() -> State {
        let b = |id: &str, category, pose| ObjectDesc {
            id: id.into(),
            category,
            shape: ShapeDesc::Box { w: 0.05, h: 0.05 },
            pose,
            height: None,
        };
        State::new(&SceneDesc {
            categories: 2,
            objects: vec![b("askew", 0, [0.02, 1.03, 0.4]), b("stranded", 1, [0.0, 1.5, 0.0])],
            regions: vec![
                RegionDesc {
                    id: "big".into(),
                    polygon: vec![[-0.25, 0.8], [0.25, 0.8], [0.25, 1.3], [-0.25, 1.3]],
                    capacity: vec![1, 0],
                },
                RegionDesc {
                    id: "narrow".into(),
                    polygon: vec![[-0.25, 1.6], [0.25, 1.6], [0.25, 1.64], [-0.25, 1.64]],
                    capacity: vec![0, 1],
                },
            ],
            base: [0.0, 0.0],
            reach: ReachDesc::Annulus([0.1, 2.0]),
            home: None,
            pusher_width: 0.08,
            pusher_thickness: 0.02,
            friction: None,
        })
        .unwrap()
    }

    /// `most_tries` (64): with every tidy try's re-solved J rising (as it could only by
    /// rounding), the fallback stops after 64 solves with no move; at 65 it tries the 65th
    /// candidate, which here does not rise, and takes it.
    #[test]
    fn tidy_moves_stop_after_64_tries() {
        let scene = askew_and_stranded();
        let cost = Cost::of(&scene).unwrap();
        assert!(cost.total > 0.0);
        let spent = |a: &Action| a.transit_from(&scene.home());
        let gap = crate::placement::PlacementOptions::default().clearance;
        let parked = [false, false];
        let real = make_room(&scene, &cost, &spent, gap, &parked, &FallbackCaps::DEFAULT).expect("a tidy move");
        assert_eq!((real.object, real.region), (0, Some(0)), "{real:?}");
        let tries = std::cell::Cell::new(0usize);
        let rising = |s: &State| {
            tries.set(tries.get() + 1);
            if tries.get() <= 64 {
                Real::INFINITY
            } else {
                crate::cost::cost(s)
            }
        };
        let caps = FallbackCaps::DEFAULT;
        assert!(make_room_with(&scene, &cost, &spent, gap, &parked, &caps, &rising).is_none());
        assert_eq!(tries.get(), 64);
        tries.set(0);
        let next = FallbackCaps { most_tries: 65, ..caps };
        let m = make_room_with(&scene, &cost, &spent, gap, &parked, &next, &rising).expect("the 65th try");
        assert_eq!((tries.get(), m.object), (65, 0));
    }
}

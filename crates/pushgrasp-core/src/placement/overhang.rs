//! The fallback's last resort (issue 15): a misplaced object set down overhanging its
//! assigned region.

use super::caps::FallbackCaps;
use super::cells::SETTLE;
use super::fine::{fine_grid, grid_poses, scan};
use super::footprint::fits_for;
use super::make_room::RoomMove;
use crate::cost::Cost;
use crate::math::{Point, Pose, Real, Vector};
use crate::obstacles::Obstacles;
use crate::plan::Action;
use crate::scene::State;

/// The last resort when neither a progress nor a tidy move nor parking helps (issue 15):
/// a misplaced object set down with its reference point at least [`SETTLE`] inside its
/// assigned region (an arm sets objects down to about a millimetre: 1 um inside, as it
/// was, came undone in execution) and its footprint clear of every other object by the clearance, but not
/// wholly inside the region. J counts reference points, so a region narrower than an
/// object, or too full for the lattice's uniform cells, can still take it; the grasp
/// grids and the lattice never place it there. (A departure: the paper's sample points
/// are footprints in the region.) Tried first, the object's own pose moved 2 [`SETTLE`]
/// inside;
/// then a fine grid of positions over the region, 8 turns each; the best J_rate among the
/// first free ones. J drops by the object's share (its assignment stays feasible), so the
/// termination argument of `make_room.rs`'s header holds: J falls. A region with no pose
/// that far inside and free gets no overhang. The scan stops at `caps.overhang_free` free
/// poses.
pub(crate) fn overhang(
    scene: &State,
    cost: &Cost,
    spent: &dyn Fn(&Action) -> Real,
    gap: Real,
    caps: &FallbackCaps,
) -> Option<RoomMove> {
    let n = scene.objects().len();
    if scene.regions().is_empty() || n == 0 || cost.total <= 0.0 {
        return None;
    }
    let obstacles = Obstacles::new(scene);
    let mut best = BestOverhang::new(scene, cost, spent);
    for i in (0..n).filter(|&i| cost.share(i) > 0.0) {
        let j = cost.region[i];
        let region = &scene.regions()[j].polygon;
        let shape = &scene.shapes()[scene.objects()[i].shape];
        let at = scene.pose(i);
        let free = |p: &Pose| region.contains(&p.point(), -SETTLE) && fits_for(scene, &obstacles, shape, p, gap, i);
        let (closest, _, _) = region.closest_point(&at.point());
        let centroid =
            region.vertices().iter().fold(Vector::zeros(), |a, v| a + v.coords) / region.vertices().len() as Real;
        let inward = (Point::from(centroid) - closest).try_normalize(0.0).unwrap_or_else(Vector::zeros);
        let nudged = closest + inward * (2.0 * SETTLE);
        let nudge = Pose::new(nudged.x, nudged.y, at.theta);
        let mut found: Vec<Pose> = Vec::new();
        if free(&nudge) {
            found.push(nudge);
        } else {
            let width = shape.support(&Vector::x()).1 - shape.support(&Vector::x()).0;
            let height = shape.support(&Vector::y()).1 - shape.support(&Vector::y()).0;
            let grid = fine_grid(scene, region, (width.min(height) / 4.0).max(1e-3));
            scan(grid_poses(grid, at.theta), caps.overhang_free, |pose| {
                let free = free(&pose);
                if free {
                    found.push(pose);
                }
                free
            });
        }
        for to in found {
            best.offer(i, at, to);
        }
    }
    best.into_move()
}

/// The best overhang move offered so far: object i set down at `to` (in its assigned
/// region), kept if J drops by more than the progress threshold and its J_rate beats every
/// earlier one's (ties to the earlier). What [`overhang`] and the finer search share.
pub(super) struct BestOverhang<'a> {
    scene: &'a State,
    cost: &'a Cost,
    spent: &'a dyn Fn(&Action) -> Real,
    eps: Real,
    best: Option<(Real, RoomMove)>,
}

impl<'a> BestOverhang<'a> {
    pub(super) fn new(scene: &'a State, cost: &'a Cost, spent: &'a dyn Fn(&Action) -> Real) -> Self {
        BestOverhang { scene, cost, spent, eps: crate::cost::progress_eps(cost.total), best: None }
    }

    /// Offers object `i` moved from `from` to `to`.
    pub(super) fn offer(&mut self, i: usize, from: Pose, to: Pose) {
        let mut s = self.scene.clone();
        s.set_pose(i, to);
        let j_post = crate::cost::cost(&s);
        if j_post >= self.cost.total - self.eps {
            return;
        }
        let rate = (self.cost.total - j_post) / (self.spent)(&Action::Grasp { object: i, from, to }).max(1e-12);
        if self.best.as_ref().is_none_or(|b| rate > b.0) {
            let m = RoomMove { object: i, to, region: Some(self.cost.region[i]), cost_after: j_post };
            self.best = Some((rate, m));
        }
    }

    /// The best move offered, if any.
    pub(super) fn into_move(self) -> Option<RoomMove> {
        self.best.map(|b| b.1)
    }
}

#[cfg(test)]
mod cap_tests {
    use super::*;
    use crate::placement::caps::FallbackCaps;

    /// `overhang_free` (16): a neighbour where the object's nudged pose would be, so the
    /// fine grid (1.25 cm) is scanned from the region's far corner, column by column, 4
    /// free poses a column; the scan stops at 16 free poses, the 4th column's, and the
    /// best of them is taken, while at 17 the 17th, the next column's nearest the object,
    /// is.
    #[test]
    fn the_overhang_scan_stops_at_16_free_poses() {
        let region = vec![[-0.25, 1.0], [0.25, 1.0], [0.25, 1.055], [-0.25, 1.055]];
        let s = crate::scene::boxes_scene(0.05, &[[-0.05, 0.7, 0.3], [0.0, 1.0275, 0.0]], region, [0.1, 2.0]);
        let cost = Cost::of(&s).unwrap();
        assert!(cost.share(0) > 0.0 && cost.share(1) == 0.0);
        let spent = |a: &Action| a.transit_from(&s.home());
        let gap = crate::placement::PlacementOptions::default().clearance;
        let caps = FallbackCaps::DEFAULT;
        let at16 = overhang(&s, &cost, &spent, gap, &caps).expect("an overhang");
        let at17 = overhang(&s, &cost, &spent, gap, &FallbackCaps { overhang_free: 17, ..caps }).expect("one");
        assert_eq!((at16.object, at17.object), (0, 0));
        let far = |m: &RoomMove| (m.to.point() - s.pose(0).point()).norm();
        assert!(far(&at17) < far(&at16), "{:?} then {:?}", at16.to, at17.to);
        let x = |m: &RoomMove| (m.to.x * 1e4).round() / 1e4;
        assert_eq!((x(&at16), x(&at17)), (-0.2, -0.1875), "{:?} then {:?}", at16.to, at17.to);
    }
}

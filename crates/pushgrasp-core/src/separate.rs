//! Separating the small interpenetrations of a reported state (FORMATS.md, `run`): physics
//! presses objects together under the bar by a few millimetres, which a closed loop must
//! plan on rather than refuse.

use crate::math::{Pose, Real};
use crate::reach::Reachability;
use crate::scene::{State, MAX_PENETRATION};

/// A state with footprints overlapping by more than this (m) is left as it is (and refused
/// by [`State::with_poses`]): no contact presses that deep, so the state is wrong.
pub const MAX_SEPARATED_OVERLAP: Real = 0.01;
/// A separated pair is moved this far (m) beyond its target overlap, so that rounding does
/// not leave it just above.
pub const SEPARATION_CLEARANCE: Real = 1e-4;
/// Rounds over all overlapping pairs (one move can press an object into a third).
pub const SEPARATION_ROUNDS: usize = 64;

/// What [`State::separated`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct Separation {
    /// The repaired poses (scene order).
    pub poses: Vec<Pose>,
    /// How many objects moved.
    pub moved: usize,
    /// The deepest overlap of the state as given that was separated (m); 0 when nothing moved.
    pub deepest: Real,
}

/// Pairs are separated down to this overlap (m), 1 mm under what a valid state allows, so
/// that only the excess moves and a repaired pose stays within a few millimetres of the
/// reported one (a grasp at it must still find its object: separated all the way, a pile
/// the 3D world pressed together walked 2 cm cubes 12-14 mm, and the cup missed them).
pub const GENTLE_OVERLAP: Real = MAX_PENETRATION - 0.001;

/// The deepest overlap of any two footprints of `state`.
fn deepest_overlap(state: &State) -> Real {
    (state.near_pairs(0.0).iter())
        .map(|&(a, b)| state.placed(a).penetration_depth(&state.placed(b)))
        .fold(0.0, Real::max)
}

/// Rounds of pairwise separation on `state`, in place: every pair overlapping by more than
/// `keep` pushed apart by the excess plus [`SEPARATION_CLEARANCE`] (least translation, half
/// each), an object that would leave reach, or with `regions` cross a region's border,
/// staying (the other moving the whole way; neither, the pair stays). Marks what moved.
fn separation_rounds(state: &mut State, moved: &mut [bool], keep: Real, regions: bool) {
    for _ in 0..SEPARATION_ROUNDS {
        let mut any = false;
        for (a, b) in state.near_pairs(0.0) {
            let Some((depth, n)) = state.placed(a).penetration(&state.placed(b)) else { continue };
            if depth <= keep {
                continue;
            }
            let shift = n * (depth - keep + SEPARATION_CLEARANCE);
            let stays = |i: usize, p: Pose| {
                let (from, to) = (state.pose(i).point(), p.point());
                (!regions || state.region_of(&from) == state.region_of(&to)) && state.reach().reach(&to)
            };
            let (pa, pb) = (state.pose(a), state.pose(b));
            let half_a = Pose::new(pa.x - shift.x / 2.0, pa.y - shift.y / 2.0, pa.theta);
            let half_b = Pose::new(pb.x + shift.x / 2.0, pb.y + shift.y / 2.0, pb.theta);
            let whole_a = Pose::new(pa.x - shift.x, pa.y - shift.y, pa.theta);
            let whole_b = Pose::new(pb.x + shift.x, pb.y + shift.y, pb.theta);
            let (new_a, new_b) = if stays(a, half_a) && stays(b, half_b) {
                (half_a, half_b)
            } else if stays(b, whole_b) {
                (pa, whole_b)
            } else if stays(a, whole_a) {
                (whole_a, pb)
            } else {
                continue;
            };
            for (i, p) in [(a, new_a), (b, new_b)] {
                if p.bits() != state.pose(i).bits() {
                    state.set_pose(i, p);
                    moved[i] = true;
                }
            }
            any = true;
        }
        if !any {
            break;
        }
    }
}

impl State {
    /// `poses` (scene order, as a simulator or camera reports them) repaired, when some
    /// pair of footprints overlaps by more than a valid state allows ([`MAX_PENETRATION`])
    /// and none by more than [`MAX_SEPARATED_OVERLAP`] (else the poses as given: valid
    /// already, or refused by the check): every pair overlapping by more than
    /// [`GENTLE_OVERLAP`] is pushed apart by its least separating translation, down to
    /// `GENTLE_OVERLAP` less [`SEPARATION_CLEARANCE`], half each. An object whose half
    /// would carry its reference point into or out of a region (across a region's border)
    /// or out of reach stays, and the other takes the whole translation; if neither can
    /// move, the pair stays. Pairs are taken in ascending order, each move applied at
    /// once, over at most [`SEPARATION_ROUNDS`] rounds until none is left: deterministic.
    /// Only translations: no object turns. Poses that are not finite are returned as given
    /// (the check that follows names them).
    ///
    /// Where that leaves a pair overlapping by more than a valid state allows, it starts
    /// again from `poses` and separates every overlapping pair all the way (plus the
    /// clearance); where that too leaves one, again down to `GENTLE_OVERLAP` without the
    /// region borders (reach still kept). The first try that gives a valid state is
    /// returned, else the one with the shallowest deepest overlap, and never one deeper
    /// than `poses`' own.
    pub fn separated(&self, poses: &[Pose]) -> Separation {
        let mut state = self.clone();
        let poses = poses.to_vec();
        if poses.len() != state.poses().len() || poses.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
            return Separation { poses, moved: 0, deepest: 0.0 };
        }
        state.set_poses(&poses);
        let deepest = deepest_overlap(&state);
        // Within what a valid state allows, nothing moves: states that were planned on
        // before are planned on as they were.
        if deepest > MAX_SEPARATED_OVERLAP || deepest <= MAX_PENETRATION {
            return Separation { poses, moved: 0, deepest: 0.0 };
        }
        let mut best: Option<(Real, Vec<Pose>, usize)> = None;
        for (keep, regions) in [(GENTLE_OVERLAP, true), (0.0, true), (GENTLE_OVERLAP, false)] {
            let mut tried = state.clone();
            let mut moved = vec![false; poses.len()];
            separation_rounds(&mut tried, &mut moved, keep, regions);
            let left = deepest_overlap(&tried);
            if best.as_ref().is_none_or(|b| left < b.0) {
                best = Some((left, tried.poses().to_vec(), moved.iter().filter(|&&m| m).count()));
            }
            if left <= MAX_PENETRATION {
                break;
            }
        }
        match best {
            Some((left, poses, moved)) if left < deepest && moved > 0 => Separation { poses, moved, deepest },
            _ => Separation { poses, moved: 0, deepest: 0.0 },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::boxes_scene;

    const REGION: [[Real; 2]; 4] = [[0.3, -0.3], [0.9, -0.3], [0.9, 0.3], [0.3, 0.3]];

    /// Five 5 cm cubes in a row along x, `gap` apart (negative: overlapping), at angle 0.
    fn row(gap: Real) -> (State, Vec<Pose>) {
        let apart: Vec<[Real; 3]> = (0..5).map(|k| [-0.2 + k as Real * 0.06, -0.6, 0.0]).collect();
        let s = boxes_scene(0.05, &apart, REGION.to_vec(), [0.2, 1.2]);
        let poses = (0..5).map(|k| Pose::new(-0.2 + k as Real * (0.05 + gap), -0.6, 0.0)).collect();
        (s, poses)
    }

    fn worst_overlap(s: &State, poses: &[Pose]) -> Real {
        let mut t = s.clone();
        t.set_poses(poses);
        t.near_pairs(0.0).iter().map(|&(a, b)| t.placed(a).penetration_depth(&t.placed(b))).fold(0.0, Real::max)
    }

    #[test]
    fn a_row_pressed_together_by_3_to_6_mm_comes_apart_and_is_a_valid_state() {
        for gap in [-0.0033, -0.0045, -0.006] {
            let (s, poses) = row(gap);
            assert!(s.with_poses(&poses).is_err(), "{gap}: refused before");
            let r = s.separated(&poses);
            assert_eq!(r.moved, 5, "{gap}: every cube of the chain moves");
            assert!((r.deepest - (-gap)).abs() < 1e-9, "{gap}: the deepest was {}", r.deepest);
            let left = worst_overlap(&s, &r.poses);
            assert!(left <= GENTLE_OVERLAP, "{gap}: {left} left");
            assert!(s.with_poses(&r.poses).is_ok());
            // Least translation: along the row, nothing turned, the row's middle kept.
            for (p, q) in r.poses.iter().zip(&poses) {
                assert!((p.y - q.y).abs() < 1e-12 && p.theta == q.theta);
                assert!((p.x - q.x).abs() < 2.0 * -gap + 1e-3, "moved {} for a {gap} overlap", p.x - q.x);
            }
            assert_eq!(s.separated(&poses), r, "deterministic");
        }
    }

    #[test]
    fn a_valid_state_is_left_as_it_is() {
        let (s, poses) = row(-0.0025);
        assert!(s.with_poses(&poses).is_ok());
        let r = s.separated(&poses);
        assert_eq!((r.moved, r.deepest), (0, 0.0));
        assert_eq!(r.poses, poses);
    }

    #[test]
    fn an_overlap_deeper_than_the_limit_is_left_and_refused() {
        let (s, poses) = row(-(MAX_SEPARATED_OVERLAP + 0.002));
        let r = s.separated(&poses);
        assert_eq!(r.moved, 0);
        assert_eq!(r.poses, poses);
        assert!(s.with_poses(&r.poses).is_err());
    }

    /// Two cubes in the 4.5 cm gap between two regions, 0.5 mm from each border, pressed 6 mm
    /// into each other across it: every move within the borders (all the way, or down to
    /// `GENTLE_OVERLAP`) carries one of them into a region, so only the last try, without the
    /// borders, separates them: each half into its region.
    #[test]
    fn a_pair_held_by_two_borders_is_separated_across_them() {
        use crate::scene::{ObjectDesc, ReachDesc, RegionDesc, SceneDesc, ShapeDesc};
        let cube = |k: usize, x: Real| ObjectDesc {
            id: format!("o{k}"),
            category: 0,
            shape: ShapeDesc::Box { w: 0.05, h: 0.05 },
            pose: [x, 0.0, 0.0],
            height: None,
        };
        let region = |id: &str, x0: Real, x1: Real| RegionDesc {
            id: id.into(),
            polygon: vec![[x0, -0.3], [x1, -0.3], [x1, 0.3], [x0, 0.3]],
            capacity: vec![2],
        };
        let s = State::new(&SceneDesc {
            categories: 1,
            objects: vec![cube(0, 0.1), cube(1, 0.5)],
            regions: vec![region("left", -0.5, 0.255), region("right", 0.3, 0.9)],
            base: [0.0, -1.0],
            reach: ReachDesc::Annulus([0.2, 3.0]),
            home: None,
            pusher_width: 0.08,
            pusher_thickness: 0.02,
            friction: None,
        })
        .expect("a valid scene");
        let poses = vec![Pose::new(0.2555, 0.0, 0.0), Pose::new(0.2995, 0.0, 0.0)];
        assert!(s.with_poses(&poses).is_err());
        let r = s.separated(&poses);
        assert_eq!(r.moved, 2);
        assert!(s.with_poses(&r.poses).is_ok(), "{:?}", r.poses);
        assert_eq!((s.region_of(&r.poses[0].point()), s.region_of(&r.poses[1].point())), (Some(0), Some(1)));
        // Only down to GENTLE_OVERLAP: 2 mm left.
        assert!((worst_overlap(&s, &r.poses) - (GENTLE_OVERLAP - SEPARATION_CLEARANCE)).abs() < 1e-9);
    }

    #[test]
    fn no_object_is_moved_across_a_region_border() {
        // Cube 0 1 mm inside the region's left edge (x = 0.3), cube 1 deeper inside,
        // overlapping it by 5 mm: cube 0's half of the 3.1 mm that leaves 1.9 mm (1.55 mm
        // towards -x) would take it out of the region, so it stays and cube 1 moves the
        // whole way.
        let s = boxes_scene(0.05, &[[0.301, 0.0, 0.0], [0.4, 0.0, 0.0]], REGION.to_vec(), [0.2, 1.2]);
        let poses = vec![Pose::new(0.301, 0.0, 0.0), Pose::new(0.346, 0.0, 0.0)];
        let r = s.separated(&poses);
        assert_eq!(r.moved, 1);
        assert_eq!(r.poses[0].bits(), poses[0].bits(), "{:?}", r.poses);
        let whole = 0.005 - GENTLE_OVERLAP + SEPARATION_CLEARANCE;
        assert!((r.poses[1].x - (0.346 + whole)).abs() < 1e-9, "{:?}", r.poses);
        for (p, q) in r.poses.iter().zip(&poses) {
            assert_eq!(s.region_of(&p.point()), s.region_of(&q.point()));
        }
        assert!((worst_overlap(&s, &r.poses) - (GENTLE_OVERLAP - SEPARATION_CLEARANCE)).abs() < 1e-9);
    }
}

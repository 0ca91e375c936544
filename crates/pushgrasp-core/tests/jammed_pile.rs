//! Piles the 3D world pressed together (issue 21: a state the world reports is planned on
//! after a repair, and never ends the loop), as rapier3d left them in closed loops rated by
//! time (tests/data/*-poses.txt: x, y, theta per object) on the TX90 with labelled 2 cm
//! cubes, regions side by side (`gen --arm tx90 --size 0.02 --labels labelled
//! --arm-regions side-by-side`). Separating every overlapping pair all the way, as
//! `State::separated` did, pressed o17 into o48 by 5.1 mm in the first (the loop stopped)
//! and walked cubes 12-14 mm in the second (a grasp there found nothing under the cup,
//! again and again); it now separates only the excess over 2 mm.

use pushgrasp_core::math::{Pose, Real};
use pushgrasp_core::{generate_tx90, ArmRegions, GenParams, Labels, State, GENTLE_OVERLAP};

/// The scene of `n` cubes and `seed`, and the poses of `text`.
fn pressed(n: usize, seed: u64, text: &str) -> (State, Vec<Pose>) {
    let p = GenParams {
        n,
        size: 0.02,
        labels: Labels::Labelled,
        arm_regions: ArmRegions::SideBySide,
        seed,
        ..GenParams::default()
    };
    let scene = State::new(&generate_tx90(&p).expect("fits")).expect("valid");
    let poses = text
        .lines()
        .map(|l| {
            let v: Vec<Real> = l.split(' ').map(|x| x.parse().expect("a number")).collect();
            Pose::new(v[0], v[1], v[2])
        })
        .collect();
    (scene, poses)
}

/// N = 200, seed 2, after 40 actions: 185 objects overlap their neighbours, by up to 3.5 mm.
#[test]
fn a_jammed_pile_comes_apart_into_a_valid_state() {
    let (scene, poses) = pressed(200, 2, include_str!("data/jammed-pile-poses.txt"));
    let e = scene.with_poses(&poses).expect_err("pressed beyond 3 mm").to_string();
    assert!(e.contains("overlap by 3.5 mm"), "{e}");
    let r = scene.separated(&poses);
    scene.with_poses(&r.poses).unwrap_or_else(|e| panic!("after separating {} objects: {e}", r.moved));
    assert!((r.deepest - 0.00346).abs() < 1e-5, "{}", r.deepest);
    // A repair, not a rearrangement: few objects move, none far, none turned, and none
    // across a region's border (the gentle try keeps them).
    assert!(r.moved > 0 && r.moved < 100, "{} moved", r.moved);
    for (i, (p, q)) in r.poses.iter().zip(&poses).enumerate() {
        assert!((p.point() - q.point()).norm() < 0.005 && p.theta == q.theta, "object {i} moved to {p:?} from {q:?}");
        assert_eq!(scene.region_of(&p.point()), scene.region_of(&q.point()), "object {i}");
    }
    assert_eq!(scene.separated(&poses), r, "deterministic");
}

/// N = 100, seed 1, after 7 actions, up to 4.2 mm deep: repaired, no cube is further than
/// 5 mm from where the world has it, so that a 2 cm cube's grasp at its repaired pose finds
/// it under the cup (the world's cup takes what contains the tip, to 1 mm).
#[test]
fn a_repaired_pose_stays_near_the_observed_one() {
    let (scene, poses) = pressed(100, 1, include_str!("data/pressed-pile-poses.txt"));
    assert!(scene.with_poses(&poses).is_err());
    let r = scene.separated(&poses);
    scene.with_poses(&r.poses).expect("valid after");
    // The first, gentle try's: every pair down to `GENTLE_OVERLAP`, none further apart than
    // that needs (pairs still touching).
    let mut after = scene.clone();
    after.set_poses(&r.poses);
    let depths: Vec<Real> =
        after.near_pairs(0.0).iter().map(|&(a, b)| after.placed(a).penetration_depth(&after.placed(b))).collect();
    assert!(depths.iter().all(|d| *d <= GENTLE_OVERLAP + 1e-9), "{:?}", depths.iter().cloned().fold(0.0, Real::max));
    assert!(depths.iter().any(|d| *d > GENTLE_OVERLAP - 0.0005), "pairs left pressed to about 2 mm");
    let furthest = r.poses.iter().zip(&poses).map(|(p, q)| (p.point() - q.point()).norm()).fold(0.0, Real::max);
    assert!(furthest < 0.005, "a cube moved {furthest} m");
}

//! The arm's links during travel (issue 21's one lossy 3D loop: a UR10 transfer whose
//! Cartesian line passed 0.16 m from the base flipped the shoulder and swung the upper arm
//! through the table and a dozen cubes). Over chains of grasps across the base on the UR10
//! (from Universal Robots' DH parameters, as tests/data/ur10.urdf has it: `pushgrasp_testkit::arms`), the
//! UR5 and the TX90, every link's capsule (the 3D world's radii, `links::LINK_RADII`),
//! found here by the chain's forward kinematics between the joint path's waypoints, stays
//! at or above the objects' tops plus the clearance, or where the arm hangs lower at the
//! path's own rests (its start, the pick, the place: a UR's shoulder stands low), no lower
//! than it does there.

use pushgrasp_core::arm::links::LINK_RADII;
use pushgrasp_core::arm::motion::{home_joints, link_floor, step_motion};
use pushgrasp_core::arm::{Arm, ArmReach, Chain, Heights, MapOptions};
use pushgrasp_core::math::{Point, Pose, Real, Vector3r};
use pushgrasp_core::{Action, Reachability};
use pushgrasp_testkit::arms::{ur10_chain, ur5_chain};
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;

/// The lowest point of the links' capsules at `q`, independently of `links::lowest`: the
/// chain's joint origins (forward kinematics), each link from one to the next (the last to
/// the flange), the pedestal left out as it stands still.
fn lowest_link(arm: &Arm, q: &[Real]) -> Real {
    let (frames, flange) = arm.chain.frames(&arm.base, q);
    let mut p: Vec<Vector3r> = frames.iter().map(|f| f.translation.vector).collect();
    p.push(flange.translation.vector);
    let mut low = Real::INFINITY;
    for k in 0..p.len() - 1 {
        if (p[k + 1] - p[k]).norm() > 1e-6 {
            // Sampled along the link, not only at its ends.
            for s in 0..=20 {
                let x = p[k] + (p[k + 1] - p[k]) * (s as Real / 20.0);
                low = low.min(x.z - LINK_RADII[(k + 1).min(5)]);
            }
        }
    }
    low
}

/// The lowest link over the joint path, each interval between waypoints sampled ten times
/// (the 3D world moves the joints linearly between them).
fn lowest_along(arm: &Arm, waypoints: &[(Real, Vec<Real>)]) -> Real {
    let mut low = lowest_link(arm, &waypoints[0].1);
    for w in waypoints.windows(2) {
        for s in 1..=10 {
            let f = s as Real / 10.0;
            let q: Vec<Real> = w[0].1.iter().zip(&w[1].1).map(|(a, b)| a + (b - a) * f).collect();
            low = low.min(lowest_link(arm, &q));
        }
    }
    low
}

/// Distance from `c` to the segment `a`-`b`.
fn to_segment(c: &Point, a: &Point, b: &Point) -> Real {
    let d = b - a;
    let t = ((c - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
    (a + d * t - c).norm()
}

/// Whether every link stays at or above `floor` over `m`, or no lower than it hangs where
/// the arm rests on the path: its start, the pick and the place (the tip at the object's
/// top, grasp_z, at `p` and `q`). Err: the lowest and what it had to clear.
fn links_clear(reach: &ArmReach, m: &pushgrasp_core::arm::Motion, p: &Point, q: &Point) -> Result<(), (Real, Real)> {
    let floor = link_floor(reach);
    let rests: Vec<&Vec<Real>> = std::iter::once(&m.waypoints[0].1)
        .chain(m.waypoints.iter().map(|w| &w.1).filter(|x| {
            let t = reach.arm.tip(x).point;
            (t.z - 0.05).abs() < 1e-3 && ((t.xy() - p).norm() < 1e-3 || (t.xy() - q).norm() < 1e-3)
        }))
        .collect();
    assert!(rests.len() >= 3, "the path picks and places");
    let need = rests.iter().map(|x| lowest_link(&reach.arm, x)).fold(floor, Real::min) - 1e-3;
    let low = lowest_along(&reach.arm, &m.waypoints);
    if low >= need {
        Ok(())
    } else {
        Err((low, need))
    }
}

/// The sweep's failing transfer itself (`bench execute`, UR10, labelled, N = 100, seed 1,
/// grasps only, the 45th action: o61 from (-0.35, -0.34) to (0.92, -0.08), from where the
/// 44th ended): the Cartesian line past the base swung the upper arm 0.27 m below the table.
#[test]
fn the_sweeps_ur10_transfer_keeps_its_links_above_the_objects() {
    let arm = Arm::new(ur10_chain(), [0.0, -0.1], 0.0, 0.0, 0.15);
    let home = Point::new(-0.054655, 0.635472);
    let reach = ArmReach::new(arm, Heights::default(), home, &MapOptions::default());
    let from = [-2.260, -2.240, -1.344, -1.128, -4.712, 1.306];
    let (p, q) = (Pose::new(-0.348, -0.337, 0.3), Pose::new(0.923, -0.083, 1.2));
    let m = step_motion(&reach, &from, &Action::Grasp { object: 0, from: p, to: q }, &Default::default())
        .expect("a joint path");
    if let Err((low, need)) = links_clear(&reach, &m, &p.point(), &q.point()) {
        panic!("a link hangs at {low:.4} m, below {need:.4}");
    }
}

#[test]
fn travel_keeps_the_links_above_the_objects() {
    for (name, chain) in [("ur10", ur10_chain()), ("ur5", ur5_chain()), ("tx90", Chain::tx90())] {
        let arm = Arm::new(chain, [0.0, -0.1], 0.0, 0.0, 0.15);
        let home = Point::new(0.0, 0.5);
        let reach = ArmReach::new(arm, Heights::default(), home, &MapOptions::default());
        let base = reach.base();
        assert_eq!(link_floor(&reach), 0.05 + 0.01, "{name}: the objects' tops (grasp_z) and the clearance");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let mut from = home_joints(&reach, &home).expect("home is reachable");
        let (mut grasps, mut tries) = (0, 0);
        while grasps < 60 {
            tries += 1;
            assert!(tries < 20000, "{name}: too few pairs across the base");
            let mut point = || Point::new(rng.gen_range(-1.2..1.2), rng.gen_range(-1.2..1.0));
            let (p, q) = (point(), point());
            // Across the base: the straight line between them passes close to it.
            if !reach.reach(&p) || !reach.reach(&q) || to_segment(&base, &p, &q) > 0.2 {
                continue;
            }
            let (tp, tq) = (rng.gen_range(-PI..PI), rng.gen_range(-PI..PI));
            let action = Action::Grasp { object: 0, from: Pose::new(p.x, p.y, tp), to: Pose::new(q.x, q.y, tq) };
            let Ok(m) = step_motion(&reach, &from, &action, &Default::default()) else { continue };
            grasps += 1;
            if let Err((low, need)) = links_clear(&reach, &m, &p, &q) {
                panic!("{name}: grasp {grasps} from {p:?} to {q:?}: a link hangs at {low:.4} m, below {need:.4}");
            }
            from = m.end().to_vec();
        }
    }
}

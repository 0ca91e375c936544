//! The arm (issue 11's tests; the TX90's hand-computed poses, IK round trips, map
//! continuity, interpolation and the cell walk's twin are in src/arm/*.rs): the same for
//! the UR5 (its chain from Universal Robots' DH parameters, as tests/data/ur5.urdf
//! has it, `pushgrasp_testkit::arms`; the URDF itself is read and checked by hand in
//! crates/pushgrasp-urdf/tests/urdf.rs), a property test of the maps' continuity over
//! arm placements, interpolation against exact IK, `range` against dense stepping, and
//! arm plans bit for bit.

use proptest::prelude::*;
use pushgrasp_core::arm::map::{Layer, CONTINUITY};
use pushgrasp_core::arm::{Arm, ArmReach, Chain, Heights, MapOptions, Target};
use pushgrasp_core::math::{Point, Point3r, Real, Vector, Vector3r};
use pushgrasp_core::Reachability;
use pushgrasp_testkit::arms::ur5_chain;
use rand::{Rng, SeedableRng};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

fn ur5() -> Arm {
    Arm::new(ur5_chain(), [0.0, -0.1], 0.0, 0.0, 0.15)
}

fn tx90() -> Arm {
    Arm::new(Chain::tx90(), [0.0, -0.1], 0.0, 0.0, 0.15)
}

/// The UR5 upright-ish pose by hand (the same as urdf.rs's): shoulder lift -pi/2 puts
/// the flange at (d5, d4 + d6, d1 - a2 - a3) in base_link, its z axis along +y.
#[test]
fn ur5_forward_kinematics_by_hand() {
    let c = ur5_chain();
    let f = c.flange(&Default::default(), &[0.0, -FRAC_PI_2, 0.0, 0.0, 0.0, 0.0]);
    let want = Vector3r::new(0.09465, 0.10915 + 0.0823, 0.089159 + 0.425 + 0.39225);
    assert!((f.translation.vector - want).norm() < 1e-9, "{f}");
}

/// IK round trips at random points of the UR5's working annulus: the tip within 1e-5 m,
/// pointing down, within the limits, and a yaw asked for met.
#[test]
fn ur5_ik_round_trips_at_random_points() {
    let arm = ur5();
    let seeds = arm.seeds(32);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for _ in 0..40 {
        let r = rng.gen_range(0.3..0.7);
        let a = rng.gen_range(-PI..PI);
        let p = Point3r::new(r * a.cos(), -0.1 + r * a.sin(), rng.gen_range(0.02..0.12));
        let yaw = rng.gen_bool(0.5).then(|| rng.gen_range(-3.0..3.0));
        let q = arm.solve_any(&Target { point: p, yaw }, &seeds).unwrap_or_else(|| panic!("{p:?} {yaw:?}"));
        let tip = arm.tip(&q);
        assert!((tip.point - p).norm() < 1e-5, "tip {:?} for {p:?}", tip.point);
        assert!(tip.tilt() < 1e-4);
        assert!(arm.chain.within_limits(&q, 1e-12));
        if let Some(y) = yaw {
            let d = (tip.yaw() - y + PI).rem_euclid(TAU) - PI;
            assert!(d.abs() < 1e-4, "yaw {} for {y}", tip.yaw());
        }
    }
}

fn worst_step(layer: &Layer) -> Real {
    layer
        .resolved_pairs()
        .iter()
        .map(|(a, b)| a.iter().zip(*b).map(|(x, y)| (x - y).abs()).fold(0.0, Real::max))
        .fold(0.0, Real::max)
}

proptest! {
    // Each case builds a map (about a second): few cases.
    #![proptest_config(ProptestConfig { cases: 4, ..ProptestConfig::default() })]

    /// Wherever the arm stands and however it is turned, at any table height, every pair of
    /// neighbouring resolved samples is joint-continuous and the resolved set is not empty.
    #[test]
    fn neighbouring_samples_are_joint_continuous(ur in any::<bool>(), yaw in -PI..PI, z in 0.02..0.1f64,
                                                 bx in -0.5..0.5f64, mount in -0.1..0.1f64) {
        let arm = Arm::new(if ur { ur5_chain() } else { Chain::tx90() }, [bx, -0.1], mount, yaw, 0.15);
        let home = Point::new(bx, 0.35);
        let layer = Layer::build(&arm, z, home, &MapOptions::default());
        let pairs = layer.resolved_pairs();
        prop_assert!(pairs.len() > 200, "{layer:?}");
        let worst = worst_step(&layer);
        prop_assert!(worst <= CONTINUITY, "worst step {worst}");
    }
}

/// Interpolated joints against exact IK at random resolved points of both arms: the
/// interpolation puts the tip within 1 cm (before the IK refinement plans use), and the exact
/// solution seeded by it is within 0.1 rad of it per joint (the same branch).
#[test]
fn interpolation_against_exact_ik() {
    for (name, arm) in [("tx90", tx90()), ("ur5", ur5())] {
        let layer = Layer::build(&arm, 0.05, Point::new(0.0, 0.35), &MapOptions::default());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let (mut tip_err, mut joint_err) = (Vec::new(), Vec::new());
        while tip_err.len() < 300 {
            let p = Point::new(rng.gen_range(-0.9..0.9), rng.gen_range(-1.0..0.8));
            let Some(q) = layer.interpolate(&p) else { continue };
            let t = Target { point: Point3r::new(p.x, p.y, 0.05), yaw: None };
            let exact = arm.solve(&t, &q, 100).unwrap_or_else(|| panic!("{name}: no IK near {p:?}"));
            tip_err.push((arm.tip(&q).point - t.point).norm());
            joint_err.push(q.iter().zip(&exact).map(|(a, b)| (a - b).abs()).fold(0.0, Real::max));
        }
        for v in [&mut tip_err, &mut joint_err] {
            v.sort_by(Real::total_cmp);
        }
        let (tm, tx) = (tip_err[150], tip_err[299]);
        let (jm, jx) = (joint_err[150], joint_err[299]);
        println!(
            "{name}: interpolation tip error median {:.2} mm, max {:.2} mm; joints from exact IK median {jm:.4}, max {jx:.4} rad",
            tm * 1e3,
            tx * 1e3
        );
        assert!(tx < 0.01, "{name}: tip error {tx}");
        assert!(jx < 0.1, "{name}: joint error {jx}");
    }
}

/// `range(x, d)` against dense stepping along the line (a twin of the query the push planner
/// uses; map.rs twins the cell walk under it): from a resolved start, step 1 mm at a time each
/// way while the push layer resolves the point; the range's ends are within a step of where
/// the stepping stops.
#[test]
fn range_matches_dense_stepping() {
    let reach = ArmReach::new(ur5(), Heights::default(), Point::new(0.0, 0.35), &MapOptions::default());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
    let step = 1e-3;
    let mut tried = 0;
    while tried < 150 {
        let x = Point::new(rng.gen_range(-0.8..0.8), rng.gen_range(-0.9..0.7));
        let a: Real = rng.gen_range(-PI..PI);
        let d = Vector::new(a.cos(), a.sin());
        let Some((lo, hi)) = reach.range(&x, &d) else {
            assert!(!reach.push.resolved(&x), "{x:?} resolved but no range");
            continue;
        };
        tried += 1;
        assert!(lo <= 0.0 && hi >= 0.0);
        let walk = |sign: Real| {
            let mut s = 0.0;
            while s < 3.0 && reach.push.resolved(&(x + d * (sign * (s + step)))) {
                s += step;
            }
            s
        };
        let (down, up) = (walk(-1.0), walk(1.0));
        assert!((hi - up).abs() <= step + 1e-9, "{x:?} {d:?}: range ends at {hi}, stepping at {up}");
        assert!((-lo - down).abs() <= step + 1e-9, "{x:?} {d:?}: range starts at {lo}, stepping at -{down}");
    }
}

/// An arm plan is the same bit for bit when planned again (every waypoint's time and
/// joints, every duration, the poses): with pushes and with grasps alone.
#[test]
fn arm_plans_are_bit_for_bit_the_same() {
    use pushgrasp_core::{generate_tx90, plan, GenParams, KinematicModel, PlanOptions, State};
    let desc = generate_tx90(&GenParams { n: 8, regions: 2, seed: 3, ..GenParams::default() }).unwrap();
    let scene = State::new(&desc).unwrap();
    for grasp_only in [false, true] {
        let mut opts = PlanOptions { record_time: false, ..PlanOptions::default() };
        opts.grasp_only = grasp_only;
        let bits = |p: &pushgrasp_core::Plan| -> Vec<u64> {
            let mut v = Vec::new();
            for s in &p.steps {
                let m = s.motion.as_ref().expect("an arm step has a motion");
                for (t, q) in &m.waypoints {
                    v.push(t.to_bits());
                    v.extend(q.iter().map(|x| x.to_bits()));
                }
                v.extend(s.state.iter().flat_map(|p| [p.x.to_bits(), p.y.to_bits(), p.theta.to_bits()]));
                v.push(s.cost_after.to_bits());
            }
            v.push(p.duration().to_bits());
            v
        };
        let (a, b) = (plan(&scene, &opts, &KinematicModel), plan(&scene, &opts, &KinematicModel));
        assert!(!a.steps.is_empty());
        assert_eq!(bits(&a), bits(&b), "grasp_only {grasp_only}");
    }
}

/// Travel keeps the tool tip above the objects' tops, and a carried object's bottom above
/// them too (`motion::floor`): over chains of random grasps between reachable points on
/// both arms (each from where the last ended, as in a plan), every waypoint away from
/// the vertical moves over the start, the pick and the place is at or above the floor, or
/// at or above the rise over a pick or place the arm cannot rise from that high. Issue 21:
/// on the TX90 again with objects 3, 5 and 8 cm tall, each grasp picking and placing at
/// its object's own top, the floor over the tallest (8 cm) and, carrying, that plus the
/// carried object's height.
#[test]
fn travel_keeps_the_tool_above_the_objects() {
    use pushgrasp_core::arm::motion::{floor, home_joints, step_motion};
    use pushgrasp_core::math::Pose;
    use pushgrasp_core::Action;
    let mixed = vec![0.05, 0.03, 0.08];
    for (name, arm, tops) in [("tx90", tx90(), vec![]), ("ur5", ur5(), vec![]), ("tx90 mixed", tx90(), mixed)] {
        let home = Point::new(0.0, 0.35);
        let reach = ArmReach::with_objects(arm, Heights::default(), tops.clone(), home, &MapOptions::default());
        let empty = floor(&reach, None);
        let tallest = tops.iter().copied().fold(0.05, Real::max);
        assert_eq!(empty, tallest + 0.01, "{name}");
        assert_eq!(reach.tops.len(), tops.len().saturating_sub(1), "{name}: a map per height but grasp_z's");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut from = home_joints(&reach, &home).expect("home is reachable");
        let mut grasps = 0;
        let mut tries = 0;
        while grasps < 60 {
            tries += 1;
            assert!(tries < 5000, "{name}: too few reachable pairs");
            let mut point = || Point::new(rng.gen_range(-0.9..0.9), rng.gen_range(-1.0..0.8));
            let (p, q) = (point(), point());
            if !reach.reach(&p) || !reach.reach(&q) {
                continue;
            }
            let (tp, tq) = (rng.gen_range(-PI..PI), rng.gen_range(-PI..PI));
            let object = grasps % tops.len().max(1);
            let z = tops.get(object).copied().unwrap_or(0.05);
            let loaded = floor(&reach, Some(z));
            assert_eq!(loaded, (tallest + z + 0.01).min(0.12 - 1e-3), "{name}");
            let action = Action::Grasp { object, from: Pose::new(p.x, p.y, tp), to: Pose::new(q.x, q.y, tq) };
            let Ok(m) = step_motion(&reach, &from, &action, &Default::default()) else { continue };
            grasps += 1;
            let start = reach.arm.tip(&from).point;
            let tips: Vec<Point3r> = m.waypoints.iter().map(|(_, x)| reach.arm.tip(x).point).collect();
            // The tip picks and places at the object's own top.
            let at = |k: usize, c: &Point| (tips[k].xy() - c).norm() <= 1e-3 && (tips[k].z - z).abs() <= 1e-3;
            let k1 = (0..tips.len()).find(|&k| at(k, &p)).expect("picks");
            let k2 = (k1..tips.len()).rev().find(|&k| at(k, &q)).expect("places");
            let away = |k: usize| {
                let t = tips[k].xy();
                [start.xy(), p, q].iter().all(|c| (t - c).norm() > 3e-3)
            };
            // Where the arm could not rise to the floor over a pick or a place (a joint at its
            // limit close to the base), travel may go no lower than the rise got.
            let risen = |c: &Point| {
                tips.iter().filter(|t| (t.xy() - c).norm() <= 3e-3).map(|t| t.z).fold(Real::NEG_INFINITY, Real::max)
            };
            let (at_pick, at_place) = (risen(&p) - 1e-4, risen(&q) - 1e-4);
            for k in (0..tips.len()).filter(|&k| away(k)) {
                let need =
                    if k > k1 && k < k2 { loaded.min(at_pick).min(at_place) } else { empty.min(at_pick).min(at_place) };
                assert!(
                    tips[k].z >= need - 1e-9,
                    "{name}: grasp {grasps} from {p:?} to {q:?}: waypoint {k} at t = {:.3} s has the tip at {:.4} m, below {need:.4}",
                    m.waypoints[k].0,
                    tips[k].z
                );
            }
            from = m.end().to_vec();
        }
    }
}

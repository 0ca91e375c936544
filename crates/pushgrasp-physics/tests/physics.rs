//! Pushes played in rapier2d: determinism, what moves and what does not, no interpenetration.

use pushgrasp_core::math::{Point, Vector};
use pushgrasp_core::Simulator;
use pushgrasp_core::{generate, GenParams};
use pushgrasp_core::{ObjectDesc, ReachDesc, RegionDesc, SceneDesc, ShapeDesc, State, MAX_PENETRATION};
use pushgrasp_physics::Rapier;

fn boxes(at: &[[f64; 2]]) -> State {
    State::new(&boxes_desc(at)).unwrap()
}

/// The description of [`boxes`], for variants of its problem (a problem is fixed once built).
fn boxes_desc(at: &[[f64; 2]]) -> SceneDesc {
    SceneDesc {
        categories: 1,
        objects: at
            .iter()
            .enumerate()
            .map(|(i, p)| ObjectDesc {
                id: format!("o{i}"),
                category: 0,
                shape: ShapeDesc::Box { w: 0.05, h: 0.05 },
                pose: [p[0], p[1], 0.0],
                height: None,
            })
            .collect(),
        regions: vec![RegionDesc {
            id: "r0".into(),
            polygon: vec![[-1.0, 1.2], [1.0, 1.2], [1.0, 1.7], [-1.0, 1.7]],
            capacity: vec![100],
        }],
        base: [0.0, -0.1],
        reach: ReachDesc::Annulus([0.2, 2.0]),
        home: None,
        pusher_width: 0.08,
        pusher_thickness: 0.02,
        friction: None,
    }
}

#[test]
fn a_lone_box_is_carried_by_the_push() {
    let scene = boxes(&[[0.0, 0.6]]);
    // Bar front face at y = 0.51: 6 cm behind the box's back face at 0.575.
    let after = Rapier::default().push(&scene, Point::new(0.0, 0.5), Vector::y(), 0.3);
    let moved = after[0].y - 0.6;
    assert!((moved - (0.3 - 0.065)).abs() < 0.01, "moved {moved}");
    assert!(after[0].x.abs() < 0.005, "drifted sideways to {}", after[0].x);
}

#[test]
fn objects_away_from_the_push_do_not_move() {
    let scene = boxes(&[[0.0, 0.6], [0.5, 0.6], [-0.4, 0.9]]);
    let after = Rapier::default().push(&scene, Point::new(0.0, 0.5), Vector::y(), 0.3);
    for i in [1, 2] {
        let p = scene.pose(i);
        assert_eq!(
            (after[i].x.to_bits(), after[i].y.to_bits(), after[i].theta.to_bits()),
            (p.x.to_bits(), p.y.to_bits(), p.theta.to_bits())
        );
    }
}

#[test]
fn a_chain_wakes_objects_beyond_the_swept_strip() {
    // The second box sits beyond the bar's end of travel, so it starts asleep; the first
    // box is pushed into it.
    let scene = boxes(&[[0.0, 0.6], [0.0, 0.68]]);
    let after = Rapier::default().push(&scene, Point::new(0.0, 0.5), Vector::y(), 0.12);
    assert!(after[1].y > 0.68 + 0.02, "the chain did not reach it: {}", after[1].y);
}

#[test]
fn pushes_are_deterministic_and_do_not_interpenetrate() {
    let scene =
        State::new(&generate(&GenParams { n: 80, regions: 2, cluster: 0.9, seed: 4, ..GenParams::default() }).unwrap())
            .unwrap();
    let sim = Rapier::default();
    let (start, d) = (Point::new(0.0, 0.2), Vector::new(0.1, 1.0).normalize());
    let a = sim.push(&scene, start, d, 0.9);
    // A fresh simulator: this one's cache would answer the repeat.
    let b = Rapier::default().push(&scene, start, d, 0.9);
    assert!(a
        .iter()
        .zip(&b)
        .all(|(p, q)| (p.x.to_bits(), p.y.to_bits(), p.theta.to_bits())
            == (q.x.to_bits(), q.y.to_bits(), q.theta.to_bits())));
    // Far below the contract's 3 mm: the final projection separates pressed chains.
    assert_moved_and_apart(&scene, &a, 3, MAX_PENETRATION / 6.0);
}

/// At least `moved` objects moved more than 1 mm, and no two overlap deeper than `depth`.
fn assert_moved_and_apart(scene: &State, poses: &[pushgrasp_core::math::Pose], moved: usize, depth: f64) {
    let n = poses.iter().zip(scene.poses()).filter(|(p, q)| (p.point() - q.point()).norm() > 1e-3).count();
    assert!(n >= moved, "only {n} objects moved");
    let mut after = scene.clone();
    after.set_poses(poses);
    for (i, j) in after.near_pairs(0.0) {
        let d = after.placed(i).penetration_depth(&after.placed(j));
        assert!(d <= depth, "objects {i} and {j} interpenetrate by {d}");
    }
}

#[test]
fn joint_planning_sorts_and_never_loses_an_object() {
    use pushgrasp_core::{cost, is_sorted, plan, Labels, PlanOptions, Reachability, Shapes};
    let sim = Rapier::default();
    for (seed, labels, shapes, t) in [
        (1, Labels::Unlabelled, Shapes::Cubes, 2),
        (2, Labels::Labelled, Shapes::Cubes, 2),
        (3, Labels::Mixed, Shapes::Mixed, 3),
        (4, Labels::Mixed, Shapes::Cubes, 4),
    ] {
        let scene = State::new(
            &generate(&GenParams { n: 20, regions: t, labels, shapes, seed, ..GenParams::default() }).unwrap(),
        )
        .unwrap();
        let p = plan(&scene, &PlanOptions { record_time: false, ..PlanOptions::default() }, &sim);
        assert!(p.solved(), "seed {seed}: {:?}", p.status);
        let mut last = p.initial_cost;
        let mut state = scene.clone();
        for s in &p.steps {
            state.set_poses(&s.state);
            assert!(s.cost_after < last, "seed {seed}: J rose {last} -> {}", s.cost_after);
            assert_eq!(s.cost_after.to_bits(), cost(&state).to_bits());
            match s.action {
                // The executed state is the simulated one.
                pushgrasp_core::Action::Push { .. } => {
                    assert_eq!(s.predicted_cost.to_bits(), s.cost_after.to_bits())
                }
                // A grasp's J comes from the exact move deltas: equal to rounding.
                _ => assert!((s.predicted_cost - s.cost_after).abs() <= 1e-9 * (1.0 + last)),
            }
            assert!(state.poses().iter().all(|p| state.reach().reach(&p.point())), "seed {seed}: an object left reach");
            last = s.cost_after;
        }
        assert!(is_sorted(&state));
        assert!(p.pushes() > 0, "seed {seed}: no push was used");
    }
}

/// The loop a user runs against another engine: the planner predicts with the default
/// physics, a world with other settings and another table friction executes, and the
/// planner replans from what the world did. Completeness must survive the mismatch.
#[test]
fn closed_loop_against_a_mismatched_world_sorts() {
    use pushgrasp_core::{decide, Action, Cost, Labels, PlanOptions, Reachability, Shapes, MAX_PENETRATION};
    use pushgrasp_physics::PhysicsOptions;
    let world = Rapier::new(PhysicsOptions { speed: 0.2, dt: 1.0 / 120.0, solver_iterations: 6, ..Default::default() });
    let planner = Rapier::default();
    let opts = PlanOptions::default();
    for (labels, shapes, n, t, friction) in
        [(Labels::Unlabelled, Shapes::Cubes, 30, 2, 0.3), (Labels::Mixed, Shapes::Mixed, 24, 3, 0.8)]
    {
        let desc = generate(&GenParams { n, regions: t, labels, shapes, seed: 7, ..GenParams::default() }).unwrap();
        let mut scene = State::new(&desc).unwrap();
        let world_scene = State::new(&SceneDesc { friction: Some(friction), ..desc.clone() }).unwrap();
        let mut ee = scene.home();
        let mut actions = 0;
        while Cost::of(&scene).unwrap().total > 0.0 {
            assert!(actions < 3 * n, "{labels:?} N = {n}: not sorted after {actions} actions");
            let (o, _) = decide(&scene, &ee, &opts, &planner).expect("an action lowers J");
            let state = match o.action {
                Action::Grasp { object, to, .. } => {
                    let mut s = scene.poses().to_vec();
                    s[object] = to;
                    s
                }
                Action::Push { start, direction, distance } => {
                    let mut w = world_scene.clone();
                    w.set_poses(scene.poses());
                    world.push(&w, start, direction, distance)
                }
            };
            scene.set_poses(&state);
            ee = o.action.end();
            actions += 1;
            // What the world did must stay a valid scene, for `next` to plan from.
            for i in 0..n {
                assert!(scene.reach().reach(&scene.pose(i).point()), "{labels:?}: action {actions} lost o{i}");
                for j in 0..i {
                    let depth = scene.placed(i).penetration_depth(&scene.placed(j));
                    assert!(depth <= MAX_PENETRATION, "{labels:?}: action {actions} left o{i}, o{j} {depth} deep");
                }
            }
        }
        assert!(actions >= 2, "a scene that needed no work proves nothing");
    }
}

/// A push is played among the objects near it, widening the reach when what moved came
/// near its edge; its outcome is cached by those objects' poses. A hit must be what
/// playing afresh gives, and an object far away must not change the outcome.
#[test]
fn cached_outcomes_are_what_playing_afresh_gives() {
    let bits = |v: &[pushgrasp_core::math::Pose]| -> Vec<[u64; 3]> {
        v.iter().map(|p| [p.x.to_bits(), p.y.to_bits(), p.theta.to_bits()]).collect()
    };
    // A line of boxes the push drives 0.3 m, and one box 1.5 m away.
    let a = boxes(&[[0.0, 0.6], [0.0, 0.66], [0.01, 0.72], [1.5, 0.3]]);
    let mut b = a.clone();
    b.set_pose(3, pushgrasp_core::math::Pose { y: 0.2, ..b.pose(3) });
    let shared = Rapier::default();
    let first = shared.push(&a, Point::new(0.0, 0.5), Vector::y(), 0.3);
    let cached = shared.push(&b, Point::new(0.0, 0.5), Vector::y(), 0.3);
    let fresh = Rapier::default().push(&b, Point::new(0.0, 0.5), Vector::y(), 0.3);
    assert_eq!(bits(&cached), bits(&fresh));
    assert_eq!(bits(&first[..3]), bits(&cached[..3]), "a far box changed the push");
    assert!(first[0].y > 0.8, "the push did not carry the line: {:?}", first[0]);
    // The same push and poses on a table of other friction, or with a wider bar, is
    // another outcome: the cache must not answer it with this one.
    let line = [[0.0, 0.6], [0.0, 0.66], [0.01, 0.72], [1.5, 0.3]];
    let slick = State::new(&SceneDesc { friction: Some(0.05), ..boxes_desc(&line) }).unwrap();
    let wide = State::new(&SceneDesc { pusher_width: 0.3, ..boxes_desc(&line) }).unwrap();
    for other in [&slick, &wide] {
        let cached = shared.push(other, Point::new(0.0, 0.5), Vector::y(), 0.3);
        let fresh = Rapier::default().push(other, Point::new(0.0, 0.5), Vector::y(), 0.3);
        assert_eq!(bits(&cached), bits(&fresh));
    }
    assert_ne!(bits(&shared.push(&slick, Point::new(0.0, 0.5), Vector::y(), 0.3)), bits(&first));
    // A long chain beyond the first reach (`PhysicsOptions::reach` bounding radii) moves
    // end to end: the reach must double.
    let first_reach =
        pushgrasp_physics::PhysicsOptions::default().neighbourhood_radii * 0.05 * std::f64::consts::FRAC_1_SQRT_2;
    let n = ((first_reach + 0.2) / 0.051).ceil() as usize + 2;
    let chain: Vec<[f64; 2]> = (0..n).map(|k| [0.0, 0.6 + 0.051 * k as f64]).collect();
    let scene = boxes(&chain);
    let after = Rapier::default().push(&scene, Point::new(0.0, 0.5), Vector::y(), 0.2);
    let last = n - 1;
    // (A chain this long buckles, so its far end moves less than the bar.)
    assert!(after[last].y > chain[last][1] + 0.01, "the far end of the chain did not move: {:?}", after[last]);
}

/// Thin bodies are not passed through: a 2 mm and a 0.5 mm bar carry a box, and a bar at
/// 2 m/s (44 mm a step at 45 Hz, past the whole plate) carries a 3 mm plate.
#[test]
fn thin_bars_and_plates_are_not_passed_through() {
    let at = [[0.0, 0.6], [0.3, 0.6]];
    let scene = State::new(&SceneDesc { pusher_thickness: 0.002, ..boxes_desc(&at) }).unwrap();
    let after = Rapier::default().push(&scene, Point::new(0.0, 0.55), Vector::y(), 0.3);
    assert!(after[0].y > 0.8, "the box was left behind at {:?}", after[0]);
    let scene = State::new(&SceneDesc { pusher_thickness: 0.0005, ..boxes_desc(&at) }).unwrap();
    let after = Rapier::default().push(&scene, Point::new(0.0, 0.55), Vector::y(), 0.3);
    assert!(after[0].y > 0.8, "the box was left behind by a 0.5 mm bar at {:?}", after[0]);
    // A 3 mm thin plate, met edge on by a fast bar.
    let mut plate = boxes_desc(&[[0.0, 0.6]]);
    plate.objects[0].shape = ShapeDesc::Box { w: 0.05, h: 0.003 };
    let plate = State::new(&plate).unwrap();
    let fast = Rapier::new(pushgrasp_physics::PhysicsOptions { speed: 2.0, ..Default::default() });
    let after = fast.push(&plate, Point::new(0.0, 0.55), Vector::y(), 0.3);
    assert!(after[0].y > 0.8, "the plate was left behind at {:?}", after[0]);
}

/// A bar driven through a packed block presses a long chain together; the final
/// separation must still leave no overlap to speak of (it once stopped after 50 rounds
/// with millimetres left, which the plan checker rejects).
#[test]
fn a_pressed_pile_is_separated() {
    let grid: Vec<[f64; 2]> =
        (0..10).flat_map(|r| (0..10).map(move |c| [-0.3 + 0.0505 * c as f64, 0.45 + 0.0505 * r as f64])).collect();
    let scene = boxes(&grid);
    let after = Rapier::default().push(&scene, Point::new(-0.02, 0.4), Vector::y(), 0.5);
    assert_moved_and_apart(&scene, &after, 20, 2e-4);
}

/// The planner fuzzer (pushgrasp-core's `fuzz`) with pushes played in rapier2d: every plan
/// passes the in-process checks, and no two objects ever overlap by more than a scene
/// allows. `PUSHGRASP_FUZZ_PHYSICS_CASES` sets the number of cases (default 100).
#[test]
fn fuzzed_plans_in_physics_pass_every_check() {
    let cases = std::env::var("PUSHGRASP_FUZZ_PHYSICS_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(100u64);
    let sim = Rapier::default();
    let failures: Vec<String> = (0..cases)
        .filter_map(|seed| pushgrasp_testkit::fuzz::run(3_000_000 + seed, 8, &sim, true).err().map(|e| e.to_string()))
        .collect();
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
}

/// The full-region layer's push rule (`core/src/direct_push.rs`) on rearrangements
/// (`bench rearrange` n = 100): on D = 0.4, seed 1 a push counted as direct when it only
/// raised the count of objects in place cost actions later (110 actions with every push
/// played, 105 with the model filter, against 103 by grasps alone); on D = 0.2, seed 2 the
/// layer with every P_j and the runners-up took 101 against 100. With P alone (and
/// `remaining`'s rule) neither takes more than grasps alone. Fails if the rule goes back to
/// the count alone, or the layer back to every P_j and the runners-up.
#[test]
fn pushes_cost_no_actions_on_a_dense_rearrangement() {
    use pushgrasp_core::{plan, rearrangement, PlanOptions, RearrangeParams};
    for (density, seed) in [(0.4, 1), (0.2, 2)] {
        let inst = rearrangement(&RearrangeParams { n: 100, density, seed, ..RearrangeParams::default() }).unwrap();
        let scene = State::new(&inst.scene).unwrap();
        let sim = Rapier::default();
        let actions = |grasp_only: bool| {
            let p = plan(&scene, &PlanOptions { grasp_only, record_time: false, ..PlanOptions::default() }, &sim);
            assert!(p.solved(), "{:?}", p.status);
            p.steps.len()
        };
        let (full, grasps) = (actions(false), actions(true));
        assert!(full <= grasps, "D = {density}, seed {seed}: full {full} actions, grasps alone {grasps}");
    }
}

/// A push the arm's map offers but Cartesian IK cannot follow to its end (TX90, 200 cubes of
/// 2 cm, seed 4: the sixth decision's push was lost 0.134 m along its line, and the plan
/// ended stuck there) is dropped and the decision made again without it.
#[test]
fn a_push_the_arm_cannot_follow_is_replaced_not_stuck() {
    use pushgrasp_core::{generate_tx90, plan, PlanOptions, Status};
    let params = GenParams { n: 200, size: 0.02, regions: 2, seed: 4, ..GenParams::default() };
    let scene = State::new(&generate_tx90(&params).expect("fits the TX90")).expect("valid");
    let opts = PlanOptions { max_actions: 8, record_time: false, ..PlanOptions::default() };
    let p = plan(&scene, &opts, &Rapier::default());
    assert!(matches!(p.status, Status::OutOfActions { .. }), "{:?} after {} steps", p.status, p.steps.len());
    assert_eq!(p.steps.len(), 8);
    assert!(p.steps.iter().all(|s| s.motion.is_some()), "every step has its joint path");
}

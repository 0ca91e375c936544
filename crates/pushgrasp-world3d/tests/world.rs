//! The 3D world against what it must do: carry a cube with the cup, push a column with the
//! bar, keep the links above the table, agree with the 2D prediction open loop, sort small
//! scenes closed loop, and do the same twice.

use pushgrasp_core::arm::motion::{home_joints, step_motion};
use pushgrasp_core::arm::MotionOptions;
use pushgrasp_core::math::{Point, Pose, Real, Vector};
use pushgrasp_core::Action;
use pushgrasp_core::Session;
use pushgrasp_core::State;
use pushgrasp_core::{generate, generate_tx90, GenParams};
use pushgrasp_core::{plan, PlanOptions};
use pushgrasp_physics::Rapier;
use pushgrasp_world3d::execution::track_for;
use pushgrasp_world3d::{closed_loop, open_loop, Ending, Track, World, WorldOptions};

const ARM_ONE_CUBE: &str = r#"{"format": "pushgrasp-scene/1", "categories": 1,
  "objects": [{"id": "o0", "category": 0, "shape": {"box": [0.05, 0.05]}, "pose": [0.25, 0.25, 0.3]}],
  "regions": [{"id": "r0", "polygon": [[-0.4, 0.45], [-0.05, 0.45], [-0.05, 0.65], [-0.4, 0.65]], "capacity": [1]}],
  "robot": {"base": [0.0, -0.1], "home": [0.0, 0.3], "reach": {"arm": {"model": "tx90"}}},
  "pusher": {"width": 0.08, "thickness": 0.02}}"#;

/// Three cubes in a column along y, touching, before an annulus robot.
const COLUMN: &str = r#"{"format": "pushgrasp-scene/1", "categories": 1,
  "objects": [{"id": "a", "category": 0, "shape": {"box": [0.05, 0.05]}, "pose": [0.0, 0.60, 0.0]},
              {"id": "b", "category": 0, "shape": {"box": [0.05, 0.05]}, "pose": [0.0, 0.65, 0.0]},
              {"id": "c", "category": 0, "shape": {"box": [0.05, 0.05]}, "pose": [0.0, 0.70, 0.0]}],
  "regions": [{"id": "r0", "polygon": [[-0.2, 0.8], [0.2, 0.8], [0.2, 1.0], [-0.2, 1.0]], "capacity": [3]}],
  "robot": {"base": [0.0, 0.0], "reach": {"annulus": [0.2, 1.2]}, "home": [0.0, 0.4]},
  "pusher": {"width": 0.08, "thickness": 0.02}}"#;

fn scene(text: &str) -> State {
    State::new(&pushgrasp_json::parse_scene(text).expect("parses")).expect("valid")
}

fn dist(a: &Pose, b: &Pose) -> Real {
    (a.point() - b.point()).norm()
}

#[test]
fn a_grasp_carries_one_cube_to_its_target() {
    let s = scene(ARM_ONE_CUBE);
    let mut world = World::new(&s, &WorldOptions::default()).expect("world");
    let to = Pose::new(-0.2, 0.55, -0.4);
    let action = Action::Grasp { object: 0, from: s.pose(0), to };
    let track = track_for(&world, &s, &action, &MotionOptions::default()).expect("a joint path");
    assert!(track.pick.is_some() && track.place.is_some(), "the path's pick and place are found");
    let r = world.execute(&track);
    assert_eq!(r.attached, Some(0), "the cup takes the cube");
    let got = world.poses()[0];
    assert!(dist(&got, &to) < 0.002, "set down {:.4} m from its target", dist(&got, &to));
    let turn = pushgrasp_core::arm::reachability::wrap_angle(got.theta - to.theta);
    assert!(turn.abs() < 0.01, "turned as planned (off by {turn} rad)");
    assert!(world.losses().is_empty() && world.knocked().is_empty());
    assert!(world.tilt(0) < 0.01, "upright");
}

#[test]
fn a_bar_push_moves_a_column_of_three_cubes() {
    let s = scene(COLUMN);
    let mut world = World::new(&s, &WorldOptions::default()).expect("world");
    // The bar starts 5 mm short of the first cube and pushes 15 cm along +y.
    let action = Action::Push { start: Point::new(0.0, 0.56), direction: Vector::new(0.0, 1.0), distance: 0.15 };
    let track = track_for(&world, &s, &action, &MotionOptions::default()).expect("a path");
    let before = world.poses();
    world.execute(&track);
    let after = world.poses();
    for (i, (a, b)) in after.iter().zip(&before).enumerate() {
        let dy = a.y - b.y;
        // The bar moves 15 cm from 5 mm short of the first cube: 14.5 cm, and a few mm of
        // sliding after it stops.
        assert!((0.135..=0.155).contains(&dy), "cube {i} moved {dy:.4} m along the push");
        assert!((a.x - b.x).abs() < 0.01, "cube {i} stayed on the line ({:.4})", a.x - b.x);
        assert!(world.tilt(i) < 0.05, "cube {i} upright");
    }
    // The column stays a column: each cube still ahead of the one behind it.
    assert!(after[0].y < after[1].y && after[1].y < after[2].y);
    assert!(world.losses().is_empty() && world.knocked().is_empty());
}

/// The lowest point of every link but the pedestal (which stands on the table) along
/// every step of a closed loop on an arm scene, at every waypoint and halfway between.
#[test]
fn no_link_passes_through_the_table() {
    let desc = generate_tx90(&GenParams { n: 12, seed: 3, ..GenParams::default() }).expect("fits");
    let s = State::new(&desc).expect("valid");
    let p = plan(&s, &PlanOptions { record_time: false, ..PlanOptions::default() }, &Rapier::default());
    let world = World::new(&s, &WorldOptions::default()).expect("world");
    let mut lowest = Real::INFINITY;
    let mut checked = 0;
    for step in &p.steps {
        let m = step.motion.as_ref().expect("arm plans have joints");
        let w = &m.waypoints;
        for k in 0..w.len() {
            let mut qs = vec![w[k].1.clone()];
            if k + 1 < w.len() {
                qs.push(w[k].1.iter().zip(&w[k + 1].1).map(|(a, b)| (a + b) / 2.0).collect());
            }
            for q in qs {
                for (a, b, r, pedestal) in world.link_capsules(&q) {
                    if !pedestal {
                        lowest = lowest.min(a.z.min(b.z) - r);
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked > 1000, "checked {checked} link poses");
    assert!(lowest > 0.0, "a link reaches {lowest:.4} m below the table top");
}

/// Open loop of small arm plans against their 2D prediction. Grasps only: every object
/// within 2 mm of the plan's final state (the planner's grasp prediction is exact). With
/// pushes: each push moves objects as the 2D physics predicted to within a median of 2.5 cm
/// (of the objects either moved more than 1 mm; displacements compared, since open loop
/// carries earlier steps' differences), and the final J within 0.1 of the plan's.
#[test]
fn open_loop_matches_the_2d_prediction() {
    let desc = generate_tx90(&GenParams { n: 8, seed: 1, ..GenParams::default() }).expect("fits");
    let s = State::new(&desc).expect("valid");
    for grasp_only in [true, false] {
        let opts = PlanOptions { grasp_only, record_time: false, ..PlanOptions::default() };
        let p = plan(&s, &opts, &Rapier::default());
        assert!(p.solved());
        let mut world = World::new(&s, &WorldOptions::default()).expect("world");
        let sum = open_loop(&mut world, &s, &p, &MotionOptions::default());
        assert_eq!(sum.actions, p.steps.len());
        // Open loop carries each push's 3D difference into the later steps, so a grasp
        // after pushes may find its object moved (README, "Execution in 3D"): only a
        // grasp-only plan must pick every object where the plan says.
        if grasp_only {
            assert_eq!(sum.missed_grasps, 0);
        }
        assert!(sum.lost.is_empty() && sum.knocked.is_empty(), "{:?} {:?}", sum.lost, sum.knocked);
        let last = &p.steps.last().expect("steps").state;
        let worst = world.poses().iter().zip(last).map(|(a, b)| dist(a, b)).fold(0.0, Real::max);
        if grasp_only {
            assert!(worst < 0.002, "an object ended {worst:.4} m from the plan's final state");
            assert!(sum.solved);
            continue;
        }
        assert!(sum.pushes > 0, "the plan pushes");
        let mut errs = Vec::new();
        let mut plan_before = s.poses().to_vec();
        for (step, r) in p.steps.iter().filter(|st| matches!(st.action, Action::Push { .. })).zip(&sum.push_records) {
            let k = p.steps.iter().position(|x| std::ptr::eq(x, step)).expect("in the plan");
            if k > 0 {
                plan_before = p.steps[k - 1].state.clone();
            }
            for (i, before) in plan_before.iter().enumerate() {
                let got = r.after[i].point() - r.before[i].point();
                let want = r.predicted[i].point() - before.point();
                if got.norm() > 1e-3 || want.norm() > 1e-3 {
                    errs.push((got - want).norm());
                }
            }
        }
        errs.sort_by(Real::total_cmp);
        let median = errs[errs.len() / 2];
        assert!(median < 0.025, "median displacement error {median:.4} m over {} object-pushes", errs.len());
        // Without feedback the plan's pushes are not all where it meant them, so J need not
        // reach the plan's 0 (README, "Execution in 3D"), but most of the way.
        let start = pushgrasp_core::Cost::of(&s).expect("J").total;
        assert!(
            sum.final_cost < 0.25 * start,
            "J {} after the open loop, from {start}, against the plan's {}",
            sum.final_cost,
            p.final_cost()
        );
    }
}

fn closed(s: &State, grasp_only: bool) -> (pushgrasp_world3d::Summary, Vec<pushgrasp_world3d::Frame>) {
    let mut world = World::new(s, &WorldOptions::default()).expect("world");
    world.record_frames(true);
    let opts = PlanOptions { grasp_only, record_time: false, ..PlanOptions::default() };
    let mut session = Session::new(s.clone(), opts, Rapier::default());
    let sum = closed_loop(&mut world, &mut session, 60);
    (sum, world.take_frames())
}

/// A grasp whose cup finds nothing leaves the objects as they were, so the planner may
/// choose it again: the loop then stops, stuck, rather than miss until its action limit
/// (40 here). A cup that reaches no top (`suction_reach` below zero) misses every grasp.
#[test]
fn a_grasp_that_misses_twice_ends_the_loop() {
    let desc = generate_tx90(&GenParams { n: 6, seed: 2, ..GenParams::default() }).expect("fits");
    let s = State::new(&desc).expect("valid");
    let mut world = World::new(&s, &WorldOptions { suction_reach: -1.0, ..WorldOptions::default() }).expect("world");
    let opts = PlanOptions { grasp_only: true, record_time: false, ..PlanOptions::default() };
    let mut session = Session::new(s.clone(), opts, Rapier::default());
    let sum = closed_loop(&mut world, &mut session, 40);
    assert!(!sum.solved);
    // Each grasp missed; the first repeated one ended the loop (a grasp may go to another
    // object first, the arm having moved).
    assert!(
        sum.actions <= 6 && sum.missed_grasps == sum.actions,
        "{} actions, {} missed",
        sum.actions,
        sum.missed_grasps
    );
    match &sum.ending {
        Ending::Stuck(why) => assert!(why.contains("found no object under the cup"), "{why}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn closed_loop_sorts_a_small_arm_scene() {
    let desc = generate_tx90(&GenParams { n: 10, seed: 2, ..GenParams::default() }).expect("fits");
    let s = State::new(&desc).expect("valid");
    let (sum, frames) = closed(&s, false);
    assert!(sum.solved, "not sorted: {:?}, J = {}", sum.ending, sum.final_cost);
    assert!(sum.lost.is_empty(), "lost {:?}", sum.lost);
    assert!(sum.duration > 0.0 && sum.transit > 0.0);
    // One frame per 0.05 s of simulated time (arm motion and settling), the first at 0.
    let t_end = frames.last().expect("frames").t;
    assert!(t_end >= sum.duration - 0.05 && frames[0].t == 0.0);
    assert!(frames.iter().all(|f| f.joints.as_ref().is_some_and(|q| q.len() == 6)));
}

#[test]
fn closed_loop_sorts_a_small_annulus_scene_deterministically() {
    let desc = generate(&GenParams { n: 10, seed: 4, ..GenParams::default() }).expect("generates");
    let s = State::new(&desc).expect("valid");
    let (a, fa) = closed(&s, false);
    assert!(a.solved, "not sorted: {:?}, J = {}", a.ending, a.final_cost);
    assert!(a.lost.is_empty());
    let (b, fb) = closed(&s, false);
    assert_eq!(fa, fb, "the same run twice gives the same frames");
    assert_eq!((a.actions, a.duration.to_bits()), (b.actions, b.duration.to_bits()));
}

#[test]
fn a_floating_track_starts_at_the_tool_and_ends_above_the_action() {
    let s = scene(COLUMN);
    let world = World::new(&s, &WorldOptions::default()).expect("world");
    let action = Action::Push { start: Point::new(0.0, 0.56), direction: Vector::new(0.0, 1.0), distance: 0.15 };
    let t = Track::floating(&world.tool_pose(), &world.heights(), &action, &MotionOptions::default());
    let a = t.tool_at(0.0).translation.vector;
    let b = t.tool_at(t.duration()).translation.vector;
    assert!((a.x, a.y, a.z) == (0.0, 0.4, 0.12));
    assert!((b.x.abs() < 1e-12) && (b.y - 0.71).abs() < 1e-12 && (b.z - 0.12).abs() < 1e-12);
    let _ = home_joints;
    let _ = step_motion;
}

/// A state as the 3D world reports it after a push through a column: the cubes pressed
/// into each other by 3.5-6 mm. The session refuses it as it is; separated, it is a valid
/// state and the planner answers on it (the issue's closed loop that stopped at 3.3 mm).
#[test]
fn a_state_pressed_together_by_contact_is_separated_and_planned_on() {
    let s = scene(COLUMN);
    let pressed = vec![Pose::new(0.0, 0.60, 0.0), Pose::new(0.001, 0.6465, 0.02), Pose::new(0.0, 0.6905, -0.01)];
    let mut session =
        Session::new(s.clone(), PlanOptions { record_time: false, ..PlanOptions::default() }, Rapier::default());
    let refused = session.update(&pressed, None).expect_err("a 3.5 mm overlap is refused as it is");
    assert!(refused.to_string().contains("overlap"), "{refused}");
    let r = s.separated(&pressed);
    assert_eq!(r.moved, 3, "the chain comes apart: {:?}", r.poses);
    assert!(r.deepest > 0.0035 && r.deepest < 0.007, "deepest {}", r.deepest);
    session.update(&r.poses, None).expect("separated, the state is valid");
    assert!(session.decide().is_ok(), "and the planner answers on it");
    // Far deeper than contact presses: left as given, and refused.
    let crushed = vec![Pose::new(0.0, 0.60, 0.0), Pose::new(0.0, 0.63, 0.0), Pose::new(0.0, 0.70, 0.0)];
    let r = s.separated(&crushed);
    assert_eq!((r.moved, r.poses.clone()), (0, crushed.clone()));
    assert!(session.update(&r.poses, None).is_err());
}

/// Three 2 cm cubes, 2 cm tall, touching in a column along y, before an annulus robot.
const SMALL_COLUMN: &str = r#"{"format": "pushgrasp-scene/1", "categories": 1,
  "objects": [{"id": "a", "category": 0, "shape": {"box": [0.02, 0.02]}, "pose": [0.0, 0.60, 0.0]},
              {"id": "b", "category": 0, "shape": {"box": [0.02, 0.02]}, "pose": [0.0, 0.62, 0.0]},
              {"id": "c", "category": 0, "shape": {"box": [0.02, 0.02]}, "pose": [0.0, 0.64, 0.0]}],
  "regions": [{"id": "r0", "polygon": [[-0.2, 0.8], [0.2, 0.8], [0.2, 1.0], [-0.2, 1.0]], "capacity": [3]}],
  "robot": {"base": [0.0, 0.0], "reach": {"annulus": [0.2, 1.2]}, "home": [0.0, 0.4]},
  "pusher": {"width": 0.08, "thickness": 0.02}}"#;

/// 2 cm cubes pushed by the bar at half their height (push_z 1 cm: the rule for small
/// cubes, the bar pressing at mid-height) stay upright and move with the bar; at the
/// default push_z of 2 cm the bar's lower edge is at their tops and leaves them behind.
#[test]
fn two_centimetre_cubes_stay_upright_through_a_push_at_half_their_height() {
    let s = scene(SMALL_COLUMN);
    let options = WorldOptions { height: Some(0.02), ..WorldOptions::default() };
    let action = Action::Push { start: Point::new(0.0, 0.575), direction: Vector::new(0.0, 1.0), distance: 0.15 };
    for (push_z, moves) in [(0.01, true), (0.02, false)] {
        let mut world = World::new(&s, &options).expect("world");
        assert!((0..3).all(|i| world.object_height(i) == 0.02));
        let heights = pushgrasp_core::arm::Heights { push: push_z, ..world.heights() };
        let track = Track::floating(&world.tool_pose(), &heights, &action, &MotionOptions::default());
        let before = world.poses();
        world.execute(&track);
        for (i, (a, b)) in world.poses().iter().zip(&before).enumerate() {
            let dy = a.y - b.y;
            assert!(world.tilt(i) < 0.05, "push_z {push_z}: cube {i} leans {:.3} rad", world.tilt(i));
            if moves {
                assert!((0.13..=0.155).contains(&dy), "push_z {push_z}: cube {i} moved {dy:.4} m");
            } else {
                assert!(dy.abs() < 0.005, "push_z {push_z}: cube {i} moved {dy:.4} m under a bar at its top");
            }
        }
        assert!(world.losses().is_empty());
    }
}

/// The paper's regime on the TX90 in CI (issue 21): 60 cubes of 2 cm, T = 2, closed loop
/// in 3D with the 3D world's margins (`run --world 3d`'s): sorted, nothing lost or knocked.
#[test]
fn a_sixty_cube_tx90_scene_sorts_closed_loop_in_3d() {
    let p = GenParams { n: 60, size: 0.02, seed: 1, ..GenParams::default() };
    let s = State::new(&generate_tx90(&p).expect("fits")).expect("valid");
    let mut world = World::new(&s, &WorldOptions::default()).expect("world");
    let opts = PlanOptions {
        record_time: false,
        reach_margin: pushgrasp_world3d::CLOSED_LOOP_REACH_MARGIN,
        reach_margin_per_metre: pushgrasp_world3d::CLOSED_LOOP_REACH_MARGIN_PER_METRE,
        ..PlanOptions::default()
    };
    let mut session = Session::new(s.clone(), opts, Rapier::default());
    let sum = closed_loop(&mut world, &mut session, 200);
    assert!(sum.solved, "not sorted: {:?}, J = {}", sum.ending, sum.final_cost);
    assert!(sum.lost.is_empty() && sum.knocked.is_empty(), "lost {:?}, knocked {:?}", sum.lost, sum.knocked);
    // Pushes and grasps: fewer actions than one grasp per object.
    assert!(sum.pushes > 0 && sum.actions < 60, "{} actions, {} pushes", sum.actions, sum.pushes);
}

/// A box `depth` deep, 2 cm wider (at least 4 cm, so that its depth is what holds it up),
/// `height` tall, on a table of friction `mu`, before an annulus robot (the floating tool).
fn one_box(depth: Real, height: Real, mu: Real) -> State {
    let width = (depth + 0.02).max(0.04);
    scene(&format!(
        r#"{{"format": "pushgrasp-scene/1", "categories": 1, "friction": {mu},
  "objects": [{{"id": "o0", "category": 0, "shape": {{"box": [{width}, {depth}]}}, "pose": [0.0, 0.6, 0.0], "height": {height}}}],
  "regions": [{{"id": "r0", "polygon": [[-0.2, 0.9], [0.2, 0.9], [0.2, 1.0], [-0.2, 1.0]], "capacity": [1]}}],
  "robot": {{"base": [0.0, 0.0], "reach": {{"annulus": [0.2, 1.2]}}, "home": [0.0, 0.4]}},
  "pusher": {{"width": 0.08, "thickness": 0.02}}}}"#
    ))
}

/// The planner's tipping rule (`pushgrasp_core::tips`) against this world: the shallowest
/// box the rule lets be pushed stays upright through a 15 cm push along its depth, and a
/// box half as deep, which the rule keeps from pushes, tips over (so the world can tip and
/// the rule is needed). Heights, push heights and frictions span examples/tip3d.rs's.
#[test]
fn the_tipping_rule_lets_only_boxes_the_world_keeps_upright_be_pushed() {
    for (height, push_z, mu) in [(0.02, 0.01, 0.5), (0.03, 0.015, 0.3), (0.05, 0.02, 0.8), (0.08, 0.02, 0.5)] {
        let tips = |d: Real| pushgrasp_core::tips(&one_box(d, height, mu).shapes()[0], height, push_z, mu);
        // The shallowest box the rule passes, to 0.1 mm.
        let allowed = (1..1000).map(|k| k as Real * 1e-4).find(|&d| !tips(d)).expect("some depth passes");
        assert!(tips(allowed / 2.0));
        for (depth, tipped) in [(allowed, false), (allowed / 2.0, true)] {
            let s = one_box(depth, height, mu);
            let mut world = World::new(&s, &WorldOptions::default()).expect("world");
            let start = Point::new(0.0, 0.6 - depth / 2.0 - 0.005);
            let action = Action::Push { start, direction: Vector::new(0.0, 1.0), distance: 0.15 };
            let heights = pushgrasp_core::arm::Heights { push: push_z, ..world.heights() };
            let track = Track::floating(&world.tool_pose(), &heights, &action, &MotionOptions::default());
            world.execute(&track);
            let tilt = world.tilt(0);
            assert_eq!(
                tilt > WorldOptions::default().tip_over,
                tipped,
                "height {height}, push_z {push_z}, mu {mu}: a box {:.1} mm deep leans {tilt:.3} rad",
                depth * 1e3
            );
            if !tipped {
                assert!(world.poses()[0].y - 0.6 > 0.1, "the box the rule passes moved with the bar");
            }
        }
    }
}

/// COLUMN with every cube `height` tall.
fn column_of(height: Real) -> State {
    scene(&COLUMN.replace(r#""pose":"#, &format!(r#""height": {height}, "pose":"#)))
}

/// An annulus scene's floating tool pushes below the lowest top: 1.5 cm cubes, under the
/// default 2 cm push height, move with the bar (at 2 cm it passed over them, and closed
/// loops pushed 600 times without moving anything).
#[test]
fn the_floating_tool_pushes_objects_lower_than_the_default_push_height() {
    let s = column_of(0.015);
    assert!((0..3).all(|i| s.height(i) == 0.015));
    assert_eq!(s.push_z(), 0.0075);
    let mut world = World::new(&s, &WorldOptions::default()).expect("world");
    assert_eq!(world.heights().push, 0.0075);
    let action = Action::Push { start: Point::new(0.0, 0.56), direction: Vector::new(0.0, 1.0), distance: 0.15 };
    let track = track_for(&world, &s, &action, &MotionOptions::default()).expect("a path");
    let before = world.poses();
    world.execute(&track);
    for (i, (a, b)) in world.poses().iter().zip(&before).enumerate() {
        assert!(a.y - b.y > 0.13, "cube {i} moved {:.4} m", a.y - b.y);
        assert!(world.tilt(i) < 0.05, "cube {i} upright");
    }
}

/// The floating tool carries an object clear of the others' tops: an 8 cm cube lifted over
/// two more of them (at the default 12 cm travel its bottom swept through them at 4 cm).
#[test]
fn the_floating_tool_carries_a_tall_object_over_the_others() {
    let s = column_of(0.08);
    let mut world = World::new(&s, &WorldOptions::default()).expect("world");
    let to = Pose::new(0.0, 0.9, 0.0);
    let action = Action::Grasp { object: 0, from: s.pose(0), to };
    let track = track_for(&world, &s, &action, &MotionOptions::default()).expect("a path");
    let r = world.execute(&track);
    assert_eq!(r.attached, Some(0), "the cup takes the cube");
    assert!(world.knocked().is_empty() && world.losses().is_empty(), "knocked {:?}", world.knocked());
    assert!(dist(&world.poses()[0], &to) < 0.002, "set down at its target");
    assert!((1..3).all(|i| dist(&world.poses()[i], &s.pose(i)) < 1e-3), "the others stay");
}

/// A push whose bar meets nothing (the world's cubes 1.5 cm tall, the scene's 5 cm, the bar
/// at 2 cm) leaves the state as it was; the planner chooses it again, and the loop stops
/// stuck instead of pushing for ever.
#[test]
fn a_push_that_moves_nothing_twice_ends_the_loop() {
    let s = scene(COLUMN);
    let mut world = World::new(&s, &WorldOptions { height: Some(0.015), ..WorldOptions::default() }).expect("world");
    let opts = PlanOptions { record_time: false, ..PlanOptions::default() };
    let mut session = Session::new(s.clone(), opts, Rapier::default());
    let sum = closed_loop(&mut world, &mut session, 40);
    assert!(!sum.solved);
    assert!(sum.pushes >= 1 && sum.actions <= 4, "{} actions, {} pushes", sum.actions, sum.pushes);
    match &sum.ending {
        Ending::Stuck(why) => assert!(why.contains("moved no object"), "{why}"),
        other => panic!("{other:?}"),
    }
}

/// Objects 8 cm tall on an arm: `gen` raises `transit_z` to 18 cm, so that a carried one
/// clears the others' tops (at the default 12 cm it swept through them: this scene's closed
/// loop knocked 10 objects).
#[test]
fn an_arm_carries_tall_objects_clear_of_each_other() {
    let p = GenParams { n: 20, height: Some(0.08), seed: 3, ..GenParams::default() };
    let s = State::new(&generate_tx90(&p).expect("fits")).expect("valid");
    assert_eq!(s.reach().arm().expect("an arm").heights.transit, 0.18);
    let mut world = World::new(&s, &WorldOptions::default()).expect("world");
    let opts = PlanOptions { record_time: false, ..PlanOptions::default() };
    let mut session = Session::new(s.clone(), opts, Rapier::default());
    let sum = closed_loop(&mut world, &mut session, 60);
    assert!(sum.solved, "not sorted: {:?}", sum.ending);
    assert!(sum.lost.is_empty() && sum.knocked.is_empty(), "lost {:?}, knocked {:?}", sum.lost, sum.knocked);
}

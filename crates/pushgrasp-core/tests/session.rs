//! The warm planning session: its answer is a fresh `next`'s on the same state and
//! end-effector position, bit for bit, it keeps its work between decisions, and a bad
//! update names the field and changes nothing.

mod common;

use proptest::prelude::*;
use pushgrasp_core::math::{Point, Pose, Real, Vector};
use pushgrasp_core::plan::Action;
use pushgrasp_core::planner::{next_action_from, Branching, PlanOptions};
use pushgrasp_core::scene::{Scene, SceneDesc, SceneError};
use pushgrasp_core::session::Session;
use pushgrasp_core::simulate::{KinematicModel, Simulator};

fn opts(h: usize, branching: Branching) -> PlanOptions {
    PlanOptions { horizon: h, branching, record_time: false, ..PlanOptions::default() }
}

/// An action's numbers, bit for bit.
fn bits(next: &Option<(Action, Real)>) -> Option<(Vec<u64>, Option<usize>)> {
    next.as_ref().map(|(a, cost)| {
        let (mut v, object) = match a {
            Action::Grasp { object, from, to } => {
                ([from.x, from.y, from.theta, to.x, to.y, to.theta].map(f64::to_bits).to_vec(), Some(*object))
            }
            Action::Push { start, direction, distance } => {
                ([start.x, start.y, direction.x, direction.y, *distance].map(f64::to_bits).to_vec(), None)
            }
        };
        v.push(cost.to_bits());
        (v, object)
    })
}

/// Executes `action` in a world that is not quite the model: a push's moved objects end
/// up to `slip` metres off the prediction (as another engine would put them), a grasp
/// goes exactly as predicted.
fn execute(scene: &Scene, action: &Action, slip: Real, step: usize) -> Vec<Pose> {
    let mut poses = scene.poses().to_vec();
    match action {
        Action::Grasp { object, to, .. } => poses[*object] = *to,
        Action::Push { start, direction, distance } => {
            poses = KinematicModel.push(scene, *start, *direction, *distance);
            for (k, (p, o)) in poses.iter_mut().zip(scene.poses()).enumerate() {
                if p.point() != o.point() {
                    p.x += slip * (((k + step) % 3) as Real - 1.0);
                }
            }
        }
    }
    poses
}

/// A closed loop: the session answers, the world executes, the session is updated with
/// what happened; at every decision a fresh `next` from the same state and end-effector
/// position must give the same answer, bit for bit. Every third update says where the
/// end effector is (elsewhere than where the action ended); the others let the session
/// assume the last action's end.
/// With `prepare`, the session plans ahead for the predicted state before each update.
fn closed_loop(
    scene: &Scene,
    o: &PlanOptions,
    slip: Real,
    decisions: usize,
    prepare: bool,
) -> Result<usize, TestCaseError> {
    let mut session = Session::new(scene.clone(), o.clone(), KinematicModel);
    let (mut state, mut ee) = (scene.clone(), scene.home());
    for step in 0..decisions {
        prop_assert_eq!(session.ee(), ee);
        let warm = session.next();
        let fresh = next_action_from(&state, &ee, o, &KinematicModel);
        prop_assert_eq!(bits(&warm), bits(&fresh), "decision {}", step);
        let Some((action, _)) = warm else { return Ok(step) };
        if prepare {
            // False when the model's predicted state is not a valid one (the kinematic model
            // lets objects overlap).
            let _ = session.prepare();
        }
        let poses = execute(&state, &action, slip, step);
        let told = (step % 3 == 2).then(|| action.end() + Vector::new(0.05, -0.02));
        if session.update(&poses, told).is_err() {
            // The world left the state invalid (an overlap the slip made): not this test's.
            return Ok(step);
        }
        state = state.with_poses(&poses).expect("the session accepted it");
        ee = told.unwrap_or(action.end());
    }
    Ok(decisions)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// On random scenes, closed loops whose observed states are the predicted ones or
    /// slightly off them, at H = 1, 2, 3 and either branching.
    #[test]
    fn session_answers_as_a_fresh_next(seed in 0u64..1_000_000, h in 1usize..4, best in any::<bool>(), slip in prop_oneof![Just(0.0), Just(0.002)], prepare in any::<bool>()) {
        let scene = common::random_scene(seed, 14);
        let b = if best { Branching::BestPerRegion } else { Branching::All };
        closed_loop(&scene, &opts(h, b), slip, 8, prepare)?;
    }
}

fn field(e: SceneError) -> String {
    match e {
        SceneError::Invalid { field, .. } | SceneError::Infeasible { field, .. } => field,
        other => panic!("{other:?}"),
    }
}

/// Bad updates name the field and leave the session as it was.
#[test]
fn bad_updates_name_the_field_and_change_nothing() {
    let scene = (0..).map(|s| common::random_scene(s, 6)).find(|s| s.objects().len() >= 3).unwrap();
    let o = opts(2, Branching::All);
    let mut session = Session::new(scene.clone(), o.clone(), KinematicModel);
    let first = bits(&session.next());
    let poses = scene.poses().to_vec();
    let with = |i: usize, p: Pose| {
        let mut v = poses.clone();
        v[i] = p;
        v
    };
    let p1 = poses[1];
    let cases: Vec<(Vec<Pose>, Option<Point>, &str)> = vec![
        (poses[..2].to_vec(), None, "poses"),
        (with(1, Pose::new(p1.x, Real::NAN, 0.0)), None, "poses[1][1]"),
        (with(1, Pose::new(p1.x, p1.y, Real::INFINITY)), None, "poses[1][2]"),
        (with(1, Pose::new(50.0, 0.0, 0.0)), None, "poses[1]"),
        (with(2, Pose { theta: 0.3, ..poses[0] }), None, "poses[2]"),
        (poses.clone(), Some(Point::new(0.0, Real::NAN)), "ee[1]"),
    ];
    for (p, ee, want) in cases {
        assert_eq!(field(session.update(&p, ee).unwrap_err()), want);
        assert_eq!(session.scene().poses(), poses);
        assert_eq!(session.ee(), scene.home());
        assert_eq!(bits(&session.next()), first);
    }
}

/// `Scene::with_poses` accepts exactly what `Scene::new` accepts with those poses, and
/// names the same object in its errors.
#[test]
fn with_poses_is_scene_new_with_those_poses() {
    use pushgrasp_core::generate::{generate, GenParams, Shapes};
    use rand::{Rng, SeedableRng};
    let desc = generate(&GenParams {
        n: 40,
        regions: 2,
        shapes: Shapes::Mixed,
        cluster: 1.0,
        seed: 9,
        ..GenParams::default()
    })
    .unwrap();
    let scene = Scene::new(&desc).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let (mut accepted, mut rejected) = (0, 0);
    for _ in 0..300 {
        let mut poses = scene.poses().to_vec();
        for _ in 0..rng.gen_range(1..4) {
            let i = rng.gen_range(0..poses.len());
            let p = &mut poses[i];
            p.x += rng.gen_range(-0.06..0.06);
            p.y += rng.gen_range(-0.06..0.06) * if rng.gen_bool(0.1) { 40.0 } else { 1.0 };
            p.theta += rng.gen_range(-1.0..1.0);
        }
        let mut d: SceneDesc = desc.clone();
        for (o, p) in d.objects.iter_mut().zip(&poses) {
            o.pose = [p.x, p.y, p.theta];
        }
        match (Scene::new(&d), scene.with_poses(&poses)) {
            (Ok(a), Ok(b)) => {
                accepted += 1;
                assert_eq!(a.poses(), b.poses());
            }
            (Err(a), Err(b)) => {
                rejected += 1;
                assert_eq!(field(a).replace("objects[", "poses[").replace("].pose", "]"), field(b));
            }
            (a, b) => panic!("Scene::new {:?} but with_poses {:?}", a.map(|_| ()), b.map(|_| ())),
        }
    }
    assert!(accepted > 50 && rejected > 50, "{accepted} accepted, {rejected} rejected");
}

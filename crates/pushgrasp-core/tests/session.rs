//! The warm planning session: its answer is a fresh `next`'s on the same state and
//! end-effector position, bit for bit, it keeps its work between decisions, and a bad
//! update names the field and changes nothing.

mod common;

use proptest::prelude::*;
use pushgrasp_core::math::{Point, Pose, Real, Vector};
use pushgrasp_core::Action;
use pushgrasp_core::Session;
use pushgrasp_core::{decide, Branching, PlanOptions};
use pushgrasp_core::{KinematicModel, Simulator};
use pushgrasp_core::{SceneDesc, SceneError, State};

/// A decision as the `next` command reports it: the action and the J it is predicted to
/// leave, `None` when there is none.
fn next(decision: Result<(pushgrasp_core::Outcome, bool), pushgrasp_core::NoAction>) -> Option<(Action, Real)> {
    decision.ok().map(|(o, _)| (o.action, o.cost_after))
}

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
fn execute(scene: &State, action: &Action, slip: Real, step: usize) -> Vec<Pose> {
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
    scene: &State,
    o: &PlanOptions,
    slip: Real,
    decisions: usize,
    prepare: bool,
) -> Result<usize, TestCaseError> {
    let mut session = Session::new(scene.clone(), o.clone(), KinematicModel);
    let (mut state, mut ee) = (scene.clone(), scene.home());
    for step in 0..decisions {
        prop_assert_eq!(session.ee(), ee);
        let warm = next(session.decide());
        let fresh = next(decide(&state, &ee, o, &KinematicModel));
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
    let first = bits(&next(session.decide()));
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
        assert_eq!(bits(&next(session.decide())), first);
    }
}

/// `State::with_poses` accepts exactly what `State::new` accepts with those poses, and
/// names the same object in its errors.
#[test]
fn with_poses_is_scene_new_with_those_poses() {
    use pushgrasp_core::{generate, GenParams, Shapes};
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
    let scene = State::new(&desc).unwrap();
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
        match (State::new(&d), scene.with_poses(&poses)) {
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

/// With an observation deadband, objects observed within the tolerance of their predicted
/// pose (every vertex) are taken at it and the others as observed, the answer is a fresh
/// `next`'s on that state, and without a prediction, or at tolerance 0, nothing snaps.
#[test]
fn snapping_takes_near_objects_at_their_predicted_pose() {
    let o = opts(2, Branching::All);
    let mut checked = 0;
    for seed in 0..40 {
        let scene = common::random_scene(seed, 10);
        let tol = 0.001;
        let mut session = Session::new(scene.clone(), o.clone(), KinematicModel).snapping(tol);
        // Before any answer there is no prediction to snap to.
        let mut nudged = scene.poses().to_vec();
        nudged[0].x += tol / 4.0;
        if session.update(&nudged, None).is_err() {
            continue;
        }
        assert_eq!((session.snapped(), session.scene().poses()[0]), (0, nudged[0]));
        let Ok((outcome, _)) = session.decide() else { continue };
        let predicted = outcome.state.clone();
        // The kinematic model lets pushed objects overlap: no state to snap to.
        if scene.with_poses(&predicted).is_err() {
            continue;
        }
        let regions = |p: &Pose| scene.region_of(&p.point());
        let r = |i: usize| scene.shapes()[scene.objects()[i].shape].bounding_radius();
        // Every object off its prediction: inside the tolerance (a shift and a turn whose
        // vertices move at most 0.7 tol), except object `far`, moved 2 tol.
        let far = seed as usize % predicted.len();
        let observed: Vec<Pose> = predicted
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let shift = if i == far { 2.0 * tol } else { 0.4 * tol };
                Pose::new(p.x + shift, p.y - 0.2 * tol, p.theta + 0.1 * tol / r(i))
            })
            .collect();
        if session.update(&observed, None).is_err() {
            continue;
        }
        let got = session.scene().poses();
        let mut snapped = 0;
        for (i, (g, (p, ob))) in got.iter().zip(predicted.iter().zip(&observed)).enumerate() {
            // Near a region's border the observation may lie in other regions: not snapped.
            let snaps = i != far && regions(p) == regions(ob);
            snapped += usize::from(snaps);
            let want = if snaps { p } else { ob };
            assert_eq!(
                [g.x, g.y, g.theta].map(f64::to_bits),
                [want.x, want.y, want.theta].map(f64::to_bits),
                "seed {seed} object {i}"
            );
        }
        assert_eq!(session.snapped(), snapped);
        assert!(snapped + 3 >= predicted.len(), "seed {seed}: {snapped} snapped");
        let state = session.scene().clone();
        assert_eq!(bits(&next(session.decide())), bits(&next(decide(&state, &session.ee(), &o, &KinematicModel))));
        // At tolerance 0 the observed state is the state.
        let mut plain = Session::new(scene.clone(), o.clone(), KinematicModel).snapping(0.0);
        let _ = plain.decide();
        plain.update(&observed, None).expect("accepted above");
        assert_eq!((plain.snapped(), plain.scene().poses()), (0, &observed[..]));
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} scenes checked");
}

/// However large the deadband, an object is not snapped across a region's border: the
/// snapped state is sorted exactly when the observed one is.
#[test]
fn snapping_never_crosses_a_region_border() {
    let o = opts(1, Branching::All);
    let mut checked = 0;
    for seed in 0..60 {
        let scene = common::random_scene(seed, 10);
        let mut probe = Session::new(scene.clone(), o.clone(), KinematicModel);
        let Ok((outcome, _)) = probe.decide() else { continue };
        let predicted = outcome.state.clone();
        // A grasp's prediction is a valid state (a kinematic push's may overlap).
        if !matches!(outcome.action, Action::Grasp { .. }) {
            continue;
        }
        let inside = |p: &Pose| scene.region_of(&p.point()).is_some();
        // The object in a region that the least shift along x takes out of every region.
        let shift_out = |p: &Pose| (1..400).map(|k| k as Real * 5e-4).find(|&s| !inside(&Pose { x: p.x + s, ..*p }));
        let Some((i, s)) = (0..predicted.len())
            .filter(|&i| inside(&predicted[i]))
            .filter_map(|i| shift_out(&predicted[i]).map(|s| (i, s)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
        else {
            continue;
        };
        let mut observed = predicted.clone();
        observed[i].x += s;
        let tol = 2.0 * s;
        let mut session = Session::new(scene.clone(), o.clone(), KinematicModel).snapping(tol);
        let _ = session.decide();
        if session.update(&observed, None).is_err() {
            continue;
        }
        assert_eq!(session.scene().pose(i), observed[i], "seed {seed}: object {i} snapped back into its region");
        // Moved back inside the region, within the deadband, it snaps.
        let mut back = predicted.clone();
        back[i].x += s / 2.0;
        if !inside(&back[i]) || session.update(&back, None).is_err() {
            continue;
        }
        assert_eq!((session.scene().pose(i), session.snapped()), (predicted[i], 1), "seed {seed}");
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} scenes checked");
}

/// A kinematic model that counts the pushes it plays.
#[derive(Default)]
struct Counting(std::sync::atomic::AtomicUsize);

impl Simulator for Counting {
    fn push(&self, scene: &State, start: Point, direction: Vector, distance: Real) -> Vec<Pose> {
        self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        KinematicModel.push(scene, start, direction, distance)
    }
}

/// What the deadband is for: planned ahead, a state observed within it of the prediction
/// (and an end effector near where the action ended) is decided without playing a push,
/// as the predicted state itself is; and its edges: the session's own poses sent back,
/// a NaN or negative tolerance, and a snapped state that would not be valid.
#[test]
fn snapping_finds_the_work_planned_ahead() {
    let o = opts(2, Branching::All);
    let pushes = |s: &Session<Counting>| s.simulator().0.load(std::sync::atomic::Ordering::Relaxed);
    let (mut found, mut fallbacks) = (0, 0);
    for seed in 0..40 {
        let scene = common::random_scene(seed, 10);
        let mut session = Session::new(scene.clone(), o.clone(), Counting::default()).snapping(0.001);
        let Ok((outcome, _)) = session.decide() else { continue };
        if !session.prepare() {
            continue; // the kinematic model's prediction overlaps: nothing to plan ahead for
        }
        let predicted = outcome.state.clone();
        // The session's own poses, sent back with a new end effector: no snap.
        let before = session.scene().poses().to_vec();
        session.update(&before, Some(Point::new(0.3, 0.2))).expect("its own state");
        assert_eq!((session.snapped(), session.scene().poses()), (0, &before[..]));
        let near: Vec<Pose> = predicted.iter().map(|p| Pose::new(p.x + 3e-4, p.y, p.theta)).collect();
        let end = outcome.action.end() + Vector::new(0.0, 4e-4);
        if session.update(&near, Some(end)).is_err() {
            continue;
        }
        if session.scene().poses() != &predicted[..] {
            continue; // an object near a region's border stays as observed
        }
        assert_eq!(session.ee(), outcome.action.end());
        let played = pushes(&session);
        let _ = session.decide();
        assert_eq!(pushes(&session), played, "seed {seed}: the prepared decision played pushes");
        found += 1;
        // A snapped state that is not valid: the object the action moved is seen 15 cm off
        // (in the same regions, within a 16 cm deadband) and the object farthest from it
        // (more than the deadband: it stays) where it was predicted.
        if let Action::Grasp { object, to, .. } = outcome.action {
            let mut wide = Session::new(scene.clone(), o.clone(), Counting::default()).snapping(0.16);
            let _ = wide.decide();
            let far = |i: &usize| (predicted[*i].point() - to.point()).norm();
            let other = (0..predicted.len()).max_by(|a, b| far(a).total_cmp(&far(b))).expect("objects");
            let mut seen = predicted.clone();
            seen[object] = Pose::new(to.x + 0.15, to.y, to.theta);
            seen[other] = to;
            let snaps = scene.region_of(&seen[object].point()) == scene.region_of(&to.point());
            if snaps && far(&other) > 0.3 && scene.with_poses(&seen).is_ok() && wide.update(&seen, None).is_ok() {
                assert_eq!((wide.snapped(), wide.scene().poses()), (0, &seen[..]), "seed {seed}");
                fallbacks += 1;
            }
        }
    }
    assert!(found >= 10, "only {found} prepared states found");
    assert!(fallbacks >= 1, "no invalid snapped state tried");
    for off in [Real::NAN, -0.001] {
        let scene = common::random_scene(1, 10);
        let mut session = Session::new(scene.clone(), o.clone(), KinematicModel).snapping(off);
        let Ok((outcome, _)) = session.decide() else { continue };
        let near: Vec<Pose> = outcome.state.iter().map(|p| Pose::new(p.x + 1e-6, p.y, p.theta)).collect();
        if session.update(&near, None).is_ok() {
            assert_eq!((session.snapped(), session.scene().poses()), (0, &near[..]));
        }
    }
}

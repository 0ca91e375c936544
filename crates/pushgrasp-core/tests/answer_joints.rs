//! A closed loop's answers carry the arm's joint path (FORMATS.md "Commands": `next
//! --joints`, `serve`'s `"joints"`, `Planner.next(joints=...)`): the path of the answer on
//! a plan's state, from that plan's joints, is the plan's step bit for bit; reported
//! joints are checked field by field.

use pushgrasp_core::arm::Motion;
use pushgrasp_core::math::{Point, Real};
use pushgrasp_core::KinematicModel;
use pushgrasp_core::{generate_tx90, GenParams};
use pushgrasp_core::{plan, PlanOptions};
use pushgrasp_core::{Action, Plan, Step};
use pushgrasp_core::{Answer, Session};
use pushgrasp_core::{SceneError, State};

fn opts() -> PlanOptions {
    PlanOptions { record_time: false, max_actions: 5, ..PlanOptions::default() }
}

fn grasp_only() -> PlanOptions {
    PlanOptions { grasp_only: true, ..opts() }
}

fn scene() -> State {
    State::new(&generate_tx90(&GenParams { n: 8, regions: 2, seed: 3, ..GenParams::default() }).unwrap()).unwrap()
}

fn motion_bits(m: &Motion) -> Vec<u64> {
    m.waypoints.iter().flat_map(|(t, q)| std::iter::once(t.to_bits()).chain(q.iter().map(|x| x.to_bits()))).collect()
}

fn action_bits(a: &Action) -> Vec<u64> {
    match a {
        Action::Grasp { object, from, to } => std::iter::once(*object as u64)
            .chain([from.x, from.y, from.theta, to.x, to.y, to.theta].map(f64::to_bits))
            .collect(),
        Action::Push { start, direction, distance } => {
            [start.x, start.y, direction.x, direction.y, *distance].map(f64::to_bits).to_vec()
        }
    }
}

/// The answer is step `s`, bit for bit: action, predicted J, every waypoint.
fn assert_is_step(answer: &Answer, s: &Step, what: &str) {
    assert_eq!(action_bits(&answer.action), action_bits(&s.action), "{what}: action");
    assert_eq!(answer.predicted_cost.to_bits(), s.predicted_cost.to_bits(), "{what}: predicted J");
    let (a, b) = (answer.motion.as_ref().expect("an arm answer has a path"), s.motion.as_ref().expect("an arm step"));
    assert_eq!(motion_bits(a), motion_bits(b), "{what}: joints");
}

fn arm_plan(scene: &State, opts: &PlanOptions) -> Plan {
    let p = plan(scene, opts, &KinematicModel);
    assert!(p.steps.len() >= 3, "{:?}", p.status);
    p
}

/// From home, and then each answer from where the last one ended (no joints reported),
/// the session's answers are the plan's steps: the path starts where the plan's does.
/// Grasps only: the kinematic model's pushes may leave overlaps a session refuses.
#[test]
fn a_closed_loop_answers_the_plans_joint_paths() {
    let scene = scene();
    let p = arm_plan(&scene, &grasp_only());
    let first = arm_plan(&scene, &opts());
    assert!(matches!(first.steps[0].action, Action::Push { .. }));
    assert_is_step(&Session::new(scene.clone(), opts(), KinematicModel).answer().unwrap(), &first.steps[0], "a push");
    let mut session = Session::new(scene.clone(), grasp_only(), KinematicModel);
    for (k, s) in p.steps.iter().enumerate() {
        if k > 0 {
            session.update(&p.steps[k - 1].state, None).unwrap();
        }
        assert_is_step(&session.answer().unwrap(), s, &format!("step {k}"));
    }
}

/// A fresh session on a plan's k-th state, told the joints the plan's step k-1 ended at
/// (with its action's end as `ee`, or alone: the tip is the end effector), answers step k:
/// pushes and grasps (states the kinematic model left overlapping are no valid
/// observation and skipped).
#[test]
fn reported_joints_start_the_path() {
    let scene = scene();
    let mut checked = [0, 0];
    for o in [opts(), grasp_only()] {
        let p = arm_plan(&scene, &o);
        for k in 1..p.steps.len() {
            let before = &p.steps[k - 1];
            let q = before.motion.as_ref().unwrap().end().to_vec();
            let Ok(state) = scene.with_poses(&before.state) else { continue };
            for ee in [Some(before.action.end()), None] {
                let mut session = Session::new(state.clone(), o.clone(), KinematicModel);
                session.update_arm(&before.state, ee, Some(&q)).unwrap();
                assert_eq!(session.joints(), Some(&q[..]));
                assert_is_step(&session.answer().unwrap(), &p.steps[k], &format!("step {k}, ee {ee:?}"));
            }
            checked[usize::from(matches!(p.steps[k].action, Action::Grasp { .. }))] += 1;
        }
    }
    assert!(checked[0] >= 1 && checked[1] >= 2, "pushes and grasps checked: {checked:?}");
}

fn field(e: SceneError) -> String {
    match e {
        SceneError::Invalid { field, .. } | SceneError::Infeasible { field, .. } => field,
        other => format!("{other:?}"),
    }
}

/// Bad joints are refused naming the field, and change nothing: the count, NaN, a joint
/// past its limit, an `ee` 5 cm from the joints' tip; joints in an annulus scene.
#[test]
fn bad_joints_are_refused_by_field_and_change_nothing() {
    let scene = scene();
    let mut session = Session::new(scene.clone(), opts(), KinematicModel);
    let home = session.joints().unwrap().to_vec();
    let poses = scene.poses().to_vec();
    let j = scene.reach().arm().unwrap().arm.chain.joints[4].clone();
    let with = |k: usize, v: Real| {
        let mut q = home.clone();
        q[k] = v;
        q
    };
    let far = scene.home() + pushgrasp_core::math::Vector::new(0.05, 0.0);
    let cases: Vec<(Option<Point>, Vec<Real>, &str)> = vec![
        (None, home[..5].to_vec(), "joints"),
        (None, [&home[..], &[0.0]].concat(), "joints"),
        (None, with(2, f64::NAN), "joints[2]"),
        (None, with(4, j.upper + 0.01), "joints[4]"),
        (None, with(4, j.lower - 0.01), "joints[4]"),
        (Some(far), home.clone(), "ee"),
    ];
    for (ee, q, want) in cases {
        assert_eq!(field(session.update_arm(&poses, ee, Some(&q)).unwrap_err()), want, "{q:?}");
        assert_eq!(session.joints(), Some(&home[..]));
        assert_eq!(session.ee(), scene.home());
    }
    let p = arm_plan(&scene, &opts());
    assert_is_step(&session.answer().unwrap(), &p.steps[0], "after the refusals");

    let annulus = State::new(&pushgrasp_core::generate(&GenParams { n: 5, ..GenParams::default() }).unwrap()).unwrap();
    let mut plain = Session::new(annulus.clone(), opts(), KinematicModel);
    assert_eq!(plain.joints(), None);
    assert_eq!(field(plain.update_arm(annulus.poses(), None, Some(&[0.0; 6])).unwrap_err()), "joints");
    assert_eq!(plain.answer().unwrap().motion, None);
}

//! Running a plan in the world: open loop (a plan's steps as written) and closed loop (a
//! warm planning session asked for each next action from the poses the world shows).

use crate::track::Track;
use crate::world::{Loss, World};
use pushgrasp_core::arm::motion::step_motion;
use pushgrasp_core::arm::{MotionError, MotionOptions};
use pushgrasp_core::math::{Pose, Real};
use pushgrasp_core::Session;
use pushgrasp_core::Simulator;
use pushgrasp_core::State;
use pushgrasp_core::{is_sorted, pose_moved, Cost};
use pushgrasp_core::{Action, Plan};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// A push's 2D prediction against its 3D outcome.
#[derive(Clone, Debug)]
pub struct PushRecord {
    /// Poses before the push, as the planner predicted them after it, as the world left them.
    pub before: Vec<Pose>,
    pub predicted: Vec<Pose>,
    pub after: Vec<Pose>,
    /// J predicted, and J of the world's outcome.
    pub predicted_cost: Real,
    pub cost: Real,
}

/// Why a run stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum Ending {
    /// The observed state is sorted (closed loop), or the plan's steps are done (open loop).
    Done,
    /// The planner has no action that lowers J.
    Stuck(String),
    /// The action limit came first.
    OutOfActions,
    /// Objects were lost (closed loop stops: the state is no valid scene state).
    Lost,
    /// The observed state is no valid scene state (`Session::update`'s error).
    InvalidState(String),
    /// The arm has no joint path for the chosen action.
    NoMotion(String),
    /// The stop flag was set (`pushgrasp run` on Ctrl-C): the run ended at a step boundary.
    Interrupted,
}

/// What a run did (FORMATS.md, `pushgrasp run`'s summary line, and more).
#[derive(Clone, Debug)]
pub struct Summary {
    pub solved: bool,
    pub actions: usize,
    pub grasps: usize,
    pub pushes: usize,
    /// Simulated seconds of arm motion.
    pub duration: Real,
    /// The end effector's planar path length (FORMATS.md's transit, summed).
    pub transit: Real,
    /// J of the final observed state.
    pub final_cost: Real,
    /// Objects lost at the end (scene order), and how.
    pub lost: Vec<(usize, Loss)>,
    /// Objects the arm touched outside an action, and whether a link did (else the tool or
    /// the object on the cup, travelling).
    pub knocked: Vec<usize>,
    pub knocked_by_link: Vec<bool>,
    pub ending: Ending,
    /// Every push's prediction and outcome.
    pub push_records: Vec<PushRecord>,
    /// Seconds inside the world (stepping physics) by its clock (`World::set_clock`, wall
    /// by default), and wall seconds in the planner's decisions.
    pub world_seconds: Real,
    pub planning_seconds: Real,
    /// Grasps whose cup took nothing at the pick.
    pub missed_grasps: usize,
    /// Simulated seconds the world ran: arm motion and the settling after each step.
    pub simulated: Real,
    /// Closed loop: observed states whose contact overlaps were separated before planning
    /// (`State::separated`), and the deepest overlap separated (m).
    pub separations: usize,
    pub deepest_separated: Real,
}

impl Summary {
    fn new() -> Summary {
        Summary {
            solved: false,
            actions: 0,
            grasps: 0,
            pushes: 0,
            duration: 0.0,
            transit: 0.0,
            final_cost: 0.0,
            lost: Vec::new(),
            knocked: Vec::new(),
            knocked_by_link: Vec::new(),
            ending: Ending::Done,
            push_records: Vec::new(),
            world_seconds: 0.0,
            planning_seconds: 0.0,
            missed_grasps: 0,
            simulated: 0.0,
            separations: 0,
            deepest_separated: 0.0,
        }
    }

    /// J and sortedness of the world's state, and what was lost and knocked.
    fn finish(&mut self, world: &World, scene: &State) {
        let state = state_of(scene, &world.poses());
        self.final_cost = Cost::of(&state).map_or(Real::INFINITY, |c| c.total);
        self.lost = world.losses();
        self.knocked = world.knocked().iter().copied().collect();
        self.knocked_by_link = self.knocked.iter().map(|&i| world.knocked_by_link(i)).collect();
        self.solved = self.lost.is_empty() && is_sorted(&state);
        self.simulated = world.time();
    }
}

/// The scene's problem with `poses` as its state, unchecked (J is defined for any poses,
/// also where objects were lost).
fn state_of(scene: &State, poses: &[Pose]) -> State {
    let mut s = scene.clone();
    s.set_poses(poses);
    s
}

/// J of `poses` in `scene`'s problem.
pub fn cost_of(scene: &State, poses: &[Pose]) -> Real {
    Cost::of(&state_of(scene, poses)).map_or(Real::INFINITY, |c| c.total)
}

/// An action bit for bit: a grasp's object and pick pose, or a push's start, direction and
/// distance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ActionKey {
    Grasp(usize, [u64; 3]),
    Push([u64; 5]),
}

impl ActionKey {
    fn of(action: &Action) -> ActionKey {
        match action {
            Action::Grasp { object, from, .. } => ActionKey::Grasp(*object, from.bits()),
            Action::Push { start, direction, distance } => {
                ActionKey::Push([start.x, start.y, direction.x, direction.y, *distance].map(|v| v.to_bits()))
            }
        }
    }
}

/// Whether no object moved between `before` and `after` ([`pose_moved`], the core's test
/// for a push's moved objects): resting bodies settle by less.
fn moved_nothing(before: &[Pose], after: &[Pose]) -> bool {
    !before.iter().zip(after).any(|(a, b)| pose_moved(a, b))
}

/// Why the loop stops when the planner repeats `action`, which moved nothing.
fn repeated(scene: &State, action: &Action) -> String {
    let from = action.start();
    match action {
        Action::Grasp { object, .. } => format!(
            "the grasp of {} found no object under the cup at ({:.4}, {:.4}), and the planner chose it again",
            scene.objects()[*object].id,
            from.x,
            from.y
        ),
        Action::Push { .. } => {
            format!("the push from ({:.4}, {:.4}) moved no object, and the planner chose it again", from.x, from.y)
        }
    }
}

/// Executes one action in the world along `track`, counting it into `s`.
fn act(world: &mut World, s: &mut Summary, action: &Action, track: &Track) {
    let t0 = world.clock();
    let r = world.execute(track);
    s.world_seconds += world.clock() - t0;
    s.actions += 1;
    s.duration += r.duration;
    match action {
        Action::Grasp { .. } => {
            s.grasps += 1;
            s.missed_grasps += usize::from(r.attached.is_none());
        }
        Action::Push { .. } => s.pushes += 1,
    }
}

/// The world's track for `action` from where the tool is now: the arm's joint path
/// (`step_motion` from its current joints), or the floating end effector's.
pub fn track_for(world: &World, scene: &State, action: &Action, opts: &MotionOptions) -> Result<Track, MotionError> {
    match (scene.reach().arm(), world.arm(), world.joints()) {
        (Some(reach), Some(arm), Some(q)) => {
            let m = step_motion(reach, q, action, opts)?;
            Ok(Track::joints(arm, &acting_heights(world, scene, action), action, m))
        }
        _ => Ok(Track::floating(&world.tool_pose(), &floating_heights(world, scene, action), action, opts)),
    }
}

/// [`acting_heights`] for the floating end effector, travelling high enough that an object
/// it carries clears every top by 1 cm (an arm's travel keeps `arm::motion::floor`).
fn floating_heights(world: &World, scene: &State, action: &Action) -> pushgrasp_core::arm::Heights {
    let mut h = acting_heights(world, scene, action);
    if let Action::Grasp { object, .. } = action {
        // The world's own heights (`WorldOptions::height` may set them), which its bodies have.
        let carried = world.object_height(*object);
        h.transit = h.transit.max(world.tallest() + carried + pushgrasp_core::arm::motion::CLEARANCE);
    }
    h
}

/// The world's heights for `action`: a grasp picks and places at its object's own top.
fn acting_heights(world: &World, scene: &State, action: &Action) -> pushgrasp_core::arm::Heights {
    let mut h = world.heights();
    if let Action::Grasp { object, .. } = action {
        h.grasp = scene.height(*object);
    }
    h
}

/// Open loop: the plan's steps as written, each along its `joints` (arm scenes) or the
/// floating end effector's path. A plan from a file must have been read against `scene`.
pub fn open_loop(world: &mut World, scene: &State, plan: &Plan, opts: &MotionOptions) -> Summary {
    open_loop_until(world, scene, plan, opts, &AtomicBool::new(false))
}

/// [`open_loop`], ending before the next step once `stop` is set.
pub fn open_loop_until(
    world: &mut World,
    scene: &State,
    plan: &Plan,
    opts: &MotionOptions,
    stop: &AtomicBool,
) -> Summary {
    open_loop_watched(world, scene, plan, opts, stop, &mut |_, _| {})
}

/// [`open_loop_until`], calling `on_step` after each executed step with its action and the
/// summary so far (`pushgrasp run`'s progress lines).
pub fn open_loop_watched(
    world: &mut World,
    scene: &State,
    plan: &Plan,
    opts: &MotionOptions,
    stop: &AtomicBool,
    on_step: &mut dyn FnMut(&Action, &Summary),
) -> Summary {
    let mut s = Summary::new();
    for (k, step) in plan.steps.iter().enumerate() {
        if stop.load(Ordering::SeqCst) {
            s.ending = Ending::Interrupted;
            break;
        }
        if let (0, Some(m)) = (k, &step.motion) {
            world.set_joints(&m.waypoints[0].1);
        }
        let track = match (&step.motion, world.arm()) {
            (Some(m), Some(arm)) => {
                Track::joints(arm, &acting_heights(world, scene, &step.action), &step.action, m.clone())
            }
            _ => Track::floating(&world.tool_pose(), &floating_heights(world, scene, &step.action), &step.action, opts),
        };
        s.transit += step.action.transit_from(&world.ee());
        let before = world.poses();
        act(world, &mut s, &step.action, &track);
        if matches!(step.action, Action::Push { .. }) {
            let after = world.poses();
            s.push_records.push(PushRecord {
                before,
                predicted: step.state.clone(),
                cost: cost_of(scene, &after),
                after,
                predicted_cost: step.cost_after,
            });
        }
        on_step(&step.action, &s);
    }
    s.finish(world, scene);
    s
}

/// Closed loop: observe the world's poses (and where the tool is), update the session,
/// ask for the next action, build its joint path from the arm's joints now, execute,
/// repeat, until sorted, stuck, out of `max_actions`, or the observed state is no valid
/// scene state (an object lost: off the table, tipped over, out of reach), which stops
/// the loop. Objects knocked but upright and in reach are simply planned on; footprints
/// pressed into each other by contact (up to `MAX_SEPARATED_OVERLAP`) are separated by
/// `State::separated` before the session sees them.
pub fn closed_loop<S: Simulator>(world: &mut World, session: &mut Session<S>, max_actions: usize) -> Summary {
    closed_loop_until(world, session, max_actions, &AtomicBool::new(false))
}

/// [`closed_loop`], ending before the next decision once `stop` is set.
pub fn closed_loop_until<S: Simulator>(
    world: &mut World,
    session: &mut Session<S>,
    max_actions: usize,
    stop: &AtomicBool,
) -> Summary {
    closed_loop_watched(world, session, max_actions, stop, &mut |_, _| {})
}

/// [`closed_loop_until`], calling `on_step` after each executed action with it and the
/// summary so far (`pushgrasp run`'s progress lines).
pub fn closed_loop_watched<S: Simulator>(
    world: &mut World,
    session: &mut Session<S>,
    max_actions: usize,
    stop: &AtomicBool,
    on_step: &mut dyn FnMut(&Action, &Summary),
) -> Summary {
    let scene = session.scene().clone();
    let motion = session.options().motion;
    let mut s = Summary::new();
    // The actions that moved no object since the objects last moved.
    let mut idle: Vec<ActionKey> = Vec::new();
    loop {
        if stop.load(Ordering::SeqCst) {
            s.ending = Ending::Interrupted;
            break;
        }
        let poses = world.poses();
        if !world.losses().is_empty() {
            s.ending = Ending::Lost;
            break;
        }
        // Contact presses objects into each other by a few mm: separated (a rule of the
        // core's, FORMATS.md `run`) rather than refused.
        let separated = scene.separated(&poses);
        if separated.moved > 0 {
            s.separations += 1;
            s.deepest_separated = s.deepest_separated.max(separated.deepest);
        }
        // The arm's joints too where the choice reads them (`PlanOptions::motion_rerank`):
        // the next path starts there.
        let updated = match world.joints().filter(|_| session.options().motion_rerank > 0) {
            Some(q) => session.update_arm(&separated.poses, Some(world.ee()), Some(q)),
            None => session.update(&separated.poses, Some(world.ee())),
        };
        if let Err(e) = updated {
            s.ending = Ending::InvalidState(e.to_string());
            break;
        }
        if s.actions >= max_actions {
            s.ending = Ending::OutOfActions;
            break;
        }
        let t0 = Instant::now();
        let decided = session.decide();
        s.planning_seconds += t0.elapsed().as_secs_f64();
        let outcome = match decided {
            Ok((o, _)) => o,
            Err(reason) => {
                if !is_sorted(session.scene()) {
                    s.ending = Ending::Stuck(reason.to_string());
                }
                break;
            }
        };
        let track = match track_for(world, &scene, &outcome.action, &motion) {
            Ok(t) => t,
            Err(e) => {
                s.ending = Ending::NoMotion(e.to_string());
                break;
            }
        };
        // An action that moved no object (a grasp whose cup found nothing, a push whose bar
        // passed over or beside every object) left the state as it was, so the planner sees
        // it again (from wherever the arm now is): taking it again would repeat for ever.
        let key = ActionKey::of(&outcome.action);
        if idle.contains(&key) {
            s.ending = Ending::Stuck(repeated(&scene, &outcome.action));
            break;
        }
        s.transit += outcome.transit;
        act(world, &mut s, &outcome.action, &track);
        if moved_nothing(&poses, &world.poses()) {
            idle.push(key);
        } else {
            idle.clear();
        }
        if matches!(outcome.action, Action::Push { .. }) {
            let after = world.poses();
            s.push_records.push(PushRecord {
                before: poses,
                predicted: outcome.state,
                cost: cost_of(&scene, &after),
                after,
                predicted_cost: outcome.cost_after,
            });
        }
        on_step(&outcome.action, &s);
    }
    s.finish(world, &scene);
    s
}

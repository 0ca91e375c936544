//! A warm planning session for closed loops (FORMATS.md "Commands": `serve`, the Python
//! `Planner`): the fixed problem, planner options and simulator, and what is worth keeping
//! between decisions.
//!
//! A robot program executes an action, observes, and asks again. A fresh `next` pays the
//! cold start every time; a session keeps the horizon search's memo of expanded states
//! (the next decision's tree starts inside this one's when the observed state is the
//! predicted one) and the simulator, whose own cache (`pushgrasp_physics::Rapier`'s) keeps
//! outcomes of pushes that recur among objects that have not moved. Both are pure functions
//! of their keys, so a session's answer is the answer of a fresh [`crate::decide`] on
//! the same state and end-effector position, bit for bit (tested), only sooner; the one
//! exception is a time budget (`PlanOptions::time_budget`), under which saved time lets the
//! search get further. A world that reports poses up to noise never gives the predicted
//! state bit for bit; [`Session::snapping`] is the opt-in deadband that does.
//!
//! In an arm scene the session also keeps where the arm is, and [`Session::answer`] gives
//! the action's joint path from there, built by the code `plan` builds its steps with
//! (`arm::motion::step_motion`): the answer's path is the plan's step for the same state,
//! end effector and joints, bit for bit (tested). How reported joints and `ee` relate:
//! `arm::start`.

use crate::arm::motion::{home_joints, step_motion, Motion};
use crate::math::{Point, Pose, Real};
use crate::options::PlanOptions;
use crate::outcome::Outcome;
use crate::plan::Action;
use crate::planner::{decide_with, NoAction};
use crate::scene::{SceneError, State, MAX_COORD};
use crate::simulate::Simulator;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// An answer of a closed loop: the action, the J it is predicted to leave, and in an arm
/// scene its joint path from where the arm was.
#[derive(Clone, Debug, PartialEq)]
pub struct Answer {
    /// The action to execute.
    pub action: Action,
    /// J of the state the action is predicted to leave.
    pub predicted_cost: Real,
    /// The arm's joint path through the action (`None` in an annulus scene), from the
    /// session's joints ([`Session::joints`]) to where the next one starts.
    pub motion: Option<Motion>,
}

/// One closed loop's planner: [`Session::update`] with what was observed, then
/// [`Session::decide`] (or [`Session::answer`]).
pub struct Session<S: Simulator> {
    /// The fixed problem with the last observed state.
    scene: State,
    options: PlanOptions,
    simulator: S,
    memo: crate::horizon::Memo,
    /// Where the end effector is for the next decision.
    ee: Point,
    /// Where the last answered action ends: the end effector's position after it, which
    /// an update without `ee` assumes.
    last_end: Option<Point>,
    /// The state the last answered action is predicted to leave.
    last_predicted: Option<Vec<Pose>>,
    last_seconds: Real,
    /// An arm scene's joints for the next answer's path (where the arm is); `None`: above
    /// `ee` at `transit_z`, solved when an answer needs it (`update` without joints, as the
    /// 3D world's loop calls it, pays no IK).
    joints: Option<Vec<Real>>,
    /// Where the last answer's joint path ends (what an update without joints assumes).
    last_joints: Option<Vec<Real>>,
    /// Observed objects within this many metres of their predicted pose are taken at it
    /// (see [`Session::snapping`]); 0: never.
    snap: Real,
    /// How many objects the last update took at their predicted pose.
    snapped: usize,
}

impl<S: Simulator> Session<S> {
    /// A session on `scene`'s problem, its state the scene's poses, the end effector at
    /// `robot.home`; what `options` leave unset is chosen for the scene
    /// ([`PlanOptions::for_scene`]).
    pub fn new(scene: State, options: PlanOptions, simulator: S) -> Session<S> {
        let options = options.for_scene(&scene);
        let ee = scene.home();
        // A valid arm scene reaches home (State::new checks it): where a plan starts.
        let joints = scene.reach().arm().and_then(|a| home_joints(a, &ee).ok());
        Session {
            joints,
            last_joints: None,
            scene,
            options,
            simulator,
            memo: crate::horizon::Memo::default(),
            ee,
            last_end: None,
            last_predicted: None,
            last_seconds: 0.0,
            snap: 0.0,
            snapped: 0,
        }
    }

    /// The session with an observation deadband, so that a world that reports poses up to
    /// noise still meets the work planned ahead: an update takes each object whose reference
    /// point and footprint vertices all lie within `tolerance` metres of where the last
    /// answered action predicted them at the predicted pose, unless that would move its
    /// reference point into or out of a region (the state stays sorted exactly when the
    /// observed one is), and an `ee` within `tolerance` of where that action ends at its end.
    /// If the snapped state is not valid, the observed one is taken whole. Answers are a
    /// fresh `next`'s on the snapped state ([`Session::scene`]). 0 (the default), negative
    /// or NaN: never.
    pub fn snapping(mut self, tolerance: Real) -> Session<S> {
        self.snap = if tolerance > 0.0 { tolerance } else { 0.0 };
        self
    }

    /// How many objects the last [`Session::update`] moved to their predicted pose (see
    /// [`Session::snapping`]); 0 after an update with the session's own poses.
    pub fn snapped(&self) -> usize {
        self.snapped
    }

    /// The problem and its current state.
    pub fn scene(&self) -> &State {
        &self.scene
    }

    /// The planner options every decision uses, chosen for the scene where they were unset.
    pub fn options(&self) -> &PlanOptions {
        &self.options
    }

    /// The simulator that plays pushes.
    pub fn simulator(&self) -> &S {
        &self.simulator
    }

    /// Where the end effector is taken to be for the next decision.
    pub fn ee(&self) -> Point {
        self.ee
    }

    /// In an arm scene, the joints the next answer's path starts from (`None` after an
    /// [`Session::update`] with an `ee` elsewhere than where the last answer ended: then
    /// IK above it at `transit_z`, when answering).
    pub fn joints(&self) -> Option<&[Real]> {
        self.joints.as_deref()
    }

    /// The observed state: every object's pose (scene order), and where the end effector is
    /// (`None`: where the last action [`Session::decide`] answered ends, or, before any,
    /// where it was). The state is checked as a scene's poses are (finite, reachable, no
    /// overlap beyond 3 mm); on an error, which names the field (`poses[3][1]`, `ee[0]`),
    /// the session keeps its previous state. With [`Session::snapping`], objects observed
    /// near their predicted pose are then taken at it.
    pub fn update(&mut self, poses: &[Pose], ee: Option<Point>) -> Result<(), SceneError> {
        self.update_inner(poses, ee, None, false)
    }

    /// [`Session::update`] with, in an arm scene, where the arm is: `joints` (checked: one
    /// per joint, finite, within the limits; errors name `joints` or `joints[k]`) determine
    /// the tool tip, an `ee` given with them must agree within `arm::start::EE_TOLERANCE`
    /// (else an error naming `ee`), and without `ee` their tip is the end effector. An `ee`
    /// without joints puts the arm above it at `transit_z` (IK; unless it is where the last
    /// answer ended, up to the snap tolerance: then at that answer's last joints); neither:
    /// where the last [`Session::answer`] left it (or, without one, above the end effector).
    /// Joints in an annulus scene are an error naming `joints`, and so is an `ee` the arm
    /// cannot be above (naming `ee`).
    pub fn update_arm(&mut self, poses: &[Pose], ee: Option<Point>, joints: Option<&[Real]>) -> Result<(), SceneError> {
        self.update_inner(poses, ee, joints, true)
    }

    /// [`Session::update_arm`]; without `eager`, the IK above an `ee` waits for an answer.
    fn update_inner(
        &mut self,
        poses: &[Pose],
        ee: Option<Point>,
        joints: Option<&[Real]>,
        eager: bool,
    ) -> Result<(), SceneError> {
        let ee = ee.map(|p| checked_point("ee", p)).transpose()?;
        let (ee, joints) = self.arm_at(ee, joints, eager)?;
        let observed = self.scene.with_poses(poses)?;
        // The session's own poses sent back (a line that moves only the end effector) are no
        // observation of the last action: nothing to snap.
        let resent = poses.iter().map(Pose::bits).eq(self.scene.poses().iter().map(Pose::bits));
        (self.scene, self.snapped) = match self.snap_to_prediction(&observed).filter(|_| !resent) {
            Some((snapped, k)) => (snapped, k),
            None => (observed, 0),
        };
        self.ee = ee;
        self.joints = joints;
        Ok(())
    }

    /// The end effector and the arm's joints for the next answer, from what was reported
    /// (see [`Session::update_arm`]).
    fn arm_at(
        &self,
        ee: Option<Point>,
        joints: Option<&[Real]>,
        eager: bool,
    ) -> Result<(Point, Option<Vec<Real>>), SceneError> {
        use crate::arm::start::{agreeing_ee, checked_joints, joints_above, tip_xy};
        let Some(arm) = self.scene.reach().arm() else {
            if joints.is_some() {
                return Err(SceneError::Invalid {
                    field: "joints".into(),
                    problem: "the scene has no arm (its reach is an annulus)".into(),
                });
            }
            return Ok((ee.map_or_else(|| self.last_end.unwrap_or(self.ee), |p| self.snap_ee(p)), None));
        };
        let last = || self.last_end.unwrap_or(self.ee);
        let above = |p: &Point| if eager { joints_above(arm, p).map(Some) } else { Ok(None) };
        Ok(match (ee, joints) {
            (_, Some(q)) => {
                let q = checked_joints(arm, q)?;
                let ee = match ee {
                    Some(p) => agreeing_ee(arm, p, &q)?,
                    None => tip_xy(arm, &q),
                };
                (self.snap_ee(ee), Some(q))
            }
            (Some(p), None) => {
                let ee = self.snap_ee(p);
                match (&self.last_joints, self.last_end) {
                    // At the end of the last answer: its path's end, not a fresh IK branch.
                    (Some(q), Some(end)) if ee.x.to_bits() == end.x.to_bits() && ee.y.to_bits() == end.y.to_bits() => {
                        (ee, Some(q.clone()))
                    }
                    _ => (ee, above(&ee)?),
                }
            }
            (None, None) => match (&self.last_joints, self.last_end) {
                (Some(q), _) => (last(), Some(q.clone())),
                // A decision without a path (`decide`): above where its action ends.
                (None, Some(end)) => (end, None),
                (None, None) => (self.ee, self.joints.clone()),
            },
        })
    }

    /// What a `serve` line or a Python `Planner.next` call observes: [`Session::update_arm`]
    /// with `poses` (`None`: the state as it is), `ee` and `joints`; with none of them, the
    /// session as it is and nothing snapped.
    pub fn observe(
        &mut self,
        poses: Option<&[Pose]>,
        ee: Option<Point>,
        joints: Option<&[Real]>,
    ) -> Result<(), SceneError> {
        match (poses, ee, joints) {
            (None, None, None) => {
                self.snapped = 0;
                Ok(())
            }
            (Some(poses), ee, joints) => self.update_arm(poses, ee, joints),
            (None, ee, joints) => {
                // A copy: `update` replaces the state the poses would be borrowed from.
                let current = self.scene.poses().to_vec();
                self.update_arm(&current, ee, joints)
            }
        }
    }

    /// `ee`, or where the last answered action ends if `ee` is within the snap tolerance of
    /// it (the root's runner-up pushes are memoised by the end effector's position).
    fn snap_ee(&self, ee: Point) -> Point {
        match self.last_end {
            Some(end) if self.snap > 0.0 && (ee - end).norm() <= self.snap => end,
            _ => ee,
        }
    }

    /// The observed state with every object within the snap tolerance of its predicted
    /// pose at that pose, and how many moved; `None` when none did, or when the result is
    /// not a valid state (two objects snapped into each other).
    fn snap_to_prediction(&self, observed: &State) -> Option<(State, usize)> {
        let predicted = self.last_predicted.as_ref().filter(|_| self.snap > 0.0)?;
        let problem = observed.scene();
        let mut poses = observed.poses().to_vec();
        let mut k = 0;
        for (i, (pose, target)) in poses.iter_mut().zip(predicted).enumerate() {
            let (seen, expected) = (problem.placed_at(i, pose), problem.placed_at(i, target));
            // The reference point too: it may lie outside the footprint.
            let near = (pose.point() - target.point()).norm() <= self.snap
                && seen.vertices().iter().zip(expected.vertices()).all(|(a, b)| (a - b).norm() <= self.snap);
            let same_region = observed.region_of(&pose.point()) == observed.region_of(&target.point());
            if near && same_region {
                // Counted by bits: -0.0 and 0.0 are equal poses but different memo keys.
                k += usize::from(pose.bits() != target.bits());
                *pose = *target;
            }
        }
        if k == 0 {
            return None;
        }
        observed.with_poses(&poses).ok().map(|s| (s, k))
    }

    /// [`Session::decide`]'s action and predicted J with, in an arm scene, its joint path from
    /// [`Session::joints`] (`arm::motion::step_motion`, as `plan` builds a step's), whose
    /// end the next update without joints starts from. `Err` says why there is no action:
    /// sorted, stuck, or (`NoAction::Unexecutable`) the arm cannot follow the chosen one,
    /// where a plan would end stuck.
    pub fn answer(&mut self) -> Result<Answer, NoAction> {
        let (o, _) = self.decide()?;
        let unexecutable = |e: &dyn std::fmt::Display| NoAction::Unexecutable { reason: e.to_string() };
        let motion = match self.scene.reach().arm() {
            Some(arm) => {
                let from = match &self.joints {
                    Some(q) => q.clone(),
                    None => crate::arm::start::joints_above(arm, &self.ee).map_err(|e| unexecutable(&e))?,
                };
                Some(step_motion(arm, &from, &o.action, &self.options.motion).map_err(|e| unexecutable(&e))?)
            }
            None => None,
        };
        self.last_joints = motion.as_ref().map(|m| m.end().to_vec());
        Ok(Answer { action: o.action, predicted_cost: o.cost_after, motion })
    }

    /// The decision for the current state from the end effector's position: its outcome
    /// (the action, the J it is predicted to leave, the predicted state, transit) and whether
    /// the time budget ran out; `Err` says why there is no action (sorted, or stuck). The
    /// same as a fresh [`crate::decide`] on this state and position, unless the session's
    /// joints, which `decide` is not given, are read: by `PlanOptions::motion_rerank`, or
    /// where the choice has no joint path from them (then the next choice is taken).
    pub fn decide(&mut self) -> Result<(Outcome, bool), NoAction> {
        // A planning ahead that was stopped is over; this decision runs to its end.
        self.memo.stop_flag().store(false, Ordering::Relaxed);
        let t0 = Instant::now();
        let decision =
            decide_with(&self.scene, &self.ee, &self.options, &self.simulator, &self.memo, self.joints.as_deref());
        self.last_seconds = t0.elapsed().as_secs_f64();
        self.last_end = decision.as_ref().ok().map(|(o, _)| o.action.end());
        self.last_predicted = decision.as_ref().ok().map(|(o, _)| o.state.clone());
        // No path was built: the next update without joints puts the arm above the end.
        self.last_joints = None;
        decision
    }

    /// Plans ahead while the last answered action is being executed: expands the state it
    /// is predicted to leave, from where it ends, as the next decision will if the world
    /// does what was predicted (a grasp set down as planned, a push played as the planner's
    /// physics plays it), and keeps that work. The next decision on that state is then
    /// mostly found, not computed; on any other state it is as without. Takes about one
    /// decision's time and changes no answer; the session's state is untouched. Set, the
    /// [`Session::stopper`] ends it early (what it found so far is kept); preparing again
    /// goes on from there. Returns whether there was anything to prepare.
    pub fn prepare(&self) -> bool {
        let (Some(poses), Some(end)) = (self.last_predicted.as_ref(), self.last_end) else { return false };
        let Ok(predicted) = self.scene.with_poses(poses) else { return false };
        let _ = decide_with(&predicted, &end, &self.options, &self.simulator, &self.memo, None);
        true
    }

    /// The flag that stops a [`Session::prepare`] under way on another thread (`serve`
    /// prepares while it waits for the next line). The next decision clears it.
    pub fn stopper(&self) -> Arc<AtomicBool> {
        self.memo.stop_flag()
    }

    /// Seconds the last decision took, measured inside the session (`update` not counted).
    pub fn last_seconds(&self) -> Real {
        self.last_seconds
    }
}

/// An end-effector position: finite, and on a tabletop.
fn checked_point(field: &str, p: Point) -> Result<Point, SceneError> {
    for (k, v) in [p.x, p.y].into_iter().enumerate() {
        if !v.is_finite() || v.abs() > MAX_COORD {
            return Err(SceneError::Invalid {
                field: format!("{field}[{k}]"),
                problem: format!("{v} is not a finite number within {MAX_COORD:e} m"),
            });
        }
    }
    Ok(p)
}

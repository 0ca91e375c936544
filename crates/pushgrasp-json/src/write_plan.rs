//! Writing plans (`pushgrasp-plan/1`, FORMATS.md "Plan") and `next` answers.
//!
//! Beyond the contract's fields a plan carries `status` (`solved`, `out_of_actions`,
//! `stuck`, `interrupted`), `reason` (why it stopped, unless solved), `action_limit` (when out of
//! actions), `final_cost`, and per step `predicted_cost` and, when the high-level search's
//! time budget ran out for that step, `out_of_time: true`. One step per line.

use crate::values::{line, Layout};
use pushgrasp_core::{arm::Motion, math::Pose, Action, Answer, Plan, State, Status};
use serde::Serialize;

/// The value of the `format` field of a plan.
pub const PLAN_FORMAT: &str = "pushgrasp-plan/1";

#[derive(Serialize)]
#[serde(tag = "type", rename_all = "lowercase")]
enum ActionOut<'a> {
    Grasp { object: &'a str, from: [f64; 3], to: [f64; 3] },
    Push { start: [f64; 2], direction: [f64; 2], distance: f64 },
}

#[derive(Serialize)]
struct StepOut<'a> {
    action: ActionOut<'a>,
    cost_after: f64,
    predicted_cost: f64,
    transit: f64,
    planning_seconds: f64,
    state: Vec<[f64; 3]>,
    /// Only written when the search's time budget ran out for this step.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    out_of_time: bool,
    /// Arm scenes: the joint path `[t, q1, ..]` and its duration.
    #[serde(skip_serializing_if = "Option::is_none")]
    duration: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    joints: Option<Vec<Vec<f64>>>,
}

/// A plan's `rating`.
#[derive(Serialize)]
struct RatingOut {
    rate_by: &'static str,
    per_misplaced: f64,
    refill_runners_up: bool,
}

#[derive(Serialize)]
struct Totals {
    actions: usize,
    grasps: usize,
    pushes: usize,
    transit: f64,
    planning_seconds: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    duration: Option<f64>,
}

#[derive(Serialize)]
struct NextOut<'a> {
    action: Option<ActionOut<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    predicted_cost: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    snapped: Option<usize>,
    /// Arm scenes: the path's duration, the chain's joint names and the path, as a step's.
    #[serde(skip_serializing_if = "Option::is_none")]
    duration: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    joint_names: Option<Vec<&'a str>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    joints: Option<Vec<Vec<f64>>>,
}

/// A joint path as a step holds it: `[t, q1, ..., qn]` per waypoint, bit for bit.
fn waypoints(m: &Motion) -> Vec<Vec<f64>> {
    m.waypoints.iter().map(|(t, q)| std::iter::once(*t).chain(q.iter().copied()).collect()).collect()
}

fn pose(p: &Pose) -> [f64; 3] {
    [num(p.x), num(p.y), angle(p.theta)]
}

/// A number as a plan holds it: never `-0.0`, which is 0 (Rust sums an empty list to -0.0,
/// and a sorted scene's totals came out so).
fn num(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x
    }
}

/// An angle in (-pi, pi]: physics leaves a turned object's angle unwrapped (5.13 rad). An
/// angle already in range is written bit for bit as it is.
fn angle(t: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if (t > -PI && t <= PI) || !t.is_finite() {
        return num(t);
    }
    let r = t.rem_euclid(TAU);
    let r = if r > PI { r - TAU } else { r };
    // Rounding may land on -pi, which belongs to the other end.
    num(if r <= -PI { PI } else { r })
}

fn action<'a>(scene: &'a State, a: &Action) -> ActionOut<'a> {
    match a {
        Action::Grasp { object, from, to } => ActionOut::Grasp {
            object: scene.objects().get(*object).map_or("?", |o| o.id.as_str()),
            from: pose(from),
            to: pose(to),
        },
        Action::Push { start, direction, distance } => ActionOut::Push {
            start: [num(start.x), num(start.y)],
            direction: [num(direction.x), num(direction.y)],
            distance: num(*distance),
        },
    }
}

/// The plan as a `pushgrasp-plan/1` document (ends with a newline). Angles are written in
/// (-pi, pi] and zeros without a sign; non-finite numbers, which JSON cannot hold, as `null`.
pub fn plan_to_json(scene: &State, plan: &Plan) -> String {
    let steps: Vec<StepOut> = plan
        .steps
        .iter()
        .map(|s| StepOut {
            action: action(scene, &s.action),
            cost_after: num(s.cost_after),
            predicted_cost: num(s.predicted_cost),
            transit: num(s.transit),
            planning_seconds: num(s.planning_seconds),
            state: s.state.iter().map(pose).collect(),
            out_of_time: s.out_of_time,
            duration: s.motion.as_ref().map(|m| num(m.duration())),
            joints: s.motion.as_ref().map(waypoints),
        })
        .collect();
    let (status, reason) = match &plan.status {
        Status::Solved => ("solved", None),
        Status::OutOfActions { limit } => ("out_of_actions", Some(format!("stopped at the limit of {limit} actions"))),
        Status::Stuck { reason } => ("stuck", Some(reason.clone())),
        Status::Interrupted => {
            let n = plan.steps.len();
            ("interrupted", Some(format!("interrupted after {n} action{}", if n == 1 { "" } else { "s" })))
        }
        other => ("stuck", Some(format!("{other:?}"))),
    };
    let mut out = Layout::default();
    out.field("format", PLAN_FORMAT);
    out.field("solved", &plan.solved());
    out.field("status", status);
    if let Some(r) = &reason {
        out.field("reason", r);
    }
    if let Status::OutOfActions { limit } = plan.status {
        out.field("action_limit", &limit);
    }
    if let Some(r) = &plan.rating {
        let rate_by = crate::read_options::rate_by_name(r.rate_by);
        out.field(
            "rating",
            &RatingOut { rate_by, per_misplaced: num(r.per_misplaced), refill_runners_up: r.refill_runners_up },
        );
    }
    out.field("initial_cost", &num(plan.initial_cost));
    out.field("final_cost", &num(plan.final_cost()));
    out.list("steps", &steps);
    out.field(
        "totals",
        &Totals {
            actions: plan.steps.len(),
            grasps: plan.grasps(),
            pushes: plan.pushes(),
            transit: num(plan.transit()),
            planning_seconds: num(plan.planning_seconds()),
            duration: scene.reach().arm().map(|_| num(plan.duration())),
        },
    );
    out.finish()
}

/// The answer of `next`: `{"action": ..., "predicted_cost": ...}`, or `{"action": null}`
/// when there is no action to take (one line, with a newline).
pub fn next_to_json(scene: &State, next: Option<&(Action, f64)>) -> String {
    next_snapped_to_json(scene, next, None)
}

/// The answer of a session that snaps observations to its predictions (`serve --snap`):
/// `next`'s, with `"snapped": K`, the number of objects taken at their predicted pose,
/// when `snapped` is given (one line, with a newline).
pub fn next_snapped_to_json(scene: &State, next: Option<&(Action, f64)>, snapped: Option<usize>) -> String {
    let out = match next {
        Some((a, cost)) => NextOut {
            action: Some(action(scene, a)),
            predicted_cost: Some(num(*cost)),
            snapped,
            duration: None,
            joint_names: None,
            joints: None,
        },
        None => {
            NextOut { action: None, predicted_cost: None, snapped, duration: None, joint_names: None, joints: None }
        }
    };
    let mut s = line(&out);
    s.push('\n');
    s
}

/// The answer to a bad request (a `serve` line): `{"error": "...", "field": "..."}`, the
/// field `null` when the problem is not one field's (one line, with a newline).
pub fn error_to_json(error: &str, field: Option<&str>) -> String {
    #[derive(Serialize)]
    struct ErrorOut<'a> {
        error: &'a str,
        field: Option<&'a str>,
    }
    let mut s = line(&ErrorOut { error, field });
    s.push('\n');
    s
}

/// A closed loop's answer (`next`, a `serve` line, `Planner.next`): `next`'s fields, then
/// `"snapped": K` when `snapped` is given, and for an arm scene's action its path as a
/// plan step has it (`"duration"`, `"joints"`) with the chain's `"joint_names"` (the URDF's,
/// or the TX90's `joint_1`..`joint_6`) in between, so that it maps one to one onto a ROS
/// `JointTrajectory` (one line, with a newline).
pub fn answer_to_json(scene: &State, answer: Option<&Answer>, snapped: Option<usize>) -> String {
    let out = match answer {
        Some(a) => NextOut {
            action: Some(action(scene, &a.action)),
            predicted_cost: Some(num(a.predicted_cost)),
            snapped,
            duration: a.motion.as_ref().map(|m| num(m.duration())),
            joint_names: a
                .motion
                .as_ref()
                .and(scene.reach().arm())
                .map(|arm| arm.arm.chain.joints.iter().map(|j| j.name.as_str()).collect()),
            joints: a.motion.as_ref().map(waypoints),
        },
        None => {
            NextOut { action: None, predicted_cost: None, snapped, duration: None, joint_names: None, joints: None }
        }
    };
    let mut s = line(&out);
    s.push('\n');
    s
}

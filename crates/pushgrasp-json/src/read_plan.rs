//! Reading a `pushgrasp-plan/1` document back into a [`Plan`] for its scene (for drawing
//! and checking): object ids become scene indices, the state's length is checked.

use crate::error::JsonError;
use crate::read_options::rate_by_named;
use crate::values::{document, point2, pose3, required, text, Described, Num, Obj};
use crate::write_plan::PLAN_FORMAT;
use pushgrasp_core::arm::{Chain, Motion};
use pushgrasp_core::math::{Point, Pose, Vector};
use pushgrasp_core::State;
use pushgrasp_core::{Action, Plan, Rating, Status, Step};
use serde::Deserialize;

#[derive(Deserialize)]
struct PlanJson {
    solved: Option<bool>,
    status: Option<String>,
    reason: Option<String>,
    action_limit: Option<usize>,
    initial_cost: Option<Num>,
    steps: Option<Vec<Obj<StepJson>>>,
    rating: Option<Obj<RatingJson>>,
}

#[derive(Deserialize)]
struct RatingJson {
    rate_by: Option<String>,
    per_misplaced: Option<Num>,
    refill_runners_up: Option<bool>,
}

impl Described for RatingJson {
    const WHAT: &'static str = "a rating {\"rate_by\", \"per_misplaced\", \"refill_runners_up\"}";
}

/// A plan's optional `rating`, each of its fields required.
fn rating(r: RatingJson) -> Result<Rating, JsonError> {
    let name = required(r.rate_by, || "rating.rate_by".into())?;
    let rate_by = rate_by_named(&name)
        .ok_or_else(|| JsonError::invalid("rating.rate_by", format!("{name:?}: expected \"transit\" or \"time\"")))?;
    let per_misplaced = required(r.per_misplaced, || "rating.per_misplaced".into())?.0;
    let refill_runners_up = required(r.refill_runners_up, || "rating.refill_runners_up".into())?;
    Ok(Rating { rate_by, per_misplaced, refill_runners_up })
}

#[derive(Deserialize)]
struct StepJson {
    action: Option<Obj<ActionJson>>,
    cost_after: Option<Num>,
    predicted_cost: Option<Num>,
    transit: Option<Num>,
    planning_seconds: Option<Num>,
    state: Option<Vec<Vec<Num>>>,
    out_of_time: Option<bool>,
    joints: Option<Vec<Vec<Num>>>,
}

#[derive(Deserialize)]
struct ActionJson {
    #[serde(rename = "type")]
    kind: Option<String>,
    object: Option<String>,
    from: Option<Vec<Num>>,
    to: Option<Vec<Num>>,
    start: Option<Vec<Num>>,
    direction: Option<Vec<Num>>,
    distance: Option<Num>,
}

fn to_pose(p: [f64; 3]) -> Pose {
    Pose::new(p[0], p[1], p[2])
}

impl Described for PlanJson {
    const WHAT: &'static str = "a pushgrasp-plan/1 object";
}

impl Described for StepJson {
    const WHAT: &'static str = "a step {\"action\", \"cost_after\", \"transit\", \"planning_seconds\", \"state\"}";
}

impl Described for ActionJson {
    const WHAT: &'static str = "an action {\"type\": \"grasp\" | \"push\", ...}";
}

/// Parses a plan written for `scene` (by [`crate::plan_to_json`] or anything following the
/// contract). Without a `status` field the status is taken from `solved`.
pub fn parse_plan(scene: &State, text: &str) -> Result<Plan, JsonError> {
    let p: PlanJson = document(text, PLAN_FORMAT)?;
    let solved = required(p.solved, || "solved".into())?;
    let initial_cost = required(p.initial_cost, || "initial_cost".into())?.0;
    let steps = required(p.steps, || "steps".into())?
        .into_iter()
        .enumerate()
        .map(|(s, st)| step(scene, &format!("steps[{s}]"), st.0))
        .collect::<Result<Vec<_>, _>>()?;
    let status = match p.status.as_deref() {
        Some("solved") => Status::Solved,
        Some("out_of_actions") => Status::OutOfActions { limit: p.action_limit.unwrap_or(steps.len()) },
        Some("stuck") => Status::Stuck { reason: p.reason.unwrap_or_default() },
        Some("interrupted") => Status::Interrupted,
        Some(other) => {
            return Err(JsonError::invalid(
                "status",
                format!("unknown status {other:?} (expected solved, out_of_actions, stuck or interrupted)"),
            ))
        }
        None if solved => Status::Solved,
        None => Status::Stuck { reason: p.reason.unwrap_or_else(|| "not solved".into()) },
    };
    if (status == Status::Solved) != solved {
        return Err(JsonError::invalid(
            "solved",
            format!("is {solved} but status is {:?}", p.status.unwrap_or_default()),
        ));
    }
    let rating = p.rating.map(|r| rating(r.0)).transpose()?;
    Ok(Plan { initial_cost, steps, status, rating })
}

/// [`parse_plan`] from bytes, which must be UTF-8.
pub fn parse_plan_bytes(scene: &State, bytes: &[u8]) -> Result<Plan, JsonError> {
    parse_plan(scene, text(bytes)?)
}

fn step(scene: &State, f: &str, s: StepJson) -> Result<Step, JsonError> {
    let a = required(s.action, || format!("{f}.action"))?.0;
    let af = format!("{f}.action");
    let kind = required(a.kind, || format!("{af}.type"))?;
    let action = match kind.as_str() {
        "grasp" => {
            let id = required(a.object, || format!("{af}.object"))?;
            let object = scene.objects().iter().position(|o| o.id == id).ok_or_else(|| {
                JsonError::invalid(format!("{af}.object"), format!("unknown object id {id:?} (not in the scene)"))
            })?;
            let from = pose3(&format!("{af}.from"), &required(a.from, || format!("{af}.from"))?)?;
            let to = pose3(&format!("{af}.to"), &required(a.to, || format!("{af}.to"))?)?;
            Action::Grasp { object, from: to_pose(from), to: to_pose(to) }
        }
        "push" => {
            let start = point2(&format!("{af}.start"), &required(a.start, || format!("{af}.start"))?)?;
            let d = point2(&format!("{af}.direction"), &required(a.direction, || format!("{af}.direction"))?)?;
            let distance = required(a.distance, || format!("{af}.distance"))?.0;
            Action::Push { start: Point::new(start[0], start[1]), direction: Vector::new(d[0], d[1]), distance }
        }
        other => {
            return Err(JsonError::invalid(
                format!("{af}.type"),
                format!("unknown action type {other:?} (expected grasp or push)"),
            ))
        }
    };
    let state = required(s.state, || format!("{f}.state"))?;
    if state.len() != scene.objects().len() {
        return Err(JsonError::invalid(
            format!("{f}.state"),
            format!("has {} poses but the scene has {} objects", state.len(), scene.objects().len()),
        ));
    }
    let state = state
        .iter()
        .enumerate()
        .map(|(i, p)| pose3(&format!("{f}.state[{i}]"), p).map(to_pose))
        .collect::<Result<Vec<_>, _>>()?;
    let cost_after = required(s.cost_after, || format!("{f}.cost_after"))?.0;
    let motion = match (scene.reach().arm(), s.joints) {
        (Some(arm), Some(w)) => Some(motion(&format!("{f}.joints"), &arm.arm.chain, &w)?),
        (Some(_), None) => return Err(JsonError::missing(format!("{f}.joints"))),
        (None, _) => None,
    };
    Ok(Step {
        action,
        cost_after,
        predicted_cost: s.predicted_cost.map_or(cost_after, |c| c.0),
        transit: required(s.transit, || format!("{f}.transit"))?.0,
        planning_seconds: required(s.planning_seconds, || format!("{f}.planning_seconds"))?.0,
        state,
        out_of_time: s.out_of_time.unwrap_or(false),
        motion,
    })
}

/// A step's joint path `[[t, q1, ..], ..]`: one joint per chain joint, finite, within the
/// limits, times strictly increasing from where they start.
fn motion(f: &str, chain: &Chain, w: &[Vec<Num>]) -> Result<Motion, JsonError> {
    let n = chain.dof();
    if w.is_empty() {
        return Err(JsonError::invalid(f, "has no waypoint"));
    }
    let mut waypoints: Vec<(f64, Vec<f64>)> = Vec::with_capacity(w.len());
    for (k, p) in w.iter().enumerate() {
        let wf = format!("{f}[{k}]");
        if p.len() != n + 1 {
            return Err(JsonError::invalid(wf, format!("needs [t, q1..q{n}] ({} numbers), found {}", n + 1, p.len())));
        }
        let t = p[0].0;
        if !t.is_finite() || waypoints.last().is_some_and(|l| t <= l.0) {
            return Err(JsonError::invalid(wf, format!("time {t} does not come after the waypoint before")));
        }
        let q: Vec<f64> = p[1..].iter().map(|v| v.0).collect();
        for (j, (v, joint)) in q.iter().zip(&chain.joints).enumerate() {
            if !(v.is_finite() && *v >= joint.lower - 1e-6 && *v <= joint.upper + 1e-6) {
                return Err(JsonError::invalid(
                    format!("{wf}[{}]", j + 1),
                    format!("{v} is outside joint {}'s limits [{}, {}]", joint.name, joint.lower, joint.upper),
                ));
            }
        }
        waypoints.push((t, q));
    }
    Ok(Motion { waypoints })
}

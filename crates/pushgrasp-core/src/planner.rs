//! The planning loop: choose an action, execute it, repeat until sorted (paper Alg. 1 with
//! H = 1 and grasps only, until the push planner lands).

use crate::cost::{is_sorted, Cost};
use crate::grasp::{plan_grasps, GraspOptions};
use crate::math::{Point, Real};
use crate::plan::{Action, Plan, Status, Step};
use crate::scene::Scene;
use std::time::Instant;

/// Options of a planning run.
#[derive(Clone, Debug)]
pub struct PlanOptions {
    /// Stop after this many actions.
    pub max_actions: usize,
    /// Use grasps only (the only mode until the push planner lands).
    pub grasp_only: bool,
    /// High-level horizon H (1 = greedy).
    pub horizon: usize,
    /// Seed for anything random (ties are broken deterministically, not randomly).
    pub seed: u64,
    /// Record planning time (off for bit-for-bit reproducible plans).
    pub record_time: bool,
    pub grasp: GraspOptions,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self { max_actions: 1000, grasp_only: true, horizon: 1, seed: 0, record_time: true, grasp: GraspOptions::default() }
    }
}

/// The next action for the scene's state and the J it is predicted to leave, or `None`
/// when no action lowers J (sorted, or stuck).
pub fn next_action(scene: &Scene, opts: &PlanOptions) -> Option<(Action, Real)> {
    decide(scene, opts).ok()
}

/// Why no action was found.
fn stuck_reason(scene: &Scene, cost: &Cost) -> String {
    let misplaced = (0..scene.objects.len()).filter(|&i| cost.share(i) > 0.0).count();
    format!(
        "no grasp lowers J = {:.6}: {misplaced} objects are not in place, and no free, reachable \
         placement in a region (or buffer location) takes any of them",
        cost.total
    )
}

fn decide(scene: &Scene, opts: &PlanOptions) -> Result<(Action, Real), String> {
    let cost = Cost::of(scene).ok_or_else(|| "capacities cannot hold the objects".to_string())?;
    if cost.total <= 0.0 {
        return Err("already sorted".into());
    }
    let g = plan_grasps(scene, &cost, &opts.grasp);
    match g.overall {
        Some(g) => Ok((Action::Grasp { object: g.object, from: g.from, to: g.to }, g.cost_after)),
        None => Err(stuck_reason(scene, &cost)),
    }
}

/// Applies an action to the scene's state (a grasp teleports the object: lift, set down).
pub fn execute(scene: &mut Scene, action: &Action) {
    match action {
        Action::Grasp { object, to, .. } => scene.objects[*object].pose = *to,
        Action::Push { .. } => unreachable!("pushes are not planned yet"),
    }
}

/// Plans and executes from the scene's state until sorted, stuck or out of actions.
pub fn plan(scene: &Scene, opts: &PlanOptions) -> Plan {
    let mut state = scene.clone();
    let initial_cost = crate::cost::cost(&state);
    let mut steps = Vec::new();
    let mut ee: Point = state.home;
    let status = loop {
        if is_sorted(&state) {
            break Status::Solved;
        }
        if steps.len() >= opts.max_actions {
            break Status::OutOfActions { limit: opts.max_actions };
        }
        let t0 = Instant::now();
        let (action, predicted_cost) = match decide(&state, opts) {
            Ok(x) => x,
            Err(reason) => break Status::Stuck { reason },
        };
        let planning_seconds = if opts.record_time { t0.elapsed().as_secs_f64() } else { 0.0 };
        execute(&mut state, &action);
        let transit = action.transit_from(&ee);
        ee = action.end();
        steps.push(Step { cost_after: crate::cost::cost(&state), predicted_cost, transit, planning_seconds, state: state.poses(), action });
    };
    Plan { initial_cost, steps, status }
}

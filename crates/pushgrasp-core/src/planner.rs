//! The planning loop: choose an action, execute it, repeat until sorted (paper Alg. 1 with
//! H = 1 and grasps only, until the push planner lands).

use crate::plan::{Action, Plan, Status};
use crate::scene::Scene;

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
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self { max_actions: 1000, grasp_only: true, horizon: 1, seed: 0, record_time: true }
    }
}

/// The next action for the scene's state and the J it is predicted to leave, or `None`
/// when no action lowers J (sorted, or stuck).
pub fn next_action(scene: &Scene, opts: &PlanOptions) -> Option<(Action, f64)> {
    let _ = (scene, opts);
    None
}

/// Plans and executes from the scene's state until sorted, stuck or out of actions.
pub fn plan(scene: &Scene, opts: &PlanOptions) -> Plan {
    let _ = opts;
    Plan { initial_cost: crate::cost::cost(scene), steps: Vec::new(), status: Status::Stuck { reason: "not yet implemented".into() } }
}

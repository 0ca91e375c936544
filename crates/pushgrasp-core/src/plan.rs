//! Steps and plans: the planner's output vocabulary (FORMATS.md, pushgrasp-plan/1), with
//! the actions of `action.rs` re-exported.

pub use crate::action::Action;
use crate::arm::Motion;
use crate::math::{Pose, Real};

/// One executed step.
#[derive(Clone, Debug)]
pub struct Step {
    /// The action executed.
    pub action: Action,
    /// J of `state`.
    pub cost_after: Real,
    /// The planner's prediction of J after the action, before it was executed.
    pub predicted_cost: Real,
    /// End-effector transit of the step: from where the last step ended to the action's
    /// start, plus the action's own motion (metres, note 13).
    pub transit: Real,
    /// Wall-clock seconds the decision took (0 with `PlanOptions::record_time` off).
    pub planning_seconds: Real,
    /// Every object's pose after the step, in scene order.
    pub state: Vec<Pose>,
    /// The search's time budget ran out and the best action found so far was taken.
    pub out_of_time: bool,
    /// The arm's joint path through the step (arm scenes only).
    pub motion: Option<Motion>,
}

/// How a planning run ended.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Status {
    /// The last state is sorted.
    Solved,
    /// The action limit was reached first.
    OutOfActions {
        /// `PlanOptions::max_actions`.
        limit: usize,
    },
    /// No action lowers J; `reason` says why (e.g. every region is full).
    Stuck {
        /// Why, in words.
        reason: String,
    },
    /// The caller asked the run to stop (`planner::Control::stop`, e.g. on Ctrl-C); the
    /// steps so far were executed.
    Interrupted,
}

/// A plan: the steps in execution order and how it ended.
#[derive(Clone, Debug)]
pub struct Plan {
    /// J of the scene's state before the first step.
    pub initial_cost: Real,
    /// The executed steps, in order.
    pub steps: Vec<Step>,
    /// How the run ended.
    pub status: Status,
    /// How the plan's actions were rated, as the options were chosen for its scene; `None`
    /// for the low level alone (no J_rate) and for a plan not made by `plan`.
    pub rating: Option<crate::rating::Rating>,
}

impl Plan {
    /// Whether the run ended sorted.
    pub fn solved(&self) -> bool {
        self.status == Status::Solved
    }

    /// The number of grasps.
    pub fn grasps(&self) -> usize {
        self.steps.iter().filter(|s| matches!(s.action, Action::Grasp { .. })).count()
    }

    /// The number of pushes.
    pub fn pushes(&self) -> usize {
        self.steps.len() - self.grasps()
    }

    /// End-effector transit summed over the steps (metres).
    pub fn transit(&self) -> Real {
        self.steps.iter().map(|s| s.transit).sum()
    }

    /// Planning time summed over the steps (seconds).
    pub fn planning_seconds(&self) -> Real {
        self.steps.iter().map(|s| s.planning_seconds).sum()
    }

    /// Seconds of arm motion over all steps (0 for an annulus scene, which has no arm).
    pub fn duration(&self) -> Real {
        self.steps.iter().filter_map(|s| s.motion.as_ref()).map(Motion::duration).sum()
    }

    /// J of the last state (the initial J for a plan without steps).
    pub fn final_cost(&self) -> Real {
        self.steps.last().map_or(self.initial_cost, |s| s.cost_after)
    }
}

//! The options of a planning run (the decision's, the low-level planners', the search's)
//! and the high-level search's branching.

use crate::arm::MotionOptions;
use crate::grasp::GraspOptions;
use crate::math::Real;
use crate::push::PushOptions;

/// Options of a planning run.
#[derive(Clone, Debug)]
pub struct PlanOptions {
    /// Stop after this many actions.
    pub max_actions: usize,
    /// Use grasps only (the paper's baseline).
    pub grasp_only: bool,
    /// No high level (the paper's "H = 1" of its second experiment): G or P, whichever
    /// the low-level planners say reduces J more (a push by its kinematic model), with no
    /// region-focused actions, no transit and no physics in the choice.
    pub low_level_only: bool,
    /// High-level horizon H (1 = greedy).
    pub horizon: usize,
    /// Record planning time (off for bit-for-bit reproducible plans).
    pub record_time: bool,
    /// The grasp planner's options.
    pub grasp: GraspOptions,
    /// The push planner's options. Its `alternatives` is the pool of runner-up pushes the
    /// greedy step picks `runners_up` from (0, the default: `RUNNER_UP_POOL` x
    /// `runners_up`); decisions that play no runner-up ask for none.
    pub push: PushOptions,
    /// Which actions the high-level search branches on (H > 1).
    pub branching: Branching,
    /// Seconds the search may take per decision; when it runs out, the best action found
    /// so far is taken (and the step says so).
    pub time_budget: Option<Real>,
    /// Runner-up pushes the greedy step (H = 1, and the root of a search) plays in
    /// physics besides P and every P_j: of the `RUNNER_UP_POOL` x this many next best
    /// overall pushes by model reduction, those with the best model J_rate (reduction per
    /// transit from the end effector). The model ranks pushes but physics decides: a push
    /// the model puts lower often does better in physics, or costs less transit.
    pub runners_up: usize,
    /// A push is only taken if every object it moves ends, as predicted, this far (m)
    /// inside the reachable set (or, if it started nearer the edge, reachable): a real push,
    /// or another engine's, differs from the prediction, and an object it leaves out of
    /// reach is lost (and makes the observed state invalid for `next`).
    pub reach_margin: Real,
    /// And, on top of `reach_margin`, this many metres per metre of the push's distance (0:
    /// the margin alone). A long push through a pile differs from its prediction the more
    /// the longer it is (in the 3D world 5 cm cubes ended up to 0.34 m further along after
    /// a 0.83 m push, docs/results/large3d.md), so what it moves must end that much further
    /// inside. Per metre of push, not per object size: the overshoot is the pile's.
    pub reach_margin_per_metre: Real,
    /// Use both cores: the search's first-level branches, the grasp and push planners side
    /// by side, the push planner's directions (with `push.parallel`) and the candidate pushes'
    /// physics (same result as serial).
    pub parallel: bool,
    /// Speed limits of an arm's joint paths (arm scenes), and of the end effector's
    /// Cartesian path when J_rate is by time.
    pub motion: MotionOptions,
    /// What J_rate divides a cost reduction by: metres of transit (the paper's metric, the
    /// default) or seconds of motion.
    pub rate_by: RateBy,
    /// Metres of J each object outside its assigned region adds in the greedy step's
    /// choice (H = 1; 0, the default: the paper's J_rate): an object left a few
    /// millimetres short of its region costs a whole further action ([`crate::stragglers`]).
    pub per_misplaced: Real,
    /// With J_rate by time in an arm scene whose joints are known (`plan`, a `Session`):
    /// how many of the best candidates by estimated seconds the greedy step (H = 1) rates
    /// again by the seconds of their real joint paths ([`crate::motion_rank`]); 0, the
    /// default: the estimate alone. A [`crate::decide`] knows no joints, so there (and in a
    /// `Session` told no joints, before its first answer) the estimate alone decides.
    pub motion_rerank: usize,
    /// Where physics or the reach margins refuse some of the `runners_up` pushes played,
    /// play the pool's next ones by model J_rate in their place until that many are taken
    /// or the pool is spent (false, the default: the first `runners_up` of the pool alone).
    /// In the 3D loop's margins most of a pool near the regions can be long pushes the
    /// wide band refuses, and which of the rest are weighed then depends on how many
    /// refused ones the rating ranks first (docs/results/large3d.md, "Refused runners-up").
    pub refill_runners_up: bool,
}

/// J_rate's denominator (§6 uses transit).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RateBy {
    /// Metres of end-effector transit from where the arm is (Eq. transit).
    #[default]
    Transit,
    /// Seconds of motion from where the arm is, estimated ([`crate::seconds_in`]).
    Time,
}

/// The high-level search's branching (paper §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Branching {
    /// G and P, and G_j and P_j for every region j.
    All,
    /// The paper's cheaper variant: per region only the better (by J_rate) of G_j and P_j.
    BestPerRegion,
    /// The paper's tree exactly (Alg. 1, branching 2T): G_j and P_j for every region j, no
    /// G or P, and the root does not weigh the greedy step's choice (no runners-up). Only
    /// when no region-focused action lowers J at the root does the step fall back to the
    /// greedy choice, outside the tree.
    Paper,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            max_actions: 1000,
            grasp_only: false,
            low_level_only: false,
            horizon: 1,
            record_time: true,
            grasp: GraspOptions::default(),
            push: PushOptions::default(),
            branching: Branching::All,
            time_budget: None,
            runners_up: 16,
            // A long push's outcome differs by millimetres between engines: in closed loop
            // against a differently set rapier (examples/closed_loop.rs), an object ended
            // 2.9 mm out of reach with no margin.
            reach_margin: 0.02,
            reach_margin_per_metre: 0.0,
            parallel: true,
            motion: MotionOptions::default(),
            rate_by: RateBy::Transit,
            per_misplaced: 0.0,
            motion_rerank: 0,
            refill_runners_up: false,
        }
    }
}

impl PlanOptions {
    /// The push planner's options for a decision: `alternatives` runners-up by model
    /// reduction, and parallel only where the plan is.
    pub(crate) fn push_options(&self, alternatives: usize) -> PushOptions {
        PushOptions { alternatives, parallel: self.parallel && self.push.parallel, ..self.push.clone() }
    }
}

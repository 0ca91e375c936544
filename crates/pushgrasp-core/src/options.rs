//! The options of a planning run (the decision's, the low-level planners', the search's)
//! and the high-level search's branching.

use crate::arm::MotionOptions;
use crate::grasp::GraspOptions;
use crate::math::Real;
use crate::push::PushOptions;
pub use crate::rating::{RateBy, Rating};
use crate::scene::State;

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
    /// What J_rate divides a cost reduction by: metres of transit (the paper's metric) or
    /// seconds of motion; `None` leaves it to the scene ([`PlanOptions::for_scene`]).
    pub rate_by: Option<RateBy>,
    /// Metres of J each object outside its assigned region adds in the greedy step's
    /// choice (H = 1; 0: the paper's J_rate): an object left a few millimetres short of its
    /// region costs a whole further action ([`crate::stragglers`]); `None` leaves it to the
    /// scene ([`PlanOptions::for_scene`]).
    pub per_misplaced: Option<Real>,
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
    /// `None` leaves it to the scene ([`PlanOptions::for_scene`]).
    pub refill_runners_up: Option<bool>,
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
            rate_by: None,
            per_misplaced: None,
            motion_rerank: 0,
            refill_runners_up: None,
        }
    }
}

impl PlanOptions {
    /// These options with what they leave unset (`None`) chosen for `scene`. Where the scene
    /// has an arm, is not fully labelled (C ≠ N) and the plan pushes (neither `grasp_only`
    /// nor `low_level_only`): [`Rating::ARM`], J_rate by time, 0.05 m per misplaced object and
    /// refilled runners-up, a departure from the paper's J_rate. On an arm, seconds are what
    /// a plan costs: over `bench execute`'s 24 unlabelled closed loops in 3D these three cut
    /// the full planner's seconds by 21% (TX90) and 11% (UR10) against the paper's rule
    /// (docs/results/large3d.md, session 23). Elsewhere [`Rating::PAPER`]: transit, 0, no refill.
    /// Grasps alone by time were 0.2-0.6% slower in the same loops; in fully labelled scenes,
    /// where the full-region layer decides, the three changed the arm's seconds by -1.2% to
    /// +1.1% (2D and 3D), no gain, and issue 22 asks those plans no worse than before.
    pub fn for_scene(&self, scene: &State) -> PlanOptions {
        let labelled = scene.categories() == scene.objects().len();
        let arm = scene.reach().arm().is_some() && !labelled && !self.grasp_only && !self.low_level_only;
        let unset = if arm { Rating::ARM } else { Rating::PAPER };
        PlanOptions {
            rate_by: Some(self.rate_by.unwrap_or(unset.rate_by)),
            per_misplaced: Some(self.per_misplaced.unwrap_or(unset.per_misplaced)),
            refill_runners_up: Some(self.refill_runners_up.unwrap_or(unset.refill_runners_up)),
            ..self.clone()
        }
    }

    /// These options with all three of `rating` set.
    pub fn rated(self, rating: Rating) -> PlanOptions {
        PlanOptions {
            rate_by: Some(rating.rate_by),
            per_misplaced: Some(rating.per_misplaced),
            refill_runners_up: Some(rating.refill_runners_up),
            ..self
        }
    }

    /// The rating these options decide by (what they leave unset: the paper's).
    pub fn rating(&self) -> Rating {
        Rating {
            rate_by: self.rate_by(),
            per_misplaced: self.per_misplaced(),
            refill_runners_up: self.refill_runners_up(),
        }
    }

    /// What J_rate divides by (unset: transit, the paper's; [`PlanOptions::for_scene`]
    /// sets it before a plan reads it).
    pub fn rate_by(&self) -> RateBy {
        self.rate_by.unwrap_or(Rating::PAPER.rate_by)
    }

    /// Metres of J per misplaced object in the greedy step's rating (unset: 0).
    pub fn per_misplaced(&self) -> Real {
        self.per_misplaced.unwrap_or(Rating::PAPER.per_misplaced)
    }

    /// Whether refused runners-up are refilled (unset: no).
    pub fn refill_runners_up(&self) -> bool {
        self.refill_runners_up.unwrap_or(Rating::PAPER.refill_runners_up)
    }

    /// The push planner's options for a decision: `alternatives` runners-up by model
    /// reduction, and parallel only where the plan is.
    pub(crate) fn push_options(&self, alternatives: usize) -> PushOptions {
        PushOptions { alternatives, parallel: self.parallel && self.push.parallel, ..self.push.clone() }
    }
}

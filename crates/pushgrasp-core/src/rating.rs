//! What J_rate divides a cost reduction by, and how a plan rated its actions: a leaf, so
//! that the options and the plan both name it without importing each other.

use crate::math::Real;

/// `per_misplaced` where an arm scene's plan with pushes leaves it unset
/// ([`crate::PlanOptions::for_scene`]).
pub const ARM_PER_MISPLACED: Real = 0.05;

/// J_rate's denominator (§6 uses transit).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RateBy {
    /// Metres of end-effector transit from where the arm is (Eq. transit).
    #[default]
    Transit,
    /// Seconds of motion from where the arm is, estimated ([`crate::seconds_in`]).
    Time,
}

/// The J_rate a plan's choices were made by (`PlanOptions::for_scene`'s choice or the
/// caller's): what FORMATS.md's plan field `rating` writes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rating {
    /// Metres of transit or seconds of motion.
    pub rate_by: RateBy,
    /// Metres of J per object outside its region, in the greedy step's rating.
    pub per_misplaced: Real,
    /// Whether refused runner-up pushes were refilled.
    pub refill_runners_up: bool,
}

impl Rating {
    /// The paper's: J_rate by transit, no κ, no refill.
    pub const PAPER: Rating = Rating { rate_by: RateBy::Transit, per_misplaced: 0.0, refill_runners_up: false };
    /// The arm's default for a plan with pushes ([`crate::PlanOptions::for_scene`]): by
    /// time, [`ARM_PER_MISPLACED`], refilled runners-up.
    pub const ARM: Rating = Rating { rate_by: RateBy::Time, per_misplaced: ARM_PER_MISPLACED, refill_runners_up: true };
}

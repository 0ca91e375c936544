//! What J_rate divides a cost reduction by, and how a plan rated its actions: a leaf, so
//! that the options and the plan both name it without importing each other.

use crate::math::Real;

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

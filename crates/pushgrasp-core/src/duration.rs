//! Seconds of an action's motion, for J_rate by time (`RateBy::Time`): the trapezoidal
//! timing of the arm's joint paths (`arm/motion.rs`) applied to the end effector's
//! Cartesian path, so that every candidate of every search node is timed without building
//! its joint path (which would cost several times the decision itself; see
//! docs/results/rate-by.md).
//!
//! The path is the one `motion.rs` follows: travel from above where the arm is to above
//! the action's start, and the action (a push at the push speed; a grasp's travel from pick
//! to place); for an arm, each descent to and rise from the table at the approach speed,
//! between `transit_z` and `push_z` or the grasped object's height. An annulus has no heights, so its path is
//! the planar one. Each segment takes its length at the tip's speed limit, ramped up and
//! down as `motion.rs` ramps it. Where the arm's joint path is that path at those limits
//! the estimate is its duration exactly. It is not always: joint speed limits (a wrist
//! turning, travel interpolated in joint space) make the real step longer, and where the
//! arm cannot rise straight up to `transit_z` (near its base) `motion.rs` rises less and
//! travel covers the rest of the height at the faster travel speed, which makes it shorter.

use crate::arm::{Heights, MotionOptions};
use crate::math::{Point, Real};
use crate::plan::Action;
use crate::scene::State;

/// Seconds of a segment of `length` at top speed `speed` under `motion.rs`'s trapezoidal
/// profile (up to speed and back down in `ramp` seconds each way): `length / speed + ramp`
/// once the top speed is reached, else the triangle's `2 sqrt(length / speed * ramp)`.
pub(crate) fn segment_seconds(length: Real, speed: Real, ramp: Real) -> Real {
    let total = length / speed;
    if total <= 0.0 {
        0.0
    } else if ramp <= 0.0 {
        total
    } else if total >= ramp {
        total + ramp
    } else {
        2.0 * (total * ramp).sqrt()
    }
}

/// The estimated seconds of `action` with the end effector at `ee`: the arm's
/// trapezoidal timing applied to the end effector's Cartesian path, without building the
/// joint path (docs/results/rate-by.md); `heights` for an arm.
pub(crate) fn action_seconds(action: &Action, ee: &Point, heights: Option<&Heights>, opts: &MotionOptions) -> Real {
    let seg = |length: Real, speed: Real| segment_seconds(length, speed, opts.ramp);
    let travel = seg((action.start() - ee).norm(), opts.travel_speed);
    match action {
        Action::Push { distance, .. } => {
            let z = heights.map_or(0.0, |h| h.transit - h.push);
            travel + 2.0 * seg(z, opts.approach_speed) + seg(*distance, opts.push_speed)
        }
        Action::Grasp { from, to, .. } => {
            // `heights.grasp` is the grasped object's height (`seconds_in`).
            let z = heights.map_or(0.0, |h| h.transit - h.grasp);
            travel + 4.0 * seg(z, opts.approach_speed) + seg((to.point() - from.point()).norm(), opts.travel_speed)
        }
    }
}

/// `action_seconds` in `scene` (its arm's heights, if it has an arm, a grasp's at the
/// object's own height).
pub fn seconds_in(scene: &State, action: &Action, ee: &Point, opts: &MotionOptions) -> Real {
    let heights = scene.reach().arm().map(|a| match action {
        Action::Grasp { object, .. } => Heights { grasp: scene.height(*object), ..a.heights },
        Action::Push { .. } => a.heights,
    });
    action_seconds(action, ee, heights.as_ref(), opts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Pose, Vector};

    /// By hand: the profile's two cases, and a push and a grasp of an annulus scene.
    #[test]
    fn segments_and_actions_by_hand() {
        assert_eq!(segment_seconds(0.0, 1.0, 0.1), 0.0);
        assert!((segment_seconds(1.0, 0.5, 0.1) - 2.1).abs() < 1e-12);
        // 0.01 m at 1 m/s is 0.01 s at top speed, shorter than the ramp: a triangle.
        assert!((segment_seconds(0.01, 1.0, 0.1) - 2.0 * (0.001f64).sqrt()).abs() < 1e-12);
        let o = MotionOptions::default();
        let push = Action::Push { start: Point::new(3.0, 4.0), direction: Vector::x(), distance: 0.5 };
        // Travel 5 m at 1 m/s, the push 0.5 m at 0.5 m/s, each plus the 0.1 s ramp.
        assert!((action_seconds(&push, &Point::origin(), None, &o) - (5.1 + 1.1)).abs() < 1e-12);
        let h = Heights { grasp: 0.05, push: 0.02, transit: 0.12 };
        // And four descents or rises of 0.07 m at 0.25 m/s (0.28 s each, plus the ramp).
        let grasp = Action::Grasp { object: 0, from: Pose::new(3.0, 4.0, 0.0), to: Pose::new(3.0, 5.0, 1.0) };
        let want = 5.1 + 1.1 + 4.0 * (0.28 + 0.1);
        assert!((action_seconds(&grasp, &Point::origin(), Some(&h), &o) - want).abs() < 1e-12);
    }
}

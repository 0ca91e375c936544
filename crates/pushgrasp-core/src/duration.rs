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
//! down as `motion.rs` ramps it, travel no faster than the arm's first joint turns it about
//! the base, and along the arc about the base where the straight line passes where the arm
//! does not reach (as `motion.rs` travels there). Where the arm's joint path is that path at those limits
//! the estimate is its duration exactly. It is not always: other joints' speed limits (a
//! wrist turning, travel interpolated in joint space) make the real step longer, and where the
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

/// The arm's first joint, which turns it about the vertical axis through `base`: travel
/// past the base is as fast as it turns (`motion.rs` times every interval by its slowest
/// joint).
#[derive(Clone, Copy)]
pub(crate) struct Turn<'a> {
    /// Where the axis meets the table.
    pub base: Point,
    /// The joint's top speed (rad/s).
    pub speed: Real,
    /// Where the arm reaches (its map at the grasp height): a straight line of travel whose
    /// point nearest the base it does not reach cannot be followed, and `motion.rs` travels
    /// along the arc about the base instead (a TX90 grasp across its base: the tip 3.2 m
    /// for 1.9 m of transit, 1 s over the line's estimate; docs/results/large3d.md,
    /// session 22).
    pub reached: Option<&'a crate::arm::Layer>,
}

/// Seconds of travel along the straight line from `a` to `b` (or the arc about the base,
/// where the line's point nearest it is not reached: [`Turn::reached`]) at top speed
/// `speed`, each piece of it no faster than `turn` turns its bearing about the base (the
/// UR10's first joint, 2.09 rad/s, limits 1 m/s travel within 0.48 m of its base), then
/// ramped as one segment.
fn travel_seconds(a: &Point, b: &Point, speed: Real, ramp: Real, turn: Option<&Turn>) -> Real {
    let length = (b - a).norm();
    let Some(turn) = turn else { return segment_seconds(length, speed, ramp) };
    let (ra, rb) = (a - turn.base, b - turn.base);
    let (ba, bb) = (ra.y.atan2(ra.x), rb.y.atan2(rb.x));
    let sweep = crate::arm::reachability::wrap_angle(bb - ba);
    // The line's point nearest the base, unreached: the arc (radius and bearing evenly,
    // the bearing the short way), as `motion.rs`'s `arc`.
    let t = if length > 0.0 { ((turn.base - a).dot(&(b - a)) / (length * length)).clamp(0.0, 1.0) } else { 0.0 };
    let around = turn.reached.is_some_and(|l| !l.reach(&(a + (b - a) * t)));
    let at = |f: Real| -> Point {
        if around {
            let (r, bearing) = (ra.norm() + (rb.norm() - ra.norm()) * f, ba + sweep * f);
            turn.base + crate::math::Vector::new(r * bearing.cos(), r * bearing.sin())
        } else {
            a + (b - a) * f
        }
    };
    let path = if around { (rb.norm() - ra.norm()).abs().max(ra.norm().max(rb.norm()) * sweep.abs()) } else { length };
    let n = (path / TURN_STEP).ceil().max(1.0) as usize;
    let points: Vec<Point> = (0..=n).map(|k| at(k as Real / n as Real)).collect();
    let bearing = |p: &Point| {
        let p = p - turn.base;
        p.y.atan2(p.x)
    };
    // Each piece's length and bearing at its ends: each inner point's once.
    let bearings: Vec<Real> = points.iter().map(bearing).collect();
    let full: Real = bearings
        .windows(2)
        .zip(points.windows(2))
        .map(|(w, p)| {
            let swept = crate::arm::reachability::wrap_angle(w[1] - w[0]).abs();
            let piece = if around { (p[1] - p[0]).norm() } else { length / n as Real };
            (piece / speed).max(swept / turn.speed)
        })
        .sum();
    // `segment_seconds` of the length the top speed covers in that time.
    segment_seconds(full * speed, speed, ramp)
}

/// The pieces of [`travel_seconds`]'s line (m).
const TURN_STEP: Real = 0.02;

/// The estimated seconds of `action` with the end effector at `ee`: the arm's
/// trapezoidal timing applied to the end effector's Cartesian path, without building the
/// joint path (docs/results/rate-by.md); `heights` and the first joint's `turn` for an arm.
pub(crate) fn action_seconds(
    action: &Action,
    ee: &Point,
    heights: Option<&Heights>,
    turn: Option<&Turn>,
    opts: &MotionOptions,
) -> Real {
    let seg = |length: Real, speed: Real| segment_seconds(length, speed, opts.ramp);
    let travel = travel_seconds(ee, &action.start(), opts.travel_speed, opts.ramp, turn);
    match action {
        Action::Push { distance, .. } => {
            let z = heights.map_or(0.0, |h| h.transit - h.push);
            travel + 2.0 * seg(z, opts.approach_speed) + seg(*distance, opts.push_speed)
        }
        Action::Grasp { from, to, .. } => {
            // `heights.grasp` is the grasped object's height (`seconds_in`).
            let z = heights.map_or(0.0, |h| h.transit - h.grasp);
            let carry = travel_seconds(&from.point(), &to.point(), opts.travel_speed, opts.ramp, turn);
            travel + 4.0 * seg(z, opts.approach_speed) + carry
        }
    }
}

/// `action_seconds` in `scene` (its arm's heights, if it has an arm, a grasp's at the
/// object's own height).
pub fn seconds_in(scene: &State, action: &Action, ee: &Point, opts: &MotionOptions) -> Real {
    let arm = scene.reach().arm();
    let heights = arm.map(|a| match action {
        Action::Grasp { object, .. } => Heights { grasp: scene.height(*object), ..a.heights },
        Action::Push { .. } => a.heights,
    });
    let turn = arm.map(|a| Turn {
        base: scene.reach().base(),
        speed: a.arm.chain.joints[0].max_speed,
        reached: Some(&a.grasp),
    });
    action_seconds(action, ee, heights.as_ref(), turn.as_ref(), opts)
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
        assert!((action_seconds(&push, &Point::origin(), None, None, &o) - (5.1 + 1.1)).abs() < 1e-12);
        let h = Heights { grasp: 0.05, push: 0.02, transit: 0.12 };
        // And four descents or rises of 0.07 m at 0.25 m/s (0.28 s each, plus the ramp).
        let grasp = Action::Grasp { object: 0, from: Pose::new(3.0, 4.0, 0.0), to: Pose::new(3.0, 5.0, 1.0) };
        let want = 5.1 + 1.1 + 4.0 * (0.28 + 0.1);
        assert!((action_seconds(&grasp, &Point::origin(), Some(&h), None, &o) - want).abs() < 1e-12);
        // With the first joint at 2 rad/s about the origin: travel from (-1, 0.1) to (1, 0.1)
        // turns it by pi - 2 atan(0.1) = 2.94 rad, most of it near the base, so it takes
        // longer than the 2 m line alone (2.1 s), yet no less than the turn (1.47 s) and the
        // line's ends far from the base.
        let turn = Turn { base: Point::origin(), speed: 2.0, reached: None };
        let (a, b) = (Point::new(-1.0, 0.1), Point::new(1.0, 0.1));
        let slow = travel_seconds(&a, &b, 1.0, 0.1, Some(&turn));
        assert!(slow > 2.1 + 0.2 && slow < 2.1 + 1.47, "{slow}");
        // A line far from the base turns slower than the joint: the line alone.
        let (a, b) = (Point::new(-0.1, 3.0), Point::new(0.1, 3.0));
        assert!((travel_seconds(&a, &b, 1.0, 0.1, Some(&turn)) - segment_seconds(0.2, 1.0, 0.1)).abs() < 1e-12);
    }
}

//! A step's timed tool path: the arm's joint waypoints (forward kinematics gives the tool),
//! or, for an annulus scene's floating end effector, Cartesian waypoints. Both are
//! interpolated linearly in time between waypoints; both know when a grasp picks and places.

use nalgebra::{Translation3, UnitQuaternion};
use pushgrasp_core::arm::{Arm, Heights, Motion, MotionOptions};
use pushgrasp_core::math::{Isometry3r, Point, Point3r, Real, Vector3r};
use pushgrasp_core::Action;
use std::f64::consts::PI;

/// The tool's pose: the tip's position and the flange's orientation (its z axis along the
/// tool, its x axis along the bar).
pub type ToolPose = Isometry3r;

/// The tool pointing straight down with the bar's length at `yaw` (the IK's convention).
pub fn tool_down(p: Point3r, yaw: Real) -> ToolPose {
    let r = UnitQuaternion::from_axis_angle(&Vector3r::z_axis(), yaw)
        * UnitQuaternion::from_axis_angle(&Vector3r::x_axis(), PI);
    Isometry3r::from_parts(Translation3::from(p.coords), r)
}

/// The yaw of a tool pose: the bar's angle in the table plane.
pub fn yaw_of(t: &ToolPose) -> Real {
    let x = t.rotation * Vector3r::x();
    x.y.atan2(x.x)
}

#[derive(Clone, Debug)]
enum Path {
    /// The arm's waypoints `(t, q)`.
    Joints { arm: Box<Arm>, motion: Motion },
    /// The floating end effector's waypoints `(t, tip, yaw)`.
    Cartesian(Vec<(Real, Point3r, Real)>),
}

/// What a step's tool does, over time from 0 to [`Track::duration`].
#[derive(Clone, Debug)]
pub struct Track {
    path: Path,
    /// When a grasp's tip is at its pick and at its place (none for a push, or where the
    /// path never comes within [`PHASE_TOL`] of them).
    pub pick: Option<Real>,
    pub place: Option<Real>,
    /// The step pushes: the bar is in the world.
    pub pushes: bool,
    /// When the tool acts (time windows): over a grasp's pick or place, or along a push's
    /// line, within [`ACTING_TOL`] seen from above. Everything else is travel.
    pub acting: Vec<(Real, Real)>,
}

/// Horizontal distance (m) from an action's pick, place or push line within which the
/// tool counts as acting.
pub const ACTING_TOL: Real = 0.003;

/// The acting windows of a path whose tip is at `tips` (time, point), for `action`.
fn acting_windows(tips: &[(Real, Point3r)], action: &Action) -> Vec<(Real, Real)> {
    let near = |p: &Point3r| {
        let x = Point::new(p.x, p.y);
        match action {
            Action::Grasp { from, to, .. } => {
                (x - from.point()).norm() <= ACTING_TOL || (x - to.point()).norm() <= ACTING_TOL
            }
            Action::Push { start, direction, distance } => {
                let s = (x - start).dot(direction).clamp(0.0, *distance);
                (x - (start + direction * s)).norm() <= ACTING_TOL
            }
        }
    };
    let mut out: Vec<(Real, Real)> = Vec::new();
    let mut open: Option<Real> = None;
    for (k, (t, p)) in tips.iter().enumerate() {
        if near(p) {
            open.get_or_insert(*t);
        } else if let Some(a) = open.take() {
            out.push((a, tips[k - 1].0));
        }
    }
    if let (Some(a), Some(last)) = (open, tips.last()) {
        out.push((a, last.0));
    }
    out
}

/// A joint path's waypoint counts as the pick (place) when its tip is this close (m) to
/// the object's `from` (`to`) at `grasp_z`: FORMATS.md promises 1 mm.
pub const PHASE_TOL: Real = 0.002;

impl Track {
    /// The arm's joint path for `action` (a plan step's `joints`, or `step_motion`'s).
    /// The pick and place are found by forward kinematics: the waypoint nearest the
    /// object's `from` at `grasp_z`, then the one after it nearest `to`.
    pub fn joints(arm: &Arm, heights: &Heights, action: &Action, motion: Motion) -> Track {
        let (mut pick, mut place) = (None, None);
        if let Action::Grasp { from, to, .. } = action {
            let tips: Vec<(Real, Point3r)> = motion.waypoints.iter().map(|(t, q)| (*t, arm.tip(q).point)).collect();
            let nearest = |target: Point3r, after: usize| {
                tips.iter()
                    .enumerate()
                    .skip(after)
                    .map(|(k, (t, p))| (k, *t, (p - target).norm()))
                    .min_by(|a, b| a.2.total_cmp(&b.2))
                    .filter(|m| m.2 <= PHASE_TOL)
            };
            if let Some((k, t, _)) = nearest(Point3r::new(from.x, from.y, heights.grasp), 0) {
                pick = Some(t);
                place = nearest(Point3r::new(to.x, to.y, heights.grasp), k + 1).map(|m| m.1);
            }
        }
        let pushes = matches!(action, Action::Push { .. });
        let tips: Vec<(Real, Point3r)> = motion.waypoints.iter().map(|(t, q)| (*t, arm.tip(q).point)).collect();
        let acting = acting_windows(&tips, action);
        Track { path: Path::Joints { arm: Box::new(arm.clone()), motion }, pick, place, pushes, acting }
    }

    /// The floating end effector's path for `action` from tool pose `now` (at
    /// `transit_z`): straight lines at the speeds of `opts` (travel at `transit_z`,
    /// vertical moves at the approach speed, the push at the push speed), each segment
    /// ramping up and down in `opts.ramp` like the arm's; the tool's yaw turns evenly over
    /// a travel, at most at [`TURN_SPEED`].
    pub fn floating(now: &ToolPose, heights: &Heights, action: &Action, opts: &MotionOptions) -> Track {
        let p0 = Point3r::from(now.translation.vector);
        let yaw0 = yaw_of(now);
        let mut w: Vec<(Real, Point3r, Real)> = vec![(0.0, p0, yaw0)];
        let mut go = |p: Point3r, yaw: Real, speed: Real| -> Real {
            let (t0, q, yaw_q) = *w.last().expect("non-empty");
            // At top speed the segment takes `total`; the trapezoid ramps up and down in
            // `ramp` (as the arm's paths do), sampled so that linear interpolation follows it.
            let total = ((p - q).norm() / speed).max((yaw - yaw_q).abs() / TURN_SPEED).max(1e-3);
            for k in 1..=SAMPLES {
                let f = k as Real / SAMPLES as Real;
                let t = t0 + trapezoid(total * f, total, opts.ramp);
                w.push((t, q + (p - q) * f, yaw_q + (yaw - yaw_q) * f));
            }
            w.last().expect("non-empty").0
        };
        let at = |x: Point, z: Real| Point3r::new(x.x, x.y, z);
        let (mut pick, mut place) = (None, None);
        match action {
            Action::Push { start, direction, distance } => {
                // The bar across the push, at the yaw of the two nearest the tool's.
                let across = direction.y.atan2(direction.x) + PI / 2.0;
                let yaw = across + ((yaw0 - across) / PI).round() * PI;
                let end = start + direction * *distance;
                go(at(*start, heights.transit), yaw, opts.travel_speed);
                go(at(*start, heights.push), yaw, opts.approach_speed);
                go(at(end, heights.push), yaw, opts.push_speed);
                go(at(end, heights.transit), yaw, opts.approach_speed);
            }
            Action::Grasp { from, to, .. } => {
                let (a, b) = (from.point(), to.point());
                let yaw_place = yaw0 + pushgrasp_core::arm::reachability::wrap_angle(to.theta - from.theta);
                go(at(a, heights.transit), yaw0, opts.travel_speed);
                pick = Some(go(at(a, heights.grasp), yaw0, opts.approach_speed));
                go(at(a, heights.transit), yaw0, opts.approach_speed);
                go(at(b, heights.transit), yaw_place, opts.travel_speed);
                place = Some(go(at(b, heights.grasp), yaw_place, opts.approach_speed));
                go(at(b, heights.transit), yaw_place, opts.approach_speed);
            }
        }
        let pushes = matches!(action, Action::Push { .. });
        let tips: Vec<(Real, Point3r)> = w.iter().map(|x| (x.0, x.1)).collect();
        let acting = acting_windows(&tips, action);
        Track { path: Path::Cartesian(w), pick, place, pushes, acting }
    }

    /// Whether the tool acts at time `t`.
    pub fn acting_at(&self, t: Real) -> bool {
        self.acting.iter().any(|&(a, b)| t >= a && t <= b)
    }

    /// Seconds from the step's start to its end.
    pub fn duration(&self) -> Real {
        match &self.path {
            Path::Joints { motion, .. } => motion.duration(),
            Path::Cartesian(w) => w.last().map_or(0.0, |x| x.0),
        }
    }

    /// The arm's joints at time `t` (clamped to the path), for an arm.
    pub fn joints_at(&self, t: Real) -> Option<Vec<Real>> {
        match &self.path {
            Path::Joints { motion, .. } => {
                let w = &motion.waypoints;
                let (k, f) = locate(w.len(), |k| w[k].0, t);
                Some(w[k].1.iter().zip(&w[(k + 1).min(w.len() - 1)].1).map(|(a, b)| a + (b - a) * f).collect())
            }
            Path::Cartesian(_) => None,
        }
    }

    /// The tool's pose at time `t` (clamped to the path).
    pub fn tool_at(&self, t: Real) -> ToolPose {
        match &self.path {
            Path::Joints { arm, .. } => {
                let q = self.joints_at(t).expect("a joint path");
                let tip = arm.tip(&q);
                Isometry3r::from_parts(Translation3::from(tip.point.coords), tip.rotation)
            }
            Path::Cartesian(w) => {
                let (k, f) = locate(w.len(), |k| w[k].0, t);
                let (a, b) = (&w[k], &w[(k + 1).min(w.len() - 1)]);
                tool_down(a.1 + (b.1 - a.1) * f, a.2 + (b.2 - a.2) * f)
            }
        }
    }
}

/// The floating tool's fastest turn about its axis (rad/s).
pub const TURN_SPEED: Real = 3.0;
/// Waypoints per straight segment of a floating path (its trapezoidal timing, sampled).
const SAMPLES: usize = 16;

/// The time at which a trapezoidal profile (unit top speed, reached in `ramp`) has covered
/// `s` of `total` (both in seconds at top speed): the arm's timing (core arm/motion.rs).
fn trapezoid(s: Real, total: Real, ramp: Real) -> Real {
    if ramp <= 0.0 {
        return s;
    }
    if total >= ramp {
        let a = ramp / 2.0;
        if s <= a {
            (2.0 * s * ramp).sqrt()
        } else if s <= total - a {
            ramp + (s - a)
        } else {
            total + ramp - (2.0 * (total - s) * ramp).sqrt()
        }
    } else {
        let tp = (total * ramp).sqrt();
        if s <= total / 2.0 {
            (2.0 * s * ramp).sqrt()
        } else {
            2.0 * tp - (2.0 * (total - s) * ramp).sqrt()
        }
    }
}

/// The interval `k` (between waypoints `k` and `k + 1`) holding time `t`, and the fraction
/// of it at `t`; clamped to the first and last waypoint.
fn locate(n: usize, time: impl Fn(usize) -> Real, t: Real) -> (usize, Real) {
    if n < 2 || t <= time(0) {
        return (0, 0.0);
    }
    if t >= time(n - 1) {
        return (n - 1, 0.0);
    }
    // The last waypoint at or before t.
    let (mut lo, mut hi) = (0, n - 1);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if time(mid) <= t {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (a, b) = (time(lo), time(lo + 1));
    (lo, ((t - a) / (b - a)).clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locate_interpolates_and_clamps() {
        let ts = [0.0, 1.0, 3.0];
        assert_eq!(locate(3, |k| ts[k], -1.0), (0, 0.0));
        assert_eq!(locate(3, |k| ts[k], 0.5), (0, 0.5));
        assert_eq!(locate(3, |k| ts[k], 2.0), (1, 0.5));
        assert_eq!(locate(3, |k| ts[k], 3.0), (2, 0.0));
    }

    #[test]
    fn the_tool_down_points_down_with_its_yaw() {
        let t = tool_down(Point3r::new(0.1, 0.2, 0.3), 0.7);
        assert!(((t.rotation * Vector3r::z()) + Vector3r::z()).norm() < 1e-12);
        assert!((yaw_of(&t) - 0.7).abs() < 1e-12);
    }
}

//! The arm's joint path through a step (the paper's `traj`; note 18; FORMATS.md, "Arms").
//!
//! A step starts where the last one ended, with the tool at `transit_z` above the last
//! action's end (the first: above `robot.home`). It travels at `transit_z` to above the
//! action's start, descends, acts, and rises again:
//! - a push descends to `push_z` at `start`, with the bar (the flange's x axis) across the
//!   push direction, and follows the segment to its end;
//! - a grasp descends to `grasp_z` at the object (pick), rises, travels, turns the tool by
//!   the object's turn, descends at `to` (place) and rises.
//!
//! Acting and vertical motions are Cartesian: IK at points a few millimetres apart, each
//! seeded by the one before, so the tip follows the line. Travel at `transit_z` is
//! Cartesian the same way where that continuation succeeds, else interpolated in joint
//! space (the tip's height may then vary between the two ends). Waypoints are then
//! subdivided in joint space so that no joint moves more than [`MAX_JOINT_STEP`].
//!
//! Timing: every interval takes at least the time its fastest joint needs at its maximum
//! speed and the time the tip needs at the segment's Cartesian speed limit
//! ([`MotionOptions`]); each segment (travel, descent, action, rise) follows a trapezoidal
//! profile over that time, ramping up and down in `ramp` seconds, so the arm starts and
//! stops smoothly and never exceeds a limit.

use crate::arm::ik::Target;
use crate::arm::map::Layer;
use crate::arm::reachability::ArmReach;
use crate::math::{Point, Point3r, Real};
use crate::plan::Action;
use std::f64::consts::PI;

/// The most any joint moves between consecutive waypoints (FORMATS.md allows 0.1 rad).
pub const MAX_JOINT_STEP: Real = 0.099;
/// Cartesian spacing of IK points along acting and vertical motions (m).
const ACT_STEP: Real = 0.005;
/// Cartesian spacing of IK points along travel at `transit_z` (m).
const TRAVEL_STEP: Real = 0.02;
/// Iterations of a continuation solve between close points (most take 2-5; at the wrist's
/// singularity, which a push may cross, damped least squares converges slowly).
const NEAR: usize = 400;

/// Speed limits of the tool tip, per kind of motion, and the ramp of the profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionOptions {
    /// While pushing (m/s): the 2D prediction plays the bar at 0.5 m/s.
    pub push_speed: Real,
    /// Descending to and rising from the table (m/s).
    pub approach_speed: Real,
    /// Travelling at `transit_z` (m/s).
    pub travel_speed: Real,
    /// Seconds to ramp from rest to a segment's speed, and back.
    pub ramp: Real,
}

impl Default for MotionOptions {
    fn default() -> Self {
        MotionOptions { push_speed: 0.5, approach_speed: 0.25, travel_speed: 1.0, ramp: 0.1 }
    }
}

/// A joint path: waypoints `(t, q)`, `t` strictly increasing from 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    /// `(t, q)`: seconds from the step's start and the joint angles (radians) then.
    pub waypoints: Vec<(Real, Vec<Real>)>,
}

impl Motion {
    /// The last waypoint's time.
    pub fn duration(&self) -> Real {
        self.waypoints.last().map_or(0.0, |w| w.0)
    }

    /// The joints at the end.
    pub fn end(&self) -> &[Real] {
        &self.waypoints.last().expect("a motion has waypoints").1
    }
}

/// Why no joint path was found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MotionError {
    /// No IK solution reaches a waypoint with the tool pointing down.
    #[error("no IK solution puts the tool tip at ({x:.4}, {y:.4}, {z:.4}) pointing down")]
    Unreachable {
        /// The waypoint's x (metres).
        x: Real,
        /// Its y (metres).
        y: Real,
        /// Its height above the table (metres).
        z: Real,
    },
    /// The arm cannot keep the tool on a push's line.
    #[error("the push from ({x:.4}, {y:.4}) along ({dx:.4}, {dy:.4}) cannot be followed by the arm (lost the line after {done:.4} m)")]
    PushLost {
        /// The push's start, x (metres).
        x: Real,
        /// Its start, y (metres).
        y: Real,
        /// Its direction, x.
        dx: Real,
        /// Its direction, y.
        dy: Real,
        /// How far along it the arm got (metres).
        done: Real,
    },
}

/// A run of joint vectors with the Cartesian speed limit that holds along it.
struct Segment {
    q: Vec<Vec<Real>>,
    speed: Real,
}

/// The joints with the tool at `home` at `transit_z`: where a plan's arm starts.
pub fn home_joints(arm: &ArmReach, home: &Point) -> Result<Vec<Real>, MotionError> {
    let t = Target { point: Point3r::new(home.x, home.y, arm.heights.transit), yaw: None };
    let mut seeds: Vec<Vec<Real>> = arm.grasp.interpolate(home).into_iter().collect();
    seeds.extend(arm.grasp.nearby(home));
    seeds.extend(arm.arm.seeds(24));
    seeds.iter().find_map(|s| arm.arm.solve(&t, s, 200)).ok_or(MotionError::Unreachable {
        x: home.x,
        y: home.y,
        z: arm.heights.transit,
    })
}

/// The joint path of `action`, from joints `from` (the tool at `transit_z`).
pub fn step_motion(
    arm: &ArmReach,
    from: &[Real],
    action: &Action,
    opts: &MotionOptions,
) -> Result<Motion, MotionError> {
    let yaw_now = arm.arm.tip(from).yaw();
    let mut segments: Vec<Segment> = Vec::new();
    match action {
        Action::Push { start, direction, distance } => {
            // The bar lies along the flange's x axis, across the push: of the two such yaws
            // the one nearer the tool's first, the other if the arm cannot follow the line
            // with it (a wrist near its singularity can follow a line with one of them).
            let across = direction.y.atan2(direction.x) + PI / 2.0;
            let first = nearest_turn(across, yaw_now, PI);
            let mut lost = None;
            let mut found = None;
            for yaw in [first, first + PI] {
                match follow(arm, start, direction, *distance, yaw) {
                    Ok(line) => {
                        found = Some(line);
                        break;
                    }
                    Err(e) => lost = lost.or(Some(e)),
                }
            }
            let line = match found {
                Some(line) => line,
                None => return Err(lost.expect("two tries")),
            };
            let down = rise(arm, &line[0], &arm.push);
            let up = rise(arm, line.last().expect("non-empty"), &arm.push);
            segments.push(travel(arm, from, down.last().expect("non-empty"), opts.travel_speed));
            segments.push(Segment { q: reversed(&down), speed: opts.approach_speed });
            segments.push(Segment { q: line, speed: opts.push_speed });
            segments.push(Segment { q: up, speed: opts.approach_speed });
        }
        Action::Grasp { from: pick, to: place, .. } => {
            let (p, q) = (pick.point(), place.point());
            let q_pick = arm.joints_at(&arm.grasp, &p, None, None).ok_or_else(|| unreachable(&p, arm.grasp.z))?;
            // The cup turns the object with the tool: the tool turns by the object's turn.
            let turn = wrap(place.theta - pick.theta);
            let yaw_place = arm.arm.tip(&q_pick).yaw() + turn;
            let q_place =
                arm.joints_at(&arm.grasp, &q, Some(yaw_place), None).ok_or_else(|| unreachable(&q, arm.grasp.z))?;
            let up_pick = rise(arm, &q_pick, &arm.grasp);
            let up_place = rise(arm, &q_place, &arm.grasp);
            segments.push(travel(arm, from, up_pick.last().expect("non-empty"), opts.travel_speed));
            segments.push(Segment { q: reversed(&up_pick), speed: opts.approach_speed });
            segments.push(Segment { q: up_pick.clone(), speed: opts.approach_speed });
            segments.push(travel(
                arm,
                up_pick.last().expect("non-empty"),
                up_place.last().expect("non-empty"),
                opts.travel_speed,
            ));
            segments.push(Segment { q: reversed(&up_place), speed: opts.approach_speed });
            segments.push(Segment { q: up_place, speed: opts.approach_speed });
        }
    }
    Ok(timed(arm, from, &segments, opts))
}

/// Joints along the push line at `push_z` with the bar at `yaw`, a few millimetres apart.
fn follow(
    arm: &ArmReach,
    start: &Point,
    direction: &crate::math::Vector,
    distance: Real,
    yaw: Real,
) -> Result<Vec<Vec<Real>>, MotionError> {
    let q0 = arm.joints_at(&arm.push, start, Some(yaw), None).ok_or_else(|| unreachable(start, arm.push.z))?;
    let mut line = vec![q0];
    let n = (distance / ACT_STEP).ceil().max(1.0) as usize;
    for k in 1..=n {
        let p = start + direction * (distance * k as Real / n as Real);
        let t = Target { point: Point3r::new(p.x, p.y, arm.push.z), yaw: Some(yaw) };
        let q = arm.arm.solve(&t, line.last().expect("non-empty"), NEAR).ok_or(MotionError::PushLost {
            x: start.x,
            y: start.y,
            dx: direction.x,
            dy: direction.y,
            done: distance * (k - 1) as Real / n as Real,
        })?;
        line.push(q);
    }
    Ok(line)
}

fn unreachable(p: &Point, z: Real) -> MotionError {
    MotionError::Unreachable { x: p.x, y: p.y, z }
}

fn wrap(a: Real) -> Real {
    crate::arm::reachability::wrap_angle(a)
}

/// Of `a + k period`, the one nearest `near`.
fn nearest_turn(a: Real, near: Real, period: Real) -> Real {
    a + ((near - a) / period).round() * period
}

fn reversed(q: &[Vec<Real>]) -> Vec<Vec<Real>> {
    q.iter().rev().cloned().collect()
}

/// From joints `q` acting at `layer`'s height, straight up to `transit_z` (or as high as
/// the arm follows), keeping the yaw: the rise, its first element `q`.
fn rise(arm: &ArmReach, q: &[Real], layer: &Layer) -> Vec<Vec<Real>> {
    let tip = arm.arm.tip(q);
    let yaw = tip.yaw();
    let (z0, z1) = (layer.z, arm.heights.transit);
    let n = ((z1 - z0) / ACT_STEP).ceil().max(1.0) as usize;
    let mut out = vec![q.to_vec()];
    for k in 1..=n {
        let z = z0 + (z1 - z0) * k as Real / n as Real;
        let t = Target { point: Point3r::new(tip.point.x, tip.point.y, z), yaw: Some(yaw) };
        match arm.arm.solve(&t, out.last().expect("non-empty"), NEAR) {
            Some(q) => out.push(q),
            None => break,
        }
    }
    out
}

/// Travel from joints `a` to joints `b` (both lifted): Cartesian at `transit_z` with the
/// yaw turning evenly, then a joint-space blend onto `b`; joint space throughout if the
/// Cartesian continuation fails.
fn travel(arm: &ArmReach, a: &[Real], b: &[Real], speed: Real) -> Segment {
    let (ta, tb) = (arm.arm.tip(a), arm.arm.tip(b));
    let len = (tb.point - ta.point).norm();
    let n = (len / TRAVEL_STEP).ceil() as usize;
    let mut q = vec![a.to_vec()];
    let turn = wrap(tb.yaw() - ta.yaw());
    let mut ok = true;
    for k in 1..n {
        let f = k as Real / n as Real;
        let p = ta.point + (tb.point - ta.point) * f;
        let t = Target { point: p, yaw: Some(ta.yaw() + turn * f) };
        match arm.arm.solve(&t, q.last().expect("non-empty"), NEAR) {
            Some(x) => q.push(x),
            None => {
                ok = false;
                break;
            }
        }
    }
    if !ok {
        q.truncate(1);
    }
    q.push(b.to_vec());
    Segment { q, speed }
}

/// Joint-space subdivision so that no joint moves more than [`MAX_JOINT_STEP`] between
/// waypoints.
fn subdivide(q: &[Vec<Real>]) -> Vec<Vec<Real>> {
    let mut out = vec![q[0].clone()];
    for w in q.windows(2) {
        let big = w[0].iter().zip(&w[1]).map(|(x, y)| (y - x).abs()).fold(0.0, Real::max);
        let n = (big / MAX_JOINT_STEP).ceil().max(1.0) as usize;
        for k in 1..=n {
            let f = k as Real / n as Real;
            out.push(w[0].iter().zip(&w[1]).map(|(x, y)| x + (y - x) * f).collect());
        }
    }
    out
}

/// The segments' waypoints, subdivided and timed (module doc), starting at `from`.
fn timed(arm: &ArmReach, from: &[Real], segments: &[Segment], opts: &MotionOptions) -> Motion {
    let vmax: Vec<Real> = arm.arm.chain.joints.iter().map(|j| j.max_speed).collect();
    let mut waypoints = vec![(0.0, from.to_vec())];
    let mut t0 = 0.0;
    for seg in segments {
        let mut q = vec![waypoints.last().expect("non-empty").1.clone()];
        q.extend(seg.q.iter().cloned());
        let q = subdivide(&q);
        // Time of each interval at full speed.
        let mut s = vec![0.0];
        for w in q.windows(2) {
            let joint = w[0].iter().zip(&w[1]).zip(&vmax).map(|((x, y), v)| (y - x).abs() / v).fold(0.0, Real::max);
            let cart = (arm.arm.tip(&w[1]).point - arm.arm.tip(&w[0]).point).norm() / seg.speed;
            s.push(s.last().expect("non-empty") + joint.max(cart));
        }
        let total = *s.last().expect("non-empty");
        if total <= 0.0 {
            continue;
        }
        for (k, qk) in q.into_iter().enumerate().skip(1) {
            let t = t0 + trapezoid(s[k], total, opts.ramp);
            // A repeated waypoint (no motion) would not advance time: drop it.
            if t > waypoints.last().expect("non-empty").0 {
                waypoints.push((t, qk));
            }
        }
        t0 = waypoints.last().expect("non-empty").0;
    }
    Motion { waypoints }
}

/// The time at which a trapezoidal profile (unit top speed, reached in `ramp`) has covered
/// `s` of `total` (both in seconds at top speed). Its speed never exceeds 1, so every
/// interval takes at least its full-speed time.
fn trapezoid(s: Real, total: Real, ramp: Real) -> Real {
    if ramp <= 0.0 {
        return s;
    }
    if total >= ramp {
        // Ramps cover ramp / 2 each; the top speed holds in between.
        let a = ramp / 2.0;
        if s <= a {
            (2.0 * s * ramp).sqrt()
        } else if s <= total - a {
            ramp + (s - a)
        } else {
            let end = total + ramp;
            end - (2.0 * (total - s) * ramp).sqrt()
        }
    } else {
        // Triangular: peak speed sqrt(total / ramp) < 1 at the middle.
        let half = total / 2.0;
        let tp = (total * ramp).sqrt();
        if s <= half {
            (2.0 * s * ramp).sqrt()
        } else {
            2.0 * tp - (2.0 * (total - s) * ramp).sqrt()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The profile covers each interval no faster than its full-speed time.
    #[test]
    fn trapezoid_never_exceeds_the_top_speed() {
        for (total, ramp) in [(2.0, 0.1), (0.05, 0.1), (0.1, 0.1), (1.0, 0.0)] {
            let n = 1000;
            let mut prev = 0.0;
            for k in 1..=n {
                let s = total * k as Real / n as Real;
                let t = trapezoid(s, total, ramp);
                assert!(t - prev >= total / n as Real - 1e-12, "total {total} ramp {ramp} at {s}");
                prev = t;
            }
            assert!((trapezoid(0.0, total, ramp)).abs() < 1e-12);
        }
    }

    #[test]
    fn wrap_is_half_open() {
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), PI);
        assert!((wrap(5.13) - (5.13 - std::f64::consts::TAU)).abs() < 1e-12);
    }
}

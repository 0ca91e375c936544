//! The arm's joint path through a step (the paper's `traj`; note 18; FORMATS.md, "Arms").
//!
//! A step starts where the last one ended, with the tool at `transit_z` above the last
//! action's end (the first: above `robot.home`). It travels at `transit_z` to above the
//! action's start, descends, acts, and rises again:
//! - a push descends to `push_z` at `start`, with the bar (the flange's x axis) across the
//!   push direction, and follows the segment to its end;
//! - a grasp descends to the object's top (its height, `grasp_z` by default) at the object
//!   (pick), rises, travels, turns the tool by the object's turn, descends at `to` (place)
//!   and rises.
//!
//! Acting and vertical motions are Cartesian: IK at points a few millimetres apart, each
//! seeded by the one before, so the tip follows the line. Travel at `transit_z` is
//! Cartesian the same way where that continuation succeeds, else interpolated in joint
//! space (the tip's height may then vary between the two ends); a way whose tip dips
//! under the objects' tops, or whose links ([`links::lowest`]) swing lower than the tops
//! or than they hang at its ends, gives way to the next ([`travel`]). Waypoints are then
//! subdivided in joint space so that no joint moves more than [`MAX_JOINT_STEP`].
//!
//! Timing: every interval takes at least the time its fastest joint needs at its maximum
//! speed and the time the tip needs at the segment's Cartesian speed limit
//! ([`MotionOptions`]); each segment (travel, descent, action, rise) follows a trapezoidal
//! profile over that time, ramping up and down in `ramp` seconds, so the arm starts and
//! stops smoothly and never exceeds a limit.

use crate::action::Action;
use crate::arm::ik::Target;
use crate::arm::links;
use crate::arm::map::Layer;
use crate::arm::reachability::ArmReach;
use crate::math::{Point, Point3r, Real};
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
    step_motion_checking(arm, from, action, opts, true)
}

/// [`step_motion`], its travel checking the links or not (`check_links`; the twin test of
/// paths whose links clear).
fn step_motion_checking(
    arm: &ArmReach,
    from: &[Real],
    action: &Action,
    opts: &MotionOptions,
    check_links: bool,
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
            let (line, down, up) = push_line(arm, from, start, direction, *distance, first)?;
            let after = [&down[..], &line[..], &up[..]];
            let (way, turns) = travel(arm, from, &after, opts.travel_speed, opts.approach_speed, None, check_links);
            segments.extend(way);
            segments.push(Segment { q: reversed(&turned(&down, &turns)), speed: opts.approach_speed });
            segments.push(Segment { q: turned(&line, &turns), speed: opts.push_speed });
            segments.push(Segment { q: turned(&up, &turns), speed: opts.approach_speed });
        }
        Action::Grasp { object, from: pick, to: place } => {
            let (p, q) = (pick.point(), place.point());
            // The tip picks and places at the object's top.
            let layer = arm.grasp_layer(*object);
            // The first joint on the turn nearest where the arm is, then the pick's: one that
            // may turn more than once round (a UR's, +-2 pi) can reach the map's angle plus
            // a whole turn, the same pose; the map's own turn made travel past the base end
            // a full turn of joint 1 away, a 5 s swing (docs/results/large3d.md, "Long
            // pushes and the UR10's lost seconds").
            let q_pick = arm.joints_at(layer, &p, None, None).ok_or_else(|| unreachable(&p, layer.z))?;
            let q_pick = nearest_turns(arm, &q_pick, from);
            let up_pick = grasp_rise(arm, &q_pick, &p, from, layer);
            // The cup turns the object with the tool: the tool turns by the object's turn.
            let turn = wrap(place.theta - pick.theta);
            let yaw_place = arm.arm.tip(&up_pick[0]).yaw() + turn;
            let q_place = arm.joints_at(layer, &q, Some(yaw_place), None).ok_or_else(|| unreachable(&q, layer.z))?;
            let q_place = nearest_turns(arm, &q_place, up_pick.last().expect("non-empty"));
            let up_place = grasp_rise(arm, &q_place, &q, up_pick.last().expect("non-empty"), layer);
            let (way, turns) =
                travel(arm, from, &[&up_pick[..]], opts.travel_speed, opts.approach_speed, None, check_links);
            let up_pick = turned(&up_pick, &turns);
            segments.extend(way);
            segments.push(Segment { q: reversed(&up_pick), speed: opts.approach_speed });
            segments.push(Segment { q: up_pick.clone(), speed: opts.approach_speed });
            let (way, turns) = travel(
                arm,
                up_pick.last().expect("non-empty"),
                &[&up_place[..]],
                opts.travel_speed,
                opts.approach_speed,
                Some(layer.z),
                check_links,
            );
            segments.extend(way);
            let up_place = turned(&up_place, &turns);
            segments.push(Segment { q: reversed(&up_place), speed: opts.approach_speed });
            segments.push(Segment { q: up_place, speed: opts.approach_speed });
        }
    }
    Ok(timed(arm, from, &segments, opts))
}

/// The push's joints along its line, and the rises from its start and its end (the
/// first reversed is the descent). The bar's yaw is `first` or, if the arm cannot follow
/// the line with it, `first + pi`, both on the map's branch. Where that branch cannot rise
/// from the line's ends to `transit_z` (a joint at its limit, close to the base) but rises
/// clear of the objects' tops ([`floor`]), it serves as it is, the higher of the two yaws:
/// travel covers the rest of the height. Only where it rises less are other IK branches
/// at the start tried, found from spread seeds: of those that rise to `transit_z` the one
/// whose descent starts nearest `from` in joint time, else the one that rises highest.
/// Another branch costs a joint-space swing there and back (the TX90 near its base: joint
/// 1 turning 2.9 rad, 5 s each way; docs/results/large3d.md, "The near-base swings").
#[allow(clippy::type_complexity)]
fn push_line(
    arm: &ArmReach,
    from: &[Real],
    start: &Point,
    direction: &crate::math::Vector,
    distance: Real,
    first: Real,
) -> Result<(Vec<Vec<Real>>, Vec<Vec<Real>>, Vec<Vec<Real>>), MotionError> {
    type Found = (Vec<Vec<Real>>, Vec<Vec<Real>>, Vec<Vec<Real>>);
    let high = arm.heights.transit - 1e-6;
    let mut lost = None;
    // The line with its rises and the lower of their tops.
    let mut rises = |line: Result<Vec<Vec<Real>>, MotionError>| -> Option<(Real, Found)> {
        match line {
            Ok(line) => {
                let top = |r: &[Vec<Real>]| arm.arm.tip(r.last().expect("non-empty")).point.z;
                let down = rise(arm, &line[0], &arm.push);
                let up = rise(arm, line.last().expect("non-empty"), &arm.push);
                Some((top(&down).min(top(&up)), (line, down, up)))
            }
            Err(e) => {
                lost = lost.take().or(Some(e));
                None
            }
        }
    };
    let yaws = [first, first + PI];
    let mut best: Option<(Real, Found)> = None;
    for &yaw in &yaws {
        let q0 = arm.joints_at(&arm.push, start, Some(yaw), None).ok_or_else(|| unreachable(start, arm.push.z));
        if let Some((h, found)) = rises(q0.and_then(|q0| follow(arm, start, direction, distance, yaw, q0))) {
            if h >= high {
                return Ok(found);
            }
            if best.as_ref().is_none_or(|(b, _)| h > *b + 1e-6) {
                best = Some((h, found));
            }
        }
    }
    match best {
        None => return Err(lost.expect("two tries")),
        Some((h, found)) if h >= floor(arm, None) => return Ok(found),
        Some(_) => {}
    }
    let mut branches = Branches { high, nearest: None, highest: best };
    for &yaw in &yaws {
        let t = Target { point: Point3r::new(start.x, start.y, arm.push.z), yaw: Some(yaw) };
        for seed in arm.arm.seeds(BRANCH_SEEDS) {
            let Some(q0) = arm.arm.solve(&t, &seed, 200) else { continue };
            let Some((h, found)) = rises(follow(arm, start, direction, distance, yaw, q0)) else { continue };
            branches.offer(h, |f: &Found| joint_seconds(arm, from, f.1.last().expect("non-empty")), found);
        }
    }
    Ok(branches.pick().expect("the map's branch was found"))
}

/// Another IK branch's way up, chosen among those found: the nearest (least `apart`) of
/// those that rise to `high`, else the highest (by more than 1e-6 over the last).
struct Branches<T> {
    high: Real,
    nearest: Option<(Real, T)>,
    highest: Option<(Real, T)>,
}

impl<T> Branches<T> {
    /// One branch rising to `h`.
    fn offer(&mut self, h: Real, apart: impl Fn(&T) -> Real, found: T) {
        if h >= self.high {
            let d = apart(&found);
            if self.nearest.as_ref().is_none_or(|(n, _)| d < *n) {
                self.nearest = Some((d, found));
            }
        } else if self.highest.as_ref().is_none_or(|(b, _)| h > *b + 1e-6) {
            self.highest = Some((h, found));
        }
    }

    /// The nearest that rises to `high`, else the highest.
    fn pick(self) -> Option<T> {
        self.nearest.or(self.highest).map(|f| f.1)
    }
}

/// The seconds the slowest joint needs from `a` to `b` at full speed.
fn joint_seconds(arm: &ArmReach, a: &[Real], b: &[Real]) -> Real {
    a.iter().zip(b).zip(&arm.arm.chain.joints).map(|((x, y), j)| (y - x).abs() / j.max_speed).fold(0.0, Real::max)
}

/// Joints along the push line at `push_z` with the bar at `yaw`, a few millimetres apart,
/// from joints `q0` at its start.
fn follow(
    arm: &ArmReach,
    start: &Point,
    direction: &crate::math::Vector,
    distance: Real,
    yaw: Real,
    q0: Vec<Real>,
) -> Result<Vec<Vec<Real>>, MotionError> {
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
    a + periods(a, near, period) * period
}

/// The `k` of [`nearest_turn`].
fn periods(a: Real, near: Real, period: Real) -> Real {
    ((near - a) / period).round()
}

/// `q` with its first joint turned by whole turns (2 pi, the same pose) to the angle
/// nearest `near`'s within its limits: a straight line of travel turns the bearing about
/// the base by less than pi, so the line from `near` ends there. (The wrist's last joint is
/// left as the map has it: travel turns the tool's yaw too, so nearest is not its line's end.)
fn nearest_turns(arm: &ArmReach, q: &[Real], near: &[Real]) -> Vec<Real> {
    let tau = 2.0 * PI;
    let j = &arm.arm.chain.joints[0];
    let k = periods(q[0], near[0], tau);
    let mut out = q.to_vec();
    // The nearest turn, or failing the limits the next towards `q`'s own.
    if let Some(y) = [k, k - k.signum()].into_iter().map(|k| q[0] + k * tau).find(|y| *y >= j.lower && *y <= j.upper) {
        out[0] = y;
    }
    out
}

fn reversed(q: &[Vec<Real>]) -> Vec<Vec<Real>> {
    q.iter().rev().cloned().collect()
}

/// From joints `q` acting at `layer`'s height, straight up to `transit_z` (or as high as
/// the arm follows), keeping the yaw up to the floor (see [`floor`]): the rise, its first
/// element `q`.
fn rise(arm: &ArmReach, q: &[Real], layer: &Layer) -> Vec<Vec<Real>> {
    // Above the objects' tops the tool's yaw is free: where the arm cannot hold it higher
    // (a wrist turning against its limit), it may turn.
    lift(arm, q, layer.z, arm.heights.transit, floor(arm, None))
}

/// From joints `q` with the tip at height `z0`, straight up to `z1` (or as high as the arm
/// follows) in steps of [`ACT_STEP`], keeping the yaw, which may turn above `free_above`;
/// the first element `q`.
fn lift(arm: &ArmReach, q: &[Real], z0: Real, z1: Real, free_above: Real) -> Vec<Vec<Real>> {
    let tip = arm.arm.tip(q);
    let yaw = tip.yaw();
    let n = ((z1 - z0) / ACT_STEP).ceil().max(1.0) as usize;
    let mut out = vec![q.to_vec()];
    for k in 1..=n {
        let z = z0 + (z1 - z0) * k as Real / n as Real;
        let t = Target { point: Point3r::new(tip.point.x, tip.point.y, z), yaw: Some(yaw) };
        let seed = out.last().expect("non-empty");
        let q = arm
            .arm
            .solve(&t, seed, NEAR)
            .or_else(|| (z > free_above).then(|| arm.arm.solve(&Target { yaw: None, ..t }, seed, NEAR)).flatten());
        match q {
            Some(q) => out.push(q),
            None => break,
        }
    }
    out
}

/// Travel from joints `a` to joints `b` (both lifted), keeping the tool tip at or above
/// [`floor`] and the links at or above [`link_floor`] where the arm can: the first of these
/// that clears both, else the one that misses them by least:
/// - Cartesian along the straight line at the ends' height, the yaw turning evenly;
/// - a joint-space blend (the tip's height varies between the ends);
/// - Cartesian along the arc about the base (the straight line may pass where the arm
///   cannot follow, close to its base);
/// - each again after lifting both ends straight up ([`LIFTS`]).
///
/// The first two are what travel was before the floor was checked, so paths that cleared
/// it are unchanged. The links were checked only after issue 21's sweep (a Cartesian line
/// past the UR10's base flipped its shoulder and swung the upper arm through the table and
/// a dozen cubes); a path whose links clear is the one chosen before.
/// `b` is the last joints of `after[0]`, the motion that follows (an action's descent, act
/// and rise, each starting where the last ends). Where a joint may turn whole turns (a UR's
/// joints within +-2 pi, the TX90's wrist), `b` is taken on the turn nearest where the
/// straight line from `a` arrives ([`whole_turns`]), so that travel does not end with a
/// full revolution (the UR10's wrist, 2 s, and its first joint, a 6 m sweep of the tip,
/// 5-7 s: docs/results/large3d.md, session 22); the turns are returned, for the caller to
/// turn `after` by them.
/// `carrying`: the height of the object the tool carries, if any.
/// `check_links`: whether the links are checked (always, but in the twin test).
fn travel(
    arm: &ArmReach,
    a: &[Real],
    after: &[&[Vec<Real>]],
    speed: Real,
    approach: Real,
    carrying: Option<Real>,
    check_links: bool,
) -> (Vec<Segment>, Vec<Real>) {
    let b = after[0].last().expect("non-empty");
    // The straight line to `b`'s pose: where it arrives decides `b`'s turns, and it is the
    // first way tried (a pose's line does not depend on the turns of its joints).
    let straight = line(arm, a, b);
    let arrival = straight.as_ref().map_or(a, |q| &q[q.len().saturating_sub(2)]);
    let turns = whole_turns(arm, arrival, after);
    let b = &turned(std::slice::from_ref(b), &turns)[0];
    let straight = straight.map(|mut q| {
        *q.last_mut().expect("non-empty") = b.clone();
        q
    });
    (travel_to(arm, a, b, straight, speed, approach, carrying, check_links), turns)
}

/// Of each joint's whole turns (multiples of 2 pi), the one that takes the last joints of
/// `after[0]` nearest `near` while every joint vector of `after` stays within the joint's
/// limits (else the next nearer its own turn; 0 where none fits).
fn whole_turns(arm: &ArmReach, near: &[Real], after: &[&[Vec<Real>]]) -> Vec<Real> {
    let tau = 2.0 * PI;
    let b = after[0].last().expect("non-empty");
    arm.arm
        .chain
        .joints
        .iter()
        .enumerate()
        .map(|(j, joint)| {
            let (lo, hi) = after
                .iter()
                .flat_map(|q| q.iter())
                .fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), q| (lo.min(q[j]), hi.max(q[j])));
            let mut k = periods(b[j], near[j], tau);
            while k != 0.0 {
                let s = k * tau;
                if lo + s >= joint.lower && hi + s <= joint.upper {
                    return s;
                }
                k -= k.signum();
            }
            0.0
        })
        .collect()
}

/// `q` with each joint turned by `turns`.
fn turned(q: &[Vec<Real>], turns: &[Real]) -> Vec<Vec<Real>> {
    q.iter().map(|x| x.iter().zip(turns).map(|(v, t)| v + t).collect()).collect()
}

/// [`travel`] to `b`, its straight line `straight` already found.
#[allow(clippy::too_many_arguments)]
fn travel_to(
    arm: &ArmReach,
    a: &[Real],
    b: &[Real],
    straight: Option<Vec<Vec<Real>>>,
    speed: Real,
    approach: Real,
    carrying: Option<Real>,
    check_links: bool,
) -> Vec<Segment> {
    let (za, zb) = (arm.arm.tip(a).point.z, arm.arm.tip(b).point.z);
    // Ends that could not rise to the floor: travel no lower than they are.
    let floor = floor(arm, carrying).min(za - 1e-4).min(zb - 1e-4);
    let link_floor = if check_links {
        link_floor(arm).min(links::lowest(&arm.arm, a) - 1e-4).min(links::lowest(&arm.arm, b) - 1e-4)
    } else {
        Real::NEG_INFINITY
    };
    let mut best: Option<(Real, Vec<Segment>)> = None;
    for lift in LIFTS {
        let (up_a, up_b) = if lift == 0.0 {
            (vec![a.to_vec()], vec![b.to_vec()])
        } else {
            let (ua, ub) = (raise(arm, a, za + lift), raise(arm, b, zb + lift));
            // Neither end rose: the same paths as before.
            if ua.len() == 1 && ub.len() == 1 {
                continue;
            }
            (ua, ub)
        };
        let (ea, eb) = (up_a.last().expect("non-empty"), up_b.last().expect("non-empty"));
        let first = || if lift == 0.0 { straight.clone() } else { line(arm, ea, eb) };
        let ways: [&dyn Fn() -> Option<Vec<Vec<Real>>>; 3] =
            [&first, &|| Some(vec![ea.clone(), eb.clone()]), &|| arc(arm, ea, eb)];
        for way in ways {
            let Some(q) = way() else { continue };
            // By how much the tip and the links clear their floors (negative: miss them);
            // the links along the lifts too, which may fold the arm.
            let whole: Vec<Vec<Real>> = up_a.iter().chain(&q).chain(up_b.iter().rev()).cloned().collect();
            let miss = (lowest(arm, &q) - floor).min(lowest_links(arm, &whole) - link_floor);
            let mut segments = Vec::new();
            if up_a.len() > 1 {
                segments.push(Segment { q: up_a[1..].to_vec(), speed: approach });
            }
            segments.push(Segment { q, speed });
            if up_b.len() > 1 {
                // Down to `b`, the last of the reversed lift.
                segments.push(Segment { q: reversed(&up_b[..up_b.len() - 1]), speed: approach });
            }
            if miss >= 0.0 {
                return segments;
            }
            if best.as_ref().is_none_or(|(m, _)| miss > *m) {
                best = Some((miss, segments));
            }
        }
    }
    best.expect("the joint-space blend is always a way").1
}

/// How far travel lifts both ends, in turn, when the paths at their height dip below the
/// floor (m): small lifts first, since most dips are millimetres.
const LIFTS: [Real; 6] = [0.0, 0.01, 0.03, 0.1, 0.2, 0.3];

/// Clearance of the travelling tool tip (or of its load's bottom) over the objects' tops.
pub const CLEARANCE: Real = 0.01;

/// The lowest a travelling tool tip may pass: [`CLEARANCE`] above the tallest object's top
/// ([`ArmReach::tallest`]: the arm has no poses, so every object counts as near the path),
/// and carrying an object of height `carrying`, that much higher again (its bottom clears
/// the tops), but never above just under `transit_z`, where travel is meant to be.
pub fn floor(arm: &ArmReach, carrying: Option<Real>) -> Real {
    let tops = arm.tallest() + carrying.unwrap_or(0.0);
    (tops + CLEARANCE).min(arm.heights.transit - 1e-3)
}

/// The lowest the travelling links may pass ([`links::lowest`]): [`CLEARANCE`] above the
/// tallest object's top, as the tip (the arm has no poses, so every object counts as near
/// the links); [`travel`] lowers it to where its ends' links are, since an arm whose
/// shoulder stands low (a UR's) always has a link that low.
pub fn link_floor(arm: &ArmReach) -> Real {
    arm.tallest() + CLEARANCE
}

/// The lowest link along `q` ([`links::lowest`]), sampled where no joint moves more than
/// [`LINK_STEP`] between samples: a link swings further between waypoints than the tip
/// (an elbow 0.6 m out moves 6 cm in [`MAX_JOINT_STEP`]).
fn lowest_links(arm: &ArmReach, q: &[Vec<Real>]) -> Real {
    subdivide_by(q, LINK_STEP).iter().map(|x| links::lowest(&arm.arm, x)).fold(Real::INFINITY, Real::min)
}

/// The joint step between the samples of [`lowest_links`] (rad): 1.2 cm at an elbow 0.6 m
/// out.
const LINK_STEP: Real = 0.02;

/// The lowest tool tip along `q` once subdivided as it will be executed.
fn lowest(arm: &ArmReach, q: &[Vec<Real>]) -> Real {
    subdivide(q).iter().map(|x| arm.arm.tip(x).point.z).fold(Real::INFINITY, Real::min)
}

/// Cartesian continuation from `a` through the tip positions `at(f)`, `f` in (0, 1), in
/// `n` steps, the yaw turning evenly from `a`'s to `b`'s; then `b`.
fn continuation(
    arm: &ArmReach,
    a: &[Real],
    b: &[Real],
    n: usize,
    at: impl Fn(Real) -> Point3r,
) -> Option<Vec<Vec<Real>>> {
    let (ya, yb) = (arm.arm.tip(a).yaw(), arm.arm.tip(b).yaw());
    let turn = wrap(yb - ya);
    let mut q = vec![a.to_vec()];
    for k in 1..n {
        let f = k as Real / n as Real;
        let t = Target { point: at(f), yaw: Some(ya + turn * f) };
        q.push(arm.arm.solve(&t, q.last().expect("non-empty"), NEAR)?);
    }
    q.push(b.to_vec());
    Some(q)
}

/// The straight line from `a`'s tip to `b`'s.
fn line(arm: &ArmReach, a: &[Real], b: &[Real]) -> Option<Vec<Vec<Real>>> {
    let (pa, pb) = (arm.arm.tip(a).point, arm.arm.tip(b).point);
    let n = ((pb - pa).norm() / TRAVEL_STEP).ceil() as usize;
    continuation(arm, a, b, n, |f| pa + (pb - pa) * f)
}

/// The arc about the base's vertical axis from `a`'s tip to `b`'s: radius, bearing and
/// height each change evenly (the bearing the shorter way round).
fn arc(arm: &ArmReach, a: &[Real], b: &[Real]) -> Option<Vec<Vec<Real>>> {
    let c = arm.arm.base.translation.vector;
    let (pa, pb) = (arm.arm.tip(a).point, arm.arm.tip(b).point);
    let polar = |p: &Point3r| ((p.x - c.x).hypot(p.y - c.y), (p.y - c.y).atan2(p.x - c.x));
    let ((ra, ba), (rb, bb)) = (polar(&pa), polar(&pb));
    let sweep = wrap(bb - ba);
    let length = (rb - ra).abs().max(ra.max(rb) * sweep.abs()).max((pb.z - pa.z).abs());
    let n = (length / TRAVEL_STEP).ceil().max(2.0) as usize;
    continuation(arm, a, b, n, |f| {
        let (r, bearing) = (ra + (rb - ra) * f, ba + sweep * f);
        Point3r::new(c.x + r * bearing.cos(), c.y + r * bearing.sin(), pa.z + (pb.z - pa.z) * f)
    })
}

/// The rise from joints `q` grasping at `x`; where the arm cannot rise from them to
/// `transit_z` (a joint at its limit, close to the base), the same if it rises clear of the
/// objects' tops with the object carried ([`floor`]: travel covers the rest, as for a push),
/// else from another IK branch with the tip at `x` and the same yaw, found from spread
/// seeds: of those that rise to `transit_z` the one whose top is nearest `near` in joint
/// space (the least reconfiguration), else the one that rises highest. The descent is this
/// rise reversed, so the tool reaches the object on that branch.
fn grasp_rise(arm: &ArmReach, q: &[Real], x: &Point, near: &[Real], layer: &Layer) -> Vec<Vec<Real>> {
    let top = |r: &[Vec<Real>]| arm.arm.tip(r.last().expect("non-empty")).point.z;
    let high = arm.heights.transit - 1e-6;
    let first = rise(arm, q, layer);
    // `floor` is below `transit_z`: a rise to it serves.
    if top(&first) >= floor(arm, Some(layer.z)) {
        return first;
    }
    let apart = |r: &[Vec<Real>]| {
        r.last().expect("non-empty").iter().zip(near).map(|(a, b)| (a - b).abs()).fold(0.0, Real::max)
    };
    let t = Target { point: Point3r::new(x.x, x.y, layer.z), yaw: Some(arm.arm.tip(q).yaw()) };
    let mut branches = Branches { high, nearest: None, highest: Some((top(&first), first)) };
    for seed in arm.arm.seeds(BRANCH_SEEDS) {
        let Some(b) = arm.arm.solve(&t, &seed, 200) else { continue };
        let r = rise(arm, &b, layer);
        branches.offer(top(&r), |r: &Vec<Vec<Real>>| apart(r), r);
    }
    branches.pick().expect("the first rise is a branch")
}

/// Spread seeds tried for another IK branch at a grasp the arm cannot rise from.
const BRANCH_SEEDS: usize = 32;

/// From joints `q`, straight up to height `z` (or as high as the arm follows), keeping the
/// yaw; the first element `q`.
fn raise(arm: &ArmReach, q: &[Real], z: Real) -> Vec<Vec<Real>> {
    lift(arm, q, arm.arm.tip(q).point.z, z, Real::INFINITY)
}

/// Joint-space subdivision so that no joint moves more than [`MAX_JOINT_STEP`] between
/// waypoints.
fn subdivide(q: &[Vec<Real>]) -> Vec<Vec<Real>> {
    subdivide_by(q, MAX_JOINT_STEP)
}

/// Joint-space subdivision so that no joint moves more than `step` between waypoints.
fn subdivide_by(q: &[Vec<Real>], step: Real) -> Vec<Vec<Real>> {
    let mut out = vec![q[0].clone()];
    for w in q.windows(2) {
        let big = w[0].iter().zip(&w[1]).map(|(x, y)| (y - x).abs()).fold(0.0, Real::max);
        let n = (big / step).ceil().max(1.0) as usize;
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

    /// The UR10 as tests/data/ur10.urdf writes it (DH in each joint's origin), mounted as
    /// `bench execute`'s scenes have it.
    fn ur10() -> crate::arm::Arm {
        use crate::arm::chain::{origin, Chain, Joint};
        let rows: [([Real; 3], [Real; 3], Real, Real); 6] = [
            ([0.0, 0.0, 0.1273], [0.0, 0.0, PI], 2.0 * PI, 2.0944),
            ([0.0; 3], [PI / 2.0, 0.0, 0.0], 2.0 * PI, 2.0944),
            ([-0.612, 0.0, 0.0], [0.0; 3], PI, PI),
            ([-0.5723, 0.0, 0.163941], [0.0; 3], 2.0 * PI, PI),
            ([0.0, -0.1157, 0.0], [PI / 2.0, 0.0, 0.0], 2.0 * PI, PI),
            ([0.0, 0.0922, 0.0], [-PI / 2.0, 0.0, 0.0], 2.0 * PI, PI),
        ];
        let joints = rows
            .iter()
            .enumerate()
            .map(|(k, &(xyz, rpy, range, v))| Joint {
                name: format!("ur10_{}", k + 1),
                origin: origin(xyz, rpy),
                axis: crate::math::Vector3r::z_axis(),
                lower: -range,
                upper: range,
                max_speed: v,
            })
            .collect();
        let chain = Chain::new(joints, origin([0.0; 3], [0.0; 3])).expect("valid");
        crate::arm::Arm::new(chain, [0.0, -0.1], 0.0, 0.0, 0.15)
    }

    /// The links' check changes only paths whose links miss their floor: over chains of
    /// random grasps and pushes on the TX90 (shoulder 0.478 m up) and the UR10 (0.127 m:
    /// its links often hang under the objects' tops at the travel's ends), a path built
    /// without the check whose every travel keeps the links no lower than the tops' floor
    /// or its ends is the checked path, waypoint for waypoint; and the checked path never
    /// lets them lower than the unchecked one where that one misses. Catches a check that
    /// rejects clear paths (the floor not lowered to the ends, wrong radii) and one that
    /// picks a worse way.
    #[test]
    fn the_links_check_changes_only_paths_that_miss() {
        use crate::arm::{ArmReach, Heights, MapOptions};
        use crate::math::{Point, Pose, Vector};
        use crate::reach::Reachability;
        use rand::{Rng, SeedableRng};
        for (name, arm) in
            [("tx90", crate::arm::Arm::new(crate::arm::Chain::tx90(), [0.0, -0.1], 0.0, 0.0, 0.15)), ("ur10", ur10())]
        {
            let home = Point::new(0.0, 0.5);
            let reach = ArmReach::new(arm, Heights::default(), home, &MapOptions::default());
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
            let mut from = home_joints(&reach, &home).expect("home");
            let (mut done, mut same, mut changed) = (0, 0, 0);
            while done < 40 {
                let mut point = || Point::new(rng.gen_range(-1.2..1.2), rng.gen_range(-1.2..1.0));
                let (p, q) = (point(), point());
                if !reach.reach(&p) || !reach.reach(&q) {
                    continue;
                }
                let action = if done % 3 == 2 {
                    let d = q - p;
                    let n = d.norm().max(1e-9);
                    Action::Push { start: p, direction: Vector::new(d.x / n, d.y / n), distance: n.min(0.1) }
                } else {
                    Action::Grasp { object: 0, from: Pose::new(p.x, p.y, 0.0), to: Pose::new(q.x, q.y, 1.0) }
                };
                let opts = MotionOptions::default();
                let (Ok(with), Ok(without)) = (
                    step_motion_checking(&reach, &from, &action, &opts, true),
                    step_motion_checking(&reach, &from, &action, &opts, false),
                ) else {
                    continue;
                };
                done += 1;
                let low = |m: &Motion| {
                    let q: Vec<Vec<Real>> = m.waypoints.iter().map(|w| w.1.clone()).collect();
                    lowest_links(&reach, &q)
                };
                // The floor a travel may go to is at least as low as the links at the
                // path's start, pick and place (its rests); a path clear of the tops' floor
                // everywhere is clear of every travel's.
                if low(&without) >= link_floor(&reach) {
                    same += 1;
                    assert!(with == without, "{name}: action {done}: a clear path changed ({action:?})");
                } else {
                    changed += usize::from(with != without);
                    assert!(low(&with) >= low(&without), "{name}: action {done}: the check lowered the links");
                }
                from = with.end().to_vec();
            }
            eprintln!("{name}: {same} clear paths the same, {changed} others changed");
            assert!(same > 0, "{name}: no path was clear");
        }
    }

    /// A point at a uniform bearing about `base`, its distance uniform in `radii`: the random
    /// grasps and pushes of the UR10 tests below.
    fn about_base(rng: &mut impl rand::Rng, base: Point, radii: std::ops::Range<Real>) -> Point {
        let (r, b) = (rng.gen_range(radii), rng.gen_range(-PI..PI));
        base + crate::math::Vector::new(r * b.cos(), r * b.sin())
    }

    /// The TX90 at (0, -0.1) with the sweep's heights for 2 cm cubes: its reach from `home`,
    /// its base point and the heights.
    fn small_cube_tx90(home: Point) -> (crate::arm::ArmReach, Point, crate::arm::Heights) {
        use crate::arm::{ArmReach, Heights, MapOptions};
        let arm = crate::arm::Arm::new(crate::arm::Chain::tx90(), [0.0, -0.1], 0.0, 0.0, 0.15);
        let heights = Heights { grasp: 0.02, push: 0.01, transit: 0.12 };
        (ArmReach::new(arm, heights, home, &MapOptions::default()), Point::new(0.0, -0.1), heights)
    }

    /// Near the TX90's base (2 cm cubes, the sweep's heights), where the map's branch rises
    /// clear of the tops but not to `transit_z` (its elbow at its limit), random pushes and
    /// grasps act on the map's branch: at the push's start and at the pick the joints are
    /// the map's there (joints 1-3 within 0.3 rad), and no tip passes higher than travel's
    /// largest lift over `transit_z`. Catches a push or a grasp that takes another branch
    /// there (joint 1 turned by pi, the arm swung over its base: 5 s each way, issue 21).
    #[test]
    fn near_base_actions_stay_on_the_maps_branch() {
        use crate::math::{Pose, Vector};
        use crate::reach::Reachability;
        use rand::{Rng, SeedableRng};
        let home = Point::new(0.53, 0.0);
        let (reach, base, heights) = small_cube_tx90(home);
        let top = |r: &[Vec<Real>]| reach.arm.tip(r.last().expect("non-empty")).point.z;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut from = home_joints(&reach, &home).expect("home");
        let (mut pushes, mut grasps, mut tries) = (0, 0, 0);
        while (pushes < 8 || grasps < 8) && tries < 4000 {
            tries += 1;
            let (r, b) = (rng.gen_range(0.22..0.32), rng.gen_range(0.0..PI));
            let p = base + Vector::new(r * b.cos(), r * b.sin());
            let push = rng.gen_bool(0.5);
            let layer = if push { &reach.push } else { &reach.grasp };
            // Only points where the map's branch rises clear of the tops but short of
            // `transit_z`, with a margin (the yaw the action asks for moves the wrist).
            let Some(q_map) = reach.joints_at(layer, &p, None, None) else { continue };
            let floor = floor(&reach, (!push).then_some(layer.z));
            let h = top(&rise(&reach, &q_map, layer));
            if h < floor + 0.01 || h > heights.transit - 0.01 {
                continue;
            }
            let action = if push {
                let a = b + rng.gen_range(-0.8..0.8);
                let d = Vector::new(a.cos(), a.sin());
                let Some((_, end)) = reach.range(&p, &d) else { continue };
                if end < 0.06 {
                    continue;
                }
                Action::Push { start: p, direction: d, distance: rng.gen_range(0.05..end.min(0.3)) }
            } else {
                let q = base + Vector::new(rng.gen_range(0.45..0.75), 0.0);
                Action::Grasp { object: 0, from: Pose::new(p.x, p.y, 0.0), to: Pose::new(q.x, q.y, 0.5) }
            };
            let m = step_motion(&reach, &from, &action, &MotionOptions::default()).expect("a path");
            let acting = m
                .waypoints
                .iter()
                .find(|(_, q)| (reach.arm.tip(q).point - Point3r::new(p.x, p.y, layer.z)).norm() < 1e-3)
                .expect("the action's start");
            let apart = (0..3).map(|j| (acting.1[j] - q_map[j]).abs()).fold(0.0, Real::max);
            assert!(apart < 0.3, "{action:?}: {apart} rad from the map's branch");
            let highest = m.waypoints.iter().map(|(_, q)| reach.arm.tip(q).point.z).fold(0.0, Real::max);
            assert!(
                highest <= heights.transit + LIFTS[LIFTS.len() - 1] + 1e-3,
                "{action:?}: the tip rose to {highest}"
            );
            if push {
                pushes += 1;
            } else {
                grasps += 1;
            }
            from = m.end().to_vec();
        }
        assert!(pushes >= 8 && grasps >= 8, "{pushes} pushes and {grasps} grasps near the base");
    }

    /// The UR10 (joint 1 within +-2 pi) carrying objects between random points 0.3-0.9 m
    /// from its base, each grasp's travel passing the base on either side: joint 1 turns
    /// in all no more than the bearings about the base turn (from where the arm is to the
    /// pick, then to the place, each the short way) plus pi, less than a whole turn (descents
    /// and travel's other ways turn it by up to 1.5 rad more). Catches a pick or place on the
    /// map's own turn of joint 1 (a whole turn from where the line past the base ends: that
    /// step took 10.3 s against an estimate of 4.3 s, issue 21).
    #[test]
    fn grasps_past_the_ur10s_base_turn_joint_1_the_short_way() {
        use crate::arm::{ArmReach, Heights, MapOptions};
        use crate::math::Pose;
        use crate::reach::Reachability;
        use rand::SeedableRng;
        let heights = Heights { grasp: 0.05, push: 0.02, transit: 0.12 };
        let home = Point::new(0.0, 0.6);
        let reach = ArmReach::new(ur10(), heights, home, &MapOptions::default());
        let base = Point::new(0.0, -0.1);
        let bearing = |p: &Point| (p.y - base.y).atan2(p.x - base.x);
        let opts = MotionOptions::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut from = home_joints(&reach, &home).expect("home");
        let mut done = 0;
        while done < 24 {
            let (p, q) = (about_base(&mut rng, base, 0.3..0.9), about_base(&mut rng, base, 0.3..0.9));
            if !reach.reach(&p) || !reach.reach(&q) {
                continue;
            }
            let action = Action::Grasp { object: 0, from: Pose::new(p.x, p.y, 0.0), to: Pose::new(q.x, q.y, 0.0) };
            let Ok(m) = step_motion(&reach, &from, &action, &opts) else { continue };
            let tip = reach.arm.tip(&from).point;
            let at = Point::new(tip.x, tip.y);
            let swept = wrap(bearing(&p) - bearing(&at)).abs() + wrap(bearing(&q) - bearing(&p)).abs();
            let turned: Real = m.waypoints.windows(2).map(|w| (w[1].1[0] - w[0].1[0]).abs()).sum();
            assert!(turned <= swept + PI, "{action:?}: joint 1 turned {turned:.2} rad for {swept:.2} of bearing");
            done += 1;
            from = m.end().to_vec();
        }
    }

    /// The estimate (`duration.rs`: the tip's Cartesian path, travel no faster than joint 1
    /// turns the bearing) against the joint path's seconds, on chains of random pushes and
    /// grasps 0.35-0.95 m from the base of the UR10 (joints within +-2 pi), each from where
    /// the last ended: every step whose first joint starts within pi of the middle of its
    /// range (its short way round cannot meet a limit) takes at most 1.3x its estimate plus
    /// 0.6 s (the worst measured: 1.3x plus 0.57 s). Catches travel that ends a whole turn of
    /// a joint from where its line arrives: the UR10's wrist (2 s) or first joint (the tip
    /// swept round the base, 5-7 s) of issue 21's loops (without `whole_turns`: 5.53 s
    /// against an estimate of 3.21 s). Not the TX90: its first joint spans exactly one turn,
    /// so some short ways meet its limit and travel goes the long way, which the estimate
    /// does not see (docs/results/large3d.md, session 22).
    #[test]
    fn the_estimate_bounds_the_joint_paths() {
        use crate::arm::{ArmReach, Heights, MapOptions};
        use crate::duration::{action_seconds, Turn};
        use crate::math::{Pose, Vector};
        use crate::reach::Reachability;
        use rand::{Rng, SeedableRng};
        for (name, arm, heights) in [("ur10", ur10(), Heights { grasp: 0.05, push: 0.02, transit: 0.12 })] {
            let home = Point::new(0.0, 0.6);
            let reach = ArmReach::new(arm, heights, home, &MapOptions::default());
            let base = Point::new(0.0, -0.1);
            let turn = Turn { base, speed: reach.arm.chain.joints[0].max_speed, reached: Some(&reach.grasp) };
            let j1 = &reach.arm.chain.joints[0];
            let mid = (j1.lower + j1.upper) / 2.0;
            let opts = MotionOptions::default();
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
            let mut from = home_joints(&reach, &home).expect("home");
            let (mut judged, mut worst) = (0, 0.0 as Real);
            for _ in 0..400 {
                if judged >= 30 {
                    break;
                }
                let (p, q) = (about_base(&mut rng, base, 0.35..0.95), about_base(&mut rng, base, 0.35..0.95));
                if !reach.reach(&p) || !reach.reach(&q) {
                    continue;
                }
                let action = if rng.gen_bool(0.5) {
                    let d = Vector::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)).normalize();
                    let Some((_, end)) = reach.range(&p, &d) else { continue };
                    if end < 0.05 {
                        continue;
                    }
                    Action::Push { start: p, direction: d, distance: end.min(0.4) }
                } else {
                    Action::Grasp {
                        object: 0,
                        from: Pose::new(p.x, p.y, 0.0),
                        to: Pose::new(q.x, q.y, rng.gen_range(-PI..PI)),
                    }
                };
                let Ok(m) = step_motion(&reach, &from, &action, &opts) else { continue };
                let tip = reach.arm.tip(&from).point;
                let est = action_seconds(&action, &Point::new(tip.x, tip.y), Some(&reach.heights), Some(&turn), &opts);
                if (from[0] - mid).abs() <= PI {
                    judged += 1;
                    worst = worst.max(m.duration() - 1.3 * est);
                    assert!(
                        m.duration() <= 1.3 * est + 0.6,
                        "{name}: {action:?}: {:.2} s against an estimate of {est:.2} s",
                        m.duration()
                    );
                }
                from = m.end().to_vec();
            }
            eprintln!("{name}: {judged} steps judged, worst excess over 1.3x {worst:.2} s");
            assert!(judged >= 30, "{name}: only {judged} steps judged");
        }
    }

    /// The estimate of grasps whose travel passes the TX90's base (the straight line within
    /// 0.1 m of its axis, where the arm does not reach): `motion.rs` travels along the arc
    /// about the base, and so does the estimate. Judged where joint 1 goes the short way
    /// round (its one turn's limits can force the long way, which the estimate does not
    /// see): each step's joint path within 0.3 s + 10% of its estimate. Catches an estimate
    /// that times such travel along the straight line (up to 1 s short a grasp).
    #[test]
    fn the_estimate_follows_travel_round_the_base() {
        use crate::duration::{action_seconds, Turn};
        use crate::math::{Pose, Vector};
        use crate::reach::Reachability;
        use rand::{Rng, SeedableRng};
        let home = Point::new(0.0, 0.5);
        let (reach, base, _) = small_cube_tx90(home);
        let turn = Turn { base, speed: reach.arm.chain.joints[0].max_speed, reached: Some(&reach.grasp) };
        let bearing = |p: &Point| (p.y - base.y).atan2(p.x - base.x);
        let opts = MotionOptions::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let (mut judged, mut worst, mut worst_line) = (0, 0.0 as Real, 0.0 as Real);
        for _ in 0..2000 {
            if judged >= 12 {
                break;
            }
            let (r, b) = (rng.gen_range(0.4..0.8), rng.gen_range(-PI..PI));
            let p = base + Vector::new(r * b.cos(), r * b.sin());
            let (r, b) = (rng.gen_range(0.4..0.8), b + PI + rng.gen_range(-0.15..0.15));
            let q = base + Vector::new(r * b.cos(), r * b.sin());
            if !reach.reach(&p) || !reach.reach(&q) {
                continue;
            }
            // From above home, the step's travel to the pick and its carry.
            let from = home_joints(&reach, &home).expect("home");
            let action = Action::Grasp { object: 0, from: Pose::new(p.x, p.y, 0.0), to: Pose::new(q.x, q.y, 0.0) };
            let Ok(m) = step_motion(&reach, &from, &action, &opts) else { continue };
            let swept = wrap(bearing(&p) - bearing(&home)).abs() + wrap(bearing(&q) - bearing(&p)).abs();
            let turned: Real = m.waypoints.windows(2).map(|w| (w[1].1[0] - w[0].1[0]).abs()).sum();
            if turned > swept + 0.5 {
                continue;
            }
            let est = action_seconds(&action, &home, Some(&reach.heights), Some(&turn), &opts);
            let line =
                action_seconds(&action, &home, Some(&reach.heights), Some(&Turn { reached: None, ..turn }), &opts);
            judged += 1;
            worst = worst.max((m.duration() - est).abs() / (0.3 + 0.1 * est));
            worst_line = worst_line.max((m.duration() - line).abs() / (0.3 + 0.1 * line));
            assert!(
                (m.duration() - est).abs() <= 0.3 + 0.1 * est,
                "{action:?}: {:.2} s against an estimate of {est:.2} s (the line's {line:.2} s)",
                m.duration()
            );
        }
        eprintln!("{judged} judged, worst {worst:.2} of the bound, the line's {worst_line:.2}");
        assert!(judged >= 12, "only {judged} grasps across the base judged");
    }

    #[test]
    fn wrap_is_half_open() {
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), PI);
        assert!((wrap(5.13) - (5.13 - std::f64::consts::TAU)).abs() < 1e-12);
    }
}

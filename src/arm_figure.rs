//! The arm as the pictures and the replay page draw it: its links as capsules between the
//! joint frames (forward kinematics of the core's chain), with the 3D world's radii, and
//! when a step's action begins and ends on its joint path.

use pushgrasp_core::arm::{Arm, Heights};
use pushgrasp_core::math::{Point, Point3r, Real, Vector3r};
use pushgrasp_core::State;
use pushgrasp_core::{Action, Step};
use pushgrasp_world3d::track::ACTING_TOL;
use pushgrasp_world3d::{Track, WorldOptions};

/// A scene's arm, drawable.
#[derive(Clone, Debug)]
pub struct Figure {
    /// The mounted arm.
    pub arm: Arm,
    /// The tip's working heights.
    pub heights: Heights,
    radii: Vec<Real>,
}

impl Figure {
    /// The arm of an arm scene (none for an annulus scene).
    pub fn of(scene: &State) -> Option<Figure> {
        let a = scene.reach().arm()?;
        Some(Figure { arm: a.arm.clone(), heights: a.heights, radii: WorldOptions::default().link_radii })
    }

    /// The points the links join, in the table frame: the pedestal's foot on the table,
    /// each joint's origin, the flange and the tool tip (`dof() + 3` points).
    pub fn points(&self, q: &[Real]) -> Vec<Point3r> {
        let (frames, flange) = self.arm.chain.frames(&self.arm.base, q);
        let first = Point3r::from(frames[0].translation.vector);
        let mut out = Vec::with_capacity(frames.len() + 3);
        out.push(Point3r::new(first.x, first.y, 0.0));
        out.extend(frames.iter().map(|f| Point3r::from(f.translation.vector)));
        out.push(Point3r::from(flange.translation.vector));
        out.push(self.arm.tip(q).point);
        out
    }

    /// The links as `(a, b, radius)`, indices into [`Figure::points`]: the pedestal, then
    /// the link after each joint (the world's capsules). The tool (flange to tip) is not one.
    pub fn links(&self) -> Vec<(usize, usize, Real)> {
        let r = |k: usize| self.radii.get(k).or(self.radii.last()).copied().unwrap_or(0.04);
        (0..=self.arm.dof()).map(|k| (k, k + 1, r(k))).collect()
    }

    /// The bar's yaw at joints `q`: the tool's x axis in the table plane.
    pub fn yaw(&self, q: &[Real]) -> Real {
        let x: Vector3r = self.arm.tip(q).x;
        x.y.atan2(x.x)
    }

    /// A step's timed joint path (none when the plan has no joints for it).
    pub fn track(&self, step: &Step) -> Option<Track> {
        let motion = step.motion.clone()?;
        Some(Track::joints(&self.arm, &self.heights, &step.action, motion))
    }
}

/// How close to `push_z` (m) the tip counts as on a push's line: the push proper, not
/// the descent to it or the rise from it.
const AT_PUSH_HEIGHT: Real = 0.002;

/// When a step's action begins and ends on its track (seconds from the step's start): a
/// grasp's pick and place, a push's first and last waypoint with the tip at `push_z` over
/// its line. Where the path never meets them, the middle third.
pub fn action_window(figure: &Figure, track: &Track, step: &Step) -> (Real, Real) {
    let d = track.duration();
    let window = match &step.action {
        Action::Grasp { .. } => track.pick.zip(track.place),
        Action::Push { start, direction, distance } => {
            let on_line = |t: &Real, q: &[Real]| {
                let p = figure.arm.tip(q).point;
                let x = Point::new(p.x, p.y);
                let s = (x - start).dot(direction).clamp(0.0, *distance);
                let near = (x - (start + direction * s)).norm() <= ACTING_TOL;
                (near && (p.z - figure.heights.push).abs() <= AT_PUSH_HEIGHT).then_some(*t)
            };
            let w = step.motion.as_ref().map_or(&[][..], |m| &m.waypoints[..]);
            let first = w.iter().find_map(|(t, q)| on_line(t, q));
            let last = w.iter().rev().find_map(|(t, q)| on_line(t, q));
            first.zip(last)
        }
    };
    window.filter(|w| w.0 < w.1).unwrap_or((d / 3.0, 2.0 * d / 3.0))
}

//! The two manipulation actions (FORMATS.md, pushgrasp-plan/1): a leaf below the plan and
//! the arm's motion, which both speak of actions.

use crate::math::{Point, Pose, Real, Vector};

/// One manipulation action.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Lift object `object` (scene index) at pose `from`, set it down at pose `to`.
    Grasp {
        /// The object's index in the scene.
        object: usize,
        /// Where it is picked (metres, radians).
        from: Pose,
        /// Where it is set down (metres, radians).
        to: Pose,
    },
    /// Place the bar's centre at `start`, orthogonal to unit `direction`; move it `distance`.
    Push {
        /// The bar's centre where the push begins (metres).
        start: Point,
        /// The push direction, a unit vector.
        direction: Vector,
        /// How far the bar moves (metres).
        distance: Real,
    },
}

impl Action {
    /// Where the end effector must be to begin.
    pub fn start(&self) -> Point {
        match self {
            Action::Grasp { from, .. } => from.point(),
            Action::Push { start, .. } => *start,
        }
    }

    /// Where the end effector is when it is done.
    pub fn end(&self) -> Point {
        match self {
            Action::Grasp { to, .. } => to.point(),
            Action::Push { start, direction, distance } => start + direction * *distance,
        }
    }

    /// Length of the action's own motion.
    pub fn motion(&self) -> Real {
        match self {
            Action::Grasp { from, to, .. } => (to.point() - from.point()).norm(),
            Action::Push { distance, .. } => *distance,
        }
    }

    /// Transit from end-effector position `ee`: to the start, plus the motion (note 13).
    pub fn transit_from(&self, ee: &Point) -> Real {
        (self.start() - ee).norm() + self.motion()
    }
}

//! Executing actions in a physical model of the table (paper §6: pushes are predicted by
//! 2D rigid-body physics). The engine lives outside the core, behind this trait.

use crate::math::{Point, Pose, Real, Vector};
use crate::scene::State;

/// A physics engine that can play a push. `Sync` so that search branches can share it.
pub trait Simulator: Sync {
    /// The poses of every object (scene order) after the bar, centred at `start` and
    /// orthogonal to unit `direction`, moves `distance` along it and the objects settle.
    fn push(&self, scene: &State, start: Point, direction: Vector, distance: Real) -> Vec<Pose>;
}

/// The kinematic model itself as a "simulator": objects translate as the push model says.
/// For tests and for running without an engine; not a physical prediction.
pub struct KinematicModel;

impl Simulator for KinematicModel {
    fn push(&self, scene: &State, start: Point, direction: Vector, distance: Real) -> Vec<Pose> {
        let cost = crate::cost::Cost::of(scene).expect("a valid scene has a cost");
        let (moved, _) = crate::push::predict(scene, &cost, direction, start, distance);
        let mut poses = scene.poses().to_vec();
        for (i, u) in moved {
            poses[i].x += direction.x * u;
            poses[i].y += direction.y * u;
        }
        poses
    }
}

//! A serial chain of revolute joints and its forward kinematics (FORMATS.md, "Arms").
//!
//! Each joint is a rotation about its own axis after a fixed transform from the previous
//! frame (URDF's convention: `origin` then `axis`); fixed joints are folded into the next
//! joint's transform, and what follows the last revolute joint is the flange's offset.

use crate::math::{Isometry3r, Point3r, Real, Unit, Vector3r};
use nalgebra::{Rotation3, Translation3, UnitQuaternion};

/// One revolute joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The joint's name (for messages; URDF's, or `joint_1`..).
    pub name: String,
    /// From the previous joint's frame (after its rotation) to this joint's frame.
    pub origin: Isometry3r,
    /// The rotation axis in this joint's frame.
    pub axis: Unit<Vector3r>,
    /// Lower joint limit (radians).
    pub lower: Real,
    /// Upper joint limit (radians).
    pub upper: Real,
    /// Maximum speed, rad/s.
    pub max_speed: Real,
}

/// A serial revolute chain from the arm's base frame to its flange.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    /// The revolute joints, base first.
    pub joints: Vec<Joint>,
    /// From the last joint's frame (after its rotation) to the flange.
    pub flange: Isometry3r,
}

/// Why a chain is rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ChainError {
    /// No revolute joint.
    #[error("the chain has no revolute joint")]
    Empty,
    /// More joints than [`MAX_JOINTS`].
    #[error("the chain has {count} revolute joints (at most {max})")]
    TooLong {
        /// The chain's revolute joints.
        count: usize,
        /// [`MAX_JOINTS`].
        max: usize,
    },
    /// A joint's values are wrong.
    #[error("joint {joint}: {problem}")]
    Joint {
        /// The joint's name.
        joint: String,
        /// What is wrong with it.
        problem: String,
    },
}

/// More joints than this is no arm this planner is for (and bounds the map's memory).
pub const MAX_JOINTS: usize = 12;

/// A transform from a translation (m) and roll, pitch, yaw (rad), URDF's `origin`.
pub fn origin(xyz: [Real; 3], rpy: [Real; 3]) -> Isometry3r {
    Isometry3r::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

impl Chain {
    /// Checks the chain: at least one joint, finite transforms, unit-able axes, limits in
    /// order and positive speeds.
    pub fn new(joints: Vec<Joint>, flange: Isometry3r) -> Result<Chain, ChainError> {
        if joints.is_empty() {
            return Err(ChainError::Empty);
        }
        if joints.len() > MAX_JOINTS {
            return Err(ChainError::TooLong { count: joints.len(), max: MAX_JOINTS });
        }
        let bad = |j: &Joint, problem: String| ChainError::Joint { joint: j.name.clone(), problem };
        for j in &joints {
            let t = j.origin.translation.vector;
            let r = j.origin.rotation.coords;
            if t.iter().chain(r.iter()).chain(j.axis.iter()).any(|v| !v.is_finite()) || t.norm() > 100.0 {
                return Err(bad(j, "its origin or axis is not finite (or absurdly far)".into()));
            }
            if !(j.lower.is_finite() && j.upper.is_finite() && j.lower < j.upper) {
                return Err(bad(j, format!("limits [{}, {}] are not an interval", j.lower, j.upper)));
            }
            if !(j.max_speed.is_finite() && j.max_speed > 0.0) {
                return Err(bad(j, format!("maximum speed {} must be positive", j.max_speed)));
            }
        }
        // What follows the last joint: checked as a joint's origin is (a NaN rotation
        // there would make every tip NaN and every point silently unreachable).
        let t = flange.translation.vector;
        if t.iter().chain(flange.rotation.coords.iter()).any(|v| !v.is_finite()) || t.norm() > 100.0 {
            return Err(ChainError::Joint {
                joint: "flange".into(),
                problem: "its offset is not finite (or absurdly far)".into(),
            });
        }
        Ok(Chain { joints, flange })
    }

    /// The Staubli TX90 as FORMATS.md tabulates it (ROS-Industrial's staubli_tx90_support).
    pub fn tx90() -> Chain {
        let d = Real::to_radians;
        let (z, y) = (Vector3r::z_axis(), Vector3r::y_axis());
        // (translation, axis, lower, upper, max speed), degrees.
        type Row = ([Real; 3], Unit<Vector3r>, Real, Real, Real);
        let rows: [Row; 6] = [
            ([0.0, 0.0, 0.478], z, -180.0, 180.0, 400.0),
            ([0.050, 0.0, 0.0], y, -130.0, 147.5, 400.0),
            ([0.0, 0.050, 0.425], y, -145.0, 145.0, 430.0),
            ([0.0, 0.0, 0.0], z, -270.0, 270.0, 540.0),
            ([0.0, 0.0, 0.425], y, -115.0, 140.0, 475.0),
            ([0.0, 0.0, 0.100], z, -270.0, 270.0, 760.0),
        ];
        let joints = rows
            .iter()
            .enumerate()
            .map(|(k, &(xyz, axis, lo, hi, v))| Joint {
                name: format!("joint_{}", k + 1),
                origin: origin(xyz, [0.0; 3]),
                axis,
                lower: d(lo),
                upper: d(hi),
                max_speed: d(v),
            })
            .collect();
        Chain::new(joints, Isometry3r::identity()).expect("the built-in chain is valid")
    }

    /// The number of joints (degrees of freedom).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Whether `q` is within every joint's limits (with `slack` radians).
    pub fn within_limits(&self, q: &[Real], slack: Real) -> bool {
        self.joints.iter().zip(q).all(|(j, &v)| v >= j.lower - slack && v <= j.upper + slack)
    }

    /// The frame of each joint (after its origin, before its rotation) and the flange,
    /// both from `base`.
    pub fn frames(&self, base: &Isometry3r, q: &[Real]) -> (Vec<Isometry3r>, Isometry3r) {
        let mut t = *base;
        let mut frames = Vec::with_capacity(self.joints.len());
        for (j, &v) in self.joints.iter().zip(q) {
            t *= j.origin;
            frames.push(t);
            t *= UnitQuaternion::from_axis_angle(&j.axis, v);
        }
        (frames, t * self.flange)
    }

    /// The flange's pose from `base` (forward kinematics).
    pub fn flange(&self, base: &Isometry3r, q: &[Real]) -> Isometry3r {
        let mut t = *base;
        for (j, &v) in self.joints.iter().zip(q) {
            t = t * j.origin * UnitQuaternion::from_axis_angle(&j.axis, v);
        }
        t * self.flange
    }

    /// The furthest any point of the chain's flange can be from the first joint's axis
    /// origin: the sum of the link offsets, an upper bound of the reach.
    pub fn extent(&self) -> Real {
        self.joints.iter().skip(1).map(|j| j.origin.translation.vector.norm()).sum::<Real>()
            + self.flange.translation.vector.norm()
    }

    /// The first joint's origin, from the chain's base frame.
    pub fn shoulder(&self) -> Point3r {
        Point3r::from(self.joints[0].origin.translation.vector)
    }
}

/// A rotation about the table's z axis by `yaw`.
pub(crate) fn yaw_rotation(yaw: Real) -> Rotation3<Real> {
    Rotation3::from_axis_angle(&Vector3r::z_axis(), yaw)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Point3r, b: [Real; 3]) -> bool {
        (a.coords - Vector3r::from(b)).norm() < 1e-12
    }

    /// Hand-computed poses of the TX90 (FORMATS.md's table): upright, and with joint 2 at
    /// 90 degrees (the whole arm above the shoulder lies along +x).
    #[test]
    fn tx90_forward_kinematics_by_hand() {
        let c = Chain::tx90();
        let base = Isometry3r::identity();
        let f = c.flange(&base, &[0.0; 6]);
        // Up: 0.478 + 0.425 + 0.425 + 0.1, out by 0.05 in x and 0.05 in y.
        assert!(close(&Point3r::from(f.translation.vector), [0.05, 0.05, 1.428]));
        let f = c.flange(&base, &[0.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0]);
        // A rotation of +90 degrees about y turns z into +x.
        assert!(close(&Point3r::from(f.translation.vector), [0.05 + 0.95, 0.05, 0.478]));
        let z = f.rotation * Vector3r::z();
        assert!((z - Vector3r::x()).norm() < 1e-12);
        // Joint 1 turns everything about the vertical axis.
        let f = c.flange(&base, &[std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert!(close(&Point3r::from(f.translation.vector), [-0.05, 0.05, 1.428]));
    }

    #[test]
    fn bad_chains_are_named() {
        let mut c = Chain::tx90();
        c.joints[2].lower = 1.0;
        c.joints[2].upper = 0.5;
        let e = Chain::new(c.joints.clone(), c.flange).unwrap_err();
        assert!(e.to_string().contains("joint_3"), "{e}");
        assert_eq!(Chain::new(vec![], Isometry3r::identity()).unwrap_err(), ChainError::Empty);
        let mut c = Chain::tx90();
        c.joints[0].max_speed = 0.0;
        assert!(Chain::new(c.joints, c.flange).is_err());
    }

    /// The flange's rotation and distance are checked too (a NaN rotation was accepted).
    #[test]
    fn a_bad_flange_is_named() {
        let c = Chain::tx90();
        let nan = origin([0.0; 3], [Real::NAN, 0.0, 0.0]);
        let e = Chain::new(c.joints.clone(), nan).unwrap_err();
        assert!(e.to_string().contains("flange"), "{e}");
        let far = origin([1e9, 0.0, 0.0], [0.0; 3]);
        assert!(Chain::new(c.joints.clone(), far).is_err());
        assert!(Chain::new(c.joints, origin([0.0, 0.0, 0.1], [0.0, 1.0, 0.0])).is_ok());
    }
}

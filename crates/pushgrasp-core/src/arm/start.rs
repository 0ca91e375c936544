//! Where a closed-loop answer's joint path starts (FORMATS.md "Commands": `next --joints`,
//! `serve`'s `"joints"`, `Planner.next(joints=...)`): joints a caller reports, checked, and
//! how they and an end-effector position `ee` relate.
//!
//! The joints determine the tool tip: given both, `ee` must lie within [`EE_TOLERANCE`]
//! of the tip (seen from above), and the decision weighs transit from `ee` as given while
//! the path starts at the joints. Given joints alone, `ee` is the tip's planar position.
//! Given `ee` alone, the joints are IK at `ee` at `transit_z` ([`home_joints`]'s solve, the
//! one a plan starts from at `robot.home`).

use crate::arm::motion::home_joints;
use crate::arm::reachability::ArmReach;
use crate::math::{Point, Real};
use crate::scene::SceneError;

/// How far (m, seen from above) an `ee` given with joints may be from their tool tip: a
/// robot's own estimate of its tip is that good; farther, one of the two is wrong.
pub const EE_TOLERANCE: Real = 0.01;

fn invalid(field: impl Into<String>, problem: impl Into<String>) -> SceneError {
    SceneError::Invalid { field: field.into(), problem: problem.into() }
}

/// `q` as the arm's joints: one finite angle per joint, each within its limits (no slack:
/// every waypoint of a plan is). Errors name `joints` (the count) or `joints[k]`.
pub fn checked_joints(arm: &ArmReach, q: &[Real]) -> Result<Vec<Real>, SceneError> {
    let chain = &arm.arm.chain;
    if q.len() != chain.dof() {
        return Err(invalid(
            "joints",
            format!("needs {} angles, one per joint of the arm, found {}", chain.dof(), q.len()),
        ));
    }
    for (k, (j, &v)) in chain.joints.iter().zip(q).enumerate() {
        if !v.is_finite() {
            return Err(invalid(format!("joints[{k}]"), format!("{v} is not a finite number")));
        }
        if v < j.lower || v > j.upper {
            return Err(invalid(
                format!("joints[{k}]"),
                format!("{} at {v} rad is outside its limits [{}, {}]", j.name, j.lower, j.upper),
            ));
        }
    }
    Ok(q.to_vec())
}

/// The tool tip's planar position at joints `q`.
pub fn tip_xy(arm: &ArmReach, q: &[Real]) -> Point {
    let p = arm.arm.tip(q).point;
    Point::new(p.x, p.y)
}

/// `ee` checked against the tip of joints `q` (within [`EE_TOLERANCE`]); the error names
/// `ee`.
pub fn agreeing_ee(arm: &ArmReach, ee: Point, q: &[Real]) -> Result<Point, SceneError> {
    let tip = tip_xy(arm, q);
    let off = (ee - tip).norm();
    if off > EE_TOLERANCE {
        return Err(invalid(
            "ee",
            format!(
                "({}, {}) is {off:.4} m from the tool tip at the given joints ({:.4}, {:.4}); they must agree within {EE_TOLERANCE} m",
                ee.x, ee.y, tip.x, tip.y
            ),
        ));
    }
    Ok(ee)
}

/// The joints with the tool tip above `ee` at `transit_z`, pointing down; the error names
/// `ee`.
pub fn joints_above(arm: &ArmReach, ee: &Point) -> Result<Vec<Real>, SceneError> {
    home_joints(arm, ee).map_err(|e| invalid("ee", format!("the arm cannot be there: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::{Arm, Chain, Heights, MapOptions};

    fn tx90() -> ArmReach {
        let arm = Arm::new(Chain::tx90(), [0.0, 0.0], 0.0, 0.0, 0.1);
        ArmReach::new(arm, Heights::default(), Point::new(0.5, 0.0), &MapOptions::default())
    }

    /// Each rule names its field: the count, a non-finite angle, a limit (either side,
    /// the bound itself accepted), an `ee` too far from the tip; an `ee` at the tip passes.
    #[test]
    fn joints_are_checked_field_by_field() {
        let arm = tx90();
        let field = |e: SceneError| match e {
            SceneError::Invalid { field, .. } | SceneError::Infeasible { field, .. } => field,
        };
        let home = joints_above(&arm, &Point::new(0.5, 0.0)).unwrap();
        assert_eq!(checked_joints(&arm, &home).unwrap(), home);
        assert_eq!(field(checked_joints(&arm, &home[..5]).unwrap_err()), "joints");
        let mut q = home.clone();
        q[2] = f64::NAN;
        assert_eq!(field(checked_joints(&arm, &q).unwrap_err()), "joints[2]");
        let j = &arm.arm.chain.joints[3];
        for (v, ok) in [(j.upper, true), (j.lower, true), (j.upper + 1e-9, false), (j.lower - 1e-9, false)] {
            q = home.clone();
            q[3] = v;
            assert_eq!(
                checked_joints(&arm, &q).map_err(field),
                if ok { Ok(q.clone()) } else { Err("joints[3]".into()) }
            );
        }
        let tip = tip_xy(&arm, &home);
        assert!((tip - Point::new(0.5, 0.0)).norm() < 1e-5, "{tip:?}");
        assert!(agreeing_ee(&arm, tip + crate::math::Vector::new(0.009, 0.0), &home).is_ok());
        assert_eq!(field(agreeing_ee(&arm, tip + crate::math::Vector::new(0.011, 0.0), &home).unwrap_err()), "ee");
        assert_eq!(field(joints_above(&arm, &Point::new(5.0, 0.0)).unwrap_err()), "ee");
    }
}

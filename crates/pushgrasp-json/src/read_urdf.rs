//! Reading an arm from a URDF (FORMATS.md, "Arms": `{"urdf": PATH, "tip": LINK}`): the chain
//! of revolute joints from the root link to `tip`, fixed joints folded in. Text in, a
//! [`Chain`] out; the caller reads the file (this crate never touches files).

use crate::error::JsonError;
use pushgrasp_core::arm::chain::origin;
use pushgrasp_core::arm::{Chain, Joint};
use pushgrasp_core::math::{Isometry3r, Unit, Vector3r};
use pushgrasp_core::scene::{ArmModel, ReachDesc, SceneDesc};
use std::collections::BTreeMap;

/// The field every URDF problem is reported under.
pub const URDF_FIELD: &str = "robot.reach.arm.model.urdf";

fn bad(path: &str, problem: impl std::fmt::Display) -> JsonError {
    JsonError::invalid(URDF_FIELD, format!("{path}: {problem}"))
}

/// The chain from the URDF's root link to link `tip`. `path` only names the file in errors.
pub fn chain_from_urdf(text: &str, tip: &str, path: &str) -> Result<Chain, JsonError> {
    // The XML parser is not ours: a panic inside it must still be an error here.
    let robot = std::panic::catch_unwind(|| urdf_rs::read_from_string(text))
        .map_err(|_| bad(path, "is not a URDF the parser can read"))?
        .map_err(|e| bad(path, format!("is not valid URDF ({e})")))?;
    let by_child: BTreeMap<&str, &urdf_rs::Joint> = robot.joints.iter().map(|j| (j.child.link.as_str(), j)).collect();
    if !robot.links.iter().any(|l| l.name == tip) {
        return Err(bad(path, format!("has no link {tip:?} (the tip)")));
    }
    // Walk from the tip up to the root.
    let mut path_joints = Vec::new();
    let mut link = tip;
    while let Some(j) = by_child.get(link) {
        if path_joints.len() > robot.joints.len() {
            return Err(bad(path, format!("its joints form a loop above link {tip:?}")));
        }
        path_joints.push(*j);
        link = j.parent.link.as_str();
    }
    path_joints.reverse();
    let mut joints = Vec::new();
    let mut pending = Isometry3r::identity();
    for j in path_joints {
        let here = pending * origin(*j.origin.xyz, *j.origin.rpy);
        match &j.joint_type {
            urdf_rs::JointType::Fixed => pending = here,
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                let axis = Vector3r::from(*j.axis.xyz);
                if !(axis.norm() > 1e-9 && axis.iter().all(|v| v.is_finite())) {
                    return Err(bad(path, format!("joint {:?} has no usable axis", j.name)));
                }
                let (mut lower, mut upper) = (j.limit.lower, j.limit.upper);
                if matches!(j.joint_type, urdf_rs::JointType::Continuous) && lower == 0.0 && upper == 0.0 {
                    // A continuous joint without limits: one turn either way.
                    (lower, upper) = (-std::f64::consts::PI, std::f64::consts::PI);
                }
                joints.push(Joint {
                    name: j.name.clone(),
                    origin: here,
                    axis: Unit::new_normalize(axis),
                    lower,
                    upper,
                    max_speed: j.limit.velocity,
                });
                pending = Isometry3r::identity();
            }
            other => {
                return Err(bad(
                    path,
                    format!("joint {:?} is {other:?}, not revolute (only revolute chains are arms here)", j.name),
                ));
            }
        }
    }
    Chain::new(joints, pending).map_err(|e| bad(path, e))
}

/// Replaces a scene's `{"urdf": PATH, "tip": LINK}` model by the chain read from the file,
/// which `load` returns as text (or an error message) given PATH as written.
pub fn resolve_urdf(desc: &mut SceneDesc, load: impl FnOnce(&str) -> Result<String, String>) -> Result<(), JsonError> {
    let ReachDesc::Arm(arm) = &mut desc.reach else { return Ok(()) };
    let ArmModel::Urdf { path, tip } = &arm.model else { return Ok(()) };
    let text = load(path).map_err(|e| bad(path, e))?;
    let chain = chain_from_urdf(&text, tip, path)?;
    arm.model = ArmModel::Chain { chain, source: path.clone(), tip: tip.clone() };
    Ok(())
}

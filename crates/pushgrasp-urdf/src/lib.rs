//! pushgrasp-urdf: an arm read from a URDF (FORMATS.md, "Arms": `{"urdf": PATH, "tip": LINK}`):
//! the chain of revolute joints from the root link to `tip`, fixed joints folded in. Text in,
//! a [`Chain`] out; the caller reads the file (this crate never touches files), and
//! pushgrasp-json resolves a scene's reference to one through it.
//!
//! What a chain needs and the rules for the rest (docs/FORMATS.md, "Arms", additions):
//! - links and joints are each named once, every joint's parent and child is a link of the
//!   file, no link is the child of two joints, and the walk from `tip` up to the root meets
//!   no link twice (no cycles);
//! - `tip` is not the root (some joint leads to it);
//! - every joint on the way is `fixed` (folded into the next joint's origin, or the
//!   flange's), `revolute` or `continuous`; `prismatic`, `floating`, `planar` and joints
//!   that `mimic` another are refused, named;
//! - a `revolute` joint needs its `<limit>` with `lower < upper` and a positive `velocity`;
//! - a `continuous` joint turns without end in URDF; here its range is [-pi, pi] unless its
//!   `<limit>` gives a `lower` and `upper`, as verify_plan.py reads it (a wider range would
//!   let plans through that the independent checker refuses), and it needs a positive
//!   `velocity` all the same (plans are timed by it).

use pushgrasp_core::arm::chain::origin;
use pushgrasp_core::arm::{Chain, Joint};
use pushgrasp_core::math::{Isometry3r, Unit, Vector3r};
use std::collections::{BTreeMap, BTreeSet};

/// Why a URDF gives no chain: the file as named by the caller, then the problem (the link
/// or joint named), e.g. `ur5.urdf: joint "j3": its child link "x" is not defined`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct UrdfError(pub String);

fn bad(path: &str, problem: impl std::fmt::Display) -> UrdfError {
    UrdfError(format!("{path}: {problem}"))
}

/// The chain from the URDF's root link to link `tip`. `path` only names the file in errors.
pub fn chain_from_urdf(text: &str, tip: &str, path: &str) -> Result<Chain, UrdfError> {
    // The XML parser is not ours: a panic inside it must still be an error here.
    let robot = std::panic::catch_unwind(|| urdf_rs::read_from_string(text))
        .map_err(|_| bad(path, "is not a URDF the parser can read"))?
        .map_err(|e| bad(path, format!("is not valid URDF ({e})")))?;
    let mut links = BTreeSet::new();
    for l in &robot.links {
        if !links.insert(l.name.as_str()) {
            return Err(bad(path, format!("link {:?} is defined twice", l.name)));
        }
    }
    let mut names = BTreeSet::new();
    let mut by_child: BTreeMap<&str, &urdf_rs::Joint> = BTreeMap::new();
    for j in &robot.joints {
        if !names.insert(j.name.as_str()) {
            return Err(bad(path, format!("joint {:?} is defined twice", j.name)));
        }
        for (role, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !links.contains(link.as_str()) {
                return Err(bad(path, format!("joint {:?}: its {role} link {link:?} is not defined", j.name)));
            }
        }
        if let Some(other) = by_child.insert(j.child.link.as_str(), j) {
            return Err(bad(
                path,
                format!("link {:?} is the child of two joints ({:?} and {:?})", j.child.link, other.name, j.name),
            ));
        }
    }
    if !links.contains(tip) {
        return Err(bad(path, format!("has no link {tip:?} (the tip)")));
    }
    // Walk from the tip up to the root.
    let mut path_joints = Vec::new();
    let mut seen = BTreeSet::from([tip]);
    let mut link = tip;
    while let Some(j) = by_child.get(link) {
        path_joints.push(*j);
        link = j.parent.link.as_str();
        if !seen.insert(link) {
            return Err(bad(path, format!("its joints form a loop through link {link:?} above the tip {tip:?}")));
        }
    }
    if path_joints.is_empty() {
        return Err(bad(path, format!("link {tip:?} (the tip) is a root: no joint leads to it, so there is no chain")));
    }
    path_joints.reverse();
    let mut joints = Vec::new();
    let mut pending = Isometry3r::identity();
    for j in path_joints {
        let here = pending * origin(*j.origin.xyz, *j.origin.rpy);
        if let Some(m) = &j.mimic {
            return Err(bad(
                path,
                format!("joint {:?} mimics joint {:?} (coupled joints are not supported)", j.name, m.joint),
            ));
        }
        let continuous = match &j.joint_type {
            urdf_rs::JointType::Fixed => {
                pending = here;
                continue;
            }
            urdf_rs::JointType::Revolute => false,
            urdf_rs::JointType::Continuous => true,
            other => {
                let kind = format!("{other:?}").to_lowercase();
                return Err(bad(
                    path,
                    format!("joint {:?} is {kind}, not revolute (only revolute chains are arms here)", j.name),
                ));
            }
        };
        let axis = Vector3r::from(*j.axis.xyz);
        if !(axis.norm() > 1e-9 && axis.iter().all(|v| v.is_finite())) {
            return Err(bad(path, format!("joint {:?} has no usable axis", j.name)));
        }
        let limit = &j.limit;
        if !continuous && *limit == urdf_rs::JointLimit::default() {
            return Err(bad(
                path,
                format!("joint {:?} (revolute) has no <limit> (it needs lower < upper and a velocity)", j.name),
            ));
        }
        let (mut lower, mut upper) = (limit.lower, limit.upper);
        if continuous && lower == 0.0 && upper == 0.0 {
            // A continuous joint without limits: one turn, as verify_plan.py reads it.
            (lower, upper) = (-std::f64::consts::PI, std::f64::consts::PI);
        }
        if !(limit.velocity.is_finite() && limit.velocity > 0.0) {
            return Err(bad(
                path,
                format!(
                    "joint {:?}: <limit velocity> {} must be a positive speed (rad/s; plans are timed by it)",
                    j.name, limit.velocity
                ),
            ));
        }
        joints.push(Joint {
            name: j.name.clone(),
            origin: here,
            axis: Unit::new_normalize(axis),
            lower,
            upper,
            max_speed: limit.velocity,
        });
        pending = Isometry3r::identity();
    }
    Chain::new(joints, pending).map_err(|e| bad(path, e))
}

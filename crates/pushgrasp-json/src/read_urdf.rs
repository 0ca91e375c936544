//! Resolving a scene's `{"urdf": PATH, "tip": LINK}` arm (FORMATS.md, "Arms") into its chain:
//! the caller loads the file, pushgrasp-urdf reads it, and its problems are reported under
//! the scene's field [`URDF_FIELD`].

use crate::error::JsonError;
use pushgrasp_core::{ArmModel, ReachDesc, SceneDesc};
use pushgrasp_urdf::chain_from_urdf;

/// The field every URDF problem is reported under.
pub const URDF_FIELD: &str = "robot.reach.arm.model.urdf";

fn bad(path: &str, problem: impl std::fmt::Display) -> JsonError {
    JsonError::invalid(URDF_FIELD, format!("{path}: {problem}"))
}

/// Replaces a scene's `{"urdf": PATH, "tip": LINK}` model by the chain read from the file,
/// which `load` returns as text (or an error, reported by its message) given PATH as written.
pub fn resolve_urdf<E: std::fmt::Display>(
    desc: &mut SceneDesc,
    load: impl FnOnce(&str) -> Result<String, E>,
) -> Result<(), JsonError> {
    let ReachDesc::Arm(arm) = &mut desc.reach else { return Ok(()) };
    let ArmModel::Urdf { path, tip } = &arm.model else { return Ok(()) };
    let text = load(path).map_err(|e| bad(path, e))?;
    let chain = chain_from_urdf(&text, tip, path).map_err(|e| JsonError::invalid(URDF_FIELD, e.to_string()))?;
    arm.model = ArmModel::Chain { chain, source: path.clone(), tip: tip.clone() };
    Ok(())
}

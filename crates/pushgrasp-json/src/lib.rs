//! pushgrasp-json: the `pushgrasp-scene/1` and `pushgrasp-plan/1` formats of FORMATS.md.
//!
//! The only crate that knows JSON. It reads and writes text, never files. Reading checks
//! the document (syntax, `format`, types, required fields) and reports the path of the
//! offending field (`objects[3].shape.polygon`); the contract's rules are
//! [`pushgrasp_core::State::new`]'s, whose errors are passed through. Unknown fields
//! are ignored, so documents may carry additions; the `_with_warnings` scene readers return
//! each one's path beside the scene (a typo is otherwise silent). Writing is deterministic: the same value
//! gives the same bytes, and numbers read back bit for bit.
//!
//! Files are named by operation and operand (`read_scene.rs`, `write_plan.rs`).

mod error;
mod known_fields;
mod locate;
mod read_options;
mod read_plan;
mod read_scene;
mod read_urdf;
mod read_value;
mod values;
mod write_plan;
mod write_scene;

pub use error::JsonError;
pub use known_fields::Warning;
pub use read_options::{options_from_value, OptionsFor, NEXT_OPTIONS, PLAN_ONLY_OPTIONS};
pub use read_plan::{parse_plan, parse_plan_bytes};
pub use read_scene::{
    parse_scene, parse_scene_with_warnings, read_scene, read_scene_bytes, read_scene_bytes_with_urdf,
    read_scene_bytes_with_warnings, read_scene_with_warnings, SCENE_FORMAT,
};
pub use read_urdf::{chain_from_urdf, resolve_urdf, URDF_FIELD};
pub use read_value::{
    joints_from_value, parse_value, point_from_value, poses_from_value, scene_from_value, scene_from_value_with_urdf,
};
pub use write_plan::{answer_to_json, error_to_json, next_snapped_to_json, next_to_json, plan_to_json, PLAN_FORMAT};
pub use write_scene::scene_desc_to_json;

#[cfg(test)]
mod tests;

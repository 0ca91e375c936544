//! Reading `pushgrasp-scene/1` (FORMATS.md "Scene") into a [`SceneDesc`] or a [`State`].
//!
//! Every field is deserialized as optional so that absence is reported here with its path;
//! unknown fields are ignored (the contract may grow), and the `_with_warnings` readers
//! name each of them (`known_fields.rs` lists the known ones). Only JSON-level structure
//! is checked here; the rules of the contract are [`State::new`]'s.

use crate::error::JsonError;
use crate::known_fields::{scene_warnings, Warning};
use crate::values::{document, point2, points, pose3, required, text, Described, Int, Num, Obj};
use pushgrasp_core::{ArmDesc, ArmModel, ObjectDesc, ReachDesc, RegionDesc, SceneDesc, ShapeDesc, State};
use serde::Deserialize;

/// The value of the `format` field of a scene.
pub const SCENE_FORMAT: &str = "pushgrasp-scene/1";

#[derive(Deserialize)]
struct SceneJson {
    categories: Option<Int>,
    objects: Option<Vec<Obj<ObjectJson>>>,
    regions: Option<Vec<Obj<RegionJson>>>,
    robot: Option<Obj<RobotJson>>,
    pusher: Option<Obj<PusherJson>>,
    friction: Option<Num>,
}

#[derive(Deserialize)]
struct ObjectJson {
    id: Option<String>,
    category: Option<Int>,
    shape: Option<Obj<ShapeJson>>,
    pose: Option<Vec<Num>>,
    height: Option<Num>,
}

#[derive(Deserialize)]
struct ShapeJson {
    #[serde(rename = "box")]
    rect: Option<Vec<Num>>,
    polygon: Option<Vec<Vec<Num>>>,
}

#[derive(Deserialize)]
struct RegionJson {
    id: Option<String>,
    polygon: Option<Vec<Vec<Num>>>,
    capacity: Option<Vec<Int>>,
}

#[derive(Deserialize)]
struct RobotJson {
    base: Option<Vec<Num>>,
    reach: Option<Obj<ReachJson>>,
    home: Option<Vec<Num>>,
}

#[derive(Deserialize)]
struct ReachJson {
    annulus: Option<Vec<Num>>,
    arm: Option<Obj<ArmJson>>,
}

#[derive(Deserialize)]
struct ArmJson {
    /// `"tx90"` or `{"urdf": PATH, "tip": LINK}`: read as a value and told apart below.
    model: Option<serde_json::Value>,
    mount_z: Option<Num>,
    yaw: Option<Num>,
    tool: Option<Num>,
    grasp_z: Option<Num>,
    push_z: Option<Num>,
    transit_z: Option<Num>,
}

impl Described for ArmJson {
    const WHAT: &'static str =
        "an object {\"model\", \"mount_z\", \"yaw\", \"tool\", \"grasp_z\", \"push_z\", \"transit_z\"}";
}

#[derive(Deserialize)]
struct PusherJson {
    width: Option<Num>,
    thickness: Option<Num>,
}

impl Described for SceneJson {
    const WHAT: &'static str = "a pushgrasp-scene/1 object";
}

impl Described for ObjectJson {
    const WHAT: &'static str = "an object {\"id\", \"category\", \"shape\", \"pose\", \"height\"}";
}

impl Described for ShapeJson {
    const WHAT: &'static str = "an object {\"box\": [w, h]} or {\"polygon\": [[x, y], ...]}";
}

impl Described for RegionJson {
    const WHAT: &'static str = "an object {\"id\", \"polygon\", \"capacity\"}";
}

impl Described for RobotJson {
    const WHAT: &'static str = "an object {\"base\", \"reach\", \"home\"}";
}

impl Described for ReachJson {
    const WHAT: &'static str = "an object {\"annulus\": [r_min, r_max]} or {\"arm\": {...}}";
}

impl Described for PusherJson {
    const WHAT: &'static str = "an object {\"width\", \"thickness\"}";
}

/// Parses a `pushgrasp-scene/1` document into its description, checking only the JSON
/// (syntax, format, types, required fields); see [`read_scene`] for the contract's rules.
pub fn parse_scene(text: &str) -> Result<SceneDesc, JsonError> {
    let s: SceneJson = document(text, SCENE_FORMAT)?;
    let categories = required(s.categories, || "categories".into())?.0;
    let objects = required(s.objects, || "objects".into())?
        .into_iter()
        .enumerate()
        .map(|(i, o)| object(&format!("objects[{i}]"), o.0))
        .collect::<Result<Vec<_>, _>>()?;
    let regions = required(s.regions, || "regions".into())?
        .into_iter()
        .enumerate()
        .map(|(j, r)| region(&format!("regions[{j}]"), r.0))
        .collect::<Result<Vec<_>, _>>()?;
    let robot = required(s.robot, || "robot".into())?.0;
    let base = point2("robot.base", &required(robot.base, || "robot.base".into())?)?;
    let reach = required(robot.reach, || "robot.reach".into())?.0;
    let reach = match (reach.annulus, reach.arm) {
        (Some(a), None) => ReachDesc::Annulus(point2("robot.reach.annulus", &a)?),
        (None, Some(arm)) => ReachDesc::Arm(Box::new(arm_desc(arm.0)?)),
        (Some(_), Some(_)) => {
            return Err(JsonError::invalid("robot.reach", "has both \"annulus\" and \"arm\" (needs exactly one)"));
        }
        (None, None) => {
            return Err(JsonError::invalid(
                "robot.reach.annulus",
                "is missing (the reach is {\"annulus\": [r_min, r_max]} or {\"arm\": {...}})",
            ));
        }
    };
    let home = robot.home.map(|h| point2("robot.home", &h)).transpose()?;
    let pusher = required(s.pusher, || "pusher".into())?.0;
    Ok(SceneDesc {
        categories,
        objects,
        regions,
        base,
        reach,
        home,
        pusher_width: required(pusher.width, || "pusher.width".into())?.0,
        pusher_thickness: required(pusher.thickness, || "pusher.thickness".into())?.0,
        friction: s.friction.map(|f| f.0),
    })
}

/// Parses and validates a scene: [`parse_scene`], then [`State::new`].
pub fn read_scene(text: &str) -> Result<State, JsonError> {
    Ok(State::new(&parse_scene(text)?)?)
}

/// [`read_scene`] from bytes, which must be UTF-8.
pub fn read_scene_bytes(bytes: &[u8]) -> Result<State, JsonError> {
    read_scene(text(bytes)?)
}

/// [`read_scene_bytes`] for a scene whose arm may be a URDF: `load` returns the text of the
/// file at PATH as the scene writes it (the caller knows what it is relative to), or an
/// error message.
pub fn read_scene_bytes_with_urdf<E: std::fmt::Display>(
    bytes: &[u8],
    load: impl FnOnce(&str) -> Result<String, E>,
) -> Result<State, JsonError> {
    let mut desc = parse_scene(text(bytes)?)?;
    crate::resolve_urdf(&mut desc, load)?;
    Ok(State::new(&desc)?)
}

/// [`parse_scene`], and beside the description the fields it ignored as unknown (each
/// named by its full path, `robot.hom`).
pub fn parse_scene_with_warnings(text: &str) -> Result<(SceneDesc, Vec<Warning>), JsonError> {
    let desc = parse_scene(text)?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    // The document has just been read, so it is JSON.
    let warnings = serde_json::from_str(text).map(|v| scene_warnings(&v)).unwrap_or_default();
    Ok((desc, warnings))
}

/// [`read_scene`] with the warnings of [`parse_scene_with_warnings`].
pub fn read_scene_with_warnings(text: &str) -> Result<(State, Vec<Warning>), JsonError> {
    let (desc, warnings) = parse_scene_with_warnings(text)?;
    Ok((State::new(&desc)?, warnings))
}

/// [`read_scene_with_warnings`] from bytes, which must be UTF-8.
pub fn read_scene_bytes_with_warnings(bytes: &[u8]) -> Result<(State, Vec<Warning>), JsonError> {
    read_scene_with_warnings(text(bytes)?)
}

fn object(f: &str, o: ObjectJson) -> Result<ObjectDesc, JsonError> {
    let id = required(o.id, || format!("{f}.id"))?;
    let category = required(o.category, || format!("{f}.category"))?.0;
    let shape = required(o.shape, || format!("{f}.shape"))?.0;
    let shape = match (shape.rect, shape.polygon) {
        (Some(b), None) => {
            let [w, h] = point2(&format!("{f}.shape.box"), &b).map_err(|_| {
                JsonError::invalid(format!("{f}.shape.box"), format!("needs 2 numbers [w, h], found {}", b.len()))
            })?;
            ShapeDesc::Box { w, h }
        }
        (None, Some(p)) => ShapeDesc::Polygon(points(&format!("{f}.shape.polygon"), &p)?),
        (Some(_), Some(_)) => {
            return Err(JsonError::invalid(
                format!("{f}.shape"),
                "has both \"box\" and \"polygon\" (needs exactly one)",
            ));
        }
        (None, None) => {
            return Err(JsonError::invalid(format!("{f}.shape"), "needs exactly one of \"box\" or \"polygon\""));
        }
    };
    let pose = pose3(&format!("{f}.pose"), &required(o.pose, || format!("{f}.pose"))?)?;
    Ok(ObjectDesc { id, category, shape, pose, height: o.height.map(|h| h.0) })
}

fn arm_desc(a: ArmJson) -> Result<ArmDesc, JsonError> {
    let f = "robot.reach.arm.model";
    let model = match required(a.model, || f.into())? {
        serde_json::Value::String(name) => ArmModel::Builtin(name),
        serde_json::Value::Object(m) => {
            let part = |key: &str| match m.get(key) {
                Some(serde_json::Value::String(v)) if !v.is_empty() => Ok(v.clone()),
                Some(_) => Err(JsonError::invalid(format!("{f}.{key}"), "needs a non-empty string")),
                None => Err(JsonError::missing(format!("{f}.{key}"))),
            };
            ArmModel::Urdf { path: part("urdf")?, tip: part("tip")? }
        }
        other => {
            return Err(JsonError::invalid(
                f,
                format!("needs \"tx90\" or {{\"urdf\": PATH, \"tip\": LINK}}, found {other}"),
            ));
        }
    };
    let v = |n: Option<Num>| n.map(|x| x.0);
    Ok(ArmDesc {
        model,
        mount_z: v(a.mount_z),
        yaw: v(a.yaw),
        tool: v(a.tool),
        grasp_z: v(a.grasp_z),
        push_z: v(a.push_z),
        transit_z: v(a.transit_z),
    })
}

fn region(f: &str, r: RegionJson) -> Result<RegionDesc, JsonError> {
    Ok(RegionDesc {
        id: required(r.id, || format!("{f}.id"))?,
        polygon: points(&format!("{f}.polygon"), &required(r.polygon, || format!("{f}.polygon"))?)?,
        capacity: required(r.capacity, || format!("{f}.capacity"))?.into_iter().map(|c| c.0).collect(),
    })
}

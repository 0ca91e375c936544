//! Writing a [`SceneDesc`] as `pushgrasp-scene/1`: one object or region per line,
//! deterministic, and read back by [`crate::parse_scene`] to an equal description.

use crate::read_scene::SCENE_FORMAT;
use crate::values::Layout;
use pushgrasp_core::{ArmModel, ReachDesc, SceneDesc, ShapeDesc};
use serde::Serialize;

#[derive(Serialize)]
struct ObjectOut<'a> {
    id: &'a str,
    category: i64,
    shape: ShapeOut<'a>,
    pose: [f64; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    height: Option<f64>,
}

#[derive(Serialize)]
enum ShapeOut<'a> {
    #[serde(rename = "box")]
    Rect([f64; 2]),
    #[serde(rename = "polygon")]
    Polygon(&'a [[f64; 2]]),
}

#[derive(Serialize)]
struct RegionOut<'a> {
    id: &'a str,
    polygon: &'a [[f64; 2]],
    capacity: &'a [i64],
}

#[derive(Serialize)]
struct RobotOut<'a> {
    base: [f64; 2],
    reach: ReachOut<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    home: Option<[f64; 2]>,
}

#[derive(Serialize)]
#[serde(rename_all = "lowercase")]
enum ReachOut<'a> {
    Annulus([f64; 2]),
    Arm(ArmOut<'a>),
}

#[derive(Serialize)]
#[serde(untagged)]
enum ModelOut<'a> {
    Name(&'a str),
    Urdf { urdf: &'a str, tip: &'a str },
}

#[derive(Serialize)]
struct ArmOut<'a> {
    model: ModelOut<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mount_z: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    yaw: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tool: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    grasp_z: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    push_z: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    transit_z: Option<f64>,
}

fn reach(r: &ReachDesc) -> ReachOut<'_> {
    match r {
        ReachDesc::Annulus(a) => ReachOut::Annulus(*a),
        ReachDesc::Arm(a) => ReachOut::Arm(ArmOut {
            model: match &a.model {
                ArmModel::Builtin(name) => ModelOut::Name(name),
                ArmModel::Urdf { path, tip } | ArmModel::Chain { source: path, tip, .. } => {
                    ModelOut::Urdf { urdf: path, tip }
                }
            },
            mount_z: a.mount_z,
            yaw: a.yaw,
            tool: a.tool,
            grasp_z: a.grasp_z,
            push_z: a.push_z,
            transit_z: a.transit_z,
        }),
    }
}

#[derive(Serialize)]
struct PusherOut {
    width: f64,
    thickness: f64,
}

/// The scene as a `pushgrasp-scene/1` document (ends with a newline).
pub fn scene_desc_to_json(desc: &SceneDesc) -> String {
    let objects: Vec<ObjectOut> = desc
        .objects
        .iter()
        .map(|o| ObjectOut {
            id: &o.id,
            category: o.category,
            shape: match &o.shape {
                ShapeDesc::Box { w, h } => ShapeOut::Rect([*w, *h]),
                ShapeDesc::Polygon(p) => ShapeOut::Polygon(p),
            },
            pose: o.pose,
            height: o.height,
        })
        .collect();
    let regions: Vec<RegionOut> =
        desc.regions.iter().map(|r| RegionOut { id: &r.id, polygon: &r.polygon, capacity: &r.capacity }).collect();
    let mut out = Layout::default();
    out.field("format", SCENE_FORMAT);
    out.field("categories", &desc.categories);
    out.list("objects", &objects);
    out.list("regions", &regions);
    out.field("robot", &RobotOut { base: desc.base, reach: reach(&desc.reach), home: desc.home });
    out.field("pusher", &PusherOut { width: desc.pusher_width, thickness: desc.pusher_thickness });
    if let Some(f) = desc.friction {
        out.field("friction", &f);
    }
    out.finish()
}

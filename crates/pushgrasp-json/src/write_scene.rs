//! Writing a [`SceneDesc`] as `pushgrasp-scene/1`: one object or region per line,
//! deterministic, and read back by [`crate::parse_scene`] to an equal description.

use crate::read_scene::SCENE_FORMAT;
use crate::values::Layout;
use pushgrasp_core::scene::{SceneDesc, ShapeDesc};
use serde::Serialize;

#[derive(Serialize)]
struct ObjectOut<'a> {
    id: &'a str,
    category: i64,
    shape: ShapeOut<'a>,
    pose: [f64; 3],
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
struct RobotOut {
    base: [f64; 2],
    reach: ReachOut,
    #[serde(skip_serializing_if = "Option::is_none")]
    home: Option<[f64; 2]>,
}

#[derive(Serialize)]
struct ReachOut {
    annulus: [f64; 2],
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
        })
        .collect();
    let regions: Vec<RegionOut> =
        desc.regions.iter().map(|r| RegionOut { id: &r.id, polygon: &r.polygon, capacity: &r.capacity }).collect();
    let mut out = Layout::default();
    out.field("format", SCENE_FORMAT);
    out.field("categories", &desc.categories);
    out.list("objects", &objects);
    out.list("regions", &regions);
    out.field("robot", &RobotOut { base: desc.base, reach: ReachOut { annulus: desc.annulus }, home: desc.home });
    out.field("pusher", &PusherOut { width: desc.pusher_width, thickness: desc.pusher_thickness });
    if let Some(f) = desc.friction {
        out.field("friction", &f);
    }
    out.finish()
}

//! The scene as the checker needs it, read from the contract's JSON by hand (FORMATS.md,
//! "Scene"). The checker assumes the scene is valid (the planner refused it otherwise) and
//! only reports what it cannot read.

use crate::geometry::Convex;
use crate::values::{num, nums};
use serde_json::Value;

/// One object: its footprint in its own frame, category, height and starting pose.
pub struct Object {
    pub id: String,
    pub category: usize,
    pub shape: Convex,
    pub pose: [f64; 3],
    /// Its own `height`, if the scene gives one.
    pub height: Option<f64>,
}

/// One target region.
pub struct Region {
    pub polygon: Convex,
    pub capacity: Vec<usize>,
}

/// Where the end effector can act.
pub enum Reach {
    Annulus { base: [f64; 2], r_min: f64, r_max: f64 },
    Arm(Box<crate::arm::Arm>),
}

/// A scene: objects, regions, the robot.
pub struct Scene {
    pub categories: usize,
    pub objects: Vec<Object>,
    pub regions: Vec<Region>,
    pub home: [f64; 2],
    pub reach: Reach,
}

fn polygon(v: &Value, what: &str) -> Result<Convex, String> {
    let a = v.as_array().ok_or_else(|| format!("{what}: not a list of points"))?;
    Ok(Convex::new(a.iter().map(|p| nums::<2>(p, what)).collect::<Result<_, _>>()?))
}

impl Scene {
    /// Reads a scene document. `urdf` gives an arm's URDF text when the scene names one.
    pub fn read(v: &Value, urdf: Option<&str>) -> Result<Scene, String> {
        let categories = v["categories"].as_u64().ok_or("categories: not a count")? as usize;
        let objects = v["objects"]
            .as_array()
            .ok_or("objects: not a list")?
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let at = |f: &str| format!("objects[{i}].{f}");
                let shape = if let Some(b) = o["shape"].get("box") {
                    let [w, h] = nums::<2>(b, &at("shape.box"))?;
                    Convex::new(vec![
                        [-w / 2.0, -h / 2.0],
                        [w / 2.0, -h / 2.0],
                        [w / 2.0, h / 2.0],
                        [-w / 2.0, h / 2.0],
                    ])
                } else {
                    polygon(&o["shape"]["polygon"], &at("shape.polygon"))?
                };
                Ok(Object {
                    id: o["id"].as_str().ok_or_else(|| at("id"))?.to_string(),
                    category: o["category"].as_u64().ok_or_else(|| at("category"))? as usize,
                    shape,
                    pose: nums::<3>(&o["pose"], &at("pose"))?,
                    height: o.get("height").map(|h| num(h, &at("height"))).transpose()?,
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        let regions = v["regions"]
            .as_array()
            .ok_or("regions: not a list")?
            .iter()
            .enumerate()
            .map(|(j, r)| {
                Ok(Region {
                    polygon: polygon(&r["polygon"], &format!("regions[{j}].polygon"))?,
                    capacity: r["capacity"]
                        .as_array()
                        .ok_or_else(|| format!("regions[{j}].capacity"))?
                        .iter()
                        .map(|c| c.as_u64().map(|c| c as usize).ok_or_else(|| format!("regions[{j}].capacity")))
                        .collect::<Result<_, _>>()?,
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        let robot = &v["robot"];
        let base = nums::<2>(&robot["base"], "robot.base")?;
        let home = match robot.get("home") {
            Some(h) => nums::<2>(h, "robot.home")?,
            None => base,
        };
        let reach = if let Some(a) = robot["reach"].get("annulus") {
            let [r_min, r_max] = nums::<2>(a, "robot.reach.annulus")?;
            Reach::Annulus { base, r_min, r_max }
        } else if let Some(arm) = robot["reach"].get("arm") {
            Reach::Arm(Box::new(crate::arm::Arm::read(arm, base, urdf)?))
        } else {
            return Err("robot.reach: neither an annulus nor an arm".into());
        };
        Ok(Scene { categories, objects, regions, home, reach })
    }

    /// The height of object `i`: its own, else the arm's `grasp_z`, else 0.05 (FORMATS.md).
    pub fn height(&self, i: usize) -> f64 {
        self.objects[i].height.unwrap_or(match &self.reach {
            Reach::Arm(arm) => arm.grasp_z,
            Reach::Annulus { .. } => 0.05,
        })
    }

    /// Whether the end effector can act at `p` (an arm: some IK solution at `grasp_z`,
    /// tool down, within the limits).
    pub fn reachable(&self, p: [f64; 2]) -> bool {
        match &self.reach {
            Reach::Annulus { base, r_min, r_max } => {
                let d = ((p[0] - base[0]).powi(2) + (p[1] - base[1]).powi(2)).sqrt();
                *r_min - 1e-6 <= d && d <= *r_max + 1e-6
            }
            Reach::Arm(arm) => arm.reachable(p),
        }
    }
}

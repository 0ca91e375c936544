//! The replay page of a `run --world 3d` LOG (FORMATS.md "run"): JSON lines `{"t",
//! "objects": [[x, y, z, qx, qy, qz, qw], ...], "joints", "tool", "held"}`, read against the
//! scene and played as frames of poses (one state and one frame per line), the objects'
//! 3D poses with them, so that a tipped or fallen object shows as it was.

use crate::arm_figure::Figure;
use crate::replay::{fill, floating_points, legend_data, rig, rig_sample, round, scene_data};
use anyhow::{anyhow, bail, Result};
use pushgrasp_core::math::{Point3r, Pose, Real};
use pushgrasp_core::Cost;
use pushgrasp_core::State;
use pushgrasp_core::{Plan, Status};
use pushgrasp_world3d::{Frame, WorldOptions};
use serde_json::{json, Value};

/// Whether `bytes` look like a LOG: the first JSON value is an object with `t` and
/// `objects` (a plan is one object with `format`).
pub fn is_log(bytes: &[u8]) -> bool {
    match serde_json::Deserializer::from_slice(bytes).into_iter::<Value>().next() {
        Some(Ok(Value::Object(m))) => m.contains_key("t") && m.contains_key("objects") && !m.contains_key("format"),
        _ => false,
    }
}

/// The LOG's frames, each checked against the scene; errors name the line and the field.
pub fn parse(scene: &State, bytes: &[u8]) -> Result<Vec<Frame>> {
    let text = std::str::from_utf8(bytes).map_err(|e| anyhow!("not UTF-8: {e}"))?;
    let dof = scene.reach().arm().map(|a| a.arm.dof());
    let mut frames: Vec<Frame> = Vec::new();
    for (k, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let at = |field: &str, why: &str| anyhow!("line {}: {field}: {why}", k + 1);
        let v: Value = serde_json::from_str(line).map_err(|e| anyhow!("line {}: not valid JSON: {e}", k + 1))?;
        let number =
            |x: &Value, field: &str| x.as_f64().filter(|v| v.is_finite()).ok_or_else(|| at(field, "expected a number"));
        let numbers = |x: &Value, field: &str, n: usize| -> Result<Vec<Real>> {
            let a = x.as_array().ok_or_else(|| at(field, &format!("expected an array of {n} numbers")))?;
            if a.len() != n {
                return Err(at(field, &format!("expected {n} numbers, got {}", a.len())));
            }
            a.iter().enumerate().map(|(i, x)| number(x, &format!("{field}[{i}]"))).collect()
        };
        let t = number(&v["t"], "t")?;
        if frames.last().is_some_and(|f| t < f.t) {
            return Err(at("t", &format!("{t} is before the last line's {}", frames.last().map_or(0.0, |f| f.t))));
        }
        let objects = v["objects"].as_array().ok_or_else(|| at("objects", "expected an array"))?;
        if objects.len() != scene.objects().len() {
            bail!("line {}: objects: {} poses for the scene's {} objects", k + 1, objects.len(), scene.objects().len());
        }
        let objects = objects
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let p = numbers(o, &format!("objects[{i}]"), 7)?;
                Ok([p[0], p[1], p[2], p[3], p[4], p[5], p[6]])
            })
            .collect::<Result<Vec<[Real; 7]>>>()?;
        let joints = match (&v["joints"], dof) {
            (Value::Null, None) => None,
            (q, Some(n)) if !q.is_null() => Some(numbers(q, "joints", n)?),
            (_, Some(n)) => return Err(at("joints", &format!("expected the arm's {n} joints"))),
            (_, None) => return Err(at("joints", "expected null: the scene has no arm")),
        };
        let tool = numbers(&v["tool"], "tool", 4)?;
        let held = match &v["held"] {
            Value::Null => None,
            Value::String(id) => Some(
                scene
                    .objects()
                    .iter()
                    .position(|o| &o.id == id)
                    .ok_or_else(|| at("held", &format!("no object {id:?}")))?,
            ),
            _ => return Err(at("held", "expected an object's id or null")),
        };
        frames.push(Frame { t, objects, joints, tool: [tool[0], tool[1], tool[2], tool[3]], held });
    }
    if frames.is_empty() {
        bail!("the LOG has no lines");
    }
    Ok(frames)
}

/// The rotation about the table's z axis of the quaternion `[qx, qy, qz, qw]` (the angle
/// of the object's x axis seen from above).
fn yaw(q: &[Real]) -> Real {
    let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
    (2.0 * (x * y + w * z)).atan2(1.0 - 2.0 * (y * y + z * z))
}

/// Whether an object with orientation `q` leans further from vertical than the world's
/// tip-over angle.
fn tipped(q: &[Real]) -> bool {
    let up_z = 1.0 - 2.0 * (q[0] * q[0] + q[1] * q[1]);
    up_z.clamp(-1.0, 1.0).acos() > WorldOptions::default().tip_over
}

/// J of the objects' planar poses in `f` (none where it is undefined).
fn cost_at(scene: &State, f: &Frame) -> Option<Real> {
    let mut s = scene.clone();
    let poses: Vec<Pose> = f.objects.iter().map(|o| Pose::new(o[0], o[1], yaw(&o[3..]))).collect();
    s.set_poses(&poses);
    Cost::of(&s).map(|c| c.total)
}

/// The page that plays `frames` over `scene`.
pub fn page(scene: &State, frames: &[Frame], title: &str) -> String {
    fill(&data(scene, frames, title))
}

fn data(scene: &State, frames: &[Frame], title: &str) -> Value {
    let first = &frames[0];
    let start = cost_at(scene, first).unwrap_or(0.0);
    // The look of the scene as the LOG starts (bounds, colours, legend): an empty plan.
    let look = crate::render::look(
        scene,
        &Plan { initial_cost: start, steps: Vec::new(), status: Status::Solved, rating: None },
    );
    let entry = |i: usize, o: &[Real; 7]| {
        let mut e = vec![i as Real, round(o[0]), round(o[1]), round(yaw(&o[3..])), round(o[2])];
        e.extend(o[3..].iter().map(|&v| round(v)));
        e
    };
    let mut shown: Vec<Vec<Real>> = first.objects.iter().enumerate().map(|(i, o)| entry(i, o)).collect();
    let mut states = vec![json!(shown)];
    let figure = Figure::of(scene);
    let mut samples = Vec::with_capacity(frames.len());
    let mut timeline = Vec::with_capacity(frames.len());
    for (k, f) in frames.iter().enumerate() {
        if k > 0 {
            let mut changed = Vec::new();
            for (i, o) in f.objects.iter().enumerate() {
                let e = entry(i, o);
                if e != shown[i] {
                    changed.push(json!(e));
                    shown[i] = e;
                }
            }
            states.push(Value::Array(changed));
        }
        samples.push(match (&figure, &f.joints) {
            (Some(fig), Some(q)) => rig_sample(f.t, fig.yaw(q), &fig.points(q)),
            _ => rig_sample(f.t, f.tool[3], &floating_points(Point3r::new(f.tool[0], f.tool[1], f.tool[2]))),
        });
        timeline.push(json!({"t": round(f.t), "s": k, "ee": [round(f.tool[0]), round(f.tool[1])], "held": f.held}));
    }
    let last = frames.last().expect("a LOG has lines");
    let tipped: Vec<&str> = (0..scene.objects().len())
        .filter(|&i| tipped(&last.objects[i][3..]))
        .map(|i| scene.objects()[i].id.as_str())
        .collect();
    let end = cost_at(scene, last).map_or("undefined".to_string(), |c| format!("{c:.3}"));
    let mut rig = rig(scene, figure.as_ref().filter(|_| first.joints.is_some()));
    rig["samples"] = Value::Array(samples);
    json!({
        "format": "pushgrasp-replay/1",
        "title": title,
        "subtitle": format!(
            "{} objects, {} regions; {} frames over {:.1} s of the 3D world, J {start:.3} -> {end}; {}",
            scene.objects().len(),
            scene.regions().len(),
            frames.len(),
            last.t - first.t,
            if tipped.is_empty() { "nothing tipped over".to_string() } else { format!("tipped over: {}", tipped.join(", ")) }
        ),
        "log": true,
        "scene": scene_data(scene, &look),
        "legend": legend_data(&look),
        "initial_cost": start,
        "clock": "Times are the 3D world's simulated seconds.",
        "states": states,
        "frames": timeline,
        "steps": [],
        "rig": rig,
    })
}

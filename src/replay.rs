//! `pushgrasp replay SCENE PLAN --out replay.html`: one self-contained HTML page (inline
//! SVG and JavaScript, nothing fetched) that plays a plan.
//!
//! The page (`replay.html`) is a player of *frames of poses*: a table of object states,
//! each after the first stored as the poses that changed, and a timeline of frames
//! `{t, s, ee}` (seconds, a state index, the end effector's point). Between two frames
//! every pose moves linearly from the first frame's state to the second's, so a push
//! slides the objects it moves from before to after while the bar goes from start to end,
//! and a grasp carries its object along the end effector's path. Steps (the plan's actions
//! with their times) add the action glyphs and the J and transit curves. A logged
//! execution (poses sampled over time) fits the same model: one state and one frame per
//! sample.

use crate::render::{self, hex};
use anyhow::{anyhow, Context, Result};
use pushgrasp_core::math::{Point, Pose, Real};
use pushgrasp_core::plan::{Action, Plan};
use pushgrasp_core::scene::Scene;
use serde_json::{json, Value};
use std::path::PathBuf;

/// The page; `__REPLAY_DATA__` is replaced by the data.
const TEMPLATE: &str = include_str!("replay.html");
const DATA_MARK: &str = "__REPLAY_DATA__";

/// The end effector's speed at 1x, m/s (the page's times are nominal, not the robot's).
const SPEED: Real = 0.5;
/// Shortest transit and action on the page, seconds (so that each can be seen).
const MIN_TRANSIT: Real = 0.2;
const MIN_ACTION: Real = 0.4;
/// Pause after each action, seconds.
const DWELL: Real = 0.15;
/// Poses are written to 10 micrometres and 10 microradians; smaller changes are no change.
const DIGITS: Real = 1e5;

/// Writes a page that plays PLAN over SCENE in a web browser: play and pause, step, scrub,
/// speed, the J and transit curves. It is one file that needs no network.
///
/// Open it in a browser. `#step=K` in its address shows the state after step K, paused
/// (`#step=K&play` plays from there).
#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// The scene (pushgrasp-scene/1); `-` reads standard input.
    #[arg(value_name = "SCENE")]
    scene: PathBuf,
    /// The plan for the scene (pushgrasp-plan/1).
    #[arg(value_name = "PLAN")]
    plan: PathBuf,
    /// The page to write (HTML).
    #[arg(long, value_name = "FILE.html")]
    out: PathBuf,
}

/// Runs `pushgrasp replay`.
pub fn run(a: ReplayArgs) -> Result<u8> {
    let scene = crate::input::read_scene(&a.scene, false)?;
    let bytes = crate::input::read_input(&a.plan)?;
    let plan = pushgrasp_json::parse_plan_bytes(&scene, &bytes).with_context(|| crate::input::label(&a.plan))?;
    let title = format!("pushgrasp replay: {}", crate::input::label(&a.plan));
    std::fs::write(&a.out, page(&scene, &plan, &title))
        .map_err(|e| anyhow!("cannot write: {e}"))
        .with_context(|| crate::input::label(&a.out))?;
    Ok(0)
}

/// The page for `plan` over `scene`.
pub fn page(scene: &Scene, plan: &Plan, title: &str) -> String {
    // JSON is safe inside <script> once no "<" can close it: "<" occurs only in strings,
    // where \u003c means the same.
    let data = data(scene, plan, title).to_string().replace('<', "\\u003c");
    TEMPLATE.replacen(DATA_MARK, &data, 1)
}

fn round(v: Real) -> Real {
    // `+ 0.0` turns -0 into 0.
    (v * DIGITS).round() / DIGITS + 0.0
}

fn pose(p: &Pose) -> [Real; 3] {
    [round(p.x), round(p.y), round(p.theta)]
}

fn point(p: &Point) -> [Real; 2] {
    [round(p.x), round(p.y)]
}

/// The page's data: the scene as drawn, the states, the frames and the steps.
fn data(scene: &Scene, plan: &Plan, title: &str) -> Value {
    let look = render::look(scene, plan);
    let initial = scene.poses();

    // States: the first whole, then what changed.
    let mut states: Vec<Value> = Vec::with_capacity(plan.steps.len() + 1);
    let mut shown: Vec<[Real; 3]> = initial.iter().map(pose).collect();
    states.push(json!(shown.iter().enumerate().map(|(i, p)| json!([i, p[0], p[1], p[2]])).collect::<Vec<_>>()));
    for step in &plan.steps {
        let mut changed = Vec::new();
        for (i, p) in step.state.iter().enumerate().take(shown.len()) {
            let p = pose(p);
            if p != shown[i] {
                changed.push(json!([i, p[0], p[1], p[2]]));
                shown[i] = p;
            }
        }
        states.push(Value::Array(changed));
    }

    // Frames and steps: transit to the action's start, the action, a pause.
    let mut frames = vec![json!({"t": 0.0, "s": 0, "ee": point(&scene.home())})];
    let mut steps = Vec::with_capacity(plan.steps.len());
    let (mut t, mut ee) = (0.0, scene.home());
    let mut transit_so_far = 0.0;
    for (k, step) in plan.steps.iter().enumerate() {
        let a = &step.action;
        let t0 = t;
        let t1 = t0 + ((a.start() - ee).norm() / SPEED).max(MIN_TRANSIT);
        let t2 = t1 + (a.motion() / SPEED).max(MIN_ACTION);
        t = t2 + DWELL;
        frames.push(json!({"t": round(t1), "s": k, "ee": point(&a.start())}));
        frames.push(json!({"t": round(t2), "s": k + 1, "ee": point(&a.end())}));
        frames.push(json!({"t": round(t), "s": k + 1, "ee": point(&a.end())}));
        transit_so_far += step.transit;
        let mut s = json!({
            "t": [round(t0), round(t1), round(t2), round(t)],
            "from_ee": point(&ee),
            "start": point(&a.start()),
            "end": point(&a.end()),
            "cost_after": step.cost_after,
            "transit": step.transit,
            "transit_so_far": transit_so_far,
        });
        match a {
            Action::Grasp { object, from, to } => {
                s["kind"] = json!("grasp");
                s["object"] = json!(object);
                s["words"] = json!(format!(
                    "grasp {} {:.2} m",
                    scene.objects().get(*object).map_or("?", |o| o.id.as_str()),
                    (to.point() - from.point()).norm()
                ));
            }
            Action::Push { direction, distance, .. } => {
                s["kind"] = json!("push");
                s["direction"] = json!(point(&Point::new(direction.x, direction.y)));
                s["words"] = json!(format!("push {distance:.2} m"));
            }
        }
        steps.push(s);
        ee = a.end();
    }

    let shapes: Vec<Value> =
        scene.shapes().iter().map(|s| json!(s.vertices().iter().map(point).collect::<Vec<_>>())).collect();
    let radii: Vec<Real> = scene.shapes().iter().map(|s| round(s.bounding_radius())).collect();
    let objects: Vec<Value> = scene
        .objects()
        .iter()
        .enumerate()
        .map(|(i, o)| json!({"id": o.id, "category": o.category, "shape": o.shape, "colour": hex(look.object[i])}))
        .collect();
    let regions: Vec<Value> = scene
        .regions()
        .iter()
        .enumerate()
        .map(|(j, r)| {
            json!({
                "id": r.id,
                "polygon": r.polygon.vertices().iter().map(point).collect::<Vec<_>>(),
                "fill": hex(look.region_fill[j]),
                "edge": hex(look.region_edge[j]),
                "words": look.region_words[j],
                "anchor": point(&look.region_anchor[j].0),
                "centred": look.region_anchor[j].1,
                "strip": {
                    "width": round(look.region_strip[j].0),
                    "shares": look.region_strip[j].1.iter().map(|(c, share)| json!([hex(*c), round(*share)])).collect::<Vec<_>>(),
                },
            })
        })
        .collect();
    let legend: Vec<Value> = look
        .legend
        .iter()
        .map(|(glyph, colours, words)| {
            let (fill, edge) = colours.map_or((Value::Null, Value::Null), |(f, e)| (json!(hex(f)), json!(hex(e))));
            json!({"glyph": glyph, "fill": fill, "edge": edge, "words": words})
        })
        .collect();
    json!({
        "format": "pushgrasp-replay/1",
        "title": title,
        "subtitle": format!(
            "{} objects, {} regions; {} actions ({} grasps, {} pushes), J {:.3} -> {:.3}, transit {:.2} m; {}",
            scene.objects().len(),
            scene.regions().len(),
            plan.steps.len(),
            plan.grasps(),
            plan.pushes(),
            plan.initial_cost,
            plan.final_cost(),
            plan.transit(),
            if plan.solved() { "solved" } else { "not solved" }
        ),
        "scene": {
            "bounds": [round(look.lo.x), round(look.lo.y), round(look.hi.x), round(look.hi.y)],
            "shapes": shapes,
            "radii": radii,
            "objects": objects,
            "regions": regions,
            "reach": look.reach.iter().map(|run| run.iter().map(point).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "base": point(&scene.reach().base()),
            "home": point(&scene.home()),
            "pusher": [scene.pusher().width, scene.pusher().thickness],
        },
        "legend": legend,
        "initial_cost": plan.initial_cost,
        "speed": SPEED,
        "states": states,
        "frames": frames,
        "steps": steps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use pushgrasp_core::math::Vector;
    use pushgrasp_core::plan::{Status, Step};
    use pushgrasp_core::scene::{ObjectDesc, RegionDesc, SceneDesc, ShapeDesc};

    fn scene(first_id: &str) -> Scene {
        let rect = |x0: f64, x1: f64| vec![[x0, 1.15], [x1, 1.15], [x1, 1.65], [x0, 1.65]];
        let object = |id: &str, category: i64, pose: [f64; 3]| ObjectDesc {
            id: id.to_string(),
            category,
            shape: ShapeDesc::Box { w: 0.05, h: 0.05 },
            pose,
            height: None,
        };
        Scene::new(&SceneDesc {
            categories: 2,
            objects: vec![
                object(first_id, 0, [0.1, 0.7, 0.0]),
                object("o1", 1, [0.2, 0.65, 0.4]),
                object("o2", 0, [-0.3, 0.9, 3.0]),
            ],
            regions: vec![
                RegionDesc { id: "r0".into(), polygon: rect(-1.05, -0.05), capacity: vec![2, 0] },
                RegionDesc { id: "r1".into(), polygon: rect(0.05, 1.05), capacity: vec![0, 1] },
            ],
            base: [0.0, -0.1],
            reach: pushgrasp_core::scene::ReachDesc::Annulus([0.2, 2.0]),
            home: Some([0.0, 0.5]),
            pusher_width: 0.08,
            pusher_thickness: 0.02,
            friction: None,
        })
        .unwrap()
    }

    /// A grasp of o1, then a push that moves o0 a little and o2 across the angle ±pi.
    fn plan(scene: &Scene) -> Plan {
        let mut state = scene.poses().to_vec();
        let grasp = Action::Grasp { object: 1, from: state[1], to: Pose::new(0.5, 1.3, 0.4) };
        state[1] = Pose::new(0.5, 1.3, 0.4);
        let after_grasp = state.clone();
        let push = Action::Push { start: Point::new(-0.3, 0.6), direction: Vector::new(0.0, 1.0), distance: 0.6 };
        state[0] = Pose::new(0.1, 0.72, 0.01);
        state[2] = Pose::new(-0.3, 1.4, -3.0);
        let step = |action: Action, state: Vec<Pose>, cost: f64| Step {
            transit: action.transit_from(&scene.home()),
            action,
            cost_after: cost,
            predicted_cost: cost,
            planning_seconds: 0.0,
            state,
            out_of_time: false,
            motion: None,
        };
        Plan {
            initial_cost: 1.2,
            steps: vec![step(grasp, after_grasp, 0.9), step(push, state, 0.4)],
            status: Status::OutOfActions { limit: 2 },
        }
    }

    /// The data the page embeds, parsed back.
    fn embedded(page: &str) -> Value {
        let open = r#"<script id="replay-data" type="application/json">"#;
        let start = page.find(open).expect("data script") + open.len();
        let len = page[start..].find("</script>").expect("data script's end");
        serde_json::from_str(&page[start..start + len]).expect("the data is JSON")
    }

    #[test]
    fn the_page_is_self_contained_and_embeds_its_data_once() {
        let scene = scene("o0");
        let page = page(&scene, &plan(&scene), "t");
        assert!(!page.contains(DATA_MARK));
        assert_eq!(page.matches("<script").count(), 2, "the data and the player, nothing else");
        // Nothing is fetched: no sources, links, imports or URLs (the SVG namespace is a name).
        for fetch in [" src=", " href=", "@import", "url(", "fetch(", "XMLHttpRequest", "https://"] {
            assert!(!page.contains(fetch), "the page contains {fetch:?}");
        }
        assert_eq!(page.matches("http://").count(), page.matches("http://www.w3.org/2000/svg").count());
        let data = embedded(&page);
        assert_eq!(data["format"], "pushgrasp-replay/1");
        assert_eq!(data["steps"].as_array().unwrap().len(), 2);
    }

    #[test]
    fn a_script_closing_id_cannot_break_out_of_the_data() {
        let scene = scene("</script><script>alert(1)</script>");
        let page = page(&scene, &plan(&scene), "</script>");
        assert_eq!(page.matches("</script>").count(), 2, "one end per script");
        assert_eq!(embedded(&page)["scene"]["objects"][0]["id"], "</script><script>alert(1)</script>");
    }

    /// The states, rebuilt from their changes as the page does, are the plan's states (to
    /// the 10 micrometres written); the frames' times never go back; every step's times are
    /// in order and its frames carry the end effector from the last end to the action's
    /// start, then to its end.
    #[test]
    fn states_and_frames_replay_the_plan() {
        let scene = scene("o0");
        let plan = plan(&scene);
        let data = embedded(&page(&scene, &plan, "t"));
        let f = |v: &Value| v.as_f64().unwrap();
        let states = data["states"].as_array().unwrap();
        assert_eq!(states.len(), plan.steps.len() + 1);
        let mut poses = vec![[f64::NAN; 3]; scene.objects().len()];
        let expected = std::iter::once(scene.poses().to_vec()).chain(plan.steps.iter().map(|s| s.state.clone()));
        for (k, (changes, want)) in states.iter().zip(expected).enumerate() {
            for c in changes.as_array().unwrap() {
                let i = c[0].as_u64().unwrap() as usize;
                poses[i] = [f(&c[1]), f(&c[2]), f(&c[3])];
            }
            for (i, p) in want.iter().enumerate() {
                let got = poses[i];
                assert!((got[0] - p.x).abs() <= 1e-5 && (got[1] - p.y).abs() <= 1e-5, "state {k}, object {i}");
                assert!((got[2] - p.theta).abs() <= 1e-5, "state {k}, object {i}: {} for {}", got[2], p.theta);
            }
        }
        // The grasp changes only its object; the push two.
        assert_eq!(states[1].as_array().unwrap().len(), 1);
        assert_eq!(states[2].as_array().unwrap().len(), 2);

        let frames = data["frames"].as_array().unwrap();
        assert_eq!(frames.len(), 1 + 3 * plan.steps.len());
        assert!(frames.windows(2).all(|w| f(&w[0]["t"]) <= f(&w[1]["t"])), "{frames:?}");
        let steps = data["steps"].as_array().unwrap();
        let mut ee = scene.home();
        for (k, (s, step)) in steps.iter().zip(&plan.steps).enumerate() {
            let t: Vec<f64> = s["t"].as_array().unwrap().iter().map(f).collect();
            assert!(t[0] < t[1] && t[1] < t[2] && t[2] < t[3], "step {k}: {t:?}");
            let at = |frame: &Value, p: &Point| {
                (f(&frame["ee"][0]) - p.x).abs() < 1e-5 && (f(&frame["ee"][1]) - p.y).abs() < 1e-5
            };
            let (before, start, end) = (&frames[3 * k], &frames[3 * k + 1], &frames[3 * k + 2]);
            assert!(at(before, &ee) && at(start, &step.action.start()) && at(end, &step.action.end()), "step {k}");
            assert_eq!(f(&start["t"]), t[1]);
            assert_eq!(f(&end["t"]), t[2]);
            // The action moves from state k to state k + 1.
            assert_eq!((start["s"].as_u64(), end["s"].as_u64()), (Some(k as u64), Some(k as u64 + 1)));
            ee = step.action.end();
        }
        assert_eq!(steps[0]["kind"], "grasp");
        assert_eq!(steps[0]["object"], 1);
        assert_eq!(steps[1]["kind"], "push");
        assert!((f(&steps[1]["transit_so_far"]) - plan.transit()).abs() < 1e-12);
    }

    #[test]
    fn an_empty_plan_is_one_frame() {
        let scene = scene("o0");
        let plan = Plan { initial_cost: 0.5, steps: Vec::new(), status: Status::Solved };
        let data = embedded(&page(&scene, &plan, "t"));
        assert_eq!(data["frames"].as_array().unwrap().len(), 1);
        assert_eq!(data["states"].as_array().unwrap().len(), 1);
        assert_eq!(data["states"][0].as_array().unwrap().len(), 3);
    }
}

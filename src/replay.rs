//! `pushgrasp replay SCENE PLAN|LOG --out replay.html`: one self-contained HTML page (inline
//! SVG, WebGL through an inlined three.js, and JavaScript, nothing fetched) that plays a plan
//! or a `run --world 3d` LOG, from above and in 3D.
//!
//! The page (`replay.html`, with `replay3d.js` for the 3D view) is a player of *frames of
//! poses*: a table of object states, each after the first stored as the poses that changed,
//! and a timeline of frames `{t, s, ee}` (seconds, a state index, the end effector's point).
//! Between two frames every pose moves linearly from the first frame's state to the
//! second's, so a push slides the objects it moves from before to after. Steps (the plan's
//! actions with their times) add the action glyphs and the J and transit curves. The *rig*
//! is the robot over time: samples `[t, yaw, x, y, z, ...]` of the points its links join
//! (forward kinematics done here, so the page has no kinematics), linearly interpolated; a
//! grasped object rides on the tool tip between its pick and place.
//!
//! The clock is the plan's execution time: in an arm plan each step takes its joint path's
//! `duration`; without joints (an annulus scene) the end effector moves at a stated speed.
//! A LOG (see `replay_log.rs`) fits the same model: one state and one frame per line, the
//! objects' 3D poses with them.

use crate::arm_figure::{action_window, Figure};
use crate::render::{self, hex, Look};
use pushgrasp_core::arm::Heights;
use pushgrasp_core::math::{Point, Point3r, Pose, Real};
use pushgrasp_core::State;
use pushgrasp_core::{Action, Plan};
use pushgrasp_world3d::WorldOptions;
use serde_json::{json, Value};
use std::f64::consts::PI;

/// The page; `__REPLAY_DATA__` is replaced by the data, `__THREE__` by three.js and
/// `__VIEW3D__` by the 3D view's script.
const TEMPLATE: &str = include_str!("replay.html");
const DATA_MARK: &str = "__REPLAY_DATA__";
const THREE_MARK: &str = "/*__THREE__*/";
const VIEW3D_MARK: &str = "/*__VIEW3D__*/";
/// three.js (r187) and its OrbitControls, bundled and minified by `assets/three/build.sh`.
const THREE: &str = include_str!("../assets/three/three-bundle.min.js");
const VIEW3D: &str = include_str!("replay3d.js");

/// The end effector's speed at 1x without an arm, m/s (the page's times are then nominal).
const SPEED: Real = 0.5;
/// Shortest transit and action on the page without an arm, seconds (so that each can be seen).
const MIN_TRANSIT: Real = 0.2;
const MIN_ACTION: Real = 0.4;
/// Pause after each action without an arm, seconds.
const DWELL: Real = 0.15;
/// The rig's samples along an arm's joint path, seconds apart at most.
const RIG_EVERY: Real = 0.1;
/// A floating end effector's shaft above its tip, m (the 3D world's tool length).
const FLOATING_SHAFT: Real = 0.3;
/// Poses are written to 10 micrometres and 10 microradians; smaller changes are no change.
const DIGITS: Real = 1e5;

/// The page for `plan` over `scene`.
pub fn page(scene: &State, plan: &Plan, title: &str) -> String {
    fill(&data(scene, plan, title))
}

/// The page with `data` in it.
pub(crate) fn fill(data: &Value) -> String {
    // JSON is safe inside <script> once no "<" can close it: "<" occurs only in strings,
    // where \u003c means the same. The scripts are ours and three.js's, neither has "</script".
    let data = data.to_string().replace('<', "\\u003c");
    TEMPLATE.replacen(THREE_MARK, THREE, 1).replacen(VIEW3D_MARK, VIEW3D, 1).replacen(DATA_MARK, &data, 1)
}

pub(crate) fn round(v: Real) -> Real {
    // `+ 0.0` turns -0 into 0.
    (v * DIGITS).round() / DIGITS + 0.0
}

pub(crate) fn pose(p: &Pose) -> [Real; 3] {
    [round(p.x), round(p.y), round(p.theta)]
}

fn point(p: &Point) -> [Real; 2] {
    [round(p.x), round(p.y)]
}

/// The robot's drawing: what its sampled points mean, without the samples.
pub(crate) fn rig(scene: &State, figure: Option<&Figure>) -> Value {
    let o = WorldOptions::default();
    let (links, shaft) = match figure {
        Some(f) => {
            let n = f.arm.dof() + 3;
            (f.links().iter().map(|&(a, b, r)| json!([a, b, r])).collect::<Vec<_>>(), [n - 2, n - 1])
        }
        None => (Vec::new(), [0, 1]),
    };
    json!({
        "arm": figure.is_some(),
        "links": links,
        "shaft": shaft,
        "shaft_radius": o.shaft_radius,
        "bar": [scene.pusher().width, scene.pusher().thickness, o.bar_height],
    })
}

/// One sample of the rig: time, the bar's yaw, then the points.
pub(crate) fn rig_sample(t: Real, yaw: Real, points: &[Point3r]) -> Value {
    let mut v = vec![round(t), round(yaw)];
    for p in points {
        v.extend([round(p.x), round(p.y), round(p.z)]);
    }
    json!(v)
}

/// A floating end effector's points: the top of its shaft and its tip.
pub(crate) fn floating_points(tip: Point3r) -> [Point3r; 2] {
    [Point3r::new(tip.x, tip.y, tip.z + FLOATING_SHAFT), tip]
}

/// The scene as drawn, in the page's data: bounds, shapes, objects (with their heights),
/// regions, reach, base and home, the pusher.
pub(crate) fn scene_data(scene: &State, look: &Look) -> Value {
    let shapes: Vec<Value> =
        scene.shapes().iter().map(|s| json!(s.vertices().iter().map(point).collect::<Vec<_>>())).collect();
    let radii: Vec<Real> = scene.shapes().iter().map(|s| round(s.bounding_radius())).collect();
    let objects: Vec<Value> = scene
        .objects()
        .iter()
        .enumerate()
        .map(|(i, o)| {
            json!({
                "id": o.id,
                "category": o.category,
                "shape": o.shape,
                "colour": hex(look.object[i]),
                "height": round(scene.height(i)),
            })
        })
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
    json!({
        "bounds": [round(look.lo.x), round(look.lo.y), round(look.hi.x), round(look.hi.y)],
        "shapes": shapes,
        "radii": radii,
        "objects": objects,
        "regions": regions,
        "reach": look.reach.iter().map(|run| run.iter().map(point).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "base": point(&scene.reach().base()),
        "home": point(&scene.home()),
        "pusher": [scene.pusher().width, scene.pusher().thickness],
    })
}

/// The legend's items, in the page's data.
pub(crate) fn legend_data(look: &Look) -> Vec<Value> {
    look.legend
        .iter()
        .map(|(glyph, colours, words)| {
            let (fill, edge) = colours.map_or((Value::Null, Value::Null), |(f, e)| (json!(hex(f)), json!(hex(e))));
            json!({"glyph": glyph, "fill": fill, "edge": edge, "words": words})
        })
        .collect()
}

/// A step's four instants on the page's clock: its transit begins, its action begins and
/// ends, the step ends. And the rig's samples over the step (the first, at `t0`, only for
/// the first step: each step starts where the last ended).
struct Timed {
    t: [Real; 4],
    samples: Vec<Value>,
}

/// The steps timed by the arm's joint paths (every step has one), from `t0`.
fn timed_by_arm(figure: &Figure, plan: &Plan) -> Option<Vec<Timed>> {
    let tracks: Vec<_> = plan.steps.iter().map(|s| figure.track(s)).collect::<Option<_>>()?;
    let mut out = Vec::with_capacity(tracks.len());
    let mut off = 0.0;
    for (k, (track, step)) in tracks.iter().zip(&plan.steps).enumerate() {
        let d = track.duration();
        let (a, b) = action_window(figure, track, step);
        let n = (d / RIG_EVERY).ceil().max(1.0) as usize;
        let mut at: Vec<Real> = (0..=n).map(|i| d * i as Real / n as Real).chain([a, b]).collect();
        at.sort_by(Real::total_cmp);
        at.dedup();
        let samples = at
            .iter()
            .skip(usize::from(k > 0))
            .map(|&t| {
                let q = track.joints_at(t).expect("a joint path");
                rig_sample(off + t, figure.yaw(&q), &figure.points(&q))
            })
            .collect();
        out.push(Timed { t: [off, off + a, off + b, off + d], samples });
        off += d;
    }
    Some(out)
}

/// The steps timed at the nominal speed [`SPEED`], with a floating tool that descends to
/// the action's height and rises between a grasp's pick and place.
fn timed_nominal(scene: &State, plan: &Plan, heights: &Heights) -> Vec<Timed> {
    let mut out = Vec::with_capacity(plan.steps.len());
    let (mut t, mut ee, mut yaw) = (0.0, scene.home(), 0.0);
    let up = |p: &Point, z: Real| Point3r::new(p.x, p.y, z);
    let sample = |t: Real, yaw: Real, p: Point3r| rig_sample(t, yaw, &floating_points(p));
    for (k, step) in plan.steps.iter().enumerate() {
        let a = &step.action;
        let t0 = t;
        let t1 = t0 + ((a.start() - ee).norm() / SPEED).max(MIN_TRANSIT);
        let t2 = t1 + (a.motion() / SPEED).max(MIN_ACTION);
        t = t2 + DWELL;
        let mut samples = Vec::new();
        if k == 0 {
            samples.push(sample(t0, yaw, up(&ee, heights.transit)));
        }
        match a {
            Action::Push { direction, .. } => {
                yaw = direction.y.atan2(direction.x) + PI / 2.0;
                samples.push(sample(t1, yaw, up(&a.start(), heights.push)));
                samples.push(sample(t2, yaw, up(&a.end(), heights.push)));
            }
            Action::Grasp { from, to, .. } => {
                // The tool turns the object from its pose to its place's on the way.
                let mid = Point::from((a.start().coords + a.end().coords) / 2.0);
                let turn = pushgrasp_core::arm::reachability::wrap_angle(to.theta - from.theta);
                samples.push(sample(t1, yaw, up(&a.start(), heights.grasp)));
                samples.push(sample((t1 + t2) / 2.0, yaw + turn / 2.0, up(&mid, heights.transit)));
                yaw += turn;
                samples.push(sample(t2, yaw, up(&a.end(), heights.grasp)));
            }
        }
        samples.push(sample(t, yaw, up(&a.end(), heights.transit)));
        out.push(Timed { t: [t0, t1, t2, t], samples });
        ee = a.end();
    }
    out
}

/// The page's data: the scene as drawn, the states, the frames, the steps and the rig.
fn data(scene: &State, plan: &Plan, title: &str) -> Value {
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

    // The clock: the arm's joint paths where the plan has them, else the nominal speed.
    let figure = Figure::of(scene);
    let by_arm = figure.as_ref().and_then(|f| timed_by_arm(f, plan));
    let heights = figure.as_ref().map_or_else(Heights::default, |f| f.heights);
    let arm_clock = by_arm.is_some();
    let timed = by_arm.unwrap_or_else(|| timed_nominal(scene, plan, &heights));
    let mut samples: Vec<Value> = timed.iter().flat_map(|s| s.samples.iter().cloned()).collect();
    if plan.steps.is_empty() {
        // The robot at rest at home.
        let home = Point3r::new(scene.home().x, scene.home().y, heights.transit);
        let at_home = scene.reach().arm().and_then(|a| pushgrasp_core::arm::motion::home_joints(a, &scene.home()).ok());
        samples.push(match (&figure, at_home) {
            (Some(f), Some(q)) => rig_sample(0.0, f.yaw(&q), &f.points(&q)),
            _ => rig_sample(0.0, 0.0, &floating_points(home)),
        });
    }
    let mut rig = rig(scene, if arm_clock { figure.as_ref() } else { None });
    rig["samples"] = Value::Array(samples);

    // Frames and steps: transit to the action's start, the action, (a pause).
    let mut frames = vec![json!({"t": 0.0, "s": 0, "ee": point(&scene.home())})];
    let mut steps = Vec::with_capacity(plan.steps.len());
    let mut ee = scene.home();
    let mut transit_so_far = 0.0;
    for (k, (step, timed)) in plan.steps.iter().zip(&timed).enumerate() {
        let a = &step.action;
        let [t0, t1, t2, t3] = timed.t.map(round);
        frames.push(json!({"t": t1, "s": k, "ee": point(&a.start())}));
        frames.push(json!({"t": t2, "s": k + 1, "ee": point(&a.end())}));
        frames.push(json!({"t": t3, "s": k + 1, "ee": point(&a.end())}));
        transit_so_far += step.transit;
        let mut s = json!({
            "t": [t0, t1, t2, t3],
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

    let clock = if arm_clock {
        format!("Times are the plan's: each step takes its joint path's duration ({:.1} s in all).", plan.duration())
    } else {
        format!("Times are nominal (no joint paths): the end effector at {SPEED} m/s at 1x.")
    };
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
        "scene": scene_data(scene, &look),
        "legend": legend_data(&look),
        "initial_cost": plan.initial_cost,
        "clock": clock,
        "states": states,
        "frames": frames,
        "steps": steps,
        "rig": rig,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use pushgrasp_core::{math::Vector, ObjectDesc, RegionDesc, SceneDesc, ShapeDesc, Status, Step};

    fn scene(first_id: &str) -> State {
        let rect = |x0: f64, x1: f64| vec![[x0, 1.15], [x1, 1.15], [x1, 1.65], [x0, 1.65]];
        let object = |id: &str, category: i64, pose: [f64; 3]| ObjectDesc {
            id: id.to_string(),
            category,
            shape: ShapeDesc::Box { w: 0.05, h: 0.05 },
            pose,
            height: None,
        };
        State::new(&SceneDesc {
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
            reach: pushgrasp_core::ReachDesc::Annulus([0.2, 2.0]),
            home: Some([0.0, 0.5]),
            pusher_width: 0.08,
            pusher_thickness: 0.02,
            friction: None,
        })
        .unwrap()
    }

    /// A grasp of o1, then a push that moves o0 a little and o2 across the angle ±pi.
    fn plan(scene: &State) -> Plan {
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
            rating: None,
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
        assert_eq!(page.matches("<script").count(), 4, "the data, three.js, the 3D view and the player, nothing else");
        assert!(page.contains(THREE) && page.contains(VIEW3D), "three.js and the 3D view are inlined");
        // Nothing is fetched: no sources, links, imports or URLs (the SVG and XHTML
        // namespaces, the latter in three.js, are names).
        for fetch in [" src=", " href=", "@import", "url(", "fetch(", "XMLHttpRequest", "https://", "import("] {
            assert!(!page.contains(fetch), "the page contains {fetch:?}");
        }
        let names = ["http://www.w3.org/2000/svg", "http://www.w3.org/1999/xhtml"];
        assert_eq!(page.matches("http://").count(), names.iter().map(|n| page.matches(n).count()).sum::<usize>());
        let data = embedded(&page);
        assert_eq!(data["format"], "pushgrasp-replay/1");
        assert_eq!(data["steps"].as_array().unwrap().len(), 2);
    }

    #[test]
    fn a_script_closing_id_cannot_break_out_of_the_data() {
        let scene = scene("</script><script>alert(1)</script>");
        let page = page(&scene, &plan(&scene), "</script>");
        assert_eq!(page.matches("</script>").count(), 4, "one end per script");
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
        let plan = Plan { initial_cost: 0.5, steps: Vec::new(), status: Status::Solved, rating: None };
        let data = embedded(&page(&scene, &plan, "t"));
        assert_eq!(data["frames"].as_array().unwrap().len(), 1);
        assert_eq!(data["states"].as_array().unwrap().len(), 1);
        assert_eq!(data["states"][0].as_array().unwrap().len(), 3);
    }
}

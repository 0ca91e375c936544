//! Unit tests: one per error kind, round trips, and a proptest "stable fuzz" of read_scene.

use crate::*;
use proptest::prelude::*;
use pushgrasp_core::math::{Point, Pose, Vector};
use pushgrasp_core::{Action, Plan, Status, Step};
use pushgrasp_core::{ObjectDesc, ReachDesc, RegionDesc, SceneDesc, ShapeDesc};
use serde_json::{json, Value};
use std::collections::BTreeSet;

/// A small valid scene in the style of the shared `odd_n24.json`: three categories, boxes,
/// a triangle and a pentagon, a square and a triangular region, extra unknown fields.
const SCENE: &str = r#"{
  "format": "pushgrasp-scene/1",
  "categories": 3,
  "objects": [
    {"id": "o0", "category": 0, "shape": {"box": [0.04, 0.07]}, "pose": [0.5, 0.6, 1.457104]},
    {"id": "o1", "category": 2, "shape": {"polygon": [[0.035, 0.0], [-0.0175, 0.030310889132455356], [-0.0175, -0.030310889132455346]]},
     "pose": [-0.686392, 0.575641, 1.343412]},
    {"id": "o2", "category": 0, "shape": {"polygon": [[0.009270509831248417, -0.02853169548885461], [-0.024270509831248427, -0.01763355756877419],
     [-0.02427050983124842, 0.017633557568774196], [0.009270509831248424, 0.028531695488854605], [0.03, 0.0]]},
     "pose": [0.772908, 0.067092, -2.094225]},
    {"id": "o3", "category": 1, "shape": {"box": [0.05, 0.05]}, "pose": [0.205431, 0.673651, -1.116371]}
  ],
  "regions": [
    {"id": "r0", "polygon": [[-0.9, 0.9], [-0.3, 0.9], [-0.3, 1.4], [-0.9, 1.4]], "capacity": [10, 0, 3]},
    {"id": "r1", "polygon": [[0.6, 1.5], [0.12, 0.92], [1.07, 0.92]], "capacity": [0, 5, 3]}
  ],
  "robot": {"base": [0.0, -0.1], "reach": {"annulus": [0.2, 2.0]}, "home": [0.0, 0.5]},
  "pusher": {"width": 0.08, "thickness": 0.02},
  "friction": 0.4,
  "comment": "unknown fields are allowed"
}"#;

fn base() -> Value {
    serde_json::from_str(SCENE).unwrap()
}

/// The base scene with one change.
fn with(change: impl FnOnce(&mut Value)) -> String {
    let mut v = base();
    change(&mut v);
    serde_json::to_string(&v).unwrap()
}

fn err(text: &str) -> JsonError {
    match read_scene(text) {
        Ok(_) => panic!("accepted: {text}"),
        Err(e) => e,
    }
}

/// The error names `field` and its message contains `word`.
fn assert_err(text: &str, field: &str, word: &str) {
    let e = err(text);
    let msg = e.to_string();
    assert_eq!(e.field(), Some(field), "{msg}");
    assert!(msg.starts_with(field), "{msg}");
    assert!(msg.contains(word), "{msg} lacks {word:?}");
}

#[test]
fn the_base_scene_is_valid() {
    let d = parse_scene(SCENE).unwrap();
    assert_eq!(d.categories, 3);
    assert_eq!(d.objects.len(), 4);
    assert_eq!(d.objects[0].shape, ShapeDesc::Box { w: 0.04, h: 0.07 });
    assert!(matches!(d.objects[1].shape, ShapeDesc::Polygon(ref p) if p.len() == 3));
    assert_eq!(d.regions[1].capacity, vec![0, 5, 3]);
    assert_eq!(d.reach, ReachDesc::Annulus([0.2, 2.0]));
    assert_eq!(d.home, Some([0.0, 0.5]));
    assert_eq!(d.friction, Some(0.4));
    let s = read_scene(SCENE).unwrap();
    assert_eq!(s.objects().len(), 4);
    assert!(read_scene_bytes(SCENE.as_bytes()).is_ok());
}

#[test]
fn optional_fields_default() {
    let d = parse_scene(&with(|v| {
        v["robot"].as_object_mut().unwrap().remove("home");
        v.as_object_mut().unwrap().remove("friction");
    }))
    .unwrap();
    assert_eq!((d.home, d.friction), (None, None));
    assert!(read_scene(&format!("\u{feff}{SCENE}")).is_ok(), "a byte-order mark is tolerated");
}

#[test]
fn empty() {
    assert_eq!(err(""), JsonError::Empty);
    assert_eq!(err(" \n\t \r\n"), JsonError::Empty);
    assert_eq!(err("").to_string(), "the file is empty");
}

#[test]
fn not_utf8() {
    assert!(matches!(read_scene_bytes(b"{\"format\": \"\xff\"}"), Err(JsonError::NotUtf8 { offset: 12 })));
}

#[test]
fn syntax() {
    let e = err("{ this is not json");
    assert!(matches!(e, JsonError::Syntax { line: 1, column: 3, .. }), "{e:?}");
    assert!(e.to_string().starts_with("not valid JSON at line 1 column 3: "), "{e}");
    // JSON has no NaN: refused, named by its field (below).
    let nan = SCENE.replace("[0.5, 0.6, 1.457104]", "[NaN, 0.6, 1.457104]");
    assert!(matches!(err(&nan), JsonError::NotANumber { line: 5, column: 74, .. }), "{:?}", err(&nan));
    assert!(matches!(err(&format!("{SCENE} x")), JsonError::Syntax { .. }), "trailing garbage");
    assert!(matches!(err(&SCENE[..SCENE.len() / 2]), JsonError::Syntax { .. }), "truncated");
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    assert_err(&"[".repeat(100_000), "(top level)", "expected a JSON object");
    assert!(matches!(err(&"{\"a\":".repeat(100_000)), JsonError::Syntax { .. }));
    // Deep nesting in an unknown field is skipped without recursion: accepted.
    let hidden = SCENE.replacen('{', &format!("{{\"x\": {}1{},", "[".repeat(200_000), "]".repeat(200_000)), 1);
    assert!(read_scene(&hidden).is_ok());
    let known = SCENE.replacen("\"pose\": [0.5, 0.6, 1.457104]", &format!("\"pose\": {}", "[".repeat(200_000)), 1);
    assert!(matches!(err(&known), JsonError::Syntax { .. }), "{:?}", err(&known));
}

#[test]
fn format() {
    let e = err(&with(|v| v["format"] = json!("pushgrasp-scene/9")));
    assert_eq!(e, JsonError::Format { found: "pushgrasp-scene/9".into(), expected: "pushgrasp-scene/1" });
    assert_eq!(e.to_string(), r#"format: found "pushgrasp-scene/9", expected "pushgrasp-scene/1""#);
    assert_err(&with(|v| v["format"] = json!(1)), "format", "must be the string");
    assert_err(&with(|v| drop(v.as_object_mut().unwrap().remove("format"))), "format", "missing");
    // The format is checked before the fields, wherever it is in the file.
    let late = SCENE.replacen("\"format\": \"pushgrasp-scene/1\",", "\"categories\": \"x\",", 1);
    let late = late.replacen("\"comment\"", "\"format\": \"other\", \"comment\"", 1);
    assert!(matches!(err(&late), JsonError::Format { .. }), "{:?}", err(&late));
}

#[test]
fn top_level_not_an_object() {
    assert_err("[1, 2]", "(top level)", "object");
    assert_err("3", "(top level)", "object");
    assert_err(&with(|v| v["pusher"] = json!([0.08, 0.02])), "pusher", "expected an object");
}

#[test]
fn missing_fields() {
    for key in ["categories", "objects", "regions", "robot", "pusher"] {
        assert_err(&with(|v| drop(v.as_object_mut().unwrap().remove(key))), key, "missing");
    }
    assert_err(&with(|v| drop(v["objects"][1].as_object_mut().unwrap().remove("pose"))), "objects[1].pose", "missing");
    assert_err(&with(|v| v["objects"][1]["pose"] = Value::Null), "objects[1].pose", "missing");
    assert_err(
        &with(|v| drop(v["regions"][1].as_object_mut().unwrap().remove("capacity"))),
        "regions[1].capacity",
        "missing",
    );
    assert_err(&with(|v| drop(v["pusher"].as_object_mut().unwrap().remove("width"))), "pusher.width", "missing");
    assert_err(&with(|v| drop(v["robot"].as_object_mut().unwrap().remove("base"))), "robot.base", "missing");
    assert_err(&with(|v| v["robot"]["reach"] = json!({"ik": "ur5"})), "robot.reach.annulus", "missing");
}

#[test]
fn mistyped_fields() {
    assert_err(&with(|v| v["objects"][2]["pose"][0] = json!("0.5")), "objects[2].pose[0]", "expected a number");
    assert_err(&with(|v| v["regions"][0]["capacity"][1] = json!(2.5)), "regions[0].capacity[1]", "expected an integer");
    assert_err(&with(|v| v["regions"][0]["capacity"][1] = json!("2")), "regions[0].capacity[1]", "expected an integer");
    assert_err(&with(|v| v["objects"][1]["category"] = json!(0.5)), "objects[1].category", "expected an integer");
    assert_err(&with(|v| v["categories"] = json!("3")), "categories", "expected an integer");
    assert_err(&with(|v| v["objects"][0]["id"] = json!(7)), "objects[0].id", "expected a string");
    assert_err(&with(|v| v["objects"] = json!({})), "objects", "sequence");
    assert_err(&with(|v| v["objects"][3]["shape"]["polygon"] = json!(3)), "objects[3].shape.polygon", "sequence");
    assert_err(&with(|v| v["regions"][0]["capacity"][1] = json!(u64::MAX)), "regions[0].capacity[1]", "2^63");
    let e = err(&with(|v| v["pusher"]["width"] = json!(true)));
    assert!(matches!(e, JsonError::Type { line: 1, .. }), "{e:?}");
}

#[test]
fn integral_floats_are_integers() {
    let d = parse_scene(&with(|v| v["regions"][0]["capacity"][0] = json!(10.0))).unwrap();
    assert_eq!(d.regions[0].capacity[0], 10);
}

#[test]
fn out_of_range_numbers() {
    let big = SCENE.replace("[0.5, 0.6, 1.457104]", "[1e400, 0.6, 1.457104]");
    assert_err(&big, "objects[0].pose[0]", "out of range");
}

#[test]
fn shapes_and_points() {
    assert_err(
        &with(|v| v["objects"][0]["shape"]["polygon"] = json!([[0, 0], [1, 0], [0, 1]])),
        "objects[0].shape",
        "both",
    );
    assert_err(&with(|v| v["objects"][0]["shape"] = json!({"circle": 0.1})), "objects[0].shape", "exactly one");
    assert_err(&with(|v| v["objects"][0]["shape"]["box"] = json!([0.1])), "objects[0].shape.box", "[w, h]");
    assert_err(&with(|v| v["objects"][0]["pose"] = json!([0.5, 0.6])), "objects[0].pose", "needs 3");
    assert_err(&with(|v| v["regions"][1]["polygon"][2] = json!([1, 2, 3])), "regions[1].polygon[2]", "needs 2");
    assert_err(&with(|v| v["robot"]["reach"]["annulus"] = json!([1])), "robot.reach.annulus", "needs 2");
}

#[test]
fn duplicate_keys() {
    let dup = SCENE.replacen("\"categories\": 3,", "\"categories\": 3, \"categories\": 3,", 1);
    assert_err(&dup, "(top level)", "duplicate field");
}

#[test]
fn scene_errors_keep_their_path() {
    assert_err(
        &with(|v| v["objects"][1]["shape"]["polygon"] = json!([[0, 0], [0.01, 0], [0.02, 0]])),
        "objects[1].shape.polygon",
        "collinear",
    );
    assert_err(&with(|v| v["objects"][2]["category"] = json!(-1)), "objects[2].category", "out of range");
    assert_err(&with(|v| v["regions"][0]["capacity"][2] = json!(-3)), "regions[0].capacity[2]", "negative");
    assert_err(&with(|v| v["robot"]["reach"]["annulus"] = json!([2.0, 0.2])), "robot.reach.annulus", "inverted");
    let e = err(&with(|v| v["objects"][3]["pose"] = json!([5.0, 5.0, 0.0])));
    assert!(e.is_infeasible(), "{e}");
    assert_eq!(e.field(), Some("objects[3].pose"));
}

fn desc_strategy() -> impl Strategy<Value = SceneDesc> {
    let num = || prop_oneof![any::<f64>().prop_filter("finite", |v| v.is_finite()), -10.0..10.0f64];
    let pt = move || [num(), num()];
    let shape = prop_oneof![
        (num(), num()).prop_map(|(w, h)| ShapeDesc::Box { w, h }),
        prop::collection::vec(pt(), 0..6).prop_map(ShapeDesc::Polygon),
    ];
    let object = ("[a-z0-9\"\\\\é ]{0,6}", any::<i64>(), shape, [num(), num(), num()])
        .prop_map(|(id, category, shape, pose)| ObjectDesc { id, category, shape, pose, height: None });
    // Heights too, absent or any finite number: each round-trips (absent stays absent).
    let object = (object, prop::option::of(num())).prop_map(|(o, height)| ObjectDesc { height, ..o });
    let region = ("\\PC{0,4}", prop::collection::vec(pt(), 0..6), prop::collection::vec(any::<i64>(), 0..4))
        .prop_map(|(id, polygon, capacity)| RegionDesc { id, polygon, capacity });
    (
        any::<i64>(),
        prop::collection::vec(object, 0..5),
        prop::collection::vec(region, 0..4),
        (pt(), pt(), prop::option::of(pt())),
        (num(), num(), prop::option::of(num())),
    )
        .prop_map(
            |(categories, objects, regions, (base, annulus, home), (pusher_width, pusher_thickness, friction))| {
                SceneDesc {
                    categories,
                    objects,
                    regions,
                    base,
                    reach: ReachDesc::Annulus(annulus),
                    home,
                    pusher_width,
                    pusher_thickness,
                    friction,
                }
            },
        )
}

fn bits(d: &SceneDesc) -> String {
    // Debug shows every f64 in shortest round-trip form, so equal text = equal bits
    // (up to the sign of zero, which PartialEq ignores too).
    format!("{d:?}")
}

proptest! {
    #[test]
    fn scene_desc_round_trips(d in desc_strategy()) {
        let text = scene_desc_to_json(&d);
        let back = parse_scene(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(&back, &d);
        prop_assert_eq!(bits(&back), bits(&d));
        prop_assert_eq!(scene_desc_to_json(&back), text);
    }
}

#[test]
fn the_base_scene_round_trips() {
    let d = parse_scene(SCENE).unwrap();
    let text = scene_desc_to_json(&d);
    assert_eq!(parse_scene(&text).unwrap(), d);
    assert!(
        text.contains(r#"{"id": "o0", "category": 0, "shape": {"box": [0.04, 0.07]}, "pose": [0.5, 0.6, 1.457104]}"#),
        "{text}"
    );
    assert!(text.ends_with("}\n"));
}

/// Issue 21: `objects[].height` is read, resolved to its default when absent (0.05 without
/// an arm), written back only when given, and known (no unknown-field warning).
#[test]
fn heights_are_read_defaulted_and_round_trip() {
    let text = with(|v| v["objects"][1]["height"] = json!(0.08));
    let (d, warnings) = parse_scene_with_warnings(&text).unwrap();
    assert!(!format!("{warnings:?}").contains("height"), "{warnings:?}");
    assert_eq!(d.objects.iter().map(|o| o.height).collect::<Vec<_>>(), [None, Some(0.08), None, None]);
    let s = read_scene(&text).unwrap();
    assert_eq!((0..4).map(|i| s.height(i)).collect::<Vec<_>>(), [0.05, 0.08, 0.05, 0.05]);
    let out = scene_desc_to_json(&d);
    assert_eq!(out.matches("\"height\"").count(), 1, "{out}");
    assert!(out.contains(r#""pose": [-0.686392, 0.575641, 1.343412], "height": 0.08}"#), "{out}");
    assert_eq!(parse_scene(&out).unwrap(), d);
}

#[test]
fn bad_heights_name_their_field() {
    let h = |v: Value| with(move |s| s["objects"][2]["height"] = v);
    assert_err(&h(json!(0)), "objects[2].height", "0 must be positive");
    assert_err(&h(json!(-0.01)), "objects[2].height", "must be positive");
    assert_err(&h(json!(1e300)), "objects[2].height", "absurd");
    assert_err(&h(json!("high")), "objects[2].height", "expected a number");
    assert_err(&h(json!([0.05])), "objects[2].height", "expected a number");
}

fn sample_plan(scene: &pushgrasp_core::State, status: Status) -> Plan {
    let state: Vec<Pose> = scene.poses().to_vec();
    Plan {
        initial_cost: 1.5,
        steps: vec![
            Step {
                action: Action::Grasp { object: 2, from: state[2], to: Pose::new(0.6, 1.2, 0.25) },
                cost_after: 1.0,
                predicted_cost: 0.9,
                transit: 1.25,
                planning_seconds: 0.01,
                state: state.clone(),
                out_of_time: false,
                motion: None,
            },
            Step {
                action: Action::Push { start: Point::new(0.2, 0.1), direction: Vector::new(0.0, 1.0), distance: 0.42 },
                cost_after: 0.5,
                predicted_cost: 0.5,
                transit: 0.75,
                planning_seconds: 0.02,
                state,
                out_of_time: true,
                motion: None,
            },
        ],
        status,
        rating: Some(pushgrasp_core::Rating {
            rate_by: pushgrasp_core::RateBy::Time,
            per_misplaced: 0.05,
            refill_runners_up: true,
        }),
    }
}

/// A plan says how its actions were rated, when it knows; readers may ignore the field.
#[test]
fn a_plan_writes_its_rating() {
    let scene = read_scene(SCENE).unwrap();
    let plan = sample_plan(&scene, Status::Solved);
    let v: Value = serde_json::from_str(&plan_to_json(&scene, &plan)).unwrap();
    assert_eq!(v["rating"], serde_json::json!({"rate_by": "time", "per_misplaced": 0.05, "refill_runners_up": true}));
    let unrated = Plan { rating: None, ..plan.clone() };
    let v: Value = serde_json::from_str(&plan_to_json(&scene, &unrated)).unwrap();
    assert!(v.get("rating").is_none(), "{v}");
    // Read back, with it and without it.
    assert_eq!(parse_plan(&scene, &plan_to_json(&scene, &plan)).unwrap().rating, plan.rating);
    assert_eq!(parse_plan(&scene, &plan_to_json(&scene, &unrated)).unwrap().rating, None);
    let text = plan_to_json(&scene, &plan);
    let e = parse_plan(&scene, &text.replace("\"time\"", "\"speed\"")).unwrap_err();
    assert_eq!(e.field(), Some("rating.rate_by"), "{e}");
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v["rating"].as_object_mut().unwrap().remove("refill_runners_up");
    let e = parse_plan(&scene, &v.to_string()).unwrap_err();
    assert_eq!(e.field(), Some("rating.refill_runners_up"), "{e}");
}

#[test]
fn plan_json_has_the_contract_fields() {
    let scene = read_scene(SCENE).unwrap();
    let plan = sample_plan(&scene, Status::Stuck { reason: "every region is \"full\"".into() });
    let text = plan_to_json(&scene, &plan);
    let v: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["format"], "pushgrasp-plan/1");
    assert_eq!(v["solved"], false);
    assert_eq!(v["status"], "stuck");
    assert_eq!(v["reason"], "every region is \"full\"");
    assert_eq!(v["initial_cost"], 1.5);
    assert_eq!(v["final_cost"], 0.5);
    let s0 = &v["steps"][0];
    assert_eq!(
        s0["action"],
        json!({"type": "grasp", "object": "o2", "from": [0.772908, 0.067092, -2.094225], "to": [0.6, 1.2, 0.25]})
    );
    for key in ["cost_after", "predicted_cost", "transit", "planning_seconds"] {
        assert!(s0[key].is_f64(), "{key}");
    }
    assert_eq!(s0["state"].as_array().unwrap().len(), 4);
    assert_eq!(
        v["steps"][1]["action"],
        json!({"type": "push", "start": [0.2, 0.1], "direction": [0.0, 1.0], "distance": 0.42})
    );
    assert_eq!(v["totals"], json!({"actions": 2, "grasps": 1, "pushes": 1, "transit": 2.0, "planning_seconds": 0.03}));
    assert_eq!(text.lines().filter(|l| l.contains("\"action\"")).count(), 2, "one step per line:\n{text}");
    assert_eq!(plan_to_json(&scene, &plan), text, "deterministic");
}

#[test]
fn plans_parse_back() {
    let scene = read_scene(SCENE).unwrap();
    for status in [Status::Solved, Status::OutOfActions { limit: 2 }, Status::Stuck { reason: "why".into() }] {
        let plan = sample_plan(&scene, status.clone());
        let text = plan_to_json(&scene, &plan);
        let back = parse_plan(&scene, &text).unwrap();
        assert_eq!(back.status, status);
        assert_eq!(plan_to_json(&scene, &back), text);
    }
    let plan = sample_plan(&scene, Status::Solved);
    let text = plan_to_json(&scene, &plan);
    let bad = text.replace("\"o2\"", "\"o9\"");
    let e = parse_plan(&scene, &bad).unwrap_err();
    assert_eq!(e.field(), Some("steps[0].action.object"), "{e}");
    let e = parse_plan(&scene, &text.replace("\"push\"", "\"poke\"")).unwrap_err();
    assert_eq!(e.field(), Some("steps[1].action.type"), "{e}");
    let e = parse_plan(&scene, SCENE).unwrap_err();
    assert!(matches!(e, JsonError::Format { .. }), "{e}");
    let other = read_scene(&with(|v| drop(v["objects"].as_array_mut().unwrap().pop()))).unwrap();
    let e = parse_plan(&other, &text.replace("\"o2\"", "\"o1\"")).unwrap_err();
    assert_eq!(e.field(), Some("steps[0].state"), "{e}");
}

#[test]
fn next_json() {
    let scene = read_scene(SCENE).unwrap();
    assert_eq!(next_to_json(&scene, None), "{\"action\": null}\n");
    let a = (Action::Grasp { object: 0, from: scene.pose(0), to: Pose::new(0.6, 1.2, 0.0) }, 0.25);
    let v: Value = serde_json::from_str(&next_to_json(&scene, Some(&a))).unwrap();
    assert_eq!(v["action"]["type"], "grasp");
    assert_eq!(v["action"]["object"], "o0");
    assert_eq!(v["predicted_cost"], 0.25);
}

// ---- stable fuzz: whatever the bytes, read_scene returns (a panic fails the test) ----

const BYTES: &[u8] = b"0123456789-+.eE\"[]{},: NaInfl\\\n\xff";

fn mutate_bytes(text: &str, edits: &[(usize, u8, u8)]) -> Vec<u8> {
    let mut b = text.as_bytes().to_vec();
    for &(pos, op, byte) in edits {
        if b.is_empty() {
            break;
        }
        let pos = pos % b.len();
        let byte = BYTES[byte as usize % BYTES.len()];
        match op % 4 {
            0 => b[pos] = byte,
            1 => b.insert(pos, byte),
            2 => drop(b.remove(pos)),
            _ => b.truncate(pos),
        }
    }
    b
}

/// Every path to a value in the document, as a list of keys and indices.
fn paths(v: &Value, at: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    out.push(at.clone());
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                at.push(json!(k));
                paths(x, at, out);
                at.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                at.push(json!(i));
                paths(x, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

fn get_mut<'a>(v: &'a mut Value, path: &[Value]) -> &'a mut Value {
    path.iter().fold(v, |v, k| match k {
        Value::String(s) => &mut v[s.as_str()],
        _ => &mut v[k.as_u64().unwrap() as usize],
    })
}

/// Replaces or deletes values anywhere in the base scene.
fn mutate_values(edits: &[(usize, u8, f64)]) -> String {
    let mut v = base();
    for &(which, op, x) in edits {
        let mut all = Vec::new();
        paths(&v, &mut Vec::new(), &mut all);
        let path = &all[which % all.len()];
        let Some((last, parent)) = path.split_last() else {
            continue;
        };
        let parent = get_mut(&mut v, parent);
        let replacement = match op % 8 {
            0 => {
                match (parent, last) {
                    (Value::Object(m), Value::String(k)) => drop(m.remove(k)),
                    (Value::Array(a), Value::Number(i)) => drop(a.remove(i.as_u64().unwrap() as usize)),
                    _ => {}
                }
                continue;
            }
            1 => json!(x),
            2 => json!([0.0, 0.0, 0.0, 0.0]),
            3 => json!(x as i64),
            4 => json!("o0"),
            5 => Value::Null,
            6 => json!({"box": [x, x]}),
            _ => json!([[x, 0.0], [0.0, x], [x, x]]),
        };
        *get_mut(parent, std::slice::from_ref(last)) = replacement;
    }
    serde_json::to_string(&v).unwrap()
}

fn interesting_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-0.0),
        Just(-1.0),
        Just(1e300),
        Just(-1e300),
        Just(1e-300),
        Just(5e-324),
        Just(f64::MAX),
        Just(1e4),
        Just(100.0),
        Just(1e6),
        -2.0..2.0f64,
        any::<f64>().prop_filter("finite", |v| v.is_finite()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: ProptestConfig::default().cases.max(512), ..ProptestConfig::default() })]

    /// Random byte edits: never a panic, and an error names its field first, or is one
    /// of the errors about the bytes themselves (empty, not UTF-8, not JSON).
    #[test]
    fn fuzz_bytes(edits in prop::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..8)) {
        let bytes = mutate_bytes(SCENE, &edits);
        if let Err(e) = read_scene_bytes(&bytes) {
            names_its_field(&e).map_err(TestCaseError::fail)?;
        }
    }

    #[test]
    fn fuzz_truncations(cut in 0..SCENE.len()) {
        let r = read_scene_bytes(&SCENE.as_bytes()[..cut]);
        prop_assert!(r.is_err());
    }

    #[test]
    fn fuzz_values(edits in prop::collection::vec((any::<usize>(), any::<u8>(), interesting_f64()), 1..5)) {
        let text = mutate_values(&edits);
        // Still JSON: every error is about a field, which the message names first.
        if let Err(e) = read_scene(&text) {
            prop_assert!(e.field().is_some(), "no field: {e}");
            names_its_field(&e).map_err(TestCaseError::fail)?;
        }
    }
}

/// `e` names its field at the start of its message (the contract's field-path errors), or
/// is about the bytes as a whole (no field, and says so).
fn names_its_field(e: &JsonError) -> Result<(), String> {
    let msg = e.to_string();
    match e.field() {
        Some(field) if !field.is_empty() && msg.starts_with(field) => Ok(()),
        Some(field) => Err(format!("field {field:?} not first in {msg:?}")),
        None if matches!(e, JsonError::Empty | JsonError::NotUtf8 { .. } | JsonError::Syntax { .. }) => Ok(()),
        None => Err(format!("no field: {msg:?}")),
    }
}

#[test]
fn fuzz_every_single_deletion() {
    let mut all = Vec::new();
    paths(&base(), &mut Vec::new(), &mut all);
    let (mut refused, mut required) = (0, BTreeSet::new());
    for (which, path) in all.iter().enumerate() {
        if let Err(e) = read_scene(&mutate_values(&[(which, 0, 0.0)])) {
            refused += 1;
            assert!(e.field().is_some(), "deleting {path:?}: no field in {e}");
            names_its_field(&e).unwrap_or_else(|m| panic!("deleting {path:?}: {m}"));
            if let ([Value::String(key)], JsonError::Missing { field }) = (&path[..], &e) {
                assert_eq!(field, key, "deleting {key:?}");
                required.insert(key.clone());
            }
        }
    }
    // Deleting a required top-level field names that field; most deletions are refused.
    for key in ["format", "categories", "objects", "regions", "robot"] {
        assert!(required.contains(key), "deleting {key:?} not refused as missing: {required:?}");
    }
    assert!(refused * 2 > all.len(), "{refused} of {} deletions refused", all.len());
}

fn warned(text: &str) -> Vec<String> {
    let (_, warnings) = parse_scene_with_warnings(text).unwrap_or_else(|e| panic!("{e}: {text}"));
    warnings.iter().map(|w| w.field().to_string()).collect()
}

/// Issue 14: a typo in an optional field (`robot.hom`) was ignored in silence and changed
/// the plan. Each unknown field is now named by its full path, with a close known spelling.
#[test]
fn unknown_fields_are_named_by_their_path() {
    assert_eq!(warned(SCENE), ["comment"]);
    let text = with(|v| {
        let home = v["robot"].as_object_mut().unwrap().remove("home").unwrap();
        v["robot"]["hom"] = home;
        v["objects"][3]["colour"] = json!("red");
        v["objects"][1]["shape"]["radius"] = json!(0.1);
        v["regions"][1]["capasity"] = json!([1, 2, 3]);
        v["pusher"]["widht"] = json!(0.1);
        v.as_object_mut().unwrap().remove("comment");
    });
    let mut fields = warned(&text);
    fields.sort();
    assert_eq!(
        fields,
        ["objects[1].shape.radius", "objects[3].colour", "pusher.widht", "regions[1].capasity", "robot.hom"]
    );
    let (scene, warnings) = read_scene_with_warnings(&text).unwrap();
    let said: Vec<String> = warnings.iter().map(|w| w.to_string()).collect();
    assert!(said.contains(&"robot.hom: unknown field, ignored (did you mean \"home\"?)".to_string()), "{said:?}");
    assert!(said.contains(&"objects[3].colour: unknown field, ignored".to_string()), "{said:?}");
    assert!(said.contains(&"regions[1].capasity: unknown field, ignored (did you mean \"capacity\"?)".to_string()));
    // The typo is still ignored: home defaults to the base.
    assert_eq!(scene.home(), Point::new(0.0, -0.1));
    // The plain readers are unchanged.
    assert!(read_scene(&text).is_ok());
}

/// The arm extension's fields (FORMATS "Arms") and `friction` are known, however `model`
/// is given; a field the arm does not have is not.
#[test]
fn arm_fields_and_friction_are_known() {
    let arm = json!({"model": "tx90", "mount_z": 0.0, "yaw": 0.0, "tool": 0.15, "grasp_z": 0.05,
                     "push_z": 0.02, "transit_z": 0.12});
    let text = with(|v| {
        v["robot"]["reach"] = json!({"arm": arm.clone()});
        v.as_object_mut().unwrap().remove("comment");
    });
    assert!(warned(&text).is_empty(), "{:?}", warned(&text));
    let text = with(|v| {
        v["robot"]["reach"] = json!({"arm": arm.clone()});
        v["robot"]["reach"]["arm"]["model"] = json!({"urdf": "arm.urdf", "tip": "tool0", "scale": 1});
        v["robot"]["reach"]["arm"]["speed"] = json!(1);
        v.as_object_mut().unwrap().remove("comment");
    });
    assert_eq!(warned(&text), ["robot.reach.arm.model.scale", "robot.reach.arm.speed"]);
}

/// Issue 14: Python's `json.dump` writes `NaN` and `Infinity`; such a scene was refused as
/// "not valid JSON at line 1 column 435" where the user needs `objects[3].pose`. Still
/// refused (it is not JSON), now named by the field, wherever the literal stands.
#[test]
fn non_finite_literals_name_their_field() {
    let cases = [
        ("[0.5, 0.6, 1.457104]", "[0.5, NaN, 1.457104]", "objects[0].pose[1]", "NaN"),
        ("[0.205431, 0.673651, -1.116371]", "[0.205431, 0.673651, -Infinity]", "objects[3].pose[2]", "-Infinity"),
        ("[0.04, 0.07]", "[Infinity, 0.07]", "objects[0].shape.box[0]", "Infinity"),
        ("[-0.9, 1.4]]", "[-0.9, nan]]", "regions[0].polygon[3][1]", "nan"),
        ("\"width\": 0.08", "\"width\": inf", "pusher.width", "inf"),
        ("\"friction\": 0.4", "\"friction\": -inf", "friction", "-inf"),
        ("[10, 0, 3]", "[10, NaN, 3]", "regions[0].capacity[1]", "NaN"),
    ];
    for (from, to, field, literal) in cases {
        assert!(SCENE.contains(from), "{from}");
        let text = SCENE.replacen(from, to, 1);
        let e = err(&text);
        assert_eq!(e.field(), Some(field), "{e}");
        let want = format!("{field}: {literal} is not a number in JSON");
        assert!(e.to_string().starts_with(&want), "{e}");
    }
    // After a string holding brackets and commas, and in a one-line document.
    let text = with(|v| v["objects"][2]["id"] = json!("a, [b]: {c}")).replacen("0.772908", "NaN", 1);
    assert_eq!(err(&text).field(), Some("objects[2].pose[0]"), "{}", err(&text));
    // Not a literal of that kind: still a plain syntax error.
    let text = SCENE.replacen("0.772908", "NaNa", 1);
    assert!(matches!(err(&text), JsonError::Syntax { .. }), "{:?}", err(&text));
}

/// Issue 14: grasp angles came out unwrapped (5.13 rad) and a sorted scene's totals as
/// `-0.0`. A plan's angles are written in (-pi, pi] (the same direction), one already in
/// range bit for bit, and no number is written as `-0.0`.
#[test]
fn plan_angles_are_in_range_and_zeros_unsigned() {
    use std::f64::consts::PI;
    let scene = read_scene(SCENE).unwrap();
    let thetas = [5.13, -4.0, PI, -PI, 3.0 * PI, -7.0 * PI, 1e6, -0.0, 0.25, -PI + 1e-15, 1.457104];
    let mut state = scene.poses().to_vec();
    let mut plan = sample_plan(&scene, Status::Solved);
    let n = state.len();
    for (k, &t) in thetas.iter().enumerate() {
        state[k % n].theta = t;
        plan.steps[0].action = Action::Grasp { object: 0, from: Pose::new(-0.0, 0.5, t), to: Pose::new(0.6, -0.0, t) };
        plan.steps[1].state = state.clone();
        plan.steps[1].transit = -0.0;
        let v: Value = serde_json::from_str(&plan_to_json(&scene, &plan)).unwrap();
        let a = &v["steps"][0]["action"];
        for (written, pose) in [(&a["from"], 0), (&a["to"], 1), (&v["steps"][1]["state"][k % n], 2)] {
            let w = written[2].as_f64().unwrap();
            assert!(w > -PI && w <= PI, "{t} written as {w} ({pose})");
            assert!((w.cos() - t.cos()).abs() < 1e-9 && (w.sin() - t.sin()).abs() < 1e-9, "{t} -> {w}");
            if t > -PI && t <= PI {
                assert_eq!(w.to_bits(), if t == 0.0 { 0.0f64.to_bits() } else { t.to_bits() }, "{t} changed");
            }
        }
    }
    let text = plan_to_json(&scene, &plan);
    assert!(!text.contains("-0.0,") && !text.contains("-0.0]") && !text.contains("-0.0}"), "{text}");
    // An empty plan's sums are -0.0 in Rust.
    let empty = Plan { initial_cost: 0.0, steps: Vec::new(), status: Status::Solved, rating: None };
    let text = plan_to_json(&scene, &empty);
    assert!(!text.contains("-0"), "{text}");
}

//! An in-process checker of arm plans for every rule of FORMATS.md "Arms" that
//! verify_plan.py checks, run on plans of the TX90 and UR5 scenes (`pushgrasp plan`, both
//! with pushes and with grasps alone), and a mutation test: targeted corruptions of a valid
//! plan must each be caught, so the checker can fail.
//!
//! The rules (verify_plan.py's `check_joints` and its reach check of moved objects):
//! 1. every step has `joints`, waypoints of 1 + dof numbers;
//! 2. waypoint times strictly increase;
//! 3. every waypoint is within the joint limits;
//! 4. no joint moves more than 0.1 rad between consecutive waypoints,
//! 5. nor faster than its maximum speed;
//! 6. the first step starts with the tool at `home` at `transit_z` (1 mm), and every other
//!    step where the last one ended;
//! 7. a step's `duration` is its last waypoint's `t`, and `totals.duration` their sum;
//! 8. a push: the tool at `start` and later at `start + distance * direction` (1 mm, at
//!    `push_z`, pointing down within 0.01 rad), and in between within 2 mm of the segment,
//!    at `push_z` (2 mm), pointing down;
//! 9. a grasp: the tool at `from` and later at `to` (1 mm, at the object's height, its
//!    `height` or `grasp_z`, pointing down);
//! 10. no object a step moves ends where no IK solution puts the tool tip at its height.
//!
//! Forward kinematics and the reach check use the core's chain and IK (from spread seeds,
//! not the map); the chain's kinematics are tested by hand elsewhere (arm/chain.rs,
//! crates/pushgrasp-urdf/tests/urdf.rs), and verify_plan.py is the independent check.

use pushgrasp_core::arm::{Arm, Chain, Heights, Target};
use pushgrasp_core::math::{Point, Point3r, Real, Vector};
use pushgrasp_core::{ArmModel, ReachDesc, DEFAULT_TOOL};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

/// What the rules need of an arm scene.
struct ArmScene {
    arm: Arm,
    heights: Heights,
    home: Point,
    seeds: Vec<Vec<Real>>,
    /// The objects' positions in the scene.
    start: Vec<Point>,
    /// The objects' heights (`height`, else `grasp_z`), where the tip grasps them.
    tops: Vec<Real>,
}

fn arm_scene(path: &Path) -> ArmScene {
    let text = std::fs::read_to_string(path).unwrap();
    let mut desc = pushgrasp_json::parse_scene(&text).unwrap();
    let dir = path.parent().unwrap();
    pushgrasp_json::resolve_urdf(&mut desc, |u| std::fs::read_to_string(dir.join(u)).map_err(|e| e.to_string()))
        .unwrap();
    let ReachDesc::Arm(a) = &desc.reach else { panic!("{} is no arm scene", path.display()) };
    let chain = match &a.model {
        ArmModel::Builtin(name) if name == "tx90" => Chain::tx90(),
        ArmModel::Chain { chain, .. } => chain.clone(),
        other => panic!("{other:?}"),
    };
    let d = Heights::default();
    let heights = Heights {
        grasp: a.grasp_z.unwrap_or(d.grasp),
        push: a.push_z.unwrap_or(d.push),
        transit: a.transit_z.unwrap_or(d.transit),
    };
    let arm =
        Arm::new(chain, desc.base, a.mount_z.unwrap_or(0.0), a.yaw.unwrap_or(0.0), a.tool.unwrap_or(DEFAULT_TOOL));
    let home = desc.home.unwrap_or(desc.base);
    let seeds = arm.seeds(32);
    let start = desc.objects.iter().map(|o| Point::new(o.pose[0], o.pose[1])).collect();
    let tops = desc.objects.iter().map(|o| o.height.unwrap_or(heights.grasp)).collect();
    ArmScene { arm, heights, home: Point::new(home[0], home[1]), seeds, start, tops }
}

fn f(v: &Value) -> Real {
    v.as_f64().unwrap_or(Real::NAN)
}

fn xy(v: &Value) -> Point {
    Point::new(f(&v[0]), f(&v[1]))
}

fn dir(v: &Value) -> Vector {
    Vector::new(f(&v[0]), f(&v[1]))
}

/// Every violation of the rules above, in words (empty: the plan passes).
fn check(s: &ArmScene, plan: &Value) -> Vec<String> {
    let mut v = Vec::new();
    let joints = &s.arm.chain.joints;
    let dof = joints.len();
    let down = 0.01;
    let mut prev: Option<Vec<Real>> = None;
    let mut total = 0.0;
    let mut poses: Vec<Point> = s.start.clone();
    let steps = plan["steps"].as_array().cloned().unwrap_or_default();
    for (k, step) in steps.iter().enumerate() {
        let Some(w) = step["joints"].as_array() else {
            v.push(format!("step {k}: rule 1: no joints"));
            return v;
        };
        let w: Vec<Vec<Real>> = w.iter().map(|p| p.as_array().map_or(vec![], |a| a.iter().map(f).collect())).collect();
        if w.is_empty() || w.iter().any(|p| p.len() != dof + 1 || p.iter().any(|x| !x.is_finite())) {
            v.push(format!("step {k}: rule 1: waypoints of {} numbers", dof + 1));
            return v;
        }
        let (t, q): (Vec<Real>, Vec<&[Real]>) = w.iter().map(|p| (p[0], &p[1..])).unzip();
        if t.windows(2).any(|p| p[1] <= p[0]) {
            v.push(format!("step {k}: rule 2: times not strictly increasing"));
        }
        if q.iter().any(|q| !s.arm.chain.within_limits(q, 1e-6)) {
            v.push(format!("step {k}: rule 3: a waypoint outside the joint limits"));
        }
        for (i, p) in q.windows(2).enumerate() {
            let dt = (t[i + 1] - t[i]).max(1e-12);
            for (j, (a, b)) in p[0].iter().zip(p[1]).enumerate() {
                if (b - a).abs() > 0.1 + 1e-9 {
                    v.push(format!("step {k}: rule 4: joint {j} moves {:.3} rad at waypoint {i}", (b - a).abs()));
                }
                if (b - a).abs() > joints[j].max_speed * dt * 1.001 + 1e-9 {
                    v.push(format!("step {k}: rule 5: joint {j} faster than its maximum speed at waypoint {i}"));
                }
            }
        }
        let tips: Vec<_> = q.iter().map(|q| s.arm.tip(q)).collect();
        match &prev {
            None => {
                let p = tips[0].point;
                if (Point::new(p.x, p.y) - s.home).norm() > 1e-3 || (p.z - s.heights.transit).abs() > 1e-3 {
                    v.push(format!("step {k}: rule 6: the arm does not start at home at transit_z"));
                }
            }
            Some(last) => {
                if last.iter().zip(q[0]).any(|(a, b)| (a - b).abs() > 1e-6) {
                    v.push(format!("step {k}: rule 6: the path does not start where the last step ended"));
                }
            }
        }
        prev = Some(q.last().unwrap().to_vec());
        let end = *t.last().unwrap();
        if (f(&step["duration"]) - end).abs() > 1e-9 * end.max(1.0) || step["duration"].is_null() {
            v.push(format!("step {k}: rule 7: duration {} is not the last t {end}", step["duration"]));
        }
        total += end;
        let at = |i: usize, p: &Point, z: Real| {
            let tip = &tips[i];
            (Point::new(tip.point.x, tip.point.y) - p).norm() <= 1e-3
                && (tip.point.z - z).abs() <= 1e-3
                && tip.tilt() <= down
        };
        let a = &step["action"];
        match a["type"].as_str() {
            Some("push") => {
                let (st, d, dist) = (xy(&a["start"]), dir(&a["direction"]), f(&a["distance"]));
                let en = st + d * dist;
                let z = s.heights.push;
                let k1 = (0..q.len()).find(|&i| at(i, &st, z));
                let k2 = (0..q.len()).rev().find(|&i| at(i, &en, z));
                match (k1, k2) {
                    (Some(k1), Some(k2)) if k1 <= k2 => {
                        for (i, tip) in tips.iter().enumerate().take(k2 + 1).skip(k1) {
                            let p = Point::new(tip.point.x, tip.point.y);
                            let u = (p - st).dot(&d).clamp(0.0, dist);
                            if (p - (st + d * u)).norm() > 2e-3 || (tip.point.z - z).abs() > 2e-3 || tip.tilt() > down {
                                v.push(format!("step {k}: rule 8: the tool leaves the push's segment or tilts at {i}"));
                                break;
                            }
                        }
                    }
                    _ => v.push(format!("step {k}: rule 8: the tool is never at the push's start and then its end")),
                }
            }
            Some("grasp") => {
                let object = a["object"].as_str().and_then(|o| o.trim_start_matches('o').parse::<usize>().ok());
                let z = object.and_then(|i| s.tops.get(i)).copied().unwrap_or(Real::NAN);
                let k1 = (0..q.len()).find(|&i| at(i, &xy(&a["from"]), z));
                let k2 = (0..q.len()).rev().find(|&i| at(i, &xy(&a["to"]), z));
                if !matches!((k1, k2), (Some(k1), Some(k2)) if k1 <= k2) {
                    v.push(format!("step {k}: rule 9: the tool never picks at from and then places at to"));
                }
            }
            other => v.push(format!("step {k}: unknown action {other:?}")),
        }
        let now: Vec<Point> = step["state"].as_array().map_or(vec![], |a| a.iter().map(xy).collect());
        for (i, p) in now.iter().enumerate() {
            if poses.get(i).is_none_or(|o| (o - p).norm() > 1e-9) {
                let t = Target { point: Point3r::new(p.x, p.y, s.tops[i]), yaw: None };
                if s.arm.solve_any(&t, &s.seeds).is_none() {
                    v.push(format!("step {k}: rule 10: object {i} left out of reach at ({:.3}, {:.3})", p.x, p.y));
                }
            }
        }
        poses = now;
    }
    let sum = f(&plan["totals"]["duration"]);
    if sum.is_nan() || (sum - total).abs() > 1e-9 * total.max(1.0) {
        v.push(format!("rule 7: totals.duration {sum} is not the sum {total}"));
    }
    v
}

/// `pushgrasp plan SCENE [extra]`: the plan as JSON.
fn plan_of(scene: &Path, extra: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_pushgrasp"))
        .arg("plan")
        .arg(scene)
        .args(["--no-timings", "--quiet"])
        .args(extra)
        .output()
        .expect("run pushgrasp");
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The plans, planned once for all tests.
fn plans() -> &'static Vec<(String, PathBuf, Value)> {
    static PLANS: OnceLock<Vec<(String, PathBuf, Value)>> = OnceLock::new();
    PLANS.get_or_init(|| {
        let mut v = Vec::new();
        for name in ["arm_tx90_n20.json", "arm_ur5_n20.json", "arm_tx90_mixed_heights_n20.json"] {
            // The defaults (on an arm: by time, κ and refill), the paper's rating, grasps alone.
            let paper = ["--rate-by", "transit", "--per-misplaced", "0", "--refill-runners-up=false"];
            for extra in [&[][..], &paper[..], &["--grasp-only"][..]] {
                let p = data(name);
                v.push((format!("{name} {extra:?}"), p.clone(), plan_of(&p, extra)));
            }
        }
        v
    })
}

/// Issue 21: arm_tx90_mixed_heights_n20.json is arm_tx90_n20.json with objects 3, 4, 5 and 8 cm
/// tall (in turn, o0 at 3 cm): its plans pass rule 9 at each object's own top, and the
/// same plans checked as if every object were `grasp_z` tall fail it, so the rule sees
/// the heights (and the plans grasp at them, not at `grasp_z`).
#[test]
fn grasps_are_at_each_objects_own_top() {
    for (what, path, plan) in plans().iter().filter(|p| p.0.contains("mixed_heights")) {
        let s = arm_scene(path);
        let mut heights: Vec<Real> = s.tops.clone();
        heights.sort_by(Real::total_cmp);
        heights.dedup();
        assert_eq!(heights, [0.03, 0.04, 0.05, 0.08], "{what}");
        let v = check(&s, plan);
        assert!(v.is_empty(), "{what}: {v:#?}");
        let grasps = plan["steps"].as_array().unwrap().iter().filter(|s| s["action"]["type"] == "grasp").count();
        let flat = ArmScene { tops: vec![s.heights.grasp; s.tops.len()], ..arm_scene(path) };
        let v = check(&flat, plan);
        let missed = v.iter().filter(|m| m.contains("rule 9")).count();
        assert!(grasps > 0 && missed > 0, "{what}: {grasps} grasps, {missed} missed at grasp_z: {v:?}");
    }
}

#[test]
fn tx90_and_ur5_plans_pass_every_rule() {
    for (what, path, plan) in plans() {
        let s = arm_scene(path);
        let steps = plan["steps"].as_array().unwrap();
        assert!(plan["solved"].as_bool().unwrap(), "{what}");
        assert!(!steps.is_empty());
        let v = check(&s, plan);
        assert!(v.is_empty(), "{what}: {v:#?}");
        if what.contains("grasp-only") {
            assert!(steps.iter().all(|s| s["action"]["type"] == "grasp"), "{what}");
        } else {
            assert!(steps.iter().any(|s| s["action"]["type"] == "push"), "{what}: no push");
        }
    }
}

/// Arm plans are deterministic: the same scene planned twice gives the same bytes.
#[test]
fn arm_plans_are_the_same_bytes_twice() {
    let p = data("arm_ur5_n20.json");
    let run = || {
        Command::new(env!("CARGO_BIN_EXE_pushgrasp"))
            .arg("plan")
            .arg(&p)
            .args(["--no-timings", "--quiet"])
            .output()
            .unwrap()
            .stdout
    };
    let (a, b) = (run(), run());
    assert!(!a.is_empty());
    assert!(a == b, "two plans of one arm scene differ");
    let first = &plans().iter().find(|p| p.0 == "arm_ur5_n20.json []").unwrap().2;
    assert_eq!(&serde_json::from_slice::<Value>(&a).unwrap(), first);
}

/// A corruption of a plan and the rule that must catch it.
type Mutation = (&'static str, &'static str, fn(&mut Value, &ArmScene));

fn first(plan: &Value, kind: &str) -> usize {
    plan["steps"].as_array().unwrap().iter().position(|s| s["action"]["type"] == kind).expect(kind)
}

fn wp(plan: &mut Value, step: usize) -> &mut Vec<Value> {
    plan["steps"][step]["joints"].as_array_mut().unwrap()
}

/// The waypoints of `step` where the tool acts at `z` (tip within 1 mm of that height).
fn acting(plan: &Value, s: &ArmScene, step: usize, z: Real) -> Vec<usize> {
    let w = plan["steps"][step]["joints"].as_array().unwrap();
    (0..w.len())
        .filter(|&i| {
            let q: Vec<Real> = w[i].as_array().unwrap()[1..].iter().map(f).collect();
            (s.arm.tip(&q).point.z - z).abs() < 1e-3
        })
        .collect()
}

fn add(v: &mut Value, x: Real) {
    *v = Value::from(f(v) + x);
}

const MUTATIONS: &[Mutation] = &[
    ("joints missing", "rule 1", |p, _| drop(p["steps"][1].as_object_mut().unwrap().remove("joints"))),
    ("a waypoint one joint short", "rule 1", |p, _| drop(wp(p, 0)[3].as_array_mut().unwrap().pop())),
    ("a NaN joint (as null)", "rule 1", |p, _| wp(p, 0)[2][3] = Value::Null),
    ("two waypoints at one time", "rule 2", |p, _| {
        let t = wp(p, 0)[4][0].clone();
        wp(p, 0)[5][0] = t;
    }),
    ("a joint beyond its limit", "rule 3", |p, s| {
        let w = wp(p, 1);
        let m = w.len() / 2;
        w[m][2] = Value::from(s.arm.chain.joints[1].upper + 0.001);
    }),
    ("a 0.2 rad jump", "rule 4", |p, _| {
        let w = wp(p, 0);
        let m = w.len() / 2;
        add(&mut w[m][1], 0.2);
    }),
    ("half the waypoints of a travel dropped", "rule 4", |p, _| {
        let w = wp(p, 1);
        let keep: Vec<Value> =
            w.iter().enumerate().filter(|(i, _)| i % 3 == 0 || *i + 1 == w.len()).map(|x| x.1.clone()).collect();
        *w = keep;
    }),
    ("a step twenty times as fast", "rule 5", |p, _| {
        for x in wp(p, 0).iter_mut() {
            let t = f(&x[0]);
            x[0] = Value::from(t / 20.0);
        }
        let d = f(&p["steps"][0]["duration"]);
        p["steps"][0]["duration"] = Value::from(d / 20.0);
        add(&mut p["totals"]["duration"], -0.95 * d);
    }),
    // Joint 1 turned by 0.05 rad at the first waypoint: the tool a few cm from home.
    ("not starting at home", "rule 6", |p, _| add(&mut wp(p, 0)[0][1], 0.05)),
    ("a step not starting where the last ended", "rule 6", |p, _| add(&mut wp(p, 2)[0][4], 0.01)),
    ("a step's duration not its last t", "rule 7", |p, _| add(&mut p["steps"][1]["duration"], 0.05)),
    ("totals.duration not the sum", "rule 7", |p, _| add(&mut p["totals"]["duration"], 0.5)),
    ("a push 3 mm longer than its path", "rule 8", |p, _| {
        let k = first(p, "push");
        add(&mut p["steps"][k]["action"]["distance"], 0.003);
    }),
    ("a push starting 3 mm aside", "rule 8", |p, _| {
        let k = first(p, "push");
        add(&mut p["steps"][k]["action"]["start"][1], 0.003);
    }),
    ("the tool tilted while pushing", "rule 8", |p, s| {
        // Wrist joint 5 turned by 0.03 rad at every acting waypoint of the first push:
        // the tool tilts (and its tip moves a few mm).
        let k = first(p, "push");
        for i in acting(p, s, k, s.heights.push) {
            add(&mut wp(p, k)[i][5], 0.03);
        }
    }),
    ("the tip off the segment mid-push", "rule 8", |p, s| {
        let k = first(p, "push");
        let a = acting(p, s, k, s.heights.push);
        let m = a[a.len() / 2];
        add(&mut wp(p, k)[m][1], 0.008);
    }),
    ("a grasp placing 3 mm off", "rule 9", |p, _| {
        let k = first(p, "grasp");
        add(&mut p["steps"][k]["action"]["to"][0], 0.003);
    }),
    ("a grasp picking 3 mm off", "rule 9", |p, _| {
        let k = first(p, "grasp");
        add(&mut p["steps"][k]["action"]["from"][1], -0.003);
    }),
    ("an object moved out of reach", "rule 10", |p, _| {
        let k = first(p, "grasp");
        let o = p["steps"][k]["action"]["object"].as_str().unwrap().trim_start_matches('o').parse::<usize>().unwrap();
        let n = p["steps"].as_array().unwrap().len();
        for step in k..n {
            p["steps"][step]["state"][o] = serde_json::json!([1.5, 1.5, 0.0]);
        }
    }),
];

#[test]
fn every_corruption_is_caught() {
    // The plans with pushes and a grasp (each arm has one: the default's may push alone).
    let kinds =
        |plan: &Value, kind: &str| plan["steps"].as_array().unwrap().iter().any(|s| s["action"]["type"] == kind);
    let mixed: Vec<_> = plans().iter().filter(|(_, _, p)| kinds(p, "grasp") && kinds(p, "push")).collect();
    for name in ["arm_tx90_n20.json", "arm_ur5_n20.json", "arm_tx90_mixed_heights_n20.json"] {
        assert!(mixed.iter().any(|p| p.0.starts_with(name)), "{name}: no plan with both a push and a grasp");
    }
    for (what, path, plan) in mixed {
        let s = arm_scene(path);
        assert!(check(&s, plan).is_empty());
        let steps = plan["steps"].as_array().unwrap();
        assert!(steps.len() >= 3, "{what}");
        for (name, rule, corrupt) in MUTATIONS {
            let mut bad = plan.clone();
            corrupt(&mut bad, &s);
            assert!(bad != *plan, "{what}: {name} changed nothing");
            let v = check(&s, &bad);
            assert!(v.iter().any(|m| m.contains(rule)), "{what}: {name} not caught by {rule}: {v:?}");
        }
    }
}

/// `gen --arm-urdf` lays the experiment out inside the UR5's reach (fitted to its maps):
/// the scene names the URDF relative to itself, reloads, plans, and the plan passes every
/// rule; a URDF that cannot be read or has no such tip is exit 2 naming the flag.
#[test]
fn a_generated_ur5_scene_plans_and_passes_every_rule() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sub").join("ur5_gen.json");
    std::fs::create_dir_all(out.parent().unwrap()).unwrap();
    let urdf = data("ur5.urdf");
    let gen = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_pushgrasp"))
            .args(["gen", "--n", "12", "--regions", "2", "--tip", "tool0", "--arm-urdf"])
            .args(extra)
            .output()
            .unwrap()
    };
    let o = gen(&[urdf.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let scene: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let named = scene["robot"]["reach"]["arm"]["model"]["urdf"].as_str().unwrap();
    assert!(Path::new(named).is_relative(), "{named}");
    assert_eq!(
        std::fs::canonicalize(out.parent().unwrap().join(named)).unwrap(),
        std::fs::canonicalize(&urdf).unwrap()
    );
    let plan = plan_of(&out, &[]);
    assert!(plan["solved"].as_bool().unwrap());
    let v = check(&arm_scene(&out), &plan);
    assert!(v.is_empty(), "{v:#?}");
    // To standard output: the URDF named relative to the working directory.
    let o = gen(&[urdf.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    let s: Value = serde_json::from_slice(&o.stdout).unwrap();
    let named = s["robot"]["reach"]["arm"]["model"]["urdf"].as_str().unwrap();
    assert_eq!(std::fs::canonicalize(named).unwrap(), std::fs::canonicalize(&urdf).unwrap());
    for (bad, word) in [("no_such.urdf", "cannot read"), ("tests/data/invalid/urdf/prismatic.urdf", "prismatic")] {
        let o = gen(&[data("").join("..").join("..").join(bad).to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(o.stdout.is_empty());
        assert!(err.contains("--arm-urdf") && err.contains(word), "{err}");
    }
}

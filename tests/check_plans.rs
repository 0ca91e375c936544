//! The project's own independent checker (crates/pushgrasp-check) on the plans a user
//! meets first: the demo's two and the README quick start's, an arm from a URDF; and the
//! checker itself catches each breach planted in a good plan.

use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn pushgrasp(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_pushgrasp")).args(args).output().expect("run pushgrasp");
    assert!(out.status.code().is_some_and(|c| c <= 1), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

fn read(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn violations(scene: &Value, plan: &Value, urdf: Option<&str>) -> Vec<String> {
    pushgrasp_check::check(scene, plan, urdf).expect("the checker reads both").violations
}

#[test]
fn the_demo_and_quick_start_plans_pass_the_independent_checker() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    pushgrasp(&["demo", "--out", d.to_str().unwrap()]);
    let scene = read(&d.join("scene.json"));
    for plan in ["plan.json", "plan-grasp-only.json"] {
        let plan = read(&d.join(plan));
        assert_eq!(violations(&scene, &plan, None), Vec::<String>::new());
        assert_eq!(plan["solved"], true);
    }
    // The README's quick start.
    let (s, p) = (d.join("scene24.json"), d.join("plan24.json"));
    pushgrasp(&[
        "gen",
        "--arm",
        "tx90",
        "--n",
        "24",
        "--regions",
        "2",
        "--labels",
        "mixed",
        "--seed",
        "1",
        "--out",
        s.to_str().unwrap(),
    ]);
    pushgrasp(&["plan", s.to_str().unwrap(), "--out", p.to_str().unwrap(), "--quiet"]);
    assert_eq!(violations(&read(&s), &read(&p), None), Vec::<String>::new());
}

#[test]
fn a_urdf_arms_plan_passes_the_independent_checker() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("plan.json");
    let s = data.join("arm_ur5_n20.json");
    pushgrasp(&["plan", s.to_str().unwrap(), "--out", p.to_str().unwrap(), "--quiet"]);
    let scene = read(&s);
    let urdf =
        std::fs::read_to_string(data.join(scene["robot"]["reach"]["arm"]["model"]["urdf"].as_str().unwrap())).unwrap();
    assert_eq!(violations(&scene, &read(&p), Some(&urdf)), Vec::<String>::new());
}

/// Each breach planted in a good plan is reported, naming what is wrong.
#[test]
fn the_checker_catches_planted_breaches() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    pushgrasp(&["demo", "--out", d.to_str().unwrap()]);
    let scene = read(&d.join("scene.json"));
    let good = read(&d.join("plan-grasp-only.json"));
    let pushes = read(&d.join("plan.json"));
    type Plant = fn(&mut Value);
    let plants: [(&str, Plant, &str); 10] = [
        (
            "cost",
            |p| p["steps"][3]["cost_after"] = (p["steps"][3]["cost_after"].as_f64().unwrap() + 0.01).into(),
            "cost_after",
        ),
        (
            "transit",
            |p| p["steps"][3]["transit"] = (p["steps"][3]["transit"].as_f64().unwrap() + 0.01).into(),
            "transit",
        ),
        ("solved", |p| p["solved"] = false.into(), "solved"),
        (
            "bystander",
            |p| p["steps"][2]["state"][0][0] = (p["steps"][2]["state"][0][0].as_f64().unwrap() + 0.001).into(),
            "moved",
        ),
        (
            "overlap",
            |p| {
                let last = p["steps"].as_array().unwrap().len() - 1;
                let other = p["steps"][last]["state"][1].clone();
                p["steps"][last]["state"][0] = other;
            },
            "overlap",
        ),
        (
            "out of reach",
            |p| {
                let last = p["steps"].as_array().unwrap().len() - 1;
                p["steps"][last]["state"][0] = serde_json::json!([5.0, 5.0, 0.0]);
            },
            "out of reach",
        ),
        (
            "joint jump",
            |p| p["steps"][3]["joints"][5][2] = (p["steps"][3]["joints"][5][2].as_f64().unwrap() + 0.5).into(),
            "at most 0.1",
        ),
        (
            "not joined",
            |p| {
                for w in p["steps"][4]["joints"].as_array_mut().unwrap() {
                    w[1] = (w[1].as_f64().unwrap() + 0.02).into();
                }
            },
            "where the last step ended",
        ),
        (
            "not home",
            |p| p["steps"][0]["joints"][0][1] = (p["steps"][0]["joints"][0][1].as_f64().unwrap() + 0.05).into(),
            "home",
        ),
        (
            "duration",
            |p| p["totals"]["duration"] = (p["totals"]["duration"].as_f64().unwrap() + 1.0).into(),
            "totals.duration",
        ),
    ];
    for (name, plant, says) in plants {
        let mut p = good.clone();
        plant(&mut p);
        let v = violations(&scene, &p, None);
        assert!(v.iter().any(|m| m.contains(says)), "{name}: {v:?}");
    }
    // A push that leaves its segment, and one whose bar teleports an object.
    let mut p = pushes.clone();
    p["steps"][0]["action"]["start"][0] = (p["steps"][0]["action"]["start"][0].as_f64().unwrap() + 0.01).into();
    let v = violations(&scene, &p, None);
    assert!(v.iter().any(|m| m.contains("push's start")), "{v:?}");
    let mut p = pushes;
    p["steps"][0]["state"][0][0] = (p["steps"][0]["state"][0][0].as_f64().unwrap() + 1.0).into();
    let v = violations(&scene, &p, None);
    assert!(v.iter().any(|m| m.contains("further than the bar")), "{v:?}");
}

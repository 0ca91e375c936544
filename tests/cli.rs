//! The `pushgrasp` command against FORMATS.md "Commands": fields and types of what it
//! writes (not the planner's values), exit codes, standard input, `gen`, determinism.

use serde_json::Value;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pushgrasp"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("run pushgrasp")
}

fn run_with_stdin(args: &[&str], input: &[u8]) -> Output {
    let mut child =
        bin().args(args).stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn");
    child.stdin.take().unwrap().write_all(input).unwrap();
    child.wait_with_output().unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn scenes() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scenes");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    v.sort();
    assert!(v.len() >= 6, "{v:?}");
    v
}

fn scene(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scenes").join(name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn json(bytes: &[u8]) -> Value {
    serde_json::from_slice(bytes).unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(bytes)))
}

fn number(v: &Value, what: &str) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{what} is not a number: {v}"))
}

fn numbers(v: &Value, n: usize, what: &str) {
    let a = v.as_array().unwrap_or_else(|| panic!("{what} is not an array: {v}"));
    assert_eq!(a.len(), n, "{what}: {v}");
    for (k, x) in a.iter().enumerate() {
        number(x, &format!("{what}[{k}]"));
    }
}

/// An action as FORMATS.md spells it; `ids` are the scene's object ids.
fn check_action(a: &Value, ids: &[String], what: &str) {
    match a["type"].as_str() {
        Some("grasp") => {
            let id = a["object"].as_str().unwrap_or_else(|| panic!("{what}.object: {a}"));
            assert!(ids.iter().any(|i| i == id), "{what}: unknown object {id}");
            numbers(&a["from"], 3, &format!("{what}.from"));
            numbers(&a["to"], 3, &format!("{what}.to"));
        }
        Some("push") => {
            numbers(&a["start"], 2, &format!("{what}.start"));
            numbers(&a["direction"], 2, &format!("{what}.direction"));
            number(&a["distance"], &format!("{what}.distance"));
        }
        _ => panic!("{what}: bad type: {a}"),
    }
}

fn object_ids(scene: &Path) -> Vec<String> {
    let v = json(&std::fs::read(scene).unwrap());
    v["objects"].as_array().unwrap().iter().map(|o| o["id"].as_str().unwrap().to_string()).collect()
}

/// A `pushgrasp-plan/1` document with every field of the contract, of the right type.
fn check_plan(plan: &Value, ids: &[String]) {
    assert_eq!(plan["format"], "pushgrasp-plan/1");
    assert!(plan["solved"].is_boolean(), "solved: {}", plan["solved"]);
    number(&plan["initial_cost"], "initial_cost");
    let steps = plan["steps"].as_array().expect("steps");
    for (k, st) in steps.iter().enumerate() {
        let what = format!("steps[{k}]");
        check_action(&st["action"], ids, &format!("{what}.action"));
        for key in ["cost_after", "transit", "planning_seconds"] {
            number(&st[key], &format!("{what}.{key}"));
        }
        let state = st["state"].as_array().unwrap_or_else(|| panic!("{what}.state"));
        assert_eq!(state.len(), ids.len(), "{what}.state");
        for (i, p) in state.iter().enumerate() {
            numbers(p, 3, &format!("{what}.state[{i}]"));
        }
    }
    let t = &plan["totals"];
    assert_eq!(t["actions"].as_u64(), Some(steps.len() as u64), "totals.actions");
    let grasps = t["grasps"].as_u64().expect("totals.grasps");
    let pushes = t["pushes"].as_u64().expect("totals.pushes");
    assert_eq!(grasps + pushes, steps.len() as u64);
    number(&t["transit"], "totals.transit");
    number(&t["planning_seconds"], "totals.planning_seconds");
    // Additions of this project.
    let status = plan["status"].as_str().expect("status");
    assert!(["solved", "out_of_actions", "stuck"].contains(&status), "{status}");
    assert_eq!(status == "solved", plan["solved"] == true);
    number(&plan["final_cost"], "final_cost");
}

/// The plan's exit code agrees with `solved`: 0 solved, 1 not.
fn check_exit(out: &Output, plan: &Value) {
    let expected = if plan["solved"] == true { 0 } else { 1 };
    assert_eq!(out.status.code(), Some(expected), "{}", stderr(out));
}

#[test]
fn next_prints_one_action_object() {
    for file in scenes() {
        let out = run(&["next", s(&file)]);
        assert_eq!(out.status.code(), Some(0), "{}: {}", file.display(), stderr(&out));
        let v = json(&out.stdout);
        let obj = v.as_object().expect("an object");
        assert!(obj.contains_key("action"), "{v}");
        if !v["action"].is_null() {
            check_action(&v["action"], &object_ids(&file), "action");
            number(&v["predicted_cost"], "predicted_cost");
        }
        assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 1, "one line");
    }
}

#[test]
fn plan_writes_the_contract_fields() {
    for file in scenes() {
        let out = run(&["plan", s(&file)]);
        assert!(out.stderr.is_empty() || out.status.code() != Some(2), "{}: {}", file.display(), stderr(&out));
        let plan = json(&out.stdout);
        check_plan(&plan, &object_ids(&file));
        check_exit(&out, &plan);
    }
}

#[test]
fn plan_out_writes_the_file_not_stdout() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plan.json");
    let file = scene("odd_n24.json");
    let out = run(&["plan", s(&file), "--out", s(&path), "--grasp-only", "--horizon", "1", "--seed", "3"]);
    assert!(out.stdout.is_empty());
    let plan = json(&std::fs::read(&path).unwrap());
    check_plan(&plan, &object_ids(&file));
    check_exit(&out, &plan);
    let dash = run(&["plan", s(&file), "--out", "-", "--seed", "3"]);
    check_plan(&json(&dash.stdout), &object_ids(&file));
}

/// `--branching paper`, the paper's own tree, plans and sorts a scene.
#[test]
fn plan_with_the_papers_tree() {
    let file = scene("odd_n24.json");
    let out = run(&["plan", s(&file), "--horizon", "2", "--branching", "paper", "--no-timings"]);
    let plan = json(&out.stdout);
    check_plan(&plan, &object_ids(&file));
    check_exit(&out, &plan);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

/// `pushgrasp fuzz` runs cases, checks them, and says so.
#[test]
fn fuzz_runs_and_checks_cases() {
    let out = run(&["fuzz", "--cases", "20", "--max-objects", "5"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("20 cases") && text.contains("0 failed checks, 0 panics"), "{text}");
}

#[test]
fn plan_stops_at_max_actions() {
    let file = scene("unlabeled_n30.json");
    let out = run(&["plan", s(&file), "--max-actions", "2"]);
    let plan = json(&out.stdout);
    check_plan(&plan, &object_ids(&file));
    assert!(plan["steps"].as_array().unwrap().len() <= 2);
    check_exit(&out, &plan);
}

#[test]
fn standard_input() {
    let file = scene("labeled_n30.json");
    let text = std::fs::read(&file).unwrap();
    let out = run_with_stdin(&["plan", "-", "--no-timings"], &text);
    let plan = json(&out.stdout);
    check_plan(&plan, &object_ids(&file));
    check_exit(&out, &plan);
    let from_file = run(&["plan", s(&file), "--no-timings"]);
    assert_eq!(out.stdout, from_file.stdout, "stdin and file give the same plan");

    let out = run_with_stdin(&["next", "-"], &text);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(json(&out.stdout).get("action").is_some());

    let out = run_with_stdin(&["plan", "-"], b"{\"format\": 3}");
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    assert!(stderr(&out).starts_with("pushgrasp: <stdin>: format: "), "{}", stderr(&out));
}

#[test]
fn plans_without_timings_are_deterministic() {
    for name in ["odd_n24.json", "mixed_n40_t3.json", "small_valid.json"] {
        let file = scene(name);
        let a = run(&["plan", s(&file), "--no-timings"]);
        let b = run(&["plan", s(&file), "--no-timings"]);
        assert_eq!(a.status.code(), b.status.code());
        assert!(!a.stdout.is_empty());
        assert_eq!(a.stdout, b.stdout, "{name}: two runs differ");
        let plan = json(&a.stdout);
        for st in plan["steps"].as_array().unwrap() {
            assert_eq!(st["planning_seconds"], 0.0);
        }
    }
}

const GEN_PARAMS: &[&[&str]] = &[
    &["--n", "10", "--regions", "2", "--labels", "unlabelled", "--shapes", "cubes", "--seed", "1"],
    &["--n", "12", "--regions", "3", "--labels", "labelled", "--shapes", "mixed", "--seed", "2", "--cluster", "0.2"],
    &["--n", "20", "--regions", "4", "--labels", "mixed", "--shapes", "mixed", "--size", "0.04", "--cluster", "0.8"],
    &["--n", "8", "--regions", "1", "--labels", "unlabelled", "--shapes", "cubes", "--cluster", "1"],
];

#[test]
fn gen_scenes_are_accepted_by_plan_and_next() {
    let dir = tempfile::tempdir().unwrap();
    for (k, params) in GEN_PARAMS.iter().enumerate() {
        let mut args = vec!["gen"];
        args.extend_from_slice(params);
        let out = run(&args);
        assert_eq!(out.status.code(), Some(0), "gen {params:?}: {}", stderr(&out));
        let scene = json(&out.stdout);
        assert_eq!(scene["format"], "pushgrasp-scene/1");
        let path = dir.path().join(format!("gen{k}.json"));
        std::fs::write(&path, &out.stdout).unwrap();

        let again = run(&args);
        assert_eq!(again.stdout, out.stdout, "gen {params:?} is not deterministic");

        let plan = run(&["plan", s(&path), "--max-actions", "5"]);
        assert_ne!(plan.status.code(), Some(2), "plan of gen {params:?}: {}", stderr(&plan));
        check_plan(&json(&plan.stdout), &object_ids(&path));
        let next = run(&["next", s(&path)]);
        assert_eq!(next.status.code(), Some(0), "next of gen {params:?}: {}", stderr(&next));
    }
}

#[test]
fn gen_out_writes_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.json");
    let out = run(&["gen", "--n", "6", "--out", s(&path)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
    assert_eq!(json(&std::fs::read(&path).unwrap())["objects"].as_array().unwrap().len(), 6);
}

#[test]
fn gen_rejects_bad_parameters() {
    for args in [
        &["gen", "--size", "nan"][..],
        &["gen", "--cluster", "inf"],
        &["gen", "--regions", "0"],
        &["gen", "--regions", "9"],
        &["gen", "--labels", "sorted"],
        &["gen", "--n", "-3"],
    ] {
        let out = run(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(out.stdout.is_empty(), "{args:?}");
        assert!(!stderr(&out).is_empty() && !stderr(&out).contains("panicked"), "{args:?}: {}", stderr(&out));
    }
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        &["plan"][..],
        &["plan", "x.json", "--horizon", "0"],
        &["plan", "x.json", "--max-actions", "-1"],
        &["next"],
        &["frobnicate"],
        &[],
        &["render", "x.json", "--out", "a.svg", "--steps", "dir"],
    ] {
        let out = run(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn help_describes_the_planning_modes() {
    let out = run(&["plan", "--help"]);
    assert_eq!(out.status.code(), Some(0));
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(help.contains("pushes are played in"), "{help}");
    assert!(help.contains("--grasp-only"), "{help}");
    assert!(help.contains("--push-search"), "{help}");
}

#[test]
fn unreadable_files_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no-such-scene.json");
    for args in [&["plan", s(&missing)][..], &["next", s(&missing)], &["plan", s(dir.path())]] {
        let out = run(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty());
        assert!(stderr(&out).starts_with(&format!("pushgrasp: {}: cannot read: ", args[1])), "{}", stderr(&out));
    }
    let bad_out = dir.path().join("no-such-dir").join("plan.json");
    let out = run(&["plan", s(&scene("small_valid.json")), "--out", s(&bad_out)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).starts_with(&format!("pushgrasp: {}: cannot write: ", bad_out.display())), "{}", stderr(&out));
}

#[test]
fn render_rejects_other_extensions() {
    let out = run(&["render", s(&scene("small_valid.json")), "--out", "picture.txt"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).starts_with("pushgrasp: picture.txt: --out must end in .svg or .png"), "{}", stderr(&out));
}

#[test]
fn render_reads_a_plan_back() {
    let dir = tempfile::tempdir().unwrap();
    let file = scene("odd_n24.json");
    let plan = dir.path().join("plan.json");
    run(&["plan", s(&file), "--out", s(&plan), "--max-actions", "3"]);
    let svg = dir.path().join("plan.svg");
    let steps = dir.path().join("steps");
    let out = run(&["render", s(&file), "--plan", s(&plan), "--out", s(&svg), "--steps", s(&steps)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(std::fs::metadata(&svg).unwrap().len() > 0);
    assert!(std::fs::read_dir(&steps).unwrap().count() >= 1);

    // A plan for another scene is rejected and named.
    let other = scene("small_valid.json");
    let out = run(&["render", s(&other), "--plan", s(&plan), "--out", s(&svg)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).starts_with(&format!("pushgrasp: {}: steps[0]", plan.display())), "{}", stderr(&out));
}

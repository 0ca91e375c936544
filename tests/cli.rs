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
    assert!(["solved", "out_of_actions", "stuck", "interrupted"].contains(&status), "{status}");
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

/// A plan says how it rated its actions: on an arm (C < N) with pushes by time, with κ and
/// refill; grasps alone and an annulus scene by transit; the low level alone has no rating.
#[test]
fn plans_say_how_they_were_rated() {
    let arm = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/arm_tx90_n20.json");
    let annulus = &scenes()[0];
    let rating = |file: &Path, extra: &[&str]| {
        let mut args = vec!["plan", s(file), "--max-actions", "1", "--no-timings"];
        args.extend(extra);
        json(&run(&args).stdout)["rating"].clone()
    };
    let arms = serde_json::json!({"rate_by": "time", "per_misplaced": 0.05, "refill_runners_up": true});
    let paper = serde_json::json!({"rate_by": "transit", "per_misplaced": 0.0, "refill_runners_up": false});
    assert_eq!(rating(&arm, &[]), arms);
    assert_eq!(rating(&arm, &["--grasp-only"]), paper);
    assert_eq!(rating(annulus, &[]), paper);
    assert_eq!(
        rating(&arm, &["--rate-by", "transit"]),
        serde_json::json!({"rate_by": "transit", "per_misplaced": 0.05, "refill_runners_up": true})
    );
    assert_eq!(rating(annulus, &["--low-level-only"]), Value::Null);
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

/// Issue 21: `--height` goes into every object, and an arm's heights follow it.
#[test]
fn gen_height_is_written() {
    let out = run(&["gen", "--n", "4", "--size", "0.03", "--height", "0.07"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let scene = json(&out.stdout);
    assert!(scene["objects"].as_array().unwrap().iter().all(|o| o["height"] == 0.07 && o["shape"]["box"][0] == 0.03));
    let out = run(&["gen", "--arm", "tx90", "--n", "4", "--size", "0.025"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let scene = json(&out.stdout);
    assert!(scene["objects"].as_array().unwrap().iter().all(|o| o["height"] == 0.025));
    let arm = &scene["robot"]["reach"]["arm"];
    assert_eq!((arm["grasp_z"].as_f64(), arm["push_z"].as_f64()), (Some(0.025), Some(0.0125)));
    let out = run(&["gen", "--arm", "tx90", "--n", "4", "--height", "0.13"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("--height: 0.13 m tall objects must be below the arm's transit_z"),
        "{}",
        stderr(&out)
    );
}

/// `--arm-regions side-by-side` moves an arm's regions next to each other (the arm and its
/// home as before); without an arm it is an error naming the flag.
#[test]
fn gen_arm_regions_place_the_regions() {
    let base = ["gen", "--arm", "tx90", "--n", "20", "--size", "0.03", "--labels", "labelled", "--seed", "2"];
    let spread = json(&run(&base).stdout);
    let mut args = base.to_vec();
    args.extend(["--arm-regions", "spread"]);
    assert_eq!(json(&run(&args).stdout), spread, "spread is the default");
    args.pop();
    args.push("side-by-side");
    let out = run(&args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let side = json(&out.stdout);
    // The regions' middles: far apart across the base spread, near each other side by side.
    let apart = |scene: &serde_json::Value| {
        let mid = |r: &serde_json::Value| {
            let v = r["polygon"].as_array().unwrap();
            let sum = v.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0].as_f64().unwrap(), a[1] + p[1].as_f64().unwrap()]);
            [sum[0] / v.len() as f64, sum[1] / v.len() as f64]
        };
        let (a, b) = (mid(&scene["regions"][0]), mid(&scene["regions"][1]));
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
    };
    assert!(apart(&side) < 0.8 * apart(&spread), "side by side {} against spread {}", apart(&side), apart(&spread));
    assert_eq!(side["robot"], spread["robot"]);
    let out = run(&["gen", "--n", "6", "--arm-regions", "side-by-side"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--arm-regions"), "{}", stderr(&out));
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
        &["gen", "--height", "0"],
        &["gen", "--height", "nan"],
        &["gen", "--arm", "tx90", "--n", "4", "--height", "0.12"],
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

/// Issue 14: `plan --out` said nothing at all; now one summary line on stderr (stdout stays
/// empty), and nothing with `--quiet`.
#[test]
fn plan_says_a_summary_on_stderr_unless_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let out_file = dir.path().join("plan.json");
    let out = run(&["plan", s(&scene("small_valid.json")), "--out", s(&out_file), "--no-timings"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
    let said = stderr(&out);
    let plan = json(&std::fs::read(&out_file).unwrap());
    let t = &plan["totals"];
    let words = format!("{} actions ({} grasps, {} pushes)", t["actions"], t["grasps"], t["pushes"]);
    assert!(said.contains(&words) && said.contains(", solved, planning "), "{said}\n{words}");
    assert!(said.contains(&format!("J {:.3} -> 0.000", number(&plan["initial_cost"], "initial_cost"))), "{said}");
    assert_eq!(said.lines().count(), 1, "{said}");

    let quiet = run(&["plan", s(&scene("small_valid.json")), "--out", s(&out_file), "--quiet"]);
    assert_eq!(quiet.status.code(), Some(0));
    assert!(quiet.stderr.is_empty(), "{}", stderr(&quiet));
    // The summary goes to stderr, so the plan on stdout is still the plan alone.
    let piped = run(&["plan", s(&scene("small_valid.json")), "--no-timings"]);
    assert_eq!(json(&piped.stdout), plan);
}

/// Issue 14: an unwritable `--out` was found only after planning; now before (exit 2, no
/// summary, nothing on stdout). A directory is not writable as a file either.
#[test]
fn plan_refuses_an_unwritable_out_before_planning() {
    let dir = tempfile::tempdir().unwrap();
    let missing_dir = dir.path().join("no-such-dir").join("plan.json");
    for bad in [&missing_dir, &dir.path().to_path_buf()] {
        let out = run(&["plan", s(&scene("small_valid.json")), "--out", s(bad)]);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        assert!(out.stdout.is_empty());
        let said = stderr(&out);
        assert!(said.starts_with(&format!("pushgrasp: {}: cannot write: ", bad.display())), "{said}");
        assert!(!said.contains("actions"), "{said}");
    }
}

/// Issue 14: Ctrl-C lost the work; now the plan stops after the step under way and the
/// partial plan is written with status `interrupted` (exit 1). The `--out` file exists
/// before planning starts (it is opened up front), which is when the signal is sent.
#[cfg(unix)]
#[test]
fn ctrl_c_writes_the_partial_plan() {
    let dir = tempfile::tempdir().unwrap();
    let out_file = dir.path().join("plan.json");
    let child = bin()
        .args(["plan", s(&scene("dense_unlabeled_n60.json")), "--out", s(&out_file), "--serial"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    while !out_file.exists() {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let kill = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
    assert!(stderr(&out).contains("NOT solved (interrupted)"), "{}", stderr(&out));
    let plan = json(&std::fs::read(&out_file).unwrap());
    check_plan(&plan, &object_ids(&scene("dense_unlabeled_n60.json")));
    assert_eq!(plan["status"], "interrupted");
    assert_eq!(plan["solved"], false);
    let steps = plan["steps"].as_array().unwrap().len();
    assert!(steps < 19, "the whole plan (19 steps) ran: {steps}");
    assert_eq!(plan["reason"], format!("interrupted after {steps} action{}", if steps == 1 { "" } else { "s" }));
}

/// Issue 14: `--time-budget=-1` (and NaN) silently meant "no budget". Every numeric option
/// of `plan`, `next` and `gen` now refuses negative, NaN and infinite values: exit 2,
/// nothing on stdout, stderr naming the flag.
#[test]
fn numeric_options_refuse_negative_nan_and_infinite_values() {
    let small = scene("small_valid.json");
    let bad = [
        ("--time-budget", &["-1", "NaN", "nan", "inf", "-inf", "1e999", "x"][..]),
        ("--reach-margin", &["-0.1", "NaN", "Infinity"]),
        ("--horizon", &["0", "-1", "1.5", "NaN"]),
        ("--max-actions", &["-1", "2.5", "inf"]),
        ("--directions", &["0", "-2"]),
        ("--runners-up", &["-1", "1.5"]),
        ("--seed", &["-1", "NaN"]),
    ];
    for (flag, values) in bad {
        for v in values {
            for cmd in ["plan", "next"] {
                if cmd == "next" && flag == "--max-actions" {
                    continue;
                }
                let arg = format!("{flag}={v}");
                let out = run(&[cmd, s(&small), &arg]);
                assert_eq!(out.status.code(), Some(2), "{cmd} {arg}: {}", stderr(&out));
                assert!(out.stdout.is_empty(), "{cmd} {arg}");
                assert!(stderr(&out).contains(flag), "{cmd} {arg}: {}", stderr(&out));
            }
        }
    }
    for (flag, v) in [("--size", "NaN"), ("--size", "-0.05"), ("--cluster", "inf"), ("--cluster", "-1"), ("--n", "-3")]
    {
        let arg = format!("{flag}={v}");
        let out = run(&["gen", &arg]);
        assert_eq!(out.status.code(), Some(2), "gen {arg}: {}", stderr(&out));
        assert!(out.stdout.is_empty(), "gen {arg}");
        assert!(stderr(&out).contains(flag), "gen {arg}: {}", stderr(&out));
    }
    // Zero is a value, not an error.
    let out = run(&["plan", s(&small), "--time-budget=0", "--reach-margin=0", "--max-actions=0", "--quiet"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
}

/// Issue 14: `--seed` changed nothing and said nothing. It is in the contract, so it stays:
/// it seeds nothing (the planner makes no random choice), every seed gives the same plan,
/// and giving one says so on stderr.
#[test]
fn seed_is_accepted_changes_nothing_and_says_so() {
    let small = scene("small_valid.json");
    let plain = run(&["plan", s(&small), "--no-timings", "--quiet"]);
    for seed in ["0", "1", "12345"] {
        let seeded = run(&["plan", s(&small), "--no-timings", "--seed", seed]);
        assert_eq!(seeded.status.code(), plain.status.code());
        assert_eq!(seeded.stdout, plain.stdout, "--seed {seed}");
        let said = stderr(&seeded);
        assert!(said.contains(&format!("--seed {seed} changes nothing")), "{said}");
    }
    let next = run(&["next", s(&small), "--seed", "7"]);
    assert_eq!(next.stdout, run(&["next", s(&small)]).stdout);
    assert!(stderr(&next).contains("--seed 7 changes nothing"), "{}", stderr(&next));
}

/// Issue 14: a typo in an optional field (`robot.hom`) was ignored in silence. Now each
/// unknown field is a warning naming its full path; under `--strict` it is an error (exit 2,
/// nothing on stdout). The scene's own fields and the arm's raise none.
#[test]
fn unknown_scene_fields_warn_or_fail_under_strict() {
    let dir = tempfile::tempdir().unwrap();
    let mut v = json(&std::fs::read(scene("small_valid.json")).unwrap());
    let home = v["robot"].as_object_mut().unwrap().remove("home").unwrap_or(serde_json::json!([0.0, 0.5]));
    v["robot"]["hom"] = home;
    v["objects"][3]["colour"] = serde_json::json!("red");
    let typo = dir.path().join("typo.json");
    std::fs::write(&typo, serde_json::to_string(&v).unwrap()).unwrap();

    for cmd in ["plan", "next"] {
        let out = run(&[cmd, s(&typo)]);
        assert_ne!(out.status.code(), Some(2), "{cmd}: {}", stderr(&out));
        json(&out.stdout);
        let said = stderr(&out);
        let prefix = format!("pushgrasp: {}: warning: ", typo.display());
        assert!(said.contains(&format!("{prefix}robot.hom: unknown field")), "{cmd}: {said}");
        assert!(said.contains("did you mean \"home\"?"), "{cmd}: {said}");
        assert!(said.contains(&format!("{prefix}objects[3].colour: unknown field")), "{cmd}: {said}");

        let strict = run(&[cmd, s(&typo), "--strict"]);
        assert_eq!(strict.status.code(), Some(2), "{cmd} --strict");
        assert!(strict.stdout.is_empty());
        let said = stderr(&strict);
        assert!(said.starts_with(&format!("pushgrasp: {}: ", typo.display())), "{said}");
        assert!(said.contains("objects[3].colour") && said.contains("robot.hom"), "{said}");
        assert!(!said.contains("panicked"));
    }
    for file in scenes() {
        let out = run(&["next", s(&file), "--strict"]);
        assert_eq!(out.status.code(), Some(0), "{}: {}", file.display(), stderr(&out));
        assert!(out.stderr.is_empty(), "{}: {}", file.display(), stderr(&out));
    }
    // Issue 23: the warning comes first even when the scene is also invalid (the typo is
    // likely why): here an object is moved onto another.
    v["objects"][1]["pose"] = v["objects"][0]["pose"].clone();
    std::fs::write(&typo, serde_json::to_string(&v).unwrap()).unwrap();
    let out = run(&["next", s(&typo)]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let said = stderr(&out);
    let (warning, error) = (said.find("robot.hom: unknown field"), said.find("overlap"));
    assert!(warning.is_some() && error.is_some() && warning < error, "{said}");
}

/// Issue 14: the plan's angles came out unwrapped (5.13 rad) and an already sorted scene
/// reported `-0.0`. Every angle of a plan is in (-pi, pi], and no number is `-0.0`.
#[test]
fn plan_angles_are_in_range_and_no_zero_is_negative() {
    use std::f64::consts::PI;
    let dir = tempfile::tempdir().unwrap();
    let mut sorted = json(&std::fs::read(scene("small_valid.json")).unwrap());
    for (k, o) in sorted["objects"].as_array_mut().unwrap().iter_mut().enumerate() {
        let x = if o["category"] == 0 { -0.8 } else { 0.2 } + 0.15 * k as f64;
        o["pose"] = serde_json::json!([x, 1.0, -0.0]);
    }
    let sorted_file = dir.path().join("sorted.json");
    std::fs::write(&sorted_file, serde_json::to_string(&sorted).unwrap()).unwrap();
    let mut files = scenes();
    files.push(sorted_file.clone());
    let mut checked = 0;
    for file in &files {
        let out = run(&["plan", s(file), "--quiet"]);
        let text = String::from_utf8(out.stdout).unwrap();
        for bad in ["-0.0,", "-0.0]", "-0.0}", "-0.0\n"] {
            assert!(!text.contains(bad), "{}: {bad:?} in the plan", file.display());
        }
        let plan = json(text.as_bytes());
        for (k, st) in plan["steps"].as_array().unwrap().iter().enumerate() {
            let mut poses: Vec<&Value> = st["state"].as_array().unwrap().iter().collect();
            if st["action"]["type"] == "grasp" {
                poses.extend([&st["action"]["from"], &st["action"]["to"]]);
            }
            for p in poses {
                let t = number(&p[2], "theta");
                assert!(t > -PI && t <= PI, "{}: steps[{k}]: angle {t}", file.display());
                checked += 1;
            }
        }
    }
    assert!(checked > 0);
    let out = run(&["plan", s(&sorted_file), "--quiet"]);
    let plan = json(&out.stdout);
    assert_eq!(plan["status"], "solved");
    assert_eq!(plan["totals"]["transit"].to_string(), "0.0");
}

#[test]
fn render_writes_an_animated_gif_with_a_frame_per_step() {
    let dir = tempfile::tempdir().unwrap();
    let file = scene("odd_n24.json");
    let plan = dir.path().join("plan.json");
    run(&["plan", s(&file), "--out", s(&plan), "--max-actions", "3", "--no-timings"]);
    let steps = json(&std::fs::read(&plan).unwrap())["steps"].as_array().unwrap().len();
    let gif = dir.path().join("plan.gif");
    let out = run(&["render", s(&file), "--plan", s(&plan), "--gif", s(&gif)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let mut decoder = gif::DecodeOptions::new().read_info(std::fs::File::open(&gif).unwrap()).unwrap();
    let (w, h) = (decoder.width(), decoder.height());
    assert!(w >= 600 && h >= 300, "{w} x {h}");
    let mut frames = 0;
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert!(frame.delay > 0);
        frames += 1;
    }
    // Every step's frame differs from the one before (its title does at least).
    assert_eq!(frames, steps + 1);

    let out = run(&["render", s(&file), "--plan", s(&plan), "--gif", s(&dir.path().join("plan.png"))]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--gif must end in .gif"), "{}", stderr(&out));
    let out = run(&["render", s(&file), "--gif", s(&gif)]);
    assert_eq!(out.status.code(), Some(2), "--gif needs --plan");
    let out = run(&["render", s(&file)]);
    assert_eq!(out.status.code(), Some(2), "--out or --gif is needed");
}

#[test]
fn replay_writes_one_page_and_names_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let file = scene("odd_n24.json");
    let plan = dir.path().join("plan.json");
    run(&["plan", s(&file), "--out", s(&plan), "--max-actions", "2", "--no-timings"]);
    let page = dir.path().join("replay.html");
    let out = run(&["replay", s(&file), s(&plan), "--out", s(&page)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
    let text = std::fs::read_to_string(&page).unwrap();
    assert!(text.starts_with("<!doctype html>") && text.contains("\"format\":\"pushgrasp-replay/1\""));

    let out = run(&["replay", s(&scene("small_valid.json")), s(&plan), "--out", s(&page)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).starts_with(&format!("pushgrasp: {}: steps[0]", plan.display())), "{}", stderr(&out));
    let nowhere = dir.path().join("no/such/dir/replay.html");
    let out = run(&["replay", s(&file), s(&plan), "--out", s(&nowhere)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).starts_with(&format!("pushgrasp: {}: cannot write", nowhere.display())), "{}", stderr(&out));
}

/// The README's first command: the demo plans the embedded TX90 scene both ways, says so,
/// and writes every file it names, the plans with joint paths.
#[test]
fn demo_plans_for_the_tx90_and_writes_what_it_names() {
    let dir = tempfile::tempdir().unwrap();
    let out = run(&["demo", "--out", s(dir.path())]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("pushgrasp demo: 30 objects, 2 categories, 2 regions, a Staubli TX90 arm"), "{text}");
    for planner in ["grasps and pushes", "grasps only"] {
        let line = text.lines().find(|l| l.trim_start().starts_with(planner)).unwrap_or_else(|| panic!("{text}"));
        assert!(line.contains(", solved,") && line.contains("arm motion"), "{line}");
    }
    let files = [
        "scene.json",
        "plan.json",
        "plan-grasp-only.json",
        "initial.png",
        "plan.png",
        "plan.svg",
        "plan-grasp-only.png",
        "replay.html",
    ];
    for f in files {
        assert!(text.contains(f), "{f} not named in {text}");
        assert!(std::fs::metadata(dir.path().join(f)).unwrap().len() > 0, "{f} is empty");
    }
    let ids = object_ids(&dir.path().join("scene.json"));
    for p in ["plan.json", "plan-grasp-only.json"] {
        let plan = json(&std::fs::read(dir.path().join(p)).unwrap());
        check_plan(&plan, &ids);
        let steps = plan["steps"].as_array().unwrap();
        assert!(
            steps.iter().all(|s| s["joints"].as_array().is_some_and(|j| !j.is_empty())),
            "{p}: a step without joints"
        );
    }
}

/// A TX90 arm scene (`gen --arm tx90`) in `dir`, as written and with its arm given instead
/// as `tests/data/tx90.urdf` copied to `dir/arms/` (the built-in chain written as a URDF).
fn tx90_scene_and_urdf_twin(dir: &Path, n: &str) -> (PathBuf, PathBuf) {
    let out = run(&["gen", "--arm", "tx90", "--n", n, "--regions", "2", "--seed", "3"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let builtin = dir.join("builtin.json");
    std::fs::write(&builtin, &out.stdout).unwrap();
    std::fs::create_dir_all(dir.join("arms")).unwrap();
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tx90.urdf");
    std::fs::copy(urdf, dir.join("arms/tx90.urdf")).unwrap();
    let mut v = json(&out.stdout);
    v["robot"]["reach"]["arm"]["model"] = serde_json::json!({"urdf": "arms/tx90.urdf", "tip": "flange"});
    let twin = dir.join("urdf.json");
    std::fs::write(&twin, v.to_string()).unwrap();
    (builtin, twin)
}

/// A URDF is read relative to the scene file, and a URDF of the built-in chain plans
/// exactly as the built-in does (joint paths included), from another working directory.
#[test]
fn a_urdf_of_the_tx90_plans_exactly_as_the_built_in() {
    let dir = tempfile::tempdir().unwrap();
    let (builtin, twin) = tx90_scene_and_urdf_twin(dir.path(), "10");
    let plan = |scene: &Path| {
        let out = bin().args(["plan", s(scene), "--no-timings", "--quiet"]).current_dir("/").output().unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
        out.stdout
    };
    let (a, b) = (plan(&builtin), plan(&twin));
    assert!(json(&a)["steps"][0]["joints"].as_array().is_some_and(|j| !j.is_empty()));
    assert!(a == b, "the URDF twin's plan differs from the built-in's");
}

/// Issue 23: the README's snippets all run. Every `pushgrasp ...` line of its shell blocks
/// (the Quick start's, in order, in one directory; `cargo ...` lines are the build and the
/// test suite itself, not run here) exits 0 with the binary under test; its Python block is
/// run by the Python suite (crates/pushgrasp-py/tests), its Rust block as a doctest.
#[test]
fn the_readmes_shell_snippets_run() {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut ran = 0;
    for block in readme.split("```sh\n").skip(1) {
        let block = block.split("```").next().unwrap();
        for line in block.lines().map(|l| l.split(" #").next().unwrap().trim()) {
            let Some(args) = line.strip_prefix("pushgrasp ") else { continue };
            let args: Vec<&str> = args.split_whitespace().collect();
            let out = bin().args(&args).current_dir(dir.path()).output().unwrap();
            assert_eq!(out.status.code(), Some(0), "{line}: {}", stderr(&out));
            ran += 1;
        }
    }
    assert!(ran >= 5, "the Quick start's commands ran: {ran}");
}

/// `pushgrasp bench` is a thin entry to the `pushgrasp-bench` binary beside it: without
/// one it fails (exit 2) saying how to build it; with one it passes every argument on and
/// exits with its code. A copy of the binary in an empty folder, then beside a stand-in
/// script, so that neither depends on what else the build left in target/.
#[cfg(unix)]
#[test]
fn bench_runs_the_bench_binary_beside_it() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let exe = dir.path().join("pushgrasp");
    std::fs::copy(env!("CARGO_BIN_EXE_pushgrasp"), &exe).unwrap();
    // A file just written may be held open by a process another test thread forks at that
    // moment (until it execs): "text file busy", here or in pushgrasp's own run, retried.
    let output = |args: &[&str]| loop {
        match Command::new(&exe).args(args).output() {
            Err(e) if e.raw_os_error() == Some(26) => {}
            Ok(o) if stderr(&o).contains("Text file busy") => {}
            r => break r.unwrap(),
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    let out = output(&["bench", "core", "--quick"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
    let e = stderr(&out);
    assert!(e.starts_with("pushgrasp: bench: ") && e.contains("cargo build --release -p pushgrasp-bench"), "{e}");
    // The stand-in prints its arguments and exits 3: both must come through unchanged.
    let stand_in = dir.path().join("pushgrasp-bench");
    std::fs::write(&stand_in, "#!/bin/sh\nprintf '[%s]' \"$@\"\nexit 3\n").unwrap();
    std::fs::set_permissions(&stand_in, std::fs::Permissions::from_mode(0o755)).unwrap();
    let out = output(&["bench", "all", "--quick", "--out", "x y", "--help"]);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    assert_eq!(String::from_utf8_lossy(&out.stdout), "[all][--quick][--out][x y][--help]");
}

/// An arm scene whose `transit_z` is too low for its objects to be carried over each other
/// is planned, with a warning naming the field; `gen`'s own scenes give none.
#[test]
fn a_low_transit_for_tall_objects_is_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let out = run(&["gen", "--arm", "tx90", "--n", "6", "--height", "0.08", "--seed", "3"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let mut scene = json(&out.stdout);
    let written = dir.path().join("gen.json");
    std::fs::write(&written, serde_json::to_string(&scene).unwrap()).unwrap();
    let quiet = run(&["next", s(&written)]);
    assert_eq!(quiet.status.code(), Some(0), "{}", stderr(&quiet));
    assert!(!stderr(&quiet).contains("warning"), "{}", stderr(&quiet));
    scene["robot"]["reach"]["arm"].as_object_mut().unwrap().remove("transit_z");
    let low = dir.path().join("low.json");
    std::fs::write(&low, serde_json::to_string(&scene).unwrap()).unwrap();
    let out = run(&["next", s(&low)]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let e = stderr(&out);
    assert!(e.contains("warning: robot.reach.arm.transit_z: 0.12 m is under 0.171 m"), "{e}");
}

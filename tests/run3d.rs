//! `pushgrasp run --world 3d` (FORMATS.md "Commands"; docs/FORMATS.md "run"): the summary
//! line, the LOG byte for byte twice, open loop of a plan, and plans that do not belong to
//! the scene (exit 2 naming the field, nothing written).

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pushgrasp")).args(args).output().expect("run pushgrasp")
}

fn gen(dir: &Path, name: &str, args: &[&str]) -> String {
    let path = dir.join(name).display().to_string();
    let mut a = vec!["gen", "--out", &path];
    a.extend_from_slice(args);
    let out = run(&a);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    path
}

/// The one summary line, with exactly FORMATS.md's fields.
fn summary(out: &Output) -> Value {
    let text = String::from_utf8(out.stdout.clone()).expect("utf-8");
    assert_eq!(text.lines().count(), 1, "one line: {text}");
    let v: Value = serde_json::from_str(&text).expect("JSON");
    let mut keys: Vec<&str> = v.as_object().expect("object").keys().map(String::as_str).collect();
    keys.sort();
    assert_eq!(keys, ["actions", "duration", "final_cost", "grasps", "knocked", "lost", "pushes", "solved", "transit"]);
    v
}

#[test]
fn closed_loop_writes_the_same_log_twice() {
    let dir = tempfile::tempdir().unwrap();
    let scene = gen(dir.path(), "s.json", &["--n", "8", "--seed", "5"]);
    let (a, b) = (dir.path().join("a.log"), dir.path().join("b.log"));
    let oa = run(&["run", &scene, "--world", "3d", "--out", a.to_str().unwrap()]);
    let ob = run(&["run", &scene, "--world", "3d", "--out", b.to_str().unwrap(), "--quiet"]);
    assert_eq!(oa.status.code(), Some(0), "{}", String::from_utf8_lossy(&oa.stderr));
    let s = summary(&oa);
    assert_eq!(s["solved"], true);
    assert_eq!(s["lost"], 0);
    assert_eq!(s["actions"].as_u64().unwrap(), s["grasps"].as_u64().unwrap() + s["pushes"].as_u64().unwrap());
    assert_eq!(oa.stdout, ob.stdout);
    let (la, lb) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert!(!la.is_empty());
    assert_eq!(la, lb, "the same run gives the same LOG bytes");
    let lines: Vec<Value> =
        String::from_utf8(la).unwrap().lines().map(|l| serde_json::from_str(l).expect("a JSON line")).collect();
    for (k, l) in lines.iter().enumerate() {
        let t = l["t"].as_f64().unwrap();
        assert!((t - 0.05 * k as f64).abs() < 1e-9, "frame {k} at {t}");
        let objects = l["objects"].as_array().unwrap();
        assert_eq!(objects.len(), 8);
        assert!(objects.iter().all(|o| o.as_array().unwrap().len() == 7));
        assert!(l["joints"].is_null(), "an annulus scene has no joints");
        assert_eq!(l["tool"].as_array().unwrap().len(), 4);
    }
}

/// A way to break a plan.
type Breaks = Box<dyn Fn(&mut Value)>;

/// A grasp-only arm plan, read back and executed open loop; then broken in each way the
/// issue names, every one refused with exit 2, its field named, nothing written.
#[test]
fn open_loop_runs_a_plan_and_refuses_plans_of_another_scene() {
    let dir = tempfile::tempdir().unwrap();
    let scene = gen(dir.path(), "arm.json", &["--arm", "tx90", "--n", "5", "--seed", "2"]);
    let plan_path = dir.path().join("plan.json");
    let p = run(&["plan", &scene, "--grasp-only", "--quiet", "--no-timings", "--out", plan_path.to_str().unwrap()]);
    assert_eq!(p.status.code(), Some(0), "{}", String::from_utf8_lossy(&p.stderr));
    let log = dir.path().join("run.log");
    let out = run(&["run", &scene, "--plan", plan_path.to_str().unwrap(), "--out", log.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let plan: Value = serde_json::from_slice(&std::fs::read(&plan_path).unwrap()).unwrap();
    let s = summary(&out);
    assert_eq!(s["actions"].as_u64().unwrap() as usize, plan["steps"].as_array().unwrap().len());
    assert_eq!((s["lost"].as_u64(), s["knocked"].as_u64()), (Some(0), Some(0)));
    let first: Value = serde_json::from_str(std::fs::read_to_string(&log).unwrap().lines().next().unwrap()).unwrap();
    assert_eq!(first["joints"].as_array().unwrap().len(), 6);

    let broken: Vec<(&str, Breaks)> = vec![
        ("steps[0].action.object", Box::new(|p: &mut Value| p["steps"][0]["action"]["object"] = "nobody".into())),
        (
            "steps[0].state",
            Box::new(|p: &mut Value| {
                p["steps"][0]["state"].as_array_mut().unwrap().pop();
            }),
        ),
        ("steps[0].joints[2][3]", Box::new(|p: &mut Value| p["steps"][0]["joints"][2][3] = 9.0.into())),
        (
            "steps[1].joints[0][1]",
            Box::new(|p: &mut Value| {
                let q = p["steps"][1]["joints"][0][1].as_f64().unwrap();
                p["steps"][1]["joints"][0][1] = (q + 0.05).into();
            }),
        ),
    ];
    for (field, breaks) in broken {
        let mut bad = plan.clone();
        breaks(&mut bad);
        let bad_path = dir.path().join("bad.json");
        std::fs::write(&bad_path, bad.to_string()).unwrap();
        let log = dir.path().join("bad.log");
        let out = run(&["run", &scene, "--plan", bad_path.to_str().unwrap(), "--out", log.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{field}: {err}");
        assert!(err.contains(field), "{field} not named: {err}");
        assert!(out.stdout.is_empty(), "nothing on stdout");
        assert!(!log.exists(), "no LOG for invalid input");
    }
}

/// Issue 23: `run` interrupted by Ctrl-C exited 130 with no summary and a 0-byte LOG. Now
/// the first SIGINT ends it at the next step boundary: the summary line, a LOG of the
/// frames so far, "interrupted" on stderr, exit 1. The signal is sent once stderr shows
/// the first action done (so the handler is set and the loop under way), and the loop
/// has many more: uninterrupted, this scene's closed loop takes 16 (had the handler done
/// nothing, the run would go on to exit 0; without one, 130 with no summary).
#[cfg(unix)]
#[test]
fn ctrl_c_writes_the_summary_and_the_log_so_far() {
    use std::io::{BufRead, Read};
    let dir = tempfile::tempdir().unwrap();
    let scene = gen(dir.path(), "s.json", &["--n", "40", "--seed", "2"]);
    let log = dir.path().join("run.log");
    let mut child = Command::new(env!("CARGO_BIN_EXE_pushgrasp"))
        .args(["run", &scene, "--world", "3d", "--out", log.to_str().unwrap()])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut err = std::io::BufReader::new(child.stderr.take().unwrap());
    let mut said = String::new();
    while !said.contains("pushgrasp run: action 1:") {
        let before = said.len();
        err.read_line(&mut said).unwrap();
        assert!(said.len() > before, "stderr ended before the first action: {said}");
    }
    let killed = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    err.read_to_string(&mut said).unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(1), "{said}");
    assert!(said.contains("interrupted (Ctrl-C)"), "{said}");
    let s = summary(&out);
    assert_eq!(s["solved"], false);
    let actions = s["actions"].as_u64().unwrap();
    // The first action, the one under way at the signal, and (if the signal came late) at
    // most one more: far fewer than the loop's 16.
    assert!((1..=3).contains(&actions), "stopped after the step under way: {actions} actions");
    assert_eq!(said.matches("pushgrasp run: action ").count() as u64, actions, "{said}");
    let frames = std::fs::read_to_string(&log).unwrap();
    let lines: Vec<Value> = frames.lines().map(|l| serde_json::from_str(l).expect("a JSON line")).collect();
    // One frame per 0.05 s of what the world ran: at least the actions' arm motion.
    let motion = s["duration"].as_f64().unwrap();
    assert!(lines.len() as f64 >= motion / 0.05, "{} frames for {motion} s", lines.len());
}

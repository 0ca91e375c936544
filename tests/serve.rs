//! `pushgrasp serve` against FORMATS.md "Commands": each line answered exactly as `next`
//! answers on the same state and end effector; bad lines answered with the field, the
//! session going on; end of input ends it with exit 0.

use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pushgrasp"))
}

fn run_with_stdin(args: &[&str], input: &str) -> Output {
    output_with_stdin(bin().args(args), input)
}

/// `cmd`'s output with `input` on its standard input.
fn output_with_stdin(cmd: &mut Command, input: &str) -> Output {
    let mut child = cmd.stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn");
    // A child that refuses its flags exits before reading its input: the broken pipe is
    // that refusal racing the write, not an error (the exit code and stderr tell).
    if let Err(e) = child.stdin.take().unwrap().write_all(input.as_bytes()) {
        assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe, "{e}");
    }
    child.wait_with_output().unwrap()
}

fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scenes").join(name)
}

fn read(p: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
}

/// `next` on `scene` with `poses`, from `ee`: its stdout.
fn next(scene: &Value, poses: &[Value], ee: Option<[f64; 2]>, flags: &[&str]) -> String {
    let mut s = scene.clone();
    for (o, p) in s["objects"].as_array_mut().unwrap().iter_mut().zip(poses) {
        o["pose"] = p.clone();
    }
    let ee = ee.map(|[x, y]| format!("{x:?},{y:?}"));
    let mut args = vec!["next", "-"];
    if let Some(e) = &ee {
        args.extend(["--ee", e]);
    }
    args.extend(flags);
    let out = run_with_stdin(&args, &s.to_string());
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// The end of an answered action.
fn end(answer: &str) -> [f64; 2] {
    let a: Value = serde_json::from_str(answer).unwrap();
    let a = &a["action"];
    let f = |v: &Value| v.as_f64().unwrap();
    match a["type"].as_str().unwrap() {
        "grasp" => [f(&a["to"][0]), f(&a["to"][1])],
        _ => {
            let d = f(&a["distance"]);
            [f(&a["start"][0]) + d * f(&a["direction"][0]), f(&a["start"][1]) + d * f(&a["direction"][1])]
        }
    }
}

#[test]
fn serve_answers_as_next_does() {
    let file = scene_path("unlabeled_n30.json");
    let scene = read(&file);
    let flags = ["--horizon", "2"];
    // States of a plan: what a robot would observe after each action.
    let plan = bin().args(["plan", file.to_str().unwrap(), "--max-actions", "3", "--no-timings"]).args(flags).output();
    let plan: Value = serde_json::from_slice(&plan.unwrap().stdout).unwrap();
    let states: Vec<Vec<Value>> =
        plan["steps"].as_array().unwrap().iter().map(|s| s["state"].as_array().unwrap().clone()).collect();
    assert_eq!(states.len(), 3);
    let initial: Vec<Value> = scene["objects"].as_array().unwrap().iter().map(|o| o["pose"].clone()).collect();

    let told = [0.3, 0.45];
    let lines = [
        json!({"scene": scene}),
        json!({"prepare": true}),
        json!({"poses": states[0]}),
        json!({"poses": states[1], "ee": told}),
        json!({"prepare": true}),
        json!({"prepare": true}),
        json!({"poses": states[2]}),
        json!({"scene": file.to_str().unwrap()}),
    ];
    let input: String = lines.iter().map(|l| format!("{l}\n")).collect();
    let out = run_with_stdin(&[&["serve"], &flags[..]].concat(), &input);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let mut answers: Vec<String> = String::from_utf8(out.stdout).unwrap().lines().map(|l| format!("{l}\n")).collect();
    assert_eq!(answers.len(), lines.len());
    // Planning ahead is answered when done, may repeat (it goes on from what it found, as
    // after serve's own planning ahead between lines), and changes no answer.
    assert_eq!(answers.remove(1), "{\"prepared\": true}\n");
    assert_eq!(answers.remove(3), "{\"prepared\": true}\n");
    assert_eq!(answers.remove(3), "{\"prepared\": true}\n");

    assert_eq!(answers[0], next(&scene, &initial, None, &flags), "the scene line");
    // Without ee: where the last answered action ends.
    assert_eq!(answers[1], next(&scene, &states[0], Some(end(&answers[0])), &flags));
    assert_eq!(answers[2], next(&scene, &states[1], Some(told), &flags));
    assert_eq!(answers[3], next(&scene, &states[2], Some(end(&answers[2])), &flags));
    // A scene line starts again, the end effector at home.
    assert_eq!(answers[4], answers[0]);
}

#[test]
fn bad_lines_are_answered_with_the_field_and_the_session_goes_on() {
    let file = scene_path("small_valid.json");
    let scene = read(&file);
    let poses: Vec<Value> = scene["objects"].as_array().unwrap().iter().map(|o| o["pose"].clone()).collect();
    let mut far = poses.clone();
    far[1] = json!([50.0, 0.0, 0.0]);
    let mut bad_scene = scene.clone();
    bad_scene["objects"][0]["shape"] = json!({"box": [0.05]});
    // Each line, and the field its error names (`Some(null)`: none), or `None`: answered.
    let cases: Vec<(String, Option<Value>)> = vec![
        (json!({"poses": poses}).to_string(), Some(json!("scene"))),
        (json!({"scene": bad_scene}).to_string(), Some(json!("scene.objects[0].shape.box"))),
        (json!({"scene": {"format": "pushgrasp-plan/1"}}).to_string(), Some(json!("scene.format"))),
        (json!({"scene": "no/such/file.json"}).to_string(), Some(json!("scene"))),
        (json!({"scene": scene}).to_string(), None),
        // The NaN literal is named by its field (issue 14).
        ("{\"poses\": [[NaN, 0, 0]]}".to_string(), Some(json!("poses[0][0]"))),
        ("[1, 2]".to_string(), Some(Value::Null)),
        (json!({"poses": poses, "pose": 1}).to_string(), Some(json!("pose"))),
        (json!({"poses": poses[..2]}).to_string(), Some(json!("poses"))),
        (json!({"poses": [[0.1, 0.5]]}).to_string(), Some(json!("poses[0]"))),
        (json!({"poses": far}).to_string(), Some(json!("poses[1]"))),
        (json!({"poses": poses, "ee": [0.0, "up"]}).to_string(), Some(json!("ee[1]"))),
        (json!({"poses": poses, "ee": [0.0]}).to_string(), Some(json!("ee"))),
        (json!({"poses": 3}).to_string(), Some(json!("poses"))),
        (json!({"prepare": 1}).to_string(), Some(json!("prepare"))),
        (json!({"prepare": true, "poses": poses}).to_string(), Some(json!("prepare"))),
        (String::new(), None),
        // After all that, the state is the scene's and the end effector where the scene
        // line's answer ends.
        (json!({"poses": poses}).to_string(), None),
    ];
    let input: String = cases.iter().map(|(l, _)| format!("{l}\n")).collect();
    let out = run_with_stdin(&["serve"], &input);
    assert_eq!(out.status.code(), Some(0));
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
    let answers: Vec<Value> =
        String::from_utf8(out.stdout).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    // The blank line is skipped.
    let cases: Vec<&(String, Option<Value>)> = cases.iter().filter(|(l, _)| !l.is_empty()).collect();
    assert_eq!(answers.len(), cases.len());
    let first = next(&scene, &poses, None, &[]);
    let then = next(&scene, &poses, Some(end(&first)), &[]);
    let mut good = [first, then].map(|a| serde_json::from_str::<Value>(&a).unwrap()).into_iter();
    for ((line, field), answer) in cases.iter().zip(&answers) {
        match field {
            Some(field) => {
                assert!(answer["error"].as_str().is_some_and(|e| !e.is_empty()), "{line}: {answer}");
                assert_eq!(&answer["field"], field, "{line}: {answer}");
            }
            None => assert_eq!(Some(answer), good.next().as_ref(), "{line}"),
        }
    }
    assert!(good.next().is_none());
}

/// `serve --snap M`: a state observed within M of the last answer's prediction is answered
/// as `next` answers on the predicted state, saying how many objects it snapped; one
/// observed farther off, as `next` on the observed state.
#[test]
fn serve_snaps_observations_near_the_prediction() {
    let file = scene_path("unlabeled_n30.json");
    let scene = read(&file);
    let plan = bin().args(["plan", file.to_str().unwrap(), "--max-actions", "2", "--no-timings"]).output();
    let plan: Value = serde_json::from_slice(&plan.unwrap().stdout).unwrap();
    let states: Vec<Vec<Value>> =
        plan["steps"].as_array().unwrap().iter().map(|s| s["state"].as_array().unwrap().clone()).collect();
    let shifted = |state: &[Value], dx: f64| -> Vec<Value> {
        state.iter().map(|p| json!([p[0].as_f64().unwrap() + dx, p[1], p[2]])).collect()
    };
    let (near, far) = (shifted(&states[0], 0.0003), shifted(&states[0], 0.003));
    let lines = [json!({"scene": scene}), json!({"poses": near}), json!({"scene": scene}), json!({"poses": far})];
    let input: String = lines.iter().map(|l| format!("{l}\n")).collect();
    let out = run_with_stdin(&["serve", "--snap", "0.001"], &input);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let answers: Vec<Value> =
        String::from_utf8(out.stdout).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let without_snapped = |a: &Value| {
        let mut a = a.clone();
        a.as_object_mut().unwrap().remove("snapped");
        a
    };
    let next_on = |poses: &[Value], ee| serde_json::from_str::<Value>(&next(&scene, poses, ee, &[])).unwrap();
    let from = end(&answers[0].to_string());
    assert_eq!(answers[1]["snapped"], json!(near.len()));
    assert_eq!(without_snapped(&answers[1]), next_on(&states[0], Some(from)));
    assert_eq!(answers[3]["snapped"], json!(0));
    assert_eq!(without_snapped(&answers[3]), next_on(&far, Some(from)));
    for bad in ["--snap=-0.1", "--snap=NaN", "--snap=inf"] {
        let out = run_with_stdin(&["serve", bad], "");
        assert_eq!(out.status.code(), Some(2), "{bad}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("--snap"), "{bad}");
    }
}

#[test]
fn serve_rejects_bad_options_and_ends_at_eof() {
    let out = run_with_stdin(&["serve", "--horizon", "0"], "");
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let out = run_with_stdin(&["serve"], "");
    assert_eq!(out.status.code(), Some(0));
    assert!(out.stdout.is_empty() && out.stderr.is_empty());
}

/// `serve` reads an arm's URDF relative to the scene file when the first line names the
/// file, and relative to its working directory when the scene is inline; either way it
/// answers as `next` does on the built-in arm the URDF describes.
#[test]
fn serve_reads_a_urdf_arm_relative_to_the_scene() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin().args(["gen", "--arm", "tx90", "--n", "8", "--regions", "2", "--seed", "5"]).output().unwrap();
    assert!(out.status.success());
    let builtin: Value = serde_json::from_slice(&out.stdout).unwrap();
    std::fs::create_dir_all(dir.path().join("arms")).unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tx90.urdf"),
        dir.path().join("arms/tx90.urdf"),
    )
    .unwrap();
    let mut twin = builtin.clone();
    twin["robot"]["reach"]["arm"]["model"] = json!({"urdf": "arms/tx90.urdf", "tip": "flange"});
    let path = dir.path().join("scene.json");
    std::fs::write(&path, twin.to_string()).unwrap();
    let poses: Vec<Value> = builtin["objects"].as_array().unwrap().iter().map(|o| o["pose"].clone()).collect();
    let expected = next(&builtin, &poses, None, &[]);
    let state = json!({"poses": poses}).to_string();
    // By path, from another working directory.
    let input = format!("{}\n{state}\n", json!({"scene": path.to_str().unwrap()}));
    let out = output_with_stdin(bin().arg("serve").current_dir("/"), &input);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<&str> = std::str::from_utf8(&out.stdout).unwrap().lines().collect();
    assert_eq!(lines.len(), 2, "{lines:?}");
    // The scene line is answered as `next` on the scene; the next line from where that
    // answer's path ended (docs/FORMATS.md, serve), so only the first is `next`'s.
    assert_eq!(lines[0].trim(), expected.trim());
    // Inline, relative to the working directory.
    let input = format!("{}\n{state}\n", json!({"scene": twin}));
    let out = output_with_stdin(bin().arg("serve").current_dir(dir.path()), &input);
    let lines: Vec<&str> = std::str::from_utf8(&out.stdout).unwrap().lines().collect();
    assert_eq!(lines.len(), 2, "{lines:?} {}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(lines[0].trim(), expected.trim());
}

/// In an arm scene `next` and `serve` answer with the action's joint path, as the plan's
/// step for the same state and joints has it, value for value: from home; from `--joints`
/// (the plan's last waypoint before the step, with and without `--ee`); a `serve` line
/// without joints from where the last answer's path ended, one with them from there. Bad
/// joints are refused naming the flag or the field.
#[test]
fn arm_answers_carry_the_plans_joint_paths() {
    let out = bin().args(["gen", "--arm", "tx90", "--n", "8", "--regions", "2", "--seed", "5"]).output().unwrap();
    assert!(out.status.success());
    let scene: Value = serde_json::from_slice(&out.stdout).unwrap();
    let flags = ["--grasp-only"];
    let plan = run_with_stdin(&["plan", "-", "--max-actions", "3", "--no-timings", "--grasp-only"], &scene.to_string());
    let plan: Value = serde_json::from_slice(&plan.stdout).unwrap();
    let steps = plan["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 3);
    let initial: Vec<Value> = scene["objects"].as_array().unwrap().iter().map(|o| o["pose"].clone()).collect();
    let state = |k: usize| steps[k]["state"].as_array().unwrap().clone();
    let last_q = |k: usize| -> Vec<f64> {
        let w = steps[k]["joints"].as_array().unwrap().last().unwrap().as_array().unwrap();
        w[1..].iter().map(|v| v.as_f64().unwrap()).collect()
    };
    let csv = |q: &[f64]| q.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(",");
    let is_step = |answer: &str, k: usize, what: &str| {
        let a: Value = serde_json::from_str(answer).unwrap();
        assert_eq!(a["action"], steps[k]["action"], "{what}");
        assert_eq!(a["joints"], steps[k]["joints"], "{what}");
        assert_eq!(a["duration"], steps[k]["duration"], "{what}");
        assert_eq!(a["joint_names"], json!(["joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6"]));
    };
    let from_home = next(&scene, &initial, None, &flags);
    is_step(&from_home, 0, "from home");
    let q1 = csv(&last_q(1));
    let at_joints = next(&scene, &state(1), None, &["--grasp-only", "--joints", &q1]);
    is_step(&at_joints, 2, "--joints");
    let ee = end(&serde_json::to_string(&json!({"action": steps[1]["action"]})).unwrap());
    let both = next(&scene, &state(1), Some(ee), &["--grasp-only", "--joints", &q1]);
    assert_eq!(both, at_joints, "--ee at the joints' tip changes nothing here");

    let lines = [
        json!({"scene": scene}),
        json!({"poses": state(0)}),
        json!({"poses": state(1), "joints": last_q(1)}),
        json!({"poses": state(1), "joints": [0.0, 0.0, 0.0, 0.0, 0.0]}),
        json!({"poses": state(1), "joints": [0.0, 0.0, 0.0, 0.0, 9.0, 0.0]}),
    ];
    let input: String = lines.iter().map(|l| format!("{l}\n")).collect();
    let out = run_with_stdin(&["serve", "--grasp-only"], &input);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let answers: Vec<String> = String::from_utf8(out.stdout).unwrap().lines().map(|l| format!("{l}\n")).collect();
    assert_eq!(answers[0], from_home);
    is_step(&answers[1], 1, "serve, from the last answer's end");
    assert_eq!(answers[2], at_joints, "serve with joints is next --joints");
    let field = |a: &str| serde_json::from_str::<Value>(a).unwrap()["field"].clone();
    assert_eq!(field(&answers[3]), json!("joints"));
    assert_eq!(field(&answers[4]), json!("joints[4]"));

    for (bad, want) in [("0,0,0,0,0", "--joints:"), ("0,0,0,0,9,0", "--joints[4]:"), ("0,0,NaN,0,0,0", "--joints")] {
        let out = run_with_stdin(&["next", "-", "--joints", bad], &scene.to_string());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {err}");
        assert!(err.contains(want) && out.stdout.is_empty(), "{bad}: {err}");
    }
}

/// A scene whose arm travels too low to carry its tallest objects over each other is
/// served, with the warning the other commands give on stderr (stdout keeps to answers).
#[test]
fn serve_warns_of_a_low_transit_as_the_commands_do() {
    let out = Command::new(env!("CARGO_BIN_EXE_pushgrasp"))
        .args(["gen", "--arm", "tx90", "--n", "6", "--height", "0.08", "--seed", "3"])
        .output()
        .expect("gen");
    let mut scene: Value = serde_json::from_slice(&out.stdout).expect("a scene");
    scene["robot"]["reach"]["arm"].as_object_mut().unwrap().remove("transit_z");
    let out = run_with_stdin(&["serve"], &format!("{}\n", json!({ "scene": scene })));
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("pushgrasp serve: warning: scene: robot.reach.arm.transit_z: 0.12 m is under 0.171 m"), "{e}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("\"action\""), "answered as ever");
}

//! The replay page (`pushgrasp replay`) in a real browser: Debian's chromium, headless,
//! WebGL through SwiftShader.
//!
//! The page must load from the file alone, honour `#step=K`, log nothing to the console
//! (it logs nothing when well; the GL driver's own performance notes are not the page's),
//! report its state in its `<output id="status">`, show a picture that is not blank, draw
//! its 3D view, and move the arm there between steps. Skipped when chromium is not
//! installed (saying so on the test run's stderr, past libtest's capture), unless `PUSHGRASP_REQUIRE_CHROMIUM` is set (CI sets it, and installs chromium
//! where missing). `PUSHGRASP_CHROMIUM` names another browser binary. The page's data for
//! an arm plan and for a `run --world 3d` LOG is checked without a browser.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PUSHGRASP_CHROMIUM").map_or_else(|| PathBuf::from("/usr/bin/chromium"), PathBuf::from);
    if path.is_file() {
        return Some(path);
    }
    assert!(
        std::env::var_os("PUSHGRASP_REQUIRE_CHROMIUM").is_none(),
        "PUSHGRASP_REQUIRE_CHROMIUM is set but {} does not exist",
        path.display()
    );
    // Straight to the process's stderr, not `eprintln!`, which libtest captures and drops
    // for a passing test: a skip must show in a plain `cargo test`.
    let _ = writeln!(
        std::io::stderr().lock(),
        "replay_browser: SKIPPED, the browser test did not run: no browser at {} (set PUSHGRASP_CHROMIUM, or PUSHGRASP_REQUIRE_CHROMIUM=1 to fail instead)",
        path.display()
    );
    None
}

fn pushgrasp(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_pushgrasp")).args(args).output().expect("run pushgrasp");
    assert!(out.status.code().is_some_and(|c| c <= 1), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Runs the browser on `page#fragment` with `what` (`--dump-dom` or `--screenshot=...`):
/// its standard output and its log (stderr, where console messages go).
fn browse(browser: &Path, profile: &Path, page: &Path, fragment: &str, what: &str) -> (String, String) {
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-quic",
            // WebGL without a GPU.
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-sync",
            "--no-first-run",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1400,1000",
            // Lets the page's scripts finish before the DOM is dumped or the picture taken.
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(what)
        .arg(format!("file://{}#{fragment}", page.display()))
        .output()
        .expect("run the browser");
    assert!(out.status.success(), "the browser failed: {}", String::from_utf8_lossy(&out.stderr));
    (String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// What the page says of itself (its status element's attributes and text), and the
/// console lines of the browser's log.
struct Report {
    state: String,
    errors: String,
    step: String,
    view3d: String,
    /// With `probe` in the address: the 3D picture's share of non-background pixels, and
    /// the robot's pixel count and centre (`"n x y"`).
    ink3d: String,
    arm3d: String,
    text: String,
    console: Vec<String>,
}

fn attribute(tag: &str, name: &str) -> String {
    let key = format!("{name}=\"");
    tag.find(&key).map_or(String::new(), |i| {
        let rest = &tag[i + key.len()..];
        rest[..rest.find('"').unwrap_or(rest.len())].to_string()
    })
}

fn report(browser: &Path, profile: &Path, page: &Path, fragment: &str) -> Report {
    let (dom, log) = browse(browser, profile, page, fragment, "--dump-dom");
    let start = dom.find("<output id=\"status\"").unwrap_or_else(|| panic!("no status element in {dom}"));
    let tag_end = start + dom[start..].find('>').unwrap();
    let tag = &dom[start..tag_end];
    let text_end = tag_end + dom[tag_end..].find('<').unwrap();
    Report {
        state: attribute(tag, "data-state"),
        errors: attribute(tag, "data-errors"),
        step: attribute(tag, "data-step"),
        view3d: attribute(tag, "data-view3d"),
        ink3d: attribute(tag, "data-ink3d"),
        arm3d: attribute(tag, "data-arm3d"),
        text: dom[tag_end + 1..text_end].to_string(),
        // SwiftShader's "GPU stall due to ReadPixels" notes come from the GL driver when a
        // picture is read back, not from the page.
        console: log
            .lines()
            .filter(|l| l.contains("CONSOLE") && !l.contains("GL Driver Message"))
            .map(str::to_string)
            .collect(),
    }
}

/// Distinct colours of a PNG, and the share of its pixels that are not white.
fn colours(png_path: &Path) -> (usize, f64) {
    let decoder = png::Decoder::new(std::fs::File::open(png_path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    assert!(channels >= 3, "{:?}", info.color_type);
    let pixels = buf[..info.buffer_size()].chunks(channels);
    let mut seen = std::collections::HashSet::new();
    let (mut inked, mut total) = (0usize, 0usize);
    for p in pixels {
        seen.insert([p[0], p[1], p[2]]);
        inked += usize::from(p[..3] != [255, 255, 255]);
        total += 1;
    }
    (seen.len(), inked as f64 / total.max(1) as f64)
}

/// The replay page's data, parsed back.
fn embedded(page: &str) -> serde_json::Value {
    let open = r#"<script id="replay-data" type="application/json">"#;
    let start = page.find(open).expect("data script") + open.len();
    let len = page[start..].find("</script>").expect("the data's end");
    serde_json::from_str(&page[start..start + len]).unwrap()
}

/// The start tags of `dom` that contain `marker`.
fn tags<'a>(dom: &'a str, marker: &'a str) -> impl Iterator<Item = &'a str> + 'a {
    dom.split('<').filter(move |t| t.contains(marker)).map(|t| &t[..t.find('>').unwrap_or(t.len())])
}

/// The `translate(x y)` of the `n`-th tag with `marker`.
fn translate(dom: &str, marker: &str, n: usize) -> [f64; 2] {
    let tag = tags(dom, marker).nth(n).unwrap_or_else(|| panic!("no {n}-th {marker}"));
    let inner = &tag[tag.find("translate(").expect(tag) + "translate(".len()..];
    let mut xy =
        inner[..inner.find(')').unwrap()].split([' ', ',']).filter(|w| !w.is_empty()).map(|w| w.parse().unwrap());
    [xy.next().unwrap(), xy.next().unwrap()]
}

/// The centre of the first circle with `marker`.
fn circle(dom: &str, marker: &str) -> [f64; 2] {
    let tag = tags(dom, marker).next().unwrap_or_else(|| panic!("no {marker}"));
    [attribute(tag, "cx").parse().unwrap(), attribute(tag, "cy").parse().unwrap()]
}

#[test]
fn the_replay_page_plays_in_a_headless_browser() {
    let Some(browser) = chromium() else { return };
    let dir = tempfile::tempdir().unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scenes/odd_n24.json");
    let plan = dir.path().join("plan.json");
    let page = dir.path().join("replay.html");
    pushgrasp(&["plan", s(&scene), "--no-timings", "--max-actions", "6", "--out", s(&plan)]);
    pushgrasp(&["replay", s(&scene), s(&plan), "--out", s(&page)]);
    let steps = serde_json::from_slice::<serde_json::Value>(&std::fs::read(&plan).unwrap()).unwrap()["steps"]
        .as_array()
        .unwrap()
        .len();
    assert!(steps >= 4, "the plan has {steps} steps");
    let profile = dir.path().join("profile");

    // At a given step, ready, no error, nothing on the console.
    let at = report(&browser, &profile, &page, "step=4");
    assert_eq!((at.state.as_str(), at.errors.as_str()), ("ready", "0"), "{}; console: {:?}", at.text, at.console);
    assert_eq!(at.step, "4", "{}", at.text);
    assert_eq!(at.view3d, "on", "the 3D view is drawn: {}", at.text);
    assert!(at.text.contains(&format!("of {steps}")), "{}", at.text);
    assert!(at.console.is_empty(), "console: {:?}", at.console);
    // The 3D view is not blank: the table, the regions and the objects cover much of it.
    let probed = report(&browser, &profile, &page, "step=4&probe");
    let ink: f64 = probed.ink3d.parse().unwrap_or_else(|_| panic!("no 3D probe: {}", probed.text));
    // (18% of it for odd_n24 from the default camera; a blank view is 0.)
    assert!(ink > 0.1, "{:.1}% of the 3D view is drawn", 100.0 * ink);
    let end = report(&browser, &profile, &page, &format!("step={steps}"));
    assert_eq!((end.state.as_str(), end.step.as_str()), ("ready", steps.to_string().as_str()), "{}", end.text);

    // A picture of step 4 that is not blank: many colours (objects, regions, curves) and
    // plenty of ink.
    let shot = dir.path().join("step-4.png");
    browse(&browser, &profile, &page, "step=4", &format!("--screenshot={}", shot.display()));
    let (distinct, inked) = colours(&shot);
    assert!(distinct >= 200, "{distinct} colours in {}", shot.display());
    assert!(inked >= 0.05, "{:.1}% of the pixels are not white", 100.0 * inked);
    if let Some(keep) = std::env::var_os("PUSHGRASP_KEEP_SCREENSHOT") {
        std::fs::copy(&shot, keep).unwrap();
    }

    // Mid-action, a push's moved objects and a grasp's object are halfway between their
    // poses before and after, and the end effector halfway along the action.
    let data = embedded(&std::fs::read_to_string(&page).unwrap());
    let plan_json: serde_json::Value = serde_json::from_slice(&std::fs::read(&plan).unwrap()).unwrap();
    let initial: Vec<[f64; 2]> = serde_json::from_slice::<serde_json::Value>(&std::fs::read(&scene).unwrap()).unwrap()
        ["objects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| [o["pose"][0].as_f64().unwrap(), o["pose"][1].as_f64().unwrap()])
        .collect();
    let states: Vec<Vec<[f64; 2]>> = std::iter::once(initial)
        .chain(plan_json["steps"].as_array().unwrap().iter().map(|s| {
            s["state"].as_array().unwrap().iter().map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()]).collect()
        }))
        .collect();
    let mut kinds = Vec::new();
    for (k, step) in data["steps"].as_array().unwrap().iter().enumerate() {
        let kind = step["kind"].as_str().unwrap().to_string();
        if kinds.contains(&kind) {
            continue;
        }
        let moved: Vec<usize> = (0..states[k].len())
            .filter(|&i| (states[k + 1][i][0] - states[k][i][0]).hypot(states[k + 1][i][1] - states[k][i][1]) > 0.01)
            .collect();
        let Some(&i) = moved.first() else { continue };
        let (t1, t2) = (step["t"][1].as_f64().unwrap(), step["t"][2].as_f64().unwrap());
        let (dom, _) = browse(&browser, &profile, &page, &format!("t={}", (t1 + t2) / 2.0), "--dump-dom");
        let at = translate(&dom, "class=\"obj", i);
        let mid = |a: f64, b: f64| (a + b) / 2.0;
        let want = [mid(states[k][i][0], states[k + 1][i][0]), mid(states[k][i][1], states[k + 1][i][1])];
        assert!(
            (at[0] - want[0]).hypot(at[1] - want[1]) < 1e-4,
            "{kind} step {}: object {i} at {at:?}, not {want:?}",
            k + 1
        );
        let ee = circle(&dom, "id=\"ee\"");
        let (start, end) = (&step["start"], &step["end"]);
        let want = [
            mid(start[0].as_f64().unwrap(), end[0].as_f64().unwrap()),
            mid(start[1].as_f64().unwrap(), end[1].as_f64().unwrap()),
        ];
        assert!(
            (ee[0] - want[0]).hypot(ee[1] - want[1]) < 1e-4,
            "{kind} step {}: end effector at {ee:?}, not {want:?}",
            k + 1
        );
        kinds.push(kind);
    }
    kinds.sort();
    assert_eq!(kinds, ["grasp", "push"], "the plan has a grasp and a push that moves an object");

    // The checks can fail: a page whose player throws reports it, and the console shows it.
    let broken = dir.path().join("broken.html");
    let text = std::fs::read_to_string(&page).unwrap();
    // The player's line (the 3D view, inlined before it, reads D.scene too, under a catch).
    let planted = text.replacen("const N = sc.objects.length;", "const N = sc.objects.length; null.planted();", 1);
    assert_ne!(planted, text, "the player's first line moved; move the planted error with it");
    std::fs::write(&broken, planted).unwrap();
    let bad = report(&browser, &profile, &broken, "step=4");
    assert_eq!((bad.state.as_str(), bad.errors.as_str()), ("error", "1"), "{}", bad.text);
    assert!(bad.console.iter().any(|l| l.contains("TypeError")), "console: {:?}", bad.console);
    // And a blank page is told apart from a picture.
    let blank = dir.path().join("blank.html");
    std::fs::write(&blank, "<!doctype html><title>blank</title><body></body>").unwrap();
    let blank_shot = dir.path().join("blank.png");
    browse(&browser, &profile, &blank, "", &format!("--screenshot={}", blank_shot.display()));
    let (distinct, inked) = colours(&blank_shot);
    assert!(distinct < 200 && inked < 0.05, "a blank page: {distinct} colours, {inked} ink");
}

/// Numbers of a JSON array.
fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// An arm plan plays on the plan's clock with the arm: each step takes its joint path's
/// duration; the arm's tool tip (forward kinematics in the page's data) is at the action's
/// start and end when the page says the action begins and ends. Its 3D log replays what
/// the world did: every line's poses, the tool where the LOG says. In a browser, the arm
/// moves in the 3D view between two steps.
#[test]
fn an_arm_plan_and_its_log_replay_with_the_arm() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/arm_tx90_n20.json");
    let (plan, page) = (dir.path().join("plan.json"), dir.path().join("replay.html"));
    pushgrasp(&["plan", s(&scene), "--no-timings", "--max-actions", "3", "--out", s(&plan)]);
    pushgrasp(&["replay", s(&scene), s(&plan), "--out", s(&page)]);
    let plan_json: serde_json::Value = serde_json::from_slice(&std::fs::read(&plan).unwrap()).unwrap();
    let data = embedded(&std::fs::read_to_string(&page).unwrap());
    let heights = pushgrasp_core::arm::Heights::default();

    // The clock: the steps' durations, one after the other.
    let (plan_steps, steps) = (plan_json["steps"].as_array().unwrap(), data["steps"].as_array().unwrap());
    assert_eq!(steps.len(), plan_steps.len());
    let mut total = 0.0;
    for (k, (s, p)) in steps.iter().zip(plan_steps).enumerate() {
        let t = numbers(&s["t"]);
        let d = p["duration"].as_f64().unwrap();
        assert!((t[0] - total).abs() < 1e-4 && (t[3] - t[0] - d).abs() < 1e-4, "step {k}: {t:?}, duration {d}");
        assert!(t[0] < t[1] && t[1] < t[2] && t[2] <= t[3], "step {k}: {t:?}");
        total += d;
    }
    let frames = data["frames"].as_array().unwrap();
    assert!((frames.last().unwrap()["t"].as_f64().unwrap() - total).abs() < 1e-4, "the page's clock ends at {total} s");

    // The rig: the pedestal and six links, nine points a sample; at an action's start and
    // end the tip is where the action is, at its height.
    let rig = &data["rig"];
    assert_eq!(rig["arm"], true);
    assert_eq!(rig["links"].as_array().unwrap().len(), 7);
    let samples: Vec<Vec<f64>> = rig["samples"].as_array().unwrap().iter().map(numbers).collect();
    assert!(samples.iter().all(|x| x.len() == 2 + 3 * 9));
    assert!(samples.windows(2).all(|w| w[0][0] < w[1][0]), "the samples' times increase");
    let tip_at = |t: f64| {
        let x = samples.iter().find(|x| (x[0] - t).abs() < 1e-9).unwrap_or_else(|| panic!("no sample at {t}"));
        [x[x.len() - 3], x[x.len() - 2], x[x.len() - 1]]
    };
    for (k, (s, p)) in steps.iter().zip(plan_steps).enumerate() {
        let t = numbers(&s["t"]);
        let a = &p["action"];
        let (start, end, z, tol) = match a["type"].as_str().unwrap() {
            "push" => {
                let (p0, d, l) = (numbers(&a["start"]), numbers(&a["direction"]), a["distance"].as_f64().unwrap());
                ([p0[0], p0[1]], [p0[0] + d[0] * l, p0[1] + d[1] * l], heights.push, 0.003)
            }
            _ => {
                let (from, to) = (numbers(&a["from"]), numbers(&a["to"]));
                ([from[0], from[1]], [to[0], to[1]], heights.grasp, 0.002)
            }
        };
        for (when, want) in [(t[1], start), (t[2], end)] {
            let tip = tip_at(when);
            let off = (tip[0] - want[0]).hypot(tip[1] - want[1]);
            assert!(
                off <= tol && (tip[2] - z).abs() <= 0.003,
                "step {k} at {when} s: tip {tip:?}, not at {want:?}, z {z}"
            );
        }
    }

    // Its LOG: one state and frame per line, the poses and the tool as the world logged them.
    let log = dir.path().join("run.jsonl");
    pushgrasp(&["run", s(&scene), "--world", "3d", "--plan", s(&plan), "--out", s(&log), "--quiet"]);
    let log_page = dir.path().join("log.html");
    pushgrasp(&["replay", s(&scene), s(&log), "--out", s(&log_page)]);
    let lines: Vec<serde_json::Value> =
        std::fs::read_to_string(&log).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let logged = embedded(&std::fs::read_to_string(&log_page).unwrap());
    assert_eq!(logged["log"], true);
    let (states, frames) = (logged["states"].as_array().unwrap(), logged["frames"].as_array().unwrap());
    assert_eq!((states.len(), frames.len()), (lines.len(), lines.len()));
    let samples: Vec<Vec<f64>> = logged["rig"]["samples"].as_array().unwrap().iter().map(numbers).collect();
    let mut poses = vec![vec![f64::NAN; 8]; lines[0]["objects"].as_array().unwrap().len()];
    for (k, line) in lines.iter().enumerate() {
        assert!((frames[k]["t"].as_f64().unwrap() - line["t"].as_f64().unwrap()).abs() < 1e-5, "line {k}");
        for e in states[k].as_array().unwrap() {
            let e = numbers(e);
            poses[e[0] as usize] = e[1..].to_vec();
        }
        for (i, o) in line["objects"].as_array().unwrap().iter().enumerate() {
            let o = numbers(o);
            // [x, y, theta, z, qx, qy, qz, qw] against [x, y, z, qx, qy, qz, qw].
            let p = &poses[i];
            let want = [o[0], o[1], o[2], o[3], o[4], o[5], o[6]];
            let got = [p[0], p[1], p[3], p[4], p[5], p[6], p[7]];
            assert!(
                want.iter().zip(got).all(|(a, b)| (a - b).abs() <= 1e-5),
                "line {k}, object {i}: {got:?} for {want:?}"
            );
        }
        let tool = numbers(&line["tool"]);
        let x = &samples[k];
        let tip = [x[x.len() - 3], x[x.len() - 2], x[x.len() - 1]];
        assert!(
            (0..3).all(|c| (tip[c] - tool[c]).abs() < 1e-4),
            "line {k}: the page's tip {tip:?} is not the LOG's tool {tool:?}"
        );
    }
    // A broken LOG is refused, naming the line and the field.
    let text = std::fs::read_to_string(&log).unwrap();
    let mut bad_lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut second: serde_json::Value = serde_json::from_str(&bad_lines[1]).unwrap();
    second["objects"][1] = serde_json::json!([0.0, 0.0, 0.0]);
    bad_lines[1] = second.to_string();
    let bad = dir.path().join("bad.jsonl");
    std::fs::write(&bad, bad_lines.join("\n")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_pushgrasp"))
        .args(["replay", s(&scene), s(&bad), "--out", s(&dir.path().join("bad.html"))])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("line 2: objects[1]: expected 7 numbers"), "{err}");

    // In a browser: the arm is drawn in 3D and moves between two steps.
    let Some(browser) = chromium() else { return };
    let profile = dir.path().join("profile");
    let arm = |fragment: &str| {
        let r = report(&browser, &profile, &page, fragment);
        assert_eq!((r.state.as_str(), r.errors.as_str(), r.view3d.as_str()), ("ready", "0", "on"), "{}", r.text);
        assert!(r.console.is_empty(), "console: {:?}", r.console);
        let v: Vec<f64> = r.arm3d.split(' ').map(|w| w.parse().unwrap()).collect();
        assert!(v[0] > 500.0, "{} of the robot's pixels at {fragment}", v[0]);
        (v[1], v[2])
    };
    let (a, b) = (arm("step=1&probe"), arm(&format!("step={}&probe", steps.len())));
    assert!((a.0 - b.0).hypot(a.1 - b.1) > 3.0, "the arm's pixels stay at {a:?} and {b:?}");
    let r = report(&browser, &profile, &log_page, "t=1&probe");
    assert_eq!((r.state.as_str(), r.errors.as_str(), r.view3d.as_str()), ("ready", "0", "on"), "{}", r.text);
    assert!(r.console.is_empty(), "console: {:?}", r.console);
}

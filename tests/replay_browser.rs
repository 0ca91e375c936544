//! The replay page (`pushgrasp replay`) in a real browser: Debian's chromium, headless.
//!
//! The page must load from the file alone, honour `#step=K`, log nothing to the console
//! (it logs nothing when well), report its state in its `<output id="status">`, and show
//! a picture that is not blank. Skipped when chromium is not installed (saying so on the
//! test run's stderr, past libtest's capture), unless
//! `PUSHGRASP_REQUIRE_CHROMIUM` is set (CI sets it, and installs chromium where missing).
//! `PUSHGRASP_CHROMIUM` names another browser binary.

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
        text: dom[tag_end + 1..text_end].to_string(),
        console: log.lines().filter(|l| l.contains("CONSOLE")).map(str::to_string).collect(),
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
    assert!(at.text.contains(&format!("of {steps}")), "{}", at.text);
    assert!(at.console.is_empty(), "console: {:?}", at.console);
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
    let planted = text.replacen("const sc = D.scene;", "const sc = D.scene; null.planted();", 1);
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

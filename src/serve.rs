//! `pushgrasp serve` (FORMATS.md "Commands"): one warm planning session for a closed loop,
//! JSON lines on stdin, one answer line on stdout for each.
//!
//! A line `{"scene": SCENE}` (the scene document, or a path to one) starts the session
//! (again, if one runs) and is answered like `next` on the scene as given; a line
//! `{"poses": [[x, y, theta], ...], "ee": [x, y], "joints": [q1, ...]}` (`ee` and `joints`
//! optional: where the last answered action ends) is the observed state, answered like
//! `next` on it (in an arm scene with the action's joint path from `joints`). A bad line is answered
//! `{"error": "...", "field": "..."}` and changes nothing; blank lines are skipped; end of
//! input ends the session (exit 0). A line `{"prepare": true}`, sent while the robot
//! executes the answered action, plans ahead for the state it is predicted to leave
//! (`Session::prepare`), answered `{"prepared": true}` when done; unless `--no-plan-ahead`,
//! the server also does that by itself while it waits for each next line. With `--snap M`
//! (`Session::snapping`) objects observed within M of their predicted pose are taken at it
//! and each answer says how many (`"snapped": K`).

use crate::args::{options, PlannerArgs};
use anyhow::{anyhow, Context, Result};
use pushgrasp_core::Session;
use pushgrasp_json::JsonError;
use pushgrasp_physics::Rapier;
use serde_json::{Map, Value};
use std::io::{BufRead, Write};
use std::path::Path;
use std::sync::atomic::Ordering;

/// Keeps one planning session warm for a closed loop: reads JSON lines on stdin and
/// answers each with one JSON line on stdout.
///
/// The first line is `{"scene": SCENE}` (the scene document itself, or a path to its
/// file); each later line is `{"poses": [[x, y, theta], ...]}`, the observed state in the
/// scene's object order, with an optional `"ee": [x, y]`, where the end effector is, and in
/// an arm scene an optional `"joints": [q1, ...]`, where the arm is (by default where the
/// last answered action ends; an arm scene's answers carry the action's joint path). Each is answered like `next`:
/// `{"action": ..., "predicted_cost": ...}` or `{"action": null}`. A bad line is answered
/// `{"error": "...", "field": "..."}` and the session goes on. End of input: exit 0.
/// With `--snap M`, objects observed within M of where the last answer predicted them are
/// taken at that pose, and answers add `"snapped": K`.
#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    #[command(flatten)]
    planner: PlannerArgs,
    /// Do not plan ahead while waiting for the next line (by default the session expands
    /// the state its last answer predicts, on another thread, and stops when a line comes).
    #[arg(long)]
    no_plan_ahead: bool,
    /// An observation deadband: an object observed within M metres (its reference point and
    /// every vertex) of where the last answer predicted it is taken at the predicted pose, so that a world that did
    /// what was predicted up to noise finds the work planned ahead; each answer then also
    /// says `"snapped": K`, how many objects were. Default 0: never (answers as `next` on
    /// the observed state).
    #[arg(long, value_name = "M", value_parser = crate::args::non_negative)]
    snap: Option<f64>,
}

pub fn serve(a: ServeArgs) -> Result<u8> {
    let mut server = Server {
        options: options(&a.planner),
        session: None,
        plan_ahead: !a.no_plan_ahead,
        snap: a.snap.unwrap_or(0.0),
    };
    let stdin = std::io::stdin();
    let mut input = stdin.lock();
    let mut stdout = std::io::stdout().lock();
    let mut line = Vec::new();
    loop {
        line.clear();
        let read = server.while_preparing(|| input.read_until(b'\n', &mut line));
        if read.map_err(|e| anyhow!("cannot read: {e}")).context("<stdin>")? == 0 {
            return Ok(0);
        }
        let answer = match std::str::from_utf8(&line) {
            Ok(text) if text.trim().is_empty() => continue,
            Ok(text) => server.answer(text.trim_end()),
            Err(e) => error_line(&format!("not UTF-8 text (invalid byte at offset {})", e.valid_up_to()), None),
        };
        let written = stdout.write_all(answer.as_bytes()).and_then(|()| stdout.flush());
        match written {
            // Nobody is listening any more: the session is over.
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(0),
            Err(e) => return Err(anyhow!("cannot write: {e}")).context("<stdout>"),
            Ok(()) => {}
        }
    }
}

struct Server {
    options: pushgrasp_core::PlanOptions,
    session: Option<Session<Rapier>>,
    plan_ahead: bool,
    /// The observation deadband, metres (0: none).
    snap: f64,
}

impl Server {
    /// Runs `read` (waiting for the next line) while the session plans ahead on another
    /// thread for the state its last answer predicts (`Session::prepare`: the robot is
    /// executing that action meanwhile); the planning ahead stops when `read` returns, at
    /// its next node, so the next answer waits at most for one node's expansion. It changes
    /// no answer.
    fn while_preparing<T>(&mut self, read: impl FnOnce() -> T) -> T {
        let Some(session) = self.session.as_ref().filter(|_| self.plan_ahead) else { return read() };
        let stop = session.stopper();
        stop.store(false, Ordering::Relaxed);
        std::thread::scope(|scope| {
            let worker = scope.spawn(|| session.prepare());
            let got = read();
            stop.store(true, Ordering::Relaxed);
            // A panic while planning ahead loses only the time it saved.
            let _ = worker.join();
            got
        })
    }
}

/// A bad line's answer (with its newline).
fn error_line(message: &str, field: Option<&str>) -> String {
    pushgrasp_json::error_to_json(message, field)
}

fn json_error(e: &JsonError) -> String {
    error_line(&e.to_string(), e.field())
}

impl Server {
    /// The answer to one line (with its newline).
    fn answer(&mut self, text: &str) -> String {
        let line: Map<String, Value> = match pushgrasp_json::parse_value(text) {
            Ok(Value::Object(m)) => m,
            Ok(other) => {
                return error_line(
                    &format!("a line must be a JSON object {{\"scene\": ...}} or {{\"poses\": ...}}, found {other}"),
                    None,
                )
            }
            Err(e) => return json_error(&e),
        };
        if let Some(k) = line.keys().find(|k| !["scene", "poses", "ee", "joints", "prepare"].contains(&k.as_str())) {
            return error_line(
                &format!("{k}: unknown field (a line has \"scene\", \"poses\", \"ee\" and \"joints\", or \"prepare\")"),
                Some(k),
            );
        }
        if let Some(v) = line.get("prepare") {
            return self.prepare(&line, v);
        }
        // A whole line is checked before it changes anything.
        let scene = match line.get("scene").map(read_scene).transpose() {
            Ok(s) => s,
            Err(e) => return json_error(&e),
        };
        // As the commands that read a scene file warn (stdout is the answers' alone).
        if let Some(w) = scene.as_ref().and_then(crate::input::low_travel) {
            let _ = writeln!(std::io::stderr().lock(), "pushgrasp serve: warning: scene: {w}");
        }
        let poses = match line.get("poses").map(|v| pushgrasp_json::poses_from_value("poses", v)).transpose() {
            Ok(p) => p,
            Err(e) => return json_error(&e),
        };
        let ee = match line.get("ee").filter(|v| !v.is_null()).map(|v| pushgrasp_json::point_from_value("ee", v)) {
            Some(Err(e)) => return json_error(&e),
            Some(Ok(p)) => Some(p),
            None => None,
        };
        let joints =
            match line.get("joints").filter(|v| !v.is_null()).map(|v| pushgrasp_json::joints_from_value("joints", v)) {
                Some(Err(e)) => return json_error(&e),
                Some(Ok(q)) => Some(q),
                None => None,
            };
        let mut started = scene.map(|s| Session::new(s, self.options.clone(), Rapier::default()).snapping(self.snap));
        let Some(session) = started.as_mut().or(self.session.as_mut()) else {
            return error_line("no scene yet: the first line must be {\"scene\": SCENE}", Some("scene"));
        };
        // On an error the session is as it was (and a new one is not started).
        if let Err(e) = session.observe(poses.as_deref(), ee, joints.as_deref()) {
            return json_error(&JsonError::from(e));
        }
        let next = session.answer().ok();
        let snapped = (self.snap > 0.0).then(|| session.snapped());
        let answer = pushgrasp_json::answer_to_json(session.scene(), next.as_ref(), snapped);
        if started.is_some() {
            self.session = started;
        }
        answer
    }
}

impl Server {
    /// `{"prepare": true}`: plan ahead for the last answer's predicted state (answered
    /// `{"prepared": true}`, or false when there was nothing to prepare).
    fn prepare(&mut self, line: &Map<String, Value>, v: &Value) -> String {
        if line.len() > 1 {
            return error_line("prepare: a prepare line has nothing else", Some("prepare"));
        }
        if v != &Value::Bool(true) {
            return error_line(&format!("prepare: must be true, found {v}"), Some("prepare"));
        }
        let Some(session) = self.session.as_mut() else {
            return error_line("no scene yet: the first line must be {\"scene\": SCENE}", Some("scene"));
        };
        // Cleared: a planning ahead stopped by this very line must not stop this one.
        session.stopper().store(false, Ordering::Relaxed);
        format!("{{\"prepared\": {}}}\n", session.prepare())
    }
}

/// The scene of a line: the document, or a path to its file. An arm's URDF is read relative
/// to the scene file, or to the working directory for a document given inline.
fn read_scene(v: &Value) -> Result<pushgrasp_core::State, JsonError> {
    match v {
        Value::String(path) => {
            let bytes = std::fs::read(path).map_err(|e| JsonError::Invalid {
                field: "scene".into(),
                problem: format!("cannot read {path}: {e}"),
            })?;
            let dir = Path::new(path).parent().unwrap_or(Path::new("."));
            pushgrasp_json::read_scene_bytes_with_urdf(&bytes, |urdf| load_urdf(dir, urdf))
                .map_err(|e| e.within("scene"))
        }
        v => pushgrasp_json::scene_from_value_with_urdf(v, |urdf| load_urdf(Path::new("."), urdf))
            .map_err(|e| e.within("scene")),
    }
}

fn load_urdf(dir: &Path, urdf: &str) -> Result<String, String> {
    let path = dir.join(urdf);
    std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use crate::args::{options, PlannerArgs};
    use clap::Parser;
    use pushgrasp_json::{options_from_value, OptionsFor};
    use serde_json::json;

    #[derive(Parser)]
    struct Flags {
        #[command(flatten)]
        planner: PlannerArgs,
    }

    #[derive(Parser)]
    struct WithScene {
        scene: String,
        #[command(flatten)]
        planner: PlannerArgs,
    }

    /// `--refill-runners-up` takes its value only after `=`, so the bare flag before a
    /// scene (as `plan --refill-runners-up SCENE` was written before it took one) still
    /// leaves the scene positional.
    #[test]
    fn a_bare_refill_flag_leaves_the_scene_alone() {
        for args in [["x", "--refill-runners-up", "scene.json"], ["x", "scene.json", "--refill-runners-up"]] {
            let a = WithScene::try_parse_from(args).unwrap();
            assert_eq!((a.scene.as_str(), options(&a.planner).refill_runners_up), ("scene.json", Some(true)));
        }
        let a = WithScene::try_parse_from(["x", "--refill-runners-up=false", "scene.json"]).unwrap();
        assert_eq!(options(&a.planner).refill_runners_up, Some(false));
        assert_eq!(options(&WithScene::try_parse_from(["x", "s"]).unwrap().planner).refill_runners_up, None);
    }

    /// The Python package's options by name set what the command line's flags set.
    #[test]
    fn options_by_name_are_the_flags() {
        let cases = [
            (vec![], json!({})),
            (
                vec!["--horizon", "3", "--branching", "best-per-region"],
                json!({"horizon": 3, "branching": "best-per-region"}),
            ),
            (vec!["--grasp-only", "--serial", "--seed", "4"], json!({"grasp_only": true, "serial": true, "seed": 4})),
            (vec!["--branching", "paper"], json!({"branching": "paper"})),
            (vec!["--branching", "all"], json!({"branching": "all"})),
            (vec!["--rate-by", "time"], json!({"rate_by": "time"})),
            (vec!["--rate-by", "transit", "--horizon", "2"], json!({"rate_by": "transit", "horizon": 2})),
            (vec!["--low-level-only", "--runners-up", "0"], json!({"low_level_only": true, "runners_up": 0})),
            (vec!["--refill-runners-up"], json!({"refill_runners_up": true})),
            (vec!["--refill-runners-up=false"], json!({"refill_runners_up": false})),
            (vec!["--refill-runners-up", "--horizon", "2"], json!({"refill_runners_up": true, "horizon": 2})),
            (vec!["--per-misplaced", "0"], json!({"per_misplaced": 0.0})),
            (
                vec!["--push-search", "dense", "--directions", "8", "--reach-margin", "0.01", "--time-budget", "1.5"],
                json!({"push_search": "dense", "directions": 8, "reach_margin": 0.01, "time_budget": 1.5}),
            ),
        ];
        for (flags, named) in cases {
            let cli =
                options(&Flags::try_parse_from(std::iter::once("x").chain(flags.iter().copied())).unwrap().planner);
            let by_name = options_from_value(named.as_object().unwrap(), OptionsFor::Next).unwrap();
            assert_eq!(format!("{cli:?}"), format!("{by_name:?}"), "{flags:?}");
        }
    }
}

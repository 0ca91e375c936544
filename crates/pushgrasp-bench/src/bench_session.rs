//! `pushgrasp bench session`: a closed loop through a warm planning session (FORMATS.md
//! "Commands": `serve`, the Python `Planner`) against a fresh `next` per decision on the
//! same states, and the Python call's overhead over the Rust session.
//!
//! The scene is `gen --n 200 --regions 4` at H = 3, for both branchings. Each decision is
//! timed warm (the session, which has kept its memo and simulator) and fresh (a new
//! simulator and memo, as each `pushgrasp next` has; process start and JSON not counted),
//! one after the other on the same state and end-effector position, and the two answers
//! must be equal. Two worlds execute the actions: the planner's own physics (the observed
//! state is the predicted one, as when the plan's model is right) and a differently set
//! rapier (`physics/examples/closed_loop.rs`'s: other bar speed, step, iterations and
//! friction), where pushes end elsewhere than predicted. A third session also plans ahead
//! (`Session::prepare`) for the predicted state while the world executes the action (not
//! timed as a decision: a robot's action takes seconds); its decisions are timed too.
//! Without `--quick`, closed loops in MuJoCo through the Python `Planner` (when
//! `$PUSHGRASP_PYTHON` has `pushgrasp` and `mujoco`): warm, planning ahead, and planning
//! ahead with the 1 mm observation deadband (`snap`).

use anyhow::{ensure, Context, Result};
use pushgrasp_core::{decide, generate, Action, Branching, GenParams, PlanOptions, Session, Simulator, State};
use pushgrasp_physics::{PhysicsOptions, Rapier};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// One loop's decision times, seconds.
struct Loop {
    warm: Vec<f64>,
    fresh: Vec<f64>,
    /// Decisions of the session that planned ahead, and its planning ahead.
    prepared: Vec<f64>,
    preparing: Vec<f64>,
    pushes: usize,
}

/// `decisions` decisions of a closed loop in `world` (`None`: the planner's own physics).
fn closed_loop(scene: &State, opts: &PlanOptions, world: Option<&Rapier>, decisions: usize) -> Result<Loop> {
    let mut session = Session::new(scene.clone(), opts.clone(), Rapier::default());
    let mut ahead = Session::new(scene.clone(), opts.clone(), Rapier::default());
    let mut out = Loop { warm: Vec::new(), fresh: Vec::new(), prepared: Vec::new(), preparing: Vec::new(), pushes: 0 };
    for k in 0..decisions {
        let t0 = Instant::now();
        let decided = session.decide();
        out.warm.push(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        let decided_ahead = ahead.decide().ok().map(|(o, _)| (o.action, o.cost_after));
        out.prepared.push(t0.elapsed().as_secs_f64());
        let (state, ee) = (session.scene().clone(), session.ee());
        let t0 = Instant::now();
        let fresh = decide(&state, &ee, opts, &Rapier::default()).ok().map(|(o, _)| (o.action, o.cost_after));
        out.fresh.push(t0.elapsed().as_secs_f64());
        let Ok((outcome, _)) = decided else {
            ensure!(fresh.is_none(), "decision {k}: the session found no action, a fresh next did");
            break;
        };
        let same = |x: &Option<(Action, f64)>| {
            x.as_ref().is_some_and(|(a, c)| *a == outcome.action && c.to_bits() == outcome.cost_after.to_bits())
        };
        ensure!(same(&fresh), "decision {k}: the session and a fresh next disagree");
        ensure!(same(&decided_ahead), "decision {k}: the session that planned ahead and a fresh next disagree");
        let t0 = Instant::now();
        ahead.prepare();
        out.preparing.push(t0.elapsed().as_secs_f64());
        let poses = match (&outcome.action, world) {
            (Action::Push { start, direction, distance }, Some(w)) => {
                out.pushes += 1;
                w.push(&state, *start, *direction, *distance)
            }
            (Action::Push { .. }, None) => {
                out.pushes += 1;
                outcome.state
            }
            (Action::Grasp { .. }, _) => outcome.state,
        };
        session.update(&poses, None).with_context(|| format!("decision {k}: the world left an invalid state"))?;
        ahead.update(&poses, None)?;
    }
    Ok(out)
}

/// The Python package's overhead, from `crates/pushgrasp-py/bench/overhead.py` run by
/// `$PUSHGRASP_PYTHON` (default `python3`), which must import `pushgrasp`: its output
/// line, or why there is none.
fn python_overhead(scene_json: &str) -> String {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../crates/pushgrasp-py/bench/overhead.py");
    let scene_path = std::env::temp_dir().join(format!("pushgrasp-bench-session-{}.json", std::process::id()));
    if let Err(e) = std::fs::write(&scene_path, scene_json) {
        return format!("not measured (cannot write {}: {e})", scene_path.display());
    }
    let python = std::env::var("PUSHGRASP_PYTHON").unwrap_or_else(|_| "python3".into());
    let ran = std::process::Command::new(&python).arg(&script).arg(&scene_path).output();
    let _ = std::fs::remove_file(&scene_path);
    match ran {
        Ok(o) if o.status.success() => String::from_utf8_lossy(&o.stdout).trim().to_string(),
        Ok(o) => format!(
            "not measured ({python} {}: {})",
            script.display(),
            String::from_utf8_lossy(&o.stderr).lines().last().unwrap_or("failed")
        ),
        Err(e) => format!("not measured (cannot run {python}: {e})"),
    }
}

/// Closed loops in MuJoCo (`examples/mujoco_closed_loop.py`, run by `$PUSHGRASP_PYTHON`
/// with `mujoco` installed) on `gen --n 50 --regions 3 --seed 4` at H = 3: without planning
/// ahead, planning ahead, and planning ahead with a 1 mm snap; a Markdown table of the
/// decision times, or why there is none.
fn mujoco_rows() -> String {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/mujoco_closed_loop.py");
    let desc = match generate(&GenParams { n: 50, regions: 3, seed: 4, ..GenParams::default() }) {
        Ok(d) => d,
        Err(e) => return format!("not measured ({e})"),
    };
    let scene_path = std::env::temp_dir().join(format!("pushgrasp-bench-mujoco-{}.json", std::process::id()));
    if let Err(e) = std::fs::write(&scene_path, pushgrasp_json::scene_desc_to_json(&desc)) {
        return format!("not measured (cannot write {}: {e})", scene_path.display());
    }
    let python = std::env::var("PUSHGRASP_PYTHON").unwrap_or_else(|_| "python3".into());
    let mut md = String::from(
        "| session | actions (grasps, pushes) | solved | median decision (ms) | after a grasp | after a push | objects snapped |\n\
         |---|---|---|---:|---:|---:|---:|\n",
    );
    let variants: [(&str, &[&str]); 3] = [
        ("warm", &[]),
        ("warm, planning ahead", &["--plan-ahead"]),
        ("warm, planning ahead, snap 1 mm", &["--plan-ahead", "--snap", "0.001"]),
    ];
    for (name, flags) in variants {
        eprintln!("bench session: MuJoCo, {name}");
        let ran = std::process::Command::new(&python)
            .arg(&script)
            .arg(&scene_path)
            .args(["--horizon", "3"])
            .args(flags)
            .output();
        let summary = match ran {
            Ok(o) if o.status.code().is_some_and(|c| c <= 1) => {
                let text = String::from_utf8_lossy(&o.stdout).to_string();
                text.lines().last().and_then(|l| serde_json::from_str::<serde_json::Value>(l).ok())
            }
            _ => None,
        };
        let Some(v) = summary else {
            let _ = std::fs::remove_file(&scene_path);
            return format!(
                "not measured ({python} {} did not run; it needs `pip install . mujoco`)",
                script.display()
            );
        };
        let f = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
        let _ = writeln!(
            md,
            "| {name} | {} ({}, {}) | {} | {:.0} | {:.1} | {:.0} | {} |",
            v["actions"],
            v["grasps"],
            v["pushes"],
            v["solved"],
            f("median_planning_ms"),
            f("median_planning_ms_after_grasps"),
            f("median_planning_ms_after_pushes"),
            v["snapped"]
        );
    }
    let _ = std::fs::remove_file(&scene_path);
    md
}

fn median_ms(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2] * 1e3,
        n => (v[n / 2 - 1] + v[n / 2]) / 2.0 * 1e3,
    }
}

pub fn session(out: &Path, quick: bool) -> Result<String> {
    let (n, decisions) = if quick { (40, 4) } else { (200, 12) };
    let desc = generate(&GenParams { n, regions: 4, ..GenParams::default() })?;
    let scene = State::new(&desc)?;
    let other = Rapier::new(PhysicsOptions::another_engine());
    let mut md = format!(
        "Closed loop on `gen --n {n} --regions 4`, H = 3, {decisions} decisions: each decision warm (the session) \
         and fresh (new simulator and memo) on the same state, answers equal.\n\n\
         | branching | world | pushes | median decision, warm (ms) | median decision, fresh (ms) | fresh / warm | median decision, warm and planned ahead (ms) | fresh / that | median planning ahead (ms) |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|\n"
    );
    let mut csv = String::from("branching,world,decision,warm_ms,fresh_ms,planned_ahead_ms,planning_ahead_ms\n");
    for (bname, branching) in [("best per region", Branching::BestPerRegion), ("all", Branching::All)] {
        let opts = PlanOptions { horizon: 3, branching, ..PlanOptions::default() };
        for (wname, world) in [("the planner's physics", None), ("another rapier", Some(&other))] {
            eprintln!("bench session: {bname}, {wname}");
            let l = closed_loop(&scene, &opts, world, decisions)?;
            let (w, f, p) = (median_ms(&l.warm), median_ms(&l.fresh), median_ms(&l.prepared));
            let _ = writeln!(
                md,
                "| {bname} | {wname} | {} | {w:.0} | {f:.0} | {:.2}x | {p:.1} | {:.1}x | {:.0} |",
                l.pushes,
                f / w,
                f / p,
                median_ms(&l.preparing)
            );
            for k in 0..l.warm.len() {
                let ms = |v: &[f64]| v.get(k).map_or(f64::NAN, |x| x * 1e3);
                let _ = writeln!(
                    csv,
                    "{bname},{wname},{k},{:.3},{:.3},{:.3},{:.3}",
                    ms(&l.warm),
                    ms(&l.fresh),
                    ms(&l.prepared),
                    ms(&l.preparing)
                );
            }
        }
    }
    std::fs::create_dir_all(out)?;
    let py = python_overhead(&pushgrasp_json::scene_desc_to_json(&desc));
    let _ = writeln!(md, "\nPython `Planner.next` at N = {n} (perf_counter against the session's own time): {py}");
    if !quick {
        let _ = writeln!(
            md,
            "\nClosed loops in MuJoCo (`examples/mujoco_closed_loop.py`, 5 cm boxes, a mocap bar, suction as a \
             teleport) on `gen --n 50 --regions 3 --seed 4`, H = 3, through the Python `Planner`; each loop \
             its own states (snapping changes what is planned on):\n\n{}",
            mujoco_rows()
        );
    }
    std::fs::write(out.join("session.csv"), &csv)?;
    std::fs::write(out.join("session.md"), &md)?;
    Ok(md)
}

//! `pushgrasp run SCENE --world 3d [--plan PLAN] [planner options] [--out LOG]` (FORMATS.md
//! "Commands"): executes in the 3D world (crates/pushgrasp-world3d), open loop with a plan,
//! closed loop without, prints one JSON summary line and writes the trajectory LOG
//! (docs/FORMATS.md, "Run log").

use crate::args::{options, PlannerArgs};
use crate::input::{label, read_input, read_scene};
use anyhow::{anyhow, Context, Result};
use clap::ValueEnum;
use pushgrasp_core::{math::Pose, Action, Plan, PlanOptions, Session, State};
use pushgrasp_physics::Rapier;
use pushgrasp_world3d::{closed_loop_watched, open_loop_watched, Ending, Frame, Summary, World, WorldOptions};
use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by the first Ctrl-C: the run ends after the step under way and still writes its
/// summary and LOG; a second Ctrl-C quits at once.
static STOP: AtomicBool = AtomicBool::new(false);

fn stop_on_ctrl_c(quiet: bool) {
    let handler = move || {
        if STOP.swap(true, Ordering::SeqCst) {
            eprintln!("pushgrasp run: interrupted twice: quit without a summary or LOG");
            std::process::exit(130);
        }
        if !quiet {
            eprintln!("pushgrasp run: Ctrl-C: stopping after this step (Ctrl-C again quits at once)");
        }
    };
    // Without a handler (one already set) Ctrl-C kills the run as before.
    let _ = ctrlc::set_handler(handler);
}

/// Executes a scene in the project's 3D world (rapier3d: the table, prisms of the objects' heights, the
/// arm's links, the suction cup and the bar) and prints one JSON summary line:
/// `{"solved", "actions", "grasps", "pushes", "duration", "transit", "final_cost", "lost",
/// "knocked"}`.
///
/// With --plan, the plan's actions open loop (along its joint paths on an arm). Without,
/// closed loop: the planner is asked for the next action from the poses the 3D world shows
/// after each one. Lost objects (off the table, tipped over, out of reach) and knocked ones
/// (touched by the arm outside an action) are counted, and named on stderr.
///
/// Exit code 0 when the final state is sorted with nothing lost, 1 when not, 2 when the
/// scene or plan is invalid (nothing written).
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The scene (pushgrasp-scene/1); `-` reads standard input.
    #[arg(value_name = "SCENE")]
    scene: PathBuf,
    /// The world to execute in: `3d`, the project's rapier3d world (table, object prisms,
    /// the arm's links, cup and bar; crates/pushgrasp-world3d), the only one and the default.
    #[arg(long, value_enum, default_value_t = WorldArg::ThreeD)]
    world: WorldArg,
    /// A plan for the scene (pushgrasp-plan/1) to execute open loop.
    #[arg(long, value_name = "PLAN")]
    plan: Option<PathBuf>,
    #[command(flatten)]
    planner: PlannerArgs,
    /// Closed loop: stop after this many actions.
    #[arg(long, value_name = "K", default_value_t = PlanOptions::default().max_actions)]
    max_actions: usize,
    /// Write the trajectory here: one JSON line per 0.05 s of simulated time.
    #[arg(long, value_name = "LOG")]
    out: Option<PathBuf>,
    /// Say nothing on stderr but errors.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum WorldArg {
    #[value(name = "3d")]
    ThreeD,
}

/// A plan's arm steps must join up: each starts where the last ended (FORMATS.md), else
/// the arm would jump.
fn check_joins(plan: &Plan) -> Result<()> {
    let mut last: Option<&[f64]> = None;
    for (k, s) in plan.steps.iter().enumerate() {
        let Some(m) = &s.motion else { continue };
        let first = &m.waypoints[0].1;
        if let Some(l) = last {
            if let Some((j, (a, b))) = l.iter().zip(first).enumerate().find(|(_, (a, b))| (*a - *b).abs() > 1e-6) {
                return Err(anyhow!(
                    "steps[{k}].joints[0][{}]: {b} does not continue from the last step's end ({a})",
                    j + 1
                ));
            }
        }
        last = Some(m.end());
    }
    Ok(())
}

pub fn run(a: RunArgs) -> Result<u8> {
    let WorldArg::ThreeD = a.world;
    // First: a Ctrl-C at any time ends the run at its next step boundary, 0 steps if early.
    stop_on_ctrl_c(a.quiet);
    let scene = read_scene(&a.scene, a.planner.strict)?;
    let plan = match &a.plan {
        Some(p) => {
            let bytes = read_input(p)?;
            let plan = pushgrasp_json::parse_plan_bytes(&scene, &bytes).with_context(|| label(p))?;
            check_joins(&plan).with_context(|| label(p))?;
            Some(plan)
        }
        None => None,
    };
    let log = match a.out.as_deref() {
        Some(p) if p.as_os_str() == "-" => {
            return Err(anyhow!("--out: standard output holds the summary line; the log needs a file"))
        }
        Some(p) => Some(open_log(p)?),
        None => None,
    };
    let mut world =
        World::new(&scene, &WorldOptions::default()).map_err(|e| anyhow!("{e}")).with_context(|| label(&a.scene))?;
    world.record_frames(log.is_some());
    let opts = PlanOptions { max_actions: a.max_actions, ..options(&a.planner) };
    let mut progress = |action: &Action, s: &Summary| {
        if !a.quiet {
            progress_line(&scene, action, s);
        }
    };
    let summary = match &plan {
        Some(plan) => open_loop_watched(&mut world, &scene, plan, &opts.motion, &STOP, &mut progress),
        None => {
            // The 3D world's margins unless --reach-margin is given (then that alone).
            let (reach_margin, reach_margin_per_metre) = match a.planner.reach_margin {
                Some(m) => (m, 0.0),
                None => {
                    (pushgrasp_world3d::CLOSED_LOOP_REACH_MARGIN, pushgrasp_world3d::CLOSED_LOOP_REACH_MARGIN_PER_METRE)
                }
            };
            let opts = PlanOptions { reach_margin, reach_margin_per_metre, ..opts };
            let mut session = Session::new(scene.clone(), opts, Rapier::default());
            closed_loop_watched(&mut world, &mut session, a.max_actions, &STOP, &mut progress)
        }
    };
    if let Some((path, file)) = log {
        write_log(&path, file, &scene, &world.take_frames())?;
    }
    if !a.quiet {
        tell(&scene, &summary, plan.as_ref());
    }
    let line = summary_line(&summary);
    let mut stdout = std::io::stdout().lock();
    match writeln!(stdout, "{line}").and_then(|()| stdout.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            return Err(anyhow!("cannot write: {e}")).context("<stdout>")
        }
        _ => {}
    }
    Ok(if summary.solved { 0 } else { 1 })
}

/// FORMATS.md's summary line.
pub(crate) fn summary_line(s: &Summary) -> Value {
    json!({
        "solved": s.solved,
        "actions": s.actions,
        "grasps": s.grasps,
        "pushes": s.pushes,
        "duration": s.duration,
        "transit": s.transit,
        "final_cost": s.final_cost,
        "lost": s.lost.len(),
        "knocked": s.knocked.len(),
    })
}

/// One line on stderr per executed action: a 3D run takes minutes, and a user (or a test
/// waiting to send Ctrl-C) sees it is under way.
fn progress_line(scene: &State, action: &Action, s: &Summary) {
    let what = match action {
        Action::Grasp { object, .. } => format!("grasp {}", scene.objects()[*object].id),
        Action::Push { distance, .. } => format!("push {distance:.3} m"),
    };
    let _ = writeln!(
        std::io::stderr().lock(),
        "pushgrasp run: action {}: {what}, {:.1} s of arm motion",
        s.actions,
        s.duration
    );
}

/// Says on stderr why the run stopped and names every lost and knocked object.
fn tell(scene: &State, s: &Summary, plan: Option<&Plan>) {
    let mut err = std::io::stderr().lock();
    let id = |i: usize| scene.objects()[i].id.as_str();
    let why = match &s.ending {
        Ending::Done if s.solved => "sorted".to_string(),
        Ending::Done => "done, not sorted".to_string(),
        Ending::Stuck(r) => format!("stuck: {r}"),
        Ending::OutOfActions => "out of actions".to_string(),
        Ending::Lost => "stopped: objects lost".to_string(),
        Ending::InvalidState(e) => format!("stopped: the observed state is no valid scene state: {e}"),
        Ending::NoMotion(e) => format!("stopped: no joint path for the next action: {e}"),
        Ending::Interrupted => "interrupted (Ctrl-C)".to_string(),
    };
    // If stderr is gone there is nobody to tell.
    let _ = writeln!(
        err,
        "pushgrasp run: {why}; {} actions, {:.1} s of arm motion, J = {:.4}",
        s.actions, s.duration, s.final_cost
    );
    for (i, loss) in &s.lost {
        let _ = writeln!(err, "pushgrasp run: lost: object {} ({})", id(*i), loss.name());
    }
    for (i, link) in s.knocked.iter().zip(&s.knocked_by_link) {
        let by = if *link { "an arm link" } else { "the travelling tool or the object it carried" };
        let _ = writeln!(err, "pushgrasp run: knocked: object {} (touched by {by} outside an action)", id(*i));
    }
    if s.separations > 0 {
        let _ = writeln!(
            err,
            "pushgrasp run: {} observed states had contact overlaps (at most {:.1} mm) separated before planning",
            s.separations,
            s.deepest_separated * 1e3
        );
    }
    if s.missed_grasps > 0 {
        let _ = writeln!(err, "pushgrasp run: {} grasps found no object under the cup", s.missed_grasps);
    }
    let mut e = moved_errors(scene, s, plan);
    if !e.is_empty() {
        e.sort_by(f64::total_cmp);
        let q = |f: f64| e[((e.len() - 1) as f64 * f).round() as usize] * 1e3;
        let _ = writeln!(
            err,
            "pushgrasp run: {} pushes moved {} objects; their position error against the 2D prediction: median {:.1} mm, 90th percentile {:.1} mm, max {:.1} mm",
            s.pushes,
            e.len(),
            q(0.5),
            q(0.9),
            q(1.0)
        );
    }
}

/// The position errors (m) of the objects each push moved (by more than 1 mm in the
/// prediction or in the world), the world's outcome against the 2D prediction, as `bench
/// execute` measures them. Open loop (`plan`) the prediction is the plan's state, so
/// earlier steps' drift is included, and "moved in the prediction" is against the plan's
/// state before the push.
fn moved_errors(scene: &State, s: &Summary, plan: Option<&Plan>) -> Vec<f64> {
    let planned_before: Vec<Vec<Pose>> = match plan {
        Some(p) => (0..p.steps.len())
            .filter(|&k| matches!(p.steps[k].action, Action::Push { .. }))
            .map(|k| if k == 0 { scene.poses().to_vec() } else { p.steps[k - 1].state.clone() })
            .collect(),
        None => s.push_records.iter().map(|r| r.before.clone()).collect(),
    };
    let mut e = Vec::new();
    for (r, pb) in s.push_records.iter().zip(&planned_before) {
        for (((a, q), b), c) in r.after.iter().zip(&r.predicted).zip(&r.before).zip(pb) {
            if (a.point() - b.point()).norm() > 1e-3 || (q.point() - c.point()).norm() > 1e-3 {
                e.push((a.point() - q.point()).norm());
            }
        }
    }
    e
}

/// Opens LOG for writing, without emptying it yet: an unwritable path is found before the run.
fn open_log(path: &Path) -> Result<(PathBuf, std::fs::File)> {
    std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map(|f| (path.to_path_buf(), f))
        .map_err(|e| anyhow!("cannot write: {e}"))
        .with_context(|| label(path))
}

/// One frame as a JSON line (no number written `-0.0`, as in plans).
fn frame_line(scene: &State, f: &Frame) -> String {
    let z = |v: f64| v + 0.0;
    let objects: Vec<Vec<f64>> = f.objects.iter().map(|o| o.iter().map(|&v| z(v)).collect()).collect();
    let v = json!({
        "t": f.t,
        "objects": objects,
        "joints": f.joints.as_ref().map(|q| q.iter().map(|&v| z(v)).collect::<Vec<f64>>()),
        "tool": f.tool.map(z),
        "held": f.held.map(|i| scene.objects()[i].id.clone()),
    });
    v.to_string()
}

fn write_log(path: &Path, mut file: std::fs::File, scene: &State, frames: &[Frame]) -> Result<()> {
    let mut text = String::with_capacity(frames.len() * 64 * (scene.objects().len() + 2));
    for f in frames {
        text.push_str(&frame_line(scene, f));
        text.push('\n');
    }
    let regular = file.metadata().is_ok_and(|m| m.is_file());
    let written = if regular { file.set_len(0) } else { Ok(()) }
        .and_then(|()| file.write_all(text.as_bytes()))
        .and_then(|()| file.flush());
    written.map_err(|e| anyhow!("cannot write: {e}")).with_context(|| label(path))
}

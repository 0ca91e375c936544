//! Command-line parsing and the commands. Every failure is reported as
//! `pushgrasp: <file>: <message>` on stderr with exit code 2 and nothing on stdout
//! (FORMATS.md "Exit codes"); usage errors are clap's (also exit code 2).

use crate::args::{finite, options, whole, PlannerArgs};
use crate::input::{is_stdin, label, read_input, read_scene};
use crate::render;
use crate::talk::{stop_on_ctrl_c, summary, Progress};
use anyhow::{anyhow, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use pushgrasp_core::{ArmModel, ArmRegions, Control, GenError, GenParams, Labels, PlanOptions, Shapes, State, Step};
use pushgrasp_physics::Rapier;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const EXIT_SOLVED: u8 = 0;
const EXIT_NOT_SOLVED: u8 = 1;
const EXIT_INVALID: u8 = 2;

#[derive(Debug, Parser)]
#[command(
    name = "pushgrasp",
    version,
    about = "Sorts objects on a table into target regions with grasps and pushes (Pan and Hauser).",
    after_help = "Exit codes: 0 plan written and solved (or `next` answered); 1 plan written but not \
solved within the limits; 2 invalid or infeasible input (nothing on stdout, the reason on stderr).\n\
File formats: pushgrasp-scene/1 and pushgrasp-plan/1 (FORMATS.md). SCENE may be `-` for stdin."
)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    Plan(PlanArgs),
    Next(NextArgs),
    Gen(GenArgs),
    Render(RenderArgs),
    Demo(DemoArgs),
    Bench(crate::bench_cmd::BenchArgs),
    Replay(crate::replay_cmd::ReplayArgs),
    Serve(crate::serve::ServeArgs),
    /// Runs the planner fuzzer: random valid scenes through `plan`, every plan checked.
    Fuzz(crate::fuzz::FuzzArgs),
    Run(crate::run::RunArgs),
    Export(crate::export::ExportArgs),
}

/// Plans and simulates the embedded default scene (30 cubes, 2 categories, 2 regions, a
/// TX90 arm) with and without pushes, writes the plans and pictures to a folder and prints
/// a summary.
#[derive(Debug, clap::Args)]
struct DemoArgs {
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "demo-out")]
    out: PathBuf,
}

/// Plans and simulates until the scene is sorted or out of actions, and writes the plan.
///
/// Each step takes the best of the exact greedy grasps and pushes (overall and per
/// region) by cost reduction per unit of end-effector transit; pushes are played in
/// rapier2d physics, and the plan's states are what physics did.
///
/// Exit code 0 when the plan solves the scene, 1 when it does not (the plan is still
/// written), 2 when the scene is invalid or infeasible. On Ctrl-C the plan stops after the
/// step under way and the partial plan is written (status `interrupted`, exit code 1).
#[derive(Debug, clap::Args)]
struct PlanArgs {
    /// The scene (pushgrasp-scene/1); `-` reads standard input.
    #[arg(value_name = "SCENE")]
    scene: PathBuf,
    /// Write the plan (pushgrasp-plan/1) here instead of standard output (`-`: stdout).
    #[arg(long, value_name = "PLAN")]
    out: Option<PathBuf>,
    #[command(flatten)]
    planner: PlannerArgs,
    /// Stop after this many actions.
    #[arg(long, value_name = "K", default_value_t = PlanOptions::default().max_actions, value_parser = whole::<usize>)]
    max_actions: usize,
    /// Write 0 for every planning time, so that the same input gives the same bytes.
    #[arg(long)]
    no_timings: bool,
    /// Say nothing on stderr but errors: no progress bar, no summary line.
    #[arg(long, short)]
    quiet: bool,
}

/// Prints the single next action for the scene's state as given, as one JSON object:
/// `{"action": ..., "predicted_cost": ...}`, or `{"action": null}` when there is none.
///
/// The closed-loop entry point: execute the action, observe the new poses, write them into
/// the scene and ask again.
///
#[derive(Debug, clap::Args)]
struct NextArgs {
    /// The scene (pushgrasp-scene/1); `-` reads standard input.
    #[arg(value_name = "SCENE")]
    scene: PathBuf,
    #[command(flatten)]
    planner: PlannerArgs,
    /// Where the end effector is (default: the scene's `robot.home`), as `serve` and the
    /// Python `Planner` take it.
    #[arg(long, value_name = "X,Y", value_parser = point, allow_hyphen_values = true)]
    ee: Option<pushgrasp_core::math::Point>,
    /// In an arm scene, where the arm is, in radians (default: the arm at `robot.home`, at
    /// `transit_z`): the answer's `joints` path starts there, and without `--ee` the end
    /// effector is the tool tip's position (with it, the two must agree within 1 cm).
    #[arg(long, value_name = "Q1,...,Q6", value_parser = angles, allow_hyphen_values = true)]
    joints: Option<Angles>,
}

/// `--joints`' angles: one value to clap (a bare `Vec<f64>` would be many).
#[derive(Clone, Debug)]
struct Angles(Vec<f64>);

/// Writes a seeded scene like the paper's experiments (the same parameters always give the
/// same scene).
#[derive(Debug, clap::Args)]
struct GenArgs {
    /// Number of objects N.
    #[arg(long, value_name = "N", default_value_t = GenParams::default().n, value_parser = whole::<usize>)]
    n: usize,
    /// Number of target regions T (1 to 4).
    #[arg(long, value_name = "T", default_value_t = GenParams::default().regions, value_parser = whole::<usize>)]
    regions: usize,
    /// Labelling: one category, one per object, or two (80/20 capacities).
    #[arg(long, value_enum, default_value_t = LabelsArg::from(GenParams::default().labels))]
    labels: LabelsArg,
    /// Object shapes.
    #[arg(long, value_enum, default_value_t = ShapesArg::from(GenParams::default().shapes))]
    shapes: ShapesArg,
    /// Object size in metres.
    #[arg(long, value_name = "S", default_value_t = GenParams::default().size, value_parser = finite)]
    size: f64,
    /// Object height in metres (default: the size, so cubes are cubes).
    #[arg(long, value_name = "H", value_parser = finite)]
    height: Option<f64>,
    /// Clustering: 0 spread over the work area, 1 packed tightly.
    #[arg(long, value_name = "X", default_value_t = GenParams::default().cluster, value_parser = finite)]
    cluster: f64,
    /// Seed.
    #[arg(long, value_name = "S", default_value_t = GenParams::default().seed, value_parser = whole::<u64>)]
    seed: u64,
    /// Lay the scene out for a real arm instead of the 2 m annulus (work area and regions on
    /// the arm's site, found in its maps: see the README, "Generated scenes").
    #[arg(long, value_enum, conflicts_with = "arm_urdf")]
    arm: Option<ArmArg>,
    /// Lay the scene out for the arm of this URDF (with --tip) on its site, found in its
    /// reachability maps, as with --arm. The scene names the URDF relative to --out's
    /// directory (to the working directory without --out), so that it reloads.
    #[arg(long, value_name = "URDF", requires = "tip")]
    arm_urdf: Option<PathBuf>,
    /// The URDF's link at the end of the arm (the flange; the tool extends along its z axis).
    #[arg(long, value_name = "LINK", requires = "arm_urdf")]
    tip: Option<String>,
    /// On an arm, where the regions stand: spread round the base (the most room), or side
    /// by side beyond one work area, as on the paper's table (an object in front of the
    /// wrong region has its own beside it, not across the base) [default: spread]
    #[arg(long, value_enum)]
    arm_regions: Option<ArmRegionsArg>,
    /// Write the scene here instead of standard output.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum ArmArg {
    /// The built-in Staubli TX90.
    Tx90,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum ArmRegionsArg {
    /// Spread evenly round the base (T = 2: on either side of it).
    Spread,
    /// Side by side about the site's middle, each at most 120 degrees wide.
    SideBySide,
}

impl From<ArmRegionsArg> for ArmRegions {
    fn from(r: ArmRegionsArg) -> Self {
        match r {
            ArmRegionsArg::Spread => ArmRegions::Spread,
            ArmRegionsArg::SideBySide => ArmRegions::SideBySide,
        }
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum LabelsArg {
    Unlabelled,
    Labelled,
    Mixed,
}

impl From<Labels> for LabelsArg {
    fn from(l: Labels) -> Self {
        match l {
            Labels::Unlabelled => LabelsArg::Unlabelled,
            Labels::Labelled => LabelsArg::Labelled,
            Labels::Mixed => LabelsArg::Mixed,
        }
    }
}

impl From<LabelsArg> for Labels {
    fn from(l: LabelsArg) -> Self {
        match l {
            LabelsArg::Unlabelled => Labels::Unlabelled,
            LabelsArg::Labelled => Labels::Labelled,
            LabelsArg::Mixed => Labels::Mixed,
        }
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum ShapesArg {
    Cubes,
    Mixed,
}

impl From<Shapes> for ShapesArg {
    fn from(s: Shapes) -> Self {
        match s {
            Shapes::Cubes => ShapesArg::Cubes,
            Shapes::Mixed => ShapesArg::Mixed,
        }
    }
}

impl From<ShapesArg> for Shapes {
    fn from(s: ShapesArg) -> Self {
        match s {
            ShapesArg::Cubes => Shapes::Cubes,
            ShapesArg::Mixed => Shapes::Mixed,
        }
    }
}

/// Draws a scene and, with --plan, the end effector's path and the final state.
#[derive(Debug, clap::Args)]
struct RenderArgs {
    /// The scene (pushgrasp-scene/1); `-` reads standard input.
    #[arg(value_name = "SCENE")]
    scene: PathBuf,
    /// A plan for the scene (pushgrasp-plan/1).
    #[arg(long, value_name = "PLAN")]
    plan: Option<PathBuf>,
    /// The picture: FILE.svg or FILE.png. Required, unless --gif is given.
    #[arg(long, value_name = "FILE", required_unless_present = "gif")]
    out: Option<PathBuf>,
    /// Also draw one picture per step into this directory (needs --plan), as --out's
    /// format (PNG without --out).
    #[arg(long, value_name = "DIR", requires = "plan")]
    steps: Option<PathBuf>,
    /// Also write an animated GIF of the plan, a frame per step (needs --plan).
    #[arg(long, value_name = "FILE.gif", requires = "plan")]
    gif: Option<PathBuf>,
}

// Every numeric option is checked here, before anything is built: clap then names the
// flag and exits with code 2 (a negative or NaN budget once silently meant "no budget").

/// `X,Y`: two finite numbers.
fn point(s: &str) -> Result<pushgrasp_core::math::Point, String> {
    let xy: Vec<&str> = s.split(',').collect();
    let [x, y] = xy[..] else { return Err("needs two numbers X,Y".into()) };
    let num = |v: &str| match v.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v.abs() <= pushgrasp_core::MAX_COORD => Ok(v),
        Ok(v) => Err(format!("{v} is not a finite number within 1e4 m")),
        Err(e) => Err(format!("{v:?}: {e}")),
    };
    Ok(pushgrasp_core::math::Point::new(num(x)?, num(y)?))
}

/// `Q1,...,Qn`: finite numbers (their count and limits are the scene's arm's).
fn angles(s: &str) -> Result<Angles, String> {
    s.split(',')
        .enumerate()
        .map(|(k, v)| match v.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(v) => Err(format!("joints[{k}]: {v} is not a finite number")),
            Err(e) => Err(format!("joints[{k}]: {v:?}: {e}")),
        })
        .collect::<Result<Vec<f64>, String>>()
        .map(Angles)
}

/// The command line (clap exits with code 2 on a usage error).
pub fn parse() -> Args {
    Args::parse()
}

/// Runs the command; a failure is printed as `pushgrasp: <file>: <message>`, exit code 2.
pub fn run(args: Args) -> ExitCode {
    let result = match args.command {
        Command::Plan(a) => plan(a),
        Command::Next(a) => next(a),
        Command::Gen(a) => gen(a),
        Command::Render(a) => render_cmd(a),
        Command::Demo(a) => crate::demo::run(&a.out).map(|s| {
            print!("{s}");
            EXIT_SOLVED
        }),
        Command::Bench(a) => crate::bench_cmd::run(a),
        Command::Replay(a) => crate::replay_cmd::run(a),
        Command::Serve(a) => crate::serve::serve(a),
        Command::Fuzz(a) => crate::fuzz::fuzz(a),
        Command::Run(a) => crate::run::run(a),
        Command::Export(a) => crate::export::run(a),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            // If stderr is gone too there is nobody left to tell.
            let _ = writeln!(std::io::stderr().lock(), "pushgrasp: {e:#}");
            ExitCode::from(EXIT_INVALID)
        }
    }
}

/// Writes `text` to `out`, or to standard output (also for `-`). A closed pipe is not an error.
fn write_output(out: Option<&Path>, text: &str) -> Result<()> {
    match out.filter(|p| !is_stdin(p)) {
        Some(path) => std::fs::write(path, text).map_err(|e| anyhow!("cannot write: {e}")).with_context(|| label(path)),
        None => {
            let mut stdout = std::io::stdout().lock();
            match stdout.write_all(text.as_bytes()).and_then(|()| stdout.flush()) {
                Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
                    Err(anyhow!("cannot write: {e}")).context("<stdout>")
                }
                _ => Ok(()),
            }
        }
    }
}

/// Where a plan goes: standard output, or a file opened (and so checked) before planning.
enum Sink {
    Stdout,
    File(PathBuf, std::fs::File),
}

impl Sink {
    /// Opens `out` for writing without truncating it yet (`None` or `-`: standard output).
    fn open(out: Option<&Path>) -> Result<Sink> {
        match out.filter(|p| !is_stdin(p)) {
            None => Ok(Sink::Stdout),
            Some(path) => std::fs::OpenOptions::new()
                .write(true)
                .create(true)
                .truncate(false)
                .open(path)
                .map(|f| Sink::File(path.to_path_buf(), f))
                .map_err(|e| anyhow!("cannot write: {e}"))
                .with_context(|| label(path)),
        }
    }

    fn write(self, text: &str) -> Result<()> {
        match self {
            Sink::Stdout => write_output(None, text),
            Sink::File(path, mut file) => {
                // A regular file is emptied first; a device or pipe (/dev/null) cannot be.
                let regular = file.metadata().is_ok_and(|m| m.is_file());
                let written = if regular { file.set_len(0) } else { Ok(()) }
                    .and_then(|()| file.write_all(text.as_bytes()))
                    .and_then(|()| file.flush());
                written.map_err(|e| anyhow!("cannot write: {e}")).with_context(|| label(&path))
            }
        }
    }
}

/// A seed is accepted (FORMATS.md names `--seed`) but seeds nothing: say so, not silently.
fn seed_note(p: &PlannerArgs) {
    if let Some(seed) = p.seed {
        eprintln!(
            "pushgrasp: note: --seed {seed} changes nothing: the planner makes no random choice, every seed gives the same plan"
        );
    }
}

fn plan(a: PlanArgs) -> Result<u8> {
    let scene = read_scene(&a.scene, a.planner.strict)?;
    if !a.quiet {
        seed_note(&a.planner);
    }
    let opts = PlanOptions { max_actions: a.max_actions, record_time: !a.no_timings, ..options(&a.planner) };
    let t0 = std::time::Instant::now();
    let progress = Progress::new(pushgrasp_core::cost(&scene), a.quiet);
    let stop = stop_on_ctrl_c(&progress);
    // An unwritable --out is found before the work, not after it.
    let sink = Sink::open(a.out.as_deref())?;
    let on_step = |step: &Step| progress.step(step);
    let control = Control { on_step: Some(&on_step), stop };
    let plan = pushgrasp_core::plan_with(&scene, &opts, &Rapier::default(), control);
    progress.finish();
    let seconds = t0.elapsed().as_secs_f64();
    sink.write(&pushgrasp_json::plan_to_json(&scene, &plan))?;
    if !a.quiet {
        // If stderr is gone there is nobody to tell.
        let _ = writeln!(std::io::stderr().lock(), "pushgrasp plan {}: {}", label(&a.scene), summary(&plan, seconds));
    }
    Ok(if plan.solved() { EXIT_SOLVED } else { EXIT_NOT_SOLVED })
}

fn next(a: NextArgs) -> Result<u8> {
    let scene = read_scene(&a.scene, a.planner.strict)?;
    seed_note(&a.planner);
    // A fresh session's first answer: `serve`'s and the Python `Planner`'s, byte for byte.
    let mut session = pushgrasp_core::Session::new(scene, options(&a.planner), Rapier::default());
    if let Err(e) = session.observe(None, a.ee, a.joints.as_ref().map(|q| &q.0[..])) {
        // The flags' names: `--joints[2]: ...`, `--ee: ...`.
        return Err(anyhow!("--{e}"));
    }
    let answer = session.answer().ok();
    write_output(None, &pushgrasp_json::answer_to_json(session.scene(), answer.as_ref(), None))?;
    Ok(EXIT_SOLVED)
}

fn gen(a: GenArgs) -> Result<u8> {
    if a.arm_regions.is_some() && a.arm.is_none() && a.arm_urdf.is_none() {
        return Err(anyhow!("--arm-regions: places an arm's regions; give --arm or --arm-urdf")).context("gen");
    }
    let params = GenParams {
        n: a.n,
        regions: a.regions,
        labels: a.labels.into(),
        shapes: a.shapes.into(),
        size: a.size,
        height: a.height,
        cluster: a.cluster,
        seed: a.seed,
        arm_regions: a.arm_regions.map_or(ArmRegions::Spread, ArmRegions::from),
    };
    let desc = match (a.arm, &a.arm_urdf) {
        (Some(ArmArg::Tx90), _) => pushgrasp_core::generate_tx90(&params),
        (None, Some(urdf)) => {
            let tip = a.tip.clone().unwrap_or_default();
            let source = urdf_from(a.out.as_deref(), urdf);
            let text = std::fs::read_to_string(urdf)
                .map_err(|e| anyhow!("cannot read: {e}"))
                .with_context(|| format!("gen: --arm-urdf {}", urdf.display()))?;
            let chain = pushgrasp_urdf::chain_from_urdf(&text, &tip, &urdf.display().to_string())
                .map_err(|e| anyhow!("--arm-urdf: {e}"))
                .context("gen")?;
            pushgrasp_core::generate_arm(&params, ArmModel::Chain { chain, source, tip })
        }
        (None, None) => pushgrasp_core::generate(&params),
    };
    let desc = desc.map_err(|e| match e {
        GenError::BadParam { param, problem } => anyhow!("--{param}: {problem}"),
        other => anyhow!("{other}"),
    });
    let desc = desc.context("gen")?;
    // What gen writes, plan and next must accept.
    State::new(&desc).map_err(|e| anyhow!("the generated scene is invalid (a generator bug): {e}")).context("gen")?;
    write_output(a.out.as_deref(), &pushgrasp_json::scene_desc_to_json(&desc))?;
    Ok(EXIT_SOLVED)
}

/// The URDF's path as a scene written to `out` names it: relative to `out`'s directory
/// (scenes name their URDF relative to themselves), to the working directory for standard
/// output; absolute where no relative path leads there (another drive, say).
fn urdf_from(out: Option<&Path>, urdf: &Path) -> String {
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let dir = match out.filter(|p| !is_stdin(p)) {
        Some(o) => abs(o).parent().map(Path::to_path_buf).unwrap_or_default(),
        None => abs(Path::new(".")),
    };
    let target = abs(urdf);
    // Lexically: drop `.` and resolve `..` against what precedes it.
    fn clean(p: &Path) -> Vec<std::path::Component<'_>> {
        let mut v: Vec<std::path::Component> = Vec::new();
        for c in p.components() {
            match c {
                std::path::Component::CurDir => {}
                std::path::Component::ParentDir if matches!(v.last(), Some(std::path::Component::Normal(_))) => {
                    v.pop();
                }
                c => v.push(c),
            }
        }
        v
    }
    let (d, t) = (clean(&dir), clean(&target));
    let common = d.iter().zip(&t).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return target.display().to_string();
    }
    let mut rel = PathBuf::new();
    for _ in common..d.len() {
        rel.push("..");
    }
    for c in &t[common..] {
        rel.push(c.as_os_str());
    }
    rel.display().to_string()
}

fn render_cmd(a: RenderArgs) -> Result<u8> {
    let ext_of = |p: &Path| p.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let ext = match a.out.as_deref().map(|p| (p, ext_of(p))) {
        None => "png".to_string(),
        Some((_, Some(e))) if e == "svg" || e == "png" => e,
        Some((out, _)) => return Err(anyhow!("--out must end in .svg or .png")).with_context(|| label(out)),
    };
    if let Some(gif) = a.gif.as_deref().filter(|p| ext_of(p).as_deref() != Some("gif")) {
        return Err(anyhow!("--gif must end in .gif")).with_context(|| label(gif));
    }
    let scene = read_scene(&a.scene, false)?;
    let plan = match &a.plan {
        Some(p) => {
            let bytes = read_input(p)?;
            Some(pushgrasp_json::parse_plan_bytes(&scene, &bytes).with_context(|| label(p))?)
        }
        None => None,
    };
    let named = |e: anyhow::Error, path: &Path| {
        if format!("{e:#}").contains(&path.display().to_string()) {
            e
        } else {
            e.context(label(path))
        }
    };
    if let Some(out) = &a.out {
        render::render(&scene, plan.as_ref(), out).map_err(|e| named(e, out))?;
    }
    if let (Some(gif), Some(plan)) = (&a.gif, &plan) {
        render::render_gif(&scene, plan, gif).map_err(|e| named(e, gif))?;
    }
    if let (Some(dir), Some(plan)) = (&a.steps, &plan) {
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow!("cannot create the directory: {e}"))
            .with_context(|| label(dir))?;
        render::render_steps(&scene, plan, dir, &ext).map_err(|e| named(e, dir))?;
    }
    Ok(EXIT_SOLVED)
}

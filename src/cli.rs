//! Command-line parsing and the commands. Every failure is reported as
//! `pushgrasp: <file>: <message>` on stderr with exit code 2 and nothing on stdout
//! (FORMATS.md "Exit codes"); usage errors are clap's (also exit code 2).

use crate::render;
use anyhow::{anyhow, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use pushgrasp_core::generate::{self, GenError, GenParams, Labels, Shapes};
use pushgrasp_core::planner::{self, Branching, PlanOptions};
use pushgrasp_core::push::{PushOptions, PushSearch};
use pushgrasp_core::scene::Scene;
use pushgrasp_physics::Rapier;
use std::io::{Read, Write};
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
    Bench(BenchArgs),
    /// Runs the planner fuzzer: random valid scenes through `plan`, every plan checked.
    Fuzz(crate::fuzz::FuzzArgs),
}

/// Plans and simulates the embedded default scene (60 cubes, 2 categories, 3 regions) with
/// and without pushes, writes the plans and pictures to a folder and prints a summary.
#[derive(Debug, clap::Args)]
struct DemoArgs {
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "demo-out")]
    out: PathBuf,
}

/// Seeded, rerunnable benchmarks: medians, with baselines measured in the same run.
#[derive(Debug, clap::Args)]
struct BenchArgs {
    /// Which suite: `core` (J against Hungarian, grasp decision), `push` (exact push
    /// decision against dense sampling, physics), `push-speedup` (full planner against
    /// grasps alone), `horizon` (H = 1, 2, 3 on random two-category tasks, and the
    /// decision time at N = 200, T = 4), `scale` (decision time against N, fitted growth
    /// exponent). `all` runs every suite.
    #[arg(value_name = "SUITE", default_value = "core")]
    suite: String,
    /// A small version (for CI).
    #[arg(long)]
    quick: bool,
    /// Output folder for CSV, Markdown, and PNG and SVG plots.
    #[arg(long, value_name = "DIR", default_value = "bench-out")]
    out: PathBuf,
}

/// Plans and simulates until the scene is sorted or out of actions, and writes the plan.
///
/// Each step takes the best of the exact greedy grasps and pushes (overall and per
/// region) by cost reduction per unit of end-effector transit; pushes are played in
/// rapier2d physics, and the plan's states are what physics did.
///
/// Exit code 0 when the plan solves the scene, 1 when it does not (the plan is still
/// written), 2 when the scene is invalid or infeasible.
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
    #[arg(long, value_name = "K", default_value_t = PlanOptions::default().max_actions)]
    max_actions: usize,
    /// Write 0 for every planning time, so that the same input gives the same bytes.
    #[arg(long)]
    no_timings: bool,
}

/// Options shared by `plan` and `next`.
#[derive(Debug, clap::Args)]
struct PlannerArgs {
    /// High-level horizon H (1 = greedy by J_rate; H > 1 searches H actions ahead).
    #[arg(long, value_name = "H", default_value_t = PlanOptions::default().horizon, value_parser = at_least_one)]
    horizon: usize,
    /// Use grasps only (the paper's baseline).
    #[arg(long)]
    grasp_only: bool,
    /// No high level (the baseline of the paper's second experiment): G or P by the low-level
    /// planners' larger reduction of J, without transit, region focus or physics in the choice.
    #[arg(long, conflicts_with_all = ["horizon", "branching", "time_budget"])]
    low_level_only: bool,
    /// How pushes are searched: the exact planner, or dense sampling (an ablation).
    #[arg(long, value_enum, default_value_t = SearchArg::Exact)]
    push_search: SearchArg,
    /// The high-level search's branching (H > 1): G, P and every G_j, P_j (`all`); per
    /// region only the better of G_j and P_j (the paper's cheaper variant); both with the
    /// greedy step's choice weighed at the root. `paper`: the paper's tree exactly, every
    /// G_j and P_j (2T), no G, P or runners-up.
    #[arg(long, value_enum, default_value_t = BranchingArg::All)]
    branching: BranchingArg,
    /// Seconds the high-level search may take per decision; when it runs out the best
    /// action found so far is taken and the plan's step records `out_of_time`.
    #[arg(long, value_name = "SECONDS")]
    time_budget: Option<f64>,
    /// Plan on one thread: the tree search, the push planner and the physics of the
    /// candidate pushes (the result is the same).
    #[arg(long)]
    serial: bool,
    /// Runner-up pushes that the greedy step (H = 1, and the root of a search) also plays
    /// in physics and judges by J_rate: of the 4K next best after P by model reduction,
    /// the K with the best model reduction per transit; 0 keeps to G, G_j, P and P_j. The
    /// dense push search (`--push-search dense`) has none.
    #[arg(long, value_name = "K", default_value_t = PlanOptions::default().runners_up)]
    runners_up: usize,
    /// Metres inside the reachable set where every object a push moves must end, as
    /// predicted, unless it started nearer the edge: a margin for the real push's
    /// difference from the prediction, so that no object leaves reach (0: reachable is enough).
    #[arg(long, value_name = "M", default_value_t = PlanOptions::default().reach_margin, value_parser = non_negative)]
    reach_margin: f64,
    /// Number of push directions D.
    #[arg(long, value_name = "D", default_value_t = PushOptions::default().directions, value_parser = at_least_one)]
    directions: usize,
    /// Seed for anything random.
    #[arg(long, value_name = "S", default_value_t = PlanOptions::default().seed)]
    seed: u64,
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
}

/// Writes a seeded scene like the paper's experiments (the same parameters always give the
/// same scene).
#[derive(Debug, clap::Args)]
struct GenArgs {
    /// Number of objects N.
    #[arg(long, value_name = "N", default_value_t = GenParams::default().n)]
    n: usize,
    /// Number of target regions T (1 to 4).
    #[arg(long, value_name = "T", default_value_t = GenParams::default().regions)]
    regions: usize,
    /// Labelling: one category, one per object, or two (80/20 capacities).
    #[arg(long, value_enum, default_value_t = LabelsArg::from(GenParams::default().labels))]
    labels: LabelsArg,
    /// Object shapes.
    #[arg(long, value_enum, default_value_t = ShapesArg::from(GenParams::default().shapes))]
    shapes: ShapesArg,
    /// Object size in metres.
    #[arg(long, value_name = "S", default_value_t = GenParams::default().size)]
    size: f64,
    /// Clustering: 0 spread over the work area, 1 packed tightly.
    #[arg(long, value_name = "X", default_value_t = GenParams::default().cluster)]
    cluster: f64,
    /// Seed.
    #[arg(long, value_name = "S", default_value_t = GenParams::default().seed)]
    seed: u64,
    /// Write the scene here instead of standard output.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum BranchingArg {
    All,
    BestPerRegion,
    Paper,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum SearchArg {
    Exact,
    Dense,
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
    /// The picture: FILE.svg or FILE.png.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Also draw one picture per step into this directory (needs --plan).
    #[arg(long, value_name = "DIR", requires = "plan")]
    steps: Option<PathBuf>,
}

fn at_least_one(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(h) => Ok(h),
        Err(e) => Err(e.to_string()),
    }
}

fn non_negative(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(m) if m.is_finite() && m >= 0.0 => Ok(m),
        Ok(_) => Err("must be a finite number at least 0".into()),
        Err(e) => Err(e.to_string()),
    }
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
        Command::Bench(a) => bench(a),
        Command::Fuzz(a) => crate::fuzz::fuzz(a),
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

/// How a file is named in messages.
fn label(path: &Path) -> String {
    if is_stdin(path) {
        "<stdin>".into()
    } else {
        path.display().to_string()
    }
}

fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// The bytes of `path` (`-`: standard input).
fn read_input(path: &Path) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    let read = if is_stdin(path) {
        std::io::stdin().lock().read_to_end(&mut bytes).map(|_| ())
    } else {
        std::fs::File::open(path).and_then(|mut f| f.read_to_end(&mut bytes)).map(|_| ())
    };
    read.map_err(|e| anyhow!("cannot read: {e}")).with_context(|| label(path))?;
    Ok(bytes)
}

/// Reads and validates a scene; errors name the file and the field.
fn read_scene(path: &Path) -> Result<Scene> {
    let bytes = read_input(path)?;
    pushgrasp_json::read_scene_bytes(&bytes).with_context(|| label(path))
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

fn options(p: &PlannerArgs) -> PlanOptions {
    PlanOptions {
        grasp_only: p.grasp_only,
        low_level_only: p.low_level_only,
        horizon: p.horizon,
        seed: p.seed,
        branching: match p.branching {
            BranchingArg::All => Branching::All,
            BranchingArg::BestPerRegion => Branching::BestPerRegion,
            BranchingArg::Paper => Branching::Paper,
        },
        time_budget: p.time_budget.filter(|t| t.is_finite() && *t >= 0.0),
        parallel: !p.serial,
        runners_up: p.runners_up,
        reach_margin: p.reach_margin,
        push: PushOptions {
            directions: p.directions,
            parallel: !p.serial,
            search: match p.push_search {
                SearchArg::Exact => PushSearch::Exact,
                SearchArg::Dense => PushSearch::Dense,
            },
            ..PushOptions::default()
        },
        ..PlanOptions::default()
    }
}

fn bench(a: BenchArgs) -> Result<u8> {
    let md = match a.suite.as_str() {
        "core" => crate::bench::core(&a.out, a.quick)?,
        "push" => crate::bench::push(&a.out, a.quick)?,
        "push-speedup" => crate::bench::speedup(&a.out, a.quick)?,
        "horizon" => crate::bench::horizon(&a.out, a.quick)?,
        "scale" => crate::bench::scale(&a.out, a.quick)?,
        "all" => {
            let mut md = String::new();
            type Suite = fn(&std::path::Path, bool) -> Result<String>;
            let suites: [(&str, Suite); 5] = [
                ("core", crate::bench::core),
                ("push", crate::bench::push),
                ("push-speedup", crate::bench::speedup),
                ("horizon", crate::bench::horizon),
                ("scale", crate::bench::scale),
            ];
            for (name, suite) in suites {
                md.push_str(&format!("## {name}\n\n{}\n", suite(&a.out, a.quick)?));
            }
            md
        }
        other => {
            return Err(anyhow!("unknown suite {other:?} (known: core, push, push-speedup, horizon, scale, all)"))
                .context("bench")
        }
    };
    print!("{md}");
    Ok(EXIT_SOLVED)
}

fn plan(a: PlanArgs) -> Result<u8> {
    let scene = read_scene(&a.scene)?;
    let opts = PlanOptions { max_actions: a.max_actions, record_time: !a.no_timings, ..options(&a.planner) };
    let plan = planner::plan(&scene, &opts, &Rapier::default());
    write_output(a.out.as_deref(), &pushgrasp_json::plan_to_json(&scene, &plan))?;
    Ok(if plan.solved() { EXIT_SOLVED } else { EXIT_NOT_SOLVED })
}

fn next(a: NextArgs) -> Result<u8> {
    let scene = read_scene(&a.scene)?;
    let next = planner::next_action(&scene, &options(&a.planner), &Rapier::default());
    write_output(None, &pushgrasp_json::next_to_json(&scene, next.as_ref()))?;
    Ok(EXIT_SOLVED)
}

fn gen(a: GenArgs) -> Result<u8> {
    for (flag, v) in [("--size", a.size), ("--cluster", a.cluster)] {
        if !v.is_finite() {
            return Err(anyhow!("{flag}: {v} is not a finite number")).context("gen");
        }
    }
    let params = GenParams {
        n: a.n,
        regions: a.regions,
        labels: a.labels.into(),
        shapes: a.shapes.into(),
        size: a.size,
        cluster: a.cluster,
        seed: a.seed,
    };
    let desc = generate::generate(&params).map_err(|e| match e {
        GenError::BadParam { param, problem } => anyhow!("--{param}: {problem}"),
        other => anyhow!("{other}"),
    });
    let desc = desc.context("gen")?;
    // What gen writes, plan and next must accept.
    Scene::new(&desc).map_err(|e| anyhow!("the generated scene is invalid (a generator bug): {e}")).context("gen")?;
    write_output(a.out.as_deref(), &pushgrasp_json::scene_desc_to_json(&desc))?;
    Ok(EXIT_SOLVED)
}

fn render_cmd(a: RenderArgs) -> Result<u8> {
    let ext = a.out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let ext = match ext.as_deref() {
        Some(e @ ("svg" | "png")) => e.to_string(),
        _ => return Err(anyhow!("--out must end in .svg or .png")).with_context(|| label(&a.out)),
    };
    let scene = read_scene(&a.scene)?;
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
    render::render(&scene, plan.as_ref(), &a.out).map_err(|e| named(e, &a.out))?;
    if let (Some(dir), Some(plan)) = (&a.steps, &plan) {
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow!("cannot create the directory: {e}"))
            .with_context(|| label(dir))?;
        render::render_steps(&scene, plan, dir, &ext).map_err(|e| named(e, dir))?;
    }
    Ok(EXIT_SOLVED)
}

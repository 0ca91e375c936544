//! `pushgrasp bench trlb` (issue 22): pushgrasp beside TRLB (Gao et al., ICRA 2022) on
//! TRLB's own published instances. TRLB itself runs outside this crate (its Python code,
//! `docs/results/trlb.sh`), which writes a CSV of its results per instance (n, density,
//! start and goal arrangement ids, solved, actions, CPU seconds); this suite reads those
//! rows, converts the same two arrangements into a labelled scene as `bench rearrange`
//! converts its own (`rearrangement_from_centres`: mm to m, objects 2 mm smaller in radius
//! than the discs), plans it by grasps alone and by the full planner on one thread, and
//! writes both side by side with TRLB's bound n_misplaced + minimum FVS.

use crate::bench::median;
use crate::bench_scale::thread_cpu;
use anyhow::{anyhow, ensure, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use pushgrasp_core::{
    disc_dependencies, feedback_vertex_set, misplaced, plan, rearrangement_from_centres, PlanOptions, Point, State,
};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// The objects' radius below the discs' (metres), as in the conversion.
const SHRINK: f64 = 0.002;

/// Sides of each disc's polygon, as `bench rearrange`'s.
const SIDES: usize = 16;

/// One row of TRLB's results.
struct TrlbRow {
    n: usize,
    density: String,
    start: usize,
    goal: usize,
    solved: bool,
    actions: Option<usize>,
    cpu: f64,
}

fn read_results(path: &Path) -> Result<Vec<TrlbRow>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut rows = Vec::new();
    for (k, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        ensure!(f.len() == 7, "{}:{}: expected 7 fields, got {}", path.display(), k + 1, f.len());
        rows.push(TrlbRow {
            n: f[0].parse()?,
            density: f[1].to_string(),
            start: f[2].parse()?,
            goal: f[3].parse()?,
            solved: f[4] == "True",
            actions: f[5].parse().ok(),
            cpu: f[6].parse()?,
        });
    }
    Ok(rows)
}

/// One of TRLB's arrangement files (`D=0.4/n=50/3_50_0.4.json`): its centres in metres and
/// the discs' radius in metres (the files are in millimetres of a 1000 x 1000 square).
fn read_arrangement(dir: &Path, n: usize, density: &str, id: usize) -> Result<(Vec<Point>, f64)> {
    let path = dir.join(format!("D={density}")).join(format!("n={n}")).join(format!("{id}_{n}_{density}.json"));
    let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let v: serde_json::Value = serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    let width = v["Workspace_Width"].as_f64().ok_or_else(|| anyhow!("{}: no Workspace_Width", path.display()))?;
    let radius = v["Object_Radius"].as_f64().ok_or_else(|| anyhow!("{}: no Object_Radius", path.display()))?;
    let points = v["point_list"].as_array().ok_or_else(|| anyhow!("{}: no point_list", path.display()))?;
    let scale = 1.0 / width;
    let centres = points
        .iter()
        .map(|p| match (p[0].as_f64(), p[1].as_f64()) {
            (Some(x), Some(y)) => Ok(Point::new(x * scale, y * scale)),
            _ => Err(anyhow!("{}: a point that is not two numbers", path.display())),
        })
        .collect::<Result<Vec<_>>>()?;
    ensure!(centres.len() == n, "{}: {} points, not {n}", path.display(), centres.len());
    Ok((centres, radius * scale))
}

/// A plan's actions, whether it sorted and its planning CPU seconds (this thread's; wall
/// where /proc does not tell), planned on one thread.
fn run(scene: &State, grasp_only: bool) -> (bool, usize, f64) {
    let sim = pushgrasp_physics::Rapier::default();
    let opts = PlanOptions { grasp_only, parallel: false, ..PlanOptions::default() };
    let (c0, t0) = (thread_cpu(), Instant::now());
    let p = plan(scene, &opts, &sim);
    let s = match (c0, thread_cpu()) {
        (Some(a), Some(b)) if b > a => b - a,
        _ => t0.elapsed().as_secs_f64(),
    };
    (p.solved(), p.steps.len(), s)
}

/// The suite: `arrangements` is TRLB's `disk_experiments/arrangements` folder, `results` the
/// CSV its driver wrote. The full planner runs up to `full_up_to` objects.
pub fn trlb(out: &Path, arrangements: &Path, results: &Path, full_up_to: usize) -> Result<String> {
    let rows = read_results(results)?;
    let bar = ProgressBar::new(rows.len() as u64);
    bar.set_style(ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} [{elapsed}]").expect("template"));
    let mut csv = String::from("n,density,start,goal,bound,planner,solved,actions,ratio_to_trlb,cpu_s\n");
    let mut md = String::from(
        "| n | D | arrangements | bound | TRLB: actions | CPU s | grasps: actions | CPU s | full: actions | CPU s |\n|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    // Per (n, D): pushgrasp grasps-alone actions over TRLB's, where both solved.
    let mut ratios: Vec<((usize, String), f64)> = Vec::new();
    for r in &rows {
        bar.set_message(format!("n = {}, D = {}, {}-{}", r.n, r.density, r.start, r.goal));
        let (start, radius) = read_arrangement(arrangements, r.n, &r.density, r.start)?;
        let (goal, _) = read_arrangement(arrangements, r.n, &r.density, r.goal)?;
        let inst = rearrangement_from_centres(start, goal, radius, SHRINK, SIDES).context("a TRLB instance")?;
        let scene = State::new(&inst.scene).context("a TRLB instance as a scene")?;
        let fvs = feedback_vertex_set(&disc_dependencies(&inst, SHRINK));
        let bound = misplaced(&inst) + fvs.vertices.len();
        let trlb = match (r.solved, r.actions) {
            (true, Some(a)) => format!("{a} | {:.3}", r.cpu),
            _ => format!("not solved | {:.1}", r.cpu),
        };
        let _ = write!(md, "| {} | {} | {}-{} | {bound} | {trlb} ", r.n, r.density, r.start, r.goal);
        let _ = writeln!(
            csv,
            "{},{},{},{},{bound},trlb,{},{},{},{:.4}",
            r.n,
            r.density,
            r.start,
            r.goal,
            r.solved,
            r.actions.map_or(String::new(), |a| a.to_string()),
            r.actions.map_or(String::new(), |_| "1.0000".into()),
            r.cpu
        );
        for (name, grasp_only) in [("grasps", true), ("full", false)] {
            if !grasp_only && r.n > full_up_to {
                md.push_str("| not run | ");
                continue;
            }
            let (solved, actions, cpu) = run(&scene, grasp_only);
            let ratio = match (solved, r.solved, r.actions) {
                (true, true, Some(a)) if a > 0 => Some(actions as f64 / a as f64),
                _ => None,
            };
            if grasp_only {
                if let Some(x) = ratio {
                    ratios.push(((r.n, r.density.clone()), x));
                }
            }
            let _ = write!(
                md,
                "| {} | {cpu:.3} ",
                if solved { actions.to_string() } else { format!("**stuck** after {actions}") }
            );
            let _ = writeln!(
                csv,
                "{},{},{},{},{bound},{name},{solved},{actions},{},{cpu:.4}",
                r.n,
                r.density,
                r.start,
                r.goal,
                ratio.map_or(String::new(), |x| format!("{x:.4}"))
            );
        }
        md.push_str("|\n");
        bar.inc(1);
    }
    bar.finish_and_clear();
    md.push_str("\nMedian of pushgrasp's actions (grasps alone) over TRLB's, where both solved:\n\n| n | D | instances | median |\n|---:|---:|---:|---:|\n");
    let mut keys: Vec<(usize, String)> = ratios.iter().map(|(k, _)| k.clone()).collect();
    keys.dedup();
    for key in keys {
        let v: Vec<f64> = ratios.iter().filter(|(k, _)| *k == key).map(|(_, x)| *x).collect();
        let _ = writeln!(md, "| {} | {} | {} | {:.3} |", key.0, key.1, v.len(), median(v));
    }
    std::fs::create_dir_all(out)?;
    std::fs::write(out.join("trlb.csv"), &csv)?;
    std::fs::write(out.join("trlb.md"), &md)?;
    Ok(md)
}

//! `pushgrasp bench trlb` (issue 22): pushgrasp beside TRLB (Gao et al., ICRA 2022) on
//! TRLB's own published instances. TRLB itself runs outside this crate (its Python code,
//! `docs/results/trlb.sh`), which writes a CSV of its results per configuration and
//! instance (configuration, n, density, start and goal arrangement ids, solved, actions,
//! CPU seconds); this suite reads those rows, converts the same two arrangements into a labelled scene as `bench rearrange`
//! converts its own (`rearrangement_from_centres`: mm to m, objects 2 mm smaller in radius
//! than the discs), plans it by grasps alone and by the full planner on one thread, and
//! writes both side by side with TRLB's bound n_misplaced + minimum FVS.

use crate::bench::median;
use crate::bench_scale::cpu_seconds;
use anyhow::{anyhow, ensure, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use pushgrasp_core::{
    disc_dependencies, feedback_vertex_set, misplaced, plan, rearrangement_from_centres, PlanOptions, Point, State,
};
use std::fmt::Write as _;
use std::path::Path;

/// The objects' radius below the discs' (metres), as in the conversion.
const SHRINK: f64 = 0.002;

/// Sides of each disc's polygon, as `bench rearrange`'s.
const SIDES: usize = 16;

/// One row of TRLB's results.
struct TrlbRow {
    config: String,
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
        ensure!(f.len() == 8, "{}:{}: expected 8 fields, got {}", path.display(), k + 1, f.len());
        rows.push(TrlbRow {
            config: f[0].to_string(),
            n: f[1].parse()?,
            density: f[2].to_string(),
            start: f[3].parse()?,
            goal: f[4].parse()?,
            solved: f[5] == "True",
            actions: f[6].parse().ok(),
            cpu: f[7].parse()?,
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
    let (p, s) = cpu_seconds(|| plan(scene, &opts, &sim));
    (p.solved(), p.steps.len(), s)
}

/// The suite: `arrangements` is TRLB's `disk_experiments/arrangements` folder, `results` the
/// CSV its driver wrote. The full planner runs up to `full_up_to` objects.
pub fn trlb(out: &Path, arrangements: &Path, results: &Path, full_up_to: usize) -> Result<String> {
    let rows = read_results(results)?;
    // The configurations in the order they first appear, and the instances likewise.
    let mut configs: Vec<String> = Vec::new();
    let mut instances: Vec<(usize, String, usize, usize)> = Vec::new();
    for r in &rows {
        if !configs.contains(&r.config) {
            configs.push(r.config.clone());
        }
        let key = (r.n, r.density.clone(), r.start, r.goal);
        if !instances.contains(&key) {
            instances.push(key);
        }
    }
    let bar = ProgressBar::new(instances.len() as u64);
    bar.set_style(ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} [{elapsed}]").expect("template"));
    let mut csv = String::from("n,density,start,goal,bound,planner,solved,actions,cpu_s\n");
    let mut md = String::from("| n | D | arrangements | bound |");
    for c in &configs {
        let _ = write!(md, " TRLB {c}: actions | CPU s |");
    }
    md.push_str(" grasps: actions | CPU s | full: actions | CPU s |\n|---:|---:|---|---:|");
    md.push_str(&"---:|---:|".repeat(configs.len() + 2));
    md.push('\n');
    // Per configuration and (n, D): pushgrasp's grasps-alone actions over TRLB's, both solved.
    let mut ratios: Vec<(usize, (usize, String), f64)> = Vec::new();
    // Per configuration: instances solved, and (TRLB's, pushgrasp's) actions where both did.
    let mut tally = vec![(0usize, 0usize, 0usize, 0usize); configs.len()];
    let mut grasps_solved = 0;
    for (n, density, start_id, goal_id) in &instances {
        let (n, start_id, goal_id) = (*n, *start_id, *goal_id);
        bar.set_message(format!("n = {n}, D = {density}, {start_id}-{goal_id}"));
        let (start, radius) = read_arrangement(arrangements, n, density, start_id)?;
        let (goal, _) = read_arrangement(arrangements, n, density, goal_id)?;
        let inst = rearrangement_from_centres(start, goal, radius, SHRINK, SIDES).context("a TRLB instance")?;
        let scene = State::new(&inst.scene).context("a TRLB instance as a scene")?;
        let fvs = feedback_vertex_set(&disc_dependencies(&inst, SHRINK));
        let bound = misplaced(&inst) + fvs.vertices.len();
        let key = format!("{n},{density},{start_id},{goal_id},{bound}");
        let _ = write!(md, "| {n} | {density} | {start_id}-{goal_id} | {bound} |");
        let (g_solved, g_actions, g_cpu) = run(&scene, true);
        grasps_solved += usize::from(g_solved);
        for (ci, c) in configs.iter().enumerate() {
            let r = rows.iter().find(|r| {
                r.config == *c && r.n == n && r.density == *density && r.start == start_id && r.goal == goal_id
            });
            match r {
                Some(TrlbRow { solved: true, actions: Some(a), cpu, .. }) => {
                    let _ = write!(md, " {a} | {cpu:.3} |");
                    let _ = writeln!(csv, "{key},trlb {c},true,{a},{cpu:.4}");
                    tally[ci].0 += 1;
                    if g_solved {
                        tally[ci].1 += 1;
                        tally[ci].2 += a;
                        tally[ci].3 += g_actions;
                        ratios.push((ci, (n, density.clone()), g_actions as f64 / (*a).max(1) as f64));
                    }
                }
                Some(r) => {
                    let _ = write!(md, " not solved | {:.1} |", r.cpu);
                    let _ = writeln!(csv, "{key},trlb {c},false,,{:.4}", r.cpu);
                }
                None => md.push_str(" not run | |"),
            }
        }
        let cell = |solved: bool, actions: usize| {
            if solved {
                actions.to_string()
            } else {
                format!("**stuck** after {actions}")
            }
        };
        let _ = write!(md, " {} | {g_cpu:.3} |", cell(g_solved, g_actions));
        let _ = writeln!(csv, "{key},grasps,{g_solved},{g_actions},{g_cpu:.4}");
        if n <= full_up_to {
            let (solved, actions, cpu) = run(&scene, false);
            let _ = write!(md, " {} | {cpu:.3} |", cell(solved, actions));
            let _ = writeln!(csv, "{key},full,{solved},{actions},{cpu:.4}");
        } else {
            md.push_str(" not run | |");
        }
        md.push('\n');
        bar.inc(1);
    }
    bar.finish_and_clear();
    let _ = writeln!(md, "\npushgrasp (grasps alone) solved {grasps_solved} of {} instances.\n", instances.len());
    for (ci, c) in configs.iter().enumerate() {
        let (solved, both, a_trlb, a_pg) = tally[ci];
        let _ = writeln!(
            md,
            "TRLB {c} solved {solved}; where both solved ({both}), pushgrasp took {a_pg} actions against its {a_trlb} ({:.3}x).\n",
            a_pg as f64 / a_trlb.max(1) as f64
        );
        md.push_str(
            "| n | D | instances both solved | median of pushgrasp's actions over TRLB's |\n|---:|---:|---:|---:|\n",
        );
        let mut keys: Vec<&(usize, String)> =
            ratios.iter().filter(|(k, _, _)| *k == ci).map(|(_, key, _)| key).collect();
        keys.dedup();
        for key in keys {
            let v: Vec<f64> = ratios.iter().filter(|(k, kk, _)| *k == ci && kk == key).map(|(_, _, x)| *x).collect();
            let _ = writeln!(md, "| {} | {} | {} | {:.3} |", key.0, key.1, v.len(), median(v));
        }
        md.push('\n');
    }
    std::fs::create_dir_all(out)?;
    std::fs::write(out.join("trlb.csv"), &csv)?;
    std::fs::write(out.join("trlb-table.md"), &md)?;
    Ok(md)
}

//! `pushgrasp bench rearrange` (issue 22): TRLB-like labelled rearrangements (equal discs
//! at density D in a 1 x 1 m square, start and goal drawn independently; `rearrangement.rs`)
//! planned by grasps alone and by the full planner, against TRLB's lower bound n_misplaced
//! + a minimum feedback vertex set of the discs' dependency graph.

use crate::bench::median;
use crate::charts::{Chart, Series};
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use pushgrasp_core::{
    disc_dependencies, feedback_vertex_set, misplaced, plan, rearrangement, Plan, PlanOptions, RearrangeParams, State,
};
use std::fmt::Write as _;
use std::path::Path;

/// One plan's figures.
struct Figures {
    solved: bool,
    actions: usize,
    seconds: f64,
    transit: f64,
    motion: f64,
}

/// A plan's figures; `motion` is the estimated seconds of its actions' motion
/// (`duration::seconds_in`, from where the last one ended).
fn figures(scene: &State, p: &Plan, opts: &PlanOptions) -> Figures {
    let mut ee = scene.home();
    let mut state = scene.clone();
    let mut motion = 0.0;
    for s in &p.steps {
        motion += pushgrasp_core::seconds_in(&state, &s.action, &ee, &opts.motion);
        ee = s.action.end();
        state.set_poses(&s.state);
    }
    Figures { solved: p.solved(), actions: p.steps.len(), seconds: p.planning_seconds(), transit: p.transit(), motion }
}

/// The full planner (pushes too) up to this many objects: every size since the
/// full-region layer in a rearrangement asks the push planner for P alone (`direct_push.rs`):
/// an n = 200 plan takes about 4.5 s CPU (loaded machine), where every P_j took 36-39 s.
pub(crate) const FULL_UP_TO: usize = 200;

pub fn rearrange(out: &Path, quick: bool) -> Result<String> {
    let sizes: &[usize] = if quick { &[10, 30, 50] } else { &[10, 50, 100, 200] };
    let densities: &[f64] = if quick { &[0.3, 0.4, 0.5, 0.6] } else { &[0.2, 0.3, 0.4, 0.5, 0.6] };
    let seeds: &[u64] = if quick { &[1] } else { &[1, 2, 3] };
    let bar = ProgressBar::new((sizes.len() * densities.len() * seeds.len()) as u64);
    bar.set_style(ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} [{elapsed}]").expect("template"));
    let mut csv = String::from(
        "n,density,seed,misplaced,fvs,fvs_exact,bound,planner,solved,actions,ratio,planning_s,transit_m,motion_s\n",
    );
    let mut md = String::from(
        "| n | D | seed | bound (FVS) | grasps: solved | actions | x bound | planning s | transit m | motion s | full: solved | actions | x bound | planning s | transit m | motion s |\n|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|\n",
    );
    // Per planner and n: (density, actions per object) of every instance.
    let mut per_object: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 2 * sizes.len()];
    let sim = pushgrasp_physics::Rapier::default();
    for (si, &n) in sizes.iter().enumerate() {
        for &density in densities {
            for &seed in seeds {
                bar.set_message(format!("n = {n}, D = {density}, seed {seed}"));
                let params = RearrangeParams { n, density, seed, ..RearrangeParams::default() };
                let inst = rearrangement(&params).context("an instance that cannot be separated")?;
                let scene = State::new(&inst.scene).context("a rearrangement scene")?;
                // The scenes themselves, for `pushgrasp plan` (or another planner) on the same instances.
                let dir = out.join("rearrange-scenes");
                std::fs::create_dir_all(&dir)?;
                std::fs::write(
                    dir.join(format!("n{n}-d{density}-s{seed}.json")),
                    pushgrasp_json::scene_desc_to_json(&inst.scene),
                )?;
                let fvs = feedback_vertex_set(&disc_dependencies(&inst, params.shrink));
                let bound = misplaced(&inst) + fvs.vertices.len();
                let row = format!(
                    "| {n} | {density} | {seed} | {bound} ({}{}) ",
                    fvs.vertices.len(),
                    if fvs.exact { "" } else { "~" }
                );
                let _ = write!(md, "{row}");
                for (pi, (name, grasp_only)) in [("grasps", true), ("full", false)].into_iter().enumerate() {
                    if !grasp_only && n > FULL_UP_TO {
                        md.push_str("| not run | | | | | ");
                        continue;
                    }
                    let opts = PlanOptions { grasp_only, ..PlanOptions::default() };
                    let p = plan(&scene, &opts, &sim);
                    let f = figures(&scene, &p, &opts);
                    let ratio = f.actions as f64 / bound.max(1) as f64;
                    let _ = write!(
                        md,
                        "| {} | {} | {ratio:.3} | {:.2} | {:.2} | {:.1} ",
                        if f.solved { "yes" } else { "**no**" },
                        f.actions,
                        f.seconds,
                        f.transit,
                        f.motion
                    );
                    let _ = writeln!(
                        csv,
                        "{n},{density},{seed},{},{},{},{bound},{name},{},{},{ratio:.4},{:.4},{:.4},{:.4}",
                        misplaced(&inst),
                        fvs.vertices.len(),
                        fvs.exact,
                        f.solved,
                        f.actions,
                        f.seconds,
                        f.transit,
                        f.motion
                    );
                    if f.solved {
                        per_object[2 * si + pi].push((density, f.actions as f64 / n as f64));
                    }
                }
                md.push_str("|\n");
                bar.inc(1);
            }
        }
    }
    bar.finish_and_clear();
    std::fs::create_dir_all(out)?;
    std::fs::write(out.join("rearrange.csv"), &csv)?;
    std::fs::write(out.join("rearrange-table.md"), &md)?;
    let mut series = Vec::new();
    for (si, &n) in sizes.iter().enumerate() {
        for (pi, name) in ["grasps only", "grasps and pushes"].into_iter().enumerate() {
            let points = densities
                .iter()
                .filter_map(|&d| {
                    let v: Vec<f64> =
                        per_object[2 * si + pi].iter().filter(|(x, _)| *x == d).map(|(_, y)| *y).collect();
                    (!v.is_empty()).then(|| (d, median(v)))
                })
                .collect();
            series.push(Series { name: format!("n = {n}, {name}"), points });
        }
    }
    Chart {
        title: "Actions per object, solved instances (median over seeds)".into(),
        x_label: "density D".into(),
        y_label: "actions / n".into(),
        series,
        log_log: false,
    }
    .write(out, "rearrange-actions")?;
    Ok(md)
}

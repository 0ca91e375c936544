//! `pushgrasp bench`: seeded, rerunnable timing of the planner's parts, as medians, with
//! baselines measured in the same run. Results are checked as well as timed.

use anyhow::{ensure, Result};
use indicatif::{ProgressBar, ProgressStyle};
use pathfinding::kuhn_munkres::kuhn_munkres_min;
use pathfinding::matrix::Matrix;
use pushgrasp_core::cost::Cost;
use pushgrasp_core::generate::{generate, GenParams, Labels, Shapes};
use pushgrasp_core::grasp::{plan_grasps, GraspOptions};
use pushgrasp_core::scene::Scene;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// Median wall time in seconds of `f` over `reps` runs (after one warm-up run).
fn median_seconds<T>(reps: usize, mut f: impl FnMut() -> T) -> f64 {
    std::hint::black_box(f());
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let t0 = Instant::now();
            std::hint::black_box(f());
            t0.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// J by the Hungarian method on capacity-expanded slots (the paper's suggestion), in
/// integer nanometres: the baseline for the transportation solver.
pub fn hungarian_cost(scene: &Scene) -> f64 {
    let t = scene.regions.len();
    let mut total = 0i64;
    for k in 0..scene.categories {
        let idx: Vec<usize> = (0..scene.objects.len())
            .filter(|&i| scene.objects[i].category == k)
            .collect();
        if idx.is_empty() {
            continue;
        }
        let slots: Vec<usize> = (0..t)
            .flat_map(|j| std::iter::repeat_n(j, scene.regions[j].capacity[k].min(idx.len())))
            .collect();
        let m = Matrix::from_fn(idx.len(), slots.len(), |(a, s)| {
            let p = scene.objects[idx[a]].pose.point();
            (scene.regions[slots[s]].polygon.distance(&p) * 1e9).round() as i64
        });
        total += kuhn_munkres_min(&m).0;
    }
    total as f64 * 1e-9
}

struct Row {
    n: usize,
    t: usize,
    j: f64,
    j_s: f64,
    hungarian_s: f64,
    grasp_s: f64,
}

/// The core benchmark: J and the exact grasp decision (G and every G_j) on generated
/// unlabelled scenes, N = 50..1000, T = 2 and 4.
pub fn core(out: &Path, quick: bool) -> Result<String> {
    let sizes: &[usize] = if quick {
        &[50, 200]
    } else {
        &[50, 100, 200, 1000]
    };
    let regions: &[usize] = &[2, 4];
    let bar = ProgressBar::new((sizes.len() * regions.len()) as u64);
    bar.set_style(ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}").expect("template"));
    let mut rows = Vec::new();
    for &t in regions {
        for &n in sizes {
            bar.set_message(format!("N = {n}, T = {t}"));
            let desc = generate(&GenParams {
                n,
                regions: t,
                labels: Labels::Unlabelled,
                shapes: Shapes::Cubes,
                seed: 1,
                ..GenParams::default()
            })?;
            let scene = Scene::new(&desc)?;
            let cost = Cost::of(&scene).expect("feasible");
            let h = hungarian_cost(&scene);
            ensure!(
                (cost.total - h).abs() < 1e-6 * (1.0 + h),
                "J {} disagrees with Hungarian {h}",
                cost.total
            );
            let reps = if quick { 5 } else { 31 };
            let j_s = median_seconds(reps, || Cost::of(&scene));
            let hungarian_s = median_seconds(if n >= 1000 { 3 } else { reps.min(11) }, || {
                hungarian_cost(&scene)
            });
            let opts = GraspOptions::default();
            let grasp_s = median_seconds(if quick { 3 } else { 15 }, || {
                let c = Cost::of(&scene).expect("feasible");
                plan_grasps(&scene, &c, &opts)
            });
            let g = plan_grasps(&scene, &cost, &opts);
            ensure!(
                g.overall.is_some_and(|g| g.cost_after < cost.total),
                "no grasp lowers J on N = {n}, T = {t}"
            );
            rows.push(Row {
                n,
                t,
                j: cost.total,
                j_s,
                hungarian_s,
                grasp_s,
            });
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    std::fs::create_dir_all(out)?;
    let mut csv = String::from("n,t,j,j_ms,hungarian_ms,speedup,grasp_decision_ms\n");
    let mut md = String::from(
        "| N | T | J | J (ms) | Hungarian (ms) | speed-up | grasp decision G + all G_j (ms) |\n|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in &rows {
        let _ = writeln!(
            csv,
            "{},{},{:.6},{:.5},{:.5},{:.1},{:.4}",
            r.n,
            r.t,
            r.j,
            r.j_s * 1e3,
            r.hungarian_s * 1e3,
            r.hungarian_s / r.j_s,
            r.grasp_s * 1e3
        );
        let _ = writeln!(
            md,
            "| {} | {} | {:.3} | {:.4} | {:.3} | {:.0}x | {:.3} |",
            r.n,
            r.t,
            r.j,
            r.j_s * 1e3,
            r.hungarian_s * 1e3,
            r.hungarian_s / r.j_s,
            r.grasp_s * 1e3
        );
    }
    std::fs::write(out.join("core.csv"), &csv)?;
    std::fs::write(out.join("core.md"), &md)?;
    Ok(md)
}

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
        let idx: Vec<usize> = (0..scene.objects.len()).filter(|&i| scene.objects[i].category == k).collect();
        if idx.is_empty() {
            continue;
        }
        let slots: Vec<usize> =
            (0..t).flat_map(|j| std::iter::repeat_n(j, scene.regions[j].capacity[k].min(idx.len()))).collect();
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
    let sizes: &[usize] = if quick { &[50, 200] } else { &[50, 100, 200, 1000] };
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
            ensure!((cost.total - h).abs() < 1e-6 * (1.0 + h), "J {} disagrees with Hungarian {h}", cost.total);
            let reps = if quick { 5 } else { 31 };
            let j_s = median_seconds(reps, || Cost::of(&scene));
            let hungarian_s = median_seconds(if n >= 1000 { 3 } else { reps.min(11) }, || hungarian_cost(&scene));
            let opts = GraspOptions::default();
            let grasp_s = median_seconds(if quick { 3 } else { 15 }, || {
                let c = Cost::of(&scene).expect("feasible");
                plan_grasps(&scene, &c, &opts)
            });
            let g = plan_grasps(&scene, &cost, &opts);
            ensure!(g.overall.is_some_and(|g| g.cost_after < cost.total), "no grasp lowers J on N = {n}, T = {t}");
            rows.push(Row { n, t, j: cost.total, j_s, hungarian_s, grasp_s });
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
        let (j_ms, h_ms, grasp_ms) = (r.j_s * 1e3, r.hungarian_s * 1e3, r.grasp_s * 1e3);
        let speedup = r.hungarian_s / r.j_s;
        let _ = writeln!(csv, "{},{},{:.6},{j_ms:.5},{h_ms:.5},{speedup:.1},{grasp_ms:.4}", r.n, r.t, r.j);
        let _ =
            writeln!(md, "| {} | {} | {:.3} | {j_ms:.4} | {h_ms:.3} | {speedup:.0}x | {grasp_ms:.3} |", r.n, r.t, r.j);
    }
    std::fs::write(out.join("core.csv"), &csv)?;
    std::fs::write(out.join("core.md"), &md)?;
    Ok(md)
}

fn scene_for(n: usize, t: usize, labels: Labels, seed: u64) -> Result<Scene> {
    let desc = generate(&GenParams { n, regions: t, labels, shapes: Shapes::Cubes, seed, ..GenParams::default() })?;
    Ok(Scene::new(&desc)?)
}

/// The push benchmark: the exact push decision (P and every P_j) against dense sampling
/// under the same model, and one push played in physics, N = 200, T = 4, D = 16.
pub fn push(out: &Path, quick: bool) -> Result<String> {
    use pushgrasp_core::push::{plan_pushes, PushOptions, PushSearch};
    use pushgrasp_core::simulate::Simulator;
    let n = if quick { 100 } else { 200 };
    let mut md = String::from("| N | T | D | exact P + all P_j (ms) | dense (ms) | speed-up | exact reduction | dense reduction | physics, one push (ms) | simulated bodies |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    let mut csv = String::from("n,t,d,exact_ms,dense_ms,speedup,exact_reduction,dense_reduction,physics_ms\n");
    for seed in [1u64, 2, 3] {
        let scene = scene_for(n, 4, Labels::Unlabelled, seed)?;
        let cost = Cost::of(&scene).expect("feasible");
        let exact = PushOptions::default();
        let dense = PushOptions { search: PushSearch::Dense, ..PushOptions::default() };
        let e = plan_pushes(&scene, &cost, &exact);
        let exact_s = median_seconds(if quick { 3 } else { 11 }, || plan_pushes(&scene, &cost, &exact));
        let t0 = Instant::now();
        let d = plan_pushes(&scene, &cost, &dense);
        let dense_s = t0.elapsed().as_secs_f64();
        let er = e.overall.as_ref().map_or(0.0, |p| p.reduction);
        let dr = d.overall.as_ref().map_or(0.0, |p| p.reduction);
        ensure!(er >= dr - 1e-9 * (1.0 + dr), "exact push {er} loses to dense {dr}");
        let p = e.overall.as_ref().expect("a push lowers J");
        let sim = pushgrasp_physics::Rapier::default();
        let physics_s =
            median_seconds(if quick { 3 } else { 11 }, || sim.push(&scene, p.start, p.direction, p.distance));
        let moved = sim
            .push(&scene, p.start, p.direction, p.distance)
            .iter()
            .zip(scene.poses())
            .filter(|(a, b)| **a != *b)
            .count();
        let _ = writeln!(
            md,
            "| {n} | 4 | 16 | {:.2} | {:.0} | {:.0}x | {er:.4} | {dr:.4} | {:.2} | {moved} moved |",
            exact_s * 1e3,
            dense_s * 1e3,
            dense_s / exact_s,
            physics_s * 1e3
        );
        let _ = writeln!(
            csv,
            "{n},4,16,{:.3},{:.1},{:.1},{er:.6},{dr:.6},{:.3}",
            exact_s * 1e3,
            dense_s * 1e3,
            dense_s / exact_s,
            physics_s * 1e3
        );
    }
    md.push_str(&model_against_physics(quick)?);
    std::fs::create_dir_all(out)?;
    std::fs::write(out.join("push.csv"), &csv)?;
    std::fs::write(out.join("push.md"), &md)?;
    Ok(md)
}

/// For every push a full plan takes: the kinematic model's predicted J against the J of
/// what physics did, and how far physics left each moved object from the model's place.
fn model_against_physics(quick: bool) -> Result<String> {
    use pushgrasp_core::plan::Action;
    use pushgrasp_core::planner::{plan, PlanOptions};
    use pushgrasp_core::push_dense::predict;
    let mut md = String::from("\n| scene | pushes | mean J reduction, model | mean J reduction, physics | median |J model - J physics| | median position error of moved objects (mm) | 90th percentile (mm) |\n|---|---:|---:|---:|---:|---:|---:|\n");
    let sim = pushgrasp_physics::Rapier::default();
    let cases: &[(usize, Labels, &str)] = if quick {
        &[(40, Labels::Unlabelled, "unlabelled")]
    } else {
        &[(100, Labels::Unlabelled, "unlabelled"), (100, Labels::Labelled, "labelled")]
    };
    for &(n, labels, name) in cases {
        let scene = scene_for(n, 2, labels, 1)?;
        let p = plan(&scene, &PlanOptions { record_time: false, ..PlanOptions::default() }, &sim);
        let mut state = scene.clone();
        let (mut red_model, mut red_phys, mut dj, mut err) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for step in &p.steps {
            if let Action::Push { start, direction, distance } = &step.action {
                let cost = Cost::of(&state).expect("feasible");
                let (moved, _) = predict(&state, &cost, *direction, *start, *distance);
                let mut model = state.clone();
                for &(i, u) in &moved {
                    model.objects[i].pose.x += direction.x * u;
                    model.objects[i].pose.y += direction.y * u;
                }
                let j_model = Cost::of(&model).expect("feasible").total;
                red_model.push(cost.total - j_model);
                red_phys.push(cost.total - step.cost_after);
                dj.push((j_model - step.cost_after).abs());
                for (i, q) in step.state.iter().enumerate() {
                    let (m, b) = (model.objects[i].pose.point(), state.objects[i].pose.point());
                    if (m - b).norm() > 1e-9 || (q.point() - b).norm() > 1e-4 {
                        err.push((q.point() - m).norm() * 1e3);
                    }
                }
            }
            for (o, q) in state.objects.iter_mut().zip(&step.state) {
                o.pose = *q;
            }
        }
        let med = |v: &mut Vec<f64>, q: f64| {
            v.sort_by(f64::total_cmp);
            v.get(((v.len() as f64 - 1.0) * q).round() as usize).copied().unwrap_or(f64::NAN)
        };
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        let _ = writeln!(
            md,
            "| {name} N = {n}, T = 2 | {} | {:.3} | {:.3} | {:.3} | {:.1} | {:.1} |",
            red_model.len(),
            mean(&red_model),
            mean(&red_phys),
            med(&mut dj, 0.5),
            med(&mut err, 0.5),
            med(&mut err, 0.9)
        );
    }
    Ok(md)
}

/// Quality: the full planner against grasps alone on the paper's first experiment (T = 2,
/// 5 cm cubes clustered in front of the regions), unlabelled and labelled.
pub fn speedup(out: &Path, quick: bool) -> Result<String> {
    use pushgrasp_core::planner::{plan, PlanOptions};
    let sizes: &[usize] = if quick { &[20, 40] } else { &[50, 100, 150, 200] };
    let seeds: &[u64] = if quick { &[1] } else { &[1, 2, 3] };
    let sim = pushgrasp_physics::Rapier::default();
    let bar = ProgressBar::new((sizes.len() * seeds.len() * 2) as u64);
    bar.set_style(ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}").expect("template"));
    let mut md = String::from("| labels | N | seed | actions (full) | actions (grasps) | ratio | transit (full, m) | transit (grasps, m) | ratio | solved | s/decision |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|\n");
    let mut csv = String::from("labels,n,seed,actions_full,actions_grasp,transit_full,transit_grasp,solved_full,solved_grasp,seconds_per_decision\n");
    for (name, labels) in [("unlabelled", Labels::Unlabelled), ("labelled", Labels::Labelled)] {
        for &n in sizes {
            for &seed in seeds {
                bar.set_message(format!("{name} N = {n} seed {seed}"));
                let scene = scene_for(n, 2, labels, seed)?;
                let full = plan(&scene, &PlanOptions::default(), &sim);
                let grasp = plan(&scene, &PlanOptions { grasp_only: true, ..PlanOptions::default() }, &sim);
                let (af, ag) = (full.steps.len() as f64, grasp.steps.len() as f64);
                let spd = full.planning_seconds() / af.max(1.0);
                let _ = writeln!(
                    md,
                    "| {name} | {n} | {seed} | {af} | {ag} | {:.2}x | {:.2} | {:.2} | {:.2}x | {} | {spd:.3} |",
                    ag / af.max(1.0),
                    full.transit(),
                    grasp.transit(),
                    grasp.transit() / full.transit().max(1e-9),
                    if full.solved() && grasp.solved() { "both" } else { "NO" }
                );
                let _ = writeln!(
                    csv,
                    "{name},{n},{seed},{af},{ag},{:.4},{:.4},{},{},{spd:.4}",
                    full.transit(),
                    grasp.transit(),
                    full.solved(),
                    grasp.solved()
                );
                bar.inc(1);
            }
        }
    }
    bar.finish_and_clear();
    std::fs::create_dir_all(out)?;
    std::fs::write(out.join("speedup.csv"), &csv)?;
    std::fs::write(out.join("speedup.md"), &md)?;
    Ok(md)
}

/// Decision time against N (H = 1, T = 2, unlabelled cubes): one full decision (G, G_j,
/// P, P_j, each push in physics), medians, and the growth exponent fitted on log-log.
pub fn scale(out: &Path, quick: bool) -> Result<String> {
    use pushgrasp_core::planner::{decide, PlanOptions};
    let sizes: &[usize] = if quick { &[25, 50, 100] } else { &[50, 100, 200, 400, 700, 1000] };
    let sim = pushgrasp_physics::Rapier::default();
    let opts = PlanOptions::default();
    let bar = ProgressBar::new(sizes.len() as u64);
    bar.set_style(ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}").expect("template"));
    let mut md = String::from("| N | decision (ms) |\n|---:|---:|\n");
    let mut csv = String::from("n,decision_ms\n");
    let mut pts = Vec::new();
    for &n in sizes {
        bar.set_message(format!("N = {n}"));
        let scene = scene_for(n, 2, Labels::Unlabelled, 1)?;
        ensure!(decide(&scene, &scene.home, &opts, &sim).is_ok(), "no decision at N = {n}");
        let s = median_seconds(if quick { 1 } else { 3 }, || decide(&scene, &scene.home, &opts, &sim));
        let _ = writeln!(md, "| {n} | {:.1} |", s * 1e3);
        let _ = writeln!(csv, "{n},{:.3}", s * 1e3);
        pts.push(((n as f64).ln(), s.ln()));
        bar.inc(1);
    }
    bar.finish_and_clear();
    let k = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / k, pts.iter().map(|p| p.1).sum::<f64>() / k);
    let slope =
        pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    let _ = writeln!(md, "\nFitted growth: decision time ~ N^{slope:.2} (least squares on log time against log N).");
    std::fs::create_dir_all(out)?;
    std::fs::write(out.join("scale.csv"), &csv)?;
    std::fs::write(out.join("scale.md"), &md)?;
    Ok(md)
}

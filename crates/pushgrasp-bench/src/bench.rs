//! `pushgrasp bench`: seeded, rerunnable timing of the planner's parts, as medians, with
//! baselines measured in the same run. Results are checked as well as timed.

use crate::charts::{Chart, Series};
use crate::table::{self, grouped_header};
use anyhow::{ensure, Result};
use indicatif::{ProgressBar, ProgressStyle};
use pathfinding::kuhn_munkres::kuhn_munkres_min;
use pathfinding::matrix::Matrix;
use pushgrasp_core::{generate, plan_grasps, Cost, GenParams, GraspOptions, Labels, Shapes, State};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// Median wall time in seconds of `f` over `reps` runs (after one warm-up run).
pub(crate) fn median_seconds<T>(reps: usize, f: impl FnMut() -> T) -> f64 {
    timed(reps, f).0
}

/// [`median_seconds`], and the warm-up run's result.
fn timed<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let first = std::hint::black_box(f());
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let t0 = Instant::now();
            std::hint::black_box(f());
            t0.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    (t[t.len() / 2], first)
}

/// The inputs both J solvers share, computed once outside the timed closures: every
/// object's distance to every region (row-major N x T), and per category its objects and
/// the regions' capacities.
struct Distances {
    t: usize,
    dist: Vec<f64>,
    categories: Vec<(Vec<usize>, Vec<usize>)>,
}

impl Distances {
    fn of(scene: &State) -> Distances {
        let t = scene.regions().len();
        let dist = scene
            .poses()
            .iter()
            .flat_map(|o| scene.regions().iter().map(move |r| r.polygon.distance(&o.point())))
            .collect();
        let categories = (0..scene.categories())
            .map(|k| {
                let idx: Vec<usize> =
                    (0..scene.objects().len()).filter(|&i| scene.objects()[i].category == k).collect();
                (idx, scene.regions().iter().map(|r| r.capacity[k]).collect())
            })
            .filter(|(idx, _)| !idx.is_empty())
            .collect();
        Distances { t, dist, categories }
    }

    /// J by the transportation solver from these distances.
    fn transport(&self) -> f64 {
        let t = self.t;
        self.categories
            .iter()
            .map(|(idx, cap)| {
                let d: Vec<f64> = idx.iter().flat_map(|&i| self.dist[i * t..(i + 1) * t].iter().copied()).collect();
                pushgrasp_core::Transport::solve(d, cap).expect("feasible").cost
            })
            .sum()
    }

    /// J by the Hungarian method on capacity-expanded slots (the paper's suggestion), in
    /// integer nanometres, from these distances: the baseline for the transportation solver.
    fn hungarian(&self) -> f64 {
        let t = self.t;
        let mut total = 0i64;
        for (idx, cap) in &self.categories {
            let slots: Vec<usize> = (0..t).flat_map(|j| std::iter::repeat_n(j, cap[j].min(idx.len()))).collect();
            let m = Matrix::from_fn(idx.len(), slots.len(), |(a, s)| {
                (self.dist[idx[a] * t + slots[s]] * 1e9).round() as i64
            });
            total += kuhn_munkres_min(&m).0;
        }
        total as f64 * 1e-9
    }
}

struct Row {
    n: usize,
    t: usize,
    j: f64,
    /// J from the scene (distances included), as the planner pays it.
    j_s: f64,
    /// J and the Hungarian method from the same precomputed distances.
    transport_s: f64,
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
            let scene = State::new(&desc)?;
            let cost = Cost::of(&scene).expect("feasible");
            // Both solvers get the distances computed beforehand, outside the timing.
            let d = Distances::of(&scene);
            let h = d.hungarian();
            ensure!((cost.total - h).abs() < 1e-6 * (1.0 + h), "J {} disagrees with Hungarian {h}", cost.total);
            ensure!((cost.total - d.transport()).abs() < 1e-9 * (1.0 + h), "J from distances disagrees");
            let reps = if quick { 5 } else { 31 };
            let j_s = median_seconds(reps, || Cost::of(&scene));
            let transport_s = median_seconds(reps, || d.transport());
            let hungarian_s = median_seconds(if n >= 1000 { 3 } else { reps.min(11) }, || d.hungarian());
            let opts = GraspOptions::default();
            let grasp_s = median_seconds(if quick { 3 } else { 15 }, || {
                let c = Cost::of(&scene).expect("feasible");
                plan_grasps(&scene, &c, &opts)
            });
            let g = plan_grasps(&scene, &cost, &opts);
            ensure!(g.overall.is_some_and(|g| g.cost_after < cost.total), "no grasp lowers J on N = {n}, T = {t}");
            rows.push(Row { n, t, j: cost.total, j_s, transport_s, hungarian_s, grasp_s });
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    std::fs::create_dir_all(out)?;
    // `hungarian_ms` and `speedup` compare the two solvers on the same precomputed
    // distances; `j_ms` is J from the scene, its distances included.
    let mut csv = String::from("n,t,j,j_ms,hungarian_ms,speedup,grasp_decision_ms,j_from_distances_ms\n");
    let mut md = String::from(
        "| N | T | J | J from the scene (ms) | J from distances (ms) | Hungarian from distances (ms) | speed-up, same distances | grasp decision G + all G_j (ms) |\n|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in &rows {
        let (j_ms, tr_ms, h_ms, grasp_ms) = (r.j_s * 1e3, r.transport_s * 1e3, r.hungarian_s * 1e3, r.grasp_s * 1e3);
        let speedup = r.hungarian_s / r.transport_s;
        let _ = writeln!(csv, "{},{},{:.6},{j_ms:.5},{h_ms:.5},{speedup:.1},{grasp_ms:.4},{tr_ms:.5}", r.n, r.t, r.j);
        let _ = writeln!(
            md,
            "| {} | {} | {:.3} | {j_ms:.4} | {tr_ms:.4} | {h_ms:.3} | {speedup:.0}x | {grasp_ms:.3} |",
            r.n, r.t, r.j
        );
    }
    std::fs::write(out.join("core.csv"), &csv)?;
    std::fs::write(out.join("core.md"), &md)?;
    Ok(md)
}

fn scene_for(n: usize, t: usize, labels: Labels, seed: u64) -> Result<State> {
    let desc = generate(&GenParams { n, regions: t, labels, shapes: Shapes::Cubes, seed, ..GenParams::default() })?;
    Ok(State::new(&desc)?)
}

/// The push benchmark: the exact push decision (P and every P_j) against dense sampling
/// under the same model, and one push played in physics, N = 200, T = 4, D = 16.
pub fn push(out: &Path, quick: bool) -> Result<String> {
    use pushgrasp_core::{plan_pushes, PushOptions, PushSearch, Simulator};
    let n = if quick { 100 } else { 200 };
    // The planner's greedy step asks for a pool of runners-up (it plays some of them).
    let k = pushgrasp_core::RUNNER_UP_POOL * pushgrasp_core::PlanOptions::default().runners_up;
    let mut md = format!("| N | T | D | exact P + all P_j (ms) | the same on one thread (ms) | dense, one thread (ms) | speed-up, one thread each | exact reduction | dense reduction | with {k} runners-up, both cores (ms) | physics, P (ms) | objects P moved |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    let mut csv = String::from(
        "n,t,d,exact_ms,exact_serial_ms,dense_ms,speedup,exact_reduction,dense_reduction,with_runners_up_ms,physics_ms,moved\n",
    );
    for seed in [1u64, 2, 3] {
        let scene = scene_for(n, 4, Labels::Unlabelled, seed)?;
        let cost = Cost::of(&scene).expect("feasible");
        // The paper's decision (P and every P_j), then the planner's default with runners-up.
        let exact = PushOptions { alternatives: 0, ..PushOptions::default() };
        let dense = PushOptions { search: PushSearch::Dense, ..PushOptions::default() };
        let (exact_s, e) = timed(if quick { 3 } else { 11 }, || plan_pushes(&scene, &cost, &exact));
        // Dense sampling runs on one thread: the speed-up compares it with the exact
        // planner on one thread too.
        let serial = PushOptions { parallel: false, ..exact.clone() };
        let serial_s = median_seconds(if quick { 3 } else { 11 }, || plan_pushes(&scene, &cost, &serial));
        let with = PushOptions { alternatives: k, ..PushOptions::default() };
        let with_s = median_seconds(if quick { 3 } else { 11 }, || plan_pushes(&scene, &cost, &with));
        // Seconds a run: fewer repeats than the exact planner's, but warmed up alike.
        let (dense_s, d) = timed(if quick { 1 } else { 3 }, || plan_pushes(&scene, &cost, &dense));
        let er = e.overall.as_ref().map_or(0.0, |p| p.reduction);
        let dr = d.overall.as_ref().map_or(0.0, |p| p.reduction);
        ensure!(er >= dr - 1e-9 * (1.0 + dr), "exact push {er} loses to dense {dr}");
        let p = e.overall.as_ref().expect("a push lowers J");
        // A fresh simulator each time: a simulator's cache would answer the repeats.
        let fresh = pushgrasp_physics::Rapier::default;
        let physics_s =
            median_seconds(if quick { 3 } else { 11 }, || fresh().push(&scene, p.start, p.direction, p.distance));
        let moved = fresh()
            .push(&scene, p.start, p.direction, p.distance)
            .iter()
            .zip(scene.poses())
            .filter(|(a, b)| *a != *b)
            .count();
        let speedup = dense_s / serial_s;
        let row = table::Row::default()
            .same(n)
            .same(4)
            .same(16)
            .num(exact_s * 1e3, 2, 3)
            .num(serial_s * 1e3, 2, 3)
            .num(dense_s * 1e3, 0, 1)
            .cell(format!("{speedup:.0}x"), format!("{speedup:.1}"))
            .num(er, 4, 6)
            .num(dr, 4, 6)
            .num(with_s * 1e3, 2, 3)
            .num(physics_s * 1e3, 2, 3)
            .same(moved);
        md.push_str(&row.md());
        csv.push_str(&row.csv());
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
    use pushgrasp_core::{plan, predict, Action, PlanOptions, Simulator};
    let mut md = String::from("\n| scene | pushes | mean J reduction, model | mean J reduction, physics | median J error, model against physics | median position error of moved objects (mm) | 90th percentile (mm) | physics per push, median (ms) |\n|---|---:|---:|---:|---:|---:|---:|---:|\n");
    let sim = pushgrasp_physics::Rapier::default();
    let cases: &[(usize, Labels, &str)] = if quick {
        &[(40, Labels::Unlabelled, "unlabelled")]
    } else {
        &[
            (100, Labels::Unlabelled, "unlabelled"),
            (100, Labels::Labelled, "labelled"),
            (200, Labels::Unlabelled, "unlabelled"),
        ]
    };
    for &(n, labels, name) in cases {
        let scene = scene_for(n, 2, labels, 1)?;
        let p = plan(&scene, &PlanOptions { record_time: false, ..PlanOptions::default() }, &sim);
        let mut state = scene.clone();
        let (mut red_model, mut red_phys, mut dj, mut err) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut sim_ms = Vec::new();
        for step in &p.steps {
            if let Action::Push { start, direction, distance } = &step.action {
                let cost = Cost::of(&state).expect("feasible");
                let (moved, _) = predict(&state, &cost, *direction, *start, *distance);
                let t0 = Instant::now();
                // A fresh simulator: the plan's own would answer from its cache.
                std::hint::black_box(pushgrasp_physics::Rapier::default().push(&state, *start, *direction, *distance));
                sim_ms.push(t0.elapsed().as_secs_f64() * 1e3);
                let mut model = state.clone();
                for &(i, u) in &moved {
                    let p = model.pose(i);
                    model.set_pose(
                        i,
                        pushgrasp_core::math::Pose { x: p.x + direction.x * u, y: p.y + direction.y * u, ..p },
                    );
                }
                let j_model = Cost::of(&model).expect("feasible").total;
                red_model.push(cost.total - j_model);
                red_phys.push(cost.total - step.cost_after);
                dj.push((j_model - step.cost_after).abs());
                for (i, q) in step.state.iter().enumerate() {
                    let (m, b) = (model.pose(i).point(), state.pose(i).point());
                    if (m - b).norm() > 1e-9 || (q.point() - b).norm() > 1e-4 {
                        err.push((q.point() - m).norm() * 1e3);
                    }
                }
            }
            state.set_poses(&step.state);
        }
        let med = |v: &mut Vec<f64>, q: f64| {
            v.sort_by(f64::total_cmp);
            v.get(((v.len() as f64 - 1.0) * q).round() as usize).copied().unwrap_or(f64::NAN)
        };
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        let _ = writeln!(
            md,
            "| {name} N = {n}, T = 2 | {} | {:.3} | {:.3} | {:.3} | {:.1} | {:.1} | {:.2} |",
            red_model.len(),
            mean(&red_model),
            mean(&red_phys),
            med(&mut dj, 0.5),
            med(&mut err, 0.5),
            med(&mut err, 0.9),
            med(&mut sim_ms, 0.5)
        );
    }
    Ok(md)
}

/// One plan of the push-speedup suite.
struct SpeedRow {
    labels: &'static str,
    n: usize,
    full: bool,
    actions: f64,
    transit: f64,
}

/// Quality: the full planner against grasps alone on the paper's first experiment (T = 2,
/// 5 cm cubes clustered in front of the regions), unlabelled and labelled.
pub fn speedup(out: &Path, quick: bool) -> Result<String> {
    use pushgrasp_core::{plan, PlanOptions};
    let sizes: &[usize] = if quick { &[20, 40] } else { &[50, 100, 150, 200] };
    let seeds: &[u64] = if quick { &[1] } else { &[1, 2, 3] };
    let bar = ProgressBar::new((sizes.len() * seeds.len() * 2) as u64);
    bar.set_style(ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}").expect("template"));
    let mut md = String::from("| labels | N | seed | actions (full) | actions (grasps) | ratio | transit (full, m) | transit (grasps, m) | ratio | solved | s/decision |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|\n");
    let mut rows: Vec<SpeedRow> = Vec::new();
    let mut csv = String::from("labels,n,seed,actions_full,actions_grasp,transit_full,transit_grasp,solved_full,solved_grasp,seconds_per_decision\n");
    for (name, labels) in [("unlabelled", Labels::Unlabelled), ("labelled", Labels::Labelled)] {
        for &n in sizes {
            for &seed in seeds {
                bar.set_message(format!("{name} N = {n} seed {seed}"));
                let scene = scene_for(n, 2, labels, seed)?;
                let sim = pushgrasp_physics::Rapier::default();
                let full = plan(&scene, &PlanOptions::default(), &sim);
                let grasp = plan(&scene, &PlanOptions { grasp_only: true, ..PlanOptions::default() }, &sim);
                let (af, ag) = (full.steps.len() as f64, grasp.steps.len() as f64);
                for (p, is_full) in [(&full, true), (&grasp, false)] {
                    rows.push(SpeedRow {
                        labels: name,
                        n,
                        full: is_full,
                        actions: p.steps.len() as f64,
                        transit: p.transit(),
                    });
                }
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
    // Per labelling and planner, the mean over seeds against N.
    let series = |pick: fn(&SpeedRow) -> f64| -> Vec<Series> {
        let mut v = Vec::new();
        for name in ["unlabelled", "labelled"] {
            for (planner, full) in [("grasps and pushes", true), ("grasps only", false)] {
                let points = sizes
                    .iter()
                    .map(|&n| {
                        let rows: Vec<&SpeedRow> =
                            rows.iter().filter(|r| r.labels == name && r.n == n && r.full == full).collect();
                        (n as f64, rows.iter().map(|r| pick(r)).sum::<f64>() / rows.len().max(1) as f64)
                    })
                    .collect();
                v.push(Series { name: format!("{name}, {planner}"), points });
            }
        }
        v
    };
    let chart = |title: &str, y: &str, s: Vec<Series>| Chart {
        title: title.into(),
        x_label: "objects N".into(),
        y_label: y.into(),
        series: s,
        log_log: false,
    };
    chart("Actions to sort (mean over seeds)", "actions", series(|r| r.actions)).write(out, "speedup-actions")?;
    chart("End-effector transit to sort (mean over seeds)", "transit (m)", series(|r| r.transit))
        .write(out, "speedup-transit")?;
    Ok(md)
}

// The scale suite lives in its own file, bench_scale.rs (cli.rs calls it there).

/// The paper's second experiment: a random task (`50 <= N <= 200`, `2 <= T <= 4`, C = 2,
/// about 80% of objects in category 0) with per-region capacities c0 = 0.8N/2 and
/// c1 = 0.2N/2 (raised where a category would not fit).
fn horizon_task(n: usize, t: usize, seed: u64) -> Result<State> {
    let mut desc = generate(&GenParams {
        n,
        regions: t,
        labels: Labels::Mixed,
        shapes: Shapes::Cubes,
        seed,
        ..GenParams::default()
    })?;
    let count = |k: i64| desc.objects.iter().filter(|o| o.category == k).count();
    let cap: Vec<i64> = [(0, 0.8), (1, 0.2)]
        .iter()
        .map(|&(k, share)| ((share * n as f64 / 2.0).ceil() as usize).max(count(k).div_ceil(t)) as i64)
        .collect();
    for r in &mut desc.regions {
        r.capacity = cap.clone();
    }
    Ok(State::new(&desc)?)
}

/// Mean of `v` (0 when empty); the suites' one mean.
pub(crate) fn mean(v: impl IntoIterator<Item = f64>) -> f64 {
    let v: Vec<f64> = v.into_iter().collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// Median of `v` (NaN when empty); the suites' one median.
pub(crate) fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        f64::NAN
    } else if v.len() % 2 == 1 {
        v[v.len() / 2]
    } else {
        (v[v.len() / 2 - 1] + v[v.len() / 2]) / 2.0
    }
}

/// The high-level planner (the paper's second figure) on random tasks: the paper's "no
/// high level" baseline (the larger of G and P by the low-level planners' reduction),
/// then H = 1, 2, 3 with the paper's cheaper branching (the better of G_j and P_j per
/// region); then the decision time at N = 200, T = 4 for both branchings.
pub fn horizon(out: &Path, quick: bool) -> Result<String> {
    use pushgrasp_core::{decide, plan, Branching, PlanOptions};
    use rand::{Rng, SeedableRng};
    let tasks = if quick { 2 } else { 10 };
    let (n_lo, n_hi) = if quick { (20, 30) } else { (50, 200) };
    let horizons = [1usize, 2, 3];
    let tree = |h: usize| PlanOptions { horizon: h, branching: Branching::BestPerRegion, ..PlanOptions::default() };
    // And the paper's own tree (2T: every G_j and P_j, no G, P or runners-up) at H = 3.
    let paper = PlanOptions { horizon: 3, branching: Branching::Paper, ..PlanOptions::default() };
    let configs: Vec<(String, PlanOptions)> =
        std::iter::once(("low level only".to_string(), PlanOptions { low_level_only: true, ..PlanOptions::default() }))
            .chain(horizons.iter().map(|&h| (format!("H = {h}"), tree(h))))
            .chain(std::iter::once(("H = 3, paper's tree".to_string(), paper)))
            .collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let params: Vec<(usize, usize, u64)> =
        (0..tasks).map(|k| (rng.gen_range(n_lo..=n_hi), rng.gen_range(2..=4usize), 100 + k as u64)).collect();
    let bar = ProgressBar::new((tasks * configs.len()) as u64);
    bar.set_style(ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} [{elapsed}]").expect("template"));

    let names: Vec<&str> = configs.iter().map(|(name, _)| name.as_str()).collect();
    let mut md = grouped_header(&["task", "N", "T"], &names, &["actions", "transit (m)", "ms/decision"]);
    let mut csv = String::from("task,n,t,planner,actions,transit,solved,median_decision_ms\n");
    // Per planner: (actions, transit, decision ms) of every task.
    let mut per: Vec<Vec<(f64, f64, f64)>> = vec![Vec::new(); configs.len()];
    for (k, &(n, t, seed)) in params.iter().enumerate() {
        let scene = horizon_task(n, t, seed)?;
        let _ = write!(md, "| {} | {n} | {t} |", k + 1);
        for (ci, (name, opts)) in configs.iter().enumerate() {
            bar.set_message(format!("task {} (N = {n}, T = {t}), {name}", k + 1));
            // Each plan its own simulator, so that no planner's timing uses another's cache.
            let p = plan(&scene, opts, &pushgrasp_physics::Rapier::default());
            ensure!(p.solved(), "task {} (N = {n}, T = {t}) not solved by {name}: {:?}", k + 1, p.status);
            let ms = median(p.steps.iter().map(|s| s.planning_seconds * 1e3).collect());
            let (a, tr) = (p.steps.len() as f64, p.transit());
            per[ci].push((a, tr, ms));
            let _ = write!(md, " {a} | {tr:.2} | {ms:.0} |");
            let _ = writeln!(csv, "{},{n},{t},{name},{a},{tr:.4},{},{ms:.2}", k + 1, p.solved());
            bar.inc(1);
        }
        md.push('\n');
    }
    bar.finish_and_clear();

    let col = |ci: usize, f: fn(&(f64, f64, f64)) -> f64| per[ci].iter().map(f).collect::<Vec<f64>>();
    // Ratios per task, then their median, against the two baselines.
    let ratio = |base: usize, ci: usize| median(per[base].iter().zip(&per[ci]).map(|(a, b)| a.1 / b.1).collect());
    let no_more = |base: usize, ci: usize| per[base].iter().zip(&per[ci]).filter(|(a, b)| b.0 <= a.0).count();
    md.push_str("\n| planner | median actions | median transit (m) | median transit ratio, low level only / this | median transit ratio, H = 1 / this | tasks with no more actions than low level only | than H = 1 | median ms/decision |\n|---|---:|---:|---:|---:|---:|---:|---:|\n");
    for (ci, (name, _)) in configs.iter().enumerate() {
        let _ = writeln!(
            md,
            "| {name} | {:.1} | {:.2} | {:.2}x | {:.2}x | {} of {tasks} | {} of {tasks} | {:.0} |",
            median(col(ci, |r| r.0)),
            median(col(ci, |r| r.1)),
            ratio(0, ci),
            ratio(1, ci),
            no_more(0, ci),
            no_more(1, ci),
            median(col(ci, |r| r.2)),
        );
    }

    // The decision alone, at the target's size: the first decision of one task.
    let (n, t) = if quick { (40, 3) } else { (200, 4) };
    let scene = horizon_task(n, t, 1)?;
    let reps = if quick { 1 } else { 3 };
    let _ = write!(
        md,
        "\nOne decision at N = {n}, T = {t} (the first state of a task), median of {reps}:\n\n| H | branching | decision (ms) |\n|---:|---|---:|\n"
    );
    let mut dcsv = String::from("n,t,h,branching,decision_ms\n");
    for (name, branching) in [
        ("best per region (T)", Branching::BestPerRegion),
        ("all (2T + 2)", Branching::All),
        ("paper (2T)", Branching::Paper),
    ] {
        for h in horizons {
            let opts = PlanOptions { horizon: h, branching, ..PlanOptions::default() };
            let s =
                median_seconds(reps, || decide(&scene, &scene.home(), &opts, &pushgrasp_physics::Rapier::default()));
            let _ = writeln!(md, "| {h} | {name} | {:.0} |", s * 1e3);
            let _ = writeln!(dcsv, "{n},{t},{h},{name},{:.2}", s * 1e3);
        }
    }

    std::fs::create_dir_all(out)?;
    std::fs::write(out.join("horizon.csv"), &csv)?;
    std::fs::write(out.join("horizon-decision.csv"), &dcsv)?;
    std::fs::write(out.join("horizon.md"), &md)?;
    let series = |f: fn(&(f64, f64, f64)) -> f64| -> Vec<Series> {
        configs
            .iter()
            .enumerate()
            .map(|(ci, (name, _))| Series {
                name: name.clone(),
                points: per[ci].iter().enumerate().map(|(k, r)| ((k + 1) as f64, f(r))).collect(),
            })
            .collect()
    };
    let chart = |title: &str, y: &str, s: Vec<Series>| Chart {
        title: title.into(),
        x_label: "task".into(),
        y_label: y.into(),
        series: s,
        log_log: false,
    };
    chart("End-effector transit by planner", "transit (m)", series(|r| r.1)).write(out, "horizon-transit")?;
    chart("Actions by planner", "actions", series(|r| r.0)).write(out, "horizon-actions")?;
    chart("Decision time by planner", "median decision (ms)", series(|r| r.2)).write(out, "horizon-decision")?;
    Ok(md)
}

//! `pushgrasp bench arm`: the arm (FORMATS.md, "Arms") measured as issue 11 asks, and the
//! paper's two experiments rerun on the TX90's layouts (`gen --arm tx90`).
//!
//! 1. The TX90's reachability map (both layers, 2 cm grid) built on one thread, and its
//!    queries: `reach`, the bilinear interpolation, and interpolation refined by IK.
//! 2. One H = 1 decision at N = 200, T = 4 (1.8 cm cubes, the most the TX90's layout takes)
//!    with the arm's reach against the same scene with an annulus of the arm's extent.
//! 3. Pushes and grasps against grasps alone (the paper's sweep, sweep.rs: T = 2, N = 50 to
//!    200, unlabelled and labelled, the TX90 with 2 cm cubes and the UR10 with 5 cm) and the
//!    high-level planner (low level only, H = 1, 2, 3 on C = 2 tasks, T = 2 to 4): actions,
//!    transit and the seconds of arm motion of the plans' joint paths.

use crate::bench::{median, median_seconds};
use crate::bench_scale::cpu_seconds;
use crate::charts::{Chart, Series};
use crate::sweep::{regions_file, regions_note, RatingRule, SweepArm, SWEEP_N};
use crate::table::grouped_header;
use anyhow::{ensure, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use pushgrasp_core::arm::{Arm, ArmReach, Chain, Heights, MapOptions};
use pushgrasp_core::math::{Point, Real};
use pushgrasp_core::Reachability;
use pushgrasp_core::{decide, plan, Branching, PlanOptions};
use pushgrasp_core::{generate_tx90, GenParams, Labels, Shapes};
use pushgrasp_core::{ArmRegions, Plan};
use pushgrasp_core::{ReachDesc, SceneDesc, State, DEFAULT_TOOL};
use pushgrasp_physics::Rapier;
use rand::{Rng, SeedableRng};
use std::fmt::Write as _;
use std::path::Path;

fn bar(len: usize) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    bar.set_style(ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} [{elapsed}]").expect("template"));
    bar
}

pub fn arm(out: &Path, quick: bool) -> Result<String> {
    arm_rated(out, quick, RatingRule::Scene, ArmRegions::Spread)
}

/// [`arm`] with the experiments' plans rated by `rating` (the decision-time comparison keeps
/// the paper's on both sides, so that it measures the reach alone). With the sweep's regions
/// side by side, only the sweep (the one section that depends on where they stand), into
/// `arm-side-by-side.md`.
pub fn arm_rated(out: &Path, quick: bool, rating: RatingRule, regions: ArmRegions) -> Result<String> {
    std::fs::create_dir_all(out)?;
    let mut md = String::new();
    if regions == ArmRegions::Spread {
        md.push_str(&map_speed(quick)?);
        md.push_str(&decision_speed(quick)?);
    }
    md.push_str(&speedup(out, quick, rating, regions)?);
    if regions == ArmRegions::Spread {
        md.push_str(&horizon(out, quick, rating)?);
    }
    std::fs::write(out.join(format!("arm{}.md", regions_file(regions))), &md)?;
    Ok(md)
}

/// The built-in TX90 as `gen --arm tx90` mounts it (base (0, -0.1), home (0, 0.35)).
fn tx90() -> (Arm, Point) {
    (Arm::new(Chain::tx90(), [0.0, -0.1], 0.0, 0.0, DEFAULT_TOOL), Point::new(0.0, 0.35))
}

/// Section 1: the map's build time on one thread and its queries.
fn map_speed(quick: bool) -> Result<String> {
    let (arm, home) = tx90();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let reps = if quick { 1 } else { 5 };
    let mut built = None;
    // CPU seconds of the building thread (on a one-thread pool the layers and branches,
    // built side by side elsewhere, are built one after the other): other processes' load
    // on this shared machine does not count, as it would in wall time.
    let build = pool.install(|| {
        median(
            (0..reps)
                .map(|_| {
                    let (map, s) =
                        cpu_seconds(|| ArmReach::new(arm.clone(), Heights::default(), home, &MapOptions::default()));
                    built = Some(map);
                    s
                })
                .collect(),
        )
    });
    let reach = built.context("the map was not built")?;
    let (lo, hi) = reach.grasp.bounds();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let points: Vec<Point> = (0..if quick { 500 } else { 20_000 })
        .map(|_| Point::new(rng.gen_range(lo.x..hi.x), rng.gen_range(lo.y..hi.y)))
        .collect();
    let inside: Vec<Point> = points.iter().copied().filter(|p| reach.grasp.resolved(p)).collect();
    ensure!(!inside.is_empty(), "no sampled point is in the TX90's resolved set");
    // Per query, over a batch; medians of the batches.
    let per_query = |f: &dyn Fn(&Point) -> bool, pts: &[Point]| {
        median_seconds(if quick { 1 } else { 5 }, || pts.iter().filter(|p| f(p)).count()) / pts.len() as f64
    };
    let t_reach = per_query(&|p| reach.reach(p), &points);
    let t_interp = per_query(&|p| reach.grasp.interpolate(p).is_some(), &inside);
    let refined: Vec<Point> = inside.iter().copied().take(if quick { 100 } else { 2000 }).collect();
    let t_refined = per_query(&|p| reach.joints_at(&reach.grasp, p, None, None).is_some(), &refined);
    // The tip error of the interpolation alone, and after refinement, against the target.
    let mut raw = Vec::new();
    let mut fine = Vec::new();
    for p in &refined {
        let tip_err = |q: &[Real]| {
            let tip = reach.arm.tip(q).point;
            ((tip.x - p.x).powi(2) + (tip.y - p.y).powi(2) + (tip.z - reach.grasp.z).powi(2)).sqrt()
        };
        if let Some(q) = reach.grasp.interpolate(p) {
            raw.push(tip_err(&q) * 1e3);
        }
        if let Some(q) = reach.joints_at(&reach.grasp, p, None, None) {
            fine.push(tip_err(&q) * 1e3);
        }
    }
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let mut s = String::from("## The TX90's map (2 cm grid, both layers, one thread)\n\n");
    let _ = writeln!(s, "| what | median |\n|---|---:|");
    let _ = writeln!(s, "| build (grasp_z and push_z layers), CPU s | {build:.2} |");
    let _ = writeln!(s, "| `reach` query (uniform points over the map's bounds), µs | {:.3} |", t_reach * 1e6);
    let _ = writeln!(s, "| bilinear interpolation (points in the resolved set), µs | {:.3} |", t_interp * 1e6);
    let _ = writeln!(s, "| interpolation refined by IK to 1e-6 m (`joints_at`), µs | {:.1} |", t_refined * 1e6);
    let _ = writeln!(
        s,
        "\nTip error over {} points in the resolved set: interpolation alone median {:.2} mm, max {:.2} mm; refined median {:.4} mm, max {:.4} mm.\n",
        refined.len(),
        median(raw.clone()),
        max(&raw),
        median(fine.clone()),
        max(&fine)
    );
    Ok(s)
}

/// The same scene with an annulus as wide as the arm's reach at `grasp_z`, from the base.
fn annulus_twin(desc: &SceneDesc, scene: &State) -> Result<SceneDesc> {
    let arm = scene.reach().arm().context("not an arm scene")?;
    let base = scene.reach().base();
    let (mut r_lo, mut r_hi) = (f64::INFINITY, 0.0f64);
    for (corner, h, _) in arm.grasp.cells_reached() {
        for (dx, dy) in [(0.0, 0.0), (h, 0.0), (0.0, h), (h, h)] {
            let r = (corner + pushgrasp_core::math::Vector::new(dx, dy) - base).norm();
            r_lo = r_lo.min(r);
            r_hi = r_hi.max(r);
        }
    }
    let mut d = desc.clone();
    d.reach = ReachDesc::Annulus([r_lo.max(0.0), r_hi]);
    Ok(d)
}

/// Section 2: an H = 1 decision with the arm against an annulus of the same extent.
fn decision_speed(quick: bool) -> Result<String> {
    let (n, t, size) = if quick { (40, 2, 0.03) } else { (200, 4, 0.018) };
    let reps = if quick { 1 } else { 5 };
    let mut s = format!("## One H = 1 decision, N = {n}, T = {t}, {:.1} cm cubes: the arm against an annulus of its extent\n\n| seed | arm (ms) | annulus (ms) | ratio |\n|---:|---:|---:|---:|\n", size * 100.0);
    let mut ratios = Vec::new();
    for seed in if quick { 1..=1 } else { 1..=3 } {
        let desc = generate_tx90(&GenParams {
            n,
            regions: t,
            labels: Labels::Unlabelled,
            shapes: Shapes::Cubes,
            size,
            height: None,
            cluster: 0.0,
            seed,
            ..GenParams::default()
        })?;
        let arm = State::new(&desc)?;
        let annulus = State::new(&annulus_twin(&desc, &arm)?)?;
        // One rating on both sides (the arm's default would rate by time, the annulus's not).
        let opts = RatingRule::Paper.apply(PlanOptions::default());
        ensure!(decide(&arm, &arm.home(), &opts, &Rapier::default()).is_ok(), "no decision (arm, seed {seed})");
        // Alternating, each a fresh simulator (no cache across repeats).
        let (mut ta, mut tn) = (Vec::new(), Vec::new());
        for _ in 0..reps {
            ta.push(median_seconds(1, || decide(&arm, &arm.home(), &opts, &Rapier::default())));
            tn.push(median_seconds(1, || decide(&annulus, &annulus.home(), &opts, &Rapier::default())));
        }
        let (a, b) = (median(ta), median(tn));
        ratios.push(a / b);
        let _ = writeln!(s, "| {seed} | {:.0} | {:.0} | {:.2}x |", a * 1e3, b * 1e3, a / b);
    }
    let _ = writeln!(s, "\nMedian ratio, arm / annulus: {:.2}x.\n", median(ratios));
    Ok(s)
}

/// One plan's figures.
#[derive(Clone, Copy)]
struct Figures {
    actions: f64,
    transit: f64,
    duration: f64,
    solved: bool,
}

impl Figures {
    fn of(p: &Plan) -> Figures {
        Figures { actions: p.steps.len() as f64, transit: p.transit(), duration: p.duration(), solved: p.solved() }
    }
}

/// Section 3a: the paper's first experiment on both arms' T = 2 layouts (sweep.rs): N = 50
/// to 200, C = 1 and C = N, three seeds, the TX90 with 2 cm cubes, the UR10 with 5 cm.
fn speedup(out: &Path, quick: bool, rating: RatingRule, regions: ArmRegions) -> Result<String> {
    let sizes: Vec<usize> = if quick { vec![12] } else { SWEEP_N.to_vec() };
    let seeds: &[u64] = if quick { &[1] } else { &[1, 2, 3] };
    let labelling: &[(&str, Labels)] = if quick {
        &[("unlabelled", Labels::Unlabelled)]
    } else {
        &[("unlabelled", Labels::Unlabelled), ("labelled", Labels::Labelled)]
    };
    let bar = bar(SweepArm::ALL.len() * sizes.len() * seeds.len() * labelling.len());
    let mut md = format!("## Pushes and grasps against grasps alone, T = 2{}: TX90 with 2 cm cubes, UR10 with 5 cm cubes\n\n| arm | labels | N | seed | actions (full) | actions (grasps) | ratio | arm time (full, s) | arm time (grasps, s) | ratio | transit (full, m) | transit (grasps, m) | ratio | solved |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n", regions_note(regions));
    let mut csv = String::from("arm,size,labels,n,seed,actions_full,actions_grasp,duration_full,duration_grasp,transit_full,transit_grasp,solved_full,solved_grasp\n");
    let mut rows: Vec<(SweepArm, &str, usize, Figures, Figures)> = Vec::new();
    for arm in SweepArm::ALL {
        for &(name, labels) in labelling {
            for &n in &sizes {
                for &seed in seeds {
                    bar.set_message(format!("{} {name} N = {n} seed {seed}", arm.name()));
                    let scene = State::new(&arm.scene(n, labels, seed, regions)?)?;
                    let full = Figures::of(&plan(&scene, &rating.apply(PlanOptions::default()), &Rapier::default()));
                    let grasp = Figures::of(&plan(
                        &scene,
                        &rating.apply(PlanOptions { grasp_only: true, ..PlanOptions::default() }),
                        &Rapier::default(),
                    ));
                    ensure!(full.solved && grasp.solved, "{} {name} N = {n} seed {seed}: not solved", arm.name());
                    let _ = writeln!(
                        md,
                        "| {} | {name} | {n} | {seed} | {} | {} | {:.2}x | {:.1} | {:.1} | {:.2}x | {:.2} | {:.2} | {:.2}x | both |",
                        arm.name(),
                        full.actions,
                        grasp.actions,
                        grasp.actions / full.actions.max(1.0),
                        full.duration,
                        grasp.duration,
                        grasp.duration / full.duration.max(1e-9),
                        full.transit,
                        grasp.transit,
                        grasp.transit / full.transit.max(1e-9)
                    );
                    let _ = writeln!(
                        csv,
                        "{},{},{name},{n},{seed},{},{},{:.3},{:.3},{:.4},{:.4},{},{}",
                        arm.name(),
                        arm.size(),
                        full.actions,
                        grasp.actions,
                        full.duration,
                        grasp.duration,
                        full.transit,
                        grasp.transit,
                        full.solved,
                        grasp.solved
                    );
                    rows.push((arm, name, n, full, grasp));
                    bar.inc(1);
                }
            }
        }
    }
    bar.finish_and_clear();
    let ratio = |f: fn(&Figures) -> f64, arm: SweepArm, name: &str| {
        median(rows.iter().filter(|r| r.0 == arm && r.1 == name).map(|r| f(&r.4) / f(&r.3).max(1e-9)).collect())
    };
    md.push_str(
        "\n| arm | labels | median ratio of actions, grasps / full | of arm time | of transit |\n|---|---|---:|---:|---:|\n",
    );
    for arm in SweepArm::ALL {
        for &(name, _) in labelling {
            let _ = writeln!(
                md,
                "| {} | {name} | {:.2}x | {:.2}x | {:.2}x |",
                arm.name(),
                ratio(|f| f.actions, arm, name),
                ratio(|f| f.duration, arm, name),
                ratio(|f| f.transit, arm, name)
            );
        }
    }
    md.push('\n');
    std::fs::write(out.join(format!("arm-speedup{}.csv", regions_file(regions))), &csv)?;
    for arm in SweepArm::ALL {
        for (what, file, y, f) in [
            ("seconds of arm motion", "duration", "arm time (s)", (|f: &Figures| f.duration) as fn(&Figures) -> f64),
            ("actions", "actions", "actions", |f: &Figures| f.actions),
        ] {
            let mut series = Vec::new();
            for &(name, _) in labelling {
                for (planner, full) in [("grasps and pushes", true), ("grasps only", false)] {
                    let points = sizes
                        .iter()
                        .map(|&n| {
                            let v: Vec<f64> = rows
                                .iter()
                                .filter(|r| r.0 == arm && r.1 == name && r.2 == n)
                                .map(|r| if full { f(&r.3) } else { f(&r.4) })
                                .collect();
                            (n as f64, v.iter().sum::<f64>() / v.len().max(1) as f64)
                        })
                        .collect();
                    series.push(Series { name: format!("{name}, {planner}"), points });
                }
            }
            Chart {
                title: format!(
                    "{} ({} cm cubes, T = 2{}): {what} to sort (mean over seeds)",
                    arm.name(),
                    arm.size() * 100.0,
                    regions_note(regions)
                ),
                x_label: "objects N".into(),
                y_label: y.into(),
                series,
                log_log: false,
            }
            .write(out, &format!("arm-speedup{}-{}-{file}", regions_file(regions), arm.name().to_lowercase()))?;
        }
    }
    Ok(md)
}

/// Section 3b: the paper's second experiment (C = 2, 80/20) on the TX90's layouts.
fn horizon(out: &Path, quick: bool, rating: RatingRule) -> Result<String> {
    let tasks = if quick { 1 } else { 6 };
    let configs: Vec<(String, PlanOptions)> =
        std::iter::once(("low level only".to_string(), PlanOptions { low_level_only: true, ..PlanOptions::default() }))
            .chain((1..=3).map(|h| {
                (
                    format!("H = {h}"),
                    PlanOptions { horizon: h, branching: Branching::BestPerRegion, ..PlanOptions::default() },
                )
            }))
            .map(|(name, o)| (name, rating.apply(o)))
            .collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let params: Vec<(usize, usize, u64)> = (0..tasks)
        .map(|k| if quick { (12, 2, 100) } else { (rng.gen_range(20..=30), rng.gen_range(2..=4usize), 100 + k as u64) })
        .collect();
    let bar = bar(tasks * configs.len());
    let names: Vec<&str> = configs.iter().map(|(name, _)| name.as_str()).collect();
    let mut md = String::from("## The high-level planner on the TX90's layouts (C = 2, 80/20)\n\n");
    md.push_str(&grouped_header(&["task", "N", "T"], &names, &["actions", "arm s", "transit m"]));
    let mut csv = String::from("task,n,t,planner,actions,duration,transit,solved\n");
    let mut per: Vec<Vec<Figures>> = vec![Vec::new(); configs.len()];
    for (k, &(n, t, seed)) in params.iter().enumerate() {
        let desc = generate_tx90(&GenParams {
            n,
            regions: t,
            labels: Labels::Mixed,
            shapes: Shapes::Cubes,
            seed,
            ..GenParams::default()
        })?;
        let scene = State::new(&desc)?;
        let _ = write!(md, "| {} | {n} | {t} |", k + 1);
        for (ci, (name, opts)) in configs.iter().enumerate() {
            bar.set_message(format!("task {} (N = {n}, T = {t}), {name}", k + 1));
            let f = Figures::of(&plan(&scene, opts, &Rapier::default()));
            ensure!(f.solved, "task {} (N = {n}, T = {t}) not solved by {name}", k + 1);
            let _ = write!(md, " {} | {:.1} | {:.2} |", f.actions, f.duration, f.transit);
            let _ =
                writeln!(csv, "{},{n},{t},{name},{},{:.3},{:.4},{}", k + 1, f.actions, f.duration, f.transit, f.solved);
            per[ci].push(f);
            bar.inc(1);
        }
        md.push('\n');
    }
    bar.finish_and_clear();
    md.push_str("\n| planner | median actions | median arm time (s) | median transit (m) | median arm-time ratio, low level only / this |\n|---|---:|---:|---:|---:|\n");
    for (ci, (name, _)) in configs.iter().enumerate() {
        let _ = writeln!(
            md,
            "| {name} | {:.1} | {:.1} | {:.2} | {:.2}x |",
            median(per[ci].iter().map(|f| f.actions).collect()),
            median(per[ci].iter().map(|f| f.duration).collect()),
            median(per[ci].iter().map(|f| f.transit).collect()),
            median(per[0].iter().zip(&per[ci]).map(|(a, b)| a.duration / b.duration.max(1e-9)).collect()),
        );
    }
    md.push('\n');
    std::fs::write(out.join("arm-horizon.csv"), &csv)?;
    Ok(md)
}

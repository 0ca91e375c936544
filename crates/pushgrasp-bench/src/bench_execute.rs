//! `pushgrasp bench execute`: the paper's first experiment executed in the 3D world
//! (crates/pushgrasp-world3d), closed loop: pushes and grasps against grasps alone on the
//! paper's sweep (sweep.rs: T = 2, N = 50 to 200, the TX90 with 2 cm cubes and the UR10 with
//! 5 cm cubes), C = 1 and C = N, three seeds. Reports actions, execution time (simulated seconds of arm motion), transit,
//! lost and knocked objects; per push the 2D prediction (the planner's predicted state)
//! against the 3D outcome; and the world's speed: simulated over wall seconds on an
//! N = 100 TX90 scene (2.5 cm cubes), and a closed loop's
//! wall time in 3D against the same loop in the planner's own 2D physics. The sweep's loops
//! run side by side (the CSV in the sweep's order), so its wall-second columns are each
//! loop's wall time under the others' load.

use crate::bench::mean;
use crate::charts::{Chart, Series};
use crate::sweep::{regions_file, regions_note, RatingRule, SweepArm, SWEEP_N};
use anyhow::{anyhow, Result};
use pushgrasp_core::{
    generate_tx90, Action, ArmRegions, GenParams, Labels, PlanOptions, ReachDesc, SceneDesc, Session, Simulator, State,
};
use pushgrasp_physics::Rapier;
use pushgrasp_world3d::{closed_loop, Summary, World, WorldOptions};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// An object counts as moved by a push when the prediction or the world moved it this far (m).
const MOVED: f64 = 1e-3;

struct Run {
    arm: SweepArm,
    labels: &'static str,
    n: usize,
    seed: u64,
    grasp_only: bool,
    s: Summary,
}

fn quantile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// The position errors of the objects each push moved, and each push's |J error|.
fn push_errors<'a>(runs: impl Iterator<Item = &'a Run>) -> (Vec<f64>, Vec<f64>) {
    let (mut pos, mut j) = (Vec::new(), Vec::new());
    for r in runs {
        for p in &r.s.push_records {
            for ((a, q), b) in p.after.iter().zip(&p.predicted).zip(&p.before) {
                if (a.point() - b.point()).norm() > MOVED || (q.point() - b.point()).norm() > MOVED {
                    pos.push((a.point() - q.point()).norm());
                }
            }
            j.push((p.cost - p.predicted_cost).abs());
        }
    }
    (pos, j)
}

fn scene_of(desc: &SceneDesc) -> Result<State> {
    State::new(desc).map_err(|e| anyhow!("generated scene invalid: {e}"))
}

/// This thread's CPU seconds (bench scale's clock, 0 where /proc has none): on a machine
/// shared with other work, what one free core would take.
fn thread_cpu() -> f64 {
    crate::bench_scale::thread_cpu().unwrap_or(0.0)
}

/// The closed loop in 3D (`serial`: planning on this thread too, the world timed by this
/// thread's CPU time).
fn run3d(scene: &State, grasp_only: bool, rating: RatingRule) -> Result<Summary> {
    run3d_with(scene, grasp_only, false, rating)
}

fn run3d_with(scene: &State, grasp_only: bool, serial: bool, rating: RatingRule) -> Result<Summary> {
    let mut world = World::new(scene, &WorldOptions::default()).map_err(|e| anyhow!("{e}"))?;
    if serial {
        world.set_clock(thread_cpu);
    }
    let opts = rating.apply(PlanOptions {
        grasp_only,
        record_time: false,
        parallel: !serial,
        reach_margin: pushgrasp_world3d::CLOSED_LOOP_REACH_MARGIN,
        reach_margin_per_metre: pushgrasp_world3d::CLOSED_LOOP_REACH_MARGIN_PER_METRE,
        ..PlanOptions::default()
    });
    let max = opts.max_actions;
    let mut session = Session::new(scene.clone(), opts, Rapier::default());
    Ok(closed_loop(&mut world, &mut session, max))
}

/// The same closed loop in the planner's own 2D world (a grasp sets its object down as
/// planned, a push is played by rapier2d as the planner plays it): (actions, wall seconds).
fn run2d(scene: &State, grasp_only: bool, rating: RatingRule) -> Result<(usize, f64)> {
    let t0 = thread_cpu();
    let opts = rating.apply(PlanOptions {
        grasp_only,
        record_time: false,
        parallel: false,
        reach_margin: pushgrasp_world3d::CLOSED_LOOP_REACH_MARGIN,
        reach_margin_per_metre: pushgrasp_world3d::CLOSED_LOOP_REACH_MARGIN_PER_METRE,
        ..PlanOptions::default()
    });
    let world = Rapier::default();
    let mut session = Session::new(scene.clone(), opts, Rapier::default());
    let mut actions = 0;
    while let Ok((o, _)) = session.decide() {
        let state = session.scene().clone();
        let poses = match o.action {
            Action::Push { start, direction, distance } => world.push(&state, start, direction, distance),
            Action::Grasp { .. } => o.state,
        };
        actions += 1;
        if session.update(&poses, None).is_err() || actions >= 1000 {
            break;
        }
    }
    Ok((actions, thread_cpu() - t0))
}

pub fn execute(out: &Path, quick: bool) -> Result<String> {
    execute_labels(out, quick, "both", RatingRule::Scene, ArmRegions::Spread)
}

/// [`execute`] over the labellings `which` names (`unlabelled`, `labelled` or `both`), the
/// plans rated by `rating`, the regions placed as `regions` says.
pub fn execute_labels(out: &Path, quick: bool, which: &str, rating: RatingRule, regions: ArmRegions) -> Result<String> {
    let all: &[(&str, Labels)] = &[("C = 1", Labels::Unlabelled), ("C = N", Labels::Labelled)];
    let labellings: &[(&str, Labels)] = match which {
        "both" => all,
        "unlabelled" => &all[..1],
        "labelled" => &all[1..],
        other => return Err(anyhow!("--labels {other:?}: expected unlabelled, labelled or both")),
    };
    // Quick: C = 1 alone.
    let labellings = if quick { &all[..1] } else { labellings };
    let seeds: &[u64] = if quick { &[1] } else { &[1, 2, 3] };
    let mut runs: Vec<Run> = Vec::new();
    let mut csv = String::from(
        "arm,size,labels,n,seed,planner,solved,actions,grasps,pushes,duration_s,transit_m,final_cost,lost,knocked,missed_grasps,world_wall_s,planning_wall_s\n",
    );
    // Quick: one small TX90 scene (CI runs it); else the paper's sweep on both arms.
    let arms: &[SweepArm] = if quick { &[SweepArm::Tx90] } else { &SweepArm::ALL };
    let sizes: Vec<usize> = if quick { vec![6] } else { SWEEP_N.to_vec() };
    // Every loop is independent: scenes made in the sweep's order, the loops run side by
    // side (rayon), their results collected in that order, so the output does not depend on
    // which loop finishes first.
    let mut jobs: Vec<(SweepArm, &'static str, usize, u64, bool, State)> = Vec::new();
    for &arm in arms {
        for &(lname, labels) in labellings {
            for &n in &sizes {
                for &seed in seeds {
                    let scene = scene_of(&arm.scene(n, labels, seed, regions)?)?;
                    for grasp_only in [false, true] {
                        jobs.push((arm, lname, n, seed, grasp_only, scene.clone()));
                    }
                }
            }
        }
    }
    let summaries: Vec<Result<Summary>> = jobs
        .par_iter()
        .map(|(arm, lname, n, seed, grasp_only, scene)| {
            let s = run3d(scene, *grasp_only, rating);
            eprintln!(
                "bench execute: {} {lname} N = {n} seed {seed} {} done",
                arm.name(),
                if *grasp_only { "grasps" } else { "full" }
            );
            s
        })
        .collect();
    for ((arm, lname, n, seed, grasp_only, _), s) in jobs.into_iter().zip(summaries) {
        let s = s?;
        let _ = writeln!(
            csv,
            "{},{},{lname},{n},{seed},{},{},{},{},{},{:.3},{:.4},{:.5},{},{},{},{:.3},{:.3}",
            arm.name(),
            arm.size(),
            if grasp_only { "grasps" } else { "full" },
            s.solved,
            s.actions,
            s.grasps,
            s.pushes,
            s.duration,
            s.transit,
            s.final_cost,
            s.lost.len(),
            s.knocked.len(),
            s.missed_grasps,
            s.world_seconds,
            s.planning_seconds
        );
        runs.push(Run { arm, labels: lname, n, seed, grasp_only, s });
    }
    let mut md = format!(
        "Closed loop in the 3D world (rapier3d, the arm's links, suction and bar), T = 2{}, the TX90 with 2 cm \
         cubes and the UR10 with 5 cm cubes (sweep.rs), means over seeds. Execution time: simulated seconds of \
         arm motion.\n\n\
         | arm | labels | N | seeds | actions (full) | actions (grasps) | time (full, s) | time (grasps, s) | time ratio | transit (full, m) | transit (grasps, m) | solved | lost | knocked |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|\n",
        regions_note(regions)
    );
    for (&arm, &(lname, _)) in arms.iter().flat_map(|a| labellings.iter().map(move |l| (a, l))) {
        let mut ns: Vec<usize> = runs.iter().filter(|r| r.arm == arm && r.labels == lname).map(|r| r.n).collect();
        ns.dedup();
        for n in ns {
            let all = &runs;
            let pick = move |g: bool| {
                all.iter().filter(move |r| r.arm == arm && r.labels == lname && r.n == n && r.grasp_only == g)
            };
            let f = |g: bool, v: fn(&Summary) -> f64| mean(pick(g).map(|r| v(&r.s)));
            let solved = pick(false).chain(pick(true)).filter(|r| r.s.solved).count();
            let total = pick(false).chain(pick(true)).count();
            let lost: usize = pick(false).chain(pick(true)).map(|r| r.s.lost.len()).sum();
            let knocked: usize = pick(false).chain(pick(true)).map(|r| r.s.knocked.len()).sum();
            let (tf, tg) = (f(false, |s| s.duration), f(true, |s| s.duration));
            let _ = writeln!(
                md,
                "| {} | {lname} | {n} | {} | {:.1} | {:.1} | {tf:.1} | {tg:.1} | {:.2}x | {:.2} | {:.2} | {solved}/{total} | {lost} | {knocked} |",
                arm.name(),
                pick(false).count(),
                f(false, |s| s.actions as f64),
                f(true, |s| s.actions as f64),
                tg / tf.max(1e-9),
                f(false, |s| s.transit),
                f(true, |s| s.transit),
            );
        }
    }
    let (pos, jerr) = push_errors(runs.iter());
    let pushes: usize = runs.iter().map(|r| r.s.pushes).sum();
    let _ = writeln!(
        md,
        "\nPushes: {pushes} (all runs). The 2D prediction against the 3D outcome, over the objects each push moved \
         ({} object-pushes): position error median {:.1} mm, 90th percentile {:.1} mm; |J error| per push median {:.4}, \
         90th percentile {:.4}. The closed loop plans every next action from the observed 3D poses, so a push's error \
         is corrected by the actions after it.",
        pos.len(),
        quantile(&pos, 0.5) * 1e3,
        quantile(&pos, 0.9) * 1e3,
        quantile(&jerr, 0.5),
        quantile(&jerr, 0.9)
    );
    let mut pcsv =
        String::from("arm,labels,n,seed,push,moved_objects,median_error_m,max_error_m,predicted_cost,cost\n");
    for r in &runs {
        for (k, p) in r.s.push_records.iter().enumerate() {
            let (e, _) = push_errors(std::iter::once(&Run {
                arm: r.arm,
                labels: r.labels,
                n: r.n,
                seed: r.seed,
                grasp_only: r.grasp_only,
                s: Summary { push_records: vec![p.clone()], ..r.s.clone() },
            }));
            let _ = writeln!(
                pcsv,
                "{},{},{},{},{k},{},{:.5},{:.5},{:.5},{:.5}",
                r.arm.name(),
                r.labels,
                r.n,
                r.seed,
                e.len(),
                quantile(&e, 0.5),
                e.iter().copied().fold(0.0, f64::max),
                p.predicted_cost,
                p.cost
            );
        }
    }

    // Speed: N = 100 (2.5 cm cubes, grasp_z at their top), or the quick scene.
    let (sn, size) = if quick { (6, 0.05) } else { (100, 0.025) };
    let mut desc = generate_tx90(&GenParams { n: sn, size, seed: 1, ..GenParams::default() })?;
    if let ReachDesc::Arm(a) = &mut desc.reach {
        a.grasp_z = Some(size);
    }
    let scene = scene_of(&desc)?;
    eprintln!("bench execute: speed, N = {sn}");
    let t0 = Instant::now();
    let c0 = thread_cpu();
    let s3 = run3d_with(&scene, false, true, rating)?;
    let (wall3, cpu3) = (t0.elapsed().as_secs_f64(), thread_cpu() - c0);
    let (a2, cpu2) = run2d(&scene, false, rating)?;
    let _ = writeln!(
        md,
        "\nSpeed, closed loop of `gen --arm tx90 --n {sn} --size {size}` (grasp_z {size}), grasps and pushes, \
         everything on one thread and timed by that thread's CPU time (the machine is shared): {} actions, \
         {:.1} s simulated (arm motion and settling) in {:.2} s of the world's CPU time: {:.1}x real time \
         (planning excluded). The whole loop took {cpu3:.2} s of CPU ({wall3:.2} s wall) in 3D against \
         {cpu2:.2} s ({a2} actions) in the planner's own 2D physics: {:.2}x. Solved: {}, lost {}, knocked {}.",
        s3.actions,
        s3.simulated,
        s3.world_seconds,
        s3.simulated / s3.world_seconds.max(1e-9),
        cpu3 / cpu2.max(1e-9),
        s3.solved,
        s3.lost.len(),
        s3.knocked.len()
    );

    std::fs::create_dir_all(out)?;
    let sfx = regions_file(regions);
    std::fs::write(out.join(format!("execute{sfx}.csv")), &csv)?;
    std::fs::write(out.join(format!("execute{sfx}-pushes.csv")), &pcsv)?;
    std::fs::write(out.join(format!("execute{sfx}.md")), &md)?;
    for &arm in arms {
        let mut series = Vec::new();
        for &(lname, _) in labellings {
            for (pname, g) in [("grasps and pushes", false), ("grasps only", true)] {
                let mut ns: Vec<usize> =
                    runs.iter().filter(|r| r.arm == arm && r.labels == lname).map(|r| r.n).collect();
                ns.dedup();
                let points = ns
                    .iter()
                    .map(|&n| {
                        let v =
                            runs.iter().filter(|r| r.arm == arm && r.labels == lname && r.n == n && r.grasp_only == g);
                        (n as f64, mean(v.map(|r| r.s.duration)))
                    })
                    .collect();
                series.push(Series { name: format!("{lname}, {pname}"), points });
            }
        }
        let file = if quick {
            format!("execute{sfx}-duration")
        } else {
            format!("execute{sfx}-duration-{}", arm.name().to_lowercase())
        };
        Chart {
            title: format!(
                "{} ({} cm cubes{}): execution time in 3D, closed loop (mean over seeds)",
                arm.name(),
                arm.size() * 100.0,
                regions_note(regions)
            ),
            x_label: "objects N".into(),
            y_label: "arm motion (simulated s)".into(),
            series,
            log_log: false,
        }
        .write(out, &file)?;
    }
    Ok(md)
}

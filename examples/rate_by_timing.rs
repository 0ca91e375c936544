//! The measurements behind docs/results/rate-by.md's choice of the Cartesian estimate
//! (`pushgrasp_core::seconds_in`) over the arm's real joint paths for J_rate by time:
//! what building a joint path (`arm::motion::step_motion`) for every candidate of one
//! H = 1 decision would add to the decision, and how far the estimate is from the real
//! `duration` of a plan's steps.
//!
//! `cargo run --release --example rate_by_timing -- SCENE.json [PLAN_SCENE.json ...]`:
//! the first scene's root decision is timed; every scene (the first included) is planned
//! by time and its steps' real durations are set against the estimate.

use pushgrasp_core::arm::motion::{home_joints, step_motion};
use pushgrasp_core::seconds_in;
use pushgrasp_core::Cost;
use pushgrasp_core::{candidate_outcomes, decide, plan, ActionSet, PlanOptions, RateBy};
use pushgrasp_physics::Rapier;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

fn main() {
    let paths: Vec<String> = std::env::args().skip(1).collect();
    assert!(!paths.is_empty(), "usage: rate_by_timing SCENE.json [SCENE.json ...]");
    let read = |p: &str| pushgrasp_json::read_scene(&std::fs::read_to_string(p).expect("readable")).expect("a scene");
    let reps = 5;

    let scene = read(&paths[0]);
    let arm = scene.reach().arm().expect("an arm scene");
    let home = scene.home();
    let from = home_joints(arm, &home).expect("home is reachable");
    let cost = Cost::of(&scene).expect("a cost");
    for parallel in [true, false] {
        let opts = PlanOptions { rate_by: Some(RateBy::Time), record_time: false, parallel, ..PlanOptions::default() };
        let mut decision = Vec::new();
        let mut paths_s = Vec::new();
        let mut count = 0;
        for _ in 0..reps {
            let t = Instant::now();
            decide(&scene, &home, &opts, &Rapier::default()).expect("an action");
            decision.push(t.elapsed().as_secs_f64());
            // The candidates a real-duration J_rate would time: those that lower J.
            let all = candidate_outcomes(&scene, &cost, &home, &opts, &Rapier::default(), ActionSet::WithRunnersUp);
            let eps = pushgrasp_core::progress_eps(cost.total);
            let lowering: Vec<_> = all.iter().filter(|o| o.cost_after < cost.total - eps).collect();
            count = lowering.len();
            let t = Instant::now();
            for o in &lowering {
                let _ = step_motion(arm, &from, &o.action, &opts.motion);
            }
            paths_s.push(t.elapsed().as_secs_f64());
        }
        let (d, p) = (median(decision), median(paths_s));
        println!(
            "decision (parallel {parallel}): median {d:.4} s; joint paths of its {count} candidates (serial): \
             median {p:.4} s; (decision + paths) / decision = {:.2}x",
            (d + p) / d
        );
    }

    let mut ratios = Vec::new();
    for p in &paths {
        let scene = read(p);
        for by in [RateBy::Transit, RateBy::Time] {
            // The rating alone (no κ, no refill, which an arm's defaults add).
            let opts = PlanOptions {
                rate_by: Some(by),
                per_misplaced: Some(0.0),
                refill_runners_up: Some(false),
                record_time: false,
                ..PlanOptions::default()
            };
            let plan = plan(&scene, &opts, &Rapier::default());
            let mut ee = scene.home();
            let mut r = Vec::new();
            for s in &plan.steps {
                let real = s.motion.as_ref().expect("an arm step has a joint path").duration();
                r.push(real / seconds_in(&scene, &s.action, &ee, &opts.motion));
                ee = s.action.end();
            }
            println!(
                "{p} {by:?}: {} steps, real / estimate median {:.3}, max {:.3}, min {:.3}",
                r.len(),
                median(r.clone()),
                r.iter().copied().fold(0.0, f64::max),
                r.iter().copied().fold(f64::INFINITY, f64::min)
            );
            ratios.extend(r);
        }
    }
    println!(
        "all {} steps: real / estimate median {:.3}, max {:.3}, min {:.3}",
        ratios.len(),
        median(ratios.clone()),
        ratios.iter().copied().fold(0.0, f64::max),
        ratios.iter().copied().fold(f64::INFINITY, f64::min)
    );
}

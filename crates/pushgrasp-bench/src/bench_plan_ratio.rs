//! `pushgrasp bench plan-ratio`: issue 22's decision-time target, "a dense labelled N = 200
//! decision (annulus) at most 3x a scattered unlabelled one, as medians over whole plans in
//! one bench run".
//!
//! Six whole plans, `plan --serial` as the CLI makes them: `gen --n 200 --regions 2
//! --cluster 0.5` (scattered unlabelled) and `--labels labelled --cluster 1.0` (dense
//! labelled), seeds 1-3, each on a fresh simulator. The two kinds alternate seed by seed,
//! so that a change in the machine's load falls on both. Each decision is timed by this
//! thread's CPU time (the plan runs on it alone, `parallel: false`) from one step to the
//! next through `plan_with`'s step observer: the decision and the execution of its action
//! (a cache hit in physics). The six plans are made [`ROUNDS`] times over (each the same
//! plan every round, checked), and each decision's seconds are its median over the rounds.
//! Reported: each decision's seconds (CSV), each plan's median, the median of the plans'
//! medians per kind and their ratio (the target), beside the ratios over every decision and
//! of the mean decision, and each round's own ratio. `--quick` plans N = 50, seed 1, once.

use crate::bench::{mean, median};
use crate::bench_scale::{scene, thread_cpu, Kind, KINDS as SCALE_KINDS};
use crate::table::Row;
use anyhow::{ensure, Result};
use pushgrasp_core::{plan_with, Action, Control, PlanOptions, State, Step};
use std::cell::RefCell;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// The two kinds the target compares: bench scale's scattered unlabelled and dense labelled.
const KINDS: [&Kind; 2] = [&SCALE_KINDS[0], &SCALE_KINDS[3]];

/// One whole plan's decisions: each one's seconds, the plan's actions and transit, solved.
#[derive(Clone)]
struct Planned {
    seconds: Vec<f64>,
    actions: Vec<&'static str>,
    transit: f64,
    solved: bool,
}

/// This thread's CPU seconds where /proc tells, else wall seconds since `origin`.
fn now(origin: &Instant) -> f64 {
    thread_cpu().unwrap_or_else(|| origin.elapsed().as_secs_f64())
}

/// Plans `scene` whole on this thread, timing each decision from the last step's end (the
/// plan's start for the first) to its own.
fn whole_plan(scene: &State) -> Planned {
    let sim = pushgrasp_physics::Rapier::default();
    let opts = PlanOptions { parallel: false, ..PlanOptions::default() };
    let origin = Instant::now();
    let marks = RefCell::new(vec![now(&origin)]);
    let on_step = |_: &Step| marks.borrow_mut().push(now(&origin));
    let plan = plan_with(scene, &opts, &sim, Control { on_step: Some(&on_step), stop: None });
    let marks = marks.into_inner();
    Planned {
        seconds: marks.windows(2).map(|w| w[1] - w[0]).collect(),
        actions: plan
            .steps
            .iter()
            .map(|s| if matches!(s.action, Action::Push { .. }) { "push" } else { "grasp" })
            .collect(),
        transit: plan.steps.iter().map(|s| s.transit).sum(),
        solved: plan.solved(),
    }
}

/// Rounds of the full run. One plan's decisions varied by half in CPU time from one
/// run to the next on an otherwise idle machine (scattered seed 1's median 0.040 and 0.062
/// s, session 26), more than the target's margin; the plans are deterministic, so each
/// decision is timed in every round and its median taken.
const ROUNDS: usize = 5;

/// Each plan of `rounds` (the same plan in every round: checked) with each decision's
/// seconds the median over the rounds.
fn median_over_rounds(rounds: Vec<Planned>) -> Planned {
    let mut rounds = rounds.into_iter();
    let first = rounds.next().expect("at least one round");
    let mut per_step: Vec<Vec<f64>> = first.seconds.iter().map(|&s| vec![s]).collect();
    for r in rounds {
        for (v, s) in per_step.iter_mut().zip(r.seconds) {
            v.push(s);
        }
    }
    Planned { seconds: per_step.into_iter().map(median).collect(), ..first }
}

/// Per kind: the median of the plans' medians, the median over every decision, the mean.
fn figures(plans: &[Planned]) -> [f64; 3] {
    let every: Vec<f64> = plans.iter().flat_map(|p| p.seconds.iter().copied()).collect();
    [median(plans.iter().map(|p| median(p.seconds.clone())).collect()), median(every.clone()), mean(every)]
}

pub fn plan_ratio(out: &Path, quick: bool) -> Result<String> {
    let (n, seeds, rounds) = if quick { (50, 1..=1u64, 1) } else { (200, 1..=3u64, ROUNDS) };
    // planned[k][s][r]: kind k, seed s, round r.
    let mut planned: Vec<Vec<Vec<Planned>>> =
        KINDS.iter().map(|_| seeds.clone().map(|_| Vec::new()).collect()).collect();
    for _ in 0..rounds {
        for (s, seed) in seeds.clone().enumerate() {
            for (k, kind) in KINDS.iter().enumerate() {
                let p = whole_plan(&scene(n, kind.labels, kind.cluster, seed)?);
                ensure!(p.solved, "{} seed {seed}: the plan is not solved", kind.name);
                ensure!(p.seconds.len() == p.actions.len(), "{} seed {seed}: a decision not timed", kind.name);
                if let Some(first) = planned[k][s].first() {
                    ensure!(
                        first.actions == p.actions && first.transit.to_bits() == p.transit.to_bits(),
                        "{} seed {seed}: the plan differs from one round to the next",
                        kind.name
                    );
                }
                planned[k][s].push(p);
            }
        }
    }
    // Each round's own ratio, to show how far one run's would stray.
    let round_ratios: Vec<f64> = (0..rounds)
        .map(|r| {
            let kind = |k: usize| figures(&planned[k].iter().map(|v| v[r].clone()).collect::<Vec<_>>())[0];
            kind(1) / kind(0)
        })
        .collect();
    let planned: Vec<Vec<Planned>> =
        planned.into_iter().map(|kind| kind.into_iter().map(median_over_rounds).collect()).collect();
    let mut csv = String::from("kind,seed,step,action,cpu_seconds\n");
    for (kind, plans) in KINDS.iter().zip(&planned) {
        for (seed, p) in seeds.clone().zip(plans) {
            for (step, (s, a)) in p.seconds.iter().zip(&p.actions).enumerate() {
                let _ = writeln!(csv, "{},{seed},{step},{a},{s:.6}", kind.name);
            }
        }
    }
    let mut md = format!(
        "Whole plans at N = {n}, T = 2, `plan --serial` (one thread), seeds {}..={}, {rounds} round(s): each \
         decision's CPU time on its thread, from one step to the next, its median over the rounds.\n\n",
        seeds.start(),
        seeds.end()
    );
    md.push_str(
        "| scene | seed | actions (pushes) | transit (m) | median decision (s) | mean decision (s) | plan (s) |\n\
         |---|---:|---:|---:|---:|---:|---:|\n",
    );
    let mut summary = String::from("kind,median_of_plan_medians_s,median_decision_s,mean_decision_s\n");
    let mut by_kind: Vec<[f64; 3]> = Vec::new();
    for (kind, plans) in KINDS.iter().zip(&planned) {
        for (seed, p) in seeds.clone().zip(plans) {
            let pushes = p.actions.iter().filter(|&&a| a == "push").count();
            let row = Row::default()
                .same(kind.name)
                .same(seed)
                .cell(format!("{} ({pushes})", p.actions.len()), p.actions.len())
                .num(p.transit, 1, 3)
                .num(median(p.seconds.clone()), 3, 6)
                .num(mean(p.seconds.iter().copied()), 3, 6)
                .num(p.seconds.iter().sum(), 1, 3);
            md.push_str(&row.md());
        }
        let f = figures(plans);
        let _ = writeln!(summary, "{},{:.6},{:.6},{:.6}", kind.name, f[0], f[1], f[2]);
        by_kind.push(f);
    }
    let ratio = |i: usize| by_kind[1][i] / by_kind[0][i];
    let _ = writeln!(
        md,
        "\nMedian of the plans' medians: {:.3} s dense labelled against {:.3} s scattered unlabelled, \
         **{:.2}x** (issue 22's target: at most 3x). Over every decision {:.2}x; the mean decision {:.2}x.",
        by_kind[1][0],
        by_kind[0][0],
        ratio(0),
        ratio(1),
        ratio(2)
    );
    if rounds > 1 {
        let each: Vec<String> = round_ratios.iter().map(|r| format!("{r:.2}x")).collect();
        let _ = writeln!(md, "\nEach round's own ratio (median of its plans' medians): {}.", each.join(", "));
    }
    let _ = writeln!(summary, "ratio,{:.4},{:.4},{:.4}", ratio(0), ratio(1), ratio(2));
    std::fs::create_dir_all(out)?;
    std::fs::write(out.join("plan-ratio.csv"), &csv)?;
    std::fs::write(out.join("plan-ratio-summary.csv"), &summary)?;
    let rounds_csv: String = std::iter::once("round,ratio\n".to_string())
        .chain(round_ratios.iter().enumerate().map(|(r, x)| format!("{},{x:.4}\n", r + 1)))
        .collect();
    std::fs::write(out.join("plan-ratio-rounds.csv"), rounds_csv)?;
    std::fs::write(out.join("plan-ratio.md"), &md)?;
    Ok(md)
}

//! `pushgrasp-bench`: the benchmark suites, a binary of their own so that the shipped
//! `pushgrasp` links none of what only they need (pathfinding's Hungarian baseline, rand's
//! seeded tasks, the charts). `pushgrasp bench ...` runs this binary when it lies beside it.

mod bench;
mod bench_arm;
mod bench_execute;
mod bench_plan_ratio;
mod bench_rearrange;
mod bench_scale;
mod bench_session;
mod bench_trlb;
mod charts;
mod sweep;
mod table;

use anyhow::{anyhow, Context, Result};
use clap::Parser;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use sweep::RatingRule;

/// Seeded, rerunnable benchmarks: medians, with baselines measured in the same run.
#[derive(Debug, Parser)]
#[command(name = "pushgrasp-bench", version)]
struct BenchArgs {
    /// Which suite: `core` (J against Hungarian, grasp decision), `push` (exact push
    /// decision against dense sampling, physics), `push-speedup` (full planner against
    /// grasps alone), `horizon` (H = 1, 2, 3 on random two-category tasks, and the
    /// decision time at N = 200, T = 4), `scale` (decision time against N, fitted growth
    /// exponent), `plan-ratio` (issue 22's target: whole N = 200 plans, a dense labelled
    /// decision's CPU time against a scattered unlabelled one's), `session` (a closed loop through a warm session against a fresh `next`
    /// per decision; the Python package's overhead), `arm` (the TX90's map and queries, the
    /// arm's decision against an annulus's, both experiments on the arms' layouts (the
    /// paper's sweep, N = 50-200, on the TX90 and the UR10), in seconds of arm motion),
    /// `execute` (closed loop in the 3D world on the same sweep:
    /// execution time, lost and knocked objects, 2D prediction against 3D outcome, the
    /// world's speed), `rearrange` (TRLB-like labelled rearrangements: actions against the
    /// n_misplaced + minimum feedback vertex set bound, grasps alone and full), `trlb`
    /// (pushgrasp beside TRLB's own results on TRLB's published instances: needs `--trlb`
    /// and `--trlb-results`, see docs/results/trlb.sh). `all` runs every suite but `trlb`.
    #[arg(value_name = "SUITE", default_value = "core")]
    suite: String,
    /// A small version (for CI).
    #[arg(long)]
    quick: bool,
    /// `execute` only: which labellings to sweep, `unlabelled` (C = 1), `labelled` (C = N)
    /// or `both`.
    #[arg(long, value_name = "WHICH", default_value = "both")]
    labels: String,
    /// `execute` and `arm` only: the planner's J_rate, `scene` (each scene's defaults: on an
    /// arm with C ≠ N, by time, κ 0.05 and refilled runners-up), `paper` (by transit, no κ, no
    /// refill, everywhere) or `arm` (the arm's for every plan with pushes, labelled too).
    #[arg(long, value_name = "RATING", default_value = "scene")]
    rating: String,
    /// `execute` and `arm` only: where the sweep's two regions stand, `spread` (either side
    /// of the base, `gen --arm`'s default) or `side-by-side` (next to each other beyond one
    /// work area, as on the paper's table).
    #[arg(long, value_name = "PLACE", default_value = "spread")]
    arm_regions: String,
    /// `trlb` only: TRLB's `disk_experiments/arrangements` folder.
    #[arg(long, value_name = "DIR")]
    trlb: Option<PathBuf>,
    /// `trlb` only: the CSV of TRLB's results that docs/results/trlb.sh's driver wrote.
    #[arg(long, value_name = "CSV")]
    trlb_results: Option<PathBuf>,
    /// Output folder for CSV, Markdown, and PNG and SVG plots.
    #[arg(long, value_name = "DIR", default_value = "bench-out")]
    out: PathBuf,
}

fn main() -> ExitCode {
    match bench(BenchArgs::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let _ = writeln!(std::io::stderr().lock(), "pushgrasp-bench: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn bench(a: BenchArgs) -> Result<()> {
    // Parsed whatever the suite, so that a bad value is never silently ignored.
    let (rating, regions) = (RatingRule::parse(&a.rating)?, sweep::parse_regions(&a.arm_regions)?);
    let md = match a.suite.as_str() {
        "core" => crate::bench::core(&a.out, a.quick)?,
        "push" => crate::bench::push(&a.out, a.quick)?,
        "push-speedup" => crate::bench::speedup(&a.out, a.quick)?,
        "horizon" => crate::bench::horizon(&a.out, a.quick)?,
        "scale" => crate::bench_scale::scale(&a.out, a.quick)?,
        "plan-ratio" => crate::bench_plan_ratio::plan_ratio(&a.out, a.quick)?,
        "session" => crate::bench_session::session(&a.out, a.quick)?,
        "arm" => crate::bench_arm::arm_rated(&a.out, a.quick, rating, regions)?,
        "execute" => crate::bench_execute::execute_labels(&a.out, a.quick, &a.labels, rating, regions)?,
        "rearrange" => crate::bench_rearrange::rearrange(&a.out, a.quick)?,
        "trlb" => {
            let (Some(dir), Some(results)) = (&a.trlb, &a.trlb_results) else {
                return Err(anyhow!("the trlb suite needs --trlb DIR and --trlb-results CSV")).context("bench");
            };
            crate::bench_trlb::trlb(&a.out, dir, results, crate::bench_rearrange::FULL_UP_TO)?
        }
        "all" => {
            let mut md = String::new();
            type Suite = fn(&std::path::Path, bool) -> Result<String>;
            let suites: [(&str, Suite); 10] = [
                ("core", crate::bench::core),
                ("push", crate::bench::push),
                ("push-speedup", crate::bench::speedup),
                ("horizon", crate::bench::horizon),
                ("scale", crate::bench_scale::scale),
                ("plan-ratio", crate::bench_plan_ratio::plan_ratio),
                ("session", crate::bench_session::session),
                ("arm", crate::bench_arm::arm),
                ("execute", crate::bench_execute::execute),
                ("rearrange", crate::bench_rearrange::rearrange),
            ];
            for (name, suite) in suites {
                md.push_str(&format!("## {name}\n\n{}\n", suite(&a.out, a.quick)?));
            }
            md
        }
        other => {
            return Err(anyhow!(
                "unknown suite {other:?} (known: core, push, push-speedup, horizon, scale, plan-ratio, session, arm, execute, rearrange, trlb, all)"
            ))
            .context("bench")
        }
    };
    print!("{md}");
    Ok(())
}

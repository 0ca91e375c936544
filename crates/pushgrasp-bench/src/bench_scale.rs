//! `pushgrasp bench scale`: the H = 1 decision on the scene kinds that cost most (issue 15
//! item 2), and its growth with N.
//!
//! Part 1, at N = 200 (T = 2, cubes, the generator's seeds 1..=3): scattered (the
//! generator's default clustering, 0.5) and dense piles (clustering 1), each unlabelled (C
//! = 1) and labelled (C = N); the median cold decision of each and its ratio to the
//! scattered unlabelled one. The kinds are timed in turn, round after round, so that a
//! change in the machine's load falls on all of them alike.
//!
//! Part 2, N = 500..5000 (scattered, unlabelled): one cold decision per N, its time and the
//! process's peak resident memory during it (the kernel's high-water mark, reset before
//! each decision, so it includes what the process held then: code, scenes, and what the
//! allocator kept of earlier decisions, shown beside it), and the growth exponent fitted on log time against log N, next to that
//! of N log N over the same sizes.
//!
//! Every decision runs on one thread (`parallel: false`) and is timed by that thread's CPU
//! time (wall time where Linux's /proc/thread-self/schedstat is missing): the machine's
//! other load then changes the figures little, and the ratios compare work, not how well
//! it spreads over cores. Cold means a fresh simulator, so rapier's cache answers nothing.

use crate::bench::median;
use crate::charts::{Chart, Series};
use anyhow::{ensure, Result};
use pushgrasp_core::{decide, generate, GenParams, Labels, PlanOptions, Shapes, State};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// One kind of scene of part 1 (`bench plan-ratio` plans two of them whole).
pub(crate) struct Kind {
    pub(crate) name: &'static str,
    pub(crate) labels: Labels,
    pub(crate) cluster: f64,
}

pub(crate) const KINDS: [Kind; 4] = [
    Kind { name: "scattered unlabelled", labels: Labels::Unlabelled, cluster: 0.5 },
    Kind { name: "scattered labelled (C = N)", labels: Labels::Labelled, cluster: 0.5 },
    Kind { name: "dense unlabelled", labels: Labels::Unlabelled, cluster: 1.0 },
    Kind { name: "dense labelled (C = N)", labels: Labels::Labelled, cluster: 1.0 },
];

/// The scene `pushgrasp gen --n N --regions 2 --labels L --cluster C --seed S` writes.
pub(crate) fn scene(n: usize, labels: Labels, cluster: f64, seed: u64) -> Result<State> {
    let desc =
        generate(&GenParams { n, regions: 2, labels, shapes: Shapes::Cubes, cluster, seed, ..GenParams::default() })?;
    Ok(State::new(&desc)?)
}

fn options() -> PlanOptions {
    PlanOptions { parallel: false, ..PlanOptions::default() }
}

/// This thread's CPU time in seconds (Linux's schedstat, nanoseconds), if /proc tells.
pub(crate) fn thread_cpu() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = stat.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 * 1e-9)
}

/// `f`'s result and its seconds: this thread's CPU time where /proc gives it (work on this
/// thread alone, other processes' load not counted), else wall time.
pub(crate) fn cpu_seconds<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let (c0, t0) = (thread_cpu(), Instant::now());
    let out = f();
    let s = match (c0, thread_cpu()) {
        (Some(a), Some(b)) if b > a => b - a,
        _ => t0.elapsed().as_secs_f64(),
    };
    (out, s)
}

/// Seconds of one cold decision, by [`cpu_seconds`] (the decision runs on this thread).
fn cold_decision(scene: &State) -> Result<f64> {
    let sim = pushgrasp_physics::Rapier::default();
    let (d, s) = cpu_seconds(|| decide(scene, &scene.home(), &options(), &sim));
    ensure!(d.is_ok(), "no decision at N = {}", scene.objects().len());
    Ok(s)
}

/// A memory figure of this process from /proc/self/status in MB: `VmHWM` (the peak resident
/// memory since the last [`reset_peak`]) or `VmRSS` (resident now); `None` where /proc
/// does not tell.
fn status_mb(field: &str) -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(field))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0 / 1e6)
}

/// Resets the kernel's high-water mark of resident memory to the current resident size,
/// after handing the allocator's free pages back (glibc keeps what earlier decisions
/// freed, which would count towards this one's peak).
fn reset_peak() -> bool {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        extern "C" {
            fn malloc_trim(pad: usize) -> std::ffi::c_int;
        }
        // SAFETY: glibc's malloc_trim only returns free memory of the heap to the system.
        unsafe {
            malloc_trim(0);
        }
    }
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// Least-squares slope of log y against log x.
fn slope(pts: &[(f64, f64)]) -> f64 {
    let k = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0.ln()).sum::<f64>() / k, pts.iter().map(|p| p.1.ln()).sum::<f64>() / k);
    pts.iter().map(|p| (p.0.ln() - mx) * (p.1.ln() - my)).sum::<f64>()
        / pts.iter().map(|p| (p.0.ln() - mx).powi(2)).sum::<f64>()
}

pub fn scale(out: &Path, quick: bool) -> Result<String> {
    let (n, seeds, rounds) = if quick { (50, 1..=1u64, 1) } else { (200, 1..=3u64, 3) };
    let sizes: &[usize] = if quick { &[100, 200, 400] } else { &[500, 1000, 2000, 5000] };
    let mut md = String::new();
    let mut csv = String::from("part,kind,n,decision_ms,ratio,peak_mb\n");

    // Part 1: every kind and seed once per round, after one untimed warm-up each.
    let scenes: Vec<Vec<State>> = KINDS
        .iter()
        .map(|k| seeds.clone().map(|s| scene(n, k.labels, k.cluster, s)).collect::<Result<Vec<_>>>())
        .collect::<Result<_>>()?;
    for row in &scenes {
        for s in row {
            cold_decision(s)?;
        }
    }
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); KINDS.len()];
    for _ in 0..rounds {
        for (k, row) in scenes.iter().enumerate() {
            for s in row {
                times[k].push(cold_decision(s)?);
            }
        }
    }
    let medians: Vec<f64> = times.into_iter().map(median).collect();
    let _ = writeln!(
        md,
        "H = 1 cold decision at N = {n}, T = 2, one thread (CPU time): median over seeds {}..={} x {rounds} rounds.\n",
        seeds.start(),
        seeds.end()
    );
    md.push_str("| scene | decision (ms) | / scattered unlabelled |\n|---|---:|---:|\n");
    for (k, m) in KINDS.iter().zip(&medians) {
        let ratio = m / medians[0];
        let _ = writeln!(md, "| {} | {:.1} | {ratio:.2} |", k.name, m * 1e3);
        let _ = writeln!(csv, "kinds,{},{n},{:.3},{ratio:.4},", k.name, m * 1e3);
    }

    // Part 2: growth with N.
    let mut pts = Vec::new();
    md.push_str(
        "\n| N | decision (ms) | peak resident memory (MB) | resident at its start (MB) |\n|---:|---:|---:|---:|\n",
    );
    let mb = |v: Option<f64>| v.map_or("n/a".to_string(), |p| format!("{p:.0}"));
    for &n in sizes {
        let s = scene(n, Labels::Unlabelled, 0.5, 1)?;
        let reset = reset_peak();
        let start = status_mb("VmRSS:");
        let t = cold_decision(&s)?;
        let peak = if reset { status_mb("VmHWM:") } else { None };
        let _ = writeln!(md, "| {n} | {:.1} | {} | {} |", t * 1e3, mb(peak), mb(start));
        let _ = writeln!(
            csv,
            "growth,scattered unlabelled,{n},{:.3},,{}",
            t * 1e3,
            peak.map_or(String::new(), |p| format!("{p:.1}"))
        );
        pts.push((n as f64, t));
    }
    let k = slope(&pts);
    let nlogn: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.0 * p.0.ln())).collect();
    let _ = writeln!(
        md,
        "\nFitted growth: decision time ~ N^{k:.2} (least squares on log time against log N); N log N over the same sizes fits N^{:.2}.",
        slope(&nlogn)
    );
    std::fs::create_dir_all(out)?;
    std::fs::write(out.join("scale.csv"), &csv)?;
    std::fs::write(out.join("scale-table.md"), &md)?;
    let first = pts[0];
    Chart {
        title: format!("One H = 1 decision against N (fitted N^{k:.2})"),
        x_label: "objects N".into(),
        y_label: "decision (ms)".into(),
        series: vec![
            Series { name: "measured".into(), points: pts.iter().map(|p| (p.0, p.1 * 1e3)).collect() },
            Series {
                name: "N log N through the first point".into(),
                points: nlogn.iter().map(|p| (p.0, first.1 * 1e3 * p.1 / nlogn[0].1)).collect(),
            },
        ],
        log_log: true,
    }
    .write(out, "scale")?;
    Ok(md)
}

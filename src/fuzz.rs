//! `pushgrasp fuzz`: the planner fuzzer (pushgrasp-testkit's `fuzz`) run long, every case's
//! plan checked in process; a panic is caught, counted and reported with its seed.

use anyhow::Result;
use pushgrasp_core::Status;
use pushgrasp_testkit::fuzz::{run, FuzzFailure};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

/// Runs the planner fuzzer: random valid scenes and options through `plan`, every plan
/// checked (states valid, J true, transit true, status right). Exit code 0 when every case
/// passes, 1 otherwise (the failing seeds are listed on stderr).
#[derive(Debug, clap::Args)]
pub struct FuzzArgs {
    /// Number of cases.
    #[arg(long, value_name = "N", default_value_t = 10_000)]
    cases: u64,
    /// The first case's seed (cases are seeds `seed..seed + cases`).
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// Objects per scene at most.
    #[arg(long, value_name = "N", default_value_t = 10)]
    max_objects: usize,
    /// Play pushes in rapier2d (slower) instead of the kinematic model, and also check
    /// that no two objects ever overlap by more than a scene allows.
    #[arg(long)]
    physics: bool,
}

pub fn fuzz(a: FuzzArgs) -> Result<u8> {
    use rayon::prelude::*;
    let t0 = Instant::now();
    let sim: Box<dyn pushgrasp_core::Simulator> = if a.physics {
        Box::new(pushgrasp_physics::Rapier::default())
    } else {
        Box::new(pushgrasp_core::KinematicModel)
    };
    // Each case on one thread (its options say so); cases side by side.
    let results: Vec<(u64, std::thread::Result<Result<Status, FuzzFailure>>)> = (a.seed..a.seed + a.cases)
        .into_par_iter()
        .map(|seed| (seed, catch_unwind(AssertUnwindSafe(|| run(seed, a.max_objects, sim.as_ref(), a.physics)))))
        .collect();
    let (mut solved, mut stuck, mut limit, mut failed, mut panicked) = (0, 0, 0, Vec::new(), Vec::new());
    let mut stuck_at: Vec<(u64, String)> = Vec::new();
    for (seed, r) in results {
        match r {
            Ok(Ok(Status::Solved)) => solved += 1,
            Ok(Ok(Status::Stuck { reason })) => {
                stuck += 1;
                stuck_at.push((seed, reason));
            }
            Ok(Ok(_)) => limit += 1,
            Ok(Err(e)) => failed.push(e),
            Err(_) => panicked.push(seed),
        }
    }
    // Stuck is allowed (a reason is checked), but worth seeing: each is a case to look at.
    for (seed, reason) in &stuck_at {
        eprintln!("pushgrasp fuzz: stuck at seed {seed}: {reason}");
    }
    for e in &failed {
        eprintln!("pushgrasp fuzz: {e}");
    }
    if !panicked.is_empty() {
        eprintln!("pushgrasp fuzz: panics at seeds {panicked:?}");
    }
    println!(
        "{} cases (seeds {}..{}, at most {} objects, {}): {solved} solved, {stuck} stuck, {limit} out of actions; {} failed checks, {} panics; {:.1} s",
        a.cases,
        a.seed,
        a.seed + a.cases,
        a.max_objects,
        if a.physics { "rapier2d" } else { "kinematic model" },
        failed.len(),
        panicked.len(),
        t0.elapsed().as_secs_f64()
    );
    Ok(if failed.is_empty() && panicked.is_empty() { 0 } else { 1 })
}

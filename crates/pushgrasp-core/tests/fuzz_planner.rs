//! The planner fuzzer in CI (issue 15): random valid scenes and options through `plan`
//! with the kinematic model, bounded actions; never a panic, and every plan passes
//! `fuzz::check`. `PUSHGRASP_FUZZ_CASES` sets the number of cases (default 2000, split
//! over two tests), `PUSHGRASP_FUZZ_SEED` the first seed; `pushgrasp fuzz` runs it long.

use pushgrasp_core::fuzz::run;
use pushgrasp_core::simulate::KinematicModel;

fn env(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// Cases `first + half, first + half + 2, ...` (`half` 0 or 1), at most 10 objects each.
fn fuzz(half: u64) {
    let (cases, first) = (env("PUSHGRASP_FUZZ_CASES", 2000), env("PUSHGRASP_FUZZ_SEED", 0));
    let failures: Vec<String> = (0..cases)
        .map(|k| first + k)
        .filter(|s| s % 2 == half)
        .filter_map(|seed| run(seed, 10, &KinematicModel, false).err().map(|e| e.to_string()))
        .collect();
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn fuzz_even_seeds() {
    fuzz(0);
}

#[test]
fn fuzz_odd_seeds() {
    fuzz(1);
}

/// Regression (issue 15): cases where grasp-only planning was stuck with one object a
/// little outside a region too small or too full for the grasp grids and the lattice
/// (its footprint fits nowhere wholly inside) now solve, the object set down overhanging.
#[test]
fn grasp_only_cases_once_stuck_solve() {
    for seed in [12, 22, 142, 253, 400, 490, 492, 578, 591, 768, 981] {
        let status = run(seed, 10, &KinematicModel, false).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(status, pushgrasp_core::plan::Status::Solved, "seed {seed}");
    }
}

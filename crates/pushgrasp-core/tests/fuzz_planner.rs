//! The planner fuzzer in CI (issue 15): random valid scenes and options through `plan`
//! with the kinematic model, bounded actions; never a panic, and every plan passes
//! `fuzz::check`, and no case stuck but those `fuzz::STUCK_SEEDS` lists. `PUSHGRASP_FUZZ_CASES` sets the number of cases (default 2000, split
//! over two tests), `PUSHGRASP_FUZZ_SEED` the first seed; `pushgrasp fuzz` runs it long.

use pushgrasp_core::{KinematicModel, Status};
use pushgrasp_testkit::fuzz::{case, run, STUCK_SEEDS, STUCK_SEEDS_BELOW};

fn env(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// Cases `first + half, first + half + 2, ...` (`half` 0 or 1), at most 10 objects each.
/// Below `STUCK_SEEDS_BELOW` a case ends stuck exactly when `STUCK_SEEDS` lists it (so a
/// new stuck case fails, and one that now solves asks to be struck off the list); above,
/// stuck cases may be at most twice as frequent as the list's (counted as one when empty,
/// so that a rare stuck case beyond still passes).
fn fuzz(half: u64) {
    let (cases, first) = (env("PUSHGRASP_FUZZ_CASES", 2000), env("PUSHGRASP_FUZZ_SEED", 0));
    let (mut failures, mut stuck, mut beyond) = (Vec::new(), Vec::new(), (0u64, 0u64));
    for seed in (0..cases).map(|k| first + k).filter(|s| s % 2 == half) {
        match run(seed, 10, &KinematicModel, false) {
            Err(e) => failures.push(e.to_string()),
            Ok(status) if seed >= STUCK_SEEDS_BELOW => {
                beyond.0 += 1;
                beyond.1 += u64::from(matches!(status, Status::Stuck { .. }));
            }
            Ok(status) => {
                let listed = STUCK_SEEDS.contains(&seed);
                match status {
                    Status::Stuck { reason } if !listed => {
                        stuck.push(format!("seed {seed} stuck, not listed: {reason}"))
                    }
                    Status::Stuck { .. } => {}
                    _ if listed => stuck.push(format!("seed {seed} listed as stuck but {status:?}: strike it off")),
                    _ => {}
                }
            }
        }
    }
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
    assert!(stuck.is_empty(), "fuzz::STUCK_SEEDS is out of date:\n{}", stuck.join("\n"));
    let rate = STUCK_SEEDS.len().max(1) as f64 / STUCK_SEEDS_BELOW as f64;
    assert!(
        beyond.1 as f64 <= 2.0 * rate * beyond.0 as f64,
        "{} of {} cases from seed {STUCK_SEEDS_BELOW} on stuck, more than twice the rate of fuzz::STUCK_SEEDS",
        beyond.1,
        beyond.0
    );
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
        assert_eq!(status, pushgrasp_core::Status::Solved, "seed {seed}");
    }
}

/// Regression (issue 22): cases that ended stuck with one object a little outside a tiny
/// region that had a free pose for it at least 2 mm clear of every neighbour (brute force
/// over 1 mm x 5 degrees), which the overhang's grid, a quarter of the object's width
/// apart, half a turn of orientations, stepped over: a strip along the border where the
/// object sticks out. Now solved by the finer overhang (`placement/fine_overhang.rs`).
#[test]
fn border_strip_cases_once_stuck_solve() {
    for seed in [1571, 2021, 2489, 2598, 2867, 2983, 3172, 3519, 3703, 4350, 4644] {
        let status = run(seed, 10, &KinematicModel, false).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(status, Status::Solved, "seed {seed}");
    }
}

/// Regression (issue 22): cases that ended stuck with a large object outside a tiny region
/// whose small objects, scattered, left it no pose beside them as they lay (brute force:
/// every pose overlaps one by 3 to 9 mm). Now solved by the two-move
/// (`placement/shift.rs`): one of them shifted within the region, then the large one set
/// down overhanging.
#[test]
fn two_move_cases_once_stuck_solve() {
    for seed in [666, 1069, 1696, 4798] {
        let status = run(seed, 10, &KinematicModel, false).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(status, Status::Solved, "seed {seed}");
    }
}

/// Regression (issue 22): cases that ended stuck with a large object outside a tiny region
/// already holding 5 to 9 objects, every pose overlapping them and no single shift making
/// room, though a packing of them all exists (a greedy one, docs/results/fuzz.md). Now
/// solved by the repack (`placement/repack.rs`): the region's objects moved onto such a
/// packing, or aside, one a decision, then the large one set down; 3081 also needs a
/// blocker set down out of the region (the misplaced one, lying across a packed pose that
/// overhangs the border), and ends stuck without that move. 6250 ended stuck because its
/// play-out looped: its first move set an object aside, raising V, and the next decision
/// parked it and put it back, V lower; now an object on the repack's grid counts as
/// settled, as on a cell (`placement/repack_grid.rs`: V and tidy moves leave it out);
/// 14502, unseen until then, was stuck on main too and solves by the same change.
#[test]
fn repack_cases_once_stuck_solve() {
    for seed in [3081, 3881, 6250, 6609, 7570, 14502] {
        let status = run(seed, 10, &KinematicModel, false).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(status, Status::Solved, "seed {seed}");
    }
}

/// The repack's memo (`repack_memo.rs`: a play-out's decisions kept by state, and an
/// accepted play-out's answering the plan's own decisions on its way) changes no decision:
/// through seed 7570's repack, a fresh `decide` (an empty memo) at every step's state, from
/// where the last step ended, gives the step's action and poses bit for bit. Catches a memo
/// keyed without the end effector or the repack's key, and decisions answered from a
/// play-out that was not accepted or from states beyond its way.
#[test]
fn the_repack_memo_changes_no_decision() {
    let c = case(7570, 10);
    let plan = pushgrasp_core::plan(&c.scene, &c.opts, &KinematicModel);
    assert_eq!(plan.status, Status::Solved);
    let (mut state, mut ee) = (c.scene.clone(), c.scene.home());
    for (k, step) in plan.steps.iter().enumerate() {
        let (fresh, _) = pushgrasp_core::decide(&state, &ee, &c.opts, &KinematicModel).expect("an action");
        assert_eq!(fresh.action, step.action, "step {k}");
        let bits = |poses: &[pushgrasp_core::Pose]| poses.iter().flat_map(|p| p.bits()).collect::<Vec<_>>();
        assert_eq!(bits(&fresh.state), bits(&step.state), "step {k}");
        state.set_poses(&step.state);
        ee = step.action.end();
    }
}

/// Regression (issue 22): a case that ran out of actions with one object micrometres from
/// its region, two pushes alternating from step 6 on, each lowering J by 29%, so that J
/// halved every two actions; now a push counts only if it lowers J by
/// `pushgrasp_core::PUSH_PROGRESS` (0.1 mm) or sorts, and the object is set down.
#[test]
fn alternating_push_case_solves() {
    let status = run(7494, 10, &KinematicModel, false).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(status, Status::Solved);
}

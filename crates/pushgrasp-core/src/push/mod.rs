//! The push planners (paper §5): P, the overall push that lowers J the most under the
//! kinematic model, and P_j, the push that lowers region j's share the most without
//! raising the affected objects' summed cost (Eq. pushOpt), plus runner-up pushes by
//! model reduction for the planner to judge by physics and transit.
//!
//! Files: `model.rs` (the paper's kinematic push model), `setup.rs` (the options, a push,
//! the choice and the per-state setup every planner shares), `exact.rs` (the exact
//! semi-discrete enumeration, the paper's method), `dense.rs` (dense sampling under the
//! same model: an ablation, and the exact planner's brute-force twin). Dependencies point
//! down: this file dispatches to `exact` and `dense`, which use `setup` and `model`.

pub(crate) mod dense;
#[cfg(test)]
mod eager;
mod exact;
pub(crate) mod model;
mod pending;
mod setup;
mod sweep;

use crate::cost::Cost;
use crate::scene::State;
pub use dense::predict;
pub use setup::{Push, PushChoice, PushOptions, PushSearch};

/// Computes P and every P_j for the scene's state, whose cost is `cost`.
pub fn plan_pushes(scene: &State, cost: &Cost, opts: &PushOptions) -> PushChoice {
    plan_pushes_in(scene, cost, opts, true)
}

/// P and its runners-up alone, every P_j `None` (the exact search's are the same as
/// [`plan_pushes`]'; the dense search computes every P_j anyway): for the full-region layer
/// in a rearrangement (`direct_push.rs`).
pub(crate) fn plan_overall_pushes(scene: &State, cost: &Cost, opts: &PushOptions) -> PushChoice {
    plan_pushes_in(scene, cost, opts, false)
}

fn plan_pushes_in(scene: &State, cost: &Cost, opts: &PushOptions, regions: bool) -> PushChoice {
    let t = scene.regions().len();
    if scene.objects().is_empty() || cost.total <= 0.0 || opts.directions == 0 {
        return PushChoice { overall: None, per_region: vec![None; t], runners_up: Vec::new() };
    }
    let setup = setup::Setup::new(scene, cost, opts.directions);
    match opts.search {
        PushSearch::Exact => {
            let mut cands = exact::enumerate(&setup, scene.pusher(), opts.parallel);
            exact::choose_in(&setup, &mut cands, true, opts.overshoot, opts.alternatives, regions)
        }
        PushSearch::Dense => {
            let mut choice = dense::plan(&setup, opts.dense_step);
            if !regions {
                choice.per_region.iter_mut().for_each(|p| *p = None);
            }
            choice
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::{generate, GenParams, Labels};
    use crate::rearrangement::{rearrangement, RearrangeParams};

    /// Twin: P and the runners-up without the P_j are [`plan_pushes`]' bit for bit, with
    /// every P_j `None`, on rearrangements and the paper's scenes, with and without
    /// runners-up. Not vacuous: pushes and runners-up are found. Catches a stream stopped
    /// above the worst kept push (a runner-up lost) and a region's best leaking in.
    #[test]
    fn the_overall_pushes_are_plan_pushes_own() {
        let mut scenes: Vec<State> = (1..=3)
            .map(|seed| {
                let inst = rearrangement(&RearrangeParams { n: 40, density: 0.3, seed, ..RearrangeParams::default() });
                State::new(&inst.unwrap().scene).unwrap()
            })
            .collect();
        for (seed, labels) in [(1, Labels::Unlabelled), (2, Labels::Labelled), (3, Labels::Mixed)] {
            let desc = generate(&GenParams { n: 40, regions: 3, labels, seed, ..GenParams::default() }).unwrap();
            scenes.push(State::new(&desc).unwrap());
        }
        let mut found = (0, 0);
        for scene in &scenes {
            let cost = Cost::of(scene).unwrap();
            for alternatives in [0, 3, 64] {
                let opts = PushOptions { alternatives, parallel: false, ..PushOptions::default() };
                let (all, overall) = (plan_pushes(scene, &cost, &opts), plan_overall_pushes(scene, &cost, &opts));
                assert_eq!(format!("{:?}", all.overall), format!("{:?}", overall.overall));
                assert_eq!(format!("{:?}", all.runners_up), format!("{:?}", overall.runners_up));
                assert!(
                    overall.per_region.len() == scene.regions().len() && overall.per_region.iter().all(Option::is_none)
                );
                found.0 += overall.overall.is_some() as usize;
                found.1 += overall.runners_up.len();
            }
        }
        assert!(found.0 >= 6 && found.1 > 0, "{found:?}");
    }
}

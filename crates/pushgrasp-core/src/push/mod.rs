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
    let t = scene.regions().len();
    if scene.objects().is_empty() || cost.total <= 0.0 || opts.directions == 0 {
        return PushChoice { overall: None, per_region: vec![None; t], runners_up: Vec::new() };
    }
    let setup = setup::Setup::new(scene, cost, opts.directions);
    match opts.search {
        PushSearch::Exact => {
            let mut cands = exact::enumerate(&setup, scene.pusher(), opts.parallel);
            exact::choose(&setup, &mut cands, true, opts.overshoot, opts.alternatives)
        }
        PushSearch::Dense => dense::plan(&setup, opts.dense_step),
    }
}

//! The high-level receding-horizon planner (paper §6, Alg. 1).
//!
//! A tree search over the low-level planners' actions (G, P and the region-focused G_j,
//! P_j; or the paper's cheaper variant, the better of G_j and P_j per region), every push
//! inside the tree played by the simulator, to depth H. A branch is scored by its J_rate,
//! `(J_root - J_leaf) / (transit summed along the branch)`; the first action of the best
//! branch is executed, then the planner replans (receding horizon). A branch ends early
//! where the state is sorted or no action lowers J.
//!
//! The first level's subtrees are searched in parallel (rayon) and combined by index
//! order, so the choice is the serial one. A time budget stops expansion: nodes reached
//! after it count as leaves, and the decision reports that it happened.

use crate::cost::Cost;
use crate::math::{Point, Real};
use crate::planner::{best, candidate_outcomes, Branching, Outcome, PlanOptions};
use crate::scene::Scene;
use crate::simulate::Simulator;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

struct Clock {
    start: Instant,
    budget: Option<Real>,
    ran_out: AtomicBool,
}

impl Clock {
    fn out(&self) -> bool {
        let out = self.budget.is_some_and(|b| self.start.elapsed().as_secs_f64() > b);
        if out {
            self.ran_out.store(true, Ordering::Relaxed);
        }
        out
    }
}

/// The actions a node branches on, each with its true outcome.
fn children(scene: &Scene, cost: &Cost, ee: &Point, opts: &PlanOptions, sim: &dyn Simulator) -> Vec<Outcome> {
    let eps = 1e-9 * cost.total.max(1.0);
    let all: Vec<Outcome> = candidate_outcomes(scene, cost, ee, opts, sim)
        .into_iter()
        .filter(|o| o.cost_after < cost.total - eps)
        .collect();
    let distinct = |v: Vec<Outcome>| {
        let mut seen: Vec<Outcome> = Vec::with_capacity(v.len());
        for o in v {
            if !seen.iter().any(|s| s.action == o.action) {
                seen.push(o);
            }
        }
        seen
    };
    distinct(match opts.branching {
        Branching::All => all,
        Branching::BestPerRegion => {
            let per: Vec<Outcome> = (0..scene.regions.len())
                .filter_map(|j| best(all.iter().filter(|o| o.region == Some(j)).cloned().collect(), cost.total))
                .collect();
            // Completeness: when no region-focused action helps (a buffer move is due),
            // the overall ones still do.
            if per.is_empty() {
                all
            } else {
                per
            }
        }
    })
}

/// The state after an outcome.
fn after(scene: &Scene, o: &Outcome) -> Scene {
    let mut s = scene.clone();
    for (obj, q) in s.objects.iter_mut().zip(&o.state) {
        obj.pose = *q;
    }
    s
}

/// What every node of one search shares.
struct Search<'a> {
    opts: &'a PlanOptions,
    sim: &'a dyn Simulator,
    clock: Clock,
}

impl Search<'_> {
    /// The best J_rate of any branch below this node, given the branch so far (its
    /// reduction from the root and its transit) and `depth` more actions.
    fn subtree(&self, scene: &Scene, reduced: Real, transit: Real, ee: &Point, depth: usize) -> Real {
        let here = reduced / transit.max(1e-12);
        if depth == 0 || self.clock.out() {
            return here;
        }
        let Some(cost) = Cost::of(scene) else { return here };
        if cost.total <= 0.0 {
            return here;
        }
        let kids = children(scene, &cost, ee, self.opts, self.sim);
        if kids.is_empty() {
            return here;
        }
        kids.iter()
            .map(|o| {
                let red = reduced + (cost.total - o.cost_after);
                self.subtree(&after(scene, o), red, transit + o.transit, &o.action.end(), depth - 1)
            })
            .fold(Real::NEG_INFINITY, Real::max)
    }
}

/// The first action of the best branch of depth `opts.horizon`, and whether the time
/// budget ran out; `None` when no action lowers J.
pub fn search(
    scene: &Scene,
    cost: &Cost,
    ee: &Point,
    opts: &PlanOptions,
    sim: &dyn Simulator,
) -> Option<(Outcome, bool)> {
    let s = Search {
        opts,
        sim,
        clock: Clock { start: Instant::now(), budget: opts.time_budget, ran_out: AtomicBool::new(false) },
    };
    let kids = children(scene, cost, ee, opts, sim);
    let score = |o: &Outcome| {
        s.subtree(&after(scene, o), cost.total - o.cost_after, o.transit, &o.action.end(), opts.horizon - 1)
    };
    let scores: Vec<Real> =
        if opts.parallel { kids.par_iter().map(score).collect() } else { kids.iter().map(score).collect() };
    // The first of the best, as a serial search would pick.
    let mut pick: Option<usize> = None;
    for (k, v) in scores.iter().enumerate() {
        if pick.is_none_or(|p| *v > scores[p]) {
            pick = Some(k);
        }
    }
    let ran_out = s.clock.ran_out.load(Ordering::Relaxed);
    pick.map(|k| (kids[k].clone(), ran_out))
}

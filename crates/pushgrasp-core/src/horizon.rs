//! The high-level receding-horizon planner (paper §6, Alg. 1).
//!
//! A tree search over the low-level planners' actions (G, P and the region-focused G_j,
//! P_j; or the paper's cheaper variant, the better of G_j and P_j per region; or the
//! paper's tree exactly, every G_j and P_j and nothing else), every push
//! inside the tree played by the simulator, to depth H. A branch is scored by its J_rate,
//! `(J_root - J_leaf) / (transit summed along the branch)` (or estimated seconds summed,
//! with `RateBy::Time`); the first action of the best
//! branch is executed, then the planner replans (receding horizon). A branch ends early
//! where the state is sorted or no action lowers J.
//!
//! The first level's subtrees are searched in parallel (rayon) and combined by index
//! order, so the choice is the serial one. A time budget stops expansion: nodes reached
//! after it count as leaves, and the decision reports that it happened.

use crate::cost::Cost;
use crate::math::{Point, Real};
use crate::options::{Branching, PlanOptions};
use crate::outcome::{best, candidate_outcomes, ActionSet, Outcome};
use crate::scene::State;
use crate::simulate::Simulator;
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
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

/// A state's poses, bit for bit, which candidates were evaluated, and for runners-up
/// (chosen by model J_rate from where the arm is) the end effector's position.
type MemoKey = (Vec<u64>, ActionSet, Option<[u64; 2]>);

/// A state's outcomes, and the last search that used them.
struct Entry {
    outcomes: Arc<Vec<Outcome>>,
    generation: usize,
}

/// The candidate outcomes of states already expanded, by state: a search meets the same
/// state again through transpositions (two grasps in either order), and the next
/// decision's tree starts inside this one's (the executed state is the predicted one).
/// Entries are pure functions of their key (the state, and for the root's runner-up pushes
/// the end effector's position), so a hit changes no result, only the time (except under
/// a time budget, where saved time lets the search go further). One memo belongs to one
/// run: the key is the poses, not the scene's other data or the options.
#[derive(Default)]
pub struct Memo {
    entries: Mutex<HashMap<MemoKey, Entry>>,
    generation: AtomicUsize,
    /// Set from another thread to stop a search under way (see [`Memo::stop_flag`]).
    stop: Arc<AtomicBool>,
    /// The decisions of a repack's play-out (`planner::fallback`), kept by state.
    repack: crate::repack_memo::RepackMemo,
}

impl Memo {
    fn key(scene: &State) -> Vec<u64> {
        scene.pose_bits()
    }

    /// The outcomes of `which` candidates that lower J from `scene`. Only which runner-up
    /// pushes are played depends on the end effector's position `ee`; every other kind is
    /// computed as from home, and callers recompute transit from where the arm is.
    pub(crate) fn outcomes(
        &self,
        scene: &State,
        cost: &Cost,
        ee: &Point,
        opts: &PlanOptions,
        sim: &dyn Simulator,
        which: ActionSet,
    ) -> Arc<Vec<Outcome>> {
        // Only the runners-up depend on where the arm is.
        let at = which.runners_up().then_some(*ee);
        let key = (Memo::key(scene), which, at.map(|p| [p.x.to_bits(), p.y.to_bits()]));
        let generation = self.generation.load(Ordering::Relaxed);
        if let Some(e) = self.entries.lock().expect("memo").get_mut(&key) {
            e.generation = generation;
            return e.outcomes.clone();
        }
        let all: Vec<Outcome> = candidate_outcomes(scene, cost, &at.unwrap_or(scene.home()), opts, sim, which)
            .into_iter()
            .filter(|o| o.progresses(scene, cost.total))
            .collect();
        let all = Arc::new(all);
        self.entries.lock().expect("memo").insert(key, Entry { outcomes: all.clone(), generation });
        all
    }

    /// A flag that, set (from any thread), ends a search under way at its next node, as a
    /// time budget does: for planning ahead, whose answer nobody waits for. What the search
    /// expanded stays in the memo (entries are whole). Whoever decides next clears it.
    pub(crate) fn stop_flag(&self) -> Arc<AtomicBool> {
        self.stop.clone()
    }

    pub(crate) fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// The decisions of repack play-outs already played in this run.
    pub(crate) fn repack(&self) -> &crate::repack_memo::RepackMemo {
        &self.repack
    }

    /// Starts a new search: forgets what the previous search did not touch.
    pub(crate) fn next_generation(&self) {
        let g = self.generation.fetch_add(1, Ordering::Relaxed);
        self.entries.lock().expect("memo").retain(|_, e| e.generation >= g);
    }
}

/// Memoised outcomes with their transit and seconds from `ee`, where the arm is at this node.
pub(crate) fn from(scene: &State, ee: &Point, opts: &PlanOptions, outcomes: &[Outcome]) -> Vec<Outcome> {
    let seconds = |o: &Outcome| crate::duration::seconds_in(scene, &o.action, ee, &opts.motion);
    outcomes.iter().map(|o| Outcome { transit: o.action.transit_from(ee), seconds: seconds(o), ..o.clone() }).collect()
}

/// The actions a node branches on, each with its true outcome and its transit from `ee`;
/// an action chosen under two tags (P_1 = P_2) is one branch.
fn children(
    scene: &State,
    cost: &Cost,
    ee: &Point,
    opts: &PlanOptions,
    sim: &dyn Simulator,
    memo: &Memo,
) -> Vec<Outcome> {
    let outcomes = |which: ActionSet| from(scene, ee, opts, &memo.outcomes(scene, cost, ee, opts, sim, which));
    let chosen = match opts.branching {
        Branching::All => outcomes(ActionSet::WithOverall),
        Branching::Paper => outcomes(ActionSet::RegionFocused),
        Branching::BestPerRegion => {
            let focused = outcomes(ActionSet::RegionFocused);
            let per: Vec<Outcome> = (0..scene.regions().len())
                .filter_map(|j| {
                    best(focused.iter().filter(|o| o.region == Some(j)).cloned().collect(), cost.total, opts.rate_by())
                })
                .collect();
            // Completeness: when no region-focused action helps (a buffer move is due),
            // the overall ones still do.
            if per.is_empty() {
                outcomes(ActionSet::WithOverall)
            } else {
                per
            }
        }
    };
    let mut distinct: Vec<Outcome> = Vec::with_capacity(chosen.len());
    for o in chosen {
        if !distinct.iter().any(|s| s.action == o.action) {
            distinct.push(o);
        }
    }
    distinct
}

/// The state after an outcome.
fn after(scene: &State, o: &Outcome) -> State {
    let mut s = scene.clone();
    s.set_poses(&o.state);
    s
}

/// What every node of one search shares.
struct Search<'a> {
    opts: &'a PlanOptions,
    sim: &'a dyn Simulator,
    memo: &'a Memo,
    clock: Clock,
}

impl Search<'_> {
    /// The best J_rate of any branch below this node, given the branch so far (its
    /// reduction from the root and what it spent, transit or seconds) and `depth` more actions.
    fn subtree(&self, scene: &State, reduced: Real, spent: Real, ee: &Point, depth: usize) -> Real {
        let here = reduced / spent.max(1e-12);
        if depth == 0 || self.clock.out() || self.memo.stopped() {
            return here;
        }
        let Some(cost) = Cost::of(scene) else { return here };
        if cost.total <= 0.0 || crate::cost::is_sorted(scene) {
            return here;
        }
        let kids = children(scene, &cost, ee, self.opts, self.sim, self.memo);
        if kids.is_empty() {
            return here;
        }
        kids.iter()
            .map(|o| {
                let red = reduced + (cost.total - o.cost_after);
                self.subtree(&after(scene, o), red, spent + o.spent(self.opts.rate_by()), &o.action.end(), depth - 1)
            })
            .fold(Real::NEG_INFINITY, Real::max)
    }
}

/// The first action of the best branch of depth `opts.horizon`, and whether the time
/// budget ran out; `None` when no action lowers J. `memo` may carry over from the
/// previous decision of the same run. `opts` are read as given: what they leave unset is
/// the paper's (call [`PlanOptions::for_scene`] first for the scene's defaults, as `plan`,
/// `decide` and a `Session` do).
pub fn horizon_search(
    scene: &State,
    cost: &Cost,
    ee: &Point,
    opts: &PlanOptions,
    sim: &dyn Simulator,
    memo: &Memo,
) -> Option<(Outcome, bool)> {
    memo.next_generation();
    let s = Search {
        opts,
        sim,
        memo,
        clock: Clock { start: Instant::now(), budget: opts.time_budget, ran_out: AtomicBool::new(false) },
    };
    let mut kids = children(scene, cost, ee, opts, sim, memo);
    // The greedy step's choice (runners-up included) is always a first action to weigh,
    // so that looking ahead never means not considering what H = 1 would do.
    // (Not in the paper's own tree.)
    if opts.branching != Branching::Paper {
        let greedy = from(scene, ee, opts, &memo.outcomes(scene, cost, ee, opts, sim, ActionSet::WithRunnersUp));
        if let Some(g) = best(greedy, cost.total, opts.rate_by()) {
            if !kids.iter().any(|k| k.action == g.action) {
                kids.push(g);
            }
        }
    }
    let score = |o: &Outcome| {
        s.subtree(
            &after(scene, o),
            cost.total - o.cost_after,
            o.spent(opts.rate_by()),
            &o.action.end(),
            opts.horizon - 1,
        )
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

//! The dependency-aware decision for full regions (issue 22; a departure from the paper's
//! one-step greedy, which ARCHITECTURE.md names): when every region is full, a grasp that
//! only moves an object nearer a region it cannot enter yet is a wasted action, to be
//! undone later. So, as TRLB does (Gao et al., ICRA 2022):
//!
//! 1. a *direct* action first: a grasp setting a misplaced object down in its own region,
//!    or a push that leaves more objects in place, the best of them by J_rate;
//! 2. else a *tidy* move: an object at the end of a chain (in another's way, nobody in
//!    its own; one in place reaching into another's goal) set down in its own region or on
//!    a buffer location, clear of every region another misplaced object is assigned to;
//! 3. else a *buffer* move: one object of a minimum feedback vertex set of the dependency
//!    graph (`feedback.rs`; every cycle needs one) set down the same way;
//! 4. else the greedy choice as before.
//!
//! Every direct action raises the number of objects in place; a buffer move keeps it (a
//! misplaced object stays misplaced, one in place stays in its region) and lowers the
//! number of objects in others' way, so that pair improves lexicographically at every
//! step this layer takes.

use crate::cost::Cost;
use crate::dependency::{in_place, regions_full, Dependencies};
use crate::feedback::feedback_vertex_set;
use crate::math::{Point, Real};
use crate::obstacles::Obstacles;
use crate::options::PlanOptions;
use crate::outcome::{best, Outcome};
use crate::placement::placements;
use crate::plan::Action;
use crate::scene::State;

/// The objects of `poses` in their assigned regions.
fn in_place_count(scene: &State, cost: &Cost, poses: &[crate::math::Pose]) -> usize {
    (0..poses.len()).filter(|&i| in_place(scene, cost, i, &poses[i])).count()
}

/// The layer's choice among the decision's `outcomes`, or a buffer move of its own;
/// `None` when the regions are not full (the greedy decides) or neither applies.
pub(crate) fn choose(
    scene: &State,
    cost: &Cost,
    ee: &Point,
    opts: &PlanOptions,
    outcomes: &[Outcome],
) -> Option<Outcome> {
    // Only fully labelled scenes (C = N) for now: unlabelled scenes whose regions happen
    // to be exactly full changed too (docs/results/rearrange.md), unweighed.
    if scene.categories() != scene.objects().len() || !regions_full(scene, cost) {
        return None;
    }
    let deps = Dependencies::of(scene, cost);
    let before = in_place_count(scene, cost, scene.poses());
    let direct: Vec<Outcome> = outcomes
        .iter()
        .filter(|o| match o.action {
            Action::Grasp { object, to, .. } => deps.misplaced[object] && in_place(scene, cost, object, &to),
            Action::Push { .. } => in_place_count(scene, cost, &o.state) > before,
        })
        .cloned()
        .collect();
    if let Some(o) = best(direct, cost.total, opts.rate_by) {
        return Some(o);
    }
    buffer_move(scene, cost, ee, opts, &deps)
}

/// A chain's end or else a feedback vertex set down on a buffer
/// location or in its own region where it blocks no misplaced object's region, least
/// transit there plus distance on to its own region (the trip back) first.
fn buffer_move(scene: &State, cost: &Cost, ee: &Point, opts: &PlanOptions, deps: &Dependencies) -> Option<Outcome> {
    let n = scene.objects().len();
    // First the ends of chains: objects in another's way with nobody in theirs (one in
    // place reaching into another's goal, moved within its own region); a buffer move of
    // anything else would only have to be undone. Then the cycles' feedback vertices.
    let sinks: Vec<usize> = (0..n).filter(|&k| deps.blocks(k) && deps.succ[k].is_empty()).collect();
    move_one_of(scene, cost, ee, opts, deps, &sinks)
        .or_else(|| move_one_of(scene, cost, ee, opts, deps, &feedback_vertex_set(&deps.succ).vertices))
}

/// The best buffer or own-region spot for one of `movers` (see [`buffer_move`]).
fn move_one_of(
    scene: &State,
    cost: &Cost,
    ee: &Point,
    opts: &PlanOptions,
    deps: &Dependencies,
    movers: &[usize],
) -> Option<Outcome> {
    let n = scene.objects().len();
    if movers.is_empty() {
        return None;
    }
    let wanted: Vec<usize> = {
        let mut w: Vec<usize> = (0..n).filter(|&i| deps.misplaced[i]).map(|i| cost.region[i]).collect();
        w.sort_unstable();
        w.dedup();
        w
    };
    let obstacles = Obstacles::new(scene);
    let mut tables: Vec<Option<crate::placement::Placements>> = vec![None; scene.shapes().len()];
    let mut found: Option<(Real, usize, crate::math::Pose)> = None;
    for &v in movers {
        let s = scene.objects()[v].shape;
        let cands =
            tables[s].get_or_insert_with(|| placements(scene, &obstacles, &scene.shapes()[s], &opts.grasp.placement));
        let from = scene.pose(v).point();
        let own = cost.region[v];
        let spots = (0..cands.len())
            .filter(|&c| cands.region[c].map_or(deps.misplaced[v], |j| j == own) && cands.free_for(c, v));
        for c in spots {
            let to = cands.poses[c];
            let placed = scene.shapes()[s].transformed(&to.isometry());
            let blocks =
                wanted.iter().any(|&j| j != cost.region[v] && placed.closer_than(&scene.regions()[j].polygon, 0.0));
            if blocks {
                continue;
            }
            let score = (ee - from).norm()
                + (to.point() - from).norm()
                + scene.regions()[cost.region[v]].polygon.distance(&to.point());
            if found.as_ref().is_none_or(|(b, _, _)| score < *b) {
                found = Some((score, v, to));
            }
        }
    }
    let (_, object, to) = found?;
    let action = Action::Grasp { object, from: scene.pose(object), to };
    let mut state = scene.clone();
    state.set_pose(object, to);
    let seconds = crate::duration::seconds_in(scene, &action, ee, &opts.motion);
    Some(Outcome {
        transit: action.transit_from(ee),
        seconds,
        action,
        state: state.poses().to_vec(),
        cost_after: crate::cost::cost(&state),
        region: None,
    })
}

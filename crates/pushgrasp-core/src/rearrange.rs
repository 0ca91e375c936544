//! The dependency-aware decision for full regions (issue 22; a departure from the paper's
//! one-step greedy, which ARCHITECTURE.md names): when every region is full, a grasp that
//! only moves an object nearer a region it cannot enter yet is a wasted action, to be
//! undone later. So, as TRLB does (Gao et al., ICRA 2022):
//!
//! 1. a *direct* action first: a grasp setting a misplaced object down in its own region,
//!    or a push that leaves more objects in place and fewer actions to come
//!    (`direct_push.rs`, which also says which pushes are played), the best by J_rate;
//!    Failing those, a direct grasp the placements missed: a misplaced object set down in
//!    its tight region beside whoever reaches into it (`placement::tight_fit`);
//! 2. else a *tidy* move: an object at the end of a chain (in a misplaced object's way,
//!    nobody in its own; one in place reaching into another's goal) set down in its own
//!    region or, misplaced, on a buffer location, clear of every region of an object that
//!    must move;
//! 3. else a *buffer* move: one object of a minimum feedback vertex set of the dependency
//!    graph (`feedback.rs`; every cycle needs one, in place or not) set down the same way;
//! 4. else a tidy move of an end in the way of objects in place only (such a way is often
//!    needless, a region being larger than its object);
//! 5. else the greedy choice as before.
//!
//! Steps 2-4 read the *closed* graph (`Dependencies::of`), in which objects in place that
//! are in the way of one that must move have their own edges.
//!
//! Buffer locations come from the whole ranked pool, not only the nearest few the grasp
//! planner sees: in a dense arrangement those lie across goals still to be filled, and an
//! object parked there is in another's way again (docs/results/rearrange.md).
//!
//! Every direct grasp raises the number of objects in place and sets its object wholly
//! inside its own region, in nobody's way; a tidy or buffer move takes one object out of
//! the way of those that must move and puts it in nobody's, so it lowers the number of
//! objects in others' way: by grasps, (in others' way, out of place) falls
//! lexicographically at every step the layer takes.

use crate::cost::Cost;
use crate::dependency::{in_place, regions_full, Dependencies};
use crate::direct_push::Before;
use crate::feedback::feedback_vertex_set;
use crate::math::{Point, Pose, Real};
use crate::obstacles::Obstacles;
use crate::options::PlanOptions;
use crate::outcome::{best, Outcome};
use crate::placement::{free_buffers, placements, tight_fit, Placements};
use crate::plan::Action;
use crate::scene::State;

/// The objects of `poses` in their assigned regions.
fn in_place_count(scene: &State, cost: &Cost, poses: &[Pose]) -> usize {
    (0..poses.len()).filter(|&i| in_place(scene, cost, i, &poses[i])).count()
}

/// Whether the layer decides in this state: a fully labelled scene (C = N) whose regions
/// are full. Only those for now: unlabelled scenes whose regions happen to be exactly full
/// changed too (docs/results/rearrange.md), unweighed.
pub(crate) fn applies(scene: &State, cost: &Cost) -> bool {
    scene.categories() == scene.objects().len() && regions_full(scene, cost)
}

/// The layer's choice among the decision's `outcomes` (where it [`applies`]), or a buffer
/// move of its own; `None` when neither a direct action nor a buffer move exists (the
/// greedy decides).
pub(crate) fn choose(
    scene: &State,
    cost: &Cost,
    ee: &Point,
    opts: &PlanOptions,
    outcomes: &[Outcome],
) -> Option<Outcome> {
    let deps = Dependencies::of(scene, cost, false);
    let before = in_place_count(scene, cost, scene.poses());
    // In a rearrangement a push is direct only if it also leaves fewer actions to come
    // (crate::direct_push).
    let (remaining, unit) = (Before::new(scene, cost), crate::direct_push::unit_regions(scene));
    let direct: Vec<Outcome> = outcomes
        .iter()
        .filter(|o| match o.action {
            Action::Grasp { object, to, .. } => deps.misplaced[object] && in_place(scene, cost, object, &to),
            Action::Push { .. } => {
                in_place_count(scene, cost, &o.state) > before && (!unit || remaining.pays(&o.state))
            }
        })
        .cloned()
        .collect();
    if let Some(o) = best(direct, cost.total, opts.rate_by()) {
        return Some(o);
    }
    tight_move(scene, cost, ee, opts, &deps)
        .or_else(|| buffer_move(scene, cost, ee, opts, &Dependencies::of(scene, cost, true)))
}

/// A direct grasp the grasp planner's placements missed: a misplaced object set down in
/// its own tight region beside whoever reaches into it (`placement::tight_fit`), the
/// least transit first.
fn tight_move(scene: &State, cost: &Cost, ee: &Point, opts: &PlanOptions, deps: &Dependencies) -> Option<Outcome> {
    let obstacles = Obstacles::new(scene);
    let mut found: Option<(Real, usize, Pose)> = None;
    for i in (0..scene.objects().len()).filter(|&i| deps.misplaced[i]) {
        let shape = &scene.shapes()[scene.objects()[i].shape];
        let Some(to) = tight_fit(scene, &obstacles, shape, cost.region[i], i, &deps.succ[i], &opts.grasp.placement)
        else {
            continue;
        };
        let from = scene.pose(i).point();
        let score = (ee - from).norm() + (to.point() - from).norm();
        if found.as_ref().is_none_or(|(b, _, _)| score < *b) {
            found = Some((score, i, to));
        }
    }
    let (_, object, to) = found?;
    Some(grasp_outcome(scene, ee, opts, object, to))
}

/// A chain's end or else a feedback vertex set down on a buffer location or in its own
/// region where it crosses the region of no object that must move, least transit there
/// plus distance on to its own region (the trip back) first.
fn buffer_move(scene: &State, cost: &Cost, ee: &Point, opts: &PlanOptions, deps: &Dependencies) -> Option<Outcome> {
    let n = scene.objects().len();
    // First the ends of chains: objects in another's way with nobody in theirs (one in
    // place reaching into another's goal, moved within its own region); a buffer move of
    // anything else would only have to be undone. Then the cycles' feedback vertices.
    // Ends in the way of an object in place only come last: that way is often needless
    // (a region is larger than its object), and a feedback vertex's move must be made anyway.
    let for_misplaced = |k: usize| (0..n).any(|i| deps.misplaced[i] && deps.succ[i].contains(&k));
    let (first, last): (Vec<usize>, Vec<usize>) =
        (0..n).filter(|&k| deps.blocks(k) && deps.succ[k].is_empty()).partition(|&k| for_misplaced(k));
    move_one_of(scene, cost, ee, opts, deps, &first, false)
        .or_else(|| move_one_of(scene, cost, ee, opts, deps, &feedback_vertex_set(&deps.succ).vertices, true))
        .or_else(|| move_one_of(scene, cost, ee, opts, deps, &last, false))
}

/// The best buffer or own-region spot for one of `movers` (see [`buffer_move`]): own-region
/// candidates of the placements, and buffer locations from the whole ranked pool
/// (`free_buffers`), since in a dense arrangement the nearest ones all lie across goals
/// still to be filled.
fn move_one_of(
    scene: &State,
    cost: &Cost,
    ee: &Point,
    opts: &PlanOptions,
    deps: &Dependencies,
    movers: &[usize],
    park_in_place: bool,
) -> Option<Outcome> {
    let n = scene.objects().len();
    if movers.is_empty() {
        return None;
    }
    // The goals still to be filled, with their bounding discs (most pairs are far apart).
    let wanted: Vec<(usize, Point, Real)> = {
        let mut w: Vec<usize> = (0..n).filter(|&i| deps.moving[i]).map(|i| cost.region[i]).collect();
        w.sort_unstable();
        w.dedup();
        w.into_iter()
            .map(|j| {
                let (c, r) = scene.regions()[j].polygon.bounding_disc();
                (j, c, r)
            })
            .collect()
    };
    // The wanted regions a footprint at `to` overlaps.
    let crossed = |s: usize, to: &Pose| -> Vec<usize> {
        let placed = scene.shapes()[s].transformed(&to.isometry());
        let (pc, pr) = placed.bounding_disc();
        wanted
            .iter()
            .filter(|(j, c, r)| {
                (pc - c).norm() <= pr + r + 1e-6 && placed.closer_than(&scene.regions()[*j].polygon, 0.0)
            })
            .map(|&(j, _, _)| j)
            .collect()
    };
    let obstacles = Obstacles::new(scene);
    // Per shape: its placements, and every free buffer with the wanted regions it crosses.
    type Spots = (Placements, Vec<(Pose, Option<usize>, Vec<usize>)>);
    let mut tables: Vec<Option<Spots>> = vec![None; scene.shapes().len()];
    let mut found: Option<(Real, usize, Pose)> = None;
    for &v in movers {
        let s = scene.objects()[v].shape;
        let (cands, buffers) = tables[s].get_or_insert_with(|| {
            let shape = &scene.shapes()[s];
            let opts = &opts.grasp.placement;
            let buffers = free_buffers(scene, &obstacles, shape, opts)
                .into_iter()
                .map(|(pose, blocker)| (pose, blocker, crossed(s, &pose)))
                .collect();
            (placements(scene, &obstacles, shape, opts), buffers)
        });
        let from = scene.pose(v).point();
        let own = cost.region[v];
        let clear = |crossing: &[usize]| crossing.iter().all(|&j| j == own);
        let in_own = (0..cands.len())
            .filter(|&c| cands.region[c] == Some(own) && cands.free_for(c, v))
            .map(|c| cands.poses[c])
            .filter(|to| clear(&crossed(s, to)));
        let parked = buffers
            .iter()
            .filter(|(_, b, crossing)| {
                (park_in_place || deps.misplaced[v]) && b.is_none_or(|b| b == v) && clear(crossing)
            })
            .map(|(to, _, _)| *to);
        for to in in_own.chain(parked) {
            let score =
                (ee - from).norm() + (to.point() - from).norm() + scene.regions()[own].polygon.distance(&to.point());
            if found.as_ref().is_none_or(|(b, _, _)| score < *b) {
                found = Some((score, v, to));
            }
        }
    }
    let (_, object, to) = found?;
    Some(grasp_outcome(scene, ee, opts, object, to))
}

/// Object `object` set down at `to`, as an outcome.
fn grasp_outcome(scene: &State, ee: &Point, opts: &PlanOptions, object: usize, to: Pose) -> Outcome {
    let action = Action::Grasp { object, from: scene.pose(object), to };
    let mut state = scene.clone();
    state.set_pose(object, to);
    let seconds = crate::duration::seconds_in(scene, &action, ee, &opts.motion);
    Outcome {
        transit: action.transit_from(ee),
        seconds,
        action,
        state: state.poses().to_vec(),
        cost_after: crate::cost::cost(&state),
        region: None,
    }
}

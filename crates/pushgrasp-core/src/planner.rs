//! The planning loop (paper Alg. 1 with H = 1): at each step the exact G and every G_j, the
//! exact P and every P_j, and runner-up pushes (`PlanOptions::runners_up`), each push played
//! by the simulator, and the action with the best true cost reduction per unit of
//! end-effector transit (J_rate, §6) is executed; per estimated second of motion with
//! `PlanOptions::rate_by` = `RateBy::Time` (not in the paper; [`crate::duration`]).
//!
//! When no push helps, a grasp usually still lowers J (the appendix's argument, which
//! assumes regions with 9 times more sample points than capacity). When no action lowers
//! J at all (crowded regions whose free space is fragmented, or full regions holding each
//! other's objects), the fallback makes room (`placement/make_room.rs`): an object set down
//! on a region's cell lattice, where J does not rise, or parked on a buffer location when
//! the planner's own next decisions then bring J below where it was. Every plan ends
//! (solved, out of actions, or stuck with a reason); on the crowded scenes of the property
//! test (`tests/complete.rs`) grasp-only planning always sorts, but that is a tested
//! claim, not a proof for every scene. A push whose simulated outcome leaves any object
//! out of reach is never taken (the paper's third limitation).

use crate::arm::motion::{home_joints, step_motion};
use crate::cost::{is_sorted, Cost};
use crate::grasp::plan_grasps;
use crate::horizon::Memo;
use crate::math::{Point, Pose, Real};
use crate::outcome::{best, played, strands_parked};
use crate::placement::FallbackCaps;
use crate::plan::{Action, Plan, Status, Step};
use crate::push::plan_pushes;
use crate::scene::State;
use crate::simulate::Simulator;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::options::{Branching, PlanOptions, RateBy};
use crate::outcome::{candidate_outcomes, ActionSet, Outcome};

/// Why a decision found no action.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NoAction {
    /// The regions' capacities cannot hold the objects (J is undefined).
    #[error("capacities cannot hold the objects")]
    OverCapacity,
    /// Every object is in place (within 1e-9 m), so there is nothing to do.
    #[error("already sorted")]
    Sorted,
    /// No action lowers J and no fallback move makes room.
    #[error(
        "no action lowers J = {cost:.6}: {misplaced} objects are not in place, and no free, reachable \
         placement in a region (or buffer location) takes any of them"
    )]
    Stuck {
        /// J of the state.
        cost: Real,
        /// Objects with a positive share of J.
        misplaced: usize,
    },
    /// The chosen action's joint path cannot be built (a plan ends stuck there).
    #[error("the arm cannot execute the chosen action: {reason}")]
    Unexecutable {
        /// Why not (`arm::MotionError`'s words).
        reason: String,
    },
}

fn stuck_reason(scene: &State, cost: &Cost) -> NoAction {
    let misplaced = (0..scene.objects().len()).filter(|&i| cost.share(i) > 0.0).count();
    NoAction::Stuck { cost: cost.total, misplaced }
}

/// One decision, the one call for it outside a closed loop: the next action for the
/// scene's state from end-effector position `ee` (`scene.home()` for a fresh start), with
/// its outcome (`action`, the J it is predicted to leave `cost_after`, the predicted
/// state), greedy by J_rate for H = 1, else the first action of the best branch of the
/// horizon search; the flag says whether the time budget ran out. `Err` says why there is
/// no action (sorted, or stuck). A closed loop keeps a [`crate::Session`] instead, which
/// answers the same, warm. What `opts` leave unset is chosen for the scene
/// ([`PlanOptions::for_scene`]).
pub fn decide(scene: &State, ee: &Point, opts: &PlanOptions, sim: &dyn Simulator) -> Result<(Outcome, bool), NoAction> {
    decide_with(scene, ee, &opts.for_scene(scene), sim, &Memo::default(), None)
}

/// [`decide`], with the search's memo of expanded states kept by the caller across the
/// decisions of one run (a hit saves time and changes nothing), and in an arm scene the
/// arm's joints if known (only `PlanOptions::motion_rerank` reads them).
pub(crate) fn decide_with(
    scene: &State,
    ee: &Point,
    opts: &PlanOptions,
    sim: &dyn Simulator,
    memo: &Memo,
    joints: Option<&[Real]>,
) -> Result<(Outcome, bool), NoAction> {
    // On an accepted repack's way the plan's decision is its play-out's (`repack_memo.rs`);
    // with the arm's joints known it may differ (a choice without a joint path is dropped).
    if joints.is_none() {
        if let Some(o) = memo.repack().accepted(&crate::repack_memo::state_key(scene, ee)) {
            return Ok((o, false));
        }
    }
    decide_inner(scene, ee, opts, sim, memo, Allowed::ALL, joints)
}

/// The greedy step's choice among `outcomes` (none of `rearrange.rs`'s): by the paper's
/// J_rate, or with each object outside its region counted (`per_misplaced`), or re-rated
/// by real joint paths (`motion_rerank`, J_rate by time, the joints known).
fn greedy_choice(
    scene: &State,
    cost: &Cost,
    outcomes: Vec<Outcome>,
    opts: &PlanOptions,
    joints: Option<&[Real]>,
) -> Option<Outcome> {
    match joints {
        Some(q) if opts.motion_rerank > 0 && opts.rate_by() == RateBy::Time && scene.reach().arm().is_some() => {
            crate::motion_rank::best_by_motion(scene, cost, outcomes.clone(), opts, q)
                .or_else(|| crate::stragglers::best_counting(scene, cost, outcomes, opts))
        }
        _ if opts.per_misplaced() > 0.0 => crate::stragglers::best_counting(scene, cost, outcomes, opts),
        _ => best(outcomes, cost.total, opts.rate_by()),
    }
}

/// Which of the fallback's moves a decision may take: `park` the buffer fallback and what
/// follows it (not while it plays itself out), `shift` the two-move (not while its next
/// decision is looked at), `repack` the repack.
#[derive(Clone, Copy)]
struct Allowed {
    park: bool,
    shift: bool,
    repack: Repack,
}

/// How a decision may take a repack move (`placement::repack_move`).
#[derive(Clone, Copy, PartialEq)]
enum Repack {
    /// Not at all (the parking's play-out and the two-move's look).
    Off,
    /// Only if the decisions after it, played out, bring J below every J on the way, every
    /// repack move on the way of the same repack (its key).
    Checked,
    /// Without that check, where the repack's key is the given one (else not at all):
    /// within the play-out of a checked one, its continuation.
    Continue(u64),
}

impl Allowed {
    const ALL: Allowed = Allowed { park: true, shift: true, repack: Repack::Checked };
}

/// [`decide_with`], with the fallback's moves `allowed`.
fn decide_inner(
    scene: &State,
    ee: &Point,
    opts: &PlanOptions,
    sim: &dyn Simulator,
    memo: &Memo,
    allowed: Allowed,
    joints: Option<&[Real]>,
) -> Result<(Outcome, bool), NoAction> {
    let cost = Cost::of(scene).ok_or(NoAction::OverCapacity)?;
    // Sorted as `plan` and FORMATS.md say (within 1e-9 m), though J may be a hair above 0.
    if cost.total <= 0.0 || is_sorted(scene) {
        return Err(NoAction::Sorted);
    }
    let chosen = if opts.low_level_only {
        low_level_choice(scene, &cost, ee, opts, sim).map(|o| (o, false))
    } else if opts.horizon > 1 {
        crate::horizon::horizon_search(scene, &cost, ee, opts, sim, memo).or_else(|| {
            // The paper's tree has no G or P: when no G_j or P_j helps, the greedy step.
            let greedy = || {
                let all = candidate_outcomes(scene, &cost, ee, opts, sim, ActionSet::WithRunnersUp);
                all.into_iter().filter(|o| o.progresses(scene, cost.total)).collect()
            };
            (opts.branching == Branching::Paper)
                .then(|| best(greedy(), cost.total, opts.rate_by()).map(|o| (o, false)))
                .flatten()
        })
    } else {
        // Through the memo, as the search does, so that planning ahead
        // (`Session::prepare`) serves H = 1 too; a hit changes nothing.
        memo.next_generation();
        let outcomes =
            |which| crate::horizon::from(scene, ee, opts, &memo.outcomes(scene, &cost, ee, opts, sim, which));
        // Full regions: direct moves first, buffer moves for the dependency cycles
        // (crate::rearrange), which play only the pushes the model predicts direct
        // (crate::direct_push); otherwise, or when it finds nothing, the paper's greedy.
        // With the arm's joints known, a choice whose joint path cannot be built (the map's
        // resolved set and Cartesian IK along the line can disagree near a joint limit) is
        // dropped and the choice made again without it, instead of ending the plan stuck;
        // only then do plans differ from choosing once.
        let applies = crate::rearrange::applies(scene, &cost);
        // Outside rearrangements the layer plays every push, as the greedy does: the same
        // set under the greedy's memo key, so that it is played once.
        let layer_which =
            if crate::direct_push::unit_regions(scene) { ActionSet::FullRegions } else { ActionSet::WithRunnersUp };
        let (mut layer_set, mut greedy_set): (Option<Vec<Outcome>>, Option<Vec<Outcome>>) = (None, None);
        loop {
            let layer = applies
                .then(|| {
                    let set = layer_set.get_or_insert_with(|| outcomes(layer_which));
                    crate::rearrange::choose(scene, &cost, ee, opts, set)
                })
                .flatten();
            let pick = layer.or_else(|| {
                let set = greedy_set.get_or_insert_with(|| outcomes(ActionSet::WithRunnersUp));
                greedy_choice(scene, &cost, set.clone(), opts, joints)
            });
            let Some(o) = pick else { break None };
            if executable(scene, &o.action, opts, joints) {
                break Some((o, false));
            }
            let before = layer_set.as_ref().map_or(0, Vec::len) + greedy_set.as_ref().map_or(0, Vec::len);
            for set in [&mut layer_set, &mut greedy_set].into_iter().flatten() {
                set.retain(|x| x.action != o.action);
            }
            // A move of the layer's own (a buffer) is in neither set: plan_with says why.
            if layer_set.as_ref().map_or(0, Vec::len) + greedy_set.as_ref().map_or(0, Vec::len) == before {
                break Some((o, false));
            }
        }
    };
    // No action lowers J: make room in the regions (crate::placement::make_room), or say why not.
    chosen
        .or_else(|| {
            let caps = allowed.park.then_some(&FallbackCaps::DEFAULT);
            fallback(scene, &cost, ee, opts, sim, memo, caps, allowed.shift, allowed.repack).map(|o| (o, false))
        })
        .ok_or_else(|| stuck_reason(scene, &cost))
}

/// Whether the arm, at `joints` (unknown: assumed so), has a joint path for `action`.
fn executable(scene: &State, action: &Action, opts: &PlanOptions, joints: Option<&[Real]>) -> bool {
    match (scene.reach().arm(), joints) {
        (Some(arm), Some(q)) => step_motion(arm, q, action, &opts.motion).is_ok(),
        _ => true,
    }
}

/// The state a fallback move leaves (`object` set down at `to`) and where the arm is then.
fn after_move(scene: &State, object: usize, to: Pose) -> (State, Point) {
    let mut state = scene.clone();
    state.set_pose(object, to);
    (state, Action::Grasp { object, from: scene.pose(object), to }.end())
}

/// A fallback move as an outcome.
fn room_outcome(scene: &State, ee: &Point, opts: &PlanOptions, m: &crate::placement::RoomMove) -> Outcome {
    let action = Action::Grasp { object: m.object, from: scene.pose(m.object), to: m.to };
    let mut state = scene.poses().to_vec();
    state[m.object] = m.to;
    let seconds = crate::duration::seconds_in(scene, &action, ee, &opts.motion);
    Outcome { transit: action.transit_from(ee), seconds, action, state, cost_after: m.cost_after, region: m.region }
}

/// When no action lowers J: a progress or tidy move (`make_room`), else, with `park` (the
/// fallback's caps where parking is allowed; `None` within a play-out, whose make-room
/// moves keep the default caps), the appendix's buffer fallback: an object parked on a
/// buffer location, raising J, taken only if the planner's own next decisions (at most
/// `play_out(T)`, 2T + 4, played out here with the same options, parking not allowed) reach a state below this one in (J, V) (see
/// `make_room`). Decisions are deterministic, so the plan then follows exactly that
/// continuation: over the states outside such continuations (J, V) falls at every step,
/// which is why the plan ends. Last, with `park`, a misplaced object set down overhanging
/// its region (`placement::overhang`, lowering J), then the same finer
/// (`placement::overhang_fine`); last so that plans which the other moves already solve are
/// unchanged. Then, with `shift`, the two-move (`placement::shift_candidates`): an object
/// in place shifted within its region, J not rising, taken only if the planner's own next
/// decision from there (with every fallback but the two-move; so the plan's next decision,
/// which reaches the two-move only where that one found nothing) lowers J below this
/// state's: the pair is one progress move. Last, with `repack` (`placement::repack_move`):
/// a tight region's object moved onto a packing or aside, J kept, or out of the region, J
/// free to rise, taken (`Checked`) only if the planner's own next decisions bring J below
/// every J on the way, their repack moves taken unchecked (`Continue`) and only of the same
/// packing (its key).
#[allow(clippy::too_many_arguments)]
fn fallback(
    scene: &State,
    cost: &Cost,
    ee: &Point,
    opts: &PlanOptions,
    sim: &dyn Simulator,
    memo: &Memo,
    park: Option<&FallbackCaps>,
    shift: bool,
    repack: Repack,
) -> Option<Outcome> {
    use crate::placement::{make_room, park_candidates, parked, potential, RoomMove};
    let caps = park.unwrap_or(&FallbackCaps::DEFAULT);
    let gap = opts.grasp.placement.clearance;
    let parked_now = parked(scene, &opts.grasp.placement);
    let spent = |a: &Action| crate::outcome::spent_by(scene, a, ee, opts);
    if let Some(m) = make_room(scene, cost, &spent, gap, &parked_now, caps) {
        return Some(room_outcome(scene, ee, opts, &m));
    }
    // No parking within a play-out.
    park?;
    let (j0, v0) = (cost.total, potential(scene, gap));
    let eps = crate::cost::progress_eps(j0);
    let steps = caps.play_out(scene.regions().len());
    for (object, to) in park_candidates(scene, cost, &opts.grasp.placement, caps) {
        let (mut state, mut here) = after_move(scene, object, to);
        let first = RoomMove { object, to, region: None, cost_after: crate::cost::cost(&state) };
        for _ in 0..steps {
            let j = crate::cost::cost(&state);
            if j < j0 - eps || (j <= j0 && potential(&state, gap) < v0) {
                return Some(room_outcome(scene, ee, opts, &first));
            }
            let no = Allowed { park: false, shift: false, repack: Repack::Off };
            let Ok((o, _)) = decide_inner(&state, &here, opts, sim, memo, no, None) else {
                break;
            };
            state.set_poses(&o.state);
            here = o.action.end();
        }
    }
    let last = crate::placement::overhang(scene, cost, &spent, gap, caps)
        .or_else(|| crate::placement::overhang_fine(scene, cost, &spent, gap, caps.overhang_free));
    if let Some(m) = last {
        return Some(room_outcome(scene, ee, opts, &m));
    }
    if !shift {
        return None;
    }
    for m in crate::placement::shift_candidates(scene, cost, gap, caps.shift_moves) {
        let (mut state, here) = after_move(scene, m.object, m.to);
        let look = Allowed { park: true, shift: false, repack: Repack::Off };
        let Ok((o, _)) = decide_inner(&state, &here, opts, sim, memo, look, None) else {
            continue;
        };
        state.set_poses(&o.state);
        if crate::cost::cost(&state) < j0 - eps {
            return Some(room_outcome(scene, ee, opts, &m));
        }
    }
    let (m, key) = match repack {
        Repack::Off => return None,
        Repack::Continue(key) => {
            return crate::placement::repack_move(scene, cost, gap)
                .filter(|r| r.1 == key)
                .map(|(m, _)| room_outcome(scene, ee, opts, &m))
        }
        Repack::Checked => crate::placement::repack_move(scene, cost, gap)?,
    };
    // Played out: the planner's own next decisions, their repack moves unchecked but only
    // of this repack (its key), until J is below every J on the way (by the progress
    // threshold). Each of those, checked, would take the same move: its play-out is this
    // one's tail, which ends below its own J (so the plan follows this continuation).
    // Each decision of it is kept in the memo (`repack_memo.rs`), and once it is accepted
    // those on its way answer the plan's decisions there, instead of playing them again.
    let (mut state, mut here) = after_move(scene, m.object, m.to);
    let on = Allowed { park: true, shift: true, repack: Repack::Continue(key) };
    // A time budget or a stop flag cuts a search short: such a decision is not kept.
    let pure = || opts.horizon <= 1 || (opts.time_budget.is_none() && !memo.stopped());
    let mut way = Vec::new();
    let mut least = j0;
    for _ in 0..caps.repack_play_out(scene.objects().len(), scene.regions().len()) {
        let j = crate::cost::cost(&state);
        if j < least - crate::cost::progress_eps(least) {
            memo.repack().accept(key, &way);
            return Some(room_outcome(scene, ee, opts, &m));
        }
        least = least.min(j);
        let at = crate::repack_memo::state_key(&state, &here);
        let decide = || decide_inner(&state, &here, opts, sim, memo, on, None).ok().map(|(o, _)| o);
        let o = memo.repack().decision(key, &at, decide, pure)?;
        way.push(at);
        state.set_poses(&o.state);
        here = o.action.end();
    }
    None
}

/// The paper's planning by the low-level planners alone: the larger of G's exact and P's
/// model reduction of J. The push is then played in physics; if that loses an object or
/// does not lower J, G is taken instead.
fn low_level_choice(
    scene: &State,
    cost: &Cost,
    ee: &Point,
    opts: &PlanOptions,
    sim: &dyn Simulator,
) -> Option<Outcome> {
    let parked = crate::placement::parked(scene, &opts.grasp.placement);
    let g = plan_grasps(scene, cost, &opts.grasp).overall;
    let g = g.filter(|g| {
        let action = Action::Grasp { object: g.object, from: g.from, to: g.to };
        !strands_parked(scene, cost, &parked, &action)
    });
    let grasp = g.map(|g| {
        let action = Action::Grasp { object: g.object, from: g.from, to: g.to };
        let mut state = scene.poses().to_vec();
        state[g.object] = g.to;
        let seconds = crate::duration::seconds_in(scene, &action, ee, &opts.motion);
        Outcome { transit: action.transit_from(ee), seconds, action, state, cost_after: g.cost_after, region: None }
    });
    let eps = crate::cost::progress_eps(cost.total);
    let grasp_reduction = grasp.as_ref().map_or(0.0, |g| cost.total - g.cost_after);
    let push = if opts.grasp_only { None } else { plan_pushes(scene, cost, &opts.push_options(0)).overall };
    if let Some(p) = push.filter(|p| p.reduction > grasp_reduction) {
        let action = Action::Push { start: p.start, direction: p.direction, distance: p.distance };
        if let Some((state, cost_after)) =
            played(scene, sim, p.start, p.direction, p.distance, opts.reach_margin, opts.reach_margin_per_metre)
        {
            if crate::cost::is_progress(cost.total, cost_after, true, || crate::cost::sorted_at(scene, &state)) {
                let (transit, seconds) =
                    (action.transit_from(ee), crate::duration::seconds_in(scene, &action, ee, &opts.motion));
                return Some(Outcome { transit, seconds, action, state, cost_after, region: None });
            }
        }
    }
    grasp.filter(|g| g.cost_after < cost.total - eps)
}

/// How the caller of [`plan_with`] watches a run. The core does no I/O: a progress display
/// lives outside and is told of each step here.
#[derive(Clone, Copy, Default)]
pub struct Control<'a> {
    /// Called on the planning thread after each executed step.
    pub on_step: Option<&'a dyn Fn(&Step)>,
    /// Read before each decision: once it is true, the run stops there with
    /// `Status::Interrupted` (a decision under way is finished first).
    pub stop: Option<&'a AtomicBool>,
}

/// Plans and executes from the scene's state until sorted, stuck or out of actions. The
/// executed state is the simulator's: the plan's states are what physics did. What `opts`
/// leave unset is chosen for the scene ([`PlanOptions::for_scene`]).
pub fn plan(scene: &State, opts: &PlanOptions, sim: &dyn Simulator) -> Plan {
    plan_with(scene, opts, sim, Control::default())
}

/// [`plan`], watched through `control` (the plan is the same).
pub fn plan_with(scene: &State, opts: &PlanOptions, sim: &dyn Simulator, control: Control) -> Plan {
    let opts = &opts.for_scene(scene);
    let mut state = scene.clone();
    let initial_cost = crate::cost::cost(&state);
    let mut steps = Vec::new();
    let mut ee: Point = state.home();
    let memo = Memo::default();
    // The arm's joints where the last step ended (a valid arm scene reaches home).
    let mut joints = state.reach().arm().and_then(|a| home_joints(a, &state.home()).ok());
    let status = loop {
        if is_sorted(&state) {
            break Status::Solved;
        }
        if control.stop.is_some_and(|stop| stop.load(Ordering::SeqCst)) {
            break Status::Interrupted;
        }
        if steps.len() >= opts.max_actions {
            break Status::OutOfActions { limit: opts.max_actions };
        }
        let t0 = Instant::now();
        let (chosen, out_of_time) = match decide_with(&state, &ee, opts, sim, &memo, joints.as_deref()) {
            Ok(x) => x,
            Err(reason) => break Status::Stuck { reason: reason.to_string() },
        };
        let motion = match (state.reach().arm(), &joints) {
            (Some(arm), Some(q)) => match step_motion(arm, q, &chosen.action, &opts.motion) {
                Ok(m) => Some(m),
                Err(e) => break Status::Stuck { reason: NoAction::Unexecutable { reason: e.to_string() }.to_string() },
            },
            _ => None,
        };
        if let Some(m) = &motion {
            joints = Some(m.end().to_vec());
        }
        let planning_seconds = if opts.record_time { t0.elapsed().as_secs_f64() } else { 0.0 };
        state.set_poses(&chosen.state);
        ee = chosen.action.end();
        let cost_after = crate::cost::cost(&state);
        steps.push(Step {
            cost_after,
            predicted_cost: chosen.cost_after,
            transit: chosen.transit,
            planning_seconds,
            state: chosen.state,
            action: chosen.action,
            out_of_time,
            motion,
        });
        if let (Some(on_step), Some(step)) = (control.on_step, steps.last()) {
            on_step(step);
        }
    };
    let rating = (!opts.low_level_only).then(|| opts.rating());
    Plan { initial_cost, steps, status, rating }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The play-out of a parking (`FallbackCaps::play_out`, 2T + 4): a 3-cycle of full
    /// one-slot regions, free room only beyond the row, so that only parking helps (a
    /// move to a buffer location, `region` None). The next decision, moving an object into
    /// the freed region, takes J below where it was, so a play-out of 1 decision takes the parking and one of 0
    /// finds nothing. (2T + 4 is far more than needed: see `FallbackCaps`.)
    #[test]
    fn a_parking_is_played_out_until_it_pays() {
        let scene = crate::placement::cycle_row(3, 0.036);
        let cost = Cost::of(&scene).unwrap();
        let opts = PlanOptions { grasp_only: true, record_time: false, ..PlanOptions::default() };
        let sim = crate::simulate::KinematicModel;
        let caps = FallbackCaps::DEFAULT;
        let parks = |caps: &FallbackCaps| {
            let o =
                fallback(&scene, &cost, &scene.home(), &opts, &sim, &Memo::default(), Some(caps), false, Repack::Off);
            o.is_some_and(|o| o.region.is_none())
        };
        assert!(parks(&caps));
        assert!(parks(&FallbackCaps { play_out_per_region: 0, play_out_extra: 1, ..caps }));
        assert!(!parks(&FallbackCaps { play_out_per_region: 0, play_out_extra: 0, ..caps }));
        assert_eq!(caps.play_out(3), 10);
    }

    /// Twin of the full-region layer's push filter (`direct_push::to_play`): with the
    /// kinematic model as the simulator, which is what the filter predicts by, the layer
    /// chooses the same action from the filtered candidates (`ActionSet::FullRegions`: P
    /// alone, if predicted direct) as from every grasp and P played, at every state of
    /// small rearrangements' plans. Not vacuous: the filter drops P somewhere, and the layer
    /// takes a push somewhere. Catches a filter that drops a push the layer would take (a
    /// gain of one not played, the grasp floor read the wrong way), and a FullRegions set
    /// whose P is not the greedy's P.
    #[test]
    fn the_push_filter_keeps_the_layers_choice() {
        use crate::rearrangement::{rearrangement, RearrangeParams};
        let sim = crate::simulate::KinematicModel;
        let opts = PlanOptions { record_time: false, parallel: false, ..PlanOptions::default() };
        let (mut states, mut pruned, mut pushed) = (0, 0, 0);
        for (n, density, seed) in [
            (10, 0.2, 3),
            (20, 0.2, 1),
            (30, 0.2, 2),
            (30, 0.3, 1),
            (40, 0.2, 3),
            (50, 0.2, 1),
            (50, 0.2, 2),
            (50, 0.2, 3),
            (40, 0.2, 1),
            (40, 0.2, 2),
            (30, 0.2, 1),
            (30, 0.2, 3),
        ] {
            let inst = rearrangement(&RearrangeParams { n, density, seed, ..RearrangeParams::default() }).unwrap();
            let scene = State::new(&inst.scene).unwrap();
            let p = plan(&scene, &opts, &sim);
            let (mut state, mut ee) = (scene.clone(), scene.home());
            // The first dozen states: where pushes are (later ones are grasps' to finish).
            for k in 0..=p.steps.len().min(20) {
                if k > 0 {
                    state.set_poses(&p.steps[k - 1].state);
                    ee = p.steps[k - 1].action.end();
                }
                let cost = Cost::of(&state).unwrap();
                if cost.total <= 0.0 || !crate::rearrange::applies(&state, &cost) {
                    continue;
                }
                let eps = crate::cost::progress_eps(cost.total);
                let set = |which| -> Vec<Outcome> {
                    let all = candidate_outcomes(&state, &cost, &ee, &opts, &sim, which);
                    all.into_iter().filter(|o| o.cost_after < cost.total - eps).collect()
                };
                let p = crate::push::plan_pushes(&state, &cost, &opts.push_options(0)).overall;
                let is_p = |a: &Action| {
                    p.as_ref().is_some_and(|q| {
                        *a == Action::Push { start: q.start, direction: q.direction, distance: q.distance }
                    })
                };
                let filtered = set(ActionSet::FullRegions);
                let all: Vec<Outcome> = set(ActionSet::WithRunnersUp)
                    .into_iter()
                    .filter(|o| matches!(o.action, Action::Grasp { .. }) || (o.region.is_none() && is_p(&o.action)))
                    .collect();
                let pushes = |v: &[Outcome]| v.iter().filter(|o| matches!(o.action, Action::Push { .. })).count();
                pruned += (pushes(&filtered) < pushes(&all)) as usize;
                let a = crate::rearrange::choose(&state, &cost, &ee, &opts, &filtered).map(|o| o.action);
                let b = crate::rearrange::choose(&state, &cost, &ee, &opts, &all).map(|o| o.action);
                assert_eq!(a, b, "n = {n}, D = {density}, seed {seed}, step {k}");
                pushed += matches!(a, Some(Action::Push { .. })) as usize;
                states += 1;
            }
        }
        assert!(pruned > 0 && pushed > 0, "{states} states, {pruned} pruned, {pushed} pushes taken");
    }

    /// `Status::Stuck`'s reason, `next`'s and `serve`'s messages are these words (they
    /// were strings before `NoAction`).
    #[test]
    fn no_action_says_what_the_strings_said() {
        assert_eq!(NoAction::OverCapacity.to_string(), "capacities cannot hold the objects");
        assert_eq!(NoAction::Sorted.to_string(), "already sorted");
        assert_eq!(
            NoAction::Stuck { cost: 1.25, misplaced: 3 }.to_string(),
            "no action lowers J = 1.250000: 3 objects are not in place, and no free, reachable placement in a \
             region (or buffer location) takes any of them"
        );
    }

    /// The observer sees every executed step in order and does not change the plan; a stop
    /// flag ends the run at the next step boundary, with the steps so far kept.
    #[test]
    fn control_observes_steps_and_stops_at_a_step_boundary() {
        let region = vec![[0.5, 0.5], [1.0, 0.5], [1.0, 1.0], [0.5, 1.0]];
        let poses = [[1.2, 0.0, 0.0], [-1.0, 0.3, 0.0], [0.0, -1.2, 0.0]];
        let scene = crate::scene::boxes_scene(0.05, &poses, region, [0.2, 2.0]);
        let sim = crate::simulate::KinematicModel;
        let opts = PlanOptions { record_time: false, ..PlanOptions::default() };
        let full = plan(&scene, &opts, &sim);
        assert!(full.solved() && full.steps.len() >= 2, "{:?}", full.status);

        let seen = std::cell::RefCell::new(Vec::new());
        let on_step = |s: &Step| seen.borrow_mut().push(s.action.clone());
        let watched = plan_with(&scene, &opts, &sim, Control { on_step: Some(&on_step), stop: None });
        let actions: Vec<Action> = full.steps.iter().map(|s| s.action.clone()).collect();
        assert_eq!(seen.into_inner(), actions);
        assert_eq!(watched.steps.iter().map(|s| s.action.clone()).collect::<Vec<_>>(), actions);

        let stop = AtomicBool::new(false);
        let stop_after_one = |_: &Step| stop.store(true, Ordering::SeqCst);
        let cut = plan_with(&scene, &opts, &sim, Control { on_step: Some(&stop_after_one), stop: Some(&stop) });
        assert_eq!(cut.status, Status::Interrupted);
        assert_eq!(cut.steps.len(), 1);
        assert_eq!(cut.steps[0].action, actions[0]);
        let none = plan_with(&scene, &opts, &sim, Control { on_step: None, stop: Some(&stop) });
        assert_eq!((none.status, none.steps.len()), (Status::Interrupted, 0));
    }
}

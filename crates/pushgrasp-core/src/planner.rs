//! The planning loop (paper Alg. 1 with H = 1): at each step the exact G and every G_j, the
//! exact P and every P_j, and runner-up pushes (`PlanOptions::runners_up`), each push played
//! by the simulator, and the action with the best true cost reduction per unit of
//! end-effector transit (J_rate, §6) is executed.
//!
//! When no push helps, a grasp usually still lowers J (the appendix's argument, which
//! assumes regions with 9 times more sample points than capacity). When no action lowers
//! J at all (crowded regions whose free space is fragmented, or full regions holding each
//! other's objects), the fallback makes room ([`crate::make_room`]): an object set down
//! on a region's cell lattice, where J does not rise, or parked on a buffer location when
//! the planner's own next decisions then bring J below where it was. Every plan ends
//! (solved, out of actions, or stuck with a reason); on the crowded scenes of the property
//! test (`tests/complete.rs`) grasp-only planning always sorts, but that is a tested
//! claim, not a proof for every scene. A push whose simulated outcome leaves any object
//! out of reach is never taken (the paper's third limitation).

use crate::arm::motion::{home_joints, step_motion};
use crate::arm::MotionOptions;
use crate::cost::{is_sorted, Cost};
use crate::grasp::{plan_grasps, GraspOptions};
use crate::horizon::Memo;
use crate::math::{Point, Pose, Real, Vector};
use crate::plan::{Action, Plan, Status, Step};
use crate::push::{plan_pushes, Push, PushChoice, PushOptions};
use crate::reach::Reachability;
use crate::scene::Scene;
use crate::simulate::Simulator;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Options of a planning run.
#[derive(Clone, Debug)]
pub struct PlanOptions {
    /// Stop after this many actions.
    pub max_actions: usize,
    /// Use grasps only (the paper's baseline).
    pub grasp_only: bool,
    /// No high level (the paper's "H = 1" of its second experiment): G or P, whichever
    /// the low-level planners say reduces J more (a push by its kinematic model), with no
    /// region-focused actions, no transit and no physics in the choice.
    pub low_level_only: bool,
    /// High-level horizon H (1 = greedy).
    pub horizon: usize,
    /// Not read by the planner, which makes no random choice: ties are broken in a
    /// fixed order and buffer locations are a fixed lattice, so every seed gives the same plan.
    pub seed: u64,
    /// Record planning time (off for bit-for-bit reproducible plans).
    pub record_time: bool,
    pub grasp: GraspOptions,
    /// The push planner's options. Its `alternatives` is the pool of runner-up pushes the
    /// greedy step picks `runners_up` from (0, the default: `RUNNER_UP_POOL` x
    /// `runners_up`); decisions that play no runner-up ask for none.
    pub push: PushOptions,
    /// Which actions the high-level search branches on (H > 1).
    pub branching: Branching,
    /// Seconds the search may take per decision; when it runs out, the best action found
    /// so far is taken (and the step says so).
    pub time_budget: Option<Real>,
    /// Runner-up pushes the greedy step (H = 1, and the root of a search) plays in
    /// physics besides P and every P_j: of the `RUNNER_UP_POOL` x this many next best
    /// overall pushes by model reduction, those with the best model J_rate (reduction per
    /// transit from the end effector). The model ranks pushes but physics decides: a push
    /// the model puts lower often does better in physics, or costs less transit.
    pub runners_up: usize,
    /// A push is only taken if every object it moves ends, as predicted, this far (m)
    /// inside the reachable set (or, if it started nearer the edge, reachable): a real push,
    /// or another engine's, differs from the prediction, and an object it leaves out of
    /// reach is lost (and makes the observed state invalid for `next`).
    pub reach_margin: Real,
    /// Use both cores: the search's first-level branches, the grasp and push planners side
    /// by side, the push planner's directions (with `push.parallel`) and the candidate pushes'
    /// physics (same result as serial).
    pub parallel: bool,
    /// Speed limits of an arm's joint paths (arm scenes).
    pub motion: MotionOptions,
}

/// The high-level search's branching (paper §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Branching {
    /// G and P, and G_j and P_j for every region j.
    All,
    /// The paper's cheaper variant: per region only the better (by J_rate) of G_j and P_j.
    BestPerRegion,
    /// The paper's tree exactly (Alg. 1, branching 2T): G_j and P_j for every region j, no
    /// G or P, and the root does not weigh the greedy step's choice (no runners-up). Only
    /// when no region-focused action lowers J at the root does the step fall back to the
    /// greedy choice, outside the tree.
    Paper,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            max_actions: 1000,
            grasp_only: false,
            low_level_only: false,
            horizon: 1,
            seed: 0,
            record_time: true,
            grasp: GraspOptions::default(),
            push: PushOptions::default(),
            branching: Branching::All,
            time_budget: None,
            runners_up: 16,
            // A long push's outcome differs by millimetres between engines: in closed loop
            // against a differently set rapier (examples/closed_loop.rs), an object ended
            // 2.9 mm out of reach with no margin.
            reach_margin: 0.02,
            parallel: true,
            motion: MotionOptions::default(),
        }
    }
}

/// A candidate action with its outcome.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub action: Action,
    /// Poses after the action (for a push, as the simulator played it).
    pub state: Vec<Pose>,
    /// True J of `state`.
    pub cost_after: Real,
    /// Transit from the end effector's position.
    pub transit: Real,
    /// The region a region-focused action (G_j, P_j) is for; `None` for G and P.
    pub region: Option<usize>,
}

impl Outcome {
    /// J_rate: cost reduction per unit transit (§6, Eq. transit).
    pub fn rate(&self, cost_before: Real) -> Real {
        (cost_before - self.cost_after) / self.transit.max(1e-12)
    }
}

/// The overall action then each region's, tagged with the region.
fn tagged<'a, T>(overall: &'a Option<T>, per: &'a [Option<T>]) -> Vec<(Option<usize>, &'a T)> {
    let mut v: Vec<(Option<usize>, &T)> = overall.iter().map(|x| (None, x)).collect();
    v.extend(per.iter().enumerate().filter_map(|(j, x)| x.as_ref().map(|x| (Some(j), x))));
    v
}

/// The region-focused and overall actions of a state, each with its true outcome; an
/// action that is both G and G_j (or P and P_j) appears once per tag, simulated once.
/// `which` says which (actions left out are neither simulated nor returned unless they
/// are also an action asked for). With `opts.parallel`, the grasp and push planners run
/// concurrently and the distinct pushes are simulated in parallel; the order of the
/// result is the serial one.
pub fn candidate_outcomes(
    scene: &Scene,
    cost: &Cost,
    ee: &Point,
    opts: &PlanOptions,
    sim: &dyn Simulator,
    which: Candidates,
) -> Vec<Outcome> {
    let grasps = || plan_grasps(scene, cost, &opts.grasp);
    // Runners-up cost search time (less pruning); only compute them when they are used.
    let k = if which == Candidates::WithRunnersUp { opts.runners_up } else { 0 };
    let pool = match opts.push.alternatives {
        0 => RUNNER_UP_POOL.saturating_mul(k),
        _ if k == 0 => 0,
        chosen => chosen,
    };
    let push_opts = opts.push_options(pool);
    let pushes = || if opts.grasp_only { PushChoice::default() } else { plan_pushes(scene, cost, &push_opts) };
    let (g, p) = if opts.parallel { rayon::join(grasps, pushes) } else { (grasps(), pushes()) };

    // Distinct actions (a grasp with its exact J after), and each tag's action.
    let mut tags: Vec<(Option<usize>, usize)> = Vec::new();
    let mut actions: Vec<(Action, Option<Real>)> = Vec::new();
    let mut tag = |region: Option<usize>, action: Action, known: Option<Real>| {
        if region.is_none() && which == Candidates::RegionFocused {
            return;
        }
        match actions.iter().position(|a| a.0 == action) {
            Some(k) => tags.push((region, k)),
            None => {
                tags.push((region, actions.len()));
                actions.push((action, known));
            }
        }
    };
    for (region, grasp) in tagged(&g.overall, &g.per_region) {
        let action = Action::Grasp { object: grasp.object, from: grasp.from, to: grasp.to };
        tag(region, action, Some(grasp.cost_after));
    }
    let runners_up = by_model_rate(&p.runners_up, ee, k);
    for (region, push) in tagged(&p.overall, &p.per_region).into_iter().chain(runners_up.into_iter().map(|q| (None, q)))
    {
        tag(region, Action::Push { start: push.start, direction: push.direction, distance: push.distance }, None);
    }

    // Each distinct action's outcome: a grasp's is exact; a push's is what physics did, and
    // `None` when it would lose an object.
    let evaluate = |(action, known): &(Action, Option<Real>)| -> Option<(Vec<Pose>, Real)> {
        match *action {
            Action::Grasp { object, to, .. } => {
                let mut state = scene.poses();
                state[object] = to;
                Some((state, known.expect("a grasp's J is known")))
            }
            Action::Push { start, direction, distance } => {
                played(scene, sim, start, direction, distance, opts.reach_margin)
            }
        }
    };
    let results: Vec<Option<(Vec<Pose>, Real)>> =
        if opts.parallel { actions.par_iter().map(evaluate).collect() } else { actions.iter().map(evaluate).collect() };

    let parked = crate::make_room::parked(scene, &opts.grasp.placement);
    let strands = |k: usize| strands_parked(scene, cost, &parked, &actions[k].0);
    tags.into_iter()
        .filter(|&(_, k)| !strands(k))
        .filter_map(|(region, k)| {
            let (state, cost_after) = results[k].clone()?;
            let action = actions[k].0.clone();
            Some(Outcome { transit: action.transit_from(ee), action, state, cost_after, region })
        })
        .collect()
}

/// Whether `action` lifts a parked object (see `make_room::parked`) and sets it down
/// anywhere but in its assigned region: the buffer fallback parked it so that a cyclic
/// dependency could move on, and taking it back would undo that.
fn strands_parked(scene: &Scene, cost: &Cost, parked: &[bool], action: &Action) -> bool {
    match action {
        Action::Grasp { object, to, .. } => {
            parked[*object]
                && scene.regions[cost.region[*object]].polygon.distance(&to.point()) > crate::scene::MEMBERSHIP_TOL
        }
        Action::Push { .. } => false,
    }
}

/// Of the runner-up pushes, how many times `PlanOptions::runners_up` the push planner
/// ranks by model reduction. On the push-speedup suite (24 plans), 16 played from a pool
/// of 64 gave a median of 3.7x fewer actions than grasps alone unlabelled and 4.6x less
/// transit (1.5x and 2.3x labelled), against 3.4x and 4.0x (1.6x, 2.2x) for the 16 best
/// by reduction alone and 3.7x and 4.3x (1.5x, 2.1x) for the 32 best, which play twice
/// as many pushes.
pub const RUNNER_UP_POOL: usize = 4;

/// The `k` pushes with the best model J_rate (model reduction per transit from `ee`),
/// ties to the one the model ranks higher.
fn by_model_rate<'a>(pushes: &'a [Push], ee: &Point, k: usize) -> Vec<&'a Push> {
    let rate = |q: &Push| {
        let transit = Action::Push { start: q.start, direction: q.direction, distance: q.distance }.transit_from(ee);
        q.reduction / transit.max(1e-12)
    };
    let mut ranked: Vec<&Push> = pushes.iter().collect();
    ranked.sort_by(|a, b| rate(b).total_cmp(&rate(a)));
    ranked.truncate(k);
    ranked
}

/// A push played by the simulator: the poses after it and their true J, or `None` when
/// it would leave an object out of reach, or move one into the `margin` band along the
/// reach's edge (never lose an object, even where the real push differs a little).
fn played(
    scene: &Scene,
    sim: &dyn Simulator,
    start: Point,
    direction: Vector,
    distance: Real,
    margin: Real,
) -> Option<(Vec<Pose>, Real)> {
    let state = sim.push(scene, start, direction, distance);
    let reach = &scene.reach;
    let lost = |(o, q): (&crate::scene::Object, &Pose)| {
        let (before, after) = (o.pose.point(), q.point());
        !after.x.is_finite()
            || !after.y.is_finite()
            || !reach.reach(&after)
            || (after != before && !reach.reach_within(&after, margin) && reach.reach_within(&before, margin))
    };
    if scene.objects.iter().zip(&state).any(lost) {
        return None;
    }
    let mut after = scene.clone();
    for (o, q) in after.objects.iter_mut().zip(&state) {
        o.pose = *q;
    }
    Some((state, Cost::of(&after).map_or(Real::INFINITY, |c| c.total)))
}

impl PlanOptions {
    /// The push planner's options for a decision: `alternatives` runners-up by model
    /// reduction, and parallel only where the plan is.
    fn push_options(&self, alternatives: usize) -> PushOptions {
        PushOptions { alternatives, parallel: self.parallel && self.push.parallel, ..self.push.clone() }
    }
}

/// Which candidate actions of a state to evaluate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Candidates {
    /// Every G_j and P_j.
    RegionFocused,
    /// G and P too.
    WithOverall,
    /// And runner-up pushes to P, judged by physics and transit (the greedy H = 1 step:
    /// a push the model ranks lower may do better in physics, or cost less transit); which
    /// ones depends on the end effector's position (`PlanOptions::runners_up`).
    WithRunnersUp,
}

/// The best outcome by J_rate among those that lower J, ties to the earlier candidate.
pub(crate) fn best(outcomes: Vec<Outcome>, cost_before: Real) -> Option<Outcome> {
    let eps = crate::cost::progress_eps(cost_before);
    outcomes.into_iter().filter(|o| o.cost_after < cost_before - eps).fold(None, |acc: Option<Outcome>, o| match acc {
        Some(a) if a.rate(cost_before) >= o.rate(cost_before) => Some(a),
        _ => Some(o),
    })
}

fn stuck_reason(scene: &Scene, cost: &Cost) -> String {
    let misplaced = (0..scene.objects.len()).filter(|&i| cost.share(i) > 0.0).count();
    format!(
        "no action lowers J = {:.6}: {misplaced} objects are not in place, and no free, reachable \
         placement in a region (or buffer location) takes any of them",
        cost.total
    )
}

/// Chooses the next action from end-effector position `ee`: greedy by J_rate for H = 1,
/// else the first action of the best branch of the horizon search. The flag says whether
/// the time budget ran out.
pub fn decide(scene: &Scene, ee: &Point, opts: &PlanOptions, sim: &dyn Simulator) -> Result<(Outcome, bool), String> {
    decide_with(scene, ee, opts, sim, &Memo::default())
}

/// [`decide`], with the search's memo of expanded states kept by the caller across the
/// decisions of one run (a hit saves time and changes nothing).
pub fn decide_with(
    scene: &Scene,
    ee: &Point,
    opts: &PlanOptions,
    sim: &dyn Simulator,
    memo: &Memo,
) -> Result<(Outcome, bool), String> {
    decide_inner(scene, ee, opts, sim, memo, true)
}

/// [`decide_with`]; `park` allows the buffer fallback (not while it plays itself out).
fn decide_inner(
    scene: &Scene,
    ee: &Point,
    opts: &PlanOptions,
    sim: &dyn Simulator,
    memo: &Memo,
    park: bool,
) -> Result<(Outcome, bool), String> {
    let cost = Cost::of(scene).ok_or_else(|| "capacities cannot hold the objects".to_string())?;
    // Sorted as `plan` and FORMATS.md say (within 1e-9 m), though J may be a hair above 0.
    if cost.total <= 0.0 || is_sorted(scene) {
        return Err("already sorted".into());
    }
    let chosen = if opts.low_level_only {
        low_level_choice(scene, &cost, ee, opts, sim).map(|o| (o, false))
    } else if opts.horizon > 1 {
        crate::horizon::search(scene, &cost, ee, opts, sim, memo).or_else(|| {
            // The paper's tree has no G or P: when no G_j or P_j helps, the greedy step.
            let greedy = || candidate_outcomes(scene, &cost, ee, opts, sim, Candidates::WithRunnersUp);
            (opts.branching == Branching::Paper).then(|| best(greedy(), cost.total).map(|o| (o, false))).flatten()
        })
    } else {
        best(candidate_outcomes(scene, &cost, ee, opts, sim, Candidates::WithRunnersUp), cost.total).map(|o| (o, false))
    };
    // No action lowers J: make room in the regions (crate::make_room), or say why not.
    chosen
        .or_else(|| fallback(scene, &cost, ee, opts, sim, memo, park).map(|o| (o, false)))
        .ok_or_else(|| stuck_reason(scene, &cost))
}

/// A fallback move as an outcome.
fn room_outcome(scene: &Scene, ee: &Point, m: &crate::make_room::RoomMove) -> Outcome {
    let action = Action::Grasp { object: m.object, from: scene.objects[m.object].pose, to: m.to };
    let mut state = scene.poses();
    state[m.object] = m.to;
    Outcome { transit: action.transit_from(ee), action, state, cost_after: m.cost_after, region: m.region }
}

/// When no action lowers J: a progress or tidy move (`make_room`), else, with `park`, the
/// appendix's buffer fallback: an object parked on a buffer location, raising J, taken only
/// if the planner's own next decisions (at most 2T + 4, played out here with the same
/// options, parking not allowed) reach a state below this one in (J, V) (see
/// `make_room`). Decisions are deterministic, so the plan then follows exactly that
/// continuation: over the states outside such continuations (J, V) falls at every step,
/// which is why the plan ends.
fn fallback(
    scene: &Scene,
    cost: &Cost,
    ee: &Point,
    opts: &PlanOptions,
    sim: &dyn Simulator,
    memo: &Memo,
    park: bool,
) -> Option<Outcome> {
    use crate::make_room::{make_room, park_candidates, parked, potential, RoomMove};
    let gap = opts.grasp.placement.clearance;
    let parked_now = parked(scene, &opts.grasp.placement);
    if let Some(m) = make_room(scene, cost, ee, gap, &parked_now) {
        return Some(room_outcome(scene, ee, &m));
    }
    if !park {
        return None;
    }
    let (j0, v0) = (cost.total, potential(scene, gap));
    let eps = crate::cost::progress_eps(j0);
    let steps = 2 * scene.regions.len() + 4;
    for (object, to) in park_candidates(scene, cost, &opts.grasp.placement) {
        let mut state = scene.clone();
        state.objects[object].pose = to;
        let first = RoomMove { object, to, region: None, cost_after: crate::cost::cost(&state) };
        let mut here = to.point();
        for _ in 0..steps {
            let j = crate::cost::cost(&state);
            if j < j0 - eps || (j <= j0 && potential(&state, gap) < v0) {
                return Some(room_outcome(scene, ee, &first));
            }
            let Ok((o, _)) = decide_inner(&state, &here, opts, sim, memo, false) else { break };
            for (obj, q) in state.objects.iter_mut().zip(&o.state) {
                obj.pose = *q;
            }
            here = o.action.end();
        }
    }
    None
}

/// The paper's planning by the low-level planners alone: the larger of G's exact and P's
/// model reduction of J. The push is then played in physics; if that loses an object or
/// does not lower J, G is taken instead.
fn low_level_choice(
    scene: &Scene,
    cost: &Cost,
    ee: &Point,
    opts: &PlanOptions,
    sim: &dyn Simulator,
) -> Option<Outcome> {
    let parked = crate::make_room::parked(scene, &opts.grasp.placement);
    let g = plan_grasps(scene, cost, &opts.grasp).overall;
    let g = g.filter(|g| {
        let action = Action::Grasp { object: g.object, from: g.from, to: g.to };
        !strands_parked(scene, cost, &parked, &action)
    });
    let grasp = g.map(|g| {
        let action = Action::Grasp { object: g.object, from: g.from, to: g.to };
        let mut state = scene.poses();
        state[g.object] = g.to;
        Outcome { transit: action.transit_from(ee), action, state, cost_after: g.cost_after, region: None }
    });
    let eps = crate::cost::progress_eps(cost.total);
    let grasp_reduction = grasp.as_ref().map_or(0.0, |g| cost.total - g.cost_after);
    let push = if opts.grasp_only { None } else { plan_pushes(scene, cost, &opts.push_options(0)).overall };
    if let Some(p) = push.filter(|p| p.reduction > grasp_reduction) {
        let action = Action::Push { start: p.start, direction: p.direction, distance: p.distance };
        if let Some((state, cost_after)) = played(scene, sim, p.start, p.direction, p.distance, opts.reach_margin) {
            if cost_after < cost.total - eps {
                return Some(Outcome { transit: action.transit_from(ee), action, state, cost_after, region: None });
            }
        }
    }
    grasp.filter(|g| g.cost_after < cost.total - eps)
}

/// The next action for the scene's state (the end effector at `robot.home`) and the J it
/// is predicted to leave, or `None` when no action lowers J (sorted, or stuck).
pub fn next_action(scene: &Scene, opts: &PlanOptions, sim: &dyn Simulator) -> Option<(Action, Real)> {
    next_action_from(scene, &scene.home, opts, sim)
}

/// [`next_action`] with the end effector at `ee`.
pub fn next_action_from(scene: &Scene, ee: &Point, opts: &PlanOptions, sim: &dyn Simulator) -> Option<(Action, Real)> {
    decide(scene, ee, opts, sim).ok().map(|(o, _)| (o.action, o.cost_after))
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
/// executed state is the simulator's: the plan's states are what physics did.
pub fn plan(scene: &Scene, opts: &PlanOptions, sim: &dyn Simulator) -> Plan {
    plan_with(scene, opts, sim, Control::default())
}

/// [`plan`], watched through `control` (the plan is the same).
pub fn plan_with(scene: &Scene, opts: &PlanOptions, sim: &dyn Simulator, control: Control) -> Plan {
    let mut state = scene.clone();
    let initial_cost = crate::cost::cost(&state);
    let mut steps = Vec::new();
    let mut ee: Point = state.home;
    let memo = Memo::default();
    // The arm's joints where the last step ended (a valid arm scene reaches home).
    let mut joints = state.reach.arm().and_then(|a| home_joints(a, &state.home).ok());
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
        let (chosen, out_of_time) = match decide_with(&state, &ee, opts, sim, &memo) {
            Ok(x) => x,
            Err(reason) => break Status::Stuck { reason },
        };
        let motion = match (state.reach.arm(), &joints) {
            (Some(arm), Some(q)) => match step_motion(arm, q, &chosen.action, &opts.motion) {
                Ok(m) => Some(m),
                Err(e) => break Status::Stuck { reason: format!("the arm cannot execute the chosen action: {e}") },
            },
            _ => None,
        };
        if let Some(m) = &motion {
            joints = Some(m.end().to_vec());
        }
        let planning_seconds = if opts.record_time { t0.elapsed().as_secs_f64() } else { 0.0 };
        for (o, q) in state.objects.iter_mut().zip(&chosen.state) {
            o.pose = *q;
        }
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
    Plan { initial_cost, steps, status }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn push(x: Real, distance: Real, reduction: Real) -> Push {
        Push {
            start: Point::new(x, 0.0),
            direction: Vector::new(0.0, 1.0),
            distance,
            reduction,
            focused_reduction: reduction,
            moved: Vec::new(),
        }
    }

    /// Runners-up are ranked by model reduction per transit from the end effector, not by
    /// reduction, and ties keep the model's order.
    /// Regression (issue 15): a caller's `PushOptions::alternatives` (the pool the greedy
    /// step draws its runner-up pushes from) was overwritten by 4 x `runners_up` at every
    /// decision. A pool of 1 now gives at most one runner-up besides P.
    #[test]
    fn a_callers_runner_up_pool_is_kept() {
        use crate::generate::{generate, GenParams};
        let scene = Scene::new(&generate(&GenParams { n: 40, seed: 2, ..GenParams::default() }).unwrap()).unwrap();
        let cost = Cost::of(&scene).unwrap();
        let count = |opts: &PlanOptions| {
            let all = candidate_outcomes(
                &scene,
                &cost,
                &scene.home,
                opts,
                &crate::simulate::KinematicModel,
                Candidates::WithRunnersUp,
            );
            all.iter().filter(|o| o.region.is_none() && matches!(o.action, Action::Push { .. })).count()
        };
        let default = PlanOptions { parallel: false, ..PlanOptions::default() };
        assert!(count(&default) > 2, "the default plays several runners-up");
        let pool = PlanOptions { push: PushOptions { alternatives: 1, ..PushOptions::default() }, ..default };
        assert!(count(&pool) <= 2, "P and at most one runner-up");
    }

    #[test]
    fn runners_up_are_picked_by_model_rate() {
        let ee = Point::new(0.0, 0.0);
        // Rates 1.0 / 2 = 0.5, 0.9 / 1 = 0.9, 0.8 / 1 = 0.8, 0.5 / 1 = 0.5.
        let pool = [push(1.0, 1.0, 1.0), push(0.5, 0.5, 0.9), push(0.0, 1.0, 0.8), push(0.0, 1.0, 0.5)];
        let picked = by_model_rate(&pool, &ee, 3);
        assert_eq!(picked, vec![&pool[1], &pool[2], &pool[0]]);
        // From (1, 0), the push that starts there is the cheapest to reach.
        let picked = by_model_rate(&pool, &Point::new(1.0, 0.0), 1);
        assert_eq!(picked, vec![&pool[0]]);
        assert!(by_model_rate(&pool, &ee, 0).is_empty());
    }

    /// Regression (issue 15): progress was J dropping by 1e-9 max(1, J), an absolute 1e-9 m
    /// below J = 1, so on a small scene (or the end of any plan) a real 0.1% drop of
    /// J = 5e-7 did not count while the same drop of J = 5 did. Progress is relative to J
    /// (with a 1e-15 m floor against rounding).
    #[test]
    fn progress_is_relative_to_j() {
        let outcome = |cost_after: Real| Outcome {
            action: Action::Grasp { object: 0, from: Pose::new(0.0, 0.0, 0.0), to: Pose::new(0.1, 0.0, 0.0) },
            state: Vec::new(),
            cost_after,
            transit: 0.1,
            region: None,
        };
        for j in [5e-7, 5e-3, 5.0, 5e3] {
            assert!(best(vec![outcome(j * 0.999)], j).is_some(), "a 0.1% drop of J = {j}");
            assert!(best(vec![outcome(j * (1.0 - 1e-10))], j).is_none(), "a 1e-10 drop of J = {j}");
        }
        assert!(best(vec![outcome(5e-7 - 1e-16)], 5e-7).is_none(), "rounding");
    }

    /// A "simulator" that moves object 0 to a fixed point, whatever the push.
    struct MovesTo(Point);
    impl Simulator for MovesTo {
        fn push(&self, scene: &Scene, _: Point, _: Vector, _: Real) -> Vec<Pose> {
            let mut poses = scene.poses();
            (poses[0].x, poses[0].y) = (self.0.x, self.0.y);
            poses
        }
    }

    /// One 5 cm box at `x` on the axis, reach 0.2-2 m about the origin.
    fn one_box(x: Real) -> Scene {
        crate::scene::boxes_scene(
            0.05,
            &[[x, 0.0, 0.0]],
            vec![[0.5, 0.5], [1.0, 0.5], [1.0, 1.0], [0.5, 1.0]],
            [0.2, 2.0],
        )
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

    /// A push may not move an object into the margin along the reach's edge, nor out of
    /// reach; one that starts in the margin may stay there.
    #[test]
    fn pushes_keep_objects_inside_the_reach_margin() {
        let play = |from: Real, to: Real, margin: Real| {
            played(&one_box(from), &MovesTo(Point::new(to, 0.0)), Point::origin(), Vector::x(), 0.1, margin).is_some()
        };
        assert!(play(1.0, 1.95, 0.02));
        assert!(!play(1.0, 1.99, 0.02), "into the margin");
        assert!(play(1.0, 1.99, 0.0), "no margin");
        assert!(!play(1.0, 2.01, 0.0), "out of reach");
        assert!(!play(1.0, 0.21, 0.02), "into the inner margin");
        assert!(play(1.99, 1.995, 0.02), "started in the margin, still reachable");
        assert!(!play(1.99, 2.001, 0.02), "started in the margin, out of reach");
    }
}

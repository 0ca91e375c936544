//! A decision's candidates and their outcomes (paper §6): the low-level planners' actions
//! (G, P, every G_j and P_j, runner-up pushes) of a state, each with its true outcome (a
//! push as the simulator played it, never one that loses an object), and the best of them
//! by J_rate (per metre of transit, the paper's, or per estimated second of motion).

use crate::cost::Cost;
use crate::grasp::plan_grasps;
use crate::math::{Point, Pose, Real, Vector};
use crate::options::{PlanOptions, RateBy};
use crate::plan::Action;
use crate::push::{plan_pushes, Push, PushChoice};
use crate::reach::Reachability;
use crate::scene::State;
use crate::simulate::Simulator;
use rayon::prelude::*;

/// A candidate action with its outcome.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The action.
    pub action: Action,
    /// Poses after the action (for a push, as the simulator played it).
    pub state: Vec<Pose>,
    /// True J of `state`.
    pub cost_after: Real,
    /// Transit from the end effector's position.
    pub transit: Real,
    /// Estimated seconds of motion from the end effector's position ([`crate::seconds_in`]).
    pub seconds: Real,
    /// The region a region-focused action (G_j, P_j) is for; `None` for G and P.
    pub region: Option<usize>,
}

impl Outcome {
    /// J_rate: cost reduction per unit transit (§6, Eq. transit).
    pub fn rate(&self, cost_before: Real) -> Real {
        self.rate_by(cost_before, RateBy::Transit)
    }

    /// What the action spends: its transit or its seconds.
    pub fn spent(&self, by: RateBy) -> Real {
        match by {
            RateBy::Transit => self.transit,
            RateBy::Time => self.seconds,
        }
    }

    /// J_rate: cost reduction per metre of transit or per second of motion.
    pub fn rate_by(&self, cost_before: Real, by: RateBy) -> Real {
        (cost_before - self.cost_after) / self.spent(by).max(1e-12)
    }

    /// Whether the action is progress from `scene`, whose J is `cost_before`
    /// ([`crate::cost::is_progress`]: a push by 0.1 mm unless it sorts).
    pub(crate) fn progresses(&self, scene: &State, cost_before: Real) -> bool {
        let push = matches!(self.action, Action::Push { .. });
        crate::cost::is_progress(cost_before, self.cost_after, push, || crate::cost::sorted_at(scene, &self.state))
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
/// `opts` are read as given: what they leave unset is the paper's (call
/// [`PlanOptions::for_scene`] first for the scene's defaults, as `plan` and `decide` do).
pub fn candidate_outcomes(
    scene: &State,
    cost: &Cost,
    ee: &Point,
    opts: &PlanOptions,
    sim: &dyn Simulator,
    which: ActionSet,
) -> Vec<Outcome> {
    let grasps = || plan_grasps(scene, cost, &opts.grasp);
    // Runners-up cost search time (less pruning); only compute them when they are used.
    let k = if which == ActionSet::WithRunnersUp { opts.runners_up } else { 0 };
    let pool = match opts.push.alternatives {
        0 => RUNNER_UP_POOL.saturating_mul(k),
        _ if k == 0 => 0,
        chosen => chosen,
    };
    // The full-region layer in a rearrangement plays P alone (`direct_push.rs` says why);
    // its pool is already 0 (k = 0 outside `WithRunnersUp`).
    let overall_only = which == ActionSet::FullRegions;
    let push_opts = opts.push_options(pool);
    let pushes = || match (opts.grasp_only, overall_only) {
        (true, _) => PushChoice::default(),
        (false, true) => crate::push::plan_overall_pushes(scene, cost, &push_opts),
        (false, false) => plan_pushes(scene, cost, &push_opts),
    };
    let (g, p) = if opts.parallel { rayon::join(grasps, pushes) } else { (grasps(), pushes()) };

    // Distinct actions (a grasp with its exact J after), and each tag's action.
    let mut tags: Vec<(Option<usize>, usize)> = Vec::new();
    let mut actions: Vec<(Action, Option<Real>)> = Vec::new();
    let tag = |tags: &mut Vec<_>, actions: &mut Vec<_>, region, action, known| {
        add_tag(tags, actions, which, region, action, known)
    };
    for (region, grasp) in tagged(&g.overall, &g.per_region) {
        let action = Action::Grasp { object: grasp.object, from: grasp.from, to: grasp.to };
        tag(&mut tags, &mut actions, region, action, Some(grasp.cost_after));
    }
    let spent = |a: &Action| spent_by(scene, a, ee, opts);
    // Every runner-up of the pool, best model J_rate first: the first `k` are played, and
    // then as many more as the margins refused (see below).
    let ranked = by_model_rate(&p.runners_up, &spent, p.runners_up.len());
    let first = ranked.len().min(k);
    // The full-region layer's filter, on P and the focused ones and on every runner-up
    // (refilled ones too) apart, so that which are runners-up does not rest on the
    // filter's keeping them last.
    let play = |pushes: Vec<_>| match which {
        ActionSet::FullRegions if !pushes.is_empty() => crate::direct_push::to_play(scene, cost, &g, pushes, &spent),
        _ => pushes,
    };
    let as_action = |q: &Push| Action::Push { start: q.start, direction: q.direction, distance: q.distance };
    for (region, push) in play(tagged(&p.overall, &p.per_region)) {
        tag(&mut tags, &mut actions, region, as_action(push), None);
    }
    let mut runner_ups: Vec<usize> = Vec::new();
    for (_, push) in play(ranked[..first].iter().map(|&q| (None, q)).collect()) {
        runner_ups.extend(tag(&mut tags, &mut actions, None, as_action(push), None));
    }

    // Each distinct action's outcome: a grasp's is exact; a push's is what physics did, and
    // `None` when it would lose an object.
    let evaluate = |(action, known): &(Action, Option<Real>)| -> Option<(Vec<Pose>, Real)> {
        match *action {
            Action::Grasp { object, to, .. } => {
                let mut state = scene.poses().to_vec();
                state[object] = to;
                Some((state, known.expect("a grasp's J is known")))
            }
            Action::Push { start, direction, distance } => {
                played(scene, sim, start, direction, distance, opts.reach_margin, opts.reach_margin_per_metre)
            }
        }
    };
    let mut results: Vec<Option<(Vec<Pose>, Real)>> = Vec::new();
    let mut next = first;
    loop {
        let fresh = &actions[results.len()..];
        if opts.parallel {
            results.par_extend(fresh.par_iter().map(evaluate));
        } else {
            results.extend(fresh.iter().map(evaluate));
        }
        // With `refill_runners_up`, a runner-up slot is for a push the decision may take:
        // where the margins refuse some (long pushes into regions near the reach's edge,
        // whose wide band grows with the push: 62 of a pool of 64 in a TX90 N = 50 state of
        // the 3D loop), the next of the pool by model J_rate are played in their place, so
        // that which pushes are weighed does not depend on how many refused ones a rating
        // happens to rank first.
        let taken = runner_ups.iter().filter(|&&i| results[i].is_some()).count();
        if !opts.refill_runners_up() || taken >= k || next == ranked.len() {
            break;
        }
        let more = (k - taken).min(ranked.len() - next);
        for (_, q) in play(ranked[next..next + more].iter().map(|&q| (None, q)).collect()) {
            runner_ups.extend(tag(&mut tags, &mut actions, None, as_action(q), None));
        }
        next += more;
    }

    let parked = crate::placement::parked(scene, &opts.grasp.placement);
    let strands = |k: usize| strands_parked(scene, cost, &parked, &actions[k].0);
    tags.into_iter()
        .filter(|&(_, k)| !strands(k))
        .filter_map(|(region, k)| {
            let (state, cost_after) = results[k].clone()?;
            let action = actions[k].0.clone();
            let seconds = crate::duration::seconds_in(scene, &action, ee, &opts.motion);
            Some(Outcome { transit: action.transit_from(ee), seconds, action, state, cost_after, region })
        })
        .collect()
}

/// Tags `action` for `region` (an action already tagged is not added again): the index of
/// its action, or `None` where `which` leaves the tag out.
fn add_tag(
    tags: &mut Vec<(Option<usize>, usize)>,
    actions: &mut Vec<(Action, Option<Real>)>,
    which: ActionSet,
    region: Option<usize>,
    action: Action,
    known: Option<Real>,
) -> Option<usize> {
    if region.is_none() && which == ActionSet::RegionFocused {
        return None;
    }
    let k = actions.iter().position(|a| a.0 == action).unwrap_or_else(|| {
        actions.push((action, known));
        actions.len() - 1
    });
    tags.push((region, k));
    Some(k)
}

/// Whether `action` lifts a parked object (see `placement::parked`) and sets it down
/// anywhere but in its assigned region: the buffer fallback parked it so that a cyclic
/// dependency could move on, and taking it back would undo that.
pub(crate) fn strands_parked(scene: &State, cost: &Cost, parked: &[bool], action: &Action) -> bool {
    match action {
        Action::Grasp { object, to, .. } => {
            parked[*object]
                && scene.regions()[cost.region[*object]].polygon.distance(&to.point()) > crate::scene::MEMBERSHIP_TOL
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

/// What `action` spends from `ee` by `opts.rate_by()`: its transit or its seconds.
pub(crate) fn spent_by(scene: &State, action: &Action, ee: &Point, opts: &PlanOptions) -> Real {
    match opts.rate_by() {
        RateBy::Transit => action.transit_from(ee),
        RateBy::Time => crate::duration::seconds_in(scene, action, ee, &opts.motion),
    }
}

/// The `k` pushes with the best model J_rate (model reduction per what the push spends,
/// `spent`), ties to the one the model ranks higher.
fn by_model_rate<'a>(pushes: &'a [Push], spent: &dyn Fn(&Action) -> Real, k: usize) -> Vec<&'a Push> {
    let rate = |q: &Push| {
        let spent = spent(&Action::Push { start: q.start, direction: q.direction, distance: q.distance });
        q.reduction / spent.max(1e-12)
    };
    let mut ranked: Vec<&Push> = pushes.iter().collect();
    ranked.sort_by(|a, b| rate(b).total_cmp(&rate(a)));
    ranked.truncate(k);
    ranked
}

/// A push played by the simulator: the poses after it and their true J, or `None` when
/// it would leave an object out of reach, or move one into the band along the reach's
/// edge `margin` plus `per_metre` metres per metre of the push wide (never lose an object, even
/// where the real push differs from the prediction), or move one the bar may tip over
/// ([`State::tips`]: only grasps move those).
pub(crate) fn played(
    scene: &State,
    sim: &dyn Simulator,
    start: Point,
    direction: Vector,
    distance: Real,
    margin: Real,
    per_metre: Real,
) -> Option<(Vec<Pose>, Real)> {
    let state = sim.push(scene, start, direction, distance);
    let reach = scene.reach();
    let lost = |(p, q): (&Pose, &Pose)| {
        let (before, after) = (p.point(), q.point());
        if !after.x.is_finite() || !after.y.is_finite() || !reach.reach(&after) {
            return true;
        }
        if after == before || !reach.reach_within(&before, margin) {
            return false;
        }
        if per_metre <= 0.0 {
            // The one test as before (bit for bit the same plans).
            return !reach.reach_within(&after, margin);
        }
        // A carried object may stop anywhere short of its predicted end (it slips off the
        // bar): its whole way there must lie in reach, not only its ends. A push past the
        // UR10's base carried a cube through the unreachable disc about it in 2D; in 3D the
        // cube stopped there (UR10 N = 50 seed 2, docs/results/large3d.md, "Long pushes").
        if !carried_in_reach(reach, &before, &after, margin) {
            return true;
        }
        let wide = margin + per_metre * distance;
        // Short of the wide band, an object may still end where it is no nearer the edge
        // than it started (a push along or away from the edge): the band is there for a
        // long push's overshoot towards the edge, and without this an object between the
        // two bands could not be moved at all, not even inwards.
        if reach.reach_within(&after, wide) {
            return false;
        }
        // Nor may the overshoot the band is for take it out: carried on along its own way
        // by `per_metre` of the way it came, it must still lie `margin` inside. Without
        // this an object carried along a curved edge at one depth (a chord of the outer
        // circle) passed, though its overshoot runs out of reach.
        let ahead = after + (after - before) * per_metre;
        if !reach.reach_within(&ahead, margin) || !carried_in_reach(reach, &after, &ahead, margin) {
            return true;
        }
        depth(reach, &after, wide) < depth(reach, &before, wide) - DEPTH_TOL
    };
    let refused = |(i, pq): (usize, (&Pose, &Pose))| lost(pq) || (scene.tips(i) && pose_moved(pq.0, pq.1));
    if scene.poses().iter().zip(&state).enumerate().any(refused) {
        return None;
    }
    let mut after = scene.clone();
    after.set_poses(&state);
    Some((state, Cost::of(&after).map_or(Real::INFINITY, |c| c.total)))
}

/// Whether an action moved an object from `before` to `after`: by more than [`MOVED_BY`]
/// or turned by more than [`TURNED_BY`] (wrapped, so a pose at the seam at +-pi counts as
/// still). Physics settles an untouched neighbour by less. A push may move no object that
/// tips by this measure, and the 3D closed loop calls an action that moved none idle.
pub fn pose_moved(before: &Pose, after: &Pose) -> bool {
    (after.point() - before.point()).norm() > MOVED_BY
        || crate::arm::reachability::wrap_angle(after.theta - before.theta).abs() > TURNED_BY
}

/// See [`pose_moved`] (m).
const MOVED_BY: Real = 1e-4;
/// See [`pose_moved`] (rad).
const TURNED_BY: Real = 1e-3;

/// Whether every point of the straight way from `before` to `after` (sampled every
/// [`CARRY_STEP`], the ends excluded: the caller checks them) lies `margin` inside the
/// reach: where a pushed object that slips off the bar may stop.
fn carried_in_reach(reach: &dyn Reachability, before: &Point, after: &Point, margin: Real) -> bool {
    let way = after - before;
    let n = (way.norm() / CARRY_STEP).ceil() as usize;
    (1..n).all(|k| reach.reach_within(&(before + way * (k as Real / n as Real)), margin))
}

/// The spacing of [`carried_in_reach`]'s samples (m): a fifth of a 5 cm cube.
const CARRY_STEP: Real = 0.01;

/// How much shallower than its start an object may end short of the wide band (m): the
/// depth is found by bisection to about this.
const DEPTH_TOL: Real = 1e-3;

/// How far inside the reach's edges `x` lies, up to `most` (to about [`DEPTH_TOL`] / 4):
/// the largest margin `reach_within` grants it.
fn depth(reach: &dyn Reachability, x: &Point, most: Real) -> Real {
    if reach.reach_within(x, most) {
        return most;
    }
    let (mut lo, mut hi) = (0.0, most);
    while hi - lo > DEPTH_TOL / 4.0 {
        let mid = (lo + hi) / 2.0;
        if reach.reach_within(x, mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Which candidate actions of a state to evaluate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ActionSet {
    /// Every G_j and P_j.
    RegionFocused,
    /// G and P too.
    WithOverall,
    /// And runner-up pushes to P, judged by physics and transit (the greedy H = 1 step:
    /// a push the model ranks lower may do better in physics, or cost less transit); which
    /// ones depends on the end effector's position (`PlanOptions::runners_up`).
    WithRunnersUp,
    /// The full-region layer's in a rearrangement (every region one object's): G, every
    /// G_j, and of the pushes P alone (no P_j, no runners-up), played only if the kinematic
    /// model predicts it direct (the layer takes no other push; `direct_push.rs`).
    FullRegions,
}

impl ActionSet {
    /// Whether the set depends on where the arm is: runner-up pushes, picked by their rate
    /// from there, or the full-region layer's push, played only if its rate from there beats
    /// the best direct grasp's.
    pub fn runners_up(self) -> bool {
        matches!(self, ActionSet::WithRunnersUp | ActionSet::FullRegions)
    }
}

/// The best outcome by J_rate (`by`) among those that lower J, ties to the earlier candidate.
pub(crate) fn best(outcomes: Vec<Outcome>, cost_before: Real, by: RateBy) -> Option<Outcome> {
    let eps = crate::cost::progress_eps(cost_before);
    outcomes.into_iter().filter(|o| o.cost_after < cost_before - eps).fold(None, |acc: Option<Outcome>, o| match acc {
        Some(a) if a.rate_by(cost_before, by) >= o.rate_by(cost_before, by) => Some(a),
        _ => Some(o),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::push::PushOptions;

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

    #[test]
    fn a_callers_runner_up_pool_is_kept() {
        use crate::generate::{generate, GenParams};
        let scene = State::new(&generate(&GenParams { n: 40, seed: 2, ..GenParams::default() }).unwrap()).unwrap();
        let cost = Cost::of(&scene).unwrap();
        let count = |opts: &PlanOptions| {
            let all = candidate_outcomes(
                &scene,
                &cost,
                &scene.home(),
                opts,
                &crate::simulate::KinematicModel,
                ActionSet::WithRunnersUp,
            );
            all.iter().filter(|o| o.region.is_none() && matches!(o.action, Action::Push { .. })).count()
        };
        let default = PlanOptions { parallel: false, ..PlanOptions::default() };
        assert!(count(&default) > 2, "the default plays several runners-up");
        let pool = PlanOptions { push: PushOptions { alternatives: 1, ..PushOptions::default() }, ..default };
        assert!(count(&pool) <= 2, "P and at most one runner-up");
    }

    /// Every push moves object `.0` by `.1` metres along x, and nothing else.
    struct Nudging(usize, Real);
    impl Simulator for Nudging {
        fn push(&self, scene: &State, _: Point, _: Vector, _: Real) -> Vec<Pose> {
            let mut poses = scene.poses().to_vec();
            poses[self.0].x += self.1;
            poses
        }
    }

    /// A push whose simulated outcome moves an object that tips (by over 0.1 mm) is refused
    /// whatever the model planned: the planners' travel limit keeps their pushes clear of
    /// such objects, but physics may still carry one along. One that moves an object that
    /// stands, or a tipping one by less, is played.
    #[test]
    fn a_push_that_physics_makes_move_an_object_that_tips_is_refused() {
        use crate::generate::{generate, GenParams, Shapes};
        let desc = generate(&GenParams { n: 30, shapes: Shapes::Mixed, seed: 3, ..GenParams::default() }).unwrap();
        let scene = State::new(&desc).unwrap();
        let n = scene.objects().len();
        let tips = (0..n).find(|&i| scene.tips(i)).expect("a mixed scene has objects that tip");
        let stands = (0..n).find(|&i| !scene.tips(i)).expect("and objects that stand");
        let play = |i: usize, by: Real| {
            let p = scene.pose(i).point();
            played(&scene, &Nudging(i, by), p, Vector::new(1.0, 0.0), 0.1, 0.0, 0.0).is_some()
        };
        let nudged = |i: usize| scene.pose(i).point() + Vector::new(1e-3, 0.0);
        assert!(scene.reach().reach_within(&nudged(tips), 0.01) && scene.reach().reach_within(&nudged(stands), 0.01));
        assert!(!play(tips, 1e-3), "moved 1 mm, an object that tips is refused");
        assert!(play(tips, 5e-5), "moved 0.05 mm, it counts as still");
        assert!(play(stands, 1e-3), "an object that stands may be moved");
    }

    /// The kinematic model, but a push among `refused` throws object 0 off the table (so
    /// `played` refuses it, as the margins refuse a long push into a region by the edge).
    struct Refusing(Vec<Action>);
    impl Simulator for Refusing {
        fn push(&self, scene: &State, start: Point, direction: Vector, distance: Real) -> Vec<Pose> {
            let mut poses = crate::simulate::KinematicModel.push(scene, start, direction, distance);
            if self.0.contains(&Action::Push { start, direction, distance }) {
                (poses[0].x, poses[0].y) = (100.0, 100.0);
            }
            poses
        }
    }

    /// With `refill_runners_up`, where the simulator refuses the k runners-up the pool ranks
    /// first, the next k of the pool that it takes are weighed in their place, in the pool's
    /// order by model J_rate, by transit and by time; without it, none of those.
    #[test]
    fn refused_runners_up_are_replaced_from_the_pool() {
        use crate::generate::{generate, GenParams};
        let scene = State::new(&generate(&GenParams { n: 40, seed: 2, ..GenParams::default() }).unwrap()).unwrap();
        let cost = Cost::of(&scene).unwrap();
        let ee = scene.home();
        for rate_by in [RateBy::Transit, RateBy::Time] {
            let opts = PlanOptions {
                parallel: false,
                runners_up: 3,
                rate_by: Some(rate_by),
                refill_runners_up: Some(true),
                ..PlanOptions::default()
            };
            let k = opts.runners_up;
            let p = plan_pushes(&scene, &cost, &opts.push_options(RUNNER_UP_POOL * k));
            let spent = |a: &Action| spent_by(&scene, a, &ee, &opts);
            let as_action = |q: &Push| Action::Push { start: q.start, direction: q.direction, distance: q.distance };
            let ranked: Vec<Action> =
                by_model_rate(&p.runners_up, &spent, p.runners_up.len()).into_iter().map(as_action).collect();
            let sim = Refusing(ranked[..k].to_vec());
            let takes = |a: &Action| match *a {
                Action::Push { start, direction, distance } => {
                    played(&scene, &sim, start, direction, distance, opts.reach_margin, 0.0).is_some()
                }
                Action::Grasp { .. } => true,
            };
            let want: Vec<&Action> = ranked[k..].iter().filter(|a| takes(a)).take(k).collect();
            assert_eq!(want.len(), k, "the pool has k more that the simulator takes");
            let overall = p.overall.as_ref().map(as_action);
            let got: Vec<Action> = candidate_outcomes(&scene, &cost, &ee, &opts, &sim, ActionSet::WithRunnersUp)
                .into_iter()
                .filter(|o| o.region.is_none() && matches!(o.action, Action::Push { .. }))
                .map(|o| o.action)
                .filter(|a| Some(a) != overall.as_ref())
                .collect();
            assert_eq!(got.iter().collect::<Vec<_>>(), want, "{rate_by:?}");
            // Off (the default), the refused ones are all there is of the runners-up.
            let off = PlanOptions { refill_runners_up: Some(false), ..opts.clone() };
            let outcomes = candidate_outcomes(&scene, &cost, &ee, &off, &sim, ActionSet::WithRunnersUp);
            assert!(outcomes.iter().all(|o| !want.contains(&&o.action)), "{rate_by:?}");
        }
    }

    /// The full-region layer's set in a rearrangement has no runners-up, so
    /// `refill_runners_up` adds nothing there: the same actions with it as without, and its
    /// pushes only P as `direct_push::to_play` passes it. Pins what the filter's separate
    /// runs over the runners-up and the refills rely on (a refilled push in that set would
    /// have to pass the filter too).
    #[test]
    fn the_full_region_set_has_nothing_to_refill() {
        use crate::rearrangement::{rearrangement, RearrangeParams};
        let inst = rearrangement(&RearrangeParams { n: 20, density: 0.2, seed: 1, ..RearrangeParams::default() });
        let scene = State::new(&inst.unwrap().scene).unwrap();
        let (cost, sim) = (Cost::of(&scene).unwrap(), crate::simulate::KinematicModel);
        let opts =
            PlanOptions { parallel: false, runners_up: 3, refill_runners_up: Some(true), ..PlanOptions::default() };
        let actions = |o: &PlanOptions| -> Vec<Action> {
            let all = candidate_outcomes(&scene, &cost, &scene.home(), o, &sim, ActionSet::FullRegions);
            all.into_iter().map(|o| o.action).collect()
        };
        let on = actions(&opts);
        assert_eq!(on, actions(&PlanOptions { refill_runners_up: Some(false), ..opts.clone() }));
        let p = plan_pushes(&scene, &cost, &opts.push_options(0)).overall;
        let as_action = |q: &Push| Action::Push { start: q.start, direction: q.direction, distance: q.distance };
        assert!(on
            .iter()
            .filter(|a| matches!(a, Action::Push { .. }))
            .all(|a| Some(a) == p.as_ref().map(as_action).as_ref()));
    }

    /// Runners-up are ranked by model reduction per transit from the end effector, not by
    /// reduction, and ties keep the model's order.
    /// Transit from `ee`, as the greedy step measures it by default.
    fn transit_from(ee: impl Into<Point>) -> impl Fn(&Action) -> Real {
        let ee = ee.into();
        move |a: &Action| a.transit_from(&ee)
    }

    #[test]
    fn runners_up_are_picked_by_model_rate() {
        let ee = Point::new(0.0, 0.0);
        // Rates 1.0 / 2 = 0.5, 0.9 / 1 = 0.9, 0.8 / 1 = 0.8, 0.5 / 1 = 0.5.
        let pool = [push(1.0, 1.0, 1.0), push(0.5, 0.5, 0.9), push(0.0, 1.0, 0.8), push(0.0, 1.0, 0.5)];
        let picked = by_model_rate(&pool, &transit_from(ee), 3);
        assert_eq!(picked, vec![&pool[1], &pool[2], &pool[0]]);
        // From (1, 0), the push that starts there is the cheapest to reach.
        let picked = by_model_rate(&pool, &transit_from(Point::new(1.0, 0.0)), 1);
        assert_eq!(picked, vec![&pool[0]]);
        assert!(by_model_rate(&pool, &transit_from(ee), 0).is_empty());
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
            seconds: 0.2,
            region: None,
        };
        for j in [5e-7, 5e-3, 5.0, 5e3] {
            assert!(best(vec![outcome(j * 0.999)], j, RateBy::Transit).is_some(), "a 0.1% drop of J = {j}");
            assert!(best(vec![outcome(j * (1.0 - 1e-10))], j, RateBy::Transit).is_none(), "a 1e-10 drop of J = {j}");
        }
        assert!(best(vec![outcome(5e-7 - 1e-16)], 5e-7, RateBy::Transit).is_none(), "rounding");
    }

    /// A "simulator" that moves object 0 to a fixed point, whatever the push.
    struct MovesTo(Point);
    impl Simulator for MovesTo {
        fn push(&self, scene: &State, _: Point, _: Vector, _: Real) -> Vec<Pose> {
            let mut poses = scene.poses().to_vec();
            (poses[0].x, poses[0].y) = (self.0.x, self.0.y);
            poses
        }
    }

    /// One 5 cm box at `x` on the axis, reach 0.2-2 m about the origin.
    fn one_box(x: Real) -> State {
        crate::scene::boxes_scene(
            0.05,
            &[[x, 0.0, 0.0]],
            vec![[0.5, 0.5], [1.0, 0.5], [1.0, 1.0], [0.5, 1.0]],
            [0.2, 2.0],
        )
    }

    /// A push may not move an object into the margin along the reach's edge, nor out of
    /// reach; one that starts in the margin may stay there.
    #[test]
    fn pushes_keep_objects_inside_the_reach_margin() {
        let play = |from: Real, to: Real, margin: Real| {
            played(&one_box(from), &MovesTo(Point::new(to, 0.0)), Point::origin(), Vector::x(), 0.1, margin, 0.0)
                .is_some()
        };
        assert!(play(1.0, 1.95, 0.02));
        assert!(!play(1.0, 1.99, 0.02), "into the margin");
        assert!(play(1.0, 1.99, 0.0), "no margin");
        assert!(!play(1.0, 2.01, 0.0), "out of reach");
        assert!(!play(1.0, 0.21, 0.02), "into the inner margin");
        assert!(play(1.99, 1.995, 0.02), "started in the margin, still reachable");
        assert!(!play(1.99, 2.001, 0.02), "started in the margin, out of reach");
    }

    /// With a part per metre, what a push of distance d moves must end margin + k d
    /// inside the reach's edges (outer at 2, inner at 0.2), or no nearer an edge than it
    /// started; without one, the margin alone decides.
    #[test]
    fn a_long_push_needs_a_margin_that_grows_with_its_distance() {
        let play = |from: Real, to: Real, d: Real, k: Real| {
            played(&one_box(from), &MovesTo(Point::new(to, 0.0)), Point::origin(), Vector::x(), d, 0.02, k).is_some()
        };
        // Ends 0.3 inside the outer edge.
        assert!(play(1.0, 1.7, 0.7, 0.0), "the margin alone");
        assert!(!play(1.0, 1.7, 0.7, 0.5), "0.3 < 0.02 + 0.5 * 0.7");
        assert!(play(1.0, 1.7, 0.7, 0.35), "0.3 >= 0.02 + 0.35 * 0.7");
        assert!(play(1.0, 1.7, 0.2, 0.5), "a short push: 0.3 >= 0.02 + 0.5 * 0.2");
        // Towards the inner edge too: ends 0.15 inside it.
        assert!(!play(0.6, 0.35, 0.4, 0.5), "0.15 < 0.02 + 0.5 * 0.4");
        assert!(play(0.6, 0.35, 0.4, 0.0));
        // One that started in the margin band only has to stay reachable; one not moved
        // is no concern of the push's.
        assert!(play(1.99, 1.995, 1.0, 0.5));
        assert!(play(1.9, 1.9, 1.0, 0.5));
        // One that started between the bands (0.3 inside, the wide band 0.37) may end
        // short of the wide band, but no nearer the edge than it started.
        assert!(play(1.7, 1.65, 0.7, 0.5), "inwards, 0.35 < 0.37 but deeper than 0.3");
        assert!(play(1.7, 1.7005, 0.7, 0.5), "within the depth's tolerance");
        assert!(!play(1.7, 1.75, 0.7, 0.5), "outwards: 0.25 < 0.3");
        assert!(play(0.45, 0.5, 0.7, 0.5), "away from the inner edge: 0.3 > 0.25");
        assert!(!play(0.45, 0.4, 0.7, 0.5), "towards the inner edge: 0.2 < 0.25");
    }

    /// The wide band's exemption (an object between the bands may end no shallower than it
    /// started) is sound under the overshoot the band is for: an object carried along the
    /// outer edge at one depth is refused where its overshoot, along its own way, leaves the
    /// margin; the 2D planner's rule (no part per metre) is unchanged.
    #[test]
    fn an_overshoot_along_the_edge_is_refused() {
        // Reach 0.2-2 m about the origin, margins 0.06 m and 0.175 m a metre of a 1.3 m push
        // (wide band 0.2875 m). A box 0.1 m inside the outer edge carried along a chord to
        // the same depth, 40 degrees round: its end is as deep as its start, but carried on
        // 0.175 m a metre of its 1.30 m way it ends 0.011 m inside the edge.
        let play = |to: [Real; 2], k: Real| {
            let to = Point::new(to[0], to[1]);
            played(&one_box(1.9), &MovesTo(to), Point::origin(), Vector::x(), 1.3, 0.06, k).is_some()
        };
        let (c, s) = (40.0_f64.to_radians().cos(), 40.0_f64.to_radians().sin());
        assert!(!play([1.9 * c, 1.9 * s], 0.175), "the chord's overshoot leaves the margin");
        assert!(play([1.9 * c, 1.9 * s], 0.0), "no part per metre: the margin alone");
        assert!(play([1.5, 0.5], 0.175), "inwards, into the wide band");
        // Half as far round (20 degrees, a 0.66 m way): carried on 0.115 m it stays 0.077 m
        // inside.
        let (c, s) = (20.0_f64.to_radians().cos(), 20.0_f64.to_radians().sin());
        assert!(play([1.9 * c, 1.9 * s], 0.175), "a shorter chord");
    }

    /// Regression (UR10 N = 50 seed 2 lost cube o39 in 3D after a 1.68 m push past the
    /// base): both ends of the carry lie well inside the reach but its way crosses the
    /// unreachable disc about the base, where a cube slipping off the bar stops. With a part
    /// per metre (the 3D loop) that push is refused; one whose way keeps clear passes; the
    /// 2D planner's rule (no part per metre) is unchanged.
    #[test]
    fn a_carry_through_the_unreachable_disc_is_refused() {
        // Reach 0.2-2 m about the origin; a 1.2 m push at 0.1 m a metre (wide band 0.14).
        let play = |from: [Real; 2], to: [Real; 2], k: Real| {
            let scene = crate::scene::boxes_scene(
                0.05,
                &[[from[0], from[1], 0.0]],
                vec![[0.5, 0.5], [1.0, 0.5], [1.0, 1.0], [0.5, 1.0]],
                [0.2, 2.0],
            );
            let to = Point::new(to[0], to[1]);
            played(&scene, &MovesTo(to), Point::origin(), Vector::x(), 1.2, 0.02, k).is_some()
        };
        assert!(!play([-0.6, 0.05], [0.6, 0.05], 0.1), "through the disc");
        assert!(!play([-0.6, 0.21], [0.6, 0.21], 0.1), "within the margin of its edge");
        assert!(play([-0.6, 0.4], [0.6, 0.4], 0.1), "0.4 m from the base all the way");
        assert!(play([-0.6, 0.05], [0.6, 0.05], 0.0), "the 2D rule looks at the ends only");
    }
}

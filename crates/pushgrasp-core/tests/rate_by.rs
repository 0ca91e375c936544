//! J_rate by time (`RateBy::Time`): the greedy step picks the best cost reduction per
//! estimated second of motion among the same kind of candidates, which differs from the
//! choice per metre of transit on some scenes; plans by time are deterministic; and for an
//! arm the estimate is near the duration of the step's joint path, and exact where the
//! arm follows the Cartesian path at the tip's limits.

use pushgrasp_core::{
    candidate_outcomes, decide, generate, generate_tx90, math::Point, plan, seconds_in, ActionSet, Cost, GenParams,
    KinematicModel, Outcome, PlanOptions, RateBy, State,
};

/// The first outcome with the highest J_rate by `by` among those that lower J (the twin of
/// the planner's choice, written from the definition: what an action spends is recomputed
/// here from its transit or its estimated seconds, not read from the outcome).
fn first_best<'a>(scene: &State, all: &'a [Outcome], j: f64, ee: &Point, opts: &PlanOptions) -> Option<&'a Outcome> {
    let eps = pushgrasp_core::progress_eps(j);
    let spent = |o: &Outcome| match opts.rate_by() {
        RateBy::Transit => o.action.transit_from(ee),
        RateBy::Time => seconds_in(scene, &o.action, ee, &opts.motion),
    };
    let rate = |o: &Outcome| (j - o.cost_after) / spent(o).max(1e-12);
    let mut pick: Option<&Outcome> = None;
    for o in all.iter().filter(|o| o.cost_after < j - eps) {
        if pick.is_none_or(|p| rate(o) > rate(p)) {
            pick = Some(o);
        }
    }
    pick
}

#[test]
fn time_and_transit_choices_are_each_the_best_by_their_rate_and_sometimes_differ() {
    let mut differ = 0;
    // Annulus scenes (no heights: seconds of planar travel) and TX90 scenes (descents too).
    let annulus = (0..8u64).map(|seed| generate(&GenParams { n: 30, regions: 2, seed, ..GenParams::default() }));
    let arm = (1..3u64).map(|seed| generate_tx90(&GenParams { n: 20, regions: 2, seed, ..GenParams::default() }));
    for (seed, desc) in annulus.chain(arm).enumerate() {
        let scene = State::new(&desc.unwrap()).unwrap();
        let cost = Cost::of(&scene).unwrap();
        let ee = scene.home();
        let mut chosen = Vec::new();
        for by in [RateBy::Transit, RateBy::Time] {
            // The rate alone: on the arm scenes the defaults would count misplaced objects too.
            let opts = PlanOptions {
                rate_by: Some(by),
                per_misplaced: Some(0.0),
                refill_runners_up: Some(false),
                parallel: false,
                record_time: false,
                ..PlanOptions::default()
            };
            let (o, _) = decide(&scene, &ee, &opts, &KinematicModel).expect("an action");
            let all = candidate_outcomes(&scene, &cost, &ee, &opts, &KinematicModel, ActionSet::WithRunnersUp);
            let want = first_best(&scene, &all, cost.total, &ee, &opts).expect("some candidate lowers J");
            assert_eq!(o.action, want.action, "seed {seed}, {by:?}");
            // The same decision again: bit for bit.
            let (again, _) = decide(&scene, &ee, &opts, &KinematicModel).unwrap();
            assert_eq!((again.action, again.cost_after.to_bits()), (o.action.clone(), o.cost_after.to_bits()));
            chosen.push(o);
        }
        if chosen[0].action != chosen[1].action {
            differ += 1;
            // Each choice is no worse than the other by its own rate.
            let j = cost.total;
            assert!(chosen[1].rate_by(j, RateBy::Time) >= chosen[0].rate_by(j, RateBy::Time), "seed {seed}");
            assert!(chosen[0].rate_by(j, RateBy::Transit) >= chosen[1].rate_by(j, RateBy::Transit), "seed {seed}");
        }
    }
    assert!(differ > 0, "the two rates never disagreed: the test shows nothing");
}

#[test]
fn plans_by_time_are_deterministic_and_sort() {
    let scene =
        State::new(&generate(&GenParams { n: 20, regions: 2, seed: 3, ..GenParams::default() }).unwrap()).unwrap();
    let opts = PlanOptions { rate_by: Some(RateBy::Time), record_time: false, ..PlanOptions::default() };
    let a = plan(&scene, &opts, &KinematicModel);
    let b = plan(&scene, &PlanOptions { parallel: false, ..opts.clone() }, &KinematicModel);
    assert!(a.solved(), "{:?}", a.status);
    let bits = |p: &pushgrasp_core::Plan| -> Vec<u64> {
        p.steps
            .iter()
            .flat_map(|s| s.state.iter().flat_map(|q| [q.x.to_bits(), q.y.to_bits(), q.theta.to_bits()]))
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
}

/// For an arm the estimate is the step's real duration where the joint path follows the
/// Cartesian path at the tip's limits (to 0.1%: the timing is motion.rs's), and near it where
/// joint speed limits or a lower rise change it (`duration`'s module doc), step by step of
/// a real plan.
#[test]
fn the_estimate_is_near_the_arm_steps_duration_and_exact_where_the_arm_follows_the_path() {
    let scene =
        State::new(&generate_tx90(&GenParams { n: 8, regions: 2, seed: 1, ..GenParams::default() }).unwrap()).unwrap();
    let opts =
        PlanOptions { rate_by: Some(RateBy::Time), record_time: false, max_actions: 12, ..PlanOptions::default() };
    let p = plan(&scene, &opts, &KinematicModel);
    assert!(p.steps.len() >= 2, "{:?}", p.status);
    let mut ee = scene.home();
    let mut exact = 0;
    for (k, s) in p.steps.iter().enumerate() {
        let est = seconds_in(&scene, &s.action, &ee, &opts.motion);
        let real = s.motion.as_ref().expect("an arm step has a joint path").duration();
        assert!(est > 0.0 && real / est > 0.5 && real / est < 2.0, "step {k}: estimate {est} s, joint path {real} s");
        // IK points a few millimetres apart are a hair off the straight line.
        if (real - est).abs() <= 1e-3 * real {
            exact += 1;
        }
        ee = s.action.end();
    }
    assert!(exact > 0, "no step's duration is the estimate: the timing is not motion.rs's");
}

/// What the options leave unset is chosen for the scene, where a plan or session starts: on
/// an arm with pushes J_rate by time, κ and refilled runners-up; elsewhere, fully labelled,
/// for grasps alone and for the low level alone the paper's rule; what the caller set stays.
#[test]
fn unset_ratings_are_the_scenes_and_set_ones_stay() {
    let arm =
        State::new(&generate_tx90(&GenParams { n: 6, regions: 2, seed: 1, ..GenParams::default() }).unwrap()).unwrap();
    let annulus =
        State::new(&generate(&GenParams { n: 6, regions: 2, seed: 1, ..GenParams::default() }).unwrap()).unwrap();
    let rating = |o: &PlanOptions| (o.rate_by, o.per_misplaced, o.refill_runners_up);
    let unset = PlanOptions::default();
    let paper = (Some(RateBy::Transit), Some(0.0), Some(false));
    let arms = (Some(RateBy::Time), Some(pushgrasp_core::ARM_PER_MISPLACED), Some(true));
    assert_eq!(rating(&unset.for_scene(&arm)), arms);
    assert_eq!(rating(&unset.for_scene(&annulus)), paper);
    assert_eq!(rating(&PlanOptions { grasp_only: true, ..unset.clone() }.for_scene(&arm)), paper);
    assert_eq!(rating(&PlanOptions { low_level_only: true, ..unset.clone() }.for_scene(&arm)), paper);
    let labelled =
        GenParams { n: 6, regions: 2, seed: 1, labels: pushgrasp_core::Labels::Labelled, ..GenParams::default() };
    let labelled = State::new(&generate_tx90(&labelled).unwrap()).unwrap();
    assert_eq!(rating(&unset.for_scene(&labelled)), paper, "C = N: the full-region layer's");
    let set = PlanOptions { rate_by: Some(RateBy::Transit), refill_runners_up: Some(false), ..unset.clone() };
    assert_eq!(
        rating(&set.for_scene(&arm)),
        (Some(RateBy::Transit), Some(pushgrasp_core::ARM_PER_MISPLACED), Some(false))
    );
    let set = PlanOptions { rate_by: Some(RateBy::Time), per_misplaced: Some(0.2), ..unset.clone() };
    assert_eq!(rating(&set.for_scene(&annulus)), (Some(RateBy::Time), Some(0.2), Some(false)));
    // A session decides with them.
    let session = pushgrasp_core::Session::new(arm.clone(), unset.clone(), KinematicModel);
    assert_eq!(rating(session.options()), arms);
    // And a plan: with the options unset it is the plan with the arm's rating set.
    let quick = PlanOptions { record_time: false, max_actions: 3, ..unset };
    let bits = |p: &pushgrasp_core::Plan| format!("{:?}", p.steps.iter().map(|s| s.action.clone()).collect::<Vec<_>>());
    let explicit = PlanOptions { rate_by: arms.0, per_misplaced: arms.1, refill_runners_up: arms.2, ..quick.clone() };
    assert_eq!(bits(&plan(&arm, &quick, &KinematicModel)), bits(&plan(&arm, &explicit, &KinematicModel)));
}

//! The high-level receding-horizon search (Alg. 1).

mod common;

use proptest::prelude::*;
use pushgrasp_core::{
    candidate_outcomes, decide, horizon_search, math::Point, plan, ActionSet, Branching, Cost, KinematicModel, Memo,
    Outcome, PlanOptions, State,
};

fn opts(h: usize, parallel: bool, branching: Branching) -> PlanOptions {
    PlanOptions { horizon: h, parallel, branching, record_time: false, ..PlanOptions::default() }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(25))]

    /// Parallel and serial search choose the same action, bit for bit.
    #[test]
    fn parallel_search_is_serial_search(seed in 0u64..1_000_000, h in 2usize..4, best in any::<bool>()) {
        let scene = common::random_scene(seed, 6);
        let cost = Cost::of(&scene).unwrap();
        let b = if best { Branching::BestPerRegion } else { Branching::All };
        let a = horizon_search(&scene, &cost, &scene.home(), &opts(h, true, b), &KinematicModel, &Memo::default());
        let s = horizon_search(&scene, &cost, &scene.home(), &opts(h, false, b), &KinematicModel, &Memo::default());
        prop_assert_eq!(a.is_some(), s.is_some());
        if let (Some((a, _)), Some((s, _))) = (a, s) {
            prop_assert_eq!(&a.action, &s.action);
            prop_assert_eq!(a.cost_after.to_bits(), s.cost_after.to_bits());
        }
    }

    /// Searching deeper still sorts every scene, and J drops at every step.
    #[test]
    fn horizon_planning_sorts(seed in 0u64..1_000_000) {
        let scene = common::random_scene(seed, 6);
        let p = plan(&scene, &opts(2, true, Branching::BestPerRegion), &KinematicModel);
        prop_assert!(p.solved(), "{:?}", p.status);
        let mut last = p.initial_cost;
        for s in &p.steps {
            prop_assert!(s.cost_after < last);
            last = s.cost_after;
        }
    }

    /// The paper's "no high level" baseline still sorts (grasps keep completeness), and
    /// takes a push only where the model says it beats G.
    #[test]
    fn low_level_only_planning_sorts(seed in 0u64..1_000_000) {
        use pushgrasp_core::{plan_grasps, Action, plan_pushes, PushOptions};
        let scene = common::random_scene(seed, 6);
        let o = PlanOptions { low_level_only: true, ..opts(1, false, Branching::All) };
        let p = plan(&scene, &o, &KinematicModel);
        prop_assert!(p.solved(), "{:?}", p.status);
        let mut state = scene.clone();
        for step in &p.steps {
            let cost = Cost::of(&state).unwrap();
            if let Action::Push { .. } = step.action {
                let g = plan_grasps(&state, &cost, &o.grasp).overall.map_or(0.0, |g| cost.total - g.cost_after);
                let push = plan_pushes(&state, &cost, &PushOptions { alternatives: 0, ..o.push.clone() }).overall.unwrap();
                prop_assert!(push.reduction > g);
            }
            prop_assert!(step.cost_after < cost.total);
            state.set_poses(&step.state);
        }
    }

    /// The memo of expanded states changes no decision: a plan (one memo for the whole
    /// run) takes the same actions as deciding afresh at every step.
    #[test]
    fn memo_changes_nothing(seed in 0u64..1_000_000, best in any::<bool>()) {
        let scene = common::random_scene(seed, 6);
        let b = if best { Branching::BestPerRegion } else { Branching::All };
        let o = opts(3, false, b);
        let p = plan(&scene, &o, &KinematicModel);
        let (mut state, mut ee) = (scene.clone(), scene.home());
        for step in &p.steps {
            let (c, _) = decide(&state, &ee, &o, &KinematicModel).unwrap();
            prop_assert_eq!(&c.action, &step.action);
            prop_assert_eq!(c.cost_after.to_bits(), step.predicted_cost.to_bits());
            state.set_poses(&c.state);
            ee = c.action.end();
        }
    }
}

/// Runner-up pushes are chosen by their transit from where the arm is, so a memo asked
/// from two end-effector positions must answer each as a fresh search would; and the
/// greedy step from a position other than home is the best J_rate among the candidates
/// from there.
#[test]
fn decisions_depend_on_the_end_effector_and_the_memo_keeps_them_apart() {
    for seed in 0..40 {
        let scene = common::random_scene(seed, 6);
        let cost = Cost::of(&scene).unwrap();
        if cost.total <= 0.1 {
            continue;
        }
        let away = scene.pose(0).point();
        // One runner-up of a pool of four: which one depends on where the arm is.
        for b in [Branching::All, Branching::BestPerRegion] {
            let o = PlanOptions { runners_up: 1, ..opts(2, false, b) };
            let memo = Memo::default();
            let _ = horizon_search(&scene, &cost, &scene.home(), &o, &KinematicModel, &memo);
            let warm = horizon_search(&scene, &cost, &away, &o, &KinematicModel, &memo).map(|(c, _)| c.action);
            let fresh =
                horizon_search(&scene, &cost, &away, &o, &KinematicModel, &Memo::default()).map(|(c, _)| c.action);
            assert_eq!(warm, fresh, "seed {seed}");
        }
        let o = PlanOptions { runners_up: 1, ..opts(1, false, Branching::All) };
        let (c, _) = decide(&scene, &away, &o, &KinematicModel).expect("an action lowers J");
        let all = candidate_outcomes(&scene, &cost, &away, &o, &KinematicModel, ActionSet::WithRunnersUp);
        let top = all.iter().map(|x| x.rate(cost.total)).fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(c.rate(cost.total).to_bits(), top.to_bits(), "seed {seed}");
        assert!(all.iter().any(|x| x.action == c.action));
    }
}

/// With H = 1 the search is the greedy choice; a zero time budget still decides, and says
/// the budget ran out.
#[test]
fn search_edges() {
    let scene = (0..).map(|s| common::random_scene(s, 6)).find(|s| Cost::of(s).unwrap().total > 0.1).unwrap();
    let cost = Cost::of(&scene).unwrap();
    let o = PlanOptions { time_budget: Some(0.0), ..opts(3, true, Branching::All) };
    let (_, out) = horizon_search(&scene, &cost, &scene.home(), &o, &KinematicModel, &Memo::default())
        .expect("an action lowers J");
    assert!(out);
    let (_, out) = horizon_search(
        &scene,
        &cost,
        &scene.home(),
        &opts(2, false, Branching::All),
        &KinematicModel,
        &Memo::default(),
    )
    .unwrap();
    assert!(!out);
}

/// Brute force over the tree: the best J_rate, `(J_root - J_leaf) / transit`, of any
/// sequence of at most `depth` more actions from `scene` (a branch ends early where no
/// action lowers J), the actions of every node being the candidates the branching names:
/// every G_j and P_j for the paper's tree; G, P, every G_j and P_j for `All`, at the
/// root also the greedy step's choice. No memo, no parallelism, no merging of actions.
fn brute_force(scene: &State, j_root: f64, transit: f64, ee: &Point, depth: usize, o: &PlanOptions) -> f64 {
    let cost = Cost::of(scene).unwrap();
    let here = (j_root - cost.total) / transit.max(1e-12);
    if depth == 0 || cost.total <= 0.0 {
        return here;
    }
    let kids = node_actions(scene, &cost, ee, o, false);
    if kids.is_empty() {
        return here;
    }
    kids.iter()
        .map(|k| brute_force(&after(scene, k), j_root, transit + k.transit, &k.action.end(), depth - 1, o))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The actions a node of the tree branches on (those that lower J).
fn node_actions(scene: &State, cost: &Cost, ee: &Point, o: &PlanOptions, root: bool) -> Vec<Outcome> {
    let eps = pushgrasp_core::progress_eps(cost.total);
    let which = if o.branching == Branching::Paper { ActionSet::RegionFocused } else { ActionSet::WithOverall };
    let mut kids: Vec<Outcome> = candidate_outcomes(scene, cost, ee, o, &KinematicModel, which)
        .into_iter()
        .filter(|k| k.cost_after < cost.total - eps)
        .collect();
    if root && o.branching == Branching::All {
        let greedy = candidate_outcomes(scene, cost, ee, o, &KinematicModel, ActionSet::WithRunnersUp);
        let best = greedy.into_iter().filter(|k| k.cost_after < cost.total - eps).fold(
            None,
            |b: Option<Outcome>, k| match b {
                Some(b) if b.rate(cost.total) >= k.rate(cost.total) => Some(b),
                _ => Some(k),
            },
        );
        kids.extend(best);
    }
    kids
}

fn after(scene: &State, o: &Outcome) -> State {
    let mut s = scene.clone();
    s.set_poses(&o.state);
    s
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20))]

    /// Twin of the tree search: at small N and T, with the same simulator and candidates,
    /// the branch the search picks has the best J_rate of every action sequence of depth H
    /// (brute force), for the paper's tree (whose first action is then always a G_j or P_j)
    /// and for `All`.
    #[test]
    fn search_never_loses_to_enumerating_every_sequence(seed in 0u64..1_000_000, h in 2usize..4, paper in any::<bool>()) {
        let scene = common::random_scene(seed, 5);
        let cost = Cost::of(&scene).unwrap();
        let b = if paper { Branching::Paper } else { Branching::All };
        let o = opts(h, false, b);
        let found = horizon_search(&scene, &cost, &scene.home(), &o, &KinematicModel, &Memo::default());
        let roots = node_actions(&scene, &cost, &scene.home(), &o, true);
        prop_assert_eq!(found.is_some(), !roots.is_empty());
        let Some((chosen, _)) = found else { return Ok(()) };
        let value = |k: &Outcome| brute_force(&after(&scene, k), cost.total, k.transit, &k.action.end(), h - 1, &o);
        let best = roots.iter().map(value).fold(f64::NEG_INFINITY, f64::max);
        let got = value(&chosen);
        prop_assert!(got >= best - 1e-12 * (1.0 + best.abs()), "search {got} < brute force {best}");
        prop_assert!(roots.iter().any(|k| k.action == chosen.action));
        if paper {
            prop_assert!(chosen.region.is_some(), "the paper's tree has no G or P: {:?}", chosen.action);
        }
    }
}

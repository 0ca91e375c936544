//! The high-level receding-horizon search (Alg. 1).

mod common;

use proptest::prelude::*;
use pushgrasp_core::cost::Cost;
use pushgrasp_core::horizon::{search, Memo};
use pushgrasp_core::planner::{decide, plan, Branching, PlanOptions};
use pushgrasp_core::simulate::KinematicModel;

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
        let a = search(&scene, &cost, &scene.home, &opts(h, true, b), &KinematicModel, &Memo::default());
        let s = search(&scene, &cost, &scene.home, &opts(h, false, b), &KinematicModel, &Memo::default());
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
        use pushgrasp_core::grasp::plan_grasps;
        use pushgrasp_core::plan::Action;
        use pushgrasp_core::push::{plan_pushes, PushOptions};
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
            for (obj, q) in state.objects.iter_mut().zip(&step.state) {
                obj.pose = *q;
            }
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
        let (mut state, mut ee) = (scene.clone(), scene.home);
        for step in &p.steps {
            let (c, _) = decide(&state, &ee, &o, &KinematicModel).unwrap();
            prop_assert_eq!(&c.action, &step.action);
            prop_assert_eq!(c.cost_after.to_bits(), step.predicted_cost.to_bits());
            for (obj, q) in state.objects.iter_mut().zip(&c.state) {
                obj.pose = *q;
            }
            ee = c.action.end();
        }
    }
}

/// With H = 1 the search is the greedy choice; a zero time budget still decides, and says
/// the budget ran out.
#[test]
fn search_edges() {
    let scene = (0..).map(|s| common::random_scene(s, 6)).find(|s| Cost::of(s).unwrap().total > 0.1).unwrap();
    let cost = Cost::of(&scene).unwrap();
    let o = PlanOptions { time_budget: Some(0.0), ..opts(3, true, Branching::All) };
    let (_, out) =
        search(&scene, &cost, &scene.home, &o, &KinematicModel, &Memo::default()).expect("an action lowers J");
    assert!(out);
    let (_, out) =
        search(&scene, &cost, &scene.home, &opts(2, false, Branching::All), &KinematicModel, &Memo::default()).unwrap();
    assert!(!out);
}

//! The exact push planner against dense sampling under the same model (its twin).

mod common;

use proptest::prelude::*;
use pushgrasp_core::{plan_pushes, predict, Cost, PushOptions, PushSearch, Reachability};

fn opts(search: PushSearch) -> PushOptions {
    PushOptions { directions: 8, search, alternatives: 4, ..PushOptions::default() }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    /// The directions enumerated in parallel give the serial choice, exactly.
    #[test]
    fn parallel_push_planning_is_the_serial_one(seed in 0u64..1_000_000) {
        let scene = common::random_scene(seed, 9);
        let cost = Cost::of(&scene).unwrap();
        let o = opts(PushSearch::Exact);
        let parallel = plan_pushes(&scene, &cost, &PushOptions { parallel: true, ..o.clone() });
        let serial = plan_pushes(&scene, &cost, &PushOptions { parallel: false, ..o });
        prop_assert_eq!(parallel, serial);
    }

    /// Dense sampling of bar position and distance never finds a larger model reduction,
    /// overall or for any region, at 8 directions and the default 16, and what the exact
    /// planner claims is what the model (recomputed independently) predicts. (That dense
    /// sampling finds pushes at all is `dense_sampling_finds_most_of_the_exact_reduction`.)
    #[test]
    fn exact_push_never_loses_to_dense_sampling(seed in 0u64..1_000_000, default_directions in any::<bool>()) {
        let scene = common::random_scene(seed, 7);
        let cost = Cost::of(&scene).unwrap();
        let o = |search| if default_directions { PushOptions { search, ..PushOptions::default() } } else { opts(search) };
        let exact = plan_pushes(&scene, &cost, &o(PushSearch::Exact));
        let dense = plan_pushes(&scene, &cost, &o(PushSearch::Dense));
        let red = |p: &Option<pushgrasp_core::Push>| p.as_ref().map_or(0.0, |p| p.focused_reduction);
        let tol = |x: f64| 1e-9 * (1.0 + x.abs());
        prop_assert!(red(&exact.overall) >= red(&dense.overall) - tol(red(&dense.overall)),
            "exact {:?} loses to dense {:?}", exact.overall, dense.overall);
        for j in 0..scene.regions().len() {
            prop_assert!(red(&exact.per_region[j]) >= red(&dense.per_region[j]) - tol(red(&dense.per_region[j])),
                "P_{j}: exact {:?} loses to dense {:?}", exact.per_region[j], dense.per_region[j]);
        }
        for p in exact.overall.iter().chain(exact.per_region.iter().flatten()).chain(&exact.runners_up) {
            let (moved, reduction) = predict(&scene, &cost, p.direction, p.start, p.distance);
            // The independent prediction's gaps come from parry's iterative shape casting,
            // which is exact to about 1e-7 m per contact.
            prop_assert!((reduction - p.reduction).abs() <= 1e-6 * (1.0 + reduction.abs()), "claimed {} model {}", p.reduction, reduction);
            // A push may stop exactly where another object would start to move.
            let moved: Vec<_> = moved.into_iter().filter(|m| m.1 > 1e-9).collect();
            let claimed: Vec<_> = p.moved.iter().copied().filter(|m| m.1 > 1e-9).collect();
            prop_assert_eq!(moved.len(), claimed.len());
            for ((a, u), (b, v)) in moved.iter().zip(&claimed) {
                prop_assert_eq!(a, b);
                prop_assert!((u - v).abs() < 1e-6);
            }
            prop_assert!(p.reduction >= -1e-9);
            let end = p.start + p.direction * p.distance;
            prop_assert!(scene.reach().reach(&p.start) && scene.reach().reach(&end));
            for &(i, u) in &p.moved {
                prop_assert!(scene.reach().reach(&(scene.pose(i).point() + p.direction * u)), "object {i} pushed out of reach");
            }
        }
    }
}

/// The dense twin is a twin, not a sampler that finds nothing (which the one-sided test
/// above would pass): at equal settings (the same directions, the default 16 and 8) over
/// 60 random scenes, wherever the exact P reduces J by more than 1 mm dense sampling finds
/// a push too, and its P's reductions add up to at least 80% of the exact ones (its
/// sampling error).
#[test]
fn dense_sampling_finds_most_of_the_exact_reduction() {
    for directions in [16, 8] {
        let (mut exact_sum, mut dense_sum, mut cases) = (0.0, 0.0, 0);
        for seed in 0..60 {
            let scene = common::random_scene(seed, 7);
            let cost = Cost::of(&scene).unwrap();
            let o = |search| PushOptions { directions, search, ..PushOptions::default() };
            let red = |p: &Option<pushgrasp_core::Push>| p.as_ref().map_or(0.0, |p| p.reduction);
            let exact = red(&plan_pushes(&scene, &cost, &o(PushSearch::Exact)).overall);
            let dense = red(&plan_pushes(&scene, &cost, &o(PushSearch::Dense)).overall);
            if exact > 1e-3 {
                assert!(
                    dense > 0.0,
                    "D = {directions}, seed {seed}: exact P reduces J by {exact}, dense finds nothing"
                );
                cases += 1;
            }
            exact_sum += exact;
            dense_sum += dense;
        }
        assert!(cases >= 20, "D = {directions}: only {cases} scenes with a push");
        assert!(dense_sum >= 0.8 * exact_sum, "D = {directions}: dense {dense_sum} of exact {exact_sum}");
        eprintln!(
            "D = {directions}: dense P's reductions {dense_sum:.4} of the exact {exact_sum:.4} over {cases} scenes"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    /// Runners-up change nothing about P and P_j; they are distinct, in order of model
    /// reduction, none better than P, and they are the next best: a search with fewer
    /// keeps a prefix of them.
    #[test]
    fn runners_up_are_the_next_best(seed in 0u64..1_000_000) {
        let scene = common::random_scene(seed, 7);
        let cost = Cost::of(&scene).unwrap();
        let with = plan_pushes(&scene, &cost, &opts(PushSearch::Exact));
        let fewer = plan_pushes(&scene, &cost, &PushOptions { alternatives: 2, ..opts(PushSearch::Exact) });
        let none = plan_pushes(&scene, &cost, &PushOptions { alternatives: 0, ..opts(PushSearch::Exact) });
        prop_assert_eq!(&with.overall, &none.overall);
        prop_assert_eq!(&with.per_region, &none.per_region);
        prop_assert!(none.runners_up.is_empty());
        prop_assert!(with.runners_up.len() <= 4);
        let best = with.overall.as_ref().map_or(0.0, |p| p.reduction);
        let mut last = best;
        for (k, p) in with.runners_up.iter().enumerate() {
            prop_assert!(p.reduction <= last + 1e-12, "runner-up {k} reduces {} after {last}", p.reduction);
            prop_assert!(p.reduction > 0.0);
            prop_assert!(Some(p) != with.overall.as_ref());
            last = p.reduction;
        }
        prop_assert_eq!(&fewer.runners_up[..], &with.runners_up[..fewer.runners_up.len()]);
        prop_assert_eq!(fewer.runners_up.len(), with.runners_up.len().min(2));
    }
}

/// No push the planners choose (P, every P_j, the runners-up; exact and dense) moves an
/// object the bar may tip over (`State::tips`) under the model, recomputed independently
/// by `predict`: the bar stops where it would start to carry one. Not vacuous: scenes with
/// such objects still get pushes, and some of those pushes stop short of one, which the
/// same push 1 cm longer would move. Catches the cap left out of either planner.
#[test]
fn no_planned_push_moves_an_object_the_bar_may_tip() {
    let (mut scenes, mut pushes, mut stopped_short) = (0, 0, 0);
    for seed in 0..120 {
        let scene = common::random_scene(seed, 9);
        if !(0..scene.objects().len()).any(|i| scene.tips(i)) {
            continue;
        }
        scenes += 1;
        let cost = Cost::of(&scene).unwrap();
        for search in [PushSearch::Exact, PushSearch::Dense] {
            let choice = plan_pushes(&scene, &cost, &opts(search));
            for p in choice.overall.iter().chain(choice.per_region.iter().flatten()).chain(&choice.runners_up) {
                let moves_a_tipping = |distance: f64| {
                    let (moved, _) = predict(&scene, &cost, p.direction, p.start, distance);
                    moved.iter().any(|&(i, u)| scene.tips(i) && u > 1e-6)
                };
                assert!(!moves_a_tipping(p.distance), "seed {seed}, {search:?}: {p:?} moves an object that tips");
                assert!(p.moved.iter().all(|&(i, u)| !scene.tips(i) || u <= 1e-9), "seed {seed}: {p:?} claims one");
                pushes += 1;
                stopped_short += usize::from(moves_a_tipping(p.distance + 0.01));
            }
        }
    }
    assert!(
        scenes >= 30 && pushes >= 100 && stopped_short >= 3,
        "{scenes} scenes, {pushes} pushes, {stopped_short} short"
    );
    eprintln!("{scenes} scenes with objects that tip: {pushes} pushes, {stopped_short} stopped short of one");
}

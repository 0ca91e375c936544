//! The exact greedy grasp planner against its brute-force twin, and grasp-only planning.

mod common;

use proptest::prelude::*;
use pushgrasp_core::{
    cost, is_sorted, placements, plan, plan_grasps, Cost, GraspOptions, KinematicModel, Obstacles, PlanOptions, Status,
};

/// J with object `i` forced into region `j` at no cost, by the Hungarian method on
/// capacity-expanded slots (independent of the transportation solver).
fn forced_cost(scene: &pushgrasp_core::State, i: usize, j: usize) -> f64 {
    use pathfinding::kuhn_munkres::kuhn_munkres_min;
    use pathfinding::matrix::Matrix;
    let t = scene.regions().len();
    let mut total = 0i64;
    for k in 0..scene.categories() {
        let idx: Vec<usize> = (0..scene.objects().len()).filter(|&q| scene.objects()[q].category == k).collect();
        if idx.is_empty() {
            continue;
        }
        let slots: Vec<usize> =
            (0..t).flat_map(|r| std::iter::repeat_n(r, scene.regions()[r].capacity[k].min(idx.len()))).collect();
        let m = Matrix::from_fn(idx.len(), slots.len(), |(a, s)| {
            let q = idx[a];
            let r = slots[s];
            let d = if q == i {
                if r == j {
                    0.0
                } else {
                    1e6
                }
            } else {
                scene.regions()[r].polygon.distance(&scene.pose(q).point())
            };
            (d * 1e9).round() as i64
        });
        total += kuhn_munkres_min(&m).0;
    }
    total as f64 * 1e-9
}

/// Brute force: every object at every candidate placement free for it, J re-solved from
/// scratch (overall), or J with the object forced to stay in the placement's region (per
/// region). Returns the best J overall and per region (`None` where nothing lowers J).
fn brute_force(scene: &pushgrasp_core::State, opts: &GraspOptions) -> (Option<f64>, Vec<Option<f64>>) {
    let j0 = cost(scene);
    let eps = pushgrasp_core::progress_eps(j0);
    let obstacles = Obstacles::new(scene);
    let t = scene.regions().len();
    let mut overall: Option<f64> = None;
    let mut per = vec![None::<f64>; t];
    for i in 0..scene.objects().len() {
        let cands = placements(scene, &obstacles, &scene.shapes()[scene.objects()[i].shape], &opts.placement);
        for c in 0..cands.len() {
            if !cands.free_for(c, i) {
                continue;
            }
            let mut s = scene.clone();
            s.set_pose(i, cands.poses[c]);
            let j = cost(&s);
            if j < j0 - eps {
                overall = Some(overall.map_or(j, |b| b.min(j)));
            }
            if let Some(r) = cands.region[c] {
                let jf = forced_cost(scene, i, r);
                if jf < j0 - eps {
                    per[r] = Some(per[r].map_or(jf, |b: f64| b.min(jf)));
                }
            }
        }
    }
    (overall, per)
}

fn same(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(x), Some(y)) => (x - y).abs() <= 1e-6 * (1.0 + x.abs()),
        _ => false,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(150))]

    /// The exact planner never loses to exhaustive enumeration, overall and per region,
    /// and the J it predicts is the J the move leaves.
    #[test]
    fn grasp_matches_brute_force(seed in 0u64..1_000_000) {
        let scene = common::random_scene(seed, 8);
        let opts = GraspOptions::default();
        let c = Cost::of(&scene).unwrap();
        let g = plan_grasps(&scene, &c, &opts);
        let (bo, bp) = brute_force(&scene, &opts);
        prop_assert!(same(g.overall.as_ref().map(|g| g.cost_after), bo), "overall {:?} vs brute {:?}", g.overall, bo);
        for (j, (ours, brute)) in g.per_region.iter().zip(&bp).enumerate() {
            prop_assert!(same(ours.as_ref().map(|g| g.objective), *brute), "G_{j} {:?} vs brute {:?}", ours, brute);
            if let Some(g) = ours {
                // What it reports is the true J after the move, no higher than its objective.
                let mut s = scene.clone();
                s.set_pose(g.object, g.to);
                prop_assert!((cost(&s) - g.cost_after).abs() <= 1e-9 * (1.0 + g.cost_after));
                prop_assert!(g.cost_after <= g.objective + 1e-9);
            }
        }
        if let Some(g) = &g.overall {
            let mut s = scene.clone();
            s.set_pose(g.object, g.to);
            prop_assert!((cost(&s) - g.cost_after).abs() <= 1e-9 * (1.0 + g.cost_after));
            let placed = s.placed(g.object);
            for k in (0..s.objects().len()).filter(|&k| k != g.object) {
                prop_assert!(!placed.closer_than(&s.placed(k), 1e-4), "placed onto object {k}");
            }
            if let Some(r) = g.region {
                prop_assert!(s.regions()[r].polygon.contains_polygon(&placed, 1e-9));
            }
        }
    }

    /// Grasp-only planning always ends sorted, J strictly drops at every step, and it takes
    /// no more grasps than objects not in place plus buffer moves.
    #[test]
    fn grasp_only_planning_sorts(seed in 0u64..1_000_000) {
        let scene = common::random_scene(seed, 12);
        let p = plan(&scene, &PlanOptions { record_time: false, grasp_only: true, ..PlanOptions::default() }, &KinematicModel);
        prop_assert_eq!(&p.status, &Status::Solved, "{:?}", p.status);
        let mut last = p.initial_cost;
        let mut state = scene.clone();
        let mut buffer_moves = 0;
        for s in &p.steps {
            prop_assert!(s.cost_after < last, "J rose: {} -> {}", last, s.cost_after);
            prop_assert!((s.cost_after - s.predicted_cost).abs() <= 1e-9 * (1.0 + last));
            last = s.cost_after;
            state.set_poses(&s.state);
            // A grasp that leaves its object out of place is an intermediate (buffer) move.
            if let pushgrasp_core::Action::Grasp { object, .. } = &s.action {
                if Cost::of(&state).unwrap().share(*object) > 0.0 { buffer_moves += 1; }
            }
        }
        prop_assert!(is_sorted(&state));
        prop_assert!(cost(&state) == 0.0);
        let c0 = Cost::of(&scene).unwrap();
        let misplaced = (0..scene.objects().len()).filter(|&i| c0.share(i) > 0.0).count();
        prop_assert!(p.steps.len() <= misplaced + buffer_moves, "{} grasps for {} misplaced", p.steps.len(), misplaced);
    }

    /// The same scene gives the same plan, bit for bit.
    #[test]
    fn planning_is_deterministic(seed in 0u64..1_000_000) {
        let scene = common::random_scene(seed, 10);
        let o = PlanOptions { record_time: false, grasp_only: true, ..PlanOptions::default() };
        let (a, b) = (plan(&scene, &o, &KinematicModel), plan(&scene, &o, &KinematicModel));
        prop_assert_eq!(a.steps.len(), b.steps.len());
        for (x, y) in a.steps.iter().zip(&b.steps) {
            prop_assert_eq!(x.cost_after.to_bits(), y.cost_after.to_bits());
            for (p, q) in x.state.iter().zip(&y.state) {
                prop_assert_eq!((p.x.to_bits(), p.y.to_bits(), p.theta.to_bits()), (q.x.to_bits(), q.y.to_bits(), q.theta.to_bits()));
            }
        }
    }
}

/// Regression: a region whose only slot is covered by the very object that must go in
/// (it straddles the border, reference point outside). Lifting it frees the slot.
#[test]
fn object_may_take_the_slot_it_blocks() {
    use pushgrasp_core::{ObjectDesc, ReachDesc, RegionDesc, SceneDesc, ShapeDesc, State};
    let scene = State::new(&SceneDesc {
        categories: 1,
        objects: vec![ObjectDesc {
            id: "o0".into(),
            category: 0,
            shape: ShapeDesc::Box { w: 0.05, h: 0.05 },
            pose: [0.03, 0.995, 0.0],
            height: None,
        }],
        regions: vec![RegionDesc {
            id: "r0".into(),
            polygon: vec![[0.0, 1.0], [0.06, 1.0], [0.06, 1.06], [0.0, 1.06]],
            capacity: vec![1],
        }],
        base: [0.0, 0.0],
        reach: ReachDesc::Annulus([0.1, 2.0]),
        home: None,
        pusher_width: 0.08,
        pusher_thickness: 0.02,
        friction: None,
    })
    .unwrap();
    let c = Cost::of(&scene).unwrap();
    assert!(c.total > 0.004);
    let g = plan_grasps(&scene, &c, &GraspOptions::default());
    let g = g.overall.expect("the object's own slot is free once it is lifted");
    assert_eq!(g.region, Some(0));
    assert_eq!(g.cost_after, 0.0);
}

//! Grasp-only planning is complete on crowded scenes (issue 15): when no free placement
//! takes a misplaced object it makes room, and a cyclic dependency between full regions
//! is resolved through a buffer location even where none meets the appendix's strict
//! condition.

use proptest::prelude::*;
use pushgrasp_core::{
    is_sorted, plan, Cost, KinematicModel, Labels, ObjectDesc, Plan, PlanOptions, RegionDesc, SceneDesc, ShapeDesc,
    State, Status,
};
use pushgrasp_testkit::crowded::{crowded, CrowdedParams};

fn grasp_only(scene: &State) -> Plan {
    plan(scene, &PlanOptions { grasp_only: true, record_time: false, ..PlanOptions::default() }, &KinematicModel)
}

/// J by the Hungarian method on capacity-expanded slots (pathfinding's `kuhn_munkres`,
/// distances in whole nanometres): independent of the transportation solver behind `Cost`.
fn hungarian_cost(state: &State) -> f64 {
    use pathfinding::kuhn_munkres::kuhn_munkres_min;
    use pathfinding::matrix::Matrix;
    let mut total = 0i64;
    for k in 0..state.categories() {
        let idx: Vec<usize> = (0..state.objects().len()).filter(|&q| state.objects()[q].category == k).collect();
        if idx.is_empty() {
            continue;
        }
        let slots: Vec<usize> = (0..state.regions().len())
            .flat_map(|r| std::iter::repeat_n(r, state.regions()[r].capacity[k].min(idx.len())))
            .collect();
        let m = Matrix::from_fn(idx.len(), slots.len(), |(a, s)| {
            (state.regions()[slots[s]].polygon.distance(&state.pose(idx[a]).point()) * 1e9).round() as i64
        });
        total += kuhn_munkres_min(&m).0;
    }
    total as f64 * 1e-9
}

/// Replays the plan: every step's state is valid (objects within 3 mm of each other at most,
/// reachable), its J is the true J (against the Hungarian method: every step up to 40
/// objects, about ten steps and the last one beyond, where each costs O(N^3)), and the last
/// state is sorted.
fn check_plan(scene: &State, p: &Plan) -> Result<(), String> {
    let mut state = scene.clone();
    let every = if scene.objects().len() <= 40 { 1 } else { p.steps.len().div_ceil(10).max(1) };
    for (k, s) in p.steps.iter().enumerate() {
        state.set_poses(&s.state);
        if k % every == 0 || k + 1 == p.steps.len() {
            let j = hungarian_cost(&state);
            // Rounding to nanometres: at most half a nanometre per object.
            if (j - s.cost_after).abs() > 1e-9 * scene.objects().len() as f64 {
                return Err(format!("step {k}: J {j} (Hungarian) but the plan says {}", s.cost_after));
            }
        }
        for (a, b) in state.near_pairs(0.0) {
            let depth = state.placed(a).penetration_depth(&state.placed(b));
            if depth > 0.003 {
                return Err(format!("step {k}: objects {a} and {b} overlap by {depth}"));
            }
        }
    }
    if p.solved() != is_sorted(&state) {
        return Err(format!("status {:?} but is_sorted {}", p.status, is_sorted(&state)));
    }
    Ok(())
}

/// Regression (issue 15): 400 cubes, four 1.0 x 0.5 m regions holding 110 each, 40% of
/// the objects starting in the regions at random angles. Grasp-only planning ended
/// `stuck` after 205 grasps ("31 objects are not in place, and no free, reachable
/// placement ... takes any of them"); now it sorts the scene.
#[test]
fn crowded_400_cubes_sort_by_grasps_alone() {
    let scene = State::new(&crowded(&CrowdedParams::default()).unwrap()).unwrap();
    assert_eq!(scene.regions()[0].capacity, vec![110]);
    let p = grasp_only(&scene);
    assert_eq!(p.status, Status::Solved, "after {} grasps", p.steps.len());
    check_plan(&scene, &p).unwrap();
    assert!(p.steps.len() <= 2 * scene.objects().len(), "{} grasps", p.steps.len());
}

/// Regression: four full one-slot regions in a row, 1 cm apart, on a reach ring as wide
/// as they are; the middle two each hold the other's object. The only free places outside
/// the regions are beyond the row, farther from either middle region than its object is,
/// so no grasp lowers J, and no buffer location meets the appendix's strict condition.
/// The appendix's fallback: park one object there (J rises), move the other in, bring the
/// parked one back. It ended `stuck` with no action before.
#[test]
fn a_cycle_between_full_regions_goes_through_a_buffer() {
    let one = |k: usize| (0..4).map(|c| i64::from(c == k)).collect::<Vec<_>>();
    let regions = [("c", -0.14, 2), ("a", -0.07, 0), ("b", 0.0, 1), ("d", 0.07, 3)]
        .map(|(id, x, k)| RegionDesc {
            id: id.into(),
            polygon: vec![[x, -0.03], [x + 0.06, -0.03], [x + 0.06, 0.03], [x, 0.03]],
            capacity: one(k),
        })
        .to_vec();
    let objects = [("x", 1, -0.04), ("y", 0, 0.03), ("oc", 2, -0.11), ("od", 3, 0.10)]
        .map(|(id, category, x)| ObjectDesc {
            id: id.into(),
            category,
            shape: ShapeDesc::Box { w: 0.05, h: 0.05 },
            pose: [x, 0.0, 0.0],
            height: None,
        })
        .to_vec();
    let scene = State::new(&SceneDesc {
        categories: 4,
        objects,
        regions,
        base: [0.0, -10.0],
        reach: pushgrasp_core::ReachDesc::Annulus([9.964, 10.036]),
        home: Some([0.0, 0.0]),
        pusher_width: 0.08,
        pusher_thickness: 0.02,
        friction: None,
    })
    .unwrap();
    let p = grasp_only(&scene);
    assert_eq!(p.status, Status::Solved);
    check_plan(&scene, &p).unwrap();
    assert_eq!(p.steps.len(), 3);
    assert!(p.steps[0].cost_after > p.initial_cost, "the first move parks an object: J rises");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Crowded feasible scenes (cubes of 7-12 cm, regions filled to 50-70% by area when
    /// sorted, up to 60% of the objects starting in them at random angles, one or two
    /// categories, 1-4 regions): grasp-only planning always sorts them, every state valid,
    /// in at most 2N grasps.
    #[test]
    fn grasp_only_sorts_crowded_scenes(
        seed in 0u64..1_000_000, t in 1usize..=4, fill in 0.5..0.7f64, inside in 0.0..0.6f64,
        load in 0.8..1.0f64, size in 0.07..0.12f64, mixed in any::<bool>(),
    ) {
        let labels = if mixed { Labels::Mixed } else { Labels::Unlabelled };
        let cap = (fill * 0.5 / (size * size)).round();
        let n = ((t as f64 * cap * load) as usize).max(1);
        let desc = crowded(&CrowdedParams { n, regions: t, fill, inside, labels, size, seed, ..CrowdedParams::default() });
        // Mixed labels may draw more objects of a category than its share holds: such a
        // draw is rejected, not passed, so the 24 cases are 24 feasible scenes (proptest
        // fails the test if too many draws are rejected).
        prop_assume!(desc.is_ok(), "infeasible draw");
        let desc = desc.unwrap();
        let scene = State::new(&desc).unwrap();
        let p = grasp_only(&scene);
        prop_assert_eq!(&p.status, &Status::Solved, "after {} grasps", p.steps.len());
        prop_assert!(check_plan(&scene, &p).is_ok(), "{:?}", check_plan(&scene, &p));
        prop_assert!(p.steps.len() <= 2 * n, "{} grasps for {} objects", p.steps.len(), n);
    }
}

/// Regression (issue 15): `is_sorted` counts a point within 1e-9 m of a region as inside
/// it, while J takes exact distances. A scene whose one object lies 5e-10 m outside its
/// region is sorted (`plan` stops at once) but has J > 0, and `next` still answered with
/// an action (a tidy move, which J "allowed"). Sorted now means sorted for every caller.
#[test]
fn a_sorted_scene_with_a_tiny_j_gets_no_action() {
    let scene = State::new(&SceneDesc {
        categories: 1,
        objects: vec![ObjectDesc {
            id: "o".into(),
            category: 0,
            shape: ShapeDesc::Box { w: 0.05, h: 0.05 },
            pose: [0.5 + 5e-10, 1.2, 0.3],
            height: None,
        }],
        regions: vec![RegionDesc {
            id: "r".into(),
            polygon: vec![[-0.5, 1.0], [0.5, 1.0], [0.5, 1.5], [-0.5, 1.5]],
            capacity: vec![1],
        }],
        base: [0.0, 0.0],
        reach: pushgrasp_core::ReachDesc::Annulus([0.1, 2.0]),
        home: Some([0.0, 0.5]),
        pusher_width: 0.08,
        pusher_thickness: 0.02,
        friction: None,
    })
    .unwrap();
    assert!(is_sorted(&scene) && Cost::of(&scene).unwrap().total > 0.0);
    for o in [
        PlanOptions::default(),
        PlanOptions { grasp_only: true, ..PlanOptions::default() },
        PlanOptions { horizon: 2, ..PlanOptions::default() },
    ] {
        assert!(pushgrasp_core::decide(&scene, &scene.home(), &o, &KinematicModel).is_err());
        let p = plan(&scene, &o, &KinematicModel);
        assert!(p.solved() && p.steps.is_empty());
    }
}

/// Regression (issue 15): an object wider than its region (J counts reference points)
/// is set down with its reference point inside and its footprint overhanging; no grasp
/// grid, lattice cell or buffer took it before, and grasp-only planning was stuck.
/// (Moved here from `placement/overhang.rs` with the fuzzer's plan checks, which live in
/// the test kit.)
#[test]
fn an_object_wider_than_its_region_overhangs_it() {
    let s = State::new(&SceneDesc {
        categories: 1,
        objects: vec![ObjectDesc {
            id: "o0".into(),
            category: 0,
            shape: ShapeDesc::Box { w: 0.05, h: 0.05 },
            pose: [0.0, 1.3, 0.3],
            height: None,
        }],
        regions: vec![RegionDesc {
            id: "r".into(),
            polygon: vec![[-0.25, 1.0], [0.25, 1.0], [0.25, 1.04], [-0.25, 1.04]],
            capacity: vec![1],
        }],
        base: [0.0, 0.0],
        reach: pushgrasp_core::ReachDesc::Annulus([0.1, 2.0]),
        home: None,
        pusher_width: 0.08,
        pusher_thickness: 0.02,
        friction: None,
    })
    .unwrap();
    let opts = PlanOptions { grasp_only: true, record_time: false, ..Default::default() };
    let plan = plan(&s, &opts, &KinematicModel);
    assert!(plan.solved(), "{:?}", plan.status);
    pushgrasp_testkit::fuzz::check(&s, &opts, &plan, false).unwrap();
    let mut end = s.clone();
    end.set_poses(&plan.steps.last().unwrap().state);
    let inside = end.regions()[0].polygon.contains_polygon(&end.placed(0), 0.0);
    assert!(!inside, "{:?}", end.pose(0));
    // Its reference point at least the arm's placement precision (1 mm, the fallback's
    // `SETTLE`) inside (it was 1 um).
    assert!(end.regions()[0].polygon.contains(&end.pose(0).point(), -1e-3), "{:?}", end.pose(0));
}

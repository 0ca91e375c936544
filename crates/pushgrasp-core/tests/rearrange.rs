//! Labelled rearrangement (issue 22): dependency cycles cost one buffer move each, chains
//! none, and touching goals sort.

use pushgrasp_core::{
    is_sorted, plan, rearrangement, Action, KinematicModel, ObjectDesc, Plan, PlanOptions, ReachDesc, RearrangeParams,
    RegionDesc, SceneDesc, ShapeDesc, State,
};

fn grasp_only(scene: &State) -> Plan {
    plan(scene, &PlanOptions { grasp_only: true, record_time: false, ..PlanOptions::default() }, &KinematicModel)
}

/// k goal squares 0.2 m apart in a row, each just larger than its 5 cm disc-like object
/// (so an occupied goal takes nobody else); object i starts at the centre of goal
/// `start[i]` (`None`: 0.3 m in front of its own goal).
fn goals(start: &[Option<usize>]) -> State {
    let k = start.len();
    let centre = |j: usize| [0.2 * j as f64, 1.0];
    let r = 0.025;
    let polygon: Vec<[f64; 2]> = (0..16)
        .map(|q| {
            let a = std::f64::consts::TAU * q as f64 / 16.0;
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    let objects = (0..k)
        .map(|i| ObjectDesc {
            id: format!("o{i}"),
            category: i as i64,
            shape: ShapeDesc::Polygon(polygon.clone()),
            pose: match start[i] {
                Some(j) => [centre(j)[0], centre(j)[1], 0.0],
                None => [centre(i)[0], 0.7, 0.0],
            },
            height: None,
        })
        .collect();
    let h = 1.15 * (r + 0.002);
    let regions = (0..k)
        .map(|j| {
            let [x, y] = centre(j);
            let mut capacity = vec![0; k];
            capacity[j] = 1;
            RegionDesc {
                id: format!("g{j}"),
                polygon: vec![[x - h, y - h], [x + h, y - h], [x + h, y + h], [x - h, y + h]],
                capacity,
            }
        })
        .collect();
    State::new(&SceneDesc {
        categories: k as i64,
        objects,
        regions,
        base: [0.1 * k as f64, 0.0],
        reach: ReachDesc::Annulus([0.1, 2.5]),
        home: None,
        pusher_width: 0.08,
        pusher_thickness: 0.02,
        friction: None,
    })
    .expect("valid")
}

/// Whether the step set its object down in the object's own goal.
fn direct(scene: &State, a: &Action) -> bool {
    match a {
        Action::Grasp { object, to, .. } => scene.regions()[*object].polygon.distance(&to.point()) == 0.0,
        Action::Push { .. } => false,
    }
}

/// A cycle of k objects, each on the next one's goal: one buffer move, then k direct
/// moves, k + 1 in all (the make-room fallback's parking also finds this, by playing out
/// its next decisions; the layer needs no play-out).
#[test]
fn a_cycle_of_k_takes_k_plus_one_actions() {
    for k in 2..=6 {
        let scene = goals(&(0..k).map(|i| Some((i + 1) % k)).collect::<Vec<_>>());
        let p = grasp_only(&scene);
        assert!(p.solved(), "k = {k}: {:?}", p.status);
        assert_eq!(p.steps.len(), k + 1, "k = {k}");
        let buffers = p.steps.iter().filter(|s| !direct(&scene, &s.action)).count();
        assert_eq!(buffers, 1, "k = {k}");
    }
}

/// A chain (object i on goal i + 1, the last off every goal, goal 0 free) needs no buffer:
/// exactly k direct moves (without the layer the greedy takes a detour at k = 2).
#[test]
fn chains_need_no_buffer() {
    for k in 2..=6 {
        let start: Vec<Option<usize>> = (0..k).map(|i| (i + 1 < k).then_some(i + 1)).collect();
        let scene = goals(&start);
        let p = grasp_only(&scene);
        assert!(p.solved(), "k = {k}: {:?}", p.status);
        assert_eq!(p.steps.len(), k, "k = {k}");
        assert!(p.steps.iter().all(|s| direct(&scene, &s.action)), "k = {k}");
    }
}

/// Dense instances whose goal discs touch (separated to 0.1 um) with objects only 10 um
/// smaller: no lattice cell fits, the region's own fit does, and every one sorts (without
/// the layer seed 3 ends stuck).
#[test]
fn touching_goal_discs_sort() {
    for seed in 1..=3 {
        let inst =
            rearrangement(&RearrangeParams { n: 12, density: 0.5, seed, shrink: 1e-5, sides: 16 }).expect("separable");
        let scene = State::new(&inst.scene).expect("valid");
        let p = grasp_only(&scene);
        assert!(p.solved(), "seed {seed}: {:?} after {} steps", p.status, p.steps.len());
        let mut end = scene.clone();
        end.set_poses(&p.steps.last().expect("steps").state);
        assert!(is_sorted(&end));
    }
}

/// TRLB's bound of an instance: its misplaced objects plus a minimum feedback vertex set of
/// its goal discs' dependency graph.
fn bound(inst: &pushgrasp_core::Rearrangement) -> (usize, usize) {
    use pushgrasp_core::{disc_dependencies, misplaced};
    let fvs = pushgrasp_core::feedback_vertex_set(&disc_dependencies(inst, 0.002));
    assert!(fvs.exact);
    (misplaced(inst), fvs.vertices.len())
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(32))]
    /// Random small instances (n <= 8, D = 0.2-0.6) all sort, in at most twice TRLB's
    /// bound (not a brute-force optimum: a goal region is larger than its goal disc, so a
    /// plan may even go below it; on 90 seeded instances the plans were at most 3 actions
    /// over it and 64 on it).
    #[test]
    fn small_instances_sort_near_the_bound(n in 2usize..=8, d in 0.2..0.6f64, seed in 0u64..10_000) {
        let inst = rearrangement(&RearrangeParams { n, density: d, seed, ..Default::default() }).expect("separable");
        let scene = State::new(&inst.scene).expect("valid");
        let p = grasp_only(&scene);
        let (m, f) = bound(&inst);
        proptest::prop_assert!(p.solved(), "{:?}", p.status);
        proptest::prop_assert!(p.steps.len() <= 2 * (m + f), "{} actions, bound {} + {}", p.steps.len(), m, f);
    }
}

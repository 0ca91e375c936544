//! Labelled rearrangement (issue 22): dependency cycles cost one buffer move each, chains
//! none, and touching goals sort.

use pushgrasp_core::{
    is_sorted, plan, rearrangement, rearrangement_from_centres, Action, KinematicModel, ObjectDesc, Plan, PlanOptions,
    ReachDesc, RearrangeParams, RegionDesc, SceneDesc, ShapeDesc, State,
};

fn grasp_only(scene: &State) -> Plan {
    plan(scene, &PlanOptions { grasp_only: true, record_time: false, ..PlanOptions::default() }, &KinematicModel)
}

/// Centre of goal j of [`goals`].
fn centre(j: usize) -> [f64; 2] {
    [0.2 * j as f64, 1.0]
}

/// Radius of [`goals`]' objects, and half the side of their goal squares.
const R: f64 = 0.025;
const HALF: f64 = 1.15 * (R + 0.002);

/// k goal squares 0.2 m apart in a row, each just larger than its 5 cm disc-like object
/// (so an occupied goal takes nobody else); object i starts at the centre of goal
/// `start[i]` (`None`: 0.3 m in front of its own goal).
fn goals(start: &[Option<usize>]) -> State {
    let at: Vec<[f64; 2]> = start
        .iter()
        .enumerate()
        .map(|(i, s)| match s {
            Some(j) => centre(*j),
            None => [centre(i)[0], 0.7],
        })
        .collect();
    goals_at(&at)
}

/// [`goals`] with object i starting at `at[i]`.
fn goals_at(at: &[[f64; 2]]) -> State {
    let k = at.len();
    let r = R;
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
            pose: [at[i][0], at[i][1], 0.0],
            height: None,
        })
        .collect();
    let h = HALF;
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

/// A 2-cycle in which object 1, beside goal 0, reaches 8 mm into it: the grids, the fine
/// search and the region's best fit (its middle) all lie across object 1, but there is
/// room beside it, which `tight_fit` finds. So no buffer: object 0 home beside object 1,
/// then object 1 home, 2 actions (a buffer move first would make 3).
#[test]
fn a_neighbour_reaching_into_a_tight_goal_costs_no_buffer() {
    let beside = [centre(0)[0] - HALF + 0.008 - R, centre(0)[1]];
    let scene = goals_at(&[centre(1), beside]);
    let p = grasp_only(&scene);
    assert!(p.solved(), "{:?}", p.status);
    assert_eq!(p.steps.len(), 2);
    assert!(p.steps.iter().all(|s| direct(&scene, &s.action)));
    assert!(matches!(p.steps[0].action, Action::Grasp { object: 0, .. }));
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

/// Given arrangements (TRLB's published instances, `bench trlb`) convert as the seeded ones:
/// a seeded instance rebuilt from its own centres is the same scene, a start that is the goal
/// is sorted, and arrangements of different lengths are refused.
#[test]
fn given_centres_convert_as_seeded_ones() {
    let p = RearrangeParams { n: 20, density: 0.4, seed: 2, ..RearrangeParams::default() };
    let inst = rearrangement(&p).expect("separable");
    let again = rearrangement_from_centres(inst.start.clone(), inst.goal.clone(), inst.radius, p.shrink, p.sides)
        .expect("the same centres");
    assert_eq!(format!("{:?}", again.scene), format!("{:?}", inst.scene));
    let home = rearrangement_from_centres(inst.goal.clone(), inst.goal.clone(), inst.radius, p.shrink, p.sides)
        .expect("start at the goal");
    assert!(is_sorted(&State::new(&home.scene).expect("valid")));
    assert!(
        rearrangement_from_centres(inst.start.clone(), inst.goal[1..].to_vec(), inst.radius, p.shrink, 16).is_none()
    );
    assert!(rearrangement_from_centres(inst.start, inst.goal, inst.radius, inst.radius, 16).is_none());
}

/// TRLB's bound of an instance: its misplaced objects plus a minimum feedback vertex set of
/// its goal discs' dependency graph.
fn bound(inst: &pushgrasp_core::Rearrangement) -> (usize, usize) {
    use pushgrasp_core::{disc_dependencies, misplaced};
    let fvs = pushgrasp_core::feedback_vertex_set(&disc_dependencies(inst, 0.002));
    assert!(fvs.exact);
    (misplaced(inst), fvs.vertices.len())
}

/// The first step of plan `p` (on `scene`) that sets an object down outside its own goal
/// across the goal of another object out of place before the step, if any.
fn parked_across_a_goal(scene: &State, p: &Plan) -> Option<usize> {
    let mut state = scene.clone();
    for (s, step) in p.steps.iter().enumerate() {
        if let Action::Grasp { object, to, .. } = step.action {
            let home = |k: usize, at: &pushgrasp_core::Point| scene.regions()[k].polygon.distance(at) == 0.0;
            let foot = scene.shapes()[scene.objects()[object].shape].transformed(&to.isometry());
            let across = (0..scene.objects().len()).any(|k| {
                k != object && !home(k, &state.pose(k).point()) && foot.closer_than(&scene.regions()[k].polygon, 0.0)
            });
            if !home(object, &to.point()) && across {
                return Some(s);
            }
        }
        state.set_poses(&step.state);
    }
    None
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]
    /// Random small instances (n <= 8, D = 0.2-0.6) all sort, in at most twice TRLB's
    /// bound (not a brute-force optimum: a goal region is larger than its goal disc, so a
    /// plan may even go below it; docs/results/rearrange.md has the seeded counts); no
    /// object is set down across a goal still to be filled (the greedy's "closer" grasps
    /// did that, and the nearest buffers lie there); and no object moves more than twice:
    /// one parked crosses nobody's goal, so it is nobody's feedback vertex and only goes
    /// home, and one home lies wholly in its goal, in nobody's way.
    #[test]
    fn small_instances_sort_near_the_bound(n in 2usize..=8, d in 0.2..0.6f64, seed in 0u64..10_000) {
        let inst = rearrangement(&RearrangeParams { n, density: d, seed, ..Default::default() }).expect("separable");
        let scene = State::new(&inst.scene).expect("valid");
        let p = grasp_only(&scene);
        let (m, f) = bound(&inst);
        proptest::prop_assert!(p.solved(), "{:?}", p.status);
        proptest::prop_assert!(p.steps.len() <= 2 * (m + f), "{} actions, bound {} + {}", p.steps.len(), m, f);
        proptest::prop_assert_eq!(parked_across_a_goal(&scene, &p), None);
        for i in 0..n {
            let moves = p.steps.iter().filter(|s| matches!(s.action, Action::Grasp { object, .. } if object == i)).count();
            proptest::prop_assert!(moves <= 2, "object {} moved {} times", i, moves);
        }
    }
}

/// Denser and larger than the property's (n = 50, D = 0.5-0.6, where the nearest buffer
/// locations all lie across goals still to be filled; main's layer set 9-19 objects down
/// across such goals in each of these): no object set down across such a goal, none moved
/// more than twice.
#[test]
fn dense_instances_never_park_across_a_goal() {
    for (d, seed) in [(0.5, 1), (0.5, 3), (0.6, 2)] {
        let inst =
            rearrangement(&RearrangeParams { n: 50, density: d, seed, ..Default::default() }).expect("separable");
        let scene = State::new(&inst.scene).expect("valid");
        let p = grasp_only(&scene);
        assert!(p.solved(), "D = {d}, seed {seed}: {:?}", p.status);
        assert_eq!(parked_across_a_goal(&scene, &p), None, "D = {d}, seed {seed}");
        for i in 0..50 {
            let moves =
                p.steps.iter().filter(|s| matches!(s.action, Action::Grasp { object, .. } if object == i)).count();
            assert!(moves <= 2, "D = {d}, seed {seed}: object {i} moved {moves} times");
        }
    }
}

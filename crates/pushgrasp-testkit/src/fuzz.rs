//! A planner fuzzer on stable Rust (issue 15): seeded random valid scenes (boxes, triangles,
//! polygons and slivers; one to three categories; tight and loose capacities; objects
//! touching or nearly touching each other, straddling region borders, inside regions;
//! regions 3 nm to 30 cm apart), random planner options, and in-process checks of the plan
//! ([`check`]). `tests/fuzz_planner.rs` runs it in CI; `pushgrasp fuzz` runs it long.

use pushgrasp_core::{
    is_progress, is_sorted, plan, Action, Branching, ConvexPolygon, Cost, Isometry, ObjectDesc, Plan, PlanOptions,
    Point, PushOptions, ReachDesc, Reachability, Real, RegionDesc, SceneDesc, ShapeDesc, Simulator, State, Status,
    Vector, MAX_PENETRATION, PUSH_PROGRESS,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{PI, TAU};

/// One fuzz case: a valid scene and the options to plan it with.
#[derive(Clone, Debug)]
pub struct Case {
    /// The scene, in its first state.
    pub scene: State,
    /// The options [`run`] plans it with.
    pub opts: PlanOptions,
}

/// The case of `seed`, with at most `max_n` objects.
pub fn case(seed: u64, max_n: usize) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let scene = loop {
        if let Some(s) = scene(&mut rng, max_n.max(1)) {
            break s;
        }
    };
    let opts = options(&mut rng, scene.objects().len());
    Case { scene, opts }
}

/// Random planner options: grasps only, the greedy step, the search at H = 2 (every
/// branching), or the low level only; few push directions and runners-up so that a case
/// stays cheap; one thread (the fuzzer runs cases side by side).
fn options(rng: &mut ChaCha8Rng, n: usize) -> PlanOptions {
    let mut o = PlanOptions {
        max_actions: 3 * n + 6,
        record_time: false,
        parallel: false,
        runners_up: rng.gen_range(0..4),
        reach_margin: if rng.gen_bool(0.5) { 0.0 } else { 0.02 },
        push: PushOptions { directions: [4, 8][rng.gen_range(0..2)], parallel: false, ..PushOptions::default() },
        ..PlanOptions::default()
    };
    match rng.gen_range(0..10) {
        0..=3 => o.grasp_only = true,
        4..=6 => {}
        7 | 8 => {
            o.horizon = 2;
            o.branching = [Branching::All, Branching::BestPerRegion, Branching::Paper][rng.gen_range(0..3)];
        }
        _ => o.low_level_only = true,
    }
    o
}

/// A gap drawn to be often tiny: touching, nanometres, micrometres, millimetres or more.
fn gap(rng: &mut ChaCha8Rng, least: Real) -> Real {
    match rng.gen_range(0..5) {
        0 => least,
        1 => least + rng.gen_range(0.0..1e-8),
        2 => least + rng.gen_range(0.0..1e-5),
        3 => least + rng.gen_range(0.0..3e-3),
        _ => least + rng.gen_range(0.0..0.3),
    }
}

/// A random convex shape about `size` across: a box, a regular or jittered polygon, a sliver.
fn shape(rng: &mut ChaCha8Rng) -> (ShapeDesc, ConvexPolygon) {
    let size = rng.gen_range(0.01..0.08);
    match rng.gen_range(0..4) {
        0 => {
            let (w, h) = (size, size * rng.gen_range(0.3..1.0));
            (ShapeDesc::Box { w, h }, ConvexPolygon::rectangle(w, h).expect("positive"))
        }
        1 => {
            // A sliver, ten times longer than thick.
            let (w, h) = (size, size / 10.0);
            (ShapeDesc::Box { w, h }, ConvexPolygon::rectangle(w, h).expect("positive"))
        }
        _ => loop {
            let k = rng.gen_range(3..8);
            let phase = rng.gen_range(0.0..TAU);
            let pts: Vec<[Real; 2]> = (0..k)
                .map(|i| {
                    let a = phase + TAU * i as Real / k as Real + rng.gen_range(-0.3..0.3) / k as Real;
                    let r = size / 2.0 * rng.gen_range(0.7..1.0);
                    [r * a.cos(), r * a.sin()]
                })
                .collect();
            let p: Vec<Point> = pts.iter().map(|q| Point::new(q[0], q[1])).collect();
            if let Ok(poly) = ConvexPolygon::new(&p) {
                break (ShapeDesc::Polygon(pts), poly);
            }
        },
    }
}

fn desc(regions: Vec<RegionDesc>, objects: Vec<ObjectDesc>, c: usize, annulus: [Real; 2]) -> SceneDesc {
    SceneDesc {
        categories: c as i64,
        objects,
        regions,
        base: [0.0, 0.0],
        reach: ReachDesc::Annulus(annulus),
        home: Some([0.0, 0.5]),
        pusher_width: 0.08,
        pusher_thickness: 0.02,
        friction: None,
    }
}

fn scene(rng: &mut ChaCha8Rng, max_n: usize) -> Option<State> {
    let t = rng.gen_range(1..=4usize);
    let c = rng.gen_range(1..=3usize);
    let n = rng.gen_range(1..=max_n);
    let annulus = [rng.gen_range(0.0..0.3), rng.gen_range(1.2..2.5)];
    // Regions in a row in front of the base, each a box or a turned polygon, the gap to
    // the previous one often tiny (regions must be more than 2e-9 m apart).
    let mut regions: Vec<RegionDesc> = Vec::new();
    let mut polys: Vec<ConvexPolygon> = Vec::new();
    let mut x = rng.gen_range(-1.0..-0.6);
    for j in 0..t {
        let y = rng.gen_range(0.5..1.0);
        let poly: Vec<[Real; 2]> = if rng.gen_bool(0.5) {
            let (w, h) = (rng.gen_range(0.06..0.5), rng.gen_range(0.06..0.4));
            vec![[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]
        } else {
            let k = rng.gen_range(3..9);
            let (r, phase) = (rng.gen_range(0.05..0.3), rng.gen_range(0.0..TAU));
            (0..k).map(|i| phase + TAU * i as Real / k as Real).map(|a| [r * a.cos(), r * a.sin()]).collect()
        };
        // Shifted so that its leftmost point is the gap past the previous region's
        // rightmost: their x extents, and so the regions, are that far apart.
        let x0 = poly.iter().map(|p| p[0]).fold(Real::INFINITY, Real::min);
        let dx = x + gap(rng, 3e-9) - x0;
        let poly: Vec<[Real; 2]> = poly.iter().map(|p| [p[0] + dx, p[1] + y]).collect();
        x = poly.iter().map(|p| p[0]).fold(Real::NEG_INFINITY, Real::max);
        let pts: Vec<Point> = poly.iter().map(|p| Point::new(p[0], p[1])).collect();
        polys.push(ConvexPolygon::new(&pts).ok()?);
        regions.push(RegionDesc { id: format!("r{j}"), polygon: poly, capacity: vec![1000; c] });
    }
    let loose = |objects: &[ObjectDesc]| State::new(&desc(regions.clone(), objects.to_vec(), c, annulus)).is_ok();
    let mut objects: Vec<ObjectDesc> = Vec::new();
    let mut placed: Vec<ConvexPolygon> = Vec::new();
    let mut tries = 0;
    while objects.len() < n && tries < 40 * max_n {
        tries += 1;
        let (shape_desc, poly) = shape(rng);
        let theta = rng.gen_range(-PI..PI);
        let q: Point = match rng.gen_range(0..4) {
            // Inside a region, or on its border.
            0 | 1 => {
                let r = &polys[rng.gen_range(0..t)];
                let v = r.vertices();
                let k = rng.gen_range(0..v.len());
                let on_edge = v[k] + (v[(k + 1) % v.len()] - v[k]) * rng.gen::<Real>();
                let centre = v.iter().fold(Vector::zeros(), |s, p| s + p.coords) / v.len() as Real;
                let inward = if rng.gen_bool(0.5) { rng.gen_range(0.0..1.0) } else { rng.gen_range(-0.02..0.02) };
                on_edge + (Point::from(centre) - on_edge) * inward
            }
            // Touching, or nearly, an object already placed.
            2 if !placed.is_empty() => {
                let other = &placed[rng.gen_range(0..placed.len())];
                let (lo, hi) = other.aabb();
                let centre = nalgebra::center(&lo, &hi);
                let dir = Vector::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
                let dir = if dir.norm() > 1e-6 { dir.normalize() } else { Vector::x() };
                let want = gap(rng, -0.002);
                // Bisection on the distance along `dir` (negative: an overlap under 3 mm).
                let at = |s: Real| poly.transformed(&Isometry::new((centre + dir * s).coords, theta));
                let (mut a, mut b) = (0.0, 0.3);
                for _ in 0..60 {
                    let m = 0.5 * (a + b);
                    let p = at(m);
                    let d = if p.closer_than(other, 0.0) { -p.penetration_depth(other) } else { p.distance_to(other) };
                    if d < want {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                centre + dir * b
            }
            _ => Point::new(rng.gen_range(-1.2..1.2), rng.gen_range(0.2..1.4)),
        };
        let o = ObjectDesc {
            id: format!("o{}", objects.len()),
            category: rng.gen_range(0..c) as i64,
            shape: shape_desc,
            pose: [q.x, q.y, theta],
            height: None,
        };
        let mut trial = objects.clone();
        trial.push(o.clone());
        if loose(&trial) {
            placed.push(poly.transformed(&Isometry::new(q.coords, theta)));
            objects = trial;
        }
    }
    if objects.is_empty() {
        return None;
    }
    // Capacities: every category fits, tightly or with slack, spread over random regions.
    for r in &mut regions {
        r.capacity = vec![0; c];
    }
    for k in 0..c {
        let count = objects.iter().filter(|o| o.category == k as i64).count();
        for _ in 0..count + rng.gen_range(0..3) {
            regions[rng.gen_range(0..t)].capacity[k] += 1;
        }
    }
    let state = State::new(&desc(regions, objects, c, annulus)).ok()?;
    (0..t).all(|j| reachable_enough(&state, j, annulus)).then_some(state)
}

/// Whether region `j`, if it has a capacity, is reachable where it is at least half as deep
/// as it is anywhere: its reachable part holds a disc of radius min(half its inradius, the
/// largest bounding radius of the objects it may take) wholly inside (centres on a grid 64
/// wide over its box). The scene's validation only asks for a reachable point; a region
/// reachable only at a corner a few millimetres deep cannot hold the objects its drawn
/// capacity sends it (seeds 1889 and 4233 could not: docs/results/fuzz.md), which made
/// cases no planner can sort. Such a draw is redrawn.
fn reachable_enough(s: &State, j: usize, [r_min, r_max]: [Real; 2]) -> bool {
    let r = &s.regions()[j];
    let radius = (0..s.objects().len())
        .filter(|&i| r.capacity[s.objects()[i].category] > 0)
        .map(|i| s.shapes()[s.objects()[i].shape].bounding_radius())
        .fold(0.0, Real::max);
    if radius == 0.0 {
        return true;
    }
    let v = r.polygon.vertices();
    // Depth inside the (counter-clockwise) region: the least signed distance to its edges.
    let depth = |p: &Point| {
        (0..v.len())
            .map(|k| {
                let e = v[(k + 1) % v.len()] - v[k];
                (e.x * (p.y - v[k].y) - e.y * (p.x - v[k].x)) / e.norm()
            })
            .fold(Real::INFINITY, Real::min)
    };
    let (lo, hi) = r.polygon.aabb();
    let centres: Vec<Point> = (0..=64)
        .flat_map(|a| (0..=64).map(move |b| (a, b)))
        .map(|(a, b)| Point::new(lo.x + (hi.x - lo.x) * a as Real / 64.0, lo.y + (hi.y - lo.y) * b as Real / 64.0))
        .collect();
    let inradius = centres.iter().map(depth).fold(Real::NEG_INFINITY, Real::max);
    let need = radius.min(inradius / 2.0);
    centres.iter().any(|c| {
        let d = c.coords.norm();
        depth(c) >= need && d + need <= r_max && d - need >= r_min
    })
}

/// A plan that failed one of [`check`]'s checks.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CheckError {
    /// A step is wrong.
    #[error("step {step}: {problem}")]
    Step {
        /// The step's index in the plan.
        step: usize,
        /// What is wrong with it.
        problem: String,
    },
    /// The plan as a whole is wrong: its initial J, or its status.
    #[error("{problem}")]
    Plan {
        /// What is wrong with it.
        problem: String,
    },
}

/// A plan-level [`CheckError`].
fn wrong(problem: impl Into<String>) -> CheckError {
    CheckError::Plan { problem: problem.into() }
}

/// A fuzz case whose plan failed a check.
#[derive(Clone, Debug, thiserror::Error)]
#[error("seed {seed} ({options:?}): {failure}")]
pub struct FuzzFailure {
    /// The case's seed ([`run`]'s first argument).
    pub seed: u64,
    /// The options the case was planned with.
    pub options: Box<PlanOptions>,
    /// The check that failed.
    pub failure: CheckError,
}

/// The in-process checks of a plan of `scene` made with `opts`: every action acts on the
/// state before it (a grasp lifts the object from where it is, sets it down reachable; a
/// push starts reachable, along a unit direction), every state keeps every object
/// reachable and finite, a grasp sets its object down clear of the others (no deeper than
/// they already were) and, with `physical`, no two objects overlap by more than a scene
/// allows; every step's J is the true J of its state, its prediction exact for a grasp,
/// its transit the action's from where the arm was; J falls at every step (a push's by
/// `PUSH_PROGRESS`, 0.1 mm, unless it sorts) but for the
/// fallback's moves (a tidy grasp leaves it no higher; a parking grasp, or a repack's
/// blocker set down out of its region, raises it, more such grasps may follow within the
/// repack's play-out, and within 2N + 2T + 4 steps J is back at most where it was before
/// the first); the status says what the last state is.
pub fn check(scene: &State, opts: &PlanOptions, plan: &Plan, physical: bool) -> Result<(), CheckError> {
    let mut state = scene.clone();
    let mut ee = scene.home();
    let mut j = Cost::of(scene).ok_or_else(|| wrong("no cost"))?.total;
    if j.to_bits() != plan.initial_cost.to_bits() {
        return Err(wrong(format!("initial J {} but the plan says {}", j, plan.initial_cost)));
    }
    let (n, t) = (scene.objects().len(), scene.regions().len());
    let mut parked: Option<(usize, Real)> = None;
    for (k, s) in plan.steps.iter().enumerate() {
        let at = |problem: String| CheckError::Step { step: k, problem };
        match &s.action {
            Action::Grasp { object, from, to } => {
                let o = *state.poses().get(*object).ok_or_else(|| at(format!("no object {object}")))?;
                if o != *from {
                    return Err(at(format!("grasps object {object} at {from:?}, it is at {o:?}")));
                }
                if !scene.reach().reach(&to.point()) {
                    return Err(at(format!("sets object {object} down out of reach")));
                }
                for (i, q) in s.state.iter().enumerate() {
                    if i != *object && *q != state.pose(i) {
                        return Err(at(format!("a grasp of {object} moved object {i}")));
                    }
                }
            }
            Action::Push { start, direction, distance } => {
                if !scene.reach().reach(start)
                    || (direction.norm() - 1.0).abs() > 1e-9
                    || !distance.is_finite()
                    || *distance < 0.0
                {
                    return Err(at(format!("push from {start:?} along {direction:?} by {distance}")));
                }
            }
        }
        if s.state.len() != state.objects().len() {
            return Err(at("state has the wrong length".into()));
        }
        let before = state.clone();
        state.set_poses(&s.state);
        for (i, o) in state.poses().iter().enumerate() {
            let p = o.point();
            if !(p.x.is_finite() && p.y.is_finite() && o.theta.is_finite() && scene.reach().reach(&p)) {
                return Err(at(format!("object {i} lost: {o:?}")));
            }
        }
        if let Action::Grasp { object, .. } = &s.action {
            let placed = state.placed(*object);
            for i in (0..state.objects().len()).filter(|i| i != object) {
                let (now, was) = (
                    placed.penetration_depth(&state.placed(i)),
                    before.placed(*object).penetration_depth(&before.placed(i)),
                );
                if now > 1e-9 && now > was + 1e-9 {
                    return Err(at(format!("object {object} set down {now} m into object {i}")));
                }
            }
        }
        if physical {
            for (a, b) in state.near_pairs(0.0) {
                let depth = state.placed(a).penetration_depth(&state.placed(b));
                if depth > MAX_PENETRATION + 1e-4 {
                    return Err(at(format!("objects {a} and {b} overlap by {depth} m")));
                }
            }
        }
        let truth = Cost::of(&state).ok_or_else(|| at("no cost".into()))?.total;
        if truth.to_bits() != s.cost_after.to_bits() {
            return Err(at(format!("J {truth} but the step says {}", s.cost_after)));
        }
        let grasp = matches!(s.action, Action::Grasp { .. });
        if grasp && (s.predicted_cost - truth).abs() > 1e-9 * (1.0 + truth) {
            return Err(at(format!("a grasp predicted J {} but left {truth}", s.predicted_cost)));
        }
        let transit = s.action.transit_from(&ee);
        if (transit - s.transit).abs() > 1e-12 * (1.0 + transit) {
            return Err(at(format!("transit {} but the action's is {transit}", s.transit)));
        }
        ee = s.action.end();
        // A push counts by the planner's own rule (`is_progress`: 0.1 mm or sorted).
        let progress = is_progress(j, truth, !grasp, || is_sorted(&state));
        // A tidy move (or a progress move J barely noticed) leaves J no higher.
        if progress || (grasp && truth <= j) {
        } else if grasp {
            // The first rise opens the window (the repack's play-out, longer than a
            // parking's); rises within it belong to the same play-out.
            parked.get_or_insert((k + 2 * n + 2 * t + 4, j));
        } else {
            return Err(at(format!("J went from {j} to {truth} (a push must lower it by {PUSH_PROGRESS} m or sort)")));
        }
        if let Some((deadline, was)) = parked {
            if truth <= was {
                parked = None;
            } else if k >= deadline {
                return Err(at(format!("parking raised J from {was}, still {truth} at the deadline")));
            }
        }
        j = truth;
    }
    let sorted = is_sorted(&state);
    match &plan.status {
        Status::Solved if !sorted => Err(wrong("solved, but the last state is not sorted")),
        Status::OutOfActions { limit } if *limit != opts.max_actions || plan.steps.len() != *limit => {
            Err(wrong(format!("out of actions at {} steps, limit {limit}", plan.steps.len())))
        }
        Status::Stuck { reason } if reason.is_empty() => Err(wrong("stuck without a reason")),
        s if sorted && *s != Status::Solved => Err(wrong(format!("{s:?} but the last state is sorted"))),
        _ => Ok(()),
    }
}

/// The cases of the CI fuzzer (`tests/fuzz_planner.rs`: seeds below [`STUCK_SEEDS_BELOW`],
/// at most 10 objects, the kinematic model) whose plans end stuck: the one list, to shorten
/// as the fallback improves. The test fails on a stuck seed not listed here and on a
/// listed seed that no longer ends stuck. Empty since issue 22: 666, 1069, 1571 and 1696
/// solve with the finer overhang and the two-move, and 1889's draw, a region reachable
/// only at a corner too shallow for its capacity, is redrawn (docs/results/fuzz.md).
pub const STUCK_SEEDS: &[u64] = &[];

/// The seeds [`STUCK_SEEDS`] covers: `0..STUCK_SEEDS_BELOW`.
pub const STUCK_SEEDS_BELOW: u64 = 2000;

/// Plans case `seed` (at most `max_n` objects) with `sim` and checks the plan; the plan's
/// status when it passes. A panic inside the planner propagates.
pub fn run(seed: u64, max_n: usize, sim: &dyn Simulator, physical: bool) -> Result<Status, FuzzFailure> {
    let c = case(seed, max_n);
    let plan = plan(&c.scene, &c.opts, sim);
    check(&c.scene, &c.opts, &plan, physical).map_err(|failure| FuzzFailure {
        seed,
        options: Box::new(c.opts),
        failure,
    })?;
    Ok(plan.status)
}

/// The scene's poses with object `i` at `pose` (for tests of the checks).
#[cfg(test)]
fn moved(scene: &State, i: usize, pose: pushgrasp_core::Pose) -> Vec<pushgrasp_core::Pose> {
    let mut s = scene.poses().to_vec();
    s[i] = pose;
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use pushgrasp_core::{KinematicModel, Step};

    /// The generator makes valid scenes of every kind it promises, the same for a seed.
    #[test]
    fn cases_are_valid_and_seeded() {
        let (mut touching, mut straddling, mut categories) = (0, 0, [false; 3]);
        for seed in 0..60 {
            let c = case(seed, 10);
            assert_eq!(format!("{:?}", c.scene.poses()), format!("{:?}", case(seed, 10).scene.poses()));
            let s = &c.scene;
            categories[s.categories() - 1] = true;
            touching +=
                s.near_pairs(0.0).iter().filter(|&&(a, b)| s.placed(a).distance_to(&s.placed(b)) < 1e-5).count();
            straddling += (0..s.objects().len())
                .filter(|&i| {
                    s.regions().iter().any(|r| {
                        r.polygon.closer_than(&s.placed(i), 0.0) && !r.polygon.contains_polygon(&s.placed(i), 0.0)
                    })
                })
                .count();
        }
        assert!(
            touching > 20 && straddling > 20 && categories.iter().all(|&c| c),
            "{touching} {straddling} {categories:?}"
        );
    }

    /// Regression (issue 22): a region reachable only at a corner too shallow for its
    /// objects is not enough (seed 1889's first draw had one 13 mm deep for 5-7 cm objects);
    /// the same region wholly reachable, or reachable over most of it, is. The fuzzer's
    /// cases never have one that is not (seed 1889's and 4233's included).
    #[test]
    fn regions_reachable_only_at_a_shallow_corner_are_redrawn() {
        let square = |x0: Real, y0: Real, w: Real| vec![[x0, y0], [x0 + w, y0], [x0 + w, y0 + w], [x0, y0 + w]];
        let at = |region: Vec<[Real; 2]>, annulus: [Real; 2]| {
            let b = ObjectDesc {
                id: "o".into(),
                category: 0,
                shape: ShapeDesc::Box { w: 0.01, h: 0.01 },
                pose: [0.0, 0.5, 0.0],
                height: None,
            };
            let s = State::new(&desc(
                vec![RegionDesc { id: "r".into(), polygon: region, capacity: vec![1] }],
                vec![b],
                1,
                annulus,
            ))
            .unwrap();
            reachable_enough(&s, 0, annulus)
        };
        // The corner (0.69, 0.69) is 0.976 m from the base: 14 mm of it within 0.99 m, too
        // little for a disc of the 1 cm box's bounding radius, 7.1 mm, wholly inside.
        assert!(!at(square(0.69, 0.69, 0.2), [0.1, 0.99]));
        assert!(at(square(0.69, 0.69, 0.2), [0.1, 1.4]));
        assert!(at(square(0.69, 0.69, 0.2), [0.1, 1.1]), "most of it reachable");
        for seed in [1889, 4233] {
            let c = case(seed, 10);
            let a = c.scene.reach().annulus().expect("an annulus");
            assert!((0..c.scene.regions().len()).all(|j| reachable_enough(&c.scene, j, [a.r_min, a.r_max])));
        }
    }

    /// The checks catch what they are for: a wrong J, a wrong transit, an object set down
    /// onto another, a status that lies.
    #[test]
    fn checks_catch_broken_plans() {
        let c = (0..)
            .map(|s| case(s, 6))
            .find(|c| c.scene.objects().len() >= 2 && Cost::of(&c.scene).unwrap().total > 0.1)
            .unwrap();
        let opts = PlanOptions { grasp_only: true, ..c.opts.clone() };
        let plan = plan(&c.scene, &opts, &KinematicModel);
        check(&c.scene, &opts, &plan, false).unwrap();
        let first = plan.steps[0].clone();
        let broken = |f: &dyn Fn(&mut Plan)| {
            let mut p = plan.clone();
            f(&mut p);
            check(&c.scene, &opts, &p, false).is_err()
        };
        assert!(broken(&|p| p.steps[0].cost_after *= 1.5));
        assert!(broken(&|p| p.steps[0].transit += 0.1));
        assert!(broken(&|p| p.status = Status::Solved) || plan.solved());
        assert!(broken(&|p| p.steps.truncate(0)) || Cost::of(&c.scene).unwrap().total == 0.0);
        let Action::Grasp { object, .. } = first.action else { panic!("grasps only") };
        let other = (object + 1) % c.scene.objects().len();
        let onto = c.scene.pose(other);
        let state = moved(&c.scene, object, onto);
        let mut s = c.scene.clone();
        s.set_pose(object, onto);
        let step = Step {
            action: Action::Grasp { object, from: c.scene.pose(object), to: onto },
            cost_after: Cost::of(&s).unwrap().total,
            predicted_cost: Cost::of(&s).unwrap().total,
            transit: Action::Grasp { object, from: c.scene.pose(object), to: onto }.transit_from(&c.scene.home()),
            planning_seconds: 0.0,
            state,
            out_of_time: false,
            motion: None,
        };
        let p = Plan {
            initial_cost: plan.initial_cost,
            steps: vec![step],
            status: Status::OutOfActions { limit: 1 },
            rating: None,
        };
        let o = PlanOptions { max_actions: 1, ..opts };
        assert!(check(&c.scene, &o, &p, false).unwrap_err().to_string().contains("set down"));
    }
}

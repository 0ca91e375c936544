//! pushgrasp-physics: pushes played in rapier2d, seen from above (paper §6, note 14).
//!
//! Objects are dynamic bodies with no gravity; the table's Coulomb friction is applied
//! each step as a deceleration of mu g on the linear velocity and the matching angular
//! deceleration mu g r / k^2 (r the mean distance of the footprint from its centre of
//! mass, ~0.94 k for compact shapes; k the radius of gyration), capped so friction never
//! reverses motion. The bar is a kinematic body moving at a steady speed, braking at the
//! end gently enough that what it carries stops with it (quasi-static); then the objects
//! settle. Only what the push reaches costs time: objects near the swept strip
//! start awake, every other object starts asleep and is woken by rapier when touched.
//! Rectangles are rapier cuboids (its box-box contacts cost less than polygon ones).
//! Soft contacts leave a pressed chain slightly interpenetrating; a final projection
//! separates overlapping pairs. The result is deterministic: same scene, same push, same
//! poses, bit for bit.

mod apart;
mod penetration;

use apart::{Axes, Turned};
use nalgebra::{Isometry2, Vector2};
use penetration::Penetration;
use pushgrasp_core::math::{Point, Pose, Real, Vector};
use pushgrasp_core::Simulator;
use pushgrasp_core::State;
use rapier2d_f64::prelude::*;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Physical settings of the simulation.
#[derive(Clone, Debug)]
pub struct PhysicsOptions {
    /// Bar speed, m/s (slow: the push is quasi-static).
    pub speed: Real,
    /// Time step, s; finer where thin bodies need it (see `Rapier::push`).
    pub dt: Real,
    /// Gravity, m/s^2 (only friction feels it).
    pub gravity: Real,
    /// Friction coefficient between objects, and between objects and the bar.
    pub contact_friction: Real,
    /// Settling stops when every speed is below this (m/s), or after `settle_time` s.
    pub rest_speed: Real,
    pub settle_time: Real,
    /// Objects within this distance of the swept strip start out awake.
    pub margin: Real,
    /// rapier's solver iterations per step (its default is 4).
    pub solver_iterations: usize,
    /// rapier's stabilization passes (contacts solved without bias) after each solver
    /// iteration (its default, 2).
    pub stabilization_iterations: usize,
    /// The slowest the braking bar moves before it stops, m/s.
    pub min_speed: Real,
    /// A body left still this long, s, falls asleep until touched. Table friction sets a
    /// slow body's velocity to zero, and setting a velocity restarts rapier's count, so
    /// in practice this is time at exactly zero velocity (below `rest_speed` on a table
    /// without friction).
    pub sleep_after: Real,
    /// The radius of the first neighbourhood a push is played in: the objects within it of
    /// the push's swept strip, in bounding radii of the largest object (see `Rapier`; not
    /// the robot's reach). A small neighbourhood must often be doubled and played again (a
    /// pushed pile spreads), a large one holds more objects (asleep, they cost little) whose
    /// moves elsewhere spoil cache hits.
    pub neighbourhood_radii: Real,
    /// How the final separation finds an overlapping pair's contact normal and depth.
    pub separation: Separation,
}

/// How the final separation (`separate`) measures an overlapping pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Separation {
    /// The least overlap over both polygons' edge normals (the separating axes): exact for
    /// convex polygons, and a dot product per axis once a pair's axes are found. On a dense
    /// labelled N = 200 decision parry's queries were 14% of the instructions; plans differ
    /// from `Parry`'s in the last bits of the normals, hence in the chaos of later pushes
    /// (docs/results/scale.md, session 21).
    Axes,
    /// parry's contact query (GJK, then EPA), which converges to the same axis up to its
    /// tolerance: the separation of the plans before session 21.
    Parry,
}

impl Default for PhysicsOptions {
    fn default() -> Self {
        Self {
            // Against a slow, fine reference (0.1 m/s, 240 Hz, 8 iterations), on P and
            // every P_j of eight N = 200 scenes (`--example fidelity -- S HZ IT 8`), the
            // mean |J - J_reference| after a push is 0.69 here at 4.4 ms a push, 0.88 at
            // 60 Hz and 4 iterations (7.8 ms, same run), 0.58 at 0.25 m/s, 120 Hz, and
            // 0.22 for the reference against itself at 0.1001 m/s: a long push through a
            // pile is chaotic at that level, on reductions of ~6. Thin objects or a thin
            // bar may need finer steps than this (see `Rapier::push`).
            speed: 0.5,
            dt: 1.0 / 45.0,
            gravity: 9.81,
            contact_friction: 0.3,
            rest_speed: 1e-3,
            settle_time: 1.0,
            margin: 0.02,
            solver_iterations: 3,
            stabilization_iterations: 2,
            min_speed: 0.02,
            // Plans of three scenes (N = 100, 200; unlabelled and labelled) came out bit
            // for bit the same at 0.07, 0.1 and 0.2 s as with rapier's 2 s.
            sleep_after: 0.1,
            // On the 145 pushes of three plans (N = 200 unlabelled and labelled, N = 100),
            // 10 radii replayed half of them at twice the radius; 24 radii replay 3%, and a
            // push took 2.9 ms (median) against 4.3 ms at 10 and 3.2 ms at 16.
            neighbourhood_radii: 24.0,
            separation: Separation::Axes,
        }
    }
}

impl PhysicsOptions {
    /// Settings that play pushes otherwise than the default's, as another engine would:
    /// a slower bar (0.25 m/s), finer steps (120 Hz), 4 solver iterations and contact
    /// friction 0.5. The world of the closed-loop tests, examples and `bench session`.
    pub fn another_engine() -> PhysicsOptions {
        PhysicsOptions {
            speed: 0.25,
            dt: 1.0 / 120.0,
            solver_iterations: 4,
            contact_friction: 0.5,
            ..PhysicsOptions::default()
        }
    }

    /// The spin, rad/s, below which a body counts as at rest: `rest_speed` at 5 cm from
    /// its centre. The settling check and rapier's sleep threshold both use it.
    fn rest_spin(&self) -> Real {
        self.rest_speed * 20.0
    }
}

/// The rapier2d simulator.
///
/// A push is played among the objects within a neighbourhood of its swept strip, the rest
/// left out of the world; if anything near the neighbourhood's edge moved, or a moved
/// object came near one left out, its radius doubles and the push is played again. The outcome is
/// then a pure function of the push and of the poses of the objects it was played
/// among, so it is cached by them: the same push from a state that differs only
/// elsewhere (a sibling in the tree search, the next decision) is not played twice, and
/// a hit returns what playing would. Clones share the cache.
#[derive(Clone, Debug, Default)]
pub struct Rapier {
    pub options: PhysicsOptions,
    cache: Arc<Mutex<Cache>>,
}

/// Outcomes by push and the poses of the objects it was played among.
#[derive(Debug, Default)]
struct Cache {
    outcomes: HashMap<Vec<u64>, Arc<Vec<Pose>>>,
    /// 8-byte words held by keys and outcomes.
    words: usize,
}

/// The cache is emptied when it reaches this many 8-byte words (64 MB); an entry is a few
/// kB at N = 200.
const CACHE_LIMIT: usize = 8 << 20;

impl Rapier {
    pub fn new(options: PhysicsOptions) -> Rapier {
        Rapier { options, cache: Arc::default() }
    }
}

struct World {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad: DefaultBroadPhase,
    narrow: NarrowPhase,
    impulse: ImpulseJointSet,
    multibody: MultibodyJointSet,
    ccd: CCDSolver,
    params: IntegrationParameters,
}

impl World {
    fn new(dt: Real, iterations: usize, stabilization: usize) -> World {
        let params = IntegrationParameters {
            dt,
            num_solver_iterations: std::num::NonZeroUsize::new(iterations.max(1)).expect("at least one"),
            num_internal_stabilization_iterations: stabilization,
            ..IntegrationParameters::default()
        };
        World {
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad: DefaultBroadPhase::new(),
            narrow: NarrowPhase::new(),
            impulse: ImpulseJointSet::new(),
            multibody: MultibodyJointSet::new(),
            ccd: CCDSolver::new(),
            params,
        }
    }

    fn step(&mut self) {
        self.pipeline.step(
            &Vector2::zeros(),
            &self.params,
            &mut self.islands,
            &mut self.broad,
            &mut self.narrow,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse,
            &mut self.multibody,
            &mut self.ccd,
            None,
            &(),
            &(),
        );
    }
}

/// The polygon's smallest width (over its edge normals).
fn width(shape: &pushgrasp_core::ConvexPolygon) -> Real {
    let v = shape.vertices();
    (0..v.len())
        .map(|k| {
            let e = v[(k + 1) % v.len()] - v[k];
            let n = Vector::new(-e.y, e.x) / e.norm().max(1e-300);
            let (lo, hi) = shape.support(&n);
            hi - lo
        })
        .fold(Real::INFINITY, Real::min)
}

/// A rectangle becomes a cuboid (rapier's box-box contacts are cheaper and exact), any
/// other convex polygon a convex polyline.
fn collider_for(vertices: &[Point]) -> Option<ColliderBuilder> {
    if let Some((centre, angle, hw, hh)) = rectangle(vertices) {
        return Some(ColliderBuilder::cuboid(hw, hh).position(Isometry2::new(centre.coords, angle)));
    }
    ColliderBuilder::convex_polyline(vertices.to_vec())
}

/// A four-sided polygon with right angles: its centre, the angle of its first edge and
/// its half extents along and across that edge.
fn rectangle(v: &[Point]) -> Option<(Point, Real, Real, Real)> {
    let [a, b, c, d] = v else { return None };
    let (e0, e1, e2, e3) = (b - a, c - b, d - c, a - d);
    let (l0, l1) = (e0.norm(), e1.norm());
    let tol = 1e-9 * (l0 + l1);
    let square = |p: Vector, q: Vector| p.dot(&q).abs() <= tol * (p.norm() + q.norm());
    let opposite = (e0 + e2).norm() <= tol && (e1 + e3).norm() <= tol;
    if !(opposite && square(e0, e1) && l0 > 0.0 && l1 > 0.0) {
        return None;
    }
    let centre = Point::from((a.coords + c.coords) / 2.0);
    Some((centre, e0.y.atan2(e0.x), l0 / 2.0, l1 / 2.0))
}

/// Distance from point `p` to the segment swept by the bar's centre (unit `d`, length
/// `distance`).
fn strip_distance(p: &Point, start: &Point, d: &Vector, distance: Real) -> Real {
    let w = p - start;
    let s = w.dot(d).clamp(0.0, distance);
    (w - d * s).norm()
}

impl Rapier {
    /// Simulates the `members` (scene indices, ascending), those not `awake` starting
    /// asleep (rapier wakes a body when an awake one touches it); returns their final
    /// poses, in the same order.
    fn run(&self, scene: &State, members: &[(usize, bool)], push: &Strip, dt: Real) -> Vec<Pose> {
        let (start, d, distance) = (push.start, push.d, push.distance);
        let o = &self.options;
        let mut world = World::new(dt, o.solver_iterations, o.stabilization_iterations);
        let mu_g = scene.friction() * o.gravity;
        let mut handles = Vec::with_capacity(members.len());
        let mut spin_decel = Vec::with_capacity(members.len());
        for &(i, awake) in members {
            let (obj, pose) = (&scene.objects()[i], scene.pose(i));
            let shape = &scene.shapes()[obj.shape];
            let body = RigidBodyBuilder::dynamic()
                .position(Isometry2::new(Vector2::new(pose.x, pose.y), pose.theta))
                .sleeping(!awake)
                .build();
            let h = world.bodies.insert(body);
            // At rest means asleep, and out of the solver: a pushed pile's neighbours and
            // what it left behind no longer cost a step each (rapier's default is 2 s under
            // 0.4 m/s, longer than most pushes). A sleeping body wakes when touched.
            // Friction's velocity writes below restart the count, so what sleeps is what
            // the solver left still for `sleep_after`.
            let a = world.bodies[h].activation_mut();
            a.normalized_linear_threshold = o.rest_speed;
            a.angular_threshold = o.rest_spin();
            a.time_until_sleep = o.sleep_after;
            let collider = collider_for(shape.vertices())
                .unwrap_or_else(|| ColliderBuilder::ball(shape.bounding_radius()))
                .density(1.0)
                .friction(o.contact_friction)
                .restitution(0.0)
                .build();
            world.colliders.insert_with_parent(collider, h, &mut world.bodies);
            let b = &world.bodies[h];
            let k2 = b.mass_properties().local_mprops.principal_inertia() / b.mass().max(1e-12);
            spin_decel.push(mu_g * 0.94 / k2.sqrt().max(1e-6));
            handles.push(h);
        }
        let angle = d.y.atan2(d.x);
        let bar = world.bodies.insert(
            RigidBodyBuilder::kinematic_velocity_based()
                .position(Isometry2::new(start.coords, angle))
                .linvel(d * o.speed)
                .build(),
        );
        let bar_shape = ColliderBuilder::cuboid(scene.pusher().thickness / 2.0, scene.pusher().width / 2.0)
            .friction(o.contact_friction)
            .build();
        world.colliders.insert_with_parent(bar_shape, bar, &mut world.bodies);

        // The bar brakes at half the table's deceleration, so that what it carries stays
        // against it and stops with it (quasi-static) instead of sliding on.
        let brake = 0.5 * mu_g;
        let settle_steps = (o.settle_time / dt).ceil() as usize;
        let mut travelled = 0.0;
        let mut pushing = distance > 0.0;
        let mut settled = 0;
        while settled < settle_steps {
            if pushing {
                let left = distance - travelled;
                // Without table friction nothing stops with the bar: no braking then.
                let braked = if brake > 0.0 { (2.0 * brake * left).sqrt() } else { o.speed };
                let mut v = o.speed.min(braked).max(o.min_speed.max(1e-3));
                if v * dt >= left {
                    // The last push step covers the remainder exactly.
                    v = left / dt;
                    pushing = false;
                }
                world.bodies[bar].set_linvel(d * v, true);
                travelled += v * dt;
            } else {
                settled += 1;
                world.bodies[bar].set_linvel(Vector2::zeros(), true);
                let moving = handles.iter().any(|&h| {
                    let b = &world.bodies[h];
                    !b.is_sleeping() && (b.linvel().norm() > o.rest_speed || b.angvel().abs() > o.rest_spin())
                });
                if !moving {
                    break;
                }
            }
            world.step();
            // Table friction: Coulomb, decelerating, never reversing.
            for (k, &h) in handles.iter().enumerate() {
                if world.bodies[h].is_sleeping() {
                    continue;
                }
                let b = &mut world.bodies[h];
                let v = *b.linvel();
                let speed = v.norm();
                let dv = mu_g * dt;
                let nv = if speed <= dv { Vector2::zeros() } else { v * (1.0 - dv / speed) };
                let w = b.angvel();
                let dw = spin_decel[k] * dt;
                let nw = if w.abs() <= dw { 0.0 } else { w - dw * w.signum() };
                b.set_linvel(nv, true);
                b.set_angvel(nw, true);
            }
        }
        handles
            .iter()
            .zip(members.iter().map(|&(i, _)| scene.pose(i)))
            .map(|(&h, o)| {
                let p = world.bodies[h].position();
                let (dx, dy) = (p.translation.x - o.x, p.translation.y - o.y);
                let turn = (p.rotation * nalgebra::UnitComplex::new(-o.theta)).angle();
                // A body the push never moved keeps the scene's own pose: reading the angle
                // back from rapier would wrap it and change it in the last bit.
                if dx.abs() < 1e-12 && dy.abs() < 1e-12 && turn.abs() < 1e-12 {
                    o
                } else {
                    Pose::new(p.translation.x, p.translation.y, o.theta + turn)
                }
            })
            .collect()
    }
}

impl Rapier {
    /// The members' outcome, from the cache or played (and then cached).
    fn outcome(&self, scene: &State, members: &[(usize, bool)], push: &Strip, dt: Real) -> Arc<Vec<Pose>> {
        let (start, d, distance) = (push.start, push.d, push.distance);
        // Everything `run` reads: the push, the settings, the table and bar, and each
        // member's index, wakefulness, pose and shape (one simulator may serve many scenes).
        let o = &self.options;
        let settings =
            [o.speed, dt, o.gravity, o.contact_friction, o.rest_speed, o.settle_time, o.min_speed, o.sleep_after];
        let mut key: Vec<u64> = [start.x, start.y, d.x, d.y, distance, scene.friction()]
            .iter()
            .chain(&settings)
            .chain(&[scene.pusher().width, scene.pusher().thickness])
            .map(|v| v.to_bits())
            .collect();
        key.extend([o.solver_iterations as u64, o.stabilization_iterations as u64, members.len() as u64]);
        let mut shapes: Vec<usize> = Vec::new();
        for &(i, awake) in members {
            let (obj, p) = (&scene.objects()[i], scene.pose(i));
            key.extend([
                i as u64 * 2 + awake as u64,
                obj.shape as u64,
                p.x.to_bits(),
                p.y.to_bits(),
                p.theta.to_bits(),
            ]);
            shapes.push(obj.shape);
        }
        shapes.sort_unstable();
        shapes.dedup();
        for k in shapes {
            let v = scene.shapes()[k].vertices();
            key.push(v.len() as u64);
            key.extend(v.iter().flat_map(|q| [q.x.to_bits(), q.y.to_bits()]));
        }
        if let Some(hit) = self.cache.lock().expect("cache").outcomes.get(&key) {
            return hit.clone();
        }
        let poses = Arc::new(self.run(scene, members, push, dt));
        let mut cache = self.cache.lock().expect("cache");
        if cache.words >= CACHE_LIMIT {
            cache.outcomes.clear();
            cache.words = 0;
        }
        let words = key.len() + 3 * poses.len();
        // Another thread may have played the same push meanwhile: count it once.
        if cache.outcomes.insert(key, poses.clone()).is_none() {
            cache.words += words;
        }
        poses
    }
}

/// Where a push's bar sweeps: each object's disc-to-strip distance is measured from it.
struct Strip {
    start: Point,
    d: Vector,
    distance: Real,
    half: Real,
}

impl Strip {
    fn gap(&self, scene: &State, i: usize, at: &Point) -> Real {
        let r = scene.shapes()[scene.objects()[i].shape].bounding_radius();
        (strip_distance(at, &self.start, &self.d, self.distance) - self.half - r).max(0.0)
    }
}

/// Whether an outcome among `members` (the objects within `within` of the strip) stands
/// for the whole scene: every moved object ends too far inside the neighbourhood to touch one
/// left out, and its path (start to end) passes no object left out.
fn self_contained(scene: &State, strip: &Strip, members: &[(usize, bool)], poses: &[Pose], within: Real) -> bool {
    const GAP: Real = 0.005;
    let rmax = scene.bounding_radius();
    let mut inside = vec![false; scene.objects().len()];
    for &(i, _) in members {
        inside[i] = true;
    }
    // The objects left out, centre and bounding radius, found once (not once per moved
    // object: that made this check O(moved x N)).
    let radius: Vec<Real> = scene.shapes().iter().map(|s| s.bounding_radius()).collect();
    let outside: Vec<(Point, Real)> = scene
        .objects()
        .iter()
        .zip(scene.poses())
        .enumerate()
        .filter(|&(j, _)| !inside[j])
        .map(|(_, (q, q_pose))| (q_pose.point(), radius[q.shape]))
        .collect();
    let rout = outside.iter().map(|o| o.1).fold(0.0, Real::max);
    for (&(i, _), p) in members.iter().zip(poses) {
        let (o, o_pose) = (&scene.objects()[i], scene.pose(i));
        if *p == o_pose {
            continue;
        }
        if strip.gap(scene, i, &p.point()) > within - 2.0 * rmax - GAP {
            return false;
        }
        let (a, b) = (o_pose.point(), p.point());
        let ri = radius[o.shape];
        let from_path = |c: &Point| {
            let (ab, ac) = (b - a, c - a);
            let t = if ab.norm_squared() > 0.0 { (ac.dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
            (ac - ab * t).norm()
        };
        // A centre within ri + r + GAP of the path lies in the path's box grown by that
        // much (and a hair, against rounding): the box skips the others unmeasured.
        let grow = ri + rout + GAP + 1e-9;
        let (lo, hi) = (
            Point::new(a.x.min(b.x) - grow, a.y.min(b.y) - grow),
            Point::new(a.x.max(b.x) + grow, a.y.max(b.y) + grow),
        );
        for (c, r) in &outside {
            if c.x >= lo.x && c.x <= hi.x && c.y >= lo.y && c.y <= hi.y && from_path(c) <= ri + r + GAP {
                return false;
            }
        }
    }
    true
}

impl Simulator for Rapier {
    fn push(&self, scene: &State, start: Point, direction: Vector, distance: Real) -> Vec<Pose> {
        let strip =
            Strip { start, d: direction, distance, half: scene.pusher().width.hypot(scene.pusher().thickness) / 2.0 };
        let dist: Vec<Real> = (0..scene.objects().len()).map(|i| strip.gap(scene, i, &scene.pose(i).point())).collect();
        if !dist.iter().any(|&x| x <= self.options.margin) {
            return scene.poses().to_vec();
        }
        // The time step, for the whole scene: two bodies that meet must not pass each
        // other's middle in one step, or their contact resolves the wrong way, through
        // each other. From apart, that takes a step of half their summed thicknesses.
        let thinnest = scene.shapes().iter().map(width).fold(Real::INFINITY, Real::min);
        let meeting = (thinnest.min(scene.pusher().thickness) + thinnest) / 2.0;
        let dt = self.options.dt.min(meeting / self.options.speed);
        let mut radius = (self.options.neighbourhood_radii * scene.bounding_radius()).max(self.options.margin);
        loop {
            let all = dist.iter().all(|&x| x <= radius);
            let members: Vec<(usize, bool)> = (0..dist.len())
                .filter(|&i| all || dist[i] <= radius)
                .map(|i| (i, dist[i] <= self.options.margin))
                .collect();
            let played = self.outcome(scene, &members, &strip, dt);
            if all || self_contained(scene, &strip, &members, &played, radius) {
                let mut poses = scene.poses().to_vec();
                for (&(i, _), p) in members.iter().zip(played.iter()) {
                    poses[i] = *p;
                }
                separate(scene, &mut poses, self.options.separation);
                return poses;
            }
            radius *= 2.0;
        }
    }
}

/// Rigid bodies do not interpenetrate, but rapier's soft contacts leave a chain pressed by
/// an unyielding bar a millimetre or two into each other. Rounds of projection push
/// overlapping pairs apart along their contact normal, the moved object (or both, if both
/// moved) taking the displacement, each pair from the poses already corrected.
fn separate(scene: &State, poses: &mut [Pose], by: Separation) {
    use pushgrasp_core::disc_pairs;
    let moved: Vec<bool> = poses.iter().zip(scene.poses()).map(|(p, o)| p != o).collect();
    if !moved.iter().any(|&m| m) {
        return;
    }
    let shapes: Vec<_> = scene.objects().iter().map(|o| &scene.shapes()[o.shape]).collect();
    let radius: Vec<Real> = shapes.iter().map(|s| s.bounding_radius()).collect();
    let rmax = radius.iter().copied().fold(0.0, Real::max);
    // Only moved objects are ever displaced here, so only they can make the list stale,
    // and every pair of the list has one (looking at them alone changes nothing).
    let moved_idx: Vec<usize> = (0..poses.len()).filter(|&i| moved[i]).collect();
    // Pairs whose discs come within MARGIN, found again only once something has moved
    // MARGIN / 2 since: every pair that can overlap is in the list (as if found anew
    // each round, at a fraction of the cost).
    const MARGIN: Real = 0.005;
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    let mut since: Vec<Pose> = Vec::new();
    // A pair of the list is looked at again only if one of its objects was displaced
    // after the pair was last looked at: otherwise the answer is the same (apart), so
    // skipping it changes nothing, and a pile's far side costs nothing once it is apart.
    let mut clock: u64 = 0;
    let mut displaced_at: Vec<u64> = vec![0; poses.len()];
    let mut checked_at: Vec<Option<u64>> = Vec::new();
    // Each listed pair's separating axes, found when it is first looked at: the turns never
    // change here, so each later look is a dot product per axis (apart.rs).
    let mut axes: Vec<Option<Axes>> = Vec::new();
    // Each object's polygon turned once (the separation only translates), for the quick
    // test that settles most pairs without parry (apart.rs) and the isometries parry needs.
    let mut turns: Vec<Option<Turned>> = (0..poses.len()).map(|_| None).collect();
    let mut scratch = Penetration::default();
    // Each pair is separated from the poses as already corrected (Gauss-Seidel): a few
    // rounds for a loose pile, hundreds for a chain of a hundred objects pressed by the
    // bar; stops once nothing overlaps.
    for _ in 0..ROUNDS {
        let stale = since.is_empty()
            || moved_idx.iter().any(|&i| (poses[i].x - since[i].x).hypot(poses[i].y - since[i].y) > MARGIN / 2.0);
        if stale {
            // A pair within MARGIN has its centres at most 2 rmax + MARGIN apart, so both
            // lie in the moved centres' box grown by that much (and a hair, against
            // rounding): the pairs are found among those objects alone, in ascending
            // order of scene index as if among all.
            let grow = 2.0 * rmax + MARGIN + 1e-9;
            let (mut lo, mut hi) =
                (Point::new(Real::INFINITY, Real::INFINITY), Point::new(Real::NEG_INFINITY, Real::NEG_INFINITY));
            for &i in &moved_idx {
                lo = Point::new(lo.x.min(poses[i].x), lo.y.min(poses[i].y));
                hi = Point::new(hi.x.max(poses[i].x), hi.y.max(poses[i].y));
            }
            let near: Vec<usize> = (0..poses.len())
                .filter(|&k| {
                    let p = &poses[k];
                    p.x >= lo.x - grow && p.x <= hi.x + grow && p.y >= lo.y - grow && p.y <= hi.y + grow
                })
                .collect();
            let discs: Vec<(Point, Real)> = near.iter().map(|&k| (poses[k].point(), radius[k])).collect();
            let fresh: Vec<(usize, usize)> = disc_pairs(&discs, MARGIN)
                .into_iter()
                .map(|(a, b)| (near[a], near[b]))
                .filter(|&(i, j)| moved[i] || moved[j])
                .collect();
            // A pair in both lists (both sorted) keeps when it was last looked at, and its axes.
            let mut k = 0;
            let kept: Vec<Option<usize>> = fresh
                .iter()
                .map(|pair| {
                    while k < pairs.len() && pairs[k] < *pair {
                        k += 1;
                    }
                    (pairs.get(k) == Some(pair)).then_some(k)
                })
                .collect();
            checked_at = kept.iter().map(|k| k.and_then(|k| checked_at[k])).collect();
            axes = kept.iter().map(|k| k.and_then(|k| axes[k].take())).collect();
            pairs = fresh;
            since = poses.to_vec();
            for &k in pairs.iter().flat_map(|(i, j)| [i, j]) {
                turns[k].get_or_insert_with(|| Turned::new(shapes[k], poses[k].theta));
            }
        }
        let mut worst: Real = 0.0;
        for ((&(i, j), checked), axes) in pairs.iter().zip(checked_at.iter_mut()).zip(axes.iter_mut()) {
            if checked.is_some_and(|t| t >= displaced_at[i].max(displaced_at[j])) {
                continue;
            }
            clock += 1;
            *checked = Some(clock);
            let (Some(ti), Some(tj)) = (&turns[i], &turns[j]) else { unreachable!("turned when listed") };
            let axes = axes.get_or_insert_with(|| Axes::new(ti, tj));
            let found = match by {
                Separation::Axes => axes.penetration(&poses[i], &poses[j]).map(|(n, depth)| (n, depth + SPARE)),
                Separation::Parry if axes.apart(&poses[i], &poses[j]) => None,
                Separation::Parry => {
                    let (ii, ij) = (ti.isometry(&poses[i]), tj.isometry(&poses[j]));
                    overlap(&mut scratch, shapes[i], shapes[j], &ii, &ij)
                }
            };
            let Some((n, depth)) = found else {
                continue;
            };
            let (wi, wj) = shares(moved[i], moved[j]);
            worst = worst.max(depth);
            clock += 1;
            for (k, w, sign) in [(i, wi, -1.0), (j, wj, 1.0)] {
                if w > 0.0 {
                    poses[k].x += sign * n.x * depth * w;
                    poses[k].y += sign * n.y * depth * w;
                    displaced_at[k] = clock;
                }
            }
        }
        if worst <= 1e-4 {
            break;
        }
    }
}

/// How to push apart two objects at these poses if they overlap, by parry's contact query:
/// the contact normal (from the first to the second) and the depth to remove (with
/// [`SPARE`]).
fn overlap(
    scratch: &mut Penetration,
    a: &pushgrasp_core::ConvexPolygon,
    b: &pushgrasp_core::ConvexPolygon,
    pa: &Isometry2<Real>,
    pb: &Isometry2<Real>,
) -> Option<(Vector, Real)> {
    let (normal, dist) = scratch.contact(pa, a.parry(), pb, b.parry())?;
    if dist >= 0.0 {
        return None;
    }
    Some((normal.into_inner(), -dist + SPARE))
}

/// What the separation removes beyond an overlap's depth (m), so that the pair ends apart.
const SPARE: Real = 1e-5;

/// Each object's share of a pair's displacement: only moved objects give way, equally if
/// both moved.
fn shares(moved_a: bool, moved_b: bool) -> (Real, Real) {
    match (moved_a, moved_b) {
        (true, true) => (0.5, 0.5),
        (true, false) => (1.0, 0.0),
        _ => (0.0, 1.0),
    }
}

/// Most rounds of the final separation.
const ROUNDS: usize = 500;

#[cfg(test)]
mod tests {
    use super::*;
    use pushgrasp_core::{ConvexPolygon, ObjectDesc, ReachDesc, RegionDesc, SceneDesc, SceneError};

    /// `objects` (one category) with one region, the band `y` of x in [-1, 1], in an
    /// annulus of 0.2-2 m about (0, -0.1).
    fn one_region_scene(objects: Vec<ObjectDesc>, y: [Real; 2]) -> Result<State, SceneError> {
        State::new(&SceneDesc {
            categories: 1,
            objects,
            regions: vec![RegionDesc {
                id: "r0".into(),
                polygon: vec![[-1.0, y[0]], [1.0, y[0]], [1.0, y[1]], [-1.0, y[1]]],
                capacity: vec![100],
            }],
            base: [0.0, -0.1],
            reach: ReachDesc::Annulus([0.2, 2.0]),
            home: None,
            pusher_width: 0.08,
            pusher_thickness: 0.02,
            friction: None,
        })
    }

    /// The separation before pairs were skipped: every pair of the list looked at every
    /// round (`by` parry's query, or the axes found afresh at each look), the list found
    /// again once something moved MARGIN / 2.
    fn separate_every_pair(scene: &State, poses: &mut [Pose], by: Separation) {
        let moved: Vec<bool> = poses.iter().zip(scene.poses()).map(|(p, o)| p != o).collect();
        if !moved.iter().any(|&m| m) {
            return;
        }
        let mut state = scene.clone();
        const MARGIN: Real = 0.005;
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        let mut since: Vec<Pose> = Vec::new();
        let mut scratch = Penetration::default();
        for _ in 0..ROUNDS {
            let stale =
                since.is_empty() || poses.iter().zip(&since).any(|(p, q)| (p.x - q.x).hypot(p.y - q.y) > MARGIN / 2.0);
            if stale {
                state.set_poses(poses);
                pairs = state.near_pairs(MARGIN).into_iter().filter(|&(i, j)| moved[i] || moved[j]).collect();
                since = poses.to_vec();
            }
            let mut worst: Real = 0.0;
            for &(i, j) in &pairs {
                let (sa, sb) = (&scene.shapes()[scene.objects()[i].shape], &scene.shapes()[scene.objects()[j].shape]);
                let (pi, pj) = (poses[i].isometry(), poses[j].isometry());
                let found = match by {
                    Separation::Parry => overlap(&mut scratch, sa, sb, &pi, &pj),
                    Separation::Axes => {
                        let (ti, tj) = (Turned::new(sa, poses[i].theta), Turned::new(sb, poses[j].theta));
                        Axes::new(&ti, &tj).penetration(&poses[i], &poses[j]).map(|(n, d)| (n, d + SPARE))
                    }
                };
                let Some((n, depth)) = found else {
                    continue;
                };
                let (wi, wj) = shares(moved[i], moved[j]);
                worst = worst.max(depth);
                poses[i].x -= n.x * depth * wi;
                poses[i].y -= n.y * depth * wi;
                poses[j].x += n.x * depth * wj;
                poses[j].y += n.y * depth * wj;
            }
            if worst <= 1e-4 {
                break;
            }
        }
    }

    #[test]
    fn separation_skipping_pairs_left_apart_is_the_separation_of_every_pair() {
        use pushgrasp_core::ShapeDesc;
        use rand::{Rng, SeedableRng};
        let hexagon = ShapeDesc::Polygon(
            (0..6)
                .map(|k| (k as Real * std::f64::consts::FRAC_PI_3).sin_cos())
                .map(|(s, c)| [0.025 * c, 0.025 * s])
                .collect(),
        );
        let mut separated = 0;
        for seed in 0..40 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            // Rows of boxes 1 mm apart; some are shoved a few millimetres, as a pressed chain is.
            let (cols, rows) = (rng.gen_range(3..12), rng.gen_range(1..4));
            let objects = (0..cols * rows)
                .map(|k| ObjectDesc {
                    id: format!("o{k}"),
                    category: 0,
                    // Boxes, and on every third seed hexagons, whose contacts are not SAT's.
                    shape: if seed % 3 == 2 { hexagon.clone() } else { ShapeDesc::Box { w: 0.05, h: 0.05 } },
                    pose: [-0.4 + 0.051 * (k % cols) as Real, 0.6 + 0.051 * (k / cols) as Real, 0.0],
                    height: None,
                })
                .collect();
            let scene = one_region_scene(objects, [1.3, 1.7]).expect("valid");
            let mut poses = scene.poses().to_vec();
            // Shoves past MARGIN / 2 make the pair list be found again mid-way.
            let shove = if seed % 2 == 0 { 0.004 } else { 0.012 };
            for p in poses.iter_mut() {
                if rng.gen_bool(0.6) {
                    p.x += rng.gen_range(-shove..shove);
                    p.y += rng.gen_range(-shove..shove);
                    p.theta += rng.gen_range(-0.1..0.1);
                }
            }
            let bits = |v: &[Pose]| {
                v.iter().flat_map(|p| [p.x.to_bits(), p.y.to_bits(), p.theta.to_bits()]).collect::<Vec<_>>()
            };
            let mut answers = Vec::new();
            for by in [Separation::Parry, Separation::Axes] {
                let (mut fast, mut every) = (poses.clone(), poses.clone());
                separate(&scene, &mut fast, by);
                separate_every_pair(&scene, &mut every, by);
                separated += usize::from(fast != poses);
                assert_eq!(bits(&fast), bits(&every), "seed {seed}, {by:?}");
                answers.push(fast);
            }
            // The two measures part the pairs alike, to far below the 0.1 mm they stop at.
            for (p, q) in answers[0].iter().zip(&answers[1]) {
                assert!((p.x - q.x).hypot(p.y - q.y) < 2e-4, "seed {seed}: {p:?} against {q:?}");
            }
        }
        assert!(separated >= 60, "only {separated} of 80 cases had overlaps to separate");
    }

    /// `self_contained` before the box filter: every object left out measured against
    /// every moved object's path.
    fn self_contained_every_object(
        scene: &State,
        strip: &Strip,
        members: &[(usize, bool)],
        poses: &[Pose],
        within: Real,
    ) -> bool {
        const GAP: Real = 0.005;
        let rmax = scene.bounding_radius();
        let mut inside = vec![false; scene.objects().len()];
        for &(i, _) in members {
            inside[i] = true;
        }
        for (&(i, _), p) in members.iter().zip(poses) {
            let (o, o_pose) = (&scene.objects()[i], scene.pose(i));
            if *p == o_pose {
                continue;
            }
            if strip.gap(scene, i, &p.point()) > within - 2.0 * rmax - GAP {
                return false;
            }
            let (a, b) = (o_pose.point(), p.point());
            let ri = scene.shapes()[o.shape].bounding_radius();
            let from_path = |c: &Point| {
                let (ab, ac) = (b - a, c - a);
                let t = if ab.norm_squared() > 0.0 { (ac.dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
                (ac - ab * t).norm()
            };
            for (j, (q, q_pose)) in scene.objects().iter().zip(scene.poses()).enumerate() {
                if !inside[j] && from_path(&q_pose.point()) <= ri + scene.shapes()[q.shape].bounding_radius() + GAP {
                    return false;
                }
            }
        }
        true
    }

    #[test]
    fn self_containment_with_the_box_filter_is_the_check_of_every_object() {
        use pushgrasp_core::ShapeDesc;
        use rand::{Rng, SeedableRng};
        let (mut contained, mut not) = (0, 0);
        // Many seeds make overlapping objects, which State::new refuses: those are skipped.
        for seed in 0..800 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let n = rng.gen_range(2..40);
            // Small and large boxes, so that radii differ between the moved and the left out.
            let objects = (0..n)
                .map(|k| {
                    let w = if rng.gen_bool(0.3) { 0.12 } else { 0.04 };
                    ObjectDesc {
                        id: format!("o{k}"),
                        category: 0,
                        shape: ShapeDesc::Box { w, h: 0.04 },
                        pose: [rng.gen_range(-0.6..0.6), rng.gen_range(0.4..1.2), rng.gen_range(-3.0..3.0)],
                        height: None,
                    }
                })
                .collect();
            let Ok(scene) = one_region_scene(objects, [1.5, 1.8]) else {
                continue;
            };
            let angle: Real = rng.gen_range(-3.0..3.0);
            let strip = Strip {
                start: Point::new(rng.gen_range(-0.3..0.3), rng.gen_range(0.5..0.9)),
                d: Vector::new(angle.cos(), angle.sin()),
                distance: rng.gen_range(0.0..0.5),
                half: 0.05,
            };
            // Members within the radius, as a push takes them; or, on odd seeds, any subset
            // with a radius too wide for the first test to answer, so that the paths decide.
            let radius = if seed % 2 == 0 { rng.gen_range(0.1..0.8) } else { 5.0 };
            let members: Vec<(usize, bool)> = (0..n)
                .filter(|&i| {
                    if seed % 2 == 0 {
                        strip.gap(&scene, i, &scene.pose(i).point()) <= radius
                    } else {
                        rng.gen_bool(0.5)
                    }
                })
                .map(|i| (i, true))
                .collect();
            // Some members moved, by up to 30 cm (or 5 cm on odd seeds, where a wide move
            // would nearly always pass an object left out).
            let far = if seed % 2 == 0 { 0.3 } else { 0.05 };
            let poses: Vec<Pose> = members
                .iter()
                .map(|&(i, _)| {
                    let mut p = scene.pose(i);
                    if rng.gen_bool(if seed % 2 == 0 { 0.5 } else { 0.15 }) {
                        p.x += rng.gen_range(-far..far);
                        p.y += rng.gen_range(-far..far);
                    }
                    p
                })
                .collect();
            let fast = self_contained(&scene, &strip, &members, &poses, radius);
            assert_eq!(fast, self_contained_every_object(&scene, &strip, &members, &poses, radius), "seed {seed}");
            if fast {
                contained += 1;
            } else {
                not += 1;
            }
        }
        assert!(contained >= 40 && not >= 40, "{contained} contained, {not} not: the cases do not test both answers");
    }

    #[test]
    fn rectangles_are_recognised_and_other_polygons_are_not() {
        let r = ConvexPolygon::rectangle(0.06, 0.04).unwrap();
        let (c, angle, hw, hh) = rectangle(r.vertices()).expect("a rectangle");
        assert!(c.coords.norm() < 1e-12);
        let (w, h) = if angle.sin().abs() < 1e-9 { (hw, hh) } else { (hh, hw) };
        assert!((w - 0.03).abs() < 1e-12 && (h - 0.02).abs() < 1e-12, "{hw} {hh} {angle}");
        // A rotated, offset rectangle keeps its centre and extents.
        let pts = [Point::new(1.0, 1.0), Point::new(1.3, 1.4), Point::new(1.22, 1.46), Point::new(0.92, 1.06)];
        let (c, _, hw, hh) = rectangle(&pts).expect("a rotated rectangle");
        assert!((c - Point::new(1.11, 1.23)).norm() < 1e-12);
        assert!((hw - 0.25).abs() < 1e-12 && (hh - 0.05).abs() < 1e-12);
        // A parallelogram, a kite and a triangle are not rectangles.
        let para = [Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(1.5, 1.0), Point::new(0.5, 1.0)];
        assert!(rectangle(&para).is_none());
        let kite = [Point::new(0.0, -1.0), Point::new(1.0, 0.0), Point::new(0.0, 2.0), Point::new(-1.0, 0.0)];
        assert!(rectangle(&kite).is_none());
        assert!(rectangle(&[Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(0.0, 1.0)]).is_none());
    }
}

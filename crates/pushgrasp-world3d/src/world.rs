//! The rapier3d world: table, prisms, the arm's links and tool, suction, and what became of
//! every object.

use crate::options::WorldOptions;
use crate::track::{tool_down, yaw_of, ToolPose, Track};
use nalgebra::{Translation3, UnitQuaternion};
use pushgrasp_core::arm::{Arm, Heights};
use pushgrasp_core::math::{Isometry3r, Point, Point3r, Pose, Real, Vector3r};
use pushgrasp_core::ConvexPolygon;
use pushgrasp_core::State;
use pushgrasp_core::{Reach, Reachability};
use rapier3d_f64::prelude::*;
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// Why a world cannot be built for a scene.
#[derive(Clone, Debug, PartialEq)]
pub enum WorldError {
    /// The arm cannot hold its tool at `robot.home` at `transit_z`.
    Home(String),
}

impl std::fmt::Display for WorldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WorldError::Home(e) => write!(f, "robot.home: the arm's start: {e}"),
        }
    }
}

impl std::error::Error for WorldError {}

/// How an object was lost.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Loss {
    /// It fell off the table (or sank through it).
    OffTable,
    /// Its up axis leans more than `WorldOptions::tip_over` from vertical.
    TippedOver,
    /// Upright on the table but where the end effector cannot act (`Reachability::reach`).
    OutOfReach,
}

impl Loss {
    pub fn name(&self) -> &'static str {
        match self {
            Loss::OffTable => "off the table",
            Loss::TippedOver => "tipped over",
            Loss::OutOfReach => "out of reach",
        }
    }
}

/// One frame of the executed trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Simulated seconds from the run's start.
    pub t: Real,
    /// Every object's `[x, y, z, qx, qy, qz, qw]`: its frame's origin (the reference point
    /// at the object's bottom face) and orientation.
    pub objects: Vec<[Real; 7]>,
    /// The arm's joints (arm scenes).
    pub joints: Option<Vec<Real>>,
    /// The tool tip `[x, y, z, yaw]`.
    pub tool: [Real; 4],
    /// The object on the suction cup.
    pub held: Option<usize>,
}

/// What one step's execution did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepReport {
    /// The object the cup took at the pick, if any.
    pub attached: Option<usize>,
    /// Objects a link touched, or the tool or the object on the cup while not acting
    /// (travelling), this step.
    pub knocked: Vec<usize>,
    /// Simulated seconds of arm motion.
    pub duration: Real,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Owner {
    Object(usize),
    Link,
    Tool,
}

struct Body {
    handle: RigidBodyHandle,
    polygon: ConvexPolygon,
}

struct Link {
    handle: RigidBodyHandle,
    /// The capsule's ends in the link's frame, and its radius.
    a: Point3r,
    b: Point3r,
    radius: Real,
    /// The joint whose rotation moves the link (`None`: the pedestal).
    joint: Option<usize>,
}

/// The table, the objects, and the robot's bodies, stepping in rapier3d.
pub struct World {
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
    options: WorldOptions,
    objects: Vec<Body>,
    /// Each object's height (scene order): [`object_height`].
    height: Vec<Real>,
    links: Vec<Link>,
    tool: RigidBodyHandle,
    bar: ColliderHandle,
    /// The bar's width and thickness.
    pusher: (Real, Real),
    owner: HashMap<ColliderHandle, Owner>,
    arm: Option<Arm>,
    heights: Heights,
    reach: Reach,
    joints: Option<Vec<Real>>,
    tool_pose: ToolPose,
    held: Option<(usize, Isometry3r)>,
    table: (Point, Point),
    time: Real,
    steps: u64,
    frame_stride: u64,
    knocked: BTreeSet<usize>,
    /// What first knocked each knocked object: a link (true) or the travelling tool or load.
    knocked_by_link: BTreeMap<usize, bool>,
    frames: Option<Vec<Frame>>,
    clock: fn() -> Real,
}

/// Wall seconds since the first call (the default clock of [`World::set_clock`]).
fn wall_clock() -> Real {
    static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    START.get_or_init(std::time::Instant::now).elapsed().as_secs_f64()
}

/// A rectangle's centre, angle and half sides, if the polygon is one.
fn rectangle(v: &[Point]) -> Option<(Point, Real, Real, Real)> {
    if v.len() != 4 {
        return None;
    }
    let e: Vec<_> = (0..4).map(|k| v[(k + 1) % 4] - v[k]).collect();
    let square = (0..4).all(|k| e[k].dot(&e[(k + 1) % 4]).abs() <= 1e-9 * e[k].norm() * e[(k + 1) % 4].norm());
    if !square {
        return None;
    }
    let c = nalgebra::center(&v[0], &v[2]);
    Some((c, e[0].y.atan2(e[0].x), e[0].norm() / 2.0, e[1].norm() / 2.0))
}

/// Object `i`'s height in the world: `WorldOptions::height` if set, else the scene's
/// (`objects[i].height`, `State::height`). The one place that reads it.
pub fn object_height(scene: &State, options: &WorldOptions, i: usize) -> Real {
    options.height.unwrap_or_else(|| scene.height(i))
}

/// The largest of `heights` (0 when there are none).
fn tallest_of(heights: &[Real]) -> Real {
    heights.iter().copied().fold(0.0, Real::max)
}

/// Each link's pose for joints `q` (the frame after joint `k`'s rotation), in the table frame.
fn link_frames(arm: &Arm, q: &[Real]) -> Vec<Isometry3r> {
    let mut t = arm.base;
    arm.chain
        .joints
        .iter()
        .zip(q)
        .map(|(j, &v)| {
            t = t * j.origin * UnitQuaternion::from_axis_angle(&j.axis, v);
            t
        })
        .collect()
}

impl World {
    /// The world of `scene` as given: objects at rest on the table, the arm (or floating
    /// end effector) with its tool at `robot.home` at `transit_z`.
    pub fn new(scene: &State, options: &WorldOptions) -> Result<World, WorldError> {
        let params = IntegrationParameters {
            dt: options.dt,
            num_solver_iterations: std::num::NonZeroUsize::new(options.solver_iterations.max(1)).expect("at least one"),
            ..IntegrationParameters::default()
        };
        let height: Vec<Real> = (0..scene.objects().len()).map(|i| object_height(scene, options, i)).collect();
        let (arm, heights, joints) = match scene.reach().arm() {
            Some(a) => {
                let q = pushgrasp_core::arm::motion::home_joints(a, &scene.home())
                    .map_err(|e| WorldError::Home(e.to_string()))?;
                (Some(a.arm.clone()), a.heights, Some(q))
            }
            // The floating tool pushes at the scene's push height (below every object's
            // top) and travels 1 cm above the tallest.
            None => {
                let d = Heights::default();
                let transit = d.transit.max(tallest_of(&height) + pushgrasp_core::arm::motion::CLEARANCE);
                (None, Heights { push: scene.push_z(), transit, ..d }, None)
            }
        };
        let tool_pose = match (&arm, &joints) {
            (Some(a), Some(q)) => {
                let tip = a.tip(q);
                Isometry3r::from_parts(Translation3::from(tip.point.coords), tip.rotation)
            }
            _ => tool_down(Point3r::new(scene.home().x, scene.home().y, heights.transit), 0.0),
        };
        let mut w = World {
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
            options: options.clone(),
            objects: Vec::new(),
            height,
            links: Vec::new(),
            tool: RigidBodyHandle::invalid(),
            bar: ColliderHandle::invalid(),
            pusher: (scene.pusher().width, scene.pusher().thickness),
            owner: HashMap::new(),
            arm,
            heights,
            reach: scene.reach().clone(),
            joints,
            tool_pose,
            held: None,
            table: (Point::origin(), Point::origin()),
            time: 0.0,
            steps: 0,
            frame_stride: ((options.frame_every / options.dt).round() as u64).max(1),
            knocked: BTreeSet::new(),
            knocked_by_link: BTreeMap::new(),
            frames: None,
            clock: wall_clock,
        };
        w.add_table(scene);
        w.add_objects(scene);
        w.add_robot();
        Ok(w)
    }

    /// The table: a slab whose top is z = 0 over everything the scene has (reach, regions,
    /// objects) and 25 cm more; an object beyond its edge falls.
    fn add_table(&mut self, scene: &State) {
        let (mut lo, mut hi) = scene.reach().bounds();
        let mut grow = |p: &Point| {
            lo = Point::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = Point::new(hi.x.max(p.x), hi.y.max(p.y));
        };
        for r in scene.regions() {
            r.polygon.vertices().iter().for_each(&mut grow);
        }
        for i in 0..scene.objects().len() {
            scene.placed(i).vertices().iter().for_each(&mut grow);
        }
        let m = 0.25;
        let (lo, hi) = (Point::new(lo.x - m, lo.y - m), Point::new(hi.x + m, hi.y + m));
        self.table = (lo, hi);
        let c = nalgebra::center(&lo, &hi);
        let body = self.bodies.insert(RigidBodyBuilder::fixed().translation(vector![c.x, c.y, -0.05]));
        // rapier combines two colliders' friction by the stronger rule of the two:
        // objects' "average" with each other gives contact_friction, the table's
        // "multiply" with an object's gives the scene's friction exactly.
        let mu = scene.friction() / self.options.contact_friction.max(1e-12);
        let col = ColliderBuilder::cuboid((hi.x - lo.x) / 2.0, (hi.y - lo.y) / 2.0, 0.05)
            .friction(mu)
            .friction_combine_rule(CoefficientCombineRule::Multiply);
        self.colliders.insert_with_parent(col, body, &mut self.bodies);
    }

    /// The objects: prisms of their polygons, `height` tall, standing on the table.
    fn add_objects(&mut self, scene: &State) {
        for (i, (o, pose)) in scene.objects().iter().zip(scene.poses()).enumerate() {
            let h = self.height[i];
            let polygon = scene.shapes()[o.shape].clone();
            let v = polygon.vertices();
            let col = match rectangle(v) {
                Some((c, angle, hw, hh)) => ColliderBuilder::cuboid(hw, hh, h / 2.0).position(Isometry3r::from_parts(
                    Translation3::new(c.x, c.y, h / 2.0),
                    UnitQuaternion::from_axis_angle(&Vector3r::z_axis(), angle),
                )),
                None => {
                    let pts: Vec<Point3r> =
                        v.iter().flat_map(|p| [Point3r::new(p.x, p.y, 0.0), Point3r::new(p.x, p.y, h)]).collect();
                    ColliderBuilder::convex_hull(&pts).expect("a valid polygon's prism is a convex hull")
                }
            };
            let col = col
                .density(self.options.density)
                .friction(self.options.contact_friction)
                .friction_combine_rule(CoefficientCombineRule::Average);
            let body = self.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .position(Isometry3r::from_parts(
                        Translation3::new(pose.x, pose.y, 0.0),
                        UnitQuaternion::from_axis_angle(&Vector3r::z_axis(), pose.theta),
                    ))
                    .can_sleep(true),
            );
            // A body still for 0.3 s sleeps until touched (rapier's default waits 2 s):
            // objects at rest cost nothing between actions.
            self.bodies[body].activation_mut().time_until_sleep = 0.3;
            let c = self.colliders.insert_with_parent(col, body, &mut self.bodies);
            self.owner.insert(c, Owner::Object(i));
            self.objects.push(Body { handle: body, polygon });
        }
    }

    /// The arm's links (capsules between consecutive joint frames, kinematic), and the tool
    /// (shaft and bar) on a kinematic body at the tip.
    fn add_robot(&mut self) {
        let radius = |k: usize| {
            let r = &self.options.link_radii;
            r.get(k).or(r.last()).copied().unwrap_or(0.04)
        };
        if let (Some(arm), Some(q)) = (self.arm.clone(), self.joints.clone()) {
            let chain = &arm.chain;
            // The pedestal, from the table (its lower cap above it) to the first joint.
            let top = Point3r::from(chain.joints[0].origin.translation.vector);
            let r0 = radius(0);
            let bottom = Point3r::new(top.x, top.y, (r0 - arm.base.translation.vector.z).min(top.z));
            let mut segs = vec![(None, arm.base, bottom, top, r0)];
            let frames = link_frames(&arm, &q);
            for (k, f) in frames.iter().enumerate() {
                let next = match chain.joints.get(k + 1) {
                    Some(j) => j.origin.translation.vector,
                    None => chain.flange.translation.vector,
                };
                if next.norm() > 1e-6 {
                    segs.push((Some(k), *f, Point3r::origin(), Point3r::from(next), radius(k + 1)));
                }
            }
            for (joint, pose, a, b, r) in segs {
                let body = match joint {
                    None => RigidBodyBuilder::fixed(),
                    Some(_) => RigidBodyBuilder::kinematic_position_based(),
                };
                let handle = self.bodies.insert(body.position(pose));
                let col = ColliderBuilder::capsule_from_endpoints(a, b, r)
                    .friction(self.options.contact_friction)
                    .active_collision_types(ActiveCollisionTypes::default() | ActiveCollisionTypes::KINEMATIC_FIXED);
                let c = self.colliders.insert_with_parent(col, handle, &mut self.bodies);
                self.owner.insert(c, Owner::Link);
                self.links.push(Link { handle, a, b, radius: r, joint });
            }
        }
        let tool_len = self.arm.as_ref().map_or(0.3, |a| a.tool);
        let tool = self.bodies.insert(RigidBodyBuilder::kinematic_position_based().position(self.tool_pose));
        // The tool frame's z axis points from the flange to the tip: down the tool.
        let (bh, sr) = (self.options.bar_height, self.options.shaft_radius);
        if tool_len > bh + 2.0 * sr {
            let shaft = ColliderBuilder::capsule_from_endpoints(
                Point3r::new(0.0, 0.0, -(bh + sr)),
                Point3r::new(0.0, 0.0, -tool_len),
                sr,
            )
            .friction(self.options.contact_friction);
            let c = self.colliders.insert_with_parent(shaft, tool, &mut self.bodies);
            self.owner.insert(c, Owner::Tool);
        }
        let (w, th) = self.pusher;
        let bar = ColliderBuilder::cuboid(w / 2.0, th / 2.0, bh / 2.0)
            .translation(vector![0.0, 0.0, -bh / 2.0])
            .friction(self.options.contact_friction)
            .enabled(false);
        self.bar = self.colliders.insert_with_parent(bar, tool, &mut self.bodies);
        self.owner.insert(self.bar, Owner::Tool);
        self.tool = tool;
    }
}

impl World {
    /// Keeps a [`Frame`] every `WorldOptions::frame_every` simulated seconds (from now), or stops.
    pub fn record_frames(&mut self, on: bool) {
        self.frames = if on { Some(self.frames.take().unwrap_or_default()) } else { None };
        if on && self.steps == 0 {
            let f = self.frame();
            if let Some(frames) = self.frames.as_mut() {
                frames.push(f);
            }
        }
    }

    /// The frames kept so far.
    pub fn take_frames(&mut self) -> Vec<Frame> {
        self.frames.as_mut().map(std::mem::take).unwrap_or_default()
    }

    /// The clock that times the world's work (`Summary::world_seconds`): wall time unless
    /// set (a benchmark on a shared machine may pass the thread's CPU time).
    pub fn set_clock(&mut self, clock: fn() -> Real) {
        self.clock = clock;
    }

    /// Seconds by the world's clock.
    pub fn clock(&self) -> Real {
        (self.clock)()
    }

    /// Simulated seconds since the world was built.
    pub fn time(&self) -> Real {
        self.time
    }

    /// The arm's joints now (arm scenes).
    pub fn joints(&self) -> Option<&[Real]> {
        self.joints.as_deref()
    }

    /// The tool's pose now.
    pub fn tool_pose(&self) -> ToolPose {
        self.tool_pose
    }

    /// Where the end effector is on the table: the tool tip, seen from above.
    pub fn ee(&self) -> Point {
        let t = self.tool_pose.translation.vector;
        Point::new(t.x, t.y)
    }

    /// The tool tip's heights: an arm's, or the floating end effector's (pushing at
    /// `Scene::push_z`, travelling at 0.12 m or 1 cm above the tallest top).
    pub fn heights(&self) -> Heights {
        self.heights
    }

    /// Object `i`'s height.
    pub fn object_height(&self, i: usize) -> Real {
        self.height[i]
    }

    /// The tallest object's height (0 without objects).
    pub fn tallest(&self) -> Real {
        tallest_of(&self.height)
    }

    /// The arm, for an arm scene.
    pub fn arm(&self) -> Option<&Arm> {
        self.arm.as_ref()
    }

    /// Object `i`'s frame: the origin at its reference point on its bottom face.
    pub fn object_pose3(&self, i: usize) -> Isometry3r {
        *self.bodies[self.objects[i].handle].position()
    }

    /// Every object's planar pose `[x, y, theta]` as a camera above the table sees it: the
    /// frame's origin and the angle of its x axis.
    pub fn poses(&self) -> Vec<Pose> {
        (0..self.objects.len())
            .map(|i| {
                let p = self.object_pose3(i);
                let x = p.rotation * Vector3r::x();
                let t = p.translation.vector;
                Pose::new(t.x, t.y, pushgrasp_core::arm::reachability::wrap_angle(x.y.atan2(x.x)))
            })
            .collect()
    }

    /// How far object `i`'s up axis leans from vertical (rad).
    pub fn tilt(&self, i: usize) -> Real {
        let up = self.object_pose3(i).rotation * Vector3r::z();
        up.z.clamp(-1.0, 1.0).acos()
    }

    /// Every lost object (scene order) and how: off the table, tipped over, or out of reach.
    pub fn losses(&self) -> Vec<(usize, Loss)> {
        let (lo, hi) = self.table;
        let mut out = Vec::new();
        for i in 0..self.objects.len() {
            if self.held.is_some_and(|h| h.0 == i) {
                continue;
            }
            let t = self.object_pose3(i).translation.vector;
            let on = t.z > -0.01 && t.x >= lo.x && t.x <= hi.x && t.y >= lo.y && t.y <= hi.y;
            let loss = if !on {
                Some(Loss::OffTable)
            } else if self.tilt(i) > self.options.tip_over {
                Some(Loss::TippedOver)
            } else if !self.reach.reach(&Point::new(t.x, t.y)) {
                Some(Loss::OutOfReach)
            } else {
                None
            };
            out.extend(loss.map(|l| (i, l)));
        }
        out
    }

    /// Objects a link touched, or the tool outside its acting, so far (scene order).
    pub fn knocked(&self) -> &BTreeSet<usize> {
        &self.knocked
    }

    /// Whether a link (rather than the travelling tool or what it carried) first knocked
    /// object `i`.
    pub fn knocked_by_link(&self, i: usize) -> bool {
        self.knocked_by_link.get(&i).copied().unwrap_or(false)
    }

    /// The arm's link capsules for joints `q` in the table frame: ends, radius, and
    /// whether it is the pedestal (which stands on the table).
    pub fn link_capsules(&self, q: &[Real]) -> Vec<(Point3r, Point3r, Real, bool)> {
        let Some(arm) = &self.arm else { return Vec::new() };
        let frames = link_frames(arm, q);
        self.links
            .iter()
            .map(|l| {
                let f = l.joint.map_or(arm.base, |k| frames[k]);
                (f * l.a, f * l.b, l.radius, l.joint.is_none())
            })
            .collect()
    }

    /// Puts the arm at joints `q` at once (no motion, no time): where a plan's first step
    /// starts, if not at home.
    pub fn set_joints(&mut self, q: &[Real]) {
        let Some(arm) = &self.arm else { return };
        let tip = arm.tip(q);
        let tool = Isometry3r::from_parts(Translation3::from(tip.point.coords), tip.rotation);
        self.place_robot(Some(q), &tool, true);
    }

    /// Moves the links and the tool (and what the cup holds) to `q` and `tool`: as the
    /// kinematic bodies' next poses, or, with `teleport`, at once.
    fn place_robot(&mut self, q: Option<&[Real]>, tool: &ToolPose, teleport: bool) {
        let set = |b: &mut RigidBody, p: Isometry3r| {
            if teleport {
                b.set_position(p, true);
            }
            b.set_next_kinematic_position(p);
        };
        if let (Some(arm), Some(q)) = (&self.arm, q) {
            let frames = link_frames(arm, q);
            for l in &self.links {
                if let Some(k) = l.joint {
                    set(&mut self.bodies[l.handle], frames[k]);
                }
            }
            self.joints = Some(q.to_vec());
        }
        set(&mut self.bodies[self.tool], *tool);
        if let Some((i, rel)) = self.held {
            set(&mut self.bodies[self.objects[i].handle], tool * rel);
        }
        self.tool_pose = *tool;
    }

    /// One physics step, the knock check (`acting`: the tool acts now) and the log.
    fn step(&mut self, acting: bool) {
        self.pipeline.step(
            &vector![0.0, 0.0, -self.options.gravity],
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
        self.steps += 1;
        self.time = self.steps as Real * self.options.dt;
        self.check_contacts(acting);
        if self.steps % self.frame_stride == 0 && self.frames.is_some() {
            let f = self.frame();
            if let Some(frames) = self.frames.as_mut() {
                frames.push(f);
            }
        }
    }

    /// Objects touching a link are knocked; so are objects touching the tool, or the
    /// object on the cup, while the tool is not acting (travelling).
    fn check_contacts(&mut self, acting: bool) {
        let held = self.held.map(|h| h.0);
        let mut touched: Vec<(usize, Owner)> = Vec::new();
        for pair in self.narrow.contact_pairs() {
            if !pair.has_any_active_contact {
                continue;
            }
            let (a, b) = (self.owner.get(&pair.collider1), self.owner.get(&pair.collider2));
            match (a, b) {
                (Some(Owner::Object(i)), Some(o @ (Owner::Link | Owner::Tool)))
                | (Some(o @ (Owner::Link | Owner::Tool)), Some(Owner::Object(i))) => touched.push((*i, *o)),
                // What the cup carries sweeps like the tool.
                (Some(Owner::Object(i)), Some(Owner::Object(j))) if held == Some(*i) => touched.push((*j, Owner::Tool)),
                (Some(Owner::Object(j)), Some(Owner::Object(i))) if held == Some(*i) => touched.push((*j, Owner::Tool)),
                _ => {}
            }
        }
        for (i, o) in touched {
            if o == Owner::Link || !acting {
                self.knocked.insert(i);
                self.knocked_by_link.entry(i).or_insert(o == Owner::Link);
            }
        }
    }

    fn frame(&self) -> Frame {
        let objects = (0..self.objects.len())
            .map(|i| {
                let p = self.object_pose3(i);
                let (t, q) = (p.translation.vector, p.rotation.coords);
                [t.x, t.y, t.z, q.x, q.y, q.z, q.w]
            })
            .collect();
        let t = self.tool_pose.translation.vector;
        Frame {
            t: self.time,
            objects,
            joints: self.joints.clone(),
            tool: [t.x, t.y, t.z, yaw_of(&self.tool_pose)],
            held: self.held.map(|h| h.0),
        }
    }

    /// The object whose top is under the tool tip, within the cup's reach: footprint
    /// containing the tip, top within `suction_reach` of it, upright; the nearest top.
    fn under_the_cup(&self) -> Option<usize> {
        let tip = Point3r::from(self.tool_pose.translation.vector);
        (0..self.objects.len())
            .filter(|&i| self.tilt(i) <= self.options.tip_over)
            .filter_map(|i| {
                let p = self.object_pose3(i);
                let local = p.inverse() * tip;
                let gap = (local.z - self.height[i]).abs();
                let inside = self.objects[i].polygon.contains(&Point::new(local.x, local.y), 1e-3);
                (inside && gap <= self.options.suction_reach).then_some((i, gap))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|x| x.0)
    }

    /// Executes one step's track: the kinematic bodies follow it at every physics step,
    /// the cup takes what is under it at the pick and lets it go at the place, the bar is
    /// in the world during a push; then the arm rests until the objects are still.
    pub fn execute(&mut self, track: &Track) -> StepReport {
        let before = self.knocked.clone();
        let d = track.duration();
        let dt = self.options.dt;
        let n = (d / dt).ceil() as usize;
        self.colliders[self.bar].set_enabled(track.pushes);
        let mut attached = None;
        for k in 1..=n {
            let (t0, t) = ((k - 1) as Real * dt, (k as Real * dt).min(d));
            let q = track.joints_at(t);
            self.place_robot(q.as_deref(), &track.tool_at(t), false);
            self.step(track.acting_at(t));
            if track.pick.is_some_and(|p| p > t0 && p <= t) && self.held.is_none() {
                attached = self.attach();
            }
            if track.place.is_some_and(|p| p > t0 && p <= t) {
                self.release();
            }
        }
        // A path that never came to its place lets go where it ends.
        self.release();
        self.settle();
        self.colliders[self.bar].set_enabled(false);
        StepReport { attached, knocked: self.knocked.difference(&before).copied().collect(), duration: d }
    }

    fn attach(&mut self) -> Option<usize> {
        let i = self.under_the_cup()?;
        let b = &mut self.bodies[self.objects[i].handle];
        let rel = self.tool_pose.inverse() * b.position();
        b.set_body_type(RigidBodyType::KinematicPositionBased, true);
        self.held = Some((i, rel));
        Some(i)
    }

    fn release(&mut self) {
        if let Some((i, _)) = self.held.take() {
            let b = &mut self.bodies[self.objects[i].handle];
            b.set_body_type(RigidBodyType::Dynamic, true);
            b.set_linvel(Vector3r::zeros(), true);
            b.set_angvel(Vector3r::zeros(), true);
        }
    }

    /// Steps with the arm at rest until every awake object is still (or `settle_time`).
    fn settle(&mut self) {
        let q = self.joints.clone();
        let tool = self.tool_pose;
        let n = (self.options.settle_time / self.options.dt).ceil() as usize;
        for k in 0..n {
            self.place_robot(q.as_deref(), &tool, false);
            self.step(true);
            let still = self.objects.iter().all(|o| {
                let b = &self.bodies[o.handle];
                b.is_sleeping() || (b.linvel().norm() < 1e-3 && b.angvel().norm() < 2e-2)
            });
            if still && k >= 2 {
                break;
            }
        }
    }

    /// Objects by how far each moved from `before` (m), for reports.
    pub fn displacement(&self, before: &[Pose]) -> BTreeMap<usize, Real> {
        self.poses().iter().zip(before).enumerate().map(|(i, (a, b))| (i, (a.point() - b.point()).norm())).collect()
    }
}

//! pushgrasp-world3d: a rapier3d world that executes plans (issue 12; FORMATS.md `run`).
//! No file I/O, no JSON: the command (`pushgrasp run`, `bench execute`) lives in `src/`.
//!
//! - **Table**: a fixed slab, its top at z = 0, over the reach, the regions and the
//!   objects with 25 cm to spare; an object beyond it falls and is lost.
//! - **Objects**: dynamic prisms of their polygons (a cuboid for a rectangle, else the
//!   prism's convex hull), each as tall as its own height (`objects[].height`,
//!   `State::height`, through `world::object_height`); the cup takes an object at its
//!   own top, density 1000 kg/m^3, gravity. The
//!   table's Coulomb friction is the scene's `friction`; between objects, and between
//!   objects and the arm, the 2D prediction's 0.3 (rapier's combine rules give both exactly:
//!   see `World::new`).
//! - **Arm** (arm scenes): one capsule per link, between consecutive joint frames of the
//!   chain's forward kinematics (links of zero length have none), radii 8 cm (the pedestal,
//!   base to joint 1, a fixed body), then 7, 6, 5, 4 and 3.5 cm for the links after joints
//!   1..6 (`WorldOptions::link_radii`; the TX90's link after joint 3 and after joint 6 have
//!   zero length). **Kinematic links, not a PID multibody**: the links are position-
//!   following kinematic bodies set at every physics step to the forward kinematics of the
//!   step's `joints` waypoints, interpolated linearly in time. The plan's paths are already
//!   within the joint speed limits and smooth (trapezoidal timing), so a PID-driven
//!   multibody would add tracking error and tuning (per-joint gains against the links'
//!   inertia, a stiff 6-link chain at a 120 Hz step) without changing what the issue asks of
//!   the world: whether the motion sweeps objects, and what the cup and bar do. Kinematic
//!   links are exact, stable at any step and cheap; the departure from the paper's PID TX90
//!   is that the arm never lags its path.
//! - **Tool**: a kinematic body at the tool tip (the flange's orientation): a shaft capsule
//!   (1 cm radius) from the flange down to 3 cm above the tip, and the bar, a box of the
//!   scene's pusher width x thickness and 3 cm tall (`bar_height`), its lower edge at the
//!   tip, its length along the flange's x axis (the tool's yaw, as the arm module turns it
//!   across the push). Departure: the bar is in the world only during a push; the tip at
//!   `grasp_z` is exactly at the objects' tops, so a bar present at a pick would graze the
//!   neighbours' tops.
//! - **Suction**: at a grasp's pick instant (found by forward kinematics: the waypoint
//!   nearest the action's `from` at `grasp_z`, within 2 mm) the cup takes the object whose
//!   footprint holds the tip and whose top is within 5 mm of it; it turns kinematic and
//!   rides rigidly with the tool; at the place instant (the next waypoint nearest `to`) it
//!   is dynamic again, at rest. A pick over nothing takes nothing (the summary counts it).
//! - **Floating end effector** (annulus scenes): the same tool without links, on straight
//!   lines: travel at `transit_z`, vertical moves, the push, at `MotionOptions`' speeds
//!   (each segment at least its `ramp`), heights 5, 2 and 12 cm.
//! - **Lost and knocked**: an object off the table, tipped over (up axis beyond 0.2 rad),
//!   or out of reach (`Reachability::reach`) is lost; one touched by a link (any time), or
//!   by the tool or the object on the cup while the tool is not acting (acting: within
//!   3 mm, seen from above, of the grasp's pick or place or of the push's line), is knocked.
//! - After every step the arm rests until the objects are still (at most 0.5 s); frames of
//!   every object's pose and the joints are kept every 0.05 s when asked.
//! - Deterministic: the same scene and actions give the same frames, bit for bit (rapier is
//!   deterministic for the same inserts and steps on one build).
pub mod execution;
pub mod options;
pub mod track;
pub mod world;

pub use execution::{
    closed_loop, closed_loop_until, closed_loop_watched, open_loop, open_loop_until, open_loop_watched, Ending,
    PushRecord, Summary,
};

/// The planner's reach margin (`PlanOptions::reach_margin`, m) for a closed loop in this
/// world, unless the caller sets one: a push's 3D outcome differs from its 2D prediction
/// by more than in the planner's own physics (26 mm at the 90th percentile of moved
/// objects, docs/results/execute.md), and with the planner's 2 cm one push of the 24 loops
/// of `bench execute` moved a cube out of reach; with 6 cm every loop sorted.
pub const CLOSED_LOOP_REACH_MARGIN: f64 = 0.06;
/// And the part that grows with a push (`PlanOptions::reach_margin_per_metre`: metres per
/// metre of the push) for a closed loop in this world: long pushes through piles carry
/// objects further in 3D than predicted, the more the longer the push (5 cm cubes: up to
/// 0.18 m at 0.39 m, 0.34 m at 0.83 m); a UR10 loop lost two 5 cm cubes out of reach,
/// 17-19 cm beyond their prediction, after a 0.61 m push through 20 cubes (regions then
/// reached the reach's edge). It was 10 of the object's bounding radii a metre (0.35 m a
/// metre for 5 cm cubes, 0.14 m for 2 cm ones); with the apron `gen --arm` now leaves beyond
/// the regions, 0.175 m a metre for every size: UR10 5 cm loops (N = 50-200) sorted faster
/// than at 0.35 on 8 of 10; TX90 2 cm N = 200 loops faster than at 0.07 on 4 of 5 (as fast
/// on one), and against 0.14 faster on 2, as fast on 1, slower on 2; nothing lost. With no
/// growth a labelled UR10 N = 100 loop lost a cube on its first push
/// (docs/results/large3d.md).
pub const CLOSED_LOOP_REACH_MARGIN_PER_METRE: f64 = 0.175;
pub use options::WorldOptions;
pub use track::Track;
pub use world::{Frame, Loss, StepReport, World, WorldError};

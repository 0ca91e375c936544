//! pushgrasp-core: the planner of "Decision Making in Joint Push-Grasp Action Space for
//! Large-Scale Object Sorting" (Pan and Hauser). Geometry, the scene, the cost J, the
//! low-level grasp and push planners and the planning loop. No file I/O, no command line,
//! no JSON (`pushgrasp-json` reads and writes the formats; `pushgrasp-physics` is a
//! [`Simulator`]).
//!
//! # The front door
//!
//! Everything a caller needs is re-exported here; units are metres and radians throughout,
//! the table seen from above.
//!
//! - **A scene.** [`SceneDesc`] is a scene as written (objects with a category, a
//!   [`ShapeDesc`] and a pose `[x, y, theta]`; target regions with a convex polygon and a
//!   capacity per category; the robot's [`ReachDesc`], an annulus or an [`ArmDesc`]);
//!   [`State::new`] validates it (a [`SceneError`] names the field) into a [`State`]: the
//!   validated [`Scene`], fixed and shared by every state of it (objects, regions, robot,
//!   pusher), and the objects' [`Pose`]s. The planners take states; a variable named
//!   `scene` in this crate usually holds one. [`generate()`] makes seeded
//!   scenes like the paper's experiments from [`GenParams`].
//! - **Planning.** [`plan()`] plans and executes from the scene's state until sorted, stuck
//!   or out of actions, and returns a [`Plan`] (its [`Step`]s, each an [`Action`] and the
//!   state it left, and a [`Status`]). [`decide`] answers one decision (its [`Outcome`], or
//!   [`NoAction`] saying why none); a [`Session`] answers a closed loop's decisions warm
//!   ([`Session::decide`], or [`Session::answer`] with an arm's joint path), as the `next`
//!   and `serve` commands do. [`PlanOptions`]
//!   holds every setting, its `Default` the command line's: the horizon H (1, the greedy
//!   step), [`Branching`], J_rate by transit or time ([`RateBy`]), the grasp and push
//!   planners' [`GraspOptions`] and [`PushOptions`].
//! - **Physics.** Pushes are played by a [`Simulator`]; [`KinematicModel`] plays them by the
//!   paper's kinematic push model (for tests and running without an engine).
//! - **The paper's low-level planners**, for research use: the cost J ([`Cost::of`],
//!   [`cost()`]), the exact greedy grasp planner G and G_j ([`plan_grasps`]) and the push
//!   planner P and P_j ([`plan_pushes`]).
//!
//! Two modules stay public as APIs of their own: [`math`] (the planar and 3D math types,
//! nalgebra aliases) and [`arm`] (the arm: its chain, inverse kinematics, reachability
//! maps and joint paths, which the 3D world, the plan writer and the pictures use). Every
//! other module is private; what it offers callers is re-exported here (rustdoc lists
//! the items by kind below).
//!
//! # Five minutes
//!
//! The core reads no files (`pushgrasp-json` does): describe a scene, here one generated
//! like the paper's experiments, validate it, plan, and read the actions:
//!
//! ```
//! use pushgrasp_core::{generate, plan, Action, GenParams, KinematicModel, PlanOptions, State};
//!
//! let desc = generate(&GenParams { n: 8, seed: 1, ..GenParams::default() })?;
//! let state = State::new(&desc)?;
//! let opts = PlanOptions { record_time: false, ..PlanOptions::default() };
//! let plan = plan(&state, &opts, &KinematicModel);
//! for (k, step) in plan.steps.iter().enumerate() {
//!     match &step.action {
//!         Action::Grasp { object, to, .. } => {
//!             println!("{k}: grasp {} to ({:.3}, {:.3})", state.objects()[*object].id, to.x, to.y)
//!         }
//!         Action::Push { start, direction, distance } => {
//!             println!("{k}: push from ({:.3}, {:.3}) along {direction:?} by {distance:.3} m", start.x, start.y)
//!         }
//!     }
//!     println!("   J = {:.4} m", step.cost_after);
//! }
//! assert!(plan.solved());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! A closed loop, where a camera reports the poses after each action, keeps one
//! [`Session`] and calls [`Session::update`] then [`Session::decide`] per decision.
//!
//! # A scene by hand
//!
//! One box to put into one region, reached by an annulus about the origin:
//!
//! ```
//! use pushgrasp_core::{plan, KinematicModel, ObjectDesc, PlanOptions, ReachDesc, RegionDesc};
//! use pushgrasp_core::{State, SceneDesc, ShapeDesc};
//!
//! let state = State::new(&SceneDesc {
//!     categories: 1,
//!     objects: vec![ObjectDesc {
//!         id: "box".into(),
//!         category: 0,
//!         shape: ShapeDesc::Box { w: 0.05, h: 0.05 },
//!         pose: [0.3, 0.5, 0.0],
//!         height: None,
//!     }],
//!     regions: vec![RegionDesc {
//!         id: "bin".into(),
//!         polygon: vec![[0.5, 0.5], [0.8, 0.5], [0.8, 0.8], [0.5, 0.8]],
//!         capacity: vec![1],
//!     }],
//!     base: [0.0, 0.0],
//!     reach: ReachDesc::Annulus([0.2, 1.5]),
//!     home: None,
//!     pusher_width: 0.08,
//!     pusher_thickness: 0.02,
//!     friction: None,
//! })?;
//! let plan = plan(&state, &PlanOptions::default(), &KinematicModel);
//! assert!(plan.solved());
//! assert_eq!(plan.final_cost(), 0.0);
//! # Ok::<(), pushgrasp_core::SceneError>(())
//! ```
#![deny(missing_docs)]

mod action;
pub mod arm;
mod arm_site;
mod cost;
mod dependency;
mod direct_push;
mod duration;
mod feedback;
mod generate;
mod grasp;
mod horizon;
pub mod math;
mod motion_rank;
mod obstacles;
mod options;
mod outcome;
mod palette;
mod placement;
mod plan;
mod planner;
mod polygon;
mod push;
mod rating;
mod reach;
mod rearrange;
mod rearrangement;
mod repack_memo;
mod scene;
mod scene_cache;
mod separate;
mod session;
mod simulate;
mod stragglers;
mod tipping;
mod transport;

// A scene: as written, validated, and its parts.
pub use math::{Isometry, Point, Pose, Real, Vector};
pub use polygon::{ConvexPolygon, PolygonError};
pub use reach::{Annulus, Reach, Reachability};
// The categories' colours of the pictures and charts.
pub use palette::TAB10;
pub use scene::{
    disc_pairs, ArmDesc, ArmModel, Object, ObjectDesc, Pusher, ReachDesc, Region, RegionDesc, Scene, SceneDesc,
    SceneError, ShapeDesc, State, DEFAULT_FRICTION, DEFAULT_HEIGHT, DEFAULT_TOOL, MAX_COORD, MAX_PENETRATION,
    MEMBERSHIP_TOL,
};
pub use separate::{GENTLE_OVERLAP, MAX_SEPARATED_OVERLAP, SEPARATION_CLEARANCE, SEPARATION_ROUNDS};
pub use tipping::{support_depth, tips};

// Seeded scenes: the paper's experiments, an arm's site and layout, rearrangements.
pub use arm_site::{ArmRegions, ArmSite, NoSite, SiteLayout};
pub use generate::{
    generate, generate_arm, generate_on_site, generate_tx90, make_shape, GenError, GenParams, Labels, Shapes, GAP,
    MAX_OBJECTS,
};
pub use rearrangement::{
    disc_dependencies, misplaced, rearrangement, rearrangement_from_centres, RearrangeParams, Rearrangement,
};

// Planning: the loop, one decision, a closed loop's session, their options and results.
pub use action::Action;
pub use options::{Branching, PlanOptions};
pub use plan::{Plan, Status, Step};
pub use planner::{decide, plan, plan_with, Control, NoAction};
pub use rating::{RateBy, Rating, ARM_PER_MISPLACED};
pub use session::{Answer, Session};

// Physics: what plays a push.
pub use simulate::{KinematicModel, Simulator};

// The paper's parts, for research use and the brute-force twins.
pub use cost::{cost, is_progress, is_sorted, progress_eps, Cost, PUSH_PROGRESS};
pub use duration::seconds_in;
pub use feedback::{feedback_vertex_set, is_acyclic, FeedbackSet};
pub use grasp::{plan_grasps, Grasp, GraspChoice, GraspOptions};
pub use horizon::{horizon_search, Memo};
pub use obstacles::Obstacles;
pub use outcome::{candidate_outcomes, pose_moved, ActionSet, Outcome, RUNNER_UP_POOL};
pub use placement::{placements, PlacementOptions, Placements};
pub use push::{plan_pushes, predict, Push, PushChoice, PushOptions, PushSearch};
pub use transport::Transport;

/// The README's examples, compiled and run by `cargo test --doc`.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;

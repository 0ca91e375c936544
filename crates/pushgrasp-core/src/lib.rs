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
//!   [`Scene::new`] validates it (a [`SceneError`] names the field) into a [`Scene`]: the
//!   fixed [`Problem`] (shared) and the objects' [`Pose`]s. [`generate()`] makes seeded
//!   scenes like the paper's experiments from [`GenParams`].
//! - **Planning.** [`plan()`] plans and executes from the scene's state until sorted, stuck
//!   or out of actions, and returns a [`Plan`] (its [`Step`]s, each an [`Action`] and the
//!   state it left, and a [`Status`]). [`next_action`] answers one decision, as the `next`
//!   command does; a [`Session`] answers a closed loop's decisions warm. [`PlanOptions`]
//!   holds every setting, its `Default` the command line's: the horizon H (1, the greedy
//!   step), [`Branching`], J_rate by transit or time ([`RateBy`]), the grasp and push
//!   planners' [`GraspOptions`] and [`PushOptions`].
//! - **Physics.** Pushes are played by a [`Simulator`]; [`KinematicModel`] plays them by the
//!   paper's kinematic push model (for tests and running without an engine).
//! - **The paper's low-level planners**, for research use: the cost J ([`Cost::of`],
//!   [`cost()`]), the exact greedy grasp planner G and G_j ([`plan_grasps`]) and the push
//!   planner P and P_j ([`plan_pushes`]).
//!
//! The modules below hold the rest; those whose docs say "Internal" are public only so that the
//! workspace's other crates, benchmarks and brute-force twins in `tests/` can reach them.
//!
//! # Example
//!
//! One box to put into one region, reached by an annulus about the origin:
//!
//! ```
//! use pushgrasp_core::{plan, KinematicModel, ObjectDesc, PlanOptions, ReachDesc, RegionDesc};
//! use pushgrasp_core::{Scene, SceneDesc, ShapeDesc};
//!
//! let scene = Scene::new(&SceneDesc {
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
//! let plan = plan(&scene, &PlanOptions::default(), &KinematicModel);
//! assert!(plan.solved());
//! assert_eq!(plan.final_cost(), 0.0);
//! # Ok::<(), pushgrasp_core::SceneError>(())
//! ```
#![deny(missing_docs)]

pub(crate) mod action;
pub mod arm;
pub mod arm_site;
pub mod cost;
pub(crate) mod dependency;
pub mod duration;
pub mod feedback;
pub mod generate;
pub mod grasp;
pub mod horizon;
pub mod math;
pub mod obstacles;
pub(crate) mod options;
pub(crate) mod outcome;
pub mod placement;
pub mod plan;
pub mod planner;
pub mod polygon;
mod problem_cache;
pub mod push;
pub mod reach;
pub(crate) mod rearrange;
pub mod rearrangement;
pub mod scene;
pub(crate) mod separate;
pub mod session;
pub mod simulate;
pub mod transport;

pub use action::Action;
pub use cost::{cost, is_sorted, progress_eps, Cost};
pub use generate::{generate, make_shape, GenError, GenParams, Labels, Shapes, GAP};
pub use grasp::{plan_grasps, Grasp, GraspChoice, GraspOptions};
pub use math::{Isometry, Point, Pose, Real, Vector};
pub use options::{Branching, PlanOptions, RateBy};
pub use outcome::{ActionSet, Outcome};
pub use plan::{Plan, Status, Step};
pub use planner::{decide, next_action, next_action_from, plan, plan_with, Control, NoAction};
pub use polygon::ConvexPolygon;
pub use push::{plan_pushes, Push, PushChoice, PushOptions, PushSearch};
pub use reach::{Reach, Reachability};
pub use scene::{
    ArmDesc, ArmModel, Object, ObjectDesc, Problem, ReachDesc, Region, RegionDesc, Scene, SceneDesc, SceneError,
    ShapeDesc, MAX_PENETRATION,
};
pub use session::{Answer, Session};
pub use simulate::{KinematicModel, Simulator};

/// The README's examples, compiled and run by `cargo test --doc`.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;

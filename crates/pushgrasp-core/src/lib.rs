//! pushgrasp-core: the planner of "Decision Making in Joint Push-Grasp Action Space for
//! Large-Scale Object Sorting" (Pan and Hauser). Geometry, the scene, the cost J, the exact
//! greedy grasp planner and the planning loop. No file I/O, no command line.

pub mod arm;
pub mod cost;
pub mod crowded;
pub mod duration;
pub mod fuzz;
pub mod generate;
pub mod grasp;
pub mod horizon;
pub mod make_room;
pub mod math;
pub mod obstacles;
pub mod options;
pub mod outcome;
pub mod placement;
pub mod plan;
pub mod planner;
pub mod polygon;
pub mod push;
pub mod reach;
pub mod scene;
pub mod session;
pub mod simulate;
pub mod transport;

// The push planners' paths before they became the `push` family (kept so that code
// written against them builds).
pub use push::dense as push_dense;
pub use push::model as push_model;

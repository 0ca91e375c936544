//! The arm (paper §3.1, "3D Workspace"; FORMATS.md, "Arms"; notes 16-18): a serial revolute
//! chain on the table, its inverse kinematics with the tool pointing down, the reachability
//! map that answers the paper's `reach`, `traj` and `range`, and the joint paths of plans.
//!
//! Files: `chain.rs` (joints, forward kinematics, the built-in TX90), `ik.rs` (the mounted
//! arm and its damped-least-squares IK), `map.rs` (IK on a planar grid, global redundancy
//! resolution, bilinear interpolation), `reachability.rs` (the paper's queries from the maps), `links.rs` (the links as the 3D world's capsules, and how low they hang), `motion.rs` (joint waypoints and their timing), `start.rs` (where a closed-loop answer's path starts: reported joints checked, and their tip against `ee`).

pub mod chain;
pub(crate) mod ik;
pub mod links;
pub mod map;
pub mod motion;
pub mod reachability;
pub mod start;

pub use chain::{Chain, ChainError, Joint};
pub use ik::{Arm, Target, Tip};

pub use map::{Layer, MapOptions};
pub use motion::{Motion, MotionError, MotionOptions};
pub use reachability::{ArmReach, Heights};

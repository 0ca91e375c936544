//! pushgrasp-testkit: the machinery that tests the planner, kept out of the library so that
//! `pushgrasp-core` ships only the planner.
//!
//! - [`fuzz`]: the planner fuzzer on stable Rust (seeded random valid scenes and options)
//!   and [`fuzz::check`], the in-process checks of a plan; `pushgrasp fuzz` runs it long,
//!   `pushgrasp-core`'s `tests/fuzz_planner.rs` and `pushgrasp-physics`'s tests in CI.
//! - [`crowded`]: seeded crowded scenes (regions filled to a large share of their area,
//!   objects partly inside at random angles), where grasp-only planning must make room.
//!
//! - [`packing`]: a packing search that witnesses a sorted arrangement of a tight region.
//!
//! - [`arms`]: the UR5 and UR10 chains from their DH parameters, for arm tests.
//!
//! Everything here goes through `pushgrasp-core`'s front door only.
#![deny(missing_docs)]

pub mod arms;
pub mod crowded;
pub mod fuzz;
pub mod packing;

//! pushgrasp-world3d: a rapier3d world that executes plans (issue 12).
pub mod execution;
pub mod options;
pub mod track;
pub mod world;

pub use execution::{closed_loop, open_loop, Ending, PushRecord, Summary};
pub use options::WorldOptions;
pub use track::Track;
pub use world::{Frame, Loss, StepReport, World, WorldError};

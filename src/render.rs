//! Pictures of scenes and plans (SVG or PNG by the output's extension). (Being written.)

use anyhow::Result;
use pushgrasp_core::plan::Plan;
use pushgrasp_core::scene::Scene;
use std::path::Path;

/// Draws the scene (at its current poses) and, with a plan, the end effector's path and
/// the final state, to `out` (`.svg` or `.png`).
pub fn render(scene: &Scene, plan: Option<&Plan>, out: &Path) -> Result<()> {
    let _ = (scene, plan);
    anyhow::bail!("{}: rendering not written yet", out.display())
}

/// One picture per step into `dir` (`step-000.png` is the initial state, then one per step).
pub fn render_steps(scene: &Scene, plan: &Plan, dir: &Path, ext: &str) -> Result<()> {
    let _ = (scene, plan, ext);
    anyhow::bail!("{}: rendering not written yet", dir.display())
}

//! `pushgrasp replay`: the command, choosing the page for a plan (src/replay.rs) or for a
//! `run --world 3d` LOG (src/replay_log.rs).

use anyhow::{anyhow, Context, Result};
use std::path::PathBuf;

/// Writes a page that plays PLAN over SCENE in a web browser: play and pause, step, scrub,
/// speed, the J and transit curves, the table from above and in 3D (the arm too, for an arm
/// scene). Given a `run --world 3d` LOG instead of a plan, it plays what the 3D world did.
/// It is one file that needs no network.
///
/// Open it in a browser. `#step=K` in its address shows the state after step K, paused
/// (`#step=K&play` plays from there; `#t=S` shows time S).
#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// The scene (pushgrasp-scene/1); `-` reads standard input.
    #[arg(value_name = "SCENE")]
    scene: PathBuf,
    /// The plan for the scene (pushgrasp-plan/1), or the LOG of `pushgrasp run` (JSON lines).
    #[arg(value_name = "PLAN|LOG")]
    plan: PathBuf,
    /// The page to write (HTML).
    #[arg(long, value_name = "FILE.html")]
    out: PathBuf,
}

/// Runs `pushgrasp replay`.
pub fn run(a: ReplayArgs) -> Result<u8> {
    let scene = crate::input::read_scene(&a.scene, false)?;
    let bytes = crate::input::read_input(&a.plan)?;
    let name = crate::input::label(&a.plan);
    let html = if crate::replay_log::is_log(&bytes) {
        let frames = crate::replay_log::parse(&scene, &bytes).with_context(|| name.clone())?;
        crate::replay_log::page(&scene, &frames, &format!("pushgrasp replay: {name} (3D world)"))
    } else {
        let plan = pushgrasp_json::parse_plan_bytes(&scene, &bytes).with_context(|| name.clone())?;
        crate::replay::page(&scene, &plan, &format!("pushgrasp replay: {name}"))
    };
    std::fs::write(&a.out, html)
        .map_err(|e| anyhow!("cannot write: {e}"))
        .with_context(|| crate::input::label(&a.out))?;
    Ok(0)
}

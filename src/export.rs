//! `pushgrasp export mjcf SCENE --out FILE`: the scene as a model for another simulator.

use crate::input::{label, read_scene};
use anyhow::{Context, Result};
use pushgrasp_core::scene::Scene;
use std::path::PathBuf;

/// What to export to.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Format {
    /// A MuJoCo model (MJCF XML): table, objects, the arm with joint-position actuators,
    /// the tool and bar, the suction as one inactive weld per object.
    Mjcf,
}

/// Writes the scene as a model for another simulator (MuJoCo: `export mjcf`).
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// The format.
    #[arg(value_enum)]
    format: Format,
    /// The scene (pushgrasp-scene/1); `-` reads standard input.
    #[arg(value_name = "SCENE")]
    scene: PathBuf,
    /// Where to write the model.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

/// An object's height: the scene's own, else the arm's grasp height, else 5 cm (FORMATS.md).
fn height(scene: &Scene, _i: usize) -> f64 {
    scene.reach().arm().map_or(0.05, |a| a.heights.grasp)
}

/// Runs `export`.
pub fn run(a: ExportArgs) -> Result<u8> {
    let scene = read_scene(&a.scene, false)?;
    let text = match a.format {
        Format::Mjcf => crate::mjcf::mjcf(&scene, |i| height(&scene, i)),
    };
    std::fs::write(&a.out, text).with_context(|| label(&a.out))?;
    Ok(0)
}

//! `pushgrasp demo`: the default scene, planned and simulated, with the plan and pictures
//! written to a folder and a short summary printed.

use crate::render;
use crate::talk::{arm_motion, count};
use anyhow::{Context, Result};
use pushgrasp_core::{generate_tx90, plan, GenParams, Labels, PlanOptions, Shapes, State};
use pushgrasp_physics::Rapier;
use std::fmt::Write as _;
use std::path::Path;

/// The embedded default scene: 30 cubes of two categories (80/20) and two regions in
/// front of the built-in TX90 arm (`gen --arm tx90`).
pub fn default_scene() -> GenParams {
    GenParams {
        n: 30,
        regions: 2,
        labels: Labels::Mixed,
        shapes: Shapes::Cubes,
        size: 0.05,
        height: None,
        cluster: 0.5,
        seed: 7,
        ..GenParams::default()
    }
}

/// Runs the demo into `out`; returns the summary to print.
pub fn run(out: &Path) -> Result<String> {
    let desc = generate_tx90(&default_scene())?;
    let scene = State::new(&desc)?;
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create the directory", out.display()))?;
    std::fs::write(out.join("scene.json"), pushgrasp_json::scene_desc_to_json(&desc))?;
    let sim = Rapier::default();
    let full = plan(&scene, &PlanOptions::default(), &sim);
    let grasps = plan(&scene, &PlanOptions { grasp_only: true, ..PlanOptions::default() }, &sim);
    std::fs::write(out.join("plan.json"), pushgrasp_json::plan_to_json(&scene, &full))?;
    std::fs::write(out.join("plan-grasp-only.json"), pushgrasp_json::plan_to_json(&scene, &grasps))?;
    render::render(&scene, None, &out.join("initial.png"))?;
    render::render(&scene, Some(&full), &out.join("plan.png"))?;
    render::render(&scene, Some(&full), &out.join("plan.svg"))?;
    render::render(&scene, Some(&grasps), &out.join("plan-grasp-only.png"))?;
    std::fs::write(out.join("replay.html"), crate::replay::page(&scene, &full, "pushgrasp demo: grasps and pushes"))?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "pushgrasp demo: {} objects, {} categories, {} regions, a Staubli TX90 arm",
        scene.objects().len(),
        scene.categories(),
        scene.regions().len()
    );
    for (name, p) in [("grasps and pushes", &full), ("grasps only", &grasps)] {
        let _ = writeln!(
            s,
            "  {name:<18} {:>3} actions ({}, {}),{} transit {:.2} m, J {:.3} -> {:.3}, {}, planning {:.2} s",
            p.steps.len(),
            count(p.grasps(), "grasp"),
            count(p.pushes(), "push"),
            arm_motion(p),
            p.transit(),
            p.initial_cost,
            p.final_cost(),
            if p.solved() { "solved" } else { "NOT solved" },
            p.planning_seconds()
        );
    }
    let _ = writeln!(s, "  wrote {}/{{scene.json, plan.json, plan-grasp-only.json, initial.png, plan.png, plan.svg, plan-grasp-only.png, replay.html}}", out.display());
    Ok(s)
}

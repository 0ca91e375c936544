//! `pushgrasp demo`: the default scene, planned and simulated, with the plan and pictures
//! written to a folder and a short summary printed.

use crate::render;
use crate::talk::count;
use anyhow::{Context, Result};
use pushgrasp_core::generate::{generate, GenParams, Labels, Shapes};
use pushgrasp_core::planner::{plan, PlanOptions};
use pushgrasp_core::scene::Scene;
use pushgrasp_physics::Rapier;
use std::fmt::Write as _;
use std::path::Path;

/// The embedded default scene: 60 cubes of two categories (80/20), three regions.
pub fn default_scene() -> GenParams {
    GenParams { n: 60, regions: 3, labels: Labels::Mixed, shapes: Shapes::Cubes, size: 0.05, cluster: 0.6, seed: 7 }
}

/// Runs the demo into `out`; returns the summary to print.
pub fn run(out: &Path) -> Result<String> {
    let desc = generate(&default_scene())?;
    let scene = Scene::new(&desc)?;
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
        "pushgrasp demo: {} objects, {} categories, {} regions",
        scene.objects().len(),
        scene.categories(),
        scene.regions().len()
    );
    for (name, p) in [("grasps and pushes", &full), ("grasps only", &grasps)] {
        let _ = writeln!(
            s,
            "  {name:<18} {:>3} actions ({}, {}), transit {:.2} m, J {:.3} -> {:.3}, {}, planning {:.2} s",
            p.steps.len(),
            count(p.grasps(), "grasp"),
            count(p.pushes(), "push"),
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

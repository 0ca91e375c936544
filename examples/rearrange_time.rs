//! One `bench rearrange` instance planned once, for profiling and for checking that a change
//! keeps plans byte-identical: prints the plan's actions, status, CPU seconds of planning
//! and an FNV-1a hash of its plan JSON (written without planning times).
//!
//! `cargo run --release --example rearrange_time -- N DENSITY SEED [grasps|full]`; with
//! `SCENE_OUT=path` it also writes the instance's scene there (for `pushgrasp plan`).

use pushgrasp_core::{plan, rearrangement, PlanOptions, RearrangeParams, State};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().map_or(50, |a| a.parse().expect("N"));
    let density: f64 = args.get(1).map_or(0.4, |a| a.parse().expect("DENSITY"));
    let seed: u64 = args.get(2).map_or(1, |a| a.parse().expect("SEED"));
    let grasp_only = args.get(3).is_none_or(|a| a == "grasps");
    let inst = rearrangement(&RearrangeParams { n, density, seed, ..RearrangeParams::default() }).expect("an instance");
    if let Ok(path) = std::env::var("SCENE_OUT") {
        std::fs::write(&path, pushgrasp_json::scene_desc_to_json(&inst.scene)).expect("the scene written");
    }
    let scene = State::new(&inst.scene).expect("a scene");
    let opts = PlanOptions { grasp_only, record_time: false, ..PlanOptions::default() };
    let sim = pushgrasp_physics::Rapier::default();
    let t0 = Instant::now();
    let p = plan(&scene, &opts, &sim);
    let wall = t0.elapsed().as_secs_f64();
    let json = pushgrasp_json::plan_to_json(&scene, &p);
    let hash = json.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3));
    println!(
        "n={n} D={density} seed={seed} {} actions={} solved={} wall_s={wall:.3} hash={hash:016x}",
        if grasp_only { "grasps" } else { "full" },
        p.steps.len(),
        p.solved()
    );
}

//! Grasp-only planning on a seeded crowded scene (issue 15), the case that used to end
//! `stuck`: `cargo run --release -p pushgrasp-testkit --example crowded -- N T FILL INSIDE SEED SIZE`
//! (defaults 400 4 0.55 0.4 0 0.05: 400 cubes, four regions holding 110 each).

use pushgrasp_core::{plan, KinematicModel, PlanOptions, State};
use pushgrasp_testkit::crowded::{crowded, CrowdedParams};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let get = |k: usize, d: f64| args.get(k).and_then(|s| s.parse().ok()).unwrap_or(d);
    let p = CrowdedParams {
        n: get(0, 400.0) as usize,
        regions: get(1, 4.0) as usize,
        fill: get(2, 0.55),
        inside: get(3, 0.4),
        seed: get(4, 0.0) as u64,
        size: get(5, 0.05),
        ..CrowdedParams::default()
    };
    let scene = State::new(&crowded(&p).expect("a crowded scene")).expect("valid");
    let t0 = std::time::Instant::now();
    let opts = PlanOptions { grasp_only: true, record_time: false, ..PlanOptions::default() };
    let plan = plan(&scene, &opts, &KinematicModel);
    // Moves that do not lower J are the fallback's (tidy moves, and parking raises J).
    let mut last = plan.initial_cost;
    let (mut level, mut up) = (0, 0);
    for s in &plan.steps {
        if s.cost_after > last {
            up += 1;
        } else if s.cost_after == last {
            level += 1;
        }
        last = s.cost_after;
    }
    println!(
        "{:?} after {} grasps ({level} tidy, {up} parking), J {:.4} -> {:.4}, {:.1} s",
        plan.status,
        plan.steps.len(),
        plan.initial_cost,
        plan.final_cost(),
        t0.elapsed().as_secs_f64()
    );
}

//! The planner's tipping rule (`State::tips`, core/src/tipping.rs) against this world: boxes
//! 3-80 mm deep (and 2 cm wider, at least 4 cm), alone or in a column of three, pushed 15 cm
//! along their depth by the floating bar at several heights, push heights and table
//! frictions (docs/results/robustness.md). Per
//! setting: the deepest box the world tipped over, the shallowest the rule lets be pushed,
//! and their ratio (above 1: the rule is on the safe side).
//!
//! `cargo run --release -p pushgrasp-world3d --example tip3d`

use pushgrasp_core::arm::{Heights, MotionOptions};
use pushgrasp_core::math::{Point, Real, Vector};
use pushgrasp_core::{tips, Action, State};
use pushgrasp_world3d::{Track, World, WorldOptions};

/// A column of `count` boxes `depth` deep (and wider) and `height` tall along +y, on a table of `mu`.
fn column(depth: Real, height: Real, count: usize, mu: Real) -> State {
    let objects: Vec<String> = (0..count)
        .map(|i| {
            let y = 0.6 + i as Real * (depth + 0.0005);
            // Wider than deep, so that the depth is what holds it up.
            let width = (depth + 0.02).max(0.04);
            format!(
                r#"{{"id": "o{i}", "category": 0, "shape": {{"box": [{width}, {depth}]}}, "pose": [0.0, {y}, 0.0], "height": {height}}}"#
            )
        })
        .collect();
    let text = format!(
        r#"{{"format": "pushgrasp-scene/1", "categories": 1, "friction": {mu}, "objects": [{}],
  "regions": [{{"id": "r0", "polygon": [[-0.2, 0.9], [0.2, 0.9], [0.2, 1.0], [-0.2, 1.0]], "capacity": [{count}]}}],
  "robot": {{"base": [0.0, 0.0], "reach": {{"annulus": [0.2, 1.2]}}, "home": [0.0, 0.4]}},
  "pusher": {{"width": 0.08, "thickness": 0.02}}}}"#,
        objects.join(", ")
    );
    State::new(&pushgrasp_json::parse_scene(&text).expect("parses")).expect("valid")
}

/// Whether the world tips any box of the column over, the bar at `push_z`.
fn world_tips(scene: &State, push_z: Real, depth: Real) -> bool {
    let mut world = World::new(scene, &WorldOptions::default()).expect("world");
    let start = Point::new(0.0, 0.6 - depth / 2.0 - 0.005);
    let action = Action::Push { start, direction: Vector::new(0.0, 1.0), distance: 0.15 };
    let heights = Heights { push: push_z, ..world.heights() };
    let track = Track::floating(&world.tool_pose(), &heights, &action, &MotionOptions::default());
    world.execute(&track);
    (0..scene.objects().len()).any(|i| world.tilt(i) > WorldOptions::default().tip_over)
}

fn main() {
    println!("| column | mu | height | push_z | deepest tipped (mm) | rule lets through from (mm) | ratio |");
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    for count in [1, 3] {
        for mu in [0.3, 0.5, 0.8] {
            for (height, push_z) in [(0.02, 0.01), (0.03, 0.015), (0.05, 0.02), (0.05, 0.025), (0.08, 0.02)] {
                let depths = (0..155).map(|k| 0.003 + 0.0005 * k as Real);
                let (mut tipped, mut allowed) = (0.0, Real::NAN);
                for d in depths {
                    // The rule is asked at this setting's push height, which the track
                    // pushes at, not at the scene's own (`Scene::push_z`).
                    let scene = column(d, height, count, mu);
                    let rule_tips = tips(&scene.shapes()[0], height, push_z, mu);
                    if !rule_tips && allowed.is_nan() {
                        allowed = d;
                    }
                    if world_tips(&scene, push_z, d) {
                        tipped = d;
                    }
                }
                let ratio = allowed / tipped;
                println!(
                    "| {count} | {mu} | {height} | {push_z} | {:.1} | {:.1} | {ratio:.2} |",
                    tipped * 1e3,
                    allowed * 1e3
                );
            }
        }
    }
}

//! The planner in closed loop against a world whose physics is not the planner's: the
//! planner predicts with the default `Rapier`, a differently configured `Rapier` (other
//! bar speed, step, solver iterations, contact friction and table friction) executes each
//! action, and the planner decides again from what that world did, as a user driving
//! another engine or a real arm with `pushgrasp next` would. Reports, per scene, whether
//! the loop sorted it, its actions against the open-loop plan's, and the states a user's
//! `next` would reject (an object out of reach or overlapping more than the contract's
//! 3 mm).
//!
//! `cargo run --release -p pushgrasp-physics --example closed_loop -- [TABLE_FRICTION_SCALE]`

use pushgrasp_core::{
    cost, decide, generate, is_sorted, plan, Action, GenParams, Labels, PlanOptions, Reachability, Simulator, State,
    MAX_PENETRATION,
};
use pushgrasp_physics::{PhysicsOptions, Rapier};

/// Why a user's `next` would refuse the observed state, if it would.
fn rejected(scene: &State) -> Option<String> {
    for (i, o) in scene.objects().iter().enumerate() {
        if !scene.reach().reach(&scene.pose(i).point()) {
            let r = (scene.pose(i).point() - scene.reach().base()).norm();
            return Some(format!("{} out of reach ({:.1} mm from the base)", o.id, r * 1e3));
        }
        for j in 0..i {
            let depth = scene.placed(i).penetration_depth(&scene.placed(j));
            if depth > MAX_PENETRATION {
                return Some(format!("{} and {} overlap {:.1} mm", o.id, scene.objects()[j].id, depth * 1e3));
            }
        }
    }
    None
}

fn main() {
    let scale: f64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(0.7);
    let model = Rapier::default();
    let world = Rapier::new(PhysicsOptions::another_engine());
    let opts = PlanOptions::default();
    println!(
        "table friction in the world: {scale} x the scene's; bar 0.25 m/s, 120 Hz, 4 iterations, contact friction 0.5"
    );
    println!("scene | open-loop actions | closed-loop actions | solved | pushes that raised J | refused states");
    for labels in [Labels::Unlabelled, Labels::Labelled] {
        for (n, seed) in [(50, 1), (100, 2), (200, 3)] {
            let desc = generate(&GenParams { n, labels, seed, ..GenParams::default() }).expect("scene");
            let mut scene = State::new(&desc).expect("valid");
            let open = plan(&scene, &opts, &model).steps.len();
            let friction = desc.friction.unwrap_or(pushgrasp_core::DEFAULT_FRICTION) * scale;
            let mut real =
                State::new(&pushgrasp_core::SceneDesc { friction: Some(friction), ..desc.clone() }).expect("valid");
            let (mut ee, mut actions, mut raised, mut refused) = (scene.home(), 0, 0, Vec::new());
            while !is_sorted(&scene) && actions < 3 * n {
                let Ok((chosen, _)) = decide(&scene, &ee, &opts, &model) else { break };
                let before = cost(&scene);
                let poses = match chosen.action {
                    Action::Push { start, direction, distance } => {
                        real.set_poses(scene.poses());
                        world.push(&real, start, direction, distance)
                    }
                    Action::Grasp { object, to, .. } => {
                        let mut p = scene.poses().to_vec();
                        p[object] = to;
                        p
                    }
                };
                scene.set_poses(&poses);
                ee = chosen.action.end();
                actions += 1;
                raised += usize::from(cost(&scene) > before);
                if let Some(why) = rejected(&scene) {
                    refused.push(format!("after action {actions}: {why}"));
                }
            }
            let name = format!("{}-{n}-{seed}", if labels == Labels::Unlabelled { "unlabelled" } else { "labelled" });
            println!("{name} | {open} | {actions} | {} | {raised} | {}", is_sorted(&scene), refused.len());
            for r in refused.iter().take(3) {
                println!("    {r}");
            }
        }
    }
}

//! An open loop in the 3D world from a scene and its plan, for looking at one run:
//! `cargo run --release -p pushgrasp-world3d --example open_loop3d -- SCENE PLAN` prints,
//! per step, the worst distance of an object from the plan's state after it, the worst
//! tilt, and for a push the worst error of the 2D physics replayed from the 3D state before
//! it (the push's own error, without the drift carried from earlier steps).
use pushgrasp_core::{arm::MotionOptions, Action, Simulator, State};
use pushgrasp_world3d::track::Track;
use pushgrasp_world3d::*;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let scene = State::new(&pushgrasp_json::parse_scene(&std::fs::read_to_string(&a[1]).unwrap()).unwrap()).unwrap();
    let plan = pushgrasp_json::parse_plan_bytes(&scene, &std::fs::read(&a[2]).unwrap()).unwrap();
    let mut world = World::new(&scene, &WorldOptions::default()).unwrap();
    let sim = pushgrasp_physics::Rapier::default();
    for (k, step) in plan.steps.iter().enumerate() {
        if let (0, Some(m)) = (k, &step.motion) {
            world.set_joints(&m.waypoints[0].1);
        }
        let track = match (&step.motion, world.arm()) {
            (Some(m), Some(arm)) => Track::joints(arm, &world.heights(), &step.action, m.clone()),
            _ => Track::floating(&world.tool_pose(), &world.heights(), &step.action, &MotionOptions::default()),
        };
        let before = world.poses();
        let r = world.execute(&track);
        let after = world.poses();
        let drift = after.iter().zip(&step.state).map(|(p, q)| (p.point() - q.point()).norm()).fold(0.0, f64::max);
        let tilt = (0..after.len()).map(|i| world.tilt(i)).fold(0.0, f64::max);
        let own = if let Action::Push { start, direction, distance } = step.action {
            let mut s = scene.clone();
            s.set_poses(&before);
            let p2 = sim.push(&s, start, direction, distance);
            let e = p2.iter().zip(&after).map(|(p, q)| (p.point() - q.point()).norm()).fold(0.0, f64::max);
            format!("push {distance:.3} m: own error {e:.4}")
        } else if let Action::Grasp { object, from, .. } = step.action {
            // How far the object lay from the plan's pick, when the cup came down.
            let off = (before[object].point() - from.point()).norm();
            format!("grasp {object}: {:.1} mm from the plan's pick, attached {:?}", off * 1e3, r.attached)
        } else {
            unreachable!()
        };
        println!("{k:2} drift {drift:.4} tilt {tilt:.3} knocked {:?} lost {:?} {own}", r.knocked, world.losses());
    }
}

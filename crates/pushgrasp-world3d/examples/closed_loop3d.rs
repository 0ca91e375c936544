//! A closed loop in the 3D world from a scene file, for looking at one run:
//! `cargo run --release -p pushgrasp-world3d --example closed_loop3d -- SCENE [grasps]`
//! prints the summary and, per push, J predicted and got and the moved objects' position
//! errors. `DT=60` sets the physics rate (Hz), `QUIET=1` leaves out the pushes.
use pushgrasp_core::{PlanOptions, Session, State};
use pushgrasp_world3d::*;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let grasp_only = std::env::args().nth(2).is_some();
    let text = std::fs::read_to_string(path).unwrap();
    let scene = State::new(&pushgrasp_json::parse_scene(&text).unwrap()).unwrap();
    let dt: f64 = std::env::var("DT").ok().map(|v| v.parse().unwrap()).unwrap_or(120.0);
    let mut world = World::new(&scene, &WorldOptions { dt: 1.0 / dt, ..WorldOptions::default() }).unwrap();
    let opts = PlanOptions { record_time: false, grasp_only, ..PlanOptions::default() };
    let mut session = Session::new(scene.clone(), opts, pushgrasp_physics::Rapier::default());
    let t0 = std::time::Instant::now();
    let s = closed_loop(&mut world, &mut session, 100);
    println!(
        "{:?} {:?}",
        (s.solved, s.actions, s.grasps, s.pushes, s.duration, s.transit, s.final_cost),
        (&s.lost, &s.knocked, &s.ending, s.world_seconds, s.planning_seconds, s.missed_grasps, world.time())
    );
    if std::env::var("QUIET").is_ok() {
        return;
    }
    for r in &s.push_records {
        let errs: Vec<f64> = r
            .after
            .iter()
            .zip(&r.predicted)
            .zip(&r.before)
            .filter(|((a, p), b)| (a.point() - b.point()).norm() > 1e-3 || (p.point() - b.point()).norm() > 1e-3)
            .map(|((a, p), _)| (a.point() - p.point()).norm())
            .collect();
        println!("push: J pred {:.4} got {:.4}, moved errs {:?}", r.predicted_cost, r.cost, errs);
    }
    eprintln!("wall {:?}", t0.elapsed());
}

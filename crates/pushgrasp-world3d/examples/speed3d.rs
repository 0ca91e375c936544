//! The 3D world's speed in a closed loop, planning excluded: `cargo run --release -p
//! pushgrasp-world3d --example speed3d -- SCENE [MAX_ACTIONS]` plans and steps on one
//! thread and times the world by this thread's CPU time (the machine may be shared), and
//! prints simulated seconds per CPU second of world stepping.
use pushgrasp_core::{PlanOptions, Session, State};
use pushgrasp_world3d::*;

/// This thread's CPU seconds (utime + stime from /proc).
fn thread_cpu() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/thread-self/stat") else { return 0.0 };
    let rest = stat.rsplit_once(')').map_or("", |x| x.1);
    let f: Vec<f64> = rest.split_whitespace().filter_map(|v| v.parse().ok()).collect();
    (f[10] + f[11]) / 100.0
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let scene = State::new(&pushgrasp_json::parse_scene(&std::fs::read_to_string(&a[1]).unwrap()).unwrap()).unwrap();
    let max: usize = a.get(2).map_or(1000, |v| v.parse().unwrap());
    let mut world = World::new(&scene, &WorldOptions::default()).unwrap();
    world.set_clock(thread_cpu);
    let opts = PlanOptions {
        record_time: false,
        parallel: false,
        reach_margin: CLOSED_LOOP_REACH_MARGIN,
        reach_margin_per_metre: CLOSED_LOOP_REACH_MARGIN_PER_METRE,
        ..PlanOptions::default()
    };
    let mut session = Session::new(scene.clone(), opts, pushgrasp_physics::Rapier::default());
    let s = closed_loop(&mut world, &mut session, max);
    println!(
        "N {} actions {} ({} pushes) simulated {:.1} s, world CPU {:.2} s: {:.1}x real time; planning {:.1} s; \
         solved {} lost {:?} knocked {:?} ending {:?} separations {} (deepest {:.4})",
        scene.objects().len(),
        s.actions,
        s.pushes,
        s.simulated,
        s.world_seconds,
        s.simulated / s.world_seconds.max(1e-9),
        s.planning_seconds,
        s.solved,
        s.lost,
        s.knocked,
        s.ending,
        s.separations,
        s.deepest_separated
    );
}

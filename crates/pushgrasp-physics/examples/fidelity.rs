//! Physics settings against a slow, fine reference: for the pushes P and every P_j of the
//! first state of three N = 200, T = 4 scenes, the mean time of one push and the mean
//! |J - J_reference| after it, where the reference plays the same push at 0.1 m/s, 240 Hz
//! and 8 solver iterations. This is how the defaults were chosen.
//!
//! `cargo run --release -p pushgrasp-physics --example fidelity -- SPEED HZ ITERATIONS [SCENES]`
//! (SCENES: how many seeded scenes, 3 by default)

use pushgrasp_core::{generate, plan_pushes, Cost, GenParams, PushOptions, Simulator, State};
use pushgrasp_physics::{PhysicsOptions, Rapier};
use std::time::Instant;

fn j_after(scene: &State, poses: &[pushgrasp_core::math::Pose]) -> f64 {
    let mut s = scene.clone();
    s.set_poses(poses);
    Cost::of(&s).expect("feasible").total
}

fn main() {
    let args: Vec<f64> = std::env::args().skip(1).filter_map(|s| s.parse().ok()).collect();
    let (speed, hz, iterations, seeds) = match args[..] {
        [s, h, i] => (s, h, i, 3.0),
        [s, h, i, n] => (s, h, i, n),
        _ => {
            eprintln!("usage: fidelity SPEED HZ ITERATIONS [SCENES]");
            std::process::exit(2);
        }
    };
    let options = |speed: f64, hz: f64, iterations: usize| PhysicsOptions {
        speed,
        dt: 1.0 / hz,
        solver_iterations: iterations,
        ..PhysicsOptions::default()
    };
    let sim = Rapier::new(options(speed, hz, iterations as usize));
    let reference = Rapier::new(options(0.1, 240.0, 8));
    let (mut ms, mut err, mut red, mut k) = (0.0, 0.0, 0.0, 0.0);
    for seed in 1..=seeds as u64 {
        let desc = generate(&GenParams { n: 200, regions: 4, seed, ..GenParams::default() }).expect("scene");
        let scene = State::new(&desc).expect("valid");
        let cost = Cost::of(&scene).expect("feasible");
        let choice = plan_pushes(&scene, &cost, &PushOptions { alternatives: 0, ..PushOptions::default() });
        for p in choice.overall.iter().chain(choice.per_region.iter().flatten()) {
            let t0 = Instant::now();
            let poses = sim.push(&scene, p.start, p.direction, p.distance);
            ms += t0.elapsed().as_secs_f64() * 1e3;
            let j = j_after(&scene, &poses);
            err += (j - j_after(&scene, &reference.push(&scene, p.start, p.direction, p.distance))).abs();
            red += cost.total - j;
            k += 1.0;
        }
    }
    println!("{k} pushes: {:.2} ms per push, J reduction {:.3}, |J - J_reference| {:.3}", ms / k, red / k, err / k);
}

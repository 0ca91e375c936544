use pushgrasp_core::cost::Cost;
use pushgrasp_core::generate::{generate, GenParams, Labels};
use pushgrasp_core::push::{plan_pushes, PushOptions};
use pushgrasp_core::scene::Scene;
use pushgrasp_core::simulate::Simulator;
use pushgrasp_physics::{PhysicsOptions, Rapier};
use std::time::Instant;

fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let (speed, hz, iters) = (args[0], args[1], args[2] as usize);
    let sim =
        Rapier { options: PhysicsOptions { speed, dt: 1.0 / hz, solver_iterations: iters, ..Default::default() } };
    let base =
        Rapier { options: PhysicsOptions { speed: 0.1, dt: 1.0 / 240.0, solver_iterations: 8, ..Default::default() } };
    for seed in [1u64, 2, 3] {
        let desc = generate(&GenParams { n: 200, regions: 4, labels: Labels::Unlabelled, seed, ..Default::default() })
            .unwrap();
        let scene = Scene::new(&desc).unwrap();
        let cost = Cost::of(&scene).unwrap();
        let e = plan_pushes(&scene, &cost, &PushOptions::default());
        let mut pushes: Vec<_> = e.per_region.iter().flatten().cloned().collect();
        pushes.extend(e.overall.clone());
        for p in &pushes {
            let mut sub = scene.clone();
            let dd = p.direction;
            sub.objects.retain(|o| {
                let w = o.pose.point() - p.start;
                let s = w.dot(&dd).clamp(0.0, p.distance);
                (w - dd * s).norm() < 0.3
            });
            let ts = Instant::now();
            for _ in 0..5 {
                sim.push(&sub, p.start, p.direction, p.distance);
            }
            let tsub = ts.elapsed().as_secs_f64() / 5.0;
            let t0 = Instant::now();
            let mut r = Vec::new();
            for _ in 0..5 {
                r = sim.push(&scene, p.start, p.direction, p.distance);
            }
            let t = t0.elapsed().as_secs_f64() / 5.0;
            println!("sub {} objs {:.2} ms", sub.objects.len(), tsub * 1e3);
            let rb = base.push(&scene, p.start, p.direction, p.distance);
            let mut s2 = scene.clone();
            for (o, q) in s2.objects.iter_mut().zip(&r) {
                o.pose = *q;
            }
            let mut s3 = scene.clone();
            for (o, q) in s3.objects.iter_mut().zip(&rb) {
                o.pose = *q;
            }
            let err: f64 = r.iter().zip(&rb).map(|(a, b)| (a.point() - b.point()).norm()).fold(0.0, f64::max);
            println!(
                "seed {seed} d {:.2} t {:.2} ms J {:.4} -> {:.4} (base {:.4}) maxdiff {:.1} mm",
                p.distance,
                t * 1e3,
                cost.total,
                Cost::of(&s2).unwrap().total,
                Cost::of(&s3).unwrap().total,
                err * 1e3
            );
        }
    }
}

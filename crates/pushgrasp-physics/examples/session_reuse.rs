//! What a warm session could reuse when the world is not the planner's physics: a closed
//! loop on `gen --n 200 --regions 4` at H = 3 (best per region, one thread), executed by a
//! differently set rapier (as `bench session`'s "another rapier"). Per decision it prints
//! the decision's time and the part spent playing pushes, and, of the pushes played, how
//! many were played before in this loop with the same bar (start, direction, distance, bit
//! for bit), and how many of those on an unchanged neighbourhood: every object within 2 R
//! of where a moved object started or ended, or near the bar's path, at the same pose as
//! then. That is an upper bound on what a physics cache keyed by the neighbourhood could
//! find (the present one, keyed by every object within 24 R, finds almost none of them);
//! the low-level planners read the whole state through J's assignment and have none.
//!
//! `cargo run --release -p pushgrasp-physics --example session_reuse -- [DECISIONS]`

use pushgrasp_core::math::{Point, Pose, Real, Vector};
use pushgrasp_core::Action;
use pushgrasp_core::Session;
use pushgrasp_core::Simulator;
use pushgrasp_core::State;
use pushgrasp_core::{generate, GenParams};
use pushgrasp_core::{Branching, PlanOptions};
use pushgrasp_physics::{PhysicsOptions, Rapier};
use std::collections::HashMap;
use std::sync::Mutex;
use std::time::Instant;

/// A bar's push, bit for bit.
type Bar = [u64; 5];

/// One played push: the poses it started from, and its neighbourhood (object indices).
struct Played {
    decision: usize,
    poses: Vec<Pose>,
    neighbourhood: Vec<usize>,
}

/// The planner's simulator, recording what it plays.
#[derive(Default)]
struct Recording {
    rapier: Rapier,
    log: Mutex<Log>,
}

#[derive(Default)]
struct Log {
    seconds: f64,
    played: usize,
    same_bar: usize,
    same_neighbourhood: usize,
    /// Of those, how many only an earlier decision played (a fresh `next` would not find them).
    only_earlier: usize,
    decision: usize,
    history: HashMap<Bar, Vec<Played>>,
}

impl Simulator for Recording {
    fn push(&self, scene: &State, start: Point, direction: Vector, distance: Real) -> Vec<Pose> {
        let t0 = Instant::now();
        let after = self.rapier.push(scene, start, direction, distance);
        let seconds = t0.elapsed().as_secs_f64();
        let bar = [start.x, start.y, direction.x, direction.y, distance].map(f64::to_bits);
        let near = 2.0 * scene.bounding_radius();
        let moved: Vec<usize> = (0..after.len()).filter(|&i| after[i] != scene.pose(i)).collect();
        let path = scene.pusher().width / 2.0 + scene.bounding_radius() + 0.03;
        let neighbourhood: Vec<usize> = (0..after.len())
            .filter(|&j| {
                let p = scene.pose(j).point();
                let w = p - start;
                let along = (w - direction * w.dot(&direction).clamp(0.0, distance)).norm();
                along < path
                    || moved
                        .iter()
                        .any(|&i| (scene.pose(i).point() - p).norm() < near || (after[i].point() - p).norm() < near)
            })
            .collect();
        let mut log = self.log.lock().expect("log");
        log.seconds += seconds;
        log.played += 1;
        let decision = log.decision;
        let earlier = log.history.entry(bar).or_default();
        let same_bar = !earlier.is_empty();
        let unchanged = |e: &&Played| e.neighbourhood.iter().all(|&j| e.poses[j] == scene.pose(j));
        let same_neighbourhood = earlier.iter().any(|e| unchanged(&e));
        let only_earlier = same_neighbourhood && !earlier.iter().filter(unchanged).any(|e| e.decision == decision);
        earlier.push(Played { decision, poses: scene.poses().to_vec(), neighbourhood });
        log.same_bar += usize::from(same_bar);
        log.same_neighbourhood += usize::from(same_neighbourhood);
        log.only_earlier += usize::from(only_earlier);
        after
    }
}

fn main() {
    let decisions: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(6);
    let desc = generate(&GenParams { n: 200, regions: 4, ..GenParams::default() }).expect("scene");
    let scene = State::new(&desc).expect("valid");
    let world = Rapier::new(PhysicsOptions::another_engine());
    let opts =
        PlanOptions { horizon: 3, branching: Branching::BestPerRegion, parallel: false, ..PlanOptions::default() };
    let mut session = Session::new(scene, opts, Recording::default());
    println!(
        "decision | ms | ms playing pushes | pushes played | same bar as before | and same neighbourhood | of which only an earlier decision's"
    );
    for k in 0..decisions {
        let before = {
            let l = session.simulator().log.lock().expect("log");
            (l.seconds, l.played, l.same_bar, l.same_neighbourhood, l.only_earlier)
        };
        let t0 = Instant::now();
        let Ok((outcome, _)) = session.decide() else { break };
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        {
            let l = session.simulator().log.lock().expect("log");
            println!(
                "{k} | {ms:.0} | {:.0} | {} | {} | {} | {}",
                (l.seconds - before.0) * 1e3,
                l.played - before.1,
                l.same_bar - before.2,
                l.same_neighbourhood - before.3,
                l.only_earlier - before.4
            );
        }
        session.simulator().log.lock().expect("log").decision += 1;
        let state = session.scene().clone();
        let poses = match &outcome.action {
            Action::Push { start, direction, distance } => world.push(&state, *start, *direction, *distance),
            Action::Grasp { .. } => outcome.state.clone(),
        };
        session.update(&poses, None).expect("the world leaves a valid state");
    }
}

//! A warm session with rapier physics (its memo and the simulator's cache kept between
//! decisions) answers as a fresh `next` with a fresh simulator, bit for bit, in a closed
//! loop whose world is the planner's own physics or a differently set one.

use pushgrasp_core::math::{Point, Pose, Real, Vector};
use pushgrasp_core::Action;
use pushgrasp_core::Session;
use pushgrasp_core::Simulator;
use pushgrasp_core::State;
use pushgrasp_core::{decide, Branching, PlanOptions};
use pushgrasp_core::{generate, GenParams};
use pushgrasp_physics::{PhysicsOptions, Rapier};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A decision as the `next` command reports it: the action and the J it is predicted to
/// leave, `None` when there is none.
fn next(decision: Result<(pushgrasp_core::Outcome, bool), pushgrasp_core::NoAction>) -> Option<(Action, Real)> {
    decision.ok().map(|(o, _)| (o.action, o.cost_after))
}

fn bits(next: &Option<(Action, Real)>) -> Option<Vec<u64>> {
    next.as_ref().map(|(a, cost)| {
        let mut v = match a {
            Action::Grasp { object, from, to } => {
                let mut v = vec![*object as u64];
                v.extend([from.x, from.y, from.theta, to.x, to.y, to.theta].map(f64::to_bits));
                v
            }
            Action::Push { start, direction, distance } => {
                [start.x, start.y, direction.x, direction.y, *distance].map(f64::to_bits).to_vec()
            }
        };
        v.push(cost.to_bits());
        v
    })
}

fn scene(n: usize, seed: u64) -> State {
    State::new(&generate(&GenParams { n, regions: 3, seed, ..GenParams::default() }).unwrap()).unwrap()
}

fn opts() -> PlanOptions {
    PlanOptions { horizon: 3, branching: Branching::BestPerRegion, record_time: false, ..PlanOptions::default() }
}

/// Runs `decisions` decisions of a closed loop in `world` (pushes; grasps go as planned),
/// comparing the session with a fresh `next` and a fresh `Rapier` at each; every third
/// update tells the session where the end effector is. Returns the decisions taken.
/// With `prepare`, the session plans ahead for the predicted state before each update.
fn closed_loop(scene: &State, world: &Rapier, decisions: usize, prepare: bool) -> usize {
    let o = opts();
    let mut session = Session::new(scene.clone(), o.clone(), Rapier::default());
    let (mut state, mut ee) = (scene.clone(), scene.home());
    for step in 0..decisions {
        let warm = next(session.decide());
        let fresh = next(decide(&state, &ee, &o, &Rapier::default()));
        assert_eq!(bits(&warm), bits(&fresh), "decision {step}");
        let Some((action, _)) = warm else { return step };
        if prepare {
            assert!(session.prepare());
        }
        let poses = match action {
            Action::Push { start, direction, distance } => world.push(&state, start, direction, distance),
            Action::Grasp { object, to, .. } => {
                let mut p = state.poses().to_vec();
                p[object] = to;
                p
            }
        };
        let told = (step % 3 == 2).then(|| action.end() + Vector::new(-0.04, 0.03));
        session.update(&poses, told).expect("the world leaves a valid state");
        state = state.with_poses(&poses).unwrap();
        ee = told.unwrap_or(action.end());
        assert_eq!(session.ee(), ee);
    }
    decisions
}

#[test]
fn a_warm_session_answers_as_a_fresh_next_in_its_own_world() {
    assert_eq!(closed_loop(&scene(14, 1), &Rapier::default(), 5, false), 5);
    assert_eq!(closed_loop(&scene(14, 1), &Rapier::default(), 5, true), 5);
}

#[test]
fn a_warm_session_answers_as_a_fresh_next_in_another_world() {
    // The closed_loop example's other engine: slower bar, finer steps, more friction.
    let world = Rapier::new(PhysicsOptions::another_engine());
    assert_eq!(closed_loop(&scene(14, 2), &world, 5, false), 5);
    assert_eq!(closed_loop(&scene(14, 2), &world, 5, true), 5);
}

/// Rapier, counting the pushes asked of it (cache hits included).
#[derive(Default)]
struct Counting(Rapier, AtomicUsize);

impl Simulator for Counting {
    fn push(&self, scene: &State, start: Point, direction: Vector, distance: Real) -> Vec<Pose> {
        self.1.fetch_add(1, Ordering::Relaxed);
        self.0.push(scene, start, direction, distance)
    }
}

/// The session keeps its memo: when the world does what was predicted, its decisions ask
/// the simulator for fewer pushes than fresh ones do (each tree starts inside the last).
/// Serial, so that no two branches miss the memo on one state at once.
#[test]
fn a_warm_session_asks_for_fewer_pushes() {
    let o = PlanOptions { parallel: false, ..opts() };
    let mut session = Session::new(scene(12, 3), o.clone(), Counting::default());
    let (mut warm, mut fresh) = (0, 0);
    for _ in 0..3 {
        let before = session.simulator().1.load(Ordering::Relaxed);
        let sim = Counting::default();
        let answer = next(decide(session.scene(), &session.ee(), &o, &sim));
        let (outcome, _) = session.decide().expect("an action");
        assert_eq!(Some(&outcome.action), answer.as_ref().map(|a| &a.0));
        warm += session.simulator().1.load(Ordering::Relaxed) - before;
        fresh += sim.1.load(Ordering::Relaxed);
        session.update(&outcome.state, None).unwrap();
    }
    assert!(warm < fresh, "warm {warm} pushes against fresh {fresh}");
}

/// Planning ahead for the predicted state does the next decision's work: when the world
/// does what was predicted, that decision asks the simulator for no push at all.
#[test]
fn a_prepared_decision_asks_for_no_push() {
    let o = PlanOptions { parallel: false, ..opts() };
    let mut session = Session::new(scene(12, 4), o.clone(), Counting::default());
    for k in 0..3 {
        // (From the second round on, this decision is the last one's again, from the memo.)
        let (outcome, _) = session.decide().expect("an action");
        assert!(session.prepare());
        // Preparing again goes on from what it found: here all of it, no push played.
        let played = session.simulator().1.load(Ordering::Relaxed);
        assert!(session.prepare(), "prepare may repeat");
        assert_eq!(session.simulator().1.load(Ordering::Relaxed), played, "a repeated prepare replays nothing");
        session.update(&outcome.state, None).unwrap();
        let before = session.simulator().1.load(Ordering::Relaxed);
        let fresh = next(decide(session.scene(), &session.ee(), &o, &Rapier::default()));
        let warm = next(session.decide());
        assert_eq!(bits(&warm), bits(&fresh), "decision {k}");
        assert_eq!(session.simulator().1.load(Ordering::Relaxed), before, "decision {k}");
    }
}

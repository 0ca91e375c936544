//! The push planners (paper §5): P, the overall push that lowers J the most under the
//! kinematic model, and P_j, the push that lowers region j's share the most without
//! raising the affected objects' summed cost (Eq. pushOpt), plus runner-up pushes by
//! model reduction for the planner to judge by physics and transit.
//!
//! Files: `model.rs` (the paper's kinematic push model), `setup.rs` (the options, a push,
//! the choice and the per-state setup every planner shares), `exact.rs` (the exact
//! semi-discrete enumeration, the paper's method), `dense.rs` (dense sampling under the
//! same model: an ablation, and the exact planner's brute-force twin). Dependencies point
//! down: this file dispatches to `exact` and `dense`, which use `setup` and `model`.

pub(crate) mod dense;
#[cfg(test)]
mod eager;
mod exact;
pub(crate) mod memory;
pub(crate) mod model;
mod pending;
mod setup;
mod sweep;

use crate::cost::Cost;
use crate::scene::State;
pub use dense::predict;
pub use setup::{Push, PushChoice, PushOptions, PushSearch};

/// Computes P and every P_j for the scene's state, whose cost is `cost`.
pub fn plan_pushes(scene: &State, cost: &Cost, opts: &PushOptions) -> PushChoice {
    plan_pushes_in(scene, cost, opts, true)
}

/// P and its runners-up alone, every P_j `None` (the exact search's are the same as
/// [`plan_pushes`]'; the dense search computes every P_j anyway): for the full-region layer
/// in a rearrangement (`direct_push.rs`).
pub(crate) fn plan_overall_pushes(scene: &State, cost: &Cost, opts: &PushOptions) -> PushChoice {
    plan_pushes_in(scene, cost, opts, false)
}

fn plan_pushes_in(scene: &State, cost: &Cost, opts: &PushOptions, regions: bool) -> PushChoice {
    plan_remembering(scene, cost, opts, regions, true)
}

/// [`plan_pushes_in`]; with `remember`, the exact search resumes from the gaps and reaches
/// the scene's last push decision kept (`memory.rs`) and keeps its own for the next, the
/// same answer bit for bit (the twin below) at a fraction of the work when one object moved.
fn plan_remembering(scene: &State, cost: &Cost, opts: &PushOptions, regions: bool, remember: bool) -> PushChoice {
    let t = scene.regions().len();
    if scene.objects().is_empty() || cost.total <= 0.0 || opts.directions == 0 {
        return PushChoice { overall: None, per_region: vec![None; t], runners_up: Vec::new() };
    }
    let setup = setup::Setup::new(scene, cost, opts.directions);
    match opts.search {
        PushSearch::Exact => {
            let poses: Vec<[u64; 3]> = scene.poses().iter().map(|p| p.bits()).collect();
            let earlier = if remember { scene.cache().take_push_memory() } else { None };
            let kept = memory::Memory::resume(earlier, &poses, opts.directions);
            let mut cands = exact::enumerate_kept(&setup, scene.pusher(), opts.parallel, kept);
            let choice = exact::choose_in(&setup, &mut cands, true, opts.overshoot, opts.alternatives, regions);
            if remember {
                scene.cache().put_push_memory(memory::Memory::keep(poses, cands.into_kept()));
            }
            choice
        }
        PushSearch::Dense => {
            let mut choice = dense::plan(&setup, opts.dense_step);
            if !regions {
                choice.per_region.iter_mut().for_each(|p| *p = None);
            }
            choice
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::{generate, GenParams, Labels};
    use crate::rearrangement::{rearrangement, RearrangeParams};

    /// One to three objects moved: by up to 10 cm, or beside another object (pairs that
    /// were apart come into contact, so that their gaps are asked).
    fn random_moves(scene: &mut State, rng: &mut impl rand::Rng) {
        for _ in 0..rng.gen_range(1..=3) {
            let n = scene.objects().len();
            let i = rng.gen_range(0..n);
            let mut p = scene.pose(i);
            let (dx, dy) = (rng.gen_range(-0.1..0.1), rng.gen_range(-0.1..0.1));
            if rng.gen_bool(0.5) {
                let q = scene.pose(rng.gen_range(0..n));
                let a: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
                (p.x, p.y) = (q.x + 0.06 * a.cos(), q.y + 0.06 * a.sin());
            } else {
                (p.x, p.y) = (p.x + dx, p.y + dy);
            }
            scene.set_pose(i, p);
        }
    }

    /// Every candidate of the exact stream, compressed (bound, placement, affected set,
    /// compression distances), and the gaps and reaches it leaves.
    fn drained(scene: &State, cost: &Cost, kept: Vec<memory::Kept>) -> (Vec<String>, Vec<memory::Kept>) {
        use setup::Ordered;
        let setup = setup::Setup::new(scene, cost, 16);
        let mut stream = exact::enumerate_kept(&setup, scene.pusher(), false, kept);
        let mut out = Vec::new();
        while let Some((bound, k)) = stream.next_above(f64::NEG_INFINITY) {
            let c = stream.get(k);
            out.push(format!(
                "{bound:?} {} {:?} {:?} {:?} {:?} {:?}",
                c.dir, c.alpha, c.beta, c.max_travel, c.affected, c.dbar
            ));
        }
        (out, stream.into_kept())
    }

    /// Twin at the level of the candidates: every candidate compressed from the gaps and
    /// reaches resumed from the last state is the one compressed afresh, over walks of
    /// random moves on 8 random paper-like scenes. Not vacuous: thousands of candidates, and kept
    /// gaps are read. Catches a moved object's column (gaps into it) or row kept, and a
    /// moved object's reach kept.
    #[test]
    fn remembered_gaps_give_fresh_candidates() {
        use rand::SeedableRng;
        let mut compared = 0;
        for seed in 0..8u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let labels = [Labels::Unlabelled, Labels::Labelled, Labels::Mixed][seed as usize % 3];
            let cluster = [0.0, 0.5, 1.0][seed as usize / 3 % 3];
            let desc = generate(&GenParams { n: 30, regions: 3, labels, cluster, seed, ..GenParams::default() });
            let mut scene = State::new(&desc.unwrap()).unwrap();
            let mut memory = None;
            for _ in 0..4 {
                let Some(cost) = Cost::of(&scene) else { continue };
                let poses: Vec<[u64; 3]> = scene.poses().iter().map(|p| p.bits()).collect();
                let (warm, kept) = drained(&scene, &cost, memory::Memory::resume(memory.take(), &poses, 16));
                let (fresh, _) = drained(&scene, &cost, memory::Memory::resume(None, &poses, 16));
                assert_eq!(warm, fresh, "seed {seed}");
                compared += warm.len();
                memory = Some(memory::Memory::keep(poses, kept));
                random_moves(&mut scene, &mut rng);
            }
        }
        assert!(compared > 2000, "{compared} candidates");
    }

    /// Twin: through the scene's push memory (each decision resuming from the last),
    /// P, every P_j and the runners-up are those computed afresh, bit for bit, over walks
    /// of random moves (one to three objects at a time, some decisions on the same state,
    /// one with other directions) on 12 random rearrangements and paper-like scenes. Not
    /// vacuous: pushes are found and gaps kept. Catches a gap or reach of a moved object
    /// kept (its row, its column), a memory of other directions used, and answers kept
    /// from a state other than the last.
    #[test]
    fn remembered_pushes_are_fresh_ones() {
        use rand::{Rng, SeedableRng};
        let (mut found, mut held) = (0, 0);
        for seed in 0..12u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let mut scene = if seed % 2 == 0 {
                let density = [0.2, 0.4, 0.6][seed as usize / 2 % 3];
                let inst = rearrangement(&RearrangeParams { n: 30, density, seed, ..RearrangeParams::default() });
                State::new(&inst.unwrap().scene).unwrap()
            } else {
                let labels = [Labels::Unlabelled, Labels::Labelled, Labels::Mixed][seed as usize / 2 % 3];
                let desc = generate(&GenParams { n: 30, regions: 3, labels, seed, ..GenParams::default() });
                State::new(&desc.unwrap()).unwrap()
            };
            for step in 0..6 {
                if step > 0 && rng.gen_bool(0.8) {
                    random_moves(&mut scene, &mut rng);
                }
                let Some(cost) = Cost::of(&scene) else { continue };
                let directions = if step == 3 { 12 } else { 16 };
                let opts =
                    PushOptions { directions, alternatives: 3, parallel: step % 2 == 0, ..PushOptions::default() };
                let regions = step % 3 != 1;
                let warm = plan_remembering(&scene, &cost, &opts, regions, true);
                let fresh = plan_remembering(&scene, &cost, &opts, regions, false);
                assert_eq!(format!("{warm:?}"), format!("{fresh:?}"), "seed {seed} step {step}");
                found += warm.overall.is_some() as usize;
            }
            held += scene.cache().take_push_memory().map_or(0, |m| m.gaps_held());
        }
        assert!(found > 20 && held > 0, "{found} pushes, {held} gaps kept");
    }

    /// Twin: P and the runners-up without the P_j are [`plan_pushes`]' bit for bit, with
    /// every P_j `None`, on rearrangements and the paper's scenes, with and without
    /// runners-up. Not vacuous: pushes and runners-up are found. Catches a stream stopped
    /// above the worst kept push (a runner-up lost) and a region's best leaking in.
    #[test]
    fn the_overall_pushes_are_plan_pushes_own() {
        let mut scenes: Vec<State> = (1..=3)
            .map(|seed| {
                let inst = rearrangement(&RearrangeParams { n: 40, density: 0.3, seed, ..RearrangeParams::default() });
                State::new(&inst.unwrap().scene).unwrap()
            })
            .collect();
        for (seed, labels) in [(1, Labels::Unlabelled), (2, Labels::Labelled), (3, Labels::Mixed)] {
            let desc = generate(&GenParams { n: 40, regions: 3, labels, seed, ..GenParams::default() }).unwrap();
            scenes.push(State::new(&desc).unwrap());
        }
        let mut found = (0, 0);
        for scene in &scenes {
            let cost = Cost::of(scene).unwrap();
            for alternatives in [0, 3, 64] {
                let opts = PushOptions { alternatives, parallel: false, ..PushOptions::default() };
                let (all, overall) = (plan_pushes(scene, &cost, &opts), plan_overall_pushes(scene, &cost, &opts));
                assert_eq!(format!("{:?}", all.overall), format!("{:?}", overall.overall));
                assert_eq!(format!("{:?}", all.runners_up), format!("{:?}", overall.runners_up));
                assert!(
                    overall.per_region.len() == scene.regions().len() && overall.per_region.iter().all(Option::is_none)
                );
                found.0 += overall.overall.is_some() as usize;
                found.1 += overall.runners_up.len();
            }
        }
        assert!(found.0 >= 6 && found.1 > 0, "{found:?}");
    }
}

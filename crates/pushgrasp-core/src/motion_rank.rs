//! The greedy choice re-rated by the arm's real joint paths (beyond the paper; issue 21):
//! with `PlanOptions::motion_rerank` = K > 0, J_rate by time and the arm's joints known,
//! the K best candidates by the estimated rate ([`crate::duration`], the tip's Cartesian
//! timing) are rated again with the seconds of the joint path the arm would follow
//! ([`crate::arm::motion::step_motion`] from its joints), and the best of those is taken.
//! The estimate misses what the joints do: in 3D closed loops of TX90 N = 200 scenes, a
//! travel to a push that starts near the base took 6-7 s where the estimate said 2-3 s
//! (the arm changed IK branch on the way, its tip rising to 1.5 m), and choices by the
//! estimate took such pushes; `arm/motion.rs` no longer changes branch there where the
//! arm's own branch rises clear of the tops.
//! Building a path costs a few milliseconds, so only K of them are built.

use crate::cost::{progress_eps, Cost};
use crate::math::Real;
use crate::options::PlanOptions;
use crate::outcome::Outcome;
use crate::scene::{State, MEMBERSHIP_TOL};

/// What an outcome gains: its drop of J, plus `per_misplaced` per object it takes into its
/// region ([`crate::stragglers`]).
fn gain(scene: &State, cost: &Cost, o: &Outcome, opts: &PlanOptions, before: usize) -> Real {
    let counted = if opts.per_misplaced() > 0.0 {
        opts.per_misplaced() * (before as Real - crate::stragglers::misplaced(scene, &o.state) as Real)
    } else {
        0.0
    };
    cost.total - o.cost_after + counted
}

/// The best outcome among those that lower J: the `opts.motion_rerank` best by estimated
/// gain per second, then the best of them by gain per second of its joint path from
/// `joints` (ties to the earlier by estimate; a candidate whose path cannot be built is
/// left out). `None` when no candidate lowers J or none of the K has a path.
pub(crate) fn best_by_motion(
    scene: &State,
    cost: &Cost,
    outcomes: Vec<Outcome>,
    opts: &PlanOptions,
    joints: &[Real],
) -> Option<Outcome> {
    let arm = scene.reach().arm()?;
    let eps = progress_eps(cost.total);
    let before = (0..scene.objects().len()).filter(|&i| cost.share(i) > MEMBERSHIP_TOL).count();
    let mut rated: Vec<(Real, Real, Outcome)> = outcomes
        .into_iter()
        .filter(|o| o.cost_after < cost.total - eps)
        .map(|o| {
            let g = gain(scene, cost, &o, opts, before);
            (g / o.seconds.max(1e-12), g, o)
        })
        .collect();
    // Stable: ties keep the candidates' order.
    rated.sort_by(|a, b| b.0.total_cmp(&a.0));
    rated.truncate(opts.motion_rerank);
    let mut pick: Option<(Real, Outcome)> = None;
    for (_, g, o) in rated {
        let Ok(m) = crate::arm::motion::step_motion(arm, joints, &o.action, &opts.motion) else { continue };
        let r = g / m.duration().max(1e-12);
        if pick.as_ref().is_none_or(|(b, _)| r > *b) {
            pick = Some((r, o));
        }
    }
    pick.map(|p| p.1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::motion::{home_joints, step_motion};
    use crate::generate::{generate_tx90, GenParams};
    use crate::options::RateBy;
    use crate::outcome::{candidate_outcomes, ActionSet};
    use crate::simulate::KinematicModel;

    /// TX90 scenes (N = 12, seeds 1-3) and the states of their plans by time: at each, the
    /// re-rated choice with K = every candidate is the brute force's (the best gain per
    /// second of real joint path over every candidate that lowers J and has a path), and
    /// with K = 1 the estimate's own best (`outcome::best` by time). On some state the two
    /// differ, so the twin is not the estimate's choice in disguise.
    #[test]
    fn the_choice_is_the_best_by_real_joint_paths() {
        let mut differed = 0;
        for seed in 1..=3 {
            let p = GenParams { n: 12, regions: 2, seed, ..GenParams::default() };
            let scene = State::new(&generate_tx90(&p).unwrap()).unwrap();
            let arm = scene.reach().arm().unwrap();
            // Time alone, as the twin rates (no κ, no refill, which the arm's defaults add).
            let opts = PlanOptions {
                rate_by: Some(RateBy::Time),
                per_misplaced: Some(0.0),
                refill_runners_up: Some(false),
                record_time: false,
                parallel: false,
                ..PlanOptions::default()
            };
            let plan = crate::planner::plan(&scene, &opts, &KinematicModel);
            let mut state = scene.clone();
            let (mut ee, mut q) = (scene.home(), home_joints(arm, &scene.home()).unwrap());
            for step in &plan.steps {
                let cost = Cost::of(&state).unwrap();
                let all = candidate_outcomes(&state, &cost, &ee, &opts, &KinematicModel, ActionSet::WithRunnersUp);
                let eps = progress_eps(cost.total);
                let twin = all
                    .iter()
                    .filter(|o| o.cost_after < cost.total - eps)
                    .filter_map(|o| {
                        let m = step_motion(arm, &q, &o.action, &opts.motion).ok()?;
                        Some(((cost.total - o.cost_after) / m.duration(), o))
                    })
                    .fold(None, |acc: Option<(Real, &Outcome)>, (r, o)| match acc {
                        Some((b, _)) if b >= r => acc,
                        _ => Some((r, o)),
                    });
                let every = PlanOptions { motion_rerank: usize::MAX, ..opts.clone() };
                let chosen = best_by_motion(&state, &cost, all.clone(), &every, &q);
                assert_eq!(chosen.as_ref().map(|o| &o.action), twin.map(|t| &t.1.action), "seed {seed}");
                let one = PlanOptions { motion_rerank: 1, ..opts.clone() };
                let first = best_by_motion(&state, &cost, all.clone(), &one, &q).map(|o| o.action);
                let estimate = crate::outcome::best(all, cost.total, RateBy::Time).map(|o| o.action);
                assert_eq!(first, estimate, "seed {seed}");
                differed += usize::from(chosen.map(|o| o.action) != estimate);
                state.set_poses(&step.state);
                ee = step.action.end();
                q = step.motion.as_ref().unwrap().end().to_vec();
            }
        }
        assert!(differed > 0, "real joint paths never changed a choice");
    }
}

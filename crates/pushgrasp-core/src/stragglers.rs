//! The greedy choice with each object outside its region counted (beyond the paper; issue
//! 21): J sums distances, so an object a push leaves a few millimetres short of its
//! region's border counts as nearly done, yet it costs a whole further action (a grasp's
//! descents, rises and travel) to finish. With `PlanOptions::per_misplaced` = κ > 0 the
//! greedy step (H = 1) rates a candidate by `(ΔJ + κ Δm) / spent`, where m counts the
//! objects outside their assigned regions; only candidates that lower J are weighed, as
//! in [`crate::outcome`], so every plan still ends.

use crate::cost::{progress_eps, Cost};
use crate::math::Real;
use crate::options::PlanOptions;
use crate::outcome::Outcome;
use crate::scene::{State, MEMBERSHIP_TOL};

/// Objects of `poses` (a state of `scene`'s problem) outside their assigned regions.
pub(crate) fn misplaced(scene: &State, poses: &[crate::math::Pose]) -> usize {
    let mut s = scene.clone();
    s.set_poses(poses);
    Cost::of(&s).map_or(usize::MAX, |c| (0..poses.len()).filter(|&i| c.share(i) > MEMBERSHIP_TOL).count())
}

/// The best outcome by `(ΔJ + κ Δm) / spent` among those that lower J, ties to the earlier
/// candidate; with κ = 0 it is `outcome::best`'s choice.
pub(crate) fn best_counting(scene: &State, cost: &Cost, outcomes: Vec<Outcome>, opts: &PlanOptions) -> Option<Outcome> {
    let kappa = opts.per_misplaced();
    let eps = progress_eps(cost.total);
    let before = (0..scene.objects().len()).filter(|&i| cost.share(i) > MEMBERSHIP_TOL).count() as Real;
    let rate = |o: &Outcome| {
        let after = misplaced(scene, &o.state) as Real;
        (cost.total - o.cost_after + kappa * (before - after)) / o.spent(opts.rate_by()).max(1e-12)
    };
    let mut pick: Option<(Real, Outcome)> = None;
    for o in outcomes.into_iter().filter(|o| o.cost_after < cost.total - eps) {
        let r = rate(&o);
        if pick.as_ref().is_none_or(|(b, _)| r > *b) {
            pick = Some((r, o));
        }
    }
    pick.map(|p| p.1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Pose;
    use crate::plan::Action;

    /// Two boxes outside the region [0.5, 1] x [0.5, 1]: o0 0.3 m below it, o1 0.25 m.
    fn two_outside() -> State {
        let region = vec![[0.5, 0.5], [1.0, 0.5], [1.0, 1.0], [0.5, 1.0]];
        crate::scene::boxes_scene(0.05, &[[0.7, 0.2, 0.0], [0.9, 0.25, 0.0]], region, [0.2, 2.0])
    }

    /// An outcome moving object `i` to (x, y) with one metre of transit.
    fn moving(scene: &State, i: usize, x: Real, y: Real) -> Outcome {
        let mut state = scene.poses().to_vec();
        state[i] = Pose::new(x, y, 0.0);
        let mut s = scene.clone();
        s.set_poses(&state);
        let action = Action::Grasp { object: i, from: scene.pose(i), to: state[i] };
        Outcome { action, cost_after: crate::cost::cost(&s), state, transit: 1.0, seconds: 1.0, region: None }
    }

    /// A: o0 to 1 mm short of the border (J drops 0.299, no object in). B: o1 into the
    /// region (J drops 0.25, one object in). The paper's J_rate takes A; counting the
    /// object left outside at κ = 0.05 m takes B (0.30 > 0.299); at κ = 0.04 still A
    /// (0.29 < 0.299). κ = 0 is `outcome::best` exactly.
    #[test]
    fn an_object_left_short_of_its_region_counts() {
        let scene = two_outside();
        let cost = Cost::of(&scene).unwrap();
        let (a, b) = (moving(&scene, 0, 0.7, 0.499), moving(&scene, 1, 0.9, 0.6));
        assert!((cost.total - a.cost_after - 0.299).abs() < 1e-9 && (cost.total - b.cost_after - 0.25).abs() < 1e-9);
        let pick = |kappa: Real| {
            let opts = PlanOptions { per_misplaced: Some(kappa), ..PlanOptions::default() };
            best_counting(&scene, &cost, vec![a.clone(), b.clone()], &opts).unwrap().action
        };
        assert_eq!(pick(0.0), a.action);
        assert_eq!(pick(0.04), a.action);
        assert_eq!(pick(0.05), b.action);
        let paper = crate::outcome::best(vec![a.clone(), b.clone()], cost.total, crate::options::RateBy::Transit);
        assert_eq!(paper.unwrap().action, pick(0.0));
        assert_eq!((misplaced(&scene, &a.state), misplaced(&scene, &b.state)), (2, 1));
    }

    /// Only actions that lower J are weighed: one that takes an object in while pushing
    /// another further out (J rises) is never chosen, however many it counts.
    #[test]
    fn j_must_still_drop() {
        let scene = two_outside();
        let cost = Cost::of(&scene).unwrap();
        let mut rise = moving(&scene, 1, 0.9, 0.6);
        rise.state[0] = Pose::new(0.7, -0.5, 0.0);
        let mut s = scene.clone();
        s.set_poses(&rise.state);
        rise.cost_after = crate::cost::cost(&s);
        assert!(rise.cost_after > cost.total);
        let opts = PlanOptions { per_misplaced: Some(10.0), ..PlanOptions::default() };
        assert!(best_counting(&scene, &cost, vec![rise.clone()], &opts).is_none());
        let small = moving(&scene, 0, 0.7, 0.21);
        assert_eq!(best_counting(&scene, &cost, vec![rise, small.clone()], &opts).unwrap().action, small.action);
    }
}

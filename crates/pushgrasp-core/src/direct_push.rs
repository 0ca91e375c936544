//! Pushes in full regions (issue 22): which pushes the full-region layer (`rearrange.rs`)
//! takes, and which it plays in physics at all.
//!
//! **Which it takes.** A push is *direct* when its simulated outcome leaves more objects in
//! their assigned regions and, where every region holds one object (a rearrangement,
//! [`unit_regions`]), also lowers [`remaining`] (the objects that must still move plus a
//! minimum feedback vertex set of the closed dependency graph) by at least one, as every
//! direct grasp does. A push that sets one object in place but shoves another across a goal
//! still to be filled costs a buffer move later: with the count alone the full planner took
//! 110 actions on a rearrangement grasps alone sort in 103 (docs/results/rearrange.md).
//!
//! **Which it plays.** In a rearrangement, of the push planner's pushes P alone
//! (`ActionSet::FullRegions`; no P_j, no runners-up): finding every P_j draws the push
//! planner's candidate stream down to the progress threshold (a region whose object no push
//! helps holds the floor there), 87% of an n = 200 plan's time, and the 64 runners-up' pool
//! most of the rest. Measured on `bench rearrange`'s n = 100 instances (session 19,
//! docs/results/rearrange.md): with P, every P_j and the runners-up the layer took more
//! actions than grasps alone on 4 of 15 (1589 in all against 1597), 3-4 s CPU a plan; with P
//! and the runners-up, none more (1593), 1.1-2.6 s; with P alone, none more (the grasps'
//! counts), 0.4-0.7 s, and 4.5 s at n = 200 against 36-39 s.
//!
//! In a dense rearrangement every push's neighbourhood
//! (`PhysicsOptions::neighbourhood_radii`) covers the table, so each grasp changes every
//! push's members and `Rapier`'s cache never hits: playing P, every P_j and the runners-up
//! was 95% of a full n = 100 plan's time. So a push is played only if the kinematic model,
//! each moved object translated along the push (`Push::moved`), predicts it direct: in a
//! rearrangement, that it puts at least two more objects in place, or one and lowers
//! [`remaining`] with a model J_rate above the best direct grasp's exact one (such a push
//! does what that grasp does; the layer takes the better rate, ties to the grasp).
//! Elsewhere every push is played, as before: there regions are few and rarely full, and
//! the model's count dropped pushes physics found direct (TX90 labelled N = 50, 2 cm cubes,
//! seed 1: 133.5 s of arm motion against 130.3 s). Under the kinematic model as simulator
//! the layer's choice is the same as with P played whatever the model says (the twin in
//! `planner.rs`);
//! under physics the filter loses pushes physics would have found direct or faster where
//! the model did not: a measured rule, not an exact one.

use crate::cost::Cost;
use crate::dependency::{in_place, Dependencies};
use crate::feedback::feedback_vertex_set;
use crate::grasp::GraspChoice;
use crate::math::{Pose, Real};
use crate::plan::Action;
use crate::push::Push;
use crate::scene::State;
use std::cell::OnceCell;

/// The objects that must move (the closed dependency graph's `moving`) plus a minimum
/// feedback vertex set of that graph, for the scene's objects at `poses`: what TRLB's
/// bound counts of the actions still to come.
pub(crate) fn remaining(scene: &State, cost: &Cost, poses: &[Pose]) -> usize {
    let mut state = scene.clone();
    state.set_poses(poses);
    let deps = Dependencies::of(&state, cost, true);
    deps.moving.iter().filter(|&&m| m).count() + feedback_vertex_set(&deps.succ).vertices.len()
}

/// A state's [`remaining`], computed at most once for all the pushes of a decision.
pub(crate) struct Before<'a> {
    scene: &'a State,
    cost: &'a Cost,
    remaining: OnceCell<usize>,
}

impl<'a> Before<'a> {
    /// The scene's current state.
    pub(crate) fn new(scene: &'a State, cost: &'a Cost) -> Self {
        Before { scene, cost, remaining: OnceCell::new() }
    }

    /// Whether objects at `poses` (after a push) leave fewer actions to come, by [`remaining`].
    pub(crate) fn pays(&self, poses: &[Pose]) -> bool {
        let before = *self.remaining.get_or_init(|| remaining(self.scene, self.cost, self.scene.poses()));
        remaining(self.scene, self.cost, poses) < before
    }
}

/// Whether every region holds one object (a rearrangement), where a push must also lower
/// [`remaining`] to be direct. Elsewhere (the paper's labelled scenes: a few regions of many
/// slots) raising the count is enough: there [`remaining`]'s rule cost actions
/// (`bench push-speedup --quick` labelled N = 20, 40: 17 and 29 actions against 15 and 28).
pub(crate) fn unit_regions(scene: &State) -> bool {
    scene.regions().iter().all(|r| r.capacity.iter().sum::<usize>() == 1)
}

/// The poses the kinematic model predicts after `push`, and its net gain of objects in place.
fn predicted(scene: &State, cost: &Cost, push: &Push) -> (Vec<Pose>, isize) {
    let mut poses = scene.poses().to_vec();
    let mut gained = 0isize;
    for &(i, along) in &push.moved {
        let now = scene.pose(i);
        let then = &mut poses[i];
        (then.x, then.y) = (now.x + push.direction.x * along, now.y + push.direction.y * along);
        gained += in_place(scene, cost, i, then) as isize - in_place(scene, cost, i, &now) as isize;
    }
    (poses, gained)
}

/// Of a decision's tagged pushes, those the full-region layer plays (see the file's
/// docs), every tag of a kept push kept, in the given order; `spent` is what an action
/// costs by the run's `rate_by`.
pub(crate) fn to_play<'a>(
    scene: &State,
    cost: &Cost,
    grasps: &GraspChoice,
    pushes: Vec<(Option<usize>, &'a Push)>,
    spent: &dyn Fn(&Action) -> Real,
) -> Vec<(Option<usize>, &'a Push)> {
    let action = |q: &Push| Action::Push { start: q.start, direction: q.direction, distance: q.distance };
    let rate = |q: &Push| q.reduction / spent(&action(q)).max(1e-12);
    let floor = grasps
        .overall
        .iter()
        .chain(grasps.per_region.iter().flatten())
        .filter(|g| !in_place(scene, cost, g.object, &g.from) && in_place(scene, cost, g.object, &g.to))
        .map(|g| {
            (cost.total - g.cost_after) / spent(&Action::Grasp { object: g.object, from: g.from, to: g.to }).max(1e-12)
        })
        .fold(Real::NEG_INFINITY, Real::max);
    if !unit_regions(scene) {
        return pushes;
    }
    let before = Before::new(scene, cost);
    let mut verdicts: Vec<(Action, bool)> = Vec::new();
    pushes
        .into_iter()
        .filter(|(_, q)| {
            let a = action(q);
            if let Some((_, v)) = verdicts.iter().find(|(b, _)| *b == a) {
                return *v;
            }
            let (poses, gained) = predicted(scene, cost, q);
            let v = gained >= 2 || (gained == 1 && rate(q) > floor && before.pays(&poses));
            verdicts.push((a, v));
            v
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Point, Vector};

    /// One 5 cm box at (x, 0), its region the square [0.5, 1] x [-0.25, 0.25].
    fn one_box(x: f64) -> State {
        crate::scene::boxes_scene(
            0.05,
            &[[x, 0.0, 0.0]],
            vec![[0.5, -0.25], [1.0, -0.25], [1.0, 0.25], [0.5, 0.25]],
            [0.1, 2.0],
        )
    }

    fn push_by(along: f64) -> Push {
        Push {
            start: Point::new(0.0, 0.0),
            direction: Vector::x(),
            distance: along,
            reduction: 0.0,
            focused_reduction: 0.0,
            moved: vec![(0, along)],
        }
    }

    /// Into its region: a gain of one; short of it or past it: none; out of it: a loss.
    /// Catches a gain read from the push's start or the object's current pose only.
    #[test]
    fn the_models_gain_counts_objects_moved_into_place() {
        let outside = one_box(0.3);
        let cost = Cost::of(&outside).unwrap();
        let gain = |s: &State, along: f64| predicted(s, &Cost::of(s).unwrap(), &push_by(along)).1;
        assert_eq!(gain(&outside, 0.3), 1, "0.3 -> 0.6, inside");
        assert_eq!(gain(&outside, 0.1), 0, "0.3 -> 0.4, still outside");
        assert_eq!(gain(&outside, 0.8), 0, "0.3 -> 1.1, past it");
        let (poses, _) = predicted(&outside, &cost, &push_by(0.3));
        assert!((poses[0].x - 0.6).abs() < 1e-12 && poses[0].y == 0.0);
        let inside = one_box(0.7);
        assert_eq!(gain(&inside, 0.1), 0, "in place before and after");
        assert_eq!(gain(&inside, 0.5), -1, "pushed out");
    }
}

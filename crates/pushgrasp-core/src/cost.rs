//! The sorting cost J (paper Eq. cost, notes 1-4): per category, an optimal
//! capacity-respecting assignment of objects to regions, summing point-to-region distances.

use crate::math::{Pose, Real};
use crate::scene::State;
use crate::transport::Transport;

/// J of a state with its optimal assignment, one transportation problem per category.
#[derive(Clone, Debug)]
pub struct Cost {
    /// J.
    pub total: Real,
    /// The region each object is assigned to.
    pub region: Vec<usize>,
    /// Row-major N x T point-to-region distances; +inf to a region with no capacity for
    /// the object's category (J never assigns it there).
    pub dist: Vec<Real>,
    /// Per category: its objects (scene indices) and its solved problem (crate-private:
    /// the solver's state is no part of J's API; `move_deltas` is what callers use of it).
    pub(crate) categories: Vec<(Vec<usize>, Transport)>,
}

impl Cost {
    /// Evaluates J for the scene's current poses. `None` only when a category has more
    /// objects than the capacities hold (which a validated scene never has).
    pub fn of(scene: &State) -> Option<Cost> {
        let t = scene.regions().len();
        let n = scene.objects().len();
        let mut dist = Vec::with_capacity(n * t);
        for (o, pose) in scene.objects().iter().zip(scene.poses()) {
            let p = pose.point();
            // A region with no room for the category is a dead end of every augmenting path
            // (it never holds such an object), so its distance is never read: skipped, which
            // in a labelled scene is all but one of T.
            dist.extend(scene.regions().iter().map(|r| {
                if r.capacity[o.category] > 0 {
                    r.polygon.distance(&p)
                } else {
                    Real::INFINITY
                }
            }));
        }
        let mut members: Vec<Vec<usize>> = vec![Vec::new(); scene.categories()];
        for (i, o) in scene.objects().iter().enumerate() {
            members[o.category].push(i);
        }
        let mut region = vec![0; n];
        let mut categories = Vec::new();
        let mut total = 0.0;
        for (k, idx) in members.into_iter().enumerate() {
            if idx.is_empty() {
                continue;
            }
            let d: Vec<Real> = idx.iter().flat_map(|&i| dist[i * t..(i + 1) * t].iter().copied()).collect();
            let cap: Vec<usize> = scene.regions().iter().map(|r| r.capacity[k]).collect();
            let tr = Transport::solve(d, &cap)?;
            for (q, &i) in idx.iter().enumerate() {
                region[i] = tr.assign[q];
            }
            total += tr.cost;
            categories.push((idx, tr));
        }
        Some(Cost { total, region, dist, categories })
    }

    /// The distance of object `i` to its assigned region (its share of J).
    pub fn share(&self, i: usize) -> Real {
        let t = self.dist.len() / self.region.len().max(1);
        self.dist[i * t + self.region[i]]
    }

    /// For every object i and region j, the exact change of J when i's distances become 0
    /// to j (it is set down there) and +inf elsewhere: row-major N x T.
    pub fn move_deltas(&self) -> Vec<Real> {
        let n = self.region.len();
        let t = self.dist.len().checked_div(n).unwrap_or(0);
        let mut out = vec![Real::INFINITY; n * t];
        for (idx, tr) in &self.categories {
            let d = tr.move_deltas();
            for (q, &i) in idx.iter().enumerate() {
                out[i * t..(i + 1) * t].copy_from_slice(&d[q * t..(q + 1) * t]);
            }
        }
        out
    }
}

/// How much J must drop for a move to count as progress: a billionth of J, and 1e-15 m
/// so that rounding never does. Relative, so that a scene's scale does not decide what
/// counts (it was 1e-9 max(1, J), an absolute 1e-9 m below J = 1). The number of moves
/// stays finite: each leaves J below (1 - 1e-9) of what it was, and J <= 1e-9 means sorted
/// (every object within the 1e-9 m membership tolerance of its region).
pub fn progress_eps(j: Real) -> Real {
    1e-9 * j + 1e-15
}

/// The least drop of J (m) a push must make to count as progress, unless it leaves the
/// state sorted ([`is_sorted`]): 0.1 mm, a tenth of the arm's 1 mm on a push's path (FORMATS.md)
/// and the simulator's own precision (its final separation leaves overlaps up to 0.1 mm).
/// A push is a bar swept through objects, and a fixed relative drop let two pushes
/// alternate, each lowering J by 29%, J halving every two actions to micrometres and never
/// reaching sorted (fuzz seed 7494, docs/results/fuzz.md): counted this way, a plan takes
/// at most J / 0.1 mm + 1 pushes. Grasps set objects down exactly and count by
/// [`progress_eps`] alone.
pub const PUSH_PROGRESS: Real = 1e-4;

/// Whether an action taking J from `before` to `after` is progress: J drops by more than
/// [`progress_eps`], and for a push (`push`) by at least [`PUSH_PROGRESS`] too unless the
/// state it leaves is sorted (`sorted`, asked only then: [`is_sorted`] of that state, the
/// rule by which a plan ends solved; J <= 1e-9 implies it, but N objects each within the
/// 1e-9 m tolerance may sum to more).
pub fn is_progress(before: Real, after: Real, push: bool, sorted: impl FnOnce() -> bool) -> bool {
    after < before - progress_eps(before) && (!push || before - after >= PUSH_PROGRESS || sorted())
}

/// [`is_sorted`] of `scene` with the objects at `poses`.
pub(crate) fn sorted_at(scene: &State, poses: &[Pose]) -> bool {
    let mut after = scene.clone();
    after.set_poses(poses);
    is_sorted(&after)
}

/// J of the scene's current state.
pub fn cost(scene: &State) -> Real {
    Cost::of(scene).map_or(Real::INFINITY, |c| c.total)
}

/// Whether the state is sorted: every reference point in exactly one region, capacities kept.
pub fn is_sorted(scene: &State) -> bool {
    let mut count = vec![vec![0usize; scene.categories()]; scene.regions().len()];
    for (o, pose) in scene.objects().iter().zip(scene.poses()) {
        let p = pose.point();
        let mut inside =
            scene.regions().iter().enumerate().filter(|(_, r)| r.polygon.distance(&p) <= crate::scene::MEMBERSHIP_TOL);
        match (inside.next(), inside.next()) {
            (Some((j, _)), None) => count[j][o.category] += 1,
            _ => return false,
        }
    }
    scene.regions().iter().zip(&count).all(|(r, c)| c.iter().zip(&r.capacity).all(|(n, cap)| n <= cap))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A push counts only if it lowers J by 0.1 mm or leaves it sorted (seed 7494's pushes
    /// lowered J by 29% each, down to micrometres); a grasp by the relative threshold
    /// alone. Catches a push rule read by the relative threshold only, one without the
    /// sorted exception, and one that holds grasps to it too.
    #[test]
    fn a_push_must_lower_j_by_a_tenth_of_a_millimetre() {
        let is_progress = |before, after, push| is_progress(before, after, push, || after <= 1e-9);
        for (before, after, push, counts) in [
            (1e-3, 0.8e-3, true, true),
            (1e-3, 0.95e-3, true, false),
            (1e-3, 0.95e-3, false, true),
            (5e-5, 1e-10, true, true),
            (5e-5, 2e-5, true, false),
            (5e-5, 2e-5, false, true),
            (1.0, 1.0 - 0.99e-4, true, false),
            (1.0, 1.0 - 1.01e-4, true, true),
            (1e-3, 1e-3, false, false),
            (2e-4, 1e-9, true, true),
        ] {
            assert_eq!(is_progress(before, after, push), counts, "{before} -> {after}, push {push}");
        }
    }

    /// The push rule's sorted exception is the plan's own rule (`is_sorted`), not J <= 1e-9:
    /// three boxes each 0.9 nm outside the region's border are sorted (within the 1e-9 m
    /// tolerance) though J is 2.7e-9, so a push that leaves them so, from one 50 um
    /// outside, counts though it lowers J by less than 0.1 mm; the same push leaving one
    /// 2 nm out does not. Fails with the exception read as J <= 1e-9 (as it was).
    #[test]
    fn a_push_that_sorts_counts_by_the_plans_own_rule() {
        let square = vec![[0.5, -0.25], [1.0, -0.25], [1.0, 0.25], [0.5, 0.25]];
        let row = |first: Real| -> State {
            let x = |out: Real| 0.5 - out;
            crate::scene::boxes_scene(
                0.05,
                &[[x(first), -0.1, 0.0], [x(0.9e-9), 0.0, 0.0], [x(0.9e-9), 0.1, 0.0]],
                square.clone(),
                [0.1, 2.0],
            )
        };
        let before = cost(&row(5e-5));
        for (first, counts) in [(0.9e-9, true), (2e-9, false)] {
            let after = row(first);
            assert!(cost(&after) > 1e-9 && is_sorted(&after) == counts);
            let j = cost(&after);
            assert!(before - j < PUSH_PROGRESS);
            assert_eq!(is_progress(before, j, true, || sorted_at(&after, after.poses())), counts, "{first}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]
        /// Twin: J, the assignment and the move deltas are those of every category solved
        /// on all its distances (a region without room for it included), bit for bit, on
        /// mixed labels and on labelled rearrangements.
        #[test]
        fn skipping_regions_without_room_changes_nothing(seed in 0u64..1000, n in 2usize..30, labelled in any::<bool>()) {
            let scene = if labelled {
                let p = crate::rearrangement::RearrangeParams { n, density: 0.4, seed, ..Default::default() };
                State::new(&crate::rearrangement::rearrangement(&p).expect("separable").scene).expect("valid")
            } else {
                crate::scene::crowded_scene(seed, n, 1 + seed as usize % 4, 0.5)
            };
            let c = Cost::of(&scene).expect("feasible");
            let t = scene.regions().len();
            let deltas = c.move_deltas();
            let mut total = 0.0;
            for (idx, tr) in &c.categories {
                let k = scene.objects()[idx[0]].category;
                let d: Vec<Real> = idx
                    .iter()
                    .flat_map(|&i| scene.regions().iter().map(move |r| (i, r)))
                    .map(|(i, r)| r.polygon.distance(&scene.pose(i).point()))
                    .collect();
                let cap: Vec<usize> = scene.regions().iter().map(|r| r.capacity[k]).collect();
                let full = Transport::solve(d, &cap).expect("feasible");
                prop_assert_eq!(&full.assign, &tr.assign);
                prop_assert_eq!(full.cost.to_bits(), tr.cost.to_bits());
                let fd = full.move_deltas();
                for (q, &i) in idx.iter().enumerate() {
                    for j in 0..t {
                        prop_assert_eq!(fd[q * t + j].to_bits(), deltas[i * t + j].to_bits(), "object {} region {}", i, j);
                    }
                }
                total += full.cost;
            }
            prop_assert_eq!(total.to_bits(), c.total.to_bits());
        }
    }
}

//! The sorting cost J (paper Eq. cost, notes 1-4): per category, an optimal
//! capacity-respecting assignment of objects to regions, summing point-to-region distances.

use crate::math::Real;
use crate::scene::Scene;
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
    /// Per category: its objects (scene indices) and its solved problem.
    pub categories: Vec<(Vec<usize>, Transport)>,
}

impl Cost {
    /// Evaluates J for the scene's current poses. `None` only when a category has more
    /// objects than the capacities hold (which a validated scene never has).
    pub fn of(scene: &Scene) -> Option<Cost> {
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

/// J of the scene's current state.
pub fn cost(scene: &Scene) -> Real {
    Cost::of(scene).map_or(Real::INFINITY, |c| c.total)
}

/// Whether the state is sorted: every reference point in exactly one region, capacities kept.
pub fn is_sorted(scene: &Scene) -> bool {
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

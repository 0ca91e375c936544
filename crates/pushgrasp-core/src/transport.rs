//! The transportation problem behind J (paper Eq. cost; notes 1-4, 6): assign n objects to
//! T regions of capacities `cap`, minimising summed distances, exactly.
//!
//! Successive shortest augmenting paths. Because T is small, the residual graph is kept
//! compressed to the regions: the edge x -> y costs the cheapest reassignment of an object
//! now in x to y, `min_o d(o,y) - d(o,x)`, kept in lazily-cleaned heaps. Inserting an object
//! is a Bellman-Ford over T nodes, so a category of n objects costs O(n (T^3 + T^2 log n)).
//!
//! [`Transport::move_deltas`] gives the exact change of the optimum when one object's row of
//! distances is replaced by "0 to region j'": the grasp planner's exact J after a move
//! (note 6), from shortest paths in the optimal solution's residual graph.

use crate::math::Real;
use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

#[derive(Clone, Copy, Debug, PartialEq)]
struct Key(Real);
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Key {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// An optimal solution of one transportation problem.
#[derive(Clone, Debug)]
pub struct Transport {
    t: usize,
    /// Row-major n x t distances.
    d: Vec<Real>,
    cap: Vec<usize>,
    load: Vec<usize>,
    /// The region each object is assigned to.
    pub assign: Vec<usize>,
    /// The optimal value.
    pub cost: Real,
}

/// Improvements smaller than this (relative) are rounding, not progress; it keeps
/// Bellman-Ford from chasing zero-cost cycles made by rounding.
const SLACK: Real = 1e-12;

/// Whether `c` improves on `old` by more than rounding (an unreached `old` is always improved).
fn improves(c: Real, old: Real) -> bool {
    improves_by(c, old, SLACK)
}

/// [`improves`] with the relative rounding allowance `slack`.
fn improves_by(c: Real, old: Real, slack: Real) -> bool {
    c < old && (old == Real::INFINITY || c < old - slack * (1.0 + old.abs()))
}

/// Bellman-Ford over the T regions from the entry distances in `dist`, along the edges
/// `tops[x * t + y]` (the cheapest reassignment from x to y), recording predecessors.
fn relax(t: usize, tops: &[Option<(Real, usize)>], dist: &mut [Real], pred: &mut [usize], slack: Real) {
    for _ in 0..t {
        let mut changed = false;
        for x in 0..t {
            for y in 0..t {
                if let Some((w, _)) = tops[x * t + y] {
                    let c = dist[x] + w;
                    if improves_by(c, dist[y], slack) {
                        dist[y] = c;
                        pred[y] = x;
                        changed = true;
                    }
                }
            }
        }
        if !changed {
            break;
        }
    }
}

/// The shortest path's edges `(x, y)` from the root (where the new object enters) to
/// `b`, walking `pred` back from `b`, and the root.
/// `None` when the walk would come back to a region (the predecessors hold a cycle): a
/// path through T regions has at most T - 1 edges.
fn walk(pred: &[usize], b: usize) -> Option<(usize, Vec<(usize, usize)>)> {
    let mut path = Vec::new();
    let mut y = b;
    while pred[y] != usize::MAX {
        if path.len() + 1 >= pred.len() {
            return None;
        }
        path.push((pred[y], y));
        y = pred[y];
    }
    Some((y, path))
}

impl Transport {
    /// Solves the problem with row-major distances `d` (n x t) and capacities `cap`.
    /// `None` when the capacities cannot hold the n objects.
    pub fn solve(d: Vec<Real>, cap: &[usize]) -> Option<Transport> {
        let t = cap.len();
        let n = d.len().checked_div(t).unwrap_or(0);
        if cap.iter().fold(0usize, |a, &c| a.saturating_add(c)) < n {
            return None;
        }
        let cap: Vec<usize> = cap.iter().map(|&c| c.min(n)).collect();
        let mut s = Transport { t, d, cap, load: vec![0; t], assign: vec![usize::MAX; n], cost: 0.0 };
        if n == 1 {
            // One object (each category of a labelled scene): the nearest open region, what
            // the insertion gives with no edges, without its T^2 heaps and tops.
            let b = s.open_nearest(&s.d);
            s.assign[0] = b;
            s.load[b] = 1;
            s.cost = s.d[b];
            return Some(s);
        }
        s.insert_all();
        Some(s)
    }

    /// Every object inserted in turn by shortest augmenting paths.
    fn insert_all(&mut self) {
        let (t, n) = (self.t, self.len());
        let s = self;
        let mut heaps: Vec<BinaryHeap<Reverse<(Key, u32)>>> = vec![BinaryHeap::new(); t * t];
        let mut dist = vec![0.0; t];
        let mut pred = vec![usize::MAX; t];
        for i in 0..n {
            s.insert(i, &mut heaps, &mut dist, &mut pred);
        }
        s.cost = (0..n).map(|i| s.d[i * t + s.assign[i]]).sum();
    }

    /// The region with spare capacity at the least `dist` (the first of equal ones).
    fn open_nearest(&self, dist: &[Real]) -> usize {
        (0..self.t)
            .filter(|&b| self.load[b] < self.cap[b])
            .min_by(|&a, &b| dist[a].total_cmp(&dist[b]).then(a.cmp(&b)))
            .expect("capacity was checked")
    }

    /// The number of objects assigned.
    pub fn len(&self) -> usize {
        self.assign.len()
    }

    /// Whether no object is assigned.
    pub fn is_empty(&self) -> bool {
        self.assign.is_empty()
    }

    fn dist(&self, o: usize, x: usize) -> Real {
        self.d[o * self.t + x]
    }

    /// The cheapest object in region x to move to y, cleaning stale heap entries.
    fn top(&self, heaps: &mut [BinaryHeap<Reverse<(Key, u32)>>], x: usize, y: usize) -> Option<(Real, usize)> {
        let h = &mut heaps[x * self.t + y];
        while let Some(&Reverse((Key(k), o))) = h.peek() {
            if self.assign[o as usize] == x {
                return Some((k, o as usize));
            }
            h.pop();
        }
        None
    }

    fn push_entries(&self, heaps: &mut [BinaryHeap<Reverse<(Key, u32)>>], o: usize) {
        let x = self.assign[o];
        for y in (0..self.t).filter(|&y| y != x) {
            heaps[x * self.t + y].push(Reverse((Key(self.dist(o, y) - self.dist(o, x)), o as u32)));
        }
    }

    fn insert(
        &mut self,
        i: usize,
        heaps: &mut [BinaryHeap<Reverse<(Key, u32)>>],
        dist: &mut [Real],
        pred: &mut [usize],
    ) {
        let t = self.t;
        let mut tops = vec![None; t * t];
        for x in 0..t {
            for y in (0..t).filter(|&y| y != x) {
                tops[x * t + y] = self.top(heaps, x, y);
            }
        }
        // Relaxation only accepts improvements beyond rounding, so the predecessors form a
        // tree rooted where i enters, and the walk reaches the root. Should rounding still
        // make a cycle, relax again with a coarser slack; failing that (never seen), i
        // enters the open region nearest to it, which keeps the loads right.
        let mut walked = None;
        for slack in [SLACK, 1e3 * SLACK, 1e6 * SLACK] {
            for x in 0..t {
                dist[x] = self.dist(i, x);
                pred[x] = usize::MAX;
            }
            relax(t, &tops, dist, pred, slack);
            let b = self.open_nearest(dist);
            if let Some((root, path)) = walk(pred, b) {
                walked = Some((b, root, path));
                break;
            }
        }
        let (b, y, path) = walked.unwrap_or_else(|| {
            debug_assert!(false, "predecessor cycles at every slack");
            let here: Vec<Real> = (0..t).map(|x| self.dist(i, x)).collect();
            let b = self.open_nearest(&here);
            (b, b, Vec::new())
        });
        let moves: Vec<(usize, usize)> =
            path.iter().map(|&(x, y)| (tops[x * t + y].expect("a relaxed edge has an object").1, y)).collect();
        self.assign[i] = y;
        for &(o, to) in &moves {
            self.assign[o] = to;
        }
        self.load[b] += 1;
        self.push_entries(heaps, i);
        for &(o, _) in &moves {
            self.push_entries(heaps, o);
        }
    }

    /// For every object i and region j', the exact change of the optimum when object i's
    /// distances become 0 to j' and +inf elsewhere: `delta[i * t + j']`.
    ///
    /// That is the cycle i -> j' ~> a -> i in the residual graph, a = i's region: an object
    /// set down in j' takes one of j''s slots, which pushes a chain of reassignments that
    /// ends in the slot i frees. (i's own edges, which the move replaces, leave its region,
    /// so no such path uses them.)
    pub fn move_deltas(&self) -> Vec<Real> {
        let (t, n) = (self.t, self.len());
        let s = t; // the sink node
                   // Only regions holding an object (edges out) or with room (an edge to the sink)
                   // can be reached: the others keep d = inf, so the sweeps skip them, in the same
                   // order, with the same result (a labelled scene's category has at most two).
        let active: Vec<usize> = (0..t).filter(|&x| self.load[x] > 0 || self.load[x] < self.cap[x]).collect();
        // The cheapest reassignment cost per pair of active regions, by their place in
        // `active` (a T x T table per category was most of a labelled N = 200 decision's
        // grasp planning: 200 categories of 200 regions each, two of them active).
        let m = active.len();
        let mut at = vec![usize::MAX; t];
        for (k, &x) in active.iter().enumerate() {
            at[x] = k;
        }
        let mut best = vec![Real::INFINITY; m * m];
        for o in 0..n {
            let x = at[self.assign[o]];
            for (k, &y) in active.iter().enumerate().filter(|&(k, _)| k != x) {
                let e = &mut best[x * m + k];
                *e = e.min(self.dist(o, y) - self.dist(o, active[x]));
            }
        }
        // Shortest path lengths into `a` from every node. Object i's own edges, which its
        // move replaces, all leave `a`, and no shortest path into `a` leaves it (there are
        // no negative cycles in an optimal solution's residual graph), so one solve per
        // region serves every object in it.
        let to_region = |a: usize| -> Vec<Real> {
            #[cfg(test)]
            SOLVES.with(|c| c.set(c.get() + 1));
            let mut d = vec![Real::INFINITY; t + 1];
            d[a] = 0.0;
            for _ in 0..=t {
                let mut changed = false;
                for (kx, &x) in active.iter().enumerate() {
                    let mut c = Real::INFINITY;
                    for (ky, &y) in active.iter().enumerate().filter(|&(ky, _)| ky != kx) {
                        c = c.min(best[kx * m + ky] + d[y]);
                    }
                    if self.load[x] < self.cap[x] {
                        c = c.min(d[s]);
                    }
                    if improves(c, d[x]) {
                        d[x] = c;
                        changed = true;
                    }
                }
                let c = active.iter().filter(|&&y| self.load[y] > 0).map(|&y| d[y]).fold(Real::INFINITY, Real::min);
                if improves(c, d[s]) {
                    d[s] = c;
                    changed = true;
                }
                if !changed {
                    break;
                }
            }
            d
        };
        let mut delta = vec![Real::INFINITY; n * t];
        // Regions no object is in have nobody to give a delta to.
        for a in (0..t).filter(|&a| self.load[a] > 0) {
            let sp = to_region(a);
            for o in (0..n).filter(|&o| self.assign[o] == a) {
                for j in 0..t {
                    delta[o * t + j] = sp[j] - self.dist(o, a);
                }
            }
        }
        delta
    }
}

#[cfg(test)]
thread_local! {
    /// Shortest-path solves `move_deltas` made on this thread.
    static SOLVES: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

#[cfg(test)]
mod tests {
    use super::*;
    use pathfinding::kuhn_munkres::kuhn_munkres_min;
    use pathfinding::matrix::Matrix;
    use proptest::prelude::*;

    /// Hungarian method on capacity-expanded slots, in integer nanometres.
    pub(crate) fn hungarian(d: &[Real], cap: &[usize]) -> Real {
        let t = cap.len();
        let n = d.len() / t;
        if n == 0 {
            return 0.0;
        }
        let slots: Vec<usize> = (0..t).flat_map(|j| std::iter::repeat_n(j, cap[j].min(n))).collect();
        let m = Matrix::from_fn(n, slots.len(), |(i, s)| (d[i * t + slots[s]] * 1e9).round() as i64);
        let (total, _) = kuhn_munkres_min(&m);
        total as Real * 1e-9
    }

    fn problem() -> impl Strategy<Value = (Vec<Real>, Vec<usize>)> {
        (1usize..5, 0usize..14).prop_flat_map(|(t, n)| {
            (
                proptest::collection::vec(prop_oneof![Just(0.0), 0.0..3.0f64], n * t),
                proptest::collection::vec(0usize..6, t),
            )
                .prop_map(move |(d, mut cap)| {
                    let short = n.saturating_sub(cap.iter().sum());
                    cap[0] += short;
                    (d, cap)
                })
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        /// Twin: one object's shortcut gives the insertion's assignment and cost, bit for bit
        /// (ties, zero capacities and equal distances included).
        #[test]
        fn one_object_matches_insertion(t in 1usize..8, d in proptest::collection::vec(prop_oneof![Just(0.0), Just(1.0), 0.0..3.0f64], 8), mut cap in proptest::collection::vec(0usize..3, 8)) {
            let (d, cap) = (d[..t].to_vec(), { if cap[..t].iter().all(|&c| c == 0) { cap[t - 1] = 1; } cap[..t].to_vec() });
            let fast = Transport::solve(d.clone(), &cap).unwrap();
            let mut slow = Transport { t, d, cap: cap.iter().map(|&c| c.min(1)).collect(), load: vec![0; t], assign: vec![usize::MAX; 1], cost: 0.0 };
            slow.insert_all();
            prop_assert_eq!(&fast.assign, &slow.assign);
            prop_assert_eq!(&fast.load, &slow.load);
            prop_assert_eq!(fast.cost.to_bits(), slow.cost.to_bits());
        }

        /// Twin: the Hungarian method on expanded slots finds the same optimum.
        #[test]
        fn matches_hungarian((d, cap) in problem()) {
            let s = Transport::solve(d.clone(), &cap).unwrap();
            let h = hungarian(&d, &cap);
            prop_assert!((s.cost - h).abs() < 1e-6, "ssp {} hungarian {}", s.cost, h);
            let t = cap.len();
            let mut load = vec![0; t];
            for &a in &s.assign { load[a] += 1; }
            for j in 0..t { prop_assert!(load[j] <= cap[j]); }
            // The loads the solver keeps are those of its assignment.
            prop_assert_eq!(&load, &s.load);
        }

        /// Twin: each move delta equals re-solving with the object's row replaced.
        #[test]
        fn move_deltas_match_resolving((d, cap) in problem()) {
            let t = cap.len();
            let s = Transport::solve(d.clone(), &cap).unwrap();
            let delta = s.move_deltas();
            for i in 0..s.len() {
                for j in 0..t {
                    let mut d2 = d.clone();
                    for x in 0..t { d2[i * t + x] = if x == j { 0.0 } else { 1e6 }; }
                    let want = Transport::solve(d2, &cap).unwrap().cost;
                    // A slot of j' may be unavailable (capacity 0): then the move is impossible.
                    if want >= 1e5 {
                        prop_assert!(s.cost + delta[i * t + j] >= 1e5 || delta[i*t+j].is_infinite());
                    } else {
                        prop_assert!((s.cost + delta[i * t + j] - want).abs() < 1e-9,
                            "i {i} j {j}: {} + {} vs {}", s.cost, delta[i*t+j], want);
                    }
                }
            }
        }
    }

    /// Regression (issue 15): predecessors that form a cycle (only rounding could make
    /// one) must not yield a path: the old walk stopped after T steps and put the new
    /// object into whatever region it had reached, desynchronising the loads.
    #[test]
    fn a_predecessor_cycle_is_no_path() {
        let none = usize::MAX;
        assert_eq!(walk(&[none, 0, 1], 2), Some((0, vec![(1, 2), (0, 1)])));
        assert_eq!(walk(&[none, none, none], 1), Some((1, vec![])));
        assert_eq!(walk(&[1, 0, 1], 2), None, "0 and 1 are each other's predecessor");
        assert_eq!(walk(&[none, 2, 1], 1), None);
    }

    /// Regression (issue 15): `move_deltas` solved shortest paths into each region once
    /// for all objects and again for every object that is some edge's cheapest, excluding
    /// its own edges; but those are edges out of the region, which no shortest path into
    /// it uses (no negative cycles), so the second solves gave the first's answers. One
    /// solve per region (the re-solving twin above checks the deltas).
    #[test]
    fn move_deltas_solve_once_per_region() {
        let d = vec![0.0, 1.0, 2.0, 1.5, 0.0, 0.5, 2.0, 0.3, 0.0, 0.7, 0.2, 0.0, 1.0, 1.0, 1.0];
        let s = Transport::solve(d, &[2, 2, 1]).unwrap();
        SOLVES.with(|c| c.set(0));
        let _ = s.move_deltas();
        assert_eq!(SOLVES.with(|c| c.get()), 3);
    }

    #[test]
    fn capacity_shortfall_is_none() {
        assert!(Transport::solve(vec![0.0], &[1]).is_some());
        assert!(Transport::solve(vec![0.0, 1.0], &[1]).is_none());
        assert!(Transport::solve(vec![0.0, 1.0, 2.0, 3.0], &[1, 1]).is_some());
    }
}

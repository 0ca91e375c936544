//! Minimum feedback vertex sets of small directed graphs: the fewest vertices whose removal
//! leaves no cycle. In a rearrangement's dependency graph (`dependency.rs`) they are the
//! objects that must go to a buffer, so `n_misplaced + |FVS|` bounds the actions from
//! below (TRLB's bound; Gao et al., ICRA 2022).
//!
//! Exact by iterative deepening within each strongly connected component: some vertex of a
//! shortest cycle is in every feedback set, so branching on that cycle's vertices with the
//! size bound is complete. Components above [`EXACT_VERTICES`], or searches past
//! [`EXACT_NODES`] branch nodes, fall back to a greedy (remove the vertex of largest
//! in-degree x out-degree, then drop every chosen vertex that is not needed).

use pathfinding::directed::strongly_connected_components::strongly_connected_components;

/// Components up to this many vertices are solved exactly (unless the node budget runs out).
pub const EXACT_VERTICES: usize = 40;

/// Branch nodes an exact search may visit per component before the greedy takes over.
pub const EXACT_NODES: usize = 200_000;

/// A feedback vertex set and whether it is known to be minimum.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FeedbackSet {
    /// The vertices, ascending.
    pub vertices: Vec<usize>,
    /// Whether every component was solved exactly (so `vertices` is a minimum set).
    pub exact: bool,
}

/// A minimum (or, for large components, small) feedback vertex set of the graph whose
/// vertex `v` has successors `succ[v]` (self-loops count as cycles).
pub fn feedback_vertex_set(succ: &[Vec<usize>]) -> FeedbackSet {
    let n = succ.len();
    let nodes: Vec<usize> = (0..n).collect();
    let sccs = strongly_connected_components(&nodes, |&v| succ[v].iter().copied());
    let mut vertices = Vec::new();
    let mut exact = true;
    for comp in sccs {
        let cyclic = comp.len() > 1 || succ[comp[0]].contains(&comp[0]);
        if !cyclic {
            continue;
        }
        let mut alive = vec![false; n];
        for &v in &comp {
            alive[v] = true;
        }
        let found = (comp.len() <= EXACT_VERTICES).then(|| exact_set(succ, &alive)).flatten();
        match found {
            Some(s) => vertices.extend(s),
            None => {
                exact = false;
                vertices.extend(greedy_set(succ, &alive));
            }
        }
    }
    vertices.sort_unstable();
    FeedbackSet { vertices, exact }
}

/// Whether the live part of the graph has no cycle (Kahn's algorithm).
pub fn is_acyclic(succ: &[Vec<usize>], alive: &[bool]) -> bool {
    let mut indeg = vec![0usize; succ.len()];
    for v in (0..succ.len()).filter(|&v| alive[v]) {
        for &w in succ[v].iter().filter(|&&w| alive[w]) {
            indeg[w] += 1;
        }
    }
    let mut stack: Vec<usize> = (0..succ.len()).filter(|&v| alive[v] && indeg[v] == 0).collect();
    let mut seen = 0;
    while let Some(v) = stack.pop() {
        seen += 1;
        for &w in succ[v].iter().filter(|&&w| alive[w]) {
            indeg[w] -= 1;
            if indeg[w] == 0 {
                stack.push(w);
            }
        }
    }
    seen == alive.iter().filter(|&&a| a).count()
}

/// Removes, until none is left, live vertices with no live predecessor or successor:
/// they lie on no cycle.
fn trim(succ: &[Vec<usize>], pred: &[Vec<usize>], alive: &mut [bool]) {
    loop {
        let mut changed = false;
        for v in 0..succ.len() {
            if alive[v] && (!succ[v].iter().any(|&w| alive[w]) || !pred[v].iter().any(|&w| alive[w])) {
                alive[v] = false;
                changed = true;
            }
        }
        if !changed {
            return;
        }
    }
}

/// A shortest cycle among the live vertices (breadth-first from each), or `None`.
fn shortest_cycle(succ: &[Vec<usize>], alive: &[bool]) -> Option<Vec<usize>> {
    let n = succ.len();
    let mut best: Option<Vec<usize>> = None;
    for s in (0..n).filter(|&s| alive[s]) {
        let mut parent = vec![usize::MAX; n];
        let mut queue = std::collections::VecDeque::from([s]);
        parent[s] = s;
        let mut closing = None;
        'bfs: while let Some(v) = queue.pop_front() {
            for &w in succ[v].iter().filter(|&&w| alive[w]) {
                if w == s {
                    closing = Some(v);
                    break 'bfs;
                }
                if parent[w] == usize::MAX {
                    parent[w] = v;
                    queue.push_back(w);
                }
            }
        }
        if let Some(mut v) = closing {
            let mut cycle = vec![v];
            while v != s {
                v = parent[v];
                cycle.push(v);
            }
            if best.as_ref().is_none_or(|b| cycle.len() < b.len()) {
                best = Some(cycle);
            }
        }
    }
    best
}

fn predecessors(succ: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let mut pred = vec![Vec::new(); succ.len()];
    for (v, ws) in succ.iter().enumerate() {
        for &w in ws {
            pred[w].push(v);
        }
    }
    pred
}

/// A minimum feedback set of the live part, or `None` past the node budget.
fn exact_set(succ: &[Vec<usize>], alive: &[bool]) -> Option<Vec<usize>> {
    let pred = predecessors(succ);
    let mut nodes = 0usize;
    for k in 1..=alive.iter().filter(|&&a| a).count() {
        let mut chosen = Vec::new();
        match within(succ, &pred, alive.to_vec(), k, &mut chosen, &mut nodes) {
            Some(true) => return Some(chosen),
            Some(false) => {}
            None => return None,
        }
    }
    unreachable!("removing every vertex leaves no cycle")
}

/// Whether at most `k` more vertices break every live cycle (pushed onto `chosen`);
/// `None` past the budget.
fn within(
    succ: &[Vec<usize>],
    pred: &[Vec<usize>],
    mut alive: Vec<bool>,
    k: usize,
    chosen: &mut Vec<usize>,
    nodes: &mut usize,
) -> Option<bool> {
    *nodes += 1;
    if *nodes > EXACT_NODES {
        return None;
    }
    trim(succ, pred, &mut alive);
    let Some(cycle) = shortest_cycle(succ, &alive) else { return Some(true) };
    if k == 0 {
        return Some(false);
    }
    let mut order = cycle;
    order.sort_unstable();
    for v in order {
        let mut rest = alive.clone();
        rest[v] = false;
        chosen.push(v);
        if within(succ, pred, rest, k - 1, chosen, nodes)? {
            return Some(true);
        }
        chosen.pop();
    }
    Some(false)
}

/// A feedback set of the live part by the greedy, then pruned to a minimal one.
fn greedy_set(succ: &[Vec<usize>], alive: &[bool]) -> Vec<usize> {
    let pred = predecessors(succ);
    let mut live = alive.to_vec();
    let mut chosen = Vec::new();
    loop {
        trim(succ, &pred, &mut live);
        let score = |v: usize| {
            let i = pred[v].iter().filter(|&&w| live[w]).count();
            let o = succ[v].iter().filter(|&&w| live[w]).count();
            i * o
        };
        let Some(v) = (0..succ.len()).filter(|&v| live[v]).max_by(|&a, &b| score(a).cmp(&score(b)).then(b.cmp(&a)))
        else {
            break;
        };
        live[v] = false;
        chosen.push(v);
    }
    // Put back each vertex (latest first) whose return leaves the graph acyclic.
    let mut removed = alive.to_vec();
    for &v in &chosen {
        removed[v] = false;
    }
    let mut kept = Vec::new();
    for &v in chosen.iter().rev() {
        removed[v] = true;
        if is_acyclic(succ, &removed) {
            continue;
        }
        removed[v] = false;
        kept.push(v);
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The brute-force twin: the smallest subsets first, the first that leaves no cycle.
    fn brute_force(succ: &[Vec<usize>]) -> usize {
        let n = succ.len();
        (0..=n)
            .find(|&k| {
                (0u32..1 << n).filter(|m| m.count_ones() as usize == k).any(|m| {
                    let alive: Vec<bool> = (0..n).map(|v| m & (1 << v) == 0).collect();
                    is_acyclic(succ, &alive)
                })
            })
            .expect("removing every vertex leaves no cycle")
    }

    fn graph(n: usize, bits: &[bool]) -> Vec<Vec<usize>> {
        (0..n).map(|v| (0..n).filter(|&w| bits[v * n + w]).collect()).collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        /// Exact against brute force on random graphs of up to 10 vertices (self-loops
        /// included), and the set found does break every cycle; the greedy alone breaks
        /// them too (never smaller than the minimum).
        #[test]
        fn exact_matches_brute_force(n in 1usize..10, bits in proptest::collection::vec(proptest::bool::weighted(0.25), 100)) {
            let succ = graph(n, &bits);
            let fvs = feedback_vertex_set(&succ);
            prop_assert!(fvs.exact);
            prop_assert_eq!(fvs.vertices.len(), brute_force(&succ));
            let mut alive = vec![true; n];
            for &v in &fvs.vertices { alive[v] = false; }
            prop_assert!(is_acyclic(&succ, &alive));
            let g = greedy_set(&succ, &vec![true; n]);
            let mut alive = vec![true; n];
            for &v in &g { alive[v] = false; }
            prop_assert!(is_acyclic(&succ, &alive));
            prop_assert!(g.len() >= fvs.vertices.len());
        }
    }

    /// A k-cycle needs one vertex, a chain none, two disjoint cycles two.
    #[test]
    fn cycles_chains_and_components() {
        let cycle: Vec<Vec<usize>> = (0..7).map(|v| vec![(v + 1) % 7]).collect();
        assert_eq!(feedback_vertex_set(&cycle).vertices.len(), 1);
        let chain: Vec<Vec<usize>> = (0..7).map(|v| if v < 6 { vec![v + 1] } else { vec![] }).collect();
        assert!(feedback_vertex_set(&chain).vertices.is_empty());
        let two = vec![vec![1], vec![0], vec![3], vec![2], vec![0, 2]];
        assert_eq!(feedback_vertex_set(&two), FeedbackSet { vertices: vec![0, 2], exact: true });
    }
}

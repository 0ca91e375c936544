//! The exact planner's candidates, compressed only when the choice reaches them.
//!
//! The choice evaluates candidates in order of their bound (descending, ties in
//! enumeration order) and stops early; at large N it reaches a few dozen of hundreds of
//! thousands. A candidate's bound needs its compression distances (Alg. 2), but an upper
//! bound of it does not: the same sum with every compression distance taken as 0. So the
//! sweep keeps each bar placement as a small [`Pending`] record with that upper bound,
//! and [`Stream`] hands the candidates out in exactly the choice's order, compressing a
//! pending one (and so learning its bound) only when its upper bound could put it ahead
//! of the best compressed one. Memory is O(candidates) small records instead of
//! O(candidates x affected set), and compression runs on the candidates reached.
//!
//! The candidates are the eager enumeration's (kept in the tests as the twin): there,
//! placements with the same start and affected set share one compression and the one with
//! the longest travel is kept, at the position of the first with a positive travel. The
//! travel depends on the compression, so a record keeps every placement of its group that
//! could be that one (those whose reachable line is longer than every earlier one's) and
//! the choice among them is made when it is compressed.

use crate::math::Real;
use crate::push::memory::{Cells, Kept};
use crate::push::model::{compression, directional_gap};
use crate::push::setup::{travel_limit, BarPlacement, Ordered, Setup};
use crate::push::sweep::{affected, sweep_kept};
use crate::reach::Reachability;
use crate::scene::Pusher;
use rustc_hash::FxHashMap;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Lateral separation (m) beyond which two objects count as never meeting along d.
const LATERAL_MARGIN: Real = 1e-9;

/// A candidate not yet compressed: what rebuilds it, and an upper bound of its bound.
pub(crate) struct Pending {
    /// Direction (high 32 bits) and position in the direction's enumeration: the order of
    /// candidates with equal bounds.
    seq: u64,
    /// An upper bound of the candidate's bound.
    upper: Real,
    alpha: Real,
    /// The cell key and gap end its affected set is rebuilt from (`sweep::affected`).
    key: Real,
    hi: Real,
    /// `(beta, line_end)` of the group's first placement; each later one whose travel
    /// along the line (`line_end - alpha`) is longer than every earlier one's is in the
    /// direction's [`Later`] list from `more` (`u32::MAX`: none), `last` the list's end.
    first: (Real, Real),
    more: u32,
    last: u32,
}

/// A direction's later placements of groups: `(beta, line_end, next in the group)`.
type Later = Vec<(Real, Real, u32)>;

/// The pending candidates of one direction.
pub(crate) struct Direction {
    heap: BinaryHeap<Pending>,
    later: Later,
    /// Each object's forward reach along d, as far as computed (the sweep's, kept for the
    /// compressions: a reach query walks the arm's map, and a push through a pile asks it
    /// of every object in the pile).
    ext: Vec<Option<Option<Real>>>,
    /// Contact gaps along d of the pairs compressions have asked for, by the pair's first
    /// object (a row of N, NaN where not yet asked, allocated when first asked; the rows
    /// empty until the first compression): neighbouring bar placements push through the
    /// same pile, and a push through a long line asks for hundreds of pairs, whose hash
    /// map lookups were a fifth of a sparse plan's time (a whole N x N matrix per
    /// direction cost as much again in page faults).
    gaps: Vec<Vec<Real>>,
    /// The sweep's cells, to keep.
    cells: Cells,
}

impl Pending {
    /// The group's placements that may be its candidate, in enumeration order.
    fn placements<'l>(&'l self, later: &'l Later) -> impl Iterator<Item = (Real, Real)> + 'l {
        let mut at = self.more;
        std::iter::once(self.first).chain(std::iter::from_fn(move || {
            let &(beta, line_end, next) = later.get(at as usize)?;
            at = next;
            Some((beta, line_end))
        }))
    }
}

/// The order of the choice: larger bound first, then earlier in the enumeration.
fn ahead(a: (Real, u64), b: (Real, u64)) -> Ordering {
    a.0.total_cmp(&b.0).then(b.1.cmp(&a.1))
}

impl PartialEq for Pending {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Pending {}
impl PartialOrd for Pending {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Pending {
    fn cmp(&self, other: &Self) -> Ordering {
        ahead((self.upper, self.seq), (other.upper, other.seq))
    }
}

/// A compressed candidate in the stream: its bound, position and index in the store.
#[derive(PartialEq)]
struct Ready {
    bound: Real,
    seq: u64,
    at: usize,
}
impl Eq for Ready {}
impl PartialOrd for Ready {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Ready {
    fn cmp(&self, other: &Self) -> Ordering {
        ahead((self.bound, self.seq), (other.bound, other.seq))
    }
}

/// The sum of `gain[i].min(line)` over `affected`, in its order: every term of a
/// candidate's bound, `gain[i].min((travel - dbar).max(0))`, is at most this one's
/// (travel <= line, dbar >= 0), and a floating-point sum of non-negative terms in one
/// order does not decrease when a term does, so this is an upper bound bit for bit.
fn upper(gain: &[Real], affected: &[usize], line: Real) -> Real {
    affected.iter().map(|&i| gain[i].min(line)).sum()
}

/// Object `i`'s forward reach along direction `dir` (`None`: none), computed once into `ext`.
fn forward_reach(setup: &Setup, dir: usize, ext: &mut [Option<Option<Real>>], i: usize) -> Option<Real> {
    let d = &setup.frames[dir].d;
    *ext[i].get_or_insert_with(|| setup.scene.reach().range(&setup.scene.pose(i).point(), d).map(|r| r.1))
}

/// The pending candidates of direction `dir`, in enumeration order; those whose upper
/// bound is at most `floor` (no choice ever reaches them) left out. `kept` holds the
/// direction's gaps and reaches still true from earlier decisions (`memory.rs`).
pub(crate) fn enumerate_direction(setup: &Setup, bar: &Pusher, dir: usize, floor: Real, kept: Kept) -> Direction {
    let gain = &setup.gain[dir];
    let mut out: Vec<Pending> = Vec::new();
    let mut later: Later = Vec::new();
    // Per record, its affected set (in `sets`) and the next record with the same key.
    let mut sets: Vec<u32> = Vec::new();
    let mut span: Vec<(u32, u32, u32)> = Vec::new();
    let mut seen: FxHashMap<(u64, u64), u32> = FxHashMap::default();
    // Each object's forward reach along d (no push may carry it beyond), computed once.
    let Kept { gaps, mut ext, mut cells } = kept;
    sweep_kept(setup, bar, dir, &mut cells, |p| {
        // No travel whatever the compression: an object with no reach ahead (one that tips
        // too), or none left on the line (the eager enumeration skips these after
        // compressing, `travel_limit`).
        let mut reach = |i: usize| forward_reach(setup, dir, &mut ext, i);
        if p.affected.iter().any(|&i| reach(i).is_none()) {
            return;
        }
        let line = p.line_end - p.alpha;
        if line <= 0.0 {
            return;
        }
        let key = (p.alpha.to_bits(), p.hash);
        let same = |r: usize| {
            let (at, len, _) = span[r];
            let set = &sets[at as usize..(at + len) as usize];
            set.len() == p.affected.len() && set.iter().zip(p.affected).all(|(&a, &b)| a as usize == b)
        };
        let mut known = seen.get(&key).map(|&r| r as usize);
        while let Some(r) = known.filter(|&r| !same(r)) {
            known = (span[r].2 != u32::MAX).then_some(span[r].2 as usize);
        }
        match known {
            Some(r) => {
                let rec = &mut out[r];
                let longest = later.get(rec.last as usize).map_or(rec.first.1, |l| l.1) - rec.alpha;
                if line > longest {
                    let at = later.len() as u32;
                    match later.get_mut(rec.last as usize) {
                        Some(l) => l.2 = at,
                        None => rec.more = at,
                    }
                    rec.last = at;
                    later.push((p.beta, p.line_end, u32::MAX));
                    rec.upper = upper(gain, p.affected, line);
                }
            }
            None => {
                let r = out.len() as u32;
                if let Some(head) = seen.get_mut(&key) {
                    // Another set under the same hash: chain it behind the first.
                    let mut last = *head as usize;
                    while span[last].2 != u32::MAX {
                        last = span[last].2 as usize;
                    }
                    span[last].2 = r;
                } else {
                    seen.insert(key, r);
                }
                span.push((sets.len() as u32, p.affected.len() as u32, u32::MAX));
                sets.extend(p.affected.iter().map(|&i| i as u32));
                out.push(Pending {
                    seq: ((dir as u64) << 32) | r as u64,
                    upper: upper(gain, p.affected, line),
                    alpha: p.alpha,
                    key: p.key,
                    hi: p.hi,
                    first: (p.beta, p.line_end),
                    more: u32::MAX,
                    last: u32::MAX,
                });
            }
        }
    });
    out.retain(|p| p.upper > floor);
    out.shrink_to_fit();
    later.shrink_to_fit();
    Direction { heap: BinaryHeap::from(out), later, ext, gaps, cells }
}

/// Compresses a pending candidate: `None` if no placement of its group has a positive
/// travel (the eager enumeration keeps none of them then).
fn compress(setup: &Setup, bar: &Pusher, p: &Pending, d: &mut Direction) -> Option<BarPlacement> {
    let dir = (p.seq >> 32) as usize;
    let frame = &setup.frames[dir];
    let affected = affected(frame, bar, p.key, p.hi);
    let n = frame.sup.len();
    if d.gaps.is_empty() {
        d.gaps = vec![Vec::new(); n];
    }
    let gaps = &mut d.gaps;
    let dbar = compression(frame, &affected, p.alpha + bar.thickness / 2.0, |a, b| {
        let (sa, sb) = (&frame.sup[a], &frame.sup[b]);
        // Objects apart across d never meet moving along it; the margin is far above
        // the rounding of a ray cast along d.
        if sa.nmax + LATERAL_MARGIN < sb.nmin || sb.nmax + LATERAL_MARGIN < sa.nmin {
            return Real::INFINITY;
        }
        let row = &mut gaps[a];
        if row.is_empty() {
            *row = vec![Real::NAN; n];
        }
        let g = &mut row[b];
        if g.is_nan() {
            *g = directional_gap(&setup.polygons[a], &setup.polygons[b], &frame.d);
        }
        *g
    });
    let (later, ext) = (&d.later, &mut d.ext);
    let mut ext = |i: usize| forward_reach(setup, dir, ext, i);
    // The eager enumeration's choice within the group: the first with a positive travel,
    // replaced by each later one whose travel is longer.
    let mut best: Option<(Real, Real)> = None;
    for (beta, line_end) in p.placements(later) {
        let travel = travel_limit(setup.scene, line_end - p.alpha, &affected, &dbar, &mut ext)?;
        if travel > 0.0 && best.is_none_or(|b| travel > b.1) {
            best = Some((beta, travel));
        }
    }
    let (beta, max_travel) = best?;
    Some(BarPlacement { dir, alpha: p.alpha, beta, max_travel, affected, dbar })
}

/// The exact planner's candidates in the choice's order, compressed as they are reached.
pub(crate) struct Stream<'s, 'a> {
    setup: &'s Setup<'a>,
    bar: &'s Pusher,
    /// Per direction (kept apart, so that no copy of them all is ever made).
    pending: Vec<Direction>,
    ready: BinaryHeap<Ready>,
    store: Vec<BarPlacement>,
}

impl<'s, 'a> Stream<'s, 'a> {
    pub fn new(setup: &'s Setup<'a>, bar: &'s Pusher, pending: Vec<Direction>) -> Self {
        Stream { setup, bar, pending, ready: BinaryHeap::new(), store: Vec::new() }
    }

    /// Every direction's gaps and reaches, to keep for the next decision (`memory.rs`).
    pub fn into_kept(self) -> Vec<Kept> {
        self.pending.into_iter().map(|d| Kept { gaps: d.gaps, ext: d.ext, cells: d.cells }).collect()
    }

    /// The direction whose next pending candidate comes first.
    fn first_pending(&self) -> Option<usize> {
        (0..self.pending.len()).filter(|&d| !self.pending[d].heap.is_empty()).max_by(|&a, &b| {
            let (p, q) = (&self.pending[a].heap.peek(), &self.pending[b].heap.peek());
            p.cmp(q)
        })
    }
}

impl Ordered for Stream<'_, '_> {
    fn next_above(&mut self, floor: Real) -> Option<(Real, usize)> {
        loop {
            // A pending candidate whose upper bound puts it ahead of the best compressed
            // one could come first: compress it before handing anything out.
            let first = self.first_pending();
            let compress_next = match (first.and_then(|d| self.pending[d].heap.peek()), self.ready.peek()) {
                (Some(p), _) if p.upper <= floor => false,
                (Some(p), Some(r)) => ahead((p.upper, p.seq), (r.bound, r.seq)) == Ordering::Greater,
                (Some(_), None) => true,
                (None, _) => false,
            };
            if !compress_next {
                let r = self.ready.peek().filter(|r| r.bound > floor)?;
                let out = (r.bound, r.at);
                self.ready.pop();
                return Some(out);
            }
            let d = &mut self.pending[first.expect("peeked")];
            let p = d.heap.pop().expect("peeked");
            if let Some(c) = compress(self.setup, self.bar, &p, d) {
                let bound = self.setup.bound(&c, None);
                self.ready.push(Ready { bound, seq: p.seq, at: self.store.len() });
                self.store.push(c);
            }
        }
    }

    fn get(&self, k: usize) -> &BarPlacement {
        &self.store[k]
    }
}

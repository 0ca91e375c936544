//! The exact planner's bar placements in one direction (paper §5, notes 9-12).
//!
//! The bar's lateral position beta only matters through which objects are wholly in its
//! strip and which are beside it; those sets change at the 4N key values
//! `beta = n_min/max(i) -+ W/2`, so one beta per open cell between keys covers every case.
//! An object is beside the bar for beta in (n_min - W/2, n_max + W/2) and wholly in its
//! strip for beta in [n_max - W/2, n_min + W/2]. Within a cell the best start of every
//! free gap (between objects the bar may not start on) is its forward end, clipped to
//! reach: one placement per gap, its affected set the in-strip objects ahead. The objects
//! beside the bar are kept sorted along d, so a gap's affected set is a suffix of the
//! in-strip objects.

use crate::math::Real;
use crate::push::memory::{Cell, Cells};
use crate::push::model::{Frame, Supports};
use crate::push::setup::Setup;
use crate::reach::Reachability;
use crate::scene::Pusher;
use std::cmp::Ordering;

/// The bar starts this far behind the object it would first touch.
const START_BACKOFF: Real = 1e-10;

/// One bar placement of the sweep.
pub(crate) struct Placement<'s> {
    /// The lateral cell's lower key: the objects in the strip are those whose strip
    /// interval starts at or below it and ends above it (see [`affected`]).
    pub key: Real,
    /// The bar centre across d (the cell's midpoint).
    pub beta: Real,
    /// The bar centre along d.
    pub alpha: Real,
    /// The free gap's forward end: the affected objects are the in-strip ones with
    /// `d_min >= hi + H/2`.
    pub hi: Real,
    /// Where the reachable stretch of the line that holds `alpha` ends along d.
    pub line_end: Real,
    /// The affected objects, ascending along d (ties by index).
    pub affected: &'s [usize],
    /// A hash of `affected`.
    pub hash: u64,
}

/// Objects ascending along d, ties by index: the sweep's order of an affected set.
fn by_d(frame: &Frame, a: usize, b: usize) -> Ordering {
    frame.sup[a].dmin.total_cmp(&frame.sup[b].dmin).then(a.cmp(&b))
}

/// Object `i`'s strip interval `[n_max - W/2, n_min + W/2]` (empty if it is wider than the bar).
fn strip_interval(frame: &Frame, i: usize, w: Real) -> Option<(Real, Real)> {
    let s = &frame.sup[i];
    let (a, b) = (s.nmax - w / 2.0, s.nmin + w / 2.0);
    (a <= b).then_some((a, b))
}

/// The affected objects of the placement with cell key `key` and gap end `hi`, in the
/// sweep's order: exactly the placement's `affected`, rebuilt in O(N log N).
pub(crate) fn affected(frame: &Frame, bar: &Pusher, key: Real, hi: Real) -> Vec<usize> {
    let from = hi + bar.thickness / 2.0;
    let mut out: Vec<usize> = (0..frame.sup.len())
        .filter(|&i| {
            strip_interval(frame, i, bar.width).is_some_and(|(a, b)| a <= key && key < b) && frame.sup[i].dmin >= from
        })
        .collect();
    out.sort_by(|&a, &b| by_d(frame, a, b));
    out
}

/// Visits every bar placement of direction `dir` whose affected objects include one that
/// can gain, and that starts reachable and on no object, in sweep order.
#[cfg(test)]
pub(crate) fn sweep(setup: &Setup, bar: &Pusher, dir: usize, visit: impl FnMut(&Placement)) {
    sweep_kept(setup, bar, dir, &mut Cells::default(), visit)
}

/// A support's bits, what a kept cell is checked against.
fn bits(s: &Supports) -> [u64; 4] {
    [s.dmin.to_bits(), s.dmax.to_bits(), s.nmin.to_bits(), s.nmax.to_bits()]
}

/// [`sweep`], taking again each cell of `kept` (the last decision's, `memory.rs`) whose
/// placements cannot have changed: same keys, and no object whose supports or gain changed
/// beside it before or now (a cell's placements are a function of its keys and of the
/// objects beside it: their supports, and which are in the strip and can gain). `kept`
/// then holds this sweep's cells.
pub(crate) fn sweep_kept(setup: &Setup, bar: &Pusher, dir: usize, kept: &mut Cells, mut visit: impl FnMut(&Placement)) {
    let (w, h) = (bar.width, bar.thickness);
    let old = std::mem::take(kept);
    let new = kept;
    let mut beside: Vec<usize> = Vec::new();
    let mut strip: Vec<usize> = Vec::new();
    let mut merged: Vec<(Real, Real)> = Vec::new();
    let frame = &setup.frames[dir];
    let sup = &frame.sup;
    let gain = &setup.gain[dir];
    // (beta, object, +1 enter / -1 leave, beside or strip)
    let mut events: Vec<(Real, usize, bool, bool)> = Vec::with_capacity(4 * sup.len());
    for (i, s) in sup.iter().enumerate() {
        events.push((s.nmin - w / 2.0, i, true, true));
        events.push((s.nmax + w / 2.0, i, false, true));
        if let Some((a, b)) = strip_interval(frame, i, w) {
            events.push((a, i, true, false));
            events.push((b, i, false, false));
        }
    }
    events.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    // The longest extent along d: only objects starting less than this behind the bar
    // can reach it.
    let extent = sup.iter().map(|s| s.dmax - s.dmin).fold(0.0, Real::max);
    // The beside intervals, before and now, of the objects that changed (closed, so a
    // superset): a cell whose lower key lies in none is taken again.
    let n = sup.len();
    let mut stale: Vec<(Real, Real)> = Vec::new();
    let usable = old.sup.len() == n;
    for i in (0..n).filter(|&i| usable && (old.sup[i] != bits(&sup[i]) || old.hopeful[i] != (gain[i] > 0.0))) {
        let (nmin, nmax) = (Real::from_bits(old.sup[i][2]), Real::from_bits(old.sup[i][3]));
        stale.push((nmin - w / 2.0, nmax + w / 2.0));
        stale.push((sup[i].nmin - w / 2.0, sup[i].nmax + w / 2.0));
    }
    // Where many changed (another state altogether), nothing is taken again.
    let reuse = usable && stale.len() <= n / 2;
    new.sup = sup.iter().map(bits).collect();
    new.hopeful = gain.iter().map(|&g| g > 0.0).collect();
    let mut cursor = 0;
    let mut in_strip = vec![false; sup.len()];
    let mut hopeful = 0usize; // in-strip objects that could gain
    let mut e = 0;
    while e < events.len() {
        let key = events[e].0;
        while e < events.len() && events[e].0 <= key {
            let (_, i, enter, side) = events[e];
            if side {
                match (enter, beside.binary_search_by(|&x| by_d(frame, x, i))) {
                    (true, Err(at)) => beside.insert(at, i),
                    (false, Ok(at)) => {
                        beside.remove(at);
                    }
                    _ => {}
                }
            } else if in_strip[i] != enter {
                in_strip[i] = enter;
                if gain[i] > 0.0 {
                    if enter {
                        hopeful += 1;
                    } else {
                        hopeful -= 1;
                    }
                }
            }
            e += 1;
        }
        let Some(&(next, ..)) = events.get(e) else { break };
        if hopeful == 0 || next - key < 1e-9 {
            continue;
        }
        let beta = 0.5 * (key + next);
        if reuse {
            while old.cells.get(cursor).is_some_and(|c| c.key < key) {
                cursor += 1;
            }
            let same = |c: &&Cell| c.key.to_bits() == key.to_bits() && c.next.to_bits() == next.to_bits();
            if let Some(c) = old.cells.get(cursor).filter(same) {
                if !stale.iter().any(|&(a, b)| a <= key && key <= b) {
                    let at = new.strips.len();
                    let cell_strip = &old.strips[c.strip.0..c.strip.1];
                    new.strips.extend_from_slice(cell_strip);
                    let first = new.placements.len();
                    for &(beta, alpha, hi, line_end, from, hash) in &old.placements[c.placements.0..c.placements.1] {
                        new.placements.push((beta, alpha, hi, line_end, from, hash));
                        visit(&Placement { key, beta, alpha, hi, line_end, affected: &cell_strip[from..], hash });
                    }
                    let placements = (first, new.placements.len());
                    new.cells.push(Cell { key, next, placements, strip: (at, new.strips.len()) });
                    continue;
                }
            }
        }
        strip.clear();
        strip.extend(beside.iter().copied().filter(|&i| in_strip[i]));
        // Bar centres that would start on an object: open intervals, merged (beside is
        // sorted by d_min, so by interval start).
        merged.clear();
        for &i in &beside {
            let (a, b) = (sup[i].dmin - h / 2.0, sup[i].dmax + h / 2.0);
            match merged.last_mut() {
                Some(m) if a < m.1 => m.1 = m.1.max(b),
                _ => merged.push((a, b)),
            }
        }
        let line = setup.scene.reach().intervals(&frame.point(0.0, beta), &frame.d);
        let first = new.placements.len();
        // Free gap k lies below merged[k].0 (and above merged[k-1].1). Going from the
        // front gap backwards, the affected suffix of the strip only grows.
        let mut from = strip.len();
        let mut can_gain = false;
        let mut hash = 0u64;
        for k in (0..merged.len()).rev() {
            // Touching the first object would make the affected set a matter of rounding.
            let hi = merged[k].0 - START_BACKOFF;
            let lo = if k == 0 { Real::NEG_INFINITY } else { merged[k - 1].1 };
            while from > 0 && sup[strip[from - 1]].dmin >= hi + h / 2.0 {
                from -= 1;
                can_gain |= gain[strip[from]] > 0.0;
                hash = (hash.rotate_left(5) ^ strip[from] as u64).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
            }
            // Nothing to gain whatever the distance: skip.
            if !can_gain {
                continue;
            }
            // The forward-most reachable start in the gap; the travel the line allows.
            let Some((alpha, line_end)) =
                line.iter().rev().filter(|&&(a, b)| a <= hi && b >= lo && b >= a).map(|&(_, b)| (b.min(hi), b)).next()
            else {
                continue;
            };
            let start = frame.point(alpha, beta);
            if !setup.scene.reach().reach(&start) {
                continue;
            }
            // An empty gap (blocked intervals that touch, or closer than the backoff) puts
            // alpha inside the interval behind it: the bar would start on an object.
            if alpha < lo {
                continue;
            }
            // Only the objects beside the bar whose d_min lies within an extent (and a
            // margin far above rounding) behind the bar's back and below its front can
            // overlap it: beside is sorted by d_min.
            let back = alpha - h / 2.0 - extent - 1e-6 * (1.0 + alpha.abs());
            let first = beside.partition_point(|&i| sup[i].dmin < back);
            let last = beside.partition_point(|&i| sup[i].dmin < alpha + h / 2.0);
            if beside[first..last.max(first)].iter().any(|&i| frame.blocks(i, alpha, beta, bar)) {
                continue;
            }
            new.placements.push((beta, alpha, hi, line_end, from, hash));
            visit(&Placement { key, beta, alpha, hi, line_end, affected: &strip[from..], hash });
        }
        let at = new.strips.len();
        new.strips.extend_from_slice(&strip);
        new.cells.push(Cell { key, next, placements: (first, new.placements.len()), strip: (at, new.strips.len()) });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cost::Cost;
    use crate::scene::State;

    /// Regression (issue 15): where two objects' blocked intervals touch (their gap along
    /// d is exactly the bar's thickness), the free gap between them is empty, and its
    /// candidate started the bar 1e-10 m short of the second object, inside the first's
    /// interval: on it. No candidate may start the bar on an object.
    #[test]
    fn no_bar_starts_on_an_object_where_blocked_intervals_touch() {
        // 6.25 cm boxes 2 cm apart along x (the thickness): 0.03125 + 0.01 == 0.05125 - 0.01.
        let region = vec![[0.5, 0.8], [0.8, 0.8], [0.8, 1.2], [0.5, 1.2]];
        let scene = crate::scene::boxes_scene(0.0625, &[[0.0, 1.0, 0.0], [0.0825, 1.0, 0.0]], region, [0.1, 2.0]);
        let cost = Cost::of(&scene).unwrap();
        let setup = Setup::new(&scene, &cost, 4);
        let mut along_x = 0;
        for dir in 0..4 {
            let frame = &setup.frames[dir];
            sweep(&setup, scene.pusher(), dir, |p| {
                along_x += usize::from(dir == 0);
                for i in 0..scene.objects().len() {
                    assert!(
                        !frame.blocks(i, p.alpha, p.beta, scene.pusher()),
                        "direction {dir} alpha {} on object {i}",
                        p.alpha
                    );
                }
            });
        }
        assert!(along_x > 0, "pushes along +x exist");
    }

    /// The affected set rebuilt from a placement's cell key and gap end is the sweep's.
    #[test]
    fn affected_sets_rebuild_exactly() {
        for seed in 0..6 {
            let desc = crate::generate::generate(&crate::generate::GenParams {
                n: 80,
                cluster: [0.0, 0.5, 1.0][seed as usize % 3],
                shapes: if seed % 2 == 0 { crate::generate::Shapes::Mixed } else { crate::generate::Shapes::Cubes },
                seed,
                ..Default::default()
            })
            .expect("scene");
            let scene = State::new(&desc).expect("valid");
            let cost = Cost::of(&scene).expect("feasible");
            let setup = Setup::new(&scene, &cost, 16);
            let mut placements = 0;
            for dir in 0..16 {
                sweep(&setup, scene.pusher(), dir, |p| {
                    placements += 1;
                    assert_eq!(affected(&setup.frames[dir], scene.pusher(), p.key, p.hi), p.affected, "seed {seed}");
                });
            }
            assert!(placements > 100, "seed {seed}: {placements} placements");
        }
    }
}

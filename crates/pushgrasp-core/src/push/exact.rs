//! The exact one-step greedy push planner (paper §5, Alg. 2-3; notes 9-12).
//!
//! The candidates are the bar placements of `sweep.rs` (one per free gap of every lateral
//! cell of every direction), compressed lazily by `pending.rs`. Compression distances are
//! shortest paths through contact gaps (Alg. 2). Between consecutive compression
//! distances the objective is a sum of convex functions of the push distance (distance
//! to a convex region along a line), so each piece is minimised exactly by bisection on
//! its derivative, and the pieces are compared. Candidates are evaluated in order of an
//! upper bound on their reduction (no object gets closer than it moves), and pruned by it:
//! the choice stops at the first whose bound beats neither the worst kept push nor any
//! region's best.

use crate::math::{Real, Vector};
use crate::push::memory::Kept;
use crate::push::model::Term;
use crate::push::pending::{self, Direction, Stream};
use crate::push::setup::{BarPlacement, Ordered, PushChoice, Setup};
use crate::scene::Pusher;

/// How many tangents beyond a piece's two ends [`Evaluation::piece_floor`] takes.
const PIECE_REFINE: usize = 2;

/// Bisection on push distances stops at this width (m): far below any physical meaning.
const BISECTION_TOL: Real = 1e-11;

/// The model's evaluation of one candidate: the terms of its objective.
pub(crate) struct Evaluation<'a> {
    pub terms: Vec<Term<'a>>,
    /// Per term, the most its cost can drop along d (`Setup::gain`).
    pub gain: Vec<Real>,
    pub d: Vector,
    pub max_travel: Real,
}

impl Evaluation<'_> {
    pub(crate) fn total(&self, s: Real, focus: Option<bool>) -> Real {
        self.terms.iter().filter(|t| focus.is_none_or(|f| t.focused == f)).map(|t| t.after(&self.d, s)).sum()
    }

    fn slope(&self, s: Real, focused_only: bool) -> Real {
        self.terms.iter().filter(|t| !focused_only || t.focused).map(|t| t.slope(&self.d, s)).sum()
    }

    /// A lower bound of the overall objective on the piece `[l, r]` (between consecutive
    /// breakpoints, where it is convex): the lowest point of the tangents' envelope. A
    /// tangent at `x` with any subgradient lies below a convex function everywhere; at `l`
    /// the right derivative is one, at `r` the left one (terms whose compression distance is
    /// `r` are still at rest on the piece, slope 0); `Term::slope` is the gradient of the
    /// distance outside the region and 0 inside, a subgradient on its border too. Up to
    /// `refine` more tangents are taken where the envelope is lowest, until that lowest
    /// point is at least `stop` (all the caller needs) or the objective is found below it
    /// (then, if at an end, `-inf`). The rounding of these sums is far below
    /// [`Evaluation::rounding`].
    fn piece_floor(&self, l: Real, r: Real, refine: usize, stop: Real) -> Real {
        let left_slope =
            |x: Real| -> Real { self.terms.iter().filter(|t| t.dbar < x).map(|t| t.slope(&self.d, x)).sum() };
        // Hopeless at an end already: no tangent needed (no floor is the trivial one).
        let (fl, fr) = (self.total(l, None), self.total(r, None));
        if fl < stop || fr < stop {
            return Real::NEG_INFINITY;
        }
        // Tangents (x, value, slope) in ascending x.
        let mut tangents: Vec<(Real, Real, Real)> = vec![(l, fl, self.slope(l, false)), (r, fr, left_slope(r))];
        let mut round = 0;
        loop {
            // The envelope's lowest point over [l, r]: between two adjacent tangents, where
            // they cross (clamped to the span), or at a tangent point.
            let (mut low, mut at, mut gap) = (Real::INFINITY, l, 0);
            for (k, w) in tangents.windows(2).enumerate() {
                let ((a, fa, ga), (b, fb, gb)) = (w[0], w[1]);
                let x = if ga < gb { ((fb - fa + ga * a - gb * b) / (ga - gb)).clamp(a, b) } else { a };
                let v = (fa + ga * (x - a)).max(fb + gb * (x - b)).min(fa).min(fb);
                if v < low {
                    (low, at, gap) = (v, x, k);
                }
            }
            round += 1;
            // Settled (at or above `stop`), or hopeless (the objective itself is below it
            // somewhere), or out of tangents.
            let hopeless = tangents.iter().any(|t| t.1 < stop);
            if low >= stop || hopeless || round > refine || at <= tangents[gap].0 || at >= tangents[gap + 1].0 {
                return low;
            }
            tangents.insert(gap + 1, (at, self.total(at, None), self.slope(at, false)));
        }
    }

    /// An upper bound of the reduction (of the focused terms with `focused_only`) at any
    /// travel up to `r`: no term drops by more than it moves, nor by more than its gain.
    fn bound(&self, r: Real, focused_only: bool) -> Real {
        self.terms
            .iter()
            .zip(&self.gain)
            .filter(|(t, _)| !focused_only || t.focused)
            .map(|(t, &g)| g.min((r - t.dbar).max(0.0)))
            .sum()
    }

    /// What a piece's computed reduction may exceed its [`Evaluation::bound`] by: the
    /// rounding of two sums of at most a few hundred terms, each of them no more than
    /// `f0`, is below 1e-13 of it, so this is a thousandfold margin.
    fn rounding(f0: Real) -> Real {
        1e-10 * (1.0 + f0)
    }

    /// Breakpoints: 0, every compression distance inside the travel, the travel's end.
    fn pieces(&self) -> Vec<(Real, Real)> {
        let mut b: Vec<Real> = std::iter::once(0.0)
            .chain(self.terms.iter().map(|t| t.dbar).filter(|&x| x > 0.0 && x < self.max_travel))
            .chain(std::iter::once(self.max_travel))
            .collect();
        b.sort_by(Real::total_cmp);
        b.dedup();
        b.windows(2).map(|w| (w[0], w[1])).collect()
    }
}

/// The minimiser on `[l, r]` of a convex function with right derivative `slope`.
fn argmin_convex(l: Real, r: Real, slope: impl Fn(Real) -> Real, value: impl Fn(Real) -> Real) -> Real {
    let (mut lo, mut hi) = (l, r);
    for _ in 0..80 {
        let m = 0.5 * (lo + hi);
        if hi - lo < BISECTION_TOL || m <= lo || m >= hi {
            break;
        }
        if slope(m) < 0.0 {
            lo = m;
        } else {
            hi = m;
        }
    }
    [l, lo, hi, r].into_iter().min_by(|a, b| value(*a).total_cmp(&value(*b))).expect("four points")
}

/// Largest (`upper`) or smallest s in `[l, r]` with `pred(s)`, `pred` monotone there.
fn boundary(l: Real, r: Real, upper: bool, pred: impl Fn(Real) -> bool) -> Real {
    let (mut lo, mut hi) = (l, r);
    for _ in 0..80 {
        let m = 0.5 * (lo + hi);
        if hi - lo < BISECTION_TOL || m <= lo || m >= hi {
            break;
        }
        if pred(m) == upper {
            lo = m;
        } else {
            hi = m;
        }
    }
    if upper {
        lo
    } else {
        hi
    }
}

/// Best bar travel for the overall objective: `(s, reduction)`.
#[cfg(test)]
pub(crate) fn best_overall(ev: &Evaluation) -> (Real, Real) {
    best_overall_in(ev, Real::NEG_INFINITY, false)
}

/// [`best_overall`] where only a reduction above `floor` matters: the same answer when
/// the best reduction is above `floor` (else some reduction at most `floor`). A piece
/// whose bound cannot exceed `floor` or the best piece so far is not minimised (a later
/// piece only replaces an earlier one by a strictly larger reduction), which leaves out
/// most of the pieces of a push through a pile.
pub(crate) fn best_overall_above(ev: &Evaluation, floor: Real) -> (Real, Real) {
    best_overall_in(ev, floor, true)
}

/// [`best_overall_above`], with a piece also left out where its tangents' floor
/// ([`Evaluation::piece_floor`]) shows it cannot beat what it would have to, if `tangents`
/// (the same answer: the tests' twin).
fn best_overall_in(ev: &Evaluation, floor: Real, tangents: bool) -> (Real, Real) {
    let f0 = ev.total(0.0, None);
    let slack = Evaluation::rounding(f0);
    let mut best = (0.0, 0.0);
    for (l, r) in ev.pieces() {
        if ev.bound(r, false) + slack <= floor.max(best.1) {
            continue;
        }
        // The convex piece's own floor often settles it at a few evaluations, where its
        // minimisation takes dozens (a push through a pile: most candidates reached lower J
        // by less than their bound says).
        let need = floor.max(best.1) - slack;
        if tangents && f0 - ev.piece_floor(l, r, PIECE_REFINE, f0 - need) <= need {
            continue;
        }
        let s = argmin_convex(l, r, |s| ev.slope(s, false), |s| ev.total(s, None));
        let red = f0 - ev.total(s, None);
        if red > best.1 {
            best = (s, red);
        }
    }
    best
}

/// Best bar travel for the focused objective with the affected objects' summed cost not
/// rising (Eq. pushOpt): `(s, focused reduction, total reduction)`.
#[cfg(test)]
pub(crate) fn best_focused(ev: &Evaluation) -> (Real, Real, Real) {
    best_focused_above(ev, Real::NEG_INFINITY)
}

/// [`best_focused`] where only a focused reduction above `floor` matters, pieces pruned
/// by their bound as in [`best_overall_above`].
pub(crate) fn best_focused_above(ev: &Evaluation, floor: Real) -> (Real, Real, Real) {
    let f0 = ev.total(0.0, None);
    let g0 = ev.total(0.0, Some(true));
    let tol = 1e-12 * (1.0 + f0);
    let slack = Evaluation::rounding(f0);
    let mut best = (0.0, 0.0, 0.0);
    for (l, r) in ev.pieces() {
        if ev.bound(r, true) + slack <= floor.max(best.1) {
            continue;
        }
        let f = |s: Real| ev.total(s, None);
        let sf = argmin_convex(l, r, |s| ev.slope(s, false), f);
        if f(sf) > f0 + tol {
            continue;
        }
        let ok = |s: Real| f(s) <= f0 + tol;
        let p = if ok(l) { l } else { boundary(l, sf, false, ok) };
        let q = if ok(r) { r } else { boundary(sf, r, true, ok) };
        let g = |s: Real| ev.total(s, Some(true));
        let sg = argmin_convex(p, q, |s| ev.slope(s, true), g);
        for s in [p, q, sg] {
            if ok(s) && g0 - g(s) > best.1 {
                best = (s, g0 - g(s), f0 - f(s));
            }
        }
    }
    best
}

impl Setup<'_> {
    pub fn evaluation(&self, c: &BarPlacement, focus: Option<usize>) -> Evaluation<'_> {
        let terms = c
            .affected
            .iter()
            .zip(&c.dbar)
            .map(|(&i, &dbar)| {
                let j = self.cost.region[i];
                Term {
                    point: self.scene.pose(i).point(),
                    region: &self.scene.regions()[j].polygon,
                    dbar,
                    before: self.cost.share(i),
                    focused: focus == Some(j),
                }
            })
            .collect();
        let gain = c.affected.iter().map(|&i| self.gain[c.dir][i]).collect();
        Evaluation { terms, gain, d: self.frames[c.dir].d, max_travel: c.max_travel }
    }
}

/// The exact enumeration's candidates, in the choice's order (see `pending.rs`).
#[cfg(test)]
pub(crate) fn enumerate<'s, 'a>(setup: &'s Setup<'a>, bar: &'s Pusher, parallel: bool) -> Stream<'s, 'a> {
    let n = setup.scene.objects().len();
    let fresh = (0..setup.frames.len()).map(|_| Kept { ext: vec![None; n], ..Kept::default() }).collect();
    enumerate_kept(setup, bar, parallel, fresh)
}

/// [`enumerate`], each direction starting from its `kept` gaps and reaches (`memory.rs`).
pub(crate) fn enumerate_kept<'s, 'a>(
    setup: &'s Setup<'a>,
    bar: &'s Pusher,
    parallel: bool,
    kept: Vec<Kept>,
) -> Stream<'s, 'a> {
    use rayon::prelude::*;
    // No choice evaluates a candidate whose bound is at most the progress threshold.
    let floor = crate::cost::progress_eps(setup.cost.total);
    let one = |(dir, kept): (usize, Kept)| pending::enumerate_direction(setup, bar, dir, floor, kept);
    let per: Vec<Direction> = if parallel {
        kept.into_par_iter().enumerate().map(one).collect()
    } else {
        kept.into_iter().enumerate().map(one).collect()
    };
    Stream::new(setup, bar, per)
}

/// The furthest bar travel in `[s, s + margin]` that keeps the optimum (the objective
/// within rounding of its value at `s`, and for a focused push the affected objects'
/// total cost not above its start).
pub(crate) fn extend(ev: &Evaluation, s: Real, focused: bool, margin: Real) -> Real {
    let hi = (s + margin).min(ev.max_travel);
    if hi <= s {
        return s;
    }
    let focus = focused.then_some(true);
    let (g_best, f0) = (ev.total(s, focus), ev.total(0.0, None));
    let tol = 1e-12 * (1.0 + f0);
    let ok = |x: Real| ev.total(x, focus) <= g_best + tol && (!focused || ev.total(x, None) <= f0 + tol);
    if ok(hi) {
        hi
    } else {
        boundary(s, hi, true, ok)
    }
}

/// Picks the best of the candidates for P and every P_j, evaluating them in order of
/// their bounds; with `prune`, only while a bound can still beat what it would have to.
#[cfg(test)]
pub(crate) fn choose(
    setup: &Setup,
    cands: &mut impl Ordered,
    prune: bool,
    overshoot: Real,
    alternatives: usize,
) -> PushChoice {
    choose_in(setup, cands, prune, overshoot, alternatives, true)
}

/// [`choose`], with every P_j left out unless `regions`: P and the runners-up are then the
/// same (a region's best only ever lowers the floor, which adds candidates evaluated, and
/// the overall choice reads the worst kept push alone), and the stream stops at the worst
/// kept push's reduction instead of the lowest region's best, often the progress threshold.
pub(crate) fn choose_in(
    setup: &Setup,
    cands: &mut impl Ordered,
    prune: bool,
    overshoot: Real,
    alternatives: usize,
    regions: bool,
) -> PushChoice {
    let t = setup.scene.regions().len();
    let eps = crate::cost::progress_eps(setup.cost.total);
    // The best overall pushes so far, best first: P and its runners-up.
    let mut top: Vec<(Real, usize, Real)> = Vec::with_capacity(alternatives + 1);
    let kth = |top: &Vec<(Real, usize, Real)>| if top.len() > alternatives { top[alternatives].0 } else { eps };
    let mut per: Vec<Option<(Real, usize, Real, Real)>> = vec![None; t];
    // A candidate whose bound is at most both the worst kept overall push and every
    // region's best can change nothing (a region's bound is a part of the overall one),
    // nor can any after it: the candidates come with bounds descending.
    let floor = |top: &Vec<(Real, usize, Real)>, per: &[Option<(Real, usize, Real, Real)>]| {
        if prune && !regions {
            kth(top)
        } else if prune {
            per.iter().map(|p| p.map_or(eps, |p| p.0)).fold(kth(top), Real::min)
        } else {
            Real::NEG_INFINITY
        }
    };
    while let Some((bnd, k)) = cands.next_above(floor(&top, &per)) {
        let c = cands.get(k);
        let worst_kept = kth(&top);
        if !prune || bnd > worst_kept {
            let (s, red) = best_overall_above(&setup.evaluation(c, None), worst_kept);
            if red > worst_kept {
                // After the equal ones: ties keep the earlier candidate first.
                let at = top.iter().position(|b| red > b.0).unwrap_or(top.len());
                top.insert(at, (red, k, s));
                top.truncate(alternatives + 1);
            }
        }
        if !regions {
            continue;
        }
        let mut focused: Vec<usize> = c.affected.iter().map(|&i| setup.cost.region[i]).collect();
        focused.sort_unstable();
        focused.dedup();
        for j in focused {
            let best_j = per[j].map_or(eps, |b| b.0);
            if prune && setup.bound(c, Some(j)) <= best_j {
                continue;
            }
            let (s, red, total) = best_focused_above(&setup.evaluation(c, Some(j)), best_j);
            if red > best_j {
                per[j] = Some((red, k, s, total));
            }
        }
    }
    // Push deeper while it stays optimal; report the reductions where the push ends.
    let finish = |k: usize, s: Real, focus: Option<usize>| {
        let c = cands.get(k);
        let ev = setup.evaluation(c, focus);
        let s = extend(&ev, s, focus.is_some(), overshoot);
        let total = ev.total(0.0, None) - ev.total(s, None);
        let focused = if focus.is_some() { ev.total(0.0, Some(true)) - ev.total(s, Some(true)) } else { total };
        setup.push(c, s, total, focused)
    };
    PushChoice {
        overall: top.first().map(|&(_, k, s)| finish(k, s, None)),
        per_region: per.into_iter().enumerate().map(|(j, p)| p.map(|(_, k, s, _)| finish(k, s, Some(j)))).collect(),
        runners_up: top.iter().skip(1).map(|&(_, k, s)| finish(k, s, None)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cost::Cost;
    use crate::generate::{generate, GenParams};
    use crate::rearrangement::{rearrangement, RearrangeParams};
    use crate::scene::State;

    /// Rearrangements sparse to dense and two of the paper's scenes, with J above 0.
    fn scenes() -> Vec<State> {
        let mut out: Vec<State> = [0.2, 0.4, 0.6]
            .iter()
            .map(|&density| {
                let inst = rearrangement(&RearrangeParams { n: 40, density, seed: 3, ..RearrangeParams::default() });
                State::new(&inst.unwrap().scene).unwrap()
            })
            .collect();
        for seed in [1, 4] {
            out.push(State::new(&generate(&GenParams { n: 40, seed, ..GenParams::default() }).unwrap()).unwrap());
        }
        out
    }

    /// Every candidate's evaluation of each scene, with its pieces.
    fn each_piece(mut visit: impl FnMut(&Evaluation, Real, Real)) {
        for scene in scenes() {
            let cost = Cost::of(&scene).unwrap();
            let setup = Setup::new(&scene, &cost, 16);
            for c in crate::push::eager::enumerate(&setup, scene.pusher(), false) {
                let ev = setup.evaluation(&c, None);
                for (l, r) in ev.pieces() {
                    visit(&ev, l, r);
                }
            }
        }
    }

    /// The tangents' floor lies below the objective everywhere on its piece (sampled at
    /// 200 points and at the bisection's minimiser), whatever `stop` asks; and it is
    /// tighter than the gain bound often enough to matter. Catches the right derivative
    /// taken at the piece's end for a term that only starts moving there, an unclamped
    /// crossing, and a refinement that keeps a tangent's point rather than its line.
    #[test]
    fn the_piece_floor_is_below_the_objective() {
        let (mut pieces, mut tighter) = (0, 0);
        each_piece(|ev, l, r| {
            let f = |s: Real| ev.total(s, None);
            let sampled = (0..=200).map(|k| l + (r - l) * k as Real / 200.0);
            let low = sampled
                .chain(std::iter::once(argmin_convex(l, r, |s| ev.slope(s, false), f)))
                .map(f)
                .fold(Real::INFINITY, Real::min);
            let f0 = f(0.0);
            let tol = 1e-12 * (1.0 + f0);
            for stop in [Real::NEG_INFINITY, low - 1e-3, low - tol, low, f0, Real::INFINITY] {
                for refine in [0, 2, 8] {
                    let floor = ev.piece_floor(l, r, refine, stop);
                    assert!(floor <= low + tol, "floor {floor} above the objective's {low} on [{l}, {r}]");
                }
            }
            pieces += 1;
            tighter += usize::from(f0 - ev.piece_floor(l, r, PIECE_REFINE, low - tol) < ev.bound(r, false) - 1e-6);
        });
        assert!(pieces > 1000 && tighter * 8 > pieces, "{tighter} of {pieces} pieces tighter");
    }

    /// Twin: with the tangents' floor the best overall travel is the one without it, bit
    /// for bit, wherever it beats the floor asked for (and neither beats it otherwise),
    /// over floors around each candidate's own best. Not vacuous: the floor leaves pieces
    /// out. Catches a piece left out that held the best, or a floor compared the wrong way.
    #[test]
    fn the_tangents_floor_keeps_the_best_travel() {
        let (mut cases, mut above) = (0, 0);
        for scene in scenes() {
            let cost = Cost::of(&scene).unwrap();
            let setup = Setup::new(&scene, &cost, 16);
            for c in crate::push::eager::enumerate(&setup, scene.pusher(), false) {
                let ev = setup.evaluation(&c, None);
                let (_, best) = best_overall(&ev);
                for floor in [Real::NEG_INFINITY, 0.0, best * 0.5, best * (1.0 - 1e-9), best, best * 1.5 + 1e-3] {
                    let (a, b) = (best_overall_in(&ev, floor, false), best_overall_in(&ev, floor, true));
                    if a.1 > floor || b.1 > floor {
                        assert_eq!((a.0.to_bits(), a.1.to_bits()), (b.0.to_bits(), b.1.to_bits()), "floor {floor}");
                        above += 1;
                    }
                    cases += 1;
                }
            }
        }
        assert!(above > 1000 && above < cases, "{above} of {cases}");
    }
}

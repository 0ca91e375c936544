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
use crate::push::model::Term;
use crate::push::pending::{self, Direction, Stream};
use crate::push::setup::{BarPlacement, Ordered, PushChoice, Setup};
use crate::scene::Pusher;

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
    best_overall_above(ev, Real::NEG_INFINITY)
}

/// [`best_overall`] where only a reduction above `floor` matters: the same answer when
/// the best reduction is above `floor` (else some reduction at most `floor`). A piece
/// whose bound cannot exceed `floor` or the best piece so far is not minimised (a later
/// piece only replaces an earlier one by a strictly larger reduction), which leaves out
/// most of the pieces of a push through a pile.
pub(crate) fn best_overall_above(ev: &Evaluation, floor: Real) -> (Real, Real) {
    let f0 = ev.total(0.0, None);
    let slack = Evaluation::rounding(f0);
    let mut best = (0.0, 0.0);
    for (l, r) in ev.pieces() {
        if ev.bound(r, false) + slack <= floor.max(best.1) {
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
pub(crate) fn enumerate<'s, 'a>(setup: &'s Setup<'a>, bar: &'s Pusher, parallel: bool) -> Stream<'s, 'a> {
    use rayon::prelude::*;
    // No choice evaluates a candidate whose bound is at most the progress threshold.
    let floor = crate::cost::progress_eps(setup.cost.total);
    let one = |dir: usize| pending::enumerate_direction(setup, bar, dir, floor);
    let per: Vec<Direction> = if parallel {
        (0..setup.frames.len()).into_par_iter().map(one).collect()
    } else {
        (0..setup.frames.len()).map(one).collect()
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
